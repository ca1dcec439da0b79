"""Benchmark: full-season MPC1 closed loop (Case 1, 10 fish) with three implementations.

(a) fishlib's MPC1 (CasADi nlpsol, built once, warm-started; default solver sqpmethod+qrqp,
    and, for information, the same controller with IPOPT),
(b) SciPy ``minimize(method="SLSQP")`` single shooting with the numpy model (finite-difference
    gradients, as a user without algorithmic differentiation would write it),
(c) do-mpc 5.1.2, discrete-time model with the fishlib CasADi step as the right-hand side.

All three minimise the same cost over the same horizon with the same model. Prints the median
time per solve, the season's total wall time, the closed-loop cost
(fishlib.metrics.tracking_cost of each Result) and the speed ratios. Floors checked here:
ours >= 20x faster than SLSQP and >= 3x faster than do-mpc per solve, full season <= 2 s.

Run: ``.venv/bin/python benchmarks/bench_mpc.py`` (about a minute: SLSQP is the slow one).
"""
from __future__ import annotations

import sys
import time
import warnings

import numpy as np
from scipy.optimize import minimize

import fishlib as fl
from fishlib import metrics, model
from fishlib.controllers import MPC1, Controller, Decision

HORIZON, LAM = 6, 0.002


class SlsqpMPC1(Controller):
    """MPC1's problem solved by SciPy SLSQP, single shooting with the numpy model."""

    name = "MPC1 (SLSQP)"

    def __init__(self, horizon=HORIZON, lam=LAM, f_min=0.1, f_max=1.0):
        self.horizon, self.lam, self.bounds = horizon, lam, [(f_min, f_max)] * horizon
        self.f_max = f_max

    def setup(self, scenario, params):
        super().setup(scenario, params)
        self.plan = None

    def cost(self, fs, xi0, n, T, DO, UIA, ref):
        J, xi = self.lam * float(np.dot(fs, fs)), xi0
        for k in range(self.horizon):
            xi = model.step_biomass(xi, n, fs[k], T[k], DO[k], UIA[k], self.params)
            J += ((xi / n - ref[k]) / ref[k]) ** 2
        return J

    def make_step(self, obs):
        N, s, i = self.horizon, self.scenario, obs.index
        idx = np.minimum(np.arange(i, i + N), s.n_days - 1)
        T, DO, UIA = s.T[idx].copy(), s.DO[idx].copy(), s.UIA[idx].copy()
        T[0], DO[0], UIA[0] = obs.T, obs.DO, obs.UIA
        ref = s.reference[np.minimum(np.arange(i + 1, i + 1 + N), s.n_days - 1)]
        x0 = np.full(N, self.f_max) if self.plan is None else np.append(self.plan[1:], self.plan[-1])
        t0 = time.perf_counter()
        res = minimize(self.cost, x0, args=(obs.biomass_g, obs.alive, T, DO, UIA, ref), method="SLSQP",
                       bounds=self.bounds, options={"ftol": 1e-10, "maxiter": 200})
        dt = time.perf_counter() - t0
        if res.success:
            self.plan = np.clip(res.x, 0.1, 1.0)
            return Decision(f=float(self.plan[0]), solve_time_s=dt)
        self.plan = x0
        return Decision(f=float(x0[0]), status=f"fallback:{res.message}", solve_time_s=dt)


class DoMpcMPC1(Controller):
    """MPC1's problem set up in do-mpc: discrete model, the fishlib CasADi step as rhs."""

    name = "MPC1 (do-mpc)"

    def __init__(self, horizon=HORIZON, lam=LAM, f_min=0.1, f_max=1.0):
        self.horizon, self.lam, self.f_min, self.f_max = horizon, lam, f_min, f_max

    def setup(self, scenario, params):
        import do_mpc

        super().setup(scenario, params)
        m = do_mpc.model.Model("discrete")
        xi = m.set_variable("_x", "xi")
        f = m.set_variable("_u", "f")
        tv = {k: m.set_variable("_tvp", k) for k in ("n", "T", "DO", "UIA", "ref_next")}
        nxt = model.step_biomass(xi, tv["n"], f, tv["T"], tv["DO"], tv["UIA"], params, ops=model.CASADI)
        m.set_rhs("xi", nxt)
        m.setup()
        mpc = do_mpc.controller.MPC(m)
        mpc.settings.n_horizon = self.horizon
        mpc.settings.t_step = 1.0
        mpc.settings.store_full_solution = False
        mpc.settings.supress_ipopt_output()
        # stage k costs the morning after day k: same sum as fishlib's MPC1, no terminal term
        # (do-mpc's setup() replaces the symbols: rebuild the step from model.x/u/tvp)
        X, U, TV = m.x["xi"], m.u["f"], {k: m.tvp[k] for k in tv}
        nxt = model.step_biomass(X, TV["n"], U, TV["T"], TV["DO"], TV["UIA"], params, ops=model.CASADI)
        lterm = ((nxt / TV["n"] - TV["ref_next"]) / TV["ref_next"]) ** 2 + self.lam * U**2
        mpc.set_objective(lterm=lterm, mterm=X * 0)
        mpc.set_rterm(f=0.0)   # no input-change penalty, as in MPC1
        mpc.bounds["lower", "_u", "f"] = self.f_min
        mpc.bounds["upper", "_u", "f"] = self.f_max
        tmpl = mpc.get_tvp_template()
        s, self._obs = scenario, None

        def tvp_fun(t_now):
            obs = self._obs
            if obs is None:   # do-mpc checks the template once before the first morning
                return tmpl
            i = obs.index
            for k in range(self.horizon + 1):
                j = min(i + k, s.n_days - 1)
                tmpl["_tvp", k, "n"] = obs.alive
                tmpl["_tvp", k, "T"] = obs.T if k == 0 else s.T[j]
                tmpl["_tvp", k, "DO"] = obs.DO if k == 0 else s.DO[j]
                tmpl["_tvp", k, "UIA"] = obs.UIA if k == 0 else s.UIA[j]
                tmpl["_tvp", k, "ref_next"] = s.reference[min(i + k + 1, s.n_days - 1)]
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
        t0 = time.perf_counter()
        u = self.mpc.make_step(x0)
        dt = time.perf_counter() - t0
        ok = self.mpc.solver_stats["success"]
        status = "ok" if ok else f"fallback:{self.mpc.solver_stats['return_status']}"
        return Decision(f=float(np.clip(u[0, 0], self.f_min, self.f_max)), status=status, solve_time_s=dt)


def run(controller, scenario):
    t0 = time.perf_counter()
    r = fl.simulate(scenario, controller)
    total = time.perf_counter() - t0
    tr = r.trajectory
    cost = metrics.tracking_cost(tr.weight_g, tr.reference_g, tr.f, LAM)
    return dict(name=controller.name, median_s=float(np.median(tr.solve_time_s)), total_s=total, cost=cost,
                failed=r.summary["failed_solves"], food=r.summary["food_g"], rmse=r.summary["rmse_pct"])


def main():
    # do-mpc's optional features (ONNX, opcua, torch) warn at import; its internals call numpy
    # on CasADi values, which CasADi 3.8 flags with a FutureWarning: neither concerns us here
    warnings.filterwarnings("ignore", message=".*feature.*", category=UserWarning)
    warnings.filterwarnings("ignore", message="\ncasadi: a numpy function", category=FutureWarning)
    scenario = fl.case(1, n_fish=10)
    ipopt = MPC1(horizon=HORIZON, lam=LAM, solver="ipopt")
    ipopt.name = "MPC1 (ours,IPOPT)"
    rows = [run(MPC1(horizon=HORIZON, lam=LAM), scenario), run(SlsqpMPC1(), scenario),
            run(DoMpcMPC1(), scenario), run(ipopt, scenario)]
    ours = rows[0]
    print(f"Full-season MPC1 closed loop, Case 1, 10 fish, N={HORIZON}, lam={LAM}, {scenario.n_days} solves")
    print(f"{'controller':16s} {'median/solve':>13s} {'total':>8s} {'cost':>10s} {'food g':>8s} "
          f"{'RMSE %':>7s} {'failed':>6s} {'x ours (median)':>16s}")
    for r in rows:
        print(f"{r['name']:16s} {1e3 * r['median_s']:10.3f} ms {r['total_s']:7.2f}s {r['cost']:10.5f} "
              f"{r['food']:8.1f} {r['rmse']:7.3f} {r['failed']:6d} {r['median_s'] / ours['median_s']:15.1f}x")
    slsqp, dompc = rows[1], rows[2]
    print(f"ratios (median per solve): SLSQP/ours {slsqp['median_s'] / ours['median_s']:.1f}, "
          f"do-mpc/ours {dompc['median_s'] / ours['median_s']:.1f}, IPOPT/ours {rows[3]['median_s'] / ours['median_s']:.1f}; "
          f"total: SLSQP/ours {slsqp['total_s'] / ours['total_s']:.1f}, do-mpc/ours {dompc['total_s'] / ours['total_s']:.1f}")
    dev = max(abs(r["cost"] - ours["cost"]) / ours["cost"] for r in rows[1:])
    checks = {
        "ours >= 20x faster than SLSQP (median per solve)": slsqp["median_s"] / ours["median_s"] >= 20,
        "ours >= 3x faster than do-mpc (median per solve)": dompc["median_s"] / ours["median_s"] >= 3,
        "ours: full season <= 2 s (wall, incl. setup)": ours["total_s"] <= 2.0,
        f"closed-loop costs agree within 1 % (max dev {100 * dev:.3f} %)": dev <= 0.01,
    }
    for text, ok in checks.items():
        print(("PASS " if ok else "FAIL ") + text)
    return 0 if all(checks.values()) else 1


if __name__ == "__main__":
    sys.exit(main())
