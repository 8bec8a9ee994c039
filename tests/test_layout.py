"""The package's layout, read from its syntax trees (no import of hbjax): the import graph has no cycle, no module
imports another module's private name, a private module is imported from inside its package only, the root holds at most 20 modules, the thesis (``hbjax/thesis``) is
imported by the CLI only, and no function runs over 120 lines.

The import graph has one node per module (a package is its ``__init__``) and an arrow for every import statement,
at module level or inside a function: ``from X import n`` points at ``X.n`` when that is a module and at ``X``
otherwise; every package above the target that is not already being imported around the importer (i.e. not one
of its own parent packages) gets an arrow too, because Python runs its ``__init__`` first. Lazy imports by name
(``importlib``: the former names of ``hbjax._deprecated`` and the lazy attributes of ``hbjax``) are not arrows.
"""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PKG = ROOT / "hbjax"

#: at most this many modules at the package root (``__init__.py`` included)
MAX_ROOT_MODULES = 20
#: no function (or method, or nested function) longer than this many lines, ``def`` to last line
MAX_FUNCTION_LINES = 120
#: modules that may name the thesis package in strings: the forwards of former names (hbjax._deprecated)
THESIS_FORWARDS = {"hbjax.studies", "hbjax.studies.isolas", "hbjax.studies.griffin", "hbjax.studies.snaking_steps",
                   "hbjax.studies.reproduction"} | {
    f"hbjax.studies.reproduction.{m}"
    for m in ("core", "coulomb_claims", "griffin_claims", "griffin_peaks", "ring_claims", "ring_pairs")}


def _modules() -> dict[str, tuple[Path, bool, ast.Module]]:
    out = {}
    for path in sorted(PKG.rglob("*.py")):
        parts = list(path.relative_to(ROOT).with_suffix("").parts)
        is_pkg = parts[-1] == "__init__"
        name = ".".join(parts[:-1] if is_pkg else parts)
        out[name] = (path, is_pkg, ast.parse(path.read_text(), filename=str(path)))
    return out


MODULES = _modules()


def _base(module: str, is_pkg: bool, node: ast.ImportFrom) -> str:
    if node.level == 0:
        return node.module or ""
    parts = module.split(".") if is_pkg else module.split(".")[:-1]
    parts = parts[: len(parts) - node.level + 1]
    return ".".join(parts + ([node.module] if node.module else []))


def _imports(module: str):
    """(target module, imported name or None, line) for every import of an hbjax module in ``module``."""
    _, is_pkg, tree = MODULES[module]
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.split(".")[0] == "hbjax":
                    yield alias.name, None, node.lineno
        elif isinstance(node, ast.ImportFrom):
            base = _base(module, is_pkg, node)
            if base.split(".")[0] != "hbjax":
                continue
            for alias in node.names:
                sub = f"{base}.{alias.name}"
                yield (sub, None, node.lineno) if sub in MODULES else (base, alias.name, node.lineno)


def _graph() -> dict[str, set[str]]:
    edges: dict[str, set[str]] = {m: set() for m in MODULES}
    for m in MODULES:
        own = {".".join(m.split(".")[:k]) for k in range(1, len(m.split(".")) + 1)}
        for target, _, _ in _imports(m):
            parts = target.split(".")
            for k in range(2, len(parts) + 1):  # the target and the packages above it (not hbjax itself)
                t = ".".join(parts[:k])
                if t in MODULES and t not in own:
                    edges[m].add(t)
            if target == "hbjax" and m != "hbjax":
                edges[m].add("hbjax")
    return edges


def _cycles(edges: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components with more than one module (Tarjan), and self-imports."""
    index, low, stack, on, out = {}, {}, [], set(), []
    counter = [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in sorted(edges[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1 or v in edges[v]:
                out.append(sorted(comp))

    for v in sorted(edges):
        if v not in index:
            visit(v)
    return out


def test_the_import_graph_has_no_cycle():
    edges = _graph()
    assert sum(len(e) for e in edges.values()) > 300  # the scan sees the package's imports
    assert _cycles(edges) == []


def test_the_cycle_finder_finds_cycles():
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert _cycles({"a": {"a"}}) == [["a"]] and _cycles({"a": {"b"}, "b": set()}) == []


def _is_private(name: str) -> bool:
    return name.startswith("_") and not (name.startswith("__") and name.endswith("__"))


def test_no_module_uses_a_private_name_of_another():
    found = []
    for m, (_path, _, tree) in MODULES.items():
        modules_bound = {}
        for target, name, line in _imports(m):
            if name is not None and _is_private(name) and target != m:
                found.append(f"{m}:{line} imports {target}.{name}")
        # names bound to hbjax modules, then `module._private` attribute reads
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom):
                base = _base(m, MODULES[m][1], node)
                for alias in node.names:
                    if f"{base}.{alias.name}" in MODULES:
                        modules_bound[alias.asname or alias.name] = f"{base}.{alias.name}"
            elif isinstance(node, ast.Import):
                for alias in node.names:
                    if alias.name in MODULES and alias.asname:
                        modules_bound[alias.asname] = alias.name
        for node in ast.walk(tree):
            if (isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name)
                    and node.value.id in modules_bound and _is_private(node.attr)
                    and f"{modules_bound[node.value.id]}.{node.attr}" not in MODULES):
                found.append(f"{m}:{node.lineno} reads {modules_bound[node.value.id]}.{node.attr}")
    assert found == []


def test_private_modules_stay_in_their_package():
    """A private module (or package) ``P._m`` is imported only from inside ``P``: the families' internals
    (``hbjax.studies.isolas._trace``, ``hbjax.elements.jenkins._exact``) are reached through their package."""
    found = []
    for m in MODULES:
        for target, _, line in _imports(m):
            parts = target.split(".")
            for k in range(2, len(parts) + 1):
                if _is_private(parts[k - 1]):
                    owner = ".".join(parts[: k - 1])
                    if not (m == owner or m.startswith(owner + ".")):
                        found.append(f"{m}:{line} imports {'.'.join(parts[:k])}")
                    break
    assert found == []


def test_the_root_holds_few_modules():
    root = sorted(p.name for p in PKG.glob("*.py"))
    assert "__init__.py" in root and "_newton.py" in root
    assert len(root) <= MAX_ROOT_MODULES, root


def _docstrings(tree) -> set[int]:
    ids = set()
    for node in ast.walk(tree):
        if isinstance(node, (ast.Module, ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)) and node.body:
            first = node.body[0]
            if isinstance(first, ast.Expr) and isinstance(first.value, ast.Constant):
                ids.add(id(first.value))
    return ids


def test_the_thesis_is_imported_by_the_cli_only():
    importers = set()
    for m in MODULES:
        for target, _, _ in _imports(m):
            if target == "hbjax.thesis" or target.startswith("hbjax.thesis."):
                importers.add(m)
    outside = {m for m in importers if not (m.startswith("hbjax.thesis") or m.startswith("hbjax.cli"))}
    assert "hbjax.cli.reproduce" in importers and outside == set()
    # by name (the forwards of former names only)
    named = set()
    for m, (_, _, tree) in MODULES.items():
        docs = _docstrings(tree)
        for node in ast.walk(tree):
            if (isinstance(node, ast.Constant) and isinstance(node.value, str) and id(node) not in docs
                    and "hbjax.thesis" in node.value):
                named.add(m)
    assert {m for m in named if not (m.startswith("hbjax.thesis") or m.startswith("hbjax.cli"))} <= THESIS_FORWARDS


def test_former_module_files_only_forward():
    """A former module path (``moved_module``) holds its docstring, one import and the forward, nothing else."""
    shims = []
    for m, (_path, _, tree) in MODULES.items():
        calls = [n for n in ast.walk(tree) if isinstance(n, ast.Call) and getattr(n.func, "id", "") == "moved_module"]
        if calls:
            shims.append(m)
            kinds = [type(n).__name__ for n in tree.body]
            assert kinds == ["Expr", "ImportFrom", "Expr"], (m, kinds)
            target = calls[0].args[1].value
            assert target in MODULES, (m, target)
    assert "hbjax.timeint.coulomb_exact" in shims and "hbjax.elements.jenkins_aft" in shims


def _long_functions() -> dict[str, int]:
    out = {}
    for _m, (path, _, tree) in MODULES.items():
        rel = path.relative_to(ROOT).as_posix()
        for node in ast.walk(tree):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                n = node.end_lineno - node.lineno + 1
                if n > MAX_FUNCTION_LINES:
                    out[f"{rel}:{node.name}"] = n
    return out


def test_no_function_runs_over_120_lines():
    assert _long_functions() == {}


def _drawn_tree() -> tuple[set[str], set[str]]:
    """The modules and folders drawn in docs/design.md's package tree (the fenced block after its marker): two
    spaces of indentation per level; a line starts with one ``folder/`` or with one or more ``module.py``,
    the rest of the line is its description."""
    import re

    text = (ROOT / "docs" / "design.md").read_text()
    block = text.split("<!-- the package tree: tests/test_layout.py compares it with hbjax/ -->", 1)[1]
    lines = block.split("```", 2)[1].strip("\n").splitlines()
    assert lines[0] == "hbjax/"
    token = re.compile(r"^(?:__\w+__|[A-Za-z_]\w*)(?:\.py|/)$")
    files, folders, stack = set(), {"hbjax"}, ["hbjax"]
    for line in lines[1:]:
        indent = len(line) - len(line.lstrip(" "))
        assert indent % 2 == 0 and indent >= 2, line
        del stack[indent // 2:]
        assert len(stack) == indent // 2, f"indented too far: {line!r}"
        paths = []
        for word in line.split():
            if not token.match(word):
                break
            paths.append(word)
        assert paths, f"no module or folder at the start of {line!r}"
        if paths[0].endswith("/"):
            assert len(paths) == 1, line
            stack.append(paths[0][:-1])
            folders.add("/".join(stack))
        else:
            assert all(p.endswith(".py") for p in paths), line
            files |= {"/".join(stack + [p]) for p in paths}
    return files, folders


def test_the_readme_layout_names_the_families():
    """README.md's layout block: one line per subpackage of hbjax (``name/`` two spaces in), every one of them, and
    every root module it names exists."""
    import re

    text = (ROOT / "README.md").read_text()
    block = text.split("## Layout", 1)[1].split("```", 2)[1]
    lines = block.strip("\n").splitlines()
    assert lines[0] == "hbjax/"
    inner = [ln for ln in lines[1:] if ln.startswith("  ") and not ln.startswith("   ")]
    drawn = {ln.split()[0][:-1] for ln in inner if ln.split()[0].endswith("/")}
    named = {w for ln in inner for w in ln.split() if re.fullmatch(r"\w+\.py", w)}
    packages = {p.parent.name for p in PKG.glob("*/__init__.py")}
    assert drawn == packages
    assert named and all((PKG / f).exists() for f in named), sorted(f for f in named if not (PKG / f).exists())


def test_the_drawn_tree_is_the_package():
    files, folders = _drawn_tree()
    actual = {p.relative_to(ROOT).as_posix() for p in PKG.rglob("*.py")}
    actual_folders = {p.parent.relative_to(ROOT).as_posix() for p in PKG.rglob("*.py")}
    assert len(actual) > 100 and "hbjax/_continuation/_palc.py" in files
    assert {"missing from the drawing": sorted(actual - files), "drawn but absent": sorted(files - actual)} == {
        "missing from the drawing": [], "drawn but absent": []}
    assert folders == actual_folders
