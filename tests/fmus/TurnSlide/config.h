/* config.h -- TurnSlide (test only): a revolute joint and a prismatic one, uncoupled:
 * a turntable (J der(w) = tau - tau_c tanh(w / w_s)) and a carriage
 * (m der(v) = F - F_c tanh(v / v_s)); torque [N.m] and force [N] in, angle [rad],
 * speed [rad/s], position [mm] and velocity [mm/s] out. */
#ifndef CONFIG_H
#define CONFIG_H

#include "smooth_link.h"

#define MODEL_IDENTIFIER "TurnSlide"
#define INSTANTIATION_TOKEN "{1e7b4c92-8d05-4f3a-b6c1-9a2e5d0f7c43}"

typedef enum {
    VR_TIME, VR_TAU, VR_F, VR_PHI, VR_W, VR_X, VR_V, N_VARIABLES
} ValueReference;

typedef struct {
    SmoothLinkParams turn, slide;
    double tau, F;           /* inputs [N.m], [N] */
    double phi, w, x, v;     /* state and outputs [rad], [rad/s], [m], [m/s] */
    double x_mm, v_mm;       /* outputs [mm], [mm/s] */
} ModelData;

#endif /* CONFIG_H */
