"""Ideal current sources: each magnet carries the current the law commands (the paper's).

The force is K i²/δ² of the commanded currents at the gaps of Eq. 10–11 (Eq. 5, 7); the
closed loop is :func:`emseat_sym.backends.closed_loop.closed_loop`. Every registry run
with the ``current`` drive runs on it.

Examples
--------
>>> from emseat_sym.params import Params
>>> a = IdealCurrent()
>>> a.initial_state(Params(), None).tolist()
[0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
>>> a.output_names[-3:]
('acc', 'i_upper', 'i_lower')
"""

from __future__ import annotations

import numpy as np

import emseat_sym.runs as registry
from emseat_sym.backends.loop_io import OUTPUT_NAMES, initial_state
from emseat_sym.params import Params
from emseat_sym.system.actuator import Actuator

__all__ = ["IdealCurrent"]


class IdealCurrent(Actuator):
    """Both magnets fed by ideal current sources: the currents are the law's."""

    name = "ideal"
    label = "ideal current sources"
    output_names = OUTPUT_NAMES
    linear_model = True

    def runs(self) -> tuple:
        return registry.ideal_runs()

    def whole_run(self, law, run, params: Params, n_steps: int, base: int):
        from emseat_sym.backends.closed_loop import closed_loop
        return closed_loop(law, params.sim.dt).run(n_steps, base)

    def recipe(self, run, params: Params) -> dict:
        return {"closed_loop_run": run.name}

    def initial_state(self, params: Params, run) -> np.ndarray:
        return initial_state()
