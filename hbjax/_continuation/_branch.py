"""The result of a continuation: a branch of periodic solutions, its events and (later) its stability."""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from .._problem import AbstractProblem
from .._results import RESULTS
from ..fourier import HarmonicBasis, max_abs


@dataclass(frozen=True)
class Event:
    """A located special point: ``kind`` in {fold, branch_point, neimark_sacker, period_doubling}.

    ``index``: the event lies between branch points ``index`` and ``index + 1``; ``y`` = [z, λ] the
    located point; ``converged``: whether the locating solve converged (else ``y`` is the bracket
    interpolation); ``data``: kind-specific extras (multipliers, null vectors, ...).
    """

    kind: str
    index: int
    omega: float
    param: float
    X: np.ndarray
    y: np.ndarray
    converged: bool = True
    data: dict = field(default_factory=dict)


@dataclass(frozen=True)
class Branch:
    """A continued branch: per point ``X`` (n_points, n_coef), ``omega``, ``param`` (λ); ``tangent``,
    ``iterations`` and ``det_sign`` (sign of det [J; tᵀ], flips at simple branch points);
    ``status`` (:class:`hbjax.RESULTS`), ``events``; ``stable``/``multipliers`` once stability ran."""

    problem: AbstractProblem
    y: np.ndarray
    tangent: np.ndarray
    iterations: np.ndarray
    det_sign: np.ndarray
    status: RESULTS
    events: tuple[Event, ...] = ()
    stable: np.ndarray | None = None
    multipliers: np.ndarray | None = None
    info: dict = field(default_factory=dict)

    # -- views -------------------------------------------------------------------------------
    @property
    def basis(self) -> HarmonicBasis:
        return self.problem.basis

    @property
    def n_points(self) -> int:
        return self.y.shape[0]

    def __len__(self) -> int:
        return self.n_points

    @property
    def X(self) -> np.ndarray:
        return np.asarray(self.problem.X_of(self.y))

    @property
    def param(self) -> np.ndarray:
        return self.y[:, -1]

    @property
    def omega(self) -> np.ndarray:
        return np.asarray(self.problem.omega_of(self.y))

    @property
    def param_name(self) -> str:
        return self.problem.param

    def harmonic_amplitude(self, dof: int = 0, h: int = 1) -> np.ndarray:
        """sqrt(c_h² + s_h²) of DOF ``dof`` at every point."""
        return np.asarray(self.basis.harmonic_amplitude(self.X, dof, h))

    def amplitude(self, dof: int = 0) -> np.ndarray:
        """max_t |x_dof(t)| at every point (exact maximum of the trig polynomial)."""
        return amplitudes(self.basis, self.X, dof)

    def folds(self) -> list[Event]:
        return [e for e in self.events if e.kind == "fold"]

    def replace(self, **changes) -> "Branch":
        return replace(self, **changes)

    @property
    def ok(self) -> bool:
        return self.status.ok


def amplitudes(basis: HarmonicBasis, X, dof: int = 0) -> np.ndarray:
    """max_t |x_dof(t)| for each coefficient vector in X (k, n_coef), in NumPy (:func:`~hbjax.fourier.max_abs`:
    a compiled program per branch length cost more than the arithmetic)."""
    X = np.atleast_2d(np.asarray(X, dtype=float))
    if X.shape[0] == 0:
        return np.zeros(0)
    return max_abs(basis, X.reshape(X.shape[0], basis.n_rows, basis.n_dof)[:, :, dof])
