"""A deep-RL contender for the farmer (issue 22): PPO on the farmer's observation, for the profit.

:class:`FarmerEnv` is one season of the farmer's study (:func:`fishlib.farmer.farmer_scenario`)
in the pond, day by day exactly as :func:`fishlib.simulate` runs it (the same plant step, the
same pond step, the same feed bill), so that a policy trained here and run as a controller
(:class:`PPOFarmer`) earns under ``simulate`` what it earned in training (a test checks it
season for season).

* **Observation** (what a farmer has, scaled to order one): the last weighed mean weight
  (/100 g) and its age (/7 days), the days left to the harvest (/season), this morning's water
  ((T - 29.7)/5 degC, DO/10 mg/L, 10 UIA mg/L) and the fish alive (/stocked). No reference.
* **Action**: one of :data:`LEVELS`, f = 0, 0.1, ..., 1.
* **Reward**: the day's profit, ``(P_fish x biomass gained - P_feed x feed billed) / 1000``
  (THB for the stock; the feed as the season's summary bills it, :func:`fishlib.physiology.daily_feed`
  of the controllers' model). A season's return is therefore its profit before the pond's
  electricity (the same base aeration for every policy) less the stocked fish's value.
* **Domain randomisation**: each episode's fish is drawn from the study's box (h, rho, m, n,
  k_min, j, T_opt within +-10 % of the preset, :func:`fishlib.plants.box_plants`), and half the
  episodes are weighed by a sample of 5 fish every 7 days (:class:`fishlib.measurement.Sampling`).

Training (:func:`train`, ``python -m fishlib.ppo``, ``make ppo``): Stable-Baselines3 PPO with an
MLP on the CPU, seeded; the policy, its training curve and its costs are written to
``data/ppo_farmer.zip`` and ``data/ppo_farmer.json``. Stable-Baselines3 and torch are extras
(``requirements-extra.txt``); the book never trains.
"""
from __future__ import annotations

import json
import time
from pathlib import Path

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from .checks import check_int, check_real
from .controllers.base import Controller, Decision, Observation

DATA = Path(__file__).resolve().parent.parent / "data"
POLICY_PATH = DATA / "ppo_farmer.zip"
INFO_PATH = DATA / "ppo_farmer.json"
#: The feeding levels of the action (fraction of satiation).
LEVELS = np.round(np.linspace(0.0, 1.0, 11), 10)
#: PPO's settings (Stable-Baselines3 names); gamma near 1: the season's profit is decided months ahead.
PPO_SETTINGS = {"n_steps": 1344, "batch_size": 336, "n_epochs": 5, "gamma": 0.999, "gae_lambda": 0.98,
                "learning_rate": 3e-4, "ent_coef": 0.01, "clip_range": 0.2}


def farmer_observation(weight_g: float, age_days: int, days_left: int, n_days: int, T: float, DO: float,
                       UIA: float, alive: int, n_fish: int) -> np.ndarray:
    """The scaled observation of a morning (module docstring), float32.

    Parameters
    ----------
    weight_g : float
        The last weighed mean weight, g (> 0).
    age_days : int
        Days since that weighing (>= 0).
    days_left : int
        Days left to the harvest (0 to ``n_days``).
    n_days : int
        The season's length, days (>= 1).
    T : float
        This morning's water temperature, °C.
    DO : float
        This morning's dissolved oxygen, mg/L (>= 0).
    UIA : float
        This morning's un-ionised ammonia, mg/L (>= 0).
    alive : int
        Fish alive this morning (0 to ``n_fish``).
    n_fish : int
        Fish stocked (>= 1).

    Examples
    --------
    >>> [round(float(x), 3) for x in farmer_observation(50.0, 3, 100, 336, 29.7, 5.0, 0.05, 10, 10)]
    [0.5, 0.429, 0.298, 0.0, 0.5, 0.5, 1.0]
    """
    return np.array([weight_g / 100.0, age_days / 7.0, days_left / n_days, (T - 29.7) / 5.0, DO / 10.0,
                     10.0 * UIA, alive / n_fish], dtype=np.float32)


class FarmerEnv(gym.Env):
    """One season of the farmer's study as a Gymnasium environment (module docstring).

    Parameters
    ----------
    scenario : Scenario, optional
        Default :func:`fishlib.farmer.farmer_scenario`.
    prices : fishlib.economics.Prices, optional
        Default the Thai prices.
    randomise : bool
        Draw each episode's fish from the box (True) or use the scenario's model (False).
    sampling_share : float
        Share of episodes weighed weekly by a sample (the others: the true mean every morning).

    Examples
    --------
    >>> env = FarmerEnv(randomise=False, sampling_share=0.0)
    >>> obs, _ = env.reset(seed=0)
    >>> [round(float(x), 3) for x in obs[:3]]
    [0.062, 0.0, 1.0]
    >>> _, r, done, _, _ = env.step(10)   # the full ration on day 1
    >>> round(float(r), 4), done
    (0.2155, False)
    """

    metadata = {"render_modes": []}

    def __init__(self, scenario=None, prices=None, randomise: bool = True, sampling_share: float = 0.5):
        from .checks import check_bool
        from .economics import Prices
        from .farmer import farmer_scenario
        from .scenarios import Scenario

        if scenario is not None and not isinstance(scenario, Scenario):
            raise ValueError(f"scenario must be None or a fishlib Scenario, got {type(scenario).__name__}")
        if prices is not None and not isinstance(prices, Prices):
            raise ValueError(f"prices must be None or a fishlib.economics.Prices, got {type(prices).__name__}")
        self.scenario = farmer_scenario() if scenario is None else scenario
        self.prices = Prices.thailand() if prices is None else prices
        self.randomise = check_bool("randomise", randomise)
        self.sampling_share = check_real("sampling_share", sampling_share, 0.0, 1.0)
        self.action_space = spaces.Discrete(LEVELS.size)
        self.observation_space = spaces.Box(-10.0, 10.0, shape=(7,), dtype=np.float32)

    def reset(self, *, seed=None, options=None):
        """Start a season: draw the episode's fish and weighing, stock the pond; returns (observation, {}).

        Parameters
        ----------
        seed : int, optional
            Seeds the environment's generator (Gymnasium's rule: None keeps the current one).
        options : dict, optional
            Unused; Gymnasium's signature.
        """
        from .measurement import Sampling
        from .physiology import Feed
        from .plants import PopulationPlant, box_plants
        from .pond import Pond

        super().reset(seed=seed)
        sc, rng = self.scenario, self.np_random
        p = sc.params
        fish = box_plants(1, 0.10, base=p, seed=rng)[0] if self.randomise else p
        self.plant = PopulationPlant(fish)
        self.plant.reset(sc, rng)
        self.measurement = Sampling(k=5, every=7) if rng.random() < self.sampling_share else None
        water = {k: np.asarray(getattr(sc, k), float) for k in ("T", "DO", "UIA")}
        self.pw = Pond().start(sc.n_fish, water, water)
        self.i, self.seen, self.seen_index = 0, 0.0, 0
        self._h_feed = Feed.of(p).h_feed(p)
        return self._observe(), {}

    def _observe(self) -> np.ndarray:
        sc, plant, i = self.scenario, self.plant, self.i
        alive = plant.alive
        if i < sc.n_days and alive > 0:
            w = plant.biomass / alive
            if self.measurement is None or self.measurement.is_sampling_day(i):
                self.seen = w if self.measurement is None else self.measurement.measure(i, i + 1, plant,
                                                                                        self.np_random)
                self.seen_index = i
            m = self.pw.morning(i)
            self.water = (m["T"], m["DO"], m["UIA"])
        return farmer_observation(self.seen, i - self.seen_index, sc.n_days - i, sc.n_days, *self.water, alive,
                                  sc.n_fish)

    def step(self, action):
        """One day: feed level ``LEVELS[action]``; returns (observation, reward, terminated, truncated, {}).

        Parameters
        ----------
        action : int
            Index of the feeding level in :data:`LEVELS`, 0 to 10 (f = 0, 0.1, ..., 1).
        """
        from .model import water_factors

        sc, plant, i = self.scenario, self.plant, self.i
        p, fish = sc.params, plant.params
        f = float(LEVELS[int(action)])
        xi, alive = plant.biomass, plant.alive
        mT, mDO, mUIA = self.water
        fed = f * p.R * xi                                   # simulate's pond bookkeeping, line for line
        wf = water_factors(mT, mDO, mUIA, fish)
        eaten = fed * float(wf.tau * wf.sigma * wf.v)
        day = self.pw.step(i, self.pw.actions_for(i, {}, fed, eaten, xi), fed, eaten, xi)
        # the summary's bill (physiology.daily_feed's arithmetic, on scalars: a third of the step's time)
        wd = water_factors(day["T"], day["DO"], day["UIA"], p)
        mass = (alive * (xi / alive)) ** p.m if p.growth == "printed" else alive * (xi / alive) ** p.m
        bill = float(f * self._h_feed * (wd.tau * wd.sigma * wd.v) * mass)
        plant.step(f, day["T"], day["DO"], day["UIA"])
        pr = self.prices
        reward = (pr.fish_per_kg * (plant.biomass - xi) - pr.feed_per_kg * bill) / 1000.0
        self.i += 1
        done = self.i >= sc.n_days or plant.alive == 0
        return self._observe(), float(reward), bool(done), False, {}


class PPOFarmer(Controller):
    """A policy of :class:`FarmerEnv` (a Stable-Baselines3 model or ``obs -> action index``) as a controller.

    Parameters
    ----------
    policy : object
        A Stable-Baselines3 model (with ``predict(obs, deterministic=True)``) or a callable ``obs -> action index``
        (0 to 10, an index of :data:`LEVELS`).
    name : str, optional
        The controller's label in tables (default ``"PPO"``).

    Examples
    --------
    >>> from fishlib import simulate
    >>> from fishlib.farmer import farmer_scenario
    >>> from fishlib.pond import Pond
    >>> r = simulate(farmer_scenario(days=20), PPOFarmer(lambda obs: 10), pond=Pond())
    >>> set(r.trajectory["f"])
    {1.0}
    """

    name = "PPO"

    def __init__(self, policy, name: str = "PPO"):
        if not (hasattr(policy, "predict") or callable(policy)):
            raise ValueError(f"policy must have predict(obs) or be callable, got {type(policy).__name__}")
        self.policy = policy
        self.name = name

    def make_step(self, obs: Observation) -> Decision:
        sc = self.scenario
        o = farmer_observation(obs.weight_g, obs.sample_age_days, sc.n_days - obs.index, sc.n_days, obs.T, obs.DO,
                               obs.UIA, obs.alive, sc.n_fish)
        a = self.policy.predict(o, deterministic=True)[0] if hasattr(self.policy, "predict") else self.policy(o)
        a = int(np.asarray(a).ravel()[0])
        if not 0 <= a < LEVELS.size:
            raise ValueError(f"the policy must return an action index in [0, {LEVELS.size - 1}], got {a}")
        return Decision(f=float(LEVELS[a]))

    def __repr__(self) -> str:
        return f"PPOFarmer({type(self.policy).__name__})"


def train(total_timesteps: int = 400_000, seed: int = 0, n_envs: int = 4, progress: bool = True):
    """Train PPO on :class:`FarmerEnv` with domain randomisation; returns (model, info).

    ``info``: the seed, the settings, environment steps, CPU seconds and the training curve
    (episode returns, in the order the episodes ended). Needs Stable-Baselines3 (an extra).

    Parameters
    ----------
    total_timesteps : int, optional
        Environment steps (days) of training, >= 1 (default 400 000).
    seed : int, optional
        Seed of the environments and of PPO, >= 0 (default 0).
    n_envs : int, optional
        Parallel environments (vectorised in this process), >= 1 (default 4).
    progress : bool, optional
        Not used yet: training always runs without a bar (``progress_bar=False``); default True.

    Examples
    --------
    >>> train(0)
    Traceback (most recent call last):
    ...
    ValueError: total_timesteps must be an integer in [1, inf], got 0
    """
    total_timesteps = check_int("total_timesteps", total_timesteps, 1)
    n_envs, seed = check_int("n_envs", n_envs, 1), check_int("seed", seed, 0)
    from stable_baselines3 import PPO
    from stable_baselines3.common.env_util import make_vec_env

    venv = make_vec_env(FarmerEnv, n_envs=n_envs, seed=seed)
    model = PPO("MlpPolicy", venv, seed=seed, device="cpu", verbose=0, **PPO_SETTINGS)
    t0 = time.process_time()
    model.learn(total_timesteps=total_timesteps, progress_bar=False)
    cpu = time.process_time() - t0
    curve = [float(r) for env in venv.envs for r in env.get_episode_rewards()]
    ends = [int(t) for env in venv.envs for t in np.cumsum(env.get_episode_lengths())]
    order = np.argsort(ends, kind="stable")
    info = {"seed": seed, "n_envs": n_envs, "settings": PPO_SETTINGS, "env_steps": int(model.num_timesteps),
            "cpu_seconds": cpu, "episode_returns": [curve[k] for k in order], "episode_ends": [ends[k] for k in order]}
    return model, info


def main(argv=None) -> int:
    """``python -m fishlib.ppo [--steps N] [--seed S]``: train and write data/ppo_farmer.{zip,json}.

    Parameters
    ----------
    argv : list of str, optional
        The command-line arguments; None: ``sys.argv[1:]``.

    Examples
    --------
    >>> main(["--steps", "0"])
    Traceback (most recent call last):
    ...
    ValueError: total_timesteps must be an integer in [1, inf], got 0
    """
    import argparse

    ap = argparse.ArgumentParser(description="PPO for the farmer (issue 22)")
    ap.add_argument("--steps", type=int, default=400_000)
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args(argv)
    check_int("total_timesteps", a.steps, 1)
    check_int("seed", a.seed, 0)
    import torch

    torch.set_num_threads(1)
    model, info = train(a.steps, a.seed)
    model.save(POLICY_PATH)
    info["replay"] = replay_profits(model)
    INFO_PATH.write_text(json.dumps(info, indent=1) + "\n")
    print(f"wrote {POLICY_PATH} and {INFO_PATH}: {info['env_steps']} steps, {info['cpu_seconds'] / 60:.1f} CPU min")
    return 0


def replay_profits(model, cells=(("nominal", 0, "exact"), ("box", 3, "exact"), ("nominal", 2, "noisy weighing"))):
    """The profit (THB) of ``model`` as :class:`PPOFarmer` in a few cells of the farmer's study (for the replay test).

    Parameters
    ----------
    model : object
        A policy as :class:`PPOFarmer` takes it (a Stable-Baselines3 model or ``obs -> action index``).
    cells : sequence of (str, int, str), optional
        The (distribution, plant, setting) cells of :func:`fishlib.farmer.cells` replayed (default three).

    Examples
    --------
    >>> [round(c["profit"], 2) for c in replay_profits(lambda obs: 10, cells=[("nominal", 0, "exact")])]  # full ration
    [-75.49]
    """
    from .farmer import farmer_scenario, run_cell

    sc = farmer_scenario()
    return [{"distribution": d, "plant": k, "setting": s,
             "profit": run_cell(sc, d, k, s, PPOFarmer(model), n=30)["profit"]} for d, k, s in cells]


def load(path=None):
    """The committed policy (``data/ppo_farmer.zip``) as a Stable-Baselines3 PPO on the CPU.

    Parameters
    ----------
    path : str or Path, optional
        The policy's ``.zip``; None: :data:`POLICY_PATH` (``data/ppo_farmer.zip``).

    Examples
    --------
    >>> load("no/such/policy.zip")
    Traceback (most recent call last):
    ...
    FileNotFoundError: no PPO policy at no/such/policy.zip (make ppo writes data/ppo_farmer.zip)
    """
    path = Path(POLICY_PATH if path is None else path)
    if not path.is_file():
        raise FileNotFoundError(f"no PPO policy at {path} (make ppo writes data/ppo_farmer.zip)")
    from stable_baselines3 import PPO

    return PPO.load(path, device="cpu")


__all__ = ["FarmerEnv", "PPOFarmer", "farmer_observation", "train", "load", "replay_profits", "LEVELS"]


if __name__ == "__main__":   # pragma: no cover
    raise SystemExit(main())
