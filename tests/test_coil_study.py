"""The coil study's commands: audit, derive's verdict, reproduce --plant coil."""

import json
import re

import numpy as np
import pytest

from emseat_sym.cli import main
from emseat_sym.runs import RUNS, ideal_runs

# One run length for the whole file: the coil loops are compiled for a run length, so
# the audit, the study, its sweep and the tuned damper share one set of compiled loops.
T_END = 1.5
SHORT = ["--set", f"t_end={T_END:g}"]


@pytest.fixture(scope="module")
def coil_study():
    """The coil study at T_END (parameters, study, its measures by run and case)."""
    from emseat_sym.params import Params
    from emseat_sym.study.results import study_results
    from emseat_sym.study.simulate import run_study
    p = Params().with_overrides({"t_end": T_END})
    study = run_study(p, actuator="coil")
    return p, study, study_results(study)["runs"]


def test_registry_keeps_the_ideal_runs_and_adds_the_coil_drives():
    assert [r.name for r in ideal_runs()][:4] == ["passive", "sfc", "sfc_derived", "ismc"]
    assert {r.drive for r in RUNS.values()} == {"current", "bias", "voltage"}


def test_audit_json_flags_the_paper_design_infeasible(capsys):
    assert main(["audit", "--json", *SHORT]) == 0
    out = json.loads(capsys.readouterr().out)
    a = out["sfc"]["clean"]
    for key in ("voltage_p50_V", "voltage_p99_V", "frac_above_V_bat", "feasible"):
        assert key in a
    assert a["feasible"] is False and a["voltage_p50_V"] > 48.0
    assert a["frac_above_V_bat"] > 0.5


def test_audit_text_and_bad_input(capsys):
    assert main(["audit", *SHORT]) == 0
    assert "not feasible" in capsys.readouterr().out
    assert main(["audit", "--set", "V_bat=-1"]) == 2


def test_derive_flags_the_verdict(capsys):
    assert main(["derive", *SHORT]) == 0
    assert "Actuator: NOT FEASIBLE" in capsys.readouterr().out
    assert main(["derive", "--json", *SHORT]) == 0
    j = json.loads(capsys.readouterr().out)
    assert j["actuator"]["feasible"] is False and "relative_degree" in j


def test_reproduce_on_the_coil_plant(tmp_path, capsys):
    out = tmp_path / "coil"
    assert main(["reproduce", "--plant", "coil", "--out", str(out), "--quiet",
                 *SHORT, "--format", "png,svg", "--dpi", "20",
                 "--seeds", "2"]) == 0
    res = json.loads((out / "results.json").read_text())
    # the ensemble runs on the coil plant too: its seed 0 is the study's own run
    ens = json.loads((out / "ensemble.json").read_text())
    assert ens["seeds"] == [0, 1] and ens["rows"]
    for row in ens["rows"]:
        assert row["seed0"] == pytest.approx(res["runs"][row["run"]][row["case"]][row["measure"]],
                                             rel=1e-12), row
    assert res["plant"] == "coil" and res["plant_info"]["V_bat_V"] == 48.0
    assert set(res["runs"]) == set(RUNS)
    m = res["runs"]["ismc_bias"]["clean"]
    assert m["energy_balance_relative"] < 1e-6
    assert m["voltage_max_V"] <= 48.0 + 1e-9 and m["E_resistive_J"] > 0
    assert "energy_J_per_h" in m
    assert res["meta"]["builds"]["sfc_voltage"]["drive"] == "voltage"
    # the same file set as the ideal study, every file staged and in the manifest
    names = {p.name for p in out.iterdir()}
    assert {"results.json", "results.schema.json", "measures.csv", "traces.npz",
            "traces.mat", "report.md", "report.html", "emseat-output.json",
            "ensemble.json", "ensemble.md"} <= names
    assert {"fig18_voltages_coil_clean.png", "fig18_voltages_coil_clean.svg",
            "fig14_acceleration_clean.svg"} <= names
    from PIL import Image
    with Image.open(out / "fig14_acceleration_clean.png") as im:   # --dpi honoured
        assert max(im.size) < 400
    tr = np.load(out / "traces.npz")
    assert "sfc_voltage/clean/u_lower" in tr and "ismc_bias/disturbed/sat_frac" in tr
    from scipy.io import loadmat       # the MATLAB file carries the same and its inputs
    mat = loadmat(out / "traces.mat", squeeze_me=True, struct_as_record=False)
    assert np.array_equal(mat["sfc_voltage"].clean.u_lower, tr["sfc_voltage/clean/u_lower"])
    assert mat["units"].u_lower == "V" and mat["plant"] == "coil"
    assert mat["params"].t_end == T_END and mat["params"].V_bat == 48.0
    assert mat["params"].i_bias == res["config"]["driver"]["i_bias"]
    assert mat["params_units"].i_bias == "A" and mat["params"].drive == "recovery"
    assert (mat["gains"].ismc.c0, mat["gains"].derived.k1) == (2000.0, 1600.0)
    # the voltage drive's chain: (s + 200)(s^2 + 60 s + 1600) = s^3 + 260 s^2 + 13600 s + 320000
    v = mat["gains"].sfc_voltage
    assert (v.k1, v.k2, v.k3, v.L) == pytest.approx((320000.0, 13600.0, 260.0, 320000.0),
                                                    rel=1e-12)
    assert sorted(np.real(v.poles)) == pytest.approx([-200.0, -30.0, -30.0])
    assert mat["gains_units"].sfc_voltage.k1 == "1/s^3"
    assert res["plant_info"]["designs"]["sfc_voltage"]["k3"] == pytest.approx(260.0)
    manifest = json.loads((out / "emseat-output.json").read_text())
    assert set(manifest["files"]) == names - {"emseat-output.json"}
    header = (out / "measures.csv").read_text().splitlines()[0]
    assert "voltage_max_V [V]" in header and "E_battery_J [J]" in header
    report = (out / "report.md").read_text()
    assert "## The actuator: R-L coils on the supply" in report
    import jsonschema
    jsonschema.validate(res, json.loads((out / "results.schema.json").read_text()))
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    assert main(["reproduce", "--plant", "pwm", "--out", str(out)]) == 2
    assert "plant = 'pwm' is not allowed; choose one of ideal, coil" in capsys.readouterr().err
    # a coil study ending in armature contact (a 16 mm gap with the controller designed
    # for 200 mm) says where, exits 1 and leaves the previous set as it was
    assert main(["reproduce", "--plant", "coil", "--out", str(out), "--quiet",
                 *SHORT, "--set", "gap_total=0.032", "--set", "z0=0.016",
                 "--set", "z0_unloaded=0.0176"]) == 1
    err = capsys.readouterr().err
    # (the end stops are on: the run stops where one is fully compressed)
    assert re.search(r"armature reached the (upper|lower) magnet", err) and ", case " in err
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    assert not list(tmp_path.glob(".coil.emseat-*"))


def test_passive_tuned_is_tuned_on_the_coil_plant(coil_study):
    """The Wk-optimal damper is searched on the actuator the study runs: on the coil
    plant it beats the paper's passive seat (it was the untuned seat there)."""
    p, study, res = coil_study
    # measured at T_END: 0.63 of the passive seat's a_w, with 6.2 times its damping
    tuned, plain = res["passive_tuned"]["clean"], res["passive"]["clean"]
    assert tuned["acc_wk_rms"] < 0.8 * plain["acc_wk_rms"]
    assert study.results[("passive_tuned", "clean")].plant.vehicle.c_s > 2 * p.vehicle.c_s


def test_actuators_cannot_run_what_they_do_not_drive():
    from emseat_sym.errors import ParameterError
    from emseat_sym.study.simulate import build_simulator
    with pytest.raises(ParameterError, match="cannot drive ideal current sources"):
        build_simulator(runs=["ismc_bias"], actuator="ideal")
    with pytest.raises(ParameterError, match="plant = 'pwm' is not allowed"):
        build_simulator(actuator="pwm")


def test_a_coil_sweep_cell_is_the_coil_study(tmp_path, coil_study):
    """A sweep on the coil plant runs each law as the coil study does: at the nominal
    point its cells equal the study's measures, and its laws are the coil's runs."""
    from emseat_sym.study.sweep import sweep
    from emseat_sym.study.sweep_results import measure_names
    p, _, study = coil_study
    laws = ["passive", "sfc", "ismc_bias", "sfc_voltage"]
    ds = sweep(p, grid={"m_s": [p.vehicle.m_s]}, seeds=[0], laws=laws, plant="coil",
               workers=1, progress=False, plots=False, out=tmp_path / "sw")
    assert ds.attrs["plant"] == "coil" and list(ds["law"].values) == laws
    from scipy.io import loadmat     # sweep.mat: the coil's voltage design among the gains
    mat = loadmat(tmp_path / "sw" / "sweep.mat", squeeze_me=True, struct_as_record=False)
    assert mat["attrs"].plant == "coil" and mat["gains"].sfc_voltage.k3 == pytest.approx(260.0)
    assert list(mat["coords"].law) == laws
    assert loadmat(tmp_path / "sw" / "sweep.mat")["acc_rms"].shape == (1, 1, len(laws), 2)
    for law in laws:
        for case in ("clean", "disturbed"):
            for m in measure_names("coil"):       # the coil's own measures too
                got = float(ds[m].sel(law=law, case=case, m_s=p.vehicle.m_s, seed=0))
                assert got == pytest.approx(study[law][case][m], rel=1e-12, abs=1e-15), \
                    (law, case, m)
    assert "stop_hits" in ds and ds["E_battery_J"].attrs["units"] == "J"
    from emseat_sym.errors import ParameterError
    with pytest.raises(ParameterError, match="sfc_voltage.*drives another plant"):
        sweep(p, grid={"m_s": [80.0]}, laws=["sfc_voltage"], workers=1, progress=False)


def test_a_voice_coil_sweep_counts_the_end_stop_hits_the_study_counts(tmp_path):
    """With the stops moved in (19 mm from rest), the pulse drives the voice-coil seat
    into them: the sweep's CSV carries the hits, the peak stop force and the copper rise
    of each run, equal to the study's own numbers for the same settings."""
    import csv
    from emseat_sym.params import Params
    from emseat_sym.study.results import study_results
    from emseat_sym.study.simulate import run_study
    from emseat_sym.study.sweep import sweep
    p = Params().with_overrides({"t_end": 3.0, "stop_clearance": 0.06,
                                 "stop_thickness": 0.06})
    laws = ["passive", "sfc"]
    ds = sweep(p, grid={"m_s": [p.vehicle.m_s]}, seeds=[0], laws=laws,
               plant="voice_coil", workers=1, progress=False, plots=False,
               out=tmp_path / "sw")
    study = study_results(run_study(p, actuator="voice_coil"))["runs"]
    cell = dict(law="sfc", case="disturbed", m_s=p.vehicle.m_s, seed=0)
    assert int(ds["stop_hits"].sel(**cell)) >= 1
    for m in ("stop_hits", "stop_force_max_N", "acc_peak", "copper_rise_K", "E_battery_J"):
        assert float(ds[m].sel(**cell)) == pytest.approx(study["sfc"]["disturbed"][m],
                                                         rel=1e-12, abs=1e-15), m
    with open(tmp_path / "sw" / "sweep.csv", newline="") as f:
        rows = {(r["law"], r["case"]): r for r in csv.DictReader(f)}
    assert int(float(rows["sfc", "disturbed"]["stop_hits"])) == int(ds["stop_hits"].sel(**cell))
    assert "stop_force_max_N [N]" in rows["sfc", "disturbed"]
