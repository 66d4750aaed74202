"""A package's public names loaded on first use (PEP 562), for the package ``__init__``s.

Examples
--------
>>> ns = {}
>>> getattr_, dir_ = lazy_exports("pkg", {"sqrt": "math"}, ns)
>>> getattr_("sqrt")(4.0), "sqrt" in ns
(2.0, True)
>>> getattr_("cbrt")
Traceback (most recent call last):
...
AttributeError: module 'pkg' has no attribute 'cbrt'
"""

from __future__ import annotations

import importlib
from typing import Callable, Mapping, MutableMapping

__all__ = ["lazy_exports"]


def lazy_exports(package: str, exports: Mapping[str, str],
                 namespace: MutableMapping) -> tuple[Callable, Callable]:
    """The ``__getattr__`` and ``__dir__`` of package ``package`` whose public name ``n``
    lives in module ``exports[n]``: a name is imported when first read and then kept in
    ``namespace`` (the package's ``globals()``), so later reads skip the hook."""

    def __getattr__(name: str):
        module = exports.get(name)
        if module is None:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(importlib.import_module(module), name)
        namespace[name] = value
        return value

    def __dir__():
        return sorted({*namespace, *exports})

    return __getattr__, __dir__
