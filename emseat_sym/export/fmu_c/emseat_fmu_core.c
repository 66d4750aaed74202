/*
 * emseat_fmu_core.c - the model and the life cycle of an emseat FMU (see
 * emseat_fmu_core.h): variables, the controller's sample, the plant's RK4 step (or the
 * whole loop's step), the checks on what may be set when and on the communication step.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "emseat_fmu_core.h"

#if EMSEAT_FMU_PLANT
#include "emseat_fmu_plant.h"
#endif
#if EMSEAT_FMU_CONTROLLER
#include "emseat_controller.h"
#endif
#if EMSEAT_FMU_LOOP
#include "emseat_fmu_loop.h"
#endif

void emseat_fmu_say(emseat_fmu_t *m, int status, const char *category, const char *text)
{
    /* Errors and warnings are always reported; the rest only with debug logging on. */
    if (m == NULL || m->log == NULL) return;
    if (status == EMSEAT_FMU_OK && !m->logging) return;
    m->log(m, status, category, text);
}

int emseat_fmu_fail(emseat_fmu_t *m, const char *text)
{
    emseat_fmu_say(m, EMSEAT_FMU_ERROR, "logStatusError", text);
    return EMSEAT_FMU_ERROR;
}

int emseat_fmu_in_phase(const emseat_fmu_t *m, int mask)
{
    return m != NULL && (EMSEAT_FMU_PHASE(m->s.phase) & mask);
}

#if EMSEAT_FMU_LOOP && !defined(EMSEAT_FMU_CONTACT)
#define EMSEAT_FMU_CONTACT 1
#endif

#if EMSEAT_FMU_PLANT || EMSEAT_FMU_LOOP
static int finite_all(const double *x, int n)
{
    for (int i = 0; i < n; ++i)
        if (!isfinite(x[i])) return 0;
    return 1;
}
#endif

#if EMSEAT_FMU_PLANT || (EMSEAT_FMU_LOOP && EMSEAT_FMU_CONTACT)

/* Armature contact (Eq. 10-11) after the step from t: the run stops as the study's does. */
static int contact(emseat_fmu_t *m, const double gap[2])
{
    const double *r = m->s.r;
    double d_min = r[EMSEAT_FMU_VR_DELTA_MIN];
    char text[240];
    int upper;
    if (gap[0] > d_min && gap[1] > d_min) return EMSEAT_FMU_OK;
    upper = !isfinite(gap[0]) || gap[0] <= gap[1];
    snprintf(text, sizeof text, "armature contact at t = %.9g s: the %s gap is "
             "%.6g m, at or below delta_min = %.6g m", m->s.t + r[EMSEAT_FMU_VR_DT],
             upper ? "upper" : "lower", upper ? gap[0] : gap[1], d_min);
    return emseat_fmu_fail(m, text);
}
#endif

#if EMSEAT_FMU_CONTROLLER
/* One sample of the current law at the measured motion; xi is advanced in place. */
static int law(emseat_fmu_t *m, double *xi, double *i_upper, double *i_lower)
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
        emseat_fmu_say(m, EMSEAT_FMU_WARNING, "logStatusWarning", text);
        return EMSEAT_FMU_WARNING;
    }
    return EMSEAT_FMU_OK;
}
#endif

#if EMSEAT_FMU_PLANT
static int plant_call(emseat_fmu_t *m, int (*f)(const double **, double **, long long *,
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

#if EMSEAT_FMU_LOOP
/* One CasADi step from the state at t with the inputs held (the coil's closed loop,
 * plant or controller, emseat_fmu_loop.c): x_next, the outputs computed over the step,
 * the gaps after it (none for the controller: EMSEAT_FMU_CONTACT 0). Arguments: the
 * state, the inputs, the plant's parameters, the controller's (a closed loop) and the
 * coil's, each a block of consecutive variables. */
static int loop_call(emseat_fmu_t *m, double *x_next, double *y, double *gap)
{
    const double *r = m->s.r;
    int k = 0;
    m->arg[k++] = r + EMSEAT_FMU_VR_X;
    m->arg[k++] = r + EMSEAT_FMU_VR_W;
    m->arg[k++] = r + EMSEAT_FMU_VR_P;
#ifdef EMSEAT_FMU_VR_PC
    m->arg[k++] = r + EMSEAT_FMU_VR_PC;
#endif
    m->arg[k] = r + EMSEAT_FMU_VR_PK;
    m->res[0] = x_next;
    m->res[1] = y;
    m->res[2] = gap;
    return emseat_fmu_loop_step(m->arg, m->res, m->iw, m->w, 0);
}
#endif

/* The outputs computed from the state and the inputs set last. */
static int update_outputs(emseat_fmu_t *m)
{
    int status = EMSEAT_FMU_OK;
    if (m->outputs_valid) return EMSEAT_FMU_OK;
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
        return emseat_fmu_fail(m, "the plant's acceleration could not be evaluated");
#endif
#if EMSEAT_FMU_LOOP
    {
        double x_next[EMSEAT_FMU_N_X], gap[2];
        if (loop_call(m, x_next, &m->s.r[EMSEAT_FMU_VR_Y], gap))
            return emseat_fmu_fail(m, "the loop's outputs could not be evaluated");
    }
#endif
    m->outputs_valid = 1;
    return status;
}

/* One sample period: the controller samples, the plant integrates over dt. */
static int sample(emseat_fmu_t *m)
{
    int status = EMSEAT_FMU_OK;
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
        double x_next[6], gap[2];
        char text[240];
        if (plant_call(m, emseat_fmu_plant_step, x_next, gap) || !finite_all(x_next, 6)) {
            snprintf(text, sizeof text, "the plant's state is not finite after the step "
                     "from t = %.9g s", m->s.t);
            return emseat_fmu_fail(m, text);
        }
        memcpy(r + EMSEAT_FMU_VR_X, x_next, sizeof x_next);
        if (contact(m, gap) != EMSEAT_FMU_OK) return EMSEAT_FMU_ERROR;
    }
#endif
#if EMSEAT_FMU_LOOP
    {
        double x_next[EMSEAT_FMU_N_X], y[EMSEAT_FMU_N_Y], gap[2];
        char text[240];
        if (loop_call(m, x_next, y, gap) || !finite_all(x_next, EMSEAT_FMU_N_X)) {
            snprintf(text, sizeof text, "the loop's state is not finite after the step "
                     "from t = %.9g s", m->s.t);
            return emseat_fmu_fail(m, text);
        }
        memcpy(r + EMSEAT_FMU_VR_X, x_next, sizeof x_next);
#if EMSEAT_FMU_CONTACT
        if (contact(m, gap) != EMSEAT_FMU_OK) return EMSEAT_FMU_ERROR;
#endif
    }
#endif
    m->outputs_valid = 0;
    return status;
}

int emseat_fmu_open(emseat_fmu_t *m, const char *name, emseat_fmu_log_t log, int logging)
{
    m->name = (char *)malloc(strlen(name) + 1);
    if (m->name == NULL) return 1;
    strcpy(m->name, name);
    m->log = log;
    m->logging = logging ? 1 : 0;
#if EMSEAT_FMU_PLANT || EMSEAT_FMU_LOOP
    {
        long long n_arg, n_res, n_iw, n_w;
#if EMSEAT_FMU_PLANT
        long long a, b, i, w;
        emseat_fmu_plant_step_work(&n_arg, &n_res, &n_iw, &n_w);
        emseat_fmu_plant_acc_work(&a, &b, &i, &w);
        if (a > n_arg) n_arg = a;
        if (b > n_res) n_res = b;
        if (i > n_iw) n_iw = i;
        if (w > n_w) n_w = w;
#else
        emseat_fmu_loop_step_work(&n_arg, &n_res, &n_iw, &n_w);
#endif
        m->arg = (const double **)calloc((size_t)n_arg + 1, sizeof *m->arg);
        m->res = (double **)calloc((size_t)n_res + 2, sizeof *m->res);
        m->iw = (long long *)calloc((size_t)n_iw + 1, sizeof *m->iw);
        m->w = (double *)calloc((size_t)n_w + 1, sizeof *m->w);
        if (!m->arg || !m->res || !m->iw || !m->w) return 1;
    }
#endif
    emseat_fmu_reset(m);
    return 0;
}

void emseat_fmu_close(emseat_fmu_t *m)
{
    if (m == NULL) return;
    free((void *)m->arg);
    free(m->res);
    free(m->iw);
    free(m->w);
    free(m->name);
}

void emseat_fmu_reset(emseat_fmu_t *m)
{
    memcpy(m->s.r, emseat_fmu_start, sizeof m->s.r);
    m->s.t = m->s.t_start = 0.0;
    m->s.k = 0;
    m->s.phase = EMSEAT_FMU_INSTANTIATED;
    m->outputs_valid = 0;
    m->last_status = EMSEAT_FMU_OK;
}

int emseat_fmu_setup(emseat_fmu_t *m, double start_time)
{
    if (!isfinite(start_time)) return emseat_fmu_fail(m, "the start time must be finite");
    m->s.t_start = start_time;
    m->s.t = start_time;
    return EMSEAT_FMU_OK;
}

int emseat_fmu_enter_initialization(emseat_fmu_t *m)
{
    if (!emseat_fmu_in_phase(m, EMSEAT_FMU_PHASE(EMSEAT_FMU_INSTANTIATED)))
        return emseat_fmu_fail(m, "the initialization mode can be entered only after the "
                                  "instantiation");
    m->s.phase = EMSEAT_FMU_INITIALIZING;
    m->outputs_valid = 0;
    return EMSEAT_FMU_OK;
}

/* Whether v lies outside the declared range of variable i (then text says so). */
static int out_of_range(int i, double v, char *text, size_t size)
{
    if (v >= emseat_fmu_min[i] && v <= emseat_fmu_max[i]) return 0;
    snprintf(text, size, "%s = %g is out of range; allowed [%g, %g]", emseat_fmu_names[i],
             v, emseat_fmu_min[i], emseat_fmu_max[i]);
    return 1;
}

int emseat_fmu_exit_initialization(emseat_fmu_t *m)
{
    double dt;
    if (!emseat_fmu_in_phase(m, EMSEAT_FMU_PHASE(EMSEAT_FMU_INITIALIZING)))
        return emseat_fmu_fail(m, "the initialization mode can be left only after it was "
                                  "entered");
    dt = m->s.r[EMSEAT_FMU_VR_DT];
    if (!(isfinite(dt) && dt > 0.0)) {
        m->s.phase = EMSEAT_FMU_FAILED;
        return emseat_fmu_fail(m, "the sample time dt must be finite and > 0");
    }
    for (int i = 0; i < EMSEAT_FMU_N_REAL; ++i) {
        char text[200];
        if (emseat_fmu_kind[i] == 'O' || emseat_fmu_kind[i] == 'T') continue;
        if (!isfinite(m->s.r[i]))
            snprintf(text, sizeof text, "%s = %g is not finite", emseat_fmu_names[i],
                     m->s.r[i]);
        else if (!out_of_range(i, m->s.r[i], text, sizeof text))
            continue;
        m->s.phase = EMSEAT_FMU_FAILED;
        return emseat_fmu_fail(m, text);
    }
    m->s.k = 0;
    m->s.phase = EMSEAT_FMU_STEPPING;
    m->outputs_valid = 0;
    return EMSEAT_FMU_OK;
}

int emseat_fmu_terminate(emseat_fmu_t *m)
{
    if (!emseat_fmu_in_phase(m, EMSEAT_FMU_PHASE(EMSEAT_FMU_STEPPING)))
        return emseat_fmu_fail(m, "the FMU can be terminated only after the initialization");
    m->s.phase = EMSEAT_FMU_TERMINATED;
    return EMSEAT_FMU_OK;
}

static int check_vr(emseat_fmu_t *m, const unsigned int vr[], size_t nvr)
{
    if (nvr > 0 && vr == NULL) return emseat_fmu_fail(m, "the value references are NULL");
    for (size_t i = 0; i < nvr; ++i) {
        if (vr[i] >= EMSEAT_FMU_N_REAL) {
            char text[120];
            snprintf(text, sizeof text, "value reference %u is not a variable of this FMU",
                     vr[i]);
            return emseat_fmu_fail(m, text);
        }
    }
    return EMSEAT_FMU_OK;
}

int emseat_fmu_get(emseat_fmu_t *m, const unsigned int vr[], size_t nvr, double value[])
{
    int status = EMSEAT_FMU_OK;
    if (m == NULL) return EMSEAT_FMU_ERROR;
    if (check_vr(m, vr, nvr) != EMSEAT_FMU_OK) return EMSEAT_FMU_ERROR;
    if (nvr > 0 && value == NULL) return emseat_fmu_fail(m, "the value array is NULL");
#ifdef EMSEAT_FMU_VR_TIME
    m->s.r[EMSEAT_FMU_VR_TIME] = m->s.t;   /* the independent variable (FMI 3.0) */
#endif
    if (m->s.phase != EMSEAT_FMU_INSTANTIATED && m->s.phase != EMSEAT_FMU_FAILED) {
        status = update_outputs(m);
        if (status > EMSEAT_FMU_WARNING) return status;
    }
    for (size_t i = 0; i < nvr; ++i) value[i] = m->s.r[vr[i]];
    return status;
}

int emseat_fmu_set(emseat_fmu_t *m, const unsigned int vr[], size_t nvr,
                   const double value[])
{
    if (!emseat_fmu_in_phase(m, EMSEAT_FMU_PHASE(EMSEAT_FMU_INSTANTIATED)
                                | EMSEAT_FMU_PHASE(EMSEAT_FMU_INITIALIZING)
                                | EMSEAT_FMU_PHASE(EMSEAT_FMU_STEPPING)))
        return emseat_fmu_fail(m, "variables can be set only before the FMU is terminated");
    if (check_vr(m, vr, nvr) != EMSEAT_FMU_OK) return EMSEAT_FMU_ERROR;
    if (nvr > 0 && value == NULL) return emseat_fmu_fail(m, "the value array is NULL");
    for (size_t i = 0; i < nvr; ++i) {
        char kind = emseat_fmu_kind[vr[i]];
        int before_steps = m->s.phase != EMSEAT_FMU_STEPPING;
        char text[200];
        if (kind == 'O' || kind == 'T' || ((kind == 'F' || kind == 'S') && !before_steps)) {
            snprintf(text, sizeof text, "%s cannot be set %s", emseat_fmu_names[vr[i]],
                     kind == 'O' || kind == 'T' ? "(it is computed)"
                     : kind == 'F' ? "after the initialization (a fixed parameter)"
                                   : "after the initialization (a start value)");
            return emseat_fmu_fail(m, text);
        }
        if (isfinite(value[i]) && out_of_range((int)vr[i], value[i], text, sizeof text))
            return emseat_fmu_fail(m, text);
    }
    for (size_t i = 0; i < nvr; ++i) m->s.r[vr[i]] = value[i];
    m->outputs_valid = 0;
    return EMSEAT_FMU_OK;
}

int emseat_fmu_do_step(emseat_fmu_t *m, double t, double h)
{
    double dt, n;
    int status = EMSEAT_FMU_OK;
    char text[240];
    if (!emseat_fmu_in_phase(m, EMSEAT_FMU_PHASE(EMSEAT_FMU_STEPPING)))
        return emseat_fmu_fail(m, "a step is allowed only after the initialization");
    dt = m->s.r[EMSEAT_FMU_VR_DT];
    n = floor(h / dt + 0.5);
    if (!(isfinite(h) && n >= 1.0 && fabs(h - n * dt) <= 1e-9 * h)) {
        snprintf(text, sizeof text, "the communication step %.17g s is not a whole "
                 "multiple of the sample time dt = %.17g s", h, dt);
        m->last_status = EMSEAT_FMU_ERROR;
        return emseat_fmu_fail(m, text);
    }
    if (!(fabs(t - m->s.t) <= 1e-9 * fmax(dt, fabs(m->s.t)))) {
        snprintf(text, sizeof text, "the communication point %.17g s is not the FMU's "
                 "time %.17g s", t, m->s.t);
        m->last_status = EMSEAT_FMU_ERROR;
        return emseat_fmu_fail(m, text);
    }
    for (long long i = 0; i < (long long)n; ++i) {
        int st = sample(m);
        if (st > status) status = st;
        if (st > EMSEAT_FMU_WARNING) {
            m->s.phase = EMSEAT_FMU_FAILED;
            break;
        }
        m->s.k += 1;
        m->s.t = m->s.t_start + (double)m->s.k * dt;
    }
    m->last_status = status;
    return status;
}

void emseat_fmu_restore(emseat_fmu_t *m, const emseat_fmu_snapshot_t *s)
{
    m->s = *s;
    m->outputs_valid = 0;
}
