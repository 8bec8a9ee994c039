"""hbjax: differentiable harmonic balance and numerical continuation in JAX (float64 throughout).

This file is the list of public names; the implementation lives in private modules (``_solve``,
``_continuation``, ...) that may move. ``hb.studies``, ``hb.timeint`` and the monodromy functions
are imported on first use (they pull in diffrax), which keeps ``import hbjax`` and the CLI's
start-up short.
"""

import importlib
import os as _os

# One BLAS thread, unless the user chose otherwise: hbjax's linear algebra is many small matrices, which
# XLA already spreads over its own thread pool (batched LAPACK calls); OpenBLAS threads on top of that
# oversubscribe the cores (Hill's eigenproblems ran several times slower: benchmarks/README.md). It takes
# effect because jax loads scipy's OpenBLAS only at its first LAPACK call; where scipy.linalg was imported first
# (its OpenBLAS already loaded, a thread per core), _config sets the loaded library to one thread at run time.
_os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

from . import _config  # noqa: F401  (enables float64 before anything else touches JAX)
from . import elements as elements
from . import models as models
from ._results import RESULTS as RESULTS, HBError as HBError
from .fourier import HarmonicBasis as HarmonicBasis, harmonic_set as harmonic_set, embed as embed
from .model import Model as Model
from ._residual import hb_residual as hb_residual, make_basis as make_basis
from ._problem import AbstractProblem as AbstractProblem, ForcedFRF as ForcedFRF
from ._problem import ForcedInParam as ForcedInParam, Autonomous as Autonomous
from ._newton import Newton as Newton
from ._solve import Solution as Solution, solve as solve
from ._continuation import Branch as Branch, Event as Event
from ._continuation import AbstractEvent as AbstractEvent, Fold as Fold, BranchPoint as BranchPoint
from ._continuation import PeriodDoubling as PeriodDoubling, NeimarkSacker as NeimarkSacker
from ._continuation import AmplitudePeak as AmplitudePeak
from ._continuation import HarmonicContent as HarmonicContent
from ._continuation import InternalResonance as InternalResonance
from ._continuation import PALC as PALC
from ._continuation import ContinuationOptions as ContinuationOptions, continue_branch as continue_branch
from ._continuation import continuation as continuation, frf as frf
from ._stability import Floquet as Floquet, Hill as Hill, floquet as floquet
from ._stability import stability as stability, locate_events as locate_events
from ._continuation import switch_branch as switch_branch
from ._continuation import fold_curve as fold_curve, FoldCurve as FoldCurve
from ._modes import NonlinearMode as NonlinearMode, ModeBranch as ModeBranch, ModeSolution as ModeSolution
from ._modes import nonlinear_mode as nonlinear_mode, nonlinear_mode_at as nonlinear_mode_at
from ._modes import linear_modes as linear_modes
from ._modes import synthesise_frf as synthesise_frf, synthesised_peak as synthesised_peak
from ._modes import SynthesisedFRF as SynthesisedFRF, SynthesisedPeak as SynthesisedPeak
from ._truncation import truncation_error as truncation_error, TruncationError as TruncationError
from ._truncation import AutoHarmonics as AutoHarmonics
from ._solve import auto_harmonics as auto_harmonics
from ._stability import Monodromy as Monodromy
from . import io as io
from . import reduce as reduce
from . import plot as plot

from ._config import __version__ as __version__  # noqa: E402
from ._deprecated import forward as _forward  # noqa: E402

__all__ = [
    "RESULTS", "HBError",
    "HarmonicBasis", "harmonic_set", "embed", "Model", "hb_residual", "make_basis",
    "AbstractProblem", "ForcedFRF", "ForcedInParam", "Autonomous",
    "Newton", "Solution", "solve",
    "Branch", "Event", "AbstractEvent", "Fold", "BranchPoint", "PeriodDoubling", "NeimarkSacker", "AmplitudePeak", "HarmonicContent", "InternalResonance",
    "PALC", "ContinuationOptions", "continue_branch", "continuation", "frf",
    "Floquet", "Hill", "Monodromy", "floquet", "stability", "locate_events", "switch_branch", "fold_curve", "FoldCurve",
    "NonlinearMode", "ModeBranch", "ModeSolution", "nonlinear_mode", "nonlinear_mode_at", "linear_modes",
    "synthesise_frf", "synthesised_peak", "SynthesisedFRF", "SynthesisedPeak",
    "truncation_error", "TruncationError", "auto_harmonics", "AutoHarmonics",
    "elements", "models", "io", "reduce", "plot", "studies", "timeint", "monodromy", "fd_monodromy", "sweep",
    "Saltation", "HillArnoldi", "shooting", "shooting_frf", "shooting_state", "ShootingSolution", "ShootingForced",
    "ShootingAutonomous", "ShootingIntegrator", "ShootingFloquet",
]

_LAZY = {
    "studies": ("hbjax.studies", None),
    "timeint": ("hbjax.timeint", None),
    "sweep": ("hbjax.sweep", None),
    "monodromy": ("hbjax._stability._monodromy", "monodromy"),
    "fd_monodromy": ("hbjax._stability._monodromy", "fd_monodromy"),
    "Saltation": ("hbjax._stability._saltation", "Saltation"),
    "HillArnoldi": ("hbjax._stability._arnoldi", "HillArnoldi"),
    **{name: ("hbjax._shooting", attr) for name, attr in (
        ("shooting", "shooting"), ("shooting_frf", "shooting_frf"), ("shooting_state", "state_of"),
        ("ShootingSolution", "ShootingSolution"), ("ShootingForced", "ShootingForced"),
        ("ShootingAutonomous", "ShootingAutonomous"), ("ShootingIntegrator", "Integrator"),
        ("ShootingFloquet", "ShootingFloquet"))},
}


def _lazy(name):
    if name in _LAZY:
        module, attr = _LAZY[name]
        mod = importlib.import_module(module)
        value = mod if attr is None else getattr(mod, attr)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'hbjax' has no attribute {name!r}")


#: former names (not in ``__all__``): each read warns once with its replacement
__getattr__ = _forward(globals(), {
    "NewtonStatus": ("hbjax._results:RESULTS", "hb.RESULTS"),
    "BranchStatus": ("hbjax._results:RESULTS", "hb.RESULTS"),
    "NewtonOptions": ("hbjax._newton:Newton", "hb.Newton"),
}, fallback=_lazy)


def __dir__():
    return sorted(list(globals()) + list(_LAZY))
