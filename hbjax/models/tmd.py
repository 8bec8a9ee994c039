r"""The tuned-mass damper on an undamped primary system, and its closed-form optima.

A primary mass (m = k = 1, force :math:`\cos\omega t` on it) carries an absorber of mass ratio μ,
tuning ratio :math:`f = \omega_a/\omega_p` and damping ratio :math:`\zeta = c_a/(2 m_a \omega_a)`:

.. math::  \begin{bmatrix}1 & 0\\ 0 & \mu\end{bmatrix}\ddot x
           + c_a S\dot x + \left(\begin{bmatrix}1 & 0\\ 0 & 0\end{bmatrix} + k_a S\right)x
           = \begin{bmatrix}\cos\omega t\\ 0\end{bmatrix},\qquad
           S = \begin{bmatrix}1 & -1\\ -1 & 1\end{bmatrix},\quad k_a = \mu f^2,\quad c_a = 2\mu\zeta f .

The model is linear, so its receptance :math:`H_{11}(\omega) = x_1/F` is a rational function of ω
and its peaks are known exactly (:func:`receptance_peaks`); the min–max (H∞) design has a closed form
(:func:`nishihara_asami`). Both are the independent references of :func:`hbjax.studies.optimise`.
"""

from __future__ import annotations

import jax.numpy as jnp
import numpy as np

from .. import _validate
from ..model import Model, model_constructor

__all__ = ["tuned_mass_damper", "den_hartog", "nishihara_asami", "receptance_peaks"]


@model_constructor()
def tuned_mass_damper(mu=0.05, f=1.0, zeta=0.1) -> Model:
    r"""Undamped primary (m = k = 1, force cos ωt on it) with an absorber of mass ratio ``mu`` > 0,
    tuning ``f`` = ω_a/ω_p > 0 and damping ratio ``zeta`` = c_a/(2 m_a ω_a) ≥ 0 (all dimensionless):
    ``M = diag(1, μ)``, ``k_a = μ f²``, ``c_a = 2 μ ζ f``."""
    _validate.positive("mu", mu)
    _validate.positive("f", f)
    _validate.positive("zeta", zeta, strict=False)
    ka, ca = mu * f * f, 2.0 * mu * zeta * f
    M = jnp.diag(jnp.stack([jnp.asarray(1.0), jnp.asarray(mu, dtype=float)]))
    S = jnp.array([[1.0, -1.0], [-1.0, 1.0]])
    K = jnp.array([[1.0, 0.0], [0.0, 0.0]]) + ka * S
    return Model(M, ca * S, K, force=[1.0, 0.0], autonomous=False)


def den_hartog(mu: float) -> tuple[float, float]:
    r"""Den Hartog's fixed-point design ``(f, ζ)``: :math:`f = 1/(1 + μ)`,
    :math:`ζ = \sqrt{3μ / (8 (1 + μ)^3)}` (Den Hartog, *Mechanical Vibrations*, 1956, §3.3)."""
    return 1.0 / (1.0 + mu), float(np.sqrt(3 * mu / (8 * (1 + mu) ** 3)))


def nishihara_asami(mu: float) -> tuple[float, float, float]:
    r"""Exact H∞ (equal-peak min–max) optimum of the absorber on an undamped primary, in closed form
    (O. Nishihara & T. Asami, *Closed-form solutions to the exact optimizations of dynamic vibration
    absorbers*, J. Vib. Acoust. 124 (2002) 576–582):

    .. math:: f = \frac{2}{1+μ}\sqrt{\frac{2\,(16 + 23μ + 9μ^2 + 2(2+μ)\sqrt{4+3μ})}{3\,(64 + 80μ + 27μ^2)}},
              \qquad ζ = \frac14\sqrt{\frac{8 + 9μ - 4\sqrt{4+3μ}}{1+μ}} .

    Returns ``(f, ζ, H)`` with H the peak receptance max_ω |x_1/F| there, from the exact stationary points
    of the rational function |H_11(ω)|² (:func:`receptance_peaks`; no sampling).
    """
    s = np.sqrt(4 + 3 * mu)
    f = 2 / (1 + mu) * np.sqrt(2 * (16 + 23 * mu + 9 * mu**2 + 2 * (2 + mu) * s) / (3 * (64 + 80 * mu + 27 * mu**2)))
    z = 0.25 * np.sqrt((8 + 9 * mu - 4 * s) / (1 + mu))
    return float(f), float(z), float(max(receptance_peaks(mu, f, z)))


def receptance_peaks(mu: float, f: float, zeta: float) -> list[float]:
    r"""Local maxima of :math:`|H_{11}(\omega)|` of :func:`tuned_mass_damper`, largest first, exactly.

    With :math:`w = \omega^2`: :math:`x_1/F = (k_a - μw + iωc_a)/\det`, so :math:`|H|^2 = N(w)/D(w)` with
    :math:`N = (k_a - μw)^2 + w c_a^2` and :math:`D = \mathrm{Re}(\det)^2 + w\,c_a^2 (1 - w - μw)^2`,
    :math:`\mathrm{Re}(\det) = (1 + k_a - w)(k_a - μw) - k_a^2`. The stationary points are the positive
    real roots of the polynomial :math:`N'D - ND'`; a root is kept when both neighbours are lower.
    """
    P = np.polynomial.Polynomial
    ka, ca = mu * f * f, 2 * mu * zeta * f
    w = P([0, 1])
    N = (ka - mu * w) ** 2 + ca * ca * w
    re_det = (1 + ka - w) * (ka - mu * w) - ka * ka
    D = re_det**2 + w * (ca * (1 - w - mu * w)) ** 2
    roots = (N.deriv() * D - N * D.deriv()).roots()
    roots = np.real(roots[(np.abs(roots.imag) < 1e-9) & (roots.real > 0)])

    def h(x):
        return np.sqrt(N(x) / D(x))

    keep = [h(r) for r in roots if h(r * (1 + 1e-6)) < h(r) and h(r * (1 - 1e-6)) < h(r)]
    return sorted(keep, reverse=True)
