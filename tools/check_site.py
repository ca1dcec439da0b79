#!/usr/bin/env python3
"""Check the built HTML book the way a reader sees it: in headless Chromium.

Usage: python tools/check_site.py [_build/html] [--toc _toc.yml] [--screenshots _build/screenshots]

Two passes over ``_build/html``:

1. Static (stdlib only): every page in ``_toc.yml`` was built, no stray HTML page exists,
   and every internal ``href``/``src`` (and ``#anchor``) resolves to a file (an id) in the build.
2. Browser: the site is served on 127.0.0.1 (a random free port) and every page is opened in
   Debian's ``chromium`` driven by Playwright (``executable_path``, so Playwright downloads no
   browser of its own; never run ``playwright install``), one tab with the cache off.
   Fails on uncaught exceptions / console errors from site scripts, site
   resources that fail to load, images that did not decode (naturalWidth 0), ``<figure>``
   elements without an image, "**Figure: ...**" captions with no image right above them, and
   raw MyST syntax left in the rendered text.

Off-site resources (MathJax, require.js, the ipywidget embed manager from CDNs) are made to fail
fast and deterministically with ``--host-resolver-rules`` (every host but 127.0.0.1 resolves to
NOTFOUND), so CI does not depend on a CDN being up.  Their failures, and console errors or
exceptions whose source URL is off-site, are *warnings*: printed, never fatal.  Everything whose
source is on the site, or has no source URL, is an error.

Exit status: 0 clean, 1 defects found, 2 could not run (no build, no chromium).
"""
from __future__ import annotations

import argparse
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
GENERATED_PAGES = {"index.html", "genindex.html", "search.html", "py-modindex.html"}
# Pages whose screenshots CI keeps (the toc root is saved as index.png).
SCREENSHOT_PAGES = {"book/explorer.html": "explorer.png", "book/results.html": "results.png",
                    "book/status.html": "status.png"}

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
    seconds: float = 0.0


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

def launch(playwright, executable: str, timeout: float):
    """Debian's chromium under Playwright (``executable_path``: no browser download)."""
    return playwright.chromium.launch(executable_path=executable, args=CHROMIUM_FLAGS,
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
        page.on("requestfailed", self._failed)
        page.on("response", self._response)
        page.on("pageerror", self._exception)
        page.on("console", self._console)

    def _failed(self, request):
        error = request.failure or ""
        if "ERR_ABORTED" in error:
            return  # cancelled by the page itself (navigation, a superseded request)
        self.found.append((request.url, f"failed to load {request.url}: {error}"))

    def _response(self, response):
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


def open_page(browser, timeout: float):
    """One tab for every page, with the browser cache off (each page loads all it needs)."""
    context = browser.new_context(viewport={"width": 1280, "height": 900})
    page = context.new_page()
    page.set_default_timeout(timeout * 1000)
    context.new_cdp_session(page).send("Network.setCacheDisabled", {"cacheDisabled": True})
    return page, PageEvents(page)


def check_page(page, events: PageEvents, site: str, page_path: str, timeout: float,
               screenshot: Path | None) -> PageReport:
    """Open one page of the site in ``page`` and probe it; ``events`` collects what it reports."""
    from playwright.sync_api import Error as PlaywrightError
    from playwright.sync_api import TimeoutError as PlaywrightTimeout

    report = PageReport(page_path)
    start = time.monotonic()
    events.found.clear()
    try:
        page.goto(site + page_path, wait_until="load", timeout=timeout * 1000)
    except PlaywrightTimeout:
        report.errors.append(f"load event not fired within {timeout} s")
    except PlaywrightError as e:
        report.errors.append(f"navigation failed: {e.message.splitlines()[0]}")
        return report
    settle(page, cap=4.0)
    try:
        result = page.evaluate(PAGE_PROBE)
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
    page.wait_for_timeout(200)  # late errors (e.g. from timers) still count
    settle(page, cap=1.0)
    classify(events.found, site, report)
    for message in list(report.errors):
        for pattern, reason in KNOWN_ISSUES:
            match = pattern.search(message)
            if match:
                report.errors.remove(message)
                report.warnings.append(f"known issue, {match.group(0)!r}: {reason}")
                break
    if screenshot is not None:
        height = page.evaluate("document.documentElement.scrollHeight")
        screenshot.parent.mkdir(parents=True, exist_ok=True)
        page.screenshot(path=screenshot, full_page=True, timeout=timeout * 1000,
                        clip={"x": 0, "y": 0, "width": 1280, "height": max(900, min(height, 8000))})
    report.seconds = time.monotonic() - start
    return report


def settle(page, cap: float):
    """Wait until no request has been in flight for 0.5 s, or ``cap`` seconds have passed."""
    from playwright.sync_api import TimeoutError as PlaywrightTimeout

    try:
        page.wait_for_load_state("networkidle", timeout=cap * 1000)
    except PlaywrightTimeout:
        pass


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
    ap.add_argument("--chromium", default=os.environ.get("CHROMIUM"))
    ap.add_argument("--page-timeout", type=float, default=30.0)
    ap.add_argument("--total-timeout", type=float, default=300.0,
                    help="give up (and fail) on the pages not yet opened after this many seconds")
    ap.add_argument("--no-browser", action="store_true", help="static checks only")
    ap.add_argument("--json", type=Path, help="also write the findings as JSON here")
    args = ap.parse_args(argv)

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
        from playwright.sync_api import Error as PlaywrightError
        from playwright.sync_api import sync_playwright

        server, site = serve(args.build)
        try:
            with sync_playwright() as playwright:
                try:
                    browser = launch(playwright, chromium, timeout=args.page_timeout)
                except PlaywrightError as e:
                    print(f"check_site: chromium did not start: {e.message}", file=sys.stderr)
                    return 2
                tab, events = open_page(browser, args.page_timeout)
                shots = dict(SCREENSHOT_PAGES, **{expected[0]: "index.png"} if expected else {})
                for page in to_open:
                    if time.monotonic() - t0 > args.total_timeout:
                        reports.setdefault(page, PageReport(page)).errors.append(
                            f"not opened: the check ran past --total-timeout {args.total_timeout} s")
                        continue
                    shot = args.screenshots / shots[page] if page in shots else None
                    r = check_page(tab, events, site, page, args.page_timeout, shot)
                    old = reports.setdefault(page, PageReport(page))
                    old.errors += r.errors
                    old.warnings += r.warnings
                    old.seconds = r.seconds
                browser.close()
        finally:
            server.shutdown()
            server.server_close()

    n_err = 0
    warned: dict[str, list[str]] = {}
    for page in sorted(set(to_open) | set(reports)):
        r = reports.get(page, PageReport(page))
        n_err += len(r.errors)
        print(f"{'FAIL' if r.errors else 'ok  '} {page} ({r.seconds:.1f} s)")
        for e in r.errors:
            print(f"     error: {e}")
        for w in r.warnings:
            # The same CDN failure shows on many pages: print it once, with the pages.
            warned.setdefault(re.sub(r"http://127\.0\.0\.1:\d+/", "/", w), []).append(page)
    for w, pages in sorted(warned.items()):
        where = pages[0] if len(pages) == 1 else f"{len(pages)} pages"
        print(f"warning ({where}): {w}")
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps({p: vars(r) for p, r in reports.items()}, indent=1))
    print(f"check_site: {len(to_open)} pages, {n_err} errors, {len(warned)} distinct warnings "
          f"(off-site resources and known toolchain issues), "
          f"{time.monotonic() - t0:.1f} s")
    return 1 if n_err else 0


if __name__ == "__main__":
    sys.exit(main())
