"""The book's three diagrams as SVG files in book/_static/ (issue 23, item 8).

``python tools/diagrams.py`` writes them; ``--check`` only compares (exit 1 if a committed file
differs from what this script draws: tests/test_diagrams.py runs it). Drawn as SVG text, not
with matplotlib, so that each file is small, byte-for-byte reproducible and its text stays text
(selectable, read by screen readers, sharp at any zoom).

* ``closed_loop.svg``: one day of the closed loop: the controller, the fish (the plant), the
  weighing and the water.
* ``receding_horizon.svg``: MPC's receding horizon, two mornings. A schematic: the bars are the
  shape of a plan, not a computed one (the MPC¹ chapter plots computed plans); the horizon is
  ``MPC1()``'s.
* ``qlearning_grid.svg``: the Q-table's states, drawn from ``Grid()``'s own cell bounds
  (``fishlib.controllers.qlearning``): error cells by the fish alive, two feeding actions each.

``--pdf`` also prints each to a PDF beside it (``closed_loop.pdf``, ..., through headless
Chromium, the browser ``make site`` installs), for the LaTeX build: a page names a diagram as
``_static/closed_loop.*``, and Sphinx takes the SVG for the HTML and the PDF for LaTeX, which
cannot read SVG. The PDFs are vector, text as text; their dates are fixed so a re-run changes
nothing unless the drawing (or Chromium) does.

Every file has a ``<title>`` and a ``<desc>`` (``role="img"``, ``aria-labelledby``), a white
background (the book has a dark mode) and text of 15 px or more in a viewBox 560 wide, so at a
phone's 368 px column the smallest text is still about 10 px high.
"""
from __future__ import annotations

import argparse
import sys
from html import escape
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "book" / "_static"
WIDTH = 560  #: viewBox width of every diagram (px)
FONT = "system-ui, -apple-system, 'Segoe UI', Roboto, 'Helvetica Neue', Arial, sans-serif"
# fishlib.style's Okabe-Ito colours, as the book's figures use them
BLUE, VERMILLION, GREEN, ORANGE, SKY = "#0072B2", "#D55E00", "#009E73", "#E69F00", "#56B4E9"
INK, GREY, LIGHT = "#222222", "#777777", "#f2f2f2"


# --------------------------------------------------------------------------- SVG pieces
def _num(v: float) -> str:
    return f"{v:.2f}".rstrip("0").rstrip(".")


def text(x, y, s, size=15, anchor="middle", weight="normal", fill=INK, italic=False) -> str:
    style = ' font-style="italic"' if italic else ""
    return (f'<text x="{_num(x)}" y="{_num(y)}" font-size="{size}" text-anchor="{anchor}" '
            f'font-weight="{weight}" fill="{fill}"{style}>{escape(s)}</text>')


def box(x, y, w, h, fill, stroke, lines, size=15) -> str:
    """A rounded box with lines of text centred in it (the first in bold)."""
    out = [f'<rect x="{_num(x)}" y="{_num(y)}" width="{_num(w)}" height="{_num(h)}" rx="8" '
           f'fill="{fill}" stroke="{stroke}" stroke-width="2"/>']
    step = size * 1.25
    top = y + h / 2 - step * (len(lines) - 1) / 2 + size * 0.35
    for i, line in enumerate(lines):
        out.append(text(x + w / 2, top + i * step, line, size, weight="bold" if i == 0 else "normal"))
    return "\n".join(out)


def arrow(points, color=INK, dashed=False, width=2.0) -> str:
    """A polyline with an arrowhead at its last point."""
    pts = " ".join(f"{_num(x)},{_num(y)}" for x, y in points)
    dash = ' stroke-dasharray="6 4"' if dashed else ""
    marker = "head-grey" if color == GREY else "head"
    return (f'<polyline points="{pts}" fill="none" stroke="{color}" stroke-width="{_num(width)}"{dash} '
            f'marker-end="url(#{marker})"/>')


def svg(name: str, height: int, title: str, desc: str, body: list[str]) -> str:
    """The whole file: accessible title and description, arrowheads, white background, body."""
    return "\n".join([
        f'<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 {WIDTH} {height}" width="{WIDTH}" '
        f'height="{height}" role="img" aria-labelledby="{name}-title {name}-desc" '
        f'font-family="{FONT}">',
        f'<title id="{name}-title">{escape(title)}</title>',
        f'<desc id="{name}-desc">{escape(desc)}</desc>',
        "<defs>",
        f'<marker id="head" viewBox="0 0 10 10" refX="9" refY="5" markerWidth="7" markerHeight="7" '
        f'orient="auto-start-reverse"><path d="M0,0 L10,5 L0,10 z" fill="{INK}"/></marker>',
        f'<marker id="head-grey" viewBox="0 0 10 10" refX="9" refY="5" markerWidth="7" markerHeight="7" '
        f'orient="auto-start-reverse"><path d="M0,0 L10,5 L0,10 z" fill="{GREY}"/></marker>',
        "</defs>",
        f'<rect width="{WIDTH}" height="{height}" fill="white"/>',
        *body,
        "</svg>",
        "",
    ])


# --------------------------------------------------------------------------- the diagrams
CLOSED_LOOP_TITLE = "The closed loop, one day"
CLOSED_LOOP_DESC = (
    "Each morning the controller (bang-bang, PID, MPC¹, Q-learning or MPC²) reads the measured mean "
    "weight and the fish alive from the weighing, the reference weight of the day and the water "
    "(temperature T, dissolved oxygen DO, un-ionised ammonia UIA), and chooses the feeding f, "
    "between 0 and 1 of a full ration. The fish grow or die over the day in that water; the weighing "
    "measures them the next morning. MPC² also sets the water (dashed arrow).")


def closed_loop() -> str:
    b = []
    # the boxes
    b.append(box(330, 16, 214, 74, "#e8f4fb", SKY, ["Water", "T, DO, UIA"]))
    b.append(box(110, 150, 170, 84, "#e3f0f8", BLUE, ["Controller", "chooses the", "feeding f"]))
    b.append(box(330, 150, 214, 84, "#e2f4ee", GREEN, ["Fish (the plant)", "grow, or die,", "over one day"]))
    b.append(box(330, 300, 214, 74, "#fbeede", ORANGE, ["Weighing", "a sample of the fish"]))
    # reference into the controller
    b.append(text(56, 180, "reference", 15))
    b.append(text(56, 199, "weight", 15))
    b.append(text(56, 218, "of the day", 15))
    b.append(arrow([(100, 192), (108, 192)]))
    # controller -> fish: the feeding
    b.append(arrow([(280, 192), (328, 192)]))
    b.append(text(304, 182, "f", 16, italic=True))
    # water -> fish, water -> controller (observed), controller -> water (MPC² only, dashed)
    b.append(arrow([(437, 90), (437, 148)]))
    b.append(text(445, 115, "the day's", 15, anchor="start"))
    b.append(text(445, 134, "water", 15, anchor="start"))
    b.append(arrow([(330, 40), (195, 40), (195, 148)]))
    b.append(text(200, 32, "measured T, DO, UIA", 15, anchor="middle"))
    b.append(arrow([(250, 148), (250, 72), (328, 72)], dashed=True))
    b.append(text(256, 110, "MPC²", 15, anchor="start"))
    b.append(text(256, 128, "sets it", 15, anchor="start"))
    # fish -> weighing -> controller: the feedback
    b.append(arrow([(437, 234), (437, 298)]))
    b.append(text(445, 264, "next morning", 15, anchor="start"))
    b.append(arrow([(330, 337), (195, 337), (195, 236)]))
    b.append(text(240, 358, "mean weight, fish alive", 15))
    return svg("closed-loop", 390, CLOSED_LOOP_TITLE, CLOSED_LOOP_DESC, b)


def _horizon() -> int:
    sys.path.insert(0, str(ROOT))
    from fishlib.controllers import MPC1

    return int(MPC1().horizon)


RECEDING_TITLE = "The receding horizon"
RECEDING_DESC_TEMPLATE = (
    "A schematic of two mornings of MPC. On the morning of day d, MPC plans the feeding of the next "
    "{n} days (the horizon) so that the predicted weights follow the reference at the least food; only "
    "the first day's feeding is given, the rest of the plan is discarded. The next morning, with the "
    "fish weighed again, it plans days d+1 to d+{n} afresh: the horizon recedes by one day. The bar "
    "heights show the shape of a plan, not computed values.")
# the shape of a plan: full rations first, then less as the predicted weight meets the reference
PLAN_SHAPES = ((1.0, 1.0, 0.8, 0.55, 0.4, 0.35, 0.3, 0.3), (0.95, 0.75, 0.55, 0.45, 0.35, 0.3, 0.3, 0.3))


def receding_horizon(n: int | None = None) -> str:
    n = _horizon() if n is None else n
    days_shown = n + 3  # two past days, today, the horizon, and one after it
    left, cell = 70, (WIDTH - 70 - 14) / days_shown
    b = []

    def x_of(k):  # k: day offset from d - 2 (0 = d - 2)
        return left + k * cell

    for row, (today, shape) in enumerate(zip((2, 3), PLAN_SHAPES)):
        top = 26 + row * 178
        base = top + 110  # the bars' baseline
        label = "morning of day d" if row == 0 else "morning of day d+1"
        b.append(text(14, top + 4, label, 16, anchor="start", weight="bold"))
        # the day axis
        b.append(f'<line x1="{_num(x_of(0))}" y1="{_num(base)}" x2="{_num(x_of(days_shown))}" '
                 f'y2="{_num(base)}" stroke="{INK}" stroke-width="1.5"/>')
        for k in range(days_shown):
            off = k - 2
            name = "d" if off == 0 else f"d{off:+d}"
            b.append(text(x_of(k) + cell / 2, base + 20, name, 15))
        # the horizon: a bracket over today .. today + n - 1
        h0, h1 = x_of(today), x_of(today + n)
        b.append(f'<rect x="{_num(h0)}" y="{_num(top + 16)}" width="{_num(h1 - h0)}" height="{_num(base - top - 16)}" '
                 f'fill="#eef6fb" stroke="{SKY}" stroke-width="1.5" stroke-dasharray="5 3"/>')
        b.append(text((h0 + h1) / 2, top + 34, f"horizon N = {n} days", 15, fill=BLUE))
        # feeding already given (past days), today's applied bar, the discarded rest
        for k in range(today + n):
            past = k < today  # full rations were given: the fish are below the reference
            height = 60 * (1.0 if past else shape[k - today])
            fill, stroke = ((GREY, GREY) if past else (BLUE, BLUE) if k == today else ("white", BLUE))
            b.append(f'<rect x="{_num(x_of(k) + cell * 0.2)}" y="{_num(base - height)}" '
                     f'width="{_num(cell * 0.6)}" height="{_num(height)}" fill="{fill}" stroke="{stroke}" '
                     f'stroke-width="1.5"/>')
        b.append(text(x_of(today) + cell / 2, base + 40, "given", 15, weight="bold", fill=BLUE))
        b.append(text((x_of(today + 1) + h1) / 2, base + 40, "planned, then discarded", 15, fill=BLUE))
        b.append(text((x_of(0) + x_of(today)) / 2, base + 40, "given before", 15, fill=GREY))
    return svg("receding-horizon", 26 + 2 * 178 - 10, RECEDING_TITLE, RECEDING_DESC_TEMPLATE.format(n=n), b)


QGRID_TITLE = "The Q-table's states"
QGRID_DESC_TEMPLATE = (
    "The Q-learning agent's state is a cell of a grid: the relative tracking error e, the measured "
    "mean weight against the day's reference, in {n_error} cells from {lo} to +{hi} (finest near e = 0; "
    "errors beyond the range fall into the end cells), by the fraction of the fish alive in {n_pop} "
    "cells ({pops}). {n_states} states in all. Each state holds one value per feeding action, "
    "Q(s, f = {f0}) and Q(s, f = {f1}); the agent feeds the action of the larger value. A zoom shows "
    "the cells near e = 0.")


def _pop_labels(edges) -> list[str]:
    pct = [f"{100 * e:g} %" for e in edges]
    return [f"alive < {pct[0]}"] + [f"{a} to {b}" for a, b in zip(pct, pct[1:])] + [f"alive ≥ {pct[-1]}"]


def qlearning_grid() -> str:
    sys.path.insert(0, str(ROOT))
    from fishlib.controllers.qlearning import Grid, QLearning
    from fishlib.data import SEASON_DAYS

    agent = QLearning()  # the defaults the book trains with
    g = Grid(**agent.grid_config, n_days=SEASON_DAYS)
    f0, f1 = (float(v) for v in agent.levels)
    bounds = [float(v) for v in g.error_bounds]
    lo, hi = bounds[0], bounds[-1]
    pops = _pop_labels([float(e) for e in g.pop_edges])
    left, right = 150, WIDTH - 26
    row_h, top = 40, 46

    def x_of(e, a=lo, z=hi, x0=left, x1=right):
        return x0 + (e - a) / (z - a) * (x1 - x0)

    b = [text(left + (right - left) / 2, 24, "relative tracking error e = (w − w_ref) / w_ref", 15)]
    rows = list(reversed(pops))  # all alive at the top
    fills = ["#e2f4ee", "#fbeede", "#fbe3d6"]
    for r, name in enumerate(rows):
        y = top + r * row_h
        b.append(text(left - 8, y + row_h / 2 + 5, name, 15, anchor="end"))
        for a, z in zip(bounds, bounds[1:]):
            b.append(f'<rect x="{_num(x_of(a))}" y="{_num(y)}" width="{_num(x_of(z) - x_of(a))}" '
                     f'height="{row_h}" fill="{fills[r]}" stroke="{INK}" stroke-width="0.8"/>')
    axis = top + len(rows) * row_h
    for e in (lo, -0.4, -0.2, 0.0, 0.2, 0.4, hi):
        b.append(f'<line x1="{_num(x_of(e))}" y1="{_num(axis)}" x2="{_num(x_of(e))}" y2="{_num(axis + 6)}" '
                 f'stroke="{INK}" stroke-width="1.2"/>')
        b.append(text(x_of(e), axis + 22, f"{e:+.1f}".replace("+0.0", "0").replace("-", "−"), 15))
    # the zoom: the cells within +-zoom of e = 0
    zoom = 0.06
    z_top = axis + 64
    zl, zr = x_of(-zoom), x_of(zoom)
    b.append(f'<polyline points="{_num(zl)},{_num(axis + 28)} {_num(left)},{_num(z_top)}" stroke="{GREY}" '
             f'fill="none" stroke-dasharray="4 3"/>')
    b.append(f'<polyline points="{_num(zr)},{_num(axis + 28)} {_num(right)},{_num(z_top)}" stroke="{GREY}" '
             f'fill="none" stroke-dasharray="4 3"/>')
    b.append(text(left - 8, z_top + row_h / 2 + 5, "zoom, all alive", 15, anchor="end"))
    for a, z in zip(bounds, bounds[1:]):
        if z <= -zoom or a >= zoom:
            continue
        a2, z2 = max(a, -zoom), min(z, zoom)
        xa, xz = x_of(a2, -zoom, zoom), x_of(z2, -zoom, zoom)
        b.append(f'<rect x="{_num(xa)}" y="{_num(z_top)}" width="{_num(xz - xa)}" height="{row_h}" '
                 f'fill="{fills[0]}" stroke="{INK}" stroke-width="0.8"/>')
    for e in (-zoom, -0.03, 0.0, 0.03, zoom):
        xe = x_of(e, -zoom, zoom)
        b.append(f'<line x1="{_num(xe)}" y1="{_num(z_top + row_h)}" x2="{_num(xe)}" y2="{_num(z_top + row_h + 6)}" '
                 f'stroke="{INK}" stroke-width="1.2"/>')
        b.append(text(xe, z_top + row_h + 22, f"{e:+.2f}".replace("+0.00", "0").replace("-", "−"), 15))
    # one state, spelled out
    cell = next(i for i, (a, z) in enumerate(zip(bounds, bounds[1:])) if a < -0.2 <= z)
    a, z = bounds[cell], bounds[cell + 1]
    b.append(f'<rect x="{_num(x_of(a))}" y="{top}" width="{_num(x_of(z) - x_of(a))}" height="{row_h}" '
             f'fill="{BLUE}" stroke="{INK}" stroke-width="1.2"/>')
    note_y = z_top + row_h + 60
    b.append(f'<rect x="{left - 130}" y="{note_y - 13}" width="16" height="16" fill="{BLUE}" stroke="{INK}"/>')
    b.append(text(left - 106, note_y, f"one state: it holds Q(s, f = {f0:g}) and Q(s, f = {f1:g})", 15,
                  anchor="start"))
    b.append(text(left - 130, note_y + 26, f"{g.n_error} error cells × {g.n_pop} = {g.n_states} states", 15,
                  anchor="start", weight="bold"))
    desc = QGRID_DESC_TEMPLATE.format(n_error=g.n_error, lo=f"{lo:g}", hi=f"{hi:g}", n_pop=g.n_pop,
                                      pops="; ".join(pops), n_states=g.n_states, f0=f"{f0:g}", f1=f"{f1:g}")
    return svg("qlearning-grid", int(note_y + 44), QGRID_TITLE, desc, b)


DIAGRAMS = {"closed_loop.svg": closed_loop, "receding_horizon.svg": receding_horizon,
            "qlearning_grid.svg": qlearning_grid}


def write_pdf(svg_path: Path, chromium: str = "chromium") -> Path:
    """Print ``svg_path`` to a one-page PDF of the diagram's size beside it (headless Chromium)."""
    import re
    import subprocess
    import tempfile

    drawing = svg_path.read_text()
    w, h = (float(v) for v in re.search(r'viewBox="0 0 ([\d.]+) ([\d.]+)"', drawing).groups())
    page = (f"<!DOCTYPE html><html><head><style>@page {{ size: {w:g}px {h:g}px; margin: 0 }} "
            f"html, body {{ margin: 0; padding: 0 }} svg {{ display: block }}</style></head>"
            f"<body>{drawing}</body></html>")
    pdf = svg_path.with_suffix(".pdf")
    with tempfile.TemporaryDirectory() as tmp:
        html = Path(tmp) / "page.html"
        html.write_text(page)
        subprocess.run([chromium, "--headless", "--no-sandbox", "--disable-gpu", "--no-pdf-header-footer",
                        f"--print-to-pdf={pdf}", html.as_uri()], check=True, capture_output=True, timeout=120)
    data = pdf.read_bytes()
    # the same length, so the cross-reference offsets stay right
    data = re.sub(rb"\(D:\d{14}", b"(D:20000101000000", data)
    pdf.write_bytes(data)
    return pdf


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--check", action="store_true", help="compare with the committed files, write nothing")
    ap.add_argument("--out", type=Path, default=OUT, help="folder of the SVG files (default: book/_static)")
    ap.add_argument("--pdf", action="store_true", help="also print each SVG to a PDF for the LaTeX build")
    args = ap.parse_args(argv)
    stale = []
    for name, draw in DIAGRAMS.items():
        path, drawn = args.out / name, draw()
        if args.check:
            if not path.exists() or path.read_text() != drawn:
                stale.append(name)
        else:
            path.write_text(drawn)
            print(f"wrote {path}")
            if args.pdf:
                print(f"wrote {write_pdf(path)}")
    if stale:
        print(f"stale diagrams (run python tools/diagrams.py): {', '.join(stale)}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
