"""pytest plugin: the unit tests, the doctests and the notebooks in one session over both cores.

``make check`` runs ``pytest -p test_session -n 2 --dist loadgroup --no-loadscope-reorder
tests fishlib book/`` (with ``tools/`` on the path). This plugin makes that one session safe
and well packed:

* **Environment for the kernels only.** ``--kernel-env NAME=VALUE`` (repeatable) is set while
  nbval starts a notebook's kernel and restored right after, so the notebooks see the book's
  settings (``FISHLIB_CACHE_DIR``, ``FISHLIB_PROGRESS=off``) and the unit tests, which run in
  the same worker process, never do.
* **One worker per unit of work.** Every notebook's cells form one xdist group (they share a
  kernel and run in order); ``--same-worker a.ipynb,b.ipynb`` puts notebooks that reuse each
  other's cached results (:func:`fishlib.cache.cached`) in one group, run in the order given,
  so the later ones read what the first computed instead of computing it again on the other
  core at the same moment. A test module's tests form one group, as with ``--dist loadscope``.
* **Longest first.** Groups are queued notebooks first (the longest units of work), the
  largest first (by code cells), then the test modules by their number of tests, then the
  doctests: the short units at the end fill both cores until the session ends.
"""
from __future__ import annotations

import os
import sys
from collections import Counter
from pathlib import Path

import pytest

# nbformat validates notebooks with jsonschema, which imports rfc3987-syntax when it is installed
# (jupyter-events pulls it in) to check the "iri" format: its import builds a Lark grammar, about
# 1 s in every process that imports nbformat (this session's controller and each worker, through
# nbval). Notebook schemas use no such format, so the session does without it: jsonschema
# treats it as not installed.
sys.modules.setdefault("rfc3987_syntax", None)


def pytest_addoption(parser):
    parser.addoption("--kernel-env", action="append", default=[], metavar="NAME=VALUE",
                     help="set in the environment of the notebooks' kernels only (repeatable)")
    parser.addoption("--same-worker", action="append", default=[], metavar="A.ipynb,B.ipynb",
                     help="notebooks run on one worker, in this order (repeatable)")


def _kernel_env(config) -> dict[str, str]:
    env = {}
    for item in config.getoption("kernel_env"):
        name, sep, value = item.partition("=")
        if not sep or not name:
            raise pytest.UsageError(f"--kernel-env takes NAME=VALUE, got {item!r}")
        env[name] = value
    return env


def _is_cell(item) -> bool:
    return item.nodeid.split("::")[0].endswith(".ipynb")


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_setup(item):
    # nbval starts the notebook's kernel in the setup of its first cell; the kernel inherits
    # os.environ at that moment
    env = _kernel_env(item.config) if _is_cell(item) and getattr(item.parent, "kernel", None) is None else {}
    saved = {k: os.environ.get(k) for k in env}
    os.environ.update(env)
    try:
        yield
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


def _groups(config) -> dict[str, tuple[str, int]]:
    """Notebook file name -> (group name, position in the group), from --same-worker."""
    out = {}
    for spec in config.getoption("same_worker"):
        names = [Path(n).name for n in spec.split(",") if n]
        for k, name in enumerate(names):
            out[name] = ("+".join(Path(n).stem for n in names), k)
    return out


@pytest.hookimpl(tryfirst=True)  # before xdist reads the marks
def pytest_collection_modifyitems(config, items):
    same = _groups(config)
    group_of, position, kind, count = {}, {}, {}, Counter()
    for i, item in enumerate(items):
        path = item.nodeid.split("::")[0]
        if _is_cell(item):  # notebooks first, then test modules, then doctests
            group, pos = same.get(Path(path).name, (Path(path).stem, 0))
            kind[group] = 0
        else:
            group, pos = ("doctests", 0) if path.startswith("fishlib") else (path, 0)
            kind[group] = 2 if group == "doctests" else 1
        group_of[item], position[item] = group, (pos, i)
        count[group] += 1
        item.add_marker(pytest.mark.xdist_group(group))
    items.sort(key=lambda it: (kind[group_of[it]], -count[group_of[it]], group_of[it], position[it]))
