"""Open-loop studies of the model chapters: validation (paper Fig. 2) and sensitivity (Table 1)."""
from __future__ import annotations

import numpy as np
import pandas as pd

from .checks import check_int
from .data import SEASON_DAYS, STOCKING_WEIGHT_G
from .model import simulate_open_loop
from .params import Params
from .scenarios import sensitivity_inputs

POPULATIONS = (1, 5, 10, 50, 100)


def _params(params, default) -> Params:
    if params is None:
        return default()
    if not isinstance(params, Params):
        raise ValueError(f"params must be None or a fishlib Params, got {type(params).__name__}")
    return params


def validation_inputs(n_days: int = SEASON_DAYS) -> dict:
    """Non-toxic time-varying inputs inside the paper's ranges, for the validation runs.

    f between 0.6 and 1, T around the optimum 29.7 +/- 3 degC, DO between 1.5 and 3.5 mg/L,
    UIA between 0 and 0.05 mg/L (below critical: no fish dies, as in the paper's Fig. 2b).

    Parameters
    ----------
    n_days : int
        Days of the season (>= 1).

    Examples
    --------
    >>> u = validation_inputs()
    >>> sorted(u), round(float(u["f"].min()), 3), round(float(u["UIA"].max()), 3)
    (['DO', 'T', 'UIA', 'f'], 0.6, 0.05)
    """
    d = np.arange(check_int("n_days", n_days, 1))
    return dict(f=0.8 + 0.2 * np.sin(2 * np.pi * d / 60), T=29.7 + 3 * np.sin(2 * np.pi * d / 90),
                DO=2.5 + np.sin(2 * np.pi * d / 30), UIA=0.025 + 0.025 * np.sin(2 * np.pi * d / 45))


def validation_runs(populations=POPULATIONS, params: Params | None = None, w0: float = STOCKING_WEIGHT_G) -> pd.DataFrame:
    """Tidy runs of the population model for each population, plus the individual model.

    Columns: day (0 = stocking), model ("population" or "individual"), population,
    mean_g, total_g, alive.

    Parameters
    ----------
    populations : sequence of int
        The stocks compared (the paper's 1, 5, 10, 50, 100).
    params : Params, optional
        The model; None: ``Params.for_cases()``.
    w0 : float
        Stocking weight, g.

    Examples
    --------
    >>> runs = validation_runs((1,))
    >>> final = runs.groupby(["model", "population"])["mean_g"].last().round(1)
    >>> final.to_dict()  # one fish: the population model's (k1/100) xi term is the gap
    {('individual', 1): 10258.7, ('population', 1): 9655.2}
    """
    p = _params(params, Params.for_cases)
    if isinstance(populations, (str, bytes)) or not hasattr(populations, "__len__") or len(populations) < 1:
        raise ValueError(f"populations must be a non-empty sequence of fish counts, got {populations!r:.80}")
    populations = [check_int(f"populations[{i}]", n, 1) for i, n in enumerate(populations)]
    u = validation_inputs()
    frames = []
    w, _ = simulate_open_loop(w0, **u, n_fish=1, params=p, individual=True)
    frames.append(pd.DataFrame({"day": np.arange(w.size), "model": "individual", "population": 1, "mean_g": w,
                                "total_g": w, "alive": 1}))
    for n in populations:
        w, alive = simulate_open_loop(w0, **u, n_fish=n, params=p)
        frames.append(pd.DataFrame({"day": np.arange(w.size), "model": "population", "population": n,
                                    "mean_g": w, "total_g": w * alive, "alive": alive}))
    return pd.concat(frames, ignore_index=True)


def validation_agreement(params: Params | None = None) -> pd.DataFrame:
    """Largest relative gap between the p = 1 population model and the individual model.

    Rows: with the printed mortality term (k1/100) xi on, and with it off (eta moved far
    away so k1 = 0): the second must be zero to rounding, the first is the mortality term's
    own effect over the season.

    Parameters
    ----------
    params : Params, optional
        The model; None: ``Params.for_cases()``.

    Examples
    --------
    >>> validation_agreement()[["reading", "max_rel_gap"]].round(4)
                  reading  max_rel_gap
    0   mortality term on       0.0588
    1  mortality term off       0.0000
    """
    p = _params(params, Params.for_cases)
    rows = []
    for label, q in (("mortality term on", p), ("mortality term off", p.replace(eta=30.0))):
        runs = validation_runs((1,), q)
        ind = runs.loc[runs.model == "individual", "mean_g"].to_numpy()
        pop = runs.loc[runs.model == "population", "mean_g"].to_numpy()
        rel = np.abs(pop - ind) / ind
        rows.append({"reading": label, "max_rel_gap": float(rel.max()), "final_individual_g": float(ind[-1]),
                     "final_population_g": float(pop[-1])})
    return pd.DataFrame(rows)


def sensitivity_runs(n_fish: int = 10, params: Params | None = None, w0: float = STOCKING_WEIGHT_G) -> dict:
    """Open-loop seasons of the five sensitivity cases: name -> (inputs, mean weight, alive).

    Parameters
    ----------
    n_fish : int
        Fish stocked (>= 1).
    params : Params, optional
        The model; None: ``Params()``.
    w0 : float
        Stocking weight, g.

    Examples
    --------
    >>> u, w, alive = sensitivity_runs()["Time-varying UIA"]
    >>> round(float(w[-1]), 1), int(alive[-1])  # 9 of 10 fish die
    (2.5, 1)
    """
    p = _params(params, Params)
    out = {}
    for name, u in sensitivity_inputs(params=p).items():
        w, alive = simulate_open_loop(w0, **u, n_fish=n_fish, params=p)
        out[name] = (u, w, alive)
    return out


def sensitivity_table(n_fish: int = 10, params: Params | None = None) -> pd.DataFrame:
    """Table 1: final total fish weight (g) and deaths among ``n_fish`` for the five cases.

    Parameters
    ----------
    n_fish : int
        Fish stocked (>= 1).
    params : Params, optional
        The model; None: ``Params()``.

    Examples
    --------
    >>> t = sensitivity_table()
    >>> t[["case", "deaths"]].values.tolist()
    [['Maximum case', 0], ['Time-varying f', 0], ['Time-varying T', 0], ['Time-varying DO', 0], ['Time-varying UIA', 9]]
    """
    n_fish = check_int("n_fish", n_fish, 1)
    rows = []
    for name, (_, w, alive) in sensitivity_runs(n_fish, params).items():
        rows.append({"case": name, "n_fish": n_fish, "weight_g": float(w[-1] * alive[-1]),
                     "deaths": n_fish - int(alive[-1])})
    return pd.DataFrame(rows)


def controller_sweep(scenario, variants: dict, key: str = "variant", progress: bool = True):
    """One closed-loop season per variant: ``variants`` maps a label to a controller factory.

    Returns ``(table, results)``: one summary row per variant (deaths, n_fish, rmse_pct,
    food_g, failed_solves, and the season's mean T, mean DO and highest UIA), and the
    Results by label. Used by the MPC chapters' lambda and target sweeps. ``key`` names the
    table's label column: any column name.

    Parameters
    ----------
    scenario : Scenario
        The season.
    variants : dict
        Label -> controller factory (a class or a callable making a controller).
    key : str
        Name of the label column.
    progress : bool
        Show a progress bar.

    Examples
    --------
    >>> import fishlib as fl
    >>> from fishlib.controllers import Constant
    >>> table, res = controller_sweep(fl.case(1), {"f=0.5": lambda: Constant(0.5), "f=1": lambda: Constant(1.0)},
    ...                               progress=False)
    >>> table[["variant", "deaths"]].values.tolist()
    [['f=0.5', 0], ['f=1', 0]]
    >>> bool(table.food_g[1] > table.food_g[0])
    True
    """
    from .checks import check_bool
    from .progress import tqdm
    from .scenarios import Scenario
    from .simulate import ROW_KEYS, simulate

    if not isinstance(scenario, Scenario):
        raise ValueError(f"scenario must be a fishlib Scenario, got {type(scenario).__name__}")
    if not (isinstance(variants, dict) and variants and all(callable(m) for m in variants.values())):
        raise ValueError(f"variants must be a non-empty dict of label -> controller factory, got {variants!r:.80}")
    if not isinstance(key, str) or not key or key in ROW_KEYS + ("failed_solves", "T_mean", "DO_mean", "UIA_max"):
        raise ValueError(f"key must be a column name not among the summary's, got {key!r}")
    progress = check_bool("progress", progress)
    rows, results = [], {}
    for label, make in tqdm(variants.items(), desc="sweep", disable=not progress, leave=False):
        r = simulate(scenario, make())
        t = r.trajectory
        results[label] = r
        rows.append({**r.row(ROW_KEYS + ("failed_solves",), **{key: label}), "T_mean": t["T"].mean(),
                     "DO_mean": t["DO"].mean(), "UIA_max": t["UIA"].max()})
    return pd.DataFrame(rows), results


# The robustness study's sweep engine (issue 9), re-exported so the chapters call one module.
from .measurement import Sampling  # noqa: E402, F401  (re-exported: the sweep engine)
from .plants import IndividualFish, box_plants, gaussian_plants  # noqa: E402, F401  (re-exported: the sweep engine)
from .sweep import Setting, load_study, run_study, save_study  # noqa: E402, F401  (re-exported: the sweep engine)
from .water import WaterModel  # noqa: E402, F401  (re-exported: the sweep engine)
