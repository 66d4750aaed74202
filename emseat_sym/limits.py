"""Bounded work: what a run, a study, a batch or a sweep will cost, checked before it starts.

Every command that simulates first estimates the memory its traces and buffers need and
the time the compiled runs take, and refuses — with one line naming the parameter, the
estimate and the flag that raises the limit — what exceeds a limit. The estimates are
deliberately simple (bytes per stored sample, seconds per step from the benchmark) and
err on the high side; they are meant to stop a typo such as ``t_end=1e7`` before it
spins for hours, not to predict to the percent.

Examples
--------
>>> w = estimate_work(n_steps=30_000, n_runs=8)
>>> round(w.memory_bytes / 2**20), w.seconds < 1.0
(59, True)
>>> check_work(estimate_work(n_steps=10**10, n_runs=8), what="t_end = 1e+07 s")
Traceback (most recent call last):
...
emseat_sym.limits.WorkLimitError: t_end = 1e+07 s needs about 19073 GiB of memory; the limit is 2 GiB (raise it with --max-memory GiB)
"""

from __future__ import annotations

import contextlib
import contextvars
import math
import os
from dataclasses import dataclass

from emseat_sym.errors import ParameterError

__all__ = [
    "usable_cores",
    "WORKER_SERVER_ENV_VAR",
    "worker_context",
    "worker_init",
    "linux_prctl",
    "result_of",
    "interrupt_with",
    "raise_pending",
    "clear_pending",
    "interrupts_deferred",
    "BYTES_PER_SAMPLE",
    "SECONDS_PER_STEP",
    "DEFAULT_MAX_MEMORY_GIB",
    "DEFAULT_MAX_SECONDS",
    "CHUNK_STEPS",
    "WorkLimitError",
    "WorkEstimate",
    "estimate_work",
    "check_work",
    "limits_from_env",
    "work_limits",
    "run_cost_text",
    "study_work",
    "SWEEP_SECONDS_PER_STEP",
    "POINT_BYTES",
    "RESULT_BYTES_PER_RUN",
    "TRACE_COPIES",
    "sweep_work",
]

BYTES_PER_SAMPLE = 256
"""Peak memory per run and step, bytes: the traces (10 outputs, 7 states, 2 inputs as
doubles) and the measures' and figures' temporaries. Measured: 5.4 GB peak for the
study at t_end = 3000 s (8 runs of 3e6 steps), 225 bytes per sample; rounded up."""

SECONDS_PER_STEP = 2e-7
"""Upper estimate of one compiled closed-loop step, s (measured: 8–9e-8 on the 2-core
development machine; CasADi's virtual machine is about ten times slower)."""

SWEEP_SECONDS_PER_STEP = 1e-6
"""Upper estimate of one step of a sweep's run, s: the compiled step and the measures
taken of it (measured: 28 ms of CPU per 30 000-step run, 9.3e-7 s per step)."""

POINT_BYTES = 4096
"""Memory per grid point of a sweep, bytes: its checked parameters (measured: 1.7 kB)."""

RESULT_BYTES_PER_RUN = 2048
"""Memory per kept run of a sweep, bytes: its measures and contact time, their copies in
the Dataset and the CSV text (about 25 doubles each); rounded up."""

TRACE_COPIES = 3
"""Copies of a sweep's kept traces at its peak: the sweep's arrays, the netCDF bytes built
from them in memory and the copy that is written (measured: 4.25 GB peak for 2 GB of
traces)."""

DEFAULT_MAX_MEMORY_GIB = 2.0
"""Default memory limit of one command, GiB (``--max-memory``, ``EMSEAT_MAX_MEMORY_GIB``)."""

DEFAULT_MAX_SECONDS = 3600.0
"""Default limit of the estimated compute time of one command, s (``--max-seconds``,
``EMSEAT_MAX_SECONDS``)."""

CHUNK_STEPS = 30_000
"""Steps per compiled call when a long run is simulated in chunks (one 30 s run at 1 ms)."""


class WorkLimitError(ParameterError):
    """The requested work exceeds a limit; raising the limit is the user's decision."""


@dataclass(frozen=True)
class WorkEstimate:
    """What a piece of work will cost.

    Attributes
    ----------
    n_steps : int
        Steps per run.
    n_runs : int
        Runs whose traces are held at once.
    memory_bytes : float
        Estimated peak memory of the traces and buffers, bytes.
    seconds : float
        Estimated compute time of the compiled runs, s (upper estimate).
    """

    n_steps: int
    n_runs: int
    memory_bytes: float
    seconds: float


def estimate_work(n_steps: int, n_runs: int, held_runs: int | None = None,
                  seconds_per_step: float = SECONDS_PER_STEP) -> WorkEstimate:
    """Estimate memory and time of ``n_runs`` runs of ``n_steps`` steps.

    ``held_runs`` is how many runs keep full traces in memory at once (default all of
    them, as a study does; a batch or sweep that keeps summaries holds one chunk).
    """
    held = n_runs if held_runs is None else min(held_runs, n_runs)
    return WorkEstimate(n_steps=int(n_steps), n_runs=int(n_runs),
                        memory_bytes=float(n_steps) * held * BYTES_PER_SAMPLE,
                        seconds=float(n_steps) * n_runs * seconds_per_step)


def limits_from_env() -> tuple[float, float]:
    """``(max_memory_gib, max_seconds)`` from the environment or the defaults."""
    def read(name, default):
        raw = os.environ.get(name, "").strip()
        if not raw:
            return default
        try:
            value = float(raw)
        except ValueError:
            raise ParameterError(f"{name} = {raw!r} is not a number") from None
        if not (math.isfinite(value) and value > 0):
            raise ParameterError(f"{name} = {raw!r} is out of range; allowed (0, inf)")
        return value
    return (read("EMSEAT_MAX_MEMORY_GIB", DEFAULT_MAX_MEMORY_GIB),
            read("EMSEAT_MAX_SECONDS", DEFAULT_MAX_SECONDS))


def check_work(work: WorkEstimate, what: str, max_memory_gib: float | None = None,
               max_seconds: float | None = None) -> WorkEstimate:
    """Raise :class:`WorkLimitError` if ``work`` exceeds a limit, else return it.

    ``what`` names the cause for the message (``"t_end = 3000 s"``, ``"--batch 1e8"``);
    limits default to :func:`limits_from_env`.
    """
    env_mem, env_sec = limits_from_env()
    set_mem, set_sec = _LIMITS.get()
    mem = max_memory_gib if max_memory_gib is not None else set_mem or env_mem
    sec = max_seconds if max_seconds is not None else set_sec or env_sec
    need_gib = work.memory_bytes / 2 ** 30
    if need_gib > mem:
        raise WorkLimitError(f"{what} needs about {_about(need_gib, mem)} GiB of memory; the "
                             f"limit is {mem:g} GiB (raise it with --max-memory GiB)")
    if work.seconds > sec:
        raise WorkLimitError(f"{what} needs about {_about(work.seconds, sec)} s of compute; the "
                             f"limit is {sec:g} s (raise it with --max-seconds S)")
    return work


def _about(amount: float, limit: float) -> str:
    """An estimate above ``limit`` as a message gives it: whole units, or as many decimals
    as it takes to read above the limit; powers of ten when huge.

    Examples
    --------
    >>> _about(19073.4, 2), _about(2.3, 2), _about(0.0012, 0.001)
    ('19073', '2.3', '0.0012')
    """
    if amount >= 1e12:
        return f"{amount:.1e}"
    for digits in range(7):
        text = f"{amount:.{digits}f}"
        if float(text) > limit:
            return text
    return f"{amount:.6g}"


_LIMITS: contextvars.ContextVar = contextvars.ContextVar("emseat_work_limits",
                                                         default=(None, None))


@contextlib.contextmanager
def work_limits(max_memory_gib: float | None = None, max_seconds: float | None = None):
    """Within the block, :func:`check_work` uses these limits (None: the environment's).

    The command line's ``--max-memory`` and ``--max-seconds`` set them around a command,
    so that every check the command makes, however deep, sees them.

    Examples
    --------
    >>> with work_limits(max_memory_gib=1e5):
    ...     check_work(estimate_work(10**9, 8), what="t_end = 1e6 s", max_seconds=1e9).n_runs
    8
    """
    for name, value in (("--max-memory", max_memory_gib), ("--max-seconds", max_seconds)):
        if value is not None and not (math.isfinite(value) and value > 0):
            raise ParameterError(f"{name} {value!r} is out of range; allowed (0, inf)")
    token = _LIMITS.set((max_memory_gib, max_seconds))
    try:
        yield
    finally:
        _LIMITS.reset(token)


def run_cost_text(t_end: float, dt: float, n_runs: int) -> str:
    """How a limit message names a simulation: ``"t_end = 3000 s (8 runs of 3000000 steps)"``.

    Examples
    --------
    >>> run_cost_text(30.0, 1e-3, 8)
    't_end = 30 s (8 runs of 30000 steps)'
    """
    return f"t_end = {t_end:g} s ({n_runs} runs of {int(round(t_end / dt))} steps)"


def study_work(params, n_runs: int, engine: str = "c") -> WorkEstimate:
    """Check that ``n_runs`` full-trace runs of ``params`` (a
    :class:`~emseat_sym.params.Params`) fit the limits; the estimate.

    Cheap and free of heavy imports, so a command calls it before anything is derived
    or compiled. CasADi's virtual machine (``engine="casadi_vm"``) is taken as ten times
    slower than compiled C.

    Raises
    ------
    WorkLimitError
        One line naming ``t_end``, the estimate and the flag that raises the limit.
    """
    per_step = SECONDS_PER_STEP * (1 if engine == "c" else 10)
    return check_work(estimate_work(params.n_steps, n_runs, seconds_per_step=per_step),
                      what=run_cost_text(params.sim.t_end, params.sim.dt, n_runs))


def sweep_work(n_steps: int, n_runs: int, kept_runs: int, n_points: int,
               n_signals: int = 0, workers: int = 1) -> WorkEstimate:
    """Estimate memory and time of a sweep from its counts, before anything is built.

    Parameters
    ----------
    n_steps : int
        Steps per run.
    n_runs : int
        Runs simulated (the reference run of each scenario included).
    kept_runs : int
        Runs whose measures (and traces) are kept.
    n_points : int
        Grid points.
    n_signals : int
        Traces kept per run (0: measures only).
    workers : int
        Processes on this machine that each hold one run's samples at a time.

    Examples
    --------
    >>> w = sweep_work(30_000, n_runs=4480, kept_runs=4480, n_points=14, workers=2)
    >>> round(w.memory_bytes / 2**20), round(w.seconds)
    (23, 134)
    >>> round(sweep_work(30_000, 1600, 1600, 1, n_signals=5).memory_bytes / 2**30, 1)
    5.4
    """
    memory = (float(n_points) * POINT_BYTES + float(kept_runs) * RESULT_BYTES_PER_RUN
              + float(kept_runs) * n_signals * n_steps * 8 * TRACE_COPIES
              + float(workers) * n_steps * BYTES_PER_SAMPLE)
    return WorkEstimate(n_steps=int(n_steps), n_runs=int(n_runs), memory_bytes=memory,
                        seconds=float(n_steps) * n_runs * SWEEP_SECONDS_PER_STEP)


def usable_cores() -> int:
    """Cores this process may run on: its CPU affinity, or every core where that is
    unknown (not on Linux); at least 1."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):
        return max(1, os.cpu_count() or 1)


WORKER_SERVER_ENV_VAR = "EMSEAT_WORKER_SERVER"
"""Environment variable set (to ``1``) for a process that workers are forked from, and
only for it (:func:`emseat_sym.reporting.render.prepare_drawing`): the modules it imports
first may then prepare it for them."""


def worker_context():
    """The ``multiprocessing`` context for this package's worker processes.

    ``fork`` on Linux when this process runs a single thread: a forked worker starts at
    no cost, with every module (and whatever was built) of its parent. With other threads
    running a fork could copy a lock one of them holds, and elsewhere forking is not
    safe with every system library, so the workers are then fresh interpreters
    (``spawn``). Start workers with :func:`worker_init`.
    """
    import multiprocessing
    import sys
    import threading
    fork = (sys.platform.startswith("linux") and threading.active_count() == 1
            and "fork" in multiprocessing.get_all_start_methods())
    return multiprocessing.get_context("fork" if fork else "spawn")


def worker_init(parent: int | None = None) -> None:
    """Signals in a worker process: Ctrl-C is the parent's to handle (it stops the pool),
    termination ends the worker. A forked worker would otherwise keep the command's own
    handlers, and turn a termination into an exception it reports and survives.

    The worker also ends when its parent (pid ``parent``, default: the parent now) dies,
    even by SIGKILL, which gives the pool no chance to stop it: on Linux the kernel sends
    it SIGTERM (``PR_SET_PDEATHSIG``), elsewhere a watchdog thread notices the new parent.
    """
    import signal
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    parent = os.getppid() if parent is None else int(parent)
    if not _die_with_parent():
        import threading
        threading.Thread(target=_watch_parent, args=(parent,), daemon=True,
                         name="emseat-parent-watchdog").start()
    if os.getppid() != parent:   # it died before the request above took effect
        os._exit(1)


_PR_SET_PDEATHSIG = 1


def linux_prctl(option: int, value: int) -> bool:
    """Linux's ``prctl(option, value)`` on this process; whether it was granted (never
    elsewhere)."""
    import sys
    if not sys.platform.startswith("linux"):
        return False
    try:
        import ctypes
        libc = ctypes.CDLL(None, use_errno=True)
        return libc.prctl(int(option), int(value), 0, 0, 0) == 0
    except (OSError, AttributeError):
        return False


def _die_with_parent() -> bool:
    """Ask the kernel for SIGTERM when the parent dies; whether it was granted."""
    import signal
    return linux_prctl(_PR_SET_PDEATHSIG, signal.SIGTERM)


def _watch_parent(parent: int) -> None:
    import time
    while os.getppid() == parent:
        time.sleep(1.0)
    os._exit(1)


WAKE_SECONDS = 0.25
"""Longest a command's main thread sleeps in one wait on its worker threads or processes."""

_pending: list = []  # the interruption a signal handler raised, until it is handled
_deferring = [0]     # depth of interrupts_deferred() on the main thread


def interrupt_with(exc: BaseException):
    """Raise ``exc`` from a signal handler, and keep it until :func:`clear_pending`.

    A handler's exception can be swallowed where it happens to land: inside a CasADi
    call, a type conversion that calls back into Python treats any exception as "try
    the next overload" and drops it. Kept here, the interruption is raised again by
    :func:`raise_pending` at the next point that checks (between two builds, at every
    wake-up of :func:`result_of`). Inside :func:`interrupts_deferred` it is only kept.
    """
    _pending[:] = [exc]
    if not _deferring[0]:
        raise exc


@contextlib.contextmanager
def interrupts_deferred():
    """Hold a signal's interruption back until the block has finished.

    For a short step that creates something it must also remove (a staging folder): an
    exception raised between two of its lines would leave the thing behind. The
    interruption is kept (:func:`interrupt_with`) and raised when the outermost such
    block ends without an error of its own. Signal handlers run on the main thread only,
    so on any other thread the block changes nothing.
    """
    import threading
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    _deferring[0] += 1
    try:
        yield
    finally:
        _deferring[0] -= 1
    if not _deferring[0]:
        raise_pending()


def raise_pending() -> None:
    """Raise the interruption :func:`interrupt_with` kept, if any."""
    if _pending:
        raise _pending[0]


def clear_pending() -> None:
    """Forget a kept interruption (it has been handled)."""
    _pending.clear()


def result_of(future):
    """``future.result()``, waited for in short sleeps.

    The kernel may hand Ctrl-C or a termination to any thread of the process; one that
    lands on a worker thread only marks the signal for the main thread, which acts on it
    the next time it wakes. A main thread blocked in one long wait would never wake, so
    it waits :data:`WAKE_SECONDS` at a time, and raises a kept interruption
    (:func:`raise_pending`) at each wake-up.
    """
    from concurrent.futures import wait
    while not wait([future], timeout=WAKE_SECONDS).done:
        raise_pending()
    return future.result()
