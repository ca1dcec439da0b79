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


def controllers_bars(tables: dict, case: str = "Case 3", n_fish: int = 10, controllers=None):
    """RMSE and food of each controller in one run, one bar per table set (two panels).

    ``tables`` maps a label (e.g. "paper", "reproduction", "calibrated") to a table with the
    columns case, controller, n_fish, rmse_pct, food_g (Tables 2 and 3 concatenated).
    Bars are hatched as well as coloured, so the sets stay apart in grey print; the legend
    sits above the panels, off the data.
    """
    import numpy as np

    if not tables:
        raise ValueError("tables must map at least one label to a table")
    first = next(iter(tables.values()))
    if controllers is None:
        controllers = list(dict.fromkeys(first["controller"]))
    fig, axes = plt.subplots(1, 2, figsize=(7.5, 3.4))
    width = 0.8 / len(tables)
    x = np.arange(len(controllers))
    hatches = ["", "//", "..", "xx"]
    for k, (label, t) in enumerate(tables.items()):
        sel = t[(t["case"] == case) & (t["n_fish"] == n_fish)].set_index("controller")
        for ax, metric in zip(axes, ("rmse_pct", "food_g")):
            vals = [float(sel.loc[c, metric]) if c in sel.index else np.nan for c in controllers]
            ax.bar(x + (k - (len(tables) - 1) / 2) * width, vals, width, label=label,
                   hatch=hatches[k % len(hatches)], edgecolor="black", linewidth=0.5)
    for ax, ylabel in zip(axes, ("RMSE [%]", "Food per fish [g]")):
        ax.set_xticks(x, controllers, rotation=30, ha="right")
        ax.set_ylabel(ylabel)
    axes[0].set_title(f"{case}, {n_fish} fish: tracking")
    axes[1].set_title("food")
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside upper center", ncol=len(tables), frameon=False)
    return fig
