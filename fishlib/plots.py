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


def study_boxes(df, metrics=("rmse_pct", "food_g", "fcr"), settings=None, controllers=None, labels=None,
                dpi: int = 80):
    """Box plots of a study table (:func:`fishlib.sweep.run_study`): one row per metric, one column per setting.

    ``df`` holds one distribution's rows; every box is one controller's seasons (whiskers at
    the 5th and 95th percentiles, no outlier marks). Only reads the table.
    """
    settings = list(dict.fromkeys(df["setting"])) if settings is None else list(settings)
    controllers = list(dict.fromkeys(df["controller"])) if controllers is None else list(controllers)
    labels = labels or {}
    fig, axes = plt.subplots(len(metrics), len(settings), figsize=(3.6 * len(settings), 2.6 * len(metrics)),
                             dpi=dpi, squeeze=False, sharey="row")
    for j, s in enumerate(settings):
        sub = df[df["setting"] == s]
        for i, m in enumerate(metrics):
            ax = axes[i, j]
            present = [c for c in controllers if (sub["controller"] == c).any()]
            data = [sub.loc[sub["controller"] == c, m].to_numpy(float) for c in present]
            ax.boxplot(data, whis=(5, 95), showfliers=False, widths=0.6)
            ax.set_xticks(range(1, len(present) + 1), present, rotation=60, ha="right", fontsize=7)
            if j == 0:
                ax.set_ylabel(labels.get(m, m))
            if i == 0:
                ax.set_title(s, fontsize=9)
    return fig


def paired_intervals(pdiff, metric: str, settings=None, label: str | None = None, dpi: int = 80):
    """Mean paired differences against the baseline with their CIs (:func:`fishlib.robustness.paired_differences`).

    One panel per setting; a dot and a bar per controller, a vertical line at zero.
    """
    sub = pdiff[pdiff["metric"] == metric]
    settings = list(dict.fromkeys(sub["setting"])) if settings is None else list(settings)
    order = list(dict.fromkeys(sub["controller"]))      # one row per controller, the same in every panel
    fig, axes = plt.subplots(1, len(settings), figsize=(3.4 * len(settings), 2.8), dpi=dpi, squeeze=False,
                             sharey=True)
    for ax, s in zip(axes[0], settings):
        g = sub[sub["setting"] == s]
        y = [order.index(c) for c in g["controller"]]
        ax.errorbar(g["mean_diff"], y, xerr=[g["mean_diff"] - g["ci_lo"], g["ci_hi"] - g["mean_diff"]], fmt="o",
                    ms=4, capsize=3)
        ax.axvline(0.0, color="k", lw=0.8)
        ax.set_title(s, fontsize=9)
        ax.set_xlabel(label or metric)
    axes[0, 0].set_yticks(range(len(order)), order, fontsize=8)
    axes[0, 0].invert_yaxis()
    return fig
