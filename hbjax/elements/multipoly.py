r"""Multivariate polynomial stiffness (or damping) in local coordinates (NLvib's ``polynomialStiffness``).

Local coordinates :math:`q = W x` (W: r × n, one row per coordinate; for NLvib's element W is the identity), the
monomials :math:`z_i = \prod_j q_j^{p_{ij}}` of an exponent table p (n_terms × r, non-negative integers), and the
force

.. math::  f = W^{\mathsf T} E^{\mathsf T} z(Wx),

E the coefficient table (n_terms × r: term i adds :math:`E_{ij} z_i` to the local force j). With ``velocity=True``
the monomials are of :math:`q = W\dot x` (a polynomial damper). The degree is the largest total exponent
:math:`d = \max_i \sum_j p_{ij}`, so AFT with N > (d+1)·H samples is exact (alias-free; the model's default grid).

At rest the linear terms (total exponent 1) are the element's tangent, :math:`K_e = W^{\mathsf T} E_1^{\mathsf T}
P_1 W` (:meth:`MultiPolynomial.stuck_tangent`; :math:`C_e` for ``velocity=True``).

Reference: M. Krack, J. Gross, *Harmonic Balance for Nonlinear Vibration Problems*, Springer (2019), NLvib's
example 06 (two springs with geometric nonlinearity); alias-free sampling: Krack & Gross (2019) Appendix A.
"""

from __future__ import annotations

import jax.numpy as jnp
import numpy as np

from .. import _validate
from .._pytree import is_concrete
from .base import Element

__all__ = ["MultiPolynomial", "polynomial"]


class MultiPolynomial(Element):
    """``f = Wᵀ Eᵀ z(W x)``, ``z_i = Π_j q_j^{p_ij}``; build with :func:`polynomial`. Fields ``W`` (r, n),
    ``coeffs`` E (n_terms, r); static ``exponents`` (a tuple of tuples), ``velocity``, ``degree``."""
    smooth = True

    _data = ("W", "coeffs")
    _static = ("exponents", "velocity", "degree")

    def __init__(self, W, exponents, coeffs, velocity: bool = False):
        p = np.asarray(exponents, dtype=int)
        self._set(W=jnp.asarray(W, dtype=float), coeffs=jnp.asarray(coeffs, dtype=float),
                  exponents=tuple(map(tuple, p.tolist())), velocity=bool(velocity),
                  degree=max(int(p.sum(1).max()), 1))

    def local_force(self, q):
        """Local force (…, r) of local coordinates q (…, r)."""
        p = np.asarray(self.exponents)
        z = jnp.ones(q.shape[:-1] + (p.shape[0],))
        for j in range(p.shape[1]):                        # integer powers (exact; 0⁰ = 1)
            z = z * jnp.stack([q[..., j] ** int(e) for e in p[:, j]], -1)
        return z @ self.coeffs

    def time_force(self, x, xdot, theta):
        q = (xdot if self.velocity else x) @ self.W.T
        return self.local_force(q) @ self.W

    def half_wave_odd(self) -> bool:
        """Only odd total exponents."""
        return bool(np.all(np.asarray(self.exponents).sum(1) % 2 == 1))

    def stuck_tangent(self, n: int):
        """The linear terms at rest: ``Wᵀ (∂g/∂q)(0) W`` as stiffness (as damping with ``velocity=True``)."""
        p = np.asarray(self.exponents)
        lin = p.sum(1) == 1
        G = jnp.asarray(p[lin].T, dtype=float) @ self.coeffs[lin] if np.any(lin) else jnp.zeros((p.shape[1],) * 2)
        T = self.W.T @ G.T @ self.W                         # G[j, k] = ∂g_k/∂q_j
        zero = jnp.zeros((n, n))
        return (zero, T) if self.velocity else (T, zero)


def polynomial(W, exponents, coeffs, *, velocity: bool = False) -> MultiPolynomial:
    r"""Multivariate polynomial force :math:`f = W^{\mathsf T}E^{\mathsf T}z(Wx)`, :math:`z_i = \prod_j q_j^{p_{ij}}`.

    **Arguments:**
    - ``W``: local coordinates q = W x, shape (r, n) (a vector (n,) is one coordinate).
    - ``exponents``: p, non-negative integers, shape (n_terms, r).
    - ``coeffs``: E (force units per monomial unit), shape (n_terms, r).
    - ``velocity``: monomials of q = W ẋ instead (a polynomial damper).

    NLvib's example 06: ``polynomial(np.eye(2), p, E)`` with its exponent and coefficient tables.
    """
    Wa = np.atleast_2d(np.asarray(W, dtype=float)) if is_concrete(W) else jnp.atleast_2d(W)
    if is_concrete(W):
        if Wa.ndim != 2 or Wa.size == 0 or not np.all(np.isfinite(Wa)) or not np.all(np.any(Wa != 0, axis=1)):
            raise ValueError(f"W: must be a finite (r, n) matrix with no zero row, got shape {np.shape(W)}")
    p = np.asarray(exponents)
    if p.ndim == 1:
        p = p[:, None]
    if p.ndim != 2 or p.shape[1] != Wa.shape[0] or not np.issubdtype(p.dtype, np.number) \
            or np.any(p < 0) or np.any(p != np.round(p)):
        raise ValueError(f"exponents: must be non-negative integers of shape (n_terms, r = {Wa.shape[0]}), "
                         f"got {np.asarray(exponents).tolist()!r}")
    _validate.finite("coeffs", coeffs)
    c = jnp.asarray(coeffs, dtype=float)
    if c.ndim == 1 and Wa.shape[0] == 1:
        c = c[:, None]
    if c.shape != p.shape:
        raise ValueError(f"coeffs: must have the shape of exponents {p.shape} (n_terms, r), got {c.shape}")
    return MultiPolynomial(Wa, p.astype(int), c, velocity=velocity)
