"""NumPy functions printed from SymPy once, and kept by content.

What :func:`sympy.lambdify` makes of an expression is plain Python over NumPy: printing
it needs SymPy (half a second to import, more to build the expressions), running it does
not. :func:`printed_function` keeps the printed source in the content cache (kind
``printed_functions``, keyed by the function's name, the package's source and the SymPy
and NumPy versions) and compiles it in a namespace of the NumPy functions it names, so a
process that finds it never imports SymPy. The compiled function is the same code as
the lambdified one, so it gives the same numbers (test).

Examples
--------
>>> import tempfile
>>> def build():
...     import sympy as sp
...     x = sp.Symbol("x")
...     return [x], [sp.sqrt(x) + 1], "info"
>>> f, info = printed_function("demo_sqrt", build, root=tempfile.mkdtemp())
>>> [float(v) for v in f(4.0)], info
([3.0], 'info')
"""

from __future__ import annotations

import builtins
import types
from functools import lru_cache
from typing import Any, Callable

import numpy as np

from emseat_sym.cache import ContentCache
from emseat_sym.toolchain.versions import key_versions

__all__ = ["printed_function"]

_KIND = "printed_functions"


def printed_function(name: str, build: Callable[[], tuple], root=None) -> tuple[Callable, Any]:
    """The lambdified function that ``build`` describes, and the data it returned.

    Parameters
    ----------
    name : str
        Names the function in the cache: one name, one ``build``.
    build : callable
        ``() -> (args, exprs, info)``: the arguments and expressions for
        :func:`sympy.lambdify` (NumPy), and any picklable data kept with them.
    root : path, optional
        Cache folder (default the user cache).
    """
    return _printed(name, build, None if root is None else str(root))


@lru_cache(maxsize=None)
def _printed(name, build, root):
    store = ContentCache(_KIND, root=root)
    key = store.key("printed_function", name, key_versions(("sympy", "numpy")))
    hit = store.load(key)
    if isinstance(hit, dict) and {"source", "names", "info"} <= set(hit):
        fn = _compiled(hit["source"], hit["names"])
        if fn is not None:
            return fn, hit["info"]
    import inspect

    import sympy as sp
    args, exprs, info = build()
    fn = sp.lambdify(args, exprs, "numpy")
    names = _numpy_names(fn)
    if names is not None:
        store.store(key, {"source": inspect.getsource(fn), "names": names, "info": info})
    return fn, info


def _global_names(code: types.CodeType) -> set:
    names = set(code.co_names)
    for const in code.co_consts:
        if isinstance(const, types.CodeType):
            names |= _global_names(const)
    return names


def _numpy_names(fn) -> dict | None:
    """Global name → NumPy attribute of every global the printed code reads (builtins
    need none); None if one of them is neither."""
    out = {}
    for g in _global_names(fn.__code__):
        if g not in fn.__globals__:
            if hasattr(builtins, g):
                continue
            return None
        obj = fn.__globals__[g]
        attr = g if getattr(np, g, None) is obj else next(
            (a for a, v in vars(np).items() if v is obj), None)
        if attr is None:
            return None
        out[g] = attr
    return out


def _compiled(source: str, names: dict):
    """The function ``source`` defines, with ``names`` bound to NumPy; None if the entry
    does not define exactly one function or names what NumPy lacks."""
    try:
        namespace = {g: getattr(np, a) for g, a in names.items()}
        local: dict = {}
        exec(compile(source, "<printed function>", "exec"), namespace, local)
    except Exception:   # an entry from another NumPy, or damaged
        return None
    fns = [v for v in local.values() if isinstance(v, types.FunctionType)]
    if len(fns) != 1:
        return None
    fn = fns[0]
    fn.__globals__.update(local)
    return fn
