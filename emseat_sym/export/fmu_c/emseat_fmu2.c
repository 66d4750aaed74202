/*
 * emseat_fmu2.c - the FMI 2.0 co-simulation interface of an emseat FMU: each function
 * checks its arguments and hands over to the core (emseat_fmu_core.h).
 */
#include <stdlib.h>
#include <string.h>

#include "emseat_fmi2.h"
#include "emseat_fmu_core.h"

typedef struct {
    emseat_fmu_t core;   /* first: a pointer to it is a pointer to the instance */
    fmi2CallbackFunctions cb;
} instance_t;

static void fmi2_log(emseat_fmu_t *m, int status, const char *category, const char *text)
{
    instance_t *c = (instance_t *)m;
    if (c->cb.logger != NULL)
        c->cb.logger(c->cb.componentEnvironment, m->name, (fmi2Status)status, category,
                     "%s", text);
}

static emseat_fmu_t *core(fmi2Component c) { return (emseat_fmu_t *)c; }

#define LIVE (EMSEAT_FMU_PHASE(EMSEAT_FMU_INSTANTIATED) \
              | EMSEAT_FMU_PHASE(EMSEAT_FMU_INITIALIZING) \
              | EMSEAT_FMU_PHASE(EMSEAT_FMU_STEPPING) \
              | EMSEAT_FMU_PHASE(EMSEAT_FMU_TERMINATED) | EMSEAT_FMU_PHASE(EMSEAT_FMU_FAILED))

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }

const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[])
{
    (void)nCategories;
    (void)categories;
    if (c == NULL) return fmi2Error;
    core(c)->logging = loggingOn ? 1 : 0;
    return fmi2OK;
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation,
                              const fmi2CallbackFunctions *functions, fmi2Boolean visible,
                              fmi2Boolean loggingOn)
{
    instance_t *c;
    const char *name = instanceName != NULL ? instanceName : EMSEAT_FMU_MODEL_ID;
    (void)fmuResourceLocation;
    (void)visible;
    if (fmuType != fmi2CoSimulation || fmuGUID == NULL
        || strcmp(fmuGUID, EMSEAT_FMU_GUID) != 0) {
        if (functions != NULL && functions->logger != NULL)
            functions->logger(functions->componentEnvironment, name, fmi2Error,
                              "logStatusError", "%s",
                              fmuType != fmi2CoSimulation
                                  ? "this FMU supports co-simulation only"
                                  : "the GUID is not this FMU's (" EMSEAT_FMU_GUID ")");
        return NULL;
    }
    c = (instance_t *)calloc(1, sizeof *c);
    if (c == NULL) return NULL;
    if (functions != NULL) c->cb = *functions;
    if (emseat_fmu_open(&c->core, name, fmi2_log, loggingOn)) {
        emseat_fmu_close(&c->core);
        free(c);
        return NULL;
    }
    return c;
}

void fmi2FreeInstance(fmi2Component c)
{
    if (c == NULL) return;
    emseat_fmu_close(core(c));
    free(c);
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined,
                               fmi2Real tolerance, fmi2Real startTime,
                               fmi2Boolean stopTimeDefined, fmi2Real stopTime)
{
    (void)toleranceDefined;
    (void)tolerance;
    (void)stopTimeDefined;
    (void)stopTime;
    if (!emseat_fmu_in_phase(core(c), EMSEAT_FMU_PHASE(EMSEAT_FMU_INSTANTIATED)))
        return (fmi2Status)emseat_fmu_fail(core(c), "fmi2SetupExperiment is allowed only "
                                                    "after fmi2Instantiate");
    return (fmi2Status)emseat_fmu_setup(core(c), startTime);
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c)
{
    if (c == NULL) return fmi2Error;
    return (fmi2Status)emseat_fmu_enter_initialization(core(c));
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c)
{
    if (c == NULL) return fmi2Error;
    return (fmi2Status)emseat_fmu_exit_initialization(core(c));
}

fmi2Status fmi2Terminate(fmi2Component c)
{
    if (c == NULL) return fmi2Error;
    return (fmi2Status)emseat_fmu_terminate(core(c));
}

fmi2Status fmi2Reset(fmi2Component c)
{
    if (c == NULL) return fmi2Error;
    emseat_fmu_reset(core(c));
    return fmi2OK;
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                       fmi2Real value[])
{
    if (!emseat_fmu_in_phase(core(c), LIVE)) return fmi2Error;
    return (fmi2Status)emseat_fmu_get(core(c), vr, nvr, value);
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                       const fmi2Real value[])
{
    if (c == NULL) return fmi2Error;
    return (fmi2Status)emseat_fmu_set(core(c), vr, nvr, value);
}

static fmi2Status no_such_variables(fmi2Component c, size_t nvr)
{
    if (c == NULL) return fmi2Error;
    return nvr == 0 ? fmi2OK
                    : (fmi2Status)emseat_fmu_fail(core(c), "this FMU has Real variables only");
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          fmi2Integer value[])
{
    (void)vr;
    (void)value;
    return no_such_variables(c, nvr);
}

fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          fmi2Boolean value[])
{
    (void)vr;
    (void)value;
    return no_such_variables(c, nvr);
}

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                         fmi2String value[])
{
    (void)vr;
    (void)value;
    return no_such_variables(c, nvr);
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          const fmi2Integer value[])
{
    (void)vr;
    (void)value;
    return no_such_variables(c, nvr);
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          const fmi2Boolean value[])
{
    (void)vr;
    (void)value;
    return no_such_variables(c, nvr);
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                         const fmi2String value[])
{
    (void)vr;
    (void)value;
    return no_such_variables(c, nvr);
}

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *state)
{
    emseat_fmu_snapshot_t *s;
    if (c == NULL || state == NULL) return fmi2Error;
    s = (emseat_fmu_snapshot_t *)(*state != NULL ? *state : malloc(sizeof *s));
    if (s == NULL) return (fmi2Status)emseat_fmu_fail(core(c), "out of memory for the "
                                                               "FMU state");
    *s = core(c)->s;
    *state = s;
    return fmi2OK;
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate state)
{
    if (c == NULL || state == NULL) return fmi2Error;
    emseat_fmu_restore(core(c), (const emseat_fmu_snapshot_t *)state);
    return fmi2OK;
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *state)
{
    if (c == NULL || state == NULL) return fmi2Error;
    free(*state);
    *state = NULL;
    return fmi2OK;
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate state, size_t *size)
{
    (void)state;
    if (c == NULL || size == NULL) return fmi2Error;
    *size = sizeof(emseat_fmu_snapshot_t);
    return fmi2OK;
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate state,
                                 fmi2Byte serializedState[], size_t size)
{
    if (c == NULL || state == NULL || serializedState == NULL) return fmi2Error;
    if (size != sizeof(emseat_fmu_snapshot_t))
        return (fmi2Status)emseat_fmu_fail(core(c), "the serialized state has the wrong "
                                                    "size");
    memcpy(serializedState, state, sizeof(emseat_fmu_snapshot_t));
    return fmi2OK;
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[],
                                   size_t size, fmi2FMUstate *state)
{
    emseat_fmu_snapshot_t *s;
    if (c == NULL || state == NULL || serializedState == NULL) return fmi2Error;
    if (size != sizeof(emseat_fmu_snapshot_t))
        return (fmi2Status)emseat_fmu_fail(core(c), "the serialized state has the wrong "
                                                    "size");
    s = (emseat_fmu_snapshot_t *)(*state != NULL ? *state : malloc(sizeof *s));
    if (s == NULL) return (fmi2Status)emseat_fmu_fail(core(c), "out of memory for the "
                                                               "FMU state");
    memcpy(s, serializedState, sizeof *s);
    *state = s;
    return fmi2OK;
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c,
                                        const fmi2ValueReference vUnknown_ref[],
                                        size_t nUnknown,
                                        const fmi2ValueReference vKnown_ref[], size_t nKnown,
                                        const fmi2Real dvKnown[], fmi2Real dvUnknown[])
{
    (void)vUnknown_ref;
    (void)nUnknown;
    (void)vKnown_ref;
    (void)nKnown;
    (void)dvKnown;
    (void)dvUnknown;
    return (fmi2Status)emseat_fmu_fail(core(c), "directional derivatives are not provided");
}

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[],
                                       size_t nvr, const fmi2Integer order[],
                                       const fmi2Real value[])
{
    (void)vr;
    (void)nvr;
    (void)order;
    (void)value;
    return (fmi2Status)emseat_fmu_fail(core(c), "the inputs are held over each sample; "
                                                "input derivatives are not used");
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[],
                                        size_t nvr, const fmi2Integer order[],
                                        fmi2Real value[])
{
    (void)vr;
    (void)nvr;
    (void)order;
    (void)value;
    return (fmi2Status)emseat_fmu_fail(core(c), "output derivatives are not provided");
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint,
                      fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint)
{
    (void)noSetFMUStatePriorToCurrentPoint;
    if (c == NULL) return fmi2Error;
    return (fmi2Status)emseat_fmu_do_step(core(c), currentCommunicationPoint,
                                          communicationStepSize);
}

fmi2Status fmi2CancelStep(fmi2Component c)
{
    return (fmi2Status)emseat_fmu_fail(core(c), "fmi2DoStep always completes; there is no "
                                                "step to cancel");
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value)
{
    if (c == NULL || value == NULL) return fmi2Error;
    if (s != fmi2DoStepStatus) return fmi2Discard;
    *value = (fmi2Status)core(c)->last_status;
    return fmi2OK;
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value)
{
    if (c == NULL || value == NULL) return fmi2Error;
    if (s != fmi2LastSuccessfulTime) return fmi2Discard;
    *value = core(c)->s.t;
    return fmi2OK;
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value)
{
    (void)s;
    (void)value;
    return c == NULL ? fmi2Error : fmi2Discard;
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value)
{
    if (c == NULL || value == NULL) return fmi2Error;
    if (s != fmi2Terminated) return fmi2Discard;
    *value = fmi2False;
    return fmi2OK;
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value)
{
    (void)s;
    (void)value;
    return c == NULL ? fmi2Error : fmi2Discard;
}
