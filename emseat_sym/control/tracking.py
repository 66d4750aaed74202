"""Output tracking by feedback linearization and pole placement, for any plant.

For a plant's output y = h(x) and input u with relative degree r equal to the number of
states, :func:`feedback_tracking` derives the linearizing law u = α(x) + β(x) v
(Eq. 18), the coordinates z = φ(x) (Eq. 20), and places the poles of the Brunovsky chain
z⁽ʳ⁾ = v with v = L y_ref − Σ k_i z_i (Eq. 26 and 30–33 for any order; the gains by
coefficient matching, :func:`~emseat_sym.symbolic.design.pole_placement`). The result is
a :class:`~emseat_sym.symbolic.plant.Law` on the plant: the gains and L are its tunable
parameters, the reference its per-step input, and the input may be clipped to the
actuator's range. :func:`check_tracking` is python-control's verdict on the design.

Examples
--------
>>> import sympy as sp
>>> from emseat_sym.symbolic.plant import Plant, Quantity as Q
>>> plant = Plant("pendulum", states=(Q("th", "rad"), Q("w", "rad/s")),
...               inputs=(Q("tau", "N m"),), parameters=(Q("g", "m/s^2", value=9.81),),
...               rhs=lambda s: [s("w"), -s("g") * sp.sin(s("th")) + s("tau")])
>>> d = feedback_tracking(plant, "th", "tau", (-3, -4))
>>> d.relative_degree, d.k, d.L
(2, (12.0, 7.0), 12.0)
>>> sp.simplify(d.u - (plant.symbol("g") * sp.sin(plant.symbol("th")) + d.v))
0
>>> c = check_tracking(d)
>>> c.gains_agree, c.poles_agree, c.static_gain, c.controllability_rank
(True, True, 1.0, 2)
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from emseat_sym.errors import SpecError
from emseat_sym.symbolic.design import pole_placement
from emseat_sym.symbolic.linearize import Linearization, feedback_linearize
from emseat_sym.symbolic.plant import Law, Plant

__all__ = ["TrackingDesign", "TrackingCheck", "feedback_tracking", "check_tracking"]


@dataclass(frozen=True)
class TrackingDesign:
    """A tracking law designed by feedback linearization and pole placement.

    Attributes
    ----------
    name : str
    linearization : Linearization
    poles : tuple of complex
    k : tuple of float
        Gains on z_1 … z_r.
    L : float
        Prefilter giving unit static gain from y_ref to y.
    v : sympy.Expr
        v = L y_ref − Σ k_i φ_i(x), with the gains as the law's parameter symbols.
    u : sympy.Expr
        α + β v (the law clips it to ``limits``, :attr:`Law.limits`).
    law : Law
    """

    name: str
    linearization: Linearization
    poles: tuple
    k: tuple
    L: float
    v: sp.Expr
    u: sp.Expr
    law: Law

    @property
    def relative_degree(self) -> int:
        return self.linearization.relative_degree


def feedback_tracking(plant: Plant, output: str, input: str, poles, name: str = "tracking",
                      reference: str = "y_ref", limits=None, at=None) -> TrackingDesign:
    """The tracking law of ``output`` through ``input`` with closed-loop ``poles``.

    Parameters
    ----------
    plant : Plant
    output, input : str
        Names of a plant state or output, and of a plant input.
    poles : sequence of complex
        One pole per state (conjugate pairs together), all in the open left half-plane.
    name : str
        The law's name.
    reference : str
        Name of the reference signal.
    limits : (float, float), optional
        The input's range (a supply voltage): the law clips u to it.
    at : mapping, optional
        Values of the plant's other inputs and exogenous inputs (default 0).

    Raises
    ------
    SpecError
        If the relative degree is below the number of states (the tracking law would
        leave internal dynamics this design does not check), or the poles are not one
        per state in the open left half-plane.
    """
    lin = feedback_linearize(plant.affine(output, input, at))
    r = lin.relative_degree
    if r != len(plant.states):
        raise SpecError(f"{plant.name}: relative degree {r} from {input} to {output} is "
                        f"below the {len(plant.states)} states; choose an output of full "
                        "relative degree")
    poles = tuple(complex(q) for q in poles)
    if len(poles) != r or any(q.real >= 0 for q in poles):
        raise SpecError(f"poles {poles} are not {r} poles in the open left half-plane")
    exact = tuple(sp.nsimplify(q.real) + sp.I * sp.nsimplify(q.imag) for q in poles)
    k, L, _ = pole_placement(exact)
    k = tuple(float(sp.re(sp.N(c))) for c in k)
    L = float(sp.re(sp.N(L)))
    ks = sp.symbols(f"k_{name}_1:{r + 1}", real=True)
    Ls = sp.Symbol(f"L_{name}", real=True)
    y_ref = sp.Symbol(reference, real=True)
    v = Ls * y_ref - sum(ki * zi for ki, zi in zip(ks, lin.phi))
    u = lin.alpha + lin.beta * v
    law = Law(name, drives={input: u}, measures=tuple(q.name for q in plant.states),
              references=(y_ref,), parameters={**dict(zip(ks, k)), Ls: L},
              limits={} if limits is None else {input: tuple(float(b) for b in limits)})
    return TrackingDesign(name=name, linearization=lin, poles=poles, k=k, L=L, v=v, u=u,
                          law=law)


@dataclass(frozen=True)
class TrackingCheck:
    """python-control's verdict on a :class:`TrackingDesign`.

    Attributes
    ----------
    controllability_rank, observability_rank : int
        Of the Brunovsky triple (A, B, C).
    place_k : tuple of float
        ``control.place(A, B, poles)``.
    gains_agree : bool
        place_k equals the symbolic gains to 1e-9 relative.
    closed_loop_poles : tuple of complex
        Eigenvalues of A − B k.
    poles_agree : bool
        They are the designed poles to 1e-9 relative.
    static_gain : float
        DC gain from y_ref to y (zero static error asks for 1).
    overshoot : float
        ``control.step_info`` on a grid reaching the slowest pole's settling, fraction.
    peak_time : float
        s; ``inf`` when the response has no overshoot.
    """

    controllability_rank: int
    observability_rank: int
    place_k: tuple
    gains_agree: bool
    closed_loop_poles: tuple
    poles_agree: bool
    static_gain: float
    overshoot: float
    peak_time: float

    @property
    def passes(self) -> bool:
        n = len(self.place_k)
        return (self.controllability_rank == n and self.observability_rank == n
                and self.gains_agree and self.poles_agree
                and abs(self.static_gain - 1.0) <= 1e-9)


def check_tracking(design: TrackingDesign, points: int = 20001) -> TrackingCheck:
    """Recompute ``design``'s gains with ``control.place`` and measure its linear loop."""
    import numpy as np

    import control
    lin = design.linearization
    A, B, C = (np.array(sp.Matrix(M).tolist(), dtype=float) for M in (lin.A, lin.B, lin.C))
    poles = np.array(design.poles)
    place_k = tuple(float(v) for v in np.ravel(control.place(A, B, poles)))
    k = np.array(design.k)
    scale = max(1.0, float(np.max(np.abs(k))))
    gains_agree = bool(np.max(np.abs(np.array(place_k) - k)) <= 1e-9 * scale)
    Acl = A - B @ k[None, :]
    cl = np.linalg.eigvals(Acl)
    # each designed pole against the nearest eigenvalue (sorting mixes a real pole with
    # a pair of the same real part)
    miss = max(float(np.min(np.abs(cl - q))) for q in poles)
    poles_agree = bool(miss <= 1e-9 * max(1.0, float(np.max(np.abs(poles)))))
    sys = control.ss(Acl, B * design.L, C, 0)
    horizon = 12.0 / min(-q.real for q in design.poles)
    info = control.step_info(sys, T=np.linspace(0.0, horizon, points))
    overshoot = float(info["Overshoot"]) / 100.0
    return TrackingCheck(
        controllability_rank=int(np.linalg.matrix_rank(control.ctrb(A, B))),
        observability_rank=int(np.linalg.matrix_rank(control.obsv(A, C))),
        place_k=place_k, gains_agree=gains_agree,
        closed_loop_poles=tuple(complex(q) for q in cl), poles_agree=poles_agree,
        static_gain=float(np.real(control.dcgain(sys))), overshoot=overshoot,
        peak_time=float(info["PeakTime"]) if overshoot > 0 else float("inf"))
