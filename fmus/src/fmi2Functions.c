/* fmi2Functions.c -- FMI 2.0 co-simulation interface: thin adapters onto instance.h. */
#include <stdio.h>
#include <string.h>

#include "fmi2Functions.h"
#include "instance.h"

/* instance.c works with uint32_t value references and int32_t integers. */
typedef char fmi2_value_reference_is_uint32[sizeof(fmi2ValueReference) == sizeof(uint32_t) ? 1 : -1];
typedef char fmi2_integer_is_int32[sizeof(fmi2Integer) == sizeof(int32_t) ? 1 : -1];

#define MSG_LEN 1024

/* The importer's logger takes a printf format: pass the message with '%' doubled. */
static void escape_percent(const char *in, char *out, size_t len)
{
    size_t j = 0;
    for (; *in && j + 2 < len; in++) {
        if (*in == '%') out[j++] = '%';
        out[j++] = *in;
    }
    out[j] = '\0';
}

static void call_logger(fmi2CallbackLogger logger, void *env, const char *name, fmi2Status status,
                        const char *category, const char *message)
{
    char escaped[2 * MSG_LEN];
    if (!logger) return;
    escape_percent(message, escaped, sizeof escaped);
    logger(env, name, status, category, escaped);
}

static void log_fmi2(const ModelInstance *inst, Status status, const char *category,
                     const char *message)
{
    call_logger((fmi2CallbackLogger)inst->importer_logger, inst->importer_env, inst->name,
                (fmi2Status)status, category, message);
}

#define INSTANCE_OR_ERROR                          \
    ModelInstance *inst = (ModelInstance *)c;      \
    if (!inst) return fmi2Error

#define UNSUPPORTED(fname)                         \
    do {                                           \
        INSTANCE_OR_ERROR;                         \
        return (fmi2Status)instance_unsupported(inst, fname); \
    } while (0)

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }

const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[])
{
    INSTANCE_OR_ERROR;
    return (fmi2Status)instance_set_debug_logging(inst, "fmi2SetDebugLogging", loggingOn != fmi2False,
                                                  nCategories, categories);
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn)
{
    const fmi2CallbackLogger logger = functions ? functions->logger : NULL;
    void *env = functions ? functions->componentEnvironment : NULL;
    const char *name = instanceName ? instanceName : "";
    const char *problem = NULL;
    char message[MSG_LEN];
    ModelInstance *inst;

    (void)fmuResourceLocation;
    (void)visible;
    if (!instanceName || !*instanceName) problem = "instanceName must be a non-empty string";
    else if (fmuType != fmi2CoSimulation) problem = "this FMU supports co-simulation only";
    else if (!fmuGUID || strcmp(fmuGUID, INSTANTIATION_TOKEN) != 0)
        problem = "fmuGUID does not match the GUID " INSTANTIATION_TOKEN " of this FMU";
    if (problem) {
        snprintf(message, sizeof message, "fmi2Instantiate: %s", problem);
        call_logger(logger, env, name, fmi2Error, "logStatusError", message);
        return NULL;
    }
    inst = instance_new(name, log_fmi2, (AnyFunction)logger, env, loggingOn != fmi2False);
    if (!inst) call_logger(logger, env, name, fmi2Error, "logStatusError", "fmi2Instantiate: out of memory");
    return inst;
}

void fmi2FreeInstance(fmi2Component c) { instance_free((ModelInstance *)c); }

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime)
{
    INSTANCE_OR_ERROR;
    (void)toleranceDefined;
    (void)tolerance;
    (void)stopTimeDefined;
    (void)stopTime;
    return (fmi2Status)instance_setup_experiment(inst, "fmi2SetupExperiment", startTime);
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c)
{
    INSTANCE_OR_ERROR;
    return (fmi2Status)instance_enter_initialization(inst, "fmi2EnterInitializationMode",
                                                     inst->start_time);
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c)
{
    INSTANCE_OR_ERROR;
    return (fmi2Status)instance_exit_initialization(inst, "fmi2ExitInitializationMode");
}

fmi2Status fmi2Terminate(fmi2Component c)
{
    INSTANCE_OR_ERROR;
    return (fmi2Status)instance_terminate(inst, "fmi2Terminate");
}

fmi2Status fmi2Reset(fmi2Component c)
{
    INSTANCE_OR_ERROR;
    return (fmi2Status)instance_reset(inst, "fmi2Reset");
}

/* ---- variables ---------------------------------------------------------------------- */

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[])
{
    INSTANCE_OR_ERROR;
    return (fmi2Status)instance_get_float64(inst, "fmi2GetReal", (const uint32_t *)vr, nvr, value);
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          fmi2Integer value[])
{
    INSTANCE_OR_ERROR;
    return (fmi2Status)instance_get_int32(inst, "fmi2GetInteger", (const uint32_t *)vr, nvr,
                                          (int32_t *)value);
}

fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          fmi2Boolean value[])
{
    INSTANCE_OR_ERROR;
    (void)vr;
    (void)value;
    return (fmi2Status)instance_no_variables(inst, "fmi2GetBoolean", nvr);
}

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                         fmi2String value[])
{
    INSTANCE_OR_ERROR;
    (void)vr;
    (void)value;
    return (fmi2Status)instance_no_variables(inst, "fmi2GetString", nvr);
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                       const fmi2Real value[])
{
    INSTANCE_OR_ERROR;
    return (fmi2Status)instance_set_float64(inst, "fmi2SetReal", (const uint32_t *)vr, nvr, value);
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          const fmi2Integer value[])
{
    INSTANCE_OR_ERROR;
    return (fmi2Status)instance_set_int32(inst, "fmi2SetInteger", (const uint32_t *)vr, nvr,
                                          (const int32_t *)value);
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          const fmi2Boolean value[])
{
    INSTANCE_OR_ERROR;
    (void)vr;
    (void)value;
    return (fmi2Status)instance_no_variables(inst, "fmi2SetBoolean", nvr);
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                         const fmi2String value[])
{
    INSTANCE_OR_ERROR;
    (void)vr;
    (void)value;
    return (fmi2Status)instance_no_variables(inst, "fmi2SetString", nvr);
}

/* ---- FMU state: provided where the model defines MODEL_CAN_GET_AND_SET_STATE ---- */

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *FMUstate)
{
    INSTANCE_OR_ERROR;
    return (fmi2Status)instance_get_state(inst, "fmi2GetFMUstate", (void **)FMUstate);
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate)
{
    INSTANCE_OR_ERROR;
    return (fmi2Status)instance_set_state(inst, "fmi2SetFMUstate", FMUstate);
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *FMUstate)
{
    INSTANCE_OR_ERROR;
    return (fmi2Status)instance_free_state(inst, "fmi2FreeFMUstate", (void **)FMUstate);
}

/* ---- not provided (canSerializeFMUstate, providesDirectionalDerivative, ... are false) ---- */

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate, size_t *size)
{
    (void)FMUstate;
    (void)size;
    UNSUPPORTED("fmi2SerializedFMUstateSize");
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate, fmi2Byte serializedState[],
                                 size_t size)
{
    (void)FMUstate;
    (void)serializedState;
    (void)size;
    UNSUPPORTED("fmi2SerializeFMUstate");
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[], size_t size,
                                   fmi2FMUstate *FMUstate)
{
    (void)serializedState;
    (void)size;
    (void)FMUstate;
    UNSUPPORTED("fmi2DeSerializeFMUstate");
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[],
                                        size_t nUnknown, const fmi2ValueReference vKnown_ref[],
                                        size_t nKnown, const fmi2Real dvKnown[], fmi2Real dvUnknown[])
{
    (void)vUnknown_ref;
    (void)nUnknown;
    (void)vKnown_ref;
    (void)nKnown;
    (void)dvKnown;
    (void)dvUnknown;
    UNSUPPORTED("fmi2GetDirectionalDerivative");
}

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[])
{
    (void)vr;
    (void)nvr;
    (void)order;
    (void)value;
    UNSUPPORTED("fmi2SetRealInputDerivatives");
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[])
{
    (void)vr;
    (void)nvr;
    (void)order;
    (void)value;
    UNSUPPORTED("fmi2GetRealOutputDerivatives");
}

fmi2Status fmi2CancelStep(fmi2Component c) { UNSUPPORTED("fmi2CancelStep"); }

/* ---- stepping ------------------------------------------------------------------------- */

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint,
                      fmi2Real communicationStepSize, fmi2Boolean noSetFMUStatePriorToCurrentPoint)
{
    INSTANCE_OR_ERROR;
    (void)noSetFMUStatePriorToCurrentPoint;
    return (fmi2Status)instance_do_step(inst, "fmi2DoStep", currentCommunicationPoint,
                                        communicationStepSize);
}

#define STATUS_STATES (STATE_STEP | STATE_TERMINATED | STATE_ERROR)

/* doStep never returns fmi2Pending, so only the last successful time and the terminated
 * flag are available; other kinds are answered with fmi2Discard. */
static fmi2Status status_not_available(ModelInstance *inst, const char *fname, fmi2StatusKind s)
{
    if (!instance_allowed(inst, fname, STATUS_STATES)) return fmi2Error;
    instance_log(inst, STATUS_DISCARD, "%s: status kind %d is not available", fname, (int)s);
    return fmi2Discard;
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value)
{
    INSTANCE_OR_ERROR;
    (void)value;
    return status_not_available(inst, "fmi2GetStatus", s);
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value)
{
    INSTANCE_OR_ERROR;
    if (s != fmi2LastSuccessfulTime || !value) return status_not_available(inst, "fmi2GetRealStatus", s);
    if (!instance_allowed(inst, "fmi2GetRealStatus", STATUS_STATES)) return fmi2Error;
    *value = instance_time(inst);
    return fmi2OK;
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value)
{
    INSTANCE_OR_ERROR;
    (void)value;
    return status_not_available(inst, "fmi2GetIntegerStatus", s);
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value)
{
    INSTANCE_OR_ERROR;
    if (s != fmi2Terminated || !value) return status_not_available(inst, "fmi2GetBooleanStatus", s);
    if (!instance_allowed(inst, "fmi2GetBooleanStatus", STATUS_STATES)) return fmi2Error;
    *value = fmi2False;
    return fmi2OK;
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value)
{
    INSTANCE_OR_ERROR;
    (void)value;
    return status_not_available(inst, "fmi2GetStringStatus", s);
}
