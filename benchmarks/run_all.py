"""Run every benchmark in this folder (each prints ratios against a baseline of the same run)."""
import importlib.util
import pathlib
import sys

here = pathlib.Path(__file__).parent
for path in sorted(here.glob("bench_*.py")):
    print(f"== {path.name}", flush=True)
    spec = importlib.util.spec_from_file_location(path.stem, path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    rc = mod.main()
    if rc:
        sys.exit(rc)
