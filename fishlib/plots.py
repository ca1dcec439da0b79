"""Figures that only read :class:`~fishlib.simulate.Result` objects (never re-run anything)."""
from __future__ import annotations

import matplotlib.pyplot as plt


def closed_loop(results, water: bool = False, title: str | None = None, dpi: int = 80):
    """Weight against reference and feeding over the season (and T, DO, UIA if ``water``).

    ``results`` is a Result or a dict label -> Result, drawn on the same axes.
    """
    if not isinstance(results, dict):
        results = {results.controller: results}
    ncol = 5 if water else 2
    fig, ax = plt.subplots(1, ncol, figsize=(4.2 * ncol if water else 11, 3.4), dpi=dpi)
    first = next(iter(results.values())).trajectory
    ax[0].plot(first.day, first.reference_g, "k--", lw=1.5, label="Experimental (reference)")
    for label, r in results.items():
        t = r.trajectory
        ax[0].plot(t.day, t.weight_g, label=label)
        ax[1].step(t.day, t.f, where="post", lw=1, label=label)
        if water:
            for k, col in enumerate(("T", "DO", "UIA")):
                ax[2 + k].plot(t.day, t[col], lw=1, label=label)
    ax[0].set(xlabel="Culture period [day]", ylabel="Individual weight [g/fish]")
    ax[1].set(xlabel="Culture period [day]", ylabel="Relative feeding", ylim=(0, 1.05))
    if water:
        ax[2].set(xlabel="Culture period [day]", ylabel="Temperature [°C]")
        ax[3].set(xlabel="Culture period [day]", ylabel="Dissolved oxygen [mg/L]")
        ax[4].set(xlabel="Culture period [day]", ylabel="Unionized ammonia [mg/L]")
    ax[0].legend(fontsize=7)
    if len(results) > 1:
        ax[1].legend(fontsize=7)
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    return fig


def closed_loop_grid(results, water: bool = False, uncontrolled=None, ncols: int = 3, title: str | None = None):
    """:func:`closed_loop` in the book's style: at most ``ncols`` panels a row, legend below.

    Panels: weight against the reference, relative feeding and, with ``water``, T, DO and
    UIA. ``uncontrolled`` (a Scenario) adds its water profiles in grey, the water without
    control. The legend sits under the panels, off the data. Call ``fishlib.style.use()``
    first for the book's fonts and line styles.
    """
    from .checks import check_int

    if not isinstance(results, dict):
        results = {results.controller: results}
    ncols = check_int("ncols", ncols, 1, 3)
    names = ["weight", "f"] + (["T", "DO", "UIA"] if water else [])
    nrows = -(-len(names) // ncols)
    width = plt.rcParams["figure.figsize"][0]
    fig, axes = plt.subplots(nrows, ncols, figsize=(width, 2.6 * nrows + 0.5), squeeze=False)
    ax = dict(zip(names, axes.flat))
    for extra in axes.flat[len(names):]:
        extra.set_visible(False)
    first = next(iter(results.values())).trajectory
    ax["weight"].plot(first.day, first.reference_g, color="k", ls=(0, (2, 2)), lw=1.5, label="Reference")
    for label, r in results.items():
        t = r.trajectory
        line, = ax["weight"].plot(t.day, t.weight_g, label=label)
        ax["f"].step(t.day, t.f, where="post", lw=1.2, color=line.get_color(), ls=line.get_linestyle())
        if water:
            for col in ("T", "DO", "UIA"):
                ax[col].plot(t.day, t[col], lw=1.2, color=line.get_color(), ls=line.get_linestyle())
    if water and uncontrolled is not None:
        for col in ("T", "DO", "UIA"):
            ax[col].plot(uncontrolled.days, getattr(uncontrolled, col), color="0.6", lw=0.8, ls="-", zorder=0,
                         label="uncontrolled" if col == "T" else None)
    labels = {"weight": "Weight [g/fish]", "f": "Relative feeding f", "T": "Temperature [°C]",
              "DO": "Dissolved oxygen [mg/L]", "UIA": "Unionized ammonia [mg/L]"}
    for k, a in ax.items():
        a.set(xlabel="Day", ylabel=labels[k])
    ax["f"].set_ylim(0, 1.05)
    handles, labs = [], []
    for a in ax.values():
        h, lab = a.get_legend_handles_labels()
        handles += h
        labs += lab
    fig.legend(handles, labs, loc="outside lower center", ncols=min(len(labs), 4))
    if title:
        fig.suptitle(title)
    return fig
