"""The numbers and tables of the PID chapter (``book/pid.ipynb``).

The chapter runs the paper's PID as printed and with clamping anti-windup, beside bang-bang,
on the four Table 2 seasons (:func:`fishlib.results.run_table` with :data:`CONTROLLERS`), and
the P-only, PI and PID variants of :func:`fishlib.intuition.p_only_pi_pid`.
"""
from __future__ import annotations

import pandas as pd

from .. import results
from ..controllers import PID, BangBang
from ..metrics import longest_full_ration_run

#: The chapter's three controllers, label -> factory.
CONTROLLERS = {"PID": PID, "PID (anti-windup)": lambda: PID(anti_windup="clamping"), "Bang-bang": BangBang}
#: The (case, fish) seasons of Table 2.
RUNS = (("Case 1", 10), ("Case 2", 10), ("Case 3", 10), ("Case 3", 25))


def full_ration_runs(res: dict, labels=tuple(CONTROLLERS)) -> pd.DataFrame:
    """The longest stretch at f = 1 of each controller in Case 1, ten fish: first and last day.

    ``res`` is :func:`fishlib.results.run_table`'s results
    (:func:`fishlib.metrics.longest_full_ration_run` of each season).

    Parameters
    ----------
    res : dict
        :func:`fishlib.results.run_table`'s results holding ``("Case 1", label, 10)`` for each label.
    labels : sequence of str, optional
        The controllers' labels (default those of :data:`CONTROLLERS`).

    Examples
    --------
    >>> _, res = results.run_table({"Bang-bang": BangBang}, runs=((1, 10),), progress=False)
    >>> full_ration_runs(res, ("Bang-bang",)).values.tolist()
    [[1, 134]]
    """
    rows = {}
    for label in labels:
        t = res[("Case 1", label, 10)].trajectory
        first, last = longest_full_ration_run(t.f, t.day)
        rows[label] = {"f = 1 from day": int(first), "to day": int(last)}
    return pd.DataFrame.from_dict(rows, orient="index").rename_axis("controller")


def closer_reading(table: pd.DataFrame) -> dict:
    """Which of our two PIDs is closer to the paper's PID, per (case, fish, metric): ``"aw"`` or ``"printed"``.

    Parameters
    ----------
    table : DataFrame
        :func:`fishlib.results.run_table`'s table with both PIDs (``"PID"`` and ``"PID (anti-windup)"``).

    Examples
    --------
    >>> table, _ = results.run_table(CONTROLLERS, runs=((1, 10),), progress=False)
    >>> closer_reading(table)[("Case 1", 10, "rmse_pct")], closer_reading(table)[("Case 1", 10, "food_g")]
    ('aw', 'printed')
    """
    paper = results.paper_table(2).set_index(["case", "controller", "n_fish"])
    ix = table.set_index(["case", "controller", "n_fish"])
    out = {}
    for c, n in sorted(set(zip(table.case, table.n_fish))):
        for m in ("rmse_pct", "food_g"):
            p = paper.loc[(c, "PID", n), m]
            printed, aw = ix.loc[(c, "PID", n), m], ix.loc[(c, "PID (anti-windup)", n), m]
            out[(c, n, m)] = "aw" if abs(aw - p) < abs(printed - p) else "printed"
    return out


def numbers(table: pd.DataFrame, res: dict, variants: dict, terms: pd.DataFrame) -> dict:
    """Every number the PID chapter's prose quotes, by its glue name.

    ``table, res`` from :func:`fishlib.results.run_table` with :data:`CONTROLLERS`;
    ``variants`` from :func:`fishlib.intuition.p_only_pi_pid` on Case 1 and ``terms``, its
    PID season's :func:`fishlib.intuition.pid_terms`.

    Parameters
    ----------
    table : DataFrame
        :func:`fishlib.results.run_table`'s table with :data:`CONTROLLERS` (one row per case, controller, n_fish).

    res : dict
        Its results: (case, controller, n_fish) -> :class:`fishlib.simulate.Result`.

    variants : dict
        :func:`fishlib.intuition.p_only_pi_pid` on Case 1: ``"P only"``, ``"PI"``, ``"PID"`` -> Result.
    terms : DataFrame
        :func:`fishlib.intuition.pid_terms` of the ``"PID"`` variant: the daily P, I and D terms.

    Examples
    --------
    >>> from fishlib import case, intuition
    >>> table, res = results.run_table(CONTROLLERS, progress=False)
    >>> variants = intuition.p_only_pi_pid(case(1))
    >>> n = numbers(table, res, variants, intuition.pid_terms(variants["PID"]))
    >>> n["pid_full_to"], n["pid_bb_full_to"], round(n["pid_f1"], 1), round(n["pid_rmse_P"], 2)
    ('193', '134', 0.1, 27.42)
    """
    runs = full_ration_runs(res)
    pid = res[("Case 1", "PID", 10)]
    d1 = pid.trajectory.iloc[0]
    e1 = float(d1.reference_g - d1.weight_g)
    gains = PID()
    ix = table.set_index(["case", "controller", "n_fish"])
    return {
        "pid_I_max": float(terms.I.abs().max()), "pid_P_max": float(terms.P.abs().max()),
        "pid_D_max": float(terms.D.abs().max()),
        "pid_rmse_P": float(variants["P only"].summary["rmse_pct"]),
        "pid_rmse_PI": float(variants["PI"].summary["rmse_pct"]),
        "pid_full_to": f"{runs.loc['PID', 'to day']:.0f}", "pid_aw_full_to": f"{runs.loc['PID (anti-windup)', 'to day']:.0f}",
        "pid_bb_full_to": f"{runs.loc['Bang-bang', 'to day']:.0f}",
        "pid_extra_days": f"{runs.loc['PID', 'to day'] - runs.loc['Bang-bang', 'to day']:.0f}",
        "pid_e1": e1, "pid_w0": float(d1.weight_g), "pid_ref1": float(d1.reference_g),
        "pid_u1": (gains.kp + gains.ki) * e1, "pid_f1": float(d1.f),
        "pid_aw_food_c3_25": float(ix.loc[("Case 3", "PID (anti-windup)", 25), "food_g"]),
        "pid_food_c3_25": float(ix.loc[("Case 3", "PID", 25), "food_g"]),
        "pid_rmse_c1": float(ix.loc[("Case 1", "PID", 10), "rmse_pct"]),
        "pid_aw_rmse_c1": float(ix.loc[("Case 1", "PID (anti-windup)", 10), "rmse_pct"]),
    }


def claims(table: pd.DataFrame, variants: dict, terms: pd.DataFrame) -> dict:
    """What the chapter's prose says of its seasons, each as a bool (the page's removed cell asserts them all).

    Parameters
    ----------
    table : DataFrame
        :func:`fishlib.results.run_table`'s table with :data:`CONTROLLERS` (one row per case, controller, n_fish).

    variants : dict
        :func:`fishlib.intuition.p_only_pi_pid` on Case 1: ``"P only"``, ``"PI"``, ``"PID"`` -> Result.
    terms : DataFrame
        :func:`fishlib.intuition.pid_terms` of the ``"PID"`` variant: the daily P, I and D terms.

    Examples
    --------
    >>> from fishlib import case, intuition
    >>> table, _ = results.run_table(CONTROLLERS, progress=False)
    >>> variants = intuition.p_only_pi_pid(case(1))
    >>> all(claims(table, variants, intuition.pid_terms(variants["PID"])).values())
    True
    """
    closer = closer_reading(table)
    return {
        "the D term changes nothing: PI and PID coincide":
            variants["PI"].summary["rmse_pct"] == variants["PID"].summary["rmse_pct"],
        "the D term stays below 0.1, the I term above 1": terms.D.abs().max() < 0.1 < 1 < terms.I.abs().max(),
        "at ten fish the paper's RMSE is closer to the anti-windup PID's, its food to the printed one's":
            all(closer[(c, 10, "rmse_pct")] == "aw" and closer[(c, 10, "food_g")] == "printed"
                for c in ("Case 1", "Case 2", "Case 3")),
        "at 25 fish the other way round":
            closer[("Case 3", 25, "rmse_pct")] == "printed" and closer[("Case 3", 25, "food_g")] == "aw",
    }
