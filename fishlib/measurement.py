"""Weighing by sampling: the controllers see the mean of k netted fish every d days.

``simulate(..., measurement=Sampling(k=5, every=7))`` nets ``k`` fish on day 1 and every
``every`` days after (days 1, 8, 15, ... with the defaults) and shows the controllers the
mean weight of the sample; on other days ``Observation.weight_g`` still holds the last
sample's value, ``Observation.sampled`` is False and ``Observation.sample_age_days`` says how
old it is. The number of fish alive is known exactly every day (the dead are counted) and
``Observation.biomass_g`` is ``alive * weight_g``.

Where the sample's spread comes from (``spread=``):

* ``"data"`` (default): the sample mean is ``w * (1 + cv(d) z / sqrt(k'))``, where ``w`` is
  the plant's true mean weight, ``cv(d)`` the coefficient of variation that Dampin et al.
  (2012) measured, interpolated linearly between their 4-weekly weighings (13.5 % at
  stocking, 20 % at the end), ``k' = min(k, fish alive)`` and ``z`` standard normal, truncated
  at +/- 3 (so a sample never weighs less than zero). One ``z`` is drawn per sampling day
  whatever the controller did, so paired controllers meet the same noise. With
  ``fpc=True`` the spread carries the finite-population correction of a sample drawn
  without replacement from ``N`` fish alive, ``sqrt((N - k') / (N - 1))`` (Cochran 1977,
  *Sampling Techniques*, Eq. 2.8 for the variance of a mean): netting all ``N`` gives the
  exact mean, and 5 of 10 fish a spread ``sqrt(5/9) = 0.745`` times the infinite-pond one.
  The default ``fpc=False`` is the weighing of the committed robustness study (a pond of
  many fish read as infinite); issue 20 asks for the correction.
* ``"plant"``: ``k'`` fish are netted (without replacement, uniformly) from a plant with
  individual fish (:class:`fishlib.plants.IndividualFish`) and their weights averaged: the
  spread is the plant's own, and the finite population is in the draw itself (netting all
  fish weighs them all; ``fpc`` changes nothing).

What each controller does between samplings (none is told the true mean):

* bang-bang and PID hold the last sample: they act on ``obs.weight_g`` as before, which
  is the held value.
* MPC1 predicts from its own model: from the last sample it steps its model one day at a
  time with the feeding it applied and the water it measured, and solves from that estimate
  (see :class:`fishlib.controllers.MPC1`).
"""
from __future__ import annotations

import math

import numpy as np

from .checks import check_choice, check_int, check_real
from .data import load_growth

SPREADS = ("data", "plant")


class Sampling:
    """Net ``k`` fish every ``every`` days, starting on day 1; see the module docstring.

    Parameters
    ----------
    k : int
        Fish netted and weighed (>= 1).
    every : int
        Days between weighings (>= 1).
    spread : str
        ``"data"`` (the measured CV) or ``"plant"`` (the plant's own fish; module docstring).
    fpc : bool
        Apply the finite-population correction under ``"data"``.

    Examples
    --------
    >>> s = Sampling(k=5, every=7)
    >>> [i for i in range(15) if s.is_sampling_day(i)]  # day indices 0, 7, 14: days 1, 8, 15
    [0, 7, 14]
    >>> round(float(s.cv(0)), 3)  # Dampin et al.'s spread at stocking
    0.135
    >>> round(Sampling(k=5, fpc=True).fpc_factor(10), 4), Sampling(k=10, fpc=True).fpc_factor(10)
    (0.7454, 0.0)
    """

    def __init__(self, k: int = 5, every: int = 7, spread: str = "data", fpc: bool = False):
        from .checks import check_bool

        self.k = check_int("k", k, 1)
        self.every = check_int("every", every, 1)
        self.spread = check_choice("spread", spread, SPREADS)
        self.fpc = check_bool("fpc", fpc)
        g = load_growth()
        self._days = g["day"].to_numpy(float)
        self._cv = (g["std_weight_g"] / g["mean_weight_g"]).to_numpy(float)

    def cv(self, day) -> np.ndarray:
        """The measured coefficient of variation of the fish weights on ``day`` (days since stocking).

        ``day`` may be fractional: the CV is interpolated linearly between the measured days.

        Parameters
        ----------
        day : float or array
            Days since stocking (may be fractional).
        """
        return np.interp(check_real("day", day, 0.0), self._days, self._cv)

    def fpc_factor(self, alive: int) -> float:
        """The factor on the sample mean's spread with ``alive`` fish (an integer >= 1) in the pond.

        ``sqrt((N - k') / (N - 1))`` with ``k' = min(k, N)`` under ``fpc=True`` (0 when every
        fish is weighed, and for a pond of one fish); 1 under ``fpc=False``.

        Parameters
        ----------
        alive : int
            Fish in the pond (>= 1).
        """
        n = check_int("alive", alive, 1)
        if not self.fpc:
            return 1.0
        k = min(self.k, n)
        return math.sqrt((n - k) / (n - 1)) if n > 1 else 0.0

    def is_sampling_day(self, index: int) -> bool:
        """Whether the fish are netted on day ``index`` (0-based).

        Parameters
        ----------
        index : int
            The day, 0-based.
        """
        return check_int("index", index, 0) % self.every == 0

    def measure(self, index: int, day: int, plant, rng: np.random.Generator) -> float:
        """The mean weight of the fish netted on ``day`` (g); the plant must have fish alive.

        Parameters
        ----------
        index : int
            The day, 0-based.
        day : int
            The day, 1-based.
        plant : Plant
            The plant weighed (with fish alive).
        rng : numpy.random.Generator
            The random stream.
        """
        alive = plant.alive
        k = min(self.k, alive)
        if self.spread == "plant":
            w = plant.weights
            if w is None:
                raise ValueError("Sampling(spread='plant') needs a plant with individual fish "
                                 "(fishlib.plants.IndividualFish)")
            return float(w[rng.choice(w.size, size=k, replace=False)].mean())
        z = min(max(float(rng.standard_normal()), -3.0), 3.0)   # drawn even when fpc zeroes it: paired noise
        spread = float(self.cv(day)) / math.sqrt(k)
        if self.fpc:
            spread *= self.fpc_factor(alive)
        return plant.biomass / alive * (1.0 + spread * z)

    def __repr__(self) -> str:
        extra = ", fpc=True" if self.fpc else ""
        return f"Sampling(k={self.k}, every={self.every}, spread={self.spread!r}{extra})"
