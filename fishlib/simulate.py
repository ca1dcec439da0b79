"""The closed loop: one decision a day, the plant integrated over the day."""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from . import metrics
from .controllers.base import Controller, Decision, Observation
from .model import step_day
from .params import Params
from .scenarios import Scenario


@dataclass(frozen=True, eq=False)
class Result:
    """Everything a closed-loop season produced; tables and plots only read it.

    ``trajectory`` has one row per day (morning state, the day's decision and water, deaths
    at the day's end, solver status and time); ``summary`` the season's metrics.
    """

    scenario: Scenario
    controller: str
    trajectory: pd.DataFrame
    summary: dict = field(default_factory=dict)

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


def simulate(scenario: Scenario, controller: Controller, params: Params | None = None) -> Result:
    """Run ``controller`` on ``scenario`` for the whole season and return a :class:`Result`.

    Each day: the controller observes the morning state and decides f (and, for MPC2, the
    water quality); the plant integrates the day; the day's deaths (accumulated fractional
    deaths, :func:`fishlib.model.daily_deaths`) die at its end. A population that dies out
    ends the season early: later rows have no fish, no food. ``params`` defaults to the
    scenario's parameters. A state that becomes non-finite raises ValueError naming the day.
    """
    if not isinstance(scenario, Scenario):
        raise ValueError(f"scenario must be a fishlib Scenario, got {type(scenario).__name__}")
    p = scenario.params if params is None else params
    controller.setup(scenario, p)
    nd = scenario.n_days
    cols = {k: np.zeros(nd) for k in ("weight_g", "biomass_g", "f", "T", "DO", "UIA", "solve_time_s")}
    alive_col = np.zeros(nd, dtype=np.int64)
    deaths_col = np.zeros(nd, dtype=np.int64)
    status = np.full(nd, "ok", dtype=object)
    xi, alive, carry = scenario.w0 * scenario.n_fish, scenario.n_fish, 0.0
    for i in range(nd):
        w = xi / alive if alive > 0 else 0.0
        cols["weight_g"][i], cols["biomass_g"][i], alive_col[i] = w, xi, alive
        if alive == 0:
            cols["T"][i], cols["DO"][i], cols["UIA"][i] = scenario.T[i], scenario.DO[i], scenario.UIA[i]
            status[i] = "no fish"
            continue
        obs = Observation(day=i + 1, index=i, weight_g=w, biomass_g=xi, alive=int(alive), T=float(scenario.T[i]),
                          DO=float(scenario.DO[i]), UIA=float(scenario.UIA[i]),
                          reference_g=float(scenario.reference[i]))
        d = _as_decision(controller.make_step(obs), controller)
        T = obs.T if d.T is None else d.T
        DO = obs.DO if d.DO is None else d.DO
        UIA = obs.UIA if d.UIA is None else d.UIA
        try:
            xi, alive_new, deaths, carry = step_day(xi, alive, d.f, T, DO, UIA, p, carry=carry)
        except ValueError as exc:  # a non-finite state: stop, never report NaN as "alive at 0 g"
            name = getattr(controller, "name", type(controller).__name__)
            raise ValueError(f"day {i + 1} of {scenario.name} under {name}: {exc}") from None
        xi, deaths = float(xi), int(deaths)
        alive = int(alive_new)
        cols["f"][i], cols["T"][i], cols["DO"][i], cols["UIA"][i] = d.f, T, DO, UIA
        cols["solve_time_s"][i] = d.solve_time_s
        status[i] = d.status
        deaths_col[i] = deaths
    traj = pd.DataFrame({"day": scenario.days, "weight_g": cols["weight_g"], "reference_g": scenario.reference,
                         "biomass_g": cols["biomass_g"], "alive": alive_col, "f": cols["f"], "T": cols["T"],
                         "DO": cols["DO"], "UIA": cols["UIA"], "deaths": deaths_col, "status": status,
                         "solve_time_s": cols["solve_time_s"]})
    final_w = xi / alive if alive > 0 else 0.0
    summary = {
        "deaths": int(scenario.n_fish - alive),
        "n_fish": int(scenario.n_fish),
        "rmse_pct": metrics.rmse_pct(traj["weight_g"], traj["reference_g"]),
        "food_g": metrics.food_g(traj["f"], traj["weight_g"], p.R),
        "final_weight_g": float(final_w),
        "final_biomass_g": float(xi),
        "failed_solves": int(np.sum([s not in ("ok", "no fish") for s in status])),
        "solve_time_s": float(cols["solve_time_s"].sum()),
    }
    return Result(scenario=scenario, controller=getattr(controller, "name", type(controller).__name__),
                  trajectory=traj, summary=summary)
