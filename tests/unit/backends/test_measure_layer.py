"""The measures layer against the NumPy measures on the same samples
(backends/measure_layer.py), folded in CasADi's virtual machine."""

from __future__ import annotations

import math

import casadi
import numpy as np
import pytest

from emseat_sym.backends.loop_io import gap_values
from emseat_sym.backends.measure_layer import MeasureLayer, mtvv_blocks, seat_measure_layer
from emseat_sym.errors import ParameterError
from emseat_sym.evaluation.iso2631 import mtvv, vdv, weighted
from emseat_sym.evaluation.metrics import error_stats
from emseat_sym.evaluation.wk_filter import weighting_sos

DT = 1e-3
SIGNALS = ("acc", "z_s", "z_c", "i_upper", "i_lower")
Z0, GAP = 0.2, 0.4


def _fold(layer: MeasureLayer, sig: dict, ratio=0.5, delta_min=1e-3) -> dict:
    """The layer's measures after folding it over the samples of ``sig``."""
    s = casadi.SX.sym("s", len(layer.state_names))
    u = casadi.SX.sym("u", len(SIGNALS))
    par = {"z0": Z0, "gap_total": GAP}
    where = dict(zip(SIGNALS, casadi.vertsplit(u)))
    nxt = layer.update(casadi.vertsplit(s), lambda n: where[n] if n in where else par[n])
    step = casadi.Function("layer", [s, u], [casadi.vertcat(*nxt)])
    n = len(sig["acc"])
    U = np.vstack([sig[k] for k in SIGNALS])
    S = step.mapaccum(n)(layer.initial(ratio, delta_min), U)
    return layer.finish(np.asarray(S)[:, -1], n, DT)


@pytest.fixture(scope="module")
def samples():
    rng = np.random.default_rng(7)
    n = 4000
    t = np.arange(n) * DT
    burst = np.exp(-((t - 2.5) / 0.15) ** 2) * 3.0 * np.sin(2 * np.pi * 4.0 * t)
    return {"acc": rng.normal(size=n) + burst,
            "z_s": 0.01 * np.sin(2 * np.pi * 1.3 * t) + 1e-4 * rng.normal(size=n),
            "z_c": 0.015 * np.sin(2 * np.pi * 1.1 * t),
            "i_upper": np.abs(rng.normal(size=n)), "i_lower": -np.abs(rng.normal(size=n))}


@pytest.fixture(scope="module")
def layer():
    return seat_measure_layer(weighting_sos(1.0 / DT), DT)


def test_sums_peaks_and_dose_equal_the_numpy_measures(layer, samples):
    m = _fold(layer, samples)
    a = samples["acc"]
    aw = weighted(a, 1.0 / DT)
    assert m["acc_rms"][0] == pytest.approx(np.sqrt(np.mean(a ** 2)), rel=1e-13)
    assert m["acc_peak"][0] == np.max(np.abs(a))
    assert m["acc_wk_rms"][0] == pytest.approx(np.sqrt(np.mean(aw ** 2)), rel=1e-12)
    assert m["acc_wk_peak"][0] == pytest.approx(np.max(np.abs(aw)), rel=1e-12)
    assert m["vdv"][0] == pytest.approx(vdv(a, 1.0 / DT), rel=1e-12)
    mean, var = error_stats(samples["z_s"], 0.5 * samples["z_c"])
    assert m["err_mean"][0] == pytest.approx(mean, rel=1e-10)
    assert m["err_var"][0] == pytest.approx(var, rel=1e-10)
    iu, il = samples["i_upper"], samples["i_lower"]
    assert m["i_mean_sum"][0] == pytest.approx(np.mean(iu + il), rel=1e-12)
    assert (m["i_upper_max"][0], m["i_lower_max"][0]) == (np.max(np.abs(iu)),
                                                          np.max(np.abs(il)))
    assert m["i_upper_rms"][0] == pytest.approx(np.sqrt(np.mean(iu ** 2)), rel=1e-13)
    assert m["stroke_max"][0] == np.max(np.abs(samples["z_s"] - samples["z_c"]))
    du, dl = gap_values(samples["z_s"], samples["z_c"], Z0, GAP)
    assert m["min_gap"][0] == pytest.approx(min(du.min(), dl.min()), abs=1e-15)
    assert m["contact_k"][0] == math.inf
    assert m["crest_factor"][0] == pytest.approx(np.max(np.abs(aw)) / np.sqrt(np.mean(aw ** 2)),
                                                 rel=1e-12)


def test_mtvv_is_the_running_rms_at_block_boundaries(layer, samples):
    m = _fold(layer, samples)
    aw = weighted(samples["acc"], 1.0 / DT)
    w, b = layer.window, layer.window // layer.blocks
    c = np.concatenate([[0.0], np.cumsum(aw * aw)])
    ends = np.arange(w, aw.size + 1, b)              # windows ending on a boundary
    at_boundaries = np.sqrt(np.max(c[ends] - c[ends - w]) / w)
    assert m["mtvv"][0] == pytest.approx(at_boundaries, rel=1e-12)
    every_sample = mtvv(aw, 1.0 / DT, weighting=False)
    assert every_sample * (1 - 2e-3) <= m["mtvv"][0] <= every_sample * (1 + 1e-12)


def test_first_contact_sample_and_nan_count_as_contact(layer, samples):
    sig = dict(samples)
    z_s = sig["z_s"].copy()
    z_s[1234:1240] = Z0 - 5e-4                     # upper gap below δ_min = 1 mm
    sig["z_s"] = z_s + sig["z_c"] * 0
    sig["z_c"] = np.zeros_like(z_s)
    assert _fold(layer, sig)["contact_k"][0] == 1234.0
    z_s = samples["z_s"].copy()
    z_s[2000] = np.nan
    assert _fold(layer, dict(samples, z_s=z_s))["contact_k"][0] == 2000.0
    assert _fold(layer, samples, delta_min=0.3)["contact_k"][0] == 0.0


def test_blocks_divide_the_window():
    assert mtvv_blocks(1000) == 100 and mtvv_blocks(2000) == 100
    with pytest.raises(ParameterError, match="no divisor in 20 .. 200"):
        mtvv_blocks(1009)
    with pytest.raises(ParameterError, match="must divide window"):
        MeasureLayer(sos=((1.0, 0.0, 0.0, 1.0, 0.0, 0.0),), window=1000, blocks=30,
                     gaps=lambda read: (1.0, 1.0))
