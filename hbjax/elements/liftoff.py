"""The lift-off fraction of a contact along a branch: the share of the period with the contact open (N = 0)."""

from __future__ import annotations

from functools import partial

import jax
import jax.numpy as jnp
import numpy as np

from .._jit import jit
from ..fourier import HarmonicBasis

__all__ = ["liftoff_fraction"]


def liftoff_fraction(element, basis: HarmonicBasis, X) -> np.ndarray:
    r"""Share of the period with the normal load zero, :math:`1 - |\{\theta: n_0 + k_n u_n(\theta) > 0\}|/2\pi`,
    at each row of ``X`` (coefficient vectors ``(n_coef,)`` or ``(k, n_coef)``, e.g. ``branch.X``) for a contact
    ``element`` with a ``liftoff_fraction(basis, X)`` method (:class:`hbjax.elements.Contact2D`: exact, from the
    lift-off and re-contact angles). Returns ``(k,)``, or ``(k, m)`` for an element of m contacts (no leading axis
    for one vector). As a measure of :func:`hbjax.plot.frf`: ``functools.partial(liftoff_fraction, element)``."""
    if not callable(getattr(element, "liftoff_fraction", None)):
        raise ValueError(f"element: expected a contact element with lift-off (hb.elements.contact), "
                         f"got {type(element).__name__}")
    X = np.asarray(X, dtype=float)
    if X.shape[-1] != basis.n_coef or X.ndim > 2:
        raise ValueError(f"X: expected (n_coef,) or (k, n_coef) with n_coef = {basis.n_coef}, got shape {X.shape}")
    rows = np.atleast_2d(X)
    k = rows.shape[0]
    size = max(8, 1 << (k - 1).bit_length())           # padded to a power of two: few compiled shapes per basis
    rows = np.concatenate([rows, np.repeat(rows[-1:], size - k, axis=0)])
    out = np.clip(np.asarray(_fractions(element, basis, jnp.asarray(rows)))[:k], 0.0, 1.0)     # 1 − 2π/2π may round to −2e-17
    return out[0] if X.ndim == 1 else out


@partial(jit, static_argnums=1)
def _fractions(element, basis: HarmonicBasis, X):
    """One compiled program per element structure and basis (the element's numbers are traced)."""
    return jax.vmap(lambda x: element.liftoff_fraction(basis, basis.as_matrix(x)))(X)
