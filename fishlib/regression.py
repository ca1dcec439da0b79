"""Text for the book's regression-checked cells: digits the value decides, not the CPU's rounding.

A cell marked ``NBVAL_CHECK_OUTPUT`` is compared as text with the output recorded on the
machine that last executed it. Two machines that agree to the last few bits print different
text when a number is shown to more digits than its computation fixes (a singular value at
the rounding floor, ``3.52e-14`` on one CPU and ``3.7e-14`` on another), or when a value lies
so close to a rounding boundary that the last printed digit flips with the last bit.

:func:`number` prints a value at a stated precision and refuses to print one that lies
within ``rtol`` (relative) of a rounding boundary at that precision, so the recording machine
fails where another machine could print otherwise; values of magnitude at most ``zero`` print
as ``0``. :func:`frame` applies it to every float column of a table. ``rtol`` is the
computation's own noise: 1e-9 by default (closed-form and ODE results agree across numpy's
SIMD paths and BLAS kernels to about 1e-12), larger for an iterative solver's tolerance.
"""
from __future__ import annotations

import math

import numpy as np
import pandas as pd

from .checks import check_int, check_real

#: Default relative distance to a rounding boundary below which a value is refused.
RTOL = 1e-9


def _decimals(x: float, sig: int | None, decimals: int | None) -> int:
    if decimals is not None:
        return decimals
    return sig - 1 - math.floor(math.log10(abs(x)))


def number(x, sig: int | None = None, decimals: int | None = None, zero: float = 0.0, rtol: float = RTOL) -> str:
    """``x`` as text at ``sig`` significant digits or ``decimals`` decimals, safe on any CPU.

    Parameters
    ----------
    x : float
        The value; NaN prints ``nan`` and infinities ``inf``/``-inf``.
    sig, decimals : int, optional
        Exactly one: significant digits (1-17), or decimals after the point (0-17).
    zero : float
        Values with ``|x| <= zero`` print ``0`` (the rounding floor of the computation).
    rtol : float
        A value within ``rtol * |x|`` of a rounding boundary (or of ``zero``) is refused;
        0 for values read from data (the paper's published numbers), which no CPU changes.

    Raises
    ------
    ValueError
        If the printed digits would depend on rounding, or an argument is out of range.

    Examples
    --------
    >>> number(16.344509, decimals=3), number(3.52e-14, sig=3, zero=1e-10), number(498.31, sig=3)
    ('16.345', '0', '498')
    >>> number(0.125, decimals=2)
    Traceback (most recent call last):
    ...
    ValueError: 0.125 lies within 1e-09 (relative) of a rounding boundary at 2 decimals: print it at another precision
    """
    if (sig is None) == (decimals is None):
        raise ValueError("give exactly one of sig and decimals")
    if sig is not None:
        check_int("sig", sig, 1, 17)
    else:
        check_int("decimals", decimals, 0, 17)
    check_real("zero", zero, 0.0)
    check_real("rtol", rtol, 0.0, 1e-2)
    if isinstance(x, bool) or not isinstance(x, (int, float, np.integer, np.floating)):
        raise TypeError(f"x must be a real number, got {type(x).__name__}")
    x = float(x)
    if math.isnan(x):
        return "nan"
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    margin = rtol * abs(x)
    exact = rtol == 0  # data read from a file, not computed: no CPU decides its digits
    if not exact and zero > 0 and abs(abs(x) - zero) <= margin:
        raise ValueError(f"{x!r} lies within {rtol:g} (relative) of the zero threshold {zero:g}")
    if abs(x) <= zero or x == 0.0:
        return "0"
    d = _decimals(x, sig, decimals)
    scaled = abs(x) * 10.0 ** d
    if not exact and abs(scaled - math.floor(scaled) - 0.5) <= rtol * scaled + 1e-12:
        where = f"{sig} significant digits" if sig is not None else f"{decimals} decimals"
        raise ValueError(f"{x!r} lies within {rtol:g} (relative) of a rounding boundary at {where}: "
                         "print it at another precision")
    if sig is not None:
        # the magnitude after rounding decides the number of decimals (9.996 at 3 digits is 10.0)
        d = _decimals(float(f"{x:.{sig - 1}e}"), sig, None)
    text = f"{x:.{max(d, 0)}f}" if d >= 0 else f"{round(x, d):.0f}"
    return text.lstrip("-") if float(text) == 0.0 else text  # no "-0.0"


def above(x, limit: float, rtol: float = RTOL) -> bool:
    """``x > limit``, refusing an ``x`` within ``rtol`` (relative) of ``limit``.

    A flag printed in a checked cell (a deviation marked beyond 10 %) must not be decided
    by the last bits of ``x`` either.

    Parameters
    ----------
    x : float
        The value.
    limit : float
        The threshold.
    rtol : float
        Relative distance to a rounding boundary that is refused (ValueError), so the printed
        digits do not depend on the last bits.

    Examples
    --------
    >>> above(0.15, 0.10), above(0.05, 0.10)
    (True, False)
    >>> above(0.1000000000001, 0.10)
    Traceback (most recent call last):
    ...
    ValueError: 0.1000000000001 lies within 1e-09 (relative) of the limit 0.1: the flag would depend on rounding
    """
    x, limit = check_real("x", x), check_real("limit", limit)
    check_real("rtol", rtol, 0.0, 1e-2)
    if abs(x - limit) <= rtol * max(abs(x), abs(limit)):
        raise ValueError(f"{x!r} lies within {rtol:g} (relative) of the limit {limit!r}: the flag would depend on rounding")
    return x > limit


def numbers(values, sig: int | None = None, decimals: int | None = None, zero: float = 0.0,
            rtol: float = RTOL) -> str:
    """Several values as one comma-separated text, each by :func:`number` (NaN prints ``nan``).

    An empty sequence gives the empty text.

    Parameters
    ----------
    values : sequence of float
        The values.
    sig : int, optional
        Significant digits.
    decimals : int, optional
        Decimals (instead of ``sig``).
    zero : float
        Values of smaller magnitude print as 0.
    rtol : float
        Relative distance to a rounding boundary that is refused (ValueError), so the printed
        digits do not depend on the last bits.

    Examples
    --------
    >>> numbers([498.3, 34.71, 3.5e-14], sig=3, zero=1e-10)
    '498, 34.7, 0'
    """
    if isinstance(values, (str, bytes)):
        raise TypeError(f"values must be a sequence of numbers, got {values!r:.80}")
    out = []
    for i, v in enumerate(np.ravel(values)):
        try:
            out.append(number(v, sig=sig, decimals=decimals, zero=zero, rtol=rtol))
        except (TypeError, ValueError) as exc:
            raise type(exc)(f"values[{i}]: {exc}") from None
    return ", ".join(out)


def frame(df: pd.DataFrame, sig: int | None = None, decimals: int | None = None, zero: float = 0.0,
          rtol: float = RTOL, columns: dict | None = None, index: bool = False, na_rep: str = "nan") -> str:
    """``df.to_string`` with every float column printed by :func:`number`.

    ``sig``/``decimals``/``zero`` apply to every float column; ``columns`` maps a column to
    its own ``dict(sig=..., decimals=..., zero=..., rtol=...)``. Integer, bool and text
    columns print as they are; a missing value prints ``na_rep``.

    Parameters
    ----------
    df : pandas.DataFrame
        The table.
    sig : int, optional
        Significant digits.
    decimals : int, optional
        Decimals (instead of ``sig``).
    zero : float
        Values of smaller magnitude print as 0.
    rtol : float
        Relative distance to a rounding boundary that is refused (ValueError), so the printed
        digits do not depend on the last bits.
    columns : dict, optional
        Column -> its own ``dict(sig=..., decimals=..., zero=..., rtol=...)``.
    index : bool
        Print the index.
    na_rep : str
        How a missing value prints.

    Examples
    --------
    >>> df = pd.DataFrame({"case": ["a", "b"], "rmse_pct": [16.3445, 7.10586], "deaths": [0, 1]})
    >>> print(frame(df, decimals=2))
    case rmse_pct  deaths
       a    16.34       0
       b     7.11       1
    """
    if not isinstance(df, pd.DataFrame):
        raise TypeError(f"df must be a pandas DataFrame, got {type(df).__name__}")
    if columns is not None and not (isinstance(columns, dict) and all(isinstance(o, dict) for o in columns.values())):
        raise TypeError(f"columns must be None or a dict of column -> dict of number()'s options, got {columns!r:.80}")
    if not isinstance(index, (bool, np.bool_)):
        raise TypeError(f"index must be True or False, got {index!r}")
    if not isinstance(na_rep, str):
        raise TypeError(f"na_rep must be a string, got {na_rep!r}")
    columns = dict(columns or {})
    unknown = set(columns) - set(df.columns)
    if unknown:
        raise ValueError(f"columns names columns not in df: {sorted(map(str, unknown))}")
    default = dict(sig=sig, decimals=decimals, zero=zero, rtol=rtol)
    formatters = {}
    for col in df.columns:
        if col in columns or pd.api.types.is_float_dtype(df[col]):
            opts = {**default, **columns.get(col, {})}
            if col in columns and "sig" in columns[col]:
                opts["decimals"] = None
            if col in columns and "decimals" in columns[col]:
                opts["sig"] = None
            formatters[col] = (lambda o: lambda v: v if isinstance(v, str) else
                               na_rep if v is None or (isinstance(v, float) and math.isnan(v)) else number(v, **o))(opts)
    return df.to_string(index=index, formatters=formatters, na_rep=na_rep)
