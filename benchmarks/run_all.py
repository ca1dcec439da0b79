"""Run every benchmark in this folder (each prints ratios against a baseline of the same run).

Every benchmark runs even if an earlier one fails; the exit code is 1 if any failed.
"""
import importlib.util
import pathlib
import sys
import time

here = pathlib.Path(__file__).parent
failed = []
t_all = time.perf_counter()
for path in sorted(here.glob("bench_*.py")):
    print(f"== {path.name}", flush=True)
    t0 = time.perf_counter()
    spec = importlib.util.spec_from_file_location(path.stem, path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    if mod.main():
        failed.append(path.name)
    print(f"== {path.name}: {time.perf_counter() - t0:.0f} s", flush=True)
print(f"== all benchmarks: {time.perf_counter() - t_all:.0f} s; " + (f"FAILED: {', '.join(failed)}" if failed else "all passed"))
sys.exit(1 if failed else 0)
