"""A bug the docstring examples found in fishlib.style (fixed).

``smallest_text_px`` drew the figure with ``fig.canvas.draw()``: a plain
``matplotlib.figure.Figure`` (not made by pyplot, as ``ExplorerFigure`` is) has the base
canvas, whose ``draw`` lays out nothing, so its tick labels were missed.
"""
import matplotlib.figure
import pytest

from fishlib import style


def test_smallest_text_of_a_plain_figure_counts_its_tick_labels():
    fig = matplotlib.figure.Figure(figsize=(7.3, 3), dpi=100)
    ax = fig.subplots()
    ax.set_title("title", fontsize=12)
    ax.tick_params(labelsize=9)
    # 9 pt at 100 dpi on a 730 px figure shown 784 px wide: 12.5 px (the 12 pt title is 16.7 px)
    assert style.smallest_text_px(fig) == pytest.approx(9 * 100 / 72)
