r"""``hb.Model.from_matrices`` / ``hb.Model.from_file``: a :class:`hbjax.Model` from finite-element matrices.

Everything is checked in Python before anything compiles (:mod:`._intake`): square matrices of one size, symmetric
``M``, ``K`` (and ``C``), a positive definite ``M``, one damping description, forcing vectors of length n (or a
``{dof: amplitude}`` dict over labels), and ``dof_labels`` (distinct, one per DOF). The damping is a matrix ``C``,
modal ratios ``damping_ratios`` (:func:`._intake.modal_damping_matrix`) or Rayleigh coefficients ``rayleigh``
(:func:`._intake.rayleigh_damping_matrix`); none means undamped.
"""

from __future__ import annotations

import numpy as np

from . import _intake
from ._readers import read_matrices

__all__ = ["from_matrices", "from_file", "physical_force"]


def physical_force(name, value, labels, n):
    """A forcing vector (n,) from an array or a ``{dof: amplitude}`` dict; ValueError naming ``name``."""
    if value is None:
        return None
    if isinstance(value, dict):
        return _intake.direction(labels, n, value) if value else None
    arr = np.asarray(value, dtype=float).ravel()
    if arr.shape != (n,):
        raise ValueError(f"{name}: expected one amplitude per DOF ({n}) or a dict {{dof: amplitude}}, got shape "
                         f"{np.shape(value)}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name}: all entries must be finite")
    return arr


def from_matrices(M, K, C=None, *, damping_ratios=None, rayleigh=None, force=None, force_sin=None, elements=(),
                  dof_labels=None, autonomous: bool | None = None, symmetry_rtol: float = 1e-10):
    r"""A :class:`hbjax.Model` :math:`M\ddot x + C\dot x + Kx + \sum_e f_e = f_c\cos\omega t + f_s\sin\omega t`
    from finite-element matrices.

    - ``M``, ``K``, ``C``: (n, n) dense arrays or ``scipy.sparse`` matrices (stored dense); ``M`` symmetric positive
      definite, ``K`` and ``C`` symmetric (to ``symmetry_rtol`` of their largest entry).
    - ``damping_ratios``: modal damping ratios ζ (a scalar for all modes, or one per mode by ascending frequency),
      :math:`C = M\Phi\,\mathrm{diag}(2\zeta_j\omega_j)\,\Phi^T M`; ``rayleigh=(α, β)``: :math:`C = αM + βK`. At
      most one of ``C``, ``damping_ratios``, ``rayleigh``.
    - ``force``, ``force_sin``: (n,) amplitudes [force units], or ``{dof: amplitude}`` with labels or indices.
    - ``dof_labels``: n distinct names (``"node12.uy"``); :meth:`hbjax.Model.dof` turns a label into an index.

    Every mistake raises ValueError naming the argument, before compiling.
    """
    M = _intake.as_dense("M", M)
    n = M.shape[0]
    K = _intake.as_dense("K", K, n)
    given = [k for k, v in (("C", C), ("damping_ratios", damping_ratios), ("rayleigh", rayleigh)) if v is not None]
    if len(given) > 1:
        raise ValueError(f"{given[1]}: give at most one of C, damping_ratios, rayleigh (got {', '.join(given)})")
    Cm = None if C is None else _intake.as_dense("C", C, n)
    _intake.check_structural(M, K, Cm, rtol=symmetry_rtol)
    if damping_ratios is not None:
        Cm = _intake.modal_damping_matrix(M, K, damping_ratios)
    elif rayleigh is not None:
        Cm = _intake.rayleigh_damping_matrix(M, K, rayleigh)
    elif Cm is None:
        Cm = np.zeros((n, n))
    labels = _intake.resolve_labels(dof_labels, n)
    fc = physical_force("force", force, labels, n)
    fs = physical_force("force_sin", force_sin, labels, n)
    from ..model import Model

    return Model(M, Cm, K, fc, tuple(elements), force_sin=fs, autonomous=autonomous, dof_labels=labels)


def from_file(path, *, M: str = "M", K: str = "K", C: str | None = None, dof_labels: str | None = None, **kwargs):
    """:func:`from_matrices` with ``M``, ``K`` (and ``C``, ``dof_labels``) read from ``path`` by the variable
    names given (``.mat``, ``.npz``; :func:`._readers.read_matrices`). For Matrix Market (one matrix a file) read
    each with :func:`hbjax.io.read_matrices` and call :func:`from_matrices`."""
    names = [M, K] + [v for v in (C, dof_labels) if v is not None]
    data = read_matrices(path, names)
    labels = data[dof_labels] if dof_labels is not None else kwargs.pop("labels", None)
    return from_matrices(data[M], data[K], None if C is None else data[C], dof_labels=labels, **kwargs)
