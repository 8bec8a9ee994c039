"""The Coulomb frictional oscillator of chapter 7 in the time domain (``hb.timeint.coulomb``): :mod:`.exact`
(the piecewise-analytical, event-driven solution), :mod:`.shooting` (its exact periodic orbits) and
:mod:`.newmark` (the Newmark stick/slip reference)."""

from . import exact as exact
from . import newmark as newmark
from . import shooting as shooting
