"""The model's exact values, properties and agreement between independent computations."""
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

from fishlib import Params, model

P = Params.for_cases()


@pytest.mark.parametrize("uia, k1", [(0.8, 49.705), (0.0, 0.02500), (0.06, 0.04653)])
def test_mortality_exact(uia, k1):
    assert model.mortality(uia, P) == pytest.approx(k1, abs=5e-6)


@pytest.mark.parametrize("T, expected", [(29.7, 1.0), (24, math.exp(-4.6)), (40, math.exp(-4.6)),
                                         (27, 0.7933), (33, 0.9527)])
def test_tau_exact(T, expected):
    assert model.tau(T, P) == pytest.approx(expected, abs=5e-5)
    assert math.exp(-4.6) == pytest.approx(0.01005, abs=5e-6)


@pytest.mark.parametrize("DO, expected", [(0.3, 0.0), (0.65, 0.5), (5, 1.0), (1.0, 1.0), (0.1, 0.0)])
def test_sigma_exact(DO, expected):
    assert model.sigma(DO, P) == pytest.approx(expected, abs=1e-12)


@pytest.mark.parametrize("uia, expected", [(0.06, 1.0), (0.73, 0.5), (1.4, 0.0), (0.0, 1.0), (3.0, 0.0)])
def test_v_exact(uia, expected):
    assert model.v(uia, P) == pytest.approx(expected, abs=1e-12)


def test_catabolism_and_psi_exact():
    assert model.catabolism(29.7, P) == pytest.approx(0.0014339, abs=5e-8)
    assert model.anabolism(1.0, 29.7, 5.0, P) == pytest.approx(0.23312, abs=1e-12)
    assert model.psi_max(P) == pytest.approx(0.23312, abs=1e-12)


def test_uia_for_mortality_inverts_mortality():
    for k1 in (0.5, 10.0, 18.0, 60.0):
        assert model.mortality(model.uia_for_mortality(k1, P), P) == pytest.approx(k1, rel=1e-12)
    with pytest.raises(ValueError, match="k1_percent"):
        model.uia_for_mortality(120.0, P)


@settings(max_examples=200, deadline=None)
@given(T=st.floats(-10, 60), DO=st.floats(0, 20), uia=st.floats(0, 5))
def test_factors_stay_in_unit_interval(T, DO, uia):
    for val in (model.tau(T, P), model.sigma(DO, P), model.v(uia, P)):
        assert 0.0 <= float(val) <= 1.0


@settings(max_examples=100, deadline=None)
@given(xi=st.floats(0, 1e5), n=st.integers(1, 200), f=st.floats(0, 1), T=st.floats(15, 45),
       DO=st.floats(0, 10), uia=st.floats(0, 2), growth=st.sampled_from(["printed", "per_capita"]),
       carry=st.floats(0, 0.999999), rule=st.sampled_from(["floor", "accumulate"]))
def test_day_step_never_negative_and_population_never_grows(xi, n, f, T, DO, uia, growth, carry, rule):
    p = P.replace(growth=growth, deaths_rule=rule)
    new, alive, deaths, carry_next = model.step_day(xi, n, f, T, DO, uia, p, carry=carry)
    assert np.isfinite(new) and new >= 0
    assert 0 <= alive <= n and deaths == n - alive
    assert 0 <= carry_next < 1
    expected = n * float(model.mortality(uia, p)) / 100
    if alive > 0 and rule == "accumulate":  # conservation: carried in + expected today = died + carried out
        assert carry + expected == pytest.approx(deaths + carry_next, abs=1e-8)
    if alive > 0 and rule == "floor":
        assert carry_next == 0.0 and deaths == np.floor(expected + 1e-9)
    if model.step_biomass(xi, n, f, T, DO, uia, p) == 0:  # the starvation rule
        assert alive == 0 and deaths == n
    if alive == 0:
        assert new == 0


def test_numpy_and_casadi_agree_on_a_grid():
    import casadi as ca

    x = ca.SX.sym("x", 6)  # xi, n, f, T, DO, UIA
    for growth in ("printed", "per_capita"):
        p = P.replace(growth=growth)
        step = ca.Function("s", [x], [model.step_biomass(x[0], x[1], x[2], x[3], x[4], x[5], p, model.CASADI)])
        facs = ca.Function("g", [x], [ca.vertcat(model.tau(x[3], p, model.CASADI), model.sigma(x[4], p, model.CASADI),
                                                 model.v(x[5], p, model.CASADI), model.mortality(x[5], p, model.CASADI))])
        rng = np.random.default_rng(0)
        for _ in range(200):
            z = np.array([rng.uniform(0, 5000), rng.integers(1, 30), rng.uniform(0, 1), rng.uniform(20, 42),
                          rng.uniform(0, 3), rng.uniform(0, 1.5)])
            num = model.step_biomass(*z, p)
            assert float(step(z)) == pytest.approx(float(num), rel=1e-12, abs=1e-12)
            ref = [model.tau(z[3], p), model.sigma(z[4], p), model.v(z[5], p), model.mortality(z[5], p)]
            np.testing.assert_allclose(np.array(facs(z)).ravel(), ref, rtol=1e-12, atol=1e-14)


def _season_inputs(n_days=336):
    d = np.arange(n_days)
    f = 0.55 + 0.45 * np.sin(2 * np.pi * d / 40)
    T = 29.7 + 4 * np.sin(2 * np.pi * d / 56)
    DO = 0.8 + 0.5 * np.sin(2 * np.pi * d / 28)
    UIA = 0.2 + 0.15 * np.sin(2 * np.pi * d / 70)
    return f, T, DO, UIA


@pytest.mark.parametrize("growth", ["printed", "per_capita"])
def test_rk4_matches_solve_ivp(growth):
    """The daily RK4 (2 sub-steps) against a tight-tolerance adaptive solver, mortality off in p."""
    p = P.replace(growth=growth)
    f, T, DO, UIA = _season_inputs()
    xi_rk, xi_ref, n = 62.4, 62.4, 10
    worst = 0.0
    for d in range(f.size):
        xi_rk = float(model.step_biomass(xi_rk, n, f[d], T[d], DO[d], UIA[d], p))
        sol = solve_ivp(lambda t, y: [float(model.biomass_rate(y[0], n, f[d], T[d], DO[d], UIA[d], p))],
                        (0, 1), [xi_ref], rtol=1e-12, atol=1e-12, method="DOP853")
        xi_ref = sol.y[0, -1]
        worst = max(worst, abs(xi_rk - xi_ref) / xi_ref)
    assert worst < 1e-7  # measured: 1.0e-10 printed, 3.5e-9 per-capita


def test_population_of_one_equals_individual_model_without_mortality():
    # mortality off: a huge eta makes k1 vanish; then p = 1 is Eq. 1 exactly
    p = P.replace(eta=50.0)
    f, T, DO, UIA = _season_inputs()
    w_pop, alive = model.simulate_open_loop(6.24, f, T, DO, UIA, n_fish=1, params=p)
    w_ind, _ = model.simulate_open_loop(6.24, f, T, DO, UIA, n_fish=1, params=p, individual=True)
    np.testing.assert_allclose(w_pop, w_ind, rtol=1e-13)
    assert (alive == 1).all()


def test_per_capita_growth_does_not_depend_on_population_printed_does():
    f, T, DO, UIA = (np.ones(100), np.full(100, 29.7), np.full(100, 5.0), np.zeros(100))
    # the floor rule: with accumulated deaths, one of the 50 fish dies of the background k1
    # (50 x 0.025 %/day x 100 days) and its death moves the mean weight
    pc = P.replace(growth="per_capita", deaths_rule="floor")
    w1, _ = model.simulate_open_loop(6.24, f, T, DO, UIA, n_fish=1, params=pc)
    w50, _ = model.simulate_open_loop(6.24, f, T, DO, UIA, n_fish=50, params=pc)
    np.testing.assert_allclose(w1, w50, rtol=1e-12)
    pr1, _ = model.simulate_open_loop(6.24, f, T, DO, UIA, n_fish=1, params=P)
    pr50, _ = model.simulate_open_loop(6.24, f, T, DO, UIA, n_fish=50, params=P)
    assert pr50[-1] < 0.5 * pr1[-1]  # xi**m on total biomass: p**(m-1) slows each fish


def test_first_day_growth_matches_hand_computation():
    # one fish, optimal water, f = 1: one Euler-free check of the rate itself
    w = 6.24
    expected = 0.23312 * 1.0 * w**0.67 - 0.0014339300225881 * w**0.81 - model.mortality(0.0, P) / 100 * w
    assert float(model.biomass_rate(w, 1, 1.0, 29.7, 5.0, 0.0, P)) == pytest.approx(expected, rel=1e-12)


def test_daily_deaths_floor_rule():
    k1 = model.mortality(0.6543, P)  # ~18 %/day
    pf = P.replace(deaths_rule="floor")
    assert model.daily_deaths(np.int64(10), 0.6543, pf) == (1, 0.0)
    assert model.daily_deaths(np.int64(25), 0.6543, pf)[0] == 4
    assert model.daily_deaths(np.int64(1), 5.0, pf)[0] == 0  # k1 < 100: the last fish never dies by floor
    assert 17.5 < k1 < 18.5
    assert P.deaths_rule == "floor" and model.daily_deaths(np.int64(10), 0.6543, P) == (1, 0.0)  # the default
    # accumulate: the same day with nothing carried kills as many, and carries the rest
    d, c = model.daily_deaths(np.int64(10), 0.6543, P.replace(deaths_rule="accumulate"))
    assert d == 1 and c == pytest.approx(10 * k1 / 100 - 1, rel=1e-12)


def test_extinction_ends_cleanly():
    pa = P.replace(Z=99.41, deaths_rule="accumulate")
    xi, alive, deaths, carry = model.step_day(100.0, np.int64(2), 1.0, 29.7, 5.0, 5.0, pa, carry=0.0)
    assert alive == 1 and deaths == 1 and carry == pytest.approx(2 * 0.9941 - 1, abs=1e-6)
    xi, alive, deaths, carry = model.step_day(xi, alive, 1.0, 29.7, 5.0, 5.0, pa, carry=carry)
    assert alive == 0 and deaths == 1 and carry == 0.0 and xi == 0.0
    # the floor rule (default) spares the last fish until its biomass reaches 0 g: then it starves
    pf = P.replace(Z=99.41)
    xi, alive, deaths, carry = model.step_day(100.0, np.int64(2), 1.0, 29.7, 5.0, 5.0, pf, carry=0.0)
    assert alive == 1 and deaths == 1 and carry == 0.0 and xi > 0
    xi, alive, deaths, carry = model.step_day(1e-17, np.int64(1), 0.0, 29.7, 5.0, 5.0, pf, carry=0.0)
    assert xi == 0.0 and alive == 0 and deaths == 1   # starved within the day
    xi, alive, deaths, carry = model.step_day(np.array([1e-18, 50.0]), np.array([3, 3]), 0.0, 29.7, 5.0, 5.0, pf,
                                              carry=np.zeros(2))
    assert alive.tolist() == [0, 1] and deaths.tolist() == [3, 2] and xi[0] == 0.0 and xi[1] > 0
    for p in (pa, pf):
        w, alive = model.simulate_open_loop(6.24, np.ones(60), np.full(60, 29.7), np.full(60, 5.0),
                                            np.full(60, 3.0), n_fish=10, params=p)
        assert np.isfinite(w).all() and (w >= 0).all() and alive[-1] == 0 and w[-1] == 0.0
    assert alive[1] == 1 and alive[5] == 1   # floor: 9 die on day 1, the last one later, of starvation


def test_deaths_only_mortality_reading_keeps_mean_weight_through_a_death():
    p = P.replace(mortality_term="deaths")
    # without growth (f = 0, catabolism negligible over a day is not zero: compare with no-death day)
    xi_spike, alive, deaths, _ = model.step_day(1000.0, np.int64(10), 0.5, 29.7, 5.0, 0.6543, p, carry=0.0)
    xi_calm = model.step_biomass(1000.0, 10, 0.5, 29.7, 5.0, 0.6543, p)
    assert deaths == 1 and alive == 9
    assert xi_spike / alive == pytest.approx(xi_calm / 10, rel=1e-12)
    with pytest.raises(ValueError, match="mortality_term"):
        Params(mortality_term="sometimes")


@pytest.mark.parametrize("growth, term", [("printed", "continuous"), ("per_capita", "deaths"),
                                          ("per_capita", "continuous")])
def test_step_biomass_hoisted_factors_are_bit_identical_to_per_stage_rates(growth, term):
    # step_biomass computes the day's factors once; RK4 over biomass_rate recomputes them at
    # every stage: the same floating-point operations, so the same bits, on arrays and scalars
    p = Params(growth=growth, mortality_term=term)
    rng = np.random.default_rng(3)
    xi, n = rng.uniform(1, 500, 64), rng.integers(1, 30, 64)
    f, T, DO, uia = rng.uniform(0, 1, 64), rng.uniform(20, 34, 64), rng.uniform(2, 9, 64), rng.uniform(0, 1.2, 64)
    per_stage = np.maximum(model.rk4(lambda x: model.biomass_rate(x, n, f, T, DO, uia, p), xi), 0.0)
    assert np.array_equal(model.step_biomass(xi, n, f, T, DO, uia, p), per_stage)
    assert model.step_biomass(xi[0], n[0], f[0], T[0], DO[0], uia[0], p) == per_stage[0]
