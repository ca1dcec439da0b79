"""What a chapter's prose states about its numbers, checked where the numbers are computed."""
from __future__ import annotations


class ClaimError(RuntimeError):
    """A sentence of a chapter no longer agrees with the numbers it describes.

    Examples
    --------
    >>> issubclass(ClaimError, RuntimeError)
    True
    """


def claim(holds, text: str) -> None:
    """Raise :class:`ClaimError` naming ``text`` unless ``holds`` is true.

    A chapter's module calls it for each statement its prose makes about the numbers (e.g.
    "MPC¹ saves food in every run"), so a change that makes a sentence false stops the book
    build with the sentence, not a bare assertion.

    Parameters
    ----------
    holds : bool
        Whether the statement holds for the numbers just computed.
    text : str
        The statement, as the chapter makes it.

    Examples
    --------
    >>> claim(2 > 1, "two exceeds one")
    >>> claim(1 > 2, "one exceeds two")
    Traceback (most recent call last):
    ...
    fishlib.chapters.claims.ClaimError: the chapter says "one exceeds two", which no longer holds
    """
    if not isinstance(text, str) or not text:
        raise ValueError(f"text must be a non-empty string, got {text!r}")
    if not bool(holds):
        raise ClaimError(f'the chapter says "{text}", which no longer holds')
