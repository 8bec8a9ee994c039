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
- ``method="hb"``: (:func:`hbjax.studies.mistuning.hb_peaks`) the nonlinear full-assembly HB FRF of every sample by continuation (``hb.frf`` on the batch of
  full models, one compiled program), the blade peaks over the branch points.

The full assembly is dense here (N·n DOFs); the condensation onto the contact DOFs (issue 29) replaces it.
"""

from __future__ import annotations

from dataclasses import dataclass

import jax
import jax.numpy as jnp
import numpy as np

from .linear import check_dampers

__all__ = ["check_deviations", "make_result", "whitehead_bound", "localisation", "sample_deviations", "MistuningResult",
           "linear_peaks", "linear_system", "newton_peak", "grid_peak_start",
           "branch_peak", "tuned_linear_peak"]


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


def make_result(peaks, omega_peak, tuned_peak, deviations, key, method):
    peaks = np.asarray(peaks)
    return MistuningResult(peaks=peaks, omega_peak=np.asarray(omega_peak), tuned_peak=float(tuned_peak),
                           amplification=peaks.max(-1) / float(tuned_peak), localisation=localisation(peaks),
                           deviations=np.asarray(deviations), key=key, method=method,
                           bound=whitehead_bound(peaks.shape[-1]))


def check_deviations(model, deviations, key):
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


def newton_peak(K, C, M, f, row, w0, lo, hi, iters: int = 6):
    r"""Stationary point ``(ω*, |x_row(ω*)|)`` of the linear amplitude near ``w0`` (pure JAX, vmappable): Newton on
    :math:`g'(\omega) = 0`, :math:`g = |x_{row}|^2`, :math:`A(\omega) x = f`, :math:`A = K + i\omega C - \omega^2 M`, with
    :math:`x' = -A^{-1}A'x`, :math:`x'' = -A^{-1}(A''x + 2A'x')` from one LU per iteration, so
    :math:`g' = 2\,\mathrm{Re}(\bar x_r x'_r)`, :math:`g'' = 2\,\mathrm{Re}(\bar x_r x''_r) + 2|x'_r|^2`; each step is
    kept in ``[lo, hi]``. Quadratic convergence from a start within the resonance's half-power band."""
    from jax.scipy.linalg import lu_factor, lu_solve

    def derivs(w):
        A = K + 1j * w * C - w * w * M
        dA, d2A = 1j * C - 2 * w * M, -2.0 * M
        lu = lu_factor(A)
        x = lu_solve(lu, f)
        x1 = -lu_solve(lu, dA @ x)
        x2 = -lu_solve(lu, d2A @ x + 2 * dA @ x1)
        return x[row], x1[row], x2[row]

    def step(_, w):
        x, x1, x2 = derivs(w)
        g1 = 2 * jnp.real(jnp.conj(x) * x1)
        g2 = 2 * jnp.real(jnp.conj(x) * x2) + 2 * jnp.abs(x1) ** 2
        return jnp.clip(jnp.where(g2 < 0, w - g1 / g2, w), lo, hi)

    w = jax.lax.fori_loop(0, iters, step, jnp.asarray(w0, float))
    return w, jnp.abs(derivs(w)[0])


def grid_peak_start(omega, amp):
    """The sampled maxima of ``amp`` (..., len(ω)) refined by the parabola through them and their neighbours:
    ``(w0, lo, hi)``, the start and the bracket (the neighbours) of :func:`newton_peak`."""
    i = np.argmax(amp, -1)
    if np.any((i == 0) | (i == len(omega) - 1)):
        raise ValueError("omega: a blade's linear peak lies at an end of the grid; widen omega")
    take = lambda k: np.take_along_axis(amp, k[..., None], -1)[..., 0]
    a0, a1, a2 = take(i - 1), take(i), take(i + 1)
    lo, mid, hi = omega[i - 1], omega[i], omega[i + 1]
    h = 0.5 * (hi - lo)                                  # a uniform grid: the vertex offset in units of h
    den = a0 - 2 * a1 + a2
    off = np.where(den < 0, 0.5 * (a0 - a2) / np.where(den < 0, den, -1.0), 0.0)
    return mid + np.clip(off, -1, 1) * h, lo, hi


def linear_system(model, key: str, dampers: str):
    r"""``(K0, C0, M, f, dK)`` of the tuned full assembly in the linear limit (NumPy, sector-major): the block-circulant
    K0, C0 (:func:`hbjax._cyclic.linear.circulant_full`), M, the complex engine-order force :math:`f_c - i f_s`, and
    ``dK`` (N, N·n, N·n) with :math:`K(\delta) = K_0 + \sum_j \delta_j\,\partial K/\partial\delta_j`: the blade
    stiffness K_m on sector j (``"stiffness"``), the stuck contacts of blade j (``"contact_stiffness"`` with stuck
    dampers: its sector contacts and contact j to blade j+1); zero for ``"slip_force"``, which a linear system does not see."""
    from .assembly import contact_indices, engine_order_force, sector_indices
    from .linear import circulant_blocks, circulant_full, jenkins_tangents

    sector, coupling, N = model.sector, model.coupling, model.n_sectors
    n = sector.n_dof
    blocks = circulant_blocks(sector, coupling, dampers)
    K0, C0 = circulant_full(blocks["K"], N), circulant_full(blocks["C"], N)
    M = np.kron(np.eye(N), np.asarray(sector.M))
    fc, fs = engine_order_force(sector, N, model.phase)
    dK = np.zeros((N, N * n, N * n))
    sec, con = sector_indices(n, N), contact_indices(coupling, n, N)
    if key == "stiffness":
        Ks, Kq = np.asarray(model.blade_stiffness), None
    elif key == "contact_stiffness" and dampers == "stuck":
        Ks, Kq = jenkins_tangents(sector, coupling)
    else:
        Ks, Kq = None, None
    for j in range(N):
        if Ks is not None:
            dK[j][np.ix_(sec[j], sec[j])] += Ks
        if Kq is not None:
            dK[j][np.ix_(con[j], con[j])] += Kq
    return K0, C0, M, np.asarray(fc) - 1j * np.asarray(fs), dK


def linear_peaks(model, deviations, omega, key: str = "stiffness", dampers: str = "stuck") -> MistuningResult:
    """Per-blade linear peaks (module notes, ``method="linear"``) of the tuned cyclic ``model`` mistuned by each row of
    ``deviations`` (S, N): sampled on the grid ``omega``, each refined by :func:`newton_peak` from the parabola through
    its sampled maximum. Only ``key="stiffness"`` changes the linear system unless ``dampers="stuck"`` (then
    ``"contact_stiffness"`` does too); the tuned peak from the block-circulant sector solve, refined alike."""
    check_dampers(dampers)
    d = check_deviations(model, deviations, key)
    omega = np.asarray(omega, dtype=float)
    if omega.ndim != 1 or omega.size < 3 or not np.all(np.diff(omega) > 0):
        raise ValueError("omega: an increasing grid of at least 3 frequencies")
    n, N, tip = model.n_sector_dofs, model.n_sectors, model.blade_tip
    if tip is None:
        raise ValueError("model: the cyclic model needs a blade_tip to report blade peaks")
    K0, C0, M, f, dK = linear_system(model, key, dampers)
    K0, C0, M, f, dK = (jnp.asarray(a) for a in (K0, C0, M, f, dK))
    rows = jnp.asarray(np.arange(N) * n + tip)

    def tips(delta, w):
        K = K0 + jnp.tensordot(delta, dK, 1)
        return jnp.abs(jnp.linalg.solve(K + 1j * w * C0 - w * w * M, f)[rows])

    def refine(delta, w0, lo, hi):                    # (N,) starts and brackets -> (N,) maximisers, maxima
        K = K0 + jnp.tensordot(delta, dK, 1)
        return jax.vmap(lambda r, w, a, b: newton_peak(K, C0, M, f, r, w, a, b))(rows, w0, lo, hi)

    dj = jnp.asarray(d)
    amp = np.asarray(jax.jit(jax.vmap(jax.vmap(tips, (None, 0), 1), (0, None)))(dj, jnp.asarray(omega)))  # (S, N, W)
    w0, lo, hi = grid_peak_start(omega, amp)
    where, peaks = jax.jit(jax.vmap(refine))(dj, *(jnp.asarray(a) for a in (w0, lo, hi)))
    tuned = tuned_linear_peak(model, omega, dampers)
    return make_result(peaks, where, tuned[1], d, key, "linear")


def tuned_linear_peak(model, omega, dampers: str = "stuck"):
    """``(ω*, a*)``: the tuned disk's linear blade-tip peak from the block-circulant sector solve
    (:func:`hbjax._cyclic.linear.nodal_matrices` at the engine order's phase), refined by :func:`newton_peak`."""
    from .linear import circulant_blocks, nodal_matrices

    K, C = (jnp.asarray(a) for a in nodal_matrices(circulant_blocks(model.sector, model.coupling, dampers),
                                                   model.phase))
    M = jnp.asarray(model.sector.M)
    f = jnp.asarray(model.sector.force) - 1j * jnp.asarray(model.sector.force_sin)
    amp = jax.vmap(lambda w: jnp.abs(jnp.linalg.solve(K + 1j * w * C - w * w * M, f)[model.blade_tip]))
    w0, lo, hi = grid_peak_start(omega, np.asarray(amp(jnp.asarray(omega))))
    w, v = newton_peak(K, C, M, f, model.blade_tip, w0, lo, hi)
    return float(w), float(v)


def _parabola_peak(w, a):
    """Vertex of the parabola through three points (w_i, a_i) (the sampled maximum in the middle): (ω*, a*)."""
    (w0, w1, w2), (a0, a1, a2) = w, a
    d0, d2 = (a0 - a1) / (w0 - w1), (a2 - a1) / (w2 - w1)
    c = (d2 - d0) / (w2 - w0)                          # the curvature (< 0 at a maximum)
    if not c < 0:
        return w1, a1
    b = d0 - c * (w0 - w1)                             # slope at w1: a ≈ a1 + b (ω − w1) + c (ω − w1)²
    x = -b / (2 * c)
    return w1 + x, a1 - b * b / (4 * c)


def branch_peak(omega, amp):
    """Peak ``(ω*, a*)`` of an amplitude sampled along a continued branch: its largest sample, refined by the parabola
    through it and its two neighbours where ω is monotone there (error O(Δω³) in the peak value); the sample otherwise. A largest sample at
    an end of the branch is no peak: ValueError."""
    i = int(np.argmax(amp))
    if i == 0 or i == len(amp) - 1:
        raise ValueError(f"omega: a blade's largest response lies at an end of the band (omega = {omega[i]:.6g}), "
                         f"not at a peak inside it; widen omega")
    w = omega[i - 1:i + 2]
    if np.all(np.diff(w) > 0) or np.all(np.diff(w) < 0):
        return _parabola_peak(w, amp[i - 1:i + 2])
    return float(omega[i]), float(amp[i])
