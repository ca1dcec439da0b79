"""The explorer: every front end runs explore(), a well-formed grid, self-contained HTML."""
import functools
import io
import json
import re

import numpy as np
import pandas as pd
import pytest

from fishlib import case, plots, simulate, style
from fishlib import explorer as ex
from fishlib.controllers import MPC2, PID, BangBang
from fishlib.explorer import grid as grid_module
from fishlib.model import uia_for_mortality
from fishlib.results import default_controllers

PAPER, SEVERE = ex.GRID_SPIKE_HEIGHTS  # k1 = 18 and 80 %/day
SMALL = dict(levels=(0.035, 0.3), spike_heights=(PAPER, SEVERE), spike_days=(30, 75), n_fish=(1, 10),
             controllers=("Bang-bang", "PID"), progress=False)


@functools.lru_cache(maxsize=1)
def small_grid():
    """(runs, grid) of SMALL; shared with test_explorer_page.py (same module object under pytest)."""
    runs = ex.run_grid(**SMALL)
    return runs, ex.precompute_grid(runs)


@pytest.fixture(scope="module")
def small():
    return small_grid()


def _same(a, b):
    cols = ["day", "weight_g", "reference_g", "alive", "f", "T", "DO", "UIA", "deaths"]
    pd.testing.assert_frame_equal(a.trajectory[cols], b.trajectory[cols])
    timing = "solve_time_s"  # wall time, the one thing two runs of one season may not share
    assert {k: v for k, v in a.summary.items() if k != timing} == {k: v for k, v in b.summary.items() if k != timing}


def test_explore_is_simulate_of_the_case():
    _same(ex.explore("Bang-bang", uia_level=0.1, spike_day=50, spike_height=0.7, n_fish=7),
          simulate(case(3, n_fish=7, level=0.1, spike_day=50, spike_height=0.7), BangBang()))
    # spike height 0 = no spike = Case 2
    _same(ex.explore("PID", uia_level=0.2, spike_day=50, spike_height=0.0, n_fish=3),
          simulate(case(2, n_fish=3, level=0.2), PID()))
    # the defaults are the paper's Case 3 with 10 fish
    _same(ex.explore(), simulate(case(3, n_fish=10), BangBang()))
    # a caller's own registry
    _same(ex.explore("half", controllers={"half": PID}), simulate(case(3, n_fish=10), PID()))


def test_registry_reuses_table2_controllers():
    table2 = default_controllers()
    assert list(ex.CONTROLLERS)[:len(table2)] == list(table2)
    assert all(ex.CONTROLLERS[name] is make for name, make in table2.items())
    assert list(ex.CONTROLLERS)[len(table2):] == ["Q-learning", "MPC2"]
    assert [c for c, make in ex.CONTROLLERS.items() if ex.sets_water(make)] == ["MPC2"]
    # the agent is trained once per session (not here: training takes seconds)
    assert ex.CONTROLLERS["Q-learning"] is ex.trained_qlearning and ex.trained_qlearning.cache_info().maxsize == 1


@pytest.mark.parametrize("kw, name", [
    (dict(uia_level=0.01), "uia_level"), (dict(uia_level=0.5), "uia_level"), (dict(uia_level=float("nan")), "uia_level"),
    (dict(spike_day=0), "spike_day"), (dict(spike_day=337), "spike_day"), (dict(spike_day=75.0), "spike_day"),
    (dict(spike_height=-0.1), "spike_height"), (dict(spike_height=1.5), "spike_height"),
    (dict(n_fish=0), "n_fish"), (dict(n_fish=101), "n_fish"), (dict(n_fish=2.5), "n_fish"), (dict(n_fish=True), "n_fish"),
    (dict(controller="LQR"), "controller"),
])
def test_bad_settings_raise(kw, name):
    with pytest.raises(ValueError, match=name):
        ex.explore(**kw)


def test_survivor_jump_at_the_severe_spike():
    r = ex.explore("Bang-bang", spike_height=SEVERE, spike_day=75, n_fish=10)
    t = r.trajectory
    jump = ex.survivor_jump(r)
    # floor(10 * 0.80) = 8 die at the end of day 75; the biomass keeps exp(-0.8) ~ 45 % (plus growth)
    assert (jump["day"], jump["before"], jump["after"]) == (75, 10, 2)
    assert jump["w_before"] == t.weight_g[74] and jump["w_after"] == t.weight_g[75]
    assert 2.0 < jump["w_after"] / jump["w_before"] < 2.5
    assert "leaves 2 of 10 fish" in ex.survivor_text(jump, "Bang-bang")
    # the paper's spike leaves 9 of 10: no note; one fish never dies: no note
    assert ex.survivor_jump(ex.explore("Bang-bang", n_fish=10)) is None
    assert ex.survivor_jump(ex.explore("Bang-bang", spike_height=SEVERE, n_fish=1)) is None
    assert abs(SEVERE - uia_for_mortality(80.0)) < 1e-12


def test_grid_keys_shapes_and_values(small):
    runs, grid = small
    assert set(grid) == {"days", "reference", "n_days", "levels", "spike_heights", "spike_k1", "spike_days", "n_fish",
                         "controllers", "colors", "sets_water", "note", "runs", "index", "water"}
    assert grid["controllers"] == ["Bang-bang", "PID"] and grid["n_days"] == 336 and grid["sets_water"] == []
    assert grid["spike_k1"] == [18.0, 80.0] and grid["spike_days"] == [30, 75]
    assert grid["days"][0] == 1 and grid["days"][-1] == 336 and len(grid["days"]) == 169  # every 2nd + last
    assert len(grid["reference"]) == len(grid["days"])
    json.loads(json.dumps(grid))  # JSON-able
    assert runs.spikes == ((None, 0.0), (30, PAPER), (75, PAPER), (30, SEVERE), (75, SEVERE))
    assert runs.n_simulated == 2 * 2 * 5 * 2  # nothing shared between controllers that read the water
    for c in grid["controllers"]:
        assert np.array(grid["index"][c]).shape == (2, 5, 2)
        assert len(grid["runs"][c]) == 20
        for (cc, i, s, k), res in runs.results.items():
            if cc != c:
                continue
            run = ex.grid_run(grid, c, i, s, k)
            assert len(run["w"]) == len(grid["days"]) and len(run["f"]) == 336
            np.testing.assert_allclose(run["w"], res.trajectory.weight_g.to_numpy()[np.array(grid["days"]) - 1],
                                       atol=0.05 + 1e-9)
            assert run["s"]["deaths"] == res.summary["deaths"]
            assert run["alive"][0] == [1, grid["n_fish"][k]]
    bb = functools.partial(ex.grid_run, grid, "Bang-bang", 0)
    # the paper's spike on day 75 kills 1 of 10 fish at the day's end, none of 1, none without a spike
    assert ex.spike_index(grid, 0, 1) == 2 and ex.spike_index(grid, None) == 0
    assert bb(2, 1)["alive"] == [[1, 10], [76, 9]] and bb(2, 1)["jump"] is None
    assert bb(1, 1)["alive"] == [[1, 10], [31, 9]]
    assert bb(2, 0)["alive"] == [[1, 1]]
    assert bb(0, 1)["alive"] == [[1, 10]]
    # the severe spike on day 75 leaves 2 of 10, and the survivors' mean weight jumps
    sev = bb(ex.spike_index(grid, 1, 1), 1)
    assert sev["alive"] == [[1, 10], [76, 2]]
    assert {k: sev["jump"][k] for k in ("day", "before", "after")} == dict(day=75, before=10, after=2)
    assert sev["jump"]["w_after"] > 2 * sev["jump"]["w_before"]
    s = ex.grid_summary(grid, level=0, spike=2, fish=1)
    assert list(ex.grid_summary(grid, 0, 2).n_fish) == [1, 1, 10, 10]
    assert ex.default_indices(grid) == dict(level=0, height=0, day=1, spike=2, fish=1)
    # the water of each setting: the scenario's daily UIA, the spike on its day
    for i, level in enumerate(runs.levels):
        for s_, (day, height) in enumerate(runs.spikes):
            uia = ex.scenario_for(uia_level=level, spike_day=day or 75, spike_height=height).UIA
            np.testing.assert_allclose(grid["water"][i][s_], uia, atol=5e-5 + 1e-12)
    assert max(grid["water"][0][2]) == grid["water"][0][2][74] == round(PAPER, 4)  # day 75, the paper's spike
    assert list(s.controller) == ["Bang-bang", "PID"] and (s.deaths == 1).all()


def test_every_grid_season_comes_from_explore(monkeypatch):
    calls = []

    def spy(*args, **kwargs):
        calls.append((args, kwargs))
        return ex.explore(*args, **kwargs)

    monkeypatch.setattr(grid_module, "explore", spy)
    runs = ex.run_grid(levels=(0.035,), spike_heights=(PAPER,), spike_days=(75,), n_fish=(3,),
                       controllers=("Bang-bang",), progress=False)
    assert len(calls) == runs.n_simulated == 2  # no spike, and the spike on day 75
    _same(runs.results[("Bang-bang", 0, 1, 0)], simulate(case(3, n_fish=3), BangBang()))


def test_mpc2_season_is_shared_across_spikes():
    # MPC2 sets the water: it reads only the day-1 water, so the spike changes nothing
    runs = ex.run_grid(levels=(0.035,), spike_heights=(SEVERE,), spike_days=(75,), n_fish=(25,),
                       controllers=("MPC2",), progress=False)
    assert runs.n_simulated == 1
    shared = runs.results[("MPC2", 0, 1, 0)]
    assert shared is runs.results[("MPC2", 0, 0, 0)]
    # the premise, checked: a fresh season with the spike is the same season
    fresh = simulate(case(3, n_fish=25, spike_day=75, spike_height=SEVERE), MPC2())
    _same(shared, fresh)
    assert fresh.summary["deaths"] == 0 and ex.survivor_jump(fresh) is None
    # the page gets the water MPC2 set (the feeding controllers' seasons carry none: theirs is the setting's)
    season = ex.precompute_grid(runs)["runs"]["MPC2"][0]
    np.testing.assert_allclose(season["uia"], shared.trajectory.UIA.to_numpy(), atol=5e-5 + 1e-12)
    assert max(season["uia"]) < 0.06 < SEVERE  # below the critical value: the spike never reaches its fish


@pytest.mark.parametrize("kw, name", [
    (dict(controllers=("LQR",)), "controllers"), (dict(controllers=()), "controllers"),
    (dict(spike_heights=(0.0,)), "spike_heights"), (dict(spike_days=(400,)), "spike_days"),
    (dict(levels=()), "levels"), (dict(n_fish=(0,)), "n_fish"),
])
def test_grid_rejects_bad_axes(kw, name):
    with pytest.raises(ValueError, match=name):
        ex.run_grid(progress=False, **kw)


def _payload(html):
    m = re.search(r'<script type="application/json" class="fx-data">(.*?)</script>', html, re.S)
    assert m, "no data script"
    return json.loads(m.group(1))


def test_html_is_markup_and_data_only(small):
    _, grid = small
    html = ex.static_explorer_html(grid)
    assert "http" not in html and "src=" not in html and "<link" not in html  # nothing fetched
    assert html.count("<script") == 1  # only the data: the drawing code is the asset explorer.js
    assert "`" not in html  # no backticks: nothing MyST could mistake for a role
    assert html.count("type='range'") == 4 and html.count("type='checkbox'") == 2
    assert "name='height' min='0' max='2' step='1' value='1'" in html  # none, paper's (default), severe
    assert "name='day' min='0' max='1' step='1' value='1'" in html     # day 75
    payload = _payload(html)
    assert {k: v for k, v in payload.items() if k != "labels"} == grid
    # the page's panels carry the figures' labels (fishlib.plots), not a copy of them
    assert payload["labels"] == {"day": plots.DAY, "weight_g": plots.LABELS["weight_g"], "f": plots.LABELS["f"],
                                 "alive": plots.LABELS["alive"], "reference": plots.REFERENCE_LABEL,
                                 "UIA": plots.LABELS["UIA"], "water": "the setting's water"}
    assert html == ex.static_explorer_html(grid)  # deterministic: the same notebook output every build
    with pytest.raises(ValueError, match="runs"):
        ex.static_explorer_html({k: v for k, v in grid.items() if k != "runs"})
    assert all((ex.ASSET_DIR / name).is_file() for name in ex.ASSETS)


def test_figure_updates_in_place():
    fig = ex.ExplorerFigure()
    a = ex.explore("Bang-bang", n_fish=3)
    b = ex.explore("PID", n_fish=3, spike_height=0.0)
    fig.update({"A": a, "B": b}, spike_day=75)
    lines = [ln for slot in fig.slots for ln in slot]
    assert [t.get_text() for t in fig.legend.get_texts()] == [plots.REFERENCE_LABEL, "A", "B"]
    assert [a.get_ylabel() for a in fig.axes] == [plots.LABELS[c] for c in ("weight_g", "f", "alive")]
    np.testing.assert_array_equal(fig.slots[1][2].get_ydata(), b.trajectory.alive)
    fig.update(a)  # one result: the second slot is hidden, no new lines, not in the legend
    assert [ln for slot in fig.slots for ln in slot] == lines
    assert fig.slots[0][0].get_visible() and not fig.slots[1][0].get_visible()
    assert [t.get_text() for t in fig.legend.get_texts()] == [plots.REFERENCE_LABEL, "Bang-bang"]
    np.testing.assert_array_equal(fig.slots[0][0].get_ydata(), a.trajectory.weight_g)
    png = fig.png()
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    from PIL import Image  # the site's text-size check reads these chunks
    assert Image.open(io.BytesIO(png)).text[style.PNG_KEYS["dpi"]] == f"{fig.figure.dpi:g}"


def test_live_explorer_runs_explore(monkeypatch):
    pytest.importorskip("ipywidgets")
    from fishlib.explorer import live

    calls = []

    def spy(*args, **kwargs):
        calls.append(kwargs)
        return ex.explore(*args, **kwargs)

    monkeypatch.setattr(live, "explore", spy)
    ui = ex.live_explorer(controllers={"Bang-bang": BangBang, "PID": PID})
    first = ui.image.value
    assert first[:4] == b"\x89PNG" and "1/10" in ui.summary.value and ui.note.value == ""
    ui.w_fish.value = 25
    assert "/25" in ui.summary.value and ui.image.value != first
    ui.w_height.value = round(SEVERE, 3)  # 20 of 25 die: the note explains the jump
    assert "leaves 5 of 25 fish" in ui.note.value and "mean-weight model" in ui.note.value
    ui.w_height.value = 0.0  # no spike: nobody dies
    assert "0/25" in ui.summary.value and ui.note.value == ""
    ui.w_controller.value = "PID"
    r = simulate(case(2, n_fish=25), PID())
    assert f"{r.summary['rmse_pct']:.2f} %" in ui.summary.value
    assert len(calls) == 5 and calls[-1]["controller"] == "PID" and calls[-1]["spike_height"] == 0.0
