"""Scenarios: the season, the stock, the daily water-quality profiles and the reference.

``case(1|2|3, n_fish)`` builds the paper's Cases 1-3. The paper says only that temperature
and oxygen are "controlled around the optimum" (T_opt = 29.7 degC, DO above 1 mg/L) and
"within sub-optimal profiles"; :data:`CASE_WATER` holds our profiles, calibrated (see
``fishlib.calibration`` and the assumptions chapter) so that bang-bang feeding at 10 fish
keeps f = 1 until about day 135, as the paper reports.

UIA in the Cases (all in mg/L, UIA_crit = 0.06):

* Case 1: constant 0.04, below critical.
* Case 2: 0.035 + 0.02 sin(2 pi d / 56), between 0.015 and 0.055.
* Case 3: Case 2 plus a one-day spike on day 75 of height ``uia_for_mortality(18)`` =
  0.653 mg/L. The printed deaths rule (``Params.deaths_rule = "floor"``, the default) kills
  floor(p k1/100) fish: 1 of 10 and 4 of 25 need k1 in [16, 20) %/day
  (:func:`spike_k1_window`), i.e. UIA in [0.641, 0.667); k1 = 18 is the middle of that
  window. (Under the alternative ``"accumulate"``, 0.28 and 0.69 of a fish are carried into
  day 75 from Case 2's background ammonia and the window is [13.2, 17.2): a spike of 18
  kills 2 of 10 and 5 of 25 there, and the assumptions chapter pairs that rule with
  k1 = 15.2, ``fishlib.assumptions.ACCUMULATE_SPIKE_K1``.)

The reference: ``case(..., reference="paper")`` (the default, the reproduction) is the
measured Dampin et al. (2012) curve. ``reference="reachable"`` is
:func:`reachable_reference`: a fixed fraction of the fish's own full-ration gain, so that
full feeding overshoots it and no feeding undershoots it (issue 20, item 1).
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np

from .checks import check_choice, check_int, check_real
from .data import SEASON_DAYS, STOCKING_WEIGHT_G, load_reference
from .model import uia_for_mortality
from .params import Params

SPIKE_DAY = 75
#: k1 (%/day) of the Case 3 spike: the middle of :func:`spike_k1_window` under the default
#: floor rule, [16, 20) (a test checks it).
SPIKE_K1 = 18.0
#: The references :func:`case` builds (see :func:`reachable_reference`).
REFERENCES = ("paper", "reachable")
#: Default fraction of the full-ration gain a reachable reference asks for (an assumption:
#: full feeding then gains 1/0.8 = 1.25 times the reference's gain on every day, a 25 % margin
#: for a controller to cut as well as raise the ration; the margin is a choice, not a fact).
REACHABLE_FRACTION = 0.8


@dataclass(frozen=True)
class WaterProfile:
    """Daily temperature and oxygen: mean + amplitude * sin(2 pi (day - 1) / period).

    Parameters
    ----------
    T_mean, T_amp : float
        Mean and amplitude of the temperature, degC.
    T_period : float
        Its period, days (> 0).
    DO_mean, DO_amp : float
        Mean (>= 0) and amplitude of the dissolved oxygen, mg/L.
    DO_period : float
        Its period, days (> 0).

    Examples
    --------
    >>> WaterProfile(T_mean=30.0, T_amp=2.0).temperature(np.array([1, 15])).round(3).tolist()
    [30.0, 32.0]
    """

    T_mean: float = 29.7
    T_amp: float = 0.0
    T_period: float = 56.0
    DO_mean: float = 5.0
    DO_amp: float = 0.0
    DO_period: float = 28.0

    def __post_init__(self) -> None:
        for name in ("T_mean", "T_amp", "DO_amp"):
            check_real(name, getattr(self, name))
        check_real("DO_mean", self.DO_mean, 0.0)
        for name in ("T_period", "DO_period"):
            check_real(name, getattr(self, name), 0.0, lo_open=True)

    def temperature(self, day: np.ndarray) -> np.ndarray:
        """T (degC) on ``day`` (a day number or a non-empty array of them; finite, else ValueError).

        Parameters
        ----------
        day : int or array of int
            Day number(s), 1-based (finite, non-empty).
        """
        return self.T_mean + self.T_amp * np.sin(2 * np.pi * (_days(day) - 1) / self.T_period)

    def oxygen(self, day: np.ndarray) -> np.ndarray:
        """DO (mg/L) on ``day`` (a day number or a non-empty array of them; finite, else ValueError).

        Parameters
        ----------
        day : int or array of int
            Day number(s), 1-based (finite, non-empty).
        """
        return self.DO_mean + self.DO_amp * np.sin(2 * np.pi * (_days(day) - 1) / self.DO_period)


def _days(day):
    if isinstance(day, (bool, np.bool_, str, bytes)):
        raise ValueError(f"day must be a day number or an array of them, got {day!r}")
    try:
        arr = np.asarray(day, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"day must be a day number or an array of them, got {day!r:.80}") from None
    if arr.size < 1 or not np.isfinite(arr).all():
        raise ValueError(f"day must be finite day numbers (at least one), got {day!r:.80}")
    return day


#: Calibrated water of Cases 1-3 (see fishlib.calibration.calibrate_case_water).
CASE_WATER = WaterProfile(T_mean=29.7, T_amp=4.32, T_period=56.0, DO_mean=2.0, DO_amp=0.5, DO_period=28.0)


@dataclass(frozen=True, eq=False)
class Scenario:
    """One season: days 1..n, the stock, the daily water profiles and the reference weight.

    Parameters
    ----------
    name : str
        The season's label (tables, plots).
    T, DO, UIA : array
        Daily water: temperature (degC), dissolved oxygen and unionized ammonia (mg/L, >= 0).
    reference : array
        Daily reference weight, g (> 0), one per day like the water.
    n_fish : int
        Fish stocked (>= 1).
    w0 : float
        Stocking weight, g (default :data:`fishlib.data.STOCKING_WEIGHT_G`).
    params : Params
        The plant's parameters (default ``Params.for_cases()``).

    Examples
    --------
    >>> sc = case(3, n_fish=10)
    >>> sc.name, sc.n_days, sc.n_fish
    ('Case 3', 336, 10)
    >>> sc.replace(n_fish=0)
    Traceback (most recent call last):
    ...
    ValueError: n_fish must be an integer in [1, inf], got 0
    """

    name: str
    T: np.ndarray
    DO: np.ndarray
    UIA: np.ndarray
    reference: np.ndarray
    n_fish: int = 10
    w0: float = STOCKING_WEIGHT_G
    params: Params = field(default_factory=Params.for_cases)

    def __post_init__(self) -> None:
        if not isinstance(self.name, str):
            raise ValueError(f"name must be a string, got {self.name!r}")
        object.__setattr__(self, "n_fish", check_int("n_fish", self.n_fish, 1))
        object.__setattr__(self, "w0", check_real("w0", self.w0, 0.0, lo_open=True))
        if not isinstance(self.params, Params):
            raise ValueError(f"params must be a fishlib Params, got {self.params!r}")
        ref = np.asarray(self.reference)
        if ref.ndim != 1 or ref.size < 1:
            raise ValueError("reference must be a 1-D array with one weight per day")
        for name in ("T", "DO", "UIA", "reference"):
            try:  # a private copy: the caller's array (or a view of a larger one) may change later
                arr = np.array(getattr(self, name), dtype=float, copy=True)
            except (TypeError, ValueError):
                raise ValueError(f"{name} must be an array of numbers, got {getattr(self, name)!r}") from None
            if arr.shape != ref.shape:
                raise ValueError(f"{name} must have one value per day ({ref.size}, the length of reference), "
                                 f"got shape {arr.shape}")
            if not np.isfinite(arr).all():
                raise ValueError(f"{name} must be finite on every day (found NaN or inf)")
            if name != "T" and (arr < 0).any():
                raise ValueError(f"{name} must be >= 0 on every day")
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)
        if (self.reference <= 0).any():
            raise ValueError("reference must be > 0 g on every day")

    @property
    def n_days(self) -> int:
        return int(self.reference.size)

    @property
    def days(self) -> np.ndarray:
        return np.arange(1, self.n_days + 1)

    def replace(self, **changes) -> "Scenario":
        """A copy with some fields changed, validated again (:func:`dataclasses.replace`), as
        :meth:`Params.replace`.

        Parameters
        ----------
        **changes
            Fields to change, by name.

        Examples
        --------
        >>> sc = case(1)
        >>> sc.replace(n_fish=25).n_fish, sc.n_fish
        (25, 10)
        """
        return dataclasses.replace(self, **changes)

    def first_days(self, days: int) -> "Scenario":
        """The season's first ``days`` days: water, reference and all else unchanged.

        Parameters
        ----------
        days : int
            Days to keep, in [1, n_days].

        Examples
        --------
        >>> sc = case(1)
        >>> month = sc.first_days(30)
        >>> month.n_days, bool((month.UIA == sc.UIA[:30]).all()), month.n_fish
        (30, True, 10)
        >>> sc.first_days(337)
        Traceback (most recent call last):
        ...
        ValueError: days must be an integer in [1, 336], got 337
        """
        d = check_int("days", days, 1, self.n_days)
        return self.replace(T=self.T[:d], DO=self.DO[:d], UIA=self.UIA[:d], reference=self.reference[:d])


def case_uia(number: int, days: np.ndarray, spike_day: int = SPIKE_DAY, spike_height: float | None = None,
             level: float | None = None) -> np.ndarray:
    """UIA profile (mg/L) of Case ``number``; ``level`` shifts the Case 1 constant / Case 2-3 mean.

    Parameters
    ----------
    number : int
        The case, 1-3.
    days : array of int
        Day numbers, 1-based.
    spike_day : int
        Day of Case 3's spike.
    spike_height : float, optional
        Height of the spike, mg/L; None: the UIA at which k1 is :data:`SPIKE_K1`.
    level : float, optional
        Case 1's constant UIA / Cases 2-3's mean, mg/L; None: the paper's.

    Examples
    --------
    >>> case_uia(1, np.arange(1, 4)).tolist()
    [0.04, 0.04, 0.04]
    """
    number = check_int("number", number, 1, 3)
    days = np.asarray(days)
    if days.ndim != 1 or days.size < 1 or days.dtype.kind not in "iu":
        raise ValueError(f"days must be a 1-D array of day numbers (integers), got {days!r:.80}")
    if level is not None:
        level = check_real("level", level, 0.0)
    if number == 1:
        uia = np.full(days.shape, 0.04 if level is None else level)
    else:
        mean = 0.035 if level is None else level
        uia = mean + 0.02 * np.sin(2 * np.pi * (days - 1) / 56.0)
    if number == 3:
        spike_day = check_int("spike_day", spike_day, int(days[0]), int(days[-1]))
        height = uia_for_mortality(SPIKE_K1) if spike_height is None else check_real("spike_height", spike_height, 0.0)
        uia = uia.copy()
        uia[spike_day - days[0]] = height
    if (uia < 0).any():
        raise ValueError("the UIA level makes the profile negative; use level >= 0.02")
    return uia


def case(number: int, n_fish: int = 10, water: WaterProfile = CASE_WATER, params: Params | None = None,
         reference: str = "paper", **uia_options) -> Scenario:
    """The paper's Case 1, 2 or 3 with ``n_fish`` fish (T_opt = 29.7 degC).

    ``reference`` is ``"paper"`` (the measured Dampin curve, the paper's) or ``"reachable"``
    (:func:`reachable_reference` of this scenario's fish and water, fraction
    :data:`REACHABLE_FRACTION`). ``uia_options`` go to :func:`case_uia` (``spike_day``,
    ``spike_height``, ``level``).

    Parameters
    ----------
    number : int
        The case, 1-3.
    n_fish : int
        Fish stocked (>= 1).
    water : WaterProfile
        The temperature and oxygen profiles.
    params : Params, optional
        The plant; None: ``Params.for_cases()``.
    reference : str
        ``"paper"`` or ``"reachable"`` (see above).
    **uia_options
        Keywords of :func:`case_uia` (``spike_day``, ``spike_height``, ``level``).

    Examples
    --------
    >>> sc = case(3)
    >>> int(sc.UIA.argmax()) + 1, round(float(sc.UIA.max()), 4)  # the spike: day, mg/L
    (75, 0.6543)
    >>> round(float(case(1, reference="reachable").reference[-1]), 1)  # 80 % of the full-ration gain
    1132.7
    """
    number = check_int("number", number, 1, 3)
    reference = check_choice("reference", reference, REFERENCES)
    if not isinstance(water, WaterProfile):
        raise ValueError(f"water must be a fishlib WaterProfile, got {type(water).__name__}")
    if params is not None and not isinstance(params, Params):
        raise ValueError(f"params must be a fishlib Params or None, got {type(params).__name__}")
    ref = load_reference()
    days = ref["day"].to_numpy()
    sc = Scenario(
        name=f"Case {number}",
        T=water.temperature(days),
        DO=water.oxygen(days),
        UIA=case_uia(number, days, **uia_options),
        reference=ref["weight_g"].to_numpy(),
        n_fish=n_fish,
        w0=STOCKING_WEIGHT_G,
        params=Params.for_cases() if params is None else params,
    )
    if reference == "reachable":
        sc = sc.replace(reference=reachable_reference(sc))
    return sc


def full_ration_weights(scenario: Scenario, params: Params | None = None) -> np.ndarray:
    """Mean weight (g) on each morning of ``scenario`` of its fish fed f = 1 every day.

    The population model (:class:`fishlib.plants.PopulationPlant`) of ``params`` (default
    the scenario's) in the scenario's own water, stocked as the scenario is; a day with no
    fish left reads 0 g.

    Parameters
    ----------
    scenario : Scenario
        The season.
    params : Params, optional
        The model; None: the scenario's (or the function's stated default).

    Examples
    --------
    >>> w = full_ration_weights(case(1).first_days(3))
    >>> w.round(3).tolist()  # day 1 is the stocking weight
    [6.24, 6.613, 7.0]
    """
    from .plants import PopulationPlant

    if not isinstance(scenario, Scenario):
        raise ValueError(f"scenario must be a fishlib Scenario, got {type(scenario).__name__}")
    if params is not None and not isinstance(params, Params):
        raise ValueError(f"params must be a fishlib Params or None, got {type(params).__name__}")
    plant = PopulationPlant(scenario.params if params is None else params)
    plant.reset(scenario)
    out = np.zeros(scenario.n_days)
    for i in range(scenario.n_days):
        out[i] = plant.biomass / plant.alive if plant.alive else 0.0
        plant.step(1.0, scenario.T[i], scenario.DO[i], scenario.UIA[i])
    return out


def reachable_reference(scenario: Scenario, fraction: float = REACHABLE_FRACTION,
                        params: Params | None = None) -> np.ndarray:
    """A reference the fish can reach with margin: ``w0 + fraction (w_full(d) - w0)``.

    ``w_full(d)`` is :func:`full_ration_weights` (the fish of ``params``, default the
    scenario's, fed f = 1 every day in the scenario's water, the water a controller knows in
    advance), ``w0`` the stocking weight. How it is built, and why:

    * it starts at the stocking weight (day 1 has no tracking error) and asks for a fixed
      ``fraction`` of the full-ration gain on every day, so full feeding gains ``1 /
      fraction`` times the reference's gain (``fraction = 0.8``: 25 % more) and overshoots
      from day 2 on, while no feeding loses weight and undershoots: a controller must cut the
      ration as well as raise it (the paper's reference is close to the calibrated fish's
      full-ration path, so there underfeeding can never be made up, issue 20);
    * it has the shape of the fish's own growth, not Dampin's: a measured curve is only
      reachable by a fish whose full-ration growth exceeds it everywhere, which the
      calibrated fish's does not (:func:`reference_margin` measures it for any reference);
    * the margin is against the controller's known water; water that is worse than known
      (a disturbance) eats into it.

    ``fraction`` must be in (0, 1). Under Case 3 the spike's deaths are in ``w_full`` as
    they are in the plant.

    Parameters
    ----------
    scenario : Scenario
        The season.
    fraction : float
        Share of the full-ration gain asked for, in (0, 1].
    params : Params, optional
        The model; None: the scenario's (or the function's stated default).

    Examples
    --------
    >>> sc = case(1).first_days(3)
    >>> reachable_reference(sc).round(3).tolist()  # 6.24 + 0.8 * (w_full - 6.24)
    [6.24, 6.538, 6.848]
    >>> reachable_reference(sc, fraction=1.0)
    Traceback (most recent call last):
    ...
    ValueError: fraction must be a finite number in (0.0, 1.0), got 1.0
    """
    fraction = check_real("fraction", fraction, 0.0, 1.0, lo_open=True, hi_open=True)
    w = full_ration_weights(scenario, params)
    if (w <= 0).any():
        raise ValueError(f"the fish of {scenario.name} die out at full ration: no reachable reference")
    return scenario.w0 + fraction * (w - scenario.w0)


def reference_margin(scenario: Scenario, params: Params | None = None) -> float:
    """The least ratio, over days 2..n, of the full-ration gain to the reference's gain, minus 1.

    ``(w_full(d) - w0) / (w_ref(d) - w0) - 1`` (:func:`full_ration_weights`) on the days the
    reference is above the stocking weight: > 0 means full feeding overshoots the reference
    every such day by that fraction of its gain; < 0 that on some day it cannot be reached.
    NaN if the reference never rises above the stocking weight.

    Parameters
    ----------
    scenario : Scenario
        The season.
    params : Params, optional
        The model; None: the scenario's (or the function's stated default).

    Examples
    --------
    >>> round(reference_margin(case(1, reference="reachable")), 6)  # 1 / 0.8 - 1
    0.25
    >>> round(reference_margin(case(1)), 3)  # the paper's reference on the paper's fish
    -0.467
    """
    w = full_ration_weights(scenario, params)[1:]   # day 1 is the stocking, before any feeding
    gain = scenario.reference[1:] - scenario.w0
    up = gain > 1e-9 * scenario.w0
    if not up.any():
        return float("nan")
    return float(np.min((w[up] - scenario.w0) / gain[up]) - 1.0)


def sensitivity_inputs(n_days: int = SEASON_DAYS, period: float = 84.0, params: Params | None = None) -> dict:
    """The five open-loop input sets of the sensitivity study (paper Table 1, Fig. 4).

    Each varying input swings its factor between 0 and 1 with the given period (days):
    f from 0 to 1; T from T_min to T_max (tau from exp(-kappa) to 1 twice a cycle);
    DO from DO_min to DO_crit; UIA from UIA_crit to UIA_max. The others stay optimal
    (f = 1, T = T_opt, DO = 5 mg/L, UIA = 0). Default parameters: T_opt = 33 degC as printed.

    Parameters
    ----------
    n_days : int
        Days of the season (>= 1).
    period : float
        Period of the varying input, days (> 0).
    params : Params, optional
        The model; None: ``Params()``, as printed.

    Examples
    --------
    >>> inputs = sensitivity_inputs()
    >>> list(inputs)
    ['Maximum case', 'Time-varying f', 'Time-varying T', 'Time-varying DO', 'Time-varying UIA']
    >>> inputs["Time-varying f"]["f"][[0, 42]].tolist(), float(inputs["Maximum case"]["T"][0])  # f: 0 to 1 in half a period
    ([0.0, 1.0], 33.0)
    """
    n_days = check_int("n_days", n_days, 1)
    period = check_real("period", period, 0.0, lo_open=True)
    if params is not None and not isinstance(params, Params):
        raise ValueError(f"params must be a fishlib Params or None, got {type(params).__name__}")
    p = Params() if params is None else params
    d = np.arange(n_days)
    s = 0.5 * (1 - np.cos(2 * np.pi * d / period))  # 0 -> 1 -> 0
    base = dict(f=np.ones(n_days), T=np.full(n_days, p.T_opt), DO=np.full(n_days, 5.0), UIA=np.zeros(n_days))
    cases = {"Maximum case": dict(base)}
    cases["Time-varying f"] = dict(base, f=s.copy())
    half = np.sin(2 * np.pi * d / period)
    cases["Time-varying T"] = dict(base, T=np.where(half >= 0, p.T_opt + half * (p.T_max - p.T_opt),
                                                    p.T_opt + half * (p.T_opt - p.T_min)))
    cases["Time-varying DO"] = dict(base, DO=p.DO_min + s * (p.DO_crit - p.DO_min))
    cases["Time-varying UIA"] = dict(base, UIA=p.UIA_crit + s * (p.UIA_max - p.UIA_crit))
    return cases


def spike_k1_window(outcomes=((10, 1), (25, 4)), spike_day: int = SPIKE_DAY, params: Params | None = None):
    """The k1 (%/day) interval ``[lo, hi)`` of a Case 3 spike that kills exactly the given fish.

    ``outcomes`` pairs a stock with the number of its fish that must die on the spike day
    (the paper's 1 of 10 and 4 of 25), under ``params.deaths_rule`` (default
    ``Params.for_cases()``: floor, [16, 20)). Under ``"accumulate"`` the fractional deaths
    carried into the spike day from Case 2's background ammonia are included. Raises
    ValueError if no spike satisfies every outcome, or if fish die before the spike.

    Parameters
    ----------
    outcomes : sequence of (int, int)
        (stock, fish that must die on the spike day) pairs.
    spike_day : int
        Day of the spike.
    params : Params, optional
        The model; None: ``Params.for_cases()``.

    Examples
    --------
    >>> spike_k1_window()  # floor(10 k1/100) = 1 and floor(25 k1/100) = 4
    (16.0, 20.0)
    >>> [round(k, 2) for k in spike_k1_window(params=Params.for_cases(deaths_rule="accumulate"))]
    [13.22, 17.22]
    """
    from .model import daily_deaths

    if params is not None and not isinstance(params, Params):
        raise ValueError(f"params must be a fishlib Params or None, got {type(params).__name__}")
    p = Params.for_cases() if params is None else params
    days = np.arange(1, SEASON_DAYS + 1)
    spike_day = check_int("spike_day", spike_day, 1, SEASON_DAYS)
    if not (isinstance(outcomes, (tuple, list)) and outcomes
            and all(isinstance(o, (tuple, list)) and len(o) == 2 for o in outcomes)):
        raise ValueError(f"outcomes must be a non-empty sequence of (n_fish, deaths) pairs, got {outcomes!r}")
    uia = case_uia(2, days)
    lo, hi = 0.0, p.Z
    for n, dead in outcomes:
        n, dead = check_int("n_fish", n, 1), check_int("deaths", dead, 0, n)
        alive, carry = n, 0.0
        for u in uia[: spike_day - 1]:
            d, carry = daily_deaths(alive, u, p, carry)
            alive -= int(d)
        if alive != n:
            raise ValueError(f"{n - alive} of {n} fish die before day {spike_day}")
        if p.deaths_rule == "floor":
            carry = 0.0
        # whole deaths of the spike day: floor(carry + n k1/100) == dead
        lo = max(lo, 100.0 * (dead - carry) / n)
        hi = min(hi, 100.0 * (dead + 1 - carry) / n)
    if not lo < hi:
        raise ValueError(f"no spike kills exactly {outcomes}: the windows do not overlap")
    return lo, hi
