"""Execute every study notebook end to end (HBJAX_SMALL=1: the notebooks pick small CI settings).

A notebook asserts its own numbers in its cells (against closed forms, time integration or the thesis),
so a failing assertion inside it fails this test. Here we also check what a reader sees: every cell
tagged ``figure`` (notebooks/_nbgen.py) shows at least one image, the kernel imported this checkout's
hbjax, figures are written only where HBJAX_NOTEBOOK_OUT points, and no output names a folder of the
machine that ran it.
"""

import os
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
NOTEBOOKS = sorted((ROOT / "notebooks").glob("*.ipynb"))
sys.path.insert(0, str(ROOT / "notebooks"))
from _nbgen import MACHINE_PATH  # noqa: E402


def _images(cell) -> int:
    return sum("image/png" in out.get("data", {}) for out in cell.get("outputs", []))


def _texts(cell):
    for out in cell.get("outputs", []):
        if "text" in out:
            yield out["text"]
        for key, value in out.get("data", {}).items():
            if key.startswith("text/"):
                yield value if isinstance(value, str) else "".join(value)
        if "traceback" in out:
            yield "\n".join(out["traceback"])


@pytest.mark.slow  # each notebook runs its study in a kernel
@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_notebook_runs_and_shows_its_figures(path, tmp_path, monkeypatch):
    import nbformat
    from nbclient import NotebookClient

    nb = nbformat.read(path, as_version=4)
    figure_cells = [c for c in nb.cells if "figure" in c.metadata.get("tags", [])]
    assert figure_cells, f"{path.name}: no cell is tagged 'figure'"
    # the stored notebook: what a reader of the repository sees
    stored = [(i, _images(c)) for i, c in enumerate(figure_cells)]
    assert all(n >= 1 for _, n in stored), f"{path.name}: stored figure cells without an image: {stored}"
    for c in nb.cells:
        for text in _texts(c):
            assert not MACHINE_PATH.search(text), f"{path.name}: stored output names a machine path: {text[:200]}"

    out = tmp_path / "out"
    monkeypatch.setenv("HBJAX_NOTEBOOK_OUT", str(out))
    # no live sliders under nbclient: a widget's Output messages can leave the client waiting for a kernel that
    # is already idle (jupyter/nbclient#312; griffin_damper hung so until pytest's timeout, in CI and here).
    # The slider code itself is exercised by tests/test_plot.py.
    monkeypatch.setenv("HBJAX_WIDGETS", "0")
    monkeypatch.setenv("PYTHONPATH", str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    nb.cells.insert(0, nbformat.v4.new_code_cell("import hbjax; print('HBJAX_FILE', hbjax.__file__)"))
    client = NotebookClient(nb, timeout=900, kernel_name="python3", resources={"metadata": {"path": str(tmp_path)}})
    client.execute()
    probe = "".join(_texts(nb.cells.pop(0)))
    assert str(ROOT / "hbjax") in probe, f"the kernel imported another hbjax: {probe}"

    counts = [_images(c) for c in nb.cells if "figure" in c.metadata.get("tags", [])]
    assert len(counts) == len(figure_cells) and min(counts) >= 1, f"{path.name}: images per figure cell {counts}"
    for c in nb.cells:
        for text in _texts(c):
            assert str(tmp_path) not in text and not MACHINE_PATH.search(text), \
                f"{path.name}: an output names a machine path: {text[:300]}"
    # saved as well, one PNG per save() call, into the notebook's own sub-folder
    saved = sorted((out / path.stem).glob("*.png"))
    n_saves = sum(c.source.count('save(fig, "') for c in nb.cells if c.cell_type == "code")
    assert len(saved) == n_saves and all(p.stat().st_size > 2000 for p in saved), (saved, n_saves)
