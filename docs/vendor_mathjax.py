"""MathJax shipped with the documentation site, so that its mathematics renders on a machine without internet.

``python docs/vendor_mathjax.py`` (run by ``make docs``) takes the ``mathjax`` package from the npm registry with
npm (``npm pack``: one 6 MB tarball, no install, no dependencies), checks it against the pinned version and
sha512 below, and extracts into ``.cache/mathjax/`` the part of its ``es5/`` build that the site loads:
``tex-mml-chtml.js`` (the TeX input and HTML output in one file), the TeX extensions it loads on demand
(``input/tex/extensions``), the CHTML web fonts, the menu, accessibility and speech components (loaded when a
reader turns them on) and MathJax's LICENSE (Apache 2.0). ``docs/hooks.py`` copies them into
``site/javascripts/mathjax/``; nothing is fetched when the site is read.

Why MathJax 3 shipped rather than KaTeX rendered at build time: the pages already carry their TeX for MathJax
(``pymdownx.arithmatex`` generic mode, and the ``$...$`` of the notebooks' Markdown cells, which mkdocs-jupyter
leaves to the browser), so shipping MathJax changes no page and no docstring; server-side KaTeX would need Node at
every build, a hook over the HTML of each page and notebook, and KaTeX's smaller TeX subset.
"""

from __future__ import annotations

import base64
import hashlib
import json
import shutil
import subprocess
import sys
import tarfile
import tempfile
from pathlib import Path

MATHJAX_VERSION = "3.2.2"
#: the npm registry's ``dist.integrity`` of mathjax@3.2.2 (what ``npm pack --json`` reports)
MATHJAX_INTEGRITY = "sha512-Bt+SSVU8eBG27zChVewOicYs7Xsdt40qm4+UpHyX7k0/O9NliPc+x77k1/FEsPsjKPZGJvtRZM1vO+geW0OhGw=="
#: what the site needs of the package (paths under ``package/``)
PARTS = ("LICENSE", "es5/tex-mml-chtml.js", "es5/input/", "es5/output/chtml/", "es5/a11y/", "es5/ui/", "es5/sre/",
         "es5/adaptors/")

ROOT = Path(__file__).resolve().parent.parent
DEST = ROOT / ".cache" / "mathjax"
STAMP = DEST / "VERSION"


def vendored() -> bool:
    """Whether ``.cache/mathjax`` holds the pinned version."""
    return STAMP.is_file() and STAMP.read_text().split() == [MATHJAX_VERSION, MATHJAX_INTEGRITY]


def _wanted(name: str) -> str | None:
    rel = name.removeprefix("package/")
    return rel if any(rel == p or (p.endswith("/") and rel.startswith(p)) for p in PARTS) else None


def vendor() -> Path:
    """Fetch, check and extract MathJax into ``DEST`` (nothing to do when the pinned version is there)."""
    if vendored():
        return DEST
    if shutil.which("npm") is None:
        sys.exit("vendor_mathjax: npm is needed once to fetch MathJax from the npm registry (apt-get install npm)")
    with tempfile.TemporaryDirectory() as tmp:
        out = subprocess.run(["npm", "pack", f"mathjax@{MATHJAX_VERSION}", "--json", "--pack-destination", tmp],
                             capture_output=True, text=True, check=True, cwd=tmp)
        tgz = Path(tmp) / json.loads(out.stdout)[0]["filename"]
        integrity = "sha512-" + base64.b64encode(hashlib.sha512(tgz.read_bytes()).digest()).decode()
        if integrity != MATHJAX_INTEGRITY:
            sys.exit(f"vendor_mathjax: {tgz.name} has {integrity}, expected the pinned {MATHJAX_INTEGRITY}")
        staging = Path(tmp) / "mathjax"
        with tarfile.open(tgz) as tar:
            for member in tar.getmembers():
                rel = _wanted(member.name)
                if rel is None or not member.isfile():
                    continue
                target = staging / rel.removeprefix("es5/")
                target.parent.mkdir(parents=True, exist_ok=True)
                target.write_bytes(tar.extractfile(member).read())
        if not (staging / "tex-mml-chtml.js").is_file():
            sys.exit(f"vendor_mathjax: {tgz.name} has no es5/tex-mml-chtml.js")
        (staging / "VERSION").write_text(f"{MATHJAX_VERSION} {MATHJAX_INTEGRITY}\n")
        shutil.rmtree(DEST, ignore_errors=True)
        DEST.parent.mkdir(parents=True, exist_ok=True)
        shutil.move(staging, DEST)
    return DEST


if __name__ == "__main__":
    d = vendor()
    files = [f for f in d.rglob("*") if f.is_file()]
    print(f"MathJax {MATHJAX_VERSION}: {len(files)} files, {sum(f.stat().st_size for f in files) / 1e6:.1f} MB "
          f"in {d.relative_to(ROOT)}")
