/* ViscoElasticJoint written by hand in plain C, as the benchmark's anchor: what one exact step
 * of the joint costs without a framework. The same parameters, defaults, value references and
 * outputs as the Rust ViscoElasticJoint FMU (models/viscoelastic_joint), Co-Simulation only.
 *
 * States x = (q, q', theta, theta'); with the input u held over a step, x' = A x + c u is
 * affine, and the step is exact: x(t + h) = Phi x(t) + Psi c u, Phi = e^{A h},
 * Psi = int_0^h e^{A s} ds. Phi and the column g = Psi c are computed once per step size (from
 * the exponential of the 8x8 block matrix [[A h, h I], [0, 0]], by scaling and squaring of its
 * Taylor series) at the first step of that size: a step is then 20 multiply-adds and the
 * outputs.
 *
 * Real value references: 0 M, 1 B, 2 K_J, 3 D_J, 5 dtheta_max, 6 q0, 7 dq0, 8 theta0, 9 dtheta0
 * (parameters), 10 u (input), 11 q, 12 dq, 13 theta, 14 dtheta, 15 phi, 16 tau_J, 17 epsilon
 * (outputs), 18 dtheta_state (local). Integer (enumeration) 4 source: 1 velocity, 2
 * acceleration, 3 torque. FMU states are not supported.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2_types.h"

#define API __attribute__((visibility("default")))
#define TOKEN "{5d0c7a52-94e1-4b53-9f0e-6a1c0de2b7a4}"
#define N 4
#define NREAL 19

enum { VELOCITY = 1, ACCELERATION = 2, TORQUE = 3 };
enum { M_, B_, KJ, DJ, SOURCE_, DTHMAX, Q0, DQ0, TH0, DTH0, U, Q, DQ, TH, DTH, PHI, TAUJ, EPS, DTHS };

typedef struct {
    double r[NREAL];   /* Real variables by value reference (r[SOURCE_] unused) */
    int source;
    double x[N];
    double time;
    /* The transition for step cached_h (0: none) and the parameters it was computed with
       (fixed after initialization, so checked there, and kept over fmi2Reset). */
    double cached_h, cached_p[4];
    int cached_source;
    double phi[N][N], g[N];
    fmi2CallbackFunctions cb;
    char *name;
} Joint;

static void say(Joint *j, fmi2Status s, const char *msg, double v) {
    if (j->cb.logger) j->cb.logger(j->cb.componentEnvironment, j->name, s, "logStatusError", msg, v);
}

static void defaults(Joint *j) {
    memset(j->r, 0, sizeof j->r);
    memset(j->x, 0, sizeof j->x);
    j->r[M_] = 1.0;
    j->r[B_] = 1.0 / 3.0;
    j->r[KJ] = 100.0;
    j->r[DJ] = 0.0;
    j->r[DTHMAX] = 1.0;
    j->source = VELOCITY;
    j->time = 0.0;
}

/* A of the current source and its input column c. */
static void affine_system(const Joint *j, double a[N][N], double b[N]) {
    double m = j->r[M_], bm = j->r[B_], k = j->r[KJ], d = j->r[DJ];
    memset(a, 0, sizeof(double) * N * N);
    memset(b, 0, sizeof(double) * N);
    a[0][1] = 1.0;
    a[1][0] = -k / m;
    a[1][1] = -d / m;
    a[1][2] = k / m;
    if (j->source == VELOCITY) {
        b[1] = d / m;
        b[2] = 1.0;
        return;
    }
    a[1][3] = d / m;
    a[2][3] = 1.0;
    if (j->source == ACCELERATION) {
        b[3] = 1.0;
    } else {
        a[3][0] = k / bm;
        a[3][1] = d / bm;
        a[3][2] = -k / bm;
        a[3][3] = -d / bm;
        b[3] = 1.0 / bm;
    }
}

#define E (2 * N)

static void matmul(double out[E][E], double l[E][E], double r[E][E]) {
    double t[E][E];
    int i, k, c;
    for (i = 0; i < E; i++)
        for (c = 0; c < E; c++) {
            double s = 0.0;
            for (k = 0; k < E; k++) s += l[i][k] * r[k][c];
            t[i][c] = s;
        }
    memcpy(out, t, sizeof t);
}

/* Phi and g = Psi c for step h, from e^{[[A h, h I], [0, 0]]} = [[Phi, Psi], [0, I]]. */
static int transition(Joint *j, double h) {
    double a[N][N], b[N], m[E][E], term[E][E], sum[E][E], norm = 0.0;
    int i, c, p, squarings = 0;
    affine_system(j, a, b);
    memset(m, 0, sizeof m);
    for (i = 0; i < N; i++) {
        for (c = 0; c < N; c++) m[i][c] = a[i][c] * h;
        m[i][N + i] = h;
    }
    for (i = 0; i < E; i++) {
        double row = 0.0;
        for (c = 0; c < E; c++) row += fabs(m[i][c]);
        if (row > norm) norm = row;
    }
    if (!isfinite(norm)) return 0;
    while (norm > 0.25 && squarings < 1000) {
        norm *= 0.5;
        squarings++;
    }
    for (i = 0; i < E; i++)
        for (c = 0; c < E; c++) m[i][c] = ldexp(m[i][c], -squarings);
    /* Taylor series to degree 18: the remainder is below 0.25^19 / 19! relative. */
    memset(sum, 0, sizeof sum);
    memset(term, 0, sizeof term);
    for (i = 0; i < E; i++) sum[i][i] = term[i][i] = 1.0;
    for (p = 1; p <= 18; p++) {
        matmul(term, term, m);
        for (i = 0; i < E; i++)
            for (c = 0; c < E; c++) {
                term[i][c] /= p;
                sum[i][c] += term[i][c];
            }
    }
    while (squarings-- > 0) matmul(sum, sum, sum);
    for (i = 0; i < N; i++) {
        j->g[i] = 0.0;
        for (c = 0; c < N; c++) {
            j->phi[i][c] = sum[i][c];
            j->g[i] += sum[i][N + c] * b[c];
        }
        for (c = 0; c < N; c++)
            if (!isfinite(j->phi[i][c]) || !isfinite(j->g[i])) return 0;
    }
    j->cached_h = h;
    memcpy(j->cached_p, j->r, sizeof j->cached_p);
    j->cached_source = j->source;
    return 1;
}

static void outputs(Joint *j) {
    double dth = j->source == VELOCITY ? j->r[U] : j->x[3];
    j->r[Q] = j->x[0];
    j->r[DQ] = j->x[1];
    j->r[TH] = j->x[2];
    j->r[DTH] = dth;
    j->r[PHI] = j->x[2] - j->x[0];
    j->r[TAUJ] = j->r[KJ] * j->r[PHI] + j->r[DJ] * (dth - j->x[1]);
    j->r[EPS] = j->x[1] / j->r[DTHMAX];
    j->r[DTHS] = j->x[3];
}

API fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean noSetPrior) {
    Joint *j = (Joint *)c;
    double x[N], u = j->r[U];
    int i, k;
    (void)noSetPrior;
    if (!(h > 0.0) || !isfinite(h)) {
        say(j, fmi2Error, "communicationStepSize %g must be finite and > 0", h);
        return fmi2Error;
    }
    if (h != j->cached_h && !transition(j, h)) {
        say(j, fmi2Error, "the transition for step %g is not finite", h);
        return fmi2Error;
    }
    for (i = 0; i < N; i++) {
        double s = j->g[i] * u;
        for (k = 0; k < N; k++) s += j->phi[i][k] * j->x[k];
        x[i] = s;
    }
    for (i = 0; i < N; i++) {
        if (!isfinite(x[i])) {
            say(j, fmi2Discard, "state not finite after the step from t = %g", t);
            return fmi2Discard;
        }
        j->x[i] = x[i];
    }
    j->time = t + h;
    outputs(j);
    return fmi2OK;
}

API const char *fmi2GetTypesPlatform(void) { return "default"; }
API const char *fmi2GetVersion(void) { return "2.0"; }
API fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String k[]) {
    (void)c; (void)on; (void)n; (void)k;
    return fmi2OK;
}

API fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String token, fmi2String resources,
                                  const fmi2CallbackFunctions *cb, fmi2Boolean visible, fmi2Boolean logging) {
    Joint *j;
    (void)resources; (void)visible; (void)logging;
    if (!cb || type != fmi2CoSimulation || !token || strcmp(token, TOKEN) != 0) return NULL;
    j = (Joint *)calloc(1, sizeof *j);
    if (!j) return NULL;
    j->cb = *cb;
    j->name = strdup(name ? name : "");
    defaults(j);
    return j;
}

API void fmi2FreeInstance(fmi2Component c) {
    Joint *j = (Joint *)c;
    if (j) free(j->name);
    free(j);
}

API fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean td, fmi2Real tol, fmi2Real start, fmi2Boolean sd, fmi2Real stop) {
    (void)td; (void)tol; (void)sd; (void)stop;
    ((Joint *)c)->time = start;
    return fmi2OK;
}

API fmi2Status fmi2EnterInitializationMode(fmi2Component c) { (void)c; return fmi2OK; }

API fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    Joint *j = (Joint *)c;
    const double *r = j->r;
    if (!(r[M_] > 0.0) || !(r[B_] > 0.0) || !(r[KJ] >= 0.0) || !(r[DJ] >= 0.0) || !(r[DTHMAX] > 0.0)
        || j->source < VELOCITY || j->source > TORQUE) {
        say(j, fmi2Error, "parameters out of their domain (M = %g, ...)", r[M_]);
        return fmi2Error;
    }
    j->x[0] = r[Q0];
    j->x[1] = r[DQ0];
    j->x[2] = r[TH0];
    j->x[3] = r[DTH0];
    if (j->source != j->cached_source || memcmp(j->cached_p, j->r, sizeof j->cached_p) != 0) j->cached_h = 0.0;
    outputs(j);
    return fmi2OK;
}

API fmi2Status fmi2Terminate(fmi2Component c) { (void)c; return fmi2OK; }
API fmi2Status fmi2Reset(fmi2Component c) { defaults((Joint *)c); return fmi2OK; }

API fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real v[]) {
    Joint *j = (Joint *)c;
    size_t i;
    outputs(j);
    for (i = 0; i < n; i++) {
        if (vr[i] >= NREAL || vr[i] == SOURCE_) return fmi2Error;
        v[i] = j->r[vr[i]];
    }
    return fmi2OK;
}

API fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real v[]) {
    Joint *j = (Joint *)c;
    size_t i;
    for (i = 0; i < n; i++) {
        if (vr[i] > U || vr[i] == SOURCE_) return fmi2Error;
        j->r[vr[i]] = v[i];
    }
    return fmi2OK;
}

API fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[]) {
    size_t i;
    for (i = 0; i < n; i++) {
        if (vr[i] != SOURCE_) return fmi2Error;
        v[i] = ((Joint *)c)->source;
    }
    return fmi2OK;
}

API fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer v[]) {
    size_t i;
    for (i = 0; i < n; i++) {
        if (vr[i] != SOURCE_) return fmi2Error;
        ((Joint *)c)->source = v[i];
    }
    return fmi2OK;
}

/* No Boolean or String variables, no FMU states, no derivatives, no asynchronous steps. */
#define REFUSE(decl) API fmi2Status decl { return fmi2Error; }
REFUSE(fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean v[]))
REFUSE(fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean v[]))
REFUSE(fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String v[]))
REFUSE(fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String v[]))
REFUSE(fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *s))
REFUSE(fmi2SetFMUstate(fmi2Component c, fmi2FMUstate s))
REFUSE(fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *s))
REFUSE(fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate s, size_t *n))
REFUSE(fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate s, fmi2Byte b[], size_t n))
REFUSE(fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte b[], size_t n, fmi2FMUstate *s))
REFUSE(fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[], size_t nu,
                                    const fmi2ValueReference z[], size_t nz, const fmi2Real dz[], fmi2Real du[]))
REFUSE(fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                   const fmi2Integer order[], const fmi2Real v[]))
REFUSE(fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                    const fmi2Integer order[], fmi2Real v[]))
REFUSE(fmi2CancelStep(fmi2Component c))
REFUSE(fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *v))
REFUSE(fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *v))
REFUSE(fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *v))
REFUSE(fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *v))

API fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *v) {
    if (s != fmi2LastSuccessfulTime) return fmi2Discard;
    *v = ((Joint *)c)->time;
    return fmi2OK;
}
