"""Work estimates and limits, checked before anything runs."""

import pytest

from emseat_sym.errors import ParameterError
from emseat_sym.limits import WorkLimitError, check_work, estimate_work, limits_from_env


def test_the_paper_study_is_well_inside_the_defaults():
    w = check_work(estimate_work(30_000, 8), what="the study")
    assert w.memory_bytes < 64 * 2 ** 20 and w.seconds < 1.0


@pytest.mark.parametrize("t_end,kind", [(1e7, "memory"), (1e5, "memory"), (3000, "memory")])
def test_huge_runs_are_refused_by_their_cost(t_end, kind):
    with pytest.raises(WorkLimitError, match=f"needs about .* of {kind}"):
        check_work(estimate_work(int(t_end / 1e-3), 8), what=f"t_end = {t_end:g} s")


def test_a_batch_that_keeps_summaries_is_bounded_by_its_time():
    w = estimate_work(30_000, 100_000_000, held_runs=100)
    assert w.memory_bytes < 2 ** 30
    with pytest.raises(WorkLimitError, match="--batch 1e8 needs about .* s of compute.*"
                                             "--max-seconds"):
        check_work(w, what="--batch 1e8")
    assert check_work(w, what="x", max_seconds=1e9) is w


def test_limits_come_from_the_environment(monkeypatch):
    monkeypatch.setenv("EMSEAT_MAX_MEMORY_GIB", "0.001")
    assert limits_from_env()[0] == 0.001
    with pytest.raises(WorkLimitError):
        check_work(estimate_work(30_000, 8), what="the study")
    monkeypatch.setenv("EMSEAT_MAX_MEMORY_GIB", "lots")
    with pytest.raises(ParameterError, match="EMSEAT_MAX_MEMORY_GIB = 'lots' is not a number"):
        limits_from_env()
