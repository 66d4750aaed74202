"""Stage 7 — figures: the paper's Figs. 10, 12–18 redrawn from a study's traces, plus PSDs.

Every function builds a :class:`matplotlib.figure.Figure` on an Agg canvas and returns it;
nothing touches pyplot. Figures are drawn under the package style
(:func:`emseat_sym.reporting.style.figure_style`, the one ``emseat.mplstyle``), at 7 in
(two columns) for time traces and 3.5 in (one column) for spectra. Axes carry short panel
labels only; figure numbers and captions belong to the report
(:func:`emseat_sym.reporting.names.figure_caption`). Writing figures to files is
:func:`emseat_sym.reporting.export.save_figures`, which takes
the figures themselves or, from :func:`study_figure_jobs`, the jobs that build them
(cached, drawn in parallel). Long traces are drawn as
:class:`~emseat_sym.reporting.decimate.TraceLine` (every sample kept as data, the
envelope per pixel column drawn). The PSD figures are :mod:`emseat_sym.reporting.psd`.

Traces are a mapping (a dict or an ``np.load``-ed ``.npz``) with ``t`` (s), ``zr`` (m) and,
per run and case, ``RUN/CASE/zs``, ``RUN/CASE/zc`` (m), ``RUN/CASE/acc`` (m/s²),
``RUN/CASE/i_upper``, ``RUN/CASE/i_lower`` (A), one value per time step; ``RUN/CASE/d``
(N), when present, marks the disturbance pulses.

Examples
--------
>>> import numpy as np
>>> t = np.arange(0, 1, 1e-3)
>>> fig = fig_road(t, 0.01 * np.sin(2 * np.pi * t))
>>> len(fig.axes)
1
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Mapping, Sequence

import numpy as np

import emseat_sym.runs as registry
from emseat_sym.errors import ParameterError
from emseat_sym.io.records import trace_key
from emseat_sym.reporting.names import ROAD_FIGURE, case_label, figure_name, run_label
from emseat_sym.reporting.psd import fig_acc_psd
from emseat_sym.reporting.render import FigureJob
from emseat_sym.reporting.style import (DOUBLE_COLUMN_IN, as_trace, figure_style,
                                        legend_above, new_figure, panel_title, style_axes)
from emseat_sym.reporting.zoom import add_detail, busiest_window, pulse_spans

if TYPE_CHECKING:  # drawing loads matplotlib's figure machinery; making jobs does not
    from matplotlib.figure import Figure

__all__ = [
    "fig_road",
    "fig_tracking",
    "fig_acceleration",
    "fig_currents",
    "study_figures",
    "study_figure_jobs",
    "study_figure_names",
]

_trace = as_trace


def plot_trace(ax, x, y, **kwargs):
    """:func:`emseat_sym.reporting.decimate.plot_trace` (imported when a figure is drawn)."""
    from emseat_sym.reporting.decimate import plot_trace as draw
    return draw(ax, x, y, **kwargs)


def fig_road(t, zr, title: str = "road height under the tire") -> Figure:
    """Road height under the tire against time (mirrors paper Fig. 10).

    Parameters
    ----------
    t : array_like
        Time, s.
    zr : array_like
        Road displacement z_r, m, same length as ``t``.
    title : str, optional
        Short panel label.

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
    with figure_style():
        fig = new_figure(DOUBLE_COLUMN_IN, 2.2)
        ax = fig.add_subplot()
        plot_trace(ax, t, zr, color="tab:brown", label="road $z_r$")
        ax.set_xlim(t[0], t[-1])
        panel_title(ax, title)
        style_axes(ax, "time (s)", "road displacement $z_r$ (m)", legend=False)
    return fig


def fig_tracking(t, zs, yd, title: str, show_error: bool = True) -> Figure:
    """Seat displacement against the tracking target (mirrors paper Figs. 12/13, 15/16).

    The target is a wide pale band, the seat a thin dark line on top of it: where they
    coincide the line runs inside the band, where they part the band shows beside it.

    Parameters
    ----------
    t : array_like
        Time, s.
    zs : array_like
        Seat displacement z_s, m.
    yd : array_like
        Target y_d (ratio × body displacement), m.
    title : str
        Short panel label (run and case).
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
    with figure_style():
        fig = new_figure(DOUBLE_COLUMN_IN, 3.4 if show_error else 2.6)
        if show_error:
            ax, ax_e = fig.subplots(2, 1, sharex=True, height_ratios=[2.6, 1])
        else:
            ax, ax_e = fig.add_subplot(), None
        plot_trace(ax, t, zs, lw=0.6, color="black", label="seat $z_s$", zorder=3)
        plot_trace(ax, t, yd, lw=2.4, color="tab:orange", alpha=0.55,
                   label="target $y_d$", zorder=2, solid_capstyle="butt")
        ax.set_xlim(t[0], t[-1])
        panel_title(ax, title)
        style_axes(ax, None if show_error else "time (s)", "displacement (m)", legend=False)
        legend_above(ax, 2)
        if ax_e is not None:
            plot_trace(ax_e, t, zs - yd, color="tab:green", label="$e = z_s - y_d$")
            style_axes(ax_e, "time (s)", "error $e$ (m)", legend=False)
            panel_title(ax_e, "tracking error $e = z_s - y_d$")
    return fig


def fig_acceleration(t, accs: Mapping[str, Any], title: str,
                     colors: Mapping[str, str] | None = None,
                     detail: tuple[float, float] | None = None,
                     pulses: Sequence[tuple[float, float]] = ()) -> Figure:
    """Seat acceleration of several runs: overview and a magnified detail (Figs. 14 / 17).

    The overview draws the runs in the order given (put the passive seat first) but
    stacks them by size: the run with the largest RMS lies at the back, so every trace
    shows where it is the larger one. The detail beside it magnifies a short window in
    which the runs after the first differ most (or ``detail``), so that the controlled
    runs, which overlap at full length, can be told apart.

    Parameters
    ----------
    t : array_like
        Time, s.
    accs : mapping of str to array_like
        Legend label → seat acceleration, m/s².
    title : str
        Short panel label (the case).
    colors : mapping of str to str, optional
        Legend label → matplotlib colour; default the colour cycle.
    detail : (float, float), optional
        Window of the detail, s; default :func:`~emseat_sym.reporting.zoom.busiest_window`
        over 1 s (at most a quarter of the record).
    pulses : sequence of (float, float), optional
        Times the disturbance acts, s; shaded in both views.

    Returns
    -------
    Figure
        One axes (the overview) with one line per entry of ``accs``; the detail is its
        child axes.

    Raises
    ------
    ParameterError
        If ``accs`` is empty or an array does not match ``t``.
    """
    t = _trace("t", t)
    if not accs:
        raise ParameterError("accs is empty; give at least one label → acceleration")
    data = {label: _trace(f"accs[{label!r}]", a, t.size) for label, a in accs.items()}
    rms = {label: float(np.sqrt(np.mean(a ** 2))) for label, a in data.items()}
    # larger RMS further back; ties keep the given order
    rank = {label: i for i, label in enumerate(sorted(data, key=lambda k: -rms[k]))}
    compared = list(data.values())[1:] if len(data) > 2 else list(data.values())
    window = detail or busiest_window(t, compared, min(1.0, (t[-1] - t[0]) / 4))
    with figure_style():
        fig = new_figure(DOUBLE_COLUMN_IN, 3.9)
        # the overview fills the top; the detail and the legend are placed below by hand
        fig.get_layout_engine().set(rect=(0.0, 0.47, 1.0, 0.53))
        ax = fig.add_subplot()
        lines = []
        for label, a in data.items():
            kw = {"label": label, "zorder": 2 + rank[label]}
            if colors and label in colors:
                kw["color"] = colors[label]
            plot_trace(ax, t, a, **kw)
            lines.append((a, kw))
        for lo, hi in pulses:
            ax.axvspan(lo, hi, color="0.88", lw=0, zorder=0)
        ax.set_xlim(t[0], t[-1])
        panel_title(ax, title)
        style_axes(ax, "time (s)", "seat acceleration (m/s²)", legend=False)
        det = add_detail(ax, (0.085, 0.105, 0.56, 0.27), t, window, lines,
                         ylabel="seat acceleration (m/s²)")
        for lo, hi in pulses:
            det.axvspan(lo, hi, color="0.88", lw=0, zorder=0,
                        label="disturbance acts" if lo == pulses[0][0] else None)
        det.set_xlim(*window)
        handles, labels = det.get_legend_handles_labels()
        if pulses and not any(lo < window[1] and hi > window[0] for lo, hi in pulses):
            handles, labels = handles[:len(data)], labels[:len(data)]
        fig.legend(handles, labels, loc="center left", bbox_to_anchor=(0.68, 0.23),
                   frameon=False)
    return fig


def fig_currents(t, currents: Mapping[str, Sequence[Any]], title: str | None = None,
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
        A label above all panels; default none (the panels are labelled).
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
    letters = "abcdefghijklmnopqrstuvwxyz"
    with figure_style():
        fig = new_figure(DOUBLE_COLUMN_IN, 0.6 + 1.7 * n)
        axes = np.atleast_2d(fig.subplots(n, 2, sharex=True, sharey=True, squeeze=False))
        for row, (label, pair) in enumerate(currents.items()):
            if len(pair) != 2:
                raise ParameterError(f"currents[{label!r}] must be a pair (i_upper, "
                                     f"i_lower); got {len(pair)} items")
            for col, (which, i) in enumerate(zip(("upper", "lower"), pair)):
                ax = axes[row, col]
                plot_trace(ax, t, _trace(f"currents[{label!r}][{col}]", i, t.size),
                           color="tab:blue" if col == 0 else "tab:red",
                           label=f"$i_{{{which[0]}}}$")
                if i_max is not None:
                    ax.axhline(i_max, color="k", ls=":", lw=0.8, label="$i_{max}$")
                panel_title(ax, f"({letters[(2 * row + col) % 26]}) {label}, {which} magnet")
                style_axes(ax, "time (s)" if row == n - 1 else None,
                       "current (A)" if col == 0 else "", legend=False)
                if i_max is not None:  # under the limit line, above the usual currents
                    ax.legend(loc="upper right", bbox_to_anchor=(1.0, 0.9), ncol=2)
        axes[0, 0].set_xlim(t[0], t[-1])
        if title:
            fig.suptitle(title)
    return fig


# --------------------------------------------------------------------------- study set
def study_figures(traces: Mapping[str, Any], ratio: float = 0.5,
                  i_max: float | None = None, psd: bool = True) -> dict[str, Figure]:
    """The paper's figure set (and a few extras) from a study's traces, as Figures.

    The figures of :func:`study_figure_jobs` (same arguments, same order), built.
    """
    jobs = study_figure_jobs(traces, ratio=ratio, i_max=i_max, psd=psd)
    return {name: job.build() for name, job in jobs.items()}


def study_figure_jobs(traces: Mapping[str, Any], ratio: float = 0.5,
                      i_max: float | None = None,
                      psd: bool = True) -> dict[str, FigureJob]:
    """The paper's figure set (and a few extras) from a study's traces, as figure jobs.

    Each :class:`~emseat_sym.reporting.render.FigureJob` holds a figure function of this
    module with the exact arrays it draws (what the figure cache is keyed by); nothing
    is drawn yet. :func:`study_figures` builds them.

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
    dict of str to FigureJob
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
    plan = _figure_plan(lambda run, case: all(trace_key(run, case, q) in traces
                                              for q in ("zs", "zc")), psd)
    needed += [trace_key(run, case, q) for kind, n, run, case in plan.values()
               if kind == "tracking" and n is None for q in ("zs", "zc")]
    # read each array once: an npz mapping reads its file again on every access
    data = {key: traces[key] for key in needed}
    t = _trace("t", data["t"])

    def tr(run, case, q):
        key = trace_key(run, case, q)
        return _trace(key, data[key], t.size)

    colors = {r.label: r.color for r in shown}
    accs = {c.name: {r.label: tr(r.name, c.name, "acc") for r in shown} for c in cases}

    def job(kind, run, case):
        if kind == "road":
            return FigureJob(fig_road, (t, _trace("zr", data["zr"], t.size)))
        if kind == "tracking":
            title = f"seat and target, {run_label(run)}, {case_label(case)}"
            return FigureJob(fig_tracking, (t, tr(run, case, "zs"),
                                            ratio * tr(run, case, "zc"), title))
        if kind == "acceleration":
            key = trace_key(shown[0].name, case, "d")
            d = traces[key] if key in traces else None
            pulses = pulse_spans(t, _trace("d", d, t.size)) if d is not None else []
            return FigureJob(fig_acceleration, (t, accs[case], f"seat acceleration, "
                                                f"{case_label(case)}", colors),
                             {"pulses": pulses})
        if kind == "currents":
            pairs = {r.label: (tr(r.name, case, "i_upper"), tr(r.name, case, "i_lower"))
                     for r in shown if r.controlled}
            return FigureJob(fig_currents, (t, pairs), {"i_max": i_max}, cost=2.0)
        return FigureJob(fig_acc_psd, (t, accs[case], f"seat acceleration PSD, "
                                       f"{case_label(case)}"), {"colors": colors}, cost=2.0)

    return {name: job(kind, run, case) for name, (kind, _, run, case) in plan.items()}


def _figure_plan(present, psd: bool = True) -> dict[str, tuple]:
    """File name → (kind, paper figure number or None, run, case) of every figure of
    :func:`study_figure_jobs`, in its order; ``present(run, case)`` says whether the
    traces of a controlled run the paper does not show are there."""
    cases = list(registry.CASES.values())
    # (paper figure number or None, run, case) of every tracking figure
    tracked = [(r.paper_figures.get("tracking", {}).get(c.name), r.name, c.name)
               for r in registry.RUNS.values()
               if r.controlled and r.drive == registry.DRIVE_CURRENT for c in cases]
    tracked = [(n, run, case) for n, run, case in tracked
               if n is not None or present(run, case)]
    paper = [(n, "tracking", run, case) for n, run, case in tracked if n is not None]
    for c in cases:
        for kind in ("acceleration", "currents"):
            n = c.paper_figures.get(kind)
            if n is not None:
                paper.append((n, kind, None, c.name))
    plan = {figure_name(ROAD_FIGURE, "road"): ("road", ROAD_FIGURE, None, None)}
    for n, kind, run, case in sorted(paper, key=lambda item: item[0]):
        plan[figure_name(n, kind, run, case)] = (kind, n, run, case)
    for n, run, case in tracked:
        if n is None:
            plan[figure_name(None, "tracking", run, case)] = ("tracking", None, run, case)
    if psd:
        for c in cases:
            plan[figure_name(None, "acc_psd", case=c.name)] = ("acc_psd", None, None, c.name)
    return plan


def study_figure_names(runs, psd: bool = True) -> tuple[str, ...]:
    """The file names :func:`study_figure_jobs` gives, in its order, for a study whose
    traces hold the runs named in ``runs`` (every case), without the traces.

    Examples
    --------
    >>> study_figure_names(["passive", "sfc", "ismc"], psd=False)[:3]
    ('fig10_road.png', 'fig12_tracking_sfc_clean.png', 'fig13_tracking_ismc_clean.png')
    """
    runs = set(runs)
    return tuple(_figure_plan(lambda run, case: run in runs, psd))
