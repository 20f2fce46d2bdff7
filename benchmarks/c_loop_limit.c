/*
 * c_loop_limit.c -- the closed loop written entirely in C: what a run costs without any
 * master around the FMU (benchmarks/bench_closed_loop.py's "C-loop limit").
 *
 * dlopen the FMU binary, instantiate and initialise it (FMI 2 or 3 co-simulation), then
 * per step: get q, qd, qdd, tau_f (and mode), the reference row, the control law of
 * fmus/src/control_law.h, record the row, check the bounds |q_d - q| < max_error and
 * |tau| < max_tau as a run's divergence guard does (a run that breaks them stops there),
 * set tau, doStep. Returns the process CPU time of the loop alone [s] (steps done in
 * LimitRun.steps), or a negative number when an FMI call fails.
 */
#define _POSIX_C_SOURCE 200112L

#include <dlfcn.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "control_law.h"
#include "fmi2FunctionTypes.h"
#include "fmi3FunctionTypes.h"

typedef struct {
    const char *library;       /* the FMU's shared library */
    int fmi_version;
    const char *token;         /* guid / instantiationToken */
    const char *resources;     /* resource location (file URI for FMI 2, path for FMI 3) */
    int n;                     /* joints */
    int n_parameters;
    const unsigned *parameter_vr;
    const double *parameter_values;
    const unsigned *tau_vr;    /* n */
    const unsigned *out_vr;    /* 4 n: q, qd, qdd, tau_f */
    int n_mode;                /* 0 or n */
    const unsigned *mode_vr;
    const double *reference;   /* (n_steps + 1) rows of 3 n: q_d, qd_d, qdd_d */
    long n_steps;
    double step;               /* L [s] */
    ControlLaw *law;           /* configured (by tdcim_cosim.master.native.ControlLaw) */
    double *record;            /* (n_steps + 1) rows of 1 + 8 n + n_mode */
    double max_error;          /* [rad] */
    double max_tau;            /* [N.m] */
    long steps;                /* out: steps done (fewer than n_steps when a bound broke) */
} LimitRun;

static void *symbol(void *library, const char *name)
{
    return dlsym(library, name);
}

#define BIND(type, var, name)                                  \
    type *var;                                                 \
    do {                                                       \
        void *s_ = symbol(lib, name);                          \
        if (!s_) return -2.0;                                  \
        memcpy(&var, &s_, sizeof var);                         \
    } while (0)

static void logger2(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status,
                    fmi2String category, fmi2String message, ...)
{
    (void)env; (void)name; (void)status; (void)category; (void)message;
}

static double cpu_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* One row: t, reference, q qd qdd tau_f, tau, mode; 0 when a bound is broken */
static int record(LimitRun *r, long k, double t, const double *ref, const double *out,
                  const double *tau, const double *mode)
{
    int n = r->n, width = 1 + 8 * n + r->n_mode, j;
    double *row = r->record + (size_t)k * (size_t)width;
    row[0] = t;
    memcpy(row + 1, ref, 3 * (size_t)n * sizeof(double));
    memcpy(row + 1 + 3 * n, out, 4 * (size_t)n * sizeof(double));
    memcpy(row + 1 + 7 * n, tau, (size_t)n * sizeof(double));
    memcpy(row + 1 + 8 * n, mode, (size_t)r->n_mode * sizeof(double));
    for (j = 0; j < n; j++) {
        double e = ref[j] - out[j];
        if (!(-r->max_error < e && e < r->max_error) || !(-r->max_tau < tau[j] && tau[j] < r->max_tau))
            return 0;
    }
    return 1;
}

static double run2(LimitRun *r, void *lib)
{
    BIND(fmi2InstantiateTYPE, instantiate, "fmi2Instantiate");
    BIND(fmi2SetupExperimentTYPE, setup, "fmi2SetupExperiment");
    BIND(fmi2EnterInitializationModeTYPE, enter, "fmi2EnterInitializationMode");
    BIND(fmi2ExitInitializationModeTYPE, exit_, "fmi2ExitInitializationMode");
    BIND(fmi2SetRealTYPE, set_real, "fmi2SetReal");
    BIND(fmi2GetRealTYPE, get_real, "fmi2GetReal");
    BIND(fmi2GetIntegerTYPE, get_int, "fmi2GetInteger");
    BIND(fmi2DoStepTYPE, do_step, "fmi2DoStep");
    BIND(fmi2TerminateTYPE, terminate, "fmi2Terminate");
    BIND(fmi2FreeInstanceTYPE, free_instance, "fmi2FreeInstance");
    fmi2CallbackFunctions callbacks = {logger2, calloc, free, NULL, NULL};
    double out[4 * CONTROL_LAW_MAX_JOINTS], tau[CONTROL_LAW_MAX_JOINTS] = {0};
    double mode[CONTROL_LAW_MAX_JOINTS];
    int imode[CONTROL_LAW_MAX_JOINTS], n = r->n, j;
    double start, seconds;
    long k;
    fmi2Component c = instantiate("limit", fmi2CoSimulation, r->token, r->resources,
                                  &callbacks, fmi2False, fmi2False);
    if (!c) return -3.0;
    if (set_real(c, r->parameter_vr, (size_t)r->n_parameters, r->parameter_values) > 1 ||
        setup(c, fmi2False, 0.0, 0.0, fmi2False, 0.0) > 1 || enter(c) > 1 || exit_(c) > 1)
        return -4.0;
    start = cpu_now();
    for (k = 0; k <= r->n_steps; k++) {
        const double t = (double)k * r->step;
        const double *ref = r->reference + (size_t)k * 3 * (size_t)n;
        if (get_real(c, r->out_vr, 4 * (size_t)n, out) > 1) return -5.0;
        if (r->n_mode) {
            if (get_int(c, r->mode_vr, (size_t)n, imode) > 1) return -5.0;
            for (j = 0; j < n; j++) mode[j] = imode[j];
        }
        control_law_torque(r->law, ref, ref + n, ref + 2 * n, out, out + n, out + 2 * n, tau);
        control_law_commit(r->law);
        r->steps = k;
        if (!record(r, k, t, ref, out, tau, mode) || k == r->n_steps) break;
        if (set_real(c, r->tau_vr, (size_t)n, tau) > 1) return -5.0;
        if (do_step(c, t, r->step, fmi2True) > 1) return -5.0;
    }
    seconds = cpu_now() - start;
    terminate(c);
    free_instance(c);
    return seconds;
}

static double run3(LimitRun *r, void *lib)
{
    BIND(fmi3InstantiateCoSimulationTYPE, instantiate, "fmi3InstantiateCoSimulation");
    BIND(fmi3EnterInitializationModeTYPE, enter, "fmi3EnterInitializationMode");
    BIND(fmi3ExitInitializationModeTYPE, exit_, "fmi3ExitInitializationMode");
    BIND(fmi3SetFloat64TYPE, set_real, "fmi3SetFloat64");
    BIND(fmi3GetFloat64TYPE, get_real, "fmi3GetFloat64");
    BIND(fmi3GetInt32TYPE, get_int, "fmi3GetInt32");
    BIND(fmi3DoStepTYPE, do_step, "fmi3DoStep");
    BIND(fmi3TerminateTYPE, terminate, "fmi3Terminate");
    BIND(fmi3FreeInstanceTYPE, free_instance, "fmi3FreeInstance");
    double out[4 * CONTROL_LAW_MAX_JOINTS], tau[CONTROL_LAW_MAX_JOINTS] = {0};
    double mode[CONTROL_LAW_MAX_JOINTS], last = 0.0;
    int imode[CONTROL_LAW_MAX_JOINTS], n = r->n, j;
    fmi3Boolean event, stop, early;
    double start, seconds;
    long k;
    fmi3Instance c = instantiate("limit", r->token, r->resources, fmi3False, fmi3False,
                                 fmi3False, fmi3False, NULL, 0, NULL, NULL, NULL);
    if (!c) return -3.0;
    if (set_real(c, r->parameter_vr, (size_t)r->n_parameters, r->parameter_values,
                 (size_t)r->n_parameters) > 1 ||
        enter(c, fmi3False, 0.0, 0.0, fmi3False, 0.0) > 1 || exit_(c) > 1)
        return -4.0;
    start = cpu_now();
    for (k = 0; k <= r->n_steps; k++) {
        const double t = (double)k * r->step;
        const double *ref = r->reference + (size_t)k * 3 * (size_t)n;
        if (get_real(c, r->out_vr, 4 * (size_t)n, out, 4 * (size_t)n) > 1) return -5.0;
        if (r->n_mode) {
            if (get_int(c, r->mode_vr, (size_t)n, imode, (size_t)n) > 1) return -5.0;
            for (j = 0; j < n; j++) mode[j] = imode[j];
        }
        control_law_torque(r->law, ref, ref + n, ref + 2 * n, out, out + n, out + 2 * n, tau);
        control_law_commit(r->law);
        r->steps = k;
        if (!record(r, k, t, ref, out, tau, mode) || k == r->n_steps) break;
        if (set_real(c, r->tau_vr, (size_t)n, tau, (size_t)n) > 1) return -5.0;
        if (do_step(c, t, r->step, fmi3True, &event, &stop, &early, &last) > 1) return -5.0;
    }
    seconds = cpu_now() - start;
    terminate(c);
    free_instance(c);
    return seconds;
}

double c_loop_limit(LimitRun *r)
{
    double seconds;
    void *lib = dlopen(r->library, RTLD_NOW | RTLD_LOCAL);
    if (!lib) return -1.0;
    seconds = r->fmi_version == 2 ? run2(r, lib) : run3(r, lib);
    dlclose(lib);
    return seconds;
}
