"""Issue 20: no controller immune to the water, total-spread variability, forecast isolated, deaths by decision."""
import numpy as np
import pytest

from fishlib import Params, case, simulate
from fishlib.controllers import MPC1, MPC2, PID, BangBang, Constant, QLearning
from fishlib.fair import ammonia_deaths, fair_settings, forecast_study, phi_sensitivity
from fishlib.pond import Pond
from fishlib.scenarios import WaterProfile
from fishlib.sweep import Setting, run_cell
from fishlib.water import WaterModel

DAYS = 60


@pytest.fixture(scope="module")
def season():
    return case(1, params=Params.for_cases()).first_days(DAYS)


@pytest.fixture(scope="module")
def agent(season):
    return QLearning().train(season, episodes=8, seed=0, progress=False)


def _perturbed(sc):
    """The scenario's water with a warm, low-oxygen, ammonia-rich fortnight."""
    T, DO, UIA = sc.T.copy(), sc.DO.copy(), sc.UIA.copy()
    T[20:35] += 2.0
    DO[20:35] *= 0.6
    UIA[20:35] *= 2.0
    return {"T": T, "DO": DO, "UIA": UIA}


def test_every_controller_meets_the_disturbance_in_the_pond(season, agent):
    """Done-when of issue 20: perturb the water and every controller's season changes."""
    controllers = {"bang-bang": BangBang(), "PID": PID(anti_windup="clamping"), "MPC1": MPC1(),
                   "MPC2": MPC2(horizon=3), "Q-learning": agent, "open loop": Constant(1.0)}
    water = _perturbed(season)
    for label, ctrl in controllers.items():
        a = simulate(season, ctrl, pond=Pond()).summary
        b = simulate(season, ctrl, pond=Pond(), water=water).summary
        assert a["final_weight_g"] != pytest.approx(b["final_weight_g"], rel=1e-6), label
        assert a["rmse_pct"] != pytest.approx(b["rmse_pct"], rel=1e-6), label


def test_every_study_controller_meets_the_disturbance_in_the_pond():
    """The same on the robustness study's own fish, goal and controllers (farm baselines included)."""
    from fishlib import robustness as rb

    sc = rb.study_scenario(days=DAYS)
    controllers = {**rb.study_controllers("calibration"), "MPC2": MPC2(horizon=3),
                   "Q-learning": QLearning().train(sc, episodes=8, seed=0, progress=False)}
    assert set(rb.CONTROLLERS) <= set(controllers) | {"Q-learning DR"}
    water = _perturbed(sc)
    for label, ctrl in controllers.items():
        a = simulate(sc, ctrl, pond=Pond())
        b = simulate(sc, ctrl, pond=Pond(), water=water)
        # the season changes: the weights it passes through, and the feed or the tracking (a feedback
        # controller may bring the fish back to the goal by the last day, as MPC1 does here)
        wa, wb = a.trajectory["weight_g"].to_numpy(), b.trajectory["weight_g"].to_numpy()
        assert np.abs(wa - wb).max() > 1e-3, label
        assert (a.summary["feed_g"] != pytest.approx(b.summary["feed_g"], rel=1e-6)
                or a.summary["rmse_pct"] != pytest.approx(b.summary["rmse_pct"], rel=1e-6)), label


def test_legacy_mpc2_is_immune_by_construction(season):
    """The flaw the pond removes: in the paper's loop MPC2's season ignores the disturbed water."""
    a = simulate(season, MPC2(horizon=3)).summary
    b = simulate(season, MPC2(horizon=3), water=_perturbed(season)).summary
    assert a["final_weight_g"] == b["final_weight_g"] and a["rmse_pct"] == b["rmse_pct"]


def test_total_spread_is_the_measured_spread():
    sc = case(1, water=WaterProfile(T_amp=2.5, DO_mean=2.0, DO_amp=0.5))
    total = WaterModel.pond(around="scenario", spread="total")
    added = WaterModel.pond(around="scenario")
    rng = np.random.default_rng(0)
    Ts, DOs = [], []
    for _ in range(300):
        w = total.sample(sc, rng)
        Ts.append(w["T"])
        DOs.append(w["DO"])
    Ts, DOs = np.concatenate(Ts), np.concatenate(DOs)
    assert np.std(Ts) == pytest.approx(2.06, rel=0.03)                # the pond's SD, in total
    assert np.std(DOs) / np.mean(DOs) == pytest.approx(3.41 / 9.6, rel=0.03)
    assert np.mean(DOs) == pytest.approx(2.0, rel=0.02)                # around the Case's own mean
    Ta = np.concatenate([added.sample(sc, rng)["T"] for _ in range(300)])
    assert np.std(Ta) == pytest.approx(np.hypot(2.06, 2.5 / np.sqrt(2)), rel=0.03)   # the old layer on top


def test_forecast_isolated_on_identical_water(season):
    # a reference the pond's fish pass (half the measured curve), so MPC1 must cut the ration
    # and its forecast of the water matters
    reach = season.replace(reference=0.5 * season.reference)
    ctrls = {"bang-bang": BangBang(), "MPC1": MPC1(), "MPC2": MPC2(horizon=3)}
    df = forecast_study(reach, [reach.params] * 2, ctrls, progress=False)
    piv = df.pivot_table(index=["plant", "controller"], columns="setting", values="rmse_pct")
    bb = piv.xs("bang-bang", level="controller")
    assert (bb.nunique(axis=1) == 1).all()            # no forecast: identical water, identical season
    for c in ("MPC1", "MPC2"):
        t = piv.xs(c, level="controller")
        assert (t.nunique(axis=1) == 3).all(), c      # each forecast its own season


def test_persistence_is_restored_after_the_cell(season):
    mpc = MPC1()
    s = Setting("p", water=WaterModel.pond(around="scenario", spread="total"), pond=Pond(), forecast="persistence")
    run_cell(season.first_days(10), season.params, s, mpc, np.random.SeedSequence(0))
    assert mpc.forecast == "profile"


def test_phi_changes_the_water_and_the_table_says_by_how_much(season):
    t = phi_sensitivity(season, {"f=1": Constant(1.0)}, phis=(0.0, 0.9), n=3, progress=False)
    assert t.loc[t["phi"] == 0.9, "change"].iloc[0] == 0.0
    assert t.loc[t["phi"] == 0.0, "change"].iloc[0] != 0.0
    with pytest.raises(ValueError, match="phis"):
        phi_sensitivity(season, {"f=1": Constant(1.0)}, phis=(1.0,), n=1, progress=False)


def test_feeding_and_exchange_change_deaths():
    t = ammonia_deaths({"f = 1": Constant(1.0), "f = 0.3": Constant(0.3), "bang-bang": BangBang(),
                        "MPC2": MPC2(horizon=3)}, days=80).set_index("controller")["deaths"]
    assert t["f = 1"] > t["f = 0.3"]       # the feed's ammonia on the spike
    assert t["MPC2"] < t["bang-bang"]      # exchange dilutes it
    # without the pond (the paper's loop) the spike kills one of ten whatever the feeding
    assert [simulate(case(3).first_days(80), c).summary["deaths"] for c in (Constant(1.0), Constant(0.3))] == [1, 1]


def test_setting_checks():
    with pytest.raises(ValueError, match="Setting.forecast"):
        Setting(forecast="oracle")
    with pytest.raises(ValueError, match="Setting.pond"):
        Setting(pond="big")
    assert [s.pond is not None for s in fair_settings()] == [True, True, True]
