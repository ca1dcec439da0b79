"""Defects found by probing (issue 11, sections 1-2): each test failed before its fix."""
import math

import numpy as np
import pandas as pd
import pytest

from fishlib import model
from fishlib.controllers import BangBang, Controller, Decision
from fishlib.controllers.qlearning import QLearning
from fishlib.data import load_growth, load_pond_conditions, load_reference
from fishlib.params import Params
from fishlib.scenarios import SPIKE_DAY, Scenario, case
from fishlib.simulate import simulate

P = Params.for_cases()


# -- non-finite states stop the loop -------------------------------------------------------
class FullRation(Controller):
    name = "full ration"

    def make_step(self, obs):
        return Decision(f=1.0)


def test_overflow_stops_the_closed_loop_naming_day_and_quantity():
    # m > 1: anabolism w**1.1 outruns catabolism w**0.81, the biomass overflows to inf, then NaN;
    # before the fix the season ended as "10 fish alive, 0 g"
    sc = case(1, params=P.replace(m=1.1))
    with pytest.raises(ValueError, match=r"day \d+ of Case 1 under full ration: the biomass became non-finite"):
        simulate(sc, FullRation())


def test_overflow_stops_the_open_loop_naming_day_and_quantity():
    n = 336
    p = P.replace(m=1.1)
    args = (np.ones(n), np.full(n, 29.7), np.full(n, 5.0), np.zeros(n))
    with pytest.raises(ValueError, match=r"day \d+\b.*biomass became non-finite"):
        model.simulate_open_loop(6.24, *args, n_fish=10, params=p)
    with pytest.raises(ValueError, match=r"day \d+\b.*weight became non-finite"):
        model.simulate_open_loop(6.24, *args, n_fish=1, params=p, individual=True)


def test_nan_state_is_never_clamped():
    assert math.isnan(float(model.step_biomass(np.nan, 10, 1.0, 29.7, 5.0, 0.04, P)))
    assert math.isnan(float(model.individual_rate(np.nan, 1.0, 29.7, 5.0, 0.04, P)))
    with pytest.raises(ValueError, match="biomass"):
        model.step_day(np.nan, 10, 1.0, 29.7, 5.0, 0.04, P, carry=0.0)
    # negative weights are still treated as zero
    assert float(model.individual_rate(-1.0, 1.0, 29.7, 5.0, 0.04, P)) == 0.0


def test_casadi_backend_still_builds_the_model():
    ca = pytest.importorskip("casadi")
    x = ca.SX.sym("x")
    f = ca.Function("f", [x], [model.step_biomass(x, 10, 1.0, 29.7, 5.0, 0.04, P, ops=model.CASADI)])
    assert float(f(100.0)) == pytest.approx(float(model.step_biomass(100.0, 10, 1.0, 29.7, 5.0, 0.04, P)),
                                            rel=1e-12)


# -- Scenario copies its inputs -------------------------------------------------------------
def test_scenario_copies_the_callers_arrays():
    base = case(1)
    T = base.T.copy()
    big = np.concatenate([base.UIA, [0.0]])
    sc = Scenario("x", T=T, DO=base.DO, UIA=big[:-1], reference=base.reference)
    T[0] = np.nan           # the caller's own array stays writable and the scenario does not see it
    big[0] = np.nan          # nor a view of a larger array
    assert np.isfinite(sc.T).all() and np.isfinite(sc.UIA).all()
    assert T.flags.writeable
    with pytest.raises(ValueError):
        sc.T[0] = 1.0


# -- the last fish can die ------------------------------------------------------------------
def toxic_scenario(n_fish, uia=1.4, n_days=336):
    ref = load_reference()["weight_g"].to_numpy()[:n_days]
    return Scenario("toxic", T=np.full(n_days, 29.7), DO=np.full(n_days, 5.0), UIA=np.full(n_days, uia),
                    reference=ref, n_fish=n_fish)


PA = Params.for_cases(deaths_rule="accumulate")


def test_accumulated_deaths_exact_values():
    k1 = float(model.mortality(1.4, P)) / 100  # 0.99205...
    # 10 fish: floor(9.92) = 9 die on day 1, 0.92 of a fish is carried; day 2 the last one dies
    d, c = model.daily_deaths(10, 1.4, PA, carry=0.0)
    assert d == 9 and c == pytest.approx(10 * k1 - 9, abs=1e-12)
    d2, c2 = model.daily_deaths(1, 1.4, PA, carry=c)
    assert d2 == 1 and c2 == 0.0
    # a whole number of deaths in exact arithmetic is not floored one lower
    d, c = model.daily_deaths(10, 0.4, PA, carry=1.0 - 10 * float(model.mortality(0.4, P)) / 100)
    assert d == 1 and c == pytest.approx(0.0, abs=1e-8)
    # the floor rule (the default) is the paper's INT(p k1), stateless
    assert P.deaths_rule == "floor" and model.daily_deaths(1, 1.4, P, carry=0.5) == (0, 0.0)
    # vectorised with a carry per season
    d, c = model.daily_deaths(np.array([10, 1, 0]), 1.4, PA, carry=np.array([0.0, 0.5, 0.3]))
    assert d.tolist() == [9, 1, 0] and c[1] == 0.0 and c[2] == 0.0


def test_expected_deaths_are_conserved_within_one_fish():
    # over many days, deaths = sum of p k1 / 100, to within the carried fraction
    uia = 0.3 + 0.2 * np.sin(np.arange(200) / 7.0)
    n, c, total, expected = np.int64(100), 0.0, 0, 0.0
    for u in uia:
        expected += n * float(model.mortality(u, PA)) / 100
        d, c = model.daily_deaths(n, u, PA, carry=c)
        n -= d
        total += int(d)
        assert 0.0 <= c < 1.0
    assert total == pytest.approx(expected - c, abs=1e-6)


def _death_days(t):
    return [int(d) for d, k in zip(t["day"], t["deaths"]) for _ in range(int(k))]


@pytest.mark.parametrize("rule", ["floor", "accumulate"])
@pytest.mark.parametrize("n_fish", [1, 10, 25])
def test_population_dies_out_under_lethal_ammonia(n_fish, rule):
    p = Params.for_cases(deaths_rule=rule)
    r = simulate(toxic_scenario(n_fish).replace(params=p), BangBang())
    t = r.trajectory
    assert r.summary["deaths"] == n_fish
    assert r.summary["final_weight_g"] == 0.0 and r.summary["final_biomass_g"] == 0.0
    last = _death_days(t)[-1]
    assert t["alive"].iloc[-1] == 0 and (t["status"].iloc[last:] == "no fish").all()
    if rule == "accumulate":
        assert last <= 2   # the carried fraction kills the last fish on day 2
    else:                  # floor spares the last fish until the starvation rule: mean weight 1 ng
        assert 20 < last < 30 and t["biomass_g"].iloc[last - 1] > 0
    w, alive = model.simulate_open_loop(6.24, np.ones(60), np.full(60, 29.7), np.full(60, 5.0), np.full(60, 1.4),
                                        n_fish=n_fish, params=p)
    assert alive[-1] == 0 and w[-1] == 0.0 and int(np.argmax(alive == 0)) == last


def test_one_fish_dies_on_day_2_and_ten_by_day_2():
    w, alive = model.simulate_open_loop(6.24, np.ones(3), np.full(3, 29.7), np.full(3, 5.0), np.full(3, 1.4),
                                        n_fish=1, params=PA)
    assert alive.tolist() == [1, 1, 0, 0]   # 0.992 of a fish on day 1, the rest on day 2
    w, alive = model.simulate_open_loop(6.24, np.ones(3), np.full(3, 29.7), np.full(3, 5.0), np.full(3, 1.4),
                                        n_fish=10, params=PA)
    assert alive.tolist() == [10, 1, 0, 0]
    w, alive = model.simulate_open_loop(6.24, np.ones(3), np.full(3, 29.7), np.full(3, 5.0), np.full(3, 1.4),
                                        n_fish=10, params=P)
    assert alive.tolist() == [10, 1, 1, 1]   # the floor rule: the last fish lives until it starves


def test_case3_spike_day_kills_1_of_10_and_4_of_25():
    for n, dead in ((10, 1), (25, 4)):
        r = simulate(case(3, n_fish=n), BangBang())
        t = r.trajectory
        assert int(t.loc[t["day"] == SPIKE_DAY, "deaths"].iloc[0]) == dead == r.summary["deaths"]
        assert int(t.loc[t["day"] < SPIKE_DAY, "deaths"].sum()) == 0


@pytest.mark.parametrize("rule", ["floor", "accumulate"])
def test_environment_terminates_when_the_fish_die(rule):
    from fishlib.rl import FishFeedingBatch, FishFeedingEnv

    sc = toxic_scenario(10).replace(params=Params.for_cases(deaths_rule=rule))
    last = _death_days(simulate(sc, BangBang()).trajectory)[-1]   # v(1.4) = 0: feeding does not matter
    env = FishFeedingEnv(scenario=sc)
    env.reset(seed=0)
    steps, terminated = 0, False
    while not terminated:
        obs, r, terminated, truncated, info = env.step(9)
        steps += 1
    assert steps == last and obs[1] == 0.0 and (rule == "floor") == (steps > 2)
    for advance in (True, False):
        batch = FishFeedingBatch(sc, 3)
        for _ in range(last):
            if advance:
                r, done = batch.advance(np.array([0, 1, 2]))
            else:
                obs, r, done, _, _ = batch.step(np.array([0, 1, 2]))
        assert done.all() and (batch.alive == 0).all()


@pytest.mark.parametrize("rule", ["floor", "accumulate"])
def test_env_batch_and_simulate_count_the_same_deaths(rule):
    from fishlib.controllers import Constant
    from fishlib.rl import FishFeedingBatch, FishFeedingEnv

    sc = case(1, n_fish=25, params=Params.for_cases(deaths_rule=rule))  # accumulate: background deaths
    r = simulate(sc, Constant(1.0))
    assert (r.summary["deaths"] > 0) == (rule == "accumulate")
    env = FishFeedingEnv(scenario=sc)
    env.reset()
    batch, vec = FishFeedingBatch(sc, 2), FishFeedingBatch(sc, 2)
    done = False
    while not done:
        *_, done, _, _ = env.step(9)
        batch.advance(np.array([9, 0]))
        vec.step(np.array([9, 9]))
    assert env._alive == 25 - r.summary["deaths"] == batch.alive[0] == batch.alive[1] == vec.alive[0]
    assert env._xi == pytest.approx(r.summary["final_biomass_g"], rel=1e-12)


# -- numpy scalars accepted, booleans refused -------------------------------------------------
def test_params_accepts_numpy_scalars_and_stores_floats():
    p = Params(m=np.float32(0.67), T_opt=np.int64(30), h=np.float64(0.8))
    assert p.T_opt == 30.0 and isinstance(p.T_opt, float) and isinstance(p.m, float)


@pytest.mark.parametrize("kw", [dict(h=True), dict(T_opt=np.bool_(True)), dict(h="0.8")])
def test_params_rejects_booleans_and_text(kw):
    with pytest.raises(ValueError, match=f"Params.{next(iter(kw))}"):
        Params(**kw)


@pytest.mark.parametrize("call, name", [
    (lambda: case(True), "number"),
    (lambda: case(np.bool_(True)), "number"),
    (lambda: case(1, n_fish=True), "n_fish"),
    (lambda: case(1).replace(w0=True), "w0"),
    (lambda: case(3, spike_day=75.5), "spike_day"),
    (lambda: case(3, spike_day=True), "spike_day"),
    (lambda: case(3, spike_day=400), "spike_day"),
    (lambda: case(2, level=True), "level"),
    (lambda: case(3, spike_height=np.nan), "spike_height"),
])
def test_bad_case_arguments_name_the_argument(call, name):
    with pytest.raises(ValueError, match=name):
        call()


def test_case_accepts_numpy_integers():
    assert case(np.int64(3), n_fish=np.int64(25), spike_day=np.int64(80)).n_fish == 25
    assert case(1).replace(w0=np.float32(6.5)).w0 == pytest.approx(6.5)


# -- errors that came late ------------------------------------------------------------------
def test_scenario_params_none_fails_at_construction():
    with pytest.raises(ValueError, match="params"):
        case(1).replace(params=None)
    with pytest.raises(ValueError, match="params"):
        case(1).replace(params={"h": 0.8})


@pytest.mark.parametrize("n_time", [400, 337])
def test_qlearning_n_time_longer_than_a_season_fails_at_construction(n_time):
    with pytest.raises(ValueError, match="n_time"):
        QLearning(n_time=n_time)


def test_qlearning_n_time_checked_against_the_scenario_at_train():
    sc = case(1).replace(**{k: getattr(case(1), k)[:20] for k in ("T", "DO", "UIA", "reference")})
    with pytest.raises(ValueError, match="n_time"):
        QLearning(n_time=30).train(sc, episodes=2, progress=False)


@pytest.mark.parametrize("days", [0, -3, 2.5, True])
def test_load_reference_bad_days(days):
    with pytest.raises(ValueError, match="days"):
        load_reference(days=days)


def test_csv_with_only_a_header(tmp_path):
    f = tmp_path / "g.csv"
    f.write_text("day,mean_weight_g,std_weight_g\n")
    with pytest.raises(ValueError, match="no data rows"):
        load_growth(f)
    with pytest.raises(ValueError, match="no data rows"):
        load_reference(f)
    g = tmp_path / "p.csv"
    g.write_text("quantity,mean,std,unit\n")
    with pytest.raises(ValueError, match="no data rows"):
        load_pond_conditions(g)


def test_pond_conditions_are_numbers(tmp_path):
    pond = load_pond_conditions()
    assert pond.loc["temperature", "mean"] == 29.7 and pond["mean"].dtype == float
    assert pond.loc["pH", "unit"] == ""
    bad = {"text mean": "temperature,warm,2.0,degC\n", "negative std": "temperature,29.7,-1,degC\n",
           "missing std": "temperature,29.7,,degC\n", "duplicate": "ammonia,1,0.1,mg/L\nammonia,2,0.1,mg/L\n",
           "empty quantity": ",1,0.1,mg/L\n"}
    for label, rows in bad.items():
        f = tmp_path / "p.csv"
        f.write_text("quantity,mean,std,unit\n" + rows)
        with pytest.raises(ValueError, match=str(f)):
            load_pond_conditions(f)


# -- saved agents ---------------------------------------------------------------------------
@pytest.fixture(scope="module")
def agent():
    ql = QLearning(alpha=0.004, alpha_end=0.001, n_envs=8, shaping=True, eps_start=0.9, eps_end=0.05,
                   explore_fraction=0.5, lam=0.003, n_time=2, grid="uniform", n_error=12)
    return ql.train(case(3), episodes=16, seed=3, progress=False)


def test_save_load_keeps_every_hyperparameter_and_the_history(agent, tmp_path):
    path = agent.save(tmp_path / "agent.npz")
    back = QLearning.load(path)
    for name in ("alpha", "alpha_end", "gamma", "lam", "eps_start", "eps_end", "explore_fraction", "n_envs",
                 "shaping", "trained_on", "env_steps", "train_time_s", "name"):
        assert getattr(back, name) == getattr(agent, name), name
    assert back.grid_config == agent.grid_config
    np.testing.assert_array_equal(back.levels, agent.levels)
    np.testing.assert_array_equal(back.Q, agent.Q)
    pd.testing.assert_frame_equal(back.history, agent.history)
    r1, r2 = simulate(case(3), agent), simulate(case(3), back)
    pd.testing.assert_frame_equal(r1.trajectory.drop(columns="solve_time_s"), r2.trajectory.drop(columns="solve_time_s"))


def test_save_refuses_to_overwrite_and_is_atomic(agent, tmp_path, monkeypatch):
    path = agent.save(tmp_path / "agent")
    assert path.name == "agent.npz" and path.is_file()
    good = path.read_bytes()
    with pytest.raises(FileExistsError, match="overwrite=True"):
        agent.save(path)
    assert path.read_bytes() == good

    def broken(*a, **k):
        raise OSError("disk full")

    monkeypatch.setattr(np, "savez_compressed", broken)
    with pytest.raises(OSError, match="disk full"):
        agent.save(path, overwrite=True)
    monkeypatch.undo()
    assert path.read_bytes() == good                     # the previous good file survives
    assert sorted(p.name for p in tmp_path.iterdir()) == ["agent.npz"]   # no temporary left behind
    agent.save(path, overwrite=True)
    QLearning.load(path)


def _rewrite(src, dst, drop=(), change=None):
    with np.load(src, allow_pickle=False) as z:
        arrays = {k: z[k] for k in z.files if k not in drop}
    arrays.update(change or {})
    np.savez(dst, **arrays)
    return dst


def test_load_raises_one_clear_valueerror(agent, tmp_path):
    good = agent.save(tmp_path / "good.npz")
    cases = {
        "missing key 'Q'": _rewrite(good, tmp_path / "noq.npz", drop=("Q",)),
        "shape": _rewrite(good, tmp_path / "shape.npz", change={"Q": np.zeros((3, 2))}),
        "levels": _rewrite(good, tmp_path / "levels.npz", change={"levels": np.array([0.5, 0.2])}),
        "alpha": _rewrite(good, tmp_path / "alpha.npz", change={"alpha": np.array("fast")}),
        "history": _rewrite(good, tmp_path / "hist.npz", change={"history_columns": np.array(["a", "b"])}),
    }
    corrupt = tmp_path / "corrupt.npz"
    corrupt.write_bytes(good.read_bytes()[: len(good.read_bytes()) // 2])
    cases["not a readable .npz"] = corrupt
    text = tmp_path / "text.npz"
    text.write_text("hello")
    cases["not a readable .npz "] = text
    single = tmp_path / "single.npy"
    np.save(single, np.zeros(3))
    cases["not an .npz archive"] = single
    for problem, path in cases.items():
        with pytest.raises(ValueError, match=str(path)) as err:
            QLearning.load(path)
        assert problem.strip().split("'")[0].split()[0] in str(err.value), (problem, str(err.value))
    with pytest.raises(FileNotFoundError, match="nothere"):
        QLearning.load(tmp_path / "nothere.npz")


def test_booleans_refused_in_the_model_and_the_loop():
    class SaysTrue(Controller):
        def make_step(self, obs):
            return True

    with pytest.raises(ValueError, match="f"):
        simulate(case(1), SaysTrue())
    with pytest.raises(ValueError, match="k1_percent"):
        model.uia_for_mortality(True)
    n = 5
    args = (np.ones(n), np.full(n, 29.7), np.full(n, 5.0), np.zeros(n))
    with pytest.raises(ValueError, match="w0"):
        model.simulate_open_loop(True, *args)
    with pytest.raises(ValueError, match="n_fish"):
        model.simulate_open_loop(6.24, *args, n_fish=True)
    with pytest.raises(ValueError, match="n_fish"):
        model.simulate_open_loop(6.24, *args, n_fish=2.5)
    assert model.simulate_open_loop(np.float32(6.24), *args, n_fish=np.int64(3))[1][0] == 3


def test_death_days_agree_with_the_closed_loop_and_the_rules_table():
    from fishlib import assumptions

    spike = {"spike_height": model.uia_for_mortality(assumptions.ACCUMULATE_SPIKE_K1)}
    for p, opts in ((P, {}), (PA, spike)):
        for number, n in ((1, 10), (3, 10), (3, 25)):
            o = opts if number == 3 else {}
            t = simulate(case(number, n_fish=n, params=p, **o), BangBang()).trajectory
            assert assumptions.death_days(number, n, p, **o) == _death_days(t)
    rules = assumptions.death_rules()   # its own loop over the UIA profile
    acc = rules.set_index(["case", "n_fish"])["accumulate"]
    assert acc[("Case 3", 25)] == len(assumptions.death_days(3, 25, PA, **spike)) == 6
    assert acc[("Case 1", 10)] == 1 and rules["floor"].tolist() == [0, 0, 0, 0, 1, 4]


def test_starved_fish_counts_only_the_starvation_rule():
    from fishlib import assumptions

    for p in (P, PA):
        t = simulate(toxic_scenario(10).replace(params=p), BangBang()).trajectory
        assert assumptions.starved_fish(t["alive"], t["deaths"], t["UIA"], p) == (1 if p is P else 0)
        t = simulate(case(3, n_fish=25, params=p), BangBang()).trajectory
        assert assumptions.starved_fish(t["alive"], t["deaths"], t["UIA"], p) == 0
