"""One matplotlib style for the whole book: readable text, clear lines, colour-blind-safe cycle.

Call :func:`use` once at the top of a chapter, after importing pyplot::

    import matplotlib.pyplot as plt
    import fishlib.style
    fishlib.style.use()

Why these numbers. The book's text column is 784 px wide at a 1400 px window
(sphinx-book-theme, measured in Chromium), and an image wider than the column is scaled
down to it. Text on a figure therefore shows at
``pt * dpi / 72 * min(1, displayed_px / figure_px)`` pixels. The default figure is
:data:`WIDTH_IN` = 7.5 in wide at :data:`DPI` = 100, i.e. 750 px (about 760 px once the
notebook's tight bounding box is applied), narrower than the column, so it shows at its own
size and the smallest text (:data:`SMALLEST_PT` = 9 pt: ticks, legends) is
9 * 100 / 72 = 12.5 px. Were the column narrower than the figure, the text would shrink to
``pt * displayed_px / (72 * width_in)`` (the dpi cancels); 9 px holds down to a 540 px
column. A wider figure shrinks its text: keep ``figsize`` widths at most :data:`WIDTH_IN`
and put at most three panels in a row.

The colour cycle is Okabe and Ito's (2008) palette, distinguishable with the common forms
of colour blindness, and every colour has its own line style, so curves stay apart in grey
print and where colours are hard to tell. Yellow, the weakest on white, comes last.

Under IPython (a notebook, the book build), :func:`use` also makes every figure's PNG carry
its smallest font size and its dpi as PNG text chunks (:data:`PNG_KEYS`). The book's site
check (``tools/check_site.py``) reads them back and computes the text height at the size
the browser shows the image; a figure without them is reported as unmeasured.
"""
from __future__ import annotations

import re
from contextlib import contextmanager

from cycler import cycler

#: Okabe-Ito colours, most distinct on white first (yellow last).
OKABE_ITO = {
    "blue": "#0072B2",
    "vermillion": "#D55E00",
    "bluish green": "#009E73",
    "reddish purple": "#CC79A7",
    "orange": "#E69F00",
    "sky blue": "#56B4E9",
    "black": "#000000",
    "yellow": "#F0E442",
}
COLORS = list(OKABE_ITO.values())
#: One line style per colour: solid, dashed, dash-dot, dotted, then custom dash patterns.
LINESTYLES = ["-", "--", "-.", ":", (0, (6, 1.5, 1, 1.5, 1, 1.5)), (0, (8, 2)), (0, (1, 3)), (0, (4, 1, 4, 4))]

WIDTH_IN = 7.5  #: default figure width (in): 750 px at DPI, narrower than the text column
DPI = 100
SMALLEST_PT = 9.0  #: smallest font size the style sets (tick labels, legends)
COLUMN_PX = 784  #: measured width of the book's text column at a 1400 px window
#: PNG text-chunk keywords :func:`png_metadata` writes (and tools/check_site.py reads).
PNG_KEYS = {"font_pt": "fishlib:smallest-font-pt", "dpi": "fishlib:dpi"}

RC = {
    "figure.figsize": (WIDTH_IN, 3.4),
    "figure.dpi": DPI,
    "savefig.dpi": "figure",
    "figure.facecolor": "white",
    "savefig.facecolor": "white",
    "figure.constrained_layout.use": True,
    "font.size": 10.0,
    "axes.titlesize": 11.0,
    "axes.labelsize": 10.0,
    "xtick.labelsize": SMALLEST_PT,
    "ytick.labelsize": SMALLEST_PT,
    "legend.fontsize": SMALLEST_PT,
    "legend.title_fontsize": SMALLEST_PT,
    "legend.framealpha": 0.9,
    "legend.loc": "best",
    "figure.titlesize": 11.0,
    "figure.labelsize": 10.0,
    "lines.linewidth": 1.8,
    "lines.markersize": 5.0,
    "axes.linewidth": 0.8,
    "axes.grid": True,
    "grid.alpha": 0.3,
    "grid.linewidth": 0.6,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "axes.prop_cycle": cycler(color=COLORS) + cycler(linestyle=LINESTYLES),
    "image.cmap": "viridis",
}


def use() -> None:
    """Apply the book's style to matplotlib's global settings (call once per chapter).

    Examples
    --------
    >>> import matplotlib as mpl
    >>> with mpl.rc_context():  # restores the settings afterwards
    ...     use()
    ...     mpl.rcParams["xtick.labelsize"], mpl.rcParams["axes.grid"]
    (9.0, True)
    """
    import matplotlib as mpl

    mpl.rcParams.update(RC)
    _tag_inline_pngs()


@contextmanager
def context():
    """The book's style inside a ``with`` block only (for tests and one-off figures).

    Examples
    --------
    >>> import matplotlib as mpl
    >>> with context():
    ...     inside = mpl.rcParams["legend.fontsize"], mpl.rcParams["axes.spines.top"]
    >>> inside
    (9.0, False)
    """
    import matplotlib as mpl

    with mpl.rc_context(RC):
        yield


def text_px(font_pt: float, dpi: float, figure_px: float, displayed_px: float) -> float:
    """Height in screen pixels of ``font_pt`` text on a ``figure_px``-wide image shown ``displayed_px`` wide.

    An image narrower than its column is shown at its own size, a wider one is scaled down.

    Examples
    --------
    >>> round(text_px(9, 100, 750, 730), 1)
    12.2
    """
    from .checks import check_real

    font_pt, dpi, figure_px, displayed_px = (check_real(name, value, 0.0, lo_open=True) for name, value in (
        ("font_pt", font_pt), ("dpi", dpi), ("figure_px", figure_px), ("displayed_px", displayed_px)))
    return font_pt * dpi / 72.0 * min(1.0, displayed_px / figure_px)


def _check_figure(fig) -> None:
    from matplotlib.figure import Figure

    if not isinstance(fig, Figure):
        raise TypeError(f"fig must be a matplotlib Figure, got {type(fig).__name__}")


def smallest_text_px(fig, displayed_px: float = COLUMN_PX) -> float:
    """Smallest visible text of a drawn figure, in screen pixels when shown ``displayed_px`` wide.

    Walks every visible, non-empty text artist (titles, labels, tick labels, legends,
    annotations). The figure is drawn first so that tick labels exist.

    Examples
    --------
    >>> import matplotlib.pyplot as plt
    >>> fig, ax = plt.subplots(figsize=(7.3, 3), dpi=100)  # 730 px wide
    >>> ax.tick_params(labelsize=9)
    >>> round(float(smallest_text_px(fig)), 1), round(float(smallest_text_px(fig, displayed_px=365)), 1)  # 9 pt, 100 dpi
    (12.5, 6.2)
    >>> plt.close(fig)
    """
    _check_figure(fig)
    fig.draw_without_rendering()  # lays out the tick labels of any figure, pyplot's or not
    width_px = fig.get_figwidth() * fig.dpi
    return text_px(_smallest_pt(fig), fig.dpi, width_px, displayed_px)


def _smallest_pt(fig) -> float:
    """Smallest font size (pt) of the visible, non-empty text artists of an already drawn figure."""
    from matplotlib.text import Text

    sizes = [t.get_fontsize() for t in fig.findobj(Text) if t.get_visible() and t.get_text().strip()]
    if not sizes:
        raise ValueError("fig has no visible text")
    return min(sizes)


def png_metadata(fig, dpi: float | None = None) -> dict[str, str]:
    """PNG text chunks naming ``fig``'s smallest font size (pt) and the dpi it is rendered at.

    Pass the result as ``savefig(..., metadata=...)``. ``dpi`` defaults to ``fig.dpi``; a
    figure with no visible text gets no font entry. The text height on screen is then
    ``font_pt * dpi / 72 * displayed_width / png_width`` (the PNG's own width, after any
    tight bounding box), which is what the site check computes.

    Examples
    --------
    >>> import matplotlib.figure
    >>> fig = matplotlib.figure.Figure(dpi=100)
    >>> _ = fig.subplots().set_title("t", fontsize=8)
    >>> png_metadata(fig)["fishlib:smallest-font-pt"]
    '8'
    """
    _check_figure(fig)
    if dpi is not None:
        from .checks import check_real

        dpi = check_real("dpi", dpi, 0.0, lo_open=True)
    fig.draw_without_rendering()  # creates the tick labels without rasterising
    meta = {PNG_KEYS["dpi"]: f"{fig.dpi if dpi is None else dpi:g}"}
    try:
        meta[PNG_KEYS["font_pt"]] = f"{_smallest_pt(fig):g}"
    except ValueError:
        pass
    return meta


def _tag_inline_pngs() -> None:
    """Make IPython's PNG formatter for figures write :func:`png_metadata` (no-op outside IPython).

    Wraps whatever formatter the inline backend registered (plain or retina), so figures
    shown at the end of a cell and figures passed to myst-nb's ``glue`` both carry the
    chunks. Call after importing pyplot: importing it registers the inline formatter anew.
    """
    try:
        from IPython import get_ipython
        from matplotlib.figure import Figure
    except ImportError:
        return
    shell = get_ipython()
    if shell is None or not hasattr(shell, "display_formatter"):
        return
    import matplotlib as mpl

    if mpl.get_backend(auto_select=False) in ("inline", "module://matplotlib_inline.backend_inline"):
        # matplotlib resolves its backend at the first figure; importing the inline backend
        # now registers its formatters now, so that there is one to wrap.
        import matplotlib_inline.backend_inline  # noqa: F401
    png = shell.display_formatter.formatters["image/png"]
    try:
        inner = png.lookup_by_type(Figure)
    except KeyError:
        return  # no inline backend: nothing renders figures as PNG here
    if getattr(inner, "_fishlib_tagged", False):
        return
    from IPython.core.pylabtools import retina_figure

    scale = 2 if getattr(inner, "func", inner) is retina_figure else 1

    def tagged(fig, **kwargs):
        return inner(fig, metadata=png_metadata(fig, dpi=fig.dpi * scale), **kwargs)

    tagged._fishlib_tagged = True
    png.for_type(Figure, tagged)


#: Cell padding and alignment of every HTML table of the book (the one such constant): a pandas
#: Styler's table carries no class the theme styles, so without these its columns touch.
TABLE_STYLES = [
    {"selector": "th, td", "props": "padding: 0.2em 0.7em; text-align: right;"},
    {"selector": "th.col_heading", "props": "border-bottom: 1px solid #888;"},
    {"selector": "th.col_heading.level0", "props": "text-align: center;"},
    {"selector": "td:first-child, th:first-child", "props": "text-align: left;"},
]
#: The shading of a flagged cell (e.g. a deviation from the paper beyond ``results.FLAG_ABOVE``).
FLAG_CSS = "background-color: #ffd6d6"


#: What a missing value shows as in a table (never "nan"); :func:`table` explains it in a note.
MISSING = "–"
#: The default note under a table with missing values.
MISSING_NOTE = "– : no value (not given, or not defined for this row)."


def number_format(spec):
    """The cell formatter of one column format of :func:`table` (a function of one value to text).

    The book's one rule for numbers in tables: a comma separates thousands in every number of
    1,000 or more; integers print as integers; a missing value (None, NaN) prints as
    :data:`MISSING`. ``spec`` is one of

    * ``"int"``: rounded to a whole number, ``12,345``;
    * ``"d<N>"``: ``N`` decimals (a value that rounds to zero prints as zero, never ``-0.0``);
    * ``"d<N>s<M>"``: ``N`` decimals, but never fewer than ``M`` significant digits, so that the
      paper's small values keep their digits (``0.066`` stays ``0.066`` in a ``"d1s2"`` column,
      which prints ``26,379.4`` and ``2.5``);
    * ``"s<N>"``: ``N`` significant digits, written out in full (``0.00387``; ``128,512``
      at three digits is ``129,000``, never ``1.29e+05``);
    * any of these with a leading ``+``: the sign always shown (deviations, changes);
    * ``"text"``: the value as it is;
    * a callable: used as it is (it must handle missing values itself).

    Parameters
    ----------
    spec : str or callable
        The column's format, as above.

    Returns
    -------
    callable
        value -> str.

    Raises
    ------
    ValueError
        If ``spec`` is not one of the forms above.

    Examples
    --------
    >>> [number_format("d1s2")(x) for x in (26379.44, 2.5, 0.066, 0.0, float("nan"))]
    ['26,379.4', '2.5', '0.066', '0.0', '–']
    >>> number_format("d1")(0.066), number_format("+d1")(-2e-14), number_format("+d1")(3658.2)
    ('0.1', '+0.0', '+3,658.2')
    >>> number_format("int")(87.0), number_format("s3")(128512.0)
    ('87', '129,000')
    >>> number_format("s3")(0.003871), number_format("s3")(float("inf"))
    ('0.00387', '∞')
    """
    import math

    if callable(spec):
        return spec
    if not isinstance(spec, str):
        raise ValueError(f"a column format must be a string or a callable, got {spec!r}")
    if spec == "text":
        return lambda v: MISSING if _missing(v) else str(v)
    m = re.fullmatch(r"(\+?)(int|d(\d{1,2})(?:s(\d))?|s(\d{1,2}))", spec)
    if m is None or any(g is not None and int(g) < 1 for g in (m.group(4), m.group(5))):
        raise ValueError(f"a column format must be 'int', 'd<N>' (N decimals), 'd<N>s<M>' (and at least M >= 1 "
                         f"significant digits), 's<N>' (N >= 1 significant digits), one of them with a leading "
                         f"'+', 'text' or a callable, got {spec!r}")
    sign = m.group(1)

    def fmt(v):
        if _missing(v):
            return MISSING
        x = float(v)
        if math.isinf(x):
            return ("-" if x < 0 else sign) + "∞"
        if m.group(2) == "int":
            return f"{round(x):{sign},d}"
        if m.group(3) is not None:  # fixed decimals, with m.group(4) significant digits at least
            decimals = int(m.group(3))
            if m.group(4) is not None and x != 0:
                decimals = max(decimals, int(m.group(4)) - 1 - math.floor(math.log10(abs(x))))
            x = round(x, decimals) + 0.0  # + 0.0: no "-0.0"
            return f"{x:{sign},.{decimals}f}"
        sig = int(m.group(5))  # significant digits, written out in full
        if x == 0:
            return f"{0:{sign}d}"
        decimals = sig - 1 - math.floor(math.log10(abs(x)))
        x = round(x, decimals)
        return f"{x:{sign},.{max(decimals, 0)}f}"

    return fmt


def _missing(v) -> bool:
    import pandas as pd

    try:
        return bool(pd.isna(v))
    except (TypeError, ValueError):  # a sequence in a cell: not a missing value
        return False


def _default_spec(column) -> str | None:
    """Integers as integers, booleans and text as text; floats are left to ``format_kw``."""
    kind = column.dtype.kind
    if kind in "iu":
        return "int"
    return None


def table(data, uuid: str | None = None, flags=None, index: bool = False, columns=None, headers=None,
          caption: str | None = None, na_note: str | None = MISSING_NOTE, **format_kw):
    """A table for a chapter: a pandas Styler with padded cells, per-column formats, flagged cells shaded.

    The one way the book displays a table: numbers stay numbers in ``data``; each column is
    printed by its format (:func:`number_format`: one thousands-separator rule, integers as
    integers, small values to their significant digits), missing values as a dash with a
    note, and ``headers`` give the columns human names with units.

    Parameters
    ----------
    data : DataFrame or Styler
        The table (a Styler keeps the formatting already set on it).
    uuid : str, optional
        The HTML id; by default one derived from the content. A fixed id keeps the HTML
        identical from build to build (pandas draws a random one).
    flags : DataFrame of bool, optional
        Shaped like the table: the cells to shade with :data:`FLAG_CSS`.
    index : bool
        Show the index (default: hidden).
    columns : dict, optional
        Column (its name in ``data``) -> format, see :func:`number_format`. A column not named
        here: integers print as integers, other columns as ``format_kw`` says (pandas' default
        otherwise); a missing value always as :data:`MISSING`.
    headers : dict, optional
        Column -> the header shown (e.g. ``{"food_g": "food [g]"}``); formats and flags still
        name the columns of ``data``.
    caption : str, optional
        The table's caption: any text.
    na_note : str or None
        Appended to the caption when the table shows a missing value as :data:`MISSING`: any
        text (``None``: no note; a ``na_rep`` of its own in ``format_kw`` shows no note either).
    **format_kw
        Passed to :meth:`pandas.io.formats.style.Styler.format` (e.g. ``precision``), for the
        columns ``columns`` does not name.

    Returns
    -------
    pandas.io.formats.style.Styler
        With :data:`TABLE_STYLES`.

    Raises
    ------
    ValueError
        A bad ``data``, ``uuid``, ``flags`` shape, column format, or a column in ``columns`` or
        ``headers`` the table lacks.

    Examples
    --------
    >>> import pandas as pd
    >>> df = pd.DataFrame({"a": [1.234, 5.0]})
    >>> html = table(df, "demo", flags=df > 2, precision=1).to_html()
    >>> "1.2" in html and "padding" in html and html.count(FLAG_CSS) == 1
    True
    >>> df = pd.DataFrame({"case": ["max", "UIA"], "weight_g": [26379.44, float("nan")], "day": [87, 135]})
    >>> html = table(df, "demo2", columns={"weight_g": "d1s2"}, headers={"weight_g": "weight [g]"}).to_html()
    >>> "26,379.4" in html and "weight [g]" in html and ">87<" in html and "nan" not in html
    True
    >>> MISSING_NOTE in html
    True
    """
    import hashlib

    import numpy as np
    import pandas as pd

    styled = not isinstance(data, pd.DataFrame)   # a Styler keeps the formats already set on it
    if isinstance(data, pd.DataFrame):
        data = data.style
    elif not hasattr(data, "set_table_styles"):
        raise ValueError(f"data must be a DataFrame or a pandas Styler, got {type(data).__name__}")
    if uuid is None:
        uuid = "t" + hashlib.sha1(data.data.to_csv().encode()).hexdigest()[:10]
    if not isinstance(uuid, str) or not uuid:
        raise ValueError(f"uuid must be a non-empty string, got {uuid!r}")
    if not isinstance(index, (bool, np.bool_)):
        raise TypeError(f"index must be True or False, got {index!r}")
    frame = data.data
    for name, given in (("columns", columns), ("headers", headers)):
        if given is not None and not isinstance(given, dict):
            raise ValueError(f"{name} must be a dict keyed by the table's columns, got {type(given).__name__}")
        unknown = [c for c in (given or {}) if c not in frame.columns]
        if unknown:
            raise ValueError(f"{name} names columns the table lacks: {unknown!r}; it has {list(frame.columns)!r}")
    for name, text in (("caption", caption), ("na_note", na_note)):
        if text is not None and not isinstance(text, str):
            raise ValueError(f"{name} must be a string or None, got {text!r}")
    if not styled:
        format_kw.setdefault("na_rep", MISSING)
    if format_kw:
        data = data.format(**format_kw)
    specs = {} if styled else {c: _default_spec(frame[c]) for c in frame.columns}
    specs.update(columns or {})
    for c, spec in specs.items():
        if spec is not None:
            data = data.format(number_format(spec), subset=[c])
    if flags is not None:
        flags = np.asarray(flags, bool)
        if flags.shape != frame.shape:
            raise ValueError(f"flags must have the table's shape {frame.shape}, got {flags.shape}")
        data = data.apply(lambda _: np.where(flags, FLAG_CSS, ""), axis=None)
    if headers:
        data = data.relabel_index([headers.get(c, c) for c in frame.columns], axis="columns")
    if not index:
        data = data.hide(axis="index")
    shows_dash = format_kw.get("na_rep") == MISSING and bool(frame.isna().to_numpy().any())
    if na_note and shows_dash:
        caption = f"{caption} {na_note}" if caption else na_note
    if caption:
        data = data.set_caption(caption)
    return data.set_uuid(uuid).set_table_styles(TABLE_STYLES, overwrite=False)
