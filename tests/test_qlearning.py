"""Q-learning feeding: the Gymnasium environment, the update, reproducibility, the controller."""
import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import fishlib as fl
from fishlib import rl
from fishlib.controllers import QLearning
from fishlib.controllers.qlearning import Grid, td_update
from fishlib.rl import mean_reward

SMALL = dict(n_error=10, n_time=4, n_envs=32)  # a quick training configuration


@pytest.fixture(scope="module")
def trained():
    sc = fl.case(1)
    return sc, QLearning(**SMALL).train(sc, episodes=128, seed=3, progress=False)


def test_env_checker_passes():
    check_env(gym.make(rl.ENV_ID, case=3).unwrapped)


def test_gymnasium_make_and_episode():
    env = gym.make(rl.ENV_ID, case=2, n_fish=10)
    obs, info = env.reset(seed=0)
    assert obs.shape == (4,) and obs[0] == pytest.approx(6.24) and obs[1] == 10 and obs[2] == 1
    n, terminated = 0, False
    while not terminated:
        obs, r, terminated, truncated, info = env.step(env.action_space.n - 1)
        assert r <= 0 and not truncated and set(info) >= {"food_g", "deaths", "f"}
        n += 1
    assert n == 336


def test_env_return_matches_simulate():
    """The env and simulate are two loops over the same plant: same weights, food and reward."""
    sc = fl.case(3)
    env = rl.FishFeedingEnv(sc, lam=0.01)
    env.reset(seed=0)
    ret, food, deaths = 0.0, 0.0, 0
    for _ in range(sc.n_days):
        _, r, term, _, info = env.step(9)
        ret, food, deaths = ret + r, food + info["food_g"], deaths + info["deaths"]
    res = fl.simulate(sc, fl.controllers.Constant(1.0))
    w = np.append(res.trajectory["weight_g"].to_numpy()[1:], res.summary["final_weight_g"])
    ref = np.append(sc.reference[1:], sc.reference[-1])
    expect = -np.sum(((w - ref) / ref) ** 2 + 0.01 * 1.0**2)
    assert term and ret == pytest.approx(expect, rel=1e-12)
    assert food == pytest.approx(res.summary["food_g"], rel=1e-12)
    assert deaths == res.summary["deaths"] == 1


def test_batch_plant_matches_env():
    sc = fl.case(3)
    rng = np.random.default_rng(1)
    actions = rng.integers(0, 10, size=(sc.n_days, 3))
    batch = rl.FishFeedingBatch(sc, 3)
    rb = np.zeros(3)
    for i in range(sc.n_days):
        r, done = batch.advance(actions[i])
        rb += r
    assert done.all()
    for k in range(3):
        env = rl.FishFeedingEnv(sc)
        env.reset()
        re = sum(env.step(int(a))[1] for a in actions[:, k])
        assert re == pytest.approx(rb[k], rel=1e-12)
        assert env._obs()[0] == pytest.approx(batch.weight[k], rel=1e-12)


def test_chain_mdp_converges_to_optimal_policy():
    """3-state chain, actions left/right; only reaching state 2 pays 1 (then the episode ends)."""
    gamma = 0.9
    Q = np.zeros((3, 2))
    rng = np.random.default_rng(0)
    for _ in range(3000):
        s = rng.integers(0, 2, size=4)          # a small batch of transitions from 0 or 1
        a = rng.integers(0, 2, size=4)
        s_next = np.clip(s + np.where(a == 1, 1, -1), 0, 2)
        r = (s_next == 2).astype(float)
        td_update(Q, s, a, r, s_next, s_next == 2, 0.2, gamma)
    # Known optimum: Q(1,R) = 1, Q(0,R) = gamma, Q(1,L) = gamma**2, Q(0,L) = gamma**2.
    np.testing.assert_allclose(Q[:2], [[gamma**2, gamma], [gamma**2, 1.0]], atol=1e-6)
    assert list(Q[:2].argmax(axis=1)) == [1, 1]


def test_td_update_single_entry_is_watkins():
    Q = np.array([[0.0, 1.0], [2.0, 3.0]])
    td_update(Q, np.array([0]), np.array([1]), np.array([-1.0]), np.array([1]), np.array([False]), 0.5, 0.9)
    assert Q[0, 1] == pytest.approx(1.0 + 0.5 * (-1.0 + 0.9 * 3.0 - 1.0))
    assert Q[0, 0] == 0.0 and Q[1, 1] == 3.0


def test_td_update_is_order_free():
    rng = np.random.default_rng(2)
    s, a = rng.integers(0, 3, 20), rng.integers(0, 2, 20)
    r, sn, d = rng.normal(size=20), rng.integers(0, 3, 20), rng.random(20) < 0.2
    Q1, Q2 = np.zeros((3, 2)), np.zeros((3, 2))
    perm = rng.permutation(20)
    td_update(Q1, s, a, r, sn, d, 0.3, 0.9)
    td_update(Q2, s[perm], a[perm], r[perm], sn[perm], d[perm], 0.3, 0.9)
    np.testing.assert_allclose(Q1, Q2, rtol=1e-14)


def test_same_seed_same_table_and_results(trained):
    sc, ql = trained
    again = QLearning(**SMALL).train(sc, episodes=128, seed=3, progress=False)
    other = QLearning(**SMALL).train(sc, episodes=128, seed=4, progress=False)
    assert np.array_equal(ql.Q, again.Q)
    assert not np.array_equal(ql.Q, other.Q)
    assert ql.history.equals(again.history)
    assert fl.simulate(sc, ql).trajectory.equals(fl.simulate(sc, again).trajectory)


def test_history_columns(trained):
    _, ql = trained
    h = ql.history
    assert list(h["episodes"]) == [32, 64, 96, 128]
    assert (h["mean_return"] < 0).all() and (h["greedy_rmse_pct"] > 0).all() and (h["policy_error"] >= 0).all()


@pytest.mark.parametrize("number,n_fish", [(1, 10), (2, 10), (3, 10), (3, 25)])
def test_controller_runs_in_every_case(trained, number, n_fish):
    _, ql = trained
    res = fl.simulate(fl.case(number, n_fish=n_fish), ql)
    t = res.trajectory
    assert (t["weight_g"] >= 0).all() and t["f"].between(0.1, 1.0).all()
    assert set(np.round(t["f"], 10)) <= set(np.round(ql.levels, 10))


def test_save_load_roundtrip(trained, tmp_path):
    sc, ql = trained
    path = ql.save(tmp_path / "q.npz")
    back = QLearning.load(path)
    assert np.array_equal(back.Q, ql.Q) and back.grid.shape == ql.grid.shape
    assert fl.simulate(sc, back).trajectory.equals(fl.simulate(sc, ql).trajectory)


def test_variable_grid_is_finer_near_zero():
    u, v = Grid(kind="uniform"), Grid(kind="variable")
    assert u.error_edges.size == v.error_edges.size
    wu, wv = np.diff(u.error_bounds), np.diff(v.error_bounds)
    assert wv.min() < wu.min() and wv.max() > wu.max()
    assert v.index(0.001, 1.0, 0) != v.index(0.02, 1.0, 0)


@pytest.mark.parametrize("kwargs", [dict(alpha=0), dict(alpha=1.5), dict(gamma=1.0), dict(grid="fancy"),
                                    dict(n_error=1), dict(feed_levels=[0.05, 0.5]), dict(feed_levels=[0.5, 0.2]),
                                    dict(eps_start=0.1, eps_end=0.5), dict(n_envs=0), dict(lam=-1),
                                    dict(shaping="yes"), dict(error_range=-0.1)])
def test_bad_arguments_raise(kwargs):
    with pytest.raises(ValueError):
        QLearning(**kwargs)


def test_bad_training_and_use_raise():
    ql = QLearning(**SMALL)
    with pytest.raises(ValueError, match="not trained"):
        fl.simulate(fl.case(1), ql)
    with pytest.raises(ValueError, match="episodes"):
        ql.train(fl.case(1), episodes=0)
    with pytest.raises(ValueError, match="seed"):
        ql.train(fl.case(1), episodes=1, seed=-1)
    with pytest.raises(ValueError, match="scenario"):
        ql.train("Case 1", episodes=1)
    env = rl.FishFeedingEnv(case=1)
    env.reset()
    with pytest.raises(ValueError, match="action"):
        env.step(10)



def test_mean_reward_is_the_env_return_per_day():
    sc = fl.case(3)
    env = rl.FishFeedingEnv(sc)
    env.reset()
    ret = sum(env.step(9)[1] for _ in range(sc.n_days))
    res = fl.simulate(sc, fl.controllers.Constant(1.0))
    assert mean_reward(res) == pytest.approx(ret / sc.n_days, rel=1e-12)


def test_default_agent_is_no_worse_than_bang_bang_in_reward():
    """Bang-bang is a policy on the sign of e, which the state holds: a trained default agent
    must earn at least its reward (the paper's, no shaping) on the case it learned."""
    sc = fl.case(1)
    ql = QLearning().train(sc, episodes=2048, seed=0, progress=False)
    assert set(ql.levels) >= {0.1, 1.0}
    q, bb = fl.simulate(sc, ql), fl.simulate(sc, fl.controllers.BangBang())
    assert mean_reward(q) >= mean_reward(bb) * (1 + 1e-3)  # rewards are negative
    assert q.summary["rmse_pct"] <= bb.summary["rmse_pct"] + 0.05


# --- several agents in one lock-step (train_together) ------------------------------------------

def _train_alone_reference(agent, scenario, episodes, seed, params=None, plant_sampler=None):
    """The trainer as it was before agents trained together: one agent, the Gymnasium batch plant.

    An independent second computation (its own loop, its own TD update on np.bincount, the
    environment's ``advance``) that train_together must reproduce bit for bit.
    """
    from fishlib.controllers.qlearning import stack_params

    grid = Grid(**agent.grid_config, n_days=scenario.n_days)
    n_a = agent.levels.size
    Q = np.zeros((grid.n_states, n_a))
    rng, plant_rng = np.random.default_rng(seed), np.random.default_rng([seed, 1])
    ref, n_fish, n_days = scenario.reference, float(scenario.n_fish), scenario.n_days
    done_eps, steps, returns = 0, 0, []
    while done_eps < episodes:
        B = min(agent.n_envs, episodes - done_eps)
        eps = np.full(B, agent.epsilon(done_eps, episodes))
        eps[0] = 0.0
        alpha = agent.alpha + (agent.alpha_end - agent.alpha) * done_eps / episodes
        plant = rl.FishFeedingBatch(scenario, B, agent.levels, agent.lam, params)
        if plant_sampler is not None:
            plant.params = stack_params(plant_sampler(plant_rng, B), B)
        ret = np.zeros(B)
        s = grid.index((plant.weight - ref[0]) / ref[0], plant.alive / n_fish, 0)
        running = np.ones(B, dtype=bool)
        for i in range(n_days):
            e = (plant.weight - ref[i]) / ref[i]
            explore = rng.random(B) < eps
            a = np.where(explore, rng.integers(0, n_a, size=B), Q[s].argmax(axis=1))
            r, done = plant.advance(a)
            ret += r
            steps += int(running.sum())
            if i + 1 < n_days:
                e_next = (plant.weight - ref[i + 1]) / ref[i + 1]
                s_next = grid.index(e_next, plant.alive / n_fish, i + 1)
            else:
                e_next, s_next = np.zeros(B), s
            if agent.shaping:
                e_next = np.where(done, 0.0, e_next)
                r = r + (e * e - agent.gamma * e_next * e_next) * (1.0 / (1.0 - agent.gamma))
            idx = np.flatnonzero(running)
            td = r[idx] + agent.gamma * np.where(done[idx], 0.0, Q[s_next[idx]].max(axis=1)) - Q[s[idx], a[idx]]
            flat = s[idx] * n_a + a[idx]
            sums, counts = np.bincount(flat, td, Q.size), np.bincount(flat, minlength=Q.size)
            hit = np.flatnonzero(counts)
            Q.reshape(-1)[hit] += alpha * (sums[hit] / counts[hit])
            running &= ~done
            s = s_next
            if not running.any():
                break
        done_eps += B
        returns.append(ret.mean())
    return Q, steps, np.array(returns)


def _lockstep_jobs():
    from fishlib import Params
    from fishlib import robustness as rb
    from fishlib.controllers.qlearning import Job

    c1, c3 = fl.case(1).first_days(60), fl.case(3, n_fish=25).first_days(60)
    return [
        Job(QLearning(n_envs=16), c1, 48, 0),
        Job(QLearning(n_envs=16, grid="uniform", gamma=0.5), c3, 40, 1),         # a smaller last round
        Job(QLearning(n_envs=8, n_time=6, shaping=True), c1, 32, 2),
        Job(QLearning(n_envs=8, feed_levels=rl.DEFAULT_LEVELS), c3, 24, 0),      # ten levels
        Job(QLearning(n_envs=8, feed_levels=rl.DEFAULT_LEVELS, lam=0.01), c1, 16, 4),
        Job(QLearning(n_envs=8), fl.case(3, level=1.5).first_days(60), 24, 0),   # every fish dies
        Job(QLearning(n_envs=8), c1.first_days(30), 16, 0),                      # a shorter season
        Job(QLearning(n_envs=8), c1, 16, 0, Params.for_cases(deaths_rule="accumulate")),
        Job(QLearning(n_envs=8), c1, 16, 5, None, rb.plant_sampler("box")),      # domain randomisation
    ]


def test_train_together_is_each_agent_alone_bit_for_bit():
    from fishlib.controllers.qlearning import train_together

    jobs = _lockstep_jobs()
    together = train_together(jobs, progress=False)
    for job, agent in zip(jobs, together):
        Q, steps, returns = _train_alone_reference(job.agent, job.scenario, job.episodes, job.seed, job.params,
                                                   job.plant_sampler)
        assert np.array_equal(agent.Q, Q), job
        assert agent.env_steps == steps
        assert np.array_equal(agent.history.mean_return.to_numpy(), returns)
    dead = together[5]
    assert dead.env_steps < 24 * 60          # its seasons ended early: the break path ran
    assert together[3].Q.shape[1] == 10 and together[0].Q.shape[1] == 2


def test_train_is_train_together_of_one():
    from fishlib.controllers.qlearning import train_together

    together = train_together(_lockstep_jobs()[:4], progress=False)
    for job, agent in zip(_lockstep_jobs()[:4], together):
        alone = job.agent.train(job.scenario, episodes=job.episodes, seed=job.seed, progress=False)
        assert np.array_equal(alone.Q, agent.Q)
        assert alone.history.equals(agent.history) and alone.env_steps == agent.env_steps


def test_train_together_rejects_bad_jobs():
    from fishlib.controllers.qlearning import Job, train_together

    sc = fl.case(1).first_days(10)
    with pytest.raises(ValueError, match="agent"):
        train_together([Job("not an agent", sc)], progress=False)
    with pytest.raises(ValueError, match="episodes"):
        train_together([Job(QLearning(), sc, 0)], progress=False)
    with pytest.raises(ValueError, match="plant_sampler"):
        train_together([Job(QLearning(), sc, 4, 0, None, 3)], progress=False)
    twice = QLearning()
    with pytest.raises(ValueError, match="agent of their own"):
        train_together([Job(twice, sc, 4), Job(twice, sc, 8)], progress=False)
    assert train_together([], progress=False) == []


@pytest.mark.parametrize("n_cols", [1, 2, 3, 10])
def test_row_max_is_numpys(n_cols):
    from fishlib.controllers.qlearning import row_max

    X = np.random.default_rng(n_cols).integers(-3, 3, size=(500, n_cols)).astype(float)  # many ties
    assert np.array_equal(row_max(X), X.max(axis=1))


def test_td_update_per_cell_alpha_and_per_entry_gamma_match_scalars():
    rng = np.random.default_rng(0)
    s, a = rng.integers(0, 20, 64), rng.integers(0, 2, 64)
    r, s_next, done = -rng.random(64), rng.integers(0, 20, 64), rng.random(64) < 0.1
    Q1, Q2 = -rng.random((20, 2)), None
    Q2 = Q1.copy()
    td_update(Q1, s, a, r, s_next, done, 0.3, 0.9)
    td_update(Q2, s, a, r, s_next, done, np.full((20, 2), 0.3), np.full(64, 0.9))
    assert np.array_equal(Q1, Q2)
    big = np.zeros((2000, 2))   # the np.unique branch (a large stacked table) against the bincount one
    small_q = np.zeros((20, 2))
    td_update(big, s, a, r, s_next, done, 0.3, 0.9)
    td_update(small_q, s, a, r, s_next, done, 0.3, 0.9)
    assert np.array_equal(big[:20], small_q) and not big[20:].any()


def test_trained_agents_is_the_one_cached_entry_point(tmp_path, monkeypatch):
    # a named plant sampler trains as QLearning.train does, and is cached under its name
    from fishlib import cache, results
    from fishlib.plants import box_plants

    month = fl.case(1).first_days(20)

    def draw(rng, n):
        return box_plants(n, seed=rng)

    alone = QLearning(n_envs=4).train(month, episodes=8, seed=3, progress=False, plant_sampler=draw)
    monkeypatch.setenv(cache.CACHE_ENV, str(tmp_path))
    spec = (month, 8, 3, dict(n_envs=4), ("box", draw))
    first = results.trained_agents([spec], progress=False)[0]
    assert np.array_equal(first.Q, alone.Q)
    calls = []
    second = results.trained_agents([(month, 8, 3, dict(n_envs=4), ("box", lambda rng, n: calls.append(n)))],
                                    progress=False)[0]
    assert calls == [] and np.array_equal(second.Q, alone.Q)   # read back by the name, not drawn again
    plain = results.trained_agents([(month, 8, 3, dict(n_envs=4))], progress=False)[0]
    assert not np.array_equal(plain.Q, alone.Q)                # without the sampler: another agent
    with pytest.raises(ValueError, match="plant sampler"):
        results.trained_agents([(month, 8, 3, {}, draw)], progress=False)
