"""Economic MPC (fishlib.controllers.economic): its prediction is the season's profit, its sign rules, its floor."""
import warnings

import numpy as np
import pytest

from fishlib import Params, case, simulate
from fishlib.controllers import MPC1, Constant
from fishlib.controllers.base import Observation
from fishlib.controllers.economic import EconomicMPC1
from fishlib.economics import Prices, economic_summary

P = Params.calibrated()
NO_POWER = Prices(73.9, 28.4, 0.0)


def morning(sc, r):
    tr = r.trajectory
    return Observation(day=1, index=0, weight_g=float(tr.weight_g[0]), biomass_g=float(tr.biomass_g[0]), alive=10,
                       T=float(sc.T[0]), DO=float(sc.DO[0]), UIA=float(sc.UIA[0]), reference_g=float(sc.reference[0]))


def test_the_plans_value_is_the_seasons_profit():
    # the NLP's cost of a constant plan on day 1 against the profit of that season, simulated day by day
    sc = case(1, n_fish=10, params=P)
    r = simulate(sc, Constant(0.7))
    e = economic_summary(r, NO_POWER)
    c = EconomicMPC1(prices=NO_POWER, lam=0.0)
    c.setup(sc, P)
    J = float(c.cost_function(np.full(8, 0.7), c.parameters(morning(sc, r))))
    stocked_thb = 73.9 * float(r.trajectory.biomass_g[0]) / 1000
    want = -(e["revenue"] - stocked_thb - e["feed_cost"])      # -10.07 THB: the gain is worth less than its feed
    assert J == pytest.approx(want, abs=0.1)                   # 0.05 % of the 195 THB revenue
    assert abs(J - want) > 1e-6                                # (blocks with mean water: not the same arithmetic)


def test_block_days_split_the_days_left():
    sc = case(1, params=P)
    c = EconomicMPC1(blocks=4, harvest_day=200)
    c.setup(sc, P)
    assert c.block_days(0).tolist() == [67, 66, 66]            # 199 days after today, in three blocks
    assert c.block_days(198).tolist() == [1, 0, 0] and c.block_days(250).tolist() == [0, 0, 0]
    short = EconomicMPC1(blocks=4, lookahead=7)
    short.setup(sc, P)
    assert short.block_days(0).tolist() == [2, 2, 2]


def test_myopic_feeds_full_and_dear_feed_is_not_fed():
    sc = case(1, n_fish=10, params=P).first_days(20)
    # one day ahead, valued at the harvest price: a gram grown costs 1/feed_conversion g of feed, worth it
    r = simulate(sc, EconomicMPC1(lookahead=1, prices=NO_POWER))
    assert r.summary["failed_solves"] == 0 and np.all(r.trajectory["f"] > 0.999)
    # feed dearer than fish: nothing fed without the welfare constraint; maintenance with it
    dear = Prices(73.9, 500.0, 0.0)
    r0 = simulate(sc, EconomicMPC1(prices=dear, grow=False))
    assert np.all(r0.trajectory["f"] < 1e-4)
    r1 = simulate(sc, EconomicMPC1(prices=dear))
    w = r1.trajectory["weight_g"].to_numpy()
    f = r1.trajectory["f"].to_numpy()
    assert np.all(np.diff(w) > -1e-6) and np.all(f > 0.0) and np.all(f < 0.2)
    assert np.allclose(w, w[0], rtol=1e-4)                     # held at the stocked weight: it pays for no growth


def test_harvest_day_stops_the_feeding():
    sc = case(1, n_fish=10, params=P).first_days(30)
    r = simulate(sc, EconomicMPC1(harvest_day=20))
    assert np.all(r.trajectory["f"].to_numpy()[20:] == 0.0)
    with pytest.raises(ValueError, match="harvest_day"):
        simulate(sc, EconomicMPC1(harvest_day=31))


def test_floor_it_earns_more_than_mpc1_on_the_nominal_plant():
    from fishlib.farmer import farmer_scenario
    from fishlib.pond import Pond

    sc = farmer_scenario()
    with warnings.catch_warnings():
        warnings.simplefilter("error")      # no solver-failure warning either
        eco = simulate(sc, EconomicMPC1(), pond=Pond())
    mpc = simulate(sc, MPC1(), pond=Pond())
    pe, pm = economic_summary(eco)["profit"], economic_summary(mpc)["profit"]
    assert eco.summary["failed_solves"] == 0 and eco.summary["loss_from_peak"] < 1e-3
    assert pe - pm > 40.0                     # THB for 10 fish (measured: -8.7 against -63.1)
    assert eco.summary["rmse_pct"] > 50.0      # and it does not track: a different objective


@pytest.mark.parametrize("kw,match", [
    ({"blocks": 1}, "blocks"), ({"steps": 0}, "steps"), ({"prices": 3.0}, "prices"),
    ({"harvest_day": 0}, "harvest_day"), ({"lookahead": 0}, "lookahead"), ({"grow": "yes"}, "grow"),
    ({"solver": "newton"}, "solver"),
])
def test_bad_input(kw, match):
    with pytest.raises(ValueError, match=match):
        EconomicMPC1(**kw)
