/* smooth_link.h -- 1-DOF link with smooth friction, shared by the co-simulation build
 * (SmoothLink, with the project's C layer) and the model-exchange build (SmoothLinkME):
 *
 *     J qdd = tau - tau_c tanh(qd / w_s) - d qd
 */
#ifndef SMOOTH_LINK_H
#define SMOOTH_LINK_H

#include <math.h>

typedef struct {
    double J;     /* inertia [kg.m2], > 0 */
    double tau_c; /* friction torque at |qd| >> w_s [N.m] */
    double w_s;   /* velocity of the tanh transition [rad/s], > 0 */
    double d;     /* viscous friction [N.m.s/rad] */
} SmoothLinkParams;

static inline double smooth_link_qdd(const SmoothLinkParams *p, double tau, double qd)
{
    return (tau - p->tau_c * tanh(qd / p->w_s) - p->d * qd) / p->J;
}

/* Advances q [rad], qd [rad/s] by h [s] with tau [N.m] held: classical RK4 with steps
 * of at most h_max [s]. Returns 0, or 1 when the state is not finite. */
static inline int smooth_link_rk4(const SmoothLinkParams *p, double tau, double h, double h_max,
                                  double *q, double *qd)
{
    const int n = (int)ceil(h / h_max - 1e-9);
    const double dt = h / n;
    int i;

    for (i = 0; i < n; i++) {
        const double k1q = *qd, k1v = smooth_link_qdd(p, tau, *qd);
        const double k2q = *qd + 0.5 * dt * k1v, k2v = smooth_link_qdd(p, tau, k2q);
        const double k3q = *qd + 0.5 * dt * k2v, k3v = smooth_link_qdd(p, tau, k3q);
        const double k4q = *qd + dt * k3v, k4v = smooth_link_qdd(p, tau, k4q);
        *q += dt / 6.0 * (k1q + 2.0 * k2q + 2.0 * k3q + k4q);
        *qd += dt / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
    }
    return isfinite(*q) && isfinite(*qd) ? 0 : 1;
}

#endif /* SMOOTH_LINK_H */
