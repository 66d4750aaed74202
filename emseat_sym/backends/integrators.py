"""The fixed-step integrator every closed loop uses: classic RK4 with the inputs held.

One function serves CasADi expressions and NumPy arrays alike, so the compiled loops
(:mod:`~emseat_sym.backends.closed_loop`, :mod:`~emseat_sym.backends.coil_loop`, and a
loop composed from any :class:`~emseat_sym.symbolic.plant.Plant`) and the NumPy twin take
the same steps in the same order of operations.

Examples
--------
>>> import numpy as np
>>> x, k1 = rk4_step(lambda x: -x, np.array([1.0]), 0.1)
>>> round(float(x[0]), 10), float(k1[0])      # e^-0.1 = 0.9048374180...
(0.9048375, -1.0)
"""

from __future__ import annotations

__all__ = ["rk4_step"]


def rk4_step(f, x, h: float):
    """One classic RK4 step of ẋ = f(x) over ``h`` seconds, the inputs held.

    Parameters
    ----------
    f : callable
        The right-hand side with the step's inputs bound: state → derivative (CasADi
        SX/MX or NumPy arrays).
    x : array or CasADi expression
        State at the start of the step.
    h : float
        Step, s.

    Returns
    -------
    (x_next, k1)
        The state after the step, and the derivative at its start (what the loops
        report as the acceleration at t_k).
    """
    k1 = f(x)
    k2 = f(x + h / 2 * k1)
    k3 = f(x + h / 2 * k2)
    k4 = f(x + h * k3)
    return x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4), k1
