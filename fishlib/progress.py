"""Progress bars: a widget bar in a live notebook, none when the book is built.

A widget bar stores ipywidgets state in the executed notebook, and the rendered page then
needs an off-site script to draw a bar that no reader needs. ``FISHLIB_PROGRESS=off`` (set by
the Makefile for the book build and nbval) silences the bars; ``text`` forces tqdm's plain
text bar (for terminals that are not notebooks, tqdm.auto already picks it).
"""
import os

_mode = os.environ.get("FISHLIB_PROGRESS", "auto")
if _mode == "off":
    from tqdm import tqdm as _tqdm

    def tqdm(*args, **kwargs):
        kwargs["disable"] = True
        return _tqdm(*args, **kwargs)
elif _mode == "text":
    from tqdm import tqdm
else:
    from tqdm.auto import tqdm

__all__ = ["tqdm"]
