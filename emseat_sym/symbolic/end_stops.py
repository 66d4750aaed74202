"""The elastomer end stops as expressions: a one-sided Hunt–Crossley contact per stop.

A stop compressed by q (m) at the rate q̇ (m/s) pushes the armature away from its magnet
face with

    f = max(q, 0) · max(k + c q̇, 0)                      (N, never negative)

(Hunt & Crossley 1975, linear in the compression): no force before contact, none that
pulls, the damping c q q̇ acting only while compressed and growing with it, so the force
is continuous at the contact and never tensile (on a fast rebound, where k + c q̇ < 0,
the pad leaves the armature: f = 0). Its stored elastic energy is ½ k max(q, 0)² and
the power it dissipates is the power it takes in less the rate of that energy,
(f − k max(q, 0)) q̇ ≥ 0.

Between seat and body the two stops act on the relative travel x = z_s − z_c (the
upper gap is δ_u = z0 + z_c − z_s, Eq. 10): the upper stop is met once x exceeds its free
travel x_up, the lower once −x exceeds x_down. :func:`seat_stops` gives their force in the
seat's convention (F positive downward on the seat, its reaction on the body), whose
power F (ż_c − ż_s) is what the seat and the body receive.

Examples
--------
>>> import sympy as sp
>>> q, v = sp.symbols("q v", real=True)
>>> contact_force(q, v, 2e5, 3e5).subs({q: 0.005, v: 0.2})
1300.00000000000
>>> contact_force(q, v, 2e5, 3e5).subs({q: -0.005, v: 0.2})
0
>>> contact_force(q, v, 2e5, 3e5).subs({q: 0.005, v: -1.0})
0
"""

from __future__ import annotations

import sympy as sp

__all__ = ["STOP_PARAMETERS", "contact_force", "stored_energy", "loss_power",
           "seat_stops"]

STOP_PARAMETERS = (
    ("k_stop", "N/m", "stiffness of each end stop"),
    ("c_stop", "N s/m^2", "Hunt-Crossley damping of each end stop"),
    ("x_stop_up", "m", "free travel z_s - z_c before the upper magnet's stop"),
    ("x_stop_down", "m", "free travel z_c - z_s before the lower magnet's stop"),
)
"""The stops' run-time parameters in a loop: name, unit, description."""


def contact_force(q, q_dot, k, c):
    """The stop's force for compression ``q`` and its rate ``q_dot``, N (≥ 0)."""
    return sp.Max(q, 0) * sp.Max(k + c * q_dot, 0)


def stored_energy(q, k):
    """The pad's elastic energy ½ k max(q, 0)², J."""
    return k * sp.Max(q, 0) ** 2 / 2


def loss_power(q, q_dot, k, c):
    """The power the pad dissipates, (f − k max(q, 0)) q̇, W (≥ 0)."""
    return (contact_force(q, q_dot, k, c) - k * sp.Max(q, 0)) * q_dot


def seat_stops(x, v, k, c, x_up, x_down) -> dict:
    """Both stops on the relative travel ``x`` = z_s − z_c and its rate ``v``.

    Returns ``force`` (N, positive downward on the seat: the upper stop pushes the seat
    down, away from the upper magnet), ``loss`` (W, dissipated by both) and ``stored``
    (J, both pads' elastic energy).
    """
    pads = ((x - x_up, v), (-x - x_down, -v))
    f_up, f_lo = (contact_force(q, dq, k, c) for q, dq in pads)
    return {"force": f_up - f_lo,
            "loss": sum(loss_power(q, dq, k, c) for q, dq in pads),
            "stored": sum(stored_energy(q, k) for q, _ in pads)}
