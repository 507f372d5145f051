/* A minimal FMI 2.0 Co-Simulation FMU, written independently of the elastic-fmu exporter, to
 * test the harness's importer against a third-party binary.
 *
 * Model: x' = -k x + u, integrated with one forward Euler step per fmi2DoStep, so that after n
 * steps of size h with u = 0: x_n = x0 (1 - k h)^n.
 * Variables (value references per type):
 *   Real    0 k (parameter), 1 x0 (parameter), 2 x (output), 3 u (input),
 *           4 y = 2 u (output with direct feed-through from u),
 *           5 period (parameter), 6 nextEvent (output: the next multiple of period after the
 *           current time, announcing event instants to a master; 0 when period <= 0)
 *   Integer 0 steps (output, number of completed steps)
 *   Boolean 0 positive (output, x > 0)
 *   String  0 label (parameter)
 * A negative k makes fmi2DoStep fail with fmi2Error, and k = 666 makes it abort the process
 * (for the importer's error-path and crash-isolation tests).
 * Compile with -DOMIT_CANCEL_STEP to leave fmi2CancelStep out of the binary.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2_types.h"

#define EXPORT __attribute__((visibility("default")))
#define GUID "{8c4e810f-3df3-4a00-8276-176fa3c9f000}"

typedef struct {
    double k, x0, x, u, time, y, period, next_event;
    int steps;
    char label[64];
} State;

typedef struct {
    State s;
    char *name;
    fmi2CallbackFunctions cb;
    int logging;
    /* Steps this instance took, outside the FMU state (used only with HIDDEN_STATE). */
    long hidden_steps;
} Instance;

#define LOG(inst, status, category, ...)                                                     \
    do {                                                                                     \
        if ((inst)->cb.logger)                                                               \
            (inst)->cb.logger((inst)->cb.componentEnvironment, (inst)->name, status, category, \
                              __VA_ARGS__);                                                  \
    } while (0)

EXPORT const char *fmi2GetTypesPlatform(void) { return "default"; }
EXPORT const char *fmi2GetVersion(void) { return "2.0"; }

EXPORT fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cats[]) {
    (void)n; (void)cats;
    ((Instance *)c)->logging = on;
    return fmi2OK;
}

EXPORT fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String resources,
                                     const fmi2CallbackFunctions *cb, fmi2Boolean visible, fmi2Boolean logging) {
    Instance *inst;
    (void)resources; (void)visible;
    if (cb == NULL || type != fmi2CoSimulation) return NULL;
    if (guid == NULL || strcmp(guid, GUID) != 0) {
        if (cb->logger) cb->logger(cb->componentEnvironment, name, fmi2Error, "logStatusError",
                                   "wrong GUID %s, expected %s", guid ? guid : "(null)", GUID);
        return NULL;
    }
    inst = (Instance *)calloc(1, sizeof *inst);
    if (!inst) return NULL;
    inst->name = strdup(name ? name : "");
    inst->cb = *cb;
    inst->logging = logging;
    inst->s.k = 1.0;
    inst->s.x0 = 1.0;
    strcpy(inst->s.label, "dahlquist");
    LOG(inst, fmi2OK, "logAll", "instantiated %s", inst->name);
    return inst;
}

EXPORT void fmi2FreeInstance(fmi2Component c) {
    Instance *inst = (Instance *)c;
    if (!inst) return;
    free(inst->name);
    free(inst);
}

EXPORT fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tolDef, fmi2Real tol, fmi2Real start,
                                      fmi2Boolean stopDef, fmi2Real stop) {
    (void)tolDef; (void)tol; (void)stopDef; (void)stop;
    ((Instance *)c)->s.time = start;
    return fmi2OK;
}

EXPORT fmi2Status fmi2EnterInitializationMode(fmi2Component c) { (void)c; return fmi2OK; }

EXPORT fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    Instance *inst = (Instance *)c;
    inst->s.x = inst->s.x0;
    return fmi2OK;
}

EXPORT fmi2Status fmi2Terminate(fmi2Component c) { (void)c; return fmi2OK; }

EXPORT fmi2Status fmi2Reset(fmi2Component c) {
    Instance *inst = (Instance *)c;
    memset(&inst->s, 0, sizeof inst->s);
    inst->s.k = 1.0;
    inst->s.x0 = 1.0;
    strcpy(inst->s.label, "dahlquist");
    return fmi2OK;
}

static double *real_ref(Instance *inst, fmi2ValueReference vr) {
    switch (vr) {
    case 0: return &inst->s.k;
    case 1: return &inst->s.x0;
    case 2: return &inst->s.x;
    case 3: return &inst->s.u;
    case 4: return &inst->s.y;
    case 5: return &inst->s.period;
    case 6: return &inst->s.next_event;
    default: return NULL;
    }
}

static int is_output(fmi2ValueReference vr) { return vr == 2 || vr == 4 || vr == 6; }

EXPORT fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real v[]) {
    Instance *inst = (Instance *)c;
    size_t i;
    inst->s.y = 2 * inst->s.u;
    inst->s.next_event = inst->s.period > 0
        ? (floor(inst->s.time / inst->s.period + 1e-9) + 1) * inst->s.period
        : 0.0;
    for (i = 0; i < n; i++) {
        double *p = real_ref(inst, vr[i]);
        if (!p) { LOG(inst, fmi2Error, "logStatusError", "unknown Real value reference %u", vr[i]); return fmi2Error; }
        v[i] = *p;
    }
    return fmi2OK;
}

EXPORT fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real v[]) {
    Instance *inst = (Instance *)c;
    size_t i;
    for (i = 0; i < n; i++) {
        double *p = real_ref(inst, vr[i]);
        if (!p || is_output(vr[i])) { LOG(inst, fmi2Error, "logStatusError", "cannot set Real value reference %u", vr[i]); return fmi2Error; }
        *p = v[i];
    }
    return fmi2OK;
}

EXPORT fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[]) {
    Instance *inst = (Instance *)c;
    size_t i;
    for (i = 0; i < n; i++) {
        if (vr[i] != 0) return fmi2Error;
        v[i] = inst->s.steps;
    }
    return fmi2OK;
}

EXPORT fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer v[]) {
    (void)c; (void)vr; (void)v;
    return n == 0 ? fmi2OK : fmi2Error;
}

EXPORT fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean v[]) {
    Instance *inst = (Instance *)c;
    size_t i;
    for (i = 0; i < n; i++) {
        if (vr[i] != 0) return fmi2Error;
        v[i] = inst->s.x > 0;
    }
    return fmi2OK;
}

EXPORT fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean v[]) {
    (void)c; (void)vr; (void)v;
    return n == 0 ? fmi2OK : fmi2Error;
}

EXPORT fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String v[]) {
    Instance *inst = (Instance *)c;
    size_t i;
    for (i = 0; i < n; i++) {
        if (vr[i] != 0) return fmi2Error;
        v[i] = inst->s.label;
    }
    return fmi2OK;
}

EXPORT fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String v[]) {
    Instance *inst = (Instance *)c;
    size_t i;
    for (i = 0; i < n; i++) {
        if (vr[i] != 0 || v[i] == NULL || strlen(v[i]) >= sizeof inst->s.label) return fmi2Error;
        strcpy(inst->s.label, v[i]);
    }
    return fmi2OK;
}

EXPORT fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *state) {
    Instance *inst = (Instance *)c;
    if (*state == NULL) *state = malloc(sizeof(State));
    if (*state == NULL) return fmi2Error;
    memcpy(*state, &inst->s, sizeof(State));
    return fmi2OK;
}

EXPORT fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate state) {
    if (state == NULL) return fmi2Error;
    memcpy(&((Instance *)c)->s, state, sizeof(State));
    return fmi2OK;
}

EXPORT fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *state) {
    (void)c;
    free(*state);
    *state = NULL;
    return fmi2OK;
}

EXPORT fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate state, size_t *size) {
    (void)c; (void)state;
    *size = sizeof(State);
    return fmi2OK;
}

EXPORT fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate state, fmi2Byte bytes[], size_t size) {
    (void)c;
    if (size != sizeof(State)) return fmi2Error;
    memcpy(bytes, state, size);
    return fmi2OK;
}

EXPORT fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte bytes[], size_t size, fmi2FMUstate *state) {
    Instance *inst = (Instance *)c;
    if (size != sizeof(State)) {
        LOG(inst, fmi2Error, "logStatusError", "serialized state has %zu bytes, expected %zu", size, sizeof(State));
        return fmi2Error;
    }
    if (*state == NULL) *state = malloc(sizeof(State));
    if (*state == NULL) return fmi2Error;
    memcpy(*state, bytes, size);
    return fmi2OK;
}

EXPORT fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[], size_t nu,
                                               const fmi2ValueReference z[], size_t nz, const fmi2Real dz[], fmi2Real du[]) {
    (void)c; (void)u; (void)nu; (void)z; (void)nz; (void)dz; (void)du;
    return fmi2Error;
}

EXPORT fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                              const fmi2Integer order[], const fmi2Real v[]) {
    (void)c; (void)vr; (void)n; (void)order; (void)v;
    return fmi2Error;
}

EXPORT fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                               const fmi2Integer order[], fmi2Real v[]) {
    (void)c; (void)vr; (void)n; (void)order; (void)v;
    return fmi2Error;
}

EXPORT fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean noSetPrior) {
    Instance *inst = (Instance *)c;
    (void)noSetPrior;
    if (inst->s.k == 666) {
        abort();
    }
    if (inst->s.k < 0) {
        LOG(inst, fmi2Error, "logStatusError", "doStep at t = %g: k = %g is negative", t, inst->s.k);
        return fmi2Error;
    }
    inst->s.x += h * (-inst->s.k * inst->s.x + inst->s.u);
#ifdef HIDDEN_STATE
    /* A planted defect for the fuzzer's continuation check: the result depends on the
       instance's own history, which a restored FMU state does not carry. */
    inst->s.x *= 1.0 + 1e-15 * (double)(inst->hidden_steps % 7);
    inst->hidden_steps++;
#endif
    inst->s.time = t + h;
    inst->s.steps++;
    return fmi2OK;
}

#ifndef OMIT_CANCEL_STEP
EXPORT fmi2Status fmi2CancelStep(fmi2Component c) { (void)c; return fmi2Error; }
#endif

EXPORT fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *v) {
    (void)c; (void)s; (void)v;
    return fmi2Discard;
}

EXPORT fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *v) {
    if (s != fmi2LastSuccessfulTime) return fmi2Discard;
    *v = ((Instance *)c)->s.time;
    return fmi2OK;
}

EXPORT fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *v) {
    (void)c; (void)s; (void)v;
    return fmi2Discard;
}

EXPORT fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *v) {
    (void)c;
    if (s != fmi2Terminated) return fmi2Discard;
    *v = 0;
    return fmi2OK;
}

EXPORT fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *v) {
    (void)c; (void)s; (void)v;
    return fmi2Discard;
}
