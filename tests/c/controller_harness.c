/*
 * controller_harness.c - consistency harness for the generated controller
 * (tests/test_embed.py compiles it with the strict flags and feeds it on stdin).
 *
 * Input, whitespace separated:
 *   the fields of emseat_params_t in EMSEAT_PARAMS_FIELDS order,
 *   the number of states n,
 *   n records "z_s dz_s z_c dz_c xi T_s".
 * Output, one line per record, every value at full precision (%.17g):
 *   F_sfc i_upper_sfc i_lower_sfc F_ismc i_upper_ismc i_lower_ismc xi_next
 * Exit status 0 on success, 2 on malformed input, 3 if a law reports an error for a
 * record (every record must be a valid input; message on stderr).
 */
#include <stdio.h>

#include "emseat_controller.h"

static int read_double(double *out, const char *what, long record)
{
    if (scanf("%lf", out) != 1) {
        fprintf(stderr, "controller_harness: cannot read %s (record %ld)\n", what, record);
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
        fprintf(stderr, "controller_harness: cannot read the number of states\n");
        return 2;
    }
    for (k = 0; k < n; ++k) {
        emseat_meas_t m;
        double xi, T_s, f_sfc, f_ismc;
        double iu_sfc, il_sfc, iu_ismc, il_ismc;
        emseat_status_t st_sfc, st_ismc;
        if (!read_double(&m.z_s, "z_s", k) || !read_double(&m.dz_s, "dz_s", k)
            || !read_double(&m.z_c, "z_c", k) || !read_double(&m.dz_c, "dz_c", k)
            || !read_double(&xi, "xi", k) || !read_double(&T_s, "T_s", k)) {
            return 2;
        }
        st_sfc = emseat_sfc_control(&p, &m, &f_sfc, &iu_sfc, &il_sfc);
        st_ismc = emseat_ismc_control(&p, &m, T_s, &xi, &f_ismc, &iu_ismc, &il_ismc);
        if ((st_sfc | st_ismc) & EMSEAT_ERROR_MASK) {
            fprintf(stderr, "controller_harness: record %ld: sfc %s, ismc %s\n", k,
                    emseat_status_str(st_sfc), emseat_status_str(st_ismc));
            return 3;
        }
        printf("%.17g %.17g %.17g %.17g %.17g %.17g %.17g\n",
               f_sfc, iu_sfc, il_sfc, f_ismc, iu_ismc, il_ismc, xi);
    }
    return 0;
}
