"""Model-free feeding: tabular Q-learning (paper Sec. 3.4, after Chahid et al. 2022).

The agent learns from seasons of :mod:`fishlib.rl` only (it never reads the model's
equations) and, once trained, is a controller under the common contract, so
``fishlib.simulate`` runs it like any other.

Readings we chose where the paper is silent:

* **State.** The paper discretises "fish weight and population". We discretise the
  relative tracking error e = (w - w_ref)/w_ref instead of w itself: e is the mean weight
  measured against the day's reference, it is what the reward penalises, and one grid fits
  the whole season (a weight grid would need cells from 6 g to 1.5 kg, most of them unused
  on any given day). Added to it: the fraction of fish alive (3 bins; under the default
  floor deaths rule only the Case 3 spike kills fish) and, optionally, the time of the season
  (``n_time`` equal blocks; default 1, i.e. no time feature, see below).
* **Actions.** By default two levels, f in {0.1, 1} (bang-bang's). The value of one day's
  feeding is small: under a bang-bang continuation (:func:`bangbang_action_values`; gamma
  0.9, Case 1, days 40-110) Q(f=1) - Q(f=0.9) is about a tenth of Q(f=1) - Q(f=0.1); the
  Q-learning chapter prints both. With ten
  levels the table must resolve the small gaps, and the noise of the aggregated cells
  (many mornings of different e and water share one cell) drowns them: the greedy policy
  fed 0.1-0.9 on days the fish were 10-30 % below the reference (RMSE 19-22 % against
  bang-bang's 16-17 %). With two levels every action gets half the exploration and the
  gap is ten times larger.
* **Time blocks** (``n_time`` > 1) hurt in the measurements: a season crossing a block or
  error-cell boundary compares two cells whose values are averages over different days
  of the 56-day temperature cycle, and the greedy policy chose f = 0.1 at e = -0.28 on the
  last day of a block because the other cell *looked* better. The policy the reward asks
  for here (feed fully while below the reference) does not need the time, so the default
  drops it.
* **Grid.** ``grid="uniform"`` spaces the error cells evenly over ``[-error_range,
  error_range]``; ``grid="variable"`` uses as many cells, spaced as ``error_range *
  sign(u) |u|**power`` for u uniform in [-1, 1], so cells are finest near e = 0 where a
  tracking trajectory lives (the paper's remark on Kushner's variable-resolution grids).
  Errors outside the range fall into the end cells.
* **Batch semantics.** Training runs ``n_envs`` seasons in lock-step sharing one Q-table.
  On each day all TD targets are computed from the table as it was that morning; every
  visited (s, a) then moves by ``alpha`` times the *mean* TD error of the seasons that
  visited it (:func:`td_update`, summed with ``np.bincount``). This is order-free, hence
  deterministic, and for one season it is the textbook update
  Q <- Q + alpha [r + gamma max Q' - Q].
* **Exploration.** epsilon decays linearly from ``eps_start`` to ``eps_end`` over the first
  ``explore_fraction`` of the episodes. Season 0 of every round is greedy (epsilon = 0): it
  measures the current policy (the learning curves) and still updates the table.
* **Initial table** zero: every reward is negative, so untried actions look best and are
  tried (optimism in the face of uncertainty). With shaping on, rewards can be positive and
  this no longer holds, one more reason shaping is off by default.
"""
from __future__ import annotations

import time
from pathlib import Path
from typing import NamedTuple

import numpy as np

from ..checks import (
    check_bool,
    check_choice,
    check_increasing,
    check_instance,
    check_int,
    check_pair,
    check_real,
    check_seed,
)
from ..data import SEASON_DAYS
from .base import Controller, Decision, Observation


def _levels(name: str, levels) -> np.ndarray:
    # rl.check_levels, naming this argument (and refusing a string before numpy reads it)
    from ..rl import check_levels

    if isinstance(levels, (str, bytes)) or np.asarray(levels).dtype.kind not in "iuf":
        raise ValueError(f"{name} must be a strictly increasing sequence of numbers in [0.1, 1], got {levels!r}")
    try:
        return check_levels(levels)
    except ValueError as exc:
        raise ValueError(str(exc).replace("feed_levels", name)) from None

def _numbers(name: str, value, lo: float = -np.inf, hi: float = np.inf) -> None:
    """Refuse ``value`` unless it is a finite number or a non-empty numeric array of them in [lo, hi]."""
    arr = None if isinstance(value, (str, bytes)) else np.asarray(value)
    ok = arr is not None and arr.dtype.kind in "iuf" and arr.size > 0
    if not (ok and np.isfinite(arr).all() and (arr >= lo).all() and (arr <= hi).all()):
        raise ValueError(f"{name} must be a finite number in [{lo:g}, {hi:g}] (or a non-empty array of them), "
                         f"got {value!r:.80}")


GRIDS = ("uniform", "variable")
#: Default actions of the agent: bang-bang's two levels (the environment keeps its ten).
DEFAULT_FEED_LEVELS = (0.1, 1.0)
#: Fractions of fish alive that separate the population cells: < 0.5, [0.5, 0.95), >= 0.95.
POP_EDGES = (0.5, 0.95)


class Grid:
    """The discretisation: (error cell, population cell, time cell) -> one state index.

    ``error_edges`` are the interior edges of the error cells (``n_error - 1`` of them),
    ``time_edges`` those of the time blocks, in 0-based day indices of a ``n_days`` season.
    Empty ``pop_edges`` give one population cell (the alive fraction is not part of the state).

    Examples
    --------
    >>> g = Grid()
    >>> g.shape, g.n_states
    ((30, 3, 1), 90)
    >>> int(g.index(0.0, 1.0, 0))  # no error, every fish alive
    47
    """

    def __init__(self, n_error: int = 30, error_range: float = 0.8, kind: str = "variable", power: float = 2.0,
                 n_time: int = 1, n_days: int = 336, pop_edges=POP_EDGES):
        self.n_error = check_int("n_error", n_error, 2)
        self.error_range = check_real("error_range", error_range, 0.0, 10.0, lo_open=True)
        self.kind = check_choice("kind", kind, GRIDS)
        self.power = check_real("power", power, 1.0, 10.0)
        self.n_time = check_int("n_time", n_time, 1)
        self.n_days = check_int("n_days", n_days, 1)
        if self.n_time > self.n_days:
            raise ValueError(f"n_time must be in [1, n_days={self.n_days}], got {n_time!r}")
        if isinstance(pop_edges, (str, bytes)) or np.asarray(pop_edges).dtype.kind not in "iuf":
            raise ValueError(f"pop_edges must be a strictly increasing sequence of numbers in (0, 1], got {pop_edges!r}")
        self.pop_edges = pe = check_increasing("pop_edges", pop_edges, 0.0, 1.0, min_size=0, lo_open=True)
        u = np.linspace(-1.0, 1.0, self.n_error + 1)
        if kind == "variable":
            u = np.sign(u) * np.abs(u) ** self.power
        self.error_bounds = self.error_range * u        #: all n_error + 1 cell bounds
        self.error_edges = self.error_bounds[1:-1]
        self.time_edges = np.linspace(0, self.n_days, self.n_time + 1)[1:-1]
        self.n_pop = pe.size + 1
        self.shape = (self.n_error, self.n_pop, self.n_time)
        self.n_states = int(np.prod(self.shape))

    def index(self, error, alive_fraction, day_index):
        """Flat state index (numpy arrays or scalars): error, fraction alive, 0-based day.

        ``error`` is any finite relative error (beyond ``+-error_range`` it falls into the
        end cells), ``alive_fraction`` a fraction in [0, 1] and ``day_index`` an integer in
        [0, n_days - 1]; anything else raises ValueError naming the argument.

        Examples
        --------
        >>> g = Grid()
        >>> g.index(np.array([-0.01, 0.0, 0.01]), 1.0, 0).tolist()
        [41, 47, 50]
        """
        _numbers("error", error)
        _numbers("alive_fraction", alive_fraction, 0.0, 1.0)
        day = np.asarray(day_index)
        if day.dtype.kind not in "iu" or day.size == 0 or day.min() < 0 or day.max() >= self.n_days:
            raise ValueError(f"day_index must be an integer in [0, {self.n_days - 1}] (or an array of them), "
                             f"got {day_index!r:.80}")
        return self._index(error, alive_fraction, day_index)

    def _index(self, error, alive_fraction, day_index):   # the trainer's and the controller's: unchecked
        ie = np.searchsorted(self.error_edges, error, side="right")
        ip = np.searchsorted(self.pop_edges, alive_fraction, side="right")
        it = np.searchsorted(self.time_edges, day_index, side="right")
        return (ie * self.n_pop + ip) * self.n_time + it

    def config(self) -> dict:
        """The arguments that rebuild this grid, by name.

        Examples
        --------
        >>> Grid(n_error=4).config()["n_error"]
        4
        """
        return dict(n_error=self.n_error, error_range=self.error_range, kind=self.kind, power=self.power,
                    n_time=self.n_time, n_days=self.n_days, pop_edges=self.pop_edges)


def stack_params(plants, n: int):
    """``n`` Params as one namespace of arrays (one entry per season), for the numpy model.

    The model's numpy functions broadcast over parameter arrays as over states, so a batch of
    seasons can integrate a batch of plants. The readings (growth, mortality_term, deaths_rule)
    must agree.

    Examples
    --------
    >>> from fishlib import Params
    >>> batch = stack_params([Params(), Params(h=0.4)], 2)
    >>> batch.h.tolist(), batch.growth
    ([0.8, 0.4], 'printed')
    """
    from ..params import Params

    n = check_int("n", n, 1)
    if isinstance(plants, (str, bytes, dict)) or not hasattr(plants, "__iter__"):
        raise ValueError(f"plants must be a sequence of {n} fishlib Params (plant_sampler must return {n}), "
                         f"got {plants!r:.80}")
    plants = list(plants)
    if len(plants) != n or not all(isinstance(p, Params) for p in plants):
        raise ValueError(f"plants must be {n} fishlib Params (plant_sampler must return {n}), "
                         f"got {len(plants)} items")
    out = {}
    for name in plants[0].__dataclass_fields__:
        vals = [getattr(p, name) for p in plants]
        if isinstance(vals[0], str):  # the readings (growth, mortality_term, deaths_rule)
            if len(set(vals)) != 1:
                raise ValueError(f"plant_sampler's plants must share one {name} reading, got {sorted(set(vals))}")
            out[name] = vals[0]
        else:
            out[name] = np.asarray(vals, float)
    from types import SimpleNamespace

    return SimpleNamespace(**out)


def row_max(X: np.ndarray) -> np.ndarray:
    """``X.max(axis=1)``, column by column: numpy reduces a short last axis slowly.

    A kernel: the values of ``X`` are unchecked (only its shape and dtype), and a NaN
    propagates to its row's maximum as in ``X.max(axis=1)``.

    Examples
    --------
    >>> row_max(np.array([[1.0, 3.0], [2.0, -1.0]])).tolist()
    [3.0, 2.0]
    """
    if not (isinstance(X, np.ndarray) and X.ndim == 2 and X.shape[1] >= 1 and X.dtype.kind in "iuf"):
        raise ValueError(f"X must be a 2-D numeric array with at least one column, got {X!r}")
    return _row_max(X)


def _row_max(X):   # the trainer's inner loop: unchecked
    out = X[:, 0].copy()
    for c in range(1, X.shape[1]):
        np.maximum(out, X[:, c], out=out)
    return out


def td_update(Q: np.ndarray, s, a, r, s_next, done, alpha, gamma) -> None:
    """In place: Q[s,a] += alpha * (mean TD error of the batch entries at (s,a)).

    ``Q`` has shape (n_states, n_actions); ``s, a, r, s_next, done`` are equal-length arrays
    (one entry per season). TD error = r + gamma max_a' Q[s', a'] (0 if done) - Q[s, a], all
    read from ``Q`` before the update: one update towards the batch's mean target, so the
    result does not depend on the order of the seasons. With one entry per (s, a) it is
    Watkins' update exactly. ``alpha`` is a number or one per cell of ``Q`` (its shape),
    ``gamma`` a number or one per entry: :func:`train_together` stacks several agents' tables.

    Examples
    --------
    >>> Q = np.zeros((2, 2))
    >>> td_update(Q, np.array([0]), np.array([1]), np.array([-1.0]), np.array([1]), np.array([True]), 0.5, 0.9)
    >>> Q.tolist()
    [[0.0, -0.5], [0.0, 0.0]]

    Checked at entry (the trainer calls an unchecked twin): ``Q`` a 2-D float array whose
    values are finite or ``-inf`` (an action a stacked agent does not have), the indices
    integer arrays inside ``Q``, ``r`` finite, ``done`` booleans, ``alpha`` in [0, 1],
    ``gamma`` in [0, 1); anything else raises ValueError naming the argument, before ``Q``
    changes.
    """
    _check_td(Q, s, a, r, s_next, done, alpha, gamma)
    _td_update(Q, s, a, r, s_next, done, alpha, gamma)


def _check_td(Q, s, a, r, s_next, done, alpha, gamma) -> None:
    if not (isinstance(Q, np.ndarray) and Q.ndim == 2 and Q.shape[0] >= 1 and Q.shape[1] >= 1
            and Q.dtype.kind == "f" and Q.flags.writeable):
        raise ValueError(f"Q must be a writable 2-D float array (n_states, n_actions), got {Q!r:.80}")
    if np.isnan(Q).any() or np.isposinf(Q).any():
        raise ValueError("Q must hold finite values (or -inf for an action a state does not have), found NaN or +inf")
    n = None
    for name, idx, size in (("s", s, Q.shape[0]), ("a", a, Q.shape[1]), ("s_next", s_next, Q.shape[0])):
        ok = isinstance(idx, np.ndarray) and idx.ndim == 1 and idx.dtype.kind in "iu"
        if not ok or (idx.size and (idx.min() < 0 or idx.max() >= size)):
            raise ValueError(f"{name} must be a 1-D integer array of indices in [0, {size - 1}], got {idx!r:.80}")
        n = idx.size if n is None else n
        if idx.size != n:
            raise ValueError(f"{name} must have one entry per season like s ({n}), got {idx.size}")
    if not (isinstance(r, np.ndarray) and r.shape == (n,) and r.dtype.kind in "iuf" and np.isfinite(r).all()):
        raise ValueError(f"r must be a 1-D array of {n} finite rewards (one per season), got {r!r:.80}")
    if not (isinstance(done, np.ndarray) and done.shape == (n,) and done.dtype.kind == "b"):
        raise ValueError(f"done must be a 1-D boolean array of {n} entries (one per season), got {done!r:.80}")
    for name, value, shape, hi_open in (("alpha", alpha, Q.shape, False), ("gamma", gamma, (n,), True)):
        if np.ndim(value) == 0:
            check_real(name, value, 0.0, 1.0, hi_open=hi_open)
            continue
        arr = np.asarray(value)
        inside = arr.dtype.kind in "iuf" and np.isfinite(arr).all() and (arr >= 0).all()
        inside = inside and ((arr < 1).all() if hi_open else (arr <= 1).all())
        if arr.shape != shape or not inside:
            raise ValueError(f"{name} must be a number in [0, 1{')' if hi_open else ']'} or an array of them of shape "
                             f"{shape}, got {value!r:.80}")


def _td_update(Q, s, a, r, s_next, done, alpha, gamma) -> None:   # the trainer's: unchecked
    n_a = Q.shape[1]
    future = np.where(done, 0.0, _row_max(Q[s_next]))
    td = r + gamma * future - Q[s, a]
    flat = s * n_a + a
    if Q.size <= 8 * flat.size:
        sums = np.bincount(flat, weights=td, minlength=Q.size)
        counts = np.bincount(flat, minlength=Q.size)
        hit = np.flatnonzero(counts)
        sums, counts = sums[hit], counts[hit]
    else:  # a large (stacked) table: bin the visited cells only, the same sums in the same order
        hit, inverse = np.unique(flat, return_inverse=True)
        sums, counts = np.bincount(inverse, weights=td), np.bincount(inverse)
    step = alpha if np.ndim(alpha) == 0 else np.asarray(alpha).reshape(-1)[hit]
    Q.reshape(-1)[hit] += step * (sums / counts)



def q_table_frame(agent, pop: int = -1, time: int = 0, errors=None):
    """The trained Q-table as a DataFrame, one row per error cell of one population/time cell.

    Parameters
    ----------
    agent : QLearning
        A trained agent.
    pop, time : int
        Population cell (``-1``: all fish alive) and time block of the rows shown.
    errors : (float, float), optional
        Keep only the error cells that overlap this interval of e.

    Returns
    -------
    pandas.DataFrame
        Columns ``e from``, ``e to`` (cell bounds), one ``Q(f=level)`` column per action and
        ``greedy f`` (NaN in a cell never visited, whose values are still the initial zeros).

    Examples
    --------
    >>> import fishlib as fl
    >>> sc = fl.case(1)
    >>> month = sc.first_days(30)
    >>> agent = QLearning(n_envs=8).train(month, episodes=16, seed=0, progress=False)
    >>> table = q_table_frame(agent)
    >>> table.shape, list(table.columns)  # 30 error cells, two feeding levels
    ((30, 5), ['e from', 'e to', 'Q(f=0.1)', 'Q(f=1)', 'greedy f'])
    >>> table.loc[2].round(3).tolist()
    [-0.601, -0.512, -0.514, -0.648, 0.1]
    """
    import pandas as pd

    check_instance("agent", agent, QLearning, "a trained fishlib QLearning")
    agent._require_trained()
    g = agent.grid
    n_pop, n_time = g.n_pop, g.n_time
    pop = check_int("pop", pop, -n_pop, n_pop - 1) % n_pop
    time = check_int("time", time, 0, n_time - 1)
    if errors is not None:
        errors = check_pair("errors", errors)
    rows = (np.arange(g.n_error) * n_pop + pop) * n_time + time
    b = g.error_bounds
    df = pd.DataFrame({"e from": b[:-1], "e to": b[1:]})
    for k, level in enumerate(agent.levels):
        df[f"Q(f={level:g})"] = agent.Q[rows, k]
    df["greedy f"] = agent.greedy_policy()[:, pop, time]
    if errors is not None:
        lo, hi = errors
        df = df[(df["e to"] > lo) & (df["e from"] < hi)]
    return df


def season_states(agent, result) -> np.ndarray:
    """The table state of each morning of ``result`` (a season of ``agent``) with fish alive.

    Rebuilt from the trajectory as the agent computed it: the weight it saw
    (``observed_g``), the fraction of fish alive and the day.

    Examples
    --------
    >>> import fishlib as fl
    >>> month = fl.case(1).first_days(30)
    >>> agent = QLearning(n_envs=8).train(month, episodes=16, seed=0, progress=False)
    >>> season_states(agent, fl.simulate(month, agent))[:3].tolist()
    [44, 35, 32]
    """
    from ..simulate import Result

    check_instance("agent", agent, QLearning, "a trained fishlib QLearning")
    check_instance("result", result, Result, "a fishlib Result (a season of the agent)")
    agent._require_trained()
    t, sc = result.trajectory, result.scenario
    if sc.n_days > agent.grid.n_days:
        raise ValueError(f"result's season ({sc.n_days} days) is longer than the agent's grid ({agent.grid.n_days})")
    live = t["alive"].to_numpy() > 0
    ref = sc.reference[live]
    e = (t["observed_g"].to_numpy()[live] - ref) / ref
    return np.asarray(agent.grid.index(e, t["alive"].to_numpy()[live] / float(sc.n_fish),
                                       np.flatnonzero(live)), dtype=np.int64)


def generalisation(agent, scenario, result=None, **simulate_kwargs) -> dict:
    """How much of a test season of ``agent`` on ``scenario`` falls in states its training never reached.

    A state (a row of the Q-table) counts as *unvisited* if training never updated it: its
    values are still the initial zeros. Every visit in training updates the row of the
    state, and a row once updated is not zero (rewards are negative, so the first update is
    strictly negative; with ``shaping`` an exact zero is possible in principle, never in
    practice), so "never updated" is "never visited". In such a state the greedy action is
    the first feeding level (``argmax`` of equal zeros): the agent has no opinion there.
    A state is *partly tried* if some of its actions were never tried (a zero beside a
    negative value): the greedy choice is then the untried action, by optimism.

    ``result`` is a season already run (else ``fishlib.simulate(scenario, agent,
    **simulate_kwargs)``). Returns a dict: ``trained_on``, ``tested_on``, ``n_states``,
    ``trained_states`` (rows updated), ``test_days`` (mornings with fish), ``test_states``
    (distinct states visited), ``unvisited_states`` (distinct test states never updated),
    ``unvisited_days`` and ``unvisited_fraction`` (test days spent in them), ``partly_tried_days``
    (days in partly tried states), ``first_unvisited_day`` (1-based, None if none),
    ``rmse_pct`` and ``food_g`` of the season.

    Examples
    --------
    >>> import fishlib as fl
    >>> month = fl.case(1).first_days(30)
    >>> agent = QLearning(n_envs=8).train(month, episodes=16, seed=0, progress=False)
    >>> g = generalisation(agent, month)
    >>> g["unvisited_states"], g["unvisited_fraction"]  # the training scenario: seen
    (0, 0.0)
    """
    from ..scenarios import Scenario
    from ..simulate import simulate

    check_instance("agent", agent, QLearning, "a trained fishlib QLearning")
    check_instance("scenario", scenario, Scenario, "a fishlib Scenario")
    agent._require_trained()
    if result is None:
        result = simulate(scenario, agent, **simulate_kwargs)
    elif simulate_kwargs:
        raise ValueError(f"give result or simulate's keywords, not both (got {sorted(simulate_kwargs)})")
    elif result.scenario is not scenario:
        raise ValueError("result must be a season of scenario (result.scenario is another one)")
    states = season_states(agent, result)
    touched = (agent.Q != 0).any(axis=1)
    untried = (agent.Q == 0).any(axis=1) & touched
    blind = ~touched[states]
    days = np.flatnonzero(result.trajectory["alive"].to_numpy() > 0) + 1
    return dict(trained_on=agent.trained_on, tested_on=scenario.name, n_states=int(agent.Q.shape[0]),
                trained_states=int(touched.sum()), test_days=int(states.size),
                test_states=int(np.unique(states).size), unvisited_states=int(np.unique(states[blind]).size),
                unvisited_days=int(blind.sum()), unvisited_fraction=float(blind.mean()) if states.size else 0.0,
                partly_tried_days=int(untried[states].sum()),
                first_unvisited_day=int(days[blind][0]) if blind.any() else None,
                rmse_pct=float(result.summary["rmse_pct"]), food_g=float(result.summary["food_g"]))


def td_example(agent, result, day: int, alpha: float | None = None) -> dict:
    """One Q-learning update by hand on a real transition of ``result`` (a season of ``agent``).

    The transition is the morning of ``day`` (1-based) to the next one. Everything is read
    from the trained table: state s and next state s', the action a the greedy policy took,
    the paper's reward r (no shaping), Q(s, a) and max Q(s', .). Returns those, the TD error
    delta = r + gamma max Q(s', .) - Q(s, a) and the updated value Q(s, a) + alpha delta
    (``alpha`` defaults to the agent's initial learning rate). The table is not changed.

    Examples
    --------
    >>> import fishlib as fl
    >>> sc = fl.case(1)
    >>> month = sc.first_days(30)
    >>> agent = QLearning(n_envs=8).train(month, episodes=16, seed=0, progress=False)
    >>> step = td_example(agent, fl.simulate(month, agent), day=5)
    >>> step["f"], round(step["reward"], 4), round(step["td_error"], 4)
    (1.0, -0.052, -0.0353)
    >>> step["q_new"] == step["q"] + step["alpha"] * step["td_error"]
    True
    """
    from ..rl import reward
    from ..simulate import Result

    check_instance("agent", agent, QLearning, "a trained fishlib QLearning")
    check_instance("result", result, Result, "a fishlib Result (a season of the agent)")
    agent._require_trained()
    t, sc = result.trajectory, result.scenario
    n_days = len(t)
    day = check_int("day", day, 1, n_days - 1)
    alpha = agent.alpha if alpha is None else check_real("alpha", alpha, 0.0, 1.0, lo_open=True)
    i = day - 1
    w, w1 = t.weight_g.iloc[i], t.weight_g.iloc[i + 1]
    ref, ref1 = sc.reference[i], sc.reference[i + 1]
    n = float(sc.n_fish)
    e, e1 = (w - ref) / ref, (w1 - ref1) / ref1
    s = int(agent.grid.index(e, t.alive.iloc[i] / n, i))
    s1 = int(agent.grid.index(e1, t.alive.iloc[i + 1] / n, i + 1))
    f = float(t.f.iloc[i])
    a = int(np.flatnonzero(np.isclose(agent.levels, f))[0])
    r = float(reward(w1, ref1, f, agent.lam))
    q, q_next = float(agent.Q[s, a]), float(agent.Q[s1].max())
    delta = r + agent.gamma * q_next - q
    return dict(day=day, e=float(e), e_next=float(e1), s=s, s_next=s1, f=f, a=a, reward=r, q=q, q_next_max=q_next,
                gamma=agent.gamma, alpha=alpha, td_error=delta, q_new=q + alpha * delta)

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
        from ..rl import DEFAULT_LAM, check_lam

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
        """
        from ..cache import atomic_write, remove_stale_tmp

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
        """
        from ..cache import remove_stale_tmp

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
    from ..progress import tqdm
    from ..scenarios import Scenario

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


def _train_lockstep(jobs, bar) -> None:
    """The training loop of :func:`train_together`, for jobs of one plant and one season length.

    A job's ``scenario`` is a list (see :func:`train_together`): its "variants" are laid out
    one after the other, and season ``j`` of each round of job ``k`` runs on the job's
    variant ``j mod len``; with one scenario per job the variant of a season is its job.
    """
    import pandas as pd

    from ..model import WaterFactors, water_factors
    from ..rl import season_day

    K, n_days = len(jobs), jobs[0].scenario[0].n_days
    agents = [j.agent for j in jobs]
    scenarios = [sc for j in jobs for sc in j.scenario]              # every job's variants, in order
    n_var = np.array([len(j.scenario) for j in jobs])
    var_off = np.concatenate([[0], np.cumsum(n_var)[:-1]])
    grids = [Grid(**a.grid_config, n_days=n_days) for a in agents]
    n_a = np.array([a.levels.size for a in agents])
    n_s = np.array([g.n_states for g in grids])
    s_off = np.concatenate([[0], np.cumsum(n_s)[:-1]])
    lv_off = np.concatenate([[0], np.cumsum(n_a)[:-1]])
    levels = np.concatenate([a.levels for a in agents])
    # the agents' tables stacked, each in its own rows; -inf pads an agent with fewer actions
    # (never the greatest, so argmax and max see only its own actions)
    Q = np.where(np.arange(n_a.max()) < np.repeat(n_a, n_s)[:, None], 0.0, -np.inf)
    cell_job = np.repeat(np.arange(K), n_s * Q.shape[1])
    rngs = [np.random.default_rng(j.seed) for j in jobs]
    sampler, p = jobs[0].plant_sampler, jobs[0].params
    plant_rng = np.random.default_rng([jobs[0].seed, 1])
    if sampler is None:
        # each scenario's water factors by day, from Python floats as a lone season computes them
        W = np.array([[water_factors(*x, p) for x in zip(s.T.tolist(), s.DO.tolist(), s.UIA.tolist())]
                      for s in scenarios]).transpose(1, 2, 0)   # (day, factor, variant)
    else:   # a sampler's job trains alone: its factors follow the plants drawn each round
        T, DO, UIA = (scenarios[0].T.tolist(), scenarios[0].DO.tolist(), scenarios[0].UIA.tolist())
    # the reference of each morning, the last day's again for the morning after the season
    ref = np.array([np.append(s.reference, s.reference[-1]) for s in scenarios]).T
    grid_key = [(g.kind, g.n_error, g.error_range, g.power, g.n_time) for g in grids]
    episodes = np.array([j.episodes for j in jobs])
    done_eps, steps = np.zeros(K, dtype=np.int64), np.zeros(K, dtype=np.int64)
    rows = [[] for _ in range(K)]
    t0 = time.perf_counter()
    while (done_eps < episodes).any():
        on = np.flatnonzero(done_eps < episodes)
        B = np.array([min(agents[k].n_envs, episodes[k] - done_eps[k]) for k in on])
        start = np.concatenate([[0], np.cumsum(B)[:-1]])
        sl = [slice(a, a + b) for a, b in zip(start, B)]
        job, N = np.repeat(on, B), int(B.sum())   # the job of each season of the round
        # the variant (scenario) of each season: the job's j-th season runs on its (j mod len)-th
        src = np.concatenate([var_off[k] + np.arange(b) % n_var[k] for k, b in zip(on, B)])

        def per_season(values):
            return np.repeat(np.asarray(values)[on], B)

        def per_variant(values):
            return np.asarray(values)[src]

        eps = [agents[k]._epsilon(done_eps[k], episodes[k]) for k in on]
        # the learning rate decays linearly to alpha_end so that the greedy policy settles
        alpha = [agents[k].alpha + (agents[k].alpha_end - agents[k].alpha) * done_eps[k] / episodes[k] for k in on]
        eps_env = np.repeat(eps, B)
        eps_env[start] = 0.0   # season 0 of each round is greedy: the learning curve
        alpha_job = np.zeros(K)
        alpha_job[on] = alpha
        alpha_cell = alpha_job[cell_job]
        gamma = per_season([a.gamma for a in agents])
        lam = per_season([a.lam for a in agents])
        shaping = per_season([a.shaping for a in agents])
        phi = per_season([a._phi_scale for a in agents])
        n_fish = per_variant([float(s.n_fish) for s in scenarios])
        base, lv_base = per_season(s_off), per_season(lv_off)
        by_grid: dict = {}
        for k in on:
            by_grid.setdefault(grid_key[k], []).append(k)
        same_grid = [(grids[m[0]], np.isin(job, m)) for m in by_grid.values()]

        def index(e, alive_frac, i):
            # each job's own Grid.index, offset to its rows of the stacked table
            if len(same_grid) == 1:
                return base + same_grid[0][0]._index(e, alive_frac, i)
            cells = np.empty(N, dtype=np.int64)
            for g, sel in same_grid:
                cells[sel] = g._index(e[sel], alive_frac[sel], i)
            return base + cells

        if sampler is not None:   # one plant per season of the round (vectorised Params)
            p = stack_params(sampler(plant_rng, N), N)
        greedy_before = Q.argmax(axis=1)
        biomass = per_variant([s.w0 * s.n_fish for s in scenarios])
        alive = per_variant([int(s.n_fish) for s in scenarios]).astype(np.int64)
        weight, carry = per_variant([s.w0 for s in scenarios]).astype(float), np.zeros(N)
        ret, sq, ran = np.zeros(N), np.zeros(N), np.zeros(N, dtype=np.int64)
        e = (weight - ref[0][src]) / ref[0][src]
        s = index(e, alive / n_fish, 0)
        running = np.ones(N, dtype=bool)
        live, stepping = list(range(on.size)), None   # the jobs still stepping (None: all)
        u, pick = np.empty(N), np.empty(N, dtype=np.int64)
        for i in range(n_days):
            for m in live:
                k = on[m]
                rngs[k].random(out=u[sl[m]])
                pick[sl[m]] = rngs[k].integers(0, int(n_a[k]), size=int(B[m]))
            sq += e * e if stepping is None else np.where(stepping, e * e, 0.0)
            a = np.where(u < eps_env, pick, Q[s].argmax(axis=1))
            f = levels[lv_base + a]
            water = WaterFactors(*W[i][:, src]) if sampler is None else water_factors(T[i], DO[i], UIA[i], p)
            ref_next = ref[i + 1][src]
            biomass, alive, _, carry, weight, r = season_day(biomass, alive, f, water, p, carry, ref_next, lam)
            last = i + 1 >= n_days
            done = (alive == 0) | last
            ret += r
            ran += running
            if not last:
                e_next = (weight - ref_next) / ref_next
                s_next = index(e_next, alive / n_fish, i + 1)
            else:
                e_next = np.zeros(N)  # potential of the terminal state is 0
                s_next = s
            r_learn = r
            if shaping.any():
                # potential-based shaping, Phi(e) = -e**2 / (1 - gamma) on the exact error;
                # Phi = 0 at a terminal state, as policy invariance needs
                e_end = np.where(done, 0.0, e_next)
                r_learn = np.where(shaping, r + (e * e - gamma * e_end * e_end) * phi, r)
            # seasons whose fish died out earlier take no further part in learning
            if running.all():
                _td_update(Q, s, a, r_learn, s_next, done, alpha_cell, gamma)
            else:
                idx = np.flatnonzero(running)
                _td_update(Q, s[idx], a[idx], r_learn[idx], s_next[idx], done[idx], alpha_cell, gamma[idx])
            running &= ~done
            s, e = s_next, e_next
            going = np.logical_or.reduceat(running, start)
            if not going[live].all():   # a job whose seasons all ended stops, as a lone training breaks
                live = [m for m in live if going[m]]
                if not live:
                    break
                stepping = np.repeat(going, B)
        greedy = Q.argmax(axis=1)
        rmse = 100.0 * np.sqrt(sq / n_days)
        for m, k in enumerate(on):
            rs, es = slice(s_off[k], s_off[k] + n_s[k]), sl[m]
            done_eps[k] += B[m]
            steps[k] += ran[es].sum()
            rows[k].append(dict(episodes=int(done_eps[k]), epsilon=eps[m], alpha=alpha[m],
                                mean_return=float(ret[es].mean()), mean_rmse_pct=float(rmse[es].mean()),
                                greedy_return=float(ret[es][0]), greedy_rmse_pct=float(rmse[es][0]),
                                policy_error=int(np.count_nonzero(greedy[rs] != greedy_before[rs]))))
            bar.update(int(B[m]))
    seconds = time.perf_counter() - t0
    for k, (a, j) in enumerate(zip(agents, jobs)):
        a.Q = Q[s_off[k]:s_off[k] + n_s[k], :n_a[k]].copy()
        a.grid, a.history, a.train_time_s = grids[k], pd.DataFrame(rows[k]), seconds
        a.env_steps, a.trained_on = int(steps[k]), " + ".join(sc.name for sc in j.scenario)

def bangbang_action_values(scenario, days, levels=(0.1, 0.9, 1.0), gamma: float = 0.9, lam: float | None = None,
                           params=None):
    """Q(s_d, f) under a bang-bang continuation: the value of one day's feeding level.

    On each morning ``d`` of ``days`` (1-based) of the bang-bang season, feed ``f`` that day
    and bang-bang (1 below the reference, 0.1 above) afterwards; the value is the discounted
    sum of the paper's rewards to the end of the season. Returns a DataFrame, one row per
    day, one column per level: the differences between columns are the action gaps that a
    Q-table has to resolve.

    Examples
    --------
    >>> import fishlib as fl
    >>> sc = fl.case(1)
    >>> month = sc.first_days(30)
    >>> bangbang_action_values(month, [1, 20]).round(3).reset_index()  # f = 1 is worth most on both days
       day  Q(f=0.1)  Q(f=0.9)  Q(f=1)
    0    1    -0.364    -0.258  -0.247
    1   20    -0.293    -0.229  -0.222
    """
    import pandas as pd

    from ..params import Params
    from ..plants import _step_day_scalar
    from ..rl import DEFAULT_LAM, check_lam, reward
    from ..scenarios import Scenario
    from .classic import _bangbang_f

    lam = check_lam(DEFAULT_LAM if lam is None else lam)
    levels = _levels("levels", levels)
    check_instance("scenario", scenario, Scenario, "a fishlib Scenario")
    if params is not None:
        check_instance("params", params, Params, "a fishlib Params or None")
    gamma = check_real("gamma", gamma, 0.0, 1.0, hi_open=True)
    p = scenario.params if params is None else params
    p = Params.for_cases() if p is None else p
    ref, n_days = scenario.reference, scenario.n_days
    T, DO, UIA = scenario.T.tolist(), scenario.DO.tolist(), scenario.UIA.tolist()
    if isinstance(days, (str, bytes, dict)) or not hasattr(days, "__len__") or len(days) == 0:
        raise ValueError(f"days must be a non-empty sequence of days in [1, {n_days}], got {days!r}")
    days = [check_int(f"days[{i}]", d, 1, n_days) for i, d in enumerate(days)]

    def step(xi, n, carry, f, i):
        # the carry of fractional deaths (Params.deaths_rule "accumulate"; always 0 under "floor")
        # step_day_scalar: model.step_day bit for bit, on Python floats (inputs checked above)
        xi, n, _, carry = _step_day_scalar(xi, n, f, T[i], DO[i], UIA[i], p, carry)
        return xi, n, carry

    def value_from(xi, n, carry, i, f_first):
        total, disc = 0.0, 1.0
        for k in range(i, n_days):
            w = xi / n
            f = f_first if k == i else _bangbang_f(w, ref[k])
            xi, n, carry = step(xi, n, carry, f, k)
            ref_next = ref[k + 1] if k + 1 < n_days else ref[-1]
            total += disc * float(reward(xi / max(n, 1), ref_next, f, lam))
            disc *= gamma
            if n == 0:
                break
        return total

    xi, n, carry = scenario.w0 * scenario.n_fish, int(scenario.n_fish), 0.0
    rows, want = [], set(d - 1 for d in days)
    for i in range(max(want) + 1):
        if i in want:
            rows.append({"day": i + 1, **{f"Q(f={f:g})": value_from(xi, n, carry, i, float(f)) for f in levels}})
        w = xi / n
        xi, n, carry = step(xi, n, carry, _bangbang_f(w, ref[i]), i)
    return pd.DataFrame(rows).set_index("day")

