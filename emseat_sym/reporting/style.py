"""The shared look of every figure: one style file, column widths, output formats.

All figures are drawn and saved inside :func:`figure_style`, which applies the package's
``emseat.mplstyle`` (font sizes, line widths, grid) for the duration of a block. Run
colours are not part of the style: they come from the registry
(:attr:`emseat_sym.runs.Run.color`).

Examples
--------
>>> parse_formats("png,svg")
('png', 'svg')
>>> parse_formats(" PDF ")
('pdf',)
>>> check_dpi(150)
150
>>> STYLE_FILE.name
'emseat.mplstyle'
"""

from __future__ import annotations

import contextlib
import threading
from pathlib import Path
from typing import Any, Iterator

import numpy as np

from emseat_sym.errors import ParameterError
from emseat_sym.paramspec import shown

__all__ = [
    "STYLE_FILE",
    "SINGLE_COLUMN_IN",
    "DOUBLE_COLUMN_IN",
    "FORMATS",
    "DPI_DEFAULT",
    "DPI_RANGE",
    "figure_style",
    "new_figure",
    "as_trace",
    "panel_title",
    "style_axes",
    "legend_above",
    "parse_formats",
    "check_dpi",
]

STYLE_FILE = Path(__file__).with_name("emseat.mplstyle")
"""The style file every figure is drawn with (shipped as package data)."""

SINGLE_COLUMN_IN = 3.5
"""Width of a figure that fits one column of a two-column paper, inches."""

DOUBLE_COLUMN_IN = 7.0
"""Width of a figure that spans both columns, inches."""

FORMATS = ("png", "pdf", "svg")
"""The file formats figures can be written in."""

DPI_DEFAULT = 150
"""Raster resolution of PNG files, dots per inch (a 7 in figure is then 1050 px wide)."""

DPI_RANGE = (10, 1200)
"""Allowed raster resolutions, dots per inch (inclusive)."""

# rcParams are process-wide: one figure set at a time is drawn under the style, so that
# threads drawing at once never see each other's (or the default) settings half-applied.
_LOCK = threading.RLock()


@contextlib.contextmanager
def figure_style() -> Iterator[None]:
    """A block in which figures are built and saved with the package style.

    Re-entrant and serialised across threads; the previous settings come back on exit.
    """
    import matplotlib
    with _LOCK, matplotlib.rc_context(fname=str(STYLE_FILE)):
        yield


def new_figure(width: float, height: float):
    """A constrained-layout Figure on its own Agg canvas (no pyplot), inches."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    fig = Figure(figsize=(width, height), layout="constrained")
    FigureCanvasAgg(fig)  # attaches itself to fig; PNG output then needs no pyplot
    return fig


def as_trace(name: str, x: Any, n: int | None = None) -> np.ndarray:
    """``x`` as a 1-D float array (of length ``n`` when given), or ParameterError."""
    a = np.asarray(x, dtype=float)
    if a.ndim != 1:
        raise ParameterError(f"{name} must be a 1-D array; got shape {a.shape}")
    if n is not None and a.shape[0] != n:
        raise ParameterError(
            f"{name} has {a.shape[0]} samples; it must match t, which has {n}")
    if a.shape[0] < 2:
        raise ParameterError(f"{name} has {a.shape[0]} samples; at least 2 are needed")
    return a


def panel_title(ax, text: str) -> None:
    """A short panel label, flush with the axes' left edge (``ax.get_title()`` reads it)."""
    ax.set_title(text)
    ax.title.set_horizontalalignment("left")
    ax.title.set_x(0.0)


def style_axes(ax, xlabel: str | None, ylabel: str, legend: bool = True,
               loc: str = "upper right") -> None:
    """Axis labels, the grid and (optionally) a legend at ``loc``."""
    if xlabel:
        ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.grid(True)
    if legend:
        ax.legend(loc=loc)


def legend_above(ax, ncol: int) -> None:
    """The legend in one row above the axes, right-aligned (the title sits on the left)."""
    ax.legend(loc="lower right", bbox_to_anchor=(1.0, 1.0), ncol=ncol, frameon=False,
              borderaxespad=0.2, columnspacing=1.2)


def parse_formats(text) -> tuple[str, ...]:
    """Figure formats from ``"png,pdf"`` (or a sequence), in the order given, no repeats.

    Raises
    ------
    ParameterError
        If the list is empty or names a format not in :data:`FORMATS`.
    """
    items = text.split(",") if isinstance(text, str) else list(text)
    out: list[str] = []
    for item in items:
        fmt = str(item).strip().lower()
        if fmt not in FORMATS:
            raise ParameterError(f"--format {str(item).strip()!r} is not a figure format; "
                                 f"allowed: {', '.join(FORMATS)} (comma-separated)")
        if fmt not in out:
            out.append(fmt)
    if not out:
        raise ParameterError(f"--format is empty; allowed: {', '.join(FORMATS)}")
    return tuple(out)


def check_dpi(dpi) -> int:
    """``dpi`` as an int within :data:`DPI_RANGE`, or ParameterError."""
    lo, hi = DPI_RANGE
    if isinstance(dpi, bool) or not isinstance(dpi, (int, np.integer)) or not lo <= dpi <= hi:
        raise ParameterError(f"--dpi {shown(dpi)} is not allowed; allowed: an integer in "
                             f"[{lo}, {hi}]")
    return int(dpi)
