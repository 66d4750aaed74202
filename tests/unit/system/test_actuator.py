"""The feasibility audit against an independent finite difference of the flux linkage."""

import numpy as np
import pytest

from emseat_sym.evaluation.actuator import (audit_run, flux_difference_voltages,
                                            required_voltages)
from emseat_sym.params import Params


def traces(n=2000, dt=1e-3, seed=1):
    rng = np.random.default_rng(seed)
    t = np.arange(n) * dt
    z_c = 0.01 * np.sin(2 * np.pi * 1.3 * t)
    z_s = 0.004 * np.sin(2 * np.pi * 2.1 * t + 0.3)
    F = 600 * np.sin(2 * np.pi * 3.0 * t) + 50 * rng.standard_normal(n)
    d_up = 0.2 + z_c - z_s
    i_l = np.where(F > 0, (0.4 - d_up) * np.sqrt(np.abs(F) / 12.0), 0.0)
    i_u = np.where(F < 0, d_up * np.sqrt(np.abs(F) / 12.0), 0.0)
    return z_s, z_c, np.minimum(i_u, 5.0), np.minimum(i_l, 5.0), dt


@pytest.mark.parametrize("R", [0.0, 7.5])
def test_parts_add_up_to_the_flux_difference(R):
    z_s, z_c, i_u, i_l, dt = traces()
    p = Params()
    v = required_voltages(z_s, z_c, i_u, i_l, dt, p, R)
    fd = flux_difference_voltages(z_s, z_c, i_u, i_l, dt, p, R)
    for name in ("upper", "lower"):
        parts = v[name]["inductive"] + v[name]["motional"] + v[name]["resistive"]
        np.testing.assert_allclose(parts, fd[name], rtol=1e-9, atol=1e-9)
        np.testing.assert_allclose(v[name]["total"], fd[name], rtol=1e-9, atol=1e-9)


def test_motional_part_at_constant_current():
    # i = 1 A held, gap opening at 0.1 m/s: u = i dL/dt = -2K i/delta^2 * ddelta/dt.
    n, dt = 101, 1e-3
    z_s = -0.1 * np.arange(n) * dt  # seat moves down: upper gap opens
    z_c = np.zeros(n)
    i_u = np.ones(n)
    v = required_voltages(z_s, z_c, i_u, np.zeros(n), dt, Params(), 0.0)["upper"]
    delta = 0.2 - z_s
    expected = -2 * 12.0 / (delta[1:] * delta[:-1]) * 0.1
    np.testing.assert_allclose(v["motional"], expected, rtol=1e-9)
    assert np.all(v["inductive"] == 0.0)


def test_audit_keys_and_verdict():
    z_s, z_c, i_u, i_l, dt = traces()
    a = audit_run(z_s, z_c, i_u, i_l, dt, Params(), R=0.0)
    for key in ("voltage_p50_V", "voltage_p99_V", "voltage_max_V", "frac_above_V_bat",
                "field_energy_max_J", "field_energy_mean_J", "feasible"):
        assert key in a
    assert a["voltage_p50_V"] <= a["voltage_p99_V"] <= a["voltage_max_V"]
    assert a["feasible"] is False and a["frac_above_V_bat"] > 0.5
    zero = np.zeros_like(z_s)
    quiet = audit_run(z_s, z_c, zero, zero, dt, Params(), R=0.0)
    assert quiet["feasible"] is True and quiet["voltage_max_V"] == 0.0
    # Field energy: 1/2 L i^2 with L = 2K/delta.
    one = audit_run(np.zeros(3), np.zeros(3), np.ones(3), zero[:3], dt, Params(), R=0.0)
    assert one["field_energy_max_J"] == pytest.approx(0.5 * 120.0)
