"""The built documentation site in a real browser with the network blocked: ``make docs-check``.

``python docs/check_site.py site`` serves ``site/`` on 127.0.0.1 and loads every page of it (among them the five
that must be there: :data:`PAGES`, the home page, a concepts page, the API landing page, a notebook page, the
reproduction report) in headless Chromium at 1400 x 1000 px, every name resolution and every request that leaves
the machine blocked (``--host-resolver-rules`` and a proxy to a closed port). The site's own JavaScript runs
(MathJax typesets the mathematics), then :func:`analyse_page` reads the rendered page and the check fails, listing
every problem, if a page

- shows a TeX delimiter (``\\(``, ``\\)``, ``\\[``, ``\\]``, ``$$``; in a notebook's Markdown cell also ``$``) in
  its rendered text outside code, or holds math that MathJax did not typeset,
- has an image that did not load (``naturalWidth`` 0),
- links to a page, file or anchor of the site that does not exist, or to a folder without ``index.html``,
- is a directory listing, or
- has a table wider than its column (it would scroll sideways: the report's verdict column off-screen).

Besides, the browser's own record fails the check on any request that left the machine, any request of the site
that failed and any uncaught JavaScript error. A screenshot of each page (its first 6000 px) goes to
``site/_check/`` for a person to look at (``site/`` is ignored by git).

So that the check cannot pass vacuously, it first loads a canary site with one fault of every kind planted
(:func:`canary`) and fails unless each is reported; and :func:`static_problems` reads every page as written, without
a browser (links, anchors, folder indexes, image files, TeX outside the elements MathJax typesets).

Chromium is driven over ``--remote-debugging-pipe`` (the DevTools protocol as NUL-terminated JSON on file
descriptors 3 and 4) with the standard library alone: no chromedriver, selenium or playwright to install or keep in
step with the browser.
"""

from __future__ import annotations

import argparse
import base64
import contextlib
import functools
import http.server
import json
import os
import queue
import re
import shutil
import subprocess
import sys
import tempfile
import threading
import time
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import unquote, urljoin, urlsplit

#: the pages that must be in the site and are loaded first, relative to it (use_directory_urls is off: the offline
#: plugin); then every other page
PAGES = ("index.html", "concepts/harmonic-balance.html", "api/index.html", "notebooks/robust_design.html",
         "reproduction/report.html")
WIDTH, HEIGHT, SHOT_MAX = 1400, 1000, 6000
#: TeX delimiters that MathJax removes when it typesets; left in the text, the reader sees raw LaTeX
TEX_DELIMITERS = re.compile(r"\\\(|\\\)|\\\[|\\\]|\$\$")
#: elements whose text is not prose: code, the typeset math itself, scripts
SKIP_TEXT = {"script", "style", "pre", "code", "kbd", "samp", "textarea", "noscript", "template", "svg",
             "mjx-container", "mjx-assistive-mml", "math"}
#: the classes of the elements MathJax typesets (docs/javascripts/mathjax.js: processHtmlClass; it ignores the rest)
MATH_CLASSES = {"arithmatex", "jp-RenderedMarkdown"}
#: a notebook's Markdown cell (mkdocs-jupyter): its inline math is $...$, so once MathJax has typeset the page no
#: "$" may remain in its prose (a literal dollar there would be written \$, which MathJax also turns into "$":
#: the notebooks have none)
NOTEBOOK_MD = "jp-RenderedMarkdown"
#: the URL the static pass (:func:`static_problems`) places the site at: only for resolving links, never requested
STATIC_BASE = "http://127.0.0.1/"
VOID = {"area", "base", "br", "col", "embed", "hr", "img", "input", "link", "meta", "source", "track", "wbr"}

#: run in the page once it has loaded: wait for MathJax's first typesetting, the fonts and the images, then mark
#: on the DOM what only a browser knows (did an image decode, is a table wider than its column) and return it
PROBE = """(async () => {
  if (window.MathJax && MathJax.startup && MathJax.startup.promise) { await MathJax.startup.promise; }
  await document.fonts.ready;
  await Promise.all([...document.images].map(img => img.complete ? null :
    new Promise(done => { img.addEventListener("load", done); img.addEventListener("error", done); })));
  for (const img of document.images) {
    img.setAttribute("data-check-loaded", img.complete && img.naturalWidth > 0 ? "1" : "0");
  }
  const page = document.documentElement.clientWidth;
  for (const table of document.querySelectorAll("table")) {
    const box = table.parentElement;
    const right = table.getBoundingClientRect().right;
    const wide = box.scrollWidth > box.clientWidth + 1 || right > page + 1;
    table.setAttribute("data-check-overflow", wide ? "1" : "0");
  }
  return {html: document.documentElement.outerHTML, url: location.href};
})()"""


class _Page(HTMLParser):
    """What :func:`analyse_page` reads of a page: prose text, images, links, ids, math, tables, the title."""

    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.stack: list[tuple[str, dict]] = []
        self.skip = 0
        self.text: list[str] = []
        self.title = ""
        self.images: list[dict] = []
        self.links: list[str] = []
        self.ids: set[str] = set()
        self.tables: list[dict] = []
        self.math: list[dict] = []  # each element of class arithmatex: {"typeset": bool, "source": str}
        self.in_math_class = 0  # depth inside elements MathJax processes (MATH_CLASSES)
        self.loose_text: list[str] = []  # prose text outside them: TeX there stays raw in a browser
        self.in_notebook_md = 0  # depth inside a notebook's Markdown cell (its math is $...$ and $$...$$)
        self.notebook_text: list[str] = []  # prose text of those cells

    def handle_starttag(self, tag, attrs):
        a = {k: (v or "") for k, v in attrs}
        for key in ("id", "name"):
            if a.get(key) and (key == "id" or tag == "a"):
                self.ids.add(a[key])
        if tag == "img":
            self.images.append(a)
        elif tag == "a" and "href" in a:
            self.links.append(a["href"])
        elif tag == "table":
            self.tables.append(a)
        if tag == "mjx-container":
            for entry in self.math:
                if entry["open"]:
                    entry["typeset"] = True
        if tag in VOID:
            return
        is_math = "arithmatex" in a.get("class", "").split()
        if is_math:
            self.math.append({"typeset": False, "source": "", "open": True, "depth": len(self.stack)})
        self.stack.append((tag, a))
        if tag in SKIP_TEXT:
            self.skip += 1
        if MATH_CLASSES & set(a.get("class", "").split()):
            self.in_math_class += 1
        if NOTEBOOK_MD in a.get("class", "").split():
            self.in_notebook_md += 1

    def handle_endtag(self, tag):
        if tag in VOID:
            return
        while self.stack:
            open_tag, open_attrs = self.stack.pop()
            if open_tag in SKIP_TEXT:
                self.skip -= 1
            if MATH_CLASSES & set(open_attrs.get("class", "").split()):
                self.in_math_class -= 1
            if NOTEBOOK_MD in open_attrs.get("class", "").split():
                self.in_notebook_md -= 1
            for entry in self.math:
                if entry["open"] and entry["depth"] == len(self.stack):
                    entry["open"] = False
            if open_tag == tag:
                break

    def handle_data(self, data):
        if self.stack and self.stack[-1][0] == "title":
            self.title += data
        for entry in self.math:
            if entry["open"]:
                entry["source"] += data
        if not self.skip:
            self.text.append(data)
            if not self.in_math_class:
                self.loose_text.append(data)
            if self.in_notebook_md:
                self.notebook_text.append(data)


@functools.lru_cache(maxsize=None)
def _ids_of(path: Path) -> frozenset[str]:
    parser = _Page()
    parser.feed(path.read_text(errors="replace"))
    return frozenset(parser.ids)


def _snippet(text: str, at: int) -> str:
    return " ".join(text[max(0, at - 40): at + 40].split())


def analyse_page(html: str, url: str, site: Path, base: str) -> list[str]:
    """The problems of one rendered page (``html``: its DOM after :data:`PROBE`, at ``url``), as sentences.

    ``site`` is the built site on disk and ``base`` the URL it is served at (``http://127.0.0.1:PORT/``): a link
    under ``base`` must name a file of ``site`` (a folder only with its ``index.html``) and, with a ``#fragment``,
    an ``id`` of that page (of this page: of the rendered DOM). Links elsewhere are not followed (no network)."""
    page = _Page()
    page.feed(html)
    problems = []
    title = " ".join(page.title.split())
    if re.match(r"(Directory listing for|Index of) ", title):
        problems.append(f"is a directory listing ({title!r})")
    text = "".join(page.text)
    for m in TEX_DELIMITERS.finditer(text):
        problems.append(f"raw TeX in the rendered text: {m.group()!r} in '{_snippet(text, m.start())}'")
    notebook = "".join(page.notebook_text)
    for m in re.finditer(r"(?<!\$)\$(?!\$)", notebook):
        problems.append(f"raw TeX in a notebook cell: {m.group()!r} in '{_snippet(notebook, m.start())}'")
    for entry in page.math:
        if not entry["typeset"]:
            problems.append(f"math not typeset by MathJax: '{' '.join(entry['source'].split())[:80]}'")
    for img in page.images:
        if img.get("data-check-loaded") == "0":
            src = img.get("src", "")
            problems.append(f"image did not load: {src[:80] + ('...' if len(src) > 80 else '')!r}")
    for table in page.tables:
        if table.get("data-check-overflow") == "1":
            problems.append(f"a table is wider than its column at {WIDTH} px (class {table.get('class', '')!r})")
    return problems + _link_problems(page, url, site, base)


def _site_file(url: str, site: Path, base: str) -> tuple[str, Path] | None:
    """``(relative path, file of the site)`` that ``url`` names, or None for a URL outside ``base``."""
    target = urlsplit(url)
    if target.scheme not in ("http", "https", "file") or not url.startswith(base):
        return None
    rel = unquote(target.path[len(urlsplit(base).path):])
    return rel, site / rel


def _link_problems(page: _Page, url: str, site: Path, base: str) -> list[str]:
    """The links of ``page`` (at ``url``) under ``base`` that name no file, anchor or index of ``site``."""
    problems = []
    here = urlsplit(url)
    for href in sorted(set(page.links)):
        found = _site_file(urljoin(url, href), site, base)
        if found is None:
            continue
        rel, path = found
        target = urlsplit(urljoin(url, href))
        if path.is_dir():
            if not (path / "index.html").is_file():
                problems.append(f"link {href!r} opens a directory listing ({rel or '/'} has no index.html)")
                continue
            path = path / "index.html"
        if not path.is_file():
            problems.append(f"broken link {href!r}: {rel} is not in the site")
            continue
        if target.fragment:
            same = target.path == here.path
            ids = page.ids if same else (_ids_of(path) if path.suffix == ".html" else frozenset())
            if unquote(target.fragment) not in ids:
                problems.append(f"broken link {href!r}: no id {unquote(target.fragment)!r} in {rel}")
    return problems


def static_problems(site: Path, base: str = STATIC_BASE) -> dict[str, list[str]]:
    """Every HTML page of the built ``site`` as written (no browser, no JavaScript), by page: links to a file,
    anchor or folder index of the site that does not exist, images of the site whose file is missing, and TeX
    delimiters outside the elements MathJax typesets (:data:`MATH_CLASSES`) and outside code, which a browser
    would show as they are. ``site/_check`` (the screenshots) is left out."""
    site = Path(site).resolve()
    results = {}
    for path in sorted(site.rglob("*.html")):
        rel = path.relative_to(site).as_posix()
        if rel.startswith("_check/"):
            continue
        page = _Page()
        page.feed(path.read_text(errors="replace"))
        url = base + rel
        problems = []
        text = "".join(page.loose_text)
        for m in TEX_DELIMITERS.finditer(text):
            problems.append(f"TeX outside the math MathJax typesets: {m.group()!r} in '{_snippet(text, m.start())}'")
        for img in page.images:
            src = img.get("src", "")
            found = _site_file(urljoin(url, src), site, base) if src else None
            if found is not None and not found[1].is_file():
                problems.append(f"image missing: {src!r} ({found[0]} is not in the site)")
        results[rel] = problems + _link_problems(page, url, site, base)
    return results


class Chromium:
    """Headless Chromium driven over its DevTools pipe (fd 3: commands in, fd 4: replies and events out)."""

    def __init__(self, exe: str, profile: Path):
        to_browser_r, self._out = os.pipe()
        self._in, from_browser_w = os.pipe()

        def fds():  # in the child: the pipe ends on 3 and 4 (via high numbers, as either may already be 3 or 4)
            a, b = os.dup(to_browser_r), os.dup(from_browser_w)
            os.dup2(a, 3)
            os.dup2(b, 4)

        args = [exe, "--headless", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                "--remote-debugging-pipe", f"--user-data-dir={profile}", "--no-first-run", "--no-default-browser-check",
                "--disable-background-networking", "--disable-component-update", "--disable-sync",
                "--disable-extensions", "--disable-default-apps", "--hide-scrollbars", "--mute-audio",
                # the network blocked: no name resolves (but 127.0.0.1), and what still goes out meets a closed port
                "--host-resolver-rules=MAP * ~NOTFOUND, EXCLUDE 127.0.0.1", "--proxy-server=http://127.0.0.1:9",
                f"--window-size={WIDTH},{HEIGHT}", "about:blank"]
        self.proc = subprocess.Popen(args, preexec_fn=fds, close_fds=False, stdin=subprocess.DEVNULL,
                                     stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        os.close(to_browser_r)
        os.close(from_browser_w)
        self._next = 0
        self._replies: dict[int, dict] = {}
        self.events: queue.Queue = queue.Queue()
        self._cond = threading.Condition()
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self):
        buf = b""
        with os.fdopen(self._in, "rb", buffering=0) as f:
            while chunk := f.read(1 << 16):
                buf += chunk
                *messages, buf = buf.split(b"\0")
                for raw in messages:
                    msg = json.loads(raw)
                    if "id" in msg:
                        with self._cond:
                            self._replies[msg["id"]] = msg
                            self._cond.notify_all()
                    else:
                        self.events.put(msg)
        with self._cond:
            self._replies[-1] = {}
            self._cond.notify_all()

    def call(self, method: str, params: dict | None = None, session: str | None = None, timeout: float = 60.0):
        self._next += 1
        msg = {"id": self._next, "method": method, "params": params or {}}
        if session:
            msg["sessionId"] = session
        os.write(self._out, json.dumps(msg).encode() + b"\0")
        deadline = time.monotonic() + timeout
        with self._cond:
            while self._next not in self._replies:
                if -1 in self._replies:
                    raise RuntimeError(f"chromium exited: {self.proc.stderr.read().decode()[-2000:]}")
                if not self._cond.wait(deadline - time.monotonic()):
                    raise TimeoutError(f"chromium: no reply to {method} in {timeout} s")
            reply = self._replies.pop(self._next)
        if "error" in reply:
            raise RuntimeError(f"chromium: {method}: {reply['error']}")
        return reply.get("result", {})

    def close(self):
        with contextlib.suppress(Exception):
            self.call("Browser.close", timeout=10)
        with contextlib.suppress(OSError):
            os.close(self._out)
        try:
            self.proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()


class _Quiet(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args):
        pass


@contextlib.contextmanager
def serve(site: Path):
    """``site`` on http://127.0.0.1:<free port>/ (Python's file server: a folder without index.html is listed)."""
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), functools.partial(_Quiet, directory=str(site)))
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    try:
        yield f"http://127.0.0.1:{server.server_address[1]}/"
    finally:
        server.shutdown()
        server.server_close()


def _wait_for(browser: Chromium, session: str, method: str, timeout: float, seen: list) -> None:
    deadline = time.monotonic() + timeout
    while True:
        try:
            msg = browser.events.get(timeout=max(0.0, deadline - time.monotonic()))
        except queue.Empty:
            raise TimeoutError(f"chromium: no {method} in {timeout} s") from None
        if msg.get("sessionId") == session:
            seen.append(msg)
            if msg["method"] == method:
                return


def _drain(browser: Chromium, session: str, seen: list) -> None:
    while True:
        try:
            msg = browser.events.get_nowait()
        except queue.Empty:
            return
        if msg.get("sessionId") == session:
            seen.append(msg)


def _network_problems(events: list, base: str) -> list[str]:
    """What the browser's record says: requests that left the machine, requests of the site that failed, a page
    that is not 200, uncaught JavaScript errors."""
    problems, urls = [], {}
    for e in events:
        p = e.get("params", {})
        if e["method"] == "Network.requestWillBeSent":
            url = p["request"]["url"]
            urls[p["requestId"]] = url
            if not url.startswith((base, "data:", "blob:", "about:")):
                problems.append(f"requested the network: {url}")
        elif e["method"] == "Network.loadingFailed" and urls.get(p["requestId"], "").startswith(base):
            problems.append(f"failed to load {urls[p['requestId']]}: {p.get('errorText')}")
        elif e["method"] == "Network.responseReceived" and p["response"]["url"].startswith(base):
            if p["response"]["status"] >= 400:
                problems.append(f"HTTP {p['response']['status']} for {p['response']['url']}")
        elif e["method"] == "Runtime.exceptionThrown":
            d = p["exceptionDetails"]
            problems.append(f"JavaScript error: {d.get('exception', {}).get('description', d.get('text'))[:200]}")
    return list(dict.fromkeys(problems))


def check(site: Path, pages=PAGES, chromium: str = "chromium", shots: Path | None = None,
          timeout: float = 60.0) -> dict[str, list[str]]:
    """Load ``pages`` of the built ``site`` in headless Chromium, network blocked; their problems, by page
    (an empty list: the page is fine). Screenshots to ``shots`` (default ``site/_check``)."""
    site = Path(site).resolve()
    shots = Path(shots) if shots is not None else site / "_check"
    shots.mkdir(parents=True, exist_ok=True)
    exe = shutil.which(chromium) or chromium
    results = {}
    with tempfile.TemporaryDirectory() as profile:
        browser = Chromium(exe, Path(profile))  # before the server's thread exists (the child runs preexec_fn)
        try:
            with serve(site) as base:
                target = browser.call("Target.createTarget", {"url": "about:blank"})["targetId"]
                session = browser.call("Target.attachToTarget", {"targetId": target, "flatten": True})["sessionId"]
                for domain in ("Page", "Network", "Runtime"):
                    browser.call(f"{domain}.enable", session=session)
                browser.call("Network.setCacheDisabled", {"cacheDisabled": True}, session=session)
                browser.call("Emulation.setDeviceMetricsOverride", {"width": WIDTH, "height": HEIGHT,
                                                                    "deviceScaleFactor": 1, "mobile": False},
                             session=session)
                for rel in pages:
                    seen: list = []
                    _drain(browser, session, [])
                    browser.call("Page.navigate", {"url": base + rel}, session=session)
                    _wait_for(browser, session, "Page.loadEventFired", timeout, seen)
                    probe = browser.call("Runtime.evaluate", {"expression": PROBE, "awaitPromise": True,
                                                              "returnByValue": True}, session=session,
                                         timeout=timeout)
                    if "exceptionDetails" in probe:
                        results[rel] = [f"the probe failed: {probe['exceptionDetails'].get('text')}"]
                        continue
                    value = probe["result"]["value"]
                    height = browser.call("Page.getLayoutMetrics", session=session)["cssContentSize"]["height"]
                    shot = browser.call("Page.captureScreenshot", {
                        "format": "png", "captureBeyondViewport": True,
                        "clip": {"x": 0, "y": 0, "width": WIDTH, "height": min(max(height, HEIGHT), SHOT_MAX),
                                 "scale": 1}}, session=session, timeout=timeout)
                    (shots / (rel.replace("/", "__").removesuffix(".html") + ".png")).write_bytes(
                        base64.b64decode(shot["data"]))
                    time.sleep(0.2)
                    _drain(browser, session, seen)
                    results[rel] = analyse_page(value["html"], value["url"], site, base) + _network_problems(seen,
                                                                                                          base)
        finally:
            browser.close()
    return results

#: the canary site (:func:`write_canary_site`): a page with one fault of every kind the check looks for, and a folder
#: without index.html. Each page's problems must include every listed text, in the browser (:func:`check`) and,
#: where the fault is visible without one, in the HTML as written (:func:`static_problems`); otherwise the checker
#: has gone blind and ``make docs-check`` fails, so it cannot pass vacuously.
CANARY_PAGE = """<!doctype html>
<html><head><meta charset="utf-8"><title>canary</title></head><body>
<h1 id="top">A page with every fault</h1>
<p>Prose with raw TeX: \\(M\\ddot x + Kx = f\\), which nothing typesets.</p>
<p>Math left for MathJax, which this page does not load: <span class="arithmatex">\\(\\omega t\\)</span>.</p>
<div class="jp-RenderedMarkdown"><p>A notebook cell's math, not typeset either: $\\beta = fN_0/Q_1$.</p></div>
<p><a href="missing.html">a page that is not there</a>, <a href="#nowhere">an anchor that is not there</a>,
<a href="#top">an anchor that is</a>, <a href="sub/">a folder without index.html</a>,
<a href="https://example.org/">a page elsewhere (not followed)</a>.</p>
<p><img src="gone.png" alt="an image that is not there"></p>
<p><img src="https://cdn.example.org/logo.png" alt="an image from the network"></p>
<div style="width: 200px; overflow-x: auto"><table><tr>
<td style="white-space: nowrap">a cell far wider than the two hundred pixels of its column</td></tr></table></div>
<script>throw new Error("canary: an uncaught error");</script>
</body></html>
"""
CANARY_EXPECTED = {
    "index.html": ("raw TeX in the rendered text: '\\\\('", "math not typeset by MathJax: '\\(\\omega t\\)'",
                   "raw TeX in a notebook cell: '$'",
                   "broken link 'missing.html'", "broken link '#nowhere': no id 'nowhere'",
                   "link 'sub/' opens a directory listing", "image did not load: 'gone.png'",
                   "image did not load: 'https://cdn.example.org/logo.png'",
                   "HTTP 404 for", "requested the network: https://cdn.example.org/logo.png",
                   "a table is wider than its column", "JavaScript error: Error: canary"),
    "sub/": ("is a directory listing",),
}
CANARY_STATIC = ("TeX outside the math MathJax typesets: '\\\\('", "image missing: 'gone.png'",
                 "broken link 'missing.html'", "broken link '#nowhere': no id 'nowhere'",
                 "link 'sub/' opens a directory listing")


def write_canary_site(folder: Path) -> Path:
    """The canary site (:data:`CANARY_PAGE`, a folder ``sub/`` holding one text file) in ``folder``."""
    folder = Path(folder)
    (folder / "sub").mkdir(parents=True, exist_ok=True)
    (folder / "index.html").write_text(CANARY_PAGE)
    (folder / "sub" / "notes.txt").write_text("a file in a folder without index.html\n")
    return folder


def missed(problems: dict[str, list[str]], expected: dict[str, tuple[str, ...]]) -> list[str]:
    """The texts of ``expected`` (by page) that no problem of that page contains."""
    return [f"{page}: {text}" for page, texts in expected.items() for text in texts
            if not any(text in p for p in problems.get(page, ()))]


def canary(chromium: str = "chromium", timeout: float = 60.0) -> list[str]:
    """What the checker failed to report on the canary site, in the browser and in the static pass (empty: the
    checker sees every kind of fault)."""
    with tempfile.TemporaryDirectory() as tmp:
        site = write_canary_site(Path(tmp) / "site")
        found = check(site, tuple(CANARY_EXPECTED), chromium, shots=Path(tmp) / "shots", timeout=timeout)
        static = static_problems(site)
    return missed(found, CANARY_EXPECTED) + [f"(static) {m}" for m in missed(static, {"index.html": CANARY_STATIC})]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("site", type=Path, nargs="?", default=Path("site"), help="the built site (make docs)")
    parser.add_argument("--chromium", default="chromium", help="the browser executable (default: chromium)")
    parser.add_argument("--page", action="append", help="a page to load instead of every page (repeatable)")
    args = parser.parse_args(argv)
    if not (args.site / "index.html").is_file():
        parser.error(f"{args.site}/index.html missing: run `make docs` first")
    if shutil.which(args.chromium) is None:
        parser.error(f"{args.chromium} not found: `make docs-check` installs Debian's chromium")
    t0 = time.perf_counter()
    blind = canary(args.chromium)
    t1 = time.perf_counter()
    for m in blind:
        print(f"FAIL the checker missed a fault of the canary site: {m}")
    static = static_problems(args.site)
    t2 = time.perf_counter()
    missing = [rel for rel in PAGES if not (args.site / rel).is_file()]
    for rel in missing:
        print(f"FAIL {rel}: not in the site (one of the pages that must be there)")
    pages = args.page or [*PAGES, *(rel for rel in static if rel not in PAGES)]
    results = check(args.site, tuple(rel for rel in pages if rel not in missing), args.chromium)
    t3 = time.perf_counter()
    bad = 0
    for rel, problems in results.items():
        print(f"{'FAIL' if problems else 'ok  '} {rel}" + (f": {len(problems)} problem(s)" if problems else ""))
        for p in problems:
            print(f"       - {p}")
        bad += bool(problems)
    static_bad = {rel: problems for rel, problems in static.items() if problems}
    for rel, problems in static_bad.items():
        print(f"FAIL {rel} (as written): {len(problems)} problem(s)")
        for p in problems:
            print(f"       - {p}")
    print(f"docs-check: the canary site's {sum(map(len, CANARY_EXPECTED.values())) + len(CANARY_STATIC)} faults "
          f"{'all found' if not blind else f'{len(blind)} MISSED'} ({t1 - t0:.1f} s); "
          f"{len(static) - len(static_bad)} of {len(static)} pages fine as written ({t2 - t1:.1f} s); "
          f"{len(results) - bad} of {len(results)} pages fine in the browser, network blocked ({t3 - t2:.1f} s); "
          f"screenshots in {args.site / '_check'}")
    return 1 if bad or static_bad or blind or missing else 0


if __name__ == "__main__":
    sys.exit(main())
