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


def page(body: str) -> str:
    return f"<!DOCTYPE html><html><head><title>t</title></head><body><main>{body}</main></body></html>"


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


@pytest.mark.skipif(check_site.find_chromium(None) is None, reason="chromium not installed")
def test_browser_finds_runtime_defects_and_passes_clean_site(tmp_path, capsys):
    html, toc = make_site(tmp_path / "clean")
    args = ["--toc", str(toc), "--screenshots", str(tmp_path / "shots"), "--page-timeout", "20"]
    assert check_site.main([str(html), *args]) == 0
    assert (tmp_path / "shots" / "index.png").stat().st_size > 0

    (html / "_images" / "bad.png").write_bytes(b"not a png")
    (html / "book" / "ch.html").write_text(page(
        '<p>Cited {cite:p}`x`.</p><img src="../_images/bad.png"><figure id="f"></figure>'
        '<script src="https://cdn.example/lib.js"></script><script>null.x</script>'
        '<script>console.error("seeded")</script>'))
    capsys.readouterr()
    assert check_site.main([str(html), *args]) == 1
    out = capsys.readouterr().out
    for expected in ["raw MyST", "naturalWidth 0", "<figure> without an image",
                     "uncaught exception", "console.error", "figure"]:
        assert expected in out
    # The blocked CDN script is a warning, not an error.
    assert "warning (book/ch.html): failed to load https://cdn.example/lib.js" in out


@pytest.mark.parametrize("stack, expected", [
    ("TypeError: x\n    at http://127.0.0.1:8000/book/ch.html:1:20", ("http://127.0.0.1:8000/book/ch.html", "1")),
    ("Error: y\n    at f (https://cdn.example/lib.js:12:3)\n    at http://127.0.0.1:1/a.js:1:1",
     ("https://cdn.example/lib.js", "12")),
    ("Error: z", ("", "?")),
])
def test_stack_url_names_the_first_frame(stack, expected):
    # the source of an exception decides whether it is the site's error or an off-site warning
    assert check_site._stack_url(stack) == expected
