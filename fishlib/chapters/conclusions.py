"""The conclusions chapter's numbers (book/conclusions.ipynb): every number its prose states.

Sections 1-3 read the results chapter's tables (:func:`fishlib.results.book_tables`, computed
once per build) and the authors'-code evidence (:mod:`fishlib.evidence`); the answer at the
top and section 4 read the robustness study (:func:`fishlib.robustness.headlines`).
"""
from __future__ import annotations

import pandas as pd

FEEDING_ONLY = ("Bang-bang", "PID", "MPC1", "Q-learning")


def at(t: pd.DataFrame, case: str, controller: str, n_fish: int, metric: str) -> float:
    """One cell of a results table: ``metric`` of ``controller`` in ``case`` with ``n_fish`` fish.

    Parameters
    ----------
    t : DataFrame
        A results table (columns case, controller, n_fish and the metrics).
    case, controller : str
        The row's case (``"Case 3"``) and controller (``"Bang-bang"``).
    n_fish : int
        The row's number of fish.
    metric : str
        The column.

    Examples
    --------
    >>> t = pd.DataFrame({"case": ["Case 1"], "controller": ["PID"], "n_fish": [10], "rmse_pct": [2.5]})
    >>> at(t, "Case 1", "PID", 10, "rmse_pct")
    2.5
    """
    from ..checks import check_int

    if not isinstance(t, pd.DataFrame):
        raise ValueError(f"t must be a results table (a DataFrame), got {type(t).__name__}")
    n_fish = check_int("n_fish", n_fish, 1)
    for name, v, col in (("case", case, "case"), ("controller", controller, "controller")):
        if not isinstance(v, str) or v not in set(t[col]):
            raise ValueError(f"{name} must be one of the table's {sorted(set(t[col]))}, got {v!r}")
    if not isinstance(metric, str) or metric not in t.columns:
        raise ValueError(f"metric must be a column of the table {list(t.columns)}, got {metric!r}")
    rows = t[(t["case"] == case) & (t["controller"] == controller) & (t["n_fish"] == n_fish)]
    if len(rows) != 1:
        raise ValueError(f"n_fish: the table has {len(rows)} rows for ({case!r}, {controller!r}, {n_fish}), not one")
    return float(rows[metric].iloc[0])


def tables() -> dict:
    """The chapter's tables: reproduction, calibrated and paper (Tables 2 and 3 together), and the verdicts.

    Examples
    --------
    >>> t = tables()  # doctest: +SKIP
    """
    from .. import results

    bt = results.book_tables()
    return {"repro": pd.concat([bt["table2"], bt["table3"]], ignore_index=True),
            "calib": pd.concat([bt["cal2"], bt["cal3"]], ignore_index=True),
            "paper": pd.concat([results.paper_table(2), results.paper_table(3)], ignore_index=True),
            "verdicts": {"paper": results.conclusions(results.paper_table(2), results.paper_table(3)),
                         "repro": results.conclusions(bt["table2"], bt["table3"]),
                         "calib": results.conclusions(bt["cal2"], bt["cal3"])}}


def numbers(t: dict | None = None) -> dict:
    """Glue name -> value for sections 1-3 (the paper's setting, the calibrated fish, the authors' code).

    ``t`` is :func:`tables`' dict (computed when None).

    Parameters
    ----------
    t : dict, optional
        :func:`tables`' dict (computed when None).

    Examples
    --------
    >>> n = numbers()  # doctest: +SKIP
    """
    import fishlib

    from .. import evidence as ev
    from .. import results
    from ..controllers import MPC2, BangBang
    from ..params import Params

    t = tables() if t is None else t
    repro, calib, paper, verdicts = t["repro"], t["calib"], t["paper"], t["verdicts"]

    def value(src, i):
        return float(verdicts[src]["value"].iloc[i])

    out = {}
    c3 = repro[(repro.case == "Case 3") & (repro.n_fish == 10)].set_index("controller")
    best_ff = c3.loc[list(FEEDING_ONLY), "rmse_pct"].idxmin()
    out.update(cc_mpc2_rmse=c3.loc["MPC2", "rmse_pct"], cc_best_ff_rmse=c3.loc[best_ff, "rmse_pct"],
               cc_best_ff_name=best_ff, cc_mpc2_ratio=value("repro", 2), cc_mpc2_ratio_paper=value("paper", 2),
               cc_mpc2_deaths=int(value("repro", 4)),
               cc_ff_deaths10=int(min(at(repro, "Case 3", x, 10, "deaths") for x in ("Bang-bang", "PID", "MPC1"))),
               cc_ff_deaths25=int(min(at(repro, "Case 3", x, 25, "deaths") for x in ("Bang-bang", "PID", "MPC1"))),
               cc_mpc2_save=value("repro", 0), cc_mpc2_save_paper=value("paper", 0),
               cc_mpc1_save=value("repro", 1), cc_mpc1_save_paper=value("paper", 1),
               cc_mpc1_ratio=value("repro", 3), cc_mpc1_ratio_paper=value("paper", 3),
               cc_ql_food=value("repro", 5), cc_ql_food_paper=value("paper", 5),
               cc_ql_gap=max(abs(at(repro, f"Case {k}", "Q-learning", n, "rmse_pct")
                                 - at(repro, f"Case {k}", "Bang-bang", n, "rmse_pct")) for k, n in results.TABLE2_RUNS),
               cc_pid_rmse=at(repro, "Case 1", "PID", 10, "rmse_pct"),
               cc_bb_rmse=at(repro, "Case 1", "Bang-bang", 10, "rmse_pct"),
               cc_rmse25=value("repro", 6), cc_rmse25_calib=value("calib", 6))
    # section 2: the calibrated fish
    cal3 = calib[(calib.case == "Case 3") & (calib.n_fish == 10)].set_index("controller")
    cal_ff = calib[calib.controller.isin(FEEDING_ONLY)]
    surv = verdicts["paper"]["holds"] & verdicts["calib"]["holds"]
    names = verdicts["paper"]["conclusion"].str.replace(r" \(.*\)$", "", regex=True)
    out.update(cc_cal_ff_lo=cal_ff.rmse_pct.min(), cc_cal_ff_hi=cal_ff.rmse_pct.max(),
               cc_cal_mpc2_rmse=cal3.loc["MPC2", "rmse_pct"], cc_cal_bb_food=cal3.loc["Bang-bang", "food_g"],
               cc_cal_bb_feed=cal3.loc["Bang-bang", "feed_g"], cc_cal_bb_fcr=cal3.loc["Bang-bang", "fcr"],
               cc_repro_bb_food=c3.loc["Bang-bang", "food_g"], cc_cal_mpc2_save=value("calib", 0),
               cc_cal_mpc1_save=value("calib", 1), cc_cal_mpc2_ratio=value("calib", 2),
               cc_cal_mpc1_ratio=value("calib", 3), cc_cal_ql_food=value("calib", 5),
               cc_n_survive=int(surv.sum()), cc_n_conc=int(len(surv)), cc_survive="; ".join(names[surv]),
               cc_fail="; ".join(names[~surv]))
    # section 3: the authors' code
    cases = Params.for_cases()
    code = ev.code_growth_params(cases)              # h = 1, sigma = v = 1; mortality unchanged
    scale = ev.CODE_RL["R"] / Params().R             # R enters only the food metric
    bb_food = [at(repro, f"Case {k}", "Bang-bang", 10, "food_g") for k in (1, 2, 3)]
    ql_paper = [at(paper, f"Case {k}", "Q-learning", 10, "food_g") for k in (1, 2, 3)]
    pen = ev.qlearning_penalty()
    rho = ev.rho_for_table1_maximum()
    out.update(cc_code_bb_rmse=fishlib.simulate(fishlib.case(1, params=code), BangBang()).summary["rmse_pct"],
               cc_code_mpc2_rmse=fishlib.simulate(fishlib.case(3, params=code), MPC2()).summary["rmse_pct"],
               cc_paper_mpc2_rmse=at(paper, "Case 3", "MPC2", 10, "rmse_pct"),
               cc_repro_mpc2_rmse=c3.loc["MPC2", "rmse_pct"], cc_code_R=100 * ev.CODE_RL["R"], cc_R=100 * Params().R,
               cc_scale=scale, cc_bb_food3_lo=scale * min(bb_food), cc_bb_food3_hi=scale * max(bb_food),
               cc_ql_paper_lo=min(ql_paper), cc_ql_paper_hi=max(ql_paper),
               cc_r3_lo=min(scale * b / q for b, q in zip(bb_food, ql_paper)),
               cc_r3_hi=max(scale * b / q for b, q in zip(bb_food, ql_paper)),
               cc_r10_lo=min(b / q for b, q in zip(bb_food, ql_paper)),
               cc_r10_hi=max(b / q for b, q in zip(bb_food, ql_paper)),
               cc_break_book=pen["break_even_error_pct"].iloc[0], cc_break_code=pen["break_even_error_pct"].iloc[1],
               cc_code_lam=ev.CODE_RL["lam"], cc_rho=rho,
               cc_rho_bb_rmse=fishlib.simulate(fishlib.case(1, params=cases.replace(rho=rho)),
                                               BangBang()).summary["rmse_pct"])
    return {k: (v if isinstance(v, (int, str)) else float(v)) for k, v in out.items()}


def weighing_sentences(h: dict) -> tuple[str, str]:
    """What the robustness study says of a model under noisy weighing, as the answer's sentence and a short one.

    Read from :func:`fishlib.robustness.headlines`' ``mpc1_vs_bb_nw`` (MPC1 minus bang-bang,
    noisy weighing, with its 95 % interval): a model that predicts between samples "earns
    its place" only if the interval lies below zero.

    Parameters
    ----------
    h : dict
        :func:`fishlib.robustness.headlines`' numbers, or at least its three ``mpc1_vs_bb_nw`` keys.

    Examples
    --------
    >>> weighing_sentences({"mpc1_vs_bb_nw": -0.8, "mpc1_vs_bb_nw_lo": -1.1, "mpc1_vs_bb_nw_hi": -0.5})[1]
    'a model that predicts the growth between samples wins back 0.80 of them (MPC¹ against bang-bang).'
    >>> weighing_sentences({"mpc1_vs_bb_nw": 0.02, "mpc1_vs_bb_nw_lo": -0.3, "mpc1_vs_bb_nw_hi": 0.3})[1][:34]
    'predicting the growth between samp'
    """
    import math

    keys = ("mpc1_vs_bb_nw", "mpc1_vs_bb_nw_lo", "mpc1_vs_bb_nw_hi")
    if not isinstance(h, dict) or set(h) != set(keys) and not set(keys) <= set(h):
        raise ValueError(f"h must be headlines' dict, with the keys {keys}, got {h!r:.80}")
    extra = set(h) - set(keys)
    if extra and not {"best_me", "weigh_MPC1"} & set(h):   # a full headlines dict has many more keys
        raise ValueError(f"h must be headlines' dict: unknown keys {sorted(extra)}")
    try:
        d, lo, hi = (float(h[k]) for k in keys)
    except (TypeError, ValueError):
        raise ValueError(f"h's {keys} must be numbers, got {[h[k] for k in keys]!r}") from None
    if not all(math.isfinite(x) for x in (d, lo, hi)):
        raise ValueError(f"h's {keys} must be finite (an interval over at least 2 pairs), got {(d, lo, hi)}")
    ci = f"[{lo:+.2f}, {hi:+.2f}]"
    if hi < 0:
        long = (f"A model that predicts the growth between samples wins back part of it: MPC¹ tracks "
                f"{-d:.2f} points better than bang-bang, which holds the last sample ({ci}).")
        short = f"a model that predicts the growth between samples wins back {-d:.2f} of them (MPC¹ against bang-bang)."
    elif lo > 0:
        long = (f"Predicting the growth between samples does not help here: MPC¹ tracks {d:.2f} points worse "
                f"than bang-bang, which holds the last sample ({ci}).")
        short = f"predicting the growth between samples (MPC¹) does not help: {d:+.2f} points against bang-bang {ci}."
    else:
        long = (f"Predicting the growth between samples buys nothing measurable: MPC¹ against bang-bang, which "
                f"holds the last sample, {d:+.2f} points {ci}.")
        short = f"predicting the growth between samples (MPC¹) buys nothing measurable against bang-bang: {d:+.2f} points {ci}."
    return long, short


def robustness_numbers(study: pd.DataFrame) -> dict:
    """Glue name -> text for the answer and section 4: the robustness study's headlines, prefixed ``rb_``.

    :func:`fishlib.robustness.headline_texts` of the committed ``study``, plus ``rb_n_plants``,
    ``rb_weigh_lo``/``rb_weigh_hi`` (the smallest and largest cost of noisy weighing over the
    feedback controllers of the whole study, Q-learning trained on the nominal plant left out:
    it starts from a worse place), and the weighing sentences (:func:`weighing_sentences`).

    Parameters
    ----------
    study : DataFrame
        The committed robustness study (:data:`fishlib.robustness.STUDY_PATH`).

    Examples
    --------
    >>> from fishlib.robustness import STUDY_PATH
    >>> from fishlib.sweep import load_study
    >>> n = robustness_numbers(load_study(STUDY_PATH))  # doctest: +SKIP
    """
    from .. import robustness as rb

    h = rb.headlines(study)
    out = {f"rb_{k}": v for k, v in rb.headline_texts(h).items()}
    weigh = [h[f"weigh_{c}"] for c in ("bang-bang", "PID", "MPC1", "MPC1 adaptive", "Q-learning DR")]
    out["rb_weigh_lo"], out["rb_weigh_hi"] = f"{min(weigh):.1f}", f"{max(weigh):.1f}"
    out["rb_n_plants"] = f"{study[study.distribution == 'calibration'].plant.nunique()}"
    out["rb_model_weighing"], out["rb_model_weighing_short"] = weighing_sentences(h)
    return out


def farmer_numbers(study: pd.DataFrame) -> dict:
    """Glue name -> text for the farmer's answer: the farmer's study's paired profits against MPC1.

    ``fm_eco_nw`` (+ ``_ci``): the economic MPC's profit minus MPC1's under noisy weighing
    (THB for the pond's 10 fish); ``fm_eco_deb``: the same on the DEB fish; ``fm_open_nw``: the
    open loop's; ``fm_mpc1_nw``: MPC1's mean profit there.

    Parameters
    ----------
    study : DataFrame
        The committed farmer's study (:data:`fishlib.farmer.STUDY_PATH`).

    Examples
    --------
    >>> from fishlib import farmer
    >>> from fishlib.sweep import load_study
    >>> n = farmer_numbers(load_study(farmer.STUDY_PATH))  # doctest: +SKIP
    """
    from .. import farmer
    from ..robustness import interval_text

    if not isinstance(study, pd.DataFrame):
        raise ValueError(f"study must be the farmer's study (a DataFrame), got {type(study).__name__}")
    p = farmer.paired(study)
    p = p[p.metric == "profit"]

    def row(distribution, setting, controller):
        r = p[(p.distribution == distribution) & (p.setting == setting) & (p.controller == controller)].iloc[0]
        return interval_text(r.mean_diff, r.ci_lo, r.ci_hi, 1).split(" ", 1), float(r.baseline_mean)

    out = {}
    for key, args in (("fm_eco_nw", ("nominal", "noisy weighing", "Economic MPC")),
                      ("fm_eco_deb", ("DEB", "exact", "Economic MPC")),
                      ("fm_open_nw", ("nominal", "noisy weighing", "open loop"))):
        (mean, ci), base = row(*args)
        out[key], out[f"{key}_ci"] = mean, ci
    out["fm_mpc1_nw"] = f"{row('nominal', 'noisy weighing', 'open loop')[1]:.1f}"
    return out


__all__ = ["FEEDING_ONLY", "at", "tables", "numbers", "weighing_sentences", "robustness_numbers", "farmer_numbers"]
