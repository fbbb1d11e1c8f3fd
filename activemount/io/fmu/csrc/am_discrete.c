/*
 * Discrete-time controller (a sampled system, sample period AM_DT seconds):
 *
 *     u[k]   = C x[k] + D y[k]      outputs at t_k from the inputs at t_k
 *     x[k+1] = A x[k] + B y[k]      the state advanced in fmi2DoStep(t_k, AM_DT)
 *
 * y are the FMU's inputs (the controller's measured signals), u its outputs
 * (the commands).  The states x (AM_NXD of them, variability discrete) and the
 * fixed parameters A[i,j], B[i,j], C[i,j], D[i,j] (row-major) are stored after
 * the outputs, in that order.  Co-simulation only: one communication step is
 * one sample period; another step size is refused, since the difference
 * equations hold for their own period only.  The step is compared with AM_DT
 * to 1e-9 of it plus the round-off of the master's time grid (a few ulp of
 * t + h), so a master that computes its steps as differences of times
 * k * AM_DT is accepted.
 */
#include <float.h>
#include <math.h>

#include "am_model.h"

#define NX AM_NXD
#define NU AM_NU
#define NY AM_NY

#define X_(m) (&(m)->r[AM_VR_P])
#define A_(m) (X_(m) + NX)
#define B_(m) (A_(m) + NX * NX)
#define C_(m) (B_(m) + NX * NU)
#define D_(m) (C_(m) + NY * NX)

typedef struct {
    double x_next[AM_SIZE(NX)];
} DiscreteWs;

const size_t am_model_workspace_size = sizeof(DiscreteWs);

int am_model_initialize(AmInstance *m) {
    (void)m;
    return 0;
}

int am_model_evaluate(AmInstance *m) {
    int i, j;
    const double *x = X_(m), *C = C_(m), *D = D_(m);
    for (i = 0; i < NY; i++) {
        double s = 0.0;
        for (j = 0; j < NX; j++) s += C[i * NX + j] * x[j];
        for (j = 0; j < NU; j++) s += D[i * NU + j] * m->u_eff[j];
        m->r[AM_VR_Y + i] = s;
    }
    (void)x;
    (void)C;
    return 0;
}

int am_model_do_step(AmInstance *m, double t, double h) {
    DiscreteWs *w = (DiscreteWs *)m->ws;
    double *x = X_(m);
    const double *A = A_(m), *B = B_(m);
    const double *y = &m->r[AM_VR_U];
    int i, j;
    if (!(fabs(h - AM_DT) <= 1e-9 * AM_DT + 8.0 * DBL_EPSILON * fabs(t + h))) {
        am_log(m, fmi2Error, "logStatusError",
               "doStep: communication step %.17g s at t = %.17g s; this discrete controller is defined for its "
               "sample period %.17g s only (one communication step = one sample)", h, t, (double)AM_DT);
        return 1;
    }
    for (i = 0; i < NX; i++) {
        double s = 0.0;
        for (j = 0; j < NX; j++) s += A[i * NX + j] * x[j];
        for (j = 0; j < NU; j++) s += B[i * NU + j] * y[j];
        if (!isfinite(s)) {
            am_log(m, fmi2Error, "logStatusError", "doStep: state %d is not finite at t = %g s", i, t + h);
            return 1;
        }
        w->x_next[i] = s;
    }
    for (i = 0; i < NX; i++) x[i] = w->x_next[i];
    (void)A;
    (void)B;
    (void)y;
    return 0;
}
