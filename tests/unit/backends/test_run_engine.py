"""The final run (backends/run_engine.final_run): the state after n steps of a step, the
last column of CasADi's ``mapaccum`` bit for bit, for any count of steps and base."""

from __future__ import annotations

import numpy as np
import pytest

from emseat_sym.backends.run_engine import final_run
from emseat_sym.errors import ParameterError


@pytest.fixture(scope="module")
def step(osc_step):
    return osc_step


@pytest.mark.parametrize("n, base", [(1, 10), (7, 10), (10, 10), (347, 10), (2999, 10),
                                     (1234, 7), (401, 200), (64, 2)])
def test_the_final_run_is_the_last_column_of_mapaccum(step, n, base):
    run = final_run(step, "osc_final", n, base)
    assert run.name() == "osc_final" and run.n_out() == 1
    assert [run.size_in(i) for i in range(4)] == [(2, 1), (1, n), (3, 1), (3, 1)]
    rng = np.random.default_rng(n)
    W = rng.standard_normal((1, n))
    p, pc = [1e-2, 0.3, 0.1], [2.0, 0.0, 0.05]
    X = step.mapaccum("osc_run", n, [0], [0], {"base": base})(
        [0.1, -0.2], W, np.tile(p, (n, 1)).T, np.tile(pc, (n, 1)).T)[0]
    got = np.ravel(np.asarray(run([0.1, -0.2], W, p, pc)))
    assert np.array_equal(got, np.ravel(np.asarray(X)[:, -1]))
    # each step reads its own column of w: the same run on the reversed road differs
    assert not np.array_equal(np.ravel(np.asarray(run([0.1, -0.2], W[:, ::-1], p, pc))),
                              got) or n == 1


@pytest.mark.parametrize("n, base, bad", [(0, 10, "n_steps = 0 is out of range"),
                                          (5, 1, "base = 1 is out of range"),
                                          (2.7, 10, "n_steps = 2.7 is not an integer"),
                                          ("5", 10, "n_steps = '5' is not an integer"),
                                          (5, True, "base = True is not an integer")])
def test_bad_counts_are_refused(step, n, base, bad):
    with pytest.raises(ParameterError, match=f"{bad}; allowed"):
        final_run(step, "osc_final", n, base)
