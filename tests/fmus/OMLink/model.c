/* model.c -- OMLink (test only): J der(wA) = M_A - tau_c tanh(wA / w_s) - d wA, RK4. */
#include <math.h>
#include <stdio.h>

#include "model.h"

const VariableInfo model_variables[N_VARIABLES] = {
    [VR_TIME] = VAR_TIME,
    [VR_M_A] = VAR_INPUT("M_A", M_A),
    [VR_PHI_A] = VAR_OUTPUT("phiA", phiA),
    [VR_W_A] = VAR_OUTPUT("wA", wA),
    [VR_R11] = VAR_OUTPUT("R[1,1]", R[0][0]),
    [VR_R12] = VAR_OUTPUT("R[1,2]", R[0][1]),
    [VR_R21] = VAR_OUTPUT("R[2,1]", R[1][0]),
    [VR_R22] = VAR_OUTPUT("R[2,2]", R[1][1]),
    [VR_J] = VAR_PARAMETER("J", RANGE_POSITIVE, p.J),
    [VR_TAU_C] = VAR_PARAMETER("tau_c", RANGE_NONNEGATIVE, p.tau_c),
    [VR_W_S] = VAR_PARAMETER("w_s", RANGE_POSITIVE, p.w_s),
    [VR_D] = VAR_PARAMETER("d", RANGE_NONNEGATIVE, p.d),
    [VR_PHI_START] = VAR_PARAMETER("phi_start", RANGE_ANY, phi_start),
    [VR_W_START] = VAR_PARAMETER("w_start", RANGE_ANY, w_start),
    [VR_H_MAX] = VAR_PARAMETER("h_max", RANGE_POSITIVE, h_max),
};

void model_set_start_values(ModelData *d)
{
    d->p.J = 1.0;
    d->p.tau_c = 5.0;
    d->p.w_s = 0.01;
    d->p.d = 0.0;
    d->phi_start = 0.0;
    d->w_start = 0.0;
    d->h_max = 1e-5;
    d->M_A = 0.0;
}

int model_check_parameters(const ModelData *d, char *msg, size_t len)
{
    (void)d;
    (void)msg;
    (void)len;
    return 0;
}

static void rotation(ModelData *d)
{
    d->R[0][0] = cos(d->phiA);
    d->R[0][1] = -sin(d->phiA);
    d->R[1][0] = sin(d->phiA);
    d->R[1][1] = cos(d->phiA);
}

int model_initialize(ModelData *d, char *msg, size_t len)
{
    (void)msg;
    (void)len;
    d->phiA = d->phi_start;
    d->wA = d->w_start;
    rotation(d);
    return 0;
}

int model_do_step(ModelData *d, double h, char *msg, size_t len)
{
    if (smooth_link_rk4(&d->p, d->M_A, h, d->h_max, &d->phiA, &d->wA) != 0) {
        snprintf(msg, len, "state is not finite");
        return 1;
    }
    rotation(d);
    return 0;
}
