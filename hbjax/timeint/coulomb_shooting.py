"""Former path of :mod:`hbjax.timeint.coulomb.shooting`; warns once."""

from .._deprecated import moved_module

moved_module(__name__, "hbjax.timeint.coulomb.shooting")
