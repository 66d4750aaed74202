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

from emseat_sym._lazy import lazy_exports

_EXPORTS = {
    "CODEGEN_OPTIONS": "emseat_sym.toolchain.generate",
    "GeneratedSource": "emseat_sym.toolchain.generate",
    "generate_c": "emseat_sym.toolchain.generate",
    "DEFAULT_CFLAGS": "emseat_sym.toolchain.compiler",
    "LINK_LIBS": "emseat_sym.toolchain.compiler",
    "CompilerWarning": "emseat_sym.toolchain.objects",
    "CompilerIdentity": "emseat_sym.toolchain.compiler",
    "find_compiler": "emseat_sym.toolchain.compiler",
    "compiler_identity": "emseat_sym.toolchain.compiler",
    "compile_shared": "emseat_sym.toolchain.compiler",
    "CACHE_ENV_VAR": "emseat_sym.cache",
    "default_cache_dir": "emseat_sym.cache",
    "TOOLS": "emseat_sym.toolchain.versions",
    "tool_versions": "emseat_sym.toolchain.versions",
    "key_versions": "emseat_sym.toolchain.versions",
    "BuiltFunction": "emseat_sym.toolchain.build",
    "build_function": "emseat_sym.toolchain.build",
    "build_functions": "emseat_sym.toolchain.build",
    "load_external": "emseat_sym.toolchain.build",
    "Recipe": "emseat_sym.toolchain.recipes",
    "build_recipes": "emseat_sym.toolchain.recipes",
    "usable_cores": "emseat_sym.limits",
    "ArrayCall": "emseat_sym.toolchain.arraycall",
}

__all__ = list(_EXPORTS)


__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS, globals())
