/*
 * control_law.h -- the discrete joint-space controllers of the paper in plain C99, written
 * once for the controller FMUs (fmus/Controller) and the native executor:
 *
 *   TDC              eq. (8):   tau[k] = tau[k-1] - Mbar thdd[k-1] + Mbar u_TDC[k]
 *   TDCIM            eqs. (19)-(20), with the internal model G_m = (s^2 + KD s + KP)^-1
 *   TDCIM_COMPACT    eq. (30):  tau[k] = 2 H[k-1] - H[k-2] + Mbar u_TDC[k],
 *                               H[k-1] = tau[k-1] - Mbar thdd[k-1]   (same torques as 19-20)
 *   PD               tau[k] = Mbar u_TDC[k]
 *   PID              tau[k] = Mbar (u_TDC[k] + KI sum_i (q_d[i] - q[i]) L)
 *
 * with u_TDC[k] = qdd_d + KD (qd_d - qd) + KP (q_d - q) (eq. 21), the acceleration estimate
 * thdd[k-1] of eq. (7) (velocity difference, position double difference or the plant's
 * acceleration, optionally through a first-order low-pass filter) and, when the plant gives
 * no velocity, qd[k] = (q[k] - q[k-1]) / L.
 *
 * The floating-point operations are those of the Python controllers (controllers/tde.py,
 * tdc.py, tdcim.py, pid.py, estimators.py) in the same order, so that for a diagonal Mbar
 * the torques are bit-identical to theirs (tests/test_control_law.py). Compile without
 * floating-point contraction (-ffp-contract=off; tdcim_cosim's build does): a fused
 * multiply-add rounds once where Python rounds twice.
 *
 * Discrete semantics: control_law_torque() computes tau[k] from the sample at t_k without
 * changing the committed state (it may be called again with other values at the same t_k);
 * control_law_commit() then stores the step computed last (tau[k], the previous
 * measurements, the estimator and internal-model states). No allocation anywhere.
 */
#ifndef CONTROL_LAW_H
#define CONTROL_LAW_H

#include <stddef.h>

#include "arm.h"

/* Most joints a controller serves: the arm maximum. */
#define CONTROL_LAW_MAX_JOINTS ARM_MAX_JOINTS

typedef enum {
    CONTROL_LAW_TDC = 0,
    CONTROL_LAW_TDCIM = 1,          /* eqs. (19)-(20), explicit internal model */
    CONTROL_LAW_TDCIM_COMPACT = 2,  /* eq. (30) */
    CONTROL_LAW_PD = 3,
    CONTROL_LAW_PID = 4
} ControlLawKind;

typedef enum {
    ESTIMATOR_VELOCITY_DIFFERENCE = 0, /* (qd[k] - qd[k-1]) / L, zero at k = 0 */
    ESTIMATOR_POSITION_DIFFERENCE = 1, /* (q[k] - 2 q[k-1] + q[k-2]) / L^2, zero for k < 2 */
    ESTIMATOR_PLANT = 2                /* the plant's acceleration input qdd at t_k */
} AccelerationEstimator;

/* What configures a controller. Gains are diagonal; Mbar is diagonal (Mbar[i], i < n) or
 * full (Mbar[i * n + j], row-major, when Mbar_full is nonzero). */
typedef struct {
    int kind;                  /* ControlLawKind */
    int n;                     /* joints, 1..CONTROL_LAW_MAX_JOINTS */
    int Mbar_full;             /* 0: diagonal Mbar, 1: full n x n */
    int estimator;             /* AccelerationEstimator */
    int measured_velocity;     /* 1: qd is measured; 0: qd from the angles */
    int measured_acceleration; /* 1: qdd is measured (needed by ESTIMATOR_PLANT) */
    double Mbar[CONTROL_LAW_MAX_JOINTS * CONTROL_LAW_MAX_JOINTS]; /* [kg.m2] */
    double KD[CONTROL_LAW_MAX_JOINTS]; /* [1/s] */
    double KP[CONTROL_LAW_MAX_JOINTS]; /* [1/s2] */
    double KI[CONTROL_LAW_MAX_JOINTS]; /* [1/s3], PID only */
    double filter_time_constant;       /* low-pass on the estimate [s], 0 = off */
    double L;                          /* sample period [s] */
} ControlLawParameters;

/* Everything a step changes (the history after the last committed step). */
typedef struct {
    long k;                                     /* committed steps */
    double tau_prev[CONTROL_LAW_MAX_JOINTS];    /* tau[k-1] [N.m] */
    double H_prev[CONTROL_LAW_MAX_JOINTS];      /* tau[k-2] - Mbar thdd[k-2] (compact) */
    double integral[CONTROL_LAW_MAX_JOINTS];    /* sum of (q_d - q) L [rad.s] (PID) */
    double q_prev[CONTROL_LAW_MAX_JOINTS];      /* q[k-1]: velocity from angles [rad] */
    double qd_prev[CONTROL_LAW_MAX_JOINTS];     /* qd[k-1] in use [rad/s] */
    double q1[CONTROL_LAW_MAX_JOINTS];          /* q[k-1] of the position difference */
    double q2[CONTROL_LAW_MAX_JOINTS];          /* q[k-2] */
    double filtered[CONTROL_LAW_MAX_JOINTS];    /* low-pass state [rad/s2] */
    double theta_m[CONTROL_LAW_MAX_JOINTS];     /* internal model angle [rad] */
    double thd_m[CONTROL_LAW_MAX_JOINTS];       /* and velocity [rad/s] */
    double e_q[CONTROL_LAW_MAX_JOINTS];         /* theta_m - q at k-1 [rad] */
    double e_qd[CONTROL_LAW_MAX_JOINTS];        /* thd_m - qd at k-1 [rad/s] */
    double thdd_m[CONTROL_LAW_MAX_JOINTS];      /* model acceleration at k-1 [rad/s2] */
} ControlLawState;

typedef struct {
    ControlLawParameters p;
    double alpha;            /* L / (filter_time_constant + L) */
    double L2;               /* L^2 [s2] */
    ControlLawState state;   /* committed */
    ControlLawState pending; /* after the step computed last by control_law_torque */
    int has_pending;
} ControlLaw;

/* Checks p and configures c (then reset). Returns 0, or nonzero with a one-line message
 * naming the parameter in msg (size len); c is then unusable. */
int control_law_configure(ControlLaw *c, const ControlLawParameters *p, char *msg, size_t len);

/* Forgets all history: the next step is k = 0. */
void control_law_reset(ControlLaw *c);

/* tau[k] [N.m] (n values) from the sample at t_k: desired angles q_d [rad], velocities
 * qd_d [rad/s], accelerations qdd_d [rad/s2], measured angles q [rad], velocities qd
 * [rad/s] (ignored, may be NULL, unless measured_velocity) and accelerations qdd [rad/s2]
 * (ignored, may be NULL, unless measured_acceleration). Does not commit. */
void control_law_torque(ControlLaw *c, const double *q_d, const double *qd_d,
                        const double *qdd_d, const double *q, const double *qd,
                        const double *qdd, double *tau);

/* Commits the step computed last by control_law_torque (k -> k + 1). Returns 0, or
 * nonzero when no step was computed since the last commit or reset. */
int control_law_commit(ControlLaw *c);

/* Committed steps k (the index of the next sample). */
long control_law_steps(const ControlLaw *c);

/* CONTROL_LAW_MAX_JOINTS and sizeof(ControlLaw), for callers without the header (ctypes). */
int control_law_max_joints(void);
size_t control_law_size(void);

#endif /* CONTROL_LAW_H */
