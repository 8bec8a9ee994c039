"""Studies built on the core (``hb.studies``): FRF peak tracking, optimisation, isola tracing, the Coulomb
oscillator's steady states and stops maps. The thesis's chapter code is :mod:`hbjax.thesis`."""

from .._deprecated import forward as _forward
from .peak import peak as peak, peak_function as peak_function, Peak as Peak, PeakSeed as PeakSeed
from . import coulomb as coulomb
from . import qstc as qstc
from .coulomb import coulomb_steady_state as coulomb_steady_state, stops_map as stops_map
from .isolas import trace_isolas as trace_isolas, Catalogue as Catalogue, SymmetryGroup as SymmetryGroup
from .optimise import optimise as optimise, OptimiseResult as OptimiseResult
from . import modal_design as modal_design
from .phase_resonance import phase_resonance as phase_resonance, PhaseResonance as PhaseResonance
from .mistuning import mistuned_peaks as mistuned_peaks, MistuningResult as MistuningResult
from .mistuning import whitehead_bound as whitehead_bound, sample_deviations as sample_deviations
from .mistuned_design import mistuned_design as mistuned_design, MistunedDesign as MistunedDesign

__getattr__ = _forward(globals(), {
    "griffin": ("hbjax.thesis.ch8_griffin.study", "hbjax.thesis.ch8_griffin.study"),
    "snaking_steps": ("hbjax.thesis.ch9_ring.snaking_steps", "hbjax.thesis.ch9_ring.snaking_steps"),
    "reproduction": ("hbjax.thesis", "hbjax.thesis"),
})
