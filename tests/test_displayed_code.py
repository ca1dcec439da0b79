"""The code a page shows runs as shown (issue 23, item 2): no displayed cell uses a name that only
a hidden cell defines.

A reader copies the cells a page displays, top to bottom. So every name a displayed cell *loads*
must be defined before it by a displayed cell (an assignment, a ``for``/``with``/``except``
target, a ``def`` or ``class``, an import), or be a Python builtin or one the IPython kernel
provides (:data:`KERNEL_NAMES`); after a star import (``from m import *``) any name passes.

What is displayed (how the book hides cells: tags in each cell's metadata, read by myst-nb):
a code cell tagged ``remove-cell`` or ``remove-input`` shows no code, so it defines nothing for
the reader; every other code cell is displayed, ``hide-input`` ones included (the code is one
click away), as are the cells of exercises' solutions. Markdown cells hold no code.

How a cell is read (the ``ast``, in the order Python runs it): a statement's right-hand side
before its targets; a ``for`` loop's iterable, then its target, then its body; a comprehension's
first iterable in the enclosing scope and the rest with its own targets; a ``def``'s decorators
and defaults when it is defined. The body of a function or lambda runs when it is called: its
free names (those it loads and does not bind: not its parameters, assignments, imports or
nested definitions) must be defined by the end of the cell that defines it. A class body binds
names of its own; its methods' free names are global, as in Python. IPython's line magics and
shell escapes (``%matplotlib``, ``!ls``) are read as ``pass``; a ``%%time``/``%%capture`` cell as
its body; another cell magic is reported as not Python.

:data:`PAGES` is the list of notebooks this test holds to the rule (every notebook of the book);
``python tests/test_displayed_code.py`` reports every notebook of ``book/``.
"""
from __future__ import annotations

import ast
import builtins
import json
import re
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
BOOK = ROOT / "book"

#: the notebooks checked: every notebook of the book (a new page is held to the rule at once)
PAGES = sorted(p.name for p in BOOK.glob("*.ipynb"))

HIDDEN_TAGS = {"remove-cell", "remove-input"}
#: names an IPython kernel defines in every notebook
KERNEL_NAMES = {"display", "get_ipython", "In", "Out", "_", "__", "___", "exit", "quit"}
BUILTINS = set(dir(builtins)) | KERNEL_NAMES
#: cell magics whose body is Python run as is
PYTHON_CELL_MAGICS = {"time", "timeit", "capture", "prun"}


@dataclass(frozen=True)
class Undefined:
    cell: int  # 1-based over all cells of the notebook, as check_prose_numbers counts them
    line: int  # in the cell
    name: str

    def __str__(self) -> str:
        return f"cell {self.cell}, line {self.line}: {self.name}"


def _bound_in(node: ast.AST) -> set[str]:
    """Names a function body binds (its locals), not descending into nested scopes' bodies."""
    out: set[str] = set()
    stack = list(ast.iter_child_nodes(node))
    while stack:
        n = stack.pop()
        if isinstance(n, ast.Name) and isinstance(n.ctx, (ast.Store, ast.Del)):
            out.add(n.id)
        elif isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            out.add(n.name)
            continue  # its body is its own scope
        elif isinstance(n, ast.Lambda):
            continue
        elif isinstance(n, (ast.Import, ast.ImportFrom)):
            out |= {(a.asname or a.name).split(".")[0] for a in n.names if a.name != "*"}
        elif isinstance(n, ast.ExceptHandler) and n.name:
            out.add(n.name)
        elif isinstance(n, (ast.MatchAs, ast.MatchStar)) and n.name:
            out.add(n.name)
        elif isinstance(n, ast.MatchMapping) and n.rest:
            out.add(n.rest)
        elif isinstance(n, ast.arg):
            out.add(n.arg)
        stack.extend(ast.iter_child_nodes(n))
    return out


def free_names(fn: ast.FunctionDef | ast.AsyncFunctionDef | ast.Lambda | ast.ClassDef) -> set[tuple[str, int]]:
    """(name, line) of the names a function's (or a class's methods') body loads and does not bind.

    A class's own body is read in order by :class:`Reader`; this gives the free names of the
    functions inside it, which resolve to the globals, not to the class's names.
    """
    if isinstance(fn, ast.ClassDef):
        return {x for stmt in fn.body if isinstance(stmt, (ast.FunctionDef, ast.AsyncFunctionDef))
                for x in free_names(stmt)}
    body = fn.body if isinstance(fn.body, list) else [fn.body]
    holder = ast.Module(body=body, type_ignores=[])
    local = _bound_in(holder) | {a.arg for a in ast.walk(fn.args) if isinstance(a, ast.arg)}
    declared_global = {name for n in ast.walk(holder) if isinstance(n, ast.Global) for name in n.names}
    local -= declared_global
    out: set[tuple[str, int]] = set()
    stack = list(body)
    while stack:
        n = stack.pop()
        if isinstance(n, ast.Name) and isinstance(n.ctx, ast.Load) and n.id not in local:
            out.add((n.id, n.lineno))
        if isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda)):
            # a nested function: its decorators and defaults load here, its free names too
            # unless this function binds them
            for d in getattr(n, "decorator_list", []) + n.args.defaults + [k for k in n.args.kw_defaults if k]:
                stack.append(d)
            out |= {(name, line) for name, line in free_names(n) if name not in local}
            continue
        if isinstance(n, ast.ClassDef):  # a class inside the function
            stack.extend(n.decorator_list + n.bases + [k.value for k in n.keywords])
            inner = _bound_in(ast.Module(body=n.body, type_ignores=[]))
            out |= {(name, line) for name, line in free_names(n) if name not in local}  # its methods
            for stmt in n.body:
                if not isinstance(stmt, (ast.FunctionDef, ast.AsyncFunctionDef)):
                    out |= {(m.id, m.lineno) for m in ast.walk(stmt) if isinstance(m, ast.Name)
                            and isinstance(m.ctx, ast.Load) and m.id not in local | inner}
            continue
        stack.extend(ast.iter_child_nodes(n))
    return out


class Reader(ast.NodeVisitor):
    """Read one cell's module-level code in execution order, against the names defined so far."""

    def __init__(self, defined: set[str], star: bool):
        self.defined = defined
        self.star = star
        self.scopes: list[set[str]] = []  # comprehension and class-body names, innermost last
        self.missing: list[tuple[str, int]] = []
        self.deferred: list[tuple[str, int]] = []  # function bodies' free names: checked at the cell's end

    # --- names ---------------------------------------------------------------------------
    def known(self, name: str) -> bool:
        return self.star or name in BUILTINS or name in self.defined or any(name in s for s in self.scopes)

    def bind(self, name: str) -> None:
        (self.scopes[-1] if self.scopes else self.defined).add(name)

    def visit_Name(self, node: ast.Name) -> None:
        if isinstance(node.ctx, ast.Load):
            if not self.known(node.id):
                self.missing.append((node.id, node.lineno))
        elif isinstance(node.ctx, ast.Store):
            self.bind(node.id)

    # --- statements, in the order Python runs their parts ---------------------------------
    def visit_Assign(self, node: ast.Assign) -> None:
        self.visit(node.value)
        for t in node.targets:
            self.visit(t)

    def visit_AugAssign(self, node: ast.AugAssign) -> None:
        if isinstance(node.target, ast.Name):
            self.visit_Name(ast.Name(id=node.target.id, ctx=ast.Load(), lineno=node.lineno))
        self.visit(node.value)
        self.visit(node.target)

    def visit_AnnAssign(self, node: ast.AnnAssign) -> None:
        if node.value is not None:
            self.visit(node.value)
        self.visit(node.annotation)
        self.visit(node.target)

    def visit_NamedExpr(self, node: ast.NamedExpr) -> None:
        self.visit(node.value)
        self.defined.add(node.target.id)  # := binds in the enclosing function or module

    def visit_For(self, node: ast.For) -> None:
        self.visit(node.iter)
        self.visit(node.target)
        for stmt in node.body + node.orelse:
            self.visit(stmt)

    visit_AsyncFor = visit_For

    def visit_With(self, node: ast.With) -> None:
        for item in node.items:
            self.visit(item.context_expr)
            if item.optional_vars is not None:
                self.visit(item.optional_vars)
        for stmt in node.body:
            self.visit(stmt)

    visit_AsyncWith = visit_With

    def visit_ExceptHandler(self, node: ast.ExceptHandler) -> None:
        if node.type is not None:
            self.visit(node.type)
        if node.name:
            self.bind(node.name)
        for stmt in node.body:
            self.visit(stmt)

    def visit_Import(self, node: ast.Import) -> None:
        for a in node.names:
            self.bind(a.asname or a.name.split(".")[0])

    def visit_ImportFrom(self, node: ast.ImportFrom) -> None:
        for a in node.names:
            if a.name == "*":
                self.star = True
            else:
                self.bind(a.asname or a.name)

    def _function(self, node) -> None:
        for d in node.decorator_list + node.args.defaults + [k for k in node.args.kw_defaults if k]:
            self.visit(d)
        if node.returns is not None:
            self.visit(node.returns)
        for a in ast.walk(node.args):
            if isinstance(a, ast.arg) and a.annotation is not None:
                self.visit(a.annotation)
        self.deferred += sorted(free_names(node))

    def visit_FunctionDef(self, node: ast.FunctionDef) -> None:
        self._function(node)
        self.bind(node.name)

    visit_AsyncFunctionDef = visit_FunctionDef

    def visit_Lambda(self, node: ast.Lambda) -> None:
        for d in node.args.defaults + [k for k in node.args.kw_defaults if k]:
            self.visit(d)
        self.deferred += sorted(free_names(node))

    def visit_ClassDef(self, node: ast.ClassDef) -> None:
        for e in node.decorator_list + node.bases + [k.value for k in node.keywords]:
            self.visit(e)
        self.scopes.append(set())
        for stmt in node.body:
            if isinstance(stmt, (ast.FunctionDef, ast.AsyncFunctionDef)):
                # a method: defined in the class's scope, its body's free names are global
                for d in stmt.decorator_list + stmt.args.defaults + [k for k in stmt.args.kw_defaults if k]:
                    self.visit(d)
                self.deferred += sorted(free_names(stmt))
                self.bind(stmt.name)
            else:
                self.visit(stmt)
        self.scopes.pop()
        self.bind(node.name)

    def _comprehension(self, node, *results) -> None:
        first, *rest = node.generators
        self.visit(first.iter)  # in the enclosing scope
        self.scopes.append(set())
        for i, gen in enumerate(node.generators):
            if i:
                self.visit(gen.iter)
            self.visit(gen.target)
            for cond in gen.ifs:
                self.visit(cond)
        for r in results:
            self.visit(r)
        self.scopes.pop()

    def visit_ListComp(self, node):
        self._comprehension(node, node.elt)

    visit_SetComp = visit_GeneratorExp = visit_ListComp

    def visit_DictComp(self, node):
        self._comprehension(node, node.key, node.value)

    def visit_MatchAs(self, node: ast.MatchAs) -> None:
        if node.pattern is not None:
            self.visit(node.pattern)
        if node.name:
            self.bind(node.name)

    def visit_MatchStar(self, node: ast.MatchStar) -> None:
        if node.name:
            self.bind(node.name)

    def visit_MatchMapping(self, node: ast.MatchMapping) -> None:
        self.generic_visit(node)
        if node.rest:
            self.bind(node.rest)

    def finish(self) -> None:
        """The deferred function bodies, against what the cell defined by its end."""
        self.scopes.clear()
        for name, line in self.deferred:
            if not self.known(name):
                self.missing.append((name, line))
        self.deferred.clear()


_MAGIC_LINE = re.compile(r"^(\s*)[%!].*$", re.M)


def python_source(source: str) -> str | None:
    """The cell's code as Python: magics and shell escapes as ``pass``; ``None`` if not Python."""
    if source.lstrip().startswith("%%"):
        first, _, body = source.lstrip().partition("\n")
        if first[2:].split()[0] not in PYTHON_CELL_MAGICS:
            return None
        source = "\n" + body  # keep the line numbers
    return _MAGIC_LINE.sub(lambda m: m.group(1) + "pass", source)


def displayed(cell: dict) -> bool:
    return cell["cell_type"] == "code" and not HIDDEN_TAGS & set(cell.get("metadata", {}).get("tags", []))


def undefined_names(notebook: Path) -> list[Undefined]:
    """Every name a displayed cell of ``notebook`` loads before a displayed cell defines it."""
    cells = json.loads(notebook.read_text())["cells"]
    defined: set[str] = set()
    star = False
    out: list[Undefined] = []
    for number, cell in enumerate(cells, start=1):
        if not displayed(cell):
            continue
        source = "".join(cell["source"]) if isinstance(cell["source"], list) else cell["source"]
        code = python_source(source)
        if code is None:
            out.append(Undefined(number, 1, "<a cell magic this test does not read as Python>"))
            continue
        try:
            tree = ast.parse(code)
        except SyntaxError as e:
            out.append(Undefined(number, e.lineno or 1, f"<syntax error: {e.msg}>"))
            continue
        reader = Reader(defined, star)
        for stmt in tree.body:
            reader.visit(stmt)
        reader.finish()
        star = reader.star
        seen = set()
        for name, line in sorted(reader.missing, key=lambda m: m[1]):
            if name not in seen:  # each name once per cell, at its first use
                seen.add(name)
                out.append(Undefined(number, line, name))
    return out


@pytest.mark.parametrize("page", PAGES)
def test_displayed_cells_define_every_name_they_use(page):
    missing = undefined_names(BOOK / page)
    assert not missing, f"{page}: names used in displayed cells but defined only in hidden cells " \
                        f"(or nowhere):\n  " + "\n  ".join(map(str, missing))


# --- the rule itself, on small notebooks -----------------------------------------------------
def _nb(tmp_path, *cells):
    """A notebook of code cells; a cell given as (source, tags) carries tags."""
    nb = {"cells": [], "metadata": {}, "nbformat": 4, "nbformat_minor": 5}
    for c in cells:
        source, tags = (c, []) if isinstance(c, str) else c
        nb["cells"].append({"cell_type": "code", "metadata": {"tags": tags}, "source": source,
                            "outputs": [], "execution_count": None})
    path = tmp_path / "page.ipynb"
    path.write_text(json.dumps(nb))
    return path


def _found(tmp_path, *cells):
    return [(u.cell, u.name) for u in undefined_names(_nb(tmp_path, *cells))]


def test_a_name_from_a_removed_cell_is_undefined(tmp_path):
    assert _found(tmp_path, ("import numpy as np\ngap = 3", ["remove-cell"]),
                  ("x = np.zeros(gap)", ["remove-input"]),
                  ("print(gap, np.pi, x)", ["hide-input"])) == [(3, "gap"), (3, "np"), (3, "x")]


def test_displayed_definitions_imports_and_builtins_pass(tmp_path):
    assert _found(tmp_path,
                  "import numpy as np\nfrom fishlib import plots as pl, case\nimport os.path",
                  "total = sum(range(3)); display(total)\nfor i, w in enumerate([1, 2]):\n    total += i * w",
                  "with open(os.path.devnull) as fh:\n    text = fh.read()\n"
                  "try:\n    pass\nexcept ValueError as err:\n    print(err)",
                  "squares = [k * k for k in range(3) if k]\npairs = {a: b for a, b in zip('ab', 'cd')}",
                  "def f(x, *args, scale=np.pi, **kw):\n    y = x * scale\n    return helper(y) + len(args)\n"
                  "def helper(v):\n    return v\n",
                  "class C:\n    n = 3\n    m = n + 1\n    def g(self):\n        return np.sqrt(self.n)\n",
                  "%matplotlib inline\n!ls\nprint(f(1), C().g(), pl, case, text, squares, pairs)",
                  "if (n := 5) > 2:\n    print(n)\nlam = lambda q: q + total\n") == []


def test_reading_order_within_a_cell(tmp_path):
    # loaded before it is assigned; a loop variable after its loop is fine; a comprehension's
    # variable does not leak; a class's names are not its methods' globals
    assert _found(tmp_path,
                  "y = y + 1",
                  "z += 1",
                  "for j in range(2):\n    pass\nprint(j)",
                  "[k for k in range(2)]\nprint(k)",
                  "class D:\n    size = 2\n    def h(self):\n        return size\n",
                  "def late():\n    return never_defined\n",
                  "def outer(a):\n    b = a\n    def inner():\n        return a + b + c\n    return inner\n") == [
        (1, "y"), (2, "z"), (4, "k"), (5, "size"), (6, "never_defined"), (7, "c")]


def test_a_function_body_sees_the_whole_cell_and_what_came_before(tmp_path):
    assert _found(tmp_path, "def f():\n    return later + before\nlater = 1", ("before = 2", ["remove-cell"])) \
        == [(1, "before")]
    assert _found(tmp_path, "before = 2", "def f():\n    return later + before\nlater = 1") == []


def test_a_star_import_lets_every_name_pass(tmp_path):
    assert _found(tmp_path, "print(a)", "from fishlib import *", "print(b)") == [(1, "a")]


def test_syntax_errors_and_foreign_cell_magics_are_reported(tmp_path):
    assert _found(tmp_path, "%%bash\necho hi", "%%time\nx = 1", "print(x)", "def (") == [
        (1, "<a cell magic this test does not read as Python>"), (4, "<syntax error: invalid syntax>")]


def report(paths=None) -> int:
    """Print the undefined names of every notebook (default: book/*.ipynb); their count."""
    total = 0
    for path in paths or sorted(BOOK.glob("*.ipynb")):
        missing = undefined_names(Path(path))
        total += len(missing)
        checked = " (checked)" if Path(path).name in PAGES else ""
        print(f"{len(missing):4d}  {Path(path).name}{checked}")
        for m in missing:
            print(f"        {m}")
    print(f"{total:4d}  total")
    return total


if __name__ == "__main__":
    sys.exit(1 if report(sys.argv[1:]) else 0)
