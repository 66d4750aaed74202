"""``results.schema.json``: a JSON Schema (draft 2020-12) generated from the declared types.

The schema is built by walking the ``TypedDict`` declarations of
:mod:`emseat_sym.io.records` (required and optional keys, value types, ``Optional``,
lists, mappings) and the parameter metadata of :mod:`emseat_sym.params` (the ``config``
part: one object per group, each parameter with its type, unit and allowed range in the
description). Nothing is typed twice: a key added to a declaration appears here.

The design summaries (``derive``) carry more keys than the report reads, so their
objects admit extra keys; every other object is closed.

Examples
--------
>>> s = results_schema()
>>> s["$schema"]
'https://json-schema.org/draft/2020-12/schema'
>>> sorted(s["required"])
['runs']
>>> s["$defs"]["RunCaseMeasures"]["properties"]["acc_rms"]["type"]
'number'
"""

from __future__ import annotations

import typing
from typing import Any, Dict, List, Union

import emseat_sym.io.records as declared
from emseat_sym.params import Params

__all__ = ["SCHEMA_ID", "OPEN_OBJECTS", "results_schema"]

SCHEMA_ID = "https://emseat-sym.invalid/results.schema.json"
"""The ``$id`` of the schema (a name, not a place to fetch it from)."""

OPEN_OBJECTS = frozenset({"DeriveSummary", "DesignSummary", "IsmcSummary"})
"""Declarations that name only the keys the report reads; their objects may hold more."""

_SCALARS = {float: {"type": "number"}, int: {"type": "integer"}, str: {"type": "string"},
            bool: {"type": "boolean"}, type(None): {"type": "null"}}


def _is_typeddict(tp) -> bool:
    return isinstance(tp, type) and issubclass(tp, dict) and hasattr(tp, "__total__")


def _name(td) -> str:
    return td.__name__


def _type_schema(tp, defs: dict) -> dict:
    origin, args = typing.get_origin(tp), typing.get_args(tp)
    if tp is Any:
        return {}
    if tp in _SCALARS:
        return dict(_SCALARS[tp])
    if _is_typeddict(tp):
        name = _name(tp)
        if name not in defs:
            defs[name] = {}  # reserve the name first: declarations may refer to each other
            defs[name] = _object_schema(tp, defs)
        return {"$ref": f"#/$defs/{name}"}
    if origin is Union:
        return {"anyOf": [_type_schema(a, defs) for a in args]}
    if origin in (list, List):
        return {"type": "array", "items": _type_schema(args[0], defs)} if args else \
            {"type": "array"}
    if origin in (dict, Dict):
        return {"type": "object", "additionalProperties": _type_schema(args[1], defs)}
    raise TypeError(f"no JSON Schema for the declared type {tp!r}")


def _object_schema(td, defs: dict) -> dict:
    hints = typing.get_type_hints(td)
    out: dict = {"type": "object"}
    doc = (td.__doc__ or "").strip().split("\n\n")[0]
    if doc and not doc.startswith(("dict(", "A dictionary")):
        out["description"] = " ".join(doc.split())
    props = {}
    for key, tp in hints.items():
        props[key] = _type_schema(tp, defs)
    if td is declared.RunCaseMeasures:
        for key, (what, unit) in declared.MEASURES.items():
            props[key]["description"] = f"{what}, {unit}"
        for key, (what, unit) in declared.actuator_measures().items():   # optional
            props[key] = {"type": "number", "description": f"{what}, {unit}"}
    out["properties"] = props
    required = sorted(td.__required_keys__)
    if required:
        out["required"] = required
    out["additionalProperties"] = _name(td) in OPEN_OBJECTS
    return out


def _config_schema() -> dict:
    groups: dict[str, dict] = {}
    for fi in Params.describe():
        kind = {bool: "boolean", int: "integer", float: "number", str: "string"}.get(
            type(fi.default), None)
        prop = {"type": kind} if kind else {}
        unit = f" ({fi.unit})" if fi.unit and fi.unit != "1" else ""
        prop["description"] = f"{fi.doc}{unit}; allowed {fi.allowed}"
        prop["default"] = fi.default
        groups.setdefault(fi.group, {})[fi.name] = prop
    return {"type": "object", "description": "the parameters of the study, by group",
            "properties": {g: {"type": "object", "properties": props,
                               "additionalProperties": False}
                           for g, props in groups.items()},
            "additionalProperties": False}


def results_schema() -> dict:
    """The JSON Schema of ``results.json``, from :class:`~emseat_sym.io.records.Results`.

    Returns
    -------
    dict
        A draft 2020-12 schema: the top-level ``Results`` object, with every declaration
        it uses under ``$defs`` and the ``config`` part from the parameter metadata.
    """
    defs: dict = {}
    top = _object_schema(declared.Results, defs)
    top["properties"]["config"] = _config_schema()
    return {"$schema": "https://json-schema.org/draft/2020-12/schema", "$id": SCHEMA_ID,
            "title": "emseat_sym study results (results.json)", **top,
            "$defs": dict(sorted(defs.items()))}
