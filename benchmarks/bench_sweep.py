"""Sweep throughput: seasons per second per controller, and scaling from 1 to 2 workers.

Everything is measured in this run, on Case 1 with 10 fish and a +/- 10 % box of plants:

1. Seasons per CPU second in this process (one core's worth, ``time.process_time``) for bang-bang, PID, a trained Q-learning policy, MPC1 with
   online estimation (``AdaptiveMPC1``, lockstep) and MPC1, MPC1 three ways:
   *before* (the loop as it was: the NLP built every season, one solver call a day),
   *cached* (solver built once per process, one call a day) and *lockstep* (the sweep's
   default: a chunk's MPC1 seasons share one mapped solver call a day), and *compiled*
   (lockstep with ``MPC1(compiled=True)``, the NLP's functions in C), and *newton*
   (lockstep with ``MPC1(solver="newton")``, one C call of the batched projected Newton solver
   a day). The ratios to *before* and the issue-21 floor (50 MPC1 seasons/s per core) are printed.
2. Scaling efficiency T(1 worker) / (2 T(2 workers)) of MPC1 cells with local processes
   (``ProcessPoolExecutor``) and a Dask ``LocalCluster``; workers are started and warmed
   before the clock starts (a real study amortises their start-up over many cells), and
   each time is the shorter of two runs.

On a shared machine the absolute numbers move with the load; the ratios of one run are the
result. Returns 1 (failure) only if a study's tables differ between executors; the floor is reported
MET or NOT MET (``benchmarks/report.py``).
"""
import argparse
import concurrent.futures as cf
import os
import sys
import time

import report  # benchmarks/report.py: the section run_all gathers

import fishlib
from fishlib.controllers import MPC1, PID, AdaptiveMPC1, BangBang, QLearning
from fishlib.controllers import mpc as mpc_module
from fishlib.plants import box_plants
from fishlib.sweep import TIMING_COLUMNS, run_study

TARGET = 50.0          # MPC1 seasons per second per core (issue 21; issue 9 asked for 20)
SC = fishlib.case(1, n_fish=10)


def _rate(fn, n):
    """Seasons per CPU second of this process (``time.process_time``: all its threads): one core's
    worth, which waiting for the CPU on a shared machine does not dilute as wall time would."""
    t0 = time.process_time()
    fn()
    return n / (time.process_time() - t0)


def per_controller(n_plants: int):
    plants = box_plants(n_plants, 0.1, seed=11)
    run_study(SC, plants[:2], {"MPC1": MPC1()}, progress=False)          # warm: solver built
    rates = {}
    for label, ctrl in (("bang-bang", BangBang()), ("PID", PID(anti_windup="clamping"))):
        rates[label] = _rate(lambda: run_study(SC, plants, {label: ctrl}, progress=False), n_plants)

    def before():
        # the pre-sweep loop: a fresh NLP every season, one solver call per day
        for p in plants[: max(4, n_plants // 8)]:
            mpc_module._MPC1_CACHE.clear()
            fishlib.simulate(SC, MPC1(), plant=p)
    rates["MPC1 before"] = _rate(before, max(4, n_plants // 8))
    rates["MPC1 cached"] = _rate(lambda: run_study(SC, plants, {"MPC1": MPC1()}, lockstep=False,
                                                    progress=False), n_plants)
    rates["MPC1 lockstep"] = _rate(lambda: run_study(SC, plants, {"MPC1": MPC1()}, progress=False), n_plants)
    # issue 21: the projected Newton solver (fishlib.controllers.fastmpc), lockstep in one C call a day
    run_study(SC, plants[:2], {"MPC1": MPC1(solver="newton")}, progress=False)   # compiled once, not timed
    rates["MPC1 newton"] = _rate(lambda: run_study(SC, plants, {"MPC1": MPC1(solver="newton")}, progress=False),
                                 n_plants)
    # the robustness study's controllers (issue 9): MPC1 with online estimation (lockstep, its own
    # solver built once, not timed) and a trained Q-learning policy (trained on 256 episodes, not timed)
    run_study(SC, plants[:2], {"A": AdaptiveMPC1()}, progress=False)
    rates["MPC1 adaptive"] = _rate(lambda: run_study(SC, plants, {"A": AdaptiveMPC1()}, progress=False), n_plants)
    ql = QLearning().train(SC, episodes=256, seed=0, progress=False)
    rates["Q-learning"] = _rate(lambda: run_study(SC, plants, {"Q": ql}, progress=False), n_plants)
    try:   # compiled NLP functions: compiled once per machine (not timed), then reused
        run_study(SC, plants[:1], {"MPC1": MPC1(compiled=True)}, progress=False)
    except ValueError as exc:
        print(f"MPC1 compiled skipped: {exc}")
        return rates
    rates["MPC1 compiled"] = _rate(lambda: run_study(SC, plants, {"MPC1": MPC1(compiled=True)}, progress=False),
                                   n_plants)
    return rates


def scaling(n_plants: int):
    """T1 / (2 T2) for local processes and Dask, and whether the tables agree."""
    plants = box_plants(n_plants, 0.1, seed=12)
    ctrls = {"MPC1": MPC1()}
    ref = run_study(SC, plants, ctrls, progress=False)
    out, same = {}, True
    chunk = max(1, n_plants // 8)   # same chunking for 1 and 2 workers: only the workers change

    for workers in (1, 2):
        with cf.ProcessPoolExecutor(workers) as ex:
            list(ex.map(_warm, range(workers)))
            out[("processes", workers)], df = _best_of(2, lambda: run_study(SC, plants, ctrls, executor=ex,
                                                                            chunksize=chunk, progress=False))
        same &= _results(df).equals(_results(ref))
    try:
        from distributed import Client, LocalCluster
    except ImportError:  # pragma: no cover
        return out, same
    for workers in (1, 2):
        with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None) as cl, \
                Client(cl) as client:
            client.run(_warm, 0)
            out[("dask", workers)], df = _best_of(2, lambda: run_study(SC, plants, ctrls, client=client,
                                                                       chunksize=chunk, progress=False))
        same &= _results(df).equals(_results(ref))
    return out, same


def _best_of(n, fn):
    """(shortest wall time of n runs, last result): load spikes on a shared machine only add time."""
    best = float("inf")
    for _ in range(n):
        t0 = time.perf_counter()
        res = fn()
        best = min(best, time.perf_counter() - t0)
    return best, res


def _warm(_):
    """Import fishlib and build MPC1's solver in a worker before the clock starts."""
    fishlib.simulate(fishlib.case(1, n_fish=10), MPC1())
    return os.getpid()


def _results(df):
    return df.drop(columns=list(TIMING_COLUMNS)).reset_index(drop=True)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--plants", type=int, default=64, help="plants per controller (default 64)")
    ap.add_argument("--scaling-plants", type=int, default=64, help="MPC1 cells of the scaling runs (default 64)")
    args = ap.parse_args([] if argv is None else argv)
    load0 = report.load()
    print(f"CPU load average at start: {load0:.1f} on {os.cpu_count()} cores (shared machine: "
          "absolute rates move with the load, the ratios are measured in this run)")
    rates = per_controller(args.plants)
    base = rates["MPC1 before"]
    lines = [f"Seasons per second in one process (one core), Case 1, 10 fish, {args.plants} plants of a "
             f"+/- 10 % box per controller; CPU time of the process (seasons per CPU second), one run each "
             f"(load average {load0:.1f} at start, "
             f"{report.load():.1f} after).", "",
             "| controller | seasons/s/core | x MPC1 before |", "| --- | --- | --- |"]
    lines += [f"| {label} | {r:.2f} | {r / base:.2f} |" for label, r in rates.items()]
    best_label, best = max(((k, v) for k, v in rates.items() if k.startswith("MPC1")), key=lambda kv: kv[1])
    # where a season's time goes: bang-bang's controller costs next to nothing, so its rate is the
    # plant's and the loop's; the rest of MPC1's time a day is its controller's
    day_us = {k: 1e6 / v / SC.n_days for k, v in rates.items()}
    room = 1e6 * (1 / TARGET - 1 / rates["bang-bang"]) / SC.n_days
    lines += ["", f"Where a day goes: the plant and the loop alone (bang-bang) {day_us['bang-bang']:.0f} us; "
              f"{best_label}'s controller {day_us[best_label] - day_us['bang-bang']:.0f} us more. "
              + (f"The floor of {TARGET:.0f} seasons/s/core leaves the controller {room:.0f} us a day."
                 if room > 0 else f"The plant and the loop alone are slower than the floor of {TARGET:.0f} "
                 "seasons/s/core.")]
    times, same = scaling(args.scaling_plants)
    lines += ["", f"Scaling, {args.scaling_plants} MPC1 cells, the shorter of two runs (wall time: on a shared "
              "machine the second worker competes with the other work for the second core):", "",
              "| executor | 1 worker seasons/s | 2 workers seasons/s | efficiency T1 / (2 T2) |",
              "| --- | --- | --- | --- |"]
    for kind in ("processes", "dask"):
        if (kind, 1) in times:
            t1, t2 = times[(kind, 1)], times[(kind, 2)]
            n = args.scaling_plants
            lines.append(f"| {kind} | {n / t1:.2f} | {n / t2:.2f} | {t1 / (2 * t2):.0%} |")
    text = "\n".join(lines)
    print("\n" + text)
    floors = {f"MPC1 >= {TARGET:.0f} seasons/s/core in a study (issue 21; best: {best_label}, {best:.1f}, "
              f"{best / TARGET:.2f} of the floor at this load)": best >= TARGET}
    checks = {"the study's tables are identical across executors": same}
    return report.write("sweep", "Study throughput (bench_sweep.py)", text, checks, load0, floors,
                        {"rates": rates, "target": TARGET})

if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
