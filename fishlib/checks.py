"""Argument checks shared by every module: a clear ValueError naming the argument and its range.

A checker's own arguments are checked too: a ``name`` that is not a string, or bounds that
are not numbers, raise a TypeError naming that argument (a caller's bug, not a bad value).
"""
from __future__ import annotations

import math

import numpy as np


def _name(name) -> str:
    if not isinstance(name, str):
        raise TypeError(f"name must be a string (the checked argument's name), got {name!r}")
    return name


def _bound(which: str, bound, whole: bool = False) -> None:
    # a bound may be infinite, not NaN: lo below +inf, hi above -inf. lo > hi is allowed: an
    # empty range (e.g. an index into an empty axis) rejects every value, naming the value
    if isinstance(bound, (bool, np.bool_)) or not isinstance(bound, (int, float, np.integer, np.floating)):
        raise TypeError(f"{which} must be a number, got {bound!r}")
    if math.isnan(bound) or (which == "lo" and bound == math.inf) or (which == "hi" and bound == -math.inf):
        raise ValueError(f"{which} must be a number ({'below +inf' if which == 'lo' else 'above -inf'}), "
                         f"got {bound!r}")
    if whole and math.isfinite(bound) and bound != math.floor(bound):
        raise ValueError(f"{which} must be a whole number or infinite (the bound of an integer), got {bound!r}")


def _bounds(lo, hi, whole: bool = False) -> None:
    _bound("lo", lo, whole)
    _bound("hi", hi, whole)


def _flag(which: str, value) -> None:
    if not isinstance(value, (bool, np.bool_)):
        raise TypeError(f"{which} must be True or False, got {value!r}")


def _count(which: str, value) -> None:
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)) or value < 0:
        raise TypeError(f"{which} must be an integer >= 0, got {value!r}")


def _interval(lo, hi, lo_open, hi_open) -> str:
    return f"{'(' if lo_open else '['}{lo}, {hi}{')' if hi_open else ']'}"


def check_real(name: str, value, lo: float = -math.inf, hi: float = math.inf, lo_open: bool = False,
               hi_open: bool = False) -> float:
    """``value`` as a float if it is a finite real number in the interval, else ValueError.

    A bound may be infinite (``lo`` below +inf, ``hi`` above -inf), never NaN.

    Parameters
    ----------
    name : str
        The argument's name, for the message.
    value : object
        The value to check.
    lo, hi : float
        The interval's bounds (infinite by default, never NaN).
    lo_open, hi_open : bool
        Whether the bounds are excluded.

    Examples
    --------
    >>> check_real("alpha", 0.5, 0, 1)
    0.5
    >>> check_real("alpha", 2, 0, 1)
    Traceback (most recent call last):
    ...
    ValueError: alpha must be a finite number in [0, 1], got 2
    """
    _name(name)
    _bounds(lo, hi)
    _flag("lo_open", lo_open)
    _flag("hi_open", hi_open)
    ok = isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, bool)
    ok = ok and math.isfinite(value)
    ok = ok and (value > lo if lo_open else value >= lo) and (value < hi if hi_open else value <= hi)
    if not ok:
        raise ValueError(f"{name} must be a finite number in {_interval(lo, hi, lo_open, hi_open)}, got {value!r}")
    return float(value)


def check_int(name: str, value, lo: float = -math.inf, hi: float = math.inf) -> int:
    """``value`` as an int if it is an integer (not a bool) in [lo, hi], else ValueError.

    A bound may be infinite (``lo`` below +inf, ``hi`` above -inf), never NaN.

    Parameters
    ----------
    name : str
        The argument's name, for the message.
    value : object
        The value to check.
    lo, hi : float
        The interval's bounds (infinite by default, never NaN).

    Examples
    --------
    >>> check_int("n", 3, 1, 10)
    3
    """
    _name(name)
    _bounds(lo, hi, whole=True)
    ok = isinstance(value, (int, np.integer)) and not isinstance(value, bool) and lo <= value <= hi
    if not ok:
        raise ValueError(f"{name} must be an integer in [{lo}, {hi}], got {value!r}")
    return int(value)


def check_choice(name: str, value, choices):
    """``value`` if it is one of ``choices``, else ValueError listing them.

    Parameters
    ----------
    name : str
        The argument's name, for the message.
    value : object
        The value to check.
    choices : sequence
        The allowed values.

    Examples
    --------
    >>> check_choice("solver", "ipopt", ("ipopt", "sqpmethod"))
    'ipopt'
    """
    _name(name)
    if isinstance(choices, (str, bytes)) or not hasattr(choices, "__iter__"):
        raise TypeError(f"choices must be a collection of the allowed values, got {choices!r}")
    # compared by type and value, so an array or a float never matches a string choice by accident
    if not any(value is c or (isinstance(value, type(c)) and value == c) for c in choices):
        raise ValueError(f"{name} must be one of {tuple(choices)}, got {value!r}")
    return value


def check_bool(name: str, value) -> bool:
    """``value`` as a bool if it is True or False (numpy's too), else ValueError.

    Parameters
    ----------
    name : str
        The argument's name, for the message.
    value : object
        The value to check.

    Examples
    --------
    >>> check_bool("retry", True)
    True
    """
    _name(name)
    if not isinstance(value, (bool, np.bool_)):
        raise ValueError(f"{name} must be True or False, got {value!r}")
    return bool(value)


def check_instance(name: str, value, cls, what: str | None = None):
    """``value`` if it is an instance of ``cls``, else ValueError naming its type.

    Any instance of ``cls`` is valid; ``what`` is any text describing the expected value
    (default: ``a <cls name>``).

    Parameters
    ----------
    name : str
        The argument's name, for the message.
    value : object
        The value to check.
    cls : type or tuple of types
        The allowed type(s).
    what : str, optional
        How the message describes the expected value; None: the type's name.

    Examples
    --------
    >>> check_instance("options", {}, dict)
    {}
    """
    _name(name)
    classes = cls if isinstance(cls, tuple) else (cls,)
    if not classes or not all(isinstance(c, type) for c in classes):
        raise TypeError(f"cls must be a class or a tuple of classes, got {cls!r}")
    if what is not None and not isinstance(what, str):
        raise TypeError(f"what must be a string or None, got {what!r}")
    if not isinstance(value, cls):
        raise ValueError(f"{name} must be {what or 'a ' + cls.__name__}, got {type(value).__name__}")
    return value


def check_seed(name: str, value) -> int:
    """A seed: an integer >= 0 (not a bool), else ValueError.

    Parameters
    ----------
    name : str
        The argument's name, for the message.
    value : object
        The value to check.

    Examples
    --------
    >>> check_seed("seed", 7)
    7
    """
    _name(name)
    return check_int(name, value, 0)


def check_pair(name: str, pair, lo: float = -math.inf, hi: float = math.inf) -> tuple[float, float]:
    """A (low, high) pair of finite numbers in [lo, hi] with low < high, else ValueError.

    A bound may be infinite (``lo`` below +inf, ``hi`` above -inf), never NaN.

    Parameters
    ----------
    name : str
        The argument's name, for the message.
    pair : sequence of 2 float
        The (low, high) pair.
    lo, hi : float
        The interval's bounds (infinite by default, never NaN).

    Examples
    --------
    >>> check_pair("bounds['T']", (20, 34))
    (20.0, 34.0)
    """
    _name(name)
    _bounds(lo, hi)
    if not (isinstance(pair, (tuple, list)) and len(pair) == 2):
        raise ValueError(f"{name} must be a (low, high) pair, got {pair!r}")
    a = check_real(f"{name}[0]", pair[0], lo, hi)
    b = check_real(f"{name}[1]", pair[1], lo, hi)
    if not a < b:
        raise ValueError(f"{name} must have low < high, got {pair!r}")
    return (a, b)


def check_reals(name: str, values, n: int, lo: float = -math.inf, hi: float = math.inf) -> tuple[float, ...]:
    """A tuple or list of exactly ``n`` finite numbers in [lo, hi], as a tuple of floats.

    A bound may be infinite (``lo`` below +inf, ``hi`` above -inf), never NaN.

    Parameters
    ----------
    name : str
        The argument's name, for the message.
    values : tuple or list
        The numbers.
    n : int
        How many there must be.
    lo, hi : float
        The interval's bounds (infinite by default, never NaN).

    Examples
    --------
    >>> check_reals("lams", [0.1, 0.2], 2, 0.0)
    (0.1, 0.2)
    """
    _name(name)
    _count("n", n)
    _bounds(lo, hi)
    if not (isinstance(values, (tuple, list)) and len(values) == n):
        raise ValueError(f"{name} must be {n} numbers, got {values!r}")
    return tuple(check_real(f"{name}[{i}]", v, lo, hi) for i, v in enumerate(values))


def check_keys(name: str, given, allowed) -> dict:
    """``given`` as a dict if it is None or a dict with keys among ``allowed``, else ValueError.

    Parameters
    ----------
    name : str
        The argument's name, for the message.
    given : dict or None
        The dict to check.
    allowed : collection of str
        The allowed keys.

    Examples
    --------
    >>> check_keys("rates", {"DO": 1.0}, ("f", "T", "DO", "UIA"))
    {'DO': 1.0}
    """
    _name(name)
    if isinstance(allowed, (str, bytes)) or not hasattr(allowed, "__iter__"):
        raise TypeError(f"allowed must be a collection of the allowed keys, got {allowed!r}")
    if given is not None and not (isinstance(given, dict) and set(given) <= set(allowed)):
        raise ValueError(f"{name} must be a dict with keys among {tuple(allowed)}, got {given!r}")
    return dict(given or {})



def check_each(name: str, values, check) -> list:
    """A non-empty sequence (not a string or dict), each element passed through ``check(name[i], v)``.

    An empty sweep would give an empty table with no error, so it is refused.

    Parameters
    ----------
    name : str
        The argument's name, for the message.
    values : sequence
        The elements (not a string or dict).
    check : callable
        ``check(label, value)`` for each element, ``label`` being ``name[i]``.

    Examples
    --------
    >>> check_each("lams", (0.1, 0.2), lambda n, v: check_real(n, v, 0))
    [0.1, 0.2]
    >>> check_each("lams", [0.1, -1], lambda n, v: check_real(n, v, 0))
    Traceback (most recent call last):
    ...
    ValueError: lams[1] must be a finite number in [0, inf], got -1
    """
    _name(name)
    if not callable(check):
        raise TypeError(f"check must be a callable check(name, value), got {check!r}")
    if isinstance(values, (str, bytes, dict)) or not hasattr(values, "__len__") or len(values) == 0:
        raise ValueError(f"{name} must be a non-empty sequence, got {values!r}")
    return [check(f"{name}[{i}]", v) for i, v in enumerate(values)]

def check_increasing(name: str, values, lo: float = -math.inf, hi: float = math.inf, min_size: int = 1,
                     lo_open: bool = False) -> np.ndarray:
    """A strictly increasing 1-D float array of at least ``min_size`` finite values in the interval.

    A bound may be infinite (``lo`` below +inf, ``hi`` above -inf), never NaN.

    Parameters
    ----------
    name : str
        The argument's name, for the message.
    values : array_like
        The values.
    lo, hi : float
        The interval's bounds (infinite by default, never NaN).
    min_size : int
        The fewest values allowed.
    lo_open : bool
        Whether ``lo`` is excluded.

    Examples
    --------
    >>> check_increasing("feed_levels", [0.1, 0.5, 1.0], 0.1, 1.0, min_size=2).tolist()
    [0.1, 0.5, 1.0]
    """
    _name(name)
    _bounds(lo, hi)
    _count("min_size", min_size)
    _flag("lo_open", lo_open)
    try:
        arr = np.asarray(values, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a 1-D sequence of numbers, got {values!r}") from None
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

    Parameters
    ----------
    name : str
        The argument's name, for the message.
    values : array_like
        One value per day.
    n : int
        The days.
    lo : float, optional
        The least value allowed; None: any finite one.

    Examples
    --------
    >>> check_profile("DO", [5.0, 6.0], 2, 0.0).tolist()
    [5.0, 6.0]
    """
    _name(name)
    _count("n", n)
    if lo is not None:
        _bound("lo", lo)
    try:
        arr = np.array(values, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be {n} numbers (one per day), got {values!r}") from None
    if arr.shape != (n,):
        raise ValueError(f"{name} must have one value per day ({n}), got shape {arr.shape}")
    if not np.isfinite(arr).all():
        raise ValueError(f"{name} must be finite on every day (found NaN or inf)")
    if lo is not None and (arr < lo).any():
        raise ValueError(f"{name} must be >= {lo:g} on every day")
    arr.setflags(write=False)
    return arr
