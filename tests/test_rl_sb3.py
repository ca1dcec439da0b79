"""Stable-Baselines3 PPO on the registered environment, end to end (marker ``sb3``: make test-extra).

Only checks that the pipeline works (make_vec_env on the id, PPO learns without warnings,
the policy runs under fishlib.simulate); a few thousand steps teach PPO little.
"""
import warnings

import numpy as np
import pytest

import fishlib as fl
from fishlib import rl
from fishlib.controllers import PolicyController

pytestmark = pytest.mark.sb3


def test_ppo_trains_on_the_registered_env_and_runs_under_simulate():
    from stable_baselines3 import PPO
    from stable_baselines3.common.env_util import make_vec_env

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        venv = make_vec_env(rl.ENV_ID, n_envs=2, seed=0, env_kwargs={"case": 1, "n_fish": 10})
        model = PPO("MlpPolicy", venv, n_steps=512, batch_size=128, n_epochs=2, seed=0, device="cpu", verbose=0)
        model.learn(total_timesteps=2048)
    assert model.num_timesteps == 2048
    assert [str(w.message) for w in caught] == []
    # the env gym made for SB3 is ours, with the render mode SB3 asks for
    assert venv.get_attr("render_mode") == ["rgb_array", "rgb_array"]

    res = fl.simulate(fl.case(1, n_fish=10), PolicyController(model, name="PPO"))
    f = res.trajectory["f"].to_numpy()
    assert np.isin(np.round(f, 10), rl.DEFAULT_LEVELS).all()
    assert res.summary["failed_solves"] == 0 and np.isfinite(res.summary["rmse_pct"])
    # the adapter gives the model the env's own observation: same actions as a direct rollout
    env = rl.FishFeedingEnv(case=1, n_fish=10)
    obs, _ = env.reset(seed=0)
    direct = []
    for _ in range(20):
        a = int(model.predict(obs, deterministic=True)[0])
        direct.append(env.levels[a])
        obs, *_ = env.step(a)
    np.testing.assert_array_equal(f[:20], direct)
