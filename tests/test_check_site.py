"""The docs checker (docs/check_site.py, `make docs-check`) reports the faults it exists for, so it cannot pass
vacuously: on the canary site (one fault of every kind planted) and on clean synthetic pages, the HTML-level parts
that need no browser. The browser half runs in `make docs-check` itself, which loads the canary site in Chromium
first and fails when a planted fault goes unreported (check_site.canary); CI installs Chromium only there.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
_spec = importlib.util.spec_from_file_location("check_site", ROOT / "docs" / "check_site.py")
cs = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(cs)

BASE = "http://127.0.0.1:8000/"

CLEAN_PAGE = """<!doctype html><html><head><title>clean</title></head><body>
<h1 id="top">Math and links that work</h1>
<p>Typeset math: <span class="arithmatex">\\(M\\ddot x + Kx = f\\)</span>, and in a notebook cell
<div class="jp-RenderedMarkdown"><p>$x$ and $$y$$</p></div>
<pre><code>print("\\\\( in code is code")</code></pre>
<a href="#top">this page</a> <a href="other.html#part">another page's anchor</a> <a href="folder/">a folder index</a>
<a href="https://example.org/">elsewhere</a> <a href="mailto:someone@example.org">mail</a>
<img src="figure.png" alt="an image"> <img src="data:image/png;base64,AAAA" alt="inline"></p>
</body></html>"""


def _clean_site(folder: Path) -> Path:
    (folder / "folder").mkdir(parents=True)
    (folder / "index.html").write_text(CLEAN_PAGE)
    (folder / "other.html").write_text('<html><head><title>other</title></head><body><h2 id="part">x</h2></body></html>')
    (folder / "folder" / "index.html").write_text("<html><head><title>folder</title></head><body></body></html>")
    (folder / "figure.png").write_bytes(b"\x89PNG\r\n\x1a\n")
    return folder


def test_static_pass_finds_every_planted_fault_and_nothing_on_a_clean_site(tmp_path):
    canary = cs.static_problems(cs.write_canary_site(tmp_path / "canary"))
    assert cs.missed(canary, {"index.html": cs.CANARY_STATIC}) == []
    # exactly the planted ones: \( and \) of the prose, gone.png, missing.html, #nowhere, sub/ (not the typeset
    # arithmatex span, not #top, not the external links and image); the folder itself holds no page
    assert len(canary["index.html"]) == 6, canary
    assert set(canary) == {"index.html"}
    clean = cs.static_problems(_clean_site(tmp_path / "clean"))
    assert clean == {"index.html": [], "other.html": [], "folder/index.html": []}


def test_rendered_page_analysis_flags_raw_tex_untypeset_math_images_tables_links(tmp_path):
    site = cs.write_canary_site(tmp_path / "canary")
    # the canary page as the browser's probe leaves it: images marked decoded or not, tables wider than their box
    dom = (cs.CANARY_PAGE.replace('<img src="gone.png"', '<img data-check-loaded="0" src="gone.png"')
           .replace("<table>", '<table data-check-overflow="1">'))
    problems = cs.analyse_page(dom, BASE + "index.html", site, BASE)
    page_only = [t for t in cs.CANARY_EXPECTED["index.html"]
                 if not t.startswith(("HTTP", "requested", "JavaScript", "image did not load: 'https"))]
    assert cs.missed({"index.html": problems}, {"index.html": tuple(page_only)}) == []
    # 4 raw delimiters (two of prose, two of the untypeset span), 2 dollars of the notebook cell, 1 untypeset span,
    # 1 image, 1 table, 3 links
    assert len(problems) == 12, problems
    listing = "<html><head><title>Directory listing for /sub/</title></head><body><ul></ul></body></html>"
    assert cs.analyse_page(listing, BASE + "sub/", site, BASE) == ["is a directory listing ('Directory listing for /sub/')"]
    # a typeset page: MathJax replaced the TeX by mjx-container (its delimiters gone), images decoded, tables fit
    clean = _clean_site(tmp_path / "clean")
    typeset = (CLEAN_PAGE.replace("\\(M\\ddot x + Kx = f\\)", "<mjx-container>M x</mjx-container>")
               .replace("$x$ and $$y$$", "<mjx-container>x</mjx-container> and <mjx-container>y</mjx-container>")
               .replace('<img src="figure.png"', '<img data-check-loaded="1" src="figure.png"'))
    assert cs.analyse_page(typeset, BASE + "index.html", clean, BASE) == []
    # the same page before MathJax ran: its math counts as raw and untypeset
    raw = cs.analyse_page(CLEAN_PAGE, BASE + "index.html", clean, BASE)
    # \( \) of the span, $$ $$ and $ $ of the notebook cell
    assert sum("raw TeX" in p for p in raw) == 2 + 2 + 2 and sum("not typeset" in p for p in raw) == 1, raw


def test_browser_record_flags_network_failed_loads_and_errors():
    events = [
        {"method": "Network.requestWillBeSent", "params": {"requestId": "1", "request": {"url": BASE + "a.js"}}},
        {"method": "Network.requestWillBeSent", "params": {"requestId": "2", "request": {"url": "https://cdn.x/m.js"}}},
        {"method": "Network.requestWillBeSent", "params": {"requestId": "3", "request": {"url": "data:image/png,x"}}},
        {"method": "Network.loadingFailed", "params": {"requestId": "1", "errorText": "net::ERR_FAILED"}},
        {"method": "Network.loadingFailed", "params": {"requestId": "2", "errorText": "net::ERR_PROXY"}},
        {"method": "Network.responseReceived", "params": {"response": {"url": BASE + "b.png", "status": 404}}},
        {"method": "Network.responseReceived", "params": {"response": {"url": BASE + "c.png", "status": 200}}},
        {"method": "Runtime.exceptionThrown", "params": {"exceptionDetails": {"exception": {"description": "Error: x"}}}},
    ]
    assert cs._network_problems(events, BASE) == [
        "requested the network: https://cdn.x/m.js", f"failed to load {BASE}a.js: net::ERR_FAILED",
        f"HTTP 404 for {BASE}b.png", "JavaScript error: Error: x"]
    assert cs._network_problems(events[2:3] + events[6:7], BASE) == []


def test_canary_is_missed_when_the_checker_reports_nothing():
    # a checker gone blind (no problems on any page) is caught: every planted fault is listed as missed
    expected = sum(map(len, cs.CANARY_EXPECTED.values()))
    assert len(cs.missed({}, cs.CANARY_EXPECTED)) == expected >= 10
