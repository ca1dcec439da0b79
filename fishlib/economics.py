"""The farmer's objective: the profit of a season, from a :class:`fishlib.simulate.Result`.

``profit = fish price x harvested biomass - feed price x feed fed - electricity price x energy of the
water actions``, with the margin per kg harvested (issue 22), for any season:
:func:`economic_summary` is a summary-like dict beside the summary's RMSE, food and FCR.

Every quantity is the season's own, read from its :class:`~fishlib.simulate.Result`; nothing
is refitted or recomputed from another model:

* **Feed** is the summary's feed in grams of feed (issue 18), the stock's: each day the
  farmer feeds f x the satiation intake of the fish alive that morning
  (:func:`fishlib.physiology.daily_feed` with the model the season ran, the accounting of
  ``summary["feed_g"]``). Decision: the stock's grams (what the farmer buys), not
  ``summary["feed_g"] x n_fish``: the summary's figure is per average fish (each day's stock
  feed over the fish alive that morning), so times the fish stocked it would bill dead fish.
  :func:`feed_fed_g` rebuilds the daily stock feed from the trajectory with the season's model
  and refuses (ValueError) if its per-fish sum is not the summary's ``feed_g``: the same
  numbers, to rounding, or an error saying which model to give.
* **Energy** is the pond's (:class:`fishlib.pond.Pond`): ``summary["energy_kwh"]`` of a season
  run with ``simulate(..., pond=Pond())``, heater or cooler (thermal kWh) plus aerators
  (electrical kWh), the base aeration every farm runs included. Exchange (m3) is not priced:
  no pumping-energy figure is sourced. A season without a pond has no energy model: it costs
  0 kWh if its water is the site's (the scenario's, or ``ambient``), and a season that set the
  water without a pond (MPC2 in the paper's loop) is refused with a ValueError, never priced at 0.
* **Prices** (:class:`Prices`, Thai baht, the country of the Dampin pond) with sourced defaults
  (:meth:`Prices.thailand`):

  - fish, 73.9 THB/kg farm gate: Tongsiri, Somkane, Sompong & Thiammueang, "A cost and benefit
    analysis of Nile tilapia culture in biofloc technology ... Chiang Mai, Thailand", Maejo Int. J.
    Energy Environ. Commun. 2(1), doi:10.54279/mijeec.v2i1.244952 (abstract): biofloc fish sold at
    85 THB/kg, "15 % increasing from Nile tilapia common culture", so 85 / 1.15 = 73.9 THB/kg for
    common culture (derived; the issue's year is not on the stored page).
  - feed, 28.4 THB/kg: *derived, not read*: the same abstract's feed cost, 58.34 % of 101,988 THB
    per pond for 1,425 kg harvested, over the FCR of river-cage tilapia in northern Thailand, 1.47
    kg feed/kg fish (Lebel et al. 2013, Natural Resources 4: 410-421, abstract):
    0.5834 x 101,988 / (1.47 x 1,425) = 28.4 THB/kg. No tilapia feed price per kg was found stated.
  - electricity, 4.18 THB/kWh: Thailand's power tariff in use to 31 Dec 2024 (Energy Regulatory
    Commission, reported by the Bangkok Post, "Regulator eyes opinion on new power tariff", Nov 2024).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .checks import check_instance, check_int, check_profile, check_real
from .params import Params
from .physiology import daily_feed


@dataclass(frozen=True)
class Prices:
    """Farm-gate fish price, feed price and electricity price, in one ``currency``.

    Examples
    --------
    >>> Prices.thailand()
    Prices(fish_per_kg=73.9, feed_per_kg=28.4, electricity_per_kwh=4.18, currency='THB')
    >>> Prices(-1.0, 28.4, 4.18)
    Traceback (most recent call last):
    ...
    ValueError: Prices.fish_per_kg must be a finite number in [0.0, inf], got -1.0
    """

    fish_per_kg: float
    feed_per_kg: float
    electricity_per_kwh: float
    currency: str = "THB"

    def __post_init__(self):
        for name in ("fish_per_kg", "feed_per_kg", "electricity_per_kwh"):
            check_real(f"Prices.{name}", getattr(self, name), 0.0)
        if not isinstance(self.currency, str) or not self.currency.strip():
            raise ValueError(f"Prices.currency must be a non-empty string, got {self.currency!r}")

    @classmethod
    def thailand(cls) -> "Prices":
        """The sourced Thai defaults (module docstring): 73.9 THB/kg fish, 28.4 THB/kg feed, 4.18 THB/kWh."""
        return cls(round(85.0 / 1.15, 1), round(0.5834 * 101988.0 / (1.47 * 1425.0), 1), 4.18, "THB")


def _result(result):
    from .simulate import Result

    return check_instance("result", result, Result, "a fishlib.simulate.Result")


def _harvest(result, harvest_day) -> int:
    n_days = result.scenario.n_days
    return n_days if harvest_day is None else check_int("harvest_day", harvest_day, 1, n_days)


def _ambient(result, ambient):
    sc = result.scenario
    if ambient is None:
        return {k: np.asarray(getattr(sc, k), float) for k in ("T", "DO", "UIA")}
    if not isinstance(ambient, dict) or set(ambient) != {"T", "DO", "UIA"}:
        raise ValueError(f"ambient must be None or a dict of daily 'T', 'DO', 'UIA' arrays, got {ambient!r:.80}")
    return {k: check_profile(f"ambient[{k!r}]", ambient[k], sc.n_days) for k in ("T", "DO", "UIA")}


def energy_kwh(result, harvest_day: int | None = None, ambient: dict | None = None) -> np.ndarray:
    """Daily energy (kWh) of the season's water actions up to ``harvest_day`` (0 after it).

    A season run in a pond: ``(|heat_w| + aeration_w) x 24 h`` of each day, the pond's own
    accounting; over the whole season it sums to ``summary["energy_kwh"]``. A season without
    a pond: zeros if the water the fish met is ``ambient`` (default the scenario's profiles;
    give the drawn water of a forecast-error season), a ValueError otherwise (the water was
    set without an energy model).

    Parameters
    ----------
    result : fishlib.simulate.Result
        A simulated season (:func:`fishlib.simulate`).

    harvest_day : int, optional
        The day the stock is harvested at the end of, 1 to the season's length; None: the last day.

    ambient : dict, optional
        The site's daily ``"T"``, ``"DO"``, ``"UIA"`` arrays (season length) for a season without a pond;
        None: the scenario's profiles.

    Examples
    --------
    >>> from fishlib import case, simulate
    >>> from fishlib.controllers import BangBang
    >>> from fishlib.pond import Pond
    >>> sc = case(1).first_days(10)
    >>> float(energy_kwh(simulate(sc, BangBang())).sum())   # the paper's loop: the site's water, no action
    0.0
    >>> r = simulate(sc, BangBang(), pond=Pond())
    >>> round(float(energy_kwh(r).sum()), 3), round(r.summary["energy_kwh"], 3)   # 2 W of base aeration
    (0.48, 0.48)
    """
    result = _result(result)
    n = _harvest(result, harvest_day)
    tr = result.trajectory
    out = np.zeros(len(tr))
    if "energy_kwh" in result.summary:
        out[:n] = (np.abs(tr["heat_w"].to_numpy(float)) + tr["aeration_w"].to_numpy(float))[:n] * 24.0 / 1000.0
        return out
    amb = _ambient(result, ambient)
    fed = tr["alive"].to_numpy() > 0          # an empty pond's water is the site's (simulate leaves it)
    for k in ("T", "DO", "UIA"):
        met = tr[k].to_numpy(float)
        if not np.allclose(met[fed], amb[k][fed], rtol=1e-12, atol=1e-12):
            raise ValueError(f"the season changed the water ({k} is not the site's) without a pond: run it with "
                             "simulate(..., pond=fishlib.pond.Pond()) to price its energy, or give ambient= the "
                             "water the site had")
    return out


def feed_fed_g(result, params: Params | None = None, harvest_day: int | None = None) -> np.ndarray:
    """Grams of feed the whole stock was fed each day up to ``harvest_day`` (0 after it).

    :func:`fishlib.physiology.daily_feed` of the trajectory (f, morning weight, fish alive,
    the water met) with ``params``, the model the season ran (default the scenario's, what
    :func:`fishlib.simulate` uses without ``params``): the feed behind ``summary["feed_g"]``.
    ValueError if the per-fish sum over the season is not the summary's (another model ran it).

    Examples
    --------
    >>> from fishlib import case, simulate
    >>> from fishlib.controllers import Constant
    >>> r = simulate(case(1, n_fish=2).first_days(20), Constant(1.0))
    >>> g = feed_fed_g(r)
    >>> bool(np.isclose(g.sum() / 2, r.summary["feed_g"])), float(feed_fed_g(r, harvest_day=1)[1:].sum())
    (True, 0.0)
    """
    result = _result(result)
    p = result.scenario.params if params is None else check_instance("params", params, Params, "a fishlib Params")
    n = _harvest(result, harvest_day)
    tr = result.trajectory
    cols = [tr[k].to_numpy(float) for k in ("f", "weight_g", "alive", "T", "DO", "UIA")]
    stock = daily_feed(*cols, p)
    alive = cols[2]
    per_fish = float(np.divide(stock, alive, out=np.zeros_like(stock), where=alive > 0).sum())
    want = float(result.summary["feed_g"])
    if not math.isclose(per_fish, want, rel_tol=1e-9, abs_tol=1e-9):
        raise ValueError(f"params: the trajectory's feed with this model is {per_fish:.6g} g per fish, the summary's "
                         f"feed_g {want:.6g}: give params= the model the season ran with (simulate's params)")
    stock[n:] = 0.0
    return stock


def harvest_biomass_g(result, harvest_day: int | None = None) -> float:
    """Biomass (g) at the end of ``harvest_day`` (default: the season's last day, ``summary["final_biomass_g"]``).

    Examples
    --------
    >>> from fishlib import case, simulate
    >>> from fishlib.controllers import BangBang
    >>> r = simulate(case(1), BangBang())
    >>> harvest_biomass_g(r) == r.summary["final_biomass_g"]
    True
    """
    result = _result(result)
    n = _harvest(result, harvest_day)
    if n == result.scenario.n_days:
        return float(result.summary["final_biomass_g"])
    return float(result.trajectory["biomass_g"].iloc[n])   # the morning after day n


#: The economic keys of a season (:func:`economic_summary`), beside the summary's RMSE, food and FCR.
ECONOMIC_KEYS = ("profit", "revenue", "feed_cost", "energy_cost", "margin_per_kg", "harvest_kg", "feed_kg",
                 "energy_kwh")


def economic_summary(result, prices: Prices | None = None, *, harvest_day: int | None = None,
                     params: Params | None = None, ambient: dict | None = None) -> dict:
    """The season's economics as a summary-like dict (:data:`ECONOMIC_KEYS`), money in ``prices.currency``.

    ``profit = fish price x harvest kg - feed price x feed kg - electricity price x kWh``;
    ``margin_per_kg`` is the profit per kg harvested (NaN when nothing is harvested: no margin
    exists, and a table shows the gap). Harvest: the end of ``harvest_day`` (default the last day).
    ``params``: the model the season ran (see :func:`feed_fed_g`); ``ambient``: see :func:`energy_kwh`.

    Parameters
    ----------
    result : fishlib.simulate.Result
        A simulated season (:func:`fishlib.simulate`).

    prices : Prices, optional
        Fish, feed and electricity prices; None: ``Prices.thailand()``.

    harvest_day : int, optional
        The day the stock is harvested at the end of, 1 to the season's length; None: the last day.

    params : Params, optional
        The model the season ran, for the feed (:func:`feed_fed_g`); None: the scenario's.

    ambient : dict, optional
        The site's daily ``"T"``, ``"DO"``, ``"UIA"`` arrays (season length) for a season without a pond;
        None: the scenario's profiles.

    Examples
    --------
    >>> from fishlib import case, simulate
    >>> from fishlib.controllers import BangBang
    >>> from fishlib.pond import Pond
    >>> from fishlib.params import Params
    >>> e = economic_summary(simulate(case(1, params=Params.calibrated()), BangBang(), pond=Pond()))
    >>> {k: round(e[k], 2) for k in ("revenue", "feed_cost", "energy_cost", "profit")}   # THB, 10 fish
    {'revenue': 286.42, 'feed_cost': 292.76, 'energy_cost': 67.42, 'profit': -73.76}
    """
    result = _result(result)
    prices = Prices.thailand() if prices is None else check_instance("prices", prices, Prices, "a fishlib Prices")
    feed_kg = float(feed_fed_g(result, params, harvest_day).sum()) / 1000.0
    kwh = float(result.summary["energy_kwh"]) if harvest_day is None and "energy_kwh" in result.summary else \
        float(energy_kwh(result, harvest_day, ambient).sum())
    harvest_kg = harvest_biomass_g(result, harvest_day) / 1000.0
    revenue = prices.fish_per_kg * harvest_kg
    feed_cost = prices.feed_per_kg * feed_kg
    energy_cost = prices.electricity_per_kwh * kwh
    net = revenue - feed_cost - energy_cost
    return {"profit": net, "revenue": revenue, "feed_cost": feed_cost, "energy_cost": energy_cost,
            "margin_per_kg": net / harvest_kg if harvest_kg > 0 else float("nan"), "harvest_kg": harvest_kg,
            "feed_kg": feed_kg, "energy_kwh": kwh}


def profit(result, prices: Prices | None = None, **options) -> float:
    """The season's profit (``economic_summary(result, prices, **options)["profit"]``).

    Parameters
    ----------
    result : fishlib.simulate.Result
        A simulated season (:func:`fishlib.simulate`).

    prices : Prices, optional
        Fish, feed and electricity prices; None: ``Prices.thailand()``.

    **options
        Passed on to :func:`economic_summary` (``harvest_day``, ``params``, ``ambient``).

    Examples
    --------
    >>> from fishlib import case, simulate
    >>> from fishlib.controllers import Constant
    >>> round(profit(simulate(case(1, n_fish=1).first_days(10), Constant(0.0))), 4)  # unfed: the fish, less lost weight
    0.4546
    """
    return economic_summary(result, prices, **options)["profit"]


__all__ = ["Prices", "ECONOMIC_KEYS", "economic_summary", "profit", "feed_fed_g", "energy_kwh", "harvest_biomass_g"]
