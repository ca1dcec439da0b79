"""MPC1 with online estimation: a growth factor estimated from the weighings, used in the prediction.

The model-based answer to a plant that is not the model (issue 9). :class:`AdaptiveMPC1` is
MPC1 whose prediction model multiplies the anabolism coefficient ``h`` by a growth factor
``theta``, estimated from the weighings as the season goes, by a recursive prediction-error
method (RPEM; Ljung & Soderstrom 1983) -- recursive least squares on a linearised output-error
model:

* The predictor is the controller's own model run from stocking (``scenario.w0``, known
  exactly) with the feeding it applied, the water it measured and the fish count it saw,
  with the current ``theta_hat``: ``w_hat_{d+1} = F(w_hat_d, theta_hat)``. Along with it the
  sensitivity ``psi_d = d w_hat_d / d theta`` is propagated, ``psi_{d+1} = F_w psi_d + F_theta``,
  both partial derivatives by forward differences of the model's day step. The predictor is
  *not* reset to the samples (an output-error model), so weighing noise does not enter the
  prediction, only the estimate.
* On a weighing day, with the sample ``y``: relative error ``e = y / w_hat - 1``, regressor
  ``phi = psi / w_hat``; the RLS update with measurement variance ``r`` (relative)::

      K = P phi / (forget r + phi P phi),  theta_hat += K e,  P = (P - K phi P) / forget.

  The prior is ``theta_hat = 1`` (the nominal model) with variance ``p0``; ``forget = 1``
  (default) treats theta as constant. ``theta_hat`` is kept in ``theta_bounds`` (a stated
  clip, default [0.5, 2]: outside it the season's data say the model is badly wrong).
* The NLP is MPC1's with ``theta`` as one more parameter, so one solver serves the whole
  season (and the sweep's lockstep batching works unchanged). The state it solves from
  follows MPC1's rule: the sample on weighing days, the (adapted) model stepped from the
  last estimate between them.

On a plant that *is* the model with ``h`` scaled by ``theta*``, ``theta_hat`` converges to
``theta*`` (tests/test_robustness.py). On plants that differ in other parameters too, theta
absorbs what it can: it is the growth factor that best explains the weighings so far.
"""
from __future__ import annotations

from types import SimpleNamespace

import numpy as np

from ..checks import check_real
from ..plants import step_day_scalar
from .base import Observation
from .mpc import MPC1


def _scaled(params, theta):
    """``params`` with ``h`` multiplied by ``theta`` (a number: a real Params; a CasADi symbol: a namespace)."""
    if isinstance(theta, (int, float)):
        return params.replace(h=params.h * float(theta))
    ns = SimpleNamespace(**{k: getattr(params, k) for k in params.__dataclass_fields__})
    ns.h = params.h * theta
    return ns


class AdaptiveMPC1(MPC1):
    """MPC1 with a growth factor on ``h`` estimated online by RPEM (see the module docstring).

    Parameters
    ----------
    p0 : float
        Prior variance of theta (default 0.04: a 20 % standard deviation around 1).
    r : float
        Variance of a weighing's relative error (default 0.05**2; the study's weekly sample
        of 5 fish has a relative sd of 6-9 %).
    forget : float
        Forgetting factor per weighing, in (0, 1] (default 1: theta constant).
    theta_bounds : (float, float)
        theta_hat is clipped to this interval (default (0.5, 2.0)).
    **mpc
        MPC1's arguments (horizon, lam, f_min, f_max, solver, solver_options, forecast, compiled).

    After a season, ``theta_history`` holds theta_hat after each morning (one value a day).

    Examples
    --------
    A month on a plant that grows 20 % faster than the model (h x 1.2), weighed every day:

    >>> from fishlib import Params, case, simulate
    >>> sc = case(1, params=Params.single_fit())
    >>> sc = sc.first_days(31)
    >>> ctrl = AdaptiveMPC1()
    >>> r = simulate(sc, ctrl, plant=sc.params.replace(h=sc.params.h * 1.2))
    >>> ctrl.theta_history[0], round(ctrl.theta_history[-1], 3)  # from the prior towards 1.2
    (1.0, 1.205)
    """

    name = "MPC1 adaptive"

    def __init__(self, p0: float = 0.04, r: float = 0.05 ** 2, forget: float = 1.0, theta_bounds=(0.5, 2.0),
                 **mpc):
        super().__init__(**mpc)
        self.p0 = check_real("p0", p0, 0.0, lo_open=True)
        self.r = check_real("r", r, 0.0, lo_open=True)
        self.forget = check_real("forget", forget, 0.0, 1.0, lo_open=True)
        if not (isinstance(theta_bounds, (tuple, list)) and len(theta_bounds) == 2):
            raise ValueError(f"theta_bounds must be a (low, high) pair, got {theta_bounds!r}")
        lo = check_real("theta_bounds[0]", theta_bounds[0], 0.0, lo_open=True)
        hi = check_real("theta_bounds[1]", theta_bounds[1], lo, lo_open=True)
        if not lo <= 1.0 <= hi:
            raise ValueError(f"theta_bounds must contain 1 (the nominal model), got {theta_bounds!r}")
        self.theta_bounds = (lo, hi)

    # --- the NLP: MPC1's, with theta as its last parameter --------------------------------
    _EXTRA_PARAMETERS = 1

    def _prediction_params(self, extra=None):
        """MPC1's model with ``h`` scaled by theta: the NLP's last parameter, or the current estimate."""
        return _scaled(self.params, self.theta if extra is None else extra[0])

    def _cache_key(self, params):
        return ("adaptive",) + super()._cache_key(params)

    def setup(self, scenario, params) -> None:
        super().setup(scenario, params)
        self.theta, self.P = 1.0, self.p0
        self._w_hat, self._psi = float(scenario.w0), 0.0     # predictor from stocking, known exactly
        self._fresh = True
        self.theta_history = []

    # --- estimation ------------------------------------------------------------------------
    def _predict_day(self, f, T, DO, UIA, n):
        """Step the output-error predictor and its sensitivity one day (forward differences)."""
        p = self.params
        w, th = self._w_hat, self.theta

        def F(w_, th_):
            xi, alive, _, _ = step_day_scalar(w_ * n, n, f, T, DO, UIA, _scaled(p, th_))
            return xi / alive if alive > 0 else w_

        base = F(w, th)
        dw, dth = 1e-6 * max(w, 1.0), 1e-6
        F_w = (F(w + dw, th) - base) / dw
        F_th = (F(w, th + dth) - base) / dth
        self._w_hat, self._psi = base, F_w * self._psi + F_th

    def _update(self, y):
        """One RLS step with the sample ``y`` (g)."""
        e = y / self._w_hat - 1.0
        phi = self._psi / self._w_hat
        K = self.P * phi / (self.forget * self.r + phi * self.P * phi)
        self.theta = float(np.clip(self.theta + K * e, *self.theta_bounds))
        self.P = (self.P - K * phi * self.P) / self.forget

    def observe(self, obs: Observation) -> None:
        """Advance the predictor to this morning and, on a weighing day, update theta.

        Parameters
        ----------
        obs : Observation
            This morning's observation.
        """
        if self._applied is not None:
            f, T, DO, UIA = self._applied
            self._predict_day(f, T, DO, UIA, max(int(self._estimate[1]), 1))
        if obs.sampled and obs.alive > 0 and obs.index > 0:
            self._update(obs.weight_g)
        self.theta_history.append(self.theta)

    # --- MPC1 with the adapted model -----------------------------------------------------------
    def parameters(self, obs: Observation, biomass_g: float | None = None) -> np.ndarray:
        return np.append(super().parameters(obs, biomass_g), self.theta)

    def make_step(self, obs: Observation):
        self.observe(obs)
        return super().make_step(obs)

    def __repr__(self) -> str:
        extra = "" if self.theta_bounds == (0.5, 2.0) else f", theta_bounds={self.theta_bounds}"
        return f"AdaptiveMPC1({self._repr_args()}, p0={self.p0}, r={self.r:.4g}, forget={self.forget}{extra})"


__all__ = ["AdaptiveMPC1"]
