/*
 * arm.h -- rigid n-joint arm with Modelica BearingFriction-style friction on every joint.
 *
 * The hybrid integrator shared by the robot plant models (Link1DOF, Scara2DOF, SerialArm).
 * A model supplies only its mass matrix M(q) and its bias torques h(q, qd)
 * (Coriolis, centrifugal, gravity); arm_step() integrates
 *
 *     M(q) qdd + h(q, qd) + tau_f = tau          (tau held over the step)
 *
 * over one communication step, locating velocity reversals and stick / break-away
 * instants inside the step, with the stick/slip decision made for all joints together.
 *
 * Friction on joint i (semantics of Modelica.Mechanics.Rotational.Components.BearingFriction,
 * modes forward / stuck / backward):
 *   sliding (w != 0):  tau_f = sgn(w) * (tau_c + (peak - 1) tau_c exp(-|w| / w_stribeck)) + d w
 *                      (the exponential term is absent when w_stribeck == 0)
 *   stuck   (w == 0):  tau_f is whatever torque keeps qdd_i = 0, as long as
 *                      |tau_f| <= peak * tau_c (break-away torque); beyond it the joint slips.
 */
#ifndef ARM_H
#define ARM_H

#include <stddef.h>

#define ARM_MAX_JOINTS 8

typedef enum { ARM_BACKWARD = -1, ARM_STUCK = 0, ARM_FORWARD = 1 } ArmMode;

typedef struct {
    double tau_c;      /* Coulomb friction torque [N.m], >= 0 */
    double d;          /* viscous friction coefficient [N.m.s/rad], >= 0 */
    double peak;       /* break-away torque / Coulomb torque [1], >= 1 */
    double w_stribeck; /* Stribeck velocity [rad/s], >= 0; 0 means no Stribeck decay */
} JointFriction;

typedef struct {
    int n;                /* number of joints, 1..ARM_MAX_JOINTS */
    const void *params;   /* model parameters, passed back to mass() and bias() */
    /* mass matrix M(q), row-major M[i*n + j] [kg.m2] */
    void (*mass)(const void *params, const double *q, double *M);
    /* bias torques h(q, qd) = Coriolis + centrifugal + gravity [N.m] */
    void (*bias)(const void *params, const double *q, const double *qd, double *h);
    JointFriction friction[ARM_MAX_JOINTS];
    double h_max;         /* largest inner integration step [s], > 0 */
    int enumerate_modes;  /* nonzero: decide stick/slip by enumerating all stuck sets (the
                             reference for tests); 0: by pivoting (the same answer) */
} ArmModel;

typedef struct {
    double q[ARM_MAX_JOINTS];     /* joint angles [rad] */
    double qd[ARM_MAX_JOINTS];    /* joint velocities [rad/s] */
    double qdd[ARM_MAX_JOINTS];   /* joint accelerations at the current time [rad/s2] */
    double tau_f[ARM_MAX_JOINTS]; /* friction torques at the current time [N.m] */
    ArmMode mode[ARM_MAX_JOINTS];
} ArmState;

/* Sets the modes from q, qd and the applied torque tau [N.m] (a joint at rest with
 * |holding torque| <= break-away is stuck) and computes qdd and tau_f.
 * Returns 0, or nonzero with a message in msg (size len) on non-finite values. */
int arm_initialize(const ArmModel *model, ArmState *s, const double *tau, char *msg, size_t len);

/* Advances the state by h [s] with tau [N.m] held constant. On return qdd and tau_f
 * are those at the end of the step. Returns 0, or nonzero with a message in msg
 * (non-finite state, singular mass matrix, ...); the state is then unchanged. */
int arm_step(const ArmModel *model, ArmState *s, const double *tau, double h, char *msg, size_t len);

#endif /* ARM_H */
