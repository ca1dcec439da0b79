"""Caches that can only serve what the current code would compute: keyed by fishlib's source.

What fishlib computes depends on its arguments, on fishlib's own source and the data it
reads (``fishlib/`` and ``data/``) and on the numeric packages. :func:`fingerprint` hashes
the files, and every cache here is keyed by it, so a change to any of them is a miss:

* :func:`cached` keeps one expensive result (e.g. a trained Q-learning agent) on disk under
  a key made of its configuration and the fingerprint. It is off unless the environment
  variable ``FISHLIB_CACHE_DIR`` names a folder (the Makefile sets it for the book build and
  nbval, so each configuration is trained once per build); the unit tests never see it.
* :func:`clear_if_changed` (also run as ``python fishlib/cache.py stamp ...`` by ``make``)
  clears the book's executed notebooks and Sphinx's pickled environment when the
  fingerprint of the book's inputs differs from the one they were built with.

This module imports nothing from fishlib, so it can run as a script before fishlib imports.
"""
from __future__ import annotations

import copy
import dataclasses
import hashlib
import os
import pickle
import platform
import shutil
import sys
import tempfile
from pathlib import Path
from typing import Any, Callable, Iterable, TypeVar

T = TypeVar("T")

PACKAGE_DIR = Path(__file__).resolve().parent
#: What fishlib's results depend on besides their arguments: its source and ``data/``
#: (the folder ``fishlib.data.DATA_DIR`` reads).
SOURCES = (PACKAGE_DIR, PACKAGE_DIR.parent / "data")
#: The environment variable naming the folder of :func:`cached` (unset: no caching).
CACHE_ENV = "FISHLIB_CACHE_DIR"


def _files(paths: Iterable[Path]) -> list[tuple[str, Path]]:
    found = []
    for root in map(Path, paths):
        if root.is_file():
            found.append((root.name, root))
        elif root.is_dir():
            found += [(f"{root.name}/{f.relative_to(root).as_posix()}", f) for f in root.rglob("*")
                      if f.is_file() and "__pycache__" not in f.parts and f.suffix != ".pyc"]
        else:
            found.append((f"{root.name} (missing)", root))
    return sorted(found)


def fingerprint(paths: Iterable[Path] = SOURCES) -> str:
    """SHA-256 over the names and bytes of every file under ``paths`` (default: fishlib, data).

    Compiled ``__pycache__`` files are left out; a missing path counts as a distinct state.

    Examples
    --------
    >>> fingerprint() == fingerprint()
    True
    """
    h = hashlib.sha256()
    for name, path in _files(paths):
        h.update(name.encode() + b"\0")
        h.update(path.read_bytes() if path.is_file() else b"\1missing")
        h.update(b"\0")
    return h.hexdigest()


def _digest(obj, h) -> None:
    """Feed a canonical form of ``obj`` (scalars, strings, arrays, dataclasses, containers) to ``h``."""
    if obj is None or isinstance(obj, (bool, int, float, complex, str, bytes)):
        h.update(f"{type(obj).__name__}:{obj!r};".encode())
    elif hasattr(obj, "dtype") and hasattr(obj, "tobytes"):  # numpy arrays and scalars
        h.update(f"array:{obj.dtype.str}:{getattr(obj, 'shape', ())};".encode())
        h.update(obj.tobytes())
    elif dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        h.update(f"{type(obj).__module__}.{type(obj).__qualname__}(".encode())
        for f in dataclasses.fields(obj):
            h.update(f.name.encode() + b"=")
            _digest(getattr(obj, f.name), h)
        h.update(b")")
    elif isinstance(obj, dict):
        h.update(b"{")
        for k in sorted(obj, key=repr):
            _digest(k, h)
            _digest(obj[k], h)
        h.update(b"}")
    elif isinstance(obj, (list, tuple)):
        h.update(f"{type(obj).__name__}[".encode())
        for v in obj:
            _digest(v, h)
        h.update(b"]")
    else:
        raise TypeError(f"cannot key a cache on a {type(obj).__name__}: {obj!r}")


def key(name: str, config: dict[str, Any]) -> str:
    """The cache key of ``name`` under ``config``, fishlib's fingerprint and the numeric stack.

    Examples
    --------
    >>> key("x", {"seed": 0}) == key("x", {"seed": 0}) != key("x", {"seed": 1})
    True
    """
    import numpy
    import pandas

    h = hashlib.sha256()
    _digest({"name": name, "config": config, "fishlib": fingerprint(),
             "python": sys.version, "machine": platform.machine(),
             "numpy": numpy.__version__, "pandas": pandas.__version__}, h)
    return h.hexdigest()


def _config_digest(name: str, config: dict[str, Any]) -> str:
    h = hashlib.sha256()
    _digest({"name": name, "config": config}, h)
    return h.hexdigest()


def cache_dir() -> Path | None:
    """The folder of :func:`cached` (``$FISHLIB_CACHE_DIR``), or None when caching is off.

    Examples
    --------
    >>> saved = os.environ.pop(CACHE_ENV, None)
    >>> cache_dir() is None  # unset: caching is off
    True
    >>> os.environ[CACHE_ENV] = "_build/.fishlib_cache"
    >>> cache_dir()
    PosixPath('_build/.fishlib_cache')
    >>> del os.environ[CACHE_ENV]
    >>> if saved is not None:
    ...     os.environ[CACHE_ENV] = saved
    """
    folder = os.environ.get(CACHE_ENV, "")
    return Path(folder) if folder else None


def cached(name: str, config: dict[str, Any], compute: Callable[[], T]) -> T:
    """``compute()``, or its result stored under (``name``, ``config``, fingerprint) by an earlier call.

    ``config`` holds everything that the result depends on besides fishlib's source (a
    scenario, the seed, the options): values, arrays, dataclasses and containers of them.
    Without ``$FISHLIB_CACHE_DIR`` this is just ``compute()``. A stored result is a pickle
    written by this same source; one that cannot be read is computed again and replaced.

    Examples
    --------
    >>> calls = []
    >>> def compute():
    ...     calls.append(1)
    ...     return sum(range(10))
    >>> saved = os.environ.pop(CACHE_ENV, None)
    >>> with tempfile.TemporaryDirectory() as folder:
    ...     os.environ[CACHE_ENV] = folder
    ...     first = cached("sum", {"n": 10}, compute)
    ...     again = cached("sum", {"n": 10}, compute)  # read from the folder
    ...     other = cached("sum", {"n": 11}, compute)  # another key: computed
    >>> first, again, len(calls)
    (45, 45, 2)
    >>> del os.environ[CACHE_ENV]
    >>> if saved is not None:
    ...     os.environ[CACHE_ENV] = saved
    """
    return cached_many(name, [config], lambda missing: [compute()])[0]


def cached_many(name: str, configs: list[dict[str, Any]], compute: Callable[[list[int]], list]) -> list:
    """:func:`cached` for several configs, the missing ones computed in one call.

    ``compute(indices)`` returns the results of ``configs[i]`` for the given indices, in their
    order: all of them without ``$FISHLIB_CACHE_DIR``, else those not stored yet. Results that
    are cheaper together (agents trained in one lock-step) are computed together.

    Examples
    --------
    >>> saved = os.environ.pop(CACHE_ENV, None)
    >>> asked = []
    >>> def squares(indices):
    ...     asked.append(indices)
    ...     return [configs[i]["n"] ** 2 for i in indices]
    >>> configs = [{"n": 2}, {"n": 3}]
    >>> with tempfile.TemporaryDirectory() as folder:
    ...     os.environ[CACHE_ENV] = folder
    ...     first = cached_many("square", configs[:1], squares)
    ...     both = cached_many("square", configs, squares)   # only n = 3 is computed
    >>> first, both, asked
    ([4], [4, 9], [[0], [1]])
    >>> configs = [{"n": 5}, {"n": 5}]
    >>> cached_many("square", configs, squares), asked[-1]  # computed once, even uncached
    ([25, 25], [0])
    >>> del os.environ[CACHE_ENV]
    >>> if saved is not None:
    ...     os.environ[CACHE_ENV] = saved
    """
    folder = cache_dir()
    out: list = [None] * len(configs)
    if folder is None:
        paths, missing = [None] * len(configs), list(range(len(configs)))
    else:
        paths, missing = [folder / name / f"{key(name, c)}.pickle" for c in configs], []
        for i, path in enumerate(paths):
            try:
                with open(path, "rb") as f:
                    out[i] = pickle.load(f)
            except Exception:  # missing, truncated or foreign: compute it (again) and overwrite
                missing.append(i)
    if not missing:
        return out
    # a config asked twice is computed once; the second gets a copy, as a second read would
    try:
        digests = {i: _config_digest(name, configs[i]) for i in missing}
    except TypeError:  # caching off and a config that cannot be keyed: compute each
        digests = {i: str(i) for i in missing}
    first: dict[str, int] = {}
    for i in missing:
        first.setdefault(digests[i], i)
    unique = sorted(first.values())
    results = dict(zip(unique, compute(unique), strict=True))
    for i in missing:
        j = first[digests[i]]
        out[i] = results[j] if i == j else copy.deepcopy(results[j])
    if folder is None:
        return out
    for i in unique:
        result, path = results[i], paths[i]
        path.parent.mkdir(parents=True, exist_ok=True)
        # Written next to its place and renamed: a reader never sees half a file, and two
        # processes computing the same result at once both leave a whole one.
        fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".tmp")
        with os.fdopen(fd, "wb") as f:
            pickle.dump(result, f, protocol=pickle.HIGHEST_PROTOCOL)
        os.replace(tmp, path)
    return out


def clear_if_changed(stamp: Path, inputs: Iterable[Path], outputs: Iterable[Path]) -> bool:
    """Remove ``outputs`` unless ``stamp`` holds the current fingerprint of ``inputs``; True if removed.

    The stamp is then (re)written, so the next call with unchanged inputs keeps the outputs.
    A missing stamp counts as a change.

    Examples
    --------
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     src, out, stamp = Path(tmp, "src.txt"), Path(tmp, "out"), Path(tmp, "stamp")
    ...     _ = src.write_text("one")
    ...     out.mkdir()
    ...     first = clear_if_changed(stamp, [src], [out])  # no stamp yet: cleared
    ...     out.mkdir()
    ...     same = clear_if_changed(stamp, [src], [out])   # unchanged input: kept
    ...     _ = src.write_text("two")
    ...     edited = clear_if_changed(stamp, [src], [out])
    ...     left = out.exists()
    >>> first, same, edited, left
    (True, False, True, False)
    """
    stamp = Path(stamp)
    current = fingerprint(inputs)
    if stamp.is_file() and stamp.read_text().strip() == current:
        return False
    for out in map(Path, outputs):
        if out.is_dir():
            shutil.rmtree(out)
        elif out.exists():
            out.unlink()
    stamp.parent.mkdir(parents=True, exist_ok=True)
    stamp.write_text(current + "\n")
    return True


def main(argv: list[str] | None = None) -> int:
    """``cache.py stamp STAMP INPUT... --clear OUTPUT...``: :func:`clear_if_changed` for make.

    Examples
    --------
    >>> import contextlib, io
    >>> printed = io.StringIO()
    >>> with tempfile.TemporaryDirectory() as tmp, contextlib.redirect_stdout(printed):
    ...     args = ["stamp", str(Path(tmp, "stamp")), str(Path(tmp, "src.txt")), "--clear", str(Path(tmp, "out"))]
    ...     codes = main(args), main(args)  # the second run finds the stamp current
    >>> codes, printed.getvalue().count("changed: cleared")
    ((0, 0), 1)
    >>> main(["stamp"])  # too few arguments: the usage goes to stderr
    2
    """
    args = sys.argv[1:] if argv is None else argv
    if len(args) < 4 or args[0] != "stamp" or "--clear" not in args:
        print("usage: python fishlib/cache.py stamp STAMP INPUT... --clear OUTPUT...", file=sys.stderr)
        return 2
    split = args.index("--clear")
    stamp, inputs, outputs = Path(args[1]), [Path(p) for p in args[2:split]], [Path(p) for p in args[split + 1:]]
    if clear_if_changed(stamp, inputs, outputs):
        print(f"{', '.join(map(str, inputs))} changed: cleared {', '.join(map(str, outputs))}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
