"""Every figure of the book: they only read results and tables, never re-run anything.

A chapter's figure cell is one call of a function here; the data it needs (a
:class:`~fishlib.simulate.Result`, a study table, a calibration) is computed by the other
fishlib modules and passed in. The panels of a season (weight against the reference, the
ration, the fish alive, the water) are drawn by :func:`trajectory_line`,
:func:`reference_line` and :func:`label_panel`, with the labels and units of :data:`LABELS`,
in every figure and in the explorer's (:class:`fishlib.explorer.ExplorerFigure`). Sizes and
fonts come from the current matplotlib style: call ``fishlib.style.use()`` first.
"""
from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.ticker import FormatStrFormatter, FuncFormatter, NullFormatter

from .checks import check_bool, check_choice, check_instance, check_int, check_pair, check_real

#: The x label of every season's panel.
DAY = "Day"
#: The y label of each trajectory column (:attr:`fishlib.simulate.Result.trajectory`).
LABELS = {"weight_g": "Mean weight [g]", "f": "Relative feeding f", "alive": "Fish alive",
          "T": "Temperature [°C]", "DO": "Dissolved oxygen [mg/L]", "UIA": "Unionized ammonia [mg/L]"}
#: Columns drawn as steps: a day's ration (and the stock) holds until the next morning.
STEPS = ("f", "alive")
#: The y range of the ration's panel: f lies in [0.1, 1].
F_LIMITS = (0.0, 1.08)
#: The measured reference: its legend label and its line (grey, short dashes, off the cycle).
REFERENCE_LABEL = "Reference (measured)"
REFERENCE_STYLE = {"color": "0.4", "ls": (0, (2, 2)), "lw": 1.5}


def label_panel(ax, column: str) -> None:
    """Label ``ax`` as the panel of trajectory ``column`` (:data:`LABELS`; the ration's y range too).

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        The panel drawn on.
    column : str
        The trajectory column the panel shows (:data:`LABELS`).

    Examples
    --------
    >>> import matplotlib.figure
    >>> ax = matplotlib.figure.Figure().subplots()
    >>> label_panel(ax, "f")
    >>> ax.get_xlabel(), ax.get_ylabel(), tuple(map(float, ax.get_ylim()))
    ('Day', 'Relative feeding f', (0.0, 1.08))
    """
    _axes("ax", ax)
    check_choice("column", column, tuple(LABELS))
    ax.set(xlabel=DAY, ylabel=LABELS[column])
    if column == "f":
        ax.set_ylim(*F_LIMITS)


def trajectory_line(ax, column: str, trajectory=None, **kw):
    """One season's ``column`` against the day on ``ax`` (steps for :data:`STEPS`); returns the line.

    ``trajectory`` is a :attr:`Result.trajectory <fishlib.simulate.Result.trajectory>` (None:
    an empty line, whose data :meth:`~matplotlib.lines.Line2D.set_data` fills later, as the
    explorer does); ``kw`` go to :meth:`~matplotlib.axes.Axes.plot`.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        The panel drawn on.
    column : str
        The trajectory column drawn.
    trajectory : pandas.DataFrame, optional
        A season's trajectory; None: an empty line to fill later.
    **kw
        Keywords of :meth:`matplotlib.axes.Axes.plot`.

    Examples
    --------
    >>> import matplotlib.figure, pandas as pd
    >>> ax = matplotlib.figure.Figure().subplots()
    >>> line = trajectory_line(ax, "f", pd.DataFrame({"day": [1, 2], "f": [1.0, 0.1]}))
    >>> line.get_drawstyle(), line.get_ydata().tolist()
    ('steps-post', [1.0, 0.1])
    """
    _axes("ax", ax)
    check_choice("column", column, tuple(LABELS))
    if trajectory is not None:
        _frame("trajectory", trajectory, ("day", column))
    x, y = ([], []) if trajectory is None else (trajectory["day"], trajectory[column])
    try:
        return ax.plot(x, y, drawstyle="steps-post" if column in STEPS else "default", **kw)[0]
    except AttributeError as exc:   # matplotlib's "Line2D.set() got an unexpected keyword argument 'x'"
        if "unexpected keyword" not in str(exc):
            raise
        raise TypeError(f"trajectory_line: kw must be Line2D properties: {exc}") from None


def reference_line(ax, trajectory=None, label: str = REFERENCE_LABEL):
    """The measured reference of ``trajectory`` (its ``reference_g``) in :data:`REFERENCE_STYLE`.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        The panel drawn on.
    trajectory : pandas.DataFrame, optional
        A :attr:`Result.trajectory <fishlib.simulate.Result.trajectory>`.
    label : str
        The legend's label.

    Examples
    --------
    >>> import matplotlib.figure, pandas as pd
    >>> ax = matplotlib.figure.Figure().subplots()
    >>> reference_line(ax, pd.DataFrame({"day": [1, 2], "reference_g": [6.0, 7.0]})).get_label()
    'Reference (measured)'
    """
    _axes("ax", ax)
    _text("label", label)
    if trajectory is not None:
        _frame("trajectory", trajectory, ("day", "reference_g"))
    x, y = ([], []) if trajectory is None else (trajectory["day"], trajectory["reference_g"])
    return ax.plot(x, y, label=label, **REFERENCE_STYLE)[0]


# --- argument checks shared by the figure functions: a clear ValueError naming the argument ---------

def _frame(name: str, df, columns=()):
    """``df`` if it is a DataFrame holding ``columns``, else ValueError naming ``name``."""
    import pandas as pd

    check_instance(name, df, pd.DataFrame, "a DataFrame")
    missing = [c for c in columns if c not in df.columns]
    if missing:
        raise ValueError(f"{name} must have the columns {list(columns)}, missing {missing}")
    return df


def _values(name: str, values, n: int | None = None, min_size: int = 1, lo: float = -np.inf,
            partner: str = "", allow_nan: bool = False) -> np.ndarray:
    """``values`` as a 1-D array of finite numbers (``n`` of them if given, as many as ``partner``; each >= ``lo``).

    ``allow_nan``: NaN marks a gap (an unvisited state's greedy level), drawn as none."""
    try:
        arr = np.asarray(values, dtype=float)
    except (TypeError, ValueError):
        arr = None
    if arr is None or arr.ndim != 1 or isinstance(values, str) or arr.size < min_size:
        raise ValueError(f"{name} must be a 1-D sequence of at least {min_size} numbers, got {values!r:.80}")
    if n is not None and arr.size != n:
        raise ValueError(f"{name} must have {n} values (one per {partner}), got {arr.size}")
    known = arr[~np.isnan(arr)] if allow_nan else arr
    if not np.isfinite(known).all() or (known < lo).any():
        raise ValueError(f"{name} must be finite numbers >= {lo:g}{' or NaN' if allow_nan else ''}, got {values!r:.80}")
    return arr


def _mapping(name: str, d, cls=None, what: str = "") -> dict:
    """``d`` if it is a non-empty dict whose values are instances of ``cls`` (any if None), else ValueError."""
    if not (isinstance(d, dict) and d and (cls is None or all(isinstance(v, cls) for v in d.values()))):
        what = what or getattr(cls, "__name__", "value")
        raise ValueError(f"{name} must be a non-empty dict of label -> {what}, got {d!r:.80}")
    return d


def _result(name: str, r):
    from .simulate import Result

    return check_instance(name, r, Result, "a fishlib Result")


def _results(name: str, results) -> dict:
    """One Result as {its controller: it}, or a non-empty dict of label -> Result."""
    from .simulate import Result

    if isinstance(results, Result):
        return {results.controller: results}
    return _mapping(name, results, Result, "Result")


def _text(name: str, value, optional: bool = False):
    """A label: any string (or None if ``optional``), else ValueError."""
    if not (isinstance(value, str) or (optional and value is None)):
        raise ValueError(f"{name} must be a string{' or None' if optional else ''}, got {value!r}")
    return value


def _names(name: str, values, among, optional: bool = True):
    """None (if ``optional``) or a list/tuple of strings, each one of ``among`` (any if None), else ValueError."""
    if values is None and optional:
        return values
    if not (isinstance(values, (list, tuple)) and values and all(isinstance(v, str) for v in values)):
        raise ValueError(f"{name} must be a non-empty list or tuple of names, got {values!r:.80}")
    if among is None:
        return values
    among = list(among)
    unknown = [v for v in values if v not in among]
    if unknown:
        raise ValueError(f"{name} must be among {among}, unknown {unknown}")
    return values


def _axes(name: str, ax):
    from matplotlib.axes import Axes

    return check_instance(name, ax, Axes, "a matplotlib Axes")


def _cell(name: str, cell, keys=("food_g", "rmse_pct")):
    """A season's summary (dict or Series) with finite ``keys``; other keys are ignored."""
    import pandas as pd

    if not isinstance(cell, (dict, pd.Series)) or any(k not in cell for k in keys):
        raise ValueError(f"{name} must be a dict or Series with the keys {list(keys)}, got {cell!r:.80}")
    for k in keys:
        check_real(f"{name}[{k!r}]", cell[k])
    return cell


def _like(line, lw: float = 1.2, **kw) -> dict:
    """Keywords that draw a companion panel's line in ``line``'s colour and dashes."""
    return {"color": line.get_color(), "ls": line.get_linestyle(), "lw": lw, **kw}


def controllers_bars(tables: dict, case: str = "Case 3", n_fish: int = 10, controllers=None):
    """RMSE and food of each controller in one run, one bar per table set (two panels).

    ``tables`` maps a label (e.g. "paper", "reproduction", "calibrated") to a table with the
    columns case, controller, n_fish, rmse_pct, food_g (Tables 2 and 3 concatenated).
    Bars are hatched as well as coloured, so the sets stay apart in grey print; the legend
    sits above the panels, off the data.

    Parameters
    ----------
    tables : dict
        Label -> table (case, controller, n_fish, rmse_pct, food_g).
    case : str
        The case shown.
    n_fish : int
        The stock shown.
    controllers : sequence of str, optional
        The controllers, in order; None: all in the first table.

    Examples
    --------
    >>> import pandas as pd
    >>> from fishlib.results import paper_table
    >>> fig = controllers_bars({"paper": pd.concat([paper_table(2), paper_table(3)])})
    >>> [t.get_text() for t in fig.axes[0].get_xticklabels()], len(fig.axes[0].patches)
    (['Bang-bang', 'PID', 'MPC1', 'Q-learning', 'MPC2'], 5)
    >>> plt.close(fig)
    """
    import pandas as pd

    _mapping("tables", tables, pd.DataFrame, "DataFrame")
    for label, t in tables.items():
        _frame(f"tables[{label!r}]", t, ("case", "controller", "n_fish", "rmse_pct", "food_g"))
    cases = list(dict.fromkeys(c for t in tables.values() for c in t["case"]))
    check_choice("case", case, cases)
    n_fish = check_int("n_fish", n_fish, 1)
    if not any(((t["case"] == case) & (t["n_fish"] == n_fish)).any() for t in tables.values()):
        raise ValueError(f"n_fish must be a fish count of {case!r} in tables, got {n_fish}")
    first = next(iter(tables.values()))
    _names("controllers", controllers, dict.fromkeys(c for t in tables.values() for c in t["controller"]))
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

    Sized for the book's column (7.5 in) and drawn with the current matplotlib style (call
    ``fishlib.style.use()`` first). The legend sits under the panels, off the data.

    Parameters
    ----------
    results : Result or dict
        One season, or label -> Result, drawn on the same axes.
    title : str, optional
        The figure's title: any text.
    styles : dict, optional
        Label -> extra ``plot`` keywords (to draw coinciding curves with distinct dashes, say;
        ``alpha``, ``lw`` and ``zorder`` also apply to the ration's step curve, to keep a
        chattering curve from hiding the others).

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> import fishlib as fl
    >>> r = fl.simulate(fl.case(1), fl.controllers.BangBang())
    >>> fig = tracking_and_feeding(r)
    >>> [ax.get_ylabel() for ax in fig.axes]
    ['Mean weight [g]', 'Relative feeding f']
    >>> plt.close(fig)
    """
    results = _results("results", results)
    _text("title", title, optional=True)
    if styles is not None:
        _mapping("styles", styles, dict, "dict of plot keywords")
    styles = styles or {}
    fig, ax = plt.subplots(1, 2, figsize=(7.5, 3.4))
    reference_line(ax[0], next(iter(results.values())).trajectory)
    for label, r in results.items():
        kw = styles.get(label, {})
        line = trajectory_line(ax[0], "weight_g", r.trajectory, label=label, **kw)
        trajectory_line(ax[1], "f", r.trajectory, label=label,
                        **_like(line, lw=kw.get("lw", 1.2), alpha=kw.get("alpha"), zorder=kw.get("zorder")))
    label_panel(ax[0], "weight_g")
    label_panel(ax[1], "f")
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

    Parameters
    ----------
    variants : dict
        Label -> Result (:func:`fishlib.intuition.p_only_pi_pid`).
    terms : pandas.DataFrame
        The PID's terms (:func:`fishlib.intuition.pid_terms`).

    Examples
    --------
    >>> from fishlib import case
    >>> from fishlib.intuition import p_only_pi_pid, pid_terms
    >>> sc = case(1)
    >>> month = sc.first_days(30)
    >>> variants = p_only_pi_pid(month)
    >>> fig = pid_intuition(variants, pid_terms(variants["PID"]))
    >>> [a.get_title() for a in fig.axes[:3]]
    ['Tracking error', 'Ration fed', "The PID's three terms"]
    >>> plt.close(fig)
    """
    from .simulate import Result

    _mapping("variants", variants, Result, "Result")
    _frame("terms", terms, ("day", "P", "I", "D"))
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

    Parameters
    ----------
    plans : list
        The mornings' plans (:func:`fishlib.intuition.receding_horizon`).
    result : Result
        The season they belong to.
    window : int
        Days shown (>= 1).

    Examples
    --------
    >>> from fishlib import case
    >>> from fishlib.intuition import receding_horizon as plans_of
    >>> sc = case(1)
    >>> sc = sc.first_days(20)
    >>> fig = receding_horizon(*plans_of(sc, day=10))
    >>> [a.get_title() for a in fig.axes]
    ['Tracking error: measured and predicted', 'Rations: planned and applied']
    >>> plt.close(fig)
    """
    from matplotlib.ticker import MaxNLocator

    _frame("plans", plans, ("morning", "day", "f", "weight_pred_g", "reference_g", "applied"))
    _result("result", result)
    window = check_int("window", window, 1)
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
    the 5th and 95th percentiles, no outlier marks); ``controllers`` absent from a setting are
    skipped. Only reads the table. The figure is the
    style's width (``figure.figsize``, 7.5 in in the book) at the style's dpi, at most
    ``ncols`` settings a row (more settings wrap onto further rows of metric blocks), with
    the style's fonts, so its text stays readable where the book shows it.

    Parameters
    ----------
    df : pandas.DataFrame
        One distribution's rows of a study table.
    metrics : sequence of str
        One row of panels per metric.
    settings : sequence of str, optional
        The settings (columns), in order; None: all.
    controllers : sequence of str, optional
        The controllers, in order; None: all.
    labels : dict, optional
        Metric -> axis label.
    ncols : int
        Panels a row (>= 1).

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
    ncols = check_int("ncols", ncols, 1, 3)
    _frame("df", df, ("setting", "controller"))
    _names("metrics", metrics, df.columns, optional=False)
    _names("settings", settings, dict.fromkeys(df["setting"]))
    _names("controllers", controllers, None)     # a study-wide list: the absent ones are skipped
    if labels is not None:
        _mapping("labels", labels, str, "str")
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
    line at zero. ``label`` is the x label: any text (default: ``metric``). The figure is the style's width at the style's dpi and fonts.

    Parameters
    ----------
    pdiff : pandas.DataFrame
        Paired differences (:func:`fishlib.robustness.paired_differences`).
    metric : str
        The metric shown.
    settings : sequence of str, optional
        The settings (panels), in order; None: all.
    label : str, optional
        The x label; None: ``metric``.
    ncols : int
        Panels a row (>= 1).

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
    ncols = check_int("ncols", ncols, 1, 3)
    _frame("pdiff", pdiff, ("metric", "setting", "controller", "mean_diff", "ci_lo", "ci_hi"))
    check_choice("metric", metric, tuple(dict.fromkeys(pdiff["metric"])))
    _text("label", label, optional=True)
    _names("settings", settings, dict.fromkeys(pdiff.loc[pdiff["metric"] == metric, "setting"]))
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
    """A season's panels at most ``ncols`` a row: weight and reference, ration and, with ``water``, T, DO, UIA.

    Parameters
    ----------
    results : Result or dict
        One season, or label -> Result, drawn on the same axes.
    water : bool
        Add the temperature, dissolved oxygen and unionized ammonia panels.
    uncontrolled : Scenario, optional
        Its water profiles are drawn in grey: the water without control.
    ncols : int
        Panels a row, 1 to 3. The legend sits under the panels, off the data.
    title : str, optional
        The figure's title: any text.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> import fishlib as fl
    >>> sc = fl.case(3)
    >>> r = fl.simulate(sc, fl.controllers.BangBang())
    >>> fig = closed_loop_grid(r, water=True, uncontrolled=sc)
    >>> [ax.get_ylabel() for ax in fig.axes if ax.get_visible()][-1]
    'Unionized ammonia [mg/L]'
    >>> plt.close(fig)
    """
    from .scenarios import Scenario

    results = _results("results", results)
    ncols = check_int("ncols", ncols, 1, 3)
    water = check_bool("water", water)
    if uncontrolled is not None:
        check_instance("uncontrolled", uncontrolled, Scenario, "a Scenario or None")
    _text("title", title, optional=True)
    names = ["weight_g", "f"] + (["T", "DO", "UIA"] if water else [])
    nrows = -(-len(names) // ncols)
    width = plt.rcParams["figure.figsize"][0]
    fig, axes = plt.subplots(nrows, ncols, figsize=(width, 2.6 * nrows + 0.5), squeeze=False)
    ax = dict(zip(names, axes.flat))
    for extra in axes.flat[len(names):]:
        extra.set_visible(False)
    reference_line(ax["weight_g"], next(iter(results.values())).trajectory)
    for label, r in results.items():
        line = trajectory_line(ax["weight_g"], "weight_g", r.trajectory, label=label)
        for col in names[1:]:
            trajectory_line(ax[col], col, r.trajectory, **_like(line))
    if water and uncontrolled is not None:
        for col in ("T", "DO", "UIA"):
            ax[col].plot(uncontrolled.days, getattr(uncontrolled, col), color="0.6", lw=0.8, ls="-", zorder=0,
                         label="uncontrolled" if col == "T" else None)
    for col, a in ax.items():
        label_panel(a, col)
    handles, labs = [], []
    for a in ax.values():
        h, lab = a.get_legend_handles_labels()
        handles += h
        labs += lab
    fig.legend(handles, labs, loc="outside lower center", ncols=min(len(labs), 4))
    if title:
        fig.suptitle(title)
    return fig


# --- the chapters' own figures (one function per figure; the data is computed elsewhere) -------

#: The water factors of the model: (input, function name in fishlib.model, range drawn,
#: axis label, factor label, the Params that bound it), one owner for both factor figures.
WATER_FACTORS = (
    ("T", "tau", (20.0, 44.0), "Temperature T [°C]", r"$\tau(T)$", ("T_min", "T_opt", "T_max")),
    ("DO", "sigma", (0.0, 2.0), "Dissolved oxygen DO [mg/L]", r"$\sigma(DO)$", ("DO_min", "DO_crit")),
    ("UIA", "v", (0.0, 1.6), "UIA [mg/L]", r"$v(UIA)$", ("UIA_crit", "UIA_max")),
)


def _factor_curve(ax, which: int, params, n: int, **line):
    """Draw one of :data:`WATER_FACTORS` (its index ``which``) with ``params`` on ``ax``."""
    from . import model

    _, fn, (lo, hi), xlabel, ylabel, _ = WATER_FACTORS[which]
    x = np.linspace(lo, hi, n)
    ax.plot(x, getattr(model, fn)(x, params), **line)
    ax.set(xlabel=xlabel, ylabel=ylabel)
    return x


def _points(n) -> int:
    return check_int("n", n, 2, 100_000)


def _params_dict(params) -> dict:
    from .params import Params

    if not (isinstance(params, dict) and params and all(isinstance(p, Params) for p in params.values())):
        raise ValueError(f"params must be a non-empty dict of label -> fishlib Params, got {params!r:.80}")
    return params


def growth_factors(params: dict, n: int = 400):
    """The model's environmental factors: τ(T), σ(DO), v(UIA) and the ammonia mortality k₁(UIA).

    Four panels, two a row. ``params`` maps a label to a :class:`~fishlib.params.Params`:
    each one's τ(T) is drawn (their optimal temperatures differ), the other three panels use
    the first. The curves are :mod:`fishlib.model`'s functions on ``n`` points
    (:data:`WATER_FACTORS`, as :func:`factor_limits` draws them).

    Parameters
    ----------
    params : dict
        Label -> Params, e.g. ``{"paper": Params(), "Cases": Params.for_cases()}``.
    n : int
        Points per curve.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> import fishlib as fl
    >>> fig = growth_factors({"paper": fl.Params(), "Cases": fl.Params.for_cases()}, n=20)
    >>> len(fig.axes), len(fig.axes[0].lines)
    (4, 2)
    >>> plt.close(fig)
    """
    from . import model

    params = _params_dict(params)
    n = _points(n)
    first = next(iter(params.values()))
    fig, axes = plt.subplots(2, 2, figsize=(7.5, 5.2))
    ax = axes[0, 0]
    for who, p in params.items():
        _factor_curve(ax, 0, p, n, label=f"$T_{{opt}}$ = {p.T_opt:g} °C ({who})")
    ax.set(title="Temperature factor", ylim=(-0.05, 1.6), yticks=np.linspace(0, 1, 6))
    ax.legend(loc="upper center")  # above the plateau, off the curves
    _factor_curve(axes[0, 1], 1, first, n)
    axes[0, 1].set(title="Oxygen factor")
    uia = _factor_curve(axes[1, 0], 2, first, n)
    axes[1, 0].set(title="Ammonia factor (feeding)")
    axes[1, 1].plot(uia, model.mortality(uia, first))
    axes[1, 1].set(xlabel=axes[1, 0].get_xlabel(), ylabel=r"$k_1$ [% of fish per day]", title="Ammonia mortality")
    return fig


def factor_limits(params, n: int = 400):
    """τ(T), σ(DO) and v(UIA) side by side, each with its limits dashed (the sensitivity chapter).

    The curves and labels of :data:`WATER_FACTORS`, as :func:`growth_factors` draws them.

    Parameters
    ----------
    params : Params
        Its T_min, T_opt, T_max, DO_min, DO_crit, UIA_crit and UIA_max are marked.
    n : int
        Points per curve.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> import fishlib as fl
    >>> fig = factor_limits(fl.Params(), n=20)
    >>> [len(ax.lines) for ax in fig.axes]  # each curve and its limits
    [4, 3, 3]
    >>> plt.close(fig)
    """
    from .params import Params

    if not isinstance(params, Params):
        raise ValueError(f"params must be a fishlib Params, got {type(params).__name__}")
    n = _points(n)
    fig, ax = plt.subplots(1, 3, figsize=(7.5, 2.8), sharey=True)
    for k, a in enumerate(ax):
        _factor_curve(a, k, params, n)
        for name in WATER_FACTORS[k][5]:
            a.axvline(getattr(params, name), color="0.5", lw=0.8, ls="--")
        a.set(title=a.get_ylabel(), ylabel="factor" if k == 0 else "")
    return fig


def case_water(cases: dict, params):
    """The Cases' water: temperature and oxygen (the same in every Case), and each Case's UIA.

    Parameters
    ----------
    cases : dict
        Case number -> :class:`~fishlib.scenarios.Scenario`; T and DO are read from the first.
    params : Params
        Its T_opt, DO_crit and UIA_crit are drawn dashed.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> import fishlib as fl
    >>> fig = case_water({k: fl.case(k) for k in (1, 2, 3)}, fl.Params.for_cases())
    >>> [line.get_label() for line in fig.axes[2].get_legend().get_lines()]
    ['Case 1', 'Case 2', 'Case 3']
    >>> plt.close(fig)
    """
    from .params import Params
    from .scenarios import Scenario

    _mapping("cases", cases, Scenario, "Scenario")
    check_instance("params", params, Params, "a fishlib Params")
    first = next(iter(cases.values()))
    fig, axes = plt.subplots(1, 3, figsize=(7.5, 3.0))
    axes[0].plot(first.days, first.T, color="k", ls="-")
    axes[0].axhline(params.T_opt, color="0.5", lw=1, ls="--")
    axes[0].set(xlabel=DAY, ylabel="T [°C]", title="Temperature")
    axes[1].plot(first.days, first.DO, color="k", ls="-")
    axes[1].axhline(params.DO_crit, color="0.5", lw=1, ls="--")
    axes[1].set(xlabel=DAY, ylabel="DO [mg/L]", title="Oxygen")
    for k, sc in cases.items():
        axes[2].plot(sc.days, sc.UIA, label=sc.name, zorder=4 - k)
    axes[2].axhline(params.UIA_crit, color="0.5", lw=1, ls="--")
    axes[2].set(xlabel=DAY, ylabel="UIA [mg/L]", title="Ammonia", yscale="log", ylim=(0.01, 2))
    ticks = [0.02, 0.05, 0.1, 0.2, 0.5, 1]
    axes[2].set_yticks(ticks, labels=[f"{t:g}" for t in ticks])
    axes[2].yaxis.set_minor_formatter(plt.NullFormatter())
    axes[2].legend(loc="upper right")
    return fig


def reference_growth(reference, measured):
    """The reference trajectory (interpolated, with its ± one SD band) over the measured means.

    Parameters
    ----------
    reference : DataFrame
        Columns day, weight_g, std_g (:func:`fishlib.data.load_reference`).
    measured : DataFrame
        Columns day, mean_weight_g, std_weight_g: the weighings.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> import pandas as pd
    >>> ref = pd.DataFrame({"day": [0, 1, 2], "weight_g": [6.0, 7.0, 8.0], "std_g": [1.0, 1.0, 1.0]})
    >>> fig = reference_growth(ref, pd.DataFrame({"day": [0, 2], "mean_weight_g": [6.0, 8.0],
    ...                                           "std_weight_g": [1.0, 1.0]}))
    >>> fig.axes[0].lines[0].get_ydata().tolist()
    [6.0, 7.0, 8.0]
    >>> plt.close(fig)
    """
    _frame("reference", reference, ("day", "weight_g", "std_g"))
    _frame("measured", measured, ("day", "mean_weight_g", "std_weight_g"))
    fig, ax = plt.subplots(figsize=(7.5, 3.4))
    ax.fill_between(reference.day, reference.weight_g - reference.std_g, reference.weight_g + reference.std_g,
                    color="0.85", label="± one standard deviation (interpolated)")
    ax.plot(reference.day, reference.weight_g, label="Reference (linear interpolation)")
    ax.errorbar(measured.day, measured.mean_weight_g, yerr=measured.std_weight_g, fmt="o", ls="none", capsize=3,
                color="k", label="Measured mean ± std (Dampin et al. 2012)")
    ax.set(xlabel=DAY, ylabel=LABELS["weight_g"])
    ax.legend(loc="upper left")
    return fig


def one_at_a_time(runs: dict, maximum: str = "Maximum case", inputs=("f", "T", "DO", "UIA")):
    """The sensitivity study's seasons: each varying input (left) and the total weight it grows (right).

    Parameters
    ----------
    runs : dict
        Name -> (inputs, mean weight, alive), from :func:`fishlib.studies.sensitivity_runs`;
        the inputs map each of ``inputs`` to its daily values.
    maximum : str
        The run drawn dashed in every growth panel, for comparison.
    inputs : sequence of str
        One row per input ``k``, from the run named ``"Time-varying k"``.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> import numpy as np
    >>> flat = {k: np.ones(336) for k in ("f", "T", "DO", "UIA")}
    >>> runs = {name: (flat, np.linspace(6, 500, 337), np.full(337, 10))
    ...         for name in ("Maximum case", "Time-varying f", "Time-varying T", "Time-varying DO", "Time-varying UIA")}
    >>> fig = one_at_a_time(runs)
    >>> len(fig.axes), fig.axes[7].get_title()
    (8, 'Time-varying UIA: growth')
    >>> plt.close(fig)
    """
    _mapping("runs", runs, tuple, "(inputs, mean weight, alive)")
    if not isinstance(inputs, (list, tuple)) or not inputs or not all(isinstance(k, str) for k in inputs):
        raise ValueError(f"inputs must be a non-empty sequence of input names, got {inputs!r:.80}")
    check_choice("maximum", maximum, tuple(runs))
    for key in inputs:
        check_choice(f"inputs (run 'Time-varying {key}')", f"Time-varying {key}", tuple(runs))
    for name, run in runs.items():
        if not (len(run) == 3 and isinstance(run[0], dict)):
            raise ValueError(f"runs[{name!r}] must be (inputs dict, mean weight, alive), got {run!r:.80}")
        w = _values(f"runs[{name!r}] mean weight", run[1])
        _values(f"runs[{name!r}] alive", run[2], n=w.size, partner="day of the mean weight")
    units = {"f": "f [-]", "T": "T [°C]", "DO": "DO [mg/L]", "UIA": "UIA [mg/L]"}
    _, wmax, amax = runs[maximum]
    fig, ax = plt.subplots(len(inputs), 2, figsize=(7.5, 2.0 * len(inputs)), sharex=True, squeeze=False)
    for i, key in enumerate(inputs):
        name = f"Time-varying {key}"
        u, w, alive = runs[name]
        ax[i, 0].plot(np.arange(1, len(u[key]) + 1), u[key], color="C0", ls="-")
        ax[i, 0].set(ylabel=units.get(key, key), title=name)
        ax[i, 1].plot(w * alive, color="C1", ls="-", label="this season")
        ax[i, 1].plot(wmax * amax, color="k", ls="--", label="maximum case")
        ax[i, 1].set(yscale="log", ylabel="total weight [g]", title=f"{name}: growth")
    ax[-1, 0].set_xlabel(DAY)
    ax[-1, 1].set_xlabel(DAY)
    fig.legend(*ax[0, 1].get_legend_handles_labels(), loc="outside upper right", ncol=2)
    return fig


def population_check(runs):
    """The population model beside the individual one: total weight, mean weight and fish alive.

    Parameters
    ----------
    runs : DataFrame
        :func:`fishlib.studies.validation_runs`: columns day, model ("population" or
        "individual"), population, mean_g, total_g, alive.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> import pandas as pd
    >>> runs = pd.DataFrame({"day": [0, 1] * 2, "model": ["individual"] * 2 + ["population"] * 2,
    ...                      "population": [1, 1, 10, 10], "mean_g": [6.0, 7.0, 6.0, 7.0],
    ...                      "total_g": [6.0, 7.0, 60.0, 70.0], "alive": [1, 1, 10, 10]})
    >>> fig = population_check(runs)
    >>> fig.axes[0].lines[1].get_ydata().tolist(), fig.axes[2].get_ylabel()
    ([60.0, 70.0], 'Fish alive')
    >>> plt.close(fig)
    """
    _frame("runs", runs, ("day", "model", "population", "mean_g", "total_g", "alive"))
    fig, axes = plt.subplots(1, 3, figsize=(7.5, 3.2))
    ind = runs[runs.model == "individual"]
    for ax, col in zip(axes[:2], ("total_g", "mean_g")):
        ax.plot(ind.day, ind[col], color="0.55", lw=4, zorder=1, label="Individual model (Yang 1998)")
    for n, g in runs[runs.model == "population"].groupby("population"):
        line, = axes[0].plot(g.day, g.total_g, label=f"{n} fish")
        axes[1].plot(g.day, g.mean_g, color=line.get_color(), ls=line.get_linestyle())
        axes[2].plot(g.day, g.alive, color=line.get_color(), ls=line.get_linestyle())
    axes[0].set(xlabel=DAY, ylabel="Total weight [g]", yscale="log", title="Pond")
    axes[1].set(xlabel=DAY, ylabel=LABELS["weight_g"], yscale="log", title="Mean fish")
    axes[2].set(xlabel=DAY, ylabel=LABELS["alive"], yscale="log", title="Population")
    fig.legend(*axes[0].get_legend_handles_labels(), loc="outside lower center", ncol=3)
    return fig


def calibration_fit(days, mean, sd, calibrated, printed, residuals):
    """The calibrated season and the printed parameters' over the weighings (left); the residuals (right).

    Parameters
    ----------
    days, mean, sd : array_like
        The weighings: day, mean weight and its standard deviation.
    calibrated, printed : array_like
        Daily mean weights from day 0 of the calibrated model and of the printed parameters.
    residuals : array_like
        (model − measured) / SD at ``days[1:]`` (the stocking weight is not fitted).

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> fig = calibration_fit([0, 10], [6.0, 20.0], [0.5, 2.0], [6.0 + 1.4 * d for d in range(11)],
    ...                       [6.0 + d for d in range(11)], [0.3])
    >>> float(fig.axes[1].patches[0].get_height()), fig.axes[0].get_legend().get_texts()[0].get_text()
    (0.3, 'calibrated model')
    >>> plt.close(fig)
    """
    n = _values("days", days, min_size=2).size
    _values("mean", mean, n, partner="entry of days")
    _values("sd", sd, n, lo=0.0, partner="entry of days")
    _values("printed", printed, _values("calibrated", calibrated).size, partner="day of calibrated")
    _values("residuals", residuals, n - 1, partner="entry of days[1:]")
    days = np.asarray(days)
    fig, axes = plt.subplots(1, 2, figsize=(7.5, 3.2))
    axes[0].errorbar(days, mean, yerr=sd, fmt="ko", ls="none", capsize=3, label="measured mean ± SD")
    axes[0].plot(np.arange(len(calibrated)), calibrated, color="C0", ls="-", label="calibrated model")
    axes[0].plot(np.arange(len(printed)), printed, color="C1", ls="--", label="printed parameters")
    axes[0].set(xlabel=DAY, ylabel="Fish weight [g]", ylim=(0, 600))
    axes[0].legend(loc="upper left")
    axes[1].axhline(0, color="k", lw=0.8)
    axes[1].bar(days[1:], residuals, width=10, color="C0")
    axes[1].set(xlabel=DAY, ylabel="(model − measured) / SD")
    return fig


def _two_five(value, _pos=None) -> str:
    """A log axis's minor tick label: only at 2 and 5 times a power of ten."""
    mantissa = value / 10 ** np.floor(np.log10(value))
    return f"{value:g}" if np.isclose(mantissa, 2) or np.isclose(mantissa, 5) else ""


def joint_predictions(predictions, titles: dict | None = None):
    """Predicted against measured weight, one panel per dataset: the joint fit and left out of it.

    Parameters
    ----------
    predictions : pandas.DataFrame
        :func:`fishlib.joint_fit.dataset_predictions`: columns dataset, measured_g,
        predicted_g and fit ("joint fit" or "left out").
    titles : dict, optional
        Dataset -> panel title (default: the dataset's name).

    Returns
    -------
    matplotlib.figure.Figure
        Two columns of panels (a phone reads them stacked); log axes, the 1:1 line and a
        band of +-30 % (the leave-one-out floor).

    Examples
    --------
    >>> import pandas as pd
    >>> p = pd.DataFrame({"dataset": ["a", "a"], "measured_g": [5.0, 50.0], "predicted_g": [6.0, 45.0],
    ...                   "fit": ["joint fit", "left out"]})
    >>> fig = joint_predictions(p)
    >>> len(fig.axes), fig.axes[0].get_title()
    (1, 'a')
    >>> plt.close(fig)
    """
    df = _frame("predictions", predictions, ("dataset", "measured_g", "predicted_g", "fit"))
    titles = {} if titles is None else _mapping("titles", titles)
    datasets = list(dict.fromkeys(df["dataset"]))
    ncols = min(2, len(datasets))
    nrows = -(-len(datasets) // ncols)
    fig, axes = plt.subplots(nrows, ncols, figsize=(7.5, 3.0 * nrows), squeeze=False)
    styles = {"joint fit": dict(marker="o", color="C0", ls="none", label="joint fit"),
              "left out": dict(marker="^", mfc="none", color="C3", ls="none", label="left out (level refitted)")}
    for ax, d in zip(axes.flat, datasets):
        sub = df[df["dataset"] == d]
        lo = 0.7 * float(min(sub["measured_g"].min(), sub["predicted_g"].min()))
        hi = 1.4 * float(max(sub["measured_g"].max(), sub["predicted_g"].max()))
        x = np.array([lo, hi])
        ax.fill_between(x, 0.7 * x, 1.3 * x, color="0.9", label="±30 %")
        ax.plot(x, x, color="k", lw=0.8)
        for fit, st in styles.items():
            part = sub[sub["fit"] == fit]
            if len(part):
                ax.plot(part["measured_g"], part["predicted_g"], ms=4, **st)
        ax.set(xscale="log", yscale="log", xlim=(lo, hi), ylim=(lo, hi), title=titles.get(d, d),
               xlabel="Measured weight [g]", ylabel="Predicted weight [g]")
        for axis in (ax.xaxis, ax.yaxis):   # plain grams; within a decade, label 2 and 5 too
            axis.set_major_formatter(FormatStrFormatter("%g"))
            axis.set_minor_formatter(FuncFormatter(_two_five) if hi / lo < 12 else NullFormatter())
    for ax in list(axes.flat)[len(datasets):]:
        ax.set_visible(False)
    axes.flat[0].legend(loc="upper left", fontsize="small")
    return fig


def profile_likelihoods(profiles: dict, theta, cov, threshold: float, bootstrap):
    """Profile likelihoods of two parameters against the Gauss–Newton parabola, and the bootstrap cloud.

    Parameters
    ----------
    profiles : dict
        Parameter name -> DataFrame with columns value and delta (ΔRSS / s²), in the order
        of ``theta``; the first two are drawn.
    theta : array_like
        The estimates.
    cov : array_like
        Their Gauss–Newton covariance: the parabola is ((value − θ) / se)².
    threshold : float
        The 95 % level of ΔRSS / s² (χ²₁), drawn as a line.
    bootstrap : array_like
        Bootstrap estimates, one row per refit (rows with a NaN are dropped); columns 0 and 1
        are plotted against each other.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> import numpy as np, pandas as pd
    >>> prof = {n: pd.DataFrame({"value": [0.5, 1.0, 1.5], "delta": [4.0, 0.0, 4.0]}) for n in ("h", "k_min")}
    >>> fig = profile_likelihoods(prof, [1.0, 1.0], np.eye(2) * 0.0625, 3.84, np.ones((5, 2)))
    >>> fig.axes[0].lines[1].get_ydata().tolist(), fig.axes[2].get_xlabel()
    ([4.0, 0.0, 4.0], 'h (bootstrap)')
    >>> plt.close(fig)
    """
    import pandas as pd

    _mapping("profiles", profiles, pd.DataFrame, "DataFrame")
    if len(profiles) < 2:
        raise ValueError(f"profiles must hold at least two parameters, got {list(profiles)}")
    for name, p in profiles.items():
        _frame(f"profiles[{name!r}]", p, ("value", "delta"))
    k = _values("theta", theta, min_size=2).size
    c = _values("cov", np.ravel(cov) if not isinstance(cov, str) else cov, k * k)
    if np.shape(cov) != (k, k) or not (np.diag(c.reshape(k, k)) > 0).all():
        raise ValueError(f"cov must be a {k} x {k} covariance with a positive diagonal, got {cov!r:.80}")
    check_real("threshold", threshold, 0, lo_open=True)
    try:
        boot = np.asarray(bootstrap, float)
    except (TypeError, ValueError):
        boot = None
    if boot is None or isinstance(bootstrap, str) or boot.ndim != 2 or boot.shape[1] < 2:
        raise ValueError(f"bootstrap must be a 2-D array with at least two columns, got {bootstrap!r:.80}")
    names = list(profiles)[:2]
    theta, cov = np.asarray(theta, float), np.asarray(cov, float)
    fig, axes = plt.subplots(1, 3, figsize=(7.5, 2.8))
    for i, (ax, name) in enumerate(zip(axes, names)):
        p = profiles[name]
        se = np.sqrt(cov[i, i])
        ax.plot(p["value"], p["delta"], color="C0", ls="-", marker=".", label="profile")
        ax.plot(p["value"], ((p["value"] - theta[i]) / se) ** 2, color="C1", ls="--", label="Gauss–Newton")
        ax.axhline(threshold, color="k", lw=0.8)
        ax.set(xlabel=name, ylabel="Δ RSS / s²" if i == 0 else None)
    axes[0].legend(loc="upper center")
    boot = np.asarray(bootstrap, float)
    ok = boot[np.isfinite(boot).all(axis=1)]
    axes[2].plot(ok[:, 0], ok[:, 1], "k.", ms=4)
    axes[2].set(xlabel=f"{names[0]} (bootstrap)", ylabel=f"{names[1]} (bootstrap)")
    axes[2].ticklabel_format(axis="y", style="plain")
    return fig


def holdout_prediction(days, mean, sd, holdout: dict):
    """The hold-out check: the refit on the first weighings and its prediction of the last ones.

    Parameters
    ----------
    days, mean, sd : array_like
        All the weighings.
    holdout : dict
        ``days``, ``prediction`` (the refit's weight on those days) and ``last_fit_day``
        (the last weighing fitted), as :func:`fishlib.estimation.calibrate` stores it; its
        other keys are ignored.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> import numpy as np
    >>> ho = {"days": np.array([0, 10, 20]), "prediction": np.array([6.0, 9.0, 12.0]), "last_fit_day": 10}
    >>> fig = holdout_prediction([0, 10, 20], [6.0, 9.5, 13.0], [0.5, 1.0, 1.0], ho)
    >>> [line.get_ydata().tolist() for line in fig.axes[0].lines if line.get_label().startswith("prediction")]
    [[12.0]]
    >>> plt.close(fig)
    """
    n = _values("days", days).size
    _values("mean", mean, n, partner="entry of days")
    _values("sd", sd, n, lo=0.0, partner="entry of days")
    if not isinstance(holdout, dict) or any(k not in holdout for k in ("days", "prediction", "last_fit_day")):
        raise ValueError(f"holdout must be a dict with days, prediction and last_fit_day, got {holdout!r:.80}")
    m = _values("holdout['days']", holdout["days"]).size
    _values("holdout['prediction']", holdout["prediction"], m, partner="entry of holdout['days']")
    check_real("holdout['last_fit_day']", holdout["last_fit_day"])
    pred_days, pred = np.asarray(holdout["days"]), np.asarray(holdout["prediction"])
    last = holdout["last_fit_day"]
    inside = pred_days <= last
    fig, ax = plt.subplots(figsize=(7.5, 3.2))
    ax.errorbar(days, mean, yerr=sd, fmt="ko", ls="none", capsize=3, label="measured")
    hollow = dict(ls="none", ms=9, mfc="none", mew=1.5, zorder=3)
    ax.plot(pred_days[inside], pred[inside], color="C0", marker="s", label="fit (weeks 0–32)", **hollow)
    ax.plot(pred_days[~inside], pred[~inside], color="C1", marker="^", label="prediction (weeks 36–48)", **hollow)
    ax.axvline(last, color="k", lw=0.8, ls=":")
    ax.set(xlabel=DAY, ylabel="Fish weight [g]")
    ax.legend(loc="upper left")
    return fig


def lambda_sweep(sweep, bangbang: dict, paper_mpc1: dict, paper_bangbang: dict, lam_saving: float,
                 paper_lam: float = 0.002):
    """MPC¹'s food and RMSE along a sweep of its food weight λ, beside bang-bang and the paper.

    Parameters
    ----------
    sweep : DataFrame
        Columns lam, food_g, rmse_pct: one MPC¹ season per λ.
    bangbang : dict or Series
        Bang-bang's season (its ``summary``): food_g and rmse_pct, drawn as a line.
    paper_mpc1, paper_bangbang : dict or Series
        The paper's food_g and rmse_pct for MPC¹ (drawn at ``paper_lam``) and for bang-bang
        (rows of :func:`~fishlib.results.paper_table`). In all three, other keys are ignored.
    lam_saving : float
        The λ at which our MPC¹ saves as much food as the paper's, drawn as a vertical line.
    paper_lam : float
        The paper's λ.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> import pandas as pd
    >>> sweep = pd.DataFrame({"lam": [1e-4, 1e-3, 1e-2], "food_g": [3400.0, 3000.0, 2000.0],
    ...                       "rmse_pct": [15.0, 16.0, 30.0]})
    >>> cell = {"food_g": 3480.0, "rmse_pct": 16.0}
    >>> fig = lambda_sweep(sweep, cell, cell, cell, 2e-3)
    >>> fig.axes[1].lines[0].get_ydata().tolist(), fig.axes[0].get_xscale()
    ([15.0, 16.0, 30.0], 'log')
    >>> plt.close(fig)
    """
    _frame("sweep", sweep, ("lam", "food_g", "rmse_pct"))
    for name, cell in (("bangbang", bangbang), ("paper_mpc1", paper_mpc1), ("paper_bangbang", paper_bangbang)):
        _cell(name, cell)
    check_real("lam_saving", lam_saving, 0, lo_open=True)
    check_real("paper_lam", paper_lam, 0, lo_open=True)
    fig, ax = plt.subplots(1, 2, figsize=(7.5, 3.4), sharex=True)
    for a, col, label in ((ax[0], "food_g", "Food per fish [g]"), (ax[1], "rmse_pct", "RMSE [%]")):
        a.plot(sweep.lam, sweep[col], "o-", label="MPC¹ (ours), λ sweep")
        a.axhline(bangbang[col], color="k", ls="--", lw=1.2, label="Bang-bang (ours)")
        a.plot(paper_lam, paper_mpc1[col], "^", color="#D55E00", ms=8, ls="none",
               label=f"MPC¹ (paper), λ = {paper_lam:g}")
        a.axhline(paper_bangbang[col], color="#D55E00", ls=":", lw=1.2, label="Bang-bang (paper)")
        a.axvline(lam_saving, color="0.5", lw=1, ls="-.", label="λ of the paper's saving")
        a.set(xscale="log", xlabel="λ (log scale)", ylabel=label)
    h, lab = ax[0].get_legend_handles_labels()
    fig.legend(h, lab, loc="outside lower center", ncol=3, frameon=False)
    return fig


def error_grids(bounds: dict):
    """The cell boundaries of Q-learning's tracking-error grids, one row per grid.

    Parameters
    ----------
    bounds : dict
        Grid label -> its error boundaries (``Grid(kind=...).error_bounds``).

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> fig = error_grids({"uniform": [-0.5, 0.0, 0.5], "variable": [-0.5, -0.1, 0.0, 0.1, 0.5]})
    >>> [t.get_text() for t in fig.axes[0].get_yticklabels()]
    ['uniform', 'variable']
    >>> len(fig.axes[0].collections[1].get_segments())
    5
    >>> plt.close(fig)
    """
    from .checks import check_increasing

    _mapping("bounds", bounds)
    for label, b in bounds.items():
        check_increasing(f"bounds[{label!r}]", b, min_size=2)
    fig, ax = plt.subplots(figsize=(7.5, 0.6 + 0.6 * len(bounds)))
    for y, b in enumerate(bounds.values()):
        ax.vlines(b, y - 0.35, y + 0.35, lw=1, color="k")
    ax.set(yticks=range(len(bounds)), yticklabels=list(bounds), xlabel="relative tracking error e",
           ylim=(-0.6, len(bounds) - 0.4))
    ax.grid(False)
    return fig


def training_curves(histories: dict, title: str = "10 fish"):
    """Q-learning's training: the greedy season's return, RMSE and policy changes per round.

    Parameters
    ----------
    histories : dict
        Label -> a trained agent's ``history`` (columns episodes, greedy_return,
        greedy_rmse_pct, policy_error). Curves go from thick to thin, so a curve under
        another still shows.
    title : str
        The legend's title (the legend fills the fourth panel).

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> import pandas as pd
    >>> h = pd.DataFrame({"episodes": [256, 512], "greedy_return": [-3.0, -1.0], "greedy_rmse_pct": [20.0, 15.0],
    ...                   "policy_error": [30, 0]})
    >>> fig = training_curves({"Case 1": h})
    >>> fig.axes[1].lines[0].get_ydata().tolist(), fig.axes[2].get_ylabel()
    ([20.0, 15.0], 'Policy error [states]')
    >>> plt.close(fig)
    """
    import pandas as pd

    _mapping("histories", histories, pd.DataFrame, "DataFrame")
    for label, h in histories.items():
        _frame(f"histories[{label!r}]", h, ("episodes", "greedy_return", "greedy_rmse_pct", "policy_error"))
    _text("title", title)
    fig, axes = plt.subplots(2, 2, figsize=(7.5, 5.0))
    ax = axes.flat
    widths = np.linspace(3.2, 1.2, len(histories)) if len(histories) > 1 else [1.8]
    for (label, h), lw in zip(histories.items(), widths):
        ax[0].plot(h.episodes, h.greedy_return, lw=lw, label=label)
        ax[1].plot(h.episodes, h.greedy_rmse_pct, lw=lw, label=label)
        ax[2].plot(h.episodes, h.policy_error, lw=lw, label=label)
    ax[0].set(xlabel="Episodes", ylabel="Return (greedy season)")
    ax[1].set(xlabel="Episodes", ylabel="RMSE [%]")
    ax[2].set(xlabel="Episodes", ylabel="Policy error [states]")
    ax[3].axis("off")
    ax[3].legend(*ax[0].get_legend_handles_labels(), loc="center", title=title)
    return fig


def greedy_policies(policies: dict, xlim=(-0.5, 0.3)):
    """Greedy feeding level against the tracking error, one panel per agent (a step per grid cell).

    Parameters
    ----------
    policies : dict
        Panel title -> (error boundaries, one feeding level per cell; NaN for a cell the agent never
        visited, as `QLearning.greedy_policy` gives it, drawn as a gap).
    xlim : tuple
        The error range shown.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> fig = greedy_policies({"all alive": ([-0.5, 0.0, 0.3], [1.0, 0.1])})
    >>> float(fig.axes[0].patches[0].get_path().vertices[:, 1].max()), fig.axes[0].get_title()
    (1.0, 'all alive')
    >>> plt.close(fig)
    """
    _mapping("policies", policies, tuple, "(error boundaries, feeding levels)")
    for title, pol in policies.items():
        if len(pol) != 2:
            raise ValueError(f"policies[{title!r}] must be (error boundaries, feeding levels), got {pol!r:.80}")
        b = _values(f"policies[{title!r}] boundaries", pol[0], min_size=2)
        _values(f"policies[{title!r}] levels", pol[1], b.size - 1, partner="cell of the boundaries", allow_nan=True)
    check_pair("xlim", xlim)
    fig, ax = plt.subplots(1, len(policies), figsize=(7.5, 3.0), squeeze=False)
    for a, (title, (bounds, levels)) in zip(ax.flat, policies.items()):
        a.stairs(levels, bounds, baseline=None, lw=2)
        a.set(xlabel="tracking error e", ylabel="greedy feeding level f", title=title, xlim=xlim, ylim=(0, 1.1))
        a.axvline(0, color="grey", lw=0.8)
    return fig


def estimate_history(day, estimate, truth: float, ylabel: str = r"$\hat\theta$",
                     label: str = "estimated growth factor"):
    """An online estimate over the season against the plant's true value (dashed).

    Parameters
    ----------
    day, estimate : array_like
        The estimate each day (e.g. :attr:`fishlib.controllers.AdaptiveMPC1.theta_history`).
    truth : float
        The plant's value.
    ylabel, label : str
        The y label and the estimate's legend entry: any text.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> fig = estimate_history([1, 2, 3], [1.0, 0.9, 0.8], 0.8)
    >>> [list(map(float, line.get_ydata())) for line in fig.axes[0].lines]
    [[1.0, 0.9, 0.8], [0.8, 0.8]]
    >>> plt.close(fig)
    """
    _values("estimate", estimate, _values("day", day).size, partner="entry of day")
    check_real("truth", truth)
    _text("ylabel", ylabel)
    _text("label", label)
    fig, ax = plt.subplots(figsize=(7.5, 2.6))
    ax.plot(day, estimate, label=label)
    ax.axhline(truth, color="k", ls="--", lw=1, label="the plant's")
    ax.set(xlabel=DAY, ylabel=ylabel)
    ax.legend()
    return fig
