"""The numbers and tables of the water-quality sensitivity chapter (``book/sensitivity.ipynb``).

The paper's Table 1: five open-loop seasons of ten fish, one input at a time swinging its
factor between 0 and 1, with the paper's printed parameters (T_opt = 33 degC); then the one
photoperiod factor rho that would match its maximum case, run on all five rows.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from .. import model, results, studies
from ..assumptions import rho_for_maximum_case
from ..checks import check_real
from ..params import Params
from ..scenarios import sensitivity_inputs

N_FISH = 10
#: The stocking weight (g), the paper's.
W0 = 6.24


def _params(params):
    return Params() if params is None else params


def table1(params: Params | None = None):
    """Ours and the paper's Table 1: ``(ours, beside)``, :func:`fishlib.results.beside_paper`'s numeric table.

    Parameters
    ----------
    params : Params, optional
        The model's parameters; None: ``Params()``, the paper's printed values.

    Examples
    --------
    >>> ours, beside = table1()
    >>> ours.round(1)["weight_g"].tolist()[:2], beside["weight_g (paper)"].tolist()[-1]
    ([26379.4, 4560.0], 0.066)
    """
    ours = studies.sensitivity_table(n_fish=N_FISH, params=_params(params))
    return ours, results.beside_paper(ours, table=1)


def paper_value(v) -> str:
    """A value of the paper's tables as the paper prints it, with the book's thousands separator.

    Parameters
    ----------
    v : float
        A value of the paper's tables (its units; NaN where the paper prints none).

    Examples
    --------
    >>> paper_value(7922.9), paper_value(1220.15), paper_value(0.066), paper_value(float("nan"))
    ('7,922.9', '1,220.15', '0.066', '–')
    """
    from ..style import MISSING

    return MISSING if pd.isna(v) else f"{v:,g}"


def deviation(d) -> str:
    """A relative deviation from the paper as the page shows it: percent, signed, ``*`` beyond the flag.

    Parameters
    ----------
    d : float
        A relative deviation from the paper, as a fraction (0.1 is +10 %; NaN where there is none).

    Examples
    --------
    >>> deviation(36.582), deviation(-0.042), deviation(float("nan"))
    ('+3,658.2 % *', '-4.2 %', '–')
    """
    from ..style import MISSING, number_format

    if pd.isna(d):
        return MISSING
    return number_format("+d1")(100 * d) + " %" + (" *" if abs(d) > results.FLAG_ABOVE else "")


#: The formats of :func:`rho_table`'s columns for :func:`fishlib.style.table`.
RHO_FORMATS = {"ρ = 1 [g]": "d1s2", "paper [g]": paper_value, "change [%]": "+d1", "vs paper [%]": "+d1"}


def show_table1(beside: pd.DataFrame):
    """Table 1 beside the paper for the page: :func:`fishlib.results.narrow`, grams to their significant digits.

    Our grams to 0.1 g, but at least two significant digits (``"d1s2"`` of
    :func:`fishlib.style.number_format`), the paper's as it prints them (:func:`paper_value`):
    its smallest value, 0.066 g, no longer shows as 0.1; deviations with the book's thousands
    separator (:func:`deviation`).

    Parameters
    ----------
    beside : DataFrame
        :func:`table1`'s second table (:func:`fishlib.results.beside_paper` of Table 1).

    Examples
    --------
    >>> html = show_table1(table1()[1]).to_html()
    >>> "0.066" in html and "26,379.4" in html and "+3,658.2 % *" in html
    True
    """
    from ..style import number_format

    st = results.narrow(beside, digits=1)
    weight = [c for c in st.data.columns if c[0].startswith("weight")]
    return (st.format(number_format("d1s2"), subset=[c for c in weight if c[1] == "ours"])
            .format(paper_value, subset=[c for c in weight if c[1] == "paper"])
            .format(deviation, subset=[c for c in weight if c[1] == "dev"]))


def rho_table(params: Params | None = None, rho: float | None = None):
    """The five seasons at rho = 1 and at the rho that matches the paper's maximum case: ``(rho, table)``.

    ``rho`` defaults to :func:`fishlib.assumptions.rho_for_maximum_case`. Columns: case, the
    total weight (g) at rho = 1, at ``rho``, the paper's, the change from rho = 1 and the
    deviation from the paper (both in %).

    Parameters
    ----------
    params : Params, optional
        The model's parameters; None: ``Params()``, the paper's printed values.

    rho : float, optional
        The ρ compared with ρ = 1 (> 0); None: :func:`fishlib.assumptions.rho_for_maximum_case`.

    Examples
    --------
    >>> rho, t = rho_table(rho=0.6276)
    >>> t.round(1)["vs paper [%]"].tolist()[1:3]
    [-64.8, 1.4]
    """
    p = _params(params)
    rho = rho_for_maximum_case() if rho is None else check_real("rho", rho, 0.0, lo_open=True)
    ours = studies.sensitivity_table(n_fish=N_FISH, params=p)
    at_rho = studies.sensitivity_table(n_fish=N_FISH, params=p.replace(rho=rho)).weight_g.to_numpy()
    paper = results.paper_table(1).set_index("case")["weight_g"].loc[ours.case].to_numpy()
    one = ours.weight_g.to_numpy()
    return rho, pd.DataFrame({"case": ours.case, "ρ = 1 [g]": one, f"ρ = {rho:.3f} [g]": at_rho, "paper [g]": paper,
                              "change [%]": 100 * (at_rho / one - 1), "vs paper [%]": 100 * (at_rho / paper - 1)})


def uia_peak_season(peak: float, params: Params | None = None) -> tuple[float, int]:
    """Ten fish in the maximum case's water but a UIA cosine from UIA_crit to ``peak`` (12 weeks): (total g, deaths).

    Parameters
    ----------
    peak : float
        The UIA cosine's peak, mg/L (>= 0).

    params : Params, optional
        The model's parameters; None: ``Params()``, the paper's printed values.

    Examples
    --------
    >>> weight, deaths = uia_peak_season(0.3)
    >>> round(weight), deaths
    (14034, 0)
    """
    p = _params(params)
    peak = check_real("peak", peak, 0.0)
    base = sensitivity_inputs(params=p)["Maximum case"]
    wave = 0.5 * (1 - np.cos(2 * np.pi * np.arange(base["UIA"].size) / 84.0))  # 0 -> 1 -> 0 every 12 weeks
    uia = p.UIA_crit + wave * (peak - p.UIA_crit)
    w, alive = model.simulate_open_loop(W0, **dict(base, UIA=uia), n_fish=N_FISH, params=p)
    return float(w[-1] * alive[-1]), N_FISH - int(alive[-1])


def highest_safe_uia_peak(params: Params | None = None, tol: float = 0.005) -> float:
    """The highest UIA peak (mg/L, to ``tol``) of :func:`uia_peak_season` at which no fish dies (bisection).

    No fish dies at UIA_crit; Table 1's UIA row (peak UIA_max) kills nine.

    Parameters
    ----------
    params : Params, optional
        The model's parameters; None: ``Params()``, the paper's printed values.

    tol : float, optional
        The bisection's tolerance on the peak, mg/L (> 0; default 0.005).

    Examples
    --------
    >>> round(highest_safe_uia_peak(), 2)
    0.59
    """
    if params is not None and not isinstance(params, Params):
        raise ValueError(f"params must be None or a fishlib Params, got {type(params).__name__}")
    p = _params(params)
    tol = check_real("tol", tol, 0.0, lo_open=True)
    lo, hi = p.UIA_crit, p.UIA_max
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if uia_peak_season(mid, p)[1] == 0 else (lo, mid)
    return lo


def numbers(params: Params | None = None) -> dict:
    """Every number the sensitivity chapter's prose quotes, by its glue name (floats).

    Parameters
    ----------
    params : Params, optional
        The model's parameters; None: ``Params()``, the paper's printed values.

    Examples
    --------
    >>> n = numbers()
    >>> round(n["sens_max_ratio"], 1), round(n["sens_rho"], 3), round(n["sens_ex_peak"], 2)
    (3.3, 0.628, 0.59)
    """
    p = _params(params)
    ours, _ = table1(p)
    w1 = ours.set_index("case")["weight_g"]
    dev = results.deviations(ours, table=1).set_index(["case", "metric"])["rel_dev"]
    runs = studies.sensitivity_runs(n_fish=N_FISH, params=p)
    rho, rt = rho_table(p)
    r = rt.set_index("case")
    at_rho = r[f"ρ = {rho:.3f} [g]"]
    cooler = studies.sensitivity_table(n_fish=N_FISH, params=Params.for_cases()).weight_g.to_numpy()
    peak = highest_safe_uia_peak(p)
    return {
        "sens_tau_edge": float(model.tau(p.T_min, p)), "sens_flag_pct": 100 * results.FLAG_ABOVE,
        "sens_f_g": float(w1["Time-varying f"]),
        "sens_fdo_dev": 100 * float(max(abs(dev["Time-varying f", "weight_g"]),
                                        abs(dev["Time-varying DO", "weight_g"]))),
        "sens_uia_g": float(w1["Time-varying UIA"]), "sens_max_kg": float(w1["Maximum case"]) / 1000,
        "sens_max_ratio": 1 + float(dev["Maximum case", "weight_g"]),
        "sens_T_ratio": 1 + float(dev["Time-varying T", "weight_g"]),
        "sens_T_mean_tau": float(np.mean(model.tau(runs["Time-varying T"][0]["T"], p))),
        "sens_f_mean": float(np.mean(runs["Time-varying f"][0]["f"])),
        "sens_rho": rho,
        "sens_rho_f_fall": -float(r.loc["Time-varying f", "change [%]"]),
        "sens_rho_do_fall": -float(r.loc["Time-varying DO", "change [%]"]),
        "sens_rho_f_g": float(at_rho["Time-varying f"]),
        "sens_rho_T_dev": abs(float(r.loc["Time-varying T", "vs paper [%]"])),
        "sens_rho_f_dev": -float(r.loc["Time-varying f", "vs paper [%]"]),
        "sens_rho_do_dev": -float(r.loc["Time-varying DO", "vs paper [%]"]),
        "sens_ex_topt_max": float(np.max(np.abs(100 * (cooler / ours.weight_g.to_numpy() - 1)))),
        "sens_ex_peak": peak, "sens_ex_peak_g": uia_peak_season(peak, p)[0],
        "sens_ex_peak_k1": float(model.mortality(peak, p)),
    }
