/*
 * emseat_fmu.c - the FMI 2.0 co-simulation interface of an emseat FMU.
 *
 * One file for the three kinds of FMU; emseat_fmu_model.h (written with the FMU) says
 * which parts it has and where each variable lives:
 *
 *   plant       the seat, body and tire under the two magnets: CasADi's C of the plant's
 *               RK4 step over one sample period dt with the currents, the road height
 *               and the seat force held (emseat_fmu_plant.c);
 *   controller  the sampled current law of the embeddable controller C
 *               (emseat_controller.c), its gains read from the FMU's parameters;
 *   closed loop both: at each sample the controller reads the plant's state, and the
 *               plant integrates over the sample with the currents it commands.
 *
 * Every variable is a double of one array; its value reference is its index. Outputs
 * computed from the inputs (the acceleration, the controller's currents) are evaluated
 * when they are read, from the inputs set last; fmi2DoStep advances the state by whole
 * samples of dt, and a communication step that is not a multiple of dt is an error.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "emseat_fmi2.h"
#include "emseat_fmu_model.h"

#if EMSEAT_FMU_PLANT
#include "emseat_fmu_plant.h"
#endif
#if EMSEAT_FMU_CONTROLLER
#include "emseat_controller.h"
#endif

enum phase { PH_INSTANTIATED, PH_INIT, PH_STEP, PH_TERMINATED, PH_ERROR };

/* What can be restored with fmi2SetFMUstate: everything that evolves. */
typedef struct {
    double r[EMSEAT_FMU_N_REAL];
    double t;           /* current communication point, s */
    double t_start;     /* start time, s */
    long long k;        /* samples taken since the start */
    int phase;
} snapshot_t;

typedef struct {
    snapshot_t s;
    int outputs_valid;  /* computed outputs agree with the inputs and the state */
    int logging;
    char *name;
    fmi2CallbackFunctions cb;
    fmi2Status last_status;
#if EMSEAT_FMU_PLANT
    const double **arg;
    double **res;
    long long *iw;
    double *w;
#endif
} instance_t;

static void say(instance_t *m, fmi2Status status, const char *category, const char *text)
{
    /* Errors and warnings are always reported; the rest only with debug logging on. */
    if (m == NULL || m->cb.logger == NULL) return;
    if (status == fmi2OK && !m->logging) return;
    m->cb.logger(m->cb.componentEnvironment, m->name, status, category, "%s", text);
}

static fmi2Status fail(instance_t *m, const char *text)
{
    say(m, fmi2Error, "logStatusError", text);
    return fmi2Error;
}

static int finite_all(const double *x, int n)
{
    for (int i = 0; i < n; ++i)
        if (!isfinite(x[i])) return 0;
    return 1;
}

#if EMSEAT_FMU_CONTROLLER
/* One sample of the current law at the measured motion; xi is advanced in place. */
static fmi2Status law(instance_t *m, double *xi, double *i_upper, double *i_lower)
{
    const double *r = m->s.r;
    emseat_params_t p = emseat_params_default();
    emseat_meas_t meas;
    emseat_status_t st;
    double force;
#define EMSEAT_FMU_SET_FIELD(field, vr) p.field = r[vr];
    EMSEAT_FMU_CTRL_FIELDS(EMSEAT_FMU_SET_FIELD)
#undef EMSEAT_FMU_SET_FIELD
    meas.z_s = r[EMSEAT_FMU_VR_MEAS];
    meas.dz_s = r[EMSEAT_FMU_VR_MEAS + 1];
    meas.z_c = r[EMSEAT_FMU_VR_MEAS + 2];
    meas.dz_c = r[EMSEAT_FMU_VR_MEAS + 3];
#if EMSEAT_FMU_INTEGRAL
    st = emseat_ismc_control(&p, &meas, r[EMSEAT_FMU_VR_DT], xi, &force, i_upper, i_lower);
#else
    (void)xi;
    st = emseat_sfc_control(&p, &meas, &force, i_upper, i_lower);
#endif
    if (st & EMSEAT_ERROR_MASK) {
        char text[200];
        snprintf(text, sizeof text, "controller at t = %.9g s: %s; both currents are 0",
                 m->s.t, emseat_status_str(st));
        say(m, fmi2Warning, "logStatusWarning", text);
        return fmi2Warning;
    }
    return fmi2OK;
}
#endif

#if EMSEAT_FMU_PLANT
static int plant_call(instance_t *m, int (*f)(const double **, double **, long long *,
                                              double *, int),
                      double *out, double *out2)
{
    const double *r = m->s.r;
    double u[4];
    u[0] = r[EMSEAT_FMU_VR_I_UPPER];
    u[1] = r[EMSEAT_FMU_VR_I_LOWER];
    u[2] = r[EMSEAT_FMU_VR_Z_R];
    u[3] = r[EMSEAT_FMU_VR_D];
    m->arg[0] = r + EMSEAT_FMU_VR_X;
    m->arg[1] = u;
    m->arg[2] = r + EMSEAT_FMU_VR_P;
    m->res[0] = out;
    m->res[1] = out2;
    return f(m->arg, m->res, m->iw, m->w, 0);
}
#endif

/* The outputs computed from the state and the inputs set last. */
static fmi2Status update_outputs(instance_t *m)
{
    fmi2Status status = fmi2OK;
    if (m->outputs_valid) return fmi2OK;
#if EMSEAT_FMU_CONTROLLER
    {
        double xi = 0.0;
#if EMSEAT_FMU_INTEGRAL
        xi = m->s.r[EMSEAT_FMU_VR_XI];   /* a copy: reading does not advance it */
#endif
        status = law(m, &xi, &m->s.r[EMSEAT_FMU_VR_I_UPPER], &m->s.r[EMSEAT_FMU_VR_I_LOWER]);
    }
#endif
#if EMSEAT_FMU_PLANT
    if (plant_call(m, emseat_fmu_plant_acc, &m->s.r[EMSEAT_FMU_VR_ACC], NULL))
        return fail(m, "the plant's acceleration could not be evaluated");
#endif
    m->outputs_valid = 1;
    return status;
}

/* One sample period: the controller samples, the plant integrates over dt. */
static fmi2Status sample(instance_t *m)
{
    fmi2Status status = fmi2OK;
    double *r = m->s.r;
#if EMSEAT_FMU_CONTROLLER
    {
        double xi = 0.0;
#if EMSEAT_FMU_INTEGRAL
        xi = r[EMSEAT_FMU_VR_XI];
#endif
        status = law(m, &xi, &r[EMSEAT_FMU_VR_I_UPPER], &r[EMSEAT_FMU_VR_I_LOWER]);
#if EMSEAT_FMU_INTEGRAL
        r[EMSEAT_FMU_VR_XI] = xi;
#endif
    }
#endif
#if EMSEAT_FMU_PLANT
    {
        double x_next[6], gap[2], d_min = r[EMSEAT_FMU_VR_DELTA_MIN];
        char text[240];
        if (plant_call(m, emseat_fmu_plant_step, x_next, gap) || !finite_all(x_next, 6)) {
            snprintf(text, sizeof text, "the plant's state is not finite after the step "
                     "from t = %.9g s", m->s.t);
            return fail(m, text);
        }
        memcpy(r + EMSEAT_FMU_VR_X, x_next, sizeof x_next);
        if (!(gap[0] > d_min && gap[1] > d_min)) {
            /* Armature contact (Eq. 10-11): the run stops as the study's does. */
            int upper = !isfinite(gap[0]) || gap[0] <= gap[1];
            snprintf(text, sizeof text, "armature contact at t = %.9g s: the %s gap is "
                     "%.6g m, at or below delta_min = %.6g m",
                     m->s.t + r[EMSEAT_FMU_VR_DT], upper ? "upper" : "lower",
                     upper ? gap[0] : gap[1], d_min);
            return fail(m, text);
        }
    }
#endif
    m->outputs_valid = 0;
    return status;
}

static instance_t *inst(fmi2Component c) { return (instance_t *)c; }

static int in_phase(instance_t *m, int mask)
{
    return m != NULL && ((1 << m->s.phase) & mask);
}

#define ANY_LIVE ((1 << PH_INSTANTIATED) | (1 << PH_INIT) | (1 << PH_STEP) | (1 << PH_TERMINATED))

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }

const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[])
{
    (void)nCategories;
    (void)categories;
    if (c == NULL) return fmi2Error;
    inst(c)->logging = loggingOn ? 1 : 0;
    return fmi2OK;
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation,
                              const fmi2CallbackFunctions *functions, fmi2Boolean visible,
                              fmi2Boolean loggingOn)
{
    instance_t *m;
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
    m = (instance_t *)calloc(1, sizeof *m);
    if (m == NULL) return NULL;
    m->name = (char *)malloc(strlen(name) + 1);
    if (m->name == NULL) {
        free(m);
        return NULL;
    }
    strcpy(m->name, name);
    if (functions != NULL) m->cb = *functions;
    m->logging = loggingOn ? 1 : 0;
#if EMSEAT_FMU_PLANT
    {
        long long n_arg = 0, n_res = 0, n_iw = 0, n_w = 0, a, b, i, w;
        emseat_fmu_plant_step_work(&a, &b, &i, &w);
        n_arg = a; n_res = b; n_iw = i; n_w = w;
        emseat_fmu_plant_acc_work(&a, &b, &i, &w);
        if (a > n_arg) n_arg = a;
        if (b > n_res) n_res = b;
        if (i > n_iw) n_iw = i;
        if (w > n_w) n_w = w;
        m->arg = (const double **)calloc((size_t)n_arg + 1, sizeof *m->arg);
        m->res = (double **)calloc((size_t)n_res + 1, sizeof *m->res);
        m->iw = (long long *)calloc((size_t)n_iw + 1, sizeof *m->iw);
        m->w = (double *)calloc((size_t)n_w + 1, sizeof *m->w);
        if (!m->arg || !m->res || !m->iw || !m->w) {
            fmi2FreeInstance(m);
            return NULL;
        }
    }
#endif
    memcpy(m->s.r, emseat_fmu_start, sizeof m->s.r);
    m->s.phase = PH_INSTANTIATED;
    return m;
}

void fmi2FreeInstance(fmi2Component c)
{
    instance_t *m = inst(c);
    if (m == NULL) return;
#if EMSEAT_FMU_PLANT
    free((void *)m->arg);
    free(m->res);
    free(m->iw);
    free(m->w);
#endif
    free(m->name);
    free(m);
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined,
                               fmi2Real tolerance, fmi2Real startTime,
                               fmi2Boolean stopTimeDefined, fmi2Real stopTime)
{
    instance_t *m = inst(c);
    (void)toleranceDefined;
    (void)tolerance;
    (void)stopTimeDefined;
    (void)stopTime;
    if (!in_phase(m, 1 << PH_INSTANTIATED))
        return fail(m, "fmi2SetupExperiment is allowed only after fmi2Instantiate");
    if (!isfinite(startTime)) return fail(m, "the start time must be finite");
    m->s.t_start = startTime;
    m->s.t = startTime;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c)
{
    instance_t *m = inst(c);
    if (!in_phase(m, 1 << PH_INSTANTIATED))
        return fail(m, "fmi2EnterInitializationMode is allowed only after fmi2Instantiate");
    m->s.phase = PH_INIT;
    m->outputs_valid = 0;
    return fmi2OK;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c)
{
    instance_t *m = inst(c);
    double dt;
    if (!in_phase(m, 1 << PH_INIT))
        return fail(m, "fmi2ExitInitializationMode is allowed only in initialization mode");
    dt = m->s.r[EMSEAT_FMU_VR_DT];
    if (!(isfinite(dt) && dt > 0.0)) {
        m->s.phase = PH_ERROR;
        return fail(m, "the sample time dt must be finite and > 0");
    }
    for (int i = 0; i < EMSEAT_FMU_N_REAL; ++i) {
        if (!isfinite(m->s.r[i]) && emseat_fmu_kind[i] != 'O') {
            char text[160];
            snprintf(text, sizeof text, "%s = %g is not finite", emseat_fmu_names[i],
                     m->s.r[i]);
            m->s.phase = PH_ERROR;
            return fail(m, text);
        }
    }
    m->s.k = 0;
    m->s.phase = PH_STEP;
    m->outputs_valid = 0;
    return fmi2OK;
}

fmi2Status fmi2Terminate(fmi2Component c)
{
    instance_t *m = inst(c);
    if (!in_phase(m, 1 << PH_STEP))
        return fail(m, "fmi2Terminate is allowed only after the initialization");
    m->s.phase = PH_TERMINATED;
    return fmi2OK;
}

fmi2Status fmi2Reset(fmi2Component c)
{
    instance_t *m = inst(c);
    if (m == NULL) return fmi2Error;
    memcpy(m->s.r, emseat_fmu_start, sizeof m->s.r);
    m->s.t = m->s.t_start = 0.0;
    m->s.k = 0;
    m->s.phase = PH_INSTANTIATED;
    m->outputs_valid = 0;
    return fmi2OK;
}

static fmi2Status check_vr(instance_t *m, const fmi2ValueReference vr[], size_t nvr)
{
    if (nvr > 0 && vr == NULL) return fail(m, "the value references are NULL");
    for (size_t i = 0; i < nvr; ++i) {
        if (vr[i] >= EMSEAT_FMU_N_REAL) {
            char text[120];
            snprintf(text, sizeof text, "value reference %u is not a Real of this FMU",
                     vr[i]);
            return fail(m, text);
        }
    }
    return fmi2OK;
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                       fmi2Real value[])
{
    instance_t *m = inst(c);
    fmi2Status status = fmi2OK;
    if (!in_phase(m, ANY_LIVE | (1 << PH_ERROR))) return fmi2Error;
    if (check_vr(m, vr, nvr) != fmi2OK) return fmi2Error;
    if (nvr > 0 && value == NULL) return fail(m, "the value array is NULL");
    if (m->s.phase != PH_INSTANTIATED && m->s.phase != PH_ERROR) {
        status = update_outputs(m);
        if (status > fmi2Warning) return status;
    }
    for (size_t i = 0; i < nvr; ++i) value[i] = m->s.r[vr[i]];
    return status;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                       const fmi2Real value[])
{
    instance_t *m = inst(c);
    if (!in_phase(m, ANY_LIVE & ~(1 << PH_TERMINATED)))
        return fail(m, "variables can be set only before fmi2Terminate");
    if (check_vr(m, vr, nvr) != fmi2OK) return fmi2Error;
    if (nvr > 0 && value == NULL) return fail(m, "the value array is NULL");
    for (size_t i = 0; i < nvr; ++i) {
        char kind = emseat_fmu_kind[vr[i]];
        int before_steps = m->s.phase != PH_STEP;
        if (kind == 'O' || ((kind == 'F' || kind == 'S') && !before_steps)) {
            char text[200];
            snprintf(text, sizeof text, "%s cannot be set %s", emseat_fmu_names[vr[i]],
                     kind == 'O' ? "(it is computed)"
                     : kind == 'F' ? "after the initialization (a fixed parameter)"
                                   : "after the initialization (a start value)");
            return fail(m, text);
        }
    }
    for (size_t i = 0; i < nvr; ++i) m->s.r[vr[i]] = value[i];
    m->outputs_valid = 0;
    return fmi2OK;
}

static fmi2Status no_such_variables(instance_t *m, size_t nvr)
{
    if (m == NULL) return fmi2Error;
    return nvr == 0 ? fmi2OK : fail(m, "this FMU has Real variables only");
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          fmi2Integer value[])
{
    (void)vr;
    (void)value;
    return no_such_variables(inst(c), nvr);
}

fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          fmi2Boolean value[])
{
    (void)vr;
    (void)value;
    return no_such_variables(inst(c), nvr);
}

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                         fmi2String value[])
{
    (void)vr;
    (void)value;
    return no_such_variables(inst(c), nvr);
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          const fmi2Integer value[])
{
    (void)vr;
    (void)value;
    return no_such_variables(inst(c), nvr);
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          const fmi2Boolean value[])
{
    (void)vr;
    (void)value;
    return no_such_variables(inst(c), nvr);
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                         const fmi2String value[])
{
    (void)vr;
    (void)value;
    return no_such_variables(inst(c), nvr);
}

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *state)
{
    instance_t *m = inst(c);
    snapshot_t *s;
    if (m == NULL || state == NULL) return fmi2Error;
    s = (snapshot_t *)(*state != NULL ? *state : malloc(sizeof *s));
    if (s == NULL) return fail(m, "out of memory for the FMU state");
    *s = m->s;
    *state = s;
    return fmi2OK;
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate state)
{
    instance_t *m = inst(c);
    if (m == NULL || state == NULL) return fmi2Error;
    m->s = *(const snapshot_t *)state;
    m->outputs_valid = 0;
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
    *size = sizeof(snapshot_t);
    return fmi2OK;
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate state,
                                 fmi2Byte serializedState[], size_t size)
{
    instance_t *m = inst(c);
    if (m == NULL || state == NULL || serializedState == NULL) return fmi2Error;
    if (size != sizeof(snapshot_t)) return fail(m, "the serialized state has the wrong size");
    memcpy(serializedState, state, sizeof(snapshot_t));
    return fmi2OK;
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[],
                                   size_t size, fmi2FMUstate *state)
{
    instance_t *m = inst(c);
    snapshot_t *s;
    if (m == NULL || state == NULL || serializedState == NULL) return fmi2Error;
    if (size != sizeof(snapshot_t)) return fail(m, "the serialized state has the wrong size");
    s = (snapshot_t *)(*state != NULL ? *state : malloc(sizeof *s));
    if (s == NULL) return fail(m, "out of memory for the FMU state");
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
    return fail(inst(c), "directional derivatives are not provided");
}

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[],
                                       size_t nvr, const fmi2Integer order[],
                                       const fmi2Real value[])
{
    (void)vr;
    (void)nvr;
    (void)order;
    (void)value;
    return fail(inst(c), "the inputs are held over each sample; input derivatives are "
                         "not used");
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[],
                                        size_t nvr, const fmi2Integer order[],
                                        fmi2Real value[])
{
    (void)vr;
    (void)nvr;
    (void)order;
    (void)value;
    return fail(inst(c), "output derivatives are not provided");
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint,
                      fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint)
{
    instance_t *m = inst(c);
    double dt, h = communicationStepSize, n;
    fmi2Status status = fmi2OK;
    char text[240];
    (void)noSetFMUStatePriorToCurrentPoint;
    if (!in_phase(m, 1 << PH_STEP))
        return fail(m, "fmi2DoStep is allowed only after fmi2ExitInitializationMode");
    dt = m->s.r[EMSEAT_FMU_VR_DT];
    n = floor(h / dt + 0.5);
    if (!(isfinite(h) && n >= 1.0 && fabs(h - n * dt) <= 1e-9 * h)) {
        snprintf(text, sizeof text, "the communication step %.17g s is not a whole "
                 "multiple of the sample time dt = %.17g s", h, dt);
        m->last_status = fmi2Error;
        return fail(m, text);
    }
    if (!(fabs(currentCommunicationPoint - m->s.t) <= 1e-9 * fmax(dt, fabs(m->s.t)))) {
        snprintf(text, sizeof text, "the communication point %.17g s is not the FMU's "
                 "time %.17g s", currentCommunicationPoint, m->s.t);
        m->last_status = fmi2Error;
        return fail(m, text);
    }
    for (long long i = 0; i < (long long)n; ++i) {
        fmi2Status st = sample(m);
        if (st > status) status = st;
        if (st > fmi2Warning) {
            m->s.phase = PH_ERROR;
            break;
        }
        m->s.k += 1;
        m->s.t = m->s.t_start + (double)m->s.k * dt;
    }
    m->last_status = status;
    return status;
}

fmi2Status fmi2CancelStep(fmi2Component c)
{
    return fail(inst(c), "fmi2DoStep always completes; there is no step to cancel");
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value)
{
    instance_t *m = inst(c);
    if (m == NULL || value == NULL) return fmi2Error;
    if (s != fmi2DoStepStatus) return fmi2Discard;
    *value = m->last_status;
    return fmi2OK;
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value)
{
    instance_t *m = inst(c);
    if (m == NULL || value == NULL) return fmi2Error;
    if (s != fmi2LastSuccessfulTime) return fmi2Discard;
    *value = m->s.t;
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
