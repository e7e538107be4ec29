/* A minimal FMI 2.0 co-simulation host in C, for the test that the FMUs load outside Python.
 *
 * usage: fmi2_c_host LIB GUID RESOURCE_URI H N "VR=VALUE,..." "VR,VR,..."
 * Loads LIB, instantiates it, sets the Real inputs before every step, does N steps of H seconds
 * from t = k*H and prints the named Real outputs, one "%.17g" per line.  Exit code 0 on success,
 * 2 + the failing call's index otherwise; the FMU's log messages go to stderr.
 */
#include <dlfcn.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef void *Comp;
typedef struct {
    void (*logger)(void *, const char *, int, const char *, const char *, ...);
    void *(*allocate)(size_t, size_t);
    void (*release)(void *);
    void (*step_finished)(void *, int);
    void *env;
} Callbacks;

static void logger(void *env, const char *name, int status, const char *cat, const char *msg, ...) {
    va_list ap;
    va_start(ap, msg);
    fprintf(stderr, "[%s %d %s] ", name, status, cat);
    vfprintf(stderr, msg, ap);
    fputc('\n', stderr);
    va_end(ap);
}

typedef Comp (*Instantiate)(const char *, int, const char *, const char *, const Callbacks *, int, int);
typedef int (*Setup)(Comp, int, double, double, int, double);
typedef int (*Call)(Comp);
typedef int (*DoStep)(Comp, double, double, int);
typedef int (*GetReal)(Comp, const unsigned *, size_t, double *);
typedef int (*SetReal)(Comp, const unsigned *, size_t, const double *);
typedef void (*Free)(Comp);

#define SYM(T, name) T name = (T)dlsym(lib, #name); if (!name) { fprintf(stderr, "missing %s\n", #name); return 2; }

int main(int argc, char **argv) {
    if (argc != 8) { fprintf(stderr, "usage: %s LIB GUID URI H N INPUTS OUTPUTS\n", argv[0]); return 1; }
    void *lib = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (!lib) { fprintf(stderr, "dlopen: %s\n", dlerror()); return 2; }
    SYM(Instantiate, fmi2Instantiate)
    SYM(Setup, fmi2SetupExperiment)
    SYM(Call, fmi2EnterInitializationMode)
    SYM(Call, fmi2ExitInitializationMode)
    SYM(DoStep, fmi2DoStep)
    SYM(GetReal, fmi2GetReal)
    SYM(SetReal, fmi2SetReal)
    SYM(Call, fmi2Terminate)
    SYM(Free, fmi2FreeInstance)
    double h = atof(argv[4]);
    int n = atoi(argv[5]);
    unsigned in_vr[64], out_vr[64];
    double in_val[64], out_val[64];
    size_t n_in = 0, n_out = 0;
    for (char *tok = strtok(argv[6], ","); tok && n_in < 64; tok = strtok(NULL, ",")) {
        in_vr[n_in] = (unsigned)strtoul(tok, &tok, 10);
        in_val[n_in++] = atof(tok + 1);
    }
    for (char *tok = strtok(argv[7], ","); tok && n_out < 64; tok = strtok(NULL, ","))
        out_vr[n_out++] = (unsigned)strtoul(tok, NULL, 10);
    Callbacks cb = {logger, calloc, free, NULL, NULL};
    Comp c = fmi2Instantiate("c_host", 1, argv[2], argv[3], &cb, 0, 1);
    if (!c) return 3;
    if (fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0) > 1) return 4;
    if (fmi2EnterInitializationMode(c) > 1) return 5;
    if (fmi2ExitInitializationMode(c) > 1) return 6;
    for (int k = 0; k < n; k++) {
        if (n_in && fmi2SetReal(c, in_vr, n_in, in_val) > 1) return 7;
        if (fmi2DoStep(c, k * h, h, 1) > 1) return 8;
    }
    if (fmi2GetReal(c, out_vr, n_out, out_val) > 1) return 9;
    for (size_t i = 0; i < n_out; i++) printf("%.17g\n", out_val[i]);
    fmi2Terminate(c);
    fmi2FreeInstance(c);
    return 0;
}
