"""The JavaScript the documentation site runs, shipped with it, so that it works on a machine without internet.

``python docs/vendor_js.py`` (run by ``make docs``) takes two packages from the npm registry, checks each
tarball against the pinned version and sha512 below (the registry's ``dist.integrity``), and extracts into
``.cache/vendor/<package>/`` (ignored by git) the files the site loads; ``docs/hooks.py`` copies them into
``site/javascripts/<package>/``. Nothing is fetched when the site is read.

- ``mathjax`` 3.2.2 (Apache 2.0): of its ``es5/`` build, ``tex-mml-chtml.js`` (TeX input and HTML output in one
  file), the TeX extensions it loads on demand, the CHTML web fonts, the menu, accessibility and speech components
  (loaded when a reader turns them on) and its LICENSE.
- ``iframe-worker`` 1.0.4 (MIT): the shim with which Material's ``offline`` plugin runs the search from ``file://``;
  without it in ``extra.polyfills`` the plugin inserts ``https://unpkg.com/iframe-worker/shim`` into every page.

The tarball comes through ``npm pack`` (one file, no install, no dependencies) when npm is there, or else straight
from the registry's tarball URL (the ``resolved`` of a package-lock) with the standard library: either way the
sha512 decides, so a fresh machine needs only Python and a network once.

Why MathJax 3 shipped rather than KaTeX rendered at build time: the pages already carry their TeX for MathJax
(``pymdownx.arithmatex`` generic mode, and the ``$...$`` of the notebooks' Markdown cells, which mkdocs-jupyter
leaves to the browser), so shipping MathJax changes no page and no docstring; server-side KaTeX would need Node at
every build, a hook over the HTML of each page and notebook, and KaTeX's smaller TeX subset.
"""

from __future__ import annotations

import base64
import hashlib
import io
import json
import shutil
import subprocess
import sys
import tarfile
import tempfile
import urllib.request
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
CACHE = ROOT / ".cache" / "vendor"
REGISTRY = "https://registry.npmjs.org"


@dataclass(frozen=True)
class Package:
    """An npm package shipped with the site: ``parts`` are paths under the tarball's ``package/`` (a trailing ``/``
    takes a folder), ``strip`` a prefix dropped from them in the site (``es5/``)."""

    name: str
    version: str
    integrity: str
    parts: tuple[str, ...]
    strip: str = ""

    @property
    def dest(self) -> Path:
        return CACHE / self.name

    @property
    def tarball(self) -> str:
        return f"{REGISTRY}/{self.name}/-/{self.name}-{self.version}.tgz"

    def vendored(self) -> bool:
        stamp = self.dest / "VERSION"
        return stamp.is_file() and stamp.read_text().split() == [self.version, self.integrity]


PACKAGES = (
    Package("mathjax", "3.2.2",
            "sha512-Bt+SSVU8eBG27zChVewOicYs7Xsdt40qm4+UpHyX7k0/O9NliPc+x77k1/FEsPsjKPZGJvtRZM1vO+geW0OhGw==",
            ("LICENSE", "es5/tex-mml-chtml.js", "es5/input/", "es5/output/chtml/", "es5/a11y/", "es5/ui/", "es5/sre/",
             "es5/adaptors/"), strip="es5/"),
    Package("iframe-worker", "1.0.4",
            "sha512-roeaaI+Lg1LJNfgpCjoRe/+WzEjy9+Z08LoEvu85MCPbBjwm+qXz8Ag5U05lHa6V1CysZyGzE0SOkAtSUA5q7Q==",
            ("LICENSE", "shim/index.js")),
)


def vendored() -> bool:
    """Whether ``.cache/vendor`` holds every package at its pinned version."""
    return all(p.vendored() for p in PACKAGES)


def site_files() -> list[tuple[str, Path]]:
    """(path in the site, file on disk) of every vendored file: ``javascripts/<package>/...``."""
    return [(f"javascripts/{p.name}/{f.relative_to(p.dest).as_posix()}", f)
            for p in PACKAGES for f in sorted(p.dest.rglob("*")) if f.is_file() and f.name != "VERSION"]


def _fetch(pkg: Package, tmp: Path) -> bytes:
    if shutil.which("npm"):
        out = subprocess.run(["npm", "pack", f"{pkg.name}@{pkg.version}", "--json", "--pack-destination", str(tmp)],
                             capture_output=True, text=True, check=True, cwd=tmp)
        return (tmp / json.loads(out.stdout)[0]["filename"]).read_bytes()
    with urllib.request.urlopen(pkg.tarball, timeout=120) as r:
        return r.read()


def _wanted(pkg: Package, name: str) -> str | None:
    rel = name.removeprefix("package/")
    if any(rel == p or (p.endswith("/") and rel.startswith(p)) for p in pkg.parts):
        return rel.removeprefix(pkg.strip)
    return None


def vendor(pkg: Package) -> Path:
    """Fetch, check and extract one package into ``pkg.dest`` (nothing to do when the pinned version is there)."""
    if pkg.vendored():
        return pkg.dest
    with tempfile.TemporaryDirectory() as tmp:
        data = _fetch(pkg, Path(tmp))
        integrity = "sha512-" + base64.b64encode(hashlib.sha512(data).digest()).decode()
        if integrity != pkg.integrity:
            sys.exit(f"vendor_js: {pkg.name}@{pkg.version} has {integrity}, expected the pinned {pkg.integrity}")
        staging = Path(tmp) / "staging"
        with tarfile.open(fileobj=io.BytesIO(data)) as tar:
            for member in tar.getmembers():
                rel = _wanted(pkg, member.name)
                if rel is None or not member.isfile():
                    continue
                target = staging / rel
                target.parent.mkdir(parents=True, exist_ok=True)
                target.write_bytes(tar.extractfile(member).read())
        missing = [p for p in pkg.parts if not p.endswith("/") and not (staging / p.removeprefix(pkg.strip)).is_file()]
        if missing:
            sys.exit(f"vendor_js: {pkg.name}@{pkg.version} has no {missing}")
        (staging / "VERSION").write_text(f"{pkg.version} {pkg.integrity}\n")
        shutil.rmtree(pkg.dest, ignore_errors=True)
        pkg.dest.parent.mkdir(parents=True, exist_ok=True)
        shutil.move(staging, pkg.dest)
    return pkg.dest


if __name__ == "__main__":
    for pkg in PACKAGES:
        files = [f for f in vendor(pkg).rglob("*") if f.is_file()]
        print(f"{pkg.name} {pkg.version}: {len(files)} files, {sum(f.stat().st_size for f in files) / 1e6:.1f} MB "
              f"in {pkg.dest.relative_to(ROOT)}")
