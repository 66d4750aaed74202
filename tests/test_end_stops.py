"""End stops on the hardware actuators: a hit is an event of the run, counted and
measured, not its end; the stops' energy closes the motion's balance; a run stops as
contact only where a stop is fully compressed; the paper's ideal sources carry none."""

from __future__ import annotations

import numpy as np
import pytest

import emseat_sym.runs as registry
from emseat_sym.errors import ContactError, ParameterError
from emseat_sym.params import Params
from emseat_sym.study.disturbance import disturbance_signal
from emseat_sym.study.road import road_from_params
from emseat_sym.study.simulate import build_simulator
from emseat_sym.system.actuators import get_actuator

pytestmark = pytest.mark.needs_cc

P = Params().with_overrides({"t_end": 5.0})
# a stop 14 mm from rest on the voice coil (its stroke 80 mm, the pad 65 mm thick), so
# the 800 N pulse drives the seat into it
NEAR = P.with_overrides({"stop_clearance": 0.065, "stop_thickness": 0.065})


@pytest.fixture(scope="module")
def inputs():
    t = np.arange(P.n_steps) * P.sim.dt
    return road_from_params(P).zr, disturbance_signal(P, t)


@pytest.fixture(scope="module")
def voice_coil_runs(inputs):
    """The sfc law on the voice coil under the pulse: with the near stops, with them
    off, and with the default stops (one compiled loop: the stops are run-time values)."""
    zr, d = inputs
    sim = build_simulator(NEAR, runs=("sfc",), actuator="voice_coil")
    off = NEAR.with_overrides({"end_stops": "off"})
    return sim, {"near": sim.simulate("sfc", zr, d),
                 "off": sim.simulate("sfc", zr, d, at=off),
                 "default": sim.simulate("sfc", zr, d, at=P)}


def test_the_pulse_runs_to_the_end_with_its_hits_counted(voice_coil_runs):
    """Each pulse drives the seat into the upper stop: the run goes on, and its hits,
    contact time, peak force, absorbed energy and peak acceleration are measured; with
    the stops off nothing touches the seat beyond the actuator, with the default stops
    (69 mm away) none is reached."""
    sim, r = voice_coil_runs
    act, run = sim.actuator, registry.get_run("sfc")
    m = act.measures(r["near"].y, NEAR, run)
    assert r["near"].t[-1] == pytest.approx(P.sim.t_end - P.sim.dt)
    assert m["stop_hits"] >= 2 and 0.0 < m["stop_contact_s"] < 1.0
    assert 0.0 < m["stop_compression_max_m"] < NEAR.stops.stop_thickness
    # the force is the pad's at its largest compression at least
    assert m["stop_force_max_N"] >= NEAR.stops.k_stop * m["stop_compression_max_m"] * 0.99
    assert m["stop_energy_absorbed_J"] > 0.0
    assert m["acc_peak"] == pytest.approx(float(np.max(np.abs(r["near"].acc))))
    off = r["off"]
    assert np.all(off["F_stop"] == 0.0) and off["E_stop"][-1] == 0.0
    assert np.max(off["z_s"] - off["z_c"]) > np.max(r["near"]["z_s"] - r["near"]["z_c"])
    assert "stop_hits" not in act.measures(off.y, NEAR.with_overrides(
        {"end_stops": "off"}), run)
    assert act.measures(r["default"].y, P, run)["stop_hits"] == 0
    assert np.all(r["default"]["F_stop"] == 0.0)
    # the floor feels the stops' reaction
    assert not np.allclose(r["near"].acc_c, off.acc_c)


def test_the_energy_balances_close_with_the_stops_hit(voice_coil_runs, inputs):
    """The electrical balance closes as without stops; the motion of seat, body and tire
    takes the actuator's work less what the stops dissipated and store, and the stops'
    work on the motion (the trapezoid of F_stop (ż_c − ż_s)) is their heat and elastic
    energy with the sign turned."""
    from test_energy_balance import _force_power, _motion_balance
    sim, r = voice_coil_runs
    zr, d = inputs
    y, names = r["near"].y, sim.actuator.output_names
    e = sim.actuator.energy(y, NEAR, registry.get_run("sfc"))
    assert e["relative"] < 1e-6 and e["stop_dissipated_J"] > 0.0
    row = names.index
    pa0, pa1 = _force_power(y, names)
    ps = y[row("F_stop")] * (y[row("dz_c")] - y[row("dz_s")])
    on_seat = sim.actuator.loaded(NEAR)     # the seat carries the moving coil
    change, work, residual = _motion_balance(y, names, zr, d, on_seat,
                                             (pa0 + ps[:-1], pa1 + ps[1:]))
    assert abs(residual) < 1e-3 * max(abs(change), abs(work)), (change, work)
    stops_work = float(np.sum(ps[:-1] + ps[1:]) * NEAR.sim.dt / 2)
    assert stops_work == pytest.approx(e["stop_work_J"], rel=2e-2, abs=1e-3)
    # leaving the stops out of the motion's balance would not close it
    without = _motion_balance(y, names, zr, d, on_seat, (pa0, pa1))[2]
    # (the trapezoid misses more of the 704 N coil's force, which varies within a sample,
    # than of the stops' 0.4 J: 5.7 times the residual)
    assert abs(without) > 4 * abs(residual)


def test_a_run_stops_as_contact_only_where_a_stop_is_fully_compressed():
    """A thin pad (4 mm, met 10 mm before the face) bottoms out 6 mm before it: the
    travel 73 mm is contact with the stops and not without; 70 mm, inside the pad, is
    contact with neither."""
    act = get_actuator("voice_coil")
    names = act.output_names
    thin = P.with_overrides({"stop_thickness": 0.004})
    off = thin.with_overrides({"end_stops": "off"})

    def trace(x):
        y = np.zeros((len(names), 3))
        y[names.index("z_s"), 1:] = x
        return y

    t = np.arange(3) * 1e-3
    act.check_contact(t, trace(0.070), thin)
    act.check_contact(t, trace(0.0735), off)
    with pytest.raises(ContactError):
        act.check_contact(t, trace(0.0735), thin)
    with pytest.raises(ContactError):
        act.check_contact(t, trace(0.0795), off)


def test_the_ideal_sources_carry_no_stops():
    """The paper's model keeps its plant, its outputs and its contact check: no stop
    state, ``end_stops = on`` refused by name."""
    from emseat_sym.backends.closed_loop import ideal_plant
    from emseat_sym.backends.loop_io import OUTPUT_NAMES
    ideal = get_actuator("ideal")
    assert not ideal.end_stops and ideal.output_names == OUTPUT_NAMES
    assert "E_stop" not in {q.name for q in ideal_plant().states}
    ideal.check_params(P)
    with pytest.raises(ParameterError, match="end_stops = 'on' is not allowed on the ideal"):
        ideal.check_params(P.with_overrides({"end_stops": "on"}))


@pytest.fixture(scope="module")
def coil_runs(inputs):
    """The bias drive on the coils under the pulse (2 s): the study's loop with the
    default stops, with stops 14 mm from rest, and the stop-free loop of ``generated/``."""
    from emseat_sym.backends.coil_loop import coil_loop
    zr, d = (v[:2000] for v in inputs)
    p = P.with_overrides({"t_end": 2.0})
    near = p.with_overrides({"stop_clearance": 0.185, "stop_thickness": 0.185})
    sim = build_simulator(p, runs=("ismc_bias",), actuator="coil")
    bare = coil_loop(sim.derivation.laws["ismc_bias"], p, "bias").simulate(p, zr, d)
    return sim, p, near, {"default": sim.simulate("ismc_bias", zr, d),
                          "near": sim.simulate("ismc_bias", zr, d, at=near),
                          "bare": bare}


def test_the_coils_stops_are_hit_and_out_of_reach_change_nothing(coil_runs):
    """Stops out of reach (189 mm from rest, the default) leave the coil run as the
    stop-free loop's (to rounding: one is compiled C, the other CasADi's VM); stops 14 mm from rest are hit by the pulses, the run
    goes on to its end, and both balances close."""
    from emseat_sym.backends.loop_io import COIL_OUTPUT_NAMES
    sim, p, near, r = coil_runs
    act, run = sim.actuator, registry.get_run("ismc_bias")
    for k, n in enumerate(COIL_OUTPUT_NAMES):
        ref = r["bare"][k]
        assert np.max(np.abs(r["default"][n] - ref)) <= 1e-9 * np.max(np.abs(ref)), n
    m = act.measures(r["near"].y, near, run)
    assert m["stop_hits"] >= 1 and m["stop_force_max_N"] > 100.0
    assert m["stop_energy_absorbed_J"] > 0.0 and m["acc_peak"] > act.measures(
        r["default"].y, p, run)["acc_peak"]
    e = act.energy(r["near"].y, near, run)
    assert e["relative"] < 1e-10 and e["stop_work_J"] < 0.0
    assert act.summary(near)["end_stops"]["free_travel_up_m"] == pytest.approx(0.014)
