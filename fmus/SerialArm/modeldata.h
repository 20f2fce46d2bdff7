/*
 * modeldata.h -- the data of a SerialArm FMU (included by the generated config.h after
 * N_JOINTS and the value references). The chain table SERIAL_CHAIN and the parameters'
 * start values SERIAL_START are generated per URDF into chain.c.
 */
#ifndef SERIAL_MODELDATA_H
#define SERIAL_MODELDATA_H

#include <stdint.h>

#include "arm.h"
#include "dynamics.h"

/* Start values of the parameters (from the URDF and the joints file). */
typedef struct {
    JointFriction friction[N_JOINTS]; /* tau_c, d, peak, w_stribeck */
    double Jm[N_JOINTS];              /* [kg.m2] */
    double N[N_JOINTS];               /* [1] or [rad/m] */
    double g[3];                      /* [m/s2] */
    double m_payload;                 /* [kg] */
    double h_max;                     /* [s] */
} SerialStart;

extern const SerialChain SERIAL_CHAIN;
extern const SerialStart SERIAL_START;

typedef struct {
    SerialParams arm;                 /* chain, Jm, N, g, m_payload */
    JointFriction friction[N_JOINTS]; /* tau_c, d, peak, w_stribeck */
    double q_start[N_JOINTS];         /* [rad] or [m] */
    double qd_start[N_JOINTS];        /* [rad/s] or [m/s] */
    double h_max;                     /* [s] */
    double tau[N_JOINTS];             /* inputs [N.m] or [N] */
    ArmState state;                   /* outputs q, qd, qdd, tau_f */
    int32_t mode[N_JOINTS];           /* outputs: state.mode as FMI integers */
    double tip[3];                    /* outputs: tip position in the base frame [m] */
    double M[N_JOINTS * N_JOINTS];    /* output: mass matrix, row-major */
} ModelData;

#endif /* SERIAL_MODELDATA_H */
