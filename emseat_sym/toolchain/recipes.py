"""Compiled objects found by what they are built from, without building the function.

:func:`~emseat_sym.toolchain.build.build_functions` names an object by the bytes of its C,
so finding a cached object still means building the CasADi function and printing its C
(for a closed loop, seconds of SymPy → CasADi → ``mapaccum`` work). A :class:`Recipe`
names a function by its inputs instead: ``parts`` says everything that determines the
function (for a closed loop the derivation's content key, the run, the step, the chunk
and the unrolling), and ``make`` builds it when needed. :func:`build_recipes` keeps, per
cache folder, a small index from the recipe's key to the object the recipe gave last
time, and loads that object directly when it is still there and matches its recorded
SHA-256. The key also holds CasADi's version, the compiler's identity and the flags, so a
changed toolchain never finds an old entry; an entry that does not lead to a good object
is ignored and the function built as before.

Examples
--------
>>> import casadi, tempfile, warnings
>>> from emseat_sym.toolchain.objects import CompilerWarning
>>> def make():
...     x = casadi.SX.sym("x")
...     return casadi.Function("thrice", [x], [3 * x])
>>> cache = tempfile.mkdtemp()
>>> with warnings.catch_warnings():
...     warnings.simplefilter("ignore", CompilerWarning)
...     first, = build_recipes([Recipe({"k": 3}, make)], cache_dir=cache)
...     again, = build_recipes([Recipe({"k": 3}, make)], cache_dir=cache)
>>> float(again(2.0)), again.so_path == first.so_path
(6.0, True)
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from emseat_sym._atomic import atomic_write_bytes
from emseat_sym.errors import CodegenError
from emseat_sym.toolchain.build import BuiltFunction, build_functions, load_external
from emseat_sym.toolchain.cache import prepare_cache_dir
from emseat_sym.toolchain.compiler import (DEFAULT_CFLAGS, LINK_LIBS, compiler_identity,
                                           find_compiler)
from emseat_sym.toolchain.objects import verify_object
from emseat_sym.toolchain.versions import package_version

__all__ = ["Recipe", "recipe_key", "build_recipes", "find_object", "keep_object",
           "INDEX_DIR"]

INDEX_DIR = "recipes"
"""Sub-folder of the object cache holding the recipe index, one JSON file per key."""


@dataclass(frozen=True)
class Recipe:
    """How to build one function, and what determines it.

    Attributes
    ----------
    parts : mapping or None
        JSON-serialisable inputs that fully determine the function built by ``make``
        (None: not known, always build).
    make : callable
        Builds the ``casadi.Function``.
    """

    parts: Mapping[str, Any] | None
    make: Callable[[], Any]


def recipe_key(parts: Mapping[str, Any], flags: Sequence[str], command: Sequence[str],
               identity: str) -> str:
    """SHA-256 of the recipe's ``parts``, CasADi's version and the compiler and its flags."""
    text = json.dumps({"parts": parts, "casadi": package_version("casadi"),
                       "flags": list(flags), "libs": list(LINK_LIBS),
                       "command": list(command), "identity": identity},
                      sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()


def build_recipes(recipes: Sequence[Recipe], *, cache_dir: str | os.PathLike | None = None,
                  flags: Sequence[str] | None = None) -> list[BuiltFunction]:
    """:func:`~emseat_sym.toolchain.build.build_functions` of ``recipes``, the functions
    of those the index knows loaded from their objects without being built.

    The others are built (one after another, compiled side by side) and recorded in the
    index. Without a C compiler every function is built and left to CasADi's VM, as
    :func:`~emseat_sym.toolchain.build.build_functions` does.

    Returns
    -------
    list of BuiltFunction
        One per recipe, in order; a loaded one is what building it would give (the same
        object, entry point and source hash).
    """
    cache = prepare_cache_dir(cache_dir)
    flags = DEFAULT_CFLAGS if flags is None else tuple(flags)
    command = find_compiler()
    keys: list[str | None] = [None] * len(recipes)
    if command is not None:
        identity = compiler_identity(command).text
        keys = [None if r.parts is None else recipe_key(r.parts, flags, command, identity)
                for r in recipes]
    out: list[BuiltFunction | None] = [None if k is None else _lookup(cache, k) for k in keys]
    missing = [i for i, b in enumerate(out) if b is None]
    built = build_functions((recipes[i].make() for i in missing), cache_dir=cache,
                            flags=flags)
    for i, b in zip(missing, built):
        out[i] = b
        if keys[i] is not None and b.engine == "c":
            _record(cache, keys[i], b)
    return out


def _key_here(parts: Mapping[str, Any], flags: Sequence[str]) -> str | None:
    command = find_compiler()
    if command is None:
        return None
    return recipe_key(parts, flags, command, compiler_identity(command).text)


def find_object(parts: Mapping[str, Any], flags: Sequence[str], *,
                cache_dir: str | os.PathLike | None = None) -> BuiltFunction | None:
    """The object an earlier :func:`keep_object` of the same ``parts`` and ``flags``
    recorded, loaded (None if there is none, or no compiler, or it is not right): for
    objects built from C that is not a ``casadi.Function`` (the lane runs)."""
    key = _key_here(parts, flags)
    return None if key is None else _lookup(prepare_cache_dir(cache_dir), key)


def keep_object(parts: Mapping[str, Any], flags: Sequence[str], built: BuiltFunction, *,
                cache_dir: str | os.PathLike | None = None) -> None:
    """Record ``built`` (compiled into the cache folder) under ``parts`` and ``flags``
    for :func:`find_object`."""
    key = _key_here(parts, flags)
    if key is not None and built.engine == "c":
        _record(prepare_cache_dir(cache_dir), key, built)


def _entry_path(cache: Path, key: str) -> Path:
    return cache / INDEX_DIR / f"{key}.json"


def _lookup(cache: Path, key: str) -> BuiltFunction | None:
    """The object the index names for ``key``, loaded; None if any of it is not right."""
    try:
        entry = json.loads(_entry_path(cache, key).read_text())
        name, obj, sha = entry["function"], cache / entry["object"], entry["source_sha256"]
        if not (isinstance(name, str) and isinstance(sha, str)
                and Path(entry["object"]).name == entry["object"]):
            return None
    except (OSError, ValueError, KeyError, TypeError):
        return None
    try:
        if verify_object(obj) is not True:
            return None
        return BuiltFunction(load_external(name, obj), "c", obj, sha)
    except (CodegenError, ValueError):  # ValueError: a name no file can have
        return None


def _record(cache: Path, key: str, built: BuiltFunction) -> None:
    """Index ``built`` under ``key`` (only an object of this cache folder; silently not
    when the folder is read-only)."""
    if built.so_path is None or built.so_path.parent != cache:
        return
    entry = {"function": built.function.name(), "object": built.so_path.name,
             "source_sha256": built.source_sha256}
    try:
        path = _entry_path(cache, key)
        path.parent.mkdir(exist_ok=True)
        atomic_write_bytes(path, json.dumps(entry, sort_keys=True).encode())
    except OSError:
        pass
