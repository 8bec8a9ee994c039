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
are critical points, so a smoothstep start and a few Newton steps converge. Likewise slip− with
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

**Brackets.** The zeros of :math:`g_\pm` are bracketed on ``n_grid`` equal intervals per period
(no root-count bound can certify a coarser grid: two zeros closer than the spacing, a grazing stop,
are missed, as by any sampled search; the default ``16·P`` intervals resolve the thesis's loops)
and refined by safeguarded Newton on the exact polynomial (:func:`._trig.refine_roots`). Every
angle enters the coefficients only to second order (T is continuous at every event and the
slider velocity vanishes at stops), so round-off accuracy needs few steps.

Failures (more sign changes of g±' on the grid than a degree-P polynomial can have, more than 2P loop
stops, or a loop that does not close over 2π) set ``overflow``.
"""

from __future__ import annotations

from typing import NamedTuple

import jax
import jax.numpy as jnp
import numpy as np

from ._trig import compact, dmat, full_layout, hermite_root, materialize, phi, refine_roots, trig_eval

__all__ = ["Loop", "find_loop"]

# safeguarded Newton steps after the Hermite start. Newton usually converges in 3-5, but a step that would
# leave the bracket bisects, and on the sigmoid rises of long brackets (a slip start up to 2π after its stop)
# that can repeat: the counts bound the worst case, bisection to ~1e-9 of the bracket (the angles enter the
# coefficients to second order). With 7 steps a slip start 2.4 rad into its bracket was 0.04 rad off (a
# coefficient error of 1e-4; tests/test_engine.py's random Griffin lane 19 near ω = 0.284).
_STEPS_GRID = 12   # extrema of g± in a grid interval (width 2π/n_grid)
_STEPS_ROOT = 30   # roots of g± between extrema
_STEPS_SLIP = 30   # slip starts
_EPS = 1e-9        # angles closer than this count as equal when ordering stops
_REL_TOL = 1e-13   # relative tolerance on slider positions (grazing re-touches are not slips)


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
    d = b - a - _EPS
    return d - 2 * np.pi * jnp.floor(d / (2 * np.pi)) + _EPS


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
    for _ in range(3):
        rows.append(rows[-1] @ Dm)
    grid = jnp.asarray(np.concatenate(rows)) @ jnp.stack([U, S], 1)                  # (4n, 2): u, S and 3 derivatives
    d = [grid[k * n:(k + 1) * n].T for k in range(4)]
    u_g, S_g = d[0]
    tol = _REL_TOL * (kd * jnp.max(jnp.abs(u_g)) + jnp.max(jnp.abs(S_g)))
    sgn = np.array([1.0, -1.0])[:, None]
    # g± = k_d u' ∓ S' (rows) and their first two derivatives on the grid, and as trig polynomials
    G = [kd * d[k][0][None] - sgn * d[k][1][None] for k in (1, 2, 3)]                # 3 × (2, n)
    cg = kd * (Dm @ U)[None] - sgn * (Dm @ S)[None]                                   # (2, n_full)

    # extrema of g±: sign changes of g' on the grid (in order), refined as roots of ±g'
    rise = G[1] > 0
    change = rise != jnp.roll(rise, -1, axis=1)
    idx, val, over = compact(change, K)                                                # (2, K) in grid order
    nxt = (idx + 1) % n
    take = lambda a, i: jnp.take_along_axis(a, i, axis=1)
    orient = jnp.where(take(rise, nxt), 1.0, -1.0)
    t = hermite_root(orient * take(G[1], idx), orient * dth * take(G[2], idx),
                     orient * take(G[1], nxt), orient * dth * take(G[2], nxt))
    a = dth * idx
    ext = refine_roots(orient[..., None] * (cg @ Dm.T)[:, None, :], a, a + dth, a + t * dth, _STEPS_GRID, P)
    ext = materialize(jnp.where(val, ext, 0.0))
    g_ext = trig_eval(cg[:, None, :], ext, P)[0]                               # (2, K)

    # g± is monotone between consecutive extrema: each such piece holds at most one root, in a
    # bracket with zero slope at both ends (classes: g+ > 0 / ≤ 0, g− < 0 / ≥ 0, so that the
    # + stops and the minima of f+ alternate, and the − stops and the maxima of f−)
    cnt = jnp.sum(val, axis=1, keepdims=True)
    k = jnp.arange(K)[None, :]
    j = jnp.where(k + 1 < cnt, k + 1, 0)
    e1 = take(ext, j) + jnp.where(k + 1 < cnt, 0.0, 2 * np.pi)
    g0, g1 = g_ext, take(g_ext, j)
    cls0 = jnp.where(sgn > 0, g0 > 0, g0 < 0)
    cls1 = jnp.where(sgn > 0, g1 > 0, g1 < 0)
    has = val & (cls0 != cls1)
    up = g1 > g0                                                                       # rising piece
    o = jnp.where(up, 1.0, -1.0)
    t = hermite_root(o * g0, 0.0 * g0, o * g1, 0.0 * g1)
    roots = refine_roots(o[..., None] * cg[:, None, :], ext, e1, ext + t * (e1 - ext), _STEPS_ROOT, P)
    roots = materialize(jnp.where(roots >= 2 * np.pi, roots - 2 * np.pi, roots))
    # + stops: g+ falls; minima of f+: g+ rises; − stops: g− rises; maxima of f−: g− falls
    stop_piece = jnp.where(sgn > 0, ~up, up)
    r_stop = roots.reshape(-1)
    v_stop = (has & stop_piece).reshape(-1)
    r_crit, v_crit = roots, has & ~stop_piece                                          # (2, K): before slip+ / slip−
    over = jnp.any(over)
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

    # slip starts: roots of d'·k_d(u − y_c) − S on [θ_c + low, θ_c + span] (L lanes); the slope
    # vanishes at the upper end (a stop) and at a critical lower end
    sd = jnp.where(on, slip_dir, 1.0)[:, None]
    coef_s = (sd * kd * U[None, :] - S[None, :]).at[:, 0].add(-sd[:, 0] * kd * ys_l)
    lo, hi = th + low, th + span
    f_lo, df_lo = trig_eval(coef_s, lo, P)
    f_hi = sd[:, 0] * kd * (ys_next - ys_l)
    d_lo = jnp.where(low > 0, 0.0, df_lo) * (hi - lo)
    t0 = hermite_root(f_lo, jnp.maximum(d_lo, 0.0), f_hi, jnp.zeros_like(f_hi))
    sigma = materialize(refine_roots(coef_s, lo, hi, lo + t0 * (hi - lo), _STEPS_SLIP, P))
    consistent = ~on | ((f_lo <= tol) & (f_hi >= -tol))

    # full stick: the admissible slider range [max(u − S/kd), min(u + S/kd)] ends at extreme stops
    i_hi = jnp.argmax(jnp.where(v_stop & (dirc > 0), ys, -jnp.inf))
    i_lo = jnp.argmin(jnp.where(v_stop & (dirc < 0), ys, jnp.inf))
    has_ends = jnp.any(v_stop & (dirc > 0)) & jnp.any(v_stop & (dirc < 0))
    overflow = jnp.any(over) | ~jnp.all(consistent) | sel[2][0]
    return Loop(theta=th, direction=d_l, sigma=sigma, tau=hi, slip_dir=slip_dir, on=on, full_stick=full_stick,
                range_ends=jnp.stack([r_stop[i_hi], r_stop[i_lo]]), has_stops=has_ends, overflow=overflow,
                separated=jnp.min(S_g) <= 0)
