"""The report's table of the further designs' verification (``derive["extra_designs"]``).

One row per run whose design comes from :mod:`emseat_sym.symbolic.laws_extra`, with what
:mod:`emseat_sym.verify_extra` found: the loop's poles, whether they and the gains are
the designed ones, the step's overshoot and peak time (grid and exact) and the verdict.

Examples
--------
>>> further_designs_table({"designs": []}) is None
True
>>> header, rows = further_designs_table({"extra_designs": [{"name": "x",
...     "closed_loop_poles": [[-2.0, 0.0]], "poles_agree": True, "gains_agree": True,
...     "overshoot": 0.0, "overshoot_analytic": 0.0, "peak_time": None,
...     "peak_time_analytic": None, "static_gain": 1.0, "meets_specs": False}]})
>>> rows[0][:3], rows[0][-1]
(['x', '[-2]', 'yes'], 'no')
"""

from __future__ import annotations

from typing import Mapping

from emseat_sym.reporting.names import run_label
from emseat_sym.reporting.text import format_number, format_poles

__all__ = ["FURTHER_DESIGNS_NOTE", "further_designs_table"]

FURTHER_DESIGNS_NOTE = (
    "Each design is checked in its linear loop from y_d (the boundary layer inside "
    "|s| < φ, where it is linear); the exact values come from the loop's partial-fraction "
    "step response. The low-passed target's loop is the derived state feedback's.")


def _pct(x):
    return format_number(None if x is None else 100.0 * float(x))


def further_designs_table(derive: Mapping) -> tuple[list, list] | None:
    """Header and rows of the table, or None when the summary has no further designs."""
    found = derive.get("extra_designs") or []
    if not found:
        return None
    rows = [[run_label(d.get("name")), format_poles(d.get("closed_loop_poles")),
             format_number(d.get("poles_agree") and d.get("gains_agree")),
             _pct(d.get("overshoot")), _pct(d.get("overshoot_analytic")),
             format_number(d.get("peak_time")), format_number(d.get("peak_time_analytic")),
             format_number(d.get("static_gain")), format_number(d.get("meets_specs"))]
            for d in found]
    header = ["Design", "Closed-loop poles (1/s)", "Poles and gains as designed",
              "Overshoot (%)", "Overshoot, exact (%)", "Peak time (s)",
              "Peak time, exact (s)", "Static gain", "Meets specs"]
    return header, rows
