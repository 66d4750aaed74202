"""What the sizing aim would take: the best reachable reduction against supply and copper.

:func:`emseat_sym.study.sizing.size` finds the best design at one supply voltage V_bat
and one copper budget per magnet. When that misses the aim, the same search answers what
would reach it: on a coarse grid (the search's best pole pair, a handful of gaps and
magnet coefficients, one bias current), seeded with the best design of every point
already searched and refined locally, at other supplies with the copper held, at other
budgets with the supply held, and at the largest of both together. Where an axis first
reaches the aim, its bracket is halved twice (geometric midpoints) to narrow the answer. The supply and the
copper are run-time inputs of the compiled drives, so nothing is built again.

A larger supply or budget can never make the best reachable reduction worse: the driver
can always be limited below V_bat and the winding can use less copper than the budget.
The search models exactly that: each seed keeps the driver limit and the copper it used
(``u_max_V``, ``copper_kg``), so a point finds at least what the points below it found,
and the frontier is monotone up to the search's resolution (a bisection midpoint may find
a design its upper neighbour did not try).

Examples
--------
>>> axis_levels(48.0, 5.0, True, None, ())
((48.0, 200.0, 800.0), ())
>>> axis_levels(48.0, 7.5, False, "24,96", "10")
((24.0, 48.0, 96.0), (7.5, 10.0))
"""

from __future__ import annotations

import math

from emseat_sym.errors import ParameterError
from emseat_sym.params import PLAUSIBLE
from emseat_sym.progress import say
from emseat_sym.study.sizing_design import (check_levels, point_summary, quick_note,
                                            reduction_text, score)

__all__ = ["SUPPLIES_V", "BUDGETS_KG", "QUICK_SUPPLIES_V", "QUICK_BUDGETS_KG",
           "COPPER_PLAUSIBLE_KG", "check_copper", "axis_levels", "axes", "what_it_takes",
           "axes_text"]

SUPPLIES_V = (48.0, 96.0, 200.0, 400.0, 800.0)
"""Supply voltages of the supply frontier, V: the vehicle battery, a 96 V pack, and up to
an 800 V traction pack."""

BUDGETS_KG = (5.0, 10.0, 20.0, 40.0)
"""Copper budgets per magnet of the budget frontier, kg."""

QUICK_SUPPLIES_V = (48.0, 200.0, 800.0)
"""The supply frontier of ``--quick``, V."""

QUICK_BUDGETS_KG = (5.0, 20.0)
"""The budget frontier of ``--quick``, kg."""

# the coarse grid of each point besides the seeds: gaps (m), K (N m²/A²), i0 / i_max
# and how many times the bracket where an axis first reaches the aim is halved
_GRID = {"gaps": (0.02, 0.03, 0.05), "Ks": (5e-3, 1.5e-2, 4e-2, 0.1), "bias": (0.2,),
         "rounds": 2, "bisect": 2}
_QUICK_GRID = {"gaps": (0.03,), "Ks": (2e-2,), "bias": (0.4,), "rounds": 1, "bisect": 0}
_REFINE = ((0.8, 1.0, 1.25), (0.7, 1.0, 1.4), (1.0,))

COPPER_PLAUSIBLE_KG = (0.05, 100.0)
"""Plausible copper mass of the two coils of a seat actuator, kg."""


def check_copper(name: str, mass: float, allow_implausible: bool = False) -> float:
    """``mass`` (kg), or a ParameterError if it lies outside :data:`COPPER_PLAUSIBLE_KG`
    (unless ``allow_implausible``)."""
    lo, hi = COPPER_PLAUSIBLE_KG
    if not allow_implausible and not lo <= mass <= hi:
        raise ParameterError(f"{name} {mass:g} kg is outside the plausible copper mass "
                             f"[{lo:g}, {hi:g}] kg; pass --allow-implausible to use it anyway")
    return mass


def axis_levels(V_bat: float, budget: float, quick: bool, supplies,
                budgets, allow_implausible: bool = False) -> tuple[tuple, tuple]:
    """The supplies (V) and budgets (kg) of the axes, each with the search's own value.

    ``None`` takes the defaults (quick or not), ``()`` or ``"none"`` skips that axis;
    any other value is checked (:func:`~emseat_sym.study.sizing_design.check_levels`; empty
    text is refused, not read as a skip), and each supply must be a plausible
    ``V_bat`` unless ``allow_implausible``.
    """
    def levels(values, default, own, name, unit):
        if values is None:
            values = default
        if (isinstance(values, str) and values.strip().lower() == "none") or \
                (isinstance(values, (list, tuple)) and len(values) == 0):
            return ()
        return tuple(sorted(set(check_levels(name, values, unit)) | {float(own)}))
    volts = levels(supplies, QUICK_SUPPLIES_V if quick else SUPPLIES_V, V_bat,
                   "--supplies", "V")
    lo, hi = PLAUSIBLE["V_bat"]
    for v in volts:
        if not allow_implausible and not lo <= v <= hi:
            raise ParameterError(f"--supplies {v:g} V is outside the plausible range of "
                                 f"V_bat [{lo:g}, {hi:g}] V; pass --allow-implausible to "
                                 f"use it anyway")
    kgs = levels(budgets, QUICK_BUDGETS_KG if quick else BUDGETS_KG, budget, "--budgets", "kg")
    for m in kgs:
        check_copper("--budgets", m, allow_implausible)
    return volts, kgs


def axes(search, main: dict, supplies, budgets, quick: bool) -> dict:
    """Supply and budget frontiers, the combined corner and the verdict (``size``'s keys).

    ``search`` is the :class:`~emseat_sym.study.sizing_design.SizingSearch` of ``main`` (the
    result at its own supply and budget), whose compiled drives and passive seat are reused.
    """
    grid = _QUICK_GRID if quick else _GRID
    i_max = search.base.magnet.i_max
    pole = main["best"]["pole"]
    V0, m0 = main["V_bat_V"], main["budget_kg"]
    points = {(V0, m0): main["candidates"]}
    extra: list[dict] = []

    def point(V, m):
        if (V, m) not in points:
            say(search.progress, f"sizing at {V:g} V, {i_max:g} A, {m:g} kg of copper ...")
            seeds = [rows[0] for rows in points.values() if rows[0]["reduction_pct"] is not None]
            rows = search.search(V, m, grid["gaps"], grid["Ks"],
                                 tuple(f * i_max for f in grid["bias"]), (pole,),
                                 grid["rounds"], seeds=seeds, refine=_REFINE)
            points[(V, m)] = rows
            extra.extend(rows)
        return point_summary(points[(V, m)])

    def near_first(levels, own):
        return sorted(levels, key=lambda v: (abs(v - own), v))

    def bisect(front: dict, at) -> dict:
        for _ in range(grid["bisect"]):   # halve the bracket (geometrically) that reaches it
            levels = sorted(front)
            hit = next((k for k, v in enumerate(levels) if score(front[v]) >= main["aim_pct"]),
                       None)
            if not hit:
                break
            lo, hi = levels[hit - 1], levels[hit]
            mid = float(f"{math.sqrt(lo * hi):.2g}")
            if not lo < mid < hi:
                break
            front[mid] = at(mid)
        return front

    supply = bisect({V: point(V, m0) for V in near_first(supplies, V0)},
                    lambda V: point(V, m0))
    budget = bisect({m: point(V0, m) for m in near_first(budgets, m0)},
                    lambda m: point(V0, m))
    combined = None
    if supplies and budgets and (max(supplies) > V0 or max(budgets) > m0):
        combined = point(max(supplies), max(budgets))
    out = {"supply_frontier": [supply[V] for V in sorted(supply)],
           "budget_frontier": [budget[m] for m in sorted(budget)],
           "combined": combined, "axis_candidates": extra}
    out["what_it_takes"] = what_it_takes({**main, **out})
    return out


def _reaching(frontier, aim):
    for k, f in enumerate(frontier):
        if f["reduction_pct"] is not None and f["reduction_pct"] >= aim:
            return f, (frontier[k - 1] if k else None)
    return None, None


def _binds(f) -> str:
    return "no limit binds" if f["binds"] == "none" else f"the {f['binds']} limit binds"


def _pct(f) -> str:
    return "n/a" if f is None else reduction_text(f)


def what_it_takes(result: dict) -> dict:
    """The smallest supply and budget on the axes that reach the aim, and the verdict.

    ``supply_V`` / ``budget_kg`` are None where no level on the axis reaches it. With
    ``robustness`` in ``result``, its sentence ends the verdict.
    """
    aim = result["aim_pct"]
    V0, m0 = result["V_bat_V"], result["budget_kg"]
    sentences = [quick_note(result)] if result.get("quick") else []
    if result["aim_met"]:
        sentences.append(f"The {aim:g} % aim is met at {V0:g} V with {m0:g} kg of copper "
                         f"per magnet ({_pct(result['best'])}).")
    else:
        b = result["best"]
        sentences.append(f"At {V0:g} V, {result['i_max_A']:g} A and {m0:g} kg of copper "
                         f"per magnet the best design reaches {_pct(b)}, short of the "
                         f"{aim:g} % aim; {_binds(b)}.")
    found = {}
    for axis, key, unit, held in (("supply_frontier", "V_bat_V", "V", f"{m0:g} kg"),
                                  ("budget_frontier", "budget_kg", "kg", f"{V0:g} V")):
        front = result.get(axis) or []
        if len(front) < 2:
            found[key] = None
            continue
        hit, below = _reaching(front, aim)
        found[key] = None if hit is None else hit[key]
        what = "a supply" if unit == "V" else "a copper budget"
        if hit is None:
            top = max(front, key=lambda f: f[key])
            best = max(front, key=score)
            used = top["u_max_V" if unit == "V" else "copper_kg"]
            still = (f" With {top[key]:g} {unit} available the best design still uses only "
                     f"{used:g} {unit}." if used is not None and used < top[key] else "")
            sentences.append(
                f"No {what[2:]} up to {top[key]:g} {unit} (at {held}) reaches it: the best "
                f"is {_pct(best)} at {best[key]:g} {unit}, where {_binds(best)}.{still}")
        elif below is None:
            sentences.append(f"It is reached at {hit[key]:g} {unit} (at {held}): {_pct(hit)}.")
        else:
            sentences.append(
                f"It takes {what} between {below[key]:g} and {hit[key]:g} {unit} (at {held}): "
                f"{_pct(below)} at {below[key]:g} {unit}, {_pct(hit)} at {hit[key]:g} {unit}.")
    c = result.get("combined")
    if c is not None:
        sentences.append(f"With both, {c['V_bat_V']:g} V and {c['budget_kg']:g} kg, the "
                         f"best is {_pct(c)} ({_binds(c)}).")
    if result.get("robustness"):
        sentences.append(result["robustness"]["verdict"])
    return {"aim_pct": aim, "supply_V": found.get("V_bat_V"), "budget_kg": found.get("budget_kg"),
            "verdict": " ".join(sentences)}


def axes_text(result: dict) -> list[str]:
    """Text lines of the frontiers against supply and budget, and the verdict."""
    lines = []
    for axis, key, unit, held in (("supply_frontier", "V_bat_V", "V", "kg"),
                                  ("budget_frontier", "budget_kg", "kg", "V")):
        front = result.get(axis) or []
        if len(front) > 1:
            at = result["budget_kg"] if unit == "V" else result["V_bat_V"]
            lines.append(f"Against {'supply' if unit == 'V' else 'copper'} (at {at:g} {held}): "
                         + ", ".join(f"{f[key]:g} {unit}: {_pct(f)} ({f['binds']})"
                                     for f in front))
    if result.get("what_it_takes"):
        lines.append(result["what_it_takes"]["verdict"])
    return lines
