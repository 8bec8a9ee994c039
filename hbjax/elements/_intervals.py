r"""Where a trig polynomial is positive: its sign changes and the exact Fourier coefficients of its positive part.

For a full-layout trig polynomial :math:`v(\theta)` of degree P (:mod:`.jenkins._trig`) the zeros are found by the Jenkins
element's root search (:func:`.jenkins._loop.grid_roots`: cubic Hermite brackets on a grid, safeguarded Newton on
the exact polynomial), at most 2P of them. Between an up-crossing :math:`a_j` and the next down-crossing
:math:`b_j` the polynomial is positive, so the Fourier coefficients of its positive part are

.. math::  c_k[\max(v, 0)] = \nu_k \sum_j \int_{a_j}^{b_j} \varphi_k\,v\,d\theta
           = \nu_k\, Q(a, b)\, v,\qquad Q_{kp} = \sum_j [F_{kp}(b_j) - F_{kp}(a_j)],

with the product-to-sum antiderivatives F of :class:`.jenkins._trig.ProductIntegrals` (ν = 1/2π for the mean, 1/π
otherwise): linear in v for given angles. The positive part is continuous where v changes sign, so the angles'
motion drops out of the first derivative (:math:`\partial c/\partial a_j = -\nu\varphi_k(a_j)v(a_j) = 0`): the
Jacobian is :math:`\nu Q` itself. The second derivative does need it; :func:`positive_part` moves the angles by
the implicit function theorem, :math:`\dot a_j = -\dot v(a_j)/v'(a_j)`, inside its custom JVP, so ``jax.hessian``
is exact too. This is the unilateral spring (:mod:`.unilateral`) and the normal load of the contact element
(:mod:`.contact`).
"""

from __future__ import annotations

from typing import NamedTuple

import jax
import jax.numpy as jnp
import numpy as np

from .jenkins import grid_roots
from .jenkins import ProductIntegrals, dmat, full_layout, multiples, phi, trig_eval

__all__ = ["SignChanges", "sign_changes", "positive_part", "positive_length"]


class SignChanges(NamedTuple):
    """Zeros of one polynomial per row, K = 2P lanes in angle order: ``theta`` in [0, 2π), ``up`` (v rises
    through it), ``valid`` (the lane holds a zero); ``positive`` (v > 0 at θ = 0, which decides the sign
    without zeros), ``overflow`` (more zeros than lanes: a failed search)."""

    theta: jax.Array
    up: jax.Array
    valid: jax.Array
    positive: jax.Array
    overflow: jax.Array


def grid_rows(P: int, n_grid: int):
    """Values and d/dθ of the full-layout functions on the grid θ_i = 2πi/n: two NumPy (n, 2P+1) matrices."""
    th = 2 * np.pi * np.arange(n_grid) / n_grid
    Pg = phi(th, *full_layout(P))
    return Pg, Pg @ dmat(P)


def sign_changes(V, P: int, n_grid: int) -> SignChanges:
    """The zeros of the rows of ``V`` (m, 2P+1) (no gradients: call with ``stop_gradient``-ed input)."""
    Pg, Pd = grid_rows(P, n_grid)
    dth = 2 * np.pi / n_grid
    f, df = V @ jnp.asarray(Pg.T), dth * (V @ jnp.asarray(Pd.T))
    roots, up, valid, over = jax.vmap(lambda a, b, c: grid_roots(a[None], b[None], c[None], dth, P, 2 * P))(f, df, V)
    return SignChanges(theta=roots[:, 0], up=up[:, 0], valid=valid[:, 0], positive=f[:, 0] > 0, overflow=over)


def _moments(theta, up, valid, positive, M: int):
    """Moment vectors (Σ_j sin mb_j − sin ma_j, Σ_j cos mb_j − cos ma_j (M+1,), Σ_j b_j − a_j) of the intervals
    where v > 0 (one row). With the zeros in angle order, the intervals are [up-crossing, next down-crossing];
    the sums need no pairing, except the length, which gains 2π when the first zero is a down-crossing (an
    interval wraps through θ = 0), and is 2π or 0 without zeros."""
    w = jnp.where(valid, jnp.where(up, -1.0, 1.0), 0.0)
    theta = jnp.where(valid, theta, 0.0)
    cm, sm = multiples(theta, M)
    any_zero = jnp.any(valid)
    first_down = ~up[jnp.argmax(valid)]
    length = jnp.where(any_zero, w @ theta + jnp.where(first_down, 2 * np.pi, 0.0),
                       jnp.where(positive, 2 * np.pi, 0.0))
    ds, dc = w @ sm, w @ cm
    return ds, dc, length


def positive_length(sc: SignChanges):
    """Total length (rad) of the intervals where v > 0, per row (m,)."""
    return jax.vmap(lambda t, u, v, p: _moments(t, u, v, p, 0)[2])(sc.theta, sc.up, sc.valid, sc.positive)


def _angle_tangents(V, dV, sc: SignChanges, P: int):
    """Tangents of the zeros along dV: θ̇ = −dv(θ)/v'(θ) (0 at a double zero)."""
    dv = trig_eval(dV[:, None, :], sc.theta, P)[0]
    slope = trig_eval(V[:, None, :], sc.theta, P)[1]
    ok = sc.valid & (jnp.abs(slope) > 1e-300)
    return jnp.where(ok, -dv / jnp.where(ok, slope, 1.0), 0.0)


@jax.custom_jvp
def live_angles(V, sc: SignChanges):
    """The zeros as functions of V (tangents by the implicit function theorem; the search is not differentiated)."""
    return sc.theta


@live_angles.defjvp
def _live_jvp(primals, tangents):
    V, sc = primals
    return live_angles(V, sc), _angle_tangents(V, tangents[0], sc, (V.shape[-1] - 1) // 2)


def _positive_matrix(pint: ProductIntegrals, theta, sc: SignChanges):
    """ν Q (n_rows, 2P+1) of one row: the coefficients of max(v, 0) are this matrix times v."""
    ds, dc, length = _moments(theta, sc.up, sc.valid, sc.positive, pint.M)
    return pint.norm[:, None] * pint.interval_sum(ds, dc, length)


def positive_part(pint: ProductIntegrals, V, sc: SignChanges):
    """Fourier coefficients (m, n_rows) of max(v, 0) for the rows of V (m, 2P+1) with zeros ``sc``; exact first
    and second derivatives (module notes); NaN where the search overflowed."""
    @jax.custom_jvp
    def coefficients(V, sc):
        Q = jax.vmap(lambda t, s: _positive_matrix(pint, t, s))(sc.theta, sc)
        return jnp.where(sc.overflow[:, None], jnp.nan, jnp.einsum("mkp,mp->mk", Q, V))

    @coefficients.defjvp
    def coefficients_jvp(primals, tangents):
        V, sc = primals
        th = live_angles(V, sc)

        def at(V):
            Q = jax.vmap(lambda t, s: _positive_matrix(pint, t, s))(th, sc)
            return jnp.where(sc.overflow[:, None], jnp.nan, jnp.einsum("mkp,mp->mk", Q, V))

        return jax.jvp(at, (V,), (tangents[0],))

    return coefficients(V, sc)
