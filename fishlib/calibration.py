"""Calibration of the Cases' water profiles (not of the fish parameters).

The paper reports that bang-bang and PID keep f = 1 until about day 135. With the printed
model, rho = 1 and water held exactly at the optimum, bang-bang at 10 fish leaves f = 1 on
day 87. The paper holds temperature "around the optimal temperature" within "sub-optimal
profiles"; we read that as T(d) = 29.7 + A sin(2 pi (d - 1) / 56) degC with oxygen always
above DO_crit (so sigma = 1), and calibrate the swing A so that bang-bang first feeds less
than f = 1 on day 135.
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np

from .controllers import BangBang
from .scenarios import CASE_WATER, WaterProfile, case
from .simulate import simulate


def first_reduced_feeding_day(water: WaterProfile, n_fish: int = 10, case_number: int = 1) -> float:
    """First day bang-bang feeds f < 1 (inf if it never does)."""
    t = simulate(case(case_number, n_fish=n_fish, water=water), BangBang()).trajectory
    days = t.loc[t["f"] < 1.0, "day"]
    return float(days.min()) if len(days) else float("inf")


def calibrate_case_water(target_day: int = 135, base: WaterProfile = CASE_WATER, lo: float = 0.0,
                         hi: float = 8.0, tol: float = 0.01) -> WaterProfile:
    """Smallest temperature swing A (bisection, to ``tol`` degC) whose switch day >= target_day."""
    if not (1 <= target_day <= 336):
        raise ValueError(f"target_day must be in [1, 336], got {target_day!r}")
    if first_reduced_feeding_day(replace(base, T_amp=hi)) < target_day:
        raise ValueError(f"no swing up to hi={hi} degC delays the switch to day {target_day}")
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        if first_reduced_feeding_day(replace(base, T_amp=mid)) >= target_day:
            hi = mid
        else:
            lo = mid
    return replace(base, T_amp=float(np.round(hi, 2)))
