"""Former path of :mod:`hbjax.thesis` (the thesis's chapters 7–9 reproduced): its names and its former modules
(``core``, ``coulomb_claims``, ``griffin_claims``, ``griffin_peaks``, ``ring_claims``, ``ring_pairs``) forward
to their new homes, each with one DeprecationWarning."""

from ..._deprecated import forward as _forward

_MODULES = {
    "core": "hbjax.thesis.registry",
    "coulomb_claims": "hbjax.thesis.ch7_coulomb.claims",
    "griffin_claims": "hbjax.thesis.ch8_griffin.claims",
    "griffin_peaks": "hbjax.thesis.ch8_griffin.peaks",
    "ring_claims": "hbjax.thesis.ch9_ring.claims",
    "ring_pairs": "hbjax.thesis.ch9_ring.pairs",
}

__getattr__ = _forward(globals(), {
    **{name: (f"hbjax.thesis:{name}", f"hbjax.thesis.{name}")
       for name in ("Claim", "Study", "STUDIES", "run", "select", "compare", "write_report")},
    **{name: (target, target) for name, target in _MODULES.items()},
})
