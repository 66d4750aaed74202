"""The C toolchain: generate C with CasADi, compile it, cache it, load it, call it.

The path from a ``casadi.Function`` to running machine code has four small steps, each a
public function so that callers (the CLI, the benchmark, the committed ``generated/``
sources) can stop at the one they need:

1. :func:`generate_c` — CasADi writes ``{name}.c`` / ``{name}.h`` with the pinned
   :data:`CODEGEN_OPTIONS`; byte-for-byte deterministic, moved into place atomically.
2. :func:`compile_shared` — the system C compiler builds a shared object whose file name
   carries a hash of everything that determines it (source, flags, compiler command and
   version), so a second build of the same thing is a cache hit and costs no compile.
3. :func:`load_external` — ``casadi.external`` opens the shared object.
4. :func:`build_function` — all of the above for one function, falling back (with one
   warning) to CasADi's own virtual machine when no C compiler is installed;
   :func:`build_functions` the same for several, compiled side by side;
   :func:`build_recipes` finds the objects of functions known by what they are built
   from (a :class:`Recipe`) without building them.

:class:`ArrayCall` evaluates any of these functions on NumPy arrays in place;
:func:`compiler_identity` and :func:`tool_versions` name the tools a result was made with.
Compiled objects live in a cache directory outside the repository
(:func:`default_cache_dir`).

The names are loaded on first use: ``from emseat_sym.toolchain import tool_versions``
imports neither CasADi nor NumPy.
"""

from __future__ import annotations

import importlib

_EXPORTS = {
    "CODEGEN_OPTIONS": "generate",
    "GeneratedSource": "generate",
    "generate_c": "generate",
    "DEFAULT_CFLAGS": "compiler",
    "LINK_LIBS": "compiler",
    "CompilerWarning": "objects",
    "CompilerIdentity": "compiler",
    "find_compiler": "compiler",
    "compiler_identity": "compiler",
    "compile_shared": "compiler",
    "CACHE_ENV_VAR": "cache",
    "default_cache_dir": "cache",
    "TOOLS": "versions",
    "tool_versions": "versions",
    "key_versions": "versions",
    "BuiltFunction": "build",
    "build_function": "build",
    "build_functions": "build",
    "load_external": "build",
    "Recipe": "recipes",
    "build_recipes": "recipes",
    "usable_cores": "build",
    "ArrayCall": "arraycall",
}

__all__ = list(_EXPORTS)


def __getattr__(name: str):
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(f"{__name__}.{module}"), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted({*globals(), *_EXPORTS})
