"""The thesis's chapters 7–9 reproduced: a registry of studies, each a figure with its claims and checks.

``hbjax reproduce`` runs them (:mod:`hbjax.cli.reproduce`); nothing in the library imports this package.
:mod:`.registry` holds the registry, the cache and the report writer; each chapter is a sub-package that
registers its studies: :mod:`.ch7_coulomb` (the Coulomb oscillator), :mod:`.ch8_griffin` (the Griffin damper:
``study`` the FRF families, ``peaks`` the peak scans, ``claims``) and :mod:`.ch9_ring` (the self-excited ring:
``study`` the snaking run and its time-integration checks, ``snaking_steps``, ``claims``, ``pairs``, and the
one-harmonic snaking catalogue of issue 33: ``patterns``, ``catalogue``, ``catalogue_claims``, ``open_tree``); Fig 7.13 is
:mod:`.ch7_coulomb.dissipation`. The last two register after the others (the committed table keeps its numbers).
"""

from .registry import Claim as Claim, Study as Study, STUDIES as STUDIES, run as run, select as select
from .registry import compare as compare, write_report as write_report
from .ch7_coulomb import claims as coulomb_claims  # noqa: E402, F401  (registers chapter 7)
from .ch8_griffin import claims as griffin_claims  # noqa: E402, F401  (registers chapter 8)
from .ch9_ring import claims as ring_claims  # noqa: E402, F401  (registers chapter 9)
from .ch9_ring import pairs as ring_pairs  # noqa: E402, F401  (registers Figs 9.11–9.12)
from .ch7_coulomb import dissipation as coulomb_dissipation  # noqa: E402, F401  (Fig 7.13, registered last)
from .ch9_ring import catalogue_claims as ring_catalogue  # noqa: E402, F401  (the snaking catalogue, registered last)
from .ch9_ring import open_tree as ring_open_tree  # noqa: E402, F401  (the open tree, after the catalogue)
