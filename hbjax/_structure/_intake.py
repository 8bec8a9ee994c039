r"""Finite-element matrices in: dense or ``scipy.sparse`` arrays, checked before anything compiles; modal or Rayleigh
damping as alternatives to a damping matrix; DOF labels.

A structural model is :math:`M\ddot x + C\dot x + Kx + \sum_e f_e = f`, with ``M`` symmetric positive definite and
``K`` symmetric (positive semi-definite) as finite-element assembly gives them. The damping is one of

- a matrix ``C`` (symmetric);
- **modal damping ratios** :math:`\zeta_j` (one for all modes or one per mode): with the mass-normalised modes
  :math:`K\varphi_j = \omega_j^2 M\varphi_j`, :math:`\Phi^T M\Phi = I`,

  .. math::  C = M\Phi\,\mathrm{diag}(2\zeta_j\omega_j)\,\Phi^T M ,

  so that :math:`\Phi^T C\Phi = \mathrm{diag}(2\zeta_j\omega_j)` (each mode decays with its own ratio);
- **Rayleigh** coefficients ``(α, β)``: :math:`C = \alpha M + \beta K` (ratio :math:`\zeta_j = \alpha/(2\omega_j) +
  \beta\omega_j/2`).

Sparse matrices are accepted as any ``scipy.sparse`` matrix or array; the model stores dense arrays (the HB
residual of the uncondensed model needs them), and the condensation (:mod:`._condense`) and the reductions
(:mod:`hbjax.reduce`) use the sparse structure where it pays (banded eigen-solvers).
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from ..model import dof_index as dof_index, is_sparse as is_sparse, resolve_labels as resolve_labels

__all__ = ["as_dense", "is_sparse", "check_structural", "modal_damping_matrix", "rayleigh_damping_matrix",
           "resolve_labels", "dof_index", "direction"]


def as_dense(name: str, A, n: int | None = None) -> np.ndarray:
    """``A`` (dense, sparse or a scalar for one DOF) as a float64 ``(n, n)`` array; ValueError naming ``name``
    for a non-square or mismatched shape or a non-finite entry."""
    if is_sparse(A):
        A = A.toarray()
    try:
        arr = np.atleast_2d(np.asarray(A, dtype=float))
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected a square matrix (dense or scipy.sparse), got {type(A).__name__}") from None
    if arr.ndim != 2 or arr.shape[0] != arr.shape[1]:
        raise ValueError(f"{name}: must be a square matrix, got shape {arr.shape}")
    if n is not None and arr.shape[0] != n:
        raise ValueError(f"{name}: must be ({n}, {n}) like M, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name}: all entries must be finite")
    return arr


def _asymmetry(A: np.ndarray) -> float:
    scale = np.abs(A).max()
    return 0.0 if scale == 0 else float(np.abs(A - A.T).max() / scale)


def check_structural(M: np.ndarray, K: np.ndarray, C: np.ndarray | None = None, *, rtol: float = 1e-10) -> None:
    """The checks of a finite-element model: ``M`` and ``K`` (and ``C`` if given) symmetric to ``rtol`` relative to
    their largest entry, and ``M`` positive definite (Cholesky). ValueError naming the matrix."""
    for name, A in (("M", M), ("K", K), ("C", C)):
        if A is not None and _asymmetry(A) > rtol:
            raise ValueError(f"{name}: must be symmetric (a finite-element matrix), largest |{name} - {name}ᵀ| is "
                             f"{_asymmetry(A):.3g} of its largest entry")
    try:
        np.linalg.cholesky(M)
    except np.linalg.LinAlgError:
        lo = float(np.linalg.eigvalsh(M).min())
        raise ValueError(f"M: must be positive definite (a singular or indefinite mass matrix has no dynamics on "
                         f"some DOFs), smallest eigenvalue {lo:.3g}") from None


def modal_damping_matrix(M: np.ndarray, K: np.ndarray, ratios) -> np.ndarray:
    r""":math:`C = M\Phi\,\mathrm{diag}(2\zeta_j\omega_j)\,\Phi^T M` for the ratios ζ (a scalar or one per mode, by
    ascending frequency). ValueError naming ``damping_ratios`` for a wrong length or a negative ratio."""
    import scipy.linalg as sl

    n = M.shape[0]
    z = np.asarray(ratios, dtype=float)
    if z.ndim == 0:
        z = np.full(n, float(z))
    if z.shape != (n,):
        raise ValueError(f"damping_ratios: expected a scalar or one ratio per mode ({n}), got shape {z.shape}")
    if not np.all(np.isfinite(z)) or np.any(z < 0):
        raise ValueError(f"damping_ratios: must be finite and >= 0, got {ratios!r}")
    lam, Phi = sl.eigh(K, M)
    w = np.sqrt(np.maximum(lam, 0.0))
    MP = M @ Phi
    return (MP * (2.0 * z * w)) @ MP.T


def rayleigh_damping_matrix(M: np.ndarray, K: np.ndarray, coefficients) -> np.ndarray:
    """:math:`C = αM + βK` for ``coefficients = (α, β)`` (ValueError naming ``rayleigh`` otherwise)."""
    try:
        a, b = (float(v) for v in coefficients)
    except (TypeError, ValueError):
        raise ValueError(f"rayleigh: expected (alpha, beta), got {coefficients!r}") from None
    if not (np.isfinite(a) and np.isfinite(b)) or a < 0 or b < 0:
        raise ValueError(f"rayleigh: alpha and beta must be finite and >= 0, got {coefficients!r}")
    return a * M + b * K


# -- DOF labels --------------------------------------------------------------------------------------------
def direction(labels: Sequence[str] | None, n: int, terms) -> np.ndarray:
    """A direction vector (n,) from ``terms``: a label or index (a unit vector), or a dict ``{dof: coefficient}``
    (``{"a": 1, "b": -1}``: the relative displacement x_a − x_b)."""
    w = np.zeros(n)
    items = terms.items() if isinstance(terms, dict) else [(terms, 1.0)]
    for dof, c in items:
        w[dof_index(labels, n, dof)] += float(c)
    if not np.any(w):
        raise ValueError(f"terms: the direction {terms!r} is zero")
    return w
