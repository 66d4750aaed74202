"""Long traces drawn at the resolution of the output, with their envelope kept.

A 30 s trace sampled at 1 kHz has 30 000 points; a 7 in figure at 150 dpi has about
950 pixel columns for it, so each column receives some 30 samples. Drawing them all costs
time (and file size in PDF and SVG) without changing what is seen. :class:`TraceLine`
keeps every sample as its data (``get_ydata()`` returns them all, a zoom in a notebook
sees them all) and, at each draw, passes the renderer only the samples that make a
difference: in every pixel column the first, the smallest, the largest and the last
(:func:`envelope_indices`). Every peak stays where it was, and the segments between
columns join the same points as before.

The columns are those of the output: :data:`COLUMNS_PER_PIXEL` per pixel of a PNG, and
for vector files a grid of :data:`VECTOR_DPI` per inch (they can be magnified in a
viewer).

Examples
--------
>>> import numpy as np
>>> x = np.linspace(0.0, 1.0, 10_001)
>>> y = np.sin(40 * x); y[5000] = 9.0          # a one-sample spike
>>> keep = envelope_indices(x, y, 0.0, 1.0, 100)
>>> keep.size < 500 and 5000 in keep
True
"""

from __future__ import annotations

import numpy as np
from matplotlib.lines import Line2D

__all__ = ["COLUMNS_PER_PIXEL", "VECTOR_DPI", "MIN_REDUCTION", "envelope_indices",
           "TraceLine", "plot_trace"]

VECTOR_DPI = 300
"""Columns per inch of the envelope in PDF and SVG files."""

COLUMNS_PER_PIXEL = 2
"""Envelope columns per pixel of a PNG: two keep a dense trace as dark as drawn in full."""

MIN_REDUCTION = 2.0
"""A trace is reduced only if that leaves at most this fraction (1/x) of its samples."""


def envelope_indices(x: np.ndarray, y: np.ndarray, lo: float, hi: float,
                     columns: int) -> np.ndarray:
    """Indices of the samples that carry the drawn shape of ``y`` over ``x`` in [lo, hi].

    ``x`` increases; [lo, hi] is split into ``columns`` equal columns. Of the samples in a
    column, the first, the last, the smallest and the largest are kept; of those outside
    [lo, hi], only the one next to each end (the line leaves the axes towards it).

    Returns
    -------
    numpy.ndarray
        Increasing indices into ``x`` and ``y``.
    """
    n = x.size
    a = max(int(np.searchsorted(x, lo, side="left")) - 1, 0)
    b = min(int(np.searchsorted(x, hi, side="right")) + 1, n)
    xs, ys = x[a:b], y[a:b]
    col = np.floor((xs - lo) * (columns / (hi - lo))).astype(np.int64)
    np.clip(col, -1, columns, out=col)            # the two outside points: own columns
    starts = np.flatnonzero(np.r_[True, col[1:] != col[:-1]])
    ends = np.r_[starts[1:], xs.size] - 1
    order = np.lexsort((ys, col))                  # by column, then by value (stable)
    lowest, highest = order[starts], order[ends]   # col is non-decreasing: same groups
    keep = np.unique(np.concatenate([starts, ends, lowest, highest]))
    return keep + a


class TraceLine(Line2D):
    """A :class:`~matplotlib.lines.Line2D` that draws the envelope of its samples.

    Its data are all the samples; only what reaches the renderer is reduced, and only
    for a plain line (no markers, default draw style) with increasing finite ``x`` on a
    linear x axis in data coordinates, when the reduction leaves at most
    1/:data:`MIN_REDUCTION` of the visible samples.
    """

    def _columns(self, renderer) -> int:
        from matplotlib.backends.backend_agg import RendererAgg
        width_px = self.axes.bbox.width            # at the figure's dpi while drawing
        if isinstance(renderer, RendererAgg):
            return int(np.ceil(width_px * COLUMNS_PER_PIXEL))
        return int(np.ceil(width_px / self.figure.dpi * VECTOR_DPI))

    def _envelope(self, renderer):
        ax = self.axes
        if (ax is None or ax.get_xscale() != "linear" or self.get_transform() != ax.transData
                or self.get_marker() not in ("None", None, "", " ")
                or self.get_drawstyle() != "default"):
            return None
        data = self.get_data(orig=True)
        if any(np.ma.isMaskedArray(v) for v in data):
            return None
        x, y = (np.asarray(v, dtype=float) for v in data)
        if x.ndim != 1 or x.shape != y.shape or x.size < 8:
            return None
        lo, hi = sorted(ax.get_xlim())
        columns = self._columns(renderer)
        visible = np.searchsorted(x, hi, side="right") - np.searchsorted(x, lo)
        if not (hi > lo and columns > 0 and visible > MIN_REDUCTION * 4 * columns):
            return None
        if not (np.all(np.isfinite(x)) and np.all(np.isfinite(y))
                and np.all(np.diff(x) >= 0)):
            return None                             # gaps and unordered x: draw as given
        keep = envelope_indices(x, y, lo, hi, columns)
        return x[keep], y[keep]

    def draw(self, renderer):
        reduced = self._envelope(renderer) if self.get_visible() else None
        if reduced is None:
            return super().draw(renderer)
        full = self.get_data(orig=True)
        self.set_data(*reduced)
        try:
            return super().draw(renderer)
        finally:
            self.set_data(*full)
            self.stale = False


def plot_trace(ax, x, y, **kwargs) -> TraceLine:
    """``ax.plot(x, y, **kwargs)`` for one trace, drawn as a :class:`TraceLine`.

    The line is made by ``ax.plot`` (colour cycle, labels and autoscaling exactly as
    there) and then takes :class:`TraceLine`'s drawing, which adds no state of its own.
    """
    (line,) = ax.plot(x, y, **kwargs)
    line.__class__ = TraceLine
    return line
