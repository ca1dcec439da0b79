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

What an entry is, and why it is safe to read (issue 17)
-------------------------------------------------------
An entry is data, never code: a JSON manifest (schema ``fishlib.cache.entry``, version
:data:`FORMAT`) describing the result as a tree, and the tree's arrays, both in one ``.npz``
archive read with ``allow_pickle=False``. Reading builds only builtins (None, bool, int,
float, complex, str, bytes, list, tuple, dict, set, frozenset), numpy arrays and scalars,
pandas DataFrames, Series and their plain, range and multi indexes (numeric, bool,
datetime64, string, categorical and object columns of those values), and the classes on an
allowlist: fishlib's ``Params``, ``Scenario``, ``Result`` and ``QLearning`` (rebuilt by
``QLearning``'s own file format) and any dataclass passed to :func:`register`. A name in a
file is only ever looked up in that list, never imported. A result holding anything else is
returned but not stored, with a :class:`CacheWarning`.

A data format alone stops code from running, but not a doctored result (a planted entry
with well-formed wrong numbers would still be served). So every entry is also signed:
HMAC-SHA256, with a 32-byte key created at random in each cache folder on first use
(``.hmac-key``, mode 0600), over the entry's name, its key and its bytes. An entry whose
signature does not match (doctored, moved to another key, written with another folder's
key, truncated) is never parsed: it is warned about (naming the file), computed again and
replaced. Anyone who cannot read the key file cannot forge an entry; a key file that others
may read or write, that is not owned by the user, or that is not a regular file is refused
with a ValueError, since entries signed with it prove nothing. The format version is part of
every key, so entries of an older layout (the former pickles included) are misses.

A ``FISHLIB_CACHE_DIR`` that names a regular file, or a folder that cannot be created or
written, is a ValueError raised before anything is computed: the variable asked for a cache,
and hours of training that could not be kept, or a silently uncached build, are both worse
than an immediate error naming the variable and the path. (A write that fails later, e.g. a
full disk, keeps the computed result and warns.)

Writes are atomic: :func:`atomic_write` writes a temporary file beside the target (named
with the writer's host and pid), fsyncs it and renames it into place, so a reader sees the
old entry, the new one or none, even after a kill -9. :func:`remove_stale_tmp` removes the
temporary files a killed writer left: those whose writer (same host) is no longer running,
and any older than :data:`STALE_AFTER_S` (one hour, far longer than any write). The cache
runs it on every call, :meth:`fishlib.controllers.QLearning.save` and ``load`` in the
agent's folder.

This module imports nothing from fishlib but :mod:`fishlib.atomic` (standard library only; loaded
as ``atomic`` when this file runs as a script), so it can run before fishlib imports.
"""
from __future__ import annotations

import base64
import contextlib
import copy
import dataclasses
import hashlib
import hmac
import importlib
import io
import json
import os
import platform
import re
import secrets
import shutil
import stat
import sys
import tempfile  # noqa: F401 - the doctests' folders
import warnings
from pathlib import Path
from typing import Any, Callable, Iterable, TypeVar

try:
    from .atomic import HOST as _HOST  # noqa: F401 - this host, as temporary files name it
    from .atomic import remove_stale_in, temp_file, write_atomic
except ImportError:   # run as a script (python fishlib/cache.py): fishlib/ is on the path
    from atomic import HOST as _HOST  # noqa: F401
    from atomic import remove_stale_in, temp_file, write_atomic

T = TypeVar("T")

PACKAGE_DIR = Path(__file__).resolve().parent
#: What fishlib's results depend on besides their arguments: its source and ``data/``
#: (the folder ``fishlib.data.DATA_DIR`` reads).
SOURCES = (PACKAGE_DIR, PACKAGE_DIR.parent / "data")
#: The environment variable naming the folder of :func:`cached` (unset: no caching).
CACHE_ENV = "FISHLIB_CACHE_DIR"


#: Version of the entry layout (manifest, arrays, signature); part of every key, so entries
#: of another layout (the former pickles among them) are misses.
FORMAT = 1
#: The file in each cache folder that holds its signing key (32 random bytes, mode 0600).
KEY_FILE = ".hmac-key"
#: A temporary file older than this (seconds) is stale whoever wrote it: no write takes an hour.
STALE_AFTER_S = 3600.0

_SCHEMA = "fishlib.cache.entry"
_MAGIC = b"fishlib-cache"
_MANIFEST = "manifest"
_SUFFIX = ".entry"
_LEGACY_TMP = re.compile(r"^\..+\.npz\.[a-z0-9_]{8}\.tmp$")  # QLearning.save before the host and pid
_LEGACY_CACHE_TMP = re.compile(r"^tmp[a-z0-9_]{8}\.tmp$")      # the pickle cache's (mkstemp's default name)
_NAME = re.compile(r"^[A-Za-z0-9_][A-Za-z0-9_.-]*$")
_MISS = object()


class CacheWarning(UserWarning):
    """A cache entry refused (damaged, doctored or foreign: it is recomputed) or a result not stored.

    Examples
    --------
    >>> issubclass(CacheWarning, UserWarning)
    True
    """


def _warn(message: str) -> None:
    warnings.warn(f"fishlib cache: {message}", CacheWarning, stacklevel=5)


# -- temporary files and atomic writes: fishlib.atomic's ---------------------------------------
def remove_stale_tmp(folder, max_age_s: float = STALE_AFTER_S, cache_folder: bool = False) -> list[Path]:
    """Remove the temporary files killed writers left in ``folder``; returns those removed.

    :func:`fishlib.atomic.remove_stale_in` with this module's age (:data:`STALE_AFTER_S`)
    and older writers' names: a file named by :func:`atomic_write`
    (``.<target>.<host>.<pid>.<random>.tmp``) is stale when its writer ran on this host and
    is no longer running, or when it is older than ``max_age_s``; so is an older
    ``QLearning.save`` leftover (``.<name>.npz.<random>.tmp``) older than ``max_age_s``; with
    ``cache_folder`` (a folder of :func:`cached`'s entries) so is the former pickle cache's
    ``tmpXXXXXXXX.tmp``. ``max_age_s=inf`` never removes by age, only the files of writers
    that are no longer running. Other files are never touched: the folder may be the user's.
    A folder that does not exist holds no temporary files: nothing is removed.

    Parameters
    ----------
    folder : str or Path
        The folder.
    max_age_s : float
        Age (s) beyond which a temporary file is stale whoever wrote it; inf: never by age.
    cache_folder : bool
        Also remove the older cache writers' temporary names (in the cache's own folders).

    Examples
    --------
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     left = Path(tmp, f".agent.npz.{_HOST}.999999999.ab12cd.tmp")  # no such pid
    ...     _ = left.write_bytes(b"half")
    ...     mine = Path(tmp, "notes.tmp")
    ...     _ = mine.write_text("not fishlib's")
    ...     [p.name == left.name for p in remove_stale_tmp(tmp)], mine.exists()
    ([True], True)
    """
    if not isinstance(cache_folder, bool):
        raise TypeError(f"cache_folder must be True or False, got {cache_folder!r}")
    legacy = (_LEGACY_TMP, _LEGACY_CACHE_TMP) if cache_folder else (_LEGACY_TMP,)
    return remove_stale_in(folder, max_age_s, legacy)


def atomic_write(path, data) -> Path:
    """Write ``data`` (bytes, or a callable that writes to a binary file) to ``path`` atomically.

    :func:`fishlib.atomic.write_atomic`, the file private (mode 0600): the data goes to a
    temporary file beside ``path`` named with this host and pid (so :func:`remove_stale_tmp`
    knows when its writer is gone), is fsynced, and is renamed into place: a reader sees the
    old file, the new one or none, even if the writer is killed. On an error the temporary
    file is removed and the error raised. A file already at ``path`` is replaced.

    Parameters
    ----------
    path : str or Path
        The file written.
    data : bytes or callable
        The content, or a callable that writes it to a binary file object.

    Examples
    --------
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     p = atomic_write(Path(tmp, "a.bin"), b"whole")
    ...     q = atomic_write(Path(tmp, "b.bin"), lambda f: f.write(b"also whole"))
    ...     p.read_bytes(), q.read_bytes(), sorted(x.name for x in Path(tmp).iterdir())
    (b'whole', b'also whole', ['a.bin', 'b.bin'])
    """
    if callable(data):
        def write(tmp: Path) -> None:
            with open(tmp, "wb") as f:
                data(f)
    elif isinstance(data, (bytes, bytearray, memoryview)):
        write = bytes(data)
    else:
        raise TypeError(f"data must be bytes or a callable writing to a binary file, got {type(data).__name__}")
    return write_atomic(path, write, mode=0o600)


# -- the entry format: a JSON tree and its arrays, in one .npz --------------------------------
_REGISTRY: dict[str, tuple[type, Callable | None, Callable | None]] = {}
# fishlib's classes a result may hold: tag -> (module, name), imported (by this fixed name,
# never by one read from a file) the first time one is stored or read
_KNOWN = {
    "fishlib.params.Params": ("fishlib.params", "Params"),
    "fishlib.scenarios.Scenario": ("fishlib.scenarios", "Scenario"),
    "fishlib.simulate.Result": ("fishlib.simulate", "Result"),
    "fishlib.controllers.qlearning.agent.QLearning": ("fishlib.controllers.qlearning.agent", "QLearning"),
}


def _tag(cls: type) -> str:
    return f"{cls.__module__}.{cls.__qualname__}"


def register(cls: type, encode: Callable | None = None, decode: Callable | None = None) -> type:
    """Allow the cache to store and rebuild instances of ``cls``; returns ``cls`` (a decorator).

    A dataclass is stored field by field and rebuilt by its constructor. Any other class
    needs ``encode(obj)`` (to a value the cache can store: builtins, arrays, frames) and
    ``decode(value)`` (back to the object). Only registered classes and fishlib's
    ``Params``, ``Scenario``, ``Result`` and ``QLearning`` are ever rebuilt from a file.

    Parameters
    ----------
    cls : type
        The class.
    encode, decode : callable, optional
        To and from a storable value (not needed for a dataclass).

    Examples
    --------
    >>> @register
    ... @dataclasses.dataclass
    ... class Span:
    ...     lo: float
    ...     hi: float
    >>> _unpack(_dumps(Span(0.5, 2.0)))
    Span(lo=0.5, hi=2.0)
    """
    if not isinstance(cls, type):
        raise TypeError(f"cls must be a class, got {cls!r}")
    if (encode is None) != (decode is None):
        raise TypeError("encode and decode go together: give both or neither")
    if encode is None and not dataclasses.is_dataclass(cls):
        raise TypeError(f"class {cls.__qualname__} is not a dataclass: give encode and decode")
    _REGISTRY[_tag(cls)] = (cls, encode, decode)
    return cls


def _lookup(tag: str) -> tuple[type, Callable | None, Callable | None]:
    if tag not in _REGISTRY and tag in _KNOWN:
        module, attr = _KNOWN[tag]
        cls = getattr(importlib.import_module(module), attr)
        encode, decode = getattr(cls, "_cache_encode", None), getattr(cls, "_cache_decode", None)
        register(cls, encode, decode)
    if tag not in _REGISTRY:
        raise ValueError(f"{tag!r} is not an allowlisted type (fishlib.cache.register)")
    return _REGISTRY[tag]


_SEQUENCES = {"list": list, "tuple": tuple, "set": set, "frozenset": frozenset}
_STRING_STORAGES = ("python", "pyarrow")


class _Encoder:
    """Turns a result into a JSON tree; its arrays go to ``self.arrays`` (stored as .npy)."""

    def __init__(self):
        self.arrays: dict[str, Any] = {}

    def array(self, a) -> str:
        if a.dtype.hasobject:
            raise TypeError("cannot store an array of Python objects")
        name = f"a{len(self.arrays)}"
        self.arrays[name] = a
        return name

    def __call__(self, obj):
        import numpy as np
        import pandas as pd

        t = type(obj)
        if obj is None or t in (bool, int, str):
            return obj
        if t is float:
            return {"t": "float", "v": obj.hex()}
        if t is complex:
            return {"t": "complex", "v": [obj.real.hex(), obj.imag.hex()]}
        if t is bytes:
            return {"t": "bytes", "v": base64.b64encode(obj).decode()}
        if t.__name__ in _SEQUENCES and t is _SEQUENCES[t.__name__]:
            return {"t": t.__name__, "v": [self(v) for v in obj]}
        if t is dict:
            return {"t": "dict", "v": [[self(k), self(v)] for k, v in obj.items()]}
        if t is np.ndarray:
            return {"t": "ndarray", "m": self.array(obj)}
        if issubclass(t, np.generic) and t.__module__ == "numpy":
            return {"t": "npscalar", "m": self.array(np.asarray(obj))}
        if t is pd.DataFrame:
            return {"t": "DataFrame", "index": self.index(obj.index), "columns": self.index(obj.columns),
                    "data": [self.values(obj.iloc[:, i]) for i in range(obj.shape[1])],
                    "attrs": self(dict(obj.attrs)), "dup": obj.flags.allows_duplicate_labels}
        if t is pd.Series:
            return {"t": "Series", "index": self.index(obj.index), "values": self.values(obj),
                    "name": self(obj.name), "attrs": self(dict(obj.attrs)), "dup": obj.flags.allows_duplicate_labels}
        tag = _tag(t)
        try:
            cls, encode, _ = _lookup(tag)
        except ValueError:
            raise TypeError(f"cannot store a {tag} (not an allowlisted type: fishlib.cache.register)") from None
        if cls is not t:
            raise TypeError(f"cannot store a {tag}: another class is registered under its name")
        if encode is not None:
            return {"t": "object", "cls": tag, "v": self(encode(obj))}
        names = [f.name for f in dataclasses.fields(obj)]
        extra = set(getattr(obj, "__dict__", {})) - set(names)
        if extra:
            raise TypeError(f"cannot store a {tag} with attributes beyond its fields: {sorted(extra)}")
        return {"t": "dataclass", "cls": tag, "v": {n: self(getattr(obj, n)) for n in names}}

    def values(self, col):
        """A column's (or an index's) values: numeric arrays as they are, strings and objects in the tree."""
        import numpy as np
        import pandas as pd

        dtype = col.dtype
        if isinstance(dtype, np.dtype):
            if dtype.hasobject:
                return {"k": "object", "v": [self(v) for v in col.to_numpy()]}
            return {"k": "numpy", "m": self.array(np.asarray(col.to_numpy()))}
        if isinstance(dtype, pd.StringDtype) and dtype.storage in _STRING_STORAGES:
            na = "NA" if dtype.na_value is pd.NA else "nan"
            return {"k": "string", "storage": dtype.storage, "na": na,
                    "v": [v for v in col.to_numpy(dtype=object, na_value=None)]}
        if isinstance(dtype, pd.CategoricalDtype):
            return {"k": "category", "codes": self.array(np.asarray(col.array.codes)),
                    "categories": self.index(dtype.categories), "ordered": bool(dtype.ordered)}
        raise TypeError(f"cannot store a column or index of dtype {dtype}")

    def index(self, idx):
        import numpy as np
        import pandas as pd

        t = type(idx)
        if t is pd.RangeIndex:
            return {"t": "RangeIndex", "start": int(idx.start), "stop": int(idx.stop), "step": int(idx.step),
                    "name": self(idx.name)}
        if t is pd.MultiIndex:
            return {"t": "MultiIndex", "levels": [self.index(lv) for lv in idx.levels],
                    "codes": [self.array(np.asarray(c)) for c in idx.codes], "names": [self(n) for n in idx.names]}
        if t is pd.Index:
            return {"t": "Index", "values": self.values(idx), "name": self(idx.name)}
        raise TypeError(f"cannot store a {t.__name__}")


def _expect(value, kind, what: str):
    if type(value) is not kind:
        raise ValueError(f"{what} must be a {kind.__name__}, got {type(value).__name__}")
    return value


class _Decoder:
    """Rebuilds what :class:`_Encoder` wrote; anything else is a ValueError."""

    def __init__(self, arrays: dict):
        self.arrays = arrays

    def array(self, name):
        if type(name) is not str or name not in self.arrays:
            raise ValueError(f"the manifest names an array that is not in the entry: {name!r:.40}")
        return self.arrays[name]

    def __call__(self, node):
        import pandas as pd

        if node is None or type(node) in (bool, int, str):
            return node
        if type(node) is not dict or type(node.get("t")) is not str:
            raise ValueError(f"not a node of the manifest: {node!r:.60}")
        t, v = node["t"], node.get("v")
        if t == "float":
            return float.fromhex(_expect(v, str, "a float"))
        if t == "complex":
            re_, im = _expect(v, list, "a complex")
            return complex(float.fromhex(_expect(re_, str, "a float")), float.fromhex(_expect(im, str, "a float")))
        if t == "bytes":
            return base64.b64decode(_expect(v, str, "bytes"), validate=True)
        if t in _SEQUENCES:
            return _SEQUENCES[t](self(x) for x in _expect(v, list, t))
        if t == "dict":
            return {self(k): self(x) for k, x in _expect(v, list, "a dict")}
        if t == "ndarray":
            return self.array(node.get("m"))
        if t == "npscalar":
            a = self.array(node.get("m"))
            if a.ndim != 0:
                raise ValueError("a numpy scalar must be stored as a 0-d array")
            return a[()]
        if t == "DataFrame":
            index, columns = self.index(node["index"]), self.index(node["columns"])
            data = [self.values(c, len(index)) for c in _expect(node["data"], list, "data")]
            if len(data) != len(columns):
                raise ValueError(f"{len(data)} columns of data for {len(columns)} column labels")
            df = pd.DataFrame(dict(enumerate(data)), index=index) if data else pd.DataFrame(index=index)
            df.columns = columns
            return self.frame_extras(df, node)
        if t == "Series":
            index = self.index(node["index"])
            s = pd.Series(self.values(node["values"], len(index)), index=index, name=self(node["name"]), copy=False)
            return self.frame_extras(s, node)
        if t in ("dataclass", "object"):
            cls, _, decode = _lookup(_expect(node.get("cls"), str, "a class name"))
            if t == "object":
                if decode is None:
                    raise ValueError(f"{node['cls']} is stored field by field, not by a codec")
                return decode(self(v))
            if not dataclasses.is_dataclass(cls) or decode is not None:
                raise ValueError(f"{node['cls']} is not stored field by field")
            fields = dataclasses.fields(cls)
            values = {k: self(x) for k, x in _expect(v, dict, "the fields").items()}
            if set(values) != {f.name for f in fields}:
                raise ValueError(f"{node['cls']}: fields {sorted(values)} do not match {[f.name for f in fields]}")
            obj = cls(**{f.name: values[f.name] for f in fields if f.init})
            for f in fields:
                if not f.init:
                    object.__setattr__(obj, f.name, values[f.name])
            return obj
        raise ValueError(f"unknown node type {t!r:.40}")

    def frame_extras(self, obj, node):
        attrs = self(node["attrs"])
        if type(attrs) is not dict:
            raise ValueError("attrs must be a dict")
        obj.attrs.update(attrs)
        obj.flags.allows_duplicate_labels = _expect(node["dup"], bool, "allows_duplicate_labels")
        return obj

    def values(self, node, n: int | None = None):
        import numpy as np
        import pandas as pd

        kind = _expect(node, dict, "column values").get("k")
        if kind == "numpy":
            out = self.array(node.get("m"))
        elif kind == "object":
            items = [self(x) for x in _expect(node.get("v"), list, "object values")]
            out = np.empty(len(items), dtype=object)
            for i, x in enumerate(items):
                out[i] = x
        elif kind == "string":
            items = _expect(node.get("v"), list, "string values")
            if any(x is not None and type(x) is not str for x in items) or node.get("storage") not in _STRING_STORAGES:
                raise ValueError("string values must be strings or None, stored as python or pyarrow")
            na = {"NA": pd.NA, "nan": np.nan}[node.get("na")]
            out = pd.array(items, dtype=pd.StringDtype(storage=node["storage"], na_value=na))
        elif kind == "category":
            dtype = pd.CategoricalDtype(self.index(node["categories"]), ordered=_expect(node["ordered"], bool, "ordered"))
            out = pd.Categorical.from_codes(self.array(node.get("codes")), dtype=dtype)
        else:
            raise ValueError(f"unknown kind of column values {kind!r:.40}")
        if out.ndim != 1 or (n is not None and len(out) != n):
            raise ValueError(f"a column of {len(out)} values for an index of {n}")
        return out

    def index(self, node):
        import pandas as pd

        t = _expect(node, dict, "an index").get("t")
        if t == "RangeIndex":
            start, stop, step = (_expect(node[k], int, k) for k in ("start", "stop", "step"))
            return pd.RangeIndex(start, stop, step, name=self(node["name"]))
        if t == "MultiIndex":
            levels = [self.index(lv) for lv in _expect(node["levels"], list, "levels")]
            codes = [self.array(c) for c in _expect(node["codes"], list, "codes")]
            names = [self(x) for x in _expect(node["names"], list, "names")]
            return pd.MultiIndex(levels=levels, codes=codes, names=names)
        if t == "Index":
            values = _expect(node["values"], dict, "index values")
            dtype = object if values.get("k") == "object" else None
            return pd.Index(self.values(values), dtype=dtype, name=self(node["name"]), copy=False)
        raise ValueError(f"unknown index type {t!r:.40}")


def _pack(tree, arrays: dict) -> bytes:
    import numpy as np

    manifest = json.dumps({"schema": _SCHEMA, "version": FORMAT, "tree": tree}, ensure_ascii=True,
                          allow_nan=False, separators=(",", ":")).encode()
    buf = io.BytesIO()
    np.savez(buf, **{_MANIFEST: np.frombuffer(manifest, dtype=np.uint8)}, **arrays)
    return buf.getvalue()


def _dumps(obj) -> bytes:
    enc = _Encoder()
    return _pack(enc(obj), enc.arrays)


def _unpack(payload: bytes):
    import numpy as np

    with np.load(io.BytesIO(payload), allow_pickle=False) as z:
        arrays = {k: z[k] for k in z.files}
    manifest = arrays.pop(_MANIFEST, None)
    if manifest is None or manifest.dtype != np.uint8 or manifest.ndim != 1:
        raise ValueError("no manifest")
    m = json.loads(manifest.tobytes().decode("utf-8"))
    if type(m) is not dict or m.get("schema") != _SCHEMA or m.get("version") != FORMAT:
        raise ValueError(f"not a {_SCHEMA} of version {FORMAT}")
    return _Decoder(arrays)(m.get("tree"))


# -- a cache folder: its checks, its key, its entries -----------------------------------------
def _writable_folder(folder: Path, what: str) -> None:
    if folder.exists() and not folder.is_dir():
        raise ValueError(f"{CACHE_ENV}={str(folder)!r}: {what} is not a folder (a file is in its place); name a "
                         f"folder for the cache, or unset {CACHE_ENV} to compute without one")
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ValueError(f"{CACHE_ENV}={str(folder)!r}: {what} cannot be created ({exc.strerror or exc}); name "
                         f"a folder you can write, or unset {CACHE_ENV}") from None
    if not os.access(folder, os.W_OK | os.X_OK):
        raise ValueError(f"{CACHE_ENV}={str(folder)!r}: {what} is not writable; name a folder you can write, or "
                         f"unset {CACHE_ENV}")


def _create_key(path: Path) -> None:
    tmp = temp_file(path)   # 0600, and named so that a killed writer's is removed
    try:
        with open(tmp, "wb") as f:
            f.write(secrets.token_bytes(32))
            f.flush()
            os.fsync(f.fileno())
        try:  # a hard link never replaces the key another process made meanwhile
            os.link(tmp, path)
        except FileExistsError:
            pass
    finally:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)


def _signing_key(folder: Path) -> bytes:
    path = folder / KEY_FILE
    fix = "entries signed with it prove nothing; delete it (a new key is made, every entry is recomputed) or unset " \
          f"{CACHE_ENV}"
    for attempt in range(2):
        try:
            fd = os.open(path, os.O_RDONLY | getattr(os, "O_NOFOLLOW", 0))
        except FileNotFoundError:
            if attempt:
                break
            try:
                _create_key(path)
            except OSError as exc:
                raise ValueError(f"{CACHE_ENV}={str(folder)!r}: cannot create the signing key {path} "
                                 f"({exc.strerror or exc})") from None
            continue
        except OSError as exc:
            raise ValueError(f"{path}: the cache's signing key cannot be opened ({exc.strerror or exc}; it must be "
                             f"a regular file, mode 0600); {fix}") from None
        with os.fdopen(fd, "rb") as f:
            st = os.fstat(f.fileno())
            key_bytes = f.read(33)
        uid = os.geteuid() if hasattr(os, "geteuid") else st.st_uid
        if not stat.S_ISREG(st.st_mode):
            problem = "is not a regular file"
        elif st.st_uid != uid:
            problem = f"is owned by uid {st.st_uid}, not by this user (uid {uid})"
        elif st.st_mode & 0o077:
            problem = f"has mode {stat.S_IMODE(st.st_mode):04o}: others may read or change it (it must be 0600)"
        elif len(key_bytes) != 32:
            problem = f"holds {len(key_bytes)} bytes, not a 32-byte key"
        else:
            return key_bytes
        raise ValueError(f"{path}: the cache's signing key {problem}; {fix}")
    raise ValueError(f"{path}: the cache's signing key vanished while it was made")


class _Store:
    """One ``name`` of one cache folder, checked (and its stale temporary files removed) before any work."""

    def __init__(self, folder: Path, name: str):
        _writable_folder(folder, "the cache folder")
        self.sub = folder / name
        _writable_folder(self.sub, f"its subfolder {name!r}")
        self.name = name
        self.secret = _signing_key(folder)
        remove_stale_tmp(folder)                      # the key's; the folder itself may hold others' files
        remove_stale_tmp(self.sub, cache_folder=True)

    def path(self, entry_key: str) -> Path:
        return self.sub / f"{entry_key}{_SUFFIX}"

    def _mac(self, entry_key: str, payload: bytes) -> bytes:
        head = b"\0".join([_MAGIC, str(FORMAT).encode(), self.name.encode(), entry_key.encode()]) + b"\0"
        return hmac.new(self.secret, head + payload, hashlib.sha256).hexdigest().encode()

    def read(self, entry_key: str):
        path = self.path(entry_key)
        try:  # a planted symlink, FIFO or device is refused, not followed or waited on
            fd = os.open(path, os.O_RDONLY | getattr(os, "O_NOFOLLOW", 0) | getattr(os, "O_NONBLOCK", 0))
        except FileNotFoundError:
            return _MISS
        except OSError as exc:
            return self._refuse(path, f"cannot be read ({exc.strerror or exc}: a symbolic link?)")
        with os.fdopen(fd, "rb") as f:
            if not stat.S_ISREG(os.fstat(f.fileno()).st_mode):
                return self._refuse(path, "is not a regular file")
            try:
                data = f.read()
            except OSError as exc:
                return self._refuse(path, f"cannot be read ({exc.strerror or exc})")
        parts = data.split(b"\n", 3)
        if len(parts) < 4 or parts[0] != _MAGIC:
            return self._refuse(path, "is not a fishlib cache entry (foreign, empty or truncated)")
        if parts[1] != str(FORMAT).encode():
            return self._refuse(path, f"has entry format {parts[1][:16]!r}, this fishlib reads {FORMAT}")
        if not hmac.compare_digest(parts[2], self._mac(entry_key, parts[3])):
            return self._refuse(path, "does not match its signature (doctored, truncated, moved from another key, or "
                                      "signed with another folder's key)")
        try:
            return _unpack(parts[3])
        except Exception as exc:  # signed by us, yet unreadable: a fishlib bug, but the work can still be done
            return self._refuse(path, f"cannot be decoded ({type(exc).__name__}: {exc})")

    @staticmethod
    def _refuse(path: Path, reason: str):
        _warn(f"{path} {reason}; computing it again and replacing it")
        return _MISS

    def write(self, entry_key: str, result) -> None:
        path = self.path(entry_key)
        try:
            payload = _dumps(result)
        except (TypeError, ValueError, RecursionError) as exc:
            _warn(f"the {self.name!r} result is not cached: {exc}")
            return
        data = b"\n".join([_MAGIC, str(FORMAT).encode(), self._mac(entry_key, payload), payload])
        try:
            _write_bytes(path, data)
        except OSError as exc:
            _warn(f"could not store {path} ({exc}); the result is returned but not cached")


def _write_bytes(path: Path, data: bytes) -> None:
    atomic_write(path, data)


def _paths(name: str, paths) -> list[Path]:
    """``paths`` as a list of Paths, if it is an iterable of str or path-like (not one path itself)."""
    if isinstance(paths, (str, bytes, os.PathLike)) or not isinstance(paths, Iterable):
        raise TypeError(f"{name} must be a list of paths (not one path), got {paths!r:.80}")
    paths = list(paths)
    bad = [p for p in paths if not isinstance(p, (str, os.PathLike))]
    if bad:
        raise TypeError(f"{name} must hold paths (str or path-like), got {bad[0]!r:.80}")
    return [Path(p) for p in paths]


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

    Parameters
    ----------
    paths : iterable of Path
        Files and folders (default: fishlib and data).

    Examples
    --------
    >>> fingerprint() == fingerprint()
    True
    """
    h = hashlib.sha256()
    for name, path in _files(_paths("paths", paths)):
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
    """The cache key of ``name`` under ``config``, fishlib's fingerprint, the numeric stack and :data:`FORMAT`.

    ``config`` is free: any keys (every key and value is part of the key; a dict is required).

    Parameters
    ----------
    name : str
        The kind of result (a folder of the cache).
    config : dict
        Everything the result depends on besides fishlib's source (any keys).

    Examples
    --------
    >>> key("x", {"seed": 0}) == key("x", {"seed": 0}) != key("x", {"seed": 1})
    True
    """
    import numpy
    import pandas

    _check_name(name)
    _check_config("config", config)
    h = hashlib.sha256()
    _digest({"name": name, "config": config, "fishlib": fingerprint(), "format": FORMAT,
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


def _check_name(name) -> None:
    if not isinstance(name, str):
        raise TypeError(f"name must be a string, got {type(name).__name__}")
    if not _NAME.match(name):
        raise ValueError(f"name must be letters, digits, '_', '.' or '-' (a folder of the cache), got {name!r}")


def _check_config(what: str, config) -> None:
    if not isinstance(config, dict):
        raise TypeError(f"{what} must be a dict (what the result depends on), got {type(config).__name__}")


def entry_path(name: str, config: dict[str, Any]) -> Path | None:
    """The file :func:`cached` reads and writes for (``name``, ``config``), or None when caching is off.

    ``config`` is free: any keys (as in :func:`key`).

    Parameters
    ----------
    name : str
        The kind of result (a folder of the cache).
    config : dict
        Everything the result depends on besides fishlib's source (any keys).

    Examples
    --------
    >>> saved = os.environ.pop(CACHE_ENV, None)
    >>> entry_path("sum", {"n": 10}) is None
    True
    >>> os.environ[CACHE_ENV] = "_build/.fishlib_cache"
    >>> p = entry_path("sum", {"n": 10})
    >>> p.parent, p.name == key("sum", {"n": 10}) + ".entry"
    (PosixPath('_build/.fishlib_cache/sum'), True)
    >>> del os.environ[CACHE_ENV]
    >>> if saved is not None:
    ...     os.environ[CACHE_ENV] = saved
    """
    _check_name(name)
    _check_config("config", config)
    folder = cache_dir()
    return None if folder is None else folder / name / f"{key(name, config)}{_SUFFIX}"


def cached(name: str, config: dict[str, Any], compute: Callable[[], T]) -> T:
    """``compute()``, or its result stored under (``name``, ``config``, fingerprint) by an earlier call.

    ``config`` holds everything that the result depends on besides fishlib's source (a
    scenario, the seed, the options): values, arrays, dataclasses and containers of them.
    ``config`` is free: any keys (the cache cannot know what a result depends on).
    Without ``$FISHLIB_CACHE_DIR`` this is just ``compute()``. A stored result is a signed
    entry of data (see the module's docstring), never a pickle; one that is missing is
    computed, one that is damaged, doctored or foreign is warned about (:class:`CacheWarning`,
    naming the file), computed again and replaced. A folder that cannot hold a cache is a
    ValueError before ``compute`` runs.

    Parameters
    ----------
    name : str
        The kind of result (a folder of the cache).
    config : dict
        Everything the result depends on besides fishlib's source (any keys).
    compute : callable
        ``compute()`` computes the result.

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
    _check_config("config", config)
    if not callable(compute):
        raise TypeError(f"compute must be a callable taking no arguments, got {type(compute).__name__}")
    return cached_many(name, [config], lambda missing: [compute()])[0]


def cached_many(name: str, configs: list[dict[str, Any]], compute: Callable[[list[int]], list]) -> list:
    """:func:`cached` for several configs, the missing ones computed in one call.

    ``compute(indices)`` returns the results of ``configs[i]`` for the given indices, in their
    order: all of them without ``$FISHLIB_CACHE_DIR``, else those not stored yet. Results that
    are cheaper together (agents trained in one lock-step) are computed together.

    Parameters
    ----------
    name : str
        The kind of result (a folder of the cache).
    configs : list of dict
        One config per result.
    compute : callable
        ``compute(indices)``: the results of those configs, in their order.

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
    _check_name(name)
    if not isinstance(configs, list):
        raise TypeError(f"configs must be a list of dicts, got {type(configs).__name__}")
    for i, c in enumerate(configs):
        _check_config(f"configs[{i}]", c)
    if not callable(compute):
        raise TypeError(f"compute must be a callable taking a list of indices, got {type(compute).__name__}")
    folder = cache_dir()
    out: list = [None] * len(configs)
    if folder is None:
        store, keys, missing = None, [None] * len(configs), list(range(len(configs)))
    else:
        store, keys, missing = _Store(folder, name), [key(name, c) for c in configs], []
        for i, k in enumerate(keys):
            out[i] = store.read(k)
            if out[i] is _MISS:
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
    if store is not None:
        for i in unique:
            store.write(keys[i], results[i])
    return out


def clear_if_changed(stamp: Path, inputs: Iterable[Path], outputs: Iterable[Path]) -> bool:
    """Remove ``outputs`` unless ``stamp`` holds the current fingerprint of ``inputs``; True if removed.

    The stamp is then (re)written, so the next call with unchanged inputs keeps the outputs.
    A missing stamp counts as a change.

    Parameters
    ----------
    stamp : Path
        The stamp file holding the last fingerprint.
    inputs : iterable of Path
        Files and folders whose bytes count.
    outputs : iterable of Path
        Files and folders removed on a change.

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
    if not isinstance(stamp, (str, os.PathLike)):
        raise TypeError(f"stamp must be a path, got {type(stamp).__name__}")
    stamp = Path(stamp)
    outputs = _paths("outputs", outputs)
    current = fingerprint(_paths("inputs", inputs))
    if stamp.is_file() and stamp.read_text().strip() == current:
        return False
    for out in outputs:
        if out.is_dir():
            shutil.rmtree(out)
        elif out.exists():
            out.unlink()
    stamp.parent.mkdir(parents=True, exist_ok=True)
    write_atomic(stamp, lambda tmp: tmp.write_text(current + "\n"))
    return True


def main(argv: list[str] | None = None) -> int:
    """``cache.py stamp STAMP INPUT... --clear OUTPUT...``: :func:`clear_if_changed` for make.

    Parameters
    ----------
    argv : list of str, optional
        The command line; None: ``sys.argv[1:]``.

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
