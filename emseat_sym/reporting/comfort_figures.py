"""Figures of the comfort picture: transmissibilities and the comfort trade-off.

* ``figX_bode_<kind>.png`` — Bode magnitude of each transmissibility of
  :data:`~emseat_sym.evaluation.frequency.TRANSMISSIBILITIES` for every run: the
  sampled loop linearized about the equilibrium (analytic, lines) and, for the runs the
  paper shows and the tuned passive seat, the H1 estimate from the undisturbed traces
  with its 95 % band; the Wk weighting is drawn beside.
* ``figX_comfort_tradeoff.png`` — one marker per run: Wk-weighted seat RMS against the
  suspension travel used and against the tire load RMS (undisturbed).

Examples
--------
>>> sorted(FIGURE_SUFFIX.values())
['acc_s-acc_c', 'acc_s-dz_r', 'z_s-z_r']
"""

from __future__ import annotations

from types import MappingProxyType
from typing import Mapping

import numpy as np

import emseat_sym.runs as registry

__all__ = ["FIGURE_SUFFIX", "TRADEOFF_FIGURE", "bode_figure_jobs", "bode_figures",
           "tradeoff_points", "fig_tradeoff", "tradeoff_figure", "comfort_figure_jobs",
           "comfort_figures"]

FIGURE_SUFFIX: Mapping[str, str] = MappingProxyType({
    "acc_s/acc_c": "acc_s-acc_c", "z_s/z_r": "z_s-z_r", "acc_s/dz_r": "acc_s-dz_r"})
"""Transmissibility → part of its figure's file name."""

TRADEOFF_FIGURE = "figX_comfort_tradeoff.png"


def _clean_case() -> str:
    return next(c.name for c in registry.CASES.values() if not c.disturbed)


def bode_figure_jobs(study, traces, f=None) -> dict:
    """The three Bode figures of a study (:class:`~emseat_sym.study.simulate.Study`), as jobs.

    Each run's loop is linearized once and its response evaluated once for all three
    transmissibilities (:func:`~emseat_sym.evaluation.frequency.transmissibilities`);
    the H1 estimates are computed here too, so that each job holds the curves it draws.
    Both are kept by content (:func:`~emseat_sym.cache.memoized`: the derivation, the
    plants, the frequencies and the traces the estimates read).
    """
    from emseat_sym.cache import array_digest, memoized
    from emseat_sym.evaluation.frequency import TRANSMISSIBILITIES, bode_figure
    from emseat_sym.reporting.render import FigureJob
    from emseat_sym.study.results import trace_key
    from emseat_sym.toolchain.versions import key_versions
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
    out = {}
    for kind in TRANSMISSIBILITIES:
        curves, ests = {}, {}
        for name, H in responses.items():
            run = registry.RUNS[name]
            curves[run.label] = (f, H[kind], run.color)
            if name in estimates:
                ests[run.label] = (estimates[name][kind], run.color)
        out[f"figX_bode_{FIGURE_SUFFIX[kind]}.png"] = FigureJob(
            bode_figure, (curves, kind, ests), cost=4.0)
    return out


def _bode_data(study, plants, f, measured, nperseg) -> tuple[dict, dict]:
    """Run → transmissibility → response on ``f`` of the sampled linear loop, and run →
    transmissibility → H1 estimate from the ``measured`` traces."""
    from emseat_sym.backends.control_systems import linear_loop
    from emseat_sym.evaluation.frequency import (TRANSMISSIBILITIES,
                                                 estimated_transmissibility,
                                                 transmissibilities)
    dt = study.params.sim.dt
    responses = {name: transmissibilities(
        linear_loop(plant, study.derivation.laws[name], dt=dt, cache=True), f)
        for name, plant in plants.items()}
    estimates = {name: {kind: estimated_transmissibility(kind, m, 1.0 / dt, nperseg)
                        for kind in TRANSMISSIBILITIES} for name, m in measured.items()}
    return responses, estimates


def bode_figures(study, traces, f=None) -> dict:
    """The three Bode figures of a study, built (:func:`bode_figure_jobs`)."""
    return {name: job.build() for name, job in bode_figure_jobs(study, traces, f).items()}


def tradeoff_points(results: Mapping, case: str | None = None) -> list:
    """(label, colour, travel used m, a_w m/s², tire load RMS N) of every run with them."""
    from emseat_sym.reporting.comfort_section import merged_runs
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
    """Wk-weighted seat RMS against travel used and tire load RMS, one marker per point."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    fig = Figure(figsize=(9.0, 4.0))
    FigureCanvasAgg(fig)
    ax1, ax2 = fig.subplots(1, 2, sharey=True)
    for label, color, travel, a_w, tire in points:
        ax1.plot(1e3 * travel, a_w, "o", color=color, label=label)
        ax2.plot(tire, a_w, "o", color=color)
    ax1.set_xlabel("travel used max |z_s − z_c|, mm")
    ax2.set_xlabel("tire dynamic load RMS, N")
    ax1.set_ylabel("Wk-weighted seat RMS a_w, m/s²")
    for ax in (ax1, ax2):
        ax.grid(True, alpha=0.3)
    ax1.legend(fontsize=7)
    fig.suptitle(f"Comfort, travel and road holding ({case})")
    fig.tight_layout()
    return fig


def tradeoff_figure(results: Mapping, case: str | None = None):
    """Wk-weighted seat RMS against travel used and tire load RMS, one marker per run."""
    case = _clean_case() if case is None else case
    return fig_tradeoff(tradeoff_points(results, case), case)


def comfort_figure_jobs(study, traces, results: Mapping, bode: bool = True) -> dict:
    """File name → figure job: the Bode figures (with ``bode``: they are drawn from the
    linearized loop of the ideal current sources), then the trade-off plot."""
    from emseat_sym.reporting.render import FigureJob
    case = _clean_case()
    return {**(bode_figure_jobs(study, traces) if bode else {}),
            TRADEOFF_FIGURE: FigureJob(fig_tradeoff, (tradeoff_points(results, case), case))}


def comfort_figures(study, traces, results: Mapping) -> dict:
    """File name → figure: the Bode figures, then the trade-off plot."""
    return {name: job.build() for name, job in comfort_figure_jobs(study, traces,
                                                                   results).items()}
