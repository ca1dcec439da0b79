"""fishlib.plots: every figure draws its input data, on the panels and with the labels it says."""
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
import pytest

import fishlib as fl
from fishlib import data, model, plots, studies, style
from fishlib.controllers import PID, BangBang


@pytest.fixture(autouse=True)
def _book_style():
    with style.context():
        yield
    plt.close("all")


@pytest.fixture(scope="module")
def seasons():
    return {"Bang-bang": fl.simulate(fl.case(3), BangBang()), "PID": fl.simulate(fl.case(3), PID())}


def _line(ax, label):
    (line,) = [ln for ln in ax.get_lines() if ln.get_label() == label]
    return line


def test_panel_primitives_label_and_draw_the_column():
    fig, ax = plt.subplots()
    t = pd.DataFrame({"day": [1, 2, 3], "f": [1.0, 0.1, 0.5], "reference_g": [6.0, 6.5, 7.0]})
    line = plots.trajectory_line(ax, "f", t)
    assert line.get_drawstyle() == "steps-post" and line.get_ydata().tolist() == [1.0, 0.1, 0.5]
    assert plots.trajectory_line(ax, "weight_g").get_drawstyle() == "default"  # empty, to be filled
    ref = plots.reference_line(ax, t)
    assert ref.get_ydata().tolist() == [6.0, 6.5, 7.0] and ref.get_label() == plots.REFERENCE_LABEL
    plots.label_panel(ax, "f")
    assert (ax.get_xlabel(), ax.get_ylabel()) == (plots.DAY, plots.LABELS["f"])
    assert ax.get_ylim() == pytest.approx(plots.F_LIMITS)
    for bad in (lambda: plots.label_panel(ax, "speed"), lambda: plots.trajectory_line(ax, "speed", t)):
        with pytest.raises(ValueError, match="column"):
            bad()


def test_tracking_and_feeding_draws_each_season(seasons):
    fig = plots.tracking_and_feeding(seasons)
    left, right = fig.axes
    t = seasons["PID"].trajectory
    np.testing.assert_array_equal(_line(left, "PID").get_ydata(), t.weight_g)
    np.testing.assert_array_equal(_line(right, "PID").get_ydata(), t.f)
    np.testing.assert_array_equal(_line(left, plots.REFERENCE_LABEL).get_ydata(), t.reference_g)
    # the ration is drawn in its season's colour and dashes
    assert _line(right, "PID").get_color() == _line(left, "PID").get_color()
    assert [left.get_ylabel(), right.get_ylabel()] == [plots.LABELS["weight_g"], plots.LABELS["f"]]


def test_closed_loop_grid_water_panels(seasons):
    sc = fl.case(3)
    fig = plots.closed_loop_grid(seasons["Bang-bang"], water=True, uncontrolled=sc)
    shown = [a for a in fig.axes if a.get_visible()]
    assert [a.get_ylabel() for a in shown] == [plots.LABELS[c] for c in ("weight_g", "f", "T", "DO", "UIA")]
    np.testing.assert_array_equal(shown[4].get_lines()[0].get_ydata(), seasons["Bang-bang"].trajectory.UIA)
    np.testing.assert_array_equal(_line(shown[2], "uncontrolled").get_ydata(), sc.T)


def test_growth_factors_are_the_model_functions():
    p, q = fl.Params(), fl.Params.for_cases()
    fig = plots.growth_factors({"paper": p, "Cases": q}, n=50)
    assert len(fig.axes) == 4
    tau = fig.axes[0].get_lines()
    x = tau[1].get_xdata()
    np.testing.assert_allclose(tau[1].get_ydata(), model.tau(x, q))
    uia, k1 = fig.axes[3].get_lines()[0].get_data()
    np.testing.assert_allclose(k1, model.mortality(uia, p))


def test_factor_limits_marks_the_limits():
    p = fl.Params()
    fig = plots.factor_limits(p, n=30)
    marks = [ln.get_xdata()[0] for ln in fig.axes[0].get_lines()[1:]]
    assert marks == [p.T_min, p.T_opt, p.T_max]
    do, s = fig.axes[1].get_lines()[0].get_data()
    np.testing.assert_allclose(s, model.sigma(do, p))


def test_case_water_draws_each_case_uia():
    cases = {k: fl.case(k) for k in (1, 2, 3)}
    fig = plots.case_water(cases, fl.Params.for_cases())
    uia = [ln for ln in fig.axes[2].get_lines() if ln.get_label().startswith("Case")]
    for ln, sc in zip(uia, cases.values()):
        np.testing.assert_array_equal(ln.get_ydata(), sc.UIA)
    assert fig.axes[2].get_yscale() == "log"


def test_reference_growth_and_population_check():
    ref = data.load_reference()
    measured = pd.DataFrame({"day": [0, 2], "mean_weight_g": [6.0, 8.0], "std_weight_g": [1.0, 2.0]})
    fig = plots.reference_growth(ref, measured)
    np.testing.assert_array_equal(_line(fig.axes[0], "Reference (linear interpolation)").get_ydata(), ref.weight_g)
    runs = studies.validation_runs()
    fig = plots.population_check(runs)
    assert len(fig.axes) == 3
    pop = runs[(runs.model == "population")]
    n = pop.population.iloc[0]
    np.testing.assert_array_equal(_line(fig.axes[0], f"{n} fish").get_ydata(), pop[pop.population == n].total_g)


def test_one_at_a_time_draws_inputs_and_total_weight():
    runs = studies.sensitivity_runs()
    fig = plots.one_at_a_time(runs)
    assert len(fig.axes) == 8
    u, w, alive = runs["Time-varying UIA"]
    np.testing.assert_array_equal(fig.axes[6].get_lines()[0].get_ydata(), u["UIA"])
    np.testing.assert_allclose(_line(fig.axes[7], "this season").get_ydata(), w * alive)


def test_calibration_figures_draw_their_arrays():
    days, mean, sd = np.array([0, 10, 20]), np.array([6.0, 9.0, 14.0]), np.array([0.5, 1.0, 1.0])
    fig = plots.calibration_fit(days, mean, sd, np.linspace(6, 14, 21), np.linspace(6, 12, 21), [0.5, -1.0])
    assert [p.get_height() for p in fig.axes[1].patches] == [0.5, -1.0]
    np.testing.assert_array_equal(_line(fig.axes[0], "calibrated model").get_ydata(), np.linspace(6, 14, 21))
    prof = {"h": pd.DataFrame({"value": [0.5, 1.0, 1.5], "delta": [3.0, 0.0, 5.0]}),
            "k_min": pd.DataFrame({"value": [1.0, 2.0, 3.0], "delta": [1.0, 0.0, 1.0]})}
    fig = plots.profile_likelihoods(prof, [1.0, 2.0], np.diag([0.25, 1.0]), 3.84, [[1.0, 2.0], [np.nan, 1.0]])
    # the Gauss-Newton parabola ((value - theta) / se)^2 with se = 0.5 for h
    np.testing.assert_allclose(_line(fig.axes[0], "Gauss–Newton").get_ydata(), [1.0, 0.0, 1.0])
    assert fig.axes[2].get_lines()[0].get_xdata().tolist() == [1.0]  # the NaN refit is dropped
    ho = {"days": days, "prediction": np.array([6.1, 9.2, 13.0]), "last_fit_day": 10}
    fig = plots.holdout_prediction(days, mean, sd, ho)
    assert _line(fig.axes[0], "fit (weeks 0–32)").get_ydata().tolist() == [6.1, 9.2]


def test_mpc1_and_qlearning_figures():
    sweep = pd.DataFrame({"lam": [1e-4, 1e-3], "food_g": [3400.0, 3000.0], "rmse_pct": [15.0, 18.0]})
    cell = {"food_g": 3480.0, "rmse_pct": 16.0}
    fig = plots.lambda_sweep(sweep, cell, {"food_g": 3000.0, "rmse_pct": 20.0}, cell, 5e-4)
    assert _line(fig.axes[0], "MPC¹ (ours), λ sweep").get_ydata().tolist() == [3400.0, 3000.0]
    assert _line(fig.axes[1], "MPC¹ (paper), λ = 0.002").get_ydata().tolist() == [20.0]
    fig = plots.error_grids({"uniform": [-1, 0, 1], "variable": [-1, -0.1, 0, 0.1, 1]})
    assert [len(c.get_segments()) for c in fig.axes[0].collections] == [3, 5]
    h = pd.DataFrame({"episodes": [1, 2], "greedy_return": [-2.0, -1.0], "greedy_rmse_pct": [9.0, 8.0],
                      "policy_error": [4, 0]})
    fig = plots.training_curves({"Case 1": h, "Case 2": h.assign(policy_error=[5, 1])})
    assert _line(fig.axes[2], "Case 2").get_ydata().tolist() == [5, 1]
    assert [t.get_text() for t in fig.axes[3].get_legend().get_texts()] == ["Case 1", "Case 2"]
    fig = plots.greedy_policies({"a": ([-0.5, 0.0, 0.3], [1.0, 0.1]), "b": ([-0.5, 0.3], [0.5])})
    assert len(fig.axes) == 2 and fig.axes[1].get_title() == "b"
    np.testing.assert_array_equal(fig.axes[0].patches[0].get_data()[0], [1.0, 0.1])


def test_estimate_history():
    fig = plots.estimate_history([1, 2], [1.0, 0.85], 0.8)
    assert _line(fig.axes[0], "estimated growth factor").get_ydata().tolist() == [1.0, 0.85]
    assert list(_line(fig.axes[0], "the plant's").get_ydata()) == [0.8, 0.8]


def test_book_figures_fit_the_column_and_text_size(seasons):
    # the style's promise: no figure wider than the column, text at least 9 px where the book shows it
    figs = [plots.tracking_and_feeding(seasons), plots.growth_factors({"p": fl.Params()}, n=10),
            plots.case_water({1: fl.case(1)}, fl.Params()), plots.estimate_history([1], [1.0], 1.0)]
    for fig in figs:
        assert fig.get_figwidth() <= style.WIDTH_IN
        assert style.smallest_text_px(fig) >= 9
