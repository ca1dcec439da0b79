"""What a benchmark hands to ``run_all.py``: its markdown section and its PASS/FAIL checks.

Each ``bench_*.py`` prints as it goes and, at the end, calls :func:`write`, which stores
``_build/bench/<name>.json`` (the section's markdown, the checks, the load average at start
and end). ``run_all.py`` gathers those files into ``_build/bench/summary.md`` and
``summary.json`` and prints the summary last; ``tools/bench_readme.py`` puts ``summary.md``
into the README. So the README's numbers are the benchmark's, never copied by hand.

The folder is ``FISHLIB_BENCH_OUT`` if set (``run_all.py`` sets it), else ``_build/bench``
at the repository root.
"""
from __future__ import annotations

import json
import os
import pathlib
import platform

ROOT = pathlib.Path(__file__).resolve().parent.parent


def out_dir() -> pathlib.Path:
    d = pathlib.Path(os.environ.get("FISHLIB_BENCH_OUT", ROOT / "_build" / "bench"))
    d.mkdir(parents=True, exist_ok=True)
    return d


def cpu_model() -> str:
    """The CPU's model name (``/proc/cpuinfo``), or what ``platform`` knows."""
    try:
        for line in pathlib.Path("/proc/cpuinfo").read_text().splitlines():
            if line.lower().startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def machine() -> str:
    """CPU model, cores seen by this process, Python: one line."""
    return f"{cpu_model()}, {os.cpu_count()} cores, Python {platform.python_version()}"


def load() -> float:
    """The 1-minute load average (runnable processes, all users)."""
    return os.getloadavg()[0]


def spread(values, fmt: str = "{:.2f}") -> str:
    """``median [min-max]`` of the values, each formatted with ``fmt``."""
    import numpy as np

    v = np.asarray(values, float)
    return f"{fmt.format(np.median(v))} [{fmt.format(v.min())}-{fmt.format(v.max())}]"


def write(name: str, title: str, markdown: str, checks: dict, load_start: float, floors: dict | None = None,
          extra: dict | None = None) -> int:
    """Store a benchmark's section; return its exit code: 1 if any check failed, else 0.

    ``checks`` (text -> passed) are what must hold for the numbers to mean anything (equal
    costs, identical tables): a failure fails ``make bench``. ``floors`` (text -> met) are the
    speed targets (issue 21): reported as MET or NOT MET with the ratio in the text, not a
    failure, since on a shared machine a target can be missed by the load alone. Both are
    printed here and listed under the section's markdown by ``run_all.py``.
    """
    floors = floors or {}
    lines = [("PASS " if ok else "FAIL ") + text for text, ok in checks.items()]
    lines += [("MET " if ok else "NOT MET ") + text for text, ok in floors.items()]
    for line in lines:
        print(line)
    rec = {"name": name, "title": title, "markdown": markdown.rstrip() + "\n",
           "checks": [{"text": t, "ok": bool(ok)} for t, ok in checks.items()],
           "floors": [{"text": t, "met": bool(ok)} for t, ok in floors.items()],
           "load_start": round(load_start, 2), "load_end": round(load(), 2), "machine": machine(),
           **(extra or {})}
    (out_dir() / f"{name}.json").write_text(json.dumps(rec, indent=1) + "\n")
    return 0 if all(checks.values()) else 1
