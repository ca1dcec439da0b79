"""Argument checks shared by every module: a clear ValueError naming the argument and its range."""
from __future__ import annotations

import math

import numpy as np


def _interval(lo, hi, lo_open, hi_open) -> str:
    return f"{'(' if lo_open else '['}{lo}, {hi}{')' if hi_open else ']'}"


def check_real(name: str, value, lo: float = -math.inf, hi: float = math.inf, lo_open: bool = False,
               hi_open: bool = False) -> float:
    """``value`` as a float if it is a finite real number in the interval, else ValueError.

    Examples
    --------
    >>> check_real("alpha", 0.5, 0, 1)
    0.5
    >>> check_real("alpha", 2, 0, 1)
    Traceback (most recent call last):
    ...
    ValueError: alpha must be a finite number in [0, 1], got 2
    """
    ok = isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, bool)
    ok = ok and math.isfinite(value)
    ok = ok and (value > lo if lo_open else value >= lo) and (value < hi if hi_open else value <= hi)
    if not ok:
        raise ValueError(f"{name} must be a finite number in {_interval(lo, hi, lo_open, hi_open)}, got {value!r}")
    return float(value)


def check_int(name: str, value, lo: float = -math.inf, hi: float = math.inf) -> int:
    """``value`` as an int if it is an integer (not a bool) in [lo, hi], else ValueError.

    Examples
    --------
    >>> check_int("n", 3, 1, 10)
    3
    """
    ok = isinstance(value, (int, np.integer)) and not isinstance(value, bool) and lo <= value <= hi
    if not ok:
        raise ValueError(f"{name} must be an integer in [{lo}, {hi}], got {value!r}")
    return int(value)


def check_choice(name: str, value, choices):
    """``value`` if it is one of ``choices``, else ValueError listing them.

    Examples
    --------
    >>> check_choice("solver", "ipopt", ("ipopt", "sqpmethod"))
    'ipopt'
    """
    # compared by type and value, so an array or a float never matches a string choice by accident
    if not any(value is c or (isinstance(value, type(c)) and value == c) for c in choices):
        raise ValueError(f"{name} must be one of {tuple(choices)}, got {value!r}")
    return value


def check_bool(name: str, value) -> bool:
    """``value`` as a bool if it is True or False (numpy's too), else ValueError.

    Examples
    --------
    >>> check_bool("retry", True)
    True
    """
    if not isinstance(value, (bool, np.bool_)):
        raise ValueError(f"{name} must be True or False, got {value!r}")
    return bool(value)


def check_instance(name: str, value, cls, what: str | None = None):
    """``value`` if it is an instance of ``cls``, else ValueError naming its type.

    Examples
    --------
    >>> check_instance("options", {}, dict)
    {}
    """
    if not isinstance(value, cls):
        raise ValueError(f"{name} must be {what or 'a ' + cls.__name__}, got {type(value).__name__}")
    return value


def check_seed(name: str, value) -> int:
    """A seed: an integer >= 0 (not a bool), else ValueError.

    Examples
    --------
    >>> check_seed("seed", 7)
    7
    """
    return check_int(name, value, 0)


def check_pair(name: str, pair, lo: float = -math.inf, hi: float = math.inf) -> tuple[float, float]:
    """A (low, high) pair of finite numbers in [lo, hi] with low < high, else ValueError.

    Examples
    --------
    >>> check_pair("bounds['T']", (20, 34))
    (20.0, 34.0)
    """
    if not (isinstance(pair, (tuple, list)) and len(pair) == 2):
        raise ValueError(f"{name} must be a (low, high) pair, got {pair!r}")
    a = check_real(f"{name}[0]", pair[0], lo, hi)
    b = check_real(f"{name}[1]", pair[1], lo, hi)
    if not a < b:
        raise ValueError(f"{name} must have low < high, got {pair!r}")
    return (a, b)


def check_reals(name: str, values, n: int, lo: float = -math.inf, hi: float = math.inf) -> tuple[float, ...]:
    """A tuple or list of exactly ``n`` finite numbers in [lo, hi], as a tuple of floats.

    Examples
    --------
    >>> check_reals("lams", [0.1, 0.2], 2, 0.0)
    (0.1, 0.2)
    """
    if not (isinstance(values, (tuple, list)) and len(values) == n):
        raise ValueError(f"{name} must be {n} numbers, got {values!r}")
    return tuple(check_real(f"{name}[{i}]", v, lo, hi) for i, v in enumerate(values))


def check_keys(name: str, given, allowed) -> dict:
    """``given`` as a dict if it is None or a dict with keys among ``allowed``, else ValueError.

    Examples
    --------
    >>> check_keys("rates", {"DO": 1.0}, ("f", "T", "DO", "UIA"))
    {'DO': 1.0}
    """
    if given is not None and not (isinstance(given, dict) and set(given) <= set(allowed)):
        raise ValueError(f"{name} must be a dict with keys among {tuple(allowed)}, got {given!r}")
    return dict(given or {})


def check_increasing(name: str, values, lo: float = -math.inf, hi: float = math.inf, min_size: int = 1,
                     lo_open: bool = False) -> np.ndarray:
    """A strictly increasing 1-D float array of at least ``min_size`` finite values in the interval.

    Examples
    --------
    >>> check_increasing("feed_levels", [0.1, 0.5, 1.0], 0.1, 1.0, min_size=2).tolist()
    [0.1, 0.5, 1.0]
    """
    arr = np.asarray(values, dtype=float)
    if arr.ndim != 1 or arr.size < min_size:
        raise ValueError(f"{name} must be a 1-D sequence of at least {min_size} values, got {values!r}")
    tol = 1e-12
    inside = (arr > lo if lo_open else arr >= lo - tol).all() and (arr <= hi + tol).all()
    if not np.isfinite(arr).all() or not inside:
        raise ValueError(f"{name} must lie in {_interval(lo, hi, lo_open, False)}, got {values!r}")
    if np.any(np.diff(arr) <= 0):
        raise ValueError(f"{name} must be strictly increasing, got {values!r}")
    return arr


def check_profile(name: str, values, n: int, lo: float | None = None) -> np.ndarray:
    """One finite value per day (shape ``(n,)``, ``>= lo`` if given) as a read-only float array.

    Examples
    --------
    >>> check_profile("DO", [5.0, 6.0], 2, 0.0).tolist()
    [5.0, 6.0]
    """
    arr = np.array(values, dtype=float)
    if arr.shape != (n,):
        raise ValueError(f"{name} must have one value per day ({n}), got shape {arr.shape}")
    if not np.isfinite(arr).all():
        raise ValueError(f"{name} must be finite on every day (found NaN or inf)")
    if lo is not None and (arr < lo).any():
        raise ValueError(f"{name} must be >= {lo:g} on every day")
    arr.setflags(write=False)
    return arr
