/*
 * coil_harness.c - consistency harness for the coil-aware laws of the generated
 * controller (tests/test_embed_coil.py compiles it with the strict flags and feeds it on
 * stdin).
 *
 * Input, whitespace separated:
 *   the fields of emseat_params_t in EMSEAT_PARAMS_FIELDS order,
 *   the number of states n,
 *   n records "z_s dz_s z_c dz_c xi T_s psi_upper psi_lower a_c h".
 * Output, one line per record, every value at full precision (%.17g):
 *   F i_upper i_lower xi_next u_upper_law u_lower_law u_upper u_lower st_bias st_voltage
 * Exit status 0 on success, 2 on malformed input, 3 if a law reports an error for a
 * record (every record must be a valid input; message on stderr).
 */
#include <stdio.h>

#include "emseat_controller.h"

static int read_double(double *out, const char *what, long record)
{
    if (scanf("%lf", out) != 1) {
        fprintf(stderr, "coil_harness: cannot read %s (record %ld)\n", what, record);
        return 0;
    }
    return 1;
}

int main(void)
{
    emseat_params_t p;
    long n, k;

#define READ_FIELD(name) \
    if (!read_double(&p.name, "parameter " #name, -1L)) { return 2; }
    EMSEAT_PARAMS_FIELDS(READ_FIELD)
#undef READ_FIELD

    if (scanf("%ld", &n) != 1 || n < 0) {
        fprintf(stderr, "coil_harness: cannot read the number of states\n");
        return 2;
    }
    for (k = 0; k < n; ++k) {
        emseat_meas_t m;
        emseat_coil_meas_t c;
        double xi, T_s, h, F, iu, il, u_law[2], uu, ul;
        emseat_status_t st_bias, st_volt;
        if (!read_double(&m.z_s, "z_s", k) || !read_double(&m.dz_s, "dz_s", k)
            || !read_double(&m.z_c, "z_c", k) || !read_double(&m.dz_c, "dz_c", k)
            || !read_double(&xi, "xi", k) || !read_double(&T_s, "T_s", k)
            || !read_double(&c.psi_upper, "psi_upper", k)
            || !read_double(&c.psi_lower, "psi_lower", k) || !read_double(&c.a_c, "a_c", k)
            || !read_double(&h, "h", k)) {
            return 2;
        }
        st_bias = emseat_ismc_bias_control(&p, &m, T_s, &xi, &F, &iu, &il);
        st_volt = emseat_sfc_voltage_control(&p, &m, &c, h, u_law, &uu, &ul);
        if ((st_bias | st_volt) & EMSEAT_ERROR_MASK) {
            fprintf(stderr, "coil_harness: record %ld: bias %s, voltage %s\n", k,
                    emseat_status_str(st_bias), emseat_status_str(st_volt));
            return 3;
        }
        printf("%.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %u %u\n", F, iu, il, xi,
               u_law[0], u_law[1], uu, ul, st_bias, st_volt);
    }
    return 0;
}
