/* model.c -- SmoothLink (test only): classical RK4 with steps of at most h_max. */
#include <math.h>
#include <stdio.h>

#include "model.h"

const VariableInfo model_variables[N_VARIABLES] = {
    [VR_TIME] = VAR_TIME,
    [VR_TAU] = VAR_INPUT("tau", tau),
    [VR_Q] = VAR_OUTPUT("q", q),
    [VR_QD] = VAR_OUTPUT("qd", qd),
    [VR_QDD] = VAR_OUTPUT("qdd", qdd),
    [VR_J] = VAR_PARAMETER("J", RANGE_POSITIVE, p.J),
    [VR_TAU_C] = VAR_PARAMETER("tau_c", RANGE_NONNEGATIVE, p.tau_c),
    [VR_W_S] = VAR_PARAMETER("w_s", RANGE_POSITIVE, p.w_s),
    [VR_D] = VAR_PARAMETER("d", RANGE_NONNEGATIVE, p.d),
    [VR_Q_START] = VAR_PARAMETER("q_start", RANGE_ANY, q_start),
    [VR_QD_START] = VAR_PARAMETER("qd_start", RANGE_ANY, qd_start),
    [VR_H_MAX] = VAR_PARAMETER("h_max", RANGE_POSITIVE, h_max),
};

void model_set_start_values(ModelData *d)
{
    d->p.J = 1.0;
    d->p.tau_c = 5.0;
    d->p.w_s = 0.01;
    d->p.d = 0.0;
    d->q_start = 0.0;
    d->qd_start = 0.0;
    d->h_max = 1e-5;
    d->tau = 0.0;
}

int model_check_parameters(const ModelData *d, char *msg, size_t len)
{
    (void)d;
    (void)msg;
    (void)len;
    return 0;
}

int model_initialize(ModelData *d, char *msg, size_t len)
{
    (void)msg;
    (void)len;
    d->q = d->q_start;
    d->qd = d->qd_start;
    d->qdd = smooth_link_qdd(&d->p, d->tau, d->qd);
    return 0;
}

int model_do_step(ModelData *d, double h, char *msg, size_t len)
{
    if (smooth_link_rk4(&d->p, d->tau, h, d->h_max, &d->q, &d->qd) != 0) {
        snprintf(msg, len, "state is not finite");
        return 1;
    }
    d->qdd = smooth_link_qdd(&d->p, d->tau, d->qd);
    return 0;
}
