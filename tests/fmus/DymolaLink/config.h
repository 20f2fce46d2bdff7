/* config.h -- DymolaLink (test only): the smooth 1-DOF link as Dymola exports it: no start
 * parameters, the states phi and w exposed as locals with initial="exact" (settable before
 * initialization), reset to their modelDescription start values on entering Initialization
 * Mode (so only values set in Initialization Mode count), and the flange torque f taken as
 * the reaction: J der(w) = -f - tau_c tanh(w / w_s) - d w. */
#ifndef CONFIG_H
#define CONFIG_H

#include "smooth_link.h"

#define MODEL_IDENTIFIER "DymolaLink"
#define INSTANTIATION_TOKEN "{2b8e6f14-9a3c-4d07-b5e1-c6f9a0d2e873}"
#define MODEL_ENTER_INITIALIZATION
#define PHI_START 0.5 /* start of phi in the modelDescription [rad] */

typedef enum {
    VR_TIME, VR_F, VR_ANGLE, VR_SPEED, VR_PHI, VR_W, VR_J, VR_TAU_C, VR_W_S, VR_D, VR_H_MAX,
    N_VARIABLES
} ValueReference;

typedef struct {
    SmoothLinkParams p;
    double h_max;        /* largest RK4 step [s] */
    double f;            /* input: reaction torque on the flange [N.m] */
    double angle, speed; /* outputs [rad], [rad/s] */
    double phi, w;       /* states [rad], [rad/s] */
} ModelData;

#endif /* CONFIG_H */
