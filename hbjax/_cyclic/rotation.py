r"""The time shift of a periodic signal, on Fourier coefficients: how neighbouring sectors of a travelling wave relate.

For :math:`x(\theta) = c_0 + \sum_h c_h\cos h\theta + s_h\sin h\theta` (:mod:`hbjax.fourier` layout) the shifted signal
:math:`x(\theta + \alpha)` has the coefficients

.. math::  c_h' = c_h\cos h\alpha + s_h\sin h\alpha,\qquad s_h' = -c_h\sin h\alpha + s_h\cos h\alpha,

i.e. ``X' = S(α) @ X`` with ``S(α)`` block-diagonal over the harmonics, a rotation by :math:`-h\alpha` in each
(c_h, s_h) plane (in complex form :math:`\hat x_h = c_h - i s_h \mapsto \hat x_h e^{ih\alpha}`). ``S`` is orthogonal,
``S(α)ᵀ = S(−α)``, and it commutes with d/dθ (``basis.D``), so time shifts commute with the HB operator.

A travelling wave of engine order (wave number) ``EO`` on ``N`` sectors is :math:`x_{j+1}(\theta) = x_j(\theta + \varphi)`,
:math:`\varphi = 2\pi\,EO/N`: the coefficients of sector j are ``S(j φ) @ X_0``.
"""

from __future__ import annotations

import numpy as np

from ..fourier import HarmonicBasis

__all__ = ["shift_matrix", "wave_phase", "to_complex", "from_complex"]


def wave_phase(engine_order: int, n_sectors: int) -> float:
    """φ = 2π·EO/N, the inter-sector phase of the travelling wave (rad)."""
    return 2.0 * np.pi * engine_order / n_sectors


def shift_matrix(basis: HarmonicBasis, alpha: float) -> np.ndarray:
    """``S(α)`` (n_rows, n_rows): ``S(α) @ X`` are the coefficients of ``x(θ + α)`` (module notes). NumPy constant."""
    S = np.zeros((basis.n_rows, basis.n_rows))
    for h in basis.harmonics:
        if h == 0:
            S[basis.cos_row(0), basis.cos_row(0)] = 1.0
            continue
        c, s = basis.cos_row(h), basis.sin_row(h)
        ca, sa = np.cos(h * alpha), np.sin(h * alpha)
        S[c, c], S[c, s], S[s, c], S[s, s] = ca, sa, -sa, ca
    return S


def to_complex(basis: HarmonicBasis, Xm, h: int):
    """Complex amplitude :math:`\\hat x_h = c_h - i s_h` (so that :math:`x = \\mathrm{Re}(\\hat x_h e^{ih\\theta})`) of
    harmonic h from a coefficient matrix (..., n_rows, n)."""
    Xm = np.asarray(Xm)
    c = Xm[..., basis.cos_row(h), :]
    if h == 0:
        return c.astype(complex)
    return c - 1j * Xm[..., basis.sin_row(h), :]


def from_complex(basis: HarmonicBasis, amplitudes: dict) -> np.ndarray:
    """Coefficient matrix (n_rows, n) from ``{h: x̂_h}`` (harmonics not given are zero)."""
    n = len(next(iter(amplitudes.values())))
    Xm = np.zeros((basis.n_rows, n))
    for h, z in amplitudes.items():
        z = np.asarray(z)
        Xm[basis.cos_row(h)] = z.real
        if h > 0:
            Xm[basis.sin_row(h)] = -z.imag
    return Xm
