"""The voice coil: one winding in a magnet's radial gap field, its force, EMF and energy.

A coil of N turns of mean diameter d sits in the gap of a permanent magnet whose field B
crosses the wire at right angles; the coil moves with the seat, the magnet with the body
(or the other way round: only the relative position matters). Everything below follows
from the coil's flux linkage

    λ(i, x) = L i + k_f x,   k_f = B l N = B π d N,

with x = z_c − z_s the coordinate along which the force F acts (positive downward on the
seat, its reaction on the body), L the coil's inductance (taken independent of x: the
coil overhangs the gap by the stroke) and i the current:

* :func:`coenergy` — W'(i, x) = ½ L i² + k_f i x; the force ∂W'/∂x at fixed current is
  the Lorentz force k_f i (:func:`force`), independent of x: no negative stiffness;
* :func:`back_emf` — the motional part of dλ/dt, k_f (ż_c − ż_s), so the winding's
  equation is u = R i + L di/dt + k_f v_rel (:func:`current_rate`);
* :func:`stored_energy` — W = i λ − W' = ½ L i², whose rate is u i − R i² − F v_rel;
* :func:`force_checks` — symbolic proofs of all of that.

Examples
--------
>>> force_constant()
pi*B_gap*N_vc*d_vc
>>> all(force_checks().values())
True
"""

from __future__ import annotations

import sympy as sp

__all__ = ["VC", "force_constant", "flux_linkage", "coenergy", "force", "back_emf",
           "current_rate", "stored_energy", "stiffness", "force_checks"]

VC = {n: sp.Symbol(n, positive=True) for n in ("B_gap", "N_vc", "d_vc", "k_f", "L_vc",
                                               "R_vc")}
"""The voice coil's parameters: gap field (T), turns, mean turn diameter (m), force
constant (N/A), inductance (H), resistance (Ω)."""
VC.update({n: sp.Symbol(n, real=True) for n in ("i", "x", "v_rel", "u")})


def force_constant(B=None, N=None, d=None):
    """k_f = B l N with l = π d the length of one turn, N/A (= V s/m)."""
    B, N, d = (VC[k] if v is None else v for k, v in (("B_gap", B), ("N_vc", N),
                                                      ("d_vc", d)))
    return B * sp.pi * d * N


def flux_linkage(i=None, x=None, L=None, k_f=None):
    """λ = L i + k_f x, V s."""
    i, x, L, k_f = (VC[k] if v is None else v for k, v in
                    (("i", i), ("x", x), ("L_vc", L), ("k_f", k_f)))
    return L * i + k_f * x


def coenergy(i=None, x=None, L=None, k_f=None):
    """W'(i, x) = ∫ λ di at fixed x = ½ L i² + k_f i x, J."""
    i = VC["i"] if i is None else i
    s = sp.Dummy("s", real=True)
    return sp.integrate(flux_linkage(s, x, L, k_f), (s, 0, i))


def force(i=None, k_f=None):
    """The Lorentz force on the seat, positive downward, k_f i, N."""
    i, k_f = (VC["i"] if i is None else i), (VC["k_f"] if k_f is None else k_f)
    return k_f * i


def back_emf(v_rel=None, k_f=None):
    """The motional EMF k_f (ż_c − ż_s), V."""
    v, k_f = (VC["v_rel"] if v_rel is None else v_rel), (VC["k_f"] if k_f is None else k_f)
    return k_f * v


def current_rate(u=None, i=None, v_rel=None, R=None, L=None, k_f=None):
    """di/dt from u = R i + L di/dt + k_f v_rel, A/s."""
    u, i, R, L = (VC[k] if v is None else v for k, v in
                  (("u", u), ("i", i), ("R_vc", R), ("L_vc", L)))
    return (u - R * i - back_emf(v_rel, k_f)) / L


def stored_energy(i=None, L=None):
    """The coil's field energy ½ L i², J."""
    i, L = (VC["i"] if i is None else i), (VC["L_vc"] if L is None else L)
    return L * i ** 2 / 2


def stiffness(i=None):
    """∂F/∂x at fixed current: the stiffness the coil adds, N/m (0)."""
    return sp.diff(sp.diff(coenergy(i), VC["x"]), VC["x"])


def force_checks() -> dict:
    """Symbolic proofs that the one flux linkage gives the force, the EMF and the energy.

    ``force``: ∂W'/∂x at fixed i is k_f i; ``emf``: dλ/dt along a motion at fixed i is
    k_f v_rel; ``stored``: i λ − W' is ½ L i²; ``power``: along the circuit's equation,
    u i − R i² − F v_rel is the rate of ½ L i²; ``no_negative_stiffness``: ∂F/∂x = 0.
    """
    i, x, v, u = VC["i"], VC["x"], VC["v_rel"], VC["u"]
    tt = sp.Symbol("t", real=True)
    it, xt = sp.Function("i")(tt), sp.Function("x")(tt)
    lam_t = flux_linkage(it, xt)
    W_of_t = stored_energy(it)
    didt = current_rate(u, it, xt.diff(tt))
    power = (u * it - VC["R_vc"] * it ** 2 - force(it) * xt.diff(tt))
    rate = W_of_t.diff(tt).subs(it.diff(tt), didt)
    return {
        "force": sp.simplify(sp.diff(coenergy(i, x), x) - force(i)) == 0,
        "emf": sp.simplify(lam_t.diff(tt).subs(it.diff(tt), 0) - back_emf(xt.diff(tt)))
        == 0,
        "stored": sp.simplify(i * flux_linkage(i, x) - coenergy(i, x) - stored_energy(i))
        == 0,
        "power": sp.simplify(rate - power) == 0,
        "no_negative_stiffness": stiffness() == 0,
    }
