"""Signal basics shared by the measures: input checks, RMS, peak and crest factor.

Examples
--------
>>> rms([1.0, -1.0]), peak([0.5, -2.0])
(1.0, 2.0)
"""

from __future__ import annotations

import numpy as np

from emseat_sym.errors import ParameterError

__all__ = ["as_signal", "same_length", "rms", "peak", "crest_factor"]


def as_signal(x, name: str) -> np.ndarray:
    """``x`` as a non-empty 1-D float array of finite values, else ParameterError.

    Examples
    --------
    >>> as_signal([1, 2], "x")
    array([1., 2.])
    """
    arr = np.asarray(x, dtype=float)
    if arr.ndim != 1 or arr.size == 0:
        raise ParameterError(
            f"{name} has shape {arr.shape}; allowed a non-empty 1-D array")
    if not np.all(np.isfinite(arr)):
        raise ParameterError(f"{name} holds non-finite values; allowed finite numbers only")
    return arr


def same_length(a: np.ndarray, b: np.ndarray, name_a: str, name_b: str) -> None:
    """Raise ParameterError unless ``a`` and ``b`` have as many samples."""
    if a.size != b.size:
        raise ParameterError(
            f"{name_b} has {b.size} samples but {name_a} has {a.size}; they must match")


def rms(x) -> float:
    """Root mean square of a signal.

    Parameters
    ----------
    x : array_like
        1-D signal (any unit).

    Returns
    -------
    float
        RMS, same unit as ``x``.

    Raises
    ------
    ParameterError
        If ``x`` is not a non-empty 1-D array of finite values.

    Examples
    --------
    >>> rms([3.0, -3.0, 3.0, -3.0])
    3.0
    """
    arr = as_signal(x, "x")
    return float(np.sqrt(np.mean(arr * arr)))


def peak(x) -> float:
    """Largest absolute value of a signal.

    Parameters
    ----------
    x : array_like
        1-D signal (any unit).

    Returns
    -------
    float
        ``max |x|``, same unit as ``x``.

    Raises
    ------
    ParameterError
        If ``x`` is not a non-empty 1-D array of finite values.

    Examples
    --------
    >>> peak([1.0, -4.0, 2.0])
    4.0
    """
    return float(np.max(np.abs(as_signal(x, "x"))))


def crest_factor(x) -> float:
    """Crest factor ``peak(x) / rms(x)``.

    ISO 2631-1 treats the basic (RMS) method as sufficient while this stays at or
    below 9; above it, VDV and MTVV should be reported as well.

    Parameters
    ----------
    x : array_like
        1-D signal (any unit).

    Returns
    -------
    float
        Crest factor, 1.

    Raises
    ------
    ParameterError
        If ``x`` is invalid or identically zero (no RMS to divide by).

    Examples
    --------
    >>> round(crest_factor([1.0, -1.0, 1.0, -1.0]), 6)
    1.0
    """
    r = rms(x)
    if r == 0.0:
        raise ParameterError("x has zero RMS; the crest factor is undefined for it")
    return peak(x) / r
