"""The explorer: one closed-loop season for the reader's choice of water, stock and controller.

Three front ends read the same computation, :func:`explore`:

* :func:`live_explorer` -- ipywidgets sliders (needs a running kernel, e.g. ``make lab``). The
  figure is built once (:class:`ExplorerFigure`, a plain matplotlib ``Figure`` outside pyplot);
  each change only moves the lines' data and re-renders the PNG into an ``Image`` widget, so it
  updates live in JupyterLab with the default inline backend (no ipympl).
* :func:`static_explorer_html` -- for the HTML book, where no kernel runs: a small grid of
  seasons computed at build time (:func:`run_grid`, :func:`precompute_grid`), embedded as
  compact JSON with plain ``<input type="range">`` sliders and inline JavaScript that redraws
  SVG polylines. No external scripts, no CDN.
* :class:`ExplorerFigure` for a static matplotlib figure of any setting.

Readings we chose (the paper has no explorer):

* The UIA slider moves the *mean* of Case 2's profile ``level + 0.02 sin(2 pi (d - 1)/56)``
  mg/L. Below UIA_crit = 0.06 mg/L ammonia neither slows feeding nor kills fish in numbers
  that show, so the range runs past it, to 0.4 mg/L, where growth nearly stops.
* The spike replaces the UIA of one day (``spike_day``) by ``spike_height`` mg/L, as in
  Case 3; ``spike_height = 0`` means no spike (Case 2).
* Q-learning (when :mod:`fishlib.controllers.qlearning` is installed) is trained once per
  session on Case 3 with 10 fish (seed 0) and then run, unchanged, on whatever the sliders
  set: the table is not retrained for each setting.
"""
from __future__ import annotations

import functools
import hashlib
import io
import json
import time
from typing import Callable

import numpy as np

from .checks import check_int, check_real
from .controllers import PID, BangBang, Controller
from .data import SEASON_DAYS
from .model import uia_for_mortality
from .scenarios import SPIKE_DAY, SPIKE_K1, case
from .simulate import Result, simulate

#: Slider ranges, validated by :func:`explore`.
UIA_LEVEL_RANGE = (0.02, 0.4)     # mg/L; below 0.02 the Case 2 profile would go negative
SPIKE_HEIGHT_RANGE = (0.0, 1.4)   # mg/L; 0 = no spike, 1.4 = UIA_max
N_FISH_RANGE = (1, 100)
SPIKE_DAY_RANGE = (1, SEASON_DAYS)

#: Defaults: the paper's Case 3 with 10 fish.
DEFAULTS = dict(controller="Bang-bang", uia_level=0.035, spike_day=SPIKE_DAY,
                spike_height=uia_for_mortality(SPIKE_K1), n_fish=10)

#: The kernel-free grid: 3 x 2 x 3 settings per controller (MPC1's seasons dominate its build time).
GRID_LEVELS = (0.035, 0.15, 0.3)
GRID_SPIKES = (0.0, uia_for_mortality(SPIKE_K1))  # no spike; the paper's (k1 = 18 %/day)
GRID_FISH = (1, 10, 25)
#: Controllers of the grid (those installed); MPC2 and Q-learning are left to the live explorer.
GRID_CONTROLLERS = ("Bang-bang", "PID", "MPC1")
#: Weight and reference are stored every ``GRID_EVERY`` days (plus the last day); feeding daily.
GRID_EVERY = 2

#: Training of the explorer's Q-learning agent.
QLEARNING_TRAINING = dict(case=3, n_fish=10, seed=0)


@functools.lru_cache(maxsize=1)
def trained_qlearning():
    """The explorer's Q-learning agent, trained once per session (see QLEARNING_TRAINING)."""
    from .controllers.qlearning import QLearning

    cfg = QLEARNING_TRAINING
    return QLearning().train(case(cfg["case"], n_fish=cfg["n_fish"]), seed=cfg["seed"], progress=True)


def _registry() -> dict[str, Callable[[], Controller]]:
    ctrls: dict[str, Callable[[], Controller]] = {"Bang-bang": BangBang, "PID": PID}
    try:  # written separately; the explorer works without them
        from .controllers.mpc import MPC1, MPC2

        ctrls["MPC1"] = MPC1
        ctrls["MPC2"] = MPC2
    except ImportError:  # pragma: no cover - MPC needs casadi
        pass
    try:
        from .controllers.qlearning import QLearning  # noqa: F401

        ctrls["Q-learning"] = trained_qlearning
    except ImportError:  # pragma: no cover
        pass
    return ctrls


#: Controller name -> factory of a fresh (or, for Q-learning, the trained) controller.
CONTROLLERS: dict[str, Callable[[], Controller]] = _registry()


def scenario_for(uia_level: float = DEFAULTS["uia_level"], spike_day: int = DEFAULTS["spike_day"],
                 spike_height: float = DEFAULTS["spike_height"], n_fish: int = DEFAULTS["n_fish"]):
    """The scenario of a slider setting: Case 3 with a spike, Case 2 without (``spike_height = 0``).

    ``uia_level``: mean UIA in mg/L, in :data:`UIA_LEVEL_RANGE`; ``spike_day`` in 1..336;
    ``spike_height``: UIA on the spike day in mg/L, in :data:`SPIKE_HEIGHT_RANGE`;
    ``n_fish`` in :data:`N_FISH_RANGE`. ValueError names the argument out of range.
    """
    level = check_real("uia_level", uia_level, *UIA_LEVEL_RANGE)
    day = check_int("spike_day", spike_day, *SPIKE_DAY_RANGE)
    height = check_real("spike_height", spike_height, *SPIKE_HEIGHT_RANGE)
    n = check_int("n_fish", n_fish, *N_FISH_RANGE)
    if height == 0.0:
        return case(2, n_fish=n, level=level)
    return case(3, n_fish=n, level=level, spike_day=day, spike_height=height)


def make_controller(name: str, controllers: dict | None = None) -> Controller:
    ctrls = CONTROLLERS if controllers is None else controllers
    if name not in ctrls:
        raise ValueError(f"controller must be one of {sorted(ctrls)}, got {name!r}")
    return ctrls[name]()


def explore(controller: str = DEFAULTS["controller"], uia_level: float = DEFAULTS["uia_level"],
            spike_day: int = DEFAULTS["spike_day"], spike_height: float = DEFAULTS["spike_height"],
            n_fish: int = DEFAULTS["n_fish"]) -> Result:
    """One season of ``controller`` (a name in :data:`CONTROLLERS`) at a slider setting.

    Same as ``simulate(scenario_for(...), CONTROLLERS[controller]())``; see
    :func:`scenario_for` for the arguments and their ranges.
    """
    scenario = scenario_for(uia_level, spike_day, spike_height, n_fish)
    return simulate(scenario, make_controller(controller))


# --- the figure (live explorer and static default) -------------------------------------------

class ExplorerFigure:
    """Weight against reference, feeding and fish alive, built once and updated in place.

    ``update(results)`` (a Result or dict label -> Result) moves the lines' data; lines are
    only created for labels beyond those already drawn. ``png()`` renders the current state.
    A plain ``matplotlib.figure.Figure``: pyplot never shows or keeps it.
    """

    def __init__(self, dpi: int = 80):
        from matplotlib.figure import Figure

        self.figure = Figure(figsize=(11, 3.3), dpi=dpi)
        ax = self.figure.subplots(1, 3, gridspec_kw={"width_ratios": [1.4, 1, 1]})
        self.ax_w, self.ax_f, self.ax_n = ax
        self.ref_line, = self.ax_w.plot([], [], "k--", lw=1.5, label="Experimental (reference)")
        self.spike_lines = [a.axvline(SPIKE_DAY, color="0.6", ls=":", lw=1) for a in ax]
        self.slots: list[tuple] = []
        self.ax_w.set(xlabel="Culture period [day]", ylabel="Individual weight [g/fish]")
        self.ax_f.set(xlabel="Culture period [day]", ylabel="Relative feeding", ylim=(0, 1.05))
        self.ax_n.set(xlabel="Culture period [day]", ylabel="Fish alive")
        for a in ax:
            a.set_xlim(0, SEASON_DAYS + 1)
        self.figure.suptitle(" ", fontsize=10)
        self.figure.tight_layout()  # once: the layout does not change with the data

    def _slot(self, k: int):
        while len(self.slots) <= k:
            color = f"C{len(self.slots)}"
            self.slots.append((self.ax_w.plot([], [], color=color)[0],
                               self.ax_f.plot([], [], color=color, lw=1, drawstyle="steps-post")[0],
                               self.ax_n.plot([], [], color=color, lw=1.5, drawstyle="steps-post")[0]))
        return self.slots[k]

    def update(self, results, title: str | None = None, spike_day: int | None = None) -> "ExplorerFigure":
        """Draw ``results``; a dotted line marks ``spike_day`` (None: no spike)."""
        if isinstance(results, Result):
            results = {results.controller: results}
        if not results:
            raise ValueError("results must hold at least one Result")
        first = next(iter(results.values()))
        t0 = first.trajectory
        self.ref_line.set_data(t0.day, t0.reference_g)
        ymax, nmax = float(t0.reference_g.max()), 1
        for k, (label, r) in enumerate(results.items()):
            t = r.trajectory
            lw, lf, ln = self._slot(k)
            for line in (lw, lf, ln):
                line.set_visible(True)
            lw.set_data(t.day, t.weight_g)
            lw.set_label(label)
            lf.set_data(t.day, t.f)
            ln.set_data(t.day, t.alive)
            ymax = max(ymax, float(t.weight_g.max()))
            nmax = max(nmax, int(r.summary["n_fish"]))
        for slot in self.slots[len(results):]:
            for line in slot:
                line.set_visible(False)
                line.set_label("_hidden")
        for line in self.spike_lines:
            line.set_visible(spike_day is not None)
            if spike_day is not None:
                line.set_xdata([spike_day, spike_day])
        self.ax_w.set_ylim(0, 1.05 * ymax)
        self.ax_n.set_ylim(0, 1.05 * nmax)
        self.ax_w.legend(fontsize=7, loc="upper left")
        self.figure.suptitle(title or " ", fontsize=10)
        return self

    def png(self) -> bytes:
        buf = io.BytesIO()
        self.figure.savefig(buf, format="png")
        return buf.getvalue()

    def _repr_png_(self) -> bytes:  # a notebook cell can show the figure itself
        return self.png()

    def __repr__(self) -> str:
        return f"ExplorerFigure({len(self.slots)} controller slots)"


def setting_title(uia_level, spike_day, spike_height, n_fish) -> str:
    spike = "no spike" if spike_height == 0 else f"spike {spike_height:.3f} mg/L on day {spike_day}"
    return f"UIA mean {uia_level:.3f} mg/L, {spike}, {n_fish} fish"


def summary_table(results: dict):
    """Deaths, RMSE %, food and final weight of dict label -> Result, as a DataFrame."""
    import pandas as pd

    rows = [{"controller": k, "deaths": f"{r.summary['deaths']}/{r.summary['n_fish']}",
             "rmse_pct": round(r.summary["rmse_pct"], 2), "food_g": round(r.summary["food_g"], 1),
             "final_weight_g": round(r.summary["final_weight_g"], 1), "failed_solves": r.summary["failed_solves"]}
            for k, r in results.items()]
    return pd.DataFrame(rows)


# --- the live explorer (ipywidgets) ------------------------------------------------------------

def live_explorer(controllers: dict | None = None, dpi: int = 80):
    """The ipywidgets explorer (a ``VBox``): sliders, a controller menu, the figure, the summary.

    Needs a running kernel (``make lab``). ``controllers`` defaults to :data:`CONTROLLERS`.
    """
    return _live_class()(controllers, dpi)


@functools.lru_cache(maxsize=1)
def _live_class():
    import ipywidgets as W

    class _LiveExplorer(W.VBox):
        def __init__(self, controllers=None, dpi=80):
            self.controllers = dict(CONTROLLERS if controllers is None else controllers)
            if not self.controllers:
                raise ValueError("controllers must hold at least one factory")
            style = {"description_width": "9em"}
            lay = W.Layout(width="26em")
            first = DEFAULTS["controller"] if DEFAULTS["controller"] in self.controllers else next(iter(self.controllers))
            self.w_controller = W.Dropdown(options=list(self.controllers), value=first, description="Controller",
                                           style=style, layout=lay)
            self.w_level = W.FloatSlider(value=DEFAULTS["uia_level"], min=UIA_LEVEL_RANGE[0], max=UIA_LEVEL_RANGE[1],
                                         step=0.005, readout_format=".3f", description="UIA mean [mg/L]",
                                         continuous_update=False, style=style, layout=lay)
            self.w_day = W.IntSlider(value=DEFAULTS["spike_day"], min=SPIKE_DAY_RANGE[0], max=SPIKE_DAY_RANGE[1],
                                     description="Spike day", continuous_update=False, style=style, layout=lay)
            self.w_height = W.FloatSlider(value=round(DEFAULTS["spike_height"], 3), min=SPIKE_HEIGHT_RANGE[0],
                                          max=SPIKE_HEIGHT_RANGE[1], step=0.001, readout_format=".3f",
                                          description="Spike UIA [mg/L]", continuous_update=False, style=style,
                                          layout=lay)
            self.w_fish = W.IntSlider(value=DEFAULTS["n_fish"], min=N_FISH_RANGE[0], max=N_FISH_RANGE[1],
                                      description="Fish", continuous_update=False, style=style, layout=lay)
            self.image = W.Image(format="png")
            self.summary = W.HTML()
            self.status = W.HTML()
            self.messages = W.Output()  # tqdm bars (Q-learning's one training) land here
            self.fig = ExplorerFigure(dpi=dpi)
            self._cache: dict = {}
            self.last_update_s = float("nan")
            controls = W.HBox([W.VBox([self.w_controller, self.w_level, self.w_fish]),
                               W.VBox([self.w_height, self.w_day, self.status])])
            super().__init__([controls, self.image, self.summary, self.messages])
            for w in (self.w_controller, self.w_level, self.w_day, self.w_height, self.w_fish):
                w.observe(self.update, names="value")
            self.update()

        def setting(self) -> dict:
            return dict(controller=self.w_controller.value, uia_level=round(float(self.w_level.value), 6),
                        spike_day=int(self.w_day.value), spike_height=round(float(self.w_height.value), 6),
                        n_fish=int(self.w_fish.value))

        def result(self, s: dict) -> Result:
            key = tuple(s.values())
            if key not in self._cache:
                scen = scenario_for(s["uia_level"], s["spike_day"], s["spike_height"], s["n_fish"])
                self._cache[key] = simulate(scen, self.controllers[s["controller"]]())
            return self._cache[key]

        def update(self, change=None) -> None:
            s = self.setting()
            self.status.value = "<i>computing...</i>"
            t0 = time.perf_counter()
            try:
                with self.messages:
                    r = self.result(s)
            except Exception as exc:  # show it beside the sliders; never kill the UI
                self.status.value = f"<b>error:</b> {type(exc).__name__}: {exc}"
                return
            title = f"{s['controller']}: " + setting_title(s["uia_level"], s["spike_day"], s["spike_height"],
                                                           s["n_fish"])
            self.fig.update({s["controller"]: r}, title=title,
                            spike_day=s["spike_day"] if s["spike_height"] > 0 else None)
            self.image.value = self.fig.png()
            sm = r.summary
            self.summary.value = (
                f"<b>{s['controller']}</b>: deaths <b>{sm['deaths']}/{sm['n_fish']}</b>, "
                f"RMSE <b>{sm['rmse_pct']:.2f} %</b>, food <b>{sm['food_g']:.1f} g</b> per fish, "
                f"final weight {sm['final_weight_g']:.1f} g"
                + (f", {sm['failed_solves']} failed solves" if sm["failed_solves"] else ""))
            self.last_update_s = time.perf_counter() - t0
            self.status.value = f"updated in {self.last_update_s:.2f} s"

    return _LiveExplorer


def __getattr__(name):  # ipywidgets is imported only when the live explorer is asked for
    if name == "LiveExplorer":
        return _live_class()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


# --- the kernel-free explorer (precomputed grid, HTML + JavaScript) -----------------------------

def _grid_controllers(controllers):
    names = GRID_CONTROLLERS if controllers is None else tuple(controllers)
    missing = [c for c in names if c not in CONTROLLERS]
    if controllers is not None and missing:
        raise ValueError(f"controllers must be among {sorted(CONTROLLERS)}, got {missing!r}")
    return tuple(c for c in names if c in CONTROLLERS)


def run_grid(levels=GRID_LEVELS, spike_heights=GRID_SPIKES, n_fish=GRID_FISH, controllers=None,
             spike_day: int = SPIKE_DAY, progress: bool = True) -> dict:
    """Every season of the grid: dict (controller, level index, spike index, fish index) -> Result."""
    from .progress import tqdm

    names = _grid_controllers(controllers)
    for seq, label in ((levels, "levels"), (spike_heights, "spike_heights"), (n_fish, "n_fish")):
        if len(seq) < 1:
            raise ValueError(f"{label} must hold at least one value")
    jobs = [(c, i, j, k) for c in names for i in range(len(levels)) for j in range(len(spike_heights))
            for k in range(len(n_fish))]
    out = {}
    for c, i, j, k in tqdm(jobs, desc="explorer grid", disable=not progress, leave=False):
        scen = scenario_for(levels[i], spike_day, spike_heights[j], n_fish[k])
        out[(c, i, j, k)] = simulate(scen, make_controller(c))
    out["_axes"] = dict(levels=tuple(levels), spike_heights=tuple(spike_heights), n_fish=tuple(n_fish),
                        controllers=names, spike_day=spike_day)
    return out


def _run_json(r: Result, idx: np.ndarray) -> dict:
    t = r.trajectory
    alive = t["alive"].to_numpy()
    change = np.flatnonzero(np.diff(alive)) + 1
    steps = [[int(t["day"].iloc[0]), int(alive[0])]] + [[int(t["day"].iloc[c]), int(alive[c])] for c in change]
    s = r.summary
    return {
        "w": [round(float(x), 1) for x in t["weight_g"].to_numpy()[idx]],
        "f": [int(round(100 * float(x))) for x in t["f"]],          # percent, daily
        "alive": steps,                                               # [day, fish] where it changes
        "s": {"deaths": int(s["deaths"]), "n_fish": int(s["n_fish"]), "rmse_pct": round(s["rmse_pct"], 2),
              "food_g": round(s["food_g"], 1), "final_weight_g": round(s["final_weight_g"], 1),
              "failed_solves": int(s["failed_solves"])},
    }


def precompute_grid(results: dict | None = None, **grid_options) -> dict:
    """The grid as a JSON-able dict (``results`` from :func:`run_grid`, else run now).

    Keys: ``days`` (the days weight and reference are stored on, every GRID_EVERY-th and the
    last), ``reference`` (g, 1 decimal), ``n_days``, ``spike_day``, ``levels``,
    ``spike_heights``, ``n_fish``, ``controllers`` and ``runs``: runs[controller][i][j][k]
    for level i, spike j, fish k, each with ``w`` (g at ``days``), ``f`` (daily feeding in
    percent), ``alive`` ([day, fish] wherever the count changes) and ``s`` (the summary).
    """
    if results is None:
        results = run_grid(**grid_options)
    axes = results["_axes"]
    any_run = next(v for k, v in results.items() if k != "_axes")
    t = any_run.trajectory
    n_days = len(t)
    idx = np.unique(np.r_[np.arange(0, n_days, GRID_EVERY), n_days - 1])
    L, S, F = len(axes["levels"]), len(axes["spike_heights"]), len(axes["n_fish"])
    runs = {c: [[[_run_json(results[(c, i, j, k)], idx) for k in range(F)] for j in range(S)] for i in range(L)]
            for c in axes["controllers"]}
    return {
        "days": [int(d) for d in t["day"].to_numpy()[idx]],
        "reference": [round(float(x), 1) for x in t["reference_g"].to_numpy()[idx]],
        "n_days": int(n_days),
        "spike_day": int(axes["spike_day"]),
        "levels": [round(float(x), 4) for x in axes["levels"]],
        "spike_heights": [round(float(x), 3) for x in axes["spike_heights"]],
        "n_fish": [int(x) for x in axes["n_fish"]],
        "controllers": list(axes["controllers"]),
        "runs": runs,
    }


def grid_summary(grid: dict, level: int = 0, spike: int = 1, fish: int | None = None):
    """Summaries of one grid setting (indices; ``fish=None``: every fish count) per controller."""
    import pandas as pd

    fish_idx = range(len(grid["n_fish"])) if fish is None else [fish]
    rows = [{"controller": c, **grid["runs"][c][level][spike][k]["s"]} for k in fish_idx for c in grid["controllers"]]
    cols = ["controller", "n_fish", "deaths", "rmse_pct", "food_g", "final_weight_g", "failed_solves"]
    return pd.DataFrame(rows)[cols]


def default_indices(grid: dict) -> dict:
    """Grid indices nearest to :data:`DEFAULTS` (the paper's Case 3, 10 fish)."""
    return dict(level=_default_index(grid["levels"], DEFAULTS["uia_level"]),
                spike=_default_index(grid["spike_heights"], DEFAULTS["spike_height"]),
                fish=_default_index(grid["n_fish"], DEFAULTS["n_fish"]))


# Layout of the SVG (viewBox units): weight on top, feeding and fish alive below.
_W, _H = 900, 560
_PANELS = {"w": (70, 890, 30, 270), "f": (70, 430, 340, 510), "a": (530, 890, 340, 510)}
_COLORS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd")

_JS = r"""
(function () {
  var uid = "__UID__";
  var root = document.getElementById(uid);
  if (!root) { return; }
  var D = JSON.parse(document.getElementById(uid + "-data").textContent);
  var P = D.panels;
  function q(sel) { return root.querySelector(sel); }
  function sx(p, d) { return p[0] + (d - 1) / (D.n_days - 1) * (p[1] - p[0]); }
  function sy(p, v, vmax) { return p[3] - v / vmax * (p[3] - p[2]); }
  function r1(x) { return Math.round(x * 10) / 10; }
  function nice(vmax) {
    var raw = vmax / 5, mag = Math.pow(10, Math.floor(Math.log(raw) / Math.LN10)), m = raw / mag;
    return (m <= 1 ? 1 : m <= 2 ? 2 : m <= 2.5 ? 2.5 : m <= 5 ? 5 : 10) * mag;
  }
  function axis(name, p, vmax, step, label) {
    var s = "", v, y, x, d;
    for (v = 0; v <= vmax + 1e-9; v += step) {
      y = r1(sy(p, v, vmax));
      s += "<line x1='" + (p[0] - 4) + "' x2='" + p[1] + "' y1='" + y + "' y2='" + y + "' stroke='#ddd'/>";
      s += "<text x='" + (p[0] - 7) + "' y='" + (y + 4) + "' text-anchor='end'>" + (+v.toFixed(2)) + "</text>";
    }
    for (d = 0; d <= D.n_days; d += 50) {
      x = r1(sx(p, Math.max(d, 1)));
      s += "<line x1='" + x + "' x2='" + x + "' y1='" + p[3] + "' y2='" + (p[3] + 4) + "' stroke='#333'/>";
      s += "<text x='" + x + "' y='" + (p[3] + 17) + "' text-anchor='middle'>" + d + "</text>";
    }
    s += "<rect x='" + p[0] + "' y='" + p[2] + "' width='" + (p[1] - p[0]) + "' height='" + (p[3] - p[2]) +
         "' fill='none' stroke='#333'/>";
    s += "<text x='" + ((p[0] + p[1]) / 2) + "' y='" + (p[3] + 34) + "' text-anchor='middle'>Culture period [day]</text>";
    s += "<text transform='translate(" + (p[0] - 50) + "," + ((p[2] + p[3]) / 2) + ") rotate(-90)' " +
         "text-anchor='middle'>" + label + "</text>";
    q("g.fx-axis-" + name).innerHTML = s;
  }
  function line(p, xs, ys, vmax) {
    var out = [], i;
    for (i = 0; i < xs.length; i++) { out.push(r1(sx(p, xs[i])) + "," + r1(sy(p, ys[i], vmax))); }
    return out.join(" ");
  }
  function steps(p, xs, ys, vmax, scale) {
    var out = [], i, y, last = D.n_days + 1;
    for (i = 0; i < xs.length; i++) {
      y = r1(sy(p, ys[i] * scale, vmax));
      out.push(r1(sx(p, xs[i])) + "," + y);
      out.push(r1(sx(p, i + 1 < xs.length ? xs[i + 1] : last)) + "," + y);
    }
    return out.join(" ");
  }
  var sl = {level: q("input[name=level]"), spike: q("input[name=spike]"), fish: q("input[name=fish]")};
  var boxes = root.querySelectorAll("input[type=checkbox]");
  var allDays = [];
  for (var d = 1; d <= D.n_days; d++) { allDays.push(d); }
  function redraw() {
    var li = +sl.level.value, si = +sl.spike.value, fi = +sl.fish.value;
    var h = D.spike_heights[si], n = D.n_fish[fi];
    q(".fx-v-level").textContent = D.levels[li].toFixed(3) + " mg/L";
    q(".fx-v-spike").textContent = h === 0 ? "no spike" : h.toFixed(3) + " mg/L on day " + D.spike_day;
    q(".fx-v-fish").textContent = n;
    var wmax = Math.max.apply(null, D.reference), c, k, run, on = [];
    for (k = 0; k < D.controllers.length; k++) {
      on.push(boxes[k].checked);
      run = D.runs[D.controllers[k]][li][si][fi];
      if (on[k]) { wmax = Math.max(wmax, Math.max.apply(null, run.w)); }
    }
    wmax = nice(wmax * 1.05) * Math.ceil(wmax * 1.05 / nice(wmax * 1.05));
    var amax = nice(n) * Math.ceil(n / nice(n));
    if (n <= 5) { amax = n; }
    axis("w", P.w, wmax, nice(wmax), "Individual weight [g/fish]");
    axis("f", P.f, 1, 0.25, "Relative feeding");
    axis("a", P.a, amax, n <= 5 ? 1 : nice(amax), "Fish alive");
    q("polyline.fx-ref").setAttribute("points", line(P.w, D.days, D.reference, wmax));
    var spk = q("line.fx-spike");
    spk.setAttribute("display", h === 0 ? "none" : "inline");
    spk.setAttribute("x1", r1(sx(P.w, D.spike_day)));
    spk.setAttribute("x2", r1(sx(P.w, D.spike_day)));
    for (k = 0; k < D.controllers.length; k++) {
      c = D.controllers[k];
      run = D.runs[c][li][si][fi];
      var disp = on[k] ? "inline" : "none";
      var ax = [], an = [], j;
      for (j = 0; j < run.alive.length; j++) { ax.push(run.alive[j][0]); an.push(run.alive[j][1]); }
      var pw = q("polyline.fx-w" + k), pf = q("polyline.fx-f" + k), pa = q("polyline.fx-a" + k);
      pw.setAttribute("points", line(P.w, D.days, run.w, wmax));
      pf.setAttribute("points", steps(P.f, allDays, run.f, 1, 0.01));
      pa.setAttribute("points", steps(P.a, ax, an, amax, 1));
      pw.setAttribute("display", disp); pf.setAttribute("display", disp); pa.setAttribute("display", disp);
      var row = q("tr.fx-row" + k), s = run.s;
      row.style.opacity = on[k] ? "1" : "0.4";
      row.cells[1].textContent = s.deaths + "/" + s.n_fish;
      row.cells[2].textContent = s.rmse_pct.toFixed(2);
      row.cells[3].textContent = s.food_g.toFixed(1);
      row.cells[4].textContent = s.final_weight_g.toFixed(1);
      row.cells[5].textContent = s.failed_solves;
    }
  }
  sl.level.addEventListener("input", redraw);
  sl.spike.addEventListener("input", redraw);
  sl.fish.addEventListener("input", redraw);
  for (var b = 0; b < boxes.length; b++) { boxes[b].addEventListener("change", redraw); }
  redraw();
  q(".fx-nojs").style.display = "none";
  root.setAttribute("data-ready", "1");
})();
"""


def _default_index(values, target) -> int:
    return int(np.argmin(np.abs(np.asarray(values, float) - target)))


def static_explorer_html(grid: dict) -> str:
    """The kernel-free explorer: sliders over ``grid`` (from :func:`precompute_grid`), inline SVG + JS.

    Self-contained: the data sit in a ``<script type="application/json">``, the drawing code
    in one inline script; nothing is fetched from anywhere.
    """
    for key in ("days", "reference", "n_days", "spike_day", "levels", "spike_heights", "n_fish", "controllers",
                "runs"):
        if key not in grid:
            raise ValueError(f"grid is missing {key!r}; build it with precompute_grid()")
    if not grid["controllers"]:
        raise ValueError("grid must hold at least one controller")
    data = dict(grid, panels={k: list(v) for k, v in _PANELS.items()})
    payload = json.dumps(data, separators=(",", ":")).replace("</", "<\\/")
    uid = "fx" + hashlib.sha1(payload.encode()).hexdigest()[:10]
    d = default_indices(grid)
    li, si, fi = d["level"], d["spike"], d["fish"]

    def slider(name, label, n, value):
        return (f"<label style='display:inline-block;margin:2px 14px 2px 0'>{label} "
                f"<input type='range' name='{name}' min='0' max='{n - 1}' step='1' value='{value}' "
                f"style='vertical-align:middle;width:9em'> <b class='fx-v-{name}'></b></label>")

    boxes = "".join(
        f"<label style='margin-right:12px;color:{_COLORS[k % len(_COLORS)]}'>"
        f"<input type='checkbox' checked> {c}</label>" for k, c in enumerate(grid["controllers"]))
    lines = []
    for k, _ in enumerate(grid["controllers"]):
        col = _COLORS[k % len(_COLORS)]
        lines.append(f"<polyline class='fx-w{k}' fill='none' stroke='{col}' stroke-width='2'/>")
        lines.append(f"<polyline class='fx-f{k}' fill='none' stroke='{col}' stroke-width='1' opacity='0.8'/>")
        lines.append(f"<polyline class='fx-a{k}' fill='none' stroke='{col}' stroke-width='2'/>")
    px0, _, py0, _ = _PANELS["w"]
    legend = [f"<line x1='{px0 + 12}' x2='{px0 + 40}' y1='{py0 + 16}' y2='{py0 + 16}' stroke='#000' "
              f"stroke-width='1.5' stroke-dasharray='6,4'/><text x='{px0 + 46}' y='{py0 + 20}'>"
              f"Experimental (reference)</text>"]
    for k, c in enumerate(grid["controllers"]):
        y = py0 + 34 + 18 * k
        legend.append(f"<line x1='{px0 + 12}' x2='{px0 + 40}' y1='{y}' y2='{y}' "
                      f"stroke='{_COLORS[k % len(_COLORS)]}' stroke-width='2'/>"
                      f"<text x='{px0 + 46}' y='{y + 4}'>{c}</text>")
    rows = "".join(f"<tr class='fx-row{k}'><td style='color:{_COLORS[k % len(_COLORS)]}'>{c}</td>"
                   + "<td></td>" * 5 + "</tr>" for k, c in enumerate(grid["controllers"]))
    th = "".join(f"<th style='padding:2px 10px'>{h}</th>" for h in
                 ("controller", "deaths", "RMSE [%]", "food [g/fish]", "final weight [g]", "failed solves"))
    return f"""<div id="{uid}" class="fishlib-explorer" style="font-family:sans-serif;font-size:14px;max-width:900px">
<p class="fx-nojs"><i>The explorer needs JavaScript; the figure below shows its default setting.</i></p>
<div>{slider("level", "UIA mean", len(grid["levels"]), li)}{slider("spike", "Spike", len(grid["spike_heights"]), si)}{slider("fish", "Fish", len(grid["n_fish"]), fi)}</div>
<div style="margin:4px 0">Controllers: {boxes}</div>
<svg viewBox="0 0 {_W} {_H}" width="100%" style="max-width:{_W}px;font-size:15px" role="img" aria-label="Weight, feeding and fish alive over the season">
<g class="fx-axis-w"></g><g class="fx-axis-f"></g><g class="fx-axis-a"></g>
<line class="fx-spike" y1="{_PANELS['w'][2]}" y2="{_PANELS['w'][3]}" stroke="#999" stroke-dasharray="2,3"/>
<polyline class="fx-ref" fill="none" stroke="#000" stroke-width="1.5" stroke-dasharray="6,4"/>
{''.join(lines)}
{''.join(legend)}
</svg>
<table style="border-collapse:collapse;margin-top:4px"><thead><tr>{th}</tr></thead><tbody style="text-align:right">{rows}</tbody></table>
</div>
<script type="application/json" id="{uid}-data">{payload}</script>
<script>{_JS.replace("__UID__", uid)}</script>
"""
