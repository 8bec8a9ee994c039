"""Studies built on the core (``hb.studies``): FRF peak tracking, optimisation, ..."""

from .peak import peak as peak, peak_function as peak_function, Peak as Peak, PeakSeed as PeakSeed
from . import coulomb as coulomb
from . import qstc as qstc
from .coulomb import coulomb_steady_state as coulomb_steady_state, stops_map as stops_map
from .isolas import trace_isolas as trace_isolas, Catalogue as Catalogue
from . import snaking_steps as snaking_steps
from . import griffin as griffin
from .optimise import optimise as optimise, OptimiseResult as OptimiseResult
from . import modal_design as modal_design
