"""The numbers of the bang-bang chapter (``book/bangbang.ipynb``).

The chapter runs the paper's bang-bang rule on its four Table 2 seasons
(:func:`fishlib.results.run_table`); this module reads the numbers its prose quotes off
those seasons, and states as :func:`claims` what the prose says of them.
"""
from __future__ import annotations

from .. import model, results
from ..calibration import first_reduced_feeding_day
from ..scenarios import CASE_WATER, WaterProfile

LABEL = "Bang-bang"
#: The (case, fish) seasons of the paper's Table 2, as the glue names spell them.
RUNS = (("Case 1", 10), ("Case 2", 10), ("Case 3", 10), ("Case 3", 25))


def spike(res: dict) -> dict:
    """Case 3's ammonia spike in bang-bang's ten-fish season: deaths, and the mean weight's change.

    ``res`` is :func:`fishlib.results.run_table`'s results. The mean weight of the survivors
    changes by ``dw_pct`` overnight, against ``before_pct`` on the morning before; ``share_pct``
    of the fish die while the mortality term removes ``k1`` % of the biomass.

    Parameters
    ----------
    res : dict
        :func:`fishlib.results.run_table`'s results; its ``("Case 3", "Bang-bang", 10)`` season is read.

    Examples
    --------
    >>> from fishlib.controllers import BangBang
    >>> _, res = results.run_table({LABEL: BangBang}, runs=((3, 10),), progress=False)
    >>> s = spike(res)
    >>> s["day"], s["deaths"], round(s["k1"]), s["dw_pct"] < 0 < s["before_pct"]
    (75, 1, 18, True)
    """
    r = res[("Case 3", LABEL, 10)]
    t = r.trajectory.set_index("day")
    day = int(t.UIA.idxmax())
    return {"day": day, "deaths": int(t.loc[day, "deaths"]),
            "share_pct": float(100 * t.loc[day, "deaths"] / t.loc[day, "alive"]),
            "k1": float(model.mortality(t.loc[day, "UIA"], r.scenario.params)),
            "dw_pct": float(100 * (t.loc[day + 1, "weight_g"] / t.loc[day, "weight_g"] - 1)),
            "before_pct": float(100 * (t.loc[day, "weight_g"] / t.loc[day - 1, "weight_g"] - 1))}


def numbers(table, res: dict) -> dict:
    """Every number the bang-bang chapter's prose quotes, by its glue name.

    ``table, res`` are :func:`fishlib.results.run_table`'s output for ``{"Bang-bang": BangBang}``.

    Parameters
    ----------
    table : DataFrame
        :func:`fishlib.results.run_table`'s table for ``{"Bang-bang": BangBang}``: one row per (case, n_fish).
    res : dict
        Its results: (case, controller, n_fish) -> the season's result (with ``trajectory`` and ``scenario``).

    Examples
    --------
    >>> from fishlib.controllers import BangBang
    >>> table, res = results.run_table({LABEL: BangBang}, progress=False)
    >>> n = numbers(table, res)
    >>> n["bb_first_cut"], n["bb_first_cut_opt"], round(n["bb_food_dev_c1_10"], 1)
    ('135', '87', 0.6)
    """
    out = {"bb_first_cut": f"{first_reduced_feeding_day(CASE_WATER):.0f}",
           "bb_first_cut_opt": f"{first_reduced_feeding_day(WaterProfile(T_amp=0.0, DO_mean=5.0)):.0f}",
           "bb_T_amp": f"{CASE_WATER.T_amp:g}", "bb_T_period": f"{CASE_WATER.T_period:g}"}
    s = spike(res)
    out.update(bb_spike_deaths=f"{s['deaths']}", bb_spike_share=s["share_pct"], bb_spike_k1=s["k1"],
               bb_spike_dw=s["dw_pct"], bb_normal_dw=s["before_pct"])
    dev = results.deviations(table, table=2).set_index(["case", "n_fish", "metric"])["rel_dev"] * 100
    ix = table.set_index(["case", "n_fish"])
    for c, n in RUNS:
        key = f"{c[-1]}_{n}"
        out[f"bb_rmse_c{key}"] = float(ix.loc[(c, n), "rmse_pct"])
        out[f"bb_food_c{key}"] = float(ix.loc[(c, n), "food_g"])
        out[f"bb_rmse_dev_c{key}"] = float(dev[(c, n, "rmse_pct")])
        out[f"bb_food_dev_c{key}"] = float(dev[(c, n, "food_g")])
    return out


def claims(table, res: dict) -> dict:
    """What the chapter's prose says of its seasons, each as a bool (the page's removed cell asserts them all).

    Parameters
    ----------
    table : DataFrame
        :func:`fishlib.results.run_table`'s table for ``{"Bang-bang": BangBang}``: one row per (case, n_fish).
    res : dict
        Its results: (case, controller, n_fish) -> the season's result (with ``trajectory`` and ``scenario``).

    Examples
    --------
    >>> from fishlib.controllers import BangBang
    >>> table, res = results.run_table({LABEL: BangBang}, progress=False)
    >>> all(claims(table, res).values())
    True
    """
    s = spike(res)
    food = table.set_index(["case", "n_fish"]).food_g
    paper = results.paper_table(2).set_index(["case", "controller", "n_fish"]).food_g
    dev = results.deviations(table, table=2).set_index(["case", "n_fish", "metric"])["rel_dev"]
    return {"survivors look lighter after the spike": s["dw_pct"] < 0 < s["before_pct"],
            "the paper's bang-bang eats more in Case 2 than in Case 1":
                paper[("Case 2", LABEL, 10)] > paper[("Case 1", LABEL, 10)],
            "ours eats less in Case 2 than in Case 1": food[("Case 2", 10)] < food[("Case 1", 10)],
            "the paper's Case 3 RMSE is more than 10 % above ours": dev[("Case 3", 10, "rmse_pct")] < -0.10}
