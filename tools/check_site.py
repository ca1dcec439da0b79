#!/usr/bin/env python3
"""Check the built HTML book the way a reader sees it: in headless Chromium.

Usage: python tools/check_site.py [_build/html] [--toc _toc.yml] [--screenshots _build/screenshots]
                                  [--readability error|warn] [--jobs 2] [--explorer-timeout 10]

Two passes over ``_build/html``:

1. Static (stdlib only): every page in ``_toc.yml`` was built, no stray HTML page exists,
   and every internal ``href``/``src`` (and ``#anchor``) resolves to a file (an id) in the build.
2. Browser: the site is served on 127.0.0.1 (a random free port) and every page is opened in
   Debian's ``chromium`` driven by Playwright (``executable_path``, so Playwright downloads no
   browser of its own; never run ``playwright install``), ``--jobs`` chromiums at once with
   one tab each, the cache off. A page is probed once it is ready: the load event, MathJax's
   first typeset, every image decoded, the web fonts loaded, CSS transitions finished and
   :data:`QUIET_S` without network traffic (:data:`READY_PROBE`, :func:`settle`), not after
   fixed waits; errors up to :data:`LATE_ERRORS_S` after the probes still count.
   Fails on uncaught exceptions / console errors from site scripts, site
   resources that fail to load, images that did not decode (naturalWidth 0), ``<figure>``
   elements without an image, "**Figure: ...**" captions with no image right above them, and
   raw MyST syntax left in the rendered text.
3. Readability, at a 1400 px window (``--readability error``, the default, makes these errors;
   ``warn`` prints them as warnings):

   - figure text at least :data:`MIN_FIGURE_TEXT_PX` px on screen: ``font_pt * dpi / 72 *
     displayed_width / png_width``, from the PNG text chunks ``fishlib.style.use()`` writes
     (:data:`PNG_KEYS`) and the image's displayed and natural widths. A figure without the
     chunks is a warning, "unmeasured";
   - no table and no code output wider than its column: ``scrollWidth - clientWidth`` of every
     table, ``.cell_output`` and output ``pre``, of their containers up to the section, and of
     every scrolling or clipping box of the article, at most :data:`OVERFLOW_TOLERANCE_PX`;
     the page itself must not scroll sideways. At 400 px (a phone) only the page is held to
     it: the document must not scroll sideways and no element may end past the window outside
     a scrolling box of its own (the message names the elements that push the page); a table,
     an output or source code that scrolls inside its own box is information there, counted
     per page in the JSON (``scrolling``). Source code is information at 1400 px too;
   - regression-test cells hidden: the text :data:`REGRESSION_MARK` nowhere in the page;
   - every figure image (in a cell output or a ``<figure>``) has alt text that is not a file
     name and, where the figure has a caption, is contained in the caption;
   - no empty page: at least :data:`MIN_PAGE_CHARS` characters of article text, and an index
     page with at least :data:`MIN_INDEX_ENTRIES` entries.
4. The explorer page (:data:`EXPLORER_PAGE`): its assets load, the drawing code runs and a
   severe spike shows the few-survivors note (errors whatever ``--readability`` says).

Screenshots of every page at 1400 px and 400 px go to ``<screenshots>/1400/`` and ``/400/``.
The 400 px pass resizes the loaded page rather than loading it again (see :func:`check_page`
for why that is what a phone's fresh load shows for this book; when it was changed, the 400 px
findings of all 22 pages were the same both ways, and 21 of the 22 screenshots the same pixel
for pixel, the 22nd differing in 5 pixels by one grey level).

Off-site resources (MathJax, require.js, the ipywidget embed manager from CDNs) are made to fail
fast and deterministically with ``--host-resolver-rules`` (every host but 127.0.0.1 resolves to
NOTFOUND), so CI does not depend on a CDN being up.  Their failures, and console errors or
exceptions whose source URL is off-site, are *warnings*: printed, never fatal.  Everything whose
source is on the site, or has no source URL, is an error.

Exit status: 0 clean, 1 defects found, 2 could not run (no build, no chromium).
"""
from __future__ import annotations

import argparse
import asyncio
import functools
import http.server
import json
import os
import posixpath
import re
import shutil
import sys
import threading
import time
from dataclasses import dataclass, field
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import unquote, urlsplit

# Pages Sphinx writes itself; they are not chapters, so they need no toc entry.
#: svg panels the explorer draws (weight, feeding, deaths, water)
EXPLORER_PANELS = 4
GENERATED_PAGES = {"index.html", "genindex.html", "search.html", "py-modindex.html"}
# Pages that are empty by design until the reader acts (search results).
NO_CONTENT_PAGES = {"search.html"}
INDEX_PAGE = "genindex.html"

WIDE = 1400  #: the window the readability rules hold at (px)
NARROW = 400  #: the phone-sized window: screenshots, and the page must not scroll sideways
HEIGHT = 900
MAX_SHOT_PX = 16000  #: screenshots are cut at this height (Chromium's texture limit is 16384)

MIN_FIGURE_TEXT_PX = 9.0  #: smallest figure text on screen (CSS px)
#: PNG text chunks that fishlib.style.png_metadata writes (tests check the two agree).
PNG_KEYS = {"font_pt": "fishlib:smallest-font-pt", "dpi": "fishlib:dpi"}
OVERFLOW_TOLERANCE_PX = 1  #: scrollWidth may exceed clientWidth by this much (rounding)
REGRESSION_MARK = "NBVAL_CHECK_OUTPUT"
MIN_PAGE_CHARS = 200  #: article text (whitespace collapsed) below this is an empty page
MIN_INDEX_ENTRIES = 5  #: an index page lists at least this many entries

EXPLORER_PAGE = "book/explorer.html"
DEFAULT_JOBS = 2  #: --jobs: pages checked at once
EXPLORER_TIMEOUT_S = 10.0  #: default wait for the explorer to get ready (--explorer-timeout)
EXPLORER_ASSETS = ("_static/explorer.js", "_static/explorer.css")

# An alt text that only names the file: a path or name with an image suffix, or a hash.
FILE_LIKE_ALT = re.compile(r"\.(png|jpe?g|gif|svg|webp)$|^[0-9a-f]{12,}$", re.I)
EMPTY_ALTS = {"image", "figure", "img", "plot", "output", "png"}

# MyST that survived rendering: roles ({cite:p}`, {numref}`...), directive fences, colon fences,
# glue/numref/ref references without backticks.
RAW_MYST = [
    re.compile(r"\{[A-Za-z][\w.+-]*(?::[\w.+-]+)*\}`"),
    re.compile(r"(```|~~~)\s*\{"),
    re.compile(r"(?m)^\s*:::"),
    re.compile(r"\{(glue|glue:\w+|numref|ref|eq|doc|cite(:\w+)?)\}"),
]

# Errors that come from the toolchain, not from this book, each with the reason it is harmless.
# Matching errors are printed as "known" warnings; nothing else is filtered.
KNOWN_ISSUES = [
    (re.compile(r"Identifier 'THEBE_JS_URL' has already been declared"),
     "sphinx-thebe 0.3.1 under Sphinx 7.4 writes its inline config <script> twice; "
     "the first copy runs, the second only fails to redeclare the constants"),
    (re.compile(r"^HTTP 404 for http://127\.0\.0\.1:\d+/favicon\.ico$"),
     "Chromium asks for /favicon.ico by itself; the book declares no favicon"),
]

CHROMIUM_FLAGS = [
    "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
    "--disable-background-networking", "--disable-component-update", "--disable-sync",
    "--disable-dev-shm-usage",
    # Closed network: off-site hosts fail at once instead of waiting for DNS time-outs.
    "--host-resolver-rules=MAP * ~NOTFOUND , EXCLUDE 127.0.0.1",
]


def raw_myst(text: str) -> list[str]:
    """Snippets of ``text`` around MyST syntax that should have been rendered (one per spot)."""
    spans = sorted(m.span() for pattern in RAW_MYST for m in pattern.finditer(text))
    snippets, end = [], -1
    for start, stop in spans:
        if start < end:
            continue  # the same spot matched by a second pattern
        end = stop
        snippets.append(" ".join(text[max(0, start - 30):stop + 30].split()))
    return snippets


@dataclass
class PageReport:
    page: str
    errors: list[str] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)
    readability: list[str] = field(default_factory=list)  # errors or warnings (--readability)
    info: list[str] = field(default_factory=list)  # printed, never fatal (boxes scrolling at 400 px)
    # boxes that scroll in their own box, per window width: {"400": {"boxes": n, "source": m}}
    scrolling: dict[str, dict[str, int]] = field(default_factory=dict)
    figures: list[dict] = field(default_factory=list)  # text measurements, for the summary
    seconds: float = 0.0


# --------------------------------------------------------------------------- readability rules

def png_text(data: bytes) -> dict[str, str]:
    """The tEXt, zTXt and iTXt chunks of a PNG as a dict; ``ValueError`` if ``data`` is no PNG."""
    import struct
    import zlib

    if not data.startswith(b"\x89PNG\r\n\x1a\n"):
        raise ValueError("data is not a PNG (bad signature)")
    found, i = {}, 8
    while i + 8 <= len(data):
        (n,), kind = struct.unpack(">I", data[i:i + 4]), data[i + 4:i + 8]
        body = data[i + 8:i + 8 + n]
        i += 12 + n
        if kind == b"tEXt":
            key, _, value = body.partition(b"\0")
            found[key.decode("latin-1")] = value.decode("latin-1")
        elif kind == b"zTXt":
            key, _, rest = body.partition(b"\0")
            found[key.decode("latin-1")] = zlib.decompress(rest[1:]).decode("latin-1")
        elif kind == b"iTXt":
            key, _, rest = body.partition(b"\0")
            compressed, rest = rest[0], rest[2:]
            _lang, _, rest = rest.partition(b"\0")
            _translated, _, text = rest.partition(b"\0")
            found[key.decode("latin-1")] = (zlib.decompress(text) if compressed else text).decode("utf-8")
        elif kind == b"IEND":
            break
    return found


def figure_text_px(chunks: dict[str, str], shown_px: float, natural_px: float) -> float | None:
    """Smallest figure text on screen (CSS px), or None when the PNG does not say its font size."""
    try:
        pt, dpi = float(chunks[PNG_KEYS["font_pt"]]), float(chunks[PNG_KEYS["dpi"]])
    except (KeyError, ValueError):
        return None
    return pt * dpi / 72.0 * shown_px / natural_px


def _squash(text: str) -> str:
    """Letters and digits only, lower case: alt and caption compare whatever the markup made of
    spaces, punctuation and maths (MathJax renders ``$k_1$`` as the text ``k1``)."""
    return re.sub(r"[^0-9a-z]", "", text.lower())


def alt_problem(alt: str | None, caption: str | None) -> str | None:
    """Why an image's alt text is not a description taken from its caption (None if it is)."""
    alt = " ".join((alt or "").split())
    if not alt:
        return "no alt text"
    if FILE_LIKE_ALT.search(alt) or alt.lower() in EMPTY_ALTS:
        return f"alt text names no content: {alt[:60]!r}"
    if caption and _squash(alt) not in _squash(caption):
        return f"alt text {alt[:60]!r} is not taken from the caption {' '.join(caption.split())[:60]!r}"
    return None


# --------------------------------------------------------------------------- static pass

def toc_pages(toc_path: Path) -> list[str]:
    """HTML paths (relative to the build dir) of every ``root``/``file`` entry of a jb-book toc."""
    import yaml  # a jupyter-book dependency

    found: list[str] = []

    def walk(node):
        if isinstance(node, dict):
            for key in ("root", "file"):
                if isinstance(node.get(key), str):
                    found.append(node[key])
            if "glob" in node:
                raise ValueError(f"toc: 'glob' entries are not supported by {__file__}")
            for value in node.values():
                walk(value)
        elif isinstance(node, list):
            for value in node:
                walk(value)

    walk(yaml.safe_load(toc_path.read_text()))
    return [re.sub(r"\.(md|ipynb|rst)$", "", f) + ".html" for f in found]


class _Collect(HTMLParser):
    """Collect ids, internal references and meta-refresh targets of one page."""

    REF_ATTRS = {"a": "href", "link": "href", "img": "src", "script": "src", "iframe": "src",
                 "source": "src", "video": "src", "audio": "src", "embed": "src"}

    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.ids: set[str] = set()
        self.refs: list[tuple[str, str]] = []

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        for key in ("id", "name"):
            if attrs.get(key):
                self.ids.add(attrs[key])
        attr = self.REF_ATTRS.get(tag)
        if attr and attrs.get(attr):
            self.refs.append((tag, attrs[attr]))
        if tag == "meta" and (attrs.get("http-equiv") or "").lower() == "refresh":
            m = re.search(r"url=(.+)", attrs.get("content") or "", re.I)
            if m:
                self.refs.append(("meta-refresh", m.group(1).strip().strip("'\"")))


def is_offsite(url: str) -> bool:
    return bool(re.match(r"^[A-Za-z][A-Za-z0-9+.-]*:", url)) or url.startswith("//")


def static_checks(build: Path, expected: list[str]) -> tuple[list[str], dict[str, PageReport]]:
    """Toc/page consistency and internal link resolution. Returns (pages to open, reports)."""
    reports: dict[str, PageReport] = {}
    built = sorted(p.relative_to(build).as_posix() for p in build.rglob("*.html")
                   if not any(part.startswith("_") for part in p.relative_to(build).parts))

    def report(page):
        return reports.setdefault(page, PageReport(page))

    for page in expected:
        if page not in built:
            report(page).errors.append("listed in _toc.yml but missing from the build")
    for page in built:
        if page not in expected and page not in GENERATED_PAGES:
            report(page).errors.append("HTML page not listed in _toc.yml "
                                       "(a stale page? `make clean` removes old builds)")

    parsed: dict[str, _Collect] = {}
    for page in built:
        collector = _Collect()
        collector.feed((build / page).read_text(encoding="utf-8", errors="replace"))
        parsed[page] = collector

    for page, collector in parsed.items():
        for tag, ref in collector.refs:
            if is_offsite(ref):
                continue
            parts = urlsplit(ref)
            target = page
            if parts.path:
                target = posixpath.normpath(posixpath.join(posixpath.dirname(page),
                                                           unquote(parts.path)))
                if target.startswith(".."):
                    report(page).errors.append(f"<{tag}> {ref!r} points outside the site")
                    continue
                if (build / target).is_dir():
                    target = posixpath.join(target, "index.html")
                if not (build / target).is_file():
                    report(page).errors.append(f"broken <{tag}> {ref!r}: {target} does not exist")
                    continue
            anchor = unquote(parts.fragment)
            if anchor and target in parsed and anchor not in parsed[target].ids:
                report(page).errors.append(f"broken anchor in <{tag}> {ref!r}: no id {anchor!r} "
                                           f"in {target}")
    # The redirect page is only checked statically: its target is a page opened anyway.
    to_open = [p for p in built if p != "index.html"]
    return to_open, reports


# --------------------------------------------------------------------------- serving

def serve(directory: Path) -> tuple[http.server.ThreadingHTTPServer, str]:
    class Quiet(http.server.SimpleHTTPRequestHandler):
        def log_message(self, *args):
            pass

    handler = functools.partial(Quiet, directory=str(directory))
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    return server, f"http://127.0.0.1:{server.server_address[1]}/"


# --------------------------------------------------------------------------- browser

async def launch(playwright, executable: str, timeout: float):
    """Debian's chromium under Playwright (``executable_path``: no browser download)."""
    return await playwright.chromium.launch(executable_path=executable, args=CHROMIUM_FLAGS,
                                      timeout=timeout * 1000)


# Runs in the page: images, figures, captions and the rendered text of the article.
PAGE_PROBE = r"""
(async () => {
  const imgs = [...document.images];
  imgs.forEach(i => { i.loading = "eager"; });
  const loaded = Promise.all(imgs.map(i => i.decode().catch(() => null)));
  await Promise.race([loaded, new Promise(r => setTimeout(r, 5000))]);
  const hasImage = el => !!el && !!el.querySelector("img, svg, canvas, object, video, iframe");
  const figures = [...document.querySelectorAll("figure")]
    .filter(f => !hasImage(f)).map(f => f.id || f.textContent.trim().slice(0, 60));
  const captions = [...document.querySelectorAll("p > strong:first-child")]
    .filter(s => /^Figure\b/.test(s.textContent.trim()))
    .filter(s => !(s.parentElement.previousElementSibling &&
                   hasImage(s.parentElement.previousElementSibling)))
    .map(s => s.parentElement.textContent.trim().slice(0, 60));
  const main = (document.querySelector("main") || document.body).cloneNode(true);
  // Source code and literal code are meant to be shown verbatim; cell outputs are checked.
  main.querySelectorAll(".cell_input, script, style, pre, code").forEach(el => {
    if (!el.closest(".cell_output")) el.remove();
  });
  return {
    images: imgs.map(i => ({src: i.currentSrc || i.src, ok: i.complete && i.naturalWidth > 0})),
    figures, captions, text: main.textContent, title: document.title,
  };
})()
"""


# Runs in the page after PAGE_PROBE: what the readability rules need.
READABILITY_PROBE = r"""
(() => {
  const article = document.querySelector("article.bd-article") || document.querySelector("main")
                  || document.body;
  const short = t => Array.from((t || "").replace(/\s+/g, " ").trim()).slice(0, 60).join("");
  const captionOf = img => {
    const fig = img.closest("figure");
    if (fig) { const c = fig.querySelector("figcaption"); return c ? c.textContent : null; }
    // the book's "**Figure: ...**" paragraph right after the block holding the image
    for (let el = img; el && el !== article; el = el.parentElement) {
      const next = el.nextElementSibling;
      const strong = next && next.matches("p") && next.querySelector(":scope > strong:first-child");
      if (strong && /^Figure\b/.test(strong.textContent.trim())) return next.textContent;
      if (next) return null;
    }
    return null;
  };
  const figures = [...article.querySelectorAll("img")]
    .filter(i => i.closest(".cell_output, figure"))
    .map(i => {
      const fig = i.closest("figure"), caption = captionOf(i);
      return {src: i.currentSrc || i.src, natural: i.naturalWidth,
              shown: i.getBoundingClientRect().width, alt: i.getAttribute("alt"), caption,
              name: (fig && fig.id) || short(caption) || (i.getAttribute("src") || "").split("/").pop()};
    });
  const cells = [...document.querySelectorAll(".cell")]
    .filter(c => c.innerHTML.includes("NBVAL_CHECK_OUTPUT"));
  const clone = article.cloneNode(true);
  clone.querySelectorAll("script, style, .headerlink").forEach(el => el.remove());
  return {
    figures,
    regression: document.body.innerHTML.split("NBVAL_CHECK_OUTPUT").length - 1,
    regressionCells: cells.map(c => c.id || short(c.textContent)),
    chars: clone.textContent.replace(/\s+/g, " ").trim().length,
    indexEntries: article.querySelectorAll("table.indextable li").length,
  };
})()
"""

# Runs in the page: every box wider than its content allows (see the module docstring).
# MathJax's own parts (inside mjx-container) clip by design (stretchy delimiters); the maths is
# judged by its container. Source code (cell inputs, literal blocks) is reported apart.
OVERFLOW_PROBE = r"""
(tol) => {
  const article = document.querySelector("article.bd-article") || document.querySelector("main")
                  || document.body;
  const found = new Map();
  const note = el => {
    const d = el.scrollWidth - el.clientWidth;
    if (d > tol && el.clientWidth > 0) found.set(el, d);
  };
  for (const t of article.querySelectorAll("table, .cell_output, .output pre, .cell_output pre")) {
    for (let el = t; el && el !== article && !el.matches("section, article, main");
         el = el.parentElement) note(el);
  }
  for (const el of article.querySelectorAll("*")) {
    if (el.parentElement && el.parentElement.closest("mjx-container")) continue;
    if (getComputedStyle(el).overflowX !== "visible") note(el);
  }
  const source = el => !!el.closest(".cell_input") ||
                       (!!el.closest("div.highlight, pre") && !el.closest(".cell_output"));
  // a few words of the box: what is rendered (no <style> text), maths by its MathML text
  const snippet = el => Array.from(((el.closest("mjx-container, .math") ? el.textContent : el.innerText)
                                    || "").replace(/\s+/g, " ").trim()).slice(0, 40).join("");
  const describe = el => {
    const cls = [...el.classList].slice(0, 3).map(c => "." + c).join("");
    const part = el.closest(".cell_output") ? " (cell output)" : el.closest(".cell_input") ? " (cell input)"
               : el.closest("mjx-container, .math") ? " (maths)" : "";
    const inner = el.matches("table") ? "" : el.querySelector("table") ? " holding a table"
                : el.querySelector("pre") ? " holding a pre" : "";
    const where = el.closest("section");
    return `<${el.tagName.toLowerCase()}${el.id ? "#" + el.id : ""}${cls}>${part}${inner}` +
           (where && where.id ? ` in #${where.id}` : "") +
           ` '${snippet(el)}'`;
  };
  // the innermost overflowing boxes: an outer one only repeats its child's overflow
  const boxes = [...found.keys()].filter(el => ![...found.keys()].some(o => o !== el && el.contains(o)));
  const out = boxes.map(el => ({what: describe(el), by: found.get(el), width: el.clientWidth,
                                source: source(el)}));
  // what pushes the page wider: the outermost elements ending past the window's right edge
  // that no scrolling or clipping box of their own holds (html and body clip for the window;
  // fixed elements do not widen the page)
  const edge = document.documentElement.clientWidth;
  const held = el => {
    for (let a = el; a && a !== document.body && a !== document.documentElement; a = a.parentElement) {
      const st = getComputedStyle(a);
      if (st.position === "fixed" || (a !== el && st.overflowX !== "visible")) return true;
    }
    return false;
  };
  const past = [...document.body.querySelectorAll("*")]
    .map(el => [el, el.getBoundingClientRect().right - edge])
    .filter(([el, d]) => d > tol && !(el.parentElement && el.parentElement.closest("mjx-container")) && !held(el));
  const pushers = past.filter(([el]) => !past.some(([o]) => o !== el && o.contains(el)))
    .map(([el, d]) => ({what: describe(el), by: Math.round(d)}));
  const page = document.documentElement.scrollWidth - window.innerWidth;
  if (page > tol || pushers.length)
    out.push({what: "the page itself (sideways scrolling)", by: Math.max(page, 0), width: window.innerWidth,
              source: false, page: true, scrolls: page > tol, pushers});
  return out;
}
"""


def _stack_url(stack: str) -> tuple[str, str]:
    """(url, line) of the first frame of a JavaScript stack, ("", "?") when it has none."""
    m = re.search(r"\bat (?:.*? \()?((?:https?|file|data|blob):[^\s)]*?):(\d+):\d+\)?\s*$",
                  stack or "", re.M)
    return (m.group(1), m.group(2)) if m else ("", "?")


class PageEvents:
    """What a page reports while it loads: failed requests, HTTP errors, exceptions, console errors.

    Each finding is kept with the URL of its source, so that :func:`classify` can tell the
    site's own defects (errors) from off-site ones (warnings).
    """

    def __init__(self, page):
        self.found: list[tuple[str, str]] = []  # (source url, message)
        self.status: dict[str, int] = {}  # url -> HTTP status of every response
        self.inflight: set = set()  # requests sent and neither finished nor failed
        self.last_traffic = time.monotonic()  # when a request last started or ended
        page.on("request", self._sent)
        page.on("requestfinished", self._done)
        page.on("requestfailed", self._failed)
        page.on("response", self._response)
        page.on("pageerror", self._exception)
        page.on("console", self._console)

    def _sent(self, request):
        self.inflight.add(request)
        self.last_traffic = time.monotonic()

    def _done(self, request):
        self.inflight.discard(request)
        self.last_traffic = time.monotonic()

    def _failed(self, request):
        self._done(request)
        error = request.failure or ""
        if "ERR_ABORTED" in error:
            return  # cancelled by the page itself (navigation, a superseded request)
        self.found.append((request.url, f"failed to load {request.url}: {error}"))

    def _response(self, response):
        self.status[response.url] = response.status
        if response.status >= 400:
            self.found.append((response.url, f"HTTP {response.status} for {response.url}"))

    def _exception(self, error):
        url, line = _stack_url(error.stack)
        first = (error.message or error.name or "").splitlines()
        self.found.append((url, f"uncaught exception ({url or 'no url'}:{line}): "
                                f"{error.name + ': ' if error.name else ''}{first[0] if first else ''}"))

    def _console(self, message):
        if message.type not in ("error", "assert"):
            return
        url = message.location.get("url", "") if message.location else ""
        if not message.args:
            # Playwright forwards the browser's own log entries (no arguments) as console
            # messages; its network entries repeat the request failures reported above.
            if message.text.startswith("Failed to load resource"):
                return
            self.found.append((url, f"browser log: {message.text}"))
            return
        self.found.append((url, f"console.error ({url or 'no url'}): {message.text[:200]}"))


def classify(found: list[tuple[str, str]], site: str, report: PageReport):
    """Errors for findings from the site (or from nowhere), warnings for off-site ones."""
    for url, message in dict.fromkeys(found):  # a request retried by the page is one finding
        offsite = url and not url.startswith(site) and not url.startswith(("data:", "blob:"))
        (report.warnings if offsite else report.errors).append(message)


@dataclass
class Tab:
    """The one tab a job opens every page in, what it reports, and its DevTools session."""
    page: object
    events: PageEvents
    cdp: object


async def open_page(browser, timeout: float) -> Tab:
    """One tab (in a context of its own) for every page a job opens, with the browser cache off
    (each page loads all it needs)."""
    context = await browser.new_context(viewport={"width": WIDE, "height": HEIGHT})
    page = await context.new_page()
    page.set_default_timeout(timeout * 1000)
    cdp = await context.new_cdp_session(page)
    await cdp.send("Network.setCacheDisabled", {"cacheDisabled": True})
    return Tab(page, PageEvents(page), cdp)


def shot_path(folder: Path, page_path: str) -> Path:
    """``book/model.html`` -> ``folder/book-model.png``: one flat folder per window width."""
    return folder / (page_path.removesuffix(".html").replace("/", "-") + ".png")


async def screenshot(tab: Tab, path: Path, width: int) -> None:
    """The whole page (up to :data:`MAX_SHOT_PX` high) as a PNG at ``path``.

    Chromium's own capture with ``optimizeForSpeed`` (faster zlib, files about a quarter
    larger, still lossless): two thirds of the CPU time of Playwright's ``page.screenshot``,
    which is most of this check's time. The page is ready (:func:`settle`) before it is taken.
    """
    import base64

    height = await tab.page.evaluate("document.documentElement.scrollHeight")
    clip = {"x": 0, "y": 0, "width": width, "height": max(HEIGHT, min(height, MAX_SHOT_PX)), "scale": 1}
    shot = await tab.cdp.send("Page.captureScreenshot", {"format": "png", "clip": clip,
                                                         "captureBeyondViewport": True, "optimizeForSpeed": True})
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(base64.b64decode(shot["data"]))


class ImageFetcher:
    """The bytes of the site's images over HTTP (or from ``data:`` URIs), each fetched once."""

    def __init__(self, site: str):
        self.site, self.cache = site, {}

    def __call__(self, src: str) -> bytes | None:
        if src not in self.cache:
            self.cache[src] = self._get(src)
        return self.cache[src]

    def _get(self, src: str) -> bytes | None:
        import base64
        import urllib.request

        if src.startswith("data:"):
            head, _, payload = src.partition(",")
            return base64.b64decode(payload) if head.endswith(";base64") else unquote(payload).encode()
        if not src.startswith(self.site):
            return None  # off-site: not ours to measure
        try:
            with urllib.request.urlopen(src, timeout=10) as r:
                return r.read()
        except OSError:
            return None


def readability(result: dict, page_path: str, fetch, report: PageReport) -> None:
    """Apply the readability rules to what READABILITY_PROBE found on one page."""
    for fig in result["figures"]:
        where = f"figure {fig['name']!r}"
        problem = alt_problem(fig["alt"], fig["caption"])
        if problem:
            report.readability.append(f"{where}: {problem}")
        if not fig["shown"] or not fig["natural"]:
            report.warnings.append(f"unmeasured {where}: not displayed at load")
            continue
        data = fetch(fig["src"])
        try:
            px = figure_text_px(png_text(data), fig["shown"], fig["natural"]) if data else None
        except ValueError:
            px = None
        if px is None:
            report.warnings.append(f"unmeasured {where}: its image carries no font size and dpi "
                                   f"(PNG chunks {PNG_KEYS['font_pt']}, {PNG_KEYS['dpi']}: "
                                   f"call fishlib.style.use() after importing pyplot)")
            continue
        report.figures.append({"figure": fig["name"], "px": round(px, 2),
                               "shown": round(fig["shown"], 1), "natural": fig["natural"]})
        if px < MIN_FIGURE_TEXT_PX - 1e-9:
            report.readability.append(
                f"{where}: smallest text {px:.1f} px on screen < {MIN_FIGURE_TEXT_PX:g} px "
                f"(shown {fig['shown']:.0f} of {fig['natural']} px)")
    if result["regression"]:
        cells = ", ".join(repr(c) for c in result["regressionCells"][:3]) or "outside any cell"
        report.readability.append(
            f"{REGRESSION_MARK} shows {result['regression']} time(s) (regression-test cells must be "
            f"tagged remove-input or remove-cell): {cells}")
    if page_path not in NO_CONTENT_PAGES and result["chars"] < MIN_PAGE_CHARS:
        report.readability.append(f"empty page: {result['chars']} characters of article text "
                                  f"(< {MIN_PAGE_CHARS})")
    if posixpath.basename(page_path) == INDEX_PAGE and result["indexEntries"] < MIN_INDEX_ENTRIES:
        report.readability.append(f"empty index: {result['indexEntries']} entries (< {MIN_INDEX_ENTRIES}; "
                                  "add {index} entries for the main terms, or drop the index)")


MAX_PUSHERS = 3  #: elements named as pushing the page wider, per page


def _page_message(o: dict) -> str:
    """The page's own overflow, with the elements that push it (each: how far past the edge)."""
    named = "; ".join(f"{p['what']} ends {p['by']} px past the window"
                      for p in sorted(o["pushers"], key=lambda p: -p["by"])[:MAX_PUSHERS])
    more = len(o["pushers"]) - MAX_PUSHERS
    named += f" (and {more} more)" if more > 0 else ""
    if not o["scrolls"]:  # html or body clip: the page does not scroll, the reader loses the text
        return f"the page cuts off what ends past its {o['width']} px window: {named}"
    return (f"{o['what']} is {o['by']} px wider than its {o['width']} px box"
            + (f", pushed by {named}" if named else ""))


async def overflow(page, cut_off: bool = True) -> tuple[list[str], list[str], list[str]]:
    """(boxes wider than their column, source-code blocks wider than theirs, the page's own), as messages.

    The page's own overflow (at most one message) is the document scrolling sideways, or an
    element ending past the window that no box of its own scrolls or clips (that last only
    with ``cut_off``: html or body clipping it); the message names the elements that push it.
    """
    found = await page.evaluate(OVERFLOW_PROBE, OVERFLOW_TOLERANCE_PX)
    boxes = [o for o in found if not o.get("page")]
    say = [f"{o['what']} is {o['by']} px wider than its {o['width']} px box" for o in boxes]
    return ([m for m, o in zip(say, boxes) if not o["source"]],
            [m for m, o in zip(say, boxes) if o["source"]],
            [_page_message(o) for o in found if o.get("page") and (o["scrolls"] or cut_off)])


async def check_explorer(page, events: PageEvents, site: str, report: PageReport,
                         ready_timeout: float = EXPLORER_TIMEOUT_S) -> None:
    """The explorer as a reader meets it: assets load, it draws, a severe spike shows the note.

    ``ready_timeout`` (s) bounds each wait: for ``data-ready`` and for the note after the spike.
    """
    from playwright.async_api import Error as PlaywrightError
    from playwright.async_api import TimeoutError as PlaywrightTimeout

    for asset in EXPLORER_ASSETS:
        status = [st for url, st in events.status.items() if urlsplit(url).path == "/" + asset]
        if status != [200] * len(status) or not status:
            report.errors.append(f"explorer: {asset} " + (f"HTTP {status}" if status else "not requested"))
    try:
        await page.wait_for_selector('.fishlib-explorer[data-ready="1"]', state="attached",
                                     timeout=ready_timeout * 1000)
    except PlaywrightError:
        report.errors.append(f'explorer: .fishlib-explorer[data-ready="1"] not set within {ready_timeout:g} s')
        return
    if await page.locator(".fx-nojs").evaluate_all("els => els.some(e => e.checkVisibility())"):
        report.errors.append("explorer: the no-JavaScript fallback .fx-nojs is still visible")
    drawn = await page.evaluate("""() => [...document.querySelectorAll("svg.fx-svg")].map(svg =>
        [...svg.querySelectorAll("polyline")].filter(p => /(^|\\s)fx-w\\d/.test(p.className.baseVal)
         && (p.getAttribute("points") || "").trim().split(/\\s+/).length >= 2).length)""")
    # weight, feeding, deaths and the water (book/_static/explorer.js)
    if len(drawn) != EXPLORER_PANELS:
        report.errors.append(f"explorer: {len(drawn)} svg.fx-svg panels, expected {EXPLORER_PANELS}")
    if not sum(drawn):
        report.errors.append("explorer: no weight curve (polyline.fx-w*) drawn")
    try:
        await page.locator("input[name=height]").first.press("End")
        try:  # the note shows as soon as the page has redrawn
            await page.locator(".fx-note").first.wait_for(state="visible", timeout=ready_timeout * 1000)
        except PlaywrightTimeout:
            pass
        visible = await page.locator(".fx-note").first.is_visible()
    except PlaywrightError as e:
        report.errors.append(f"explorer: could not move the spike-height slider: {e.message.splitlines()[0]}")
        return
    if not visible:
        report.errors.append("explorer: after End on the spike height, the few-survivors note .fx-note "
                             "is not visible")
    elif not any(e.startswith("explorer:") for e in report.errors):
        report.info.append(f"explorer: assets HTTP 200, ready, {len(drawn)} panels "
                           f"({sum(drawn)} weight curves), the few-survivors note shows after a severe spike")


async def check_page(tab: Tab, site: str, page_path: str, timeout: float,
                     screenshots: Path | None, fetch=None,
                     explorer_timeout: float = EXPLORER_TIMEOUT_S) -> PageReport:
    """Open one page of the site in ``tab`` and probe it.

    The page is loaded and probed at :data:`WIDE` px, then made :data:`NARROW` px wide for its
    screenshot and the page's own overflow at that width, then wide again for the explorer's check.
    """
    from playwright.async_api import Error as PlaywrightError
    from playwright.async_api import TimeoutError as PlaywrightTimeout

    page, events = tab.page, tab.events
    report = PageReport(page_path)
    fetch = fetch or ImageFetcher(site)
    start = time.monotonic()
    events.found.clear()
    events.status.clear()
    await page.set_viewport_size({"width": WIDE, "height": HEIGHT})
    try:
        await page.goto(site + page_path, wait_until="load", timeout=timeout * 1000)
    except PlaywrightTimeout:
        report.errors.append(f"load event not fired within {timeout} s")
    except PlaywrightError as e:
        report.errors.append(f"navigation failed: {e.message.splitlines()[0]}")
        return report
    pending = await settle(page, events, cap=READY_CAP_S)
    if pending:
        report.warnings.append(f"not ready within {READY_CAP_S:g} s at {WIDE} px (waiting on {pending}); "
                               "probed as it was")
    try:
        result = await page.evaluate(PAGE_PROBE)
        details = await page.evaluate(READABILITY_PROBE)
        wide, wide_source, wide_page = await overflow(page, cut_off=False)  # the rule as it was
    except PlaywrightError as e:
        report.errors.append(f"page probe failed: {e.message.splitlines()[0]}")
    else:
        for img in result["images"]:
            if not img["ok"]:
                (report.warnings if is_offsite(img["src"]) and not img["src"].startswith(site)
                 else report.errors).append(f"image did not load (naturalWidth 0): {img['src']}")
        for fig in result["figures"]:
            report.errors.append(f"<figure> without an image: {fig!r}")
        for cap in result["captions"]:
            report.errors.append(f"figure caption with no image right above it: {cap!r}")
        for snippet in raw_myst(result["text"]):
            report.errors.append(f"raw MyST in rendered text: {snippet!r}")
        readability(details, page_path, fetch, report)
        report.readability += [f"overflow at {WIDE} px: {o}" for o in wide + wide_page]
        if wide_source:  # long source lines scroll; not a rule, but worth a look
            report.info.append(f"source code wider than its column at {WIDE} px: {len(wide_source)} "
                               f"block(s), e.g. {wide_source[0]}")
    probed = time.monotonic()
    if screenshots is not None:
        await screenshot(tab, shot_path(screenshots / str(WIDE), page_path), WIDE)
    # The narrow window: the same page made narrower, not loaded again. For this book that is
    # what a phone's fresh load shows: the layout is CSS media queries, which apply on resize;
    # MathJax's output does not depend on the width (v3 breaks no lines); the images have no
    # srcset; the theme's scripts read the width only on a click, and the explorer redraws on
    # resize (that it does is checked here: it is checked after this round trip). Errors while
    # narrow count like any other.
    try:
        await page.set_viewport_size({"width": NARROW, "height": HEIGHT})
        pending = await settle(page, events, cap=READY_CAP_S / 2)
        if pending:
            report.info.append(f"not ready within {READY_CAP_S / 2:g} s at {NARROW} px "
                               f"(waiting on {pending}); measured as it was")
        narrow, narrow_source, narrow_page = await overflow(page)
        # on a phone only the page must not scroll sideways; a table or an output that
        # scrolls in its own box is information, as source code is at both widths
        report.readability += [f"overflow at {NARROW} px: {o}" for o in narrow_page]
        report.scrolling[str(NARROW)] = {"boxes": len(narrow), "source": len(narrow_source)}
        widest = lambda ms: max(ms, key=lambda m: int(re.findall(r" is (\d+) px wider", m)[-1]))  # noqa: E731
        if narrow:
            report.info.append(f"scrolls in its own box at {NARROW} px: {len(narrow)} table(s) or "
                               f"output(s), e.g. {widest(narrow)}")
        if narrow_source:
            report.info.append(f"source code wider than its column at {NARROW} px: {len(narrow_source)} "
                               f"block(s), e.g. {widest(narrow_source)}")
        if screenshots is not None:
            await screenshot(tab, shot_path(screenshots / str(NARROW), page_path), NARROW)
    except PlaywrightError as e:
        report.info.append(f"not checked at {NARROW} px: {e.message.splitlines()[0]}")
    finally:
        await page.set_viewport_size({"width": WIDE, "height": HEIGHT})
    if await page.locator(".fishlib-explorer").count() or page_path == EXPLORER_PAGE:
        await settle(page, events, cap=READY_CAP_S / 2)  # back at the wide window
        await check_explorer(page, events, site, report, explorer_timeout)
    late = LATE_ERRORS_S - (time.monotonic() - probed)
    if late > 0:  # late errors (e.g. from timers) still count; the screenshots' time counts too
        await asyncio.sleep(late)
    classify(events.found, site, report)
    for message in list(report.errors):
        for pattern, reason in KNOWN_ISSUES:
            match = pattern.search(message)
            if match:
                report.errors.remove(message)
                report.warnings.append(f"known issue, {match.group(0)!r}: {reason}")
                break
    report.seconds = time.monotonic() - start
    return report


# Runs in the page: resolves when the page is drawn as a reader sees it (load fired, MathJax's
# first typeset done, every image loaded and decoded, every web font loaded, every finite CSS
# transition or animation finished, a frame painted), with "" -- or, after ``capMs``, with the
# name of the step still waited on.
READY_PROBE = r"""
async (capMs) => {
  let step = "the load event";
  const frame = () => new Promise(r => requestAnimationFrame(() => r()));
  const ready = (async () => {
    if (document.readyState !== "complete")
      await new Promise(r => window.addEventListener("load", r, {once: true}));
    step = "MathJax's first typeset";
    const mj = window.MathJax;  // only the config object when MathJax did not load
    if (mj && mj.startup && mj.startup.promise) await mj.startup.promise.catch(() => null);
    step = "images";
    const imgs = [...document.images];
    imgs.forEach(i => { i.loading = "eager"; });
    await Promise.all(imgs.map(i => i.decode().catch(() => null)));  // rejects: broken, judged later
    step = "web fonts";
    await frame();  // the typeset maths is laid out (its fonts requested), a resize applied
    await document.fonts.ready;
    step = "CSS transitions";  // e.g. the sidebar sliding out when the window gets narrow
    const finite = a => a.effect && a.effect.getComputedTiming().endTime < Infinity;
    await Promise.all(document.getAnimations().filter(finite).map(a => a.finished.catch(() => null)));
    await frame();
    return "";
  })();
  return Promise.race([ready, new Promise(r => setTimeout(() => r(step), capMs))]);
}
"""
READY_CAP_S = 4.0  #: longest wait for a page to get ready (s); the check goes on after it
QUIET_S = 0.1  #: after the page is ready, no request may start or end for this long
LATE_ERRORS_S = 0.2  #: errors this long after the probes (e.g. from timers) still count


async def settle(page, events: PageEvents, cap: float) -> str:
    """Wait until the page is ready (:data:`READY_PROBE`) and the network has been quiet for
    :data:`QUIET_S`, at most ``cap`` seconds; "" or what was still awaited at the cap.

    Explicit readiness, not Playwright's "networkidle" (500 ms without traffic, every time):
    what the probes and screenshots need is known, and waiting for exactly that is faster.
    """
    from playwright.async_api import Error as PlaywrightError

    start = time.monotonic()
    try:
        pending = await page.evaluate(READY_PROBE, cap * 1000)
    except PlaywrightError as e:
        return f"readiness probe failed: {e.message.splitlines()[0]}"
    while not pending:
        now = time.monotonic()
        if not events.inflight and now - events.last_traffic >= QUIET_S:
            break
        if now - start >= cap:
            pending = f"{len(events.inflight)} request(s) in flight"
            break
        await asyncio.sleep(0.02)
    return pending


def find_chromium(explicit: str | None) -> str | None:
    for name in ([explicit] if explicit else []) + ["chromium", "chromium-browser", "google-chrome"]:
        path = shutil.which(name)
        if path:
            return path
    return None


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("build", nargs="?", default="_build/html", type=Path)
    ap.add_argument("--toc", default="_toc.yml", type=Path)
    ap.add_argument("--screenshots", default="_build/screenshots", type=Path)
    ap.add_argument("--no-screenshots", action="store_true", help="check every page without saving screenshots")
    ap.add_argument("--chromium", default=os.environ.get("CHROMIUM"))
    ap.add_argument("--page-timeout", type=float, default=30.0)
    ap.add_argument("--readability", choices=("error", "warn"), default="error",
                    help="whether the readability rules fail the check (error) or only warn")
    ap.add_argument("--total-timeout", type=float, default=900.0,
                    help="give up (and fail) on the pages not yet opened after this many seconds")
    ap.add_argument("--no-browser", action="store_true", help="static checks only")
    ap.add_argument("--jobs", type=int, default=DEFAULT_JOBS,
                    help=f"pages opened at once, each in a tab of its own (default {DEFAULT_JOBS})")
    ap.add_argument("--explorer-timeout", type=float, default=EXPLORER_TIMEOUT_S,
                    help=f"seconds the explorer may take to get ready (default {EXPLORER_TIMEOUT_S:g})")
    ap.add_argument("--json", type=Path, help="also write the findings as JSON here")
    args = ap.parse_args(argv)
    if args.no_screenshots:
        args.screenshots = None
    if args.jobs < 1:
        ap.error(f"--jobs must be at least 1, got {args.jobs}")
    if args.explorer_timeout <= 0:
        ap.error(f"--explorer-timeout must be positive, got {args.explorer_timeout}")

    t0 = time.monotonic()
    if not (args.build / "index.html").is_file():
        print(f"check_site: no build at {args.build} (run `make book` first)", file=sys.stderr)
        return 2
    expected = toc_pages(args.toc)
    to_open, reports = static_checks(args.build, expected)

    if not args.no_browser:
        chromium = find_chromium(args.chromium)
        if chromium is None:
            print("check_site: chromium not found (apt-get install chromium)", file=sys.stderr)
            return 2
        server, site = serve(args.build)
        try:
            opened, failed = check_pages(to_open, site, chromium, args, t0)
        finally:
            server.shutdown()
            server.server_close()
        if failed:
            print(f"check_site: chromium did not start: {failed[0]}", file=sys.stderr)
            return 2
        for page in to_open:
            r = opened[page]
            old = reports.setdefault(page, PageReport(page))
            for name in ("errors", "warnings", "readability", "info", "figures"):
                getattr(old, name).extend(getattr(r, name))
            old.scrolling.update(r.scrolling)
            old.seconds = r.seconds

    return summarise(reports, to_open, args, time.monotonic() - t0)


def check_pages(to_open: list[str], site: str, chromium: str, args,
                t0: float) -> tuple[dict[str, PageReport], list[str]]:
    """Open ``to_open``, ``args.jobs`` pages at once; (report of every page, launch failures).

    One Playwright; each job is a chromium of its own with one tab, taking the next page off
    a shared list, largest first so that no long page is left for the end. (Tabs of one
    chromium share its compositor, which draws the screenshots: two chromiums check the book
    in about three quarters of the time two tabs of one take.) Pages are independent (a fresh navigation,
    the cache off), so the order they are opened in changes nothing; the summary prints them
    sorted.
    """
    return asyncio.run(_check_pages(to_open, site, chromium, args, t0))


async def _check_pages(to_open, site, chromium, args, t0):
    from playwright.async_api import Error as PlaywrightError
    from playwright.async_api import async_playwright

    todo = sorted(to_open, key=lambda p: -(args.build / p).stat().st_size)
    todo.reverse()  # pop() takes the largest first
    done: dict[str, PageReport] = {}
    fetch = ImageFetcher(site)

    failed: list[str] = []

    async def job(playwright):
        try:
            browser = await launch(playwright, chromium, timeout=args.page_timeout)
        except PlaywrightError as e:
            failed.append(e.message)
            return
        tab = await open_page(browser, args.page_timeout)
        while todo:
            page = todo.pop()
            if time.monotonic() - t0 > args.total_timeout:
                done[page] = PageReport(page, errors=[
                    f"not opened: the check ran past --total-timeout {args.total_timeout} s"])
                continue
            try:
                done[page] = await check_page(tab, site, page, args.page_timeout, args.screenshots,
                                              fetch, args.explorer_timeout)
            except PlaywrightError as e:  # a crash is this page's error, not the run's end
                done[page] = PageReport(page, errors=[f"check failed: {e.message.splitlines()[0]}"])
                await tab.page.context.close()
                tab = await open_page(browser, args.page_timeout)
        await browser.close()

    async with async_playwright() as playwright:
        await asyncio.gather(*(job(playwright) for _ in range(max(1, min(args.jobs, len(to_open))))))
    return done, failed


def summarise(reports: dict[str, PageReport], opened: list[str], args, seconds: float) -> int:
    """Print the findings page by page, then the grouped warnings; write the JSON; exit status."""
    for r in reports.values():  # text cut in the page may hold half a surrogate pair
        for name in ("errors", "warnings", "readability", "info"):
            setattr(r, name, [m.encode("utf-8", "replace").decode("utf-8") for m in getattr(r, name)])
    n_err = n_read = 0
    warned: dict[str, list[str]] = {}
    info: list[str] = []
    for page in sorted(set(opened) | set(reports)):
        r = reports.get(page, PageReport(page))
        read = [f"readability: {m}" for m in r.readability]
        fatal = r.errors + (read if args.readability == "error" else [])
        n_err += len(fatal)
        n_read += len(read)
        print(f"{'FAIL' if fatal else 'ok  '} {page} ({r.seconds:.1f} s)")
        for e in fatal:
            print(f"     error: {e}")
        for w in r.warnings + (read if args.readability == "warn" else []):
            # The same CDN failure shows on many pages: print it once, with the pages.
            warned.setdefault(re.sub(r"http://127\.0\.0\.1:\d+/", "/", w), []).append(page)
        info += [f"{page}: {m}" for m in r.info]
    for w, pages in sorted(warned.items()):
        where = pages[0] if len(pages) == 1 else f"{len(pages)} pages"
        print(f"warning ({where}): {w}")
    for line in info:
        print(f"info {line}")
    measured = [(f["px"], page, f["figure"]) for page, r in reports.items() for f in r.figures]
    unmeasured = sum(w.startswith("unmeasured ") for r in reports.values() for w in r.warnings)
    if measured:
        px, page, fig = min(measured)
        print(f"figure text: {len(measured)} figures measured, smallest {px:.1f} px "
              f"({page}, {fig!r}); {unmeasured} unmeasured")
    elif unmeasured:
        print(f"figure text: no figure measured; {unmeasured} unmeasured")
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps({p: vars(r) for p, r in reports.items()}, indent=1))
    print(f"check_site: {len(opened)} pages, {n_err} errors ({n_read} readability findings, "
          f"--readability {args.readability}), {len(warned)} distinct warnings, {seconds:.1f} s")
    return 1 if n_err else 0


if __name__ == "__main__":
    sys.exit(main())
