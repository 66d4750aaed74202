"""The file set of `emseat reproduce`: formats, schema, HTML, and the folder as one unit."""

from __future__ import annotations

import csv
import hashlib
import json
import os
import re
import signal
import threading
from pathlib import Path

import numpy as np
import pytest

from emseat_sym.cli import main
from emseat_sym.errors import ParameterError
from emseat_sym.params import Params
from emseat_sym.runs import get_run, ideal_runs, run_cases

RUNS = tuple(r.name for r in ideal_runs())   # the runs of a study on the ideal plant
from emseat_sym.study import outdir
from emseat_sym.study.reproduce import reproduce
from emseat_sym.io.records import MEASURES, TRACE_UNITS

SHORT = Params().with_overrides({"t_end": 2.0})


def _manifest_consistent(out: Path) -> str:
    """The run id of a folder whose every file matches its manifest, else AssertionError."""
    man = json.loads((out / outdir.MARKER).read_text())
    names = {p.name for p in out.iterdir()} - {outdir.MARKER}
    assert names >= set(man["files"])
    for name, digest in man["files"].items():
        assert hashlib.sha256((out / name).read_bytes()).hexdigest() == digest, name
    rid = man["run_id"]
    assert json.loads((out / "results.json").read_text())["meta"]["run_id"] == rid
    assert rid in (out / "report.md").read_text() and rid in (out / "report.html").read_text()
    return rid


def _no_siblings(out: Path) -> bool:
    return not [p for p in out.parent.iterdir() if p.name.startswith(f".{out.name}.")]


@pytest.fixture(scope="module")
def study_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("set") / "out"
    assert main(["reproduce", "--out", str(out), "--set", "t_end=2", "--quiet",
                 "--format", "png,svg", "--dpi", "60", "--figures", "all"]) == 0
    return out


def test_every_file_of_the_set(study_dir):
    names = {p.name for p in study_dir.iterdir()}
    assert {"results.json", "results.schema.json", "measures.csv", "traces.npz",
            "traces.mat", "report.md", "report.html", outdir.MARKER,
            "fig17_acceleration_disturbed.png", "fig17_acceleration_disturbed.svg"} <= names
    assert not [n for n in names if n.endswith(".pdf")]
    svg = (study_dir / "fig17_acceleration_disturbed.svg").read_text()
    assert "Fig. 17" not in svg and "<svg" in svg
    md = (study_dir / "report.md").read_text()
    assert "(also as [SVG](fig17_acceleration_disturbed.svg))" in md
    _manifest_consistent(study_dir)
    assert _no_siblings(study_dir)


WARM_UNUSED = ("sympy", "scipy.signal", "scipy.optimize", "control", "matplotlib.figure",
               "multiprocessing.forkserver")
"""What a warm study never imports: SymPy (no loop is built: a closed loop is made of
SymPy expressions), SciPy's signal processing and optimizer, python-control and
matplotlib's drawing; nor does it start the drawing server (its figures were all drawn
before)."""


def test_a_warm_study_builds_no_loop_and_imports_no_sympy(study_dir, tmp_path):
    """Run again on the caches the set above filled: every compiled loop is found by its
    recipe, the derivation, the measures and the Bode data under their keys, every
    figure in the figure cache; none of :data:`WARM_UNUSED` is imported."""
    import subprocess
    import sys
    code = ("import sys\n"
            "from emseat_sym.cli import main\n"
            f"rc = main(['reproduce', '--out', {str(tmp_path / 'again')!r}, '--set', "
            "'t_end=2', '--quiet', '--format', 'png,svg', '--dpi', '60', '--figures', "
            "'all'])\n"
            f"print(rc, [m for m in {WARM_UNUSED!r} if m in sys.modules])\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.stdout.strip() == "0 []", out.stdout + out.stderr
    a = json.loads((study_dir / "results.json").read_text())
    b = json.loads((tmp_path / "again" / "results.json").read_text())
    assert a["runs"] == b["runs"] and a["comfort"] == b["comfort"]
    assert a["meta"]["builds"] == b["meta"]["builds"]


def test_traces_mat_holds_the_npz_arrays_with_units(study_dir):
    from scipy.io import loadmat
    mat = loadmat(study_dir / "traces.mat", squeeze_me=True, struct_as_record=False)
    with np.load(study_dir / "traces.npz") as z:
        n_runs = sum(len(run_cases(get_run(r))) for r in RUNS)   # a run in each of its cases
        assert len(z.files) == 2 + n_runs * 8   # 7 signals and acc_c
        for key in z.files:
            obj = mat
            parts = key.split("/")
            value = obj[parts[0]]
            for p in parts[1:]:
                value = getattr(value, p)
            assert np.array_equal(np.asarray(value), z[key]), key
            assert getattr(mat["units"], parts[-1]) == TRACE_UNITS[parts[-1]]
    assert mat["units"].acc == "m/s^2" and mat["units"].d == "N"


def test_traces_mat_carries_every_parameter_and_the_gains(study_dir):
    from scipy.io import loadmat
    mat = loadmat(study_dir / "traces.mat", squeeze_me=True, struct_as_record=False)
    res = json.loads((study_dir / "results.json").read_text())
    assert mat["plant"] == "ideal"
    names = [n for group in res["config"].values() for n in group]
    assert sorted(mat["params"]._fieldnames) == sorted(names) == sorted(
        mat["params_units"]._fieldnames)
    for group in res["config"].values():
        for name, value in group.items():
            assert getattr(mat["params"], name) == value, name
    assert mat["params"].t_end == 2.0 and mat["params"].road_class == "C"
    assert mat["params_units"].k_s == "N/m" and mat["params_units"].K == "N m^2/A^2"
    g, u = mat["gains"], mat["gains_units"]
    # the derivation's gains (Eq. 30-34, 43-45), as results.json has them
    assert (g.derived.k1, g.derived.k2, g.derived.L) == (1600.0, 60.0, 1600.0)
    assert (g.paper.k1, g.paper.k2, g.paper.L) == (1206.25, 60.0, 1206.25)
    assert np.allclose(sorted(g.derived.poles, key=np.imag), [-30 - 26.4575131j,
                                                              -30 + 26.4575131j])
    ismc = res["derive"]["ismc"]
    assert (g.ismc.c0, g.ismc.c1, g.ismc.epsilon, g.ismc.lam) == (
        ismc["c0"], ismc["c1"], ismc["epsilon"], ismc["lambda"]) == (2000.0, 80.0, 1e-4, 500.0)
    assert sorted(np.real(g.ismc.closed_loop_poles)) == pytest.approx([-500, -40, -40])
    extra = {x["name"]: x for x in res["derive"]["extra_designs"]}
    assert list(g.sfc_integral.k) == extra["sfc_integral"]["k"] == [240000.0, 10600.0, 210.0]
    assert g.ismc_boundary.phi == 0.03 and u.ismc_boundary.phi == "m/s"
    assert (u.derived.k1, u.derived.k2, u.ismc.lam, u.ismc.epsilon) == (
        "1/s^2", "1/s", "1/s", "m/s^2")


def test_measures_csv_reads_back_equal(study_dir):
    res = json.loads((study_dir / "results.json").read_text())
    with open(study_dir / "measures.csv", newline="") as fh:
        rows = list(csv.reader(fh))
    assert rows[0][:3] == ["run", "case", "acc_rms [m/s^2]"]
    n_runs = sum(len(run_cases(get_run(r))) for r in RUNS)
    assert len(rows[0]) == 2 + len(MEASURES) and len(rows) == 1 + n_runs
    for row in rows[1:]:
        m = res["runs"][row[0]][row[1]]
        assert [float(v) for v in row[2:]] == [m[k] for k in MEASURES]


def test_results_validate_against_the_generated_schema(study_dir):
    jsonschema = pytest.importorskip("jsonschema")
    from emseat_sym.study.schema import results_schema
    schema = json.loads((study_dir / "results.schema.json").read_text())
    assert schema == json.loads(json.dumps(results_schema()))
    validator = jsonschema.Draft202012Validator(schema)
    validator.check_schema(schema)
    res = json.loads((study_dir / "results.json").read_text())
    validator.validate(res)
    bad = json.loads(json.dumps(res))
    bad["runs"]["ismc"]["clean"]["acc_rms"] = "0.4"
    assert not validator.is_valid(bad)
    bad = json.loads(json.dumps(res))
    bad["meta"]["surprise"] = 1  # a key nobody declared
    assert not validator.is_valid(bad)
    bad = json.loads(json.dumps(res))
    del bad["meta"]["run_id"]
    assert not validator.is_valid(bad)


def test_report_html_is_self_contained(study_dir):
    page = (study_dir / "report.html").read_text()
    assert page.startswith("<!DOCTYPE html>") and "<table>" in page
    assert page.count('src="data:image/png;base64,') == len(
        list(study_dir.glob("*.png")))
    assert "http://" not in page and "https://" not in page  # nothing to fetch
    md = (study_dir / "report.md").read_text()
    assert "## Figures" in md and "<h2>Figures</h2>" in page


def test_the_default_draws_the_papers_figures_and_names_the_others(study_dir, tmp_path):
    """Without --figures: the figures with a paper number, the same bytes as in the full
    set; the report links only those and names every other figure; the results and the
    Bode data (drawn only with its figures) are as with every figure."""
    out = tmp_path / "paper"
    assert main(["reproduce", "--out", str(out), "--set", "t_end=2", "--quiet",
                 "--format", "png,svg", "--dpi", "60"]) == 0
    every = sorted(p.name for p in study_dir.glob("fig*.png"))
    drawn = sorted(p.name for p in out.glob("fig*.png"))
    assert drawn == [n for n in every if re.match(r"fig\d+_", n)] and len(drawn) == 8
    for name in drawn:
        assert (out / name).read_bytes() == (study_dir / name).read_bytes(), name
    assert not list(out.glob("figX_bode_*.csv"))  # the Bode data comes with its figures
    md = (out / "report.md").read_text()
    linked = set(re.findall(r"\]\(([^)]+)\)", md))
    assert linked and all((out / f).is_file() for f in linked)
    note = md[md.index("Not drawn in this run"):].split("\n")[0]
    assert f"({len(every) - 8})" in note and "--figures all" in note
    assert all(f"`{Path(n).stem}`" in note for n in every if n not in drawn)
    a = json.loads((study_dir / "results.json").read_text())
    b = json.loads((out / "results.json").read_text())
    assert a["runs"] == b["runs"] and a["comfort"] == b["comfort"]
    _manifest_consistent(out)


def test_figures_by_name_and_unknown_names_refused_before_work(tmp_path, capsys):
    out = tmp_path / "one"
    assert main(["reproduce", "--out", str(out), "--set", "t_end=2", "--quiet", "--dpi",
                 "30", "--figures", "figX_comfort_tradeoff,fig10_road.png"]) == 0
    assert sorted(p.name for p in out.glob("*.png")) == ["fig10_road.png",
                                                         "figX_comfort_tradeoff.png"]
    assert not list(out.glob("figX_bode_*"))      # no Bode figure, no Bode data
    capsys.readouterr()
    for bad in ("fig99", "paper,figX_bode", ""):
        assert main(["reproduce", "--out", str(tmp_path / "x"), "--quiet",
                     "--figures", bad]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "choose paper, all or names" in err, err
        assert "fig10_road" in err and "figX_comfort_tradeoff" in err
    assert not (tmp_path / "x").exists()


def test_format_and_dpi_refused_before_work(tmp_path, capsys):
    for argv, needle in ((["--format", "png,gif"], "'gif' is not a figure format"),
                         (["--dpi", "5"], "--dpi 5 is not allowed")):
        assert main(["reproduce", "--out", str(tmp_path / "x"), "--quiet", *argv]) == 2
        err = capsys.readouterr().err
        assert needle in err and err.count("\n") == 1
    assert list(tmp_path.iterdir()) == []


# --------------------------------------------------------------------------- --out checks
@pytest.mark.parametrize("out, needle", [
    ("", "--out is empty"), ("   ", "--out is empty"),
    (".", "is the current folder"), ("/", "is the current folder"),
])
def test_out_refused_in_one_line(tmp_path, monkeypatch, capsys, out, needle):
    monkeypatch.chdir(tmp_path)
    assert main(["reproduce", "--out", out, "--quiet"]) == 2
    err = capsys.readouterr().err
    assert needle in err and err.count("\n") == 1
    assert list(tmp_path.iterdir()) == []


def test_unwritable_parent_refused_before_the_study(tmp_path, capsys, monkeypatch):
    import emseat_sym.study.reproduce as rep
    monkeypatch.setattr(rep, "run_study", lambda *a, **k: pytest.fail("the study ran"))
    if os.geteuid() == 0:  # root writes anywhere but in a read-only file system
        target = "/sys/emseat-test-out"
    else:
        ro = tmp_path / "ro"
        ro.mkdir()
        ro.chmod(0o555)
        target = str(ro / "out")
    assert main(["reproduce", "--out", target, "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "cannot be written" in err and err.count("\n") == 1


def test_unwritable_parent_is_the_first_check(tmp_path, capsys, monkeypatch):
    import emseat_sym.study.reproduce as rep
    monkeypatch.setattr(rep, "run_study", lambda *a, **k: pytest.fail("the study ran"))
    (tmp_path / "f").write_text("x")
    assert main(["reproduce", "--out", str(tmp_path / "f" / "out"), "--quiet"]) == 2
    assert "cannot be written" in capsys.readouterr().err
    assert (tmp_path / "f").read_text() == "x"


def test_foreign_folder_with_subfolders_is_refused(tmp_path, capsys):
    out = tmp_path / "project"
    (out / "src").mkdir(parents=True)
    assert main(["reproduce", "--out", str(out), "--quiet"]) == 2
    assert f"no {outdir.MARKER}" in capsys.readouterr().err
    assert [p.name for p in out.iterdir()] == ["src"]


# --------------------------------------------------------------------------- atomicity
def test_failed_run_keeps_the_previous_set(tmp_path, monkeypatch):
    out = tmp_path / "out"
    first = reproduce(SHORT, out, progress=False)
    (out / "notes.txt").write_text("mine")
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    import emseat_sym.study.reproduce as rep

    def broken(*a, **k):
        raise OSError(28, "No space left on device")
    monkeypatch.setattr(rep, "save_figures", broken)
    with pytest.raises(OSError, match="No space"):
        reproduce(SHORT.with_overrides({"seed": 4}), out, progress=False)
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    assert _manifest_consistent(out) == first["meta"]["run_id"]
    assert _no_siblings(out)


def test_sigterm_unwinds_and_removes_the_staging_folder(tmp_path):
    if threading.current_thread() is not threading.main_thread():
        pytest.skip("signals reach the main thread only")
    out = tmp_path / "out"
    with pytest.raises(SystemExit) as exc:
        with outdir.staged_output(out, "rid") as staged:
            (staged.stage / "results.json").write_text("{}")
            os.kill(os.getpid(), signal.SIGTERM)
    assert exc.value.code == 128 + signal.SIGTERM
    assert not out.exists() and _no_siblings(out)
    assert signal.getsignal(signal.SIGTERM) in (signal.SIG_DFL, None)


def test_foreign_files_are_carried_into_the_new_set(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / "notes.txt").write_text("mine")
    ino = (out / "notes.txt").stat().st_ino
    for rid in ("a", "b"):
        with outdir.staged_output(out, rid) as staged:
            (staged.stage / "results.json").write_text(rid)
            staged.commit()
    assert (out / "notes.txt").read_text() == "mine"
    assert (out / "notes.txt").stat().st_ino == ino  # the same file, not a copy
    man = json.loads((out / outdir.MARKER).read_text())
    assert man["run_id"] == "b" and set(man["files"]) == {"results.json"}


def test_swaps_racing_into_one_folder_never_mix(tmp_path):
    out = tmp_path / "out"
    errors = []

    def writer(k):
        try:
            for i in range(15):
                rid = f"w{k}-{i}"
                with outdir.staged_output(out, rid) as staged:
                    for name in ("a.txt", "b.txt", "c.txt"):
                        (staged.stage / name).write_text(rid)
                    staged.commit()
        except BaseException as exc:  # pragma: no cover - reported below
            errors.append(exc)

    threads = [threading.Thread(target=writer, args=(k,)) for k in range(4)]
    for th in threads:
        th.start()
    for th in threads:
        th.join()
    assert not errors
    man = json.loads((out / outdir.MARKER).read_text())
    assert {(out / n).read_text() for n in ("a.txt", "b.txt", "c.txt")} == {man["run_id"]}
    assert _no_siblings(out)


def test_two_studies_at_once_leave_one_consistent_set(tmp_path):
    out = tmp_path / "out"
    results, errors = {}, []

    def run(seed):
        try:
            results[seed] = reproduce(SHORT.with_overrides({"seed": seed}), out,
                                      progress=False)
        except BaseException as exc:  # pragma: no cover - reported below
            errors.append(exc)

    threads = [threading.Thread(target=run, args=(s,)) for s in (1, 2)]
    for th in threads:
        th.start()
    for th in threads:
        th.join()
    assert not errors and set(results) == {1, 2}
    rid = _manifest_consistent(out)
    winner = [s for s, r in results.items() if r["meta"]["run_id"] == rid]
    assert len(winner) == 1
    res = json.loads((out / "results.json").read_text())
    assert res["road"]["seed"] == winner[0] == int(rid.rsplit("seed", 1)[1])
    assert res["runs"] == json.loads(json.dumps(results[winner[0]]["runs"]))
    assert _no_siblings(out)


def test_check_out_path_policy(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(ParameterError, match="current folder"):
        outdir.check_out_path(str(tmp_path))
    (tmp_path / "plain").mkdir()
    (tmp_path / "plain" / "a.txt").write_text("x")
    assert outdir.check_out_path("plain") == tmp_path / "plain"


def _figure_captions(md: str) -> dict:
    """File → caption of every figure embedded in a report."""
    import re
    return {f: c for c, f in re.findall(r"!\[([^\]]*)\]\(([^)]+)\)", md)}


def test_every_figure_has_a_caption_not_its_file_name(study_dir):
    captions = _figure_captions((study_dir / "report.md").read_text())
    assert any(f.startswith("figX_bode_") for f in captions) and \
        "figX_comfort_tradeoff.png" in captions
    for f, caption in captions.items():
        assert caption != Path(f).stem and len(caption.split()) >= 5, f


def test_run_information_names_no_cache_folder_and_prints_no_dict(study_dir):
    md = (study_dir / "report.md").read_text()
    info = md[md.index("## Run information"):].split("\n## ")[0]
    assert "{" not in info and "so_path" not in info
    meta = json.loads((study_dir / "results.json").read_text())["meta"]
    for run, build in meta["builds"].items():
        assert set(build) == {"engine", "source_sha256", "object"}
        assert build["object"] is None or (
            "/" not in build["object"] and "\\" not in build["object"]
            and build["object"].startswith(run) and f"`{build['object']}`" in info)
    cache = os.environ.get("EMSEAT_CACHE_DIR")
    assert not cache or cache not in (study_dir / "results.json").read_text() + md


def test_bode_data_beside_the_figures_matches_python_control(study_dir):
    import control

    from emseat_sym.backends.control_systems import linearized
    from emseat_sym.derivation import derive
    from emseat_sym.evaluation.frequency import TRANSMISSIBILITIES
    from emseat_sym.reporting.comfort_figures import bode_csv_name
    md = (study_dir / "report.md").read_text()
    sys = {n: linearized(SHORT, derive(SHORT).laws[n], dt=SHORT.sim.dt)
           for n in ("sfc", "ismc")}
    for kind in TRANSMISSIBILITIES:
        name = bode_csv_name(kind)
        assert f"(data: [CSV]({name}))" in md
        with open(study_dir / name, newline="") as fh:
            rows = list(csv.reader(fh))
        header, data = rows[0], np.array(rows[1:], dtype=float)
        unit = "dB re 1/s" if kind == "acc_s/dz_r" else "dB"
        assert header == ["f [Hz]"] + [c for r in RUNS for c in
                                       (f"{r} magnitude [{unit}]", f"{r} phase [deg]")]
        f = data[:, 0]
        assert f[0] == pytest.approx(0.1) and f[-1] == pytest.approx(100.0)
        for run, s in sys.items():
            def response(out):
                r = control.frequency_response(
                    s[s.output_labels.index(out), s.input_labels.index("z_r")], 2 * np.pi * f)
                return r.magnitude.ravel() * np.exp(1j * r.phase.ravel())
            H = {"acc_s/acc_c": response("acc_s") / response("acc_c"),
                 "z_s/z_r": response("z_s"),
                 "acc_s/dz_r": response("acc_s") / (2j * np.pi * f)}[kind]
            mag = data[:, header.index(f"{run} magnitude [{unit}]")]
            phase = data[:, header.index(f"{run} phase [deg]")]
            np.testing.assert_allclose(mag, 20 * np.log10(np.abs(H)), rtol=0, atol=1e-6)
            turns = np.angle(np.exp(1j * np.radians(phase - np.degrees(np.angle(H)))))
            assert np.degrees(np.abs(turns)).max() < 1e-6
            assert np.abs(np.diff(phase)).max() < 90.0        # unwrapped, as drawn
