"""Stage 6 — simulate: the paper's road study, single runs and whole studies.

A study puts every run of the registry (:data:`emseat_sym.runs.RUNS`: the passive seat,
state feedback with the paper's printed gains and with derived gains, integral sliding
mode) on one road realization, once per case of :data:`emseat_sym.runs.CASES` (without
and with the pulse force on the seat).

The closed loop of each runs as CasADi-generated C (or CasADi's own evaluation where no
compiler exists), and every run is checked for armature contact. The results schema is
declared in :mod:`emseat_sym.io.records` and built in :mod:`emseat_sym.study.results`,
the files in
:mod:`emseat_sym.study.reproduce`.

Examples
--------
>>> import numpy as np
>>> from emseat_sym.params import Params
>>> y = np.zeros((10, 3))
>>> check_contact(np.arange(3) * 1e-3, y, Params())  # at rest: both gaps 0.2 m
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass, field
from functools import cached_property
from typing import Callable, Mapping

import numpy as np

import emseat_sym.runs as registry
from emseat_sym.backends.loop_io import OUTPUT_NAMES, check_gaps, output_row, param_vector
from emseat_sym.backends.plant_outputs import plant_outputs, plant_outputs_of_force
from emseat_sym.cache import ContentCache
from emseat_sym.derivation import Derivation, derive
from emseat_sym.errors import ParameterError
from emseat_sym.limits import CHUNK_STEPS, study_work
from emseat_sym.params import Params, as_params
from emseat_sym.progress import say
from emseat_sym.seat_signals import ACTUATOR_FORCE, END_STOPS, STATES
from emseat_sym.study.baselines import (PassiveOptimum, conventional_seat,
                                        optimal_passive_damping)
from emseat_sym.study.disturbance import disturbance_signal
from emseat_sym.study.road import RoadProfile, road_from_params
from emseat_sym.system.actuators import DEFAULT_ACTUATOR, Actuator, get_actuator
from emseat_sym.toolchain.arraycall import ArrayCall
from emseat_sym.toolchain.compiler import DEFAULT_CFLAGS
from emseat_sym.toolchain.recipes import Recipe, build_recipes

__all__ = [
    "SIMULATOR_BASE",
    "SIMULATOR_CFLAGS",
    "RunResult",
    "Simulator",
    "build_simulator",
    "check_contact",
    "Study",
    "run_study",
]

@dataclass(frozen=True)
class RunResult:
    """One run's traces, one value per step at t_k = k dt.

    Attributes
    ----------
    run, case : str
    t : numpy.ndarray
        Times, s.
    zr, d : numpy.ndarray
        Road height (m) and seat disturbance (N, positive downward).
    y : numpy.ndarray
        Outputs, one row per name of :attr:`outputs`.
    ratio : float
        Target y_d = ratio · z_c.
    engine : str
        ``c`` or ``casadi_vm``.
    plant : Params or None
        The parameters the plant ran with.
    outputs : tuple of str
        Names of the rows of :attr:`y`, the actuator's
        (:attr:`~emseat_sym.system.actuator.Actuator.output_names`; default the ideal
        current sources' :data:`~emseat_sym.backends.loop_io.OUTPUT_NAMES`).
    actuator : str
        Name of the actuator the run drove
        (:data:`~emseat_sym.system.actuators.ACTUATORS`).
    """

    run: str
    case: str
    t: np.ndarray
    zr: np.ndarray
    d: np.ndarray
    y: np.ndarray
    ratio: float
    engine: str
    plant: Params | None = None
    outputs: tuple = OUTPUT_NAMES
    actuator: str = DEFAULT_ACTUATOR

    def __getitem__(self, name: str) -> np.ndarray:
        """The output ``name`` (one of :attr:`outputs`)."""
        if self.outputs is OUTPUT_NAMES:
            return self.y[output_row(name)]
        if name not in self.outputs:
            raise ParameterError(f"signal {name!r} is not an output; choose one of "
                                 f"{', '.join(self.outputs)}")
        return self.y[self.outputs.index(name)]

    @property
    def zs(self):
        """Seat displacement, m."""
        return self["z_s"]

    @property
    def zc(self):
        """Body displacement, m."""
        return self["z_c"]

    @property
    def yd(self):
        """Target seat displacement, m."""
        return self.ratio * self["z_c"]

    @property
    def acc(self):
        """Seat acceleration, m/s²."""
        return self["acc"]

    @cached_property
    def plant_outputs(self) -> dict:
        """``acc_c`` (body acceleration, m/s²) and ``tire_load`` (N) at t_k, from the
        plant's model with the parameters it ran with (:attr:`plant`): with the force
        of the magnet currents, or the actuator's own force where it reports one
        (``F_act``, an actuator whose force is not that of two magnet currents)."""
        if self.plant is None:
            raise ParameterError("this run result does not carry its plant parameters")
        st = np.vstack([self[n] for n in STATES])
        if ACTUATOR_FORCE.name in self.outputs:
            # the end stops, where the actuator has them, push on the body too
            stops = self[END_STOPS[1].name] if END_STOPS[1].name in self.outputs else 0.0
            return plant_outputs_of_force(self.plant, st, self[ACTUATOR_FORCE.name] + stops,
                                          self.zr, self.d)
        out = plant_outputs(self.plant, st, self["i_upper"], self["i_lower"], self.zr,
                            self.d)
        if END_STOPS[1].name in self.outputs:
            # the end stops' reaction on the body: the outputs are linear in the force
            on, off = (plant_outputs_of_force(self.plant, st, f, self.zr, self.d)
                       for f in (self[END_STOPS[1].name], 0.0 * self.zr))
            out = {k: v + on[k] - off[k] for k, v in out.items()}
        return out

    @property
    def acc_c(self):
        """Body (floor) acceleration, m/s²."""
        return self.plant_outputs["acc_c"]


def check_contact(t, y: np.ndarray, params: Params, run: str | None = None,
                  case: str | None = None) -> None:
    """Raise :class:`ContactError` at the first step where a gap is at or below delta_min.

    A non-finite state counts as contact too: it only arises once a gap has closed. The
    error names ``run`` and ``case`` when they are given.
    """
    check_gaps(t, y[output_row("z_s")], y[output_row("z_c")], params.magnet,
               run=run, case=case)


@dataclass(frozen=True)
class Simulator:
    """Compiled whole-run functions of each controller for a fixed step count.

    Attributes
    ----------
    params : Params
    derivation : Derivation
    runs : dict of str to callable
        ``(x0, W, p, pc) -> (X_next, Y)`` per controller name.
    engine : str
        ``c`` if every function is compiled C, else ``casadi_vm``.
    n_steps : int
        Steps of a whole run.
    builds : dict of str to dict
        Per controller: ``engine``, ``source_sha256`` of the generated C and ``so_path``
        of the compiled object (None on the VM).
    chunk_steps : int
        Steps of one call of a compiled function (0: ``n_steps``). A longer run is
        simulated chunk after chunk, the state carried over and the last chunk padded
        with zero input, so CasADi's work buffers are bounded by the chunk; the numbers
        are the same as those of one whole-run call.
    plants : dict of str to Params
        The plant of each run whose registry entry overrides it (:attr:`Run.plant`);
        the others run on :attr:`params`.
    actuator : Actuator
        What drives the seat (:data:`~emseat_sym.system.actuators.ACTUATORS`).
    """

    params: Params
    derivation: Derivation
    runs: Mapping[str, Callable]
    engine: str
    n_steps: int
    builds: Mapping[str, Mapping] = field(default_factory=dict)
    chunk_steps: int = 0
    plants: Mapping[str, Params] = field(default_factory=dict)
    actuator: Actuator = field(default_factory=lambda: get_actuator(DEFAULT_ACTUATOR))

    def simulate(self, run: str, zr, d, p=None, pc=None, case: str | None = None,
                 progress: bool = False, at: Params | None = None) -> RunResult:
        """Run one controller on road ``zr`` (m) with disturbance ``d`` (N).

        ``case`` labels the result (default: the registry's first case, undisturbed);
        with ``progress``, a run of several chunks prints how far it is on stderr (at
        most every :data:`PROGRESS_SECONDS`). ``at`` runs plant, controller and actuator
        at another parameter set of the same structure (same derivation and loop; its
        vector parameters and the actuator's run-time inputs are what changes), instead
        of ``p`` and ``pc``. Plant, controller and actuator run on the actuator's
        :meth:`~emseat_sym.system.actuator.Actuator.loaded` parameters (its armature's
        mass on the seat): pass the study's own parameters, never loaded ones.

        Raises
        ------
        ParameterError
            If ``run`` is unknown or the inputs do not have ``n_steps`` samples.
        ContactError
            If the armature reaches a magnet; the message names ``run`` and ``case``.
        """
        if run not in self.runs:
            raise ParameterError(f"run = {run!r} is not allowed; choose one of "
                                 f"{', '.join(self.runs)}")
        zr = np.asarray(zr, dtype=float)
        d = np.asarray(d, dtype=float)
        if zr.shape != (self.n_steps,) or d.shape != (self.n_steps,):
            raise ParameterError(f"road and disturbance must have {self.n_steps} samples; "
                                 f"got {zr.shape} and {d.shape}")
        act = self.actuator
        # the loop runs on the actuator's loaded parameters (its armature on the seat)
        ctx = act.loaded(self.params if at is None else at)
        if at is not None:
            plant, p, pc = ctx, param_vector(ctx), param_vector(ctx)
        else:
            plant = act.loaded(self.plants.get(run, self.params)) if p is None else None
        if p is None:
            p = param_vector(plant)
            pc = param_vector(act.loaded(self.params)) if pc is None else pc
        p = np.asarray(p, dtype=float)
        pc = p if pc is None else np.asarray(pc, dtype=float)
        case = next(iter(registry.CASES)) if case is None else case
        x0 = self.initial_state(run, ctx)
        Y = self._run_chunks(self.runs[run], x0, np.vstack([zr, d]), p, pc,
                             act.run_inputs(ctx), f"{run} {case}" if progress else None)
        t = np.arange(self.n_steps) * self.params.sim.dt
        act.check_contact(t, Y, ctx, run=run, case=case)
        return RunResult(run=run, case=case, t=t, zr=zr, d=d, y=Y,
                         ratio=float(self.params.control.ratio), engine=self.engine,
                         plant=plant, outputs=act.output_names, actuator=act.name)

    def initial_state(self, run: str, at: Params | None = None) -> np.ndarray:
        """Where ``run`` starts: the actuator's initial state at ``at`` (default
        :attr:`params`) with the law's further states, if any, at zero after it."""
        at = self.params if at is None else at
        return _with_law_states(self.actuator.initial_state(at, registry.get_run(run)),
                                self.runs[run])

    def _run_chunks(self, fn, x0, W, p, pc, inputs, label):
        n = self.n_steps
        c = self.chunk_steps or n
        if c >= n:
            return np.array(fn(x0, W, p, pc, *inputs)[1])
        Y, x = None, x0
        last_said = time.perf_counter()
        for start in range(0, n, c):
            size = min(c, n - start)
            X_next, Yc = fn(x, _columns(W, start, size, c, n), _columns(p, start, size, c, n),
                            _columns(pc, start, size, c, n), *inputs)
            Yc = np.asarray(Yc)
            if Y is None:
                Y = np.empty((Yc.shape[0], n))
            Y[:, start:start + size] = Yc[:, :size]
            x = np.array(np.asarray(X_next)[:, size - 1])
            if label is not None and time.perf_counter() - last_said >= PROGRESS_SECONDS:
                last_said = time.perf_counter()
                say(True, f"    {label}: {100 * (start + size) / n:5.1f} % "
                          f"({(start + size) * self.params.sim.dt:g} of "
                          f"{n * self.params.sim.dt:g} s)")
        return Y


@dataclass(frozen=True)
class _WithGains:
    """A compiled run of a law's form, called as the run of the law: its gains'
    values given as its last input."""

    call: ArrayCall
    gains: np.ndarray

    @property
    def function(self):
        return self.call.function

    def __call__(self, *args, **kwargs):
        return self.call(*args, self.gains, **kwargs)


def _with_law_states(x0: np.ndarray, fn) -> np.ndarray:
    """``x0`` with the law's further states (an estimator's,
    :attr:`~emseat_sym.symbolic.laws.ControllerLaw.states`) appended at zero: as many
    as the compiled run's state has beyond the actuator's."""
    function = getattr(fn, "function", None)
    if function is None:
        return x0
    extra = int(function.size_in(0)[0]) - x0.size
    return np.concatenate([x0, np.zeros(extra)]) if extra > 0 else x0


PROGRESS_SECONDS = 2.0
"""Shortest interval between two progress lines of one long run, s."""


def _columns(a: np.ndarray, start: int, size: int, chunk: int, n: int) -> np.ndarray:
    """Columns ``start:start+size`` of a per-step input, zero-padded to ``chunk``; a
    single column (a parameter vector repeated over the run) is passed as it is."""
    if a.ndim < 2 or a.shape[1] != n:
        return a
    out = np.zeros((a.shape[0], chunk))
    out[:, :size] = a[:, start:start + size]
    return out


SIMULATOR_BASE = 10
"""Largest unrolled loop of the simulator's compiled runs (CasADi's ``mapaccum`` base).

A study runs each compiled law a few times, so its C is cut for compile time: with base
10 (CasADi's default) a 30 s run is about 31 kB of C that compiles in about a third of
the CPU time of base 200's 160 kB (:data:`~emseat_sym.backends.closed_loop.MAPACCUM_BASE`,
the bench's choice for the fastest single run) and runs about a fifth slower; the
numbers are the same to the last bit. Callers that run one law thousands of times can
ask for base 200.
"""

SIMULATOR_CFLAGS = tuple("-Og" if f == "-O3" else f for f in DEFAULT_CFLAGS)
"""Compiler flags of the simulator's runs, cut for compile time like :data:`SIMULATOR_BASE`.

gcc compiles a study's loop at ``-Og`` in about a quarter of the CPU time of ``-O3``
(:data:`~emseat_sym.toolchain.compiler.DEFAULT_CFLAGS`; for the H2 law's 30 s run 0.18 s
against 0.72 s, and 0.26 s at ``-O1``) and the run takes about a third longer (10 ms
against 8 ms; a study runs each law twice). The other flags are the default's
(contraction stays off), so the numbers are the same to the last bit (test). A sweep of
many runs asks for ``-O3`` with base 200.
"""


def build_simulator(params: Params | None = None, derivation: Derivation | None = None,
                    engine: str = "c", runs=None, cache_dir=None,
                    chunk_steps: int | None = None, base: int = SIMULATOR_BASE,
                    flags=SIMULATOR_CFLAGS, actuator=DEFAULT_ACTUATOR) -> Simulator:
    """Generate, compile and load the whole-run function of each controller.

    A loop compiled before, for the same derivation, step, chunk and unrolling, is loaded
    from its object without being built (:func:`~emseat_sym.toolchain.recipes.build_recipes`);
    the others' C sources are compiled side by side, one compiler per usable core, while
    the next closed loop is built.

    Parameters
    ----------
    params : Params, optional
    derivation : Derivation, optional
        Reused if given (it must come from the same ``params``).
    engine : {"c", "casadi_vm"}
        ``c`` compiles with the system compiler (falling back to the VM with a warning if
        there is none); ``casadi_vm`` skips compilation.
    runs : sequence of str, optional
        Run names of the registry; default every run the actuator drives
        (:meth:`~emseat_sym.system.actuator.Actuator.runs`).
    cache_dir : path, optional
        Where compiled objects are kept (default: the user cache).
    chunk_steps : int, optional
        Steps per compiled call (default :data:`~emseat_sym.limits.CHUNK_STEPS`); runs
        longer than that are simulated in chunks (:attr:`Simulator.chunk_steps`).
    base : int
        Largest unrolled loop of the compiled run (default :data:`SIMULATOR_BASE`).
    flags : sequence of str
        Compiler flags (default :data:`SIMULATOR_CFLAGS`).
    actuator : str or Actuator
        What drives the seat (default the ideal current sources; ``coil`` for the R–L
        coils on the supply).

    Raises
    ------
    WorkLimitError
        If one trace per run exceeds the work limits (checked before anything is built).
    """
    params = as_params(params)
    if engine not in ("c", "casadi_vm"):
        raise ParameterError(f"engine = {engine!r} is not allowed; choose one of c, casadi_vm")
    act = get_actuator(actuator)
    names = tuple(r.name for r in act.runs()) if runs is None else tuple(runs)
    for name in names:
        act.check_run(registry.get_run(name))
    act.check_params(params)
    study_work(params, len(names), engine)
    chunk = CHUNK_STEPS if chunk_steps is None else int(chunk_steps)
    if chunk < 1:
        raise ParameterError(f"chunk_steps = {chunk_steps!r} is out of range; allowed 1, 2, ...")
    chunk = min(chunk, params.n_steps)
    if isinstance(base, bool) or not isinstance(base, int) or base < 1:
        raise ParameterError(f"base = {base!r} is out of range; allowed 1, 2, ...")
    d = derive(params) if derivation is None else derivation
    # A loop of the law's form (its gains inputs) serves every value of them: a changed
    # parameter that only moves gains compiles nothing.
    forms = {name: d.law_form(name) if act.loop_from_law else None for name in names}
    forms = {name: f if f is not None and f.names else None for name, f in forms.items()}

    def loop(name):
        def build():
            run = registry.get_run(name)
            if forms[name] is None:
                return act.whole_run(d.laws[name], run, params, chunk, base)
            law, gains = d.form_law(name)
            return act.whole_run(law, run, params, chunk, base, gains=gains)
        return build

    def source(name):
        """What the loop of ``name`` is built from, as its recipe names it."""
        if forms[name] is not None:
            return {"law_form": forms[name].key}
        return {"derivation": d.law_key(name) if act.loop_from_law else d.key}

    def kept(name, call):
        form = forms[name]
        return call if form is None else _WithGains(call, np.asarray(form.values, float))

    fns, builds = {}, {}
    if engine == "c":
        # Known loops are loaded by the key of what they are built from, not built again
        # to find their C's hash; the others are built one at a time while the previous
        # ones compile.
        recipes = [Recipe(None if d.key is None else
                          {**act.recipe(registry.get_run(name), params), **source(name),
                           "dt": params.sim.dt, "chunk": chunk,
                           "base": base}, loop(name))
                   for name in names]
        for name, built in zip(names, build_recipes(recipes, cache_dir=cache_dir,
                                                    flags=flags)):
            # NumPy buffers straight into the function: no DM conversion of 30 000 columns.
            fns[name] = kept(name, built.array_call())
            builds[name] = {"engine": built.engine, "source_sha256": built.source_sha256,
                            "so_path": None if built.so_path is None else str(built.so_path),
                            **act.build_info(registry.get_run(name))}
    else:
        for name in names:
            fn = loop(name)()
            fns[name] = kept(name, ArrayCall(fn))
            builds[name] = {"engine": "casadi_vm", "source_sha256": None, "so_path": None,
                            **act.build_info(registry.get_run(name))}
    engines = {b["engine"] for b in builds.values()}
    eng = "c" if engines == {"c"} else "casadi_vm"
    sim = Simulator(params=params, derivation=d, runs=fns, engine=eng,
                    n_steps=params.n_steps, builds=builds, chunk_steps=chunk, actuator=act)
    return _with_plants(sim, cache_dir)


def _with_plants(sim: Simulator, cache_dir=None) -> Simulator:
    """``sim`` with the plant of every run whose registry entry overrides it."""
    plants = {}
    for name in sim.runs:
        over = dict(registry.get_run(name).plant)
        if not over:
            continue
        if registry.CONVENTIONAL in over.values():
            seat = conventional_seat(sim.params)
            over.update({k: seat[k] for k, v in over.items() if v == registry.CONVENTIONAL})
        if registry.WK_OPTIMAL in over.values():
            over.update(_wk_optimal_values(sim, [k for k, v in over.items()
                                                 if v == registry.WK_OPTIMAL], cache_dir))
        plants[name] = sim.params.with_overrides(over)
    return dataclasses.replace(sim, plants=plants) if plants else sim


def _wk_optimal_values(sim: Simulator, names, cache_dir=None) -> dict:
    """The Wk-optimal values of the plant parameters ``names`` for ``sim``'s study.

    Only ``c_s`` can be tuned (:func:`~emseat_sym.study.baselines.optimal_passive_damping`);
    the optimum is kept in the content cache under the parameters and the actuator, so a
    study finds it once; it is tuned on ``sim``'s actuator (the passive seat's damping that
    suits the coil plant is the one its eddy and bias forces leave best).

    Raises
    ------
    ParameterError
        For a name other than ``c_s``.
    """
    bad = [n for n in names if n != "c_s"]
    if bad:
        raise ParameterError(f"plant parameter {bad[0]!r} cannot be tuned; allowed: c_s")
    if not names:
        return {}
    params = sim.params
    store = ContentCache("passive_optimum")
    key = store.key(params.to_dict(), sim.actuator.name)
    hit = store.load(key)
    if not isinstance(hit, PassiveOptimum):
        if registry.REFERENCE_RUN not in sim.runs:
            sim = build_simulator(params, derivation=sim.derivation,
                                  runs=(registry.REFERENCE_RUN,), cache_dir=cache_dir,
                                  actuator=sim.actuator)
        hit = optimal_passive_damping(params, sim=sim)
        store.store(key, hit)
    return {"c_s": hit.c_s}


@dataclass(frozen=True)
class Study:
    """The paper's study: every run × case of the registry on one road.

    Attributes
    ----------
    params : Params
    derivation : Derivation
    road : RoadProfile
    results : dict of (run, case) to RunResult
        In registry order, runs outer.
    engine : str
    seconds : dict of str to float
        Wall time of the stages (derive+build, simulate).
    builds : dict of str to dict
        As :attr:`Simulator.builds`.
    actuator : str or Actuator
        The actuator every run drove: its registry name, or the instance when it is not
        the registry's (a sized design's own hardware).
    """

    params: Params
    derivation: Derivation
    road: RoadProfile
    results: Mapping
    engine: str
    seconds: Mapping = field(default_factory=dict)
    builds: Mapping = field(default_factory=dict)
    actuator: "str | Actuator" = DEFAULT_ACTUATOR


def run_study(params: Params | None = None, progress: bool = False, engine: str = "c",
              cache_dir=None, derivation: Derivation | None = None,
              actuator=DEFAULT_ACTUATOR) -> Study:
    """Build the simulator and run every controller the actuator drives, clean and
    disturbed.

    ``derivation`` is reused if given (it must come from the same ``params``);
    ``actuator`` names what drives the seat (default the paper's ideal current sources,
    :data:`~emseat_sym.system.actuators.ACTUATORS`).

    Raises
    ------
    WorkLimitError
        Before anything is derived or compiled, if the study's traces or compute time
        exceed the limits (:mod:`emseat_sym.limits`).
    ContactError
        If the armature reaches a magnet in a run; the message names the run and case.
    """
    params = as_params(params)
    act = get_actuator(actuator)
    work = study_work(params, sum(len(registry.run_cases(r)) for r in act.runs()), engine)
    t0 = time.perf_counter()
    say(progress, "deriving the controllers and generating the closed-loop C"
                  + ("" if act.name == DEFAULT_ACTUATOR else f" ({act.label})") + " ...")
    sim = build_simulator(params, derivation=derivation, engine=engine, cache_dir=cache_dir,
                          actuator=act)
    t1 = time.perf_counter()
    road = road_from_params(params)
    dist = {c.name: disturbance_signal(params, road.t) if c.disturbed
            else np.zeros(params.n_steps) for c in registry.CASES.values()}
    results = {}
    wide = max(map(len, sim.runs), default=0)
    for run in sim.runs:
        for case in registry.run_cases(registry.get_run(run)):
            say(progress, f"  {run:{wide}s} {case:9s} ({sim.engine})")
            results[(run, case)] = sim.simulate(run, road.zr, dist[case], case=case,
                                                progress=progress and work.seconds > 1)
    t2 = time.perf_counter()
    return Study(params=params, derivation=sim.derivation, road=road, results=results,
                 engine=sim.engine, seconds={"derive_and_build": t1 - t0, "simulate": t2 - t1},
                 builds=sim.builds,
                 actuator=act.name if get_actuator(act.name) is act else act)
