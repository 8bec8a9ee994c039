"""The small builder the notebook generators share: ``md``/``code`` cells in order, then ``write``.

Each ``make_*.py`` in this folder builds one study notebook from source, so its cells can be
reviewed as Python and regenerated after a change (``python notebooks/make_NAME.py``; add ``--execute``
to run it with ``HBJAX_SMALL=1`` and store its outputs, figures included; ``--execute --full`` runs it at full
settings, ``HBJAX_SMALL`` unset, and stores those). CI (tests/test_notebooks.py) always runs them small.

Conventions the tests check (tests/test_notebooks.py):
- a cell that draws figures is made with ``code(..., figure=True)`` (tag ``figure``): each must show at
  least one image when executed; a slider cell uses ``widget=True`` (tag ``widget``);
- stored outputs carry no machine paths and no machine-dependent timings: :data:`SETUP` prints
  warnings without their file names, figures are saved only when ``HBJAX_NOTEBOOK_OUT`` is set, and
  :func:`execute` switches progress bars off (``TQDM_DISABLE``, read by :data:`SETUP`'s ``PROGRESS``: a bar
  shows rates and times) and refuses to
  store an output that names a machine folder (:data:`MACHINE_PATH`);
- the text saying which settings the stored outputs come from is :meth:`Notebook.stored`, so it follows
  the run that wrote them.
"""

import os
import re
import sys
from pathlib import Path

import nbformat as nbf

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent

#: the first lines of every notebook's first code cell
SETUP = r'''
import os, warnings
from pathlib import Path
import numpy as np
import matplotlib.pyplot as plt          # figures are shown inline
import hbjax as hb

warnings.formatwarning = lambda message, category, *args, **kwargs: f"{category.__name__}: {message}\n"
SMALL = bool(os.environ.get("HBJAX_SMALL"))                       # CI settings: coarse grids, few seeds
PROGRESS = not SMALL and not os.environ.get("TQDM_DISABLE")       # bars show times: not in stored outputs
OUT = Path(os.environ["HBJAX_NOTEBOOK_OUT"]) / NAME if os.environ.get("HBJAX_NOTEBOOK_OUT") else None


def save(fig, name):
    """Also write the figure to $HBJAX_NOTEBOOK_OUT/<notebook>/<name>.png when that folder is set."""
    if OUT is not None:
        OUT.mkdir(parents=True, exist_ok=True)
        fig.savefig(OUT / f"{name}.png", dpi=120, bbox_inches="tight")
'''


class Notebook:
    def __init__(self, name: str):
        """``name``: the notebook's file stem (also its output sub-folder)."""
        self.name = name
        self.cells = []
        #: the settings of the run whose outputs :meth:`write` stores: "full", "small" or None (no outputs)
        self.settings = ("full" if "--full" in sys.argv else "small") if "--execute" in sys.argv else None

    def stored(self, small: str, full: str) -> str:
        """A sentence for the markdown: which settings the stored outputs come from, ``small`` / ``full``
        describing the two (e.g. "8 samples, H = 1"), and how to get the other."""
        regen = f"`python notebooks/make_{self.name}.py --execute --full`"
        if self.settings == "full":
            return (f"The stored outputs are from a full run (`HBJAX_SMALL` unset: {full}; {regen}); CI runs the "
                    f"notebook with `HBJAX_SMALL=1` ({small}).")
        if self.settings == "small":
            return (f"The stored outputs are from a `HBJAX_SMALL` run ({small}, the CI settings); the full run "
                    f"({full}) is {regen}.")
        return (f"With `HBJAX_SMALL` set (CI) it runs {small}; without it, {full} ({regen} stores those "
                f"outputs).")

    def md(self, text: str) -> None:
        self.cells.append(nbf.v4.new_markdown_cell(text.strip()))

    def code(self, text: str, *, figure: bool = False, widget: bool = False) -> None:
        cell = nbf.v4.new_code_cell(text.strip())
        tags = (["figure"] if figure else []) + (["widget"] if widget else [])
        if tags:
            cell.metadata["tags"] = tags
        self.cells.append(cell)

    def setup(self, extra: str = "") -> None:
        """The first code cell: :data:`SETUP` plus the notebook's own imports."""
        self.code(f"NAME = {self.name!r}\n" + SETUP.strip() + "\n" + extra.strip())

    def write(self) -> Path:
        """Write ``notebooks/<name>.ipynb`` (a Python 3 kernel notebook); with ``--execute`` on the
        command line, run it first (``HBJAX_SMALL=1``, or full settings with ``--full``; this checkout's
        hbjax) and keep its outputs."""
        nb = nbf.v4.new_notebook(cells=self.cells)
        nb["metadata"]["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
        nb["metadata"]["language_info"] = {"name": "python"}
        if self.settings is not None:
            execute(nb, full=self.settings == "full")
            nb["metadata"]["hbjax"] = {"settings": self.settings}
        path = HERE / f"{self.name}.ipynb"
        nbf.write(nb, path)
        print("wrote", path)
        return path


def execute(nb, *, full: bool = False, timeout: int | None = None):
    """Run ``nb`` in a kernel with this checkout first on the path, at small settings (``HBJAX_SMALL=1``)
    or, with ``full``, at full ones (``HBJAX_SMALL`` unset); scrub the outputs of anything
    machine-specific (execution timestamps, widget state) and raise if one still names a machine folder.
    ``timeout``: seconds per cell (default 1800 small, 7200 full)."""
    from nbclient import NotebookClient

    keys = ("HBJAX_SMALL", "PYTHONPATH", "HBJAX_NOTEBOOK_OUT", "HBJAX_WIDGETS", "TQDM_DISABLE")
    env_keep = {k: os.environ.get(k) for k in keys}
    if full:
        os.environ.pop("HBJAX_SMALL", None)
    else:
        os.environ["HBJAX_SMALL"] = "1"
    os.environ["PYTHONPATH"] = str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", "")
    os.environ.pop("HBJAX_NOTEBOOK_OUT", None)
    os.environ["TQDM_DISABLE"] = "1"   # progress bars (SETUP's PROGRESS) show rates and times: machine-dependent
    os.environ["HBJAX_WIDGETS"] = "0"  # a live slider can stall nbclient (jupyter/nbclient#312); replaced below
    try:
        NotebookClient(nb, timeout=timeout or (7200 if full else 1800), kernel_name="python3",
                       resources={"metadata": {"path": str(HERE)}}, record_timing=False).execute()
    finally:
        for k, v in env_keep.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v
    for cell in nb.cells:
        cell.metadata.pop("execution", None)
        if "widget" in cell.metadata.get("tags", []):  # a live widget cannot be stored: say how to get it
            cell.outputs = [nbf.v4.new_output("stream", name="stdout", text=WIDGET_NOTE)]
        for out in cell.get("outputs", []):
            texts = [out.get("text", "")] + [v for k, v in out.get("data", {}).items() if k.startswith("text/")]
            for text in texts:
                text = text if isinstance(text, str) else "".join(text)
                if MACHINE_PATH.search(text):
                    raise RuntimeError(f"an output names a machine path, not stored: {text[:300]}")
    nb.metadata.pop("widgets", None)
    return nb


WIDGET_NOTE = ("(a slider appears here when the notebook runs in a kernel with ipywidgets: "
               "pip install 'hbjax[widgets]'; the figure above is the static view)\n")


#: what a stored output must not contain (a folder of the machine that ran it)
MACHINE_PATH = re.compile(r"(/tmp/|/var/folders/|/home/|/Users/|/work/|/root/|[A-Z]:\\\\)")
