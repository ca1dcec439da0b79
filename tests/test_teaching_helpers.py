"""The helpers the Q-learning and MPC2 chapters teach with: the printed Q-table slice, the
worked TD update, the action values under a bang-bang continuation, the compact tables, the
closed-loop grid figure."""
import matplotlib

matplotlib.use("Agg")

import numpy as np
import pytest

import fishlib as fl
from fishlib import rl
from fishlib.controllers import BangBang, QLearning
from fishlib.controllers.qlearning import bangbang_action_values, q_table_frame, td_example, td_update
from fishlib.plots import closed_loop_grid


@pytest.fixture(scope="module")
def trained():
    sc = fl.case(1)
    ql = QLearning(n_envs=32).train(sc, episodes=256, seed=1, progress=False)
    return sc, ql, fl.simulate(sc, ql)


def test_q_table_frame_rows_are_the_table(trained):
    _, ql, _ = trained
    df = q_table_frame(ql, pop=-1)
    g = ql.grid
    assert len(df) == g.n_error
    np.testing.assert_array_equal(df["e from"].to_numpy(), g.error_bounds[:-1])
    rows = (np.arange(g.n_error) * g.n_pop + g.n_pop - 1) * g.n_time
    np.testing.assert_array_equal(df["Q(f=0.1)"].to_numpy(), ql.Q[rows, 0])
    np.testing.assert_array_equal(df["Q(f=1)"].to_numpy(), ql.Q[rows, 1])
    visited = (ql.Q[rows] != 0).any(axis=1)
    np.testing.assert_array_equal(df["greedy f"].to_numpy()[visited], ql.levels[ql.Q[rows].argmax(axis=1)][visited])
    near = q_table_frame(ql, errors=(-0.05, 0.05))
    assert 0 < len(near) < len(df) and (near["e to"] > -0.05).all() and (near["e from"] < 0.05).all()
    with pytest.raises(ValueError, match="pop"):
        q_table_frame(ql, pop=7)


def test_td_example_agrees_with_the_training_update(trained):
    sc, ql, r = trained
    for day in (1, 90, 200, 335):
        ex = td_example(ql, r, day, alpha=0.3)
        Q = ql.Q.copy()
        td_update(Q, np.array([ex["s"]]), np.array([ex["a"]]), np.array([ex["reward"]]), np.array([ex["s_next"]]),
                  np.array([False]), 0.3, ql.gamma)
        assert Q[ex["s"], ex["a"]] == pytest.approx(ex["q_new"], abs=1e-14)
        # the reward is the environment's: the next morning's error and the day's feed
        t = r.trajectory
        w1, ref1, f = t.weight_g.iloc[day], sc.reference[day], t.f.iloc[day - 1]
        assert ex["reward"] == pytest.approx(-(((w1 - ref1) / ref1) ** 2 + ql.lam * f * f), rel=1e-12)
        assert ex["s"] == ql.state(fl.controllers.Observation(day, day - 1, t.weight_g.iloc[day - 1], 0.0,
                                                              int(t.alive.iloc[day - 1]), 0, 0, 0, sc.reference[day - 1]))
    assert td_example(ql, r, 10)["alpha"] == ql.alpha
    with pytest.raises(ValueError, match="day"):
        td_example(ql, r, 336)


@pytest.mark.parametrize("rule", ["floor", "accumulate"])
def test_bangbang_action_values_match_the_bangbang_season(rule):
    # under "accumulate" one fish of Case 1 dies on day 265: the look-ahead must carry the
    # fractional deaths from the morning it starts on, as the season does
    sc = fl.case(1, params=fl.Params.for_cases(deaths_rule=rule))
    bb = fl.simulate(sc, BangBang())
    assert bb.summary["deaths"] == (1 if rule == "accumulate" else 0)
    t = bb.trajectory
    w_next = np.append(t.weight_g.to_numpy()[1:], bb.summary["final_weight_g"])
    ref_next = np.append(sc.reference[1:], sc.reference[-1])
    r = rl.reward(w_next, ref_next, t.f.to_numpy(), rl.DEFAULT_LAM)
    gamma = 0.9
    for day in (50, 300):
        v = bangbang_action_values(sc, [day], levels=(0.1, 1.0), gamma=gamma)
        f_bb = t.f.iloc[day - 1]  # the level bang-bang takes that day: its value is the season's own return
        own = float(np.sum(r[day - 1:] * gamma ** np.arange(sc.n_days - day + 1)))
        assert v.loc[day, f"Q(f={f_bb:g})"] == pytest.approx(own, rel=1e-9)
    # below the reference (day 50) feeding fully is worth more than the floor
    v = bangbang_action_values(sc, [50], levels=(0.1, 1.0))
    assert v.loc[50, "Q(f=1)"] > v.loc[50, "Q(f=0.1)"]


def test_closed_loop_grid_at_most_three_panels_a_row():
    sc = fl.case(3)
    r = fl.simulate(sc, BangBang())
    fig = closed_loop_grid(r, water=True, uncontrolled=sc)
    visible = [a for a in fig.axes if a.get_visible()]
    assert len(visible) == 5
    cols = {round(a.get_position().x0, 3) for a in visible}
    assert len(cols) <= 3
    assert fig.legends and fig.get_figwidth() <= 7.5
    with pytest.raises(ValueError, match="ncols"):
        closed_loop_grid(r, ncols=5)
