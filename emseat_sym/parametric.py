"""The derivation's symbolic part once per law structure; a parameter set by substitution.

What the derivation derives symbolically does not depend on the parameters' values:
the equations of motion from Lagrange's equations, the seat's affine form (Eq. 16),
its Lie derivatives, α, β, φ and the Brunovsky form (Eq. 17–24), and each run's current
law (Eq. 27) with its design's gains as symbols
(:mod:`emseat_sym.symbolic.parametric`). :func:`structure` derives these once and keeps
them in the content cache (:class:`~emseat_sym.cache.ContentCache`, kind
:data:`STRUCTURE_KIND`) under the package's source, the tool versions and the kind of
each design; a parameter set then only designs its gains (a few exact pole placements)
and puts them into the laws already derived (:func:`laws_at`).

The result equals the full derivation's (:func:`emseat_sym.derivation.derive` with
``cache=False`` derives everything anew, and the tests compare the two): a design whose
law the template does not give back exactly has its run's law derived anew.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import TYPE_CHECKING

from emseat_sym.cache import ContentCache, memoized
from emseat_sym.control.laws import get_law
from emseat_sym.param_reads import read_values, record_reads, underlying
from emseat_sym.runs import RUNS

if TYPE_CHECKING:   # SymPy is imported where a structure is derived or read
    from emseat_sym.symbolic.linearize import Linearization

__all__ = ["STRUCTURE_KIND", "DESIGNS_KIND", "Structure", "LawForm", "linearizations",
           "structure", "laws_at", "form_law", "kept_designs"]

STRUCTURE_KIND = "derivation_structure"
"""Sub-folder of the content cache holding the derived structures."""

DESIGNS_KIND = "derivation_designs"
"""Sub-folder of the content cache holding designs by the values they were made from."""

_DESIGN_READS_KIND = "derivation_design_reads"


@dataclass(frozen=True)
class Structure:
    """The value-free part of a derivation.

    Attributes
    ----------
    linearization, linearization_upper : Linearization
        Of the seat with the lower and with the upper magnet.
    templates : dict of str to LawTemplate
        Each design's law with its gains as symbols, by :attr:`~emseat_sym.runs.Run.design`
        key (the designs of a kind without a template are left out).
    laws : dict of str to ControllerLaw
        Each run's current law with its design's gains, and the target fraction, as
        symbols (the runs whose law cannot be so derived are left out).
    key : str
        Its content key.
    """

    linearization: Linearization
    linearization_upper: Linearization
    templates: dict
    laws: dict
    key: str = ""


def linearizations() -> tuple:
    """The seat's feedback linearization with the lower and with the upper magnet."""
    from emseat_sym.symbolic.linearize import feedback_linearize
    from emseat_sym.symbolic.model import seat_subsystem
    return (feedback_linearize(seat_subsystem("lower")),
            feedback_linearize(seat_subsystem("upper")))


def _derive_structure(kinds: dict, found: dict) -> Structure:
    """The structure for designs of ``kinds`` (key → class name); ``found`` holds one
    design of each key, whose values are not used."""
    from emseat_sym.symbolic.parametric import RATIO, template_of
    lin, lin_up = linearizations()
    templates = {k: t for k, t in ((k, template_of(d)) for k, d in found.items())
                 if t is not None}
    stand_ins = {k: t.stand_in() for k, t in templates.items()}
    laws = {}
    for run in RUNS.values():
        try:
            laws[run.name] = get_law(run.law).current_law(run, stand_ins, RATIO, lin)
        except (KeyError, AttributeError):      # a design without a template
            continue
    return Structure(lin, lin_up, templates, laws)


def structure(found: dict, code_key: str, root=None) -> Structure:
    """The structure of the derivation whose designs are ``found``, from the content
    cache (folder ``root``) or derived and stored there.

    ``code_key`` names the package's source and the tool versions; with the kind of
    each design it is the entry's key: the values of the designs are not part of it.
    """
    from emseat_sym.symbolic.parametric import kind_of
    kinds = {k: kind_of(d) for k, d in sorted(found.items())}
    store = ContentCache(STRUCTURE_KIND, root=root)
    key = store.key(code_key, kinds)
    hit = store.load(key)
    if isinstance(hit, Structure) and hit.key == key:
        return hit
    out = dataclasses.replace(_derive_structure(kinds, found), key=key)
    store.store(key, out)
    return out


LAWS_KIND = "derivation_laws"
"""Sub-folder of the content cache holding the laws at given gains."""


@dataclass(frozen=True)
class LawForm:
    """A run's law with its gains as symbols, and the values one design gives them.

    A loop built from the form (:func:`form_law`, with the gains as inputs,
    :func:`~emseat_sym.backends.closed_loop.closed_loop`) serves every design of the
    same structure: :attr:`key` names the structure, the run and the gains, never their
    values. Read without SymPy.

    Attributes
    ----------
    structure : str
        The :class:`Structure`'s key, under which its laws are kept.
    run : str
    key : str
        The content key of the form.
    names : tuple of str
        The gains' symbols, in the order the loop takes them.
    values : tuple of float
        Their values for this design, in that order.
    """

    structure: str
    run: str
    key: str
    names: tuple
    values: tuple


def form_law(form: LawForm, root=None) -> tuple | None:
    """``(law, gains)``: the structure's law of ``form.run`` with its gains as symbols
    (from the content cache, folder ``root``) and those symbols in the form's order;
    None when the structure is no longer kept there."""
    from emseat_sym.symbolic.parametric import law_symbols
    s = ContentCache(STRUCTURE_KIND, root=root).load(form.structure)
    if not isinstance(s, Structure) or s.key != form.structure or form.run not in s.laws:
        return None
    law = s.laws[form.run]
    by_name = {q.name: q for q in law_symbols(law)}
    if not set(form.names) <= by_name.keys():
        return None
    return law, tuple(by_name[n] for n in form.names)


def laws_at(s: Structure, found: dict, ratio, root=None, keys: dict | None = None,
            forms: dict | None = None) -> dict:
    """Each run's current law at the designs ``found`` and the target fraction
    ``ratio``: the structure's law with the gains put in, or, for a run whose design's
    law its template does not give back, derived anew.

    With ``root`` each law with its gains put in is kept in that cache folder under the
    structure's key, the run and the gains' exact values (putting them in re-evaluates
    the laws' absolute values, which is most of what it costs). ``keys``, if given,
    receives the content key of each law so made (of the structure's law and the values
    put in). ``forms``, if given, receives the :class:`LawForm` of each of those laws.
    """
    import sympy as sp
    from emseat_sym.symbolic.design import exact
    from emseat_sym.symbolic.parametric import RATIO, gains_of, law_symbols, law_with_gains
    fraction = exact(ratio)
    store = ContentCache(LAWS_KIND, root=root) if root is not None and s.key else None
    laws = {}
    for run in RUNS.values():
        values = {RATIO: fraction}
        template = s.templates.get(run.design)
        design = found.get(run.design)
        gains = None if template is None else gains_of(template, design)
        if run.name in s.laws and (template is None or gains is not None):
            values.update(gains or {})
            law = s.laws[run.name]
            present = law_symbols(law)
            used = {q: v for q, v in values.items() if q in present}
            parts = (s.key, run.name, sorted((q.name, sp.srepr(v)) for q, v in used.items()))
            if keys is not None and s.key:
                keys[run.name] = ContentCache.key(LAWS_KIND, parts)
            if forms is not None and s.key:
                names = tuple(sorted(q.name for q in used))
                by_name = {q.name: v for q, v in used.items()}
                try:        # (a value that is not a number leaves the law without one)
                    values = tuple(float(by_name[n]) for n in names)
                except TypeError:
                    values = None
                if values is not None and len(set(names)) == len(names):
                    forms[run.name] = LawForm(
                        s.key, run.name,
                        ContentCache.key("law_form", (s.key, run.name, names)), names,
                        values)

            def put(law=law, used=used, template=template, design=design):
                # the design's own expressions are the template's at its values
                memo = {} if template is None else template.seed(design)
                return law_with_gains(law, used, memo)
            laws[run.name] = (put() if store is None else
                              memoized(LAWS_KIND, parts, put, root=root))
        else:
            laws[run.name] = get_law(run.law).current_law(run, found, ratio,
                                                          s.linearization)
    return laws


def kept_designs(name: str, build, p, code_key: str, root=None) -> dict:
    """``build(p)``, a dict of designs, kept in the content cache (folder ``root``)
    under ``name``, the code and the values of the parameters it read.

    The names ``build`` reads are noted when it runs and kept beside (they only grow),
    and each is read through ``p``, so that a recording view
    (:func:`~emseat_sym.param_reads.record_reads`) notes them also when the designs are
    found. As for the derivation's key, equal values of the names read give the same
    designs: code that reads the same values takes the same steps.
    """
    reads_store = ContentCache(_DESIGN_READS_KIND, root=root)
    store = ContentCache(DESIGNS_KIND, root=root)
    reads_key = reads_store.key(code_key, name)
    known = reads_store.load(reads_key)
    if isinstance(known, frozenset):         # (empty: the designs read no parameter)
        hit = store.load(store.key(code_key, name, read_values(p, known)))
        if isinstance(hit, dict):
            return hit
    else:
        known = None
    out, reads = record_reads(build, underlying(p))
    names = (known or frozenset()) | reads
    values = read_values(p, names)
    if names != known:
        reads_store.store(reads_key, names)
    store.store(store.key(code_key, name, values), out)
    return out
