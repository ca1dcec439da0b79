"""The Q-learning chapter's numbers and tables: the grid, the trained table, the policy, the comparisons.

Each function returns what one part of ``book/qlearning.ipynb`` shows or cites, from the
agents the chapter trains (:func:`fishlib.results.train_tables`). Glue values are formatted
strings, as the prose prints them.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from .claims import claim

#: The authors' code's maximal ration R_max (the assumptions chapter): the chapter's food at that ration.
R_CODE = 0.03
_RUN_KEY = ("Case 1", "Q-learning", 10)


def setup_numbers(episodes: int) -> dict:
    """The training defaults, the grids and the value of one day's feeding the chapter cites before training.

    Parameters
    ----------
    episodes : int
        The training episodes per agent the chapter uses (>= 1), printed and doubled in the text.

    Examples
    --------
    >>> x = setup_numbers(4096)
    >>> x["ql_gamma"], x["ql_horizon"], x["ql_n_error"], x["ql_w_first"]
    ('0.9', '10', '30', '6')
    """
    from .. import case, model, rl
    from ..controllers import QLearning
    from ..controllers.qlearning import Grid, bangbang_action_values

    d = QLearning()
    g = Grid()
    sc1 = case(1)
    w_full, _ = model.simulate_open_loop(sc1.w0, np.ones(sc1.n_days), sc1.T, sc1.DO, sc1.UIA,
                                         n_fish=sc1.n_fish, params=sc1.params)
    out = {"ql_gamma": f"{d.gamma:g}", "ql_gamma10": f"{d.gamma ** 10:.2f}", "ql_horizon": f"{1 / (1 - d.gamma):.0f}",
           "ql_alpha0": f"{d.alpha:g}", "ql_alpha_end": f"{d.alpha_end:g}", "ql_eps0": f"{d.eps_start:g}",
           "ql_eps_end": f"{d.eps_end:g}", "ql_explore_pct": f"{100 * d.explore_fraction:.0f}",
           "ql_n_envs": f"{d.n_envs}", "ql_episodes": f"{episodes}", "ql_episodes_2x": f"{2 * episodes}",
           "ql_env_levels": f"{rl.DEFAULT_LEVELS[0]:g}, {rl.DEFAULT_LEVELS[1]:g}, …, {rl.DEFAULT_LEVELS[-1]:g}",
           "ql_n_error": f"{g.n_error}", "ql_error_range": f"{g.error_range:g}",
           "ql_w_first": f"{sc1.w0:.0f}", "ql_w_full_kg": f"{w_full[-1] / 1000:.1f}"}
    # the value of one day's feeding under a bang-bang continuation, every tenth day of days 40-110
    gaps = bangbang_action_values(sc1, range(40, 111, 10), levels=(0.1, 0.9, 1.0), gamma=d.gamma)
    out["ql_level9"] = f"{sorted(set(gaps.columns))[1][4:-1]}"
    small, big = gaps["Q(f=1)"] - gaps["Q(f=0.9)"], gaps["Q(f=1)"] - gaps["Q(f=0.1)"]
    for name, x in (("ql_gap_small_lo", small.min()), ("ql_gap_small_hi", small.max()),
                    ("ql_gap_big_lo", big.min()), ("ql_gap_big_hi", big.max())):
        out[name] = f"{x:.2g}"
    u = Grid(kind="uniform").error_bounds
    out["ql_uniform_wide_cells"] = f"{int(np.sum(np.abs(u[:-1] + u[1:]) / 2 > 0.5))}"
    out["ql_uniform_below0_pct"] = f"{100 * u[u < 0].max():.1f}"
    return out


def table_numbers(agent) -> dict:
    """The shape of a trained table: states, actions, population cells.

    Parameters
    ----------
    agent : fishlib.controllers.QLearning
        A trained agent (its table ``Q`` and training ``history``).

    Examples
    --------
    >>> from fishlib.results import train_tables
    >>> trained = train_tables({"Q-learning": {}}, runs=((1, 1),), episodes=16, progress=False)
    >>> table, seasons, agents = trained["Q-learning"]
    >>> table_numbers(agents[("Case 1", "Q-learning", 1)])
    {'ql_n_states': '90', 'ql_n_actions': '2', 'ql_n_pop': '3'}
    """
    return {"ql_n_states": f"{agent.Q.shape[0]}", "ql_n_actions": f"{agent.Q.shape[1]}",
            "ql_n_pop": f"{agent.grid.n_pop}"}


def worked_update(agent, result, days=range(150, 336)) -> dict:
    """The first day of ``days`` on which the greedy season moves from one cell to another, as one TD update.

    :func:`fishlib.controllers.qlearning.td_example` of that day, checked against the
    training code's own :func:`~fishlib.controllers.qlearning.td_update` on a copy of the table.

    Parameters
    ----------
    agent : fishlib.controllers.QLearning
        A trained agent (its table ``Q`` and training ``history``).

    result : fishlib.simulate.Result
        The agent's greedy season.
    days : iterable of int, optional
        The days searched, in order, for the first move to another cell (days of the season; default 150-335).

    Examples
    --------
    >>> from fishlib.results import train_tables
    >>> trained = train_tables({"Q-learning": {}}, runs=((1, 1),), episodes=16, progress=False)
    >>> table, seasons, agents = trained["Q-learning"]
    >>> a = agents[("Case 1", "Q-learning", 1)]
    >>> ex = worked_update(a, seasons[("Case 1", "Q-learning", 1)], days=range(2, 336))
    >>> ex["s"] != ex["s_next"]
    True
    """
    from ..controllers.qlearning import td_example, td_update

    ex = next(x for x in (td_example(agent, result, day) for day in days) if x["s"] != x["s_next"])
    Q = agent.Q.copy()
    td_update(Q, np.array([ex["s"]]), np.array([ex["a"]]), np.array([ex["reward"]]), np.array([ex["s_next"]]),
              np.array([False]), ex["alpha"], ex["gamma"])
    claim(np.isclose(Q[ex["s"], ex["a"]], ex["q_new"], rtol=0, atol=1e-12),
          "the training code's own td_update gives the same number")
    return ex


def update_numbers(ex: dict, agent) -> dict:
    """The worked update's numbers as the prose prints them, and the learning rate of the last round.

    Parameters
    ----------
    ex : dict
        :func:`worked_update`'s update (day, f, alpha, e, e_next, reward, q, q_next_max, td_error, q_new).

    agent : fishlib.controllers.QLearning
        A trained agent (its table ``Q`` and training ``history``).

    Examples
    --------
    >>> from fishlib.results import train_tables
    >>> trained = train_tables({"Q-learning": {}}, runs=((1, 1),), episodes=16, progress=False)
    >>> table, seasons, agents = trained["Q-learning"]
    >>> a = agents[("Case 1", "Q-learning", 1)]
    >>> ex = worked_update(a, seasons[("Case 1", "Q-learning", 1)], days=range(2, 336))
    >>> sorted(update_numbers(ex, a))[:3]
    ['ql_alpha_last', 'ql_ex_alpha', 'ql_ex_day']
    """
    out = {f"ql_ex_{k}": f"{ex[k]:g}" for k in ("day", "f", "alpha")}
    out.update({f"ql_ex_{k}": f"{ex[k]:+.4f}" for k in ("e", "e_next")})
    out.update({f"ql_ex_{k}": f"{ex[k]:+.5f}" for k in ("reward", "q", "q_next_max", "td_error", "q_new")})
    out["ql_alpha_last"] = f"{agent.history.alpha.iloc[-1]:.3f}"
    return out


def training_numbers(histories: dict) -> dict:
    """How closely the learning curves of Cases 1-3 agree (greedy RMSE per round).

    Parameters
    ----------
    histories : dict
        Case label -> an agent's training history (a DataFrame with ``greedy_rmse_pct`` per round).

    Examples
    --------
    >>> h = pd.DataFrame({"greedy_rmse_pct": [20.0, 16.0]})
    >>> training_numbers({"Case 1": h, "Case 2": h + 0.05, "Case 3": h + 2})
    {'ql_rounds': '2', 'ql_rounds_12': '2', 'ql_rounds_all': '0'}
    """
    rmse = pd.concat({k: h.greedy_rmse_pct for k, h in histories.items()}, axis=1)
    spread = rmse.max(axis=1) - rmse.min(axis=1)
    return {"ql_rounds": f"{len(rmse)}",
            "ql_rounds_12": f"{int(((rmse['Case 1'] - rmse['Case 2']).abs() < 0.1).sum())}",
            "ql_rounds_all": f"{int((spread < 1).sum())}"}


def _policy(agent, pop: int) -> tuple[np.ndarray, np.ndarray]:
    return agent.grid.error_bounds, agent.greedy_policy()[:, pop, 0]


def visited_range(bounds, levels, pad: float = 0.05) -> tuple[float, float]:
    """The error range of the cells a table has visited (a level that is not NaN), widened by ``pad``.

    The grid's end cells reach to infinity; the range stops at the inner bound of an end cell.

    Parameters
    ----------
    bounds : array of float
        The error grid's cell bounds, ascending (the end cells' outer bounds may be infinite).
    levels : array of float
        One ration level per cell (``len(bounds) - 1``), NaN where the table never visited.
    pad : float, optional
        The widening on each side, in relative error (>= 0; default 0.05).

    Examples
    --------
    >>> visited_range([-np.inf, -0.5, 0.0, 0.3, np.inf], [np.nan, 1.0, 0.1, np.nan])
    (-0.55, 0.35)
    """
    b, lv = np.asarray(bounds, float), np.asarray(levels, float)
    seen = np.flatnonzero(~np.isnan(lv))
    if not len(seen):
        raise ValueError("levels must hold at least one visited cell (a level that is not NaN)")
    finite = b[np.isfinite(b)]
    lo = b[seen.min()] if np.isfinite(b[seen.min()]) else finite.min()
    hi = b[seen.max() + 1] if np.isfinite(b[seen.max() + 1]) else finite.max()
    return float(lo - pad), float(hi + pad)


def policy_panels(agents: dict) -> tuple[dict, tuple[float, float]]:
    """The two policies of the policy figure and one error range covering every cell either table visited.

    Parameters
    ----------
    agents : dict
        Trained agents of :func:`fishlib.results.train_tables` holding Case 1's and Case 3's ten-fish runs.

    Examples
    --------
    >>> from fishlib.results import train_tables
    >>> trained = train_tables({"Q-learning": {}}, runs=((1, 1),), episodes=16, progress=False)
    >>> table, seasons, agents = trained["Q-learning"]
    >>> trained = train_tables({"Q-learning": {}}, runs=((1, 10), (3, 10)), episodes=16, progress=False)
    >>> panels, xlim = policy_panels(trained["Q-learning"][2])
    >>> list(panels), xlim[0] < 0 < xlim[1]
    (['Case 1, all alive', 'Case 3, some lost'], True)
    """
    ql, ql3 = agents[_RUN_KEY], agents[("Case 3", "Q-learning", 10)]
    # the population index: the last (all alive) for Case 1, 1 (some lost) for Case 3
    panels = {"Case 1, all alive": _policy(ql, -1), "Case 3, some lost": _policy(ql3, 1)}
    ranges = [visited_range(*p) for p in panels.values()]
    return panels, (min(r[0] for r in ranges), max(r[1] for r in ranges))


def _cells(bounds, levels, keep) -> list[tuple[float, float]]:
    """Runs of adjacent cells where ``keep(lower, upper, level)`` holds, merged, as (from, to)."""
    runs = []
    for i, lv in enumerate(levels):
        if np.isnan(lv) or not keep(bounds[i], bounds[i + 1], lv):
            continue
        if runs and runs[-1][1] == bounds[i]:
            runs[-1] = (runs[-1][0], bounds[i + 1])
        else:
            runs.append((bounds[i], bounds[i + 1]))
    return [(float(a), float(b)) for a, b in runs]


def _spans(cells) -> str:
    return " and ".join(f"[{a:.3g}, {b:.3g}]" for a, b in cells)


def policy_numbers(agents: dict, results: dict) -> dict:
    """Where each learned policy departs from bang-bang, and how far the greedy seasons range.

    The Case 1 table feeds fully again in cells above the reference that only exploring
    seasons reach; the greedy seasons never go there (their error range is printed beside).

    Parameters
    ----------
    agents : dict
        Trained agents of :func:`fishlib.results.train_tables` holding Case 1's and Case 3's ten-fish runs.
    results : dict
        Their greedy seasons: (case, controller, n_fish) -> :class:`fishlib.simulate.Result`.

    Examples
    --------
    >>> from fishlib.results import train_tables
    >>> _, seasons, agents = train_tables({"Q-learning": {}}, runs=((1, 10), (3, 10)), episodes=4096)["Q-learning"]  # doctest: +SKIP
    >>> policy_numbers(agents, seasons)["ql_c1_full_above"]  # doctest: +SKIP
    '[0.288, 0.356] and [0.43, 0.512]'
    """
    b1, pol1 = _policy(agents[_RUN_KEY], -1)
    full_above = _cells(b1, pol1, lambda lo, hi, f: lo >= 0 and f == 1)
    lo, hi = visited_range(b1, pol1, pad=0)
    e_greedy = {}
    for key, r in results.items():
        t = r.trajectory
        e_greedy[key] = ((t.weight_g - t.reference_g) / t.reference_g).to_numpy()
    e_max = max(float(e.max()) for k, e in e_greedy.items() if k[2] == 10)
    claim(not full_above or e_max < full_above[0][0], "the greedy seasons never reach the cells where it feeds fully again")
    out = {"ql_c1_full_above": _spans(full_above) if full_above else "none",
           "ql_c1_full_above_n": f"{len(full_above)}",
           "ql_c1_full_above_pct_lo": f"{100 * full_above[0][0]:.0f}" if full_above else "",
           "ql_c1_full_above_pct_hi": f"{100 * full_above[-1][1]:.0f}" if full_above else "",
           "ql_c1_visited_lo": f"{lo:+.2f}", "ql_c1_visited_hi": f"{hi:+.2f}",
           "ql_greedy_e_max": f"{e_max:+.3f}"}
    b3, pol3 = _policy(agents[("Case 3", "Q-learning", 10)], 1)
    full3 = _cells(b3, pol3, lambda lo, hi, f: lo >= 0 and f == 1)
    claim(not full3 or e_max < full3[0][0], "the greedy seasons never reach the cells where it feeds fully again")
    out["ql_c3_full_above"] = _spans(full3) if full3 else "none"
    low = np.flatnonzero((b3[1:] <= 0) & (b3[1:] > -0.05) & (pol3 < 1))
    out["ql_c3_cell_lo"] = f"{100 * b3[low.min()]:.1f}"
    out["ql_c3_cell_hi"] = f"{100 * b3[low.max() + 1]:.1f}"
    return out


def food_at_ration(results: dict, R: float = R_CODE) -> list[float]:
    """Each season's food per fish had the ration been ``R`` (R enters only the food metric, not the growth).

    Parameters
    ----------
    results : dict
        Seasons: (case, controller, n_fish) -> :class:`fishlib.simulate.Result`.
    R : float, optional
        The maximal ration, a fraction of the biomass per day (> 0; default :data:`R_CODE`, 0.03).

    Examples
    --------
    >>> from fishlib.results import train_tables
    >>> trained = train_tables({"Q-learning": {}}, runs=((1, 1),), episodes=16, progress=False)
    >>> table, seasons, agents = trained["Q-learning"]
    >>> food = food_at_ration(seasons, 0.03)
    >>> round(float(food[0] / table.food_g.iloc[0]), 6)  # R = 0.03 instead of the book's 0.10
    0.3
    """
    from ..metrics import food_g

    return [food_g(r.trajectory.f, r.trajectory.weight_g, R) for r in results.values()]


def ration_numbers(table: pd.DataFrame, results: dict, R: float = R_CODE) -> dict:
    """Our food at the authors' ration against the paper's, and the ration that would match the paper's food.

    Parameters
    ----------
    table : DataFrame
        The Q-learning table of :func:`fishlib.results.train_tables`: one row per (case, n_fish), in ``results``' order.
    results : dict
        Its greedy seasons: (case, controller, n_fish) -> :class:`fishlib.simulate.Result`.

    R : float, optional
        The maximal ration, a fraction of the biomass per day (> 0; default :data:`R_CODE`, 0.03).

    Examples
    --------
    >>> from fishlib.results import train_tables
    >>> table, seasons, _ = train_tables({"Q-learning": {}}, runs=((1, 10),), episodes=16, progress=False)["Q-learning"]
    >>> ration_numbers(table, seasons)["ql_R3_pct"]
    '3'
    """
    from ..params import Params
    from ..results import paper_table

    food3 = np.array(food_at_ration(results, R))
    paper_food = table.merge(paper_table(2), on=["case", "controller", "n_fish"],
                             suffixes=("", "_paper"))["food_g_paper"].to_numpy()
    ratio = food3 / paper_food
    R_match = 100 * Params().R * paper_food / table.food_g.to_numpy()
    return {"ql_R3_pct": f"{100 * R:g}", "ql_food3_lo": f"{food3.min():.0f}", "ql_food3_hi": f"{food3.max():.0f}",
            "ql_food_paper_lo": f"{paper_food.min():.0f}", "ql_food_paper_hi": f"{paper_food.max():.0f}",
            "ql_food3_ratio_lo": f"{ratio.min():.1f}", "ql_food3_ratio_hi": f"{ratio.max():.1f}",
            "ql_R_match_lo": f"{R_match.min():.1f}", "ql_R_match_hi": f"{R_match.max():.1f}"}


def versus_bangbang(table: pd.DataFrame, results: dict) -> pd.DataFrame:
    """RMSE, food and mean reward of each Q-learning season beside bang-bang's on the same scenario.

    Parameters
    ----------
    table : DataFrame
        The Q-learning table of :func:`fishlib.results.train_tables`: one row per (case, n_fish), in ``results``' order.
    results : dict
        Its greedy seasons: (case, controller, n_fish) -> :class:`fishlib.simulate.Result`.

    Examples
    --------
    >>> from fishlib.results import train_tables
    >>> trained = train_tables({"Q-learning": {}}, runs=((1, 1),), episodes=16, progress=False)
    >>> table, seasons, agents = trained["Q-learning"]
    >>> list(versus_bangbang(table, seasons).columns)[-3:]
    ['rmse_pct bang-bang', 'food_g bang-bang', 'reward bang-bang']
    """
    from ..controllers import BangBang
    from ..results import season
    from ..rl import mean_reward

    vs = table[["case", "n_fish", "rmse_pct", "food_g"]].copy()
    vs["reward"] = [mean_reward(r) for r in results.values()]
    bb = [season(r.scenario, BangBang) for r in results.values()]  # Table 2's seasons, once per build
    vs["rmse_pct bang-bang"] = [r.summary["rmse_pct"] for r in bb]
    vs["food_g bang-bang"] = [r.summary["food_g"] for r in bb]
    vs["reward bang-bang"] = [mean_reward(r) for r in bb]
    return vs


def versus_display(vs: pd.DataFrame):
    """:func:`versus_bangbang` for the page: two-level headers with units (QL: Q-learning, BB: bang-bang).

    Parameters
    ----------
    vs : DataFrame
        :func:`versus_bangbang`.

    Examples
    --------
    >>> vs = pd.DataFrame({"case": ["Case 1"], "n_fish": [10], "rmse_pct": [16.3], "food_g": [3500.0],
    ...                    "reward": [-0.028], "rmse_pct bang-bang": [16.3], "food_g bang-bang": [3500.0],
    ...                    "reward bang-bang": [-0.028]})
    >>> "3,500" in versus_display(vs).to_html()
    True
    """
    from ..style import table

    cols = {("", "case"): vs.case, ("", "fish"): vs.n_fish,
            ("RMSE [%]", "QL"): vs.rmse_pct, ("RMSE [%]", "BB"): vs["rmse_pct bang-bang"],
            ("food [g]", "QL"): vs.food_g, ("food [g]", "BB"): vs["food_g bang-bang"],
            ("reward per day", "QL"): vs.reward, ("reward per day", "BB"): vs["reward bang-bang"]}
    shown = pd.DataFrame({k: v.to_numpy() for k, v in cols.items()})
    shown.columns = pd.MultiIndex.from_tuples(shown.columns)
    fmt = {c: {"RMSE [%]": "d2", "food [g]": "int", "reward per day": "d5"}[c[0]] for c in shown.columns if c[0]}
    return table(shown, columns=fmt)


def versus_numbers(vs: pd.DataFrame) -> dict:
    """How far the Case 3 table falls short of bang-bang's reward (%) and RMSE (points).

    Parameters
    ----------
    vs : DataFrame
        :func:`versus_bangbang` (its Case 3 rows with 10 and 25 fish are read).

    Examples
    --------
    >>> vs = pd.DataFrame({"case": ["Case 3", "Case 3"], "n_fish": [10, 25], "rmse_pct": [17.33, 34.37],
    ...                    "reward": [-0.0313, -0.1197], "rmse_pct bang-bang": [17.30, 34.32],
    ...                    "reward bang-bang": [-0.0312, -0.1194]})
    >>> versus_numbers(vs)
    {'ql_short_c3_10': '0.3', 'ql_short_c3_25': '0.3', 'ql_c3_rmse_gap': '0.03'}
    """
    short = 100 * (vs["reward bang-bang"] - vs.reward) / vs["reward bang-bang"].abs()
    c3 = vs.case == "Case 3"
    return {"ql_short_c3_10": f"{short[c3 & (vs.n_fish == 10)].iloc[0]:.1f}",
            "ql_short_c3_25": f"{short[c3 & (vs.n_fish == 25)].iloc[0]:.1f}",
            "ql_c3_rmse_gap": f"{(vs.rmse_pct - vs['rmse_pct bang-bang'])[c3 & (vs.n_fish == 10)].iloc[0]:.2f}"}


def ablation(trained: dict, variants) -> pd.DataFrame:
    """RMSE and mean reward of each variant (rows) per Case (columns), from :func:`fishlib.results.train_tables`.

    Parameters
    ----------
    trained : dict
        :func:`fishlib.results.train_tables`: variant label -> (table, seasons, agents).
    variants : iterable of str
        The labels of ``trained`` shown, one row each, in this order.

    Examples
    --------
    >>> from fishlib.results import train_tables
    >>> trained = train_tables({"a": {}, "b": dict(gamma=0.5)}, runs=((1, 1),), episodes=16, progress=False)
    >>> ablation(trained, ["b", "a"]).index.tolist()
    ['b', 'a']
    """
    from ..results import variants_frame

    variants = list(variants)
    abl = variants_frame(trained, variants)
    return abl.pivot(index="variant", columns="case", values=["rmse_pct", "reward"]).loc[variants]


def ablation_display(abl: pd.DataFrame):
    """:func:`ablation` for the page: RMSE [%] and reward per day over the Cases.

    Parameters
    ----------
    abl : DataFrame
        :func:`ablation`: columns (``rmse_pct`` or ``reward``, case).

    Examples
    --------
    >>> abl = pd.DataFrame([[16.3, -0.028]], index=["default"],
    ...                    columns=pd.MultiIndex.from_tuples([("rmse_pct", "Case 1"), ("reward", "Case 1")]))
    >>> "16.30" in ablation_display(abl).to_html()
    True
    """
    from ..style import table

    shown = abl.copy()
    shown.columns = pd.MultiIndex.from_tuples([("RMSE [%]" if m == "rmse_pct" else "reward per day", c)
                                               for m, c in abl.columns])
    shown.index.name = None
    fmt = {c: "d2" if c[0] == "RMSE [%]" else "d4" for c in shown.columns}
    return table(shown, columns=fmt, index=True)


def ablation_numbers(abl: pd.DataFrame, longer: pd.DataFrame, all_three: str) -> dict:
    """The RMSE of all three choices together (``abl``), and with a longer horizon or more episodes (``longer``, Case 1).

    Both are :func:`ablation` tables; ``all_three`` is the label of the variant with all three choices.

    Parameters
    ----------
    abl : DataFrame
        :func:`ablation` of the Cases, holding the ``all_three`` row.
    longer : DataFrame
        :func:`ablation` in Case 1 with rows ``"gamma = 0.95"``, ``"gamma = 0.99"`` and ``"twice the episodes"``.
    all_three : str
        The label (a row of ``abl``) of the variant with all three choices together.

    Examples
    --------
    >>> cols = pd.MultiIndex.from_tuples([("rmse_pct", "Case 1"), ("rmse_pct", "Case 3")])
    >>> abl = pd.DataFrame([[19.42, 22.34]], index=["all"], columns=cols)
    >>> longer = pd.DataFrame({("rmse_pct", "Case 1"): [28.2, 38.2, 18.7]},
    ...                       index=["gamma = 0.95", "gamma = 0.99", "twice the episodes"])
    >>> ablation_numbers(abl, longer, "all")["ql_all3_rmse_c3"]
    '22.3'
    """
    rm = longer[("rmse_pct", "Case 1")]
    return {"ql_all3_rmse_c1": f"{abl.loc[all_three, ('rmse_pct', 'Case 1')]:.1f}",
            "ql_all3_rmse_c3": f"{abl.loc[all_three, ('rmse_pct', 'Case 3')]:.1f}",
            "ql_g_a": "0.95", "ql_g_b": "0.99", "ql_rmse_g95": f"{rm['gamma = 0.95']:.1f}",
            "ql_rmse_g99": f"{rm['gamma = 0.99']:.1f}", "ql_rmse_2x": f"{rm['twice the episodes']:.1f}"}


def grid_comparison(table: pd.DataFrame, uniform: pd.DataFrame) -> pd.DataFrame:
    """RMSE and food at ten fish on the variable grid (``table``) and on the uniform grid.

    Parameters
    ----------
    table : DataFrame
        The Q-learning table on the variable grid (columns case, n_fish, rmse_pct, food_g).
    uniform : DataFrame
        The same on the uniform grid, one row per case at ten fish.

    Examples
    --------
    >>> t = pd.DataFrame({"case": ["Case 1", "Case 3"], "n_fish": [10, 25], "rmse_pct": [16.3, 34.4],
    ...                   "food_g": [3500.0, 3987.3]})
    >>> grid_comparison(t, t).columns.tolist()
    ['case', 'rmse_pct variable', 'food_g variable', 'rmse_pct uniform', 'food_g uniform']
    """
    return table[table.n_fish == 10][["case", "rmse_pct", "food_g"]].merge(
        uniform[["case", "rmse_pct", "food_g"]], on="case", suffixes=(" variable", " uniform"))


def grid_display(both: pd.DataFrame):
    """:func:`grid_comparison` for the page, two-level headers with units.

    Parameters
    ----------
    both : DataFrame
        :func:`grid_comparison`.

    Examples
    --------
    >>> both = pd.DataFrame({"case": ["Case 1"], "rmse_pct variable": [16.3], "food_g variable": [3500.0],
    ...                      "rmse_pct uniform": [16.3], "food_g uniform": [3500.0]})
    >>> "3,500" in grid_display(both).to_html()
    True
    """
    from ..style import table

    shown = both.copy()
    shown.columns = pd.MultiIndex.from_tuples([("", "case"), ("variable grid", "RMSE [%]"), ("variable grid", "food [g]"),
                                               ("uniform grid", "RMSE [%]"), ("uniform grid", "food [g]")])
    fmt = {c: "d2" if c[1] == "RMSE [%]" else "int" for c in shown.columns if c[0]}
    return table(shown, columns=fmt)
