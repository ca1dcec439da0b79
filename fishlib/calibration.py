"""Calibration of the Cases' water profiles (not of the fish parameters).

The paper reports that bang-bang and PID keep f = 1 until about day 135. With the printed
model, rho = 1 and water held exactly at the optimum, bang-bang at 10 fish leaves f = 1 on
day 87. The paper holds temperature "around the optimal temperature" within "sub-optimal
profiles"; we read that as T(d) = 29.7 + A sin(2 pi (d - 1) / 56) degC with oxygen always
above DO_crit (so sigma = 1), and calibrate the swing A so that bang-bang first feeds less
than f = 1 on day 135.

For the first model fitted to the measured fish (``Params.single_fit()``) that rule has no useful
answer (the fish pass the reference in the first weeks; delaying that to day 135 keeps them
below it all season), and :func:`calibrate_case_water_to_reference` uses its analogue: the
swing at which one fish fed f = 1 ends the season at the reference's last weight.
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np

from .checks import check_instance, check_int, check_real
from .controllers import BangBang
from .params import Params
from .scenarios import CASE_WATER, WaterProfile, case
from .simulate import simulate


def _water(name: str, value) -> WaterProfile:
    return check_instance(name, value, WaterProfile, "a fishlib.scenarios.WaterProfile")


def _params(value, optional: bool = True):
    if value is None and optional:
        return None
    return check_instance("params", value, Params, "a fishlib Params" + (" or None" if optional else ""))


def _bracket(lo, hi, tol) -> tuple[float, float, float]:
    # a swing in degC: lo < hi, both >= 0; tol > 0 or the bisection never ends
    lo = check_real("lo", lo, 0.0)
    hi = check_real("hi", hi, 0.0)
    if not lo < hi:
        raise ValueError(f"lo must be below hi, got lo={lo!r}, hi={hi!r}")
    return lo, hi, check_real("tol", tol, 0.0, lo_open=True)


def first_reduced_feeding_day(water: WaterProfile, n_fish: int = 10, case_number: int = 1,
                              params: Params | None = None) -> float:
    """First day bang-bang feeds f < 1 (inf if it never does); ``params`` default: the Cases'.

    Parameters
    ----------
    water : WaterProfile
        The Case water.
    n_fish : int
        Fish stocked (>= 1).
    case_number : int
        The case, 1-3.
    params : Params, optional
        The model; None: the Cases' (``Params.for_cases()``).

    Examples
    --------
    >>> from fishlib.scenarios import CASE_WATER
    >>> first_reduced_feeding_day(CASE_WATER)  # the book's water: bang-bang first cuts the ration on day 135
    135.0
    """
    _water("water", water)
    _params(params)
    check_int("case_number", case_number, 1, 3)
    t = simulate(case(case_number, n_fish=n_fish, water=water, params=params), BangBang()).trajectory
    days = t.loc[t["f"] < 1.0, "day"]
    return float(days.min()) if len(days) else float("inf")


def calibrate_case_water(target_day: int = 135, base: WaterProfile = CASE_WATER, lo: float = 0.0,
                         hi: float = 8.0, tol: float = 0.01, params: Params | None = None) -> WaterProfile:
    """Smallest temperature swing A (bisection, to ``tol`` degC) whose switch day >= target_day.

    ``params`` are the fish the water is calibrated for (default: the Cases' printed model;
    ``Params.single_fit()`` for the calibrated model).

    Parameters
    ----------
    target_day : int
        The switch day to reach.
    base : WaterProfile
        The water whose temperature swing is calibrated (its other fields kept).
    lo, hi : float
        The bracket of the swing A searched, degC.
    tol : float
        Tolerance of the bisection, degC (> 0).
    params : Params, optional
        The model; None: the Cases' (``Params.for_cases()``).

    Examples
    --------
    Bisection in a bracket around the book's swing, to 0.04 degC:

    >>> calibrate_case_water(lo=4.0, hi=4.64, tol=0.04).T_amp  # the Cases' water, CASE_WATER
    4.32
    """
    if isinstance(target_day, bool) or not isinstance(target_day, (int, np.integer)) or not 1 <= target_day <= 336:
        raise ValueError(f"target_day must be an integer in [1, 336], got {target_day!r}")
    _water("base", base)
    lo, hi, tol = _bracket(lo, hi, tol)
    _params(params)
    if first_reduced_feeding_day(replace(base, T_amp=hi), params=params) < target_day:
        raise ValueError(f"no swing up to hi={hi} degC delays the switch to day {target_day}")
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        if first_reduced_feeding_day(replace(base, T_amp=mid), params=params) >= target_day:
            hi = mid
        else:
            lo = mid
    # reported to 0.01 degC: rounding hi down can cross below the threshold (an 84-day period
    # ends at 4.711, whose nearest 4.71 switches on day 134), so step up to the next hundredth
    amp = float(np.round(hi, 2))
    if amp < hi and first_reduced_feeding_day(replace(base, T_amp=amp), params=params) < target_day:
        amp = float(np.round(amp + 0.01, 2))
    return replace(base, T_amp=amp)


def full_ration_final_weight(water: WaterProfile, params: Params | None = None, case_number: int = 1) -> float:
    """Weight (g) at the season's end of one fish fed f = 1 every day in the Case's water.

    Parameters
    ----------
    water : WaterProfile
        The Case water.
    params : Params, optional
        The model; None: the Cases' (``Params.for_cases()``).
    case_number : int
        The case, 1-3.

    Examples
    --------
    >>> round(full_ration_final_weight(CASE_WATER))  # the printed model: 11 kg
    10960
    >>> round(full_ration_final_weight(CASE_WATER, Params.single_fit()), 1)  # the fitted fish
    113.6
    """
    _water("water", water)
    check_int("case_number", case_number, 1, 3)
    sc = case(case_number, n_fish=1, water=water, params=_params(params))
    from .model import simulate_open_loop

    w, _ = simulate_open_loop(sc.w0, np.ones(sc.n_days), sc.T, sc.DO, sc.UIA, n_fish=1, params=sc.params)
    return float(w[-1])


def calibrate_case_water_to_reference(params: Params, base: WaterProfile = CASE_WATER, lo: float = 0.0,
                                      hi: float = 8.0, tol: float = 0.01) -> WaterProfile:
    """Temperature swing A at which one fish fed f = 1 in Case 1 ends at the reference's last weight.

    Bisection to ``tol`` degC: Case water as good for growth as the pond's.

    The rule for a model fitted to the measured fish (:meth:`Params.calibrated`). The book's
    rule (bang-bang's first cut on day 135, :func:`calibrate_case_water`) is met there only
    by water so poor that the fish lag the reference from the fourth week on (see the
    results chapter).

    Parameters
    ----------
    params : Params
        The fitted fish.
    base : WaterProfile
        The water whose temperature swing is calibrated (its other fields kept).
    lo, hi : float
        The bracket of the swing A searched, degC.
    tol : float
        Tolerance of the bisection, degC (> 0).

    Examples
    --------
    A coarse bisection (to 0.25 degC; the default 0.01 gives 2.5):

    >>> calibrate_case_water_to_reference(Params.single_fit(), lo=2.0, hi=3.0, tol=0.25).T_amp
    2.38
    """
    _params(params, optional=False)
    _water("base", base)
    lo, hi, tol = _bracket(lo, hi, tol)
    target = float(case(1).reference[-1])
    if full_ration_final_weight(replace(base, T_amp=lo), params) < target:
        raise ValueError(f"even a swing of lo={lo} degC leaves the fish below the reference's {target:.1f} g")
    if full_ration_final_weight(replace(base, T_amp=hi), params) > target:
        raise ValueError(f"no swing up to hi={hi} degC brings the fish down to the reference's {target:.1f} g")
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        if full_ration_final_weight(replace(base, T_amp=mid), params) > target:
            lo = mid
        else:
            hi = mid
    return replace(base, T_amp=float(np.round(0.5 * (lo + hi), 2)))
