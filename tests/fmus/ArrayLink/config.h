/* config.h -- ArrayLink (test only): ForeignLink (FMI 3.0) with an array parameter: the
 * link's inertia J = (m[1] + m[2] + m[3]) r^2 of three bodies [kg] at r = 1 m. */
#ifndef CONFIG_H
#define CONFIG_H

#include <stdint.h>

#include "arm.h"

#define MODEL_IDENTIFIER "ArrayLink"
#define INSTANTIATION_TOKEN "{5d1e7a3c-8b24-4f0e-a6c9-2e7b9d4f1a83}"

typedef enum {
    VR_TIME,
    VR_TORQUE,
    VR_ANGLE,
    VR_SPEED,
    VR_FRICTION,
    VR_M,
    VR_COULOMB,
    VR_ANGLE0,
    VR_SPEED0,
    VR_FAIL_AT,
    N_VARIABLES
} ValueReference;

typedef struct {
    double m[3];      /* masses at 1 m from the joint [kg] */
    double coulomb;   /* Coulomb friction [mN.m] */
    double angle0;    /* [deg] */
    double speed0;    /* [deg/s] */
    double fail_at;   /* doStep fails from this time on [s]; < 0: never */
    double torque;    /* input [mN.m] */
    double angle;     /* output [deg] */
    double speed;     /* output [deg/s] */
    double friction;  /* output [mN.m] */
    double tau_si;    /* torque in N.m, for arm.c */
    uint64_t steps;   /* steps done (time = steps * h from a start at 0) */
    ArmState state;   /* SI */
} ModelData;

#endif /* CONFIG_H */
