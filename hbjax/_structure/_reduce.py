r"""Reduction of finite-element models: Craig–Bampton and modal truncation with residual flexibility.

Both are Ritz transformations :math:`x = T q`; the reduced model has :math:`M_r = T^T M T`, :math:`K_r = T^T K T`
(:math:`C_r = T^T C T`, or damping given on the reduced model), forcing :math:`T^T f`, and its elements act
through :math:`w T` (:mod:`._dofs`). The result is a :class:`ReducedModel`, a :class:`hbjax.Model` that also holds
``recovery`` = T, so that :meth:`ReducedModel.recover` returns every physical DOF's coefficients.

**Craig–Bampton** (Craig & Bampton, AIAA J. 6 (1968) 1313; Craig & Kurdila, *Fundamentals of Structural
Dynamics*, 2006, §18.4). With the boundary DOFs b (the contact DOFs) and the interior i:

.. math::  T = \begin{bmatrix} I & 0 \\ \Psi & \Phi_i \end{bmatrix},\qquad \Psi = -K_{ii}^{-1}K_{ib},\qquad
           K_{ii}\Phi_i = M_{ii}\Phi_i\Lambda_i,\ \Phi_i^T M_{ii}\Phi_i = I

(static constraint modes and the ``n_modes`` lowest fixed-interface modes); ``q = [x_b, η]``, so the boundary
DOFs stay physical. Static response to boundary loads is exact; the eigenfrequencies are upper bounds that
converge as ``n_modes`` grows (exact when every interior mode is kept).

**Modal truncation with residual flexibility** (MacNeal 1971; Craig & Kurdila §18.6). With the ``n_modes`` lowest
modes :math:`\Phi_k` of the whole structure and the DOFs a that carry loads or contacts,

.. math::  T = [\Phi_k,\ \Psi_a],\qquad \Psi_a = \big(K^{-1} - \Phi_k\Lambda_k^{-1}\Phi_k^T\big)E_a

(the residual-flexibility attachment modes; :math:`\Phi_k^T M\Psi_a = 0` and :math:`\Phi_k^T K\Psi_a = 0`), so
the static response to loads at a is exact. Needs a nonsingular K (a restrained structure).
"""

from __future__ import annotations

import jax.numpy as jnp
import numpy as np

from ..model import Model
from . import _intake
from ._build import from_matrices
from ._dofs import map_elements

__all__ = ["ReducedModel", "craig_bampton", "modal_truncation"]


class ReducedModel(Model):
    """A :class:`hbjax.Model` in reduced coordinates q, with ``recovery`` T (n_physical, n_reduced): x = T q."""

    _data = Model._data + ("recovery",)
    _static = Model._static + ("physical_labels",)

    def __init__(self, model: Model, recovery, physical_labels=None):
        self._set(**{k: getattr(model, k) for k in Model._data + Model._static},
                  recovery=jnp.asarray(recovery, dtype=float), physical_labels=physical_labels)

    @property
    def n_physical(self) -> int:
        return int(self.recovery.shape[0])

    def recover(self, X):
        """Physical coefficients from reduced ones: X (..., n_rows·r) → (..., n_rows·n) (the harmonic-major layout
        of :mod:`hbjax.fourier`), :math:`x = T q` row by row."""
        X = jnp.asarray(X)
        r = self.n_dof
        if X.shape[-1] % r:
            raise ValueError(f"X: the last axis ({X.shape[-1]}) must be a multiple of the reduced size {r}")
        out = X.reshape(X.shape[:-1] + (X.shape[-1] // r, r)) @ self.recovery.T
        return out.reshape(out.shape[:-2] + (-1,))


def _dofs(name, dofs, labels, n):
    items = [dofs] if isinstance(dofs, (int, np.integer, str)) else list(dofs)
    if not items:
        raise ValueError(f"{name}: expected at least one DOF")
    idx = []
    for d in items:
        try:
            idx.append(_intake.dof_index(labels, n, d))
        except ValueError as err:
            raise ValueError(f"{name}: {str(err).removeprefix('dof: ')}") from None
    if len(set(idx)) != len(idx):
        raise ValueError(f"{name}: DOFs must be distinct, got {items}")
    return np.asarray(idx, dtype=int)


def _n_modes(n_modes, available, what):
    if not isinstance(n_modes, (int, np.integer)) or isinstance(n_modes, bool) or n_modes < 0:
        raise ValueError(f"n_modes: must be an integer >= 0, got {n_modes!r}")
    if n_modes > available:
        raise ValueError(f"n_modes: {n_modes} modes requested but {what} has only {available} DOFs")
    return int(n_modes)


def _lowest_modes(K, M, k):
    """The k lowest eigenpairs of K φ = λ M φ, M-normalised (dense symmetric-definite solver)."""
    import scipy.linalg as sl

    if k == 0:
        return np.zeros(0), np.zeros((K.shape[0], 0))
    lam, Phi = sl.eigh(K, M, subset_by_index=[0, k - 1])
    return lam, Phi


def _finish(M, K, C, T, *, damping_ratios, rayleigh, force, force_sin, elements, labels, reduced_labels):
    Mr, Kr = T.T @ M @ T, T.T @ K @ T
    Mr, Kr = 0.5 * (Mr + Mr.T), 0.5 * (Kr + Kr.T)           # symmetric to round-off
    Cr = None if C is None else 0.5 * (T.T @ C @ T + (T.T @ C @ T).T)
    n = M.shape[0]
    from ._build import physical_force

    fc, fs = (None if f is None else T.T @ physical_force(name, f, labels, n)
              for name, f in (("force", force), ("force_sin", force_sin)))
    model = from_matrices(Mr, Kr, Cr, damping_ratios=damping_ratios, rayleigh=rayleigh, force=fc, force_sin=fs,
                          elements=map_elements(tuple(elements), T), dof_labels=reduced_labels, symmetry_rtol=1e-8)
    return ReducedModel(model, T, labels)


def _inputs(M, K, C, dof_labels):
    M = _intake.as_dense("M", M)
    n = M.shape[0]
    K = _intake.as_dense("K", K, n)
    C = None if C is None else _intake.as_dense("C", C, n)
    _intake.check_structural(M, K, C)
    return M, K, C, _intake.resolve_labels(dof_labels, n)


def craig_bampton(M, K, boundary, n_modes: int, *, C=None, damping_ratios=None, rayleigh=None, force=None,
                  force_sin=None, elements=(), dof_labels=None) -> ReducedModel:
    """The Craig–Bampton reduction (module docstring) onto ``boundary`` (indices or labels: the contact and load
    DOFs) plus ``n_modes`` fixed-interface modes.

    ``M``, ``K``, ``C``: physical matrices (dense or ``scipy.sparse``); ``damping_ratios``/``rayleigh``: damping of
    the *reduced* model (:func:`hbjax.Model.from_matrices`); ``force``, ``force_sin``, ``elements``: in physical
    DOFs, mapped to the reduced ones. Reduced DOF labels: the boundary's labels, then ``mode1 … modeK``.
    """
    M, K, C, labels = _inputs(M, K, C, dof_labels)
    n = M.shape[0]
    b = _dofs("boundary", boundary, labels, n)
    i = np.setdiff1d(np.arange(n), b)
    k = _n_modes(n_modes, i.size, "the interior (DOFs not in boundary)")
    T = np.zeros((n, b.size + k))
    T[b, np.arange(b.size)] = 1.0
    if i.size:
        Kii = K[np.ix_(i, i)]
        try:
            cho = np.linalg.cholesky(Kii)
        except np.linalg.LinAlgError:
            raise ValueError("boundary: K on the interior DOFs is not positive definite (the boundary does not "
                             "hold the structure's rigid-body motion); add DOFs to boundary") from None
        import scipy.linalg as sl

        T[np.ix_(i, np.arange(b.size))] = -sl.cho_solve((cho, True), K[np.ix_(i, b)])
        _, Phi = _lowest_modes(Kii, M[np.ix_(i, i)], k)
        T[np.ix_(i, b.size + np.arange(k))] = Phi
    names = [labels[j] if labels else f"x{j}" for j in b] + [f"mode{j + 1}" for j in range(k)]
    return _finish(M, K, C, T, damping_ratios=damping_ratios, rayleigh=rayleigh, force=force, force_sin=force_sin,
                   elements=elements, labels=labels, reduced_labels=names)


def modal_truncation(M, K, n_modes: int, *, residual=(), C=None, damping_ratios=None, rayleigh=None, force=None,
                     force_sin=None, elements=(), dof_labels=None) -> ReducedModel:
    """The ``n_modes`` lowest modes plus the residual-flexibility attachment modes of the DOFs ``residual`` (module
    docstring); other arguments as in :func:`craig_bampton`. Reduced labels: ``mode1 … modeK``, then
    ``resid.<label>``."""
    M, K, C, labels = _inputs(M, K, C, dof_labels)
    n = M.shape[0]
    a = _dofs("residual", residual, labels, n) if (np.size(residual) if not isinstance(residual, str) else 1) \
        else np.zeros(0, dtype=int)
    k = _n_modes(n_modes, n - a.size, "the model (less the residual DOFs)")
    if k + a.size == 0:
        raise ValueError("n_modes: at least one mode or one residual DOF is needed")
    lam, Phi = _lowest_modes(K, M, k)
    cols = [Phi]
    if a.size:
        try:
            cho = np.linalg.cholesky(K)
        except np.linalg.LinAlgError:
            raise ValueError("K: residual flexibility needs a positive definite K (a restrained structure); "
                             "use craig_bampton for a free one") from None
        import scipy.linalg as sl

        E = np.zeros((n, a.size))
        E[a, np.arange(a.size)] = 1.0
        cols.append(sl.cho_solve((cho, True), E) - (Phi / lam) @ Phi[a].T)
    T = np.concatenate(cols, axis=1)
    names = [f"mode{j + 1}" for j in range(k)] + [f"resid.{labels[j] if labels else j}" for j in a]
    return _finish(M, K, C, T, damping_ratios=damping_ratios, rayleigh=rayleigh, force=force, force_sin=force_sin,
                   elements=elements, labels=labels, reduced_labels=names)
