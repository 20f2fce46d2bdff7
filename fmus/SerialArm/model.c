/* model.c -- SerialArm: a serial manipulator read from a URDF (table in chain.c), with
 * exact stick/slip friction on every joint, integrated by arm.c with the dynamics of
 * dynamics.c. The variables (variables.c) and the modelDescriptions are generated. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "model.h"

void model_set_start_values(ModelData *d)
{
    int i;

    d->arm.chain = &SERIAL_CHAIN;
    for (i = 0; i < N_JOINTS; i++) {
        d->friction[i] = SERIAL_START.friction[i];
        d->arm.Jm[i] = SERIAL_START.Jm[i];
        d->arm.N[i] = SERIAL_START.N[i];
        d->q_start[i] = 0.0;
        d->qd_start[i] = 0.0;
        d->tau[i] = 0.0;
    }
    for (i = 0; i < 3; i++) d->arm.g[i] = SERIAL_START.g[i];
    d->arm.m_payload = SERIAL_START.m_payload;
    d->h_max = SERIAL_START.h_max;
}

int model_check_parameters(const ModelData *d, char *msg, size_t len)
{
    (void)d;
    (void)msg;
    (void)len;
    return 0; /* per-variable ranges suffice; a singular M(q) is reported by arm.c */
}

static ArmModel arm_model(const ModelData *d)
{
    ArmModel model;
    int i;

    memset(&model, 0, sizeof model);
    model.n = N_JOINTS;
    model.params = &d->arm;
    model.mass = serial_mass;
    model.bias = serial_bias;
    for (i = 0; i < N_JOINTS; i++) model.friction[i] = d->friction[i];
    model.h_max = d->h_max;
    return model;
}

/* Modes, tip position and mass matrix from the state. */
static void update_outputs(ModelData *d)
{
    int i;

    for (i = 0; i < N_JOINTS; i++) d->mode[i] = (int32_t)d->state.mode[i];
    serial_tip(&d->arm, d->state.q, d->tip);
    serial_mass(&d->arm, d->state.q, d->M);
}

int model_initialize(ModelData *d, char *msg, size_t len)
{
    const ArmModel model = arm_model(d);
    int i;

    d->arm.chain = &SERIAL_CHAIN;
    memset(&d->state, 0, sizeof d->state);
    for (i = 0; i < N_JOINTS; i++) {
        d->state.q[i] = d->q_start[i];
        d->state.qd[i] = d->qd_start[i];
    }
    if (arm_initialize(&model, &d->state, d->tau, msg, len) != 0) return 1;
    update_outputs(d);
    return 0;
}

int model_do_step(ModelData *d, double h, char *msg, size_t len)
{
    const ArmModel model = arm_model(d);

    if (arm_step(&model, &d->state, d->tau, h, msg, len) != 0) return 1;
    update_outputs(d);
    return 0;
}
