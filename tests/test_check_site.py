"""tools/check_site.py on tiny hand-written sites: each seeded defect must fail the check.

The static checks need nothing but Python; the browser test is skipped where chromium is absent.
"""
import base64
import importlib.util
import shutil
import sys
from pathlib import Path

import pytest

_spec = importlib.util.spec_from_file_location(
    "check_site", Path(__file__).resolve().parents[1] / "tools" / "check_site.py")
check_site = importlib.util.module_from_spec(_spec)
sys.modules["check_site"] = check_site  # dataclasses look their module up
_spec.loader.exec_module(check_site)

# A 2x1 red PNG, so a good image really has naturalWidth > 0.
PNG = base64.b64decode(
    "iVBORw0KGgoAAAANSUhEUgAAAAIAAAABCAIAAAB7QOjdAAAAEElEQVR4nGP4z8DAwMDAAAAHAQD/9i0aUwAAAABJRU5ErkJggg==")
TOC = "format: jb-book\nroot: book/intro\nparts:\n  - caption: A\n    chapters:\n      - file: book/ch\n"


# Enough prose that no test page counts as empty (check_site.MIN_PAGE_CHARS).
FILLER = "<p>" + "Prose about fish growth, feeding and water quality. " * 6 + "</p>"


# Images no wider than their column, as the book's theme makes them (else a figure would
# overflow every page at 400 px).
THEME_CSS = "<style>img { max-width: 100%; height: auto; }</style>"


def page(body: str, head: str = "") -> str:
    return (f"<!DOCTYPE html><html><head><title>t</title>{THEME_CSS}{head}</head>"
            f"<body><main>{body}{FILLER}</main></body></html>")


def make_site(tmp_path: Path, ch_body: str = "") -> tuple[Path, Path]:
    html = tmp_path / "html"
    (html / "book").mkdir(parents=True)
    (html / "_images").mkdir()
    (html / "_images" / "a.png").write_bytes(PNG)
    (html / "index.html").write_text('<meta http-equiv="Refresh" content="0; url=book/intro.html" />')
    (html / "book" / "intro.html").write_text(page(
        '<h1 id="top">Intro</h1><p>See <a href="ch.html#fig">the figure</a>.</p>'))
    (html / "book" / "ch.html").write_text(page(
        '<div class="cell"><img src="../_images/a.png"></div>'
        '<p id="fig"><strong>Figure: red.</strong> Two pixels.</p>' + ch_body))
    toc = tmp_path / "_toc.yml"
    toc.write_text(TOC)
    return html, toc


def errors(html: Path, toc: Path) -> list[str]:
    _, reports = check_site.static_checks(html, check_site.toc_pages(toc))
    return [e for r in reports.values() for e in r.errors]


def test_toc_pages_reads_root_and_nested_files(tmp_path):
    toc = tmp_path / "_toc.yml"
    toc.write_text(TOC + "      - file: book/x.ipynb\n        sections:\n          - file: book/y\n")
    assert check_site.toc_pages(toc) == ["book/intro.html", "book/ch.html", "book/x.html",
                                         "book/y.html"]


def test_clean_site_passes_static_checks(tmp_path):
    assert errors(*make_site(tmp_path)) == []


@pytest.mark.parametrize("body, expected", [
    ('<img src="../_images/missing.png">', "broken <img>"),
    ('<a href="intro.html#nowhere">x</a>', "broken anchor"),
    ('<a href="gone.html">x</a>', "does not exist"),
    ('<script src="../../outside.js"></script>', "outside the site"),
])
def test_broken_internal_references_fail(tmp_path, body, expected):
    found = errors(*make_site(tmp_path, body))
    assert len(found) == 1 and expected in found[0]


def test_offsite_references_are_not_checked_statically(tmp_path):
    assert errors(*make_site(tmp_path, '<script src="https://cdn.example/x.js"></script>')) == []


def test_toc_and_build_must_agree(tmp_path):
    html, toc = make_site(tmp_path)
    shutil.copy(html / "book" / "ch.html", html / "book" / "stale.html")
    (html / "book" / "ch.html").unlink()
    found = errors(html, toc)
    assert any("listed in _toc.yml but missing" in e for e in found)
    assert any("not listed in _toc.yml" in e for e in found)
    assert any("ch.html" in e and "does not exist" in e for e in found)  # the intro's link


@pytest.mark.parametrize("text", ["{cite:p}`x`", "```{figure} a.png", "\n:::{note}", "{numref}`f`",
                                  "{glue:text}`k`", "see {ref} here"])
def test_raw_myst_is_found(text):
    assert len(check_site.raw_myst(f"Some prose {text} more prose.")) == 1


def test_ordinary_braces_and_code_are_not_myst():
    assert check_site.raw_myst("a set {1, 2}, f(x) = {y}, `code`, ratio 1:2, time 10:30") == []


@pytest.mark.parametrize("stack, expected", [
    ("TypeError: x\n    at http://127.0.0.1:8000/book/ch.html:1:20", ("http://127.0.0.1:8000/book/ch.html", "1")),
    ("Error: y\n    at f (https://cdn.example/lib.js:12:3)\n    at http://127.0.0.1:1/a.js:1:1",
     ("https://cdn.example/lib.js", "12")),
    ("Error: z", ("", "?")),
])
def test_stack_url_names_the_first_frame(stack, expected):
    # the source of an exception decides whether it is the site's error or an off-site warning
    assert check_site._stack_url(stack) == expected


# --------------------------------------------------------------------------- readability rules

def _chunk(kind: bytes, body: bytes) -> bytes:
    import struct
    import zlib
    return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body))


def test_png_text_reads_text_chunks_of_every_kind():
    import zlib
    data = (PNG[:-12]  # without IEND
            + _chunk(b"tEXt", b"a\0one") + _chunk(b"zTXt", b"b\0\0" + zlib.compress(b"two"))
            + _chunk(b"iTXt", b"c\0\0\0en\0\0" + "dr\u00e9i".encode()) + PNG[-12:])
    assert check_site.png_text(data) == {"a": "one", "b": "two", "c": "dr\u00e9i"}
    with pytest.raises(ValueError, match="not a PNG"):
        check_site.png_text(b"GIF89a")


def _figure_png(font_pt=9.0, dpi=100, tag=True) -> bytes:
    """A figure PNG as the book's notebooks make it (fishlib.style), smallest text ``font_pt``."""
    import io

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from fishlib import style
    with style.context():
        fig, ax = plt.subplots(figsize=(style.WIDTH_IN, 3), dpi=dpi)
        ax.plot([0, 1], [1, 0])
        ax.set_title("t", fontsize=font_pt)
        ax.tick_params(labelsize=max(font_pt, 9.0))
        buf = io.BytesIO()
        fig.savefig(buf, format="png", metadata=style.png_metadata(fig) if tag else None)
        plt.close(fig)
    return buf.getvalue()


def test_figure_metadata_written_by_fishlib_style_is_read_by_the_check():
    from fishlib import style
    assert check_site.PNG_KEYS == style.PNG_KEYS
    chunks = check_site.png_text(_figure_png(font_pt=7.0, dpi=120))
    assert chunks[style.PNG_KEYS["font_pt"]] == "7" and chunks[style.PNG_KEYS["dpi"]] == "120"
    # 7 pt at 120 dpi is 11.67 px in the PNG; shown at 600 of its 900 px, two thirds of that
    assert check_site.figure_text_px(chunks, 900, 900) == pytest.approx(7 * 120 / 72)
    assert check_site.figure_text_px(chunks, 600, 900) == pytest.approx(7 * 120 / 72 * 2 / 3)
    assert check_site.figure_text_px(check_site.png_text(_figure_png(tag=False)), 750, 750) is None


@pytest.mark.parametrize("alt, caption, problem", [
    ("Fish weight over the season", "Figure 2: Fish weight over the season, three controllers.", None),
    ("Weight of $k_1$ fish", "Figure: Weight of k1 fish (MathJax renders $k_1$ as text).", None),
    ("A curve", None, None),  # no caption: any real description will do
    (None, "Figure: x.", "no alt text"),
    ("  ", None, "no alt text"),
    ("../_images/3f2a9c0d1e4b5a6f.png", "Figure: x.", "names no content"),
    ("3f2a9c0d1e4b5a6f7e8d", None, "names no content"),
    ("image", None, "names no content"),
    ("Feeding rate", "Figure: Fish weight over the season.", "not taken from the caption"),
])
def test_alt_text_must_come_from_the_caption(alt, caption, problem):
    found = check_site.alt_problem(alt, caption)
    assert (found is None) if problem is None else (problem in found)


CAPTIONED = ('<figure id="fig-w"><div class="cell_output"><img src="../_images/{png}" alt="Weight '
             'over the season"{style}></div><figcaption>Figure 1: Weight over the season.</figcaption>'
             '</figure>')


def _readability_site(root: Path, pages: dict[str, str], genindex_entries: int) -> tuple[Path, Path]:
    """A site of ``book/<name>.html`` pages (toc in that order) with the book's images and assets."""
    html = root / "html"
    for d in ("book", "_images", "_static"):
        (html / d).mkdir(parents=True)
    (html / "_images" / "fig.png").write_bytes(_figure_png())
    (html / "_images" / "plain.png").write_bytes(_figure_png(tag=False))
    (html / "index.html").write_text(f'<meta http-equiv="Refresh" content="0; url=book/{next(iter(pages))}.html" />')
    for name, body in pages.items():
        head = ""
        if name == "explorer":
            head = '<link rel="stylesheet" href="../_static/explorer.css"><script src="../_static/explorer.js"></script>'
        (html / "book" / f"{name}.html").write_text(page(body, head))
    entries = "".join(f'<li><a href="book/{next(iter(pages))}.html">term {k}</a></li>' for k in range(genindex_entries))
    (html / "genindex.html").write_text(page(f'<h1>Index</h1><table class="indextable"><tr><td><ul>{entries}</ul>'
                                             '</td></tr></table>'))
    names = list(pages)
    toc = root / "_toc.yml"
    toc.write_text(f"format: jb-book\nroot: book/{names[0]}\nchapters:\n"
                   + "".join(f"  - file: book/{n}\n" for n in names[1:]))
    return html, toc


def _explorer_page(html: Path, with_js: bool = True) -> str:
    from test_explorer import small_grid  # the explorer tests' small grid (one per session)

    from fishlib import explorer as ex
    for name in ex.ASSETS:
        if with_js or name != "explorer.js":
            shutil.copy(ex.ASSET_DIR / name, html / "_static" / name)
    return ex.static_explorer_html(small_grid()[1])


def _run(html, toc, tmp_path, *extra, screenshots=True):
    """check_site over ``html``: (exit status, JSON report, printed output)."""
    import contextlib
    import io
    import json

    report, out = tmp_path / "report.json", io.StringIO()
    shots = ["--screenshots", str(tmp_path / "shots")] if screenshots else ["--no-screenshots"]
    with contextlib.redirect_stdout(out):
        code = check_site.main([str(html), "--toc", str(toc), *shots,
                                "--page-timeout", "20", "--json", str(report), *extra])
    return code, json.loads(report.read_text()), out.getvalue()


needs_chromium = pytest.mark.skipif(check_site.find_chromium(None) is None, reason="chromium not installed")
EXPLORER_HEAD = '<link rel="stylesheet" href="../_static/explorer.css"><script src="../_static/explorer.js"></script>'

# The runtime checks' pages. Clean: a link to an anchor, an image with a "**Figure: ...**"
# caption right below it (as the book writes them). Seeded: one of each runtime defect.
RUNTIME_CLEAN = ('<h1 id="top">Runtime</h1><p>See <a href="figures.html#fig-w">the figure</a>.</p>'
                 '<div class="cell"><img src="../_images/a.png"></div>'
                 '<p id="fig"><strong>Figure: red.</strong> Two pixels.</p>')
RUNTIME_DEFECTS = ('<p>Cited {cite:p}`x`.</p><img src="../_images/bad.png"><figure id="f"></figure>'
                   '<script src="https://cdn.example/lib.js"></script><script>null.x</script>'
                   '<script>console.error("seeded")</script>')

CLEAN_PAGES = {
    "intro": "<h1>Intro</h1>",
    "figures": CAPTIONED.format(png="fig.png", style="")  # 9 pt at 100 dpi, shown 750 px: 12.5 px
    + '<div class="cell"><div class="cell_output"><img src="../_images/fig.png" alt="Feeding rate">'
      '</div></div><p><strong>Figure: Feeding rate</strong> of both controllers.</p>',
    "wide": '<table><tr><td>a</td><td>b</td></tr></table><div class="cell_output"><pre>x = 1</pre></div>'
            # a long source line scrolls in its cell input: information, not a failure
            '<div class="cell"><div class="cell_input"><pre style="overflow-x:auto">' + "y" * 2000 + "</pre></div></div>"
            # MathJax's own parts clip by design (stretchy delimiters): judged by their container
            '<p><span class="math"><mjx-container style="display:inline-block"><mjx-ext style="display:inline-block;'
            'width:10px;overflow:hidden;white-space:nowrap">' + "-" * 500 + "</mjx-ext></mjx-container></span></p>",
    # a table and an output 600 px wide, each scrolling in its own box: they fit at 1400 px
    # and scroll inside their boxes at 400 px, which on a phone is information, not a finding
    "phone-table": '<div style="overflow-x:auto"><table style="width:600px"><tr><td>a</td><td>b</td></tr>'
                   '</table></div><div class="cell_output"><pre style="overflow-x:auto">'
                   '<span style="display:inline-block;width:600px">z</span></pre></div>',
    "runtime": RUNTIME_CLEAN,
    "explorer": "",
}


@pytest.fixture(scope="module")
def clean_run(tmp_path_factory):
    """One check of a site that breaks no rule; the clean-site tests all read this one run."""
    tmp_path = tmp_path_factory.mktemp("clean")
    pages = dict(CLEAN_PAGES)
    html, toc = _readability_site(tmp_path, {k: "" for k in pages}, genindex_entries=5)
    (html / "_images" / "a.png").write_bytes(PNG)
    pages["explorer"] = _explorer_page(html)
    for name, body in pages.items():
        (html / "book" / f"{name}.html").write_text(page(body, EXPLORER_HEAD if name == "explorer" else ""))
    return (*_run(html, toc, tmp_path), tmp_path / "shots")


@needs_chromium
def test_clean_site_passes_every_readability_rule(clean_run):
    code, report, out, _ = clean_run
    assert {p: r["errors"] + r["readability"] for p, r in report.items() if r["errors"] + r["readability"]} == {}
    assert code == 0 and "error:" not in out
    assert report["book/runtime.html"]["warnings"] == []
    for width in (1400, 400):
        assert any(m.startswith(f"source code wider than its column at {width} px: 1 block(s)")
                   for m in report["book/wide.html"]["info"])
    phone = report["book/phone-table.html"]
    assert phone["scrolling"] == {"400": {"boxes": 2, "source": 0}}
    assert any(m.startswith("scrolls in its own box at 400 px: 2 table(s) or output(s)") for m in phone["info"])
    assert report["book/wide.html"]["scrolling"] == {"400": {"boxes": 0, "source": 1}}
    measured = report["book/figures.html"]["figures"]
    assert [f["px"] for f in measured] == [12.5, 12.5]
    assert report["book/explorer.html"]["figures"] == []
    assert any(m.startswith("explorer: assets HTTP 200, ready, 4 panels") for m in report["book/explorer.html"]["info"])


@needs_chromium
def test_every_page_is_screenshot_at_both_widths(clean_run):
    *_, shots = clean_run
    for width in (1400, 400):
        found = sorted((shots / str(width)).iterdir())
        assert {p.name for p in found} == {f"book-{name}.png" for name in CLEAN_PAGES} | {"genindex.png"}
        for shot in found:  # a PNG as wide as the window, at least one window high
            data = shot.read_bytes()
            assert data.startswith(b"\x89PNG\r\n\x1a\n")
            assert int.from_bytes(data[16:20], "big") == width and int.from_bytes(data[20:24], "big") >= check_site.HEIGHT


# Each page breaks exactly one rule; the findings the check must report for it (one per
# window width where the rule breaks: at 400 px only the page's own overflow is a finding).
DEFECTS = {
    "intro": ("<h1>Intro</h1>", None),
    "small-text": (CAPTIONED.format(png="fig.png", style=' style="width:375px"'),  # 12.5 px halved
                   "smallest text 6.2 px on screen < 9 px (shown 375 of 750 px)"),
    "table-overflow": ('<div style="width:300px;overflow-x:auto"><table><tr><td style="white-space:nowrap">'
                       + "wide " * 200 + "</td></tr></table></div>", "overflow at 1400 px: <div> holding a table"),
    "output-overflow": ('<div class="cell_output"><pre style="overflow-x:auto">' + "x" * 2000 + "</pre></div>",
                        "overflow at 1400 px: <pre>"),
    "page-overflow": ('<div style="width:3000px">wide</div>',
                      ("overflow at 1400 px: the page itself (sideways scrolling)",
                       "overflow at 400 px: the page itself (sideways scrolling)")),
    # an unbreakable inline code 600 px wide (the glossary's case): fits at 1400 px, not at 400
    "narrow-overflow": ('<p>Term: <code style="white-space:nowrap;display:inline-block;width:600px">'
                        "a_very_long_identifier</code></p>",
                        "overflow at 400 px: the page itself (sideways scrolling)"),
    # the same when the page clips it (no sideways scrolling, the end of the code is lost)
    "clipped-overflow": ('<style>body { overflow-x: hidden; }</style><p>Term: <code style="white-space:nowrap;'
                         'display:inline-block;width:600px">a_very_long_identifier</code></p>', "overflow at 400 px: "),
    "regression": ('<div class="cell"><div class="cell_input"><pre># NBVAL_CHECK_OUTPUT\nshow()</pre></div></div>',
                   "NBVAL_CHECK_OUTPUT shows 1 time(s)"),
    "alt-file-name": (CAPTIONED.format(png="fig.png", style="").replace('alt="Weight over the season"',
                                                                        'alt="../_images/fig.png"'),
                      "alt text names no content"),
    "alt-not-caption": (CAPTIONED.format(png="fig.png", style="").replace('alt="Weight over the season"',
                                                                          'alt="Feeding rate"'),
                        "is not taken from the caption"),
}
#: --explorer-timeout for the seeded site: its explorer never gets ready, and waits this long
EXPLORER_TIMEOUT_S = 1.0


@pytest.fixture(scope="module")
def defects_run(tmp_path_factory):
    """One check of a site where each page carries one seeded defect; each test reads its pages."""
    tmp_path = tmp_path_factory.mktemp("defects")
    html, toc = _readability_site(tmp_path, {k: body for k, (body, _) in DEFECTS.items()}
                                  | {"empty": "", "unmeasured": "", "explorer": "", "runtime": RUNTIME_DEFECTS},
                                  genindex_entries=1)
    (html / "_images" / "bad.png").write_bytes(b"not a png")
    (html / "book" / "empty.html").write_text("<!DOCTYPE html><html><body><main><h1>Empty</h1></main></body></html>")
    (html / "book" / "unmeasured.html").write_text(page(CAPTIONED.format(png="plain.png", style="")))
    (html / "book" / "explorer.html").write_text(page(_explorer_page(html, with_js=False), EXPLORER_HEAD))
    # the clean run checks the screenshots; the defects are found without them
    return _run(html, toc, tmp_path, "--explorer-timeout", str(EXPLORER_TIMEOUT_S), screenshots=False)


@needs_chromium
def test_browser_finds_runtime_defects(defects_run):
    code, report, out = defects_run
    assert code == 1
    runtime = report["book/runtime.html"]
    for expected in ["raw MyST", "naturalWidth 0", "<figure> without an image", "uncaught exception", "console.error"]:
        assert sum(expected in e for e in runtime["errors"]) == 1, (expected, runtime["errors"])
    assert len(runtime["errors"]) == 5 and runtime["readability"] == []
    # The blocked CDN script is a warning, not an error.
    assert "warning (book/runtime.html): failed to load https://cdn.example/lib.js" in out


@needs_chromium
def test_each_seeded_readability_defect_is_found(defects_run):
    code, report, out = defects_run
    assert code == 1
    for name, (_, expected) in DEFECTS.items():
        found = report[f"book/{name}.html"]["readability"]
        expected = () if expected is None else (expected,) if isinstance(expected, str) else expected
        assert len(found) == len(expected) and all(e in f for e, f in zip(expected, found)), (name, found)
        assert report[f"book/{name}.html"]["errors"] == [], name
    assert [m.split(":")[0] for m in report["book/empty.html"]["readability"]] == ["empty page"]
    assert [m.split(":")[0] for m in report["genindex.html"]["readability"]] == ["empty index"]
    # a figure without the font-size chunks is a warning, not a failure
    unmeasured = report["book/unmeasured.html"]
    assert unmeasured["readability"] == [] and any(w.startswith("unmeasured figure") for w in unmeasured["warnings"])
    # at 400 px the message names what pushes the page
    for name in ("narrow-overflow", "clipped-overflow"):
        assert "<code> 'a_very_long_identifier' ends " in report[f"book/{name}.html"]["readability"][0], name
    # a table or an output scrolling in its own box is a finding at 1400 px, information at 400 px
    for name in ("table-overflow", "output-overflow"):
        assert report[f"book/{name}.html"]["scrolling"]["400"]["boxes"] == 1, name
        assert any(m.startswith("scrolls in its own box at 400 px: 1 ") for m in report[f"book/{name}.html"]["info"])


@needs_chromium
def test_explorer_without_its_code_fails(defects_run):
    # the explorer without its drawing code: the asset 404s and it never gets ready
    explorer = defects_run[1]["book/explorer.html"]["errors"]
    assert any("explorer: _static/explorer.js HTTP [404]" in e for e in explorer)
    assert any(f'data-ready="1"] not set within {EXPLORER_TIMEOUT_S:g} s' in e for e in explorer)


@needs_chromium
def test_readability_warn_prints_the_same_findings_and_passes(defects_run, capsys):
    # --readability is read by summarise() alone (the browser pass is the same either way), so
    # the seeded run's reports are summarised again with "warn", without the two pages whose
    # defects are not readability rules: nothing else is wrong, so the check passes.
    _, report, _ = defects_run
    reports = {p: check_site.PageReport(**r) for p, r in report.items()
               if p not in ("book/explorer.html", "book/runtime.html")}
    for mode, expected_code in (("warn", 0), ("error", 1)):
        capsys.readouterr()
        args = check_site.argparse.Namespace(readability=mode, json=None)
        code = check_site.summarise(reports, sorted(reports), args, 0.0)
        out = capsys.readouterr().out
        assert code == expected_code, mode
        if mode == "warn":
            assert "error:" not in out
            assert "warning (book/empty.html): readability: empty page" in out
            assert any(line.startswith("warning (book/small-text.html): readability: ")
                       and DEFECTS["small-text"][1] in line for line in out.splitlines())
        else:
            assert "error: readability: empty page" in out
