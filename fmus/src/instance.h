/*
 * instance.h -- an FMU instance and its call-sequence state machine, independent of the
 * FMI version. fmi2Functions.c and fmi3Functions.c are thin adapters onto these functions.
 *
 * Every function takes the name of the FMI function being served (fname) for its log
 * messages. A call in a state where the standard does not allow it returns STATUS_ERROR
 * after logging "fname: ... not allowed in <state>"; the state is left as it was, as it is
 * for refused values (unknown value reference, output set, non-finite value, parameter out
 * of range). A failed computation (initialization or step) puts the instance into
 * STATE_ERROR, from which only get (for diagnostics), reset and free are allowed.
 */
#ifndef INSTANCE_H
#define INSTANCE_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "model.h"

/* Same numbering as fmi2Status and fmi3Status. */
typedef enum { STATUS_OK, STATUS_WARNING, STATUS_DISCARD, STATUS_ERROR, STATUS_FATAL } Status;

typedef enum {
    STATE_INSTANTIATED = 1 << 0,
    STATE_INITIALIZATION = 1 << 1,
    STATE_STEP = 1 << 2,
    STATE_TERMINATED = 1 << 3,
    STATE_ERROR = 1 << 4
} InstanceState;

#define ANY_STATE (STATE_INSTANTIATED | STATE_INITIALIZATION | STATE_STEP | STATE_TERMINATED | STATE_ERROR)

/* Log categories of the modelDescription. Errors, discards and warnings are logged unless
 * disabled by name through SetDebugLogging; logCalls (debug) only when logging is on. */
typedef enum {
    LOG_CALLS = 1 << 0,
    LOG_WARNING = 1 << 1,
    LOG_DISCARD = 1 << 2,
    LOG_ERROR = 1 << 3
} LogCategory;

/* Any function pointer type; cast back to the importer's logger type before calling. */
typedef void (*AnyFunction)(void);

struct ModelInstance;

/* Passes one formatted message to the importer's logger (written by the FMI adapter). */
typedef void (*LogSink)(const struct ModelInstance *inst, Status status, const char *category,
                        const char *message);

/* Communication time as base + n h: an integer count of equal steps, rebased when the
 * step size changes, so that time does not drift by accumulated rounding. */
typedef struct {
    double base; /* [s] */
    double h;    /* step size being counted [s], 0 before the first step */
    uint64_t n;
} StepClock;

typedef struct ModelInstance {
    char *name;
    InstanceState state;
    unsigned log_mask;        /* enabled log categories, bits of LogCategory */
    LogSink sink;
    AnyFunction importer_logger;
    void *importer_env;
    double start_time;        /* [s] */
    StepClock clock;
    bool outputs_stale;       /* in initialization mode: a value was set since outputs were computed */
    ModelData data;
} ModelInstance;

ModelInstance *instance_new(const char *name, LogSink sink, AnyFunction importer_logger,
                            void *importer_env, bool logging_on);
void instance_free(ModelInstance *inst);

void instance_log(const ModelInstance *inst, Status status, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

/* Logs an error and returns false unless the instance is in one of the states (bit set). */
bool instance_allowed(ModelInstance *inst, const char *fname, unsigned states);

/* For functions and capabilities this FMU does not provide: logs and returns STATUS_ERROR. */
Status instance_unsupported(ModelInstance *inst, const char *fname);

/* For get/set of a type this FMU has no variables of: OK for nvr == 0, else an error. */
Status instance_no_variables(ModelInstance *inst, const char *fname, size_t nvr);

Status instance_set_debug_logging(ModelInstance *inst, const char *fname, bool on, size_t n,
                                  const char *const categories[]);
Status instance_setup_experiment(ModelInstance *inst, const char *fname, double start_time);
Status instance_enter_initialization(ModelInstance *inst, const char *fname, double start_time);
Status instance_exit_initialization(ModelInstance *inst, const char *fname);
Status instance_do_step(ModelInstance *inst, const char *fname, double t, double h);
Status instance_terminate(ModelInstance *inst, const char *fname);
Status instance_reset(ModelInstance *inst, const char *fname);

/* FMU state (canGetAndSetFMUstate), for models whose config.h defines
 * MODEL_CAN_GET_AND_SET_STATE (ModelData owns no heap memory, so a copy is the state):
 * get allocates a snapshot of the instance (or overwrites *state if it is one already),
 * set restores it, free releases it and sets *state to NULL. Other models: unsupported. */
Status instance_get_state(ModelInstance *inst, const char *fname, void **state);
Status instance_set_state(ModelInstance *inst, const char *fname, const void *state);
Status instance_free_state(ModelInstance *inst, const char *fname, void **state);

/* Current communication time [s]. */
double instance_time(const ModelInstance *inst);

/* Values held by the variables vr[0..nvr) (an array counts its elements; unknown: 1). */
size_t instance_value_count(const uint32_t vr[], size_t nvr);

Status instance_get_float64(ModelInstance *inst, const char *fname, const uint32_t vr[], size_t nvr,
                            double values[]);
Status instance_set_float64(ModelInstance *inst, const char *fname, const uint32_t vr[], size_t nvr,
                            const double values[]);
Status instance_get_int32(ModelInstance *inst, const char *fname, const uint32_t vr[], size_t nvr,
                          int32_t values[]);
Status instance_set_int32(ModelInstance *inst, const char *fname, const uint32_t vr[], size_t nvr,
                          const int32_t values[]);

#endif /* INSTANCE_H */
