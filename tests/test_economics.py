"""Profit of a season (fishlib.economics): exact values on a tiny synthetic Result, and the season's own summary."""
import math

import numpy as np
import pandas as pd
import pytest

from fishlib import Params, case, simulate
from fishlib import economics as ec
from fishlib.controllers import BangBang, Constant
from fishlib.economics import ECONOMIC_KEYS, Prices, economic_summary, profit
from fishlib.pond import Pond
from fishlib.scenarios import Scenario
from fishlib.simulate import Result

# a fish whose satiation intake is 0.5 w g feed a day in unlimiting water at T_opt (tau = sigma = v = 1)
FISH = Params.for_cases().replace(h=0.5, rho=1.0, m=1.0)
PRICES = Prices(fish_per_kg=100.0, feed_per_kg=20.0, electricity_per_kwh=4.0, currency="THB")


def season(T=(29.7, 29.7, 29.7), pond=False, feed_g=7.75):
    """Three days, 2 fish of 10 g, fed f = 1, 0.5, 0 to 12 g each; one dies on day 2.

    Stock feed by hand: 1 x 0.5 x 10 g x 2 fish = 10 g; 0.5 x 0.5 x 11 x 2 = 5.5 g; 0: per fish
    10/2 + 5.5/2 = 7.75 g (the summary's feed_g).
    """
    sc = Scenario("tiny", np.full(3, 29.7), np.full(3, 8.0), np.full(3, 0.0), np.array([10.0, 11.0, 12.0]), n_fish=2,
                  w0=10.0, params=FISH)
    tr = pd.DataFrame({"day": [1, 2, 3], "weight_g": [10.0, 11.0, 12.0], "biomass_g": [20.0, 22.0, 12.0],
                       "alive": [2, 2, 1], "f": [1.0, 0.5, 0.0], "T": list(T), "DO": [8.0] * 3, "UIA": [0.0] * 3})
    summary = {"final_biomass_g": 12.5, "feed_g": feed_g}
    if pond:   # 100 W heating on day 1, 2 W aeration every day, 50 W cooling on day 3
        tr["heat_w"] = [100.0, 0.0, -50.0]
        tr["aeration_w"] = [2.0, 2.0, 2.0]
        summary["energy_kwh"] = (100.0 + 2.0 + 2.0 + 50.0 + 2.0) * 24.0 / 1000.0
    return Result(sc, "synthetic", tr, summary)


def test_feed_by_hand():
    np.testing.assert_allclose(ec.feed_fed_g(season()), [10.0, 5.5, 0.0], rtol=1e-14)
    np.testing.assert_allclose(ec.feed_fed_g(season(), harvest_day=1), [10.0, 0.0, 0.0], rtol=1e-14)
    # a summary whose feed is not this trajectory's under this model: refused, not re-billed
    with pytest.raises(ValueError, match="give params= the model"):
        ec.feed_fed_g(season(feed_g=7.0))


def test_profit_by_hand():
    e = economic_summary(season(), PRICES)
    assert set(e) == set(ECONOMIC_KEYS)
    assert e["revenue"] == pytest.approx(100.0 * 12.5 / 1000, rel=1e-14)       # 1.25 THB
    assert e["feed_cost"] == pytest.approx(20.0 * 15.5 / 1000, rel=1e-14)      # 0.31 THB: the stock's 15.5 g
    assert e["energy_cost"] == 0.0 and e["energy_kwh"] == 0.0
    assert e["profit"] == pytest.approx(1.25 - 0.31, rel=1e-14)
    assert e["margin_per_kg"] == pytest.approx(0.94 / 0.0125, rel=1e-12)
    assert e["feed_kg"] == pytest.approx(0.0155, rel=1e-14) and e["harvest_kg"] == 0.0125
    # not the per-fish feed x fish stocked: 7.75 x 2 = 15.5 here only because nobody died before eating
    early = economic_summary(season(), PRICES, harvest_day=1)   # sold the morning of day 2: 22 g
    assert early["revenue"] == pytest.approx(100.0 * 22.0 / 1000, rel=1e-14)
    assert early["feed_cost"] == pytest.approx(20.0 * 10.0 / 1000, rel=1e-14)
    assert profit(season(), PRICES) == e["profit"]


def test_energy_by_hand():
    r = season(pond=True)
    kwh = ec.energy_kwh(r)
    np.testing.assert_allclose(kwh, [102 * 0.024, 2 * 0.024, 52 * 0.024], rtol=1e-14)   # cooling costs as heating
    e = economic_summary(r, PRICES)
    assert e["energy_kwh"] == r.summary["energy_kwh"] == pytest.approx(kwh.sum(), rel=1e-14)
    assert e["energy_cost"] == pytest.approx(4.0 * 156 * 0.024, rel=1e-14)
    assert e["profit"] == pytest.approx(e["revenue"] - e["feed_cost"] - e["energy_cost"], rel=1e-14)
    assert economic_summary(r, PRICES, harvest_day=1)["energy_kwh"] == pytest.approx(102 * 0.024, rel=1e-14)
    # no pond, water changed: no energy model, refused (never priced at 0)
    warm = season(T=(30.7, 29.7, 29.7))
    with pytest.raises(ValueError, match="without a pond"):
        ec.energy_kwh(warm)
    # ... unless that water was the site's own (a drawn water season)
    site = {"T": [30.7, 29.7, 29.7], "DO": [8.0] * 3, "UIA": [0.0] * 3}
    assert ec.energy_kwh(warm, ambient=site).sum() == 0.0


def test_a_real_season_reads_its_summary():
    sc = case(3, params=Params.calibrated())   # the Case 3 spike kills one fish
    r = simulate(sc, BangBang(), pond=Pond())
    s = r.summary
    assert s["deaths"] >= 1
    stock = ec.feed_fed_g(r)
    stocked = float(r.trajectory["biomass_g"].iloc[0])
    # two independent routes to the stock's feed: the trajectory's daily feed, and simulate's FCR x gain
    assert stock.sum() == pytest.approx(s["fcr"] * (s["final_biomass_g"] - stocked), rel=1e-12)
    assert stock.sum() < s["feed_g"] * s["n_fish"]      # per-fish x stocked would bill the dead fish
    e = economic_summary(r)
    assert e["energy_kwh"] == s["energy_kwh"]
    assert ec.energy_kwh(r).sum() == pytest.approx(s["energy_kwh"], rel=1e-12)
    assert e["revenue"] == pytest.approx(73.9 * s["final_biomass_g"] / 1000, rel=1e-14)
    assert e["feed_cost"] == pytest.approx(28.4 * stock.sum() / 1000, rel=1e-14)
    assert e["energy_cost"] == pytest.approx(4.18 * s["energy_kwh"], rel=1e-14)


def test_the_model_the_season_ran():
    sc = case(1, n_fish=2).first_days(20)
    other = Params.calibrated()
    r = simulate(sc, Constant(0.7), other)      # the controller's model is not the scenario's
    with pytest.raises(ValueError, match="params"):
        ec.feed_fed_g(r)
    assert ec.feed_fed_g(r, other).sum() / 2 == pytest.approx(r.summary["feed_g"], rel=1e-12)


def test_unfed_fish_earn_their_weight():
    r = simulate(case(1, n_fish=1).first_days(10), Constant(0.0))
    e = economic_summary(r, PRICES)
    assert e["feed_kg"] == 0.0 and e["profit"] == pytest.approx(100.0 * r.summary["final_biomass_g"] / 1000)


def test_prices_defaults_arithmetic():
    p = Prices.thailand()
    assert (p.fish_per_kg, p.feed_per_kg, p.electricity_per_kwh) == (73.9, 28.4, 4.18)
    assert p.fish_per_kg == round(85 / 1.15, 1) and p.feed_per_kg == round(0.5834 * 101988 / (1.47 * 1425), 1)


def test_one_pond():
    assert not hasattr(ec, "Pond")   # fishlib.pond.Pond is the one pond


@pytest.mark.parametrize("call,match", [
    (lambda: Prices(1.0, float("nan"), 1.0), "feed_per_kg"),
    (lambda: Prices(1.0, 1.0, -4.0), "electricity_per_kwh"),
    (lambda: Prices(1.0, 1.0, 1.0, currency=""), "currency"),
    (lambda: profit("not a result"), "result must be"),
    (lambda: profit(season(), prices=3.0), "prices must be"),
    (lambda: profit(season(), PRICES, harvest_day=4), "harvest_day"),
    (lambda: profit(season(), PRICES, params="fish"), "params must be"),
    (lambda: ec.energy_kwh(season(), ambient={"T": [1.0]}), "ambient must be"),
    (lambda: ec.energy_kwh(season(), ambient={"T": [1.0], "DO": [1.0], "UIA": [1.0]}), "ambient"),
])
def test_bad_input(call, match):
    with pytest.raises((ValueError, TypeError), match=match):
        call()


def test_nan_margin_when_nothing_is_harvested():
    r = season()
    dead = Result(r.scenario, "synthetic", r.trajectory, {**r.summary, "final_biomass_g": 0.0})
    assert math.isnan(economic_summary(dead, PRICES)["margin_per_kg"])
