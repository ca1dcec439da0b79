"""The numbers and tables of the validation chapter (``book/validation.ipynb``).

The chapter runs the population model against the individual one (the paper's Fig. 2) and
shows what anabolism on the total biomass does to a pond of many fish.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from .. import model, studies
from ..checks import check_real
from ..params import Params

#: The measured tilapia's final mean weight (g), Dampin et al. (2012), the reference's last point.
MEASURED_FINAL_G = 433.33
#: The stocking weight of the validation runs (g), the paper's.
W0 = 6.24


def _params(params):
    return Params.for_cases() if params is None else params


def agreement(params: Params | None = None) -> pd.DataFrame:
    """:func:`fishlib.studies.validation_agreement`, its rows named by what they change.

    One fish, the population model against the individual one: with the mortality
    coefficient k1 as printed, and with k1 = 0. The column ``mortality_term`` says which
    reading of the printed mortality term the runs use (``params.mortality_term``): under
    ``"continuous"`` k1 = 0 switches the term off; under ``"deaths"`` only dying fish take
    biomass, so no row has a continuous term.

    Parameters
    ----------
    params : Params, optional
        The model's parameters; None: ``Params.for_cases()``.

    Examples
    --------
    >>> agreement()[["mortality_term", "k1", "max_rel_gap"]].round(4).values.tolist()
    [['continuous', 'k1 as printed', 0.0588], ['continuous', 'k1 = 0', 0.0]]
    """
    p = _params(params)
    out = studies.validation_agreement(p)
    k1 = out.pop("reading").map({"mortality term on": "k1 as printed", "mortality term off": "k1 = 0"})
    return pd.concat([pd.DataFrame({"mortality_term": p.mortality_term, "k1": k1}), out], axis=1)


def finals(runs: pd.DataFrame, alive: bool = True) -> pd.DataFrame:
    """The day-336 rows of :func:`fishlib.studies.validation_runs`: model, fish, total and mean weight.

    Parameters
    ----------
    runs : DataFrame
        :func:`fishlib.studies.validation_runs`: one row per (model, population, day).
    alive : bool, optional
        Keep the ``alive`` column (default True).

    Examples
    --------
    >>> finals(studies.validation_runs((1,)))[["model", "population", "mean_g"]].round(1).to_dict("list")
    {'model': ['individual', 'population'], 'population': [1, 1], 'mean_g': [10258.7, 9655.2]}
    """
    cols = ["model", "population", "total_g", "mean_g"] + (["alive"] if alive else [])
    return runs[runs.day == runs.day.max()][cols].reset_index(drop=True)


#: Display formats and headers of the chapter's tables (through :func:`fishlib.style.table`).
FORMATS = {"total_g": "d1", "mean_g": "d1", "max_rel_gap": "s3", "final_individual_g": "d1",
           "final_population_g": "d1"}
HEADERS = {"model": "model", "population": "fish", "total_g": "total [g]", "mean_g": "mean [g]", "alive": "alive",
           "mortality_term": "mortality term", "k1": "k1", "max_rel_gap": "largest gap [%]",
           "final_individual_g": "individual, day 336 [g]", "final_population_g": "population, day 336 [g]"}


def shown(df: pd.DataFrame) -> dict:
    """Keyword arguments of :func:`fishlib.style.table` for one of the chapter's tables (gaps in percent).

    Parameters
    ----------
    df : DataFrame
        One of the chapter's tables (``max_rel_gap`` as a fraction, shown in %).

    Examples
    --------
    >>> kw = shown(pd.DataFrame({"max_rel_gap": [0.0588], "mean_g": [1.0]}))
    >>> kw["data"]["max_rel_gap"].round(2).tolist(), kw["headers"]["max_rel_gap"]
    ([5.88], 'largest gap [%]')
    """
    data = df.copy()
    if "max_rel_gap" in data:
        data["max_rel_gap"] = 100 * data["max_rel_gap"]
    return {"data": data, "columns": {c: f for c, f in FORMATS.items() if c in data},
            "headers": {c: h for c, h in HEADERS.items() if c in data}}


def final_mean(n_fish: int, params: Params | None = None) -> float:
    """The printed model's mean weight on day 336 with ``n_fish`` fish, validation inputs (g).

    Parameters
    ----------
    n_fish : int
        Fish stocked (>= 1).

    params : Params, optional
        The model's parameters; None: ``Params.for_cases()``.

    Examples
    --------
    >>> round(final_mean(1), 1), round(final_mean(100), 1)
    (9655.2, 213.9)
    """
    w, _ = model.simulate_open_loop(W0, **studies.validation_inputs(), n_fish=n_fish, params=_params(params))
    return float(w[-1])


def crowding(target: float = MEASURED_FINAL_G, params: Params | None = None) -> int:
    """The smallest number of fish whose mean weight on day 336 is below ``target`` g (printed model).

    The mean weight falls with the head count, so a doubling bracket and a bisection over
    integers find it.

    Parameters
    ----------
    target : float, optional
        The mean weight on day 336, g (> 0; default :data:`MEASURED_FINAL_G`, the measured 433.33 g).

    params : Params, optional
        The model's parameters; None: ``Params.for_cases()``.

    Examples
    --------
    >>> crowding()
    39
    """
    target = check_real("target", target, 0.0, lo_open=True)
    lo, hi = 1, 2
    while final_mean(hi, params) > target:  # bracket, then bisect
        lo, hi = hi, 2 * hi
    while hi - lo > 1:
        mid = (lo + hi) // 2
        lo, hi = (mid, hi) if final_mean(mid, params) > target else (lo, mid)
    return hi


def numbers(params: Params | None = None) -> dict:
    """Every number the validation chapter's prose quotes, by its glue name (floats; the page formats them).

    Parameters
    ----------
    params : Params, optional
        The model's parameters; None: ``Params.for_cases()``.

    Examples
    --------
    >>> n = numbers()
    >>> round(n["val_printed_kg"], 1), round(n["val_slowdown"], 2), round(n["val_gap_pct"], 1), n["val_ex_p"]
    (22.2, 0.47, 5.9, 39)
    """
    if params is not None and not isinstance(params, Params):
        raise ValueError(f"params must be None or a fishlib Params, got {type(params).__name__}")
    p = _params(params)
    inputs = studies.validation_inputs()
    n = 336
    w, _ = model.simulate_open_loop(W0, np.ones(n), np.full(n, p.T_opt), np.full(n, 5.0), np.zeros(n),
                                    params=p, individual=True)  # optimal water, full ration
    gaps = agreement(p).set_index("k1")["max_rel_gap"]
    pop = finals(studies.validation_runs(params=p)).query("model == 'population'").set_index("population")["mean_g"]
    k1_daily = model.mortality(inputs["UIA"], p) / 100
    p_star = crowding(params=p)
    return {
        "val_printed_g": float(w[-1]), "val_printed_kg": float(w[-1]) / 1000, "val_slowdown": 10 ** (p.m - 1),
        "val_k1_low": float(model.mortality(inputs["UIA"].min(), p)),
        "val_k1_high": float(model.mortality(inputs["UIA"].max(), p)),
        "val_uia_max": float(inputs["UIA"].max()),
        "val_gap_pct": 100 * float(gaps["k1 as printed"]), "val_gap_off": float(gaps["k1 = 0"]),
        "val_mean_1": float(pop[1]), "val_mean_100": float(pop[100]), "val_mean_ratio": float(pop[1] / pop[100]),
        "val_ex_pred": 100 * float(1 - np.exp(-k1_daily.sum())),
        "val_ex_p": p_star, "val_ex_factor": p_star ** (p.m - 1),
        "val_ex_ratio": final_mean(p_star, p) / final_mean(1, p),
    }
