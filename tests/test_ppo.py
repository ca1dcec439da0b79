"""PPO for the farmer (fishlib.ppo): the environment is simulate's season; the committed policy replays exactly."""
import json

import numpy as np
import pytest

from fishlib import simulate
from fishlib.economics import economic_summary
from fishlib.pond import Pond
from fishlib.ppo import INFO_PATH, LEVELS, POLICY_PATH, FarmerEnv, PPOFarmer, farmer_observation


def policy(o):
    """Hold the fish small early, the full ration late (by the days left)."""
    return 10 if o[2] < 0.5 else (3 if o[0] < 0.1 else 1)


def test_a_seasons_return_is_its_profit_under_simulate():
    env = FarmerEnv(randomise=False, sampling_share=0.0)
    obs, _ = env.reset(seed=0)
    total, done, steps = 0.0, False, 0
    while not done:
        obs, r, done, _, _ = env.step(policy(obs))
        total += r
        steps += 1
    res = simulate(env.scenario, PPOFarmer(policy), pond=Pond())
    e = economic_summary(res)
    stocked = 73.9 * float(res.trajectory.biomass_g.iloc[0]) / 1000
    assert steps == env.scenario.n_days
    # the return is the profit before the (policy-independent) base aeration, less the stocked fish
    assert total == pytest.approx(e["profit"] + e["energy_cost"] - stocked, rel=1e-12)


def test_domain_randomisation_and_weighing_are_seeded():
    a, b = FarmerEnv(), FarmerEnv()
    oa, _ = a.reset(seed=5)
    ob, _ = b.reset(seed=5)
    assert a.plant.params == b.plant.params and (a.measurement is None) == (b.measurement is None)
    for _ in range(20):
        oa, ra, *_ = a.step(7)
        ob, rb, *_ = b.step(7)
    assert np.array_equal(oa, ob) and ra == rb
    fish, params = set(), set()
    for s in range(3):
        env = FarmerEnv()
        env.reset(seed=s)
        fish.add(env.plant.biomass)                                # the same stocked fish ...
        params.add(env.plant.params.h)
    assert len(fish) == 1 and len(params) == 3                    # ... different fish


def test_observation_and_levels():
    assert LEVELS.tolist() == [0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0]
    o = farmer_observation(100.0, 7, 336, 336, 34.7, 10.0, 0.1, 5, 10)
    assert o.tolist() == [1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 0.5]
    with pytest.raises(ValueError, match="policy"):
        PPOFarmer(3.0)
    with pytest.raises(ValueError, match="sampling_share"):
        FarmerEnv(sampling_share=2.0)


@pytest.mark.sb3
def test_the_committed_policy_replays_exactly():
    from fishlib.ppo import load, replay_profits

    info = json.loads(INFO_PATH.read_text())
    assert POLICY_PATH.is_file() and info["env_steps"] > 0 and info["cpu_seconds"] > 0
    assert len(info["episode_returns"]) == len(info["episode_ends"]) > 10
    got = replay_profits(load(), cells=[(d["distribution"], d["plant"], d["setting"]) for d in info["replay"]])
    for want, have in zip(info["replay"], got):
        assert have["profit"] == pytest.approx(want["profit"], rel=1e-9)
