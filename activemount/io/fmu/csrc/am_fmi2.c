/*
 * FMI 2.0 (model exchange and co-simulation) wrapper shared by the FMUs that
 * activemount exports.  The model is behind am_model.h; this file holds the
 * variable store, the state machine and the FMI calls.
 *
 * Co-simulation inputs: a value set with fmi2SetReal is held over the next
 * communication step unless fmi2SetRealInputDerivatives (order 1) gives its
 * slope, in which case the input is taken linear over the step
 * (canInterpolateInputs).  Setting a value again clears its slope.
 *
 * A sampled model (am_config.h defines AM_COSIMULATION_ONLY: a discrete-time
 * controller) is co-simulation only: it refuses model exchange at
 * instantiation and input derivatives, since its inputs are sampled at each
 * communication point and held over the step.
 */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "am_model.h"

static const unsigned char am_r_kind[AM_SIZE(AM_NR)] = AM_R_KIND;
static const double am_r_start[AM_SIZE(AM_NR)] = AM_R_START;
static const unsigned char am_i_kind[AM_SIZE(AM_NI)] = AM_I_KIND;
static const fmi2Integer am_i_start[AM_SIZE(AM_NI)] = AM_I_START;
static const unsigned char am_b_kind[AM_SIZE(AM_NB)] = AM_B_KIND;
static const fmi2Boolean am_b_start[AM_SIZE(AM_NB)] = AM_B_START;
#if AM_NX > 0
static const double am_nominals[AM_NX] = AM_NOMINALS;
#endif

/* ------------------------------------------------------------------ helpers */
void am_log(AmInstance *m, fmi2Status status, const char *category, const char *fmt, ...) {
    char buf[1024], esc[2048];
    size_t i, j;
    va_list ap;
    if (!m || !m->cb.logger) return;
    if (status == fmi2OK && !m->logging_on) return;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    /* The message is the logger's format string (FMI 2.0): pass it formatted, with '%' escaped, so that a
       logger that prints it as it is (without formatting) shows the same text. */
    for (i = 0, j = 0; buf[i] && j + 2 < sizeof esc; i++) {
        if (buf[i] == '%') esc[j++] = '%';
        esc[j++] = buf[i];
    }
    esc[j] = '\0';
    m->cb.logger(m->cb.componentEnvironment, m->name, status, category, esc);
}

void *am_alloc(AmInstance *m, size_t n, size_t size) {
    return m->cb.allocateMemory ? m->cb.allocateMemory(n, size) : calloc(n, size);
}

void am_free(AmInstance *m, void *p) {
    if (!p) return;
    if (m->cb.freeMemory) m->cb.freeMemory(p); else free(p);
}

static fmi2Status fail(AmInstance *m, const char *fmt, const char *what) {
    am_log(m, fmi2Error, "logStatusError", fmt, what);
    return fmi2Error;
}

static void set_start_values(AmInstance *m) {
    int k;
    for (k = 0; k < AM_NR; k++) m->r[k] = am_r_start[k];
    for (k = 0; k < AM_NI; k++) m->i[k] = am_i_start[k];
    for (k = 0; k < AM_NB; k++) m->b[k] = am_b_start[k];
    for (k = 0; k < AM_NU; k++) {
        m->u_eff[k] = m->r[AM_VR_U + k];
        m->du[k] = 0.0;
    }
    m->dirty = 1;
}

/* Settable in the current mode? (FMI 2.0, section 2.2.7: causality, variability, initial.) */
static int settable(const AmInstance *m, unsigned char kind) {
    switch (kind) {
    case AM_KIND_INPUT: return 1;
    case AM_KIND_TUNABLE: return 1;
    case AM_KIND_FIXED:
    case AM_KIND_STATE: return m->mode == AM_INSTANTIATED || m->mode == AM_INITIALIZATION;
    default: return 0;
    }
}

static fmi2Status refresh(AmInstance *m) {
    if (m->mode == AM_INITIALIZATION) {
        if (am_model_initialize(m)) return fmi2Error;
        m->dirty = 1;
    }
    if (m->dirty && m->mode != AM_INSTANTIATED) {
        if (am_model_evaluate(m)) return fmi2Error;
        m->dirty = 0;
    }
    return fmi2OK;
}

#define CHECK_INSTANCE(c)                       \
    AmInstance *m = (AmInstance *)(c);          \
    if (!m) return fmi2Error;                   \
    if (m->mode == AM_FAILED) return fmi2Error;

/* ------------------------------------------------------------------ common functions */
const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[]) {
    CHECK_INSTANCE(c);
    (void)nCategories;
    (void)categories;
    m->logging_on = loggingOn ? 1 : 0;
    return fmi2OK;
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn) {
    AmInstance *m;
    AmInstance tmp;
    (void)fmuResourceLocation;
    (void)visible;
    if (!functions || !functions->logger) return NULL;
    memset(&tmp, 0, sizeof tmp);
    tmp.cb = *functions;
    tmp.name = (char *)(instanceName ? instanceName : "?");
    if (!instanceName || !instanceName[0]) {
        am_log(&tmp, fmi2Error, "logStatusError", "fmi2Instantiate: missing instance name");
        return NULL;
    }
    if (!fmuGUID || strcmp(fmuGUID, AM_GUID) != 0) {
        am_log(&tmp, fmi2Error, "logStatusError",
               "fmi2Instantiate: GUID %s does not match this binary's " AM_GUID, fmuGUID ? fmuGUID : "(none)");
        return NULL;
    }
#ifdef AM_COSIMULATION_ONLY
    if (fmuType != fmi2CoSimulation) {
        am_log(&tmp, fmi2Error, "logStatusError",
               "fmi2Instantiate: this FMU is a sampled (discrete-time) model: co-simulation only, no model exchange");
        return NULL;
    }
#endif
    m = (AmInstance *)am_alloc(&tmp, 1, sizeof(AmInstance));
    if (!m) return NULL;
    memset(m, 0, sizeof *m);
    m->cb = *functions;
    m->name = (char *)am_alloc(m, strlen(instanceName) + 1, 1);
    if (!m->name) {
        am_free(m, m);
        return NULL;
    }
    strcpy(m->name, instanceName);
    m->cosimulation = fmuType == fmi2CoSimulation;
    m->logging_on = loggingOn ? 1 : 0;
    m->mode = AM_INSTANTIATED;
    set_start_values(m);
    m->ws = am_alloc(m, 1, am_model_workspace_size);
    if (!m->ws) {
        am_log(m, fmi2Error, "logStatusError", "fmi2Instantiate: out of memory");
        am_free(m, m->name);
        am_free(m, m);
        return NULL;
    }
    memset(m->ws, 0, am_model_workspace_size);
    return m;
}

void fmi2FreeInstance(fmi2Component c) {
    AmInstance *m = (AmInstance *)c;
    if (!m) return;
    am_free(m, m->ws);
    am_free(m, m->name);
    am_free(m, m);
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime) {
    CHECK_INSTANCE(c);
    (void)stopTimeDefined;
    (void)stopTime;
    if (m->mode != AM_INSTANTIATED) return fail(m, "%s: only allowed after instantiation", "fmi2SetupExperiment");
    if (toleranceDefined && !(tolerance > 0.0 && tolerance < 1.0))
        return fail(m, "%s: the tolerance must lie in (0, 1)", "fmi2SetupExperiment");
    m->tolerance_defined = toleranceDefined ? 1 : 0;
    m->tolerance = tolerance;
    m->time = startTime;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    CHECK_INSTANCE(c);
    if (m->mode != AM_INSTANTIATED) return fail(m, "%s: only allowed after instantiation", "fmi2EnterInitializationMode");
    m->mode = AM_INITIALIZATION;
    return fmi2OK;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    CHECK_INSTANCE(c);
    if (m->mode != AM_INITIALIZATION) return fail(m, "%s: not in initialization mode", "fmi2ExitInitializationMode");
    if (am_model_initialize(m) || am_model_evaluate(m)) {
        m->mode = AM_FAILED;
        return fmi2Error;
    }
    m->dirty = 0;
    m->mode = AM_RUNNING;
    return fmi2OK;
}

fmi2Status fmi2Terminate(fmi2Component c) {
    CHECK_INSTANCE(c);
    m->mode = AM_TERMINATED;
    return fmi2OK;
}

fmi2Status fmi2Reset(fmi2Component c) {
    AmInstance *m = (AmInstance *)c;
    if (!m) return fmi2Error;
    m->mode = AM_INSTANTIATED;
    m->time = 0.0;
    m->tolerance_defined = 0;
    set_start_values(m);
    memset(m->ws, 0, am_model_workspace_size);
    return fmi2OK;
}

/* ------------------------------------------------------------------ getters and setters */
fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]) {
    size_t k;
    CHECK_INSTANCE(c);
    if (nvr && (!vr || !value)) return fail(m, "%s: null argument", "fmi2GetReal");
    if (refresh(m) != fmi2OK) return fmi2Error;
    for (k = 0; k < nvr; k++) {
        if (vr[k] >= (fmi2ValueReference)AM_NR) return fail(m, "%s: unknown value reference", "fmi2GetReal");
        value[k] = m->r[vr[k]];
    }
    return fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[]) {
    size_t k;
    CHECK_INSTANCE(c);
    if (nvr && (!vr || !value)) return fail(m, "%s: null argument", "fmi2SetReal");
    for (k = 0; k < nvr; k++) {
        fmi2ValueReference v = vr[k];
        if (v >= (fmi2ValueReference)AM_NR) return fail(m, "%s: unknown value reference", "fmi2SetReal");
        if (!settable(m, am_r_kind[v])) {
            am_log(m, fmi2Error, "logStatusError", "fmi2SetReal: variable with value reference %u cannot be set now",
                   (unsigned)v);
            return fmi2Error;
        }
        if (!isfinite(value[k])) {
            am_log(m, fmi2Error, "logStatusError", "fmi2SetReal: value of value reference %u is not finite",
                   (unsigned)v);
            return fmi2Error;
        }
        m->r[v] = value[k];
        if (am_r_kind[v] == AM_KIND_INPUT) {
            m->u_eff[v - AM_VR_U] = value[k];
            m->du[v - AM_VR_U] = 0.0;
        }
    }
    m->dirty = 1;
    return fmi2OK;
}

/* A function, not an expression: with n = 0 a comparison would be constant (and warned about). */
static int known(fmi2ValueReference vr, size_t n) { return (size_t)vr < n; }

/* Integer and Boolean variables: parameters only, one array each indexed by value reference. */
#define AM_TYPED_ACCESS(T, NAME, STORE, N, KIND, NORMALIZE)                                                  \
    fmi2Status fmi2Get##NAME(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, T value[]) {       \
        size_t k;                                                                                           \
        CHECK_INSTANCE(c);                                                                                  \
        for (k = 0; k < nvr; k++) {                                                                         \
            if (!known(vr[k], (N))) return fail(m, "%s: unknown value reference", "fmi2Get" #NAME);          \
            value[k] = m->STORE[vr[k]];                                                                     \
        }                                                                                                   \
        return fmi2OK;                                                                                      \
    }                                                                                                       \
    fmi2Status fmi2Set##NAME(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const T value[]) { \
        size_t k;                                                                                           \
        CHECK_INSTANCE(c);                                                                                  \
        for (k = 0; k < nvr; k++) {                                                                         \
            if (!known(vr[k], (N))) return fail(m, "%s: unknown value reference", "fmi2Set" #NAME);          \
            if (!settable(m, KIND[vr[k]])) return fail(m, "%s: variable cannot be set now", "fmi2Set" #NAME); \
            m->STORE[vr[k]] = NORMALIZE(value[k]);                                                          \
        }                                                                                                   \
        m->dirty = 1;                                                                                       \
        return fmi2OK;                                                                                      \
    }

#define AM_AS_INTEGER(v) (v)
#define AM_AS_BOOLEAN(v) ((v) ? fmi2True : fmi2False)
AM_TYPED_ACCESS(fmi2Integer, Integer, i, AM_NI, am_i_kind, AM_AS_INTEGER)
AM_TYPED_ACCESS(fmi2Boolean, Boolean, b, AM_NB, am_b_kind, AM_AS_BOOLEAN)

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2String value[]) {
    CHECK_INSTANCE(c);
    (void)vr;
    (void)value;
    return nvr ? fail(m, "%s: this FMU has no String variables", "fmi2GetString") : fmi2OK;
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[]) {
    CHECK_INSTANCE(c);
    (void)vr;
    (void)value;
    return nvr ? fail(m, "%s: this FMU has no String variables", "fmi2SetString") : fmi2OK;
}

/* ------------------------------------------------------------------ unsupported optional functions */
fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *s) {
    CHECK_INSTANCE(c);
    (void)s;
    return fail(m, "%s: not supported (canGetAndSetFMUstate=false)", "fmi2GetFMUstate");
}
fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate s) {
    CHECK_INSTANCE(c);
    (void)s;
    return fail(m, "%s: not supported (canGetAndSetFMUstate=false)", "fmi2SetFMUstate");
}
fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *s) {
    CHECK_INSTANCE(c);
    (void)s;
    return fail(m, "%s: not supported (canGetAndSetFMUstate=false)", "fmi2FreeFMUstate");
}
fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate s, size_t *size) {
    CHECK_INSTANCE(c);
    (void)s;
    (void)size;
    return fail(m, "%s: not supported (canSerializeFMUstate=false)", "fmi2SerializedFMUstateSize");
}
fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate s, fmi2Byte bytes[], size_t size) {
    CHECK_INSTANCE(c);
    (void)s;
    (void)bytes;
    (void)size;
    return fail(m, "%s: not supported (canSerializeFMUstate=false)", "fmi2SerializeFMUstate");
}
fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte bytes[], size_t size, fmi2FMUstate *s) {
    CHECK_INSTANCE(c);
    (void)bytes;
    (void)size;
    (void)s;
    return fail(m, "%s: not supported (canSerializeFMUstate=false)", "fmi2DeSerializeFMUstate");
}
fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown[], size_t nUnknown,
                                        const fmi2ValueReference vKnown[], size_t nKnown,
                                        const fmi2Real dvKnown[], fmi2Real dvUnknown[]) {
    CHECK_INSTANCE(c);
    (void)vUnknown;
    (void)nUnknown;
    (void)vKnown;
    (void)nKnown;
    (void)dvKnown;
    (void)dvUnknown;
    return fail(m, "%s: not supported (providesDirectionalDerivative=false)", "fmi2GetDirectionalDerivative");
}

/* ------------------------------------------------------------------ model exchange */
fmi2Status fmi2EnterEventMode(fmi2Component c) {
    CHECK_INSTANCE(c);
    return fmi2OK;
}

fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo *info) {
    CHECK_INSTANCE(c);
    if (!info) return fail(m, "%s: null argument", "fmi2NewDiscreteStates");
    info->newDiscreteStatesNeeded = fmi2False;
    info->terminateSimulation = fmi2False;
    info->nominalsOfContinuousStatesChanged = fmi2False;
    info->valuesOfContinuousStatesChanged = fmi2False;
    info->nextEventTimeDefined = fmi2False;
    info->nextEventTime = 0.0;
    return fmi2OK;
}

fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c) {
    CHECK_INSTANCE(c);
    return fmi2OK;
}

fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi2Boolean *enterEventMode, fmi2Boolean *terminateSimulation) {
    CHECK_INSTANCE(c);
    (void)noSetFMUStatePriorToCurrentPoint;
    if (enterEventMode) *enterEventMode = fmi2False;
    if (terminateSimulation) *terminateSimulation = fmi2False;
    return fmi2OK;
}

fmi2Status fmi2SetTime(fmi2Component c, fmi2Real time) {
    CHECK_INSTANCE(c);
    m->time = time;
    return fmi2OK;
}

fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t nx) {
    size_t k;
    CHECK_INSTANCE(c);
    if (nx != (size_t)AM_NX) return fail(m, "%s: wrong number of states", "fmi2SetContinuousStates");
    for (k = 0; k < nx; k++) m->r[AM_VR_X + k] = x[k];
    m->dirty = 1;
    return fmi2OK;
}

fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real dx[], size_t nx) {
    size_t k;
    CHECK_INSTANCE(c);
    if (nx != (size_t)AM_NX) return fail(m, "%s: wrong number of states", "fmi2GetDerivatives");
    if (refresh(m) != fmi2OK) return fmi2Error;
    for (k = 0; k < nx; k++) dx[k] = m->r[AM_VR_DX + k];
    return fmi2OK;
}

fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real z[], size_t nz) {
    CHECK_INSTANCE(c);
    (void)z;
    return nz ? fail(m, "%s: this FMU has no event indicators", "fmi2GetEventIndicators") : fmi2OK;
}

fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t nx) {
    size_t k;
    CHECK_INSTANCE(c);
    if (nx != (size_t)AM_NX) return fail(m, "%s: wrong number of states", "fmi2GetContinuousStates");
    if (m->mode == AM_INITIALIZATION && am_model_initialize(m)) return fmi2Error;
    for (k = 0; k < nx; k++) x[k] = m->r[AM_VR_X + k];
    return fmi2OK;
}

fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real x_nominal[], size_t nx) {
    size_t k;
    CHECK_INSTANCE(c);
    if (nx != (size_t)AM_NX) return fail(m, "%s: wrong number of states", "fmi2GetNominalsOfContinuousStates");
#if AM_NX > 0
    for (k = 0; k < nx; k++) x_nominal[k] = am_nominals[k];
#else
    (void)k;
    (void)x_nominal;
#endif
    return fmi2OK;
}

/* ------------------------------------------------------------------ co-simulation */
fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[]) {
    size_t k;
    CHECK_INSTANCE(c);
#ifdef AM_COSIMULATION_ONLY
    if (nvr) return fail(m, "%s: the inputs are sampled and held over each step (canInterpolateInputs=false)",
                         "fmi2SetRealInputDerivatives");
#endif
    for (k = 0; k < nvr; k++) {
        if (vr[k] >= (fmi2ValueReference)AM_NR || am_r_kind[vr[k]] != AM_KIND_INPUT)
            return fail(m, "%s: value reference is not an input", "fmi2SetRealInputDerivatives");
        if (order[k] != 1) return fail(m, "%s: only first derivatives (order 1) are used", "fmi2SetRealInputDerivatives");
        if (!isfinite(value[k])) return fail(m, "%s: derivative is not finite", "fmi2SetRealInputDerivatives");
        m->du[vr[k] - AM_VR_U] = value[k];
    }
    return fmi2OK;
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[]) {
    CHECK_INSTANCE(c);
    (void)vr;
    (void)order;
    (void)value;
    return nvr ? fail(m, "%s: not supported (maxOutputDerivativeOrder=0)", "fmi2GetRealOutputDerivatives") : fmi2OK;
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    int k;
    CHECK_INSTANCE(c);
    (void)noSetFMUStatePriorToCurrentPoint;
    if (m->mode != AM_RUNNING) return fail(m, "%s: not initialized", "fmi2DoStep");
    if (!(communicationStepSize >= 0.0) || !isfinite(communicationStepSize))
        return fail(m, "%s: the communication step size must be finite and >= 0", "fmi2DoStep");
    if (communicationStepSize > 0.0) {
        for (k = 0; k < AM_NU; k++) m->u_eff[k] = m->r[AM_VR_U + k];
        if (am_model_do_step(m, currentCommunicationPoint, communicationStepSize)) {
            m->mode = AM_FAILED;
            return fmi2Error;
        }
        for (k = 0; k < AM_NU; k++) m->u_eff[k] = m->r[AM_VR_U + k] + m->du[k] * communicationStepSize;
    }
    m->time = currentCommunicationPoint + communicationStepSize;
    m->dirty = 1;
    return fmi2OK;
}

fmi2Status fmi2CancelStep(fmi2Component c) {
    CHECK_INSTANCE(c);
    return fail(m, "%s: doStep never returns fmi2Pending", "fmi2CancelStep");
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value) {
    CHECK_INSTANCE(c);
    if (s == fmi2DoStepStatus && value) {
        *value = fmi2OK;
        return fmi2OK;
    }
    return fmi2Discard;
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value) {
    CHECK_INSTANCE(c);
    if (s == fmi2LastSuccessfulTime && value) {
        *value = m->time;
        return fmi2OK;
    }
    return fmi2Discard;
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value) {
    CHECK_INSTANCE(c);
    (void)s;
    (void)value;
    return fmi2Discard;
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value) {
    CHECK_INSTANCE(c);
    if (s == fmi2Terminated && value) {
        *value = fmi2False;
        return fmi2OK;
    }
    return fmi2Discard;
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value) {
    CHECK_INSTANCE(c);
    (void)s;
    (void)value;
    return fmi2Discard;
}
