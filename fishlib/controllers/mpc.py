"""Model predictive feeding control: MPC1 (feeding only) and MPC2 (feeding and water quality).

Both controllers build their prediction from :func:`fishlib.model.step_biomass` with
``ops=model.CASADI`` -- the plant's own equations, not a second copy -- as one CasADi NLP
(``nlpsol``, SX graph via ``expand=True``) in ``setup()``. Each day only the NLP's
parameters change (morning biomass, fish alive, reference and water over the horizon); the
solve is warm-started from yesterday's plan shifted by one day, multipliers included.

Solver: ``solver="sqpmethod"`` (default) is CasADi's SQP with the exact Hessian and the
active-set QP solver qrqp; ``solver="ipopt"`` is IPOPT. Both reach the same optimum (tests
check it); on these 5-20 variable problems IPOPT's fixed cost per call (~1.5 ms, of which
function evaluations are ~0.3 ms) dominates, and the warm-started SQP needs 1-2 iterations,
about 6x faster per solve (see benchmarks/bench_mpc.py). The SQP also lands exactly on
active bounds (f = 0.1 or 1), where IPOPT stops ~1e-6 inside them.

Readings of the paper we chose (paper Eqs. 8 and 9):

* The integral cost is a sum over the ``N`` predicted days: predicted mornings
  ``w_1..w_N`` against the reference of those mornings, feeding ``f_0..f_{N-1}``::

      J = sum_{k=1..N} ((w_k - w_ref,k) / w_ref,k)**2 + lam sum_{k=0..N-1} f_k**2.

  The reference is a time-varying parameter; past the season's last day it is padded with
  the last reference value.
* The prediction holds the number of fish at the measured value (it predicts no deaths);
  the continuous mortality term of the biomass equation is part of the model, so it stays.
* MPC1 knows the water: today's measured T, DO, UIA and, for later days of the horizon,
  the scenario's profile (a perfect forecast of the uncontrolled water, spikes included).
* The paper's weight bounds ``w0 <= w <= w_end`` (Eq. 8e) are left out: with f >= 0.1
  the fish never shrink below w0 in these Cases, and a bound-constrained NLP is always
  feasible. The ``Delta f`` of Eq. 8d is only defined, never used, in the paper; MPC1 has
  no rate limit on f.
* MPC2 retries a failed day with the other solver (``retry=True`` by default): the SQP
  with its regularised Hessian converges slowly on MPC2's 4N-variable problems (median 26-42
  iterations at N = 5 with one fish and at N = 10; it hit ``max_iter`` on 259 of 336 days
  at N = 15 with ten fish, on 324-326 with one fish at N = 10-15), while IPOPT solves every
  day in 5-7 iterations. So MPC2 caps the SQP at :data:`MPC2_SQP_MAX_ITER` iterations, solves
  a day the SQP fails with IPOPT from the same start, and from then on tries IPOPT first
  (the solver that solved the last day goes first). With ten fish at N = 5, the book's
  Cases, the SQP never fails, so nothing changes there. A season with more than 1 %
  failed days warns (:class:`SolverFailureWarning`); ``Result.summary["failed_solves"]``
  counts them.
* Unknown or ill-typed ``solver_options`` raise a ValueError at construction.
* Solver failures never stop the loop: the controller falls back to its previous plan
  shifted by one day (the plan's last value is held; before any successful solve the
  fallback is ``f_max``, and for MPC2 the previous water setting) and records
  ``Decision.status = "fallback:<solver return status or exception name>"``.
"""
from __future__ import annotations

import copy
import math
import time
import warnings
from dataclasses import dataclass
from types import SimpleNamespace

import numpy as np

from .. import model
from ..batching import CASADI_LOCK
from ..checks import (
    check_bool,
    check_choice,
    check_instance,
    check_int,
    check_keys,
    check_pair,
    check_real,
    check_reals,
)
from ..metrics import _stage_cost
from ..params import Params
from ..plants import _step_day_scalar
from .base import Controller, Decision, Observation

#: Solver options; both solvers silenced through their options (never through output capture).
SOLVER_OPTIONS = {
    "ipopt": {
        "expand": True,                      # SX graph: much faster function evaluations
        "print_time": 0,
        "ipopt.print_level": 0,
        "ipopt.sb": "yes",
        "ipopt.warm_start_init_point": "yes",
        "ipopt.tol": 1e-8,
    },
    # CasADi's SQP with its active-set QP solver qrqp and the exact Hessian
    "sqpmethod": {
        "expand": True,
        "print_time": 0,
        "print_header": False,
        "print_iteration": False,
        "print_status": False,
        "qpsol": "qrqp",
        "qpsol_options": {"print_iter": False, "print_header": False, "print_info": False, "error_on_fail": False},
        "convexify_strategy": "regularize",   # keeps the QP convex where the Hessian is not
        "max_iter": 100,
    },
}
SOLVERS = tuple(SOLVER_OPTIONS)


def _check_horizon(horizon):
    return check_int("horizon", horizon, 1, 60)


def _check_solver_options(solver, options):
    """Unknown or ill-typed solver options fail here, at construction, not at ``simulate``.

    CasADi checks options when a solver is created, so a one-variable NLP is created with them.
    """
    import casadi as ca

    x = ca.SX.sym("x")
    try:
        ca.nlpsol("check_options", solver, {"x": x, "f": x**2}, options)
    except RuntimeError as exc:
        lines = [ln.strip() for ln in str(exc).splitlines() if ln.strip()]
        reason = next((ln.split(": ", 1)[-1] for ln in lines if "option" in ln.lower()), lines[0] if lines else "")
        raise ValueError(f"solver_options are not valid {solver} options: {reason}") from None


class SolverFailureWarning(RuntimeWarning):
    """More than :data:`FAILURE_WARN_FRACTION` of a season's daily solves failed (fell back).

    Examples
    --------
    An SQP allowed a single iteration fails on some days, and the season says so:

    >>> import warnings
    >>> from fishlib import case, simulate
    >>> sc = case(1)
    >>> sc = sc.first_days(15)
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     r = simulate(sc, MPC1(solver_options={"max_iter": 1}))
    >>> [w.category.__name__ for w in caught], r.summary["failed_solves"]
    (['SolverFailureWarning'], 2)
    """


#: Fraction of failed daily solves above which a season warns (:class:`SolverFailureWarning`).
FAILURE_WARN_FRACTION = 0.01




def smooth_ops(eps: float):
    """CasADi backend whose ``fmin``/``fmax`` are smooth (hyperbolic) approximations.

    ``smax(a, b) = (a + b + sqrt((a - b)**2 + eps**2)) / 2`` differs from ``max`` by at most
    ``eps / 2`` (at ``a = b``) and is infinitely differentiable; ``if_else`` (tau) is kept,
    since tau is already C^3 at T_opt. Used inside the MPC prediction only, never the plant.

    Parameters
    ----------
    eps : float
        The smoothing, > 0: the approximations are off by at most eps/2.

    Examples
    --------
    >>> ops = smooth_ops(0.1)
    >>> float(ops.fmax(1.0, 1.0))  # max(1, 1) = 1, off by eps / 2 where the arguments meet
    1.05
    >>> round(float(ops.fmin(0.0, 2.0)), 4)  # far apart: nearly the true min
    -0.0012
    """
    import casadi as ca

    e2 = check_real("eps", eps, 0.0, lo_open=True) ** 2

    def smax(a, b):
        return 0.5 * (a + b + ca.sqrt((a - b) ** 2 + e2))

    def smin(a, b):
        return 0.5 * (a + b - ca.sqrt((a - b) ** 2 + e2))

    return SimpleNamespace(exp=ca.exp, fmin=smin, fmax=smax, where=ca.if_else, floor=ca.floor)


@dataclass
class SolveRecord:
    """One daily solve: what IPOPT reported and how long it took.

    A plain record, built by fishlib (the MPC controllers' solve log) from the solver's
    answer; it is only read (``solve_stats``, tables), never given by a user, so not checked.

    Parameters
    ----------
    day : int
        Day of the season, 1-based.
    status : str
        "ok" or "fallback:<reason>".
    return_status : str
        The solver's return status (or the exception's name).
    iterations : int
        Solver iterations (-1 when the solver raised).
    solve_time_s : float
        Wall time of the solve, s.

    Examples
    --------
    >>> from fishlib import case, simulate
    >>> sc = case(1)
    >>> sc = sc.first_days(15)
    >>> mpc = MPC1()
    >>> _ = simulate(sc, mpc)
    >>> first = mpc.solve_log[0]
    >>> first.day, first.status, first.return_status, len(mpc.solve_log)
    (1, 'ok', 'Solve_Succeeded', 15)
    """

    day: int
    status: str          #: "ok" or "fallback:<reason>"
    return_status: str   #: IPOPT's return status (or the exception's name)
    iterations: int      #: IPOPT iterations (-1 when the solver raised)
    solve_time_s: float


class _MPC(Controller):
    """Shared machinery: the NLP, the warm start, the fallback and the solve log."""

    #: names of the inputs in the plan's columns
    inputs: tuple = ("f",)

    def __init__(self, horizon, solver, solver_options):
        self.horizon = _check_horizon(horizon)
        check_choice("solver", solver, SOLVERS)
        if solver_options is not None and not isinstance(solver_options, dict):
            raise ValueError(f"solver_options must be a dict of CasADi/IPOPT options, got {solver_options!r}")
        self.solver_name = solver
        self.solver_options = dict(SOLVER_OPTIONS[solver], **(solver_options or {}))
        _check_solver_options(solver, self.solver_options)
        self._retry_name = None          # a second solver for the days the first fails (MPC2)

    # --- the NLP -----------------------------------------------------------------------
    def _build(self):  # pragma: no cover - abstract
        """Return (x, p, f, g, lbx, ubx, lbg, ubg) as CasADi SX / numpy arrays."""
        raise NotImplementedError

    def setup(self, scenario, params) -> None:
        import casadi as ca

        super().setup(scenario, params)
        x, p, f, g, self._lbx, self._ubx, self._lbg, self._ubg = self._build()
        nlp = {"x": x, "p": p, "f": f}
        if g is not None:
            nlp["g"] = g
        self.solver = ca.nlpsol("mpc", self.solver_name, nlp, self.solver_options)
        self._retry = None if self._retry_name is None else \
            ca.nlpsol("mpc_retry", self._retry_name, nlp, SOLVER_OPTIONS[self._retry_name])
        self._first = 0                  # index of the solver tried first (0: solver, 1: retry)
        # a numeric copy of the cost, for tests and for the benchmark's comparisons
        self.cost_function = ca.Function("cost", [x, p], [f])
        nu = len(self.inputs)
        self._plan = None                                   # (N, nu) last good plan
        self._lam_x = np.zeros(self.horizon * nu)
        self._lam_g = np.zeros(0 if g is None else g.numel())
        self.solve_log: list[SolveRecord] = []

    def _pad(self, arr, start, count):
        """arr[start:start+count], padded with its last value past the season's end."""
        idx = np.minimum(np.arange(start, start + count), arr.size - 1)
        return np.asarray(arr, float)[idx]

    def _fallback_plan(self, obs):  # pragma: no cover - abstract
        raise NotImplementedError

    def _call(self, solver, pvec, x0):
        """One solver call: (solution or None, success, return status, iterations)."""
        try:
            sol = solver(x0=x0, p=pvec, lbx=self._lbx, ubx=self._ubx, lbg=self._lbg, ubg=self._ubg,
                         lam_x0=self._lam_x, lam_g0=self._lam_g)
            stats = solver.stats()
            ok, ret, it = bool(stats.get("success", False)), str(stats.get("return_status", "?")), \
                int(stats.get("iter_count", -1))
        except Exception as exc:  # a solver that raises must not stop the season
            return None, False, type(exc).__name__, -1
        ok = ok and bool(np.all(np.isfinite(np.asarray(sol["x"], float))))
        return sol, ok, ret, it

    def _solve(self, obs: Observation, pvec, x0):
        """Solve once (and retry with the second solver if any); return (plan (N, nu), status, seconds)."""
        t0 = time.perf_counter()
        if self._retry is None:
            sol, ok, ret, it = self._call(self.solver, pvec, x0)
        else:
            # The solver that solved the last day goes first; on a failure the other one solves
            # the same day from the same start. Once the first fails and the second succeeds,
            # they swap: one failure costs one capped attempt, not one a day.
            both = ((self.solver_name, self.solver), (self._retry_name, self._retry))
            first, second = both[self._first], both[1 - self._first]
            sol, ok, ret, it = self._call(first[1], pvec, x0)
            ret = f"{first[0]}:{ret}"
            if not ok:
                sol, ok, ret2, it2 = self._call(second[1], pvec, x0)
                ret, it = f"{ret}; {second[0]}:{ret2}", max(it, 0) + max(it2, 0)
                if ok:
                    self._first = 1 - self._first
        dt = time.perf_counter() - t0
        xs = None if sol is None else np.asarray(sol["x"], float).ravel()
        if ok:
            self._lam_x = np.asarray(sol["lam_x"], float).ravel()
            self._lam_g = np.asarray(sol["lam_g"], float).ravel()
            plan = np.clip(xs, self._lbx, self._ubx).reshape(len(self.inputs), self.horizon).T
            self._plan = plan
            status = "ok"
        else:
            plan = self._fallback_plan(obs)
            self._plan = plan
            self._lam_x = np.zeros_like(self._lam_x)
            self._lam_g = np.zeros_like(self._lam_g)
            status = f"fallback:{ret}"
        self.solve_log.append(SolveRecord(obs.day, status, ret, it, dt))
        self._end_of_season(obs)
        return plan, status, dt

    def _end_of_season(self, obs: Observation) -> None:
        """After the last day's solve (whichever path solved it): warn if too many days failed."""
        if obs.index == self.scenario.n_days - 1:
            self._warn_failures()

    def _warn_failures(self) -> None:
        """On the season's last day: warn if more than 1 % of the daily solves fell back."""
        failed = sum(r.status != "ok" for r in self.solve_log)
        n = len(self.solve_log)
        if n and failed > FAILURE_WARN_FRACTION * n:
            warnings.warn(f"{self!r}: {failed} of {n} daily solves failed and fell back to the shifted plan "
                          f"({100 * failed / n:.1f} % > {100 * FAILURE_WARN_FRACTION:g} %); see solve_stats()",
                          SolverFailureWarning, stacklevel=6)

    def _shifted(self):
        """Yesterday's plan shifted by one day, its last day held."""
        return np.vstack([self._plan[1:], self._plan[-1:]])

    def solve_stats(self):
        """The solve log as a DataFrame (one row per day)."""
        import pandas as pd

        return pd.DataFrame([r.__dict__ for r in self.solve_log])


def _compiled_solver(solver, solver_name: str, options: dict, key):
    """``solver``'s NLP compiled to a shared library (cached on disk), as a new nlpsol."""
    import hashlib
    import os
    import shutil
    import subprocess
    import tempfile
    from pathlib import Path

    import casadi as ca

    cc = shutil.which("cc") or shutil.which("gcc")
    if cc is None:
        raise ValueError("MPC1(compiled=True) needs a C compiler (cc or gcc) on the PATH")
    cache = Path(os.environ.get("FISHLIB_CACHE", Path.home() / ".cache" / "fishlib"))
    cache.mkdir(parents=True, exist_ok=True)
    flags = ["-fPIC", "-shared", "-O1"]
    with tempfile.TemporaryDirectory(dir=cache) as tmp:
        cwd = os.getcwd()
        try:
            os.chdir(tmp)
            solver.generate_dependencies("mpc1.c")
        finally:
            os.chdir(cwd)
        src = Path(tmp) / "mpc1.c"
        # keyed by the C source itself: a changed model or cost never loads a stale library
        tag = hashlib.sha256(f"{ca.__version__}|{key!r}|{flags}|".encode() + src.read_bytes()).hexdigest()[:20]
        lib = cache / f"mpc1_{tag}.so"
        if not lib.is_file():
            out = Path(tmp) / "lib.so"
            subprocess.run([cc, *flags, str(src), "-o", str(out), "-lm"], check=True, capture_output=True)
            os.replace(out, lib)   # atomic: concurrent builders never see a half-written library
    opts = {k: v for k, v in options.items() if k != "expand"}   # the NLP is external now
    return ca.nlpsol("mpc", solver_name, str(lib), opts)


#: Solvers built by MPC1.setup, reused by every later MPC1 with the same configuration and
#: model in this process (building the NLP costs ~0.1-0.25 s, a whole season's solves less).
#: Keyed by everything the NLP depends on; bounded (oldest dropped first).
_MPC1_CACHE: dict = {}
_MPC1_CACHE_SIZE = 32
FORECASTS = ("profile", "persistence")


class MPC1(_MPC):
    """MPC of the feeding rate alone (paper Eq. 8), N = 6, lambda = 0.002.

    Minimises ``sum_{k=1..N} ((w_k - w_ref,k)/w_ref,k)**2 + lam sum_{k=0..N-1} f_k**2``
    over ``f_k in [f_min, f_max]`` (relative ration, -), subject to the fishlib population
    model (biomass in g, one RK4 day per step, fish alive held at today's count). Water over
    the horizon: today's observation, then the scenario's profile. See the module docstring.

    ``solver_options`` are merged into ``SOLVER_OPTIONS[solver]`` (e.g.
    ``{"max_iter": 0}``, or ``{"ipopt.max_iter": 0}`` with IPOPT, to force failures in tests).

    For the robustness study (issue 9):

    * ``forecast="profile"`` (default, the paper's MPC1) takes the water of later horizon days
      from the scenario's profile: the truth when the plant meets the scenario's water, the
      seasonal mean when ``simulate(..., water=...)`` gives the plant other water.
      ``"persistence"`` holds today's measured water over the whole horizon.
    * Between weighings (``Observation.sampled`` False, see :mod:`fishlib.measurement`) MPC1
      does not use the held sample: it steps its own model (:func:`fishlib.model.step_day`,
      its ``params``, with their deaths rule and its carry, and the starvation rule) from
      yesterday's estimate with the feeding it applied and the water it
      measured yesterday, and solves from that mean weight times today's fish count.
      On a weighing day the estimate restarts from the sample.
    * The NLP solver is built once per process for a given configuration and model and
      reused (``_MPC1_CACHE``); a reused solver gives bit-identical seasons (tests check it).
    * ``solver="newton"``: the structure-exploiting projected Newton solver of
      :mod:`fishlib.controllers.fastmpc` (C code generated from the same model, compiled once
      per machine; the Python loop without a C compiler), warm-started from the shifted plan,
      stopped at a projected gradient of 1e-10. A day it does not solve (status != 0) is
      solved by the SQP, which records its own status and falls back as usual. Its model
      computes ``w**m`` as ``exp(m log w)`` (the same values to rounding), so its plans agree
      with the SQP's to the solvers' tolerances, not bit for bit. Lockstep batches solve all
      their problems in one call of the C driver (``lockstep_batcher``). MPC1 only.
    * ``compiled=True`` evaluates the NLP's functions (cost, gradient, Hessian) from C code
      that CasADi generates and the system's C compiler (``cc``, ``-O1``) builds once per
      machine into ``$FISHLIB_CACHE`` (default ``~/.cache/fishlib``), instead of CasADi's
      SX virtual machine: about 2x the seasons per second in a sweep, after a one-off
      compilation of ~10-20 s. Same SQP, same arithmetic order: the tests find bit-identical
      seasons; we promise only agreement within the solver's tolerance. Without a C compiler
      it raises a ValueError saying so.

    Parameters
    ----------
    horizon : int
        Days predicted, N in [1, 60] (the paper's 6).
    lam : float
        Weight of the feeding term (the paper's 0.002; >= 0).
    f_min, f_max : float
        Bounds of the feeding rate, 0 <= f_min < f_max <= 1.
    solver : str
        ``"sqpmethod"`` (default), ``"ipopt"`` or ``"newton"`` (see above).
    solver_options : dict, optional
        Options merged into ``SOLVER_OPTIONS[solver]``.
    forecast : str
        ``"profile"`` or ``"persistence"``: the water of later horizon days (see above).
    compiled : bool
        Evaluate the NLP from generated C code (see above).

    Examples
    --------
    >>> MPC1()
    MPC1(horizon=6, lam=0.002)
    >>> MPC1(horizon=0)
    Traceback (most recent call last):
    ...
    ValueError: horizon must be an integer in [1, 60], got 0
    """

    name = "MPC1"
    inputs = ("f",)

    def __init__(self, horizon: int = 6, lam: float = 0.002, f_min: float = 0.1, f_max: float = 1.0,
                 solver: str = "sqpmethod", solver_options: dict | None = None, forecast: str = "profile",
                 compiled: bool = False):
        given = solver_options
        self.newton = check_choice("solver", solver, SOLVERS + ("newton",)) == "newton"
        if self.newton:
            if type(self) is not MPC1:
                raise ValueError(f"solver='newton' solves MPC1's own NLP only, not {type(self).__name__}'s")
            solver = "sqpmethod"   # the SQP solves the days the Newton solver does not (fastmpc)
        if solver == "sqpmethod" and (solver_options is None or isinstance(solver_options, dict)):
            # MPC1 has bounds only: eigenvalue reflection convexifies its QPs more reliably than
            # regularisation (with one fast-growing fish, "regularize" hit max_iter on 9 days of
            # 336; "eigen-reflect" on none, at the same optimum). MPC2's constraints need "regularize".
            solver_options = {"convexify_strategy": "eigen-reflect", **(solver_options or {})}
        super().__init__(horizon, solver, solver_options)
        self.options_given = dict(given or {})   # the caller's solver_options, for __repr__
        self.lam = check_real("lam", lam, 0.0)
        self.f_min = check_real("f_min", f_min, 0.0, 1.0)
        self.f_max = check_real("f_max", f_max, 0.0, 1.0)
        if not self.f_min < self.f_max:
            raise ValueError(f"f_min must be < f_max, got f_min={f_min}, f_max={f_max}")
        self.forecast = check_choice("forecast", forecast, FORECASTS)
        self.compiled = check_bool("compiled", compiled)

    #: NLP parameters after the state, the water forecast and the reference (AdaptiveMPC1: theta).
    _EXTRA_PARAMETERS = 0

    def _prediction_params(self, extra=None):
        """The model MPC1 predicts with: its ``params`` (AdaptiveMPC1 scales them by theta)."""
        return self.params

    def _build(self):
        import casadi as ca

        N = self.horizon
        F = ca.SX.sym("f", N)
        P = ca.SX.sym("p", 2 + 4 * N + self._EXTRA_PARAMETERS)   # xi0, n, T(N), DO(N), UIA(N), ref(N), extra
        xi, n = P[0], P[1]
        T, DO, UIA, ref = (P[2 + i * N: 2 + (i + 1) * N] for i in range(4))
        p = self._prediction_params(P[2 + 4 * N:])
        J = 0
        for k in range(N):   # paper Eq. 8: the stage cost of each predicted morning (metrics.stage_cost)
            xi = model.step_biomass(xi, n, F[k], T[k], DO[k], UIA[k], p, ops=model.CASADI)
            J += _stage_cost(xi / n, ref[k], F[k], self.lam)
        return F, P, J, None, np.full(N, self.f_min), np.full(N, self.f_max), np.zeros(0), np.zeros(0)

    def _cache_key(self, params):
        return (self.horizon, self.lam, self.f_min, self.f_max, self.solver_name, repr(self.solver_options), params,
                self.compiled)   # solver="newton" shares the SQP's entry: the SQP is its fallback

    def _cached(self, params) -> dict:
        """The solver (and friends) for this configuration and model, built on first use."""
        import casadi as ca

        key = self._cache_key(params)
        entry = _MPC1_CACHE.get(key)
        if entry is None:
            builder = copy.copy(self)
            builder.params = params
            x, p, f, _, lbx, ubx, lbg, ubg = builder._build()
            solver = ca.nlpsol("mpc", self.solver_name, {"x": x, "p": p, "f": f}, self.solver_options)
            if self.compiled:
                solver = _compiled_solver(solver, self.solver_name, self.solver_options, key)
            entry = {"solver": solver,
                     "cost_function": ca.Function("cost", [x, p], [f]), "bounds": (lbx, ubx, lbg, ubg),
                     "nlp": (x, p, f)}
            if len(_MPC1_CACHE) >= _MPC1_CACHE_SIZE:
                _MPC1_CACHE.pop(next(iter(_MPC1_CACHE)))
            _MPC1_CACHE[key] = entry
        return entry

    def lockstep_functions(self, params):
        """(solver, KKT residual function, tol_du, tol_pr) for :mod:`fishlib.batching`.

        Parameters
        ----------
        params : Params
            The controller's model of the plant.
        """
        import casadi as ca

        entry = self._cached(params)
        if "kkt" not in entry:
            x, p, f = entry["nlp"]
            lam, lo, hi = (ca.SX.sym(k, x.numel()) for k in ("lam", "lo", "hi"))
            du = ca.norm_inf(ca.gradient(f, x) + lam)
            pr = ca.norm_inf(ca.fmax(ca.fmax(lo - x, x - hi), 0))
            entry["kkt"] = ca.Function("kkt", [x, p, lam, lo, hi], [du, pr])
        opts = self.solver_options
        tol_du = float(opts.get("tol_du", opts.get("ipopt.tol", 1e-6)))
        tol_pr = float(opts.get("tol_pr", opts.get("ipopt.tol", 1e-6)))
        return entry["solver"], entry["kkt"], tol_du, tol_pr

    def setup(self, scenario, params) -> None:
        Controller.setup(self, scenario, params)
        entry = self._cached(params)
        self.solver, self.cost_function = entry["solver"], entry["cost_function"]
        self._lbx, self._ubx, self._lbg, self._ubg = entry["bounds"]
        self._retry, self._first = None, 0   # MPC1 has no second solver (_MPC.setup is not called)
        self._plan = None
        self._lam_x = np.zeros(self.horizon)
        self._lam_g = np.zeros(0)
        self.solve_log = []
        # the profiles padded once with their last value past the season (see _pad)
        N = self.horizon
        self._padded = {k: np.concatenate([np.asarray(getattr(scenario, k), float),
                                           np.full(N + 1, float(getattr(scenario, k)[-1]))])
                        for k in ("T", "DO", "UIA", "reference")}
        self._estimate = None     # (biomass, fish, deaths carry) the model predicted for this morning
        self._applied = None      # yesterday's (f, T, DO, UIA)
        self._carry = 0.0         # the model's fractional deaths carried into today (deaths_rule="accumulate")
        if self.newton:
            from .fastmpc import NewtonSolver

            self._newton = NewtonSolver(self.horizon, self.lam, params)

    @property
    def runs_in_lockstep(self) -> bool:
        """True but for ``solver="newton"``, whose solve is cheaper than the lockstep threads' handoffs.

        Measured (issue 21, benchmarks/bench_sweep.py): 23-28 Newton seasons per CPU second one
        by one against 14 in lockstep. AdaptiveMPC1 inherits it.

        Examples
        --------
        >>> MPC1().runs_in_lockstep, MPC1(solver="newton").runs_in_lockstep
        (True, False)
        """
        return not self.newton

    def lockstep_batcher(self, params, n):
        """The lockstep batch of ``solver="newton"`` (:class:`fastmpc.NewtonLockstep`); None otherwise.

        ``params`` (a :class:`fishlib.Params`) and ``n`` (seasons, an integer >= 1) are checked
        whichever the solver.

        Parameters
        ----------
        params : Params
            The controller's model of the plant.
        n : int
            Seasons in the batch (>= 1).
        """
        check_instance("params", params, Params, "a fishlib Params")
        check_int("n", n, 1)
        if not self.newton:
            return None
        from .fastmpc import NewtonLockstep, NewtonSolver

        return NewtonLockstep(NewtonSolver(self.horizon, self.lam, params), n)

    def _solve(self, obs, pvec, x0):
        """``solver="newton"``: the projected Newton solver; a day it does not solve goes to the SQP."""
        if not self.newton:
            return super()._solve(obs, pvec, x0)
        t0 = time.perf_counter()
        x, _, it, status = self._newton.solve_one(x0, pvec, self._lbx, self._ubx)
        dt = time.perf_counter() - t0
        if status != 0:   # the SQP decides, with its own status and fallback
            return super()._solve(obs, pvec, x0)
        self._plan = x.reshape(self.horizon, 1)
        self.solve_log.append(SolveRecord(obs.day, "ok", "Solve_Succeeded", it, dt))
        self._end_of_season(obs)
        return self._plan, "ok", dt

    def parameters(self, obs: Observation, biomass_g: float | None = None) -> np.ndarray:
        """The NLP parameter vector of a morning: state, water forecast, reference.

        Parameters
        ----------
        obs : Observation
            This morning's observation.
        biomass_g : float, optional
            The biomass to solve from (:meth:`state_estimate`); None: the observation's.
        """
        N, i, pad = self.horizon, obs.index, self._padded
        if self.forecast == "persistence":
            T, DO, UIA = np.full(N, obs.T), np.full(N, obs.DO), np.full(N, obs.UIA)
        else:
            T, DO, UIA = pad["T"][i:i + N].copy(), pad["DO"][i:i + N].copy(), pad["UIA"][i:i + N].copy()
            T[0], DO[0], UIA[0] = obs.T, obs.DO, obs.UIA
        xi = obs.biomass_g if biomass_g is None else biomass_g
        return np.concatenate([[xi, obs.alive], T, DO, UIA, pad["reference"][i + 1:i + 1 + N]])

    def state_estimate(self, obs: Observation) -> float:
        """This morning's biomass as MPC1 sees it: the sample's, or its model's between weighings.

        Between weighings the prediction model (:meth:`_prediction_params`, AdaptiveMPC1's
        adapted one) steps yesterday's estimate with yesterday's feeding and water; the mean
        weight it predicts times the fish counted this morning is the estimate.

        Parameters
        ----------
        obs : Observation
            This morning's observation of the season set up by ``setup``.
        """
        if obs.sampled or self._estimate is None or self._applied is None:
            return obs.biomass_g
        xi, n, carry = self._estimate
        xi_new, n_new, _, _ = _step_day_scalar(float(xi), int(n), *self._applied, self._prediction_params(), carry)
        w = xi_new / n_new if n_new > 0 else obs.weight_g
        return w * obs.alive

    def _fallback_plan(self, obs):
        if self._plan is None:
            return np.full((self.horizon, 1), self.f_max)
        return self._shifted()

    def _solve_lockstep(self, obs, pvec, x0, batcher, pid):
        """``_solve`` through a :class:`fishlib.batching.LockstepSolver`: same plan, same status."""
        xs, lam_x, passed, dt = batcher.solve(pid, x0, pvec, self._lbx, self._ubx, self._lam_x)
        if not passed:   # the ordinary path decides, with the solver's own status and fallback
            with CASADI_LOCK:
                return self._solve(obs, pvec, x0)
        self._lam_x = lam_x.copy()
        self._plan = np.clip(xs, self._lbx, self._ubx).reshape(1, self.horizon).T
        self.solve_log.append(SolveRecord(obs.day, "ok", "Solve_Succeeded", -1, dt))
        self._end_of_season(obs)   # earlier days may have failed even if this one passed
        return self._plan, "ok", dt

    def make_step(self, obs: Observation) -> Decision:
        xi = self.state_estimate(obs)
        x0 = np.full(self.horizon, self.f_max) if self._plan is None else self._shifted()[:, 0]
        pvec = self.parameters(obs, xi)
        lockstep = getattr(self, "_lockstep", None)
        if lockstep is None:
            with CASADI_LOCK:   # the cached solver may be shared with other threads
                plan, status, dt = self._solve(obs, pvec, x0)
        else:
            plan, status, dt = self._solve_lockstep(obs, pvec, x0, *lockstep)
        f = float(plan[0, 0])
        self._estimate, self._applied = (xi, obs.alive, self._carry), (f, obs.T, obs.DO, obs.UIA)
        # the deaths rule's carry of the model, advanced with the fish count observed (the plant's)
        self._carry = float(model.daily_deaths(obs.alive, obs.UIA, self.params, self._carry)[1])
        return Decision(f=f, status=status, solve_time_s=dt)

    def _repr_args(self) -> str:
        """Every argument that changes behaviour: horizon and lam always, the others when not the default."""
        args = [f"horizon={self.horizon}", f"lam={self.lam}"]
        args += [f"{k}={v!r}" for k, v, d in (("f_min", self.f_min, 0.1), ("f_max", self.f_max, 1.0),
                                              ("solver", "newton" if self.newton else self.solver_name, "sqpmethod"),
                                              ("solver_options", self.options_given, {}),
                                              ("forecast", self.forecast, "profile"),
                                              ("compiled", self.compiled, False)) if v != d]
        return ", ".join(args)

    def __repr__(self) -> str:
        return f"MPC1({self._repr_args()})"


#: MPC2's default water targets, bounds and daily rate limits (our choices; the paper gives none).
MPC2_TARGETS = {"T": 29.7, "DO": 5.0, "UIA": 0.03}
MPC2_BOUNDS = {"f": (0.1, 1.0), "T": (24.0, 34.0), "DO": (1.0, 8.0), "UIA": (0.0, 0.06)}
MPC2_RATES = {"f": None, "T": 1.0, "DO": 1.0, "UIA": 0.05}
#: MPC2's SQP iteration cap; a day the SQP does not solve within it is retried with IPOPT.
MPC2_SQP_MAX_ITER = 30


class MPC2(_MPC):
    """MPC of feeding and water quality (paper Eq. 9), N = 5, lambdas (0.001, 0.2, 0.5, 0.5).

    Decision variables per day: f (-), T (degC), DO (mg/L), UIA (mg/L). Cost::

        sum_k ((w_k - w_ref,k)/w_ref,k)**2 + lam1 f**2 + lam2 (T - T_d)**2
              + lam3 (DO - DO_d)**2 + lam4 ((UIA - UIA_d)/UIA_d)**2.

    Our choices where the paper is silent (defaults in :data:`MPC2_TARGETS`,
    :data:`MPC2_BOUNDS`, :data:`MPC2_RATES`):

    * Targets T_d = 29.7 degC (the pond's mean, T_opt of the Cases), DO_d = 5 mg/L (well above
      DO_crit = 1, a common aeration set point), UIA_d = 0.03 mg/L (half of UIA_crit = 0.06).
    * Bounds T in [24, 34] degC (T_min to a warm pond), DO in [1, 8] mg/L (critical value to
      near saturation at 30 degC), UIA in [0, 0.06] mg/L (never above critical), f in [0.1, 1].
    * Rate limits |Delta u| per day: 1 degC, 1 mg/L, 0.05 mg/L; f unlimited (None).
    * How the control relates to the scenario's water: MPC2 *sets* T, DO and UIA directly
      (heating/cooling, aeration, water exchange), within the bounds and rate limits. The
      first day's rate limits start from the day-1 uncontrolled water (clipped to the
      bounds); the uncontrolled profile plays no further role. ``Decision`` carries T, DO,
      UIA and ``simulate`` applies them to the plant: the paper's loop (``pond=None``, kept
      for the reproduction's Tables 1-3), in which MPC2 is immune to any water disturbance
      by construction. With ``simulate(..., pond=fishlib.pond.Pond())`` (issue 20, the
      study's mode) the same T, DO, UIA are *setpoints*: the pond turns them into heater,
      aerator and exchange actions within its capacities and ramp, expecting a forecast of
      the weather, and the water the fish meet is the pond's result (energy and exchanged
      water in the season's summary). MPC2's prediction still assumes its setpoints are met.
    * The prediction holds the number of fish; inside the bounds sigma = v = 1 (DO >= DO_crit,
      UIA <= UIA_crit), so the water's effect on growth is through tau(T) and on the biomass
      through the continuous mortality term k1(UIA).

    ``retry=True`` (default) solves a day the first solver fails with the other one (IPOPT
    for the SQP, the SQP for IPOPT) before falling back (see the module docstring); ``solve_stats()``
    says which solver solved each day (``return_status`` such as
    ``"sqpmethod:Maximum_Iterations_Exceeded; ipopt:Solve_Succeeded"``).

    ``smooth=eps`` replaces fmin/fmax in the *prediction* model by smooth approximations
    (error <= eps/2 in sigma and v, see :func:`smooth_ops`); ``None`` uses the exact model.

    Parameters
    ----------
    horizon : int
        Days predicted, N in [1, 60] (the paper's 5).
    lams : sequence of 4 float
        Weights of f, T, DO and UIA in the cost (the paper's 0.001, 0.2, 0.5, 0.5; >= 0).
    targets : dict, optional
        Targets of ``T``, ``DO``, ``UIA`` overriding :data:`MPC2_TARGETS`.
    bounds : dict, optional
        (low, high) bounds of ``f``, ``T``, ``DO``, ``UIA`` overriding :data:`MPC2_BOUNDS`.
    rates : dict, optional
        Largest daily change of each input (None: unlimited) overriding :data:`MPC2_RATES`.
    smooth : float, optional
        eps of the smooth fmin/fmax of the prediction (:func:`smooth_ops`), in (0, 1]; None: the
        exact model.
    solver : str
        ``"sqpmethod"`` (default) or ``"ipopt"``.
    solver_options : dict, optional
        Options merged into ``SOLVER_OPTIONS[solver]``.
    retry : bool
        Solve a failed day with the other solver before falling back.

    Examples
    --------
    >>> import fishlib as fl
    >>> sc = fl.case(3)
    >>> three = sc.first_days(3)
    >>> fl.simulate(three, MPC2(horizon=3)).summary["failed_solves"]
    0
    >>> MPC2(targets={"UIA": 0.0})
    Traceback (most recent call last):
    ...
    ValueError: targets['UIA'] must be a finite number in (0.0, inf], got 0.0
    """

    name = "MPC2"
    inputs = ("f", "T", "DO", "UIA")

    def __init__(self, horizon: int = 5, lams=(0.001, 0.2, 0.5, 0.5), targets: dict | None = None,
                 bounds: dict | None = None, rates: dict | None = None, smooth: float | None = None,
                 solver: str = "sqpmethod", solver_options: dict | None = None, retry: bool = True):
        given = solver_options
        if solver == "sqpmethod" and (solver_options is None or isinstance(solver_options, dict)):
            # fail fast: the SQP's successful solves take <= 19 iterations at N = 5 and 10 fish;
            # a day that needs more goes to the IPOPT retry instead of burning 100 iterations
            solver_options = {"max_iter": MPC2_SQP_MAX_ITER, **(solver_options or {})}
        super().__init__(horizon, solver, solver_options)
        self.options_given = dict(given or {})   # the caller's solver_options, for __repr__
        self.retry = check_bool("retry", retry)  # retry a failed day with the other solver
        self._retry_name = next(k for k in SOLVERS if k != solver) if retry else None
        self.lams = check_reals("lams", lams, 4, 0.0)  # lam1..lam4
        targets, bounds, rates = (check_keys(k, v, self.inputs) for k, v in
                                  (("targets", targets), ("bounds", bounds), ("rates", rates)))
        b = dict(MPC2_BOUNDS, **bounds)
        limits = {"f": (0.0, 1.0), "DO": (0.0, math.inf), "UIA": (0.0, math.inf)}
        self.bounds = {k: check_pair(f"bounds['{k}']", b[k], *limits.get(k, (-math.inf, math.inf)))
                       for k in self.inputs}
        t = dict(MPC2_TARGETS, **targets)
        self.targets = {k: check_real(f"targets['{k}']", t[k], *self.bounds[k]) for k in ("T", "DO", "UIA")}
        check_real("targets['UIA']", self.targets["UIA"], 0.0, lo_open=True)  # the cost divides by it
        r = dict(MPC2_RATES, **rates)
        self.rates = {k: (None if r[k] is None else check_real(f"rates['{k}']", r[k], 0.0, lo_open=True))
                      for k in self.inputs}
        self.smooth = None if smooth is None else check_real("smooth", smooth, 0.0, 1.0, lo_open=True)
        self._u_prev = None

    def _build(self):
        import casadi as ca

        N, p = self.horizon, self.params
        ops = model.CASADI if self.smooth is None else smooth_ops(self.smooth)
        U = {k: ca.SX.sym(k, N) for k in self.inputs}
        X = ca.vertcat(*(U[k] for k in self.inputs))
        P = ca.SX.sym("p", 2 + N + 4)        # xi0, n, ref(N), u_prev (f, T, DO, UIA)
        xi, n, ref, uprev = P[0], P[1], P[2:2 + N], P[2 + N:]
        l1, l2, l3, l4 = self.lams
        tg = self.targets
        J = l1 * ca.sumsqr(U["f"]) + l2 * ca.sumsqr(U["T"] - tg["T"]) + l3 * ca.sumsqr(U["DO"] - tg["DO"]) \
            + l4 * ca.sumsqr((U["UIA"] - tg["UIA"]) / tg["UIA"])
        for k in range(N):
            xi = model.step_biomass(xi, n, U["f"][k], U["T"][k], U["DO"][k], U["UIA"][k], p, ops=ops)
            J += ((xi / n - ref[k]) / ref[k]) ** 2
        # rate limits: u_0 - u_prev, u_k - u_{k-1}
        g, lbg, ubg = [], [], []
        for j, k in enumerate(self.inputs):
            if self.rates[k] is None:
                continue
            g.append(U[k] - ca.vertcat(uprev[j], U[k][:-1]))
            lbg += [-self.rates[k]] * N
            ubg += [self.rates[k]] * N
        G = ca.vertcat(*g) if g else None
        lbx = np.concatenate([np.full(N, self.bounds[k][0]) for k in self.inputs])
        ubx = np.concatenate([np.full(N, self.bounds[k][1]) for k in self.inputs])
        return X, P, J, G, lbx, ubx, np.array(lbg, float), np.array(ubg, float)

    def setup(self, scenario, params) -> None:
        super().setup(scenario, params)
        # rate limits of day 1 start from the uncontrolled day-1 water, clipped to the bounds
        first = {"f": self.bounds["f"][1], "T": scenario.T[0], "DO": scenario.DO[0], "UIA": scenario.UIA[0]}
        self._u_prev = np.array([np.clip(first[k], *self.bounds[k]) for k in self.inputs], float)

    def parameters(self, obs: Observation) -> np.ndarray:
        """The NLP parameter vector of a morning: state, reference and yesterday's inputs (the rate limits).

        Parameters
        ----------
        obs : Observation
            This morning's observation.
        """
        ref = self._pad(self.scenario.reference, obs.index + 1, self.horizon)
        return np.concatenate([[obs.biomass_g, obs.alive], ref, self._u_prev])

    def _fallback_plan(self, obs):
        if self._plan is None:   # hold the previous setting: always within the rate limits
            return np.tile(self._u_prev, (self.horizon, 1))
        return self._shifted()

    def make_step(self, obs: Observation) -> Decision:
        x0 = np.tile(self._u_prev, (self.horizon, 1)) if self._plan is None else self._shifted()
        plan, status, dt = self._solve(obs, self.parameters(obs), x0.T.ravel())
        u = plan[0]
        self._u_prev = u.copy()
        return Decision(f=float(u[0]), T=float(u[1]), DO=float(u[2]), UIA=float(u[3]), status=status,
                        solve_time_s=dt)

    def __repr__(self) -> str:
        args = [f"horizon={self.horizon}", f"lams={self.lams}"]
        defaults = (("targets", self.targets, MPC2_TARGETS), ("bounds", self.bounds, MPC2_BOUNDS),
                    ("rates", self.rates, MPC2_RATES))
        for name, value, default in defaults:   # only the entries that differ from the defaults
            changed = {k: v for k, v in value.items() if v != default[k]}
            if changed:
                args.append(f"{name}={changed!r}")
        args += [f"{k}={v!r}" for k, v, d in (("smooth", self.smooth, None), ("solver", self.solver_name, "sqpmethod"),
                                              ("solver_options", self.options_given, {}),
                                              ("retry", self.retry, True)) if v != d]
        return f"MPC2({', '.join(args)})"
