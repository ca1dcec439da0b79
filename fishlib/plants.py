"""The plant is not the model: plant parameter draws and the plants ``simulate`` can run.

Parameter draws (both seeded, both return a list of :class:`~fishlib.params.Params`):

* :func:`box_plants` -- each of ``names`` (default h, rho, m, n, k_min, j, T_opt) drawn
  independently and uniformly in ``nominal * [1 - x, 1 + x]``.
* :func:`gaussian_plants` -- ``names`` drawn from a multivariate normal with a given mean
  vector and covariance (the calibration's, once ``data/calibrated_parameters.csv`` lands).
  Draws that are not valid ``Params`` (say a negative k_min) are rejected and redrawn, so
  the distribution is the normal truncated to valid parameters; the rejection count is
  reported on ``gaussian_plants.last_rejected``.

Plants (what ``simulate(..., plant=...)`` integrates):

* :class:`PopulationPlant` -- the paper's population model, the book's plant until now:
  biomass and a count of fish, :func:`fishlib.model.step_day` each day.
* :class:`IndividualFish` -- heterogeneous fish under the per-capita reading: every fish
  has its own weight, drawn at stocking as ``w0 * (1 + cv0 * z)`` (z standard normal,
  truncated at +/- 3 sd, cv0 = 0.75 / 5.57 = 13.5 %, the day-0 spread of Dampin et al.
  2012), and grows by the individual equation (paper Eq. 1) with the continuous mortality
  term applied to each fish (``-(k1/100) w_i``), so that the sum over fish is the per-capita
  population equation. The day's deaths of :func:`fishlib.model.daily_deaths` die at the
  day's end, as in the population model (floor(p k1/100) by default, the carry of
  ``deaths_rule="accumulate"`` kept from day to day); the starvation rule is per fish: a
  fish whose weight falls to 1 ng (``model.MIN_WEIGHT_G``) dies, and counts among the day's
  deaths. The other deaths are drawn at random (seeded) among the fish still above it, and a dead fish takes its
  weight with it. With identical fish it therefore reproduces ``PopulationPlant`` with
  ``growth="per_capita"`` exactly on days without deaths, and always under
  ``mortality_term="deaths"`` (tests check both); under ``"continuous"`` the population
  model keeps the dead fish's biomass on the day they die, the individual plant does not. The printed reading
  (xi**m on the total biomass) has no individual fish in it, so ``IndividualFish`` refuses
  ``growth="printed"``.

  Cohorts that spread (``growth_cv > 0``, issue 20): with one growth equation for all,
  the fish *converge* (w**m with m < 1 lets small fish grow faster in relative terms; the
  CV falls from 13.5 % to 2 % by day 85), whereas real cohorts spread: Dampin et al.'s
  (2012) own fish went from a CV of 13.5 % at stocking to 20.9 % at day 28 and stayed
  between 17.7 % and 20.9 % to day 336 (``data/tilapia_growth_dampin2012.csv``). Growth
  depensation of this kind is persistent individual differences in growth rate: size-graded
  tilapia fry kept their ranks (Saoud et al., "Evaluating the benefits of size sorting
  tilapia fry before stocking": 2.6, 3.7 and 4.9 g graded fry grew to 13.3, 18.8 and 27.0 g
  in 7 weeks at 5 % BW a day, the large class 5.5-fold against the small one's 5.1-fold),
  and in ponds the size at stocking predicts the size at harvest (Palada-de Vera & Eknath
  1993, Aquaculture 111, doi:10.1016/0044-8486(93)90033-U: positive correlations, weaker
  towards the harvest). Our reading: each fish's intake term (the h w**m term of Eq. 1) is
  multiplied by its own ``g_i = 1 + growth_cv * u_i``, kept for the season, ``u_i`` the
  standard normal ``size_corr z_i + sqrt(1 - size_corr**2) z'_i`` truncated at +/- 3, with
  ``z_i`` the fish's stocking draw (``size_corr = 1``: the fish that start large are the
  ones with the larger appetite, as the two sources say). ``growth_cv`` is fitted to
  Dampin's CVs by :func:`fit_growth_cv`: 0.034 (400 fish) for a fish that grows like Dampin's (h = 1.2,
  k_min = 0.13, per capita) at ``size_corr = 1`` (the best of 1, 0.5, 0: RSS 0.0073, 0.011,
  0.016 over the 12 weighings), whose CV then rises from 13.5 % to 14.6 % at day 28, 18 % at
  day 140 and 21 % at day 336: the rise and the level, not Dampin's jump in the first month
  (which a persistent multiplier cannot make). The default 0 keeps the converging fish of
  before, bit for bit.
"""
from __future__ import annotations

import math
from dataclasses import fields
from types import SimpleNamespace

import numpy as np

from . import model
from .checks import check_instance, check_int, check_real, check_seed
from .data import load_growth
from .params import Params

#: Parameters of the +/- x % box (issue 9): growth coefficient, photoperiod, the two exponents,
#: fasting catabolism and its temperature coefficient, the optimal temperature.
BOX_NAMES = ("h", "rho", "m", "n", "k_min", "j", "T_opt")
_NUMERIC = tuple(f.name for f in fields(Params) if f.name not in ("growth", "mortality_term", "deaths_rule"))


def _check_names(names) -> tuple:
    if isinstance(names, str) or not isinstance(names, (tuple, list, np.ndarray)):
        raise ValueError(f"names must be a sequence of numeric Params field names {_NUMERIC}, got {names!r}")
    names = tuple(names)
    bad = [n for n in names if n not in _NUMERIC]
    if not names or bad:
        raise ValueError(f"names must be numeric Params fields {_NUMERIC}, got unknown {bad or 'none'}")
    return names


def _rng(seed) -> np.random.Generator:
    if isinstance(seed, np.random.Generator):
        return seed
    if not isinstance(seed, np.random.SeedSequence):
        try:
            check_seed("seed", seed)
        except ValueError:
            raise ValueError(f"seed must be an integer >= 0, a SeedSequence or a Generator, got {seed!r}") from None
    return np.random.default_rng(seed)


def _check_base(base) -> Params:
    if base is None:
        return Params.for_cases()
    return check_instance("base", base, Params, "a fishlib Params or None")


def box_plants(n: int, rel: float = 0.1, names=BOX_NAMES, base: Params | None = None, seed=0) -> list[Params]:
    """``n`` plants with each of ``names`` uniform in ``nominal * [1 - rel, 1 + rel]``.

    Parameters
    ----------
    n : int
        Number of plants (>= 1).
    rel : float
        Half-width of the box as a fraction of the nominal value, in [0, 0.5].
    names : sequence of str
        The ``Params`` fields to vary (default :data:`BOX_NAMES`).
    base : Params
        The nominal parameters (default ``Params.for_cases()``).
    seed : int, SeedSequence or Generator
        Seed of the draw.

    Returns
    -------
    list of Params

    Examples
    --------
    >>> plants = box_plants(3, seed=0)
    >>> len(plants), all(0.72 <= p.h <= 0.88 for p in plants)  # h = 0.8 +/- 10 %
    (3, True)
    """
    n = check_int("n", n, 1)
    rel = check_real("rel", rel, 0.0, 0.5)
    names = _check_names(names)
    base = _check_base(base)
    u = _rng(seed).uniform(-1.0, 1.0, size=(n, len(names)))
    out = []
    for row in u:
        changes = {k: getattr(base, k) * (1.0 + rel * x) for k, x in zip(names, row)}
        try:
            out.append(base.replace(**changes))
        except ValueError as exc:
            raise ValueError(f"rel={rel} takes a parameter out of its valid range: {exc}") from exc
    return out


def gaussian_plants(n: int, names, mean, cov, base: Params | None = None, seed=0,
                    max_tries: int = 100) -> list[Params]:
    """``n`` plants with ``names`` drawn from N(mean, cov), invalid draws rejected.

    Parameters
    ----------
    n : int
        Number of plants (>= 1).
    names : sequence of str
        The ``Params`` fields drawn, in the order of ``mean`` and ``cov``.
    mean : array_like, shape (k,)
        Mean vector.
    cov : array_like, shape (k, k)
        Covariance, symmetric positive semi-definite.
    base : Params
        The values of the fields not drawn (default ``Params.for_cases()``).
    seed : int, SeedSequence or Generator
        Seed of the draw.
    max_tries : int
        Draws allowed per accepted plant before giving up (ValueError).

    Returns
    -------
    list of Params

    Examples
    --------
    >>> plants = gaussian_plants(2, ["h", "rho"], [0.8, 1.0], np.diag([1e-4, 1e-4]), seed=0)
    >>> [round(p.h, 3) for p in plants], gaussian_plants.last_rejected
    ([0.801, 0.806], 0)
    """
    n = check_int("n", n, 1)
    names = _check_names(names)
    max_tries = check_int("max_tries", max_tries, 1)
    base = _check_base(base)
    rng = _rng(seed)
    k = len(names)
    try:
        mean = np.asarray(mean, float)
    except (TypeError, ValueError):
        raise ValueError(f"mean must be {k} finite numbers (one per name), got {mean!r}") from None
    try:
        cov = np.asarray(cov, float)
    except (TypeError, ValueError):
        raise ValueError(f"cov must be a finite symmetric {k}x{k} matrix, got {cov!r}") from None
    if mean.shape != (k,) or not np.isfinite(mean).all():
        raise ValueError(f"mean must be {k} finite numbers (one per name), got shape {mean.shape}")
    if cov.shape != (k, k) or not np.isfinite(cov).all() or not np.allclose(cov, cov.T):
        raise ValueError(f"cov must be a finite symmetric {k}x{k} matrix, got shape {cov.shape}")
    if np.linalg.eigvalsh(cov).min() < -1e-12 * max(1.0, np.abs(cov).max()):
        raise ValueError("cov must be positive semi-definite")
    out, rejected = [], 0
    while len(out) < n:
        x = rng.multivariate_normal(mean, cov, method="eigh")
        try:
            out.append(base.replace(**dict(zip(names, map(float, x)))))
        except ValueError:
            rejected += 1
            if rejected > max_tries * n:
                raise ValueError(f"more than {max_tries} invalid draws per plant: mean/cov put most of the "
                                 "mass outside valid Params") from None
    gaussian_plants.last_rejected = rejected
    return out


gaussian_plants.last_rejected = 0


def day0_cv() -> float:
    """Coefficient of variation of the stocked fish: day-0 sd / mean of Dampin et al. (2012).

    Examples
    --------
    >>> round(day0_cv(), 4)
    0.1346
    """
    g = load_growth()
    row = g.loc[g["day"] == 0].iloc[0]
    return float(row["std_weight_g"] / row["mean_weight_g"])


class Plant:
    """What ``simulate`` integrates. ``reset`` once per season, then ``step`` once a day.

    Subclasses expose ``biomass`` (g), ``alive`` (fish) and ``weights`` (the individual
    weights of the fish alive, or None when the plant has no individual fish).

    Examples
    --------
    >>> plant = as_plant(Params.for_cases(), Params())
    >>> isinstance(plant, Plant), plant.weights is None  # the population model has no individual fish
    (True, True)
    """

    params: Params

    def __init__(self):   # subclasses take their parameters; an unknown keyword is named
        pass

    def reset(self, scenario, rng: np.random.Generator) -> None:  # pragma: no cover - abstract
        """Stock the season: ``scenario.n_fish`` fish of ``scenario.w0`` g (and their spread, if any).

        Parameters
        ----------
        scenario : Scenario
            The season (its ``n_fish`` and ``w0``).
        rng : numpy.random.Generator
            The plant's random stream (unused by a deterministic plant).
        """
        raise NotImplementedError

    def step(self, f, T, DO, UIA) -> int:  # pragma: no cover - abstract
        """Integrate one day; return the fish that died at its end.

        Parameters
        ----------
        f : float
            The day's feeding rate, in [0, 1].
        T : float
            The day's temperature, degC.
        DO, UIA : float
            The day's dissolved oxygen and unionized ammonia, mg/L (>= 0).
        """
        raise NotImplementedError

    weights = None


#: Scalar backend of the model for one season's plant: Python floats where numpy scalars
#: cost ~1 us an operation. It keeps numpy's exp (math.exp differs from it in the last bit for
#: ~5 % of arguments) and makes ``where`` return a 0-d array, so tau's ``r**4`` is numpy's
#: power too; the result is bit-identical to :func:`fishlib.model.step_day` (tests check it
#: on random inputs under every reading) at ~2x its speed.
_SCALAR = SimpleNamespace(exp=lambda x: float(np.exp(x)), fmin=min, fmax=max,
                          where=lambda c, a, b: np.asarray(a if c else b), floor=math.floor,
                          select=lambda c, a, b: a if c else b)


def step_day_scalar(xi: float, n_alive: int, f, T, DO, UIA, params: Params, carry: float = 0.0):
    """:func:`fishlib.model.step_day` for Python scalars: (biomass, fish alive, deaths, carry).

    The same deaths rule (``params.deaths_rule``, with its ``carry``), the same starvation
    rule (biomass 0 g: every fish dies) and the same ValueError on a non-finite biomass.
    Each argument is checked first (ValueError naming it): ``xi >= 0``, ``n_alive`` an
    integer >= 0, ``f`` in [0, 1], ``T`` finite, ``DO`` and ``UIA >= 0``, ``carry`` in [0, 1].

    Parameters
    ----------
    xi : float
        Biomass, g (>= 0).
    n_alive : int
        Fish alive (>= 0).
    f : float
        The day's feeding rate, in [0, 1].
    T : float
        The day's temperature, degC.
    DO, UIA : float
        The day's dissolved oxygen and unionized ammonia, mg/L (>= 0).
    params : Params
        The plant's parameters.
    carry : float
        Fractional deaths carried from the day before, in [0, 1].

    Examples
    --------
    >>> xi, alive, dead, carry = step_day_scalar(62.4, 10, 1.0, 29.7, 8.0, 0.04, Params.for_cases())
    >>> round(xi, 3), alive, dead, carry  # as model.step_day's example
    (66.126, 10, 0, 0.0)
    """
    check_real("xi", xi, 0.0)
    check_int("n_alive", n_alive, 0)
    check_real("f", f, 0.0, 1.0)
    check_real("T", T)
    check_real("DO", DO, 0.0)
    check_real("UIA", UIA, 0.0)
    check_instance("params", params, Params, "a fishlib Params")
    check_real("carry", carry, 0.0, 1.0)
    return _step_day_scalar(xi, n_alive, f, T, DO, UIA, params, carry)


def _step_day_scalar(xi, n_alive, f, T, DO, UIA, params, carry=0.0):
    # the unchecked kernel: the plant's daily step and Q-learning's evaluations, whose inputs
    # were checked once (the scenario, the controller's Decision)
    try:
        xi_new = float(model.step_biomass(xi, n_alive, f, T, DO, UIA, params, ops=_SCALAR))
    except OverflowError:   # Python floats raise where numpy overflows to inf
        xi_new = math.inf
    model.check_finite("biomass", xi_new)
    k1 = float(model.mortality(UIA, params, ops=_SCALAR))
    deaths, carry = model._deaths(n_alive, k1, params, carry, _SCALAR)   # the one deaths rule
    return model._day_end(xi_new, n_alive, deaths, carry, params, _SCALAR)


class PopulationPlant(Plant):
    """The population model (biomass and a fish count): :func:`fishlib.model.step_day`.

    Integrated with :func:`step_day_scalar`, bit-identical to ``step_day`` and faster.

    Parameters
    ----------
    params : Params
        The plant's parameters.

    Examples
    --------
    >>> from fishlib.scenarios import case
    >>> plant = PopulationPlant(Params.for_cases())
    >>> plant.reset(case(1))  # 10 fish of 6.24 g
    >>> plant.step(1.0, 29.7, 8.0, 0.04)  # one day fed f = 1: nobody dies
    0
    >>> round(plant.biomass, 3), plant.alive
    (66.126, 10)
    """

    def __init__(self, params: Params):
        if not isinstance(params, Params):
            raise ValueError(f"params must be a fishlib Params, got {type(params).__name__}")
        self.params = params

    def reset(self, scenario, rng=None) -> None:
        self.biomass, self.alive = float(scenario.w0 * scenario.n_fish), int(scenario.n_fish)
        self.carry = 0.0   # fractional deaths carried from day to day (deaths_rule="accumulate")

    def step(self, f, T, DO, UIA) -> int:
        self.biomass, self.alive, deaths, self.carry = _step_day_scalar(
            self.biomass, self.alive, float(f), float(T), float(DO), float(UIA), self.params, self.carry)
        return deaths

    def __repr__(self) -> str:
        return f"PopulationPlant({self.params!r})"


class IndividualFish(Plant):
    """Every fish simulated on its own, per-capita growth (see the module docstring).

    ``cv0`` is the spread of the stocked weights (default :func:`day0_cv`, 13.5 %); the
    draw is truncated at +/- 3 sd so no fish starts at or below zero.

    Parameters
    ----------
    params : Params
        The plant's parameters, read per capita (``growth="per_capita"``).
    cv0 : float, optional
        CV of the stocking weights, in [0, 1/3); None: :func:`day0_cv`, Dampin's day-0 spread.
    growth_cv : float
        CV of each fish's growth multiplier, in [0, 1/3) (0: one growth equation).
    size_corr : float
        Correlation of the multiplier with the stocking size, in [-1, 1].

    Examples
    --------
    >>> from fishlib.scenarios import case
    >>> plant = IndividualFish(Params.for_cases().replace(growth="per_capita"))
    >>> plant.reset(case(1), np.random.default_rng(0))
    >>> plant.alive, round(mean_weight(plant), 3)  # 10 fish around 6.24 g
    (10, 6.311)
    """

    def __init__(self, params: Params, cv0: float | None = None, growth_cv: float = 0.0, size_corr: float = 1.0):
        if not isinstance(params, Params):
            raise ValueError(f"params must be a fishlib Params, got {type(params).__name__}")
        if params.growth != "per_capita":
            raise ValueError("IndividualFish needs params.growth='per_capita' (the printed reading has no "
                             "individual fish); use params.replace(growth='per_capita')")
        self.params = params
        self.cv0 = day0_cv() if cv0 is None else check_real("cv0", cv0, 0.0, 1.0 / 3.0, hi_open=True)
        # below 1/3 every fish's multiplier stays > 0 (u is truncated at +/- 3)
        self.growth_cv = check_real("growth_cv", growth_cv, 0.0, 1.0 / 3.0, hi_open=True)
        self.size_corr = check_real("size_corr", size_corr, -1.0, 1.0)
        self.g = None

    def reset(self, scenario, rng: np.random.Generator) -> None:
        z = np.clip(rng.standard_normal(scenario.n_fish), -3.0, 3.0)
        self.w = scenario.w0 * (1.0 + self.cv0 * z)
        self.g = None   # growth_cv = 0: no multiplier and no further draw (the plant of before)
        if self.growth_cv > 0.0:
            u = self.size_corr * z
            if self.size_corr != 1.0:
                u = u + math.sqrt(1.0 - self.size_corr**2) * rng.standard_normal(scenario.n_fish)
            self.g = 1.0 + self.growth_cv * np.clip(u, -3.0, 3.0)
        self._rng = rng
        self.carry = 0.0   # fractional deaths carried from day to day (deaths_rule="accumulate")

    @property
    def alive(self) -> int:
        return int(self.w.size)

    @property
    def biomass(self) -> float:
        return float(self.w.sum()) if self.w.size else 0.0

    @property
    def weights(self) -> np.ndarray:
        return self.w

    def _rate(self, w, f, T, DO, UIA):
        # every RK4 stage of every fish: the unchecked kernels (step checks the day's inputs once)
        p = self.params
        if self.g is None:
            r = model._individual_rate(w, f, T, DO, UIA, p, model.NUMPY)
        else:   # Eq. 1 with each fish's intake multiplier (as model._individual_rate, term by term)
            ops, x = model.NUMPY, np.maximum(w, 0.0)
            intake = model._psi(f, model._tau(T, p, ops), model._sigma(DO, p, ops), p) * model._v(UIA, p, ops)
            r = self.g * intake * x**p.m - model._catabolism(T, p, ops) * x**p.n
        if p.mortality_term == "continuous":  # the printed (k1/100) xi, shared out per fish
            r = r - model._mortality(UIA, p, model.NUMPY) / 100.0 * np.maximum(w, 0.0)   # NaN stays NaN
        return r

    def step(self, f, T, DO, UIA) -> int:
        if self.w.size == 0:
            return 0
        with np.errstate(over="ignore", invalid="ignore"):
            w = np.maximum(model.rk4(lambda x: self._rate(x, f, T, DO, UIA), self.w), 0.0)
        model.check_finite("weight", w)
        deaths, self.carry = model.daily_deaths(np.int64(w.size), UIA, self.params, self.carry)
        starved = np.flatnonzero(w <= model.MIN_WEIGHT_G)  # the starvation rule, fish by fish
        deaths = max(int(deaths), starved.size)
        if deaths:
            others = deaths - starved.size
            if others:
                fed = np.flatnonzero(w > 0.0)
                starved = np.concatenate([starved, self._rng.choice(fed, size=others, replace=False)])
            w = np.delete(w, starved)
            if self.g is not None:   # a dead fish takes its appetite with it
                self.g = np.delete(self.g, starved)
        if w.size == 0:
            self.carry = 0.0
        self.w = w
        return deaths

    def __repr__(self) -> str:
        extra = f", growth_cv={self.growth_cv:g}, size_corr={self.size_corr:g}" if self.growth_cv else ""
        return f"IndividualFish({self.params!r}, cv0={self.cv0:.4f}{extra})"


def dampin_cv() -> tuple[np.ndarray, np.ndarray]:
    """(days, CV) of Dampin et al.'s (2012) 4-weekly weighings: sd / mean, days 0 to 336.

    Examples
    --------
    >>> days, cv = dampin_cv()
    >>> int(days[1]), round(float(cv[0]), 3), round(float(cv[1:].min()), 3), round(float(cv[1:].max()), 3)
    (28, 0.135, 0.177, 0.209)
    """
    g = load_growth()
    return g["day"].to_numpy(int), (g["std_weight_g"] / g["mean_weight_g"]).to_numpy(float)


def cohort_cv(params: Params, growth_cv: float, size_corr: float = 1.0, n_fish: int = 1000, days: int = 336,
              seed: int = 0, w0: float | None = None, T: float = 29.7, DO: float = 9.6, UIA: float = 0.1126,
              f: float = 1.0) -> np.ndarray:
    """The CV of the weights of an :class:`IndividualFish` cohort on days 0..``days`` (``days + 1`` values).

    ``n_fish`` fish (default 1000: at the pond's UIA floor(n k1/100) kills none) stocked at
    ``w0`` (default Dampin's first mean, 5.57 g) with the data's day-0 spread, fed ``f``
    every day in constant water (default Dampin's pond, as the calibration reads it: 29.7
    degC, 9.6 mg/L DO, 0.1126 mg/L UIA), drawn from ``default_rng(seed)``. ``params`` is
    read per capita (its ``growth`` is set to ``"per_capita"``).

    Parameters
    ----------
    params : Params
        The model, read per capita.
    growth_cv, size_corr : float
        As :class:`IndividualFish`'s.
    n_fish : int
        Fish in the cohort (>= 2).
    days : int
        Days to run (>= 1).
    seed : int
        Seeds the draws.
    w0 : float, optional
        Stocking mean weight, g; None: Dampin's first mean.
    T, DO, UIA : float
        The constant water.
    f : float
        The constant feeding rate, in [0, 1].

    Examples
    --------
    >>> p = Params.for_cases(h=1.2, k_min=0.13, mortality_term="deaths")
    >>> cv = cohort_cv(p, 0.0, n_fish=200, days=84)
    >>> [round(float(c), 3) for c in cv[[0, 28, 84]]]  # one growth equation: the fish converge
    [0.129, 0.055, 0.022]
    """
    check_instance("params", params, Params, "a fishlib Params")
    n_fish, days = check_int("n_fish", n_fish, 2), check_int("days", days, 1)
    w0 = load_growth()["mean_weight_g"].iloc[0] if w0 is None else check_real("w0", w0, 0.0, lo_open=True)
    for name, v, lo in (("T", T, -math.inf), ("DO", DO, 0.0), ("UIA", UIA, 0.0)):
        check_real(name, v, lo)
    f = check_real("f", f, 0.0, 1.0)
    plant = IndividualFish(params.replace(growth="per_capita"), growth_cv=growth_cv, size_corr=size_corr)
    stock = SimpleNamespace(n_fish=n_fish, w0=w0)   # all reset reads of a scenario
    plant.reset(stock, np.random.default_rng(check_seed("seed", seed)))
    out = np.empty(days + 1)
    for d in range(days + 1):
        w = plant.weights
        out[d] = w.std() / w.mean() if w.size > 1 else np.nan
        if d < days:
            plant.step(f, T, DO, UIA)
    return out


def fit_growth_cv(params: Params, size_corr: float = 1.0, **cohort) -> float:
    """The ``growth_cv`` whose :func:`cohort_cv` is nearest Dampin's measured CVs (weeks 4-48, least squares).

    ``cohort`` goes to :func:`cohort_cv` (n_fish, seed, water, f); the season is Dampin's
    336 days. Bounded scalar search on [0, 1/3).

    Parameters
    ----------
    params : Params
        The model.
    size_corr : float
        As :class:`IndividualFish`'s.
    **cohort
        Keywords of :func:`cohort_cv` (n_fish, seed, water, f).

    Examples
    --------
    >>> p = Params.for_cases(h=1.2, k_min=0.13, mortality_term="deaths")
    >>> round(fit_growth_cv(p, n_fish=200), 2)
    0.04
    """
    from scipy.optimize import minimize_scalar

    days, target = dampin_cv()
    idx = days[1:]

    def loss(c):
        return float(np.sum((cohort_cv(params, c, size_corr, days=int(days[-1]), **cohort)[idx] - target[1:]) ** 2))

    res = minimize_scalar(loss, bounds=(0.0, 1.0 / 3.0 - 1e-6), method="bounded", options={"xatol": 1e-4})
    return float(res.x)


def as_plant(plant, default: Params) -> Plant:
    """A :class:`Plant` from ``None`` (``default`` params), a ``Params`` or a ``Plant``.

    Parameters
    ----------
    plant : None, Params or Plant
        What to integrate.
    default : Params
        The parameters of a None plant.

    Examples
    --------
    >>> as_plant(None, Params()).params == Params()
    True
    >>> type(as_plant(Params.for_cases(), Params())).__name__
    'PopulationPlant'
    """
    check_instance("default", default, Params, "a fishlib Params")
    if plant is None:
        return PopulationPlant(default)
    if isinstance(plant, Params):
        return PopulationPlant(plant)
    if isinstance(plant, Plant):
        return plant
    raise ValueError(f"plant must be None, a Params or a fishlib.plants.Plant, got {type(plant).__name__}")


def mean_weight(plant: Plant) -> float:
    """Mean weight of the fish alive (0 when none is).

    Parameters
    ----------
    plant : Plant
        A plant after ``reset``.

    Examples
    --------
    >>> from fishlib.scenarios import case
    >>> plant = PopulationPlant(Params.for_cases())
    >>> plant.reset(case(1))
    >>> mean_weight(plant)
    6.24
    """
    check_instance("plant", plant, Plant, "a fishlib.plants.Plant")
    return plant.biomass / plant.alive if plant.alive > 0 else 0.0


__all__ = ["BOX_NAMES", "box_plants", "gaussian_plants", "day0_cv", "Plant", "PopulationPlant", "IndividualFish",
           "dampin_cv", "cohort_cv", "fit_growth_cv", "as_plant", "mean_weight"]
