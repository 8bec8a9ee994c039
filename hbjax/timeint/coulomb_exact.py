"""Former path of :mod:`hbjax.timeint.coulomb.exact`; warns once."""

from .._deprecated import moved_module

moved_module(__name__, "hbjax.timeint.coulomb.exact")
