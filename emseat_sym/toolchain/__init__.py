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
   warning) to CasADi's own virtual machine when no C compiler is installed.

:class:`ArrayCall` evaluates any of these functions on NumPy arrays in place;
:func:`compiler_identity` and :func:`tool_versions` name the tools a result was made with.
Compiled objects live in a cache directory outside the repository
(:func:`default_cache_dir`).
"""

from emseat_sym.toolchain.arraycall import ArrayCall
from emseat_sym.toolchain.build import BuiltFunction, build_function, load_external
from emseat_sym.toolchain.cache import CACHE_ENV_VAR, default_cache_dir
from emseat_sym.toolchain.compiler import (DEFAULT_CFLAGS, LINK_LIBS, CompilerIdentity,
                                           CompilerWarning, compile_shared, compiler_identity,
                                           find_compiler)
from emseat_sym.toolchain.generate import CODEGEN_OPTIONS, GeneratedSource, generate_c
from emseat_sym.toolchain.versions import TOOLS, tool_versions

__all__ = [
    "CODEGEN_OPTIONS",
    "DEFAULT_CFLAGS",
    "LINK_LIBS",
    "CACHE_ENV_VAR",
    "TOOLS",
    "CompilerWarning",
    "CompilerIdentity",
    "GeneratedSource",
    "BuiltFunction",
    "ArrayCall",
    "default_cache_dir",
    "find_compiler",
    "compiler_identity",
    "tool_versions",
    "generate_c",
    "compile_shared",
    "load_external",
    "build_function",
]
