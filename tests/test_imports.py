"""fishlib's import graph has no cycle.

The graph is read from the source with ``ast`` (nothing is imported): one node per module
under ``fishlib/`` (a package is its ``__init__``), one edge per ``import``/``from ... import``
that names a fishlib module. Edges are split in two kinds:

- module-level: imports run when the module is imported (anywhere outside a ``def``,
  including ``if``/``try`` blocks at the top level);
- function-level: imports inside a function or method body, run only when it is called.

Checked: (1) the module-level graph has no cycle, so no import order can fail half-way;
(2) the union of both kinds has no cycle either, so no module reaches back up, even lazily,
into a module that imports it ("no module imports a module that sits above it").
Importing ``fishlib.a.b`` also runs ``fishlib/__init__`` and ``fishlib/a/__init__``; those
implicit parent-package edges are not counted (every submodule would otherwise sit in a
cycle with the package ``__init__`` that imports it). Imports inside a module-level
``__getattr__`` (PEP 562, a lazy attribute) count as function-level edges like any other:
no body is exempt.
"""
from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1] / "fishlib"


def _module_name(path: Path) -> str:
    parts = ("fishlib",) + path.relative_to(ROOT).with_suffix("").parts
    return ".".join(parts[:-1]) if parts[-1] == "__init__" else ".".join(parts)


def _is_package(name: str, modules: set[str]) -> bool:
    return any(m.startswith(name + ".") for m in modules)


def _resolve(importer: str, is_pkg: bool, node: ast.ImportFrom | ast.Import, modules: set[str]) -> set[str]:
    """The fishlib modules an import statement names."""
    targets = set()
    if isinstance(node, ast.Import):
        for a in node.names:
            if a.name.split(".")[0] == "fishlib":
                name = a.name
                while name not in modules and "." in name:
                    name = name.rsplit(".", 1)[0]
                targets.add(name)
        return targets & modules
    if node.level:
        base = importer.split(".") if is_pkg else importer.split(".")[:-1]
        base = base[: len(base) - (node.level - 1)]
        mod = ".".join(base + ([node.module] if node.module else []))
    else:
        mod = node.module or ""
        if mod.split(".")[0] != "fishlib":
            return set()
    for a in node.names:  # ``from pkg import submodule`` names the submodule
        if f"{mod}.{a.name}" in modules:
            targets.add(f"{mod}.{a.name}")
        elif mod in modules:
            targets.add(mod)
    return targets


def import_graph() -> tuple[dict[str, set[str]], dict[str, set[str]]]:
    """(module-level, function-level) edges: importer -> imported fishlib modules."""
    files = sorted(ROOT.rglob("*.py"))
    modules = {_module_name(p) for p in files}
    top: dict[str, set[str]] = {m: set() for m in modules}
    lazy: dict[str, set[str]] = {m: set() for m in modules}

    for path in files:
        name = _module_name(path)
        is_pkg = path.name == "__init__.py"

        def visit(node, in_function: bool):
            for child in ast.iter_child_nodes(node):
                if isinstance(child, (ast.Import, ast.ImportFrom)):
                    (lazy if in_function else top)[name] |= _resolve(name, is_pkg, child, modules) - {name}
                visit(child, in_function or isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda)))

        tree = ast.parse(path.read_text(), str(path))
        visit(tree, False)
    return top, lazy


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One cycle of ``graph`` as a path [a, b, ..., a], or None (depth-first search)."""
    state: dict[str, int] = {}
    stack: list[str] = []

    def dfs(u):
        state[u] = 1
        stack.append(u)
        for v in sorted(graph.get(u, ())):
            if state.get(v) == 1:
                return stack[stack.index(v):] + [v]
            if v not in state and (c := dfs(v)):
                return c
        state[u] = 2
        stack.pop()
        return None

    for u in sorted(graph):
        if u not in state and (c := dfs(u)):
            return c
    return None


def test_the_graph_is_read():
    top, lazy = import_graph()
    # known edges of each kind, so an empty (broken) graph cannot pass
    assert "fishlib.controllers.qlearning" in top["fishlib.controllers"]
    assert "fishlib.checks" in top["fishlib.rl"]
    assert "fishlib.calibration" in lazy["fishlib.results"] and "fishlib.data" in lazy["fishlib.params"]
    assert any(lazy.values())


def test_find_cycle_finds_a_cycle():
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": set()}) == ["a", "b", "c", "a"]
    assert find_cycle({"a": {"b"}, "b": set(), "c": {"a", "b"}}) is None


def test_no_module_level_import_cycle():
    top, _ = import_graph()
    cycle = find_cycle(top)
    assert cycle is None, "module-level import cycle: " + " -> ".join(cycle)


def test_no_import_cycle_counting_function_level_imports():
    top, lazy = import_graph()
    both = {m: top[m] | lazy[m] for m in top}
    cycle = find_cycle(both)
    assert cycle is None, "import cycle (module- or function-level): " + " -> ".join(cycle)


@pytest.mark.parametrize("kind", ["module-level", "function-level"])
def test_edges_name_existing_modules(kind):
    top, lazy = import_graph()
    g = top if kind == "module-level" else lazy
    assert all(v in top for vs in g.values() for v in vs)


def test_lazy_attribute_imports_are_counted():
    # fishlib.explorer's PEP 562 __getattr__ imports .live lazily: that edge must be in the graph
    _, lazy = import_graph()
    assert "fishlib.explorer.live" in lazy["fishlib.explorer"]


def test_moved_names_have_one_home():
    # no alias of a moved name is left at its old home (the 0.1 shim went in 0.2.0)
    import fishlib.controllers.qlearning as q

    for name in ("mean_reward", "train_table"):
        assert not hasattr(q, name)
    with pytest.raises(AttributeError, match="has no attribute 'train_table'"):
        q.train_table
