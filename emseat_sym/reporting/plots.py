"""Stage 7 — figures: the paper's Figs. 10, 12–18 redrawn from a study's traces, plus PSDs.

Every function builds a :class:`matplotlib.figure.Figure` on an Agg canvas and returns it;
nothing touches pyplot's global state, so figures can be made in threads, tests and
servers without a display, and are freed as soon as they are dropped.

Traces are a mapping (a dict or an ``np.load``-ed ``.npz``) with ``t`` (s), ``zr`` (m) and,
per run and case, ``RUN/CASE/zs``, ``RUN/CASE/zc`` (m), ``RUN/CASE/acc`` (m/s²),
``RUN/CASE/i_upper``, ``RUN/CASE/i_lower`` (A), one value per time step.

Examples
--------
>>> import numpy as np
>>> t = np.arange(0, 1, 1e-3)
>>> fig = fig_road(t, 0.01 * np.sin(2 * np.pi * t))
>>> len(fig.axes)
1
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

import emseat_sym.runs as registry
from emseat_sym._atomic import atomic_write
from emseat_sym.errors import ParameterError
from emseat_sym.reporting.names import ROAD_FIGURE, case_label, figure_name, run_label
from emseat_sym.study.results import trace_key

__all__ = [
    "COMFORT_BAND_HZ",
    "fig_road",
    "fig_tracking",
    "fig_acceleration",
    "fig_currents",
    "fig_acc_psd",
    "study_figures",
    "save_figures",
]

COMFORT_BAND_HZ = (4.0, 8.0)
"""Band of vertical vibration to which a seated person is most sensitive (ISO 2631-1), Hz."""

# Thin lines: 30 000 points per trace at figure width means many points per pixel, and a
# thick line would turn the plot into a solid band.
_LW = 0.7


def _new_figure(width: float, height: float) -> Figure:
    fig = Figure(figsize=(width, height), layout="constrained")
    FigureCanvasAgg(fig)  # attaches itself to fig; PNG output then needs no pyplot
    return fig


def _trace(name: str, x: Any, n: int | None = None) -> np.ndarray:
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


def _style(ax, xlabel: str | None, ylabel: str, legend: bool = True) -> None:
    if xlabel:
        ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.grid(True, alpha=0.4, linewidth=0.5)
    if legend:
        ax.legend(loc="upper right", fontsize="small", framealpha=0.85)


def fig_road(t, zr, title: str = f"Fig. {ROAD_FIGURE} — road excitation") -> Figure:
    """Road height under the tire against time (mirrors paper Fig. 10).

    Parameters
    ----------
    t : array_like
        Time, s.
    zr : array_like
        Road displacement z_r, m, same length as ``t``.
    title : str, optional
        Figure title.

    Returns
    -------
    Figure
        One axes with one line.

    Raises
    ------
    ParameterError
        If the arrays are not 1-D or their lengths differ.
    """
    t = _trace("t", t)
    zr = _trace("zr", zr, t.size)
    fig = _new_figure(8.0, 3.2)
    ax = fig.add_subplot()
    ax.plot(t, zr, lw=_LW, color="tab:brown", label="road $z_r$")
    ax.set_xlim(t[0], t[-1])
    ax.set_title(title)
    _style(ax, "time (s)", "road displacement $z_r$ (m)")
    return fig


def fig_tracking(t, zs, yd, title: str, show_error: bool = True) -> Figure:
    """Seat displacement against the tracking target (mirrors paper Figs. 12/13, 15/16).

    Parameters
    ----------
    t : array_like
        Time, s.
    zs : array_like
        Seat displacement z_s, m.
    yd : array_like
        Target y_d (ratio × body displacement), m.
    title : str
        Figure title.
    show_error : bool, optional
        Add a small second axes with the error e = z_s − y_d (Eq. 35), default True.

    Returns
    -------
    Figure
        Axes 1: two lines (z_s, y_d); axes 2 (if ``show_error``): one line (e).

    Raises
    ------
    ParameterError
        If the arrays are not 1-D or their lengths differ.
    """
    t = _trace("t", t)
    zs = _trace("zs", zs, t.size)
    yd = _trace("yd", yd, t.size)
    fig = _new_figure(8.0, 4.6 if show_error else 3.4)
    if show_error:
        ax, ax_e = fig.subplots(2, 1, sharex=True, height_ratios=[3, 1])
    else:
        ax, ax_e = fig.add_subplot(), None
    # target drawn after the seat and dashed, so both stay visible where they coincide
    ax.plot(t, zs, lw=_LW, color="tab:blue", label="seat $z_s$")
    ax.plot(t, yd, lw=_LW, color="tab:orange", ls="--", label="target $y_d$")
    ax.set_xlim(t[0], t[-1])
    ax.set_title(title)
    _style(ax, None if show_error else "time (s)", "displacement (m)")
    if ax_e is not None:
        ax_e.plot(t, zs - yd, lw=_LW, color="tab:green", label="$e = z_s - y_d$")
        _style(ax_e, "time (s)", "error (m)")
    return fig


def fig_acceleration(t, accs: Mapping[str, Any], title: str,
                     colors: Mapping[str, str] | None = None) -> Figure:
    """Seat acceleration of several runs on one axes (mirrors paper Figs. 14 / 17).

    Parameters
    ----------
    t : array_like
        Time, s.
    accs : mapping of str to array_like
        Legend label → seat acceleration, m/s². Drawn in order, so put the largest
        (passive) first and it stays behind the controlled runs.
    title : str
        Figure title.
    colors : mapping of str to str, optional
        Legend label → matplotlib colour; default the colour cycle.

    Returns
    -------
    Figure
        One axes with one line per entry of ``accs``.

    Raises
    ------
    ParameterError
        If ``accs`` is empty or an array does not match ``t``.
    """
    t = _trace("t", t)
    if not accs:
        raise ParameterError("accs is empty; give at least one label → acceleration")
    fig = _new_figure(8.0, 3.6)
    ax = fig.add_subplot()
    for label, a in accs.items():
        kw = {"color": colors[label]} if colors and label in colors else {}
        ax.plot(t, _trace(f"accs[{label!r}]", a, t.size), lw=_LW, label=label, **kw)
    ax.set_xlim(t[0], t[-1])
    ax.set_title(title)
    _style(ax, "time (s)", "seat acceleration (m/s²)")
    return fig


def fig_currents(t, currents: Mapping[str, Sequence[Any]],
                 title: str = "Fig. 18 — magnet currents, no disturbance",
                 i_max: float | None = None) -> Figure:
    """Upper and lower magnet current per controller (mirrors paper Fig. 18).

    Parameters
    ----------
    t : array_like
        Time, s.
    currents : mapping of str to (array_like, array_like)
        Controller label → (i_upper, i_lower), A. One row of panels per controller:
        with two controllers this is the paper's 2×2 layout (a)–(d).
    title : str, optional
        Figure title.
    i_max : float, optional
        Supply current limit, A; if given, drawn as a dashed line in every panel.

    Returns
    -------
    Figure
        ``2 * len(currents)`` axes, each with one line (two with ``i_max``).

    Raises
    ------
    ParameterError
        If ``currents`` is empty, an entry is not a pair, or an array does not match ``t``.
    """
    t = _trace("t", t)
    if not currents:
        raise ParameterError("currents is empty; give at least one label → (i_upper, i_lower)")
    n = len(currents)
    fig = _new_figure(9.0, 1.0 + 2.3 * n)
    axes = np.atleast_2d(fig.subplots(n, 2, sharex=True, sharey=True, squeeze=False))
    letters = "abcdefghijklmnopqrstuvwxyz"
    for row, (label, pair) in enumerate(currents.items()):
        if len(pair) != 2:
            raise ParameterError(
                f"currents[{label!r}] must be a pair (i_upper, i_lower); got {len(pair)} items")
        for col, (which, i) in enumerate(zip(("upper", "lower"), pair)):
            ax = axes[row, col]
            ax.plot(t, _trace(f"currents[{label!r}][{col}]", i, t.size), lw=_LW,
                    color="tab:blue" if col == 0 else "tab:red", label=f"$i_{{{which[0]}}}$")
            if i_max is not None:
                ax.axhline(i_max, color="k", ls=":", lw=0.8, label="$i_{max}$")
            ax.set_title(f"({letters[(2 * row + col) % 26]}) {label}, {which} magnet",
                         fontsize="medium")
            _style(ax, "time (s)" if row == n - 1 else None,
                   "current (A)" if col == 0 else "", legend=i_max is not None)
    axes[0, 0].set_xlim(t[0], t[-1])
    fig.suptitle(title)
    return fig


def fig_acc_psd(t, accs: Mapping[str, Any],
                title: str = "Seat acceleration PSD (Welch)",
                band: tuple[float, float] | None = COMFORT_BAND_HZ,
                nperseg: int | None = None,
                colors: Mapping[str, str] | None = None) -> Figure:
    """Power spectral densities of seat acceleration (no counterpart in the paper).

    Parameters
    ----------
    t : array_like
        Time, s; uniformly spaced.
    accs : mapping of str to array_like
        Legend label → seat acceleration, m/s².
    title : str, optional
        Figure title.
    band : (float, float) or None, optional
        Frequency band to shade, Hz; default the 4–8 Hz band of highest human
        sensitivity. None shades nothing.
    nperseg : int, optional
        Welch segment length; default 4096 samples (about 0.24 Hz resolution at 1 ms), or
        the whole trace if shorter.
    colors : mapping of str to str, optional
        Legend label → matplotlib colour.

    Returns
    -------
    Figure
        One log–log axes with one line per entry of ``accs``.

    Raises
    ------
    ParameterError
        If ``accs`` is empty, an array does not match ``t`` or ``t`` is not increasing.
    """
    from scipy.signal import welch  # scipy is needed only for this figure

    t = _trace("t", t)
    if not accs:
        raise ParameterError("accs is empty; give at least one label → acceleration")
    dt = (t[-1] - t[0]) / (t.size - 1)
    if not dt > 0:
        raise ParameterError(f"t must increase; its mean step is {dt!r} s")
    seg = min(t.size, nperseg or 4096)
    fig = _new_figure(8.0, 3.8)
    ax = fig.add_subplot()
    f_hi = 0.0
    for label, a in accs.items():
        f, pxx = welch(_trace(f"accs[{label!r}]", a, t.size), fs=1.0 / dt, nperseg=seg)
        kw = {"color": colors[label]} if colors and label in colors else {}
        # skip f = 0, which a log axis cannot show
        ax.loglog(f[1:], pxx[1:], lw=1.0, label=label, **kw)
        f_hi = max(f_hi, f[-1])
    if band is not None:
        ax.axvspan(band[0], band[1], color="gold", alpha=0.25, lw=0,
                   label=f"{band[0]:g}–{band[1]:g} Hz")
    # above ~50 Hz a 3-DOF seat model has nothing to show but numerical floor
    ax.set_xlim(max(0.2, 1.0 / (seg * dt)), min(f_hi, 50.0))
    ax.set_title(title)
    _style(ax, "frequency (Hz)", "PSD of seat acceleration ((m/s²)²/Hz)")
    ax.grid(True, which="minor", alpha=0.15, linewidth=0.4)
    return fig


# --------------------------------------------------------------------------- study set
def study_figures(traces: Mapping[str, Any], ratio: float = 0.5,
                  i_max: float | None = None, psd: bool = True) -> dict[str, Figure]:
    """Build the paper's figure set (and a few extras) from a study's traces.

    Which runs and cases are drawn, with which labels, colours and figure numbers, is
    read from the registry (:mod:`emseat_sym.runs`).

    Parameters
    ----------
    traces : mapping
        ``t``, ``zr`` and ``RUN/CASE/{zs,zc,acc,i_upper,i_lower}`` for every run the paper
        shows (:func:`emseat_sym.runs.paper_runs`) and every case; the tracking of a
        controlled run without a paper figure is drawn when its traces are present. A dict
        or a loaded ``.npz`` both work.
    ratio : float, optional
        Target y_d = ratio × z_c (default 0.5, Sec. 4.2).
    i_max : float, optional
        Supply current limit, A, drawn on the current panels when given.
    psd : bool, optional
        Add the acceleration PSD figures (default True).

    Returns
    -------
    dict of str to Figure
        File name (:func:`emseat_sym.reporting.names.figure_name`) → figure: the road,
        then the paper's figures in the paper's order (``fig12_tracking_sfc_clean.png``
        … ``fig18_currents_clean.png``), then ``figX_tracking_{run}_{case}.png`` for
        controlled runs the paper does not show, then ``figX_acc_psd_{case}.png`` (when
        ``psd``).

    Raises
    ------
    ParameterError
        If a needed trace is missing (all missing keys are named) or has the wrong length.
    """
    quantities = ("zs", "zc", "acc", "i_upper", "i_lower")
    shown = registry.paper_runs()
    cases = list(registry.CASES.values())
    needed = ["t", "zr"] + [trace_key(r.name, c.name, q) for r in shown for c in cases
                            for q in quantities]
    missing = [key for key in needed if key not in traces]
    if missing:
        raise ParameterError(
            f"traces lack {len(missing)} key(s): {', '.join(missing)}; study_figures needs "
            "t, zr and RUN/CASE/{zs,zc,acc,i_upper,i_lower} for RUN in "
            f"{', '.join(r.name for r in shown)} and CASE in {', '.join(registry.CASES)}")
    # (paper figure number or None, run, case) of every tracking figure
    tracked = [(r.paper_figures.get("tracking", {}).get(c.name), r.name, c.name)
               for r in registry.RUNS.values()
               if r.controlled and r.drive == registry.DRIVE_CURRENT for c in cases]
    tracked = [(n, run, case) for n, run, case in tracked if n is not None or all(
        trace_key(run, case, q) in traces for q in ("zs", "zc"))]
    needed += [trace_key(run, case, q) for n, run, case in tracked if n is None
               for q in ("zs", "zc")]
    # read each array once: an npz mapping decompresses on every access
    data = {key: traces[key] for key in needed}
    t = _trace("t", data["t"])

    def tr(run, case, q):
        key = trace_key(run, case, q)
        return _trace(key, data[key], t.size)

    def tracking(num, run, case):
        title = (f"{'Extra' if num is None else f'Fig. {num}'} — seat vs target, "
                 f"{run_label(run)}, {case_label(case)}")
        return fig_tracking(t, tr(run, case, "zs"), ratio * tr(run, case, "zc"), title)

    colors = {r.label: r.color for r in shown}
    accs = {c.name: {r.label: tr(r.name, c.name, "acc") for r in shown} for c in cases}

    def acceleration(num, case):
        title = f"Fig. {num} — seat acceleration, {case_label(case)}"
        return fig_acceleration(t, accs[case], title, colors)

    def currents(num, case):
        pairs = {r.label: (tr(r.name, case, "i_upper"), tr(r.name, case, "i_lower"))
                 for r in shown if r.controlled}
        return fig_currents(t, pairs, f"Fig. {num} — magnet currents, {case_label(case)}",
                            i_max=i_max)

    # the paper's figures, by number: (number, name, builder)
    paper = [(n, figure_name(n, "tracking", run, case), lambda n=n, r=run, c=case:
              tracking(n, r, c)) for n, run, case in tracked if n is not None]
    for c in cases:
        for kind, build in (("acceleration", acceleration), ("currents", currents)):
            n = c.paper_figures.get(kind)
            if n is not None:
                paper.append((n, figure_name(n, kind, case=c.name),
                              lambda n=n, b=build, c=c.name: b(n, c)))
    figs: dict[str, Figure] = {figure_name(ROAD_FIGURE, "road"): fig_road(t, data["zr"])}
    for _, name, build in sorted(paper, key=lambda item: item[0]):
        figs[name] = build()
    for n, run, case in tracked:
        if n is None:
            figs[figure_name(None, "tracking", run, case)] = tracking(None, run, case)
    if psd:
        for c in cases:
            figs[figure_name(None, "acc_psd", case=c.name)] = fig_acc_psd(
                t, accs[c.name], f"Seat acceleration PSD (Welch), {c.label}", colors=colors)
    return figs


_NAME_RE = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.\-]*\.png$")


def save_figures(figs: Mapping[str, Figure], out_dir, dpi: int = 120) -> list[Path]:
    """Write figures as PNG files, each atomically.

    Parameters
    ----------
    figs : mapping of str to Figure
        File name (a plain ``*.png`` name, no directory part) → figure.
    out_dir : str or Path
        Target directory; created if needed.
    dpi : int, optional
        Resolution, default 120 (an 8-inch figure is then 960 px wide).

    Returns
    -------
    list of Path
        The written files, in the order of ``figs``.

    Raises
    ------
    ParameterError
        If a name is not a plain PNG file name or a value is not a Figure; checked for all
        entries before any file is written. If rendering fails midway, the file being
        written is left untouched and its temporary file removed.
    """
    for name, fig in figs.items():
        if not isinstance(name, str) or not _NAME_RE.match(name):
            raise ParameterError(
                f"figure name {name!r} is not allowed; use a plain file name ending in "
                ".png (letters, digits, '_', '-', '.'; no directory part)")
        if not hasattr(fig, "savefig"):
            raise ParameterError(
                f"figs[{name!r}] is a {type(fig).__name__}, not a matplotlib Figure")
    out_dir = Path(out_dir)
    paths = []
    for name, fig in figs.items():
        paths.append(atomic_write(
            out_dir / name, lambda fh, fig=fig: fig.savefig(fh, format="png", dpi=dpi)))
    return paths
