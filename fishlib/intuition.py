"""Small computations behind the controller chapters' intuition figures.

* :func:`pid_terms`: the three terms of the paper's PID day by day, recomputed from a
  closed-loop trajectory (what P, I and D each contribute to the ration).
* :func:`receding_horizon`: what MPC¹ plans on two consecutive mornings, what it applies and
  what it predicts (the receding horizon drawn for one day).

Nothing here is a controller: both functions only read seasons that
:func:`fishlib.simulate` ran.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from . import model
from .checks import check_instance, check_int, check_real
from .controllers.base import Controller, Decision, Observation
from .simulate import Result, simulate


def pid_terms(result: Result, kp: float = 0.1, ki: float = 12.0, kd: float = 0.01) -> pd.DataFrame:
    """The P, I and D terms of a PID without anti-windup, day by day, from its season.

    Recomputed from the trajectory alone (``e = reference - weight`` each morning, the
    integral as the running sum of the daily errors, the derivative as the backward
    difference, zero on day 1), independently of :class:`fishlib.controllers.PID`: for a
    season that the printed PID ran with the same gains, ``clip(P + I + D, 0.1, 1)``
    equals the ration it fed (the tests check this).

    Parameters
    ----------
    result : Result
        A closed-loop season (any controller; the terms are those a PID would compute on
        the errors of that season).
    kp, ki, kd : float
        The gains (the paper's by default), per gram, per gram-day and day per gram.

    Returns
    -------
    pandas.DataFrame
        Columns ``day``, ``error_g``, ``P``, ``I``, ``D``, ``u`` (= P + I + D, before
        saturation) and ``f`` (the ration the season actually fed).

    Examples
    --------
    >>> from fishlib import case
    >>> from fishlib.controllers import PID
    >>> sc = case(1)
    >>> month = sc.first_days(30)
    >>> terms = pid_terms(simulate(month, PID()))
    >>> terms.loc[1, ["error_g", "P", "I", "D", "u"]].round(3).tolist()  # day 2: I dominates
    [0.648, 0.065, 7.838, 0.006, 7.909]
    >>> bool(np.allclose(terms["u"].clip(0.1, 1.0), terms["f"]))  # the ration PID fed
    True
    """
    for name, g in (("kp", kp), ("ki", ki), ("kd", kd)):
        check_real(name, g, 0.0)
    if not isinstance(result, Result):
        raise ValueError(f"result must be a fishlib Result, got {type(result).__name__}")
    t = result.trajectory
    t = t[t.alive > 0]
    e = (t.reference_g - t.weight_g).to_numpy(float)
    de = np.concatenate([[0.0], np.diff(e)])
    P, I, D = kp * e, ki * np.cumsum(e), kd * de  # noqa: E741 (the PID terms keep their names)
    return pd.DataFrame({"day": t.day.to_numpy(), "error_g": e, "P": P, "I": I, "D": D, "u": P + I + D,
                         "f": t.f.to_numpy(float)})


class _PlanRecorder(Controller):
    """Wraps an MPC and keeps a copy of its plan on chosen mornings (only for drawing)."""

    def __init__(self, mpc, days):
        self.mpc, self.days, self.plans = mpc, set(days), {}
        self.name = mpc.name

    def setup(self, scenario, params) -> None:
        super().setup(scenario, params)
        self.mpc.setup(scenario, params)

    def make_step(self, obs: Observation) -> Decision:
        d = self.mpc.make_step(obs)
        if obs.day in self.days:
            # the plan the solver returned this morning (N days of f) and its NLP parameters
            self.plans[obs.day] = (np.array(self.mpc._plan[:, 0], float), self.mpc.parameters(obs), obs)
        return d


def receding_horizon(scenario, day: int, mpc=None, mornings: int = 2) -> tuple[pd.DataFrame, Result]:
    """MPC¹'s plans over its horizon on ``mornings`` consecutive mornings from ``day``.

    Runs one closed-loop season with ``mpc`` (default ``MPC1()``) and records, on each of
    the mornings ``day, day + 1, ...``, the plan the solver returned (the ration of each of
    the next N days) and the mean weights the controller's model predicts for that plan
    (:func:`fishlib.model.step_biomass`, the plant's own RK4 day, with the fish count held,
    as MPC¹ predicts). Only the first day of each plan is applied; the next morning the
    controller measures the fish and plans again.

    Parameters
    ----------
    scenario : Scenario
        The season to run.
    day : int
        The first morning to record, 1 <= day <= season length - mornings + 1.
    mpc : MPC1, optional
        A fresh, not yet set-up controller (default ``MPC1()``).
    mornings : int
        How many consecutive mornings to record (1 to 10).

    Returns
    -------
    plans : pandas.DataFrame
        One row per (morning, horizon step k = 0..N-1): ``morning`` (the day the plan was
        made), ``day`` (the day the ration is for, morning + k), ``k``, ``f`` (planned
        ration), ``weight_pred_g`` (predicted mean weight on the morning after ``day``),
        ``reference_g`` (the reference of that next morning, as in the cost) and
        ``applied`` (True for k = 0, the only step the plant receives).
    result : Result
        The closed-loop season.

    Examples
    --------
    >>> from fishlib import case
    >>> sc = case(1)
    >>> sc = sc.first_days(20)
    >>> plans, result = receding_horizon(sc, day=10)
    >>> plans.shape, int(plans["applied"].sum())  # two mornings x N = 6 steps, one applied each
    ((12, 7), 2)
    >>> predicted = plans.loc[0, "weight_pred_g"]  # for the morning of day 11, planned on day 10
    >>> bool(np.isclose(predicted, result.trajectory.loc[10, "weight_g"]))  # the plant is the model
    True
    """
    from .controllers import MPC1
    from .scenarios import Scenario

    check_instance("scenario", scenario, Scenario, "a fishlib Scenario")
    if mpc is not None:
        check_instance("mpc", mpc, MPC1, "a fresh MPC1 or None")
    mornings = check_int("mornings", mornings, 1, 10)
    day = check_int("day", day, 1, scenario.n_days - mornings + 1)
    mpc = MPC1() if mpc is None else mpc
    rec = _PlanRecorder(mpc, range(day, day + mornings))
    result = simulate(scenario, rec)
    rows = []
    N, p = mpc.horizon, scenario.params
    for morning, (plan, pvec, obs) in sorted(rec.plans.items()):
        xi, n = float(pvec[0]), float(pvec[1])
        T, DO, UIA, ref = (pvec[2 + i * N: 2 + (i + 1) * N] for i in range(4))
        for k in range(N):
            xi = float(model.step_biomass(xi, n, plan[k], T[k], DO[k], UIA[k], p))
            rows.append({"morning": morning, "day": morning + k, "k": k, "f": plan[k], "weight_pred_g": xi / n,
                         "reference_g": float(ref[k]), "applied": k == 0})
    return pd.DataFrame(rows), result


def p_only_pi_pid(scenario, kp: float = 0.1, ki: float = 12.0, kd: float = 0.01) -> dict[str, Result]:
    """One season each of P only, PI and the full PID with the same gains (no anti-windup).

    The three share ``kp``; PI adds ``ki``, PID adds ``kd`` too, so the differences between
    the seasons are what the I and the D terms do.

    Parameters
    ----------
    scenario : Scenario
        The season.
    kp, ki, kd : float
        The gains shared by the three controllers (>= 0).

    Examples
    --------
    A month of Case 1: without the integral the fish fall far behind.

    >>> from fishlib import case
    >>> sc = case(1)
    >>> month = sc.first_days(30)
    >>> runs = p_only_pi_pid(month)
    >>> {label: round(r.summary["rmse_pct"], 2) for label, r in runs.items()}
    {'P only': 41.39, 'PI': 20.31, 'PID': 20.31}
    """
    from .controllers import PID

    check_real("kp", kp, 0.0, lo_open=True)
    variants = {"P only": PID(kp=kp, ki=0.0, kd=0.0), "PI": PID(kp=kp, ki=ki, kd=0.0),
                "PID": PID(kp=kp, ki=ki, kd=kd)}
    return {label: simulate(scenario, c) for label, c in variants.items()}
