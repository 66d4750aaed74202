import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from emseat_sym.symbolic.design import Specs, state_feedback
from emseat_sym.verify import analytic_step_metrics, check_design, ranks


def test_ranks(derivation):
    r = derivation.report
    assert (r.controllability_rank, r.observability_rank, r.order) == (2, 2, 2)
    assert ranks(np.zeros((2, 2)), np.array([[0], [1]]), np.array([[0, 1]])) == (1, 1)


def test_derived_design_meets_the_specs(derivation):
    d = derivation.report.design("derived")
    assert d.gains_agree and d.meets_specs
    assert d.step.overshoot == pytest.approx(0.02838, abs=1e-4)
    assert d.step.peak_time == pytest.approx(0.11874, abs=1e-4)


def test_paper_gains_miss_the_peak_time(derivation):
    d = derivation.report.design("paper")
    assert d.gains_agree
    assert d.meets_overshoot and not d.meets_peak_time and not d.meets_specs
    assert d.step.peak_time == pytest.approx(math.pi / 17.5, rel=1e-4)
    assert d.step.overshoot == pytest.approx(0.004582, rel=1e-3)


def test_ismc_loop_poles_and_metrics(derivation):
    im = derivation.report.ismc
    poles = sorted(im.closed_loop_poles, key=lambda p: (p.real, p.imag))
    assert poles[0] == pytest.approx(-500.0)
    assert sorted([poles[1], poles[2]], key=lambda p: p.imag) == \
        [pytest.approx(-40 - 20j), pytest.approx(-40 + 20j)]
    assert im.step.peak_time == pytest.approx(math.pi / 20, rel=1e-4)
    assert not im.meets_peak_time and im.meets_overshoot


@settings(max_examples=15, deadline=None)
@given(st.floats(0.2, 0.95), st.floats(2.0, 150.0))
def test_step_info_agrees_with_the_analytic_formulas(zeta, wn):
    d = state_feedback(round(zeta, 3), round(wn, 1))
    chk = check_design(d, Specs(0.5, 10.0))
    os_a, tp_a = analytic_step_metrics(round(zeta, 3), round(wn, 1))
    assert chk.step.overshoot == pytest.approx(os_a, rel=1e-4, abs=1e-7)
    assert chk.step.peak_time == pytest.approx(tp_a, abs=2 * chk.step.grid_step)
    assert chk.gains_agree


def test_overdamped_design_has_no_peak():
    chk = check_design(state_feedback(1.2, 20), Specs(0.03, 0.15))
    assert chk.step.overshoot == pytest.approx(0.0, abs=1e-9)
    assert math.isinf(chk.step.peak_time_analytic) and not chk.meets_peak_time


def test_repeated_poles_use_acker():
    chk = check_design(state_feedback(1.0, 20), Specs(0.03, 0.15))
    assert chk.gains_agree and chk.place_k == chk.acker_k
    assert chk.k == pytest.approx((400.0, 40.0))


def test_static_error_is_judged():
    """Spec (3), e_p = 0, needs L = k1 (Eq. 33): a wrong prefilter must fail."""
    from emseat_sym.symbolic.design import state_feedback_from_gains
    good = check_design(state_feedback_from_gains(1600, 60, 1600), Specs(0.03, 0.15))
    bad = check_design(state_feedback_from_gains(1600, 60, 800), Specs(0.03, 0.15))
    assert good.meets_specs and good.step.static_gain == pytest.approx(1.0, abs=1e-12)
    assert bad.step.static_gain == pytest.approx(0.5, abs=1e-12)
    assert bad.meets_overshoot and bad.meets_peak_time and not bad.meets_static_error
    assert not bad.meets_specs


def test_ismc_without_proportional_reaching_term():
    """λ = 0 puts the reaching-law pole at the origin; it is not excited by y_d."""
    from emseat_sym.symbolic.design import integral_sliding_mode
    from emseat_sym.verify import check_ismc
    chk = check_ismc(integral_sliding_mode((-40 + 20j, -40 - 20j), 1e-4, 0.0), Specs(0.03, 0.15))
    assert min(abs(p) for p in chk.closed_loop_poles) == pytest.approx(0.0, abs=1e-9)
    assert chk.step.static_gain == pytest.approx(1.0, abs=1e-9) and chk.meets_static_error
    assert chk.step.peak_time == pytest.approx(math.pi / 20, rel=1e-4)


# --------------------------------------------------------------------------- whole range
@settings(max_examples=40, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(zeta=st.floats(0.05, 20.0), wn=st.floats(0.5, 500.0))
def test_step_metrics_are_defined_for_every_damping(zeta, wn):
    chk = check_design(state_feedback(zeta, wn), Specs(0.03, 0.15))
    os_a, tp_a = analytic_step_metrics(zeta, wn)
    assert chk.step.overshoot == pytest.approx(os_a, abs=2e-3)
    if os_a > 1e-6:
        # a visible peak sits where Eq. 28 puts it
        assert chk.step.peak_time == pytest.approx(tp_a, rel=2e-3)
    elif chk.step.overshoot > 0:
        assert math.isfinite(chk.step.peak_time)
    else:
        # no overshoot, no peak: the end of the grid is not a peak time
        assert chk.step.peak_time == float("inf") and not chk.meets_peak_time
    assert chk.step.static_gain == pytest.approx(1.0, rel=1e-9)


@settings(max_examples=30, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(k1=st.floats(1e-12, 1e6), k2=st.floats(1e-6, 1e6))
def test_printed_gains_never_crash_the_check(k1, k2):
    from emseat_sym.symbolic.design import state_feedback_from_gains
    chk = check_design(state_feedback_from_gains(k1, k2, k1), Specs(0.03, 0.15))
    assert 0.0 <= chk.step.overshoot < 1.0
    assert chk.meets_specs in (True, False)


def test_grid_reaches_the_slowest_mode():
    from emseat_sym.verify import step_horizon
    import control
    slow = control.ss([[0, 1], [-1600, -320]], [[0], [1600]], [[1, 0]], 0)   # ζ = 4
    sigma = min(-p.real for p in control.poles(slow))
    assert step_horizon(slow, 4.0, 40.0) >= 12 / sigma - 1e-12


# --------------------------------------------------------------------------- further designs
def _sorted(poles):
    return sorted((complex(p) for p in poles), key=lambda p: (p.real, p.imag))


def test_integral_feedback_is_verified_at_the_papers_values(derivation):
    """Three poles −30 ± j10√7 and −150; the integral cancels a constant disturbance."""
    from emseat_sym.runs import LAW_SFC_INTEGRAL
    chk = derivation.report.further_check(LAW_SFC_INTEGRAL)
    assert (chk.order, chk.controllability_rank, chk.observability_rank) == (3, 3, 3)
    want = [-150, -30 - 10j * math.sqrt(7), -30 + 10j * math.sqrt(7)]
    assert np.max(np.abs(np.array(_sorted(chk.closed_loop_poles)) - want)) < 1e-9 * 150
    assert chk.poles_agree and chk.gains_agree
    assert chk.k == (240000.0, 10600.0, 210.0)
    assert chk.place_k == pytest.approx(chk.k, rel=1e-9)
    # the exact response's peak: y'(t) = 0 solved at 30 digits
    assert chk.step.overshoot_analytic == pytest.approx(0.0270820469101, rel=1e-9)
    assert chk.step.peak_time_analytic == pytest.approx(0.126943152236, rel=1e-9)
    assert chk.step.overshoot == pytest.approx(chk.step.overshoot_analytic, rel=1e-6)
    assert chk.step.peak_time == pytest.approx(chk.step.peak_time_analytic,
                                               abs=chk.step.grid_step)
    assert chk.step.static_gain == pytest.approx(1.0, abs=1e-12) and chk.meets_specs
    assert chk.details["disturbance_static_gain"] == 0.0          # exactly, from the exact transfer


def test_boundary_layer_is_verified_inside_its_layer(derivation):
    """The sliding pair −40 ± 20j and the layer's reaching pole −(λ + ε/φ) = −2λ."""
    from emseat_sym.runs import LAW_ISMC_BOUNDARY
    chk = derivation.report.further_check(LAW_ISMC_BOUNDARY)
    want = [-1000, -40 - 20j, -40 + 20j]
    assert np.max(np.abs(np.array(_sorted(chk.closed_loop_poles)) - want)) < 1e-9 * 1000
    assert chk.k == (2000.0, 80.0) and chk.gains_agree and chk.poles_agree
    # on the surface the loop is ωn² = c0 = 2000, 2ζωn = c1 = 80: Eq. 28 holds exactly
    os_a, tp_a = analytic_step_metrics(80 / (2 * math.sqrt(2000)), math.sqrt(2000))
    assert chk.step.overshoot_analytic == pytest.approx(os_a, rel=1e-12)
    assert chk.step.peak_time_analytic == pytest.approx(math.pi / 20, rel=1e-12) == tp_a
    assert chk.step.peak_time == pytest.approx(math.pi / 20, abs=chk.step.grid_step)
    assert chk.meets_overshoot and chk.meets_static_error
    assert not chk.meets_peak_time and not chk.meets_specs       # 0.157 s > 0.15 s
    d = chk.details
    assert d["disturbance_bound"] == pytest.approx(800 / 80) and d["epsilon"] == 15.0
    assert d["epsilon_above_bound"] and d["phi"] == pytest.approx(0.03, rel=1e-12)
    assert d["max_sample_period"] == pytest.approx(1e-3, rel=1e-12)


def test_lowpass_target_is_verified_with_its_tracking_loop(derivation):
    from emseat_sym.runs import LAW_SFC_LOWPASS
    chk = derivation.report.further_check(LAW_SFC_LOWPASS)
    assert chk.poles_agree and chk.gains_agree and chk.meets_specs
    os_a, tp_a = analytic_step_metrics(0.75, 40)
    assert chk.step.overshoot_analytic == pytest.approx(os_a, rel=1e-12)
    assert chk.step.peak_time_analytic == pytest.approx(tp_a, rel=1e-12)
    d = chk.details
    assert d["omega_f"] == pytest.approx(2 * math.pi * 0.4, rel=1e-15)
    assert d["lowpass_fixed_point"] == 1.0 and d["ratio"] == 0.0
    assert d["target_static_gain"] == pytest.approx(1.0, abs=1e-12)
    assert d["target_poles_agree"] and d["target_overshoot_analytic"] == 0.0
    # |T(jω)| of the tracking loop is within 0.1 % of 1 at the corner
    assert d["target_bandwidth_hz"] == pytest.approx(0.4, rel=5e-3)


def test_a_wrong_lowpass_gain_fails_its_static_check(derivation):
    """A low-pass towards ratio · z_c would no longer let the seat follow the body."""
    import dataclasses

    from emseat_sym.runs import LAW_SFC_LOWPASS
    from emseat_sym.symbolic.laws_extra import TARGET_CORNER_HZ
    from emseat_sym.symbolic.symbols import SYM
    from emseat_sym.verify_extra import check_lowpass_target
    law = derivation.laws[LAW_SFC_LOWPASS]
    half = dataclasses.replace(law, xi_next=law.xi_next.subs(SYM["z_c"], SYM["z_c"] / 2))
    chk = check_lowpass_target(half, derivation.linearization, derivation.derived,
                               Specs(0.03, 0.15), "half", TARGET_CORNER_HZ)
    assert chk.details["target_static_gain"] == pytest.approx(0.5, abs=1e-12)
    assert chk.details["lowpass_fixed_point"] == pytest.approx(0.5, abs=1e-15)


def test_exact_step_metrics_match_eq_28_and_see_no_peak_when_overdamped():
    import sympy as sp

    from emseat_sym.verify_extra import exact_step_metrics, exact_transfer
    for zeta, wn in ((0.3, 10.0), (0.75, 40.0), (0.95, 150.0)):
        num, den = exact_transfer(*state_feedback(zeta, wn).closed_loop())
        os_e, tp_e, g0 = exact_step_metrics(num, den, 20 / (zeta * wn))
        os_a, tp_a = analytic_step_metrics(zeta, wn)
        assert (os_e, tp_e) == (pytest.approx(os_a, rel=1e-12), pytest.approx(tp_a, rel=1e-12))
        assert g0 == 1.0
    num, den = exact_transfer(*state_feedback(1.5, 20).closed_loop())
    assert exact_step_metrics(num, den, 5.0)[:2] == (0.0, math.inf)
    s = sp.Symbol("s")
    repeated = exact_step_metrics(sp.Poly(400, s), sp.Poly((s + 20) ** 2, s), 5.0)
    assert math.isnan(repeated[0]) and repeated[2] == 1.0


def test_the_summary_and_the_text_show_the_further_verdicts(derivation):
    from emseat_sym.derivation import derivation_dict, derivation_text
    from emseat_sym.runs import LAW_ISMC_BOUNDARY, LAW_SFC_INTEGRAL, LAW_SFC_LOWPASS
    j = derivation_dict(derivation)
    extra = {e["name"]: e for e in j["extra_designs"]}
    assert list(extra) == [LAW_SFC_INTEGRAL, LAW_ISMC_BOUNDARY, LAW_SFC_LOWPASS]
    assert extra[LAW_ISMC_BOUNDARY]["meets_specs"] is False
    assert extra[LAW_SFC_INTEGRAL]["peak_time_analytic"] == pytest.approx(0.126943152236)
    assert extra[LAW_SFC_LOWPASS]["details"]["target_static_gain"] == pytest.approx(1.0)
    text = derivation_text(derivation, j)
    assert "Further designs" in text
    assert "peak time 0.1571 s (exact 0.1571 s, FAILS)" in text


def test_a_loop_off_its_designed_poles_is_caught_and_repeated_poles_are_not():
    import dataclasses

    from emseat_sym.symbolic import laws_extra as lx
    from emseat_sym.symbolic.symbols import XI, Z
    from emseat_sym.verify_extra import check_integral_feedback
    d = lx.integral_state_feedback(0.75, 40)
    # k2 one part in 10⁶ off: the loop's poles move by about 1e-4 1/s
    off = dataclasses.replace(d, k=(240000, 10600, 210.00021),
                              law=-240000 * XI - 10600 * Z[0] - 210.00021 * Z[1])
    chk = check_integral_feedback(off, Specs(0.03, 0.15), "off")
    assert not chk.poles_agree and not chk.gains_agree
    # ζ = 1: a double pole, whose eigenvalues are found only to √ε
    chk = check_integral_feedback(lx.integral_state_feedback(1.0, 20), Specs(0.03, 0.15), "z1")
    assert chk.poles_agree and chk.gains_agree and chk.place_k == chk.acker_k
    assert math.isnan(chk.step.overshoot_analytic) and not chk.meets_peak_time


@pytest.mark.parametrize("num, den, t_end", [
    ([1600.0], [1.0, 60.0, 1600.0], 0.5), ([2000.0], [1.0, 80.0, 2000.0], 0.6),
    ([240000.0], [1.0, 210.0, 10600.0, 240000.0], 1.0), ([5.0, 1.0], [1.0, 2.0, 10.0], 20.0)])
def test_the_block_wise_step_response_is_python_controls(num, den, t_end):
    import control

    from emseat_sym.verify import STEP_POINTS, step_response
    sys = control.tf(num, den)
    t = np.linspace(0.0, t_end, STEP_POINTS)
    _, y = control.step_response(sys, t)
    ours = step_response(sys, t)
    assert np.max(np.abs(ours - y)) <= 1e-11 * np.max(np.abs(y))
    a = control.step_info(sys, T=t)
    b = control.step_info(ours, T=t, yfinal=sys.dcgain())
    assert a["PeakTime"] == b["PeakTime"] and a["RiseTime"] == b["RiseTime"]
    assert b["Overshoot"] == pytest.approx(a["Overshoot"], rel=1e-8, abs=1e-10)
