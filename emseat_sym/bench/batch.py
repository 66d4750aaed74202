"""The bench's batch: many occupants over many roads through ``Function.map`` with threads.

Each run of the batch is folded into the handful of numbers a study of many runs keeps
(:data:`BATCH_OUTPUTS`, see :func:`summary_function`); the batch draws the occupant's
mass from :data:`BATCH_M_S_RANGE`, gives every run its own road seed and checks its
first run against the single-run C trace.

Examples
--------
>>> BATCH_OUTPUTS
('acc_rms', 'min_gap', 'i_upper_rms', 'i_lower_rms')
>>> thread_count() >= 1
True
"""

from __future__ import annotations

import math
import time
from types import MappingProxyType

import casadi
import numpy as np

from emseat_sym.backends.closed_loop import ClosedLoop, casadi_gaps
from emseat_sym.backends.loop_io import MAPACCUM_BASE
from emseat_sym.backends.loop_io import (PARAM_NAMES, STATE_NAMES, gap_values, initial_state,
                                         output_row, param_vector)
from emseat_sym.errors import ParameterError
from emseat_sym.paramspec import shown
from emseat_sym.params import Params
from emseat_sym.progress import finite_or_none
from emseat_sym.study.road import road_from_params
from emseat_sym.limits import usable_cores
from emseat_sym.toolchain.arraycall import ArrayCall
from emseat_sym.toolchain.build import build_function

__all__ = ["BATCH_OUTPUTS", "BATCH_RMS_SIGNALS", "BATCH_M_S_RANGE", "BATCH_CHUNK",
           "check_count", "thread_count", "summary_function", "run_batch"]

BATCH_RMS_SIGNALS = MappingProxyType({"acc_rms": "acc", "i_upper_rms": "i_upper",
                                      "i_lower_rms": "i_lower"})
"""The RMS statistics of a batch run and the output signal each is taken of."""

BATCH_OUTPUTS = ("acc_rms", "min_gap", "i_upper_rms", "i_lower_rms")
"""What each batch run returns: RMS seat acceleration (m/s²), the smallest magnet gap
over the run (m), and the RMS of each coil current (A)."""

BATCH_M_S_RANGE = (60.0, 120.0)
"""Occupant-and-seat masses of the batch are drawn uniformly from this range, kg."""

BATCH_CHUNK = 100
"""Runs per map call: bounds the batch's road buffer (runs × steps doubles, 24 MB for
100 runs of 30 000 steps) while each call still keeps every thread busy for ~0.1 s."""


def check_count(name: str, value) -> int:
    """``value`` as a positive int, or a :class:`ParameterError` naming ``name``.

    Examples
    --------
    >>> check_count("repeat", 3)
    3
    """
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise ParameterError(f"{name} = {shown(value)} is not an integer; allowed 1, 2, 3, ...")
    if value < 1:
        raise ParameterError(f"{name} = {value!r} is out of range; allowed 1, 2, 3, ...")
    return int(value)


def thread_count() -> int:
    """Cores this process may run on (the batch's thread count)."""
    return usable_cores()


def _param(p, name: str):
    return p[PARAM_NAMES.index(name)]


def summary_function(cl: ClosedLoop, n_steps: int) -> casadi.Function:
    """One run reduced to the numbers a study of many runs keeps.

    ``(zr[1×N], p[12]) -> stats[4]`` with ``stats`` as in :data:`BATCH_OUTPUTS`: the run
    starts at rest, has no seat disturbance, and its controller gets the plant's
    parameters (it knows the occupant's mass). The step is folded over the run with the
    sums of squares, the smallest gap and the parameters carried in the accumulated
    state, so nothing of length N is returned (1000 full traces of 10×30 000 outputs
    would be 2.4 GB; what remains is each thread's work memory, 23×N doubles). The gaps
    are the symbolic model's (:func:`emseat_sym.symbolic.model.gaps`, Eq. 10–11). A run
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
    n_steps = check_count("n_steps", n_steps)
    ns, n_sums = len(STATE_NAMES), len(BATCH_RMS_SIGNALS)
    # Accumulated state: the closed loop's, one sum of squares per RMS, the smallest
    # gap so far, the parameters.
    xa = casadi.SX.sym("xa", ns + n_sums + 1 + len(PARAM_NAMES))
    z_r = casadi.SX.sym("z_r")
    x, sums, gap, p = xa[:ns], xa[ns:ns + n_sums], xa[ns + n_sums], xa[ns + n_sums + 1:]
    x_next, y = cl.step(x, casadi.vertcat(z_r, 0), p, p)
    state = dict(zip(STATE_NAMES, casadi.vertsplit(x)))
    delta_u, delta_l = casadi_gaps(state["z_s"], state["z_c"], _param(p, "z0"),
                                   _param(p, "gap_total"))
    squares = [y[output_row(signal)] ** 2 for signal in BATCH_RMS_SIGNALS.values()]
    xa_next = casadi.vertcat(x_next, sums + casadi.vertcat(*squares),
                             casadi.fmin(gap, casadi.fmin(delta_u, delta_l)), p)
    stats_step = casadi.Function(f"{cl.name}_stats_step", [xa, z_r], [xa_next],
                                 ["xa", "z_r"], ["xa_next"], {"cse": True})
    fold = stats_step.mapaccum(f"{cl.name}_stats_run", n_steps, [0], [0],
                               {"base": MAPACCUM_BASE})
    ZR = casadi.MX.sym("zr", 1, n_steps)
    P = casadi.MX.sym("p", len(PARAM_NAMES))
    start = casadi.vertcat(casadi.DM(initial_state()), casadi.DM.zeros(n_sums), casadi.inf, P)
    last = fold(start, ZR)[:, -1]
    rms = casadi.sqrt(last[ns:ns + n_sums] / n_steps)
    named = dict(zip(BATCH_RMS_SIGNALS, casadi.vertsplit(rms)))
    named["min_gap"] = last[ns + n_sums]
    stats = casadi.vertcat(*(named[k] for k in BATCH_OUTPUTS))
    return casadi.Function(f"{cl.name}_summary", [ZR, P], [stats], ["zr", "p"], ["stats"])


def _road(params: Params, seed: int) -> np.ndarray:
    return road_from_params(params.with_overrides({"seed": int(seed)})).zr


def _trace_summary(Y: np.ndarray, p: np.ndarray) -> dict:
    """:data:`BATCH_OUTPUTS` of one full 10×N trace, the way the fold computes them."""
    out = {k: math.sqrt(np.mean(Y[output_row(s)] ** 2)) for k, s in BATCH_RMS_SIGNALS.items()}
    up, lo = gap_values(Y[output_row("z_s")], Y[output_row("z_c")], _param(p, "z0"),
                        _param(p, "gap_total"))
    out["min_gap"] = float(np.min(np.minimum(up, lo)))
    return out


def run_batch(params: Params, cl: ClosedLoop, single: ArrayCall, runs: int) -> dict:
    """``runs`` occupants (m_s uniform in :data:`BATCH_M_S_RANGE`) on roads seed, seed+1, ...

    Parameters
    ----------
    params : Params
        Scenario (step, run length, road, the seed of masses and roads).
    cl : ClosedLoop
        The law's closed loop.
    single : ArrayCall
        The compiled single run ``cl.run(N)``, which checks the batch's first run.
    runs : int
        Runs in the batch (>= 1).

    Returns
    -------
    dict
        The ``batch`` part of the bench result: ``runs``, ``seconds``, ``runs_per_s``,
        ``threads``, ``check_max_dev`` (largest deviation of run 0's statistics from
        its full trace's), the spread of ``acc_rms`` and the smallest gap.
    """
    runs = check_count("batch", runs)
    n = params.n_steps
    threads = thread_count()
    built = build_function(summary_function(cl, n))
    p0 = param_vector(params)
    m_s = PARAM_NAMES.index("m_s")
    masses = np.random.default_rng(params.road.seed).uniform(*BATCH_M_S_RANGE, runs)
    seeds = params.road.seed + np.arange(runs)
    stats = np.empty((len(BATCH_OUTPUTS), runs))
    calls: dict[int, ArrayCall] = {}
    seconds = road_seconds = cpu_seconds = 0.0
    for start in range(0, runs, BATCH_CHUNK):
        size = min(BATCH_CHUNK, runs - start)
        if size not in calls:
            calls[size] = ArrayCall(built.function.map(size, "thread", threads))
        call = calls[size]
        zr_in, p_in = call.inputs
        t0 = time.perf_counter()
        for j in range(size):
            k = start + j
            zr_in[0, j * n:(j + 1) * n] = _road(params, seeds[k])
            p_in[:, j] = p0
            p_in[m_s, j] = masses[k]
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
    p_first[m_s] = masses[0]
    _, Y = single(initial_state(), np.vstack([_road(params, seeds[0]), np.zeros(n)]),
                  p_first, p_first)
    expect = _trace_summary(Y, p_first)
    named = dict(zip(BATCH_OUTPUTS, stats))
    acc_rms, min_gaps = named["acc_rms"], named["min_gap"]
    finite = np.isfinite(acc_rms)
    return {
        "runs": runs,
        "seconds": seconds,
        "runs_per_s": runs / seconds if seconds > 0 else None,
        "threads": threads,
        # CPU time of this process over the timed calls: about threads × seconds when
        # every thread had a core to itself, less when other work shared them.
        "cpu_seconds": cpu_seconds,
        "chunk": min(BATCH_CHUNK, runs),
        "returns": list(BATCH_OUTPUTS),
        "road_seeds": [int(seeds[0]), int(seeds[-1])],
        "m_s_range_kg": list(BATCH_M_S_RANGE),
        "controller_knows_mass": True,
        "road_seconds": road_seconds,
        "check_max_dev": float(max(abs(named[k][0] - expect[k]) for k in BATCH_OUTPUTS)),
        "acc_rms_m_s2": ({"min": float(acc_rms[finite].min()),
                          "median": float(np.median(acc_rms[finite])),
                          "max": float(acc_rms[finite].max())} if finite.any() else None),
        "min_gap_m": (finite_or_none(np.nanmin(min_gaps)) if np.isfinite(min_gaps).any()
                      else None),
        "contacts": int(np.sum(~finite | (min_gaps <= params.magnet.delta_min))),
    }
