/*
 * example/main.c - smallest use of the generated controller (GENERATED; see the README
 * section "Embedding the controller in C"). Build from generated/controller/:
 *
 *     cc -std=c99 -O2 -I. example/main.c emseat_controller.c -lm -o example
 */
#include <stdio.h>

#include "emseat_controller.h"

int main(void)
{
    const emseat_params_t p = EMSEAT_PARAMS_DERIVED;
    /* seat 2 mm below, body 4 mm above equilibrium; seat rising, body falling */
    const emseat_meas_t m = { -0.002, 0.08, 0.004, -0.05 };
    double i_upper, i_lower, force;
    double xi = 0.0; /* ISMC error integral, m s: starts empty */
    emseat_status_t status;
    int k;

    status = emseat_params_check(&p); /* once, before the first sample */
    if (status != EMSEAT_OK) {
        fprintf(stderr, "bad parameters: %s\n", emseat_params_problem(&p));
        return 1;
    }
    status = emseat_sfc_control(&p, &m, &force, &i_upper, &i_lower);
    printf("sfc  F = %.12g N  i_upper = %.12g A  i_lower = %.12g A  status = %s\n",
           force, i_upper, i_lower, emseat_status_str(status));
    for (k = 0; k < 3; ++k) {
        status = emseat_ismc_control(&p, &m, EMSEAT_T_S_DEFAULT, &xi, &force, &i_upper,
                                     &i_lower);
        printf("ismc F = %.12g N  i_upper = %.12g A  i_lower = %.12g A  xi = %.12g m s"
               "  status = %s\n", force, i_upper, i_lower, xi, emseat_status_str(status));
    }
    return (status & EMSEAT_ERROR_MASK) ? 1 : 0;
}
