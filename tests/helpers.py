"""Reference implementations for the friction tests, independent of ``hbjax.elements`` internals.

- :func:`reference_jenkins`: a sequential event march in plain NumPy/SciPy (grid intervals, Brent
  root refinement, one event at a time) and Gauss–Legendre quadrature of the force over each
  stick/slip segment; full stick by the documented convention (slider at the centre of the
  admissible range, its ends refined by bounded scalar optimisation). Slow (Python loops): a few
  cases per test.
- :func:`reference_aft`: the sampled hysteresis march ``T_j = clip(k_d(u_j − y_{j−1}), −S_j, S_j)``
  as a plain sequential loop, entering the period at the centre of the period map's fixed points.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import brentq, minimize_scalar


def trig(coeffs):
    """``(f, f')`` as NumPy callables for full-layout coefficients ``[c0, c1, s1, c2, s2, ...]``."""
    c = np.asarray(coeffs, dtype=float)
    P = (c.size - 1) // 2
    hh = np.arange(1, P + 1)
    a, b = c[1::2], c[2::2]

    def f(th):
        th = np.asarray(th, dtype=float)[..., None]
        return c[0] + np.sum(a * np.cos(hh * th) + b * np.sin(hh * th), -1)

    def df(th):
        th = np.asarray(th, dtype=float)[..., None]
        return np.sum(hh * (b * np.cos(hh * th) - a * np.sin(hh * th)), -1)

    return f, df


def _root(fun, a, b):
    fa, fb = fun(a), fun(b)
    if fa > 0:          # tangential start (the event function touches 0 where the phase begins)
        a = a + 1e-12 * max(1.0, b - a)
        fa = fun(a)
    if fa > 0 or fb <= 0:
        return a if abs(fa) < abs(fb) else b
    return brentq(fun, a, b, xtol=1e-15, rtol=4 * np.finfo(float).eps, maxiter=200)


def march_events(U, S, kd, n_grid=400, tol_rel=1e-13):
    """Events of the steady loop over [θ0, θ0 + 2π) by a sequential march over two periods from a
    slip+ start at the sampled maximum of u. Returns (events [(angle, mode_after)], mode at θ0, θ0)."""
    u, du = trig(U)
    s, ds = trig(S)
    grid0 = 2 * np.pi * np.arange(n_grid) / n_grid
    th0 = grid0[np.argmax(u(grid0))]
    tol = tol_rel * (kd * np.max(np.abs(u(grid0))) + np.max(np.abs(s(grid0))))
    mode, ys = 1, u(th0) - s(th0) / kd
    events, dth = [], 2 * np.pi / n_grid
    for i in range(2 * n_grid):
        t, b = th0 + i * dth, th0 + (i + 1) * dth
        for _ in range(4):
            if mode == 0:
                up = lambda x, ys=ys: kd * (u(x) - ys) - s(x)
                dn = lambda x, ys=ys: -(kd * (u(x) - ys) + s(x))
                cands = []
                for fun, m in ((up, 1), (dn, -1)):
                    if fun(b) > tol:
                        cands.append((_root(fun, t, b), m))
                if not cands:
                    break
                t, mode = min(cands)
            else:
                fun = (lambda x: -(kd * du(x) - ds(x))) if mode > 0 else (lambda x: kd * du(x) + ds(x))
                if fun(b) <= tol:
                    break
                t = _root(fun, t, b)
                ys = u(t) - mode * s(t) / kd
                mode = 0
            if t >= th0 + 2 * np.pi:
                events.append((t - 2 * np.pi, mode, ys))
    return events, th0


def _centre_of_range(U, S, kd):
    """½[max(u − S/kd) + min(u + S/kd)], the extremes refined from 2^14 samples."""
    u, _ = trig(U)
    s, _ = trig(S)
    th = 2 * np.pi * np.arange(2**14) / 2**14
    ends = []
    for sign in (1.0, -1.0):
        g = lambda x: sign * (u(x) - sign * s(x) / kd)
        k = np.argmax(g(th))
        r = minimize_scalar(lambda x: -g(x), bounds=(th[k] - 1e-3, th[k] + 1e-3), method="bounded",
                            options={"xatol": 1e-13})
        ends.append(sign * max(g(r.x), g(th[k])))
    return 0.5 * (ends[0] + ends[1])


def reference_jenkins(basis, U, S, kd, n_grid=400, n_gauss=48):
    """Fourier coefficients (n_rows,) of one contact's force on ``basis`` from full-layout U, S.

    Returns (coefficients, number of events per period)."""
    U, S = np.asarray(U, dtype=float), np.asarray(S, dtype=float)
    u, _ = trig(U)
    s, _ = trig(S)
    events, th0 = march_events(U, S, kd, n_grid)
    xg, wg = np.polynomial.legendre.leggauss(n_gauss)
    if not events:
        ys = _centre_of_range(U, S, kd)
        segs = [(th0, th0 + 2 * np.pi, lambda x: kd * (u(x) - ys))]
    else:
        # segment after each event until the next (periodic)
        angles = [e[0] for e in events] + [events[0][0] + 2 * np.pi]
        segs = []
        for k, (a, mode, ys) in enumerate(events):
            b = angles[k + 1]
            if mode == 0:
                segs.append((a, b, lambda x, ys=ys: kd * (u(x) - ys)))
            else:
                segs.append((a, b, lambda x, m=mode: m * s(x)))
    coef = np.zeros(basis.n_rows)
    for a, b, T in segs:
        x = 0.5 * (b - a) * xg + 0.5 * (a + b)
        w = 0.5 * (b - a) * wg
        coef += (w * T(x)) @ basis.synthesis(x)
    norm = np.where(basis.row_harmonic == 0, 1.0 / (2 * np.pi), 1.0 / np.pi)
    return coef * norm, len(events)


def reference_aft(u, S, kd):
    """Steady force samples T (N,) of the sampled hysteresis for samples u, S (N,) of one period.

    Sequential: one period from y = −∞ and from y = +∞ gives the period map's fixed-point interval
    [L, R]; the loop is then marched from its centre."""
    lo, hi = u - S / kd, u + S / kd
    ends = []
    for y in (-np.inf, np.inf):
        for j in range(u.size):
            y = min(max(y, lo[j]), hi[j])
        ends.append(y)
    y = 0.5 * (ends[0] + ends[1])
    T = np.empty_like(u)
    for j in range(u.size):
        T[j] = min(max(kd * (u[j] - y), -S[j]), S[j])
        y = u[j] - T[j] / kd
    return T
