r"""Polynomial elements: :math:`f(u, \dot u) = \sum_k a_k u^k + \sum_k b_k \dot u^k` along ``w``.

Evaluated by alias-free AFT (degree p, H harmonics: N > (p+1)·H samples), hence exact.
"""

from __future__ import annotations

import jax.numpy as jnp
import numpy as np

from .. import _validate
from .._pytree import is_concrete
from .base import RelativeElement, direction


class Polynomial(RelativeElement):
    """``f = Σ_k x_coeffs[k]·u^k + Σ_k v_coeffs[k]·u̇^k`` with ``u = w·x`` (k = 0, 1, 2, ...).

    **Arguments:** ``w`` direction (n,); ``x_coeffs``, ``v_coeffs`` coefficient sequences by power.
    """
    smooth = True

    _data = ("w", "x_coeffs", "v_coeffs")
    _static = ("degree",)

    def __init__(self, w, x_coeffs=(0.0,), v_coeffs=(0.0,)):
        _validate.finite("x_coeffs", x_coeffs)
        _validate.finite("v_coeffs", v_coeffs)
        xc = jnp.atleast_1d(jnp.asarray(x_coeffs, dtype=float))
        vc = jnp.atleast_1d(jnp.asarray(v_coeffs, dtype=float))
        self._set(w=direction(w), x_coeffs=xc, v_coeffs=vc, degree=max(xc.shape[0], vc.shape[0], 2) - 1)

    def scalar_force(self, u, udot, theta):
        return jnp.polyval(self.x_coeffs[::-1], u) + jnp.polyval(self.v_coeffs[::-1], udot)

    def stuck_tangent(self, n: int):
        """``(K_e, C_e)`` about rest: the linear terms, ``x_coeffs[1]·w wᵀ`` and ``v_coeffs[1]·w wᵀ``."""
        ww = jnp.outer(self.w, self.w)
        lin = lambda c: c[1] if c.shape[0] > 1 else jnp.zeros(())  # noqa: E731
        return lin(self.x_coeffs) * ww, lin(self.v_coeffs) * ww

    def half_wave_odd(self) -> bool:
        """Odd powers only (the even-power coefficients, constant included, are zero)."""
        return is_concrete(self.x_coeffs, self.v_coeffs) and not (
            np.any(np.asarray(self.x_coeffs)[0::2]) or np.any(np.asarray(self.v_coeffs)[0::2]))


def cubic_spring(w, k) -> Polynomial:
    """Cubic spring ``f = k·u³``, ``u = w·x`` (k in force/length³)."""
    return Polynomial(w, x_coeffs=jnp.stack([0.0, 0.0, 0.0, jnp.asarray(k, dtype=float)]))


def velocity_polynomial(w, coeffs) -> Polynomial:
    """Velocity polynomial ``f = Σ_k coeffs[k]·u̇^k``, e.g. ``(0, c1, 0, -c3, 0, c5)`` for
    ``c1 u̇ - c3 u̇³ + c5 u̇⁵`` (a van der Pol-like self-exciting damper when c1 < 0)."""
    return Polynomial(w, v_coeffs=jnp.asarray(coeffs, dtype=float))
