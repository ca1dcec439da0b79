"""The plant is not the model: parameter draws, individual fish, weighing, water, FCR."""
from types import SimpleNamespace

import numpy as np
import pytest

import fishlib
from fishlib import metrics
from fishlib.controllers import MPC1, BangBang, Controller, Decision
from fishlib.controllers import mpc as mpc_module
from fishlib.measurement import Sampling
from fishlib.params import Params
from fishlib.plants import BOX_NAMES, IndividualFish, box_plants, day0_cv, gaussian_plants
from fishlib.water import WaterModel, ar1, forecast, unionized_fraction


# --- parameter draws ------------------------------------------------------------------
def test_box_plants_stay_in_the_box_and_repeat_with_the_seed():
    base = Params.for_cases()
    ps = box_plants(200, 0.1, seed=4)
    assert ps == box_plants(200, 0.1, seed=4) and ps != box_plants(200, 0.1, seed=5)
    for name in BOX_NAMES:
        x = np.array([getattr(p, name) for p in ps]) / getattr(base, name)
        assert x.min() >= 0.9 and x.max() <= 1.1
        assert x.min() < 0.92 and x.max() > 1.08  # uniform over the whole box
    assert all(p.b == base.b and p.kappa == base.kappa for p in ps)
    assert box_plants(3, 0.0, seed=1) == [base] * 3


def test_box_plants_reject_bad_arguments():
    with pytest.raises(ValueError, match="rel"):
        box_plants(3, 0.7)
    with pytest.raises(ValueError, match="names"):
        box_plants(3, 0.1, names=("h", "nope"))
    with pytest.raises(ValueError, match="n must"):
        box_plants(0)


def test_gaussian_plants_match_mean_and_covariance():
    names = ("h", "m")
    mean = np.array([0.8, 0.67])
    cov = np.array([[0.004, 0.0008], [0.0008, 0.0009]])
    ps = gaussian_plants(4000, names, mean, cov, seed=2)
    x = np.array([[p.h, p.m] for p in ps])
    assert np.allclose(x.mean(0), mean, atol=3 * np.sqrt(np.diag(cov) / 4000) + 1e-12)
    assert np.allclose(np.cov(x.T), cov, rtol=0.1)
    assert gaussian_plants(5, names, mean, np.zeros((2, 2)), seed=1)[0].h == 0.8


def test_gaussian_plants_reject_invalid_draws_and_bad_input():
    # k_min centred at 0: about half the draws are invalid and redrawn (truncated normal)
    ps = gaussian_plants(200, ("k_min",), [0.0], [[1e-6]], seed=3)
    assert all(p.k_min > 0 for p in ps) and gaussian_plants.last_rejected > 50
    with pytest.raises(ValueError, match="cov"):
        gaussian_plants(3, ("h", "m"), [0.8, 0.67], [[1.0, 2.0], [0.0, 1.0]])
    with pytest.raises(ValueError, match="mean"):
        gaussian_plants(3, ("h",), [0.8, 0.1], [[1.0]])
    with pytest.raises(ValueError, match="invalid draws"):
        gaussian_plants(3, ("k_min",), [-1.0], [[1e-6]], max_tries=2)


def test_scalar_plant_step_is_bit_identical_to_step_day():
    from fishlib.model import step_day
    from fishlib.plants import step_day_scalar

    rng = np.random.default_rng(0)
    readings = [Params.for_cases(), _per_capita(), Params.for_cases(mortality_term="deaths")]
    readings += [p.replace(deaths_rule="accumulate") for p in readings]
    starved = 0
    for _ in range(3000):
        # a tiny biomass now and then, so that the starvation rule (biomass 0 g) fires
        xi = rng.uniform(1, 5000) if rng.uniform() < 0.8 else 10.0 ** rng.uniform(-20, -14)
        n, carry = int(rng.integers(1, 40)), rng.uniform(0, 1)
        u = (rng.uniform(0, 1), rng.uniform(18, 42), rng.uniform(0, 6), rng.choice([rng.uniform(0, 1.5), 0.653]))
        for p in readings:
            a = step_day(xi, n, *u, p, carry=carry)
            b = step_day_scalar(xi, n, *map(float, u), p, carry)
            assert (float(a[0]), int(a[1]), int(a[2]), float(a[3])) == b
            starved += a[1] == 0 and a[2] == n
    assert starved > 100


def test_population_plant_carries_the_deaths_and_starves_like_step_day():
    from fishlib.model import step_day
    from fishlib.plants import PopulationPlant

    toxic = fishlib.case(1, n_fish=10).replace(UIA=np.full(336, 1.4))
    for rule in ("floor", "accumulate"):
        p = Params.for_cases(deaths_rule=rule)
        for sc in (fishlib.case(1, n_fish=25, params=p), toxic.replace(params=p)):
            plant = PopulationPlant(p)
            plant.reset(sc)
            xi, n, carry = sc.w0 * sc.n_fish, sc.n_fish, 0.0
            for i in range(sc.n_days):
                if n == 0:
                    break
                d = plant.step(1.0, sc.T[i], sc.DO[i], sc.UIA[i])
                xi, n, dd, carry = step_day(xi, n, 1.0, sc.T[i], sc.DO[i], sc.UIA[i], p, carry=carry)
                assert (plant.biomass, plant.alive, d, plant.carry) == (float(xi), int(n), int(dd), float(carry))
        assert n == 0   # the toxic season ends under both rules (floor: the last fish starves)


def test_individual_fish_starve_at_zero_weight():
    # under UIA = 1.4 the floor rule kills 9 of 10 on day 1 and never the last fish; the
    # continuous mortality term eats it away to 0 g, and then it dies (population model too)
    p = _per_capita()
    sc = fishlib.case(1, n_fish=10, params=p).replace(UIA=np.full(336, 1.4))
    pop = fishlib.simulate(sc, BangBang()).trajectory
    ind = fishlib.simulate(sc, BangBang(), plant=IndividualFish(p, cv0=0.0), seed=1).trajectory
    for t in (pop, ind):
        assert t["alive"].iloc[-1] == 0 and t["deaths"].iloc[0] == 9 and t["deaths"].sum() == 10
        last = int(t.index[t["deaths"] > 0][-1])
        assert last > 20 and (t["status"].iloc[last + 1:] == "no fish").all()
    # a plant step: the fish at 0 g die first and count among the rule's deaths
    plant = IndividualFish(p, cv0=0.0)
    plant.reset(fishlib.case(1, n_fish=4, params=p), np.random.default_rng(0))
    plant.w = np.array([1e-18, 5.0, 1e-18, 6.0])
    assert plant.step(0.0, 29.7, 5.0, 0.04) == 2 and plant.alive == 2 and (plant.w > 4).all()


# --- individual fish ------------------------------------------------------------------
def _per_capita(**kw):
    return Params.for_cases(growth="per_capita", **kw)


def test_identical_individual_fish_reproduce_the_per_capita_population_model():
    # Case 3's spike kills fish; with mortality_term="deaths" the dead take their weight in both
    p = _per_capita(mortality_term="deaths")
    sc = fishlib.case(3, n_fish=25, params=p)
    pop = fishlib.simulate(sc, BangBang()).trajectory
    ind = fishlib.simulate(sc, BangBang(), plant=IndividualFish(p, cv0=0.0), seed=1).trajectory
    assert pop["deaths"].sum() > 0
    assert (pop["alive"] == ind["alive"]).all() and (pop["f"] == ind["f"]).all()
    np.testing.assert_allclose(ind["weight_g"], pop["weight_g"], rtol=1e-12)


def test_individual_fish_continuous_mortality_agree_until_the_first_death():
    p = _per_capita()
    sc = fishlib.case(3, n_fish=25, params=p)
    pop = fishlib.simulate(sc, BangBang()).trajectory
    ind = fishlib.simulate(sc, BangBang(), plant=IndividualFish(p, cv0=0.0), seed=1).trajectory
    first = int(np.flatnonzero(pop["deaths"].to_numpy())[0])
    np.testing.assert_allclose(ind["weight_g"][:first + 1], pop["weight_g"][:first + 1], rtol=1e-12)
    # afterwards the population model keeps the dead fish's biomass (heavier mean), the fish do not
    assert pop["weight_g"].iloc[first + 1] > ind["weight_g"].iloc[first + 1]


def test_individual_fish_start_with_the_measured_spread():
    assert day0_cv() == pytest.approx(0.75 / 5.57)
    plant = IndividualFish(_per_capita())
    plant.reset(SimpleNamespace(n_fish=20000, w0=6.24), np.random.default_rng(0))
    w = plant.weights
    assert w.mean() == pytest.approx(6.24, rel=0.005)
    assert w.std() / w.mean() == pytest.approx(0.75 / 5.57, rel=0.03)
    assert w.min() >= 6.24 * (1 - 3 * 0.75 / 5.57) - 1e-12
    assert plant.biomass == pytest.approx(w.sum())


def test_individual_fish_refuse_the_printed_reading():
    with pytest.raises(ValueError, match="per_capita"):
        IndividualFish(Params.for_cases())
    with pytest.raises(ValueError, match="cv0"):
        IndividualFish(_per_capita(), cv0=0.5)


# --- simulate: plant and model apart ---------------------------------------------------
class Recorder(Controller):
    """Bang-bang that records what it was given."""

    name = "recorder"

    def setup(self, scenario, params):
        super().setup(scenario, params)
        self.seen = []

    def make_step(self, obs):
        self.seen.append(obs)
        return Decision(f=1.0 if obs.reference_g > obs.weight_g else 0.1)


def test_simulate_defaults_are_unchanged_and_plant_is_separate():
    sc = fishlib.case(1, n_fish=10)
    base = fishlib.simulate(sc, BangBang())
    same = fishlib.simulate(sc, BangBang(), plant=sc.params)
    assert base.trajectory.drop(columns="observed_g").equals(same.trajectory.drop(columns="observed_g"))
    assert (base.trajectory["observed_g"] == base.trajectory["weight_g"]).all()
    rec = Recorder()
    fast = sc.params.replace(h=0.9)
    r = fishlib.simulate(sc, rec, plant=fast)
    assert rec.params is sc.params                      # the controller keeps its model
    assert r.summary["final_weight_g"] > base.summary["final_weight_g"]  # the plant grew faster
    with pytest.raises(ValueError, match="plant"):
        fishlib.simulate(sc, BangBang(), plant="fast")
    with pytest.raises(ValueError, match="seed"):
        fishlib.simulate(sc, BangBang(), seed=-1)
    with pytest.raises(ValueError, match="water"):
        fishlib.simulate(sc, BangBang(), water={"T": sc.T})


def test_water_argument_reaches_plant_and_observation_not_the_profile():
    sc = fishlib.case(1, n_fish=10)
    cold = {"T": np.full(sc.n_days, 25.0), "DO": sc.DO, "UIA": sc.UIA}
    rec = Recorder()
    r = fishlib.simulate(sc, rec, water=cold)
    assert all(o.T == 25.0 for o in rec.seen) and (r.trajectory["T"] == 25.0).all()
    assert rec.scenario.T is sc.T                        # what the controller knows in advance
    assert r.summary["final_weight_g"] < fishlib.simulate(sc, BangBang()).summary["final_weight_g"]


# --- weighing by sampling --------------------------------------------------------------
def test_sampling_days_and_held_weight():
    sc = fishlib.case(1, n_fish=10)
    rec = Recorder()
    r = fishlib.simulate(sc, rec, measurement=Sampling(k=5, every=7), seed=3)
    sampled = np.array([o.sampled for o in rec.seen])
    assert np.array_equal(np.flatnonzero(sampled), np.arange(0, sc.n_days, 7))
    seen = np.array([o.weight_g for o in rec.seen])
    for i, o in enumerate(rec.seen):
        assert o.sample_age_days == i % 7 and seen[i] == seen[i - i % 7]
        assert o.biomass_g == pytest.approx(o.weight_g * o.alive)
    assert np.array_equal(r.trajectory["observed_g"].to_numpy(), seen)
    assert (seen != r.trajectory["weight_g"].to_numpy()).mean() > 0.99   # the truth is not shown


def test_sampling_noise_has_the_measured_spread():
    s = Sampling(k=5)
    plant = SimpleNamespace(alive=10, biomass=1000.0, weights=None)
    rng = np.random.default_rng(0)
    day = 140
    x = np.array([s.measure(0, day, plant, rng) for _ in range(20000)])
    cv = 37.95 / 195.92                                   # Dampin et al., week 20
    assert float(s.cv(day)) == pytest.approx(cv)
    assert x.mean() == pytest.approx(100.0, rel=0.002)
    assert x.std() / 100.0 == pytest.approx(cv / np.sqrt(5), rel=0.03)
    with pytest.raises(ValueError, match="individual"):
        Sampling(spread="plant").measure(0, 1, plant, rng)
    with pytest.raises(ValueError, match="every"):
        Sampling(every=0)


def test_mpc1_between_samples_predicts_with_its_model():
    # exact samples (identical fish, netted from the plant) of a plant equal to MPC1's model:
    # its model's prediction between samplings is the truth, so MPC1 feeds as if weighed daily
    p = _per_capita()
    sc = fishlib.case(1, n_fish=10, params=p)
    daily = fishlib.simulate(sc, MPC1())
    weekly = fishlib.simulate(sc, MPC1(), plant=IndividualFish(p, cv0=0.0), measurement=Sampling(spread="plant"))
    np.testing.assert_allclose(weekly.trajectory["f"], daily.trajectory["f"], atol=1e-6)
    # bang-bang holds the stale sample instead, and so feeds differently
    bb_daily = fishlib.simulate(sc, BangBang()).trajectory["f"]
    bb_weekly = fishlib.simulate(sc, BangBang(), plant=IndividualFish(p, cv0=0.0),
                                 measurement=Sampling(spread="plant")).trajectory["f"]
    assert (bb_daily != bb_weekly).sum() > 5


def test_mpc1_reused_solver_gives_the_same_season():
    sc = fishlib.case(2, n_fish=10)
    mpc_module._MPC1_CACHE.clear()
    fresh = fishlib.simulate(sc, MPC1()).trajectory
    fishlib.simulate(fishlib.case(1, n_fish=3), MPC1())   # a different season in between
    reused = fishlib.simulate(sc, MPC1()).trajectory
    assert len(mpc_module._MPC1_CACHE) == 1
    assert fresh.drop(columns="solve_time_s").equals(reused.drop(columns="solve_time_s"))


def test_mpc1_persistence_forecast():
    sc = fishlib.case(1, n_fish=10)
    flat = sc.replace(T=np.full(sc.n_days, 29.7), DO=np.full(sc.n_days, 2.0))
    a = fishlib.simulate(flat, MPC1()).trajectory["f"]
    b = fishlib.simulate(flat, MPC1(forecast="persistence")).trajectory["f"]
    assert a.equals(b)                                    # constant water: the forecasts agree
    c = fishlib.simulate(sc, MPC1(forecast="persistence")).trajectory["f"]
    d = fishlib.simulate(sc, MPC1()).trajectory["f"]
    assert (c != d).any()
    with pytest.raises(ValueError, match="forecast"):
        MPC1(forecast="oracle")


# --- water -----------------------------------------------------------------------------
def test_unionized_fraction_known_value():
    # Emerson et al. (1975): 5.38 % unionized at 25 degC and pH 8
    assert unionized_fraction(25.0, 8.0) == pytest.approx(0.0538, abs=3e-4)


def test_ar1_water_has_the_stated_moments():
    wm = WaterModel.pond()
    assert (wm.T_mean, wm.T_sd, wm.DO_mean) == (29.7, 2.06, 9.6)
    assert wm.UIA_mean == pytest.approx(0.83 * unionized_fraction(29.7, 8.3))
    w = wm.sample(SimpleNamespace(n_days=200000), np.random.default_rng(1))
    T = w["T"]
    assert T.mean() == pytest.approx(29.7, abs=0.1) and T.std() == pytest.approx(2.06, rel=0.03)
    r1 = np.corrcoef(T[:-1], T[1:])[0, 1]
    assert r1 == pytest.approx(0.9, abs=0.01)
    assert w["DO"].min() > 0 and w["DO"].mean() == pytest.approx(9.6, rel=0.02)
    assert w["DO"].std() / w["DO"].mean() == pytest.approx(3.41 / 9.6, rel=0.05)
    assert w["UIA"].std() / w["UIA"].mean() == pytest.approx(0.48 / 0.83, rel=0.05)
    z = ar1(5, 0.0, np.random.default_rng(2))
    assert np.array_equal(z, np.random.default_rng(2).standard_normal(5))   # phi = 0: white noise
    with pytest.raises(ValueError, match="phi"):
        WaterModel.pond(phi=1.0)


def test_water_around_a_scenario_and_forecasts():
    sc = fishlib.case(1, n_fish=10)
    wm = WaterModel.pond(around="scenario")
    assert np.array_equal(wm.seasonal_mean(sc)["T"], sc.T)
    w = wm.sample(sc, np.random.default_rng(0))
    assert np.abs(w["T"] - sc.T).std() > 1.0
    today = {"T": 31.0, "DO": 3.0, "UIA": 0.05}
    p = forecast("persistence", wm.seasonal_mean(sc), 10, 4, today)
    assert (p["T"] == 31.0).all() and (p["UIA"] == 0.05).all()
    q = forecast("profile", wm.seasonal_mean(sc), sc.n_days - 2, 4, today)
    assert q["T"][0] == 31.0 and np.array_equal(q["T"][1:], [sc.T[-1]] * 3)


# --- FCR -------------------------------------------------------------------------------
def test_fcr_exact_and_in_the_summary():
    assert metrics.fcr([1, 1], [10, 11], [2, 2], 0.1, 20.0, 24.0) == pytest.approx(4.2 / 4)
    assert metrics.fcr([1], [10], [2], 0.1, 20.0, 20.0) == float("inf")
    r = fishlib.simulate(fishlib.case(1, n_fish=10), BangBang())
    s = r.summary
    assert s["deaths"] == 0
    # no deaths: the stock's food is n times one fish's ration
    assert s["fcr_paper"] == pytest.approx(s["food_g"] * 10 / (s["final_biomass_g"] - 6.24 * 10), rel=1e-12)
    assert s["fcr"] == pytest.approx(s["feed_g"] * 10 / (s["final_biomass_g"] - 6.24 * 10), rel=1e-12)
    assert s["fcr_paper"] > s["fcr"] > 1


def test_fcr_counts_the_stocked_biomass_of_individual_fish():
    p = _per_capita()
    r = fishlib.simulate(fishlib.case(1, n_fish=10, params=p), BangBang(), plant=IndividualFish(p), seed=4)
    t = r.trajectory
    assert t["biomass_g"].iloc[0] != 62.4                 # drawn weights, not 10 x w0
    assert r.summary["fcr_paper"] == metrics.fcr(t["f"], t["weight_g"], t["alive"], p.R, t["biomass_g"].iloc[0],
                                           r.summary["final_biomass_g"])
