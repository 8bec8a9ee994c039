r"""The Numba kernel of the 2-D friction contact's exact coefficients (:mod:`hbjax.elements.contact2d`): its
transition angles (lift-off, re-contact, stick → slip±, slip± → stick) and the closed form's matrices, as scalar
loops, with the typed-FFI handler that XLA calls (:mod:`._contact_ffi`). Imported only on first use, compiled
once per machine into Numba's on-disk cache.

One contact: the tangential displacement u(θ) and the normal gap function v(θ) = n₀ + k_n u_n(θ) as full-layout
trig polynomials, k_t, μ; slip limit S = μ max(v, 0).

* **v > 0 throughout** (no lift-off): the law is the Jenkins element with the slip force S = μv, so its loop and
  matrices are the Jenkins kernel's (:func:`._loop_kernel.search`, :func:`._loop_kernel.closed_form`).
* **v changes sign**: the closed intervals [a, b] run from a re-contact (an up-crossing of v) to the next lift-off
  (down-crossing). An open interval resets the slider (y = u), so each closed interval is a forward march from a
  known state, with no periodicity condition: at re-contact the slider sits at y = u(a) with both bounds
  u ∓ S/k_t equal to it (a stop of no direction). From a stop (angle θ_c, slider y_c) the next slip± ends at the
  first ± stop c' ahead with ±(y_{c'} − y_c) > 0 (± stops: where g± = k_t u' ∓ S' falls/rises through zero, slider
  y = u ∓ S/k_t there, as in :mod:`._loop`) or at the lift-off b (where u ∓ S/k_t = u(b), so b is a stop of both
  directions, taken where ±(u(b) − y_c) > 0); it starts on the monotone rise of f± = ±k_t(u − y_c) − S from the
  last critical point of that bound before c' (a rise of g+ / fall of g−, or θ_c itself), and the earlier of the
  two starts wins (the Jenkins element's argument, :mod:`._loop`, with the interval's end as an extra stop). At
  re-contact f±(a) = 0 with slope ±g±(a): the contact slips at once where k_t|u'(a)| > S'(a), else sticks.
  The march ends at b: S → 0 there, so the slip that reaches b leaves T → 0 continuously.

**Matrices.** Given the angles, T is linear in (U, S, the stops' levels): stick arcs [θ_c, σ] carry
T = k_t(u − u(θ_c)) + d_c S(θ_c) (d_c = ±1 after a stop, 0 after re-contact), slip arcs [σ, τ] carry T = ±S, open
arcs T = 0, so c_T = k_t A U + B S with the product-to-sum integrals of the Jenkins kernel. T is continuous at every
event and y' = 0 at the stops, so the angles drop out of the first derivative, except the re-contact angle a,
whose stick level y = u(a) moves with it: by the implicit function theorem ȧ = −v̇(a)/v'(a), so
δc_T ∋ k_t ν G_a (u'(a)/v'(a)) φ(a)·δV (G_a = ∫ φ_k over the stick arc after a): the matrix E. The normal force's
coefficients are N_c = Q V with Q = ν Σ ∫_a^b φ_k φ_p (its angles drop out: N is continuous where v = 0).
"""

from __future__ import annotations

import math

import numpy as np
from numba import carray, cfunc, njit, types

from ..._native._ffi import buffer, frame, ptr
from ._loop import STEPS_SLIP
from ._loop_kernel import (bounds_on_grid, closed_form, grid_table, hermite_root, integrals, layout, multiples,
                           inputs, on_grid, product_row, refine, rel_angle, roots, search, trig)

_TWO_PI = 2 * np.pi

_jit = njit(cache=True, fastmath=False, error_model="numpy")


@_jit
def _intervals(V, n, P):
    """The closed intervals of v > 0: (starts a (P,), ends b > a (P,), count, v > 0 everywhere, failed)."""
    m = V.shape[0]
    K = 2 * P
    cg, sg = grid_table(n)
    v, dv, d2v, ch, sh = np.empty(n), np.empty(n), np.empty(n), np.empty(n), np.empty(n)
    on_grid(V, P, cg, sg, ch, sh, v, dv, d2v)
    g, gd, cgr = np.empty((2, n)), np.empty((2, n)), np.empty((2, m))
    for i in range(n):
        g[0, i], g[1, i], gd[0, i], gd[1, i] = v[i], v[i], dv[i], dv[i]
    for p in range(m):
        cgr[0, p], cgr[1, p] = V[p], V[p]
    # row 0 of the search: down-crossings are its "stops", up-crossings its "critical points", in angle order
    r_dn, v_dn, r_up, v_up, over = roots(g, gd, cgr, True, n, K, P)
    ang, up = np.empty(K), np.empty(K, dtype=np.bool_)
    nz = 0
    for k in range(K):
        if v_dn[k]:
            ang[nz], up[nz] = r_dn[k], False
            nz += 1
        elif v_up[0, k]:
            ang[nz], up[nz] = r_up[0, k], True
            nz += 1
    a, b = np.zeros(P), np.zeros(P)
    count, failed = 0, over
    for k in range(nz):
        nxt = k + 1 if k + 1 < nz else 0
        if up[k] == up[nxt]:                               # zeros must alternate in sign
            failed = True
        if up[k] and count < P:
            a[count], b[count] = ang[k], ang[k] + rel_angle(ang[k], ang[nxt])
            count += 1
    return a, b, count, nz == 0 and v[0] > 0, failed


@_jit
def _slip_start(cs, lo_w, hi_w, d_lo, f_hi, d_hi, s, kt, y_c, u_g, S_g, g, P):
    """The rising zero of f = s k_t(u − y_c) − S (coefficients ``cs``) in its monotone window [lo_w, hi_w]
    (f ≤ 0 at lo_w with slope ``d_lo``, f = ``f_hi`` > 0 at hi_w with slope ``d_hi``), bracketed by the grid points
    inside the window where f changes sign, started at the Hermite cubic's root and refined by safeguarded
    Newton (the Jenkins kernel's slip starts)."""
    n = u_g.shape[0]
    dth = _TWO_PI / n
    a, fa, da = lo_w, trig(cs, lo_w, P)[0], max(d_lo, 0.0)
    b, fb, db = hi_w, f_hi, max(d_hi, 0.0)
    i0 = int(math.ceil(lo_w / dth - 1e-12))
    for k in range(n + 1):
        t = dth * (i0 + k)
        if t >= hi_w:
            break
        if t <= lo_w:
            continue
        i = (i0 + k) % n
        fg = s * kt * (u_g[i] - y_c) - S_g[i]
        dg = g[0, i] if s > 0 else -g[1, i]
        if fg <= 0:
            a, fa, da = t, fg, max(dg, 0.0)
        else:
            b, fb, db = t, fg, max(dg, 0.0)
            break
    w = b - a
    t0 = hermite_root(fa, da * w, fb, db * w)
    return refine(cs, 1.0, 0.0, a, b, a + t0 * w, STEPS_SLIP, P)[0]


@_jit
def _next_slip(U, S, kt, th_c, y_c, fresh, b, u_b, stops, crit, tol, grid, cs, P):
    """From a stop at ``th_c`` with slider ``y_c`` in a closed interval ending at ``b`` (u(b) = ``u_b``): the slip
    that follows, (σ, τ, direction, slider at τ, τ is b), or direction 0 if the contact sticks until b;
    ``fresh``: the stop is a re-contact (f± = 0 there, so a positive slope slips at once).
    ``stops``: (angle, direction, level, valid) rows of the ± stops; ``crit``: (angle, direction, valid) rows of
    the critical points; ``grid``: (u, S, g±) on the grid."""
    m = U.shape[0]
    u_g, S_g, g = grid
    best = (np.inf, 0.0, 0.0, 0.0, False)
    for s in (1.0, -1.0):
        tau, y_next, at_end = np.inf, 0.0, False
        if s * (u_b - y_c) > tol:
            tau, y_next, at_end = b, u_b, True
        for k in range(stops.shape[0]):
            if stops[k, 3] > 0.5 and stops[k, 1] == s and s * (stops[k, 2] - y_c) > tol:
                t = th_c + rel_angle(th_c, stops[k, 0])
                if t < tau and t < b:
                    tau, y_next, at_end = t, stops[k, 2], False
        if tau == np.inf:
            continue
        low, crit_low = th_c, False
        for k in range(crit.shape[0]):
            if crit[k, 2] > 0.5 and crit[k, 1] == s:
                t = th_c + rel_angle(th_c, crit[k, 0])
                if low < t < tau:
                    low, crit_low = t, True
        for p in range(m):
            cs[p] = s * kt * U[p] - S[p]
        cs[0] -= s * kt * y_c
        d_lo = 0.0 if crit_low else trig(cs, low, P)[1]
        d_hi = trig(cs, tau, P)[1] if at_end else 0.0
        f_hi = s * kt * (y_next - y_c)                      # at a stop and at b alike
        if fresh and not crit_low and d_lo > 0:
            sigma = low                                     # re-contact with k_t|u'| > S': slips at once
        else:
            sigma = _slip_start(cs, low, tau, d_lo, f_hi, d_hi, s, kt, y_c, u_g, S_g, g, P)
        if sigma < best[0]:
            best = (sigma, tau, s, y_next, at_end)
    return best


@_jit
def _march(U, V, S, kt, n, a, b, count, P, stick, slip):
    """The events of every closed interval [a_i, b_i] into ``stick`` rows (θ₀, θ₁, source angle, its direction,
    u'(a)/v'(a) after a re-contact else 0) and ``slip`` rows (σ, τ, direction); returns their counts and whether
    the march failed (a bound with too many zeros, too many events)."""
    K = 2 * P
    _, u_g, S_g, g, gd, cgr, tol, _ = bounds_on_grid(U, S, kt, n)
    r_stop, v_stop, r_crit, v_crit, failed = roots(g, gd, cgr, False, n, K, P)
    stops, crit = np.zeros((2 * K, 4)), np.zeros((2 * K, 3))
    for c in range(2 * K):
        d = 1.0 if c < K else -1.0
        stops[c, 0], stops[c, 1], stops[c, 3] = r_stop[c], d, 1.0 if v_stop[c] else 0.0
        if v_stop[c]:
            stops[c, 2] = trig(U, r_stop[c], P)[0] - d * trig(S, r_stop[c], P)[0] / kt
        r, k = (0, c) if c < K else (1, c - K)
        crit[c, 0], crit[c, 1], crit[c, 2] = r_crit[r, k], d, 1.0 if v_crit[r, k] else 0.0
    cs = np.empty(U.shape[0])
    n_st, n_sl = 0, 0
    for i in range(count):
        th_c, d_c, fresh = a[i], 0.0, True
        u_a, du_a = trig(U, a[i], P)
        y_c = u_a
        u_b = trig(U, b[i], P)[0]
        for _ in range(2 * K + 2):
            sigma, tau, s, y_next, at_end = _next_slip(U, S, kt, th_c, y_c, fresh, b[i], u_b, stops, crit, tol,
                                                       (u_g, S_g, g), cs, P)
            if n_st >= stick.shape[0] or n_sl >= slip.shape[0]:
                return n_st, n_sl, True
            end = b[i] if s == 0 else sigma
            stick[n_st, 0], stick[n_st, 1], stick[n_st, 2], stick[n_st, 3] = th_c, end, th_c, d_c
            stick[n_st, 4] = du_a / trig(V, a[i], P)[1] if fresh else 0.0
            n_st += 1
            if s == 0:
                break
            slip[n_sl, 0], slip[n_sl, 1], slip[n_sl, 2] = sigma, tau, s
            n_sl += 1
            if at_end:
                break
            th_c, y_c, d_c, fresh = tau, y_next, s, False
        else:
            failed = True
    return n_st, n_sl, failed


@_jit
def _arc_moments(arcs, count, col0, col1, wcol, M, DS, DC):
    """Σ_j w_j (sin mθ₁ − sin mθ₀), Σ_j w_j (cos mθ₁ − cos mθ₀) (m ≤ M) into DS, DC over the rows of ``arcs``
    ([θ₀, θ₁] in columns col0, col1, weight in column wcol, or 1 if wcol < 0), and Σ_j w_j (θ₁ − θ₀)."""
    c0, s0, c1, s1 = np.empty(M + 1), np.empty(M + 1), np.empty(M + 1), np.empty(M + 1)
    DT = 0.0
    for j in range(count):
        w = 1.0 if wcol < 0 else arcs[j, wcol]
        multiples(arcs[j, col0], M, c0, s0)
        multiples(arcs[j, col1], M, c1, s1)
        for k in range(M + 1):
            DS[k] += w * (s1[k] - s0[k])
            DC[k] += w * (c1[k] - c0[k])
        DT += w * (arcs[j, col1] - arcs[j, col0])
    return DT


@_jit
def _liftoff_matrices(U, V, S, kt, n, a, b, count, P, rows, out, friction):
    """A, B, E, Q (``out`` (4, n_rows, 2P+1), zeros on entry; module notes) of a contact that opens; A, B, E stay
    zero without ``friction`` (μ = 0); False if the march failed."""
    nr, nf = rows.shape[0], 2 * P + 1
    L = 4 * P + 2 * P + 4
    stick, slip = np.zeros((L, 5)), np.zeros((L, 3))
    n_st, n_sl = 0, 0
    if friction:
        n_st, n_sl, failed = _march(U, V, S, kt, n, a, b, count, P, stick, slip)
        if failed:
            return False
    hmax = 0
    for r in range(nr):
        hmax = max(hmax, int(rows[r, 0]))
    M = hmax + P
    z = lambda: np.zeros(M + 1)  # noqa: E731
    DSt, DCt, DSs, DCs, DSq, DCq = z(), z(), z(), z(), z(), z()
    DTt = _arc_moments(stick, n_st, 0, 1, -1, M, DSt, DCt)
    DTs = _arc_moments(slip, n_sl, 0, 1, 2, M, DSs, DCs)
    ab = np.empty((count, 2))
    for i in range(count):
        ab[i, 0], ab[i, 1] = a[i], b[i]
    DTq = _arc_moments(ab, count, 0, 1, -1, M, DSq, DCq)
    Ict, Ist = integrals(DSt, DCt, DTt, M)
    Ics, Iss = integrals(DSs, DCs, DTs, M)
    Icq, Isq = integrals(DSq, DCq, DTq, M)
    c0, s0, c1, s1 = np.empty(M + 1), np.empty(M + 1), np.empty(M + 1), np.empty(M + 1)
    G, Phi = np.zeros((n_st, nr)), np.zeros((n_st, nf))
    for j in range(n_st):
        multiples(stick[j, 0], M, c0, s0)
        multiples(stick[j, 1], M, c1, s1)
        for r in range(nr):                                  # ∫ φ_r over this stick arc
            hk = int(rows[r, 0])
            if hk == 0:
                G[j, r] = stick[j, 1] - stick[j, 0]
            elif rows[r, 1] > 0.5:
                G[j, r] = (c0[hk] - c1[hk]) / hk
            else:
                G[j, r] = (s1[hk] - s0[hk]) / hk
        layout(stick[j, 2], P, Phi[j])
    ga, gb, ge, zero = np.empty(nf), np.empty(nf), np.empty(nf), np.zeros(nf)
    for r in range(nr):
        ga[:], gb[:], ge[:] = 0.0, 0.0, 0.0
        for j in range(n_st):
            w = G[j, r]
            for p in range(nf):
                ga[p] += w * Phi[j, p]
                gb[p] += w * stick[j, 3] * Phi[j, p]
                ge[p] += w * stick[j, 4] * Phi[j, p]
        hk, sk = int(rows[r, 0]), rows[r, 1] > 0.5
        norm = 1.0 / (2 * np.pi) if hk == 0 else 1.0 / np.pi
        product_row(hk, sk, P, Ict, Ist, norm, -norm, ga, out[0, r])
        product_row(hk, sk, P, Ics, Iss, norm, norm, gb, out[1, r])
        product_row(hk, sk, P, Icq, Isq, norm, 0.0, zero, out[3, r])
        for p in range(nf):
            out[2, r, p] = kt * norm * ge[p]
    return True


@_jit
def contact_one(U, V, kt, mu, n, rows, out):
    """The matrices A, B, E, Q of one contact into ``out`` (4, n_rows, 2P+1) (module notes); returns the failure
    flag (1.0: the search failed, the matrices are NaN)."""
    m = U.shape[0]
    P = (m - 1) // 2
    nr = rows.shape[0]
    out[:] = 0.0
    a, b, count, closed, failed = _intervals(V, n, P)
    if failed:
        out[:] = np.nan
        return 1.0
    S = np.empty(m)
    for p in range(m):
        S[p] = mu * V[p]
    if closed:                                              # Q: the identity on the basis rows
        for r in range(nr):
            hk = int(rows[r, 0])
            out[3, r, 0 if hk == 0 else 2 * hk - 1 + int(rows[r, 1] > 0.5)] = 1.0
        if mu > 0:
            L = 2 * P
            lp = np.empty(6 * L + 6)
            search(U, S, kt, n, lp)
            closed_form(lp, P, kt, rows, out[0:2])
            if lp[6 * L + 4] > 0.5 or lp[6 * L + 5] > 0.5:
                out[:] = np.nan
                return 1.0
        return 0.0
    if count == 0:                                          # open throughout
        return 0.0
    if not _liftoff_matrices(U, V, S, kt, n, a, b, count, P, rows, out, mu > 0):
        out[:] = np.nan
        return 1.0
    return 0.0


@_jit
def contact_batch(U, V, par, rows, out, flags):
    """:func:`contact_one` over a batch: U, V (B, 2P+1), par (B, 3) = (k_t, μ, n_grid), rows (B, n_rows, 2),
    out (B, 4, n_rows, 2P+1), flags (B,)."""
    for k in range(U.shape[0]):
        flags[k] = contact_one(U[k], V[k], par[k, 0], par[k, 1], int(par[k, 2]), rows[k], out[k])


@cfunc(types.voidptr(types.voidptr), cache=True)
def contact_handler(call_frame):
    run, args, rets = frame(call_frame, 4, 2)
    if not run:
        return ptr(0)
    U, V, par, rows = inputs(args)
    batch, m = U.shape
    nr = rows.shape[1]
    out = carray(ptr(buffer(rets[0])[0]), (batch, 4, nr, m), np.float64)
    flags = carray(ptr(buffer(rets[1])[0]), (batch,), np.float64)
    contact_batch(U, V, par, rows, out, flags)
    return ptr(0)
