"""design.json as a model an outside simulator can run: its numbers are the ones the
project runs, its law's state space reproduces the loop's command trace, its roads are
the check's, and the pulse check counts the end stops' hits."""

import contextlib
import dataclasses
import io
import json

import numpy as np
import pytest
from scipy.signal import sosfilt

from emseat_sym.cli import main
from emseat_sym.derivation import derive
from emseat_sym.evaluation.iso2631 import weighted_rms
from emseat_sym.params import Params
from emseat_sym.study.comfort import sizing_derivation
from emseat_sym.study.design_model import law_section
from emseat_sym.study.road import road_from_params
from emseat_sym.study.simulate import build_simulator
from emseat_sym.study.sizing_space import SPACES
from emseat_sym.study.sizing_types import QUICK_T_END


def _size(out, *extra):
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        assert main(["size", "--quick", "--json", "--quiet", "--types", "voice_coil",
                     *extra, "--out", str(out)]) == 0
    return json.loads(buf.getvalue()), json.loads((out / "design.json").read_text())


@pytest.fixture(scope="module")
def sized(tmp_path_factory):
    """A quick voice-coil search at the defaults: (result, design.json, folder)."""
    out = tmp_path_factory.mktemp("design_file") / "sizing"
    return (*_size(out), out)


@pytest.fixture(scope="module")
def design(sized):
    """The design's actuator, its parameters and the search's base."""
    _, d, _ = sized
    base = Params().with_overrides({"t_end": QUICK_T_END})
    act, p, _ = SPACES[d["actuator"]["type"]].candidate(d["geometry"], base)
    return act, p, base


def test_plant_and_actuator_are_the_numbers_the_loop_runs(sized, design):
    _, d, _ = sized
    act, p, _ = design
    lp = act.loaded(p)
    plant = d["plant"]["parameters"]
    for name in ("m_s", "m_c", "m_t", "k_s", "c_s", "k_c", "c_c", "k_t"):
        assert plant[name]["value"] == lp.value(name) and plant[name]["unit"]
    # the armature rides on the seat: m_s is the seat's 80 kg and the moving mass
    assert plant["m_s"]["value"] == pytest.approx(
        80.0 + d["actuator"]["moving_mass_kg"], rel=1e-12)
    assert d["plant"]["sample_time_s"] == 1e-3 and d["plant"]["n_steps"] == lp.n_steps
    assert d["plant"]["integration"]["step_s"] == pytest.approx(1e-4, rel=1e-12)
    assert d["plant"]["end_stops"]["on"] is True
    a = d["actuator"]
    vals = act.values(lp)
    assert {k: v["value"] for k, v in a["parameters"].items()} == vals
    assert a["force_constant_N_per_A"] == a["back_emf_V_s_per_m"] == vals["k_f"]
    assert a["resistance"]["R20_ohm"] == vals["R_vc"]
    # copper at 120 C: 1 + 0.00393 * 100
    assert a["resistance"]["R_hot_ohm"] == pytest.approx(vals["R_vc"] * 1.393, rel=1e-12)
    assert a["driver"]["V_bat_V"] == 48.0 and a["driver"]["i_max_A"] == 5.0
    # the clip that applies on this actuator is k_f i_max, not the magnets' K i_max^2/δ^2
    assert d["law"]["force_clip"]["at_rest_N"] == pytest.approx(5.0 * vals["k_f"], rel=1e-12)
    text = json.dumps(d["law"])
    assert "i_max**2" not in text and "Max(" not in text


def _replay(ss, r, k_f, i_max):
    """The current commands of the state space ``ss`` run on the trace ``r``."""
    A, B, C, D = (np.array(ss[k]) for k in "ABCD")
    x = np.array(ss["x0"])
    cmd = np.empty(r.y.shape[1])
    feedback = ss["inputs"][-1]["name"] == "F_applied"
    for k in range(cmd.size):
        u = [r["dz_s"][k], r["dz_c"][k], r["z_s"][k] - r["z_c"][k]]
        u = np.array(u + [0.0] if feedback else u)
        F = (C @ x + D @ u)[0]
        cmd[k] = min(max(F / k_f, -i_max), i_max)
        if feedback:
            u[-1] = k_f * cmd[k]
        x = A @ x + B @ u
    return cmd


def _trace(act, p, base, run):
    """The loop of ``run`` as the sizing ran it (its H2 law designed for delay)."""
    sim = dataclasses.replace(build_simulator(base, derivation=sizing_derivation(base, run),
                                              runs=[run], actuator="voice_coil"),
                              actuator=act)
    zr = road_from_params(base).zr
    return sim.simulate(run, zr, np.zeros_like(zr), at=p)


def test_the_state_space_reproduces_the_loops_command_trace(sized, design):
    _, d, _ = sized
    act, p, base = design
    ss = d["law"]["state_space"]
    assert [i["name"] for i in ss["inputs"]] == ["dz_s", "dz_c", "stroke", "F_applied"]
    assert np.array(ss["A"]).shape == (len(ss["states"]),) * 2
    assert np.array(ss["C"]).shape == (1, len(ss["states"]))
    r = _trace(act, p, base, d["law"]["run"])
    ref = r["i_vc_cmd"]
    cmd = _replay(ss, r, d["actuator"]["force_constant_N_per_A"], d["supply"]["i_max_A"])
    assert np.max(np.abs(ref)) > 0.1
    assert np.max(np.abs(cmd - ref)) <= 1e-9 * np.max(np.abs(ref))


def test_the_skyhook_laws_state_space_on_the_same_hardware(sized, design):
    # the skyhook law reads m_s and k_s: its numbers are the loaded seat's
    _, d, _ = sized
    act, p, base = design
    law = law_section(act, p, "skyhook", derive(base).laws["skyhook"])
    ss = law["state_space"]
    assert [i["name"] for i in ss["inputs"]] == ["dz_s", "dz_c", "stroke"]
    r = _trace(act, p, base, "skyhook")
    ref = r["i_vc_cmd"]
    cmd = _replay(ss, r, d["actuator"]["force_constant_N_per_A"], d["supply"]["i_max_A"])
    assert np.max(np.abs(ref)) > 0.1
    assert np.max(np.abs(cmd - ref)) <= 1e-9 * np.max(np.abs(ref))


def test_the_check_is_per_seed_on_the_roads_of_its_side_file(sized):
    xr = pytest.importorskip("xarray")
    result, d, out = sized
    assert d["road"]["profiles_file"] == "roads.nc"
    ds = xr.open_dataset(out / "roads.nc", engine="h5netcdf")
    assert ds["seed"].values.tolist() == d["road"]["seeds"] == d["check"]["seeds"]
    base = Params().with_overrides({"t_end": QUICK_T_END})
    for s in d["road"]["seeds"]:
        assert np.array_equal(ds["z_r"].sel(seed=s).values,
                              road_from_params(base.with_overrides({"seed": s})).zr)
    # the road from the method written in the file, with NumPy alone
    f, n = d["road"]["filter"], d["road"]["n_steps"]
    w = np.random.default_rng(d["road"]["seeds"][1]).standard_normal(n) * np.sqrt(
        f["noise_variance"])
    zr = np.zeros(n)
    for k in range(1, n):
        zr[k] = f["phi"] * zr[k - 1] + f["gamma"] * w[k - 1]
    assert np.allclose(zr, ds["z_r"].sel(seed=d["road"]["seeds"][1]).values,
                       rtol=0, atol=1e-12)
    assert float(ds["d"].max()) == 800.0
    rows = d["check"]["per_seed"]
    assert [r["seed"] for r in rows] == d["check"]["seeds"]
    for r in rows:
        assert r["reduction_passive_pct"] == pytest.approx(
            100 * (1 - r["a_w_active"] / r["a_w_passive"]), rel=1e-12)
        assert r["reduction_conventional_pct"] == pytest.approx(
            100 * (1 - r["a_w_active"] / r["a_w_conventional"]), rel=1e-12)
        assert r["power_W"] > 0 and 0 < r["copper_rise_K"] < 80
        e = r["energy_J"]       # the seed's energy balance closes
        assert e["E_battery_J"] == pytest.approx(
            e["E_resistive_J"] + e["E_field_change_J"] + e["E_mechanical_J"],
            rel=1e-6, abs=1e-9)
        t_run = d["plant"]["n_steps"] * d["plant"]["sample_time_s"]
        assert r["power_W"] * t_run == pytest.approx(
            e["E_battery_J"], rel=1e-12)
    assert d["road"]["pulse"]["seed"] == d["check"]["seeds"][0]
    dm = d["law"]["delay_margin"]      # the law's tolerance of computation delay
    assert dm["stable"] and 0 < dm["delay_margin_s"] < 1.0
    assert dm["one_sample_late_stable"] == (dm["delay_margin_s"] > d["law"]["sample_time_s"])
    # the sized H2 law is designed to tolerate a sample of computation delay, and the
    # linear loop says what a sample late costs: measured 0.2029 and 0.2046 m/s²
    assert d["law"]["run"] == "h2_lqg" and d["law"]["state_space"]["states"][-1] == "xh_F_lp"
    assert dm["one_sample_late_stable"] and dm["delay_margin_s"] >= d["law"]["sample_time_s"]
    assert d["law"]["design_values"]["weights"]["force_hf"] > 0
    lin = d["law"]["linear_loop"]
    assert lin["one_sample_late"]["a_w"] == pytest.approx(lin["on_time"]["a_w"], rel=0.03)
    assert lin["on_time"]["reduction_passive_pct"] == pytest.approx(
        100 * (1 - lin["on_time"]["a_w"] / lin["baseline_a_w"]["passive"]), rel=1e-12)
    own = d["law"]["delay_frontier"][0]
    assert own["weight"] == "own" and not own["one_sample_late_stable"]
    assert own["a_w_one_sample_late"] is None            # unstable: no RMS
    shares = [lim for lim in d["limits"] if lim["name"] == "supply_share"]
    assert shares and shares[0]["beyond_bound"] == (shares[0]["value"] > shares[0]["bound"])
    assert np.mean([r["reduction_passive_pct"] for r in rows]) == pytest.approx(
        d["check"]["reduction_passive_mean_pct"], rel=1e-12)
    # the seed-0 passive a_w is the search's baseline
    assert rows[0]["a_w_passive"] == result["baselines"]["passive_wk_rms"]


def test_the_clean_road_numbers_do_not_depend_on_untouched_stops(sized, design):
    _, d, _ = sized
    act, p, base = design
    run = d["law"]["run"]
    sim = dataclasses.replace(build_simulator(base, derivation=sizing_derivation(base, run),
                                              runs=[run], actuator="voice_coil"),
                              actuator=act)
    zr = road_from_params(base).zr
    on = sim.simulate(run, zr, np.zeros_like(zr), at=p)
    off = sim.simulate(run, zr, np.zeros_like(zr), at=p.with_overrides({"end_stops": "off"}))
    assert np.max(np.abs(on["z_s"] - on["z_c"])) < d["plant"]["end_stops"]["free_travel_up_m"]
    assert weighted_rms(on["acc"], 1e3) == weighted_rms(off["acc"], 1e3)
    assert weighted_rms(on["acc"], 1e3) == pytest.approx(
        d["check"]["per_seed"][0]["a_w_active"], rel=1e-12)
    # a_w as the file says: its Wk sections over the whole record, from rest
    a_w = np.sqrt(np.mean(sosfilt(np.array(d["evaluation"]["sos"]), on["acc"]) ** 2))
    assert a_w == pytest.approx(d["check"]["per_seed"][0]["a_w_active"], rel=1e-12)


def test_the_pulse_check_reports_no_stop_hit_at_the_defaults(sized):
    result, d, out = sized
    pulse = d["check"]["pulse"]
    assert pulse["end_stops_on"] is True and pulse["magnet_contact"] is False
    assert pulse["stop_hits"] == 0 and pulse["stop_force_max_N"] == 0.0
    assert pulse["acc_peak"] > 1.0 and pulse["vdv"] > 0.0
    assert "0 end-stop hits" in (out / "sizing_types.md").read_text()


def test_the_pulse_check_counts_stop_hits_when_the_stops_move_in(tmp_path):
    # 19 mm of free travel (80 mm rest gap, 1 mm smallest gap, 60 mm clearance): the
    # 800 N pulse alone deflects the 35 kN/m seat spring by 23 mm
    _, d = _size(tmp_path / "in", "--set", "stop_clearance=0.06")
    pulse = d["check"]["pulse"]
    assert d["plant"]["end_stops"]["free_travel_up_m"] == pytest.approx(0.019, rel=1e-9)
    assert pulse["magnet_contact"] is False and pulse["stop_hits"] >= 1
    assert 100.0 < pulse["stop_force_max_N"] < 5000.0
    assert 0.0 < pulse["stop_compression_max_m"] < 0.01
    assert f"{pulse['stop_hits']} end-stop hit" in (tmp_path / "in" / "sizing_types.md"
                                                    ).read_text()


def _outside(d, zr, lates) -> np.ndarray:
    """a_w (m/s²) per lateness of ``lates`` and road of ``zr`` (seed × sample), shape
    (len(lates), seeds), from the design file's numbers alone, in NumPy: the voice coil's
    seat, circuit and dead-beat driver (RK4 at each of its updates), the law's state
    space, and the command ``late`` samples late (the law's estimator told the force of
    its own command, as its code is written). Every lateness runs as rows of one pass.
    The end stops are left out: the clean road does not reach them (a test above keeps
    it so)."""
    pp = {k: v["value"] for k, v in d["plant"]["parameters"].items()}
    a = d["actuator"]
    kf, L = a["force_constant_N_per_A"], a["inductance_H"]
    R, Vb = a["parameters"]["R_vc"]["value"], a["driver"]["V_bat_V"]
    i_max, M = a["driver"]["i_max_A"], a["driver"]["updates_per_sample"]
    h = d["plant"]["sample_time_s"] / M
    ss = d["law"]["state_space"]
    A, B, C, D = (np.array(ss[k], float) for k in "ABCD")
    ms, mc, mt, ks, cs, kc, cc, kt = (pp[k] for k in ("m_s", "m_c", "m_t", "k_s", "c_s",
                                                       "k_c", "c_c", "k_t"))

    def rhs(x, u, road):
        zs, vs, zc, vc, zt, vt, i = x.T
        spring = ks * (zs - zc) + cs * (vs - vc) + kf * i
        tire = kc * (zc - zt) + cc * (vc - vt)
        return np.stack([vs, -spring / ms, vc, (spring - tire) / mc, vt,
                         (tire - kt * (zt - road)) / mt, (u - R * i - kf * (vc - vs)) / L],
                        axis=1)

    lates = [int(k) for k in lates]
    seeds = zr.shape[0]
    zr = np.vstack([zr] * len(lates))            # rows: lateness-major, then seed
    rows = np.arange(zr.shape[0])
    late_of = np.repeat(lates, seeds)
    x = np.zeros((zr.shape[0], 7))
    xl = np.zeros((zr.shape[0], A.shape[0]))
    held = np.zeros((max(lates) + 1, zr.shape[0]))   # held[j]: the command of j samples ago
    acc = np.zeros(zr.shape)
    for k in range(zr.shape[1]):
        u = np.stack([x[:, 1], x[:, 3], x[:, 0] - x[:, 2], np.zeros(len(x))], axis=1)
        cmd = np.clip((xl @ C[0] + u @ D[0]) / kf, -i_max, i_max)
        u[:, 3] = kf * cmd
        xl = xl @ A.T + u @ B.T
        held[1:] = held[:-1]
        held[0] = cmd
        i_cmd = held[late_of, rows]
        for j in range(M):
            v = np.clip(R * x[:, 6] + kf * (x[:, 3] - x[:, 1]) + L * (i_cmd - x[:, 6]) / h,
                        -Vb, Vb)
            k1 = rhs(x, v, zr[:, k])
            k2 = rhs(x + h / 2 * k1, v, zr[:, k])
            k3 = rhs(x + h / 2 * k2, v, zr[:, k])
            x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + rhs(x + h * k3, v, zr[:, k]))
            if j == 0:       # acc[k] after the sample's first update (evaluation.acc_sample)
                acc[:, k] = rhs(x, v, zr[:, k])[:, 1]
    a_w = np.sqrt(np.mean(sosfilt(np.array(d["evaluation"]["sos"]), acc, axis=1) ** 2,
                          axis=1))
    return a_w.reshape(len(lates), seeds)


def test_an_outside_simulator_finds_the_check_and_the_aim_one_sample_late(sized):
    """Re-simulated from design.json and roads.nc alone, the design gives the check's
    a_w on time, and with its force a whole sample late (a controller that reads,
    computes and writes within a sample) it keeps the aim on every seed of the check."""
    xr = pytest.importorskip("xarray")
    _, d, out = sized
    assert d["actuator"]["type"] == "voice_coil" and d["plant"]["end_stops"]["on"]
    rows = d["check"]["per_seed"]
    ds = xr.open_dataset(out / "roads.nc", engine="h5netcdf")
    zr = np.vstack([ds["z_r"].sel(seed=r["seed"]).values for r in rows])
    on_time, late = _outside(d, zr, (0, 1))
    np.testing.assert_allclose(on_time, [r["a_w_active"] for r in rows], rtol=1e-9)
    # measured on the quick roads: 79.0 % and 34.8 % below (79.7 % and 37.0 % on time)
    for a_w, r in zip(late, rows):
        assert 100 * (1 - a_w / r["a_w_passive"]) >= 60.0
        assert 100 * (1 - a_w / r["a_w_conventional"]) >= 25.0
        assert a_w == pytest.approx(r["a_w_active"], rel=0.06)
