"""The 3-DOF car of Eq. 6 linearized about rest, as numbers, without SymPy at run time.

ẋ = A x + b_F F + b_r z_r, x the seat's states (z_s, dz_s, z_c, dz_c, z_t, dz_t). The
matrices are the Jacobians of :func:`~emseat_sym.symbolic.model.plant_rhs` (Lagrange's
equations solved for the accelerations): SymPy derives them once and they are kept in
the content cache as plain tuples (:func:`jacobian_entries`), each entry a sum of terms
c · p / m of the vehicle's parameters. :func:`car_matrices` evaluates them in IEEE double arithmetic with the roundings SymPy's ``subs`` of floats
makes: it puts in the stiffnesses and dampings before the masses and adds the terms over
the same mass first (each entry has at most two terms, so no other order remains to
matter); a test compares the two bit for bit.

The H2 / LQG design (:mod:`emseat_sym.control.h2_synthesis`) and the skyhook tuning
(:mod:`emseat_sym.study.skyhook`) read the car from here: a changed mass or stiffness
is a few dozen multiplications, not a derivation.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from emseat_sym.cache import memoized
from emseat_sym.toolchain.versions import key_versions

__all__ = ["VEHICLE", "jacobian_entries", "car_matrices"]

VEHICLE = ("m_s", "m_c", "m_t", "k_s", "c_s", "k_c", "c_c", "k_t")
"""The parameters the linearized car depends on: masses (kg), stiffnesses (N/m) and
damping coefficients (N s/m)."""

_KIND = "car_jacobians"


def _entry(e) -> tuple:
    """``e``, a sum of terms c · p · Π m^k (c a number, p a parameter or none, m the
    masses), as ``((names of the masses, their exponents), ((c, p or None), ...)), ...``:
    the terms grouped by their masses, in SymPy's order."""
    import sympy as sp
    groups: dict = {}
    for term in sp.Add.make_args(sp.expand(e)):
        coeff, factors = term.as_coeff_mul()
        masses, numerator = [], []
        for f in factors:
            base, exp = f.as_base_exp()
            if not base.is_Symbol or not exp.is_Integer:
                raise TypeError(f"the linearized car holds {term}, which car_linear "
                                f"does not evaluate")
            (masses if base.name.startswith("m_") else numerator).append((base.name,
                                                                        int(exp)))
        if len(numerator) > 1 or (numerator and numerator[0][1] != 1):
            raise TypeError(f"the linearized car holds {term}, which car_linear does "
                            f"not evaluate")
        groups.setdefault(tuple(masses), []).append(
            (float(coeff), numerator[0][0] if numerator else None))
    return tuple((m, tuple(terms)) for m, terms in groups.items() if e != 0)


def _derive_entries() -> tuple:
    from emseat_sym.symbolic.model import plant_rhs
    X, (z_r, F, _), rhs = plant_rhs(with_magnet=True, with_disturbance=True)
    return tuple(tuple(tuple(_entry(e) for e in row) for row in rhs.jacobian(w).tolist())
                 for w in (X, [F], [z_r]))


@lru_cache(maxsize=1)
def jacobian_entries() -> tuple:
    """The entries (:func:`_entry`) of ∂ẋ/∂x, ∂ẋ/∂F and ∂ẋ/∂z_r (row by row), derived once per code and
    SymPy version and kept in the content cache."""
    return memoized(_KIND, ("jacobians", key_versions(("sympy",))), _derive_entries)


def _value(entry: tuple, values: dict) -> float:
    out = 0.0
    for k, (masses, terms) in enumerate(entry):
        total = None
        for c, name in terms:
            term = c if name is None else c * float(values[name])
            total = term if total is None else total + term
        for name, exp in masses:
            m = float(values[name])
            total = total * (1.0 / m if exp == -1 else m ** exp)
        out = total if k == 0 else out + total
    return out


def car_matrices(values: dict) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(A, b_F, b_r) of the linearized car at ``values`` (the :data:`VEHICLE` parameters
    by name; others are ignored)."""
    A, bF, br = (np.array([[_value(e, values) for e in row] for row in J], dtype=float)
                 for J in jacobian_entries())
    return A, bF[:, 0], br[:, 0]
