"""Stage 8 — bench: the generated C against the other ways to run the same closed loop.

One scenario — the ISMC law, no seat disturbance, ``t_end`` at the fixed step ``dt``
(30 s at 1 ms by default) on the study's ISO 8608 road — is run by every engine:

``c``
    The generated C of :meth:`ClosedLoop.run <emseat_sym.backends.closed_loop.ClosedLoop.run>`
    loaded with ``casadi.external`` and called on NumPy buffers
    (:class:`~emseat_sym.toolchain.codegen.ArrayCall`).
``c_ctypes``
    The same shared object called through ``ctypes`` and CasADi's C API
    (``{name}(arg, res, iw, w, mem)``), with no CasADi runtime in between.
``c_dm``
    The same ``casadi.external`` called the plain way, with NumPy arguments that CasADi
    converts to ``DM`` and ``DM`` results converted back (what a casual caller gets).
``casadi_vm``
    The same CasADi function evaluated by CasADi's virtual machine.
``numpy_rk4``
    :class:`~emseat_sym.backends.closed_loop.NumpyClosedLoop`: a fixed-step RK4 loop in Python
    over lambdified SymPy expressions.
``scipy_rk45``
    ``scipy.integrate.solve_ivp`` (RK45, ``max_step = dt``, default tolerances) over
    each sample interval, with the road, the disturbance and the sampled currents held;
    the integrator restarts at every sample because the digital controller changes its
    output there.
``python_control``
    ``control.input_output_response`` on a discrete-time ``NonlinearIOSystem`` whose
    update is one sampled-controller + RK4 step — the same closed loop in
    python-control's terms (it cannot connect a discrete controller to a continuous
    plant).

Each engine's time is the wall time of one call from the scenario's NumPy inputs to the
seat-acceleration trace as a NumPy array, median over ``repeat`` calls; the CasADi-based
engines get one untimed warm-up call first. Every engine is checked against ``c``: the
fixed-step ones must agree to :data:`AGREEMENT_TOL`, the adaptive one is reported as it
is. ``c`` is always run, as the reference.

The batch runs many occupants over many roads through ``Function.map`` with threads
(see :func:`summary_function` for what each run returns). A full default bench (five
repeats of every engine, 1000 batch runs) takes under a minute on the 2-core development
machine, nearly all of it in the three Python engines (``scipy_rk45`` alone needs a few
seconds per run); ``engines`` selects a subset.
"""

from __future__ import annotations

import ctypes
import math
import os
import platform
import subprocess
import time
from collections.abc import Callable, Sequence

import casadi
import numpy as np

from emseat_sym.backends.closed_loop import (MAPACCUM_BASE, OUTPUT_NAMES, PARAM_NAMES, STATE_NAMES, ClosedLoop,
                          closed_loop, initial_state, numpy_closed_loop, param_vector)
from emseat_sym.toolchain.codegen import CODEGEN_OPTIONS, DEFAULT_CFLAGS, ArrayCall, build_function, find_compiler
from emseat_sym.errors import CodegenError, ParameterError
from emseat_sym.params import Params
from emseat_sym.derivation import derive
from emseat_sym.progress import finite_or_none, say
from emseat_sym.study.road import road_from_params

__all__ = [
    "ENGINES",
    "FIXED_STEP_ENGINES",
    "AGREEMENT_TOL",
    "TARGETS",
    "BATCH_OUTPUTS",
    "BATCH_M_S_RANGE",
    "parse_engines",
    "summary_function",
    "run_bench",
    "bench_text",
]

ENGINES = {
    "c": "generated C via casadi.external, NumPy buffers",
    "c_ctypes": "the same .so via ctypes and CasADi's C API",
    "c_dm": "the same casadi.external, NumPy->DM->NumPy call",
    "casadi_vm": "the same CasADi function in CasADi's VM",
    "numpy_rk4": "fixed-step RK4 in Python over lambdified SymPy",
    "scipy_rk45": "solve_ivp RK45 per sample, max_step = dt",
    "python_control": "input_output_response, discrete NonlinearIOSystem",
}
"""Engine names, in the order they run and print, with one-line descriptions."""

FIXED_STEP_ENGINES = frozenset(ENGINES) - {"scipy_rk45"}
"""Engines that compute the same fixed-step RK4 arithmetic as ``c``."""

AGREEMENT_TOL = 1e-9
"""Largest seat-acceleration deviation from ``c`` (m/s²) a fixed-step engine may show."""

TARGETS = {
    "c_median_s": 3e-3,
    "python_control_over_c": 100.0,
    "batch_runs_per_s": 600.0,
}
"""The issue's targets on the 2-core machine: a ``c`` run at or under 3 ms, ``c`` at
least 100× faster than ``python_control``, and a batch of 600 runs/s or more."""

BATCH_OUTPUTS = ("acc_rms", "min_gap", "i_upper_rms", "i_lower_rms")
"""What each batch run returns: RMS seat acceleration (m/s²), the smallest magnet gap
over the run (m), and the RMS of each coil current (A)."""

BATCH_M_S_RANGE = (60.0, 120.0)
"""Occupant-and-seat masses of the batch are drawn uniformly from this range, kg."""

# Runs per map call: bounds the batch's road buffer (runs × steps doubles, 24 MB for 100
# runs of 30 000 steps) while each call still keeps every thread busy for ~0.1 s.
_BATCH_CHUNK = 100

_ACC = OUTPUT_NAMES.index("acc")
_CASADI_ENGINES = ("c", "c_ctypes", "c_dm", "casadi_vm")


# --------------------------------------------------------------------------- checks
def _check_count(name: str, value) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise ParameterError(f"{name} = {value!r} is not an integer; allowed 1, 2, 3, ...")
    if value < 1:
        raise ParameterError(f"{name} = {value!r} is out of range; allowed 1, 2, 3, ...")
    return int(value)


def parse_engines(engines: str | Sequence[str] | None) -> tuple[str, ...]:
    """The engines to run, in :data:`ENGINES` order, ``c`` always among them.

    Parameters
    ----------
    engines : str, sequence of str or None
        A comma-separated string (``"c,numpy_rk4"``), a sequence of names, or None for
        all of :data:`ENGINES`.

    Raises
    ------
    ParameterError
        If a name is not in :data:`ENGINES` or none is given.

    Examples
    --------
    >>> parse_engines("numpy_rk4, casadi_vm")
    ('c', 'casadi_vm', 'numpy_rk4')
    """
    if engines is None:
        return tuple(ENGINES)
    names = engines.split(",") if isinstance(engines, str) else list(engines)
    names = [str(n).strip() for n in names if str(n).strip()]
    allowed = ", ".join(ENGINES)
    if not names:
        raise ParameterError(f"engines = {engines!r} names no engine; choose from {allowed}")
    for n in names:
        if n not in ENGINES:
            raise ParameterError(f"engine {n!r} is not allowed; choose from {allowed}")
    chosen = {"c", *names}
    return tuple(n for n in ENGINES if n in chosen)


# --------------------------------------------------------------------------- engines
class _CtypesRun:
    """A CasADi-generated function called through ctypes: the C API with nothing around.

    Buffers are allocated once; :meth:`__call__` copies the road into place, calls
    ``{name}(arg, res, iw, w, 0)`` and returns a copy of the acceleration row.
    """

    def __init__(self, so_path, function: casadi.Function):
        if CODEGEN_OPTIONS["casadi_int"] != "long long int":  # pragma: no cover
            raise CodegenError("the ctypes engine assumes casadi_int = long long int")
        name = function.name()
        self._lib = ctypes.CDLL(str(so_path))
        self._fn = getattr(self._lib, name)
        self._fn.restype = ctypes.c_int
        sizes = [ctypes.c_longlong() for _ in range(4)]
        work = getattr(self._lib, f"{name}_work")
        if work(*(ctypes.byref(s) for s in sizes)) != 0:
            raise CodegenError(f"{name}_work failed in {so_path}")
        n_arg, n_res, n_iw, n_w = (s.value for s in sizes)
        self._iw = np.zeros(max(n_iw, 1), dtype=np.int64)
        self._w = np.zeros(max(n_w, 1))
        self.inputs = [np.zeros(function.size_in(i), order="F") for i in range(function.n_in())]
        self.outputs = [np.zeros(function.size_out(i), order="F")
                        for i in range(function.n_out())]
        self._arg = (ctypes.c_void_p * n_arg)(*[a.ctypes.data for a in self.inputs])
        self._res = (ctypes.c_void_p * n_res)(*[r.ctypes.data for r in self.outputs])

    def __call__(self, W: np.ndarray) -> np.ndarray:
        self.inputs[1][...] = W
        status = self._fn(self._arg, self._res, ctypes.c_void_p(self._iw.ctypes.data),
                          ctypes.c_void_p(self._w.ctypes.data), 0)
        if status != 0:
            raise CodegenError(f"the compiled run returned status {status}")
        return self.outputs[1][_ACC].copy()


def _scipy_rk45(nl, x0, zr, d, p, pc) -> np.ndarray:
    from scipy.integrate import solve_ivp

    dt, ode, ctrl = nl.dt, nl.ode, nl.controller
    x = np.array(x0, dtype=float)
    acc = np.empty(zr.size)
    for k in range(zr.size):
        iu, il, xi_next = ctrl([x[0], x[1], x[2], x[3], x[6]], pc)
        zk, dk = zr[k], d[k]

        def rhs(t, y, iu=iu, il=il, zk=zk, dk=dk):
            return ode(y, iu, il, zk, dk, p)

        acc[k] = rhs(0.0, x[:6])[1]
        t0 = k * dt
        sol = solve_ivp(rhs, (t0, t0 + dt), x[:6], method="RK45", max_step=dt)
        if not sol.success:  # pragma: no cover - RK45 on a smooth interval does not fail
            raise CodegenError(f"solve_ivp failed at t = {t0:.3f} s: {sol.message}")
        x = np.concatenate([sol.y[:, -1], [float(xi_next)]])
    return acc


def _python_control_system(nl, p, pc):
    import control

    cache: dict = {}

    def advance(t, x, u):
        # input_output_response asks for the output and then the update at the same
        # (t, x, u): evaluate the step once for both.
        key = (float(t), np.asarray(x, dtype=float).tobytes(),
               np.asarray(u, dtype=float).tobytes())
        if cache.get("key") != key:
            cache["key"] = key
            cache["value"] = nl.step(x, u[0], u[1], p, pc)
        return cache["value"]

    return control.NonlinearIOSystem(
        lambda t, x, u, params: advance(t, x, u)[0],
        lambda t, x, u, params: advance(t, x, u)[1][_ACC:_ACC + 1],
        inputs=["z_r", "d"], outputs=["acc"], states=list(STATE_NAMES), dt=nl.dt,
        name=f"{nl.name}_closed_loop")


def _engine_calls(names, law, cl: ClosedLoop, run_fn, built, x0, W, p, pc
                  ) -> dict[str, Callable[[], np.ndarray]]:
    """Zero-argument callables, one per engine, each returning the acceleration trace."""
    calls: dict[str, Callable[[], np.ndarray]] = {}
    zr, d = W[0].copy(), W[1].copy()
    nl = numpy_closed_loop(law, cl.dt) if set(names) & {"numpy_rk4", "scipy_rk45",
                                                       "python_control"} else None
    pl, pcl = [float(v) for v in p], [float(v) for v in pc]
    for name in names:
        if name == "c":
            call = built.array_call()
            calls[name] = lambda call=call: call(x0, W, p, pc, copy=False)[1][_ACC].copy()
        elif name == "c_ctypes":
            raw = _CtypesRun(built.so_path, built.function)
            raw.inputs[0][...] = x0.reshape(-1, 1)
            raw.inputs[2][...] = p.reshape(-1, 1)
            raw.inputs[3][...] = pc.reshape(-1, 1)
            calls[name] = lambda raw=raw: raw(W)
        elif name == "c_dm":
            fn = built.function
            calls[name] = lambda fn=fn: np.array(fn(x0, W, p, pc)[1])[_ACC]
        elif name == "casadi_vm":
            vm = ArrayCall(run_fn)
            calls[name] = lambda vm=vm: vm(x0, W, p, pc, copy=False)[1][_ACC].copy()
        elif name == "numpy_rk4":
            calls[name] = lambda: nl.run(zr, d, pl, pcl, x0)[_ACC]
        elif name == "scipy_rk45":
            calls[name] = lambda: _scipy_rk45(nl, x0, zr, d, pl, pcl)
        elif name == "python_control":
            import control

            system = _python_control_system(nl, pl, pcl)
            t = np.arange(zr.size) * cl.dt

            def pc_call(system=system, t=t):
                resp = control.input_output_response(system, t, W, x0)
                return np.asarray(resp.outputs, dtype=float).reshape(-1)

            calls[name] = pc_call
    return calls


# --------------------------------------------------------------------------- batch
def summary_function(cl: ClosedLoop, n_steps: int) -> casadi.Function:
    """One run reduced to the numbers a study of many runs keeps.

    ``(zr[1×N], p[12]) -> stats[4]`` with ``stats`` as in :data:`BATCH_OUTPUTS`: the run
    starts at rest, has no seat disturbance, and its controller gets the plant's
    parameters (it knows the occupant's mass). The step is folded over the run with the
    sums of squares, the smallest gap and the parameters carried in the accumulated
    state, so nothing of length N is returned (1000 full traces of 10×30 000 outputs
    would be 2.4 GB; what remains is each thread's work memory, 23×N doubles). A run
    that diverges shows up as a NaN RMS.

    Parameters
    ----------
    cl : ClosedLoop
    n_steps : int
        Steps per run (>= 1).

    Returns
    -------
    casadi.Function
        Named ``{law}_summary``.
    """
    n_steps = _check_count("n_steps", n_steps)
    n_acc = 4  # three sums of squares and the smallest gap
    xa = casadi.SX.sym("xa", len(STATE_NAMES) + n_acc + len(PARAM_NAMES))
    z_r = casadi.SX.sym("z_r")
    ns = len(STATE_NAMES)
    x, sums, gap, p = xa[:ns], xa[ns:ns + 3], xa[ns + 3], xa[ns + n_acc:]
    x_next, y = cl.step(x, casadi.vertcat(z_r, 0), p, p)
    delta_u = p[PARAM_NAMES.index("z0")] + x[STATE_NAMES.index("z_c")] - x[0]
    delta_l = p[PARAM_NAMES.index("gap_total")] - delta_u
    rows = [_ACC, OUTPUT_NAMES.index("i_upper"), OUTPUT_NAMES.index("i_lower")]
    xa_next = casadi.vertcat(
        x_next, sums + casadi.vertcat(*[y[r] ** 2 for r in rows]),
        casadi.fmin(gap, casadi.fmin(delta_u, delta_l)), p)
    stats_step = casadi.Function(f"{cl.name}_stats_step", [xa, z_r], [xa_next],
                                 ["xa", "z_r"], ["xa_next"], {"cse": True})
    fold = stats_step.mapaccum(f"{cl.name}_stats_run", n_steps, [0], [0],
                               {"base": MAPACCUM_BASE})
    ZR = casadi.MX.sym("zr", 1, n_steps)
    P = casadi.MX.sym("p", len(PARAM_NAMES))
    start = casadi.vertcat(casadi.DM(initial_state()), casadi.DM.zeros(3), casadi.inf, P)
    last = fold(start, ZR)[:, -1]
    stats = casadi.vertcat(casadi.sqrt(last[ns:ns + 3] / n_steps), last[ns + 3])
    stats = stats[[0, 3, 1, 2]]  # acc_rms, min_gap, i_upper_rms, i_lower_rms
    return casadi.Function(f"{cl.name}_summary", [ZR, P], [stats], ["zr", "p"], ["stats"])


def _road(params: Params, seed: int) -> np.ndarray:
    return road_from_params(params.with_overrides({"seed": int(seed)})).zr


def _run_batch(params: Params, cl: ClosedLoop, single: ArrayCall, runs: int) -> dict:
    """``runs`` occupants (m_s uniform in BATCH_M_S_RANGE) on roads seeded seed, seed+1, ..."""
    n = params.n_steps
    threads = _thread_count()
    built = build_function(summary_function(cl, n))
    p0 = param_vector(params)
    masses = np.random.default_rng(params.road.seed).uniform(*BATCH_M_S_RANGE, runs)
    seeds = params.road.seed + np.arange(runs)
    stats = np.empty((len(BATCH_OUTPUTS), runs))
    calls: dict[int, ArrayCall] = {}
    seconds = road_seconds = cpu_seconds = 0.0
    for start in range(0, runs, _BATCH_CHUNK):
        size = min(_BATCH_CHUNK, runs - start)
        if size not in calls:
            calls[size] = ArrayCall(built.function.map(size, "thread", threads))
        call = calls[size]
        zr_in, p_in = call.inputs
        t0 = time.perf_counter()
        for j in range(size):
            k = start + j
            zr_in[0, j * n:(j + 1) * n] = _road(params, seeds[k])
            p_in[:, j] = p0
            p_in[PARAM_NAMES.index("m_s"), j] = masses[k]
        t1, c1 = time.perf_counter(), time.process_time()
        call.evaluate()
        t2, c2 = time.perf_counter(), time.process_time()
        cpu_seconds += c2 - c1
        stats[:, start:start + size] = call.outputs[0].reshape(len(BATCH_OUTPUTS), size,
                                                               order="F")
        road_seconds += t1 - t0
        seconds += t2 - t1
    # Run 0 again through the single-run C: the fold must reproduce its trace's numbers.
    p_first = p0.copy()
    p_first[PARAM_NAMES.index("m_s")] = masses[0]
    _, Y = single(initial_state(), np.vstack([_road(params, seeds[0]), np.zeros(n)]),
                  p_first, p_first)
    z0, gap_total = p_first[PARAM_NAMES.index("z0")], p_first[PARAM_NAMES.index("gap_total")]
    d_up = z0 + Y[STATE_NAMES.index("z_c")] - Y[0]
    expect = [math.sqrt(np.mean(Y[_ACC] ** 2)), float(np.min(np.minimum(d_up, gap_total - d_up))),
              math.sqrt(np.mean(Y[OUTPUT_NAMES.index("i_upper")] ** 2)),
              math.sqrt(np.mean(Y[OUTPUT_NAMES.index("i_lower")] ** 2))]
    acc_rms, gaps = stats[0], stats[1]
    finite = np.isfinite(acc_rms)
    return {
        "runs": runs,
        "seconds": seconds,
        "runs_per_s": runs / seconds if seconds > 0 else None,
        "threads": threads,
        # CPU time of this process over the timed calls: about threads × seconds when
        # every thread had a core to itself, less when other work shared them.
        "cpu_seconds": cpu_seconds,
        "chunk": min(_BATCH_CHUNK, runs),
        "returns": list(BATCH_OUTPUTS),
        "road_seeds": [int(seeds[0]), int(seeds[-1])],
        "m_s_range_kg": list(BATCH_M_S_RANGE),
        "controller_knows_mass": True,
        "road_seconds": road_seconds,
        "check_max_dev": float(np.max(np.abs(stats[:, 0] - np.array(expect)))),
        "acc_rms_m_s2": ({"min": float(acc_rms[finite].min()),
                          "median": float(np.median(acc_rms[finite])),
                          "max": float(acc_rms[finite].max())} if finite.any() else None),
        "min_gap_m": finite_or_none(np.nanmin(gaps)) if np.isfinite(gaps).any() else None,
        "contacts": int(np.sum(~finite | (gaps <= params.magnet.delta_min))),
    }


def _thread_count() -> int:
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):  # not on Linux
        return max(1, os.cpu_count() or 1)


# --------------------------------------------------------------------------- machine
def _machine() -> dict:
    import control
    import scipy
    import sympy

    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as fh:
            for line in fh:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    compiler = find_compiler()
    version = None
    if compiler:
        proc = subprocess.run([*compiler, "--version"], capture_output=True, text=True,
                              check=False)
        version = (proc.stdout.strip().splitlines() or [None])[0]
    try:
        load = [round(x, 2) for x in os.getloadavg()]
    except (AttributeError, OSError):  # not on Unix
        load = None
    return {
        "cpu": cpu,
        "cores": os.cpu_count(),
        "loadavg_1_5_15min": load,
        "threads_available": _thread_count(),
        "platform": platform.platform(),
        "python": platform.python_version(),
        "casadi": casadi.__version__,
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "control": control.__version__,
        "sympy": sympy.__version__,
        "compiler": " ".join(compiler) if compiler else None,
        "compiler_version": version,
        "cflags": list(DEFAULT_CFLAGS),
        "cse": True,
        "mapaccum_base": MAPACCUM_BASE,
    }


# --------------------------------------------------------------------------- bench
def run_bench(params: Params | None = None, repeat: int = 5, batch: int = 1000,
              engines: str | Sequence[str] | None = None, progress: bool = False) -> dict:
    """Time the scenario on each engine and the batch; the ``emseat bench --json`` object.

    Parameters
    ----------
    params : Params, optional
        The scenario's parameters (``t_end``, ``dt``, road, vehicle); the defaults give
        the paper's 30 s at 1 ms on a class-C road at 60 km/h.
    repeat : int
        Timed calls per engine (>= 1); the median is reported.
    batch : int
        Runs in the batch (>= 1).
    engines : str, sequence of str or None
        Comma-separated subset of :data:`ENGINES` (``c`` is always run); None for all.
    progress : bool
        Print a line on stderr as each engine starts.

    Returns
    -------
    dict
        ``{"scenario", "engines": {NAME: {"median_s", "ratio_to_c", "max_dev", ...}},
        "batch": {"runs", "seconds", "runs_per_s", "threads", ...}, "targets",
        "machine"}``; ``max_dev`` is the largest |seat acceleration − c's| in m/s²,
        ``ratio_to_c`` the engine's median over c's. Non-finite numbers are None, so
        the object is valid JSON.

    Raises
    ------
    ParameterError
        On an unknown engine, ``repeat`` or ``batch`` below 1, or ``params`` that is not
        a :class:`~emseat_sym.params.Params`.
    CodegenError
        If no C compiler is available (the bench compares against compiled C).

    Examples
    --------
    >>> r = run_bench(Params().with_overrides({"t_end": 0.05}), repeat=1, batch=2,
    ...               engines="casadi_vm")                         # doctest: +SKIP
    >>> sorted(r["engines"]), r["batch"]["runs"]                   # doctest: +SKIP
    (['c', 'casadi_vm'], 2)
    """
    params = Params() if params is None else params
    if not isinstance(params, Params):
        raise ParameterError(f"params = {type(params).__name__} is not allowed; pass a Params")
    repeat = _check_count("repeat", repeat)
    batch = _check_count("batch", batch)
    names = parse_engines(engines)
    machine = _machine()  # first, so that the load average is the machine's, not ours

    say(progress, "deriving the ISMC law and compiling its closed loop ...")
    law = derive(params).laws["ismc"]
    cl = closed_loop(law, params.sim.dt)
    n = params.n_steps
    run_fn = cl.run(n)
    built = build_function(run_fn)
    if built.engine != "c":
        raise CodegenError("emseat bench compares against compiled C, but no C compiler "
                           "was found (set $CC or install cc)")
    road = road_from_params(params)
    # Column-major, as CasADi stores it: handing W to the compiled run is then one
    # contiguous copy instead of a transposing one.
    W = np.asfortranarray(np.vstack([road.zr, np.zeros(n)]))
    p = param_vector(params)
    pc = p.copy()
    x0 = initial_state()

    calls = _engine_calls(names, law, cl, run_fn, built, x0, W, p, pc)
    results: dict[str, dict] = {}
    reference = None
    for name in names:
        say(progress, f"  {name:15s} {repeat} x {params.sim.t_end:g} s ...")
        fn = calls[name]
        if name in _CASADI_ENGINES:
            fn()  # warm-up: first-touch page faults of the buffers, lazy CasADi setup
        times = []
        acc = None
        for _ in range(repeat):
            t0 = time.perf_counter()
            acc = fn()
            times.append(time.perf_counter() - t0)
        if name == "c":
            reference = acc
        dev = float(np.max(np.abs(acc - reference))) if acc.shape == reference.shape \
            else math.inf
        fixed = name in FIXED_STEP_ENGINES
        results[name] = {
            "median_s": float(np.median(times)),
            "min_s": float(np.min(times)),
            "times_s": [float(t) for t in times],
            "max_dev": finite_or_none(dev),
            "fixed_step": fixed,
            "agrees": bool(dev <= AGREEMENT_TOL) if fixed else None,
            "description": ENGINES[name],
        }
    c_median = results["c"]["median_s"]
    for entry in results.values():
        entry["ratio_to_c"] = entry["median_s"] / c_median

    say(progress, f"  batch           {batch} runs on {_thread_count()} threads ...")
    batch_result = _run_batch(params, cl, built.array_call(), batch)

    targets = {"c_median_s": {"target": TARGETS["c_median_s"], "value": c_median,
                              "met": c_median <= TARGETS["c_median_s"]}}
    if "python_control" in results:
        ratio = results["python_control"]["ratio_to_c"]
        targets["python_control_over_c"] = {"target": TARGETS["python_control_over_c"],
                                            "value": ratio,
                                            "met": ratio >= TARGETS["python_control_over_c"]}
    rate = batch_result["runs_per_s"]
    targets["batch_runs_per_s"] = {"target": TARGETS["batch_runs_per_s"], "value": rate,
                                   "met": rate is not None and rate >= TARGETS["batch_runs_per_s"]}
    return {
        "scenario": {
            "controller": "ismc",
            "disturbance": "none",
            "t_end_s": params.sim.t_end,
            "dt_s": params.sim.dt,
            "n_steps": n,
            "road_class": params.road.road_class,
            "speed_kmh": params.road.speed_kmh,
            "road_seed": params.road.seed,
            "noise_convention": params.road.noise_convention,
            "repeat": repeat,
        },
        "engines": results,
        "batch": batch_result,
        "targets": targets,
        "machine": machine,
    }


# --------------------------------------------------------------------------- text
def _duration(s: float | None) -> str:
    if s is None:
        return "n/a"
    if s < 1.0:
        return f"{s * 1e3:.2f} ms"
    return f"{s:.2f} s"


def bench_text(result: dict) -> str:
    """The result of :func:`run_bench` as a readable table.

    Examples
    --------
    >>> r = {"scenario": {"t_end_s": 1.0, "dt_s": 1e-3, "n_steps": 1000,
    ...                   "road_class": "C", "repeat": 1},
    ...      "engines": {"c": {"median_s": 1e-4, "ratio_to_c": 1.0, "max_dev": 0.0,
    ...                        "agrees": True}},
    ...      "batch": {"runs": 2, "seconds": 1e-3, "runs_per_s": 2000.0, "threads": 2,
    ...                "road_seconds": 1e-3},
    ...      "targets": {}, "machine": {"cpu": "x", "cores": 2, "compiler_version": "cc"}}
    >>> print(bench_text(r).splitlines()[2])
    engine              median     x c  max |acc - c| m/s2  agrees
    """
    sc, m = result["scenario"], result["machine"]
    lines = [
        f"emseat bench: ISMC, no disturbance, {sc['t_end_s']:g} s at {sc['dt_s'] * 1e3:g} ms "
        f"({sc['n_steps']} steps), class-{sc['road_class']} road, median of "
        f"{sc['repeat']}",
        "",
        f"{'engine':15s} {'median':>10s} {'x c':>7s}  {'max |acc - c| m/s2':>18s}  agrees",
    ]
    for name, e in result["engines"].items():
        dev = "n/a" if e["max_dev"] is None else f"{e['max_dev']:.2e}"
        agrees = {True: "yes", False: "NO", None: "(adaptive)"}[e.get("agrees")]
        ratio = e["ratio_to_c"]
        shown = f"{ratio:.2f}" if ratio < 10 else f"{ratio:.0f}"
        lines.append(f"{name:15s} {_duration(e['median_s']):>10s} {shown:>7s}  "
                     f"{dev:>18s}  {agrees}")
    b = result["batch"]
    rate = "n/a" if b["runs_per_s"] is None else f"{b['runs_per_s']:.0f}"
    lines += ["", f"batch: {b['runs']} runs in {_duration(b['seconds'])} = {rate} runs/s on "
                  f"{b['threads']} threads (roads generated beforehand, "
                  f"{_duration(b['road_seconds'])})"]
    if b.get("cpu_seconds") is not None and b["seconds"] > 0:
        lines.append(f"       {b['cpu_seconds'] / b['seconds']:.2f} cores busy on average "
                     f"during the batch")
    if result["targets"]:
        lines.append("")
        labels = {"c_median_s": "c run <= 3 ms",
                  "python_control_over_c": "c >= 100x faster than python_control",
                  "batch_runs_per_s": "batch >= 600 runs/s"}
        for key, t in result["targets"].items():
            value = t["value"]
            shown = (_duration(value) if key == "c_median_s"
                     else "n/a" if value is None else f"{value:.0f}")
            lines.append(f"target {labels[key]:38s} {'met' if t['met'] else 'MISSED'} "
                         f"({shown})")
    load = m.get("loadavg_1_5_15min")
    lines += ["", f"machine: {m['cpu']}, {m['cores']} cores"
                  + (f", load {load[0]:g} before the bench" if load else "")
                  + f"; {m.get('compiler_version')}"]
    return "\n".join(lines)
