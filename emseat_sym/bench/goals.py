"""The sections of ``emseat bench`` and the goals its result is judged against.

:data:`SECTIONS` names what one bench run can measure; :func:`parse_sections` checks a
user's selection. :data:`GOALS` are the response-time and throughput goals on the 2-core
development machine; :func:`evaluate_goals` reads each one's value out of a bench result
(a goal whose section did not run is reported as not measured, ``met`` None).

Examples
--------
>>> parse_sections("lanes, derive")
('derive', 'lanes')
>>> parse_sections(None) == DEFAULT_SECTIONS, parse_sections("sweep,import")
(True, ('import', 'sweep'))
>>> g = evaluate_goals({"derive": {"cached": {"median_s": 0.5}}})
>>> g["derive_cached_s"]["met"], g["study_warm_s"]["met"]
(True, None)
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

from emseat_sym.errors import ParameterError

__all__ = ["SECTIONS", "DEFAULT_SECTIONS", "QUICK", "Goal", "GOALS", "parse_sections", "evaluate_goals"]

SECTIONS = ("import", "derive", "study", "engines", "batch", "lanes", "sweep")
"""Sections of ``emseat bench``, in the order they run: the whole-process timings first
(this process idles meanwhile), then the in-process ones."""

DEFAULT_SECTIONS = SECTIONS[:-1]
"""What runs without ``--sections``: all but ``sweep`` (a 10,000-run sweep, local and on
a 2-worker Dask cluster, takes minutes on two cores; ask for it by name)."""

QUICK = {"engines": ("c",), "batch": 200, "repeat": 3, "derive_repeat": 1,
         "study_cold": 1, "study_warm": 1, "import_repeat": 3, "lane_repeat": 3}
"""What ``--quick`` cuts down to: the ``c`` engine only, a 200-run batch, three repeats,
one derive and one cold and one warm study each way, the default lane width only."""


class Goal(NamedTuple):
    """One goal: the value at ``path`` in the result compared with ``target``.

    ``cpu_path`` is the same quantity from CPU time (what idle cores would give), judged
    against the same target, so that a miss caused by a loaded machine can be told
    from a real one.
    """

    label: str
    path: tuple[str, ...]
    target: float
    at_most: bool  # True: value <= target; False: value >= target
    unit: str
    cpu_path: tuple[str, ...] | None = None


GOALS = {
    "study_warm_s": Goal("warm emseat reproduce", ("study", "warm", "median_s"), 2.5, True,
                         "s", ("study", "warm", "cpu_median_s")),
    "study_cold_s": Goal("cold emseat reproduce", ("study", "cold", "median_s"), 7.0, True,
                         "s", ("study", "cold", "cpu_median_s")),
    "derive_cached_s": Goal("cached emseat derive", ("derive", "cached", "median_s"), 0.8,
                            True, "s", ("derive", "cached", "cpu_median_s")),
    "import_s": Goal("import emseat_sym", ("import", "median_s"), 0.3, True, "s"),
    "lanes_over_threaded_map": Goal("lanes (default width) / threaded map",
                                    ("lanes", "default", "over_threaded_map"), 3.0, False, "x",
                                    ("lanes", "default", "over_threaded_map_cpu")),
    "sweep_efficiency": Goal("sweep runs/s x single-run time / cores",
                             ("sweep", "local_efficiency"), 0.85, False, "1",
                             ("sweep", "local_efficiency_cpu")),
    "sweep_dask_vs_local": Goal("Dask sweep / local sweep throughput",
                                ("sweep", "dask_vs_local"), 0.70, False, "x",
                                ("sweep", "dask_vs_local_cpu")),
    "lanes_runs_per_s": Goal("lanes (default width) runs/s",
                             ("lanes", "default", "runs_per_s"), 2500.0, False, "runs/s",
                             ("lanes", "default", "runs_per_s_idle_cores")),
}
"""The goals; times are whole-process wall medians, the lane figures wall-time rates of
the default lane width against the threaded ``map`` batch on the same scenarios."""


def parse_sections(sections: str | Sequence[str] | None) -> tuple[str, ...]:
    """The selected sections in :data:`SECTIONS` order (:data:`DEFAULT_SECTIONS` for None).

    Raises
    ------
    ParameterError
        On a name not in :data:`SECTIONS`, or a selection naming none.
    """
    if sections is None:
        return DEFAULT_SECTIONS
    names = sections.split(",") if isinstance(sections, str) else list(sections)
    names = [n.strip() for n in names if n.strip()]
    for n in names:
        if n not in SECTIONS:
            raise ParameterError(f"section {n!r} is not allowed; choose from "
                                 f"{', '.join(SECTIONS)}")
    if not names:
        raise ParameterError(f"sections = {sections!r} names no section; choose from "
                             f"{', '.join(SECTIONS)}")
    return tuple(s for s in SECTIONS if s in names)


def _lookup(result: dict, path: Sequence[str]):
    value = result
    for key in path:
        if not isinstance(value, dict) or key not in value:
            return None
        value = value[key]
    return value


def evaluate_goals(result: dict) -> dict:
    """``{key: {"label", "target", "value", "unit", "at_most", "met", "cpu_value",
    "met_cpu"}}`` for :data:`GOALS` (``cpu_value`` None where there is no CPU form).

    ``met`` is None when the value is missing (its section did not run), and for the
    lane goals when the in-process scenario is not the default one
    (``result["scenario"]["is_default"]`` false: the goals mean 30 s runs).
    """
    out = {}
    default_scenario = _lookup(result, ("scenario", "is_default")) is not False
    for key, g in GOALS.items():
        value = _lookup(result, g.path)
        cpu = _lookup(result, g.cpu_path) if g.cpu_path else None
        judged = default_scenario or g.path[0] != "lanes"
        out[key] = {"label": g.label, "target": g.target, "value": value, "unit": g.unit,
                    "at_most": g.at_most, "met": _met(g, value) if judged else None,
                    "cpu_value": cpu, "met_cpu": _met(g, cpu) if judged else None}
    return out


def _met(g: Goal, value) -> bool | None:
    if value is None:
        return None
    return bool(value <= g.target if g.at_most else value >= g.target)
