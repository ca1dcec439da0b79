"""A bug the docstring examples found in fishlib.style, left to the owner of style.py.

``smallest_text_px`` draws the figure with ``fig.canvas.draw()`` so that tick labels exist.
A plain ``matplotlib.figure.Figure`` (not made by pyplot, as ``ExplorerFigure`` is) has the
base canvas, whose ``draw`` renders nothing: its tick labels are never laid out and the
smallest text is read off the other artists only. ``fig.draw_without_rendering()`` (which
``png_metadata`` uses) would lay them out for any figure.
"""
import matplotlib.figure
import pytest

from fishlib import style


@pytest.mark.xfail(strict=True, reason="smallest_text_px misses the tick labels of a figure not made by pyplot")
def test_smallest_text_of_a_plain_figure_counts_its_tick_labels():
    fig = matplotlib.figure.Figure(figsize=(7.3, 3), dpi=100)
    ax = fig.subplots()
    ax.set_title("title", fontsize=12)
    ax.tick_params(labelsize=9)
    # 9 pt at 100 dpi on a 730 px figure shown 784 px wide: 12.5 px (the 12 pt title is 16.7 px)
    assert style.smallest_text_px(fig) == pytest.approx(9 * 100 / 72)
