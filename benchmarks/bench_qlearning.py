"""Q-learning training: fishlib's lock-step batched trainer against a sequential loop.

Both trainers learn over the environment's ten feeding levels (``rl.DEFAULT_LEVELS``, 0.1 to 1):
with the trainer's default two levels the best policy is bang-bang's (always 1), which the
sequential loop found at its first rung of 8 episodes, so "equal quality" took no learning
(issue 21). With ten levels, the greedy policies of small budgets are far from the best
(the printed ladder shows it), and the benchmark checks that neither trainer reaches the
target at its first rung.

The sequential peer is the textbook single-environment loop with the *same learning* as
the batched trainer: the fishlib Gymnasium environment (unwrapped, the fastest single-season
plant fishlib has) with the trainer's actions (the same ten feeding levels), grid, reward,
epsilon and alpha schedules (the trainer's own functions, per episode instead of per round
of ``n_envs`` seasons; every ``n_envs``-th episode greedy, as season 0 of a round is) and
Watkins' update after every step. The batched trainer is ``QLearning()`` with its defaults
(``n_envs=128``, 4096 episodes), called as a user calls it.

Two ratios, each repeated ``repeats`` times, interleaved (sequential, batched, batched
default, sequential, ...), printed as median [min-max]:

* **time to equal quality** (the headline): the training time to reach the quality of
  fishlib's default training (``QLearning()``'s 4096 episodes over the ten levels): its
  greedy policy's RMSE plus 0.05 points. Each trainer runs a ladder of budgets 8, 16,
  ..., 4096 episodes, each a complete training whose schedules are scaled to its budget (as
  ``QLearning.train`` scales them); quality is the RMSE of the greedy policy run by
  ``fishlib.simulate``. A trainer's time to equal quality is the training time of its first
  rung at or below the target. Decision: the first rung, not the first from which every
  larger rung stays there, because with ten levels one seed's ladder is not monotone
  (measured on 2026-12-25: sequential 17.9 % at 128 episodes, 19.7 % at 256 and 22.5 % at
  512; batched 20.4 % at 512, 22.7 % at 1024), so a "for good" rule at 0.05 points of the best rung found no
  budget for either trainer; the ladder is printed, so the luck of a rung can be seen.
  The target takes learning: the benchmark fails if a trainer reaches it at its first rung
  (8 episodes: 7 to 21 points worse). Ratio = sequential / batched time: above 1, the
  batched trainer gets there sooner. The sequential ladder stops at its first rung that
  reaches the target (or at ``SEQ_CAP`` episodes): longer sequential runs only cost time.
* **throughput**: environment steps per second of the default batched training against the
  sequential loop. Same learning rules, but not the same learning per step: the batch
  averages ``n_envs`` TD errors into one update, the sequential loop updates every step.

Times are wall times (the trainer's own ``train_time_s``); both ratios are also
printed in CPU time of the thread (``time.thread_time`` around the whole training call),
which waiting on a loaded machine does not inflate.

Printed for information: the 1024-season setting (8192 episodes) behind the old steps/s
headline, and the RMSE of the policy it learns.

Run: ``.venv/bin/python benchmarks/bench_qlearning.py [repeats]`` (one to two minutes).
"""
from __future__ import annotations

import sys
import time

import numpy as np
import report  # benchmarks/report.py: the section run_all gathers

import fishlib as fl
from fishlib import rl
from fishlib.controllers import QLearning
from fishlib.controllers.qlearning import Grid
from fishlib.progress import tqdm

REPEATS = 5
TOL = 0.05                                      #: RMSE points above the default training's: equal quality
LADDER = tuple(2 ** k for k in range(3, 13))    #: 8 ... 4096 episodes
SEQ_CAP = 512                                   #: the sequential ladder's last rung (about 1-2 min)
LEVELS = rl.DEFAULT_LEVELS                      #: the environment's ten feeding levels (module docstring)
DEFAULT_EPISODES = 4096


def train_sequential(scenario, episodes, seed=0):
    """Sequential Q-learning with the batched trainer's defaults; returns (agent, seconds, steps).

    The agent is a ``QLearning`` whose table and grid are the loop's, so ``simulate`` runs it.
    """
    ql = QLearning(feed_levels=LEVELS)
    env = rl.FishFeedingEnv(scenario=scenario, feed_levels=ql.levels, lam=ql.lam)
    grid = Grid(**ql.grid_config, n_days=scenario.n_days)
    n_a = ql.levels.size
    Q = np.zeros((grid.n_states, n_a))
    rng = np.random.default_rng(seed)
    n_fish, n_days, ref, gamma = float(scenario.n_fish), scenario.n_days, scenario.reference, ql.gamma
    steps = 0
    t0 = time.perf_counter()
    for ep in range(episodes):
        eps = 0.0 if ep % ql.n_envs == 0 else ql.epsilon(ep, episodes)
        alpha = ql.alpha + (ql.alpha_end - ql.alpha) * ep / episodes
        obs, _ = env.reset(seed=seed)
        s = int(grid.index((obs[0] - ref[0]) / ref[0], obs[1] / n_fish, 0))
        for i in range(n_days):
            a = int(rng.integers(n_a)) if rng.random() < eps else int(Q[s].argmax())
            obs, r, term, trunc, _ = env.step(a)
            done = term or trunc
            steps += 1
            if i + 1 < n_days:
                s2 = int(grid.index((obs[0] - ref[i + 1]) / ref[i + 1], obs[1] / n_fish, i + 1))
            else:
                s2 = s
            target = r if done else r + gamma * Q[s2].max()
            Q[s, a] += alpha * (target - Q[s, a])   # Watkins' update: td_update with one entry
            s = s2
            if done:
                break
    seconds = time.perf_counter() - t0
    ql.Q, ql.grid, ql.trained_on = Q, grid, scenario.name
    return ql, seconds, steps


def train_batched(scenario, episodes, seed=0, **options):
    """fishlib's trainer as a user calls it; returns (agent, seconds, steps)."""
    ql = QLearning(feed_levels=LEVELS, **options).train(scenario, episodes=episodes, seed=seed, progress=False)
    return ql, ql.train_time_s, ql.env_steps


TRAINERS = {"sequential": train_sequential, "batched": train_batched}


def rmse(scenario, agent) -> float:
    return fl.simulate(scenario, agent).summary["rmse_pct"]


def first_reached(rungs: dict, target: float):
    """Smallest budget E whose rung is <= target, or None."""
    return next((E for E in sorted(rungs) if rungs[E][0] <= target), None)


def spread(values, fmt="{:.2f}"):
    v = np.asarray(values, float)
    return f"{fmt.format(np.median(v))} [{fmt.format(v.min())}-{fmt.format(v.max())}]"


def main(repeats: int = REPEATS) -> int:
    load0 = report.load()
    sc = fl.case(1)
    # 1. The ladder: quality against budget for both trainers.
    quality = {"batched": {}, "sequential": {}}
    seq_rungs = [E for E in LADDER if E <= SEQ_CAP]
    with tqdm(total=len(LADDER) + len(seq_rungs), desc="Q-learning budget ladder", unit="training") as bar:
        for E in LADDER:
            agent, secs, _ = train_batched(sc, E)
            quality["batched"][E] = (rmse(sc, agent), secs)
            bar.update()
        target = quality["batched"][DEFAULT_EPISODES][0] + TOL   # the default training's quality
        for E in seq_rungs:
            agent, secs, _ = train_sequential(sc, E)
            quality["sequential"][E] = (rmse(sc, agent), secs)
            bar.update()
            if quality["sequential"][E][0] <= target:
                break
        bar.update(bar.total - bar.n)
    best = min(r for q in quality.values() for r, _ in q.values())
    first = {k: first_reached(q, target) for k, q in quality.items()}
    bb = fl.simulate(sc, fl.controllers.BangBang()).summary["rmse_pct"]
    lines = [f"Q-learning, Case 1, 10 fish, {len(LEVELS)} feeding levels (`rl.DEFAULT_LEVELS`). Greedy-policy RMSE % "
             f"per training budget (episodes), training wall s in brackets; best {best:.3f} %, bang-bang "
             f"{bb:.3f} %; equal quality: RMSE <= {target:.3f} %, the default training's (the batched "
             f"{DEFAULT_EPISODES}) + {TOL}, at a trainer's first rung there; load average {load0:.1f} at start.", "",
             "| trainer | " + " | ".join(str(E) for E in LADDER) + " |",
             "| --- |" + " --- |" * len(LADDER)]
    for k, q in quality.items():
        lines.append(f"| {k} | " + " | ".join(f"{q[E][0]:.3f} ({q[E][1]:.1f})" if E in q else "" for E in LADDER)
                     + " |")
    print("\n".join(lines))
    checks = {}
    reached = None not in first.values()
    checks[f"both trainers reach equal quality on the ladder (first at {first['sequential']} sequential, "
           f"{first['batched']} batched episodes)"] = reached
    if not reached:
        return report.write("qlearning", "Q-learning training (bench_qlearning.py)", "\n".join(lines), checks, load0)
    trivial = [k for k, E in first.items() if E == min(quality[k])]
    checks["the target takes learning: neither trainer reaches it at its first rung "
           f"({', '.join(trivial) or 'none'} did)"] = not trivial
    if trivial:
        return report.write("qlearning", "Q-learning training (bench_qlearning.py)", "\n".join(lines), checks, load0)

    # 2. Interleaved repeats: the budgets that reach equal quality, and the default training.
    jobs = [("sequential", first["sequential"]), ("batched", first["batched"])]
    if first["batched"] != DEFAULT_EPISODES:
        jobs.append(("batched", DEFAULT_EPISODES))
    times = {job: [] for job in jobs}
    cpu = {job: [] for job in jobs}
    rates = {job: [] for job in jobs}
    cpu_rates = {job: [] for job in jobs}
    default_rmse = None
    with tqdm(total=repeats * len(jobs), desc="Q-learning timing (interleaved)", unit="training") as bar:
        for _ in range(repeats):
            for kind, E in jobs:
                c0 = time.thread_time()
                agent, secs, steps = TRAINERS[kind](sc, E)
                cpu[kind, E].append(time.thread_time() - c0)
                times[kind, E].append(secs)
                rates[kind, E].append(steps / secs)
                cpu_rates[kind, E].append(steps / cpu[kind, E][-1])
                if (kind, E) == ("batched", DEFAULT_EPISODES):
                    default_rmse = rmse(sc, agent)
                bar.update()
    seq, bat, dflt = jobs[0], jobs[1], ("batched", DEFAULT_EPISODES)
    ttq = [a / b for a, b in zip(times[seq], times[bat])]
    ttq_cpu = [a / b for a, b in zip(cpu[seq], cpu[bat])]
    thr = [a / b for a, b in zip(rates[dflt], rates[seq])]
    thr_cpu = [a / b for a, b in zip(cpu_rates[dflt], cpu_rates[seq])]
    lines += ["", f"Training times, median [min-max] over {repeats} interleaved repeats:", "",
              "| trainer | episodes | wall s | thread CPU s | env steps/s (wall) |", "| --- | --- | --- | --- | --- |"]
    for (kind, E), ts in times.items():
        what = " (time to equal quality)" if (kind, E) in (seq, bat) else " (the default)"
        lines.append(f"| {kind}{what} | {E} | {spread(ts)} | {spread(cpu[kind, E])} | "
                     f"{spread(rates[kind, E], '{:,.0f}')} |")
    lines += ["", f"**Time to equal quality, sequential / batched: {spread(ttq)}x wall, {spread(ttq_cpu)}x CPU** "
              f"(above 1: the batched trainer gets there sooner). Throughput, batched default / sequential "
              f"(env steps/s): {spread(thr)}x wall, {spread(thr_cpu)}x CPU (not the same learning per step)."]

    # 3. For information: the 1024-season setting of the old headline, and what it learns.
    with tqdm(total=1, desc="Q-learning n_envs=1024 (information)", unit="training") as bar:
        big, secs, steps = train_batched(sc, 8192, n_envs=1024)
        bar.update()
    lines += ["", f"For information, `n_envs=1024`, 8192 episodes (not the default): {steps / secs:,.0f} env steps/s, "
              f"{secs:.1f} s, greedy RMSE {rmse(sc, big):.3f} % (the defaults: {default_rmse:.3f} %)."]
    print("\n" + "\n".join(lines[-8:]))
    checks[f"the default training's repeats learn the ladder's policy (seed 0: RMSE {default_rmse:.3f} %, "
           f"the ladder's {quality['batched'][DEFAULT_EPISODES][0]:.3f} %)"] = \
        default_rmse == quality["batched"][DEFAULT_EPISODES][0]
    return report.write("qlearning", "Q-learning training (bench_qlearning.py)", "\n".join(lines), checks, load0,
                        extra={"first": first, "ttq_wall": ttq, "ttq_cpu": ttq_cpu})

if __name__ == "__main__":
    sys.exit(main(int(sys.argv[1]) if len(sys.argv) > 1 else REPEATS))
