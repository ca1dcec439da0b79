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
