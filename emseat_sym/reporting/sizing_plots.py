"""Figures of the actuator sizing: the frontiers of the best reachable Wk reduction.

``sizing_frontier_gap`` shows the best reduction found at each magnet gap,
``sizing_frontier_supply`` the best against the supply voltage (copper held) and against
the copper budget (supply held). Every point is marked by the limit that binds for its
best design (a legend names them); a gap whose every candidate ended in armature contact
is drawn on the lower edge. The aim is a dotted line. Built with matplotlib's object API
under the package style (:func:`emseat_sym.reporting.style.figure_style`).

Examples
--------
>>> f = {"gap_m": 0.02, "V_bat_V": 48.0, "budget_kg": 5.0, "reduction_pct": 25.0,
...      "binds": "voltage"}
>>> r = {"aim_pct": 50.0, "V_bat_V": 48.0, "i_max_A": 5.0, "budget_kg": 5.0,
...      "frontier": [f, {**f, "gap_m": 0.016, "reduction_pct": None, "binds": "gap"}],
...      "supply_frontier": [f, {**f, "V_bat_V": 96.0, "reduction_pct": 55.0}],
...      "budget_frontier": [f]}
>>> sorted(sizing_figures(r))
['sizing_frontier_gap.png', 'sizing_frontier_supply.png']
"""

from __future__ import annotations

import math

from emseat_sym.reporting.style import DOUBLE_COLUMN_IN, SINGLE_COLUMN_IN, figure_style, new_figure

__all__ = ["LIMIT_MARKERS", "fig_gap_frontier", "fig_axes_frontier", "sizing_figures"]

LIMIT_MARKERS = {"voltage": ("o", "tab:red", "voltage (driver saturated)"),
                 "current": ("s", "tab:orange", "current (coil at i_max)"),
                 "gap": ("^", "tab:purple", "gap (contact or stroke)"),
                 "none": ("D", "tab:green", "none binds")}
"""Marker, colour and legend text of each binding limit."""


def _frontier(ax, front, key, aim, xlabel, note=None):
    ok = [f for f in front if f["reduction_pct"] is not None]
    ax.plot([f[key] for f in ok], [f["reduction_pct"] for f in ok], color="0.45", lw=0.9,
            zorder=1)
    lo = min([0.0] + [f["reduction_pct"] for f in ok])
    for limit, (marker, color, label) in LIMIT_MARKERS.items():
        pts = [f for f in front if f["binds"] == limit]
        if not pts:
            continue
        ax.scatter([f[key] for f in pts],
                   [lo if f["reduction_pct"] is None else f["reduction_pct"] for f in pts],
                   marker=marker, edgecolors=color, s=22, zorder=3, label=label,
                   facecolors=[color if f["reduction_pct"] is not None else "none"
                               for f in pts])
    for f in front:
        if f["reduction_pct"] is None:
            ax.annotate("contact", (f[key], lo), textcoords="offset points", xytext=(0, 6),
                        ha="center", fontsize="x-small")
        elif note is not None and note(f):
            ax.annotate(note(f), (f[key], f["reduction_pct"]), textcoords="offset points",
                        xytext=(0, -10), ha="center", fontsize="x-small", color="0.3")
    ax.axhline(aim, color="k", ls=":", lw=0.9, label=f"aim {aim:g} %")
    ax.set_xlabel(xlabel)
    ax.set_ylabel("best Wk reduction vs passive (%)")
    top = max([aim] + [f["reduction_pct"] for f in ok])
    ax.set_ylim(lo - 0.05 * (top - lo) - 1.0, top + 0.1 * (top - lo) + 1.0)
    ax.legend(loc="best")


def fig_gap_frontier(result: dict):
    """Best reachable reduction against the gap at rest, binding limit per point."""
    with figure_style():
        fig = new_figure(SINGLE_COLUMN_IN * 1.4, 3.0)
        ax = fig.add_subplot()
        front = [{**f, "gap_mm": 1e3 * f["gap_m"]} for f in result["frontier"]]
        _frontier(ax, front, "gap_mm", result["aim_pct"], "gap at rest δ0 (mm)")
        ax.set_title(f"{result['V_bat_V']:g} V, {result['i_max_A']:g} A, "
                     f"{result['budget_kg']:g} kg of copper per magnet")
    return fig


def _log_ticks(ax, levels) -> None:
    """A tick at every level; labels only where they do not crowd the previous one."""
    labels, last = [], None
    for v in levels:
        show = last is None or math.log10(v / last) > 0.12
        labels.append(f"{v:g}" if show else "")
        last = v if show else last
    ax.set_xticks(levels, labels)
    ax.minorticks_off()


def _uses_less(used, available, unit):
    def note(f):
        u, a = f.get(used), f.get(available)
        return f"uses {u:g} {unit}" if u is not None and a is not None and u < a else None
    return note


def fig_axes_frontier(result: dict):
    """Best reachable reduction against supply (copper held) and copper (supply held).

    A point whose best design uses less than is available (a driver limited below
    V_bat, less copper than the budget) says so under its marker.
    """
    panels = [(k, key, lab, title, note) for k, key, lab, title, note in (
        ("supply_frontier", "V_bat_V", "supply voltage V_bat (V)",
         f"at {result['budget_kg']:g} kg of copper per magnet",
         _uses_less("u_max_V", "V_bat_V", "V")),
        ("budget_frontier", "budget_kg", "copper budget per magnet (kg)",
         f"at {result['V_bat_V']:g} V", _uses_less("copper_kg", "budget_kg", "kg")))
        if len(result.get(k) or []) > 1]
    with figure_style():
        fig = new_figure(DOUBLE_COLUMN_IN, 3.0)
        axes = fig.subplots(1, len(panels), squeeze=False)[0]
        for ax, (k, key, xlabel, title, note) in zip(axes, panels):
            _frontier(ax, result[k], key, result["aim_pct"], xlabel, note)
            ax.set_xscale("log")
            _log_ticks(ax, [f[key] for f in result[k]])
            ax.margins(x=0.07)
            ax.set_title(f"{title}, {result['i_max_A']:g} A")
    return fig


def sizing_figures(result: dict) -> dict:
    """File name → figure: the gap frontier, and the supply/budget one where computed."""
    figs = {"sizing_frontier_gap.png": fig_gap_frontier(result)}
    if any(len(result.get(k) or []) > 1 for k in ("supply_frontier", "budget_frontier")):
        figs["sizing_frontier_supply.png"] = fig_axes_frontier(result)
    return figs
