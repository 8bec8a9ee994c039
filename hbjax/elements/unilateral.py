r"""The unilateral spring (a contact with a gap) with exact Fourier coefficients from its contact angles.

Element on the relative displacement :math:`u(\theta) = w\cdot x(\theta)` (θ = ωt): a spring k that acts only
while the gap g is closed,

.. math::  f(\theta) = k\,\max\big(u(\theta) - g,\ 0\big)\quad\text{along } w,

(g < 0 is an interference: the spring is pre-loaded at rest). The contact angles are the zeros of the trig
polynomial :math:`v = u - g` (degree H): up-crossings close the gap, down-crossings open it. On each closed
interval the force is the trig polynomial :math:`k v`, so its Fourier coefficients are sums of product-to-sum
antiderivatives at the angles (:mod:`._intervals`): exact, whatever H, and independent of any time grid. The force
is continuous at the angles, so the angles drop out of the first derivative (the Jacobian is exact with the
angles held fixed); second derivatives move them by the implicit function theorem.

``method="aft"`` samples the same law on the basis's time grid (the fallback and cross-check); it converges
like the trapezoidal rule on a kinked function, O(N⁻²).

One element may hold several contacts: ``w`` of shape (m, n) with ``k``, ``gap`` scalars or (m,); the force is
:math:`\sum_i k_i\max(w_i\cdot x - g_i, 0)\,w_i`, evaluated in parallel.

Reference: M. Krack, J. Gross, *Harmonic Balance for Nonlinear Vibration Problems*, Springer (2019), §2 (the
unilateral spring of NLvib's example 03, evaluated there by AFT); E. P. Petrov, D. J. Ewins, J. Turbomach. 125
(2003) 364–371 (exact multi-harmonic coefficients from transition angles, here the contact angles of a gap).
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np

from .. import _validate
from .._pytree import is_concrete
from ..fourier import HarmonicBasis
from ._intervals import positive_length, positive_part, sign_changes
from .jenkins import ProductIntegrals, embed_matrix
from .base import Element, direction_rows, per_contact

__all__ = ["Unilateral", "unilateral"]


class Unilateral(Element):
    """Unilateral spring(s) ``f = Σ_i k_i·max(w_i·x − gap_i, 0)·w_i``; build with :func:`unilateral`.

    Fields: ``w`` (n,) or (m, n), ``k`` (force/length), ``gap`` (length), scalars or (m,). Static: ``method``
    (``"exact"`` or ``"aft"``), ``n_grid`` (bracketing intervals per period for the contact angles; None:
    ``max(64, 16·H)``).
    """

    _data = ("w", "k", "gap")
    _static = ("method", "n_grid")
    degree = None

    def __init__(self, w, k, gap=0.0, method: str = "exact", n_grid: int | None = None):
        w = direction_rows(w, "w")
        m = None if w.ndim == 1 else int(w.shape[0])
        self._set(w=w, k=per_contact(k, m, "k"), gap=per_contact(gap, m, "gap"), method=method, n_grid=n_grid)

    def contact_arrays(self):
        """``(W (m, n), k (m,), gap (m,))``."""
        if jnp.ndim(self.w) == 1:
            return self.w[None], self.k[None], self.gap[None]
        return self.w, self.k, self.gap

    def time_force(self, x, xdot, theta):
        W, k, g = self.contact_arrays()
        return (k * jnp.maximum(x @ W.T - g, 0.0)) @ W

    def half_wave_odd(self) -> bool:
        return False

    def stuck_tangent(self, n: int):
        """Closed at rest (gap < 0, an interference): k·w wᵀ; open (gap > 0): zero; touching (gap = 0): k/2·w wᵀ,
        the describing-function stiffness of a small oscillation about the contact point (the positive part of
        A cos θ has first harmonic A/2)."""
        W, k, g = self.contact_arrays()
        kk = k * jnp.where(g < 0, 1.0, jnp.where(g > 0, 0.0, 0.5))
        return (W.T * kk) @ W, jnp.zeros((n, n))

    def _grid(self, P: int) -> int:
        return int(self.n_grid or max(64, 16 * P))

    def gap_polynomials(self, basis: HarmonicBasis, X):
        """Full-layout coefficients (m, 2P+1) of v_i = w_i·x − g_i, and P = H_max."""
        W, _, g = self.contact_arrays()
        P = basis.h_max
        V = (X @ W.T).T @ jnp.asarray(embed_matrix(basis, P)).T
        return V.at[:, 0].add(-g), P

    def contact_fraction(self, basis: HarmonicBasis, X):
        """Fraction of the period with the gap closed: a scalar, or (m,) for m contacts."""
        V, P = self.gap_polynomials(basis, X)
        sc = sign_changes(jax.lax.stop_gradient(V), P, self._grid(P))
        frac = positive_length(sc) / (2 * np.pi)
        return frac[0] if jnp.ndim(self.w) == 1 else frac

    def fourier_force(self, basis: HarmonicBasis, X, Xdot, omega):
        if self.method == "aft":
            return super().fourier_force(basis, X, Xdot, omega)
        W, k, _ = self.contact_arrays()
        V, P = self.gap_polynomials(basis, X)
        sc = sign_changes(jax.lax.stop_gradient(V), P, self._grid(P))
        C = positive_part(ProductIntegrals(basis, P), V, sc)                        # (m, n_rows)
        return (k[:, None] * C).T @ W


def unilateral(w, k, gap=0.0, *, method: str = "exact", n_grid: int | None = None) -> Unilateral:
    r"""A unilateral spring :math:`f = k\max(u - g, 0)` on ``u = w·x``, acting along ``w``.

    **Arguments:**
    - ``w``: direction (n,), or one row per contact (m, n).
    - ``k``: contact stiffness > 0 (force/length), scalar or (m,).
    - ``gap``: g (length), scalar or (m,); g < 0 is an interference (closed and pre-loaded at rest).
    - ``method``: ``"exact"`` (contact angles, default) or ``"aft"`` (sampled on the basis's time grid).
    - ``n_grid``: bracketing intervals per period for the contact angles (None: ``max(64, 16·H)``).
    """
    if method not in ("exact", "aft"):
        raise ValueError(f"method: must be 'exact' or 'aft', got {method!r}")
    _validate.positive("k", k)
    _validate.finite("gap", gap)
    if n_grid is not None and (int(n_grid) != n_grid or n_grid < 8):
        raise ValueError(f"n_grid: must be an integer >= 8, got {n_grid!r}")
    if is_concrete(w, k, gap):
        wa = np.asarray(w, dtype=float)
        m = 1 if wa.ndim == 1 else wa.shape[0]
        for name, v in (("k", k), ("gap", gap)):
            if np.ndim(v) > 1 or (np.ndim(v) == 1 and (wa.ndim == 1 or np.shape(v)[0] != m)):
                raise ValueError(f"{name}: must be a scalar or one value per row of w ({m},), got shape {np.shape(v)}")
    return Unilateral(w, k, gap, method=method, n_grid=n_grid)
