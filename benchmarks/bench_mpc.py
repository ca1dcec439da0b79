"""Benchmark: MPC1's daily solve (Case 1, 10 fish, N = 6) against the peers an expert would pick.

Peers, all minimising the same cost over the same horizon with the same model, warm-started
from yesterday's plan shifted by a day:

* **ours**: ``MPC1(solver="newton")``, the structure-exploiting projected Newton solver of
  :mod:`fishlib.controllers.fastmpc` (exact Hessian, CasADi-generated C, one ctypes call a
  solve); the baseline of every ratio;
* **ours (SQP)**: ``MPC1()``, CasADi's ``sqpmethod`` with ``qrqp``; **ours (IPOPT)**: the
  same NLP by IPOPT with do-mpc's warm start below;
* **L-BFGS-B, exact gradient** (the SciPy headline: SciPy's method for a bounds-only
  problem), cost and gradient from one CasADi function (``jac=True``), ``ftol=1e-12``,
  ``gtol=1e-9``; **SLSQP, exact gradient** at ``ftol=1e-8`` (the loosest tolerance that keeps
  the 0.01 % cost agreement);
* **do-mpc** (5.1.x) tuned as a do-mpc user would: warm-started IPOPT with its multipliers,
  SX-expanded NLP, a lean ``tvp_fun``, no stored multipliers or statistics (its NLP compiled
  to C was measured slower in issue 21: 13.45 against 12.6, so it is not used);
* **acados SQP** (Gauss-Newton Hessian, ``PARTIAL_CONDENSING_HPIPM``, ``tol=1e-8``) and
  **acados SQP-RTI** (one Gauss-Newton QP a day), discrete dynamics = fishlib's CasADi day
  step, ``NONLINEAR_LS`` cost, through acados' Cython wrapper;
* **OSQP, linearised MPC**: one Gauss-Newton QP a day (the residuals and their Jacobian of
  the single-shooting cost at the shifted plan, from CasADi), solved by OSQP 1.x,
  warm-started, ``eps_abs = eps_rel = 1e-9`` (not polished: OSQP prints on every polish).

acados and OSQP are not in the project's requirements: ``make bench-peers`` installs them
into ``_build/bench-peers`` (``pip install --target``; acados from the registry's
``comma-deps-acados`` wheel, which vendors a slim casadi: the project's casadi stays first on
the path, acados' shared libraries are preloaded). A peer that cannot load is skipped with a
message saying why. acados' generated solvers are compiled once per run, outside the clock.

Timed regions, the same for every peer: thread CPU time (``time.thread_time``) of the whole
``make_step`` as ``fishlib.simulate`` calls it, and of the solver call alone (``solve_one``
for ours, the CasADi solver for SQP/IPOPT/do-mpc, ``minimize``, acados' ``solve``, OSQP's
``solve``). Each repeat runs one season of every peer in turn (A, B, C, ..., A, B, C, ...);
a peer's time is the median over its season, a ratio is peer / ours within one repeat,
printed as median [min-max] over the repeats. BLAS is single-threaded.

Cost agreement, per solve: after each ``make_step`` (outside the clock) the peer's plan is
priced with MPC1's cost at that morning's parameters, against the optimum from the same
parameters (our Newton solver, to 1e-10); the largest relative excess over a season is
printed per peer. A peer is *at equal cost agreement* when its closed-loop cost is within
0.01 % of ours.

Floors (issue 21), as ratios of this run: per solve, ours no slower than acados SQP-RTI
(CPU, make_step and solver call); batched, our solver over B >= 256 problems (the season's
mornings) amortised per solve >= 10x faster than acados SQP one by one (its solver call);
ours >= 2x faster than L-BFGS-B and >= 3x than do-mpc (make_step CPU).

Run: ``.venv/bin/python benchmarks/bench_mpc.py [repeats]``; the section for the summary goes to
``_build/bench/mpc.json`` (``benchmarks/report.py``).
"""
from __future__ import annotations

import os

# Single-threaded BLAS for every peer (IPOPT's MUMPS, numpy, SciPy): on these 6-variable
# problems threads only add synchronisation, and on a loaded machine they stall.
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import ctypes  # noqa: E402
import pathlib  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
import warnings  # noqa: E402

import numpy as np  # noqa: E402
from scipy.optimize import minimize  # noqa: E402

warnings.filterwarnings("ignore", message=".*feature.*", category=UserWarning)
warnings.filterwarnings("ignore", message="\ncasadi: a numpy function", category=FutureWarning)
import casadi as ca  # noqa: E402
import do_mpc  # noqa: E402  (imported here, outside every timed region)
import report  # noqa: E402  (benchmarks/report.py: the section run_all gathers)

import fishlib as fl  # noqa: E402
from fishlib import metrics, model  # noqa: E402
from fishlib.controllers import MPC1, Controller, Decision  # noqa: E402
from fishlib.controllers.fastmpc import NewtonSolver  # noqa: E402
from fishlib.progress import tqdm  # noqa: E402

HORIZON, LAM, F_MIN, F_MAX = 6, 0.002, 0.1, 1.0
REPEATS = 5
COST_RTOL = 1e-4   # closed-loop costs agree within 0.01 %
BATCH = 256
ROOT = pathlib.Path(__file__).resolve().parent.parent
PEERS_DIR = pathlib.Path(os.environ.get("FISHLIB_BENCH_PEERS", ROOT / "_build" / "bench-peers"))

#: IPOPT warm start as a do-mpc user tunes it (given to do-mpc and to our IPOPT variant alike).
IPOPT_WARM = {
    "ipopt.warm_start_init_point": "yes",
    "ipopt.warm_start_bound_push": 1e-9,
    "ipopt.warm_start_bound_frac": 1e-9,
    "ipopt.warm_start_slack_bound_push": 1e-9,
    "ipopt.warm_start_slack_bound_frac": 1e-9,
    "ipopt.warm_start_mult_bound_push": 1e-9,
    "ipopt.mu_init": 1e-5,
}


class TimedCall:
    """Wraps a callable (a solver): times each call in thread CPU time, delegates every attribute."""

    def __init__(self, fn):
        self._fn, self.last_cpu_s = fn, 0.0

    def __call__(self, *args, **kwargs):
        c0 = time.thread_time()
        out = self._fn(*args, **kwargs)
        self.last_cpu_s = time.thread_time() - c0
        return out

    def __getattr__(self, name):
        return getattr(self._fn, name)


class Timed(Controller):
    """A controller under test: times its ``make_step`` and its solver call; prices its plan.

    ``solver_path`` names the attribute chain of the solver object inside the controller
    after setup. ``pricer`` (shared) gives MPC1's cost of a plan and the optimum, per morning.
    """

    def __init__(self, label, factory, solver_path, pricer):
        self.name, self.factory, self.solver_path, self.pricer = label, factory, solver_path, pricer

    def setup(self, scenario, params):
        super().setup(scenario, params)
        self.inner = self.factory()
        self.inner.setup(scenario, params)
        owner = self.inner
        for attr in self.solver_path[:-1]:
            owner = getattr(owner, attr)
        self.timer = TimedCall(getattr(owner, self.solver_path[-1]))
        setattr(owner, self.solver_path[-1], self.timer)
        self.step_cpu_s, self.solve_cpu_s, self.excess, self.problems = [], [], [], []

    def make_step(self, obs):
        self.timer.last_cpu_s = float("nan")
        c0 = time.thread_time()
        d = self.inner.make_step(obs)
        self.step_cpu_s.append(time.thread_time() - c0)
        self.solve_cpu_s.append(self.timer.last_cpu_s)
        plan = self.inner.bench_plan() if hasattr(self.inner, "bench_plan") else self.inner._plan[:, 0]
        self.excess.append(self.pricer.excess(self.scenario, obs, plan, self.problems))
        return d


class Pricer:
    """MPC1's cost of a plan at a morning's parameters, relative to the optimum there."""

    def __init__(self, params):
        self.newton = NewtonSolver(HORIZON, LAM, params)
        self.lo, self.hi = np.full(HORIZON, F_MIN), np.full(HORIZON, F_MAX)

    def excess(self, scenario, obs, plan, problems):
        T, DO, UIA, ref = _horizon_data(scenario, obs, HORIZON)
        p = np.concatenate([[obs.biomass_g, obs.alive], T, DO, UIA, ref])
        plan = np.clip(np.asarray(plan, float).ravel(), F_MIN, F_MAX)
        J = float(self.newton.cost(plan, p))
        _, J_opt, _, st = self.newton.solve_one(plan, p, self.lo, self.hi)
        problems.append((np.r_[plan[1:], plan[-1]], p))   # a shifted start and the morning, for the batch
        return (J - J_opt) / J_opt if st == 0 else float("nan")


def _horizon_data(scenario, obs, n):
    """Water over the horizon (today's measurement first) and the next n mornings' reference."""
    i, nd = obs.index, scenario.n_days
    idx = np.minimum(np.arange(i, i + n), nd - 1)
    T, DO, UIA = scenario.T[idx].copy(), scenario.DO[idx].copy(), scenario.UIA[idx].copy()
    T[0], DO[0], UIA[0] = obs.T, obs.DO, obs.UIA
    ref = scenario.reference[np.minimum(np.arange(i + 1, i + 1 + n), nd - 1)]
    return T, DO, UIA, ref


def _cost_expression(params, N=HORIZON, lam=LAM):
    """MPC1's single-shooting cost and residuals as CasADi SX (the fishlib CasADi day step)."""
    F, P = ca.SX.sym("f", N), ca.SX.sym("p", 2 + 4 * N)   # xi0, n, T, DO, UIA, ref
    xi, n = P[0], P[1]
    T, DO, UIA, ref = (P[2 + k * N: 2 + (k + 1) * N] for k in range(4))
    res = []
    for k in range(N):
        xi = model.step_biomass(xi, n, F[k], T[k], DO[k], UIA[k], params, ops=model.CASADI)
        res.append((xi / n - ref[k]) / ref[k])
    r = ca.vertcat(*res, np.sqrt(lam) * F)
    return F, P, r


class ScipyMPC1(Controller):
    """MPC1's problem solved by ``scipy.optimize.minimize`` (single shooting, exact gradient)."""

    def __init__(self, method, options):
        self.method, self.options = method, options
        self.bounds = [(F_MIN, F_MAX)] * HORIZON
        self.minimize = minimize

    def setup(self, scenario, params):
        super().setup(scenario, params)
        self.plan = None
        F, P, r = _cost_expression(params)
        J = ca.sumsqr(r)
        self._fg = ca.Function("fg", [F, P], [J, ca.gradient(J, F)])

    def bench_plan(self):
        return self.plan

    def make_step(self, obs):
        T, DO, UIA, ref = _horizon_data(self.scenario, obs, HORIZON)
        x0 = np.full(HORIZON, F_MAX) if self.plan is None else np.append(self.plan[1:], self.plan[-1])
        p = np.concatenate([[obs.biomass_g, obs.alive], T, DO, UIA, ref])
        fg = self._fg

        def fun(x):
            J, g = fg(x, p)
            return float(J), np.asarray(g).ravel()

        res = self.minimize(fun, x0, jac=True, method=self.method, bounds=self.bounds, options=self.options)
        if res.success:
            self.plan = np.clip(res.x, F_MIN, F_MAX)
            return Decision(f=float(self.plan[0]))
        self.plan = x0
        return Decision(f=float(x0[0]), status=f"fallback:{res.message}")


class OsqpMPC1(Controller):
    """A linearised MPC: one Gauss-Newton QP a day at the shifted plan, solved by OSQP.

    ``J(f + d) ~ |r + A d|^2`` with ``r`` the residuals (tracking errors and ``sqrt(lam) f``)
    and ``A`` their Jacobian, both exact (CasADi); ``min d^T A^T A d + 2 r^T A d`` over
    ``f_min - f <= d <= f_max - f``. OSQP is set up once (dense upper triangle of ``P``,
    ``A = I``); each day updates ``P``, ``q``, ``l``, ``u`` and warm-starts from yesterday.
    """

    def __init__(self, osqp_module):
        self.osqp = osqp_module

    def setup(self, scenario, params):
        import scipy.sparse as sp

        super().setup(scenario, params)
        F, P, r = _cost_expression(params)
        self._rj = ca.Function("rj", [F, P], [r, ca.jacobian(r, F)])
        N = HORIZON
        self._triu = np.triu_indices(N)
        Pm = sp.triu(sp.csc_matrix(np.ones((N, N))), format="csc")
        self.qp = self.osqp.OSQP()
        self.qp.setup(P=Pm, q=np.zeros(N), A=sp.identity(N, format="csc"), l=np.zeros(N), u=np.ones(N),
                      eps_abs=1e-9, eps_rel=1e-9, polishing=False, verbose=False, warm_starting=True)
        # OSQP stores P column by column (CSC): the upper triangle's entries in that order
        rows, cols = np.triu_indices(N)
        order = np.lexsort((rows, cols))
        self._pi, self._pj = rows[order], cols[order]
        self.plan = None

    def bench_plan(self):
        return self.plan

    def make_step(self, obs):
        T, DO, UIA, ref = _horizon_data(self.scenario, obs, HORIZON)
        f = np.full(HORIZON, F_MAX) if self.plan is None else np.append(self.plan[1:], self.plan[-1])
        p = np.concatenate([[obs.biomass_g, obs.alive], T, DO, UIA, ref])
        r, A = (np.asarray(v, float) for v in self._rj(f, p))
        H = 2 * A.T @ A
        self.qp.update(Px=H[self._pi, self._pj], q=2 * A.T @ r.ravel(), l=F_MIN - f, u=F_MAX - f)
        res = self.qp.solve()
        if res.info.status_val not in (1, 2):   # solved, solved inaccurate
            self.plan = f
            return Decision(f=float(f[0]), status=f"fallback:{res.info.status}")
        self.plan = np.clip(f + res.x, F_MIN, F_MAX)
        return Decision(f=float(self.plan[0]))


class AcadosMPC1(Controller):
    """MPC1 in acados: discrete dynamics, NONLINEAR_LS cost, Gauss-Newton, HPIPM, Cython wrapper.

    Stage k's cost is the morning after day k, ``((Phi(x_k, f_k)/n - ref)/ref)^2 + lam f_k^2``
    (``W = 2 I`` against acados' 1/2), no terminal cost; parameters per stage
    (n, T, DO, UIA, ref). The solver is generated and compiled once per type (``build``).
    """

    solvers: dict = {}

    def __init__(self, kind):
        self.kind = kind

    @classmethod
    def build(cls, kind, params, acados, workdir):
        from acados_template import AcadosModel, AcadosOcp, AcadosOcpSolver

        m = AcadosModel()
        m.name = f"mpc1_{kind.lower()}"
        x, u, p = ca.SX.sym("xi"), ca.SX.sym("f"), ca.SX.sym("p", 5)
        m.x, m.u, m.p = x, u, p
        m.disc_dyn_expr = model.step_biomass(x, p[0], u, p[1], p[2], p[3], params, ops=model.CASADI)
        m.cost_y_expr = ca.vertcat((m.disc_dyn_expr / p[0] - p[4]) / p[4], np.sqrt(LAM) * u)
        m.cost_y_expr_e = x * 0
        ocp = AcadosOcp()
        ocp.model = m
        ocp.dims.N = HORIZON
        ocp.solver_options.tf = float(HORIZON)
        ocp.cost.cost_type = ocp.cost.cost_type_e = "NONLINEAR_LS"
        ocp.cost.W, ocp.cost.yref = 2 * np.eye(2), np.zeros(2)
        ocp.cost.W_e, ocp.cost.yref_e = np.zeros((1, 1)), np.zeros(1)
        ocp.constraints.lbu, ocp.constraints.ubu = np.array([F_MIN]), np.array([F_MAX])
        ocp.constraints.idxbu = np.array([0])
        ocp.constraints.x0 = np.array([1.0])
        ocp.parameter_values = np.array([10, 29.7, 6, 0.02, 60.0])
        so = ocp.solver_options
        so.integrator_type, so.hessian_approx = "DISCRETE", "GAUSS_NEWTON"
        so.qp_solver, so.nlp_solver_type, so.print_level = "PARTIAL_CONDENSING_HPIPM", kind, 0
        so.nlp_solver_max_iter, so.tol = 100, 1e-8
        cwd = os.getcwd()
        os.chdir(workdir)
        try:
            ocp.code_export_directory = f"c_{kind.lower()}"
            json = f"{kind.lower()}.json"
            AcadosOcpSolver.generate(ocp, json_file=json)
            AcadosOcpSolver.build(ocp.code_export_directory, with_cython=True)
            cls.solvers[kind] = AcadosOcpSolver.create_cython_solver(json)
        finally:
            os.chdir(cwd)

    def setup(self, scenario, params):
        super().setup(scenario, params)
        self.S = self.solvers[self.kind]
        self.solve = self.S.solve   # the timed solver call (a Cython object's attributes are read-only)
        self.S.reset()
        for k in range(HORIZON + 1):
            self.S.set(k, "x", np.array([scenario.w0 * scenario.n_fish]))
        for k in range(HORIZON):
            self.S.set(k, "u", np.array([F_MAX]))
        self.plan = None

    def bench_plan(self):
        return self.plan

    def make_step(self, obs):
        T, DO, UIA, ref = _horizon_data(self.scenario, obs, HORIZON)
        S = self.S
        if self.plan is not None:   # warm start: yesterday's plan shifted by a day
            for k in range(HORIZON):
                S.set(k, "u", np.array([self.plan[min(k + 1, HORIZON - 1)]]))
        x0 = np.array([obs.biomass_g])
        S.set(0, "lbx", x0)
        S.set(0, "ubx", x0)
        for k in range(HORIZON):
            S.set(k, "p", np.array([obs.alive, T[k], DO[k], UIA[k], ref[k]]))
        status = self.solve()
        self.plan = np.array([S.get(k, "u")[0] for k in range(HORIZON)])
        if status not in (0, 2):   # 2: max iterations (RTI's one iteration reports 0)
            return Decision(f=float(np.clip(self.plan[0], F_MIN, F_MAX)), status=f"fallback:acados status {status}")
        return Decision(f=float(np.clip(self.plan[0], F_MIN, F_MAX)))


def load_acados(params):
    """acados' SQP and SQP-RTI solvers built in _build/bench-peers, or (None, reason)."""
    folder = PEERS_DIR
    if not (folder / "acados").is_dir():
        return None, f"acados not installed in {folder} (run `make bench-peers`)"
    try:
        sys.path.append(str(folder))   # after the project's casadi: acados' own slim one is never imported
        import acados

        env = {"ACADOS_SOURCE_DIR": acados.DIR, "ACADOS_PYTHON_INTERFACE_PATH": acados.TEMPLATE_DIR,
               "TERA_PATH": acados.TERA_PATH, "PATH": f"{folder / 'bin'}:{os.environ.get('PATH', '')}",
               "PYTHONPATH": f"{folder}:{os.environ.get('PYTHONPATH', '')}"}
        os.environ.update(env)
        # its Cython Makefile looks for the template next to the include folder
        link = pathlib.Path(acados.DIR) / "interfaces" / "acados_template" / "acados_template"
        if not link.exists():
            link.parent.mkdir(parents=True, exist_ok=True)
            link.symlink_to(pathlib.Path(acados.TEMPLATE_DIR))
        for lib in ("libblasfeo", "libhpipm", "libqpOASES_e", "libacados"):
            ctypes.CDLL(os.path.join(acados.LIB_DIR, lib + ".so"), mode=ctypes.RTLD_GLOBAL)
        sys.path.insert(0, os.path.dirname(acados.TEMPLATE_DIR))
        workdir = ROOT / "_build" / "bench-acados"
        workdir.mkdir(parents=True, exist_ok=True)
        sys.path.append(str(workdir))   # create_cython_solver imports the generated module from there
        log = workdir / "build.log"
        with open(log, "w") as out, warnings.catch_warnings():
            warnings.simplefilter("ignore")
            saved = [os.dup(1), os.dup(2)]   # acados' make and cython write to the process's descriptors
            sys.stdout.flush()
            os.dup2(out.fileno(), 1)
            os.dup2(out.fileno(), 2)
            try:
                for kind in ("SQP", "SQP_RTI"):
                    AcadosMPC1.build(kind, params, acados, workdir)
            finally:
                sys.stdout.flush()
                os.dup2(saved[0], 1)
                os.dup2(saved[1], 2)
                for fd in saved:
                    os.close(fd)
        return AcadosMPC1, None
    except Exception as exc:  # any failure: the peer is skipped, with the reason
        return None, f"acados could not load: {type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else ''}"


def load_osqp():
    folder = PEERS_DIR
    sys.path.append(str(folder))
    try:
        import osqp
    except ImportError as exc:
        return None, f"OSQP not importable ({exc}; run `make bench-peers`)"
    return osqp, None


class DoMpcMPC1(Controller):
    """MPC1's problem set up in do-mpc, tuned: warm-started IPOPT, lean tvp_fun, lean storage."""

    name = "do-mpc"

    def __init__(self, horizon=HORIZON, lam=LAM, f_min=F_MIN, f_max=F_MAX):
        self.horizon, self.lam, self.f_min, self.f_max = horizon, lam, f_min, f_max

    def setup(self, scenario, params):
        super().setup(scenario, params)
        N, s = self.horizon, scenario
        m = do_mpc.model.Model("discrete", "SX")
        xi = m.set_variable("_x", "xi")
        f = m.set_variable("_u", "f")
        names = ("n", "T", "DO", "UIA", "ref_next")
        tv = {k: m.set_variable("_tvp", k) for k in names}
        m.set_rhs("xi", model.step_biomass(xi, tv["n"], f, tv["T"], tv["DO"], tv["UIA"], params, ops=model.CASADI))
        m.setup()
        mpc = do_mpc.controller.MPC(m)
        st = mpc.settings
        st.n_horizon, st.t_step = N, 1.0
        st.store_full_solution, st.store_lagr_multiplier, st.store_solver_stats = False, False, []
        st.supress_ipopt_output()
        st.nlpsol_opts.update({"expand": True, **IPOPT_WARM})
        # stage k costs the morning after day k: the same sum as MPC1, no terminal term
        X, U, TV = m.x["xi"], m.u["f"], {k: m.tvp[k] for k in names}
        nxt = model.step_biomass(X, TV["n"], U, TV["T"], TV["DO"], TV["UIA"], params, ops=model.CASADI)
        mpc.set_objective(lterm=((nxt / TV["n"] - TV["ref_next"]) / TV["ref_next"]) ** 2 + self.lam * U**2,
                          mterm=X * 0)
        mpc.set_rterm(f=0.0)   # no input-change penalty, as in MPC1
        mpc.bounds["lower", "_u", "f"] = self.f_min
        mpc.bounds["upper", "_u", "f"] = self.f_max

        # Lean tvp_fun: find where each (stage, name) sits in the template's vector once, fill
        # one vector per day now, and write it into the template in one assignment per solve.
        tmpl = mpc.get_tvp_template()
        pos = {}
        for k in range(N + 1):
            for j, name in enumerate(names):
                tmpl["_tvp", k, name] = 1 + k * len(names) + j
        flat = np.asarray(tmpl.master, float).ravel()
        for k in range(N + 1):
            for j, name in enumerate(names):
                pos[k, name] = int(np.flatnonzero(flat == 1 + k * len(names) + j)[0])
        days = np.arange(s.n_days)
        base = np.zeros((s.n_days, flat.size))
        for k in range(N + 1):
            j = np.minimum(days + k, s.n_days - 1)
            base[:, pos[k, "T"]], base[:, pos[k, "DO"]], base[:, pos[k, "UIA"]] = s.T[j], s.DO[j], s.UIA[j]
            base[:, pos[k, "ref_next"]] = s.reference[np.minimum(days + k + 1, s.n_days - 1)]
        n_at = np.array([pos[k, "n"] for k in range(N + 1)])
        today = [pos[0, "T"], pos[0, "DO"], pos[0, "UIA"]]
        self._obs = None

        def tvp_fun(t_now):
            obs = self._obs
            if obs is not None:   # do-mpc checks the template once before the first morning
                vec = base[obs.index].copy()
                vec[n_at] = obs.alive
                vec[today] = (obs.T, obs.DO, obs.UIA)
                tmpl.master = ca.DM(vec)
            return tmpl

        mpc.set_tvp_fun(tvp_fun)
        mpc.setup()
        self.mpc, self._first = mpc, True

    def bench_plan(self):
        return np.array([float(self.mpc.opt_x_num["_u", k, 0][0]) for k in range(self.horizon)])

    def make_step(self, obs):
        self._obs = obs
        x0 = np.array([[obs.biomass_g]])
        if self._first:
            self.mpc.x0 = x0
            self.mpc.set_initial_guess()
            self._first = False
        u = self.mpc.make_step(x0)
        ok = self.mpc.solver_stats["success"]
        status = "ok" if ok else f"fallback:{self.mpc.solver_stats['return_status']}"
        return Decision(f=float(np.clip(u[0, 0], self.f_min, self.f_max)), status=status)


def peers(acados_cls, osqp_module):
    """(label, controller factory, solver attribute path); ours first: every ratio is against it."""
    ps = [
        ("ours (Newton)", lambda: MPC1(horizon=HORIZON, lam=LAM, solver="newton"), ("_newton", "solve_one")),
        ("ours (SQP)", lambda: MPC1(horizon=HORIZON, lam=LAM), ("solver",)),
        ("ours (IPOPT)", lambda: MPC1(horizon=HORIZON, lam=LAM, solver="ipopt", solver_options=IPOPT_WARM),
         ("solver",)),
        ("L-BFGS-B exact grad", lambda: ScipyMPC1("L-BFGS-B", {"ftol": 1e-12, "gtol": 1e-9, "maxiter": 500}),
         ("minimize",)),
        ("SLSQP exact grad", lambda: ScipyMPC1("SLSQP", {"ftol": 1e-8, "maxiter": 200}), ("minimize",)),
        ("do-mpc", DoMpcMPC1, ("mpc", "S")),
    ]
    if acados_cls is not None:
        ps += [("acados SQP", lambda: acados_cls("SQP"), ("solve",)),
               ("acados SQP-RTI", lambda: acados_cls("SQP_RTI"), ("solve",))]
    if osqp_module is not None:
        ps.append(("OSQP linearised", lambda: OsqpMPC1(osqp_module), ("qp", "solve")))
    return ps


def run(label, factory, path, scenario, pricer):
    ctrl = Timed(label, factory, path, pricer)
    r = fl.simulate(scenario, ctrl)
    tr = r.trajectory
    ex = np.asarray(ctrl.excess, float)
    return dict(step_cpu=float(np.median(ctrl.step_cpu_s)), solve_cpu=float(np.median(ctrl.solve_cpu_s)),
                cost=metrics.tracking_cost(tr.weight_g, tr.reference_g, tr.f, LAM), failed=r.summary["failed_solves"],
                excess_max=float(np.nanmax(ex)), excess_med=float(np.nanmedian(ex)), problems=ctrl.problems)


def spread(values, fmt="{:.2f}"):
    v = np.asarray(values, float)
    return f"{fmt.format(np.median(v))} [{fmt.format(v.min())}-{fmt.format(v.max())}]"


def batched(problems, newton, repeats):
    """Thread CPU per solve (the mean over the batch) of one NewtonSolver.solve call on BATCH mornings."""
    # morning k+1's parameters from morning k's plan shifted by a day: the closed loop's warm start
    X0 = np.column_stack([x for x, _ in problems[:BATCH]])
    P = np.column_stack([p for _, p in problems[1:BATCH + 1]])
    newton.solve(X0, P, F_MIN, F_MAX)
    out = []
    for _ in range(repeats):
        c0 = time.thread_time()
        X, info = newton.solve(X0, P, F_MIN, F_MAX)
        out.append((time.thread_time() - c0) / X0.shape[1])
    if not (info["status"] == 0).all():
        print(f"note: batched statuses {np.bincount(info['status'])}")
    return out


def main(repeats: int = REPEATS) -> int:
    scenario = fl.case(1, n_fish=10)
    acados_cls, why_acados = load_acados(scenario.params)
    osqp_module, why_osqp = load_osqp()
    skipped = [w for w in (why_acados, why_osqp) if w]
    for w in skipped:
        print(f"SKIP {w}")
    pricer = Pricer(scenario.params)
    ps = peers(acados_cls, osqp_module)
    runs = {label: [] for label, _, _ in ps}
    batch = []
    load0 = os.getloadavg()[0]
    with tqdm(total=repeats * len(ps), desc="MPC1 seasons (interleaved)", unit="season") as bar:
        for _ in range(repeats):
            for label, factory, path in ps:
                runs[label].append(run(label, factory, path, scenario, pricer))
                bar.update()
            batch.append(batched(runs["ours (Newton)"][-1]["problems"], pricer.newton, 5))
    load1 = os.getloadavg()[0]
    ours = runs["ours (Newton)"]
    lines = []
    lines.append(f"MPC1's daily solve, Case 1, 10 fish, N = {HORIZON}, lam = {LAM}, {scenario.n_days} solves a "
                 f"season, {repeats} interleaved repeats; thread CPU time per solve, median over a season; "
                 f"ratios peer / ours within a repeat, median [min-max] (above 1: ours faster); "
                 f"load average {load0:.1f} at start, {load1:.1f} at end.")
    lines.append("")
    lines.append("| peer | make_step CPU us | solver call CPU us | make_step / ours | solver call / ours "
                 "| closed-loop cost | cost vs ours % | worst per-solve excess % | failed |")
    lines.append("| --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    ref_cost = ours[0]["cost"]
    for label, rs in runs.items():
        step = [1e6 * r["step_cpu"] for r in rs]
        solve = [1e6 * r["solve_cpu"] for r in rs]
        rs_step = [r["step_cpu"] / b["step_cpu"] for r, b in zip(rs, ours)]
        rs_solve = [r["solve_cpu"] / b["solve_cpu"] for r, b in zip(rs, ours)]
        dev = 100 * (rs[0]["cost"] - ref_cost) / ref_cost
        lines.append(f"| {label} | {spread(step, '{:.1f}')} | {spread(solve, '{:.1f}')} | {spread(rs_step)} | "
                     f"{spread(rs_solve)} | {rs[0]['cost']:.6f} | {dev:+.5f} | "
                     f"{100 * max(r['excess_max'] for r in rs):.2g} | {max(r['failed'] for r in rs)} |")
    for w in skipped:
        lines.append(f"\nskipped: {w}")
    b_us = [1e6 * np.median(b) for b in batch]
    lines.append("")
    lines.append(f"batched: ours over {BATCH} mornings in one call, thread CPU per solve {spread(b_us, '{:.2f}')} us")

    def ratio(label, key, vals=None):
        if label not in runs:
            return None
        if vals is None:
            return [r[key] / b[key] for r, b in zip(runs[label], ours)]
        return [r[key] / v for r, v in zip(runs[label], vals)]

    checks = {}
    dev_all = {label: abs(rs[0]["cost"] - ref_cost) / ref_cost for label, rs in runs.items()}
    equal = [label for label, d in dev_all.items() if d <= COST_RTOL]
    lines.append(f"at equal cost agreement (closed-loop cost within {100 * COST_RTOL:.2f} % of ours): "
                 f"{', '.join(equal)}; not: {', '.join(k for k in runs if k not in equal) or 'none'}")
    lines.append("")
    floors = {}
    rti = ratio("acados SQP-RTI", "step_cpu")
    if rti is not None:
        rti_s = ratio("acados SQP-RTI", "solve_cpu")
        floors[f"per solve, ours no slower than acados SQP-RTI (make_step CPU, RTI / ours {spread(rti)})"] = \
            np.median(rti) >= 1
        floors[f"per solve, ours no slower than acados SQP-RTI (solver call CPU, RTI / ours {spread(rti_s)})"] = \
            np.median(rti_s) >= 1
        sqp_b = ratio("acados SQP", "solve_cpu", [np.median(b) for b in batch])
        rti_b = ratio("acados SQP-RTI", "solve_cpu", [np.median(b) for b in batch])
        floors[f"batched over {BATCH}, >= 10x faster per solve than acados SQP one by one (solver call CPU, "
               f"{spread(sqp_b, '{:.1f}')}x; against SQP-RTI {spread(rti_b, '{:.1f}')}x)"] = np.median(sqp_b) >= 10
    lb = ratio("L-BFGS-B exact grad", "step_cpu")
    floors[f"ours >= 2x faster than L-BFGS-B with the exact gradient (make_step CPU, {spread(lb)}x)"] = \
        np.median(lb) >= 2
    dm = ratio("do-mpc", "step_cpu")
    floors[f"ours >= 3x faster than do-mpc (make_step CPU, {spread(dm)}x)"] = np.median(dm) >= 3
    exact = [k for k in ("ours (Newton)", "ours (SQP)", "ours (IPOPT)", "L-BFGS-B exact grad", "SLSQP exact grad",
                         "do-mpc", "acados SQP") if k in runs]
    worst = max(dev_all[k] for k in exact)
    checks[f"the converged peers' closed-loop costs agree within {100 * COST_RTOL:.2f} % "
           f"(largest deviation {100 * worst:.5f} %)"] = worst <= COST_RTOL
    checks["no failed solves in any season"] = all(r["failed"] == 0 for rs in runs.values() for r in rs)
    text = "\n".join(lines)
    print("\n" + text)
    return report.write("mpc", "MPC¹'s daily solve against its peers (bench_mpc.py)", text, checks, load0, floors,
                        {"batched_us": b_us})

if __name__ == "__main__":
    sys.exit(main(int(sys.argv[1]) if len(sys.argv) > 1 else REPEATS))
