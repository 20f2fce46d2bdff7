/*
 * reference_model.c -- the model callbacks of a reference table FMU (made per experiment by
 * tdcim_cosim/experiment/reference_fmu.py): outputs q_d, qd_d, qdd_d at the communication
 * points t_k = t0 + k L, row k of reference_table, exactly as the master's reference block
 * computed them. The generated config.h gives REFERENCE_JOINTS (n), REFERENCE_ROWS, the
 * step L (REFERENCE_STEP) and the start time t0 (REFERENCE_START); table.c the rows
 * (q_d[1..n], qd_d[1..n], qdd_d[1..n] each).
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "model.h"

/* doStep accepts communication steps within this relative distance of L. */
#define STEP_TOLERANCE 1e-9

extern const double reference_table[];

static void load_row(ModelData *d)
{
    const size_t n = REFERENCE_JOINTS;
    const double *row = reference_table + (size_t)d->k * 3 * n;
    memcpy(d->q_d, row, n * sizeof *row);
    memcpy(d->qd_d, row + n, n * sizeof *row);
    memcpy(d->qdd_d, row + 2 * n, n * sizeof *row);
}

void model_set_start_values(ModelData *d)
{
    d->k = 0;
    load_row(d);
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
    d->k = 0;
    load_row(d);
    return 0;
}

int model_do_step(ModelData *d, double h, char *msg, size_t len)
{
    if (fabs(h - REFERENCE_STEP) > STEP_TOLERANCE * REFERENCE_STEP) {
        snprintf(msg, len, "communicationStepSize = %.17g differs from the step of the table "
                           "L = %.17g", h, REFERENCE_STEP);
        return 1;
    }
    if (d->k + 1 >= REFERENCE_ROWS) {
        snprintf(msg, len, "the reference table ends at t = %.17g s (%d rows from t0 = %.17g s)",
                 REFERENCE_START + (REFERENCE_ROWS - 1) * REFERENCE_STEP, (int)REFERENCE_ROWS,
                 REFERENCE_START);
        return 1;
    }
    d->k += 1;
    load_row(d);
    return 0;
}
