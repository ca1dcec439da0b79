"""The numbers and tables of the book's pages, one module per page (``fishlib.chapters.<page>``).

A chapter's notebook imports its module, draws its figures and glues the module's
``numbers()`` into the prose in one loop; every derived number and every table the page shows
is computed here, with a docstring and a doctest, so that a reviewer reads Python, not notebook
JSON, and no helper is copied from one notebook to another.
"""


def glue(numbers: dict) -> None:
    """Glue each of a chapter's numbers into its page under its name (myst-nb's ``glue``, not displayed).

    The one glue loop of every chapter: ``glue(chapter.numbers(...))`` in a removed cell;
    the prose reads them with ``{glue:text}`name```.

    Parameters
    ----------
    numbers : dict
        Glue name (str) -> value (a number or a text).

    Raises
    ------
    ValueError
        If ``numbers`` is not a dict keyed by non-empty strings.

    Examples
    --------
    >>> glue({"": 1.0})
    Traceback (most recent call last):
    ...
    ValueError: numbers must be a dict of glue name (a non-empty string) -> value, got key ''
    """
    if not isinstance(numbers, dict):
        raise ValueError(f"numbers must be a dict of glue name (a non-empty string) -> value, got {type(numbers).__name__}")
    for name in numbers:
        if not isinstance(name, str) or not name:
            raise ValueError(f"numbers must be a dict of glue name (a non-empty string) -> value, got key {name!r}")
    from myst_nb import glue as _glue

    for name, value in numbers.items():
        # a numpy scalar glues as its repr ('np.float64(...)'), which a {glue:text}`x:.1f` cannot format
        if hasattr(value, "item") and not hasattr(value, "__len__"):
            value = value.item()
        _glue(name, value, display=False)


def table2(ours, caption: str):
    """A controller chapter's rows of the paper's Table 2 beside ours: RMSE to 0.1 %, food to 1 g, ours and paper.

    The one display of those rows for every controller chapter:
    :func:`fishlib.results.narrow` of :func:`fishlib.results.beside_paper`, with ``caption``;
    the food in whole grams with the book's thousands separator (:func:`fishlib.style.number_format`),
    a value the paper does not give as a dash, with the note.

    Parameters
    ----------
    ours : DataFrame
        The chapter's rows of :func:`fishlib.results.run_table`'s table.
    caption : str
        The table's caption.

    Returns
    -------
    pandas.io.formats.style.Styler

    Examples
    --------
    >>> from fishlib.controllers import BangBang
    >>> from fishlib.results import run_table
    >>> ours, _ = run_table({"Bang-bang": BangBang}, runs=((1, 10),), progress=False)
    >>> html = table2(ours, "Bang-bang beside the paper.").to_html()
    >>> "Bang-bang beside the paper." in html and "3,480" in html and "3,500" in html
    True
    """
    from ..results import beside_paper, narrow
    from ..style import MISSING_NOTE, number_format

    if not isinstance(caption, str) or not caption:
        raise ValueError(f"caption must be a non-empty string, got {caption!r}")
    shown = narrow(beside_paper(ours, table=2), digits={"rmse_pct": 1, "food_g": 0}, sources=("ours", "paper"))
    specs = {"deaths": "int", "RMSE [%]": "d1", "food [g]": "int"}  # narrow's headers
    for col in shown.data.columns:
        if col[0] in specs:  # a missing paper value: a dash, with the note
            shown = shown.format(number_format(specs[col[0]]), subset=[col])
    if shown.data.isna().to_numpy().any():
        caption = f"{caption} {MISSING_NOTE}"
    return shown.set_caption(caption)
