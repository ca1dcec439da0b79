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
    # deaths on the spike day are the paper's; the accumulated background deaths come later,
    # on the day the carried fractions add up to a whole fish (Case 1: 10 x 0.0378 %/day x 265 days)
    expected = {(3, 10): [[75, 1], [137, 1]], (3, 25): [[75, 4], [141, 1], [282, 1]],
                (1, 10): [[265, 1]], (2, 10): [[276, 1]]}
    for (c, n), days in expected.items():
        t = fl.simulate(fl.case(c, n_fish=n), BangBang()).trajectory
        assert t.loc[t.deaths > 0, ["day", "deaths"]].values.tolist() == days
    lo, hi = fl.scenarios.spike_k1_window()
    assert lo == pytest.approx(13.2203, abs=1e-4) and hi == pytest.approx(17.2203, abs=1e-4)
    assert lo < fl.scenarios.SPIKE_K1 < hi and abs(fl.scenarios.SPIKE_K1 - (lo + hi) / 2) < 0.05
    floor = fl.Params.for_cases(deaths_rule="floor")
    assert fl.scenarios.spike_k1_window(params=floor) == (16.0, 20.0)
    for c, n, dead in ((3, 10, 1), (3, 25, 3), (1, 10, 0), (2, 10, 0)):  # the floor rule: no background deaths
        assert fl.simulate(fl.case(c, n_fish=n, params=floor), BangBang()).summary["deaths"] == dead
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
        sc.with_(T=np.ones(10))
    bad = sc.T.copy()
    bad[3] = np.nan
    with pytest.raises(ValueError, match="T must be finite"):
        sc.with_(T=bad)
    with pytest.raises(ValueError, match="w0"):
        sc.with_(w0=-1.0)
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
    sc = fl.case(1, n_fish=3).with_(UIA=np.full(336, 3.0))
    r = fl.simulate(sc, Constant(1.0))
    assert np.isfinite(r.trajectory["weight_g"]).all()
    assert (r.trajectory["weight_g"] >= 0).all()
    assert r.summary["deaths"] == 3  # 2 on day 1, the last fish on day 2 (accumulated fractional deaths)
    assert r.trajectory["deaths"].tolist()[:3] == [2, 1, 0] and r.summary["final_weight_g"] == 0.0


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
