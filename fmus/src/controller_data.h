/*
 * controller_data.h -- the ModelData of the controller FMUs (TDC, TDCIM, PD, PID): the FMU's
 * parameters and ports, each port with CONTROLLER_JOINTS values of which n are used,
 * and the control law (control_law.h). Included by the generated config.h of each.
 */
#ifndef CONTROLLER_DATA_H
#define CONTROLLER_DATA_H

#include <stdint.h>

#include "control_law.h"

/* Joints of the FMU's ports (generated config.h), at most the control law's maximum;
 * tdcim_cosim/experiment/controller_fmus.py makes it the arm maximum. */
#define NJ CONTROLLER_JOINTS

typedef char controller_joints_fit_the_law[CONTROLLER_JOINTS <= CONTROL_LAW_MAX_JOINTS ? 1 : -1];

typedef struct {
    int32_t n;                   /* joints in use, 1..NJ */
    int32_t acceleration;        /* AccelerationEstimator */
    int32_t measured_velocity;   /* 1: input qd measured; 0: from the angles */
    int32_t form;                /* TDCIM: 0 internal model (19-20), 1 compact (30) */
    double L;                    /* sample period [s] */
    double filter_time_constant; /* [s] */
    double Mbar[NJ * NJ];        /* Mbar[i * NJ + j] [kg.m2] */
    double KD[NJ];               /* [1/s] */
    double KP[NJ];               /* [1/s2] */
    double KI[NJ];               /* [1/s3], PID */
    double q_d[NJ], qd_d[NJ], qdd_d[NJ]; /* inputs: reference [rad], [rad/s], [rad/s2] */
    double q[NJ], qd[NJ], qdd[NJ];       /* inputs: measurements [rad], [rad/s], [rad/s2] */
    double tau[NJ];              /* output: tau[k] [N.m] */
    ControlLaw law;
} ModelData;

#endif /* CONTROLLER_DATA_H */
