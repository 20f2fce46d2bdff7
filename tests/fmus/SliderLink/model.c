/* model.c -- SliderLink (test only): the smooth link's equations for a carriage, RK4. */
#include <math.h>
#include <stdio.h>

#include "model.h"

const VariableInfo model_variables[N_VARIABLES] = {
    [VR_TIME] = VAR_TIME,
    [VR_F] = VAR_INPUT("F", F),
    [VR_X] = VAR_OUTPUT("x", x),
    [VR_V] = VAR_OUTPUT("v", v),
    [VR_M] = VAR_PARAMETER("m", RANGE_POSITIVE, p.J),
    [VR_F_C] = VAR_PARAMETER("F_c", RANGE_NONNEGATIVE, p.tau_c),
    [VR_V_S] = VAR_PARAMETER("v_s", RANGE_POSITIVE, p.w_s),
    [VR_X_START] = VAR_PARAMETER("x_start", RANGE_ANY, x_start),
    [VR_V_START] = VAR_PARAMETER("v_start", RANGE_ANY, v_start),
};

void model_set_start_values(ModelData *d)
{
    d->p.J = 2.0;
    d->p.tau_c = 3.0;
    d->p.w_s = 1e-3;
    d->p.d = 0.0;
    d->x_start = 0.0;
    d->v_start = 0.0;
    d->F = 0.0;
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
    d->x = d->x_start;
    d->v = d->v_start;
    return 0;
}

int model_do_step(ModelData *d, double h, char *msg, size_t len)
{
    if (smooth_link_rk4(&d->p, d->F, h, 1e-5, &d->x, &d->v) != 0) {
        snprintf(msg, len, "state is not finite");
        return 1;
    }
    return 0;
}
