/* model.c -- DCMotor (test only): the armature current over a step, exactly. */
#include <math.h>
#include <stdio.h>

#include "model.h"

const VariableInfo model_variables[N_VARIABLES] = {
    [VR_TIME] = VAR_TIME,
    [VR_V] = VAR_INPUT("v", v),
    [VR_W] = VAR_INPUT("w", w),
    [VR_TAU] = VAR_OUTPUT("tau", tau),
    [VR_I] = VAR_OUTPUT("i", i),
    [VR_R] = VAR_PARAMETER("R", RANGE_POSITIVE, R),
    [VR_L] = VAR_PARAMETER("L", RANGE_POSITIVE, L),
    [VR_K] = VAR_PARAMETER("k", RANGE_POSITIVE, k),
    [VR_I_START] = VAR_PARAMETER("i_start", RANGE_ANY, i_start),
};

void model_set_start_values(ModelData *d)
{
    d->R = 1.0;
    d->L = 1e-4;
    d->k = 0.5;
    d->i_start = 0.0;
    d->v = 0.0;
    d->w = 0.0;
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
    d->i = d->i_start;
    d->tau = d->k * d->i;
    return 0;
}

int model_do_step(ModelData *d, double h, char *msg, size_t len)
{
    const double i_end = (d->v - d->k * d->w) / d->R;

    d->i = i_end + (d->i - i_end) * exp(-d->R * h / d->L);
    d->tau = d->k * d->i;
    if (isfinite(d->i)) return 0;
    snprintf(msg, len, "current is not finite");
    return 1;
}
