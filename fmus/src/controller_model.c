/*
 * controller_model.c -- the model callbacks of the controller FMUs (model.h) onto the
 * control law (control_law.h). CONTROLLER_KIND comes from the FMU's config.h.
 *
 * Discrete semantics (direct feedthrough, MODEL_FEEDTHROUGH): tau at t_k is computed from
 * the inputs at t_k when it is read after they were set (model_outputs), before doStep;
 * doStep(t_k, L) commits that step (tau[k], the previous measurements) and leaves tau[k]
 * on the output until inputs are set again.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "model.h"

/* doStep accepts communication steps within this relative distance of L. */
#define STEP_TOLERANCE 1e-9

void model_set_start_values(ModelData *d)
{
    int i;
    d->n = 1;
    d->acceleration = ESTIMATOR_VELOCITY_DIFFERENCE;
    d->measured_velocity = 1;
    d->form = 0;
    d->L = 1e-3;
    d->filter_time_constant = 0.0;
    for (i = 0; i < NJ; ++i) {
        d->Mbar[i * NJ + i] = 1.0;
        d->KD[i] = 20.0;
        d->KP[i] = 100.0;
        d->KI[i] = 100.0;
    }
}

static int kind(const ModelData *d)
{
    if (CONTROLLER_KIND == CONTROL_LAW_TDCIM && d->form == 1) {
        return CONTROL_LAW_TDCIM_COMPACT;
    }
    return CONTROLLER_KIND;
}

static int check_codes(const ModelData *d, char *msg, size_t len)
{
    if (d->n < 1 || d->n > NJ) {
        snprintf(msg, len, "n = %d: expected 1 to %d joints", (int)d->n, NJ);
        return 1;
    }
    if (d->acceleration < 0 || d->acceleration > 2) {
        snprintf(msg, len, "acceleration = %d: expected 0 (velocity_difference), "
                           "1 (position_difference) or 2 (plant)", (int)d->acceleration);
        return 1;
    }
    if (d->measured_velocity != 0 && d->measured_velocity != 1) {
        snprintf(msg, len, "measured_velocity = %d: expected 0 or 1", (int)d->measured_velocity);
        return 1;
    }
    if (d->form != 0 && d->form != 1) {
        snprintf(msg, len, "form = %d: expected 0 (internal model) or 1 (compact)", (int)d->form);
        return 1;
    }
    return 0;
}

static void parameters(const ModelData *d, ControlLawParameters *p)
{
    int i, j, n = d->n;
    memset(p, 0, sizeof *p);
    p->kind = kind(d);
    p->n = n;
    p->Mbar_full = 1; /* a diagonal Mbar gives the same torques bit for bit */
    p->estimator = d->acceleration;
    p->measured_velocity = d->measured_velocity;
    p->measured_acceleration = d->acceleration == ESTIMATOR_PLANT;
    for (i = 0; i < n; ++i) {
        for (j = 0; j < n; ++j) {
            p->Mbar[i * n + j] = d->Mbar[i * NJ + j];
        }
        p->KD[i] = d->KD[i];
        p->KP[i] = d->KP[i];
        p->KI[i] = d->KI[i];
    }
    p->filter_time_constant = d->filter_time_constant;
    p->L = d->L;
}

int model_check_parameters(const ModelData *d, char *msg, size_t len)
{
    ControlLawParameters p;
    ControlLaw law;
    if (check_codes(d, msg, len)) {
        return 1;
    }
    parameters(d, &p);
    return control_law_configure(&law, &p, msg, len);
}

int model_outputs(ModelData *d, char *msg, size_t len)
{
    (void)msg;
    (void)len;
    control_law_torque(&d->law, d->q_d, d->qd_d, d->qdd_d, d->q, d->qd, d->qdd, d->tau);
    return 0;
}

int model_initialize(ModelData *d, char *msg, size_t len)
{
    ControlLawParameters p;
    parameters(d, &p);
    if (control_law_configure(&d->law, &p, msg, len)) {
        return 1;
    }
    return model_outputs(d, msg, len);
}

int model_do_step(ModelData *d, double h, char *msg, size_t len)
{
    if (fabs(h - d->L) > STEP_TOLERANCE * d->L) {
        snprintf(msg, len, "communicationStepSize = %.17g differs from the sample period "
                           "L = %.17g", h, d->L);
        return 1;
    }
    if (!d->law.has_pending) { /* inputs held since the last step: a sample of them */
        model_outputs(d, msg, len);
    }
    control_law_commit(&d->law);
    return 0;
}
