/* A staircase FMU in C (FMI 2.0 co-simulation) that ends the simulation itself, after the
 * public Reference FMU "Stair": the Integer output counter starts at 1 and counts every
 * `period` seconds; the doStep that would bring it to `limit` returns fmi2Discard and
 * fmi2GetBooleanStatus(fmi2Terminated) then says true (and, like Stair, logs no reason).
 * Test hook: from t >= refuse_at >= 0 doStep returns fmi2Discard WITHOUT asking to
 * terminate (fmi2Terminated false): a refused step. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "fmi2Functions.h"

enum { R_PERIOD, R_REFUSE_AT, R_TIME, N_REAL };
enum { I_COUNTER, I_LIMIT, N_INT };

typedef struct {
    fmi2Real r[N_REAL];
    fmi2Integer i[N_INT];
    fmi2Boolean terminated;
} Stair;

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }
fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cat[]) { return fmi2OK; }

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String res,
                              const fmi2CallbackFunctions *cb, fmi2Boolean visible, fmi2Boolean logging) {
    if (type != fmi2CoSimulation || strcmp(guid, "{0e2f6c1a-7d51-4a8e-b0c4-5ad1e3f7a902}") != 0) return NULL;
    Stair *s = calloc(1, sizeof(Stair));
    s->r[R_PERIOD] = 1.0; s->r[R_REFUSE_AT] = -1.0;
    s->i[I_COUNTER] = 1; s->i[I_LIMIT] = 10;
    return s;
}

void fmi2FreeInstance(fmi2Component c) { free(c); }
fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean td, fmi2Real tol, fmi2Real t0, fmi2Boolean sd, fmi2Real t1) { return fmi2OK; }
fmi2Status fmi2EnterInitializationMode(fmi2Component c) { return fmi2OK; }
fmi2Status fmi2ExitInitializationMode(fmi2Component c) { return fmi2OK; }
fmi2Status fmi2Terminate(fmi2Component c) { return fmi2OK; }
fmi2Status fmi2Reset(fmi2Component c) { return fmi2Error; }

#define CHECK_VR(limit) for (size_t k = 0; k < n; k++) if (vr[k] >= (limit)) return fmi2Error;
fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real v[]) {
    CHECK_VR(N_REAL) for (size_t k = 0; k < n; k++) v[k] = ((Stair *)c)->r[vr[k]]; return fmi2OK; }
fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[]) {
    CHECK_VR(N_INT) for (size_t k = 0; k < n; k++) v[k] = ((Stair *)c)->i[vr[k]]; return fmi2OK; }
fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean v[]) { return n ? fmi2Error : fmi2OK; }
fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String v[]) { return n ? fmi2Error : fmi2OK; }
fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real v[]) {
    CHECK_VR(N_REAL) for (size_t k = 0; k < n; k++) ((Stair *)c)->r[vr[k]] = v[k]; return fmi2OK; }
fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer v[]) {
    CHECK_VR(N_INT) for (size_t k = 0; k < n; k++) ((Stair *)c)->i[vr[k]] = v[k]; return fmi2OK; }
fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean v[]) { return n ? fmi2Error : fmi2OK; }
fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String v[]) { return n ? fmi2Error : fmi2OK; }

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean noPrior) {
    Stair *s = c;
    if (s->terminated) return fmi2Error;  /* no step after the request */
    if (s->r[R_REFUSE_AT] >= 0.0 && t >= s->r[R_REFUSE_AT] - 1e-12) return fmi2Discard;
    fmi2Real t1 = t + h;
    fmi2Integer counter = 1 + (fmi2Integer)floor(t1 / s->r[R_PERIOD] + 1e-9);
    s->r[R_TIME] = t1;
    if (counter >= s->i[I_LIMIT]) {
        s->i[I_COUNTER] = s->i[I_LIMIT];
        s->terminated = fmi2True;
        return fmi2Discard;
    }
    s->i[I_COUNTER] = counter;
    return fmi2OK;
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *v) { return fmi2Discard; }
fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *v) {
    if (s != fmi2LastSuccessfulTime) return fmi2Discard;
    *v = ((Stair *)c)->r[R_TIME]; return fmi2OK; }
fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *v) { return fmi2Discard; }
fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *v) {
    if (s != fmi2Terminated) return fmi2Discard;
    *v = ((Stair *)c)->terminated; return fmi2OK; }
fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *v) { return fmi2Discard; }
