/* The C host of `harness bench`: loads an FMI 2.0 Co-Simulation binary with dlopen and times
 * fmi2DoStep from C, so that the figures are the FMU's own cost plus an indirect call.
 *
 *   bench_host BINARY GUID RESOURCE_URI steps H STEPS_PER_ROUND ROUNDS STEPS_PER_RUN
 *       prints ROUNDS lines "ns_per_step": each round times STEPS_PER_ROUND calls of
 *       fmi2DoStep(t, H); a run restarts (fmi2Reset and initialization, not timed) after
 *       STEPS_PER_RUN steps.
 *   bench_host BINARY GUID RESOURCE_URI once T REPS ROUNDS H
 *       prints ROUNDS lines "ns_per_call": each round times REPS calls of one fmi2DoStep(T, H),
 *       each from a freshly initialized run (fmi2Reset and initialization, not timed).
 *   bench_host - - - loop 0 STEPS_PER_ROUND ROUNDS 0
 *       the host's own cost per call: the same loop calling an empty function through the same
 *       function pointer type, no FMU.
 * Optional trailing arguments excite the model, so that figures are not those of a model at
 * rest (whose caches answer every evaluation):
 *   VR=VALUE   fmi2SetReal(VR, VALUE) before every initialization (a start value or an input);
 *   ~VR=AMP    fmi2SetReal(VR, AMP sin(2 pi t)) before every fmi2DoStep (a moving input; the
 *              call is part of the timed loop).
 * Times are the thread's CPU time (CLOCK_THREAD_CPUTIME_ID): on a shared machine the time the
 * process waits for a core is not counted. Exits 1 with a message on stderr when a call fails.
 */
#define _POSIX_C_SOURCE 200809L
#include <dlfcn.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

typedef void *fmi2Component;
typedef int fmi2Status;
typedef void (*Logger)(void *, const char *, fmi2Status, const char *, const char *, ...);
typedef struct {
    Logger logger;
    void *(*allocate)(size_t, size_t);
    void (*release)(void *);
    void (*step_finished)(void *, fmi2Status);
    void *env;
} Callbacks;
typedef fmi2Component (*Instantiate)(const char *, int, const char *, const char *, const Callbacks *, int, int);
typedef fmi2Status (*Setup)(fmi2Component, int, double, double, int, double);
typedef fmi2Status (*Plain)(fmi2Component);
typedef fmi2Status (*DoStep)(fmi2Component, double, double, int);
typedef void (*Free)(fmi2Component);
typedef fmi2Status (*SetReal)(fmi2Component, const unsigned int *, size_t, const double *);

static void logger(void *env, const char *name, fmi2Status s, const char *cat, const char *msg, ...) {
    va_list ap;
    (void)env; (void)cat;
    if (s < 2) return;
    fprintf(stderr, "%s: ", name);
    va_start(ap, msg);
    vfprintf(stderr, msg, ap);
    va_end(ap);
    fputc('\n', stderr);
}

static void *allocate(size_t n, size_t size) { return calloc(n, size); }

static fmi2Status empty_step(fmi2Component c, double t, double h, int last) {
    (void)c; (void)t; (void)h; (void)last;
    return 0;
}

static double now_ns(void) {
    struct timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return (double)ts.tv_sec * 1e9 + (double)ts.tv_nsec;
}

static void *sym(void *lib, const char *name) {
    void *f = dlsym(lib, name);
    if (!f) {
        fprintf(stderr, "the binary does not export %s\n", name);
        exit(1);
    }
    return f;
}

static Setup setup;
static Plain enter, leave, terminate, reset;
static SetReal set_real;

/* The excitation of the trailing arguments. */
#define MAX_SETS 16
static unsigned int set_vr[MAX_SETS];
static double set_value[MAX_SETS];
static int n_sets = 0;
static unsigned int vary_vr;
static double vary_amp;
static int varies = 0;

static void check(fmi2Status s, const char *what) {
    if (s > 1) {
        fprintf(stderr, "%s returned status %d\n", what, s);
        exit(1);
    }
}

/* Reset (after the first run) and initialize at time 0. */
static void start(fmi2Component c, int first) {
    if (!first) {
        check(terminate(c), "fmi2Terminate");
        check(reset(c), "fmi2Reset");
    }
    if (n_sets > 0) check(set_real(c, set_vr, (size_t)n_sets, set_value), "fmi2SetReal");
    check(setup(c, 0, 0.0, 0.0, 0, 0.0), "fmi2SetupExperiment");
    check(enter(c), "fmi2EnterInitializationMode");
    check(leave(c), "fmi2ExitInitializationMode");
}

int main(int argc, char **argv) {
    static Callbacks cb = {logger, allocate, free, NULL, NULL};
    void *lib;
    fmi2Component c = NULL;
    DoStep step = empty_step;
    double h, t = 0.0;
    long per_round, rounds, per_run, r, k, in_run = 0;
    if (argc < 9) {
        fprintf(stderr, "usage: bench_host BINARY GUID RESOURCE_URI steps|once|loop H|T ... (see the source)\n");
        return 2;
    }
    for (k = 9; k < argc; k++) {
        const char *a = argv[k];
        char *end;
        int vary = a[0] == '~';
        unsigned long vr = strtoul(a + vary, &end, 10);
        double v;
        if (*end != '=') {
            fprintf(stderr, "bad excitation %s (VR=VALUE or ~VR=AMP)\n", a);
            return 2;
        }
        v = atof(end + 1);
        if (vary) {
            vary_vr = (unsigned int)vr;
            vary_amp = v;
            varies = 1;
        } else if (n_sets < MAX_SETS) {
            set_vr[n_sets] = (unsigned int)vr;
            set_value[n_sets++] = v;
        }
    }
    per_round = atol(argv[6]);
    rounds = atol(argv[7]);
    if (per_round < 1 || rounds < 1) {
        fprintf(stderr, "steps per round and rounds must be >= 1\n");
        return 2;
    }
    if (strcmp(argv[4], "loop") == 0) {
        volatile DoStep through = empty_step;
        for (r = 0; r < rounds; r++) {
            double begin = now_ns();
            for (k = 0; k < per_round; k++) check(through(NULL, (double)k, 1e-3, 1), "empty");
            printf("%.3f\n", (now_ns() - begin) / (double)per_round);
        }
        return 0;
    }
    lib = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (!lib) {
        fprintf(stderr, "cannot load %s: %s\n", argv[1], dlerror());
        return 1;
    }
    setup = (Setup)sym(lib, "fmi2SetupExperiment");
    enter = (Plain)sym(lib, "fmi2EnterInitializationMode");
    leave = (Plain)sym(lib, "fmi2ExitInitializationMode");
    terminate = (Plain)sym(lib, "fmi2Terminate");
    reset = (Plain)sym(lib, "fmi2Reset");
    step = (DoStep)sym(lib, "fmi2DoStep");
    set_real = (SetReal)sym(lib, "fmi2SetReal");
    c = ((Instantiate)sym(lib, "fmi2Instantiate"))("bench", 1, argv[2], argv[3], &cb, 0, 0);
    if (!c) {
        fprintf(stderr, "fmi2Instantiate returned NULL\n");
        return 1;
    }
    start(c, 1);
    if (strcmp(argv[4], "once") == 0) {
        double t0 = atof(argv[5]);
        h = atof(argv[8]);
        for (r = 0; r < rounds; r++) {
            double spent = 0.0;
            for (k = 0; k < per_round; k++) {
                double begin;
                if (r > 0 || k > 0) start(c, 0);
                begin = now_ns();
                check(step(c, t0, h, 1), "fmi2DoStep");
                spent += now_ns() - begin;
            }
            printf("%.3f\n", spent / (double)per_round);
        }
    } else if (strcmp(argv[4], "steps") == 0) {
        h = atof(argv[5]);
        per_run = atol(argv[8]);
        if (per_run < 1) per_run = per_round;
        for (r = 0; r < rounds; r++) {
            double spent = 0.0;
            long done = 0;
            while (done < per_round) {
                long n = per_round - done, i;
                double begin;
                if (in_run == per_run) {
                    start(c, 0);
                    in_run = 0;
                    t = 0.0;
                }
                if (n > per_run - in_run) n = per_run - in_run;
                begin = now_ns();
                for (i = 0; i < n; i++) {
                    if (varies) {
                        double u = vary_amp * sin(6.283185307179586 * t);
                        check(set_real(c, &vary_vr, 1, &u), "fmi2SetReal");
                    }
                    check(step(c, t, h, 1), "fmi2DoStep");
                    in_run++;
                    t = (double)in_run * h;
                }
                spent += now_ns() - begin;
                done += n;
            }
            printf("%.3f\n", spent / (double)per_round);
        }
    } else {
        fprintf(stderr, "unknown mode %s\n", argv[4]);
        return 2;
    }
    check(terminate(c), "fmi2Terminate");
    ((Free)sym(lib, "fmi2FreeInstance"))(c);
    return 0;
}
