"""Water that is not known in advance: an AR(1) process around the pond's measured means.

Dampin et al. (2012) report only a mean and a standard deviation per quantity for the whole
culture (``data/tilapia_pond_conditions_dampin2012.csv``), no time series, so the day-to-day
autocorrelation is our choice: ``phi = 0.9`` per day by default, a correlation time
``-1/ln(phi)`` of about 9.5 days (weather and pond chemistry change over days, not hours).

Our readings, stated:

* Temperature: ``T_d = base_d + z_d * sd_T`` with ``z`` a unit-variance AR(1)
  (``z_d = phi z_{d-1} + sqrt(1 - phi**2) eps_d``, ``z_1 ~ N(0, 1)``, stationary from day 1).
* DO and UIA are positive, so they vary multiplicatively (lognormal): ``x_d = base_d *
  exp(s z_d - s**2 / 2)`` with ``s**2 = ln(1 + cv**2)``, which has mean ``base_d`` and
  coefficient of variation ``cv`` (the measured sd / mean). The three quantities use
  independent AR(1) draws.
* ``around="pond"`` puts ``base`` at the pond's measured means (T 29.7 degC, DO 9.6 mg/L,
  UIA from total ammonia, below); ``around="scenario"`` puts it at a scenario's own daily
  profile (for instance the calibrated Case water), so only the day-to-day variation is the
  pond's.
* UIA (unionized ammonia) is not in the data; total ammonia-N is (0.83 +/- 0.48 mg/L).
  The unionized fraction at the pond's mean pH 8.3 and 29.7 degC is Emerson et al.'s (1975)
  ``1 / (1 + 10**(pKa - pH))`` with ``pKa = 0.09018 + 2729.92 / (T + 273.15)``, 0.136, so
  UIA has mean 0.113 mg/L and the ammonia's coefficient of variation 0.58.

How the measured spread meets a scenario's own swing, ``spread`` (issue 20):

* ``"added"`` (the first robustness study): the pond's spread is drawn *on top of* the
  base profile, so with ``around="scenario"`` the season's total spread is larger than the
  pond's (T: the Case's +/-2.5 degC swing, SD 1.77 degC, plus 2.06 gives 2.71 degC).
* ``"total"``: the pond's measured spread is the season's *total*. Temperature: the AR(1)
  noise has the SD ``sqrt(max(T_sd**2 - var(base_T), 0))``, so the base's variance over the
  season plus the noise's is ``T_sd**2`` (1.05 degC of noise on the Case's swing). DO and UIA:
  the lognormal noise's coefficient of variation ``c`` solves ``1 + cv**2 = (1 + cv_base**2)
  (1 + c**2)``, the CV of a product of independent factors (``cv_base`` the base profile's own
  CV over the season), so the measured CV, taken relative to the pond's own mean (DO 3.41 /
  9.6 = 0.355), is the season's CV around the scenario's own mean (a 2 mg/L Case mean gets a
  0.71 mg/L SD in total, not 0.71 on top of its swing). :meth:`WaterModel.noise_spreads`
  reports the noise's spreads. These are expectations over seasons; one season's sample
  variance is below them by about the AR(1)'s effective sample size (about 5 % at phi = 0.9).
  A base that already varies more than the pond (Case 3's spike in UIA) gets no noise.

The autocorrelation ``phi`` is our choice (above); :func:`fishlib.fair.phi_sensitivity` runs
the same study at several ``phi`` and reports how much the results move.

The *seasonal mean* (``WaterModel.seasonal_mean``) is the ``base`` profile: what a forecast
knows without seeing the season. :func:`forecast` builds the water forecasts the MPC
controllers can use: ``"persistence"`` (today's value for every day of the horizon) and
``"profile"`` (the scenario's profile: the seasonal mean when the plant's water is drawn
from a :class:`WaterModel` and the controller is given the seasonal-mean scenario).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .checks import check_choice, check_instance, check_int, check_real
from .data import load_pond_conditions

#: Default lag-1 autocorrelation of the daily water (our choice, see the module docstring).
PHI = 0.9
AROUND = ("pond", "scenario")
SPREADS = ("added", "total")
FORECASTS = ("profile", "persistence")


def unionized_fraction(T: float, pH: float) -> float:
    """Fraction of total ammonia that is unionized (Emerson et al. 1975), in (0, 1).

    Parameters
    ----------
    T : float
        Temperature, degC.
    pH : float
        The water's pH.

    Examples
    --------
    >>> round(unionized_fraction(29.7, 7.0), 6)
    0.007804
    """
    T, pH = check_real("T", T, -273.15, lo_open=True), check_real("pH", pH, 0.0, 14.0)
    pka = 0.09018 + 2729.92 / (T + 273.15)
    return 1.0 / (1.0 + 10.0 ** (pka - pH))


def ar1(n: int, phi: float, rng: np.random.Generator) -> np.ndarray:
    """A stationary unit-variance AR(1) path of length ``n`` (z_1 ~ N(0, 1)).

    Parameters
    ----------
    n : int
        Length (>= 1).
    phi : float
        Day-to-day autocorrelation of the AR(1), in [0, 1).
    rng : numpy.random.Generator
        The random stream.

    Examples
    --------
    >>> z = ar1(5, 0.9, np.random.default_rng(0))
    >>> z.shape, round(float(z[0]), 3)
    ((5,), 0.126)
    >>> ar1(0, 0.9, np.random.default_rng(0))
    Traceback (most recent call last):
    ...
    ValueError: n must be an integer in [1, inf], got 0
    """
    n = check_int("n", n, 1)
    phi = check_real("phi", phi, 0.0, 1.0, hi_open=True)
    check_instance("rng", rng, np.random.Generator, "a numpy Generator (np.random.default_rng(seed))")
    eps = rng.standard_normal(n)
    z = np.empty(n)
    z[0] = eps[0]
    c = math.sqrt(1.0 - phi * phi)
    for i in range(1, n):
        z[i] = phi * z[i - 1] + c * eps[i]
    return z


@dataclass(frozen=True)
class WaterModel:
    """Daily water drawn as AR(1) around a base profile (see the module docstring).

    ``T_sd`` is in degC; ``DO_cv`` and ``UIA_cv`` are coefficients of variation (-).

    Parameters
    ----------
    T_mean : float
        Mean temperature, degC.
    T_sd : float
        Its spread, degC (>= 0).
    DO_mean : float
        Mean dissolved oxygen, mg/L.
    DO_cv : float
        Its coefficient of variation (>= 0).
    UIA_mean : float
        Mean unionized ammonia, mg/L.
    UIA_cv : float
        Its coefficient of variation (>= 0).
    phi : float
        Day-to-day autocorrelation of the AR(1), in [0, 1).
    around : str
        ``"pond"`` or ``"scenario"``: the base profile (module docstring).
    spread : str
        ``"added"`` or ``"total"`` (module docstring).

    Examples
    --------
    >>> w = WaterModel.pond()
    >>> w.T_mean, w.T_sd, round(w.UIA_mean, 3)
    (29.7, 2.06, 0.113)
    >>> from fishlib.scenarios import case
    >>> water = w.sample(case(1), np.random.default_rng(0))
    >>> water["T"].shape == (case(1).n_days,)
    True
    """

    T_mean: float
    T_sd: float
    DO_mean: float
    DO_cv: float
    UIA_mean: float
    UIA_cv: float
    phi: float = PHI
    around: str = "pond"
    spread: str = "added"

    def __post_init__(self):
        check_real("phi", self.phi, 0.0, 1.0, hi_open=True)
        for name in ("T_sd", "DO_cv", "UIA_cv"):
            check_real(name, getattr(self, name), 0.0)
        for name in ("DO_mean", "UIA_mean"):
            check_real(name, getattr(self, name), 0.0)
        check_real("T_mean", self.T_mean)
        if self.around not in AROUND:
            raise ValueError(f"around must be one of {AROUND}, got {self.around!r}")
        check_choice("spread", self.spread, SPREADS)

    @classmethod
    def pond(cls, phi: float = PHI, around: str = "pond", path=None, spread: str = "added") -> "WaterModel":
        """The pond's measured means and spreads (Dampin et al. 2012), autocorrelation ``phi``.

        ``spread="total"`` makes the measured spread the season's total (module docstring).

        Parameters
        ----------
        phi : float
            Day-to-day autocorrelation of the AR(1), in [0, 1).
        around : str
            ``"pond"`` or ``"scenario"``: the base profile (module docstring).
        path : str or Path, optional
            The pond's conditions file; None: the committed one.
        spread : str
            ``"added"`` or ``"total"`` (module docstring).

        Examples
        --------
        Case 1 with the study's water (a +/-2.5 degC swing, DO 2 +/- 0.5 mg/L): the noise
        is what the swing leaves of the pond's spread; Case 1's constant UIA leaves it all.

        >>> from fishlib.scenarios import WaterProfile, case
        >>> sc = case(1, water=WaterProfile(T_amp=2.5, DO_mean=2.0, DO_amp=0.5))
        >>> w = WaterModel.pond(around="scenario", spread="total")
        >>> {k: round(v, 3) for k, v in w.noise_spreads(sc).items()}  # T: sqrt(2.06**2 - 1.768**2)
        {'T_sd': 1.058, 'DO_cv': 0.303, 'UIA_cv': 0.578}
        """
        d = load_pond_conditions(path)
        T, T_sd = float(d.loc["temperature", "mean"]), float(d.loc["temperature", "std"])
        pH = float(d.loc["pH", "mean"])
        frac = unionized_fraction(T, pH)
        return cls(T_mean=T, T_sd=T_sd,
                   DO_mean=float(d.loc["dissolved_oxygen", "mean"]),
                   DO_cv=float(d.loc["dissolved_oxygen", "std"] / d.loc["dissolved_oxygen", "mean"]),
                   UIA_mean=float(d.loc["ammonia", "mean"]) * frac,
                   UIA_cv=float(d.loc["ammonia", "std"] / d.loc["ammonia", "mean"]),
                   phi=phi, around=around, spread=spread)

    def seasonal_mean(self, scenario) -> dict:
        """The base profile (T, DO, UIA arrays over the scenario's days): the water's mean.

        Parameters
        ----------
        scenario : Scenario
            The season (its days and its own water).
        """
        if self.around == "scenario":
            return {k: np.asarray(getattr(scenario, k), float).copy() for k in ("T", "DO", "UIA")}
        n = scenario.n_days
        return {"T": np.full(n, self.T_mean), "DO": np.full(n, self.DO_mean), "UIA": np.full(n, self.UIA_mean)}

    def noise_spreads(self, scenario) -> dict:
        """The AR(1) noise's spreads on ``scenario``: T_sd (degC), DO_cv and UIA_cv (-).

        ``spread="added"``: the measured ones; ``"total"``: what is left of them once the base
        profile's own variation over the season is counted (module docstring).

        Parameters
        ----------
        scenario : Scenario
            The season (its days and its own water).
        """
        if not isinstance(getattr(scenario, "n_days", None), int):   # a Scenario, or a stand-in with its days
            raise ValueError(f"scenario must be a fishlib Scenario (with n_days), got {type(scenario).__name__}")
        if self.spread == "added":
            return {"T_sd": self.T_sd, "DO_cv": self.DO_cv, "UIA_cv": self.UIA_cv}
        base = self.seasonal_mean(scenario)
        out = {"T_sd": math.sqrt(max(self.T_sd**2 - float(np.var(base["T"])), 0.0))}
        for key, cv in (("DO", self.DO_cv), ("UIA", self.UIA_cv)):
            b = np.asarray(base[key], float)
            m = float(b.mean())
            cv_b2 = float(np.var(b)) / (m * m) if m > 0 else 0.0
            out[f"{key}_cv"] = math.sqrt(max((1.0 + cv * cv) / (1.0 + cv_b2) - 1.0, 0.0))
        return out

    def sample(self, scenario, rng: np.random.Generator) -> dict:
        """One season of water (T, DO, UIA arrays), drawn with ``rng``.

        Parameters
        ----------
        scenario : Scenario
            The season (its days and its own water).
        rng : numpy.random.Generator
            The random stream.
        """
        base = self.seasonal_mean(scenario)
        n = scenario.n_days
        zT, zD, zU = (ar1(n, self.phi, rng) for _ in range(3))
        sp = self.noise_spreads(scenario)
        out = {"T": base["T"] + sp["T_sd"] * zT}
        for key, cv, z in (("DO", sp["DO_cv"], zD), ("UIA", sp["UIA_cv"], zU)):
            s = math.sqrt(math.log1p(cv * cv))
            out[key] = base[key] * np.exp(s * z - 0.5 * s * s)
        return out


def forecast(kind: str, profile: dict, index: int, horizon: int, today: dict) -> dict:
    """Water over the horizon (days index .. index+horizon-1): T, DO, UIA arrays.

    Day 0 is always today's measurement. ``"profile"``: later days from ``profile`` (padded
    with its last value past the season); ``"persistence"``: today's value held.

    Parameters
    ----------
    kind : str
        ``"profile"`` or ``"persistence"``.
    profile : dict
        Daily ``T``, ``DO``, ``UIA`` arrays of the season.
    index : int
        Today, 0-based.
    horizon : int
        Days forecast (>= 1).
    today : dict
        Today's measured ``T``, ``DO``, ``UIA``.

    Examples
    --------
    >>> profile = {"T": [25.0, 26.0, 27.0], "DO": [5.0, 5.0, 5.0], "UIA": [0.0, 0.0, 0.0]}
    >>> today = {"T": 28.0, "DO": 6.0, "UIA": 0.02}
    >>> forecast("profile", profile, 1, 3, today)["T"].tolist()  # today, then the profile, padded
    [28.0, 27.0, 27.0]
    >>> forecast("persistence", profile, 1, 3, today)["T"].tolist()
    [28.0, 28.0, 28.0]
    >>> forecast("profile", profile, 1, 0, today)
    Traceback (most recent call last):
    ...
    ValueError: horizon must be an integer in [1, inf], got 0
    """
    check_choice("kind", kind, FORECASTS)
    index, horizon = check_int("index", index, 0), check_int("horizon", horizon, 1)
    for name, d in (("profile", profile), ("today", today)):
        # exactly these keys: an extra one (a typo such as "do") would be ignored silently
        if not (isinstance(d, dict) and set(d) == {"T", "DO", "UIA"}):
            raise ValueError(f"{name} must be a dict with exactly the keys T, DO, UIA, got {d!r:.80}")
    for k in ("T", "DO", "UIA"):
        check_real(f"today[{k!r}]", today[k], *(() if k == "T" else (0.0,)))
        try:
            arr = np.asarray(profile[k], dtype=float)
        except (TypeError, ValueError):
            raise ValueError(f"profile[{k!r}] must be an array of numbers, got {profile[k]!r:.80}") from None
        if arr.ndim != 1 or arr.size < 1 or not np.isfinite(arr).all() or (k != "T" and (arr < 0).any()):
            raise ValueError(f"profile[{k!r}] must be a 1-D array of finite values{'' if k == 'T' else ' >= 0'}, "
                             f"at least one day, got {profile[k]!r:.80}")
    out = {}
    for k in ("T", "DO", "UIA"):
        if kind == "persistence":
            a = np.full(horizon, float(today[k]))
        else:
            arr = np.asarray(profile[k], float)
            a = arr[np.minimum(np.arange(index, index + horizon), arr.size - 1)].copy()
            a[0] = today[k]
        out[k] = a
    return out
