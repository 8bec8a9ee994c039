"""Every ```python block of the README and of the docs site's pages runs, so an example cannot drift from the API.

The blocks of one file run in order in one namespace (later blocks use what earlier ones defined), in a
temporary working directory; a block that raises or fails its own ``assert`` fails the test. The test id
carries the number of blocks. Also: the docs hook lists every public name, and ``hbjax --version``.
"""

from __future__ import annotations

import importlib.util
import re
import sys
import tomllib
from pathlib import Path

import matplotlib
import pytest

ROOT = Path(__file__).resolve().parent.parent
# docs/design.md is the architecture note for developers, not a page of the site (mkdocs.yml: exclude_docs)
NOT_PAGES = {"design.md"}
FENCE = re.compile(r"^```python[^\n]*\n(.*?)^```", re.S | re.M)


def blocks(path: Path) -> list[str]:
    return FENCE.findall(path.read_text())


def pages() -> list[Path]:
    docs = sorted(p for p in (ROOT / "docs").rglob("*.md") if p.name not in NOT_PAGES)
    return [ROOT / "README.md"] + [p for p in docs if blocks(p)]


FILES = pages()


def test_collector_finds_the_blocks():
    assert "design.md" in (ROOT / "mkdocs.yml").read_text().split("exclude_docs:")[1].split("\n\n")[0]
    counts = {p.relative_to(ROOT).as_posix(): len(blocks(p)) for p in FILES}
    print("python blocks per file:", counts, "total", sum(counts.values()))
    assert counts["README.md"] >= 5 and sum(counts.values()) >= 15, counts


@pytest.mark.timeout(2400)  # the README runs two optimisations and two friction FRF families
@pytest.mark.parametrize("path", FILES, ids=[f"{p.relative_to(ROOT).as_posix()} ({len(blocks(p))} blocks)"
                                             for p in FILES])
@pytest.mark.slow  # the README and docs pages run whole studies
def test_code_blocks_run(path, tmp_path, monkeypatch):
    matplotlib.use("Agg")
    monkeypatch.chdir(tmp_path)
    namespace: dict = {"__name__": "__docs__"}
    for i, code in enumerate(blocks(path)):
        try:
            exec(compile(code, f"{path.name}[block {i + 1}]", "exec"), namespace)
        except Exception as err:
            raise AssertionError(f"{path.name}, python block {i + 1} of {len(blocks(path))}: {err!r}") from err
    import matplotlib.pyplot as plt

    plt.close("all")


def test_api_reference_lists_every_public_name():
    spec = importlib.util.spec_from_file_location("docs_hooks", ROOT / "docs" / "hooks.py")
    hooks = importlib.util.module_from_spec(spec)
    sys.modules["docs_hooks"] = hooks
    spec.loader.exec_module(hooks)
    import hbjax as hb

    for _, module, _ in hooks.NAMESPACES:
        page = hooks.api_page(module, module)
        mod = importlib.import_module(module)
        if hasattr(mod, "__all__"):
            expected = set(mod.__all__)
        elif Path(mod.__file__).name == "__init__.py":  # a package: its `from .x import y as y` re-exports
            expected = set(re.findall(r"\bas (\w+)", Path(mod.__file__).read_text())) | set(getattr(mod, "_LAZY", {}))
        else:  # a module: what it defines
            expected = {n for n, v in vars(mod).items() if not n.startswith("_") and getattr(v, "__module__", "") == module}
        assert expected, module
        for name in expected:
            assert f"[`{name}`]" in page, (module, name)
    assert {"solve", "frf", "Branch", "studies", "timeint", "monodromy", "io"} <= set(hooks.public_names("hbjax"))
    assert hb.__version__


def test_version_matches_pyproject(capsys):
    import hbjax as hb
    from hbjax.cli import main

    version = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["version"]
    with pytest.raises(SystemExit) as exit_:
        main(["--version"])
    assert exit_.value.code == 0
    assert capsys.readouterr().out.strip() == f"hbjax {version}" and hb.__version__ == version
