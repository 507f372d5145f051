/* A minimal FMI 3.0 Co-Simulation FMU, written independently of the elastic-fmu exporter, to
 * test the harness's FMI 3.0 importer against a third-party binary.
 *
 * Model: x' = -r x with r = k (mode plain) or 2 k (mode doubled), solved exactly in each step.
 * When x falls to `threshold` an event recharges it: x := x0 and `events` counts up. From a
 * recharge the next event is T = ln(x0 / threshold) / r later, so events fall at n T and
 * x(t) = x0 exp(-r (t - n T)) in between.
 *
 * Event handling follows the instantiation flags:
 *   earlyReturnAllowed: fmi3DoStep stops at the event (earlyReturn, lastSuccessfulTime = t_e);
 *   eventModeUsed: the recharge waits for fmi3UpdateDiscreteStates (eventHandlingNeeded), and a
 *     step cannot cross an event (with early return forbidden the step is refused);
 *   neither: the recharge happens inside the step.
 * max_events > 0 asks for termination (terminateSimulation) when `events` reaches it.
 * A non-positive k makes fmi3DoStep fail with fmi3Error. Compile with
 * -DOMIT_EVALUATE_DISCRETE_STATES to leave a required function out of the binary.
 *
 * Value references: 0 time, 1 k, 2 x0, 3 threshold, 4 x, 5 der(x), 6 events (Int32),
 * 7 reached (Boolean), 8 x32 (Float32 copy of x), 9 count8 (UInt8 = events mod 256),
 * 10 label (String), 11 mode (Enumeration: 1 plain, 2 doubled), 14 z = x - threshold
 * (event indicator), 15 max_events (Int32). 12 and 13 are an array and a Binary in the
 * description, not implemented here.
 */
#include <math.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef void *fmi3Instance;
typedef void *fmi3InstanceEnvironment;
typedef void *fmi3FMUState;
typedef uint32_t fmi3ValueReference;
typedef const char *fmi3String;
typedef uint8_t fmi3Byte;
typedef enum { fmi3OK, fmi3Warning, fmi3Discard, fmi3Error, fmi3Fatal } fmi3Status;
typedef void (*fmi3LogMessageCallback)(fmi3InstanceEnvironment, fmi3Status, fmi3String, fmi3String);
typedef void (*fmi3IntermediateUpdateCallback)(fmi3InstanceEnvironment, double, bool, bool, bool, bool,
                                               bool *, double *);

#define EXPORT __attribute__((visibility("default")))
#define TOKEN "{d3c4a7e2-5b1f-4c8e-9a60-3f3e0c1d0a03}"

enum Mode { INSTANTIATED, INITIALIZATION, STEP, EVENT, TERMINATED };

typedef struct {
    double k, x0, threshold, x, time;
    int32_t events, max_events;
    int64_t mode;
    bool pending; /* an event reached in Event Mode, recharge not yet done */
    int fmi_mode;
    char label[64];
} State;

typedef struct {
    State s;
    bool event_mode_used, early_return_allowed;
    fmi3InstanceEnvironment env;
    fmi3LogMessageCallback log;
} Instance;

static void logf_(Instance *inst, fmi3Status status, const char *category, const char *fmt, double a, double b) {
    char text[256];
    if (!inst->log) return;
    snprintf(text, sizeof text, fmt, a, b);
    inst->log(inst->env, status, category, text);
}

static double rate(const State *s) { return s->mode == 2 ? 2.0 * s->k : s->k; }

EXPORT const char *fmi3GetVersion(void) { return "3.0"; }

EXPORT fmi3Status fmi3SetDebugLogging(fmi3Instance c, bool on, size_t n, const fmi3String cats[]) {
    (void)c; (void)on; (void)n; (void)cats;
    return fmi3OK;
}

EXPORT fmi3Instance fmi3InstantiateCoSimulation(fmi3String name, fmi3String token, fmi3String resources, bool visible,
                                                bool logging, bool event_mode_used, bool early_return_allowed,
                                                const fmi3ValueReference required[], size_t n_required,
                                                fmi3InstanceEnvironment env, fmi3LogMessageCallback log,
                                                fmi3IntermediateUpdateCallback intermediate) {
    Instance *inst;
    (void)name; (void)resources; (void)visible; (void)logging; (void)required; (void)n_required; (void)intermediate;
    if (token == NULL || strcmp(token, TOKEN) != 0) {
        if (log) log(env, fmi3Error, "logStatusError", "wrong instantiation token");
        return NULL;
    }
    if (resources == NULL || resources[0] != '/' || resources[strlen(resources) - 1] != '/') {
        if (log) log(env, fmi3Error, "logStatusError", "resourcePath must be absolute with a trailing '/'");
        return NULL;
    }
    inst = (Instance *)calloc(1, sizeof(Instance));
    if (!inst) return NULL;
    inst->env = env;
    inst->log = log;
    inst->event_mode_used = event_mode_used;
    inst->early_return_allowed = early_return_allowed;
    inst->s.k = 1.0;
    inst->s.x0 = 1.0;
    inst->s.threshold = 0.25;
    inst->s.x = 1.0;
    inst->s.mode = 1;
    inst->s.fmi_mode = INSTANTIATED;
    strcpy(inst->s.label, "decay");
    return inst;
}

EXPORT void fmi3FreeInstance(fmi3Instance c) { free(c); }

EXPORT fmi3Status fmi3EnterInitializationMode(fmi3Instance c, bool tol_defined, double tol, double start,
                                              bool stop_defined, double stop) {
    Instance *inst = (Instance *)c;
    (void)tol_defined; (void)tol; (void)stop_defined; (void)stop;
    if (inst->s.fmi_mode != INSTANTIATED) return fmi3Error;
    inst->s.time = start;
    inst->s.fmi_mode = INITIALIZATION;
    return fmi3OK;
}

EXPORT fmi3Status fmi3ExitInitializationMode(fmi3Instance c) {
    Instance *inst = (Instance *)c;
    if (inst->s.fmi_mode != INITIALIZATION) return fmi3Error;
    inst->s.x = inst->s.x0;
    inst->s.fmi_mode = inst->event_mode_used ? EVENT : STEP;
    return fmi3OK;
}

EXPORT fmi3Status fmi3EnterEventMode(fmi3Instance c) {
    Instance *inst = (Instance *)c;
    if (!inst->event_mode_used || inst->s.fmi_mode != STEP) {
        logf_(inst, fmi3Error, "logStatusError", "fmi3EnterEventMode outside Step Mode", 0, 0);
        return fmi3Error;
    }
    inst->s.fmi_mode = EVENT;
    return fmi3OK;
}

EXPORT fmi3Status fmi3UpdateDiscreteStates(fmi3Instance c, bool *again, bool *terminate, bool *nominals,
                                           bool *values, bool *next_defined, double *next) {
    Instance *inst = (Instance *)c;
    if (inst->s.fmi_mode != EVENT) return fmi3Error;
    *again = false;
    *terminate = false;
    *nominals = false;
    *values = false;
    *next_defined = false;
    *next = 0.0;
    if (inst->s.pending) {
        inst->s.pending = false;
        inst->s.x = inst->s.x0;
        inst->s.events += 1;
        *values = true;
        logf_(inst, fmi3OK, "logEvents", "recharge at t = %.17g (x = %g)", inst->s.time, inst->s.x);
        if (inst->s.max_events > 0 && inst->s.events >= inst->s.max_events) *terminate = true;
    }
    return fmi3OK;
}

EXPORT fmi3Status fmi3EnterStepMode(fmi3Instance c) {
    Instance *inst = (Instance *)c;
    if (inst->s.fmi_mode != EVENT) return fmi3Error;
    inst->s.fmi_mode = STEP;
    return fmi3OK;
}

EXPORT fmi3Status fmi3Terminate(fmi3Instance c) {
    ((Instance *)c)->s.fmi_mode = TERMINATED;
    return fmi3OK;
}

EXPORT fmi3Status fmi3Reset(fmi3Instance c) {
    Instance *inst = (Instance *)c;
    State fresh;
    memset(&fresh, 0, sizeof fresh);
    fresh.k = 1.0;
    fresh.x0 = 1.0;
    fresh.threshold = 0.25;
    fresh.x = 1.0;
    fresh.mode = 1;
    fresh.fmi_mode = INSTANTIATED;
    strcpy(fresh.label, "decay");
    inst->s = fresh;
    return fmi3OK;
}

EXPORT fmi3Status fmi3DoStep(fmi3Instance c, double t, double h, bool no_set_prior, bool *event_needed,
                             bool *terminate, bool *early_return, double *last_time) {
    Instance *inst = (Instance *)c;
    State *s = &inst->s;
    double end = t + h, r = rate(s);
    (void)no_set_prior;
    *event_needed = false;
    *terminate = false;
    *early_return = false;
    *last_time = t;
    if (s->fmi_mode != STEP) {
        logf_(inst, fmi3Error, "logStatusError", "fmi3DoStep outside Step Mode", 0, 0);
        return fmi3Error;
    }
    if (s->pending) {
        logf_(inst, fmi3Error, "logStatusError", "the event at t = %.17g was not handled", s->time, 0);
        return fmi3Error;
    }
    if (!(s->k > 0)) {
        logf_(inst, fmi3Error, "logStatusError", "k = %g must be positive", s->k, 0);
        return fmi3Error;
    }
    if (fabs(t - s->time) > 1e-9 * (1.0 + fabs(t))) {
        logf_(inst, fmi3Error, "logStatusError", "step starts at %.17g but the FMU is at %.17g", t, s->time);
        return fmi3Error;
    }
    for (;;) {
        /* Time to the next event from (s->time, s->x). */
        double dt_event = s->x > s->threshold ? log(s->x / s->threshold) / r : 0.0;
        double t_event = s->time + dt_event;
        if (t_event > end || s->threshold <= 0) {
            s->x *= exp(-r * (end - s->time));
            s->time = end;
            *last_time = end;
            return fmi3OK;
        }
        /* The event falls inside the step (or at its end). */
        s->x = s->threshold;
        s->time = t_event;
        if (inst->event_mode_used) {
            s->pending = true;
            *event_needed = true;
            *last_time = t_event;
            if (t_event < end) {
                if (!inst->early_return_allowed) {
                    logf_(inst, fmi3Error, "logStatusError",
                          "event at t = %.17g inside the step to %.17g: allow early return", t_event, end);
                    return fmi3Error;
                }
                *early_return = true;
            }
            return fmi3OK;
        }
        s->x = s->x0;
        s->events += 1;
        logf_(inst, fmi3OK, "logEvents", "recharge at t = %.17g (x = %g)", t_event, s->x);
        if (s->max_events > 0 && s->events >= s->max_events) {
            *terminate = true;
            *last_time = t_event;
            return fmi3OK;
        }
        if (inst->early_return_allowed && t_event < end) {
            *early_return = true;
            *last_time = t_event;
            return fmi3OK;
        }
    }
}

/* ----- values ----- */

#define CHECK_N(nvr, nv) \
    do { if ((nvr) != (nv)) return fmi3Error; } while (0)

EXPORT fmi3Status fmi3GetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, double v[], size_t nv) {
    State *s = &((Instance *)c)->s;
    size_t i;
    CHECK_N(nvr, nv);
    for (i = 0; i < nvr; i++) {
        switch (vr[i]) {
        case 0: v[i] = s->time; break;
        case 1: v[i] = s->k; break;
        case 2: v[i] = s->x0; break;
        case 3: v[i] = s->threshold; break;
        case 4: v[i] = s->x; break;
        case 5: v[i] = -rate(s) * s->x; break;
        case 14: v[i] = s->x - s->threshold; break;
        default: return fmi3Error;
        }
    }
    return fmi3OK;
}

EXPORT fmi3Status fmi3SetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const double v[], size_t nv) {
    Instance *inst = (Instance *)c;
    State *s = &inst->s;
    size_t i;
    CHECK_N(nvr, nv);
    for (i = 0; i < nvr; i++) {
        switch (vr[i]) {
        case 1: s->k = v[i]; break;
        case 2: s->x0 = v[i]; break;
        case 3: s->threshold = v[i]; break;
        default:
            logf_(inst, fmi3Error, "logStatusError", "Float64 value reference %g cannot be set", (double)vr[i], 0);
            return fmi3Error;
        }
    }
    return fmi3OK;
}

/* An accessor of value references handled one by one: BODY runs for each element i with s the
 * instance's state and returns fmi3Error for a reference it does not serve. */
#define ACCESSOR(name, type, body) \
    EXPORT fmi3Status name(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, type v[], size_t nv) { \
        State *s = &((Instance *)c)->s; \
        size_t i; \
        CHECK_N(nvr, nv); \
        for (i = 0; i < nvr; i++) { body } \
        return fmi3OK; \
    }

ACCESSOR(fmi3GetFloat32, float,
         if (vr[i] != 8) return fmi3Error;
         v[i] = (float)s->x;)
ACCESSOR(fmi3GetInt32, int32_t,
         if (vr[i] == 6) v[i] = s->events;
         else if (vr[i] == 15) v[i] = s->max_events;
         else return fmi3Error;)
ACCESSOR(fmi3SetInt32, const int32_t,
         if (vr[i] != 15) return fmi3Error;
         s->max_events = v[i];)
ACCESSOR(fmi3GetUInt8, uint8_t,
         if (vr[i] != 9) return fmi3Error;
         v[i] = (uint8_t)(s->events % 256);)
ACCESSOR(fmi3GetInt64, int64_t,
         if (vr[i] != 11) return fmi3Error;
         v[i] = s->mode;)
ACCESSOR(fmi3SetInt64, const int64_t,
         if (vr[i] != 11 || v[i] < 1 || v[i] > 2) return fmi3Error;
         s->mode = v[i];)
ACCESSOR(fmi3GetBoolean, bool,
         if (vr[i] != 7) return fmi3Error;
         v[i] = s->events > 0;)
ACCESSOR(fmi3GetString, fmi3String,
         if (vr[i] != 10) return fmi3Error;
         v[i] = s->label;)
ACCESSOR(fmi3SetString, const fmi3String,
         if (vr[i] != 10 || v[i] == NULL) return fmi3Error;
         strncpy(s->label, v[i], sizeof(s->label) - 1);)

/* ----- FMU state ----- */

EXPORT fmi3Status fmi3GetFMUState(fmi3Instance c, fmi3FMUState *state) {
    if (*state == NULL) *state = malloc(sizeof(State));
    if (*state == NULL) return fmi3Error;
    memcpy(*state, &((Instance *)c)->s, sizeof(State));
    return fmi3OK;
}

EXPORT fmi3Status fmi3SetFMUState(fmi3Instance c, fmi3FMUState state) {
    if (state == NULL) return fmi3Error;
    memcpy(&((Instance *)c)->s, state, sizeof(State));
    return fmi3OK;
}

EXPORT fmi3Status fmi3FreeFMUState(fmi3Instance c, fmi3FMUState *state) {
    (void)c;
    free(*state);
    *state = NULL;
    return fmi3OK;
}

EXPORT fmi3Status fmi3SerializedFMUStateSize(fmi3Instance c, fmi3FMUState state, size_t *size) {
    (void)c; (void)state;
    *size = sizeof(State);
    return fmi3OK;
}

EXPORT fmi3Status fmi3SerializeFMUState(fmi3Instance c, fmi3FMUState state, fmi3Byte bytes[], size_t size) {
    (void)c;
    if (size != sizeof(State)) return fmi3Error;
    memcpy(bytes, state, size);
    return fmi3OK;
}

EXPORT fmi3Status fmi3DeserializeFMUState(fmi3Instance c, const fmi3Byte bytes[], size_t size, fmi3FMUState *state) {
    (void)c;
    if (size != sizeof(State)) return fmi3Error;
    if (*state == NULL) *state = malloc(sizeof(State));
    if (*state == NULL) return fmi3Error;
    memcpy(*state, bytes, size);
    return fmi3OK;
}

/* ----- functions this model does not support: exported, refusing ----- */

#define REFUSE(name, ...) \
    EXPORT fmi3Status name(__VA_ARGS__) { return fmi3Error; }

REFUSE(fmi3GetInt8, fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, int8_t v[], size_t nv)
REFUSE(fmi3GetInt16, fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, int16_t v[], size_t nv)
REFUSE(fmi3GetUInt16, fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, uint16_t v[], size_t nv)
REFUSE(fmi3GetUInt32, fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, uint32_t v[], size_t nv)
REFUSE(fmi3GetUInt64, fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, uint64_t v[], size_t nv)
REFUSE(fmi3GetBinary, fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, size_t sizes[], const fmi3Byte *v[], size_t nv)
REFUSE(fmi3GetClock, fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, bool v[])
REFUSE(fmi3SetFloat32, fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const float v[], size_t nv)
REFUSE(fmi3SetInt8, fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const int8_t v[], size_t nv)
REFUSE(fmi3SetUInt8, fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const uint8_t v[], size_t nv)
REFUSE(fmi3SetInt16, fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const int16_t v[], size_t nv)
REFUSE(fmi3SetUInt16, fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const uint16_t v[], size_t nv)
REFUSE(fmi3SetUInt32, fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const uint32_t v[], size_t nv)
REFUSE(fmi3SetUInt64, fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const uint64_t v[], size_t nv)
REFUSE(fmi3SetBoolean, fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const bool v[], size_t nv)
REFUSE(fmi3SetBinary, fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const size_t sizes[], const fmi3Byte *const v[], size_t nv)
REFUSE(fmi3SetClock, fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const bool v[])
REFUSE(fmi3GetNumberOfVariableDependencies, fmi3Instance c, fmi3ValueReference vr, size_t *n)
REFUSE(fmi3GetVariableDependencies, fmi3Instance c, fmi3ValueReference vr, size_t a[], fmi3ValueReference b[], size_t d[], int k[], size_t n)
REFUSE(fmi3GetDirectionalDerivative, fmi3Instance c, const fmi3ValueReference u[], size_t nu, const fmi3ValueReference k[], size_t nk, const double seed[], size_t ns, double sens[], size_t nsens)
REFUSE(fmi3GetAdjointDerivative, fmi3Instance c, const fmi3ValueReference u[], size_t nu, const fmi3ValueReference k[], size_t nk, const double seed[], size_t ns, double sens[], size_t nsens)
REFUSE(fmi3EnterConfigurationMode, fmi3Instance c)
REFUSE(fmi3ExitConfigurationMode, fmi3Instance c)
REFUSE(fmi3GetIntervalDecimal, fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, double iv[], int q[])
REFUSE(fmi3GetIntervalFraction, fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, uint64_t a[], uint64_t b[], int q[])
REFUSE(fmi3GetShiftDecimal, fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, double s[])
REFUSE(fmi3GetShiftFraction, fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, uint64_t a[], uint64_t b[])
REFUSE(fmi3SetIntervalDecimal, fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const double iv[])
REFUSE(fmi3SetIntervalFraction, fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const uint64_t a[], const uint64_t b[])
REFUSE(fmi3SetShiftDecimal, fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const double s[])
REFUSE(fmi3SetShiftFraction, fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const uint64_t a[], const uint64_t b[])
#ifndef OMIT_EVALUATE_DISCRETE_STATES
REFUSE(fmi3EvaluateDiscreteStates, fmi3Instance c)
#endif
REFUSE(fmi3GetOutputDerivatives, fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const int32_t orders[], double v[], size_t nv)
