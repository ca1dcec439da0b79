"""Several Q-learning agents: trained together in one lock-step against one after another.

The peer is ``QLearning.train``, each agent on its own (fishlib's fastest way to train one
agent: 128 seasons per numpy call). The contender is
:func:`fishlib.controllers.qlearning.train_together` on the same jobs, which steps all
agents' seasons in the same numpy calls. Both learn the same tables, bit for bit; the
benchmark checks that on every repeat, so a ratio never compares different work.

Two settings, the book's: the four agents of Table 2, and the 18 distinct agents of the
Q-learning chapter (Table 2, the ablation, the longer horizons and the uniform grid; two and
ten feeding levels, one of them 8192 episodes). Each is repeated ``repeats`` times,
interleaved (one after another, together, ...), and printed as median [min-max] of the
wall-time ratio and of the thread's CPU-time ratio (``time.thread_time``, which waiting on a
loaded machine does not inflate). Above 1: together is faster.

Run: ``.venv/bin/python benchmarks/bench_lockstep.py [repeats]`` (three to four minutes on a quiet 2-core machine).
"""
from __future__ import annotations

import sys
import time

import numpy as np
import report  # benchmarks/report.py: the section run_all gathers

import fishlib as fl
from fishlib import rl
from fishlib.controllers import QLearning
from fishlib.controllers.qlearning import Job, train_together

REPEATS = 5   # interleaved repeats, the benchmarks' minimum


def table2_jobs():
    return [Job(QLearning(), fl.case(c, n_fish=n)) for c, n in ((1, 10), (2, 10), (3, 10), (3, 25))]


def chapter_jobs():
    ten = rl.DEFAULT_LEVELS
    first = dict(feed_levels=ten, n_time=12, shaping=True)
    c1, c3 = fl.case(1), fl.case(3)
    jobs = table2_jobs()
    for opts in (dict(feed_levels=ten), dict(n_time=12), dict(shaping=True), first):
        jobs += [Job(QLearning(**opts), c1), Job(QLearning(**opts), c3)]
    jobs += [Job(QLearning(**first, gamma=0.95), c1), Job(QLearning(**first, gamma=0.99), c1),
             Job(QLearning(**first), c1, 8192)]
    jobs += [Job(QLearning(grid="uniform"), fl.case(c)) for c in (1, 2, 3)]
    return jobs


def timed(fn):
    wall, cpu = time.perf_counter(), time.thread_time()
    out = fn()
    return out, time.perf_counter() - wall, time.thread_time() - cpu


def alone(jobs):
    return [j.agent.train(j.scenario, episodes=j.episodes, seed=j.seed, progress=False) for j in jobs]


def spread(values):
    v = np.asarray(values)
    return f"{np.median(v):.2f} [{v.min():.2f}-{v.max():.2f}]"


def main(repeats: int = REPEATS) -> int:
    load0 = report.load()
    ok = True
    lines = [f"Q-learning agents trained together (`train_together`) against one after another "
             f"(`QLearning.train` each), {repeats} interleaved repeats; ratio one after another / together "
             f"(above 1: together is faster), median [min-max]; load average {load0:.1f} at start.", "",
             "| jobs | one after another s | together s | ratio, wall | ratio, thread CPU |",
             "| --- | --- | --- | --- | --- |"]
    for name, make in (("Table 2 (4 agents)", table2_jobs), ("Q-learning chapter (18 agents)", chapter_jobs)):
        walls, cpus, seconds = [], [], []
        for _ in range(repeats):
            one_by_one, w1, c1 = timed(lambda: alone(make()))
            together, w2, c2 = timed(lambda: train_together(make(), progress=False))
            same = all(np.array_equal(a.Q, b.Q) and a.history.equals(b.history) for a, b in zip(one_by_one, together))
            ok &= same
            walls.append(w1 / w2)
            cpus.append(c1 / c2)
            seconds.append((w1, w2))
        s = np.median(np.array(seconds), axis=0)
        print(f"{name}: one after another {s[0]:.1f} s, together {s[1]:.1f} s (medians); "
              f"ratio wall {spread(walls)}, CPU {spread(cpus)}; same tables: {ok}")
        lines.append(f"| {name} | {s[0]:.1f} | {s[1]:.1f} | {spread(walls)} | {spread(cpus)} |")
    checks = {"the agents trained together learn the same tables, bit for bit, on every repeat": ok}
    return report.write("lockstep", "Q-learning agents trained together (bench_lockstep.py)", "\n".join(lines),
                        checks, load0)

if __name__ == "__main__":
    sys.exit(main(int(sys.argv[1]) if len(sys.argv) > 1 else REPEATS))
