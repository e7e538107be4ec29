/* A minimal FMI 3.0 co-simulation FMU in C: y = k * u sampled at the start of each step
 * and held over it, n = number of steps (Int32), flag = Boolean input echoed to flag_out,
 * mode (Enumeration, exchanged as Int64) echoed to mode_out, y32 = 2 u32 (Float32),
 * big = 2^40 + n (Int64), and vec = (0, 0, n), an array output the master does not exchange.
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
    fmi3Int64 mode, mode_out, big;
    fmi3Float32 u32, y32;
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
fmi3Status fmi3GetInt64(fmi3Instance c, const fmi3ValueReference vr[], size_t n, fmi3Int64 v[], size_t nv) {
    Gain *g = c;
    for (size_t k = 0; k < n; k++) {
        if (vr[k] == 30) v[k] = g->mode; else if (vr[k] == 31) v[k] = g->mode_out;
        else if (vr[k] == 42) v[k] = g->big; else return fmi3Error;
    }
    return fmi3OK;
}
fmi3Status fmi3SetInt64(fmi3Instance c, const fmi3ValueReference vr[], size_t n, const fmi3Int64 v[], size_t nv) {
    for (size_t k = 0; k < n; k++) {
        if (vr[k] != 30 || (v[k] != 0 && v[k] != 1 && v[k] != 7)) return fmi3Error;
        ((Gain *)c)->mode = v[k];
    }
    return fmi3OK;
}
fmi3Status fmi3GetFloat32(fmi3Instance c, const fmi3ValueReference vr[], size_t n, fmi3Float32 v[], size_t nv) {
    Gain *g = c;
    for (size_t k = 0; k < n; k++) {
        if (vr[k] == 40) v[k] = g->u32; else if (vr[k] == 41) v[k] = g->y32; else return fmi3Error;
    }
    return fmi3OK;
}
fmi3Status fmi3SetFloat32(fmi3Instance c, const fmi3ValueReference vr[], size_t n, const fmi3Float32 v[], size_t nv) {
    for (size_t k = 0; k < n; k++) { if (vr[k] != 40) return fmi3Error; ((Gain *)c)->u32 = v[k]; }
    return fmi3OK;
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
    g->mode_out = g->mode;
    g->y32 = 2.0f * g->u32;
    g->n += 1;
    g->big = ((fmi3Int64)1 << 40) + g->n;
    g->r[R_TIME] = t + h;
    return fmi3OK;
}
