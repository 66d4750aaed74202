"""The study: scenarios, contact detection, measures and the files `emseat reproduce` writes."""

import json

import numpy as np
import pytest

from emseat_sym.cli import main
from emseat_sym.errors import ContactError, ParameterError
from emseat_sym.params import Params
from emseat_sym.runs import CASES, get_run, ideal_runs, run_cases
from emseat_sym.study.disturbance import disturbance_signal
from emseat_sym.study.results import study_results
from emseat_sym.study.simulate import build_simulator, check_contact

IDEAL = tuple(r.name for r in ideal_runs())   # the runs of a study on the ideal plant


def test_disturbance_is_the_papers_pulse():
    p = Params()
    t = np.arange(p.n_steps) * p.sim.dt
    d = disturbance_signal(p, t)
    assert set(np.unique(d)) == {0.0, 800.0}
    assert d[0] == 800.0 and d[749] == 800.0 and d[750] == 0.0 and d[5000] == 800.0
    assert np.count_nonzero(d) == 6 * 750          # 15 % of each 5 s period, six periods


@pytest.mark.parametrize("period, delay, width", [
    (0.3, 0.0, 0.15), (0.7, 0.05, 0.2), (0.9, 0.0, 0.5), (1.1, 0.013, 0.15), (2.3, 0.1, 0.15)])
def test_disturbance_edges_fall_on_whole_steps(period, delay, width):
    p = Params().with_overrides({"d_period": period, "d_delay": delay, "d_width": width})
    k = np.arange(p.n_steps)
    kd, kp, kw = round(delay / 1e-3), round(period / 1e-3), round(width * period / 1e-3)
    expected = np.where((k >= kd) & ((k - kd) % kp < kw), 800.0, 0.0)
    assert np.array_equal(disturbance_signal(p, k * p.sim.dt), expected)


def test_contact_stops_the_run_with_time_and_gap():
    p = Params().with_overrides({"d_amp": 9000.0, "t_end": 1.0})
    sim = build_simulator(p, runs=("passive",), engine="casadi_vm")
    t = np.arange(p.n_steps) * p.sim.dt
    with pytest.raises(ContactError) as info:
        sim.simulate("passive", np.zeros(p.n_steps), disturbance_signal(p, t))
    err = info.value
    assert err.magnet == "lower" and err.gap <= p.magnet.delta_min and 0 < err.t < 1.0
    assert f"t = {err.t:.3f} s" in str(err) and "lower magnet" in str(err)


def test_check_contact_upper_and_nonfinite():
    p = Params()
    y = np.zeros((10, 5))
    y[0, 3] = 0.1995                       # seat 0.1995 m up: upper gap 0.5 mm
    with pytest.raises(ContactError, match="upper magnet at t = 0.003 s"):
        check_contact(np.arange(5) * 1e-3, y, p)
    y[0, 3] = np.nan
    with pytest.raises(ContactError):
        check_contact(np.arange(5) * 1e-3, y, p)


def test_simulator_rejects_bad_inputs():
    p = Params().with_overrides({"t_end": 0.01})
    sim = build_simulator(p, runs=("passive",), engine="casadi_vm")
    with pytest.raises(ParameterError, match="run = 'lqr'"):
        sim.simulate("lqr", np.zeros(10), np.zeros(10))
    with pytest.raises(ParameterError, match="10 samples"):
        sim.simulate("passive", np.zeros(9), np.zeros(9))
    with pytest.raises(ParameterError, match="engine"):
        build_simulator(p, engine="gpu")


def test_study_matches_the_papers_findings(paper_study):
    res = study_results(paper_study)
    runs = res["runs"]
    ideal = {r.name for r in ideal_runs()}      # the coil drives run on the coil plant only
    assert set(runs) == ideal and all(set(runs[r]) == set(run_cases(get_run(r)))
                                       for r in ideal)
    assert paper_study.engine == "c"
    builds = res["meta"]["builds"]
    assert set(builds) == ideal
    assert all(b["engine"] == "c" and len(b["source_sha256"]) == 64 for b in builds.values())
    # Both controllers cut the seat acceleration RMS by well over half (paper: 66.8–70.4 %).
    for run in ("sfc", "sfc_derived", "ismc"):
        assert runs[run]["clean"]["acc_reduction_pct"] > 60
        assert runs[run]["clean"]["i_upper_max"] < 5 and runs[run]["clean"]["i_lower_max"] < 5
    # Under the pulse, the integral action keeps the mean error where it was; SFC does not.
    ism, sfc = runs["ismc"], runs["sfc"]
    assert abs(ism["disturbed"]["err_mean"]) < 1e-4
    assert abs(sfc["disturbed"]["err_mean"]) > 10 * abs(ism["disturbed"]["err_mean"])
    assert ism["disturbed"]["acc_rms"] < sfc["disturbed"]["acc_rms"]
    assert runs["passive"]["clean"]["acc_reduction_pct"] == 0.0
    # This run's numbers (ISO road, seed 0), pinned: a change in the model, the road or
    # the laws moves them by far more than 0.1 %.
    pinned = {"passive": 1.2778, "sfc": 0.31798, "sfc_derived": 0.37220, "ismc": 0.35728}
    for run, value in pinned.items():
        assert runs[run]["clean"]["acc_rms"] == pytest.approx(value, rel=1e-3)
    # Isolating the seat from half the body motion costs armature travel: more stroke
    # than the stiff passive seat, still well inside the 0.2 m gaps.
    assert 0 < runs["passive"]["clean"]["stroke_max"] < runs["ismc"]["clean"]["stroke_max"] < 0.1
    # Energy: the paper's estimate, V_bat × mean current × 1 h.
    r = paper_study.results[("sfc", "clean")]
    mean_i = np.mean(r["i_upper"] + r["i_lower"])
    assert runs["sfc"]["clean"]["energy_J_per_h"] == pytest.approx(48.0 * mean_i * 3600.0)
    assert res["road"]["noise_convention"] == "iso" and res["road"]["seed"] == 0


def test_results_follow_the_declared_schema(paper_study):
    from emseat_sym.runs import REFERENCE_RUN
    from emseat_sym.io.records import MEASURES, BuildInfo, Meta, RoadSummary, RunCaseMeasures
    from emseat_sym.study.results import study_traces
    res = study_results(paper_study)
    assert list(MEASURES) == list(RunCaseMeasures.__annotations__)
    for run in IDEAL:
        for case in run_cases(get_run(run)):
            assert list(res["runs"][run][case]) == list(MEASURES)
            assert all(type(v) is float for v in res["runs"][run][case].values())
    assert all(res["runs"][REFERENCE_RUN][c]["acc_reduction_pct"] == 0.0 for c in CASES)
    assert list(res["road"]) == list(RoadSummary.__annotations__)
    assert list(res["meta"]) == list(Meta.__annotations__)
    assert all(list(b) == [k for k in BuildInfo.__annotations__
                           if k in BuildInfo.__required_keys__]
               for b in res["meta"]["builds"].values())  # the ideal drive adds no key
    # every pole is the pair [re, im]
    ismc = res["derive"]["ismc"]
    for poles in [ismc["poles"], ismc["closed_loop_poles"]] + [
            d["poles"] for d in res["derive"]["designs"]]:
        assert all(len(q) == 2 and all(type(v) is float for v in q) for q in poles)
    traces = study_traces(paper_study)
    r = paper_study.results[("ismc", "disturbed")]
    assert np.array_equal(traces["ismc/disturbed/zt"], r["z_t"])
    assert np.array_equal(traces["ismc/disturbed/d"], r.d)


def test_simulink_convention_doubles_the_road_power():
    p = Params().with_overrides({"t_end": 60.0})
    from emseat_sym.study.road import road_from_params
    iso = road_from_params(p)
    sim = road_from_params(p.with_overrides({"noise_convention": "simulink"}))
    assert sim.rms / iso.rms == pytest.approx(np.sqrt(2.0), rel=1e-12)
    assert sim.noise_convention == "simulink"


def test_reproduce_writes_every_file(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["reproduce", "--out", str(out), "--set", "t_end=2", "--seed", "5",
                 "--noise-convention", "simulink", "--quiet"]) == 0
    res = json.loads((out / "results.json").read_text())
    assert {"config", "road", "runs"} <= set(res)
    assert res["road"] == {**res["road"], "class": "C", "speed_kmh": 60.0,
                           "noise_convention": "simulink", "seed": 5}
    assert res["config"]["sim"]["t_end"] == 2.0
    keys = {"acc_rms", "acc_reduction_pct", "acc_wk_rms", "vdv", "err_mean", "err_var",
            "i_upper_max", "i_lower_max", "energy_J_per_h"}
    for run in IDEAL:
        for case in run_cases(get_run(run)):
            assert keys <= set(res["runs"][run][case])
    with np.load(out / "traces.npz") as z:
        names = set(z.files)
        assert {"t", "zr"} <= names and z["t"].shape == (2000,)
        for run in IDEAL:
            for case in run_cases(get_run(run)):
                for s in ("zs", "zc", "zt", "acc", "i_upper", "i_lower", "d"):
                    assert z[f"{run}/{case}/{s}"].shape == (2000,)
    for fig in ("fig10_road.png", "fig12_tracking_sfc_clean.png", "fig13_tracking_ismc_clean.png",
                "fig14_acceleration_clean.png", "fig15_tracking_sfc_disturbed.png",
                "fig16_tracking_ismc_disturbed.png", "fig17_acceleration_disturbed.png",
                "fig18_currents_clean.png"):
        assert (out / fig).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    report = (out / "report.md").read_text()
    assert "1.438585" in report and "simulink" in report and "fig14_acceleration_clean.png" in report
    assert not [f for f in out.iterdir() if f.name.startswith(".")]


@pytest.mark.parametrize("argv, needle", [
    (["--set", "t_end=-1"], "t_end"),
    (["--set", "t_end=0.5"], "t_end = 0.5 s is shorter than the 1 s MTVV window"),
    (["--set", "dt=0.005"], "too slow for the ISO 2631-1 Wk weighting"),
    (["--seed", "-3"], "seed"),
])
def test_reproduce_bad_input_writes_nothing(tmp_path, capsys, argv, needle):
    out = tmp_path / "never"
    assert main(["reproduce", "--out", str(out), "--quiet", *argv]) == 2
    err = capsys.readouterr().err
    assert needle in err and err.count("\n") == 1
    assert not out.exists()


def test_reproduce_contact_writes_nothing(tmp_path, capsys):
    """Armature contact is a runtime failure: exit status 1, one line, nothing written."""
    out = tmp_path / "never"
    assert main(["reproduce", "--out", str(out), "--quiet", "--set", "d_amp=9000",
                 "--set", "t_end=1"]) == 1
    err = capsys.readouterr().err
    assert "armature reached the lower magnet" in err and err.count("\n") == 1
    assert not out.exists()


def test_reproduce_refuses_a_file_as_output_folder(tmp_path, capsys):
    target = tmp_path / "taken"
    target.write_text("x")
    assert main(["reproduce", "--out", str(target), "--quiet"]) == 2
    assert "exists and is not a folder" in capsys.readouterr().err
    assert target.read_text() == "x"


def test_the_measures_of_a_study_are_kept_by_the_traces_they_measure(paper_study, tmp_path,
                                                                      monkeypatch):
    import dataclasses

    from emseat_sym.study import results as res
    monkeypatch.setenv("EMSEAT_CACHE_DIR", str(tmp_path))
    computed = res._measures(paper_study)
    first = res.study_results(paper_study)            # computes and keeps them
    again = res.study_results(paper_study)            # finds them
    assert (first["runs"], first["comfort"]) == (again["runs"], again["comfort"]) == computed
    assert len(list((tmp_path / "study_measures").glob("*.pickle"))) == 1
    key = res.measures_key(paper_study)
    (run_case, r), *_ = paper_study.results.items()
    y = r.y.copy()
    y[0, -1] = np.nextafter(y[0, -1], 1.0)             # one bit of one sample
    changed = dataclasses.replace(paper_study, results={
        **paper_study.results, run_case: dataclasses.replace(r, y=y)})
    assert res.measures_key(changed) != key
    hand = dataclasses.replace(paper_study, derivation=dataclasses.replace(
        paper_study.derivation, key=None))
    assert res.measures_key(hand) is None
