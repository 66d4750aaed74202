"""What ``emseat derive`` prints, kept by content so that a repeat imports no SymPy.

The readable report and the JSON object of the derivation (:mod:`emseat_sym.derivation`)
with the paper's actuator verdict (:func:`~emseat_sym.study.audit.paper_verdict`)
are rendered together once and stored in the content cache
(:class:`~emseat_sym.cache.ContentCache`, kind ``derive_output``) under everything they
depend on: every parameter (the verdict simulates the whole seat), the package's source,
and the Python and package versions. A repeated ``emseat derive`` with the same inputs
prints the stored text, the same bytes the first run printed, without importing SymPy,
python-control, CasADi or NumPy.

Examples
--------
>>> import tempfile
>>> from emseat_sym.params import Params
>>> store = ContentCache(OUTPUT_KIND, root=tempfile.mkdtemp())
>>> _ = store.store(output_key(Params(), store), {"text": "report", "json": "{}"})
>>> derive_output(Params(), store=store), derive_output(Params(), as_json=True, store=store)
('report', '{}')
"""

from __future__ import annotations

import json

from emseat_sym.cache import ContentCache
from emseat_sym.derivation import derivation_dict, derivation_text, derive
from emseat_sym.params import Params
from emseat_sym.toolchain.versions import key_versions

__all__ = ["OUTPUT_KIND", "output_key", "render_output", "derive_output"]

OUTPUT_KIND = "derive_output"
"""Sub-folder of the content cache holding the rendered outputs."""


def output_key(params: Params, store: ContentCache) -> str:
    """The content key of the output for ``params``."""
    return store.key(OUTPUT_KIND, params.to_dict(), key_versions())


def render_output(params: Params) -> dict:
    """``{"text", "json"}``: the report and the JSON object of ``emseat derive`` (without
    the final newline that printing adds)."""
    from emseat_sym.study.audit import paper_verdict
    d = derive(params)
    verdict = paper_verdict(params, derivation=d)
    summary = derivation_dict(d)
    flag = "FEASIBLE" if verdict["feasible"] else "NOT FEASIBLE"
    return {"text": f"{derivation_text(d, summary)}\n\nActuator: {flag} -- {verdict['verdict']}",
            "json": json.dumps({**summary, "actuator": verdict}, indent=2)}


def derive_output(params: Params, as_json: bool = False, cache: bool = True,
                  store: ContentCache | None = None) -> str:
    """The text (or with ``as_json`` the JSON) ``emseat derive`` prints for ``params``.

    With ``cache`` (the default) a stored rendering is returned if there is one, and a
    new one stored; ``store`` names another cache than the default one.
    """
    store = (store or ContentCache(OUTPUT_KIND)) if cache else None
    key = output_key(params, store) if store else None
    hit = store.load(key) if store else None
    if not (isinstance(hit, dict) and isinstance(hit.get("text"), str)
            and isinstance(hit.get("json"), str)):
        hit = render_output(params)
        if store:
            store.store(key, hit)
    return hit["json" if as_json else "text"]
