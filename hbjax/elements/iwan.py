r"""The four-parameter Iwan element (Segalman 2005) as parallel Jenkins sliders on the exact multi-contact element.

An Iwan element is a continuum of Jenkins elements in parallel on one relative coordinate :math:`u = w\cdot x`: the
sliders of strength φ (the spring stretch, length, at which they slip) have density ρ(φ), and the force is
:math:`F = \int_0^\infty \rho(\varphi)\,[u - y(\varphi)]\,d\varphi`. Segalman's four-parameter density is a truncated
power law plus a Dirac at the truncation,

.. math::  \rho(\varphi) = R\,\varphi^{\chi}\,[H(\varphi) - H(\varphi - \varphi_{max})] + S\,\delta(\varphi - \varphi_{max}),

fixed by the joint stiffness :math:`K_T = \int\rho`, the macro-slip force :math:`F_S = \int\varphi\rho`, the exponent
χ ∈ (−1, 0] and the ratio β = S/(R φ_max^{χ+1}/(χ+1)):

.. math::  \varphi_{max} = \frac{F_S}{K_T}\,\frac{1+\beta}{\beta + \frac{\chi+1}{\chi+2}},\qquad
           R = \frac{K_T(\chi+1)}{(1+\beta)\,\varphi_{max}^{\chi+1}},\qquad S = \frac{K_T\,\beta}{1+\beta}.

Under :math:`u = a\cos\theta` with :math:`a < \varphi_{max}` (micro-slip) the energy dissipated per cycle is
:math:`D = 4R\,a^{\chi+3}/((\chi+2)(\chi+3))` (Segalman's power law, slope 3 + χ in log-log); above
:math:`\varphi_{max}` all sliders slip and :math:`dD/da = 4F_S`.

**Discretisation.** ``n_sliders`` intervals of φ, geometric between :math:`r\varphi_{max}` and :math:`\varphi_{max}`
(``min_ratio`` r; the first interval is :math:`[0, r\varphi_{max}]`), so every decade of amplitude in micro-slip holds
the same number of sliders. Each interval becomes one Jenkins slider whose stiffness and slip force are the interval's
moments, :math:`k_i = \int R\varphi^\chi`, :math:`f_i = \int R\varphi^{\chi+1}` (so its strength is
:math:`\varphi_i = f_i/k_i`), plus the Dirac as one slider (k = S, f = S φ_max) when β > 0: the total stiffness
:math:`K_T` and the macro-slip force :math:`F_S` are exact for every n. The result is
:func:`hbjax.elements.jenkins` with one contact per slider on the same direction: exact Fourier coefficients from
the transition angles, all sliders vectorised.

Reference: D. J. Segalman, *A four-parameter Iwan model for lap-type joints*, J. Appl. Mech. 72 (2005) 752–760;
W. D. Iwan, *A distributed-element model for hysteresis and its steady-state dynamic response*, J. Appl. Mech. 33
(1966) 893–900.
"""

from __future__ import annotations

import numpy as np

from .. import _validate
from .base import direction
from .jenkins import jenkins

__all__ = ["iwan", "iwan_sliders", "iwan_dissipation"]


def _density(kt, slip_force, chi, beta):
    """(φ_max, R, S) of the four-parameter density."""
    phi_max = slip_force / kt * (1 + beta) / (beta + (chi + 1) / (chi + 2))
    R = kt * (chi + 1) / ((1 + beta) * phi_max ** (chi + 1))
    return phi_max, R, kt * beta / (1 + beta)


def iwan_sliders(kt, slip_force, chi, beta, n_sliders: int = 40, min_ratio: float = 1e-4):
    """The discrete sliders' stiffnesses and slip forces ``(k (m,), f (m,))`` (module notes; NumPy)."""
    phi_max, R, S = _density(kt, slip_force, chi, beta)
    edges = np.concatenate([[0.0], phi_max * np.geomspace(min_ratio, 1.0, n_sliders)])
    k = R / (chi + 1) * np.diff(edges ** (chi + 1))
    f = R / (chi + 2) * np.diff(edges ** (chi + 2))
    if beta > 0:
        k, f = np.append(k, S), np.append(f, S * phi_max)
    return k, f


def iwan_dissipation(a, kt, slip_force, chi, beta):
    r"""Energy dissipated per cycle by the continuous four-parameter Iwan element under :math:`u = a\cos\theta`
    (force·length): :math:`\int_0^{\min(a,\varphi_{max})} 4R\varphi^{\chi+1}(a-\varphi)\,d\varphi`, plus
    :math:`4S\varphi_{max}(a - \varphi_{max})` above φ_max."""
    phi_max, R, S = _density(kt, slip_force, chi, beta)
    a = np.asarray(a, dtype=float)
    b = np.minimum(a, phi_max)
    d = 4 * R * (a * b ** (chi + 2) / (chi + 2) - b ** (chi + 3) / (chi + 3))
    return d + np.where(a > phi_max, 4 * S * phi_max * (a - phi_max), 0.0)


def iwan(w, kt, slip_force, chi, beta, *, n_sliders: int = 40, min_ratio: float = 1e-4, **jenkins_options):
    r"""The four-parameter Iwan element on ``u = w·x``: ``n_sliders`` (+1 for β > 0) Jenkins sliders in parallel.

    **Arguments:**
    - ``w``: direction (n,).
    - ``kt``: joint (stuck) stiffness :math:`K_T > 0` (force/length).
    - ``slip_force``: macro-slip force :math:`F_S > 0` (force).
    - ``chi``: power-law exponent χ ∈ (−1, 0] (dissipation ∝ a^(3+χ) in micro-slip).
    - ``beta``: β ≥ 0, the weight of the Dirac at φ_max against the power law.
    - ``n_sliders``: sliders of the power law (≥ 2); ``min_ratio``: the weakest slider's strength over φ_max, in
      (0, 1) (micro-slip below ``min_ratio·φ_max`` is lumped into one slider).
    - ``jenkins_options``: passed to :func:`hbjax.elements.jenkins` (``method``, ``n_grid``, …).

    **Returns:** a :class:`hbjax.elements.Jenkins` with one contact per slider.
    """
    wv = direction(w)
    _validate.positive("kt", kt)
    _validate.positive("slip_force", slip_force)
    _validate.in_range("chi", chi, -1.0, 0.0, lo_open=True)
    _validate.positive("beta", beta, strict=False)
    _validate.in_range("min_ratio", min_ratio, 0.0, 1.0, lo_open=True, hi_open=True)
    if int(n_sliders) != n_sliders or n_sliders < 2:
        raise ValueError(f"n_sliders: must be an integer >= 2, got {n_sliders!r}")
    k, f = iwan_sliders(float(kt), float(slip_force), float(chi), float(beta), int(n_sliders), float(min_ratio))
    W = np.broadcast_to(np.asarray(wv), (k.size, wv.shape[0]))
    return jenkins(W, k, f, **jenkins_options)
