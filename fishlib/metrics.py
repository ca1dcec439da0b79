"""Season metrics, computed from a trajectory only.

* RMSE % = 100 sqrt(mean(((w - w_ref) / w_ref)**2)) over the season's mornings, the relative
  tracking error the paper's MPC cost uses.
* food (g) = sum over days of R f w: the ration of one average fish (R = 0.10 of body weight
  at f = 1), as the paper's orders of magnitude imply (a few kg per fish and season).
* deaths = fish stocked - fish alive at the end of the season.
* FCR (feed conversion ratio, -) = food fed to the whole stock / biomass gained, with food
  R f w per fish alive each day and the gain = final biomass - stocked biomass (the
  "economic" FCR farmers quote: fish that died count as not gained). inf when nothing was
  gained.
"""
from __future__ import annotations

import numpy as np


def rmse_pct(weight, reference) -> float:
    """Relative RMSE of the weight against the reference, in percent: 100 sqrt(mean(((w - w_ref)/w_ref)**2)).

    Examples
    --------
    >>> round(rmse_pct([1.1, 0.9], [1.0, 1.0]), 6)
    10.0
    """
    w, r = np.asarray(weight, float), np.asarray(reference, float)
    return float(100.0 * np.sqrt(np.mean(((w - r) / r) ** 2)))


def food_g(f, weight, R: float) -> float:
    """Food fed to one average fish over the season, g: R sum(f w).

    Examples
    --------
    >>> food_g([1.0, 0.5], [10.0, 20.0], R=0.1)
    2.0
    """
    return float(R * np.sum(np.asarray(f, float) * np.asarray(weight, float)))


def fcr(f, weight, alive, R: float, biomass_start: float, biomass_end: float) -> float:
    """Feed conversion ratio: R sum(f w alive) / (biomass_end - biomass_start); inf if no gain.

    Examples
    --------
    >>> fcr([1.0], [10.0], [10], 0.1, 100.0, 110.0)  # 10 g fed for 10 g gained
    1.0
    """
    food = float(R * np.sum(np.asarray(f, float) * np.asarray(weight, float) * np.asarray(alive, float)))
    gain = float(biomass_end) - float(biomass_start)
    return food / gain if gain > 0 else float("inf")


def stage_cost(weight, reference, f, lam: float):
    """((w - w_ref)/w_ref)**2 + lam f**2, elementwise: the MPC1 stage cost, minus the paper's RL reward.

    Examples
    --------
    >>> round(float(stage_cost(1.1, 1.0, 0.5, lam=0.002)), 6)
    0.0105
    """
    e = (weight - reference) / reference
    return e * e + lam * f * f


def tracking_cost(weight, reference, f, lam: float) -> float:
    """The MPC1 stage cost summed over the season.

    Examples
    --------
    >>> round(tracking_cost([1.1, 1.0], [1.0, 1.0], [0.5, 0.0], lam=0.002), 6)
    0.0105
    """
    w, r, f = (np.asarray(x, float) for x in (weight, reference, f))
    return float(np.sum(stage_cost(w, r, f, lam)))


def full_ration_runs(f, days=None) -> list[tuple[int, int]]:
    """Stretches of consecutive days at the full ration f = 1, as (first day, last day).

    Examples
    --------
    >>> full_ration_runs([1, 1, 0.5, 1])
    [(1, 2), (4, 4)]
    """
    f = np.asarray(f, float)
    days = np.arange(1, f.size + 1) if days is None else np.asarray(days)
    full = np.concatenate([[False], f >= 1.0, [False]]).astype(int)
    starts, ends = np.flatnonzero(np.diff(full) == 1), np.flatnonzero(np.diff(full) == -1) - 1
    return [(int(days[a]), int(days[b])) for a, b in zip(starts, ends)]


def longest_full_ration_run(f, days=None) -> tuple[int, int]:
    """The longest stretch at f = 1 as (first day, last day); (0, -1) if there is none.

    Examples
    --------
    >>> longest_full_ration_run([1, 1, 0.5, 1])
    (1, 2)
    """
    runs = full_ration_runs(f, days)
    return max(runs, key=lambda r: r[1] - r[0]) if runs else (0, -1)
