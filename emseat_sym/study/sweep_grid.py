"""Sweep grids: axis specs parsed and checked, and the plan of scenarios they span.

A grid maps parameter names (the fields of :class:`~emseat_sym.params.Params`) to the
values a sweep visits. An axis is written as text the way the command line takes it:

* ``m_s=55:120:14`` — 14 values from 55 to 120 inclusive (start:stop:count);
* ``speed_kmh=30,60,90`` — listed values;
* ``road_class=A,B,C,D,E`` — listed choices of a text parameter;

or as a sequence of values in Python or a TOML ``[grid]`` table. Every value and every
grid point is checked before anything runs, and a bad one raises
:class:`~emseat_sym.errors.ParameterError` in one line.

Examples
--------
>>> parse_axis("m_s=55:65:3")
('m_s', (55.0, 60.0, 65.0))
>>> parse_axis("road_class=A,C")
('road_class', ('A', 'C'))
>>> plan = sweep_plan(Params(), {"m_s": "70,90"}, seeds=2, laws="passive,ismc")
>>> plan.shape, plan.n_scenarios, plan.n_runs
((2, 2), 4, 16)
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from emseat_sym.errors import ParameterError
from emseat_sym.limits import check_work, sweep_work
from emseat_sym.params import (Params, check_value, field_info, parse_assignment,
                               read_toml)
from emseat_sym.paramspec import shown
from emseat_sym.runs import CASES, REFERENCE_RUN, RUNS
from emseat_sym.system.actuators import get_actuator


def sweep_runs(actuator: Any = "ideal") -> dict:
    """The runs a sweep on ``actuator`` can simulate, by name: those the actuator drives
    (:meth:`~emseat_sym.system.actuator.Actuator.runs`) on the nominal plant (a run that
    tunes its own plant, such as the Wk-optimal passive damper, is found per study, not
    per grid point)."""
    return {r.name: r for r in get_actuator(actuator).runs() if not r.plant}

__all__ = [
    "REFUSED_AXES",
    "allowed_axes",
    "parse_axis",
    "axis_values",
    "parse_seeds",
    "parse_names",
    "load_sweep_toml",
    "STUDY_BUILD_RUNS",
    "SweepPlan",
    "sweep_plan",
    "sweep_runs",
]

REFUSED_AXES: Mapping[str, str] = {
    "dt": "it changes the compiled step",
    "t_end": "it changes the compiled run length",
    "seed": "road seeds are their own dimension; use seeds=N (--seeds N)",
}
"""Parameters a grid may not sweep, and why."""

_MAX_VALUES = 100_000
_MAX_RUNS = 10 ** 8


def allowed_axes() -> tuple[str, ...]:
    """Every parameter name a grid axis may take, in declaration order."""
    return tuple(fi.name for fi in Params.describe() if fi.name not in REFUSED_AXES)


def _check_axis_name(name: str) -> str:
    if not isinstance(name, str):
        raise ParameterError(f"grid axis name {shown(name)} is not text; allowed: "
                             f"{', '.join(allowed_axes())}")
    name = name.strip()
    base = name.split(".", 1)[-1]
    if base in REFUSED_AXES:
        raise ParameterError(f"grid axis {base!r} is not allowed: {REFUSED_AXES[base]}")
    try:
        fi = field_info(name)
    except ParameterError:
        raise ParameterError(f"unknown grid axis {shown(name)}; allowed: "
                             f"{', '.join(allowed_axes())}") from None
    return fi.name


def _is_text(name: str) -> bool:
    return isinstance(field_info(name).default, str)


def _typed(name: str, raw: Any) -> Any:
    if isinstance(raw, str):
        raw = parse_assignment(f"{name}={raw.strip()}")[1]
    if isinstance(raw, (bool, np.bool_)):
        raise ParameterError(f"grid axis {name}: {raw!r} is not a number")
    if isinstance(raw, (np.integer, np.floating)):
        raw = raw.item()
    try:
        return check_value(name, raw)
    except ParameterError as exc:
        raise ParameterError(f"grid axis {name}: {exc}") from None


def _range_values(name: str, text: str) -> tuple[float, ...]:
    parts = [s.strip() for s in text.split(":")]
    if len(parts) != 3 or not all(parts):
        raise ParameterError(f"grid axis {name} = {shown(text)} must be start:stop:count")
    start, stop = (float(_typed(name, s)) for s in parts[:2])   # each finite, in range
    try:
        count = int(parts[2])
    except ValueError:
        raise ParameterError(f"grid axis {name}: count {shown(parts[2])} is not a whole "
                             f"number; allowed 1 .. {_MAX_VALUES}") from None
    if not 1 <= count <= _MAX_VALUES:
        raise ParameterError(f"grid axis {name}: count {shown(count)} is out of range; "
                             f"allowed 1 .. {_MAX_VALUES}")
    if stop < start:
        raise ParameterError(f"grid axis {name} = {shown(text)} is a reversed range; "
                             f"allowed start <= stop")
    if count == 1 and stop != start:
        raise ParameterError(f"grid axis {name} = {shown(text)}: one value cannot span "
                             f"{start:g}..{stop:g}; allowed count >= 2")
    if count > 1 and stop == start:
        raise ParameterError(f"grid axis {name} = {shown(text)} is an empty range; allowed "
                             f"start < stop (or a single value)")
    return tuple(float(v) for v in np.linspace(start, stop, count))


def axis_values(name: str, spec: Any) -> tuple[str, tuple]:
    """The checked name and values of one axis from text or a sequence.

    Raises
    ------
    ParameterError
        On an unknown or refused name, an empty, reversed or duplicated set of values,
        a bad count or a value the parameter does not allow.
    """
    name = _check_axis_name(name)
    if isinstance(spec, str):
        text = spec.strip()
        if not text:
            raise ParameterError(f"grid axis {name} has no values")
        if ":" in text and not _is_text(name):
            values = _range_values(name, text)
        else:
            values = tuple(_typed(name, s) for s in text.split(",") if s.strip())
    elif isinstance(spec, (int, float, np.integer, np.floating)) \
            and not isinstance(spec, bool):
        values = (_typed(name, spec),)
    elif isinstance(spec, (Mapping, bytes, bool)) or not isinstance(spec, Sequence) \
            and not isinstance(spec, np.ndarray):
        raise ParameterError(f"grid axis {name} = {shown(spec)} is neither text nor a "
                             f"sequence of values")
    else:
        values = tuple(_typed(name, v) for v in spec)
    if not values:
        raise ParameterError(f"grid axis {name} has no values")
    if len(values) > _MAX_VALUES:
        raise ParameterError(f"grid axis {name} has {len(values)} values; allowed at "
                             f"most {_MAX_VALUES}")
    if len(set(values)) != len(values):
        raise ParameterError(f"grid axis {name} repeats a value: {shown(values)}")
    # Each value is in its own range (_typed); against the nominal values of the others,
    # the smallest and largest number stand for all, as every check between
    # parameters bounds each one to an interval.
    nominal = Params()
    for v in values if _is_text(name) else {min(values), max(values)}:
        try:
            nominal.with_overrides({name: v})
        except ParameterError as exc:
            raise ParameterError(f"grid axis {name}: {exc}") from None
    if not _is_text(name):
        values = tuple(float(v) for v in values)
    return name, values


def parse_axis(text: str) -> tuple[str, tuple]:
    """Split ``name=spec`` (the CLI's ``--grid``) into the checked name and values."""
    if not isinstance(text, str) or "=" not in text:
        raise ParameterError(f"--grid {shown(text)} must have the form "
                             f"name=start:stop:count or name=v1,v2,...")
    name, spec = text.split("=", 1)
    return axis_values(name, spec)


def parse_seeds(seeds: Any) -> tuple[int, ...]:
    """``N`` (seeds 0..N-1) or a sequence of distinct non-negative whole seeds.

    Text is refused, not read character by character (``"20"`` is not seeds 2 and 0).
    """
    if isinstance(seeds, (bool, np.bool_)):
        raise ParameterError(f"seeds = {seeds!r} is not allowed; give a count or a list")
    if isinstance(seeds, (int, np.integer)):
        if not 1 <= int(seeds) <= _MAX_VALUES:
            raise ParameterError(f"seeds = {shown(int(seeds))} is out of range; allowed "
                                 f"1 .. {_MAX_VALUES}")
        return tuple(range(int(seeds)))
    if isinstance(seeds, (str, bytes, Mapping)) or not isinstance(seeds, (Sequence,
                                                                          np.ndarray)):
        raise ParameterError(f"seeds = {shown(seeds)} is not allowed; give a count "
                             f"(1 .. {_MAX_VALUES}) or a list of whole numbers")
    if len(seeds) > _MAX_VALUES:
        raise ParameterError(f"seeds has {len(seeds)} values; allowed at most {_MAX_VALUES}")
    out = tuple(check_value("seed", s) for s in seeds)
    if not out or len(set(out)) != len(out):
        raise ParameterError(f"seeds = {shown(seeds)} must be distinct whole numbers >= 0, "
                             f"at least one")
    return out


def parse_names(given: Any, registry: Mapping, what: str) -> tuple[str, ...]:
    """Names of ``registry`` (runs or cases) from a list or comma text; all if None."""
    if given is None:
        return tuple(registry)
    if isinstance(given, str):
        given = [s.strip() for s in given.split(",") if s.strip()]
    if isinstance(given, Mapping) or not isinstance(given, (Sequence, np.ndarray)) or \
            not all(isinstance(n, str) for n in given):
        raise ParameterError(f"{what} = {shown(given)} is not allowed; give names of "
                             f"{', '.join(registry)} as a list or comma-separated text")
    given = tuple(given)
    if not given or len(set(given)) != len(given):
        raise ParameterError(f"{what} = {shown(given)} must name distinct entries of "
                             f"{', '.join(registry)}")
    for name in given:
        if name not in registry:
            why = " (it drives another plant or tunes its own)" if name in RUNS else ""
            raise ParameterError(f"{what[:-1]} = {shown(name)} is not allowed{why}; "
                                 f"choose one of {', '.join(registry)}")
    return tuple(n for n in registry if n in given)   # registry order


def load_sweep_toml(path) -> dict:
    """A sweep from TOML: ``[grid]`` axis = "spec" or [values]; ``seeds``, ``laws``,
    ``cases``, ``retune`` at the top level; ``[params]`` overrides of the nominal values.

    Returns a dict with the keys present (``grid`` always).
    """
    path = Path(path)
    data = read_toml(path, "sweep file")
    allowed = ("grid", "seeds", "laws", "cases", "retune", "params", "plant")
    unknown = sorted(set(data) - set(allowed))
    if unknown:
        raise ParameterError(f"sweep file {str(path)!r}: unknown key {unknown[0]!r}; "
                             f"allowed: {', '.join(allowed)}")
    grid = data.get("grid", {})
    if not isinstance(grid, Mapping):
        raise ParameterError(f"sweep file {str(path)!r}: [grid] must be a table")
    if "retune" in data and not isinstance(data["retune"], bool):
        raise ParameterError(f"sweep file {str(path)!r}: retune = {shown(data['retune'])} "
                             f"is not allowed; true or false")
    if "params" in data and not isinstance(data["params"], Mapping):
        raise ParameterError(f"sweep file {str(path)!r}: [params] must be a table")
    out = dict(data)
    try:
        out["grid"] = dict(axis_values(k, v) for k, v in grid.items())
        for key in ("seeds",):
            if key in out:
                parse_seeds(out[key])
        plant = out.get("plant", "ideal")
        if not isinstance(plant, str):
            raise ParameterError(f"plant = {shown(plant)} is not allowed; give an "
                                 f"actuator's name as text")
        for key, registry in (("laws", sweep_runs(plant)), ("cases", CASES)):
            if key in out:
                parse_names(out[key], registry, key)
    except ParameterError as exc:
        raise ParameterError(f"sweep file {str(path)!r}: {exc}") from None
    return out


STUDY_BUILD_RUNS = 500
"""Runs per law below which a sweep compiles its single-run loops as a study does.

The fastest run (unrolled in blocks of :data:`~emseat_sym.backends.loop_io.MAPACCUM_BASE`
steps at ``-O3``) takes about 1 ms less than the study's build of a 30 s run, and about
0.6 s more of the compiler's time per loop: it pays from about 500 runs of a law. Below
that (an ensemble of a few dozen road seeds, a small grid) the study's build is the
quicker, and the loops a study compiled before are loaded as they are. Every build gives
the same numbers to the last bit. With the measures in the loop, the same threshold picks the
engine: below it each law's measured step folded into a run that hands on its state only,
run one scenario after another (:class:`~emseat_sym.backends.run_engine.RunEngine`, a
few tenths of a second of gcc per law), from it on its lane run (4–10 s of gcc per law,
then about 1.2 ms per 30 s run against 3–5 ms); the cells are the same to the last bit."""


@dataclass(frozen=True)
class SweepPlan:
    """The checked scenarios of a sweep.

    Attributes
    ----------
    nominal : Params
        The design point: the controllers' parameters unless ``retune``.
    axes : dict of str to tuple
        Grid axis → values, in the given order.
    seeds : tuple of int
    laws, cases : tuple of str
        Registry names, in registry order.
    retune : bool
    points : tuple of Params
        One per grid point, C order over ``axes``.
    actuator : Actuator
        What drives the seat in every run.
    """

    nominal: Params
    axes: Mapping[str, tuple]
    seeds: tuple
    laws: tuple
    cases: tuple
    retune: bool
    points: tuple
    actuator: Any = field(default_factory=lambda: get_actuator("ideal"))

    @property
    def shape(self) -> tuple[int, ...]:
        """Lengths of the axes, then of the seeds."""
        return tuple(len(v) for v in self.axes.values()) + (len(self.seeds),)

    @property
    def n_scenarios(self) -> int:
        """Grid points × seeds."""
        return len(self.points) * len(self.seeds)

    @property
    def build(self) -> str:
        """How the single-run loops are compiled: ``study`` (as a study compiles them)
        below :data:`STUDY_BUILD_RUNS` runs of a law, else ``sweep`` (the fastest run)."""
        return "study" if self.n_scenarios * len(self.cases) < STUDY_BUILD_RUNS else "sweep"

    @property
    def simulated_laws(self) -> tuple[str, ...]:
        """The laws run per scenario: the reference first (reductions need it)."""
        return (REFERENCE_RUN,) + tuple(n for n in self.laws if n != REFERENCE_RUN)

    @property
    def n_runs(self) -> int:
        """Simulated runs: scenarios × simulated laws × cases."""
        return self.n_scenarios * len(self.simulated_laws) * len(self.cases)

    def scenario(self, k: int) -> tuple[Params, int]:
        """The plant parameters and road seed of flat scenario ``k``."""
        point, s = divmod(int(k), len(self.seeds))
        return self.points[point], self.seeds[s]


def sweep_plan(params: Params | None, grid: Mapping[str, Any] | Sequence[str] | None,
               seeds: Any = 1, laws=None, cases=None, retune: bool = False,
               allow_implausible: bool = False, traces: Sequence[str] = (),
               workers: int = 1, what: str = "the sweep",
               actuator: Any = "ideal") -> SweepPlan:
    """Check a sweep, its size and its work, then build its grid points.

    The runs are counted from the axes' lengths and the work is checked against the
    limits (:func:`~emseat_sym.limits.sweep_work`) before a single grid point is built.

    Parameters
    ----------
    params : Params, optional
        Nominal parameters (default: the paper's). Their road seed must be the default:
        a sweep's seeds are its own dimension.
    grid : mapping of axis to spec, or sequence of ``name=spec`` strings
    seeds : int or sequence of int
    laws, cases : sequence of str or comma text, optional
        Default: every run / case of the registry.
    retune : bool
        Design the controllers for each grid point; required for an axis over a
        control parameter (ζ, ωn, ...), which only the design uses.
    allow_implausible : bool
        Accept grid points outside :data:`emseat_sym.params.PLAUSIBLE`.
    traces : sequence of str
        The signals whose full traces the sweep keeps (for its memory estimate).
    workers : int
        Worker processes on this machine (for its memory estimate).
    what : str
        How a refusal of the work names the sweep (``"--seeds 20"``).
    actuator : str or Actuator
        What drives the seat in every run (default the ideal current sources); ``laws``
        are those of :func:`sweep_runs` for it.

    Raises
    ------
    ParameterError
        On bad input; :class:`~emseat_sym.limits.WorkLimitError` on work beyond a limit.
    """
    nominal = Params() if params is None else params
    if not isinstance(nominal, Params):
        raise ParameterError(f"params = {type(nominal).__name__} is not allowed; pass a Params")
    if nominal.road.seed != field_info("seed").default:
        raise ParameterError(f"seed = {shown(nominal.road.seed)} is not used by a sweep: "
                             f"{REFUSED_AXES['seed']}")
    if not isinstance(retune, (bool, np.bool_)):
        raise ParameterError(f"retune = {shown(retune)} is not allowed; True or False")
    if grid is None:
        grid = {}
    if isinstance(grid, Mapping):
        pairs = [axis_values(k, v) for k, v in grid.items()]
    elif isinstance(grid, (str, bytes)) or not isinstance(grid, Sequence):
        raise ParameterError(f"grid = {shown(grid)} is not allowed; give a mapping of "
                             f"axis to values or a list of name=spec texts")
    else:
        pairs = [parse_axis(t) for t in grid]
    axes = dict(pairs)
    if len(axes) != len(pairs):
        raise ParameterError(f"grid names an axis twice: {[n for n, _ in pairs]}")
    for name in axes:
        if field_info(name).group == "control" and not retune:
            raise ParameterError(f"grid axis {name!r} is a design parameter of the "
                                 f"controllers; sweep it with retune (--retune)")
    seed_list = parse_seeds(seeds)
    act = get_actuator(actuator)
    law_list = parse_names(laws, sweep_runs(act), "laws")
    case_list = parse_names(cases, CASES, "cases")
    n_points = math.prod(len(v) for v in axes.values())     # exact, before any point
    n_scenarios = n_points * len(seed_list)
    simulated = 1 + sum(n != REFERENCE_RUN for n in law_list)
    n_runs = n_scenarios * simulated * len(case_list)
    if n_runs > _MAX_RUNS:
        raise ParameterError(f"the sweep has {shown(n_runs)} runs; allowed at most "
                             f"{_MAX_RUNS:.0e}")
    kept = n_scenarios * len(law_list) * len(case_list)
    steps = nominal.n_steps
    check_work(sweep_work(steps, n_runs, kept, n_points, len(tuple(traces)), workers),
               what=f"{what} ({n_runs} runs of {steps} steps"
                    + (f", {len(tuple(traces))} traces each)" if traces else ")"))
    points = []
    for combo in itertools.product(*axes.values()):
        values = dict(zip(axes, combo))
        try:
            point = nominal.with_overrides(values)
            point.check_plausible(allow=allow_implausible)
        except ParameterError as exc:
            where = ", ".join(f"{k}={v}" for k, v in values.items())
            raise ParameterError(f"grid point {where}: {exc}") from None
        points.append(point)
    return SweepPlan(nominal=nominal, axes=axes, seeds=seed_list, laws=law_list,
                     cases=case_list, retune=bool(retune), points=tuple(points),
                     actuator=act)
