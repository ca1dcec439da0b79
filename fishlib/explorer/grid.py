"""The kernel-free explorer's data: a grid of seasons run through :func:`explore` at build time.

The grid's spike axis is flat: index 0 is "no spike" (Case 2, where the spike's day plays
no role), then every (height, day) pair, ``1 + h * len(spike_days) + d``. The page's two
spike sliders (height, day) map onto it.

A controller that sets the water itself (MPC2, see :func:`~fishlib.explorer.core.sets_water`)
reads the scenario's water only on day 1, so its season depends on the stock and the
day-1 water alone: :func:`run_grid` runs it once per (fish, day-1 water) and shares that
season between the settings that differ only later in the season (tests check that the
shared season equals a fresh one). Every other season is run on its own.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from ..checks import check_int, check_real
from ..model import mortality, uia_for_mortality
from ..progress import tqdm
from ..scenarios import SPIKE_DAY, SPIKE_K1
from ..simulate import Result
from .core import (
    CONTROLLERS,
    DEFAULTS,
    N_FISH_RANGE,
    SPIKE_DAY_RANGE,
    SPIKE_HEIGHT_RANGE,
    SURVIVOR_NOTE,
    UIA_LEVEL_RANGE,
    explore,
    scenario_for,
    sets_water,
    survivor_jump,
)

#: The book's grid: 2 UIA means x (no spike + 2 heights x 3 days) x 2 stocks = 28 settings, for
#: five controllers: 4 x 28 + 4 (MPC2's, shared across the spikes) = 116 seasons, chosen to keep
#: the chapter's build under a minute (MPC1 costs ~0.4 s a season, MPC2 1-4 s, the others ~0.1 s).
GRID_LEVELS = (0.035, 0.3)
#: The paper's spike (k1 = 18 %/day) and a severe one (k1 = 80 %/day) that leaves few survivors.
GRID_SPIKE_HEIGHTS = (uia_for_mortality(SPIKE_K1), uia_for_mortality(80.0))
GRID_SPIKE_DAYS = (30, SPIKE_DAY, 200)
GRID_FISH = (10, 25)
GRID_CONTROLLERS = ("Bang-bang", "PID", "MPC1", "Q-learning", "MPC2")
#: Weight and reference are stored every ``GRID_EVERY`` days (plus the last day); feeding daily.
GRID_EVERY = 2
#: Line colours of the kernel-free page: matplotlib's tab10 C0..C4, not the book style's
#: Okabe-Ito (its orange is hard to read as the legend's text colour on white).
COLORS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd")


@dataclass(frozen=True)
class GridRuns:
    """The seasons of a grid: ``results[(controller, level, spike, fish)]`` (indices) -> Result.

    ``spikes`` lists the flat spike axis as (day, height) pairs, (None, 0.0) first;
    ``n_simulated`` counts the seasons actually simulated (shared seasons count once).

    Examples
    --------
    >>> runs = run_grid(levels=(0.035,), spike_heights=GRID_SPIKE_HEIGHTS[:1], spike_days=(75,),
    ...                 n_fish=(10,), controllers=("Bang-bang",), progress=False)
    >>> runs.spikes[0], runs.n_simulated  # no spike, then the paper's spike on day 75
    ((None, 0.0), 2)
    >>> {key: r.summary["deaths"] for key, r in runs.results.items()}
    {('Bang-bang', 0, 0, 0): 0, ('Bang-bang', 0, 1, 0): 1}
    """

    levels: tuple
    spike_heights: tuple
    spike_days: tuple
    n_fish: tuple
    controllers: tuple
    results: dict
    n_simulated: int

    @property
    def spikes(self) -> tuple:
        return spike_axis(self.spike_heights, self.spike_days)


def spike_axis(spike_heights, spike_days) -> tuple:
    """The flat spike axis: (None, 0.0) for no spike, then (day, height) for every height and day.

    The two axes are independent: any lengths (each non-empty), one pair per height and day.

    Examples
    --------
    >>> spike_axis((0.5, 1.0), (30, 75))
    ((None, 0.0), (30, 0.5), (75, 0.5), (30, 1.0), (75, 1.0))
    """
    _, spike_heights, spike_days, _, _ = _axes((DEFAULTS["uia_level"],), spike_heights, spike_days,
                                                (DEFAULTS["n_fish"],), ("Bang-bang",))
    return ((None, 0.0),) + tuple((d, h) for h in spike_heights for d in spike_days)


def _values(name: str, seq) -> tuple:
    """``seq`` as a non-empty tuple, if it is a list, tuple or 1-D array (not a string)."""
    if isinstance(seq, np.ndarray) and seq.ndim == 1:
        seq = seq.tolist()
    if not isinstance(seq, (list, tuple)) or len(seq) < 1:
        raise ValueError(f"{name} must be a non-empty sequence of values, got {seq!r:.80}")
    return tuple(seq)


def _axes(levels, spike_heights, spike_days, n_fish, controllers):
    levels, spike_heights, spike_days, n_fish = (_values(name, seq) for name, seq in (
        ("levels", levels), ("spike_heights", spike_heights), ("spike_days", spike_days), ("n_fish", n_fish)))
    levels = tuple(check_real("levels", v, *UIA_LEVEL_RANGE) for v in levels)
    heights = tuple(check_real("spike_heights", v, SPIKE_HEIGHT_RANGE[0], SPIKE_HEIGHT_RANGE[1], lo_open=True)
                    for v in spike_heights)
    days = tuple(check_int("spike_days", v, *SPIKE_DAY_RANGE) for v in spike_days)
    fish = tuple(check_int("n_fish", v, *N_FISH_RANGE) for v in n_fish)
    names = GRID_CONTROLLERS if controllers is None else _values("controllers", controllers)
    missing = [c for c in names if c not in CONTROLLERS]
    if missing or not names:
        raise ValueError(f"controllers must be a non-empty selection of {sorted(CONTROLLERS)}, got {names!r}")
    return levels, heights, days, fish, names


def run_grid(levels=GRID_LEVELS, spike_heights=GRID_SPIKE_HEIGHTS, spike_days=GRID_SPIKE_DAYS, n_fish=GRID_FISH,
             controllers=None, progress: bool = True) -> GridRuns:
    """Every season of the grid, each through :func:`explore`; see the module docstring.

    ``controllers`` is a selection of names in :data:`CONTROLLERS` (default
    :data:`GRID_CONTROLLERS`). Every value is checked before any season runs.

    Examples
    --------
    One UIA mean, the paper's spike on day 75 or none, 10 fish, one controller: two seasons.

    >>> runs = run_grid(levels=(0.035,), spike_heights=GRID_SPIKE_HEIGHTS[:1], spike_days=(75,),
    ...                 n_fish=(10,), controllers=("Bang-bang",), progress=False)
    >>> runs.n_simulated, round(runs.results[("Bang-bang", 0, 1, 0)].summary["rmse_pct"], 2)
    (2, 17.3)
    >>> run_grid(n_fish=(0,))
    Traceback (most recent call last):
    ...
    ValueError: n_fish must be an integer in [1, 100], got 0
    """
    levels, heights, days, fish, names = _axes(levels, spike_heights, spike_days, n_fish, controllers)
    spikes = spike_axis(heights, days)
    jobs, keys = [], {}
    for c in names:
        for i, level in enumerate(levels):
            for s, (day, height) in enumerate(spikes):
                for k, n in enumerate(fish):
                    setting = dict(uia_level=level, spike_day=SPIKE_DAY if day is None else day,
                                   spike_height=height, n_fish=n)
                    key = (c, i, s, k)
                    if sets_water(CONTROLLERS[c]):
                        scen = scenario_for(**setting)   # the day-1 water is all it reads
                        key = (c, n, float(scen.T[0]), float(scen.DO[0]), float(scen.UIA[0]))
                    if key not in keys:
                        keys[key] = len(jobs)
                        jobs.append((c, setting))
                    keys[(c, i, s, k)] = keys[key]
    seasons = [explore(c, **setting) for c, setting in tqdm(jobs, desc="explorer grid", disable=not progress,
                                                            leave=False)]
    results = {(c, i, s, k): seasons[keys[(c, i, s, k)]] for c in names for i in range(len(levels))
               for s in range(len(spikes)) for k in range(len(fish))}
    return GridRuns(levels, heights, days, fish, names, results, len(jobs))


#: The summary keys the page shows, and the digits the floats are stored with in the JSON.
SUMMARY_KEYS = ("deaths", "n_fish", "rmse_pct", "food_g", "final_weight_g", "failed_solves")
_DIGITS = {"rmse_pct": 2, "food_g": 1, "final_weight_g": 1}


def _run_json(r: Result, idx: np.ndarray, own_water: bool = False) -> dict:
    t = r.trajectory
    alive = t["alive"].to_numpy()
    change = np.flatnonzero(np.diff(alive)) + 1
    steps = [[int(t["day"].iloc[0]), int(alive[0])]] + [[int(t["day"].iloc[c]), int(alive[c])] for c in change]
    jump = survivor_jump(r)
    out = {
        "w": [round(float(x), 1) for x in t["weight_g"].to_numpy()[idx]],
        "f": [int(round(100 * float(x))) for x in t["f"]],          # percent, daily
        "alive": steps,                                               # [day, fish] where it changes
        "s": {k: round(v, _DIGITS[k]) if k in _DIGITS else int(v) for k, v in r.row(SUMMARY_KEYS).items()},
        "jump": None if jump is None else {**jump, "w_before": round(jump["w_before"], 1),
                                           "w_after": round(jump["w_after"], 1)},
    }
    if own_water:   # the water this controller set itself, daily (the others see the setting's water)
        out["uia"] = _daily_uia(t["UIA"])
    return out


def _daily_uia(uia) -> list:
    """A season's daily UIA (mg/L) for the page, to 4 decimals (the critical value is 0.06 mg/L)."""
    return [round(float(x), 4) for x in np.asarray(uia, float)]


def precompute_grid(runs: GridRuns | None = None, **grid_options) -> dict:
    """The grid as a JSON-able dict for the static page (``runs`` from :func:`run_grid`, else run now).

    Keys: ``days`` (the days weight and reference are stored on: every GRID_EVERY-th and
    the last), ``reference`` (g), ``n_days``, the axes ``levels``, ``spike_heights``,
    ``spike_k1`` (their mortality, %/day), ``spike_days``, ``n_fish``, ``controllers``,
    ``colors``, ``sets_water`` (controllers that set the water themselves), ``note`` (why
    the mean weight jumps), ``runs`` and ``index``. ``runs[c]`` lists each distinct season
    of controller c once; ``index[c][i][s][k]`` is the position in it of the season at
    level i, flat spike s and fish k. A season holds ``w`` (g at ``days``), ``f`` (daily
    feeding in percent), ``alive`` ([day, fish] wherever the count changes), ``s`` (the
    summary) and ``jump`` (:func:`survivor_jump`, or None); a season of a controller that sets
    the water itself also holds ``uia``, the daily UIA it set (mg/L). ``water[i][s]`` is the
    daily UIA of level i and flat spike s, the water every other controller sees (the
    temperature and oxygen are the Case water's in every setting).

    Examples
    --------
    >>> runs = run_grid(levels=(0.035,), spike_heights=GRID_SPIKE_HEIGHTS[:1], spike_days=(75,),
    ...                 n_fish=(10,), controllers=("Bang-bang",), progress=False)
    >>> grid = precompute_grid(runs)
    >>> grid["n_days"], len(grid["days"]), grid["spike_k1"], grid["index"]  # k1 in %/day
    (336, 169, [18.0], {'Bang-bang': [[[0], [1]]]})
    >>> len(grid["water"][0][1]), round(max(grid["water"][0][1]), 3)  # daily UIA with the day-75 spike
    (336, 0.654)
    """
    if runs is None:
        runs = run_grid(**grid_options)
    elif not isinstance(runs, GridRuns):
        raise ValueError(f"runs must be None or a GridRuns (run_grid's), got {type(runs).__name__}")
    elif grid_options:
        raise ValueError(f"give runs or the grid's options {sorted(grid_options)}, not both")
    t = next(iter(runs.results.values())).trajectory
    n_days = len(t)
    idx = np.unique(np.r_[np.arange(0, n_days, GRID_EVERY), n_days - 1])
    L, S, F = len(runs.levels), len(runs.spikes), len(runs.n_fish)
    seasons, index = {}, {}
    for c in runs.controllers:
        seen: dict[int, int] = {}
        seasons[c] = []
        for i in range(L):
            for s in range(S):
                for k in range(F):
                    r = runs.results[(c, i, s, k)]
                    if id(r) not in seen:
                        seen[id(r)] = len(seasons[c])
                        seasons[c].append(_run_json(r, idx, own_water=sets_water(CONTROLLERS[c])))
        index[c] = [[[seen[id(runs.results[(c, i, s, k)])] for k in range(F)] for s in range(S)] for i in range(L)]
    # the water of each setting (level i, flat spike s), as the feeding controllers see it
    water = [[_daily_uia(scenario_for(uia_level=level, spike_day=SPIKE_DAY if day is None else day,
                                      spike_height=height).UIA) for day, height in runs.spikes]
             for level in runs.levels]
    return {
        "days": [int(d) for d in t["day"].to_numpy()[idx]],
        "reference": [round(float(x), 1) for x in t["reference_g"].to_numpy()[idx]],
        "n_days": int(n_days),
        "levels": [round(float(x), 4) for x in runs.levels],
        "spike_heights": [round(float(x), 3) for x in runs.spike_heights],
        "spike_k1": [round(float(mortality(x)), 1) for x in runs.spike_heights],
        "spike_days": [int(d) for d in runs.spike_days],
        "n_fish": [int(x) for x in runs.n_fish],
        "controllers": list(runs.controllers),
        "colors": [COLORS[k % len(COLORS)] for k in range(len(runs.controllers))],
        "sets_water": [c for c in runs.controllers if sets_water(CONTROLLERS[c])],
        "note": SURVIVOR_NOTE,
        "runs": seasons,
        "index": index,
        "water": water,
    }


def spike_index(grid: dict, height: int | None, day: int = 0) -> int:
    """Flat spike index of height index ``height`` (None: no spike) and day index ``day``.

    ``grid`` needs ``spike_days`` (and ``spike_heights`` to check ``height``); a key it
    lacks is a ValueError naming it. Other keys of ``grid`` are ignored.

    Examples
    --------
    >>> grid = {"spike_days": [30, 75, 200]}
    >>> spike_index(grid, None), spike_index(grid, 0, 1), spike_index(grid, 1, 2)
    (0, 2, 6)
    """
    n_days = len(_grid_axis(grid, "spike_days"))
    if height is None:
        return 0
    top = len(_grid_axis(grid, "spike_heights")) - 1 if "spike_heights" in grid else np.inf
    height = check_int("height", height, 0, top)
    day = check_int("day", day, 0, n_days - 1)
    return 1 + height * n_days + day


def _grid_axis(grid, key: str):
    """``grid[key]``, an axis of a grid (:func:`precompute_grid`'s dict), checked."""
    if not isinstance(grid, dict):
        raise ValueError(f"grid must be a dict (precompute_grid's), got {type(grid).__name__}")
    if key not in grid:
        raise ValueError(f"grid lacks its {key!r} axis; it has the keys {sorted(grid)}")
    return _values(f"grid[{key!r}]", grid[key])


def grid_run(grid: dict, controller: str, level: int, spike: int, fish: int) -> dict:
    """The stored season of ``controller`` at grid indices (level, flat spike, fish).

    ``grid`` is :func:`precompute_grid`'s dict: a key it lacks (``controllers``, the axes,
    ``runs``, ``index``) or an ``index`` that does not match its axes is a ValueError naming
    it. Other keys of ``grid`` are ignored.

    Examples
    --------
    >>> runs = run_grid(levels=(0.035,), spike_heights=GRID_SPIKE_HEIGHTS[:1], spike_days=(75,),
    ...                 n_fish=(10,), controllers=("Bang-bang",), progress=False)
    >>> season = grid_run(precompute_grid(runs), "Bang-bang", 0, 1, 0)
    >>> season["s"]["deaths"], season["alive"]  # [day, fish alive] where the count changes
    (1, [[1, 10], [76, 9]])
    """
    names = _grid_axis(grid, "controllers")
    if not isinstance(controller, str) or controller not in names:
        raise ValueError(f"controller must be one of the grid's {names}, got {controller!r}")
    check_int("level", level, 0, len(_grid_axis(grid, "levels")) - 1)
    check_int("spike", spike, 0, len(_grid_axis(grid, "spike_heights")) * len(_grid_axis(grid, "spike_days")))
    check_int("fish", fish, 0, len(_grid_axis(grid, "n_fish")) - 1)
    for key in ("runs", "index"):
        if not isinstance(grid.get(key), dict) or controller not in grid[key]:
            raise ValueError(f"grid[{key!r}] must be a dict with an entry for {controller!r} (precompute_grid's); "
                             f"the grid has the keys {sorted(grid)}")
    try:
        return grid["runs"][controller][grid["index"][controller][level][spike][fish]]
    except (IndexError, KeyError, TypeError):
        raise ValueError(f"grid['index'][{controller!r}] does not match the grid's axes or grid['runs'] at "
                         f"(level, spike, fish) = ({level}, {spike}, {fish}); build the grid with "
                         f"precompute_grid()") from None


def grid_summary(grid: dict, level: int = 0, spike: int = 1, fish: int | None = None) -> pd.DataFrame:
    """Summaries of one grid setting (indices; ``fish=None``: every fish count) per controller.

    A key ``grid`` lacks is a ValueError naming it (see :func:`grid_run`). Other keys of
    ``grid`` are ignored.

    Examples
    --------
    >>> runs = run_grid(levels=(0.035,), spike_heights=GRID_SPIKE_HEIGHTS[:1], spike_days=(75,),
    ...                 n_fish=(10,), controllers=("Bang-bang",), progress=False)
    >>> grid_summary(precompute_grid(runs), level=0, spike=1)
      controller  n_fish  deaths  rmse_pct  food_g  final_weight_g  failed_solves
    0  Bang-bang      10       1      17.3  3426.6           438.2              0
    """
    names = _grid_axis(grid, "controllers")
    fish_idx = range(len(_grid_axis(grid, "n_fish"))) if fish is None else [fish]
    rows = []
    for k in fish_idx:
        for c in names:
            run = grid_run(grid, c, level, spike, k)
            if not (isinstance(run, dict) and isinstance(run.get("s"), dict)):
                raise ValueError(f"grid['runs'][{c!r}] holds a season without its summary 's'; build the grid "
                                 f"with precompute_grid()")
            rows.append({"controller": c, **run["s"]})
    cols = ["controller", "n_fish", "deaths", "rmse_pct", "food_g", "final_weight_g", "failed_solves"]
    return pd.DataFrame(rows)[cols]  # the chapter's printed column order (SUMMARY_KEYS reordered)


def _nearest(values, target) -> int:
    return int(np.argmin(np.abs(np.asarray(values, float) - target)))


def default_indices(grid: dict) -> dict:
    """Grid indices nearest to :data:`DEFAULTS` (the paper's Case 3, 10 fish).

    ``height`` and ``day`` index the spike sliders' axes; ``spike`` is the flat index.
    ``grid`` needs the axes ``levels``, ``spike_heights``, ``spike_days`` and ``n_fish``; a
    key it lacks is a ValueError naming it. Other keys of ``grid`` are ignored.

    Examples
    --------
    >>> grid = {"levels": [0.035, 0.3], "spike_heights": [0.654, 1.0], "spike_days": [30, 75, 200],
    ...         "n_fish": [10, 25]}
    >>> default_indices(grid)
    {'level': 0, 'height': 0, 'day': 1, 'spike': 2, 'fish': 0}
    """
    axes = {k: _grid_axis(grid, k) for k in ("levels", "spike_heights", "spike_days", "n_fish")}
    _axes(axes["levels"], axes["spike_heights"], axes["spike_days"], axes["n_fish"], ("Bang-bang",))
    h = _nearest(axes["spike_heights"], DEFAULTS["spike_height"])
    d = _nearest(axes["spike_days"], DEFAULTS["spike_day"])
    return dict(level=_nearest(axes["levels"], DEFAULTS["uia_level"]), height=h, day=d,
                spike=spike_index(grid, h, d), fish=_nearest(axes["n_fish"], DEFAULTS["n_fish"]))
