"""The controller contract shared by every feeding controller.

A controller is configured by its constructor, prepared once per scenario by
``setup(scenario, params)``, and asked for one :class:`Decision` a day by
``make_step(obs)`` (the do-mpc lifecycle: configure -> setup -> make_step).
``fishlib.simulate`` drives any controller through these two calls only.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # pragma: no cover
    from ..params import Params
    from ..scenarios import Scenario


@dataclass(frozen=True)
class Observation:
    """What a controller measures on the morning of a day.

    A plain record, built by fishlib (:func:`fishlib.simulate`, every morning) from the
    scenario and plant state it has already checked; not checked again here (for speed).

    Parameters
    ----------
    day : int
        Day of the season, 1-based.
    index : int
        0-based index into the scenario's daily arrays.
    weight_g : float
        Mean weight of the fish alive, g (the last sample's on days nobody weighs).
    biomass_g : float
        Total biomass, g.
    alive : int
        Fish alive.
    T, DO, UIA : float
        Today's water: temperature (degC), dissolved oxygen and unionized ammonia (mg/L).
    reference_g : float
        Today's reference weight, g.
    sampled : bool
        Whether the fish were weighed today (always True without a measurement model).
    sample_age_days : int
        Days since ``weight_g`` was measured.

    Examples
    --------
    >>> obs = Observation(day=1, index=0, weight_g=6.24, biomass_g=62.4, alive=10, T=29.7, DO=2.0,
    ...                   UIA=0.04, reference_g=5.57)
    >>> obs.sampled, obs.reference_g - obs.weight_g < 0  # weighed today; ahead of the reference
    (True, True)
    """

    day: int            #: day of the season, 1-based
    index: int          #: 0-based index into the scenario's daily arrays
    weight_g: float     #: mean weight of the fish alive, g
    biomass_g: float    #: total biomass, g
    alive: int          #: fish alive
    #: today's temperature, degC: without control (the paper's loop), or the pond's morning
    #: water with a :class:`fishlib.pond.Pond` (likewise DO and UIA)
    T: float
    DO: float           #: today's dissolved oxygen, mg/L
    UIA: float          #: today's unionized ammonia, mg/L
    reference_g: float  #: today's reference weight, g
    #: False on days nobody weighs the fish: weight_g is then the last sample's value
    #: (see fishlib.measurement); always True without a measurement model
    sampled: bool = True
    sample_age_days: int = 0  #: days since the weight_g shown was measured


@dataclass(frozen=True)
class Decision:
    """A day's decision: the feeding rate and, for MPC2, the water quality it sets.

    A plain record, built by fishlib's controllers; checked where consumed:
    :func:`fishlib.simulate` rejects a non-finite, boolean or out-of-range value, naming
    the controller.

    Parameters
    ----------
    f : float
        The day's feeding rate, in [0, 1].
    T, DO, UIA : float, optional
        The water MPC2 sets (None: the controller leaves the water alone).
    status : str
        Solver status ("ok" for controllers without a solver).
    solve_time_s : float
        Wall time of the decision's solve, s.

    Examples
    --------
    >>> Decision(f=0.5)
    Decision(f=0.5, T=None, DO=None, UIA=None, status='ok', solve_time_s=0.0)
    """

    f: float
    T: float | None = None
    DO: float | None = None
    UIA: float | None = None
    status: str = "ok"          #: solver status ("ok" for controllers without a solver)
    solve_time_s: float = 0.0   #: wall time of the decision's solve


class Controller:
    """Base class: subclasses override ``make_step`` and, if they need it, ``setup``.

    Examples
    --------
    A controller that feeds half a ration every day, run through the ordinary loop:

    >>> from fishlib import case, simulate
    >>> class Half(Controller):
    ...     name = "half"
    ...     def make_step(self, obs):
    ...         return Decision(f=0.5)
    >>> sc = case(1)
    >>> r = simulate(sc.first_days(30), Half())
    >>> r.controller, set(r.trajectory["f"])
    ('half', {0.5})
    """

    name = "controller"

    @property
    def runs_in_lockstep(self) -> bool:
        """Whether a sweep runs this controller's seasons together, one solver call a day for all.

        The capability the sweep asks (:func:`fishlib.batching.run_lockstep`), not the
        controller's type: False here (seasons one after the other); MPC1 says True when its
        solver gains from batching.

        Examples
        --------
        >>> Controller().runs_in_lockstep
        False
        """
        return False

    def setup(self, scenario: "Scenario", params: "Params") -> None:
        """Prepare for a season (``fishlib.simulate`` calls it once, before day 1).

        Parameters
        ----------
        scenario : Scenario
            The season: its water profiles and reference are what the controller knows ahead.
        params : Params
            The controller's model of the plant.
        """
        self.scenario = scenario
        self.params = params

    def make_step(self, obs: Observation) -> Decision:  # pragma: no cover - abstract
        """The day's decision from the morning's observation.

        Parameters
        ----------
        obs : Observation
            This morning's measurements of the season set up by :meth:`setup`.

        Returns
        -------
        Decision
            The day's feeding rate (and, for MPC2, the water it sets).
        """
        raise NotImplementedError

    def __repr__(self) -> str:
        return f"{type(self).__name__}()"
