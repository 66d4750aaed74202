"""The sections of ``emseat bench`` and the goals its result is judged against.

:data:`SECTIONS` names what one bench run can measure; :func:`parse_sections` checks a
user's selection. :data:`GOALS` are the response-time and throughput goals on the 2-core
development machine; :func:`evaluate_goals` reads each one's value out of a bench result
(a goal whose section did not run is reported as not measured, ``met`` None).

Goals written on one machine are read on another through :func:`machine_speed`: the
compiled 30 s run here against :data:`GOAL_MACHINE_C_RUN_S`, where the goals were
written. Each time goal is also judged with its value divided by that slowdown (a rate
multiplied by it), labelled *scaled*; the raw value stays the verdict.

Examples
--------
>>> parse_sections("lanes, derive")
('derive', 'lanes')
>>> parse_sections(None) == DEFAULT_SECTIONS, parse_sections("sweep,import")
(True, ('import', 'sweep'))
>>> g = evaluate_goals({"derive": {"cached": {"median_s": 0.5}}})
>>> g["derive_cached_s"]["met"], g["study_warm_s"]["met"]
(True, None)
>>> m = machine_speed(5.1e-3)
>>> round(m["slowdown"], 3)
2.0
>>> g = evaluate_goals({"derive": {"cached": {"median_s": 1.2}}, "machine_speed": m})
>>> g["derive_cached_s"]["met"], round(g["derive_cached_s"]["scaled_value"], 3), g["derive_cached_s"]["met_scaled"]
(False, 0.6, True)
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

from emseat_sym.errors import ParameterError

__all__ = ["SECTIONS", "NAMED_ONLY", "DEFAULT_SECTIONS", "QUICK", "Goal", "GOALS", "GOAL_MACHINE_C_RUN_S",
           "SCALED_UNITS", "parse_sections", "machine_speed", "evaluate_goals"]

SECTIONS = ("import", "derive", "study", "whatif", "cold", "retune", "codegen", "engines",
            "batch", "lanes", "sweep", "mcu")
"""Sections of ``emseat bench``, in the order they run: the whole-process timings first
(this process idles meanwhile), then the in-process ones."""

NAMED_ONLY = {"whatif": "emseat reproduce after a study with one parameter changed and "
                        "with a new road seed, beside the exact repeat",
              "cold": "emseat reproduce on a fresh cache, beside the exact repeat",
              "retune": "emseat sweep --retune over two grid points new to the cache, "
                        "beside the exact repeat",
              "codegen": "emseat codegen after a derive, its CPU seconds",
              "sweep": "a 10,000-run sweep, local and on Dask",
              "mcu": "the float controller against the double one, in the loop and on a "
                     "Cortex-M4F in QEMU"}
"""The sections that run only when named, and what they are."""

DEFAULT_SECTIONS = tuple(s for s in SECTIONS if s not in NAMED_ONLY)
"""What runs without ``--sections``: all but :data:`NAMED_ONLY` (the sweep takes minutes
on two cores, on a 2-worker Dask cluster too; ``mcu`` needs the ARM tools and QEMU)."""

QUICK = {"engines": ("c",), "batch": 200, "repeat": 3, "derive_repeat": 1,
         "study_cold": 1, "study_warm": 1, "import_repeat": 3, "lane_repeat": 3,
         "whatif_repeat": 1, "cold_repeat": 1, "retune_repeat": 1, "codegen_repeat": 1}
"""What ``--quick`` cuts down to: the ``c`` engine only, a 200-run batch, three repeats,
one derive and one cold and one warm study each way, one of each what-if study, one
fresh-cache study, one retuned sweep and one codegen, the default lane width only."""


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
    "whatif_parameter_s": Goal("emseat reproduce, one parameter changed",
                               ("whatif", "parameter", "median_s"), 3.0, True, "s",
                               ("whatif", "parameter", "cpu_median_s")),
    "whatif_seed_s": Goal("emseat reproduce, a new road seed", ("whatif", "seed", "median_s"),
                          2.5, True, "s", ("whatif", "seed", "cpu_median_s")),
    "cold_fresh_s": Goal("emseat reproduce, fresh cache", ("cold", "fresh", "median_s"), 8.0,
                         True, "s", ("cold", "fresh", "cpu_median_s")),
    "codegen_cpu_s": Goal("emseat codegen, CPU", ("codegen", "codegen", "cpu_median_s"),
                          15.0, True, "s"),
    "derive_cached_s": Goal("cached emseat derive", ("derive", "cached", "median_s"), 0.8,
                            True, "s", ("derive", "cached", "cpu_median_s")),
    "derive_changed_s": Goal("emseat derive with a changed m_s",
                             ("derive", "changed", "plant", "median_s"), 1.0, True, "s",
                             ("derive", "changed", "plant", "cpu_median_s")),
    "import_s": Goal("import emseat_sym", ("import", "median_s"), 0.3, True, "s"),
    "lanes_over_threaded_map": Goal("lanes (default width) / threaded map",
                                    ("lanes", "default", "over_threaded_map"), 3.0, False, "x",
                                    ("lanes", "default", "over_threaded_map_cpu")),
    "sweep_efficiency": Goal("sweep runs/s x single-run time / cores",
                             ("sweep", "local_efficiency"), 0.85, False, "1",
                             ("sweep", "local_efficiency_cpu")),
    "sweep_runs_per_s": Goal("sweep runs/s (local, measures in the loop)",
                             ("sweep", "local_runs_per_s"), 1000.0, False, "runs/s",
                             ("sweep", "local_runs_per_s_idle_cores")),
    "sweep_dask_vs_local": Goal("Dask sweep / local sweep throughput",
                                ("sweep", "dask_vs_local"), 0.70, False, "x",
                                ("sweep", "dask_vs_local_cpu")),
    "lanes_runs_per_s": Goal("lanes (default width) runs/s",
                             ("lanes", "default", "runs_per_s"), 2500.0, False, "runs/s",
                             ("lanes", "default", "runs_per_s_idle_cores")),
}
"""The goals; times are whole-process wall medians, the lane figures wall-time rates of
the default lane width against the threaded ``map`` batch on the same scenarios."""


GOAL_MACHINE_C_RUN_S = (2.4e-3, 2.7e-3)
"""The compiled 30 s run of the bench (engine ``c``, the default scenario) on the machine
the goals were written on, s: the range seen there, whose middle is the yardstick."""

SCALED_UNITS = ("s", "runs/s")
"""Units of the goals that are scaled by the machine's slowdown (the others are ratios of
two numbers measured on the same machine)."""


def machine_speed(c_run_s: float, source: str = "engines") -> dict:
    """How this machine compares with the goals' machine, from its compiled 30 s run
    (the fastest of the bench's repeated calls).

    Returns
    -------
    dict
        ``{"c_run_s", "reference_s": [low, high], "slowdown", "source"}``; ``slowdown`` is
        ``c_run_s`` over the middle of :data:`GOAL_MACHINE_C_RUN_S` (2: half as fast),
        ``source`` says where ``c_run_s`` was measured (``engines`` or ``probe``).
    """
    low, high = GOAL_MACHINE_C_RUN_S
    return {"c_run_s": float(c_run_s), "reference_s": [low, high],
            "slowdown": float(c_run_s) / ((low + high) / 2), "source": source}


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
    "met_cpu", "scaled_value", "met_scaled", "scaled_cpu_value", "met_scaled_cpu"}}``
    for :data:`GOALS` (``cpu_value`` None where there is no CPU form).

    ``met`` is None when the value is missing (its section did not run), and for the
    lane goals when the in-process scenario is not the default one
    (``result["scenario"]["is_default"]`` false: the goals mean 30 s runs). The
    ``scaled`` forms are the values as the goals' machine would see them, by
    ``result["machine_speed"]["slowdown"]`` (:func:`machine_speed`); None without it or
    for a goal in a unit not in :data:`SCALED_UNITS`. ``met`` is the verdict.
    """
    out = {}
    default_scenario = _lookup(result, ("scenario", "is_default")) is not False
    slowdown = _lookup(result, ("machine_speed", "slowdown"))
    for key, g in GOALS.items():
        value = _lookup(result, g.path)
        cpu = _lookup(result, g.cpu_path) if g.cpu_path else None
        judged = default_scenario or g.path[0] != "lanes"
        scaled, scaled_cpu = _scaled(g, value, slowdown), _scaled(g, cpu, slowdown)
        out[key] = {"label": g.label, "target": g.target, "value": value, "unit": g.unit,
                    "at_most": g.at_most, "met": _met(g, value) if judged else None,
                    "cpu_value": cpu, "met_cpu": _met(g, cpu) if judged else None,
                    "scaled_value": scaled, "met_scaled": _met(g, scaled) if judged else None,
                    "scaled_cpu_value": scaled_cpu,
                    "met_scaled_cpu": _met(g, scaled_cpu) if judged else None}
    return out


def _scaled(g: Goal, value, slowdown):
    if value is None or not slowdown or g.unit not in SCALED_UNITS:
        return None
    return value / slowdown if g.unit == "s" else value * slowdown


def _met(g: Goal, value) -> bool | None:
    if value is None:
        return None
    return bool(value <= g.target if g.at_most else value >= g.target)
