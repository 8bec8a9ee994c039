"""Independent references for the contact tests (plain NumPy, sequential): the sampled steady loop of a Jenkins
slider whose slip limit μ·max(0, n0 + kn·u_n) follows the normal gap, and a central-difference time integration
of a small model with such contacts."""

from __future__ import annotations

import functools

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


def _contact_force(x, y, Wt, Wn, kt, kn, mu, n0):
    """The contact law at one instant with the previous slider positions y (the implicit return map): N = max(0,
    n0 + kn w_n·x), T = clip(kt (w_t·x − y), ±μN); returns the force Σ w_t T + w_n N, the new sliders and T, N."""
    import jax.numpy as jnp

    ut, N = Wt @ x, jnp.maximum(n0 + kn * (Wn @ x), 0.0)
    T = jnp.clip(kt * (ut - y), -mu * N, mu * N)
    return Wt.T @ T + Wn.T @ N, ut - T / kt, T, N


def newmark_periodic(M, C, K, force_cos, force_sin, omega, contacts, x0, v0, y0, steps_per_period, n_shoot=12,
                     n_newton=10):
    r"""The periodic steady state of M x'' + C x' + K x + Σ (w_t T + w_n N) = f_c cos ωt + f_s sin ωt by Newmark's
    average-acceleration rule (γ = 1/2, β = 1/4; second order in dt) with the contact law implicit in each step
    (x_{n+1} solved by semi-smooth Newton on the return-mapped force of :func:`_contact_force`, ``n_newton``
    iterations), and the period found by shooting: Newton on P(z) − z, z = (x, ẋ, y) at t = 0, P one period of
    steps (its Jacobian by forward differentiation of the compiled ``lax.scan``), at most ``n_shoot`` iterations
    from the given state. Nothing of hbjax is used.

    Returns ``(t, x (steps, n), T, N (steps, m), defect, multipliers)``: one period of samples, the fixed-point
    defect max|P(z) − z| / max|z| (the steady state's check) and the eigenvalues of ∂P/∂z there (the Floquet
    multipliers of the discrete orbit; a slider in an open phase contributes a zero)."""
    import jax.numpy as jnp

    data = [jnp.atleast_1d(jnp.asarray(a, float)) for a in (force_cos, force_sin, *contacts)]
    data[2], data[3] = jnp.atleast_2d(data[2]), jnp.atleast_2d(data[3])
    mats = [jnp.atleast_2d(jnp.asarray(a, float)) for a in (M, C, K)]
    shoot = _newmark_program(int(steps_per_period), int(n_newton))
    z = jnp.concatenate([jnp.atleast_1d(jnp.asarray(a, float)) for a in (x0, v0, y0)])
    for _ in range(n_shoot):
        J, (z1, _) = shoot(z, float(omega), mats, data)
        r = z1 - z
        if float(jnp.abs(r).max()) <= 1e-11 * float(jnp.abs(z).max()):
            break
        z = z - jnp.linalg.solve(J - jnp.eye(z.size), r)
    J, (z1, (x, T, N)) = shoot(z, float(omega), mats, data)
    t = 2 * np.pi / omega / steps_per_period * np.arange(1, steps_per_period + 1)
    return t, np.asarray(x), np.asarray(T), np.asarray(N), float(jnp.abs(z1 - z).max() / jnp.abs(z).max()), \
        np.linalg.eigvals(np.asarray(J))


@functools.lru_cache(maxsize=None)
def _newmark_program(steps: int, n_newton: int):
    """One compiled period of Newmark steps, ``(z, ω, (M, C, K), data) -> (∂P/∂z, (P(z), samples))``."""
    import jax
    import jax.numpy as jnp

    def period(z, omega, mats, data):
        M, C, K = mats
        fc, fs, Wt, Wn, kt, kn, mu, n0 = data
        law = lambda x, y: _contact_force(x, y, Wt, Wn, kt, kn, mu, n0)
        n, dt = M.shape[0], 2 * jnp.pi / omega / steps
        Keff = 4 / dt ** 2 * M + 2 / dt * C + K
        f = lambda t: fc * jnp.cos(omega * t) + fs * jnp.sin(omega * t)

        def step(state, i):
            x, v, a, y = state
            rhs = f((i + 1) * dt) + M @ (4 / dt ** 2 * x + 4 / dt * v + a) + C @ (2 / dt * x + v)
            g = lambda x1: Keff @ x1 + law(x1, y)[0] - rhs
            x1 = jax.lax.fori_loop(0, n_newton, lambda _, s: s - jnp.linalg.solve(jax.jacfwd(g)(s), g(s)),
                                   x + dt * v + dt ** 2 / 4 * a)
            _, y1, T1, N1 = law(x1, y)
            a1 = 4 / dt ** 2 * (x1 - x - dt * v) - a
            return (x1, v + dt / 2 * (a + a1), a1, y1), (x1, T1, N1)

        x, v, y = z[:n], z[n:2 * n], z[2 * n:]
        F, y, _, _ = law(x, y)
        a = jnp.linalg.solve(M, f(0.0) - C @ v - K @ x - F)
        (x, v, _, y), out = jax.lax.scan(step, (x, v, a, y), jnp.arange(steps, dtype=float))
        z1 = jnp.concatenate([x, v, y])
        return z1, (z1, out)

    return jax.jit(jax.jacfwd(period, has_aux=True))


def march_loop_3d(ut, N, kt, mu, recontact=None, max_periods=500):
    """Tangential force samples (n, 2) of the steady loop of a slider in a circular cone |T| ≤ μN: the radial
    return map d = u_j − y, y ← u_j − d·min(1, ρ_j/|d|), ρ_j = μN_j/kt, marched sample by sample in plain Python
    floats, period after period from the centre of the box max(u − ρ) ≤ y ≤ min(u + ρ) until the slider at the
    period's end repeats to 1e-15 of the motion (the centre itself when it never leaves the cone). ``recontact``:
    ``(v, u)`` callables of θ as in :func:`march_loop` (u returns the two components): the last open sample before
    each re-contact holds the slider at u_t of the re-contact angle (Brent's method on v)."""
    import math

    n = ut.shape[0]
    rho = mu * np.maximum(N, 0.0) / kt
    target = ut.copy()
    if recontact is not None:
        v, u = recontact
        dth = 2 * np.pi / n
        open_ = N <= 0
        for j in np.where(open_ & ~np.roll(open_, -1))[0]:
            a, b = j * dth, (j + 1) * dth
            if v(a) < 0 < v(b):
                target[j] = u(brentq(v, a, b, xtol=1e-15))
    tx, ty, rr = target[:, 0].tolist(), target[:, 1].tolist(), rho.tolist()
    y = [0.5 * (max(tx[j] - rr[j] for j in range(n)) + min(tx[j] + rr[j] for j in range(n))),
         0.5 * (max(ty[j] - rr[j] for j in range(n)) + min(ty[j] + rr[j] for j in range(n)))]
    scale = float(np.abs(ut).max() + rho.max())
    T = np.empty((n, 2))
    for _ in range(max_periods):
        y_start = list(y)
        for j in range(n):
            dx, dy = tx[j] - y[0], ty[j] - y[1]
            norm = math.hypot(dx, dy)
            if norm > rr[j]:
                f = rr[j] / norm
                dx, dy = dx * f, dy * f
            y = [tx[j] - dx, ty[j] - dy]
            T[j] = kt * dx, kt * dy
        if max(abs(y[0] - y_start[0]), abs(y[1] - y_start[1])) <= 1e-15 * scale:
            return T
    raise RuntimeError("march_loop_3d: the slider did not repeat within max_periods")
