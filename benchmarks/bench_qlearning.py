"""Q-learning training speed: lock-step numpy batch against the one-season Gymnasium loop.

Both run the same algorithm (epsilon-greedy tabular Q-learning with the same grid, reward
and update function) on Case 1. The baseline steps one ``gymnasium.make``'d environment at
a time, as a textbook loop does; ours steps ``n_envs`` seasons per ``step_day`` call. Both
rates are measured in this run; the floor is 300,000 environment steps per second.
"""
import sys
import time

import gymnasium as gym
import numpy as np

import fishlib as fl
from fishlib import rl
from fishlib.controllers import QLearning
from fishlib.controllers.qlearning import Grid, td_update

FLOOR = 300_000


def baseline_rate(scenario, episodes=3, seed=0) -> float:
    """Steps/s of a plain single-environment Q-learning loop through the Gymnasium API."""
    env = gym.make(rl.ENV_ID, scenario=scenario)
    grid = Grid(n_days=scenario.n_days)
    Q = np.zeros((grid.n_states, env.action_space.n))
    rng = np.random.default_rng(seed)
    n_fish, steps = float(scenario.n_fish), 0
    t0 = time.perf_counter()
    for _ in range(episodes):
        obs, _ = env.reset(seed=seed)
        s = grid.index((obs[0] - obs[3]) / obs[3], obs[1] / n_fish, int(obs[2]) - 1)
        done = False
        while not done:
            a = int(rng.integers(Q.shape[1])) if rng.random() < 0.1 else int(Q[s].argmax())
            obs, r, term, trunc, _ = env.step(a)
            done = term or trunc
            s2 = grid.index((obs[0] - obs[3]) / obs[3], obs[1] / n_fish, min(int(obs[2]) - 1, scenario.n_days - 1))
            td_update(Q, np.array([s]), np.array([a]), np.array([r]), np.array([s2]), np.array([done]), 0.1, 0.9)
            s, steps = s2, steps + 1
    return steps / (time.perf_counter() - t0)


def batch_rate(scenario, n_envs, episodes, seed=0):
    ql = QLearning(n_envs=n_envs).train(scenario, episodes=episodes, seed=seed, progress=False)
    return ql.env_steps / ql.train_time_s, ql


def main() -> int:
    sc = fl.case(1)
    base = baseline_rate(sc)
    big, _ = batch_rate(sc, n_envs=1024, episodes=8192)
    dflt, ql = batch_rate(sc, n_envs=128, episodes=4096)
    res = fl.simulate(sc, ql)
    bb = fl.simulate(sc, fl.controllers.BangBang())
    print(f"baseline (one Gymnasium env, Python loop): {base:12,.0f} env steps/s")
    print(f"lock-step batch, n_envs=1024:              {big:12,.0f} env steps/s  ratio {big / base:6.1f}x")
    print(f"lock-step batch, n_envs=128 (default):     {dflt:12,.0f} env steps/s  ratio {dflt / base:6.1f}x")
    print(f"default training, Case 1, 4096 episodes: {ql.train_time_s:.2f} s; greedy policy RMSE "
          f"{res.summary['rmse_pct']:.3f} % (bang-bang {bb.summary['rmse_pct']:.3f} %)")
    ok = big >= FLOOR
    print(f"floor {FLOOR:,} steps/s (n_envs=1024): {'met' if ok else 'NOT met'}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
