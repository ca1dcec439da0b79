"""The authors'-code chapter's numbers and tables: their growth function, their limits, their Q-learning, ρ, spikes, profiles.

The measurements are :mod:`fishlib.evidence`'; this module runs the readings
``book/authors_code.ipynb`` compares, shows them as tables with human headers (a dash where a
reading was not run, with a note) and gathers the numbers its prose cites.
"""
from __future__ import annotations

import pandas as pd

#: Human headers with units for the columns of the chapter's tables.
HEADERS = {"n_fish": "fish", "rmse_pct": "RMSE [%]", "food_g": "food [g]", "food_at_R_g": "food at R = 0.03 [g]",
           "food_at_code_R_g": "food at R = 0.03 [g]", "ratio": "ratio", "lam": "λ",
           "break_even_error_pct": "break-even error [%]", "full_minus_low": "penalty f = 1 minus f = 0.1",
           "mean_f": "mean f", "width_days": "width [days]", "height_mg_L": "height [mg/L]",
           "period_days": "period [days]", "T_amp_degC": "swing A [°C]", "switch_day": "first day f < 1",
           "dev vs paper (%)": "dev. from paper [%]"}
#: Columns whose values are whole numbers.
INTEGERS = ("n_fish", "deaths", "width_days", "period_days", "switch_day", "deaths (10 fish)", "deaths (25 fish)")
#: The note under a table with a dash (:data:`fishlib.style.MISSING`).
NOT_RUN = "– : not run (MPC² runs in the book's Case water only)."
_RUN = ("Case 1", "Bang-bang", 10)


def show(frame: pd.DataFrame, uuid: str, caption: str, decimals: int = 2):
    """A table of the page: human headers, whole numbers as integers, small values to two significant digits, NaN as a dash.

    Parameters
    ----------
    frame : DataFrame
        The table to show; numeric columns are formatted, NaN cells shown as a dash.
    uuid : str
        The table's HTML id (unique on the page), passed to :func:`fishlib.style.table`.
    caption : str
        The caption above the table.
    decimals : int, optional
        Decimals of the non-integer numeric columns, 0 to 10 (default 2; small values keep two significant digits).

    Examples
    --------
    >>> df = pd.DataFrame({"case": ["Case 3"], "n_fish": [10], "book": [7.106], "paper": [0.066],
    ...                    "x": [float("nan")]})
    >>> html = show(df, "demo", "RMSE [%]").to_html()
    >>> ">10<" in html and "0.066" in html and "–" in html and NOT_RUN in html
    True
    """
    from ..checks import check_int
    from ..style import table

    decimals = check_int("decimals", decimals, 0, 10)
    fmt = {c: "int" if c in INTEGERS else f"d{decimals}s2" for c in frame.columns
           if pd.api.types.is_numeric_dtype(frame[c]) and not pd.api.types.is_bool_dtype(frame[c])}
    return table(frame, uuid, columns=fmt, headers={c: HEADERS[c] for c in frame.columns if c in HEADERS},
                 caption=caption, na_note=NOT_RUN)


def readings() -> dict:
    """Tables 2-3 under the book's reading, their growth function, their T limits and the ρ of Table 1's maximum.

    Their growth and their limits also run in water re-calibrated by the book's rule (bang-bang
    first cuts on day 135), without MPC². Returns a dict: ``rho``, ``water_code``, ``water_tlim``,
    ``runs`` (one long table, :func:`fishlib.evidence.readings_table`) and ``results``.

    Examples
    --------
    >>> data = readings()  # doctest: +SKIP
    >>> sorted(data)  # doctest: +SKIP
    ['results', 'rho', 'runs', 'water_code', 'water_tlim']
    """
    from .. import evidence as ev
    from ..calibration import calibrate_case_water
    from ..params import Params
    from ..scenarios import CASE_WATER

    cases = Params.for_cases()         # Tables 2-3: T_opt = 29.7 degC
    code = ev.code_growth_params(cases)        # h = 1, sigma = v = 1; mortality unchanged
    tlim = ev.code_t_limits_params(cases)      # 27.64 / 29.7 / 31.76 degC
    rho = ev.rho_for_table1_maximum()
    water_code = calibrate_case_water(params=code)
    water_tlim = calibrate_case_water(params=tlim)
    main, results = ev.readings_table({"book": (cases, CASE_WATER), "their growth": (code, CASE_WATER),
                                       "their T limits": (tlim, CASE_WATER),
                                       f"rho = {rho:.3f}": (cases.replace(rho=rho), CASE_WATER)})
    recal, _ = ev.readings_table({"their growth, water re-calibrated": (code, water_code),
                                  "their T limits, water re-calibrated": (tlim, water_tlim)}, mpc2=False)
    return {"rho": rho, "water_code": water_code, "water_tlim": water_tlim,
            "runs": pd.concat([main, recal], ignore_index=True), "results": results}


def cell(runs: pd.DataFrame, reading: str, case: str, controller: str, n_fish: int, metric: str) -> float:
    """One value of :func:`readings`' long table.

    Parameters
    ----------
    runs : DataFrame
        :func:`readings`' ``"runs"``: one row per (reading, case, controller, n_fish).
    reading : str
        The reading's label (``"book"``, ``"their growth"``, ...).
    case, controller : str
        The row's case (``"Case 1"``) and controller (``"Bang-bang"``).
    n_fish : int
        The row's number of fish (10 or 25).
    metric : str
        The column to read (``"rmse_pct"``, ``"food_g"``, ...).

    Examples
    --------
    >>> runs = pd.DataFrame(dict(reading=["book"], case=["Case 1"], controller=["PID"], n_fish=[10], rmse_pct=[26.0]))
    >>> cell(runs, "book", "Case 1", "PID", 10, "rmse_pct")
    26.0
    """
    r = runs[(runs.reading == reading) & (runs.case == case) & (runs.controller == controller) & (runs.n_fish == n_fish)]
    if len(r) != 1:
        raise ValueError(f"runs must have one row for ({reading!r}, {case!r}, {controller!r}, {n_fish}), got {len(r)}")
    return float(r[metric].iloc[0])


def by_reading(runs: pd.DataFrame, labels, metric: str) -> pd.DataFrame:
    """``metric`` with one column per reading of ``labels`` and the paper's (:func:`fishlib.evidence.side_by_side`).

    Parameters
    ----------
    runs : DataFrame
        :func:`readings`' ``"runs"``: one row per (reading, table, case, controller, n_fish).
    labels : iterable of str
        The readings to show, one column each, in this order.
    metric : str
        The column of ``runs`` shown (``"rmse_pct"``, ``"food_g"``, ...).

    Examples
    --------
    >>> runs = pd.DataFrame(dict(reading=["book", "x"], table=[2, 2], case=["Case 1"] * 2, controller=["PID"] * 2,
    ...                         n_fish=[10, 10], rmse_pct=[26.0, 8.5]))
    >>> by_reading(runs, ["book", "x"], "rmse_pct").columns.tolist()
    ['case', 'controller', 'n_fish', 'book', 'x', 'paper']
    """
    from .. import evidence as ev

    return ev.side_by_side(runs[runs.reading.isin(list(labels))], metric)


def growth_table1() -> pd.DataFrame:
    """Table 1 with their growth function, and with each of its two departures alone.

    Examples
    --------
    >>> t = growth_table1().set_index("case")
    >>> bool(t.loc["Time-varying DO", "sigma = v = 1"] == t.loc["Maximum case", "sigma = v = 1"])  # DO no longer acts
    True
    """
    from .. import evidence as ev
    from ..params import Params

    book = Params()  # Table 1 runs at T_opt = 33 degC, as the sensitivity chapter
    return ev.table1_readings({"book": (book, None), "h = 1": (ev.code_growth_params(book, water_unused=False), book),
                               "sigma = v = 1": (ev.code_growth_params(book, h_unused=False), book),
                               "their growth": (ev.code_growth_params(book), book)})


def limits_table1() -> pd.DataFrame:
    """Table 1 with the book's temperature limits and with theirs.

    Examples
    --------
    >>> limits_table1().columns.tolist()
    ['case', 'book (24-33-40 °C)', 'their limits (27.64-29.7-31.76 °C)', 'paper']
    """
    from .. import evidence as ev
    from ..params import Params

    book = Params()
    return ev.table1_readings({"book (24-33-40 °C)": (book, None),
                               "their limits (27.64-29.7-31.76 °C)": (ev.code_t_limits_params(book), None)})


def rho_table1(rho: float) -> pd.DataFrame:
    """Table 1 at ρ = 1 and at ``rho``, with the deviation of the latter from the paper (%).

    Parameters
    ----------
    rho : float
        The reading of ρ compared with the book's ρ = 1 (> 0; :func:`readings` gives Table 1's maximum's).

    Examples
    --------
    >>> t = rho_table1(0.5).set_index("case")
    >>> bool(t.loc["Maximum case", "rho = 0.500"] < t.loc["Maximum case", "book (rho = 1)"])
    True
    """
    from .. import evidence as ev
    from ..params import Params

    book = Params()
    label = f"rho = {rho:.3f}"
    t = ev.table1_readings({"book (rho = 1)": (book, None), label: (book.replace(rho=rho), None)})
    t["dev vs paper (%)"] = 100 * (t[label] / t["paper"] - 1)
    return t


def spike_grid() -> tuple[pd.DataFrame, pd.DataFrame]:
    """Bang-bang in Case 3 with a widened spike: the long table and one row per (width, height).

    Examples
    --------
    >>> spikes, wide = spike_grid()  # doctest: +SKIP
    >>> wide.columns.tolist()[:3]  # doctest: +SKIP
    ['width_days', 'height_mg_L', 'deaths (10 fish)']
    """
    from .. import evidence as ev

    spikes = ev.spike_table()
    wide = spikes.pivot_table(index=["width_days", "height_mg_L"], columns="n_fish", values=["deaths", "rmse_pct"])
    wide.columns = [f"{'RMSE [%]' if m == 'rmse_pct' else m} ({n} fish)" for m, n in wide.columns]
    for n in (10, 25):
        wide[f"deaths ({n} fish)"] = wide[f"deaths ({n} fish)"].astype(int)
    return spikes, wide.reset_index()


def numbers(data: dict, t1_code: pd.DataFrame, t1_rho: pd.DataFrame, ration: pd.DataFrame, penalty: pd.DataFrame,
            ql: pd.DataFrame, spikes: pd.DataFrame, prof: pd.DataFrame) -> dict:
    """Every number the page's prose cites, from the tables the page shows.

    Parameters
    ----------
    data : dict
        :func:`readings` (its ``"runs"``, ``"rho"``, ``"water_code"`` and ``"water_tlim"``).
    t1_code : DataFrame
        :func:`growth_table1`: Table 1 with their growth function and each departure alone.
    t1_rho : DataFrame
        :func:`rho_table1` at ``data["rho"]``.
    ration : DataFrame
        :func:`fishlib.evidence.ration_effect` of the book's seasons (food at R = 0.03).
    penalty : DataFrame
        :func:`fishlib.evidence.qlearning_penalty`: the feed penalty's break-even error, book's then their λ.
    ql : DataFrame
        :func:`fishlib.evidence.qlearning_with_code_settings`: Q-learning trained with each λ, book's row first.
    spikes : DataFrame
        :func:`spike_grid`'s long table: bang-bang in Case 3 per spike width, height and number of fish.
    prof : DataFrame
        :func:`fishlib.evidence.profile_range`: bang-bang over temperature profiles of other periods.

    Examples
    --------
    >>> numbers(data, t1_code, t1_rho, ration, penalty, ql, spikes, prof)["ac_decisions"]  # doctest: +SKIP
    48
    """
    from .. import evidence as ev
    from ..model import uia_for_mortality
    from ..params import Params
    from ..results import paper_table
    from ..scenarios import CASE_WATER, SPIKE_K1

    runs, rho = data["runs"], data["rho"]
    rho_label = f"rho = {rho:.3f}"

    def at(reading, case, ctrl, n, metric):
        return cell(runs, reading, case, ctrl, n, metric)

    out = {"ac_rho": rho, "ac_amp_book": CASE_WATER.T_amp, "ac_amp_code": data["water_code"].T_amp,
           "ac_amp_tlim": data["water_tlim"].T_amp}
    # 1. their growth function
    row = t1_code.set_index("case")
    uia_row = ev.sensitivity_table_under(ev.code_growth_params(Params()), Params()).set_index("case").loc["Time-varying UIA"]
    out.update(ac_t1_max_book=row.loc["Maximum case", "book"], ac_t1_max_code=row.loc["Maximum case", "their growth"],
               ac_t1_h_ratio=row.loc["Maximum case", "h = 1"] / row.loc["Maximum case", "book"],
               ac_t1_do_book=row.loc["Time-varying DO", "book"], ac_t1_do_code=row.loc["Time-varying DO", "their growth"],
               ac_t1_do_paper_ratio=row.loc["Time-varying DO", "paper"] / row.loc["Maximum case", "paper"],
               ac_t1_uia_code=row.loc["Time-varying UIA", "their growth"], ac_t1_uia_deaths=int(uia_row["deaths"]),
               ac_bb1_book=at("book", *_RUN, "rmse_pct"), ac_bb1_code=at("their growth", *_RUN, "rmse_pct"),
               ac_bb1_code_recal=at("their growth, water re-calibrated", *_RUN, "rmse_pct"),
               ac_mpc2_book=at("book", "Case 3", "MPC2", 10, "rmse_pct"),
               ac_mpc2_code=at("their growth", "Case 3", "MPC2", 10, "rmse_pct"))
    # 2. their temperature limits
    for k, reading in (("ac_bb1_tlim", "their T limits"), ("ac_bb1_tlim_recal", "their T limits, water re-calibrated")):
        out[k], out[k + "_food"] = at(reading, *_RUN, "rmse_pct"), at(reading, *_RUN, "food_g")
    out["ac_bb1_book_food"] = at("book", *_RUN, "food_g")
    out["ac_mpc2_tlim"] = at("their T limits", "Case 3", "MPC2", 10, "rmse_pct")
    # 3. their Q-learning settings
    bb = ration[ration.controller == "Bang-bang"]
    ql_paper = paper_table(2).query("controller == 'Q-learning'")["food_g"]
    out.update(ac_R_ratio=ration["ratio"].mean(), ac_R_bb_min=bb["food_at_R_g"].min(), ac_R_bb_max=bb["food_at_R_g"].max(),
               ac_paper_ql_min=ql_paper.min(), ac_paper_ql_max=ql_paper.max(),
               ac_break_book=penalty["break_even_error_pct"].iloc[0], ac_break_code=penalty["break_even_error_pct"].iloc[1],
               ac_decisions=ev.decisions_per_season())
    for i, tag in enumerate(("book", "code")):
        out.update({f"ac_ql_{tag}_rmse": ql["rmse_pct"].iloc[i], f"ac_ql_{tag}_food": ql["food_g"].iloc[i],
                    f"ac_ql_{tag}_food03": ql["food_at_code_R_g"].iloc[i], f"ac_ql_{tag}_f": ql["mean_f"].iloc[i]})
    # 4. one rho for Table 1 and Table 3
    r1 = t1_rho.set_index("case")
    p3 = paper_table(3).set_index("n_fish")
    out.update(ac_rho_f_dev=abs(r1.loc["Time-varying f", "dev vs paper (%)"]),
               ac_rho_do_dev=abs(r1.loc["Time-varying DO", "dev vs paper (%)"]),
               ac_rho_mpc2_rmse=at(rho_label, "Case 3", "MPC2", 10, "rmse_pct"),
               ac_rho_mpc2_food=at(rho_label, "Case 3", "MPC2", 10, "food_g"),
               ac_paper_mpc2_rmse=p3.loc[10, "rmse_pct"], ac_paper_mpc2_food=p3.loc[10, "food_g"])
    # the spike
    key = spikes[(spikes.width_days == 17) & (spikes.height_mg_L == 0.48)].set_index("n_fish")
    out.update(ac_peak=uia_for_mortality(SPIKE_K1), ac_spike_d10=int(key.loc[10, "deaths"]),
               ac_spike_d25=int(key.loc[25, "deaths"]), ac_spike_rmse10=key.loc[10, "rmse_pct"],
               ac_spike_rmse25=key.loc[25, "rmse_pct"])
    # other temperature profiles
    c1_all = prof[prof.case == "Case 1"]
    near = (c1_all["switch_day"] - 135).abs() <= 5
    c1, far = c1_all[near], c1_all[~near]
    out.update(ac_prof_n=int(near.sum()), ac_prof_far_period=far["period_days"].iloc[0],
               ac_prof_far_day=far["switch_day"].iloc[0], ac_prof_far_food=far["food_g"].iloc[0],
               ac_prof_far_rmse=far["rmse_pct"].iloc[0], ac_prof_food_min=c1["food_g"].min(),
               ac_prof_food_max=c1["food_g"].max(), ac_prof_rmse_min=c1["rmse_pct"].min(),
               ac_prof_rmse_max=c1["rmse_pct"].max())
    # ints stay ints, every other number a plain float, so that {glue:text} can format it
    return {k: v if isinstance(v, (int, str)) else float(v) for k, v in out.items()}
