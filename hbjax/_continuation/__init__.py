"""The continuation engine (private: :mod:`hbjax` re-exports the public names).

- :mod:`._palc`: :class:`PALC` (step settings) and the compiled loop that runs one chunk of steps;
- :mod:`._driver`: :func:`continue_branch`, chunk after chunk, batches of branches, progress, ``save_to``;
- :mod:`._entry`: the entry points :func:`frf` and :func:`continuation` (with frf's ``harmonics="auto"``);
- :mod:`._branch`, :mod:`._events`: :class:`Branch` and :class:`Event`; :class:`AbstractEvent` and its kinds;
- :mod:`._switch`: branch points and branch switching; :mod:`._codim2`: fold curves.
"""

from ._branch import Branch as Branch, Event as Event
from ._events import AbstractEvent as AbstractEvent, Fold as Fold, BranchPoint as BranchPoint
from ._events import PeriodDoubling as PeriodDoubling, NeimarkSacker as NeimarkSacker
from ._events import AmplitudePeak as AmplitudePeak
from ._events import HarmonicContent as HarmonicContent
from ._events import InternalResonance as InternalResonance
from ._palc import PALC as PALC
from ._driver import ContinuationOptions as ContinuationOptions, continue_branch as continue_branch
from ._entry import continuation as continuation, frf as frf
from ._switch import switch_branch as switch_branch
from ._codim2 import fold_curve as fold_curve, FoldCurve as FoldCurve
