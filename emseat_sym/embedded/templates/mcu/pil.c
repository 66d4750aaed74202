/*
 * pil.c - processor-in-the-loop program of the single-precision controller, written by
 * `emseat export mcu`. The same file runs on the Cortex-M4F and on the host (pil.h),
 * so that both call the controller alike.
 *
 * states.bin (little endian): uint32 magic 0x314D5345, uint32 number of blocks; per
 * block: uint32 law (0 state feedback, 1 integral sliding mode, 2 integral sliding mode
 * through the bias-current drive, 3 the voltage law of the coils), uint32 samples n,
 * uint32 number of parameter fields, uint32 integral mode, then PIL_REAL T_s (the
 * voltage law: its update period h), the fields of emseat_params_t in the order of
 * EMSEAT_PARAMS_FIELDS, and n samples of PIL_REAL z_s, dz_s, z_c, dz_c, xi (the voltage
 * law: then psi_upper, psi_lower, a_c as well, 8 values a sample).
 *
 * currents.bin: per sample, PIL_REAL i_upper, PIL_REAL i_lower (the voltage law: the
 * coil voltages u_upper, u_lower), uint32 status, uint32 clock ticks of the control
 * call. Integral mode 0: the ISMC integral starts at 0 and the controller advances it
 * (the samples' xi are not read); 1: each sample's xi is the integral the call starts
 * from (the law evaluated on given integrals).
 *
 * PIL_REAL is the controller's real type (float; double for the double controller).
 */
#include <stddef.h>
#include <stdint.h>

#include "emseat_controller.h"
#include "pil.h"

#ifndef PIL_REAL
#define PIL_REAL float
#endif

#define PIL_MAGIC 0x314D5345u
#define PIL_CHUNK 128u
#define PIL_MAX_FIELDS 64u
#define PIL_MAX_WIDTH 8u

enum { PIL_SFC = 0, PIL_ISMC = 1, PIL_ISMC_BIAS = 2, PIL_SFC_VOLTAGE = 3 };

typedef PIL_REAL pil_real;

typedef struct pil_record {
    pil_real i_upper;
    pil_real i_lower;
    uint32_t status;
    uint32_t ticks;
} pil_record_t;

#define PIL_COUNT_FIELD(name) +1
#define PIL_READ_FIELD(name) p.name = values[k++];

static int pil_fail(const char *why)
{
    pil_say("pil: ");
    pil_say(why);
    pil_say("\n");
    pil_close();
    return 1;
}

static int pil_block(void)
{
    static pil_real states[PIL_MAX_WIDTH * PIL_CHUNK];
    static pil_record_t out[PIL_CHUNK];
    pil_real values[1u + PIL_MAX_FIELDS];
    emseat_params_t p = emseat_params_default();
    uint32_t head[4], done, k, width;
    pil_real T_s, xi = 0;
    if (pil_read(head, sizeof head) != 0) {
        return pil_fail("short block header");
    }
    if (head[0] > (uint32_t)PIL_SFC_VOLTAGE
        || head[2] != (0 EMSEAT_PARAMS_FIELDS(PIL_COUNT_FIELD)) || head[3] > 1u) {
        return pil_fail("unknown law, parameter layout or integral mode");
    }
    width = head[0] == (uint32_t)PIL_SFC_VOLTAGE ? 8u : 5u;
    if (pil_read(values, (uint32_t)((1u + head[2]) * sizeof(pil_real))) != 0) {
        return pil_fail("short parameters");
    }
    T_s = values[0];
    k = 1;
    EMSEAT_PARAMS_FIELDS(PIL_READ_FIELD)
    for (done = 0; done < head[1];) {
        const uint32_t m = (head[1] - done < PIL_CHUNK) ? head[1] - done : PIL_CHUNK;
        if (pil_read(states, (uint32_t)(width * m * sizeof(pil_real))) != 0) {
            return pil_fail("short states");
        }
        for (k = 0; k < m; ++k) {
            const pil_real *s = states + width * k;
            emseat_meas_t meas;
            emseat_coil_meas_t coil;
            pil_real i_up = 0, i_low = 0;
            uint32_t t0, t1;
            emseat_status_t st;
            meas.z_s = s[0];
            meas.dz_s = s[1];
            meas.z_c = s[2];
            meas.dz_c = s[3];
            if (head[3] == 1u) {
                xi = s[4];
            }
            coil.psi_upper = width > 5u ? s[5] : 0;
            coil.psi_lower = width > 5u ? s[6] : 0;
            coil.a_c = width > 5u ? s[7] : 0;
            t0 = pil_clock();
            switch (head[0]) {
            case PIL_ISMC:
                st = emseat_ismc_control(&p, &meas, T_s, &xi, NULL, &i_up, &i_low);
                break;
            case PIL_ISMC_BIAS:
                st = emseat_ismc_bias_control(&p, &meas, T_s, &xi, NULL, &i_up, &i_low);
                break;
            case PIL_SFC_VOLTAGE:
                st = emseat_sfc_voltage_control(&p, &meas, &coil, T_s, NULL, &i_up, &i_low);
                break;
            default:
                st = emseat_sfc_control(&p, &meas, NULL, &i_up, &i_low);
                break;
            }
            t1 = pil_clock();
            out[k].i_upper = i_up;
            out[k].i_lower = i_low;
            out[k].status = st;
            out[k].ticks = pil_elapsed(t0, t1);
        }
        if (pil_write(out, (uint32_t)(m * sizeof(pil_record_t))) != 0) {
            return pil_fail("cannot write currents");
        }
        done += m;
    }
    return 0;
}

int main(void)
{
    uint32_t head[2], b;
    if (pil_open() != 0) {
        return pil_fail("cannot open states.bin or currents.bin");
    }
    if (pil_read(head, sizeof head) != 0 || head[0] != PIL_MAGIC) {
        return pil_fail("states.bin is not a state file");
    }
    for (b = 0; b < head[1]; ++b) {
        if (pil_block() != 0) {
            return 1;
        }
    }
    pil_close();
    pil_say("pil: done\n");
    return 0;
}
