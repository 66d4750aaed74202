"""Figures of the study on the coil plant: coil currents and coil voltages (beside Fig. 18).

Examples
--------
>>> import numpy as np
>>> from emseat_sym.io.records import trace_key
>>> t = np.arange(0.0, 1.0, 1e-3)
>>> tr = {"t": t}
>>> case = next(iter(registry.CASES))
>>> for name in ("i_upper", "i_lower", "u_upper", "u_lower"):
...     tr[trace_key(registry.REFERENCE_RUN, case, name)] = np.sin(t)
>>> from emseat_sym.params import Params
>>> len(actuator_figure_jobs(tr, Params()))
2
"""

from __future__ import annotations

from typing import Mapping

import numpy as np

import emseat_sym.runs as registry
from emseat_sym.io.records import trace_key
from emseat_sym.reporting.names import COIL_TRACE, coil_figure_name, run_label
from emseat_sym.reporting.plots import plot_trace
from emseat_sym.reporting.render import FigureJob

__all__ = ["fig_coil_signals", "actuator_figure_jobs"]


def fig_coil_signals(t, signals: Mapping, unit: str, title: str, limit=None):
    """One row per run (label → (upper, lower)), upper and lower coil side by side: a
    matplotlib Figure (matplotlib is loaded here, when a figure is drawn)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    n = len(signals)
    fig = Figure(figsize=(9.0, 1.0 + 2.0 * n))
    FigureCanvasAgg(fig)
    axes = np.atleast_2d(fig.subplots(n, 2, sharex=True, sharey=True, squeeze=False))
    for row, (label, pair) in enumerate(signals.items()):
        for col, (which, x) in enumerate(zip(("upper", "lower"), pair)):
            ax = axes[row, col]
            plot_trace(ax, t, x, lw=0.6, color="tab:blue" if col == 0 else "tab:red")
            if limit is not None:
                for lim in np.atleast_1d(limit):
                    ax.axhline(lim, color="k", ls=":", lw=0.8)
            ax.set_title(f"{label}, {which} coil", fontsize="small")
            ax.grid(True, lw=0.3)
            if col == 0:
                ax.set_ylabel(unit)
    for ax in axes[-1]:
        ax.set_xlabel("time (s)")
    fig.suptitle(title)
    return fig


def actuator_figure_jobs(traces: Mapping, params) -> dict:
    """File name → figure job: coil currents and voltages of every run with coil
    voltages in ``traces``, per case (none for a study whose actuator has no coils);
    the names are :func:`~emseat_sym.reporting.names.actuator_figure_names`."""
    t = np.asarray(traces["t"])
    i_max, V_bat = params.magnet.i_max, params.magnet.V_bat
    jobs = {}
    for case in registry.CASES:
        runs = [r for r in registry.RUNS if trace_key(r, case, COIL_TRACE) in traces]
        runs = [r for r in runs if registry.RUNS[r].controlled] or runs
        if not runs:
            continue
        cur = {run_label(r): (traces[trace_key(r, case, "i_upper")],
                              traces[trace_key(r, case, "i_lower")]) for r in runs}
        vol = {run_label(r): (traces[trace_key(r, case, "u_upper")],
                              traces[trace_key(r, case, "u_lower")]) for r in runs}
        jobs[coil_figure_name("currents", case)] = FigureJob(
            fig_coil_signals, (t, cur, "current (A)",
                               f"coil currents on the coil plant, {case}", i_max),
            cost=len(runs))
        jobs[coil_figure_name("voltages", case)] = FigureJob(
            fig_coil_signals, (t, vol, "voltage (V)",
                               f"coil voltages (sample means), {case}", (-V_bat, V_bat)),
            cost=len(runs))
    return jobs

