"""The folded run (backends/composed_loop.fold_steps) is CasADi's ``mapaccum`` with a
base: the same name, signature, numbers and C text, for any count of steps."""

from __future__ import annotations

import numpy as np
import pytest

from emseat_sym.backends.composed_loop import fold_steps
from emseat_sym.errors import ParameterError
from emseat_sym.toolchain.generate import generate_c


@pytest.fixture(scope="module")
def step(osc_step):
    return osc_step


@pytest.mark.parametrize("n, base", [(1, 10), (7, 10), (10, 10), (100, 10), (347, 10),
                                     (3000, 10), (2999, 10), (1234, 7), (401, 200),
                                     (64, 2)])
def test_the_fold_is_casadis_mapaccum_in_name_c_and_numbers(step, n, base, tmp_path):
    ours = fold_steps(step, "osc_run", n, base)
    theirs = step.mapaccum("osc_run", n, [0], [0], {"base": base})
    assert ours.name() == theirs.name()
    assert [ours.size_in(i) for i in range(4)] == [theirs.size_in(i) for i in range(4)]
    assert [ours.size_out(i) for i in range(2)] == [theirs.size_out(i) for i in range(2)]
    a = generate_c(ours, "ours", tmp_path / "a")
    b = generate_c(theirs, "ours", tmp_path / "b")
    assert a.c_path.read_bytes() == b.c_path.read_bytes()
    rng = np.random.default_rng(n)
    W = rng.standard_normal((1, n))
    p = [1e-2, 0.3, 0.1]
    got = [np.asarray(v) for v in ours(np.array([1.0, 0.0]), W, p, p)]
    want = [np.asarray(v) for v in theirs(np.array([1.0, 0.0]), W, p, p)]
    for g, e in zip(got, want):
        assert np.array_equal(g, e)


@pytest.mark.parametrize("n, base", [(0, 10), (5, 1)])
def test_a_count_or_base_out_of_range_is_refused(step, n, base):
    with pytest.raises(ParameterError, match="out of range"):
        fold_steps(step, "osc_run", n, base)
