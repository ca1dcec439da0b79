"""The build's caches: a change to fishlib or data/ re-executes the book; nothing else is stale.

Cheap by design: the stamp logic runs on small temporary trees (and once through ``make``
itself), the Q-learning cache on a one-round training, the nbval hand-over on a two-cell
notebook, with no kernel started.
"""
import os
import shutil
import subprocess
import sys
from pathlib import Path

import nbformat
import numpy as np
import pytest

from fishlib import cache

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))
import nbval_record  # noqa: E402


def tree(tmp_path: Path) -> list[Path]:
    (tmp_path / "fishlib" / "controllers").mkdir(parents=True)
    (tmp_path / "fishlib" / "model.py").write_text("K = 1\n")
    (tmp_path / "fishlib" / "controllers" / "mpc.py").write_text("H = 2\n")
    (tmp_path / "data").mkdir()
    (tmp_path / "data" / "growth.csv").write_text("day,w\n1,6.24\n")
    return [tmp_path / "fishlib", tmp_path / "data"]


@pytest.mark.parametrize("change", [
    lambda r: (r / "fishlib" / "model.py").write_text("K = 2\n"),
    lambda r: (r / "fishlib" / "controllers" / "mpc.py").write_text("H = 3\n"),
    lambda r: (r / "data" / "growth.csv").write_text("day,w\n1,6.25\n"),
    lambda r: (r / "fishlib" / "new.py").write_text(""),
    lambda r: (r / "fishlib" / "model.py").rename(r / "fishlib" / "model2.py"),
    lambda r: (r / "data" / "growth.csv").unlink(),
])
def test_fingerprint_sees_every_change_under_fishlib_and_data(tmp_path, change):
    inputs = tree(tmp_path)
    before = cache.fingerprint(inputs)
    change(tmp_path)
    assert cache.fingerprint(inputs) != before


def test_fingerprint_ignores_bytecode_and_mtime(tmp_path):
    inputs = tree(tmp_path)
    before = cache.fingerprint(inputs)
    (tmp_path / "fishlib" / "__pycache__").mkdir()
    (tmp_path / "fishlib" / "__pycache__" / "model.cpython-311.pyc").write_bytes(b"\0\1")
    os.utime(tmp_path / "fishlib" / "model.py", (1, 1))  # same bytes, other time: same results
    assert cache.fingerprint(inputs) == before


def test_default_fingerprint_covers_the_package_and_data():
    names = {name for name, _ in cache._files(cache.SOURCES)}
    assert "fishlib/model.py" in names and "fishlib/controllers/qlearning/agent.py" in names
    assert any(n.startswith("data/") and n.endswith(".csv") for n in names)


def test_clear_if_changed_keeps_outputs_only_while_inputs_are_unchanged(tmp_path):
    inputs = tree(tmp_path)
    stamp, outputs = tmp_path / "_build" / ".stamp", [tmp_path / "_build" / ".jupyter_cache",
                                                      tmp_path / "_build" / ".doctrees"]

    def build():  # what a book build leaves behind
        for out in outputs:
            out.mkdir(parents=True, exist_ok=True)
            (out / "env.pickle").write_text("x")

    build()
    assert cache.clear_if_changed(stamp, inputs, outputs)  # no stamp yet: a change
    assert not any(out.exists() for out in outputs)
    build()
    assert not cache.clear_if_changed(stamp, inputs, outputs)
    assert all((out / "env.pickle").is_file() for out in outputs)
    (tmp_path / "fishlib" / "model.py").write_text("K = 3\n")
    assert cache.clear_if_changed(stamp, inputs, outputs)
    assert not any(out.exists() for out in outputs)


def make(*args, cwd=ROOT):
    # -o: never reinstall the venv from inside a test
    return subprocess.run(["make", "--no-print-directory", "-o", ".venv/.installed", *args], cwd=cwd,
                          capture_output=True, text=True, check=True).stdout


@pytest.mark.skipif(shutil.which("make") is None, reason="make not installed")
def test_make_book_clears_the_executed_notebooks_after_a_fishlib_change(tmp_path):
    """The Makefile's own recipe, on a copy of the inputs: edit model.py, the caches go."""
    inputs = tree(tmp_path)
    outs = {"JCACHE": tmp_path / "jc", "DOCTREES": tmp_path / "dt", "QL_CACHE": tmp_path / "ql"}
    over = [f"BOOK_INPUTS={' '.join(map(str, inputs))}", f"BOOK_STAMP={tmp_path / 'stamp'}",
            *(f"{k}={v}" for k, v in outs.items())]

    def built():
        for out in outs.values():
            out.mkdir(exist_ok=True)

    make("book-inputs", *over)
    built()
    make("book-inputs", *over)
    assert all(out.is_dir() for out in outs.values())  # unchanged: the book is reused
    with open(tmp_path / "fishlib" / "model.py", "a") as f:
        f.write("# an author's edit\n")
    make("book-inputs", *over)
    assert not any(out.exists() for out in outs.values())  # changed: everything re-executes


@pytest.mark.skipif(shutil.which("make") is None, reason="make not installed")
def test_book_and_nbval_check_the_stamp_first_and_watch_fishlib_and_data():
    for target, runner in (("book", "jupyter-book build"), ("nbval", "--nbval-lax")):
        lines = make("-n", "-W", "fishlib/model.py", target).splitlines()
        stamp = next(i for i, line in enumerate(lines) if "fishlib/cache.py stamp" in line)
        run = next(i for i, line in enumerate(lines) if runner in line)
        assert stamp < run
        words = lines[stamp].split()
        assert {"fishlib", "data", "requirements.txt"} <= set(words[:words.index("--clear")])
        assert {"_build/.jupyter_cache", "_build/.doctrees"} <= set(words[words.index("--clear"):])


def test_cached_computes_once_per_configuration(tmp_path, monkeypatch):
    calls = []

    def compute(x):
        calls.append(x)
        return {"x": x, "array": np.arange(3) * x}

    monkeypatch.delenv(cache.CACHE_ENV, raising=False)
    cache.cached("t", {"x": 1}, lambda: compute(1))
    cache.cached("t", {"x": 1}, lambda: compute(1))
    assert calls == [1, 1]  # off without FISHLIB_CACHE_DIR

    monkeypatch.setenv(cache.CACHE_ENV, str(tmp_path))
    calls.clear()
    first = cache.cached("t", {"x": 2}, lambda: compute(2))
    again = cache.cached("t", {"x": 2}, lambda: compute(2))
    cache.cached("t", {"x": 3}, lambda: compute(3))
    assert calls == [2, 3]
    np.testing.assert_array_equal(again["array"], first["array"])

    monkeypatch.setattr(cache, "fingerprint", lambda paths=cache.SOURCES: "edited fishlib")
    cache.cached("t", {"x": 2}, lambda: compute(2))
    assert calls == [2, 3, 2]  # fishlib changed: computed again

    for f in (tmp_path / "t").iterdir():
        f.write_bytes(b"truncated")
    assert cache.cached("t", {"x": 2}, lambda: compute(2))["x"] == 2
    assert calls == [2, 3, 2, 2]


def test_cache_key_reads_arrays_and_dataclasses():
    from fishlib import case

    a, b = case(1), case(2)
    assert cache.key("q", {"s": a}) == cache.key("q", {"s": case(1)}) != cache.key("q", {"s": b})
    assert cache.key("q", {"levels": np.array([0.1, 1.0])}) != cache.key("q", {"levels": np.array([0.1, 0.9])})
    with pytest.raises(TypeError, match="cannot key"):
        cache.key("q", {"f": object()})


def test_train_table_trains_each_configuration_once(tmp_path, monkeypatch):
    from fishlib import results
    from fishlib.controllers import qlearning

    train_table = results.train_table
    trained = []
    real_train = qlearning.train_together

    def counting_train(jobs, **kw):
        trained.extend((j.scenario.name, j.episodes) for j in jobs)
        return real_train(jobs, **kw)

    monkeypatch.setattr(qlearning, "train_together", counting_train)
    monkeypatch.setenv(cache.CACHE_ENV, str(tmp_path))
    first = train_table(runs=((1, 10),), episodes=16, progress=False, n_envs=16)
    second = train_table(runs=((1, 10),), episodes=16, progress=False, n_envs=16)
    other = train_table(runs=((1, 10),), episodes=32, progress=False, n_envs=16)
    assert trained == [("Case 1", 16), ("Case 1", 32)]
    q1, q2 = (t[2][("Case 1", "Q-learning", 10)].Q for t in (first, second))
    np.testing.assert_array_equal(q1, q2)
    assert not np.array_equal(q1, other[2][("Case 1", "Q-learning", 10)].Q)
    assert first[0].equals(second[0])


def notebook(tmp_path: Path) -> Path:
    nb = nbformat.v4.new_notebook(metadata={"kernelspec": {"name": "python3", "display_name": "Python 3",
                                                           "language": "python"}})
    nb.cells = [nbformat.v4.new_markdown_cell("# T"), nbformat.v4.new_code_cell("x = 1"),
                nbformat.v4.new_code_cell("print(x)")]
    path = tmp_path / "t.ipynb"
    nbformat.write(nb, path)
    return path


def test_nbval_outputs_reach_the_book_through_jupyter_cache(tmp_path):
    from jupyter_cache import get_cache

    path = notebook(tmp_path)
    printed = [nbformat.v4.new_output("stream", name="stdout", text="1\n")]
    recorder = nbval_record.Recorder(tmp_path / "jc")
    assert recorder.store(path, {0: ([], True), 1: (printed, True)}, 1.5)
    # what myst-nb does with execute_notebooks: cache
    source = nbformat.read(path, as_version=4)
    _, merged = get_cache(str(tmp_path / "jc")).merge_match_into_notebook(source)
    assert merged.cells[2].outputs[0]["text"] == "1\n" and merged.cells[0].cell_type == "markdown"


@pytest.mark.parametrize("cells", [{0: ([], True)},                     # a cell not run
                                   {0: ([], True), 1: ([], False)}])    # a cell failed
def test_nbval_hands_over_only_notebooks_that_passed_whole(tmp_path, cells):
    assert nbval_record.executed_notebook(notebook(tmp_path), cells) is None
    assert not nbval_record.Recorder(tmp_path / "jc").store(notebook(tmp_path), cells, 0.0)
    assert not (tmp_path / "jc").exists()


def test_unit_tests_never_see_the_books_environment():
    # `make check` runs the unit tests in the same processes as the notebooks: the book's cache
    # and progress settings reach the kernels only (tools/test_session.py --kernel-env), and
    # the caller's own FISHLIB_* settings are cleared when pytest starts (conftest.py)
    assert not [k for k in os.environ if k.startswith("FISHLIB_")]


def test_the_suite_ignores_the_callers_fishlib_settings(tmp_path):
    # the tests that failed with FISHLIB_PROGRESS=off exported in the shell (issue 17), and the
    # cache, run in a pytest of their own with every FISHLIB_* variable set to a hostile value
    hostile = {"FISHLIB_PROGRESS": "off", "FISHLIB_CACHE_DIR": str(tmp_path / "callers-cache"),
               "FISHLIB_CACHE": str(tmp_path / "callers-casadi")}
    env = {**os.environ, **hostile}
    tests = ["tests/test_build.py::test_unit_tests_never_see_the_books_environment",
             "tests/test_docstrings.py::test_every_public_name_has_an_example", "tests/test_progress.py", "fishlib/cache.py", "fishlib/progress.py"]
    run = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:randomly", "-p", "no:cacheprovider",
                          "--doctest-modules", *tests], cwd=ROOT, env=env, capture_output=True, text=True)
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-2000:]
    assert not (tmp_path / "callers-cache").exists()  # nothing was cached in the caller's folder



class _Item:  # what the session plugin reads of a pytest item
    def __init__(self, nodeid):
        self.nodeid, self.marks = nodeid, []

    def add_marker(self, mark):
        self.marks.append(mark)


class _Config:
    def __init__(self, **options):
        self.options = options

    def getoption(self, name):
        return self.options.get(name, [])


def test_session_plugin_groups_notebooks_queues_the_longest_first_and_keeps_same_worker_order():
    import test_session

    ids = ["tests/test_a.py::t1", "fishlib/model.py::fishlib.model.tau", "book/c.ipynb::Cell 0",
           "tests/test_b.py::t1", "tests/test_b.py::t2", "book/r.ipynb::Cell 0", "book/r.ipynb::Cell 1",
           "book/q.ipynb::Cell 0", "book/q.ipynb::Cell 1", "book/big.ipynb::Cell 0", "book/big.ipynb::Cell 1",
           "book/big.ipynb::Cell 2", "book/big.ipynb::Cell 3", "book/big.ipynb::Cell 4"]
    items = [_Item(i) for i in ids]
    test_session.pytest_collection_modifyitems(_Config(same_worker=["book/q.ipynb,book/r.ipynb"]), items)
    order = [it.nodeid for it in items]
    # notebooks first, largest group first (q then r: 4 cells, in the order given), cells in
    # order; then test modules by size; doctests last
    assert order == ["book/big.ipynb::Cell 0", "book/big.ipynb::Cell 1", "book/big.ipynb::Cell 2",
                     "book/big.ipynb::Cell 3", "book/big.ipynb::Cell 4",
                     "book/q.ipynb::Cell 0", "book/q.ipynb::Cell 1", "book/r.ipynb::Cell 0", "book/r.ipynb::Cell 1",
                     "book/c.ipynb::Cell 0", "tests/test_b.py::t1", "tests/test_b.py::t2", "tests/test_a.py::t1",
                     "fishlib/model.py::fishlib.model.tau"]
    group = {it.nodeid: it.marks[0].args[0] for it in items}
    assert group["book/q.ipynb::Cell 1"] == group["book/r.ipynb::Cell 0"] == "q+r"
    assert group["book/big.ipynb::Cell 0"] == "big" and group["tests/test_b.py::t2"] == "tests/test_b.py"


def test_session_plugin_sets_the_kernel_env_during_a_kernel_start_only(monkeypatch):
    import test_session

    class Parent:
        kernel = None

    class Cell(_Item):
        parent = Parent()
        config = _Config(kernel_env=["KERNEL_X=42"])

    monkeypatch.delenv("KERNEL_X", raising=False)
    seen = []
    for item in (Cell("book/a.ipynb::Cell 0"), _Item("tests/test_a.py::t")):
        item.config = Cell.config
        item.parent = Parent()
        gen = test_session.pytest_runtest_setup(item)
        next(gen)
        seen.append(os.environ.get("KERNEL_X"))
        with pytest.raises(StopIteration):
            next(gen)
        assert "KERNEL_X" not in os.environ
    assert seen == ["42", None]


def test_cached_without_the_cache_computes_even_an_unkeyable_config(monkeypatch):
    monkeypatch.delenv(cache.CACHE_ENV, raising=False)
    thing = object()
    assert cache.cached("x", {"f": thing}, lambda: 7) == 7
    assert cache.cached_many("x", [{"f": thing}, {"f": thing}], lambda idx: [len(idx)] * len(idx)) == [2, 2]
