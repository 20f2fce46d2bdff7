/* config.h -- EulerLink (test only): the smooth 1-DOF link as a tool exports it for
 * co-simulation with a fixed-step explicit solver whose step is the communication step
 * (Simulink's ode1, 20-sim's Euler): q(t+h) = q + h qd, qd(t+h) = qd + h qdd(tau), so a
 * torque reaches the angle one step late; with output_lag = 1 the outputs are also
 * written before the update (one step more). */
#ifndef CONFIG_H
#define CONFIG_H

#include "smooth_link.h"

#define MODEL_IDENTIFIER "EulerLink"
#define INSTANTIATION_TOKEN "{9d4a7c2e-1f58-4e3b-8a6d-0b7e5c3f2a91}"

typedef enum {
    VR_TIME, VR_TAU, VR_Q, VR_QD, VR_J, VR_TAU_C, VR_W_S, VR_Q_START, VR_QD_START,
    VR_OUTPUT_LAG, N_VARIABLES
} ValueReference;

typedef struct {
    SmoothLinkParams p;
    double q_start, qd_start; /* [rad], [rad/s] */
    double output_lag;        /* 0 or 1: outputs written before the update */
    double tau;               /* input [N.m] */
    double q, qd;             /* outputs */
    double x, v;              /* state [rad], [rad/s] */
} ModelData;

#endif /* CONFIG_H */
