"""The explorer: same seasons as simulate, a well-formed grid, self-contained HTML that runs."""
import json
import re
import shutil
import subprocess
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from fishlib import case, simulate
from fishlib import explorer as ex
from fishlib.controllers import PID, BangBang

SMALL = dict(levels=(0.035, 0.3), spike_heights=(0.0, ex.GRID_SPIKES[1]), n_fish=(1, 10),
             controllers=("Bang-bang", "PID"), progress=False)


@pytest.fixture(scope="module")
def small():
    results = ex.run_grid(**SMALL)
    return results, ex.precompute_grid(results)


def _same(a, b):
    cols = ["day", "weight_g", "reference_g", "alive", "f", "UIA", "deaths"]
    pd.testing.assert_frame_equal(a.trajectory[cols], b.trajectory[cols])
    assert a.summary == b.summary


def test_explore_is_simulate_of_the_case():
    _same(ex.explore("Bang-bang", uia_level=0.1, spike_day=50, spike_height=0.7, n_fish=7),
          simulate(case(3, n_fish=7, level=0.1, spike_day=50, spike_height=0.7), BangBang()))
    # spike height 0 = no spike = Case 2
    _same(ex.explore("PID", uia_level=0.2, spike_day=50, spike_height=0.0, n_fish=3),
          simulate(case(2, n_fish=3, level=0.2), PID()))
    # the defaults are the paper's Case 3 with 10 fish
    _same(ex.explore(), simulate(case(3, n_fish=10), BangBang()))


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


def test_grid_keys_shapes_and_values(small):
    results, grid = small
    assert set(grid) == {"days", "reference", "n_days", "spike_day", "levels", "spike_heights", "n_fish",
                         "controllers", "runs"}
    assert grid["controllers"] == ["Bang-bang", "PID"] and grid["n_days"] == 336
    assert grid["days"][0] == 1 and grid["days"][-1] == 336 and len(grid["days"]) == 169  # every 2nd + last
    assert len(grid["reference"]) == len(grid["days"])
    json.loads(json.dumps(grid))  # JSON-able
    for c in grid["controllers"]:
        runs = grid["runs"][c]
        assert np.array(runs, dtype=object).shape == (2, 2, 2)
        for i in range(2):
            for j in range(2):
                for k in range(2):
                    run, res = runs[i][j][k], results[(c, i, j, k)]
                    assert len(run["w"]) == len(grid["days"]) and len(run["f"]) == 336
                    np.testing.assert_allclose(run["w"], res.trajectory.weight_g.to_numpy()[np.array(grid["days"]) - 1],
                                               atol=0.05 + 1e-9)
                    assert run["s"]["deaths"] == res.summary["deaths"]
                    assert run["alive"][0] == [1, grid["n_fish"][k]]
    # the paper's spike kills 1 of 10 fish at the end of day 75, none of 1; the accumulated
    # fractional deaths of the background ammonia one more on day 137 (day 276 without a spike)
    assert grid["runs"]["Bang-bang"][0][1][1]["alive"] == [[1, 10], [76, 9], [138, 8]]
    assert grid["runs"]["Bang-bang"][0][1][0]["alive"] == [[1, 1]]
    assert grid["runs"]["Bang-bang"][0][0][1]["alive"] == [[1, 10], [277, 9]]
    s = ex.grid_summary(grid, level=0, spike=1, fish=1)
    assert list(ex.grid_summary(grid, 0, 1).n_fish) == [1, 1, 10, 10]
    assert ex.default_indices(grid) == dict(level=0, spike=1, fish=1)
    assert list(s.controller) == ["Bang-bang", "PID"] and (s.deaths == 2).all()


def test_grid_rejects_unknown_controller():
    with pytest.raises(ValueError, match="controllers"):
        ex.run_grid(controllers=("LQR",), progress=False)


def _payload(html):
    m = re.search(r'<script type="application/json" id="(fx\w+)-data">(.*?)</script>', html, re.S)
    assert m, "no data script"
    return m.group(1), json.loads(m.group(2))


def test_html_is_self_contained(small):
    _, grid = small
    html = ex.static_explorer_html(grid)
    assert "http" not in html and "src=" not in html and "<link" not in html  # nothing fetched
    assert "`" not in html  # no backticks: nothing MyST could mistake for a role
    assert html.count("type='range'") == 3 and html.count("type='checkbox'") == 2
    uid, data = _payload(html)
    assert html.count(f'id="{uid}"') == 1 and f'var uid = "{uid}"' in html
    assert {k: data[k] for k in grid} == grid
    assert html == ex.static_explorer_html(grid)  # deterministic: the same notebook output every build
    with pytest.raises(ValueError, match="runs"):
        ex.static_explorer_html({k: v for k, v in grid.items() if k != "runs"})


HARNESS = """<!doctype html><html><head><meta charset="utf-8"><script>
window.__errs = []; window.addEventListener("error", function (e) { window.__errs.push(String(e.message)); });
</script></head><body>%s<pre id="report"></pre><script>
var root = document.querySelector(".fishlib-explorer"), out = [];
function text(sel) { return root.querySelector(sel).textContent; }
out.push("ready=" + root.getAttribute("data-ready"));
out.push("pts=" + root.querySelector("polyline.fx-w0").getAttribute("points").split(" ").length);
out.push("row=" + root.querySelector("tr.fx-row0").textContent);
var s = root.querySelector("input[name=fish]"); s.value = 0; s.dispatchEvent(new Event("input"));
out.push("fish=" + text(".fx-v-fish") + " row=" + root.querySelector("tr.fx-row0").textContent);
var c = root.querySelectorAll("input[type=checkbox]")[1]; c.checked = false; c.dispatchEvent(new Event("change"));
out.push("pid=" + root.querySelector("polyline.fx-w1").getAttribute("display"));
out.push("errors=" + JSON.stringify(window.__errs));
document.getElementById("report").textContent = out.join("|");
</script></body></html>"""


@pytest.mark.skipif(shutil.which("chromium") is None, reason="needs Debian's chromium")
def test_html_runs_in_chromium(small):
    _, grid = small
    with tempfile.TemporaryDirectory() as tmp:
        page = Path(tmp) / "explorer.html"
        page.write_text(HARNESS % ex.static_explorer_html(grid), encoding="utf-8")
        dom = subprocess.run(["chromium", "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run",
                              "--disable-background-networking", "--disable-component-update", "--disable-sync",
                              f"--user-data-dir={tmp}/profile", "--dump-dom", page.as_uri()],
                             capture_output=True, text=True, timeout=60).stdout
    report = re.search(r'<pre id="report">(.*?)</pre>', dom, re.S).group(1).split("|")
    s10 = grid["runs"]["Bang-bang"][0][1][1]["s"]
    s1 = grid["runs"]["Bang-bang"][0][1][0]["s"]
    assert report[0] == "ready=1"
    assert report[1] == f"pts={len(grid['days'])}"
    assert report[2] == f"row=Bang-bang{s10['deaths']}/10{s10['rmse_pct']:.2f}{s10['food_g']:.1f}" \
                        f"{s10['final_weight_g']:.1f}0"
    assert report[3] == f"fish=1 row=Bang-bang0/1{s1['rmse_pct']:.2f}{s1['food_g']:.1f}{s1['final_weight_g']:.1f}0"
    assert report[4] == "pid=none"
    assert report[5] == "errors=[]"


def test_figure_updates_in_place():
    fig = ex.ExplorerFigure()
    a = ex.explore("Bang-bang", n_fish=3)
    b = ex.explore("PID", n_fish=3, spike_height=0.0)
    fig.update({"A": a, "B": b}, spike_day=75)
    lines = [ln for slot in fig.slots for ln in slot]
    fig.update(a)  # one result: the second slot is hidden, no new lines
    assert [ln for slot in fig.slots for ln in slot] == lines
    assert fig.slots[0][0].get_visible() and not fig.slots[1][0].get_visible()
    np.testing.assert_array_equal(fig.slots[0][0].get_ydata(), a.trajectory.weight_g)
    assert fig.png()[:8] == b"\x89PNG\r\n\x1a\n"


def test_live_explorer_updates():
    pytest.importorskip("ipywidgets")
    ui = ex.live_explorer(controllers={"Bang-bang": BangBang, "PID": PID})
    first = ui.image.value
    assert first[:4] == b"\x89PNG" and "2/10" in ui.summary.value  # the spike's one, one of background
    ui.w_fish.value = 25
    assert "/25" in ui.summary.value and ui.image.value != first
    ui.w_height.value = 0.0  # no spike: only the accumulated background deaths (Case 2)
    assert "2/25" in ui.summary.value
    ui.w_controller.value = "PID"
    r = simulate(case(2, n_fish=25), PID())
    assert f"{r.summary['rmse_pct']:.2f} %" in ui.summary.value
