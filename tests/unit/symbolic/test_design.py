import math

import pytest
import sympy as sp
from hypothesis import given, settings, strategies as st
from scipy.optimize import brentq

from emseat_sym.symbolic.design import (Specs, integral_sliding_mode, second_order_poles, spec_bounds,
                                        state_feedback, state_feedback_from_gains,
                                        zeta_wn_from_poles)
from emseat_sym.symbolic.laws import required_force
from emseat_sym.symbolic.symbols import I_MAX, TS, XI, YD, Z
from emseat_sym.errors import SpecError
from emseat_sym.symbolic.model import gaps
from emseat_sym.symbolic.symbols import SYM

S = SYM


def test_spec_bounds_are_eq29():
    b = spec_bounds(Specs(0.03, 0.15))
    zeta_num = brentq(lambda z: math.exp(-z * math.pi / math.sqrt(1 - z * z)) - 0.03, 0.01, 0.99)
    assert float(b.zeta_min) == pytest.approx(zeta_num, rel=1e-12)
    assert float(b.zeta_min) == pytest.approx(0.7448, abs=1e-4)          # paper: ζ ≥ 0.74
    assert float(b.wn_min) == pytest.approx(31.39, abs=5e-3)             # paper: ωn ≥ 31.39
    assert float(b.wn_min) == pytest.approx(math.pi / (0.15 * math.sqrt(1 - zeta_num ** 2)))
    # At the chosen ζ = 0.75 the peak-time bound is a little higher than at ζ_min.
    assert float(b.wn_min_at(0.75, 0.15)) > float(b.wn_min)


@settings(max_examples=40, deadline=None)
@given(st.floats(0.001, 0.9), st.floats(0.01, 5.0))
def test_spec_bounds_solve_eq28(os_max, tp_max):
    b = spec_bounds(Specs(os_max, tp_max))
    z, w = float(b.zeta_min), float(b.wn_min)
    assert math.exp(-z * math.pi / math.sqrt(1 - z * z)) == pytest.approx(os_max, rel=1e-9)
    assert math.pi / (w * math.sqrt(1 - z * z)) == pytest.approx(tp_max, rel=1e-9)


@pytest.mark.parametrize("os_max, tp_max, needle", [
    (0.0, 0.15, "overshoot_max"), (1.0, 0.15, "overshoot_max"), (-0.1, 0.15, "overshoot_max"),
    (float("nan"), 0.15, "overshoot_max"), (0.03, 0.0, "peak_time_max"),
    (0.03, -1.0, "peak_time_max"), (0.03, float("inf"), "peak_time_max"),
])
def test_bad_specs(os_max, tp_max, needle):
    with pytest.raises(SpecError, match=needle):
        Specs(os_max, tp_max)


def test_derived_gains_for_the_papers_choice():
    d = state_feedback(0.75, 40)
    assert d.k == (1600, 60) and d.L == 1600
    assert set(d.poles) == {-30 + 10 * sp.sqrt(7) * sp.I, -30 - 10 * sp.sqrt(7) * sp.I}
    assert d.law == 1600 * YD - 1600 * Z[0] - 60 * Z[1]


@settings(max_examples=30, deadline=None)
@given(st.floats(0.1, 2.0), st.floats(1.0, 200.0))
def test_coefficient_matching_gives_wn2_and_2zeta_wn(zeta, wn):
    d = state_feedback(round(zeta, 3), round(wn, 2))
    z, w = round(zeta, 3), round(wn, 2)
    assert float(d.k[0]) == pytest.approx(w * w, rel=1e-12)
    assert float(d.k[1]) == pytest.approx(2 * z * w, rel=1e-12)
    assert float(d.L) == pytest.approx(w * w, rel=1e-12)          # unit static gain, Eq. 33
    assert float(d.zeta) == pytest.approx(z, rel=1e-12)


def test_paper_gains_and_their_poles():
    p = state_feedback_from_gains(1206.25, 60, 1206.25)
    assert set(p.poles) == {-30 + sp.Rational(35, 2) * sp.I, -30 - sp.Rational(35, 2) * sp.I}
    # The printed poles −30 ± 17.5j do not follow from the printed ζ = 0.75, ωn = 40:
    stated = second_order_poles(0.75, 40)
    assert abs(complex(stated[0]).imag) == pytest.approx(26.4575, abs=1e-4)
    assert float(p.zeta) == pytest.approx(0.8638, abs=1e-4)


def test_real_poles_for_overdamped_choice():
    poles = second_order_poles(1.5, 10)
    assert all(complex(q).imag == 0 for q in poles)
    z, w = zeta_wn_from_poles(poles)
    assert (float(z), float(w)) == pytest.approx((1.5, 10.0))


def test_ismc_coefficients_and_reaching_law():
    m = integral_sliding_mode((-40 + 20j, -40 - 20j), 1e-4, 500)
    assert (m.c0, m.c1) == (2000, 80)                          # Eq. 43
    assert m.v_eq == sp.expand(-80 * Z[1] - 2000 * (Z[0] - YD))  # Eq. 44
    # Substituting the law makes ṡ equal the reaching law (Eq. 45).
    sdot = m.surface_rate.subs(sp.Symbol("v", real=True), m.law)
    reach = -m.epsilon * sp.sign(m.surface) - m.lam * m.surface
    assert sp.simplify(sdot - reach) == 0
    assert set(sp.roots(sp.Poly(m.sliding_poly, sp.Symbol("s")), multiple=True)) == \
        {-40 + 20 * sp.I, -40 - 20 * sp.I}
    with pytest.raises(SpecError):
        integral_sliding_mode((-40 + 20j, -40 - 20j), -1.0, 500)


def test_required_force_is_eq27_inside():
    v = sp.Symbol("v", real=True)
    F = required_force(v=v)
    ref = S["k_s"] * (S["z_c"] - S["x1"]) + S["c_s"] * (S["dz_c"] - S["x2"]) - S["m_s"] * v
    assert sp.simplify(F - ref) == 0


NUM = {S["m_s"]: 80.0, S["k_s"]: 35000.0, S["c_s"]: 300.0, S["K"]: 12.0, S["z0"]: 0.2,
       S["gap_total"]: 0.4, I_MAX: 5.0, TS: 1e-3}


@pytest.fixture(scope="module")
def sfc_numeric(derivation):
    law = derivation.laws["sfc_derived"]
    args = list(law.inputs)
    g = gaps()
    return dict(
        iu=sp.lambdify(args, law.i_upper.subs(NUM)), il=sp.lambdify(args, law.i_lower.subs(NUM)),
        F=sp.lambdify(args, law.force.subs(NUM)), v=sp.lambdify(args, law.v.subs(NUM)),
        du=sp.lambdify(args, g["upper"].subs(NUM)), dd=sp.lambdify(args, g["lower"].subs(NUM)))


@settings(max_examples=80, deadline=None)
@given(st.floats(-0.02, 0.02), st.floats(-0.3, 0.3), st.floats(-0.02, 0.02), st.floats(-0.3, 0.3))
def test_currents_produce_the_required_force(sfc_numeric, x1, x2, zc, dzc):
    n = sfc_numeric
    args = (x1, x2, zc, dzc, 0.0)
    iu, il, F = n["iu"](*args), n["il"](*args), n["F"](*args)
    assert iu >= 0 and il >= 0 and iu * il == 0               # one magnet at a time
    Fnet = 12.0 * il ** 2 / n["dd"](*args) ** 2 - 12.0 * iu ** 2 / n["du"](*args) ** 2
    if max(iu, il) < 5.0:
        assert Fnet == pytest.approx(F, rel=1e-9, abs=1e-9)
        # The seat then accelerates exactly as v demands (Eq. 24).
        acc = (35000 * (zc - x1) + 300 * (dzc - x2) - Fnet) / 80.0
        assert acc == pytest.approx(n["v"](*args), rel=1e-9, abs=1e-9)
    else:
        assert max(iu, il) == 5.0 and abs(Fnet) <= abs(F) + 1e-9
    if F > 0:
        assert iu == 0
    elif F < 0:
        assert il == 0


def test_magnet_switching_and_saturation(sfc_numeric):
    n = sfc_numeric
    # Seat above target: pull down with the lower magnet; below: the upper one.
    assert n["il"](0.01, 0, 0, 0, 0) > 0 and n["iu"](0.01, 0, 0, 0, 0) == 0
    assert n["iu"](-0.01, 0, 0, 0, 0) > 0 and n["il"](-0.01, 0, 0, 0, 0) == 0
    # Zero force: no current anywhere.
    assert n["iu"](0, 0, 0, 0, 0) == 0 and n["il"](0, 0, 0, 0, 0) == 0
    assert n["il"](0.3, 0, 0, 0, 0) == 5.0          # saturated


def test_ismc_integral_update(derivation):
    law = derivation.laws["ismc"]
    assert sp.simplify(law.xi_next - (XI + TS * (S["x1"] - S["z_c"] / 2))) == 0
    assert derivation.laws["sfc"].xi_next == XI
    assert derivation.laws["passive"].i_upper == 0


def test_unstable_pair_has_no_damping_ratio():
    with pytest.raises(SpecError, match="stable pair"):
        zeta_wn_from_poles((1, 2))
