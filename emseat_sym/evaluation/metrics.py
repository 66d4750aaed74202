"""Measures of a run: RMS, tracking error statistics, energy, reduction, and all of them at once.

The signal basics live in :mod:`emseat_sym.evaluation.signals` and the ISO 2631-1
weighted values in :mod:`emseat_sym.evaluation.iso2631`; :mod:`emseat_sym.evaluation`
offers them and this module's measures in one import.

Examples
--------
>>> import numpy as np
>>> from emseat_sym.evaluation import rms, wk_magnitude
>>> fs = 1000.0
>>> t = np.arange(0, 20, 1 / fs)
>>> acc = np.sin(2 * np.pi * 5.0 * t)
>>> round(rms(acc), 4)
0.7071
>>> round(float(wk_magnitude(5.0)), 3)
1.039
"""

from __future__ import annotations

import math
import numbers
from dataclasses import asdict, dataclass, field

import numpy as np

from emseat_sym.errors import ParameterError
from emseat_sym.evaluation.iso2631 import mtvv, vdv, weighted
from emseat_sym.evaluation.signals import as_signal, crest_factor, peak, rms, same_length
from emseat_sym.paramspec import require_positive

__all__ = [
    "error_stats",
    "mean_power",
    "energy_per_hour",
    "reduction_pct",
    "RunMeasures",
    "measure_run",
]


# --------------------------------------------------------------------------- other measures
def error_stats(zs, yd) -> tuple[float, float]:
    """Mean and population variance of the tracking error ``e = zs - yd``.

    Parameters
    ----------
    zs : array_like
        Seat displacement, m.
    yd : array_like
        Reference (desired) seat displacement, m, same length.

    Returns
    -------
    mean : float
        Mean error, m.
    variance : float
        Population variance (``numpy.var``, divisor N), m².

    Raises
    ------
    ParameterError
        On invalid or mismatched signals.

    Examples
    --------
    >>> error_stats([1.0, 2.0, 3.0], [0.0, 0.0, 0.0])
    (2.0, 0.6666666666666666)
    """
    z = as_signal(zs, "zs")
    y = as_signal(yd, "yd")
    same_length(z, y, "zs", "yd")
    e = z - y
    return float(np.mean(e)), float(np.var(e))


def _currents(i_upper, i_lower):
    iu = as_signal(i_upper, "i_upper")
    il = as_signal(i_lower, "i_lower")
    same_length(iu, il, "i_upper", "i_lower")
    return iu, il


def mean_power(i_upper, i_lower, V_bat: float) -> float:
    """Mean electrical power drawn from the battery, ``V_bat × mean(i_upper + i_lower)``.

    Parameters
    ----------
    i_upper, i_lower : array_like
        Coil currents of the upper and lower magnet, A, on the same uniform time grid.
    V_bat : float
        Battery voltage, V.

    Returns
    -------
    float
        Power, W.

    Raises
    ------
    ParameterError
        On invalid or mismatched currents or a non-positive voltage.

    Examples
    --------
    >>> mean_power([1.0, 3.0], [0.0, 0.0], 48.0)
    96.0
    """
    iu, il = _currents(i_upper, i_lower)
    v = require_positive("V_bat", V_bat, " V")
    return float(v * np.mean(iu + il))


def energy_per_hour(i_upper, i_lower, V_bat: float) -> float:
    """Energy for one hour of driving, ``V_bat × mean(i_upper + i_lower) × 3600 s``.

    This is the paper's estimate from the battery voltage and the mean coil current
    (Sec. 5.2), not the resistive I²R loss in the coils nor the mechanical work.

    Parameters
    ----------
    i_upper, i_lower : array_like
        Coil currents of the upper and lower magnet, A.
    V_bat : float
        Battery voltage, V.

    Returns
    -------
    float
        Energy per hour, J.

    Raises
    ------
    ParameterError
        On invalid or mismatched currents or a non-positive voltage.

    Examples
    --------
    >>> energy_per_hour([1.0, 1.0], [0.0, 1.0], 48.0)
    259200.0
    """
    return mean_power(i_upper, i_lower, V_bat) * 3600.0


def reduction_pct(value: float, reference: float) -> float:
    """Reduction against a reference, ``100 (1 - value / reference)``, in %.

    Parameters
    ----------
    value : float
        Measure of the run (any unit).
    reference : float
        Same measure of the reference run (e.g. passive), non-zero.

    Returns
    -------
    float
        Reduction, % (negative when ``value`` exceeds ``reference``).

    Raises
    ------
    ParameterError
        If either is not finite or ``reference`` is zero.

    Examples
    --------
    >>> reduction_pct(0.75, 1.0)
    25.0
    """
    for name, v in (("value", value), ("reference", reference)):
        if isinstance(v, bool) or not isinstance(v, numbers.Real) or not math.isfinite(v):
            raise ParameterError(f"{name} = {v!r} is not a finite number")
    if reference == 0.0:
        raise ParameterError("reference = 0.0 is not allowed; it must be non-zero")
    return 100.0 * (1.0 - float(value) / float(reference))


# --------------------------------------------------------------------------- a run
@dataclass(frozen=True)
class RunMeasures:
    """Measures of one simulated run.

    Attributes
    ----------
    acc_rms : float
        RMS seat acceleration, m/s².
    acc_reduction_pct : float
        Reduction of ``acc_rms`` against the reference run, % (0.0 without reference).
    acc_wk_rms : float
        ISO 2631-1 Wk-weighted RMS seat acceleration a_w, m/s².
    vdv : float
        Wk-weighted vibration dose value, m/s^1.75.
    err_mean : float
        Mean tracking error ``zs - yd``, m.
    err_var : float
        Population variance of the tracking error, m².
    i_upper_max, i_lower_max : float
        Largest absolute current of the upper / lower magnet, A.
    energy_J_per_h : float
        The paper's energy estimate for one hour, J (see :func:`energy_per_hour`).
    mtvv : float
        Maximum transient vibration value (Wk, 1 s running RMS), m/s².
    crest_factor : float
        Crest factor of the Wk-weighted acceleration, 1 (ISO 2631-1 asks for VDV and
        MTVV beside a_w when it exceeds 9).
    """

    # The one declaration of these measures: each field's description and SI unit feed
    # results.json's records, its schema, measures.csv, the report and the sweep's units.
    acc_rms: float = field(metadata={"description": "seat acceleration RMS",
                                     "unit": "m/s²"})
    acc_reduction_pct: float = field(metadata={
        "description": "acceleration RMS reduction vs {reference}", "unit": "%"})
    acc_wk_rms: float = field(metadata={
        "description": "Wk-weighted acceleration RMS (ISO 2631-1)", "unit": "m/s²"})
    vdv: float = field(metadata={"description": "vibration dose value (ISO 2631-1, Wk)",
                                 "unit": "m/s^1.75"})
    err_mean: float = field(metadata={"description": "tracking error mean", "unit": "m"})
    err_var: float = field(metadata={"description": "tracking error variance",
                                     "unit": "m²"})
    i_upper_max: float = field(metadata={"description": "largest upper-magnet current",
                                         "unit": "A"})
    i_lower_max: float = field(metadata={"description": "largest lower-magnet current",
                                         "unit": "A"})
    energy_J_per_h: float = field(metadata={
        "description": "energy per hour (paper's estimate)", "unit": "J"})
    mtvv: float = field(metadata={
        "description": "maximum transient vibration value (ISO 2631-1, Wk, 1 s)",
        "unit": "m/s²"})
    crest_factor: float = field(metadata={
        "description": "crest factor of the Wk-weighted acceleration", "unit": "1"})

    def to_dict(self) -> dict[str, float]:
        """Plain ``{name: value}`` dict (SI units) for results files."""
        return {k: float(v) for k, v in asdict(self).items()}


def measure_run(acc, zs, yd, i_upper, i_lower, dt: float, V_bat: float,
                acc_rms_reference: float | None = None) -> RunMeasures:
    """Compute every measure of a run sampled on a uniform grid.

    Parameters
    ----------
    acc : array_like
        Seat acceleration, m/s².
    zs, yd : array_like
        Seat displacement and its reference, m, same length.
    i_upper, i_lower : array_like
        Magnet currents, A, same length.
    dt : float
        Sample period, s (1/dt must exceed 250 Hz for the Wk filter).
    V_bat : float
        Battery voltage, V.
    acc_rms_reference : float, optional
        RMS seat acceleration of the reference (passive) run, m/s²; without it the
        reduction is reported as 0.0.

    Returns
    -------
    RunMeasures

    Raises
    ------
    ParameterError
        On any invalid or mismatched input.

    Examples
    --------
    >>> t = np.arange(0, 10, 1e-3)
    >>> m = measure_run(np.sin(2 * np.pi * 5 * t), 0 * t, 0 * t, 0 * t + 1, 0 * t,
    ...                 1e-3, 48.0, acc_rms_reference=1.0)
    >>> round(m.acc_reduction_pct, 2), m.energy_J_per_h
    (29.29, 172800.0)
    """
    dt = require_positive("dt", dt, " s")
    fs = 1.0 / dt
    a = as_signal(acc, "acc")
    a_rms = rms(a)
    reduction = 0.0 if acc_rms_reference is None else reduction_pct(a_rms, acc_rms_reference)
    err_mean, err_var = error_stats(zs, yd)
    iu, il = _currents(i_upper, i_lower)
    a_w = weighted(a, fs)
    aw_rms = rms(a_w)
    return RunMeasures(
        acc_rms=a_rms,
        acc_reduction_pct=reduction,
        acc_wk_rms=aw_rms,
        vdv=vdv(a_w, fs, weighting=False),
        err_mean=err_mean,
        err_var=err_var,
        i_upper_max=peak(iu),
        i_lower_max=peak(il),
        energy_J_per_h=energy_per_hour(iu, il, V_bat),
        mtvv=mtvv(a_w, fs, weighting=False),
        crest_factor=crest_factor(a_w) if aw_rms > 0 else 0.0,
    )
