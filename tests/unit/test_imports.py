"""An import inside a function is there to defer a heavy library, and for nothing else.

``import emseat_sym`` and the command line load none of SymPy, CasADi, SciPy,
matplotlib, python-control, xarray or dask: a module that needs one of them in some of
its functions imports it (or the module of the package that brings it) inside them. Any
other import of the package's own modules belongs in the module's import block, where a
reader sees what the module depends on.

What a module loads is read from the syntax trees, not by importing: the modules and
libraries its module-level imports load, transitively. Importing ``a.b.c`` runs ``a``
and ``a.b`` first; ``from pkg import name`` of a name that a package ``__init__`` loads
on first use (its ``__getattr__``) loads the module the ``__init__``'s table names; a
library is known by its first two names (``scipy.signal`` is not ``scipy.io``).

A function's import of a module ``x`` of the package is needed when

* ``x`` loads a heavy library (:data:`HEAVY`) that the importing module does not load at
  module level already (NumPy counts only in the modules of :data:`NUMPY_FREE` and of the
  start-up, and what they load at module level: paths tested to load no NumPy); or
* the importing module is on the start-up path (what ``import emseat_sym`` and building
  the command line's parser load) and ``x`` loads anything that ``import emseat_sym.cli``
  does not: ``emseat --help``, a refused option and a cached ``emseat derive`` load only
  that path, each command what it runs.

Every other one is reported. The module graph has no cycle (``test_layers.py``), so no
import needs to hide in a function to break one.
"""

from __future__ import annotations

import ast
import subprocess
import sys
from dataclasses import dataclass, field
from functools import cache
from pathlib import Path

from test_layers import _imports, _is_type_checking, _module_name, _targets

import emseat_sym

PACKAGE = Path(emseat_sym.__file__).resolve().parent

HEAVY = frozenset({"sympy", "mpmath", "casadi", "scipy", "matplotlib", "PIL", "control",
                   "xarray", "h5netcdf", "h5py", "netCDF4", "pandas", "dask",
                   "distributed", "fmpy", "jinja2"})
"""Top-level names of the libraries worth deferring (NumPy only where
:data:`NUMPY_FREE` says)."""

ENTRY = ("emseat_sym", "emseat_sym.cli")
"""The imports every use of the package starts with: the package and the command line."""

NUMPY_FREE = (
    "emseat_sym.params", "emseat_sym.runs",  # test_layout: import emseat_sym, Params, RUNS
    "emseat_sym.derive_output",              # test_cache: a cached `emseat derive`
    "emseat_sym.toolchain.versions",         # test_codegen: tool_versions
)
"""Modules whose import is tested to load no NumPy."""


def start_up_modules() -> tuple[str, ...]:
    """The package's modules that ``import emseat_sym`` and building the command line's
    parser load (its sub-commands' options: the export targets, the bench sections)."""
    code = ("import sys\nfrom emseat_sym.cli import build_parser\nbuild_parser()\n"
            "print(' '.join(sorted(m for m in sys.modules if m.split('.')[0] == "
            "'emseat_sym')))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.split()
    assert "emseat_sym.cli" in out, out
    return tuple(out)


ALLOWED: dict[tuple[str, str], str] = {}
"""``(file, module a function in it imports)`` -> why that import stays in the function
although it defers nothing."""


@dataclass
class _Module:
    path: Path
    top: set[str] = field(default_factory=set)        # what its module level imports
    deferred: list[tuple[int, set[str]]] = field(default_factory=list)  # (line, imports)


def _function_imports(tree: ast.AST):
    """The import statements that run inside a function (not under TYPE_CHECKING)."""
    stack = [(tree, False)]
    while stack:
        node, inside = stack.pop()
        if isinstance(node, ast.If) and _is_type_checking(node.test):
            stack.extend((n, inside) for n in node.orelse)
            continue
        if isinstance(node, (ast.Import, ast.ImportFrom)) and inside:
            yield node
        inside = inside or isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef,
                                             ast.Lambda))
        stack.extend((n, inside) for n in ast.iter_child_nodes(node))


def _lazy_exports(tree: ast.Module, package: str, modules: set[str]) -> dict[str, str]:
    """The names a package ``__init__`` with a ``__getattr__`` loads on first use, read
    from its module-level tables: ``{name: "pkg.module"}`` or
    ``{"module": (name, ...)}``."""
    defines_getattr = any(
        (isinstance(n, ast.FunctionDef) and n.name == "__getattr__")
        or (isinstance(n, ast.Assign) and any(
            isinstance(e, ast.Name) and e.id == "__getattr__"
            for t in n.targets for e in ast.walk(t)))
        for n in tree.body)
    lazy: dict[str, str] = {}
    for node in tree.body if defines_getattr else ():
        if not (isinstance(node, ast.Assign) and isinstance(node.value, ast.Dict)):
            continue
        for key, value in zip(node.value.keys, node.value.values):
            if not (isinstance(key, ast.Constant) and isinstance(key.value, str)):
                continue
            if isinstance(value, ast.Constant) and value.value in modules:
                lazy[key.value] = value.value
            elif isinstance(value, (ast.Tuple, ast.List)) and \
                    f"{package}.{key.value}" in modules:
                lazy.update({e.value: f"{package}.{key.value}" for e in value.elts
                             if isinstance(e, ast.Constant)})
    return lazy


def _library(name: str) -> set[str]:
    """A library module by its first two names, with the first alone: ``{a, a.b}``."""
    parts = name.split(".")[:2]
    return {".".join(parts[:k]) for k in range(1, len(parts) + 1)}


def _loaded(node, module: str, is_package: bool, modules: set[str],
            lazy: dict[str, dict[str, str]]) -> set[str]:
    """What an import statement loads: modules of the package by their dotted names, a
    lazily exported name as the module that defines it, libraries by :func:`_library`."""
    out: set[str] = set()
    for target in _targets(node, module, is_package, modules):
        if target in modules:
            out.add(target)
            if isinstance(node, ast.ImportFrom):
                out |= {lazy[target][a.name] for a in node.names
                        if a.name in lazy.get(target, {})}
        elif isinstance(node, ast.ImportFrom) and target.count(".") == 0:
            out |= {n for a in node.names for n in _library(f"{target}.{a.name}")}
        else:
            out |= _library(target)
    return out


def read_package(package: Path) -> dict[str, _Module]:
    """Every module of ``package`` by dotted name, with what it imports where."""
    files = sorted(package.rglob("*.py"))
    names = {path: _module_name(path, package) for path in files}
    modules = {name for name, _ in names.values()}
    trees = {path: ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
             for path in files}
    lazy = {names[p][0]: _lazy_exports(t, names[p][0], modules)
            for p, t in trees.items() if names[p][1]}
    read = {}
    for path, tree in trees.items():
        module, is_package = names[path]
        info = read[module] = _Module(path)
        in_functions = set()
        for node in _function_imports(tree):
            in_functions.add(id(node))
            info.deferred.append((node.lineno, _loaded(node, module, is_package, modules,
                                                       lazy)))
        for node in _imports(tree):
            if id(node) not in in_functions:
                info.top |= _loaded(node, module, is_package, modules, lazy)
    return read


def loads_of(read: dict[str, _Module]):
    """``loads(*names)``: every module and library that importing ``names`` loads, they
    included (a module's parent packages run first; an ``__init__`` may import its own
    modules back)."""

    @cache
    def loads(*names: str) -> frozenset[str]:
        seen, todo = set(names), list(names)
        while todo:
            module = todo.pop()
            if module not in read:
                continue
            parts = module.split(".")
            for there in [".".join(parts[:k]) for k in range(1, len(parts))] + sorted(
                    read[module].top):
                if there not in seen:
                    seen.add(there)
                    todo.append(there)
        return frozenset(seen)

    return loads


def needless_function_imports(package: Path, entry=(), start_up=(), numpy_free=()) -> list:
    """``(file, line, module)`` of each import of one of the package's modules inside a
    function that defers nothing (module docstring): ``entry`` are the modules whose
    import is the start, ``start_up`` the modules loaded on the way to the first work."""
    read = read_package(package)
    loads = loads_of(read)
    first = loads(*entry) if entry else frozenset()
    path = loads(*entry, *start_up) if entry or start_up else frozenset()
    light = loads(*entry, *start_up, *numpy_free) if path or numpy_free else frozenset()
    found = []
    for module, info in sorted(read.items()):
        here = loads(module)
        heavy = HEAVY | ({"numpy"} if module in light else set())
        where = info.path.relative_to(package.parent).as_posix()
        for line, targets in info.deferred:
            new = loads(*sorted(targets)) - here
            needed = any(n.split(".")[0] in heavy for n in new) or (
                module in path and bool(new - first))
            if not needed:
                found += [(where, line, t) for t in sorted(targets)
                          if t.split(".")[0] == package.name]
    return sorted(found)


@cache
def _needless() -> list:
    return needless_function_imports(PACKAGE, ENTRY, start_up_modules(), NUMPY_FREE)


def test_function_level_imports_defer_something():
    found = [f"{file}:{line}: {module}" for file, line, module
             in _needless() if (file, module) not in ALLOWED]
    assert not found, ("imports inside functions that defer no heavy library (move them "
                       "into the module's import block):\n" + "\n".join(found))


def test_the_allow_list_holds_only_needless_imports():
    found = {(file, module) for file, _, module in _needless()}
    assert not set(ALLOWED) - found, f"allowed but not needless: {set(ALLOWED) - found}"


def _write(root: Path, files: dict[str, str]) -> None:
    for name, text in files.items():
        (root / name).parent.mkdir(parents=True, exist_ok=True)
        (root / name).write_text(text)


def test_the_reading_tells_a_deferring_import_from_a_needless_one(tmp_path):
    """Heavy through another module, through a parent package and through a lazily
    exported name; SciPy's signal module where only its io is loaded; NumPy where it
    counts; the start-up path. The needless ones are named, the others are not."""
    def functions(*imports: str) -> str:
        return "".join(f"def f{k}():\n    {line}\n" for k, line in enumerate(imports))

    _write(tmp_path / "pkg", {
        "__init__.py": "from pkg._lazy import lazy_exports\n"
                       "_EXPORTS = {'solve': 'pkg.heavy', 'tidy': 'pkg.light'}\n"
                       "__getattr__, __dir__ = lazy_exports('pkg', _EXPORTS, globals())\n",
        "_lazy.py": "import importlib\n",
        "heavy.py": "import json\n\nimport sympy as sp\n",
        "light.py": "import json\n",
        "other.py": "import shutil\n",
        "via.py": "from pkg import heavy\n",
        "numeric.py": "import numpy as np\n",
        "quiet.py": "from pkg import calm\n" + functions("from pkg import numeric"),
        "calm.py": functions("from pkg import numeric"),
        "sig.py": "from scipy import signal\n",
        "drawing/__init__.py": "import matplotlib\n",
        "drawing/leaf.py": "",
        "built.py": functions(
            "from pkg import other",                # 2: not loaded by importing pkg.cli
            "from pkg.light import json"),          # 4: loaded by importing pkg.cli
        "cli.py": "from pkg import light\n" + functions(
            "from pkg import other",                # 3: a module the path does not load
            "from pkg.light import json"),          # 5: loaded at module level: needless
        "user.py": "from scipy.io import savemat\n\nfrom pkg import via\n" + functions(
            "from pkg.light import json",           # 5: needless
            "from pkg import heavy",                # 7: via loads it already: needless
            "from pkg import sig",                  # 9: scipy.signal is new
            "from pkg import drawing",              # 11: matplotlib
            "from pkg.drawing import leaf",         # 13: matplotlib, in its parent
            "from pkg import other") +              # 15: needless (not on the path)
            "from typing import TYPE_CHECKING\n\n\ndef g():\n"
            "    if TYPE_CHECKING:\n        from pkg import light\n",
        "lazy_user.py": functions(
            "from pkg import via",                  # 2: sympy, through via
            "import pkg.light as light",            # 4: needless
            "from pkg import solve, tidy",          # 6: solve is pkg.heavy
            "from pkg import tidy"),                # 8: pkg.light: needless
    })
    pkg = tmp_path / "pkg"
    assert needless_function_imports(pkg, ("pkg.cli",), ("pkg.built",), ("pkg.quiet",)) == [
        ("pkg/built.py", 4, "pkg.light"),
        ("pkg/cli.py", 5, "pkg.light"),
        ("pkg/lazy_user.py", 4, "pkg.light"),
        ("pkg/lazy_user.py", 8, "pkg"), ("pkg/lazy_user.py", 8, "pkg.light"),
        ("pkg/user.py", 5, "pkg.light"),
        ("pkg/user.py", 7, "pkg.heavy"),
        ("pkg/user.py", 15, "pkg.other")]
    # off the start-up path, the command line's import of a light module is needless too,
    # and deferring NumPy is needless where it does not count
    assert needless_function_imports(pkg)[:5] == [
        ("pkg/built.py", 2, "pkg.other"), ("pkg/built.py", 4, "pkg.light"),
        ("pkg/calm.py", 2, "pkg.numeric"),
        ("pkg/cli.py", 3, "pkg.other"), ("pkg/cli.py", 5, "pkg.light")]
    assert ("pkg/quiet.py", 3, "pkg.numeric") in needless_function_imports(pkg)
