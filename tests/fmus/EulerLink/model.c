/* model.c -- EulerLink (test only): one explicit Euler step per communication step. */
#include <math.h>
#include <stdio.h>

#include "model.h"

const VariableInfo model_variables[N_VARIABLES] = {
    [VR_TIME] = VAR_TIME,
    [VR_TAU] = VAR_INPUT("tau", tau),
    [VR_Q] = VAR_OUTPUT("q", q),
    [VR_QD] = VAR_OUTPUT("qd", qd),
    [VR_J] = VAR_PARAMETER("J", RANGE_POSITIVE, p.J),
    [VR_TAU_C] = VAR_PARAMETER("tau_c", RANGE_NONNEGATIVE, p.tau_c),
    [VR_W_S] = VAR_PARAMETER("w_s", RANGE_POSITIVE, p.w_s),
    [VR_Q_START] = VAR_PARAMETER("q_start", RANGE_ANY, q_start),
    [VR_QD_START] = VAR_PARAMETER("qd_start", RANGE_ANY, qd_start),
    [VR_OUTPUT_LAG] = VAR_PARAMETER("output_lag", RANGE_NONNEGATIVE, output_lag),
};

void model_set_start_values(ModelData *d)
{
    d->p.J = 1.0;
    d->p.tau_c = 5.0;
    d->p.w_s = 0.01;
    d->p.d = 0.0;
    d->q_start = 0.0;
    d->qd_start = 0.0;
    d->output_lag = 0.0;
    d->tau = 0.0;
}

int model_check_parameters(const ModelData *d, char *msg, size_t len)
{
    if (d->output_lag != 0.0 && d->output_lag != 1.0) {
        snprintf(msg, len, "output_lag = %g: expected 0 or 1", d->output_lag);
        return 1;
    }
    return 0;
}

int model_initialize(ModelData *d, char *msg, size_t len)
{
    (void)msg;
    (void)len;
    d->x = d->q = d->q_start;
    d->v = d->qd = d->qd_start;
    return 0;
}

int model_do_step(ModelData *d, double h, char *msg, size_t len)
{
    const double a = smooth_link_qdd(&d->p, d->tau, d->v);

    if (d->output_lag == 1.0) {
        d->q = d->x;
        d->qd = d->v;
    }
    d->x += h * d->v;
    d->v += h * a;
    if (d->output_lag == 0.0) {
        d->q = d->x;
        d->qd = d->v;
    }
    if (isfinite(d->x) && isfinite(d->v)) return 0;
    snprintf(msg, len, "state is not finite");
    return 1;
}
