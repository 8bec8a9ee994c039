r"""The Numba kernel behind :mod:`._loop_ffi`: the Jenkins loop search of :func:`._loop.find_loop` and the
closed form's matrices of :func:`.jenkins._loop_coefficients` as scalar loops, and the typed-FFI handler that XLA
calls. Imported only on first use (importing Numba takes ~0.5 s); compiled once per machine into Numba's on-disk
cache (``__pycache__``; ~10 s the first time, ~0.6 s to load after)."""

from __future__ import annotations

import math

import numpy as np
from numba import carray, cfunc, njit, types

from ..._native._ffi import buffer as _buffer
from ..._native._ffi import frame as _frame
from ..._native._ffi import ptr as _ptr
from ._loop import EPS, REL_TOL, STEPS_ROOT, STEPS_SLIP

_TWO_PI = 2 * np.pi

_jit = njit(cache=True, fastmath=False, error_model="numpy")

@_jit
def _trig(c, x, P):
    """Value and d/dθ of the full-layout trig polynomial ``c`` at ``x`` (angle-addition recurrence)."""
    c1, s1 = math.cos(x), math.sin(x)
    ch, sh = c1, s1
    v, d = c[0], 0.0
    for h in range(1, P + 1):
        a, b = c[2 * h - 1], c[2 * h]
        v += a * ch + b * sh
        d += h * (b * ch - a * sh)
        ch, sh = ch * c1 - sh * s1, sh * c1 + ch * s1
    return v, d

@_jit
def _on_grid(C, P, cg, sg, ch, sh, v, dv, d2v):
    """v, v', v'' of the full-layout trig polynomial ``C`` at the grid angles θ_i (cos, sin θ_i = cg, sg), one
    harmonic at a time: cos hθ_i, sin hθ_i by angle addition (ch, sh: work arrays), so the loop over i vectorises."""
    n = cg.shape[0]
    for i in range(n):
        v[i], dv[i], d2v[i] = C[0], 0.0, 0.0
        ch[i], sh[i] = cg[i], sg[i]
    for h in range(1, P + 1):
        a, b = C[2 * h - 1], C[2 * h]
        for i in range(n):
            c, s = ch[i], sh[i]
            p, q = a * c + b * s, b * c - a * s           # (a cos + b sin)' = h(b cos − a sin), '' = −h² (...)
            v[i] += p
            dv[i] += h * q
            d2v[i] -= h * h * p
            ch[i], sh[i] = c * cg[i] - s * sg[i], s * cg[i] + c * sg[i]


@_jit
def _rel(a, b):
    """Angle from a to b, in (ε, 2π + ε] (as ``_loop._rel``)."""
    d = b - a - EPS
    return d - _TWO_PI * math.floor(d / _TWO_PI) + EPS

@_jit
def _cubic_extremum(d0, a2, a3):
    A, B = 3 * a3, 2 * a2
    disc = math.sqrt(max(B * B - 4 * A * d0, 0.0))
    q = -0.5 * (B + (disc if B >= 0 else -disc))
    r1 = q / A if A != 0 else 2.0
    r2 = d0 / q if q != 0 else 2.0
    if 0.0 <= r1 <= 1.0:
        r = r1
    elif 0.0 <= r2 <= 1.0:
        r = r2
    else:
        r = 0.5
    return min(max(r, 0.0), 1.0)

@_jit
def _quad_root(f, d, c):
    disc = max(d * d - 4 * c * f, 0.0)
    den = d + math.sqrt(disc)
    return -2 * f / den if den > 0 else 0.5

@_jit
def _hermite_root(f0, d0, f1, d1):
    """As ``_trig.hermite_root`` (4 safeguarded Newton steps on the cubic)."""
    a2 = 3 * (f1 - f0) - 2 * d0 - d1
    a3 = 2 * (f0 - f1) + d0 + d1
    c1 = a2 + 3 * a3
    t = _quad_root(f0, d0, a2) if -f0 <= f1 else 1.0 - _quad_root(-f1, d1, -c1)
    t = min(max(t, 0.0), 1.0)
    lo, hi = 0.0, 1.0
    for _ in range(4):
        p = f0 + t * (d0 + t * (a2 + t * a3))
        dp = d0 + t * (2 * a2 + 3 * t * a3)
        if p <= 0:
            lo = t
        else:
            hi = t
        tn = t - p / (dp if dp > 0 else 1.0)
        t = tn if (dp > 0 and lo <= tn <= hi) else 0.5 * (lo + hi)
    return t

@_jit
def _refine(c, sign, const, lo, hi, x, n_steps, P):
    """Safeguarded Newton on ``sign·c(θ) + const`` rising through 0 in [lo, hi] (as
    ``_trig.refine_roots`` for one lane: two steps, then until a step settles). Returns
    (root, bracket valid)."""
    g_lo = sign * _trig(c, lo, P)[0] + const
    g_hi = sign * _trig(c, hi, P)[0] + const
    valid = (g_lo <= 0) and (g_hi > 0)
    for i in range(n_steps):
        g, dg = _trig(c, x, P)
        g, dg = sign * g + const, sign * dg
        if g <= 0:
            lo = x
        else:
            hi = x
        xn = x - g / (1.0 if dg == 0 else dg)
        ok = (xn >= lo) and (xn <= hi) and (dg > 0)
        if not ok:
            xn = 0.5 * (lo + hi)
        settled = (1e-7 if ok else 8.9e-16) * (1.0 + abs(x))
        moving = abs(xn - x) > settled
        x = xn
        if i >= 1 and not moving:
            break
    return x, valid

@_jit
def _search(U, S, kd, n, out):
    """One contact's loop into ``out`` (6L+6,): θ, direction, σ, τ, slip direction, on (L each),
    then full_stick, the two range ends, has_stops, overflow, separated. In stages: the slip-force bounds g± on
    the grid, their roots (the stops and critical points), the stops' stick levels, the stops on the loop, the
    slip starts between them, and the record."""
    m = U.shape[0]
    P = (m - 1) // 2
    K, L = 2 * P, 2 * P
    constant, u_g, S_g, g, gd, cgr, tol, smin = _bounds_on_grid(U, S, kd, n)
    r_stop, v_stop, r_crit, v_crit, overflow_roots = _roots(g, gd, cgr, constant, n, K, P)
    dirc, ys = _stop_levels(U, S, kd, r_stop, v_stop, K, P)
    th, d_l, ys_l, on, n_on, overflow_loop = _loop_stops(r_stop, v_stop, dirc, ys, tol, L)
    sigma, tau, slip_dir, consistent = _slip_starts(U, S, kd, n, th, d_l, ys_l, on, r_crit, v_crit, u_g, S_g, g,
                                                    tol, K, P)
    overflow = overflow_roots or overflow_loop
    _record(out, L, th, d_l, sigma, tau, slip_dir, on, n_on == 0, r_stop, v_stop, dirc, ys,
            overflow or not consistent, smin <= 0)


@_jit
def _bounds_on_grid(U, S, kd, n):
    """The slip-force bounds g± = k_d u' ∓ S' on the grid θ_i (values g, derivatives gd: (2, n)) and as trig
    polynomials (cgr: (2, m)); u and S on the grid, whether S is constant, the tolerance of the stop tests and
    min S (≤ 0: separated)."""
    m = U.shape[0]
    P = (m - 1) // 2
    # derivatives on the full layout: (c_h, s_h) -> (h s_h, -h c_h)
    DU, DS = np.zeros(m), np.zeros(m)
    for h in range(1, P + 1):
        DU[2 * h - 1], DU[2 * h] = h * U[2 * h], -h * U[2 * h - 1]
        DS[2 * h - 1], DS[2 * h] = h * S[2 * h], -h * S[2 * h - 1]
    cg, sg = _grid_table(n)                                # cos, sin θ_i
    # a constant normal load (the common case) has g+ = g− = k_d u': its grid values are S0 and g−'s roots are g+'s
    constant = True
    for p in range(1, m):
        constant = constant and S[p] == 0.0
    u_g, du, d2u = np.empty(n), np.empty(n), np.empty(n)
    S_g, dS, d2S = np.full(n, S[0]), np.zeros(n), np.zeros(n)
    ch, sh = np.empty(n), np.empty(n)
    _on_grid(U, P, cg, sg, ch, sh, u_g, du, d2u)
    if not constant:
        _on_grid(S, P, cg, sg, ch, sh, S_g, dS, d2S)
    g = np.empty((2, n))
    gd = np.empty((2, n))
    umax, smax, smin = 0.0, 0.0, np.inf
    for i in range(n):
        g[0, i], g[1, i] = kd * du[i] - dS[i], kd * du[i] + dS[i]
        gd[0, i], gd[1, i] = kd * d2u[i] - d2S[i], kd * d2u[i] + d2S[i]
        umax, smax, smin = max(umax, abs(u_g[i])), max(smax, abs(S_g[i])), min(smin, S_g[i])
    tol = REL_TOL * (kd * umax + smax)
    cgr = np.empty((2, m))                                 # g± as trig polynomials
    for p in range(m):
        cgr[0, p], cgr[1, p] = kd * DU[p] - DS[p], kd * DU[p] + DS[p]
    return constant, u_g, S_g, g, gd, cgr, tol, smin


@_jit
def _roots(g, gd, cgr, constant, n, K, P):
    """The zeros of g± in [0, 2π), from the grid's Hermite cubics refined by Newton: the stops (+ stops: g+ falls;
    − stops: g− rises; (2K,) angles and valid flags, + first) and the critical points ((2, K) each); and whether
    a bound had more zeros than its K lanes."""
    C = 2 * K
    dth = _TWO_PI / n
    overflow = False
    r_stop, v_stop = np.zeros(C), np.zeros(C, dtype=np.bool_)
    r_crit, v_crit = np.zeros((2, K)), np.zeros((2, K), dtype=np.bool_)
    for r in range(2):
        if constant and r == 1:                            # g− = g+: the same roots, stops and critical points swapped
            for k in range(K):
                r_stop[K + k], v_stop[K + k], r_crit[1, k], v_crit[1, k] = r_crit[0, k], v_crit[0, k], r_stop[k], v_stop[k]
            break
        lane = 0
        for j in range(n):
            j1 = j + 1 if j + 1 < n else 0                 # not (j + 1) % n: an integer division per interval
            f0, f1 = g[r, j], g[r, j1]
            d0, d1 = dth * gd[r, j], dth * gd[r, j1]
            pos0 = f0 > 0
            single = pos0 != (f1 > 0)
            if not single and d0 * d1 >= 0:            # no zero in this interval (the common case)
                continue
            a2, a3 = 3 * (f1 - f0) - 2 * d0 - d1, 2 * (f0 - f1) + d0 + d1
            tm = 0.5
            pair = False
            if not single:                               # a grazing pair if the extremum has the other sign
                tm = _cubic_extremum(d0, a2, a3)
                pair = pos0 != (f0 + tm * (d0 + tm * (a2 + tm * a3)) > 0)
            count = 1 if single else (2 if pair else 0)
            for slot in range(count):
                if lane >= K:
                    overflow = True
                    break
                t_lo = tm if (pair and slot == 1) else 0.0
                t_hi = tm if (pair and slot == 0) else 1.0
                up = ((not pos0) if slot == 0 else pos0) if pair else (not pos0)
                o = 1.0 if up else -1.0
                w = t_hi - t_lo
                p_lo = f0 + t_lo * (d0 + t_lo * (a2 + t_lo * a3))
                p_hi = f0 + t_hi * (d0 + t_hi * (a2 + t_hi * a3))
                s_lo = d0 + t_lo * (2 * a2 + 3 * t_lo * a3)
                s_hi = d0 + t_hi * (2 * a2 + 3 * t_hi * a3)
                t = _hermite_root(o * p_lo, o * w * s_lo, o * p_hi, o * w * s_hi)
                lo = dth * (j + t_lo)
                root, bracketed = _refine(cgr[r], o, 0.0, lo, dth * (j + t_hi), lo + t * w * dth,
                                          STEPS_ROOT, P)
                has = bracketed or not pair
                if root >= _TWO_PI:
                    root -= _TWO_PI
                stop = (not up) if r == 0 else up      # + stops: g+ falls; − stops: g− rises
                if stop:
                    r_stop[r * K + lane], v_stop[r * K + lane] = root, has
                else:
                    r_crit[r, lane], v_crit[r, lane] = root, has
                lane += 1
    return r_stop, v_stop, r_crit, v_crit, overflow


@_jit
def _stop_levels(U, S, kd, r_stop, v_stop, K, P):
    """Each stop's direction (+1 for the K + stops, −1 for the − ones) and its stick level u − d S/k_d."""
    C = 2 * K
    dirc = np.empty(C)
    ys = np.empty(C)
    for c in range(C):
        dirc[c] = 1.0 if c < K else -1.0
        ys[c] = _trig(U, r_stop[c], P)[0] - dirc[c] * _trig(S, r_stop[c], P)[0] / kd if v_stop[c] else 0.0
    return dirc, ys


@_jit
def _loop_stops(r_stop, v_stop, dirc, ys, tol, L):
    """The stops on the loop, compacted into L lanes in index order (angle, direction, level, used), their
    count, and whether it exceeded L."""
    C = r_stop.shape[0]
    th, d_l, ys_l = np.zeros(L), np.zeros(L), np.zeros(L)
    on = np.zeros(L, dtype=np.bool_)
    n_on = 0
    overflow = False
    for c in range(C):
        if not v_stop[c]:
            continue
        best_a, best_b = np.inf, np.inf
        for c2 in range(C):
            if not v_stop[c2]:
                continue
            back = _rel(r_stop[c2], r_stop[c])
            beyond = dirc[c] * (ys[c] - ys[c2])
            if dirc[c2] != dirc[c] and beyond > tol:
                best_a = min(best_a, back)
            if dirc[c2] == dirc[c] and beyond < tol:
                best_b = min(best_b, back)
        if best_a < best_b:
            if n_on < L:
                th[n_on], d_l[n_on], ys_l[n_on], on[n_on] = r_stop[c], dirc[c], ys[c], True
            else:
                overflow = True
            n_on += 1
    return th, d_l, ys_l, on, n_on, overflow


@_jit
def _slip_starts(U, S, kd, n, th, d_l, ys_l, on, r_crit, v_crit, u_g, S_g, g, tol, K, P):
    """Each loop stop's successor (the nearest stop ahead: ``tau``), the slip direction after it and the slip
    start ``sigma`` between them (the rising zero of the stuck force excess, from the grid then Newton); and
    whether every window brackets its zero (``consistent``)."""
    m = U.shape[0]
    L = th.shape[0]
    dth = _TWO_PI / n
    sigma, tau, slip_dir = np.zeros(L), np.zeros(L), np.zeros(L)
    consistent = True
    cs = np.empty(m)
    for l in range(L):
        if not on[l]:                                      # unused lanes: finite, never read
            continue
        span = np.inf
        for l2 in range(L):
            if on[l2]:
                span = min(span, _rel(th[l], th[l2]))
        sdir, ynext = 0.0, 0.0
        for l2 in range(L):
            if on[l2] and _rel(th[l], th[l2]) == span:
                sdir += d_l[l2]
                ynext += ys_l[l2]
        slip_dir[l] = sdir
        rr = 0 if sdir > 0 else 1
        low = 0.0
        for k in range(K):
            if v_crit[rr, k]:
                rc = _rel(th[l], r_crit[rr, k])
                if rc < span:
                    low = max(low, rc)
        sd = sdir
        lo_w, hi_w = th[l] + low, th[l] + span
        tau[l] = hi_w
        for p in range(m):
            cs[p] = sd * kd * U[p] - S[p]
        cs[0] -= sd * kd * ys_l[l]
        f_lo, df_lo = _trig(cs, lo_w, P)
        f_hi = sd * kd * (ynext - ys_l[l])
        width = hi_w - lo_w
        # the window's grid points in order: its last with f <= 0 and its first with f > 0
        i0 = int(math.ceil(lo_w / dth - 1e-12))
        ra, rb, ia, ib = -1.0, np.inf, 0, 0
        i = i0 % n - 1
        for k in range(n + 1):
            i = i + 1 if i + 1 < n else 0                  # (i0 + k) mod n
            rel = dth * (i0 + k) - lo_w
            if rel >= width or rel >= _TWO_PI:
                break
            if rel < 0:
                continue
            fg = sd * kd * (u_g[i] - ys_l[l]) - S_g[i]
            if fg <= 0:
                ra, ia = rel, i
            elif rb == np.inf:
                rb, ib = rel, i
        grid_a, grid_b = ra >= 0, rb < np.inf
        a = lo_w + ra if grid_a else lo_w
        b = lo_w + rb if grid_b else hi_w
        fa = sd * kd * (u_g[ia] - ys_l[l]) - S_g[ia] if grid_a else f_lo
        da = (g[0, ia] if sd > 0 else -g[1, ia]) if grid_a else (0.0 if low > 0 else max(df_lo, 0.0))
        fb = sd * kd * (u_g[ib] - ys_l[l]) - S_g[ib] if grid_b else f_hi
        db = (g[0, ib] if sd > 0 else -g[1, ib]) if grid_b else 0.0
        t0 = _hermite_root(fa, da * (b - a), fb, db * (b - a))
        sigma[l] = _refine(cs, 1.0, 0.0, a, b, a + t0 * (b - a), STEPS_SLIP, P)[0]
        consistent = consistent and (f_lo <= tol) and (f_hi >= -tol)
    return sigma, tau, slip_dir, consistent


@_jit
def _record(out, L, th, d_l, sigma, tau, slip_dir, on, full_stick, r_stop, v_stop, dirc, ys, bad, separated):
    """The loop into ``out`` (see :func:`_search`); the full-stick range ends are the extreme + and − stops."""
    C = r_stop.shape[0]
    i_hi, i_lo, y_hi, y_lo = 0, 0, -np.inf, np.inf
    any_p, any_m = False, False
    for c in range(C):
        if v_stop[c] and dirc[c] > 0:
            any_p = True
            if ys[c] > y_hi:
                y_hi, i_hi = ys[c], c
        if v_stop[c] and dirc[c] < 0:
            any_m = True
            if ys[c] < y_lo:
                y_lo, i_lo = ys[c], c
    for l in range(L):
        out[l], out[L + l], out[2 * L + l] = th[l], d_l[l], sigma[l]
        out[3 * L + l], out[4 * L + l], out[5 * L + l] = tau[l], slip_dir[l], 1.0 if on[l] else 0.0
    out[6 * L] = 1.0 if full_stick else 0.0
    out[6 * L + 1], out[6 * L + 2] = r_stop[i_hi], r_stop[i_lo]
    out[6 * L + 3] = 1.0 if (any_p and any_m) else 0.0
    out[6 * L + 4] = 1.0 if bad else 0.0
    out[6 * L + 5] = 1.0 if separated else 0.0


@_jit
def _integrals(DS, DC, DT, M):
    """(Ic, Is): Ic[m] = Σ w∫cos mθ = DS[m]/m (Ic[0] = DT), Is[m] = Σ w∫sin mθ = −DC[m]/m (Is[0] = 0), from the
    moments; the product integrals are then :func:`_product_row` of them."""
    Ic, Is = np.empty(M + 1), np.empty(M + 1)
    Ic[0], Is[0] = DT, 0.0
    for k in range(1, M + 1):
        Ic[k], Is[k] = DS[k] / k, -DC[k] / k
    return Ic, Is


@_jit
def _layout(x, P, out):
    out[0] = 1.0
    c1, s1 = math.cos(x), math.sin(x)
    ch, sh = c1, s1
    for h in range(1, P + 1):
        out[2 * h - 1], out[2 * h] = ch, sh
        ch, sh = ch * c1 - sh * s1, sh * c1 + ch * s1

@_jit
def _closed_form(lp, P, kd, rows, AB):
    r"""The coefficient matrices of one contact at its loop ``lp`` (the packed output of
    :func:`_search`): :math:`c_T = k_d A U + B S` with the angles held fixed, A = AB[0], B = AB[1]
    (n_rows, 2P+1); the closed form of :func:`._exact._loop_coefficients`, NaN on failure."""
    L, nf, nr = 2 * P, 2 * P + 1, rows.shape[0]
    hmax = 0
    for r in range(nr):
        hmax = max(hmax, int(rows[r, 0]))
    M = hmax + P
    if lp[6 * L + 4] > 0.5 or lp[6 * L + 5] > 0.5:      # overflow or separation
        AB[:] = np.nan
        return
    pe0, pe1 = np.zeros(nf), np.zeros(nf)
    if lp[6 * L] > 0.5:                                  # full stick: slider at the centre of its range
        if lp[6 * L + 3] > 0.5:
            _layout(lp[6 * L + 1], P, pe0)
            _layout(lp[6 * L + 2], P, pe1)
        else:
            pe0[0], pe1[0] = 1.0, 1.0
        for r in range(nr):
            hk, sk = int(rows[r, 0]), rows[r, 1] > 0.5
            own = 0 if hk == 0 else 2 * hk - 1 + int(sk)
            const = 1.0 if hk == 0 else 0.0
            for p in range(nf):
                AB[0, r, p] = (1.0 if p == own else 0.0) - const * 0.5 * (pe0[p] + pe1[p])
                AB[1, r, p] = -const * 0.5 * (pe1[p] - pe0[p])
        return
    DSt, DCt, DSs, DCs = np.zeros(M + 1), np.zeros(M + 1), np.zeros(M + 1), np.zeros(M + 1)
    DTt, DTs = 0.0, 0.0
    c_th, s_th, c_sg, s_sg = np.empty(M + 1), np.empty(M + 1), np.empty(M + 1), np.empty(M + 1)
    lanes = np.empty(L, dtype=np.int64)
    n_on = 0
    for l in range(L):
        if lp[5 * L + l] > 0.5:
            lanes[n_on] = l
            n_on += 1
    G = np.zeros((n_on, nr))
    Phi = np.zeros((n_on, nf))
    for j in range(n_on):
        l = lanes[j]
        th, d, sg, tau, sd = lp[l], lp[L + l], lp[2 * L + l], lp[3 * L + l], lp[4 * L + l]
        _multiples(th, M, c_th, s_th)
        _multiples(sg, M, c_sg, s_sg)
        for k in range(M + 1):
            DSt[k] += s_sg[k] - s_th[k]                  # stick arcs [θ, σ]
            DCt[k] += c_sg[k] - c_th[k]
            DSs[k] += d * s_th[k] - sd * s_sg[k]         # slip arcs: d·F(θ) − s·F(σ) (slips end at stops)
            DCs[k] += d * c_th[k] - sd * c_sg[k]
        DTt += sg - th
        DTs += sd * (tau - sg)
        for r in range(nr):                              # ∫ φ_r over this stick arc: (1, cos hθ, sin hθ) rows
            hk = int(rows[r, 0])
            if hk == 0:
                G[j, r] = sg - th
            elif rows[r, 1] > 0.5:
                G[j, r] = (c_th[hk] - c_sg[hk]) / hk
            else:
                G[j, r] = (s_sg[hk] - s_th[hk]) / hk
        Phi[j, 0] = 1.0
        for h in range(1, P + 1):
            Phi[j, 2 * h - 1], Phi[j, 2 * h] = c_th[h], s_th[h]
    Ict, Ist = _integrals(DSt, DCt, DTt, M)
    Ics, Iss = _integrals(DSs, DCs, DTs, M)
    ga, gb = np.empty(nf), np.empty(nf)
    for r in range(nr):
        ga[:], gb[:] = 0.0, 0.0                          # Σ_j G_jr φ_p(θ_j), Σ_j G_jr d_j φ_p(θ_j)
        for j in range(n_on):
            w, wd = G[j, r], G[j, r] * lp[L + lanes[j]]
            for p in range(nf):
                ga[p] += w * Phi[j, p]
                gb[p] += wd * Phi[j, p]
        hk = int(rows[r, 0])
        norm = 1.0 / (2 * np.pi) if hk == 0 else 1.0 / np.pi
        _product_row(hk, rows[r, 1] > 0.5, P, Ict, Ist, norm, -norm, ga, AB[0, r])
        _product_row(hk, rows[r, 1] > 0.5, P, Ics, Iss, norm, norm, gb, AB[1, r])


@_jit
def _multiples(x, M, C, S):
    """C[k], S[k] = cos kx, sin kx for k = 0..M (angle-addition recurrence)."""
    c1, s1 = math.cos(x), math.sin(x)
    C[0], S[0] = 1.0, 0.0
    for k in range(1, M + 1):
        C[k], S[k] = C[k - 1] * c1 - S[k - 1] * s1, S[k - 1] * c1 + C[k - 1] * s1


@_jit
def _product_row(hk, sk, P, Cm, Sm, norm, weight, extra, out):
    """out[p] = norm·Σ_j w_j φ_k φ_p + weight·extra[p] over the full layout's columns p, for the row φ_k (harmonic
    hk, sine if sk), by product-to-sum (as ``_trig.ProductIntegrals``) from the weighted sums of cos mθ, sin mθ
    (m ≥ 0): samples (Cm[m] = Σ w_j cos mθ_j) or integrals over intervals (:func:`_integrals`). ``extra`` may
    be ``out`` (each column reads only its own entry)."""
    out[0] = norm * (Sm[hk] if sk else Cm[hk]) + weight * extra[0]
    for hp in range(1, P + 1):
        d, s = hk - hp, hk + hp
        sgn = 1.0
        if d < 0:
            d, sgn = -d, -1.0
        if sk:
            a, b = 0.5 * (sgn * Sm[d] + Sm[s]), 0.5 * (Cm[d] - Cm[s])
        else:
            a, b = 0.5 * (Cm[d] + Cm[s]), 0.5 * (Sm[s] - sgn * Sm[d])
        out[2 * hp - 1] = norm * a + weight * extra[2 * hp - 1]
        out[2 * hp] = norm * b + weight * extra[2 * hp]


@_jit
def _grid_table(n):
    """cos/sin(2πk/n), k = 0..n-1, by quadrant symmetry when 4 | n."""
    dth = _TWO_PI / n
    cg, sg = np.empty(n), np.empty(n)
    if n % 4 == 0:
        q = n // 4
        c1, s1 = math.cos(dth), math.sin(dth)
        cg[0], sg[0] = 1.0, 0.0
        for k in range(1, q + 1):                         # angle addition (a few ulp), not 2q calls of cos, sin
            cg[k], sg[k] = cg[k - 1] * c1 - sg[k - 1] * s1, sg[k - 1] * c1 + cg[k - 1] * s1
        for k in range(q + 1, n):
            if k <= 2 * q:
                cg[k], sg[k] = -cg[2 * q - k], sg[2 * q - k]
            else:
                cg[k], sg[k] = cg[n - k], -sg[n - k]
    else:
        for k in range(n):
            cg[k], sg[k] = math.cos(dth * k), math.sin(dth * k)
    return cg, sg


@_jit
def _aft(U, S, kd, n, rows, AB):
    r"""The sampled hysteresis of :func:`._aft.aft_hysteresis` by a sequential march, as the matrices of
    its projected force, :math:`c_T = k_d A U + B S` (A = AB[0], B = AB[1], (n_rows, 2P+1)). Given where the march
    clamps, each slider position is a sample bound :math:`y_j = u_k \mp S_k/k_d` (or the centre of the period
    map's range, the mean of two), so :math:`T_j = k_d(u_j - u_k) \pm S_k` is linear in (U, S): slipping samples
    (own bound) contribute to B through discrete product sums, each stuck run (one source) an outer product.
    NaN where S ≤ 0 at a sample (separation)."""
    m = U.shape[0]
    P = (m - 1) // 2
    nr = rows.shape[0]
    hmax = 0
    for r in range(nr):
        hmax = max(hmax, int(rows[r, 0]))
    M = hmax + P
    cg, sg = _grid_table(n)
    lo, hi = np.empty(n), np.empty(n)
    for j in range(n):
        u, s = U[0], S[0]
        k = 0
        for h in range(1, P + 1):
            k += j
            if k >= n:
                k -= n
            u += U[2 * h - 1] * cg[k] + U[2 * h] * sg[k]
            s += S[2 * h - 1] * cg[k] + S[2 * h] * sg[k]
        if not s > 0:
            AB[:] = np.nan
            return
        lo[j], hi[j] = u - s / kd, u + s / kd
    # the period map κ_{n-1} ∘ … ∘ κ_0 = clamp to [L, R]; sources: sample index (lower bound) or n + index (upper)
    L, R, iL, iR = -np.inf, np.inf, 0, 0
    for j in range(n):
        if L < lo[j]:
            L, iL = lo[j], j
        elif L > hi[j]:
            L, iL = hi[j], j + n
        if R < lo[j]:
            R, iR = lo[j], j
        elif R > hi[j]:
            R, iR = hi[j], j + n
    # weighted sums of cos/sin mθ_j: over stuck samples (A's own term) and over slipping ones, signed (B)
    Cst, Sst, Csl, Ssl = np.zeros(M + 1), np.zeros(M + 1), np.zeros(M + 1), np.zeros(M + 1)
    acc = np.zeros(nr)                                   # Σ_j W[j, r] over the current stuck run
    w_row = np.empty(nr)
    q_row = np.zeros(nr, dtype=np.int64)
    phi_k = np.empty(m)
    AB[:] = 0.0
    y, src, run, own = 0.5 * (L + R), -1, -2, False

    for j in range(n + 1):
        if j < n:
            if y < lo[j]:
                y, src = lo[j], j
            elif y > hi[j]:
                y, src = hi[j], j + n
            own = src == j or src == j + n
            key = -2 if own else src
        else:
            key = -3                                     # flush the last run
        if key != run and run != -2:                     # the stuck run with source `run` ends: outer products
            srcs = (iL, iR) if run == -1 else (run, run)
            for i in srcs:
                k, sgn = (i, 1.0) if i < n else (i - n, -1.0)
                _layout_at(cg, sg, k, n, P, phi_k)
                for r in range(nr):
                    for p in range(m):
                        AB[0, r, p] -= 0.5 * acc[r] * phi_k[p]
                        AB[1, r, p] += 0.5 * sgn * acc[r] * phi_k[p]
            acc[:] = 0.0
        if j == n:
            break
        run = key
        _basis_row_values(cg, sg, q_row, rows, w_row)
        if own:
            sgn = 1.0 if src == j else -1.0
            _add_moments(cg, sg, j, n, M, sgn, Csl, Ssl)
        else:
            _add_moments(cg, sg, j, n, M, 1.0, Cst, Sst)
            for r in range(nr):
                acc[r] += w_row[r]
    for r in range(nr):
        hk, sk = int(rows[r, 0]), rows[r, 1] > 0.5
        wr = (1.0 if hk == 0 else 2.0) / n
        _product_row(hk, sk, P, Cst, Sst, wr, 1.0, AB[0, r], AB[0, r])
        _product_row(hk, sk, P, Csl, Ssl, wr, 1.0, AB[1, r], AB[1, r])


@_jit
def _layout_at(cg, sg, k, n, P, out):
    """Full-layout values at the sample θ_k."""
    out[0] = 1.0
    q = 0
    for h in range(1, P + 1):
        q += k
        if q >= n:
            q -= n
        out[2 * h - 1], out[2 * h] = cg[q], sg[q]


@_jit
def _basis_row_values(cg, sg, q, rows, out):
    """W[j, r] = (1 or 2)/n · φ_r(θ_j) for the basis rows (the real DFT's projection weights) at the table indices
    ``q`` (h_r·j mod n), which it then advances to sample j + 1."""
    n = cg.shape[0]
    for r in range(rows.shape[0]):
        h = int(rows[r, 0])
        out[r] = (1.0 / n) if h == 0 else (2.0 / n) * (sg[q[r]] if rows[r, 1] > 0.5 else cg[q[r]])
        q[r] += h
        if q[r] >= n:
            q[r] -= n


@_jit
def _add_moments(cg, sg, j, n, M, w, Cm, Sm):
    q = 0
    for k in range(M + 1):
        Cm[k] += w * cg[q]
        Sm[k] += w * sg[q]
        q += j
        if q >= n:
            q -= n


@_jit
def _inputs(args):
    """The four inputs both handlers take, U, S (batch, 2P+1), params (batch, 2) = (k_d, n), rows (batch, n_rows, 2),
    with the batch size (the product of the leading dimensions). Also the 2-D contact's handler
    (:mod:`._contact_kernel`: U, V and params (batch, 3)): the params' width is read from their shape."""
    du, dims = _buffer(args[0])
    m = dims[dims.shape[0] - 1]
    batch = 1
    for k in range(dims.shape[0] - 1):
        batch *= dims[k]
    ds, _ = _buffer(args[1])
    dp, pdims = _buffer(args[2])
    dr, rdims = _buffer(args[3])
    nr = rdims[rdims.shape[0] - 2]
    return (carray(_ptr(du), (batch, m), np.float64), carray(_ptr(ds), (batch, m), np.float64),
            carray(_ptr(dp), (batch, pdims[pdims.shape[0] - 1]), np.float64), carray(_ptr(dr), (batch, nr, 2), np.float64))


@cfunc(types.voidptr(types.voidptr), cache=True)
def aft_handler(frame):
    run, args, rets = _frame(frame, 4, 1)
    if not run:
        return _ptr(0)
    U, S, par, rows = _inputs(args)
    AB = carray(_ptr(_buffer(rets[0])[0]), (U.shape[0], 2, rows.shape[1], U.shape[1]), np.float64)
    for b in range(U.shape[0]):
        _aft(U[b], S[b], par[b, 0], int(par[b, 1]), rows[b], AB[b])
    return _ptr(0)


@cfunc(types.voidptr(types.voidptr), cache=True)
def handler(frame):
    run, args, rets = _frame(frame, 4, 2)
    if not run:
        return _ptr(0)
    U, S, par, rows = _inputs(args)
    batch, m = U.shape
    out = carray(_ptr(_buffer(rets[0])[0]), (batch, 6 * (m - 1) + 6), np.float64)
    AB = carray(_ptr(_buffer(rets[1])[0]), (batch, 2, rows.shape[1], m), np.float64)
    for b in range(batch):
        _search(U[b], S[b], par[b, 0], int(par[b, 1]), out[b])
        _closed_form(out[b], (m - 1) // 2, par[b, 0], rows[b], AB[b])
    return _ptr(0)


# the scalar building blocks under public names, for the 2-D contact's kernel (:mod:`._contact_kernel`), which
# runs this search where the contact stays closed and the same root search, windows and closed forms where it opens
trig, on_grid, grid_table, hermite_root, refine, rel_angle = _trig, _on_grid, _grid_table, _hermite_root, _refine, _rel
bounds_on_grid, roots, search, closed_form = _bounds_on_grid, _roots, _search, _closed_form
multiples, integrals, product_row, layout, inputs = _multiples, _integrals, _product_row, _layout, _inputs
