"""Tests of the run measures: RMS, ISO 2631-1 Wk weighting, VDV, MTVV, errors, energy."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy import signal

import emseat_sym.evaluation.iso2631 as iso2631
import emseat_sym.evaluation.wk_filter as wk_filter
from emseat_sym.errors import ParameterError
from emseat_sym.evaluation.iso2631 import (ISO_2631_WK_TABLE, mtvv, vdv, weighted, weighted_rms,
                                           wk_magnitude, wk_sos, wk_transfer)
from emseat_sym.evaluation.metrics import (RunMeasures, energy_per_hour, error_stats, mean_power,
                                           measure_run, reduction_pct)
from emseat_sym.evaluation.signals import crest_factor, peak, rms

FS = 1000.0


def _last_digit(value: float) -> float:
    """One unit of the last digit the standard prints (3 significant, at most 0 dp)."""
    return min(1.0, 10.0 ** (math.floor(math.log10(value)) - 2))


def _table_misfit() -> float:
    """Largest |computed x 1000 - table| in units of the table's last printed digit."""
    worst = 0.0
    for f, v in ISO_2631_WK_TABLE.items():
        worst = max(worst, abs(1000.0 * wk_magnitude(f) - v) / _last_digit(v))
    return worst


# --------------------------------------------------------------------------- basics
def test_rms_peak_crest_on_hand_arrays():
    assert rms([1.0, -1.0, 1.0, -1.0]) == 1.0
    assert rms([3.0, 4.0]) == pytest.approx(math.sqrt(12.5))
    assert peak([0.5, -2.0, 1.5]) == 2.0
    assert crest_factor([0.0, 0.0, 0.0, 4.0]) == pytest.approx(2.0)  # 4 / sqrt(4)
    t = np.arange(0, 1, 1e-3)
    assert crest_factor(np.sin(2 * np.pi * 5 * t)) == pytest.approx(math.sqrt(2.0), rel=1e-6)


def test_error_stats_uses_population_variance():
    mean, var = error_stats([1.0, 2.0, 3.0, 4.0], [0.0, 1.0, 1.0, 1.0])
    # e = [1, 1, 2, 3]: mean 1.75, sum of squared deviations 2.75 over N = 4
    assert mean == pytest.approx(1.75)
    assert var == pytest.approx(0.6875)


def test_energy_and_power_on_hand_arrays():
    iu, il = [1.0, 2.0, 3.0, 0.0], [0.0, 0.0, 0.0, 2.0]
    assert mean_power(iu, il, 48.0) == pytest.approx(96.0)        # 48 V x 2 A
    assert energy_per_hour(iu, il, 48.0) == pytest.approx(345_600.0)  # x 3600 s


def test_reduction_pct():
    assert reduction_pct(0.6, 0.8) == pytest.approx(25.0)
    assert reduction_pct(1.0, 1.0) == 0.0
    assert reduction_pct(1.2, 1.0) == pytest.approx(-20.0)


# --------------------------------------------------------------------------- Wk weighting
def test_wk_magnitude_matches_iso_2631_table_to_its_last_digit():
    # rounding alone allows half a unit; the printed table itself deviates from the
    # formula by up to 0.7 units (16 Hz), so allow one unit, 0.1 % to 0.5 % relative
    assert len(ISO_2631_WK_TABLE) == 37
    for f, v in ISO_2631_WK_TABLE.items():
        assert 1000.0 * wk_magnitude(f) == pytest.approx(v, abs=_last_digit(v)), f


def test_wk_magnitude_within_3_percent_over_05_to_80_hz():
    f = np.array([k for k in ISO_2631_WK_TABLE if 0.5 <= k <= 80.0])
    table = np.array([ISO_2631_WK_TABLE[k] for k in f]) / 1000.0
    np.testing.assert_allclose(wk_magnitude(f), table, rtol=0.03)


@pytest.mark.parametrize("name", ["f1", "f2", "f3", "f4", "Q4", "f5", "Q5", "f6", "Q6",
                                  "Q1", "Q2", "K"])
def test_table_check_catches_a_1_percent_parameter_error(monkeypatch, name):
    assert _table_misfit() <= 1.0
    wrong = dict(wk_filter.WK_PARAMETERS)     # the weightings' one definition
    wrong[name] *= 1.01
    monkeypatch.setattr(wk_filter, "WK_PARAMETERS", wrong)
    assert _table_misfit() > 1.0


def test_wk_transfer_shape():
    assert wk_transfer(0.0) == 0.0          # the band-limiting high-pass blocks DC
    h = wk_transfer([1.0, 5.0])
    assert h.dtype == complex and h.shape == (2,)
    assert abs(wk_transfer(5.0)) == pytest.approx(wk_magnitude(5.0))


def test_digital_filter_follows_analog_response_at_1_khz():
    sos = wk_sos(FS)
    assert sos.shape == (4, 6)
    bands = [((0.5, 10.0), 5e-4), ((10.0, 40.0), 5e-3), ((40.0, 80.0), 1.6e-2)]
    for (lo, hi), tol in bands:
        f = np.logspace(math.log10(lo), math.log10(hi), 60)
        _, h = signal.sosfreqz(sos, worN=f, fs=FS)
        np.testing.assert_allclose(np.abs(h), wk_magnitude(f), rtol=tol, err_msg=f"{lo}-{hi}")
    # phase too, where the frequency warping is negligible
    f = np.logspace(math.log10(0.5), 1.0, 40)
    _, h = signal.sosfreqz(sos, worN=f, fs=FS)
    np.testing.assert_allclose(h, wk_transfer(f), rtol=1e-2)


def test_digital_filter_without_prewarping_would_fail_the_80_hz_band():
    # the band tolerances above are tight enough to tell prewarping from none
    rows = []
    for num, den in wk_filter.analog_sections("Wk"):     # corners not prewarped
        b, a = signal.bilinear(num, den, fs=FS)
        b = np.concatenate([np.zeros(3 - b.size), b])
        rows.append(np.concatenate([b / a[0], a / a[0]]))
    _, h = signal.sosfreqz(np.array(rows), worN=[80.0], fs=FS)
    assert abs(abs(h[0]) / wk_magnitude(80.0) - 1.0) > 1.6e-2


@pytest.mark.parametrize("f", [5.0, 16.0])
def test_weighted_rms_of_sine(f):
    amp, T = 2.0, 60.0
    t = np.arange(0.0, T, 1.0 / FS)
    acc = amp * np.sin(2 * np.pi * f * t)
    expected = amp / math.sqrt(2.0) * wk_magnitude(f)
    # the whole record carries the 0.4 Hz high-pass start-up, worth < 0.1 % over 60 s
    assert weighted_rms(acc, FS) == pytest.approx(expected, rel=2e-3)
    # once settled, the causal digital filter gives the analog gain
    assert rms(weighted(acc, FS)[int(10 * FS):]) == pytest.approx(expected, rel=5e-4)


def test_vdv_of_sine_closed_form():
    amp, f, T = 1.5, 4.0, 30.0
    t = np.arange(0.0, T, 1.0 / FS)
    acc = amp * np.sin(2 * np.pi * f * t)
    # integral of sin^4 over whole periods is 3T/8
    assert vdv(acc, FS, weighting=False) == pytest.approx(amp * (3 * T / 8) ** 0.25, rel=1e-9)
    assert vdv(acc, FS) == pytest.approx(amp * wk_magnitude(f) * (3 * T / 8) ** 0.25,
                                         rel=3e-3)


def test_mtvv():
    t = np.arange(0.0, 10.0, 1.0 / FS)
    acc = 3.0 * np.sin(2 * np.pi * 2.0 * t)
    assert mtvv(acc, FS, weighting=False) == pytest.approx(3.0 / math.sqrt(2.0), rel=1e-9)
    # a 0.5 s burst of 4 m/s^2 in a quiet record: 1 s window holds half of it
    burst = np.zeros(5000)
    burst[2000:2500] = 4.0
    assert mtvv(burst, FS, tau=1.0, weighting=False) == pytest.approx(4.0 * math.sqrt(0.5))
    assert mtvv(burst, FS, tau=0.25, weighting=False) == pytest.approx(4.0)
    # weighted MTVV is at least the weighted RMS
    assert mtvv(acc, FS) >= weighted_rms(acc, FS)


# --------------------------------------------------------------------------- a run
def test_measure_run_collects_every_measure():
    t = np.arange(0.0, 20.0, 1e-3)
    acc = 0.8 * np.sin(2 * np.pi * 5.0 * t)
    zs = 0.01 * np.sin(2 * np.pi * 1.0 * t) + 0.002
    yd = 0.01 * np.sin(2 * np.pi * 1.0 * t)
    iu = np.where(t < 10.0, 2.0, 0.0)
    il = np.where(t < 10.0, 0.0, -3.0)
    m = measure_run(acc, zs, yd, iu, il, 1e-3, 48.0, acc_rms_reference=1.0)
    assert isinstance(m, RunMeasures)
    assert m.acc_rms == pytest.approx(0.8 / math.sqrt(2.0), rel=1e-9)
    assert m.acc_reduction_pct == pytest.approx(100.0 * (1.0 - 0.8 / math.sqrt(2.0)))
    assert m.acc_wk_rms == pytest.approx(weighted_rms(acc, FS))
    assert m.vdv == pytest.approx(vdv(acc, FS))
    assert m.err_mean == pytest.approx(0.002)
    assert m.err_var == pytest.approx(0.0, abs=1e-15)
    assert (m.i_upper_max, m.i_lower_max) == (2.0, 3.0)
    assert m.energy_J_per_h == pytest.approx(48.0 * (-0.5) * 3600.0)
    d = m.to_dict()
    assert list(d) == [f.name for f in dataclasses.fields(RunMeasures)]
    assert all(type(v) is float for v in d.values())
    with pytest.raises(dataclasses.FrozenInstanceError):
        m.acc_rms = 0.0
    assert measure_run(acc, zs, yd, iu, il, 1e-3, 48.0).acc_reduction_pct == 0.0


# --------------------------------------------------------------------------- bad input
@pytest.mark.parametrize("fs", [250.0, 200.0, 100.0, 0.0, -1000.0, float("nan"), "1000"])
def test_bad_fs_raises(fs):
    with pytest.raises(ParameterError, match=r"^fs = "):
        wk_sos(fs)
    with pytest.raises(ParameterError, match=r"^fs = "):
        weighted_rms(np.zeros(100), fs)


@pytest.mark.parametrize("call, name", [
    (lambda: rms([]), "x"),
    (lambda: rms(np.zeros((3, 3))), "x"),
    (lambda: peak([1.0, np.nan]), "x"),
    (lambda: crest_factor(np.zeros(5)), "x"),
    (lambda: weighted([[1.0, 2.0]], FS), "acc"),
    (lambda: vdv(np.zeros(10), 0.0, weighting=False), "fs"),
    (lambda: mtvv(np.zeros(10), FS, tau=1.0, weighting=False), "tau"),
    (lambda: mtvv(np.zeros(2000), FS, tau=-1.0), "tau"),
    (lambda: error_stats([1.0, 2.0], [1.0]), "yd"),
    (lambda: energy_per_hour([1.0], [1.0, 2.0], 48.0), "i_lower"),
    (lambda: energy_per_hour([1.0], [1.0], 0.0), "V_bat"),
    (lambda: reduction_pct(1.0, 0.0), "reference"),
    (lambda: reduction_pct(float("inf"), 1.0), "value"),
    (lambda: measure_run(np.zeros(100), np.zeros(100), np.zeros(100), np.zeros(100),
                         np.zeros(100), 0.01, 48.0), "fs"),
    (lambda: measure_run(np.zeros(100), np.zeros(100), np.zeros(100), np.zeros(100),
                         np.zeros(100), 0.0, 48.0), "dt"),
])
def test_bad_input_raises_parameter_error_naming_it(call, name):
    with pytest.raises(ParameterError) as info:
        call()
    msg = str(info.value)
    assert msg.startswith(name + " "), msg
    assert "\n" not in msg


def test_measure_run_adds_mtvv_and_weighted_crest_factor():
    from emseat_sym.evaluation.iso2631 import mtvv, weighted
    from emseat_sym.evaluation.metrics import measure_run
    from emseat_sym.evaluation.signals import crest_factor
    rng = np.random.default_rng(4)
    t = np.arange(0, 20, 1e-3)
    acc = np.sin(2 * np.pi * 4 * t) + 0.3 * rng.standard_normal(t.size)
    acc[12000] += 25.0                                   # one shock
    z = np.zeros_like(t)
    m = measure_run(acc, z, z, z, z, 1e-3, 48.0)
    assert m.mtvv == pytest.approx(mtvv(acc, 1000.0))
    assert m.crest_factor == pytest.approx(crest_factor(weighted(acc, 1000.0)))
    assert m.crest_factor > crest_factor(np.sin(2 * np.pi * 4 * t))
    assert set(m.to_dict()) >= {"mtvv", "crest_factor"}


@pytest.mark.parametrize("a_w, expected", [
    (0.0, ("not uncomfortable",)),
    (0.3, ("not uncomfortable",)),
    (0.315, ("a little uncomfortable",)),
    (0.55, ("a little uncomfortable", "fairly uncomfortable")),
    (0.9, ("fairly uncomfortable", "uncomfortable")),
    (1.3, ("uncomfortable", "very uncomfortable")),
    (2.2, ("very uncomfortable", "extremely uncomfortable")),
    (3.0, ("extremely uncomfortable",)),
])
def test_iso2631_comfort_bands(a_w, expected):
    from emseat_sym.evaluation.iso2631 import comfort_reactions
    assert comfort_reactions(a_w) == expected


def test_comfort_rejects_negative():
    from emseat_sym.evaluation.iso2631 import comfort_reactions
    with pytest.raises(ParameterError, match="a_w"):
        comfort_reactions(-0.1)
