/* A minimal FMI 3.0 co-simulation FMU in C: y = k * u sampled at the start of each step
 * and held over it, n = number of steps (Int32), flag = Boolean input echoed to flag_out.
 * Test hook: from t >= stop_at >= 0 doStep sets terminateSimulation.
 * Only the functions a co-simulation master calls are written here; the rest of the
 * FMI 3.0 API (which fmpy loads) is in c_gain3_unused.c. */
#include <stdlib.h>
#include <string.h>
#include "fmi3Functions.h"

enum { R_TIME, R_U, R_Y, R_K, R_STOP_AT, N_REAL };

typedef struct {
    fmi3Float64 r[N_REAL];
    fmi3Int32 n;
    fmi3Boolean flag, flag_out;
    fmi3InstanceEnvironment env;
    fmi3LogMessageCallback log;
} Gain;

const char *fmi3GetVersion(void) { return fmi3Version; }
fmi3Status fmi3SetDebugLogging(fmi3Instance c, fmi3Boolean on, size_t n, const fmi3String cat[]) { return fmi3OK; }

fmi3Instance fmi3InstantiateCoSimulation(fmi3String name, fmi3String token, fmi3String res, fmi3Boolean visible,
        fmi3Boolean logging, fmi3Boolean eventMode, fmi3Boolean earlyReturn, const fmi3ValueReference req[],
        size_t nreq, fmi3InstanceEnvironment env, fmi3LogMessageCallback log, fmi3IntermediateUpdateCallback upd) {
    if (strcmp(token, "{5f0b7e52-1c55-4f5e-9a83-0c3f3ad7f001}") != 0) return NULL;
    Gain *g = calloc(1, sizeof(Gain));
    g->r[R_K] = 1.0; g->r[R_STOP_AT] = -1.0;
    g->env = env; g->log = log;
    return g;
}

void fmi3FreeInstance(fmi3Instance c) { free(c); }
fmi3Status fmi3EnterInitializationMode(fmi3Instance c, fmi3Boolean td, fmi3Float64 tol, fmi3Float64 t0,
                                       fmi3Boolean sd, fmi3Float64 t1) { return fmi3OK; }
fmi3Status fmi3ExitInitializationMode(fmi3Instance c) { return fmi3OK; }
fmi3Status fmi3Terminate(fmi3Instance c) { return fmi3OK; }
fmi3Status fmi3Reset(fmi3Instance c) { return fmi3Error; }

fmi3Status fmi3GetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t n, fmi3Float64 v[], size_t nv) {
    for (size_t k = 0; k < n; k++) { if (vr[k] >= N_REAL) return fmi3Error; v[k] = ((Gain *)c)->r[vr[k]]; }
    return fmi3OK;
}
fmi3Status fmi3SetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t n, const fmi3Float64 v[], size_t nv) {
    for (size_t k = 0; k < n; k++) { if (vr[k] >= N_REAL || vr[k] == R_Y) return fmi3Error; ((Gain *)c)->r[vr[k]] = v[k]; }
    return fmi3OK;
}
fmi3Status fmi3GetInt32(fmi3Instance c, const fmi3ValueReference vr[], size_t n, fmi3Int32 v[], size_t nv) {
    for (size_t k = 0; k < n; k++) { if (vr[k] != 10) return fmi3Error; v[k] = ((Gain *)c)->n; }
    return fmi3OK;
}
fmi3Status fmi3SetInt32(fmi3Instance c, const fmi3ValueReference vr[], size_t n, const fmi3Int32 v[], size_t nv) {
    return n ? fmi3Error : fmi3OK;
}
fmi3Status fmi3GetBoolean(fmi3Instance c, const fmi3ValueReference vr[], size_t n, fmi3Boolean v[], size_t nv) {
    Gain *g = c;
    for (size_t k = 0; k < n; k++) {
        if (vr[k] == 20) v[k] = g->flag; else if (vr[k] == 21) v[k] = g->flag_out; else return fmi3Error;
    }
    return fmi3OK;
}
fmi3Status fmi3SetBoolean(fmi3Instance c, const fmi3ValueReference vr[], size_t n, const fmi3Boolean v[], size_t nv) {
    for (size_t k = 0; k < n; k++) { if (vr[k] != 20) return fmi3Error; ((Gain *)c)->flag = v[k]; }
    return fmi3OK;
}

fmi3Status fmi3DoStep(fmi3Instance c, fmi3Float64 t, fmi3Float64 h, fmi3Boolean noPrior, fmi3Boolean *event,
                      fmi3Boolean *terminate, fmi3Boolean *early, fmi3Float64 *last) {
    Gain *g = c;
    *event = fmi3False; *early = fmi3False; *terminate = fmi3False; *last = t + h;
    if (g->r[R_STOP_AT] >= 0.0 && t >= g->r[R_STOP_AT] - 1e-12) {
        *terminate = fmi3True;
        *last = t;
        g->log(g->env, fmi3OK, "logEvents", "stop_at reached");
        return fmi3OK;
    }
    g->r[R_Y] = g->r[R_K] * g->r[R_U];
    g->flag_out = g->flag;
    g->n += 1;
    g->r[R_TIME] = t + h;
    return fmi3OK;
}
