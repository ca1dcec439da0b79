"""The bioenergetic growth model, written once for numpy and CasADi.

Every function takes an ``ops`` backend (:data:`NUMPY` by default, :data:`CASADI` for the
MPC's symbolic prediction model), so the controllers' prediction model is these very
equations, not a second copy. Units: grams, days, degC, mg/L.

Individual model (paper Eq. 1)::

    dw/dt = Psi(f, T, DO) v(UIA) w**m - k(T) w**n,
    Psi = h rho f b (1 - a) tau(T) sigma(DO),   k(T) = k_min exp(j (T - T_min)).

Population model (paper Eq. 2), as printed (``Params.growth == "printed"``)::

    dxi/dt = p_s xi_i + Psi v xi**m - k xi**n - p (k1/100) xi_a,   xi_a = xi / p,
    p decreases once a day by floor(p k1 / 100).

Because ``xi**m`` acts on the *total* biomass, the mean fish grows as if its anabolism were
multiplied by ``p**(m-1)`` (and its catabolism by ``p**(n-1)``): ten fish each grow slower
than one. ``growth="per_capita"`` sums anabolism and catabolism over individual fish,
``p (Psi v (xi/p)**m - k (xi/p)**n)``, so mean growth does not depend on p.

Piecewise factors use their continuous values at the boundaries, where the paper's strict
inequalities leave gaps: tau(T_opt) = 1, sigma(DO_crit) = 1, v(UIA_crit) = 1.
"""
from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np

from .params import Params

NUMPY = SimpleNamespace(exp=np.exp, fmin=np.fmin, fmax=np.fmax, where=np.where, floor=np.floor)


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


def _p(params: Params | None) -> Params:
    return Params() if params is None else params


def tau(T, params: Params | None = None, ops=NUMPY):
    """Temperature factor in (0, 1]; 1 at T_opt, exp(-kappa) at T_min and T_max.

    Examples
    --------
    >>> float(tau(Params().T_opt))  # best at the optimum
    1.0
    """
    p = _p(params)
    hi = (T - p.T_opt) / (p.T_max - p.T_opt)
    lo = (p.T_opt - T) / (p.T_opt - p.T_min)
    r = ops.where(T > p.T_opt, hi, lo)
    return ops.exp(-p.kappa * r**4)


def sigma(DO, params: Params | None = None, ops=NUMPY):
    """Dissolved-oxygen factor in [0, 1]: 0 below DO_min, linear, 1 above DO_crit.

    Examples
    --------
    >>> float(sigma(8.0)), float(sigma(0.0))
    (1.0, 0.0)
    """
    p = _p(params)
    return ops.fmin(ops.fmax((DO - p.DO_min) / (p.DO_crit - p.DO_min), 0.0), 1.0)


def v(UIA, params: Params | None = None, ops=NUMPY):
    """Unionized-ammonia factor in [0, 1]: 1 below UIA_crit, linear, 0 above UIA_max.

    Examples
    --------
    >>> float(v(0.0))
    1.0
    """
    p = _p(params)
    return ops.fmin(ops.fmax((p.UIA_max - UIA) / (p.UIA_max - p.UIA_crit), 0.0), 1.0)


def catabolism(T, params: Params | None = None, ops=NUMPY):
    """Fasting catabolism coefficient k(T) = k_min exp(j (T - T_min)), g^(1-n)/day.

    Examples
    --------
    >>> round(float(catabolism(33.0)), 6)
    0.001498
    """
    p = _p(params)
    return p.k_min * ops.exp(p.j * (T - p.T_min))


def mortality(UIA, params: Params | None = None, ops=NUMPY):
    """Mortality k1(UIA) in percent of the population per day (logistic fit to Sink 2010).

    Examples
    --------
    >>> round(float(mortality(0.0)), 6)  # k_min, percent a day
    0.024997
    """
    p = _p(params)
    return p.Z / (1.0 + ops.exp(-p.beta * (UIA - p.eta)))


def anabolism(f, T, DO, params: Params | None = None, ops=NUMPY):
    """Anabolism coefficient Psi = h rho f b (1-a) tau(T) sigma(DO), g^(1-m)/day.

    Examples
    --------
    >>> round(float(anabolism(1.0, 33.0, 8.0)), 5)
    0.23312
    """
    p = _p(params)
    return p.h * p.rho * f * p.b * (1.0 - p.a) * tau(T, p, ops) * sigma(DO, p, ops)


def individual_rate(w, f, T, DO, UIA, params: Params | None = None, ops=NUMPY):
    """dw/dt of one fish (paper Eq. 1), g/day. Negative weights are treated as zero.

    Examples
    --------
    >>> round(float(individual_rate(10.0, 1.0, 33.0, 8.0, 0.0)), 4)  # g/day
    1.0807
    """
    p = _p(params)
    w = ops.fmax(w, 0.0)
    return anabolism(f, T, DO, p, ops) * v(UIA, p, ops) * w**p.m - catabolism(T, p, ops) * w**p.n


def biomass_rate(xi, n_alive, f, T, DO, UIA, params: Params | None = None, ops=NUMPY, stocking=0.0):
    """dxi/dt of the population (paper Eq. 2), g/day; ``stocking`` is p_s xi_i in g/day.

    ``n_alive`` is held constant within the day; deaths are applied once a day by
    :func:`daily_deaths`. The mortality term p (k1/100) xi_a equals (k1/100) xi.

    Examples
    --------
    >>> round(float(biomass_rate(100.0, 10, 1.0, 33.0, 8.0, 0.0)), 4)  # g/day, ten 10 g fish
    5.0127
    """
    p = _p(params)
    xi = ops.fmax(xi, 0.0)
    psi_v = anabolism(f, T, DO, p, ops) * v(UIA, p, ops)
    k = catabolism(T, p, ops)
    if p.growth == "printed":
        growth = psi_v * xi**p.m - k * xi**p.n
    else:
        nz = ops.fmax(n_alive, 1e-12)
        wbar = xi / nz
        growth = n_alive * (psi_v * wbar**p.m - k * wbar**p.n)
    if p.mortality_term == "deaths":
        return stocking + growth
    return stocking + growth - mortality(UIA, p, ops) / 100.0 * xi


def daily_deaths(n_alive, UIA, params: Params | None = None):
    """Fish that die on a day: floor(p k1(UIA) / 100), our reading of the paper's INT(p k1).

    Examples
    --------
    >>> int(daily_deaths(10, 0.0)), int(daily_deaths(10, uia_for_mortality(10.0)))
    (0, 1)
    """
    k1 = mortality(UIA, params)
    # the 1e-9 keeps a product that is a whole number in exact arithmetic from flooring one lower
    deaths = np.floor(np.asarray(n_alive) * k1 / 100.0 + 1e-9)
    return np.minimum(deaths, n_alive).astype(np.asarray(n_alive).dtype, copy=False)


def rk4(rate, x, dt=1.0, substeps=SUBSTEPS):
    """Classic Runge-Kutta 4 of ``x' = rate(x)`` over ``dt`` (works on numpy and CasADi).

    Examples
    --------
    >>> round(rk4(lambda x: -x, 1.0, substeps=1), 6)  # one classical RK4 step of x' = -x
    0.375
    """
    h = dt / substeps
    for _ in range(substeps):
        k1 = rate(x)
        k2 = rate(x + 0.5 * h * k1)
        k3 = rate(x + 0.5 * h * k2)
        k4 = rate(x + h * k3)
        x = x + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
    return x


def step_biomass(xi, n_alive, f, T, DO, UIA, params: Params | None = None, ops=NUMPY, substeps=SUBSTEPS):
    """Biomass after one day of constant inputs (RK4), never negative. Vectorised in numpy."""
    p = _p(params)
    new = rk4(lambda x: biomass_rate(x, n_alive, f, T, DO, UIA, p, ops), xi, 1.0, substeps)
    return ops.fmax(new, 0.0)


def step_day(xi, n_alive, f, T, DO, UIA, params: Params | None = None, substeps=SUBSTEPS):
    """One day of the plant (numpy, scalars or arrays): returns (biomass, fish alive, deaths).

    Growth and the continuous mortality term act over the day with the day's inputs; then
    floor(p k1/100) fish die. A population that reaches zero has zero biomass.

    Examples
    --------
    >>> xi, n, dead = step_day(62.4, 10, 1.0, 29.7, 8.0, 0.04, Params.for_cases())
    >>> round(float(xi), 3), int(n), int(dead)
    (66.126, 10, 0)
    """
    p = _p(params)
    xi_new = step_biomass(xi, n_alive, f, T, DO, UIA, p, NUMPY, substeps)
    deaths = daily_deaths(n_alive, UIA, p)
    alive = n_alive - deaths
    if p.mortality_term == "deaths":  # the dead take their share of the biomass with them
        xi_new = xi_new * alive / np.maximum(n_alive, 1)
    xi_new = np.where(alive > 0, xi_new, 0.0)
    return xi_new, alive, deaths


def step_individual(w, f, T, DO, UIA, params: Params | None = None, substeps=SUBSTEPS):
    """One day of the individual model (Eq. 1), RK4, never negative.

    Examples
    --------
    >>> round(float(step_individual(6.24, 1.0, 29.7, 8.0, 0.04, Params.for_cases())), 3)
    7.062
    """
    p = _p(params)
    return np.fmax(rk4(lambda x: individual_rate(x, f, T, DO, UIA, p), w, 1.0, substeps), 0.0)


def simulate_open_loop(w0, f, T, DO, UIA, n_fish=1, params: Params | None = None, individual=False):
    """Open-loop season from daily input arrays; returns (mean weight, alive) per day start.

    Arrays of length ``n_days`` give the inputs; the outputs have ``n_days + 1`` entries
    (the initial state and the state after each day). ``individual=True`` runs Eq. 1.

    Examples
    --------
    >>> days = np.ones(3)
    >>> w, alive = simulate_open_loop(6.24, days, 29.7 * days, 8.0 * days, 0.04 * days, n_fish=10,
    ...                               params=Params.for_cases())
    >>> np.round(w, 3).tolist(), alive.tolist()
    ([6.24, 6.613, 7.0, 7.402], [10, 10, 10, 10])
    """
    p = _p(params)
    f, T, DO, UIA = (np.asarray(x, float) for x in np.broadcast_arrays(f, T, DO, UIA))
    nd = f.shape[0]
    w = np.empty(nd + 1)
    alive = np.empty(nd + 1, dtype=np.int64)
    w[0], alive[0] = w0, n_fish
    xi, pa = w0 * n_fish, np.int64(n_fish)
    for d in range(nd):
        if individual:
            w[d + 1] = step_individual(w[d], f[d], T[d], DO[d], UIA[d], p)
            alive[d + 1] = n_fish
            continue
        if pa > 0:
            xi, pa, _ = step_day(xi, pa, f[d], T[d], DO[d], UIA[d], p)
        alive[d + 1] = pa
        w[d + 1] = xi / pa if pa > 0 else 0.0
    return w, alive


def psi_max(params: Params | None = None) -> float:
    """Psi at f = 1 and optimal water (tau = sigma = 1).

    Examples
    --------
    >>> psi_max()
    0.23312
    """
    p = _p(params)
    return p.h * p.rho * p.b * (1.0 - p.a)


def uia_for_mortality(k1_percent: float, params: Params | None = None) -> float:
    """Inverse of :func:`mortality`: the UIA (mg/L) at which k1 equals ``k1_percent``.

    Examples
    --------
    >>> round(uia_for_mortality(10.0), 4)  # mg/L that kills 10 % a day
    0.5885
    """
    p = _p(params)
    if not (0 < k1_percent < p.Z):
        raise ValueError(f"k1_percent must be in (0, Z={p.Z}), got {k1_percent!r}")
    return p.eta - math.log(p.Z / k1_percent - 1.0) / p.beta
