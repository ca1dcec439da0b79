"""The robustness study (issues 9 and 20): the controllers on plants that are not their model, in a pond none of them sets.

Question: when the plant differs from the controllers' model, the weighing is a noisy
sample and tomorrow's water is not known, which controller still tracks the reference, at
what feed and feed conversion?

Setup, every choice stated (the fair fight of issue 20):

* **Model and goal.** Every controller's model is the calibrated preset
  (:meth:`fishlib.Params.calibrated`, the joint fit), on Case 1 with 10 fish in the Case
  water, with a goal the fish can reach with margin (:func:`study_scenario`: 0.8 of its
  full-ration gain), so a controller must cut the ration as well as raise it: feeding fully
  overshoots the goal by a fifth.
* **The pond** (:class:`fishlib.pond.Pond`) in every setting: the water is the pond's answer
  to the weather (the setting's disturbance) and to every controller's actions (feeding
  loads oxygen demand and ammonia; MPC2's setpoints are met within the actuators' capacity
  and rate limits, at an energy cost). No controller sets the water exactly.
* **Plants** (what is integrated), three distributions:

  - ``"calibration"``: the joint fit's physiology and Dampin's growth level drawn from its
    Gauss-Newton estimate and covariance (:func:`calibration_plants`);
  - ``"box"``: h, rho, m, n, k_min, j and T_opt each uniform in +/- :data:`BOX_REL` (10 %)
    around the preset (:func:`fishlib.plants.box_plants`): error the calibration cannot see;
  - ``"nominal"``: the model itself, one plant (the reference point).
* **Settings** (:func:`settings`), each run with the distribution's seeds, so a plant meets
  the same draws in every setting: ``"model error"`` (the true mean weight every morning,
  the Case water); ``"noisy weighing"`` (5 fish weekly, the data's spread, with the
  finite-population correction); the variable water (AR(1), phi = 0.9, the pond's measured
  spread as the season's total, :meth:`fishlib.water.WaterModel.pond`) with three forecasts
  on identical water: perfect, the seasonal mean, persistence. The box plants meet
  ``"model error"``, noisy weighing and cohorts that spread (:func:`structural_noise_settings`).
* **Controllers** (:func:`study_controllers`): bang-bang; PID with clamping anti-windup;
  MPC1 (nominal model, Newton); MPC1 adaptive (growth factor by RPEM); Q-learning trained on
  the study's scenario; Q-learning trained with domain randomisation over the distribution
  it is tested on; what farms do without feedback: the full ration (open loop) and the
  feeding table; MPC2 on the first :data:`MPC2_PLANTS` plants of each setting (seconds a
  season).
* **Common random numbers.** Every (plant, setting) pair has one SeedSequence shared by all
  controllers, so the differences are paired.

Design audit: who sees and sets what.

=============  ============================================  ==========================  =================
controller     sees                                          sets                        water it meets
=============  ============================================  ==========================  =================
open loop      nothing                                       f = 1                       the pond's
feeding table  the weight it is given, the day's water       f (the table's ration)      the pond's
bang-bang      the weight it is given (true or sampled)      f                           the pond's
PID            same                                          f                           the pond's
Q-learning     same, binned as error and fish alive          f                           the pond's
MPC1           same, the morning water and a forecast        f                           the pond's
MPC1 adaptive  same, and its estimate of the growth factor   f                           the pond's
MPC2           the weight, the morning water                 f and T/DO/UIA setpoints    the pond's: the
                                                             that the pond's actuators   setpoints missed
                                                             chase under their limits    by weather, limits
=============  ============================================  ==========================  =================

Presentation: :func:`summary_table` (medians with 5-95 % ranges), :func:`paired_differences`
(mean paired difference against bang-bang with a seeded percentile bootstrap CI), and
:func:`check_rows`, which recomputes rows of a committed study and says whether fishlib
still produces them.
"""
from __future__ import annotations

import functools
import math
import time
from pathlib import Path

import numpy as np
import pandas as pd

from .checks import check_choice, check_int, check_real
from .params import Params
from .plants import box_plants
from .sweep import TIMING_COLUMNS, Setting, run_cell, run_study

#: Relative tolerance of :func:`check_rows` on real result columns (counts compare exactly).
CHECK_RTOL = 1e-8

#: Half-width of the box of plants around the calibrated parameters.
BOX_REL = 0.10
#: The joint fit's estimates the calibration distribution draws (``n`` is at its bound, not drawn).
JOINT_DRAWN = ("h_feed", "m", "k_min", "T_min", "T_opt", "level_dampin2012")
DISTRIBUTIONS = ("nominal", "calibration", "box")
METRICS = ("rmse_pct", "food_g", "fcr", "deaths", "final_biomass_g")
METRIC_LABELS = {"rmse_pct": "RMSE (%)", "food_g": "food (g/fish)", "fcr": "FCR (-)", "deaths": "deaths",
                 "final_biomass_g": "final biomass (g)"}
#: Plants per calibration setting that MPC2 meets (its seasons cost seconds each).
MPC2_PLANTS = 24
BASELINE = "bang-bang"
#: Spread of the fish's growth multipliers in the cohort settings: :func:`fishlib.plants.fit_growth_cv`
#: of a fish that grows like Dampin's (h = 1.2, k_min = 0.13, per capita, size_corr = 1; 400 fish), 0.034.
COHORT_GROWTH_CV = 0.034
STUDY_PATH = Path(__file__).resolve().parent.parent / "data" / "robustness_study.parquet"


# --- plants ---------------------------------------------------------------------------------

def _seed(seed):
    """A plant draw's seed: an int >= 0 (not a bool), a SeedSequence or a Generator."""
    if isinstance(seed, (np.random.SeedSequence, np.random.Generator)):
        return seed
    if not isinstance(seed, (int, np.integer)) or isinstance(seed, bool) or seed < 0:
        raise ValueError(f"seed must be an integer >= 0, a numpy SeedSequence or a Generator, got {seed!r}")
    return int(seed)


def _distribution(distribution) -> str:
    return check_choice("distribution", distribution, DISTRIBUTIONS)


@functools.lru_cache(maxsize=4)
def _joint_moments(path) -> tuple[tuple, np.ndarray, np.ndarray]:
    from .data import read_joint
    from .joint_fit import JointFit, gauss_newton

    t = read_joint(path)
    theta = t["estimate"].to_numpy(float)
    gn = gauss_newton(JointFit(), theta)
    idx = [list(t["parameter"]).index(n) for n in JOINT_DRAWN]
    return JOINT_DRAWN, theta[idx], gn["cov"][np.ix_(idx, idx)]


def calibration_moments(path=None) -> tuple[tuple, np.ndarray, np.ndarray]:
    """(names, mean, covariance) of the preset's fitted physiology and Dampin's growth level.

    The mean is the joint fit's estimate (``data/joint_parameters.csv``); the covariance its
    Gauss-Newton covariance, s**2-scaled (:func:`fishlib.joint_fit.gauss_newton`, recomputed
    at the stored estimate: about 2 s, once per process). ``n`` sits at its bound and is not
    drawn (the Gauss-Newton covariance leaves bound parameters out). The estimates are
    strongly correlated (h_feed and m: -0.87; T_min and T_opt: -0.84): drawn independently
    they would make plants the data rule out.

    Examples
    --------
    >>> names, mean, cov = calibration_moments()
    >>> names
    ('h_feed', 'm', 'k_min', 'T_min', 'T_opt', 'level_dampin2012')
    >>> round(float(cov[0, 1] / np.sqrt(cov[0, 0] * cov[1, 1])), 2)
    -0.87
    """
    names, mean, cov = _joint_moments(None if path is None else str(path))
    return names, mean.copy(), cov.copy()


def joint_plant(values: dict, path=None) -> Params:
    """The preset with the joint fit's ``values`` (names of :data:`JOINT_DRAWN`) replaced: Eq. 1 as the fit reads it.

    ``h = level * CONVERSION / (b (1 - a)) * h_feed`` and ``feed_conversion = level * CONVERSION``
    (:meth:`Params.calibrated`), so a drawn plant eats and converts feed as its own fit says.

    Parameters
    ----------
    values : dict
        One positive number per name of :data:`JOINT_DRAWN`.
    path : path-like, optional
        The joint fit's file (default ``data/joint_parameters.csv``).

    Examples
    --------
    >>> names, mean, _ = calibration_moments()
    >>> joint_plant(dict(zip(names, mean))) == Params.calibrated()
    True
    """
    from .data import FEED_ENERGY_KCAL_G, FISH_ENERGY_KCAL_G

    if not isinstance(values, dict) or set(values) != set(JOINT_DRAWN):
        raise ValueError(f"values must be a dict with the keys {JOINT_DRAWN}, got {values!r:.80}")
    v = {k: check_real(k, values[k], 0.0, lo_open=True) for k in JOINT_DRAWN}
    paper = Params()
    bpa = paper.b * (1.0 - paper.a)
    conversion = v["level_dampin2012"] * bpa * FEED_ENERGY_KCAL_G / FISH_ENERGY_KCAL_G
    return Params.calibrated(path=path, h=conversion * v["h_feed"] / bpa, m=v["m"], k_min=v["k_min"],
                             T_min=v["T_min"], T_opt=v["T_opt"], feed_conversion=conversion)


def calibration_plants(n: int, seed=0, path=None, max_tries: int = 100) -> list[Params]:
    """``n`` plants drawn from the joint fit's estimate and covariance (:func:`calibration_moments`).

    Every other parameter is :meth:`Params.calibrated`'s. A draw with a non-positive value,
    ``T_min >= T_opt`` or ``T_opt >= T_max`` is rejected and drawn again (a normal truncated to
    plants that exist; the nearest bound is more than 8 standard errors away, so a
    rejection never happens in practice); ``max_tries`` draws per plant at most.

    Parameters
    ----------
    n : int
        Number of plants (>= 1).
    seed : int, SeedSequence or Generator
        Seed of the draw.
    path : path-like, optional
        The joint fit's file (default ``data/joint_parameters.csv``).
    max_tries : int
        Draws allowed per accepted plant before a ValueError.

    Returns
    -------
    list of Params

    Examples
    --------
    >>> [round(p.T_opt, 2) for p in calibration_plants(3, seed=0)]
    [31.04, 31.77, 31.14]
    """
    n, seed = check_int("n", n, 1), _seed(seed)
    max_tries = check_int("max_tries", max_tries, 1)
    names, mean, cov = calibration_moments(path)
    rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
    t_max = Params.calibrated(path=path).T_max
    out, tries = [], 0
    while len(out) < n:
        x = rng.multivariate_normal(mean, cov, method="cholesky")
        v = dict(zip(names, (float(a) for a in x)))
        tries += 1
        if min(v.values()) > 0.0 and v["T_min"] < v["T_opt"] < t_max:
            out.append(joint_plant(v, path))
        elif tries > max_tries * n:
            raise ValueError(f"calibration_plants: more than max_tries = {max_tries} draws per plant rejected")
    return out


def calibrated_box_plants(n: int, rel: float = BOX_REL, seed=0) -> list[Params]:
    """``n`` plants in the +/- ``rel`` box (h, rho, m, n, k_min, j, T_opt) around :meth:`Params.calibrated`.

    Examples
    --------
    >>> [round(p.h / Params.calibrated().h, 3) for p in calibrated_box_plants(3, seed=0)]  # within 10 %
    [1.027, 1.046, 1.046]
    """
    n, seed = check_int("n", n, 1), _seed(seed)
    return box_plants(n, rel, base=Params.calibrated(), seed=seed)


def plants(distribution: str, n: int, seed: int = 0) -> list[Params]:
    """The plants of one of :data:`DISTRIBUTIONS`, drawn from ``SeedSequence([seed, k])`` (k its index).

    Examples
    --------
    >>> plants("nominal", 5) == [Params.calibrated()]  # the model itself, once
    True
    >>> [round(p.h / Params.calibrated().h, 4) for p in plants("box", 2)]
    [0.9162, 0.9754]
    """
    distribution = _distribution(distribution)
    n = check_int("n", n, 1)
    ss = np.random.SeedSequence([check_int("seed", seed, 0), DISTRIBUTIONS.index(distribution)])
    if distribution == "nominal":
        return [Params.calibrated()]
    if distribution == "calibration":
        return calibration_plants(n, seed=ss)
    return calibrated_box_plants(n, seed=ss)


def plant_sampler(distribution: str):
    """A ``(rng, n) -> n Params`` draw from ``distribution``, for domain-randomised Q-learning.

    Examples
    --------
    >>> draw = plant_sampler("box")
    >>> len(draw(np.random.default_rng(0), 2))
    2
    """
    if distribution == "calibration":
        return lambda rng, n: calibration_plants(n, seed=rng)
    if distribution == "box":
        return lambda rng, n: calibrated_box_plants(n, seed=rng)
    raise ValueError(f"plant_sampler needs distribution 'calibration' or 'box', got {distribution!r}")


# --- the study ------------------------------------------------------------------------------

def study_scenario(days: int | None = None, reference: str = "reachable"):
    """Case 1, 10 fish, the calibrated preset in the Case water, and a goal with room to act.

    The fish is :meth:`Params.calibrated` (the joint fit), in the reproduction's Case 1 water
    unchanged (:func:`fishlib.results.calibrated_water`, ``rule="case"``). ``reference``
    (:func:`fishlib.case`'s) is ``"reachable"`` by default: the weight the fish reaches on
    0.8 of its full-ration gain (:func:`fishlib.scenarios.reachable_reference`), so a
    controller must cut the ration as well as raise it, and feeding fully overshoots; the
    paper's reference (``"paper"``) hugs the fish's maximum growth, where underfeeding can
    never be made up. ``days`` (default: the whole season) keeps the season's first days
    only: a quick run of the study's whole pipeline (the tests use it).

    Examples
    --------
    >>> sc = study_scenario()
    >>> sc.name, sc.n_fish, sc.params == Params.calibrated(), sc.n_days
    ('Case 1', 10, True, 336)
    >>> round(float(sc.reference[-1]), 1), study_scenario(days=30).n_days
    (352.4, 30)
    """
    from .results import calibrated_water
    from .scenarios import case

    params = Params.calibrated()
    sc = case(1, n_fish=10, water=calibrated_water(params), params=params, reference=reference)
    return sc if days is None else sc.first_days(days)


def settings(distribution: str = "calibration", pond=None) -> list[Setting]:
    """The settings a distribution's plants meet, every one in the pond (see the module docstring).

    ``pond`` default :class:`fishlib.pond.Pond()`: no controller sets the water. The
    calibration's plants (and the nominal plant) meet ``"model error"``, ``"noisy weighing"``
    (5 fish weekly, the data's spread, finite-population correction) and the variable water
    (total spread, phi = 0.9) with its three forecasts (``"water, perfect forecast"``,
    ``"water, seasonal forecast"``, ``"water, persistence forecast"``): each setting runs with
    the same seeds (:func:`run_robustness`), so the three water settings meet identical water
    and their difference is the forecast alone. The box plants meet ``"model error"`` and
    :func:`structural_noise_settings` (structural error with noisy weighing, and cohorts).

    Examples
    --------
    >>> [s.name for s in settings("calibration")][:2], [s.name for s in settings("box")]
    (['model error', 'noisy weighing'], ['model error', 'box + noisy weighing', 'box + cohort weighing'])
    >>> all(s.pond is not None for s in settings("nominal"))
    True
    """
    from .fair import fair_settings, forecast_settings
    from .measurement import Sampling
    from .pond import Pond

    distribution = _distribution(distribution)
    pond = Pond() if pond is None else pond
    if distribution == "box":
        return fair_settings(pond, weighing=False, water=False) + structural_noise_settings(pond=pond)
    weighed = Setting("noisy weighing", measurement=Sampling(k=5, every=7, fpc=True), pond=pond)
    return fair_settings(pond, weighing=False, water=False) + [weighed] + forecast_settings(pond)


def structural_noise_settings(growth_cv: float | None = None, k: int = 5, every: int = 7,
                              pond=None) -> list[Setting]:
    """Settings that put noisy weighing on a plant with structural error (issue 20, item 7).

    For the ``"box"`` plants (or any plants that are not the model), beside their ``"model
    error"`` setting:

    * ``"box + noisy weighing"``: the population plant weighed by a sample of ``k`` fish
      every ``every`` days with the data's spread and the finite-population correction
      (:class:`fishlib.measurement.Sampling` ``fpc=True``);
    * ``"box + cohort weighing"``: the plant's fish simulated one by one
      (:class:`fishlib.plants.IndividualFish`, a cohort that spreads with ``growth_cv``,
      default the :data:`COHORT_GROWTH_CV` fitted to Dampin's CVs) and ``k`` of them netted
      (``spread="plant"``: the spread is the cohort's own).

    ``pond`` (a :class:`fishlib.pond.Pond` or None, the default: the paper's loop) is the
    pond both settings run in.

    Examples
    --------
    >>> [(s.name, s.measurement.fpc, s.individual) for s in structural_noise_settings()]
    [('box + noisy weighing', True, False), ('box + cohort weighing', False, True)]
    """
    from .measurement import Sampling

    g = COHORT_GROWTH_CV if growth_cv is None else check_real("growth_cv", growth_cv, 0.0, 1.0 / 3.0, hi_open=True)
    return [Setting("box + noisy weighing", measurement=Sampling(k=k, every=every, fpc=True), pond=pond),
            Setting("box + cohort weighing", measurement=Sampling(k=k, every=every, spread="plant"), individual=True,
                    growth_cv=g, pond=pond)]


def train_agents(scenario, seed: int = 0, episodes: int = 4096, progress: bool = True) -> dict:
    """The Q-learning agents: trained on the nominal model, and with domain randomisation per distribution.

    Returns {"nominal": QLearning, "calibration": QLearning, "box": QLearning}; all from ``seed``.

    Examples
    --------
    Two episodes on a month of the calibrated model (the study trains 4096 on the season):

    >>> month = study_scenario(days=30)
    >>> agents = train_agents(month, episodes=2, progress=False)
    >>> sorted(agents), agents["box"].Q.shape
    (['box', 'calibration', 'nominal'], (90, 2))
    """
    from .results import trained_agent, trained_agents

    # the nominal agent is the calibrated tables' Case 1 agent (one training per build)
    agents = {"nominal": trained_agent(scenario, episodes, seed, progress)}
    # the domain-randomised agents through the same cache, keyed by the sampler's name
    for d in ("calibration", "box"):
        agents[d] = trained_agents([(scenario, episodes, seed, {}, (d, plant_sampler(d)))], progress)[0]
    return agents


def study_controllers(distribution: str, agents: dict | None = None) -> dict:
    """Label -> controller for one distribution (MPC2 is run separately, on a subset).

    The feedback controllers of the book (bang-bang, PID with clamping, MPC1 solved by the
    projected Newton method of :mod:`fishlib.controllers.fastmpc`, which matches its SQP to
    0.01 %, MPC1 adaptive) beside what farms do without feedback: feeding fully
    (:class:`fishlib.controllers.OpenLoop`) and the feeding table by size and temperature
    (:class:`fishlib.controllers.FeedingTable`), and the Q-learning agents when given.

    Examples
    --------
    >>> list(study_controllers("box"))  # without trained agents: no Q-learning
    ['bang-bang', 'PID', 'MPC1', 'MPC1 adaptive', 'open loop', 'feeding table']
    """
    from .controllers import MPC1, PID, AdaptiveMPC1, BangBang, FeedingTable, OpenLoop, QLearning

    distribution = _distribution(distribution)
    if agents is not None and not (isinstance(agents, dict) and set(agents) <= set(DISTRIBUTIONS)
                                   and all(isinstance(a, QLearning) for a in agents.values())):
        raise ValueError(f"agents must be None or a dict of distribution {DISTRIBUTIONS} -> trained QLearning "
                         f"(train_agents'), got {agents!r:.80}")
    out = {"bang-bang": BangBang(), "PID": PID(anti_windup="clamping"), "MPC1": MPC1(solver="newton"),
           "MPC1 adaptive": AdaptiveMPC1(), "open loop": OpenLoop(1.0), "feeding table": FeedingTable()}
    agents = agents or {}
    if "nominal" in agents:
        out["Q-learning"] = agents["nominal"]
    # on the nominal plant: the agent randomised over the calibration's plants (what DR costs there)
    dr = "calibration" if distribution == "nominal" else distribution
    if dr in agents:
        out["Q-learning DR"] = agents[dr]
    return out


CONTROLLERS = ("bang-bang", "PID", "MPC1", "MPC1 adaptive", "Q-learning", "Q-learning DR", "MPC2", "open loop",
               "feeding table")
#: The feedback controllers: what the open loop and the feeding table are measured against.
FEEDBACK = ("bang-bang", "PID", "MPC1", "MPC1 adaptive", "Q-learning", "Q-learning DR", "MPC2")


def _run_seed(seed: int, distribution: str) -> int:
    return 3 * seed + DISTRIBUTIONS.index(distribution)


#: The controllers that use a water forecast: only they meet the perfect and persistence forecasts
#: (the others see the same water whatever the forecast, so their seasons there are the seasonal one's).
FORECASTERS = ("MPC1", "MPC1 adaptive", "MPC2")


def setting_controllers(setting: Setting, controllers: dict) -> dict:
    """The controllers of ``controllers`` that meet ``setting``: all, except that a forecast other than the seasonal one is met only by :data:`FORECASTERS`.

    A controller without a water forecast sees the same water, weighing and plant whatever
    the forecast, so its season under the perfect or persistence forecast is its seasonal
    one, bit for bit (``tests/test_robustness.py`` checks it); running it again would
    only cost time.

    Parameters
    ----------
    setting : Setting
        The setting.
    controllers : dict
        Label (str) -> controller.

    Examples
    --------
    >>> sets = settings("calibration")
    >>> [list(setting_controllers(s, study_controllers("calibration"))) for s in sets][-1]
    ['MPC1', 'MPC1 adaptive']
    """
    if not isinstance(setting, Setting):
        raise ValueError(f"setting must be a fishlib.sweep.Setting, got {type(setting).__name__}")
    if not isinstance(controllers, dict) or not all(
            isinstance(k, str) and callable(getattr(c, "make_step", None)) for k, c in controllers.items()):
        raise ValueError(f"controllers must be a dict of label (str) -> controller, got {controllers!r:.80}")
    if setting.water is None or setting.forecast == "seasonal":
        return dict(controllers)
    return {k: c for k, c in controllers.items() if k in FORECASTERS}


def run_distribution(scenario, distribution: str, plants_: list, controllers: dict, seed: int = 0,
                     **kw) -> list[pd.DataFrame]:
    """Every setting of ``distribution`` on ``plants_``, each its own ``run_study`` with the distribution's seed.

    One table per setting (column ``distribution`` added): a plant meets the same draws in
    every setting, so the three forecasts meet identical water. ``kw`` goes to
    :func:`fishlib.sweep.run_study` (``client``, ``workers``, ``progress``).

    Parameters
    ----------
    scenario : Scenario
        The study's scenario (:func:`study_scenario`).
    distribution : str
        One of :data:`DISTRIBUTIONS`: which settings, and the seed's offset.
    plants_ : list of Params
        The plants (:func:`plants`).
    controllers : dict
        Label -> controller; each setting keeps :func:`setting_controllers`' share.
    seed : int
        The study's seed (>= 0).
    **kw
        Passed to :func:`fishlib.sweep.run_study`.

    Examples
    --------
    >>> from fishlib.controllers import BangBang
    >>> sc = study_scenario(days=20)
    >>> frames = run_distribution(sc, "box", plants("box", 1), {"bang-bang": BangBang()}, progress=False)
    >>> [f["setting"].iloc[0] for f in frames]
    ['model error', 'box + noisy weighing', 'box + cohort weighing']
    """
    distribution = _distribution(distribution)
    seed = check_int("seed", seed, 0)
    if isinstance(plants_, (str, bytes)) or not isinstance(plants_, (list, tuple)) or not plants_ \
            or not all(isinstance(p, Params) for p in plants_):
        raise ValueError(f"plants_ must be a non-empty list of fishlib Params, got {plants_!r:.80}")
    out = []
    for st in settings(distribution):
        ctrls = setting_controllers(st, controllers)
        if ctrls:
            df = run_study(scenario, plants_, ctrls, [st], seed=_run_seed(seed, distribution), **kw)
            out.append(df.assign(distribution=distribution))
    return out


def run_robustness(n_plants: int = 300, mpc2_plants: int | None = None, seed: int = 0, episodes: int = 4096,
                   client=None, workers=None, progress: bool = True, days: int | None = None) -> tuple[pd.DataFrame, dict]:
    """Run the whole study; returns (table, info).

    The table is :func:`fishlib.sweep.run_study`'s, one row per (distribution, plant,
    setting, controller), with a first column ``distribution``. Every setting of a
    distribution runs as its own ``run_study`` with the distribution's seed, so a plant meets
    the same draws (water, weighing, deaths) in every setting: the three forecast settings
    meet identical water, and the settings are paired too. ``mpc2_plants`` (default
    ``min(MPC2_PLANTS, n_plants)``) is how many plants of each setting MPC2 meets (the first
    ones, with the same seeds as the full sweep). ``info`` holds the timings (``train_s``,
    ``sweep_s``, ``mpc2_s``) and the configuration. ``client``/``workers`` go to ``run_study``
    (Dask or local processes). ``days`` shortens the season (:func:`study_scenario`);
    :func:`check_rows` must then be given the same ``days``.
    """
    n_plants = check_int("n_plants", n_plants, 1)
    mpc2_plants = min(MPC2_PLANTS, n_plants) if mpc2_plants is None else check_int("mpc2_plants", mpc2_plants, 0,
                                                                                   n_plants)
    seed = check_int("seed", seed, 0)
    from .controllers import MPC2

    sc = study_scenario(days)
    t0 = time.perf_counter()
    agents = train_agents(sc, seed=seed, episodes=episodes, progress=progress)
    info = {"train_s": time.perf_counter() - t0, "n_plants": n_plants, "mpc2_plants": mpc2_plants, "seed": seed,
            "episodes": episodes, "days": sc.n_days, "reference": "reachable", "fish": "Params.calibrated()"}
    frames = []
    t0 = time.perf_counter()
    kw = dict(client=client, workers=workers, progress=progress)
    for d in DISTRIBUTIONS:
        ps = plants(d, n_plants, seed)
        frames += run_distribution(sc, d, ps, study_controllers(d, agents), seed, **kw)
    info["sweep_s"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    for d in DISTRIBUTIONS:
        ps = plants(d, n_plants, seed)[:mpc2_plants]   # the same (plant, setting) seeds as the full sweep
        if ps:
            frames += run_distribution(sc, d, ps, {"MPC2": MPC2()}, seed, **kw)
    info["mpc2_s"] = time.perf_counter() - t0
    out = pd.concat(frames, ignore_index=True)
    out = out[["distribution"] + [c for c in out.columns if c != "distribution"]]
    order = {c: i for i, c in enumerate(CONTROLLERS)}
    set_order = {st.name: i for d in DISTRIBUTIONS for i, st in enumerate(settings(d))}
    out = out.sort_values(["distribution", "setting", "plant", "controller"],
                          key=lambda s: s.map(order) if s.name == "controller" else
                          (s.map({d: i for i, d in enumerate(DISTRIBUTIONS)}) if s.name == "distribution" else
                           (s.map(set_order) if s.name == "setting" else s)),
                          kind="stable").reset_index(drop=True)
    return out, info


def check_rows(df: pd.DataFrame, rows, seed: int = 0, agents: dict | None = None,
               days: int | None = None, rtol: float = CHECK_RTOL) -> pd.DataFrame:
    """Recompute rows of a committed study with today's fishlib; one row per checked row.

    ``rows`` are index labels of ``df``. A Q-learning row needs its trained agent in
    ``agents`` (keys as :func:`train_agents`'s). Returns columns distribution, plant,
    setting, controller, stored_rmse_pct, recomputed_rmse_pct, max_rel_diff and equal:
    every result column the study holds, except the wall-clock ones, agrees (a study from before
    food was counted in grams of feed has no feed_g, and its fcr is today's fcr_paper), counts exactly and reals within
    ``rtol`` (relative). The study was computed on one CPU; on another (other SIMD kernels,
    another BLAS) the same code differs in the last bits: 4e-11 at most over the chapter's
    rows with numpy's SIMD off and OpenBLAS's Nehalem kernels (``make portable``), hence the
    default 1e-8, far below any difference a change of the code makes.

    Examples
    --------
    The committed study's first row (bang-bang on the nominal plant, model error), again:

    >>> study = pd.read_parquet(STUDY_PATH)
    >>> checked = check_rows(study, [0])
    >>> checked[["controller", "setting", "stored_rmse_pct", "equal"]].round(2).to_dict("records")
    [{'controller': 'bang-bang', 'setting': 'model error', 'stored_rmse_pct': 1.03, 'equal': True}]
    """
    from .controllers import MPC2
    from .sweep import RESULT_KEYS

    if not isinstance(df, pd.DataFrame):
        raise ValueError(f"df must be a pandas DataFrame (a study table), got {type(df).__name__}")
    if isinstance(rows, (str, bytes)) or not hasattr(rows, "__iter__"):
        raise ValueError(f"rows must be a non-empty sequence of row labels of df, got {rows!r:.80}")
    rows = list(rows)
    unknown = [ix for ix in rows if not (isinstance(ix, (int, np.integer)) and not isinstance(ix, bool)
                                         and ix in df.index)]
    if not rows or unknown:
        raise ValueError(f"rows must be a non-empty sequence of row labels of df (integers in its index), "
                         f"got {rows!r:.80}")
    seed = check_int("seed", seed, 0)
    rtol = check_real("rtol", rtol, 0.0, 1e-2)
    sc = study_scenario(days)
    out = []
    for ix in rows:
        r = df.loc[ix]
        d, ctrl_label, setting_name, i = r["distribution"], r["controller"], r["setting"], int(r["plant"])
        sets = settings(d)
        s = [k for k, st in enumerate(sets) if st.name == setting_name]
        if not s:
            raise ValueError(f"row {ix}: unknown setting {setting_name!r} for distribution {d!r}")
        s = s[0]
        n_total = int(df.loc[df["distribution"] == d, "plant"].max()) + 1
        plant = plants(d, n_total, seed)[i]
        known = {"MPC2": MPC2(), **study_controllers(d, agents)}
        if ctrl_label not in known:
            raise ValueError(f"row {ix}: controller {ctrl_label!r} cannot be rebuilt (a Q-learning row needs its "
                             "trained agent in agents=)")
        ctrl = known[ctrl_label]
        # every setting ran as its own run_study with the distribution's seed (run_robustness)
        ss = np.random.SeedSequence(_run_seed(seed, d)).spawn(n_total)[i]
        res = run_cell(sc, plant, sets[s], ctrl, ss)
        keys = [k for k in RESULT_KEYS if k not in TIMING_COLUMNS and k in r.index]
        legacy = "fcr_paper" not in r.index   # a study from before feed in grams: its fcr is R f w food
        equal, worst = True, 0.0
        for k in keys:
            a, b = res["fcr_paper" if legacy and k == "fcr" else k], r[k]
            if isinstance(a, (float, np.floating)) or isinstance(b, (float, np.floating)):
                a, b = float(a), float(b)
                same_nan = math.isnan(a) and math.isnan(b)
                if not same_nan:
                    rel = abs(a - b) / max(abs(b), 1e-300) if a != b else 0.0
                    worst = max(worst, rel)
                    equal = equal and math.isclose(a, b, rel_tol=rtol, abs_tol=0.0)
            else:
                equal = equal and a == b
        out.append({"distribution": d, "plant": i, "setting": setting_name, "controller": ctrl_label,
                    "stored_rmse_pct": float(r["rmse_pct"]), "recomputed_rmse_pct": float(res["rmse_pct"]),
                    "max_rel_diff": worst, "equal": bool(equal)})
    return pd.DataFrame(out)


# --- summaries --------------------------------------------------------------------------------

_ROW_KEYS = ("distribution", "plant", "setting", "controller")


def _check_study(df, metrics, who: str, baseline: str | None = None) -> tuple:
    """The metrics as a tuple, once ``df`` is a study table with each season once and finite metrics."""
    if not isinstance(df, pd.DataFrame):
        raise TypeError(f"{who}: df must be a pandas DataFrame (a study table), got {type(df).__name__}")
    if isinstance(metrics, str) or not isinstance(metrics, (tuple, list)) or not metrics \
            or not all(isinstance(m, str) for m in metrics):
        raise ValueError(f"{who}: metrics must be a non-empty sequence of column names, got {metrics!r}")
    metrics = tuple(metrics)
    missing = [c for c in _ROW_KEYS if c not in df.columns]
    if not missing and baseline is not None and not (df["controller"] == baseline).any():
        raise ValueError(f"baseline {baseline!r} is not among the controllers {sorted(df['controller'].unique())}")
    missing += [c for c in metrics if c not in df.columns]
    if missing:
        raise ValueError(f"{who}: the study table lacks the columns {missing}; it has {list(df.columns)}")
    dup = df.duplicated(list(_ROW_KEYS), keep=False)
    if dup.any():
        examples = df.loc[dup, list(_ROW_KEYS)].drop_duplicates().head(3).to_dict("records")
        raise ValueError(f"{who}: {int(dup.sum())} rows repeat a (distribution, plant, setting, controller): "
                         f"seasons appear more than once, e.g. {examples}; each must count once (drop the copies)")
    for m in metrics:
        try:
            x = df[m].to_numpy(dtype=float)
        except (TypeError, ValueError):
            raise ValueError(f"{who}: metric {m!r} must be numbers, got dtype {df[m].dtype}") from None
        bad = ~np.isfinite(x)
        if bad.any():
            # a median or mean over the other seasons would hide these ones: refuse, do not drop
            r = df.loc[bad].iloc[0]
            raise ValueError(f"{who}: {m} is not a finite number in {int(bad.sum())} row(s), e.g. plant "
                             f"{r['plant']} of {(r['distribution'], r['setting'], r['controller'])}; drop or fix "
                             "those seasons explicitly first")
    return metrics


def summary_table(df: pd.DataFrame, metrics=METRICS, lo: float = 5.0, hi: float = 95.0) -> pd.DataFrame:
    """Median with the ``lo``-``hi`` percentile range per (distribution, setting, controller).

    Returns numeric columns ``<metric>_median``, ``<metric>_p5`` and ``<metric>_p95`` (named
    after ``lo`` and ``hi``) and ``n`` (seasons). ``df`` must have the columns distribution,
    plant, setting, controller and ``metrics``, each season once, and finite metrics: a
    missing column, a repeated season or a NaN raises ValueError naming it (a NaN season
    left out would move the median without a trace; drop such rows explicitly).

    Examples
    --------
    >>> df = pd.DataFrame({"distribution": "box", "plant": [0, 1, 2, 0, 1, 2], "setting": "model error",
    ...                    "controller": ["bang-bang"] * 3 + ["PID"] * 3,
    ...                    "rmse_pct": [10.0, 12.0, 14.0, 11.0, 15.0, 16.0]})
    >>> summary_table(df, metrics=("rmse_pct",))[["controller", "n", "rmse_pct_median", "rmse_pct_p5"]]
      controller  n  rmse_pct_median  rmse_pct_p5
    0  bang-bang  3             12.0         10.2
    1        PID  3             15.0         11.4
    """
    metrics = _check_study(df, metrics, "summary_table")
    lo, hi = check_real("lo", lo, 0.0, 100.0), check_real("hi", hi, 0.0, 100.0)
    keys = ["distribution", "setting", "controller"]
    rows = []
    for k, g in df.groupby(keys, sort=False):
        row = dict(zip(keys, k), n=len(g))
        for m in metrics:
            x = g[m].to_numpy(float)
            row[f"{m}_median"] = float(np.median(x))
            row[f"{m}_p{lo:g}"] = float(np.percentile(x, lo))
            row[f"{m}_p{hi:g}"] = float(np.percentile(x, hi))
        rows.append(row)
    return pd.DataFrame(rows)


def formatted_summary(summary: pd.DataFrame, metrics=METRICS, digits=None) -> pd.DataFrame:
    """:func:`summary_table` as 'median [p5, p95]' strings, one column per metric.

    Examples
    --------
    >>> df = pd.DataFrame({"distribution": "box", "plant": [0, 1, 2, 0, 1, 2], "setting": "model error",
    ...                    "controller": ["bang-bang"] * 3 + ["PID"] * 3,
    ...                    "rmse_pct": [10.0, 12.0, 14.0, 11.0, 15.0, 16.0]})
    >>> formatted_summary(summary_table(df, metrics=("rmse_pct",)), metrics=("rmse_pct",))["RMSE (%)"].tolist()
    ['12.00 [10.20, 13.80]', '15.00 [11.40, 15.90]']
    """
    if not isinstance(summary, pd.DataFrame):
        raise TypeError(f"summary must be a pandas DataFrame (summary_table's), got {type(summary).__name__}")
    if isinstance(metrics, str) or not isinstance(metrics, (tuple, list)) or not metrics \
            or not all(isinstance(m, str) for m in metrics):
        raise ValueError(f"metrics must be a non-empty sequence of metric names, got {metrics!r}")
    if digits is not None and not (isinstance(digits, dict) and all(
            isinstance(d, int) and not isinstance(d, bool) and 0 <= d <= 17 for d in digits.values())):
        raise ValueError(f"digits must be None or a dict of metric -> decimals in [0, 17], got {digits!r}")
    need = ["distribution", "setting", "controller", "n"] + [f"{m}_{s}" for m in metrics for s in ("median", "p5", "p95")]
    missing = [c for c in need if c not in summary.columns]
    if missing:
        raise ValueError(f"summary lacks the columns {missing} (summary_table's, with lo=5 and hi=95); metrics "
                         f"must name its metrics, got {metrics!r}")
    digits = digits or {"rmse_pct": 2, "food_g": 0, "fcr": 2, "deaths": 0, "final_biomass_g": 0}
    out = summary[["distribution", "setting", "controller", "n"]].copy()
    for m in metrics:
        d = digits.get(m, 2)
        out[METRIC_LABELS.get(m, m)] = [f"{a:.{d}f} [{b:.{d}f}, {c:.{d}f}]" for a, b, c in
                                        zip(summary[f"{m}_median"], summary[f"{m}_p5"], summary[f"{m}_p95"])]
    return out


def bootstrap_ci(x, n_boot: int = 2000, level: float = 0.95, seed: int = 0, stat=np.mean) -> tuple[float, float, float]:
    """(statistic, low, high): a percentile bootstrap confidence interval of ``stat(x)``.

    ``n_boot`` resamples of ``x`` with replacement, drawn with ``np.random.default_rng(seed)``.

    Examples
    --------
    >>> bootstrap_ci([1.0, 2.0, 3.0, 4.0], n_boot=1000)
    (2.5, 1.5, 3.5)
    """
    try:
        x = np.asarray(x, float)
    except (TypeError, ValueError):
        raise ValueError(f"x must be at least 2 finite numbers, got {x!r:.80}") from None
    if x.ndim != 1 or x.size < 2 or not np.isfinite(x).all():
        raise ValueError(f"x must be at least 2 finite numbers, got shape {x.shape}")
    if not callable(stat):
        raise ValueError(f"stat must be a callable statistic taking axis= (e.g. np.mean), got {stat!r}")
    n_boot = check_int("n_boot", n_boot, 10)
    level = check_real("level", level, 0.0, 1.0, lo_open=True, hi_open=True)
    rng = np.random.default_rng(check_int("seed", seed, 0))
    idx = rng.integers(0, x.size, size=(n_boot, x.size))
    boots = stat(x[idx], axis=1)
    a = 100.0 * (1.0 - level) / 2.0
    return float(stat(x)), float(np.percentile(boots, a)), float(np.percentile(boots, 100.0 - a))


def paired_differences(df: pd.DataFrame, metrics=METRICS, baseline: str = BASELINE, n_boot: int = 2000,
                       level: float = 0.95, seed: int = 0) -> pd.DataFrame:
    """Mean paired difference (controller - ``baseline``) with a bootstrap CI, per group and metric.

    Pairs are the same (distribution, plant, setting): the same plant and noise draws. The
    resampling unit is the plant; every group is resampled with ``seed``. Columns:
    distribution, setting, controller, metric, n (pairs), mean_diff, ci_lo, ci_hi,
    baseline_mean (the baseline's mean over the same plants), rel_diff_pct (mean_diff over
    baseline_mean). ``df`` is checked as in :func:`summary_table`: a season repeated would
    be paired twice, so repeats are refused.

    Examples
    --------
    Three plants: PID tracks 1, 3 and 2 RMSE points worse than bang-bang on them.

    >>> df = pd.DataFrame({"distribution": "box", "plant": [0, 1, 2, 0, 1, 2], "setting": "model error",
    ...                    "controller": ["bang-bang"] * 3 + ["PID"] * 3,
    ...                    "rmse_pct": [10.0, 12.0, 14.0, 11.0, 15.0, 16.0]})
    >>> d = paired_differences(df, metrics=("rmse_pct",), n_boot=1000)
    >>> d[["controller", "n", "mean_diff", "ci_lo", "ci_hi", "baseline_mean"]].to_dict("records")
    [{'controller': 'PID', 'n': 3, 'mean_diff': 2.0, 'ci_lo': 1.0, 'ci_hi': 3.0, 'baseline_mean': 12.0}]
    """
    metrics = _check_study(df, metrics, "paired_differences", baseline)
    keys = ["distribution", "plant", "setting"]
    base = df[df["controller"] == baseline]
    rows = []
    for (d, s, c), g in df[df["controller"] != baseline].groupby(["distribution", "setting", "controller"],
                                                                  sort=False):
        m = g.merge(base, on=keys, suffixes=("", "_b"))
        for metric in metrics:
            diff = (m[metric] - m[f"{metric}_b"]).to_numpy(float)
            bmean = float(m[f"{metric}_b"].mean())
            if diff.size >= 2:
                est, lo, hi = bootstrap_ci(diff, n_boot, level, seed)
            else:
                est, lo, hi = float(diff.mean()), np.nan, np.nan
            rows.append({"distribution": d, "setting": s, "controller": c, "metric": metric, "n": int(diff.size),
                         "mean_diff": est, "ci_lo": lo, "ci_hi": hi, "baseline_mean": bmean,
                         "rel_diff_pct": 100.0 * est / bmean if bmean else np.nan})
    return pd.DataFrame(rows)


def spike_scenario(days: int | None = None):
    """Case 3 (the UIA spike) on the study's fish, goal and number of fish: the Q-learning generalisation test's.

    Parameters
    ----------
    days : int, optional
        Keep the season's first days only (default: the whole season).

    Examples
    --------
    >>> sc = spike_scenario()
    >>> sc.name, sc.n_fish, sc.params == study_scenario().params
    ('Case 3', 10, True)
    """
    from .results import calibrated_water
    from .scenarios import case

    params = Params.calibrated()
    sc = case(3, n_fish=10, water=calibrated_water(params), params=params, reference="reachable")
    return sc if days is None else sc.first_days(days)


def generalisation_test(episodes: int = 4096, seed: int = 0, progress: bool = True) -> pd.DataFrame:
    """Q-learning on Case 3: trained on Case 1 alone (a generalisation test) and on both Cases (tested where trained).

    One row per agent: the :func:`fishlib.controllers.qlearning.generalisation` dict of its
    Case 3 season (``unvisited_fraction``: the share of test days spent in states the
    training never reached; ``rmse_pct``, ``food_g``), with column ``agent``.

    Parameters
    ----------
    episodes : int
        Training episodes of each agent (>= 1).
    seed : int
        Training seed (>= 0).
    progress : bool
        Show the training's progress bars.

    Examples
    --------
    >>> t = generalisation_test(episodes=16, progress=False)  # doctest: +SKIP
    """
    from .controllers import QLearning
    from .controllers.qlearning import generalisation
    from .results import trained_agent

    episodes, seed = check_int("episodes", episodes, 1), check_int("seed", seed, 0)
    c1, c3 = study_scenario(), spike_scenario()
    one = trained_agent(c1, episodes, seed, progress)
    both = QLearning().train([c1, c3], episodes=episodes, seed=seed, progress=progress)
    rows = [dict(agent="trained on Case 1", **generalisation(one, c3)),
            dict(agent="trained on Cases 1 and 3", **generalisation(both, c3))]
    return pd.DataFrame(rows)


def setting_differences(df: pd.DataFrame, setting: str, against: str, metrics=("rmse_pct",), n_boot: int = 2000,
                        level: float = 0.95, seed: int = 0) -> pd.DataFrame:
    """Mean paired difference ``setting`` minus ``against`` per (distribution, controller), with a bootstrap CI.

    Every setting of a distribution ran with the same seeds (:func:`run_robustness`), so a
    plant meets the same draws in both: the pairs are the plants. Columns: distribution,
    controller, metric, n, mean_diff, ci_lo, ci_hi, against_mean. ``df`` is checked as in
    :func:`summary_table`.

    Parameters
    ----------
    df : DataFrame
        A study table.
    setting, against : str
        The two settings compared (``setting`` minus ``against``).
    metrics : sequence of str
        The columns compared.
    n_boot : int
        Bootstrap resamples.
    level : float
        Confidence level of the interval, in (0, 1).
    seed : int
        Seed of the bootstrap.

    Examples
    --------
    >>> df = pd.DataFrame({"distribution": "box", "plant": [0, 1, 2] * 2, "controller": "A",
    ...                    "setting": ["exact"] * 3 + ["weighed"] * 3, "rmse_pct": [1.0, 2.0, 3.0, 2.0, 4.0, 6.0]})
    >>> setting_differences(df, "weighed", "exact", n_boot=1000)[["controller", "n", "mean_diff", "against_mean"]]
      controller  n  mean_diff  against_mean
    0          A  3        2.0           2.0
    """
    metrics = _check_study(df, metrics, "setting_differences")
    for name, value in (("setting", setting), ("against", against)):
        if not isinstance(value, str) or not (df["setting"] == value).any():
            raise ValueError(f"{name} must be one of the study's settings {sorted(df['setting'].unique())}, "
                             f"got {value!r}")
    keys = ["distribution", "plant", "controller"]
    a, b = df[df["setting"] == setting], df[df["setting"] == against]
    m = a.merge(b, on=keys, suffixes=("", "_b"))
    rows = []
    for (d, c), g in m.groupby(["distribution", "controller"], sort=False):
        for metric in metrics:
            diff = (g[metric] - g[f"{metric}_b"]).to_numpy(float)
            if diff.size >= 2:
                est, lo, hi = bootstrap_ci(diff, n_boot, level, seed)
            else:
                est, lo, hi = float(diff.mean()), np.nan, np.nan
            rows.append({"distribution": d, "controller": c, "metric": metric, "n": int(diff.size), "mean_diff": est,
                         "ci_lo": lo, "ci_hi": hi, "against_mean": float(g[f"{metric}_b"].mean())})
    return pd.DataFrame(rows)


def best_feedback(df: pd.DataFrame, distribution: str, setting: str, metric: str = "rmse_pct",
                  exclude=("MPC2",)) -> str:
    """The feedback controller (:data:`FEEDBACK`) with the lowest mean ``metric`` in one cell of the study.

    MPC2 is left out by default: it meets only the first :data:`MPC2_PLANTS` plants, so its
    mean is over other plants than the rest's.

    Parameters
    ----------
    df : DataFrame
        A study table (:func:`run_robustness`'s columns).
    distribution, setting : str
        The cell of the study.
    metric : str
        The column ranked (lowest mean wins).
    exclude : collection of str
        Controllers left out (default MPC2).

    Examples
    --------
    >>> df = pd.DataFrame({"distribution": "box", "plant": [0, 0, 0], "setting": "model error",
    ...                    "controller": ["bang-bang", "PID", "open loop"], "rmse_pct": [2.0, 1.0, 0.5]})
    >>> best_feedback(df, "box", "model error")
    'PID'
    """
    if not isinstance(metric, str):
        raise ValueError(f"metric must be a column name (a string), got {metric!r}")
    if isinstance(df, pd.DataFrame) and metric not in df.columns:
        raise ValueError(f"metric must be a column of the study, got {metric!r}; it has {list(df.columns)}")
    if isinstance(exclude, (str, bytes)) or not isinstance(exclude, (tuple, list, set, frozenset)) \
            or not all(isinstance(c, str) for c in exclude):
        raise ValueError(f"exclude must be a collection of controller labels (strings), got {exclude!r}")
    _check_study(df, (metric,), "best_feedback")
    sub = df[(df["distribution"] == distribution) & (df["setting"] == setting)
             & df["controller"].isin([c for c in FEEDBACK if c not in exclude])]
    if sub.empty:
        raise ValueError(f"no feedback controller in distribution {distribution!r}, setting {setting!r}")
    return str(sub.groupby("controller")[metric].mean().idxmin())


def headlines(study: pd.DataFrame, n_boot: int = 2000, seed: int = 0, goal_final_g: float | None = None) -> dict:
    """The numbers the robustness chapter states, each a paired comparison on the committed ``study``.

    Keys (all floats or strings; differences in RMSE points unless named ``_pct``):

    * ``best_<cell>`` and ``open_minus_best_<cell>`` (+ ``_lo``/``_hi``): the best feedback
      controller and the open loop's paired excess over it, for the calibration's model error
      (``me``), noisy weighing (``nw``) and seasonal water (``vw``), and the box (``box``);
    * ``table_minus_open``: the feeding table's mean RMSE minus the open loop's (model error);
    * ``fb_rmse_lo_me``/``fb_rmse_hi_me``: the range of the feeding feedback controllers' mean
      RMSE under model error; ``mpc1_vs_bb_me`` and ``mpc1_feed_vs_bb_me`` (grams of feed per
      fish), MPC1 against bang-bang there, and ``bb_feed_me``;
    * ``box_unreachable_pct``: the share of box plants that end below the goal's last weight
      (``goal_final_g``, default :func:`study_scenario`'s) even at the full ration;
    * ``weigh_<controller>``: noisy weighing minus model error, per controller (calibration);
    * ``mpc1_vs_bb_nw``: MPC1 minus bang-bang under noisy weighing (+ CI);
    * ``fc_perfect_<c>`` and ``fc_persist_<c>``: the perfect and persistence forecasts minus the
      seasonal one, for MPC1 and MPC1 adaptive (+ CI);
    * ``water_<controller>``: seasonal water minus model error;
    * ``adaptive_vs_mpc1_box``: MPC1 adaptive minus MPC1 on the box plants (+ CI);
    * ``cohort_minus_noisy_<controller>``: box cohort weighing minus box noisy weighing;
    * ``mpc2_vs_bb_<cell>``, ``mpc2_energy_kwh``, ``mpc2_exchange_m3``, ``mpc2_fcr``,
      ``bb_fcr``: MPC2 on its subset, paired with bang-bang on the same plants.

    Parameters
    ----------
    study : DataFrame
        The committed study (:func:`run_robustness`'s table).
    n_boot : int
        Bootstrap resamples of every interval.
    seed : int
        Seed of the bootstrap.
    goal_final_g : float, optional
        The goal's last weight (g) for ``box_unreachable_pct``.

    Examples
    --------
    >>> h = headlines(load_committed())   # doctest: +SKIP
    """
    out = {}
    cal = "calibration"
    pdiff_cache = {}

    def pair(d, setting, c, base, metric="rmse_pct"):
        key = (d, setting, base)
        if key not in pdiff_cache:
            sub = study[(study.distribution == d) & (study.setting == setting)]
            pdiff_cache[key] = paired_differences(sub, metrics=("rmse_pct", "feed_g", "fcr"), baseline=base,
                                                  n_boot=n_boot, seed=seed)
        t = pdiff_cache[key]
        r = t[(t.controller == c) & (t.metric == metric)].iloc[0]
        return float(r.mean_diff), float(r.ci_lo), float(r.ci_hi)

    def put(name, triple):
        out[name], out[name + "_lo"], out[name + "_hi"] = triple

    cells = {"me": (cal, "model error"), "nw": (cal, "noisy weighing"), "vw": (cal, "water, seasonal forecast"),
             "box": ("box", "model error"), "boxnw": ("box", "box + noisy weighing")}
    for k, (d, st) in cells.items():
        best = best_feedback(study, d, st)
        out[f"best_{k}"] = best
        put(f"open_minus_best_{k}", pair(d, st, "open loop", best))
        out[f"best_rmse_{k}"] = float(study[(study.distribution == d) & (study.setting == st)
                                            & (study.controller == best)]["rmse_pct"].mean())
        out[f"open_rmse_{k}"] = float(study[(study.distribution == d) & (study.setting == st)
                                            & (study.controller == "open loop")]["rmse_pct"].mean())
    me = study[(study.distribution == cal) & (study.setting == "model error")]
    fb = me[me.controller.isin([c for c in FEEDBACK if c != "MPC2"])].groupby("controller")["rmse_pct"].mean()
    out["fb_rmse_lo_me"], out["fb_rmse_hi_me"] = float(fb.min()), float(fb.max())
    put("mpc1_vs_bb_me", pair(cal, "model error", "MPC1", "bang-bang"))
    put("mpc1_feed_vs_bb_me", pair(cal, "model error", "MPC1", "bang-bang", "feed_g"))
    out["bb_feed_me"] = float(me[me.controller == "bang-bang"]["feed_g"].mean())
    goal = study_scenario().reference[-1] if goal_final_g is None else check_real("goal_final_g", goal_final_g, 0.0,
                                                                                   lo_open=True)
    ol = study[(study.distribution == "box") & (study.setting == "model error") & (study.controller == "open loop")]
    out["box_unreachable_pct"] = float(100 * (ol["final_weight_g"] < goal).mean())
    out["table_minus_open"] = float(me[me.controller == "feeding table"]["rmse_pct"].mean()
                                    - me[me.controller == "open loop"]["rmse_pct"].mean())
    out["open_overshoot_pct"] = float(100 * (me[me.controller == "open loop"]["final_weight_g"].mean()
                                             / me[me.controller == "bang-bang"]["final_weight_g"].mean() - 1))
    cal_df = study[(study.distribution == cal) & (study.controller != "MPC2")]
    for st, tag in (("noisy weighing", "weigh"), ("water, seasonal forecast", "water")):
        t = setting_differences(cal_df, st, "model error", n_boot=n_boot, seed=seed)
        for _, r in t.iterrows():
            out[f"{tag}_{r.controller}"] = float(r.mean_diff)
    put("mpc1_vs_bb_nw", pair(cal, "noisy weighing", "MPC1", "bang-bang"))
    put("adaptive_vs_bb_nw", pair(cal, "noisy weighing", "MPC1 adaptive", "bang-bang"))
    fc = study[(study.distribution == cal) & study.controller.isin(["MPC1", "MPC1 adaptive"])]
    for other, tag in (("water, perfect forecast", "fc_perfect"), ("water, persistence forecast", "fc_persist")):
        t = setting_differences(fc, other, "water, seasonal forecast", n_boot=n_boot, seed=seed)
        for _, r in t.iterrows():
            put(f"{tag}_{r.controller}", (float(r.mean_diff), float(r.ci_lo), float(r.ci_hi)))
    put("adaptive_vs_mpc1_box", pair("box", "model error", "MPC1 adaptive", "MPC1"))
    bx = study[(study.distribution == "box") & (study.controller != "MPC2")]
    t = setting_differences(bx, "box + cohort weighing", "box + noisy weighing", n_boot=n_boot, seed=seed)
    for _, r in t.iterrows():
        out[f"cohort_minus_noisy_{r.controller}"] = float(r.mean_diff)
    m2 = study[study.controller == "MPC2"]
    for k, (d, st) in cells.items():
        if ((m2.distribution == d) & (m2.setting == st)).any():
            put(f"mpc2_vs_bb_{k}", pair(d, st, "MPC2", "bang-bang"))
    sub = m2[(m2.distribution == cal) & (m2.setting == "water, seasonal forecast")]
    bb = study[(study.distribution == cal) & (study.setting == "water, seasonal forecast")
               & (study.controller == "bang-bang") & study.plant.isin(sub.plant)]
    out.update(mpc2_energy_kwh=float(sub["energy_kwh"].median()), mpc2_exchange_m3=float(sub["exchange_m3"].median()),
               mpc2_fcr=float(sub["fcr"].mean()), bb_fcr=float(bb["fcr"].mean()),
               mpc2_n=int(len(sub)), deaths_total=int(study["deaths"].sum()))
    return out


def headline_texts(h: dict) -> dict:
    """:func:`headlines` as the chapter prints them: one text per number, and ``<name>_ci`` per interval.

    Differences in points with a sign and 2 decimals (``"+0.12"``); intervals as
    ``"[-0.30, +0.12]"`` (a dash when the interval is undefined, fewer than 2 pairs); energy and
    water, and grams of feed, in thousands-separated whole units; percentages with 1 decimal;
    FCR and mean RMSEs with 2;
    counts as integers; names as they are. Keys are glue names: spaces and hyphens become
    underscores (``"weigh_MPC1 adaptive"`` -> ``"weigh_MPC1_adaptive"``).

    Parameters
    ----------
    h : dict
        :func:`headlines`' numbers (``<name>_lo``/``<name>_hi`` beside a name make its interval).

    Examples
    --------
    >>> headline_texts({"d": 0.1234, "d_lo": -0.3, "d_hi": 0.5, "mpc2_energy_kwh": 6003.4, "mpc2_n": 24,
    ...                 "best_me": "PID", "open_overshoot_pct": 14.72, "bb_fcr": 2.5034})
    {'d': '+0.12', 'd_ci': '[-0.30, +0.50]', 'mpc2_energy_kwh': '6,003', 'mpc2_n': '24', 'best_me': 'PID', 'open_overshoot_pct': '14.7', 'bb_fcr': '2.50'}
    """
    if not isinstance(h, dict):
        raise TypeError(f"h must be a dict (headlines'), got {type(h).__name__}")
    out = {}
    for k, v in h.items():
        if k.endswith(("_lo", "_hi")) and k[:-3] in h:
            continue
        name = k.replace(" ", "_").replace("-", "_")
        out[name] = _headline_text(k, v)
        if f"{k}_lo" in h:
            lo, hi = h[f"{k}_lo"], h[f"{k}_hi"]
            finite = np.isfinite(lo) and np.isfinite(hi)
            out[f"{name}_ci"] = interval_text(0.0, lo, hi).split(" ", 1)[1] if finite else "–"
    return out


def _is_nan(v) -> bool:
    return isinstance(v, (float, np.floating)) and math.isnan(v)


def interval_text(mean: float, lo: float, hi: float, digits: int = 2) -> str:
    """``"+0.12 [-0.30, +0.50]"``: a signed difference and its interval, zero printed unsigned.

    A value that rounds to zero at ``digits`` prints without a sign (its sign is noise); an
    undefined interval (fewer than 2 pairs: ``lo`` and ``hi`` both NaN) prints as a dash.
    ``mean`` must be a finite number; ``lo`` and ``hi`` finite numbers, or both NaN.

    Parameters
    ----------
    mean : float
        The difference.
    lo, hi : float
        Its interval (both NaN when undefined).
    digits : int
        Decimals, in [0, 10].

    Examples
    --------
    >>> interval_text(-0.0001, -0.0002, 0.0001, 3), interval_text(1.0, float("nan"), float("nan"))
    ('0.000 [0.000, 0.000]', '+1.00 (–)')
    """
    digits = check_int("digits", digits, 0, 10)
    mean = check_real("mean", mean)
    if _is_nan(lo) and _is_nan(hi):
        lo = hi = math.nan
    else:
        lo, hi = check_real("lo", lo), check_real("hi", hi)

    def one(x):
        t = f"{x:+.{digits}f}"
        return t[1:] if float(t) == 0.0 else t

    if not (np.isfinite(lo) and np.isfinite(hi)):
        return f"{one(mean)} (–)"
    return f"{one(mean)} [{one(lo)}, {one(hi)}]"


def _headline_text(k: str, v) -> str:
    if isinstance(v, str):
        return v
    if isinstance(v, (int, np.integer)) and not isinstance(v, bool):
        return f"{int(v):,}"
    if k.endswith(("_kwh", "_m3")):
        return f"{v:,.0f}"
    if k.endswith("_pct"):
        return f"{v:.1f}"
    if k.endswith("fcr") or k.startswith(("best_rmse", "open_rmse", "fb_rmse")):
        return f"{v:.2f}"
    if "feed" in k:   # grams of feed per fish
        return f"{v:+,.0f}" if "_vs_" in k else f"{v:,.0f}"
    return f"{v:+.2f}"


def main(argv=None) -> int:
    """``make study``: run the study and write data/robustness_study.parquet (+ .json with timings).

    Refuses to replace an existing ``--out`` (by default the committed study) without
    ``--overwrite``; every value is checked before the run starts.
    """
    import argparse
    import json

    from .sweep import save_study

    ap = argparse.ArgumentParser(prog="python -m fishlib.robustness", description=main.__doc__)
    ap.add_argument("--plants", type=int, default=300, help="plants per distribution and setting (>= 1)")
    ap.add_argument("--mpc2-plants", type=int, default=None,
                    help=f"plants of each calibration setting MPC2 meets, in [0, --plants] "
                         f"(default: {MPC2_PLANTS}, or --plants if fewer)")
    ap.add_argument("--episodes", type=int, default=4096, help="Q-learning training episodes (>= 1)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--dask", type=int, default=0, help="run on a Dask LocalCluster with this many workers")
    ap.add_argument("--workers", type=int, default=None, help="run on this many local processes")
    ap.add_argument("--out", default=None, help="the study's Parquet file (default: the committed "
                                                "data/robustness_study.parquet); its .json goes beside it")
    ap.add_argument("--overwrite", action="store_true", help="replace --out if it exists")
    a = ap.parse_args(argv)
    # every value checked before half an hour of work
    if a.plants < 1:
        ap.error(f"--plants must be an integer >= 1, got {a.plants}")
    if a.mpc2_plants is None:
        a.mpc2_plants = min(MPC2_PLANTS, a.plants)
    elif not 0 <= a.mpc2_plants <= a.plants:
        ap.error(f"--mpc2-plants must be an integer in [0, --plants = {a.plants}], got {a.mpc2_plants}")
    if a.episodes < 1:
        ap.error(f"--episodes must be an integer >= 1, got {a.episodes}")
    if a.seed < 0:
        ap.error(f"--seed must be an integer >= 0, got {a.seed}")
    if a.dask < 0:
        ap.error(f"--dask must be an integer >= 0 (0: no Dask), got {a.dask}")
    if a.workers is not None and a.workers < 1:
        ap.error(f"--workers must be an integer >= 1, got {a.workers}")
    if a.dask and a.workers is not None:
        ap.error("give --dask or --workers, not both")
    out = Path(a.out) if a.out is not None else STUDY_PATH
    if out.suffix == ".json":
        ap.error(f"--out names the Parquet file (its .json goes beside it), got {out}")
    if out.exists() and not a.overwrite:
        which = " (the committed study)" if a.out is None else ""
        ap.error(f"{out}{which} exists: pass --overwrite to replace it, or --out another file")
    t0 = time.perf_counter()
    if a.dask:
        from distributed import Client, LocalCluster

        with LocalCluster(n_workers=a.dask, threads_per_worker=1, processes=True) as cluster, Client(cluster) as client:
            df, info = run_robustness(a.plants, a.mpc2_plants, a.seed, a.episodes, client=client)
    else:
        df, info = run_robustness(a.plants, a.mpc2_plants, a.seed, a.episodes, workers=a.workers)
    info.update(total_s=time.perf_counter() - t0, executor=f"dask LocalCluster({a.dask})" if a.dask else
                (f"processes({a.workers})" if a.workers else "in-process"), rows=len(df))
    save_study(df, out, info=info)   # the table, its info inside, then the .json manifest
    print(json.dumps(info, indent=1))
    return 0


__all__ = ["BOX_REL", "DISTRIBUTIONS", "METRICS", "MPC2_PLANTS", "CONTROLLERS", "calibration_moments",
           "calibration_plants", "calibrated_box_plants", "plants", "plant_sampler", "study_scenario", "settings",
           "structural_noise_settings", "COHORT_GROWTH_CV",
           "train_agents", "study_controllers", "setting_controllers", "run_distribution", "FORECASTERS", "FEEDBACK",
           "joint_plant", "JOINT_DRAWN", "setting_differences", "best_feedback", "headlines", "headline_texts", "interval_text", "spike_scenario",
           "generalisation_test", "run_robustness", "check_rows", "summary_table",
           "formatted_summary", "bootstrap_ci", "paired_differences", "STUDY_PATH"]


if __name__ == "__main__":   # pragma: no cover
    raise SystemExit(main())
