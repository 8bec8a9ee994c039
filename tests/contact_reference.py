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

    ``contacts``: (w_t, w_n, kt, kn, mu, n0), each with one row per contact; the contact forces are evaluated at
    x_n with each slider's return map (explicit): N = max(0, n0 + kn w_n·x), y ← clip(y, u_t − μN/kt, u_t + μN/kt),
    T = kt (u_t − y). Second order in dt. Returns the last period's samples (t, x (steps, n), y, T, N (steps, m)).
    A ``lax.scan`` (compiled) for speed; nothing of hbjax is used."""
    import jax
    import jax.numpy as jnp

    M, C, K = (jnp.asarray(a, float) for a in (M, C, K))
    Wt, Wn, kt, kn, mu, n0 = (jnp.atleast_1d(jnp.asarray(a, float)) for a in contacts)
    Wt, Wn = jnp.atleast_2d(Wt), jnp.atleast_2d(Wn)
    dt = 2 * np.pi / omega / steps_per_period
    Ainv = jnp.linalg.inv(M / dt ** 2 + C / (2 * dt))
    B = K - 2 * M / dt ** 2
    D = M / dt ** 2 - C / (2 * dt)
    f = jnp.asarray(force, float)

    def step(state, i):
        x, x_prev, y = state
        ut, un = Wt @ x, Wn @ x
        N = jnp.maximum(n0 + kn * un, 0.0)
        s = mu * N / kt
        y = jnp.clip(y, ut - s, ut + s)
        T = kt * (ut - y)
        x_next = Ainv @ (f * jnp.cos(omega * i * dt) - B @ x - D @ x_prev - Wt.T @ T - Wn.T @ N)
        return (x_next, x, y), (x, y, T, N)

    x0, v0 = jnp.asarray(x0, float), jnp.asarray(v0, float)
    state = (x0, x0 - dt * v0, jnp.asarray(y0, float))
    run = jax.jit(lambda st, idx: jax.lax.scan(step, st, idx))
    n_steps = n_periods * steps_per_period
    state, _ = run(state, jnp.arange(n_steps - steps_per_period, dtype=float))
    _, (x, y, T, N) = run(state, jnp.arange(n_steps - steps_per_period, n_steps, dtype=float))
    t = dt * np.arange(n_steps - steps_per_period, n_steps)
    return t, np.asarray(x), np.asarray(y), np.asarray(T), np.asarray(N)
