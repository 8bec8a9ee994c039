"""The thesis's chapters 7–9 reproduced: a registry of studies, each a figure with its claims and checks.

``hbjax reproduce`` runs them (:mod:`hbjax.cli.reproduce`); :mod:`.core` holds the registry, the cache and the
report writer; :mod:`.coulomb_claims`, :mod:`.griffin_claims`, :mod:`.ring_claims` (and :mod:`.ring_pairs`) register the studies of
chapters 7, 8 and 9.
"""

from .core import Claim as Claim, Study as Study, STUDIES as STUDIES, run as run, select as select
from .core import compare as compare, write_report as write_report
from . import coulomb_claims as coulomb_claims  # noqa: E402  (registers chapter 7)
from . import griffin_claims as griffin_claims  # noqa: E402  (registers chapter 8)
from . import ring_claims as ring_claims  # noqa: E402  (registers chapter 9)
from . import ring_pairs as ring_pairs  # noqa: E402  (registers Figs 9.11–9.12)
