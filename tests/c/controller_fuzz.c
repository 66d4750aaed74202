/*
 * controller_fuzz.c - random and adversarial inputs for the guarded controller
 * (tests/test_embedded_guards.py builds it with -fsanitize=address,undefined,
 * float-divide-by-zero -fno-sanitize-recover=all and runs it).
 *
 * Usage: controller_fuzz SAMPLES SEED
 *
 * Each sample calls emseat_params_check(), emseat_sfc_control(),
 * emseat_ismc_control(), emseat_ismc_bias_control() and emseat_sfc_voltage_control()
 * on one parameter set and one measurement; samples come in sequences that share a
 * parameter set and the two integrals (ISMC, bias drive). Parameters are valid random
 * sets or sets with fields replaced by NaN, +-inf, huge, tiny, denormal, zero or
 * negative values; measurements are inside the gap, at and just beyond its ends, far
 * outside, or adversarial in any field; so are the flux linkages and the body
 * acceleration of the voltage law; the sample and update periods and the integrals
 * themselves are attacked too. Every call is checked against what the header promises
 * (see check_call, check_voltage); a violated promise prints the case and exits 1.
 *
 * Output: one line "fuzz samples=... sfc_calls=... ismc_calls=... bias_calls=...
 * voltage_calls=... params_checks=... sequences=... valid_tails=...", then one line
 * "bit NAME COUNT" per status bit (calls of any law whose status held it).
 */
#include <float.h>
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "emseat_controller.h"

#define OFFSET(name) offsetof(emseat_params_t, name),
static const size_t FIELD_OFFSETS[] = { EMSEAT_PARAMS_FIELDS(OFFSET) };
#undef OFFSET
#define N_FIELDS (sizeof FIELD_OFFSETS / sizeof FIELD_OFFSETS[0])

static const char *const BIT_NAMES[] = {
    "SATURATED", "XI_HELD", "XI_CLAMPED", "XI_RESET", "GAP_OUTSIDE",
    "NONFINITE_INPUT", "BAD_PARAMS", "NUMERIC", "NULL_ARG"};
#define N_BITS (sizeof BIT_NAMES / sizeof BIT_NAMES[0])
static long bit_count[N_BITS];

static unsigned long long rng = 0x9E3779B97F4A7C15ULL;

static unsigned long long next_u64(void)
{
    rng ^= rng << 13;
    rng ^= rng >> 7;
    rng ^= rng << 17;
    return rng;
}

static double unit(void) /* [0, 1) */
{
    return (double)(next_u64() >> 11) * (1.0 / 9007199254740992.0);
}

static double uniform(double a, double b)
{
    return a + (b - a) * unit();
}

static int chance(double p)
{
    return unit() < p;
}

static double *field(emseat_params_t *p, size_t k)
{
    return (double *)(void *)((char *)p + FIELD_OFFSETS[k]);
}

/* NaN, infinities, extremes, denormals, signed zeros, plain and log-uniform values. */
static double adversarial(void)
{
    static const double table[] = {
        0.0, -0.0, 1.0, -1.0, 1e-12, -1e-12, 1e30, -1e30, 1e300, -1e300,
        DBL_MAX, -DBL_MAX, DBL_MIN, -DBL_MIN, 4.9406564584124654e-324,
        -4.9406564584124654e-324, 1e-310, -1e-310, 0.5, 1e6};
    const unsigned long long pick = next_u64() % 26u;
    if (pick < 20u) {
        return table[pick];
    }
    switch (pick) {
    case 20u: return NAN;
    case 21u: return -NAN;
    case 22u: return INFINITY;
    case 23u: return -INFINITY;
    case 24u: return pow(10.0, uniform(-320.0, 308.0)) * (chance(0.5) ? 1.0 : -1.0);
    default: return uniform(-10.0, 10.0);
    }
}

/* The documented rules of emseat_params_check(), written out independently. */
static int params_valid(const emseat_params_t *p)
{
    size_t k;
    emseat_params_t q = *p;
    for (k = 0; k < N_FIELDS; ++k) {
        if (!isfinite(*field(&q, k))) {
            return 0;
        }
    }
    return p->m_s > 0.0 && p->k_s > 0.0 && p->c_s >= 0.0 && p->K > 0.0 && p->z0 > 0.0
           && p->gap_total > 0.0 && p->i_max > 0.0 && p->epsilon >= 0.0
           && p->lam >= 0.0 && p->z0 < p->gap_total && p->R >= 0.0 && p->V_bat > 0.0
           && (p->recovery == 0.0 || p->recovery == 1.0) && p->i0 > 0.0;
}

static emseat_params_t random_params(int allow_bad)
{
    emseat_params_t p = emseat_params_default();
    p.m_s *= uniform(0.3, 3.0);
    p.k_s *= uniform(0.3, 3.0);
    p.c_s *= chance(0.05) ? 0.0 : uniform(0.0, 3.0);
    p.K *= chance(0.05) ? 1e-9 : uniform(0.1, 10.0);
    p.gap_total *= uniform(0.1, 3.0);
    p.z0 = p.gap_total * uniform(0.05, 0.95);
    p.i_max = chance(0.05) ? 1e-9 : uniform(0.1, 50.0);
    p.ratio = uniform(-1.0, 1.0);
    p.k1 *= uniform(-0.5, 4.0);
    p.k2 *= uniform(-0.5, 4.0);
    p.L *= uniform(-0.5, 4.0);
    p.c0 *= chance(0.02) ? 1e9 : uniform(-0.5, 4.0);
    p.c1 *= uniform(-0.5, 4.0);
    p.epsilon = chance(0.1) ? 0.0 : uniform(0.0, 1.0);
    p.lam *= uniform(0.0, 4.0);
    p.R *= chance(0.05) ? 0.0 : uniform(0.0, 3.0);
    p.V_bat *= uniform(0.05, 20.0);
    p.recovery = chance(0.5) ? 0.0 : 1.0;
    p.i0 = p.i_max * (chance(0.05) ? 1e-12 : uniform(0.01, 1.2));
    p.k1_v *= uniform(-0.5, 4.0);
    p.k2_v *= uniform(-0.5, 4.0);
    p.k3_v *= uniform(-0.5, 4.0);
    p.L_v *= uniform(-0.5, 4.0);
    if (allow_bad && chance(0.3)) {
        int n = 1 + (int)(next_u64() % 3u);
        while (n-- > 0) {
            *field(&p, (size_t)(next_u64() % N_FIELDS)) = adversarial();
        }
        if (chance(0.2)) {
            p.z0 = chance(0.5) ? p.gap_total : p.gap_total * uniform(1.0, 2.0);
        }
        if (chance(0.05)) {
            p.recovery = uniform(-1.0, 2.0); /* neither 0 nor 1 */
        }
    }
    return p;
}

/* Inside the gap, at and just beyond its ends, outside, or adversarial. */
static emseat_meas_t random_meas(const emseat_params_t *p)
{
    emseat_meas_t m;
    const double gap = p->gap_total, u = unit();
    double du;
    m.z_s = uniform(-0.05, 0.05);
    m.dz_s = uniform(-3.0, 3.0);
    m.dz_c = uniform(-3.0, 3.0);
    if (u < 0.5) {
        du = uniform(0.0, 1.0) * gap;
        if (chance(0.02)) {
            m.dz_s = chance(0.5) ? 1e150 : -1e300; /* finite but absurd speeds */
        }
    } else if (u < 0.65) {
        static const double ends[] = {0.0, 1.0};
        du = ends[next_u64() % 2u] * gap;
        if (chance(0.5)) {
            du = nextafter(du, du == 0.0 ? -1.0 : 2.0 * gap + 1.0); /* just outside */
        } else if (chance(0.3)) {
            du = du == 0.0 ? 4.9406564584124654e-324 : nextafter(du, 0.0);
        }
    } else if (u < 0.8) {
        du = chance(0.5) ? -uniform(1e-9, 1.0) : gap + uniform(1e-9, 1.0);
        if (chance(0.1)) {
            du = chance(0.5) ? -1e300 : 1e300;
        }
    } else {
        du = uniform(0.0, 1.0) * gap;
    }
    m.z_c = m.z_s - p->z0 + du;
    if (u >= 0.8) {
        if (chance(0.4)) m.z_s = adversarial();
        if (chance(0.4)) m.dz_s = adversarial();
        if (chance(0.4)) m.z_c = adversarial();
        if (chance(0.4)) m.dz_c = adversarial();
    }
    return m;
}

/* Flux linkages around the bias flux, near and below zero, or adversarial. */
static emseat_coil_meas_t random_coil(const emseat_params_t *p)
{
    emseat_coil_meas_t c;
    const double psi_b = p->z0 != 0.0 ? 2.0 * p->K * p->i0 / p->z0 : 300.0;
    double *psi[2];
    int j;
    psi[0] = &c.psi_upper;
    psi[1] = &c.psi_lower;
    for (j = 0; j < 2; ++j) {
        const double u = unit();
        if (u < 0.6) {
            *psi[j] = uniform(0.0, 2.0) * psi_b;
        } else if (u < 0.8) {
            static const double small[] = {0.0, -0.0, 1e-9, -1e-9, 1e-300, -1e-3, 1e-6};
            *psi[j] = small[next_u64() % 7u];
        } else {
            *psi[j] = adversarial();
        }
    }
    c.a_c = chance(0.9) ? uniform(-50.0, 50.0) : adversarial();
    return c;
}

static double random_ts(void)
{
    const double u = unit();
    if (u < 0.5) {
        return EMSEAT_T_S_DEFAULT;
    }
    if (u < 0.85) {
        return pow(10.0, uniform(-6.0, -1.0));
    }
    return chance(0.2) ? 1e300 : adversarial();
}

static void fail(const char *what, const emseat_params_t *p, const emseat_meas_t *m,
                 emseat_status_t st, double F, double iu, double il)
{
    size_t k;
    emseat_params_t q = *p;
    fprintf(stderr, "controller_fuzz: %s\n  status %#x (%s) F %.17g i_upper %.17g "
            "i_lower %.17g\n  meas %.17g %.17g %.17g %.17g\n  params", what, st,
            emseat_status_str(st), F, iu, il, m->z_s, m->dz_s, m->z_c, m->dz_c);
    for (k = 0; k < N_FIELDS; ++k) {
        fprintf(stderr, " %.17g", *field(&q, k));
    }
    fprintf(stderr, "\n");
    exit(1);
}

static void count_bits(emseat_status_t st)
{
    size_t b;
    for (b = 0; b < N_BITS; ++b) {
        if (st & (1u << b)) {
            ++bit_count[b];
        }
    }
}

/* What every call of a current law promises, whatever its input; bias: the bias drive
 * (both magnets may carry current; a current at 0 or i_max is a saturation). */
static void check_call(const emseat_params_t *p, const emseat_meas_t *m, int valid_p,
                       int valid_ts, emseat_status_t st, double F, double iu, double il,
                       int bias)
{
    const int finite_m = isfinite(m->z_s) && isfinite(m->dz_s) && isfinite(m->z_c)
                         && isfinite(m->dz_c);
    const double delta_u = -m->z_s + p->z0 + m->z_c;
    const int inside = delta_u >= 0.0 && -delta_u + p->gap_total >= 0.0;
    count_bits(st);
    if (st & ~(emseat_status_t)0x1FF) {
        fail("unknown status bits", p, m, st, F, iu, il);
    }
    if ((st & EMSEAT_ERROR_MASK) && !(iu == 0.0 && il == 0.0 && F == 0.0)) {
        fail("error status but not the safe state", p, m, st, F, iu, il);
    }
    if (!valid_p || !valid_ts) {
        if (!(st & EMSEAT_BAD_PARAMS)) {
            fail("bad parameters not reported", p, m, st, F, iu, il);
        }
        return;
    }
    if (st & EMSEAT_BAD_PARAMS) {
        fail("valid parameters reported bad", p, m, st, F, iu, il);
    }
    if (!(isfinite(iu) && isfinite(il) && iu >= 0.0 && il >= 0.0 && iu <= p->i_max
          && il <= p->i_max)) {
        fail("current not finite or outside [0, i_max]", p, m, st, F, iu, il);
    }
    if (!bias && iu != 0.0 && il != 0.0) {
        fail("both magnets on", p, m, st, F, iu, il);
    }
    if (!finite_m) {
        if (!(st & EMSEAT_NONFINITE_INPUT)) {
            fail("non-finite measurement not reported", p, m, st, F, iu, il);
        }
        return;
    }
    if (!inside && !(st & EMSEAT_GAP_OUTSIDE)) {
        fail("armature outside the gap not reported", p, m, st, F, iu, il);
    }
    if (inside && (st & EMSEAT_GAP_OUTSIDE)) {
        fail("armature inside the gap reported outside", p, m, st, F, iu, il);
    }
    if (!(st & EMSEAT_ERROR_MASK)) {
        const int at_limit = iu == p->i_max || il == p->i_max
                             || (bias && (iu == 0.0 || il == 0.0));
        if (at_limit != ((st & EMSEAT_SATURATED) != 0u)) {
            fail("saturation notice does not match the currents", p, m, st, F, iu, il);
        }
    }
}

/* The lowest voltage the driver may apply to a coil: -V_bat with recovery (else 0),
 * and not below R i - psi/h while that is negative; NAN where it overflows. */
static double voltage_floor(const emseat_params_t *p, double psi, double delta, double h,
                            double *scale)
{
    const double i = psi * delta / (2.0 * p->K), rate = psi / h;
    const double floor_sup = -p->V_bat * p->recovery;
    double lo;
    *scale = fabs(p->R * i) + fabs(rate) + p->V_bat;
    if (!isfinite(*scale)) {
        return NAN;
    }
    lo = p->R * i - rate;
    lo = lo < 0.0 ? lo : 0.0;
    return lo > floor_sup ? lo : floor_sup;
}

static void fail_voltage(const char *what, const emseat_params_t *p,
                         const emseat_meas_t *m, const emseat_coil_meas_t *c, double h,
                         emseat_status_t st, const double law[2], double uu, double ul)
{
    fprintf(stderr, "controller_fuzz: coil meas %.17g %.17g %.17g h %.17g u_law %.17g "
            "%.17g\n", c->psi_upper, c->psi_lower, c->a_c, h, law[0], law[1]);
    fail(what, p, m, st, law[0], uu, ul);
}

/* What every call of the voltage law promises, whatever its input. */
#define VFAIL(what) fail_voltage(what, p, m, c, h, st, law, uu, ul)
static void check_voltage(const emseat_params_t *p, const emseat_meas_t *m,
                          const emseat_coil_meas_t *c, double h, int valid_p,
                          emseat_status_t st, const double law[2], double uu, double ul)
{
    const int finite = isfinite(m->z_s) && isfinite(m->dz_s) && isfinite(m->z_c)
                       && isfinite(m->dz_c) && isfinite(c->psi_upper)
                       && isfinite(c->psi_lower) && isfinite(c->a_c);
    const double delta_u = -m->z_s + p->z0 + m->z_c;
    const int inside = delta_u >= 0.0 && -delta_u + p->gap_total >= 0.0;
    double scale, lo;
    int j;
    count_bits(st);
    if (st & ~(emseat_status_t)0x1FF) {
        VFAIL("voltage: unknown status bits");
    }
    if (st & (EMSEAT_XI_HELD | EMSEAT_XI_CLAMPED | EMSEAT_XI_RESET)) {
        VFAIL("voltage: integral notice without an integral");
    }
    if ((st & EMSEAT_ERROR_MASK)
        && !(uu == 0.0 && ul == 0.0 && law[0] == 0.0 && law[1] == 0.0)) {
        VFAIL("voltage: error status but voltages not 0");
    }
    if (!valid_p || !(isfinite(h) && h > 0.0)) {
        if (!(st & EMSEAT_BAD_PARAMS)) {
            VFAIL("voltage: bad parameters or h not reported");
        }
        return;
    }
    if (st & EMSEAT_BAD_PARAMS) {
        VFAIL("voltage: valid parameters reported bad");
    }
    if (!finite) {
        if (!(st & EMSEAT_NONFINITE_INPUT)) {
            VFAIL("voltage: non-finite input not reported");
        }
        return;
    }
    if (inside == ((st & EMSEAT_GAP_OUTSIDE) != 0u)) {
        VFAIL("voltage: gap status wrong");
    }
    if (st & EMSEAT_ERROR_MASK) {
        return;
    }
    for (j = 0; j < 2; ++j) {
        const double u = j == 0 ? uu : ul;
        const double psi = j == 0 ? c->psi_upper : c->psi_lower;
        const double delta = j == 0 ? delta_u : p->gap_total - delta_u;
        if (!(isfinite(u) && isfinite(law[j]) && u <= p->V_bat
              && u >= -p->V_bat * p->recovery)) {
            VFAIL("voltage: not finite or outside the supply's range");
        }
        lo = voltage_floor(p, psi, delta, h, &scale);
        if (isfinite(lo) && !(u >= lo - 1e-12 * scale)) {
            VFAIL("voltage: below the unipolar-current bound");
        }
    }
    if ((uu != law[0] || ul != law[1]) != ((st & EMSEAT_SATURATED) != 0u)) {
        VFAIL("voltage: saturation notice does not match the voltages");
    }
}
#undef VFAIL

static void null_arguments(void)
{
    const emseat_params_t p = emseat_params_default();
    const emseat_meas_t m = {0.0, 0.0, 0.0, 0.0};
    const emseat_coil_meas_t c = {300.0, 300.0, 0.0};
    double F = 1.0, iu = 1.0, il = 1.0, xi = 0.0, law[2];
    if (emseat_params_check(NULL) != EMSEAT_NULL_ARG
        || emseat_params_check(&p) != EMSEAT_OK || emseat_params_problem(&p) != NULL
        || !(emseat_sfc_control(NULL, &m, &F, &iu, &il) & EMSEAT_NULL_ARG)
        || iu != 0.0 || il != 0.0 || F != 0.0
        || !(emseat_sfc_control(&p, NULL, &F, &iu, &il) & EMSEAT_NULL_ARG)
        || !(emseat_sfc_control(&p, &m, NULL, &iu, NULL) & EMSEAT_NULL_ARG) || iu != 0.0
        || !(emseat_ismc_control(&p, &m, 1e-3, NULL, &F, &iu, &il) & EMSEAT_NULL_ARG)
        || emseat_sfc_control(&p, &m, NULL, &iu, &il) != EMSEAT_OK
        || emseat_ismc_control(&p, &m, 1e-3, &xi, NULL, &iu, &il) != EMSEAT_OK
        || !(emseat_ismc_bias_control(&p, &m, 1e-3, NULL, &F, &iu, &il) & EMSEAT_NULL_ARG)
        || iu != 0.0 || il != 0.0 || F != 0.0
        || (emseat_ismc_bias_control(&p, &m, 1e-3, &xi, NULL, &iu, &il)
            & EMSEAT_ERROR_MASK)
        || !(emseat_sfc_voltage_control(&p, &m, NULL, 1e-4, law, &iu, &il)
             & EMSEAT_NULL_ARG) || iu != 0.0 || il != 0.0 || law[0] != 0.0
        || !(emseat_sfc_voltage_control(&p, &m, &c, 1e-4, law, NULL, &il)
             & EMSEAT_NULL_ARG) || il != 0.0
        || (emseat_sfc_voltage_control(&p, &m, &c, 1e-4, NULL, &iu, &il)
            & EMSEAT_ERROR_MASK)
        || strcmp(emseat_status_str(EMSEAT_OK), "ok") != 0) {
        fprintf(stderr, "controller_fuzz: NULL argument handling\n");
        exit(1);
    }
}

int main(int argc, char **argv)
{
    long samples, done = 0, sequences = 0, tails = 0, sfc_calls = 0, ismc_calls = 0;
    long bias_calls = 0, voltage_calls = 0, checks = 0;
    size_t b;
    if (argc != 3 || (samples = strtol(argv[1], NULL, 10)) <= 0) {
        fprintf(stderr, "usage: controller_fuzz SAMPLES SEED\n");
        return 2;
    }
    rng ^= strtoull(argv[2], NULL, 10) * 0xD1B54A32D192ED03ULL;
    if (rng == 0u) {
        rng = 1u;
    }
    null_arguments();
    while (done < samples) {
        const emseat_params_t p = random_params(1);
        const int valid_p = params_valid(&p);
        const long length = 1 + (long)(next_u64() % 16u);
        const double bound = EMSEAT_XI_HORIZON * p.gap_total;
        double xi = chance(0.05) ? adversarial() : 0.0;
        double xi_b = chance(0.05) ? adversarial() : 0.0;
        emseat_status_t st_ismc = EMSEAT_OK, st_bias = EMSEAT_OK;
        long k;
        ++sequences;
        if ((emseat_params_check(&p) == EMSEAT_OK) != valid_p
            || (emseat_params_problem(&p) == NULL) != valid_p) {
            emseat_meas_t zero = {0.0, 0.0, 0.0, 0.0};
            fail("emseat_params_check disagrees with the documented rules", &p, &zero,
                 emseat_params_check(&p), 0.0, 0.0, 0.0);
        }
        ++checks;
        /* A sequence of any samples, then (valid parameters) 1-3 valid samples. */
        for (k = 0; k < length + 3; ++k) {
            const int tail = k >= length;
            emseat_meas_t m;
            emseat_coil_meas_t c;
            double T_s, h, F, iu, il, xi_before, law[2];
            emseat_status_t st;
            if (tail && !valid_p) {
                break;
            }
            if (tail) {
                const double du = uniform(0.01, 0.99) * p.gap_total;
                m.z_s = uniform(-0.05, 0.05);
                m.dz_s = uniform(-1.0, 1.0);
                m.z_c = m.z_s - p.z0 + du;
                m.dz_c = uniform(-1.0, 1.0);
                T_s = EMSEAT_T_S_DEFAULT;
                c.psi_upper = 2.0 * p.K * p.i0 / p.z0;
                c.psi_lower = c.psi_upper * uniform(0.5, 1.5);
                c.a_c = uniform(-5.0, 5.0);
                h = 0.1 * EMSEAT_T_S_DEFAULT;
            } else {
                m = random_meas(&p);
                c = random_coil(&p);
                T_s = random_ts();
                h = random_ts();
                if (chance(0.02)) {
                    xi = adversarial(); /* a caller that corrupts its integral */
                }
                if (chance(0.02)) {
                    xi_b = adversarial();
                }
            }
            if (emseat_params_check(&p) != (valid_p ? EMSEAT_OK : EMSEAT_BAD_PARAMS)) {
                fail("emseat_params_check is not repeatable", &p, &m, 0u, 0.0, 0.0, 0.0);
            }
            ++checks;
            st = emseat_sfc_control(&p, &m, &F, &iu, &il);
            ++sfc_calls;
            check_call(&p, &m, valid_p, 1, st, F, iu, il, 0);
            if ((done & 15) == 0) {
                double iu2 = -1.0, il2 = -1.0;
                const double F2 = emseat_sfc_currents(&p, &m, &iu2, &il2);
                if (memcmp(&F, &F2, sizeof F) || memcmp(&iu, &iu2, sizeof iu)
                    || memcmp(&il, &il2, sizeof il)) {
                    fail("emseat_sfc_currents differs from emseat_sfc_control", &p, &m,
                         st, F2, iu2, il2);
                }
            }
            xi_before = xi;
            st = emseat_ismc_control(&p, &m, T_s, &xi, &F, &iu, &il);
            st_ismc = st;
            ++ismc_calls;
            check_call(&p, &m, valid_p, isfinite(T_s) && T_s > 0.0, st, F, iu, il, 0);
            if (!isfinite(xi)) {
                fail("integral not finite after a call", &p, &m, st, F, iu, il);
            }
            if (!isfinite(xi_before) && !(xi == 0.0 && (st & EMSEAT_XI_RESET))) {
                fail("non-finite integral not reset to 0", &p, &m, st, F, iu, il);
            }
            if ((st & EMSEAT_ERROR_MASK) && isfinite(xi_before)) {
                const int clamps = valid_p && isfinite(T_s) && T_s > 0.0;
                const double held = !clamps ? xi_before
                                    : (xi_before > bound ? bound
                                       : (xi_before < -bound ? -bound : xi_before));
                if (xi != held || !(st & EMSEAT_XI_HELD)) {
                    fail("integral not held after a bad sample", &p, &m, st, F, iu, il);
                }
            }
            if (valid_p && isfinite(T_s) && T_s > 0.0 && !(fabs(xi) <= bound)) {
                fail("integral beyond its bound", &p, &m, st, F, iu, il);
            }
            /* the bias drive: the same integral policy, its own integral */
            xi_before = xi_b;
            st = emseat_ismc_bias_control(&p, &m, T_s, &xi_b, &F, &iu, &il);
            st_bias = st;
            ++bias_calls;
            check_call(&p, &m, valid_p, isfinite(T_s) && T_s > 0.0, st, F, iu, il, 1);
            if (!isfinite(xi_b)
                || (!isfinite(xi_before) && !(xi_b == 0.0 && (st & EMSEAT_XI_RESET)))) {
                fail("bias: integral not finite, or not reset", &p, &m, st, F, iu, il);
            }
            if ((st & EMSEAT_ERROR_MASK) && isfinite(xi_before)) {
                const int clamps = valid_p && isfinite(T_s) && T_s > 0.0;
                const double held = !clamps ? xi_before
                                    : (xi_before > bound ? bound
                                       : (xi_before < -bound ? -bound : xi_before));
                if (xi_b != held || !(st & EMSEAT_XI_HELD)) {
                    fail("bias: integral not held after a bad sample", &p, &m, st, F, iu,
                         il);
                }
            }
            if (valid_p && isfinite(T_s) && T_s > 0.0 && !(fabs(xi_b) <= bound)) {
                fail("bias: integral beyond its bound", &p, &m, st, F, iu, il);
            }
            st = emseat_sfc_voltage_control(&p, &m, &c, h, law, &iu, &il);
            ++voltage_calls;
            check_voltage(&p, &m, &c, h, valid_p, st, law, iu, il);
            ++done;
        }
        if (valid_p) {
            ++tails;
            /* finite gains so large that the force overflows stay an error */
            if (!isfinite(xi) || !(fabs(xi) <= bound) || !isfinite(xi_b)
                || !(fabs(xi_b) <= bound)
                || (st_ismc & EMSEAT_ERROR_MASK & ~(emseat_status_t)EMSEAT_NUMERIC)
                || (st_bias & EMSEAT_ERROR_MASK & ~(emseat_status_t)EMSEAT_NUMERIC)) {
                emseat_meas_t zero = {0.0, 0.0, 0.0, 0.0};
                fail("integral did not recover after valid samples", &p, &zero, st_ismc,
                     xi, 0.0, 0.0);
            }
        }
    }
    printf("fuzz samples=%ld sfc_calls=%ld ismc_calls=%ld bias_calls=%ld voltage_calls=%ld "
           "params_checks=%ld sequences=%ld valid_tails=%ld\n", done, sfc_calls,
           ismc_calls, bias_calls, voltage_calls, checks, sequences, tails);
    for (b = 0; b < N_BITS; ++b) {
        printf("bit %s %ld\n", BIT_NAMES[b], bit_count[b]);
    }
    return 0;
}
