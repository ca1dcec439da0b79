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
the named benchmarks.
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
out = report.out_dir()
names = sys.argv[1:] or sorted(p.name for p in here.glob("bench_*.py"))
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
wall = time.perf_counter() - t_all
load1 = report.load()

sections = {}
for path in sorted(out.glob("*.json")):
    if path.name != "summary.json":
        rec = json.loads(path.read_text())
        sections[rec["name"]] = rec
cpu_total = sum(r["cpu_s"] for r in runs)
md = [f"Measured {started:%Y-%m-%d %H:%M} UTC on {report.machine()}. Load average (1 minute, all users) "
      f"{load0:.1f} at start, {load1:.1f} at end, on {os.cpu_count()} cores"
      + (" shared with other work: the absolute times move with the load; the ratios, measured with the "
         "peers interleaved in one run, are the result." if max(load0, load1) > 0.5 * (os.cpu_count() or 1)
         else ".")
      + f" `make bench`: {wall:.0f} s wall, {cpu_total:.0f} s CPU"
      + (f"; FAILED: {', '.join(failed)}." if failed else "; every check passed."), ""]
floors = [f"- {'MET' if f['met'] else 'NOT MET'} {f['text']}" for rec in sections.values() for f in rec.get("floors", [])]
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
    md += ["", f"({r['wall_s']:.0f} s wall; load average {rec['load_start']:.1f} at start, {rec['load_end']:.1f} "
               f"at end.)", ""]
text = "\n".join(md).rstrip() + "\n"
(out / "summary.md").write_text(text)
(out / "summary.json").write_text(json.dumps({"started_utc": started.isoformat(), "machine": report.machine(),
                                              "cores": os.cpu_count(), "load_start": load0, "load_end": load1,
                                              "wall_s": wall, "runs": runs, "failed": failed,
                                              "sections": sections}, indent=1) + "\n")
print(f"\n== summary ({out / 'summary.md'})\n\n{text}")
print(f"== all benchmarks: {wall:.0f} s; " + (f"FAILED: {', '.join(failed)}" if failed else "all passed"))
sys.exit(1 if failed else 0)
