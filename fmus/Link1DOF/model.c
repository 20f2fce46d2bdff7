/* model.c -- Link1DOF: one link rotating about a joint with friction (paper Fig. 2),
 * integrated by arm.c with the link dynamics of dynamics.c. */
#include <string.h>
#include <stdio.h>

#include "model.h"

const VariableInfo model_variables[N_VARIABLES] = {
    [VR_TIME] = VAR_TIME,
    [VR_TAU] = VAR_INPUT("tau", tau),
    [VR_Q] = VAR_OUTPUT("q", state.q[0]),
    [VR_QD] = VAR_OUTPUT("qd", state.qd[0]),
    [VR_QDD] = VAR_OUTPUT("qdd", state.qdd[0]),
    [VR_TAU_F] = VAR_OUTPUT("tau_f", state.tau_f[0]),
    [VR_MODE] = VAR_INT32_OUTPUT("mode", mode),
    [VR_M] = VAR_PARAMETER("m", RANGE_POSITIVE, link.m),
    [VR_L] = VAR_PARAMETER("l", RANGE_POSITIVE, link.l),
    [VR_LC] = VAR_PARAMETER("lc", RANGE_NONNEGATIVE, link.lc),
    [VR_JC] = VAR_PARAMETER("Jc", RANGE_NONNEGATIVE, link.Jc),
    [VR_G] = VAR_PARAMETER("g", RANGE_ANY, link.g),
    [VR_TAU_C] = VAR_PARAMETER("tau_c", RANGE_NONNEGATIVE, friction.tau_c),
    [VR_D] = VAR_PARAMETER("d", RANGE_NONNEGATIVE, friction.d),
    [VR_PEAK] = VAR_PARAMETER("peak", RANGE_AT_LEAST_ONE, friction.peak),
    [VR_W_STRIBECK] = VAR_PARAMETER("w_stribeck", RANGE_NONNEGATIVE, friction.w_stribeck),
    [VR_Q_START] = VAR_PARAMETER("q_start", RANGE_ANY, q_start),
    [VR_QD_START] = VAR_PARAMETER("qd_start", RANGE_ANY, qd_start),
    [VR_H_MAX] = VAR_PARAMETER("h_max", RANGE_POSITIVE, h_max),
    [VR_J] = VAR_OUTPUT("J", J),
};

void model_set_start_values(ModelData *d)
{
    d->link.m = 1.0;
    d->link.l = 1.0;
    d->link.lc = 1.0;
    d->link.Jc = 0.0;
    d->link.g = 0.0;
    d->friction.tau_c = 5.0;
    d->friction.d = 0.0;
    d->friction.peak = 1.0;
    d->friction.w_stribeck = 0.0;
    d->q_start = 0.0;
    d->qd_start = 0.0;
    d->h_max = 1e-4;
    d->tau = 0.0;
}

int model_check_parameters(const ModelData *d, char *msg, size_t len)
{
    const Link1DOFParams *p = &d->link;
    double J;

    link1dof_mass(p, &d->q_start, &J);

    if (J > 0.0) return 0;
    snprintf(msg, len, "inertia about the joint J = Jc + m*lc^2 = %g must be > 0 (Jc = %g, m = %g, lc = %g)",
             J, p->Jc, p->m, p->lc);
    return 1;
}

static ArmModel arm_model(const ModelData *d)
{
    ArmModel model;

    memset(&model, 0, sizeof model);
    model.n = 1;
    model.params = &d->link;
    model.mass = link1dof_mass;
    model.bias = link1dof_bias;
    model.friction[0] = d->friction;
    model.h_max = d->h_max;
    return model;
}

int model_initialize(ModelData *d, char *msg, size_t len)
{
    const ArmModel model = arm_model(d);

    memset(&d->state, 0, sizeof d->state);
    d->state.q[0] = d->q_start;
    d->state.qd[0] = d->qd_start;
    if (arm_initialize(&model, &d->state, &d->tau, msg, len) != 0) return 1;
    d->mode = (int32_t)d->state.mode[0];
    link1dof_mass(&d->link, d->state.q, &d->J);
    return 0;
}

int model_do_step(ModelData *d, double h, char *msg, size_t len)
{
    const ArmModel model = arm_model(d);

    if (arm_step(&model, &d->state, &d->tau, h, msg, len) != 0) return 1;
    d->mode = (int32_t)d->state.mode[0];
    return 0;
}
