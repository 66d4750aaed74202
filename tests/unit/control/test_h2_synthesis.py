"""The H2 / LQG law's Riccati equations: SciPy's Schur method, and the doubling algorithm
that stands in where SciPy cannot reorder an ill-conditioned pencil; an equation neither
solves is a numeric failure, which a derivation reports in one line."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.linalg import solve_discrete_are

from emseat_sym.control import h2_synthesis as hs
from emseat_sym.control.laws.h2 import h2_design
from emseat_sym.params import Params


def _problem(seed: int, n: int = 6, m: int = 2, cross: bool = False):
    rng = np.random.default_rng(seed)
    A = rng.standard_normal((n, n))
    A *= 0.95 / max(abs(np.linalg.eigvals(A)))            # stable, so stabilizable
    B = rng.standard_normal((n, m))
    C = rng.standard_normal((n, n))
    Q = C @ C.T + np.eye(n)
    R = np.eye(m) + 0.1 * np.diag(rng.random(m))
    S = 0.05 * rng.standard_normal((n, m)) if cross else None
    return A, B, Q, R, S


@pytest.mark.parametrize("seed, cross", [(0, False), (1, False), (2, True), (3, True)])
def test_the_doubling_algorithm_solves_the_equation_scipy_solves(seed, cross):
    A, B, Q, R, S = _problem(seed, cross=cross)
    want = solve_discrete_are(A, B, Q, R, s=S)
    got = hs._dare_doubling(A, B, Q, R, S)
    assert np.max(np.abs(got - want)) <= 1e-9 * np.max(np.abs(want))
    assert hs._riccati_residual(A, B, Q, R, S, got) < 1e-12
    assert np.allclose(got, got.T, rtol=0.0, atol=0.0)


def test_a_seat_mass_scipy_cannot_reorder_gets_its_design_between_its_neighbours():
    """At m_s = 103.5 kg SciPy's ordqz refuses the Kalman filter's pencil; the design is
    made all the same, and its gains lie between those of 103 and 104 kg."""
    gains = {m: np.array([float(v) for v in h2_design(
        Params().with_overrides({"m_s": m})).gains]) for m in (103.0, 103.5, 104.0)}
    lo, mid, hi = gains[103.0], gains[103.5], gains[104.0]
    inside = (np.minimum(lo, hi) - 1e-6 * abs(lo) <= mid) & (mid <= np.maximum(lo, hi)
                                                              + 1e-6 * abs(lo))
    assert inside.mean() > 0.95
    assert np.max(np.abs(mid - 0.5 * (lo + hi))) <= 0.02 * np.max(np.abs(lo))


def test_an_equation_without_a_solution_is_the_numeric_failure_a_derivation_reports():
    A, B, Q, R = np.array([[2.0]]), np.array([[0.0]]), np.array([[1.0]]), np.array([[1.0]])
    assert hs._dare_doubling(A, B, Q, R) is None
    with pytest.raises(np.linalg.LinAlgError, match="Riccati equation has no solution"):
        hs._dare(A, B, Q, R)
