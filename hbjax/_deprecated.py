"""Former names and module paths, each forwarded to its new home with one :class:`DeprecationWarning`.

A namespace lists its former names in a table ``{name: (target, replacement)}``: ``target`` is ``"module"`` or
``"module:attribute"`` (imported on first use, so a former name costs nothing until it is read), ``replacement``
the text the warning recommends. :func:`forward` makes the module ``__getattr__`` of such a namespace (PEP 562:
called only for names the module does not define; the value is then stored, so the warning comes once per name and
process). :func:`moved_module` is the whole body of a former module file: the module becomes its new home.
Nothing of the library itself uses a former name (tests/test_layout.py); every former public name still resolves
(tests/test_public_names.py, tests/test_imports.py).
"""

from __future__ import annotations

import importlib
import sys
import warnings

__all__ = ["forward", "moved_module", "resolve"]


def resolve(target: str):
    """The object ``target`` names: ``"pkg.module"`` or ``"pkg.module:attribute"``."""
    module, _, attr = target.partition(":")
    value = importlib.import_module(module)
    return getattr(value, attr) if attr else value


def forward(namespace: dict, table: dict[str, tuple[str, str]], fallback=None):
    """A module ``__getattr__`` for ``namespace`` (the module's ``globals()``) serving the former names of
    ``table`` with a DeprecationWarning; other names go to ``fallback(name)`` (e.g. the lazy imports of
    :mod:`hbjax`) or raise AttributeError."""
    module = namespace["__name__"]

    def __getattr__(name: str):
        if name in table:
            target, replacement = table[name]
            value = resolve(target)
            warnings.warn(f"{module}.{name} is deprecated; use {replacement}", DeprecationWarning, stacklevel=2)
            namespace[name] = value
            return value
        if fallback is not None:
            return fallback(name)
        raise AttributeError(f"module {module!r} has no attribute {name!r}")

    return __getattr__


def moved_module(name: str, target: str) -> None:
    """Make the former module ``name`` (being imported) the module ``target``, with a DeprecationWarning."""
    warnings.warn(f"the module {name} is deprecated; import {target}", DeprecationWarning, stacklevel=3)
    sys.modules[name] = importlib.import_module(target)
