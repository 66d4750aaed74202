"""A system that is not the seat: the textbook magnetic-levitation ball, end to end.

A steel ball of mass m hangs in the field of an electromagnet; y is the gap from the
pole face down to the ball (m), v its velocity (m/s, positive downward) and i the coil
current (A). The coil is an R–L circuit driven by the voltage u (V); the magnet pulls
with F = C i² / y², and a force d (N) may push the ball down::

    ẏ = v
    v̇ = g − C i² / (m y²) + d / m
    i̇ = (u − R i) / L

From the voltage to the gap the relative degree is 3, the number of states: the law
u = α + β v with v = L_ref y_ref − Σ k_i z_i linearizes and places all three poles.
This file declares the plant in the toolkit's vocabulary and runs it through the same
machinery as the seat, with no edit inside the package:

* derive: Lie derivatives, relative degree, α, β, φ, the Brunovsky form, the gains;
* verify: python-control's ``place``, the closed-loop poles, the static gain;
* closed-loop C: the plant and the sampled law as CasADi C, compiled and run;
* embeddable C: the law alone as a header and a source.

Run it with ``python examples/maglev.py --out out/maglev``.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np
import sympy as sp

from emseat_sym.backends.composed_loop import composed_loop
from emseat_sym.control.tracking import check_tracking, feedback_tracking
from emseat_sym.embedded.any_law import law_c_source
from emseat_sym.symbolic.plant import Plant, Quantity as Q

PLANT = Plant(
    "maglev",
    states=(Q("y", "m", "gap from the pole face to the ball"),
            Q("v", "m/s", "ball velocity, positive downward"),
            Q("i", "A", "coil current")),
    inputs=(Q("u", "V", "coil voltage"),),
    exogenous=(Q("d", "N", "force on the ball, positive downward"),),
    parameters=(Q("m", "kg", "ball mass", 0.05, "example", positive=True),
                Q("g", "m/s^2", "gravity", 9.81, "standard", positive=True),
                Q("C", "N m^2/A^2", "force constant of F = C i^2/y^2", 1.0e-4,
                  "example", positive=True),
                Q("R", "ohm", "coil resistance", 10.0, "example", positive=True),
                Q("L", "H", "coil inductance", 0.4, "example", positive=True)),
    rhs=lambda s: [s("v"),
                   s("g") - s("C") * s("i") ** 2 / (s("m") * s("y") ** 2) + s("d") / s("m"),
                   (s("u") - s("R") * s("i")) / s("L")],
)
"""The ball, the magnet and the coil."""

POLES = (-40.0, -40.0 + 30.0j, -40.0 - 30.0j)
"""Closed-loop poles of the linearized chain, 1/s."""

SUPPLY_V = 40.0
"""The driver's range is ±SUPPLY_V, V."""


def hold_current(y: float, values=None) -> float:
    """The current that holds the ball still at gap ``y`` (m): m g = C i² / y², A."""
    p = PLANT.values(values)
    return y * math.sqrt(p["m"] * p["g"] / p["C"])


def design():
    """The tracking design of the gap through the coil voltage."""
    return feedback_tracking(PLANT, "y", "u", POLES, name="lev",
                             limits=(-SUPPLY_V, SUPPLY_V))


def step_run(dt: float = 1e-3, t_end: float = 0.5, y0: float = 0.012, y1: float = 0.010,
             engine: str = "c"):
    """The ball held at ``y0``, asked at t = 0 to move to ``y1``: (loop, t, traces)."""
    loop = composed_loop(PLANT, design().law, dt)
    n = int(round(t_end / dt))
    W = np.vstack([np.zeros(n), np.full(n, y1)])       # rows: d, y_ref
    x0 = [y0, 0.0, hold_current(y0)]
    return loop, np.arange(n) * dt, loop.simulate(W, x0=x0, engine=engine)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", default="out/maglev", help="folder for the embeddable C")
    args = ap.parse_args(argv)
    d = design()
    lin = d.linearization
    print(f"relative degree {d.relative_degree} of {len(PLANT.states)} states")
    print(f"alpha = {sp.simplify(lin.alpha)}")
    print(f"beta  = {sp.simplify(lin.beta)}")
    print(f"phi   = {[sp.simplify(e) for e in lin.phi]}")
    print(f"z' = A z + B v holds symbolically: {lin.proven}")
    c = check_tracking(d)
    print(f"gains k = {d.k}, L = {d.L:g}; python-control place: {c.place_k} "
          f"(agree: {c.gains_agree}); poles agree: {c.poles_agree}; "
          f"static gain {c.static_gain:.12g}; overshoot {100 * c.overshoot:.2f} %")
    _, t, tr = step_run()
    k = int(np.argmax(t >= 0.2))
    print(f"closed-loop C: gap {1e3 * tr['y'][0]:.3f} mm -> {1e3 * tr['y'][-1]:.4f} mm "
          f"(at 0.2 s {1e3 * tr['y'][k]:.4f} mm), voltage in "
          f"[{tr['u'].min():.2f}, {tr['u'].max():.2f}] V")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    for name, text in law_c_source(PLANT, d.law, "maglev_law").items():
        (out / name).write_text(text)
        print(f"wrote {out / name}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
