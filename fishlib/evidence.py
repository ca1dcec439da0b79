"""What the authors' public code implies for our tables, and two support tables of issue 8.

The authors published two repositories, ``ChahidAbderrazak/EMPC-based_control-for-Aquacuture``
(MATLAB, the MPC study) and ``ChahidAbderrazak/Q-Learning-in-aquaculture`` (Python, the
Q-learning study). We copy none of their code; we read four facts from it and measure each
with fishlib's own model (the book's page ``authors_code``):

1. Their growth function multiplies anabolism by ``b (1 - a) rho tau f`` only: ``h`` is set
   but unused, and ``sigma(DO)`` and ``v(UIA)`` are computed but unused, so DO and UIA do
   not change growth there. :func:`code_growth_params` emulates that with a ``Params``
   variant (``h = 1``; ``sigma = v = 1`` for every DO > 0 and UIA the seasons reach) whose
   mortality logistic is untouched, so deaths still see the real UIA.
2. Their temperature limits for the pond: ``T_min = 27.64``, ``T_max = 31.76`` degC with
   ``T_opt = 29.7`` (the pond's mean +- its standard deviation 2.06 degC):
   :data:`CODE_T_LIMITS`.
3. Their Q-learning script uses a ration ``R_max = 0.03``, a feed penalty ``lambda = 0.1`` in
   the reward and a weekly step ``dt = 7`` days: :data:`CODE_RL`. ``R`` enters only the food
   metric (``R f w``), not the dynamics, so a 3 % ration rescales every controller's food by
   0.3 and leaves its trajectory unchanged: :func:`ration_effect` checks that.
4. Tables 1 and 3 cannot both come from one ``rho``: :func:`fishlib.assumptions.rho_for_maximum_case`
   finds the rho that reproduces Table 1's maximum case, and :func:`reading_tables` runs
   Tables 1-3 with it.

Section 5 support: :func:`spike_table` (Case 3's UIA spike width and height against deaths
and RMSE) and :func:`profile_range` (bang-bang's food and RMSE over temperature periods, each
with its swing calibrated to the same day-135 switch).
"""
from __future__ import annotations

from dataclasses import replace
from typing import Callable

import numpy as np
import pandas as pd

from . import metrics
from .calibration import calibrate_case_water, first_reduced_feeding_day
from .checks import check_bool, check_each, check_instance, check_int, check_real
from .controllers import PID, BangBang
from .data import STOCKING_WEIGHT_G
from .model import simulate_open_loop, uia_for_mortality
from .params import Params
from .results import TABLE2_RUNS, run_table
from .scenarios import CASE_WATER, SPIKE_DAY, SPIKE_K1, WaterProfile, case, case_uia, sensitivity_inputs
from .simulate import simulate

REPOSITORIES = ("ChahidAbderrazak/EMPC-based_control-for-Aquacuture", "ChahidAbderrazak/Q-Learning-in-aquaculture")
#: The temperature limits of the authors' code for this pond (degC).
CODE_T_LIMITS = dict(T_min=27.64, T_opt=29.7, T_max=31.76)
#: The authors' Q-learning settings: ration, reward feed penalty, decision step (days).
CODE_RL = dict(R=0.03, lam=0.1, dt_days=7)
#: The Table 3 runs (Case 3 at 10 and 25 fish).
TABLE3_RUNS = ((3, 10), (3, 25))


def _params(name: str, value, optional: bool = True):
    if value is None and optional:
        return None
    return check_instance(name, value, Params, "a fishlib Params" + (" or None" if optional else ""))


def _readings(name: str, readings, second, what: str) -> dict:
    # a non-empty dict label -> (Params, second), where ``second`` checks the pair's second item
    if not isinstance(readings, dict) or not readings:
        raise ValueError(f"{name} must be a non-empty dict of label -> {what}, got {readings!r}")
    for label, pair in readings.items():
        if not (isinstance(pair, tuple) and len(pair) == 2):
            raise ValueError(f"{name}[{label!r}] must be a pair {what}, got {pair!r}")
        _params(f"{name}[{label!r}][0]", pair[0], optional=False)
        second(f"{name}[{label!r}][1]", pair[1])
    return readings


def code_growth_params(params: Params | None = None, h_unused: bool = True, water_unused: bool = True) -> Params:
    """``params`` as the authors' growth function uses them: ``h`` unused and/or DO, UIA unused.

    ``h_unused``: ``h = 1`` (their anabolism has no ``h`` factor). ``water_unused``:
    ``sigma = v = 1`` for every DO above 1e-9 mg/L and every UIA below 1000 mg/L
    (``DO_min = 0``, ``DO_crit = 1e-9``, ``UIA_crit = 1000``, ``UIA_max = 1001``); the mortality
    logistic (``Z``, ``beta``, ``eta``) is unchanged, so fish still die of the real UIA.
    Feed the inputs of a study from the original ``params`` (the DO and UIA ranges of the
    sensitivity study are built from these limits): see :func:`sensitivity_table_under`.

    Parameters
    ----------
    params : Params, optional
        The model; None: the Cases' (``Params.for_cases()``).
    h_unused : bool
        Set ``h = 1``.
    water_unused : bool
        Make sigma = v = 1 for every DO and UIA (see above).

    Examples
    --------
    >>> p = code_growth_params()
    >>> p.h, p.UIA_crit, p.Z == Params.for_cases().Z  # h unused, UIA harmless, deaths unchanged
    (1.0, 1000.0, True)
    """
    p = Params.for_cases() if params is None else _params("params", params)
    if check_bool("h_unused", h_unused):
        p = p.replace(h=1.0)
    if check_bool("water_unused", water_unused):
        p = p.replace(DO_min=0.0, DO_crit=1e-9, UIA_crit=1000.0, UIA_max=1001.0)
    return p


def code_t_limits_params(params: Params | None = None) -> Params:
    """``params`` (default: the Cases') with the authors' temperature limits 27.64-31.76 degC.

    Parameters
    ----------
    params : Params, optional
        The model; None: the Cases' (``Params.for_cases()``).

    Examples
    --------
    >>> p = code_t_limits_params()
    >>> p.T_min, p.T_opt, p.T_max
    (27.64, 29.7, 31.76)
    """
    p = Params.for_cases() if params is None else _params("params", params)
    return p.replace(**CODE_T_LIMITS)


def sensitivity_table_under(plant: Params, inputs: Params | None = None, n_fish: int = 10) -> pd.DataFrame:
    """Table 1 with the inputs built from ``inputs`` (default ``plant``) and grown by ``plant``.

    Same five open-loop cases and columns as :func:`fishlib.studies.sensitivity_table`
    (which is this function with ``inputs = plant``).

    Parameters
    ----------
    plant : Params
        The model that grows the fish.
    inputs : Params, optional
        The model the inputs are built from; None: ``plant``.
    n_fish : int
        Fish stocked (>= 1).

    Examples
    --------
    The authors' growth function (no h, no DO or UIA in growth) on the book's inputs:

    >>> table = sensitivity_table_under(code_growth_params(Params()), inputs=Params())
    >>> table[["case", "weight_g", "deaths"]].round(1)  # DO no longer matters
                   case  weight_g  deaths
    0      Maximum case   48206.7       0
    1    Time-varying f    7844.5       0
    2    Time-varying T    5758.2       0
    3   Time-varying DO   48206.7       0
    4  Time-varying UIA      11.6       9
    """
    plant, inputs = _params("plant", plant, optional=False), _params("inputs", inputs)
    n_fish = check_int("n_fish", n_fish, 1)
    rows = []
    for name, u in sensitivity_inputs(params=plant if inputs is None else inputs).items():
        w, alive = simulate_open_loop(STOCKING_WEIGHT_G, **u, n_fish=n_fish, params=plant)
        rows.append({"case": name, "n_fish": n_fish, "weight_g": float(w[-1] * alive[-1]),
                     "deaths": n_fish - int(alive[-1])})
    return pd.DataFrame(rows)


def feeding_controllers(mpc1: bool = True) -> dict[str, Callable]:
    """The Table 2 controllers rerun on the evidence page: bang-bang, PID and (optionally) MPC1.

    Q-learning is left out of the reruns (a training costs about 10 s a run); the ration
    and reward settings of the authors' Q-learning are measured by :func:`ration_effect`
    and :func:`qlearning_penalty`.

    Parameters
    ----------
    mpc1 : bool
        Include MPC1.

    Examples
    --------
    >>> list(feeding_controllers()), list(feeding_controllers(mpc1=False))
    (['Bang-bang', 'PID', 'MPC1'], ['Bang-bang', 'PID'])
    """
    ctrls: dict[str, Callable] = {"Bang-bang": BangBang, "PID": PID}
    if check_bool("mpc1", mpc1):
        from .controllers import MPC1

        ctrls["MPC1"] = MPC1
    return ctrls


def closed_loop_tables(params: Params, water: WaterProfile = CASE_WATER, mpc1: bool = True, mpc2: bool = True,
                       progress: bool = False) -> tuple[pd.DataFrame, dict]:
    """Tables 2 (bang-bang, PID, MPC1) and 3 (MPC2) under ``params`` and ``water``, in one table.

    Returns ``(table, results)`` as :func:`fishlib.results.run_table`; the table has the
    columns case, controller, deaths, n_fish, rmse_pct, food_g, table (2 or 3).

    Parameters
    ----------
    params : Params
        The model of the plant and the controllers.
    water : WaterProfile
        The Case water (default :data:`fishlib.scenarios.CASE_WATER`).
    mpc1, mpc2 : bool
        Include MPC1 (Table 2) and MPC2 (Table 3).
    progress : bool
        Show progress bars.

    Examples
    --------
    Table 2's bang-bang and PID runs (without MPC1 and MPC2, to be quick):

    >>> table, results = closed_loop_tables(Params.for_cases(), mpc1=False, mpc2=False)
    >>> len(table), len(results)
    (8, 8)
    >>> table.loc[[4], ["case", "controller", "deaths", "n_fish", "rmse_pct"]].round(2)
         case controller  deaths  n_fish  rmse_pct
    4  Case 3  Bang-bang       1      10      17.3
    """
    check_bool("mpc2", mpc2)
    check_bool("progress", progress)
    t2, res = run_table(feeding_controllers(mpc1), TABLE2_RUNS, progress=progress, water=water, params=params)
    t2["table"] = 2
    frames = [t2]
    if mpc2:
        from .controllers import MPC2

        t3, res3 = run_table({"MPC2": MPC2}, TABLE3_RUNS, progress=progress, water=water, params=params)
        t3["table"] = 3
        frames.append(t3)
        res.update(res3)
    return pd.concat(frames, ignore_index=True), res


def ration_effect(results: dict, R: float = CODE_RL["R"]) -> pd.DataFrame:
    """Food of each season in ``results`` with the ration ``R`` instead of its own.

    ``R`` enters only the food metric (the trajectory does not depend on it), so the
    seasons are not rerun: the food is recomputed from each trajectory, and the RMSE is the
    season's own. ``results`` maps (case, controller, fish) to a Result, as
    :func:`closed_loop_tables` returns it. Columns: case, controller, n_fish, rmse_pct,
    food_g (the season's ration), food_at_R_g, ratio.

    Parameters
    ----------
    results : dict
        (case, controller, fish) -> Result, as :func:`closed_loop_tables` returns.
    R : float
        The ration to recompute the food with (>= 0).

    Examples
    --------
    >>> sc = case(1)
    >>> month = sc.first_days(30)
    >>> results = {("Case 1", "Bang-bang", 10): simulate(month, BangBang())}
    >>> ration_effect(results)[["food_g", "food_at_R_g", "ratio"]].round(3)  # R = 0.03 instead of 0.1
       food_g  food_at_R_g  ratio
    0  39.991       11.997    0.3
    """
    from .simulate import Result

    if not isinstance(results, dict) or not results:
        raise ValueError(f"results must be a non-empty dict of (case, controller, fish) -> Result, got {results!r}")
    for k, r in results.items():
        if not (isinstance(k, tuple) and len(k) == 3):
            raise ValueError(f"results' keys must be (case, controller, fish) triples, got {k!r}")
        check_instance(f"results[{k!r}]", r, Result, "a fishlib Result")
    R = check_real("R", R, 0.0, lo_open=True)
    rows = []
    for (c, ctrl, n), r in results.items():
        t = r.trajectory
        food_R = metrics.food_g(t["f"], t["weight_g"], R)
        rows.append({"case": c, "controller": ctrl, "n_fish": n, "rmse_pct": r.summary["rmse_pct"],
                     "food_g": r.summary["food_g"], "food_at_R_g": food_R, "ratio": food_R / r.summary["food_g"]})
    return pd.DataFrame(rows)


def qlearning_penalty(lams=(0.002, CODE_RL["lam"])) -> pd.DataFrame:
    """What the reward's feed penalty lambda asks of the agent, per lambda.

    The reward is ``-(e**2 + lambda f**2)``. ``break_even_error_pct``: the tracking error
    whose squared cost equals the penalty of the full ration, ``100 sqrt(lambda)``; below it,
    a day at f = 1 costs more reward than the error it could remove. ``full_minus_low``: the
    reward a day at f = 1 gives up against f = 0.1, the lowest feeding level.

    Parameters
    ----------
    lams : sequence of float
        Feed penalties lambda (>= 0).

    Examples
    --------
    >>> qlearning_penalty().round(3)  # the book's 0.002 and the authors' 0.1
         lam  break_even_error_pct  full_minus_low
    0  0.002                 4.472           0.002
    1  0.100                31.623           0.099
    """
    rows = []
    for lam in check_each("lams", lams, lambda n, v: check_real(n, v, 0.0)):
        rows.append({"lam": float(lam), "break_even_error_pct": 100.0 * float(np.sqrt(lam)),
                     "full_minus_low": float(lam * (1.0 - 0.1 ** 2))})
    return pd.DataFrame(rows)


def decisions_per_season(dt_days: int = CODE_RL["dt_days"], n_days: int = 336) -> int:
    """Feeding decisions in a season with one decision every ``dt_days`` days.

    Parameters
    ----------
    dt_days : int
        Days between decisions, in [1, n_days].
    n_days : int
        Days of the season (>= 1).

    Examples
    --------
    >>> decisions_per_season(), decisions_per_season(1)  # the authors' weekly step, ours daily
    (48, 336)
    """
    n_days = check_int("n_days", n_days, 1)
    if isinstance(dt_days, bool) or not (isinstance(dt_days, (int, np.integer)) and 1 <= dt_days <= n_days):
        raise ValueError(f"dt_days must be an integer in [1, {n_days}], got {dt_days!r}")
    return int(np.ceil(n_days / dt_days))


def qlearning_with_code_settings(number: int = 1, n_fish: int = 10, episodes: int = 4096, seed: int = 0,
                                 lams=(0.002, CODE_RL["lam"]), progress: bool = False) -> pd.DataFrame:
    """Q-learning trained with each reward feed penalty in ``lams`` (the book's 0.002, the authors' 0.1).

    Daily decisions (our environment; the authors' weekly step is not emulated). Columns:
    lam, rmse_pct, food_g (R = 0.10), food_at_code_R_g (R = 0.03), mean_f.

    Parameters
    ----------
    number : int
        The case, 1-3.
    n_fish : int
        Fish stocked (>= 1).
    episodes : int
        Training episodes (>= 1).
    seed : int
        Seeds the trainings.
    lams : sequence of float
        Feed penalties of the reward (>= 0).
    progress : bool
        Show progress bars.

    Examples
    --------
    A short training (16 episodes; the book trains 4096) with the authors' penalty:

    >>> qlearning_with_code_settings(episodes=16, lams=(0.1,)).round(3)
       lam  rmse_pct    food_g  food_at_code_R_g  mean_f
    0  0.1    44.261  1731.934            519.58   0.534
    """
    from .results import trained_agents

    lams = check_each("lams", lams, lambda n, v: check_real(n, v, 0.0))
    sc = case(number, n_fish=n_fish)
    rows = []
    # the book's lam is the Q-learning chapter's agent (trained once per build); the others train together
    agents = trained_agents([(sc, episodes, seed, dict(lam=lam)) for lam in lams], progress)
    for lam, agent in zip(lams, agents):
        r = simulate(sc, agent)
        t = r.trajectory
        rows.append({"lam": lam, "rmse_pct": r.summary["rmse_pct"], "food_g": r.summary["food_g"],
                     "food_at_code_R_g": metrics.food_g(t["f"], t["weight_g"], CODE_RL["R"]),
                     "mean_f": float(t["f"].mean())})
    return pd.DataFrame(rows)


# --- section 5 support --------------------------------------------------------------------

def spike_scenario(width: int, height: float, n_fish: int = 10, centre: int = SPIKE_DAY, keep_peak: bool = True,
                   params: Params | None = None, water: WaterProfile = CASE_WATER):
    """Case 3 with its UIA spike widened to ``width`` days (odd, centred on ``centre``) at ``height`` mg/L.

    Outside the spike the UIA is Case 2's (0.035 + 0.02 sin(2 pi d / 56) mg/L), as in
    :func:`fishlib.scenarios.case`. ``keep_peak`` (default): the centre day keeps Case 3's
    one-day peak (``uia_for_mortality(18)`` = 0.654 mg/L, or ``height`` if higher), so the
    widened spike is a shoulder around the book's peak, and the deaths of 1/10 and 4/25 stay
    as long as the shoulder kills no one (k1 < 10 %/day at 10 fish, below about 0.59 mg/L).
    ``keep_peak=False``: a flat spike at ``height``. ``width = 1`` with ``keep_peak`` and a
    height up to the peak's is the book's Case 3.

    Parameters
    ----------
    width : int
        Days of the spike (odd, >= 1).
    height : float
        UIA of the spike, mg/L (>= 0).
    n_fish : int
        Fish stocked (>= 1).
    centre : int
        Day the spike is centred on.
    keep_peak : bool
        Keep Case 3's one-day peak on the centre day (see :func:`spike_scenario`).
    params : Params, optional
        The model; None: the Cases' (``Params.for_cases()``).
    water : WaterProfile
        The Case water (default :data:`fishlib.scenarios.CASE_WATER`).

    Examples
    --------
    >>> sc = spike_scenario(3, 0.5)  # days 74-76 at 0.5 mg/L, day 75 keeps the 0.654 mg/L peak
    >>> sc.UIA[72:77].round(3).tolist()
    [0.054, 0.5, 0.654, 0.5, 0.051]
    """
    if isinstance(width, bool) or not isinstance(width, (int, np.integer)) or width < 1 or width % 2 == 0:
        raise ValueError(f"width must be an odd positive number of days, got {width!r}")
    real = isinstance(height, (int, float, np.integer, np.floating)) and not isinstance(height, (bool, np.bool_))
    if not (real and np.isfinite(height) and height >= 0):
        raise ValueError(f"height must be a finite UIA >= 0 mg/L, got {height!r}")
    centre = check_int("centre", centre)
    check_bool("keep_peak", keep_peak)
    sc = case(3, n_fish=n_fish, params=params, water=water)
    half = width // 2
    if centre - half < sc.days[0] or centre + half > sc.days[-1]:
        raise ValueError(f"a spike of {width} days centred on day {centre} leaves the season")
    uia = case_uia(2, sc.days)
    uia[(sc.days >= centre - half) & (sc.days <= centre + half)] = height
    if keep_peak:
        uia[sc.days == centre] = max(float(height), float(uia_for_mortality(SPIKE_K1)))
    return sc.replace(UIA=uia)


def spike_table(widths=(1, 3, 5, 9, 17), heights=(0.48, 0.55, 0.62, 0.70), n_fish=(10, 25),
                controller: Callable = BangBang, keep_peak: bool = True, params: Params | None = None) -> pd.DataFrame:
    """Deaths and RMSE of Case 3 for each spike width (days) and height (mg/L) and stock.

    The spikes of :func:`spike_scenario` (``keep_peak`` as there), run with ``controller``
    (default bang-bang, whose Case 3 RMSE is the paper's 27.7 %). Columns: width_days,
    height_mg_L, n_fish, deaths, rmse_pct, food_g.

    Parameters
    ----------
    widths : sequence of int
        Spike widths, days (odd).
    heights : sequence of float
        Spike heights, mg/L.
    n_fish : sequence of int
        Stocks.
    controller : callable
        Controller factory (default bang-bang).
    keep_peak : bool
        Keep Case 3's one-day peak on the centre day (see :func:`spike_scenario`).
    params : Params, optional
        The model; None: the Cases' (``Params.for_cases()``).

    Examples
    --------
    >>> spike_table(widths=(1, 3), heights=(0.55,), n_fish=(10,)).round(2)
       width_days  height_mg_L  n_fish  deaths  rmse_pct   food_g
    0           1         0.55      10       1     17.30  3426.64
    1           3         0.55      10       1     19.77  3473.93
    """
    widths = check_each("widths", widths, lambda n, v: check_int(n, v, 1))
    heights = check_each("heights", heights, lambda n, v: check_real(n, v, 0.0))
    n_fish = check_each("n_fish", n_fish, lambda n, v: check_int(n, v, 1))
    if not callable(controller):
        raise ValueError(f"controller must be a controller class or factory, got {controller!r}")
    check_bool("keep_peak", keep_peak)
    _params("params", params)
    rows = []
    for w in widths:
        for hgt in heights:
            for n in n_fish:
                r = simulate(spike_scenario(int(w), float(hgt), int(n), keep_peak=keep_peak, params=params),
                             controller())
                rows.append({"width_days": int(w), "height_mg_L": float(hgt), "n_fish": int(n),
                             "deaths": r.summary["deaths"], "rmse_pct": r.summary["rmse_pct"],
                             "food_g": r.summary["food_g"]})
    return pd.DataFrame(rows)


def profile_range(periods=(28.0, 42.0, 56.0, 84.0, 112.0, 168.0), target_day: int = 135, cases=(1, 2, 3),
                  n_fish: int = 10, params: Params | None = None, progress: bool = False) -> pd.DataFrame:
    """Bang-bang's food and RMSE for temperature profiles of other periods, same switch day.

    For each period the swing A of T = 29.7 + A sin(2 pi (d - 1) / period) is calibrated as
    the book calibrates :data:`fishlib.scenarios.CASE_WATER` (the smallest A whose bang-bang
    season, Case 1 at 10 fish, first feeds f < 1 on ``target_day`` or later:
    :func:`fishlib.calibration.calibrate_case_water`); oxygen is the book's. Then bang-bang
    runs each Case. A period for which no swing up to 8 degC reaches the target has NaN
    rows. Columns: period_days, T_amp_degC, switch_day, case, deaths, rmse_pct, food_g.

    Parameters
    ----------
    periods : sequence of float
        Temperature periods, days (> 0).
    target_day : int
        The switch day each swing is calibrated to.
    cases : sequence of int
        The cases run, 1-3.
    n_fish : int
        Fish stocked (>= 1).
    params : Params, optional
        The model; None: the Cases' (``Params.for_cases()``).
    progress : bool
        Show progress bars.

    Examples
    --------
    The book's own period (56 days) gives back the book's swing and Case 1:

    >>> profile_range(periods=(56.0,), cases=(1,)).round(2)
       period_days  T_amp_degC  switch_day    case  deaths  rmse_pct   food_g
    0         56.0        4.32       135.0  Case 1       0     16.34  3499.95
    """
    from .progress import tqdm

    # checked here: calibrate_case_water's ValueError below means "no swing reaches the target"
    periods = check_each("periods", periods, lambda n, v: check_real(n, v, 0.0, lo_open=True))
    if isinstance(target_day, bool) or not isinstance(target_day, (int, np.integer)) or not 1 <= target_day <= 336:
        raise ValueError(f"target_day must be an integer in [1, 336], got {target_day!r}")
    cases = check_each("cases", cases, lambda n, v: check_int(n, v, 1, 3))
    n_fish = check_int("n_fish", n_fish, 1)
    params = _params("params", params)
    check_bool("progress", progress)
    rows = []
    for period in tqdm(periods, desc="periods", disable=not progress, leave=False):
        base = replace(CASE_WATER, T_period=float(period))
        try:
            water = calibrate_case_water(target_day, base=base, params=params)
        except ValueError:
            water = None
        for c in cases:
            row = {"period_days": float(period), "case": f"Case {c}"}
            if water is None:
                rows.append({**row, "T_amp_degC": np.nan, "switch_day": np.nan, "deaths": np.nan,
                             "rmse_pct": np.nan, "food_g": np.nan})
                continue
            r = simulate(case(c, n_fish=n_fish, water=water, params=params), BangBang())
            rows.append({**row, "T_amp_degC": water.T_amp,
                         "switch_day": first_reduced_feeding_day(water, n_fish, 1, params),
                         "deaths": r.summary["deaths"], "rmse_pct": r.summary["rmse_pct"],
                         "food_g": r.summary["food_g"]})
    cols = ["period_days", "T_amp_degC", "switch_day", "case", "deaths", "rmse_pct", "food_g"]
    return pd.DataFrame(rows)[cols]


def rho_for_table1_maximum(target_g: float | None = None, n_fish: int = 10, xtol: float = 1e-9) -> float:
    """The rho whose Table 1 maximum case ends at the paper's total weight.

    :func:`fishlib.assumptions.rho_for_maximum_case` with ``target_g`` defaulting to the
    paper's maximum case as data/paper_tables.csv holds it.

    Parameters
    ----------
    target_g : float, optional
        Total weight (g); None reads Table 1's maximum case (7922.9 g).
    n_fish : int
        Fish stocked.
    xtol : float
        Absolute tolerance on rho, in (0, 1].

    Examples
    --------
    >>> rho_for_table1_maximum(target_g=1.0)
    Traceback (most recent call last):
    ...
    ValueError: target_g must be between 114.1 and 26379.4 g
    """
    from .assumptions import rho_for_maximum_case
    from .results import paper_table

    if target_g is None:
        t1 = paper_table(1)
        target_g = float(t1.loc[t1["case"] == "Maximum case", "weight_g"].iloc[0])
    return rho_for_maximum_case(target_g, n_fish, xtol)


def readings_table(readings: dict, mpc2: bool = True, progress: bool = False) -> tuple[pd.DataFrame, dict]:
    """Tables 2-3 (bang-bang, PID; MPC2 unless ``mpc2`` is False) under several readings.

    ``readings`` maps a label to ``(params, water)``. Returns ``(long, results)``: one row
    per reading and run (columns reading, table, case, controller, n_fish, deaths,
    rmse_pct, food_g) and the Results keyed by (reading, case, controller, fish). MPC1 is
    not rerun: it costs about ten bang-bang seasons a run and tracks like bang-bang in
    the book's tables.

    Parameters
    ----------
    readings : dict
        Label -> ``(params, water)``.
    mpc2 : bool
        Include MPC2.
    progress : bool
        Show progress bars.

    Examples
    --------
    >>> long, results = readings_table({"book": (Params.for_cases(), CASE_WATER)}, mpc2=False)
    >>> len(results)
    8
    >>> long.loc[[0, 4], ["reading", "case", "controller", "deaths"]]
      reading    case controller  deaths
    0    book  Case 1  Bang-bang       0
    4    book  Case 3  Bang-bang       1
    """
    _readings("readings", readings, lambda n, v: check_instance(n, v, WaterProfile, "a WaterProfile"),
              "(params, water)")
    check_bool("mpc2", mpc2)
    check_bool("progress", progress)
    from .progress import tqdm

    frames, results = [], {}
    for label, (params, water) in tqdm(readings.items(), desc="readings", disable=not progress, leave=False):
        t, res = closed_loop_tables(params, water, mpc1=False, mpc2=mpc2)
        t.insert(0, "reading", label)
        frames.append(t)
        results.update({(label, *k): v for k, v in res.items()})
    return pd.concat(frames, ignore_index=True), results


def side_by_side(long: pd.DataFrame, metric: str, paper: bool = True) -> pd.DataFrame:
    """One column per reading for ``metric`` (rows: case, controller, fish), and the paper's.

    Parameters
    ----------
    long : pandas.DataFrame
        The long table of :func:`readings_table`.
    metric : str
        The metric column shown.
    paper : bool
        Add the paper's column.

    Examples
    --------
    >>> long = pd.DataFrame({"reading": ["book", "code"], "case": ["Case 1", "Case 1"],
    ...                      "controller": ["Bang-bang", "Bang-bang"], "n_fish": [10, 10],
    ...                      "rmse_pct": [16.34, 20.0]})
    >>> side_by_side(long, "rmse_pct")
         case controller  n_fish   book  code   paper
    0  Case 1  Bang-bang      10  16.34  20.0  14.109
    """
    keys = ["case", "controller", "n_fish"]
    check_instance("long", long, pd.DataFrame, "a DataFrame (readings_table's long table)")
    if not isinstance(metric, str):
        raise TypeError(f"metric must be a column name (a string), got {metric!r}")
    missing = [c for c in ["reading", *keys, metric] if c not in long.columns]
    if missing:
        raise ValueError(f"long lacks the columns {missing} (metric={metric!r})")
    check_bool("paper", paper)
    wide = long.pivot_table(index=keys, columns="reading", values=metric, sort=False).reset_index()
    wide.columns.name = None
    wide = wide[keys + list(dict.fromkeys(long["reading"]))]
    if paper:
        from .results import paper_table

        pt = pd.concat([paper_table(2), paper_table(3)], ignore_index=True)[keys + [metric]]
        wide = wide.merge(pt.rename(columns={metric: "paper"}), on=keys, how="left")
    return wide


def table1_readings(readings: dict) -> pd.DataFrame:
    """Table 1's final total weight (g) under several readings, beside the paper's.

    ``readings`` maps a label to ``(plant params, input params or None)`` as
    :func:`sensitivity_table_under` takes them. Columns: case, one per reading, paper.

    Parameters
    ----------
    readings : dict
        Label -> ``(plant params, input params or None)``.

    Examples
    --------
    >>> table1_readings({"code": (code_growth_params(Params()), Params())}).round(1)
                   case     code   paper
    0      Maximum case  48206.7  7922.9
    1    Time-varying f   7844.5  4549.2
    2    Time-varying T   5758.2  1220.2
    3   Time-varying DO  48206.7  4759.2
    4  Time-varying UIA     11.6     0.1
    """
    from .results import paper_table

    _readings("readings", readings, lambda n, v: _params(n, v), "(plant params, input params or None)")
    out = None
    for label, (plant, inputs) in readings.items():
        t = sensitivity_table_under(plant, inputs)[["case", "weight_g"]].rename(columns={"weight_g": label})
        out = t if out is None else out.merge(t, on="case")
    return out.merge(paper_table(1)[["case", "weight_g"]].rename(columns={"weight_g": "paper"}), on="case")
