/*
 * control_law.c -- TDC, TDCIM, PD and PID with their acceleration estimators
 * (control_law.h). Each expression is written as in the Python controllers, operand for
 * operand and left to right, so that the rounding is the same:
 *   u_pd             controllers/tde.py   JointSpaceController.u_pd
 *   estimate         controllers/estimators.py  AccelerationEstimator.update and _raw
 *   velocity         controllers/estimators.py  VelocityFromPosition.update
 *   the laws         controllers/tdc.py, tdcim.py, pid.py  _law
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "control_law.h"

#define N_MAX CONTROL_LAW_MAX_JOINTS

/* ---------------------------------------------------------------- parameters */

static int fail(char *msg, size_t len, const char *text)
{
    if (msg != NULL && len > 0) {
        snprintf(msg, len, "%s", text);
    }
    return 1;
}

static int check_positive(const double *v, int n, const char *name, char *msg, size_t len)
{
    int j;
    for (j = 0; j < n; ++j) {
        if (!(isfinite(v[j]) && v[j] > 0.0)) {
            if (msg != NULL && len > 0) {
                snprintf(msg, len, "%s[%d]: expected a positive finite value, got %g", name,
                         j + 1, v[j]);
            }
            return 1;
        }
    }
    return 0;
}

static int check_full_mbar(const ControlLawParameters *p, char *msg, size_t len)
{
    int i, j, n = p->n;
    for (i = 0; i < n; ++i) {
        for (j = 0; j < n; ++j) {
            if (!isfinite(p->Mbar[i * n + j])) {
                if (msg != NULL && len > 0) {
                    snprintf(msg, len, "Mbar[%d,%d]: expected a finite value, got %g", i + 1,
                             j + 1, p->Mbar[i * n + j]);
                }
                return 1;
            }
        }
        if (!(p->Mbar[i * n + i] > 0.0)) {
            if (msg != NULL && len > 0) {
                snprintf(msg, len, "Mbar[%d,%d]: expected a positive diagonal value, got %g",
                         i + 1, i + 1, p->Mbar[i * n + i]);
            }
            return 1;
        }
    }
    return 0;
}

static int check_parameters(const ControlLawParameters *p, char *msg, size_t len)
{
    if (p->kind < CONTROL_LAW_TDC || p->kind > CONTROL_LAW_PID) {
        return fail(msg, len, "kind: expected 0 (TDC), 1 (TDCIM), 2 (TDCIM compact), 3 (PD) "
                              "or 4 (PID)");
    }
    if (p->n < 1 || p->n > N_MAX) {
        if (msg != NULL && len > 0) {
            snprintf(msg, len, "n: expected 1 to %d joints, got %d", N_MAX, p->n);
        }
        return 1;
    }
    if (p->estimator < ESTIMATOR_VELOCITY_DIFFERENCE || p->estimator > ESTIMATOR_PLANT) {
        return fail(msg, len, "estimator: expected 0 (velocity_difference), "
                              "1 (position_difference) or 2 (plant)");
    }
    if (p->estimator == ESTIMATOR_PLANT && !p->measured_acceleration) {
        return fail(msg, len, "estimator: 'plant' needs the plant's acceleration qdd, "
                              "which is not measured");
    }
    if (!(isfinite(p->L) && p->L > 0.0)) {
        return fail(msg, len, "L: expected a positive finite sample period [s]");
    }
    if (!(isfinite(p->filter_time_constant) && p->filter_time_constant >= 0.0)) {
        return fail(msg, len, "filter_time_constant: expected a finite value >= 0 s");
    }
    if (p->Mbar_full ? check_full_mbar(p, msg, len) : check_positive(p->Mbar, p->n, "Mbar", msg, len)) {
        return 1;
    }
    if (check_positive(p->KD, p->n, "KD", msg, len) || check_positive(p->KP, p->n, "KP", msg, len)) {
        return 1;
    }
    return p->kind == CONTROL_LAW_PID ? check_positive(p->KI, p->n, "KI", msg, len) : 0;
}

int control_law_configure(ControlLaw *c, const ControlLawParameters *p, char *msg, size_t len)
{
    if (check_parameters(p, msg, len)) {
        return 1;
    }
    c->p = *p;
    c->alpha = p->L / (p->filter_time_constant + p->L);
    c->L2 = pow(p->L, 2.0); /* as Python's period**2 */
    control_law_reset(c);
    return 0;
}

void control_law_reset(ControlLaw *c)
{
    memset(&c->state, 0, sizeof c->state);
    memset(&c->pending, 0, sizeof c->pending);
    c->has_pending = 0;
}

long control_law_steps(const ControlLaw *c)
{
    return c->state.k;
}

int control_law_max_joints(void)
{
    return N_MAX;
}

size_t control_law_size(void)
{
    return sizeof(ControlLaw);
}

int control_law_commit(ControlLaw *c)
{
    if (!c->has_pending) {
        return 1;
    }
    c->state = c->pending;
    c->has_pending = 0;
    return 0;
}

/* ---------------------------------------------------------------- measurements */

/* The velocity in use qd[k]: measured, or (q[k] - q[k-1]) / L (zero at k = 0). */
static void velocity(const ControlLaw *c, ControlLawState *s, const double *q,
                     const double *qd_measured, double *qd)
{
    int j;
    if (c->p.measured_velocity) {
        memcpy(qd, qd_measured, (size_t)c->p.n * sizeof *qd);
        return;
    }
    for (j = 0; j < c->p.n; ++j) {
        double prev = s->k == 0 ? q[j] : s->q_prev[j];
        qd[j] = (q[j] - prev) / c->p.L;
        s->q_prev[j] = q[j];
    }
}

/* The raw estimate of thdd[k-1], updating the estimator's history in s. */
static void raw_estimate(const ControlLaw *c, ControlLawState *s, const double *q,
                         const double *qd, const double *qdd, double *raw)
{
    int j, n = c->p.n;
    switch (c->p.estimator) {
    case ESTIMATOR_PLANT:
        memcpy(raw, qdd, (size_t)n * sizeof *raw);
        break;
    case ESTIMATOR_POSITION_DIFFERENCE:
        for (j = 0; j < n; ++j) {
            raw[j] = s->k < 2 ? 0.0 : (q[j] - 2.0 * s->q1[j] + s->q2[j]) / c->L2;
            s->q2[j] = s->q1[j];
            s->q1[j] = q[j];
        }
        break;
    default: /* ESTIMATOR_VELOCITY_DIFFERENCE */
        for (j = 0; j < n; ++j) {
            double prev = s->k == 0 ? qd[j] : s->qd_prev[j];
            raw[j] = (qd[j] - prev) / c->p.L;
            s->qd_prev[j] = qd[j];
        }
        break;
    }
}

/* thdd[k-1] [rad/s2]: the raw estimate, low-pass filtered when a time constant is set
 * (the filter starts at the first raw value). */
static void estimate(const ControlLaw *c, ControlLawState *s, const double *q,
                     const double *qd, const double *qdd, double *thdd)
{
    int j;
    raw_estimate(c, s, q, qd, qdd, thdd);
    if (!(c->p.filter_time_constant > 0.0)) {
        return;
    }
    for (j = 0; j < c->p.n; ++j) {
        if (s->k == 0) {
            s->filtered[j] = thdd[j];
        } else {
            s->filtered[j] = s->filtered[j] + c->alpha * (thdd[j] - s->filtered[j]);
        }
        thdd[j] = s->filtered[j];
    }
}

/* ---------------------------------------------------------------- laws */

/* (Mbar x)_i: Mbar[i] x[i] for a diagonal Mbar, the row sum left to right for a full one. */
static double mbar_times(const ControlLaw *c, int i, const double *x)
{
    int j, n = c->p.n;
    double sum;
    if (!c->p.Mbar_full) {
        return c->p.Mbar[i] * x[i];
    }
    sum = c->p.Mbar[i * n] * x[0];
    for (j = 1; j < n; ++j) {
        sum += c->p.Mbar[i * n + j] * x[j];
    }
    return sum;
}

/* u_TDC[k] of eq. (21): qdd_d + KD (qd_d - qd) + KP (q_d - q) [rad/s2]. */
static void u_pd(const ControlLaw *c, const double *q_d, const double *qd_d, const double *qdd_d,
                 const double *q, const double *qd, double *u)
{
    int j;
    for (j = 0; j < c->p.n; ++j) {
        u[j] = qdd_d[j] + c->p.KD[j] * (qd_d[j] - qd[j]) + c->p.KP[j] * (q_d[j] - q[j]);
    }
}

/* Eq. (8). */
static void law_tdc(const ControlLaw *c, ControlLawState *s, const double *u,
                    const double *thdd, double *tau)
{
    int j;
    for (j = 0; j < c->p.n; ++j) {
        double H_hat = s->tau_prev[j] - mbar_times(c, j, thdd);
        tau[j] = H_hat + mbar_times(c, j, u);
    }
}

/* Eq. (30). */
static void law_tdcim_compact(const ControlLaw *c, ControlLawState *s, const double *u,
                              const double *thdd, double *tau)
{
    int j;
    for (j = 0; j < c->p.n; ++j) {
        double H_prev = s->tau_prev[j] - mbar_times(c, j, thdd);
        tau[j] = 2.0 * H_prev - s->H_prev[j] + mbar_times(c, j, u);
        s->H_prev[j] = H_prev;
    }
}

/* Eqs. (19)-(20); the internal model is advanced by semi-implicit Euler at L. */
static void law_tdcim(const ControlLaw *c, ControlLawState *s, const double *q_d,
                      const double *qd_d, const double *qdd_d, const double *q,
                      const double *qd, const double *thdd, double *tau)
{
    int j, n = c->p.n;
    double L = c->p.L, u[N_MAX];
    if (s->k == 0) { /* the model starts at the plant, no IMC feedback yet */
        for (j = 0; j < n; ++j) {
            s->theta_m[j] = q[j];
            s->thd_m[j] = qd[j];
            s->e_q[j] = 0.0;
            s->e_qd[j] = 0.0;
            s->thdd_m[j] = thdd[j];
        }
    }
    for (j = 0; j < n; ++j) {
        double KD = c->p.KD[j], KP = c->p.KP[j];
        double theta_delta = q_d[j] + s->e_q[j]; /* eq. (19) */
        double thd_delta = qd_d[j] + s->e_qd[j];
        double thdd_delta = qdd_d[j] + (s->thdd_m[j] - thdd[j]);
        double v_delta, thdd_m;
        u[j] = thdd_delta + KD * (thd_delta - qd[j]) + KP * (theta_delta - q[j]);
        /* internal model G_m driven by v_delta: the signals at k, then advance to k+1 */
        v_delta = thdd_delta + KD * thd_delta + KP * theta_delta;
        thdd_m = v_delta - KD * s->thd_m[j] - KP * s->theta_m[j];
        s->e_q[j] = s->theta_m[j] - q[j];
        s->e_qd[j] = s->thd_m[j] - qd[j];
        s->thdd_m[j] = thdd_m;
        s->thd_m[j] = s->thd_m[j] + L * thdd_m;
        s->theta_m[j] = s->theta_m[j] + L * s->thd_m[j];
    }
    for (j = 0; j < n; ++j) { /* eq. (20) */
        tau[j] = s->tau_prev[j] - mbar_times(c, j, thdd) + mbar_times(c, j, u);
    }
}

static void law_pd(const ControlLaw *c, const double *u, double *tau)
{
    int j;
    for (j = 0; j < c->p.n; ++j) {
        tau[j] = mbar_times(c, j, u);
    }
}

static void law_pid(const ControlLaw *c, ControlLawState *s, const double *q_d,
                    const double *q, const double *u, double *tau)
{
    int j, n = c->p.n;
    double w[N_MAX];
    for (j = 0; j < n; ++j) {
        s->integral[j] = s->integral[j] + (q_d[j] - q[j]) * c->p.L;
        w[j] = u[j] + c->p.KI[j] * s->integral[j];
    }
    for (j = 0; j < n; ++j) {
        tau[j] = mbar_times(c, j, w);
    }
}

void control_law_torque(ControlLaw *c, const double *q_d, const double *qd_d,
                        const double *qdd_d, const double *q, const double *qd,
                        const double *qdd, double *tau)
{
    ControlLawState *s = &c->pending;
    double qd_use[N_MAX], thdd[N_MAX], u[N_MAX];
    int n = c->p.n;

    *s = c->state;
    velocity(c, s, q, qd, qd_use);
    estimate(c, s, q, qd_use, qdd, thdd);
    if (c->p.kind == CONTROL_LAW_TDCIM) {
        law_tdcim(c, s, q_d, qd_d, qdd_d, q, qd_use, thdd, tau);
    } else {
        u_pd(c, q_d, qd_d, qdd_d, q, qd_use, u);
        switch (c->p.kind) {
        case CONTROL_LAW_TDC:
            law_tdc(c, s, u, thdd, tau);
            break;
        case CONTROL_LAW_TDCIM_COMPACT:
            law_tdcim_compact(c, s, u, thdd, tau);
            break;
        case CONTROL_LAW_PD:
            law_pd(c, u, tau);
            break;
        default: /* CONTROL_LAW_PID */
            law_pid(c, s, q_d, q, u, tau);
            break;
        }
    }
    memcpy(s->tau_prev, tau, (size_t)n * sizeof *tau);
    s->k = c->state.k + 1;
    c->has_pending = 1;
}
