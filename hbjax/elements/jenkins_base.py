"""Former path of :mod:`hbjax.elements.jenkins` (``_base``); warns once."""

from .._deprecated import moved_module

moved_module(__name__, "hbjax.elements.jenkins._base")
