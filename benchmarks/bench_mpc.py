"""Benchmark: full-season MPC1 closed loop (Case 1, 10 fish, N = 6) against SciPy and do-mpc.

Peers, all minimising the same cost over the same horizon with the same model:

* **ours**: fishlib's :class:`~fishlib.controllers.MPC1`, CasADi ``nlpsol`` built once,
  warm-started (default solver: CasADi's SQP ``sqpmethod`` with the active-set QP ``qrqp``);
* **ours, IPOPT**: the same NLP solved by IPOPT with the warm-start options do-mpc gets
  below; it separates the algorithm (SQP against IPOPT) from the framework;
* **SLSQP, exact gradient** (the headline SciPy peer): ``scipy.optimize.minimize(method=
  "SLSQP")``, single shooting, cost and gradient from one CasADi function (``jac=True``),
  as a SciPy user with algorithmic differentiation writes it. MPC1 has bounds only (no
  general constraints), so there is no constraint Jacobian to give; SLSQP takes the bounds;
* **SLSQP, finite differences**: the same with the numpy model and SciPy's
  finite-difference gradient, as a user without algorithmic differentiation writes it;
* **do-mpc** (5.1.x): a discrete-time model whose right-hand side is the fishlib CasADi
  step, tuned as a do-mpc user would: IPOPT warm start from the previous solution and its
  multipliers (``warm_start_init_point``, bound pushes 1e-9, ``mu_init`` 1e-5), an
  SX-expanded NLP, a lean ``tvp_fun`` (one precomputed vector per day, written into the
  template in one assignment), no stored multipliers or solver statistics. do-mpc is
  imported once, before anything is timed.

Two timed regions, the same for every peer: the whole ``make_step`` of the controller as
``fishlib.simulate`` calls it (parameter assembly, warm start, solve, do-mpc's data
bookkeeping), and the solver call alone (the CasADi solver object's call for ours and
do-mpc, ``minimize`` for SLSQP), measured by the same wrapper. Setup (building the NLP) is
outside both. Both regions are timed in wall time and in the CPU time of the calling thread
(``time.thread_time``): on a loaded machine a long solve is preempted more often than a short
one, so wall-time medians inflate the slower peers more than ours; CPU time does not count
the waiting. On an idle machine the two agree (every peer is single-threaded here).

Each repeat runs one season of every peer, in turn (A, B, C, ..., A, B, C, ...), so that
the load of a shared machine falls on all peers alike; a peer's time per solve is the median
over its season, a ratio is peer / ours within one repeat, and we print the median and the
min-max over the repeats. (Interleaving day by day, which we tried, evicts each peer's
caches between its solves and, with one other peer, made our time per solve 1.5-2x longer;
season by season keeps the steady state a timing loop measures.) BLAS runs
single-threaded for every peer. Closed-loop costs
(fishlib.metrics.tracking_cost) must agree within 0.01 %. Floors checked: ours at least
2x faster than SLSQP with the exact gradient and 3x faster than do-mpc (median ratio of the
whole make_step, CPU time).

Run: ``.venv/bin/python benchmarks/bench_mpc.py [repeats]`` (5 repeats: a few minutes,
SLSQP with finite differences is the slow one).
"""
from __future__ import annotations

import os

# Single-threaded BLAS for every peer (IPOPT's MUMPS, numpy, SciPy): on these 6-variable
# problems threads only add synchronisation, and on a loaded machine they stall.
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import sys  # noqa: E402
import time  # noqa: E402
import warnings  # noqa: E402

import numpy as np  # noqa: E402
from scipy.optimize import minimize  # noqa: E402

# do-mpc's optional features (ONNX, opcua, torch) warn at import; its internals call numpy on
# CasADi values, which CasADi 3.8 flags with a FutureWarning: neither concerns us here.
warnings.filterwarnings("ignore", message=".*feature.*", category=UserWarning)
warnings.filterwarnings("ignore", message="\ncasadi: a numpy function", category=FutureWarning)
import casadi as ca  # noqa: E402
import do_mpc  # noqa: E402  (imported here, outside every timed region)

import fishlib as fl  # noqa: E402
from fishlib import metrics, model  # noqa: E402
from fishlib.controllers import MPC1, Controller, Decision  # noqa: E402
from fishlib.progress import tqdm  # noqa: E402

HORIZON, LAM, F_MIN, F_MAX = 6, 0.002, 0.1, 1.0
REPEATS = 5
COST_RTOL = 1e-4   # closed-loop costs agree within 0.01 %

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
    """Wraps a callable (a solver): times each call, delegates every attribute (``stats()``)."""

    def __init__(self, fn):
        self._fn, self.last_s, self.last_cpu_s = fn, 0.0, 0.0

    def __call__(self, *args, **kwargs):
        t0, c0 = time.perf_counter(), time.thread_time()
        out = self._fn(*args, **kwargs)
        self.last_s, self.last_cpu_s = time.perf_counter() - t0, time.thread_time() - c0
        return out

    def __getattr__(self, name):
        return getattr(self._fn, name)


class Timed(Controller):
    """A controller under test: times its whole ``make_step`` and its solver call.

    ``solver_path`` names the attribute chain of the solver object inside the controller
    after setup, e.g. ``("mpc", "S")`` for do-mpc's CasADi solver.
    """

    def __init__(self, label, factory, solver_path):
        self.name, self.factory, self.solver_path = label, factory, solver_path

    def setup(self, scenario, params):
        self.inner = self.factory()
        self.inner.setup(scenario, params)
        owner = self.inner
        for attr in self.solver_path[:-1]:
            owner = getattr(owner, attr)
        self.timer = TimedCall(getattr(owner, self.solver_path[-1]))
        setattr(owner, self.solver_path[-1], self.timer)
        self.step_s, self.solve_s, self.step_cpu_s, self.solve_cpu_s = [], [], [], []

    def make_step(self, obs):
        self.timer.last_s = self.timer.last_cpu_s = float("nan")
        t0, c0 = time.perf_counter(), time.thread_time()
        d = self.inner.make_step(obs)
        self.step_s.append(time.perf_counter() - t0)
        self.step_cpu_s.append(time.thread_time() - c0)
        self.solve_s.append(self.timer.last_s)
        self.solve_cpu_s.append(self.timer.last_cpu_s)
        return d


def _horizon_data(scenario, obs, n):
    """Water over the horizon (today's measurement first) and the next n mornings' reference."""
    i, nd = obs.index, scenario.n_days
    idx = np.minimum(np.arange(i, i + n), nd - 1)
    T, DO, UIA = scenario.T[idx].copy(), scenario.DO[idx].copy(), scenario.UIA[idx].copy()
    T[0], DO[0], UIA[0] = obs.T, obs.DO, obs.UIA
    ref = scenario.reference[np.minimum(np.arange(i + 1, i + 1 + n), nd - 1)]
    return T, DO, UIA, ref


class SlsqpMPC1(Controller):
    """MPC1's problem solved by SciPy SLSQP, single shooting.

    ``gradient="exact"``: cost and gradient from one CasADi function of the fishlib model
    (``jac=True``); ``gradient="fd"``: the numpy model, SciPy's finite differences.
    """

    def __init__(self, gradient="exact", horizon=HORIZON, lam=LAM, f_min=F_MIN, f_max=F_MAX):
        self.gradient, self.horizon, self.lam = gradient, horizon, lam
        self.f_min, self.f_max, self.bounds = f_min, f_max, [(f_min, f_max)] * horizon
        self.name = f"SLSQP ({gradient})"
        self.minimize = minimize

    def setup(self, scenario, params):
        super().setup(scenario, params)
        self.plan = None
        if self.gradient == "exact":
            N = self.horizon
            F, P = ca.SX.sym("f", N), ca.SX.sym("p", 2 + 4 * N)   # xi0, n, T, DO, UIA, ref
            xi, n = P[0], P[1]
            T, DO, UIA, ref = (P[2 + k * N: 2 + (k + 1) * N] for k in range(4))
            J = self.lam * ca.sumsqr(F)
            for k in range(N):
                xi = model.step_biomass(xi, n, F[k], T[k], DO[k], UIA[k], params, ops=model.CASADI)
                J += ((xi / n - ref[k]) / ref[k]) ** 2
            self._fg = ca.Function("fg", [F, P], [J, ca.gradient(J, F)])

    def _cost_fd(self, fs, xi0, n, T, DO, UIA, ref):
        J, xi = self.lam * float(np.dot(fs, fs)), xi0
        for k in range(self.horizon):
            xi = model.step_biomass(xi, n, fs[k], T[k], DO[k], UIA[k], self.params)
            J += ((xi / n - ref[k]) / ref[k]) ** 2
        return J

    def make_step(self, obs):
        T, DO, UIA, ref = _horizon_data(self.scenario, obs, self.horizon)
        x0 = np.full(self.horizon, self.f_max) if self.plan is None else np.append(self.plan[1:], self.plan[-1])
        opts = {"ftol": 1e-10, "maxiter": 200}
        if self.gradient == "exact":
            p = np.concatenate([[obs.biomass_g, obs.alive], T, DO, UIA, ref])
            fg = self._fg

            def fun(x):
                J, g = fg(x, p)
                return float(J), np.asarray(g).ravel()

            res = self.minimize(fun, x0, jac=True, method="SLSQP", bounds=self.bounds, options=opts)
        else:
            res = self.minimize(self._cost_fd, x0, args=(obs.biomass_g, obs.alive, T, DO, UIA, ref),
                                method="SLSQP", bounds=self.bounds, options=opts)
        if res.success:
            self.plan = np.clip(res.x, self.f_min, self.f_max)
            return Decision(f=float(self.plan[0]))
        self.plan = x0
        return Decision(f=float(x0[0]), status=f"fallback:{res.message}")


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


def peers():
    """(label, controller factory, solver attribute path); ours first: every ratio is against it."""
    return [
        ("ours (SQP)", lambda: MPC1(horizon=HORIZON, lam=LAM), ("solver",)),
        ("ours (IPOPT)", lambda: MPC1(horizon=HORIZON, lam=LAM, solver="ipopt", solver_options=IPOPT_WARM),
         ("solver",)),
        ("SLSQP exact grad", lambda: SlsqpMPC1("exact"), ("minimize",)),
        ("SLSQP finite diff", lambda: SlsqpMPC1("fd"), ("minimize",)),
        ("do-mpc", DoMpcMPC1, ("mpc", "S")),
    ]


def run(label, factory, path, scenario):
    ctrl = Timed(label, factory, path)
    t0 = time.perf_counter()
    r = fl.simulate(scenario, ctrl)
    total = time.perf_counter() - t0
    tr = r.trajectory
    return dict(step=float(np.median(ctrl.step_s)), solve=float(np.median(ctrl.solve_s)),
                step_cpu=float(np.median(ctrl.step_cpu_s)), solve_cpu=float(np.median(ctrl.solve_cpu_s)), total=total,
                cost=metrics.tracking_cost(tr.weight_g, tr.reference_g, tr.f, LAM),
                failed=r.summary["failed_solves"], food=r.summary["food_g"], rmse=r.summary["rmse_pct"])


def spread(values):
    v = np.asarray(values, float)
    return f"{np.median(v):7.2f} [{v.min():.2f}-{v.max():.2f}]"


def main(repeats: int = REPEATS) -> int:
    scenario = fl.case(1, n_fish=10)
    ps = peers()
    runs = {label: [] for label, _, _ in ps}
    with tqdm(total=repeats * len(ps), desc="MPC1 seasons (interleaved)", unit="season") as bar:
        for _ in range(repeats):
            for label, factory, path in ps:
                runs[label].append(run(label, factory, path, scenario))
                bar.update()
    ours = runs["ours (SQP)"]
    print(f"\nFull-season MPC1 closed loop, Case 1, 10 fish, N={HORIZON}, lam={LAM}, {scenario.n_days} solves "
          f"per season, {repeats} interleaved repeats")
    print("per-solve times: median over the season, then median [min-max] over the repeats")
    print(f"{'peer':18s} {'make_step ms':>22s} {'solver call ms':>22s} {'make_step CPU ms':>22s} "
          f"{'solver call CPU ms':>22s} {'season s':>9s} {'cost':>10s} {'food g':>8s} {'RMSE %':>7s} {'failed':>6s}")
    for label, rs in runs.items():
        cols = " ".join(f"{spread([1e3 * r[k] for r in rs]):>22s}" for k in ("step", "solve", "step_cpu", "solve_cpu"))
        print(f"{label:18s} {cols} {np.median([r['total'] for r in rs]):9.2f} {rs[0]['cost']:10.6f} "
              f"{rs[0]['food']:8.1f} {rs[0]['rmse']:7.3f} {max(r['failed'] for r in rs):6d}")

    def ratios(label, key, base=ours):
        return [r[key] / b[key] for r, b in zip(runs[label], base)]

    rows = [("SLSQP exact grad / ours  (headline)", "SLSQP exact grad", ours),
            ("SLSQP finite diff / ours", "SLSQP finite diff", ours),
            ("do-mpc / ours", "do-mpc", ours),
            ("ours IPOPT / ours", "ours (IPOPT)", ours),
            ("do-mpc / ours IPOPT (framework)", "do-mpc", runs["ours (IPOPT)"])]
    med = {}
    for clock, suffix in (("wall time", ""), ("CPU time of the thread", "_cpu")):
        print(f"\nratios of {clock} (peer / ours, per repeat): median [min-max]")
        print(f"{'':34s} {'whole make_step':>22s} {'solver call':>22s}")
        for text, label, base in rows:
            a, b = ratios(label, "step" + suffix, base), ratios(label, "solve" + suffix, base)
            med[text + suffix] = float(np.median(a))
            print(f"{text:34s} {spread(a):>22s} {spread(b):>22s}")
    print("A loaded machine preempts long solves more often than short ones, so wall-time medians "
          "inflate the slower peers' times more than ours; CPU time is not inflated by waiting.")
    print("do-mpc solves with IPOPT: 'ours IPOPT / ours' is the part of its gap that is SQP against IPOPT, "
          "'do-mpc / ours IPOPT' the part that is the framework and its formulation.")

    ref_cost = ours[0]["cost"]
    dev = max(abs(r["cost"] - ref_cost) / ref_cost for rs in runs.values() for r in rs)
    checks = {
        f"closed-loop costs agree within {100 * COST_RTOL:.2f} % (max deviation {100 * dev:.5f} %)": dev <= COST_RTOL,
        "no failed solves in any season": all(r["failed"] == 0 for rs in runs.values() for r in rs),
        "ours >= 2x faster than SLSQP with the exact gradient (median, make_step, CPU time)":
            med["SLSQP exact grad / ours  (headline)_cpu"] >= 2,
        "ours >= 3x faster than do-mpc (median, make_step, CPU time)": med["do-mpc / ours_cpu"] >= 3,
    }
    for text, ok in checks.items():
        print(("PASS " if ok else "FAIL ") + text)
    return 0 if all(checks.values()) else 1


if __name__ == "__main__":
    sys.exit(main(int(sys.argv[1]) if len(sys.argv) > 1 else REPEATS))
