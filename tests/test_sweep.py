"""Sweeps: grid checks, numbers equal to the single study, files, resume and Dask."""

import math

import numpy as np
import pytest

from emseat_sym.errors import ParameterError
from emseat_sym.params import Params
from emseat_sym.runs import CASES, LAW_ISMC, REFERENCE_RUN, ideal_runs

RUNS = {r.name: r for r in ideal_runs() if not r.plant}   # the runs a sweep simulates
from emseat_sym.study import sweep as sweep_mod
from emseat_sym.study.sweep import sweep
from emseat_sym.study.sweep_dask import dask_client
from emseat_sym.study.sweep_grid import allowed_axes, parse_axis, sweep_plan
from emseat_sym.study.outdir import PARTS_DIR
from emseat_sym.study.sweep_results import MEASURE_UNITS, measure_names

xr = pytest.importorskip("xarray")

CONTROLLED = [r.name for r in RUNS.values() if r.controlled]


# --------------------------------------------------------------------------- grid specs
def test_axis_specs_parse_ranges_lists_and_choices():
    name, values = parse_axis("m_s=55:120:14")
    assert name == "m_s" and len(values) == 14
    assert values[0] == 55.0 and values[-1] == 120.0
    assert np.allclose(np.diff(values), 5.0)
    assert parse_axis("speed_kmh=30,60,90") == ("speed_kmh", (30.0, 60.0, 90.0))
    assert parse_axis("road_class=A,B,C,D,E")[1] == ("A", "B", "C", "D", "E")
    assert parse_axis("vehicle.k_s=28000")[1] == (28000.0,)


@pytest.mark.parametrize("text, match", [
    ("mass=1,2", r"unknown grid axis 'mass'; allowed: m_s, m_c"),
    ("m_s=", "has no values"),
    ("m_s=120:55:3", "reversed range"),
    ("m_s=55:55:3", "empty range"),
    ("m_s=55:120:0", "count 0 is out of range"),
    ("m_s=55:120:x", "count 'x' is not a whole number"),
    ("m_s=55:120", "start:stop:count"),
    ("m_s=60,60", "repeats a value"),
    ("m_s=-5,60", "out of range"),
    ("road_class=Z", "choose one of"),
    ("dt=0.001,0.002", "changes the compiled step"),
    ("t_end=10,20", "changes the compiled run length"),
    ("seed=1,2", "use seeds=N"),
    ("m_s", "must have the form"),
])
def test_bad_axis_specs_name_the_problem(text, match):
    with pytest.raises(ParameterError, match=match) as info:
        parse_axis(text)
    assert "\n" not in str(info.value)


def test_allowed_axes_are_the_parameters_but_step_run_length_and_seed():
    allowed = allowed_axes()
    assert "m_s" in allowed and "road_class" in allowed and "speed_kmh" in allowed
    assert not {"dt", "t_end", "seed"} & set(allowed)


def test_plan_checks_points_seeds_laws_and_design_axes():
    plan = sweep_plan(Params(), ["m_s=70,90", "road_class=B,C"], seeds=3)
    assert plan.shape == (2, 2, 3)
    assert plan.n_runs == 12 * len(RUNS) * len(CASES)
    point, seed = plan.scenario(7)           # C order: m_s, road_class, seed
    assert (point.vehicle.m_s, point.road.road_class, seed) == (90.0, "B", 1)
    with pytest.raises(ParameterError, match="design parameter.*retune"):
        sweep_plan(Params(), {"zeta": "0.6,0.8"})
    assert sweep_plan(Params(), {"zeta": "0.6,0.8"}, retune=True).shape == (2, 1)
    with pytest.raises(ParameterError, match="grid axis z0: z0 = 0.45 m does not fit"):
        sweep_plan(Params(), {"z0": [0.1, 0.45]})
    with pytest.raises(ParameterError, match="grid point z0=0.35, gap_total=0.3: z0 = 0.35"):
        sweep_plan(Params(), {"z0": [0.35], "gap_total": [0.3]})
    with pytest.raises(ParameterError, match="seeds"):
        sweep_plan(Params(), {}, seeds=0)
    with pytest.raises(ParameterError, match="law = 'pid' is not allowed; choose one of passive"):
        sweep_plan(Params(), {}, laws=["pid"])
    with pytest.raises(ParameterError, match="plausible"):
        sweep_plan(Params(), {"m_s": [80.0, 1000.0]})


def test_bad_sweeps_write_nothing(tmp_path):
    out = tmp_path / "never"
    with pytest.raises(ParameterError, match="unreachable within 1 s"):
        sweep(grid={"m_s": "70,90"}, dask="tcp://127.0.0.1:9", dask_timeout=1.0, out=out,
              progress=False)
    with pytest.raises(ParameterError, match="--resume needs --out"):
        sweep(grid={"m_s": "70,90"}, resume=True, progress=False)
    with pytest.raises(ParameterError,
                       match=r"\(400000 runs of 30000 steps, 5 traces each\) needs about"):
        sweep(grid={"m_s": "40:120:400"}, seeds=50, traces=True, out=out, progress=False)
    with pytest.raises(ParameterError, match="local:N"):
        sweep(dask="local:0", out=out, progress=False)
    with pytest.raises(ParameterError, match="workers"):
        sweep(workers=0, out=out, progress=False)
    assert not out.exists()


# --------------------------------------------------------------------------- numbers
def _study_measures(params):
    from emseat_sym.study.results import study_results
    from emseat_sym.study.simulate import run_study
    return study_results(run_study(params))["runs"]


def _cell(ds, **sel):
    return {m: float(ds[m].sel(**sel)) for m in measure_names()}


@pytest.fixture(scope="module")
def retuned():
    # the study's own measures (NumPy over traces); those inside the compiled loop are
    # checked against them in test_sweep_inloop.py
    return sweep(grid={"m_s": "70,80"}, seeds=[0, 1], retune=True, workers=1,
                 progress=False, measures="traces")


def test_retuned_cells_equal_the_single_study(retuned, paper_study):
    from emseat_sym.study.results import study_results
    nominal = study_results(paper_study)["runs"]
    other = _study_measures(Params().with_overrides({"m_s": 70.0, "seed": 1}))
    for expect, sel in ((nominal, {"m_s": 80.0, "seed": 0}),
                        (other, {"m_s": 70.0, "seed": 1})):
        for run in RUNS:
            for case in CASES:
                got = _cell(retuned, law=run, case=case, **sel)
                for m, v in got.items():
                    assert v == pytest.approx(expect[run][case][m], rel=1e-12, abs=1e-15), \
                        (run, case, m)
    assert retuned.attrs["retune"] == 1


def test_retuned_sweep_mat_carries_the_gains_of_every_grid_point(retuned, tmp_path):
    """With retune, sweep.mat's point_gains holds each grid point's design over the grid
    axes; gains stays the nominal one, which is the point at the nominal mass."""
    from scipy.io import loadmat
    from emseat_sym.derivation import derivation_dict, derive
    from emseat_sym.study.matfile import gains_struct
    from emseat_sym.study.sweep_results import write_sweep_files
    masses = [float(v) for v in retuned["m_s"].values]
    points = [Params().with_overrides({"m_s": v}) for v in masses]
    write_sweep_files(retuned, tmp_path, Params(), points=points)
    mat = loadmat(tmp_path / "sweep.mat", squeeze_me=True, struct_as_record=False)
    per, nominal = mat["point_gains"], mat["gains"]
    for k, point in enumerate(points):
        want = gains_struct(derivation_dict(derive(point)))[0]
        assert per.derived.k1[k] == want["derived"]["k1"]
        assert per.ismc.lam[k] == want[LAW_ISMC]["lam"]
        assert np.array_equal(per.derived.poles[k], want["derived"]["poles"])
    at = masses.index(Params().vehicle.m_s)
    assert per.derived.k1[at] == nominal.derived.k1 and per.derived.L[at] == nominal.derived.L
    # each mass its own design: the boundary layer's switching gain scales with m_s
    eps = per.ismc_boundary.epsilon
    assert eps[0] == pytest.approx(eps[1] * 80.0 / 70.0, rel=1e-12) and eps[at] == 15.0
    robust = tmp_path / "robust"
    write_sweep_files(retuned, robust, Params())
    assert "point_gains" not in loadmat(robust / "sweep.mat")


def test_robust_cells_keep_the_nominal_controller(retuned):
    robust = sweep(grid={"m_s": "70,80"}, seeds=[0], workers=1, progress=False,
                   measures="traces")
    case = next(iter(CASES))
    # At the nominal mass the design point and the plant coincide.
    for law in RUNS:
        assert _cell(robust, m_s=80.0, seed=0, law=law, case=case) == \
            _cell(retuned, m_s=80.0, seed=0, law=law, case=case)
    # Off nominal the passive seat is the same plant; a controller that believes the
    # occupant weighs 80 kg differs from one tuned for 70 kg.
    light = {"m_s": 70.0, "seed": 0, "case": case}
    assert _cell(robust, law=REFERENCE_RUN, **light) == \
        _cell(retuned, law=REFERENCE_RUN, **light)
    for law in CONTROLLED:
        a = float(robust["err_var"].sel(law=law, **light))
        b = float(retuned["err_var"].sel(law=law, **light))
        assert a != b and math.isfinite(a)


def test_contact_is_recorded_not_raised():
    ds = sweep(grid={"delta_min": [0.195]}, seeds=[0], laws=[REFERENCE_RUN, CONTROLLED[0]],
               workers=1, progress=False)
    disturbed = [c for c, v in CASES.items() if v.disturbed][0]
    ref = ds.sel(law=REFERENCE_RUN, case=disturbed, delta_min=0.195, seed=0)
    assert int(ref["contact"]) == 1 and float(ref["contact_t"]) > 0
    assert math.isnan(float(ref["acc_rms"]))
    other = ds.sel(law=CONTROLLED[0], case=disturbed, delta_min=0.195, seed=0)
    if int(other["contact"]) == 0:     # without a reference there is no reduction
        assert math.isnan(float(other["acc_reduction_pct"]))
        assert math.isfinite(float(other["acc_rms"]))


# --------------------------------------------------------------------------- files
def test_files_units_provenance_csv_and_figures(tmp_path):
    laws = [REFERENCE_RUN, CONTROLLED[-1]]
    ds = sweep(grid={"m_s": "70,90", "road_class": "B,C"}, seeds=2, laws=laws,
               workers=1, chunk=3, out=tmp_path, progress=False)
    assert ds["acc_wk_rms"].dims == ("m_s", "road_class", "seed", "law", "case")
    back = xr.open_dataset(tmp_path / "sweep.nc", engine="h5netcdf").load()
    xr.testing.assert_identical(back, ds)
    for name in measure_names():
        assert back[name].attrs["units"] == MEASURE_UNITS[name]
    assert back["m_s"].attrs["units"] == "kg"
    for key in ("package_version", "source_sha256", "tool_versions", "noise_convention",
                "nominal_params", "retune"):
        assert key in back.attrs
    assert '"m_s": 80.0' in back.attrs["nominal_params"]
    lines = (tmp_path / "sweep.csv").read_text().splitlines()
    assert len(lines) == 1 + 2 * 2 * 2 * len(laws) * len(CASES)
    header = lines[0].split(",")
    assert header[:6] == ["m_s [kg]", "road_class", "seed", "law", "case", "acc_rms [m/s^2]"]
    assert "contact_t [s]" in header and "stroke_max [m]" in header
    # sweep.mat: every variable over the same axes, the axes, params and gains
    from scipy.io import loadmat
    mat = loadmat(tmp_path / "sweep.mat", squeeze_me=False, struct_as_record=False)
    dims = [str(np.squeeze(c)) for c in mat["dims"].ravel()]
    assert dims == list(ds["acc_wk_rms"].dims)
    coords, units = mat["coords"][0, 0], mat["units"][0, 0]
    for name in list(measure_names()) + ["contact", "contact_t"]:
        assert mat[name].shape == ds[name].shape == (2, 2, 2, len(laws), len(CASES)), name
        assert np.array_equal(mat[name], ds[name].values.astype(float), equal_nan=True)
        assert str(np.squeeze(getattr(units, name))) == ds[name].attrs["units"]
    assert np.array_equal(coords.m_s.ravel(), [70.0, 90.0])
    assert str(np.squeeze(units.m_s)) == "kg"
    assert [str(np.squeeze(c)) for c in coords.road_class.ravel()] == ["B", "C"]
    assert [str(np.squeeze(c)) for c in coords.law.ravel()] == laws
    assert [str(np.squeeze(c)) for c in coords.case.ravel()] == list(CASES)
    assert np.array_equal(coords.seed.ravel(), [0, 1])
    # a cell of the CSV is the same cell of the arrays
    row = lines[1 + 7].split(",")
    ix = (list(coords.m_s.ravel()).index(float(row[0])), ["B", "C"].index(row[1]),
          int(row[2]), laws.index(row[3]), list(CASES).index(row[4]))
    assert mat["acc_rms"][ix] == float(row[5])
    params, gains = mat["params"][0, 0], mat["gains"][0, 0]
    assert params.m_s[0, 0] == 80.0 and str(np.squeeze(params.road_class)) == "C"
    assert str(np.squeeze(mat["params_units"][0, 0].m_s)) == "kg"
    assert gains.derived[0, 0].k1[0, 0] == 1600.0 and gains.ismc[0, 0].lam[0, 0] == 500.0
    assert float(np.squeeze(mat["attrs"][0, 0].retune)) == 0.0
    pngs = sorted(p.name for p in tmp_path.glob("*.png"))
    assert pngs == ["sweep_heatmap_m_s_road_class.png", "sweep_m_s.png",
                    "sweep_road_class.png", "sweep_seeds.png"]
    assert not (tmp_path / PARTS_DIR).exists()
    assert not list(tmp_path.glob(".*.tmp"))


def test_interrupted_sweep_resumes_from_its_chunks(tmp_path, sweep_chunks):
    kwargs = dict(grid={"m_s": "70,80,90"}, seeds=1, laws=[REFERENCE_RUN], workers=1,
                  chunk=1, out=tmp_path, progress=False, plots=False)
    sweep_chunks.stop_at = 2
    with pytest.raises(KeyboardInterrupt):
        sweep(**kwargs)
    assert not (tmp_path / "sweep.nc").exists() and not (tmp_path / "sweep.csv").exists()
    parts = list((tmp_path / PARTS_DIR).rglob("chunk-*.npz"))
    assert len(parts) == 1 and parts[0].name.startswith("chunk-000000-")
    sweep_chunks.started.clear()
    resumed = sweep(resume=True, **kwargs)
    assert sweep_chunks.started == [1, 2]
    fresh = sweep(**{**kwargs, "out": tmp_path / "fresh"})
    xr.testing.assert_identical(resumed, fresh)
    assert not (tmp_path / PARTS_DIR).exists()


def test_traces_are_kept_when_asked():
    ds = sweep(grid={"m_s": [80.0]}, seeds=[0], laws=[REFERENCE_RUN], traces=["acc"],
               workers=1, progress=False)
    trace = ds["trace_acc"].sel(m_s=80.0, seed=0, law=REFERENCE_RUN).values
    assert trace.shape == (len(CASES), Params().n_steps)
    rms = np.sqrt(np.mean(trace ** 2, axis=-1))
    assert np.allclose(rms, ds["acc_rms"].sel(m_s=80.0, seed=0, law=REFERENCE_RUN).values,
                       rtol=1e-12)


# --------------------------------------------------------------------------- execution
def _worker_settings():
    import os

    import dask.config
    return (os.environ.get("MALLOC_TRIM_THRESHOLD_"),
            dask.config.get("distributed.worker.profile.enabled"))


def test_sweep_workers_leave_signals_to_the_parent():
    """A termination ends a worker (a forked one would otherwise keep this process's
    handler); Ctrl-C is the parent's to handle."""
    import signal
    plan = sweep_plan(Params(), {"m_s": "70,90"}, seeds=1, laws=[REFERENCE_RUN])
    previous = signal.signal(signal.SIGTERM, lambda *args: None)
    try:
        pool = sweep_mod._local_pool(2, plan, "c", n_tasks=2)
    finally:
        signal.signal(signal.SIGTERM, previous)
    try:
        assert pool.submit(signal.getsignal, signal.SIGTERM).result() == signal.SIG_DFL
        assert pool.submit(signal.getsignal, signal.SIGINT).result() == signal.SIG_IGN
    finally:
        pool.shutdown()
    assert sweep_mod._local_pool(2, plan, "c", n_tasks=1) is None


FORKED_SWEEP = """
import os, sys
import xarray as xr
from emseat_sym.limits import worker_context
from emseat_sym.runs import REFERENCE_RUN
from emseat_sym.study import sweep as sweep_mod
assert worker_context().get_start_method() == "fork", worker_context()
kwargs = dict(grid={"m_s": "70,90"}, seeds=[0, 2], laws=[REFERENCE_RUN, sys.argv[1]],
              chunk=1, progress=False)
local = sweep_mod.sweep(workers=1, **kwargs)
sweep_mod.forget_simulators()
parent, real = os.getpid(), sweep_mod.build_simulator

def in_parent_only(*args, **kw):
    if os.getpid() != parent:
        raise AssertionError("a forked worker built a simulator")
    return real(*args, **kw)

sweep_mod.build_simulator = in_parent_only
import emseat_sym.backends.lanes as lanes
real_engine = lanes.LaneEngine

def engine_in_parent_only(*args, **kw):
    if os.getpid() != parent:
        raise AssertionError("a forked worker built a lane engine")
    return real_engine(*args, **kw)

lanes.LaneEngine = engine_in_parent_only
real_call = lanes.ArrayCall

def call_in_parent_only(*args, **kw):
    if os.getpid() != parent:
        raise AssertionError("a forked worker built a compiled call")
    return real_call(*args, **kw)

lanes.ArrayCall = call_in_parent_only
pooled = sweep_mod.sweep(workers=2, **kwargs)
xr.testing.assert_identical(pooled.drop_attrs(), local.drop_attrs())
print("same")
"""


def test_forked_workers_start_with_the_parents_simulator():
    """On Linux, in a process of one thread, the sweep builds the design's simulator (its
    lane engines, with the measures in the loop, and their compiled calls) before forking
    its workers and none of them builds one; the numbers are those of a
    sweep in one process. (Run in a fresh interpreter: this one may hold other threads.)"""
    import subprocess
    import sys
    if not sys.platform.startswith("linux"):
        pytest.skip("workers are forked on Linux only")
    out = subprocess.run([sys.executable, "-c", FORKED_SWEEP, CONTROLLED[0]],
                         capture_output=True, text=True)
    assert out.stdout.strip() == "same", out.stdout + out.stderr


WARM_SWEEP = """
import sys
from emseat_sym.runs import REFERENCE_RUN
from emseat_sym.study.sweep import sweep
ds = sweep(grid={"m_s": "70,90"}, seeds=1, laws=[REFERENCE_RUN], progress=False, workers=2)
print(ds.attrs["measures"], "sympy" in sys.modules)
"""


def test_a_warm_sweep_loads_its_compiled_loops_without_sympy():
    """The second sweep of a design finds its lane runs by their recipe: it runs them
    (forked workers and all) without loading SymPy, which only building a loop needs."""
    import subprocess
    import sys
    # the first sweep (here) may build and keeps its objects in the session's cache; the
    # second, in a fresh interpreter, only loads them
    first = sweep(grid={"m_s": "70,90"}, seeds=1, laws=[REFERENCE_RUN], progress=False,
                  workers=1)
    assert first.attrs["measures"] == "loop"
    out = subprocess.run([sys.executable, "-c", WARM_SWEEP], capture_output=True,
                         text=True)
    assert out.stdout.strip() == "loop False", out.stdout + out.stderr


@pytest.mark.slow
def test_dask_and_process_pool_give_the_local_numbers():
    pytest.importorskip("distributed")
    kwargs = dict(grid={"m_s": "70,90"}, seeds=[0, 3], laws=[REFERENCE_RUN, CONTROLLED[0]],
                  chunk=1, progress=False)
    local = sweep(workers=1, **kwargs)
    client, owned = dask_client("local:2")
    try:
        # The cluster started here: no trim threshold for glibc, no stack sampler.
        assert owned and set(client.run(_worker_settings).values()) == {(None, False)}
        on_dask = sweep(dask=client, **kwargs)
    finally:
        client.close()
        client.cluster.close()
    pooled = sweep(workers=2, **kwargs)
    for other in (on_dask, pooled):
        for name in measure_names():
            np.testing.assert_allclose(other[name].values, local[name].values,
                                       rtol=1e-12, atol=0)
        xr.testing.assert_identical(other.drop_attrs(), local.drop_attrs())


def test_command_line_options(tmp_path):
    import argparse
    from emseat_sym.study.sweep_cli import add_sweep_arguments, run_sweep_args
    p = argparse.ArgumentParser()
    add_sweep_arguments(p)
    toml = tmp_path / "s.toml"
    toml.write_text('seeds = 1\n[grid]\nm_s = "70:90:2"\n', encoding="utf-8")
    args = p.parse_args(["--sweep-config", str(toml), "--grid", "speed_kmh=60",
                         "--laws", REFERENCE_RUN, "--workers", "1", "--quiet",
                         "--no-plots", "--out", str(tmp_path / "o")])
    assert run_sweep_args(args, Params()) == 0
    ds = xr.open_dataset(tmp_path / "o" / "sweep.nc", engine="h5netcdf")
    assert dict(ds.sizes) == {"m_s": 2, "speed_kmh": 1, "seed": 1, "law": 1,
                              "case": len(CASES)}
    bad = p.parse_args(["--grid", "dt=0.001,0.002", "--out", str(tmp_path / "x")])
    with pytest.raises(ParameterError, match="compiled step"):
        run_sweep_args(bad, Params())
    assert not (tmp_path / "x").exists()


def test_an_interruption_kept_while_a_dask_sweep_waits_ends_it():
    """A handler's exception that some library call swallowed (kept by
    ``interrupt_with``) stops the Dask loop at the next finished task."""
    distributed = pytest.importorskip("distributed")
    from emseat_sym.limits import clear_pending, interrupt_with
    from emseat_sym.study.sweep_dask import drive_dask
    seen = []

    def done(task, result):
        seen.append(result)
        try:
            interrupt_with(KeyboardInterrupt())
        except BaseException:  # noqa: BLE001 - swallowed, as where it landed
            pass
    with distributed.Client(processes=False, n_workers=1, threads_per_worker=1,
                            dashboard_address=None) as client:
        try:
            with pytest.raises(KeyboardInterrupt):
                drive_dask(list(range(-8, 0)), client, done, abs)
        finally:
            clear_pending()
    assert len(seen) == 1 and seen[0] in range(1, 9)


def test_traces_all_names_every_signal():
    from emseat_sym.study.sweep import TRACE_SIGNALS, _trace_signals
    assert _trace_signals("all") == _trace_signals(True) == TRACE_SIGNALS
    with pytest.raises(ParameterError, match="choose all or from z_s"):
        _trace_signals("z_s,bogus")
