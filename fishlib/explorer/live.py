"""The live explorer: ipywidgets sliders over :func:`~fishlib.explorer.core.explore` (needs a kernel).

The figure is built once (:class:`~fishlib.explorer.figure.ExplorerFigure`); each change
only moves the lines' data and re-renders the PNG into an ``Image`` widget, so it updates
live in JupyterLab with the default inline backend. ipywidgets is imported only here.
"""
from __future__ import annotations

import html
import time

import ipywidgets as W

from .core import (
    CONTROLLERS,
    DEFAULTS,
    N_FISH_RANGE,
    SPIKE_DAY_RANGE,
    SPIKE_HEIGHT_RANGE,
    SURVIVOR_NOTE,
    UIA_LEVEL_RANGE,
    explore,
    setting_title,
    survivor_jump,
    survivor_text,
)
from .figure import ExplorerFigure


class LiveExplorer(W.VBox):
    """Sliders, a controller menu, the figure and the summary line (a ``VBox``).

    ``controllers`` (name -> factory) defaults to :data:`~fishlib.explorer.core.CONTROLLERS`.
    Seasons already seen are kept, so going back to a setting is instant.

    Examples
    --------
    Built without a kernel, it shows the default setting (the paper's Case 3):

    >>> from fishlib.controllers import BangBang
    >>> ui = LiveExplorer({"Bang-bang": BangBang})
    >>> ui.setting()["spike_day"], ui.summary.value.split(",")[0]
    (75, '<b>Bang-bang</b>: deaths <b>1/10</b>')
    """

    def __init__(self, controllers=None, dpi: int = 80):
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
        self.note = W.HTML()        # few survivors: why the mean weight jumps
        self.status = W.HTML()
        self.messages = W.Output()  # tqdm bars (Q-learning's one training) land here
        self.fig = ExplorerFigure(dpi=dpi)
        self._cache: dict = {}
        self.last_update_s = float("nan")
        controls = W.HBox([W.VBox([self.w_controller, self.w_level, self.w_fish]),
                           W.VBox([self.w_height, self.w_day, self.status])])
        super().__init__([controls, self.note, self.image, self.summary, self.messages])
        for w in (self.w_controller, self.w_level, self.w_day, self.w_height, self.w_fish):
            w.observe(self.update, names="value")
        self.update()

    def setting(self) -> dict:
        """The sliders' setting, as :func:`explore`'s keyword arguments."""
        return dict(controller=self.w_controller.value, uia_level=round(float(self.w_level.value), 6),
                    spike_day=int(self.w_day.value), spike_height=round(float(self.w_height.value), 6),
                    n_fish=int(self.w_fish.value))

    def result(self, s: dict):
        key = tuple(s.values())
        if key not in self._cache:
            self._cache[key] = explore(**s, controllers=self.controllers)
        return self._cache[key]

    def update(self, change=None) -> None:
        s = self.setting()
        self.status.value = "<i>computing...</i>"
        t0 = time.perf_counter()
        try:
            with self.messages:
                r = self.result(s)
        except Exception as exc:  # show it beside the sliders; never kill the UI
            self.status.value = f"<b>error:</b> {html.escape(type(exc).__name__)}: {html.escape(str(exc))}"
            return
        title = f"{s['controller']}: " + setting_title(s["uia_level"], s["spike_day"], s["spike_height"], s["n_fish"])
        self.fig.update({s["controller"]: r}, title=title, spike_day=s["spike_day"] if s["spike_height"] > 0 else None)
        self.image.value = self.fig.png()
        sm = r.summary
        self.summary.value = (
            f"<b>{s['controller']}</b>: deaths <b>{sm['deaths']}/{sm['n_fish']}</b>, "
            f"RMSE <b>{sm['rmse_pct']:.2f} %</b>, food <b>{sm['food_g']:.1f} g</b> per fish, "
            f"final weight {sm['final_weight_g']:.1f} g"
            + (f", {sm['failed_solves']} failed solves" if sm["failed_solves"] else ""))
        jump = survivor_jump(r)
        self.note.value = "" if jump is None else (
            f"<div style='border-left:4px solid #d62728;padding:2px 8px'><b>Few survivors.</b> "
            f"{html.escape(survivor_text(jump, s['controller']))} {html.escape(SURVIVOR_NOTE)}</div>")
        self.last_update_s = time.perf_counter() - t0
        self.status.value = f"updated in {self.last_update_s:.2f} s"


def live_explorer(controllers=None, dpi: int = 80) -> LiveExplorer:
    """The ipywidgets explorer (see :class:`LiveExplorer`); needs a running kernel (``make lab``).

    Examples
    --------
    ``live_explorer()`` in a notebook cell shows the sliders (see :class:`LiveExplorer` for
    one built without a kernel). Its controllers are checked before any widget is made:

    >>> live_explorer(controllers={})
    Traceback (most recent call last):
    ...
    ValueError: controllers must hold at least one factory
    """
    return LiveExplorer(controllers, dpi)
