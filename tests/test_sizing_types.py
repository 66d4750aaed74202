"""emseat size: the search over actuator type x geometry x law, its frontiers, the check
over seeds and the pulse, and the design as a file for emseat reproduce --design."""

import contextlib
import io
import json

import numpy as np
import pytest

from emseat_sym.cli import main
from emseat_sym.errors import ParameterError
from emseat_sym.evaluation.iso2631 import weighted_rms
from emseat_sym.params import Params
from emseat_sym.study.road import road_from_params
from emseat_sym.study.simulate import build_simulator
from emseat_sym.study.sizing_design import AIM_CONVENTIONAL_PCT, AIM_PASSIVE_PCT
from emseat_sym.study.sizing_design_file import DESIGN_FORMAT, load_design
from emseat_sym.study.sizing_limits import design_limits
from emseat_sym.study.comfort import sizing_derivation
from emseat_sym.study.sizing_space import SPACES
from emseat_sym.study.sizing_types import QUICK_T_END, frontier
from emseat_sym.system.actuators.designs import VoiceCoilDesign
from emseat_sym.system.actuators.voice_coil import VoiceCoil
from emseat_sym.system.workshop import Limit, binding_limit

TYPES = ("voice_coil", "hybrid")


@pytest.fixture(scope="module")
def sized(tmp_path_factory):
    """One quick search of two types written with --out; (stdout JSON, folder)."""
    out = tmp_path_factory.mktemp("size_types") / "sizing"
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        assert main(["size", "--quick", "--json", "--quiet", "--types", ",".join(TYPES),
                     "--out", str(out)]) == 0
    return json.loads(buf.getvalue()), out


def test_the_aim_is_both_reductions():
    assert (AIM_PASSIVE_PCT, AIM_CONVENTIONAL_PCT) == (60.0, 25.0)


def test_every_type_and_law_is_searched_within_the_supply_and_current(sized):
    r, _ = sized
    assert r["types"] == list(TYPES) and r["aim"] == {"passive_pct": 60.0,
                                                       "conventional_pct": 25.0}
    seen = {(c["type"], c["law"]) for c in r["candidates"]}
    assert seen == {(t, law) for t in TYPES for law in SPACES[t].quick_laws}
    assert len(r["candidates"]) == sum(len(SPACES[t].grid(quick=True)) *
                                       len(SPACES[t].quick_laws) for t in TYPES)
    bl = r["baselines"]
    for c in r["candidates"]:
        if c["wk_rms"] is None:
            continue
        # both reductions from the one a_w, on the same road
        assert c["reduction_passive_pct"] == pytest.approx(
            100 * (1 - c["wk_rms"] / bl["passive_wk_rms"]), rel=1e-12)
        assert c["reduction_conventional_pct"] == pytest.approx(
            100 * (1 - c["wk_rms"] / bl["conventional_wk_rms"]), rel=1e-12)
        if c["feasible"]:
            assert c["voltage_max_V"] <= 48.0 * (1 + 1e-9)
            assert c["current_max_A"] <= 5.0 * (1 + 1e-3)
            assert c["binds"] in {lim["name"] for lim in c["limits"]} | {"none"}
            assert all(lim["ok"] is not False for lim in c["limits"])
    # the conventional seat is well below the paper's passive seat (a soft, damped seat)
    assert 0.2 < bl["conventional_wk_rms"] / bl["passive_wk_rms"] < 0.5


def test_a_candidate_is_the_single_run_engine(sized):
    r, _ = sized
    row = next(c for c in r["candidates"] if c["type"] == "voice_coil" and c["wk_rms"])
    p = Params().with_overrides({"t_end": QUICK_T_END})
    act, _, copper = SPACES["voice_coil"].candidate(row["design"], p)
    assert copper == pytest.approx(row["copper_kg"], rel=1e-12)
    # the sizing's law: the H2 one designed to tolerate a sample of computation delay
    sim = build_simulator(p, derivation=sizing_derivation(p, row["law"]), runs=[row["law"]],
                          actuator=act)
    zr = road_from_params(p).zr
    acc = sim.simulate(row["law"], zr, np.zeros_like(zr), case="clean")["acc"]
    assert weighted_rms(acc, 1 / p.sim.dt) == pytest.approx(row["wk_rms"], rel=1e-12)
    # the family's own design (the ideal study's) on the same hardware is another law
    own = build_simulator(p, runs=[row["law"]], actuator=act).simulate(
        row["law"], zr, np.zeros_like(zr), case="clean")["acc"]
    assert weighted_rms(own, 1 / p.sim.dt) != pytest.approx(row["wk_rms"], rel=1e-3)


def test_frontiers_rise_with_cost_and_every_point_is_checked(sized):
    r, _ = sized
    assert {(f["type"], f["law"]) for f in r["frontiers"]} == {
        (c["type"], c["law"]) for c in r["candidates"]}
    for f in r["frontiers"]:
        for cost, key in (("copper", "copper_kg"), ("power", "power_W")):
            pts = f[cost]
            assert [p[key] for p in pts] == sorted(p[key] for p in pts)
            reds = [p["reduction_passive_pct"] for p in pts]
            assert reds == sorted(reds) and len(set(reds)) == len(reds)
            for p in pts:
                assert p["binds"] and "aim_met" in p["check"]
    n = len(r["check_seeds"])
    assert r["check_seeds"] == [0, 1]
    for c in r["checked"]:
        assert c["seeds"] == r["check_seeds"] and 0 <= c["seeds_aim_holds"] <= n
        assert isinstance(c["pulse_contact"], bool)
        if c["aim_met"]:
            assert c["reduction_passive_mean_pct"] >= 60.0
            assert c["reduction_conventional_mean_pct"] >= 25.0 and not c["pulse_contact"]
    assert r["aim_met"] == any(c["aim_met"] for c in r["checked"])
    assert r["best"] in r["checked"]
    assert ("is met" if r["aim_met"] else "NOT met") in r["verdict"]


def test_the_verdict_is_said_once_in_the_text_and_the_file(sized):
    """The verdict is said once, at the end, whether the aim is met or not."""
    from emseat_sym.study.sizing_types import types_text, verdict
    r, out = sized
    for text in (types_text(r), (out / "sizing_types.md").read_text()):
        assert text.count(r["verdict"]) == 1 and text.rstrip().endswith(r["verdict"])
        assert text.count("NOT met") == (0 if r["aim_met"] else 1)
    missed = {**r, "aim_met": False}              # the same search, judged as missed
    missed["verdict"] = verdict(missed)
    text = types_text(missed)
    assert "NOT met" in missed["verdict"] and text.count("NOT met") == 1
    assert text.count(missed["verdict"]) == 1 and text.rstrip().endswith(missed["verdict"])


def test_the_design_file_gives_back_its_hardware_and_law(sized):
    r, out = sized
    assert {p.name for p in out.iterdir()} >= {"design.json", "roads.nc",
                                              "sizing_types.json", "sizing_types.md"}
    d = json.loads((out / "design.json").read_text())
    b = r["best"]
    assert d["format"] == DESIGN_FORMAT and d["actuator"]["type"] == b["type"]
    assert d["geometry"] == b["design"] and d["law"]["run"] == b["law"]
    assert d["supply"] == {"V_bat_V": 48.0, "i_max_A": 5.0}
    assert d["law"]["state_space"] and {lim["name"] for lim in d["limits"]} >= {
        "supply_share", "current_share", "travel", "flux_density", "temperature_rise",
        "armature_mass", "copper_mass"}
    act, p, run = load_design(out / "design.json")
    assert act.name == b["type"] and run == b["law"]
    assert act.design.to_dict() == d["hardware"]
    assert d["check"]["reduction_passive_mean_pct"] == b["reduction_passive_mean_pct"]


def test_voice_coil_space_takes_the_inductance_from_the_pot_it_makes():
    d0 = VoiceCoilDesign()
    v = {"B_gap": d0.B_gap / 2, "d_vc": 2 * d0.d_vc, "N_vc": 2 * d0.N_vc,
         "wire_area_vc": 2 * d0.wire_area_vc}
    act, p, copper = SPACES["voice_coil"].candidate(v, Params())
    # the design's own pot and magnet, nothing scaled from another design's
    assert act.design.L_vc == VoiceCoilDesign(**v).L_vc
    assert act.design.magnet_length == VoiceCoilDesign(**v).magnet_length
    assert copper == pytest.approx(act.hardware(p).copper_mass_kg, rel=1e-12)
    assert copper > 4 * VoiceCoil(d0).hardware(p).copper_mass_kg   # about d N A_w
    assert act.design.k_f == pytest.approx(2 * d0.k_f)         # B d N
    assert isinstance(act, VoiceCoil) and p == Params()


def test_coil_space_is_k_from_turns_and_pole_area():
    act, p, copper = SPACES["coil"].candidate(
        {"gap_m": 0.03, "pole_area_m2": 0.01, "N_turns": 800.0, "wire_area": 2e-6}, Params())
    assert p.magnet.K == pytest.approx(4e-7 * np.pi * 800.0 ** 2 * 0.01 / 4, rel=1e-6)
    assert p.pole_area == pytest.approx(0.01) and p.magnet.z0 == 0.03
    assert p.winding.resistance == "wire" and p.driver.i_bias == pytest.approx(2.5)
    assert copper == pytest.approx(act.hardware(p).copper_mass_kg)


def test_frontier_keeps_the_cheapest_improving_designs():
    rows = [{"feasible": True, "reduction_passive_pct": red, "copper_kg": kg}
            for red, kg in ((50.0, 1.0), (40.0, 2.0), (70.0, 3.0), (65.0, 0.5))]
    rows.append({"feasible": False, "reduction_passive_pct": 90.0, "copper_kg": 0.1})
    assert [(x["copper_kg"], x["reduction_passive_pct"]) for x in frontier(rows, "copper_kg")] \
        == [(0.5, 65.0), (3.0, 70.0)]


def test_limits_name_the_one_that_binds():
    act = SPACES["voice_coil"].candidate({"B_gap": 0.8, "d_vc": 0.1, "N_vc": 300.0,
                                          "wire_area_vc": 1.5e-6}, Params())[0]
    lims = design_limits(act, Params(), {"saturation_frac": 0.0, "at_i_max_frac": 0.03,
                                         "stroke_max_m": 0.0395, "voltage_max_V": 20.0,
                                         "current_max_A": 5.0, "contact": False})
    by = {lim.name: lim for lim in lims}
    assert by["travel"].value == pytest.approx(0.0395 / 0.079) and by["travel"].ok
    # the workshop's checks of the hardware are among them (the default voice coil's
    # centre pole is far beyond B_sat, and binds)
    assert not by["flux_density"].ok and by["temperature_rise"].ok is None
    # 0.8 T through its 0.1 m coil's gap: its pole could not carry it (8.8 times
    # B_sat), nor could any magnet of that pole's face make it (9.1 times the 0.088 T
    # it gives at most)
    assert not by["magnet_load_line"].ok
    assert by["current_share"].ok and binding_limit(lims) == "magnet_load_line"
    wide = SPACES["voice_coil"].candidate({"B_gap": 0.3, "d_vc": 0.3, "N_vc": 300.0,
                                           "wire_area_vc": 1.5e-6}, Params())[0]
    lims = design_limits(wide, Params(), {"saturation_frac": 0.0, "at_i_max_frac": 0.03,
                                          "stroke_max_m": 0.0395, "voltage_max_V": 20.0,
                                          "current_max_A": 5.0, "contact": False,
                                          "E_resistive_J": 100.0})
    assert all(lim.ok for lim in lims) and binding_limit(lims) == "current_share"
    hit = design_limits(act, Params(), {"contact": True})
    assert not {lim.name: lim for lim in hit}["travel"].ok
    assert binding_limit((Limit("a", 1.0, 2.0, "1", True, ""),
                          Limit("b", 0.3, 0.1, "1", True, ""))) == "b"


@pytest.mark.parametrize("argv, word", [
    (["size", "--types", "pwm"], "--types"), (["size", "--laws", "nope"], "--laws"),
    (["size", "--types", "coil", "--laws", "ismc"], "--laws"),
    (["size", "--budget", "5"], "--tracking"), (["size", "--check-seeds", "0"], "--check-seeds"),
    (["size", "--tracking", "--types", "coil"], "--types"),
])
def test_bad_size_input_is_one_line_exit_2_and_writes_nothing(tmp_path, capsys, argv, word):
    out = tmp_path / "s"
    assert main([*argv, "--quick", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and word in err
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("content, word", [
    (None, "no such file"), ("{", "not JSON"), ('{"format": "x"}', "not a design file"),
    ('{"format": "emseat-design/1", "actuator": "voice_coil"}', "older design file"),
    ('{"format": "emseat-design/2", "actuator": {"type": "pwm"}}', "actuator"),
    ('{"format": "emseat-design/2", "actuator": {"type": "voice_coil"}, "law": {"run": "ismc_bias"}}',
     "law run"),
    ('{"format": "emseat-design/2", "actuator": {"type": "voice_coil"}, "law": {"run": "h2_lqg"},'
     ' "geometry": {"N_vc": -3, "wire_area_vc": 1e-6}}', "geometry"),
    ('{"format": "emseat-design/2", "actuator": {"type": "voice_coil"}, "law": {"run": "h2_lqg"},'
     ' "geometry": {"B_gap": 0.3, "d_vc": 0.3, "N_vc": -3, "wire_area_vc": 1e-6}}',
     "geometry"),
    # the tracking search's result: it writes no design file, and says what does
    ('{"run": "ismc_bias", "what_it_takes": {}, "best": {}}',
     "tracking search, not a design file; emseat size --tracking writes no design.json"),
    ('{"run": "ismc_bias", "what_it_takes": {}}', "--types coil --laws ismc_bias --out DIR"),
    ('{"checked": [], "best": null, "aim_met": false}',
     "result of the sizing, not a design file; give the design.json"),
])
def test_bad_design_file_is_one_line_exit_2_before_any_work(tmp_path, capsys, content, word):
    path = tmp_path / "design.json"
    if content is not None:
        path.write_text(content)
    out = tmp_path / "out"
    assert main(["reproduce", "--design", str(path), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and word in err and "--design" in err
    assert not out.exists()
    with pytest.raises(ParameterError, match=word):
        load_design(path)


def test_design_and_plant_together_are_refused(tmp_path, capsys):
    assert main(["reproduce", "--design", str(tmp_path / "d.json"), "--plant", "coil",
                 "--out", str(tmp_path / "o")]) == 2
    assert "--plant" in capsys.readouterr().err


def test_reproduce_design_runs_the_sized_hardware_and_law(sized, tmp_path):
    r, out = sized
    d = json.loads((out / "design.json").read_text())
    study = tmp_path / "study"
    assert main(["reproduce", "--design", str(out / "design.json"), "--set",
                 f"t_end={QUICK_T_END:g}", "--quiet", "--out", str(study)]) == 0
    res = json.loads((study / "results.json").read_text())
    assert res["plant"] == d["actuator"]["type"]
    assert res["plant_info"]["design"] == d["hardware"]
    # the study's run of the design's law is the search's candidate on the same road
    row = next(c for c in r["candidates"] if c["type"] == d["actuator"]["type"]
               and c["law"] == d["law"]["run"] and c["design"] == d["geometry"])
    wk = res["runs"][d["law"]["run"]]["clean"]["acc_wk_rms"]
    assert wk == pytest.approx(row["wk_rms"], rel=1e-9)
    report = (study / "report.md").read_text()
    assert "Its hardware: B_gap = " in report
    # the design file it ran, the sizing's claims and this run's, judged alike
    rec = res["design"]
    assert rec["file"] == str((out / "design.json").resolve())
    assert (rec["type"], rec["law"], rec["geometry"]) == (
        d["actuator"]["type"], d["law"]["run"], d["geometry"])
    claimed, found, check = rec["claimed"], rec["found"], d["check"]
    for k in ("seeds", "reduction_passive_mean_pct", "reduction_conventional_mean_pct",
              "seeds_aim_holds", "aim_met", "binds"):
        assert claimed[k] == check[k]
    assert claimed["pulse"] == check["pulse"]["verdict"]
    assert claimed["t_end_s"] == pytest.approx(QUICK_T_END) == found["t_end_s"]
    seed0 = check["per_seed"][0]
    assert found["seeds"] == [0] == [seed0["seed"]] and found["run"] == d["law"]["run"]
    assert found["a_w"] == pytest.approx(wk, rel=1e-12)
    for k in ("a_w_passive", "a_w_conventional"):   # the paper's seats, no armature
        assert found[k] == pytest.approx(seed0[k], rel=1e-9)
    assert found["a_w_passive"] > res["runs"]["passive"]["clean"]["acc_wk_rms"] * 1.01
    for k in ("reduction_passive_pct", "reduction_conventional_pct"):
        assert found[k] == pytest.approx(seed0[k], abs=1e-6)
    assert found["binds"] == seed0["binds"] and found["within_limits"] == seed0["feasible"]
    assert found["pulse"] == check["pulse"]["verdict"]
    assert found["aim_holds"] == claimed["per_seed"][0]["aim_holds"]
    assert "## The sized design" in report and f"`{rec['file']}`" in report
    assert "Sizing: mean over seeds 0–1, 4 s of road" in report
    assert "This run: seed 0, 4 s of road" in report
    assert f"| {check['reduction_passive_mean_pct']:.2f} | {seed0['reduction_passive_pct']:.2f}" \
           f" | {found['reduction_passive_pct']:.2f} |" in report
    assert "On seed 0 this run agrees with the sizing's own numbers" in report


def test_reproduce_design_over_the_sizings_seeds_finds_its_means(sized, tmp_path):
    """With --seeds N (the check's seeds) the design's law runs on each as the sizing's
    check ran it: the same means, seeds reaching the aim and verdict."""
    r, out = sized
    check = json.loads((out / "design.json").read_text())["check"]
    study = tmp_path / "study"
    # one figure: the paper's set of a design's study is drawn by the test above
    assert main(["reproduce", "--design", str(out / "design.json"), "--set",
                 f"t_end={QUICK_T_END:g}", "--seeds", str(len(check["seeds"])), "--quiet",
                 "--figures", "fig14_acceleration_clean", "--out", str(study)]) == 0
    many = json.loads((study / "results.json").read_text())["design"]["found_seeds"]
    assert many["seeds"] == check["seeds"] == [0, 1]
    for k in ("reduction_passive_mean_pct", "reduction_conventional_mean_pct"):
        assert many[k] == pytest.approx(check[k], abs=1e-6)
    for k in ("seeds_aim_holds", "aim_met", "binds", "pulse_contact"):
        assert many[k] == check[k]
    assert many["pulse"] == check["pulse"]["verdict"]
    assert "This run: mean over seeds 0–1, 4 s of road" in (study / "report.md").read_text()
    assert sorted(p.name for p in study.glob("*.png")) == ["fig14_acceleration_clean.png"]


def test_the_result_says_what_tolerating_delay_costs(sized):
    """The chosen H2 design's law tolerates two samples of delay on its design model and
    the text names the cost against the family's own design, which does not tolerate one."""
    r, out = sized
    info = r["h2_delay"]
    assert r["best"]["law"] == "h2_lqg" and info["samples"] == 2.0
    own, *rest = info["frontier"]
    used = next(x for x in rest if x["force_hf"] == info["weights"]["force_hf"])
    assert own["weight"] == "own" and not own["one_sample_late_stable"]
    assert own["reduction_passive_pct_one_sample_late"] is None
    assert used["one_sample_late_stable"] and used["delay_margin_s"] >= 1e-3
    assert used["reduction_passive_pct"] == pytest.approx(own["reduction_passive_pct"],
                                                          abs=0.5)
    text = (out / "sizing_types.md").read_text()
    assert "designed to tolerate computation delay" in text and "one sample late unstable" in text

