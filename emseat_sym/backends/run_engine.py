"""The final states of a few scenarios from a loop's single compiled run.

A final :class:`~emseat_sym.backends.lanes.LaneEngine` pays for its speed with its
compile: the lane C of a measured loop (four runs per instruction, cloned for three
instruction sets) takes gcc 4–10 s, the same loop's whole run at the study's unrolling a
few tenths of a second. :class:`RunEngine` has the final lane engine's interface
(:meth:`roads`, :meth:`run`, :attr:`n_state`, :attr:`n_control`) and runs the scenarios
one after another on CasADi's C of the whole run
(:meth:`~emseat_sym.backends.closed_loop.ClosedLoop.run`). Every lane computes the single
run's operations in the same order, so the states are the lanes' to the last bit: a
sweep of a few runs per law uses this engine and gives the cells the lanes would.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any, NamedTuple

import numpy as np

from emseat_sym.backends.loop_io import MAPACCUM_BASE, N_PARAM
from emseat_sym.errors import ParameterError
from emseat_sym.toolchain.recipes import Recipe, build_recipes

__all__ = ["RunRoads", "RunEngine"]


class RunRoads(NamedTuple):
    """The roads ``zr`` and disturbances ``d`` of R scenarios, (R, N) each."""

    zr: np.ndarray
    d: np.ndarray


def _rows(name: str, value, rows: int, runs: int) -> np.ndarray:
    """``value`` as a (runs, rows) float array; one row of ``rows`` is repeated."""
    a = np.asarray(value, dtype=float)
    if a.ndim == 1 and a.size == rows:
        return np.broadcast_to(a, (runs, rows))
    if a.shape != (runs, rows):
        raise ParameterError(f"{name} has shape {a.shape}; allowed ({runs}, {rows}) or "
                             f"({rows},)")
    return a


@dataclass
class RunEngine:
    """The compiled whole run of one closed loop, for scenarios of ``n_steps`` steps.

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
        The run's unrolling (``mapaccum`` base); every base gives the same numbers.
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
        n, base = int(self.n_steps), int(self.base)
        if n < 1 or base < 1:
            raise ParameterError(f"n_steps = {self.n_steps!r}, base = {self.base!r} are not "
                                 f"allowed; allowed whole numbers of at least 1")
        self.n_steps, self.base = n, base
        parts = (None if self.parts is None else
                 {**self.parts, "run": "whole", "n_steps": n, "base": base})

        def make():
            cl = self.cl() if callable(self.cl) else self.cl
            return cl.run(n, base)

        (self.built,) = build_recipes([Recipe(parts, make)], cache_dir=self.cache_dir,
                                      flags=self.flags)
        fn = self.built.function
        self.n_state = fn.size1_in(0)
        self.n_gains = fn.size1_in(4) if fn.n_in() == 5 else 0
        self.n_control = N_PARAM + self.n_gains
        self._call = self.built.array_call()

    def roads(self, zr, d=None) -> RunRoads:
        """The roads and disturbances of R scenarios, (R, N) each (``d`` zero if
        omitted), for :meth:`run` of any engine of the same length."""
        zr = np.asarray(zr, dtype=float)
        if zr.ndim != 2 or zr.shape[1] != self.n_steps:
            raise ParameterError(f"zr has shape {zr.shape}; allowed (runs, {self.n_steps})")
        d = np.zeros_like(zr) if d is None else np.asarray(d, dtype=float)
        if d.shape != zr.shape:
            raise ParameterError(f"d has shape {d.shape}; allowed {zr.shape}, as zr")
        return RunRoads(zr, d)

    def run(self, p, roads: RunRoads, pc=None, x0=None) -> dict[str, np.ndarray]:
        """``{"state": (S, R)}``: each scenario's whole state after its last step.

        ``p`` (R, 12) are the plant parameters, ``roads`` from :meth:`roads`, ``pc``
        (R, :attr:`n_control`) the controller's values (``p`` if omitted and the loop
        reads 12) and ``x0`` (R, :attr:`n_state`) the initial states.
        """
        if not isinstance(roads, RunRoads):
            raise ParameterError("roads is not allowed as given; pass what roads() returns")
        runs = roads.zr.shape[0]
        p = _rows("p", p, N_PARAM, runs)
        if pc is None and self.n_gains:
            raise ParameterError(f"pc is needed: the loop's controller reads "
                                 f"{self.n_control} entries, not the {N_PARAM} of p")
        pc = p if pc is None else _rows("pc", pc, self.n_control, runs)
        if x0 is None:
            raise ParameterError(f"x0 is needed: the loop's whole state, {self.n_state} "
                                 f"entries per run")
        x0 = _rows("x0", x0, self.n_state, runs)
        out = np.empty((self.n_state, runs))
        for r in range(runs):
            w = np.vstack([roads.zr[r], roads.d[r]])
            args = (x0[r], w, p[r], pc[r, :N_PARAM])
            if self.n_gains:
                args += (pc[r, N_PARAM:],)
            X, _ = self._call(*args)
            out[:, r] = np.asarray(X)[:, -1]
        return {"state": out}
