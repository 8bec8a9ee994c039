r"""Mistuning: per-blade peak amplitudes of the mistuned full assembly, the amplification factor, the localisation.

For a tuned cyclic model and S samples of per-blade relative deviations :math:`\delta^{(s)}\in\mathbb{R}^N` of one
parameter (``"stiffness"``: the blade stiffness K_m; ``"slip_force"``, ``"contact_stiffness"``: the dampers'), each
sample is the full assembly (:mod:`.assembly`) and its forced response over a band of ω gives, per blade j,

.. math::  a_j^{(s)} = \max_\omega |\hat x_{j,\mathrm{tip}}(\omega)|\ \ (\text{first harmonic}),\qquad
           A^{(s)} = \frac{\max_j a_j^{(s)}}{a_{\mathrm{tuned}}},\qquad
           L^{(s)} = \frac{N\sum_j (a_j^{(s)})^4}{\big(\sum_j (a_j^{(s)})^2\big)^2}\in[1, N],

the **amplification factor** A against the tuned peak (the same band, the travelling-wave sector) and the
**localisation** L (an inverse participation ratio of the blade peaks: 1 when all blades peak alike, N when one
blade carries all). Whitehead (1966) bounds the amplification of a linear, lightly damped disk with one blade mode
family by :math:`(1 + \sqrt N)/2` (:func:`whitehead_bound`).

Two ways:

- ``method="linear"``: the contacts by their stuck tangent (or left out), the direct complex solve of the full
  assembly on an ω grid, batched over samples and frequencies with ``jax.vmap``;
- ``method="hb"``: the nonlinear full-assembly HB FRF of every sample by continuation (``hb.frf`` on the batch of
  full models, one compiled program), the blade peaks over the branch points.

The full assembly is dense here (N·n DOFs); the condensation onto the contact DOFs (issue 29) replaces it.
"""

from __future__ import annotations

from dataclasses import dataclass

import jax
import jax.numpy as jnp
import numpy as np

from .linear import check_dampers, full_tangent

__all__ = ["whitehead_bound", "localisation", "sample_deviations", "MistuningResult", "linear_peaks", "hb_peaks"]


def whitehead_bound(n_sectors: int) -> float:
    """Whitehead's bound (1 + √N)/2 on the amplification factor of a linear, lightly damped mistuned disk."""
    return 0.5 * (1.0 + np.sqrt(n_sectors))


def localisation(peaks) -> np.ndarray:
    """:math:`L = N\\sum a_j^4/(\\sum a_j^2)^2` of blade peaks (..., N) (module notes)."""
    a2 = np.asarray(peaks) ** 2
    return a2.shape[-1] * np.sum(a2**2, -1) / np.sum(a2, -1) ** 2


def sample_deviations(sigma: float, n_samples: int, n_sectors: int, seed: int = 0) -> np.ndarray:
    """(S, N) deviations δ ~ N(0, σ²) from NumPy's default generator; row 0 is the ``("normal", σ, seed)`` sample."""
    if not (np.isfinite(sigma) and sigma >= 0):
        raise ValueError(f"sigma: the standard deviation of the mistuning must be finite and >= 0, got {sigma!r}")
    if int(n_samples) < 1:
        raise ValueError(f"n_samples: at least one sample, got {n_samples!r}")
    return np.random.default_rng(int(seed)).normal(0.0, float(sigma), (int(n_samples), int(n_sectors)))


@dataclass(frozen=True)
class MistuningResult:
    """``peaks`` (S, N) per-blade peak amplitudes, ``omega_peak`` (S, N) where they occur, ``tuned_peak`` (scalar),
    ``amplification`` (S,), ``localisation`` (S,), ``deviations`` (S, N), ``key`` and ``method``; ``bound``: Whitehead's."""

    peaks: np.ndarray
    omega_peak: np.ndarray
    tuned_peak: float
    amplification: np.ndarray
    localisation: np.ndarray
    deviations: np.ndarray
    key: str
    method: str
    bound: float


def _result(peaks, omega_peak, tuned_peak, deviations, key, method):
    peaks = np.asarray(peaks)
    return MistuningResult(peaks=peaks, omega_peak=np.asarray(omega_peak), tuned_peak=float(tuned_peak),
                           amplification=peaks.max(-1) / float(tuned_peak), localisation=localisation(peaks),
                           deviations=np.asarray(deviations), key=key, method=method,
                           bound=whitehead_bound(peaks.shape[-1]))


def _check_deviations(model, deviations, key):
    from .assembly import MISTUNING_KEYS

    if key not in MISTUNING_KEYS:
        raise ValueError(f"key: the mistuned parameter is one of {MISTUNING_KEYS}, got {key!r}")
    d = np.atleast_2d(np.asarray(deviations, dtype=float))
    if d.ndim != 2 or d.shape[1] != model.n_sectors:
        raise ValueError(f"deviations: (n_samples, N = {model.n_sectors}) relative deviations, got shape {d.shape}")
    if not (np.all(np.isfinite(d)) and np.all(d > -1.0)):
        raise ValueError("deviations: relative deviations must be finite and > -1")
    if not model.tuned:
        raise ValueError("model: pass the tuned cyclic model; the samples' deviations are applied to it")
    return d


def linear_peaks(model, deviations, omega, key: str = "stiffness", dampers: str = "stuck") -> MistuningResult:
    """Per-blade linear peaks on the grid ``omega`` (module notes, ``method="linear"``) of the tuned cyclic ``model``
    mistuned by each row of ``deviations`` (S, N). Only ``key="stiffness"`` changes the linear system unless
    ``dampers="stuck"`` (then ``"contact_stiffness"`` does too)."""
    check_dampers(dampers)
    d = _check_deviations(model, deviations, key)
    omega = np.asarray(omega, dtype=float)
    n, N, tip = model.n_sector_dofs, model.n_sectors, model.blade_tip
    if tip is None:
        raise ValueError("model: the cyclic model needs a blade_tip to report blade peaks")
    base = model.mistune(**{key: np.zeros(N)}).full()
    K0, C0 = (jnp.asarray(a) for a in full_tangent(base, dampers))
    # ∂K/∂δ_j per blade (the assembly is affine in the deviations of one key): one column of blocks per blade
    dK = np.stack([full_tangent(model.mistune(**{key: np.eye(N)[j]}).full(), dampers)[0] - np.asarray(K0)
                   for j in range(N)]) if key in ("stiffness", "contact_stiffness") else np.zeros((N,) + K0.shape)
    dK = jnp.asarray(dK)
    M = jnp.asarray(base.M)
    f = jnp.asarray(base.force) - 1j * jnp.asarray(base.force_sin)
    rows = np.arange(N) * n + tip

    def tips(delta, w):
        K = K0 + jnp.tensordot(delta, dK, 1)
        return jnp.abs(jnp.linalg.solve(K + 1j * w * C0 - w * w * M, f)[rows])

    amp = np.asarray(jax.jit(jax.vmap(jax.vmap(tips, (None, 0)), (0, None)))(jnp.asarray(d), jnp.asarray(omega)))
    tuned = np.abs(model.linear_response(omega, dampers)[:, tip]).max()
    return _result(amp.max(1), omega[amp.argmax(1)], tuned, d, key, "linear")


def hb_peaks(model, deviations, omega, harmonics=1, key: str = "stiffness", **frf_options) -> MistuningResult:
    """Per-blade first-harmonic peaks of the nonlinear full-assembly FRFs over ``omega = (a, b)`` (module notes,
    ``method="hb"``), all samples one batch of ``hb.frf``; the tuned peak from the travelling-wave sector's FRF."""
    from .._continuation import frf

    d = _check_deviations(model, deviations, key)
    n, N, tip = model.n_sector_dofs, model.n_sectors, model.blade_tip
    if tip is None:
        raise ValueError("model: the cyclic model needs a blade_tip to report blade peaks")
    models = [model.mistune(**{key: row}).full() for row in d]
    branches = frf(models, omega, harmonics, **frf_options)
    tuned_br = frf(model, omega, harmonics, **frf_options)
    for br in branches + [tuned_br]:
        if not br.ok:
            raise RuntimeError(f"hb_peaks: an FRF did not reach the end of the band (status {br.status})")
    peaks, where = np.zeros((len(d), N)), np.zeros((len(d), N))
    for s, br in enumerate(branches):
        a = np.stack([br.harmonic_amplitude(dof=j * n + tip) for j in range(N)], -1)   # (points, N)
        peaks[s], where[s] = a.max(0), br.omega[a.argmax(0)]
    return _result(peaks, where, tuned_br.harmonic_amplitude(dof=tip).max(), d, key, "hb")
