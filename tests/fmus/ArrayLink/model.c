/* model.c -- ArrayLink (test only): ForeignLink with J = m[1] + m[2] + m[3] [kg.m2]. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "model.h"

#define DEG_PER_RAD (180.0 / 3.14159265358979323846)

const VariableInfo model_variables[N_VARIABLES] = {
    [VR_TIME] = VAR_TIME,
    [VR_TORQUE] = VAR_INPUT("joint.torque", torque),
    [VR_ANGLE] = VAR_OUTPUT("joint.angle", angle),
    [VR_SPEED] = VAR_OUTPUT("joint.speed", speed),
    [VR_FRICTION] = VAR_OUTPUT("joint.friction", friction),
    [VR_M] = VAR_ARRAY_PARAMETER("m", RANGE_NONNEGATIVE, m, 3),
    [VR_COULOMB] = VAR_PARAMETER("coulomb", RANGE_NONNEGATIVE, coulomb),
    [VR_ANGLE0] = VAR_PARAMETER("angle0", RANGE_ANY, angle0),
    [VR_SPEED0] = VAR_PARAMETER("speed0", RANGE_ANY, speed0),
    [VR_FAIL_AT] = VAR_PARAMETER("fail_at", RANGE_ANY, fail_at),
};

void model_set_start_values(ModelData *d)
{
    d->m[0] = d->m[1] = d->m[2] = 1.0;
    d->coulomb = 5000.0;
    d->angle0 = 0.0;
    d->speed0 = 0.0;
    d->fail_at = -1.0;
    d->torque = 0.0;
}

int model_check_parameters(const ModelData *d, char *msg, size_t len)
{
    if (d->m[0] + d->m[1] + d->m[2] > 0.0) return 0;
    snprintf(msg, len, "m: the masses must not all be 0");
    return 1;
}

static void mass(const void *params, const double *q, double *M)
{
    (void)q;
    M[0] = ((const ModelData *)params)->m[0] + ((const ModelData *)params)->m[1]
           + ((const ModelData *)params)->m[2];
}

static void bias(const void *params, const double *q, const double *qd, double *h)
{
    (void)params;
    (void)q;
    (void)qd;
    h[0] = 0.0;
}

static ArmModel arm_model(const ModelData *d)
{
    ArmModel model;

    memset(&model, 0, sizeof model);
    model.n = 1;
    model.params = d;
    model.mass = mass;
    model.bias = bias;
    model.friction[0].tau_c = 1e-3 * d->coulomb;
    model.friction[0].peak = 1.0;
    model.h_max = 1e-4;
    return model;
}

static void outputs(ModelData *d)
{
    d->angle = d->state.q[0] * DEG_PER_RAD;
    d->speed = d->state.qd[0] * DEG_PER_RAD;
    d->friction = 1e3 * d->state.tau_f[0];
}

int model_initialize(ModelData *d, char *msg, size_t len)
{
    const ArmModel model = arm_model(d);

    memset(&d->state, 0, sizeof d->state);
    d->state.q[0] = d->angle0 / DEG_PER_RAD;
    d->state.qd[0] = d->speed0 / DEG_PER_RAD;
    d->tau_si = 1e-3 * d->torque;
    d->steps = 0;
    if (arm_initialize(&model, &d->state, &d->tau_si, msg, len) != 0) return 1;
    outputs(d);
    return 0;
}

int model_do_step(ModelData *d, double h, char *msg, size_t len)
{
    const ArmModel model = arm_model(d);
    const double t = (double)d->steps * h;

    if (d->fail_at >= 0.0 && t >= d->fail_at - 1e-3 * h) {
        snprintf(msg, len, "simulated solver failure at t = %g s (fail_at = %g s)", t, d->fail_at);
        return 1;
    }
    d->tau_si = 1e-3 * d->torque;
    if (arm_step(&model, &d->state, &d->tau_si, h, msg, len) != 0) return 1;
    d->steps++;
    outputs(d);
    return 0;
}
