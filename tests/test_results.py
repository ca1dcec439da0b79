import numpy as np
import pandas as pd
import pytest

import fishlib as fl
from fishlib import results
from fishlib.controllers import PID, BangBang


@pytest.fixture(scope="module")
def classic():
    return results.run_table({"Bang-bang": BangBang, "PID": PID}, progress=False)


def test_feeding_only_controllers_deaths_and_weights(classic):
    table, res = classic
    for (case, label, n), r in res.items():
        assert (r.trajectory["weight_g"] >= 0).all()
        # deaths depend on the UIA profile only (the floor rule: the spike's 1 and 4, nothing else)
        expected = {("Case 3", 10): 1, ("Case 3", 25): 4}.get((case, n), 0)
        assert r.summary["deaths"] == expected, (case, label, n)


def test_tables_identical_twice(classic):
    again, _ = results.run_table({"Bang-bang": BangBang, "PID": PID}, progress=False)
    pd.testing.assert_frame_equal(classic[0], again)


def test_beside_paper_values_and_flags(classic):
    out = results.beside_paper(classic[0], table=2)
    row = out[(out.case == "Case 1") & (out.controller == "Bang-bang")].iloc[0]
    ours = classic[0].query("case == 'Case 1' and controller == 'Bang-bang'").iloc[0]
    # numbers stay numbers
    assert row["food_g (paper)"] == 3479.7 and row["food_g"] == ours.food_g
    dev = (ours.food_g - 3479.7) / 3479.7
    assert row["food_g dev"] == pytest.approx(dev, rel=1e-12)
    assert row["deaths (paper)"] == 0
    numeric = results.deviations(classic[0], table=2)
    big = numeric[(numeric.metric == "rmse_pct") & (numeric.rel_dev.abs() > 0.10)]
    marks = results.flagged(out)
    assert marks["rmse_pct dev"].sum() == len(big) > 0 and not marks.drop(columns=["rmse_pct dev", "food_g dev"]).any().any()
    # the text and the Styler format them the same way, and mark the same cells
    text = results.as_text(out).splitlines()
    i = out.index.get_loc(row.name)
    assert f"{100 * dev:+.1f} %" + (" *" if abs(dev) > 0.10 else "") in text[1 + i]
    assert "0/10" in text[1 + i] and "3479.70 " in text[1 + i] and f"{ours.food_g:.1f}" in text[1 + i]
    assert sum(line.count(" *") for line in text[1:]) == marks.to_numpy().sum()
    # the narrow Styler shades exactly the flagged deviations and prints them as the text does
    st = results.narrow(out)
    html = st.to_html()
    import re

    css = re.search(r"\{\s*background-color: #ffd6d6;\s*\}", html)
    rule = html[:css.start()].rsplit("}", 1)[-1]
    styled_ids = set(re.findall(r"#T_\w+_(row\d+_col\d+)", rule))
    cols = list(st.data.columns)
    starred = {f"row{r}_col{cols.index((results.SHORT[c.split()[0]], 'dev'))}"
               for r, c in zip(*np.nonzero(marks.to_numpy())) for c in [out.columns[c]]}
    assert styled_ids == starred
    cells = dict(re.findall(r'id="T_\w+_(row\d+_col\d+)"[^>]*>([^<]*)<', html))
    assert all(cells[k].endswith(" *") for k in starred)
    assert sum(v.endswith(" *") for v in cells.values()) == len(starred)
    assert st.data[("food [g]", "ours")].dtype == float  # numbers until displayed


def test_paper_table_is_data_not_results():
    t2 = results.paper_table(2)
    assert len(t2) == 16 and set(t2.controller) == {"Bang-bang", "PID", "MPC1", "Q-learning"}
    assert results.paper_table(3)["food_g"].tolist() == [2487.9, 3311.4]
    with pytest.raises(ValueError, match="table"):
        results.paper_table(4)


def test_sensitivity_table_against_open_loop():
    from fishlib import params as fl_params
    from fishlib import studies

    t = studies.sensitivity_table()
    # the floor rule spares the last fish (the paper's one survivor; it does not starve: 2.5 g)
    assert t.loc[t.case == "Time-varying UIA", "deaths"].item() == 9
    assert t.loc[t.case == "Time-varying UIA", "weight_g"].item() > 1.0
    acc = studies.sensitivity_table(params=fl_params.Params(deaths_rule="accumulate"))
    assert acc.loc[acc.case == "Time-varying UIA", "deaths"].item() == 10
    assert (t.loc[t.case != "Time-varying UIA", "deaths"] == 0).all()
    # f and DO swings move the anabolism by the same factor, so they give the same season
    f = t.loc[t.case == "Time-varying f", "weight_g"].item()
    do = t.loc[t.case == "Time-varying DO", "weight_g"].item()
    assert f == pytest.approx(do, rel=1e-12)
    assert t.loc[t.case == "Maximum case", "weight_g"].item() > f


def test_controller_sweep_matches_direct_simulation():
    from fishlib.studies import controller_sweep

    sc = fl.case(1)
    table, res = controller_sweep(sc, {"f=0.5": lambda: fl.controllers.Constant(0.5), "bb": BangBang},
                                  progress=False)
    direct = fl.simulate(sc, BangBang()).summary
    row = table.set_index("variant").loc["bb"]
    assert row.food_g == direct["food_g"] and row.rmse_pct == direct["rmse_pct"]
    assert row.T_mean == pytest.approx(sc.T.mean()) and row.UIA_max == pytest.approx(sc.UIA.max())
    assert set(res) == {"f=0.5", "bb"}


def test_rows_have_one_builder_and_a_typed_key(classic):
    table, res = classic
    assert all(isinstance(k, results.RunKey) for k in res)
    key = results.RunKey("Case 3", "PID", 10)
    assert key == ("Case 3", "PID", 10) and res[("Case 3", "PID", 10)] is res[key]
    r = res[key]
    s = r.summary
    assert r.row(case="x") == {"case": "x", "deaths": s["deaths"], "n_fish": 10, "rmse_pct": s["rmse_pct"],
                               "food_g": s["food_g"]}
    assert r.row(("fcr",), a=1) == {"a": 1, "fcr": s["fcr"]}
    assert list(table.columns) == ["case", "controller", "deaths", "n_fish", "rmse_pct", "food_g"]
    got = table.set_index(["case", "controller", "n_fish"]).loc[key]
    assert got.rmse_pct == s["rmse_pct"] and got.food_g == s["food_g"] and got.deaths == s["deaths"]


def _bangbang_rows():
    paper = results.paper_table(2)
    rows = paper[paper.controller == "Bang-bang"].copy()
    rows["rmse_pct"] = rows["rmse_pct"] * np.array([1.0, 1.2, 1.05, 0.5])  # 0 %, +20 %, +5 %, -50 %
    return rows[["case", "controller", "n_fish", "deaths", "rmse_pct", "food_g"]].reset_index(drop=True)


def test_narrow_without_deviations_shades_ours():
    ours = _bangbang_rows()
    st = results.narrow(results.beside_paper(ours, table=2), digits={"rmse_pct": 1, "food_g": 0},
                        sources=("ours", "paper"))
    df = st.data
    assert list(df.columns) == [("", "case"), ("", "controller"), ("", "fish"), ("deaths", "ours"),
                                ("deaths", "paper"), ("RMSE [%]", "ours"), ("RMSE [%]", "paper"),
                                ("food [g]", "ours"), ("food [g]", "paper")]
    np.testing.assert_allclose(df[("RMSE [%]", "ours")], ours.rmse_pct)
    np.testing.assert_allclose(df[("food [g]", "paper")], results.paper_table(2).query("controller == 'Bang-bang'").food_g)
    assert list(df[("", "case")]) == ["1", "2", "3", "3"]
    st._compute()  # apply the styling functions (what to_html does first)
    # only the two RMSE cells beyond 10 % (rows 1 and 3) are shaded
    shaded = sorted(k for k, props in st.ctx.items() if ("background-color", "#ffd6d6") in props)
    assert shaded == [(1, 5), (3, 5)]
    html = st.to_html()
    assert ">%.1f<" % ours.rmse_pct[1] in html and ">%.0f<" % ours.food_g[0] in html


def test_narrow_extra_columns_and_table_3():
    ours = pd.DataFrame({"case": ["Case 3", "Case 3"], "controller": ["MPC2", "MPC2"], "n_fish": [10, 25],
                         "deaths": [0, 1], "rmse_pct": [7.0, 21.335], "food_g": [2400.0, 3311.4]})
    st = results.narrow(results.beside_paper(ours, table=3), digits=1, sources=("ours", "paper"),
                        extra={"x": [1.0, 2.0]})
    df = st.data
    assert list(df[("RMSE [%]", "paper")]) == list(results.paper_table(3).rmse_pct)
    assert list(df[("x", "ours")]) == [1.0, 2.0]
    st._compute()
    shaded = sorted(k for k, props in st.ctx.items() if ("background-color", "#ffd6d6") in props)
    # only our 7.0 % RMSE against the paper's 2.723 % deviates by more than 10 %
    assert shaded == [(0, list(df.columns).index(("RMSE [%]", "ours")))]


def test_narrow_three_way_and_table_1():
    paper = results.paper_table(3)
    ours = paper.assign(rmse_pct=paper["rmse_pct"] * 2)
    st = results.narrow(results.three_way(ours, ours.assign(rmse_pct=1.0), table=3), digits=2)
    assert ("RMSE [%]", "calib") in st.data.columns and st.data[("RMSE [%]", "calib")].tolist() == [1.0, 1.0]
    assert "1.00" in st.to_html()
    t1 = results.beside_paper(results.paper_table(1), table=1)
    st1 = results.narrow(t1, digits=1)
    assert st1.data[("", "fish")].tolist() == [10] * len(t1)  # Table 1's deaths are out of 10 fish
    assert st1.data[("weight [g]", "dev")].tolist() == [0.0] * len(t1)


def test_narrow_rejects_unknown_metric():
    with pytest.raises(ValueError, match="metric"):
        results.narrow(pd.DataFrame({"case": ["Case 1"], "speed": [1.0]}))
    with pytest.raises(ValueError, match="sources"):
        results.narrow(results.beside_paper(results.paper_table(3), table=3), sources=("ours", "calib"))


def test_trained_agent_is_cached_by_its_settings_not_their_spelling(tmp_path, monkeypatch):
    from fishlib import rl
    from fishlib.controllers import QLearning
    from fishlib.results import trained_agent

    monkeypatch.setenv("FISHLIB_CACHE_DIR", str(tmp_path))
    c1 = fl.case(1)
    week = c1.first_days(7)
    first = trained_agent(week, episodes=8, progress=False, n_envs=2)

    def no_training(*args, **kwargs):
        raise AssertionError("trained again: the cache missed")

    monkeypatch.setattr(QLearning, "train", no_training)
    monkeypatch.setattr(fl.controllers.qlearning, "train_together", no_training)
    again = trained_agent(week, episodes=8, progress=False, n_envs=2, lam=rl.DEFAULT_LAM)  # the same agent
    assert np.array_equal(again.Q, first.Q)
    with pytest.raises(AssertionError, match="cache missed"):
        trained_agent(week, episodes=8, progress=False, n_envs=2, gamma=0.5)  # another agent


def test_season_is_cached_for_a_controller_class_only(tmp_path, monkeypatch):
    from fishlib import results
    from fishlib.controllers import BangBang

    monkeypatch.setenv("FISHLIB_CACHE_DIR", str(tmp_path))
    week = fl.case(3).first_days(7)
    first = results.season(week, BangBang)
    calls = []
    real = results.simulate

    def counting(*args, **kwargs):
        calls.append(1)
        return real(*args, **kwargs)

    monkeypatch.setattr(results, "simulate", counting)
    again = results.season(week, BangBang)                      # read back: not simulated
    pd.testing.assert_frame_equal(first.trajectory, again.trajectory)
    assert calls == []
    results.season(fl.case(3).first_days(8), BangBang)            # another scenario: simulated
    results.season(week, lambda: BangBang())                      # a factory with unknown options: simulated
    assert calls == [1, 1]
