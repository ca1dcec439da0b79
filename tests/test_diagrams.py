"""tools/diagrams.py: the committed SVG diagrams are what it draws, accessible, and the Q-table's
grid is the controller's own."""
import importlib.util
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from fishlib.controllers.qlearning import Grid, QLearning

ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("diagrams", ROOT / "tools" / "diagrams.py")
diagrams = importlib.util.module_from_spec(_spec)
sys.modules["diagrams"] = diagrams
_spec.loader.exec_module(diagrams)
NS = {"s": "http://www.w3.org/2000/svg"}


def test_committed_diagrams_are_up_to_date(tmp_path):
    assert diagrams.main(["--check"]) == 0
    # and --check fails on a stale file
    for name, draw in diagrams.DIAGRAMS.items():
        (tmp_path / name).write_text(draw().replace("Weighing", "Weighting"))
    assert diagrams.main(["--check", "--out", str(tmp_path)]) == 1


@pytest.mark.parametrize("name", sorted(diagrams.DIAGRAMS))
def test_each_diagram_is_accessible_and_readable_on_a_phone(name):
    root = ET.parse(diagrams.OUT / name).getroot()
    title, desc = root.find("s:title", NS), root.find("s:desc", NS)
    assert title is not None and len(title.text) > 10 and desc is not None and len(desc.text) > 100
    assert root.get("role") == "img"
    assert root.get("aria-labelledby") == f"{title.get('id')} {desc.get('id')}"
    width = float(root.get("viewBox").split()[2])
    sizes = [float(t.get("font-size")) for t in root.iter(f"{{{NS['s']}}}text")]
    assert sizes and min(sizes) * 368 / width >= 9  # the site check's 9 px, in a phone's 368 px column
    # a white background first (the book has a dark mode)
    first = root.find("s:rect", NS)
    assert first.get("fill") == "white" and float(first.get("width")) == width


def test_the_grid_drawn_is_the_agents():
    g = Grid(**QLearning().grid_config, n_days=336)
    root = ET.parse(diagrams.OUT / "qlearning_grid.svg").getroot()
    rects = [r for r in root.iter(f"{{{NS['s']}}}rect") if r.get("y") == "46" and r.get("stroke-width") == "0.8"]
    assert len(rects) == g.n_error  # the top row: one rectangle per error cell
    left = np.array([float(r.get("x")) for r in rects])
    right = left + np.array([float(r.get("width")) for r in rects])
    lo, hi = g.error_bounds[0], g.error_bounds[-1]
    scale = (right[-1] - left[0]) / (hi - lo)
    np.testing.assert_allclose(left, left[0] + (g.error_bounds[:-1] - lo) * scale, atol=0.02)
    assert f"{g.n_states} states" in root.find("s:desc", NS).text
