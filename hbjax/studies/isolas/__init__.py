"""Isolas and connecting branches of cyclic chains (``hb.studies.trace_isolas``): :mod:`._trace` holds the tracer,
its catalogue, the symmetry operations (modulo a :class:`SymmetryGroup`, :mod:`._group`) and the classification of points by localisation pattern. The ring's
snaking study of chapter 9 (``ring_snaking`` and its time-integration checks) is :mod:`hbjax.thesis.ch9_ring.study`.
"""

from ..._deprecated import forward as _forward
from ._group import SymmetryGroup as SymmetryGroup
from ._trace import trace_isolas as trace_isolas, Catalogue as Catalogue, CatalogueBranch as CatalogueBranch
from ._trace import anticontinuum_seeds as anticontinuum_seeds, kicked_initial_conditions as kicked_initial_conditions
from ._trace import symmetry_images as symmetry_images, symmetric_distance as symmetric_distance
from ._trace import on_branch as on_branch
from ._trace import CATALOGUE_SCHEMA as CATALOGUE_SCHEMA  # the version in catalogue.json and summary.json
from ._trace import symmetric_period as symmetric_period, orbit_size as orbit_size, recount_unique as recount_unique
from ._trace import localisation_pattern as localisation_pattern, canonical_pattern as canonical_pattern
from ._trace import u_max as u_max, x_max as x_max, energy_shares as energy_shares
from ._trace import phase_windings as phase_windings, is_phase_loop as is_phase_loop
# helpers of the tracer that the chapter-9 snaking catalogue reuses (hbjax.thesis.ch9_ring.catalogue, .patterns)
from ._trace import complex_amplitudes as complex_amplitudes, aligned_sq_dist as aligned_sq_dist
from ._trace import as_solutions as as_solutions, pad_batch as pad_batch, join_directions as join_directions

__all__ = ["trace_isolas", "SymmetryGroup", "on_branch", "anticontinuum_seeds", "kicked_initial_conditions", "Catalogue", "CatalogueBranch",
           "symmetry_images", "symmetric_distance", "symmetric_period", "localisation_pattern", "canonical_pattern",
           "u_max", "x_max", "energy_shares", "orbit_size", "recount_unique", "phase_windings", "is_phase_loop"]

__getattr__ = _forward(globals(), {
    name: (f"hbjax.thesis.ch9_ring.study:{name}", f"hbjax.thesis.ch9_ring.study.{name}")
    for name in ("ring_snaking", "block_patterns", "ti_multipliers", "hb_stable_states_by_ti")
})
