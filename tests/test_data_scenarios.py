import numpy as np
import pytest

import fishlib as fl
from fishlib import model
from fishlib.controllers import BangBang, Constant
from fishlib.data import load_reference


def test_reference_trajectory():
    ref = load_reference()
    assert list(ref.columns) == ["day", "weight_g", "std_g"]
    assert ref["day"].tolist() == list(range(1, 337))
    assert ref["weight_g"].iloc[0] == pytest.approx(5.57 + (24.46 - 5.57) / 28, abs=1e-12)
    assert round(ref["weight_g"].iloc[0], 2) == 6.24
    assert ref["weight_g"].iloc[-1] == pytest.approx(433.33)
    assert ref.loc[ref.day == 28, "weight_g"].item() == pytest.approx(24.46)


def test_missing_and_malformed_data_files(tmp_path):
    with pytest.raises(FileNotFoundError, match="nope.csv"):
        load_reference(tmp_path / "nope.csv")
    bad = tmp_path / "bad.csv"
    bad.write_text("week,day,weight\n0,0,5\n")
    with pytest.raises(ValueError, match="bad.csv"):
        load_reference(bad)
    nan = tmp_path / "nan.csv"
    nan.write_text("week,day,mean_weight_g,std_weight_g\n0,0,5,1\n4,28,,2\n")
    with pytest.raises(ValueError, match="nan.csv"):
        load_reference(nan)


def test_case_spike_kills_1_of_10_and_4_of_25():
    # the floor rule (default): the spike's deaths and no others, as in the paper
    for n, dead in ((10, 1), (25, 4)):
        r = fl.simulate(fl.case(3, n_fish=n), BangBang())
        assert r.summary["deaths"] == dead
        assert r.trajectory.loc[r.trajectory.day == 75, "deaths"].item() == dead
    for c in (1, 2):
        assert fl.simulate(fl.case(c), BangBang()).summary["deaths"] == 0
    assert fl.scenarios.spike_k1_window() == (16.0, 20.0)
    assert fl.scenarios.SPIKE_K1 == 18.0
    # the accumulate alternative: its spike window, and the background deaths come later, on
    # the day the carried fractions add up to a whole fish (Case 1: 10 x 0.0378 %/day x 265 days)
    from fishlib.assumptions import ACCUMULATE_SPIKE_K1
    acc = fl.Params.for_cases(deaths_rule="accumulate")
    lo, hi = fl.scenarios.spike_k1_window(params=acc)
    assert lo == pytest.approx(13.2203, abs=1e-4) and hi == pytest.approx(17.2203, abs=1e-4)
    assert lo < ACCUMULATE_SPIKE_K1 < hi and abs(ACCUMULATE_SPIKE_K1 - (lo + hi) / 2) < 0.05
    spike = {"spike_height": fl.model.uia_for_mortality(ACCUMULATE_SPIKE_K1)}
    expected = {(3, 10): [[75, 1], [137, 1]], (3, 25): [[75, 4], [141, 1], [282, 1]],
                (1, 10): [[265, 1]], (2, 10): [[276, 1]]}
    for (c, n), days in expected.items():
        t = fl.simulate(fl.case(c, n_fish=n, params=acc, **(spike if c == 3 else {})), BangBang()).trajectory
        assert t.loc[t.deaths > 0, ["day", "deaths"]].values.tolist() == days
    # the default spike of 18 kills one more of each stock on day 75 under accumulate
    for n, dead in ((10, 2), (25, 5)):
        t = fl.simulate(fl.case(3, n_fish=n, params=acc), BangBang()).trajectory
        assert t.loc[t.day == 75, "deaths"].item() == dead
    uia = fl.case(2).UIA
    assert uia.max() < 0.06 and uia.min() > 0


def test_scenario_validation():
    sc = fl.case(1)
    with pytest.raises(ValueError, match="n_fish"):
        fl.case(1, n_fish=0)
    with pytest.raises(ValueError, match="n_fish"):
        fl.case(1, n_fish=2.5)
    with pytest.raises(ValueError, match="number"):
        fl.case(4)
    with pytest.raises(ValueError, match="T must have one value per day"):
        sc.replace(T=np.ones(10))
    bad = sc.T.copy()
    bad[3] = np.nan
    with pytest.raises(ValueError, match="T must be finite"):
        sc.replace(T=bad)
    with pytest.raises(ValueError, match="w0"):
        sc.replace(w0=-1.0)
    with pytest.raises(ValueError, match=r"f must be a finite number in \[0.0, 1.0\]"):
        Constant(1.2)


def test_simulate_constant_matches_open_loop_and_metrics():
    sc = fl.case(2, n_fish=10)
    r = fl.simulate(sc, Constant(0.7))
    t = r.trajectory
    w, alive = model.simulate_open_loop(sc.w0, np.full(sc.n_days, 0.7), sc.T, sc.DO, sc.UIA, n_fish=10,
                                        params=sc.params)
    np.testing.assert_allclose(t["weight_g"], w[:-1], rtol=1e-12)
    assert r.summary["final_weight_g"] == pytest.approx(w[-1], rel=1e-12)
    assert r.summary["food_g"] == pytest.approx(0.10 * 0.7 * w[:-1].sum(), rel=1e-12)
    rel = (w[:-1] - sc.reference) / sc.reference
    assert r.summary["rmse_pct"] == pytest.approx(100 * np.sqrt(np.mean(rel**2)), rel=1e-12)
    assert list(t.columns[:10]) == ["day", "weight_g", "reference_g", "biomass_g", "alive", "f", "T", "DO", "UIA",
                                    "deaths"]


def test_extinct_population_ends_cleanly():
    sc = fl.case(1, n_fish=3).replace(UIA=np.full(336, 3.0))
    r = fl.simulate(sc, Constant(1.0))
    assert np.isfinite(r.trajectory["weight_g"]).all()
    assert (r.trajectory["weight_g"] >= 0).all()
    # floor(3 k1/100) = 2 on day 1; floor(k1/100) = 0 would spare the last fish for ever, but its
    # biomass is eaten away to 0 g and the starvation rule kills it that day
    t = r.trajectory
    assert r.summary["deaths"] == 3 and r.summary["final_weight_g"] == 0.0
    assert t["deaths"].iloc[0] == 2
    last = int(t.index[t["deaths"] > 0][-1])
    assert last > 1 and t["deaths"].iloc[last] == 1 and t["biomass_g"].iloc[last] > 0
    assert (t["status"].iloc[last + 1:] == "no fish").all()
    # the accumulate alternative: the last fish dies of its carried fraction on day 2
    acc = fl.simulate(sc.replace(params=fl.Params.for_cases(deaths_rule="accumulate")), Constant(1.0))
    assert acc.trajectory["deaths"].tolist()[:3] == [2, 1, 0] and acc.summary["final_weight_g"] == 0.0


def test_same_inputs_identical_results():
    a = fl.simulate(fl.case(3), BangBang()).trajectory
    b = fl.simulate(fl.case(3), BangBang()).trajectory
    assert a.equals(b)


def test_calibrated_water_gives_switch_near_day_135():
    from fishlib.calibration import calibrate_case_water, first_reduced_feeding_day
    from fishlib.scenarios import CASE_WATER

    assert first_reduced_feeding_day(CASE_WATER) == 135
    assert calibrate_case_water().T_amp == pytest.approx(CASE_WATER.T_amp, abs=0.02)


def test_full_ration_runs():
    from fishlib.metrics import full_ration_runs, longest_full_ration_run

    f = [0.1, 1, 1, 0.5, 1, 1, 1, 1]
    assert full_ration_runs(f) == [(2, 3), (5, 8)]
    assert longest_full_ration_run(f) == (5, 8)
    assert longest_full_ration_run([0.1, 0.2]) == (0, -1)
