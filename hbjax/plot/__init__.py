"""Figures of hbjax results, in one style (matplotlib, imported on first use).

- Axes are labelled with their quantity and unit (the models are dimensionless unless stated, so a
  unit may be "units of x" or "–"); every label can be overridden.
- Stable parts of a branch are solid, unstable parts dashed; located events (fold, branch point,
  Neimark-Sacker, period doubling) are marked, one marker per kind, and named in the legend.
- A family is coloured by its parameter, with a colour bar.
- Every function takes an optional ``ax=`` (compose your own panels; multi-panel functions take a
  sequence of Axes) and returns the :class:`matplotlib.figure.Figure`.

Functions: :func:`frf`, :func:`family`, :func:`curves` (response curves); :func:`multipliers`,
:func:`fold_curve` (stability); :func:`time_history`, :func:`hysteresis` (signals); :func:`catalogue`,
:func:`shapes` (the ring of chapter 9); :func:`stops_map` (chapter 7); :func:`sweep`, :func:`sweep_map`,
:func:`sweep_curves`, :func:`sweep_histogram` (tables of :mod:`hbjax.sweep`); :func:`convergence` (optimiser);
:func:`backbone`, :func:`synthesis` (nonlinear modes); :func:`explore`, :func:`explore_family`,
:func:`explore_catalogue` (sliders in a notebook, ``hbjax[widgets]``);
:func:`legend` (the package's legend, one entry per label, for axes you added artists to).
"""

from ._style import legend as legend
from .coulomb import stops_map as stops_map
from .explore import explore as explore, explore_catalogue as explore_catalogue, explore_family as explore_family
from .frf import curves as curves, family as family, frf as frf
from .modes import backbone as backbone, synthesis as synthesis
from .optimise import convergence as convergence
from .ring import catalogue as catalogue, in_phase_shape as in_phase_shape, shapes as shapes
from .ring import stable_states_at as stable_states_at
from .signals import hysteresis as hysteresis, time_history as time_history
from .stability import fold_curve as fold_curve, multipliers as multipliers
from .sweep import sweep as sweep, sweep_curves as sweep_curves, sweep_histogram as sweep_histogram
from .sweep import sweep_map as sweep_map
