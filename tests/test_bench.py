"""The benchmark's behaviour on a tiny scenario: shape, agreement, validation, CLI.

Nothing here asserts a timing; the figures belong to ``emseat bench`` on a quiet machine.
"""

import contextlib
import io
import json
import math
import subprocess
import sys

import numpy as np
import pytest

from emseat_sym.bench import runner as bench
from emseat_sym.bench import (AGREEMENT_TOL, BATCH_OUTPUTS, ENGINES, FIXED_STEP_ENGINES,
                              bench_text, parse_engines, run_bench, summary_function)
from emseat_sym.cli import main
from emseat_sym.backends.closed_loop import closed_loop
from emseat_sym.backends.loop_io import PARAM_NAMES, initial_state, output_row, param_vector
from emseat_sym.toolchain.arraycall import ArrayCall
from emseat_sym.errors import CodegenError, ParameterError
from emseat_sym.params import Params
from emseat_sym.runs import BENCH_RUN
from emseat_sym.backends.lanes import DEFAULT_WIDTH
from emseat_sym.bench import lanes_bench, process_bench
from emseat_sym.bench.goals import GOALS, SECTIONS, evaluate_goals, parse_sections
from emseat_sym.cache import CACHE_ENV_VAR

needs_cc = pytest.mark.needs_cc
TINY = Params().with_overrides({"t_end": 0.2})


@pytest.fixture(scope="module")
def result():
    return run_bench(TINY, repeat=1, batch=4, sections="engines,batch")


@needs_cc
def test_result_has_the_issue_shape(result):
    assert set(result) >= {"engines", "batch", "machine"}
    assert list(result["engines"]) == list(ENGINES)
    for name, e in result["engines"].items():
        assert {"median_s", "ratio_to_c", "max_dev"} <= set(e), name
        assert e["median_s"] > 0 and e["ratio_to_c"] > 0
    assert result["engines"]["c"]["ratio_to_c"] == 1.0
    assert result["engines"]["c"]["max_dev"] == 0.0
    b = result["batch"]
    assert {"runs", "seconds", "runs_per_s", "threads"} <= set(b)
    assert b["runs"] == 4 and b["threads"] >= 1 and b["runs_per_s"] > 0
    assert {"cpu", "cores", "python", "casadi", "numpy", "compiler_version", "cflags",
            "cse"} <= set(result["machine"])
    assert result["scenario"]["n_steps"] == 200
    json.loads(json.dumps(result, allow_nan=False))  # strict JSON: no NaN or inf


@needs_cc
def test_fixed_step_engines_agree_with_c(result):
    for name in FIXED_STEP_ENGINES:
        e = result["engines"][name]
        assert e["max_dev"] is not None and e["max_dev"] <= AGREEMENT_TOL, name
        assert e["agrees"] is True
    adaptive = result["engines"]["scipy_rk45"]
    assert adaptive["agrees"] is None and adaptive["max_dev"] < 1e-3


@needs_cc
def test_batch_runs_are_the_single_runs_reduced(result):
    b = result["batch"]
    assert b["returns"] == list(BATCH_OUTPUTS)
    assert b["check_max_dev"] <= 1e-12
    assert b["contacts"] == 0 and 0 < b["min_gap_m"] < TINY.magnet.gap_total
    assert 0 < b["acc_rms_m_s2"]["min"] < b["acc_rms_m_s2"]["max"]  # masses differ


@needs_cc
def test_summary_function_matches_the_full_trace(derivation):
    """Every statistic of the fold equals the one computed from the 10×N trace."""
    n = 300
    cl = closed_loop(derivation.laws[BENCH_RUN], TINY.sim.dt)
    rng = np.random.default_rng(5)
    zr = np.cumsum(rng.normal(0.0, 2e-4, n))
    p = param_vector(TINY)
    p[PARAM_NAMES.index("m_s")] = 100.0
    stats = np.array(summary_function(cl, n)(zr[None, :], p)).ravel()
    _, Y = ArrayCall(cl.run(n))(initial_state(), np.vstack([zr, np.zeros(n)]), p, p)
    # Eq. 10-11 written out here, independently of the package's formula.
    d_up = TINY.magnet.z0 + Y[output_row("z_c")] - Y[output_row("z_s")]
    rms = lambda row: math.sqrt(np.mean(Y[output_row(row)] ** 2))  # noqa: E731
    expected = [rms("acc"), np.min(np.minimum(d_up, TINY.magnet.gap_total - d_up)),
                rms("i_upper"), rms("i_lower")]
    np.testing.assert_allclose(stats, expected, rtol=1e-12, atol=1e-15)


@needs_cc
def test_text_names_every_engine_and_target(result):
    text = bench_text(result)
    for name in ENGINES:
        assert name in text
    assert "runs/s" in text and "target" in text


def test_engine_selection():
    assert parse_engines(None) == tuple(ENGINES)
    assert parse_engines("numpy_rk4,casadi_vm") == ("c", "casadi_vm", "numpy_rk4")
    assert parse_engines(["c"]) == ("c",)


@pytest.mark.parametrize("kwargs, match", [
    ({"engines": "c,nope"}, r"'nope' is not allowed; choose from c, c_ctypes"),
    ({"engines": " , "}, "names no engine"),
    ({"repeat": 0}, "repeat = 0 is out of range"),
    ({"batch": 0}, "batch = 0 is out of range"),
    ({"repeat": 2.5}, "repeat = 2.5 is not an integer"),
    ({"batch": True}, "batch = True is not an integer"),
    ({"sections": "engines,nope"}, r"section 'nope' is not allowed; choose from import, "),
    ({"sections": ","}, "names no section"),
])
def test_bad_arguments_raise_before_any_work(kwargs, match, monkeypatch):
    monkeypatch.setattr(bench, "derive", lambda *a: pytest.fail("derived before checking"))
    with pytest.raises(ParameterError, match=match):
        run_bench(TINY, **kwargs)


@needs_cc
def test_cli_prints_valid_json():
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        status = main(["bench", "--set", "t_end=0.2", "--repeat", "1", "--batch", "4",
                       "--sections", "engines,batch", "--json", "--allow-implausible"])
    assert status == 0
    data = json.loads(out.getvalue())
    assert set(data["engines"]) == set(ENGINES)
    assert data["batch"]["runs"] == 4
    assert {"scenario", "engines", "batch", "targets", "machine", "goals"} <= set(data)
    assert not {"lanes", "derive", "study", "import"} & set(data)  # not selected


def test_cli_unknown_engine_is_one_line_and_exit_2():
    proc = subprocess.run([sys.executable, "-m", "emseat_sym.cli", "bench", "--engines", "nope"],
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 2
    assert proc.stdout == ""
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "nope" in lines[0] and "python_control" in lines[0]


# --------------------------------------------------------------------------- ArrayCall
def _mapped_affine():
    import casadi
    x, p = casadi.SX.sym("x", 2), casadi.SX.sym("p", 3)
    f = casadi.Function("affine", [x, p], [p[0] * x + p[1:], casadi.sum1(x) * p[2]])
    return f.map(5)


def test_array_call_matches_a_dm_call():
    F = _mapped_affine()
    call = ArrayCall(F)
    X = np.arange(10.0).reshape(2, 5)
    for p in ([2.0, 1.0, -1.0], np.array([[3.0], [0.5], [2.0]]), np.arange(15.0).reshape(3, 5)):
        got = call(X, p)
        want = [np.array(o) for o in F(X, np.asarray(p))]
        for g, w in zip(got, want):
            assert g.shape == w.shape
            np.testing.assert_array_equal(g, w)


def test_array_call_rewrites_a_repeated_column_only_when_it_changes():
    F = _mapped_affine()
    call = ArrayCall(F)
    X = np.ones((2, 5))
    first = call(X, [1.0, 0.0, 0.0])[0]
    second = call(X, [2.0, 0.0, 0.0])[0]          # changed vector: must be written
    np.testing.assert_array_equal(second, 2 * first)
    call.inputs[1][0, 2] = 7.0                      # direct write: the cache is dropped
    np.testing.assert_array_equal(call(X, [2.0, 0.0, 0.0])[0], second)
    assert not np.signbit(call(X, [1.0, 0.0, 0.0])[1]).any()
    negative_zero = call(X, [1.0, 0.0, -0.0])[1]    # equal values, other bits: written
    assert np.signbit(negative_zero).all()


def test_array_call_outputs_are_fresh_unless_asked():
    call = ArrayCall(_mapped_affine())
    a = call(np.ones((2, 5)), [1.0, 0.0, 0.0])[0]
    b = call(np.ones((2, 5)), [3.0, 0.0, 0.0])[0]
    assert a[0, 0] == 1.0 and b[0, 0] == 3.0
    view = call(np.ones((2, 5)), [4.0, 0.0, 0.0], copy=False)[0]
    assert view is call.outputs[0]


def test_array_call_rejects_bad_shapes_and_sparse_functions():
    import casadi
    call = ArrayCall(_mapped_affine())
    with pytest.raises(ParameterError, match=r"input 'i1' of .* is 3x5; got an array of "
                                             r"shape \(4,\)"):
        call(np.ones((2, 5)), np.ones(4))
    with pytest.raises(ParameterError, match="takes 2 inputs, got 1"):
        call(np.ones((2, 5)))
    x = casadi.SX.sym("x", 2)
    with pytest.raises(CodegenError, match="dense"):
        ArrayCall(casadi.Function("diag", [x], [casadi.diag(x)]))


# --------------------------------------------------------------------------- registry
def test_every_engine_is_one_registry_entry():
    for name, engine in ENGINES.items():
        assert engine.name == name and engine.description and callable(engine.prepare)
    assert FIXED_STEP_ENGINES == {n for n, e in ENGINES.items() if e.fixed_step}
    assert "scipy_rk45" not in FIXED_STEP_ENGINES


@needs_cc
def test_bench_asks_the_compiler_version_only_through_the_toolchain(monkeypatch):
    """The machine record takes the compiler from tool_versions, asked once per process."""
    from emseat_sym.bench import machine
    from emseat_sym.toolchain import compiler, tool_versions
    first = machine.machine_info()
    monkeypatch.setattr(compiler.subprocess, "run",
                        lambda *a, **k: pytest.fail(f"subprocess run again: {a}"))
    again = machine.machine_info()
    assert again["compiler_version"] == first["compiler_version"] is not None
    assert again["compiler"] == tool_versions()["compiler"]


# --------------------------------------------------------------------------- sections
@pytest.fixture(scope="module")
def lanes_result():
    return run_bench(TINY, repeat=1, batch=4, sections="batch,lanes", quick=True)


@needs_cc
def test_selected_sections_and_only_those(lanes_result):
    r = lanes_result
    assert r["sections"] == ["batch", "lanes"] and r["quick"] is True
    assert {"lanes", "batch", "targets", "goals", "machine", "run_time"} <= set(r)
    assert not {"engines", "derive", "study", "import"} & set(r)
    assert r["scenario"]["is_default"] is False
    lanes = r["lanes"]
    assert {"single", "threaded_map", "lanes", "ratios", "default", "operations",
            "latency_floor"} <= set(lanes)
    assert [e["width"] for e in lanes["lanes"]] == [DEFAULT_WIDTH]  # quick: default only
    assert lanes["operations"]["arithmetic"] > 100 and lanes["latency_floor"]["chain_cycles"] > 0
    assert r["machine"]["loadavg_after"] is None or len(r["machine"]["loadavg_after"]) == 3
    assert r["run_time"]["wall_s"] > 0 and r["run_time"]["cpu_s"] >= 0
    json.loads(json.dumps(r, allow_nan=False))
    text = bench_text(r)
    assert "lane_c_W4" in text and "goals" in text and "threaded map" in text


@needs_cc
def test_lane_ratios_are_computed_from_the_same_result(lanes_result):
    lanes = lanes_result["lanes"]
    tmap = lanes["threaded_map"]
    for e in lanes["lanes"]:
        q = lanes["ratios"][f"{e['engine']}_W{e['width']}"]
        assert q["over_threaded_map"] == pytest.approx(e["runs_per_s"] / tmap["runs_per_s"],
                                                       rel=1e-12)
        assert e["runs_per_s"] == pytest.approx(e["runs"] / e["median_s"], rel=1e-12)
    d = lanes["default"]
    assert d["width"] == DEFAULT_WIDTH
    assert d["over_threaded_map"] == lanes["ratios"][f"lane_c_W{DEFAULT_WIDTH}"]["over_threaded_map"]
    floor = lanes["latency_floor"]
    if floor["floor_s"]:
        assert lanes["ratios"]["single_over_floor"] == pytest.approx(
            lanes["single"]["min_s"] / floor["floor_s"], rel=1e-12)
    # The goals read the same numbers (not judged: this is not the default scenario).
    g = lanes_result["goals"]["lanes_over_threaded_map"]
    assert g["value"] == d["over_threaded_map"] and g["met"] is None


@needs_cc
def test_lane_runs_agree_with_the_threaded_map(lanes_result, derivation):
    for e in lanes_result["lanes"]["lanes"]:
        assert e["max_dev_acc_rms"] <= 1e-12
    cl = closed_loop(derivation.laws[BENCH_RUN], TINY.sim.dt)
    tmap = lanes_bench.time_threaded_map(cl, TINY, runs=6, repeat=1)
    lane = lanes_bench.time_lanes(cl, TINY, width=4, runs=6, repeat=1)
    assert tmap["acc_rms"].shape == lane["acc_rms"].shape == (6,)
    assert np.ptp(tmap["acc_rms"]) > 0  # six different scenarios
    np.testing.assert_allclose(lane["acc_rms"], tmap["acc_rms"], rtol=0, atol=1e-12)


def _fake_runner(times):
    """A stand-in for a child process: the next wall time from ``times``, its env kept."""
    seen, it = [], iter(times)

    def run(args, env):
        seen.append((list(args), dict(env)))
        wall = next(it)
        return {"wall_s": wall, "cpu_s": wall / 2, "returncode": 0, "stdout": f"{wall / 10}\n"}
    return run, seen


def test_derive_section_ratio_and_cache_folders():
    run, seen = _fake_runner([3.0, 5.0, 4.0, 0.5, 0.7, 0.6])
    r = process_bench.derive_section(3, runner=run)
    assert r["uncached"]["median_s"] == 4.0 and r["cached"]["median_s"] == 0.6
    assert r["uncached"]["cpu_median_s"] == 2.0 and r["cached"]["n"] == 3
    assert r["speedup"] == pytest.approx(4.0 / 0.6, rel=1e-12)
    folders = [env[CACHE_ENV_VAR] for _, env in seen]
    assert len(set(folders[:3])) == 3                      # every uncached run starts empty
    assert set(folders[3:]) == {folders[2]}                # cached runs reuse a filled one
    assert all(args[-1] == "derive" for args, _ in seen)


def test_derive_changed_section_changes_a_new_value_each_run_on_one_cache():
    from emseat_sym.bench.derive_bench import changed_section
    run, seen = _fake_runner([9.0, 1.0, 1.2, 0.8, 3.0, 3.5, 2.5])
    r = changed_section(3, runner=run)
    assert r["first"]["n"] == 1 and r["plant"]["median_s"] == 1.0
    assert r["design"]["median_s"] == 3.0 and r["plant"]["cpu_median_s"] == 0.5
    assert len({env[CACHE_ENV_VAR] for _, env in seen}) == 1
    sets = [args[args.index("--set") + 1] for args, _ in seen[1:]]
    assert len(set(sets)) == 6 and all(s.split("=")[0] in ("m_s", "zeta") for s in sets)
    assert "m_s=80" not in sets and "zeta=0.75" not in sets      # never the defaults
    goal = evaluate_goals({"derive": {"changed": r}})["derive_changed_s"]
    assert goal["met"] is True and goal["value"] == 1.0 and goal["target"] == 1.0
    text = bench_text({"derive": {"uncached": r["first"], "cached": r["plant"],
                                  "speedup": 1.0, "changed": r},
                       "machine": {"cpu": "x", "cores": 2}})
    assert "emseat derive, then a new m_s" in text and "emseat derive, then a new zeta" in text
    r["plant"]["median_s"] = 1.01
    assert evaluate_goals({"derive": {"changed": r}})["derive_changed_s"]["met"] is False


def test_study_section_ratio_and_cache_folders():
    # cold, cold, then warm and warm without the figure cache alternating
    run, seen = _fake_runner([12.0, 14.0, 3.0, 6.0, 2.0, 5.0, 2.5, 4.0])
    r = process_bench.study_section(cold=2, warm=3, runner=run)
    assert r["cold"]["median_s"] == 13.0 and r["warm"]["median_s"] == 2.5
    assert r["warm_no_figure_cache"]["median_s"] == 5.0 and r["warm_no_figure_cache"]["n"] == 3
    assert r["speedup"] == pytest.approx(13.0 / 2.5, rel=1e-12)
    assert r["figure_cache_speedup"] == pytest.approx(5.0 / 2.5, rel=1e-12)
    folders = [env[CACHE_ENV_VAR] for _, env in seen]
    assert folders[0] != folders[1] and set(folders[2:]) == {folders[1]}
    assert all("reproduce" in args and "--out" in args for args, _ in seen)
    figure_cache = [env.get(process_bench.FIGURE_CACHE_ENV_VAR) for _, env in seen]
    assert figure_cache == [None, None, None, "0", None, "0", None, "0"]


def test_whatif_section_ratios_options_and_cache_folder():
    # the untimed study, then (again, changed parameter, new seed) twice
    run, seen = _fake_runner([20.0, 2.0, 4.0, 3.0, 1.0, 5.0, 2.0])
    r = process_bench.whatif_section(2, runner=run)
    assert r["repeat"]["median_s"] == 1.5 and r["parameter"]["median_s"] == 4.5
    assert r["seed"]["median_s"] == 2.5 and r["seed"]["cpu_median_s"] == 1.25
    assert r["parameter_over_repeat"] == pytest.approx(3.0, rel=1e-12)
    assert r["seed_over_repeat"] == pytest.approx(2.5 / 1.5, rel=1e-12)
    assert r["changes"] == {"parameter": [["--set", "m_s=76"], ["--set", "m_s=77"]],
                            "seed": [["--seed", "5"], ["--seed", "6"]]}
    assert len({env[CACHE_ENV_VAR] for _, env in seen}) == 1     # one cache throughout
    base = seen[0][0]
    assert "reproduce" in base and "--out" in base and "--quiet" in base
    assert [args[len(base):] for args, _ in seen] == [
        [], [], ["--set", "m_s=76"], ["--seed", "5"], [], ["--set", "m_s=77"],
        ["--seed", "6"]]


def test_retune_section_sweeps_new_points_then_again_on_one_cache():
    # the untimed retuned sweep, then (new points, again) twice
    run, seen = _fake_runner([60.0, 4.0, 2.0, 6.0, 2.0])
    r = process_bench.retune_section(2, runner=run)
    assert r["new_points"]["median_s"] == 5.0 and r["repeat"]["median_s"] == 2.0
    assert r["new_over_repeat"] == pytest.approx(2.5, rel=1e-12) and r["points"] == 2
    assert r["grids"] == ["m_s=71,73", "m_s=71.5,73.5"]
    assert len({env[CACHE_ENV_VAR] for _, env in seen}) == 1     # one cache throughout
    grids = [args[args.index("--grid") + 1] for args, _ in seen]
    assert grids == ["m_s=80", "m_s=71,73", "m_s=71,73", "m_s=71.5,73.5", "m_s=71.5,73.5"]
    outs = [args[args.index("--out") + 1] for args, _ in seen]
    assert len(set(outs)) == len(outs)
    assert all({"sweep", "--retune", "--no-plots", "--quiet"} <= set(args)
               for args, _ in seen)


def test_cold_section_pairs_each_fresh_cache_with_its_repeat():
    run, seen = _fake_runner([20.0, 2.0, 30.0, 3.0])
    r = process_bench.cold_section(2, runner=run)
    assert r["fresh"]["median_s"] == 25.0 and r["repeat"]["median_s"] == 2.5
    assert r["fresh"]["n"] == r["repeat"]["n"] == 2
    assert r["fresh_over_repeat"] == pytest.approx(10.0, rel=1e-12)
    folders = [env[CACHE_ENV_VAR] for _, env in seen]
    assert folders[0] == folders[1] != folders[2] == folders[3]
    assert seen[0][0] == seen[1][0] != seen[2][0]


def test_codegen_section_times_codegens_after_one_derive_and_judges_their_cpu():
    run, seen = _fake_runner([4.0, 20.0, 36.0])
    r = process_bench.codegen_section(2, runner=run)
    assert [args[2:3] for args, _ in seen] == [["derive"], ["codegen"], ["codegen"]]
    outs = [args[args.index("--out") + 1] for args, _ in seen[1:]]
    assert len(set(outs)) == 2                     # each codegen into a new folder
    assert len({env[CACHE_ENV_VAR] for _, env in seen}) == 1
    assert r["codegen"]["n"] == 2 and r["codegen"]["cpu_median_s"] == 14.0
    res = {"sections": ["codegen"], "quick": False, "codegen": r,
           "machine": {"cpu": "x", "cores": 2, "compiler_version": "cc"}}
    g = evaluate_goals(res)["codegen_cpu_s"]
    assert g["met"] is True and g["value"] == 14.0 and g["target"] == 15.0
    res["codegen"]["codegen"]["cpu_median_s"] = 16.0
    res["goals"] = evaluate_goals(res)
    assert res["goals"]["codegen_cpu_s"]["met"] is False
    assert "emseat codegen after a derive" in bench_text(res)


def test_whatif_and_cold_goals_and_text():
    s = {"median_s": 2.0, "min_s": 1.0, "max_s": 3.0, "cpu_median_s": 1.5, "n": 2}
    r = {"sections": ["whatif", "cold"], "quick": False,
         "whatif": {"repeat": s, "parameter": {**s, "median_s": 3.5}, "seed": s,
                    "parameter_over_repeat": 1.75, "seed_over_repeat": 1.0},
         "cold": {"fresh": {**s, "median_s": 8.0}, "repeat": s, "fresh_over_repeat": 4.0},
         "machine": {"cpu": "x", "cores": 2, "compiler_version": "cc"}}
    g = evaluate_goals(r)
    assert {k: g[k]["met"] for k in ("whatif_parameter_s", "whatif_seed_s",
                                     "cold_fresh_s")} == {
        "whatif_parameter_s": False, "whatif_seed_s": True, "cold_fresh_s": True}
    assert g["whatif_parameter_s"]["met_cpu"] is True and g["cold_fresh_s"]["target"] == 8.0
    r["goals"] = g
    text = bench_text(r)
    for word in ("emseat reproduce after a study, again", "one parameter changed",
                 "/ again x 1.75", "a new road seed", "emseat reproduce, fresh cache",
                 "fresh / again x 4.00"):
        assert word in text, word


def test_whatif_and_cold_sections_in_real_child_processes():
    """Both sections run real ``emseat reproduce`` children (on a 2 s road with one figure,
    to stay short) and report positive times and ratios."""
    def short(args, env):
        return process_bench.time_command(
            [*args, "--set", "t_end=2", "--figures", "fig10_road"], env)
    w = process_bench.whatif_section(1, runner=short)
    for row in ("repeat", "parameter", "seed"):
        assert w[row]["n"] == 1 and w[row]["median_s"] > 0 and w[row]["cpu_median_s"] > 0
    assert w["parameter_over_repeat"] > 0 and w["seed_over_repeat"] > 0
    c = process_bench.cold_section(1, runner=short)
    assert c["fresh"]["n"] == c["repeat"]["n"] == 1 and c["fresh_over_repeat"] > 0


def test_import_section_reads_the_childs_own_timing():
    run, _ = _fake_runner([1.0, 0.1, 2.0, 0.1, 3.0, 0.1])
    r = process_bench.import_section(3, runner=run)
    assert r["median_s"] == pytest.approx(0.2) and r["n"] == 3
    assert r["process"]["median_s"] == 2.0 and r["bare_interpreter"]["median_s"] == 0.1


def _synthetic(warm, cold, cached, imp, over, rate, default=True):
    return {"study": {"warm": {"median_s": warm}, "cold": {"median_s": cold}},
            "derive": {"cached": {"median_s": cached}}, "import": {"median_s": imp},
            "lanes": {"default": {"over_threaded_map": over, "runs_per_s": rate}},
            "scenario": {"is_default": default}}


def test_goals_on_synthetic_numbers():
    # no sweep, whatif, cold or codegen section here, nor a changed derive (its own test)
    sweep_goals = {"sweep_efficiency", "sweep_dask_vs_local", "sweep_runs_per_s",
                   "whatif_parameter_s", "whatif_seed_s", "cold_fresh_s", "derive_changed_s",
                   "codegen_cpu_s"}
    met = evaluate_goals(_synthetic(2.5, 7.0, 0.8, 0.3, 3.0, 2500.0))  # on the line: met
    assert set(met) == set(GOALS) and all(g["met"] is True for k, g in met.items()
                                          if k not in sweep_goals)
    missed = evaluate_goals(_synthetic(2.51, 7.5, 0.81, 0.31, 2.99, 2499.0))
    assert all(g["met"] is False for k, g in missed.items() if k not in sweep_goals)
    mixed = evaluate_goals(_synthetic(1.0, 9.0, 0.2, 1.0, 5.0, 100.0))
    assert {k: g["met"] for k, g in mixed.items() if k not in sweep_goals} == {
        "study_warm_s": True, "study_cold_s": False, "derive_cached_s": True,
        "import_s": False, "lanes_over_threaded_map": True, "lanes_runs_per_s": False}
    assert mixed["study_cold_s"]["value"] == 9.0 and mixed["study_cold_s"]["target"] == 7.0
    other = evaluate_goals(_synthetic(1.0, 1.0, 0.1, 0.1, 5.0, 9e3, default=False))
    assert other["lanes_runs_per_s"]["met"] is None and other["study_warm_s"]["met"] is True
    assert all(g["met"] is None and g["value"] is None for g in evaluate_goals({}).values())
    # The CPU-time form of a goal is judged on its own number against the same target.
    loaded = {"study": {"warm": {"median_s": 9.0, "cpu_median_s": 2.0}},
              "lanes": {"default": {"runs_per_s": 700.0, "runs_per_s_idle_cores": 4000.0}}}
    g = evaluate_goals(loaded)
    assert (g["study_warm_s"]["met"], g["study_warm_s"]["met_cpu"]) == (False, True)
    assert g["study_warm_s"]["cpu_value"] == 2.0
    assert (g["lanes_runs_per_s"]["met"], g["lanes_runs_per_s"]["met_cpu"]) == (False, True)
    assert g["import_s"]["cpu_value"] is None and g["import_s"]["met_cpu"] is None


def test_goals_scaled_by_the_machine_speed():
    from emseat_sym.bench.goals import GOAL_MACHINE_C_RUN_S, machine_speed
    speed = machine_speed(2 * sum(GOAL_MACHINE_C_RUN_S) / 2, "probe")  # half as fast
    assert speed["slowdown"] == pytest.approx(2.0, rel=1e-12) and speed["source"] == "probe"
    r = _synthetic(4.0, 12.0, 1.2, 0.5, 2.0, 2000.0)
    r["study"]["warm"]["cpu_median_s"] = 6.0
    g = evaluate_goals({**r, "machine_speed": speed})
    assert g["study_warm_s"]["scaled_value"] == pytest.approx(2.0)       # seconds / 2
    assert g["study_warm_s"]["scaled_cpu_value"] == pytest.approx(3.0)
    assert (g["study_warm_s"]["met"], g["study_warm_s"]["met_scaled"]) == (False, True)
    assert g["study_warm_s"]["met_scaled_cpu"] is False
    assert g["lanes_runs_per_s"]["scaled_value"] == pytest.approx(4000.0)  # rate x 2
    assert (g["lanes_runs_per_s"]["met"], g["lanes_runs_per_s"]["met_scaled"]) == (False, True)
    # a ratio of two numbers measured here is not scaled
    assert g["lanes_over_threaded_map"]["scaled_value"] is None
    assert g["lanes_over_threaded_map"]["met_scaled"] is None
    # raw verdicts are those without a speed
    plain = evaluate_goals(r)
    assert {k: v["met"] for k, v in g.items()} == {k: v["met"] for k, v in plain.items()}
    assert all(v["scaled_value"] is None for v in plain.values())
    text = bench_text({"goals": g, "machine_speed": speed,
                       "machine": {"cpu": "x", "cores": 2, "compiler_version": "cc"}})
    assert "machine speed: the compiled 30 s run takes 5.10 ms here (a probe of it)" in text
    assert "2.4-2.7 ms where the goals were written: x 2.00 slower" in text
    assert "scaled 2.00 s: met" in text and "MISSED" in text


def test_machine_speed_comes_from_the_engines_or_a_probe(monkeypatch):
    calls = []
    monkeypatch.setattr(bench, "probe_c_run", lambda: calls.append(1) or 5.1e-3)
    engines = {"engines": {"c": {"median_s": 3e-3, "min_s": 2.55e-3}},
               "scenario": {"is_default": True}}
    speed = bench._machine_speed(engines, False)
    assert speed["source"] == "engines" and speed["slowdown"] == pytest.approx(1.0)
    assert not calls
    # nothing judged (a tiny scenario's lanes, engines only): no probe
    tiny = {"engines": {"c": {"median_s": 1e-4, "min_s": 1e-4}},
            "scenario": {"is_default": False},
            "lanes": {"default": {"over_threaded_map": 3.0, "runs_per_s": 1.0}}}
    assert bench._machine_speed(tiny, False) is None and not calls
    probed = bench._machine_speed({"derive": {"cached": {"median_s": 0.5}}}, False)
    assert probed["source"] == "probe" and probed["slowdown"] == pytest.approx(2.0)
    assert calls == [1]


def test_sweep_goals_read_the_sweep_section():
    g = evaluate_goals({"sweep": {"local_efficiency": 0.9, "dask_vs_local": 0.5}})
    assert g["sweep_efficiency"]["met"] is True and g["sweep_dask_vs_local"]["met"] is False
    assert evaluate_goals({})["sweep_efficiency"]["met"] is None
    g = evaluate_goals({"sweep": {"dask_vs_local": 0.6, "dask_vs_local_cpu": 0.95}})
    assert g["sweep_dask_vs_local"]["met_cpu"] is True    # a loaded machine, not the code


def test_section_selection():
    # whole studies after a change and on a fresh cache; codegen; the 10,000-run sweep;
    # float on the host and in QEMU
    opt_in = ("whatif", "cold", "retune", "codegen", "sweep", "mcu")
    assert parse_sections(None) == tuple(n for n in SECTIONS if n not in opt_in)
    assert parse_sections("sweep,engines") == ("engines", "sweep")
    assert parse_sections("mcu,import") == ("import", "mcu")
    assert parse_sections("lanes,import") == ("import", "lanes")
    assert parse_sections(["study", " derive "]) == ("derive", "study")
    assert parse_sections("cold,whatif,study") == ("study", "whatif", "cold")
    assert parse_sections("engines,codegen,cold") == ("cold", "codegen", "engines")


def test_cli_unknown_section_is_one_line_and_exit_2():
    proc = subprocess.run([sys.executable, "-m", "emseat_sym.cli", "bench", "--sections",
                           "engines,nope"], capture_output=True, text=True, timeout=600)
    assert proc.returncode == 2 and proc.stdout == ""
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "'nope'" in lines[0] and "lanes" in lines[0]


def test_text_of_the_process_sections_and_goals():
    s = {"median_s": 2.0, "min_s": 1.0, "max_s": 3.0, "cpu_median_s": 1.5, "n": 3}
    r = {"sections": ["import", "derive", "study"], "quick": False,
         "import": {**s, "median_s": 0.01, "process": s, "bare_interpreter": s},
         "derive": {"uncached": s, "cached": s, "speedup": 1.0},
         "study": {"cold": s, "warm": s, "warm_no_figure_cache": s, "speedup": 1.0,
                   "figure_cache_speedup": 1.0},
         "machine": {"cpu": "x", "cores": 2, "loadavg_1_5_15min": [1.0, 1.0, 1.0],
                     "loadavg_after": [2.0, 1.0, 1.0], "compiler_version": "cc"},
         "run_time": {"wall_s": 10.0, "cpu_s": 1.0, "children_cpu_s": 8.0}}
    r["goals"] = evaluate_goals(r)
    text = bench_text(r)
    for word in ("import emseat_sym", "emseat derive, uncached", "emseat derive, cached",
                 "emseat reproduce, cold", "emseat reproduce, warm, no figure cache",
                 "without / with figure cache x 1.00", "MISSED", "met",
                 "not measured", "load 1 before the bench, 2 after", "8.0 s in its child"):
        assert word in text, word


def test_import_section_in_real_child_processes():
    r = process_bench.import_section(1)
    assert 0 < r["median_s"] < r["process"]["median_s"]
    assert r["process"]["cpu_median_s"] > 0


def test_a_failing_child_is_one_error_line():
    from emseat_sym.errors import EmseatError
    with pytest.raises(EmseatError, match=r"exited with 3: boom"):
        process_bench.time_command(["-c", "import sys; print('boom', file=sys.stderr); "
                                          "sys.exit(3)"], env={})


def test_text_of_the_sweep_section_says_what_it_counted():
    sw = {"runs": 10_000, "cores": 2, "local_runs_per_s": 90.0, "local_efficiency": 0.95,
          "dask_vs_local": 0.9, "max_abs_diff": 0.0, "local_worker_cpu_per_run_s": 0.02,
          "dask_worker_cpu_per_run_s": 0.021, "local_cpu_s": 210.0, "dask_cpu_s": 220.0,
          "dask_scheduler_share": 0.02, "dask_vs_local_cpu": 0.95, "dask_startup_s": 8.0,
          "local_start_method": "fork", "single_run_s": 0.0091, "single_run_cpu_s": 0.009,
          "build_seconds": 3.0}
    text = bench_text({"sections": ["sweep"], "quick": False, "sweep": sw,
                       "machine": {"cpu": "x", "cores": 2, "compiler_version": "cc"}})
    for word in ("local 20.0 ms, Dask 21.0 ms", "client and scheduler 2.0 %",
                 "the workers' start (local: fork; Dask: spawned)",
                 "not counted: the cluster's start-up (8.0 s)",
                 "compiling loops the cache did not hold (3.0 s)",
                 "single run here: 9.10 ms (9.00 ms CPU)"):
        assert word in text, word
