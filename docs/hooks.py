"""MkDocs hook: pages generated from the package at build time, so they cannot drift from the code.

- ``api/*.md``: one page per public namespace, one ``::: identifier`` (mkdocstrings) per public name;
  the names come from the modules themselves (``__all__``, or the ``import X as X`` re-exports of
  ``hbjax/__init__.py`` plus its lazy names); ``api/index.md``, the landing page, lists the namespaces.
- ``cli.md``: the ``--help`` of every ``hbjax`` subcommand, from :func:`hbjax.cli.build_parser`.
- ``gallery.md``: every figure in ``docs/gallery/`` with its caption from ``docs/gallery/captions.json``.
- ``notebooks/*``: the study notebooks from ``notebooks/`` (rendered by mkdocs-jupyter from their stored
  outputs, never executed by the build).
- ``javascripts/<package>/*``: the JavaScript the site runs (MathJax, the offline search's iframe-worker shim),
  vendored from the npm registry into ``.cache/vendor`` by ``docs/vendor_js.py`` (``make docs`` runs it), so that
  the site's mathematics and search work without a network.
"""

from __future__ import annotations

import argparse
import importlib
import importlib.util
import inspect
import json
import re
import sys
import types
from pathlib import Path

try:
    from mkdocs.plugins import event_priority
except ModuleNotFoundError:  # tests/test_docs.py imports the hook without the docs extra: it checks only the API pages

    def event_priority(_priority):
        return lambda hook: hook


ROOT = Path(__file__).resolve().parent.parent

#: the site's landing page of the API reference, and where a new reader starts: (namespace, name)
API_INDEX = "api/index.md"
START_HERE = (("hbjax", "solve"), ("hbjax", "frf"), ("hbjax", "continuation"), ("hbjax", "stability"),
              ("hbjax", "Branch"), ("hbjax", "RESULTS"), ("hbjax.io", "save_branch"), ("hbjax.io", "load_branch"),
              ("hbjax.plot", "frf"))

#: (page, module, title) of the API reference, in navigation order
NAMESPACES = (
    ("api/hbjax.md", "hbjax", "hbjax (top level)"),
    ("api/studies.md", "hbjax.studies", "hb.studies"),
    ("api/elements.md", "hbjax.elements", "hb.elements"),
    ("api/models.md", "hbjax.models", "hb.models"),
    ("api/timeint.md", "hbjax.timeint", "hb.timeint"),
    ("api/io.md", "hbjax.io", "hb.io"),
    ("api/reduce.md", "hbjax.reduce", "hb.reduce"),
    ("api/plot.md", "hbjax.plot", "hb.plot"),
    ("api/sweep.md", "hbjax.sweep", "hb.sweep"),
)


def public_names(module_name: str) -> list[str]:
    """The public names of a namespace: ``__all__`` if it has one; for a package its explicit re-exports
    (``from .x import y as y``, PEP 484) and lazily imported names; for a module what it defines."""
    mod = importlib.import_module(module_name)
    if hasattr(mod, "__all__"):
        return list(mod.__all__)
    if Path(mod.__file__).name == "__init__.py":
        names = set(re.findall(r"\bas (\w+)", Path(mod.__file__).read_text())) | set(getattr(mod, "_LAZY", {}))
    else:
        names = {k for k, v in vars(mod).items() if not k.startswith("_") and getattr(v, "__module__", "") == module_name}
    return sorted(names, key=str.lower)


def identifier(module_name: str, name: str) -> str:
    """The mkdocstrings identifier of ``module.name``: where the object is defined."""
    obj = getattr(importlib.import_module(module_name), name)
    if isinstance(obj, types.ModuleType):
        return obj.__name__
    if inspect.isclass(obj) or inspect.isfunction(obj):
        return f"{obj.__module__}.{obj.__qualname__}"
    return f"{module_name}.{name}"


def api_page(module_name: str, title: str) -> str:
    lines = [f"# {title}", "", f"Every public name of `{module_name}`, generated from the package at build time.", ""]
    lines += [f"- [`{n}`](#{identifier(module_name, n)})" for n in public_names(module_name)] + [""]
    own_pages = {module: page for page, module, _ in NAMESPACES}
    for n in public_names(module_name):
        ident = identifier(module_name, n)
        if ident in own_pages and ident != module_name:  # a namespace with a page of its own: link it
            target = Path(own_pages[ident]).relative_to("api").as_posix()
            lines += [f'## {n} {{ #{ident} }}', "", f"The namespace `{ident}`: see [its page]({target}).", ""]
            continue
        obj = getattr(importlib.import_module(module_name), n)
        options = ["    options:", "      heading_level: 2", "      show_root_heading: true",
                   "      show_root_full_path: false"]
        if isinstance(obj, types.ModuleType):
            options += ["      show_submodules: false", "      members_order: source"]
        if ident.split(".")[-1] != n:
            options += [f'      heading: "{n}"']
        lines += [f"::: {ident}", *options, ""]
    return "\n".join(lines)


def _summary(module_name: str) -> str:
    """The first paragraph of a module's docstring, on one line (Markdown table cell)."""
    doc = (importlib.import_module(module_name).__doc__ or "").strip()
    return " ".join(doc.split("\n\n")[0].split()).replace("|", "\\|")


def api_index_page() -> str:
    """The landing page of ``api/``: every namespace with its summary and its number of public names, then the
    names a new reader starts from (each must exist: the build fails on a stale entry)."""
    lines = ["# API reference", "",
             "One page per public namespace, generated from the package at build time (every public name with its",
             "docstring, signature and equations), so that the reference cannot drift from the code.", "",
             "| namespace | what it holds | public names |", "|---|---|---|"]
    for page, module, title in NAMESPACES:
        target = Path(page).relative_to("api").as_posix()
        lines.append(f"| [`{title}`]({target}) | {_summary(module)} | {len(public_names(module))} |")
    lines += ["", "## Where to start", ""]
    pages = {module: Path(page).relative_to("api").as_posix() for page, module, _ in NAMESPACES}
    for module, name in START_HERE:
        if name not in public_names(module):
            raise ValueError(f"docs/hooks.py START_HERE: {module}.{name} is not a public name")
        obj = getattr(importlib.import_module(module), name)
        first = (inspect.getdoc(obj) or "").split("\n\n")[0].replace("\n", " ").replace("|", "\\|")
        short = "hb" if module == "hbjax" else "hb." + module.split(".", 1)[1]
        lines.append(f"- [`{short}.{name}`]({pages[module]}#{identifier(module, name)}): {first}")
    lines += ["", "The command line is described in [Command line](../cli.md); the statuses every solver reports are",
              "the members of `hb.RESULTS` (each prints as `NAME: message`).", ""]
    return "\n".join(lines)


def _vendored_files(config):
    """The vendored JavaScript (``docs/vendor_js.py``) as site files under ``javascripts/<package>/``."""
    from mkdocs.structure.files import File

    spec = importlib.util.spec_from_file_location("vendor_js", ROOT / "docs" / "vendor_js.py")
    vendor = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = vendor  # its dataclass looks its module up there
    spec.loader.exec_module(vendor)
    if not vendor.vendored():
        raise RuntimeError(f"the site's JavaScript is not in {vendor.CACHE}: run `make docs`, or "
                           "`python docs/vendor_js.py` once (it takes MathJax and iframe-worker from the npm registry)")
    return [File.generated(config, dest, abs_src_path=str(src)) for dest, src in vendor.site_files()]


def _subparsers(parser: argparse.ArgumentParser):
    for action in parser._actions:  # argparse has no public accessor for its subparsers
        if isinstance(action, argparse._SubParsersAction):
            yield from action.choices.items()


def cli_page() -> str:
    from hbjax.cli import build_parser

    lines = ["# Command line", "", "The `hbjax` command; this page is the `--help` of every subcommand, generated",
             "from the parser at build time.", ""]

    def walk(parser, prog):
        lines.extend([f"## `{prog}`", "", "```text", parser.format_help().rstrip(), "```", ""])
        for name, sub in _subparsers(parser):
            walk(sub, f"{prog} {name}")

    parser = build_parser()
    parser.prog = "hbjax"
    walk(parser, "hbjax")
    return "\n".join(lines)


def gallery_page() -> str:
    captions = json.loads((ROOT / "docs" / "gallery" / "captions.json").read_text())
    lines = ["# Figure gallery", "", "Figures made by `python docs/make_gallery.py` (small settings, a few minutes);",
             "the study notebooks draw the full-resolution versions of the thesis figures.", ""]
    for png in sorted((ROOT / "docs" / "gallery").glob("*.png")):
        entry = captions[png.name]
        lines += [f"## {entry['title']}", "", f"![{entry['title']}](gallery/{png.name})", "", entry["caption"], ""]
    missing = set(captions) - {p.name for p in (ROOT / "docs" / "gallery").glob("*.png")}
    if missing:
        raise ValueError(f"docs/gallery/captions.json names missing figures: {sorted(missing)}")
    return "\n".join(lines)


@event_priority(100)  # before mkdocs-jupyter's on_files, so that it converts the notebooks added here
def on_files(files, config):
    from mkdocs.structure.files import File

    files.append(File.generated(config, API_INDEX, content=api_index_page()))
    for page, module, title in NAMESPACES:
        files.append(File.generated(config, page, content=api_page(module, title)))
    for f in _vendored_files(config):
        files.append(f)
    files.append(File.generated(config, "cli.md", content=cli_page()))
    files.append(File.generated(config, "gallery.md", content=gallery_page()))
    for nb in sorted((ROOT / "notebooks").glob("*.ipynb")):
        files.append(File(f"notebooks/{nb.name}", src_dir=str(ROOT), dest_dir=config["site_dir"],
                          use_directory_urls=config["use_directory_urls"]))
    return files
