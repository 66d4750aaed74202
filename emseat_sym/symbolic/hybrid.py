"""The permanent-magnet-biased (hybrid) reluctance pair: one magnetic circuit per magnet.

Each magnet is the circuit of :mod:`emseat_sym.symbolic.coil` — a core whose flux
crosses the air gap δ twice through the pole area S — with a permanent magnet of length
l_m in it. A linear magnet (B = μ0 μ_r (H + H_c)) is a magnetomotive force H_c l_m in
series with its own reluctance, that of an extra gap l_m/μ_r:

    R(δ) = 2δ / (μ0 S) + l_m / (μ0 μ_r S)              (:func:`reluctance`)

The two magnets' coils (N turns each) are wound in series, so that one current i adds
N i to the lower magnet's MMF and takes it from the upper's; the fluxes are

    φ_l = (H_c l_m + N i) / R(δ_l),   φ_u = (H_c l_m − N i) / R(δ_u).

Everything follows from the co-energy of the two circuits, the magnets counted as the
coils they are equivalent to,

    W'(i, δ_u, δ_l) = ½ (H_c l_m + N i)² / R(δ_l) + ½ (H_c l_m − N i)² / R(δ_u):

* :func:`flux_linkage` — λ = ∂W'/∂i = N (φ_l − φ_u), the series winding's linkage, and
  :func:`inductance` ∂λ/∂i = N² (1/R(δ_l) + 1/R(δ_u)); :func:`current_from_linkage`
  inverts λ (it is linear in i);
* :func:`force` — the force on the seat (positive downward) ∂W'/∂x at fixed i, with
  x = z_c − z_s (δ_u = g0 + x, δ_l = g0 − x): (φ_l² − φ_u²)/(μ0 S);
* :func:`stored_energy` — W(λ, δ) = i λ − W', whose rate is u i − R_w i² − F ẋ along
  u = R_w i + dλ/dt;
* :func:`force_constant` and :func:`negative_stiffness` — ∂F/∂i and ∂F/∂x at rest
  (x = 0, i = 0): the force is linear in i there (∂²F/∂i² = 0), and the magnets alone
  add the negative stiffness 8 (H_c l_m)² μ0 S / (2 g0 + l_m/μ_r)³;
* :func:`force_checks` — symbolic proofs of all of that, and that without the magnet
  (l_m = 0) each circuit's attraction is the coil's K i²/δ² (Eq. 5, 7).

Examples
--------
>>> negative_stiffness()
8*H_c**2*S_h*l_m**2*mu_0*mu_r**3/(2*g_0*mu_r + l_m)**3
>>> all(force_checks().values())
True
"""

from __future__ import annotations

from functools import lru_cache

import sympy as sp

from emseat_sym.symbolic.coil import reluctance as gap_reluctance
from emseat_sym.symbolic.model import force_law
from emseat_sym.symbolic.symbols import SYM

__all__ = ["HY", "reluctance", "fluxes", "coenergy", "flux_linkage", "inductance",
           "current_from_linkage", "force", "stored_energy", "force_constant",
           "negative_stiffness", "force_checks"]

HY = {n: sp.Symbol(n, positive=True) for n in ("S_h", "N_h", "H_c", "l_m", "mu_r", "g_0",
                                               "mu_0")}
"""The pair's parameters: pole area (m²), turns per coil, the magnet's coercivity (A/m),
length (m) and recoil permeability, the rest gap (m), μ0 (H/m)."""
HY.update({n: sp.Symbol(n, real=True) for n in ("i", "x", "lam")})
HY.update({n: sp.Symbol(n, positive=True) for n in ("delta_u", "delta_l")})


def _p(name, value):
    return HY[name] if value is None else value


def reluctance(delta, S=None, l_m=None, mu_r=None, mu_0=None):
    """R(δ) of one magnet's circuit: its two air gaps (the coil's, Eq. 2) and the magnet
    as the extra gap l_m/μ_r, 1/H."""
    S, l_m, mu_r, mu_0 = (_p(n, v) for n, v in (("S_h", S), ("l_m", l_m), ("mu_r", mu_r),
                                                ("mu_0", mu_0)))
    gaps = gap_reluctance(delta).xreplace({SYM["S"]: S, SYM["mu_0"]: mu_0})
    return gaps + l_m / (mu_0 * mu_r * S)


def _mmf(H_c=None, l_m=None):
    return _p("H_c", H_c) * _p("l_m", l_m)


def fluxes(i=None, delta_u=None, delta_l=None, **kw):
    """(φ_u, φ_l), Wb: the magnet's MMF with the coil's N i taken from the upper and
    added to the lower."""
    i, du, dl, N = _p("i", i), _p("delta_u", delta_u), _p("delta_l", delta_l), \
        _p("N_h", kw.pop("N", None))
    M = _mmf(kw.pop("H_c", None), kw.get("l_m"))
    return (M - N * i) / reluctance(du, **kw), (M + N * i) / reluctance(dl, **kw)


def coenergy(i=None, delta_u=None, delta_l=None, **kw):
    """W' = Σ ½ MMF² / R of the two circuits, J."""
    i, du, dl, N = _p("i", i), _p("delta_u", delta_u), _p("delta_l", delta_l), \
        _p("N_h", kw.pop("N", None))
    M = _mmf(kw.pop("H_c", None), kw.get("l_m"))
    return ((M + N * i) ** 2 / reluctance(dl, **kw)
            + (M - N * i) ** 2 / reluctance(du, **kw)) / 2


def flux_linkage(i=None, delta_u=None, delta_l=None, **kw):
    """λ = ∂W'/∂i, V s."""
    i = _p("i", i)
    s = sp.Dummy("i", real=True)
    return sp.diff(coenergy(s, delta_u, delta_l, **kw), s).subs(s, i)


def inductance(delta_u=None, delta_l=None, **kw):
    """L = ∂λ/∂i of the series winding, H (independent of i)."""
    s = sp.Dummy("i", real=True)
    return sp.simplify(sp.diff(flux_linkage(s, delta_u, delta_l, **kw), s))


def current_from_linkage(lam=None, delta_u=None, delta_l=None, **kw):
    """i(λ, δ_u, δ_l): λ is linear in i, A."""
    lam0 = flux_linkage(0, delta_u, delta_l, **kw)
    return (_p("lam", lam) - lam0) / inductance(delta_u, delta_l, **kw)


def _at(x, g0):
    """The gaps at the relative position x = z_c − z_s about the rest gap g0."""
    return {"delta_u": g0 + x, "delta_l": g0 - x}


def force(i=None, delta_u=None, delta_l=None, **kw):
    """Force on the seat, positive downward, N: (φ_l² − φ_u²) / (μ0 S)."""
    phi_u, phi_l = fluxes(i, delta_u, delta_l, **kw)
    return (phi_l ** 2 - phi_u ** 2) / (_p("mu_0", kw.get("mu_0")) * _p("S_h", kw.get("S")))


def stored_energy(lam=None, delta_u=None, delta_l=None, **kw):
    """W(λ, δ_u, δ_l) = i λ − W' at i = i(λ), J (zero where no MMF acts)."""
    i = current_from_linkage(lam, delta_u, delta_l, **kw)
    return _p("lam", lam) * i - coenergy(i, delta_u, delta_l, **kw)


def force_constant():
    """∂F/∂i at rest (x = 0, i = 0), N/A."""
    x, g0 = HY["x"], HY["g_0"]
    F = force(HY["i"], **_at(x, g0))
    return sp.simplify(sp.diff(F, HY["i"]).subs({HY["i"]: 0, x: 0}))


@lru_cache(maxsize=1)
def negative_stiffness():
    """∂F/∂x at rest with no current: the stiffness the magnets take from the seat's
    spring, N/m (x = z_c − z_s, so a positive value pulls the seat further from rest)."""
    x, g0 = HY["x"], HY["g_0"]
    F = force(0, **_at(x, g0))
    return sp.factor(sp.simplify(sp.diff(F, x).subs(x, 0)))


def force_checks() -> dict:
    """Symbolic proofs that the one circuit gives force, inductance and energy.

    ``coenergy_force``: ∂W'/∂x at fixed i is (φ_l² − φ_u²)/(μ0 S); ``field_force``:
    ∂W/∂x at fixed λ is minus that (the work comes out of the stored energy);
    ``linkage``: ∂W/∂λ at fixed gaps is the current; ``linear_at_rest``: ∂²F/∂i² = 0 at
    x = 0; ``coil_limit``: without the magnet each circuit attracts with K i²/δ²,
    K = μ0 N² S / 4 (Eq. 5, 7); ``stiffness``: :func:`negative_stiffness` is ∂F/∂x.
    """
    i, x, g0, lam = HY["i"], HY["x"], HY["g_0"], HY["lam"]
    gaps = _at(x, g0)
    F = force(i, **gaps)
    f_co = sp.diff(coenergy(i, **gaps), x)
    W = stored_energy(lam, **gaps)
    f_field = -sp.diff(W, x).subs(lam, flux_linkage(i, **gaps))
    i_of_lam = current_from_linkage(lam, **gaps)
    phi_u, _ = fluxes(i, delta_u=SYM["delta"], delta_l=SYM["delta"], l_m=0)
    upper = phi_u ** 2 / (HY["mu_0"] * HY["S_h"])
    K = {SYM["K"]: HY["mu_0"] * HY["N_h"] ** 2 * HY["S_h"] / 4}
    return {
        "coenergy_force": sp.simplify(f_co - F) == 0,
        "field_force": sp.simplify(f_field - F) == 0,
        "linkage": sp.simplify(sp.diff(W, lam) - i_of_lam) == 0,
        "linear_at_rest": sp.simplify(sp.diff(F, i, 2).subs(x, 0)) == 0,
        "coil_limit": sp.simplify(upper - force_law(-i).xreplace(K)) == 0,
        "stiffness": sp.simplify(sp.diff(force(0, **gaps), x).subs(x, 0)
                                 - negative_stiffness()) == 0,
    }
