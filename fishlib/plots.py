"""Figures that only read :class:`~fishlib.simulate.Result` objects (never re-run anything)."""
from __future__ import annotations

import matplotlib.pyplot as plt


def closed_loop(results, water: bool = False, title: str | None = None, dpi: int = 80):
    """Weight against reference and feeding over the season (and T, DO, UIA if ``water``).

    ``results`` is a Result or a dict label -> Result, drawn on the same axes.

    Examples
    --------
    >>> from fishlib import case, simulate
    >>> from fishlib.controllers import PID, BangBang
    >>> sc = case(1)
    >>> month = sc.replace(T=sc.T[:30], DO=sc.DO[:30], UIA=sc.UIA[:30], reference=sc.reference[:30])
    >>> results = {"Bang-bang": simulate(month, BangBang()), "PID": simulate(month, PID())}
    >>> fig = closed_loop(results, water=True)
    >>> len(fig.axes), fig.axes[0].get_ylabel(), len(fig.axes[0].lines)  # reference + 2 controllers
    (5, 'Individual weight [g/fish]', 3)
    >>> plt.close(fig)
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

    Examples
    --------
    >>> import pandas as pd
    >>> from fishlib.results import paper_table
    >>> fig = controllers_bars({"paper": pd.concat([paper_table(2), paper_table(3)])})
    >>> [t.get_text() for t in fig.axes[0].get_xticklabels()], len(fig.axes[0].patches)
    (['Bang-bang', 'PID', 'MPC1', 'Q-learning', 'MPC2'], 5)
    >>> plt.close(fig)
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


# --- figures in the book's style (fishlib.style): at most 3 panels a row, legends off the data ----

def tracking_and_feeding(results, title: str | None = None, styles: dict | None = None):
    """Mean weight against the reference (left) and the daily ration (right), side by side.

    Like :func:`closed_loop` without the water, sized for the book's column (7.5 in) and
    drawn with the current matplotlib style (call ``fishlib.style.use()`` first). The
    legend sits under the panels, off the data. ``results`` is a Result or a dict
    label -> Result; ``styles`` optionally maps a label to extra ``plot`` keywords (to
    draw coinciding curves with distinct dashes, say; ``alpha``, ``lw`` and ``zorder`` also
    apply to the ration's step curve, to keep a chattering curve from hiding the others).

    Examples
    --------
    >>> from fishlib import case, simulate
    >>> from fishlib.controllers import PID, BangBang
    >>> sc = case(1)
    >>> month = sc.replace(T=sc.T[:30], DO=sc.DO[:30], UIA=sc.UIA[:30], reference=sc.reference[:30])
    >>> results = {"Bang-bang": simulate(month, BangBang()), "PID": simulate(month, PID())}
    >>> fig = tracking_and_feeding(results)
    >>> [t.get_text() for t in fig.legends[0].get_texts()]
    ['Reference (measured)', 'Bang-bang', 'PID']
    >>> plt.close(fig)
    """
    if not isinstance(results, dict):
        results = {results.controller: results}
    styles = styles or {}
    fig, ax = plt.subplots(1, 2, figsize=(7.5, 3.4))
    first = next(iter(results.values())).trajectory
    ax[0].plot(first.day, first.reference_g, color="0.4", ls=(0, (2, 2)), lw=1.5, label="Reference (measured)")
    for i, (label, r) in enumerate(results.items()):
        t = r.trajectory
        kw = styles.get(label, {})
        (line,) = ax[0].plot(t.day, t.weight_g, label=label, **kw)
        ax[1].step(t.day, t.f, where="post", lw=kw.get("lw", 1.2), color=line.get_color(), ls=line.get_linestyle(),
                   alpha=kw.get("alpha"), zorder=kw.get("zorder"), label=label)
    ax[0].set(xlabel="Day", ylabel="Mean weight [g]")
    ax[1].set(xlabel="Day", ylabel="Relative feeding f", ylim=(0, 1.08))
    handles, labels = ax[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncol=min(4, len(labels)), frameon=False)
    if title:
        fig.suptitle(title)
    return fig


def pid_intuition(variants: dict, terms):
    """What P, I and D do: seasons of P only / PI / PID (top) and the PID's three terms (bottom).

    ``variants`` maps a label to a Result (from :func:`fishlib.intuition.p_only_pi_pid`),
    ``terms`` is :func:`fishlib.intuition.pid_terms` of the full PID's season. The terms are
    drawn on a symmetric log scale (linear within ±1), with the band the ration is clipped
    to shaded. Both legends sit in the empty bottom-right corner.

    Examples
    --------
    >>> from fishlib import case
    >>> from fishlib.intuition import p_only_pi_pid, pid_terms
    >>> sc = case(1)
    >>> month = sc.replace(T=sc.T[:30], DO=sc.DO[:30], UIA=sc.UIA[:30], reference=sc.reference[:30])
    >>> variants = p_only_pi_pid(month)
    >>> fig = pid_intuition(variants, pid_terms(variants["PID"]))
    >>> [a.get_title() for a in fig.axes[:3]]
    ['Tracking error', 'Ration fed', "The PID's three terms"]
    >>> plt.close(fig)
    """
    fig, ax = plt.subplots(2, 2, figsize=(7.5, 5.6))
    dashes = ["-", "--", ":"]
    for (label, r), ls in zip(variants.items(), dashes):
        t = r.trajectory
        ax[0, 0].plot(t.day, t.reference_g - t.weight_g, ls=ls, label=label)
        ax[0, 1].step(t.day, t.f, where="post", ls=ls, lw=1.2, label=label)
    ax[0, 0].axhline(0, color="0.3", lw=0.8)
    ax[0, 0].set(xlabel="Day", ylabel="Error e = w_ref − w [g]", title="Tracking error")
    ax[0, 1].set(xlabel="Day", ylabel="Relative feeding f", title="Ration fed", ylim=(0, 1.08))
    colors = ["#0072B2", "#D55E00", "#009E73"]
    for col, ls, c in zip(("P", "I", "D"), dashes, colors[::-1]):
        ax[1, 0].plot(terms.day, terms[col], ls=ls, color=c, label=f"{col} term")
    ax[1, 0].axhspan(0.1, 1.0, color="0.85", zorder=0, label="f's range [0.1, 1]")
    ax[1, 0].set_yscale("symlog", linthresh=1.0)
    ax[1, 0].set(xlabel="Day", ylabel="Term (symlog)", title="The PID's three terms")
    ax[1, 1].axis("off")
    top = ax[1, 1].legend(*ax[0, 1].get_legend_handles_labels(), loc="upper left", title="Top row: controller")
    ax[1, 1].add_artist(top)
    ax[1, 1].legend(*ax[1, 0].get_legend_handles_labels(), loc="lower left", title="Bottom left: full PID")
    return fig


def receding_horizon(plans, result, window: int = 12):
    """The receding horizon on two mornings: the plans, the applied moves, the next plan.

    ``plans`` and ``result`` come from :func:`fishlib.intuition.receding_horizon`. Top: the
    tracking error w/w_ref − 1 in % of the season so far and of each plan's predicted
    mornings; bottom: the rations fed so far, each morning's plan over the horizon, and the
    first move of each plan (the only one applied, circled). One colour per morning in
    both panels.

    Examples
    --------
    >>> from fishlib import case
    >>> from fishlib.intuition import receding_horizon as plans_of
    >>> sc = case(1)
    >>> sc = sc.replace(T=sc.T[:20], DO=sc.DO[:20], UIA=sc.UIA[:20], reference=sc.reference[:20])
    >>> fig = receding_horizon(*plans_of(sc, day=10))
    >>> [a.get_title() for a in fig.axes]
    ['Tracking error: measured and predicted', 'Rations: planned and applied']
    >>> plt.close(fig)
    """
    from matplotlib.ticker import MaxNLocator

    t = result.trajectory
    err = 100 * (t.weight_g / t.reference_g - 1)
    mornings = sorted(plans.morning.unique())
    d0 = mornings[0]
    past = t.day.between(d0 - window + 1, d0)
    fig, ax = plt.subplots(2, 1, figsize=(7.5, 5.0), sharex=True)
    ax[0].plot(t.day[past], err[past], color="k", marker="o", ms=3, label=f"Measured up to day {d0}")
    fed = t[t.day.between(d0 - window + 1, d0 - 1)]
    ax[1].step([*fed.day, d0], [*fed.f, fed.f.iloc[-1]], where="post", color="k", label=f"Fed before day {d0}")
    colors = ["#D55E00", "#0072B2", "#009E73"]
    for m, ls, mk, c in zip(mornings, ("--", ":", "-."), ("s", "^", "v"), colors):
        p = plans[plans.morning == m]
        # the morning's measured error, then the predicted mornings m+1..m+N
        ax[0].plot([m, *(p.day + 1)], [err[t.day == m].iloc[0], *(100 * (p.weight_pred_g / p.reference_g - 1))],
                   ls=ls, marker=mk, ms=4, color=c, label=f"Plan of day {m}: predicted")
        ax[1].step([*p.day, p.day.iloc[-1] + 1], [*p.f, p.f.iloc[-1]], where="post", ls=ls, color=c,
                   label=f"Plan of day {m}")
        first = p[p.applied]
        ax[1].plot(first.day + 0.5, first.f, "o", ms=10, mfc="none", mec=c, mew=1.8, label=f"Applied on day {m}")
    nxt = mornings[-1] + 1
    if nxt in set(t.day):
        ax[0].plot([nxt], [err[t.day == nxt].iloc[0]], "kx", ms=8, mew=2, label=f"Measured on day {nxt}")
    ax[0].axhline(0, color="0.4", lw=0.8)
    ax[0].set(ylabel="w / w_ref − 1 [%]", title="Tracking error: measured and predicted")
    ax[1].set(xlabel="Day", ylabel="Relative feeding f", ylim=(0, 1.08), title="Rations: planned and applied")
    ax[1].xaxis.set_major_locator(MaxNLocator(integer=True))
    for a in ax:
        a.legend(loc="center left", bbox_to_anchor=(1.01, 0.5))
    return fig


def study_boxes(df, metrics=("rmse_pct", "food_g", "fcr"), settings=None, controllers=None, labels=None,
                ncols: int = 3):
    """Box plots of a study table (:func:`fishlib.sweep.run_study`): one row per metric, one column per setting.

    ``df`` holds one distribution's rows; every box is one controller's seasons (whiskers at
    the 5th and 95th percentiles, no outlier marks). Only reads the table. The figure is the
    style's width (``figure.figsize``, 7.5 in in the book) at the style's dpi, at most
    ``ncols`` settings a row (more settings wrap onto further rows of metric blocks), with
    the style's fonts, so its text stays readable where the book shows it.

    Examples
    --------
    >>> import pandas as pd
    >>> df = pd.DataFrame({"distribution": "box", "plant": [0, 1, 2, 0, 1, 2], "setting": "model error",
    ...                    "controller": ["bang-bang"] * 3 + ["PID"] * 3,
    ...                    "rmse_pct": [10.0, 12.0, 14.0, 11.0, 15.0, 16.0]})
    >>> fig = study_boxes(df, metrics=("rmse_pct",))
    >>> fig.axes[0].get_title(), [t.get_text() for t in fig.axes[0].get_xticklabels()]
    ('model error', ['bang-bang', 'PID'])
    >>> plt.close(fig)
    """
    from .checks import check_int

    ncols = check_int("ncols", ncols, 1, 3)
    settings = list(dict.fromkeys(df["setting"])) if settings is None else list(settings)
    controllers = list(dict.fromkeys(df["controller"])) if controllers is None else list(controllers)
    labels = labels or {}
    cols = min(ncols, len(settings))
    blocks = -(-len(settings) // cols)
    width = min(plt.rcParams["figure.figsize"][0], 2.6 * cols + 1.0)
    fig, axes = plt.subplots(len(metrics) * blocks, cols, figsize=(width, 2.4 * len(metrics) * blocks),
                             squeeze=False, sharey="row")
    for extra in axes.flat:
        extra.set_visible(False)
    for j, s in enumerate(settings):
        sub = df[df["setting"] == s]
        b, col = divmod(j, cols)
        for i, m in enumerate(metrics):
            ax = axes[b * len(metrics) + i, col]
            ax.set_visible(True)
            present = [c for c in controllers if (sub["controller"] == c).any()]
            data = [sub.loc[sub["controller"] == c, m].to_numpy(float) for c in present]
            ax.boxplot(data, whis=(5, 95), showfliers=False, widths=0.6)
            ax.set_xticks(range(1, len(present) + 1), present, rotation=60, ha="right")
            if col == 0:
                ax.set_ylabel(labels.get(m, m))
            if i == 0:
                ax.set_title(s)
    return fig


def paired_intervals(pdiff, metric: str, settings=None, label: str | None = None, ncols: int = 2):
    """Mean paired differences against the baseline with their CIs (:func:`fishlib.robustness.paired_differences`).

    One panel per setting, at most ``ncols`` a row; a dot and a bar per controller, a vertical
    line at zero. The figure is the style's width at the style's dpi and fonts.

    Examples
    --------
    >>> from fishlib.robustness import paired_differences
    >>> import pandas as pd
    >>> df = pd.DataFrame({"distribution": "box", "plant": [0, 1, 2, 0, 1, 2], "setting": "model error",
    ...                    "controller": ["bang-bang"] * 3 + ["PID"] * 3,
    ...                    "rmse_pct": [10.0, 12.0, 14.0, 11.0, 15.0, 16.0]})
    >>> fig = paired_intervals(paired_differences(df, metrics=("rmse_pct",), n_boot=100), "rmse_pct")
    >>> fig.axes[0].get_title(), [t.get_text() for t in fig.axes[0].get_yticklabels()]
    ('model error', ['PID'])
    >>> plt.close(fig)
    """
    from .checks import check_int

    ncols = check_int("ncols", ncols, 1, 3)
    sub = pdiff[pdiff["metric"] == metric]
    settings = list(dict.fromkeys(sub["setting"])) if settings is None else list(settings)
    order = list(dict.fromkeys(sub["controller"]))      # one row per controller, the same in every panel
    cols = min(ncols, len(settings))
    rows = -(-len(settings) // cols)
    width = min(plt.rcParams["figure.figsize"][0], 3.2 * cols + 1.3)
    fig, axes = plt.subplots(rows, cols, figsize=(width, (0.3 * len(order) + 1.3) * rows), squeeze=False,
                             sharey=True)
    for extra in axes.flat[len(settings):]:
        extra.set_visible(False)
    for ax, s in zip(axes.flat, settings):
        g = sub[sub["setting"] == s]
        y = [order.index(c) for c in g["controller"]]
        ax.errorbar(g["mean_diff"], y, xerr=[g["mean_diff"] - g["ci_lo"], g["ci_hi"] - g["mean_diff"]], fmt="o",
                    ms=4, capsize=3)
        ax.axvline(0.0, color="k", lw=0.8)
        ax.set_title(s)
        ax.set_xlabel(label or metric)
    axes[0, 0].set_yticks(range(len(order)), order)
    axes[0, 0].invert_yaxis()
    return fig


def closed_loop_grid(results, water: bool = False, uncontrolled=None, ncols: int = 3, title: str | None = None):
    """:func:`closed_loop` in the book's style: at most ``ncols`` panels a row, legend below.

    Panels: weight against the reference, relative feeding and, with ``water``, T, DO and
    UIA. ``uncontrolled`` (a Scenario) adds its water profiles in grey, the water without
    control. The legend sits under the panels, off the data. Call ``fishlib.style.use()``
    first for the book's fonts and line styles.

    Examples
    --------
    >>> from fishlib import case, simulate
    >>> from fishlib.controllers import PID, BangBang
    >>> sc = case(1)
    >>> month = sc.replace(T=sc.T[:30], DO=sc.DO[:30], UIA=sc.UIA[:30], reference=sc.reference[:30])
    >>> results = {"Bang-bang": simulate(month, BangBang()), "PID": simulate(month, PID())}
    >>> fig = closed_loop_grid(results, water=True, uncontrolled=month)
    >>> len(fig.axes), sum(a.get_visible() for a in fig.axes)  # 2 x 3 grid, five panels used
    (6, 5)
    >>> [t.get_text() for t in fig.legends[0].get_texts()]
    ['Reference', 'Bang-bang', 'PID', 'uncontrolled']
    >>> plt.close(fig)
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
