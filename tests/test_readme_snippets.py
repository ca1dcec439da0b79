"""Every Python snippet of the README and of "Run it yourself" (book/run.md) runs as copied.

A snippet is a fenced block whose info string is ``python``. Each runs in a fresh interpreter
(the suite's Python, with this checkout's fishlib first on the path, as an activated ``.venv``
has it) in an empty folder, so it may use only what it imports itself. A snippet too long for
the suite says so on its first line, ``# snippet-test: long (why)``: its imports are run and
every name it uses must be defined by them or by the snippet itself (the same reading as
tests/test_displayed_code.py), but it is not run. Nothing is skipped silently: each snippet is
one test, named by file and line.
"""
import ast
import importlib.util
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
FILES = ("README.md", "book/run.md")
LONG = re.compile(r"^# snippet-test: long\b")
_FENCE = re.compile(r"^```python[ \t]*\n(.*?)^```[ \t]*$", re.S | re.M)

# the displayed-code test's reader, under a name of its own (pytest imports that file as a test module)
_spec = importlib.util.spec_from_file_location("_displayed_code_rule", ROOT / "tests" / "test_displayed_code.py")
displayed = importlib.util.module_from_spec(_spec)
sys.modules["_displayed_code_rule"] = displayed  # dataclasses look their module up
_spec.loader.exec_module(displayed)


def snippets(path: Path) -> list[tuple[int, str]]:
    """(line of the opening fence, code) of every ```python block of ``path``."""
    text = path.read_text()
    return [(text.count("\n", 0, m.start()) + 1, m.group(1)) for m in _FENCE.finditer(text)]


ALL = [(f, line, code) for f in FILES for line, code in snippets(ROOT / f)]


def test_the_files_have_their_snippets():
    # the quick start, adding a controller, the Gymnasium notes, the study; run.md's season
    counts = {f: sum(1 for g, *_ in ALL if g == f) for f in FILES}
    assert counts["README.md"] >= 5 and counts["book/run.md"] >= 1, counts
    assert any(LONG.match(code) for *_, code in ALL)  # the marker is read (the study is one)


def _run(code: str, tmp_path: Path, timeout: float = 240) -> subprocess.CompletedProcess:
    env = {k: v for k, v in os.environ.items() if not k.startswith("FISHLIB_")}
    env.update(FISHLIB_PROGRESS="off", PYTHONPATH=str(ROOT) + os.pathsep + env.get("PYTHONPATH", ""),
               MPLBACKEND="Agg")
    return subprocess.run([sys.executable, "-c", code], cwd=tmp_path, env=env, capture_output=True,
                          text=True, timeout=timeout)


@pytest.mark.parametrize("path, line, code", ALL, ids=[f"{f}:{line}" for f, line, _ in ALL])
def test_snippet_runs_as_copied(path, line, code, tmp_path):
    if LONG.match(code):
        tree = ast.parse(code)
        reader = displayed.Reader(set(), star=False)
        for stmt in tree.body:
            reader.visit(stmt)
        reader.finish()
        assert reader.missing == [], f"{path}:{line}: names the snippet never defines: {reader.missing}"
        imports = [n for n in tree.body if isinstance(n, (ast.Import, ast.ImportFrom))]
        if any((n.module or "").startswith("stable_baselines3") for n in imports if isinstance(n, ast.ImportFrom)) \
                and importlib.util.find_spec("stable_baselines3") is None:
            # the extras are not installed (make test-extra installs them): import what the suite has
            imports = [n for n in imports if not (isinstance(n, ast.ImportFrom)
                                                  and (n.module or "").startswith("stable_baselines3"))]
        done = _run(ast.unparse(ast.Module(body=imports, type_ignores=[])), tmp_path)
    else:
        done = _run(code, tmp_path)
    assert done.returncode == 0, f"{path}:{line} failed:\n{done.stderr[-3000:]}"


def test_the_version_is_one():
    import fishlib

    pyproject = re.search(r'^version = "([^"]+)"', (ROOT / "pyproject.toml").read_text(), re.M).group(1)
    cff = yaml.safe_load((ROOT / "CITATION.cff").read_text())
    assert fishlib.__version__ == pyproject == cff["version"]
    assert f"fishlib {pyproject}" in (ROOT / "README.md").read_text()
