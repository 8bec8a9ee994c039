"""Former path of :mod:`hbjax.thesis.ch7_coulomb.claims`; warns once."""

from ..._deprecated import moved_module

moved_module(__name__, "hbjax.thesis.ch7_coulomb.claims")
