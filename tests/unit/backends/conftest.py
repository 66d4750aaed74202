"""Shared fixtures of the backends' unit tests."""

import casadi
import pytest


@pytest.fixture(scope="module")
def osc_step():
    """A damped oscillator's step with a mapped input and two mapped parameters."""
    x, w = casadi.SX.sym("x", 2), casadi.SX.sym("w")
    p, pc = casadi.SX.sym("p", 3), casadi.SX.sym("pc", 3)
    nxt = casadi.vertcat(x[0] + p[0] * x[1],
                         x[1] - p[1] * x[0] - pc[2] * x[1] + p[2] * casadi.sin(w))
    return casadi.Function("osc_step", [x, w, p, pc], [nxt, casadi.vertcat(x, w * pc[0])],
                           ["x", "w", "p", "pc"], ["x_next", "y"], {"cse": True})
