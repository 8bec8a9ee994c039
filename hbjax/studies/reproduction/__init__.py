"""Former path of :mod:`hbjax.thesis` (the thesis's chapters 7–9 reproduced); warns once."""

from ..._deprecated import moved_module

moved_module(__name__, "hbjax.thesis")
