"""The coil model and the voltage-input and bias-current designs, symbolic and numeric."""

import functools

import numpy as np
import pytest
import sympy as sp

from emseat_sym.params import DENSITY_CU, RHO_CU, MU_0
from emseat_sym.symbolic.coil import (copper_mass, current_loop_voltage, force_checks,
                                      inductance, inductance_from_circuit, saturate_voltage,
                                      winding_resistance)
from emseat_sym.symbolic.coil_control import (bias_current_law, bias_force, pole_placement,
                                              voltage_design, voltage_linearization)
from emseat_sym.symbolic.symbols import COIL, I_MAX, SYM


def test_inductance_from_the_circuit_and_the_force_law():
    delta = SYM["delta"]
    assert sp.simplify(inductance() - 2 * SYM["K"] / delta) == 0
    assert sp.simplify(inductance_from_circuit()
                       - SYM["mu_0"] * SYM["N"] ** 2 * SYM["S"] / (2 * delta)) == 0
    assert force_checks() == {"coenergy": True, "field_energy": True, "same_force": True,
                              "K": True}
    # 2K/delta at the paper's K = 12 and the seated gap 0.2 m is 120 H.
    assert float(inductance().subs({SYM["K"]: 12, delta: 0.2})) == pytest.approx(120.0)


def test_winding_resistance_and_copper_mass():
    vals = {SYM["N"]: 1000, COIL["turn_length"]: 0.5, COIL["wire_area"]: 2e-6,
            COIL["rho_cu"]: RHO_CU, COIL["density_cu"]: DENSITY_CU}
    assert float(winding_resistance().subs(vals)) == pytest.approx(1.72e-8 * 500 / 2e-6)
    assert float(copper_mass().subs(vals)) == pytest.approx(8960 * 500 * 2e-6)
    assert MU_0 == pytest.approx(4e-7 * np.pi)


def test_driver_saturation_with_and_without_recovery():
    u, V = sp.symbols("u V", real=True)
    f_rec = sp.lambdify([u, V], saturate_voltage(u, V, True))
    f_free = sp.lambdify([u, V], saturate_voltage(u, V, False))
    assert [f_rec(x, 48) for x in (-100, -10, 10, 100)] == [-48, -10, 10, 48]
    assert [f_free(x, 48) for x in (-100, -10, 10, 100)] == [0, 0, 10, 48]


def test_current_loop_is_dead_beat_at_a_fixed_gap():
    # With omega_i = 1/h and R i held, the flux reaches L i_cmd after one update h.
    h, delta, K, R = 1e-4, 0.2, 12.0, 3.0
    psi0, i_cmd = 50.0, 2.0
    u = current_loop_voltage(COIL["i_cmd"], COIL["psi"], SYM["delta"], COIL["R"],
                             COIL["omega_i"])
    uv = float(u.subs({COIL["i_cmd"]: i_cmd, COIL["psi"]: psi0, SYM["delta"]: delta,
                       COIL["R"]: R, COIL["omega_i"]: 1 / h, SYM["K"]: K}))
    psi1 = psi0 + h * (uv - R * psi0 * delta / (2 * K))
    assert psi1 == pytest.approx(2 * K / delta * i_cmd, rel=1e-12)


def test_voltage_input_has_relative_degree_three():
    lin = voltage_linearization()
    psi, K, m_s = COIL["psi"], SYM["K"], SYM["m_s"]
    assert lin.relative_degree == 3 and lin.proven and not lin.full_state
    assert sp.simplify(lin.degree.coefficient + psi / (2 * K * m_s)) == 0
    assert sp.simplify(lin.beta + 2 * K * m_s / psi) == 0
    assert lin.degree.singular_set == sp.Eq(psi, 0)
    # z3 is the seat acceleration with the lower magnet's pull psi^2/(4K).
    S = SYM
    acc = (S["k_s"] * (S["z_c"] - S["x1"]) + S["c_s"] * (S["dz_c"] - S["x2"])
           - psi ** 2 / (4 * K) + COIL["F_opp"]) / m_s
    assert sp.simplify(lin.phi[2] - acc) == 0
    assert lin.A == sp.Matrix([[0, 1, 0], [0, 0, 1], [0, 0, 0]])


def test_three_poles_from_the_specs_checked_by_python_control():
    import control
    d = voltage_design(0.75, 40.0, -200.0)
    A, B, C = (np.array(M.evalf(), dtype=float) for M in d.closed_loop())
    want = np.sort_complex(np.array([complex(p) for p in d.poles]))
    got = np.sort_complex(np.linalg.eigvals(A))
    assert np.allclose(got, want, rtol=1e-10)
    sys = control.ss(A, B, C, 0)
    assert float(control.dcgain(sys)) == pytest.approx(1.0, rel=1e-12)
    Ab = np.diag([1.0, 1.0], 1)
    Bb = np.array([[0.0], [0.0], [1.0]])
    k_place = np.asarray(control.place(Ab, Bb, want)).ravel()
    assert np.allclose(k_place, [float(k) for k in d.k], rtol=1e-8)
    # wn^2 * 200 = 320000 for the paper's pair -30 +- 26.46j and the pole -200.
    assert [float(k) for k in d.k] == pytest.approx([320000.0, 13600.0, 260.0])


def test_pole_placement_of_two_poles_matches_the_paper_gains():
    d = pole_placement((-30 + sp.sqrt(700) * sp.I, -30 - sp.sqrt(700) * sp.I))
    assert [float(k) for k in d.k] == pytest.approx([1600.0, 60.0])
    assert float(d.L) == pytest.approx(1600.0)


@functools.lru_cache(maxsize=1)
def bias_lambda():
    law = bias_current_law(SYM["F"])
    args = [SYM["F"], SYM["x1"], SYM["z_c"], SYM["z0"], SYM["gap_total"], SYM["K"],
            COIL["i0"], I_MAX]
    return sp.lambdify(args, [law["i_upper"], law["i_lower"]], "math")


@pytest.mark.parametrize("F", [-900.0, -50.0, 0.0, 30.0, 700.0])
@pytest.mark.parametrize("x1", [-0.03, 0.0, 0.02])
def test_bias_current_law_gives_the_required_force(F, x1):
    iu, il = bias_lambda()(F, x1, 0.005, 0.2, 0.4, 12.0, 2.5, 5.0)
    du, dd = 0.2 + 0.005 - x1, 0.4 - (0.2 + 0.005 - x1)
    assert 12.0 * (il ** 2 / dd ** 2 - iu ** 2 / du ** 2) == pytest.approx(F, abs=1e-9)
    assert il - 2.5 == pytest.approx(2.5 - iu, abs=1e-12)  # i0 +- i_c


def test_bias_force_is_linear_at_equal_gaps():
    f = bias_force(COIL["i0"], COIL["i_c"], SYM["delta"], SYM["delta"])
    assert sp.simplify(f - 4 * SYM["K"] * COIL["i0"] * COIL["i_c"] / SYM["delta"] ** 2) == 0
