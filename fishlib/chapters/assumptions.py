"""The assumptions chapter's numbers and tables: each reading, what the other one changes, the causes of the deviations.

The measurements are :mod:`fishlib.assumptions`' and :mod:`fishlib.evidence`'; this module
turns them into what ``book/assumptions.ipynb`` shows (tables with human headers) and cites
(:func:`numbers` and its parts, one dict of glue values).
"""
from __future__ import annotations

import numpy as np
import pandas as pd

#: Human headers with units for the columns of the chapter's tables.
HEADERS = {"rmse_pct": "RMSE [%]", "food_g": "food [g]", "final_weight_g": "final weight [g]",
           "first f = 1 stretch ends": "f = 1 until day", "n_fish": "fish", "DO_mg_L": "DO [mg/L]",
           "T_amp_degC": "swing A [°C]", "E_kcal_per_g": "E [kcal/g]", "value": "value",
           "sigma (DO_min=0.3, DO_crit=1)": "σ (DO_min = 0.3, DO_crit = 1 mg/L)",
           "sigma as printed (DO_min=1, DO_crit=0.3)": "σ as printed (DO_min = 1, DO_crit = 0.3 mg/L)"}
#: Columns whose values are whole numbers (days, fish, deaths), printed without decimals.
INTEGERS = ("first f = 1 stretch ends", "first day f < 1", "n_fish", "floor", "round", "accumulate",
            "deaths_floor", "deaths_accumulate")


def display(frame: pd.DataFrame, uuid: str, decimals: int = 2):
    """A chapter table: human headers (:data:`HEADERS`), whole numbers as integers, the rest with ``decimals``.

    Parameters
    ----------
    frame : DataFrame
        The table to show; numeric columns are formatted, the others shown as they are.
    uuid : str
        The table's HTML id (unique on the page), passed to :func:`fishlib.style.table`.
    decimals : int, optional
        Decimals of the non-integer numeric columns, 0 to 10 (default 2).

    Examples
    --------
    >>> df = pd.DataFrame({"T_amp_degC": [4.321], "first day f < 1": [135.0]})
    >>> html = display(df, "demo").to_html()
    >>> "swing A [°C]" in html and "4.32" in html and ">135<" in html
    True
    """
    from ..checks import check_int
    from ..style import table

    decimals = check_int("decimals", decimals, 0, 10)
    fmt = {c: ("int" if c in INTEGERS else f"d{decimals}")
           for c in frame.columns if pd.api.types.is_numeric_dtype(frame[c]) and not pd.api.types.is_bool_dtype(frame[c])}
    return table(frame, uuid, columns=fmt, headers={c: HEADERS[c] for c in frame.columns if c in HEADERS})


def effect_numbers(effects: pd.DataFrame) -> dict:
    """What the text reads off :func:`fishlib.assumptions.season_effects` (one season per reading).

    Parameters
    ----------
    effects : DataFrame
        :func:`fishlib.assumptions.season_effects`: one row a reading (index column ``reading``).

    Examples
    --------
    >>> from fishlib import assumptions
    >>> x = effect_numbers(assumptions.season_effects())  # doctest: +SKIP
    >>> x["as_yang_switch"]  # doctest: +SKIP
    92
    """
    from ..model import mortality
    from ..params import Params
    from ..scenarios import case

    e = effects.set_index("reading")
    ref = e.loc["the book's readings"]
    yang = e.loc["Yang (1998): 15 and 41 degC"]
    uia2 = case(2).UIA
    return {"as_ref_rmse": float(ref["rmse_pct"]), "as_yang_rmse": float(yang["rmse_pct"]),
            "as_yang_switch": int(yang["first f = 1 stretch ends"]),
            "as_k1_frac_pct": float(100 * mortality(0.04, Params.for_cases())),  # k1 (%/day) read as a fraction
            "as_k1_frac_weight": float(e.loc["k1 read as a fraction (k1 = 100 x ours)", "final_weight_g"]),
            "as_dead_only_food_pct": float(100 * (1 - e.loc["only dead fish remove biomass", "food_g"] / ref["food_g"])),
            "as_per_capita_max_rmse": float(e.loc[e.index.str.startswith("per-capita"), "rmse_pct"].max()),
            "as_case2_uia_min": float(uia2.min()), "as_case2_uia_max": float(uia2.max())}


def _plain(values: dict) -> dict:
    # numpy scalars as plain numbers, so that {glue:text} can format them
    return {k: (v.item() if isinstance(v, np.generic) else v) for k, v in values.items()}


def rules_numbers(rules: pd.DataFrame) -> dict:
    """The deaths rules: the spike windows, the toxic season, and what accumulate changes in Tables 1-3.

    ``rules`` is :func:`fishlib.assumptions.deaths_rule_tables`.

    Parameters
    ----------
    rules : DataFrame
        :func:`fishlib.assumptions.deaths_rule_tables`: Tables 1-3's runs under the floor and accumulate deaths rules.

    Examples
    --------
    >>> from fishlib import assumptions
    >>> rules_numbers(assumptions.deaths_rule_tables())["toxic_day1"]  # doctest: +SKIP
    9
    """
    from .. import assumptions, model, scenarios, simulate
    from ..controllers import BangBang
    from ..params import Params
    from ..scenarios import case

    acc = Params.for_cases(deaths_rule="accumulate")
    lo, hi = scenarios.spike_k1_window(params=acc)
    flo, fhi = scenarios.spike_k1_window()
    acc18 = {n: assumptions.death_days(3, n, acc).count(scenarios.SPIKE_DAY) for n in (10, 25)}
    c1 = case(1)
    toxic = simulate(c1.replace(UIA=np.full(c1.n_days, 1.4)), BangBang()).trajectory
    row = rules.set_index(["table", "case", "controller", "n_fish"]).sort_index()
    bb1, ql1 = row.loc[(2, "Case 1", "Bang-bang", 10)], row.loc[(2, "Case 1", "Q-learning", 10)]
    bb2 = row.loc[(2, "Case 2", "Bang-bang", 10)]
    mpc2 = row.loc[(3, "Case 3", "MPC2")]
    return _plain(dict(
        spike_lo=lo, spike_hi=hi, floor_lo=flo, floor_hi=fhi, spike_k1=scenarios.SPIKE_K1,
        spike_uia=model.uia_for_mortality(scenarios.SPIKE_K1), acc18_10=acc18[10], acc18_25=acc18[25],
        acc_spike_k1=assumptions.ACCUMULATE_SPIKE_K1,
        acc_spike_uia=model.uia_for_mortality(assumptions.ACCUMULATE_SPIKE_K1),
        case1_day=assumptions.death_days(1, 10, acc)[0],
        toxic_day1=int(toxic["deaths"].iloc[0]), toxic_last_day=int(toxic.loc[toxic.deaths > 0, "day"].iloc[-1]),
        bb1_food_floor=bb1["food_g_floor"], bb1_food_acc=bb1["food_g_accumulate"], bb2_food_floor=bb2["food_g_floor"],
        bb1_rmse_floor=bb1["rmse_pct_floor"], bb1_rmse_acc=bb1["rmse_pct_accumulate"],
        ql1_rmse_floor=ql1["rmse_pct_floor"], ql1_rmse_acc=ql1["rmse_pct_accumulate"],
        mpc2_deaths_10=int(mpc2.loc[10, "deaths_accumulate"]), mpc2_deaths_25=int(mpc2.loc[25, "deaths_accumulate"]),
        **assumptions.deaths_rule_effect(rules)))


def rules_display(rules: pd.DataFrame):
    """Tables 2-3's closed-loop runs under both deaths rules, for the page.

    Parameters
    ----------
    rules : DataFrame
        :func:`fishlib.assumptions.deaths_rule_tables`; only its rows with ``table`` > 1 are shown.

    Examples
    --------
    >>> rules = pd.DataFrame({"table": [1, 2], "case": ["Maximum case", "Case 1"], "controller": ["open loop", "PID"],
    ...                       "n_fish": [10, 10], "deaths_floor": [0, 0], "deaths_accumulate": [0, 1],
    ...                       "rmse_pct_floor": [None, 26.02], "rmse_pct_accumulate": [None, 26.3],
    ...                       "food_g_floor": [None, 3154.8], "food_g_accumulate": [None, 3100.0]})
    >>> html = rules_display(rules).to_html()
    >>> "3,154.8" in html and "Maximum" not in html  # Table 1's open-loop rows are left out
    True
    """
    from ..style import table

    view = rules[rules.table > 1][["case", "controller", "n_fish", "deaths_floor", "deaths_accumulate",
                                   "rmse_pct_floor", "rmse_pct_accumulate", "food_g_floor", "food_g_accumulate"]]
    view.columns = ["case", "controller", "fish", "deaths (floor)", "deaths (acc.)", "RMSE [%] (floor)",
                    "RMSE [%] (acc.)", "food [g] (floor)", "food [g] (acc.)"]
    view = view.assign(case=view["case"].str.replace("Case ", ""))  # short cells: the column says "case"
    fmt = {c: "int" if c.startswith(("deaths", "fish")) else "d1" for c in view.columns[2:]}
    return table(view, "assumptions_rules", columns=fmt)


def deviation_numbers(rules: pd.DataFrame) -> dict:
    """The causes of the deviations from the paper: PID windup, the ration, ρ, a wider spike, other profiles, MPC².

    Runs the PID chapter's seasons and MPC²'s (cheap, or cached) and reads ``rules``
    (:func:`fishlib.assumptions.deaths_rule_tables`) for Q-learning's and bang-bang's seasons.

    Parameters
    ----------
    rules : DataFrame
        :func:`fishlib.assumptions.deaths_rule_tables`, read for Q-learning's seasons.

    Examples
    --------
    >>> deviation_numbers(rules)["as_pid25_dev"]  # doctest: +SKIP
    """
    from .. import evidence as ev
    from ..controllers import MPC2, PID, BangBang
    from ..params import Params
    from ..results import FLAG_ABOVE, first_cut_day, paper_table, run_table

    out = {"as_flag_pct": 100 * FLAG_ABOVE}
    p2, p3 = paper_table(2).set_index(["case", "controller", "n_fish"]), paper_table(3).set_index("n_fish")
    p25 = p2.xs(25, level="n_fish").query("controller != 'Q-learning'")["rmse_pct"]
    out.update(as_paper_rmse25_min=p25.min(), as_paper_rmse25_max=p25.max())
    # the PID chapter's runs: printed PID, clamping anti-windup, bang-bang
    pid, pid_res = run_table({"PID": PID, "PID (anti-windup)": lambda: PID(anti_windup="clamping"), "Bang-bang": BangBang},
                             progress=False)
    pt = pid.set_index(["case", "controller", "n_fish"])
    paper_pid25 = p2.loc[("Case 3", "PID", 25), "food_g"]
    out.update(as_pid25_food=pt.loc[("Case 3", "PID", 25), "food_g"],
               as_pid25_dev=100 * (pt.loc[("Case 3", "PID", 25), "food_g"] / paper_pid25 - 1),
               as_pidaw25_food=pt.loc[("Case 3", "PID (anti-windup)", 25), "food_g"],
               as_pidaw25_dev=100 * abs(pt.loc[("Case 3", "PID (anti-windup)", 25), "food_g"] / paper_pid25 - 1),
               as_windup_points=pt.loc[("Case 1", "PID", 10), "rmse_pct"] - pt.loc[("Case 1", "PID (anti-windup)", 10), "rmse_pct"])
    # the ration: R enters only the food metric (R = 0.03 of the authors' code)
    ratio = ev.ration_effect({k: r for k, r in pid_res.items() if k[1] == "Bang-bang"})["ratio"].mean()
    ql = rules[rules.controller == "Q-learning"]
    pql = paper_table(2).query("controller == 'Q-learning'")
    ql10 = ql[ql.n_fish == 10]["rmse_pct_floor"]
    out.update(as_R_ratio=ratio, as_ql_R03_min=ratio * ql["food_g_floor"].min(), as_ql_R03_max=ratio * ql["food_g_floor"].max(),
               as_paper_ql_food_min=pql["food_g"].min(), as_paper_ql_food_max=pql["food_g"].max(),
               as_paper_ql_rmse_min=pql["rmse_pct"].min(), as_paper_ql_rmse_max=pql["rmse_pct"].max(),
               as_ql_rmse10_min=ql10.min(), as_ql_rmse10_max=ql10.max(),
               as_ql_rmse25=ql[ql.n_fish == 25]["rmse_pct_floor"].iloc[0])
    # MPC1's saving in the paper, and the paper's bang-bang food in Case 2 against Case 1
    bb_c1 = p2.loc[("Case 1", "Bang-bang", 10), "food_g"]
    out.update(as_paper_mpc1_saving=100 * (1 - p2.loc[("Case 1", "MPC1", 10), "food_g"] / bb_c1),
               as_paper_bb_c2_c1=100 * (p2.loc[("Case 2", "Bang-bang", 10), "food_g"] / bb_c1 - 1))
    # rho matching Table 1's maximum case, and what it does to Table 1's other rows
    rho = ev.rho_for_table1_maximum()
    t1 = ev.table1_readings({"rho": (Params().replace(rho=rho), None)}).set_index("case")
    out.update(as_rho=rho, as_rho_f_drop=100 * (1 - t1.loc["Time-varying f", "rho"] / t1.loc["Time-varying f", "paper"]),
               as_rho_do_drop=100 * (1 - t1.loc["Time-varying DO", "rho"] / t1.loc["Time-varying DO", "paper"]))
    # a wider Case 3 spike: +-8 days at 0.48 mg/L (one setting of the authors'-code chapter's table)
    spike = ev.spike_table(widths=(17,), heights=(0.48,)).set_index("n_fish")
    out.update(as_spike_half=17 // 2, as_spike_height=0.48)
    for n in (10, 25):
        out[f"as_spike_d{n}"], out[f"as_spike_rmse{n}"] = int(spike.loc[n, "deaths"]), spike.loc[n, "rmse_pct"]
    # bang-bang over temperature profiles of other periods with the same switch (+-5 days of day 135)
    prof = ev.profile_range()
    c1 = prof[(prof.case == "Case 1") & ((prof.switch_day - 135).abs() <= 5)]
    out.update(as_prof_food_min=c1["food_g"].min(), as_prof_food_max=c1["food_g"].max(),
               as_prof_rmse_min=c1["rmse_pct"].min(), as_prof_rmse_max=c1["rmse_pct"].max())
    # MPC2: the first day it feeds f < 1, and its food against the paper's
    t3, res3 = run_table({"MPC2": MPC2}, runs=((3, 10), (3, 25)), progress=False)
    for n in (10, 25):
        out[f"as_mpc2_cut{n}"] = first_cut_day(res3[("Case 3", "MPC2", n)])
    out["as_mpc2_food_dev"] = 100 * abs(t3.set_index("n_fish").loc[10, "food_g"] / p3.loc[10, "food_g"] - 1)
    return _plain(out)


def calibrated_numbers() -> dict:
    """The calibrated preset: its catabolism exponent, full-ration weights, feed energy, the starvation losses.

    Examples
    --------
    >>> calibrated_numbers()["as_feed_kcal"]  # doctest: +SKIP
    """
    from .. import calibration, physiology, results, simulate
    from ..controllers import Constant
    from ..params import Params
    from ..scenarios import CASE_WATER, case

    pcal = Params.calibrated()
    book = results.book_tables()   # the results chapter's tables (cached): every calibrated season
    return _plain({"as_cal_n": pcal.n, "as_cal_full": calibration.full_ration_final_weight(CASE_WATER, pcal),
                   "as_single_full": calibration.full_ration_final_weight(CASE_WATER, Params.single_fit()),
                   "as_feed_kcal": physiology.FEED_ENERGY_KCAL_G, "as_survived_loss": 100 * physiology.SURVIVED_LOSS,
                   "as_peak_loss_tables": 100 * pd.concat([book["cal2"], book["cal3"]])["loss_from_peak"].max(),
                   "as_peak_loss_fasted": 100 * simulate(case(1, params=pcal), Constant(0.0)).summary["loss_from_peak"]})
