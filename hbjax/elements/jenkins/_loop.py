r"""Transition angles of the Jenkins element's steady hysteresis loop (the one event search).

Inputs are the full-layout trig polynomials of one contact (:mod:`._trig`): the relative
displacement u(θ), the slip force S(θ) > 0, and the contact stiffness k_d. Notation:
:math:`g_\pm = k_d u' \mp S'` (k_d times the slider velocity in slip±) and, for a slider stuck at
:math:`y_s`, :math:`f_\pm(\theta) = \pm k_d(u - y_s) - S` (stick → slip± when :math:`f_\pm` reaches 0
from below). :math:`f_\pm' = \pm g_\pm`.

**Stops are state independent.** Slip± ends where :math:`g_\pm` changes sign against the slip
(the slider stops): the **stops** are the down-crossings of :math:`g_+` (direction +) and the
up-crossings of :math:`g_-` (direction −). A degree-P trig polynomial has at most 2P zeros, so
there are at most P stops of each direction. After a stop at :math:`\theta_c` the slider sits at
:math:`y_c = u(\theta_c) \mp S(\theta_c)/k_d`.

**Slip starts without a march.** The local maxima of :math:`f_+` are exactly the + stops, where
:math:`f_+ = k_d(y_{c'} - y_c)`. So after stop c, slip+ can only start on the rise towards the
first + stop c' (after θ_c) with :math:`y_{c'} > y_c`, and it does so exactly once there, on the
monotone rise from the last local minimum of :math:`f_+` before c' (an up-crossing of
:math:`g_+`, or θ_c itself): a bracket with one simple root and zero slope at both ends when both
are critical points, which the grid's values bracket further (below). Likewise slip− with
the − stops (:math:`y_{c'} < y_c`) and the local maxima of :math:`-f_-`. The earlier of the two
starts wins, and the slip then ends at the stop c' that bounded its bracket: this defines the
finite map **next(c)** on the stops, or "stick for ever" (full stick).

**The loop is the cycle of next.** Every orbit of the map reaches its cycle within C (number of
stops) steps; after any slip the slider state depends only on the last stop, so that cycle is the
steady loop (it advances θ by exactly 2π: the period map of a play operator is monotone, so it
has no 2-cycles). We find it by pointer doubling (no sequential walk) and return, for every stop,
its slip start σ, the next stop τ (unwrapped, τ > σ > θ_c) and whether it lies on the loop; the
coefficient integrals are then sums over the loop's stick [θ_c, σ_c] and slip [σ_c, τ_c] arcs
in any order.

**Brackets from one grid.** u, S and their first two derivatives are evaluated on ``n_grid`` equal
intervals per period (one matrix product). In each interval the cubic Hermite interpolant of g±
(values and slopes at its ends, error O(h⁴)) decides: one zero where g± changes sign; a grazing
pair where it does not but its slope does and the interpolant's extremum has the other sign (the
pair is bracketed by that extremum and kept only if the exact g± there confirms it). Each zero is
refined by safeguarded Newton on the exact polynomial (:func:`._trig.refine_roots`) from the
interpolant's root, so two steps usually reach round-off. A slip start is bracketed the same way,
by the grid points of its monotone window where f changes sign. No root-count bound can certify a
grid: two zeros closer than the spacing with no sign change of the slope at the grid points (a
stop grazing more finely than the grid) are missed, as by any sampled search; the default
``16·P`` intervals resolve the thesis's loops. Every angle enters the coefficients only to second
order (T is continuous at every event and the slider velocity vanishes at stops).

Failures (more zeros of g± than a degree-P polynomial can have, a slip-start window whose ends
do not bracket, or more than 2P loop stops) set ``overflow``.

On the CPU the element runs this algorithm as one native kernel (:mod:`._loop_ffi`, the same steps as
scalar loops); this JAX version is what other backends run and the reference it is tested against.
"""

from __future__ import annotations

from typing import NamedTuple

import jax
import jax.numpy as jnp
import numpy as np

from ._trig import compact, dmat, full_layout, hermite_root, materialize, phi, refine_roots, trig_eval

__all__ = ["Loop", "find_loop", "grid_roots"]

# upper bounds of safeguarded Newton steps after the Hermite start (usually 2-3 are taken). A step that would
# leave the bracket bisects, so the bounds are the worst case (bisection to ~1e-9 of the bracket; the angles
# enter the coefficients to second order). With 7 steps and a smoothstep start, a slip start 2.4 rad into its
# bracket was once 0.04 rad off (tests/test_engine.py's random Griffin lane 19 near ω = 0.284).
STEPS_ROOT = 30   # zeros of g± in a grid interval (width 2π/n_grid)
STEPS_SLIP = 30   # slip starts
EPS = 1e-9        # angles closer than this count as equal when ordering stops
REL_TOL = 1e-13   # relative tolerance on slider positions (grazing re-touches are not slips)


class Loop(NamedTuple):
    """The steady loop of one contact, its stops in L = 2P lanes (``on`` marks the used ones, in no
    particular order): stop angle ``theta`` in [0, 2π), its direction ``direction`` (±1), the slip
    start ``sigma`` and the next stop ``tau`` (absolute, θ < σ < τ ≤ θ + 2π), the slip direction
    ``slip_dir``; ``full_stick``, ``range_ends`` (angles of the ends of the full-stick admissible
    range), ``has_stops`` (both range ends exist), ``overflow``, ``separated``."""

    theta: jax.Array
    direction: jax.Array
    sigma: jax.Array
    tau: jax.Array
    slip_dir: jax.Array
    on: jax.Array
    full_stick: jax.Array
    range_ends: jax.Array
    has_stops: jax.Array
    overflow: jax.Array
    separated: jax.Array


def _rel(a, b):
    """Angle from a to b, in (ε, 2π + ε]."""
    d = b - a - EPS
    return d - 2 * np.pi * jnp.floor(d / (2 * np.pi)) + EPS


def _cubic_extremum(d0, a2, a3):
    """The root in [0, 1] of p'(t) = d0 + 2 a2 t + 3 a3 t² (elementwise; meaningful where p'(0)·p'(1) < 0,
    which makes it unique), by the cancellation-free quadratic formula."""
    A, B = 3 * a3, 2 * a2
    disc = jnp.sqrt(jnp.maximum(B * B - 4 * A * d0, 0.0))
    q = -0.5 * (B + jnp.where(B >= 0, disc, -disc))
    r1 = jnp.where(A != 0, q / jnp.where(A != 0, A, 1.0), 2.0)
    r2 = jnp.where(q != 0, d0 / jnp.where(q != 0, q, 1.0), 2.0)
    inside = lambda r: (r >= 0) & (r <= 1)
    return jnp.clip(jnp.where(inside(r1), r1, jnp.where(inside(r2), r2, 0.5)), 0.0, 1.0)


def _lanes(count, size: int):
    """Spread the roots of each row's intervals (``count`` (k, n): 0, 1 or 2 roots per interval) over
    ``size`` lanes in order: interval index, root slot in its interval, valid, overflow (k,). The
    running count is a product with a constant triangular matrix, as in :func:`._trig.compact`."""
    n = count.shape[-1]
    upto = count @ jnp.asarray(np.triu(np.ones((n, n))))                              # roots in intervals ≤ j
    k = np.arange(size, dtype=float)[None, :, None]
    sel = ((upto - count)[:, None, :] <= k) & (k < upto[:, None, :])                   # (k, size, n)
    j = jnp.sum(jnp.where(sel, jnp.arange(n), 0), -1)
    slot = (k[..., 0] - jnp.sum(jnp.where(sel, (upto - count)[:, None, :], 0.0), -1)).astype(jnp.int32)
    return j, slot, jnp.any(sel, -1), upto[:, -1] > size


def grid_roots(f, df, coefs, dth: float, P: int, K: int, n_steps: int = STEPS_ROOT):
    """Zeros of trig polynomials ``coefs`` (r, 2P+1) from their values ``f`` and slopes ``df`` (d/dt per interval,
    i.e. ``dth`` times d/dθ) on the grid θ_i = i·dth (r, n): at most ``K`` per row, in angle order.

    Per grid interval the cubic Hermite interpolant p(t) of the grid values and slopes decides: one zero where
    the values change sign; two where they do not but the slopes do and p's extremum has the other sign (a
    grazing pair, bracketed by that extremum; a pair whose exact value at the extremum does not confirm the
    bracket is dropped after the refinement). Each zero starts at the interpolant's root
    (:func:`._trig.hermite_root`) and is refined by safeguarded Newton on the exact polynomial
    (:func:`._trig.refine_roots`). Returns ``(roots, up, valid, overflow)``: the roots (r, K) in [0, 2π), whether
    the polynomial rises through each, which lanes hold a root, and whether some row had more than K zeros.
    The root search of the Jenkins element's stops (:func:`find_loop`), of the unilateral spring's contact angles
    and of the contact element's lift-off and re-contact angles."""
    roll = lambda a: jnp.roll(a, -1, axis=1)
    f0, f1, d0, d1 = f, roll(f), df, roll(df)                                          # (r, n) per interval
    a2, a3 = 3 * (f1 - f0) - 2 * d0 - d1, 2 * (f0 - f1) + d0 + d1
    tm = _cubic_extremum(d0, a2, a3)
    pm_est = f0 + tm * (d0 + tm * (a2 + tm * a3))
    pos0 = f0 > 0
    pair = (pos0 == (f1 > 0)) & (d0 * d1 < 0) & (pos0 != (pm_est > 0))
    single = pos0 != (f1 > 0)
    # lanes (interval, slot): slot 0 = the root in [0, t_m] of a pair or the single root, slot 1 = [t_m, 1]
    j, slot, has, over = _lanes(single.astype(float) + 2.0 * pair, K)                  # (r, K) in angle order
    take = lambda a, i: jnp.take_along_axis(a, i, axis=1)
    tj = take(tm, j)
    is_pair = take(pair, j)
    # the lane's bracket [t_lo, t_hi] ⊂ [0, 1] and p's values and slopes (d/dt) at its ends
    t_lo = jnp.where(is_pair & (slot == 1), tj, 0.0)
    t_hi = jnp.where(is_pair & (slot == 0), tj, 1.0)
    cubic = lambda t: take(f0, j) + t * (take(d0, j) + t * (take(a2, j) + t * take(a3, j)))
    slope = lambda t: take(d0, j) + t * (2 * take(a2, j) + 3 * t * take(a3, j))
    p_lo, p_hi = cubic(t_lo), cubic(t_hi)
    up = jnp.where(is_pair, jnp.where(slot == 0, ~take(pos0, j), take(pos0, j)), ~take(pos0, j))  # rises through it
    o = jnp.where(up, 1.0, -1.0)
    w = t_hi - t_lo
    t = hermite_root(o * p_lo, o * w * slope(t_lo), o * p_hi, o * w * slope(t_hi))
    lo = dth * (j + t_lo)
    roots, bracketed = refine_roots(o[..., None] * coefs[:, None, :], lo, dth * (j + t_hi), lo + t * w * dth,
                                    n_steps, P, has)
    has = has & (bracketed | ~is_pair)                  # single zeros: the grid's signs bracket them
    roots = materialize(jnp.where(roots >= 2 * np.pi, roots - 2 * np.pi, roots))
    return roots, up, has, jnp.any(over)


def find_loop(U, S, kd, P: int, n_grid: int) -> Loop:
    """The steady loop of a contact with full-layout u-coefficients ``U``, slip force ``S`` (2P+1,),
    stiffness ``kd`` (no gradients: call with ``stop_gradient``-ed inputs).

    Written as a few elementwise stages (a lane per root) and small reductions, without loops.
    """
    n, K = int(n_grid), 2 * P                     # a degree-P trig polynomial has at most 2P zeros
    C = 2 * K
    dth = 2 * np.pi / n
    h, s = full_layout(P)
    Dm = dmat(P)
    Pg = phi(dth * np.arange(n), h, s)
    rows = [Pg]
    for _ in range(2):
        rows.append(rows[-1] @ Dm)
    grid = jnp.asarray(np.concatenate(rows)) @ jnp.stack([U, S], 1)                  # (3n, 2): u, S and 2 derivatives
    d = [grid[k * n:(k + 1) * n].T for k in range(3)]
    u_g, S_g = d[0]
    tol = REL_TOL * (kd * jnp.max(jnp.abs(u_g)) + jnp.max(jnp.abs(S_g)))
    sgn = np.array([1.0, -1.0])[:, None]
    # g± = k_d u' ∓ S' (rows) and their derivative on the grid, and as trig polynomials
    G = [kd * d[k][0][None] - sgn * d[k][1][None] for k in (1, 2)]                   # 2 × (2, n)
    cg = kd * (Dm @ U)[None] - sgn * (Dm @ S)[None]                                   # (2, n_full)

    # roots of g±, bracketed per grid interval by the cubic Hermite interpolant of the grid values and slopes
    # and refined on the exact polynomials (:func:`grid_roots`)
    roots, up, has, over = grid_roots(G[0], dth * G[1], cg, dth, P, K, STEPS_ROOT)
    take = lambda a, i: jnp.take_along_axis(a, i, axis=1)
    # + stops: g+ falls; minima of f+: g+ rises; − stops: g− rises; maxima of f−: g− falls
    stop_piece = jnp.where(sgn > 0, ~up, up)
    r_stop = roots.reshape(-1)
    v_stop = (has & stop_piece).reshape(-1)
    r_crit, v_crit = roots, has & ~stop_piece                                          # (2, K): before slip+ / slip−
    dirc = jnp.concatenate([jnp.ones(K), -jnp.ones(K)])
    us = trig_eval(jnp.stack([U, S])[:, None, :], r_stop[None, :], P)[0]
    ys = materialize(us[0] - dirc * us[1] / kd)

    # on the loop: going back from stop c (direction d), the other bound (u ± S/k_d) passes y_c
    # (a stop of direction −d beyond y_c) before the own bound passes it (a stop of direction d
    # beyond or at y_c); the module notes derive it
    back = _rel(r_stop[None, :], r_stop[:, None])                                     # (C, C): from c back to c'
    same = dirc[None, :] == dirc[:, None]
    beyond = dirc[:, None] * (ys[:, None] - ys[None, :])                              # > 0: c' on the far side
    A = v_stop[None, :] & ~same & (beyond > tol)
    B = v_stop[None, :] & same & (beyond < tol)
    on_all = v_stop & (jnp.min(jnp.where(A, back, jnp.inf), 1) < jnp.min(jnp.where(B, back, jnp.inf), 1))
    full_stick = ~jnp.any(on_all)

    # compact the loop's stops (at most P of each direction) into L = 2P lanes
    L = 2 * P
    sel = compact(on_all[None], L)
    pick = (sel[0][0][:, None] == jnp.arange(C)[None, :]) & sel[1][0][:, None]        # (L, C) one-hot
    on = sel[1][0]
    th = jnp.sum(jnp.where(pick, r_stop[None], 0.0), 1)
    d_l, ys_l = jnp.sum(jnp.where(pick, dirc[None], 0.0), 1), jnp.sum(jnp.where(pick, ys[None], 0.0), 1)
    th, d_l, ys_l = materialize((th, d_l, ys_l))

    # each loop stop's successor: the next loop stop (angle τ, direction d', slider y'); the slip
    # towards it starts after the last critical point of d'·f before it (or θ_c)
    fwd = jnp.where(on[None, :], _rel(th[:, None], th[None, :]), jnp.inf)             # (L, L) from c forward to c'
    span = jnp.min(fwd, 1)
    succ = (fwd == span[:, None]) & on[None, :]
    slip_dir = jnp.sum(jnp.where(succ, d_l[None, :], 0.0), 1)
    ys_next = jnp.sum(jnp.where(succ, ys_l[None, :], 0.0), 1)
    rc = _rel(th[:, None, None], r_crit[None, :, :])                                  # (L, 2, K)
    low = jnp.max(jnp.where(v_crit[None] & (rc < span[:, None, None]), rc, 0.0), 2)
    low = jnp.where(slip_dir > 0, low[:, 0], low[:, 1])
    span = jnp.where(on, span, low + 1.0)

    # slip starts: roots of f = d'·k_d(u − y_c) − S on [θ_c + low, θ_c + span] (L lanes), where f
    # rises monotonically; the slope vanishes at the upper end (a stop) and at a critical lower end.
    # Bracketed by the window's last grid point with f ≤ 0 and its first with f > 0 (or the ends).
    sd = jnp.where(on, slip_dir, 1.0)[:, None]
    coef_s = (sd * kd * U[None, :] - S[None, :]).at[:, 0].add(-sd[:, 0] * kd * ys_l)
    lo, hi = th + low, th + span
    f_lo, df_lo = trig_eval(coef_s, lo, P)
    f_hi = sd[:, 0] * kd * (ys_next - ys_l)
    f_g = sd * kd * (u_g[None, :] - ys_l[:, None]) - S_g[None, :]                        # (L, n)
    df_g = jnp.where(sd > 0, G[0][0][None, :], -G[0][1][None, :])
    rel = jnp.mod(dth * jnp.arange(n)[None, :] - lo[:, None], 2 * np.pi)
    inside = rel < (hi - lo)[:, None]
    r_a = jnp.where(inside & (f_g <= 0), rel, -1.0)
    r_b = jnp.where(inside & (f_g > 0), rel, jnp.inf)
    i_a, i_b = jnp.argmax(r_a, 1)[:, None], jnp.argmin(r_b, 1)[:, None]
    grid_a, grid_b = take(r_a, i_a)[:, 0] >= 0, jnp.isfinite(take(r_b, i_b)[:, 0])
    a = jnp.where(grid_a, lo + take(r_a, i_a)[:, 0], lo)
    b = jnp.where(grid_b, lo + take(r_b, i_b)[:, 0], hi)
    fa = jnp.where(grid_a, take(f_g, i_a)[:, 0], f_lo)
    da = jnp.where(grid_a, take(df_g, i_a)[:, 0], jnp.where(low > 0, 0.0, jnp.maximum(df_lo, 0.0)))
    fb = jnp.where(grid_b, take(f_g, i_b)[:, 0], f_hi)
    db = jnp.where(grid_b, take(df_g, i_b)[:, 0], 0.0)
    t0 = hermite_root(fa, da * (b - a), fb, db * (b - a))
    sigma = materialize(refine_roots(coef_s, a, b, a + t0 * (b - a), STEPS_SLIP, P, on)[0])
    consistent = ~on | ((f_lo <= tol) & (f_hi >= -tol))

    # full stick: the admissible slider range [max(u − S/kd), min(u + S/kd)] ends at extreme stops
    i_hi = jnp.argmax(jnp.where(v_stop & (dirc > 0), ys, -jnp.inf))
    i_lo = jnp.argmin(jnp.where(v_stop & (dirc < 0), ys, jnp.inf))
    has_ends = jnp.any(v_stop & (dirc > 0)) & jnp.any(v_stop & (dirc < 0))
    overflow = jnp.any(over) | ~jnp.all(consistent) | sel[2][0]
    return Loop(theta=th, direction=d_l, sigma=sigma, tau=hi, slip_dir=slip_dir, on=on, full_stick=full_stick,
                range_ends=jnp.stack([r_stop[i_hi], r_stop[i_lo]]), has_stops=has_ends, overflow=overflow,
                separated=jnp.min(S_g) <= 0)
