/* model.c -- TurnSlide (test only): two uncoupled smooth links, RK4. */
#include <math.h>
#include <stdio.h>

#include "model.h"

const VariableInfo model_variables[N_VARIABLES] = {
    [VR_TIME] = VAR_TIME,
    [VR_TAU] = VAR_INPUT("tau", tau),
    [VR_F] = VAR_INPUT("F", F),
    [VR_PHI] = VAR_OUTPUT("phi", phi),
    [VR_W] = VAR_OUTPUT("w", w),
    [VR_X] = VAR_OUTPUT("x", x_mm),
    [VR_V] = VAR_OUTPUT("v", v_mm),
};

void model_set_start_values(ModelData *d)
{
    d->turn = (SmoothLinkParams){1.0, 5.0, 1e-3, 0.0};
    d->slide = (SmoothLinkParams){2.0, 3.0, 1e-3, 0.0};
    d->tau = d->F = 0.0;
}

int model_check_parameters(const ModelData *d, char *msg, size_t len)
{
    (void)d;
    (void)msg;
    (void)len;
    return 0;
}

static void outputs(ModelData *d)
{
    d->x_mm = 1e3 * d->x;
    d->v_mm = 1e3 * d->v;
}

int model_initialize(ModelData *d, char *msg, size_t len)
{
    (void)msg;
    (void)len;
    d->phi = 0.5;
    d->w = -1.0;
    d->x = 0.05;
    d->v = -0.1;
    outputs(d);
    return 0;
}

int model_do_step(ModelData *d, double h, char *msg, size_t len)
{
    if (smooth_link_rk4(&d->turn, d->tau, h, 1e-5, &d->phi, &d->w) != 0 ||
        smooth_link_rk4(&d->slide, d->F, h, 1e-5, &d->x, &d->v) != 0) {
        snprintf(msg, len, "state is not finite");
        return 1;
    }
    outputs(d);
    return 0;
}
