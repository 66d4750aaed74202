"""The final states of a few scenarios from a loop's step folded into one compiled run.

A final :class:`~emseat_sym.backends.lanes.LaneEngine` pays for its speed with its
compile: the lane C of a measured loop (four runs per instruction, cloned for three
instruction sets) takes gcc 4–10 s. :class:`RunEngine` has the final lane engine's
interface (:meth:`roads`, :meth:`run`, :attr:`n_state`, :attr:`n_control`) and runs the
scenarios one after another on :func:`final_run`: the step, its state only, folded over
the run in blocks of ``base`` steps, each block a function that calls the one below
``base`` times and hands on nothing but the state (a measured loop's whole run would
carry its 130-odd states for every one of 30,000 steps out of every block). Its C is the
step's and a few small loops, compiled in a few tenths of a second. Every lane computes
the step's operations in the same order, so the states are the lanes' to the last bit:
a sweep of a few runs per law uses this engine and gives the cells the lanes would.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any, NamedTuple

import casadi
import numpy as np

from emseat_sym.backends.lanes import as_runs, check_count
from emseat_sym.backends.loop_io import MAPACCUM_BASE, N_PARAM
from emseat_sym.errors import ParameterError
from emseat_sym.toolchain.recipes import Recipe, build_recipes

__all__ = ["final_run", "RunRoads", "RunEngine"]


def _calls(name: str, calls: list, step: casadi.Function) -> casadi.Function:
    """``(x0, w, p, pc) -> x``: the functions of ``calls`` (function, columns of ``w``
    it reads) one after another, each from the state the one before left."""
    cols = sum(c for _, c in calls)
    x = casadi.MX.sym("x0", step.size1_in(0))
    w = casadi.MX.sym("w", step.size1_in(1), cols)
    p, pc = casadi.MX.sym("p", step.size1_in(2)), casadi.MX.sym("pc", step.size1_in(3))
    s, at = x, 0
    for f, c in calls:
        s = f(s, w[:, at:at + c], p, pc)
        at += c
    return casadi.Function(name, [x, w, p, pc], [s], ["x0", "w", "p", "pc"], ["x_n"])


def final_run(step: casadi.Function, name: str, n_steps: int, base: int) -> casadi.Function:
    """``(x0, w[2×n_steps], p, pc) -> x_n``: the state after ``n_steps`` steps of
    ``step`` (``(x, w, p, pc) -> (x_next, ...)``), ``p`` and ``pc`` read once.

    ``n_steps`` is written in digits of ``base`` (≥ 2): a digit d at place k calls d
    times the block of base^k steps, each block ``base`` calls of the one below, as
    CasADi's ``mapaccum`` does, but every block returns its last state only.
    """
    n, base = check_count("n_steps", n_steps), check_count("base", base, 2)
    x, w, p, pc = (casadi.SX.sym(k, step.size1_in(i)) for i, k in enumerate(("x", "w", "p", "pc")))
    block, cols = casadi.Function(f"{name}_s1", [x, w, p, pc], [step(x, w, p, pc)[0]],
                                  {"cse": True}), 1
    chain, left = [], n
    while True:
        chain += [(block, cols)] * (left % base)
        left //= base
        if left == 0:
            break
        block, cols = _calls(f"{name}_s{cols * base}", [(block, cols)] * base, step), cols * base
    return _calls(name, chain, step)


class RunRoads(NamedTuple):
    """The roads ``zr`` and disturbances ``d`` of R scenarios, (R, N) each."""

    zr: np.ndarray
    d: np.ndarray


@dataclass
class RunEngine:
    """The compiled final run (:func:`final_run`) of one closed loop, for scenarios of
    ``n_steps`` steps.

    Parameters
    ----------
    cl : ClosedLoop or callable
        The closed loop (with ``parts``, a callable that builds it when no object is
        found).
    n_steps : int
        Steps per scenario.
    parts : mapping, optional
        What determines the loop (:class:`~emseat_sym.toolchain.recipes.Recipe`): an
        object built before from the same parts is loaded without building the loop.
    base : int
        The blocks' length (:func:`final_run`); every base gives the same numbers.
    flags : sequence of str, optional
        Compiler flags (the toolchain's defaults if omitted).
    cache_dir : path, optional
        Compile cache (the toolchain's default if omitted).
    """

    cl: Any
    n_steps: int
    parts: dict | None = None
    base: int = MAPACCUM_BASE
    flags: Sequence[str] | None = None
    cache_dir: str | os.PathLike | None = None
    _call: Any = field(default=None, init=False, repr=False)

    def __post_init__(self):
        n, base = check_count("n_steps", self.n_steps), check_count("base", self.base, 2)
        self.n_steps, self.base = n, base
        parts = (None if self.parts is None else
                 {**self.parts, "run": "final", "n_steps": n, "base": base})

        def make():
            cl = self.cl() if callable(self.cl) else self.cl
            return final_run(cl.step, f"{cl.name}_final_{n}", n, base)

        (self.built,) = build_recipes([Recipe(parts, make)], cache_dir=self.cache_dir,
                                      flags=self.flags)
        fn = self.built.function
        self.n_state, self.n_control = fn.size1_in(0), fn.size1_in(3)
        self._call = self.built.array_call()

    def roads(self, zr, d=None) -> RunRoads:
        """The roads and disturbances of R scenarios, (R, N) each (one row of ``d`` is
        repeated, zero if omitted), for :meth:`run` of any engine of the same length."""
        zr = as_runs("zr", zr, self.n_steps, None)
        d = np.zeros_like(zr) if d is None else as_runs("d", d, self.n_steps, zr.shape[0])
        return RunRoads(zr, d)

    def run(self, p, roads: RunRoads, pc=None, x0=None) -> dict[str, np.ndarray]:
        """``{"state": (S, R)}``: each scenario's whole state after its last step.

        ``p`` (R, 12) are the plant parameters, ``roads`` from :meth:`roads`, ``pc``
        (R, :attr:`n_control`) the controller's values (``p`` if omitted and the loop
        reads 12) and ``x0`` (R, :attr:`n_state`) the initial states.
        """
        if not isinstance(roads, RunRoads):
            raise ParameterError("roads is not allowed as given; pass what roads() returns")
        roads = self.roads(roads.zr, roads.d)          # (laid out for this engine's length)
        runs = roads.zr.shape[0]
        p = as_runs("p", p, N_PARAM, runs)
        if pc is None and self.n_control != N_PARAM:
            raise ParameterError(f"pc is needed: the loop's controller reads "
                                 f"{self.n_control} entries, not the {N_PARAM} of p")
        pc = p if pc is None else as_runs("pc", pc, self.n_control, runs)
        if x0 is None:
            raise ParameterError(f"x0 is needed: the loop's whole state, {self.n_state} "
                                 f"entries per run")
        x0 = as_runs("x0", x0, self.n_state, runs)
        out = np.empty((self.n_state, runs))
        for r in range(runs):
            w = np.vstack([roads.zr[r], roads.d[r]])
            out[:, r] = np.ravel(self._call(x0[r], w, p[r], pc[r], copy=False)[0])
        return {"state": out}
