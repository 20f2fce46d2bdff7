/* config.h -- OMLink (test only): the smooth 1-DOF link as OpenModelica exports a
 * Modelica.Mechanics.Rotational model: flange names (M_A, phiA, wA), the radian written as
 * a dimensionless <BaseUnit/>, rad/s as s-1, N.m.s/rad without rad, and a rotation matrix
 * R[i,j] among the outputs. */
#ifndef CONFIG_H
#define CONFIG_H

#include "smooth_link.h"

#define MODEL_IDENTIFIER "OMLink"
#define INSTANTIATION_TOKEN "{7c1f0a52-3d9e-4b61-a8f2-5e0d4c9b1a37}"

typedef enum {
    VR_TIME, VR_M_A, VR_PHI_A, VR_W_A, VR_R11, VR_R12, VR_R21, VR_R22, VR_J, VR_TAU_C,
    VR_W_S, VR_D, VR_PHI_START, VR_W_START, VR_H_MAX, N_VARIABLES
} ValueReference;

typedef struct {
    SmoothLinkParams p;
    double phi_start, w_start; /* [rad], [rad/s] */
    double h_max;              /* largest RK4 step [s] */
    double M_A;                /* input torque [N.m] */
    double phiA, wA;           /* outputs [rad], [rad/s] */
    double R[2][2];            /* rotation matrix of the link, outputs [1] */
} ModelData;

#endif /* CONFIG_H */
