r"""Trigonometric-polynomial kernel shared by the Jenkins elements (exact and AFT).

A scalar trig polynomial of degree P is stored in the **full layout** over harmonics 0..P,

.. math::  p(\theta) = p_0 + \sum_{h=1}^P p_{2h-1}\cos h\theta + p_{2h}\sin h\theta,

(``full_layout(P)`` gives each row's harmonic and sine flag). This module holds what both
elements need on that layout: evaluation :func:`phi`, d/dθ :func:`dmat`, the embedding of a
:class:`~hbjax.fourier.HarmonicBasis`' rows :func:`embed_matrix`, the product-to-sum
antiderivatives of :math:`\varphi_k(\theta)\varphi_p(\theta)` written as a sum over multiples
:math:`m\theta` (:class:`ProductIntegrals`), and a bracketed Newton root refiner
(:func:`refine_roots`).
"""

from __future__ import annotations

import math

import jax
import jax.numpy as jnp
import numpy as np

from ...fourier import HarmonicBasis

__all__ = ["full_layout", "phi", "dmat", "embed_matrix", "sincos", "materialize", "multiples", "layout_values", "trig_eval",
           "ProductIntegrals", "hermite_root", "refine_roots", "compact"]


def full_layout(P: int):
    """Rows of the full trig layout over harmonics 0..P: ``[1, cos θ, sin θ, ..., cos Pθ, sin Pθ]``."""
    h = np.concatenate([[0], np.repeat(np.arange(1, P + 1), 2)])
    s = np.concatenate([[False], np.tile([False, True], P)])
    return h, s


def phi(theta, h, s):
    """Values of the full-layout functions at angles θ: shape ``θ.shape + (2P+1,)`` (NumPy in, NumPy out)."""
    xp = np if isinstance(theta, np.ndarray) else jnp
    arg = theta[..., None] * h
    return xp.where(s, xp.sin(arg), xp.cos(arg))


def dmat(P: int) -> np.ndarray:
    """d/dθ on the full layout: (c_h, s_h) → (h·s_h, −h·c_h)."""
    n = 2 * P + 1
    D = np.zeros((n, n))
    for hh in range(1, P + 1):
        D[2 * hh - 1, 2 * hh] = hh
        D[2 * hh, 2 * hh - 1] = -hh
    return D


def embed_matrix(basis: HarmonicBasis, P: int) -> np.ndarray:
    """Matrix ``(2P+1, n_rows)`` embedding basis-layout coefficients into the full layout 0..P."""
    A = np.zeros((2 * P + 1, basis.n_rows))
    for r, (hr, sr) in enumerate(zip(basis.row_harmonic, basis.row_is_sin)):
        A[0 if hr == 0 else 2 * hr - 1 + int(sr), r] = 1.0
    return A


# Cody–Waite split of π/2: q·_PIO2_HI is exact for |q| < 2^20 (33-bit mantissa)
_PIO2_HI = 1.57079632673412561417e+00
_PIO2_LO = 6.07710050650619224932e-11
_SIN_TAYLOR = [(-1) ** k / math.factorial(2 * k + 1) for k in range(9)]
_COS_TAYLOR = [(-1) ** k / math.factorial(2 * k) for k in range(10)]


def sincos(x):
    """``(cos x, sin x)`` to round-off (≤ 2 ulp for |x| < 10⁵) by quadrant reduction and Taylor
    polynomials on [−π/4, π/4]: elementwise arithmetic only, so XLA fuses it with its neighbours
    (XLA's float64 sin/cos on CPU are scalar library calls, ~4× slower)."""
    q = jnp.round(x * (2 / np.pi))
    r = (x - q * _PIO2_HI) - q * _PIO2_LO
    r2 = r * r
    sn, cs = 0.0, 0.0
    for a in reversed(_SIN_TAYLOR):
        sn = sn * r2 + a
    for a in reversed(_COS_TAYLOR):
        cs = cs * r2 + a
    sn = sn * r
    k = jnp.mod(q, 4.0)
    sin = jnp.where(k == 0, sn, jnp.where(k == 1, cs, jnp.where(k == 2, -sn, -cs)))
    cos = jnp.where(k == 0, cs, jnp.where(k == 1, -sn, jnp.where(k == 2, -cs, sn)))
    return cos, sin


def materialize(tree):
    """The same float arrays, computed once into memory.

    XLA (CPU) fuses cheap elementwise producers into every consumer, also into reductions over
    broadcasts, where the producer is then re-evaluated per element of the broadcast (a Newton
    solve per matrix entry). Ending the chain in an op XLA counts as expensive, ``rem(x, ∞) = x``
    (exact for finite x, NaN stays NaN), keeps it a kernel of its own; ``optimization_barrier``
    does not (it is expanded before fusion).
    """
    return jax.tree_util.tree_map(lambda a: jax.lax.rem(a, jnp.inf) if jnp.issubdtype(a.dtype, jnp.floating) else a,
                                  tree)


def multiples(theta, M: int):
    """``(cos mθ, sin mθ)`` for m = 0..M: two arrays of shape ``θ.shape + (M+1,)``."""
    return materialize(sincos(theta[..., None] * np.arange(M + 1)))


def layout_values(cos_m, sin_m, P: int):
    """Full-layout function values ``(…, 2P+1)`` from multiples ``cos mθ, sin mθ`` (…, ≥ P+1)."""
    pairs = jnp.stack([cos_m[..., 1:P + 1], sin_m[..., 1:P + 1]], -1)                # (…, P, 2): one interleave,
    return jnp.concatenate([cos_m[..., :1], pairs.reshape(pairs.shape[:-2] + (2 * P,))], -1)  # not 2P slices


def trig_eval(coefs, x, P: int):
    """Value and d/dθ of full-layout trig polynomials ``coefs`` (…, 2P+1) at angles ``x`` (…; broadcast).

    One :func:`sincos` of the multiples hx (h = 1..P) and a sum: the traced program does not grow
    with P.
    """
    hh = np.arange(1, P + 1)
    c, s = sincos(x[..., None] * hh)
    a, b = coefs[..., 1::2], coefs[..., 2::2]
    return coefs[..., 0] + jnp.sum(a * c + b * s, -1), jnp.sum(hh * (b * c - a * s), -1)


class ProductIntegrals:
    r"""Antiderivatives :math:`F_{kp}(\theta) = \int^\theta \varphi_k\varphi_p` (k: basis rows, p: full rows).

    By the product-to-sum formulas every :math:`F_{kp}` is a combination of :math:`\sin m\theta`,
    :math:`\cos m\theta` (m = 1..H+P) and θ itself:

    .. math::  F_{kp}(\theta) = \sum_{m\ge1} \big(\alpha_{kpm}\sin m\theta + \beta_{kpm}\cos m\theta\big)
               + \zeta_{kp}\,\theta .

    So a weighted sum of interval integrals :math:`\sum_j w_j [F(b_j) - F(a_j)]` is the constant
    tensors contracted with three *moment vectors* :math:`\sum_j w_j(\sin m b_j - \sin m a_j)`,
    :math:`\sum_j w_j(\cos m b_j - \cos m a_j)` and :math:`\sum_j w_j(b_j - a_j)`
    (:meth:`interval_sum`), which costs no transcendental per matrix entry. ``norm`` turns
    integrals into Fourier coefficients (1/2π for the constant row, 1/π otherwise).
    """

    def __init__(self, basis: HarmonicBasis, P: int):
        hf, sf = full_layout(P)
        hk, sk = basis.row_harmonic[:, None], basis.row_is_sin[:, None]
        hp, sp = hf[None, :], sf[None, :]
        M = basis.h_max + P
        alpha = np.zeros((basis.n_rows, 2 * P + 1, M + 1))
        beta = np.zeros_like(alpha)
        zeta = np.zeros((basis.n_rows, 2 * P + 1))
        # φ_k φ_p = ½[cos((hk-hp)θ)(cc+ss) + cos((hk+hp)θ)(cc-ss) + sin((hk-hp)θ)(sc-cs) + sin((hk+hp)θ)(sc+cs)]
        cc, ss = (~sk) & (~sp), sk & sp
        sc, cs = sk & (~sp), (~sk) & sp
        terms = [(hk - hp, 0.5 * (cc + ss), "cos"), (hk + hp, 0.5 * (cc.astype(float) - ss), "cos"),
                 (hk - hp, 0.5 * (sc.astype(float) - cs), "sin"), (hk + hp, 0.5 * (sc + cs).astype(float), "sin")]
        ii, jj = np.meshgrid(np.arange(basis.n_rows), np.arange(2 * P + 1), indexing="ij")
        for m_signed, coef, kind in terms:
            m_signed = np.broadcast_to(m_signed, coef.shape)
            m = np.abs(m_signed)
            sgn = np.sign(m_signed)
            safe = np.where(m == 0, 1, m)
            if kind == "cos":      # ∫cos(mθ) = sin(|m|θ)/|m| (θ for m = 0)
                np.add.at(alpha, (ii, jj, m), np.where(m == 0, 0.0, coef / safe))
                zeta += np.where(m == 0, coef, 0.0)
            else:                  # ∫sin(mθ) = -sgn(m) cos(|m|θ)/|m| (0 for m = 0)
                np.add.at(beta, (ii, jj, m), np.where(m == 0, 0.0, -sgn * coef / safe))
        self.M = M
        self.alpha, self.beta, self.zeta = alpha, beta, zeta
        self.norm = np.where(basis.row_harmonic == 0, 1.0 / (2 * np.pi), 1.0 / np.pi)
        # ∫φ_k alone (the column p = 0 of F): used for constant-force segments
        self.alpha0, self.beta0, self.zeta0 = alpha[:, 0, :], beta[:, 0, :], zeta[:, 0]

    def interval_sum(self, ds, dc, dt):
        """``Σ_j w_j [F(b_j) − F(a_j)]`` (n_rows, 2P+1) from the moment vectors ``ds``, ``dc`` (M+1,), ``dt``."""
        return jnp.einsum("kpm,m->kp", self.alpha, ds) + jnp.einsum("kpm,m->kp", self.beta, dc) + self.zeta * dt

    def interval_columns(self, ds, dc, dt):
        """``∫_{a_j}^{b_j} φ_k`` (…, n_rows) for moment rows ``ds``, ``dc`` (…, M+1) and lengths ``dt`` (…)."""
        return ds @ self.alpha0.T + dc @ self.beta0.T + dt[..., None] * self.zeta0


def hermite_root(f0, d0, f1, d1, n_steps: int = 4):
    r"""Root t ∈ [0, 1] of the cubic Hermite interpolant with values f0 ≤ 0 < f1 and slopes d0, d1
    (d/dt) at t = 0, 1: a start for :func:`refine_roots` that costs no trig evaluation.

    :math:`p(t) = f_0 + d_0 t + a_2 t^2 + a_3 t^3`, :math:`a_2 = 3(f_1 - f_0) - 2d_0 - d_1`,
    :math:`a_3 = 2(f_0 - f_1) + d_0 + d_1`. Near a flat end (a root close to a critical point, e.g.
    a slip that starts right after a stop) Newton from the secant point only halves the distance
    per step, so the start is the root of p's quadratic Taylor polynomial at the nearer end;
    then safeguarded Newton on p. Elementwise and unrolled, so the steps fuse into one kernel.
    """
    a2 = 3 * (f1 - f0) - 2 * d0 - d1
    a3 = 2 * (f0 - f1) + d0 + d1
    c1 = a2 + 3 * a3                                                  # p''(1)/2

    def quad_root(f, d, c):                                           # root of f + d·s + c·s² for f < 0 < d + ...
        disc = jnp.maximum(d * d - 4 * c * f, 0.0)
        den = d + jnp.sqrt(disc)
        return jnp.where(den > 0, -2 * f / jnp.where(den > 0, den, 1.0), 0.5)

    t_lo = quad_root(f0, d0, a2)
    t_hi = 1.0 - quad_root(-f1, d1, -c1)
    t = jnp.clip(jnp.where(-f0 <= f1, t_lo, t_hi), 0.0, 1.0)

    def step(_, st):
        t, lo, hi = st
        p = f0 + t * (d0 + t * (a2 + t * a3))
        dp = d0 + t * (2 * a2 + 3 * t * a3)
        lo, hi = jnp.where(p <= 0, t, lo), jnp.where(p > 0, t, hi)
        tn = t - p / jnp.where(dp > 0, dp, 1.0)
        return jnp.where((dp > 0) & (tn >= lo) & (tn <= hi), tn, 0.5 * (lo + hi)), lo, hi

    st = (t, jnp.zeros_like(t), jnp.ones_like(t))
    for i in range(n_steps):
        st = step(i, st)
    return st[0]


def refine_roots(coefs, lo, hi, x0, n_steps: int, P: int, active=None):
    r"""Roots of trig polynomials ``coefs`` (…, 2P+1; broadcast against the lanes ``lo`` …) that
    *increase* through zero in ``[lo, hi]``.

    Safeguarded Newton: each step keeps the bracket (``g(lo) ≤ 0 < g(hi)``), takes the Newton step
    when it lands inside it and otherwise bisects. Used only where the bracket holds exactly one
    simple root and the caller's result depends on the root to second order (event angles of the
    Jenkins element). A ``while_loop`` that stops once every lane with a valid bracket has settled
    (Newton from a good start ``x0``: 2–3 steps), or after ``n_steps`` (the bisection
    worst case). The lanes that must settle are ``active`` (a mask from the caller, who knows the
    brackets from elsewhere: exact evaluation at a bracket end can have the wrong sign by round-off
    where the root sits on it), by default those whose bracket is valid. A lane has settled after a Newton step shorter than 1e-7 (its error is
    then ~1e-14 by quadratic convergence) or a bisection shorter than 4 ulp. Returns the roots and
    whether each lane's bracket was valid. Call it on ``stop_gradient``-ed inputs (it is not
    differentiated).
    """
    shape = jnp.broadcast_shapes(lo.shape, hi.shape, x0.shape)
    lo, hi, x0 = (jnp.broadcast_to(a, shape) for a in (lo, hi, x0))
    valid = (trig_eval(coefs, lo, P)[0] <= 0) & (trig_eval(coefs, hi, P)[0] > 0)
    hold = valid if active is None else active

    def step(st):
        i, x, lo, hi, _ = st
        g, dg = trig_eval(coefs, x, P)
        lo = jnp.where(g <= 0, x, lo)
        hi = jnp.where(g > 0, x, hi)
        xn = x - g / jnp.where(dg == 0, 1.0, dg)
        ok = (xn >= lo) & (xn <= hi) & (dg > 0)
        xn = jnp.where(ok, xn, 0.5 * (lo + hi))
        # a Newton step of < 1e-7 leaves an error ~ (1e-7)²·|g''/g'| (quadratic convergence): done
        settled = jnp.where(ok, 1e-7, 8.9e-16) * (1.0 + jnp.abs(x))
        moving = jnp.any(hold & (jnp.abs(xn - x) > settled))
        return i + 1, xn, lo, hi, moving

    st = (jnp.int32(0), x0, lo, hi, jnp.bool_(True))
    for _ in range(2):            # two steps unrolled (from a Hermite start they usually settle): the loop
        st = step(st)             # then exits at once; compiles ~30 % faster at the same run time
    return jax.lax.while_loop(lambda st: st[4] & (st[0] < n_steps), step, st)[1], valid


def compact(mask, size: int):
    """Indices of the first ``size`` True entries of each row of ``mask`` (k, n), in order.

    Returns (indices (k, size), valid (k, size), overflow (k,)). A one-hot reduction over a
    running count (no scatter, so it vectorises and differentiates trivially); the count is a product
    with a constant triangular matrix (exact in float64 for n < 2^53), which compiles to half the
    program of ``cumsum`` on CPU.
    """
    n = mask.shape[-1]
    rank = (mask.astype(float) @ jnp.asarray(np.triu(np.ones((n, n))))).astype(jnp.int32)
    sel = mask[:, None, :] & (rank[:, None, :] == jnp.arange(1, size + 1)[None, :, None])   # (k, size, n)
    idx = jnp.sum(jnp.where(sel, jnp.arange(mask.shape[-1]), 0), axis=-1)
    return idx, jnp.any(sel, axis=-1), rank[:, -1] > size
