"""The versions of the tools behind a result, collected in one place.

The benchmark's machine record, the study's results, the manifest of the generated code
and the key of the cached derivation all name the Python packages and the C compiler
they were made with; they ask :func:`tool_versions` for them, and each package and
compiler is asked once per process. A package's version is read from its installed
metadata, so asking costs no import of the package (a cached ``emseat derive`` loads
neither SymPy nor python-control).

Examples
--------
>>> v = tool_versions(("sympy", "casadi"), compiler=False)
>>> sorted(v)
['casadi', 'sympy']
>>> list(tool_versions(("numpy",)))
['numpy', 'compiler', 'compiler_version']
"""

from __future__ import annotations

import importlib
import importlib.metadata
from collections.abc import Sequence
from functools import lru_cache

from emseat_sym.errors import ParameterError
from emseat_sym.toolchain.compiler import compiler_identity

__all__ = ["TOOLS", "package_version", "tool_versions", "key_versions"]

TOOLS: tuple[str, ...] = ("sympy", "casadi", "control", "numpy", "scipy")
"""The Python packages whose versions a result may depend on."""


@lru_cache(maxsize=None)
def package_version(name: str) -> str:
    """The installed version of one of :data:`TOOLS`.

    Read from the distribution's metadata (no import); a package without metadata (run
    from a source tree) is imported and its ``__version__`` read.

    Raises
    ------
    ParameterError
        If ``name`` is not one of :data:`TOOLS`.
    """
    if name not in TOOLS:
        raise ParameterError(f"tool {name!r} is not allowed; choose from {', '.join(TOOLS)}")
    try:
        return importlib.metadata.version(name)
    except importlib.metadata.PackageNotFoundError:
        return str(importlib.import_module(name).__version__)


def tool_versions(names: Sequence[str] = TOOLS, *, compiler: bool = True) -> dict:
    """Versions of the Python packages ``names`` and, optionally, of the C compiler.

    Parameters
    ----------
    names : sequence of str, default :data:`TOOLS`
        Packages to report, in this order.
    compiler : bool, default True
        Add ``compiler`` (the command, words joined by spaces) and ``compiler_version``
        (first line of its ``--version``), both None when no compiler is found.

    Returns
    -------
    dict
        ``{name: version, ...}`` (plus the two compiler keys).
    """
    out = {name: package_version(name) for name in names}
    if compiler:
        ident = compiler_identity()
        out["compiler"] = " ".join(ident.command) if ident else None
        out["compiler_version"] = ident.version if ident else None
    return out


def key_versions(names: Sequence[str] = TOOLS) -> dict:
    """The versions a cached result is keyed by: Python's and those of the packages
    ``names`` (read from their metadata, none of them imported)."""
    import sys
    return {"python": sys.version.split()[0], **tool_versions(names, compiler=False)}
