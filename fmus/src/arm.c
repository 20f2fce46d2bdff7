/*
 * arm.c -- hybrid integrator for a rigid arm with BearingFriction-style joint friction.
 *
 * Within one communication step the torque is held. The step is cut into fixed inner
 * steps (k * h_max, the last one ending exactly at h); each inner step is one classic
 * RK4 step of the dynamics of the current friction modes. After each inner step the
 * event functions are checked:
 *   sliding joint i:  g = s_i * qd_i            (velocity reaches zero)
 *   stuck joint i:    g = peak_i tau_c_i - |tau_f_i|   (holding torque reaches break-away)
 * If one has become negative, its root is located on the length tau of the RK4 step
 * taken from the start of the inner step (the RK4 step is a smooth function of tau):
 * Illinois false position with bisection safeguard, down to ARM_EVENT_TOL seconds or an
 * exact zero. The integration stops at the earliest root (the side past the event), a
 * joint whose velocity reached zero gets exactly qd_i = 0, and the modes of all joints at
 * zero velocity are decided together (decide_modes: pivoting on the complementarity
 * problem, see pivot_modes). The rest of the inner step follows.
 *
 * Within a mode the sliding friction uses the mode's sign s_i instead of sgn(qd_i) and
 * exp(-max(s_i qd_i, 0) / w_stribeck) instead of exp(-|qd_i| / w_stribeck): the same
 * values for s_i qd_i >= 0, and a continuous vector field slightly past zero, which the
 * RK4 stages and the root finder need. Past zero the Stribeck term stays at its value at
 * zero (break-away): continuing the exponential there made the friction grow without
 * bound against a velocity that rounding had pushed past zero, which right after a
 * break-away of coupled joints turned into an endless series of events at the same
 * instant (seen on a 6-DOF arm).
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "arm.h"

#define N_MAX ARM_MAX_JOINTS
/* Events allowed in one communication step before giving up (chattering / Zeno):
 * ARM_MAX_EVENTS plus ARM_EVENTS_PER_INNER_STEP per inner step. */
#define ARM_MAX_EVENTS 100
#define ARM_EVENTS_PER_INNER_STEP 4
#define ARM_EVENT_TOL 1e-14     /* event location: width of the final bracket [s] */
#define ARM_ROOT_MAX_ITER 200
#define ARM_STRIBECK_EXP_MAX 0.0 /* clamp of the exponent past zero velocity: flat */
#define ARM_MODE_VIOLATION_TOL 1e-9 /* relative; rounding slack when no mode set is exact */
#define ARM_MAX_INNER_STEPS 1000000000.0
#define ARM_PIVOT_MAX_ITER 64 /* pivots of pivot_modes() before the enumeration decides */

enum {
    ARM_OK = 0,
    ARM_ERR_ARGUMENT,
    ARM_ERR_SINGULAR,
    ARM_ERR_NONFINITE,
    ARM_ERR_NO_MODE,
    ARM_ERR_ZENO
};

typedef struct {
    double q[N_MAX];
    double qd[N_MAX];
} Point;

/* ---------------------------------------------------------------- friction */

static double breakaway(const JointFriction *f)
{
    return f->peak * f->tau_c;
}

/* Friction of a joint sliding in direction s (+1 / -1) at velocity w. */
static double sliding_friction(const JointFriction *f, int s, double w)
{
    double coulomb = f->tau_c;
    if (f->w_stribeck > 0.0) {
        double x = -s * w / f->w_stribeck;
        if (x > ARM_STRIBECK_EXP_MAX) {
            x = ARM_STRIBECK_EXP_MAX;
        }
        coulomb += (f->peak - 1.0) * f->tau_c * exp(x);
    }
    return s * coulomb + f->d * w;
}

/* ---------------------------------------------------------------- linear algebra */

/* Solves A x = b in place (x overwrites b) for symmetric positive definite A (m x m,
 * row-major, overwritten by its Cholesky factor). Nonzero if A is not positive definite. */
static int cholesky_solve(int m, double *A, double *b)
{
    int i, j, k;
    double dmax = 0.0;

    for (i = 0; i < m; ++i) {
        if (fabs(A[i * m + i]) > dmax) {
            dmax = fabs(A[i * m + i]);
        }
    }
    for (j = 0; j < m; ++j) {
        double d = A[j * m + j];
        for (k = 0; k < j; ++k) {
            d -= A[j * m + k] * A[j * m + k];
        }
        if (!(d > 1e-13 * dmax)) { /* also catches NaN */
            return 1;
        }
        A[j * m + j] = sqrt(d);
        for (i = j + 1; i < m; ++i) {
            double s = A[i * m + j];
            for (k = 0; k < j; ++k) {
                s -= A[i * m + k] * A[j * m + k];
            }
            A[i * m + j] = s / A[j * m + j];
        }
    }
    for (i = 0; i < m; ++i) { /* L y = b */
        for (k = 0; k < i; ++k) {
            b[i] -= A[i * m + k] * b[k];
        }
        b[i] /= A[i * m + i];
    }
    for (i = m - 1; i >= 0; --i) { /* L^T x = y */
        for (k = i + 1; k < m; ++k) {
            b[i] -= A[k * m + i] * b[k];
        }
        b[i] /= A[i * m + i];
    }
    return 0;
}

static int all_finite(const double *v, int n)
{
    int i;
    for (i = 0; i < n; ++i) {
        if (!isfinite(v[i])) {
            return 0;
        }
    }
    return 1;
}

/* ---------------------------------------------------------------- dynamics */

/*
 * Dynamics with the joints of mode ARM_STUCK held (qdd_i = 0, tau_f_i the unknown holding
 * torque) and the others sliding in the direction of their mode. With at_breakaway set, a
 * sliding joint at zero velocity gets the break-away friction (used to decide modes).
 */
static int solve_dynamics(const ArmModel *m, const Point *x, const double *tau,
                          const ArmMode *mode, int at_breakaway, double *qdd, double *tau_f)
{
    const int n = m->n;
    double M[N_MAX * N_MAX], h[N_MAX], A[N_MAX * N_MAX], r[N_MAX];
    int idx[N_MAX], nf = 0, a, b, i, j;

    m->mass(m->params, x->q, M);
    m->bias(m->params, x->q, x->qd, h);
    if (!all_finite(M, n * n) || !all_finite(h, n)) {
        return ARM_ERR_NONFINITE;
    }
    for (i = 0; i < n; ++i) {
        qdd[i] = 0.0;
        if (mode[i] == ARM_STUCK) {
            continue;
        }
        idx[nf++] = i;
        tau_f[i] = (at_breakaway && x->qd[i] == 0.0)
                       ? (double)mode[i] * breakaway(&m->friction[i])
                       : sliding_friction(&m->friction[i], (int)mode[i], x->qd[i]);
    }
    for (a = 0; a < nf; ++a) {
        for (b = 0; b < nf; ++b) {
            A[a * nf + b] = M[idx[a] * n + idx[b]];
        }
        r[a] = tau[idx[a]] - h[idx[a]] - tau_f[idx[a]];
    }
    if (cholesky_solve(nf, A, r)) {
        return ARM_ERR_SINGULAR;
    }
    for (a = 0; a < nf; ++a) {
        qdd[idx[a]] = r[a];
    }
    for (i = 0; i < n; ++i) {
        if (mode[i] == ARM_STUCK) {
            double s = tau[i] - h[i];
            for (j = 0; j < n; ++j) {
                s -= M[i * n + j] * qdd[j];
            }
            tau_f[i] = s;
        }
    }
    if (!all_finite(qdd, n) || !all_finite(tau_f, n)) {
        return ARM_ERR_NONFINITE;
    }
    return ARM_OK;
}

/* Full mass matrix positive definite? (The constrained solves only see a sub-matrix.) */
static int check_mass(const ArmModel *m, const Point *x)
{
    double M[N_MAX * N_MAX], b[N_MAX] = {0.0};
    m->mass(m->params, x->q, M);
    if (!all_finite(M, m->n * m->n)) {
        return ARM_ERR_NONFINITE;
    }
    return cholesky_solve(m->n, M, b) ? ARM_ERR_SINGULAR : ARM_OK;
}

static int rk4(const ArmModel *m, const Point *x0, const double *tau, const ArmMode *mode,
               double dt, Point *x1)
{
    static const double c[4] = {0.0, 0.5, 0.5, 1.0};
    static const double w[4] = {1.0, 2.0, 2.0, 1.0};
    const int n = m->n;
    double acc[N_MAX], tf[N_MAX];
    double dq[N_MAX] = {0.0}, dqd[N_MAX] = {0.0};
    Point xs = *x0;
    int stage, i, rc;

    for (stage = 0; stage < 4; ++stage) {
        double vel[N_MAX];
        if (stage > 0) {
            for (i = 0; i < n; ++i) { /* xs = x0 + c dt k_{stage-1} */
                xs.q[i] = x0->q[i] + c[stage] * dt * xs.qd[i];
                xs.qd[i] = x0->qd[i] + c[stage] * dt * acc[i];
            }
        }
        rc = solve_dynamics(m, &xs, tau, mode, 0, acc, tf);
        if (rc) {
            return rc;
        }
        for (i = 0; i < n; ++i) {
            vel[i] = xs.qd[i];
            dq[i] += w[stage] * vel[i];
            dqd[i] += w[stage] * acc[i];
        }
    }
    *x1 = *x0;
    for (i = 0; i < n; ++i) {
        x1->q[i] = x0->q[i] + dt / 6.0 * dq[i];
        x1->qd[i] = x0->qd[i] + dt / 6.0 * dqd[i];
    }
    return (all_finite(x1->q, n) && all_finite(x1->qd, n)) ? ARM_OK : ARM_ERR_NONFINITE;
}

/* ---------------------------------------------------------------- mode decision */

static int popcount(unsigned v)
{
    int c = 0;
    for (; v; v &= v - 1u) {
        ++c;
    }
    return c;
}

/* How far a candidate misses consistency, in N.m (0: consistent). */
static double mode_violation(const ArmModel *m, const Point *x, const ArmMode *mode,
                             const int *zero, int nz, const double *qdd, const double *tau_f)
{
    double M[N_MAX * N_MAX], v = 0.0;
    int k;
    m->mass(m->params, x->q, M);
    for (k = 0; k < nz; ++k) {
        const int i = zero[k];
        double e;
        if (mode[i] == ARM_STUCK) {
            e = fabs(tau_f[i]) - breakaway(&m->friction[i]);
        } else {
            e = -(double)mode[i] * qdd[i] * M[i * m->n + i];
        }
        if (e > v) {
            v = e;
        }
    }
    return v;
}

/*
 * The reference decision by enumeration (what the 2-DOF arm always did; used here when
 * pivot_modes() finds no exact candidate). A joint with qd != 0 slides in the direction of qd.
 * Among the joints at zero velocity (set Z) candidates are tried in a fixed order:
 * stuck subsets S of Z with the most stuck joints first, equal sizes by increasing bit
 * mask (joint order); for each S, the released joints' directions start from the
 * direction of their holding torque with all of Z stuck, then the flips in increasing
 * bit mask. A candidate is accepted when every stuck joint's holding torque is within
 * break-away (|tau_f| <= peak tau_c) and every released joint accelerates in its
 * direction (s qdd >= 0) against break-away friction. The first accepted candidate wins.
 * Because M is positive definite the consistent assignment is unique except at ties,
 * which this order resolves towards sticking. If rounding leaves no candidate exact,
 * the least violating one is taken when its violation is below ARM_MODE_VIOLATION_TOL
 * relative to the torques involved.
 */
static int decide_modes_enumerated(const ArmModel *m, const Point *x, const double *tau, ArmMode *mode)
{
    const int n = m->n;
    double qdd[N_MAX], tf[N_MAX], scale = 0.0, best_v = HUGE_VAL;
    int zero[N_MAX], nat[N_MAX], nz = 0, i, k, nstuck, rc;
    ArmMode best[N_MAX];
    unsigned smask, dmask;

    for (i = 0; i < n; ++i) {
        if (x->qd[i] != 0.0) {
            mode[i] = x->qd[i] > 0.0 ? ARM_FORWARD : ARM_BACKWARD;
        } else {
            zero[nz++] = i;
            mode[i] = ARM_STUCK;
        }
    }
    if (nz == 0) {
        return ARM_OK;
    }
    rc = solve_dynamics(m, x, tau, mode, 1, qdd, tf);
    if (rc) {
        return rc;
    }
    for (k = 0; k < nz; ++k) {
        nat[k] = tf[zero[k]] >= 0.0 ? 1 : -1;
        scale += fabs(tf[zero[k]]) + fabs(tau[zero[k]]) + breakaway(&m->friction[zero[k]]);
    }
    memcpy(best, mode, sizeof best);
    for (nstuck = nz; nstuck >= 0; --nstuck) {
        for (smask = 0; smask < (1u << nz); ++smask) {
            if (popcount(smask) != nstuck) {
                continue;
            }
            for (dmask = 0; dmask < (1u << (nz - nstuck)); ++dmask) {
                int r = 0;
                double v;
                for (k = 0; k < nz; ++k) {
                    if (smask & (1u << k)) {
                        mode[zero[k]] = ARM_STUCK;
                    } else {
                        const int s = (dmask & (1u << r++)) ? -nat[k] : nat[k];
                        mode[zero[k]] = s > 0 ? ARM_FORWARD : ARM_BACKWARD;
                    }
                }
                rc = solve_dynamics(m, x, tau, mode, 1, qdd, tf);
                if (rc) {
                    return rc;
                }
                v = mode_violation(m, x, mode, zero, nz, qdd, tf);
                if (v <= 0.0) {
                    return ARM_OK;
                }
                if (v < best_v) {
                    best_v = v;
                    memcpy(best, mode, sizeof best);
                }
            }
        }
    }
    if (best_v <= ARM_MODE_VIOLATION_TOL * scale) {
        memcpy(mode, best, sizeof best);
        return ARM_OK;
    }
    return ARM_ERR_NO_MODE;
}

/*
 * Decides the modes of the joints at zero velocity (set Z) by principal pivoting on the
 * stick/slip complementarity problem. With the sliding joints' friction known, the
 * accelerations of Z solve a box-constrained LCP: for each joint of Z either it is stuck
 * (qdd_i = 0, holding torque |tau_f_i| <= peak tau_c) or it slides in direction s
 * (tau_f_i = s peak tau_c, s qdd_i >= 0). Its matrix, the Schur complement of M on Z, is
 * positive definite, so the accelerations are unique (they minimise the strictly convex
 * 1/2 qdd'A qdd - b'qdd + sum F_i |qdd_i|), and so is the consistent assignment except at
 * ties (a joint with qdd_i = 0 and |tau_f_i| = F_i exactly, consistent both stuck and
 * sliding): there the joint is taken as stuck, which makes the result the consistent
 * assignment with the most stuck joints, the one decide_modes_enumerated() returns.
 *
 * The pivoting starts from all of Z stuck and, while a joint violates its conditions,
 * changes the one of least index (Murty's least-index rule, finite for P-matrices): a
 * stuck joint whose holding torque exceeds break-away slides in the direction of that
 * torque, a sliding joint that accelerates against its direction sticks. Each pivot is
 * one constrained solve: a few solves instead of up to 3^|Z| for the enumeration. If
 * rounding leaves no exactly consistent assignment (or after ARM_PIVOT_MAX_ITER pivots),
 * the enumeration decides, with its tolerance.
 */
static int pivot_modes(const ArmModel *m, const Point *x, const double *tau, ArmMode *mode)
{
    const int n = m->n;
    double qdd[N_MAX], tf[N_MAX];
    int zero[N_MAX], nz = 0, i, k, iter, rc;

    for (i = 0; i < n; ++i) {
        if (x->qd[i] != 0.0) {
            mode[i] = x->qd[i] > 0.0 ? ARM_FORWARD : ARM_BACKWARD;
        } else {
            zero[nz++] = i;
            mode[i] = ARM_STUCK;
        }
    }
    for (iter = 0; nz > 0 && iter <= ARM_PIVOT_MAX_ITER; ++iter) {
        int flip = -1;
        rc = solve_dynamics(m, x, tau, mode, 1, qdd, tf);
        if (rc) {
            return rc;
        }
        for (k = 0; k < nz && flip < 0; ++k) {
            i = zero[k];
            if (mode[i] == ARM_STUCK ? fabs(tf[i]) > breakaway(&m->friction[i])
                                     : (double)mode[i] * qdd[i] < 0.0) {
                flip = i;
            }
        }
        if (flip < 0) {
            for (k = 0; k < nz; ++k) { /* ties towards sticking */
                if (qdd[zero[k]] == 0.0) {
                    mode[zero[k]] = ARM_STUCK;
                }
            }
            return ARM_OK;
        }
        mode[flip] = mode[flip] != ARM_STUCK ? ARM_STUCK
                                             : (tf[flip] > 0.0 ? ARM_FORWARD : ARM_BACKWARD);
    }
    return nz > 0 ? ARM_ERR_NO_MODE : ARM_OK;
}

/* Modes of all joints: pivot_modes(), the enumeration where it finds no exact answer. */
static int decide_modes(const ArmModel *m, const Point *x, const double *tau, ArmMode *mode)
{
    const int rc = m->enumerate_modes ? ARM_ERR_NO_MODE : pivot_modes(m, x, tau, mode);
    return rc == ARM_ERR_NO_MODE ? decide_modes_enumerated(m, x, tau, mode) : rc;
}

/* ---------------------------------------------------------------- events */

/* Event function of joint i (negative: the event has happened). */
static int event_value(const ArmModel *m, const Point *x, const double *tau, const ArmMode *mode,
                       int i, double *g)
{
    double qdd[N_MAX], tf[N_MAX];
    int rc;
    if (mode[i] != ARM_STUCK) {
        *g = (double)mode[i] * x->qd[i];
        return ARM_OK;
    }
    rc = solve_dynamics(m, x, tau, mode, 0, qdd, tf);
    *g = breakaway(&m->friction[i]) - fabs(tf[i]);
    return rc;
}

/* Event function of joint i after an RK4 step of length t from x0. */
static int event_after(const ArmModel *m, const Point *x0, const double *tau, const ArmMode *mode,
                       int i, double t, double *g)
{
    Point x1;
    int rc = rk4(m, x0, tau, mode, t, &x1);
    return rc ? rc : event_value(m, &x1, tau, mode, i, g);
}

/*
 * Root of the event function of joint i on [0, dt] given g(0) = ga >= 0 > g(dt) = gb (or
 * gb == 0 for a velocity). Returns in *t the end of the final bracket past the event: a
 * velocity at or past zero (g <= 0), a holding torque strictly beyond break-away (g < 0,
 * since at |tau_f| == break-away the joint would still stick and the event recur at once).
 */
static int locate_event(const ArmModel *m, const Point *x0, const double *tau, const ArmMode *mode,
                        int i, double dt, double ga, double gb, double *t)
{
    const int stuck = mode[i] == ARM_STUCK;
    double a = 0.0, b = dt;
    int side = 0, iter, rc;

    if (!stuck && gb == 0.0) {
        *t = dt;
        return ARM_OK;
    }
    if (!stuck && ga == 0.0) {
        /* released at zero velocity and below zero at dt: look for the lobe where the
         * joint moved in its direction first; none (down to ARM_EVENT_TOL) means it did
         * not move at all: event at 0 (integrate() then holds the joint) */
        double c = 0.5 * dt, gc = 0.0;
        while (c > ARM_EVENT_TOL) {
            rc = event_after(m, x0, tau, mode, i, c, &gc);
            if (rc) {
                return rc;
            }
            if (gc > 0.0) {
                break;
            }
            c *= 0.5;
        }
        if (!(gc > 0.0)) {
            *t = 0.0;
            return ARM_OK;
        }
        a = c;
        ga = gc;
    }
    for (iter = 0; iter < ARM_ROOT_MAX_ITER && b - a > ARM_EVENT_TOL; ++iter) {
        double c, gc;
        /* every third iteration bisect: guarantees the bracket shrinks */
        c = (iter % 3 == 2) ? 0.5 * (a + b) : (a * gb - b * ga) / (gb - ga);
        if (!(c > a && c < b)) {
            c = 0.5 * (a + b);
        }
        rc = event_after(m, x0, tau, mode, i, c, &gc);
        if (rc) {
            return rc;
        }
        if (gc == 0.0 && !stuck) {
            b = c;
            break;
        }
        if (gc < 0.0) {
            b = c;
            gb = gc;
            if (side == -1) {
                ga *= 0.5; /* Illinois: the same end kept twice */
            }
            side = -1;
        } else {
            a = c;
            ga = gc;
            if (side == 1) {
                gb *= 0.5;
            }
            side = 1;
        }
    }
    *t = b;
    return ARM_OK;
}

/* Earliest event in the RK4 step x0 -> x1 of length dt: joint in *which (-1: none), time *t;
 * the joints of the bit mask held have no event. */
static int first_event(const ArmModel *m, const Point *x0, const Point *x1, const double *tau,
                       const ArmMode *mode, unsigned held, double dt, int *which, double *t)
{
    int i, rc;
    *which = -1;
    *t = dt;
    for (i = 0; i < m->n; ++i) {
        double g0, g1, ti;
        if (held & (1u << i)) {
            continue; /* held at break-away for this inner step, see integrate() */
        }
        rc = event_value(m, x0, tau, mode, i, &g0);
        if (!rc) {
            rc = event_value(m, x1, tau, mode, i, &g1);
        }
        if (rc) {
            return rc;
        }
        if (!(g1 < 0.0 || (g1 == 0.0 && g0 > 0.0 && mode[i] != ARM_STUCK))) {
            continue;
        }
        if (g0 < 0.0) {
            g0 = 0.0; /* within rounding of the mode decision: the event is now */
        }
        rc = locate_event(m, x0, tau, mode, i, dt, g0, g1, &ti);
        if (rc) {
            return rc;
        }
        if (*which < 0 || ti < *t) {
            *which = i;
            *t = ti;
        }
    }
    return ARM_OK;
}

/* ---------------------------------------------------------------- public API */

static int set_msg(char *msg, size_t len, int rc, const char *where, double t)
{
    static const char *const text[] = {
        "ok",
        "invalid argument",
        "mass matrix not positive definite (singular)",
        "non-finite value in the state or the dynamics",
        "no consistent stick/slip assignment of the friction modes",
        "too many friction events in one step (chattering / Zeno behaviour)"};
    if (msg && len > 0) {
        snprintf(msg, len, "%s: %s (at %.17g s into the step)", where, text[rc], t);
    }
    return rc;
}

static int check_model(const ArmModel *m, char *msg, size_t len, const char *where)
{
    int i;
    const char *bad = NULL;
    if (!m || m->n < 1 || m->n > ARM_MAX_JOINTS || !m->mass || !m->bias) {
        bad = "model: n must be 1..ARM_MAX_JOINTS with mass() and bias() set";
    } else if (!(m->h_max > 0.0) || !isfinite(m->h_max)) {
        bad = "h_max must be positive and finite";
    } else {
        for (i = 0; i < m->n; ++i) {
            const JointFriction *f = &m->friction[i];
            if (!(f->tau_c >= 0.0 && f->d >= 0.0 && f->peak >= 1.0 && f->w_stribeck >= 0.0) ||
                !isfinite(f->tau_c) || !isfinite(f->d) || !isfinite(f->peak) ||
                !isfinite(f->w_stribeck)) {
                bad = "friction: need tau_c >= 0, d >= 0, peak >= 1, w_stribeck >= 0, finite";
            }
        }
    }
    if (bad) {
        if (msg && len > 0) {
            snprintf(msg, len, "%s: %s", where, bad);
        }
        return ARM_ERR_ARGUMENT;
    }
    return ARM_OK;
}

static int check_inputs(const ArmModel *m, const Point *x, const double *tau)
{
    return (all_finite(x->q, m->n) && all_finite(x->qd, m->n) && all_finite(tau, m->n))
               ? ARM_OK
               : ARM_ERR_NONFINITE;
}

/* Writes x, modes and the dynamics at x into s. */
static int finish(const ArmModel *m, const Point *x, const double *tau, const ArmMode *mode,
                  ArmState *s)
{
    double qdd[N_MAX], tf[N_MAX];
    int i, rc = solve_dynamics(m, x, tau, mode, 0, qdd, tf);
    if (rc) {
        return rc;
    }
    for (i = 0; i < m->n; ++i) {
        s->q[i] = x->q[i];
        s->qd[i] = x->qd[i];
        s->qdd[i] = qdd[i];
        s->tau_f[i] = tf[i];
        s->mode[i] = mode[i];
    }
    return ARM_OK;
}

static void load_point(const ArmModel *m, const ArmState *s, Point *x)
{
    int i;
    memset(x, 0, sizeof *x);
    for (i = 0; i < m->n; ++i) {
        x->q[i] = s->q[i];
        x->qd[i] = s->qd[i];
    }
}

int arm_initialize(const ArmModel *model, ArmState *s, const double *tau, char *msg, size_t len)
{
    ArmMode mode[N_MAX];
    Point x;
    int rc = check_model(model, msg, len, "arm_initialize");
    if (rc) {
        return rc;
    }
    load_point(model, s, &x);
    rc = check_inputs(model, &x, tau);
    if (!rc) {
        rc = check_mass(model, &x);
    }
    if (!rc) {
        rc = decide_modes(model, &x, tau, mode);
    }
    if (!rc) {
        rc = finish(model, &x, tau, mode, s);
    }
    return rc ? set_msg(msg, len, rc, "arm_initialize", 0.0) : ARM_OK;
}

/* Number of inner steps: ceil(h / h_max), forgiving rounding of an exact multiple. */
static int inner_steps(double h, double h_max, long *count)
{
    const double r = h / h_max;
    if (!(r < ARM_MAX_INNER_STEPS)) {
        return ARM_ERR_ARGUMENT;
    }
    *count = (long)ceil(r * (1.0 - 1e-12));
    if (*count < 1) {
        *count = 1;
    }
    return ARM_OK;
}

/* Integrates x over [0, h] with tau held; modes decided at the start.
 *
 * A joint released at zero velocity that does not move in its direction at all within
 * the inner step (its velocity event located at 0: its acceleration is zero within
 * rounding, its holding torque at break-away within rounding) is held stuck to the end
 * of the inner step, without a break-away event, and the modes are decided again after
 * it: otherwise the same release and the same event at the same instant would repeat
 * without end. */
static int integrate(const ArmModel *m, Point *x, const double *tau, double h, ArmMode *mode,
                     double *t_fail)
{
    long count, k = 0, events = 0;
    double t = 0.0;
    unsigned held = 0u;
    int rc;

    *t_fail = 0.0;
    rc = inner_steps(h, m->h_max, &count);
    if (!rc) {
        rc = decide_modes(m, x, tau, mode);
    }
    while (!rc && k < count) {
        const double tb = (k + 1 == count) ? h : (double)(k + 1) * m->h_max;
        const double dt = tb - t;
        double te;
        int which;
        Point x1;

        *t_fail = t;
        if (!(dt > 0.0)) {
            t = tb;
            ++k;
            continue;
        }
        rc = rk4(m, x, tau, mode, dt, &x1);
        if (!rc) {
            rc = first_event(m, x, &x1, tau, mode, held, dt, &which, &te);
        }
        if (rc) {
            break;
        }
        if (which < 0) {
            *x = x1;
            t = tb;
            ++k;
            if (held) {
                held = 0u;
                rc = decide_modes(m, x, tau, mode);
            }
            continue;
        }
        if (++events > ARM_MAX_EVENTS + ARM_EVENTS_PER_INNER_STEP * count) {
            rc = ARM_ERR_ZENO;
            break;
        }
        if (te == 0.0 && mode[which] != ARM_STUCK && x->qd[which] == 0.0) {
            mode[which] = ARM_STUCK; /* did not move: held to the end of the inner step */
            held |= 1u << which;
            continue;
        }
        if (te < dt) {
            rc = rk4(m, x, tau, mode, te, &x1);
        }
        if (rc) {
            break;
        }
        if (mode[which] != ARM_STUCK) {
            x1.qd[which] = 0.0;
        }
        *x = x1;
        if (te < dt) {
            t += te;
        } else {
            t = tb;
            ++k;
        }
        *t_fail = t;
        held = 0u;
        rc = decide_modes(m, x, tau, mode);
    }
    return rc;
}

int arm_step(const ArmModel *model, ArmState *s, const double *tau, double h, char *msg, size_t len)
{
    ArmMode mode[N_MAX];
    Point x;
    double t_fail = 0.0;
    int rc = check_model(model, msg, len, "arm_step");
    if (rc) {
        return rc;
    }
    if (!(h > 0.0) || !isfinite(h)) {
        if (msg && len > 0) {
            snprintf(msg, len, "arm_step: step size h = %g must be positive and finite", h);
        }
        return ARM_ERR_ARGUMENT;
    }
    load_point(model, s, &x);
    rc = check_inputs(model, &x, tau);
    if (!rc) {
        rc = check_mass(model, &x);
    }
    if (!rc) {
        rc = integrate(model, &x, tau, h, mode, &t_fail);
    }
    if (!rc) {
        rc = check_mass(model, &x);
    }
    if (!rc) {
        rc = finish(model, &x, tau, mode, s);
    }
    return rc ? set_msg(msg, len, rc, "arm_step", t_fail) : ARM_OK;
}
