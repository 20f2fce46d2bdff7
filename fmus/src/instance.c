/* instance.c -- FMU instance, call-sequence states and variable access; see instance.h. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "instance.h"

#define MSG_LEN 512

/* A step size within this relative distance of the counted one continues the count. */
#define SAME_STEP_TOLERANCE 1e-9
/* currentCommunicationPoint may differ from the FMU's time by this fraction of a step
 * (a master that accumulates t += h drifts by rounding). */
#define TIME_TOLERANCE 1e-3

#define GET_STATES (STATE_INITIALIZATION | STATE_STEP | STATE_TERMINATED | STATE_ERROR)
#define SET_STATES (STATE_INSTANTIATED | STATE_INITIALIZATION | STATE_STEP)
#define PARAMETER_STATES (STATE_INSTANTIATED | STATE_INITIALIZATION)
#define ALWAYS_LOGGED (LOG_WARNING | LOG_DISCARD | LOG_ERROR)

#ifdef MODEL_FEEDTHROUGH
#define FEEDTHROUGH true
#else
#define FEEDTHROUGH false
#endif

static bool update_outputs(ModelInstance *inst, const char *fname);

static const struct {
    const char *name;
    LogCategory bit;
} LOG_CATEGORIES[] = {
    {"logCalls", LOG_CALLS},
    {"logStatusWarning", LOG_WARNING},
    {"logStatusDiscard", LOG_DISCARD},
    {"logStatusError", LOG_ERROR},
};

#define N_LOG_CATEGORIES (sizeof LOG_CATEGORIES / sizeof LOG_CATEGORIES[0])

static LogCategory category_of(Status status)
{
    switch (status) {
    case STATUS_OK: return LOG_CALLS;
    case STATUS_WARNING: return LOG_WARNING;
    case STATUS_DISCARD: return LOG_DISCARD;
    default: return LOG_ERROR;
    }
}

static const char *category_name(LogCategory bit)
{
    size_t i;
    for (i = 0; i < N_LOG_CATEGORIES; i++) {
        if (LOG_CATEGORIES[i].bit == bit) return LOG_CATEGORIES[i].name;
    }
    return "logStatusError";
}

static const char *state_name(InstanceState state)
{
    switch (state) {
    case STATE_INSTANTIATED: return "the instantiated state";
    case STATE_INITIALIZATION: return "initialization mode";
    case STATE_STEP: return "step mode";
    case STATE_TERMINATED: return "the terminated state";
    default: return "the error state";
    }
}

void instance_log(const ModelInstance *inst, Status status, const char *fmt, ...)
{
    const LogCategory category = category_of(status);
    char message[MSG_LEN];
    va_list args;

    if (!inst || !inst->sink || !(inst->log_mask & category)) return;
    va_start(args, fmt);
    vsnprintf(message, sizeof message, fmt, args);
    va_end(args);
    inst->sink(inst, status, category_name(category), message);
}

static void restart(ModelInstance *inst)
{
    inst->state = STATE_INSTANTIATED;
    inst->start_time = 0.0;
    inst->clock.base = 0.0;
    inst->clock.h = 0.0;
    inst->clock.n = 0;
    inst->outputs_stale = true;
    memset(&inst->data, 0, sizeof inst->data);
    model_set_start_values(&inst->data);
}

ModelInstance *instance_new(const char *name, LogSink sink, AnyFunction importer_logger,
                            void *importer_env, bool logging_on)
{
    const size_t len = strlen(name) + 1;
    ModelInstance *inst = calloc(1, sizeof *inst);

    if (!inst) return NULL;
    inst->name = malloc(len);
    if (!inst->name) {
        free(inst);
        return NULL;
    }
    memcpy(inst->name, name, len);
    inst->sink = sink;
    inst->importer_logger = importer_logger;
    inst->importer_env = importer_env;
    inst->log_mask = ALWAYS_LOGGED | (logging_on ? LOG_CALLS : 0u);
    restart(inst);
    return inst;
}

void instance_free(ModelInstance *inst)
{
    if (!inst) return;
    free(inst->name);
    free(inst);
}

bool instance_allowed(ModelInstance *inst, const char *fname, unsigned states)
{
    if (inst->state & states) return true;
    instance_log(inst, STATUS_ERROR, "%s: not allowed in %s", fname, state_name(inst->state));
    return false;
}

Status instance_unsupported(ModelInstance *inst, const char *fname)
{
    instance_log(inst, STATUS_ERROR, "%s: not supported by %s", fname, MODEL_IDENTIFIER);
    return STATUS_ERROR;
}

Status instance_no_variables(ModelInstance *inst, const char *fname, size_t nvr)
{
    if (nvr == 0) return STATUS_OK;
    instance_log(inst, STATUS_ERROR, "%s: %s has no variables of this type", fname, MODEL_IDENTIFIER);
    return STATUS_ERROR;
}

static bool set_category(ModelInstance *inst, const char *fname, const char *name, bool on)
{
    size_t i;
    for (i = 0; name && i < N_LOG_CATEGORIES; i++) {
        if (strcmp(name, LOG_CATEGORIES[i].name) == 0) {
            inst->log_mask = on ? inst->log_mask | LOG_CATEGORIES[i].bit
                                : inst->log_mask & ~(unsigned)LOG_CATEGORIES[i].bit;
            return true;
        }
    }
    instance_log(inst, STATUS_ERROR, "%s: unknown log category \"%s\"", fname, name ? name : "(null)");
    return false;
}

Status instance_set_debug_logging(ModelInstance *inst, const char *fname, bool on, size_t n,
                                  const char *const categories[])
{
    size_t i;

    if (n == 0) {
        inst->log_mask = ALWAYS_LOGGED | (on ? LOG_CALLS : 0u);
        return STATUS_OK;
    }
    if (!categories) {
        instance_log(inst, STATUS_ERROR, "%s: categories is NULL", fname);
        return STATUS_ERROR;
    }
    for (i = 0; i < n; i++) {
        if (!set_category(inst, fname, categories[i], on)) return STATUS_ERROR;
    }
    return STATUS_OK;
}

Status instance_setup_experiment(ModelInstance *inst, const char *fname, double start_time)
{
    if (!instance_allowed(inst, fname, STATE_INSTANTIATED)) return STATUS_ERROR;
    if (!isfinite(start_time)) {
        instance_log(inst, STATUS_ERROR, "%s: startTime = %g is not finite", fname, start_time);
        return STATUS_ERROR;
    }
    inst->start_time = start_time;
    return STATUS_OK;
}

Status instance_enter_initialization(ModelInstance *inst, const char *fname, double start_time)
{
    if (instance_setup_experiment(inst, fname, start_time) != STATUS_OK) return STATUS_ERROR;
    instance_log(inst, STATUS_OK, "%s: startTime = %.17g", fname, start_time);
    inst->clock.base = start_time;
    inst->clock.h = 0.0;
    inst->clock.n = 0;
    inst->outputs_stale = true;
    inst->state = STATE_INITIALIZATION;
#ifdef MODEL_ENTER_INITIALIZATION
    model_enter_initialization(&inst->data);
#endif
    return STATUS_OK;
}

/* Checks the parameters together and computes the state and outputs at the start time. */
static bool initialize_model(ModelInstance *inst, const char *fname)
{
    char msg[MSG_LEN] = "";

    if (model_check_parameters(&inst->data, msg, sizeof msg) != 0 ||
        model_initialize(&inst->data, msg, sizeof msg) != 0) {
        instance_log(inst, STATUS_ERROR, "%s: %s", fname, msg);
        return false;
    }
    inst->outputs_stale = false;
    return true;
}

Status instance_exit_initialization(ModelInstance *inst, const char *fname)
{
    if (!instance_allowed(inst, fname, STATE_INITIALIZATION)) return STATUS_ERROR;
    if (!initialize_model(inst, fname)) {
        inst->state = STATE_ERROR;
        return STATUS_ERROR;
    }
    instance_log(inst, STATUS_OK, "%s: entering step mode", fname);
    inst->state = STATE_STEP;
    return STATUS_OK;
}

double instance_time(const ModelInstance *inst)
{
    return inst->clock.base + (double)inst->clock.n * inst->clock.h;
}

static void clock_advance(StepClock *clock, double h)
{
    if (fabs(h - clock->h) > SAME_STEP_TOLERANCE * h) {
        clock->base += (double)clock->n * clock->h;
        clock->h = h;
        clock->n = 0;
    }
    clock->n++;
}

Status instance_do_step(ModelInstance *inst, const char *fname, double t, double h)
{
    char msg[MSG_LEN] = "";
    const double now = instance_time(inst);

    if (!instance_allowed(inst, fname, STATE_STEP)) return STATUS_ERROR;
    if (!(h > 0.0) || !isfinite(h)) {
        instance_log(inst, STATUS_ERROR, "%s: communicationStepSize = %g must be finite and > 0",
                     fname, h);
        return STATUS_ERROR;
    }
    if (!(fabs(t - now) <= TIME_TOLERANCE * h)) {
        instance_log(inst, STATUS_ERROR,
                     "%s: currentCommunicationPoint = %.17g but the FMU is at t = %.17g",
                     fname, t, now);
        return STATUS_ERROR;
    }
    instance_log(inst, STATUS_OK, "%s: t = %.17g, h = %.17g", fname, now, h);
    if (FEEDTHROUGH && inst->outputs_stale && !update_outputs(inst, fname)) return STATUS_ERROR;
    if (model_do_step(&inst->data, h, msg, sizeof msg) != 0) {
        instance_log(inst, STATUS_ERROR, "%s: step from t = %.17g failed: %s", fname, now, msg);
        inst->state = STATE_ERROR;
        return STATUS_ERROR;
    }
    clock_advance(&inst->clock, h);
    inst->outputs_stale = false;
    return STATUS_OK;
}

Status instance_terminate(ModelInstance *inst, const char *fname)
{
    if (!instance_allowed(inst, fname, STATE_STEP)) return STATUS_ERROR;
    instance_log(inst, STATUS_OK, "%s: at t = %.17g", fname, instance_time(inst));
    inst->state = STATE_TERMINATED;
    return STATUS_OK;
}

Status instance_reset(ModelInstance *inst, const char *fname)
{
    instance_log(inst, STATUS_OK, "%s: back to start values", fname);
    restart(inst);
    return STATUS_OK;
}

/* ---- FMU state ---------------------------------------------------------------------- */

#ifdef MODEL_CAN_GET_AND_SET_STATE
/* Everything a step changes; the name, logger and log mask stay the instance's own. */
typedef struct {
    const ModelInstance *owner;
    InstanceState state;
    double start_time; /* [s] */
    StepClock clock;
    bool outputs_stale;
    ModelData data;
} Snapshot;

static void snapshot_take(const ModelInstance *inst, Snapshot *snap)
{
    snap->owner = inst;
    snap->state = inst->state;
    snap->start_time = inst->start_time;
    snap->clock = inst->clock;
    snap->outputs_stale = inst->outputs_stale;
    snap->data = inst->data;
}

Status instance_get_state(ModelInstance *inst, const char *fname, void **state)
{
    Snapshot *snap;

    if (!state) {
        instance_log(inst, STATUS_ERROR, "%s: no place for the FMU state given", fname);
        return STATUS_ERROR;
    }
    snap = *state;
    if (snap && snap->owner != inst) {
        instance_log(inst, STATUS_ERROR, "%s: the FMU state is not one of this instance", fname);
        return STATUS_ERROR;
    }
    if (!snap && !(snap = malloc(sizeof *snap))) {
        instance_log(inst, STATUS_ERROR, "%s: out of memory", fname);
        return STATUS_ERROR;
    }
    snapshot_take(inst, snap);
    *state = snap;
    return STATUS_OK;
}

Status instance_set_state(ModelInstance *inst, const char *fname, const void *state)
{
    const Snapshot *snap = state;

    if (!snap || snap->owner != inst) {
        instance_log(inst, STATUS_ERROR, "%s: %s", fname,
                     snap ? "the FMU state is not one of this instance" : "no FMU state given");
        return STATUS_ERROR;
    }
    inst->state = snap->state;
    inst->start_time = snap->start_time;
    inst->clock = snap->clock;
    inst->outputs_stale = snap->outputs_stale;
    inst->data = snap->data;
    return STATUS_OK;
}

Status instance_free_state(ModelInstance *inst, const char *fname, void **state)
{
    (void)inst;
    (void)fname;
    if (state) {
        free(*state);
        *state = NULL;
    }
    return STATUS_OK;
}
#else
Status instance_get_state(ModelInstance *inst, const char *fname, void **state)
{
    (void)state;
    return instance_unsupported(inst, fname);
}

Status instance_set_state(ModelInstance *inst, const char *fname, const void *state)
{
    (void)state;
    return instance_unsupported(inst, fname);
}

Status instance_free_state(ModelInstance *inst, const char *fname, void **state)
{
    (void)state;
    return instance_unsupported(inst, fname);
}
#endif

/* ---- variables ---------------------------------------------------------------------- */

static const char *type_name(VariableType type)
{
    return type == TYPE_FLOAT64 ? "Float64 (Real)" : "Int32 (Integer)";
}

static const VariableInfo *lookup(ModelInstance *inst, const char *fname, uint32_t vr,
                                  VariableType type)
{
    const VariableInfo *v;

    if (vr >= N_VARIABLES || !model_variables[vr].name) {
        instance_log(inst, STATUS_ERROR, "%s: unknown value reference %u", fname, (unsigned)vr);
        return NULL;
    }
    v = &model_variables[vr];
    if (v->type != type) {
        instance_log(inst, STATUS_ERROR, "%s: %s (value reference %u) is not a %s variable",
                     fname, v->name, (unsigned)vr, type_name(type));
        return NULL;
    }
    return v;
}

static bool arrays_given(ModelInstance *inst, const char *fname, size_t nvr, const void *vr,
                         const void *values)
{
    if (nvr == 0 || (vr && values)) return true;
    instance_log(inst, STATUS_ERROR, "%s: NULL array for %u values", fname, (unsigned)nvr);
    return false;
}

static void *address_of(ModelInstance *inst, const VariableInfo *v)
{
    return (char *)&inst->data + v->offset;
}

/* Step mode, direct feedthrough: the outputs for the inputs set since they were computed. */
static bool update_outputs(ModelInstance *inst, const char *fname)
{
#ifdef MODEL_FEEDTHROUGH
    char msg[MSG_LEN] = "";

    if (model_outputs(&inst->data, msg, sizeof msg) != 0) {
        instance_log(inst, STATUS_ERROR, "%s: outputs at t = %.17g: %s", fname,
                     instance_time(inst), msg);
        inst->state = STATE_ERROR;
        return false;
    }
#else
    (void)fname;
#endif
    inst->outputs_stale = false;
    return true;
}

/* Outputs read in initialization mode are computed from the values set so far, and in step
 * mode (direct feedthrough only) from the inputs set since the last computation. */
static bool outputs_current(ModelInstance *inst, const char *fname, const VariableInfo *v)
{
    if (v->causality != CAUSALITY_OUTPUT || !inst->outputs_stale) {
        return true;
    }
    if (inst->state == STATE_INITIALIZATION) {
        return initialize_model(inst, fname);
    }
    return inst->state == STATE_STEP && FEEDTHROUGH ? update_outputs(inst, fname) : true;
}

static const VariableInfo *readable(ModelInstance *inst, const char *fname, uint32_t vr,
                                    VariableType type)
{
    const VariableInfo *v = lookup(inst, fname, vr, type);
    return v && outputs_current(inst, fname, v) ? v : NULL;
}

static bool settable(ModelInstance *inst, const char *fname, const VariableInfo *v)
{
    switch (v->causality) {
    case CAUSALITY_INPUT:
        return true;
    case CAUSALITY_PARAMETER:
        if (inst->state & PARAMETER_STATES) return true;
        instance_log(inst, STATUS_ERROR,
                     "%s: %s is a fixed parameter, it can only be set before the end of "
                     "initialization mode (now in %s)", fname, v->name, state_name(inst->state));
        return false;
    case CAUSALITY_OUTPUT:
        instance_log(inst, STATUS_ERROR, "%s: %s is an output, it cannot be set", fname, v->name);
        return false;
    default:
        instance_log(inst, STATUS_ERROR, "%s: %s is the independent variable, it cannot be set",
                     fname, v->name);
        return false;
    }
}

static bool in_range(ModelInstance *inst, const char *fname, const VariableInfo *v, double value)
{
    const char *bound = NULL;

    if (!isfinite(value)) {
        instance_log(inst, STATUS_ERROR, "%s: %s = %g refused: not a finite number", fname,
                     v->name, value);
        return false;
    }
    switch (v->range) {
    case RANGE_POSITIVE: bound = value > 0.0 ? NULL : "> 0"; break;
    case RANGE_NONNEGATIVE: bound = value >= 0.0 ? NULL : ">= 0"; break;
    case RANGE_AT_LEAST_ONE: bound = value >= 1.0 ? NULL : ">= 1"; break;
    default: break;
    }
    if (!bound) return true;
    instance_log(inst, STATUS_ERROR, "%s: %s = %g refused: must be %s", fname, v->name, value, bound);
    return false;
}

static size_t count_of(const VariableInfo *v)
{
    return v->count ? v->count : 1;
}

size_t instance_value_count(const uint32_t vr[], size_t nvr)
{
    size_t i, n = 0;

    for (i = 0; i < nvr; i++) {
        n += vr[i] < N_VARIABLES && model_variables[vr[i]].name ? count_of(&model_variables[vr[i]])
                                                                : 1;
    }
    return n;
}

/* Checks that every value can be set before setting any: a refused call changes nothing. */
static bool can_set_all(ModelInstance *inst, const char *fname, const uint32_t vr[], size_t nvr,
                        VariableType type, const double values[], const int32_t ivalues[])
{
    size_t i, k, j = 0;

    for (i = 0; i < nvr; i++) {
        const VariableInfo *v = lookup(inst, fname, vr[i], type);
        if (!v || !settable(inst, fname, v)) return false;
        for (k = 0; k < count_of(v); k++, j++) {
            const double value = values ? values[j] : (double)ivalues[j];
            if (!in_range(inst, fname, v, value)) return false;
        }
    }
    return true;
}

static void values_changed(ModelInstance *inst)
{
    if (inst->state != STATE_STEP || FEEDTHROUGH) inst->outputs_stale = true;
}

Status instance_get_float64(ModelInstance *inst, const char *fname, const uint32_t vr[], size_t nvr,
                            double values[])
{
    size_t i, j, k;

    if (!instance_allowed(inst, fname, GET_STATES) || !arrays_given(inst, fname, nvr, vr, values)) {
        return STATUS_ERROR;
    }
    for (i = 0, j = 0; i < nvr; i++) {
        const VariableInfo *v = readable(inst, fname, vr[i], TYPE_FLOAT64);
        if (!v) return STATUS_ERROR;
        if (v->causality == CAUSALITY_INDEPENDENT) {
            values[j++] = instance_time(inst);
            continue;
        }
        for (k = 0; k < count_of(v); k++) values[j++] = ((const double *)address_of(inst, v))[k];
    }
    return STATUS_OK;
}

Status instance_set_float64(ModelInstance *inst, const char *fname, const uint32_t vr[], size_t nvr,
                            const double values[])
{
    size_t i, j, k;

    if (!instance_allowed(inst, fname, SET_STATES) || !arrays_given(inst, fname, nvr, vr, values) ||
        !can_set_all(inst, fname, vr, nvr, TYPE_FLOAT64, values, NULL)) {
        return STATUS_ERROR;
    }
    for (i = 0, j = 0; i < nvr; i++) {
        const VariableInfo *v = &model_variables[vr[i]];
        for (k = 0; k < count_of(v); k++) ((double *)address_of(inst, v))[k] = values[j++];
    }
    values_changed(inst);
    return STATUS_OK;
}

Status instance_get_int32(ModelInstance *inst, const char *fname, const uint32_t vr[], size_t nvr,
                          int32_t values[])
{
    size_t i;

    if (!instance_allowed(inst, fname, GET_STATES) || !arrays_given(inst, fname, nvr, vr, values)) {
        return STATUS_ERROR;
    }
    for (i = 0; i < nvr; i++) {
        const VariableInfo *v = readable(inst, fname, vr[i], TYPE_INT32);
        if (!v) return STATUS_ERROR;
        values[i] = *(const int32_t *)address_of(inst, v);
    }
    return STATUS_OK;
}

Status instance_set_int32(ModelInstance *inst, const char *fname, const uint32_t vr[], size_t nvr,
                          const int32_t values[])
{
    size_t i;

    if (!instance_allowed(inst, fname, SET_STATES) || !arrays_given(inst, fname, nvr, vr, values) ||
        !can_set_all(inst, fname, vr, nvr, TYPE_INT32, NULL, values)) {
        return STATUS_ERROR;
    }
    for (i = 0; i < nvr; i++) *(int32_t *)address_of(inst, &model_variables[vr[i]]) = values[i];
    values_changed(inst);
    return STATUS_OK;
}
