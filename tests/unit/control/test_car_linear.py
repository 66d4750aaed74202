"""The linearized car as numbers equals SymPy's Jacobians of the equations of motion with
the values put in, bit for bit, at the paper's values and at values far from them."""

import numpy as np
import pytest

from emseat_sym.control.car_linear import VEHICLE, car_matrices, jacobian_entries
from emseat_sym.params import Params
from emseat_sym.symbolic.model import plant_rhs
from emseat_sym.symbolic.symbols import SYM


def _sympy_matrices(values):
    X, (z_r, F, _), rhs = plant_rhs(with_magnet=True, with_disturbance=True)
    subs = {SYM[n]: float(values[n]) for n in VEHICLE}
    A, bF, br = (np.array(rhs.jacobian(w).subs(subs), dtype=float) for w in (X, [F], [z_r]))
    return A, bF[:, 0], br[:, 0]


def _vehicle(scale):
    v = Params().vehicle
    return {n: float(getattr(v, n)) * s for n, s in zip(VEHICLE, scale)}


@pytest.mark.parametrize("seed", [None, 0, 1, 2, 3, 4, 5, 6, 7])
def test_car_matrices_equal_sympy_bit_for_bit(seed):
    scale = (np.ones(len(VEHICLE)) if seed is None else
             np.random.default_rng(seed).uniform(0.3, 3.0, len(VEHICLE)))
    values = _vehicle(scale)
    for ours, theirs in zip(car_matrices(values), _sympy_matrices(values)):
        assert ours.dtype == theirs.dtype and ours.shape == theirs.shape
        assert np.array_equal(ours, theirs)


def test_the_paper_car():
    """Rows of Eq. 6 at the paper's values: the seat's acceleration from its spring and
    damper, the magnet's force on the seat and the body, the road through the tyre."""
    v = Params().vehicle
    A, bF, br = car_matrices(_vehicle(np.ones(len(VEHICLE))))
    assert A[0].tolist() == [0, 1, 0, 0, 0, 0]
    assert A[1, 0] == pytest.approx(-v.k_s / v.m_s, rel=1e-15)
    assert A[3, 2] == pytest.approx(-(v.k_s + v.k_c) / v.m_c, rel=1e-15)
    assert bF.tolist() == pytest.approx([0, -1 / v.m_s, 0, 1 / v.m_c, 0, 0], rel=1e-15)
    assert br.tolist() == pytest.approx([0, 0, 0, 0, 0, v.k_t / v.m_t], rel=1e-15)


def test_entries_hold_no_sympy_objects():
    """What the cache keeps is read without SymPy: numbers, names and tuples only."""
    def plain(x):
        return (isinstance(x, (int, float, str, type(None))) or
                (isinstance(x, tuple) and all(plain(e) for e in x)))
    entries = jacobian_entries()
    assert plain(entries)
