"""The closed loop: one decision a day, the plant integrated over the day."""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from . import metrics
from .controllers.base import Controller, Decision, Observation
from .model import water_factors
from .params import Params
from .physiology import season_feed
from .plants import as_plant
from .scenarios import Scenario

#: The summary keys of a table row (the paper's Tables 2-3), see :meth:`Result.row`.
ROW_KEYS = ("deaths", "n_fish", "rmse_pct", "food_g")
#: Every key of a season's summary (a pond adds :data:`fishlib.sweep.POND_KEYS`): ROW_KEYS, food in grams
#: of feed (per average fish) and the stock's FCR in those units, the paper's R f w FCR, the
#: largest loss of the mean fish from its peak weight (:func:`fishlib.metrics.loss_from_peak`),
#: the final weight and biomass, failed solves and the solve time.
SUMMARY_KEYS = ROW_KEYS + ("feed_g", "fcr", "fcr_paper", "loss_from_peak", "final_weight_g", "final_biomass_g",
                           "failed_solves", "solve_time_s")


@dataclass(frozen=True, eq=False)
class Result:
    """Everything a closed-loop season produced; tables and plots only read it.

    A plain record, built by fishlib (:func:`simulate`, from inputs it has checked);
    checked where consumed: the functions that take a Result check its type.

    ``trajectory`` has one row per day (morning state, the day's decision and water, deaths
    at the day's end, solver status and time); ``summary`` the season's metrics.

    Parameters
    ----------
    scenario : Scenario
        The season run.
    controller : str
        The controller's name.
    trajectory : pandas.DataFrame
        One row per day (see above).
    summary : dict
        The season's metrics (:data:`SUMMARY_KEYS`).

    Examples
    --------
    >>> from fishlib import case, simulate
    >>> from fishlib.controllers import BangBang
    >>> simulate(case(1), BangBang())
    Result(Case 1, Bang-bang: deaths 0/10, RMSE 16.345 %, food 3500.0 g)
    """

    scenario: Scenario
    controller: str
    trajectory: pd.DataFrame
    summary: dict = field(default_factory=dict)

    def row(self, keys=None, **labels) -> dict:
        """The season as one table row: ``labels`` first, then the summary's ``keys``.

        ``keys`` defaults to :data:`ROW_KEYS` (deaths, n_fish, rmse_pct, food_g, the columns
        of the paper's Tables 2-3); the one place tables pick summary keys.

        Parameters
        ----------
        keys : sequence of str, optional
            Summary keys to keep; None: :data:`ROW_KEYS`.
        **labels
            Label columns (any name and value), placed before the metrics.

        Examples
        --------
        >>> from fishlib import case, simulate
        >>> from fishlib.controllers import BangBang
        >>> simulate(case(3), BangBang()).row(("deaths", "n_fish"), case="Case 3")
        {'case': 'Case 3', 'deaths': 1, 'n_fish': 10}
        """
        keys = ROW_KEYS if keys is None else keys
        return {**labels, **{k: self.summary[k] for k in keys}}

    def __repr__(self) -> str:
        s = self.summary
        return (f"Result({self.scenario.name}, {self.controller}: deaths {s['deaths']}/{s['n_fish']}, "
                f"RMSE {s['rmse_pct']:.3f} %, food {s['food_g']:.1f} g)")


def _as_decision(out, controller) -> Decision:
    if isinstance(out, (bool, np.bool_)):  # True is not a feeding level
        raise ValueError(f"{controller!r} returned f={out!r}; f must be a number in [0, 1], not a boolean")
    d = out if isinstance(out, Decision) else Decision(f=float(out))
    for name in ("f", "T", "DO", "UIA"):
        val = getattr(d, name)
        if isinstance(val, (bool, np.bool_)):
            raise ValueError(f"{controller!r} returned {name}={val!r}; a number is needed, not a boolean")
        if val is not None and not math.isfinite(val):
            raise ValueError(f"{controller!r} returned a non-finite {name}: {val!r}")
    if not (0.0 <= d.f <= 1.0):
        raise ValueError(f"{controller!r} returned f={d.f!r}; f must be in [0, 1]")
    return d


def simulate(scenario: Scenario, controller: Controller, params: Params | None = None, *, plant=None,
             measurement=None, water: dict | None = None, seed=0, pond=None) -> Result:
    """Run ``controller`` on ``scenario`` for the whole season and return a :class:`Result`.

    Each day: the controller observes the morning state and decides f (and, for MPC2, the
    water quality); the plant integrates the day; the day's deaths die at its end
    (floor(p k1/100) by default, :func:`fishlib.model.daily_deaths`; every fish dies once the
    mean weight falls to 1 ng, :func:`fishlib.model.step_day`). A population that dies out ends
    the season early: later rows have no fish, no food. ``params`` defaults to the
    scenario's parameters. A state that becomes non-finite raises ValueError naming the
    day and the quantity.

    The plant is not the model (issue 9), through keyword arguments that default to today's
    loop (plant = model, exact daily weight, the scenario's water):

    * ``params`` is the controller's model (``controller.setup(scenario, params)``);
    * ``plant`` is what is integrated: ``None`` (a :class:`~fishlib.plants.PopulationPlant` of
      ``params``), a ``Params`` (a population plant with other parameters), or any
      :class:`~fishlib.plants.Plant` (e.g. :class:`~fishlib.plants.IndividualFish`);
    * ``measurement``: ``None`` (the true mean weight every morning) or a
      :class:`~fishlib.measurement.Sampling`;
    * ``water``: ``None`` (the scenario's profiles) or a dict of daily ``T``, ``DO``, ``UIA``
      arrays that the plant meets and the morning observation reports; the scenario's own
      profiles then stay what the controller knows in advance (e.g. the seasonal mean);
    * ``seed`` (int or ``SeedSequence``) seeds the plant's and the measurement's draws,
      from two independent child streams.

    Water actuation (issue 20), ``pond``:

    * ``None`` (the paper's loop, ``legacy``; the reproduction's Tables 1-3): the plant meets
      the water (``water`` or the scenario's), except that a controller that returns T, DO or
      UIA (MPC2) *sets* them: its choice replaces the disturbed water.
    * a :class:`fishlib.pond.Pond`: the water is the pond's answer to actions and to the
      disturbance (``water`` or the scenario's profiles: the weather's equilibrium
      temperature, the pond's own DO and background ammonia). A controller's T, DO, UIA are
      setpoints that the pond turns into heater, aerator and exchange actions within its
      limits, expecting the disturbance of the scenario's profiles (what the controller
      knows) or yesterday's (``Pond.forecast``); the fish's respiration and the ammonia of the
      feed (eaten and uneaten) act on every controller's water. The morning observation is
      the pond's morning water. The trajectory gains the columns TAN, T_set, DO_set, UIA_set
      (NaN: none), heat_w, aeration_w, exchange_m3, and the summary ``energy_kwh``,
      ``heat_kwh``, ``aeration_kwh`` and ``exchange_m3`` (season totals).

    The trajectory's ``observed_g`` column is the weight the controller saw.

    Parameters
    ----------
    scenario : Scenario
        The season: stock, water profiles, reference.
    controller : Controller
        Any controller under the contract (:mod:`fishlib.controllers.base`).
    params : Params, optional
        The controller's model; None: the scenario's parameters.
    plant : None, Params or Plant
        What is integrated (see above); None: a population plant of ``params``.
    measurement : Sampling, optional
        How the fish are weighed; None: the true mean weight every morning.
    water : dict, optional
        Daily ``T``, ``DO``, ``UIA`` arrays the plant meets; None: the scenario's.
    seed : int or numpy.random.SeedSequence
        Seeds the plant's and the measurement's draws.
    pond : Pond, optional
        Water actuation (see above); None: the paper's loop.

    Examples
    --------
    >>> from fishlib import case
    >>> from fishlib.controllers import BangBang, Constant
    >>> simulate(case(3), BangBang()).summary["deaths"]  # the Case 3 spike kills one of 10
    1
    >>> r = simulate(case(1, n_fish=1), Constant(0.0))  # unfed, the fish does not grow
    >>> bool((r.trajectory["weight_g"].diff().dropna() <= 0).all()), r.summary["food_g"]
    (True, 0.0)
    """
    if not isinstance(scenario, Scenario):
        raise ValueError(f"scenario must be a fishlib Scenario, got {type(scenario).__name__}")
    if not (callable(getattr(controller, "setup", None)) and callable(getattr(controller, "make_step", None))):
        raise ValueError(f"controller must be a fishlib Controller (with setup and make_step), "
                         f"got {type(controller).__name__}")
    if measurement is not None and not all(callable(getattr(measurement, m, None))
                                           for m in ("is_sampling_day", "measure")):
        raise ValueError(f"measurement must be None or a fishlib.measurement.Sampling, got {type(measurement).__name__}")
    if params is not None and not isinstance(params, Params):
        raise ValueError(f"params must be a fishlib Params or None, got {type(params).__name__}")
    if pond is not None:
        from .pond import Pond

        if not isinstance(pond, Pond):
            raise ValueError(f"pond must be None or a fishlib.pond.Pond, got {type(pond).__name__}")
    p = scenario.params if params is None else params
    plant_rng, meas_rng = (np.random.default_rng(s) for s in children(_seeds(seed), 2))
    plant = as_plant(plant, p)
    wT, wDO, wUIA = _water(scenario, water)
    controller.setup(scenario, p)
    plant.reset(scenario, plant_rng)
    nd = scenario.n_days
    cols = {k: np.zeros(nd) for k in ("weight_g", "biomass_g", "f", "T", "DO", "UIA", "solve_time_s",
                                      "observed_g")}
    if pond is not None:
        profile = {k: np.asarray(getattr(scenario, k), float) for k in ("T", "DO", "UIA")}
        pw = pond.start(scenario.n_fish, {"T": wT, "DO": wDO, "UIA": wUIA}, profile)
        fish_params = getattr(plant, "params", p)
        pcols = {k: np.full(nd, np.nan) for k in POND_COLUMNS}
        energy = {"heat_kwh": 0.0, "aeration_kwh": 0.0, "exchange_m3": 0.0}
    seen, seen_index = 0.0, 0
    alive_col = np.zeros(nd, dtype=np.int64)
    deaths_col = np.zeros(nd, dtype=np.int64)
    status = np.full(nd, "ok", dtype=object)
    xi, alive = plant.biomass, plant.alive
    stocked = xi
    for i in range(nd):
        w = xi / alive if alive > 0 else 0.0
        cols["weight_g"][i], cols["biomass_g"][i], alive_col[i] = w, xi, alive
        if alive == 0:
            if pond is None:
                cols["T"][i], cols["DO"][i], cols["UIA"][i] = wT[i], wDO[i], wUIA[i]
            else:   # the empty pond goes on answering the weather
                day = pw.step(i, pw.actions_for(i, {}, 0.0, 0.0, 0.0), 0.0, 0.0, 0.0)
                cols["T"][i], cols["DO"][i], cols["UIA"][i] = day["T"], day["DO"], day["UIA"]
                _pond_row(pcols, energy, i, day, {})
            status[i] = "no fish"
            continue
        sampled = measurement is None or measurement.is_sampling_day(i)
        if sampled:
            seen = w if measurement is None else measurement.measure(i, i + 1, plant, meas_rng)
            seen_index = i
        cols["observed_g"][i] = seen
        if pond is None:
            mT, mDO, mUIA = wT[i], wDO[i], wUIA[i]
        else:
            m = pw.morning(i)
            mT, mDO, mUIA = m["T"], m["DO"], m["UIA"]
        obs = Observation(day=i + 1, index=i, weight_g=w if measurement is None else seen,
                          biomass_g=xi if measurement is None else seen * alive, alive=int(alive), T=float(mT),
                          DO=float(mDO), UIA=float(mUIA), reference_g=float(scenario.reference[i]),
                          sampled=sampled, sample_age_days=i - seen_index)
        d = _as_decision(controller.make_step(obs), controller)
        if pond is None:   # legacy: the controller's water replaces the disturbed water
            T = obs.T if d.T is None else d.T
            DO = obs.DO if d.DO is None else d.DO
            UIA = obs.UIA if d.UIA is None else d.UIA
        else:              # setpoints: the pond decides what the water becomes
            fed = d.f * p.R * xi
            wf = water_factors(obs.T, obs.DO, obs.UIA, fish_params)
            eaten = fed * float(wf.tau * wf.sigma * wf.v)
            sp = {"T": d.T, "DO": d.DO, "UIA": d.UIA}
            day = pw.step(i, pw.actions_for(i, sp, fed, eaten, xi), fed, eaten, xi)
            T, DO, UIA = day["T"], day["DO"], day["UIA"]
            _pond_row(pcols, energy, i, day, sp)
        try:
            deaths = plant.step(d.f, T, DO, UIA)
            xi, alive = plant.biomass, plant.alive
            if not math.isfinite(xi):   # a plant that does not check its own state
                raise ValueError(f"the biomass became non-finite ({xi!r})")
        except ValueError as exc:  # a non-finite state: stop, never report NaN as "alive at 0 g"
            name = getattr(controller, "name", type(controller).__name__)
            raise ValueError(f"day {i + 1} of {scenario.name} under {name}: {exc}") from None
        cols["f"][i], cols["T"][i], cols["DO"][i], cols["UIA"][i] = d.f, T, DO, UIA
        cols["solve_time_s"][i] = d.solve_time_s
        status[i] = d.status
        deaths_col[i] = deaths
    traj = pd.DataFrame({"day": scenario.days, "weight_g": cols["weight_g"], "reference_g": scenario.reference,
                         "biomass_g": cols["biomass_g"], "alive": alive_col, "f": cols["f"], "T": cols["T"],
                         "DO": cols["DO"], "UIA": cols["UIA"], "deaths": deaths_col, "status": status,
                         "solve_time_s": cols["solve_time_s"], "observed_g": cols["observed_g"]})
    if pond is not None:
        for k in POND_COLUMNS:
            traj[k] = pcols[k]
    final_w = xi / alive if alive > 0 else 0.0
    feed_fish, feed_stock = season_feed(cols["f"], cols["weight_g"], alive_col, cols["T"], cols["DO"], cols["UIA"], p)
    summary = {
        "deaths": int(scenario.n_fish - alive),
        "n_fish": int(scenario.n_fish),
        "rmse_pct": metrics.rmse_pct(traj["weight_g"], traj["reference_g"]),
        "food_g": metrics.food_g(traj["f"], traj["weight_g"], p.R),
        "feed_g": feed_fish,
        "fcr": feed_stock / (xi - stocked) if xi > stocked else float("inf"),
        "fcr_paper": metrics.fcr(traj["f"], traj["weight_g"], traj["alive"], p.R, stocked, xi),
        "loss_from_peak": metrics.loss_from_peak(cols["weight_g"]),
        "final_weight_g": float(final_w),
        "final_biomass_g": float(xi),
        "failed_solves": int(np.sum([s not in ("ok", "no fish") for s in status])),
        "solve_time_s": float(cols["solve_time_s"].sum()),
    }
    if pond is not None:
        summary.update(energy_kwh=energy["heat_kwh"] + energy["aeration_kwh"], **energy)
    return Result(scenario=scenario, controller=getattr(controller, "name", type(controller).__name__),
                  trajectory=traj, summary=summary)


#: The trajectory's extra columns with a pond (see :func:`simulate`).
POND_COLUMNS = ("TAN", "T_set", "DO_set", "UIA_set", "heat_w", "aeration_w", "exchange_m3")


def _pond_row(pcols, energy, i, day, setpoints) -> None:
    for k in ("TAN", "heat_w", "aeration_w", "exchange_m3"):
        pcols[k][i] = day[k]
    for k in ("T", "DO", "UIA"):
        if setpoints.get(k) is not None:
            pcols[f"{k}_set"][i] = setpoints[k]
    for k in energy:
        energy[k] += day[k]


def children(ss: np.random.SeedSequence, n: int) -> list:
    """The first ``n`` children of ``ss``, the same on every call (``ss.spawn`` would move on).

    Parameters
    ----------
    ss : numpy.random.SeedSequence
        The parent sequence.
    n : int
        How many children (>= 0).

    Examples
    --------
    >>> ss = np.random.SeedSequence(0)
    >>> first, again = children(ss, 2), children(ss, 2)
    >>> [c.spawn_key for c in first]
    [(0,), (1,)]
    >>> first[1].generate_state(1).tolist() == again[1].generate_state(1).tolist()
    True
    """
    if not isinstance(ss, np.random.SeedSequence):
        raise ValueError(f"ss must be a numpy SeedSequence, got {type(ss).__name__}")
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 0:
        raise ValueError(f"n must be an integer >= 0, got {n!r}")
    return [np.random.SeedSequence(ss.entropy, spawn_key=tuple(ss.spawn_key) + (k,), pool_size=ss.pool_size)
            for k in range(n)]


def _seeds(seed) -> np.random.SeedSequence:
    if isinstance(seed, np.random.SeedSequence):
        return seed
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed must be a non-negative integer or a numpy SeedSequence, got {seed!r}")
    return np.random.SeedSequence(int(seed))


def _water(scenario: Scenario, water):
    """The water the plant meets: the scenario's profiles or ``water``'s arrays, checked."""
    if water is None:
        return scenario.T, scenario.DO, scenario.UIA
    if not isinstance(water, dict) or set(water) != {"T", "DO", "UIA"}:
        raise ValueError(f"water must be None or a dict with keys T, DO, UIA, got {water!r:.80}")
    out = []
    for k in ("T", "DO", "UIA"):
        a = np.asarray(water[k], float)
        if a.shape != (scenario.n_days,) or not np.isfinite(a).all() or (k != "T" and (a < 0).any()):
            raise ValueError(f"water[{k!r}] must be {scenario.n_days} finite values"
                             f"{' >= 0' if k != 'T' else ''}, got shape {a.shape}")
        out.append(a)
    return out
