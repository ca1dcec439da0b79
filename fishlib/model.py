"""The bioenergetic growth model, written once for numpy and CasADi.

Every function takes an ``ops`` backend (:data:`NUMPY` by default, :data:`CASADI` for the
MPC's symbolic prediction model), so the controllers' prediction model is these very
equations, not a second copy. Units: grams, days, degC, mg/L.

Individual model (paper Eq. 1)::

    dw/dt = Psi(f, T, DO) v(UIA) w**m - k(T) w**n,
    Psi = h rho f b (1 - a) tau(T) sigma(DO),   k(T) = k_min exp(j (T - T_min)).

Population model (paper Eq. 2), as printed (``Params.growth == "printed"``)::

    dxi/dt = p_s xi_i + Psi v xi**m - k xi**n - p (k1/100) xi_a,   xi_a = xi / p,
    p decreases once a day by floor(p k1 / 100) (``Params.deaths_rule``, see
    :func:`daily_deaths`), and to 0 when the mean weight falls to :data:`MIN_WEIGHT_G`
    (1 ng) or below (the starvation rule, see :func:`step_day`).

Because ``xi**m`` acts on the *total* biomass, the mean fish grows as if its anabolism were
multiplied by ``p**(m-1)`` (and its catabolism by ``p**(n-1)``): ten fish each grow slower
than one. ``growth="per_capita"`` sums anabolism and catabolism over individual fish,
``p (Psi v (xi/p)**m - k (xi/p)**n)``, so mean growth does not depend on p.

A non-finite state (NaN, or an overflow to inf with exponents the model cannot bear, such as
m > n) raises a ValueError: the numpy backend uses ``np.maximum``/``np.minimum``, which
propagate NaN, never ``np.fmax``, which would turn a NaN biomass into 0 g.

Piecewise factors use their continuous values at the boundaries, where the paper's strict
inequalities leave gaps: tau(T_opt) = 1, sigma(DO_crit) = 1, v(UIA_crit) = 1.
"""
from __future__ import annotations

import math
from types import SimpleNamespace
from typing import NamedTuple

import numpy as np

from .checks import check_bool, check_int, check_profile, check_real
from .params import Params

# np.maximum/np.minimum propagate NaN (np.fmax(nan, 0) would be 0: a NaN fish "alive at 0 g").
# ``select`` is the deaths rule's choice (:func:`_deaths`, :func:`_day_end`): np.where here, a
# Python conditional in the scalar backend (fishlib.plants), where ``where`` must stay numpy's.
NUMPY = SimpleNamespace(exp=np.exp, fmin=np.minimum, fmax=np.maximum, where=np.where, floor=np.floor,
                        select=np.where)


def _casadi_ops():
    import casadi as ca

    return SimpleNamespace(exp=ca.exp, fmin=ca.fmin, fmax=ca.fmax, where=ca.if_else, floor=ca.floor)


class _LazyCasadi:
    """CasADi backend, imported on first use so numpy-only users never load CasADi."""

    _ops = None

    def __getattr__(self, name):
        if _LazyCasadi._ops is None:
            _LazyCasadi._ops = _casadi_ops()
        return getattr(_LazyCasadi._ops, name)


CASADI = _LazyCasadi()

#: Runge-Kutta 4 sub-steps per day. Measured against solve_ivp (DOP853, rtol=atol=1e-12)
#: over a full season with daily-varying inputs, 10 fish: the largest relative error of the
#: biomass is 1.0e-10 (printed model) and 3.5e-9 (per-capita) with 2 sub-steps, against
#: 1.6e-9 and 5.5e-8 with one (tests/test_model.py::test_rk4_matches_solve_ivp).
SUBSTEPS = 2

#: The starvation rule's threshold (g): a population whose mean weight falls to this or below
#: after a day's growth has starved, and all its fish die that day (:func:`step_day`). One
#: nanogram: without it a fish under UIA = 1.4 all season wastes (x 0.37 a day) and "lives"
#: for two weeks at 1e-9..1e-19 g until RK4's clip reaches 0 g, while MPC1's prediction
#: yields NaN gradients (from about 1e-13 g). Not higher: Table 1's time-varying UIA survivor
#: recovers from 6.4e-8 g (1.5e-8 g with the rho that fits the paper's maximum case), and a
#: threshold of 1e-6 g would kill it (tests/test_defects_inputs.py checks both).
MIN_WEIGHT_G = 1e-9


def _p(params: Params | None) -> Params:
    if params is None:
        return Params()
    # a namespace: fishlib's batched Params (qlearning.stack_params) and CasADi-scaled ones (adaptive)
    if not isinstance(params, (Params, SimpleNamespace)):
        raise TypeError(f"params must be a fishlib Params or None, got {type(params).__name__}")
    return params


def _is_casadi(x) -> bool:
    return type(x).__module__.startswith("casadi")


def _numeric_array_like(x) -> bool:
    """A non-ndarray with numeric array values (a pandas Series or Index, an xarray), not a bare list."""
    if isinstance(x, (np.ndarray, str, bytes)) or not hasattr(x, "__array__"):
        return False
    try:
        return np.asarray(x).dtype.kind in "fiu"
    except (TypeError, ValueError):
        return False


def _num(name: str, x, lo: float = -math.inf, above: bool = False) -> None:
    """Cheap check of a numeric input of the numpy backend: a real number or a numeric array,
    finite and >= ``lo`` (> ``lo`` if ``above``; a Python float costs ~0.1 us, a small array ~3 us);
    CasADi passes."""
    t = type(x)
    if t is float or t is int or t is np.float64:
        if x - x == 0 and (x > lo if above else x >= lo):   # finite (x - x is NaN for NaN, inf) and in range
            return
    elif t is np.ndarray and x.dtype.kind in "fiu":
        if x.size == 0 or (np.isfinite(x).all() and (lo == -math.inf or (x.min() > lo if above else x.min() >= lo))):
            return
    elif _is_casadi(x):
        return
    elif isinstance(x, (int, float, np.integer, np.floating)) and not isinstance(x, (bool, np.bool_)):
        if math.isfinite(x) and (x > lo if above else x >= lo):
            return
    elif _numeric_array_like(x):   # a pandas Series, say: checked as its values, used as given
        return _num(name, np.asarray(x), lo, above)
    else:
        what = f"a {type(x).__name__}" if not isinstance(x, (bool, np.bool_)) else repr(x)
        err = ValueError if isinstance(x, (bool, np.bool_)) or (t is np.ndarray and x.dtype.kind == "b") \
            else TypeError
        raise err(f"{name} must be a real number or a numeric numpy array, got {what}")
    bound = "" if lo == -math.inf else f" and {'>' if above else '>='} {lo:g}"
    raise ValueError(f"{name} must be finite{bound}, got {x!r:.80}")


def _count(name: str, n) -> None:
    """Cheap check of a fish count of the numpy backend: a whole number (or array of them) >= 0
    (an integer, or a float with an integer value)."""
    t = type(n)
    if t is int or t is np.int64:
        if n >= 0:
            return
    elif t is np.ndarray and n.dtype.kind in "iu":
        if n.size == 0 or n.min() >= 0:
            return
    elif t is np.ndarray and n.dtype.kind == "f":
        if n.size == 0 or (np.isfinite(n).all() and n.min() >= 0 and (n == np.floor(n)).all()):
            return
    elif _is_casadi(n):
        return
    elif isinstance(n, (int, float, np.integer, np.floating)) and not isinstance(n, (bool, np.bool_)):
        if math.isfinite(n) and n >= 0 and n == math.floor(n):
            return
    elif _numeric_array_like(n):
        return _count(name, np.asarray(n))
    raise ValueError(f"{name} must be a whole number of fish >= 0 (or an array of them), got {n!r:.80}")


def _state(name: str, x, lo: float | None = None) -> None:
    """Type check of a state (NaN and inf are unchecked: they propagate); values < ``lo`` are rejected."""
    t = type(x)
    ok = t is float or t is np.float64 or t is np.ndarray and x.dtype.kind in "fiu" or t is int
    if not ok and (_is_casadi(x) or _numeric_array_like(x) or (isinstance(x, (int, float, np.integer, np.floating))
                                                               and not isinstance(x, (bool, np.bool_)))):
        ok = True
    if not ok:
        raise (ValueError if isinstance(x, (bool, np.bool_)) else TypeError)(
            f"{name} must be a real number or a numeric numpy array, got {x!r:.80}")
    if lo is not None and not _is_casadi(x) and np.any(x < lo):   # False for NaN: it propagates
        raise ValueError(f"{name} must be >= {lo:g}, got {x!r:.80}")


def _substeps(substeps) -> int:
    return check_int("substeps", substeps, 1)


def _water(T, DO, UIA, ops) -> None:
    if ops is NUMPY:
        _num("T", T)
        _num("DO", DO, 0.0)
        _num("UIA", UIA, 0.0)


def tau(T, params: Params | None = None, ops=NUMPY):
    """Temperature factor in (0, 1]; 1 at T_opt, exp(-kappa) at T_min and T_max.

    With the numpy backend ``T`` must be finite (ValueError otherwise); other backends
    (CasADi symbols, fishlib.plants' scalar backend) are unchecked, as in every kernel here.

    Parameters
    ----------
    T : float or array
        Water temperature, degC (finite).
    params : Params, optional
        The model's parameters; None: ``Params()``, the paper's printed values.
    ops : namespace
        The backend: :data:`NUMPY` (default; inputs checked), :data:`CASADI` (symbols,
        unchecked) or fishlib.plants' scalar backend.

    Examples
    --------
    >>> float(tau(Params().T_opt))  # best at the optimum
    1.0
    """
    if ops is NUMPY:
        _num("T", T)
    return _tau(T, _p(params), ops)


def _tau(T, p: Params, ops):
    hi = (T - p.T_opt) / (p.T_max - p.T_opt)
    lo = (p.T_opt - T) / (p.T_opt - p.T_min)
    r = ops.where(T > p.T_opt, hi, lo)
    return ops.exp(-p.kappa * r**4)


def sigma(DO, params: Params | None = None, ops=NUMPY):
    """Dissolved-oxygen factor in [0, 1]: 0 below DO_min, linear, 1 above DO_crit.

    With the numpy backend ``DO`` must be finite and >= 0 mg/L (ValueError otherwise).

    Parameters
    ----------
    DO : float or array
        Dissolved oxygen, mg/L (finite, >= 0).
    params : Params, optional
        The model's parameters; None: ``Params()``, the paper's printed values.
    ops : namespace
        The backend: :data:`NUMPY` (default; inputs checked), :data:`CASADI` (symbols,
        unchecked) or fishlib.plants' scalar backend.

    Examples
    --------
    >>> float(sigma(8.0)), float(sigma(0.0))
    (1.0, 0.0)
    """
    if ops is NUMPY:
        _num("DO", DO, 0.0)
    return _sigma(DO, _p(params), ops)


def _sigma(DO, p: Params, ops):
    return ops.fmin(ops.fmax((DO - p.DO_min) / (p.DO_crit - p.DO_min), 0.0), 1.0)


def v(UIA, params: Params | None = None, ops=NUMPY):
    """Unionized-ammonia factor in [0, 1]: 1 below UIA_crit, linear, 0 above UIA_max.

    With the numpy backend ``UIA`` must be finite and >= 0 mg/L (ValueError otherwise).

    Parameters
    ----------
    UIA : float or array
        Unionized ammonia, mg/L (finite, >= 0).
    params : Params, optional
        The model's parameters; None: ``Params()``, the paper's printed values.
    ops : namespace
        The backend: :data:`NUMPY` (default; inputs checked), :data:`CASADI` (symbols,
        unchecked) or fishlib.plants' scalar backend.

    Examples
    --------
    >>> float(v(0.0))
    1.0
    """
    if ops is NUMPY:
        _num("UIA", UIA, 0.0)
    return _v(UIA, _p(params), ops)


def _v(UIA, p: Params, ops):
    return ops.fmin(ops.fmax((p.UIA_max - UIA) / (p.UIA_max - p.UIA_crit), 0.0), 1.0)


def catabolism(T, params: Params | None = None, ops=NUMPY):
    """Fasting catabolism coefficient k(T) = k_min exp(j (T - T_min)), g^(1-n)/day.

    With the numpy backend ``T`` must be finite (ValueError otherwise).

    Parameters
    ----------
    T : float or array
        Water temperature, degC (finite).
    params : Params, optional
        The model's parameters; None: ``Params()``, the paper's printed values.
    ops : namespace
        The backend: :data:`NUMPY` (default; inputs checked), :data:`CASADI` (symbols,
        unchecked) or fishlib.plants' scalar backend.

    Examples
    --------
    >>> round(float(catabolism(33.0)), 6)
    0.001498
    """
    if ops is NUMPY:
        _num("T", T)
    return _catabolism(T, _p(params), ops)


def _catabolism(T, p: Params, ops):
    return p.k_min * ops.exp(p.j * (T - p.T_min))


def mortality(UIA, params: Params | None = None, ops=NUMPY):
    """Mortality k1(UIA) in percent of the population per day (logistic fit to Sink 2010).

    With the numpy backend ``UIA`` must be finite and >= 0 mg/L (ValueError otherwise).

    Parameters
    ----------
    UIA : float or array
        Unionized ammonia, mg/L (finite, >= 0).
    params : Params, optional
        The model's parameters; None: ``Params()``, the paper's printed values.
    ops : namespace
        The backend: :data:`NUMPY` (default; inputs checked), :data:`CASADI` (symbols,
        unchecked) or fishlib.plants' scalar backend.

    Examples
    --------
    >>> round(float(mortality(0.0)), 6)  # k_min, percent a day
    0.024997
    """
    if ops is NUMPY:
        _num("UIA", UIA, 0.0)
    return _mortality(UIA, _p(params), ops)


def _mortality(UIA, p: Params, ops):
    return p.Z / (1.0 + ops.exp(-p.beta * (UIA - p.eta)))


def anabolism(f, T, DO, params: Params | None = None, ops=NUMPY):
    """Anabolism coefficient Psi = h rho f b (1-a) tau(T) sigma(DO), g^(1-m)/day.

    With the numpy backend ``f`` must be finite and >= 0, ``T`` finite and ``DO`` finite and >= 0.

    Parameters
    ----------
    f : float or array
        Relative feeding rate (finite, >= 0; the controllers keep it in [0.1, 1]).
    T : float or array
        Water temperature, degC (finite).
    DO : float or array
        Dissolved oxygen, mg/L (finite, >= 0).
    params : Params, optional
        The model's parameters; None: ``Params()``, the paper's printed values.
    ops : namespace
        The backend: :data:`NUMPY` (default; inputs checked), :data:`CASADI` (symbols,
        unchecked) or fishlib.plants' scalar backend.

    Examples
    --------
    >>> round(float(anabolism(1.0, 33.0, 8.0)), 5)
    0.23312
    """
    if ops is NUMPY:
        _num("f", f, 0.0)
        _num("T", T)
        _num("DO", DO, 0.0)
    p = _p(params)
    return _psi(f, _tau(T, p, ops), _sigma(DO, p, ops), p)


def _psi(f, tau_T, sigma_DO, p: Params):
    # one expression, one order of operations, for the per-day and the precomputed factors
    return p.h * p.rho * f * p.b * (1.0 - p.a) * tau_T * sigma_DO


class WaterFactors(NamedTuple):
    """A day's water factors: tau(T), sigma(DO), v(UIA), k(T) and k1(UIA) (percent a day).

    A plain record, built by fishlib (:func:`water_factors`, which checks its inputs);
    checked where consumed: :func:`step_day_water` requires this type.

    Parameters
    ----------
    tau, sigma, v : float or array
        The temperature, oxygen and ammonia factors, each in [0, 1].
    k : float or array
        The catabolism coefficient k(T), g^(1-n)/day.
    k1 : float or array
        The mortality k1(UIA), percent of the population a day.

    Examples
    --------
    >>> round(float(water_factors(29.7, 8.0, 0.04, Params.for_cases()).k1), 4)  # percent a day
    0.0378
    """

    tau: object
    sigma: object
    v: object
    k: object
    k1: object


def water_factors(T, DO, UIA, params: Params | None = None, ops=NUMPY) -> WaterFactors:
    """The factors of Eq. 1-2 that depend on the water only (numpy scalars or arrays, or CasADi with ``ops``).

    They are constant within a day, so a batch of seasons that shares its water computes them
    once and :func:`step_day_water` steps it from them, bit for bit as :func:`step_day`. With
    the numpy backend ``T`` must be finite and ``DO``, ``UIA`` finite and >= 0.

    Parameters
    ----------
    T : float or array
        Water temperature, degC (finite).
    DO : float or array
        Dissolved oxygen, mg/L (finite, >= 0).
    UIA : float or array
        Unionized ammonia, mg/L (finite, >= 0).
    params : Params, optional
        The model's parameters; None: ``Params()``, the paper's printed values.
    ops : namespace
        The backend: :data:`NUMPY` (default; inputs checked), :data:`CASADI` (symbols,
        unchecked) or fishlib.plants' scalar backend.

    Examples
    --------
    >>> w = water_factors(33.0, 8.0, 0.0)
    >>> float(w.tau), float(w.sigma), float(w.v), round(float(w.k), 6)
    (1.0, 1.0, 1.0, 0.001498)
    """
    _water(T, DO, UIA, ops)
    return _water_factors(T, DO, UIA, _p(params), ops)


def _water_factors(T, DO, UIA, p: Params, ops) -> WaterFactors:
    return WaterFactors(_tau(T, p, ops), _sigma(DO, p, ops), _v(UIA, p, ops), _catabolism(T, p, ops),
                        _mortality(UIA, p, ops))


def individual_rate(w, f, T, DO, UIA, params: Params | None = None, ops=NUMPY):
    """dw/dt of one fish (paper Eq. 1), g/day. Negative weights are treated as zero, NaN stays NaN.

    ``w`` is a state inside RK4 stages, so its value is unchecked (only its type): a negative
    weight counts as 0 g and a NaN or inf weight gives NaN (IEEE propagation, never a number).
    With the numpy backend ``f`` must be finite and >= 0, ``T`` finite, ``DO`` and ``UIA``
    finite and >= 0 (ValueError otherwise).

    Parameters
    ----------
    w : float or array
        Weight of one fish, g (a state inside RK4 stages: unchecked but for its type).
    f : float or array
        Relative feeding rate (finite, >= 0; the controllers keep it in [0.1, 1]).
    T : float or array
        Water temperature, degC (finite).
    DO : float or array
        Dissolved oxygen, mg/L (finite, >= 0).
    UIA : float or array
        Unionized ammonia, mg/L (finite, >= 0).
    params : Params, optional
        The model's parameters; None: ``Params()``, the paper's printed values.
    ops : namespace
        The backend: :data:`NUMPY` (default; inputs checked), :data:`CASADI` (symbols,
        unchecked) or fishlib.plants' scalar backend.

    Examples
    --------
    >>> round(float(individual_rate(10.0, 1.0, 33.0, 8.0, 0.0)), 4)  # g/day
    1.0807
    """
    if ops is NUMPY:
        _state("w", w)
        _num("f", f, 0.0)
        _water(T, DO, UIA, ops)
    return _individual_rate(w, f, T, DO, UIA, _p(params), ops)


def _individual_rate(w, f, T, DO, UIA, p: Params, ops):
    w = ops.fmax(w, 0.0)
    return (_psi(f, _tau(T, p, ops), _sigma(DO, p, ops), p) * _v(UIA, p, ops) * w**p.m
            - _catabolism(T, p, ops) * w**p.n)


def _day_coefficients(f, T, DO, UIA, p: Params, ops):
    """The day's constants of Eq. 2: (Psi v, k, k1/100 or None). Inputs are constant within a day."""
    return _coefficients(f, _water_factors(T, DO, UIA, p, ops), p)


def _coefficients(f, w: WaterFactors, p: Params):
    """The day's constants from its water factors (any backend); k1 is unused under "deaths"."""
    mort = None if p.mortality_term == "deaths" else w.k1 / 100.0
    return _psi(f, w.tau, w.sigma, p) * w.v, w.k, mort


def _biomass_rate(xi, n_alive, coeffs, p: Params, ops, stocking):
    psi_v, k, mort = coeffs
    xi = ops.fmax(xi, 0.0)
    # a backend may give both powers at once (fastmpc's: one log and two exps, whose derivatives
    # reuse them); the others take x**m and x**n, the same operations in the same order as always
    powers = getattr(ops, "powers", None)
    if p.growth == "printed":
        am, an = (xi**p.m, xi**p.n) if powers is None else powers(xi, p.m, p.n)
        growth = psi_v * am - k * an
    else:
        nz = ops.fmax(n_alive, 1e-12)
        wbar = xi / nz
        am, an = (wbar**p.m, wbar**p.n) if powers is None else powers(wbar, p.m, p.n)
        growth = n_alive * (psi_v * am - k * an)
    if stocking is not None:   # None: no stocking term at all (the numeric day step), one call fewer
        growth = stocking + growth
    if mort is None:
        return growth
    return growth - mort * xi


def biomass_rate(xi, n_alive, f, T, DO, UIA, params: Params | None = None, ops=NUMPY, stocking=0.0):
    """dxi/dt of the population (paper Eq. 2), g/day; ``stocking`` is p_s xi_i in g/day.

    ``n_alive`` is held constant within the day; deaths are applied once a day by
    :func:`daily_deaths`. The mortality term p (k1/100) xi_a equals (k1/100) xi. ``xi`` is a
    state inside RK4 stages, so its value is unchecked (only its type): a negative biomass
    counts as 0 g and a NaN or inf biomass gives NaN. With the numpy backend ``n_alive``
    must be an integer >= 0, ``f`` and ``stocking`` finite and >= 0, ``T`` finite, ``DO`` and
    ``UIA`` finite and >= 0 (ValueError otherwise).

    Parameters
    ----------
    xi : float or array
        Biomass, g (a state inside RK4 stages: unchecked but for its type).
    n_alive : int or array of int
        Fish alive (>= 0), held constant within the day.
    f : float or array
        Relative feeding rate (finite, >= 0; the controllers keep it in [0.1, 1]).
    T : float or array
        Water temperature, degC (finite).
    DO : float or array
        Dissolved oxygen, mg/L (finite, >= 0).
    UIA : float or array
        Unionized ammonia, mg/L (finite, >= 0).
    params : Params, optional
        The model's parameters; None: ``Params()``, the paper's printed values.
    ops : namespace
        The backend: :data:`NUMPY` (default; inputs checked), :data:`CASADI` (symbols,
        unchecked) or fishlib.plants' scalar backend.
    stocking : float
        Stocking inflow p_s xi_i, g/day (finite, >= 0).

    Examples
    --------
    >>> round(float(biomass_rate(100.0, 10, 1.0, 33.0, 8.0, 0.0)), 4)  # g/day, ten 10 g fish
    5.0127
    """
    if ops is NUMPY:
        _state("xi", xi)
        _count("n_alive", n_alive)
        _num("f", f, 0.0)
        _water(T, DO, UIA, ops)
        _num("stocking", stocking, 0.0)
    p = _p(params)
    return _biomass_rate(xi, n_alive, _day_coefficients(f, T, DO, UIA, p, ops), p, ops, stocking)


def daily_deaths(n_alive, UIA, params: Params | None = None, carry=0.0):
    """Fish that die on a day: floor(p k1(UIA) / 100) by default, our reading of the paper's INT(p k1).

    Returns ``(deaths, carry)``, the carry being the fraction of a fish carried to the next day. Our reading of the paper's INT(p k1), ``Params.deaths_rule``:

    * ``"floor"`` (default, the paper's printed rule): floor(p k1(UIA)/100) fish die, nothing
      is carried (the returned carry is 0). It reproduces the paper's deaths: none in Cases
      1-2, 1 of 10 and 4 of 25 in Case 3, one survivor of Table 1's time-varying UIA. Since
      Z = 99.41 < 100 it can never kill a single fish; :func:`step_day`'s starvation rule
      ends such a population once its mean weight falls to :data:`MIN_WEIGHT_G` (1 ng).
    * ``"accumulate"`` (the measured alternative): the day's expected deaths p k1/100 add to
      the ``carry`` of earlier days; the whole fish of the sum die, the fraction (in [0, 1))
      is carried. Deaths then add up to the integral of the death rate, to within one fish
      (and one fish of Case 1's background ammonia dies on day 265, which the paper has not).

    Numpy-vectorised over ``n_alive`` and ``carry``. A population that dies out carries 0.
    The starvation rule is not applied here (it needs the biomass): see :func:`step_day`.
    ``n_alive`` must be an integer >= 0, ``UIA`` finite and >= 0 and ``carry`` in [0, 1]
    (ValueError otherwise).

    Parameters
    ----------
    n_alive : int or array of int
        Fish alive this morning (>= 0).
    UIA : float or array
        Unionized ammonia, mg/L (finite, >= 0).
    params : Params, optional
        The model's parameters; None: ``Params()``, the paper's printed values.
    carry : float or array
        Fractional deaths carried from the day before, in [0, 1] (``deaths_rule="accumulate"``).

    Examples
    --------
    >>> [int(daily_deaths(10, u)[0]) for u in (0.0, uia_for_mortality(10.0))]
    [0, 1]
    """
    _count("n_alive", n_alive)
    _num("UIA", UIA, 0.0)
    _carry(carry)
    p = _p(params)
    return _deaths_numpy(n_alive, _mortality(UIA, p, NUMPY), p, carry)


def _carry(carry) -> None:
    _num("carry", carry, 0.0)
    if np.any(np.asarray(carry) > 1.0):
        raise ValueError(f"carry must lie in [0, 1] (the fraction of a fish carried), got {carry!r:.80}")


def _deaths(n_alive, k1, p: Params, carry, ops=NUMPY):
    """The deaths rule (``Params.deaths_rule``): ``(deaths, carry)``, the one definition.

    Written with ``ops`` so that numpy arrays (:data:`NUMPY`) and Python scalars (the plant's
    backend, :func:`fishlib.plants.step_day_scalar`) run the same lines; numpy callers go
    through :func:`_deaths_numpy`, which gives the counts an integer dtype.
    """
    expected = n_alive * k1 / 100.0
    if p.deaths_rule == "accumulate":
        expected = expected + carry
    # the 1e-9 keeps a sum that is a whole number in exact arithmetic from flooring one lower
    deaths = ops.fmin(ops.floor(expected + 1e-9), n_alive)
    if p.deaths_rule == "accumulate":
        carry = ops.select(n_alive - deaths > 0, ops.fmin(ops.fmax(expected - deaths, 0.0), 1.0), 0.0)
    else:
        carry = 0.0 * expected
    return deaths, carry


def _day_end(xi_new, n_alive, deaths, carry, p: Params, ops=NUMPY):
    """After the day's growth ``xi_new``: the starvation rule, then the dead leave.

    ``(biomass, alive, deaths, carry)``. A population whose mean weight after the day's
    growth is :data:`MIN_WEIGHT_G` or less has starved: every fish dies and nothing is
    carried. Under ``mortality_term="deaths"`` the dead take their share of the biomass; a
    population without fish has no biomass. One definition for both backends, as :func:`_deaths`.
    """
    starved = xi_new <= MIN_WEIGHT_G * n_alive
    deaths = ops.select(starved, n_alive, deaths)
    carry = ops.select(starved, 0.0, carry)
    alive = n_alive - deaths
    if p.mortality_term == "deaths":
        xi_new = xi_new * alive / ops.fmax(n_alive, 1)
    return ops.select(alive > 0, xi_new, 0.0), alive, deaths, carry


def _count_dtype(n_alive):
    return n_alive.dtype if n_alive.dtype.kind in "iu" else np.int64


def _deaths_numpy(n_alive, k1, p: Params, carry):
    """:func:`_deaths` on numpy: integer counts; numpy scalars and a float carry for scalar input."""
    n_alive = np.asarray(n_alive)
    deaths, carry = _deaths(n_alive, k1, p, carry, NUMPY)
    deaths = deaths.astype(_count_dtype(n_alive), copy=False)
    if deaths.ndim == 0:
        return deaths[()], float(carry)
    return deaths, np.asarray(carry, float)


def check_finite(name: str, value) -> None:
    """ValueError if ``value`` (a state of the plant) holds NaN or inf.

    Parameters
    ----------
    name : str
        What the value is, for the message (e.g. ``"biomass"``).
    value : float or array
        The state to check.

    Examples
    --------
    >>> check_finite("biomass", [62.4, 66.1])  # finite: nothing happens
    >>> check_finite("biomass", float("nan"))
    Traceback (most recent call last):
    ...
    ValueError: the biomass became non-finite (array(nan)): the parameters or inputs drive the model out of its range (for example exponents with m > n make growth explode)
    """
    if type(value) is bool or not isinstance(name, str):
        raise ValueError(f"check_finite(name, value) needs a string name and a numeric value, got {name!r}, "
                         f"{value!r:.80}")
    arr = np.asarray(value)
    try:
        finite = np.isfinite(arr).all()
    except TypeError:   # only on the failure path: the happy path costs nothing more
        raise TypeError(f"the {name} must be numeric, got {value!r:.80}") from None
    if not finite:
        bad = arr if arr.ndim == 0 else arr[~np.isfinite(arr)][0]
        raise ValueError(f"the {name} became non-finite ({bad!r}): the parameters or inputs drive the model "
                         f"out of its range (for example exponents with m > n make growth explode)")


def rk4(rate, x, dt=1.0, substeps=SUBSTEPS):
    """Classic Runge-Kutta 4 of ``x' = rate(x)`` over ``dt`` (works on numpy and CasADi).

    ``rate`` must be callable, ``dt`` a finite number > 0 and ``substeps`` an integer >= 1.
    The state ``x`` is unchecked but for its type (a number, a numeric array or a CasADi
    expression): a NaN or inf in it gives NaN or inf (IEEE propagation, never a number).

    Parameters
    ----------
    rate : callable
        ``rate(x)``, the right-hand side.
    x : float, array or CasADi expression
        The initial state (unchecked but for its type).
    dt : float
        The time to integrate over (finite, > 0).
    substeps : int
        RK4 sub-steps per day (>= 1; default :data:`SUBSTEPS`).

    Examples
    --------
    >>> round(rk4(lambda x: -x, 1.0, substeps=1), 6)  # one classical RK4 step of x' = -x
    0.375
    """
    if not callable(rate):
        raise TypeError(f"rate must be a callable rate(x), got {type(rate).__name__}")
    _state("x", x)
    return _rk4(rate, x, check_real("dt", dt, 0.0, lo_open=True), _substeps(substeps))


def _rk4(rate, x, dt=1.0, substeps=SUBSTEPS):
    h = dt / substeps
    for _ in range(substeps):
        k1 = rate(x)
        k2 = rate(x + 0.5 * h * k1)
        k3 = rate(x + 0.5 * h * k2)
        k4 = rate(x + h * k3)
        x = x + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
    return x


def _day_inputs(xi, n_alive, f, substeps) -> None:
    _num("xi (the biomass)", xi, 0.0)
    _count("n_alive", n_alive)
    _num("f", f, 0.0)
    _substeps(substeps)


def step_biomass(xi, n_alive, f, T, DO, UIA, params: Params | None = None, ops=NUMPY, substeps=SUBSTEPS):
    """Biomass after one day of constant inputs (RK4), never negative. Vectorised in numpy.

    With the numpy backend ``xi`` must be >= 0 g (a NaN or inf biomass is unchecked: it
    propagates as NaN, never clamped to a number; :func:`step_day` raises on it),
    ``n_alive`` an integer >= 0, ``f`` finite and >= 0, ``T`` finite, ``DO`` and ``UIA``
    finite and >= 0 and ``substeps`` an integer >= 1 (ValueError otherwise); other backends
    (CasADi symbols, fishlib.plants' scalar backend) are unchecked.

    Parameters
    ----------
    xi : float or array
        Biomass of the population, g (>= 0).
    n_alive : int or array of int
        Fish alive (>= 0), held constant within the day.
    f : float or array
        Relative feeding rate (finite, >= 0; the controllers keep it in [0.1, 1]).
    T : float or array
        Water temperature, degC (finite).
    DO : float or array
        Dissolved oxygen, mg/L (finite, >= 0).
    UIA : float or array
        Unionized ammonia, mg/L (finite, >= 0).
    params : Params, optional
        The model's parameters; None: ``Params()``, the paper's printed values.
    ops : namespace
        The backend: :data:`NUMPY` (default; inputs checked), :data:`CASADI` (symbols,
        unchecked) or fishlib.plants' scalar backend.
    substeps : int
        RK4 sub-steps per day (>= 1; default :data:`SUBSTEPS`).

    Examples
    --------
    >>> fed = step_biomass(62.4, 10, 1.0, 29.7, 8.0, 0.04, Params.for_cases())
    >>> unfed = step_biomass(62.4, 10, 0.0, 29.7, 8.0, 0.04, Params.for_cases())
    >>> round(float(fed), 3), round(float(unfed), 3)  # fed fish grow, unfed ones lose weight
    (66.126, 62.336)
    """
    p = _p(params)
    if ops is CASADI:
        # symbolic: each RK4 stage builds its own factors, the graph the committed robustness
        # study's MPC models were solved on (sharing them moves IPOPT's iterates in the last bits)
        rate = lambda x: _biomass_rate(x, n_alive, _day_coefficients(f, T, DO, UIA, p, ops), p, ops, 0.0)  # noqa: E731
    else:
        # numeric: the water and the ration are constant within the day, so their factors are
        # computed once, the same floating-point operations as per stage, bit for bit
        if ops is NUMPY:
            _state("xi", xi, 0.0)
            _count("n_alive", n_alive)
            _num("f", f, 0.0)
            _substeps(substeps)
            _water(T, DO, UIA, ops)
        return _step_numeric(xi, n_alive, _day_coefficients(f, T, DO, UIA, p, ops), p, substeps, ops)
    return ops.fmax(_rk4(rate, xi, 1.0, substeps), 0.0)


def _step_numeric(xi, n_alive, coeffs, p: Params, substeps, ops=NUMPY):
    rate = lambda x: _biomass_rate(x, n_alive, coeffs, p, ops, None)  # noqa: E731
    return ops.fmax(_rk4(rate, xi, 1.0, substeps), 0.0)


def step_day(xi, n_alive, f, T, DO, UIA, params: Params | None = None, substeps=SUBSTEPS, *, carry):
    """One day of the plant (numpy, scalars or arrays): ``(biomass, fish alive, deaths, carry)``.

    Growth and the continuous mortality term act over the day with the day's inputs; then
    the day's deaths of :func:`daily_deaths` (``Params.deaths_rule``, floor(p k1/100) by
    default) die, ``carry`` being the fractional deaths carried from the day before under
    ``"accumulate"`` (0 on the first day; pass the returned one on; always 0 under
    ``"floor"``). The starvation rule: a population whose mean weight after the day's growth
    (biomass / fish alive that morning) is :data:`MIN_WEIGHT_G` (1e-9 g) or less has starved:
    all its fish die that day (with floor(p k1/100) alone the last fish could never die,
    since Z < 100, and a wasting fish would "live" at 1e-19 g). A population that reaches
    zero fish has zero biomass and carries 0. A non-finite biomass raises ValueError.

    Parameters
    ----------
    xi : float or array
        Biomass of the population, g (>= 0).
    n_alive : int or array of int
        Fish alive (>= 0), held constant within the day.
    f : float or array
        Relative feeding rate (finite, >= 0; the controllers keep it in [0.1, 1]).
    T : float or array
        Water temperature, degC (finite).
    DO : float or array
        Dissolved oxygen, mg/L (finite, >= 0).
    UIA : float or array
        Unionized ammonia, mg/L (finite, >= 0).
    params : Params, optional
        The model's parameters; None: ``Params()``, the paper's printed values.
    substeps : int
        RK4 sub-steps per day (>= 1; default :data:`SUBSTEPS`).
    carry : float or array
        Fractional deaths carried from the day before, in [0, 1] (``deaths_rule="accumulate"``;
        0 on the first day and always under ``"floor"``); keyword-only where the day steps take
        it.

    Examples
    --------
    >>> xi, n, dead, carry = step_day(62.4, 10, 1.0, 29.7, 8.0, 0.04, Params.for_cases(), carry=0.0)
    >>> round(float(xi), 3), int(n), int(dead), carry
    (66.126, 10, 0, 0.0)
    >>> xi, n, dead, _ = step_day(2e-9, 1, 1.0, 29.7, 8.0, 1.4, Params.for_cases(), carry=0.0)
    >>> float(xi), int(n), int(dead)  # wasted to 0.7 ng: starved
    (0.0, 0, 1)
    """
    _day_inputs(xi, n_alive, f, substeps)
    _water(T, DO, UIA, NUMPY)
    _carry(carry)
    p = _p(params)
    return _step_day_water(xi, n_alive, f, _water_factors(T, DO, UIA, p, NUMPY), p, substeps, carry)


def step_day_water(xi, n_alive, f, water: WaterFactors, params: Params | None = None, substeps=SUBSTEPS, *,
                   carry):
    """:func:`step_day` from the day's :func:`water_factors` (numpy; each factor a scalar or an array).

    The water's factors are the only transcendental functions of the water, so seasons that
    share the water, or batches that gather each season's factors from a table computed once,
    step bit for bit as :func:`step_day` does from T, DO and UIA.

    Parameters
    ----------
    xi : float or array
        Biomass of the population, g (>= 0).
    n_alive : int or array of int
        Fish alive (>= 0), held constant within the day.
    f : float or array
        Relative feeding rate (finite, >= 0; the controllers keep it in [0.1, 1]).
    water : WaterFactors
        The day's water factors (:func:`water_factors`).
    params : Params, optional
        The model's parameters; None: ``Params()``, the paper's printed values.
    substeps : int
        RK4 sub-steps per day (>= 1; default :data:`SUBSTEPS`).
    carry : float or array
        Fractional deaths carried from the day before, in [0, 1] (``deaths_rule="accumulate"``;
        0 on the first day and always under ``"floor"``); keyword-only where the day steps take
        it.

    Examples
    --------
    >>> p = Params.for_cases()
    >>> a = step_day(62.4, 10, 1.0, 29.7, 8.0, 0.04, p, carry=0.0)
    >>> b = step_day_water(62.4, 10, 1.0, water_factors(29.7, 8.0, 0.04, p), p, carry=0.0)
    >>> a == b
    True
    """
    _day_inputs(xi, n_alive, f, substeps)
    if not isinstance(water, WaterFactors):
        raise TypeError(f"water must be the day's WaterFactors (fishlib.model.water_factors), got "
                        f"{type(water).__name__}")
    _carry(carry)
    return _step_day_water(xi, n_alive, f, water, _p(params), substeps, carry)


def _step_day_water(xi, n_alive, f, water: WaterFactors, p: Params, substeps, carry):
    with np.errstate(over="ignore", invalid="ignore"):
        xi_new = _step_numeric(xi, n_alive, _coefficients(f, water, p), p, substeps)
    check_finite("biomass", xi_new)
    n_alive = np.asarray(n_alive)
    deaths, carry = _deaths(n_alive, water.k1, p, carry, NUMPY)
    xi_new, alive, deaths, carry = _day_end(xi_new, n_alive, deaths, carry, p, NUMPY)
    dtype = _count_dtype(n_alive)
    deaths, alive = deaths.astype(dtype, copy=False), alive.astype(dtype, copy=False)
    if deaths.ndim == 0:
        return xi_new, alive[()], deaths[()], float(carry)
    return xi_new, alive, deaths, carry


def step_individual(w, f, T, DO, UIA, params: Params | None = None, substeps=SUBSTEPS):
    """One day of the individual model (Eq. 1), RK4, never negative; non-finite raises ValueError.

    Parameters
    ----------
    w : float
        Weight of the fish this morning, g (finite, >= 0).
    f : float or array
        Relative feeding rate (finite, >= 0; the controllers keep it in [0.1, 1]).
    T : float or array
        Water temperature, degC (finite).
    DO : float or array
        Dissolved oxygen, mg/L (finite, >= 0).
    UIA : float or array
        Unionized ammonia, mg/L (finite, >= 0).
    params : Params, optional
        The model's parameters; None: ``Params()``, the paper's printed values.
    substeps : int
        RK4 sub-steps per day (>= 1; default :data:`SUBSTEPS`).

    Examples
    --------
    >>> round(float(step_individual(6.24, 1.0, 29.7, 8.0, 0.04, Params.for_cases())), 3)
    7.062
    """
    _num("w", w, 0.0)
    _num("f", f, 0.0)
    _water(T, DO, UIA, NUMPY)
    _substeps(substeps)
    p = _p(params)
    with np.errstate(over="ignore", invalid="ignore"):
        w_new = np.maximum(_rk4(lambda x: _individual_rate(x, f, T, DO, UIA, p, NUMPY), w, 1.0, substeps), 0.0)
    check_finite("weight", w_new)
    return w_new


def simulate_open_loop(w0, f, T, DO, UIA, n_fish=1, params: Params | None = None, individual=False):
    """Open-loop season from daily input arrays; returns (mean weight, alive) per day start.

    Arrays of length ``n_days`` give the inputs; the outputs have ``n_days + 1`` entries
    (the initial state and the state after each day). ``individual=True`` runs Eq. 1. A
    state that becomes non-finite raises ValueError naming the day.

    Parameters
    ----------
    w0 : float
        Initial mean weight, g (> 0).
    f, T, DO, UIA : array or float
        The daily inputs: arrays of one value per day (or one number for every day).
    n_fish : int
        Fish stocked (>= 1).
    params : Params, optional
        The model's parameters; None: ``Params()``, the paper's printed values.
    individual : bool
        Run one fish's Eq. 1 instead of the population's Eq. 2.

    Examples
    --------
    >>> days = np.ones(3)
    >>> w, alive = simulate_open_loop(6.24, days, 29.7 * days, 8.0 * days, 0.04 * days, n_fish=10,
    ...                               params=Params.for_cases())
    >>> np.round(w, 3).tolist(), alive.tolist()
    ([6.24, 6.613, 7.0, 7.402], [10, 10, 10, 10])
    """
    p = _p(params)
    w0, n_fish = check_real("w0", w0, 0.0, lo_open=True), check_int("n_fish", n_fish, 1)
    individual = check_bool("individual", individual)
    arrays = {}
    for name, x in (("f", f), ("T", T), ("DO", DO), ("UIA", UIA)):
        try:
            arrays[name] = np.asarray(x, dtype=float)
        except (TypeError, ValueError):
            raise ValueError(f"{name} must be daily numbers (an array or one number), got {x!r:.80}") from None
    try:
        f, T, DO, UIA = np.broadcast_arrays(*arrays.values())
    except ValueError:
        shapes = ", ".join(f"{k} {a.shape}" for k, a in arrays.items())
        raise ValueError(f"f, T, DO and UIA must have one value per day or be one number, got shapes {shapes}") from None
    if f.ndim != 1 or f.size < 1:
        raise ValueError(f"f, T, DO and UIA must be 1-D, at least one day, got shape {f.shape}")
    nd = f.shape[0]
    f, T = check_profile("f", f, nd, 0.0), check_profile("T", T, nd)
    DO, UIA = check_profile("DO", DO, nd, 0.0), check_profile("UIA", UIA, nd, 0.0)
    w = np.empty(nd + 1)
    alive = np.empty(nd + 1, dtype=np.int64)
    w[0], alive[0] = w0, n_fish
    xi, pa, carry = w0 * n_fish, np.int64(n_fish), 0.0
    for d in range(nd):
        try:
            if individual:
                w[d + 1] = step_individual(w[d], f[d], T[d], DO[d], UIA[d], p)
                alive[d + 1] = n_fish
                continue
            if pa > 0:
                xi, pa, _, carry = step_day(xi, pa, f[d], T[d], DO[d], UIA[d], p, carry=carry)
        except ValueError as exc:
            raise ValueError(f"day {d + 1}: {exc}") from None
        alive[d + 1] = pa
        w[d + 1] = xi / pa if pa > 0 else 0.0
    return w, alive


def psi_max(params: Params | None = None) -> float:
    """Psi at f = 1 and optimal water (tau = sigma = 1).

    Parameters
    ----------
    params : Params, optional
        The model's parameters; None: ``Params()``, the paper's printed values.

    Examples
    --------
    >>> psi_max()
    0.23312
    """
    p = _p(params)
    return p.h * p.rho * p.b * (1.0 - p.a)


def uia_for_mortality(k1_percent: float, params: Params | None = None) -> float:
    """Inverse of :func:`mortality`: the UIA (mg/L) at which k1 equals ``k1_percent``.

    Parameters
    ----------
    k1_percent : float
        The daily mortality, percent, in (0, Z).
    params : Params, optional
        The model's parameters; None: ``Params()``, the paper's printed values.

    Examples
    --------
    >>> round(uia_for_mortality(10.0), 4)  # mg/L that kills 10 % a day
    0.5885
    """
    p = _p(params)
    k1_percent = check_real("k1_percent", k1_percent, 0.0, p.Z, lo_open=True, hi_open=True)
    return p.eta - math.log(p.Z / k1_percent - 1.0) / p.beta
