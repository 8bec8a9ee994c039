"""Independent references for the contact tests (plain NumPy, sequential): the sampled steady loop of a Jenkins
slider whose slip limit μ·max(0, n0 + kn·u_n) follows the normal gap, and a central-difference time integration
of a small model with such contacts."""

from __future__ import annotations

import numpy as np
from scipy.optimize import brentq


def march_loop(ut, N, kt, mu, recontact=None):
    """Tangential force samples (n,) of the steady loop: the return map y_j = clip(y_{j-1}, u_j − μN_j/kt,
    u_j + μN_j/kt) marched sequentially over two periods from y = u_0, the second kept; if the slider never leaves
    its admissible range (full stick, no lift-off), the slider sits at the range's centre (the documented
    convention). ``recontact``: optional ``(v, u)`` NumPy callables of θ (the normal gap function n0 + kn·u_n and
    u_t): the last open sample before each re-contact then holds the slider at u_t of the re-contact angle, found
    by Brent's method on v between the two samples (the open sample itself carries no force)."""
    s = mu * np.maximum(N, 0.0) / kt
    lo, hi = ut - s, ut + s
    open_ = N <= 0
    if recontact is not None:
        v, u = recontact
        n = ut.size
        dth = 2 * np.pi / n
        for j in np.where(open_ & ~np.roll(open_, -1))[0]:
            a, b = j * dth, (j + 1) * dth
            if v(a) < 0 < v(b):
                lo[j] = hi[j] = u(brentq(v, a, b, xtol=1e-15))
    L, R = lo.max(), hi.min()
    if L <= R:
        return kt * (ut - 0.5 * (L + R))
    y = ut[0]
    n = ut.size
    T = np.empty(n)
    for p in range(2):
        for j in range(n):
            y = min(max(y, lo[j]), hi[j])
            if p:
                T[j] = 0.0 if open_[j] else kt * (ut[j] - y)
    return T


def central_difference(M, C, K, force, omega, contacts, x0, v0, y0, n_periods, steps_per_period):
    """Central-difference integration of M x'' + C x' + K x + Σ (w_t T + w_n N) = force cos ωt.

    ``contacts``: list of (w_t, w_n, kt, kn, mu, n0); the contact forces are evaluated at x_n with each slider's
    return map (explicit). Returns the last period's (t, x (steps, n), y (steps, m), T, N). Second order in dt."""
    M, C, K = (np.asarray(a, float) for a in (M, C, K))
    dt = 2 * np.pi / omega / steps_per_period
    A = M / dt ** 2 + C / (2 * dt)
    Ainv = np.linalg.inv(A)
    B = K - 2 * M / dt ** 2
    D = M / dt ** 2 - C / (2 * dt)
    Wt = np.array([c[0] for c in contacts], float)
    Wn = np.array([c[1] for c in contacts], float)
    kt, kn, mu, n0 = (np.array([c[i] for c in contacts], float) for i in range(2, 6))
    x = np.asarray(x0, float)
    x_prev = x - dt * np.asarray(v0, float)                   # first-order start (the transient decays)
    y = np.asarray(y0, float).copy()
    n_steps = n_periods * steps_per_period
    keep = steps_per_period
    out_x, out_y, out_T, out_N = (np.empty((keep, d)) for d in (x.size, len(contacts), len(contacts), len(contacts)))
    f = np.asarray(force, float)
    for i in range(n_steps):
        t = i * dt
        ut, un = Wt @ x, Wn @ x
        N = np.maximum(n0 + kn * un, 0.0)
        s = mu * N / kt
        y = np.minimum(np.maximum(y, ut - s), ut + s)
        T = kt * (ut - y)
        fc = Wt.T @ T + Wn.T @ N
        x_next = Ainv @ (f * np.cos(omega * t) - B @ x - D @ x_prev - fc)
        j = i - (n_steps - keep)
        if j >= 0:
            out_x[j], out_y[j], out_T[j], out_N[j] = x, y, T, N
        x_prev, x = x, x_next
    t = dt * np.arange(n_steps - keep, n_steps)
    return t, out_x, out_y, out_T, out_N
