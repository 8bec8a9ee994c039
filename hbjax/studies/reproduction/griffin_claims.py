"""Former path of :mod:`hbjax.thesis.ch8_griffin.claims`; warns once."""

from ..._deprecated import moved_module

moved_module(__name__, "hbjax.thesis.ch8_griffin.claims")
