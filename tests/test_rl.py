"""Gymnasium's conventions as Stable-Baselines3 meets them: registration, spaces, render, vector env, spec."""
import subprocess
import sys
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.envs.registration import EnvSpec
from gymnasium.utils.env_checker import check_env

import fishlib as fl
from fishlib import rl
from fishlib.controllers import PolicyController


def best_water(n_fish, params=None, uia=None):
    """A season in which the fish grow fastest: T = T_opt, DO above critical, no ammonia."""
    sc = fl.case(1, n_fish=n_fish, params=params)
    p = sc.params
    nd = sc.n_days
    return sc.replace(name="best water", T=np.full(nd, p.T_opt), DO=np.full(nd, 8.0),
                    UIA=np.zeros(nd) if uia is None else uia)


def rollout(env, policy, seed=0):
    obs, _ = env.reset(seed=seed)
    seen, ret, done = [obs], 0.0, False
    while not done:
        obs, r, done, _, _ = env.step(policy(obs))
        seen.append(obs)
        ret += r
    return np.array(seen), ret


def test_import_fishlib_does_not_import_gymnasium():
    code = "import sys, fishlib; print('gymnasium' in sys.modules); fishlib.rl; print('gymnasium' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["False", "True"]


def test_make_works_after_import_gymnasium_alone():
    # Gymnasium's module:id form imports fishlib.rl, which registers the id (and its vector entry point)
    code = ("import sys, gymnasium as gym; e = gym.make('fishlib.rl:fishlib/FishFeeding-v0', case=2); e.reset(seed=0);"
            "v = gym.make_vec('fishlib/FishFeeding-v0', num_envs=2);"
            "print(type(e.unwrapped).__name__, type(v).__name__, e.spec.id)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["FishFeedingEnv", "FishFeedingBatch", "fishlib/FishFeeding-v0"]


@pytest.mark.parametrize("action", [True, False, np.bool_(True), 1.0, -1, 10, "1"])
def test_env_rejects_bad_actions(action):
    env = rl.FishFeedingEnv(case=1)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action must be an integer"):
        env.step(action)
    env.step(np.int64(1))  # a numpy integer is a valid action


def test_one_fish_at_full_ration_stays_inside_the_box():
    """The extreme reachable weight: one fish, full ration, best water all season (~21 kg)."""
    env = rl.FishFeedingEnv(best_water(1))
    seen, _ = rollout(env, lambda o: env.action_space.n - 1)
    w_end = seen[-1, 0]
    assert w_end > 20_000  # the model's fish really grows that large
    assert all(env.observation_space.contains(o) for o in seen)
    # bounded from the model, not by a magic number: within 15 % of the weight reached
    assert w_end < env.observation_space.high[0] < 1.15 * w_end
    assert env.observation_space.high[0] == pytest.approx(rl.weight_bound(env.scenario, env.params) , rel=1e-12)


def test_mean_weight_jump_after_mass_deaths_stays_inside_the_box():
    """Printed model: many fish grow as one biomass; when most die, the mean weight jumps."""
    nd = 336
    uia = np.zeros(nd)
    uia[-6:] = 1.4  # k1 near 99 %/day: most fish die in the last days
    env = rl.FishFeedingEnv(best_water(100, uia=uia))
    seen, _ = rollout(env, lambda o: env.action_space.n - 1)
    alive = seen[:, 1]
    assert alive[-1] < 10 and alive[-1] >= 1
    assert np.max(np.diff(seen[:, 0])) > 0  # the jump happened
    assert all(env.observation_space.contains(o) for o in seen)


@pytest.mark.parametrize("growth", ["printed", "per_capita"])
def test_weight_bound_holds_for_both_growth_forms(growth):
    p = fl.Params.for_cases(growth=growth)
    for n_fish in (1, 10, 100):
        sc = best_water(n_fish, params=p)
        w, _ = fl.model.simulate_open_loop(sc.w0, np.ones(sc.n_days), sc.T, sc.DO, sc.UIA, n_fish, p)
        b = rl.weight_bound(sc, p)
        assert w.max() < b
        if n_fish == 1:  # one fish: the bound is tight (it only drops catabolism)
            assert b < 1.15 * w.max()


def test_render_modes_follow_gymnasium():
    assert rl.FishFeedingEnv.metadata["render_modes"] == ["rgb_array"]
    env = rl.FishFeedingEnv(case=1, render_mode=None)
    env.reset(seed=0)
    assert env.render() is None
    with pytest.raises(ValueError, match="render_mode"):
        rl.FishFeedingEnv(case=1, render_mode="human")
    env = rl.FishFeedingEnv(case=1, render_mode="rgb_array")
    env.reset(seed=0)
    for _ in range(50):
        env.step(9)
    img = env.render()
    assert img.dtype == np.uint8 and img.ndim == 3 and img.shape[2] == 3
    assert img.shape[:2] == (280, 480)
    assert len(np.unique(img.reshape(-1, 3), axis=0)) > 10  # a drawn figure, not a blank canvas


def test_make_with_rgb_array_warns_nothing_and_passes_the_checker():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        env = gym.make(rl.ENV_ID, case=3, render_mode="rgb_array")
        env.reset(seed=0)
        env.step(0)
        env.render()
    check_env(env.unwrapped)


def test_make_vec_uses_the_batch_and_matches_sync_vector_env():
    """Same actions through gym's SyncVectorEnv of single envs and through the batch: identical."""
    sc = fl.case(3).first_days(5)
    batch = gym.make_vec(rl.ENV_ID, num_envs=3, scenario=sc)
    sync = gym.make_vec(rl.ENV_ID, num_envs=3, vectorization_mode="sync", scenario=sc)
    assert isinstance(batch, rl.FishFeedingBatch) and batch.metadata["autoreset_mode"] == sync.metadata["autoreset_mode"]
    assert batch.single_observation_space == sync.single_observation_space
    assert batch.action_space == sync.action_space
    ob, _ = batch.reset(seed=1)
    os_, _ = sync.reset(seed=1)
    np.testing.assert_array_equal(ob, os_)
    rng = np.random.default_rng(0)
    n_term = 0
    for _ in range(14):  # five-day seasons: two autoresets
        a = rng.integers(0, 10, size=3)
        ob, rb, tb, trb, ib = batch.step(a)
        os_, rs, ts, trs, is_ = sync.step(a)
        np.testing.assert_allclose(ob, os_, rtol=1e-12, atol=0)
        np.testing.assert_allclose(rb, rs, rtol=1e-12, atol=0)
        np.testing.assert_array_equal(tb, ts)
        np.testing.assert_array_equal(trb, trs)
        np.testing.assert_array_equal(ib["_f"], is_.get("_f", np.zeros(3, bool)))
        np.testing.assert_allclose(ib["food_g"], is_.get("food_g", np.zeros(3)), rtol=1e-12)
        assert batch.observation_space.contains(ob)
        n_term += int(tb.sum())
    assert n_term == 6


def test_batch_rejects_bad_arguments():
    with pytest.raises(ValueError, match="num_envs"):
        rl.FishFeedingBatch(fl.case(1), True)
    b = rl.FishFeedingBatch(fl.case(1), 2)
    for bad in ([0], [0, 10], [0.0, 1.0], [True, False]):
        with pytest.raises(ValueError, match="actions must be 2 integers"):
            b.step(np.array(bad))
    b.step(np.array([0, 1]))
    with pytest.raises(RuntimeError, match="advance"):
        b.advance(np.array([0, 1]))


def test_spec_to_json_round_trip():
    kw = dict(case=3, n_fish=5, feed_levels=[0.1, 0.5, 1.0], lam=0.01, case_options={"spike_day": 100},
              params={"R": 0.08})
    env = gym.make(rl.ENV_ID, **kw)
    spec = EnvSpec.from_json(env.spec.to_json())
    again = gym.make(spec)
    pol = lambda o: int(o[0] < o[3]) * 2  # noqa: E731 - full ration below the reference
    seen1, r1 = rollout(env, pol)
    seen2, r2 = rollout(again, pol)
    np.testing.assert_array_equal(seen1, seen2)
    assert r1 == r2
    assert env.unwrapped.params.R == 0.08 and env.unwrapped.scenario.n_fish == 5
    # a Scenario object is the documented limitation
    with pytest.raises(TypeError):
        gym.make(rl.ENV_ID, scenario=fl.case(1)).spec.to_json()


def test_policy_adapter_runs_under_simulate_like_the_env():
    """A policy stepped by the env and by simulate (through the adapter) feeds the same."""
    sc = fl.case(2, n_fish=10)
    pol = lambda o: 9 if o[0] < o[3] else 0  # noqa: E731
    env = rl.FishFeedingEnv(sc)
    seen, ret = rollout(env, pol)
    res = fl.simulate(sc, PolicyController(pol))
    np.testing.assert_allclose(res.trajectory["weight_g"].to_numpy(), seen[:-1, 0], rtol=1e-12)
    assert res.summary["final_weight_g"] == pytest.approx(seen[-1, 0], rel=1e-12)
    f = res.trajectory["f"].to_numpy()
    assert set(np.unique(f)) == {0.1, 1.0}
    with pytest.raises(ValueError, match="policy"):
        PolicyController(42)
    with pytest.raises(ValueError, match="action index"):
        fl.simulate(sc, PolicyController(lambda o: 10))


def test_autoreset_morning_is_the_reset_morning_and_day_steps_agree():
    # the step after a season ends restarts it: its observation is reset()'s, bit for bit
    b = rl.FishFeedingBatch(num_envs=2, scenario=fl.case(1, n_fish=3).first_days(3))   # 6.24 * 3 / 3 != 6.24
    first, _ = b.reset(seed=0)
    for _ in range(3):
        obs, r, term, _, _ = b.step(np.array([9, 0]))
    assert term.all()
    obs, r, term, _, _ = b.step(np.array([9, 0]))
    assert np.array_equal(obs, first) and (r == 0).all() and not term.any()
    # one day step (rl.season_day) for the env, the batch's step and its advance
    env = rl.FishFeedingEnv(scenario=fl.case(3).first_days(40))
    env.reset(seed=0)
    adv = rl.FishFeedingBatch(num_envs=1, scenario=env.scenario)
    stp = rl.FishFeedingBatch(num_envs=1, scenario=env.scenario)
    stp.reset(seed=0)
    for day in range(40):
        a = day % 10
        o, r1, *_ = env.step(a)
        r2, _ = adv.advance(np.array([a]))
        o3, r3, *_ = stp.step(np.array([a]))
        assert r1 == r2[0] == r3[0] and np.array_equal(o, o3[0]) and adv.weight[0] == o[0]
