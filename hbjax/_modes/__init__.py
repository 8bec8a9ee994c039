"""Nonlinear modes (private: :mod:`hbjax` re-exports the public names): :mod:`._epmc` (the extended periodic motion
concept: :class:`NonlinearMode`, :func:`nonlinear_mode`, :class:`ModeBranch`, with its ``harmonics="auto"``) and
:mod:`._synthesis` (forced responses synthesised from a mode: :func:`synthesise_frf`, :func:`synthesised_peak`).
"""

from ._epmc import NonlinearMode as NonlinearMode, ModeBranch as ModeBranch, ModeSolution as ModeSolution
from ._epmc import nonlinear_mode as nonlinear_mode, nonlinear_mode_at as nonlinear_mode_at
from ._epmc import linear_modes as linear_modes
from ._synthesis import synthesise_frf as synthesise_frf, synthesised_peak as synthesised_peak
from ._synthesis import SynthesisedFRF as SynthesisedFRF, SynthesisedPeak as SynthesisedPeak
