"""Griffe extension: the reStructuredText spellings of our docstrings, turned into the site's Markdown.

- ``:math:`x``` → ``$x$`` and ``.. math:: ...`` (with its indented continuation) → a ``$$ ... $$`` block,
  rendered by pymdownx.arithmatex + MathJax;
- ``:func:`name``` (and ``:class:``, ``:mod:``, ``:meth:``, ``:data:``, ``:attr:``) → ```name``` (code,
  no cross-reference: several name other packages);
- ``Name::`` ending a paragraph, followed by an indented block → ``Name:`` and a fenced code block.
"""

from __future__ import annotations

import re

import griffe

_ROLE = re.compile(r":(?:py:)?(?:func|class|mod|meth|data|attr|obj|exc):`~?([^`]+)`")
_MATH = re.compile(r":math:`([^`]+)`")


def rst_to_markdown(text: str) -> str:
    text = _MATH.sub(lambda m: f"${m.group(1)}$", text)
    text = _ROLE.sub(lambda m: f"`{m.group(1)}`", text)
    out: list[str] = []
    lines = text.splitlines()
    i = 0
    while i < len(lines):
        line = lines[i]
        stripped = line.lstrip()
        indent = len(line) - len(stripped)
        if stripped.startswith(".. math::") or (stripped.endswith("::") and not stripped.startswith("..")):
            is_math = stripped.startswith(".. math::")
            head = stripped[len(".. math::"):].strip() if is_math else ""
            body = [head] if head else []
            j = i + 1
            while j < len(lines) and (not lines[j].strip() or len(lines[j]) - len(lines[j].lstrip()) > indent):
                body.append(lines[j])
                j += 1
            while body and not body[-1].strip():
                body.pop()
            pad = " " * indent
            if is_math:
                out += ["", pad + "$$", *(pad + b.strip() for b in body), pad + "$$", ""]
            else:
                lead = stripped[:-1].rstrip()
                if lead:
                    out.append(pad + lead + ":")
                cut = min((len(b) - len(b.lstrip()) for b in body if b.strip()), default=0)
                out += ["", pad + "```python", *(pad + b[cut:] for b in body), pad + "```", ""]
            i = j
            continue
        out.append(line)
        i += 1
    return "\n".join(out)


class RstToMarkdown(griffe.Extension):
    def on_instance(self, *, obj: griffe.Object, **kwargs) -> None:
        if obj.docstring is not None:
            obj.docstring.value = rst_to_markdown(obj.docstring.value)
