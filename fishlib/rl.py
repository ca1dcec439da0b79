"""The feeding problem as a reinforcement-learning environment (Gymnasium API).

One step is one day of a :class:`~fishlib.scenarios.Scenario`, with the same day semantics
as :func:`fishlib.simulate`: the observation is the morning state of day d, the action picks
a feeding level f_d, the plant (:func:`fishlib.model.step_day`) integrates day d with that
day's water, then the day's deaths die (:func:`fishlib.model.daily_deaths`).

Reward (paper Sec. 3.4), for the morning state s_t and the day's feeding f::

    r_t = -[((w - w_ref) / w_ref)**2 + lam f_t**2]

The paper writes ``w(s_t)``, "the fish weight at the state s_t", without saying whether
s_t is the state the action is taken in or the one it leads to. We take the weight the
action leads to, the next morning's (against the next morning's reference; after the last
day, the last day's reference): then a day's feeding shows in its own reward. With the
other reading the tracking term of r_t does not depend on a_t at all, and on a coarse grid,
where most days lead back into the same cell, Q-learning then barely sees what feeding does
(we tried it: greedy RMSE above 40 % in Case 1). A season's undiscounted return is thus
``-[sum over mornings 2..n+1 of e**2 + lam sum f**2]`` (a test checks it against
``simulate``).

Two implementations share this definition and are tested to agree:

* :class:`FishFeedingEnv`, a plain ``gymnasium.Env`` (one season, scalar plant), registered
  as ``"fishlib/FishFeeding-v0"`` at import of this module;
* :class:`FishFeedingBatch`, ``n_envs`` seasons in lock-step as numpy arrays. All of them are
  on the same day, so the water factors are scalars and only biomass, population and
  feeding are arrays: one ``step_day`` call steps the whole batch. The Q-learning trainer
  uses it.
"""
from __future__ import annotations

import numpy as np
import gymnasium as gym
from gymnasium import spaces

from .checks import check_real
from .metrics import stage_cost
from .model import step_day
from .params import Params
from .scenarios import Scenario, case as make_case

ENV_ID = "fishlib/FishFeeding-v0"
W_MAX = 1.0e4  #: upper bound of the weight observations, g

#: Default feeding levels: ten levels 0.1, 0.2, ..., 1.0 (the paper's saturation bounds).
DEFAULT_LEVELS = tuple(float(x) for x in np.round(np.linspace(0.1, 1.0, 10), 10))

#: Default feed penalty: MPC1's lambda = 0.002 (paper Sec. 4), so the Q-learning and MPC1
#: rewards are the same stage cost.
DEFAULT_LAM = 0.002


def reward(weight, reference, f, lam):
    """r = -[((w - w_ref)/w_ref)**2 + lam f**2]; numpy-vectorised. Weights in g."""
    return -stage_cost(weight, reference, f, lam)


def check_levels(levels) -> np.ndarray:
    """Feeding levels as a sorted float array in [0.1, 1] (ValueError otherwise)."""
    arr = np.asarray(levels, dtype=float)
    if arr.ndim != 1 or arr.size < 2:
        raise ValueError(f"feed_levels must be a 1-D sequence of at least 2 levels, got {levels!r}")
    if not np.isfinite(arr).all() or arr.min() < 0.1 - 1e-12 or arr.max() > 1.0 + 1e-12:
        raise ValueError(f"feed_levels must lie in [0.1, 1], got {levels!r}")
    if np.any(np.diff(arr) <= 0):
        raise ValueError(f"feed_levels must be strictly increasing, got {levels!r}")
    return arr


def check_lam(lam) -> float:
    return check_real("lam", lam, 0.0)


def _scenario(scenario, case, n_fish) -> Scenario:
    if scenario is None:
        return make_case(case, n_fish=n_fish)
    if not isinstance(scenario, Scenario):
        raise ValueError(f"scenario must be a fishlib Scenario or None, got {type(scenario).__name__}")
    return scenario


class FishFeedingEnv(gym.Env):
    """One season of fish feeding as a Gymnasium environment.

    Observation (float64): ``[mean weight g, fish alive, day (1-based), reference weight g]``
    of the morning. After the last day the observation is the morning after the season, with
    the last day's reference. Action: index into ``feed_levels``. ``terminated`` is set when
    the season ends (the day is part of the observation, so the end is a true terminal
    state) or all fish are dead; the environment never truncates. ``info`` holds the day's
    ``f``, ``food_g`` (ration of one average fish, R f w, with ``params.R``) and ``deaths``.
    The plant is deterministic: the seed of ``reset`` only seeds ``self.np_random``.
    """

    metadata = {"render_modes": []}

    def __init__(self, scenario: Scenario | None = None, case: int = 1, n_fish: int = 10, feed_levels=DEFAULT_LEVELS,
                 lam: float = DEFAULT_LAM, params: Params | None = None):
        super().__init__()
        self.scenario = _scenario(scenario, case, n_fish)
        self.params = self.scenario.params if params is None else params
        self.levels = check_levels(feed_levels)
        self.lam = check_lam(lam)
        self.action_space = spaces.Discrete(self.levels.size)
        # Finite bounds (the checker warns on infinite ones): no tilapia of this model nears 10 kg.
        high = np.array([W_MAX, self.scenario.n_fish, self.scenario.n_days + 1, W_MAX])
        self.observation_space = spaces.Box(low=np.array([0.0, 0.0, 1.0, 0.0]), high=high, dtype=np.float64)
        self._i = 0
        self._xi = 0.0
        self._alive = 0
        self._carry = 0.0

    def _obs(self) -> np.ndarray:
        s = self.scenario
        w = self._xi / self._alive if self._alive > 0 else 0.0
        ref = s.reference[min(self._i, s.n_days - 1)]
        return np.array([w, float(self._alive), float(self._i + 1), ref], dtype=np.float64)

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        self._i = 0
        self._alive = int(self.scenario.n_fish)
        self._xi = self.scenario.w0 * self._alive
        self._carry = 0.0  # fractional deaths carried from day to day (fishlib.model.daily_deaths)
        return self._obs(), {}

    def step(self, action):
        if not self.action_space.contains(action):
            raise ValueError(f"action must be an integer in [0, {self.levels.size - 1}], got {action!r}")
        s, i = self.scenario, self._i
        if i >= s.n_days or self._alive == 0:
            raise RuntimeError("step() called on a finished season; call reset()")
        f = float(self.levels[int(action)])
        w = self._xi / self._alive
        xi, alive, deaths, self._carry = step_day(self._xi, self._alive, f, s.T[i], s.DO[i], s.UIA[i], self.params,
                                                  carry=self._carry)
        self._xi, self._alive, self._i = float(xi), int(alive), i + 1
        w_next = self._xi / self._alive if self._alive > 0 else 0.0
        r = float(reward(w_next, s.reference[min(i + 1, s.n_days - 1)], f, self.lam))
        terminated = self._i >= s.n_days or self._alive == 0
        info = {"f": f, "food_g": self.params.R * f * w, "deaths": int(deaths)}
        return self._obs(), r, bool(terminated), False, info


class FishFeedingBatch:
    """``n_envs`` seasons of one scenario in lock-step (plain numpy, no Gymnasium overhead).

    ``reset()`` puts every season on the morning of day 1; ``step(actions)`` takes one
    action index per season and returns ``(reward, done)`` arrays; the state is read from
    the attributes ``index`` (0-based day, shared), ``biomass``, ``alive`` and ``weight``.
    A season whose fish all died stays at zero (reward 0, ``done`` True).
    """

    def __init__(self, scenario: Scenario, n_envs: int, feed_levels=DEFAULT_LEVELS, lam: float = DEFAULT_LAM,
                 params: Params | None = None):
        if isinstance(n_envs, bool) or not isinstance(n_envs, (int, np.integer)) or n_envs < 1:
            raise ValueError(f"n_envs must be a positive integer, got {n_envs!r}")
        self.scenario = _scenario(scenario, 1, 10)
        self.params = self.scenario.params if params is None else params
        self.levels = check_levels(feed_levels)
        self.lam = check_lam(lam)
        self.n_envs = int(n_envs)
        s = self.scenario
        # Plain float lists: indexing them gives Python floats, the cheapest scalars for step_day.
        self._T, self._DO, self._UIA = s.T.tolist(), s.DO.tolist(), s.UIA.tolist()
        self._ref = s.reference.tolist()
        self.reset()

    def reset(self) -> None:
        s = self.scenario
        self.index = 0
        self.alive = np.full(self.n_envs, s.n_fish, dtype=np.int64)
        self.biomass = np.full(self.n_envs, s.w0 * s.n_fish)
        self.weight = np.full(self.n_envs, s.w0)
        self.carry = np.zeros(self.n_envs)  # fractional deaths carried from day to day

    @property
    def done(self) -> bool:
        return self.index >= self.scenario.n_days

    def step(self, actions: np.ndarray):
        i = self.index
        f = self.levels[actions]
        living = self.alive > 0
        xi, alive, _, self.carry = step_day(self.biomass, self.alive, f, self._T[i], self._DO[i], self._UIA[i],
                                            self.params, carry=self.carry)
        self.biomass, self.alive = xi, alive
        self.weight = np.divide(xi, alive, out=np.zeros_like(xi), where=alive > 0)
        self.index = i + 1
        r = reward(self.weight, self._ref[min(i + 1, len(self._ref) - 1)], f, self.lam)
        r = np.where(living, r, 0.0)
        done = (alive == 0) | (self.index >= self.scenario.n_days)
        return r, done


def _register() -> None:
    if ENV_ID not in gym.envs.registry:
        gym.register(id=ENV_ID, entry_point="fishlib.rl:FishFeedingEnv")


_register()
