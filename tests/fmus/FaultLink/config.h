/* config.h -- FaultLink (test only): a frictionless 1-DOF link, J qdd = tau, that
 * misbehaves as a third-party FMU might: from time fault_at on, doStep segfaults, calls
 * exit(), calls abort(), hangs, or grows its memory fast (parameter fault). With
 * fault_from = n, only the n-th instance and later ones do (counted across processes in
 * the file named by the environment variable FAULTLINK_COUNTER, else in this process). */
#ifndef CONFIG_H
#define CONFIG_H

#define MODEL_IDENTIFIER "FaultLink"
#define INSTANTIATION_TOKEN "{9a4f2c1e-7b3d-4e8a-b6c5-1d2e3f4a5b6c}"

typedef enum {
    VR_TIME, VR_TAU, VR_Q, VR_QD, VR_J, VR_Q_START, VR_QD_START, VR_FAULT, VR_FAULT_AT,
    VR_FAULT_FROM, N_VARIABLES
} ValueReference;

/* Values of the parameter fault. */
enum { FAULT_NONE, FAULT_SEGFAULT, FAULT_EXIT, FAULT_ABORT, FAULT_HANG, FAULT_MEMORY };

typedef struct {
    double J;                  /* inertia [kg.m2] */
    double q_start, qd_start;  /* [rad], [rad/s] */
    double fault;              /* one of FAULT_* */
    double fault_at;           /* [s]; < 0: never */
    double fault_from;         /* first instance number (1, 2, ...) that faults */
    double tau;                /* input [N.m] */
    double q, qd;              /* outputs [rad], [rad/s] */
    double t;                  /* time [s], as steps * h */
    unsigned long steps;
    int instance_number;       /* 1 for the first instance, ... */
} ModelData;

#endif /* CONFIG_H */
