"""How a sweep compiles its single-run loops: as the study does for a few runs of a law
(so an ensemble after a study loads the study's loops), for the fastest run from
STUDY_BUILD_RUNS runs of a law on."""

from __future__ import annotations

import pytest

from emseat_sym.backends.loop_io import MAPACCUM_BASE
from emseat_sym.params import Params
from emseat_sym.study import sweep as sweep_mod
from emseat_sym.study.sweep_grid import STUDY_BUILD_RUNS, sweep_plan
from emseat_sym.toolchain.compiler import DEFAULT_CFLAGS


@pytest.mark.parametrize("seeds, want", [(2, "study"), (STUDY_BUILD_RUNS // 2 - 1, "study"),
                                         (STUDY_BUILD_RUNS // 2, "sweep")])
def test_the_build_follows_the_runs_of_a_law(seeds, want):
    plan = sweep_plan(Params(), {}, seeds=seeds, laws=["sfc"])
    assert len(plan.cases) == 2                       # clean and disturbed: runs per law
    assert plan.n_scenarios * len(plan.cases) == 2 * seeds
    assert plan.build == want


@pytest.mark.parametrize("build, options", [
    ("study", {}), ("sweep", {"base": MAPACCUM_BASE, "flags": DEFAULT_CFLAGS})])
def test_each_build_asks_the_simulator_for_its_loops(monkeypatch, build, options):
    asked = []
    monkeypatch.setattr(sweep_mod, "build_simulator",
                        lambda design, **kw: asked.append(kw) or object())
    sweep_mod.forget_simulators()
    try:
        sweep_mod._simulator(Params(), ("passive", "sfc"), "c", "ideal", build)
        sweep_mod._simulator(Params(), ("passive", "sfc"), "c", "ideal", build)  # kept
    finally:
        sweep_mod.forget_simulators()
    assert len(asked) == 1
    assert {k: v for k, v in asked[0].items() if k in ("base", "flags")} == options
