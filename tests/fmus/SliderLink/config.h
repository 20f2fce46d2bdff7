/* config.h -- SliderLink (test only): a prismatic joint, a carriage of mass m on a rail
 * with smooth friction: m der(v) = F - F_c tanh(v / v_s); force [N] in, position [m] and
 * velocity [m/s] out. */
#ifndef CONFIG_H
#define CONFIG_H

#include "smooth_link.h"

#define MODEL_IDENTIFIER "SliderLink"
#define INSTANTIATION_TOKEN "{6a3e9d05-2c71-4b8f-a4e6-1d0f7b9c5e28}"

typedef enum {
    VR_TIME, VR_F, VR_X, VR_V, VR_M, VR_F_C, VR_V_S, VR_X_START, VR_V_START, N_VARIABLES
} ValueReference;

typedef struct {
    SmoothLinkParams p;       /* J: the mass [kg], tau_c: F_c [N], w_s: v_s [m/s] */
    double x_start, v_start;  /* [m], [m/s] */
    double F;                 /* input [N] */
    double x, v;              /* outputs [m], [m/s] */
} ModelData;

#endif /* CONFIG_H */
