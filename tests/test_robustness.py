"""The robustness study's pieces: plant draws, the adaptive MPC1, domain randomisation, summaries."""

import numpy as np
import pandas as pd
import pytest

import fishlib
from fishlib import Params
from fishlib import robustness as rb
from fishlib.controllers import MPC1, AdaptiveMPC1, BangBang, QLearning
from fishlib.controllers.qlearning import stack_params
from fishlib.measurement import Sampling
from fishlib.model import step_day

DAYS = 120  #: most properties hold on any season: its first 120 days keep the tests quick


@pytest.fixture(scope="module")
def sc():
    return rb.study_scenario(days=DAYS)


@pytest.fixture(scope="module")
def season():
    return rb.study_scenario()


# --- plants -----------------------------------------------------------------------------------

def test_calibration_moments_are_the_joint_fits_gauss_newton_covariance():
    from fishlib.data import read_joint
    from fishlib.joint_fit import JointFit, gauss_newton

    names, mean, cov = rb.calibration_moments()
    t = read_joint()
    est = dict(zip(t["parameter"], t["estimate"]))
    se = dict(zip(t["parameter"], t["se_gn"]))
    assert names == rb.JOINT_DRAWN and "n" not in names   # n is at its bound
    np.testing.assert_array_equal(mean, [est[n] for n in names])
    # the diagonal is the stored standard errors: two computations of one covariance
    np.testing.assert_allclose(np.sqrt(np.diag(cov)), [se[n] for n in names], rtol=1e-6)
    assert np.allclose(cov, cov.T) and np.linalg.eigvalsh(cov).min() > 0
    full = gauss_newton(JointFit(), t["estimate"].to_numpy(float))["cov"]
    assert np.isnan(full[list(t["parameter"]).index("n")]).all()


def test_calibration_plants_have_the_fits_mean_and_covariance_and_its_feed_accounting():
    names, mean, cov = rb.calibration_moments()
    ps = rb.calibration_plants(4000, seed=3)
    base = Params.calibrated()
    bpa = base.b * (1 - base.a)
    level = np.array([p.feed_conversion for p in ps]) / (base.feed_conversion / mean[-1])
    h_feed = np.array([p.h for p in ps]) * bpa / np.array([p.feed_conversion for p in ps])
    x = np.column_stack([h_feed, [p.m for p in ps], [p.k_min for p in ps], [p.T_min for p in ps],
                         [p.T_opt for p in ps], level])
    sd = np.sqrt(np.diag(cov))
    assert np.all(np.abs(x.mean(0) - mean) < 4 * sd / np.sqrt(len(ps)))
    np.testing.assert_allclose(x.std(0, ddof=1), sd, rtol=0.05)
    r = cov / np.outer(sd, sd)
    assert np.abs(np.corrcoef(x.T) - r).max() < 0.05
    # every other parameter is the preset's
    keep = {"h", "m", "k_min", "T_min", "T_opt", "feed_conversion"}
    assert all(p.replace(**{n: getattr(base, n) for n in keep}) == base for p in ps[:50])
    assert rb.joint_plant(dict(zip(names, mean))) == base


def test_plants_repeat_with_the_seed_and_differ_between_seeds():
    for d in ("calibration", "box"):
        assert rb.plants(d, 5, seed=1) == rb.plants(d, 5, seed=1)
        assert rb.plants(d, 5, seed=1) != rb.plants(d, 5, seed=2)
    assert rb.plants("nominal", 5) == [Params.calibrated()]
    box = rb.plants("box", 300, seed=0)
    base = Params.calibrated()
    h = np.array([p.h for p in box]) / base.h
    assert h.min() >= 0.9 and h.max() <= 1.1 and h.max() - h.min() > 0.18
    with pytest.raises(ValueError, match="distribution"):
        rb.plants("uniform", 3)


def test_study_goal_leaves_room_to_act(season):
    """The reachable goal: full feeding overshoots it, so a controller must cut the ration too."""
    from fishlib.controllers import OpenLoop

    r = fishlib.simulate(season, OpenLoop(1.0))
    assert r.summary["final_weight_g"] > 1.15 * season.reference[-1]
    assert season.params == Params.calibrated()


def test_non_forecasters_are_identical_under_every_forecast(sc):
    """Why the perfect and persistence forecasts are run only for the forecasting controllers."""
    from fishlib.controllers import PID, FeedingTable

    ps = rb.plants("calibration", 2, seed=0)
    ctrls = {"bang-bang": BangBang(), "PID": PID(anti_windup="clamping"), "feeding table": FeedingTable(),
             "MPC1": MPC1(solver="newton")}
    water = [s for s in rb.settings("calibration") if s.water is not None]
    runs = [fishlib.sweep.run_study(sc, ps, ctrls, [s], seed=5, progress=False) for s in water]
    keys = ["rmse_pct", "feed_g", "final_weight_g", "deaths"]
    for c in ("bang-bang", "PID", "feeding table"):
        vals = [r[r.controller == c][keys].to_numpy() for r in runs]
        assert all(np.array_equal(vals[0], v) for v in vals[1:])
    mpc = [r[r.controller == "MPC1"]["rmse_pct"].to_numpy() for r in runs]
    assert not np.array_equal(mpc[0], mpc[1]) and not np.array_equal(mpc[1], mpc[2])
    assert list(rb.setting_controllers(water[0], ctrls)) == ["MPC1"]


# --- the adaptive MPC1 ----------------------------------------------------------------------------

def test_adaptive_mpc1_converges_to_the_plants_growth_factor(season):
    sc = season  # converging takes the season
    p = sc.params
    for true in (0.9, 1.15):
        ctrl = AdaptiveMPC1()
        r = fishlib.simulate(sc, ctrl, plant=p.replace(h=p.h * true))
        th = np.array(ctrl.theta_history)
        assert th[0] == 1.0 and len(th) == sc.n_days
        # on the preset the estimate settles 0.8 % (0.9) and 1.0 % (1.15) from the truth: within 1.5 %,
        # and ten times closer than where it started
        assert abs(th[-1] - true) < 0.015 * true and abs(th[-1] - true) < 0.1 * abs(1.0 - true)
        assert r.summary["failed_solves"] == 0


def test_adaptive_mpc1_converges_from_noisy_weekly_samples(season):
    sc, p = season, season.params
    ends = []
    for seed in range(4, 9):   # one season's estimate scatters by about 0.04 around the truth
        ctrl = AdaptiveMPC1()
        fishlib.simulate(sc, ctrl, plant=p.replace(h=p.h * 1.15), measurement=Sampling(k=5, every=7), seed=seed)
        ends.append(ctrl.theta_history[-1])
    assert abs(np.mean(ends) - 1.15) < 0.02 and max(abs(np.array(ends) - 1.15)) < 0.1
    th = np.array(ctrl.theta_history)
    # theta only moves on weighing days (day 1, 8, 15, ...; the first has nothing to compare)
    moved = np.flatnonzero(np.diff(th) != 0) + 1
    assert set(moved) <= set(range(7, sc.n_days, 7))


def test_adaptive_mpc1_on_the_nominal_plant_is_mpc1(sc):
    """theta stays 1 when the plant is the model, and the season is MPC1's to solver tolerance."""
    a, m = AdaptiveMPC1(), MPC1()
    ra, rm = fishlib.simulate(sc, a), fishlib.simulate(sc, m)
    assert np.max(np.abs(np.array(a.theta_history) - 1.0)) < 1e-4
    assert abs(ra.summary["rmse_pct"] - rm.summary["rmse_pct"]) < 1e-3


def test_adaptive_mpc1_rejects_bad_arguments():
    with pytest.raises(ValueError, match="p0"):
        AdaptiveMPC1(p0=0)
    with pytest.raises(ValueError, match="forget"):
        AdaptiveMPC1(forget=1.5)
    with pytest.raises(ValueError, match="theta_bounds"):
        AdaptiveMPC1(theta_bounds=(1.2, 2.0))


def test_adaptive_mpc1_lockstep_equals_one_by_one(sc):
    ps = rb.plants("box", 3, seed=5)
    kw = dict(settings=rb.settings("calibration")[:2], seed=1, progress=False)
    a = fishlib.sweep.run_study(sc, ps, {"A": AdaptiveMPC1()}, lockstep=True, **kw)
    b = fishlib.sweep.run_study(sc, ps, {"A": AdaptiveMPC1()}, lockstep=False, **kw)
    cols = [c for c in a.columns if c != "solve_time_s"]
    pd.testing.assert_frame_equal(a[cols], b[cols], check_exact=False, rtol=1e-9)


# --- domain randomisation --------------------------------------------------------------------------

def test_stack_params_reproduces_each_plant(sc):
    ps = rb.plants("box", 4, seed=2)
    stacked = stack_params(ps, 4)
    xi = np.full(4, 62.4)
    out, alive, _, _ = step_day(xi, np.full(4, 10), 1.0, 29.0, 2.0, 0.01, stacked, carry=0.0)
    for k, p in enumerate(ps):
        one, _, _, _ = step_day(62.4, 10, 1.0, 29.0, 2.0, 0.01, p, carry=0.0)
        assert out[k] == pytest.approx(float(one), rel=1e-12)
    with pytest.raises(ValueError, match="must return 4"):
        stack_params(ps[:3], 4)


def test_domain_randomised_training_is_seeded_and_leaves_the_default_unchanged(sc):
    plain = QLearning(n_envs=16).train(sc, episodes=64, seed=3, progress=False)
    again = QLearning(n_envs=16).train(sc, episodes=64, seed=3, progress=False, plant_sampler=None)
    np.testing.assert_array_equal(plain.Q, again.Q)
    dr1 = QLearning(n_envs=16).train(sc, episodes=64, seed=3, progress=False, plant_sampler=rb.plant_sampler("box"))
    dr2 = QLearning(n_envs=16).train(sc, episodes=64, seed=3, progress=False, plant_sampler=rb.plant_sampler("box"))
    np.testing.assert_array_equal(dr1.Q, dr2.Q)
    assert not np.array_equal(dr1.Q, plain.Q)
    with pytest.raises(ValueError, match="plant_sampler"):
        QLearning().train(sc, episodes=8, plant_sampler=3, progress=False)


def test_plant_sampler_draws_fresh_plants(sc):
    rng = np.random.default_rng(0)
    s = rb.plant_sampler("calibration")
    a, b = s(rng, 3), s(rng, 3)
    assert len(a) == 3 and a != b


# --- summaries --------------------------------------------------------------------------------------

def test_bootstrap_ci_known_cases():
    est, lo, hi = rb.bootstrap_ci(np.full(50, 2.5), seed=1)
    assert est == lo == hi == 2.5
    x = np.random.default_rng(7).normal(1.0, 2.0, 4000)
    est, lo, hi = rb.bootstrap_ci(x, n_boot=4000, seed=2)
    se = x.std(ddof=1) / np.sqrt(x.size)
    assert est == pytest.approx(x.mean())
    assert lo == pytest.approx(est - 1.96 * se, abs=0.1 * se) and hi == pytest.approx(est + 1.96 * se, abs=0.1 * se)
    assert rb.bootstrap_ci(x, seed=5) == rb.bootstrap_ci(x, seed=5)
    with pytest.raises(ValueError, match="level"):
        rb.bootstrap_ci(x, level=1.0)
    with pytest.raises(ValueError, match="x must"):
        rb.bootstrap_ci([1.0])


def _toy():
    rows = []
    rng = np.random.default_rng(0)
    for i in range(40):
        b = rng.normal(10, 1)
        for c, shift in (("bang-bang", 0.0), ("A", -1.0), ("B", 0.5)):
            rows.append({"distribution": "d", "plant": i, "setting": "s", "controller": c, "rmse_pct": b + shift,
                         "food_g": 100 + shift})
    return pd.DataFrame(rows)


def test_paired_differences_on_a_known_shift():
    pdiff = rb.paired_differences(_toy(), metrics=("rmse_pct", "food_g"), seed=0)
    a = pdiff[(pdiff.controller == "A") & (pdiff.metric == "rmse_pct")].iloc[0]
    # the shift is the same on every plant: the paired difference has no spread at all
    assert a.mean_diff == pytest.approx(-1.0) and a.ci_lo == pytest.approx(-1.0) and a.ci_hi == pytest.approx(-1.0)
    assert a.n == 40
    b = pdiff[(pdiff.controller == "B") & (pdiff.metric == "food_g")].iloc[0]
    assert b.rel_diff_pct == pytest.approx(0.5)
    with pytest.raises(ValueError, match="baseline"):
        rb.paired_differences(_toy(), baseline="nobody")


def test_summary_table_medians_and_ranges():
    t = rb.summary_table(_toy(), metrics=("food_g",))
    a = t[t.controller == "A"].iloc[0]
    assert a.food_g_median == 99.0 and a.food_g_p5 == 99.0 and a.n == 40
    f = rb.formatted_summary(t, metrics=("food_g",))
    assert f[f.controller == "A"]["food (g/fish)"].iloc[0] == "99 [99, 99]"


def test_check_rows_recomputes_a_small_study(sc):
    """A study run with run_robustness's seeds is reproduced row by row by check_rows."""
    ps = rb.plants("calibration", 3, seed=0)
    frames = rb.run_distribution(sc, "calibration", ps, {"bang-bang": BangBang(), "MPC1 adaptive": AdaptiveMPC1()},
                                 progress=False)
    df = pd.concat(frames, ignore_index=True)
    chk = rb.check_rows(df, [0, 7, len(df) - 1], days=DAYS)
    assert chk["equal"].all() and len(chk) == 3
    bad = df.copy()
    bad.loc[7, "rmse_pct"] *= 1 + 1e-6  # beyond another CPU's last bits (CHECK_RTOL)
    assert not rb.check_rows(bad, [7], days=DAYS)["equal"].iloc[0]


def test_check_rows_rebuilds_a_q_learning_row_from_its_agent(sc):
    agent = QLearning(n_envs=16).train(sc, episodes=32, seed=0, progress=False)
    ps = rb.plants("box", 2, seed=0)
    df = pd.concat(rb.run_distribution(sc, "box", ps, {"Q-learning": agent}, progress=False), ignore_index=True)
    assert rb.check_rows(df, [1], agents={"nominal": agent}, days=DAYS)["equal"].all()
    with pytest.raises(ValueError, match="agents="):
        rb.check_rows(df, [1], days=DAYS)


def test_run_robustness_small(sc):
    # the whole pipeline on the season's first 60 days (the committed study runs all 336)
    df, info = rb.run_robustness(n_plants=2, mpc2_plants=1, episodes=16, progress=False, days=60)
    assert info["days"] == 60
    assert list(df.columns[:4]) == ["distribution", "plant", "setting", "controller"]
    n = df.groupby(["distribution", "controller"]).size()
    # bang-bang meets 3 of the nominal plant's 5 settings (not the perfect and persistence forecasts)
    assert n[("nominal", "bang-bang")] == 3 and n[("calibration", "MPC1 adaptive")] == 10
    assert n[("box", "Q-learning DR")] == 6 and n[("box", "MPC2")] == 3
    assert n[("calibration", "MPC2")] == 5 and n[("nominal", "MPC2")] == 5
    assert set(info) >= {"train_s", "sweep_s", "mpc2_s"}
    # the MPC2 subset met the same plants and noise as the full sweep: its rows recompute from the sweep's seeds
    rows = df.index[(df.controller.isin(["MPC2", "MPC1 adaptive"])) & (df.distribution == "calibration")
                    & (df.setting == "noisy weighing")]
    assert rb.check_rows(df, list(rows), days=60)["equal"].all()
    assert not rb.check_rows(df, list(rows)[:1], days=61)["equal"].any()  # another season is another result


def test_study_plots_only_read_the_table():
    import matplotlib.pyplot as plt

    from fishlib import plots

    df = _toy()
    fig = plots.study_boxes(df, metrics=("rmse_pct", "food_g"))
    assert len(fig.axes) == 2 and [t.get_text() for t in fig.axes[0].get_xticklabels()] == ["bang-bang", "A", "B"]
    pdiff = rb.paired_differences(df, metrics=("rmse_pct",))
    fig2 = plots.paired_intervals(pdiff, "rmse_pct")
    assert [t.get_text() for t in fig2.axes[0].get_yticklabels()] == ["A", "B"]
    plt.close("all")


def test_check_rows_allows_another_cpus_last_bits_but_not_a_change():
    # the committed study was computed on one CPU; another CPU differs by 4e-11 at most
    # (make portable), a change of the code by far more
    from fishlib import robustness as rb

    study = pd.read_parquet(rb.STUDY_PATH)
    row = study.index[(study.controller == "bang-bang") & (study.setting == "model error")][0]
    assert rb.check_rows(study, [row])["equal"].all()
    nudged = study.copy()
    nudged.loc[row, "food_g"] *= 1 + 1e-11
    assert rb.check_rows(nudged, [row])["equal"].all()
    assert rb.check_rows(nudged, [row])["max_rel_diff"].iloc[0] == pytest.approx(1e-11, rel=1e-3)
    nudged.loc[row, "food_g"] *= 1 + 1e-6
    assert not rb.check_rows(nudged, [row])["equal"].any()
    nudged = study.copy()
    nudged.loc[row, "deaths"] += 1  # counts compare exactly
    assert not rb.check_rows(nudged, [row])["equal"].any()
