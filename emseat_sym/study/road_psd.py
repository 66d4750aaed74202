"""Check of a generated road: its Welch spatial PSD against the shaping filter's model.

Examples
--------
>>> from emseat_sym.study.road import road_profile
>>> chk = psd_check(road_profile(100_000, 1e-3, seed=2))
>>> chk.noise_convention, chk.expected_ratio
('iso', 1.0)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import signal

from emseat_sym.errors import ParameterError
from emseat_sym.paramspec import require_positive
from emseat_sym.study.road import EXPECTED_PSD_RATIO, RoadProfile, model_psd, whole_number

__all__ = ["PsdCheck", "psd_check"]


@dataclass(frozen=True, eq=False)
class PsdCheck:
    """Measured against model spatial PSD of a road over a band.

    Attributes
    ----------
    n : numpy.ndarray
        Spatial frequencies inside the band, 1/m.
    measured : numpy.ndarray
        Welch estimate of the one-sided spatial PSD at ``n``, m³.
    theory : numpy.ndarray
        :func:`model_psd` at ``n``, m³.
    ratio : float
        Arithmetic mean of ``measured / theory`` over the band, 1.
    noise_convention : str
        Convention of the checked profile.
    n_band : tuple of float
        The band, 1/m.
    """

    n: np.ndarray
    measured: np.ndarray
    theory: np.ndarray
    ratio: float
    noise_convention: str
    n_band: tuple[float, float]

    @property
    def expected_ratio(self) -> float:
        """Ratio the convention should give: 1 for 'iso', 2 for 'simulink'."""
        return EXPECTED_PSD_RATIO[self.noise_convention]

    def matches(self, expected_ratio: float | None = None, rtol: float = 0.15) -> bool:
        """Whether ``ratio`` is within ``rtol`` (relative) of ``expected_ratio``.

        Parameters
        ----------
        expected_ratio : float, optional
            Defaults to :attr:`expected_ratio`.
        rtol : float
            Relative tolerance, 1.

        Returns
        -------
        bool
        """
        expected = self.expected_ratio if expected_ratio is None else \
            require_positive("expected_ratio", expected_ratio)
        rtol = require_positive("rtol", rtol)
        return abs(self.ratio / expected - 1.0) <= rtol


def psd_check(profile: RoadProfile, n_band: tuple[float, float] = (0.05, 5.0),
              nperseg: int | None = None) -> PsdCheck:
    """Compare the Welch PSD of a road with the filter's model spectrum.

    The time-domain one-sided PSD ``G_q(f)`` becomes spatial by ``n = f / u`` and
    ``G(n) = G_q(f) u``.

    Parameters
    ----------
    profile : RoadProfile
        The road to check.
    n_band : (float, float)
        Spatial band ``(n_lo, n_hi)``, 1/m, with ``n_hi u`` below the Nyquist frequency.
    nperseg : int, optional
        Welch segment length. By default the smallest power of two whose resolution is
        at most a sixteenth of the band's lowest temporal frequency (capped at the record
        length), so the steep low end is resolved.

    Returns
    -------
    PsdCheck

    Raises
    ------
    ParameterError
        On a bad band or segment length, or a band with no frequency bins.

    Notes
    -----
    The ratio is the arithmetic mean of the bin-wise ratios: a Welch bin is a scaled
    chi-square variable, so its logarithm (and thus a geometric mean) is biased low by
    about one over its degrees of freedom, while its mean is unbiased.

    Examples
    --------
    >>> from emseat_sym.study.road import road_profile
    >>> chk = psd_check(road_profile(200_000, 1e-3, seed=0))
    >>> chk.matches()
    True
    """
    if not isinstance(profile, RoadProfile):
        raise ParameterError(
            f"profile = {type(profile).__name__} is not allowed; pass a RoadProfile")
    try:
        n_lo, n_hi = (float(v) for v in n_band)
    except (TypeError, ValueError):
        raise ParameterError(f"n_band = {n_band!r} must be two numbers (n_lo, n_hi) 1/m") \
            from None
    u, fs = profile.speed, 1.0 / profile.dt
    if not (0.0 < n_lo < n_hi and math.isfinite(n_hi) and n_hi * u < fs / 2.0):
        raise ParameterError(
            f"n_band = {n_band!r} 1/m is not allowed; need 0 < n_lo < n_hi < "
            f"{fs / (2.0 * u):.6g} 1/m (Nyquist / speed)")
    size = profile.zr.size
    if nperseg is None:
        df_max = n_lo * u / 16.0
        nperseg = 1 << max(int(math.ceil(math.log2(fs / df_max))), 4)
        nperseg = min(nperseg, size)
    else:
        nperseg = whole_number("nperseg", nperseg)
        if nperseg > size:
            raise ParameterError(
                f"nperseg = {nperseg} is longer than the record; allowed [1, {size}]")

    f, g_f = signal.welch(profile.zr, fs=fs, nperseg=nperseg, return_onesided=True,
                          scaling="density")
    n_all = f / u
    inside = (n_all >= n_lo) & (n_all <= n_hi)
    if not np.any(inside):
        raise ParameterError(
            f"n_band = {n_band!r} 1/m holds no Welch bin at nperseg = {nperseg}; widen the "
            f"band or lengthen the segments")
    n = n_all[inside]
    measured = g_f[inside] * u
    theory = model_psd(n, profile.road_class, profile.n0, profile.n00)
    ratio = float(np.mean(measured / theory))
    return PsdCheck(n=n, measured=measured, theory=theory, ratio=ratio,
                    noise_convention=profile.noise_convention, n_band=(n_lo, n_hi))
