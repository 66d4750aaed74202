/*
 * emseat_fmi3.h - the types and functions of the FMI 3.0 interface that an emseat
 * co-simulation FMU implements, declared as the FMI 3.0 standard specifies them (the
 * common functions of section 2.3 and the co-simulation functions of section 4). An
 * importer that compiles the FMU from its sources may use its own copy of the
 * standard's headers instead: the declarations are the same.
 */
#ifndef EMSEAT_FMI3_H
#define EMSEAT_FMI3_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#if defined(_WIN32)
#define EMSEAT_FMI3_API __declspec(dllexport)
#elif defined(__GNUC__)
#define EMSEAT_FMI3_API __attribute__((visibility("default")))
#else
#define EMSEAT_FMI3_API
#endif

typedef void *fmi3Instance;
typedef void *fmi3InstanceEnvironment;
typedef void *fmi3FMUState;
typedef uint32_t fmi3ValueReference;
typedef float fmi3Float32;
typedef double fmi3Float64;
typedef int8_t fmi3Int8;
typedef uint8_t fmi3UInt8;
typedef int16_t fmi3Int16;
typedef uint16_t fmi3UInt16;
typedef int32_t fmi3Int32;
typedef uint32_t fmi3UInt32;
typedef int64_t fmi3Int64;
typedef uint64_t fmi3UInt64;
typedef bool fmi3Boolean;
typedef char fmi3Char;
typedef const fmi3Char *fmi3String;
typedef uint8_t fmi3Byte;
typedef const fmi3Byte *fmi3Binary;
typedef bool fmi3Clock;

#define fmi3True true
#define fmi3False false
#define fmi3Version "3.0"

typedef enum { fmi3OK, fmi3Warning, fmi3Discard, fmi3Error, fmi3Fatal } fmi3Status;
typedef enum { fmi3Independent, fmi3Constant, fmi3Fixed, fmi3Tunable, fmi3Discrete,
               fmi3Dependent } fmi3DependencyKind;
typedef enum { fmi3IntervalNotYetKnown, fmi3IntervalUnchanged,
               fmi3IntervalChanged } fmi3IntervalQualifier;

typedef void (*fmi3LogMessageCallback)(fmi3InstanceEnvironment instanceEnvironment,
                                       fmi3Status status, fmi3String category,
                                       fmi3String message);
typedef void (*fmi3IntermediateUpdateCallback)(
    fmi3InstanceEnvironment instanceEnvironment, fmi3Float64 intermediateUpdateTime,
    fmi3Boolean intermediateVariableSetRequested, fmi3Boolean intermediateVariableGetAllowed,
    fmi3Boolean intermediateStepFinished, fmi3Boolean canReturnEarly,
    fmi3Boolean *earlyReturnRequested, fmi3Float64 *earlyReturnTime);

/* inquire the version, logging */
EMSEAT_FMI3_API const char *fmi3GetVersion(void);
EMSEAT_FMI3_API fmi3Status fmi3SetDebugLogging(fmi3Instance instance, fmi3Boolean loggingOn,
                                               size_t nCategories,
                                               const fmi3String categories[]);

typedef void (*fmi3ClockUpdateCallback)(fmi3InstanceEnvironment instanceEnvironment);
typedef void (*fmi3LockPreemptionCallback)(void);
typedef void (*fmi3UnlockPreemptionCallback)(void);

/* creation and destruction (model exchange and scheduled execution are refused) */
EMSEAT_FMI3_API fmi3Instance fmi3InstantiateModelExchange(
    fmi3String instanceName, fmi3String instantiationToken, fmi3String resourcePath,
    fmi3Boolean visible, fmi3Boolean loggingOn, fmi3InstanceEnvironment instanceEnvironment,
    fmi3LogMessageCallback logMessage);
EMSEAT_FMI3_API fmi3Instance fmi3InstantiateScheduledExecution(
    fmi3String instanceName, fmi3String instantiationToken, fmi3String resourcePath,
    fmi3Boolean visible, fmi3Boolean loggingOn, fmi3InstanceEnvironment instanceEnvironment,
    fmi3LogMessageCallback logMessage, fmi3ClockUpdateCallback clockUpdate,
    fmi3LockPreemptionCallback lockPreemption, fmi3UnlockPreemptionCallback unlockPreemption);
EMSEAT_FMI3_API fmi3Instance fmi3InstantiateCoSimulation(
    fmi3String instanceName, fmi3String instantiationToken, fmi3String resourcePath,
    fmi3Boolean visible, fmi3Boolean loggingOn, fmi3Boolean eventModeUsed,
    fmi3Boolean earlyReturnAllowed, const fmi3ValueReference requiredIntermediateVariables[],
    size_t nRequiredIntermediateVariables, fmi3InstanceEnvironment instanceEnvironment,
    fmi3LogMessageCallback logMessage, fmi3IntermediateUpdateCallback intermediateUpdate);
EMSEAT_FMI3_API void fmi3FreeInstance(fmi3Instance instance);

/* initialization, events, termination */
EMSEAT_FMI3_API fmi3Status fmi3EnterInitializationMode(fmi3Instance instance,
                                                       fmi3Boolean toleranceDefined,
                                                       fmi3Float64 tolerance,
                                                       fmi3Float64 startTime,
                                                       fmi3Boolean stopTimeDefined,
                                                       fmi3Float64 stopTime);
EMSEAT_FMI3_API fmi3Status fmi3ExitInitializationMode(fmi3Instance instance);
EMSEAT_FMI3_API fmi3Status fmi3EnterEventMode(fmi3Instance instance);
EMSEAT_FMI3_API fmi3Status fmi3Terminate(fmi3Instance instance);
EMSEAT_FMI3_API fmi3Status fmi3Reset(fmi3Instance instance);

/* getting and setting values */
#define EMSEAT_FMI3_GETSET(T)                                                             \
    EMSEAT_FMI3_API fmi3Status fmi3Get##T(fmi3Instance instance,                          \
                                          const fmi3ValueReference valueReferences[],     \
                                          size_t nValueReferences, fmi3##T values[],      \
                                          size_t nValues);                                \
    EMSEAT_FMI3_API fmi3Status fmi3Set##T(fmi3Instance instance,                          \
                                          const fmi3ValueReference valueReferences[],     \
                                          size_t nValueReferences, const fmi3##T values[], \
                                          size_t nValues);
EMSEAT_FMI3_GETSET(Float32)
EMSEAT_FMI3_GETSET(Float64)
EMSEAT_FMI3_GETSET(Int8)
EMSEAT_FMI3_GETSET(UInt8)
EMSEAT_FMI3_GETSET(Int16)
EMSEAT_FMI3_GETSET(UInt16)
EMSEAT_FMI3_GETSET(Int32)
EMSEAT_FMI3_GETSET(UInt32)
EMSEAT_FMI3_GETSET(Int64)
EMSEAT_FMI3_GETSET(UInt64)
EMSEAT_FMI3_GETSET(Boolean)
EMSEAT_FMI3_GETSET(String)
EMSEAT_FMI3_API fmi3Status fmi3GetBinary(fmi3Instance instance,
                                         const fmi3ValueReference valueReferences[],
                                         size_t nValueReferences, size_t valueSizes[],
                                         fmi3Binary values[], size_t nValues);
EMSEAT_FMI3_API fmi3Status fmi3SetBinary(fmi3Instance instance,
                                         const fmi3ValueReference valueReferences[],
                                         size_t nValueReferences, const size_t valueSizes[],
                                         const fmi3Binary values[], size_t nValues);
EMSEAT_FMI3_API fmi3Status fmi3GetClock(fmi3Instance instance,
                                        const fmi3ValueReference valueReferences[],
                                        size_t nValueReferences, fmi3Clock values[]);
EMSEAT_FMI3_API fmi3Status fmi3SetClock(fmi3Instance instance,
                                        const fmi3ValueReference valueReferences[],
                                        size_t nValueReferences, const fmi3Clock values[]);

/* variable dependencies */
EMSEAT_FMI3_API fmi3Status fmi3GetNumberOfVariableDependencies(
    fmi3Instance instance, fmi3ValueReference valueReference, size_t *nDependencies);
EMSEAT_FMI3_API fmi3Status fmi3GetVariableDependencies(
    fmi3Instance instance, fmi3ValueReference dependent, size_t elementIndicesOfDependent[],
    fmi3ValueReference independents[], size_t elementIndicesOfIndependents[],
    fmi3DependencyKind dependencyKinds[], size_t nDependencies);

/* FMU states */
EMSEAT_FMI3_API fmi3Status fmi3GetFMUState(fmi3Instance instance, fmi3FMUState *FMUState);
EMSEAT_FMI3_API fmi3Status fmi3SetFMUState(fmi3Instance instance, fmi3FMUState FMUState);
EMSEAT_FMI3_API fmi3Status fmi3FreeFMUState(fmi3Instance instance, fmi3FMUState *FMUState);
EMSEAT_FMI3_API fmi3Status fmi3SerializedFMUStateSize(fmi3Instance instance,
                                                      fmi3FMUState FMUState, size_t *size);
EMSEAT_FMI3_API fmi3Status fmi3SerializeFMUState(fmi3Instance instance,
                                                 fmi3FMUState FMUState,
                                                 fmi3Byte serializedState[], size_t size);
EMSEAT_FMI3_API fmi3Status fmi3DeserializeFMUState(fmi3Instance instance,
                                                   const fmi3Byte serializedState[],
                                                   size_t size, fmi3FMUState *FMUState);

/* partial derivatives */
EMSEAT_FMI3_API fmi3Status fmi3GetDirectionalDerivative(
    fmi3Instance instance, const fmi3ValueReference unknowns[], size_t nUnknowns,
    const fmi3ValueReference knowns[], size_t nKnowns, const fmi3Float64 seed[], size_t nSeed,
    fmi3Float64 sensitivity[], size_t nSensitivity);
EMSEAT_FMI3_API fmi3Status fmi3GetAdjointDerivative(
    fmi3Instance instance, const fmi3ValueReference unknowns[], size_t nUnknowns,
    const fmi3ValueReference knowns[], size_t nKnowns, const fmi3Float64 seed[], size_t nSeed,
    fmi3Float64 sensitivity[], size_t nSensitivity);

/* configuration mode */
EMSEAT_FMI3_API fmi3Status fmi3EnterConfigurationMode(fmi3Instance instance);
EMSEAT_FMI3_API fmi3Status fmi3ExitConfigurationMode(fmi3Instance instance);

/* clocks */
EMSEAT_FMI3_API fmi3Status fmi3GetIntervalDecimal(fmi3Instance instance,
                                                  const fmi3ValueReference valueReferences[],
                                                  size_t nValueReferences,
                                                  fmi3Float64 intervals[],
                                                  fmi3IntervalQualifier qualifiers[]);
EMSEAT_FMI3_API fmi3Status fmi3GetIntervalFraction(fmi3Instance instance,
                                                   const fmi3ValueReference valueReferences[],
                                                   size_t nValueReferences,
                                                   fmi3UInt64 counters[],
                                                   fmi3UInt64 resolutions[],
                                                   fmi3IntervalQualifier qualifiers[]);
EMSEAT_FMI3_API fmi3Status fmi3GetShiftDecimal(fmi3Instance instance,
                                               const fmi3ValueReference valueReferences[],
                                               size_t nValueReferences, fmi3Float64 shifts[]);
EMSEAT_FMI3_API fmi3Status fmi3GetShiftFraction(fmi3Instance instance,
                                                const fmi3ValueReference valueReferences[],
                                                size_t nValueReferences,
                                                fmi3UInt64 counters[],
                                                fmi3UInt64 resolutions[]);
EMSEAT_FMI3_API fmi3Status fmi3SetIntervalDecimal(fmi3Instance instance,
                                                  const fmi3ValueReference valueReferences[],
                                                  size_t nValueReferences,
                                                  const fmi3Float64 intervals[]);
EMSEAT_FMI3_API fmi3Status fmi3SetIntervalFraction(fmi3Instance instance,
                                                   const fmi3ValueReference valueReferences[],
                                                   size_t nValueReferences,
                                                   const fmi3UInt64 counters[],
                                                   const fmi3UInt64 resolutions[]);
EMSEAT_FMI3_API fmi3Status fmi3SetShiftDecimal(fmi3Instance instance,
                                               const fmi3ValueReference valueReferences[],
                                               size_t nValueReferences,
                                               const fmi3Float64 shifts[]);
EMSEAT_FMI3_API fmi3Status fmi3SetShiftFraction(fmi3Instance instance,
                                                const fmi3ValueReference valueReferences[],
                                                size_t nValueReferences,
                                                const fmi3UInt64 counters[],
                                                const fmi3UInt64 resolutions[]);
EMSEAT_FMI3_API fmi3Status fmi3EvaluateDiscreteStates(fmi3Instance instance);
EMSEAT_FMI3_API fmi3Status fmi3UpdateDiscreteStates(
    fmi3Instance instance, fmi3Boolean *discreteStatesNeedUpdate,
    fmi3Boolean *terminateSimulation, fmi3Boolean *nominalsOfContinuousStatesChanged,
    fmi3Boolean *valuesOfContinuousStatesChanged, fmi3Boolean *nextEventTimeDefined,
    fmi3Float64 *nextEventTime);

/* model exchange (not provided) */
EMSEAT_FMI3_API fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance instance);
EMSEAT_FMI3_API fmi3Status fmi3CompletedIntegratorStep(
    fmi3Instance instance, fmi3Boolean noSetFMUStatePriorToCurrentPoint,
    fmi3Boolean *enterEventMode, fmi3Boolean *terminateSimulation);
EMSEAT_FMI3_API fmi3Status fmi3SetTime(fmi3Instance instance, fmi3Float64 time);
EMSEAT_FMI3_API fmi3Status fmi3SetContinuousStates(fmi3Instance instance,
                                                   const fmi3Float64 continuousStates[],
                                                   size_t nContinuousStates);
EMSEAT_FMI3_API fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance instance,
                                                             fmi3Float64 derivatives[],
                                                             size_t nContinuousStates);
EMSEAT_FMI3_API fmi3Status fmi3GetEventIndicators(fmi3Instance instance,
                                                  fmi3Float64 eventIndicators[],
                                                  size_t nEventIndicators);
EMSEAT_FMI3_API fmi3Status fmi3GetContinuousStates(fmi3Instance instance,
                                                   fmi3Float64 continuousStates[],
                                                   size_t nContinuousStates);
EMSEAT_FMI3_API fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance instance,
                                                             fmi3Float64 nominals[],
                                                             size_t nContinuousStates);
EMSEAT_FMI3_API fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance instance,
                                                          size_t *nEventIndicators);
EMSEAT_FMI3_API fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance instance,
                                                           size_t *nContinuousStates);

/* scheduled execution (not provided) */
EMSEAT_FMI3_API fmi3Status fmi3ActivateModelPartition(fmi3Instance instance,
                                                      fmi3ValueReference clockReference,
                                                      fmi3Float64 activationTime);

/* co-simulation */
EMSEAT_FMI3_API fmi3Status fmi3EnterStepMode(fmi3Instance instance);
EMSEAT_FMI3_API fmi3Status fmi3GetOutputDerivatives(fmi3Instance instance,
                                                    const fmi3ValueReference valueReferences[],
                                                    size_t nValueReferences,
                                                    const fmi3Int32 orders[],
                                                    fmi3Float64 values[], size_t nValues);
EMSEAT_FMI3_API fmi3Status fmi3DoStep(fmi3Instance instance,
                                      fmi3Float64 currentCommunicationPoint,
                                      fmi3Float64 communicationStepSize,
                                      fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                                      fmi3Boolean *eventHandlingNeeded,
                                      fmi3Boolean *terminateSimulation,
                                      fmi3Boolean *earlyReturn,
                                      fmi3Float64 *lastSuccessfulTime);

#ifdef __cplusplus
}
#endif

#endif /* EMSEAT_FMI3_H */
