"""The explorer: one closed-loop season for the reader's choice of water, stock and controller.

One computation, :func:`explore` (``core``), behind every front end:

* ``core`` -- the controllers (Table 2's ``results.default_controllers`` plus Q-learning,
  trained once, and MPC2), the slider ranges, :func:`scenario_for` and :func:`explore`.
* ``figure`` -- :class:`ExplorerFigure`, a matplotlib figure built once and updated in place.
* ``live`` -- :func:`live_explorer`, ipywidgets sliders over :func:`explore` (needs a kernel,
  ``make lab``); imported only when asked for, so the rest needs no ipywidgets.
* ``grid`` -- :func:`run_grid` runs a grid of seasons through :func:`explore` at build time,
  :func:`precompute_grid` makes it compact JSON for the page.
* ``static`` -- :func:`static_explorer_html`, the markup of the kernel-free page; the book's
  asset ``book/_static/explorer.js`` draws it in the browser.
"""
from .core import (
    CONTROLLERS,
    DEFAULTS,
    FEW_SURVIVORS,
    N_FISH_RANGE,
    QLEARNING_TRAINING,
    SPIKE_DAY_RANGE,
    SPIKE_HEIGHT_RANGE,
    SURVIVOR_NOTE,
    UIA_LEVEL_RANGE,
    explore,
    make_controller,
    scenario_for,
    sets_water,
    setting_title,
    survivor_jump,
    survivor_text,
    trained_qlearning,
)
from .figure import ExplorerFigure
from .grid import (
    COLORS,
    GRID_CONTROLLERS,
    GRID_EVERY,
    GRID_FISH,
    GRID_LEVELS,
    GRID_SPIKE_DAYS,
    GRID_SPIKE_HEIGHTS,
    GridRuns,
    default_indices,
    grid_run,
    grid_summary,
    precompute_grid,
    run_grid,
    spike_axis,
    spike_index,
)
from .static import ASSET_DIR, ASSETS, static_explorer_html

__all__ = ["CONTROLLERS", "DEFAULTS", "FEW_SURVIVORS", "N_FISH_RANGE", "QLEARNING_TRAINING", "SPIKE_DAY_RANGE",
           "SPIKE_HEIGHT_RANGE", "SURVIVOR_NOTE", "UIA_LEVEL_RANGE", "explore", "make_controller", "scenario_for",
           "sets_water", "setting_title", "survivor_jump", "survivor_text", "trained_qlearning", "ExplorerFigure",
           "COLORS", "GRID_CONTROLLERS", "GRID_EVERY", "GRID_FISH", "GRID_LEVELS", "GRID_SPIKE_DAYS",
           "GRID_SPIKE_HEIGHTS", "GridRuns", "default_indices", "grid_run", "grid_summary", "precompute_grid",
           "run_grid", "spike_axis", "spike_index", "ASSET_DIR", "ASSETS", "static_explorer_html",
           "live_explorer", "LiveExplorer"]


def __getattr__(name):  # ipywidgets is imported only when the live explorer is asked for
    if name in ("live_explorer", "LiveExplorer"):
        from . import live

        return getattr(live, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
