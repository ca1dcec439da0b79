"""fishlib.evidence: the authors' code readings and the section 5 support tables."""
import math

import numpy as np
import pytest

from fishlib import Params, case, model, simulate
from fishlib import evidence as ev
from fishlib.controllers import BangBang
from fishlib.scenarios import CASE_WATER, SPIKE_DAY, SPIKE_K1, case_uia
from fishlib.studies import sensitivity_table


def test_code_growth_ignores_h_and_water_but_not_mortality():
    book = Params.for_cases()
    code = ev.code_growth_params(book)
    assert code.h == 1.0
    for DO in (0.31, 0.5, 0.99, 5.0):
        assert model.sigma(DO, code) == 1.0
    for uia in (0.0, 0.06, 0.7, 1.39):
        assert model.v(uia, code) == 1.0
        assert model.mortality(uia, code) == model.mortality(uia, book)
    # growth at poor oxygen and ammonia equals growth in optimal water, as in their function
    poor = model.individual_rate(50.0, 1.0, 29.7, 0.5, 0.7, code)
    good = model.individual_rate(50.0, 1.0, 29.7, 5.0, 0.0, code)
    assert poor == pytest.approx(good, rel=1e-15)
    assert model.individual_rate(50.0, 1.0, 29.7, 0.5, 0.7, book) < model.individual_rate(50.0, 1.0, 29.7, 5.0, 0.0, book)
    # h alone: anabolism scales by 1/0.8
    h_only = ev.code_growth_params(book, water_unused=False)
    assert model.anabolism(1.0, 29.7, 0.5, h_only) == pytest.approx(model.anabolism(1.0, 29.7, 0.5, book) / 0.8)


def test_table1_under_their_growth_has_no_do_effect():
    book = Params()
    t = ev.sensitivity_table_under(ev.code_growth_params(book), inputs=book).set_index("case")
    assert t.loc["Time-varying DO", "weight_g"] == pytest.approx(t.loc["Maximum case", "weight_g"], rel=1e-12)
    b = ev.sensitivity_table_under(book).set_index("case")
    assert b.loc["Time-varying DO", "weight_g"] < 0.5 * b.loc["Maximum case", "weight_g"]
    assert t.loc["Time-varying UIA", "deaths"] == b.loc["Time-varying UIA", "deaths"] > 0


def test_sensitivity_table_under_matches_studies():
    p = Params()
    ours = ev.sensitivity_table_under(p)
    theirs = sensitivity_table(params=p)
    np.testing.assert_allclose(ours["weight_g"], theirs["weight_g"], rtol=1e-14)
    assert list(ours["deaths"]) == list(theirs["deaths"])


def test_code_t_limits():
    p = ev.code_t_limits_params()
    assert (p.T_min, p.T_opt, p.T_max) == (27.64, 29.7, 31.76)
    assert model.tau(27.64, p) == pytest.approx(math.exp(-4.6))
    assert model.tau(31.76, p) == pytest.approx(math.exp(-4.6))


def test_ration_effect_matches_a_rerun_at_R_003():
    sc = case(1)
    r = simulate(sc, BangBang())
    eff = ev.ration_effect({("Case 1", "Bang-bang", 10): r}).iloc[0]
    rerun = simulate(case(1, params=Params.for_cases(R=0.03)), BangBang())
    assert eff["food_at_R_g"] == pytest.approx(rerun.summary["food_g"], rel=1e-12)
    assert eff["rmse_pct"] == pytest.approx(rerun.summary["rmse_pct"], rel=1e-12)
    assert eff["ratio"] == pytest.approx(0.3, rel=1e-12)


def test_qlearning_penalty_and_decisions():
    t = ev.qlearning_penalty((0.002, 0.1))
    assert t["break_even_error_pct"].tolist() == pytest.approx([100 * math.sqrt(0.002), 100 * math.sqrt(0.1)])
    assert t["full_minus_low"].iloc[1] == pytest.approx(0.099)
    assert ev.decisions_per_season(7) == 48
    assert ev.decisions_per_season(1) == 336
    for bad in (0, 337, 2.5, True):
        with pytest.raises(ValueError, match="dt_days"):
            ev.decisions_per_season(bad)


def test_rho_for_table1_maximum_hits_the_paper_and_brackets_it():
    from fishlib.assumptions import rho_for_maximum_case

    rho = ev.rho_for_table1_maximum()
    assert rho == rho_for_maximum_case(7922.9)   # the one solver, the paper's target
    t = ev.sensitivity_table_under(Params(rho=rho)).set_index("case")
    assert t.loc["Maximum case", "weight_g"] == pytest.approx(7922.9, rel=1e-7)
    # the root is bracketed: the final weight rises with rho through the target
    below, above = (ev.sensitivity_table_under(Params(rho=rho + d)).set_index("case").loc["Maximum case", "weight_g"]
                    for d in (-1e-4, 1e-4))
    assert below < 7922.9 < above
    assert round(rho, 3) == 0.628


def test_spike_scenario_shapes():
    assert np.array_equal(ev.spike_scenario(1, 0.2).UIA, case(3).UIA)  # the book's Case 3
    sc = ev.spike_scenario(17, 0.48)
    d = sc.days
    base = case_uia(2, d)
    inside = (d >= SPIKE_DAY - 8) & (d <= SPIKE_DAY + 8)
    assert inside.sum() == 17
    assert np.all(sc.UIA[inside & (d != SPIKE_DAY)] == 0.48)
    assert sc.UIA[d == SPIKE_DAY][0] == pytest.approx(model.uia_for_mortality(SPIKE_K1))
    assert np.array_equal(sc.UIA[~inside], base[~inside])
    flat = ev.spike_scenario(17, 0.48, keep_peak=False)
    assert np.all(flat.UIA[inside] == 0.48)
    for kw in ({"width": 2, "height": 0.5}, {"width": 0, "height": 0.5}, {"width": 3, "height": -1.0},
               {"width": 3, "height": float("nan")}):
        with pytest.raises(ValueError):
            ev.spike_scenario(**kw)
    with pytest.raises(ValueError, match="leaves the season"):
        ev.spike_scenario(201, 0.5)


def test_spike_table_known_point():
    t = ev.spike_table(widths=(17,), heights=(0.48,), n_fish=(10,)).iloc[0]
    assert t["deaths"] == 1  # the shoulder at 0.48 mg/L kills no fish; the day-75 peak kills one
    assert t["rmse_pct"] == pytest.approx(29.126, abs=0.01)
    wider = ev.spike_table(widths=(1, 9), heights=(0.55,), n_fish=(10,))
    assert wider["rmse_pct"].iloc[1] > wider["rmse_pct"].iloc[0] + 5  # a wider shoulder tracks worse


def test_profile_range_reproduces_the_book_water_at_56_days():
    t = ev.profile_range(periods=(56.0,), cases=(1,)).iloc[0]
    assert t["T_amp_degC"] == CASE_WATER.T_amp
    assert t["switch_day"] >= 135
    book = simulate(case(1), BangBang()).summary
    assert t["food_g"] == pytest.approx(book["food_g"], rel=1e-12)
    assert t["rmse_pct"] == pytest.approx(book["rmse_pct"], rel=1e-12)
