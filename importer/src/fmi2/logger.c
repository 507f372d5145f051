/* Host logger for FMI 2.0 FMUs.
 *
 * fmi2CallbackLogger is C-variadic; this shim formats the message with vsnprintf and hands the
 * finished text to the Rust sink named in the componentEnvironment. It has no global state: the
 * environment carries both the forwarding function and the per-instance buffer.
 */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

typedef void (*fmi_import_log_forward)(void *sink, const char *instance_name, int status,
                                    const char *category, const char *message);

/* Layout shared with `LoggerEnv` in logger.rs (#[repr(C)]). */
typedef struct {
    fmi_import_log_forward forward;
    void *sink;
} fmi_import_logger_env;

void fmi_import_fmi2_logger(void *component_environment, const char *instance_name, int status,
                         const char *category, const char *message, ...) {
    fmi_import_logger_env *env = (fmi_import_logger_env *)component_environment;
    char small[1024];
    char *text = small;
    char *large = NULL;
    va_list args;
    int n;

    if (env == NULL || env->forward == NULL) {
        return;
    }
    if (message == NULL) {
        env->forward(env->sink, instance_name, status, category, "");
        return;
    }
    va_start(args, message);
    n = vsnprintf(small, sizeof small, message, args);
    va_end(args);
    if (n < 0) {
        /* A format the C library rejects: pass the raw format string on. */
        text = (char *)message;
    } else if ((size_t)n >= sizeof small) {
        large = (char *)malloc((size_t)n + 1);
        if (large != NULL) {
            va_start(args, message);
            vsnprintf(large, (size_t)n + 1, message, args);
            va_end(args);
            text = large;
        }
    }
    env->forward(env->sink, instance_name, status, category, text);
    free(large);
}

/* Memory callbacks handed to FMUs that use them. */
void *fmi_import_fmi2_allocate(size_t nobj, size_t size) {
    return calloc(nobj, size);
}

void fmi_import_fmi2_free(void *obj) {
    free(obj);
}
