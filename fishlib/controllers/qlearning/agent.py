"""The Q-learning controller: its settings, its table, its files, and how agents are trained.
"""
from __future__ import annotations

from pathlib import Path
from typing import NamedTuple

import numpy as np

from ...checks import (
    check_bool,
    check_choice,
    check_instance,
    check_int,
    check_real,
    check_seed,
)
from ...data import SEASON_DAYS
from ..base import Controller, Decision, Observation
from .grid import GRIDS, Grid
from .training import _train_lockstep


def _levels(name: str, levels) -> np.ndarray:
    # rl.check_levels, naming this argument (and refusing a string before numpy reads it)
    from ...rl import check_levels

    if isinstance(levels, (str, bytes)) or np.asarray(levels).dtype.kind not in "iuf":
        raise ValueError(f"{name} must be a strictly increasing sequence of numbers in [0.1, 1], got {levels!r}")
    try:
        return check_levels(levels)
    except ValueError as exc:
        raise ValueError(str(exc).replace("feed_levels", name)) from None


#: Default actions of the agent: bang-bang's two levels (the environment keeps its ten).
DEFAULT_FEED_LEVELS = (0.1, 1.0)


class QLearning(Controller):
    """Tabular Q-learning feeding controller; ``train`` it, then ``simulate`` it.

    Parameters (defaults in brackets): ``feed_levels`` the actions [0.1, 1.0]; ``grid``
    "uniform" | "variable" ["variable"], ``n_error`` error cells [30] over ``+-error_range``
    [0.8], ``power`` of the variable grid [2], ``n_time`` season blocks [1, none];
    ``alpha`` learning rate, decaying linearly to ``alpha_end`` over the episodes [0.5 ->
    0.005]; ``gamma`` discount per day [0.9]; ``lam`` feed penalty of the reward [0.002,
    MPC1's]; ``eps_start``/``eps_end``/``explore_fraction`` the epsilon schedule [1, 0.02,
    0.7]; ``n_envs`` seasons per lock-step round [128]; ``shaping`` [False] adds the
    potential-based term gamma Phi(e') - Phi(e), Phi(e) = -e**2/(1-gamma), to the reward the
    table learns from (not to the returns we report). Shaping with a potential of the state
    leaves the optimal policy of an MDP unchanged (Ng, Harada & Russell 1999), but our cells
    alias many states, and there it is not neutral: with ten levels and twelve time blocks
    it helped (greedy RMSE about 20 % instead of 23-27 % in Cases 1-3), with the default two
    levels and no time blocks it costs a little (16.37/16.36/17.33 % instead of
    16.35/16.33/17.33 %).

    After ``train``: ``Q`` (n_states x n_actions), ``history`` (one row per round: episodes
    so far, epsilon, mean return and RMSE % of the exploring seasons, return and RMSE % of
    the greedy season, policy error = states whose greedy action changed in the round, the
    paper's Fig. 6 g-i), ``train_time_s`` and ``env_steps``.

    Parameters
    ----------
    feed_levels : sequence of float, optional
        The actions, strictly increasing in [0.1, 1]; None: (0.1, 1), bang-bang's.
    grid : str
        ``"variable"`` (default) or ``"uniform"`` spacing of the error cells.
    n_error : int
        Error cells (>= 2; default 30).
    error_range : float
        The cells cover e in [-error_range, error_range] (default 0.8).
    power : float
        Power of the variable grid, in [1, 10] (default 2).
    n_time : int
        Time blocks of the season (default 1: none).
    alpha, alpha_end : float
        Learning rate, decaying linearly from alpha (0, 1] to alpha_end [0, alpha] over the
        episodes (0.5 -> 0.005).
    gamma : float
        Discount per day, in [0, 1) (default 0.9).
    lam : float, optional
        Feed penalty of the reward; None: MPC1's 0.002.
    eps_start, eps_end : float
        The exploration rate's start and end, 0 <= eps_end <= eps_start <= 1 (1 and 0.02).
    explore_fraction : float
        Fraction of the episodes over which epsilon decays, in (0, 1] (0.7).
    n_envs : int
        Seasons per lock-step round (>= 1; default 128).
    shaping : bool
        Add the potential-based shaping term to the learnt reward (default False).

    Examples
    --------
    >>> import fishlib as fl
    >>> sc = fl.case(1)
    >>> month = sc.first_days(30)
    >>> q = QLearning(n_envs=8).train(month, episodes=16, seed=0, progress=False)
    >>> q.Q.shape  # 30 error cells x 3 population cells, 2 feeding levels
    (90, 2)
    >>> fl.simulate(month, q).summary["n_fish"]
    10
    """

    name = "Q-learning"

    def __init__(self, feed_levels=None, grid: str = "variable", n_error: int = 30, error_range: float = 0.8,
                 power: float = 2.0, n_time: int = 1, alpha: float = 0.5, alpha_end: float = 0.005, gamma: float = 0.9,
                 lam: float | None = None,
                 eps_start: float = 1.0, eps_end: float = 0.02, explore_fraction: float = 0.7, n_envs: int = 128,
                 shaping: bool = False):
        from ...rl import DEFAULT_LAM, check_lam

        self.levels = _levels("feed_levels", DEFAULT_FEED_LEVELS if feed_levels is None else feed_levels)
        check_choice("grid", grid, GRIDS)
        self.lam = check_lam(DEFAULT_LAM if lam is None else lam)
        # Validate the grid now (bad arguments fail at construction); n_days is set by train,
        # which checks n_time against the scenario's season again.
        n_time = check_int("n_time", n_time, 1, SEASON_DAYS)
        self.grid_config = dict(n_error=check_int("n_error", n_error, 2), error_range=error_range, kind=grid,
                                power=power, n_time=n_time)
        g = Grid(**self.grid_config, n_days=SEASON_DAYS)
        self.grid_config.update(error_range=g.error_range, power=g.power)
        self.alpha = check_real("alpha", alpha, 0.0, 1.0, lo_open=True)
        self.alpha_end = check_real("alpha_end", alpha_end, 0.0, self.alpha)
        self.gamma = check_real("gamma", gamma, 0.0, 1.0, hi_open=True)
        self.eps_start = check_real("eps_start", eps_start, 0.0, 1.0)
        self.eps_end = check_real("eps_end", eps_end, 0.0, 1.0)
        if self.eps_end > self.eps_start:
            raise ValueError(f"eps_end must be in [0, eps_start={eps_start}], got {eps_end!r}")
        self.explore_fraction = check_real("explore_fraction", explore_fraction, 0.0, 1.0, lo_open=True)
        self.n_envs = check_int("n_envs", n_envs, 1)
        self.shaping = check_bool("shaping", shaping)
        self._phi_scale = 1.0 / (1.0 - self.gamma)
        self.Q = None
        self.grid = None
        self.history = None
        self.name = "Q-learning" if grid == "variable" else f"Q-learning ({grid} grid)"

    # -- training -----------------------------------------------------------------------
    def epsilon(self, episode: int, episodes: int) -> float:
        """epsilon of a round starting at ``episode`` (0-based, in [0, episodes]) of ``episodes`` (>= 1).

        Parameters
        ----------
        episode : int
            The round's first episode, 0-based, in [0, episodes].
        episodes : int
            Episodes of the training (>= 1).

        Examples
        --------
        >>> q = QLearning()  # 1 -> 0.02 over the first 70 % of the episodes
        >>> q.epsilon(0, 100), round(q.epsilon(35, 100), 2), q.epsilon(90, 100)
        (1.0, 0.51, 0.02)
        """
        episodes = check_int("episodes", episodes, 1)
        episode = check_int("episode", episode, 0, episodes)
        return self._epsilon(episode, episodes)

    def _epsilon(self, episode, episodes) -> float:   # the trainer's: unchecked
        frac = episode / (self.explore_fraction * episodes)
        return max(self.eps_end, self.eps_start + (self.eps_end - self.eps_start) * frac)

    def train(self, scenario, episodes: int = 4096, seed: int = 0, progress: bool = True, params=None,
              plant_sampler=None) -> "QLearning":
        """Learn a Q-table on ``scenario`` from ``episodes`` seasons; returns ``self``.

        Episodes run in rounds of ``n_envs`` seasons in lock-step (the last round may be
        smaller). Everything random comes from ``np.random.default_rng(seed)``: the same
        seed gives the same table, bit for bit. :func:`train_together` trains several agents
        in one lock-step, each to the table it learns here.

        ``plant_sampler`` (domain randomisation, issue 9): a callable ``(rng, n) -> n Params``;
        every episode then runs on its own plant, drawn with a generator of its own
        (``default_rng([seed, 1])``, so the exploration draws are those of the plain training).
        None (default) trains on ``params`` (or the scenario's) as before.

        ``scenario`` may be a list of scenarios of one season length and one plant (issue 20:
        train on the scenarios it is tested on): season ``j`` of every round then runs on
        ``scenario[j % len(scenario)]``, so each round mixes them in equal shares (the
        greedy season 0 of each round, the learning curve of ``history``, is on the first).
        A list of one is the plain training, bit for bit. :func:`generalisation` says how much
        of a test season falls in states the training never reached.

        Parameters
        ----------
        scenario : Scenario or list of Scenario
            The season(s) to train on: one, or several of one length and one plant (see above).
        episodes : int
            Seasons to train on (>= 1; the book's 4096).
        seed : int
            Seeds every random draw of the training.
        progress : bool
            Show a progress bar.
        params : Params, optional
            The plant the agent learns on; None: the scenario's.
        plant_sampler : callable, optional
            ``(rng, n) -> n Params``: a plant per episode (domain randomisation); None:
            ``params``.

        Examples
        --------
        >>> import fishlib as fl
        >>> both = [fl.case(1).first_days(30), fl.case(3).first_days(30)]
        >>> QLearning(n_envs=8).train(both, episodes=16, progress=False).trained_on
        'Case 1 + Case 3'
        """
        train_together([Job(self, scenario, episodes, seed, params, plant_sampler)], progress=progress,
                       desc=f"Q-learning {getattr(scenario, 'name', '')}")
        return self

    # -- the controller contract ----------------------------------------------------------
    def _require_trained(self) -> None:
        if self.Q is None:
            raise ValueError("QLearning is not trained: call train(scenario, ...) or QLearning.load(path) first")

    def setup(self, scenario, params) -> None:
        self._require_trained()
        super().setup(scenario, params)
        self._n_fish = float(scenario.n_fish)

    def state(self, obs: Observation) -> int:
        """The state index of the morning ``obs`` (an Observation of the season set up by ``setup``).

        Parameters
        ----------
        obs : Observation
            A morning of the season set up by ``setup``.

        Examples
        --------
        >>> import fishlib as fl
        >>> month = fl.case(1).first_days(30)
        >>> q = QLearning(n_envs=2).train(month, episodes=2, progress=False)
        >>> q.setup(month, month.params)
        >>> q.state(fl.controllers.Observation(day=1, index=0, weight_g=6.24, biomass_g=62.4, alive=10, T=29.7,
        ...                                    DO=5.0, UIA=0.04, reference_g=6.24))  # e = 0, all alive
        47
        """
        check_instance("obs", obs, Observation, "a fishlib Observation")
        if getattr(self, "_n_fish", None) is None:
            raise ValueError("QLearning.state needs a season: call setup(scenario, params) (simulate does) first")
        e = (obs.weight_g - obs.reference_g) / obs.reference_g
        return int(self.grid.index(e, obs.alive / self._n_fish, obs.index))

    def _state(self, obs: Observation) -> int:   # make_step's: simulate builds obs, unchecked
        e = (obs.weight_g - obs.reference_g) / obs.reference_g
        return int(self.grid._index(e, obs.alive / self._n_fish, obs.index))

    def make_step(self, obs: Observation) -> Decision:
        return Decision(f=float(self.levels[int(self.Q[self._state(obs)].argmax())]))

    # -- reading the table ----------------------------------------------------------------
    def greedy_policy(self) -> np.ndarray:
        """Greedy feeding level per state, shape (n_error, n_pop, n_time); NaN where unvisited."""
        self._require_trained()
        f = self.levels[self.Q.argmax(axis=1)]
        f = np.where((self.Q != 0).any(axis=1), f, np.nan)
        return f.reshape(self.grid.shape)

    #: Version of the file layout written by :meth:`save`.
    FILE_FORMAT = 2
    _FLOATS = ("lam", "alpha", "alpha_end", "gamma", "eps_start", "eps_end", "explore_fraction", "error_range",
               "power", "train_time_s")
    _INTS = ("n_envs", "n_error", "n_time", "n_days", "env_steps", "file_format")

    # what a trained agent holds: its file format stores all of it; the season a controller is
    # set up for (Controller.setup) is not the agent's, and simulate sets it again
    _STATE = frozenset(("levels", "lam", "grid_config", "alpha", "alpha_end", "gamma", "eps_start", "eps_end",
                        "explore_fraction", "n_envs", "shaping", "_phi_scale", "Q", "grid", "history", "name",
                        "train_time_s", "env_steps", "trained_on"))
    _SEASON = frozenset(("scenario", "params", "_n_fish"))

    def save(self, path, overwrite: bool = False) -> Path:
        """Write the Q-table, every hyperparameter and the training history to an ``.npz`` file.

        ``.npz`` is appended to a path without it; the written path is returned. The file
        is written to a temporary file beside it, fsynced and moved into place with
        ``os.replace`` (:func:`fishlib.cache.atomic_write`), so a failure or a kill mid-save
        leaves any previous file intact; temporary files that killed saves left in the folder
        are removed (:func:`fishlib.cache.remove_stale_tmp`). An existing file raises
        FileExistsError unless ``overwrite=True``.

        Parameters
        ----------
        path : str or Path
            Where to write (``.npz`` appended if missing).
        overwrite : bool
            Replace an existing file.
        """
        from ...cache import atomic_write, remove_stale_tmp

        self._require_trained()
        if not isinstance(overwrite, bool):
            raise ValueError(f"overwrite must be True or False, got {overwrite!r}")
        path = Path(path)
        if path.suffix != ".npz":
            path = path.with_name(path.name + ".npz")
        if path.exists() and not overwrite:
            raise FileExistsError(f"{path} exists; pass overwrite=True to replace it")
        arrays = self._arrays()
        remove_stale_tmp(path.parent)
        return atomic_write(path, lambda fh: np.savez_compressed(fh, **arrays))

    def _arrays(self) -> dict:
        """The arrays of the file format (:meth:`save`), by name."""
        cfg = self.grid.config()
        arrays = dict(file_format=self.FILE_FORMAT, Q=self.Q, levels=self.levels, pop_edges=cfg.pop("pop_edges"),
                      grid=np.array(str(cfg.pop("kind"))), shaping=np.array(self.shaping),
                      trained_on=np.array(str(self.trained_on)), env_steps=self.env_steps,
                      train_time_s=self.train_time_s, **cfg)
        for name in ("lam", "alpha", "alpha_end", "gamma", "eps_start", "eps_end", "explore_fraction", "n_envs"):
            arrays[name] = getattr(self, name)
        hist = self.history
        arrays["history_columns"] = np.array([str(c) for c in hist.columns])
        for c in hist.columns:
            arrays[f"history_{c}"] = hist[c].to_numpy()
        return {k: np.asarray(v) for k, v in arrays.items()}

    @classmethod
    def load(cls, path) -> "QLearning":
        """A trained controller from a file written by :meth:`save`.

        A missing file raises FileNotFoundError; any problem with the file's content (not
        an ``.npz`` archive, a corrupt archive, a missing key, a value of the wrong type or
        shape) raises ValueError naming the file and the problem. Temporary files that killed
        saves left in the folder are removed.

        Parameters
        ----------
        path : str or Path
            A file written by :meth:`save`.
        """
        from ...cache import remove_stale_tmp

        path = Path(path)
        remove_stale_tmp(path.parent)
        if not path.is_file():
            raise FileNotFoundError(f"no saved Q-learning agent at {path}")
        try:
            z = np.load(path, allow_pickle=False)
        except Exception as exc:  # numpy and zipfile raise several types for garbage
            raise ValueError(f"{path} is not a readable .npz archive of a saved agent: {exc}") from None
        if not isinstance(z, np.lib.npyio.NpzFile):
            raise ValueError(f"{path} is not an .npz archive (it holds one array); save agents with QLearning.save")
        try:
            with z:
                data = {k: z[k] for k in z.files}
        except Exception as exc:
            raise ValueError(f"{path} is not a readable .npz archive (corrupt member): {exc}") from None
        return cls._from_arrays(data, path)

    @classmethod
    def _from_arrays(cls, data: dict, path) -> "QLearning":
        """The agent of the file format's arrays (:meth:`load`); ``path`` names them in errors."""
        import pandas as pd

        def get(key):
            if key not in data:
                raise ValueError(f"{path}: missing key {key!r}; not a file written by QLearning.save "
                                 f"(format {cls.FILE_FORMAT})")
            return data[key]

        def scalar(key, kinds):
            arr = get(key)
            if arr.shape != () or arr.dtype.kind not in kinds:
                raise ValueError(f"{path}: {key} must be a single {'number' if 'f' in kinds else 'value'}, got {arr!r}")
            return arr[()]

        num = {k: float(scalar(k, "fiu")) for k in cls._FLOATS}
        num.update({k: int(scalar(k, "iu")) for k in cls._INTS})
        if num["file_format"] != cls.FILE_FORMAT:
            raise ValueError(f"{path}: file format {num['file_format']}, this fishlib reads {cls.FILE_FORMAT}")
        shaping = scalar("shaping", "b")
        grid, trained_on = str(scalar("grid", "U")), str(scalar("trained_on", "U"))
        levels, pop_edges, Q = get("levels"), get("pop_edges"), get("Q")
        for key, arr, ndim in (("levels", levels, 1), ("pop_edges", pop_edges, 1), ("Q", Q, 2)):
            if arr.ndim != ndim or arr.dtype.kind not in "fiu":
                raise ValueError(f"{path}: {key} must be a {ndim}-D array of numbers, got shape {arr.shape}, "
                                 f"dtype {arr.dtype}")
        try:
            ql = cls(feed_levels=levels, grid=grid, n_error=num["n_error"], error_range=num["error_range"],
                     power=num["power"], n_time=num["n_time"], alpha=num["alpha"], alpha_end=num["alpha_end"],
                     gamma=num["gamma"], lam=num["lam"], eps_start=num["eps_start"], eps_end=num["eps_end"],
                     explore_fraction=num["explore_fraction"], n_envs=num["n_envs"], shaping=bool(shaping))
            ql.grid = Grid(**ql.grid_config, n_days=num["n_days"], pop_edges=pop_edges)
        except ValueError as exc:
            raise ValueError(f"{path}: {exc}") from None
        if Q.shape != (ql.grid.n_states, ql.levels.size):
            raise ValueError(f"{path}: Q-table shape {Q.shape} does not match its grid and levels "
                             f"({ql.grid.n_states}, {ql.levels.size})")
        if not np.isfinite(Q).all():
            raise ValueError(f"{path}: the Q-table holds NaN or inf")
        columns = get("history_columns")
        if columns.ndim != 1 or columns.dtype.kind != "U":
            raise ValueError(f"{path}: history_columns must be a 1-D array of names, got {columns!r}")
        hist = {str(c): get(f"history_{c}") for c in columns}
        if any(v.ndim != 1 for v in hist.values()) or len({v.size for v in hist.values()}) > 1:
            raise ValueError(f"{path}: the history columns must be 1-D arrays of one length")
        ql.Q = Q.astype(float, copy=True)
        ql.history = pd.DataFrame(hist)
        ql.train_time_s, ql.env_steps, ql.trained_on = num["train_time_s"], num["env_steps"], trained_on  # as training
        return ql

    def _cache_encode(self) -> dict:
        """The agent for :mod:`fishlib.cache`: the arrays of its file format (a trained agent only)."""
        if type(self) is not QLearning or self.Q is None:
            raise TypeError("only a trained QLearning (not a subclass) can be cached")
        extra = set(vars(self)) - self._STATE - self._SEASON
        if extra:
            raise TypeError(f"QLearning attributes {sorted(extra)} are not in its file format")
        return self._arrays()

    @classmethod
    def _cache_decode(cls, arrays) -> "QLearning":
        """The agent :meth:`_cache_encode` stored."""
        if type(arrays) is not dict or not all(isinstance(v, np.ndarray) for v in arrays.values()):
            raise ValueError("a cached QLearning is a dict of arrays")
        return cls._from_arrays(arrays, "a cached QLearning")

    def __repr__(self) -> str:
        g = self.grid_config
        return (f"QLearning(grid={g['kind']!r}, n_error={g['n_error']}, n_time={g['n_time']}, "
                f"alpha={self.alpha}, gamma={self.gamma}, lam={self.lam}, n_envs={self.n_envs})")


class Job(NamedTuple):
    """One training of :func:`train_together`: the arguments of :meth:`QLearning.train`.

    Parameters
    ----------
    agent : QLearning
        The agent to train (each job its own).
    scenario : Scenario or list of Scenario
        The season(s) to train on: one, or several of one length and one plant (see above).
    episodes : int
        Seasons to train on (>= 1; the book's 4096).
    seed : int
        Seeds every random draw of the training.
    params : Params, optional
        The plant the agent learns on; None: the scenario's.
    plant_sampler : callable, optional
        ``(rng, n) -> n Params``: a plant per episode (domain randomisation); None: ``params``.

    Examples
    --------
    >>> import fishlib as fl
    >>> job = Job(QLearning(), fl.case(1), episodes=16)
    >>> job.seed, job.params is None
    (0, True)
    """

    agent: "QLearning"
    scenario: object
    episodes: int = 4096
    seed: int = 0
    params: object = None
    plant_sampler: object = None


def train_together(jobs, progress: bool = True, desc: str = "Q-learning") -> list:
    """Train the agents of ``jobs`` in one lock-step; each learns the table it learns alone.

    A training is a loop over days whose every step is a handful of numpy calls on
    ``n_envs`` seasons, so its cost is the calls, not the arithmetic. Agents that share the
    plant's parameters and the season's length therefore step together: one call integrates
    the seasons of all of them, one :func:`td_update` updates all their tables (stacked, each
    in its own rows), and each agent keeps its own random generator, schedules, grid and
    feeding levels. The water's factors come from per-scenario tables computed with the same
    scalar calls as a lone training, so every agent's table, history and step count are
    those of ``job.agent.train(...)``, bit for bit (tests check it). A job with a
    ``plant_sampler`` trains on its own (its plants are drawn per round).

    ``train_time_s`` of each agent is the wall time of the lock-step it was trained in.
    Returns the agents, in the order of ``jobs``.

    Parameters
    ----------
    jobs : sequence of Job
        The trainings, each as :meth:`QLearning.train`'s arguments.
    progress : bool
        Show a progress bar.
    desc : str
        The progress bar's label.

    Examples
    --------
    >>> import fishlib as fl
    >>> month = fl.case(1).first_days(30)
    >>> jobs = [Job(QLearning(n_envs=8), month, 16), Job(QLearning(n_envs=8, gamma=0.5), month, 16)]
    >>> a, b = train_together(jobs, progress=False)
    >>> alone = QLearning(n_envs=8, gamma=0.5).train(month, episodes=16, progress=False)
    >>> bool((b.Q == alone.Q).all())
    True
    """
    from ...progress import tqdm
    from ...scenarios import Scenario

    if isinstance(jobs, (str, bytes, dict)) or not hasattr(jobs, "__iter__"):
        raise ValueError(f"jobs must be a sequence of Job (agent, scenario, episodes, ...), got {jobs!r:.80}")
    check_instance("desc", desc, str, "a string (the progress bar's label)")
    jobs = list(jobs)
    for k, j in enumerate(jobs):
        if not isinstance(j, tuple):
            raise ValueError(f"jobs[{k}] must be a Job (agent, scenario, episodes, ...), got {j!r:.80}")
        try:
            jobs[k] = Job(*j)
        except TypeError as exc:
            raise ValueError(f"jobs[{k}] must be a Job (agent, scenario, episodes, ...): {exc}") from None
    if len({id(j.agent) for j in jobs}) < len(jobs):
        raise ValueError("jobs must each have an agent of their own: one QLearning appears in two jobs")
    groups: dict = {}
    for k, j in enumerate(jobs):
        check_instance("agent", j.agent, QLearning, "a fishlib QLearning")
        scs = _scenario_list(j.scenario, Scenario)
        if j.plant_sampler is not None and not callable(j.plant_sampler):
            raise ValueError(f"plant_sampler must be None or a callable (rng, n) -> n Params, "
                             f"got {j.plant_sampler!r}")
        if j.plant_sampler is not None and len(scs) > 1:
            raise ValueError("plant_sampler trains on one scenario: give a Scenario, not a list of them")
        if j.params is None and any(sc.params != scs[0].params for sc in scs[1:]):
            raise ValueError("the scenarios of one training must share their params (the plant the agent "
                             "learns on), or give params= explicitly")
        p = scs[0].params if j.params is None else j.params
        jobs[k] = j._replace(scenario=scs, episodes=check_int("episodes", j.episodes, 1),
                             seed=check_seed("seed", j.seed), params=p)
        key = ("alone", k) if j.plant_sampler is not None else (scs[0].n_days, p)
        groups.setdefault(key, []).append(jobs[k])
    bar = tqdm(total=sum(j.episodes for j in jobs), desc=desc, unit="episode", disable=not progress)
    for group in groups.values():
        _train_lockstep(group, bar)
    bar.close()
    return [j.agent for j in jobs]


def _scenario_list(scenario, Scenario) -> list:
    """A job's scenarios: one Scenario, or a non-empty list or tuple of them of one season length."""
    if isinstance(scenario, Scenario):
        return [scenario]
    if not isinstance(scenario, (list, tuple)) or not scenario:
        raise ValueError(f"scenario must be a fishlib Scenario or a non-empty list of them, got {scenario!r:.80}")
    for i, sc in enumerate(scenario):
        check_instance(f"scenario[{i}]", sc, Scenario, "a fishlib Scenario")
    if len({sc.n_days for sc in scenario}) > 1:
        raise ValueError(f"the scenarios of one training must have one season length, got "
                         f"{sorted({sc.n_days for sc in scenario})} days")
    return list(scenario)
