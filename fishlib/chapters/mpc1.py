"""The MPC¹ chapter's numbers and tables: the receding horizon, the food saving, λ, the solvers.

Each function returns what one part of ``book/mpc1.ipynb`` prints or cites, and checks the
statements its prose makes about those numbers (:func:`fishlib.chapters.claims.claim`).
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from .claims import claim

#: The morning of the receding-horizon figure (Case 1, ten fish, just before the fish reach the reference).
RH_DAY = 130
#: The λ grid of the trade-off curve (Case 1, ten fish).
LAMS = tuple(float(x) for x in np.geomspace(1e-4, 0.1, 8))
#: "The flat part of the curve": within this many RMSE points of the best λ.
FLAT_RMSE = 1.5
_KEYS = ["case", "controller", "n_fish"]


def horizon_numbers(plans: pd.DataFrame, result, day: int = RH_DAY) -> dict:
    """What the text reads off two consecutive plans (``fishlib.intuition.receding_horizon``).

    Parameters
    ----------
    plans : DataFrame
        :func:`fishlib.intuition.receding_horizon`'s plans: a row per (morning, day planned), ``f``, ``weight_pred_g``.
    result : fishlib.simulate.Result
        The season those plans come from (its ``trajectory`` is read).
    day : int
        The first of the two mornings, a day of the season with a plan on it and the next (default :data:`RH_DAY`).

    Examples
    --------
    >>> import fishlib as fl
    >>> from fishlib import intuition
    >>> plans, r = intuition.receding_horizon(fl.case(1), RH_DAY)
    >>> x = horizon_numbers(plans, r)
    >>> x["mpc1_rh_day2"], round(x["mpc1_rh_f0"], 2) > round(x["mpc1_rh_flast"], 2)
    ('131', True)
    """
    p1, p2 = plans[plans.morning == day], plans[plans.morning == day + 1]
    t = result.trajectory.set_index("day")
    w, ref, w_next = t.loc[day, "weight_g"], t.loc[day, "reference_g"], t.loc[day + 1, "weight_g"]
    claim(np.all(np.diff(p1.f) <= 1e-9) and p1.f.iloc[-1] < p1.f.iloc[0], "the plan front-loads the food")
    claim(p2.f.iloc[0] > p1.f.iloc[1], "the new plan feeds more than yesterday's plan foresaw for that day")
    claim(abs(p1.weight_pred_g.iloc[0] - w_next) < 1e-9 * w_next, "the fish weigh exactly what the model predicted")
    claim(w < ref, "the fish are still below the reference that morning")
    return {"mpc1_rh_day": f"{day}", "mpc1_rh_day2": f"{day + 1}", "mpc1_rh_f0": float(p1.f.iloc[0]),
            "mpc1_rh_flast": float(p1.f.iloc[-1]), "mpc1_rh_err0": float(100 * (1 - w / ref)),
            "mpc1_rh_f1_old": float(p1.f.iloc[1]), "mpc1_rh_f1_new": float(p2.f.iloc[0])}


def food_savings(table: pd.DataFrame) -> pd.DataFrame:
    """Food per fish of bang-bang and MPC¹ per run, MPC¹'s saving, and the paper's saving (%).

    Parameters
    ----------
    table : DataFrame
        :func:`fishlib.results.run_table`'s table with bang-bang's and MPC¹'s runs (a row per case, controller, fish).

    Examples
    --------
    >>> from fishlib.controllers import MPC1, BangBang
    >>> from fishlib.results import run_table
    >>> t, _ = run_table({"Bang-bang": BangBang, "MPC1": MPC1}, runs=((1, 10),), progress=False)
    >>> food_savings(t).round(0).values.tolist()  # g, g, %, %
    [[3500.0, 3134.0, 10.0, 17.0]]
    """
    from ..results import paper_table

    by_run = dict(index=["case", "n_fish"], columns="controller", values="food_g")
    food = table.pivot_table(**by_run)
    food["MPC1 saving vs bang-bang %"] = 100 * (1 - food["MPC1"] / food["Bang-bang"])
    paper = paper_table(2).pivot_table(**by_run)
    food["paper saving %"] = (100 * (1 - paper["MPC1"] / paper["Bang-bang"])).reindex(food.index)
    return food


def saving_numbers(table: pd.DataFrame) -> dict:
    """The food, tracking and deaths the section "Results beside the paper" cites.

    Parameters
    ----------
    table : DataFrame
        :func:`fishlib.results.run_table`'s table with bang-bang's and MPC¹'s runs (a row per case, controller, fish).

    Examples
    --------
    >>> from fishlib.results import paper_table
    >>> t = paper_table(2).query("controller in ['Bang-bang', 'MPC1']")
    >>> saving_numbers(t.assign(food_g=t.food_g.where(t.controller == "Bang-bang", 0.9 * t.food_g)))
    Traceback (most recent call last):
    ...
    fishlib.chapters.claims.ClaimError: the chapter says "MPC¹ saves food in every run, less than the paper reports", which no longer holds
    """
    from ..results import paper_table

    food = food_savings(table)
    paper = paper_table(2).pivot_table(index=["case", "n_fish"], columns="controller", values="food_g")
    sav, psav = food["MPC1 saving vs bang-bang %"], food["paper saving %"]
    rm = table.pivot_table(index=["case", "n_fish"], columns="controller", values="rmse_pct")
    dt = table.set_index(_KEYS).deaths
    claim(all(dt[("Case 3", "MPC1", n)] == dt[("Case 3", "Bang-bang", n)] for n in (10, 25)),
          "MPC¹ has the same deaths in Case 3 as bang-bang")
    claim((sav > 0).all() and (sav < psav[[("Case 1", 10), ("Case 2", 10)]].min()).all(),
          "MPC¹ saves food in every run, less than the paper reports")
    claim(paper.loc[("Case 3", 10), "MPC1"] > paper.loc[("Case 3", 10), "Bang-bang"],
          "the paper's own MPC¹ eats more than its bang-bang in Case 3")
    claim(food.loc[("Case 2", 10), "Bang-bang"] < paper.loc[("Case 2", 10), "Bang-bang"],
          "the paper's bang-bang eats more in Case 2 than ours")
    out = {"mpc1_saving_lo": float(sav.min()), "mpc1_saving_hi": float(sav.max()),
           "mpc1_paper_saving_c1": float(psav[("Case 1", 10)]), "mpc1_paper_saving_c2": float(psav[("Case 2", 10)]),
           "mpc1_paper_bb_food_c2": float(paper.loc[("Case 2", 10), "Bang-bang"]),
           "mpc1_bb_food_c2": float(food.loc[("Case 2", 10), "Bang-bang"]),
           "mpc1_rmse_gap_max": float((rm["MPC1"] - rm["Bang-bang"]).abs().max())}
    out.update({f"mpc1_deaths_c3_{n}": f"{dt[('Case 3', 'MPC1', n)]}/{n}" for n in (10, 25)})
    return out


def lambda_sweep(table: pd.DataFrame, lams=LAMS) -> pd.DataFrame:
    """MPC¹ over a λ grid in Case 1 (ten fish), with its food saving against bang-bang of ``table`` (%).

    Parameters
    ----------
    table : DataFrame
        :func:`fishlib.results.run_table`'s table holding bang-bang's Case 1, ten-fish run (the saving's baseline).
    lams : sequence of float, optional
        The λ values run, each > 0 (default :data:`LAMS`, 1e-4 to 0.1).

    Examples
    --------
    >>> from fishlib.controllers import BangBang
    >>> from fishlib.results import run_table
    >>> t, _ = run_table({"Bang-bang": BangBang}, runs=((1, 10),), progress=False)
    >>> lambda_sweep(t, lams=(0.002,)).round(0).values.tolist()  # lam, RMSE %, food g, saving %, failed
    [[0.0, 16.0, 3134.0, 10.0, 0.0]]
    """
    from .. import case
    from ..controllers import MPC1
    from ..studies import controller_sweep

    bb_food = table.set_index(_KEYS).loc[("Case 1", "Bang-bang", 10), "food_g"]
    variants = {float(lam): (lambda lam=float(lam): MPC1(lam=lam)) for lam in lams}
    sweep, _ = controller_sweep(case(1), variants, key="lam")
    sweep["saving_pct"] = 100 * (1 - sweep.food_g / bb_food)
    return sweep[["lam", "rmse_pct", "food_g", "saving_pct", "failed_solves"]]


def lambda_for_saving(sweep: pd.DataFrame, saving_pct: float) -> float:
    """The λ at which MPC¹ saves ``saving_pct`` % of bang-bang's food (log-linear in the sweep).

    Parameters
    ----------
    sweep : DataFrame
        :func:`lambda_sweep` (columns ``lam`` and ``saving_pct``, saving increasing with λ).
    saving_pct : float
        The food saving sought, %, within the sweep's range of ``saving_pct``.

    Examples
    --------
    >>> sweep = pd.DataFrame({"lam": [1e-3, 1e-2], "saving_pct": [5.0, 25.0]})
    >>> round(lambda_for_saving(sweep, 15.0), 4)
    0.0032
    """
    from ..checks import check_real

    saving_pct = check_real("saving_pct", saving_pct, float(sweep.saving_pct.min()), float(sweep.saving_pct.max()))
    return float(np.exp(np.interp(saving_pct, sweep.saving_pct, np.log(sweep.lam))))


def lambda_numbers(sweep: pd.DataFrame, lam_paper: float, lam_default: float = 0.002) -> dict:
    """The trade-off curve's numbers the text cites: the flat part, the largest λ, the paper's λ.

    Parameters
    ----------
    sweep : DataFrame
        :func:`lambda_sweep` (columns ``lam``, ``rmse_pct``, ``saving_pct``), λ ascending.
    lam_paper : float
        The paper's λ (> 0).
    lam_default : float, optional
        The book's default λ of :class:`~fishlib.controllers.MPC1` (> 0; default 0.002).

    Examples
    --------
    >>> sweep = pd.DataFrame({"lam": [1e-3, 1e-2, 1e-1], "rmse_pct": [16.0, 16.5, 70.0],
    ...                       "saving_pct": [5.0, 25.0, 87.0]})
    >>> x = lambda_numbers(sweep, lam_paper=0.005)
    >>> x["mpc1_flat_lam"], x["mpc1_lam_ratio"], x["mpc1_max_lam_saving"]
    (0.01, 2.5, 87.0)
    """
    flat = sweep[sweep.rmse_pct <= sweep.rmse_pct.min() + FLAT_RMSE]
    claim(lam_paper < flat.lam.max(), "the paper's λ is still on the flat part of the curve")
    return {"mpc1_lam_paper": float(lam_paper), "mpc1_lam_ratio": float(lam_paper / lam_default),
            "mpc1_flat_lam": float(flat.lam.max()), "mpc1_flat_saving": float(flat.saving_pct.max()),
            "mpc1_flat_drmse": float(flat.rmse_pct.max() - sweep.rmse_pct.min()),
            "mpc1_max_lam": float(sweep.lam.max()), "mpc1_max_lam_rmse": float(sweep.rmse_pct.iloc[-1]),
            "mpc1_max_lam_saving": float(sweep.saving_pct.iloc[-1])}


def solver_study(runs=((1, 10), (3, 10), (3, 25))) -> pd.DataFrame:
    """Both solvers on each run: failed solves, iterations per daily solve, food and RMSE.

    Parameters
    ----------
    runs : sequence of (int, int), optional
        The (case, n_fish) runs: case 1 to 3, n_fish >= 1 (default Case 1 with 10 fish, Case 3 with 10 and 25).

    Examples
    --------
    >>> solver_study(runs=((1, 1),))[["solver", "failed"]].values.tolist()  # doctest: +SKIP
    [['sqpmethod', 0], ['ipopt', 0]]
    """
    from ..checks import check_int

    if isinstance(runs, (str, bytes)) or not isinstance(runs, (list, tuple)) or not runs or not all(
            isinstance(r, (list, tuple)) and len(r) == 2 for r in runs):
        raise ValueError(f"runs must be a non-empty sequence of (case, n_fish) pairs, got {runs!r}")
    runs = [(check_int("runs' case", c, 1, 3), check_int("runs' n_fish", n, 1)) for c, n in runs]
    from .. import case, simulate
    from ..controllers import MPC1

    rows = []
    for solver in ("sqpmethod", "ipopt"):
        for c, n in runs:
            m = MPC1(solver=solver)
            r = simulate(case(c, n_fish=n), m)
            st = m.solve_stats()
            rows.append({"solver": solver, "case": f"Case {c}", "n_fish": n, "failed": r.summary["failed_solves"],
                         "iter median": st.iterations.median(), "iter max": st.iterations.max(),
                         "food_g": r.summary["food_g"], "rmse_pct": r.summary["rmse_pct"]})
    return pd.DataFrame(rows)


def solver_numbers(solvers: pd.DataFrame) -> dict:
    """Iterations of each solver and how far apart their seasons end (food in g, RMSE in points).

    Parameters
    ----------
    solvers : DataFrame
        :func:`solver_study`: one row per (solver, run), sqpmethod's rows and ipopt's in the same run order.

    Examples
    --------
    >>> solvers = pd.DataFrame({"solver": ["sqpmethod", "ipopt"], "failed": [0, 0], "iter median": [1.0, 5.0],
    ...                         "iter max": [2, 8], "food_g": [3134.16, 3134.15], "rmse_pct": [16.372, 16.372]})
    >>> x = solver_numbers(solvers)
    >>> x["mpc1_solver_food_gap"], x["mpc1_food_sqp_c1"], x["mpc1_food_ipopt_c1"]
    ('0.01', '3134.2', '3134.2')
    """
    sqp, ipo = solvers[solvers.solver == "sqpmethod"], solvers[solvers.solver == "ipopt"]
    food_gap = float(np.max(np.abs(sqp.food_g.to_numpy() - ipo.food_g.to_numpy())))
    rmse_gap = float(np.max(np.abs(sqp.rmse_pct.to_numpy() - ipo.rmse_pct.to_numpy())))
    claim((solvers.failed == 0).all(), "neither solver fails on any day of these runs")
    return {"mpc1_sqp_med": float(sqp["iter median"].max()), "mpc1_sqp_max": float(sqp["iter max"].max()),
            "mpc1_ipopt_med_lo": float(ipo["iter median"].min()), "mpc1_ipopt_med_hi": float(ipo["iter median"].max()),
            "mpc1_ipopt_max": float(ipo["iter max"].max()),
            "mpc1_solver_food_gap": f"{food_gap:.2f}",
            "mpc1_food_sqp_c1": f"{sqp.food_g.iloc[0]:.1f}", "mpc1_food_ipopt_c1": f"{ipo.food_g.iloc[0]:.1f}", "mpc1_solver_rmse_gap": f"{rmse_gap:.1g}"}
