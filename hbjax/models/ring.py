r"""The cyclic chain of self-excited oscillators of chapter 9 (Papangelo's thesis, eqs 9.1–9.4).

Dimensional model (eq. 9.2, with the cubes and fifth powers the typesetting lost):

.. math::  m\ddot x_n + c_1\dot x_n - c_3\dot x_n^3 + c_5\dot x_n^5 + k x_n
           - k_\Delta (x_{n+1} + x_{n-1} - 2x_n) = 0, \qquad n = 1..N \ (\text{cyclic}).

With :math:`\omega_0 = \sqrt{k/m}`, :math:`\tau = \omega_0 t`, :math:`\tilde x = x/x_0`,
:math:`\xi_i = c_i/(2\sqrt{km})` and :math:`\eta_\Delta = k_\Delta/k`, dividing by
:math:`k x_0 = m\omega_0^2 x_0` gives (eq. 9.3)

.. math::  \tilde x_n'' + q_2\tilde x_n' - q_3\tilde x_n'^3 + q_4\tilde x_n'^5 + \tilde x_n
           - \eta_\Delta(\tilde x_{n+1} + \tilde x_{n-1} - 2\tilde x_n) = 0,

.. math::  q_2 = 2\xi_1,\quad q_3 = 2\xi_3\omega_0^2x_0^2,\quad q_4 = 2\xi_5\omega_0^4x_0^4

(derivation: the k-th power of the velocity carries :math:`(\omega_0 x_0)^k` and the division by
:math:`k x_0` turns :math:`c_k\omega_0^k x_0^{k-1}/k` into :math:`2\xi_k\,\omega_0^{k-1}x_0^{k-1}`
because :math:`\omega_0\sqrt{km}/k = 1`; this confirms eq. 9.4). ``xi3`` and ``xi5`` carry the
units s²/m² and s⁴/m⁴ (they multiply ω0^2 x0^2 and ω0^4 x0^4); the model itself is dimensionless:
time τ (linear natural frequency 1), displacement in units of x0.

**One-harmonic HB (eq. 9.8).** With :math:`\tilde x_n = a_n\cos\rho\tau + b_n\sin\rho\tau`,
:math:`r_n^2 = a_n^2 + b_n^2` and the first-harmonic parts
:math:`\overline{\cos^3} = \tfrac34\cos`, :math:`\overline{\cos^5} = \tfrac58\cos`, the damping
force's first harmonic is :math:`g_n\,\tilde x_n'` with
:math:`g_n = q_2 - \tfrac34 q_3\rho^2 r_n^2 + \tfrac58 q_4\rho^4 r_n^4`, so

.. math::  (1 + 2\eta_\Delta - \rho^2)a_n - \eta_\Delta(a_{n-1} + a_{n+1}) + \rho g_n b_n = 0,

.. math::  (1 + 2\eta_\Delta - \rho^2)b_n - \eta_\Delta(b_{n-1} + b_{n+1}) - \rho g_n a_n = 0,

which is eq. 9.8 (its second line is this one times −1). :func:`one_harmonic_residual` codes it;
the generic AFT residual must equal it to round-off (``tests/test_ring.py``).

**Single oscillator** (η = 0): ρ = 1 and :math:`q_2 = \tfrac34 q_3 R - \tfrac58 q_4 R^2`,
:math:`R = r^2`, so the Hopf point is ξ1 = 0 (subcritical, since q3 > 0) and the fold is at
:math:`R^* = 3q_3/(5q_4)`, :math:`\xi_1^* = 9q_3^2/(80 q_4) = 9\xi_3^2/(40\xi_5)` (= 0.2025 for the
thesis's ξ3 = 0.3, ξ5 = 0.1: the "ξ1 ≈ 0.2" of Fig. 9.3), see :func:`single_oscillator_fold`.

**Linear ring** (damping dropped): :math:`K = (1 + 2\eta_\Delta)I - \eta_\Delta(S + S^T)` is
circulant, with eigenvalues :math:`\lambda_p = 1 + 2\eta_\Delta(1 - \cos(2\pi p/N))` and
eigenvectors :math:`\cos(jθ_p), \sin(jθ_p)`, θ_p = 2πp/N (eqs 9.11–9.13); the natural frequencies
are :math:`\omega_p = \sqrt{\lambda_p} = \sqrt{1 + 4\eta_\Delta\sin^2(\pi p/N)}`. Eq. 9.10 prints
λ_p and calls it ω_p; the thesis's table (1, 1.001, 1.005, 1.010, 1.015, 1.019, 1.020) is the
square root (1.00134, 1.00499, 1.00995, 1.01489, 1.01849, 1.01980; its 1.019 rounds 1.01849 up),
eq. 9.10 as printed would give 1.00268, …, 1.04. See :func:`linear_frequencies`.

References: A. Papangelo, PhD thesis (Politecnico di Bari / TU Hamburg), ch. 9;
A. Papangelo, A. Grolet, L. Salles, N. Hoffmann, M. Ciavarella, *Snaking bifurcations in a
self-excited oscillator chain with cyclic symmetry*, Commun. Nonlinear Sci. Numer. Simul. 44
(2017) 108–119; E. Knobloch, *Spatial localization in dissipative systems*, Annu. Rev. Condens.
Matter Phys. 6 (2015) 325–359.
"""

from __future__ import annotations

import jax.numpy as jnp
import numpy as np

from .. import _validate
from ..elements.base import Element
from ..model import Model, model_constructor

__all__ = ["ring", "RingDamper", "coefficients", "one_harmonic_residual", "single_oscillator_fold",
           "single_oscillator_amplitude", "linear_frequencies", "linear_modes", "stiffness_matrix"]


class RingDamper(Element):
    r"""The same velocity polynomial on every DOF: :math:`f_i = q_2\dot x_i - q_3\dot x_i^3 + q_4\dot x_i^5`.

    One element for the whole ring (rather than N :func:`hbjax.elements.velocity_polynomial`
    elements), so AFT synthesises the velocities once. ``q`` = (q2, q3, q4) dimensionless.
    """

    _data = ("q",)
    _static = ("degree",)

    def __init__(self, q2, q3, q4):
        self._set(q=jnp.stack([jnp.asarray(q2, dtype=float), jnp.asarray(q3, dtype=float),
                               jnp.asarray(q4, dtype=float)]), degree=5)

    def time_force(self, x, xdot, theta):
        v2 = xdot * xdot
        return xdot * (self.q[0] + v2 * (-self.q[1] + self.q[2] * v2))

    def half_wave_odd(self) -> bool:
        return True  # odd powers of ẋ, no explicit θ


def coefficients(xi1=0.1, xi3=0.3, xi5=0.1, omega0=2 * np.pi, x0=1.0):
    """(q2, q3, q4) of eq. 9.4: 2ξ1, 2ξ3ω0²x0², 2ξ5ω0⁴x0⁴."""
    s = (omega0 * x0) ** 2
    return 2.0 * xi1, 2.0 * xi3 * s, 2.0 * xi5 * s * s


def stiffness_matrix(n: int, coupling):
    """Dimensionless circulant stiffness ``(1 + 2η)I − η(S + Sᵀ)`` (for n = 1 the coupling drops out;
    for n = 2 both neighbours are the same mass, so the spring acts twice: ``K = [[1+2η, −2η], [−2η, 1+2η]]``)."""
    eye = jnp.eye(n)
    if n == 1:
        return eye
    S = jnp.roll(eye, 1, axis=1)
    return (1.0 + 2.0 * coupling) * eye - coupling * (S + S.T)


@model_constructor(static=("n",))
def ring(n=12, xi1=0.1, xi3=0.3, xi5=0.1, coupling=0.01, omega0=2 * np.pi, x0=1.0) -> Model:
    r"""Cyclic chain of ``n`` self-excited oscillators (eq. 9.3), autonomous, dimensionless (τ = ω0 t, x/x0).

    **Arguments:**
    - ``n``: number of masses (static, ≥ 1; n = 1 or ``coupling = 0`` is the single oscillator).
    - ``xi1``: linear damping ratio ξ1 (the bifurcation parameter; negative = self-exciting).
    - ``xi3``, ``xi5``: cubic and quintic velocity coefficients ξ3 [s²/m²], ξ5 [s⁴/m⁴] (≥ 0).
    - ``coupling``: η_Δ = k_Δ/k ≥ 0, nearest-neighbour coupling stiffness.
    - ``omega0``: ω0 = √(k/m) [rad/s] (> 0); ``x0``: reference displacement [m] (> 0).

    **Returns:** an autonomous :class:`hbjax.Model` with ``M = I``, ``C = 0``,
    ``K = (1 + 2η)I − η(S + Sᵀ)`` and one :class:`RingDamper` carrying q2, q3, q4 (eq. 9.4).
    """
    if not isinstance(n, (int, np.integer)) or n < 1:
        raise ValueError(f"n: number of masses must be an integer >= 1, got {n!r}")
    _validate.finite("xi1", xi1)
    _validate.positive("xi3", xi3, strict=False)
    _validate.positive("xi5", xi5, strict=False)
    _validate.positive("coupling", coupling, strict=False)
    _validate.positive("omega0", omega0)
    _validate.positive("x0", x0)
    n = int(n)
    q2, q3, q4 = coefficients(xi1, xi3, xi5, omega0, x0)
    return Model(M=jnp.eye(n), C=jnp.zeros((n, n)), K=stiffness_matrix(n, coupling),
                 elements=[RingDamper(q2, q3, q4)], autonomous=True)


# -- closed forms --------------------------------------------------------------------------------
def one_harmonic_residual(a, b, rho, xi1=0.1, xi3=0.3, xi5=0.1, coupling=0.01, omega0=2 * np.pi, x0=1.0):
    """Eq. 9.8 (derived in the module docstring): the (cos, sin) residuals per mass, arrays (n,) each.

    ``a``, ``b``: first-harmonic cosine/sine coefficients (n,); ``rho``: frequency in τ-units.
    Sign convention of :func:`hbjax.hb_residual` (the thesis's second line is multiplied by −1).
    """
    a, b = jnp.asarray(a, dtype=float), jnp.asarray(b, dtype=float)
    q2, q3, q4 = coefficients(xi1, xi3, xi5, omega0, x0)
    n = a.shape[0]
    r2 = a * a + b * b
    g = q2 - 0.75 * q3 * rho**2 * r2 + 0.625 * q4 * rho**4 * r2 * r2
    if n == 1:
        na, nb = jnp.zeros(1), jnp.zeros(1)
        eta = 0.0
    else:
        na, nb = jnp.roll(a, 1) + jnp.roll(a, -1), jnp.roll(b, 1) + jnp.roll(b, -1)
        eta = coupling
    Rc = (1 + 2 * eta - rho**2) * a - eta * na + rho * g * b
    Rs = (1 + 2 * eta - rho**2) * b - eta * nb - rho * g * a
    return Rc, Rs


def single_oscillator_amplitude(xi1, xi3=0.3, xi5=0.1, omega0=2 * np.pi, x0=1.0):
    """One-harmonic limit-cycle amplitudes (r_lower, r_upper) of the single oscillator at ξ1 (NaN where absent).

    Roots R = r² of ``⅝q4 R² − ¾q3 R + q2 = 0`` (frequency ρ = 1). For ξ1 < 0 only the upper one exists.
    """
    q2, q3, q4 = coefficients(xi1, xi3, xi5, omega0, x0)
    A, B, Cc = 0.625 * q4, -0.75 * q3, q2
    disc = B * B - 4 * A * Cc
    root = np.sqrt(np.where(disc >= 0, disc, np.nan))
    Rl, Ru = (-B - root) / (2 * A), (-B + root) / (2 * A)
    Rl = np.where(Rl > 0, Rl, np.nan)
    return np.sqrt(Rl), np.sqrt(Ru)


def single_oscillator_fold(xi3=0.3, xi5=0.1, omega0=2 * np.pi, x0=1.0):
    """Fold (saddle-node of limit cycles) of the one-harmonic single oscillator: (ξ1*, r*).

    ξ1* = 9 q3²/(80 q4) = 9ξ3²/(40ξ5) and r*² = 3 q3/(5 q4).
    """
    _, q3, q4 = coefficients(0.0, xi3, xi5, omega0, x0)
    return 9.0 * q3 * q3 / (80.0 * q4), float(np.sqrt(3.0 * q3 / (5.0 * q4)))


def linear_frequencies(n: int = 12, coupling=0.01):
    """Closed-form natural frequencies ω_p = √(1 + 2η(1 − cos 2πp/n)), p = 0..⌊n/2⌋ (τ-units)."""
    p = np.arange(n // 2 + 1)
    return np.sqrt(1.0 + 2.0 * coupling * (1.0 - np.cos(2 * np.pi * p / n)))


def linear_modes(n: int = 12):
    """Eqs 9.11–9.13: the cyclic normal modes, columns ``[φ_0, φ_1^c, φ_1^s, ..]`` (n, n) with their
    wavenumbers p (n,). For even n the p = n/2 mode has only a cosine (its sine part vanishes)."""
    j = np.arange(1, n + 1)
    cols, ps = [np.ones(n)], [0]
    for p in range(1, n // 2 + 1):
        th = 2 * np.pi * p / n
        cols.append(np.cos(j * th))
        ps.append(p)
        if 2 * p != n:
            cols.append(np.sin(j * th))
            ps.append(p)
    return np.stack(cols, axis=1), np.array(ps)
