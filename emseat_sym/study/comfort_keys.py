"""The comfort, handling and chattering keys of one run in ``results.json``.

:func:`comfort_keys` adds to each run and case of the results (next to the measures of
:mod:`emseat_sym.evaluation.metrics`) what :func:`~emseat_sym.evaluation.comfort.comfort_measures`
reports — SEAT factor, floor vibration, tire load, lift-off, travel, the ISO 2631-1
method with the value it reports, the daily VDV and its health guidance zone — and two
measures of chattering: the unweighted seat acceleration above :data:`HF_CUTOFF_HZ` and
the largest current slew max |di/dt|.

Examples
--------
>>> import numpy as np
>>> round(high_frequency_rms(np.sin(2 * np.pi * 200 * np.arange(4000) / 1000.0), 1000.0), 2)
0.71
>>> sorted(COMFORT_KEYS)[:3]
['acc_c_rms', 'acc_c_wk_rms', 'acc_hf_rms']
"""

from __future__ import annotations

from types import MappingProxyType
from typing import Mapping, NamedTuple

import numpy as np

from emseat_sym.evaluation.comfort import comfort_measures
from emseat_sym.params import VECTOR_NAMES

__all__ = ["HF_CUTOFF_HZ", "COMFORT_KEYS", "high_frequency_rms", "current_slew_max",
           "EndPositionLaw", "end_position_law", "end_position_error_mean", "comfort_keys"]

HF_CUTOFF_HZ = 50.0
"""Lower edge of the band whose unweighted acceleration measures chattering, Hz."""

COMFORT_KEYS: Mapping[str, tuple[str, str]] = MappingProxyType({
    "seat_factor_pct": ("SEAT factor, a_w(seat) / a_w(floor)", "%"),
    "acc_c_wk_rms": ("Wk-weighted floor (body) acceleration RMS", "m/s²"),
    "acc_c_rms": ("floor (body) acceleration RMS", "m/s²"),
    "tire_load_rms": ("tire dynamic load RMS", "N"),
    "tire_load_ratio": ("tire dynamic load RMS / static wheel load", "1"),
    "lift_off": ("tire lifts off", "bool"),
    "travel_used": ("largest suspension travel |z_s − z_c|", "m"),
    "travel_used_pct": ("travel used of the free travel to the nearer magnet", "%"),
    "iso_method": ("ISO 2631-1 method: rms, or rms+mtvv+vdv", ""),
    "iso_value": ("value the method reports: a_w (rms) or VDV", "m/s² or m/s^1.75"),
    "vdv_8h": ("VDV extrapolated to 8 h a day", "m/s^1.75"),
    "health_zone": ("ISO 2631-1 Annex B zone of the 8 h VDV", ""),
    "acc_hf_rms": (f"unweighted seat acceleration RMS above {HF_CUTOFF_HZ:g} Hz", "m/s²"),
    "di_dt_max": ("largest current slew max |di/dt|", "A/s"),
    "i_rms": ("RMS coil current, √mean(i_u² + i_l²)", "A"),
})
"""Key → (description, unit) of what :func:`comfort_keys` adds."""


def high_frequency_rms(x, fs: float, f_lo: float = HF_CUTOFF_HZ) -> float:
    """RMS of the part of ``x`` above ``f_lo`` Hz (FFT, Parseval; mean removed)."""
    x = np.asarray(x, dtype=float)
    X = np.fft.rfft(x - x.mean())
    f = np.fft.rfftfreq(x.size, 1.0 / fs)
    X[f < f_lo] = 0.0
    return float(np.sqrt(np.mean(np.fft.irfft(X, n=x.size) ** 2)))


def current_slew_max(i_upper, i_lower, dt: float) -> float:
    """max |di/dt| over both coils, A/s (first differences)."""
    return float(max(np.max(np.abs(np.diff(np.asarray(i, dtype=float)))) for i in
                     (i_upper, i_lower)) / dt)


class EndPositionLaw(NamedTuple):
    """What :func:`end_position_error_mean` reads of a law: numbers only, so that it can
    be kept beside a derivation's key and read without SymPy.

    ``kind`` is ``none`` (the passive seat, or a target other than ratio · z_c: no
    estimate), ``integral`` (a law with the error integral ξ) or ``feedback`` (state
    feedback v = L y_d − k1 z_s − k2 ż_s, with ``k1`` and ``k2``).
    """

    kind: str
    k1: float | None = None
    k2: float | None = None


def end_position_law(law) -> EndPositionLaw:
    """The :class:`EndPositionLaw` of a derivation's law (``law.v`` differentiated)."""
    import sympy as sp
    from emseat_sym.symbolic.symbols import SYM, XI
    if law is None or law.v == 0 or law.ratio == 0:
        return EndPositionLaw("none")
    if law.xi_next != XI:
        return EndPositionLaw("integral")
    return EndPositionLaw("feedback", -float(sp.diff(law.v, SYM["x1"])),
                          -float(sp.diff(law.v, SYM["x2"])))


def end_position_error_mean(r, params, law) -> float | None:
    """The tracking-error mean that the end position of the seat alone implies, m.

    Averaging z̈_s = v − d/m_s over the run with v = L y_d − k1 z_s − k2 ż_s (L y_d =
    k1 y_d for every state-feedback run) gives
    mean(e) = −[Δż_s/T + k2 Δz_s/T + mean(d)/m_s] / k1, and with z_s ≈ y_d = ratio z_c
    the end-position term is ≈ −(k2 ratio / k1) (z_c(T) − z_c(0)) / T. For a law with
    an integral, forward Euler makes mean(e) = (ξ(T) − ξ(0)) / T exactly, and on the
    sliding surface ξ(T) is set by where the seat ends up. None for the passive seat
    and for targets other than ratio · z_c. ``law`` is the derivation's law or its
    :class:`EndPositionLaw`.
    """
    g = law if isinstance(law, EndPositionLaw) else end_position_law(law)
    if g.kind == "none":
        return None
    T = r.t.size * params.sim.dt
    if g.kind == "integral":
        xi = r["xi"]
        e_last = r.zs[-1] - r.yd[-1]
        return float((xi[-1] + params.sim.dt * e_last - xi[0]) / T)
    dz = r.zs[-1] - r.zs[0]
    dv = r["dz_s"][-1] - r["dz_s"][0]
    return float(-(dv / T + g.k2 * dz / T + np.mean(r.d) / params.vehicle.m_s) / g.k1)


def comfort_keys(r, params, law=None) -> dict:
    """The :data:`COMFORT_KEYS` of one run result (``plant_overrides`` too where the
    run's plant differs from ``params``, and ``err_mean_end_position``,
    :func:`end_position_error_mean`, where ``law`` — the derivation's law or its
    :class:`EndPositionLaw` — is given)."""
    if getattr(r, "plant", None) is None:  # a result without its plant: no body motion
        return {}
    c = comfort_measures(r.acc, r.acc_c, r.zs, r.zc, r["z_t"], r.zr, r.plant)
    fs = 1.0 / params.sim.dt
    out = {
        "seat_factor_pct": c.seat_factor_pct, "acc_c_wk_rms": c.a_w_floor,
        "acc_c_rms": c.acc_c_rms, "tire_load_rms": c.tire_load_rms,
        "tire_load_ratio": c.tire_load_ratio, "lift_off": c.lift_off,
        "travel_used": c.travel_max, "travel_used_pct": c.travel_used_pct,
        "iso_method": c.method, "iso_value": c.a_w_seat if c.method == "rms" else c.vdv,
        "vdv_8h": c.vdv_day, "health_zone": c.health_zone_vdv,
        "acc_hf_rms": high_frequency_rms(r.acc, fs),
        "di_dt_max": current_slew_max(r["i_upper"], r["i_lower"], params.sim.dt),
        "i_rms": float(np.sqrt(np.mean(r["i_upper"] ** 2 + r["i_lower"] ** 2))),
    }
    if law is not None:
        out["err_mean_end_position"] = end_position_error_mean(r, params, law)
    if r.plant != params:
        out["plant_overrides"] = {n: r.plant.value(n) for n in VECTOR_NAMES
                                  if r.plant.value(n) != params.value(n)}
    return out
