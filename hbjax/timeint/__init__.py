"""Time integrators (``hb.timeint``)."""

from .._deprecated import forward as _forward
from . import smooth as smooth
from . import coulomb as coulomb
from . import newmark as newmark
from .newmark import newmark_steady as newmark_steady, newmark_transient as newmark_transient

__getattr__ = _forward(globals(), {
    "coulomb_exact": ("hbjax.timeint.coulomb.exact", "hb.timeint.coulomb.exact"),
    "coulomb_newmark": ("hbjax.timeint.coulomb.newmark", "hb.timeint.coulomb.newmark"),
    "coulomb_shooting": ("hbjax.timeint.coulomb.shooting", "hb.timeint.coulomb.shooting"),
})
