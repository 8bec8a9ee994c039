"""Former path of :mod:`hbjax.thesis.registry`; warns once."""

from ..._deprecated import moved_module

moved_module(__name__, "hbjax.thesis.registry")
