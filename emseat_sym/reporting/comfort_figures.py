"""Figures of the comfort picture: transmissibilities and the comfort trade-off.

* ``figX_bode_<kind>.png`` — Bode magnitude and phase of each transmissibility of
  :data:`~emseat_sym.evaluation.frequency.TRANSMISSIBILITIES` for every run: the
  sampled loop linearized about the equilibrium (analytic, lines) and, for the runs the
  paper shows and the tuned passive seat, the H1 estimate from the undisturbed traces
  with its 95 % band; the Wk weighting is drawn beneath. ``figX_bode_<kind>.csv``
  (:func:`bode_csv_files`) holds the analytic curves: the frequency and, per run, the
  magnitude in dB and the phase in degrees.
* ``figX_comfort_tradeoff.png`` — one marker per run: Wk-weighted seat RMS against the
  suspension travel used and against the tire load RMS (undisturbed).

Examples
--------
>>> bode_csv_name("z_s/z_r")
'figX_bode_z_s-z_r.csv'
"""

from __future__ import annotations

from typing import Mapping, NamedTuple

import numpy as np

import emseat_sym.runs as registry
from emseat_sym._atomic import atomic_write_bytes
from emseat_sym.cache import array_digest, memoized
from emseat_sym.evaluation.frequency import (DB_REFERENCE, TRANSMISSIBILITIES, bode_db_deg,
                                             check_kind, estimated_transmissibility,
                                             transmissibilities)
from emseat_sym.evaluation.iso2631 import wk_magnitude
from emseat_sym.io.records import trace_key
from emseat_sym.io.tables import csv_bytes
from emseat_sym.reporting.comfort_section import merged_runs
from emseat_sym.reporting.names import TRADEOFF_FIGURE, bode_figure_name, case_label
from emseat_sym.reporting.render import FigureJob
from emseat_sym.reporting.style import (DOUBLE_COLUMN_IN, figure_style, new_figure,
                                        panel_title, style_axes)
from emseat_sym.system.actuators import get_actuator
from emseat_sym.toolchain.versions import key_versions

__all__ = ["TIRE_AXIS_MIN_SPAN", "BodeData", "bode_data", "bode_figure", "bode_figure_jobs",
           "bode_figures", "bode_csv_name", "bode_csv_files", "write_bode_csv",
           "tradeoff_points", "fig_tradeoff", "tradeoff_figure", "comfort_figure_jobs",
           "comfort_figure_names", "bode_figure_names",
           "comfort_figures"]

TIRE_AXIS_MIN_SPAN = 0.1
"""Smallest span of the trade-off plot's tire-load axis, as a fraction of its mean: the
runs' tire loads may differ by a fraction of a percent, which an axis fitted to them
would blow up into an apparent spread."""


class BodeData(NamedTuple):
    """The curves of the Bode figures: frequencies (Hz), run → transmissibility →
    complex response of the sampled linear loop, run → transmissibility → H1 estimate."""

    f: np.ndarray
    responses: dict
    estimates: dict


def _clean_case() -> str:
    return next(c.name for c in registry.CASES.values() if not c.disturbed)


def bode_data(study, traces, f=None) -> BodeData:
    """The analytic responses and H1 estimates of a study's Bode figures.

    Each run's loop is linearized once and its response evaluated once for all three
    transmissibilities (:func:`~emseat_sym.evaluation.frequency.transmissibilities`);
    the H1 estimates come from the undisturbed traces of the runs the paper shows and of
    the plant variants. Both are kept by content (:func:`~emseat_sym.cache.memoized`:
    the derivation, the plants, the frequencies and the traces the estimates read).
    """
    p = study.params
    f = np.logspace(-1, 2, 300) if f is None else np.asarray(f, dtype=float)
    case = _clean_case()
    shown = {r.name for r in registry.paper_runs()} | {
        r.name for r in registry.RUNS.values() if r.plant}
    plants = {run.name: (study.results[(run.name, case)].plant or p)
              for run in registry.RUNS.values() if (run.name, case) in study.results}
    n = int(np.asarray(traces["zr"]).size)
    nperseg = min(4096, 2 ** int(np.log2(max(n // 4, 1))))  # at least 4 segments
    measured = {}
    for name in plants:
        key = trace_key(name, case, "acc_c")
        if name in shown and key in traces and nperseg >= 16:
            measured[name] = {"z_r": traces["zr"], "z_s": traces[trace_key(name, case, "zs")],
                              "acc_s": traces[trace_key(name, case, "acc")],
                              "acc_c": traces[key]}
    parts = None if study.derivation.key is None else [
        "bode", study.derivation.key, p.sim.dt, {k: v.to_dict() for k, v in plants.items()},
        array_digest(f), nperseg,
        {k: array_digest(*(v[s] for s in sorted(v))) for k, v in measured.items()},
        key_versions(("numpy", "scipy"))]
    responses, estimates = memoized(
        "bode_data", parts, lambda: _bode_data(study, plants, f, measured, nperseg))
    return BodeData(f, responses, estimates)


def bode_figure_jobs(study, traces, f=None, data: BodeData | None = None) -> dict:
    """The three Bode figures of a study (:class:`~emseat_sym.study.simulate.Study`), as
    jobs, from ``data`` (default :func:`bode_data` of the study and ``f``)."""
    f, responses, estimates = bode_data(study, traces, f) if data is None else data
    out = {}
    for kind in TRANSMISSIBILITIES:
        curves, ests = {}, {}
        for name, H in responses.items():
            run = registry.RUNS[name]
            curves[run.label] = (f, H[kind], run.color)
            if name in estimates:
                ests[run.label] = (estimates[name][kind], run.color)
        out[bode_figure_name(kind)] = FigureJob(
            bode_figure, (curves, kind, ests), cost=4.0)
    return out


def bode_figure_names() -> tuple[str, ...]:
    """The file names of the Bode figures, in the order :func:`bode_figure_jobs` gives."""
    return tuple(bode_figure_name(kind) for kind in TRANSMISSIBILITIES)


def bode_csv_name(kind: str) -> str:
    """The CSV file beside the Bode figure of transmissibility ``kind``."""
    return bode_figure_name(kind)[: -len(".png")] + ".csv"


def bode_csv_files(data: BodeData) -> dict:
    """File name → CSV bytes: per transmissibility, ``f [Hz]`` and for every run
    ``RUN magnitude [dB]`` (``[dB re 1/s]`` for ``acc_s/dz_r``) and ``RUN phase [deg]``
    of the analytic curve drawn in its figure (phase as drawn: unwrapped)."""
    out = {}
    for kind in TRANSMISSIBILITIES:
        header, cols = ["f [Hz]"], [data.f]
        for name, H in data.responses.items():
            mag, ph = bode_db_deg(H[kind])
            header += [f"{name} magnitude [{DB_REFERENCE[kind]}]", f"{name} phase [deg]"]
            cols += [mag, ph]
        rows = [[repr(float(x)) for x in row] for row in zip(*cols)]
        out[bode_csv_name(kind)] = csv_bytes(header, rows)
    return out


def write_bode_csv(folder, data: BodeData) -> list:
    """Write :func:`bode_csv_files` into ``folder``; the paths written."""
    from pathlib import Path

    return [atomic_write_bytes(Path(folder) / name, payload)
            for name, payload in bode_csv_files(data).items()]


def _bode_data(study, plants, f, measured, nperseg) -> tuple[dict, dict]:
    """Run → transmissibility → response on ``f`` of the sampled linear loop, and run →
    transmissibility → H1 estimate from the ``measured`` traces."""
    from emseat_sym.backends.control_systems import linear_loop
    dt = study.params.sim.dt
    responses = {name: transmissibilities(
        linear_loop(plant, study.derivation.laws[name], dt=dt, cache=True), f)
        for name, plant in plants.items()}
    estimates = {name: {kind: estimated_transmissibility(kind, m, 1.0 / dt, nperseg)
                        for kind in TRANSMISSIBILITIES} for name, m in measured.items()}
    return responses, estimates


def _db(x) -> np.ndarray:
    with np.errstate(divide="ignore"):
        return 20.0 * np.log10(np.asarray(x, dtype=float))


def bode_figure(curves, kind: str, estimates=None, f_range=(0.1, 100.0), title=None):
    """Bode magnitude and phase of ``kind`` for several runs, the Wk weighting beneath.

    Parameters
    ----------
    curves : mapping of label to (f, H[, color])
        Analytic responses.
    kind : str
        Key of :data:`~emseat_sym.evaluation.frequency.TRANSMISSIBILITIES`.
    estimates : mapping of label to (TransferEstimate[, color]), optional
        :class:`~emseat_sym.evaluation.frequency.TransferEstimate` of each run,
        drawn as dots with their band on the magnitude; their phase is drawn beside the
        curve of the same label (shifted by whole turns onto it). Bins whose band
        reaches zero (coherence too low for an estimate) are left out.
    f_range : (float, float)
        Frequency axis, Hz.
    title : str, optional
        Panel label of the magnitude (default the transmissibility in words).

    Returns
    -------
    matplotlib.figure.Figure
        Three axes on one frequency axis: magnitude (dB), phase (°) and |Wk| (dB); one
        legend below them with a line per run and one entry for all the estimates.
    """
    from matplotlib.ticker import MaxNLocator


    kind = check_kind(kind)
    with figure_style():
        fig = new_figure(DOUBLE_COLUMN_IN, 6.4)
        ax, axp, axw = fig.subplots(3, 1, sharex=True,
                                    gridspec_kw={"height_ratios": [3, 2, 1]})
        phases = {}
        for label, spec in curves.items():
            f, H = np.asarray(spec[0], dtype=float), spec[1]
            color = spec[2] if len(spec) > 2 else None
            mag, ph = bode_db_deg(H)
            phases[label] = (f, ph)
            ax.semilogx(f, mag, label=label, color=color, lw=1.0)
            axp.semilogx(f, ph, color=color, lw=1.0)
        for label, spec in (estimates or {}).items():
            est = spec[0]
            color = spec[1] if len(spec) > 1 else None
            # bins whose band reaches zero (too little coherence) say nothing: left out
            m = (est.f >= f_range[0]) & (est.f <= f_range[1]) & (est.lower > 0)
            fe = est.f[m]
            ax.fill_between(fe, _db(est.lower[m]), _db(est.upper[m]), color=color,
                            alpha=0.2, linewidth=0)
            ax.semilogx(fe, _db(np.abs(est.H[m])), ".", ms=2.5, color=color)
            ph = np.degrees(np.angle(est.H[m]))
            if label in phases:
                ref = np.interp(fe, *phases[label])
                ph = ph + 360.0 * np.round((ref - ph) / 360.0)
            axp.semilogx(fe, ph, ".", ms=2.5, color=color)
        if estimates:
            ax.plot([], [], ".", ms=5, color="0.35",
                    label="dots: H1 estimate from the traces, shaded: its 95 % band")
        shown = [bode_db_deg(spec[1])[0][(np.asarray(spec[0]) >= f_range[0])
                                          & (np.asarray(spec[0]) <= f_range[1])]
                 for spec in curves.values()]
        shown = np.concatenate(shown)[np.isfinite(np.concatenate(shown))] if shown else []
        if len(shown):   # the curves set the range; a wide band must not squash them
            ax.set_ylim(shown.min() - 10.0, shown.max() + 10.0)
        panel_title(ax, title or TRANSMISSIBILITIES[kind])
        style_axes(ax, None, f"magnitude ({DB_REFERENCE[kind]})", legend=False)
        style_axes(axp, None, "phase (°)", legend=False)
        axp.yaxis.set_major_locator(MaxNLocator(nbins=6, steps=[1.8, 4.5, 9, 10]))
        fw = np.logspace(np.log10(f_range[0]), np.log10(f_range[1]), 400)
        axw.semilogx(fw, _db(wk_magnitude(fw)), color="k", lw=1.0)
        panel_title(axw, "ISO 2631-1 Wk weighting")
        style_axes(axw, "frequency (Hz)", "Wk (dB)", legend=False)
        axw.set_xlim(*f_range)
        for a in (ax, axp, axw):
            a.grid(True, which="minor", alpha=0.15, linewidth=0.3)
        fig.legend(*ax.get_legend_handles_labels(), loc="outside lower center", ncol=3,
                   frameon=False, columnspacing=1.2)
    return fig


def bode_figures(study, traces, f=None) -> dict:
    """The three Bode figures of a study, built (:func:`bode_figure_jobs`)."""
    return {name: job.build() for name, job in bode_figure_jobs(study, traces, f).items()}


def tradeoff_points(results: Mapping, case: str | None = None) -> list:
    """(label, colour, travel used m, a_w m/s², tire load RMS N) of every run with them."""
    case = _clean_case() if case is None else case
    points = []
    for name, cases in merged_runs(results).items():
        m = cases.get(case) or {}
        if "travel_used" not in m:
            continue
        run = registry.RUNS.get(name)
        label, color = (run.label, run.color) if run else (name, None)
        points.append((label, color, float(m["travel_used"]), float(m["acc_wk_rms"]),
                       float(m["tire_load_rms"])))
    return points


def fig_tradeoff(points, case: str):
    """Wk-weighted seat RMS against travel used and tire load RMS, one marker per point.

    The tire-load axis spans at least :data:`TIRE_AXIS_MIN_SPAN` of its mean; where the
    points lie closer together than that, a note gives their actual spread.
    """
    with figure_style():
        fig = new_figure(DOUBLE_COLUMN_IN, 3.4)
        ax1, ax2 = fig.subplots(1, 2, sharey=True)
        for label, color, travel, a_w, tire in points:
            ax1.plot(1e3 * travel, a_w, "o", ms=5, color=color, label=label)
            ax2.plot(tire, a_w, "o", ms=5, color=color)
        panel_title(ax1, f"comfort and travel, {case_label(case)}")
        panel_title(ax2, f"comfort and road holding, {case_label(case)}")
        style_axes(ax1, "travel used, max |z_s − z_c| (mm)",
                   "Wk-weighted seat RMS a_w (m/s²)", legend=False)
        style_axes(ax2, "tire dynamic load RMS (N)", "", legend=False)
        tires = np.array([p[4] for p in points], dtype=float)
        if tires.size:
            lo, hi = float(tires.min()), float(tires.max())
            mid, half = 0.5 * (lo + hi), 0.5 * TIRE_AXIS_MIN_SPAN * abs(float(tires.mean()))
            if hi - lo < 2 * half:
                ax2.set_xlim(mid - half, mid + half)
                spread = hi - lo
                rel = 100.0 * spread / abs(float(tires.mean())) if tires.mean() else 0.0
                ax2.text(0.03, 0.03, f"all runs within {spread:.3g} N ({rel:.2g} %)",
                         transform=ax2.transAxes, ha="left", va="bottom")
        fig.legend(*ax1.get_legend_handles_labels(), loc="outside lower center", ncol=3,
                   frameon=False, columnspacing=1.2)
    return fig


def tradeoff_figure(results: Mapping, case: str | None = None):
    """Wk-weighted seat RMS against travel used and tire load RMS, one marker per run."""
    case = _clean_case() if case is None else case
    return fig_tradeoff(tradeoff_points(results, case), case)


def comfort_figure_jobs(study, traces, results: Mapping, bode: BodeData | None = None,
                        with_bode: bool = True) -> dict:
    """File name → figure job: the Bode figures (from ``bode``, default :func:`bode_data`)
    when python-control's linearized loop describes the study's actuator
    (:attr:`~emseat_sym.system.actuator.Actuator.linear_model`) and ``with_bode``, then
    the trade-off plot."""
    case = _clean_case()
    linear = get_actuator(study.actuator).linear_model and with_bode
    return {**(bode_figure_jobs(study, traces, data=bode) if linear else {}),
            TRADEOFF_FIGURE: FigureJob(fig_tradeoff, (tradeoff_points(results, case), case))}


def comfort_figure_names(linear: bool) -> tuple[str, ...]:
    """The file names :func:`comfort_figure_jobs` gives, in its order, for an actuator
    with (``linear``) or without python-control's linearized loop."""
    return (bode_figure_names() if linear else ()) + (TRADEOFF_FIGURE,)


def comfort_figures(study, traces, results: Mapping) -> dict:
    """File name → figure: the Bode figures, then the trade-off plot."""
    return {name: job.build() for name, job in comfort_figure_jobs(study, traces,
                                                                   results).items()}
