"""The passive seat with its best damping on the study's road (study/baselines.py)."""

import pytest

from emseat_sym.errors import ParameterError
from emseat_sym.params import Params
from emseat_sym.runs import REFERENCE_RUN
from emseat_sym.study.baselines import damping_ratio, optimal_passive_damping, passive_cost
from emseat_sym.study.simulate import build_simulator


@pytest.fixture(scope="module")
def optimum():
    p = Params()
    sim = build_simulator(p, runs=(REFERENCE_RUN,))
    return sim, optimal_passive_damping(p, sim=sim)


def test_optimum_is_a_minimum(optimum):
    sim, opt = optimum
    j0 = passive_cost(sim, opt.c_s)
    assert j0 == pytest.approx(opt.a_w, rel=1e-12)
    for f in (0.9, 0.97, 1.03, 1.1):
        assert passive_cost(sim, opt.c_s * f) > j0


def test_optimum_beats_the_paper_damper(optimum):
    _, opt = optimum
    assert opt.c_s > opt.c_s_paper
    assert opt.zeta > opt.zeta_paper
    assert opt.a_w < opt.a_w_paper
    assert opt.a_w_reduction_pct == pytest.approx(100 * (1 - opt.a_w / opt.a_w_paper))
    assert opt.zeta_paper == pytest.approx(300 / (2 * (35000 * 80) ** 0.5))


def test_paper_cost_is_the_study_passive_run(optimum):
    sim, opt = optimum
    assert passive_cost(sim, 300.0) == pytest.approx(opt.a_w_paper, rel=1e-12)


def test_bounds_are_checked():
    with pytest.raises(ParameterError):
        optimal_passive_damping(Params(), bounds=(100.0, 50.0))
    assert damping_ratio(Params(), 0.0) == 0.0
