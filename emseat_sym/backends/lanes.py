"""Stage 5 — lanes: one generated step that advances several independent runs at once.

A single closed-loop run is latency-bound: every step is a chain of four dependent RK4
stages with divisions and square roots on it, so a core spends most of a step waiting for
results. :func:`lane_step` puts ``width`` independent copies of the step of
:mod:`emseat_sym.backends.closed_loop` (the *lanes*) into one SX graph, each lane with its
own state, road, seat disturbance, plant vector ``p`` and controller vector ``pc``. The C
compiler and the processor can then overlap the lanes' chains; the arithmetic of every
lane is the single-run step's, operation for operation, so each lane reproduces the
single-run engine.

Values of the lanes are interleaved in memory (element-major): element ``e`` of lane
``l`` sits at index ``e * width + l``, so equal operations of neighbouring lanes read and
write neighbouring doubles, the layout the compiler's vectoriser looks for.

A run keeps no trace: :func:`lane_run` folds the step over the run with the sums of
squares of the seat acceleration and both coil currents and the smallest magnet gap
carried in the state, and returns per lane the numbers of :data:`SUMMARY_NAMES`. The fold
is two-level: a block of ``block`` unrolled steps returns only its last state, and the
blocks are folded with ``mapaccum``, so the memory a run touches does not grow with its
length. :func:`lane_trace_run` is the variant with the full per-sample outputs, for checks
on short runs. A loop that carries its own measures (built with a
:mod:`~emseat_sym.backends.measure_layer`) runs as the ``final`` kind: each lane returns
its whole state after the run, the layer's accumulators included.

:class:`LaneEngine` compiles these once and runs any number of scenarios through them,
``threads`` lane-blocks at a time (``Function.map`` with threads).
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import casadi
import numpy as np

from emseat_sym.backends.lane_codegen import LANE_CFLAGS, build_lane_run, run_c_source
from emseat_sym.backends.loop_io import MAPACCUM_BASE, N_PARAM, N_STATE
from emseat_sym.backends.loop_io import OUTPUT_NAMES, PARAM_NAMES, initial_state, output_row
from emseat_sym.errors import ParameterError
from emseat_sym.limits import usable_cores
from emseat_sym.toolchain.arraycall import ArrayCall
from emseat_sym.toolchain.build import build_function
from emseat_sym.toolchain.recipes import find_object, keep_object

if TYPE_CHECKING:  # building a loop loads SymPy; running a compiled one does not
    from emseat_sym.backends.closed_loop import ClosedLoop

__all__ = [
    "check_count",
    "as_runs",
    "SUMMARY_NAMES",
    "DEFAULT_WIDTH",
    "DEFAULT_BLOCK",
    "lane_step",
    "lane_trace_step",
    "lane_final_step",
    "lane_run",
    "lane_trace_run",
    "LANE_ENGINES",
    "build_lanes",
    "LaneEngine",
    "LaneRoads",
    "lanes_batch",
]

SUMMARY_NAMES = ("acc_rms", "min_gap", "i_upper_rms", "i_lower_rms")
"""What a lane run returns per scenario: RMS seat acceleration (m/s²), smallest magnet
gap over the run (m), RMS of the upper and of the lower coil current (A). The samples
are those of the single run's trace (t_k = k dt, k = 0 … N−1); a run that diverges gives
NaN."""

DEFAULT_WIDTH = 4
"""Lanes per generated step, chosen with :func:`emseat_sym.bench.lanes_bench.lanes_bench`
on the 2-core development machine: with the lane C engine four lanes fill one AVX2
register per operation (the object also carries SSE2 and AVX-512 builds) and gave the
most runs per CPU second; eight lanes ran slower (more values than registers)."""

DEFAULT_BLOCK = MAPACCUM_BASE
"""Steps unrolled in one block of :func:`lane_run`."""

_ACC, _IU, _IL = (output_row(n) for n in ("acc", "i_upper", "i_lower"))
_ZS, _ZC = output_row("z_s"), output_row("z_c")
_Z0 = PARAM_NAMES.index("z0")
_GAP = PARAM_NAMES.index("gap_total")
_N_ACC = 4  # sums of acc², i_upper², i_lower², and the smallest gap
N_SUMMARY_STATE = N_STATE + _N_ACC
"""Per-lane state of the summary fold: the closed-loop state, three sums, the min gap."""


def check_count(name: str, value, low: int = 1) -> int:
    """``value`` as an int of at least ``low``; a ParameterError for a bool, a non-integer
    or a smaller value."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise ParameterError(f"{name} = {value!r} is not an integer; allowed {low}, "
                             f"{low + 1}, ...")
    if value < low:
        raise ParameterError(f"{name} = {value!r} is out of range; allowed {low}, "
                             f"{low + 1}, ...")
    return int(value)


def _lane_parts(v: casadi.SX, n: int, width: int) -> list[casadi.SX]:
    """Per lane, the n-vector of lane ``l`` out of an element-major vector of n·width."""
    return [casadi.vertcat(*[v[e * width + l] for e in range(n)]) for l in range(width)]


def _interleave(per_lane: Sequence[casadi.SX], n: int) -> casadi.SX:
    """The element-major vector of per-lane n-vectors (inverse of :func:`_lane_parts`)."""
    return casadi.vertcat(*[per_lane[l][e] for e in range(n) for l in range(len(per_lane))])


def _lane_inputs(width: int, n_state: int, n_control: int = N_PARAM):
    x = casadi.SX.sym("x", n_state * width)
    w = casadi.SX.sym("w", 2 * width)
    p = casadi.SX.sym("p", N_PARAM * width)
    pc = casadi.SX.sym("pc", n_control * width)
    return x, w, p, pc


def _seat_state_only(cl: ClosedLoop, what: str) -> None:
    """Refuse a loop whose state is more than the seat's and ξ, or whose controller reads
    more than the 12 plant values (gains as inputs), for the summary and trace lanes
    (their layout is the seat's); :func:`lane_final_step` takes any loop."""
    n = cl.step.size1_in(0)
    if n != N_STATE:
        raise ParameterError(
            f"the {what} lanes carry the loop state of {N_STATE} entries; {cl.name!r} has "
            f"{n} (a law with states of its own); run it in final lanes "
            f"(build_lanes(..., final=True), as a sweep does)")
    if cl.step.size1_in(3) != N_PARAM:
        raise ParameterError(f"the {what} lanes read a controller vector of {N_PARAM} "
                             f"entries; {cl.name!r} reads {cl.step.size1_in(3)} (gains as "
                             "inputs): run it in final lanes (final=True)")


def lane_trace_step(cl: ClosedLoop, width: int) -> casadi.Function:
    """``width`` copies of ``cl.step`` in one function, lanes interleaved.

    ``(x[7W], w[2W], p[12W], pc[12W]) -> (x_next[7W], y[10W])`` with element ``e`` of
    lane ``l`` at ``e * W + l``; ``w`` holds the roads (rows 0 … W−1) then the seat
    disturbances (rows W … 2W−1). Lane ``l`` computes exactly what ``cl.step`` computes
    on its slice.
    """
    width = check_count("width", width)
    _seat_state_only(cl, "trace")
    x, w, p, pc = _lane_inputs(width, N_STATE)
    xs, ps, pcs = (_lane_parts(v, n, width) for v, n in ((x, N_STATE), (p, N_PARAM),
                                                         (pc, N_PARAM)))
    nxt, ys = [], []
    for l in range(width):
        xn, y = cl.step(xs[l], casadi.vertcat(w[l], w[width + l]), ps[l], pcs[l])
        nxt.append(xn)
        ys.append(y)
    return casadi.Function(f"{cl.name}_lanes{width}_trace_step", [x, w, p, pc],
                           [_interleave(nxt, N_STATE), _interleave(ys, len(OUTPUT_NAMES))],
                           ["x", "w", "p", "pc"], ["x_next", "y"], {"cse": True})


def lane_step(cl: ClosedLoop, width: int) -> casadi.Function:
    """One step of ``width`` lanes with the run's summaries carried in the state.

    ``(s[11W], w[2W], p[12W], pc[12W]) -> s_next[11W]``, interleaved as in
    :func:`lane_trace_step`. Per lane, ``s`` is the closed-loop state (:data:`STATE_NAMES`),
    the sums of acc², i_upper² and i_lower² over the samples so far, and the smallest gap
    min(δ_u, δ_d) seen so far (Eq. 10–11, evaluated at the sampled state as the trace
    would be).
    """
    from emseat_sym.backends.closed_loop import casadi_gaps  # SymPy's gaps, Eq. 10-11
    width = check_count("width", width)
    _seat_state_only(cl, "summary")
    s, w, p, pc = _lane_inputs(width, N_SUMMARY_STATE)
    ss, ps, pcs = (_lane_parts(v, n, width) for v, n in ((s, N_SUMMARY_STATE),
                                                         (p, N_PARAM), (pc, N_PARAM)))
    nxt = []
    for l in range(width):
        x, sums, gap = ss[l][:N_STATE], ss[l][N_STATE:N_STATE + 3], ss[l][N_STATE + 3]
        x_next, y = cl.step(x, casadi.vertcat(w[l], w[width + l]), ps[l], pcs[l])
        delta_u, delta_l = casadi_gaps(x[_ZS], x[_ZC], ps[l][_Z0], ps[l][_GAP])
        nxt.append(casadi.vertcat(
            x_next, sums + casadi.vertcat(y[_ACC] ** 2, y[_IU] ** 2, y[_IL] ** 2),
            casadi.fmin(gap, casadi.fmin(delta_u, delta_l))))
    return casadi.Function(f"{cl.name}_lanes{width}_step", [s, w, p, pc],
                           [_interleave(nxt, N_SUMMARY_STATE)],
                           ["s", "w", "p", "pc"], ["s_next"], {"cse": True})


def lane_final_step(cl: ClosedLoop, width: int) -> casadi.Function:
    """``width`` copies of ``cl.step``'s next state: ``(s[SW], w[2W], p[12W], pc[CW]) ->
    s_next[SW]``, S the size of the loop's state (its measures included) and C that of
    its controller vector (12, more with gains as inputs,
    :func:`~emseat_sym.backends.closed_loop.closed_loop`), interleaved as in
    :func:`lane_trace_step`."""
    width = check_count("width", width)
    n, n_pc = cl.step.size1_in(0), cl.step.size1_in(3)
    s, w, p, pc = _lane_inputs(width, n, n_pc)
    ss, ps, pcs = (_lane_parts(v, k, width) for v, k in ((s, n), (p, N_PARAM),
                                                         (pc, n_pc)))
    nxt = [cl.step(ss[l], casadi.vertcat(w[l], w[width + l]), ps[l], pcs[l])[0]
           for l in range(width)]
    return casadi.Function(f"{cl.name}_lanes{width}_final_step", [s, w, p, pc],
                           [_interleave(nxt, n)], ["s", "w", "p", "pc"], ["s_next"],
                           {"cse": True})


def _block(step: casadi.Function, width: int, steps: int, name: str) -> casadi.Function:
    """``steps`` calls of ``step`` in a row, returning only the last state."""
    s0 = casadi.MX.sym("s0", step.size1_in(0))
    s = s0
    wb = casadi.MX.sym("w", 2 * width, steps)
    p = casadi.MX.sym("p", N_PARAM * width)
    pc = casadi.MX.sym("pc", N_PARAM * width)
    for col in casadi.horzsplit(wb):
        s = step(s, col, p, pc)
    return casadi.Function(name, [s0, wb, p, pc], [s], ["s", "w", "p", "pc"], ["s_next"])


def lane_run(cl: ClosedLoop, width: int, n_steps: int,
             block: int = DEFAULT_BLOCK) -> casadi.Function:
    """A whole run of ``width`` lanes reduced to their summaries.

    ``(x0[7×W], w[2W×N], p[12×W], pc[12×W]) -> stats[4×W]``: column ``l`` of ``x0``,
    ``p``, ``pc`` and ``stats`` belongs to lane ``l``; row ``l`` of ``w`` is lane ``l``'s
    road height z_r (m) and row ``W + l`` its seat disturbance d (N), one column per
    step; ``stats`` rows are :data:`SUMMARY_NAMES`.

    Parameters
    ----------
    cl : ClosedLoop
    width : int
        Lanes (>= 1).
    n_steps : int
        Steps per run N (>= 1).
    block : int
        Steps unrolled per block (>= 1); the blocks are folded with ``mapaccum``.
    """
    width = check_count("width", width)
    n_steps = check_count("n_steps", n_steps)
    block = min(check_count("block", block), n_steps)
    step = lane_step(cl, width)
    name = f"{cl.name}_lanes{width}"
    x0 = casadi.MX.sym("x0", N_STATE, width)
    w = casadi.MX.sym("w", 2 * width, n_steps)
    p = casadi.MX.sym("p", N_PARAM, width)
    pc = casadi.MX.sym("pc", N_PARAM, width)
    # Column-major 12×W is lane-major; the step wants element-major: transpose.
    p_i, pc_i = casadi.vec(p.T), casadi.vec(pc.T)
    start = casadi.vertcat(casadi.vec(x0.T), casadi.DM.zeros(3 * width),
                           casadi.DM.inf(width))
    n_blocks, rest = divmod(n_steps, block)
    s = start
    if n_blocks:
        fold = _block(step, width, block, f"{name}_block").mapaccum(
            f"{name}_fold", n_blocks, [0], [0])
        s_all = fold(s, w[:, :n_blocks * block], casadi.repmat(p_i, 1, n_blocks),
                     casadi.repmat(pc_i, 1, n_blocks))
        s = s_all[:, -1]
    if rest:
        s = _block(step, width, rest, f"{name}_rest")(s, w[:, n_blocks * block:], p_i, pc_i)
    per = casadi.reshape(s, width, N_SUMMARY_STATE).T  # rows: state elements; cols: lanes
    sums = per[N_STATE:N_STATE + 3, :]
    rms = casadi.sqrt(sums / n_steps)
    stats = casadi.vertcat(rms[0, :], per[N_STATE + 3, :], rms[1, :], rms[2, :])
    return casadi.Function(f"{name}_run_{n_steps}", [x0, w, p, pc], [stats],
                           ["x0", "w", "p", "pc"], ["stats"])


def lane_trace_run(cl: ClosedLoop, width: int, n_steps: int) -> casadi.Function:
    """The lanes' full traces: ``(x0[7×W], w[2W×N], p[12×W], pc[12×W]) -> Y[10W×N]``.

    Row ``e * W + l`` of ``Y`` is output ``e`` (:data:`OUTPUT_NAMES`) of lane ``l``. For
    checks on short runs; a sweep wants :func:`lane_run`.
    """
    width = check_count("width", width)
    n_steps = check_count("n_steps", n_steps)
    step = lane_trace_step(cl, width)
    fold = step.mapaccum(f"{cl.name}_lanes{width}_trace_fold", n_steps, [0], [0],
                         {"base": MAPACCUM_BASE})
    x0 = casadi.MX.sym("x0", N_STATE, width)
    w = casadi.MX.sym("w", 2 * width, n_steps)
    p = casadi.MX.sym("p", N_PARAM, width)
    pc = casadi.MX.sym("pc", N_PARAM, width)
    _, Y = fold(casadi.vec(x0.T), w, casadi.repmat(casadi.vec(p.T), 1, n_steps),
                casadi.repmat(casadi.vec(pc.T), 1, n_steps))
    return casadi.Function(f"{cl.name}_lanes{width}_trace_{n_steps}", [x0, w, p, pc], [Y],
                           ["x0", "w", "p", "pc"], ["Y"])


LANE_ENGINES = ("lane_c", "casadi")
"""How a lane run is compiled: ``lane_c`` writes the one-lane step as a loop over the
lanes that the C compiler vectorises (:mod:`emseat_sym.backends.lane_codegen`, the
default); ``casadi`` is CasADi's C of :func:`lane_run` (W scalar copies of the step)."""


def build_lanes(cl: ClosedLoop, width: int, n_steps: int, *, trace: bool = False,
                engine: str = "lane_c", flags: Sequence[str] | None = None,
                cache_dir: str | os.PathLike | None = None, final: bool = False,
                parts=None):
    """Compile (or reuse from the cache) the lane run of ``cl``.

    Both engines give the function of :func:`lane_run` (``trace=False``) or of
    :func:`lane_trace_run` (``trace=True``), with the same inputs and outputs. With
    ``final`` (lane C only) the run returns each lane's whole state after the last
    step: ``(s0[S×W], w[2W×N], p[12×W], pc[12×W]) -> sN[S×W]``; with ``parts`` (what
    determines the loop, :class:`~emseat_sym.toolchain.recipes.Recipe`) an object built
    before from the same parts is loaded without building the loop, and ``cl`` may be a
    callable that builds it when it is needed.

    Returns
    -------
    emseat_sym.toolchain.build.BuiltFunction
    """
    width = check_count("width", width)
    n_steps = check_count("n_steps", n_steps)
    if final:
        if engine != "lane_c" or trace:
            raise ParameterError("final lane runs are built by the lane_c engine, "
                                 "without trace")
        used = LANE_CFLAGS if flags is None else tuple(flags)
        key = None if parts is None else {**parts, "lane_run": "final", "width": width,
                                          "n_steps": n_steps}
        found = None if key is None else find_object(key, used, cache_dir=cache_dir)
        if found is not None:
            return found
        cl = cl() if callable(cl) else cl
        name = f"{cl.name}_lanec{width}_final_{n_steps}"
        n = cl.step.size1_in(0)
        source = run_c_source(lane_final_step(cl, 1), name, width, n_steps, "final", n,
                              N_PARAM, 0, n_control=cl.step.size1_in(3))
        built = build_lane_run(source, name, flags=flags, cache_dir=cache_dir)
        if key is not None:
            keep_object(key, used, built, cache_dir=cache_dir)
        return built
    if engine == "casadi":
        fn = (lane_trace_run(cl, width, n_steps) if trace
              else lane_run(cl, width, n_steps))
        return build_function(fn, cache_dir=cache_dir, flags=flags)
    if engine != "lane_c":
        raise ParameterError(f"engine = {engine!r} is not allowed; choose one of "
                             f"{', '.join(LANE_ENGINES)}")
    kind = "trace" if trace else "summary"
    name = f"{cl.name}_lanec{width}_{kind}_{n_steps}"
    one = lane_trace_step(cl, 1) if trace else lane_step(cl, 1)
    source = run_c_source(one, name, width, n_steps, kind, N_STATE, N_PARAM,
                          len(OUTPUT_NAMES), summary_rows=(N_STATE, N_STATE + 1, N_STATE + 2),
                          gap_row=N_STATE + 3)
    return build_lane_run(source, name, flags=flags, cache_dir=cache_dir)


def as_runs(name: str, value, rows: int, runs: int | None) -> np.ndarray:
    """``value`` as a (runs, rows) float array; a single row is repeated over the runs."""
    a = np.asarray(value, dtype=float)
    if a.ndim == 1 and a.size == rows and runs is not None:
        return np.broadcast_to(a, (runs, rows))
    if a.ndim != 2 or a.shape[1] != rows or (runs is not None and a.shape[0] != runs):
        want = f"({runs if runs is not None else 'runs'}, {rows})"
        raise ParameterError(f"{name} has shape {a.shape}; allowed {want}"
                             + (f" or ({rows},)" if runs is not None else ""))
    return a


@dataclass
class LaneEngine:
    """Compiled lane runs of one closed loop for scenarios of ``n_steps`` steps.

    Parameters
    ----------
    cl : ClosedLoop
        The closed loop (law and step) every scenario runs (with ``parts``, a callable
        that builds it when no object is found).
    n_steps : int
        Steps per scenario.
    width : int
        Lanes per generated step (:data:`DEFAULT_WIDTH`).
    threads : int, optional
        Lane-blocks evaluated in parallel (``Function.map`` with threads); default the
        cores this process may use.
    blocks_per_call : int, optional
        Lane-blocks per compiled call: bounds the road buffer (``width × blocks × N``
        doubles per input row); default ``8 × threads``.
    flags : sequence of str, optional
        Compiler flags (the engine's defaults if omitted).
    cache_dir : path, optional
        Compile cache (the toolchain's default if omitted).
    engine : str
        One of :data:`LANE_ENGINES`.
    final : bool
        Return each scenario's whole state after the run (:func:`build_lanes` with
        ``final``) instead of :data:`SUMMARY_NAMES`.
    parts : mapping, optional
        What determines a ``final`` loop, to load its object without building it
        (:func:`build_lanes`); ``cl`` may then be a callable that builds the loop.

    Notes
    -----
    Calls are not thread-safe (one set of buffers); the work itself runs on
    ``threads`` threads.
    """

    cl: ClosedLoop
    n_steps: int
    width: int = DEFAULT_WIDTH
    threads: int | None = None
    blocks_per_call: int | None = None
    flags: Sequence[str] | None = None
    cache_dir: str | os.PathLike | None = None
    engine: str = "lane_c"
    final: bool = False
    parts: dict | None = None
    _calls: dict = field(default_factory=dict, init=False, repr=False)

    def __post_init__(self):
        self.n_steps = check_count("n_steps", self.n_steps)
        self.width = check_count("width", self.width)
        self.threads = (usable_cores() if self.threads is None
                        else check_count("threads", self.threads))
        self.blocks_per_call = (8 * self.threads if self.blocks_per_call is None
                                else check_count("blocks_per_call", self.blocks_per_call))
        self.built = build_lanes(self.cl, self.width, self.n_steps, engine=self.engine,
                                 flags=self.flags, cache_dir=self.cache_dir,
                                 final=self.final, parts=self.parts)
        self.n_state = self.built.function.size1_in(0) if self.final else N_STATE
        self.n_control = self.built.function.size1_in(3)

    def compiled_call(self, blocks: int):
        """The :class:`~emseat_sym.toolchain.arraycall.ArrayCall` of ``blocks`` lane-blocks
        (built once per count): inputs ``x0[7×W·b], w[2W×N·b], p, pc[12×W·b]``."""
        if blocks not in self._calls:
            fn = self.built.function
            mapped = fn if blocks == 1 else fn.map(blocks, "thread", min(self.threads, blocks))
            self._calls[blocks] = ArrayCall(mapped)
        return self._calls[blocks]

    def roads(self, zr, d=None) -> "LaneRoads":
        """The roads and disturbances of ``R`` scenarios laid out as this engine's calls
        read them, to hand to :meth:`run` of this engine or of any other with the same
        width, length and blocks per call (the laws of one sweep chunk): each run then
        copies them in as they are, instead of interleaving them again.

        Parameters
        ----------
        zr : array_like, (R, N)
        d : array_like, (R, N), optional
        """
        n, W = self.n_steps, self.width
        zr = np.asarray(zr, dtype=float)
        runs = zr.shape[0] if zr.ndim == 2 else 0
        zr = as_runs("zr", zr, n, runs)
        d = None if d is None else as_runs("d", d, n, runs)
        calls = []
        for b0, blocks, idx, _ in self._calls_of(runs, None):
            w = np.empty((2 * W, blocks * n), order="F")
            _fill_roads(w, zr, d, idx, W, n)
            calls.append(w)
        return LaneRoads(runs, W, n, self.blocks_per_call, tuple(calls))

    def _calls_of(self, runs: int, roads: "LaneRoads | None"):
        """Per compiled call of a run of ``runs`` scenarios: its first lane-block, its
        number of blocks, the scenario of each lane (the last block padded with the last
        scenario) and the call's roads from ``roads`` (None: fill them in)."""
        W = self.width
        n_blocks_total = -(-runs // W)
        for i, b0 in enumerate(range(0, n_blocks_total, self.blocks_per_call)):
            blocks = min(self.blocks_per_call, n_blocks_total - b0)
            idx = np.minimum(np.arange(b0 * W, (b0 + blocks) * W), runs - 1)
            yield b0, blocks, idx, None if roads is None else roads.calls[i]

    def run(self, p, zr, d=None, pc=None, x0=None) -> dict[str, np.ndarray]:
        """Summaries of ``R`` scenarios.

        Parameters
        ----------
        p : array_like, (R, 12)
            Plant parameter vectors (:data:`PARAM_NAMES` layout), one row per scenario.
        zr : array_like, (R, N) or (N,), or LaneRoads
            Road height per step, m; one row is shared by every scenario. Or the roads
            and disturbances :meth:`roads` laid out (``d`` is then not given).
        d : array_like, (R, N) or (N,), optional
            Seat disturbance per step, N; zero if omitted.
        pc : array_like, (R, C) or (C,), optional
            Controller vectors (C = 12: :data:`PARAM_NAMES`, then the law's gains where
            the loop takes them as inputs, :attr:`n_control` in all); ``p`` (the
            controller knows the plant) if omitted and C = 12.
        x0 : array_like, (R, S) or (S,), optional
            Initial states (S = 7, or the whole state of a ``final`` engine); rest at
            equilibrium if omitted (required for a ``final`` engine whose state holds
            more than the loop's).

        Returns
        -------
        dict of str to numpy.ndarray
            Per name of :data:`SUMMARY_NAMES`, an array of R values in scenario order;
            for a ``final`` engine ``{"state": (S, R) array}``.
        """
        n, W = self.n_steps, self.width
        p = as_runs("p", p, N_PARAM, None)
        runs = p.shape[0]
        if runs < 1:
            raise ParameterError("p has no rows; allowed one row per scenario, at least one")
        roads = zr if isinstance(zr, LaneRoads) else None
        if roads is not None:
            if d is not None:
                raise ParameterError("d is laid out with the roads; give it to roads(), "
                                     "not to run()")
            roads.check(self, runs)
        else:
            zr = as_runs("zr", zr, n, runs)
            d = None if d is None else as_runs("d", d, n, runs)
        if pc is None and self.n_control != N_PARAM:
            raise ParameterError(f"pc is needed: the loop's controller reads "
                                 f"{self.n_control} entries, not the {N_PARAM} of p")
        pc = p if pc is None else as_runs("pc", pc, self.n_control, runs)
        if x0 is None and self.n_state != N_STATE:
            raise ParameterError(f"x0 is needed: the loop's state has {self.n_state} "
                                 f"entries, not the {N_STATE} of its rest state")
        x0 = as_runs("x0", initial_state() if x0 is None else x0, self.n_state, runs)
        out = np.empty((self.n_state if self.final else len(SUMMARY_NAMES), runs))
        for b0, blocks, idx, w in self._calls_of(runs, roads):
            call = self.compiled_call(blocks)
            x_in, w_in, p_in, pc_in = call.inputs
            r0, lanes = b0 * W, blocks * W
            x_in[...] = x0[idx].T
            p_in[...] = p[idx].T
            pc_in[...] = pc[idx].T
            if w is None:
                _fill_roads(w_in, zr, d, idx, W, n)
            else:
                w_in[...] = w
            call.evaluate()
            real = min(lanes, runs - r0)
            out[:, r0:r0 + real] = call.outputs[0][:, :real]
        return {"state": out} if self.final else dict(zip(SUMMARY_NAMES, out))


def _fill_roads(w: np.ndarray, zr: np.ndarray, d, idx: np.ndarray, W: int, n: int) -> None:
    """Write the roads ``zr`` and disturbances ``d`` (zero if None) of the lanes' scenarios
    ``idx`` into a call's input ``w`` (2W × blocks·N): block ``j``'s steps are columns
    j·N … j·N+N−1, its roads rows 0 … W−1, its disturbances rows W … 2W−1."""
    for j in range(idx.size // W):
        sel = idx[j * W:(j + 1) * W]
        cols = slice(j * n, (j + 1) * n)
        w[:W, cols] = zr[sel]
        if d is None:
            w[W:, cols] = 0.0
        else:
            w[W:, cols] = d[sel]


@dataclass(frozen=True)
class LaneRoads:
    """Roads and disturbances of ``runs`` scenarios as the calls of a
    :class:`LaneEngine` read them (:meth:`LaneEngine.roads`): one ``2W × blocks·N``
    array per call."""

    runs: int
    width: int
    n_steps: int
    blocks_per_call: int
    calls: tuple

    def check(self, engine: LaneEngine, runs: int) -> None:
        """Refuse an engine or a number of scenarios these roads were not laid out for."""
        mine = (self.runs, self.width, self.n_steps, self.blocks_per_call)
        theirs = (runs, engine.width, engine.n_steps, engine.blocks_per_call)
        if mine != theirs:
            raise ParameterError(
                f"roads laid out for (runs, width, n_steps, blocks_per_call) = {mine}; "
                f"this run has {theirs}: lay them out with this engine's roads()")


def lanes_batch(cl: ClosedLoop, p, zr, d=None, pc=None, *, width: int = DEFAULT_WIDTH,
                threads: int | None = None) -> dict[str, np.ndarray]:
    """Summaries of many scenarios of one closed loop, run ``width`` lanes at a time.

    A one-shot :class:`LaneEngine` (compiled objects are cached on disk, so a second
    call with the same loop and length only regenerates the source); keep an engine for
    repeated sweeps. Arguments as in :meth:`LaneEngine.run`; N is ``zr``'s length.

    Examples
    --------
    >>> from emseat_sym.backends.closed_loop import closed_loop
    >>> from emseat_sym.backends.loop_io import param_vector
    >>> from emseat_sym.symbolic.laws import passive_law
    >>> from emseat_sym.params import Params
    >>> cl = closed_loop(passive_law("passive"), 1e-3)
    >>> s = lanes_batch(cl, [param_vector(Params())] * 3, np.zeros(50), width=2)  # doctest: +SKIP
    >>> s["acc_rms"]                                                             # doctest: +SKIP
    array([0., 0., 0.])
    """
    zr_a = np.asarray(zr, dtype=float)
    n = zr_a.shape[-1]
    return LaneEngine(cl, n, width=width, threads=threads).run(p, zr_a, d, pc)
