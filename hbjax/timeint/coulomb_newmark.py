"""Former path of :mod:`hbjax.timeint.coulomb.newmark`; warns once."""

from .._deprecated import moved_module

moved_module(__name__, "hbjax.timeint.coulomb.newmark")
