/* config.h -- DCMotor (test only): a vendor's DC motor drive: armature voltage v in,
 * the shaft speed w in (for the back-EMF), current i as state, torque tau = k i out:
 *     L di/dt = v - R i - k w
 * integrated exactly over a step with v and w held. */
#ifndef CONFIG_H
#define CONFIG_H

/* ModelData owns no heap memory: the FMU state is a copy of it (canGetAndSetFMUstate). */
#define MODEL_CAN_GET_AND_SET_STATE

#define MODEL_IDENTIFIER "DCMotor"
#define INSTANTIATION_TOKEN "{4f2c8e71-6b3a-4d95-9e0f-8a1d7c5b2e64}"

typedef enum {
    VR_TIME, VR_V, VR_W, VR_TAU, VR_I, VR_R, VR_L, VR_K, VR_I_START, N_VARIABLES
} ValueReference;

typedef struct {
    double R, L, k;  /* [Ohm], [H], torque constant [N.m/A] */
    double i_start;  /* [A] */
    double v, w;     /* inputs [V], [rad/s] */
    double tau, i;   /* outputs [N.m], [A] */
} ModelData;

#endif /* CONFIG_H */
