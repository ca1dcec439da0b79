"""The farmer's study (fishlib.farmer): cells, common random numbers, exact rechecks, rankings."""
import numpy as np
import pandas as pd
import pytest

from fishlib import farmer
from fishlib.controllers import PID, BangBang, OpenLoop


def small(n=2, days=20):
    ctrls = {"bang-bang": BangBang(), "PID": PID(anti_windup="clamping"), "open loop": OpenLoop(1.0)}
    return farmer.run_farmer(n=n, days=days, progress=False, controllers=ctrls)


def test_cells_and_rows():
    df, info = small()
    assert len(df) == len(farmer.cells(2)) * 3 == 21
    assert not df.duplicated(["distribution", "plant", "setting", "controller"]).any()
    # every row carries the summary and the economics, and profit adds up
    assert np.allclose(df.profit, df.revenue - df.feed_cost - df.energy_cost, rtol=0, atol=1e-12)
    assert np.allclose(df.energy_kwh, df.energy_kwh.iloc[0])   # the base aeration, the same for everyone
    assert info["days"] == 20 and set(info["cpu_seconds"]) == {"bang-bang", "PID", "open loop"}


def test_same_seed_same_table_and_common_numbers():
    a, _ = small()
    b, _ = small()
    pd.testing.assert_frame_equal(a, b)
    assert farmer.cell_seed("box", 1, "exact").entropy != farmer.cell_seed("box", 0, "exact").entropy
    # the plants differ within a group and the open loop's feeding does not depend on the weighing
    box = a[(a.distribution == "box") & (a.controller == "open loop")]
    assert box.final_biomass_g.nunique() == 2


def test_check_rows_is_exact_and_catches_a_change():
    from fishlib.controllers import MPC1

    df, info = small(n=1)
    mpc, _ = farmer.run_farmer(n=1, days=20, progress=False, controllers={"MPC1": MPC1()})
    ok = farmer.check_rows(mpc, [0, 3], info)      # solve times differ run to run: not compared
    assert ok.ok.all() and (mpc.solve_time_s > 0).all()
    ctrls = farmer.farmer_controllers()
    assert set(df.controller) <= set(ctrls)
    rows = list(df.index[df.controller.isin(["bang-bang", "open loop"])][:3])
    ok = farmer.check_rows(df, rows, info)
    assert ok.ok.all() and (ok.max_rel_diff == 0).all()
    bad = df.copy()
    bad.loc[rows[0], "profit"] += 1e-3
    assert not farmer.check_rows(bad, rows[:1], info).ok.iloc[0]


def test_noisy_weighing_changes_what_feedback_sees_only():
    df, _ = small()
    nom = df[(df.distribution == "nominal") & (df.controller == "open loop")]
    assert nom.final_biomass_g.nunique() == 1        # open loop: same fish whatever the weighing
    bb = df[(df.distribution == "nominal") & (df.controller == "bang-bang")]
    assert bb.rmse_pct.nunique() > 1


def test_rank_table_and_paired():
    df, _ = small()
    means, ranks = farmer.rank_table(df, "profit")
    assert list(means.columns) == list(farmer.GROUP_LABELS.values())
    for g in means.columns:   # rank 1 is the largest mean profit
        assert means[g].idxmax() == ranks[g].idxmin()
    d = farmer.paired(df, baseline="bang-bang", metrics=("profit",), n_boot=200)
    assert set(d.group) == {"noisy weighing", "model error (box)", "structural error (DEB)", "nominal plant"}
    row = d[(d.group == "model error (box)") & (d.controller == "PID")].iloc[0]
    sub = df[(df.distribution == "box")].pivot(index="plant", columns="controller", values="profit")
    assert row.mean_diff == pytest.approx((sub["PID"] - sub["bang-bang"]).mean(), rel=1e-12)


def test_feed_per_gain_at_a_known_point():
    from fishlib import Params, model
    from fishlib.physiology import Feed, satiation_intake

    p = Params.calibrated()
    want = satiation_intake(50.0, 29.7, p, Feed.of(p), 8.0, 0.0) / model.individual_rate(50.0, 1.0, 29.7, 8.0, 0.0, p)
    assert float(farmer.feed_per_gain(50.0)) == pytest.approx(float(want), rel=1e-14)
    assert float(farmer.feed_per_gain(5000.0)) == np.inf      # past the size at which it still grows


@pytest.mark.parametrize("call,match", [
    (lambda: farmer.cells(0), "n"),
    (lambda: farmer.cell_seed("pond", 0, "exact"), "distribution"),
    (lambda: farmer.cell_seed("box", 0, "windy"), "setting"),
    (lambda: farmer.farmer_controllers(agent="Q"), "agent"),
    (lambda: farmer.ranking(pd.DataFrame({"a": [1]})), "lacks"),
    (lambda: farmer.farmer_scenario(days=0), "days"),
])
def test_bad_input(call, match):
    with pytest.raises(ValueError, match=match):
        call()


def test_workers_give_the_same_table():
    from fishlib.controllers import MPC1

    c = {"bang-bang": BangBang(), "MPC1": MPC1()}
    a, _ = farmer.run_farmer(n=2, days=15, progress=False, controllers=c)
    b, _ = farmer.run_farmer(n=2, days=15, progress=False, controllers=c, workers=2)
    pd.testing.assert_frame_equal(a.drop(columns="solve_time_s"), b.drop(columns="solve_time_s"))
