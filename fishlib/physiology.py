"""Food in grams of feed, the starvation rule, and the physiology checks against the literature.

Units: grams of feed and of wet fish, days, degC. The feed-to-tissue conversion:

* ``FISH_ENERGY_KCAL_G`` = 1.070 kcal per g wet weight: juvenile Nile tilapia, E = 4.478 kJ/g
  at the start of the starvation series of "Effects of starvation on body chemical composition
  and energy density in juvenile Nile tilapia" (oalib 2775350, abstract), / 4.184 kJ/kcal.
* ``FEED_ENERGY_KCAL_G`` = 4.0 kcal per g of feed as fed: a stated assumption (gross energy of
  a tilapia grow-out pellet, the low end of the usual 4-5 kcal/g; not sourced here). Only
  their ratio enters.
* ``CONVERSION`` = b (1 - a) FEED / FISH = 0.62 x 0.47 x 3.737 = 1.089 g tissue per g feed:
  Yang's energy fraction of intake that goes to growth, turned from energy into wet weight.

:class:`Feed` says how a :class:`fishlib.Params` set's intake is read in grams of feed: the
satiation intake of a fish of w g is ``Params.h / (level * conversion / (b (1 - a))) tau sigma v
w**m`` g feed a day, so the paper's own reading (intake counted in the model's grams, as the
issue measured it) is ``Feed.paper()`` and the joint fit's is ``joint_fit.joint_feed()``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .checks import check_int, check_real, check_seed
from .data import FEED_ENERGY_KCAL_G, FISH_ENERGY_KCAL_G
from .params import Params

_B1A = Params().b * (1.0 - Params().a)
CONVERSION = _B1A * FEED_ENERGY_KCAL_G / FISH_ENERGY_KCAL_G


def _reals(name, value, lo, hi=np.inf, lo_open=False, what=""):
    """``value`` (a number or an array of numbers; no bool, no string) as a float array in the interval."""
    arr = None if isinstance(value, (str, bytes)) else np.asarray(value)
    ok = arr is not None and arr.dtype.kind in "iuf" and arr.size > 0
    if ok:
        arr = arr.astype(float)
        ok = bool(np.isfinite(arr).all() and ((arr > lo) if lo_open else (arr >= lo)).all() and (arr <= hi).all())
    if not ok:
        interval = f"{'(' if lo_open else '['}{lo:g}, {hi:g}]"
        raise ValueError(f"{name} must be a finite number{what} in {interval} (or an array of them), got {value!r}")
    return arr


def _check_feed(params, feed):
    """A Params set needs its Feed; a fish reading its own intake in feed takes none."""
    if isinstance(params, Params):
        if not isinstance(feed, Feed):
            raise TypeError(f"feed must be a fishlib.physiology.Feed for a Params set, got {type(feed).__name__}")
    elif feed is not None:
        raise ValueError("feed must be None for a fish that reads its own intake in feed (it has satiation_intake)")


def _kernel(fish):
    """The fish's rate without the argument checks of its public ``rate`` (for RK4 stages)."""
    return getattr(fish, "_rate_unchecked", fish.rate)


@dataclass(frozen=True)
class Feed:
    """How a parameter set's intake term reads in grams of feed: ``conversion`` and ``level``.

    ``conversion`` is grams of tissue (before catabolism) per gram of feed at level 1;
    ``level`` the dataset's (site's) growth level. Satiation intake (g feed / day) =
    ``h * b (1 - a) / (level * conversion) * tau sigma v * w**m``.

    Parameters
    ----------
    conversion : float
        Grams of tissue (before catabolism) per gram of feed at level 1 (> 0).
    level : float
        The dataset's growth level (> 0).

    Examples
    --------
    >>> Feed.paper().conversion == Params().b * (1 - Params().a)  # intake h w**m in the model's grams
    True
    >>> round(Feed(CONVERSION, 1.0).conversion, 4)
    1.089
    """

    conversion: float
    level: float = 1.0

    def __post_init__(self):
        check_real("Feed.conversion", self.conversion, 0.0, lo_open=True)
        check_real("Feed.level", self.level, 0.0, lo_open=True)

    @classmethod
    def of(cls, params: Params) -> "Feed":
        """The feed accounting a parameter set carries: ``Feed(params.feed_conversion, 1)``.

        The paper's parameters read the intake h f w**m as the feed (:meth:`paper`); the
        calibrated preset carries its fit's conversion (:func:`fishlib.joint_fit.joint_feed`).

        Parameters
        ----------
        params : Params
            The fish's parameters.

        Examples
        --------
        >>> Feed.of(Params()).h_feed(Params()) == Feed.paper().h_feed(Params())
        True
        """
        if not isinstance(params, Params):
            raise TypeError(f"params must be a fishlib.Params, got {type(params).__name__}")
        return cls(params.feed_conversion, 1.0)

    @classmethod
    def paper(cls) -> "Feed":
        """The paper's reading: h f w**m is the intake, in the model's grams (conversion b (1 - a))."""
        return cls(_B1A, 1.0)

    def h_feed(self, params: Params) -> float:
        """The satiation-intake coefficient, g feed^(1-m) a day.

        Parameters
        ----------
        params : Params
            The fish's parameters.
        """
        if not isinstance(params, Params):
            raise TypeError(f"params must be a fishlib.Params, got {type(params).__name__}")
        return params.h * params.rho * params.b * (1.0 - params.a) / (self.level * self.conversion)


def satiation_intake(w, T, params: Params, feed: Feed, DO=None, UIA=None):
    """Satiation intake in g feed a day of a fish of ``w`` g in water at ``T`` degC (numpy).

    ``h_feed tau(T) sigma(DO) v(UIA) w**m`` with ``h_feed`` = :meth:`Feed.h_feed`; DO and UIA
    default to unlimiting water.

    Parameters
    ----------
    w : float or array
        Weight of a fish, g (>= 0).
    T : float or array
        Water temperature, degC.
    params : Params
        The fish's parameters.
    feed : Feed
        How the intake reads in grams of feed.
    DO, UIA : float or array, optional
        Dissolved oxygen and unionized ammonia, mg/L; None: unlimiting water.

    Examples
    --------
    >>> round(float(satiation_intake(50.0, 29.7, Params.single_fit(), Feed.paper())), 2)  # the paper's reading
    16.53
    """
    from . import model

    w = _reals("w", w, 0.0, lo_open=True, what=" of g")
    if not isinstance(params, Params):
        raise TypeError(f"params must be a fishlib.Params, got {type(params).__name__}")
    _check_feed(params, feed)
    water = 1.0
    if DO is not None:
        water = water * model.sigma(DO, params)
    if UIA is not None:
        water = water * model.v(UIA, params)
    return feed.h_feed(params) * model.tau(T, params) * water * w**params.m


def food_fed(f, w, T, params: Params, feed: Feed, DO=None, UIA=None):
    """Food fed in g feed a day: ``f`` (fraction of satiation, in [0, 1]) x :func:`satiation_intake`.

    Parameters
    ----------
    f : float or array
        Feeding, fraction of satiation, in [0, 1].
    w : float or array
        Weight of a fish, g (>= 0).
    T : float or array
        Water temperature, degC.
    params : Params
        The fish's parameters.
    feed : Feed
        How the intake reads in grams of feed.
    DO, UIA : float or array, optional
        Dissolved oxygen and unionized ammonia, mg/L; None: unlimiting water.

    Examples
    --------
    >>> round(float(food_fed(0.5, 50.0, 29.7, Params.single_fit(), Feed.paper())), 2)
    8.27
    """
    f = _reals("f", f, 0.0, 1.0, what=" (a fraction of satiation)")
    return f * satiation_intake(w, T, params, feed, DO, UIA)


def daily_feed(f, weight, alive, T, DO, UIA, params: Params, feed: Feed | None = None) -> np.ndarray:
    """Grams of feed the whole stock eats each day: f x its satiation intake, from the daily rows.

    ``n_alive`` x :func:`satiation_intake` of the mean weight under the per-capita reading, the
    printed xi**m on the biomass under ``growth="printed"`` (the model's own anabolism, so a
    stock's feed matches the growth it drives). ``feed`` default :meth:`Feed.of` ``params``. The
    arguments are one value per day (``alive`` whole fish, >= 0; the water finite); a day with
    no fish eats nothing.

    Parameters
    ----------
    f : array_like
        The day's feeding rate, fraction of satiation, one per day.
    weight : array_like
        Mean weight each morning, g.
    alive : array_like
        Fish alive each morning (whole, >= 0).
    T, DO, UIA : array_like
        The day's water (degC, mg/L, mg/L).
    params : Params
        The fish's parameters.
    feed : Feed, optional
        How the intake reads in feed; None: :meth:`Feed.of` ``params``.

    Examples
    --------
    >>> p = Params.calibrated()
    >>> day = daily_feed([1.0, 1.0], [50.0, 50.0], [2, 0], [29.7, 29.7], [9.6, 9.6], [0.0, 0.0], p)
    >>> bool(np.isclose(day[0], 2 * satiation_intake(50.0, 29.7, p, Feed.of(p), DO=9.6, UIA=0.0))), float(day[1])
    (True, 0.0)
    """
    from . import model

    if not isinstance(params, Params):
        raise TypeError(f"params must be a fishlib.Params, got {type(params).__name__}")
    feed = Feed.of(params) if feed is None else feed
    if not isinstance(feed, Feed):
        raise TypeError(f"feed must be None or a fishlib.physiology.Feed, got {type(feed).__name__}")
    f = _reals("f", f, 0.0, 1.0, what=" (a fraction of satiation)")
    weight = _reals("weight", weight, 0.0, what=" of g")
    alive = _reals("alive", alive, 0.0, what=" (fish)")
    water = {k: _reals(k, v, -np.inf) for k, v in (("T", T), ("DO", DO), ("UIA", UIA))}
    arrays = (f, weight, alive, *water.values())
    if len({a.shape for a in arrays}) != 1 or f.ndim != 1:
        raise ValueError(f"f, weight, alive, T, DO and UIA must be 1-D with one value per day, got shapes "
                         f"{[a.shape for a in arrays]}")
    if (alive != np.floor(alive)).any():
        raise ValueError("alive must be whole numbers of fish")
    factor = model.tau(water["T"], params) * model.sigma(water["DO"], params) * model.v(water["UIA"], params)
    mass = (alive * weight) ** params.m if params.growth == "printed" else alive * weight ** params.m
    return f * feed.h_feed(params) * factor * mass


def season_feed(f, weight, alive, T, DO, UIA, params: Params) -> tuple[float, float]:
    """Grams of feed a season fed: (per average fish, the whole stock), from the daily rows.

    :func:`daily_feed` summed; the per-fish figure sums each day's stock feed over the fish
    alive that morning, like the paper's R f w food.

    Parameters
    ----------
    f : array_like
        The day's feeding rate, fraction of satiation, one per day.
    weight : array_like
        Mean weight each morning, g.
    alive : array_like
        Fish alive each morning (whole, >= 0).
    T, DO, UIA : array_like
        The day's water (degC, mg/L, mg/L).
    params : Params
        The fish's parameters.

    Examples
    --------
    One fish of 50 g at full ration for a day eats its satiation intake:

    >>> p = Params.calibrated()
    >>> one = season_feed([1.0], [50.0], [1], [29.7], [9.6], [0.0], p)[0]
    >>> bool(np.isclose(one, satiation_intake(50.0, 29.7, p, Feed.of(p), DO=9.6, UIA=0.0)))
    True
    """
    stock = daily_feed(f, weight, alive, T, DO, UIA, params)
    alive = np.asarray(alive, float)
    per_fish = np.divide(stock, alive, out=np.zeros_like(stock), where=alive > 0)
    return float(per_fish.sum()), float(stock.sum())


def fcr(feed_g, gain_g) -> float:
    """Feed conversion ratio, g feed per g wet-weight gain (inf if the fish did not gain).

    Parameters
    ----------
    feed_g : float
        Feed eaten, g.
    gain_g : float
        Wet-weight gain, g.

    Examples
    --------
    >>> fcr(150.0, 100.0)
    1.5
    """
    feed_g = check_real("feed_g", feed_g, 0.0)
    gain_g = check_real("gain_g", gain_g)
    return feed_g / gain_g if gain_g > 0 else float("inf")


def starvation_death(weight, peak, fraction):
    """True where a fish has lost at least ``fraction`` of its peak weight (the starvation rule).

    ``fraction`` in (0, 1) must be given: no lethal weight-loss fraction for tilapia could be
    sourced (see data/README.md); the largest sourced loss a fish survived is
    :data:`SURVIVED_LOSS` (fingerling rainbow trout, 32.5 % in 13 weeks), a lower bound.

    Parameters
    ----------
    weight : float or array
        Weight now, g.
    peak : float or array
        Peak weight so far, g.
    fraction : float
        The lethal fraction of the peak lost, in (0, 1) (assumed: none sourced).

    Examples
    --------
    >>> starvation_death([70.0, 40.0], [100.0, 100.0], 0.5).tolist()
    [False, True]
    """
    fraction = check_real("fraction", fraction, 0.0, 1.0, lo_open=True, hi_open=True)
    weight = _reals("weight", weight, 0.0, what=" of g")
    peak = _reals("peak", peak, 0.0, lo_open=True, what=" of g")
    if peak.ndim and peak.shape != weight.shape:
        raise ValueError(f"peak must be one number or one per weight (shape {weight.shape}), got shape {peak.shape}")
    if np.any(weight > peak * (1 + 1e-12)):
        raise ValueError("weight must not exceed the peak weight")
    return weight <= (1.0 - fraction) * peak


#: The largest weight loss (fraction of the starting weight) a fish is sourced to have survived:
#: fingerling rainbow trout starved 13 weeks at 12 degC (J. Fish Biol. 1981, doi:10.1111/j.1095-8649.1981.tb02814.x).
SURVIVED_LOSS = 0.325


# --- literature facts (data/tilapia_physiology_facts.csv) --------------------------------------
FACTS_FILE = "tilapia_physiology_facts.csv"
FACT_COLUMNS = ("fact", "weight_g", "temperature_c", "value", "low", "high", "unit", "source", "how_read")
#: Every fact the file may hold, with its one allowed unit; each must appear at least once.
FACT_UNITS = {"feeding_ration": "%BW/day", "fcr_farm": "g feed/g gain", "thermal_optimum": "degC",
              "fast_survived": "days", "fast_loss": "%", "maintenance_ration_max": "%BW/day",
              "fish_energy": "kJ/g wet weight", "feed_intake_temperature": "%BW/day"}


def load_facts(path=None):
    """The literature facts, every row checked (ValueError naming the file and line otherwise).

    Each row names a known fact (:data:`FACT_UNITS`) in its unit, a finite value (low <= value
    <= high where a range is given), a source and how it was read; no (fact, weight,
    temperature, value, source) is repeated and every known fact is present.

    Parameters
    ----------
    path : str or Path, optional
        The facts file; None: the committed one.

    Examples
    --------
    >>> f = load_facts()
    >>> sorted(f["fact"].unique())[:3]
    ['fast_loss', 'fast_survived', 'fcr_farm']
    """
    import pandas as pd

    from .data import DATA_DIR

    path = DATA_DIR / FACTS_FILE if path is None else path
    try:
        df = pd.read_csv(path)
    except FileNotFoundError:
        raise
    except Exception as exc:
        raise ValueError(f"data file {path} is not a readable CSV: {exc}") from exc
    missing = [c for c in FACT_COLUMNS if c not in df.columns]
    if missing:
        raise ValueError(f"data file {path} lacks the columns {missing}; it has {list(df.columns)}")
    for i, row in df.iterrows():
        line = i + 2
        if row["fact"] not in FACT_UNITS:
            raise ValueError(f"data file {path}, line {line}: unknown fact {row['fact']!r}; known: {sorted(FACT_UNITS)}")
        if row["unit"] != FACT_UNITS[row["fact"]]:
            raise ValueError(f"data file {path}, line {line}: {row['fact']} must be in {FACT_UNITS[row['fact']]!r}, "
                             f"got unit {row['unit']!r}")
        vals = {c: pd.to_numeric(pd.Series([row[c]]), errors="coerce").iloc[0] for c in ("value", "low", "high")}
        if not np.isfinite(vals["value"]):
            raise ValueError(f"data file {path}, line {line}: value must be a number, got {row['value']!r}")
        for c in ("low", "high"):
            if pd.notna(row[c]) and not np.isfinite(vals[c]):
                raise ValueError(f"data file {path}, line {line}: {c} must be a number or empty, got {row[c]!r}")
        lo = vals["low"] if np.isfinite(vals["low"]) else vals["value"]
        hi = vals["high"] if np.isfinite(vals["high"]) else vals["value"]
        if not lo <= vals["value"] <= hi:
            raise ValueError(f"data file {path}, line {line}: needs low <= value <= high, got {lo}, {vals['value']}, {hi}")
        for c in ("source", "how_read"):
            if not isinstance(row[c], str) or not row[c].strip():
                raise ValueError(f"data file {path}, line {line}: {c} must be given")
    key = df[["fact", "weight_g", "temperature_c", "value", "source"]].astype(str)
    dup = key.duplicated()
    if dup.any():
        raise ValueError(f"data file {path}, line {int(np.flatnonzero(dup.to_numpy())[0]) + 2}: repeats an earlier "
                         f"fact (same fact, weight, temperature, value and source)")
    absent = sorted(set(FACT_UNITS) - set(df["fact"]))
    if absent:
        raise ValueError(f"data file {path} lacks the facts {absent}")
    return df


# --- the checks ------------------------------------------------------------------------------
POND_T, POND_DO, POND_UIA = 29.7, 9.6, 0.1126


class ParamsFish:
    """A fish of the paper's Eq. 1 (:func:`fishlib.model.individual_rate`) with its intake read in feed.

    The checks below take a :class:`fishlib.Params` (then a :class:`Feed` too) or any object with
    this class's three members: ``rate(w, f, T, DO, UIA)`` (g/day), ``satiation_intake(w, T, DO,
    UIA)`` (g feed/day) and ``dampin_T`` (None: the pond's constant 29.7 degC; else the 336 daily
    temperatures the fish was fitted to Dampin under), such as :class:`fishlib.joint_fit.JointFish`.

    Parameters
    ----------
    params : Params
        The fish's parameters.
    feed : Feed
        How the intake reads in grams of feed.

    Examples
    --------
    >>> fish = ParamsFish(Params.single_fit(), Feed.paper())
    >>> round(float(fish.rate(50.0, 1.0, 29.7, 9.6, 0.1126)), 4)
    1.3188
    """

    dampin_T = None

    def __init__(self, params: Params, feed: Feed):
        if not isinstance(params, Params):
            raise TypeError(f"params must be a fishlib.Params, got {type(params).__name__}")
        if not isinstance(feed, Feed):
            raise TypeError(f"feed must be a fishlib.physiology.Feed, got {type(feed).__name__}")
        self.params, self.feed = params, feed

    def rate(self, w, f, T, DO, UIA):
        """dw/dt (g/day) of a fish of ``w`` g (>= 0) fed ``f`` x satiation (:func:`fishlib.model.individual_rate`).

        Parameters
        ----------
        w : float or array
            Weight of a fish, g (>= 0).
        f : float or array
            Feeding, fraction of satiation, in [0, 1].
        T : float or array
            Water temperature, degC.
        DO, UIA : float or array
            Dissolved oxygen and unionized ammonia, mg/L.
        """
        _reals("w", w, 0.0, what=" of g")
        _reals("f", f, 0.0, 1.0, what=" (a fraction of satiation)")
        return self._rate_unchecked(w, f, T, DO, UIA)

    def _rate_unchecked(self, w, f, T, DO, UIA):
        from . import model

        return model.individual_rate(w, f, T, DO, UIA, self.params)

    def satiation_intake(self, w, T, DO=None, UIA=None):
        """Satiation intake in g feed a day (:func:`satiation_intake`).

        Parameters
        ----------
        w : float or array
            Weight of a fish, g (>= 0).
        T : float or array
            Water temperature, degC.
        DO, UIA : float or array, optional
            Dissolved oxygen and unionized ammonia, mg/L; None: unlimiting water.
        """
        return satiation_intake(w, T, self.params, self.feed, DO, UIA)


def _fish(params, feed=None):
    """The fish the checks run: ``params`` itself if it is one, else ParamsFish(params, feed)."""
    if isinstance(params, Params):
        if feed is None:
            return ParamsFish(params, Feed.paper())  # only the rate is used by the callers that pass no feed
        return ParamsFish(params, feed)
    if all(callable(getattr(params, a, None)) for a in ("rate", "satiation_intake")) and hasattr(params, "dampin_T"):
        return params
    raise TypeError(f"params must be a fishlib.Params or a fish with rate, satiation_intake and dampin_T "
                    f"(physiology.ParamsFish), got {type(params).__name__}")


def _grow(w0, days, f, T, params, DO=POND_DO, UIA=POND_UIA):
    """One fish (or an array of fish) over ``days`` days of constant water; f a number or callable(w)."""
    from . import model

    rate = _kernel(_fish(params))
    w = np.asarray(w0, float).copy()
    for _ in range(days):
        ff = f(w) if callable(f) else f
        w = np.maximum(model.rk4(lambda x: rate(x, ff, T, DO, UIA), w, 1.0), 0.0)
    return w


def fast_loss(params: Params, w0: float = 400.0, days: int = 28, T: float = POND_T) -> float:
    """Fraction of its weight a fish of ``w0`` g loses fasted ``days`` days at ``T`` degC.

    Parameters
    ----------
    params : Params
        The fish's parameters.
    w0 : float
        Starting weight, g (> 0).
    days : int
        Days (>= 1).
    T : float
        Water temperature, degC.

    Examples
    --------
    >>> round(fast_loss(Params.single_fit()), 3)  # today's preset: -76 % in four weeks
    0.76
    """
    w0, days, T = check_real("w0", w0, 0.0, lo_open=True), check_int("days", days, 1), check_real("T", T)
    _fish(params)
    return float(1.0 - _grow(w0, days, 0.0, T, params) / w0)


def maintenance_ration(w: float, T: float, params: Params, feed: Feed) -> float:
    """The ration (fraction of body weight a day, in feed) at which a fish of ``w`` g neither grows nor shrinks.

    Parameters
    ----------
    w : float
        Weight of the fish, g (> 0).
    T : float
        Water temperature, degC.
    params : Params
        The fish's parameters.
    feed : Feed
        How the intake reads in grams of feed.

    Examples
    --------
    >>> round(100 * maintenance_ration(40.0, 28.0, Params.single_fit(), Feed.paper()), 1)  # % BW a day
    23.2
    """
    from . import model

    w, T = check_real("w", w, 0.0, lo_open=True), check_real("T", T)
    fish = _fish(params)
    _check_feed(params, feed)
    if not isinstance(params, Params):  # another structure: the f in [0, 1] with rate 0, by bisection
        rate = _kernel(fish)
        lo, hi = 0.0, 1.0
        if rate(w, 1.0, T, None, None) <= 0.0:
            return float("inf")  # even satiation does not maintain it
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if rate(w, mid, T, None, None) < 0.0 else (lo, mid)
        return float(0.5 * (lo + hi) * fish.satiation_intake(w, T) / w)
    f0 = model.catabolism(T, params) * w**params.n / (model.anabolism(1.0, T, 20.0, params) * w**params.m)
    return float(f0 * satiation_intake(w, T, params, feed) / w)


def gain_ratio(T: float, params: Params, w0: float = 50.0, days: int = 28, T_ref: float = 30.0) -> float:
    """Gain at ``T`` over the gain at ``T_ref`` (same fish, same days, fed to satiation).

    Parameters
    ----------
    T : float
        Water temperature, degC.
    params : Params
        The fish's parameters.
    w0 : float
        Starting weight, g (> 0).
    days : int
        Days (>= 1).
    T_ref : float
        The reference temperature, degC.

    Examples
    --------
    >>> round(gain_ratio(26.0, Params.single_fit()), 3)  # today's preset loses weight at 26 degC
    -0.568
    """
    T, T_ref = check_real("T", T), check_real("T_ref", T_ref)
    w0, days = check_real("w0", w0, 0.0, lo_open=True), check_int("days", days, 1)
    _fish(params)
    g = _grow(w0, days, 1.0, T, params) - w0
    g_ref = _grow(w0, days, 1.0, T_ref, params) - w0
    return float(g / g_ref)


def growth_optimum(params: Params, w0: float = 50.0, days: int = 28) -> float:
    """Temperature (degC, to 0.1) at which a fish fed to satiation gains most over ``days`` days.

    Parameters
    ----------
    params : Params
        The fish's parameters.
    w0 : float
        Starting weight, g (> 0).
    days : int
        Days (>= 1).

    Examples
    --------
    >>> growth_optimum(Params.single_fit())
    28.9
    """
    w0, days = check_real("w0", w0, 0.0, lo_open=True), check_int("days", days, 1)
    _fish(params)
    grid = np.round(np.arange(20.0, 38.01, 0.1), 1)
    gains = np.array([_grow(w0, days, 1.0, T, params) for T in grid])
    return float(grid[int(np.argmax(gains))])


def table_ration(w):
    """The farm feeding-table ration (fraction of body weight a day), log-log between the tabled sizes.

    The geometric means of data/tilapia_physiology_facts.csv's feeding rations at 5, 50 and
    400 g; held constant outside that range.

    Parameters
    ----------
    w : float or array
        Weight of a fish, g (> 0).

    Examples
    --------
    >>> round(float(table_ration(50.0)), 4)
    0.0498
    """
    w = _reals("w", w, 0.0, lo_open=True, what=" of g")
    ws, rs = np.log([5.0, 50.0, 400.0]), np.log(_table_points())
    return np.exp(np.interp(np.log(w), ws, rs))


def _table_points():
    return np.array([TABLE_RATION[5.0], TABLE_RATION[50.0], TABLE_RATION[400.0]])


#: Feeding-table rations at 5, 50 and 400 g (fraction of BW a day): geometric means of the sourced rows
#: (5 g: Skretting 7-8 % for 2.5-10 g, Guabi 10 % at 5-7 g; 50 g: Guabi 5.0 % and 4.96 %; 400 g: Guabi 3.0 %,
#: a feed-mill guide's 1-2 % above 300 g).
TABLE_RATION = {5.0: float(np.sqrt(0.075 * 0.10)), 50.0: float(np.sqrt(0.0500 * 0.0496)),
                400.0: float(np.sqrt(0.0301 * 0.015))}


#: Voluntary feed intake of 38 g Nile tilapia at 22 and 30 degC (% BW a day), from
#: data/tilapia_physiology_facts.csv (``feed_intake_temperature``, a choice-feeding trial, abstract).
INTAKE_BY_TEMPERATURE = {22.0: 1.26, 30.0: 1.93}


def temperature_ration_factor(T):
    """The share of the feeding table a farmer feeds at ``T`` degC: less feed in cold water.

    Linear in T through the two sourced points: 1 at 30 degC and 1.26 / 1.93 = 0.653 at
    22 degC (:data:`INTAKE_BY_TEMPERATURE`: 38 g Nile tilapia ate 1.26 % of body weight a
    day at 22 degC against 1.93 % at 30 degC). Assumed, not sourced: 1 above 30 degC (the
    tables are written for warm water) and the same line below 22 degC, down to 0 at
    about 7 degC (tilapia stop feeding in cold water; where exactly is not sourced here).

    Parameters
    ----------
    T : float or array
        Water temperature, degC.

    Examples
    --------
    >>> temperature_ration_factor([34.0, 30.0, 26.0, 22.0, 5.0]).round(4).tolist()
    [1.0, 1.0, 0.8264, 0.6528, 0.0]
    """
    T = _reals("T", T, -np.inf, what=" of degC")
    (t_lo, i_lo), (t_hi, i_hi) = sorted(INTAKE_BY_TEMPERATURE.items())
    slope = (1.0 - i_lo / i_hi) / (t_hi - t_lo)
    return np.clip(1.0 - slope * (t_hi - T), 0.0, 1.0)


def farm_fcr(params: Params, feed: Feed, w0: float = 5.0, days: int = 168, T: float = POND_T) -> dict:
    """FCR of one fish fed the feeding table (capped at satiation) for ``days`` days at ``T`` degC.

    Parameters
    ----------
    params : Params
        The fish's parameters.
    feed : Feed
        How the intake reads in grams of feed.
    w0 : float
        Starting weight, g (> 0).
    days : int
        Days (>= 1).
    T : float
        Water temperature, degC.

    Examples
    --------
    >>> out = farm_fcr(Params.single_fit(), Feed.paper(), days=28)
    >>> sorted(out)
    ['fcr', 'feed_g', 'final_g', 'gain_g']
    """
    from . import model

    fish = _fish(params, feed)
    _check_feed(params, feed)
    w0, days, T = check_real("w0", w0, 0.0, lo_open=True), check_int("days", days, 1), check_real("T", T)
    rate = _kernel(fish)
    w, eaten = float(w0), 0.0
    for _ in range(days):
        if w <= 0.0:  # starved to nothing on the table's ration
            break
        sat = float(fish.satiation_intake(w, T, POND_DO, POND_UIA))
        f = min(1.0, float(table_ration(w)) * w / sat)
        eaten += f * sat  # fed at the day's start weight, as a farmer weighs the ration
        w = max(float(model.rk4(lambda x: rate(x, f, T, POND_DO, POND_UIA), w, 1.0)), 0.0)
    return {"feed_g": eaten, "gain_g": w - w0, "final_g": w, "fcr": fcr(eaten, w - w0)}


def variable_water_finals(params: Params, seeds: int = 200, seed: int = 0, w0: float = 5.57, days: int = 336):
    """Final weights of one fish fed to satiation in ``seeds`` seasons of the pond's AR(1) water.

    The water is :meth:`fishlib.water.WaterModel.pond` (T 29.7 +- 2.06 degC, DO and UIA
    lognormal, lag-1 correlation 0.9), drawn with ``numpy.random.default_rng(seed)``.

    Parameters
    ----------
    params : Params
        The fish's parameters.
    seeds : int
        Seasons drawn (>= 1).
    seed : int
        Seeds the draws.
    w0 : float
        Starting weight, g (> 0).
    days : int
        Days (>= 1).

    Examples
    --------
    >>> finals = variable_water_finals(Params.single_fit(), seeds=3, days=28)
    >>> finals.shape
    (3,)
    """
    from . import model
    from .water import WaterModel, ar1

    rate = _kernel(_fish(params))
    seeds, seed = check_int("seeds", seeds, 1), check_seed("seed", seed)
    w0, days = check_real("w0", w0, 0.0, lo_open=True), check_int("days", days, 1)
    rng = np.random.default_rng(seed)
    wm = WaterModel.pond()
    zs = np.array([[ar1(days, wm.phi, rng) for _ in range(3)] for _ in range(seeds)])  # seeds x 3 x days
    T = wm.T_mean + wm.T_sd * zs[:, 0]
    out = {}
    for k, (mean, cv, z) in {"DO": (wm.DO_mean, wm.DO_cv, zs[:, 1]), "UIA": (wm.UIA_mean, wm.UIA_cv, zs[:, 2])}.items():
        s = np.sqrt(np.log1p(cv * cv))
        out[k] = mean * np.exp(s * z - 0.5 * s * s)
    w = np.full(seeds, float(w0))
    for d in range(days):
        w = np.maximum(model.rk4(lambda x: rate(x, 1.0, T[:, d], out["DO"][:, d], out["UIA"][:, d]), w, 1.0), 0.0)
    return w


def dampin_rmse(params: Params) -> float:
    """Relative RMSE (%) of one fish fed to satiation in the pond's mean water against Dampin's 12 means.

    Parameters
    ----------
    params : Params
        The fish's parameters.

    Examples
    --------
    >>> round(dampin_rmse(Params.single_fit()), 2)  # today's preset, fitted to them
    5.71
    """
    from .estimation import growth_data

    d = growth_data()
    Ts = _fish(params).dampin_T
    Ts = np.full(int(d.days[-1]), POND_T) if Ts is None else np.asarray(Ts, float)
    traj = [d.w0]
    w = d.w0
    for day in range(int(d.days[-1])):
        w = float(_grow(w, 1, 1.0, float(Ts[day]), params))
        traj.append(w)
    pred = np.asarray(traj)[d.days[1:]]
    return float(100 * np.sqrt(np.mean(((pred - d.mean[1:]) / d.mean[1:]) ** 2)))


def physiology_checks(params, feed: Feed | None = None, seeds: int = 200):
    """The physiology checks of a parameter set beside their literature values (issue 18's floors).

    Columns: ``check``, ``model``, ``literature`` (value or range, as text), ``floor`` (the
    pass rule), ``source``, ``pass`` (True/False; None where nothing could be sourced).

    Parameters
    ----------
    params : Params or fish
        A parameter set, or an object with ``rate``, ``satiation_intake`` and ``dampin_T`` (see
        :class:`ParamsFish`).
    feed : Feed, optional
        How a Params' intake reads in feed; None: :meth:`Feed.of` ``params``.
    seeds : int
        Seasons of variable water drawn (>= 1).

    Examples
    --------
    The single-dataset fit passes 2 of the 11 checks that have a literature value:

    >>> from fishlib import Params
    >>> t = physiology_checks(Params.single_fit(), Feed.paper(), seeds=3)
    >>> int(t["pass"].eq(True).sum()), int(t["pass"].notna().sum())
    (2, 11)
    """
    import pandas as pd

    from .estimation import growth_data

    rows = []

    def add(check, value, lit, floor, source, ok):
        rows.append({"check": check, "model": value, "literature": lit, "floor": floor, "source": source,
                     "pass": None if ok is None else bool(ok)})

    fish = _fish(params, feed)
    _check_feed(params, feed)
    seeds = check_int("seeds", seeds, 1)
    tables = "farm feeding tables (Guabi chart; Skretting; feed-mill guide), data/tilapia_physiology_facts.csv"
    for w in (5.0, 50.0, 400.0):
        model_pct = 100 * float(fish.satiation_intake(w, POND_T)) / w
        lit = 100 * TABLE_RATION[w]
        add(f"satiation intake {w:g} g, 29.7 degC (% BW/day)", model_pct, f"{lit:.2f}", "within x2", tables,
            0.5 <= model_pct / lit <= 2.0)
    for T in (22.0, 26.0, 30.0):
        add(f"satiation intake 50 g, {T:g} degC (% BW/day)", 100 * float(fish.satiation_intake(50.0, T)) / 50,
            "not sourced", "-", "no temperature-resolved satiation data found", None)
    loss = fast_loss(params)
    add("weight lost, 400 g fasted 28 days at 29.7 degC (%)", 100 * loss,
        "a few % a week; trout 14.5 % in 3 weeks at 12 degC", "<= 20", "issue 18; J. Fish Biol. 1981 (trout)",
        loss <= 0.20)
    mr = 100 * maintenance_ration(50.0, 25.0, params, feed)
    add("maintenance ration, 50 g at 25 degC (% BW/day)", mr, "< 1 (1 % BW/day doubled 33 g broodfish in 112 days)",
        "< 1", "Bhujel et al. 2007 (data/tilapia_growth_trials.csv)", mr < 1.0)
    r22, r26 = gain_ratio(22.0, params), gain_ratio(26.0, params)
    add("gain at 22 degC / gain at 30 degC (50 g, 28 days)", r22, "0.55 (SGR ratio, 1.4 g fish, 60 days)",
        "0.2-0.8", "Acta Sci. strains trial (data/tilapia_growth_trials.csv); issue 18", 0.2 <= r22 <= 0.8)
    add("gain at 26 degC / gain at 30 degC (50 g, 28 days)", r26, "between the 22 degC ratio and 1", f"({r22:.2f}, 1)",
        "Workagegn 2012 24 degC SGR ratio 0.78", max(r22, 0.0) < r26 < 1.0)
    topt = growth_optimum(params)
    add("thermal optimum for growth (degC)", topt, "27-32", "27-32", "Mengistu et al. 2020; Al-Asgah & Ali 1997",
        27.0 <= topt <= 32.0)
    farm = farm_fcr(params, feed)
    add("FCR, feeding-table ration 5 g for 168 days at 29.7 degC", farm["fcr"], "1.1-1.2 (ponds); 2.43 (tanks, 32 degC)",
        "1.2-2.5", "Duodu et al. 2020; Workagegn 2012; issue 18", 1.2 <= farm["fcr"] <= 2.5)
    rm = dampin_rmse(params)
    add("Dampin fit, relative RMSE (%)", rm, "-", "<= 10", "Dampin et al. 2012", rm <= 10.0)
    d = growth_data()
    lo, hi = d.mean[-1] - d.sd[-1], d.mean[-1] + d.sd[-1]
    finals = variable_water_finals(params, seeds=seeds)
    med = float(np.median(finals))
    add(f"one fish in the pond's variable water, median day 336 of {seeds} (g)", med,
        f"{lo:.1f}-{hi:.1f} (measured mean ± SD)",  # the literature column holds no model output
        "in the Dampin day-336 SD band", "Dampin et al. 2012 (SD 2.06 degC, fishlib.water)", lo <= med <= hi)
    return pd.DataFrame(rows)
