/* fmi3Functions.c -- FMI 3.0 co-simulation interface: thin adapters onto instance.h.
 * No event mode, no clocks, no FMU state, scalar variables only. */
#include <stdio.h>
#include <string.h>

#include "fmi3Functions.h"
#include "instance.h"

#define MSG_LEN 1024

static void log_fmi3(const ModelInstance *inst, Status status, const char *category,
                     const char *message)
{
    const fmi3LogMessageCallback log_message = (fmi3LogMessageCallback)inst->importer_logger;
    if (log_message) log_message(inst->importer_env, (fmi3Status)status, category, message);
}

#define INSTANCE_OR_ERROR                          \
    ModelInstance *inst = (ModelInstance *)instance; \
    if (!inst) return fmi3Error

#define UNSUPPORTED(fname)                         \
    do {                                           \
        INSTANCE_OR_ERROR;                         \
        return (fmi3Status)instance_unsupported(inst, fname); \
    } while (0)

/* Integers are scalars: one value per value reference. */
static bool one_value_each(ModelInstance *inst, const char *fname, size_t nvr, size_t nValues)
{
    if (nValues == nvr) return true;
    instance_log(inst, STATUS_ERROR, "%s: nValues = %u but nValueReferences = %u (all variables are scalars)",
                 fname, (unsigned)nValues, (unsigned)nvr);
    return false;
}

/* Float64: one value per scalar, an array's elements in order. */
static bool values_match(ModelInstance *inst, const char *fname, const fmi3ValueReference vr[],
                         size_t nvr, size_t nValues)
{
    const size_t wanted = vr ? instance_value_count(vr, nvr) : nvr;
    if (nValues == wanted) return true;
    instance_log(inst, STATUS_ERROR, "%s: nValues = %u but the %u variables hold %u values", fname,
                 (unsigned)nValues, (unsigned)nvr, (unsigned)wanted);
    return false;
}

const char *fmi3GetVersion(void) { return fmi3Version; }

fmi3Status fmi3SetDebugLogging(fmi3Instance instance, fmi3Boolean loggingOn, size_t nCategories,
                               const fmi3String categories[])
{
    INSTANCE_OR_ERROR;
    return (fmi3Status)instance_set_debug_logging(inst, "fmi3SetDebugLogging", loggingOn, nCategories,
                                                  categories);
}

/* ---- instantiation -------------------------------------------------------------------- */

static void refuse_instantiation(fmi3LogMessageCallback log_message, void *env, const char *message)
{
    if (log_message) log_message(env, fmi3Error, "logStatusError", message);
}

fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName, fmi3String instantiationToken,
                                          fmi3String resourcePath, fmi3Boolean visible,
                                          fmi3Boolean loggingOn,
                                          fmi3InstanceEnvironment instanceEnvironment,
                                          fmi3LogMessageCallback logMessage)
{
    (void)instanceName;
    (void)instantiationToken;
    (void)resourcePath;
    (void)visible;
    (void)loggingOn;
    refuse_instantiation(logMessage, instanceEnvironment,
                         "fmi3InstantiateModelExchange: this FMU supports co-simulation only");
    return NULL;
}

fmi3Instance fmi3InstantiateScheduledExecution(fmi3String instanceName, fmi3String instantiationToken,
                                               fmi3String resourcePath, fmi3Boolean visible,
                                               fmi3Boolean loggingOn,
                                               fmi3InstanceEnvironment instanceEnvironment,
                                               fmi3LogMessageCallback logMessage,
                                               fmi3ClockUpdateCallback clockUpdate,
                                               fmi3LockPreemptionCallback lockPreemption,
                                               fmi3UnlockPreemptionCallback unlockPreemption)
{
    (void)instanceName;
    (void)instantiationToken;
    (void)resourcePath;
    (void)visible;
    (void)loggingOn;
    (void)clockUpdate;
    (void)lockPreemption;
    (void)unlockPreemption;
    refuse_instantiation(logMessage, instanceEnvironment,
                         "fmi3InstantiateScheduledExecution: this FMU supports co-simulation only");
    return NULL;
}

fmi3Instance fmi3InstantiateCoSimulation(fmi3String instanceName, fmi3String instantiationToken,
                                         fmi3String resourcePath, fmi3Boolean visible,
                                         fmi3Boolean loggingOn, fmi3Boolean eventModeUsed,
                                         fmi3Boolean earlyReturnAllowed,
                                         const fmi3ValueReference requiredIntermediateVariables[],
                                         size_t nRequiredIntermediateVariables,
                                         fmi3InstanceEnvironment instanceEnvironment,
                                         fmi3LogMessageCallback logMessage,
                                         fmi3IntermediateUpdateCallback intermediateUpdate)
{
    const char *problem = NULL;
    char message[MSG_LEN];
    ModelInstance *inst;

    (void)resourcePath;
    (void)visible;
    (void)earlyReturnAllowed; /* never returns early */
    (void)requiredIntermediateVariables;
    (void)intermediateUpdate;
    if (!instanceName || !*instanceName) problem = "instanceName must be a non-empty string";
    else if (!instantiationToken || strcmp(instantiationToken, INSTANTIATION_TOKEN) != 0)
        problem = "instantiationToken does not match " INSTANTIATION_TOKEN " of this FMU";
    else if (eventModeUsed) problem = "eventModeUsed = true but this FMU has no event mode";
    else if (nRequiredIntermediateVariables > 0) problem = "this FMU provides no intermediate update";
    if (problem) {
        snprintf(message, sizeof message, "fmi3InstantiateCoSimulation: %s", problem);
        refuse_instantiation(logMessage, instanceEnvironment, message);
        return NULL;
    }
    inst = instance_new(instanceName, log_fmi3, (AnyFunction)logMessage, instanceEnvironment, loggingOn);
    if (!inst) refuse_instantiation(logMessage, instanceEnvironment, "fmi3InstantiateCoSimulation: out of memory");
    return inst;
}

void fmi3FreeInstance(fmi3Instance instance) { instance_free((ModelInstance *)instance); }

/* ---- initialization, termination ------------------------------------------------------ */

fmi3Status fmi3EnterInitializationMode(fmi3Instance instance, fmi3Boolean toleranceDefined,
                                       fmi3Float64 tolerance, fmi3Float64 startTime,
                                       fmi3Boolean stopTimeDefined, fmi3Float64 stopTime)
{
    INSTANCE_OR_ERROR;
    (void)toleranceDefined;
    (void)tolerance;
    (void)stopTimeDefined;
    (void)stopTime;
    return (fmi3Status)instance_enter_initialization(inst, "fmi3EnterInitializationMode", startTime);
}

/* With eventModeUsed = false the instance goes from here directly to step mode. */
fmi3Status fmi3ExitInitializationMode(fmi3Instance instance)
{
    INSTANCE_OR_ERROR;
    return (fmi3Status)instance_exit_initialization(inst, "fmi3ExitInitializationMode");
}

fmi3Status fmi3Terminate(fmi3Instance instance)
{
    INSTANCE_OR_ERROR;
    return (fmi3Status)instance_terminate(inst, "fmi3Terminate");
}

fmi3Status fmi3Reset(fmi3Instance instance)
{
    INSTANCE_OR_ERROR;
    return (fmi3Status)instance_reset(inst, "fmi3Reset");
}

/* ---- variables ---------------------------------------------------------------------- */

fmi3Status fmi3GetFloat64(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                          size_t nValueReferences, fmi3Float64 values[], size_t nValues)
{
    INSTANCE_OR_ERROR;
    if (!values_match(inst, "fmi3GetFloat64", valueReferences, nValueReferences, nValues)) {
        return fmi3Error;
    }
    return (fmi3Status)instance_get_float64(inst, "fmi3GetFloat64", valueReferences, nValueReferences,
                                            values);
}

fmi3Status fmi3SetFloat64(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                          size_t nValueReferences, const fmi3Float64 values[], size_t nValues)
{
    INSTANCE_OR_ERROR;
    if (!values_match(inst, "fmi3SetFloat64", valueReferences, nValueReferences, nValues)) {
        return fmi3Error;
    }
    return (fmi3Status)instance_set_float64(inst, "fmi3SetFloat64", valueReferences, nValueReferences,
                                            values);
}

fmi3Status fmi3GetInt32(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                        size_t nValueReferences, fmi3Int32 values[], size_t nValues)
{
    INSTANCE_OR_ERROR;
    if (!one_value_each(inst, "fmi3GetInt32", nValueReferences, nValues)) return fmi3Error;
    return (fmi3Status)instance_get_int32(inst, "fmi3GetInt32", valueReferences, nValueReferences,
                                          values);
}

fmi3Status fmi3SetInt32(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                        size_t nValueReferences, const fmi3Int32 values[], size_t nValues)
{
    INSTANCE_OR_ERROR;
    if (!one_value_each(inst, "fmi3SetInt32", nValueReferences, nValues)) return fmi3Error;
    return (fmi3Status)instance_set_int32(inst, "fmi3SetInt32", valueReferences, nValueReferences,
                                          values);
}

/* Types this FMU has no variables of: only empty calls succeed. */
#define NO_VARIABLES_GET_SET(T, ValueType)                                                         \
    fmi3Status fmi3Get##T(fmi3Instance instance, const fmi3ValueReference valueReferences[],       \
                          size_t nValueReferences, ValueType values[], size_t nValues)             \
    {                                                                                              \
        INSTANCE_OR_ERROR;                                                                         \
        (void)valueReferences;                                                                     \
        (void)values;                                                                              \
        (void)nValues;                                                                             \
        return (fmi3Status)instance_no_variables(inst, "fmi3Get" #T, nValueReferences);            \
    }                                                                                              \
    fmi3Status fmi3Set##T(fmi3Instance instance, const fmi3ValueReference valueReferences[],       \
                          size_t nValueReferences, const ValueType values[], size_t nValues)       \
    {                                                                                              \
        INSTANCE_OR_ERROR;                                                                         \
        (void)valueReferences;                                                                     \
        (void)values;                                                                              \
        (void)nValues;                                                                             \
        return (fmi3Status)instance_no_variables(inst, "fmi3Set" #T, nValueReferences);            \
    }

NO_VARIABLES_GET_SET(Float32, fmi3Float32)
NO_VARIABLES_GET_SET(Int8, fmi3Int8)
NO_VARIABLES_GET_SET(UInt8, fmi3UInt8)
NO_VARIABLES_GET_SET(Int16, fmi3Int16)
NO_VARIABLES_GET_SET(UInt16, fmi3UInt16)
NO_VARIABLES_GET_SET(UInt32, fmi3UInt32)
NO_VARIABLES_GET_SET(Int64, fmi3Int64)
NO_VARIABLES_GET_SET(UInt64, fmi3UInt64)
NO_VARIABLES_GET_SET(Boolean, fmi3Boolean)
NO_VARIABLES_GET_SET(String, fmi3String)

fmi3Status fmi3GetBinary(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                         size_t nValueReferences, size_t valueSizes[], fmi3Binary values[],
                         size_t nValues)
{
    INSTANCE_OR_ERROR;
    (void)valueReferences;
    (void)valueSizes;
    (void)values;
    (void)nValues;
    return (fmi3Status)instance_no_variables(inst, "fmi3GetBinary", nValueReferences);
}

fmi3Status fmi3SetBinary(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                         size_t nValueReferences, const size_t valueSizes[], const fmi3Binary values[],
                         size_t nValues)
{
    INSTANCE_OR_ERROR;
    (void)valueReferences;
    (void)valueSizes;
    (void)values;
    (void)nValues;
    return (fmi3Status)instance_no_variables(inst, "fmi3SetBinary", nValueReferences);
}

fmi3Status fmi3GetClock(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                        size_t nValueReferences, fmi3Clock values[])
{
    INSTANCE_OR_ERROR;
    (void)valueReferences;
    (void)values;
    return (fmi3Status)instance_no_variables(inst, "fmi3GetClock", nValueReferences);
}

fmi3Status fmi3SetClock(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                        size_t nValueReferences, const fmi3Clock values[])
{
    INSTANCE_OR_ERROR;
    (void)valueReferences;
    (void)values;
    return (fmi3Status)instance_no_variables(inst, "fmi3SetClock", nValueReferences);
}

/* ---- stepping ------------------------------------------------------------------------- */

fmi3Status fmi3DoStep(fmi3Instance instance, fmi3Float64 currentCommunicationPoint,
                      fmi3Float64 communicationStepSize, fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                      fmi3Boolean *eventHandlingNeeded, fmi3Boolean *terminateSimulation,
                      fmi3Boolean *earlyReturn, fmi3Float64 *lastSuccessfulTime)
{
    fmi3Status status;
    INSTANCE_OR_ERROR;

    (void)noSetFMUStatePriorToCurrentPoint;
    status = (fmi3Status)instance_do_step(inst, "fmi3DoStep", currentCommunicationPoint,
                                          communicationStepSize);
    if (eventHandlingNeeded) *eventHandlingNeeded = fmi3False;
    if (terminateSimulation) *terminateSimulation = fmi3False;
    if (earlyReturn) *earlyReturn = fmi3False;
    if (lastSuccessfulTime) *lastSuccessfulTime = instance_time(inst);
    return status;
}

fmi3Status fmi3EnterStepMode(fmi3Instance instance)
{
    INSTANCE_OR_ERROR;
    instance_log(inst, STATUS_ERROR,
                 "fmi3EnterStepMode: not allowed: this FMU has no event mode, "
                 "fmi3ExitInitializationMode enters step mode");
    return fmi3Error;
}

fmi3Status fmi3GetOutputDerivatives(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                    size_t nValueReferences, const fmi3Int32 orders[],
                                    fmi3Float64 values[], size_t nValues)
{
    (void)valueReferences;
    (void)nValueReferences;
    (void)orders;
    (void)values;
    (void)nValues;
    UNSUPPORTED("fmi3GetOutputDerivatives");
}

/* ---- not provided: event mode, clocks, configuration mode, FMU state, derivatives, ME --- */

fmi3Status fmi3EnterEventMode(fmi3Instance instance) { UNSUPPORTED("fmi3EnterEventMode"); }

fmi3Status fmi3EvaluateDiscreteStates(fmi3Instance instance) { UNSUPPORTED("fmi3EvaluateDiscreteStates"); }

fmi3Status fmi3UpdateDiscreteStates(fmi3Instance instance, fmi3Boolean *discreteStatesNeedUpdate,
                                    fmi3Boolean *terminateSimulation,
                                    fmi3Boolean *nominalsOfContinuousStatesChanged,
                                    fmi3Boolean *valuesOfContinuousStatesChanged,
                                    fmi3Boolean *nextEventTimeDefined, fmi3Float64 *nextEventTime)
{
    (void)discreteStatesNeedUpdate;
    (void)terminateSimulation;
    (void)nominalsOfContinuousStatesChanged;
    (void)valuesOfContinuousStatesChanged;
    (void)nextEventTimeDefined;
    (void)nextEventTime;
    UNSUPPORTED("fmi3UpdateDiscreteStates");
}

fmi3Status fmi3EnterConfigurationMode(fmi3Instance instance) { UNSUPPORTED("fmi3EnterConfigurationMode"); }

fmi3Status fmi3ExitConfigurationMode(fmi3Instance instance) { UNSUPPORTED("fmi3ExitConfigurationMode"); }

fmi3Status fmi3GetNumberOfVariableDependencies(fmi3Instance instance, fmi3ValueReference valueReference,
                                               size_t *nDependencies)
{
    (void)valueReference;
    (void)nDependencies;
    UNSUPPORTED("fmi3GetNumberOfVariableDependencies");
}

fmi3Status fmi3GetVariableDependencies(fmi3Instance instance, fmi3ValueReference dependent,
                                       size_t elementIndicesOfDependent[],
                                       fmi3ValueReference independents[],
                                       size_t elementIndicesOfIndependents[],
                                       fmi3DependencyKind dependencyKinds[], size_t nDependencies)
{
    (void)dependent;
    (void)elementIndicesOfDependent;
    (void)independents;
    (void)elementIndicesOfIndependents;
    (void)dependencyKinds;
    (void)nDependencies;
    UNSUPPORTED("fmi3GetVariableDependencies");
}

fmi3Status fmi3GetFMUState(fmi3Instance instance, fmi3FMUState *FMUState)
{
    INSTANCE_OR_ERROR;
    return (fmi3Status)instance_get_state(inst, "fmi3GetFMUState", (void **)FMUState);
}

fmi3Status fmi3SetFMUState(fmi3Instance instance, fmi3FMUState FMUState)
{
    INSTANCE_OR_ERROR;
    return (fmi3Status)instance_set_state(inst, "fmi3SetFMUState", FMUState);
}

fmi3Status fmi3FreeFMUState(fmi3Instance instance, fmi3FMUState *FMUState)
{
    INSTANCE_OR_ERROR;
    return (fmi3Status)instance_free_state(inst, "fmi3FreeFMUState", (void **)FMUState);
}

fmi3Status fmi3SerializedFMUStateSize(fmi3Instance instance, fmi3FMUState FMUState, size_t *size)
{
    (void)FMUState;
    (void)size;
    UNSUPPORTED("fmi3SerializedFMUStateSize");
}

fmi3Status fmi3SerializeFMUState(fmi3Instance instance, fmi3FMUState FMUState, fmi3Byte serializedState[],
                                 size_t size)
{
    (void)FMUState;
    (void)serializedState;
    (void)size;
    UNSUPPORTED("fmi3SerializeFMUState");
}

fmi3Status fmi3DeserializeFMUState(fmi3Instance instance, const fmi3Byte serializedState[], size_t size,
                                   fmi3FMUState *FMUState)
{
    (void)serializedState;
    (void)size;
    (void)FMUState;
    UNSUPPORTED("fmi3DeserializeFMUState");
}

fmi3Status fmi3GetDirectionalDerivative(fmi3Instance instance, const fmi3ValueReference unknowns[],
                                        size_t nUnknowns, const fmi3ValueReference knowns[],
                                        size_t nKnowns, const fmi3Float64 seed[], size_t nSeed,
                                        fmi3Float64 sensitivity[], size_t nSensitivity)
{
    (void)unknowns;
    (void)nUnknowns;
    (void)knowns;
    (void)nKnowns;
    (void)seed;
    (void)nSeed;
    (void)sensitivity;
    (void)nSensitivity;
    UNSUPPORTED("fmi3GetDirectionalDerivative");
}

fmi3Status fmi3GetAdjointDerivative(fmi3Instance instance, const fmi3ValueReference unknowns[],
                                    size_t nUnknowns, const fmi3ValueReference knowns[], size_t nKnowns,
                                    const fmi3Float64 seed[], size_t nSeed, fmi3Float64 sensitivity[],
                                    size_t nSensitivity)
{
    (void)unknowns;
    (void)nUnknowns;
    (void)knowns;
    (void)nKnowns;
    (void)seed;
    (void)nSeed;
    (void)sensitivity;
    (void)nSensitivity;
    UNSUPPORTED("fmi3GetAdjointDerivative");
}

#define CLOCK_UNSUPPORTED(fname)                                                                   \
    {                                                                                              \
        (void)valueReferences;                                                                     \
        (void)nValueReferences;                                                                    \
        UNSUPPORTED(fname);                                                                        \
    }

fmi3Status fmi3GetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                  size_t nValueReferences, fmi3Float64 intervals[],
                                  fmi3IntervalQualifier qualifiers[])
{
    (void)intervals;
    (void)qualifiers;
    CLOCK_UNSUPPORTED("fmi3GetIntervalDecimal")
}

fmi3Status fmi3GetIntervalFraction(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                   size_t nValueReferences, fmi3UInt64 counters[],
                                   fmi3UInt64 resolutions[], fmi3IntervalQualifier qualifiers[])
{
    (void)counters;
    (void)resolutions;
    (void)qualifiers;
    CLOCK_UNSUPPORTED("fmi3GetIntervalFraction")
}

fmi3Status fmi3GetShiftDecimal(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                               size_t nValueReferences, fmi3Float64 shifts[])
{
    (void)shifts;
    CLOCK_UNSUPPORTED("fmi3GetShiftDecimal")
}

fmi3Status fmi3GetShiftFraction(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                size_t nValueReferences, fmi3UInt64 counters[], fmi3UInt64 resolutions[])
{
    (void)counters;
    (void)resolutions;
    CLOCK_UNSUPPORTED("fmi3GetShiftFraction")
}

fmi3Status fmi3SetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                  size_t nValueReferences, const fmi3Float64 intervals[])
{
    (void)intervals;
    CLOCK_UNSUPPORTED("fmi3SetIntervalDecimal")
}

fmi3Status fmi3SetIntervalFraction(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                   size_t nValueReferences, const fmi3UInt64 counters[],
                                   const fmi3UInt64 resolutions[])
{
    (void)counters;
    (void)resolutions;
    CLOCK_UNSUPPORTED("fmi3SetIntervalFraction")
}

fmi3Status fmi3SetShiftDecimal(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                               size_t nValueReferences, const fmi3Float64 shifts[])
{
    (void)shifts;
    CLOCK_UNSUPPORTED("fmi3SetShiftDecimal")
}

fmi3Status fmi3SetShiftFraction(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                                size_t nValueReferences, const fmi3UInt64 counters[],
                                const fmi3UInt64 resolutions[])
{
    (void)counters;
    (void)resolutions;
    CLOCK_UNSUPPORTED("fmi3SetShiftFraction")
}

fmi3Status fmi3ActivateModelPartition(fmi3Instance instance, fmi3ValueReference clockReference,
                                      fmi3Float64 activationTime)
{
    (void)clockReference;
    (void)activationTime;
    UNSUPPORTED("fmi3ActivateModelPartition");
}

fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance instance) { UNSUPPORTED("fmi3EnterContinuousTimeMode"); }

fmi3Status fmi3CompletedIntegratorStep(fmi3Instance instance, fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi3Boolean *enterEventMode, fmi3Boolean *terminateSimulation)
{
    (void)noSetFMUStatePriorToCurrentPoint;
    (void)enterEventMode;
    (void)terminateSimulation;
    UNSUPPORTED("fmi3CompletedIntegratorStep");
}

fmi3Status fmi3SetTime(fmi3Instance instance, fmi3Float64 time)
{
    (void)time;
    UNSUPPORTED("fmi3SetTime");
}

fmi3Status fmi3SetContinuousStates(fmi3Instance instance, const fmi3Float64 continuousStates[],
                                   size_t nContinuousStates)
{
    (void)continuousStates;
    (void)nContinuousStates;
    UNSUPPORTED("fmi3SetContinuousStates");
}

fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance instance, fmi3Float64 derivatives[],
                                             size_t nContinuousStates)
{
    (void)derivatives;
    (void)nContinuousStates;
    UNSUPPORTED("fmi3GetContinuousStateDerivatives");
}

fmi3Status fmi3GetEventIndicators(fmi3Instance instance, fmi3Float64 eventIndicators[],
                                  size_t nEventIndicators)
{
    (void)eventIndicators;
    (void)nEventIndicators;
    UNSUPPORTED("fmi3GetEventIndicators");
}

fmi3Status fmi3GetContinuousStates(fmi3Instance instance, fmi3Float64 continuousStates[],
                                   size_t nContinuousStates)
{
    (void)continuousStates;
    (void)nContinuousStates;
    UNSUPPORTED("fmi3GetContinuousStates");
}

fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance instance, fmi3Float64 nominals[],
                                             size_t nContinuousStates)
{
    (void)nominals;
    (void)nContinuousStates;
    UNSUPPORTED("fmi3GetNominalsOfContinuousStates");
}

fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance instance, size_t *nEventIndicators)
{
    (void)nEventIndicators;
    UNSUPPORTED("fmi3GetNumberOfEventIndicators");
}

fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance instance, size_t *nContinuousStates)
{
    (void)nContinuousStates;
    UNSUPPORTED("fmi3GetNumberOfContinuousStates");
}
