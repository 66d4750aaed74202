"""Comfort and handling: floor vibration, SEAT factor, daily dose, tire load, travel.

What an assessment of a seat reports beyond the seat's own RMS acceleration:

* the floor (body) vibration the seat stands on, a_w(floor), and the SEAT factor
  100 · a_w(seat) / a_w(floor) in % (both Wk-weighted, ISO 2631-1): below 100 the seat
  isolates, above it amplifies;
* ISO 2631-1 §6.3's test of whether the basic (RMS) method suffices: it does not when
  MTVV / a_w > 1.5 or VDV / (a_w T^¼) > 1.75, and then MTVV and VDV are reported too;
* the dose over a working day: VDV_day = VDV (T_day / T)^¼ and the energy-equivalent
  A(8) = a_w √(T_day / 8 h), each placed against the health guidance caution zone of
  ISO 2631-1 Annex B (:data:`HGCZ_AW8`, :data:`HGCZ_VDV`);
* road holding: the tire's dynamic load k_t (z_r − z_t), its RMS against the static
  wheel load (m_s + m_c + m_t) g, and whether the tire lifts off (dynamic load below
  −static load);
* the suspension travel used, max |z_s − z_c|, against the armature's free travel to
  the nearer magnet face (min(z0, gap_total − z0) − delta_min).

Health guidance caution zone values (ISO 2631-1:1997, Annex B, Figure B.1), for an 8 h
daily exposure: a_w of 0.45 to 0.9 m/s² from the zone drawn with the fourth-power time
dependence (Eq. B.2; the square-root line of Eq. B.1 crosses 8 h at about 0.43 and
0.86 m/s²), and a VDV of 8.5 to 17 m/s^1.75. Below the zone health effects have not
been documented; within it caution is advised; above it health risks are likely.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from emseat_sym.errors import ParameterError
from emseat_sym.evaluation.iso2631 import mtvv, vdv, weighted_rms
from emseat_sym.evaluation.signals import rms
from emseat_sym.params import G_ACC, Params

__all__ = [
    "HGCZ_AW8",
    "HGCZ_AW8_SQRT",
    "HGCZ_VDV",
    "CREST_MTVV",
    "CREST_VDV",
    "seat_factor_pct",
    "health_zone",
    "ComfortMeasures",
    "comfort_measures",
]

HGCZ_AW8 = (0.45, 0.9)
"""Health guidance caution zone for a_w over 8 h (Eq. B.2 lines), m/s²."""

HGCZ_AW8_SQRT = (0.43, 0.86)
"""The same zone read from the square-root (Eq. B.1) lines at 8 h, m/s²."""

HGCZ_VDV = (8.5, 17.0)
"""Health guidance caution zone for the daily VDV, m/s^1.75."""

CREST_MTVV = 1.5
"""MTVV / a_w above which the RMS method alone may underestimate (ISO 2631-1 §6.3)."""

CREST_VDV = 1.75
"""VDV / (a_w T^¼) above which the RMS method alone may underestimate."""


def seat_factor_pct(acc_seat, acc_floor, fs: float) -> float:
    """SEAT factor, 100 · a_w(seat) / a_w(floor), % (Wk-weighted RMS of both)."""
    floor = weighted_rms(acc_floor, fs)
    if floor == 0.0:
        raise ParameterError("acc_floor has zero weighted RMS; the SEAT factor is undefined")
    return 100.0 * weighted_rms(acc_seat, fs) / floor


def health_zone(value: float, zone) -> str:
    """``below``, ``caution`` or ``above`` the caution zone ``(lower, upper)``."""
    lo, hi = zone
    return "below" if value < lo else ("caution" if value <= hi else "above")


@dataclass(frozen=True)
class ComfortMeasures:
    """Comfort and handling measures of one run (SI units; see the module notes).

    Attributes
    ----------
    a_w_seat, a_w_floor : float
        Wk-weighted RMS of seat and floor acceleration, m/s².
    acc_c_rms : float
        Unweighted RMS floor (body) acceleration, m/s².
    seat_factor_pct : float
    duration_s : float
        Record length T, s.
    mtvv, vdv : float
        Of the seat, m/s² and m/s^1.75 (Wk-weighted).
    mtvv_ratio, vdv_ratio : float
        MTVV / a_w and VDV / (a_w T^¼).
    method : str
        ``rms`` if the basic method suffices, else ``rms+mtvv+vdv``.
    exposure_h : float
        Daily exposure T_day the dose is extrapolated to, h.
    vdv_day, a_w8 : float
        VDV (T_day / T)^¼ and a_w √(T_day / 8 h).
    health_zone_vdv, health_zone_aw : str
        Against :data:`HGCZ_VDV` and :data:`HGCZ_AW8`.
    tire_load_rms, static_wheel_load : float
        N.
    tire_load_ratio : float
        tire_load_rms / static_wheel_load.
    tire_load_min : float
        Smallest dynamic load, N (lift-off if below −static_wheel_load).
    lift_off : bool
    travel_max, travel_free : float
        Largest |z_s − z_c| and the free travel to the nearer magnet, m.
    travel_used_pct : float
    """

    a_w_seat: float
    a_w_floor: float
    acc_c_rms: float
    seat_factor_pct: float
    duration_s: float
    mtvv: float
    vdv: float
    mtvv_ratio: float
    vdv_ratio: float
    method: str
    exposure_h: float
    vdv_day: float
    a_w8: float
    health_zone_vdv: str
    health_zone_aw: str
    tire_load_rms: float
    static_wheel_load: float
    tire_load_ratio: float
    tire_load_min: float
    lift_off: bool
    travel_max: float
    travel_free: float
    travel_used_pct: float

    def to_dict(self) -> dict:
        """Plain dict for results files."""
        return asdict(self)


def comfort_measures(acc_s, acc_c, z_s, z_c, z_t, z_r, params: Params,
                     exposure_h: float = 8.0) -> ComfortMeasures:
    """All comfort and handling measures of one run's traces.

    Parameters
    ----------
    acc_s, acc_c : array_like
        Seat and floor (body) acceleration, m/s², sampled at 1 / ``params.sim.dt``.
    z_s, z_c, z_t, z_r : array_like
        Seat, body, tire displacement and road height, m.
    params : Params
    exposure_h : float
        Daily exposure for the dose, h (> 0; default 8 h).
    """
    if not (isinstance(exposure_h, (int, float)) and np.isfinite(exposure_h)
            and exposure_h > 0):
        raise ParameterError(f"exposure_h = {exposure_h!r} is not allowed; allowed (0, inf) h")
    fs = 1.0 / params.sim.dt
    arrs = [np.asarray(a, dtype=float) for a in (acc_s, acc_c, z_s, z_c, z_t, z_r)]
    if len({a.shape for a in arrs}) != 1 or arrs[0].ndim != 1:
        raise ParameterError("acc_s, acc_c, z_s, z_c, z_t and z_r must be 1-D of one length")
    acc_s, acc_c, z_s, z_c, z_t, z_r = arrs
    T = acc_s.size / fs
    a_w = weighted_rms(acc_s, fs)
    a_f = weighted_rms(acc_c, fs)
    m, v = mtvv(acc_s, fs), vdv(acc_s, fs)
    mr = m / a_w
    vr = v / (a_w * T ** 0.25)
    t_day = exposure_h * 3600.0
    vdv_day = v * (t_day / T) ** 0.25
    a_w8 = a_w * np.sqrt(exposure_h / 8.0)
    veh, mg = params.vehicle, params.magnet
    load = veh.k_t * (z_r - z_t)
    static = (veh.m_s + veh.m_c + veh.m_t) * G_ACC
    travel = float(np.max(np.abs(z_s - z_c)))
    free = min(mg.z0, mg.gap_total - mg.z0) - mg.delta_min
    return ComfortMeasures(
        a_w_seat=a_w, a_w_floor=a_f, acc_c_rms=rms(acc_c),
        seat_factor_pct=100.0 * a_w / a_f, duration_s=T, mtvv=m, vdv=v,
        mtvv_ratio=mr, vdv_ratio=vr,
        method="rms" if (mr <= CREST_MTVV and vr <= CREST_VDV) else "rms+mtvv+vdv",
        exposure_h=float(exposure_h), vdv_day=vdv_day, a_w8=float(a_w8),
        health_zone_vdv=health_zone(vdv_day, HGCZ_VDV),
        health_zone_aw=health_zone(a_w8, HGCZ_AW8),
        tire_load_rms=rms(load), static_wheel_load=static,
        tire_load_ratio=rms(load) / static, tire_load_min=float(np.min(load)),
        lift_off=bool(np.min(load) < -static), travel_max=travel, travel_free=free,
        travel_used_pct=100.0 * travel / free)
