"""The closing chapter's helpers in fishlib.results and fishlib.plots (issue 10, sections 4-5)."""
import matplotlib
import numpy as np
import pandas as pd
import pytest

from fishlib import case, results, simulate
from fishlib.controllers import BangBang, Controller, Decision
from fishlib.plots import controllers_bars

matplotlib.use("Agg")


class CutOn(Controller):
    """Full ration, then 0.5 from ``day`` on."""

    def __init__(self, day):
        self.day = day

    def make_step(self, obs):
        return Decision(f=1.0 if obs.day < self.day else 0.5)


def test_first_cut_day_exact_and_never():
    r = simulate(case(1), CutOn(40))
    assert results.first_cut_day(r) == 40
    assert results.first_cut_day(r, below=0.5) is None     # 0.5 is not below 0.5
    assert results.first_cut_day(simulate(case(1), CutOn(10_000))) is None


def test_first_cut_day_rejects_bad_threshold():
    r = simulate(case(1), CutOn(40))
    with pytest.raises(ValueError, match="below"):
        results.first_cut_day(r, below=0.0)


def test_first_cut_day_matches_bangbang_switch():
    # bang-bang's first cut is the day its fish first reach the reference (the Case water's rule)
    r = simulate(case(1), BangBang())
    t = r.trajectory
    expect = int(t.loc[t["reference_g"] - t["weight_g"] <= 0, "day"].iloc[0])
    assert results.first_cut_day(r) == expect


def test_conclusions_beside_stays_numeric_and_the_styler_marks():
    v = pd.DataFrame({"conclusion": ["a", "b"], "value": [1.234, -2.0], "holds": [True, False]})
    out = results.conclusions_beside({"paper": v, "calib": v.assign(holds=[False, False])})
    assert list(out.columns) == ["conclusion", "paper", "calib", "paper holds", "calib holds"]
    assert out["paper"].tolist() == [1.234, -2.0] and out["calib holds"].tolist() == [False, False]
    html = results.style_conclusions(out, digits=1).to_html()
    assert html.count("1.2 ✓") == 1 and html.count("1.2 ✗") == 1 and html.count("-2.0 ✗") == 2
    assert "holds" not in html and "nowrap" in html


def test_controllers_bars_heights():
    t = pd.DataFrame({"case": ["Case 3"] * 2, "controller": ["A", "B"], "n_fish": [10, 10],
                      "rmse_pct": [3.0, 5.0], "food_g": [100.0, 200.0]})
    fig = controllers_bars({"x": t, "y": t.assign(rmse_pct=[1.0, 2.0])})
    left = fig.axes[0]
    heights = sorted(p.get_height() for p in left.patches)
    assert np.allclose(heights, [1.0, 2.0, 3.0, 5.0])
    with pytest.raises(ValueError, match="tables"):
        controllers_bars({})
