/*
 * Linear state-space model  dx/dt = A x + B u,  y = C x + D u  (matrices are the
 * fixed parameters A[i,j], B[i,j], C[i,j], D[i,j], stored row-major).
 *
 * Model exchange: the derivatives A x + B u.
 * Co-simulation: the exact solution over each step for an input linear in time,
 * u(t + s) = u + du s (du = 0 unless the master gives input derivatives):
 *
 *     x(t + h) = Phi x + Gamma0 u + Gamma1 du,
 *
 * with [Phi, Gamma0, Gamma1] the first block row of expm(M h),
 * M = [[A, B, 0], [0, 0, I], [0, 0, 0]].  The matrices for the default step
 * (AM_H_DEFAULT) and the exported A, B were computed at export time (SciPy's
 * expm); for another step size, or after A or B were changed before
 * initialization, they are computed here by scaling and squaring with the
 * degree-13 Pade approximant (Higham 2005), and kept for the next steps of
 * the same size.
 */
#include <math.h>
#include <string.h>

#include "am_model.h"

#define NX AM_NX
#define NU AM_NU
#define NY AM_NY
#define NAB (NX * NX + NX * NU)
#define NM (NX + 2 * NU)

#if NX > 0
static const double phi_default[NX * NX] = AM_PHI_DEFAULT;
static const double g0_default[AM_SIZE(NX * NU)] = AM_G0_DEFAULT;
static const double g1_default[AM_SIZE(NX * NU)] = AM_G1_DEFAULT;
static const double ab_default[NAB] = AM_AB_DEFAULT;
#endif

typedef struct {
    double h;            /* step of the cached matrices, 0 = none */
    double phi[AM_SIZE(NX * NX)];
    double g0[AM_SIZE(NX * NU)];
    double g1[AM_SIZE(NX * NU)];
    double ab[AM_SIZE(NAB)];   /* A and B the cache was computed from */
    double x[AM_SIZE(NX)];
    double buf[10][AM_SIZE(NM * NM)];  /* work arrays of the matrix exponential */
} LinearWs;

#define A_(m) (&(m)->r[AM_VR_P])
#define B_(m) (A_(m) + NX * NX)
#define C_(m) (B_(m) + NX * NU)
#define D_(m) (C_(m) + NY * NX)

const size_t am_model_workspace_size = sizeof(LinearWs);

int am_model_initialize(AmInstance *m) {
    (void)m;
    return 0;
}

int am_model_evaluate(AmInstance *m) {
    int i, j;
    const double *A = A_(m), *B = B_(m), *C = C_(m), *D = D_(m);
    const double *x = &m->r[AM_VR_X];
    for (i = 0; i < NX; i++) {
        double s = 0.0;
        for (j = 0; j < NX; j++) s += A[i * NX + j] * x[j];
        for (j = 0; j < NU; j++) s += B[i * NU + j] * m->u_eff[j];
        m->r[AM_VR_DX + i] = s;
    }
    for (i = 0; i < NY; i++) {
        double s = 0.0;
        for (j = 0; j < NX; j++) s += C[i * NX + j] * x[j];
        for (j = 0; j < NU; j++) s += D[i * NU + j] * m->u_eff[j];
        m->r[AM_VR_Y + i] = s;
    }
    (void)A;
    (void)B;
    return 0;
}

#if NX > 0
/* ------------------------------------------------------------ dense linear algebra (row-major n x n) */

static void matmul(int n, const double *a, const double *b, double *c) {
    int i, j, k;
    for (i = 0; i < n; i++)
        for (j = 0; j < n; j++) {
            double s = 0.0;
            for (k = 0; k < n; k++) s += a[i * n + k] * b[k * n + j];
            c[i * n + j] = s;
        }
}

/* Solve P X = R in place (R overwritten by X) with partial pivoting; 1 if singular. */
static int solve(int n, double *p, double *r) {
    int i, j, k;
    for (k = 0; k < n; k++) {
        int piv = k;
        double best = fabs(p[k * n + k]);
        for (i = k + 1; i < n; i++)
            if (fabs(p[i * n + k]) > best) {
                best = fabs(p[i * n + k]);
                piv = i;
            }
        if (best == 0.0) return 1;
        if (piv != k)
            for (j = 0; j < n; j++) {
                double t = p[k * n + j];
                p[k * n + j] = p[piv * n + j];
                p[piv * n + j] = t;
                t = r[k * n + j];
                r[k * n + j] = r[piv * n + j];
                r[piv * n + j] = t;
            }
        for (i = k + 1; i < n; i++) {
            double f = p[i * n + k] / p[k * n + k];
            if (f == 0.0) continue;
            for (j = k; j < n; j++) p[i * n + j] -= f * p[k * n + j];
            for (j = 0; j < n; j++) r[i * n + j] -= f * r[k * n + j];
        }
    }
    for (k = n - 1; k >= 0; k--)
        for (j = 0; j < n; j++) {
            double s = r[k * n + j];
            for (i = k + 1; i < n; i++) s -= p[k * n + i] * r[i * n + j];
            r[k * n + j] = s / p[k * n + k];
        }
    return 0;
}

/* expm(a) into e, scaling and squaring with the [13/13] Pade approximant (Higham 2005). */
static int expm(LinearWs *w, int n, const double *a_in, double *e) {
    static const double b[14] = {64764752532480000.0, 32382376266240000.0, 7771770303897600.0,
                                 1187353796428800.0,  129060195264000.0,   10559470521600.0,
                                 670442572800.0,      33522128640.0,       1323241920.0,
                                 40840800.0,          960960.0,            16380.0,
                                 182.0,               1.0};
    double *a = w->buf[0], *a2 = w->buf[1], *a4 = w->buf[2], *a6 = w->buf[3], *t1 = w->buf[4], *t2 = w->buf[5],
           *u = w->buf[6], *v = w->buf[7];
    double norm = 0.0, scale;
    int i, j, s = 0;
    for (j = 0; j < n; j++) {
        double col = 0.0;
        for (i = 0; i < n; i++) col += fabs(a_in[i * n + j]);
        if (col > norm) norm = col;
    }
    if (!isfinite(norm)) return 1;
    if (norm > 5.371920351148152) s = (int)ceil(log2(norm / 5.371920351148152));
    if (s < 0) s = 0;
    scale = ldexp(1.0, -s);
    for (i = 0; i < n * n; i++) a[i] = a_in[i] * scale;
    matmul(n, a, a, a2);
    matmul(n, a2, a2, a4);
    matmul(n, a4, a2, a6);
    /* u = a (a6 (b13 a6 + b11 a4 + b9 a2) + b7 a6 + b5 a4 + b3 a2 + b1 I) */
    for (i = 0; i < n * n; i++) t1[i] = b[13] * a6[i] + b[11] * a4[i] + b[9] * a2[i];
    matmul(n, a6, t1, t2);
    for (i = 0; i < n * n; i++) t2[i] += b[7] * a6[i] + b[5] * a4[i] + b[3] * a2[i];
    for (i = 0; i < n; i++) t2[i * n + i] += b[1];
    matmul(n, a, t2, u);
    /* v = a6 (b12 a6 + b10 a4 + b8 a2) + b6 a6 + b4 a4 + b2 a2 + b0 I */
    for (i = 0; i < n * n; i++) t1[i] = b[12] * a6[i] + b[10] * a4[i] + b[8] * a2[i];
    matmul(n, a6, t1, v);
    for (i = 0; i < n * n; i++) v[i] += b[6] * a6[i] + b[4] * a4[i] + b[2] * a2[i];
    for (i = 0; i < n; i++) v[i * n + i] += b[0];
    /* (v - u) e = (v + u) */
    for (i = 0; i < n * n; i++) {
        t1[i] = v[i] - u[i];
        e[i] = v[i] + u[i];
    }
    if (solve(n, t1, e)) return 1;
    for (; s > 0; s--) {
        matmul(n, e, e, t1);
        memcpy(e, t1, sizeof(double) * n * n);
    }
    return 0;
}

static int discretize(AmInstance *m, LinearWs *w, double h) {
    double *mm = w->buf[8], *em = w->buf[9];
    const double *A = A_(m), *B = B_(m);
    int i, j;
    if (fabs(h - AM_H_DEFAULT) <= 1e-12 * AM_H_DEFAULT && memcmp(A, ab_default, sizeof(double) * NAB) == 0) {
        memcpy(w->phi, phi_default, sizeof(double) * NX * NX);
        memcpy(w->g0, g0_default, sizeof(double) * AM_SIZE(NX * NU));
        memcpy(w->g1, g1_default, sizeof(double) * AM_SIZE(NX * NU));
    } else {
        memset(mm, 0, sizeof(double) * NM * NM);
        for (i = 0; i < NX; i++) {
            for (j = 0; j < NX; j++) mm[i * NM + j] = A[i * NX + j] * h;
            for (j = 0; j < NU; j++) mm[i * NM + NX + j] = B[i * NU + j] * h;
        }
        for (j = 0; j < NU; j++) mm[(NX + j) * NM + NX + NU + j] = h;
        if (expm(w, NM, mm, em)) {
            am_log(m, fmi2Error, "logStatusError", "doStep: the matrix exponential of A h (h = %g s) failed", h);
            return 1;
        }
        for (i = 0; i < NX; i++) {
            for (j = 0; j < NX; j++) w->phi[i * NX + j] = em[i * NM + j];
            for (j = 0; j < NU; j++) {
                w->g0[i * NU + j] = em[i * NM + NX + j];
                w->g1[i * NU + j] = em[i * NM + NX + NU + j];
            }
        }
        am_log(m, fmi2OK, "logEvents", "doStep: discretized for h = %.17g s", h);
    }
    memcpy(w->ab, A, sizeof(double) * NAB);
    w->h = h;
    return 0;
}
#endif

int am_model_do_step(AmInstance *m, double t, double h) {
#if NX > 0
    LinearWs *w = (LinearWs *)m->ws;
    double *x = &m->r[AM_VR_X];
    int i, j;
    (void)t;
    /* A master's step sizes differ from each other by round-off: reuse within 1e-12 relative. */
    if (!(w->h > 0.0 && fabs(h - w->h) <= 1e-12 * w->h && memcmp(A_(m), w->ab, sizeof(double) * NAB) == 0))
        if (discretize(m, w, h)) return 1;
    for (i = 0; i < NX; i++) {
        double s = 0.0;
        for (j = 0; j < NX; j++) s += w->phi[i * NX + j] * x[j];
        for (j = 0; j < NU; j++) s += w->g0[i * NU + j] * m->r[AM_VR_U + j] + w->g1[i * NU + j] * m->du[j];
        w->x[i] = s;
    }
    for (i = 0; i < NX; i++) {
        if (!isfinite(w->x[i])) {
            am_log(m, fmi2Error, "logStatusError", "doStep: state %d is not finite at t = %g s", i, t + h);
            return 1;
        }
        x[i] = w->x[i];
    }
#else
    (void)m;
    (void)t;
    (void)h;
#endif
    return 0;
}
