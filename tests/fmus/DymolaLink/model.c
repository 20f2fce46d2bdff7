/* model.c -- DymolaLink (test only): states phi, w; input f is the reaction torque. */
#include <math.h>
#include <stdio.h>

#include "model.h"

/* phi and w are locals in the modelDescription; the table makes them settable like
 * parameters (before and in Initialization Mode), as initial="exact" allows. */
const VariableInfo model_variables[N_VARIABLES] = {
    [VR_TIME] = VAR_TIME,
    [VR_F] = VAR_INPUT("f", f),
    [VR_ANGLE] = VAR_OUTPUT("angle", angle),
    [VR_SPEED] = VAR_OUTPUT("speed", speed),
    [VR_PHI] = VAR_PARAMETER("phi", RANGE_ANY, phi),
    [VR_W] = VAR_PARAMETER("w", RANGE_ANY, w),
    [VR_J] = VAR_PARAMETER("J", RANGE_POSITIVE, p.J),
    [VR_TAU_C] = VAR_PARAMETER("tau_c", RANGE_NONNEGATIVE, p.tau_c),
    [VR_W_S] = VAR_PARAMETER("w_s", RANGE_POSITIVE, p.w_s),
    [VR_D] = VAR_PARAMETER("d", RANGE_NONNEGATIVE, p.d),
    [VR_H_MAX] = VAR_PARAMETER("h_max", RANGE_POSITIVE, h_max),
};

void model_set_start_values(ModelData *d)
{
    d->p.J = 1.0;
    d->p.tau_c = 5.0;
    d->p.w_s = 0.01;
    d->p.d = 0.0;
    d->h_max = 1e-5;
    d->f = 0.0;
    d->phi = PHI_START;
    d->w = 0.0;
}

void model_enter_initialization(ModelData *d)
{
    d->phi = PHI_START;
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
    d->angle = d->phi;
    d->speed = d->w;
    return 0;
}

int model_do_step(ModelData *d, double h, char *msg, size_t len)
{
    if (smooth_link_rk4(&d->p, -d->f, h, d->h_max, &d->phi, &d->w) != 0) {
        snprintf(msg, len, "state is not finite");
        return 1;
    }
    d->angle = d->phi;
    d->speed = d->w;
    return 0;
}
