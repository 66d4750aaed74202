"""The package's layout rules, checked on its source: one vocabulary, stages apart."""

from __future__ import annotations

import ast
import doctest
import importlib
import pkgutil
import subprocess
import sys
from pathlib import Path

import pytest

import emseat_sym
from emseat_sym.runs import CASES, RUNS

PACKAGE = Path(emseat_sym.__file__).resolve().parent
MODULES = sorted(p for p in PACKAGE.rglob("*.py"))
MAX_LINES = 600         # a module holds one idea; past this it is rarely one


def _rel(path: Path) -> str:
    return path.relative_to(PACKAGE.parent).as_posix()


def _tree(path: Path) -> ast.AST:
    return ast.parse(path.read_text(encoding="utf-8"), filename=str(path))


def _module_names():
    for info in pkgutil.walk_packages([str(PACKAGE)], prefix="emseat_sym."):
        yield info.name


def test_every_module_is_short():
    long = {_rel(p): n for p in MODULES
            if (n := len(p.read_text(encoding="utf-8").splitlines())) > MAX_LINES}
    assert not long, f"modules over {MAX_LINES} lines: {long}"


def _spelled_outside_the_registry(names) -> dict:
    """Module → the string constants of ``names`` it spells, runs.py aside."""
    found = {}
    for path in MODULES:
        if path.name == "runs.py" and path.parent == PACKAGE:
            continue
        for node in ast.walk(_tree(path)):
            if isinstance(node, ast.Constant) and node.value in names:
                found.setdefault(_rel(path), set()).add(node.value)
    return found


def test_run_names_are_spelled_only_in_the_registry():
    found = _spelled_outside_the_registry(set(RUNS))
    assert not found, f"run names spelled outside runs.py: {found}"


def test_case_names_are_spelled_only_in_the_registry():
    found = _spelled_outside_the_registry(set(CASES))
    assert not found, f"case names spelled outside runs.py: {found}"


@pytest.mark.parametrize("forbidden", ["numpy", "scipy", "casadi", "control", "matplotlib"])
def test_symbolic_stage_imports_no_numerics(forbidden):
    bad = []
    for path in (PACKAGE / "symbolic").rglob("*.py"):
        for node in ast.walk(_tree(path)):
            if isinstance(node, ast.Import):
                mods = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.level == 0:
                mods = [node.module or ""]
            else:
                continue
            bad += [f"{_rel(path)}: {m}" for m in mods if m.split(".")[0] == forbidden]
    assert not bad, f"symbolic/ imports {forbidden}: {bad}"


def test_symbolic_stage_runs_without_numerics():
    code = ("import sys\n"
            "from emseat_sym.symbolic import design, laws, linearize, model, symbols\n"
            "heavy = [m for m in ('numpy', 'casadi', 'control', 'matplotlib') "
            "if m in sys.modules]\n"
            "print(','.join(heavy))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.strip()
    # SymPy itself may pull in NumPy when it is installed; CasADi, python-control and
    # matplotlib must not be loaded by the symbolic stage.
    assert not ({"casadi", "control", "matplotlib"} & set(out.split(","))), out


def test_no_private_names_imported_across_modules():
    bad = []
    for path in MODULES:
        for node in ast.walk(_tree(path)):
            if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("emseat_sym"):
                bad += [f"{_rel(path)}: {node.module}.{a.name}" for a in node.names
                        if a.name.startswith("_") and not a.name.endswith("__")]
    assert not bad, f"private names imported from other modules: {bad}"


def _top_level_names(tree: ast.Module) -> tuple[set[str], set[str], list[str] | None]:
    """The names a module defines, the names it imports and its ``__all__`` (or None)."""
    defined, imported, exported = set(), set(), None
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            defined.add(node.name)
        elif isinstance(node, (ast.Assign, ast.AnnAssign)):
            targets = node.targets if isinstance(node, ast.Assign) else [node.target]
            for target in targets:
                if isinstance(target, ast.Name):
                    defined.add(target.id)
                    if target.id == "__all__" and isinstance(node.value, (ast.List, ast.Tuple)):
                        exported = [e.value for e in node.value.elts
                                    if isinstance(e, ast.Constant)]
        elif isinstance(node, (ast.Import, ast.ImportFrom)):
            imported |= {a.asname or a.name.split(".")[0] for a in node.names}
    return defined, imported, exported


def test_only_package_inits_re_export():
    # A name has one home: the module that defines it. Only a package's __init__ may
    # gather names from its modules; any other module lists only what it defines.
    found = {}
    for path in MODULES:
        if path.name == "__init__.py":
            continue
        defined, imported, exported = _top_level_names(_tree(path))
        passed_on = [n for n in exported or () if n in imported and n not in defined]
        if passed_on:
            found[_rel(path)] = passed_on
    assert not found, f"modules re-exporting names they import: {found}"


def test_import_loads_no_heavy_library():
    code = ("import sys, emseat_sym\n"
            "p = emseat_sym.Params(); runs = emseat_sym.RUNS\n"
            "heavy = [m for m in ('sympy', 'casadi', 'control', 'matplotlib', 'numpy') "
            "if m in sys.modules]\n"
            "print(','.join(heavy))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.strip()
    assert out == "", f"import emseat_sym loaded {out}"


def test_public_api_names_resolve():
    for name in emseat_sym.__all__:
        assert getattr(emseat_sym, name) is not None, name
    with pytest.raises(AttributeError, match="no attribute 'nope'"):
        emseat_sym.nope  # noqa: B018


def test_the_package_has_enough_doctests():
    finder = doctest.DocTestFinder()
    examples = 0
    for name in _module_names():
        module = importlib.import_module(name)
        examples += sum(len(t.examples) for t in finder.find(module)
                        if t.examples and getattr(t, "filename", None))
    assert examples >= 20, f"only {examples} doctest examples in the package"


def test_nothing_points_outside_the_repository():
    root = PACKAGE.parent
    texts = [p for p in MODULES] + list((root / "docs").rglob("*.md")) + [root / "README.md"]
    bad = [str(p) for p in texts if p.exists() and any(
        w in p.read_text(encoding="utf-8") for w in ("DESIGN.md", "../shared", "/shared/"))]
    assert not bad, f"files pointing outside the repository: {bad}"
