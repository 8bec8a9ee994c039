"""Former path of :mod:`hbjax.thesis.ch9_ring.claims`; warns once."""

from ..._deprecated import moved_module

moved_module(__name__, "hbjax.thesis.ch9_ring.claims")
