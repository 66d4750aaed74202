"""Stage 2 — linearize: Lie derivatives, relative degree, α, β, φ and the Brunovsky form.

Input–output feedback linearization of any SISO control-affine system
ẋ = f(x) + g(x) u, y = h(x) (paper Eq. 15–24), computed symbolically:

* :func:`lie_derivative` — L_f h = (∂h/∂x) f, and its repeated form L_f^k h;
* :func:`relative_degree` — the smallest r with L_g L_f^{r−1} h ≢ 0, and the set of
  states where that coefficient vanishes or is undefined (there r is not defined);
* :func:`feedback_linearize` — α = −L_f^r h / (L_g L_f^{r−1} h),
  β = 1 / (L_g L_f^{r−1} h) (Eq. 18), φ(x) = [h, L_f h, …, L_f^{r−1} h] (Eq. 20), the
  Brunovsky triple (A, B, C) (Eq. 22–23), and a symbolic proof that u = α + β v makes
  ż = A z + B v hold exactly.

Examples
--------
>>> import sympy as sp
>>> x1, x2, u = sp.symbols("x1 x2 u")
>>> sys = AffineSystem(sp.Matrix([x1, x2]), sp.Matrix([x2, -sp.sin(x1)]),
...                    sp.Matrix([0, 1]), x1, u)
>>> feedback_linearize(sys).relative_degree
2
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from emseat_sym.errors import EmseatError
from emseat_sym.symbolic.model import AffineSystem

__all__ = [
    "RelativeDegree",
    "Linearization",
    "lie_derivative",
    "relative_degree",
    "feedback_linearize",
    "brunovsky",
]


def lie_derivative(h, f, x, k: int = 1):
    """k-th Lie derivative L_f^k h = ∂(L_f^{k−1} h)/∂x · f (Eq. 17).

    Parameters
    ----------
    h : sympy.Expr
        Scalar function of the states.
    f : sympy.Matrix
        Vector field (column, same length as ``x``).
    x : sympy.Matrix
        States.
    k : int
        Order, k ≥ 0 (L_f^0 h = h).

    Returns
    -------
    sympy.Expr
    """
    if k < 0:
        raise ValueError(f"k = {k} must be >= 0")
    x = sp.Matrix(x)
    f = sp.Matrix(f)
    out = sp.sympify(h)
    for _ in range(k):
        out = sp.expand((sp.Matrix([out]).jacobian(x) * f)[0, 0])
    return out


def _is_zero(expr) -> bool:
    return sp.simplify(expr) == 0


def _zero_set(expr):
    """Condition under which ``expr`` is zero or undefined (a sympy boolean)."""
    num, den = sp.fraction(sp.cancel(sp.together(expr)))
    conds = []
    for part in (num, den):
        if part.free_symbols or part.atoms(sp.Function):
            for factor in sp.factor_list(part)[1]:
                base = factor[0]
                if base.free_symbols:
                    conds.append(sp.Eq(base, 0))
        elif part == 0:
            return sp.true
    return sp.Or(*conds) if conds else sp.false


@dataclass(frozen=True)
class RelativeDegree:
    """Result of the relative-degree test.

    Attributes
    ----------
    r : int
        Relative degree: L_g L_f^k h ≡ 0 for k < r − 1 and L_g L_f^{r−1} h ≢ 0.
    coefficient : sympy.Expr
        L_g L_f^{r−1} h, the gain of the input in y^{(r)}.
    singular_set : sympy.Boolean
        Condition on the states (and exogenous signals) where the coefficient is zero or
        undefined, so that r is not defined there; ``false`` if it is defined everywhere.
    lf : tuple of sympy.Expr
        L_f^k h for k = 0 … r.
    lglf : tuple of sympy.Expr
        L_g L_f^k h for k = 0 … r − 1.
    """

    r: int
    coefficient: sp.Expr
    singular_set: sp.Basic
    lf: tuple
    lglf: tuple


def relative_degree(system: AffineSystem) -> RelativeDegree:
    """Relative degree of a SISO affine system by the general algorithm.

    Raises
    ------
    EmseatError
        If L_g L_f^k h ≡ 0 for every k < n: the input never reaches the output.
    """
    x, f, g, h = system.x, system.f, system.g, system.h
    n = len(x)
    lf = [sp.sympify(h)]
    lglf = []
    for k in range(n):
        coeff = sp.simplify(lie_derivative(lf[k], g, x))
        lglf.append(coeff)
        lf.append(lie_derivative(lf[k], f, x))
        if not _is_zero(coeff):
            return RelativeDegree(r=k + 1, coefficient=coeff, singular_set=_zero_set(coeff),
                                  lf=tuple(lf), lglf=tuple(lglf))
    raise EmseatError(
        f"{system.name}: L_g L_f^k h is identically zero for k < {n}; "
        "the output has no relative degree (the input does not reach it)")


def brunovsky(r: int):
    """Brunovsky canonical triple of a chain of r integrators (Eq. 23).

    Returns
    -------
    A, B, C : sympy.Matrix
        A is the r×r shift matrix, B = e_r, C = e_1ᵀ.
    """
    A = sp.zeros(r, r)
    for k in range(r - 1):
        A[k, k + 1] = 1
    B = sp.zeros(r, 1)
    B[r - 1, 0] = 1
    C = sp.zeros(1, r)
    C[0, 0] = 1
    return A, B, C


@dataclass(frozen=True)
class Linearization:
    """Input–output feedback linearization of an affine system (Eq. 17–24).

    Attributes
    ----------
    system : AffineSystem
    relative_degree : int
    degree : RelativeDegree
        The full relative-degree result (Lie derivatives, singular set).
    alpha, beta : sympy.Expr
        u = α(x) + β(x) v (Eq. 18).
    phi : sympy.Matrix
        New coordinates z = φ(x) = [h, L_f h, …, L_f^{r−1} h] (Eq. 20).
    A, B, C : sympy.Matrix
        Brunovsky form ż = A z + B v, y = C z (Eq. 22–23).
    v : sympy.Symbol
        The new input.
    residual : sympy.Matrix
        dφ/dx (f + g(α + βv)) − (A φ + B v), simplified: all zeros is the proof.
    """

    system: AffineSystem
    relative_degree: int
    degree: RelativeDegree
    alpha: sp.Expr
    beta: sp.Expr
    phi: sp.Matrix
    A: sp.Matrix
    B: sp.Matrix
    C: sp.Matrix
    v: sp.Symbol
    residual: sp.Matrix

    @property
    def proven(self) -> bool:
        """True if the residual of ż = A z + B v is identically zero."""
        return all(sp.simplify(e) == 0 for e in self.residual)

    @property
    def full_state(self) -> bool:
        """True if r equals the system order (no internal dynamics)."""
        return self.relative_degree == len(self.system.x)

    @property
    def lie_derivatives(self) -> dict:
        """``Lf_h``, ``Lg_h``, ``LgLf_h``, ``Lf2_h`` (zero where r is too small)."""
        d = self.degree
        out = {"Lf_h": lie_derivative(self.system.h, self.system.f, self.system.x),
               "Lg_h": d.lglf[0] if d.lglf else sp.Integer(0)}
        lf1 = out["Lf_h"]
        out["LgLf_h"] = sp.simplify(lie_derivative(lf1, self.system.g, self.system.x))
        out["Lf2_h"] = lie_derivative(self.system.h, self.system.f, self.system.x, 2)
        return out


def feedback_linearize(system: AffineSystem, v=None) -> Linearization:
    """Compute α, β, φ and the Brunovsky form, and prove ż = A z + B v.

    Parameters
    ----------
    system : AffineSystem
    v : sympy.Symbol, optional
        Name of the new input (default ``v``).

    Returns
    -------
    Linearization

    Raises
    ------
    EmseatError
        If the relative degree is not defined, or the symbolic proof fails.
    """
    v = sp.Symbol("v", real=True) if v is None else v
    deg = relative_degree(system)
    r = deg.r
    alpha = sp.simplify(-deg.lf[r] / deg.coefficient)
    beta = sp.simplify(1 / deg.coefficient)
    phi = sp.Matrix(deg.lf[:r])
    A, B, C = brunovsky(r)
    u_law = alpha + beta * v
    closed = system.f + system.g * u_law
    zdot = phi.jacobian(system.x) * closed
    residual = (zdot - (A * phi + B * v)).applyfunc(sp.simplify)
    lin = Linearization(system=system, relative_degree=r, degree=deg, alpha=alpha, beta=beta,
                        phi=phi, A=A, B=B, C=C, v=v, residual=residual)
    if not lin.proven:
        raise EmseatError(f"{system.name}: ż = A z + B v does not hold; residual {residual.T}")
    return lin
