r"""Harmonic-balance residuals, forced and autonomous.

For coefficient matrices (rows: Fourier functions, columns: DOFs, see :mod:`hbjax.fourier`) with
:math:`\dot X = \omega D X`, :math:`\ddot X = \omega^2 D^2 X`:

.. math::  R(X, \omega) = \ddot X M^T + \dot X C^T + X K^T + F_{nl}(X, \dot X) - F_{ext}

which is, harmonic by harmonic, ``[[K-(hω)²M, hωC], [-hωC, K-(hω)²M]] @ [c_h, s_h] + ...``.

**Forced** problems have unknowns ``X`` at a given ω. **Autonomous** problems have unknowns
``(X, ω)`` and one more equation, the integral phase condition
:math:`\langle D X_{ref}, X - X_{ref}\rangle = 0` (i.e. :math:`\int \dot x_{ref}\cdot(x - x_{ref})\,dt = 0`
over all DOFs), which fixes the time shift without pinning any DOF, so it stays regular for
localised states where some masses are at rest (cf. Doedel's AUTO; Krack & Gross 2019, §4.4).

The problem types of :mod:`hbjax._problem` bundle a model, a basis and the continuation parameter
``λ`` around these functions.
"""

from __future__ import annotations

import jax.numpy as jnp
import numpy as np

from .fourier import HarmonicBasis, alias_free_samples, as_harmonic_set
from .model import Model


def nonlinear_force(model: Model, basis: HarmonicBasis, X, Xdot, omega):
    """Sum of the elements' Fourier force matrices ``(n_rows, n)``."""
    F = jnp.zeros_like(X)
    for e in model.elements:
        F = F + e.fourier_force(basis, X, Xdot, omega)
    return F


def external_force(model: Model, basis: HarmonicBasis):
    if 1 not in basis.harmonics:
        return jnp.zeros((basis.n_rows, basis.n_dof))
    return basis.forcing(1, model.force, model.force_sin)


def hb_residual(model: Model, basis: HarmonicBasis, X, omega):
    """Residual vector ``(n_coef,)`` of the HB equations for coefficient vector X at frequency ω."""
    D = jnp.asarray(basis.D)
    Xm = basis.as_matrix(X)
    Xd = omega * (D @ Xm)
    Xdd = omega * (D @ Xd)
    R = Xdd @ model.M.T + Xd @ model.C.T + Xm @ model.K.T
    R = R + nonlinear_force(model, basis, Xm, Xd, omega) - external_force(model, basis)
    return basis.as_vector(R)


def phase_condition(basis: HarmonicBasis, X, X_ref):
    """Integral phase condition <D X_ref, X - X_ref> over all DOFs (zero at X = X_ref)."""
    D = jnp.asarray(basis.D)
    dref = basis.as_vector(D @ basis.as_matrix(X_ref))
    return jnp.dot(dref, X - X_ref)


def default_n_time(model: Model, harmonics) -> int:
    """Alias-free sample count for polynomial models; 8·(2 H_max + 1) rounded up to a power of 2 otherwise."""
    hs = as_harmonic_set(harmonics)
    degree = model.degree
    if degree is None:
        return int(2 ** np.ceil(np.log2(8 * (2 * max(hs) + 1))))
    return alias_free_samples(hs, max(degree, 1))


def make_basis(model: Model, harmonics, n_time: int | None = None) -> HarmonicBasis:
    hs = as_harmonic_set(harmonics)
    if n_time is None:
        n_time = default_n_time(model, hs)
    elif model.degree is not None and n_time < alias_free_samples(hs, max(model.degree, 1)):
        raise ValueError(
            f"n_time: {n_time} samples alias a degree-{model.degree} force with H_max = {max(hs)}; "
            f"use n_time >= {alias_free_samples(hs, max(model.degree, 1))}"
        )
    return HarmonicBasis(hs, model.n_dof, int(n_time))
