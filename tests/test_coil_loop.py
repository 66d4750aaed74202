"""The coil-plant closed loop: ideal-current limit, energy balance, contact, drives."""

import functools

import numpy as np
import pytest

from emseat_sym.backends.closed_loop import closed_loop
from emseat_sym.backends.loop_io import param_vector
from emseat_sym.backends.loop_io import initial_state as ideal_state
from emseat_sym.backends.coil_loop import OUTPUT_NAMES, STATE_NAMES, coil_loop
from emseat_sym.backends.loop_io import coil_initial_state as initial_state
from emseat_sym.backends.loop_io import coil_resistance, energy_balance
from emseat_sym.system import get_actuator
from emseat_sym.derivation import derive
from emseat_sym.errors import ContactError, ParameterError
from emseat_sym.params import Params
from emseat_sym.runs import find_run
from emseat_sym.study.road import road_from_params

ROW = OUTPUT_NAMES.index


@functools.lru_cache(maxsize=None)
def derivation(t_end):
    return derive(Params().with_overrides({"t_end": t_end}))


def road(p):
    r = road_from_params(p)
    return r.zr, np.zeros_like(r.zr)


def test_ideal_limit_reproduces_the_ideal_current_run():
    p = Params().with_overrides({"t_end": 3.0, "V_bat": 1e9, "resistance": "given",
                                 "R_coil": 0.0})
    law = derivation(3.0).laws[find_run("sfc", "paper").name]
    zr, d = road(p)
    Y = coil_loop(law, p, "current", substeps=50).simulate(p, zr, d)
    _, Yi = closed_loop(law, p.sim.dt).run(p.n_steps)(
        ideal_state(), np.vstack([zr, d]), param_vector(p), param_vector(p))
    Yi = np.array(Yi)
    rms = lambda a: float(np.sqrt(np.mean(a ** 2)))  # noqa: E731
    assert rms(Y[ROW("acc")]) == pytest.approx(rms(Yi[7]), rel=1e-3)
    assert np.max(np.abs(Y[ROW("z_s")] - Yi[0])) < 1e-3 * np.max(np.abs(Yi[0]))
    assert np.max(Y[ROW("sat_frac")]) == 0.0


@pytest.mark.parametrize("drive", ["current", "bias", "voltage"])
def test_energy_balance_closes(drive):
    p = Params().with_overrides({"t_end": 1.0, "resistance": "given", "R_coil": 3.0,
                                 "V_bat": 400.0})
    law = derivation(1.0).laws[find_run("sfc", "derived").name]
    zr, d = road(p)
    x0 = initial_state(p, drive)
    Y = coil_loop(law, p, drive, substeps=10).simulate(p, zr, d, x0=x0)
    bal = energy_balance(Y[:len(STATE_NAMES), -1], x0, p)
    assert bal["E_R_J"] > 0 and abs(bal["E_bat_J"]) > 0
    assert bal["relative"] < 1e-6
    assert np.all(Y[ROW("i_upper")] >= -1e-9) and np.all(Y[ROW("i_lower")] >= -1e-9)
    assert np.all(np.abs(Y[ROW("u_upper")]) <= 400.0 + 1e-9)


def test_freewheel_driver_never_applies_a_negative_voltage():
    p = Params().with_overrides({"t_end": 1.0, "drive": "freewheel"})
    law = derivation(1.0).laws[find_run("sfc", "derived").name]
    zr, d = road(p)
    Y = coil_loop(law, p, "current", substeps=5).simulate(p, zr, d)
    assert np.min(Y[ROW("u_lower")]) >= 0.0 and np.min(Y[ROW("u_upper")]) >= 0.0
    assert np.max(Y[ROW("u_lower")]) <= 48.0 + 1e-12
    assert coil_resistance(p) == pytest.approx(1.72e-8 * 1e4 * 2.6 / 1e-6)


def test_armature_contact_is_detected():
    p = Params().with_overrides({"t_end": 0.5, "z0": 0.01, "gap_total": 0.02,
                                 "z0_unloaded": 0.011})
    law = derivation(0.5).laws[find_run("passive").name]
    zr = np.zeros(p.n_steps)
    d = np.full(p.n_steps, 800.0)  # 800 N down: 23 mm of spring travel, 10 mm of gap
    Y = coil_loop(law, p, "current", substeps=1).simulate(p, zr, d)
    with pytest.raises(ContactError) as err:
        get_actuator("coil").check_contact(np.arange(p.n_steps) * p.sim.dt, Y, p)
    assert err.value.magnet == "lower" and 0.0 < err.value.t < 0.5


def test_unknown_drive_is_refused():
    with pytest.raises(ParameterError, match="drive"):
        coil_loop(derivation(1.0).laws[find_run("passive").name], Params(), "pwm")
