"""The law families: every registry run names one, each gives the run's law and its
checks, and the embeddable C carries exactly the families that say so."""

import sympy as sp

from emseat_sym.control.laws import LAWS, get_law
from emseat_sym.runs import LAW_PASSIVE, RUNS


def test_every_run_names_a_law_family():
    assert {r.law for r in RUNS.values()} <= set(LAWS)
    assert set(LAWS) == {r.law for r in RUNS.values()}


def test_embeddable_families_are_the_embedded_controllers():
    from emseat_sym.embedded.lift import _BUILDERS
    assert {f.name for f in LAWS.values() if f.embeddable} == set(_BUILDERS) | {LAW_PASSIVE}


def test_each_run_is_its_familys_law(derivation):
    """The derivation's law of each run is what its family builds from the designs."""
    from emseat_sym.derivation import _extra_designs
    d = derivation
    designs = {d.derived.name: d.derived, d.paper.name: d.paper, "sliding_mode": d.ismc,
               **_extra_designs(d.params)}
    for run in RUNS.values():
        law = get_law(run.law).current_law(run, designs, d.params.control.ratio,
                                           d.linearization)
        assert sp.simplify(law.force - d.laws[run.name].force) == 0
        assert law.i_lower == d.laws[run.name].i_lower
    # the runs whose family brings its own check are those python-control checks beyond
    # verify()'s designs
    from emseat_sym.control.laws.base import LawFamily
    own = {r.name for r in RUNS.values() if type(get_law(r.law)).check is not LawFamily.check}
    assert own == {"sfc_integral", "ismc_boundary", "sfc_lowpass"}
    assert {c.name for c in d.report.further} == own
