"""Atomic file writes: a reader sees the old whole file or the new whole file, never a part.

The new content goes to a temporary file in the target's folder
(``.<name>.<host>.<pid>.<random>.tmp``, :func:`temp_file`), is flushed to disk, and replaces
the target with :func:`os.replace` (atomic on POSIX and Windows when both are on one file
system). A writer killed mid-write leaves only its temporary file; the next write to the
same target removes the temporaries whose writer is no longer running (or that are older
than :data:`STALE_AFTER_S`), so none accumulate (:func:`remove_stale_temps`);
:func:`remove_stale_in` does the same for every target of a folder (the cache's). A writer
on another host (a shared folder) is never judged by its pid, only by its file's age.

This module imports only the standard library: ``fishlib/cache.py`` uses it when run as a
script, before fishlib can be imported.
"""
from __future__ import annotations

import contextlib
import os
import re
import socket
import stat
import tempfile
import time
from pathlib import Path
from typing import Callable

#: A temporary file older than this (seconds) is stale even if a process with its pid runs.
STALE_AFTER_S = 24 * 3600.0
#: This host, as temporary files name it (letters, digits and '-').
HOST = re.sub(r"[^A-Za-z0-9-]", "-", socket.gethostname())[:40] or "host"
if HOST.isdigit():   # a name of digits only would read as a pid
    HOST = "h" + HOST
# mkstemp makes 0600 files; a new target gets the mode open() would give it (read once, at import)
_UMASK = os.umask(0o022)
os.umask(_UMASK)
# what follows ".<target>." in a temporary file's name: "<host>.<pid>.<random>.tmp", or
# "<pid>.<random>.tmp" (written before the host was named: this host's)
_REST = re.compile(r"^(?:(?P<host>[A-Za-z0-9-]*[A-Za-z-][A-Za-z0-9-]*)\.)?(?P<pid>\d+)\.[A-Za-z0-9_]+\.tmp$")
# a whole name, whatever the target (only names with a host: without one, the target is ambiguous)
_ANY = re.compile(r"^\.(?P<target>.+)\.(?P<host>[A-Za-z0-9-]+)\.(?P<pid>\d+)\.[A-Za-z0-9_]+\.tmp$")


def _path(name: str, value) -> Path:
    if not isinstance(value, (str, os.PathLike)) or not str(value):
        raise TypeError(f"{name} must be a path (str or path-like), got {value!r:.80}")
    return Path(value)


def _age(max_age_s) -> float:
    ok = isinstance(max_age_s, (int, float)) and not isinstance(max_age_s, bool) and max_age_s >= 0
    if not ok or max_age_s != max_age_s:   # NaN
        raise ValueError(f"max_age_s must be a number of seconds >= 0 (inf: never by age), got {max_age_s!r}")
    return float(max_age_s)


def _prefix(target: Path) -> str:
    return f".{target.name}."


def _alive(pid: int) -> bool:
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:   # e.g. someone else's process: assume it is a live writer
        return True
    return True


def _stale(host: str | None, pid: int, mtime: float, max_age_s: float, now: float) -> bool:
    dead = (host is None or host == HOST) and not _alive(pid)
    return dead or now - mtime > max_age_s


def _remove(path: str, removed: list) -> None:
    with contextlib.suppress(OSError):   # another cleaner may have removed it first
        os.unlink(path)
        removed.append(Path(path))


def _regular_files(folder):
    """(entry, stat) of the regular files of ``folder`` (none if it cannot be listed)."""
    try:
        entries = list(os.scandir(folder))
    except OSError:
        return
    for entry in entries:
        if not entry.name.endswith(".tmp"):
            continue
        try:
            st = entry.stat(follow_symlinks=False)
        except OSError:
            continue
        if stat.S_ISREG(st.st_mode):
            yield entry, st


def remove_stale_temps(target, max_age_s: float = STALE_AFTER_S) -> list[Path]:
    """Remove the temporary files that killed writers of ``target`` left; returns them.

    A temporary file is stale when the process whose pid its name carries ran on this host
    and is no longer running, or when it is older than ``max_age_s`` (default
    :data:`STALE_AFTER_S`); ``max_age_s=inf`` never removes by age, only the files of writers
    that are no longer running. Other files are never touched. A relative ``target`` is
    relative to the current folder (a bare name is a file there); a folder that does not
    exist holds no temporary files: nothing is removed.

    Parameters
    ----------
    target : str or Path
        The file written (relative to the current folder if relative).
    max_age_s : float
        Age (s) beyond which a temporary file is stale whoever wrote it; inf: never by age.

    Examples
    --------
    >>> with tempfile.TemporaryDirectory() as folder:
    ...     left = Path(folder, ".table.csv.4194311.x1y2.tmp")   # a pid no process has
    ...     _ = left.write_text("half a tab")
    ...     [p.name for p in remove_stale_temps(Path(folder, "table.csv"))], left.exists()
    (['.table.csv.4194311.x1y2.tmp'], False)
    """
    target, max_age_s = _path("target", target), _age(max_age_s)
    folder = target.parent if str(target.parent) else Path(".")
    prefix, removed, now = _prefix(target), [], time.time()
    for entry, st in _regular_files(folder):
        m = _REST.match(entry.name[len(prefix):]) if entry.name.startswith(prefix) else None
        if m is not None and _stale(m["host"], int(m["pid"]), st.st_mtime, max_age_s, now):
            _remove(entry.path, removed)
    return removed


def remove_stale_in(folder, max_age_s: float = STALE_AFTER_S, legacy: tuple = ()) -> list[Path]:
    """Remove the stale temporary files of every target in ``folder``; returns them.

    Stale as in :func:`remove_stale_temps`, for the files named ``.<target>.<host>.<pid>.<random>.tmp``
    by :func:`temp_file`, whatever their target; and files whose name matches one of the
    compiled patterns ``legacy`` (older writers' names) once older than ``max_age_s``;
    ``max_age_s=inf`` never removes by age, only the files of writers that are no longer
    running. Other files are never touched: the folder may be the user's. A folder that
    does not exist holds no temporary files: nothing is removed.

    Parameters
    ----------
    folder : str or Path
        The folder.
    max_age_s : float
        Age (s) beyond which a temporary file is stale whoever wrote it; inf: never by age.
    legacy : tuple of re.Pattern
        Name patterns of older writers' temporary files.

    Examples
    --------
    >>> with tempfile.TemporaryDirectory() as folder:
    ...     left = Path(folder, f".a.bin.{HOST}.4194311.x1y2.tmp")   # a pid no process has
    ...     _ = left.write_bytes(b"half")
    ...     mine = Path(folder, "notes.tmp")
    ...     _ = mine.write_text("not fishlib's")
    ...     [p.name == left.name for p in remove_stale_in(folder)], mine.exists()
    ([True], True)
    """
    folder, max_age_s = _path("folder", folder), _age(max_age_s)
    if not (isinstance(legacy, (tuple, list)) and all(isinstance(p, re.Pattern) for p in legacy)):
        raise TypeError(f"legacy must be a tuple of compiled regular expressions, got {legacy!r:.80}")
    removed, now = [], time.time()
    for entry, st in _regular_files(folder):
        m = _ANY.match(entry.name)
        if m is not None:
            if _stale(m["host"], int(m["pid"]), st.st_mtime, max_age_s, now):
                _remove(entry.path, removed)
        elif any(p.match(entry.name) for p in legacy) and now - st.st_mtime > max_age_s:
            _remove(entry.path, removed)
    return removed


def temp_file(target) -> Path:
    """A new, empty temporary file (mode 0600) beside ``target``, named so that cleaners know its writer.

    A relative ``target`` is relative to the current folder (a bare name is a file there);
    a folder that does not exist raises FileNotFoundError.

    Parameters
    ----------
    target : str or Path
        The file written (relative to the current folder if relative).

    Examples
    --------
    >>> with tempfile.TemporaryDirectory() as folder:
    ...     tmp = temp_file(Path(folder, "a.bin"))
    ...     tmp.name.startswith(f".a.bin.{HOST}.{os.getpid()}.") and tmp.name.endswith(".tmp")
    True
    """
    target = _path("target", target)
    if not target.parent.is_dir():
        raise FileNotFoundError(f"cannot write {target}: its folder {target.parent} does not exist")
    fd, name = tempfile.mkstemp(dir=target.parent, prefix=f"{_prefix(target)}{HOST}.{os.getpid()}.", suffix=".tmp")
    os.close(fd)
    return Path(name)


def fsync_dir(folder) -> None:
    """Flush a folder's entries (a rename in it) to disk, where the system allows it.

    A folder that does not exist raises FileNotFoundError (NotADirectoryError for a file).

    Parameters
    ----------
    folder : str or Path
        The folder.

    Examples
    --------
    >>> fsync_dir(tempfile.gettempdir())
    """
    folder = _path("folder", folder)
    if not folder.exists():
        raise FileNotFoundError(f"folder {str(folder)!r} does not exist")
    if not folder.is_dir():
        raise NotADirectoryError(f"folder {str(folder)!r} is not a folder")
    with contextlib.suppress(OSError):   # not every system can open a folder
        fd = os.open(folder, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)


def write_atomic(target, write: Callable[[Path], None] | bytes, mode: int | None = None) -> Path:
    """Write ``target`` atomically: ``write(tmp)`` fills a temporary file, which then replaces it.

    ``write`` receives the temporary file's path (in the target's folder) and must write the
    whole content there; or it is the content itself, as bytes. If it raises, the temporary
    file is removed and ``target`` is left as it was. Stale temporaries of earlier, killed
    writers are removed first (:func:`remove_stale_temps`). The file gets ``mode`` if given,
    else the mode of the file it replaces, else the one ``open`` would give it. A relative
    ``target`` is relative to the current folder (a bare name is a file there).

    Parameters
    ----------
    target : str or Path
        The file written (relative to the current folder if relative).
    write : callable or bytes
        ``write(tmp_path)`` writing the whole content, or the content itself.
    mode : int, optional
        The file's permission bits; None: the umask's default.

    Examples
    --------
    >>> with tempfile.TemporaryDirectory() as folder:
    ...     path = write_atomic(Path(folder, "note.txt"), lambda tmp: tmp.write_text("whole"))
    ...     raw = write_atomic(Path(folder, "raw.bin"), b"bytes", mode=0o600)
    ...     path.read_text(), oct(raw.stat().st_mode & 0o777), sorted(p.name for p in Path(folder).iterdir())
    ('whole', '0o600', ['note.txt', 'raw.bin'])
    """
    target = _path("target", target)
    if mode is not None and not (isinstance(mode, int) and not isinstance(mode, bool) and 0 <= mode <= 0o7777):
        raise TypeError(f"mode must be None or a file mode in [0, 0o7777], got {mode!r}")
    if not (callable(write) or isinstance(write, (bytes, bytearray, memoryview))):
        raise TypeError(f"write must be a callable taking the temporary path, or bytes, got {type(write).__name__}")
    remove_stale_temps(target)
    tmp = temp_file(target)
    try:
        if mode is None:
            mode = target.stat().st_mode & 0o7777 if target.exists() else 0o666 & ~_UMASK
        os.chmod(tmp, mode)
        if callable(write):
            write(tmp)
        else:
            tmp.write_bytes(write)
        with open(tmp, "rb+") as f:   # on disk before the rename, or a crash could keep an empty file
            os.fsync(f.fileno())
        os.replace(tmp, target)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            tmp.unlink()
        raise
    fsync_dir(target.parent)   # the rename itself on disk
    return target


__all__ = ["HOST", "STALE_AFTER_S", "fsync_dir", "remove_stale_in", "remove_stale_temps", "temp_file",
           "write_atomic"]
