r"""Regularised Coulomb friction: a smooth tanh law of the relative velocity (NLvib's ``tanhDryFriction``).

Element on the relative coordinate :math:`u = w\cdot x` (θ = ωt), pushing back along ``w`` with

.. math::  f(\dot u) = S\,\tanh(\dot u/\varepsilon),

S the slip (friction limit) force, ε (length/time) the velocity at which the law reaches ``tanh(1) ≈ 0.76`` of S:
Coulomb's law :math:`S\,\mathrm{sign}(\dot u)` as ε → 0, with no stick phase (the element has no elastic part; for
stick-slip use :func:`hbjax.elements.jenkins`). It is analytic, so AFT converges exponentially in the number of samples
N, at a rate set by the distance of the nearest complex singularity, :math:`|\dot u| \approx \varepsilon\pi/2` across
a zero of the velocity: the sharper the law (small ε relative to the velocity amplitude), the more samples it needs.
``n_samples`` sets N for this element alone (default: the basis's grid).

At rest the law is a viscous damper :math:`c = S/\varepsilon` (:meth:`TanhFriction.stuck_tangent`).

Reference: M. Krack, J. Gross, *Harmonic Balance for Nonlinear Vibration Problems*, Springer (2019), §3 and NLvib's
examples 05 and 08 (the same law, by AFT).
"""

from __future__ import annotations

import jax.numpy as jnp
import numpy as np

from .. import _validate
from ..fourier import HarmonicBasis
from .base import RelativeElement, direction

__all__ = ["TanhFriction", "tanh_friction", "sampled_coefficients"]


def sampled_coefficients(basis: HarmonicBasis, fn, X, Xdot, n_samples: int):
    """AFT on a grid of its own: ``fn(x, ẋ, θ)`` (N, n) sampled at θ_j = 2πj/N, projected by the real DFT."""
    th = 2 * np.pi * np.arange(n_samples) / n_samples
    syn = basis.synthesis(th)                                            # (N, n_rows)
    weight = np.where(basis.row_harmonic == 0, 1.0, 2.0) / n_samples
    f = fn(jnp.asarray(syn) @ X, jnp.asarray(syn) @ Xdot, jnp.asarray(th))
    return jnp.asarray((syn * weight).T) @ f


class TanhFriction(RelativeElement):
    """``f = S·tanh(u̇/ε)`` along ``w``; build with :func:`tanh_friction`. Fields ``w`` (n,), ``slip_force`` S
    (force), ``eps`` ε (length/time); static ``n_samples`` (AFT samples per period, None: the basis's)."""
    smooth = True

    _data = ("w", "slip_force", "eps")
    _static = ("n_samples",)
    degree = None

    def __init__(self, w, slip_force, eps, n_samples: int | None = None):
        self._set(w=direction(w), slip_force=jnp.asarray(slip_force, dtype=float), eps=jnp.asarray(eps, dtype=float),
                  n_samples=n_samples)

    def scalar_force(self, u, udot, theta):
        return self.slip_force * jnp.tanh(udot / self.eps)

    def half_wave_odd(self) -> bool:
        """Odd in u̇: always."""
        return True

    def stuck_tangent(self, n: int):
        """The viscous damper of the law at rest: ``C_e = S/ε·w wᵀ`` (no stiffness)."""
        return jnp.zeros((n, n)), (self.slip_force / self.eps) * jnp.outer(self.w, self.w)

    def fourier_force(self, basis: HarmonicBasis, X, Xdot, omega):
        if self.n_samples is None:
            return super().fourier_force(basis, X, Xdot, omega)
        return sampled_coefficients(basis, self.time_force, X, Xdot, int(self.n_samples))


def tanh_friction(w, slip_force, eps, *, n_samples: int | None = None) -> TanhFriction:
    r"""Regularised dry friction :math:`f = S\tanh(\dot u/\varepsilon)` on ``u = w·x``, acting along ``w``.

    **Arguments:**
    - ``w``: direction (n,).
    - ``slip_force``: S ≥ 0 (force), the friction limit μN.
    - ``eps``: ε > 0 (length/time), the regularisation velocity.
    - ``n_samples``: AFT samples per period for this element (an integer ≥ 8; None: the basis's ``n_time``).
    """
    _validate.positive("slip_force", slip_force, strict=False)
    _validate.positive("eps", eps)
    if n_samples is not None and (int(n_samples) != n_samples or n_samples < 8):
        raise ValueError(f"n_samples: must be an integer >= 8, got {n_samples!r}")
    return TanhFriction(w, slip_force, eps, n_samples=None if n_samples is None else int(n_samples))
