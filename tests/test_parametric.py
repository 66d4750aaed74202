"""The derivation from the structure derived once equals the one derived anew.

:func:`~emseat_sym.derivation.derive` with its cache puts a parameter set's values into
the laws derived once with symbolic gains (:mod:`emseat_sym.parametric`) and reads the
python-control checks of unchanged inputs back; ``derive(cache=False)`` derives and
checks everything anew. For the paper's values and for changed ones the two give the
same derivation, the same ``emseat derive`` text and JSON, and a changed value neither
derives a law nor linearizes the seat again.
"""

import dataclasses

import pytest
import sympy as sp

from emseat_sym.derivation import Derivation, derivation_dict, derivation_text, derive
from emseat_sym.params import Params

CHANGED = ({"m_s": 76.0},
           {"zeta": 0.8, "wn": 45.0, "lam": 400.0, "paper_k1": 2000.0, "ratio": 0.4,
            "ismc_pole_re": -35.0, "d_amp": 600.0},
           # an overdamped pair, a target against the body: other signs in the laws
           {"zeta": 1.2, "wn": 20.0, "ratio": -0.3, "d_amp": -500.0, "epsilon": 0.0})


def _same(a: Derivation, b: Derivation):
    for f in dataclasses.fields(Derivation):
        if f.name != "key":
            assert getattr(a, f.name) == getattr(b, f.name), f.name
    for name, law in a.laws.items():
        for f in dataclasses.fields(law):
            x, y = getattr(law, f.name), getattr(b.laws[name], f.name)
            assert sp.srepr(x) == sp.srepr(y), (name, f.name)
    assert derivation_dict(a) == derivation_dict(b)
    assert derivation_text(a) == derivation_text(b)


@pytest.mark.parametrize("changes", ({},) + CHANGED)
def test_the_parametric_derivation_equals_the_full_one(tmp_path, monkeypatch, changes):
    monkeypatch.setenv("EMSEAT_CACHE_DIR", str(tmp_path))
    p = Params().with_overrides(changes)
    derive(Params())                                   # the structure, for the defaults
    fast = derive(p)
    full = derive(p, cache=False)
    assert fast.key == full.key
    _same(fast, full)
    assert len(list((tmp_path / "derivation_structure").glob("*.pickle"))) == 1


def test_a_changed_value_derives_no_law_and_checks_only_what_it_changes(tmp_path,
                                                                         monkeypatch):
    from emseat_sym import verify
    from emseat_sym.symbolic import laws, laws_extra, linearize
    monkeypatch.setenv("EMSEAT_CACHE_DIR", str(tmp_path))
    derive(Params())

    def fails(*args, **kwargs):
        pytest.fail("derived or checked again")
    monkeypatch.setattr(laws, "controller_law", fails)
    monkeypatch.setattr(laws_extra, "controller_law", fails)
    monkeypatch.setattr(linearize, "feedback_linearize", fails)
    # m_s sets the boundary layer's switching gain and width alone: its loop (gain
    # ε/φ = λ) and every other check are as they were, none asks python-control again
    monkeypatch.setattr(verify, "python_control", fails)
    d = derive(Params().with_overrides({"m_s": 70.0}))
    layer = d.report.further_check("ismc_boundary")
    assert layer.details["epsilon"] == pytest.approx(1.5 * 800 / 70.0)
    assert d.laws["ismc_boundary"] != derive(Params()).laws["ismc_boundary"]
    monkeypatch.undo()
    monkeypatch.setenv("EMSEAT_CACHE_DIR", str(tmp_path))
    _same(d, derive(Params().with_overrides({"m_s": 70.0}), cache=False))


def test_a_law_changed_by_another_value_keeps_its_own_key(tmp_path, monkeypatch):
    """The ideal-current loops are kept under their law's key: m_s changes the
    boundary layer's law and the H2 / LQG law (designed on the car) only, so the other
    runs find their compiled loops."""
    monkeypatch.setenv("EMSEAT_CACHE_DIR", str(tmp_path))
    a, b = derive(Params()), derive(Params().with_overrides({"m_s": 70.0}))
    assert a.key != b.key
    changed = {r for r in a.laws if a.law_key(r) != b.law_key(r)}
    assert changed == {"ismc_boundary", "h2_lqg"}
    assert dataclasses.replace(a, key=None).law_key("sfc") is None


def test_a_laws_form_is_its_law_with_the_values_as_symbols(tmp_path, monkeypatch):
    """Each law put together from the structure has a form: the structure's law, its
    gains' names and this derivation's values. Its key holds no value (one loop serves
    every m_s) and the form with the values put in is the law."""
    import random
    from emseat_sym.parametric import form_law
    monkeypatch.setenv("EMSEAT_CACHE_DIR", str(tmp_path))
    a, b = derive(Params()), derive(Params().with_overrides({"m_s": 70.0}))
    for run in ("sfc_derived", "ismc_boundary"):
        fa, fb = a.law_form(run), b.law_form(run)
        assert fa.key == fb.key and fa.names == fb.names and fa.run == run
        assert (fa.values != fb.values) == (run == "ismc_boundary")
        law, gains = form_law(fb)
        assert [q.name for q in gains] == list(fb.names)
        values = dict(zip(gains, fb.values))
        rng = random.Random(7)
        for field in ("i_upper", "i_lower", "xi_next"):
            form, baked = getattr(law, field).subs(values), getattr(b.laws[run], field)
            free = sorted(form.free_symbols | baked.free_symbols, key=str)
            at = {q: rng.uniform(0.001, 0.01) for q in free}
            want = float(baked.evalf(subs=at))
            assert float(form.evalf(subs=at)) == pytest.approx(want, rel=1e-12), \
                (run, field)
    assert a.law_form("h2_lqg").key == b.law_form("h2_lqg").key
    assert len(a.law_form("h2_lqg").names) > 300
    assert dataclasses.replace(a, key=None).law_form("sfc") is None
