/*
 * emseat_fmu_core.h - what every emseat FMU does, whatever FMI version wraps it.
 *
 * One core for the four kinds of FMU; emseat_fmu_model.h (written with the FMU) says
 * which parts it has and where each variable lives:
 *
 *   plant       the seat, body and tire under the two magnets: CasADi's C of the plant's
 *               RK4 step over one sample period dt with the currents, the road height
 *               and the seat force held (emseat_fmu_plant.c);
 *   controller  the sampled current law of the embeddable controller C
 *               (emseat_controller.c), its gains read from the FMU's parameters;
 *   closed loop both: at each sample the controller reads the plant's state, and the
 *               plant integrates over the sample with the currents it commands;
 *   loop        one CasADi step of a whole model (emseat_fmu_loop.c), the seat on its
 *               two R-L coils: its closed loop with the sampled law, the driver and the
 *               inner current loop, (x, w = [z_r; d], p, pc, pk) -> (x_next, y, gaps),
 *               its plant with the coil voltages held over one driver update h,
 *               (x, w = [u_upper; u_lower; z_r; d], p, pk) -> (x_next, y, gaps), or
 *               its controller at the driver's rate h, the law sampling at every M-th
 *               step, (x, w = the measured plant states, p, pk) -> (x_next, y) with no
 *               gaps (EMSEAT_FMU_CONTACT 0); the outputs y (acceleration, currents,
 *               voltages) are the step's, evaluated at the state and the inputs set
 *               last.
 *
 * Every variable is a double of one array; its value reference is its index. Outputs
 * computed from the inputs (the acceleration, the controller's currents) are evaluated
 * when they are read, from the inputs set last; a step advances the state by whole
 * samples of dt (the coils' plant and controller: of h), and a communication step that
 * is not a multiple of it is an error.
 *
 * Status values are those of fmi2Status and fmi3Status (OK 0, Warning 1, Error 3).
 * emseat_fmu2.c and emseat_fmu3.c wrap the core in the FMI 2.0 and 3.0 interfaces.
 */
#ifndef EMSEAT_FMU_CORE_H
#define EMSEAT_FMU_CORE_H

#include <stddef.h>

#include "emseat_fmu_model.h"

enum { EMSEAT_FMU_OK = 0, EMSEAT_FMU_WARNING = 1, EMSEAT_FMU_DISCARD = 2,
       EMSEAT_FMU_ERROR = 3 };

enum emseat_fmu_phase { EMSEAT_FMU_INSTANTIATED, EMSEAT_FMU_INITIALIZING,
                        EMSEAT_FMU_STEPPING, EMSEAT_FMU_TERMINATED, EMSEAT_FMU_FAILED };

/* What can be restored from an FMU state: everything that evolves. */
typedef struct {
    double r[EMSEAT_FMU_N_REAL];
    double t;           /* current communication point, s */
    double t_start;     /* start time, s */
    long long k;        /* samples taken since the start */
    int phase;
} emseat_fmu_snapshot_t;

typedef struct emseat_fmu emseat_fmu_t;

/* How the wrapper reports a message (status as above). */
typedef void (*emseat_fmu_log_t)(emseat_fmu_t *m, int status, const char *category,
                                 const char *text);

struct emseat_fmu {
    emseat_fmu_snapshot_t s;
    int outputs_valid;  /* computed outputs agree with the inputs and the state */
    int logging;
    int last_status;
    char *name;
    emseat_fmu_log_t log;
    const double **arg; /* CasADi's work arrays of the plant (NULL without one) */
    double **res;
    long long *iw;
    double *w;
};

/* Set up m (allocated by the wrapper, zeroed); 0 on success. */
int emseat_fmu_open(emseat_fmu_t *m, const char *name, emseat_fmu_log_t log, int logging);
void emseat_fmu_close(emseat_fmu_t *m);
void emseat_fmu_say(emseat_fmu_t *m, int status, const char *category, const char *text);
int emseat_fmu_fail(emseat_fmu_t *m, const char *text);
int emseat_fmu_in_phase(const emseat_fmu_t *m, int mask);

int emseat_fmu_setup(emseat_fmu_t *m, double start_time);      /* instantiated only */
int emseat_fmu_enter_initialization(emseat_fmu_t *m);
int emseat_fmu_exit_initialization(emseat_fmu_t *m);
int emseat_fmu_terminate(emseat_fmu_t *m);
void emseat_fmu_reset(emseat_fmu_t *m);
int emseat_fmu_get(emseat_fmu_t *m, const unsigned int vr[], size_t nvr, double value[]);
int emseat_fmu_set(emseat_fmu_t *m, const unsigned int vr[], size_t nvr,
                   const double value[]);
int emseat_fmu_do_step(emseat_fmu_t *m, double t, double h);
void emseat_fmu_restore(emseat_fmu_t *m, const emseat_fmu_snapshot_t *s);

#define EMSEAT_FMU_PHASE(p) (1 << (p))

#endif /* EMSEAT_FMU_CORE_H */
