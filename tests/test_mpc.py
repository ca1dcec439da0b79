"""MPC1 / MPC2: optimality against brute force, closed-loop properties, failures survived."""
import warnings

import numpy as np
import pytest

import fishlib as fl
from fishlib import model
from fishlib.controllers import MPC1, MPC2, Observation
from fishlib.controllers.mpc import SolverFailureWarning, smooth_ops


def _obs(s, index, weight, alive=10):
    return Observation(day=index + 1, index=index, weight_g=weight, biomass_g=weight * alive, alive=alive,
                       T=float(s.T[index]), DO=float(s.DO[index]), UIA=float(s.UIA[index]),
                       reference_g=float(s.reference[index]))


def _numpy_cost(s, obs, fs, lam, params):
    """MPC1's cost of the plan(s) ``fs`` (shape (..., N)) with the numpy model: an independent rollout."""
    fs = np.asarray(fs, float)
    N = fs.shape[-1]
    idx = np.minimum(np.arange(obs.index, obs.index + N), s.n_days - 1)
    T, DO, UIA = s.T[idx].copy(), s.DO[idx].copy(), s.UIA[idx].copy()
    T[0], DO[0], UIA[0] = obs.T, obs.DO, obs.UIA
    ref = s.reference[np.minimum(np.arange(obs.index + 1, obs.index + 1 + N), s.n_days - 1)]
    xi = np.full(fs.shape[:-1], obs.biomass_g)
    J = lam * np.sum(fs**2, axis=-1)
    for k in range(N):
        xi = model.step_biomass(xi, obs.alive, fs[..., k], T[k], DO[k], UIA[k], params)
        J = J + ((xi / obs.alive - ref[k]) / ref[k]) ** 2
    return J


def _grid_min(s, obs, lam, params, N):
    """Brute force: a coarse grid over [0.1, 1]^N, then a fine grid around its best point."""
    axes = [np.linspace(0.1, 1.0, 46)] * N                      # spacing 0.02
    for _ in range(2):
        F = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1)
        J = _numpy_cost(s, obs, F, lam, params)
        best = F[np.unravel_index(J.argmin(), J.shape)]
        step = axes[0][1] - axes[0][0]
        axes = [np.linspace(max(0.1, b - step), min(1.0, b + step), 41) for b in best]
    return float(J.min()), best


@pytest.mark.parametrize("solver", ["sqpmethod", "ipopt"])
@pytest.mark.parametrize("index, frac", [(0, 1.0), (40, 0.97), (100, 0.99), (200, 1.0), (334, 1.1)])
def test_mpc1_matches_brute_force_grid(index, frac, solver):
    s, p = fl.case(2), fl.Params.for_cases()
    lam, N = 0.002, 3
    c = MPC1(horizon=N, lam=lam, solver=solver)
    c.setup(s, p)
    obs = _obs(s, index, frac * s.reference[index])
    d = c.make_step(obs)
    assert d.status == "ok"
    plan = c._plan[:, 0]
    J_grid, best = _grid_min(s, obs, lam, p, N)
    J_ours = float(_numpy_cost(s, obs, plan, lam, p))
    # IPOPT stops ~1e-6 inside active bounds; the fine grid (spacing 0.001) is within a
    # second-order error of the optimum: both costs agree to a relative 1e-5
    assert J_ours <= J_grid * (1 + 1e-5)
    assert J_grid <= J_ours * (1 + 1e-5)
    assert np.abs(plan - best).max() < 0.01
    # CasADi's cost of the same plan equals the numpy rollout's
    assert float(c.cost_function(plan, c.parameters(obs))) == pytest.approx(J_ours, rel=1e-10, abs=1e-14)


def test_casadi_prediction_equals_numpy_model():
    import casadi as ca

    p = fl.Params.for_cases()
    xs = ca.SX.sym("x", 6)
    expr = model.step_biomass(xs[0], xs[1], xs[2], xs[3], xs[4], xs[5], p, ops=model.CASADI)
    fun = ca.Function("step", [xs], [expr])
    rng = np.random.default_rng(1)
    for _ in range(50):
        x = [rng.uniform(5, 8000), rng.integers(1, 26), rng.uniform(0.1, 1), rng.uniform(20, 38),
             rng.uniform(0.1, 6), rng.uniform(0.0, 0.8)]
        assert float(fun(x)) == pytest.approx(float(model.step_biomass(*x, p)), rel=1e-12)


def test_smooth_prediction_error_is_bounded():
    import casadi as ca

    p, eps = fl.Params.for_cases(), 1e-3
    DO = ca.SX.sym("DO")
    sm = ca.Function("s", [DO], [model.sigma(DO, p, smooth_ops(eps))])
    for x in np.linspace(0.0, 3.0, 301):
        assert abs(float(sm(x)) - float(model.sigma(x, p))) <= eps / 2 + 1e-12


def test_solvers_agree_in_closed_loop():
    s = fl.case(3).first_days(120)
    a, b = fl.simulate(s, MPC1(solver="sqpmethod")), fl.simulate(s, MPC1(solver="ipopt"))
    assert np.abs(a.trajectory.f - b.trajectory.f).max() < 1e-3
    assert a.summary["food_g"] == pytest.approx(b.summary["food_g"], rel=1e-5)


def test_mpc1_case1_closed_loop():
    r = fl.simulate(fl.case(1), MPC1())
    tr = r.trajectory
    assert r.summary["deaths"] == 0 and r.summary["failed_solves"] == 0
    assert (tr["weight_g"] >= 0).all()
    assert tr["f"].between(0.1 - 1e-9, 1 + 1e-9).all()
    # MPC1 saves food against bang-bang at a similar tracking error
    bb = fl.simulate(fl.case(1), fl.controllers.BangBang())
    assert r.summary["food_g"] < bb.summary["food_g"]
    assert abs(r.summary["rmse_pct"] - bb.summary["rmse_pct"]) < 2.0


@pytest.mark.parametrize("n_fish, deaths", [(10, 1), (25, 4)])
def test_mpc1_case3_deaths(n_fish, deaths):
    r = fl.simulate(fl.case(3, n_fish=n_fish), MPC1())
    assert r.summary["deaths"] == deaths
    assert r.trajectory.loc[r.trajectory.day == 75, "deaths"].item() == deaths


@pytest.mark.parametrize("solver, option", [("sqpmethod", "max_iter"), ("ipopt", "ipopt.max_iter")])
def test_forced_failures_max_iter_zero(solver, option):
    s = fl.case(1).first_days(30)
    with pytest.warns(SolverFailureWarning):
        r = fl.simulate(s, MPC1(solver=solver, solver_options={option: 0}))
    assert r.summary["failed_solves"] == s.n_days
    assert r.trajectory["status"].str.startswith("fallback:Maximum_Iterations").all()
    assert (r.trajectory["f"] == 1.0).all()   # no plan ever: fallback is f_max
    assert (r.trajectory["solve_time_s"] > 0).all()


class _Raising:
    """Wraps a CasADi solver and raises on chosen calls (to force exceptions mid-season)."""

    def __init__(self, solver, fail_calls):
        self.solver, self.fail_calls, self.calls = solver, set(fail_calls), 0

    def __call__(self, **kw):
        self.calls += 1
        if self.calls in self.fail_calls:
            raise RuntimeError("forced failure")
        return self.solver(**kw)

    def stats(self):
        return self.solver.stats()


@pytest.mark.parametrize("cls", [MPC1, MPC2])
def test_solver_exceptions_fall_back_to_shifted_plan(cls):
    class Flaky(cls):
        def setup(self, scenario, params):
            super().setup(scenario, params)
            self.solver = _Raising(self.solver, {10, 11, 12})

    s = fl.case(3).first_days(40)
    c = Flaky(**({"retry": False} if cls is MPC2 else {}))
    with pytest.warns(SolverFailureWarning, match="3 of 40"):
        r = fl.simulate(s, c)
    tr = r.trajectory
    assert r.summary["failed_solves"] == 3
    assert list(tr.loc[tr.status != "ok", "day"]) == [10, 11, 12]
    assert (tr.loc[tr.status != "ok", "status"] == "fallback:RuntimeError").all()
    log = c.solve_stats()
    assert log.loc[log.day == 10, "iterations"].item() == -1
    assert tr["weight_g"].iloc[-1] > 0


def test_mpc1_fallback_uses_previous_plan():
    s, p = fl.case(1), fl.Params.for_cases()
    c = MPC1()
    c.setup(s, p)
    c.make_step(_obs(s, 50, 40.0))
    plan = c._plan[:, 0].copy()
    c.solver = _Raising(c.solver, {1, 2})
    d1 = c.make_step(_obs(s, 51, 41.0))
    d2 = c.make_step(_obs(s, 52, 42.0))
    assert (d1.f, d2.f) == (plan[1], plan[2])
    assert d1.status == "fallback:RuntimeError"


def test_same_inputs_same_results():
    s = fl.case(3).first_days(90)
    a, b = fl.simulate(s, MPC1()), fl.simulate(s, MPC1())
    cols = ["weight_g", "f", "alive", "deaths", "status"]
    assert a.trajectory[cols].equals(b.trajectory[cols])
    c, d = fl.simulate(s, MPC2()), fl.simulate(s, MPC2())
    assert c.trajectory[cols + ["T", "DO", "UIA"]].equals(d.trajectory[cols + ["T", "DO", "UIA"]])


@pytest.mark.parametrize("solver", ["sqpmethod", "ipopt"])
def test_mpc2_respects_bounds_and_rate_limits(solver):
    s = fl.case(3, n_fish=10).first_days(120)
    c = MPC2(bounds={"T": (25.0, 33.0)}, rates={"T": 0.5}, solver=solver)
    r = fl.simulate(s, c)
    tr = r.trajectory
    assert r.summary["failed_solves"] == 0
    assert r.summary["deaths"] == 0   # the UIA spike is not applied: MPC2 sets UIA <= 0.06
    tol = 1e-7
    first = {"T": s.T[0], "DO": s.DO[0], "UIA": s.UIA[0]}
    for k in ("f", "T", "DO", "UIA"):
        lo, hi = c.bounds[k]
        assert tr[k].between(lo - tol, hi + tol).all(), k
        if c.rates[k] is not None:
            u = np.concatenate([[np.clip(first[k], lo, hi)], tr[k].to_numpy()])
            assert np.abs(np.diff(u)).max() <= c.rates[k] + tol, k
    # DO starts at the uncontrolled 2 mg/L and climbs to its 5 mg/L target at 1 mg/L/day
    assert tr["DO"].iloc[:3].tolist() == pytest.approx([3.0, 4.0, 5.0], abs=1e-3)


@pytest.mark.parametrize("kwargs, word", [
    (dict(horizon=0), "horizon"), (dict(horizon=2.5), "horizon"), (dict(horizon=True), "horizon"),
    (dict(lam=-1.0), "lam"), (dict(lam=float("nan")), "lam"), (dict(f_min=0.5, f_max=0.4), "f_min"),
    (dict(f_max=1.5), "f_max"), (dict(solver_options=3), "solver_options"), (dict(solver="snopt"), "solver"),
])
def test_mpc1_validates(kwargs, word):
    with pytest.raises(ValueError, match=word):
        MPC1(**kwargs)


@pytest.mark.parametrize("kwargs, word", [
    (dict(horizon=-1), "horizon"), (dict(lams=(1, 2, 3)), "lams"), (dict(lams=(0.1, -1, 0, 0)), "lams"),
    (dict(bounds={"T": (30, 20)}), "bounds"), (dict(targets={"T": 40.0}), "targets"),
    (dict(targets={"UIA": 0.0}), "UIA"), (dict(rates={"DO": 0.0}), "rates"), (dict(rates={"pH": 1}), "rates"),
    (dict(smooth=-1e-3), "smooth"),
])
def test_mpc2_validates(kwargs, word):
    with pytest.raises(ValueError, match=word):
        MPC2(**kwargs)


def test_mpc1_one_fast_fish_solves_every_day():
    r = fl.simulate(fl.case(3, n_fish=1), MPC1())
    assert r.summary["failed_solves"] == 0
    assert (r.trajectory["status"] == "ok").all()


def test_mpc2_retries_a_failed_day_with_ipopt():
    """The SQP raises on days 10-12: IPOPT solves those days, nothing falls back."""
    class Flaky(MPC2):
        def setup(self, scenario, params):
            super().setup(scenario, params)
            self.solver = _Raising(self.solver, {10, 11, 12})

    s = fl.case(3).first_days(40)
    c = Flaky()
    r = fl.simulate(s, c)
    assert r.summary["failed_solves"] == 0
    log = c.solve_stats()
    assert log.loc[log.day == 10, "return_status"].item() == "sqpmethod:RuntimeError; ipopt:Solve_Succeeded"
    # after the retry succeeded, IPOPT goes first; the SQP is no longer tried
    assert (log.loc[log.day > 10, "return_status"] == "ipopt:Solve_Succeeded").all()
    assert c.solver.calls == 10


@pytest.mark.parametrize("horizon, n_fish", [(15, 1), (10, 1), (15, 10)])
def test_mpc2_long_horizons_solve_every_day_at_ipopts_optimum(horizon, n_fish):
    """Where the SQP alone failed on most days (issue 11), the retry solves every day, at IPOPT's plan."""
    s = fl.case(1, n_fish=n_fish).first_days(40)
    r = fl.simulate(s, MPC2(horizon=horizon))
    ref = fl.simulate(s, MPC2(horizon=horizon, solver="ipopt", retry=False))
    assert r.summary["failed_solves"] == ref.summary["failed_solves"] == 0
    np.testing.assert_allclose(r.trajectory["weight_g"], ref.trajectory["weight_g"], rtol=1e-5)
    np.testing.assert_allclose(r.trajectory["T"], ref.trajectory["T"], atol=1e-3)


def test_more_than_one_percent_failures_warn():
    s = fl.case(1).first_days(30)
    with pytest.warns(SolverFailureWarning, match="30 of 30 daily solves failed"):
        r = fl.simulate(s, MPC2(retry=False, solver_options={"max_iter": 0}))
    assert r.summary["failed_solves"] == 30
    with pytest.warns(SolverFailureWarning, match="30 of 30"):
        fl.simulate(s, MPC1(solver_options={"max_iter": 0}))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert fl.simulate(s, MPC2()).summary["failed_solves"] == 0


@pytest.mark.parametrize("cls, kwargs", [
    (MPC1, dict(solver_options={"no_such_option": 1})),
    (MPC1, dict(solver_options={"max_iter": "many"})),
    (MPC1, dict(solver="ipopt", solver_options={"ipopt.no_such_option": 1})),
    (MPC2, dict(solver_options={"qpsol_options": {"no_such_option": 1}})),
    (MPC2, dict(solver="ipopt", solver_options={"ipopt.max_iter": "x"})),
])
def test_unknown_solver_options_fail_at_construction(cls, kwargs):
    with pytest.raises(ValueError, match="solver_options"):
        cls(**kwargs)


@pytest.mark.parametrize("retry", ["ipopt", None, 1])
def test_mpc2_validates_retry(retry):
    with pytest.raises(ValueError, match="retry"):
        MPC2(retry=retry)


def test_solvers_print_nothing(capfd):
    """IPOPT and CasADi write from C: capfd sees the file descriptors, not only sys.stdout."""
    s = fl.case(3, n_fish=1).first_days(25)
    fl.simulate(s, MPC2(horizon=15))                          # SQP fails, IPOPT retries
    fl.simulate(s, MPC2(solver="ipopt", retry=False))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SolverFailureWarning)
        fl.simulate(s, MPC1(solver="ipopt", solver_options={"ipopt.max_iter": 1}))   # IPOPT failures
        fl.simulate(s, MPC1(solver_options={"max_iter": 1}))                         # SQP failures
    MPC1(horizon=3)
    out, err = capfd.readouterr()
    assert out == "" and err == ""
