/* config.h -- identity, value references and data of the Link1DOF FMU (fmus/VARIABLES.md). */
#ifndef CONFIG_H
#define CONFIG_H

#include <stdint.h>

#include "arm.h"
#include "dynamics.h"

/* ModelData owns no heap memory: the FMU state is a copy of it (canGetAndSetFMUstate). */
#define MODEL_CAN_GET_AND_SET_STATE

#define MODEL_IDENTIFIER "Link1DOF"
#define INSTANTIATION_TOKEN "{6f54710a-a381-42e6-8586-1daf2f0b8663}"

typedef enum {
    VR_TIME,
    VR_TAU,
    VR_Q,
    VR_QD,
    VR_QDD,
    VR_TAU_F,
    VR_MODE,
    VR_M,
    VR_L,
    VR_LC,
    VR_JC,
    VR_G,
    VR_TAU_C,
    VR_D,
    VR_PEAK,
    VR_W_STRIBECK,
    VR_Q_START,
    VR_QD_START,
    VR_H_MAX,
    VR_J,
    N_VARIABLES
} ValueReference;

typedef struct {
    Link1DOFParams link;    /* m, l, lc, Jc, g */
    JointFriction friction; /* tau_c, d, peak, w_stribeck */
    double q_start;         /* [rad] */
    double qd_start;        /* [rad/s] */
    double h_max;           /* [s] */
    double tau;             /* input [N.m] */
    ArmState state;         /* outputs q, qd, qdd, tau_f */
    int32_t mode;           /* output: state.mode[0] as an FMI integer */
    double J;               /* output: inertia about the joint, the 1x1 mass matrix [kg.m2] */
} ModelData;

#endif /* CONFIG_H */
