"""The package's folders import one another without a cycle.

Every module's import statements are read from its syntax tree: those at module level
and those inside functions (an import deferred to a function is still a dependency),
but not those under ``if TYPE_CHECKING:``, which never run. Each module belongs to one
node: its folder directly under ``emseat_sym/`` (``study``, ``reporting``, ``io``, …) or,
for a module directly under it (``params.py``), the module itself. An import from one
node of another is an edge; the graph of the nodes must have no cycle, so that a lower
layer can be read, tested and changed without the layers above it.
"""

from __future__ import annotations

import ast
from collections import defaultdict
from pathlib import Path

import emseat_sym

PACKAGE = Path(emseat_sym.__file__).resolve().parent

Edges = dict[tuple[str, str], list[str]]  # (from node, to node) -> "file:line" of each import


def _module_name(path: Path, package: Path) -> tuple[str, bool]:
    """Dotted name of the module at ``path`` and whether it is a package's ``__init__``."""
    parts = list(path.relative_to(package.parent).with_suffix("").parts)
    is_package = parts[-1] == "__init__"
    return ".".join(parts[:-1] if is_package else parts), is_package


def _is_type_checking(test: ast.expr) -> bool:
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING")


def _imports(tree: ast.AST):
    """Every import statement that can run: all of them but those under TYPE_CHECKING."""
    stack = [tree]
    while stack:
        node = stack.pop()
        if isinstance(node, ast.If) and _is_type_checking(node.test):
            stack.extend(node.orelse)
            continue
        if isinstance(node, (ast.Import, ast.ImportFrom)):
            yield node
        stack.extend(ast.iter_child_nodes(node))


def _targets(node, module: str, is_package: bool, modules: set[str]) -> list[str]:
    """The dotted names of the modules an import statement loads (relative ones resolved)."""
    if isinstance(node, ast.Import):
        return [alias.name for alias in node.names]
    if node.level:
        base = module.split(".") if is_package else module.split(".")[:-1]
        base = base[:len(base) - (node.level - 1)]
        source = ".".join(base + ([node.module] if node.module else []))
    else:
        source = node.module or ""
    # ``from pkg import name`` loads the module pkg.name when there is one
    return [f"{source}.{a.name}" if f"{source}.{a.name}" in modules else source
            for a in node.names]


def _node(module: str, root: str) -> str | None:
    """The node of a module: its first name under the package, or None outside it."""
    parts = module.split(".")
    if parts[0] != root:
        return None
    return parts[1] if len(parts) > 1 else "__init__"


def layer_edges(package: Path, by_module: bool = False) -> Edges:
    """The imports between the nodes of ``package``, each with where it is written; with
    ``by_module`` every module is a node of its own."""
    files = sorted(package.rglob("*.py"))
    names = {path: _module_name(path, package) for path in files}
    modules = {name for name, _ in names.values()}
    found: dict[tuple[str, str], set[tuple[str, int]]] = defaultdict(set)
    for path in files:
        module, is_package = names[path]
        here = module if by_module else _node(module, package.name)
        tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
        where = path.relative_to(package.parent).as_posix()
        for node in _imports(tree):
            for target in _targets(node, module, is_package, modules):
                there = (target if target in modules else None) if by_module else \
                    _node(target, package.name)
                if there is not None and there != here:
                    found[(here, there)].add((where, node.lineno))
    return {edge: [f"{f}:{line}" for f, line in sorted(places)]
            for edge, places in found.items()}


def _components(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of ``graph`` (Tarjan), as sorted lists."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    out: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            out.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def _cycle_through(start: str, component: list[str], graph: dict[str, set[str]]) -> list[str]:
    """A shortest cycle through ``start`` inside its strongly connected component, closed
    (its first node repeated at the end) and begun at its smallest node."""
    inside = set(component)
    paths = {start: [start]}
    queue = [start]
    while queue:
        v = queue.pop(0)
        for w in sorted(graph[v] & inside):
            if w == start:
                cycle = paths[v]
                k = cycle.index(min(cycle))
                cycle = cycle[k:] + cycle[:k]
                return cycle + cycle[:1]
            if w not in paths:
                paths[w] = paths[v] + [w]
                queue.append(w)
    raise AssertionError(f"no cycle through {start} in {component}")


def layer_cycles(edges: Edges) -> list[str]:
    """One line per cycle of the graph, the shortest through each node that is on one:
    the cycle, then one import on each of its edges."""
    graph: dict[str, set[str]] = defaultdict(set)
    for a, b in edges:
        graph[a].add(b)
        graph.setdefault(b, set())
    cycles = []
    for component in _components(graph):
        if len(component) < 2:
            continue
        for start in component:
            cycle = _cycle_through(start, component, graph)
            if cycle not in cycles:
                cycles.append(cycle)
    lines = []
    for cycle in cycles:
        steps = [f"{a} -> {b} ({edges[(a, b)][0]})" for a, b in zip(cycle, cycle[1:])]
        lines.append(" -> ".join(cycle) + ": " + "; ".join(steps))
    return lines


def test_the_folders_import_each_other_without_a_cycle():
    edges = layer_edges(PACKAGE)
    assert edges, "no imports between the package's folders were found"
    cycles = layer_cycles(edges)
    assert not cycles, "the package's folders import each other in a cycle:\n" + "\n".join(
        cycles)


def test_the_modules_import_each_other_without_a_cycle():
    """Within a folder too: a module that needs another's work is above it, and a shared
    piece lives below both (a cycle hidden in a function's import is still a cycle)."""
    edges = layer_edges(PACKAGE, by_module=True)
    assert ("emseat_sym.study.reproduce", "emseat_sym.study.simulate") in edges
    cycles = layer_cycles(edges)
    assert not cycles, "the package's modules import each other in a cycle:\n" + "\n".join(
        cycles)


def test_the_reading_finds_every_kind_of_import(tmp_path):
    """A cycle made of a relative import and one inside a function is found and named;
    an import under TYPE_CHECKING is not an edge."""
    pkg = tmp_path / "pkg"
    for folder in ("low", "high"):
        (pkg / folder).mkdir(parents=True)
        (pkg / folder / "__init__.py").write_text("")
    (pkg / "__init__.py").write_text("")
    (pkg / "top.py").write_text("import typing\n\nif typing.TYPE_CHECKING:\n"
                                "    from pkg.high import views\n")
    (pkg / "low" / "records.py").write_text(
        "def f():\n    from ..high.views import g\n    return g\n")
    (pkg / "high" / "views.py").write_text(
        "from typing import TYPE_CHECKING\n\nfrom pkg.low import records\n"
        "from . import other\n\nif TYPE_CHECKING:\n    import pkg.top\n"
        "else:\n    import pkg.top as top\n\ng = records\n")
    (pkg / "high" / "other.py").write_text("")
    edges = layer_edges(pkg)
    assert edges == {("low", "high"): ["pkg/low/records.py:2"],
                     ("high", "low"): ["pkg/high/views.py:3"],
                     ("high", "top"): ["pkg/high/views.py:9"]}
    assert layer_cycles(edges) == [
        "high -> low -> high: high -> low (pkg/high/views.py:3); "
        "low -> high (pkg/low/records.py:2)"]
