"""Stages 1–4 end to end: model → linearize → design → verify, as one result.

:func:`derive` is what ``emseat derive`` prints and what the simulation stage builds its
controllers from; :func:`derivation_dict` is its machine-readable form (the JSON of
``emseat derive --json``) and :func:`derivation_text` the readable one.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import TYPE_CHECKING

from emseat_sym.cache import ContentCache, default_cache_dir, memoized
from emseat_sym.control.laws import LAWS, get_law
from emseat_sym.errors import ParameterError
from emseat_sym.param_reads import record_reads
from emseat_sym.parametric import form_law, kept_designs, laws_at, linearizations, structure
from emseat_sym.params import Params, as_params
from emseat_sym.progress import finite_or_none
from emseat_sym.runs import DERIVED_GAINS, LAW_ISMC, LAW_SFC, PAPER_GAINS, RUNS, Run, find_run
from emseat_sym.toolchain.versions import key_versions

if TYPE_CHECKING:   # SymPy is imported where a derivation is made or read, python-control
    # only when a verification really runs
    from emseat_sym.symbolic.design import IsmcDesign, StateFeedbackDesign
    from emseat_sym.symbolic.laws import ControllerLaw
    from emseat_sym.symbolic.linearize import Linearization
    from emseat_sym.verify import SpecReport

__all__ = ["Derivation", "DeferredDerivation", "derive", "derivation_key", "law_of_run",
           "derivation_dict", "derivation_text"]


@dataclass(frozen=True)
class Derivation:
    """The symbolic pipeline's result for one parameter set.

    Attributes
    ----------
    params : Params
    linearization : Linearization
        Of the seat with the lower magnet (the paper's form, F > 0).
    linearization_upper : Linearization
        The same with the upper magnet (g of opposite sign).
    derived, paper : StateFeedbackDesign
        From the chosen ζ, ωn, and from the gains printed in Eq. 34.
    ismc : IsmcDesign
    report : SpecReport
    laws : dict of str to ControllerLaw
        The current law of every run of :data:`emseat_sym.runs.RUNS`, by run name.
    key : str or None
        The content key of everything the derivation depends on (:func:`derive`); what
        is built from it alone (the compiled closed loops, the printed summary) is cached
        under it. None when unknown: a derivation changed by hand must drop it
        (``dataclasses.replace(d, laws=..., key=None)``).

    A derivation found in the cache is returned by :func:`derive` with its parameters
    and key only, and reads the rest from the cache on first use (a
    :class:`DeferredDerivation`), so a process that needs only what is cached under the
    key never imports SymPy.
    """

    params: Params
    linearization: Linearization
    linearization_upper: Linearization
    derived: StateFeedbackDesign
    paper: StateFeedbackDesign
    ismc: IsmcDesign
    report: SpecReport
    laws: dict
    key: str | None = None

    def law_key(self, run: str) -> str | None:
        """The content key of the current law of ``run`` alone (its expressions, the
        package's source), or :attr:`key` where that is not known; None without a key.

        What is built from that law alone (its printed strings; an ideal-current closed
        loop of a law without a form, :meth:`law_form`) is kept under it, so a parameter
        that changes other laws only finds it. Read from the cache without SymPy.
        """
        if self.key is None:
            return None
        keys = ContentCache(_LAW_KEYS_KIND, root=self.__dict__.get("_root")).load(self.key)
        return keys.get(run, self.key) if isinstance(keys, dict) else self.key

    def law_form(self, run: str):
        """The :class:`~emseat_sym.parametric.LawForm` of ``run``'s law (the structure's
        law, this derivation's values of its gains), or None where its law was not put
        together from the structure or the key is not :func:`derive`'s (a derivation
        changed by hand). Read without SymPy; derived again where the cache lost it but
        kept the derivation, so that what runs never depends on what the cache kept."""
        root = self.__dict__.get("_root")
        forms = None if self.key is None else ContentCache(_LAW_FORMS_KIND,
                                                           root=root).load(self.key)
        if forms is None and self.key is not None and ContentCache(
                "derivation", root=root).path(self.key).is_file():
            _fresh(self.params, root or str(default_cache_dir()), store=True)
            forms = ContentCache(_LAW_FORMS_KIND, root=root).load(self.key)
        return forms.get(run) if isinstance(forms, dict) else None

    def form_law(self, run: str) -> tuple | None:
        """``(law, gains)``: the structure's law of ``run`` with the gains of
        :meth:`law_form` as symbols, in its order (SymPy; the structure derived again
        where the cache lost it); None without a form."""
        form, root = self.law_form(run), self.__dict__.get("_root")
        found = None if form is None else form_law(form, root)
        if form is not None and found is None:
            _fresh(self.params, root or str(default_cache_dir()), store=True)
            found = form_law(form, root)
            if found is None:
                raise ParameterError(f"the form of {run!r} is not its structure's law; "
                                     "clear the cache folder (EMSEAT_CACHE_DIR)")
        return found


class DeferredDerivation(Derivation):
    """A cached :class:`Derivation` known by its parameters and key, loaded on first use.

    Reading any other field loads the stored derivation from the cache folder it was
    found in (deriving it again if the entry turns out to be damaged or gone) and keeps
    its fields; the values equal those of the derivation :func:`derive` made.
    """

    def __init__(self, params: Params, key: str, **fields):
        # (with every other field, as dataclasses.replace passes them: then complete)
        for name, value in {"params": params, "key": key, **fields}.items():
            object.__setattr__(self, name, value)

    def __getattr__(self, name: str):
        if name not in _LOADED_FIELDS:
            raise AttributeError(name)
        full = _load_or_derive(self.params, self.key, self.__dict__.get("_root"))
        for f in _LOADED_FIELDS:
            object.__setattr__(self, f, getattr(full, f))
        return getattr(full, name)

    def __reduce__(self):
        if _LOADED_FIELDS <= self.__dict__.keys():   # loaded, or made whole by replace
            return Derivation, tuple(getattr(self, f.name) for f in dataclasses.fields(self))
        return _deferred, (self.params, self.key, self.__dict__.get("_root"))

    def __eq__(self, other):
        if not isinstance(other, Derivation):
            return NotImplemented
        return all(getattr(self, f.name) == getattr(other, f.name)
                   for f in dataclasses.fields(Derivation))

    __hash__ = Derivation.__hash__


_LOADED_FIELDS = frozenset(f.name for f in dataclasses.fields(Derivation)) - {"params", "key"}


def _deferred(params: Params, key: str, root: str | None) -> DeferredDerivation:
    d = DeferredDerivation(params, key)
    object.__setattr__(d, "_root", root)
    return d


def derive(params: Params | None = None, cache: bool = True) -> Derivation:
    """Run model → linearize → design → verify for ``params`` (defaults: the paper's).

    The result depends only on the parameters the derivation reads, the package's source
    and the SymPy and python-control versions (:func:`derivation_key`); with ``cache``
    it is kept on disk under that content key (:class:`~emseat_sym.cache.ContentCache`),
    and a second call with the same inputs returns a :class:`DeferredDerivation` that
    loads it when first read instead of deriving again. The loaded result equals the
    derived one.

    A derivation with ``cache`` puts the parameters' values into the symbolic structure
    derived once for this code (:mod:`emseat_sym.parametric`) and keeps each
    python-control check by its numeric inputs; without ``cache`` everything is
    derived and checked anew, with the same result.
    """
    p = as_params(params)
    root = str(default_cache_dir())
    if not cache:
        return _fresh(p, root, store=False)
    names = _known_reads(root)
    if names:
        key = _key_of(p, names)
        if ContentCache("derivation", root=root).path(key).is_file():
            return _deferred(p, key, root)
    return _fresh(p, root, store=True)


def _load_or_derive(p: Params, key: str, root: str | None = None) -> Derivation:
    """The derivation stored under ``key`` (in cache folder ``root``, default the user
    cache) with parameters ``p``; derived and stored if the entry is missing or damaged."""
    hit = ContentCache("derivation", root=root).load(key)
    if isinstance(hit, Derivation) and hit.key == key:
        return dataclasses.replace(hit, params=p)
    return _fresh(p, str(default_cache_dir()) if root is None else root, store=True)


def _numeric_failures() -> tuple:
    """What a design raises when the values leave it without a finite solution."""
    import numpy as np
    out = [np.linalg.LinAlgError, ZeroDivisionError, OverflowError, FloatingPointError]
    try:
        from mpmath.libmp.libhyper import NoConvergence
        out.append(NoConvergence)
    except ImportError:                                      # pragma: no cover
        pass
    return tuple(out)


def _fresh(p: Params, root: str, store: bool) -> Derivation:
    """Derive for ``p``, noting the parameters read; with ``store``, keep the result and
    the names read in the cache folder ``root``."""
    try:
        d, reads = record_reads(_derive if store else _derive_full, p)
    except Exception as exc:
        if not isinstance(exc, _numeric_failures()):
            raise
        # Values far outside the plausible ranges (accepted with allow_implausible) can
        # leave a design without a finite solution: say so in one line.
        raise ParameterError(
            f"the controllers cannot be designed and verified for these values "
            f"({type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else 'no detail'}); "
            f"bring the design parameters back towards their plausible ranges "
            f"(emseat params lists them)") from None
    names = _known_reads(root) | reads
    made = d.__dict__.get("_law_keys", {})
    forms = d.__dict__.get("_law_forms", {})
    d = dataclasses.replace(d, params=p, key=_key_of(p, names))
    _READS_SEEN[(root, _code_key())] = names
    if store:
        if names != _stored_reads(root):      # (only grows: written when it does)
            ContentCache(_READS_KIND, root=root).store(_code_key(), names)
        ContentCache("derivation", root=root).store(d.key, d)
        ContentCache(_LAW_KEYS_KIND, root=root).store(d.key, _law_keys(d.laws, made))
        ContentCache(_LAW_FORMS_KIND, root=root).store(d.key, forms)
    return d


_LAW_KEYS_KIND = "derivation_law_keys"
_LAW_FORMS_KIND = "derivation_law_forms"


def _law_keys(laws: dict, made: dict) -> dict:
    """Each law's content key: from ``made`` (the keys of the laws put together from the
    structure, :func:`~emseat_sym.parametric.laws_at`), else the SymPy form of every
    field."""
    def printed(law):
        import sympy as sp
        return ContentCache.key("law", [(f.name, sp.srepr(getattr(law, f.name)))
                                        for f in dataclasses.fields(law)])
    return {name: made.get(name) or printed(law) for name, law in laws.items()}


def derivation_key(params: Params) -> str:
    """The content key of :func:`derive`'s result for ``params``.

    The key covers the package's source, the tool versions and the values of exactly
    the parameters a derivation by this code reads: those are noted while it derives
    (:func:`~emseat_sym.param_reads.record_reads`) and kept in the cache folder beside
    the derivations, so a parameter no design reads (the road, the simulation settings)
    leaves the key as it is, and one a design starts to read is in the key from its
    first derivation on. Before this code has derived anything, the key derives once.

    A key is only ever matched by a derivation hashed with the same names, and a stored
    one was derived reading no others: with equal values there, a derivation reads the
    same values in the same order and gives the same result.
    """
    root = str(default_cache_dir())
    names = _known_reads(root)
    return _key_of(params, names) if names else _fresh(params, root, store=True).key


_READS_KIND = "derivation_reads"
_READS_SEEN: dict = {}
"""The names read by this process's derivations, by cache folder and code key."""


def _code_key() -> str:
    """The part of the key that is not a parameter: the package's source and the tools."""
    return ContentCache.key("derivation", _tool_versions())


def _stored_reads(root: str) -> frozenset:
    """The parameters the derivations by this code read, as kept in ``root``."""
    stored = ContentCache(_READS_KIND, root=root).load(_code_key())
    return stored if isinstance(stored, frozenset) else frozenset()


def _known_reads(root: str) -> frozenset:
    """The parameters the derivations by this code read, as far as is known (in
    ``root`` or in this process)."""
    return _stored_reads(root) | _READS_SEEN.get((root, _code_key()), frozenset())


def _key_of(p: Params, names) -> str:
    return ContentCache.key(_code_key(), {n: p.value(n) for n in sorted(names)})


def _tool_versions() -> dict:
    """The versions a derivation depends on: Python, SymPy and python-control (read
    without importing either, :func:`~emseat_sym.toolchain.versions.tool_versions`)."""
    return key_versions(("sympy", "control"))


def _extra_designs(p: Params, keep=None) -> dict:
    """The designs the law families bring (:meth:`LawFamily.designs
    <emseat_sym.control.laws.base.LawFamily.designs>`), by :attr:`Run.design` key;
    ``keep`` as for :func:`_designs`."""
    out: dict = {}
    for family in LAWS.values():
        out.update(keep(f"family.{family.name}", family.designs) if keep else
                   family.designs(p))
    return out


def _designs(p: Params, keep=None) -> dict:
    """Every design for ``p`` by :attr:`Run.design` key: the state feedback from the
    chosen ζ, ωn and from the printed gains, the integral sliding mode and those the law
    families bring. ``keep(name, build)`` returns ``build(p)``, perhaps kept
    (:func:`~emseat_sym.parametric.kept_designs`); by default each is made."""
    from emseat_sym.symbolic.design import (integral_sliding_mode, state_feedback,
                                            state_feedback_from_gains)
    given = keep
    keep = keep or (lambda name, build: build(p))

    def derived(q):
        c = q.control
        return {DERIVED_GAINS: state_feedback(c.zeta, c.wn, name=DERIVED_GAINS)}

    def paper(q):
        c = q.control
        return {PAPER_GAINS: state_feedback_from_gains(c.paper_k1, c.paper_k2, c.paper_L,
                                                       name=PAPER_GAINS)}

    def sliding_mode(q):
        c = q.control
        pole = complex(c.ismc_pole_re, c.ismc_pole_im)
        return {"sliding_mode": integral_sliding_mode((pole, pole.conjugate()), c.epsilon,
                                                      c.lam)}
    return {**keep(DERIVED_GAINS, derived), **keep(PAPER_GAINS, paper),
            **keep("sliding_mode", sliding_mode),
            **_extra_designs(p, given)}


def _derive(p: Params) -> Derivation:
    """The derivation for ``p`` from the structure derived once for this code
    (:mod:`emseat_sym.parametric`): the designs' values put into the laws, and the
    python-control checks kept by their numeric inputs, in the default cache folder."""
    from emseat_sym.verify import checks_kept_in
    root, code = str(default_cache_dir()), _code_key()
    designs = _designs(p, lambda name, build: kept_designs(name, build, p, code, root))
    s = structure(designs, code, root=root)
    keys: dict = {}
    forms: dict = {}
    laws = laws_at(s, designs, p.control.ratio, root=root, keys=keys, forms=forms)
    with checks_kept_in(root):
        d = _verified(p, designs, laws, s.linearization, s.linearization_upper)
    object.__setattr__(d, "_law_keys", keys)    # not fields: replace() drops them
    object.__setattr__(d, "_law_forms", forms)
    return d


def _derive_full(p: Params) -> Derivation:
    """The derivation for ``p`` with everything derived and checked anew: the reference
    :func:`_derive` equals."""
    lin, lin_up = linearizations()
    designs = _designs(p)
    laws = {run.name: law_of_run(run, designs, p.control.ratio, lin) for run in RUNS.values()}
    return _verified(p, designs, laws, lin, lin_up)


def _verified(p: Params, designs: dict, laws: dict, lin, lin_up) -> Derivation:
    from emseat_sym.symbolic.design import Specs
    from emseat_sym.verify import verify
    c = p.control
    specs = Specs(c.overshoot_max, c.peak_time_max)
    derived, paper, sm = designs[DERIVED_GAINS], designs[PAPER_GAINS], designs["sliding_mode"]
    further = _further_checks(p, designs, laws, lin, specs)
    report = verify(lin, [derived, paper], sm, specs, further=further)
    return Derivation(params=p, linearization=lin, linearization_upper=lin_up,
                      derived=derived, paper=paper, ismc=sm, report=report, laws=laws)


def _further_checks(p: Params, designs, laws, lin: Linearization, specs) -> tuple:
    """The python-control checks the law families give of their runs' designs beyond
    :func:`~emseat_sym.verify.verify`'s (:mod:`emseat_sym.verify_extra`), in run order."""
    checks = (get_law(r.law).check(r, p, designs, laws, lin, specs) for r in RUNS.values())
    return tuple(c for c in checks if c is not None)


def law_of_run(run: Run, designs, ratio, lin: Linearization) -> ControllerLaw:
    """The current law of registry entry ``run`` from the derivation's ``designs``: its
    law family's (:data:`emseat_sym.control.laws.LAWS`).

    ``designs`` maps :attr:`Run.design` keys (``paper``, ``derived``, ``sliding_mode``, …)
    to designs whose ``law`` is v in the z-coordinates.
    """
    return get_law(run.law).current_law(run, designs, ratio, lin)


def _pairs(poles):
    return [[float(complex(q).real), float(complex(q).imag)] for q in poles]


def _num(M):
    import sympy as sp
    return [[float(v) for v in row] for row in sp.Matrix(M).tolist()]


def _current_law_text(d: Derivation, run: str) -> dict:
    """:func:`_current_law_strings` of ``run``'s law, kept under the law's own key (a
    value that changes other laws only finds it)."""
    key = d.law_key(run)
    return memoized("derivation_summary", None if key is None else ("current_law", key),
                    lambda: _current_law_strings(d.laws[run]))


def _current_law_strings(law) -> dict:
    """Eq. 27 as derived, with the force and the gaps shown by name."""
    from emseat_sym.symbolic.model import display_names, gaps
    from emseat_sym.symbolic.symbols import DISPLAY
    F = DISPLAY["F"]
    g = gaps()
    named = {g["lower"]: DISPLAY["delta_d"], g["upper"]: DISPLAY["delta_u"]}
    return {"force": str(display_names(law.force)),
            "i_lower": str(law.i_lower.subs(law.force, F).subs(named)),
            "i_upper": str(law.i_upper.subs(law.force, F).subs(named))}


def derivation_dict(d: Derivation) -> dict:
    """Machine-readable summary (the ``emseat derive --json`` object).

    Expression strings use the names ``x1, x2, z_c, dz_c, m_s, k_s, c_s, K, delta`` and
    parse with :func:`sympy.sympify`. A derivation with a :attr:`Derivation.key` has its
    summary kept in the content cache under that key (printing the expressions takes
    SymPy seconds); the stored summary equals the printed one.
    """
    store = ContentCache("derivation_summary") if d.key else None
    key = store.key("summary", d.key) if store else None
    hit = store.load(key) if store else None
    if isinstance(hit, dict):
        return hit
    summary = _summary(d)
    if store:
        store.store(key, summary)
    return summary


def _summary(d: Derivation) -> dict:
    from emseat_sym.symbolic.design import second_order_poles
    from emseat_sym.verify_extra import loop_check_dict
    rep, p = d.report, d.params
    designs = []
    for chk in rep.designs:
        designs.append({
            "name": chk.name, "zeta": chk.zeta, "wn": chk.wn, "poles": _pairs(chk.poles),
            "k": list(chk.k), "L": chk.L,
            "overshoot": chk.step.overshoot, "peak_time": finite_or_none(chk.step.peak_time),
            "overshoot_analytic": chk.step.overshoot_analytic,
            "peak_time_analytic": finite_or_none(chk.step.peak_time_analytic),
            "place_k": list(chk.place_k), "acker_k": list(chk.acker_k),
            "gains_agree": chk.gains_agree,
            "static_gain": chk.step.static_gain,
            "meets_overshoot": chk.meets_overshoot, "meets_peak_time": chk.meets_peak_time,
            "meets_static_error": chk.meets_static_error,
            "meets_specs": chk.meets_specs,
        })
    im = rep.ismc
    stated = second_order_poles(p.control.zeta, p.control.wn)
    return {
        **_structure_strings(d)["summary"],
        "controllability_rank": rep.controllability_rank,
        "observability_rank": rep.observability_rank,
        "specs": {"overshoot_max": rep.specs.overshoot_max,
                  "peak_time_max": rep.specs.peak_time_max},
        "zeta_min": rep.zeta_min,
        "wn_min": rep.wn_min,
        "chosen": {"zeta": p.control.zeta, "wn": p.control.wn, "poles": _pairs(stated)},
        "designs": designs,
        LAW_ISMC: {
            "poles": _pairs(im.poles), "c0": im.c0, "c1": im.c1, "epsilon": im.epsilon,
            "lambda": im.lam, "closed_loop_poles": _pairs(im.closed_loop_poles),
            "zeta": im.zeta, "wn": im.wn,
            "overshoot": im.step.overshoot, "peak_time": finite_or_none(im.step.peak_time),
            "overshoot_analytic": im.step.overshoot_analytic,
            "peak_time_analytic": finite_or_none(im.step.peak_time_analytic),
            "static_gain": im.step.static_gain,
            "meets_overshoot": im.meets_overshoot, "meets_peak_time": im.meets_peak_time,
            "meets_static_error": im.meets_static_error,
            "meets_specs": im.meets_specs,
            "surface": str(d.ismc.surface), "law": str(d.ismc.law),
        },
        "current_law": _current_law_text(d, find_run(LAW_SFC, DERIVED_GAINS).name),
        "extra_designs": [loop_check_dict(chk) for chk in rep.further],
    }


def _structure_strings(d: Derivation) -> dict:
    """What the linearizations alone give to the summary (``summary``) and to the text
    (``f``, ``g``: the affine form). A derivation with a key has this code's
    linearizations, which no value changes: their strings are kept under the code's key."""
    def strings():
        from emseat_sym.symbolic.model import display_names
        lin, up = d.linearization, d.linearization_upper
        return {"summary": {
            "relative_degree": lin.relative_degree,
            "singular_set": str(display_names(lin.degree.singular_set)),
            "lie_derivatives": {k: str(display_names(v))
                                for k, v in lin.lie_derivatives.items()},
            "alpha": str(display_names(lin.alpha)),
            "beta": str(display_names(lin.beta)),
            "alpha_upper": str(display_names(up.alpha)),
            "beta_upper": str(display_names(up.beta)),
            "phi": [str(display_names(e)) for e in lin.phi],
            "brunovsky": {"A": _num(lin.A), "B": _num(lin.B), "C": _num(lin.C)},
            "brunovsky_proven": lin.proven},
            "f": [str(display_names(e)) for e in lin.system.f],
            "g": [str(display_names(e)) for e in lin.system.g]}
    return memoized("derivation_summary", ("structure", _code_key()) if d.key else None,
                    strings)


def _seconds(x) -> str:
    """A peak time for the text report; None where the response has no peak."""
    return "none (no overshoot)" if x is None else f"{x:.4f} s"


def _yes(b: bool) -> str:
    return "meets" if b else "FAILS"


def derivation_text(d: Derivation, summary: dict | None = None) -> str:
    """A readable report of the derivation and the verdicts.

    ``summary`` is ``derivation_dict(d)`` if the caller has it already.
    """
    from emseat_sym.verify_extra import loop_check_lines
    j = derivation_dict(d) if summary is None else summary
    lie = j["lie_derivatives"]
    affine = _structure_strings(d)
    lines = [
        "emseat_sym — seat subsystem, feedback linearization and controller design",
        "",
        "Affine form (Eq. 16), lower magnet active (F > 0, delta = delta_d):",
        f"  f(x) = [{', '.join(affine['f'])}]",
        f"  g(x) = [{', '.join(affine['g'])}]",
        "  h(x) = x1,  u = i^2",
        "",
        "Lie derivatives (Eq. 17):",
        *(f"  {k:7s} = {v}" for k, v in lie.items()),
        f"Relative degree r = {j['relative_degree']} (not defined where {j['singular_set']})",
        f"  alpha(x) = {j['alpha']}",
        f"  beta(x)  = {j['beta']}",
        f"  phi(x)   = [{', '.join(j['phi'])}]",
        f"  Brunovsky A = {j['brunovsky']['A']}, B = {j['brunovsky']['B']}, "
        f"C = {j['brunovsky']['C']}",
        f"  z' = A z + B v holds symbolically: {j['brunovsky_proven']}",
        f"  rank ctrb = {j['controllability_rank']}, rank obsv = {j['observability_rank']}",
        "",
        f"Specs: overshoot <= {100 * j['specs']['overshoot_max']:g} %, "
        f"peak time <= {j['specs']['peak_time_max']:g} s  ->  zeta >= {j['zeta_min']:.4f}, "
        f"wn >= {j['wn_min']:.2f} rad/s (Eq. 29)",
        f"Chosen zeta = {j['chosen']['zeta']:g}, wn = {j['chosen']['wn']:g} -> poles "
        + ", ".join(f"{re:.4g}{im:+.4g}j" for re, im in j["chosen"]["poles"]),
        "",
        "State-feedback designs (v = L y_d - k1 z1 - k2 z2):",
    ]
    for ds in j["designs"]:
        poles = ", ".join(f"{re:.4g}{im:+.4g}j" for re, im in ds["poles"])
        lines += [
            f"  {ds['name']:8s} k = [{ds['k'][0]:.6g}, {ds['k'][1]:.6g}], L = {ds['L']:.6g}, "
            f"poles {poles}, zeta = {ds['zeta']:.4f}, wn = {ds['wn']:.4f}",
            f"           overshoot {100 * ds['overshoot']:.3f} % ({_yes(ds['meets_overshoot'])}),"
            f" peak time {_seconds(ds['peak_time'])} ({_yes(ds['meets_peak_time'])}), "
            f"static gain {ds['static_gain']:.6g} ({_yes(ds['meets_static_error'])}); "
            f"place/acker agree: {ds['gains_agree']}",
        ]
    im = j[LAW_ISMC]
    lines += [
        "",
        f"Integral sliding mode: s = {im['surface']}",
        f"  c0 = {im['c0']:g}, c1 = {im['c1']:g}, epsilon = {im['epsilon']:g}, "
        f"lambda = {im['lambda']:g}",
        f"  v = {im['law']}",
        "  closed-loop poles (linear part): "
        + ", ".join(f"{re:.4g}{imag:+.4g}j" for re, imag in im["closed_loop_poles"]),
        f"  overshoot {100 * im['overshoot']:.3f} % ({_yes(im['meets_overshoot'])}), "
        f"peak time {_seconds(im['peak_time'])} ({_yes(im['meets_peak_time'])}), "
        f"static gain {im['static_gain']:.6g} ({_yes(im['meets_static_error'])})",
        "",
        f"Current law (Eq. 27): F = {j['current_law']['force']}",
        f"  {j['current_law']['i_lower']};  {j['current_law']['i_upper']}",
    ]
    if j.get("extra_designs"):
        lines += ["", "Further designs (linear loops, python-control):"]
        for chk in j["extra_designs"]:
            lines += loop_check_lines(chk)
    return "\n".join(lines)
