"""What the tunings compute once per search gives the numbers computed afresh, bit for
bit: the H2 law's Kalman filter shared across weights (control/h2_synthesis.estimator,
study/h2.py), and the skyhook search's frequency grid and repeated points
(study/skyhook.py)."""

from __future__ import annotations

from dataclasses import fields, replace

import numpy as np
import pytest

from emseat_sym.control import h2_synthesis as syn
from emseat_sym.control.laws import h2 as law
from emseat_sym.errors import ParameterError
from emseat_sym.params import Params
from emseat_sym.study import skyhook as sky
from emseat_sym.study.h2 import loop_at

P = Params().with_overrides({"m_s": 84.0})


def _same(a, b):
    for f in fields(a):
        x, y = getattr(a, f.name), getattr(b, f.name)
        if isinstance(x, np.ndarray):
            assert x.shape == y.shape and np.array_equal(x, y), f.name
        else:
            assert x == y, f.name


@pytest.mark.parametrize("change", [{"travel": 3.0e3}, {"force": 1e-5},
                                    {"force_hf": 1e-6, "force_hf_hz": 20.0}])
def test_a_shared_filter_gives_the_fresh_synthesis_bit_for_bit(change):
    est = syn.estimator(P, law.WEIGHTS)
    w = replace(law.WEIGHTS, **change)
    _same(syn.synthesize(P, w, est), syn.synthesize(P, w))


def test_the_tuning_loop_with_a_shared_filter_is_the_fresh_one():
    est = syn.estimator(P, law.WEIGHTS)
    for w in (10.0, 1e3, 1e5):
        assert loop_at(P, w, est) == loop_at(P, w)


@pytest.mark.parametrize("change", [{"velocity_noise": 2e-4}, {"leak_hz": 0.2}])
def test_a_filter_of_other_noise_values_is_refused(change):
    est = syn.estimator(P, law.WEIGHTS)
    with pytest.raises(ParameterError, match="estimated"):
        syn.synthesize(P, replace(law.WEIGHTS, **change), est)


def test_a_filter_of_another_sample_time_is_refused():
    est = syn.estimator(P, law.WEIGHTS)
    with pytest.raises(ParameterError, match="estimated"):
        syn.synthesize(P.with_overrides({"dt": 5e-4}), law.WEIGHTS, est)


def test_the_skyhook_grid_made_once_gives_a_fresh_models_numbers():
    model = sky.spectral_model(P)
    points = [(1.0, 0.5, 0.2), (2.2, 2.0, 1.0), (0.6, 0.0, 0.0)]
    first = [model.skyhook_measures(*q) for q in points]
    again = [model.skyhook_measures(*q) for q in points]
    fresh = [sky.spectral_model(P).skyhook_measures(*q) for q in points]
    assert first == again == fresh
    assert model.passive() == sky.spectral_model(P).passive()


def test_the_skyhook_optimum_is_a_fresh_evaluation_of_its_point():
    t = sky._tune(P)
    model = sky.spectral_model(P)
    assert model.skyhook(t.soft_hz, t.zeta_sky, t.zeta_rel) == (t.a_w, t.travel_rms)
    # the stroke is held to the conventional seat's
    assert t.travel_rms <= t.conventional_travel_rms * (1 + 1e-9)
    # every call of the search counts, a point asked for twice as well
    assert t.evaluations > len(sky._GRID[0]) * len(sky._GRID[1]) * len(sky._GRID[2])
