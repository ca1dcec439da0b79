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
        _glue(name, value, display=False)
