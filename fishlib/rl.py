"""The feeding problem as a reinforcement-learning environment (Gymnasium API).

One step is one day of a :class:`~fishlib.scenarios.Scenario`, with the same day semantics
as :func:`fishlib.simulate`: the observation is the morning state of day d, the action picks
a feeding level f_d, the plant (:func:`fishlib.model.step_day`) integrates day d with that
day's water, then the day's deaths die (:func:`fishlib.model.daily_deaths`: floor(p k1/100)
by default, with the carry of ``deaths_rule="accumulate"`` kept per season), and every fish
dies once the mean weight falls to 1 ng (the starvation rule,
:data:`fishlib.model.MIN_WEIGHT_G`), which terminates the episode.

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
  as ``"fishlib/FishFeeding-v0"`` on ``import fishlib.rl``, so ``gym.make(ENV_ID)`` works (with
  gymnasium alone: ``gym.make("fishlib.rl:" + ENV_ID)``, which imports this module);
* :class:`FishFeedingBatch`, ``num_envs`` seasons as numpy arrays, a
  ``gymnasium.vector.VectorEnv`` registered as the id's ``vector_entry_point``, so
  ``gym.make_vec(ENV_ID, num_envs=...)`` returns it. One ``step_day`` call steps every
  season. Its ``step`` follows Gymnasium (next-step autoreset); its ``advance`` is the
  lock-step fast path of the Q-learning trainer (all seasons on the same day, the water
  a scalar, no autoreset).

The observation space is bounded from the model (:func:`weight_bound`), not by a guess, so
every reachable observation lies in it.
"""
from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from .checks import check_choice, check_increasing, check_instance, check_int, check_real
from .metrics import stage_cost
from .model import psi_max, step_day_water, water_factors
from .params import Params
from .scenarios import Scenario
from .scenarios import case as make_case

ENV_ID = "fishlib/FishFeeding-v0"

#: Render modes of :class:`FishFeedingEnv`: the season so far as an RGB array.
RENDER_MODES = ("rgb_array",)

#: Default feeding levels: ten levels 0.1, 0.2, ..., 1.0 (the paper's saturation bounds).
DEFAULT_LEVELS = tuple(float(x) for x in np.round(np.linspace(0.1, 1.0, 10), 10))

#: Default feed penalty: MPC1's lambda = 0.002 (paper Sec. 4), so the Q-learning and MPC1
#: rewards are the same stage cost.
DEFAULT_LAM = 0.002

#: Relative margin on the model's weight bound: covers RK4's discretisation error (~1e-10).
BOUND_MARGIN = 0.01


def reward(weight, reference, f, lam):
    """r = -[((w - w_ref)/w_ref)**2 + lam f**2]; numpy-vectorised. Weights in g.

    Parameters
    ----------
    weight : float or array
        Next morning's mean weight, g.
    reference : float or array
        Next morning's reference weight, g (> 0).
    f : float or array
        The day's feeding level.
    lam : float or array
        Feed penalty (>= 0).

    Examples
    --------
    >>> round(float(reward(1.1, 1.0, 0.5, lam=0.002)), 6)
    -0.0105
    """
    return -stage_cost(weight, reference, f, lam)


def mean_reward(result, lam: float | None = None) -> float:
    """Mean per-day reward of a ``simulate`` Result, the paper's (no shaping), as the env pays it.

    r_d = -[e_{d+1}**2 + lam f_d**2] with e of the next morning (after the last day: the
    final weight against the last day's reference); ``lam`` defaults to ``DEFAULT_LAM``.
    This is the criterion Q-learning optimises, so any two controllers can be compared on it.

    Parameters
    ----------
    result : Result
        A season of :func:`fishlib.simulate`.
    lam : float, optional
        Feed penalty; None: :data:`DEFAULT_LAM`.

    Examples
    --------
    >>> import fishlib as fl
    >>> round(mean_reward(fl.simulate(fl.case(1), fl.controllers.BangBang())), 6)
    -0.027948
    """
    from .simulate import Result

    check_instance("result", result, Result, "a fishlib simulate Result")
    lam = check_lam(DEFAULT_LAM if lam is None else lam)
    t, sc = result.trajectory, result.scenario
    w = np.append(t["weight_g"].to_numpy()[1:], result.summary["final_weight_g"])
    ref = np.append(sc.reference[1:], sc.reference[-1])
    f = t["f"].to_numpy()
    return float(np.mean(reward(w, ref, f, lam)))


def season_day(biomass, alive, f, water, params: Params, carry, reference_next, lam):
    """One day of a season as the environment runs it: the plant's day, then the day's reward.

    The one day step of :class:`FishFeedingEnv`, :class:`FishFeedingBatch` (``step`` and
    ``advance``) and the lock-step Q-learning trainer: the plant's day from the day's water
    factors (:func:`fishlib.model.step_day_water`, which checks its inputs), the next
    morning's mean weight (0 g once no fish are left) and the reward against the next
    morning's reference (:func:`reward`; 0 for a season that had no fish that morning).

    Parameters
    ----------
    biomass, alive : float or ndarray
        This morning's biomass (g) and fish alive, one entry per season.
    f : float or ndarray
        The day's feeding level of each season.
    water : fishlib.model.WaterFactors
        The day's water factors (:func:`fishlib.model.water_factors`).
    params : Params
        The plant's parameters.
    carry : float or ndarray
        The deaths rule's carry (``Params.deaths_rule="accumulate"``; 0 under ``"floor"``).
    reference_next : float or ndarray
        The next morning's reference weight (g); after the last day, the last day's.
    lam : float or ndarray
        The feed penalty of the reward.

    Returns
    -------
    tuple
        ``(biomass, alive, deaths, carry, weight, reward)`` of the next morning.

    Examples
    --------
    >>> p = Params.for_cases()
    >>> out = season_day(62.4, 10, 1.0, water_factors(29.7, 8.0, 0.04, p), p, 0.0, 6.9, DEFAULT_LAM)
    >>> round(float(out[4]), 4), round(float(out[5]), 6)   # weight (g), reward
    (6.6126, -0.003735)
    """
    xi, n, deaths, carry = step_day_water(biomass, alive, f, water, params, carry=carry)
    weight = np.divide(xi, n, out=np.zeros_like(xi, dtype=float), where=n > 0)
    r = np.where(np.asarray(alive) > 0, reward(weight, reference_next, f, lam), 0.0)
    return xi, n, deaths, carry, weight, r


def check_levels(levels) -> np.ndarray:
    """Feeding levels as a sorted float array in [0.1, 1] (ValueError otherwise).

    Parameters
    ----------
    levels : sequence of float
        Feeding levels, strictly increasing in [0.1, 1], at least two.

    Examples
    --------
    >>> check_levels([0.5, 1.0]).tolist()
    [0.5, 1.0]
    """
    if isinstance(levels, (str, bytes)):
        raise ValueError(f"feed_levels must be a sequence of numbers in [0.1, 1], got {levels!r:.80}")
    try:
        np.asarray(levels, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"feed_levels must be a sequence of numbers in [0.1, 1], got {levels!r:.80}") from None
    return check_increasing("feed_levels", levels, 0.1, 1, min_size=2)


def check_lam(lam) -> float:
    """The cost weight lam of the feeding term, a finite number >= 0 (ValueError otherwise).

    Parameters
    ----------
    lam : float
        The feed penalty to check (finite, >= 0).

    Examples
    --------
    >>> check_lam(0.002)
    0.002
    """
    return check_real("lam", lam, 0.0)


def weight_bound(scenario: Scenario, params: Params | None = None, f_max: float = 1.0) -> float:
    """An upper bound (g) of every mean weight the season can reach, from the model.

    Every factor of the growth rate is at most its best value (tau, sigma, v <= 1,
    f <= ``f_max``), catabolism and the mortality term only remove biomass, and there is no
    stocking, so the biomass obeys ``xi' <= c a xi**m`` with ``a = psi_max f_max`` and
    ``c = 1`` for the printed model (``c = p0**(1-m)`` for per-capita growth, p0 fish at
    stocking). Integrated over the season from ``xi0 = p0 w0``::

        xi(t)**(1-m) <= xi0**(1-m) + (1-m) c a t       (m < 1)

    The mean weight ``xi / alive`` can exceed the individual's growth when fish die but the
    printed continuous mortality removes less biomass, so the bound is the biomass bound
    with one fish left, plus :data:`BOUND_MARGIN`. One fish at full ration in Case 1 reaches
    about 21.3 kg; this bound is 23.4 kg (x 1.01).

    Parameters
    ----------
    scenario : Scenario
        The season (stock, length).
    params : Params, optional
        The model; None: the scenario's.
    f_max : float
        The largest feeding level, in [0, 1].

    Examples
    --------
    >>> from fishlib import case
    >>> round(weight_bound(case(1, n_fish=1)))  # g: 23.4 kg x 1.01
    23683
    >>> weight_bound(case(1, n_fish=1), f_max=0.5) < weight_bound(case(1, n_fish=1))
    True
    """
    check_instance("scenario", scenario, Scenario, "a fishlib Scenario")
    p = scenario.params if params is None else check_instance("params", params, Params, "a fishlib Params or None")
    f_max = check_real("f_max", f_max, 0.0, 1.0)
    n0, t = float(scenario.n_fish), float(scenario.n_days)
    a = psi_max(p) * float(f_max)
    c = 1.0 if p.growth == "printed" else n0 ** (1.0 - p.m)
    xi0 = scenario.w0 * n0
    with np.errstate(over="ignore"):
        if p.m < 1.0:
            bound = (xi0 ** (1.0 - p.m) + (1.0 - p.m) * c * a * t) ** (1.0 / (1.0 - p.m))
        elif p.m == 1.0:
            bound = xi0 * np.exp(c * a * t)
        else:  # finite-time blow-up: bounded only before it
            base = xi0 ** (1.0 - p.m) - (p.m - 1.0) * c * a * t
            bound = base ** (1.0 / (1.0 - p.m)) if base > 0 else np.inf
    bound = float(bound) * (1.0 + BOUND_MARGIN)
    return bound if np.isfinite(bound) else float(np.finfo(np.float64).max)


def observation_space(scenario: Scenario, params: Params, levels: np.ndarray) -> spaces.Box:
    """The Box of ``[mean weight g, fish alive, day (1-based), reference weight g]``.

    Parameters
    ----------
    scenario : Scenario
        The season.
    params : Params
        The plant's parameters (for the weight bound).
    levels : array_like
        The feeding levels (the largest bounds the growth).

    Examples
    --------
    >>> from fishlib import case
    >>> sc = case(1)
    >>> box = observation_space(sc, sc.params, np.asarray(DEFAULT_LEVELS))
    >>> box.low.tolist(), box.high.round(1).tolist()
    ([0.0, 0.0, 1.0, 0.0], [29505.0, 10.0, 337.0, 433.3])
    """
    check_instance("scenario", scenario, Scenario, "a fishlib Scenario")
    check_instance("params", params, Params, "a fishlib Params")
    levels = check_levels(levels)
    w_hi = max(weight_bound(scenario, params, float(levels.max())), float(scenario.w0))
    high = np.array([w_hi, scenario.n_fish, scenario.n_days + 1, float(scenario.reference.max())])
    return spaces.Box(low=np.array([0.0, 0.0, 1.0, 0.0]), high=high, dtype=np.float64)


def _params(params) -> Params | None:
    if params is None or isinstance(params, Params):
        return params
    if isinstance(params, dict):  # JSON-serialisable form: overrides of Params.for_cases()
        return Params.for_cases(**params)
    raise ValueError(f"params must be a Params, a dict of Params fields or None, got {type(params).__name__}")


def _scenario(scenario, case, n_fish, case_options=None) -> Scenario:
    if scenario is None:
        if case_options is not None:
            check_instance("case_options", case_options, dict, "a dict of fishlib.case options or None")
        case = check_int("case", case, 1, 3)
        return make_case(case, n_fish=n_fish, **(case_options or {}))
    return check_instance("scenario", scenario, Scenario, "a fishlib Scenario or None")


def _check_render_mode(render_mode, modes):
    return check_choice("render_mode", render_mode, (None, *modes))


class FishFeedingEnv(gym.Env):
    """One season of fish feeding as a Gymnasium environment.

    **Description.** Each step is one day of a fishlib scenario (by default the paper's
    Case ``case`` with ``n_fish`` fish): the action sets the day's feeding, the plant grows
    the fish over the day with the day's water and removes the fish that die.

    **Action space.** ``Discrete(len(feed_levels))``: the index of the day's feeding level
    ``f`` (relative ration). A bool is refused (ValueError), though Python counts it an int.

    **Observation space.** ``Box`` (float64) of ``[mean weight g, fish alive, day
    (1-based), reference weight g]`` of the morning; the weight's upper bound comes from the
    model (:func:`weight_bound`), the reference's from the scenario. After the last day the
    observation is the morning after the season, with the last day's reference.

    **Rewards.** ``-[((w' - w_ref')/w_ref')**2 + lam f**2]`` for the next morning's weight
    and reference (see the module docstring).

    **Starting state.** ``n_fish`` fish of ``w0`` g on day 1. The plant is deterministic:
    the seed of ``reset`` only seeds ``self.np_random``.

    **Episode end.** ``terminated`` when the season ends (the day is part of the
    observation, so the end is a true terminal state) or all fish are dead (by the deaths
    rule, or starved: mean weight 1 ng or less, e.g. under UIA = 1.4 all season); never truncated.
    ``info`` holds the day's ``f``, ``food_g`` (ration of one average fish, R f w, with
    ``params.R``) and ``deaths``.

    **Arguments.** ``case`` (1-3), ``n_fish``, ``case_options`` (a dict for
    :func:`fishlib.case`: ``spike_day``, ``spike_height``, ``level``), ``feed_levels``,
    ``lam``, ``params`` (a :class:`Params` or a dict of overrides of
    ``Params.for_cases()``; the plant's parameters, by default the scenario's), and
    ``render_mode`` (None or ``"rgb_array"``: ``render()`` returns the season so far as an
    RGB array). ``scenario=`` takes a ready :class:`Scenario` instead of ``case``.

    **Serialisation.** With ``case``, ``n_fish``, ``case_options``, lists of levels and
    ``params`` as a dict, the kwargs are JSON, so ``env.spec.to_json()`` works. A
    ``Scenario`` or ``Params`` object is not JSON: ``spec.to_json()`` then raises a TypeError.

    Parameters
    ----------
    scenario : Scenario, optional
        The season; None: the paper's Case ``case`` with ``n_fish`` fish.
    case : int
        The paper's case, 1-3 (used when ``scenario`` is None).
    n_fish : int
        Fish stocked in that case (>= 1).
    feed_levels : sequence of float
        The actions' feeding levels, strictly increasing in [0.1, 1] (default ten: 0.1, ..., 1).
    lam : float
        Feed penalty of the reward (default :data:`DEFAULT_LAM`, MPC1's 0.002; >= 0).
    params : Params or dict, optional
        The plant's parameters, or a dict of overrides of ``Params.for_cases()``; None: the
        scenario's.
    case_options : dict, optional
        Options of :func:`fishlib.case` (``spike_day``, ``spike_height``, ``level``).
    render_mode : str, optional
        None or ``"rgb_array"`` (the season so far as an RGB array).

    Examples
    --------
    >>> import gymnasium as gym
    >>> env = gym.make(ENV_ID, case=1)
    >>> obs, info = env.reset(seed=0)
    >>> obs.round(3).tolist(), env.action_space
    ([6.24, 10.0, 1.0, 6.245], Discrete(10))
    >>> obs, r, terminated, truncated, info = env.step(env.action_space.n - 1)  # full ration
    >>> round(float(r), 6), terminated, sorted(info)
    (-0.003965, False, ['deaths', 'f', 'food_g'])
    """

    metadata = {"render_modes": list(RENDER_MODES), "render_fps": 30}

    def __init__(self, scenario: Scenario | None = None, case: int = 1, n_fish: int = 10, feed_levels=DEFAULT_LEVELS,
                 lam: float = DEFAULT_LAM, params: Params | dict | None = None, case_options: dict | None = None,
                 render_mode: str | None = None):
        super().__init__()
        self.render_mode = _check_render_mode(render_mode, RENDER_MODES)
        self.scenario = _scenario(scenario, case, n_fish, case_options)
        params = _params(params)
        self.params = self.scenario.params if params is None else params
        self.levels = check_levels(feed_levels)
        self.lam = check_lam(lam)
        self.action_space = spaces.Discrete(self.levels.size)
        self.observation_space = observation_space(self.scenario, self.params, self.levels)
        self._i = 0
        self._xi = 0.0
        self._alive = 0
        self._weights: list[float] = []
        self._carry = 0.0

    def _obs(self) -> np.ndarray:
        s = self.scenario
        w = self._xi / self._alive if self._alive > 0 else 0.0
        ref = s.reference[min(self._i, s.n_days - 1)]
        return np.array([w, float(self._alive), float(self._i + 1), ref], dtype=np.float64)

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """The morning of day 1; returns ``(obs, {})`` (Gymnasium's ``Env.reset``).

        Parameters
        ----------
        seed : int, optional
            Seeds ``np_random`` (the plant itself is deterministic).
        options : dict, optional
            Gymnasium's reset options (unused).
        """
        super().reset(seed=seed)
        self._i = 0
        self._alive = int(self.scenario.n_fish)
        self._xi = self.scenario.w0 * self._alive
        self._weights = [float(self.scenario.w0)]
        self._carry = 0.0  # fractional deaths carried from day to day (deaths_rule="accumulate")
        return self._obs(), {}

    def step(self, action):
        """One day: ``(obs, reward, terminated, truncated, info)`` (Gymnasium's ``Env.step``; see the class).

        Parameters
        ----------
        action : int
            The index of the day's feeding level, in [0, len(feed_levels) - 1] (not a bool).
        """
        if isinstance(action, (bool, np.bool_)) or not self.action_space.contains(action):
            raise ValueError(f"action must be an integer in [0, {self.levels.size - 1}], got {action!r}")
        s, i = self.scenario, self._i
        if i >= s.n_days or self._alive == 0:
            raise RuntimeError("step() called on a finished season; call reset()")
        f = float(self.levels[int(action)])
        w = self._xi / self._alive
        xi, alive, deaths, self._carry, w_next, r = season_day(
            self._xi, self._alive, f, water_factors(s.T[i], s.DO[i], s.UIA[i], self.params), self.params,
            self._carry, s.reference[min(i + 1, s.n_days - 1)], self.lam)
        self._xi, self._alive, self._i = float(xi), int(alive), i + 1
        self._weights.append(float(w_next))
        r = float(r)
        terminated = self._i >= s.n_days or self._alive == 0
        info = {"f": f, "food_g": self.params.R * f * w, "deaths": int(deaths)}
        return self._obs(), r, bool(terminated), False, info

    def render(self):
        """``"rgb_array"``: the season so far (weight against reference) as an (H, W, 3) uint8 array."""
        if self.render_mode is None:
            return None
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        s = self.scenario
        fig = Figure(figsize=(6, 3.5), dpi=80)
        canvas = FigureCanvasAgg(fig)
        ax = fig.add_subplot()
        ax.plot(s.days, s.reference, "k--", lw=1, label="reference")
        ax.plot(np.arange(1, len(self._weights) + 1), self._weights, lw=1.5, label="mean weight")
        ax.set(xlabel="day", ylabel="weight (g)", title=f"{s.name}, day {self._i + 1}")
        ax.legend(loc="upper left")
        fig.tight_layout()
        canvas.draw()
        return np.asarray(canvas.buffer_rgba())[..., :3].copy()


class FishFeedingBatch(VectorEnv):
    """``num_envs`` seasons of one scenario as numpy arrays: a Gymnasium ``VectorEnv``.

    Same arguments as :class:`FishFeedingEnv` (plus ``num_envs``; ``render_mode`` only
    None), same observation, action and reward per season. Two ways to step it:

    * ``step(actions)``, Gymnasium's vector API: returns ``(obs, rewards, terminations,
      truncations, infos)`` with next-step autoreset (the step after a season ends resets
      that season, ignores its action and returns reward 0), so the seasons drift apart
      in days and the water is indexed per season. ``infos`` holds the arrays ``f``,
      ``food_g`` and ``deaths`` with Gymnasium's ``_f``-style masks.
    * ``advance(actions)``, the Q-learning trainer's lock-step fast path: every season on
      the same day (``index``), scalar water, no autoreset; returns ``(reward, done)``. A
      season whose fish all died stays at zero (reward 0, ``done`` True). Valid from
      ``reset()`` until the season ends, not mixed with ``step``.

    The state is read from the arrays ``biomass``, ``alive`` and ``weight``.

    Parameters
    ----------
    scenario : Scenario, optional
        The season; None: the paper's Case ``case`` with ``n_fish`` fish.
    num_envs : int
        Seasons stepped together (>= 1).
    feed_levels : sequence of float
        The actions' feeding levels, strictly increasing in [0.1, 1] (default ten: 0.1, ..., 1).
    lam : float
        Feed penalty of the reward (default :data:`DEFAULT_LAM`, MPC1's 0.002; >= 0).
    params : Params or dict, optional
        The plant's parameters, or a dict of overrides of ``Params.for_cases()``; None: the
        scenario's.
    case : int
        The paper's case, 1-3 (used when ``scenario`` is None).
    n_fish : int
        Fish stocked in that case (>= 1).
    case_options : dict, optional
        Options of :func:`fishlib.case` (``spike_day``, ``spike_height``, ``level``).
    render_mode : None
        Only None: the batch does not render.

    Examples
    --------
    Three seasons of Case 1 in lock step: full ration, the lowest level, full ration.

    >>> batch = FishFeedingBatch(num_envs=3, case=1)
    >>> obs, info = batch.reset(seed=0)
    >>> obs.shape
    (3, 4)
    >>> reward, done = batch.advance(np.array([9, 0, 9]))
    >>> reward.round(6).tolist(), done.tolist(), batch.weight.round(3).tolist()
    ([-0.003965, -0.008804, -0.003965], [False, False, False], [6.613, 6.271, 6.613])
    """

    metadata = {"render_modes": [], "autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(self, scenario: Scenario | None = None, num_envs: int = 1, feed_levels=DEFAULT_LEVELS,
                 lam: float = DEFAULT_LAM, params: Params | dict | None = None, *, case: int = 1, n_fish: int = 10,
                 case_options: dict | None = None, render_mode: str | None = None):
        self.num_envs = check_int("num_envs", num_envs, 1)
        self.render_mode = _check_render_mode(render_mode, ())
        self.scenario = _scenario(scenario, case, n_fish, case_options)
        params = _params(params)
        self.params = self.scenario.params if params is None else params
        self.levels = check_levels(feed_levels)
        self.lam = check_lam(lam)
        s = self.scenario
        self.single_action_space = spaces.Discrete(self.levels.size)
        self.single_observation_space = observation_space(s, self.params, self.levels)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        # Plain float lists: indexing them gives Python floats, the cheapest scalars for step_day.
        self._T, self._DO, self._UIA = s.T.tolist(), s.DO.tolist(), s.UIA.tolist()
        self._ref = s.reference.tolist()
        self._ref_arr = np.append(s.reference, s.reference[-1])  # the morning after the season
        self.reset()

    @property
    def n_envs(self) -> int:
        return self.num_envs

    def _initial(self, mask) -> None:
        s = self.scenario
        self.day[mask] = 0
        self.alive[mask] = s.n_fish
        self.biomass[mask] = s.w0 * s.n_fish
        self.weight[mask] = s.w0
        self.carry[mask] = 0.0
        self._autoreset[mask] = False

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """Every season on the morning of day 1; returns ``(obs, {})``.

        Parameters
        ----------
        seed : int, optional
            Seeds ``np_random`` (the plant itself is deterministic).
        options : dict, optional
            Gymnasium's reset options (unused).
        """
        if seed is not None:
            self._np_random, self._np_random_seed = gym.utils.seeding.np_random(seed)
        n = self.num_envs
        self.day = np.zeros(n, dtype=np.int64)           # 0-based day of each season
        self.alive = np.zeros(n, dtype=np.int64)
        self.biomass = np.zeros(n)
        self.weight = np.zeros(n)
        self.carry = np.zeros(n)   # fractional deaths carried from day to day (deaths_rule="accumulate")
        self._autoreset = np.zeros(n, dtype=bool)
        self._initial(np.ones(n, dtype=bool))
        self.index = 0
        self._lockstep = True
        return self._obs(), {}

    def _obs(self) -> np.ndarray:
        ref = self._ref_arr[np.minimum(self.day, self.scenario.n_days - 1)]
        return np.stack([self.weight, self.alive.astype(float), self.day + 1.0, ref], axis=1)

    def _check_actions(self, actions) -> np.ndarray:
        a = np.asarray(actions)
        if a.shape != (self.num_envs,) or not np.issubdtype(a.dtype, np.integer) \
                or a.min() < 0 or a.max() >= self.levels.size:
            raise ValueError(f"actions must be {self.num_envs} integers in [0, {self.levels.size - 1}], "
                             f"got {actions!r}")
        return a

    @property
    def done(self) -> bool:
        return self.index >= self.scenario.n_days

    def advance(self, actions: np.ndarray):
        """One lock-step day of every season: returns ``(reward, done)`` arrays (see the class).

        ``actions`` is checked as :meth:`step` checks it: ``num_envs`` integers (not bools,
        not floats) in ``[0, len(feed_levels) - 1]``, one per season (no broadcasting, no
        negative index), else ValueError. The check is one vectorised pass, ~1 % of the
        day's step (3-5 us of 0.4-1 ms for 1-1024 seasons).

        Parameters
        ----------
        actions : ndarray of int
            One action index per season, in [0, len(feed_levels) - 1].
        """
        a = self._check_actions(actions)
        if not self._lockstep:
            raise RuntimeError("advance() needs every season on the same day: call reset(), not step(), first")
        i = self.index
        if i >= self.scenario.n_days:
            raise RuntimeError("advance() called after the season's last day; call reset()")
        f = self.levels[a]
        water = water_factors(self._T[i], self._DO[i], self._UIA[i], self.params)
        self.biomass, self.alive, _, self.carry, self.weight, r = season_day(
            self.biomass, self.alive, f, water, self.params, self.carry, self._ref[min(i + 1, len(self._ref) - 1)],
            self.lam)
        self.index = i + 1
        self.day[:] = self.index
        done = (self.alive == 0) | (self.index >= self.scenario.n_days)
        return r, done

    def step(self, actions):
        """Gymnasium's vector step with next-step autoreset (see the class).

        Parameters
        ----------
        actions : ndarray of int
            One action index per season, in [0, len(feed_levels) - 1].
        """
        a = self._check_actions(actions)
        self._lockstep = False
        s, n = self.scenario, self.num_envs
        restart = self._autoreset.copy()
        self._initial(restart)
        act = ~restart
        i = self.day
        f = self.levels[a]
        w = self.weight.copy()
        d = np.minimum(i, s.n_days - 1)
        # a season that ended last step restarts instead (its row of the day is discarded);
        # a season that acts had fish this morning (it would have ended otherwise)
        xi, alive, deaths, carry, weight, r = season_day(
            self.biomass, self.alive, f, water_factors(s.T[d], s.DO[d], s.UIA[d], self.params), self.params,
            self.carry, self._ref_arr[np.minimum(i + 1, s.n_days - 1)], self.lam)
        self.biomass = np.where(act, xi, self.biomass)
        self.alive = np.where(act, alive, self.alive)
        self.carry = np.where(act, carry, self.carry)
        self.weight = np.where(act, weight, self.weight)
        self.day = np.where(act, i + 1, i)
        r = np.where(act, r, 0.0)
        terminated = act & ((self.day >= s.n_days) | (self.alive == 0))
        self._autoreset = terminated.copy()
        infos = {"f": np.where(act, f, 0.0), "_f": act, "food_g": np.where(act, self.params.R * f * w, 0.0),
                 "_food_g": act, "deaths": np.where(act, deaths, 0).astype(np.int64), "_deaths": act}
        return self._obs(), r, terminated, np.zeros(n, dtype=bool), infos


def _register() -> None:
    if ENV_ID not in gym.envs.registry:
        gym.register(id=ENV_ID, entry_point="fishlib.rl:FishFeedingEnv",
                     vector_entry_point="fishlib.rl:FishFeedingBatch")


_register()
