"""The kernel-free explorer's markup: sliders, checkboxes, empty SVG panels, a table and the data.

The drawing code is not here: it is the book's static asset ``book/_static/explorer.js``
(with ``explorer.css``), which Sphinx serves with every page (``_config.yml``:
``html_static_path``, ``html_js_files``) and which fills every ``.fishlib-explorer`` it
finds. This function writes only HTML and the grid as JSON; nothing is fetched from
anywhere else. The classes below (``fx-...``) are the contract with the script.
"""
from __future__ import annotations

import html
import json
from pathlib import Path

from .. import plots
from .grid import default_indices

#: The panels' labels, written into the page's data for the script: the same as every figure's.
LABELS = {"day": plots.DAY, "weight_g": plots.LABELS["weight_g"], "f": plots.LABELS["f"],
          "alive": plots.LABELS["alive"], "reference": plots.REFERENCE_LABEL, "UIA": plots.LABELS["UIA"],
          "water": "the setting's water"}

#: The asset files, relative to the repository root (the page test loads them from here).
ASSET_DIR = Path(__file__).resolve().parents[2] / "book" / "_static"
ASSETS = ("explorer.js", "explorer.css")

_KEYS = ("days", "reference", "n_days", "levels", "spike_heights", "spike_k1", "spike_days", "n_fish",
         "controllers", "colors", "sets_water", "note", "runs", "index", "water")
_HEADERS = ("controller", "deaths", "RMSE [%]", "food [g/fish]", "final weight [g]", "failed solves")


def _slider(name: str, label: str, n: int, value: int) -> str:
    return (f"<label class='fx-control'><span>{label}</span> "
            f"<input type='range' name='{name}' min='0' max='{n - 1}' step='1' value='{value}'> "
            f"<b class='fx-v-{name}'></b></label>")


def static_explorer_html(grid: dict) -> str:
    """The kernel-free explorer over ``grid`` (from :func:`precompute_grid`), as HTML.

    The page's ``explorer.js`` draws it; without the script the text says so and the
    chapter's static figure shows the default setting. Deterministic: the same grid gives
    the same HTML, so the stored notebook output changes only when a number does.

    Raises
    ------
    ValueError
        If ``grid`` lacks a key of :func:`precompute_grid` or holds no controller. Other
        keys of ``grid`` are ignored (the page's data holds precompute_grid's keys only).

    Examples
    --------
    >>> from fishlib.explorer import GRID_SPIKE_HEIGHTS, precompute_grid, run_grid
    >>> runs = run_grid(levels=(0.035,), spike_heights=GRID_SPIKE_HEIGHTS[:1], spike_days=(75,),
    ...                 n_fish=(10,), controllers=("Bang-bang",), progress=False)
    >>> page = static_explorer_html(precompute_grid(runs))
    >>> page.startswith('<div class="fishlib-explorer">'), page.count("class='fx-row'")  # one table row
    (True, 1)
    >>> static_explorer_html({})
    Traceback (most recent call last):
    ...
    ValueError: grid is missing 'days'; build it with precompute_grid()
    """
    for key in _KEYS:
        if key not in grid:
            raise ValueError(f"grid is missing {key!r}; build it with precompute_grid()")
    if not grid["controllers"]:
        raise ValueError("grid must hold at least one controller")
    payload = json.dumps({**{k: grid[k] for k in _KEYS}, "labels": LABELS},
                         separators=(",", ":")).replace("</", "<\\/")
    d = default_indices(grid)
    esc = html.escape
    boxes = "".join(f"<label class='fx-box' style='color:{col}'><input type='checkbox' value='{k}' checked> "
                    f"{esc(c)}</label>" for k, (c, col) in enumerate(zip(grid["controllers"], grid["colors"])))
    water = "".join(f"<p class='fx-hint'>{esc(c)} sets the water itself: the spike never reaches its fish, and "
                    f"the UIA mean only sets where its water starts on day 1.</p>" for c in grid["sets_water"])
    th = "".join(f"<th>{h}</th>" for h in _HEADERS)
    rows = "".join(f"<tr class='fx-row' data-k='{k}'><td style='color:{col}'>{esc(c)}</td>"
                   + "<td></td>" * (len(_HEADERS) - 1) + "</tr>"
                   for k, (c, col) in enumerate(zip(grid["controllers"], grid["colors"])))
    panels = (("w", "Mean weight of the fish alive against the measured reference over the season"),
              ("f", "Relative feeding over the season"), ("a", "Fish alive over the season"),
              ("u", "Unionized ammonia over the season: the setting's water, and the water MPC2 sets"))
    svgs = "".join(f"<svg class='fx-svg fx-svg-{k}' role='img' aria-label='{label}'></svg>" for k, label in panels)
    return f"""<div class="fishlib-explorer">
<p class="fx-nojs"><i>This explorer is drawn by the book's script (explorer.js), which has not run here: the
static figure further down shows its default setting, and in JupyterLab the last cell builds the live explorer.</i></p>
<div class="fx-controls">{_slider("level", "UIA mean", len(grid["levels"]), d["level"])}{_slider("height", "Spike UIA", len(grid["spike_heights"]) + 1, d["height"] + 1)}{_slider("day", "Spike day", len(grid["spike_days"]), d["day"])}{_slider("fish", "Fish", len(grid["n_fish"]), d["fish"])}</div>
<div class="fx-boxes">Controllers: {boxes}</div>
{water}<div class="fx-note" role="status" hidden></div>
<div class="fx-panels">{svgs}</div>
<div class="fx-table"><table><thead><tr>{th}</tr></thead><tbody>{rows}</tbody></table></div>
<script type="application/json" class="fx-data">{payload}</script>
</div>
"""
