"""Progress bars: a widget bar in a live notebook, none when the book is built.

A widget bar stores ipywidgets state in the executed notebook, and the rendered page then
needs an off-site script to draw a bar that no reader needs. ``FISHLIB_PROGRESS=off`` (set by
the Makefile for the book build and nbval) silences the bars; ``text`` forces tqdm's plain
text bar (for terminals that are not notebooks, tqdm.auto already picks it). The variable is
read at each call, not at import, so a setting made after ``import fishlib`` (or cleared by
the test session) takes effect.
"""
import functools
import inspect
import os

#: The environment variable read by :func:`tqdm`, and its values.
PROGRESS_ENV = "FISHLIB_PROGRESS"
MODES = ("auto", "off", "text")


def mode() -> str:
    """The progress mode ``$FISHLIB_PROGRESS`` asks for (``auto`` when unset), checked.

    Examples
    --------
    >>> mode() in MODES
    True
    """
    value = os.environ.get(PROGRESS_ENV, "auto") or "auto"
    if value not in MODES:
        raise ValueError(f"{PROGRESS_ENV} must be one of {MODES}, got {value!r}")
    return value


@functools.lru_cache(maxsize=1)
def _tqdm_keywords() -> frozenset:
    """The keywords tqdm's bars take (the plain one's, and the notebook bar's ``display``)."""
    from tqdm import tqdm as plain

    return frozenset(inspect.signature(plain.__init__).parameters) - {"self", "kwargs"} | {"display"}


def tqdm(*args, **kwargs):
    """A tqdm bar drawn as ``$FISHLIB_PROGRESS`` asks: tqdm.auto's, plain text, or none.

    Takes tqdm's arguments. With ``off`` the bar is disabled even when ``disable=False``.

    Parameters
    ----------
    *args, **kwargs
        tqdm's arguments.

    Examples
    --------
    >>> sum(tqdm(range(4), disable=True))
    6
    """
    chosen = mode()
    # a disabled tqdm ignores unknown keywords: refuse them here, whatever the mode
    unknown = sorted(set(kwargs) - _tqdm_keywords())
    if unknown:
        raise TypeError(f"tqdm got unknown keyword arguments {unknown}")
    if chosen == "auto":
        from tqdm.auto import tqdm as bar
    else:
        from tqdm import tqdm as bar
    if chosen == "off":
        kwargs["disable"] = True
    return bar(*args, **kwargs)


__all__ = ["tqdm", "mode"]
