"""The declared schema of a study's files: ``results.json`` and ``traces.npz``.

``results.json`` holds one :class:`Results` object::

    {"config": {group: {name: value}},        # Params.to_dict()
     "road":   RoadSummary,
     "runs":   {run: {case: RunCaseMeasures}}, # run and case names from emseat_sym.runs
     "derive": DeriveSummary,                  # the derivation's design summary
     "meta":   Meta}                           # engine, wall time, builds, versions

Only ``runs`` is required of a results mapping given to the report; the other parts are
left out of the report when absent. A complex number (a pole) is always written as the
pair ``[re, im]`` (:data:`Pole`).

``traces.npz`` holds ``t`` (s), ``zr`` (m) and, per run and case,
``RUN/CASE/<name>`` for every name of :data:`TRACE_SIGNALS`, ``RUN/CASE/d`` (N) and
``RUN/CASE/acc_c`` (body acceleration, m/s²); :data:`TRACE_UNITS` gives every array's unit.
``traces.mat`` holds the same arrays for MATLAB (:mod:`emseat_sym.study.files`), and
``results.schema.json`` is generated from the types declared here
(:mod:`emseat_sym.study.schema`). ``comfort`` holds, per run and case, the keys of
:mod:`emseat_sym.study.comfort_keys` (SEAT factor, tire load, travel, ISO method).

Examples
--------
>>> list(MEASURES)[:3]
['acc_rms', 'acc_reduction_pct', 'acc_wk_rms']
>>> tuple(MEASURES) == tuple(RunCaseMeasures.__annotations__)
True
>>> trace_key("run", "case", "acc")
'run/case/acc'
"""

from __future__ import annotations

from pathlib import Path
from types import MappingProxyType
from typing import TYPE_CHECKING, Any, Dict, List, Mapping, Optional, TypedDict

import numpy as np

import emseat_sym.runs as registry
from emseat_sym.system.actuators import ACTUATORS, DEFAULT_ACTUATOR, get_actuator

if TYPE_CHECKING:  # the study is only read here; importing it would be circular
    from emseat_sym.study.simulate import Study

__all__ = [
    "Pole",
    "RunCaseMeasures",
    "MEASURES",
    "actuator_measures",
    "trace_unit",
    "measure_columns",
    "RoadSummary",
    "BuildInfo",
    "Meta",
    "DesignSummary",
    "IsmcSummary",
    "DeriveSummary",
    "Results",
    "TRACE_SIGNALS",
    "TRACE_UNITS",
    "trace_key",
    "new_run_id",
    "build_info",
    "study_results",
    "study_traces",
]

Pole = List[float]
"""A pole (or any complex number) in results.json: ``[re, im]``, 1/s."""


class RunCaseMeasures(TypedDict):
    """The measures of one run in one case, SI units (see :data:`MEASURES`)."""

    acc_rms: float
    acc_reduction_pct: float
    acc_wk_rms: float
    vdv: float
    err_mean: float
    err_var: float
    i_upper_max: float
    i_lower_max: float
    energy_J_per_h: float
    mtvv: float
    crest_factor: float
    stroke_max: float


MEASURES: Mapping[str, tuple[str, str]] = MappingProxyType({
    "acc_rms": ("seat acceleration RMS", "m/s²"),
    "acc_reduction_pct": (
        f"acceleration RMS reduction vs {registry.RUNS[registry.REFERENCE_RUN].label}", "%"),
    "acc_wk_rms": ("Wk-weighted acceleration RMS (ISO 2631-1)", "m/s²"),
    "vdv": ("vibration dose value (ISO 2631-1, Wk)", "m/s^1.75"),
    "err_mean": ("tracking error mean", "m"),
    "err_var": ("tracking error variance", "m²"),
    "i_upper_max": ("largest upper-magnet current", "A"),
    "i_lower_max": ("largest lower-magnet current", "A"),
    "energy_J_per_h": ("energy per hour (paper's estimate)", "J"),
    "mtvv": ("maximum transient vibration value (ISO 2631-1, Wk, 1 s)", "m/s²"),
    "crest_factor": ("crest factor of the Wk-weighted acceleration", "1"),
    "stroke_max": ("largest armature stroke |z_s − z_c| (Eq. 9)", "m"),
})
"""Measure key of :class:`RunCaseMeasures` → (description, unit), in its field order."""

def actuator_measures() -> Mapping[str, tuple[str, str]]:
    """The known actuators' own measures
    (:attr:`~emseat_sym.system.actuator.Actuator.measure_names`), optional keys of a
    run's measures: key → (description, unit)."""
    return MappingProxyType({k: v for a in ACTUATORS.values()
                             for k, v in a.measure_names.items()})


def measure_columns(plant: str = DEFAULT_ACTUATOR) -> Mapping[str, tuple[str, str]]:
    """Every measure a run on actuator ``plant`` has: :data:`MEASURES`, then the
    actuator's own."""
    return MappingProxyType({**MEASURES, **get_actuator(plant).measure_names})

RoadSummary = TypedDict("RoadSummary", {
    "class": str,            # ISO 8608 class, "A".."H"
    "speed_kmh": float,      # vehicle speed, km/h
    "noise_convention": str,  # "iso" or "simulink"
    "seed": int,             # white-noise seed
    "rms_m": float,          # RMS of the road height, m
})
"""The road of the study."""


class _BuildRequired(TypedDict):
    engine: str                   # "c" or "casadi_vm"
    source_sha256: Optional[str]  # of the generated C; None on the VM
    object: Optional[str]         # file name of the compiled object in the compile cache
                                  # (EMSEAT_CACHE_DIR); None on the VM


class BuildInfo(_BuildRequired, total=False):
    """How one run's closed loop was evaluated."""

    drive: str                    # how the law drives the coils (coil actuator)


class Meta(TypedDict):
    """How the study was computed."""

    run_id: str                    # unique per run: "<uuid4 hex>-seed<seed>"
    engine: str                    # "c" if every run ran as compiled C
    seconds: Dict[str, float]      # wall time per stage
    builds: Dict[str, BuildInfo]   # per run
    versions: Dict[str, str]       # sympy, casadi, control, numpy
    disturbance_direction: str
    implausible: List[str]         # values outside the plausible ranges (allowed)


class DesignSummary(TypedDict, total=False):
    """One state-feedback design of the derivation (the keys the report reads)."""

    name: str                  # gain source
    zeta: float
    wn: float                  # rad/s
    poles: List[Pole]
    k: List[float]             # [k1, k2]
    L: float
    overshoot: float           # fraction, 1
    peak_time: float           # s
    peak_time_analytic: Optional[float]
    meets_specs: bool


IsmcSummary = TypedDict("IsmcSummary", {
    "poles": List[Pole],              # sliding-surface poles
    "c0": float, "c1": float, "epsilon": float, "lambda": float,
    "closed_loop_poles": List[Pole],
    "overshoot": float, "peak_time": float, "meets_specs": bool,
}, total=False)
"""The integral sliding-mode design of the derivation (the keys the report reads)."""


class DeriveSummary(TypedDict, total=False):
    """The derivation's summary (:func:`emseat_sym.derivation.derivation_dict`); it
    carries more keys than these, which the report does not read."""

    designs: List[DesignSummary]
    ismc: IsmcSummary
    zeta_min: float
    wn_min: float              # rad/s


class _ResultsRequired(TypedDict):
    runs: Dict[str, Dict[str, RunCaseMeasures]]


class Results(_ResultsRequired, total=False):
    """The whole ``results.json`` object."""

    plant: str                 # the actuator every run drove (emseat_sym.system.actuators)
    plant_info: Dict[str, Any]  # what the actuator says of itself (resistance, supply, ...)
    config: Dict[str, Dict[str, Any]]
    road: RoadSummary
    derive: DeriveSummary
    meta: Meta
    actuator: Dict[str, Any]   # feasibility audit (emseat_sym.evaluation.actuator.actuator_summary)
    saturation: Dict[str, Dict[str, Dict[str, float]]]  # run -> case -> shares at i_max, off
    flags: List[str]           # warnings: implausible parameters, saturated runs
    comfort: Dict[str, Dict[str, Dict[str, Any]]]  # run -> case -> comfort and handling keys


TRACE_SIGNALS: Mapping[str, str] = MappingProxyType({
    "zs": "z_s", "zc": "z_c", "zt": "z_t", "acc": "acc",
    "i_upper": "i_upper", "i_lower": "i_lower",
})
"""Trace name in ``traces.npz`` → closed-loop output it holds (m, m/s², A)."""


TRACE_UNITS: Mapping[str, str] = MappingProxyType({
    "t": "s", "zr": "m", "zs": "m", "zc": "m", "zt": "m", "acc": "m/s^2",
    "i_upper": "A", "i_lower": "A", "d": "N", "acc_c": "m/s^2",
})
"""Trace name (``t``, ``zr`` or the last part of ``RUN/CASE/<name>``) → its SI unit, for
the signals every actuator has (:func:`trace_unit` adds the actuators' own)."""


def trace_unit(name: str) -> str:
    """The SI unit of trace ``name``: :data:`TRACE_UNITS`, or a known actuator's own
    signal (:attr:`~emseat_sym.system.actuator.Actuator.trace_units`)."""
    if name in TRACE_UNITS:
        return TRACE_UNITS[name]
    for a in ACTUATORS.values():
        if name in a.trace_units:
            return a.trace_units[name]
    raise KeyError(name)


def new_run_id(seed: int) -> str:
    """A new identifier of one study run: a random UUID and the road seed.

    Examples
    --------
    >>> rid = new_run_id(3)
    >>> len(rid.split("-seed")[0]), rid.endswith("-seed3")
    (32, True)
    """
    import uuid
    return f"{uuid.uuid4().hex}-seed{int(seed)}"


def trace_key(run: str, case: str, name: str) -> str:
    """The ``traces.npz`` key of signal ``name`` of ``run`` in ``case``."""
    return f"{run}/{case}/{name}"


def build_info(build: Mapping) -> BuildInfo:
    """A run's build as ``results.json`` records it: the compiled object by its file name
    alone (where the cache is differs between machines and says nothing of the run); what
    the actuator adds (:meth:`~emseat_sym.system.actuator.Actuator.build_info`) is kept.

    Examples
    --------
    >>> build_info({"engine": "c", "source_sha256": "ab", "so_path": "/c/ismc_run-1.so"})
    {'engine': 'c', 'source_sha256': 'ab', 'object': 'ismc_run-1.so'}
    >>> build_info({"engine": "casadi_vm", "so_path": None, "drive": "voltage"})["drive"]
    'voltage'
    """
    so = build.get("so_path")
    extra = {k: v for k, v in build.items() if k not in ("engine", "source_sha256", "so_path")}
    return {"engine": build["engine"], "source_sha256": build.get("source_sha256"),
            "object": None if so is None else Path(so).name, **extra}


def _versions() -> dict[str, str]:
    from emseat_sym.toolchain.versions import tool_versions
    return tool_versions(("sympy", "casadi", "control", "numpy"), compiler=False)


def study_results(study: "Study", run_id: str | None = None) -> Results:
    """The ``results.json`` object of a study.

    Reductions are measured against :data:`emseat_sym.runs.REFERENCE_RUN` of the same case.
    ``run_id`` names this run in ``meta`` (default :func:`new_run_id` of the road seed).
    """
    from emseat_sym.cache import memoized
    from emseat_sym.derivation import derivation_dict
    from emseat_sym.evaluation.saturation import study_checks
    from emseat_sym.params import implausible
    from emseat_sym.evaluation.actuator import actuator_summary
    p = study.params
    act = get_actuator(study.actuator)
    runs, comfort = memoized("study_measures", measures_key(study), lambda: _measures(study))
    road = study.road
    return {
        "plant": act.name,
        "plant_info": act.summary(p),
        "config": p.to_dict(),
        "road": {"class": road.road_class, "speed_kmh": p.road.speed_kmh,
                 "noise_convention": road.noise_convention, "seed": road.seed,
                 "rms_m": float(road.rms)},
        "runs": runs,
        "comfort": comfort,
        "derive": derivation_dict(study.derivation),
        "meta": {"run_id": run_id or new_run_id(road.seed), "engine": study.engine,
                 "seconds": dict(study.seconds),
                 "builds": {k: build_info(v) for k, v in study.builds.items()},
                 "versions": _versions(),
                 "disturbance_direction": "positive = downward on the seat",
                 "implausible": implausible(p)},
        # the feasibility audit judges commanded currents as coil currents
        **({"actuator": actuator_summary(study)} if act.name == DEFAULT_ACTUATOR else {}),
        **study_checks(study),  # "saturation" and "flags" (evaluation/saturation.py)
    }


def measures_key(study: "Study") -> list | None:
    """What the measures of a study are a function of: its parameters, its derivation
    (whose laws the end-position error reads) and every run's traces and plant. None
    when the derivation has no key (changed by hand)."""
    from emseat_sym.cache import array_digest
    from emseat_sym.toolchain.versions import key_versions
    if study.derivation.key is None:
        return None
    runs = [[run, case, array_digest(r.t, r.zr, r.d, r.y), r.ratio,
             None if r.plant is None else r.plant.to_dict()]
            for (run, case), r in study.results.items()]
    return [study.params.to_dict(), study.derivation.key, runs,
            key_versions(("numpy", "scipy")), study.actuator]


def _measures(study: "Study") -> tuple[dict, dict]:
    """``runs`` and ``comfort`` of the results object: every run and case measured, the
    reductions against :data:`emseat_sym.runs.REFERENCE_RUN` of the same case."""
    from emseat_sym.evaluation.metrics import measure_run
    from emseat_sym.study.comfort_keys import comfort_keys
    p = study.params
    act = get_actuator(study.actuator)
    names = [r for r in registry.RUNS if any(k[0] == r for k in study.results)]
    # the reference first, so that every other run can be measured against it
    order = sorted(names, key=lambda r: r != registry.REFERENCE_RUN)
    runs: dict = {r: {} for r in names}
    comfort: dict = {}  # run -> case -> the keys of emseat_sym.study.comfort_keys
    for case in registry.CASES:
        ref = None
        for run in order:
            r = study.results[(run, case)]
            m = measure_run(r.acc, r.zs, r.yd, r["i_upper"], r["i_lower"], p.sim.dt,
                            p.magnet.V_bat, acc_rms_reference=ref)
            if run == registry.REFERENCE_RUN:
                ref = m.acc_rms
            # The stroke uses up the armature's travel between the magnets (Eq. 9–11).
            runs[run][case] = {**m.to_dict(), "stroke_max": float(np.max(np.abs(r.zs - r.zc))),
                               **act.measures(r.y, r.plant or p, registry.get_run(run))}
            comfort.setdefault(run, {})[case] = comfort_keys(r, p, study.derivation.laws.get(run))
    return runs, comfort


def study_traces(study: "Study") -> dict[str, np.ndarray]:
    """The ``traces.npz`` arrays: ``t``, ``zr`` and ``RUN/CASE/<signal>``."""
    out = {"t": study.road.t, "zr": study.road.zr}
    extra = tuple(get_actuator(study.actuator).trace_units)
    for (run, case), r in study.results.items():
        for name, output in TRACE_SIGNALS.items():
            out[trace_key(run, case, name)] = r[output]
        for name in extra:
            out[trace_key(run, case, name)] = r[name]
        out[trace_key(run, case, "d")] = r.d
        if getattr(r, "plant", None) is not None:  # body (floor) acceleration, m/s²
            out[trace_key(run, case, "acc_c")] = r.acc_c
    return out
