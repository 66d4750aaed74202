"""The C toolchain's public names in one import (kept for callers of this module).

The work is done by :mod:`~emseat_sym.toolchain.generate` (CasADi writes C),
:mod:`~emseat_sym.toolchain.compiler` (the system compiler), :mod:`~emseat_sym.toolchain.cache`
(where objects and sources live), :mod:`~emseat_sym.toolchain.build` (generate, compile,
load, or fall back to CasADi's VM), :mod:`~emseat_sym.toolchain.recipes` (objects found by
what they are built from) and :mod:`~emseat_sym.toolchain.arraycall` (NumPy in
and out without ``DM``).
"""

from emseat_sym.toolchain.arraycall import ArrayCall
from emseat_sym.toolchain.build import (BuiltFunction, build_function, build_functions,
                                        load_external, usable_cores)
from emseat_sym.toolchain.cache import CACHE_ENV_VAR, default_cache_dir
from emseat_sym.toolchain.compiler import DEFAULT_CFLAGS, LINK_LIBS, compile_shared, find_compiler
from emseat_sym.toolchain.generate import CODEGEN_OPTIONS, GeneratedSource, generate_c
from emseat_sym.toolchain.objects import CompilerWarning
from emseat_sym.toolchain.recipes import Recipe, build_recipes

__all__ = [
    "CODEGEN_OPTIONS",
    "DEFAULT_CFLAGS",
    "LINK_LIBS",
    "CACHE_ENV_VAR",
    "CompilerWarning",
    "GeneratedSource",
    "BuiltFunction",
    "ArrayCall",
    "default_cache_dir",
    "find_compiler",
    "generate_c",
    "compile_shared",
    "load_external",
    "build_function",
    "build_functions",
    "Recipe",
    "build_recipes",
    "usable_cores",
]
