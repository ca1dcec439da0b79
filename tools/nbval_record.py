"""pytest plugin: hand the notebooks nbval executed to the book build, so each runs once.

``pytest -p nbval_record --nbval-lax --nbval-record=_build/.jupyter_cache book/`` (with
``tools/`` on the path, as ``make nbval`` runs it): after the last cell of a notebook, if
nbval ran every code cell and every cell passed, the notebook with the outputs nbval just
produced is stored in the jupyter-cache at that folder. The book build
(``execute_notebooks: cache`` on the same folder) then renders those outputs instead of
executing the notebook a second time. A notebook with a failed, skipped or deselected cell
is not stored, and the book build executes it itself.

jupyter-cache matches a notebook by its code cells and kernel only; that fishlib, data/ and
the packages are unchanged is for ``make`` to ensure (it clears the cache when
``fishlib/cache.py stamp`` reports a change).
"""
from __future__ import annotations

import fcntl
import os
from pathlib import Path

import pytest


def pytest_addoption(parser):
    parser.addoption("--nbval-record", metavar="DIR", default=None,
                     help="store each notebook that passed nbval, with its outputs, in the jupyter-cache at DIR")


def pytest_configure(config):
    folder = config.getoption("nbval_record")
    if folder:
        config.pluginmanager.register(Recorder(Path(folder)), "nbval-recorder")


class Recorder:
    def __init__(self, folder: Path):
        self.folder = folder
        self.cells: dict[str, dict[int, tuple[list, bool]]] = {}  # notebook -> cell -> (outputs, passed)
        self.seconds: dict[str, float] = {}

    @pytest.hookimpl(hookwrapper=True)
    def pytest_runtest_makereport(self, item, call):
        outcome = yield
        report = outcome.get_result()
        if report.when != "call" or not hasattr(item, "test_outputs") or not hasattr(item, "cell_num"):
            return  # not an nbval cell
        notebook = str(item.parent.fspath)
        self.cells.setdefault(notebook, {})[item.cell_num] = (item.test_outputs or [], report.passed)
        self.seconds[notebook] = self.seconds.get(notebook, 0.0) + call.duration

    def pytest_runtest_teardown(self, item, nextitem):
        notebook = str(getattr(item.parent, "fspath", ""))
        if notebook in self.cells and (nextitem is None or nextitem.parent is not item.parent):
            self.store(Path(notebook), self.cells.pop(notebook), self.seconds.pop(notebook, 0.0))

    def store(self, path: Path, cells: dict[int, tuple[list, bool]], seconds: float) -> bool:
        nb = executed_notebook(path, cells)
        if nb is None:
            return False
        from jupyter_cache import get_cache
        from jupyter_cache.base import CacheBundleIn

        self.folder.mkdir(parents=True, exist_ok=True)
        # pytest-xdist workers may finish notebooks at the same moment: one writer at a time.
        with open(self.folder / ".nbval-record.lock", "w") as lock:
            fcntl.flock(lock, fcntl.LOCK_EX)
            get_cache(str(self.folder)).cache_notebook_bundle(
                CacheBundleIn(nb, os.path.abspath(path), data={"execution_seconds": seconds}),
                check_validity=False, overwrite=True)
        return True


def executed_notebook(path: Path, cells: dict[int, tuple[list, bool]]):
    """The notebook at ``path`` with nbval's outputs, or None unless every code cell ran and passed."""
    import nbformat

    nb = nbformat.read(str(path), as_version=4)
    code = [c for c in nb.cells if c.cell_type == "code"]
    if sorted(cells) != list(range(len(code))) or not all(passed for _, passed in cells.values()):
        return None
    for i, cell in enumerate(code):
        outputs = cells[i][0]
        cell.outputs = [nbformat.from_dict(dict(o)) for o in outputs]
        cell.execution_count = i + 1
        for o in cell.outputs:
            if o.output_type == "execute_result":
                o.execution_count = i + 1
    return nb
