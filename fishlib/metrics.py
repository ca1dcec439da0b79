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

import math

import numpy as np

from .checks import check_real
from .model import _num


def _series(name: str, x, lo: float = -math.inf, n: int | None = None, pos: bool = False,
            like: str = "") -> np.ndarray:
    """A season's daily values: a non-empty 1-D float array, finite, >= lo (> lo if pos), of the
    length ``n`` of the argument ``like``."""
    try:
        arr = np.asarray(x, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a 1-D array of numbers, got {x!r:.80}") from None
    if arr.ndim != 1 or arr.size < 1:
        raise ValueError(f"{name} must be a 1-D array of at least one day, got shape {arr.shape}")
    if n is not None and arr.size != n:
        raise ValueError(f"{name} and {like} must have the same length (one value per day), got {arr.size} "
                         f"and {n}")
    if not np.isfinite(arr).all() or ((arr <= lo).any() if pos else (arr < lo).any()):
        bound = "" if lo == -math.inf else f" and {'>' if pos else '>='} {lo:g}"
        raise ValueError(f"{name} must be finite{bound} on every day, got {x!r:.80}")
    return arr


def rmse_pct(weight, reference) -> float:
    """Relative RMSE of the weight against the reference, in percent: 100 sqrt(mean(((w - w_ref)/w_ref)**2)).

    Parameters
    ----------
    weight : array_like
        Mean weight of the fish, g, one value a day (finite, >= 0).
    reference : array_like
        Reference weight, g, one value a day like ``weight`` (finite, > 0).

    Examples
    --------
    >>> round(rmse_pct([1.1, 0.9], [1.0, 1.0]), 6)
    10.0
    """
    w = _series("weight", weight, 0.0)
    r = _series("reference", reference, 0.0, w.size, pos=True, like="weight")
    return float(100.0 * np.sqrt(np.mean(((w - r) / r) ** 2)))


def food_g(f, weight, R: float) -> float:
    """Food fed to one average fish over the season, g: R sum(f w).

    Parameters
    ----------
    f : array_like
        Daily feeding rate (finite, >= 0).
    weight : array_like
        Mean weight each day, g, one per ``f``.
    R : float
        Ration, g of food per g of fish a day at f = 1 (``Params.R``; finite, >= 0).

    Examples
    --------
    >>> food_g([1.0, 0.5], [10.0, 20.0], R=0.1)
    2.0
    """
    f = _series("f", f, 0.0)
    weight = _series("weight", weight, 0.0, f.size, like="f")
    return float(check_real("R", R, 0.0) * np.sum(f * weight))


def fcr(f, weight, alive, R: float, biomass_start: float, biomass_end: float) -> float:
    """Feed conversion ratio: R sum(f w alive) / (biomass_end - biomass_start); inf if no gain.

    Parameters
    ----------
    f : array_like
        Daily feeding rate (finite, >= 0).
    weight : array_like
        Mean weight each day, g, one per ``f``.
    alive : array_like
        Fish alive each day (whole numbers), one per ``f``.
    R : float
        Ration, g of food per g of fish a day at f = 1 (``Params.R``; finite, >= 0).
    biomass_start : float
        Biomass at stocking, g (> 0).
    biomass_end : float
        Biomass at the end of the season, g (>= 0).

    Examples
    --------
    >>> fcr([1.0], [10.0], [10], 0.1, 100.0, 110.0)  # 10 g fed for 10 g gained
    1.0
    """
    f = _series("f", f, 0.0)
    weight, alive = _series("weight", weight, 0.0, f.size, like="f"), _series("alive", alive, 0.0, f.size, like="f")
    if (alive != np.floor(alive)).any():
        raise ValueError(f"alive must be whole numbers of fish, got {alive!r:.80}")
    R = check_real("R", R, 0.0)
    start = check_real("biomass_start", biomass_start, 0.0, lo_open=True)
    end = check_real("biomass_end", biomass_end, 0.0)
    food = float(R * np.sum(f * weight * alive))
    gain = end - start
    return food / gain if gain > 0 else float("inf")


def loss_from_peak(weight) -> float:
    """The largest fraction of its running peak the weight falls to below, over the season.

    max over days of 1 - w_d / max(w_1..w_d), among the days with fish (w > 0): the quantity a
    "dies when it has lost a fraction of its peak weight" rule would test.

    Parameters
    ----------
    weight : array_like
        Mean weight each day, g (>= 0; days without fish are 0).

    Examples
    --------
    >>> loss_from_peak([10.0, 20.0, 15.0, 30.0, 0.0])  # 20 g down to 15 g; the empty pond is not a loss
    0.25
    """
    w = _series("weight", weight, 0.0)
    w = w[w > 0]
    if w.size == 0:
        raise ValueError("weight must have at least one day with fish (w > 0)")
    return float(np.max(1.0 - w / np.maximum.accumulate(w)))


def stage_cost(weight, reference, f, lam: float):
    """((w - w_ref)/w_ref)**2 + lam f**2, elementwise: the MPC1 stage cost, minus the paper's RL reward.

    Numbers or numpy arrays (a cheap check: ``weight`` finite and >= 0, ``reference`` finite
    and > 0, ``f`` and ``lam`` finite and >= 0; ValueError otherwise).

    Parameters
    ----------
    weight : float or array
        Mean weight, g (finite, >= 0).
    reference : float or array
        Reference weight, g (finite, > 0).
    f : float or array
        Feeding rate (finite, >= 0).
    lam : float
        Weight of the feeding term (MPC1's 0.002; finite, >= 0).

    Examples
    --------
    >>> round(float(stage_cost(1.1, 1.0, 0.5, lam=0.002)), 6)
    0.0105
    """
    _num("weight", weight, 0.0)
    _num("reference", reference, 0.0, above=True)
    _num("f", f, 0.0)
    _num("lam", lam, 0.0)
    return _stage_cost(weight, reference, f, lam)


def _stage_cost(weight, reference, f, lam):
    # the unchecked kernel: numbers, numpy arrays or CasADi symbols (MPC1's horizon cost)
    e = (weight - reference) / reference
    return e * e + lam * f * f


def tracking_cost(weight, reference, f, lam: float) -> float:
    """The MPC1 stage cost summed over the season.

    Parameters
    ----------
    weight : array_like
        Mean weight of the fish, g, one value a day (finite, >= 0).
    reference : array_like
        Reference weight, g, one value a day like ``weight`` (finite, > 0).
    f : array_like
        Daily feeding rate, one per ``weight`` (finite, >= 0).
    lam : float
        Weight of the feeding term (MPC1's 0.002; finite, >= 0).

    Examples
    --------
    >>> round(tracking_cost([1.1, 1.0], [1.0, 1.0], [0.5, 0.0], lam=0.002), 6)
    0.0105
    """
    w = _series("weight", weight, 0.0)
    r = _series("reference", reference, 0.0, w.size, pos=True, like="weight")
    f = _series("f", f, 0.0, w.size, like="weight")
    return float(np.sum(stage_cost(w, r, f, check_real("lam", lam, 0.0))))


def full_ration_runs(f, days=None) -> list[tuple[int, int]]:
    """Stretches of consecutive days at the full ration f = 1, as (first day, last day).

    Parameters
    ----------
    f : array_like
        Daily feeding rate (finite, >= 0).
    days : array of int, optional
        The day number of each entry of ``f``; None: 1, 2, ...

    Examples
    --------
    >>> full_ration_runs([1, 1, 0.5, 1])
    [(1, 2), (4, 4)]
    """
    f = _series("f", f, 0.0)
    if days is None:
        days = np.arange(1, f.size + 1)
    else:
        days = np.asarray(days)
        if days.shape != f.shape or days.dtype.kind not in "iu":
            raise ValueError(f"days must be None or one integer day number per f ({f.size}), got {days!r:.80}")
    full = np.concatenate([[False], f >= 1.0, [False]]).astype(int)
    starts, ends = np.flatnonzero(np.diff(full) == 1), np.flatnonzero(np.diff(full) == -1) - 1
    return [(int(days[a]), int(days[b])) for a, b in zip(starts, ends)]


def longest_full_ration_run(f, days=None) -> tuple[int, int]:
    """The longest stretch at f = 1 as (first day, last day); (0, -1) if there is none.

    Parameters
    ----------
    f : array_like
        Daily feeding rate (finite, >= 0).
    days : array of int, optional
        The day number of each entry of ``f``; None: 1, 2, ...

    Examples
    --------
    >>> longest_full_ration_run([1, 1, 0.5, 1])
    (1, 2)
    """
    runs = full_ration_runs(f, days)
    return max(runs, key=lambda r: r[1] - r[0]) if runs else (0, -1)
