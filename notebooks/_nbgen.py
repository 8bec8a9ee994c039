"""The small builder the notebook generators share: ``md``/``code`` cells in order, then ``write``.

Each ``make_*.py`` in this folder builds one study notebook from source, so its cells can be
reviewed as Python and regenerated after a change (``python notebooks/make_NAME.py``).
"""

from pathlib import Path

import nbformat as nbf


class Notebook:
    def __init__(self):
        self.cells = []

    def md(self, text: str) -> None:
        self.cells.append(nbf.v4.new_markdown_cell(text.strip()))

    def code(self, text: str) -> None:
        self.cells.append(nbf.v4.new_code_cell(text.strip()))

    def write(self, name: str) -> Path:
        """Write ``notebooks/NAME`` (a Python 3 kernel notebook) and return its path."""
        nb = nbf.v4.new_notebook(cells=self.cells)
        nb["metadata"]["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
        path = Path(__file__).resolve().parent / name
        nbf.write(nb, path)
        print("wrote", path)
        return path
