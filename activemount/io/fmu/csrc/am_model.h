/*
 * Interface between the FMI 2.0 wrapper (am_fmi2.c) and one model of activemount
 * (am_linear.c: a linear state space; am_nonlinear.c: the nonlinear hydraulic mount;
 * am_discrete.c: a discrete-time controller).
 *
 * The generated header am_config.h sets the sizes, the start values and the kind of
 * every variable.  Real variables are stored in one array indexed by their value
 * reference, in this order: inputs, outputs, states, state derivatives, parameters.
 *
 * The FMI headers (fmi2Functions.h, ...) are not part of these sources: every FMI
 * build tool supplies them (activemount builds with fmpy's copy).
 */
#ifndef AM_MODEL_H
#define AM_MODEL_H

#include "fmi2Functions.h"
#include "am_config.h"

/* Kinds of Real variables (AM_R_KIND). */
#define AM_KIND_INPUT 0
#define AM_KIND_OUTPUT 1
#define AM_KIND_STATE 2        /* state with initial="exact": settable before initialization ends */
#define AM_KIND_STATE_CALC 3   /* state with initial="calculated": computed at initialization */
#define AM_KIND_DERIVATIVE 4
#define AM_KIND_FIXED 5        /* parameter, variability="fixed" */
#define AM_KIND_TUNABLE 6      /* parameter, variability="tunable" */

/* First value reference of each group. */
#define AM_VR_U 0
#define AM_VR_Y (AM_VR_U + AM_NU)
#define AM_VR_X (AM_VR_Y + AM_NY)
#define AM_VR_DX (AM_VR_X + AM_NX)
#define AM_VR_P (AM_VR_DX + AM_NX)
#define AM_NR (AM_VR_P + AM_NP)

/* Arrays of size zero are not C: every array has at least one element. */
#define AM_SIZE(n) ((n) > 0 ? (n) : 1)

typedef enum {
    AM_INSTANTIATED,
    AM_INITIALIZATION,
    AM_RUNNING,        /* step complete (CS), event or continuous-time mode (ME) */
    AM_TERMINATED,
    AM_FAILED
} AmMode;

typedef struct {
    fmi2CallbackFunctions cb;
    char *name;
    int cosimulation;
    int logging_on;
    AmMode mode;
    double time;
    double r[AM_SIZE(AM_NR)];
    fmi2Integer i[AM_SIZE(AM_NI)];
    fmi2Boolean b[AM_SIZE(AM_NB)];
    double u_eff[AM_SIZE(AM_NU)];   /* inputs the outputs are evaluated with (end of the last CS step) */
    double du[AM_SIZE(AM_NU)];      /* first time derivative of each input over the next CS step */
    int dirty;                      /* outputs and derivatives need evaluating */
    int tolerance_defined;
    double tolerance;
    void *ws;                       /* the model's workspace */
} AmInstance;

/* Implemented by the model. Every int-returning hook returns 0 on success. */
extern const size_t am_model_workspace_size;     /* bytes of the model's workspace (zeroed by the wrapper) */
int am_model_initialize(AmInstance *m);           /* at the end of initialization (and on queries during it) */
int am_model_evaluate(AmInstance *m);             /* outputs and derivatives from states, u_eff, parameters */
int am_model_do_step(AmInstance *m, double t, double h);  /* states over [t, t + h], inputs r[U] + du (s - t) */

/* Implemented by the wrapper. */
void am_log(AmInstance *m, fmi2Status status, const char *category, const char *fmt, ...);
void *am_alloc(AmInstance *m, size_t n, size_t size);
void am_free(AmInstance *m, void *p);

#endif
