"""``python -m hbjax.cli``: the ``hbjax`` command."""

from . import console

console()
