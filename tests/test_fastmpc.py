"""MPC1's projected Newton solver (fishlib.controllers.fastmpc) against IPOPT and CasADi's derivatives."""
import casadi as ca
import numpy as np
import pytest

import fishlib as fl
from fishlib import Params
from fishlib.batching import run_lockstep
from fishlib.controllers import MPC1
from fishlib.controllers.fastmpc import NewtonSolver, newton_functions

N, LAM = 6, 0.002


def _problems(k, seed=0):
    rng = np.random.default_rng(seed)
    P = []
    for _ in range(k):
        n = rng.integers(5, 30)
        w = rng.uniform(5, 80)
        ref = w * np.cumprod(rng.uniform(1.0, 1.04, N))
        P.append(np.r_[w * n, n, rng.uniform(25, 33, N), rng.uniform(2, 8, N), rng.uniform(0, 0.06, N), ref])
    return np.array(P).T


def test_derivatives_match_casadi_of_mpc1_nlp():
    params = Params.for_cases()
    fgh, _ = newton_functions(N, LAM, params)
    m = MPC1(horizon=N, lam=LAM)
    m.params = params
    F, P, J, *_ = m._build()
    ref = ca.Function("ref", [F, P], [J, ca.gradient(J, F), ca.hessian(J, F)[0]])
    rng = np.random.default_rng(1)
    for p in _problems(5).T:
        f = rng.uniform(0.1, 1.0, N)
        for a, b in zip(fgh(f, p), ref(f, p)):
            a, b = np.asarray(a), np.asarray(b)
            assert np.max(np.abs(a - b)) <= 1e-12 * np.max(np.abs(b))


def test_newton_matches_ipopt_at_known_states():
    params = Params.for_cases()
    s = NewtonSolver(N, LAM, params)
    m = MPC1(horizon=N, lam=LAM)
    m.params = params
    F, P, J, *_ = m._build()
    ipopt = ca.nlpsol("ipopt", "ipopt", {"x": F, "p": P, "f": J},
                      {"print_time": 0, "ipopt.print_level": 0, "ipopt.sb": "yes", "ipopt.tol": 1e-12,
                       "ipopt.bound_relax_factor": 0.0})   # IPOPT relaxes the box by 1e-8 by default
    Ps = _problems(12)
    X, info = s.solve(np.full((N, Ps.shape[1]), 1.0), Ps, 0.1, 1.0)
    assert (info["status"] == 0).all()
    for k in range(Ps.shape[1]):
        sol = ipopt(x0=np.full(N, 0.5), p=Ps[:, k], lbx=0.1, ubx=1.0)
        J_ip, f_ip = float(sol["f"]), np.asarray(sol["x"]).ravel()
        assert abs(info["cost"][k] - J_ip) <= 1e-4 * J_ip        # 0.01 %
        assert info["cost"][k] <= J_ip * (1 + 1e-9)             # and never worse than IPOPT
        assert abs(X[0, k] - f_ip[0]) <= 1e-4 * f_ip[0]          # today's action within 0.01 %


def test_batch_is_bit_identical_to_one_by_one_and_to_the_python_loop():
    params = Params.for_cases()
    s = NewtonSolver(N, LAM, params)
    Ps = _problems(7, seed=3)
    X0 = np.random.default_rng(4).uniform(0.1, 1.0, (N, 7))
    X, info = s.solve(X0, Ps, 0.1, 1.0)
    for k in range(7):
        x, J, it, st = s.solve_one(X0[:, k], Ps[:, k], np.full(N, 0.1), np.full(N, 1.0))
        assert np.array_equal(x, X[:, k]) and J == info["cost"][k] and st == info["status"][k]
    Xp, infop = NewtonSolver(N, LAM, params, compiled=False).solve(X0, Ps, 0.1, 1.0)
    assert np.array_equal(infop["status"], info["status"])
    assert np.max(np.abs(Xp - X)) < 1e-9


def test_a_morning_at_the_rounding_floor_converges():
    # Case 1's morning 177 from morning 176's shifted plan (a small cost, J ~ 9e-4): Armijo's test on
    # J's rounding made the Newton step stall at r ~ 1.09e-10 until max_iter (status 1) before the
    # full step below the rounding floor was taken untested (fastmpc.ROUNDING_FLOOR)
    x0 = np.array([0.27423708188742585, 0.2428048049068174, 0.2045983811191924, 0.15529233901856224, 0.1, 0.1])
    p = np.array([2530.9115655014098, 10.0, 33.35784854066619, 33.59218550933845, 33.77757598693215,
                  33.91168858062548, 33.9928367467388, 34.019999999999996, 2.4504844339512086,
                  2.3909157412340143, 2.3117449009293667, 2.21694186955878, 2.111260466978159,
                  2.0000000000000027, 0.04, 0.04, 0.04, 0.04, 0.04, 0.04, 254.87214285714288,
                  255.95142857142858, 257.0307142857143, 258.11, 259.18928571428575, 260.2685714285714])
    params = Params.for_cases()
    for compiled in (True, False):
        X, info = NewtonSolver(N, LAM, params, compiled=compiled).solve(x0, p, 0.1, 1.0)
        assert info["status"][0] == 0 and info["iterations"][0] <= 4 and info["residual"][0] <= 1e-10
    m = MPC1(horizon=N, lam=LAM)
    m.params = params
    F, P, J, *_ = m._build()
    sol = ca.nlpsol("ipopt", "ipopt", {"x": F, "p": P, "f": J},
                    {"print_time": 0, "ipopt.print_level": 0, "ipopt.sb": "yes", "ipopt.tol": 1e-12,
                     "ipopt.bound_relax_factor": 0.0})(x0=x0, p=p, lbx=0.1, ubx=1.0)
    assert abs(info["cost"][0] - float(sol["f"])) <= 1e-9 * float(sol["f"])
    assert X[-1, 0] == 0.1 and X[-2, 0] > 0.15   # the last day at its bound, the one before free


def test_closed_loop_agrees_with_sqp_and_lockstep_with_one_by_one():
    sc = fl.case(1, n_fish=10).first_days(40)
    a = fl.simulate(sc, MPC1(solver="newton"))
    b = fl.simulate(sc, MPC1())
    assert a.summary["failed_solves"] == 0
    assert abs(a.summary["final_weight_g"] - b.summary["final_weight_g"]) <= 1e-5 * b.summary["final_weight_g"]
    seasons = [sc, fl.case(3, n_fish=10).first_days(40)]
    jobs = [lambda c, s=s: fl.simulate(s, c) for s in seasons]
    together = run_lockstep(jobs, MPC1(solver="newton"), sc.params)
    alone = [fl.simulate(s, MPC1(solver="newton")) for s in seasons]
    for t, o in zip(together, alone):
        assert np.array_equal(t.trajectory.f.to_numpy(), o.trajectory.f.to_numpy())


def test_failed_newton_day_goes_to_the_sqp(monkeypatch):
    """Newton allowed one step: the days it does not converge are solved by the SQP, none fails."""
    original, failed = NewtonSolver.solve_one, []

    def capped(self, x0, p, lo, hi):
        self.max_iter = 1
        out = original(self, x0, p, lo, hi)
        failed.append(out[3] != 0)
        return out

    monkeypatch.setattr(NewtonSolver, "solve_one", capped)
    sc = fl.case(1, n_fish=10).first_days(30)
    c = MPC1(solver="newton")
    r = fl.simulate(sc, c)
    assert 0 < sum(failed) < len(failed)          # some days needed the SQP, some did not
    assert r.summary["failed_solves"] == 0
    ref = fl.simulate(sc, MPC1())
    assert np.max(np.abs(r.trajectory.f.to_numpy() - ref.trajectory.f.to_numpy())) < 1e-4


def test_bad_input():
    with pytest.raises(ValueError, match="solver"):
        MPC1(solver="newtn")
    with pytest.raises(ValueError, match="tol"):
        NewtonSolver(N, LAM, Params.for_cases(), tol=0.0)
    from fishlib.controllers import AdaptiveMPC1
    with pytest.raises(ValueError, match="MPC1's own NLP"):
        AdaptiveMPC1(solver="newton")
