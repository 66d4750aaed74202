"""The registry of bench engines: every way the toolkit can run the same closed loop.

Each :class:`Engine` is one entry of :data:`ENGINES` — its name, a one-line
description, whether it does the fixed-step arithmetic of ``c``, whether it gets an
untimed warm-up call, and ``prepare``: a function of the :class:`Scenario` that returns
a zero-argument callable computing the seat-acceleration trace as a NumPy array. Adding
an engine is adding one entry.

``c``
    The generated C of :meth:`ClosedLoop.run <emseat_sym.backends.closed_loop.ClosedLoop.run>`
    loaded with ``casadi.external`` and called on NumPy buffers
    (:class:`~emseat_sym.toolchain.arraycall.ArrayCall`).
``c_ctypes``
    The same shared object called through ``ctypes`` and CasADi's C API
    (``{name}(arg, res, iw, w, mem)``), with no CasADi runtime in between.
``c_dm``
    The same ``casadi.external`` called the plain way, with NumPy arguments that CasADi
    converts to ``DM`` and ``DM`` results converted back (what a casual caller gets).
``casadi_vm``
    The same CasADi function evaluated by CasADi's virtual machine.
``numpy_rk4``
    :class:`~emseat_sym.backends.closed_loop.NumpyClosedLoop`: a fixed-step RK4 loop in
    Python over lambdified SymPy expressions.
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

Examples
--------
>>> list(ENGINES)[:2], ENGINES["casadi_vm"].fixed_step, ENGINES["scipy_rk45"].fixed_step
(['c', 'c_ctypes'], True, False)
>>> parse_engines("numpy_rk4, casadi_vm")
('c', 'casadi_vm', 'numpy_rk4')
"""

from __future__ import annotations

import ctypes
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from functools import cached_property
from types import MappingProxyType

import casadi
import numpy as np

from emseat_sym.backends.closed_loop import ClosedLoop, NumpyClosedLoop, numpy_closed_loop
from emseat_sym.backends.loop_io import STATE_NAMES, output_row
from emseat_sym.errors import CodegenError, ParameterError
from emseat_sym.symbolic.laws import ControllerLaw
from emseat_sym.toolchain.arraycall import ArrayCall
from emseat_sym.toolchain.build import BuiltFunction
from emseat_sym.toolchain.generate import CODEGEN_OPTIONS

__all__ = ["Scenario", "Engine", "ENGINES", "FIXED_STEP_ENGINES", "REFERENCE_ENGINE",
           "parse_engines"]

ACC = output_row("acc")
"""Row of the seat acceleration in the closed loop's per-sample output."""


@dataclass
class Scenario:
    """What every engine runs: one law's closed loop, its compiled run and the inputs.

    Attributes
    ----------
    law : ControllerLaw
    cl : ClosedLoop
        The law's CasADi closed loop at the scenario's step.
    run_fn : casadi.Function
        ``cl.run(N)``, evaluated by CasADi's VM.
    built : BuiltFunction
        ``run_fn`` compiled and loaded (engine ``c``).
    x0 : numpy.ndarray
        Initial state (:data:`~emseat_sym.backends.loop_io.STATE_NAMES`).
    W : numpy.ndarray
        2×N, column-major: road height (m) and seat disturbance (N) per step.
    p, pc : numpy.ndarray
        Plant and controller parameter vectors.
    """

    law: ControllerLaw
    cl: ClosedLoop
    run_fn: casadi.Function
    built: BuiltFunction
    x0: np.ndarray
    W: np.ndarray
    p: np.ndarray
    pc: np.ndarray

    @cached_property
    def numpy_loop(self) -> NumpyClosedLoop:
        """The lambdified twin, built on first use (only the Python engines need it)."""
        return numpy_closed_loop(self.law, self.cl.dt)

    @cached_property
    def inputs_as_lists(self) -> tuple[np.ndarray, np.ndarray, list, list]:
        """``(z_r, d, p, pc)``: copies of the inputs the Python engines take."""
        return (self.W[0].copy(), self.W[1].copy(), [float(v) for v in self.p],
                [float(v) for v in self.pc])


@dataclass(frozen=True)
class Engine:
    """One entry of :data:`ENGINES`.

    Attributes
    ----------
    name : str
    description : str
        One line for tables and ``--json``.
    prepare : callable
        ``prepare(scenario) -> call``; ``call()`` returns the acceleration trace (N,).
    fixed_step : bool
        Whether it computes the same fixed-step RK4 arithmetic as ``c`` (and so must
        agree with it to :data:`~emseat_sym.bench.runner.AGREEMENT_TOL`).
    warm_up : bool
        Whether one untimed call precedes the timed ones (first-touch page faults of
        the buffers, lazy CasADi setup).
    """

    name: str
    description: str
    prepare: Callable[[Scenario], Callable[[], np.ndarray]]
    fixed_step: bool = True
    warm_up: bool = False


# --------------------------------------------------------------------------- CasADi
def _c(s: Scenario) -> Callable[[], np.ndarray]:
    call = s.built.array_call()
    return lambda: call(s.x0, s.W, s.p, s.pc, copy=False)[1][ACC].copy()


class _CtypesRun:
    """A CasADi-generated function called through ctypes: the C API with nothing around.

    Buffers are allocated once; :meth:`__call__` calls ``{name}(arg, res, iw, w, 0)``
    and returns a copy of the acceleration row.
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
        self.inputs = {function.name_in(i): np.zeros(function.size_in(i), order="F")
                       for i in range(function.n_in())}
        self.outputs = {function.name_out(i): np.zeros(function.size_out(i), order="F")
                        for i in range(function.n_out())}
        self._arg = (ctypes.c_void_p * n_arg)(*[a.ctypes.data for a in self.inputs.values()])
        self._res = (ctypes.c_void_p * n_res)(*[r.ctypes.data for r in self.outputs.values()])

    def __call__(self) -> np.ndarray:
        status = self._fn(self._arg, self._res, ctypes.c_void_p(self._iw.ctypes.data),
                          ctypes.c_void_p(self._w.ctypes.data), 0)
        if status != 0:
            raise CodegenError(f"the compiled run returned status {status}")
        return self.outputs["y"][ACC].copy()


def _c_ctypes(s: Scenario) -> Callable[[], np.ndarray]:
    raw = _CtypesRun(s.built.so_path, s.built.function)
    raw.inputs["x"][...] = s.x0.reshape(-1, 1)
    raw.inputs["p"][...] = s.p.reshape(-1, 1)
    raw.inputs["pc"][...] = s.pc.reshape(-1, 1)
    w = raw.inputs["w"]

    def call() -> np.ndarray:
        w[...] = s.W  # the road is copied in on every call, as the other engines do
        return raw()

    return call


def _c_dm(s: Scenario) -> Callable[[], np.ndarray]:
    fn = s.built.function
    return lambda: np.array(fn(s.x0, s.W, s.p, s.pc)[1])[ACC]


def _casadi_vm(s: Scenario) -> Callable[[], np.ndarray]:
    vm = ArrayCall(s.run_fn)
    return lambda: vm(s.x0, s.W, s.p, s.pc, copy=False)[1][ACC].copy()


# --------------------------------------------------------------------------- Python
def _numpy_rk4(s: Scenario) -> Callable[[], np.ndarray]:
    nl = s.numpy_loop
    zr, d, p, pc = s.inputs_as_lists
    return lambda: nl.run(zr, d, p, pc, s.x0)[ACC]


def _scipy_rk45_run(nl: NumpyClosedLoop, x0, zr, d, p, pc) -> np.ndarray:
    from scipy.integrate import solve_ivp

    dt, ode, ctrl = nl.dt, nl.ode, nl.controller
    x = np.array(x0, dtype=float)
    acc = np.empty(zr.size)
    seat = STATE_NAMES.index("dz_s")  # ẋ of the plant's state: its dz_s row is the acceleration
    n = STATE_NAMES.index("xi")       # the plant's states come first
    for k in range(zr.size):
        iu, il, xi_next = ctrl(nl.measured(x), pc)
        zk, dk = zr[k], d[k]

        def rhs(t, y, iu=iu, il=il, zk=zk, dk=dk):
            return ode(y, iu, il, zk, dk, p)

        acc[k] = rhs(0.0, x[:n])[seat]
        t0 = k * dt
        sol = solve_ivp(rhs, (t0, t0 + dt), x[:n], method="RK45", max_step=dt)
        if not sol.success:  # pragma: no cover - RK45 on a smooth interval does not fail
            raise CodegenError(f"solve_ivp failed at t = {t0:.3f} s: {sol.message}")
        x = np.concatenate([sol.y[:, -1], [float(xi_next)]])
    return acc


def _scipy_rk45(s: Scenario) -> Callable[[], np.ndarray]:
    nl = s.numpy_loop
    zr, d, p, pc = s.inputs_as_lists
    return lambda: _scipy_rk45_run(nl, s.x0, zr, d, p, pc)


def _python_control_system(nl: NumpyClosedLoop, p, pc):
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
        lambda t, x, u, params: advance(t, x, u)[1][ACC:ACC + 1],
        inputs=["z_r", "d"], outputs=["acc"], states=list(STATE_NAMES), dt=nl.dt,
        name=f"{nl.name}_closed_loop")


def _python_control(s: Scenario) -> Callable[[], np.ndarray]:
    import control

    zr, _, p, pc = s.inputs_as_lists
    system = _python_control_system(s.numpy_loop, p, pc)
    t = np.arange(zr.size) * s.cl.dt

    def call() -> np.ndarray:
        resp = control.input_output_response(system, t, s.W, s.x0)
        return np.asarray(resp.outputs, dtype=float).reshape(-1)

    return call


# --------------------------------------------------------------------------- registry
ENGINES: Mapping[str, Engine] = MappingProxyType({e.name: e for e in (
    Engine("c", "generated C via casadi.external, NumPy buffers", _c, warm_up=True),
    Engine("c_ctypes", "the same .so via ctypes and CasADi's C API", _c_ctypes,
           warm_up=True),
    Engine("c_dm", "the same casadi.external, NumPy->DM->NumPy call", _c_dm, warm_up=True),
    Engine("casadi_vm", "the same CasADi function in CasADi's VM", _casadi_vm,
           warm_up=True),
    Engine("numpy_rk4", "fixed-step RK4 in Python over lambdified SymPy", _numpy_rk4),
    Engine("scipy_rk45", "solve_ivp RK45 per sample, max_step = dt", _scipy_rk45,
           fixed_step=False),
    Engine("python_control", "input_output_response, discrete NonlinearIOSystem",
           _python_control),
)})
"""The engines, in the order they run and print."""

REFERENCE_ENGINE = "c"
"""The engine every other is timed and checked against; it always runs."""

FIXED_STEP_ENGINES = frozenset(name for name, e in ENGINES.items() if e.fixed_step)
"""Engines that compute the same fixed-step RK4 arithmetic as ``c``."""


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
    chosen = {REFERENCE_ENGINE, *names}
    return tuple(n for n in ENGINES if n in chosen)
