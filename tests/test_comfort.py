"""Comfort and handling measures (evaluation/comfort.py)."""

import numpy as np
import pytest

from emseat_sym.backends.plant_outputs import PLANT_STATES, plant_outputs
from emseat_sym.errors import ParameterError
from emseat_sym.evaluation.comfort import (HGCZ_AW8, HGCZ_VDV, comfort_measures,
                                           health_zone, seat_factor_pct)
from emseat_sym.params import Params
from emseat_sym.runs import REFERENCE_RUN, ideal_runs
from emseat_sym.study.road import road_from_params
from emseat_sym.study.simulate import build_simulator


def controlled_runs():
    """The controlled runs of the ideal current sources (the study's plant here)."""
    return tuple(r for r in ideal_runs() if r.controlled)


def wk_independent(f):
    """|Wk| from the ISO 2631-1 section definitions, written out in Laplace form.

    H_h = s²/(s² + ω1 s/Q1 + ω1²), H_l = ω2²/(s² + ω2 s/Q2 + ω2²),
    H_t = (1 + s/ω3)/(1 + s/(Q4 ω4) + s²/ω4²),
    H_s = (1 + s/(Q5 ω5) + s²/ω5²) ω5²/ω6² ... as (s² + ω5 s/Q5 + ω5²)/(s² + ω6 s/Q6 + ω6²)

    scaled by (ω6/ω5)² · (ω5/ω6)² = 1 — i.e. unity gain at high frequency.
    """
    w = lambda hz: 2 * np.pi * hz  # noqa: E731
    s = 2j * np.pi * np.asarray(f, dtype=float)
    q = 1 / np.sqrt(2)
    hh = s ** 2 / (s ** 2 + w(0.4) * s / q + w(0.4) ** 2)
    hl = w(100.0) ** 2 / (s ** 2 + w(100.0) * s / q + w(100.0) ** 2)
    ht = (1 + s / w(12.5)) / (1 + s / (0.63 * w(12.5)) + (s / w(12.5)) ** 2)
    hs = (s ** 2 + w(2.37) * s / 0.91 + w(2.37) ** 2) / (s ** 2 + w(3.35) * s / 0.91
                                                        + w(3.35) ** 2)
    return np.abs(hh * hl * ht * hs)


def weighted_rms_fft(a, fs):
    """RMS of the Wk-weighted signal by weighting the one-sided spectrum (Parseval)."""
    a = np.asarray(a, float) - np.mean(a)
    X = np.fft.rfft(a)
    f = np.fft.rfftfreq(a.size, 1 / fs)
    W = np.zeros_like(f)
    W[1:] = wk_independent(f[1:])
    P = np.abs(X * W) ** 2
    P[1:-1] *= 2
    return np.sqrt(np.sum(P)) / a.size


@pytest.fixture(scope="module")
def runs():
    p = Params()
    names = (REFERENCE_RUN,) + tuple(r.name for r in controlled_runs())
    sim = build_simulator(p, runs=names)
    road = road_from_params(p)
    out = {}
    for n in names:
        r = sim.simulate(n, road.zr, np.zeros(p.n_steps))
        st = np.vstack([r[k] for k in PLANT_STATES])
        o = plant_outputs(p, st, r["i_upper"], r["i_lower"], road.zr, 0.0)
        out[n] = (r, o, road)
    return p, out


def test_independent_wk_reproduces_the_standard_table():
    # Spot values of ISO 2631-1 Table 3 (|Wk| x 1000 at nominal band centres).
    for f, v in ((1.0, 482.0), (5.0, 1039.0), (8.0, 1036.0), (20.0, 636.0)):
        assert wk_independent(f) * 1000 == pytest.approx(v, rel=0.005)


def test_passive_seat_factor_by_an_independent_wk(runs):
    p, out = runs
    r, o, _ = out[REFERENCE_RUN]
    fs = 1 / p.sim.dt
    sf = seat_factor_pct(r["acc"], o["acc_c"], fs)
    sf_fft = 100 * weighted_rms_fft(r["acc"], fs) / weighted_rms_fft(o["acc_c"], fs)
    assert sf == pytest.approx(sf_fft, rel=0.03)
    # Measured: 97.1 % (time-domain Wk filter); the FFT weighting agrees within 3 %.
    assert 90.0 < sf < 105.0


def test_controlled_seats_isolate(runs):
    p, out = runs
    fs = 1 / p.sim.dt
    for run in controlled_runs():
        r, o, _ = out[run.name]
        assert seat_factor_pct(r["acc"], o["acc_c"], fs) < 100.0


def test_comfort_measures_of_the_passive_seat(runs):
    p, out = runs
    r, o, road = out[REFERENCE_RUN]
    m = comfort_measures(r["acc"], o["acc_c"], r["z_s"], r["z_c"], r["z_t"], road.zr, p)
    assert m.seat_factor_pct == pytest.approx(100 * m.a_w_seat / m.a_w_floor)
    assert m.static_wheel_load == pytest.approx(455 * 9.81)
    assert m.tire_load_rms == pytest.approx(np.std(p.vehicle.k_t * (road.zr - r["z_t"])),
                                            rel=0.02)
    assert not m.lift_off and m.tire_load_min > -m.static_wheel_load
    assert m.travel_free == pytest.approx(0.2 - 1e-3)
    assert 0 < m.travel_used_pct < 100
    assert m.vdv_day == pytest.approx(m.vdv * (8 * 3600 / 30.0) ** 0.25)
    assert m.a_w8 == pytest.approx(m.a_w_seat)
    assert m.method in ("rms", "rms+mtvv+vdv")
    assert (m.method == "rms") == (m.mtvv_ratio <= 1.5 and m.vdv_ratio <= 1.75)
    d = m.to_dict()
    assert d["seat_factor_pct"] == m.seat_factor_pct


def test_health_zone_edges():
    assert health_zone(0.3, HGCZ_AW8) == "below"
    assert health_zone(0.6, HGCZ_AW8) == "caution"
    assert health_zone(1.0, HGCZ_AW8) == "above"
    assert health_zone(17.0, HGCZ_VDV) == "caution"


def test_bad_input_is_refused(runs):
    p, out = runs
    r, o, road = out[REFERENCE_RUN]
    with pytest.raises(ParameterError):
        comfort_measures(r["acc"], o["acc_c"][:-1], r["z_s"], r["z_c"], r["z_t"], road.zr, p)
    with pytest.raises(ParameterError):
        comfort_measures(r["acc"], o["acc_c"], r["z_s"], r["z_c"], r["z_t"], road.zr, p,
                         exposure_h=0.0)
