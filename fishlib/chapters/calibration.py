"""The numbers and tables of the calibration chapter (``book/calibration.ipynb``).

The chapter fits the individual model to the 13 measured means of Dampin et al. (2012)
(:mod:`fishlib.estimation`), reads what the data can pin down, checks the fitted fish against
tilapia physiology (:mod:`fishlib.physiology`) and fits four datasets jointly
(:mod:`fishlib.joint_fit`). The expensive objects (the fits, the bootstrap, the leave-one-out
fits) are made once on the page, in its displayed cells, and passed here; this module derives
the numbers and tables from them.
"""
from __future__ import annotations

import math

import numpy as np
import pandas as pd

from .. import estimation as E
from .. import model, physiology, regression
from ..data import read_joint
from ..params import Params

#: Days of the season (the measured fish's 48 weeks).
N_DAYS = 336
#: The measured fish's day-0 mean weight (g), Dampin et al. (2012).
W0 = 5.57
#: The parameter subsets of the identifiability table, label -> parameter names.
SUBSETS = {"all eight": E.CANDIDATES, "h, m, n, k_min": ("h", "m", "n", "k_min"), "h, m, k_min": ("h", "m", "k_min"),
           "h, n, k_min": ("h", "n", "k_min"), "h, m": ("h", "m"), "h, n": ("h", "n"), "h, k_min": ("h", "k_min")}
#: The physiology table's rows the prose quotes.
FAST = "weight lost, 400 g fasted 28 days at 29.7 degC (%)"
FCR_ROW = "FCR, feeding-table ration 5 g for 168 days at 29.7 degC"
COLD = "gain at 22 degC / gain at 30 degC (50 g, 28 days)"


def pond_season(params: Params, T: float | None = None, n_fish: int = 1, days: int = N_DAYS, individual: bool = True):
    """One season at full ration in the pond's constant water (its measured means), temperature ``T``.

    The UIA follows the temperature (Emerson et al. 1975 equilibrium,
    :func:`fishlib.estimation.unionized_ammonia`). Returns the daily mean weight (g), from
    stocking (day 0) to day ``days``.

    Parameters
    ----------
    params : Params
        The model's parameters.
    T : float, optional
        Constant water temperature, °C; None: the pond's measured mean (:func:`fishlib.estimation.pond_water`).
    n_fish : int, optional
        Fish stocked (>= 1; default 1).
    days : int, optional
        Season length, days (>= 1; default :data:`N_DAYS`, 336).
    individual : bool, optional
        Run one fish's Eq. 1 (default) instead of the population's Eq. 2.

    Examples
    --------
    >>> round(float(pond_season(Params.single_fit())[-1]), 1)
    417.7
    """
    from ..checks import check_instance, check_int, check_real
    check_instance("params", params, Params, "a fishlib Params")
    if T is not None:
        T = check_real("T", T, 0.0, 50.0)
    days = check_int("days", days, 1)
    water = E.pond_water()
    T = water.T if T is None else float(T)
    uia = float(E.unionized_ammonia(water.total_ammonia, T, water.pH))
    const = {"T": np.full(days, T), "DO": np.full(days, water.DO), "UIA": np.full(days, uia)}
    w, _ = model.simulate_open_loop(W0, np.ones(days), **const, n_fish=n_fish, params=params, individual=individual)
    return w


def identifiability(fit: E.GrowthFit, theta) -> pd.DataFrame:
    """:func:`fishlib.estimation.identifiability` of :data:`SUBSETS`, with each subset's singular values as text.

    Singular values under 1e-10 of the largest are the rounding floor, whose digits differ
    by CPU: they print as 0 (:func:`fishlib.regression.numbers`).

    Parameters
    ----------
    fit : fishlib.estimation.GrowthFit
        The growth-data fit whose sensitivities are taken.
    theta : array of float
        The parameter values of ``fit`` at which the sensitivities are taken (its fitted ``theta``).

    Examples
    --------
    >>> fit = E.GrowthFit()
    >>> ident = identifiability(fit, fit.fit()["theta"])
    >>> ident.parameters.tolist()[-1], ident["singular values"].tolist()[0].endswith("0, 0, 0, 0")
    ('h, k_min', True)
    """
    S = E.sensitivity(fit, theta)
    ident = E.identifiability(S, SUBSETS)
    floor = 1e-10 * np.linalg.svd(S.to_numpy(), compute_uv=False)[0]
    ident["singular values"] = [regression.numbers(np.linalg.svd(S[list(c)].to_numpy(), compute_uv=False), sig=3,
                                                   zero=floor) for c in SUBSETS.values()]
    return ident


def ident_shown(ident: pd.DataFrame) -> pd.DataFrame:
    """The identifiability table for the page: largest and smallest singular value, condition, correlation.

    Parameters
    ----------
    ident : DataFrame
        :func:`identifiability`: columns parameters, singular values (text), condition number, max |correlation|.

    Examples
    --------
    >>> t = pd.DataFrame({"parameters": ["h, m"], "singular values": ["328, 12.5"], "condition number": [26.2],
    ...                   "max |correlation|": [0.0]})
    >>> ident_shown(t).iloc[0, :3].tolist()
    ['h, m', '328', '12.5']
    """
    svs = ident["singular values"].str.split(", ")
    return pd.DataFrame({"parameters": ident.parameters, "largest s.v.": svs.str[0], "smallest s.v.": svs.str[-1],
                         "condition": ident["condition number"], "max |corr|": ident["max |correlation|"]})


def intervals(stored: pd.DataFrame) -> pd.DataFrame:
    """The 95 % intervals of the stored calibration, one column per parameter, one row per value (narrow).

    Parameters
    ----------
    stored : DataFrame
        The stored calibration (:func:`fishlib.estimation.read_calibration`): one row per parameter.

    Examples
    --------
    >>> t = intervals(E.read_calibration())
    >>> t.columns.tolist(), t.iloc[:, 0].tolist()[:2]
    (['', 'h', 'k_min'], ['paper', 'estimate'])
    """
    digits = {"h": 3, "k_min": 4}
    columns = {}
    for r in stored.itertuples():
        d = digits.get(r.parameter, 3)

        def iv(lo, hi, r=r, d=d):
            return f"[{getattr(r, lo):.{d}f}, {getattr(r, hi):.{d}f}]"

        columns[r.parameter] = [f"{r.paper:g}", f"{r.estimate:.{d}f}", iv("gn_lo", "gn_hi"),
                                iv("profile_lo", "profile_hi"), iv("boot_lo", "boot_hi")]
    rows = ["paper", "estimate", "95 % Gauss–Newton", "95 % profile", "95 % bootstrap"]
    return pd.DataFrame({"": rows, **columns})


def ten_fish(printed: Params | None = None) -> pd.DataFrame:
    """Final mean weight (g, day 336) of 1 and 10 fish in the pond's water, per parameter set and reading.

    The single fit and the printed parameters, each under the per-capita and the printed
    population reading (``mortality_term="deaths"``: no continuous mortality term).

    Parameters
    ----------
    printed : Params, optional
        The paper's parameter set; None: ``Params.for_cases()``.

    Examples
    --------
    >>> t = ten_fish()
    >>> t.round(1)["final mean weight g"].tolist()[:4]
    [417.7, 417.7, 417.7, 45.0]
    """
    if printed is not None and not isinstance(printed, Params):
        raise ValueError(f"printed must be None or a fishlib Params, got {type(printed).__name__}")
    printed = Params.for_cases() if printed is None else printed
    rows = []
    for label, p in (("single fit", Params.single_fit()), ("paper's parameters", printed)):
        for growth in ("per_capita", "printed"):
            for fish in (1, 10):
                w = pond_season(p.replace(growth=growth, mortality_term="deaths"), n_fish=fish, individual=False)
                rows.append({"parameters": label, "reading": growth, "fish": fish, "final mean weight g": float(w[-1])})
    return pd.DataFrame(rows)


def ten_fish_wide(ten: pd.DataFrame) -> pd.DataFrame:
    """:func:`ten_fish` with one column per head count, for the page.

    Parameters
    ----------
    ten : DataFrame
        :func:`ten_fish`: one row per (parameters, reading, fish).

    Examples
    --------
    >>> ten_fish_wide(ten_fish()).columns.tolist()
    ['parameters', 'reading', '1 fish [g]', '10 fish [g]']
    """
    wide = ten.pivot_table(index=["parameters", "reading"], columns="fish", values="final mean weight g", sort=False)
    wide.columns = [f"{c} fish [g]" for c in wide.columns]
    return wide.reset_index()


def physiology_pair(seeds: int = 200) -> dict:
    """:func:`fishlib.physiology.physiology_checks` of the single fit (paper's feed) and the joint fit (its own).

    ``seeds``: the variable-water seasons of the last check (the page's 200).

    Parameters
    ----------
    seeds : int, optional
        Variable-water seasons of the last check (>= 1; default 200, the page's).

    Examples
    --------
    >>> phys = physiology_pair(seeds=2)
    >>> sorted(phys), int(phys["joint"]["pass"].eq(True).sum()) > int(phys["single"]["pass"].eq(True).sum())
    (['joint', 'single'], True)
    """
    joint = Params.calibrated()
    return {"single": physiology.physiology_checks(Params.single_fit(), physiology.Feed.paper(), seeds=seeds),
            "joint": physiology.physiology_checks(joint, physiology.Feed.of(joint), seeds=seeds)}


def physiology_table(phys: dict) -> pd.DataFrame:
    """The two fits' physiology checks side by side: value and pass (True, False, None: no floor) each.

    Parameters
    ----------
    phys : dict
        :func:`physiology_pair`: ``"single"`` and ``"joint"`` -> their :func:`fishlib.physiology.physiology_checks`.

    Examples
    --------
    >>> c = pd.DataFrame({"check": ["x"], "model": [1.0], "pass": [True], "literature": ["1"], "floor": ["> 0"]})
    >>> physiology_table({"single": c, "joint": c}).columns.tolist()
    ['check', 'single fit', 'passes', 'joint fit', 'passes ', 'literature', 'floor']
    """
    s, j = phys["single"], phys["joint"]
    return s[["check"]].assign(**{"single fit": s["model"], "passes": s["pass"], "joint fit": j["model"],
                                  "passes ": j["pass"], "literature": s["literature"], "floor": s["floor"]})


def check_value(v) -> str:
    """A physiology value for the page: three digits; a practically zero intake as such, not as 7e-06.

    Parameters
    ----------
    v : float
        The value of one check, in that check's units.

    Examples
    --------
    >>> check_value(70.71), check_value(7.36e-06), check_value(0.0)
    ('70.7', '< 0.01', '0')
    """
    return f"{v:.3g}" if v == 0 or abs(v) >= 0.01 else "< 0.01"


def physiology_shown(both: pd.DataFrame) -> pd.DataFrame:
    """:func:`physiology_table` with the passes as marks (✓, ✗, – where there is no floor).

    Parameters
    ----------
    both : DataFrame
        :func:`physiology_table` (its ``passes`` columns hold True, False or None).

    Examples
    --------
    >>> physiology_shown(pd.DataFrame({"passes": [True, None], "passes ": [False, True]})).values.tolist()
    [['✓', '✗'], ['–', '✓']]
    """
    marks = {True: "✓", False: "✗", None: "–"}
    return both.assign(**{c: both[c].map(marks) for c in ("passes", "passes ")})


def extrapolation(models: dict, far: int = 500) -> pd.DataFrame:
    """Fits' RSS and the weight each predicts in the pond on day 336 and, beyond the data, on day ``far``.

    ``models`` maps a label to ``(params, rss)``.

    Parameters
    ----------
    models : dict
        Label -> ``(params, rss)``: a fit's :class:`~fishlib.params.Params` and its residual sum of squares.
    far : int, optional
        The day beyond the data whose weight is predicted (> 336; default 500).

    Examples
    --------
    >>> t = extrapolation({"single fit": (Params.single_fit(), 0.977)})
    >>> t.round(1).values.tolist()
    [['single fit', 1.0, 417.7, 496.6]]
    """
    rows = []
    for label, (p, rss) in models.items():
        w = pond_season(p, days=far)
        rows.append({"fit": label, "rss": rss, "day 336 [g]": float(w[336]), f"day {far} [g]": float(w[far])})
    return pd.DataFrame(rows)


def numbers(*, fit, theta, ident, alt, cal, theta_scipy, stored, boot_on_page, ten, phys, loo, pred, short,
            printed: Params | None = None) -> dict:
    """Every number the calibration chapter's prose quotes, by its glue name (floats and ints).

    The arguments are the page's objects: the (h, k_min) ``fit`` and its ``theta``; ``ident``
    (:func:`identifiability`); ``alt``, the (h, n) and (h, m) fits' results; ``cal``
    (:func:`fishlib.estimation.calibrate`, ``boot_on_page`` refits), ``theta_scipy``
    (:func:`fishlib.estimation.fit_scipy`), ``stored`` (the stored calibration); ``ten``
    (:func:`ten_fish`); ``phys`` (:func:`physiology_pair`); ``loo`` and ``pred``
    (:func:`fishlib.joint_fit.leave_one_out`, :func:`fishlib.joint_fit.dataset_predictions`);
    ``short``, the week-24 hold-out (:func:`fishlib.estimation.holdout`).

    Parameters
    ----------
    fit : fishlib.estimation.GrowthFit
        The (h, k_min) fit.
    theta : array of float
        Its fitted (h, k_min).
    ident : DataFrame
        :func:`identifiability` of ``fit`` at ``theta``.
    alt : dict
        The (h, n) and (h, m) fits' results: ``("h", "n")`` -> dict with ``"theta"`` and ``"rss"``.
    cal : object
        :func:`fishlib.estimation.calibrate`'s result (theta, fit, gn, holdout).
    theta_scipy : array of float
        :func:`fishlib.estimation.fit_scipy`'s (h, k_min), to compare with ``cal.theta``.
    stored : DataFrame
        The stored calibration (:func:`fishlib.estimation.read_calibration`).
    boot_on_page : int
        Bootstrap refits the page ran (>= 0).
    ten : DataFrame
        :func:`ten_fish`.
    phys : dict
        :func:`physiology_pair`.
    loo : DataFrame
        :func:`fishlib.joint_fit.leave_one_out`.
    pred : DataFrame
        :func:`fishlib.joint_fit.dataset_predictions`.
    short : dict
        The week-24 hold-out (:func:`fishlib.estimation.holdout`; its ``"out_rmse_pct"`` is read).
    printed : Params, optional
        The paper's parameter set; None: ``Params.for_cases()``.

    Examples
    --------
    Built from the whole page (a few minutes of fits); the page's removed glue cell calls it:

    >>> numbers  # doctest: +ELLIPSIS
    <function numbers at ...>
    """
    from .. import joint_fit

    printed = Params.for_cases() if printed is None else printed
    water = E.pond_water()
    out = {"cal_printed_final": float(pond_season(printed)[-1]),
           "cal_pka": water.pH + math.log10(1 / water.uia_fraction - 1),  # fraction = 1 / (1 + 10**(pKa - pH))
           "cal_fraction": water.uia_fraction, "cal_uia": water.UIA, "cal_v": float(model.v(water.UIA, printed))}
    # identifiability
    S = E.sensitivity(fit, theta)
    sv4 = np.linalg.svd(S[["h", "m", "n", "k_min"]].to_numpy(), compute_uv=False)
    sv_all = np.linalg.svd(S.to_numpy(), compute_uv=False)
    three = ident[ident.parameters.str.count(",") == 2]
    out.update(cal_hn_n=float(alt[("h", "n")]["theta"][1]), cal_hn_rss=float(alt[("h", "n")]["rss"]),
               cal_hm_m=float(alt[("h", "m")]["theta"][1]), cal_hm_rss=float(alt[("h", "m")]["rss"]),
               cal_hk_rss=float(np.sum(fit.residuals(theta) ** 2)), cal_sv4_ratio=float(sv4[0] / sv4[-1]),
               cal_corr3_min=float(three["max |correlation|"].min()),
               cal_sv8_zero=int(np.sum(sv_all < 1e-10 * sv_all[0])))
    # the fit
    h_hat, k_hat = (float(x) for x in cal.theta)
    season = cal.fit.season(cal.theta)
    rel = (cal.fit.predict(cal.theta) - cal.fit.y) / cal.fit.y
    asym = (model.psi_max(printed.replace(h=h_hat)) * model.v(water.UIA, printed)
            / model.catabolism(water.T, printed.replace(k_min=k_hat))) ** (1 / (printed.n - printed.m))
    out.update(cal_scipy_gap=float(np.max(np.abs(theta_scipy / cal.theta - 1))),
               cal_h=h_hat, cal_kmin=k_hat, cal_kmin_ratio=k_hat / printed.k_min, cal_h_ratio=h_hat / printed.h,
               cal_s=float(np.sqrt(cal.gn["s2"])), cal_in_rmse=float(100 * np.sqrt(np.mean(rel ** 2))),
               cal_final_fit=float(season[-1]), cal_asymptote=float(asym), cal_boot_page=int(boot_on_page),
               cal_corr=float(E.correlation(cal.gn["cov"], cal.names).iloc[0, 1]))
    # intervals
    ratio = ((stored["boot_hi"] - stored["boot_lo"]) / (stored["gn_hi"] - stored["gn_lo"])).to_numpy()
    shift = ((stored["boot_lo"] + stored["boot_hi"]) / 2 - stored["estimate"]) / stored["se_gn"]
    out.update(cal_boot_ratio_h=float(ratio[0]), cal_boot_ratio_k=float(ratio[1]),
               cal_boot_shift=float(np.max(np.abs(shift))), cal_boot_ok=int(stored["boot_refits"].iloc[0]),
               cal_abs_factor=float(1 / np.sqrt(cal.gn["s2"])))
    ho = cal.holdout
    out.update(cal_ho_in=ho["in_rmse_pct"], cal_ho_out=ho["out_rmse_pct"], cal_ho_in_z=ho["in_wrms"],
               cal_ho_out_z=ho["out_wrms"], cal_ho_final=float(ho["prediction"][-1]))
    # ten fish
    t = ten.set_index(["parameters", "reading", "fish"])["final mean weight g"]
    pc10, pr10 = float(t[("single fit", "per_capita", 10)]), float(t[("single fit", "printed", 10)])
    out.update(cal_ten_pc=pc10, cal_ten_pr=pr10, cal_ten_ratio=pc10 / pr10, cal_slow=10 ** (printed.m - 1))
    # physiology
    jt = read_joint().set_index("parameter")["estimate"]
    single, joint = phys["single"].set_index("check"), phys["joint"].set_index("check")
    out.update(cal_ph_fast_single=float(single.loc[FAST, "model"]), cal_ph_fast_joint=float(joint.loc[FAST, "model"]),
               cal_ph_intake5_single=float(single.iloc[0]["model"]), cal_ph_intake5_joint=float(joint.iloc[0]["model"]),
               cal_ph_intake5_table=float(single.iloc[0]["literature"]),
               cal_ph_fcr_joint=float(joint.loc[FCR_ROW, "model"]),
               cal_ph_cold_single=float(single.loc[COLD, "model"]), cal_ph_cold_joint=float(joint.loc[COLD, "model"]),
               cal_ph_pass_single=int(phys["single"]["pass"].eq(True).sum()),
               cal_ph_pass_joint=int(phys["joint"]["pass"].eq(True).sum()),
               cal_ph_checked=int(phys["joint"]["pass"].notna().sum()),
               cal_ph_n=float(jt["n"]), cal_ph_tmin=float(jt["T_min"]), cal_ph_topt=float(jt["T_opt"]))
    # leave one out
    rows = loo.set_index("left_out")
    sizes = pred[pred.fit == "joint fit"].groupby("dataset").size()
    for d in joint_fit.DATASETS:
        out[f"cal_loo_{d}"] = float(rows.loc[d, "rmse_level_refit_pct"])
        out[f"cal_loo_new_{d}"] = float(rows.loc[d, "rmse_new_site_pct"])
        out[f"cal_loo_n_{d}"] = int(sizes[d])
    others = pred[(pred.fit == "joint fit") & (pred.dataset != "dampin2012")]
    out.update(cal_loo_fail=int((rows["rmse_level_refit_pct"] > 30).sum()),
               cal_loo_max_other=float(others["measured_g"].max()),
               cal_loo_wk_level=float(100 * rows.loc["workagegn2012", "level_refit"]
                                      / rows.loc["workagegn2012", "level_new_site"]))
    # exercises
    single_fit = Params.single_fit()
    f297, f27 = float(pond_season(single_fit)[-1]), float(pond_season(single_fit, T=27.0)[-1])
    h_n, n_hat = alt[("h", "n")]["theta"]
    ext = extrapolation({"h, k_min": (printed.replace(h=h_hat, k_min=k_hat), out["cal_hk_rss"]),
                         "h, n": (printed.replace(h=h_n, n=n_hat), out["cal_hn_rss"])}).set_index("fit")
    out.update(cal_ex_27=f27, cal_ex_27_pct=100 * (f27 / f297 - 1), cal_ex_27_tau=float(model.tau(27.0, single_fit)),
               cal_ex_gap336=100 * abs(ext.loc["h, n", "day 336 [g]"] / ext.loc["h, k_min", "day 336 [g]"] - 1),
               cal_ex_gap500=100 * abs(ext.loc["h, n", "day 500 [g]"] / ext.loc["h, k_min", "day 500 [g]"] - 1),
               cal_ex_sd336=float(fit.sd[-1] / fit.y[-1] * 100), cal_ex_ho24_out=short["out_rmse_pct"])
    return out
