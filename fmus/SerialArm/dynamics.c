/* dynamics.c -- CRBA and RNEA over the table of a serial chain; see dynamics.h. */
#include <math.h>
#include <string.h>

#include "dynamics.h"

#define N_MAX ARM_MAX_JOINTS

/* The chain at q, in the base frame: per body its rotation, joint origin, joint axis,
 * mass, centre of mass and inertia about it (payload merged into the last body). */
typedef struct {
    double R[N_MAX][9];
    double p[N_MAX][3];
    double z[N_MAX][3];
    double m[N_MAX];
    double c[N_MAX][3];
    double I[N_MAX][9];
    double tip[3];
} Frames;

static void mat_mul(const double *A, const double *B, double *C) /* C = A B, 3x3 */
{
    int i, j;
    for (i = 0; i < 3; ++i) {
        for (j = 0; j < 3; ++j) {
            C[3 * i + j] = A[3 * i] * B[j] + A[3 * i + 1] * B[3 + j] + A[3 * i + 2] * B[6 + j];
        }
    }
}

static void mat_vec(const double *A, const double *x, double *y) /* y = A x */
{
    int i;
    for (i = 0; i < 3; ++i) y[i] = A[3 * i] * x[0] + A[3 * i + 1] * x[1] + A[3 * i + 2] * x[2];
}

static void cross(const double *a, const double *b, double *c)
{
    const double c0 = a[1] * b[2] - a[2] * b[1];
    const double c1 = a[2] * b[0] - a[0] * b[2];
    const double c2 = a[0] * b[1] - a[1] * b[0];
    c[0] = c0;
    c[1] = c1;
    c[2] = c2;
}

static double dot(const double *a, const double *b)
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* R = I + sin(q) K + (1 - cos q) K^2 with K the cross-product matrix of the unit axis a. */
static void axis_rotation(const double *a, double q, double *R)
{
    const double s = sin(q), v = 1.0 - cos(q);
    R[0] = 1.0 - v * (a[1] * a[1] + a[2] * a[2]);
    R[4] = 1.0 - v * (a[0] * a[0] + a[2] * a[2]);
    R[8] = 1.0 - v * (a[0] * a[0] + a[1] * a[1]);
    R[1] = -s * a[2] + v * a[0] * a[1];
    R[3] = s * a[2] + v * a[0] * a[1];
    R[2] = s * a[1] + v * a[0] * a[2];
    R[6] = -s * a[1] + v * a[0] * a[2];
    R[5] = -s * a[0] + v * a[1] * a[2];
    R[7] = s * a[0] + v * a[1] * a[2];
}

/* I_world = R I R^T */
static void rotate_inertia(const double *R, const double *I, double *out)
{
    double RI[9], Rt[9];
    int i, j;
    for (i = 0; i < 3; ++i) {
        for (j = 0; j < 3; ++j) Rt[3 * i + j] = R[3 * j + i];
    }
    mat_mul(R, I, RI);
    mat_mul(RI, Rt, out);
}

/* Adds a point mass mp at x to body (m, c, I); the inertia stays about the new centre. */
static void add_point_mass(double *m, double *c, double *I, double mp, const double *x)
{
    const double total = *m + mp;
    double cn[3], a[3], b[3];
    int i, j;
    if (!(mp > 0.0)) return;
    for (i = 0; i < 3; ++i) {
        cn[i] = (*m * c[i] + mp * x[i]) / total;
        a[i] = c[i] - cn[i];
        b[i] = x[i] - cn[i];
    }
    for (i = 0; i < 3; ++i) {
        for (j = 0; j < 3; ++j) {
            const double e = i == j ? 1.0 : 0.0;
            I[3 * i + j] += *m * (dot(a, a) * e - a[i] * a[j]) + mp * (dot(b, b) * e - b[i] * b[j]);
        }
    }
    *m = total;
    memcpy(c, cn, sizeof cn);
}

static void forward_kinematics(const SerialParams *P, const double *q, Frames *f)
{
    const SerialChain *ch = P->chain;
    double R_prev[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, p_prev[3] = {0.0, 0.0, 0.0};
    int i, k;

    for (i = 0; i < ch->n; ++i) {
        const SerialJoint *J = &ch->joint[i];
        double Ro[9], Rj[9], local[3], rc[3];
        mat_mul(R_prev, J->R, Ro); /* joint frame at q = 0 */
        mat_vec(Ro, J->axis, f->z[i]);
        memcpy(local, J->p, sizeof local);
        if (J->kind == JOINT_PRISMATIC) {
            memcpy(f->R[i], Ro, sizeof Ro);
        } else {
            axis_rotation(J->axis, q[i], Rj);
            mat_mul(Ro, Rj, f->R[i]);
        }
        mat_vec(R_prev, local, f->p[i]);
        for (k = 0; k < 3; ++k) {
            f->p[i][k] += p_prev[k] + (J->kind == JOINT_PRISMATIC ? f->z[i][k] * q[i] : 0.0);
        }
        mat_vec(f->R[i], J->com, rc);
        for (k = 0; k < 3; ++k) f->c[i][k] = f->p[i][k] + rc[k];
        f->m[i] = J->mass;
        rotate_inertia(f->R[i], J->inertia, f->I[i]);
        memcpy(R_prev, f->R[i], sizeof R_prev);
        memcpy(p_prev, f->p[i], sizeof p_prev);
    }
    mat_vec(R_prev, ch->tip_p, f->tip);
    for (k = 0; k < 3; ++k) f->tip[k] += p_prev[k];
    i = ch->n - 1;
    add_point_mass(&f->m[i], f->c[i], f->I[i], P->m_payload, f->tip);
}

/* Spatial inertia of a body about the base origin: mass, first moment h = m c, and
 * I_O = I_c + m (|c|^2 E - c c^T); kept as sums for the composite bodies. */
typedef struct {
    double m, h[3], I[9];
} SpatialInertia;

static void spatial_inertia(const Frames *f, int i, SpatialInertia *S)
{
    const double *c = f->c[i];
    int a, b;
    S->m = f->m[i];
    for (a = 0; a < 3; ++a) {
        S->h[a] = S->m * c[a];
        for (b = 0; b < 3; ++b) {
            S->I[3 * a + b] = f->I[i][3 * a + b] + S->m * ((a == b ? dot(c, c) : 0.0) - c[a] * c[b]);
        }
    }
}

/* Motion subspace of joint i about the base origin: angular w, linear v (of the point O). */
static void motion(const SerialParams *P, const Frames *f, int i, double *w, double *v)
{
    if (P->chain->joint[i].kind == JOINT_PRISMATIC) {
        w[0] = w[1] = w[2] = 0.0;
        memcpy(v, f->z[i], 3 * sizeof(double));
    } else {
        memcpy(w, f->z[i], 3 * sizeof(double));
        cross(f->p[i], f->z[i], v);
    }
}

void serial_mass(const void *params, const double *q, double *M)
{
    const SerialParams *P = (const SerialParams *)params;
    const int n = P->chain->n;
    SpatialInertia K = {0.0, {0.0, 0.0, 0.0}, {0.0}};
    Frames f;
    int i, j, k;

    forward_kinematics(P, q, &f);
    for (j = n - 1; j >= 0; --j) { /* K: composite of bodies j..n-1 */
        SpatialInertia B;
        double wj[3], vj[3], ang[3], lin[3], t[3];
        spatial_inertia(&f, j, &B);
        K.m += B.m;
        for (k = 0; k < 3; ++k) K.h[k] += B.h[k];
        for (k = 0; k < 9; ++k) K.I[k] += B.I[k];
        motion(P, &f, j, wj, vj);
        cross(wj, K.h, lin); /* force of the composite moving with S_j */
        for (k = 0; k < 3; ++k) lin[k] += K.m * vj[k];
        mat_vec(K.I, wj, ang);
        cross(K.h, vj, t);
        for (k = 0; k < 3; ++k) ang[k] += t[k];
        for (i = 0; i <= j; ++i) {
            double wi[3], vi[3];
            motion(P, &f, i, wi, vi);
            M[i * n + j] = M[j * n + i] = dot(wi, ang) + dot(vi, lin);
        }
        M[j * n + j] += P->Jm[j] * P->N[j] * P->N[j];
    }
}

void serial_rnea(const SerialParams *P, const double *q, const double *qd, const double *qdd,
                 int with_gravity, double *tau)
{
    const int n = P->chain->n;
    double F[N_MAX][3], Nm[N_MAX][3], w[3] = {0.0}, wd[3] = {0.0}, a[3], p_prev[3] = {0.0};
    double f[3] = {0.0}, nn[3] = {0.0};
    Frames fr;
    int i, k;

    forward_kinematics(P, q, &fr);
    for (k = 0; k < 3; ++k) a[k] = with_gravity ? -P->g[k] : 0.0; /* base accelerates up */
    for (i = 0; i < n; ++i) {
        const double *z = fr.z[i];
        double r[3], t[3], u[3], rc[3], ac[3], Iw[3];
        for (k = 0; k < 3; ++k) r[k] = fr.p[i][k] - p_prev[k];
        cross(wd, r, t);
        cross(w, r, u);
        cross(w, u, u);
        for (k = 0; k < 3; ++k) a[k] += t[k] + u[k]; /* acceleration of the joint origin */
        cross(w, z, t);                               /* w_prev x z */
        if (P->chain->joint[i].kind == JOINT_PRISMATIC) {
            for (k = 0; k < 3; ++k) a[k] += z[k] * qdd[i] + 2.0 * t[k] * qd[i];
        } else {
            for (k = 0; k < 3; ++k) {
                wd[k] += z[k] * qdd[i] + t[k] * qd[i];
                w[k] += z[k] * qd[i];
            }
        }
        for (k = 0; k < 3; ++k) rc[k] = fr.c[i][k] - fr.p[i][k];
        cross(wd, rc, t);
        cross(w, rc, u);
        cross(w, u, u);
        for (k = 0; k < 3; ++k) {
            ac[k] = a[k] + t[k] + u[k];
            F[i][k] = fr.m[i] * ac[k];
        }
        mat_vec(fr.I[i], w, Iw);
        cross(w, Iw, t);
        mat_vec(fr.I[i], wd, Nm[i]);
        for (k = 0; k < 3; ++k) Nm[i][k] += t[k];
        memcpy(p_prev, fr.p[i], sizeof p_prev);
    }
    for (i = n - 1; i >= 0; --i) { /* f, nn: force and moment about p[i] on body i */
        double rc[3], t[3], s[3];
        for (k = 0; k < 3; ++k) {
            rc[k] = fr.c[i][k] - fr.p[i][k];
            s[k] = i + 1 < n ? fr.p[i + 1][k] - fr.p[i][k] : 0.0;
        }
        cross(s, f, t); /* child's force about p[i] (f is still the child's) */
        for (k = 0; k < 3; ++k) nn[k] += t[k] + Nm[i][k];
        cross(rc, F[i], t);
        for (k = 0; k < 3; ++k) {
            nn[k] += t[k];
            f[k] += F[i][k];
        }
        tau[i] = P->chain->joint[i].kind == JOINT_PRISMATIC ? dot(fr.z[i], f) : dot(fr.z[i], nn);
    }
}

void serial_bias(const void *params, const double *q, const double *qd, double *h)
{
    static const double zero[N_MAX] = {0.0};
    serial_rnea((const SerialParams *)params, q, qd, zero, 1, h);
}

void serial_tip(const SerialParams *P, const double *q, double *p)
{
    Frames f;
    forward_kinematics(P, q, &f);
    memcpy(p, f.tip, sizeof f.tip);
}
