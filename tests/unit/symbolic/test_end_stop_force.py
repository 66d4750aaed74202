"""The end stops' force, written once as expressions: a hand calculation, one-sidedness,
and the energy it stores and dissipates; their hits counted on a crafted trajectory."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp

from emseat_sym.errors import ParameterError
from emseat_sym.evaluation.end_stops import stop_events, stop_measures
from emseat_sym.params import Params
from emseat_sym.symbolic.end_stops import contact_force, loss_power, seat_stops, stored_energy
from emseat_sym.system.end_stops import contact_gap, free_travels, stop_vector, stops_on

K, C = 2e5, 3e5
q, v = sp.symbols("q v", real=True)


def test_the_stop_force_is_the_hand_calculation():
    """8 mm into the pad at 0.3 m/s: 0.008 (2e5 + 3e5 · 0.3) = 2320 N; its stored energy
    ½ 2e5 0.008² = 6.4 J; its loss (f − k q) q̇ = 3e5 · 0.008 · 0.3² = 216 W."""
    at = {q: 0.008, v: 0.3}
    assert float(contact_force(q, v, K, C).subs(at)) == pytest.approx(2320.0, rel=1e-12)
    assert float(stored_energy(q, K).subs(at)) == pytest.approx(6.4, rel=1e-12)
    assert float(loss_power(q, v, K, C).subs(at)) == pytest.approx(216.0, rel=1e-12)


def test_the_seat_stops_push_the_armature_away_from_each_face():
    """x = z_s − z_c past the upper stop's free travel pushes the seat down (F > 0), past
    the lower's up (F < 0), each the pad's force; between them nothing."""
    x, w = sp.symbols("x w", real=True)
    st = seat_stops(x, w, K, C, 0.05, 0.04)
    F = sp.lambdify((x, w), st["force"])
    assert F(0.058, 0.3) == pytest.approx(2320.0, rel=1e-12)      # 8 mm into the upper
    assert F(-0.048, -0.3) == pytest.approx(-2320.0, rel=1e-12)   # 8 mm into the lower
    assert F(0.0, 1.0) == 0.0 and F(0.049, 5.0) == 0.0 and F(-0.039, -5.0) == 0.0
    assert float(st["stored"].subs({x: -0.048, w: 0.0})) == pytest.approx(6.4)


def test_the_stop_never_pulls_and_never_makes_energy():
    """Over compressions from −20 to 20 mm and rates from −5 to 5 m/s the force is never
    negative, zero out of contact and on a fast rebound, and the loss never negative."""
    f = sp.lambdify((q, v), contact_force(q, v, K, C))
    p = sp.lambdify((q, v), loss_power(q, v, K, C))
    Q, V = np.meshgrid(np.linspace(-0.02, 0.02, 81), np.linspace(-5, 5, 101))
    force, loss = f(Q, V), p(Q, V)
    assert np.all(force >= 0.0) and np.all(force[Q <= 0] == 0.0)
    assert np.all(force[(Q > 0) & (K + C * V <= 0)] == 0.0)        # the pad left behind
    assert np.all(loss >= -1e-9)
    # continuous at the contact: 1 µm in, the force is a few tenths of a newton at most
    assert f(1e-6, 5.0) < 2.0


def test_hits_are_entries_into_contact_on_a_crafted_trajectory():
    """A trajectory that starts in contact, enters the upper stop twice more (once for two
    samples) and the lower once: four hits, six samples in contact, the largest
    compression."""
    x = np.array([0.052, 0.0, 0.051, 0.055, 0.03, 0.06, 0.0, -0.045, -0.041, 0.0])
    e = stop_events(x, 0.05, 0.04, dt=1e-3)
    assert e["stop_hits"] == 4
    assert e["stop_contact_s"] == pytest.approx(6e-3)
    assert e["stop_compression_max_m"] == pytest.approx(0.01)
    m = stop_measures(x, np.array([0.0, -3.0, 2.0]), np.array([1.0, -9.5]), 1.5, 0.05,
                      0.04, 1e-3)
    assert (m["stop_force_max_N"], m["acc_peak"], m["stop_energy_absorbed_J"]) == (
        3.0, 9.5, 1.5)
    assert stop_events(np.zeros(5), 0.05, 0.04, 1e-3)["stop_hits"] == 0


def test_the_switch_and_the_geometry():
    """``auto`` and ``on`` switch the stops on an actuator that carries them, ``off`` runs
    them with no stiffness and no damping; the free travel is the rest gap less the
    smallest gap and the clearance, and a fully compressed default pad is at the smallest
    gap (the contact check without stops)."""
    p = Params()
    assert stops_on(p, True) and not stops_on(p, False)
    off = p.with_overrides({"end_stops": "off"})
    assert not stops_on(off, True) and stop_vector(off, (0.08, 0.16, 1e-3), False)[:2] == [
        0.0, 0.0]
    up, down = free_travels(p, (0.2, 0.5, 1e-3))
    assert (up, down) == pytest.approx((0.189, 0.289))
    assert contact_gap(p, 1e-3, True) == contact_gap(p, 1e-3, False) == 1e-3
    thin = p.with_overrides({"stop_thickness": 0.004})
    assert contact_gap(thin, 1e-3, True) == pytest.approx(0.007)
    with pytest.raises(ParameterError, match="stop_clearance = 0.2 m leaves no free travel"):
        free_travels(p.with_overrides({"stop_clearance": 0.2, "stop_thickness": 0.01}),
                     (0.08, 0.16, 1e-3))
    with pytest.raises(ParameterError, match="stop_thickness = 0.02 m is thicker"):
        p.with_overrides({"stop_thickness": 0.02})
    with pytest.raises(ParameterError, match="end_stops = 'sometimes' is not allowed"):
        p.with_overrides({"end_stops": "sometimes"})
