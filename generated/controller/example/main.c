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
    int k;

    force = emseat_sfc_currents(&p, &m, &i_upper, &i_lower);
    printf("sfc  F = %.12g N  i_upper = %.12g A  i_lower = %.12g A\n",
           force, i_upper, i_lower);
    for (k = 0; k < 3; ++k) {
        force = emseat_ismc_step(&p, &m, EMSEAT_T_S_DEFAULT, &xi, &i_upper, &i_lower);
        printf("ismc F = %.12g N  i_upper = %.12g A  i_lower = %.12g A  xi = %.12g m s\n",
               force, i_upper, i_lower, xi);
    }
    return 0;
}
