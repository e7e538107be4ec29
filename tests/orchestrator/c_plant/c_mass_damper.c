/* A mass-damper plant written directly against the FMI 2.0 C API (no pythonfmu),
 * honouring the LpmsmPlant interface: inputs iq_ref [A], f_load [N]; outputs x [m],
 * v [m/s], iq [A], f_e [N]; parameters M [kg], D [kg/s], Kt [N/A], quantize,
 * x_resolution [m].  Ideal current loop (iq = iq_ref).  Over a step of length h with
 * the inputs held, M dv/dt + D v = Kt iq - f_load is integrated exactly:
 *   F = Kt iq - f_load, a = D/M,
 *   v(t+h) = F/D + (v - F/D) e^{-a h},
 *   x(t+h) = x + (F/D) h + (v - F/D)(1 - e^{-a h}) / a.
 * Test hooks: fail_time >= 0 makes doStep return the status fail_status from then on. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "fmi2Functions.h"

enum { R_IQ_REF, R_F_LOAD, R_X, R_V, R_IQ, R_F_E, R_M, R_D, R_KT, R_XRES, R_FAIL_TIME, N_REAL };
enum { B_QUANTIZE, N_BOOL };
enum { I_FAIL_STATUS, N_INT };

typedef struct {
    fmi2Real r[N_REAL];
    fmi2Boolean b[N_BOOL];
    fmi2Integer i[N_INT];
    fmi2Real x_true;
    fmi2CallbackFunctions cb;
    char name[64];
} Plant;

static void outputs(Plant *p) {
    p->r[R_IQ] = p->r[R_IQ_REF];
    p->r[R_F_E] = p->r[R_KT] * p->r[R_IQ];
    p->r[R_X] = p->b[B_QUANTIZE] ? floor(p->x_true / p->r[R_XRES] + 0.5) * p->r[R_XRES] : p->x_true;
}

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }
fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cat[]) { return fmi2OK; }

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String res,
                              const fmi2CallbackFunctions *cb, fmi2Boolean visible, fmi2Boolean logging) {
    if (type != fmi2CoSimulation || strcmp(guid, "{8c4e810f-3df3-4a00-8276-176fa3c9f000}") != 0) return NULL;
    Plant *p = calloc(1, sizeof(Plant));
    p->cb = *cb;
    strncpy(p->name, name, sizeof(p->name) - 1);
    p->r[R_M] = 4.55; p->r[R_D] = 56.875; p->r[R_KT] = 35.44; p->r[R_XRES] = 1e-6; p->r[R_FAIL_TIME] = -1.0;
    p->i[I_FAIL_STATUS] = fmi2Error;
    outputs(p);
    return p;
}

void fmi2FreeInstance(fmi2Component c) { free(c); }
fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean td, fmi2Real tol, fmi2Real t0, fmi2Boolean sd, fmi2Real t1) { return fmi2OK; }
fmi2Status fmi2EnterInitializationMode(fmi2Component c) { return fmi2OK; }
fmi2Status fmi2ExitInitializationMode(fmi2Component c) { outputs((Plant *)c); return fmi2OK; }
fmi2Status fmi2Terminate(fmi2Component c) { return fmi2OK; }
fmi2Status fmi2Reset(fmi2Component c) { return fmi2Error; }

#define CHECK_VR(limit) for (size_t k = 0; k < n; k++) if (vr[k] >= (limit)) return fmi2Error;
fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real v[]) {
    CHECK_VR(N_REAL) for (size_t k = 0; k < n; k++) v[k] = ((Plant *)c)->r[vr[k]]; return fmi2OK; }
fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[]) {
    CHECK_VR(N_INT) for (size_t k = 0; k < n; k++) v[k] = ((Plant *)c)->i[vr[k]]; return fmi2OK; }
fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean v[]) {
    CHECK_VR(N_BOOL) for (size_t k = 0; k < n; k++) v[k] = ((Plant *)c)->b[vr[k]]; return fmi2OK; }
fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String v[]) { return n ? fmi2Error : fmi2OK; }
fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real v[]) {
    CHECK_VR(N_REAL) Plant *p = c; for (size_t k = 0; k < n; k++) p->r[vr[k]] = v[k]; outputs(p); return fmi2OK; }
fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer v[]) {
    CHECK_VR(N_INT) for (size_t k = 0; k < n; k++) ((Plant *)c)->i[vr[k]] = v[k]; return fmi2OK; }
fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean v[]) {
    CHECK_VR(N_BOOL) Plant *p = c; for (size_t k = 0; k < n; k++) p->b[vr[k]] = v[k]; outputs(p); return fmi2OK; }
fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String v[]) { return n ? fmi2Error : fmi2OK; }

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean noPrior) {
    Plant *p = c;
    if (p->r[R_FAIL_TIME] >= 0.0 && t >= p->r[R_FAIL_TIME] - 1e-12) {
        p->cb.logger(p->cb.componentEnvironment, p->name, p->i[I_FAIL_STATUS], "logStatusError",
                     "requested failure at t = %g", t);
        return (fmi2Status)p->i[I_FAIL_STATUS];
    }
    double M = p->r[R_M], D = p->r[R_D], v = p->r[R_V];
    double F = p->r[R_KT] * p->r[R_IQ_REF] - p->r[R_F_LOAD];
    if (D > 0.0) {
        double a = D / M, e = exp(-a * h), vinf = F / D;
        p->r[R_V] = vinf + (v - vinf) * e;
        p->x_true += vinf * h + (v - vinf) * (1.0 - e) / a;
    } else {
        p->r[R_V] = v + F / M * h;
        p->x_true += v * h + 0.5 * F / M * h * h;
    }
    outputs(p);
    return fmi2OK;
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *v) { return fmi2Discard; }
fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *v) { return fmi2Discard; }
fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *v) { return fmi2Discard; }
fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *v) { return fmi2Discard; }
fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *v) { return fmi2Discard; }
