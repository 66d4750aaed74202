"""Frequency response: seat transmissibility from the linear loop and from simulated traces.

Three transmissibilities, each a complex function of frequency (:data:`TRANSMISSIBILITIES`):

* ``acc_s/acc_c`` — seat over floor (body) acceleration, the seat's isolation;
* ``z_s/z_r`` — seat displacement over road height;
* ``acc_s/dz_r`` — seat acceleration over road velocity (the road velocity of an ISO
  8608 road is nearly white, so this is the shape of the seat's acceleration spectrum).

:func:`analytic_transmissibility` evaluates them from a linear loop
(:func:`emseat_sym.backends.control_systems.linearized`, continuous or sampled);
:func:`transmissibilities` gives all three from one evaluation of the loop's response.
:func:`estimated_transmissibility` estimates them from traces as H1 = P_xy / P_xx
(Welch cross- and auto-spectra, Hann window, 50 % overlap), with a confidence band
from the coherence γ²: the normalized random error of |H1| is
ε = √(1 − γ²) / (|γ| √(2 n_d)) (Bendat and Piersol), where n_d is taken as the number
of non-overlapping segments (conservative: overlapped averages are not independent);
the band is |H1| (1 ± z ε) with z = 1.96 (about 95 %). Road-driven transmissibilities
use the road velocity as the estimator's input (nearly white, so little leakage) and
are converted: H(·/z_r) = j 2π f · H(·/ż_r).

:func:`bode_db_deg` gives a response as magnitude (dB) and phase (degrees, unwrapped);
the report draws both (:func:`emseat_sym.reporting.comfort_figures.bode_figure`).
"""

from __future__ import annotations

from dataclasses import dataclass
from types import MappingProxyType

import numpy as np

from emseat_sym.errors import ParameterError

__all__ = [
    "TRANSMISSIBILITIES",
    "CONFIDENCE_Z",
    "check_kind",
    "road_response",
    "transmissibilities",
    "analytic_transmissibility",
    "TransferEstimate",
    "estimate_transfer",
    "estimated_transmissibility",
    "DB_REFERENCE",
    "bode_db_deg",
]

TRANSMISSIBILITIES = MappingProxyType({
    "acc_s/acc_c": "seat / floor acceleration",
    "z_s/z_r": "seat displacement / road height",
    "acc_s/dz_r": "seat acceleration / road velocity (1/s)",
})
"""Names of the transmissibilities and what each is."""

DB_REFERENCE = MappingProxyType({"acc_s/acc_c": "dB", "z_s/z_r": "dB",
                                  "acc_s/dz_r": "dB re 1/s"})
"""What 0 dB is for each transmissibility: 1 (a ratio of like quantities) or 1 s⁻¹."""

CONFIDENCE_Z = 1.96
"""Normal quantile of the estimate's two-sided band (about 95 %)."""


def check_kind(kind: str) -> str:
    """``kind`` if it names a transmissibility of :data:`TRANSMISSIBILITIES`, else
    ParameterError."""
    if kind not in TRANSMISSIBILITIES:
        raise ParameterError(f"transmissibility {kind!r} is not allowed; choose one of "
                             f"{', '.join(TRANSMISSIBILITIES)}")
    return kind


def road_response(sys, f) -> dict:
    """Complex response from the road input z_r to every output of ``sys`` at ``f`` Hz.

    H(x) = C (x I − A)⁻¹ b + d with x = j 2π f (continuous) or e^{j 2π f dt} (sampled),
    b and d the z_r columns: one linear solve per frequency for all outputs at once.

    Returns
    -------
    dict of str to numpy.ndarray
        Output label → complex values, shape of ``f``.
    """
    f = np.asarray(f, dtype=float)
    A, B, C, D = (np.asarray(m, dtype=float) for m in (sys.A, sys.B, sys.C, sys.D))
    j = sys.input_labels.index("z_r")
    s = 2j * np.pi * f.ravel()
    x = s if sys.isctime() else np.exp(s * sys.dt)
    n = A.shape[0]
    M = x[:, None, None] * np.eye(n) - A
    b = np.broadcast_to(B[:, j].astype(complex), (x.size, n))[..., None]
    H = np.linalg.solve(M, b)[..., 0] @ C.T + D[:, j]
    return {label: H[:, k].reshape(f.shape) for k, label in enumerate(sys.output_labels)}


def transmissibilities(sys, f) -> dict:
    """Every transmissibility of :data:`TRANSMISSIBILITIES` of ``sys`` at ``f`` Hz (> 0).

    One :func:`road_response` serves all three (see :func:`analytic_transmissibility`).
    """
    f = np.asarray(f, dtype=float)
    if np.any(~np.isfinite(f)) or np.any(f <= 0):
        raise ParameterError("f must hold finite frequencies above 0 Hz")
    r = road_response(sys, f)
    return {"acc_s/acc_c": r["acc_s"] / r["acc_c"], "z_s/z_r": r["z_s"],
            "acc_s/dz_r": r["acc_s"] / (2j * np.pi * f)}


def analytic_transmissibility(sys, kind: str, f) -> np.ndarray:
    """Transmissibility ``kind`` of a linear loop at frequencies ``f`` (Hz).

    Parameters
    ----------
    sys : control.StateSpace or LinearLoop
        From :func:`~emseat_sym.backends.control_systems.linearized` or
        :func:`~emseat_sym.backends.control_systems.linear_loop` (outputs ``z_s``,
        ``acc_s``, ``acc_c``, input ``z_r``); continuous or discrete-time.
    kind : str
        A key of :data:`TRANSMISSIBILITIES`.
    f : array_like
        Frequencies, Hz (> 0).

    Returns
    -------
    numpy.ndarray
        Complex values (1, or 1/s for ``acc_s/dz_r``).
    """
    kind = check_kind(kind)
    return transmissibilities(sys, f)[kind]


@dataclass(frozen=True)
class TransferEstimate:
    """An H1 estimate with its coherence and confidence band.

    Attributes
    ----------
    f : numpy.ndarray
        Frequencies, Hz (the zero bin is left out).
    H : numpy.ndarray
        Complex estimate.
    coherence : numpy.ndarray
        γ², in [0, 1].
    n_d : float
        Number of independent averages assumed for the band.
    rel_error : numpy.ndarray
        Normalized random error ε of |H|.
    """

    f: np.ndarray
    H: np.ndarray
    coherence: np.ndarray
    n_d: float
    rel_error: np.ndarray

    @property
    def lower(self) -> np.ndarray:
        """Lower edge of the band of |H|."""
        return np.abs(self.H) * np.maximum(1.0 - CONFIDENCE_Z * self.rel_error, 0.0)

    @property
    def upper(self) -> np.ndarray:
        """Upper edge of the band of |H|."""
        return np.abs(self.H) * (1.0 + CONFIDENCE_Z * self.rel_error)

    def within(self, H_ref, band=(0.5, 20.0)) -> np.ndarray:
        """Whether |H_ref| (on :attr:`f`) lies in the band, for the bins inside ``band`` Hz."""
        m = (self.f >= band[0]) & (self.f <= band[1])
        a = np.abs(np.asarray(H_ref))[m]
        return (a >= self.lower[m]) & (a <= self.upper[m])


def estimate_transfer(x, y, fs: float, nperseg: int = 4096) -> TransferEstimate:
    """H1 = P_xy / P_xx from input ``x`` to output ``y`` sampled at ``fs`` Hz.

    Raises
    ------
    ParameterError
        If the signals differ in length or are shorter than two segments.
    """
    from scipy import signal
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    if x.ndim != 1 or x.shape != y.shape:
        raise ParameterError(f"x and y must be 1-D of one length; got {x.shape}, {y.shape}")
    nperseg = int(nperseg)
    if not 16 <= nperseg <= x.size // 2:
        raise ParameterError(f"nperseg = {nperseg} is not allowed; allowed [16, "
                             f"{x.size // 2}] for {x.size} samples")
    kw = {"fs": float(fs), "nperseg": nperseg, "window": "hann"}
    f, Pxy = signal.csd(x, y, **kw)
    _, Pxx = signal.welch(x, **kw)
    _, Pyy = signal.welch(y, **kw)
    f, Pxy, Pxx, Pyy = f[1:], Pxy[1:], Pxx[1:], Pyy[1:]
    coh = np.clip(np.abs(Pxy) ** 2 / (Pxx * Pyy), 1e-12, 1.0)
    n_d = x.size / nperseg
    eps = np.sqrt(1.0 - coh) / (np.sqrt(coh) * np.sqrt(2.0 * n_d))
    return TransferEstimate(f=f, H=Pxy / Pxx, coherence=coh, n_d=n_d, rel_error=eps)


def estimated_transmissibility(kind: str, traces, fs: float,
                               nperseg: int = 4096) -> TransferEstimate:
    """Transmissibility ``kind`` estimated from traces.

    Parameters
    ----------
    kind : str
        A key of :data:`TRANSMISSIBILITIES`.
    traces : mapping
        ``z_r`` (m), ``z_s`` (m), ``acc_s`` and ``acc_c`` (m/s²), one value per sample
        (the body acceleration of a compiled run from
        :func:`emseat_sym.backends.plant_outputs.plant_outputs`).
    fs : float
        Sampling frequency, Hz.
    nperseg : int
        Welch segment length (4096 samples at 1 kHz: 0.24 Hz resolution).
    """
    kind = check_kind(kind)
    if kind == "acc_s/acc_c":
        return estimate_transfer(traces["acc_c"], traces["acc_s"], fs, nperseg)
    vr = np.gradient(np.asarray(traces["z_r"], dtype=float)) * float(fs)
    est = estimate_transfer(vr, traces["acc_s" if kind == "acc_s/dz_r" else "z_s"], fs,
                            nperseg)
    if kind == "z_s/z_r":
        est = TransferEstimate(f=est.f, H=est.H * 2j * np.pi * est.f,
                               coherence=est.coherence, n_d=est.n_d,
                               rel_error=est.rel_error)
    return est


def bode_db_deg(H) -> tuple[np.ndarray, np.ndarray]:
    """Magnitude 20 log10 |H| (dB) and phase (degrees) of a response along frequency.

    The phase is unwrapped along the array and its first value brought into
    (−180°, 180°], so that a curve reads continuously from its lowest frequency.

    Examples
    --------
    >>> mag, ph = bode_db_deg(np.array([10.0, -1.0j, -1.0, 1.0j]))
    >>> mag.tolist(), ph.tolist()
    ([20.0, 0.0, 0.0, 0.0], [0.0, -90.0, -180.0, -270.0])
    """
    H = np.asarray(H, dtype=complex)
    with np.errstate(divide="ignore"):
        mag = 20.0 * np.log10(np.abs(H))
    ph = np.degrees(np.unwrap(np.angle(H)))
    if ph.size:
        ph = ph - 360.0 * np.ceil((ph[0] - 180.0) / 360.0)
    return mag, ph
