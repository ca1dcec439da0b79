"""Economic MPC: feed for the farmer's profit at harvest, not for a reference curve (issue 22).

:class:`EconomicMPC1` is :class:`~fishlib.controllers.MPC1` with another cost: it keeps MPC1's
machinery (the CasADi NLP built once per model and cached, the warm start, the fallback and
solve log, the state estimate between weighings, the water forecast) and replaces the tracking
cost by the season's profit (:mod:`fishlib.economics`) over the days left to the harvest::

    max  P_fish x xi(harvest) / 1000  -  P_feed x (feed fed from today to the harvest) / 1000

with the terminal value the harvest price of the biomass on the harvest day. The feed is the
one the farmer buys, :func:`fishlib.physiology.daily_feed` of the controller's model (f times
the satiation intake of the fish alive, in grams of feed): the feed the season's summary
bills. The decision f in [f_min, f_max] (fraction of satiation).

Why the horizon runs to the harvest (decision, and the reason): with the model's feed term
linear in f, the profit of feeding today over a short horizon with a terminal value at the
harvest price has one sign: a gram of tissue grown costs ``1 / feed_conversion`` g of feed
(1.23 g for the calibrated preset: 35 THB at 28.4 THB/kg against 73.9 THB/kg of fish), so a
myopic controller always feeds the full ration. What it does not see is that a bigger fish
costs more maintenance (catabolism ``k w**n``) on every later day until the harvest: the
season's FCR at full ration is about 2.7, at which feed costs more than the fish sell for.
Only a horizon to the harvest prices that. ``lookahead=N`` (days) gives the myopic
controller for comparison.

The horizon to the harvest is cheap through move blocking (decision): ``blocks`` decision
variables, today's ration (the model's own day, :func:`fishlib.model.step_biomass`) then
``blocks - 1`` blocks splitting the days left into nearly equal parts, each with one ration,
integrated by ``steps`` RK4 steps of the model's biomass equation with the block's mean water
factors (tau sigma v, k, k1 of the forecast days, :func:`fishlib.model.water_factors`), the
feed bill integrated beside it (less half the change of the daily bill over the block: the
summary bills each day at its morning weight, a sum, not an integral). The blocks shrink as the harvest nears; the problem keeps its
size. Fish alive are held at today's count, as in MPC1.

Examples
--------
>>> from fishlib import Params, case, simulate
>>> sc = case(1, params=Params.calibrated()).first_days(60)
>>> r = simulate(sc, EconomicMPC1())
>>> r.summary["failed_solves"], round(float(r.trajectory["f"].iloc[0]), 3)
(0, 1.0)
"""
from __future__ import annotations

import numpy as np

from .. import model
from ..checks import check_bool, check_instance, check_int
from ..params import Params
from .base import Decision, Observation
from .mpc import MPC1


class EconomicMPC1(MPC1):
    """MPC of the feeding rate for the profit at harvest (module docstring).

    Parameters
    ----------
    prices : fishlib.economics.Prices, optional
        Fish and feed prices (default :meth:`~fishlib.economics.Prices.thailand`).
    harvest_day : int, optional
        Day (1-based) at whose end the fish are sold; default the scenario's last day. After
        it the controller feeds 0 (nothing left to sell).
    blocks : int
        Decision variables: today plus ``blocks - 1`` blocks to the harvest (2..60).
    steps : int
        RK4 steps per block (1..20).
    lookahead : int, optional
        Days planned ahead (today included); None: to the harvest. A shorter lookahead keeps
        the terminal value at the harvest price (the myopic controller).
    grow : bool
        True (default): a welfare constraint, the plan's mean fish never loses weight (its
        predicted weight at the end of today and of every block is at least that at the block's
        start). False: the profit alone, which on the calibrated preset starves the fingerlings
        for months (see the chapter ``farmer``): catabolism ``k w**n`` with n = 1.3 > m = 0.48
        makes a gram of big fish dear to keep, so the model's most profitable fish is one that is
        held small and grown late. A day on which the constraint cannot be met (water in which
        even f_max loses weight) falls back to the shifted plan and is recorded (MPC1's rule).
    lam : float
        A small penalty ``lam sum f_k**2`` (THB) that decides f on blocks of zero length at the
        season's end; 1e-6 changes the profit by far less than a baht.
    f_min, f_max, solver, solver_options, forecast, compiled : see :class:`MPC1`
        ``solver`` defaults to IPOPT (silenced through its options).

    Examples
    --------
    >>> EconomicMPC1()
    EconomicMPC1(blocks=8, steps=3, harvest_day=None, lookahead=None)
    >>> EconomicMPC1(blocks=1)
    Traceback (most recent call last):
    ...
    ValueError: blocks must be an integer in [2, 60], got 1
    """

    name = "Economic MPC1"

    def __init__(self, prices=None, harvest_day: int | None = None, blocks: int = 8, steps: int = 3,
                 lookahead: int | None = None, grow: bool = True, lam: float = 1e-6, f_min: float = 0.0, f_max: float = 1.0,
                 solver: str = "ipopt", solver_options: dict | None = None, forecast: str = "profile",
                 compiled: bool = False):
        from ..economics import Prices

        blocks = check_int("blocks", blocks, 2, 60)
        super().__init__(horizon=blocks, lam=lam, f_min=f_min, f_max=f_max, solver=solver,
                         solver_options=solver_options, forecast=forecast, compiled=compiled)
        self.prices = Prices.thailand() if prices is None else check_instance("prices", prices, Prices,
                                                                              "a fishlib.economics.Prices or None")
        self.harvest_day = None if harvest_day is None else check_int("harvest_day", harvest_day, 1)
        self.steps = check_int("steps", steps, 1, 20)
        self.lookahead = None if lookahead is None else check_int("lookahead", lookahead, 1)
        self.grow = check_bool("grow", grow)
        if self.grow and solver == "sqpmethod" and "convexify_strategy" not in (solver_options or {}):
            # constraints: MPC2's regularised Hessian, not MPC1's eigenvalue reflection
            self.solver_options["convexify_strategy"] = "regularize"

    # --- the NLP ------------------------------------------------------------------------
    def _build(self):
        import casadi as ca

        from ..physiology import Feed

        K, S, p = self.horizon, self.steps, self.params
        h_feed = Feed.of(p).h_feed(p)
        F = ca.SX.sym("f", K)
        P = ca.SX.sym("p", 5 + 4 * (K - 1))   # xi0, n, T0, DO0, UIA0, then per block: days, tsv, k, k1
        xi0, n, T0, DO0, UIA0 = (P[i] for i in range(5))
        L, G, Kc, K1 = (P[5 + i * (K - 1): 5 + (i + 1) * (K - 1)] for i in range(4))

        def mass(xi):   # daily_feed's mass term: the stock's w**m (per capita) or xi**m (printed)
            if p.growth == "printed":
                return ca.fmax(xi, 0.0) ** p.m
            return n * (ca.fmax(xi, 0.0) / ca.fmax(n, 1e-12)) ** p.m

        # today: the model's own day, billed at the morning weight as the summary bills it
        wf0 = model.water_factors(T0, DO0, UIA0, p, ops=model.CASADI)
        feed = F[0] * h_feed * wf0.tau * wf0.sigma * wf0.v * mass(xi0)
        xi = model.step_biomass(xi0, n, F[0], T0, DO0, UIA0, p, ops=model.CASADI)
        ends = [xi0, xi]   # the biomass at the start and at each block's end (fish held)
        for j in range(K - 1):
            wf = model.WaterFactors(G[j], 1.0, 1.0, Kc[j], K1[j])   # the block's mean tau sigma v in tau
            coeffs = model._coefficients(F[j + 1], wf, p)

            def bill(b, j=j):   # g feed a day at biomass b
                return F[j + 1] * h_feed * G[j] * mass(b)

            def rate(x, coeffs=coeffs, bill=bill):
                return ca.vertcat(model._biomass_rate(x[0], n, coeffs, p, model.CASADI, None), bill(x[0]))

            x = ca.vertcat(xi, feed)
            dt = L[j] / S
            for _ in range(S):
                k1 = rate(x)
                k2 = rate(x + 0.5 * dt * k1)
                k3 = rate(x + 0.5 * dt * k2)
                k4 = rate(x + dt * k3)
                x = x + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
            # the summary bills each day at its morning weight: the sum over the block's mornings
            # is the integral less half the change of the daily bill (Euler-Maclaurin, one term)
            x_end = ca.fmax(x[0], 0.0)
            xi, feed = x_end, x[1] - 0.5 * (bill(x_end) - bill(xi))
            ends.append(xi)
        pr = self.prices
        J = -(pr.fish_per_kg * (xi - xi0) - pr.feed_per_kg * feed) / 1000.0 + self.lam * ca.sumsqr(F)
        bounds = np.full(K, self.f_min), np.full(K, self.f_max)
        if not self.grow:
            return F, P, J, None, *bounds, np.zeros(0), np.zeros(0)
        # the welfare constraint: the mean fish of the plan never loses weight, block by block (g per fish)
        G = ca.vertcat(*(ends[k + 1] - ends[k] for k in range(K))) / n
        return F, P, J, G, *bounds, np.zeros(K), np.full(K, np.inf)

    def _cache_key(self, params):
        return ("economic", self.prices, self.steps, self.grow) + super()._cache_key(params)

    def _cached(self, params) -> dict:
        """MPC1's cache of built solvers, with the welfare constraint's g (MPC1's NLP has bounds only)."""
        import copy

        import casadi as ca

        from .mpc import _MPC1_CACHE, _MPC1_CACHE_SIZE

        key = self._cache_key(params)
        entry = _MPC1_CACHE.get(key)
        if entry is None:
            builder = copy.copy(self)
            builder.params = params
            x, p, f, g, lbx, ubx, lbg, ubg = builder._build()
            nlp = {"x": x, "p": p, "f": f, **({} if g is None else {"g": g})}
            entry = {"solver": ca.nlpsol("economic_mpc", self.solver_name, nlp, self.solver_options),
                     "cost_function": ca.Function("cost", [x, p], [f]), "bounds": (lbx, ubx, lbg, ubg),
                     "nlp": (x, p, f)}
            if len(_MPC1_CACHE) >= _MPC1_CACHE_SIZE:
                _MPC1_CACHE.pop(next(iter(_MPC1_CACHE)))
            _MPC1_CACHE[key] = entry
        return entry

    # --- the season ---------------------------------------------------------------------
    def setup(self, scenario, params) -> None:
        if self.compiled:
            raise ValueError("EconomicMPC1 has no compiled=True path (its NLP is not MPC1's)")
        super().setup(scenario, params)
        self._lam_g = np.zeros(self._lbg.size)
        nd = scenario.n_days
        self._harvest = nd if self.harvest_day is None else self.harvest_day
        if self._harvest > nd:
            raise ValueError(f"harvest_day must be in [1, {nd}] (the season's days), got {self.harvest_day}")
        wf = model.water_factors(*(np.asarray(getattr(scenario, k), float) for k in ("T", "DO", "UIA")), self.params)
        # cumulative sums of the profile's daily factors: a block's mean is two look-ups
        self._cum = {k: np.concatenate([[0.0], np.cumsum(np.broadcast_to(v, (nd,)))])
                     for k, v in (("tsv", wf.tau * wf.sigma * wf.v), ("k", wf.k), ("k1", wf.k1))}

    def block_days(self, index: int) -> np.ndarray:
        """Lengths (days) of the blocks after today, planning on the morning of day ``index + 1``.

        Parameters
        ----------
        index : int
            The morning's 0-based day index (``obs.index``), 0 to the last day (past the harvest: blocks of 0).

        Examples
        --------
        >>> from fishlib import case
        >>> c = EconomicMPC1(blocks=4)
        >>> c.setup(case(1), case(1).params)
        >>> c.block_days(0).tolist(), c.block_days(333).tolist(), c.block_days(335).tolist()
        ([112, 112, 111], [1, 1, 0], [0, 0, 0])
        """
        left = max(self._harvest - (index + 1), 0)
        if self.lookahead is not None:
            left = min(left, self.lookahead - 1)
        base, extra = divmod(left, self.horizon - 1)
        return np.array([base + (j < extra) for j in range(self.horizon - 1)], dtype=np.int64)

    def parameters(self, obs: Observation, biomass_g: float | None = None) -> np.ndarray:
        """The NLP parameter vector of a morning: state, today's water, the blocks' lengths and mean water factors.

        Parameters
        ----------
        obs : fishlib.controllers.base.Observation
            The morning's observation (its day index, biomass, fish alive and water).
        biomass_g : float, optional
            The stock's biomass the plan starts from, g (> 0); None: ``obs.biomass_g``.
        """
        L = self.block_days(obs.index)
        starts = obs.index + 1 + np.concatenate([[0], np.cumsum(L)[:-1]])
        if self.forecast == "persistence":
            wf = model.water_factors(obs.T, obs.DO, obs.UIA, self.params)
            means = [np.full(L.size, float(v)) for v in (wf.tau * wf.sigma * wf.v, wf.k, wf.k1)]
        else:
            nd = self.scenario.n_days
            a, b = np.minimum(starts, nd), np.minimum(starts + L, nd)
            last = np.minimum(a, nd - 1)   # a zero-length block (or past the season): the last day's factors
            means = []
            for key in ("tsv", "k", "k1"):
                c = self._cum[key]
                day = c[last + 1] - c[last]
                means.append(np.where(b > a, (c[b] - c[a]) / np.maximum(b - a, 1), day))
        xi = obs.biomass_g if biomass_g is None else biomass_g
        return np.concatenate([[xi, obs.alive, obs.T, obs.DO, obs.UIA], L.astype(float), *means])

    def _shifted(self):
        """Yesterday's plan moved on a day: today takes the first block's ration, the blocks keep theirs."""
        return np.vstack([self._plan[1:2], self._plan[1:]])

    def make_step(self, obs: Observation) -> Decision:
        if obs.index + 1 > self._harvest:   # harvested: no fish left to sell, no feed bought
            return Decision(f=0.0, status="ok")
        return super().make_step(obs)

    def lockstep_batcher(self, params, n):
        """No lockstep batch: the seasons are solved one by one.

        Parameters
        ----------
        params : Params
            The controller's model of the plant (checked, then unused).
        n : int
            Seasons in the batch (>= 1).
        """
        check_instance("params", params, Params, "a fishlib Params")
        check_int("n", n, 1)
        return None

    def __repr__(self) -> str:
        extra = "".join(f", {k}={v!r}" for k, v, d in (("grow", self.grow, True), ("f_min", self.f_min, 0.0),
                                                         ("solver", self.solver_name, "ipopt")) if v != d)
        return (f"EconomicMPC1(blocks={self.horizon}, steps={self.steps}, harvest_day={self.harvest_day}, "
                f"lookahead={self.lookahead}{extra})")


__all__ = ["EconomicMPC1"]
