"""Magnified details of long traces: where to zoom, and the detail axes drawn there.

A 30 s trace at figure width puts dozens of samples on each pixel, so runs that differ by
a few tenths of a m/s² sit on top of each other. :func:`busiest_window` finds the short
stretch where the compared traces differ most, and :func:`add_detail` draws it magnified
beside the overview, with the window marked on the overview.

Examples
--------
>>> import numpy as np
>>> t = np.arange(0, 10, 0.01)
>>> a = np.where((t > 6) & (t < 6.5), 1.0, 0.0)
>>> busiest_window(t, [a, 0 * a], 1.0)
(5.75, 6.75)
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

__all__ = ["busiest_window", "pulse_spans", "add_detail"]


def busiest_window(t: np.ndarray, series: Sequence[np.ndarray], width: float,
                   skip: float | None = None) -> tuple[float, float]:
    """The window of ``width`` seconds in which ``series`` spread apart the most.

    The spread is max − min across the series at each sample; the window maximises its
    mean square and is centred on that stretch. The first ``skip`` seconds (default 10 %
    of the record, at most 1 s: the start-up transient) are not considered.

    Returns
    -------
    (float, float)
        Start and end time, s, inside ``[t[0], t[-1]]``.
    """
    t = np.asarray(t, dtype=float)
    span = float(t[-1] - t[0])
    width = min(float(width), span)
    stack = np.vstack([np.asarray(s, dtype=float) for s in series])
    spread = np.ptp(stack, axis=0) ** 2
    dt = span / (t.size - 1)
    n = max(1, int(round(width / dt)))
    skip = min(1.0, 0.1 * span) if skip is None else skip
    first = min(int(round(skip / dt)), max(0, t.size - n))
    csum = np.concatenate([[0.0], np.cumsum(spread)])
    sums = csum[first + n:] - csum[first:-n] if t.size > n else np.array([0.0])
    # of the windows that tie for the largest spread, the middle one centres it
    best = np.flatnonzero(sums >= sums.max() * (1.0 - 1e-9))
    start = first + int(best[best.size // 2])
    t0 = round(float(t[start]) / 0.05) * 0.05  # a round start reads better on the axis
    t0 = max(float(t[0]), min(t0, float(t[-1]) - width))
    return (t0, t0 + width)


def pulse_spans(t: np.ndarray, d: np.ndarray) -> list[tuple[float, float]]:
    """(start, end) times, s, of the stretches where the disturbance ``d`` is non-zero."""
    on = np.asarray(d, dtype=float) != 0.0
    if not on.any():
        return []
    edges = np.flatnonzero(np.diff(on.astype(np.int8)))
    starts = list(edges[on[edges + 1]] + 1)
    ends = list(edges[~on[edges + 1]] + 1)
    if on[0]:
        starts.insert(0, 0)
    if on[-1]:
        ends.append(t.size - 1)
    return [(float(t[a]), float(t[b])) for a, b in zip(starts, ends)]


def add_detail(ax, bounds, t: np.ndarray, window: tuple[float, float],
               lines: Sequence[tuple[np.ndarray, dict]], ylabel: str | None = None):
    """Draw ``lines`` over ``window`` in a detail axes at ``bounds`` (figure fraction).

    The detail is a child of ``ax`` (so ``ax.figure.axes`` still lists the overview
    alone); the window is marked on ``ax`` and joined to the detail.

    Parameters
    ----------
    ax : Axes
        The overview.
    bounds : (float, float, float, float)
        Left, bottom, width, height of the detail, as fractions of the figure.
    t : array
        Time, s.
    window : (float, float)
        Start and end time of the detail, s.
    lines : sequence of (array, dict)
        Each trace with its ``plot`` keywords (colour, label, zorder, ...).
    ylabel : str, optional
        The detail's y label.

    Returns
    -------
    Axes
        The detail axes.
    """
    fig = ax.figure
    detail = ax.inset_axes(bounds, transform=fig.transFigure)
    detail.set_in_layout(False)  # placed by hand; the layout engine must not make room
    lo, hi = np.searchsorted(t, window[0]), np.searchsorted(t, window[1], side="right")
    sl = slice(max(0, lo - 1), min(t.size, hi + 1))
    for y, kw in lines:
        detail.plot(t[sl], np.asarray(y)[sl], **{"lw": 0.9, **kw})
    detail.set_xlim(*window)
    detail.set_xlabel("time (s)")
    if ylabel:
        detail.set_ylabel(ylabel)
    detail.set_title(f"detail {window[0]:.2f}–{window[1]:.2f} s", loc="left")
    # the window is marked by a frame on the overview; connectors would cross the data
    mark = ax.indicate_inset_zoom(detail, edgecolor="0.2", alpha=0.9, lw=0.7)
    connectors = mark[1] if isinstance(mark, tuple) else getattr(mark, "connectors", None)
    for connector in connectors or ():  # a tuple before matplotlib 3.10
        connector.set_visible(False)
    return detail
