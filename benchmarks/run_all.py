"""Run every benchmark in this folder (each prints ratios against a baseline of the same run).

Each benchmark runs as its own ``python bench_x.py`` process: a module loaded by file path
cannot hand its functions to a process pool (pickle looks them up by module name, which such
a module does not have under that name), and one benchmark's crash or memory cannot touch
the next. Every benchmark runs even if an earlier one fails.

Each benchmark leaves its section in ``_build/bench/<name>.json`` (``benchmarks/report.py``);
this script gathers them, with the machine (CPU model, cores), the date and the load average,
into ``_build/bench/summary.md`` and ``summary.json``, and prints the summary last.
``tools/bench_readme.py`` puts ``summary.md`` into the README's benchmark section.

The exit code is 1 if any benchmark failed (a crash, or a check that makes its numbers
meaningless, such as unequal costs); a speed floor that is not met is reported as NOT MET in
the summary, not as a failure. ``python benchmarks/run_all.py bench_mpc.py ...`` runs only
the named benchmarks; ``--resummarise`` runs none and writes ``summary.md`` again from the
last run's ``summary.json`` (the same numbers, in this script's current layout); ``--merge DIR ...``
gathers the ``summary.json`` of several runs, each of some benchmarks (``FISHLIB_BENCH_OUT=DIR``),
into one summary that says so.
"""
import datetime
import json
import os
import pathlib
import subprocess
import sys
import time

import report

here = pathlib.Path(__file__).resolve().parent


def summarise(meta: dict) -> str:
    """summary.md's text from a run's record (what summary.json holds)."""
    sections, runs, failed = meta["sections"], meta["runs"], meta["failed"]
    started = datetime.datetime.fromisoformat(meta["started_utc"])
    load0, load1, cores = meta["load_start"], meta["load_end"], meta["cores"]
    cpu_total = sum(r["cpu_s"] for r in runs)
    md = [f"Measured {started:%Y-%m-%d %H:%M} UTC on {meta['machine']}. Load average (1 minute, all users) "
          f"{load0:.1f} at start, {load1:.1f} at end, on {cores} cores"
          + (" shared with other work: the absolute times move with the load; the ratios, measured with the "
             "peers interleaved in one run, are the result." if max(load0, load1) > 0.5 * (cores or 1) else ".")
          + (f" The scripts ran in {meta['merged_from']} `run_all.py` processes, partly at the same time (merged with "
             f"`--merge`), {meta['wall_s']:.0f} s wall from the first start to the last end, {cpu_total:.0f} s CPU"
             if meta.get("merged_from") else f" `make bench`: {meta['wall_s']:.0f} s wall, {cpu_total:.0f} s CPU")
          + (f"; FAILED: {', '.join(failed)}." if failed else "; every check passed."), ""]
    floors = [f"- {'MET' if f['met'] else 'NOT MET'} {f['text']}" for rec in sections.values()
              for f in rec.get("floors", [])]
    if floors:
        md += ["**The speed floors of issue 21** (each ratio of this run):", "", *floors, ""]
    for r in runs:
        rec = sections.get(r["script"].removeprefix("bench_").removesuffix(".py"))
        if rec is None:
            md += [f"### {r['script']}", "", f"No section: the script ended with exit code {r['exit']}.", ""]
            continue
        md += [f"### {rec['title']}", "", rec["markdown"].rstrip(), ""]
        md += [f"- {'PASS' if c['ok'] else 'FAIL'} {c['text']}" for c in rec["checks"]]
        md += [f"- {'MET' if f['met'] else 'NOT MET'} {f['text']}" for f in rec.get("floors", [])]
        md += ["", f"({r['wall_s']:.0f} s wall; load average {rec['load_start']:.1f} at start, "
                   f"{rec['load_end']:.1f} at end.)", ""]
    return "\n".join(md).rstrip() + "\n"


def merge(metas: list) -> dict:
    """One record from several runs of some benchmarks each (run partly at the same time, say).

    A script in several runs: the last run given that has it wins (its run and its section).
    """
    runs, sections = {}, {}
    for m in metas:
        for r in m["runs"]:
            runs[r["script"]] = r
            key = r["script"].removeprefix("bench_").removesuffix(".py")
            sections.pop(key, None)
            if key in m["sections"]:
                sections[key] = m["sections"][key]
    starts = [datetime.datetime.fromisoformat(m["started_utc"]) for m in metas]
    end = max(t + datetime.timedelta(seconds=m["wall_s"]) for t, m in zip(starts, metas))
    order = sorted(range(len(metas)), key=lambda k: starts[k])
    return {"started_utc": min(starts).isoformat(), "machine": metas[0]["machine"], "cores": metas[0]["cores"],
            "load_start": metas[order[0]]["load_start"], "load_end": max(metas, key=lambda m: m["wall_s"])["load_end"],
            "wall_s": (end - min(starts)).total_seconds(),
            "runs": sorted(runs.values(), key=lambda r: r["script"]),
            "failed": [f"{r['script']} (exit {r['exit']})" for r in sorted(runs.values(), key=lambda r: r["script"])
                       if r["exit"]],
            "sections": {k: v for k, v in sections.items() if f"bench_{k}.py" in runs},
            "merged_from": len(metas)}


def run(names, out) -> dict:
    """Run the benchmarks, each in its own process; the run's record (summary.json's content)."""
    for stale in out.glob("*.json"):
        stale.unlink()
    env = {**os.environ, "FISHLIB_BENCH_OUT": str(out)}
    failed, runs = [], []
    load0, t_all = report.load(), time.perf_counter()
    started = datetime.datetime.now(datetime.timezone.utc)
    for name in names:
        print(f"== {name}", flush=True)
        t0, c0 = time.perf_counter(), os.times()
        code = subprocess.run([sys.executable, str(here / name)], cwd=here.parent, env=env).returncode
        c1 = os.times()
        runs.append({"script": name, "exit": code, "wall_s": time.perf_counter() - t0,
                     "cpu_s": (c1.children_user - c0.children_user) + (c1.children_system - c0.children_system)})
        if code:
            failed.append(f"{name} (exit {code})")
        print(f"== {name}: {runs[-1]['wall_s']:.0f} s", flush=True)
    sections = {}
    for path in sorted(out.glob("*.json")):
        rec = json.loads(path.read_text())
        sections[rec["name"]] = rec
    return {"started_utc": started.isoformat(), "machine": report.machine(), "cores": os.cpu_count(),
            "load_start": load0, "load_end": report.load(), "wall_s": time.perf_counter() - t_all, "runs": runs,
            "failed": failed, "sections": sections}


def main(argv) -> int:
    out = report.out_dir()
    if argv == ["--resummarise"]:
        meta = json.loads((out / "summary.json").read_text())
    elif argv[:1] == ["--merge"]:
        meta = merge([json.loads((pathlib.Path(d) / "summary.json").read_text()) for d in argv[1:]])
        (out / "summary.json").write_text(json.dumps(meta, indent=1) + "\n")
    else:
        meta = run(argv or sorted(p.name for p in here.glob("bench_*.py")), out)
        (out / "summary.json").write_text(json.dumps(meta, indent=1) + "\n")
    text = summarise(meta)
    (out / "summary.md").write_text(text)
    print(f"\n== summary ({out / 'summary.md'})\n\n{text}")
    failed = meta["failed"]
    print(f"== all benchmarks: {meta['wall_s']:.0f} s; " + (f"FAILED: {', '.join(failed)}" if failed else "all passed"))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
