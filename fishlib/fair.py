"""A fair fight (issue 20): water every controller must meet, its variability's choice measured, deaths that depend on decisions.

* :func:`fair_settings`: the settings of a study in which no controller sets the water (a
  :class:`fishlib.pond.Pond` in every setting), the variable water's measured spread is the
  season's total (``WaterModel.pond(around="scenario", spread="total")``) and forecast error
  has its own columns: the same drawn water with a perfect forecast, the seasonal mean and
  persistence (see :class:`fishlib.sweep.Setting`'s ``forecast``).
* :func:`phi_sensitivity`: the variable water's autocorrelation ``phi`` is our choice (the
  pond's data has no time series); this runs the same seasons at several ``phi``.
* :func:`ammonia_deaths`: a setting where feeding and water decisions change deaths: in the
  pond the ammonia of the feed (excreted, and the uneaten part) adds to the background, so
  on the Case 3 spike a well-fed pond carries more ammonia, and exchange dilutes it.

Design audit, who sees and sets what in the pond (``simulate(..., pond=Pond())``):

============  ======================================  ==============================  ==================
controller    sees                                    sets                            water it meets
============  ======================================  ==============================  ==================
bang-bang     morning weight (or the last sample)     f                               the pond's
PID           same                                    f                               the pond's
Q-learning    same (binned error)                     f                               the pond's
open loop     nothing                                 f                               the pond's
MPC1          weight, morning water, a forecast of    f                               the pond's
              the disturbance (Setting.forecast)
MPC2          weight (its model predicts no water     f and T/DO/UIA setpoints; the   the pond's (the
              error)                                  pond's actuators forecast the   setpoints missed by
                                                      weather (Setting.forecast)      weather and limits)
============  ======================================  ==============================  ==================

Every controller's feeding changes its own water (respiration, ammonia of the feed). No
controller sees the disturbance ahead except through its forecast: ``"perfect"`` gives MPC1
(and MPC2's actuators) the drawn water itself, ``"seasonal"`` its seasonal mean,
``"persistence"`` today's water (MPC1) or yesterday's weather (the actuators).
"""
from __future__ import annotations

import math

import numpy as np
import pandas as pd

from .checks import check_bool, check_int, check_real
from .pond import Pond
from .sweep import Setting, run_study
from .water import PHI, WaterModel

#: The autocorrelations :func:`phi_sensitivity` tries by default: none, weak, the study's, strong.
PHIS = (0.0, 0.5, PHI, 0.97)


def fair_settings(pond: Pond | None = None, phi: float = PHI, weighing: bool = True, water: bool = True) -> list[Setting]:
    """The fair study's settings, every one in the pond (``pond`` default :class:`Pond()`).

    ``"model error"`` (the scenario's water, known), ``"noisy weighing"`` (5 fish weekly,
    when ``weighing``) and ``"variable water"`` (total spread, autocorrelation ``phi``, the
    seasonal-mean forecast; when ``water``). The box plants' study: ``weighing=False,
    water=False``. The forecast columns on identical water come from
    :func:`forecast_study` (one ``run_study`` per forecast with one seed): in one
    ``run_study`` each (plant, setting) pair has its own seed, hence its own water.

    Examples
    --------
    >>> [s.name for s in fair_settings()]
    ['model error', 'noisy weighing', 'variable water']
    >>> [s.name for s in fair_settings(weighing=False, water=False)]
    ['model error']
    """
    from .measurement import Sampling

    pond = Pond() if pond is None else pond
    if not isinstance(pond, Pond):
        raise ValueError(f"pond must be None or a fishlib.pond.Pond, got {type(pond).__name__}")
    out = [Setting("model error", pond=pond)]
    if check_bool("weighing", weighing):
        out.append(Setting("noisy weighing", measurement=Sampling(k=5, every=7), pond=pond))
    model = WaterModel.pond(phi=check_real("phi", phi, 0.0, 1.0, hi_open=True), around="scenario", spread="total")
    return out + ([Setting("variable water", water=model, pond=pond)] if check_bool("water", water) else [])


def forecast_settings(pond: Pond | None = None, phi: float = PHI) -> list[Setting]:
    """The same variable water (total spread) with a perfect, a seasonal-mean and a persistence forecast.

    Run each with the *same* ``run_study`` seed, one ``run_study`` call per setting, and the
    plants meet identical water in the three: the difference is the forecast alone.

    Examples
    --------
    >>> [s.forecast for s in forecast_settings()]
    ['perfect', 'seasonal', 'persistence']
    """
    pond = Pond() if pond is None else pond
    water = WaterModel.pond(phi=check_real("phi", phi, 0.0, 1.0, hi_open=True), around="scenario", spread="total")
    return [Setting(f"water, {f} forecast", water=water, pond=pond, forecast=f)
            for f in ("perfect", "seasonal", "persistence")]


def forecast_study(scenario, plants, controllers: dict, pond: Pond | None = None, phi: float = PHI, seed: int = 0,
                   **kw) -> pd.DataFrame:
    """The forecast columns on identical water: one ``run_study`` per forecast, all with ``seed``.

    Every (plant, forecast) cell meets the same drawn water and the same weighing noise, so
    a controller's difference between two forecast columns is the forecast's alone.

    Examples
    --------
    >>> from fishlib import case
    >>> from fishlib.controllers import BangBang
    >>> sc = case(1).first_days(20)
    >>> df = forecast_study(sc, [sc.params], {"bang-bang": BangBang()}, progress=False)
    >>> df["setting"].tolist(), df["rmse_pct"].nunique()   # bang-bang has no forecast: one value
    (['water, perfect forecast', 'water, seasonal forecast', 'water, persistence forecast'], 1)
    """
    frames = [run_study(scenario, plants, controllers, [s], seed=seed, **kw) for s in forecast_settings(pond, phi)]
    return pd.concat(frames, ignore_index=True)


def phi_sensitivity(scenario, controllers: dict, phis=PHIS, n: int = 20, pond: Pond | None = None, seed: int = 0,
                    metric: str = "rmse_pct", **kw) -> pd.DataFrame:
    """Mean ``metric`` per controller and autocorrelation ``phi`` over ``n`` water draws (seasonal forecast).

    Each phi gets ``n`` seasons of the scenario's own plant in variable water (total spread,
    in ``pond``, default :class:`Pond()`), with the same seeds for every phi and controller:
    the same normal draws, differently correlated. Columns: phi, controller, n, mean, sd,
    and ``change`` (mean minus the mean at the study's :data:`fishlib.water.PHI`, when it is
    among ``phis``, else NaN).

    Examples
    --------
    >>> from fishlib import case
    >>> from fishlib.controllers import Constant
    >>> sc = case(1).first_days(30)
    >>> t = phi_sensitivity(sc, {"f=1": Constant(1.0)}, phis=(0.0, 0.9), n=2, progress=False)
    >>> t[["phi", "n"]].values.tolist()
    [[0.0, 2.0], [0.9, 2.0]]
    """
    n = check_int("n", n, 1)
    if isinstance(phis, (str, bytes)) or not hasattr(phis, "__iter__"):
        raise ValueError(f"phis must be a sequence of autocorrelations in [0, 1), got {phis!r}")
    phis = [check_real("phis", float(p), 0.0, 1.0, hi_open=True) for p in phis]
    if not phis:
        raise ValueError("phis must hold at least one autocorrelation in [0, 1)")
    pond = Pond() if pond is None else pond
    rows = []
    for phi in phis:
        s = Setting(f"phi={phi:g}", water=WaterModel.pond(phi=phi, around="scenario", spread="total"), pond=pond)
        df = run_study(scenario, [scenario.params] * n, controllers, [s], seed=seed, **kw)
        for c, g in df.groupby("controller", sort=False):
            x = g[metric].to_numpy(float)
            rows.append({"phi": phi, "controller": c, "n": len(x), "mean": float(x.mean()),
                         "sd": float(x.std(ddof=1)) if len(x) > 1 else float("nan")})
    out = pd.DataFrame(rows)
    ref = out[out["phi"] == PHI].set_index("controller")["mean"] if PHI in phis else None
    out["change"] = [r["mean"] - ref[r["controller"]] if ref is not None else np.nan for _, r in out.iterrows()]
    return out


def ammonia_deaths(controllers: dict | None = None, density: float = 1.0, days: int | None = None,
                   params=None) -> pd.DataFrame:
    """Deaths by controller in Case 3 in a pond stocked at ``density`` fish/m2 (issue 20, item 8).

    Why they differ: in the pond the feed's ammonia (excreted, and the uneaten part) adds to
    the background, so on the Case 3 spike (0.654 mg/L UIA alone, k1 = 18 %/day: one fish of
    ten under the floor rule) the water of a well-fed pond carries more: k1 rises steeply
    (it is 50 %/day at 0.8 mg/L) and more fish die. How much a controller feeds, and
    whether it exchanges water (MPC2 dilutes the spike), decide how many. ``density``
    default: Dampin et al.'s 1 fish/m2. ``controllers`` default: bang-bang, feeding f = 1
    and f = 0.3, and MPC2. ``params`` default :meth:`Params.for_cases` (the paper's fish
    and its floor deaths rule).

    Examples
    --------
    >>> from fishlib.controllers import Constant
    >>> t = ammonia_deaths({"f=1": Constant(1.0), "f=0.3": Constant(0.3)}, days=80)
    >>> t[["controller", "deaths"]].values.tolist()
    [['f=1', 2], ['f=0.3', 1]]
    """
    from .controllers import MPC2, BangBang, Constant
    from .params import Params
    from .scenarios import case
    from .simulate import simulate

    if controllers is None:
        controllers = {"bang-bang": BangBang(), "f = 1": Constant(1.0), "f = 0.3": Constant(0.3), "MPC2": MPC2()}
    if not isinstance(controllers, dict) or not controllers:
        raise ValueError(f"controllers must be None or a non-empty dict of label -> controller, got {controllers!r:.80}")
    pond = Pond(density=check_real("density", density, 0.0, lo_open=True))
    sc = case(3, params=Params.for_cases() if params is None else params)
    if days is not None:
        sc = sc.first_days(days)
    rows = []
    for label, ctrl in controllers.items():
        r = simulate(sc, ctrl, pond=pond)
        tr = r.trajectory
        rows.append({"controller": label, "deaths": r.summary["deaths"], "n_fish": r.summary["n_fish"],
                     "food_g": r.summary["food_g"], "UIA_max": float(tr["UIA"].max()),
                     "UIA_mean": float(tr["UIA"].mean()), "exchange_m3": r.summary["exchange_m3"],
                     "energy_kwh": r.summary["energy_kwh"]})
    return pd.DataFrame(rows)


def calibrate_k_N(scenario, pond: Pond | None = None, controller=None, target: float | None = None,
                  lo: float = 0.01, hi: float = 20.0) -> float:
    """The pond's ammonia removal ``k_N`` (1/day) at which a season's mean total ammonia is ``target``.

    The one rate of the ammonia balance the data can anchor: Dampin et al. (2012) measured a
    season mean of 0.83 mg/L total ammonia (``target`` default, from
    ``data/tilapia_pond_conditions_dampin2012.csv``) in the pond whose fish the calibration
    fits. ``controller`` default ``Constant(1.0)``: the full ration, the feeding that grows the
    calibrated fish along the measured curve. Bisection on log k_N in [lo, hi]; the mean TAN
    falls as k_N grows. Raises ValueError when the target is outside what [lo, hi] can give.

    Examples
    --------
    >>> from fishlib import Params, case
    >>> sc = case(1, params=Params.for_cases()).first_days(60)
    >>> k = calibrate_k_N(sc, target=0.5)
    >>> from fishlib import simulate
    >>> from fishlib.controllers import Constant
    >>> round(float(simulate(sc, Constant(1.0), pond=Pond(k_N=k)).trajectory["TAN"].mean()), 3)
    0.5
    """
    from .controllers import Constant
    from .data import load_pond_conditions
    from .simulate import simulate

    pond = Pond() if pond is None else pond
    if not isinstance(pond, Pond):
        raise ValueError(f"pond must be None or a fishlib.pond.Pond, got {type(pond).__name__}")
    controller = Constant(1.0) if controller is None else controller
    if target is None:
        target = float(load_pond_conditions().loc["ammonia", "mean"])
    target = check_real("target", target, 0.0, lo_open=True)
    lo, hi = check_real("lo", lo, 0.0, lo_open=True), check_real("hi", hi, lo, lo_open=True)

    def mean_tan(k):
        return float(simulate(scenario, controller, pond=pond.replace(k_N=k)).trajectory["TAN"].mean())

    m_lo, m_hi = mean_tan(lo), mean_tan(hi)
    if not m_hi <= target <= m_lo:
        raise ValueError(f"target must be in [{m_hi:.4g}, {m_lo:.4g}] mg/L (the mean TAN for k_N in [{lo}, {hi}]), "
                         f"got {target}")
    a, b = math.log(lo), math.log(hi)
    for _ in range(40):
        mid = 0.5 * (a + b)
        if mean_tan(math.exp(mid)) > target:
            a = mid
        else:
            b = mid
    return math.exp(0.5 * (a + b))


__all__ = ["fair_settings", "forecast_settings", "forecast_study", "phi_sensitivity", "ammonia_deaths", "calibrate_k_N",
           "PHIS"]
