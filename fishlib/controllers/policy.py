"""A policy trained on the Gymnasium environment, run as a fishlib controller.

The adapter rebuilds the environment's observation ``[mean weight g, fish alive, day
(1-based), reference weight g]`` from the morning's :class:`Observation` and maps the
policy's action index to a feeding level, so any agent trained on
``"fishlib/FishFeeding-v0"`` (a Stable-Baselines3 model, a plain function) runs under
:func:`fishlib.simulate` unchanged and is scored by the same tables as the other controllers.
"""
from __future__ import annotations

import numpy as np

from ..checks import check_instance
from .base import Controller, Decision, Observation


class PolicyController(Controller):
    """Feeding from a policy trained on :class:`fishlib.rl.FishFeedingEnv`.

    Parameters
    ----------
    policy : object with ``predict(obs, deterministic=True)`` or callable
        A Stable-Baselines3 model (its ``predict`` returns ``(action, state)``) or a function
        ``obs -> action index``. ``obs`` is the environment's float64 observation.
    feed_levels : sequence of float, optional
        The environment's feeding levels (default :data:`fishlib.rl.DEFAULT_LEVELS`); must be
        the levels the policy was trained with.
    name : str
        The controller's name in tables.

    Examples
    --------
    A plain function of the observation ``[w, alive, day, w_ref]``: the top level (index 9,
    f = 1) below the reference, the lowest (index 0, f = 0.1) above it, which is bang-bang:

    >>> from fishlib import case, simulate
    >>> from fishlib.controllers import BangBang
    >>> sc = case(1)
    >>> month = sc.first_days(30)
    >>> policy = PolicyController(lambda obs: 9 if obs[0] < obs[3] else 0, name="threshold")
    >>> policy
    PolicyController(function, levels=10)
    >>> simulate(month, policy)  # bang-bang's own month
    Result(Case 1, threshold: deaths 0/10, RMSE 17.017 %, food 40.0 g)
    >>> simulate(month, BangBang()).summary["rmse_pct"] == simulate(month, policy).summary["rmse_pct"]
    True
    """

    def __init__(self, policy, feed_levels=None, name: str = "Policy"):
        from ..rl import DEFAULT_LEVELS, check_levels

        if not (hasattr(policy, "predict") or callable(policy)):
            raise ValueError(f"policy must have predict(obs) or be callable, got {type(policy).__name__}")
        self.policy = policy
        self.levels = check_levels(DEFAULT_LEVELS if feed_levels is None else feed_levels)
        self.name = check_instance("name", name, str, "a string")

    @staticmethod
    def observation(obs: Observation) -> np.ndarray:
        """The environment's observation of the morning ``obs``.

        Parameters
        ----------
        obs : Observation
            This morning's observation.
        """
        return np.array([obs.weight_g, float(obs.alive), float(obs.day), obs.reference_g], dtype=np.float64)

    def action(self, obs: Observation) -> int:
        """The policy's action index for the morning ``obs``; ValueError if it is not a level's index.

        Parameters
        ----------
        obs : Observation
            This morning's observation.
        """
        o = self.observation(obs)
        a = self.policy.predict(o, deterministic=True)[0] if hasattr(self.policy, "predict") else self.policy(o)
        a = np.asarray(a)
        if a.size != 1 or not np.issubdtype(a.dtype, np.integer) or not 0 <= int(a.ravel()[0]) < self.levels.size:
            raise ValueError(f"the policy must return an action index in [0, {self.levels.size - 1}], got {a!r}")
        return int(a.ravel()[0])

    def make_step(self, obs: Observation) -> Decision:
        return Decision(f=float(self.levels[self.action(obs)]))

    def __repr__(self) -> str:
        return f"PolicyController({type(self.policy).__name__}, levels={self.levels.size})"
