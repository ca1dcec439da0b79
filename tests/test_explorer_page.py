"""The kernel-free explorer in a real browser: book/_static/explorer.js drawing a small grid.

The page is built the way Sphinx serves it: the markup of ``static_explorer_html`` in the
body, the assets ``explorer.css`` and ``explorer.js`` linked from the head. Each test moves a
control as a reader would (keys, clicks) and checks the figure, the legend, the table and the
note against the grid's numbers. Needs Playwright (requirements.txt) and Debian's chromium
(``make chromium``); Playwright's own browser download is never used.
"""
import re
import shutil
from pathlib import Path

import pytest

from fishlib import explorer as ex
from fishlib import plots

CHROMIUM = Path("/usr/bin/chromium")
pytestmark = pytest.mark.skipif(not CHROMIUM.exists(), reason="needs Debian's chromium at /usr/bin/chromium "
                                                              "(`make chromium` installs it)")
sync_api = pytest.importorskip("playwright.sync_api", reason="needs playwright (pip install -r requirements.txt)")

from test_explorer import small_grid  # noqa: E402  (the same small grid, computed once per session)

ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
        "--disable-component-update", "--disable-sync", "--no-first-run"]
PAGE = """<!DOCTYPE html><html><head><meta charset="utf-8"><title>explorer</title>
<link rel="stylesheet" href="explorer.css"><script src="explorer.js"></script></head>
<body><main style="max-width:820px;margin:0 auto;padding:0 16px">{body}</main></body></html>"""


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    _, grid = small_grid()
    root = tmp_path_factory.mktemp("explorer")
    for name in ex.ASSETS:
        shutil.copy(ex.ASSET_DIR / name, root / name)
    (root / "index.html").write_text(PAGE.format(body=ex.static_explorer_html(grid)), encoding="utf-8")
    return root / "index.html", grid


@pytest.fixture(scope="module")
def browser():
    with sync_api.sync_playwright() as p:
        b = p.chromium.launch(executable_path=str(CHROMIUM), args=ARGS)
        yield b
        b.close()


def open_page(browser, site, width=1400):
    path, grid = site
    page = browser.new_page(viewport={"width": width, "height": 900})
    errors = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
    page.goto(path.as_uri())
    page.wait_for_selector(".fishlib-explorer[data-ready='1']", timeout=10_000)
    return page, grid, errors


def row(page, k):
    return [c.strip() for c in page.locator("tr.fx-row").nth(k).locator("td").all_inner_texts()]


def expected_row(grid, c, level, spike, fish):
    s = ex.grid_run(grid, c, level, spike, fish)["s"]
    return [c, f"{s['deaths']}/{s['n_fish']}", f"{s['rmse_pct']:.2f}", f"{s['food_g']:.1f}",
            f"{s['final_weight_g']:.1f}", str(s["failed_solves"])]


def points(page, sel):
    raw = page.locator(sel).get_attribute("points")
    return [tuple(map(float, p.split(","))) for p in raw.split()]


def legend(page):
    return page.locator("svg.fx-svg-w g.fx-legend text").all_text_contents()


def move(page, name, key, times=1):
    slider = page.locator(f"input[name={name}]")
    slider.focus()
    for _ in range(times):
        slider.press(key)


def test_default_setting_is_drawn_to_scale(browser, site):
    page, grid, errors = open_page(browser, site)
    d = ex.default_indices(grid)
    assert page.locator(".fx-nojs").is_hidden()
    assert page.locator(".fx-v-height").inner_text() == f"{grid['spike_heights'][0]:.3f} mg/L (k1 = 18 %/day)"
    assert page.locator(".fx-v-day").inner_text() == "day 75" and page.locator(".fx-v-fish").inner_text() == "10"
    for k, c in enumerate(grid["controllers"]):
        assert row(page, k) == expected_row(grid, c, d["level"], d["spike"], d["fish"])
    assert legend(page) == [plots.REFERENCE_LABEL, "Bang-bang", "PID"]
    for k, col in (("w", "weight_g"), ("f", "f"), ("a", "alive"), ("u", "UIA")):  # the figures' labels, from the page's data
        text = page.locator(f"svg.fx-svg-{k}").text_content()
        assert plots.LABELS[col] in text and plots.DAY in text
    # the weight line: one point per stored day, and heights in proportion to the weights
    w, ref = points(page, "polyline.fx-w0"), points(page, "polyline.fx-ref")
    assert len(w) == len(ref) == len(grid["days"])
    frame = page.locator("svg.fx-svg-w rect")
    bottom = float(frame.get_attribute("y")) + float(frame.get_attribute("height"))
    run = ex.grid_run(grid, "Bang-bang", d["level"], d["spike"], d["fish"])
    for i in (40, len(w) - 1):
        assert (bottom - w[i][1]) / (bottom - ref[i][1]) == pytest.approx(run["w"][i] / grid["reference"][i], rel=0.02)
    # the spike's dotted line sits on day 75 of each panel; fish alive steps from 10 to 9 there
    assert page.locator("line.fx-spike").count() == 4
    alive = points(page, "polyline.fx-a0")
    assert len({y for _, y in alive}) == 2 and page.locator(".fx-note").is_hidden()
    assert errors == []
    page.close()


def test_sliders_change_figure_table_and_note(browser, site):
    page, grid, errors = open_page(browser, site)
    d = ex.default_indices(grid)
    before = points(page, "polyline.fx-w0")
    move(page, "fish", "ArrowLeft")  # 1 fish: the paper's spike kills none
    assert page.locator(".fx-v-fish").inner_text() == "1"
    assert row(page, 0) == expected_row(grid, "Bang-bang", d["level"], d["spike"], 0) and row(page, 0)[1] == "0/1"
    assert points(page, "polyline.fx-w0") != before
    move(page, "fish", "ArrowRight")
    move(page, "height", "ArrowRight")  # the severe spike (k1 = 80 %/day) on day 75, 10 fish
    severe = ex.spike_index(grid, 1, d["day"])
    for k, c in enumerate(grid["controllers"]):
        assert row(page, k) == expected_row(grid, c, d["level"], severe, d["fish"])
    note = page.locator(".fx-note")
    assert note.is_visible()
    text = note.inner_text()
    assert text.startswith("Few survivors.") and "mean-weight model" in text
    assert text.count("The day-75 spike leaves 2 of 10 fish, and their mean weight jumps overnight: ") == 1
    for c in grid["controllers"]:
        jump = ex.grid_run(grid, c, d["level"], severe, d["fish"])["jump"]
        assert f"{c} {jump['w_before']:.1f} \u2192 {jump['w_after']:.1f} g" in text
    x75 = float(page.locator("svg.fx-svg-w line.fx-spike").get_attribute("x1"))
    move(page, "day", "ArrowLeft")  # the same spike on day 30
    assert page.locator(".fx-v-day").inner_text() == "day 30"
    assert float(page.locator("svg.fx-svg-w line.fx-spike").get_attribute("x1")) < x75
    assert row(page, 0) == expected_row(grid, "Bang-bang", d["level"], ex.spike_index(grid, 1, 0), d["fish"])
    assert "The day-30 spike" in note.inner_text()
    move(page, "height", "Home")  # no spike: the day means nothing, nobody dies, no note
    assert page.locator(".fx-v-height").inner_text() == "no spike"
    assert page.locator("input[name=day]").is_disabled()
    assert page.locator("line.fx-spike").count() == 0 and note.is_hidden()
    assert row(page, 0) == expected_row(grid, "Bang-bang", d["level"], 0, d["fish"]) and row(page, 0)[1] == "0/10"
    move(page, "level", "End")  # UIA mean 0.3 mg/L
    assert page.locator(".fx-v-level").inner_text() == "0.300 mg/L"
    assert row(page, 1) == expected_row(grid, "PID", 1, 0, d["fish"])
    assert errors == []
    page.close()


def test_legend_and_table_follow_the_checkboxes(browser, site):
    page, grid, errors = open_page(browser, site)
    box = page.locator(".fx-boxes input[type=checkbox]").nth(1)
    box.uncheck()
    assert legend(page) == [plots.REFERENCE_LABEL, "Bang-bang"]
    assert page.locator("polyline.fx-w1").count() == 0 and page.locator("polyline.fx-w0").count() == 1
    assert page.locator("tr.fx-row").nth(1).is_hidden() and page.locator("tr.fx-row").nth(0).is_visible()
    page.locator(".fx-boxes input[type=checkbox]").nth(0).uncheck()
    assert legend(page) == [plots.REFERENCE_LABEL] and page.locator("polyline.fx-w").count() == 0
    box.check()
    assert legend(page) == [plots.REFERENCE_LABEL, "PID"]
    assert errors == []
    page.close()


def test_water_panel_draws_the_settings_uia(browser, site):
    page, grid, errors = open_page(browser, site)
    d = ex.default_indices(grid)
    water = grid["water"][d["level"]][d["spike"]]
    pts = points(page, "svg.fx-svg-u polyline.fx-u")
    assert len(pts) == grid["n_days"]
    top = min(pts, key=lambda p: p[1])  # the highest point on screen is the spike's day
    assert pts.index(top) == grid["spike_days"][d["day"]] - 1 == water.index(max(water))
    move(page, "height", "Home")  # no spike: the water's peak falls to the profile's own
    assert max(grid["water"][d["level"]][0]) < max(water)
    assert page.locator("svg.fx-svg-u line.fx-spike").count() == 0
    assert errors == []
    page.close()


def test_link_keeps_the_setting_and_csv_holds_the_seasons_shown(browser, site):
    page, grid, errors = open_page(browser, site)
    d = ex.default_indices(grid)
    move(page, "fish", "ArrowLeft")  # 1 fish
    page.locator(".fx-boxes input[type=checkbox]").nth(1).uncheck()  # PID off
    link = page.locator(".fx-link").get_attribute("href")
    assert link == f"#fx={d['level']}.{d['height'] + 1}.{d['day']}.0.10"
    assert page.evaluate("window.location.hash") == link  # the address follows the reader
    with page.expect_download() as dl:
        page.locator(".fx-csv").click()
    lines = Path(dl.value.path()).read_text().splitlines()
    assert lines[1] == "day,reference_g,UIA_mg_L,Bang-bang weight_g,Bang-bang f,Bang-bang alive"
    assert len(lines) == 2 + grid["n_days"]
    run = ex.grid_run(grid, "Bang-bang", d["level"], d["spike"], 0)
    water = grid["water"][d["level"]][d["spike"]]
    day1, spike_day = lines[2].split(","), lines[1 + grid["spike_days"][d["day"]]].split(",")
    assert day1[0] == "1" and float(day1[1]) == grid["reference"][0] and float(day1[2]) == water[0]
    assert float(day1[3]) == run["w"][0] and float(day1[4]) == run["f"][0] / 100 and day1[5] == "1"
    assert float(spike_day[2]) == max(water) and lines[3].split(",")[1] == ""  # day 2: no weight stored
    page.close()
    # the link opens the same setting in a fresh page
    path, _ = site
    fresh = browser.new_page(viewport={"width": 1400, "height": 900})
    fresh.goto(path.as_uri() + link)
    fresh.wait_for_selector(".fishlib-explorer[data-ready='1']", timeout=10_000)
    assert fresh.locator(".fx-v-fish").inner_text() == "1"
    assert fresh.locator("tr.fx-row").nth(1).is_hidden()
    assert row(fresh, 0) == expected_row(grid, "Bang-bang", d["level"], d["spike"], 0)
    fresh.goto(path.as_uri() + "#fx=9.9.9.9.1")  # out of range: each slider clamps to its end
    fresh.wait_for_timeout(100)
    assert fresh.locator(".fx-v-fish").inner_text() == str(grid["n_fish"][-1])
    fresh.close()
    assert errors == []


@pytest.mark.parametrize("width", [1400, 400])
def test_fits_the_screen_with_readable_text(browser, site, width):
    page, grid, errors = open_page(browser, site, width)
    assert page.evaluate("document.documentElement.scrollWidth") <= width  # no sideways scrolling
    sizes = page.evaluate("""() => Array.from(document.querySelectorAll('.fishlib-explorer svg text'))
        .map(t => t.getBoundingClientRect().height)""")
    assert len(sizes) > 30 and min(sizes) >= 12  # px on screen: the panels are drawn in CSS pixels
    for k in ("w", "f", "a"):
        box = page.locator(f"svg.fx-svg-{k}").bounding_box()
        assert box["x"] >= 0 and box["x"] + box["width"] <= width
        assert re.fullmatch(r".+ over the season", page.locator(f"svg.fx-svg-{k}").get_attribute("aria-label"))
    if width == 400:  # feeding and fish alive stack under each other
        f, a = (page.locator(f"svg.fx-svg-{k}").bounding_box() for k in ("f", "a"))
        assert a["y"] >= f["y"] + f["height"]
    assert errors == []
    page.close()
