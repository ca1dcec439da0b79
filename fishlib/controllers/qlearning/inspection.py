"""Reading a trained agent for the Q-learning chapter: its table, its states, one update by hand,
and the value of one day's feeding under a bang-bang continuation.
"""
from __future__ import annotations

import numpy as np

from ...checks import (
    check_instance,
    check_int,
    check_pair,
    check_real,
)
from .agent import QLearning, _levels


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

    Parameters
    ----------
    agent : QLearning
        A trained agent.
    result : Result
        A season of ``agent`` (:func:`fishlib.simulate`).

    Examples
    --------
    >>> import fishlib as fl
    >>> month = fl.case(1).first_days(30)
    >>> agent = QLearning(n_envs=8).train(month, episodes=16, seed=0, progress=False)
    >>> season_states(agent, fl.simulate(month, agent))[:3].tolist()
    [44, 35, 32]
    """
    from ...simulate import Result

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

    Parameters
    ----------
    agent : QLearning
        A trained agent.
    scenario : Scenario
        The test season.
    result : Result, optional
        A season of ``agent`` on ``scenario`` already run; None: simulated here.
    **simulate_kwargs
        Keywords of :func:`fishlib.simulate` when ``result`` is None.

    Examples
    --------
    >>> import fishlib as fl
    >>> month = fl.case(1).first_days(30)
    >>> agent = QLearning(n_envs=8).train(month, episodes=16, seed=0, progress=False)
    >>> g = generalisation(agent, month)
    >>> g["unvisited_states"], g["unvisited_fraction"]  # the training scenario: seen
    (0, 0.0)
    """
    from ...scenarios import Scenario
    from ...simulate import simulate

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

    Parameters
    ----------
    agent : QLearning
        A trained agent.
    result : Result
        A season of ``agent`` (:func:`fishlib.simulate`).
    day : int
        The morning (1-based) of the transition, in [1, n_days - 1].
    alpha : float, optional
        Learning rate, in (0, 1]; None: the agent's initial one.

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
    from ...rl import reward
    from ...simulate import Result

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


def bangbang_action_values(scenario, days, levels=(0.1, 0.9, 1.0), gamma: float = 0.9, lam: float | None = None,
                           params=None):
    """Q(s_d, f) under a bang-bang continuation: the value of one day's feeding level.

    On each morning ``d`` of ``days`` (1-based) of the bang-bang season, feed ``f`` that day
    and bang-bang (1 below the reference, 0.1 above) afterwards; the value is the discounted
    sum of the paper's rewards to the end of the season. Returns a DataFrame, one row per
    day, one column per level: the differences between columns are the action gaps that a
    Q-table has to resolve.

    Parameters
    ----------
    scenario : Scenario
        The season.
    days : sequence of int
        Mornings (1-based) to value.
    levels : sequence of float
        The feeding levels f of the first day, increasing in [0.1, 1].
    gamma : float
        Discount per day, in [0, 1).
    lam : float, optional
        Feed penalty; None: MPC1's 0.002.
    params : Params, optional
        The plant; None: the scenario's.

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

    from ...params import Params
    from ...plants import _step_day_scalar
    from ...rl import DEFAULT_LAM, check_lam, reward
    from ...scenarios import Scenario
    from ..classic import _bangbang_f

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
