r"""Jenkins friction element by AFT: the sampled hysteresis as a parallel prefix of clamp maps (fallback, cross-check).

Same element and parameters as :class:`hbjax.elements.Jenkins`. On the samples
:math:`\theta_j = 2\pi j/N` the slider obeys the exact return map of a Coulomb slider in series with
a spring, :math:`T_j = \operatorname{clip}(k_d(u_j - y_{j-1}), -S_j, S_j)`,
:math:`y_j = u_j - T_j/k_d`, which is a **clamp** of the previous slider position:

.. math::  y_j = \kappa_j(y_{j-1}),\qquad \kappa_j(y) = \min(\max(y, \ell_j), r_j),\qquad
           \ell_j = u_j - S_j/k_d,\ r_j = u_j + S_j/k_d .

Clamps are closed under composition, :math:`\kappa_{[\ell_2,r_2]}\circ\kappa_{[\ell_1,r_1]} =
\kappa_{[\operatorname{clip}(\ell_1;\ell_2,r_2),\ \operatorname{clip}(r_1;\ell_2,r_2)]}`, and composition is
associative, so all prefixes :math:`K_j = \kappa_j\circ\dots\circ\kappa_0` come from a parallel prefix
by recursive doubling (Hillis & Steele 1986: after pass k every lane holds the composition of the
last :math:`2^k` maps, ⌈log₂N⌉ passes of N elementwise compositions, no sequential march; on CPU
this compiles to a quarter of ``lax.associative_scan``'s program and runs 4× faster at N = 256).
The period map is :math:`K_{N-1}` =
clamp to :math:`[L, R]`: its fixed points are the whole interval [L, R] (L < R: full stick, the
admissible range of the samples) or the single point L = R (the loop slips; the steady state is
then unique). The steady slider at θ = 0⁻ is :math:`y^* = (L + R)/2` in both cases, which is the
exact element's full-stick convention (centre of the admissible range) and the unique periodic
state otherwise; then :math:`y_j = K_j(y^*)`, :math:`T_j = k_d(u_j - y_j)`. Clamps only select
values, so this equals the sequential march (from the same :math:`y^*`) to round-off.

The samples are projected by the real DFT. Events fall between samples, so the coefficients
converge as :math:`O(N^{-2})` (the slider's stopping position errs by :math:`O(\Delta\theta^2)` because
:math:`y' = 0` there, and the rectangle rule on a continuous, piecewise smooth T errs by
:math:`O(\Delta\theta^2)`). Derivatives: the scan also tracks which sample bound each slider
position equals, so the exact derivative of this piecewise-linear map is a gather (custom JVP).

**On the CPU** the march runs sequentially in the native kernel of :mod:`._loop_ffi` (the same clamps;
the prefix form stays for other backends and as the reference), which returns the projected force as
:math:`c_T = k_d A U + B S`: every slider position is one sample bound (or the mean of two), so given where the
march clamps the force is linear in (U, S) and the Jacobian is A, B themselves.

Classical AFT for friction: Cameron & Griffin, *An alternating frequency/time domain method for
calculating the steady-state response of nonlinear dynamic systems*, J. Appl. Mech. 56 (1989) 149–154;
Guillen & Pierre (1999) for the return map with variable normal load. Prefix sums of monoid
elements: Blelloch, *Prefix sums and their applications* (CMU-CS-90-190, 1990); W. D. Hillis, G. L. Steele,
*Data parallel algorithms*, Commun. ACM 29 (1986) 1170–1183.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np

from ...fourier import HarmonicBasis
from . import _loop_ffi
from ._base import AbstractJenkins
from ._trig import full_layout, phi

__all__ = ["JenkinsAFT", "aft_hysteresis", "compose_clamps", "clamp_prefix"]


def compose_clamps(first, second):
    """``second ∘ first`` for clamp maps given as (lower, upper, lower source, upper source): bounds
    broadcast elementwise; the sources are indices of the sample bound each one equals."""
    (l1, r1, i1, j1), (l2, r2, i2, j2) = first, second

    def clip(x, ix):
        return (jnp.clip(x, l2, r2), jnp.where(x < l2, i2, jnp.where(x > r2, j2, ix)))

    (L, iL), (R, iR) = clip(l1, i1), clip(r1, j1)
    return L, R, iL, iR


def clamp_prefix(clamps):
    """All prefix compositions ``K_j = κ_j ∘ … ∘ κ_0`` along the last axis of the clamps
    ``(lower, upper, lower source, upper source)`` by recursive doubling: pass k composes every
    lane with the lane 2^k before it (the identity clamp [−∞, ∞] before the first)."""
    n = clamps[0].shape[-1]
    ident = (-jnp.inf, jnp.inf, 0, 0)
    k = 1
    while k < n:
        before = tuple(jnp.concatenate([jnp.full(a.shape[:-1] + (k,), v, a.dtype), a[..., :-k]], -1)
                       for a, v in zip(clamps, ident))
        clamps = compose_clamps(before, clamps)
        k *= 2
    return clamps


def _hysteresis(u, S, kd):
    """Force samples and, for the derivative, which sample bound each slider position equals."""
    s = S / kd
    n = u.shape[-1]
    idx = jnp.broadcast_to(jnp.arange(n), u.shape)
    lo, hi, i_lo, i_hi = clamp_prefix((u - s, u + s, idx, idx + n))
    y_star = 0.5 * (lo[..., -1:] + hi[..., -1:])
    y = jnp.clip(y_star, lo, hi)
    src = jnp.where(y_star < lo, i_lo, jnp.where(y_star > hi, i_hi, -1))           # −1: the centre y*
    return kd * (u - y), (y, src, i_lo[..., -1:], i_hi[..., -1:])


@jax.custom_jvp
def aft_hysteresis(u, S, kd):
    r"""Steady spring force T (…, N) of the sampled hysteresis for samples ``u``, ``S`` (…, N) of one
    period (``kd`` broadcasts).

    Parallel prefix of the clamp maps (module notes); the slider enters the period at the centre of
    the period map's fixed-point interval. Every slider position equals one sample bound
    :math:`u_k \pm S_k/k_d` (or the mean of two, y*), so the derivative is a gather of the inputs'
    tangents, not a second scan.
    """
    return _hysteresis(u, S, kd)[0]


@aft_hysteresis.defjvp
def _aft_hysteresis_jvp(primals, tangents):
    u, S, kd = primals
    du, dS, dkd = tangents
    T, (y, src, i_lo, i_hi) = _hysteresis(u, S, kd)
    ds = dS / kd - S * dkd / kd**2
    d_all = jnp.concatenate([du - ds, du + ds], axis=-1)
    take = lambda i: jnp.take_along_axis(d_all, jnp.broadcast_to(i, src.shape), axis=-1)
    dy = jnp.where(src >= 0, take(jnp.maximum(src, 0)), 0.5 * (take(i_lo) + take(i_hi)))
    return T, dkd * (u - y) + kd * (du - dy)


class JenkinsAFT(AbstractJenkins):
    """Jenkins element evaluated by AFT with ``n_samples`` samples per period (None: the basis's ``n_time``)."""

    _data = AbstractJenkins._data
    _static = ("n_samples",)

    def __init__(self, w, kd, slip_force, load_cos=(), load_sin=(), coupling=None, n_samples=None):
        self._init_fields(w, kd, slip_force, load_cos, load_sin, coupling)
        self._set(n_samples=n_samples)

    def _samples(self, basis: HarmonicBasis, P: int, n_samples=None):
        n = int(n_samples or self.n_samples or basis.n_time)
        th = 2 * np.pi * np.arange(n) / n
        return th, phi(th, *full_layout(P))

    def contact_coefficients(self, basis: HarmonicBasis, U, S, kd, P: int):
        th, Ph = self._samples(basis, P)
        if _loop_ffi.available():
            # the march in the native kernel; given where it clamps, the projected force is k_d A U + B S exactly, so
            # value and Jacobian are products (the derivative aft_hysteresis' gather gives; NaN on separation)
            sg = jax.lax.stop_gradient
            A, B = _loop_ffi.aft_matrices(sg(U), sg(S), sg(kd), th.size, basis.row_harmonic, basis.row_is_sin)
            return kd[:, None] * jnp.einsum("mrp,mp->mr", A, U) + jnp.einsum("mrp,mp->mr", B, S)
        u, Sv = U @ Ph.T, S @ Ph.T                                   # (m, N)
        T = aft_hysteresis(u, Sv, kd[:, None])
        weight = np.where(basis.row_harmonic == 0, 1.0, 2.0) / th.size
        coef = T @ (basis.synthesis(th) * weight)                     # (m, n_rows)
        separated = jnp.min(Sv, axis=1, keepdims=True) <= 0
        return jnp.where(separated, jnp.nan, coef)

    def events(self, basis, X):
        raise NotImplementedError("JenkinsAFT has no event list; use the exact Jenkins element")

    def hysteresis(self, basis: HarmonicBasis, X, n_samples: int | None = None):
        """(θ, u, T) samples of the steady loop (θ_j = 2πj/N); u, T gain a leading contact axis for
        multi-contact elements."""
        U, S, P = self.trig_coeffs(basis, X)
        th, Ph = self._samples(basis, P, n_samples)
        u = U @ Ph.T
        T = aft_hysteresis(u, S @ Ph.T, self.contact_arrays()[1][:, None])
        if jnp.ndim(self.w) == 1:
            u, T = u[0], T[0]
        return th, u, T
