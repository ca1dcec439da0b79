"""Issue 17, item 7: what ``tools/probe_inputs.py`` found silent or unclear in plants, estimation,
evidence, Q-learning, results, calibration, assumptions and intuition; each now a clear
ValueError naming the argument, and the valid calls unchanged."""
import math

import numpy as np
import pytest

import fishlib as fl
from fishlib import plants
from fishlib.params import Params

P = Params.for_cases()


# --- plants ---------------------------------------------------------------------------------
@pytest.mark.parametrize("arg, bad", [("xi", -1.0), ("xi", math.nan), ("xi", True), ("n_alive", 1.5),
                                      ("n_alive", -1), ("n_alive", True), ("f", -1.0), ("f", 2.0),
                                      ("T", math.nan), ("DO", -1.0), ("DO", math.inf), ("UIA", -1.0),
                                      ("UIA", math.inf), ("carry", math.nan), ("carry", "3"),
                                      ("params", "x")])
def test_step_day_scalar_names_a_bad_argument(arg, bad):
    good = dict(xi=62.4, n_alive=10, f=1.0, T=29.7, DO=8.0, UIA=0.04, params=P, carry=0.0)
    with pytest.raises(ValueError, match=arg):
        plants.step_day_scalar(**{**good, arg: bad})
    xi, alive, dead, carry = plants.step_day_scalar(**good)   # the valid call as before
    assert (round(xi, 3), alive, dead, carry) == (66.126, 10, 0, 0.0)


@pytest.mark.parametrize("seed", [True, 1.5, math.nan, "3", -1])
def test_plant_draws_refuse_a_bad_seed(seed):
    with pytest.raises(ValueError, match="seed must be an integer >= 0, a SeedSequence or a Generator"):
        plants.box_plants(2, seed=seed)
    with pytest.raises(ValueError, match="seed must be"):
        plants.gaussian_plants(2, ("h",), [0.8], [[1e-4]], seed=seed)


def test_plant_draws_check_names_base_mean_cov_max_tries():
    for bad in (3, "h"):
        with pytest.raises(ValueError, match="names must be a sequence"):
            plants.box_plants(2, names=bad)
    with pytest.raises(ValueError, match="base must be a fishlib Params"):
        plants.box_plants(2, base="x")
    with pytest.raises(ValueError, match="base must be a fishlib Params"):
        plants.gaussian_plants(2, ("h",), [0.8], [[1e-4]], base="x")
    with pytest.raises(ValueError, match="mean must be"):
        plants.gaussian_plants(2, ("h",), "x", [[1e-4]])
    with pytest.raises(ValueError, match="cov must be"):
        plants.gaussian_plants(2, ("h",), [0.8], "x")
    for bad in (math.nan, 1.5, True, -1, "3"):
        with pytest.raises(ValueError, match="max_tries"):
            plants.gaussian_plants(2, ("h",), [0.8], [[1e-4]], max_tries=bad)
    # valid draws unchanged, whatever the kind of seed
    ss = np.random.SeedSequence(4)
    assert plants.box_plants(3, seed=ss) == plants.box_plants(3, seed=np.random.default_rng(np.random.SeedSequence(4)))
    assert [round(p.h, 3) for p in plants.gaussian_plants(2, ["h", "rho"], [0.8, 1.0], np.diag([1e-4, 1e-4]),
                                                          seed=0)] == [0.801, 0.806]


def test_plants_check_their_objects():
    with pytest.raises(ValueError, match="default must be a fishlib Params"):
        plants.as_plant(None, "x")
    with pytest.raises(ValueError, match="plant must be a fishlib.plants.Plant"):
        plants.mean_weight("x")
    with pytest.raises(TypeError, match="probe_unknown_keyword"):
        plants.Plant(probe_unknown_keyword=1)


# --- estimation -----------------------------------------------------------------------------
def test_ammonia_refuses_bools_and_strings():
    from fishlib.estimation import unionized_ammonia, unionized_fraction

    for bad in (True, "3"):
        with pytest.raises(ValueError, match="T must be"):
            unionized_fraction(bad, 8.3)
        with pytest.raises(ValueError, match="pH must be"):
            unionized_fraction(29.7, bad)
        with pytest.raises(ValueError, match="total_ammonia must be"):
            unionized_ammonia(bad, 29.7, 8.3)
    assert round(float(unionized_ammonia(0.83, 29.7, 8.3)), 3) == 0.113
    assert unionized_fraction(np.array([29.7, 29.7]), 8.3).round(4).tolist() == [0.1356, 0.1356]


@pytest.mark.parametrize("arg, bad", [("T", math.nan), ("T", "3"), ("DO", -1.0), ("DO", True),
                                      ("total_ammonia", math.inf), ("pH", 15.0), ("pH", -1.0)])
def test_pond_water_checks_its_fields(arg, bad):
    from fishlib.estimation import PondWater

    good = dict(T=29.7, DO=9.6, total_ammonia=0.83, pH=8.3)
    with pytest.raises(ValueError, match=arg):
        PondWater(**{**good, arg: bad})
    assert round(PondWater(**good).UIA, 3) == 0.113


def test_growth_fit_and_calibrate_check_before_the_work():
    from fishlib import estimation as est

    for kw, arg in ((dict(names=3), "names"), (dict(data="x"), "data"), (dict(water="x"), "water"),
                    (dict(base="x"), "base"), (dict(f=True), "f")):
        with pytest.raises(ValueError, match=arg):
            est.GrowthFit(**kw)
    with pytest.raises(ValueError, match="last_fit_day"):
        est.holdout(last_fit_day="3")
    with pytest.raises(ValueError, match="data"):
        est.holdout(data="x")
    for kw, arg in ((dict(seed=True), "seed"), (dict(seed=1.5), "seed"), (dict(profiles="no"), "profiles"),
                    (dict(profile_points=math.nan), "profile_points"), (dict(fit="x"), "fit"),
                    (dict(progress=2), "progress")):
        with pytest.raises(ValueError, match=arg):
            est.calibrate(**kw)


# --- evidence -------------------------------------------------------------------------------
def test_evidence_checks_flags_lists_and_objects():
    from fishlib import evidence as ev

    for call, arg in ((lambda: ev.code_growth_params("x"), "params"),
                      (lambda: ev.code_growth_params(h_unused="no"), "h_unused"),
                      (lambda: ev.code_t_limits_params("x"), "params"),
                      (lambda: ev.sensitivity_table_under("x"), "plant"),
                      (lambda: ev.sensitivity_table_under(P, inputs="x"), "inputs"),
                      (lambda: ev.feeding_controllers(mpc1=2), "mpc1"),
                      (lambda: ev.closed_loop_tables(P, mpc1=False, mpc2="no"), "mpc2"),
                      (lambda: ev.qlearning_penalty(()), "lams"),
                      (lambda: ev.qlearning_penalty((math.nan, 0.1)), "lams"),
                      (lambda: ev.decisions_per_season(n_days=math.inf), "n_days"),
                      (lambda: ev.rho_for_table1_maximum(target_g="x"), "target_g"),
                      (lambda: ev.rho_for_table1_maximum(target_g=7922.9, xtol=math.inf), "xtol"),
                      (lambda: ev.spike_scenario(3, True), "height"),
                      (lambda: ev.spike_scenario(3, 0.5, centre=math.nan), "centre"),
                      (lambda: ev.spike_scenario(3, 0.5, keep_peak="no"), "keep_peak"),
                      (lambda: ev.spike_table(widths=()), "widths"),
                      (lambda: ev.spike_table(heights=(math.nan,)), "heights"),
                      (lambda: ev.spike_table(n_fish="x"), "n_fish"),
                      (lambda: ev.spike_table(controller=3), "controller"),
                      (lambda: ev.profile_range(target_day=1.5), "target_day"),
                      (lambda: ev.profile_range(periods=()), "periods"),
                      (lambda: ev.profile_range(cases=(4,)), "cases"),
                      (lambda: ev.profile_range(params="x"), "params")):
        with pytest.raises(ValueError, match=arg):
            call()
    assert ev.qlearning_penalty().round(3)["full_minus_low"].tolist() == [0.002, 0.099]
    assert ev.decisions_per_season() == 48


# --- calibration ----------------------------------------------------------------------------
@pytest.mark.parametrize("kw, arg", [(dict(target_day=True), "target_day"), (dict(target_day=135.0), "target_day"),
                                     (dict(base="x"), "base"), (dict(lo=math.nan), "lo"), (dict(hi=math.inf), "hi"),
                                     (dict(lo=5.0, hi=4.0), "lo"), (dict(tol=0.0), "tol"), (dict(tol=True), "tol"),
                                     (dict(params="x"), "params")])
def test_calibrate_case_water_checks_its_bracket(kw, arg):
    from fishlib.calibration import calibrate_case_water

    with pytest.raises(ValueError, match=arg):
        calibrate_case_water(**kw)


def test_calibration_helpers_check_water_and_params():
    from fishlib import calibration as cal

    with pytest.raises(ValueError, match="water"):
        cal.first_reduced_feeding_day("x")
    with pytest.raises(ValueError, match="params"):
        cal.full_ration_final_weight(fl.scenarios.CASE_WATER, "x")
    with pytest.raises(ValueError, match="params"):
        cal.calibrate_case_water_to_reference("x")
    assert cal.calibrate_case_water(lo=4.0, hi=4.64, tol=0.04).T_amp == 4.32


# --- Q-learning -----------------------------------------------------------------------------
def test_qlearning_names_its_arguments():
    from fishlib.controllers import qlearning as ql

    with pytest.raises(ValueError, match="kind must be one of"):
        ql.Grid(kind="bogus")
    with pytest.raises(ValueError, match="pop_edges"):
        ql.Grid(pop_edges="x")
    with pytest.raises(ValueError, match="feed_levels"):
        ql.QLearning(feed_levels="x")
    with pytest.raises(ValueError, match="grid must be one of"):
        ql.QLearning(grid="bogus")
    sc = fl.case(1).first_days(5)
    for kw, arg in ((dict(scenario="x"), "scenario"), (dict(days=[]), "days"), (dict(days=[math.nan]), "days"),
                    (dict(days="x"), "days"), (dict(levels="x"), "levels"), (dict(params="x"), "params")):
        with pytest.raises(ValueError, match=arg):
            ql.bangbang_action_values(**{"scenario": sc, "days": [1, 2], **kw})
    assert ql.bangbang_action_values(sc, range(1, 3)).shape == (2, 3)   # a range of days is fine
    for bad in (np.array([]), "x", np.ones(3)):
        with pytest.raises(ValueError, match="X must be a 2-D numeric array"):
            ql.row_max(bad)
    assert ql.row_max(np.array([[1.0, 3.0], [2.0, -1.0]])).tolist() == [3.0, 2.0]


# --- results --------------------------------------------------------------------------------
def test_results_check_results_factories_and_runs():
    from fishlib import results as res
    from fishlib.controllers import BangBang

    r = fl.simulate(fl.case(1).first_days(5), BangBang())
    for call, arg in ((lambda: res.first_cut_day("x"), "result"), (lambda: res.first_cut_day(r, True), "below"),
                      (lambda: res.first_cut_day(r, "3"), "below"),
                      (lambda: res.paper_table(True), "table"), (lambda: res.season(fl.case(1), "x"), "make"),
                      (lambda: res.season("x", BangBang), "scenario"), (lambda: res.mpc2_table(make="x"), "make"),
                      (lambda: res.run_table("x"), "controllers"),
                      (lambda: res.run_table({"B": BangBang, "x": 1}), "controllers"),
                      (lambda: res.run_table({"B": BangBang}, runs=()), "runs"),
                      (lambda: res.run_table({"B": BangBang}, runs=((math.nan, 10),)), "runs"),
                      (lambda: res.run_table({"B": BangBang}, runs="x"), "runs")):
        with pytest.raises(ValueError, match=arg):
            call()
    assert res.first_cut_day(r) is None and res.paper_table(3)["food_g"].tolist() == [2487.9, 3311.4]


# --- assumptions, intuition -----------------------------------------------------------------
def test_assumptions_and_intuition_check_their_inputs():
    from fishlib import assumptions as asm
    from fishlib import intuition

    for call, arg in ((lambda: asm.death_rules(()), "n_fish"), (lambda: asm.death_rules((math.nan,)), "n_fish"),
                      (lambda: asm.energy_units(()), "densities"), (lambda: asm.energy_units("x"), "densities"),
                      (lambda: asm.switch_day_vs_swing(()), "amplitudes"),
                      (lambda: asm.rho_for_maximum_case("x"), "target_g"),
                      (lambda: asm.sigma_as_printed(math.nan), "DO"), (lambda: asm.sigma_as_printed(-1.0), "DO"),
                      (lambda: asm.sigma_as_printed(True), "DO"), (lambda: asm.sigma_as_printed("3"), "DO"),
                      (lambda: intuition.receding_horizon("x", 1), "scenario"),
                      (lambda: intuition.receding_horizon(fl.case(1).first_days(10), 3, mpc="x"), "mpc")):
        with pytest.raises(ValueError, match=arg):
            call()
    assert asm.sigma_as_printed([0.2, 0.5, 1.0, 2.0]).round(3).tolist() == [1.0, 0.714, 0.0, 0.0]
