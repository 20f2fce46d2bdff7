/*
 * dynamics.h -- rigid-body dynamics of a serial chain read from a URDF, for arm.h.
 *
 * The chain is a table (SerialChain, generated per URDF into chain.c by
 * tdcim_cosim/experiment/urdfmodel.py): per moving joint its kind, unit axis and origin (the joint
 * frame at q = 0 in the previous body's frame, x_prev = R x + p), and the rigid body it
 * moves (mass, centre of mass and inertia about it, in the joint frame, with every link
 * fixed to it merged in). Joint i rotates its body by q[i] about the axis (revolute) or
 * translates it by q[i] along it (prismatic), as in the URDF.
 *
 * M(q) is computed by the composite rigid body algorithm and the bias torques
 * h(q, qd) = C(q, qd) qd + g(q) by the recursive Newton-Euler algorithm, both in the base
 * frame, O(n^2) and O(n): no symbolic expressions. The reflected rotor inertia
 * Jm N^2 of each joint is added to M[i][i] (pinocchio's "armature"; gyroscopic effects of
 * the rotors are neglected). A payload point mass at the tip frame's origin is added to
 * the last body. Units: revolute joints rad, N.m; prismatic joints m, N.
 */
#ifndef SERIAL_DYNAMICS_H
#define SERIAL_DYNAMICS_H

#include "arm.h"

typedef enum { JOINT_REVOLUTE = 0, JOINT_PRISMATIC = 1 } JointKind;

typedef struct {
    JointKind kind;
    double axis[3];    /* unit axis in the joint frame [1] */
    double R[9];       /* origin rotation, row-major [1] */
    double p[3];       /* origin translation [m] */
    double mass;       /* body mass [kg] */
    double com[3];     /* centre of mass in the joint frame [m] */
    double inertia[9]; /* inertia about the centre of mass, joint-frame axes [kg.m2] */
} SerialJoint;

typedef struct {
    int n;                            /* number of moving joints, 1..ARM_MAX_JOINTS */
    SerialJoint joint[ARM_MAX_JOINTS];
    double tip_R[9];                  /* tip frame in the last body's frame [1] */
    double tip_p[3];                  /* [m] */
} SerialChain;

typedef struct {
    const SerialChain *chain;
    double Jm[ARM_MAX_JOINTS];        /* rotor inertia, motor side [kg.m2] */
    double N[ARM_MAX_JOINTS];         /* gear ratio [1] (prismatic: [rad/m]) */
    double g[3];                      /* gravity in the base frame [m/s2] */
    double m_payload;                 /* point mass at the tip frame's origin [kg] */
} SerialParams;

/* M(q), n x n row-major, reflected rotor inertia on the diagonal; params: SerialParams. */
void serial_mass(const void *params, const double *q, double *M);

/* h(q, qd) = Coriolis + centrifugal + gravity torques; params: SerialParams. */
void serial_bias(const void *params, const double *q, const double *qd, double *h);

/* Inverse dynamics tau = M(q) qdd + h(q, qd) by recursive Newton-Euler (rotor inertia not
 * included; gravity included when with_gravity is nonzero). */
void serial_rnea(const SerialParams *P, const double *q, const double *qd, const double *qdd,
                 int with_gravity, double *tau);

/* Position of the tip frame's origin in the base frame [m]. */
void serial_tip(const SerialParams *P, const double *q, double *p);

#endif /* SERIAL_DYNAMICS_H */
