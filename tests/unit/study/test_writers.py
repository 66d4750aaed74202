"""The study writers' registry: each file one entry, refusals in one line."""

import pytest

from emseat_sym.errors import ParameterError
from emseat_sym.study import writers as W


def test_every_file_of_a_study_is_one_entry():
    assert {w.stage for w in W.WRITERS.values()} == set(W.STAGES)
    assert [w.name for w in W.writers("data")] == [
        "results.json", "results.schema.json", "measures.csv", "traces.npz", "traces.mat"]


@pytest.mark.parametrize("writer, match", [
    (object(), "give a Writer"),
    (W.Writer("x.txt", "", lambda p, o: None, stage="later"), "stage = 'later'"),
    (W.Writer("results.json", "", lambda p, o: None), "already registered"),
])
def test_bad_writers_are_refused(writer, match):
    before = dict(W.WRITERS)
    with pytest.raises(ParameterError, match=match):
        W.register_writer(writer)
    assert dict(W.WRITERS) == before
