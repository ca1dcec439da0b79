"""The results chapter's numbers and tables: Tables 1–3 beside the paper, on the calibrated model, the verdicts.

Each function returns what one part of ``book/results.ipynb`` shows or cites; the tables
come from :func:`fishlib.results.book_tables` (computed once per build and cached).
"""
from __future__ import annotations

import pandas as pd

#: Food of bang-bang, PID and MPC² counts as agreeing with the paper within this relative deviation.
FOOD_TOL = 0.15
_KEYS = ["case", "controller", "n_fish"]
#: The table sets the verdicts are computed on, in the order they are shown.
SOURCES = ("paper", "repro", "calib")


def at(df: pd.DataFrame, case: str, controller: str, n_fish: int, metric: str) -> float:
    """One cell of a Table 2/3-shaped frame: ``metric`` of ``controller`` in ``case`` with ``n_fish`` fish.

    Parameters
    ----------
    df : DataFrame
        A Table 2/3-shaped frame (columns case, controller, n_fish and the metrics), ours or the paper's.
    case, controller : str
        The row's case (``"Case 1"``) and controller (``"MPC1"``).
    n_fish : int
        The row's number of fish (10 or 25).
    metric : str
        The column (``"rmse_pct"``, ``"food_g"``, ``"deaths"``, ...).

    Examples
    --------
    >>> from fishlib.results import paper_table
    >>> at(paper_table(2), "Case 1", "MPC1", 10, "food_g")
    2871.9
    """
    rows = df[(df.case == case) & (df.controller == controller) & (df.n_fish == n_fish)]
    if len(rows) != 1:
        raise ValueError(f"the table must have one row for ({case!r}, {controller!r}, {n_fish}), got {len(rows)}")
    return float(rows[metric].iloc[0])


def table1_display(table1: pd.DataFrame):
    """Table 1 beside the paper for the page: one decimal, the paper's small weights to two significant digits.

    Parameters
    ----------
    table1 : DataFrame
        :func:`fishlib.results.beside_paper` of Table 1 (two-level columns: weight [g] with ours, the paper's, dev).

    Examples
    --------
    >>> from fishlib.results import paper_table
    >>> from fishlib.results import beside_paper
    >>> "0.066" in table1_display(beside_paper(paper_table(1), table=1)).to_html()  # the paper's UIA row
    True
    """
    from ..results import narrow
    from ..style import number_format

    st = narrow(table1, digits=1)
    weights = [c for c in st.data.columns if c[0] == "weight [g]" and c[1] != "dev"]
    return st.format(number_format("d1s2"), subset=weights)


def numbers(tables: dict, table2: pd.DataFrame, table3: pd.DataFrame) -> dict:
    """The numbers of "What agrees and what does not", from the reproduction's Tables 2-3 and the paper's.

    ``tables`` is :func:`fishlib.results.book_tables`; ``table2`` and ``table3`` are its
    ``table2``/``table3``.

    Parameters
    ----------
    tables : dict
        :func:`fishlib.results.book_tables` (its ``"mpc2_first_cut"``: n_fish -> MPC²'s first day with f < 1).
    table2, table3 : DataFrame
        The reproduction's Tables 2 and 3 (``tables["table2"]``, ``tables["table3"]``).

    Examples
    --------
    >>> from fishlib.results import paper_table
    >>> x = numbers({"mpc2_first_cut": {10: 84, 25: 165}}, paper_table(2), paper_table(3))  # the paper against itself
    >>> x["rs_deaths_agree"], x["rs_deaths_n"], x["rs_food_far"], x["rs_mpc2_cut10"]
    (12, 12, 'none', 84)
    """
    from ..evidence import CODE_RL
    from ..params import Params
    from ..results import FLAG_ABOVE, TABLE2_RUNS, paper_table

    t23 = pd.concat([table2, table3], ignore_index=True)
    paper23 = pd.concat([paper_table(2), paper_table(3)], ignore_index=True)
    both = t23.merge(paper23, on=_KEYS, suffixes=("", "_paper"))
    out = {"rs_flag": 100 * FLAG_ABOVE, "rs_R": 100 * Params().R, "rs_food_tol": 100 * FOOD_TOL,
           "rs_code_R": 100 * CODE_RL["R"]}
    # deaths of the feeding-only controllers, whose deaths do not depend on the policy
    classic = both[both.controller.isin(["Bang-bang", "PID", "MPC1"])]
    out["rs_deaths_agree"] = int((classic.deaths == classic.deaths_paper).sum())
    out["rs_deaths_n"] = len(classic)
    out["rs_ql_deaths10"] = int(at(t23, "Case 3", "Q-learning", 10, "deaths"))
    out["rs_ql_deaths25"] = int(at(t23, "Case 3", "Q-learning", 25, "deaths"))
    # food of bang-bang, PID and MPC2 against the paper
    fb = both[both.controller.isin(["Bang-bang", "PID", "MPC2"])].copy()
    fb["dev"] = fb.food_g / fb.food_g_paper - 1
    far = fb[fb.dev.abs() > FOOD_TOL]
    out["rs_food_within"] = int((fb.dev.abs() <= FOOD_TOL).sum())
    out["rs_food_n"] = len(fb)
    out["rs_food_far"] = "; ".join(f"{r.controller}, {r.case}, {r.n_fish} fish ({100 * r.dev:+.1f} %)"
                                   for r in far.itertuples()) or "none"
    # MPC1's food saving against bang-bang, per Case (10 fish), ours and the paper's
    saves = {}
    for src, df in (("ours", t23), ("paper", paper23)):
        for k in (1, 2, 3):
            saves[src, k] = 1 - at(df, f"Case {k}", "MPC1", 10, "food_g") / at(df, f"Case {k}", "Bang-bang", 10, "food_g")
            out[f"rs_mpc1_save{k}_{src}"] = 100 * saves[src, k]
    out["rs_mpc1_save_lo"] = 100 * min(saves["ours", k] for k in (1, 2, 3))
    out["rs_mpc1_save_hi"] = 100 * max(saves["ours", k] for k in (1, 2, 3))
    # Q-learning's food against the paper's, at our ration and at the authors' 3 % (R enters only the food metric)
    ql = both[both.controller == "Q-learning"]
    ratio, at3 = ql.food_g / ql.food_g_paper, ql.food_g * CODE_RL["R"] / Params().R
    out.update(rs_ql_ratio_lo=float(ratio.min()), rs_ql_ratio_hi=float(ratio.max()),
               rs_ql_food3_lo=float(at3.min()), rs_ql_food3_hi=float(at3.max()),
               rs_ql_paper_food_lo=float(ql.food_g_paper.min()), rs_ql_paper_food_hi=float(ql.food_g_paper.max()),
               rs_ql_ratio3_lo=float((at3 / ql.food_g_paper).min()), rs_ql_ratio3_hi=float((at3 / ql.food_g_paper).max()))
    # how close Q-learning comes to bang-bang
    gap = {(c, n): abs(at(t23, f"Case {c}", "Q-learning", n, "rmse_pct") - at(t23, f"Case {c}", "Bang-bang", n, "rmse_pct"))
           for c, n in TABLE2_RUNS}
    out["rs_ql_gap12"] = max(gap[1, 10], gap[2, 10])
    out["rs_ql_gap3"] = max(gap[3, 10], gap[3, 25])
    ql10 = ql[ql.n_fish == 10]
    out["rs_ql_paper_rmse_lo"], out["rs_ql_paper_rmse_hi"] = float(ql10.rmse_pct_paper.min()), float(ql10.rmse_pct_paper.max())
    # MPC2 at ten fish, and when it first feeds less than the full ration
    out["rs_mpc2_rmse"] = at(t23, "Case 3", "MPC2", 10, "rmse_pct")
    out["rs_mpc2_rmse_paper"] = at(paper23, "Case 3", "MPC2", 10, "rmse_pct")
    out["rs_mpc2_food_dev"] = 100 * abs(at(t23, "Case 3", "MPC2", 10, "food_g") / at(paper23, "Case 3", "MPC2", 10, "food_g") - 1)
    out["rs_mpc2_cut10"], out["rs_mpc2_cut25"] = tables["mpc2_first_cut"][10], tables["mpc2_first_cut"][25]
    # RMSE at 25 fish against the paper's, per controller
    r25 = both[both.n_fish == 25].set_index("controller")
    dev25 = 100 * (r25.rmse_pct / r25.rmse_pct_paper - 1)
    for name, tag in (("Bang-bang", "bb"), ("PID", "pid"), ("MPC1", "mpc1"), ("Q-learning", "ql"), ("MPC2", "mpc2")):
        out[f"rs_dev25_{tag}"] = float(dev25[name])
    return out


def calibrated_feed(tables: dict) -> pd.DataFrame:
    """Food as the paper counts it, feed in grams and the FCR, per run, on the calibrated model.

    Parameters
    ----------
    tables : dict
        :func:`fishlib.results.book_tables` (its ``"cal2"`` and ``"cal3"``: Tables 2-3 on the calibrated model).

    Examples
    --------
    >>> t = pd.DataFrame({"case": ["Case 1"], "controller": ["Bang-bang"], "n_fish": [10], "food_g": [6793.9],
    ...                   "feed_g": [1069.5], "fcr": [2.68], "rmse_pct": [8.4]})
    >>> calibrated_feed({"cal2": t, "cal3": t.iloc[:0]}).columns.tolist()
    ['case', 'controller', 'n_fish', 'food_g', 'feed_g', 'fcr']
    """
    return pd.concat([tables["cal2"], tables["cal3"]], ignore_index=True)[_KEYS + ["food_g", "feed_g", "fcr"]]


def feed_display(feed: pd.DataFrame):
    """:func:`calibrated_feed` for the page: human headers with units, integers as integers.

    Parameters
    ----------
    feed : DataFrame
        :func:`calibrated_feed`.

    Examples
    --------
    >>> t = pd.DataFrame({"case": ["Case 1"], "controller": ["Bang-bang"], "n_fish": [10], "food_g": [6793.87],
    ...                   "feed_g": [1069.5], "fcr": [2.684]})
    >>> html = feed_display(t).to_html()
    >>> "6,793.9" in html and "2.68" in html and "FCR" in html
    True
    """
    from ..style import table

    shown = feed.rename(columns={"n_fish": "fish", "food_g": "food R f w [g]", "feed_g": "feed [g]", "fcr": "FCR"})
    return table(shown, "rc-feed", columns={"food R f w [g]": "d1", "feed [g]": "d1", "FCR": "d2"})


def calibrated_numbers() -> dict:
    """The calibrated model in the Cases' water: full-ration weights, the single fit's tuned swing, the first cut.

    Examples
    --------
    >>> calibrated_numbers()["rc_first"]  # doctest: +SKIP
    146
    """
    from .. import calibration
    from ..params import Params
    from ..results import calibrated_water
    from ..scenarios import CASE_WATER

    pcal, psingle = Params.calibrated(), Params.single_fit()
    return {"rc_amp_repro": CASE_WATER.T_amp,
            "rc_full": calibration.full_ration_final_weight(CASE_WATER, pcal),
            "rc_full_single": calibration.full_ration_final_weight(CASE_WATER, psingle),
            "rc_amp_single": calibrated_water(psingle, rule="reference").T_amp,
            "rc_first": calibration.first_reduced_feeding_day(CASE_WATER, params=pcal)}


def verdicts(tables: dict) -> dict[str, pd.DataFrame]:
    """:func:`fishlib.results.conclusions` on the paper's tables, the reproduction's and the calibrated model's.

    Parameters
    ----------
    tables : dict
        :func:`fishlib.results.book_tables` (its ``"table2"``, ``"table3"``, ``"cal2"`` and ``"cal3"``).

    Examples
    --------
    >>> from fishlib.results import paper_table
    >>> t2, t3 = paper_table(2), paper_table(3)
    >>> v = verdicts({"table2": t2, "table3": t3, "cal2": t2, "cal3": t3})
    >>> list(v), bool(v["paper"]["holds"].all())
    (['paper', 'repro', 'calib'], True)
    """
    from ..results import conclusions, paper_table

    sets = {"paper": (paper_table(2), paper_table(3)), "repro": (tables["table2"], tables["table3"]),
            "calib": (tables["cal2"], tables["cal3"])}
    return {src: conclusions(t2, t3) for src, (t2, t3) in sets.items()}


def verdict_frame(verdicts: dict[str, pd.DataFrame]) -> pd.DataFrame:
    """One row per conclusion: its value and whether it holds, on each table set (the regression check).

    Parameters
    ----------
    verdicts : dict
        Table set (:data:`SOURCES`) -> :func:`fishlib.results.conclusions` on it, as :func:`verdicts` gives.

    Examples
    --------
    >>> from fishlib.results import conclusions, paper_table
    >>> v = conclusions(paper_table(2), paper_table(3))
    >>> verdict_frame({"paper": v}).columns.tolist()
    ['conclusion', 'value paper', 'holds paper']
    """
    out = next(iter(verdicts.values()))[["conclusion"]].copy()
    for src, v in verdicts.items():
        out[f"value {src}"] = v["value"].round(3)
        out[f"holds {src}"] = v["holds"]
    return out


def conclusion_numbers(verdicts: dict[str, pd.DataFrame], tables: dict) -> dict:
    """The numbers of the verdict list: each conclusion's value per table set, whether it survives, the calibrated food.

    Parameters
    ----------
    verdicts : dict
        :func:`verdicts`: ``"paper"``, ``"repro"`` and ``"calib"`` -> their conclusions.
    tables : dict
        :func:`fishlib.results.book_tables` (its ``"cal2"`` and ``"cal3"`` are read).

    Examples
    --------
    >>> from fishlib.results import paper_table
    >>> t2, t3 = paper_table(2), paper_table(3)
    >>> tables = {"table2": t2, "table3": t3, "cal2": t2.assign(feed_g=1.0, fcr=2.0), "cal3": t3}
    >>> x = conclusion_numbers(verdicts(tables), tables)
    >>> x["rc_n_survive"], x["rc_n_conc"], x["rc_c0_verdict"]
    (7, 7, 'survives')
    """
    conc = verdict_frame(verdicts)
    survives = conc["holds paper"] & conc["holds calib"]
    out = {}
    for i, row in conc.iterrows():
        for src in SOURCES:
            out[f"rc_c{i}_{src}"] = float(row[f"value {src}"])
        out[f"rc_c{i}_verdict"] = "survives" if survives[i] else "does not survive"
    cal2, cal3 = tables["cal2"], tables["cal3"]
    rows = cal2.set_index(_KEYS)
    bb = rows.loc[("Case 1", "Bang-bang", 10)]
    out.update(rc_bb_food=float(bb.food_g), rc_bb_feed=float(bb.feed_g), rc_bb_fcr=float(bb.fcr),
               rc_mpc1_food=float(rows.loc[("Case 1", "MPC1", 10), "food_g"]),
               rc_mpc2_rmse=float(cal3["rmse_pct"].iloc[0]), rc_mpc2_food=float(cal3["food_g"].iloc[0]),
               rc_ff_rmse_lo=float(cal2["rmse_pct"].min()), rc_ff_rmse_hi=float(cal2["rmse_pct"].max()),
               rc_n_survive=int(survives.sum()), rc_n_conc=len(conc))
    return out
