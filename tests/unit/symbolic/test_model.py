import sympy as sp

from emseat_sym.symbolic.model import (coefficient_K, equations_of_motion, force_law, gaps,
                                       magnet_for_force, plant_rhs, seat_subsystem,
                                       signed_magnet_force)
from emseat_sym.symbolic.symbols import SYM, t
from emseat_sym.params import MU_0, Params

S = SYM


def _paper_eq(with_magnet):
    """Eq. (1) / Eq. (6) exactly as printed, as reference."""
    z_s, z_c, z_t, z_r = (sp.Function(n)(t) for n in ("z_s", "z_c", "z_t", "z_r"))
    F = S["F"] if with_magnet else 0
    d = sp.Derivative
    return [
        S["k_s"] * (z_c - z_s) + S["c_s"] * (d(z_c, t) - d(z_s, t)) - F,
        S["k_c"] * (z_t - z_c) + S["c_c"] * (d(z_t, t) - d(z_c, t))
        - S["k_s"] * (z_c - z_s) - S["c_s"] * (d(z_c, t) - d(z_s, t)) + F,
        S["k_t"] * (z_r - z_t) - S["k_c"] * (z_t - z_c) - S["c_c"] * (d(z_t, t) - d(z_c, t)),
    ]


def test_lagrange_gives_eq1_and_eq6():
    for with_magnet in (False, True):
        eqs = equations_of_motion(with_magnet=with_magnet)
        for eq, ref in zip(eqs, _paper_eq(with_magnet)):
            assert sp.simplify(eq.rhs - ref) == 0


def test_disturbance_acts_downward_on_the_seat_only():
    eqs = equations_of_motion(with_magnet=False, with_disturbance=True)
    assert sp.simplify(eqs[0].rhs.diff(S["d"])) == -1
    assert eqs[1].rhs.diff(S["d"]) == 0 and eqs[2].rhs.diff(S["d"]) == 0


def test_plant_rhs_matches_the_equations():
    X, (zr, F, d), rhs = plant_rhs()
    assert len(X) == 6 and rhs.shape == (6, 1)
    assert rhs[1].diff(F) == -1 / S["m_s"]
    assert rhs[3].diff(F) == 1 / S["m_c"]      # reaction on the body carrying the magnets
    assert rhs[5].diff(zr) == S["k_t"] / S["m_t"]
    assert sp.simplify(rhs[1].diff(X[0])) == -S["k_s"] / S["m_s"]


def test_coefficient_K_from_turns_and_area():
    p = Params()
    K = coefficient_K().subs({S["mu_0"]: MU_0, S["N"]: p.magnet.N_turns, S["S"]: p.pole_area})
    assert abs(float(K) - 12.0) < 1e-12


def test_force_law_and_gaps():
    g = gaps()
    assert sp.simplify(g["upper"] + g["lower"] - S["gap_total"]) == 0
    at_rest = {S["x1"]: 0, S["z_c"]: 0, S["z0"]: sp.Rational(1, 5), S["gap_total"]: sp.Rational(2, 5)}
    assert g["upper"].subs(at_rest) == g["lower"].subs(at_rest) == sp.Rational(1, 5)
    # Seat moving up closes the upper gap.
    assert g["upper"].diff(S["x1"]) == -1
    assert force_law(2, sp.Rational(1, 5)).subs(S["K"], 12) == 12 * 4 * 25
    assert magnet_for_force(3.0) == "lower" and magnet_for_force(-3.0) == "upper"
    Fnet = signed_magnet_force(0, 1, 1, sp.Rational(1, 2))
    assert Fnet.subs(S["K"], 1) == 4   # lower magnet alone pulls down (positive)


def test_seat_affine_form_is_eq16():
    lower = seat_subsystem("lower")
    delta = sp.Function("delta")(S["x1"])
    f_ref = sp.Matrix([S["x2"], (S["k_s"] * S["z_c"] + S["c_s"] * S["dz_c"] - S["k_s"] * S["x1"]
                                 - S["c_s"] * S["x2"]) / S["m_s"]])
    assert (lower.f - f_ref).applyfunc(sp.simplify) == sp.zeros(2, 1)
    assert sp.simplify(lower.g[1] + S["K"] / (delta ** 2 * S["m_s"])) == 0
    assert lower.h == S["x1"]
    upper = seat_subsystem("upper")
    assert sp.simplify(upper.g[1] + lower.g[1]) == 0


def test_bad_magnet_name():
    import pytest
    from emseat_sym.errors import ParameterError
    with pytest.raises(ParameterError, match="magnet"):
        seat_subsystem("left")
