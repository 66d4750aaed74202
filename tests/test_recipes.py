"""Compiled objects found by what they are built from (toolchain.recipes, build_simulator)."""

from __future__ import annotations

import contextlib
import json

import casadi as ca
import numpy as np
import pytest

from emseat_sym.toolchain import recipes
from emseat_sym.toolchain.compiler import DEFAULT_CFLAGS
from emseat_sym.toolchain.objects import CompilerWarning
from emseat_sym.toolchain.recipes import INDEX_DIR, Recipe, build_recipes

needs_cc = pytest.mark.needs_cc


class Maker:
    """Builds ``x -> a x + sin(x)`` and counts how often it was asked to."""

    def __init__(self, a: float, name: str = "scaled"):
        self.a, self.name, self.calls = a, name, 0

    def __call__(self):
        self.calls += 1
        x = ca.SX.sym("x")
        return ca.Function(self.name, [x], [self.a * x + ca.sin(x)])


def _entries(cache):
    return sorted((cache / INDEX_DIR).glob("*.json"))


@needs_cc
def test_a_known_recipe_is_loaded_without_being_built(tmp_path):
    cache = tmp_path / "c"
    make = Maker(3.0)
    first, = build_recipes([Recipe({"a": 3.0}, make)], cache_dir=cache)
    assert make.calls == 1 and first.engine == "c"
    again, = build_recipes([Recipe({"a": 3.0}, make)], cache_dir=cache)
    assert make.calls == 1
    assert (again.so_path, again.source_sha256, again.engine) == (
        first.so_path, first.source_sha256, "c")
    assert again.function.name() == "scaled"
    assert float(again(0.7)) == float(first(0.7)) == 3.0 * 0.7 + np.sin(0.7)
    assert len(_entries(cache)) == 1


@needs_cc
def test_other_parts_or_flags_are_another_recipe(tmp_path):
    cache = tmp_path / "c"
    make3, make4 = Maker(3.0), Maker(4.0)
    a, b = build_recipes([Recipe({"a": 3.0}, make3), Recipe({"a": 4.0}, make4)],
                         cache_dir=cache)
    assert (make3.calls, make4.calls) == (1, 1)
    assert float(a(1.0)) != float(b(1.0))
    make3.calls = 0
    build_recipes([Recipe({"a": 3.0}, make3)], cache_dir=cache,
                  flags=("-O2", "-fPIC", "-shared", "-ffp-contract=off"))
    assert make3.calls == 1
    assert len(_entries(cache)) == 3
    keys = {recipes.recipe_key({"a": 3.0}, f, ["/usr/bin/cc"], "cc 1") for f in (["-O3"], ["-O2"])}
    keys |= {recipes.recipe_key({"a": 3.0}, ["-O3"], ["/usr/bin/cc"], "cc 2")}
    assert len(keys) == 3


def test_unknown_parts_are_always_built(tmp_path):
    make = Maker(2.0)
    for _ in range(2):
        built, = build_recipes([Recipe(None, make)], cache_dir=tmp_path / "c")
        assert float(built(1.0)) == 2.0 + np.sin(1.0)
    assert make.calls == 2
    assert not _entries(tmp_path / "c")


@needs_cc
@pytest.mark.parametrize("damage", ["entry_garbage", "entry_fields", "entry_path",
                                    "object_gone", "object_corrupt"])
def test_a_damaged_entry_or_object_is_rebuilt(tmp_path, damage):
    cache = tmp_path / "c"
    make = Maker(5.0)
    first, = build_recipes([Recipe({"a": 5.0}, make)], cache_dir=cache)
    entry, = _entries(cache)
    if damage == "entry_garbage":
        entry.write_text("{not json")
    elif damage == "entry_fields":
        entry.write_text(json.dumps({"function": 1}))
    elif damage == "entry_path":
        data = json.loads(entry.read_text())
        entry.write_text(json.dumps({**data, "object": f"../{data['object']}"}))
    elif damage == "object_gone":
        first.so_path.unlink()
    else:  # a new file in its place: the loaded one stays mapped, as in another process
        cut = first.so_path.with_suffix(".cut")
        cut.write_bytes(first.so_path.read_bytes()[:100])
        cut.replace(first.so_path)
    with (pytest.warns(CompilerWarning, match="does not match its recorded SHA-256")
          if damage == "object_corrupt" else contextlib.nullcontext()):
        again, = build_recipes([Recipe({"a": 5.0}, make)], cache_dir=cache)
    assert make.calls == 2
    assert float(again(0.3)) == 5.0 * 0.3 + np.sin(0.3)
    assert again.source_sha256 == first.source_sha256
    data = json.loads(entry.read_text())  # recorded again, whole
    assert data["object"] == again.so_path.name and data["function"] == "scaled"
    third, = build_recipes([Recipe({"a": 5.0}, make)], cache_dir=cache)
    assert make.calls == 2 and third.so_path == again.so_path


def test_without_a_compiler_every_recipe_runs_on_the_vm(tmp_path, monkeypatch):
    import warnings

    from emseat_sym.toolchain import build
    monkeypatch.setattr(recipes, "find_compiler", lambda: None)
    monkeypatch.setattr(build, "find_compiler", lambda: None)
    make = Maker(1.5)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", CompilerWarning)
        built, = build_recipes([Recipe({"a": 1.5}, make)], cache_dir=tmp_path / "c")
    assert built.engine == "casadi_vm" and built.so_path is None and make.calls == 1
    assert float(built(2.0)) == 3.0 + np.sin(2.0)
    assert not _entries(tmp_path / "c")


@needs_cc
def test_a_simulator_loaded_by_recipe_equals_one_built(tmp_path, derivation, monkeypatch):
    """The second simulator builds no closed loop and gives the same bits; a changed
    step, chunk or unrolling is not taken for a known loop."""
    from emseat_sym.params import Params
    from emseat_sym.study import simulate
    from emseat_sym.study.road import road_from_params

    p = Params().with_overrides({"t_end": 2.0})
    cache = tmp_path / "c"
    runs = ("sfc_derived", "ismc")
    first = simulate.build_simulator(p, derivation=derivation, runs=runs, cache_dir=cache)
    built_loops = []
    from emseat_sym.backends import closed_loop as loops
    real = loops.closed_loop
    monkeypatch.setattr(loops, "closed_loop",
                        lambda *a, **k: built_loops.append(a) or real(*a, **k))
    second = simulate.build_simulator(p, derivation=derivation, runs=runs, cache_dir=cache)
    assert built_loops == []
    assert second.builds == first.builds
    road = road_from_params(p)
    for run in runs:
        a = first.simulate(run, road.zr, np.zeros(p.n_steps))
        b = second.simulate(run, road.zr, np.zeros(p.n_steps))
        np.testing.assert_array_equal(a.y, b.y)
    for changed in (dict(base=7), dict(chunk_steps=999), dict(flags=DEFAULT_CFLAGS),
                    dict(params=p.with_overrides({"dt": 5e-4}))):
        built_loops.clear()
        kw = {"params": p, **changed}
        simulate.build_simulator(kw.pop("params"), derivation=derivation, runs=runs[:1],
                                 cache_dir=cache, **kw)
        assert len(built_loops) == 1, changed


def test_the_derivation_key_follows_what_the_laws_depend_on(derivation):
    from emseat_sym.derivation import derivation_key
    from emseat_sym.params import Params
    assert isinstance(derivation.key, str) and len(derivation.key) == 64
    assert derivation_key(Params()) == derivation.key
    assert derivation_key(Params().with_overrides({"seed": 3, "K": 10.0, "t_end": 10.0,
                                                   "i_max": 8.0})) == derivation.key
    # the H2 / LQG design reads the car, the road's spectrum and the sample time
    for changed in ({"d_amp": 700.0}, {"m_s": 70.0}, {"zeta": 0.8}, {"wn": 20.0},
                    {"speed_kmh": 90}, {"m_c": 900.0}, {"dt": 5e-4}):
        assert derivation_key(Params().with_overrides(changed)) != derivation.key, changed


@needs_cc
def test_the_study_build_and_the_fastest_build_give_the_same_bits(tmp_path, derivation):
    """Base 10 at -Og (cut for compile time) and base 200 at -O3 (a sweep's): one run."""
    from emseat_sym.backends.loop_io import MAPACCUM_BASE
    from emseat_sym.params import Params
    from emseat_sym.study.road import road_from_params
    from emseat_sym.study.simulate import SIMULATOR_CFLAGS, build_simulator
    p = Params().with_overrides({"t_end": 2.0})
    runs = ("ismc",)
    study = build_simulator(p, derivation=derivation, runs=runs, cache_dir=tmp_path)
    fast = build_simulator(p, derivation=derivation, runs=runs, cache_dir=tmp_path,
                           base=MAPACCUM_BASE, flags=DEFAULT_CFLAGS)
    assert SIMULATOR_CFLAGS != DEFAULT_CFLAGS and study.builds != fast.builds
    road = road_from_params(p)
    d = np.linspace(0.0, 300.0, p.n_steps)
    np.testing.assert_array_equal(study.simulate("ismc", road.zr, d).y,
                                  fast.simulate("ismc", road.zr, d).y)


@needs_cc
def test_a_parameter_that_moves_only_gains_builds_no_loop(tmp_path, derivation,
                                                          monkeypatch):
    """The ideal sources' loops are each law's form, its gains inputs of the run: m_s
    moves the boundary layer's switching gain and the H2 law's 377 gains, and finds both
    loops; each run agrees with the loop that holds its values to rounding."""
    from emseat_sym.backends import closed_loop as loops
    from emseat_sym.backends.loop_io import param_vector
    from emseat_sym.params import Params
    from emseat_sym.study import simulate
    from emseat_sym.study.road import road_from_params
    from emseat_sym.toolchain.build import build_function
    p = Params().with_overrides({"t_end": 2.0})
    cache = tmp_path / "c"
    runs = ("ismc_boundary", "h2_lqg")
    simulate.build_simulator(p, derivation=derivation, runs=runs, cache_dir=cache)
    built_loops = []
    real = loops.closed_loop
    monkeypatch.setattr(loops, "closed_loop",
                        lambda *a, **k: built_loops.append(a) or real(*a, **k))
    q = p.with_overrides({"m_s": 70.0})
    sim = simulate.build_simulator(q, runs=runs, cache_dir=cache)
    assert built_loops == []
    d, road = sim.derivation, road_from_params(q)
    w = np.vstack([road.zr, np.zeros(q.n_steps)])
    ran = {}
    for run in runs:
        assert len(d.law_form(run).names) >= 6
        got = ran[run] = sim.simulate(run, road.zr, np.zeros(q.n_steps)).y
        baked = build_function(real(d.laws[run], q.sim.dt).run(q.n_steps)).array_call()
        _, want = baked(sim.initial_state(run), w, param_vector(q), param_vector(q))
        want = np.asarray(want)
        scale = np.max(np.abs(want), axis=1, keepdims=True)
        assert np.max(np.abs(got - want) / scale) < 1e-9, run
    # the nominal design's gains in the same loop give another run (the H2 law's; the
    # boundary layer's ε and φ = ε/λ cancel while s stays inside the layer, as here)
    other = simulate.build_simulator(p, derivation=derivation, runs=("h2_lqg",),
                                     cache_dir=cache)
    assert not np.allclose(other.simulate("h2_lqg", road.zr, np.zeros(q.n_steps), at=q).y,
                           ran["h2_lqg"], rtol=1e-6)
    assert built_loops == []


@needs_cc
def test_what_runs_does_not_depend_on_what_the_cache_kept(tmp_path, monkeypatch):
    """A derivation whose structure or forms the cache lost derives them again: a loop
    built afresh is the law's form again and runs the same numbers, to the bit."""
    from emseat_sym.params import Params
    from emseat_sym.study import simulate
    from emseat_sym.study.road import road_from_params
    monkeypatch.setenv("EMSEAT_CACHE_DIR", str(tmp_path))
    p = Params().with_overrides({"t_end": 1.0})
    run, road = "ismc_boundary", road_from_params(p)
    d = np.zeros(p.n_steps)
    first = simulate.build_simulator(p, runs=(run,)).simulate(run, road.zr, d).y
    for kind in ("derivation_structure", "derivation_law_forms"):
        lost = list((tmp_path / kind).glob("*.pickle"))
        assert lost
        for f in lost:
            f.unlink()
        sim = simulate.build_simulator(p, runs=(run,), cache_dir=tmp_path / f"new_{kind}")
        assert sim.runs[run].function.n_in() == 5, kind      # x0, W, p, pc and the gains
        np.testing.assert_array_equal(sim.simulate(run, road.zr, d).y, first)
