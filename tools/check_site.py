#!/usr/bin/env python3
"""Check the built HTML book the way a reader sees it: in headless Chromium.

Usage: python tools/check_site.py [_build/html] [--toc _toc.yml] [--screenshots _build/screenshots]

Two passes over ``_build/html``:

1. Static (stdlib only): every page in ``_toc.yml`` was built, no stray HTML page exists,
   and every internal ``href``/``src`` (and ``#anchor``) resolves to a file (an id) in the build.
2. Browser: the site is served on 127.0.0.1 (a random free port) and every page is opened in
   Debian's ``chromium`` driven over the Chrome DevTools Protocol (``websocket-client``).
   Fails on uncaught exceptions / console errors from site scripts, site resources that fail
   to load, images that did not decode (naturalWidth 0), ``<figure>`` elements without an
   image, "**Figure: ...**" captions with no image right above them, and raw MyST syntax left
   in the rendered text.

Off-site resources (MathJax, require.js, the ipywidget embed manager from CDNs) are made to fail
fast and deterministically with ``--host-resolver-rules`` (every host but 127.0.0.1 resolves to
NOTFOUND), so CI does not depend on a CDN being up.  Their failures, and console errors or
exceptions whose source URL is off-site, are *warnings*: printed, never fatal.  Everything whose
source is on the site, or has no source URL, is an error.

Exit status: 0 clean, 1 defects found, 2 could not run (no build, no chromium).
"""
from __future__ import annotations

import argparse
import base64
import functools
import http.server
import json
import os
import posixpath
import queue
import re
import shutil
import signal
import subprocess
import sys
import tempfile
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
    "--disable-dev-shm-usage", "--disable-extensions", "--no-default-browser-check",
    "--hide-scrollbars", "--mute-audio", "--window-size=1280,900",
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

class Browser:
    """Minimal synchronous CDP client over one websocket (flattened target sessions)."""

    def __init__(self, executable: str, timeout: float):
        import websocket  # websocket-client

        self._profile = tempfile.TemporaryDirectory(prefix="check-site-chromium-")
        self.proc = subprocess.Popen(
            [executable, *CHROMIUM_FLAGS, f"--user-data-dir={self._profile.name}",
             "--remote-debugging-address=127.0.0.1", "--remote-debugging-port=0", "about:blank"],
            stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
            text=True, start_new_session=True)
        self.stderr_tail: list[str] = []
        found: queue.Queue[str] = queue.Queue()

        def read_stderr():
            for line in self.proc.stderr:
                m = re.search(r"DevTools listening on (ws://\S+)", line)
                if m:
                    found.put(m.group(1))
                self.stderr_tail = (self.stderr_tail + [line.rstrip()])[-20:]

        threading.Thread(target=read_stderr, daemon=True).start()
        try:
            ws_url = found.get(timeout=timeout)
        except queue.Empty:
            self.close()
            raise RuntimeError("chromium did not start:\n" + "\n".join(self.stderr_tail))
        self.ws = websocket.create_connection(ws_url, timeout=timeout, suppress_origin=True)
        self._id = 0
        self.events: list[dict] = []
        target = self.call("Target.createTarget", {"url": "about:blank"})["targetId"]
        self.session = self.call("Target.attachToTarget",
                                 {"targetId": target, "flatten": True})["sessionId"]

    def _recv(self, timeout: float) -> dict | None:
        import websocket

        self.ws.settimeout(max(timeout, 0.01))
        try:
            return json.loads(self.ws.recv())
        except websocket.WebSocketTimeoutException:
            return None

    def call(self, method: str, params: dict | None = None, session: str | None = None,
             timeout: float = 30.0) -> dict:
        self._id += 1
        msg = {"id": self._id, "method": method, "params": params or {}}
        if session:
            msg["sessionId"] = session
        self.ws.send(json.dumps(msg))
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            reply = self._recv(deadline - time.monotonic())
            if reply is None:
                continue
            if reply.get("id") == self._id:
                if "error" in reply:
                    raise RuntimeError(f"{method}: {reply['error']}")
                return reply.get("result", {})
            if "method" in reply:
                self.events.append(reply)
        raise TimeoutError(f"{method}: no reply in {timeout} s")

    def page(self, method: str, params: dict | None = None, timeout: float = 30.0) -> dict:
        return self.call(method, params, session=self.session, timeout=timeout)

    def wait_for(self, method: str, timeout: float) -> bool:
        """Read events until ``method`` arrives (True) or the timeout passes (False)."""
        seen = len(self.events)
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if any(e["method"] == method for e in self.events[seen:]):
                return True
            event = self._recv(deadline - time.monotonic())
            if event and "method" in event:
                self.events.append(event)
        return any(e["method"] == method for e in self.events[seen:])

    def settle(self, quiet: float = 0.5, cap: float = 4.0):
        """Read events until no request is in flight for ``quiet`` seconds (at most ``cap``)."""
        inflight: set[str] = set()
        for e in self.events:
            self._track(e, inflight)
        deadline = time.monotonic() + cap
        last = time.monotonic()
        while time.monotonic() < deadline:
            if not inflight and time.monotonic() - last >= quiet:
                return
            event = self._recv(min(0.1, deadline - time.monotonic()))
            if event and "method" in event:
                self.events.append(event)
                self._track(event, inflight)
                last = time.monotonic()

    @staticmethod
    def _track(event: dict, inflight: set[str]):
        p = event.get("params", {})
        if event["method"] == "Network.requestWillBeSent":
            inflight.add(p["requestId"])
        elif event["method"] in ("Network.loadingFinished", "Network.loadingFailed"):
            inflight.discard(p["requestId"])

    def close(self):
        try:
            self.ws.close()
        except Exception:
            pass
        if self.proc.poll() is None:
            try:
                os.killpg(self.proc.pid, signal.SIGTERM)  # our own process group only
                self.proc.wait(timeout=10)
            except (ProcessLookupError, subprocess.TimeoutExpired):
                os.killpg(self.proc.pid, signal.SIGKILL)
        self._profile.cleanup()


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


def classify_events(events: list[dict], site: str, report: PageReport):
    urls: dict[str, str] = {}

    def add(url: str, message: str):
        (report.warnings if url and not url.startswith(site) and not url.startswith(("data:", "blob:"))
         else report.errors).append(message)

    for e in events:
        p = e.get("params", {})
        m = e["method"]
        if m == "Network.requestWillBeSent":
            urls[p["requestId"]] = p["request"]["url"]
        elif m == "Network.loadingFailed" and not p.get("canceled"):
            url = urls.get(p["requestId"], "")
            add(url, f"failed to load {url}: {p.get('errorText')}")
        elif m == "Network.responseReceived" and p["response"]["status"] >= 400:
            url = p["response"]["url"]
            add(url, f"HTTP {p['response']['status']} for {url}")
        elif m == "Runtime.exceptionThrown":
            d = p["exceptionDetails"]
            frames = (d.get("stackTrace") or {}).get("callFrames") or []
            url = d.get("url") or (frames[0]["url"] if frames else "")
            text = (d.get("exception") or {}).get("description") or d.get("text", "")
            add(url, f"uncaught exception ({url or 'no url'}:{d.get('lineNumber', '?')}): "
                     f"{text.splitlines()[0] if text else ''}")
        elif m == "Runtime.consoleAPICalled" and p.get("type") in ("error", "assert"):
            frames = (p.get("stackTrace") or {}).get("callFrames") or []
            url = frames[0]["url"] if frames else ""
            text = " ".join(str(a.get("value", a.get("description", ""))) for a in p.get("args", []))
            add(url, f"console.error ({url or 'no url'}): {text[:200]}")
        elif m == "Log.entryAdded" and p["entry"]["level"] == "error":
            entry = p["entry"]
            if entry.get("source") == "network":
                continue  # the same failure is reported by the Network events above
            add(entry.get("url", ""), f"browser log ({entry.get('source')}): {entry.get('text')}")


def check_page(browser: Browser, site: str, page: str, timeout: float,
               screenshot: Path | None) -> PageReport:
    report = PageReport(page)
    start = time.monotonic()
    browser.events.clear()
    nav = browser.page("Page.navigate", {"url": site + page})
    if nav.get("errorText"):
        report.errors.append(f"navigation failed: {nav['errorText']}")
        return report
    if not browser.wait_for("Page.loadEventFired", timeout):
        report.errors.append(f"load event not fired within {timeout} s")
    browser.settle()
    probe = browser.page("Runtime.evaluate", {"expression": PAGE_PROBE, "awaitPromise": True,
                                              "returnByValue": True}, timeout=timeout)
    if "exceptionDetails" in probe:
        report.errors.append(f"page probe failed: {probe['exceptionDetails'].get('text')}")
    else:
        result = probe["result"]["value"]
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
    browser.settle(quiet=0.2, cap=1.0)  # late errors (e.g. from timers) still count
    classify_events(browser.events, site, report)
    for message in list(report.errors):
        for pattern, reason in KNOWN_ISSUES:
            match = pattern.search(message)
            if match:
                report.errors.remove(message)
                report.warnings.append(f"known issue, {match.group(0)!r}: {reason}")
                break
    if screenshot is not None:
        metrics = browser.page("Page.getLayoutMetrics")
        height = int(min(metrics["cssContentSize"]["height"], 8000))
        browser.page("Emulation.setDeviceMetricsOverride",
                     {"width": 1280, "height": max(height, 900), "deviceScaleFactor": 1,
                      "mobile": False})
        shot = browser.page("Page.captureScreenshot", {"format": "png"}, timeout=timeout)
        browser.page("Emulation.clearDeviceMetricsOverride")
        screenshot.parent.mkdir(parents=True, exist_ok=True)
        screenshot.write_bytes(base64.b64decode(shot["data"]))
    report.seconds = time.monotonic() - start
    return report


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
        server, site = serve(args.build)
        browser = None
        try:
            browser = Browser(chromium, timeout=args.page_timeout)
            for domain in ("Page", "Runtime", "Log", "Network"):
                browser.page(f"{domain}.enable")
            browser.page("Network.setCacheDisabled", {"cacheDisabled": True})
            shots = dict(SCREENSHOT_PAGES, **{expected[0]: "index.png"} if expected else {})
            for page in to_open:
                if time.monotonic() - t0 > args.total_timeout:
                    reports.setdefault(page, PageReport(page)).errors.append(
                        f"not opened: the check ran past --total-timeout {args.total_timeout} s")
                    continue
                shot = args.screenshots / shots[page] if page in shots else None
                r = check_page(browser, site, page, args.page_timeout, shot)
                old = reports.setdefault(page, PageReport(page))
                old.errors += r.errors
                old.warnings += r.warnings
                old.seconds = r.seconds
        finally:
            if browser is not None:
                browser.close()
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
