"""Newmark time marching of the Coulomb oscillator with a stick/slip state machine (thesis §7.4.3, eqs 7.18-7.19).

Same dimensionless model as :mod:`hbjax.timeint.coulomb.exact` (m = k = Q1 = 1, τ = ω_n t):

    v'' + 2ξ v' + v = sin(Ωτ) - sign(v') β n(τ),   n(τ) = 1 + η sin(Ωτ + δ)

Average-acceleration Newmark (γ = 1/2, β_N = 1/4: unconditionally stable, no numerical damping):

    v'_{i+1} = v'_i + Δτ/2 (a_i + a_{i+1}),    v_{i+1} = v_i + Δτ v'_i + Δτ²/4 (a_i + a_{i+1})

Each step starts from the previous state (guess) and is checked:

* slip s: the implicit step is solved with the friction force sβn(τ_{i+1}); if the new velocity has the wrong sign,
  the velocity zero inside the step is placed by linear interpolation of v', the step is split there, the mass is
  brought to rest and the new state is chosen from the force: reversal if |sin Ωτ - v| > βn, stick otherwise;
* stick: v and v' = 0 are kept if |sin Ωτ - v| ≤ βn at the end of the step; otherwise the slip onset is placed by
  linear interpolation of the force excess and the rest of the step is taken in slip.

This is an independent check of the exact solution (it shares none of its closed forms). Steady state: the same
criterion as the exact solver (dissipation per cycle changed < ``tol`` over each of the last two cycles, equal
stop counts). Maxima are sampled at the steps, the dissipation is Σ β n̄ |Δv| (trapezoidal in n).
"""

from __future__ import annotations

import functools
from typing import NamedTuple

import jax
import jax.numpy as jnp
from jax import lax

from ..._jit import jit
from .exact import Params, make_params, over_broadcast_params


class NewmarkResult(NamedTuple):
    max_displacement: jax.Array
    v_max: jax.Array
    v_min: jax.Array
    max_velocity_tau: jax.Array
    dissipation: jax.Array
    stops: jax.Array
    cycles: jax.Array
    status: jax.Array  # 0 converged, 1 max_cycles reached


def _slip_step(p: Params, s, dt, t1, v, vd, a):
    """Implicit average-acceleration step in slip s: returns (v1, vd1, a1)."""
    n1 = 1.0 + p.eta * jnp.sin(p.omega * t1 + p.delta)
    rhs = jnp.sin(p.omega * t1) - s * p.beta * n1
    c = 2.0 * p.xi
    pred_v = v + dt * vd + 0.25 * dt * dt * a
    pred_vd = vd + 0.5 * dt * a
    a1 = (rhs - c * pred_vd - pred_v) / (1.0 + 0.5 * c * dt + 0.25 * dt * dt)
    return pred_v + 0.25 * dt * dt * a1, pred_vd + 0.5 * dt * a1, a1


def _excess(p: Params, t, v):
    """|tangential force on the stuck mass| - friction limit, and the force itself."""
    F = jnp.sin(p.omega * t) - v
    return jnp.abs(F) - p.beta * (1.0 + p.eta * jnp.sin(p.omega * t + p.delta)), F


def _step(p: Params, dt, t, v, vd, a, mode):
    """One checked step from t to t + dt: returns (v, vd, a, mode, entered_stick, W increment)."""
    t1 = t + dt
    n = lambda tt: 1.0 + p.eta * jnp.sin(p.omega * tt + p.delta)  # noqa: E731
    sf = mode.astype(v.dtype)
    # -- slip guess
    v1, vd1, a1 = _slip_step(p, sf, dt, t1, v, vd, a)
    reversed_ = (mode != 0) & (sf * vd1 < 0)
    r = jnp.clip(vd / jnp.where(reversed_, vd - vd1, 1.0), 0.0, 1.0)
    tr = t + r * dt
    vr, _, _ = _slip_step(p, sf, r * dt, tr, v, vd, a)
    ex_r, F_r = _excess(p, tr, vr)
    m_r = jnp.where(ex_r > 0, jnp.sign(F_r), 0.0)
    v2, vd2, a2 = _slip_step(p, m_r, (1.0 - r) * dt, t1, vr, 0.0, 0.0)
    v2 = jnp.where(m_r == 0, vr, v2)
    vd2 = jnp.where(m_r == 0, 0.0, vd2)
    a2 = jnp.where(m_r == 0, 0.0, a2)
    w_slip = p.beta * 0.5 * (n(t) + n(t1)) * jnp.abs(v1 - v)
    w_rev = p.beta * (0.5 * (n(t) + n(tr)) * jnp.abs(vr - v) + 0.5 * (n(tr) + n(t1)) * jnp.abs(v2 - vr))
    # -- stick guess
    ex0, _ = _excess(p, t, v)
    ex1, F1 = _excess(p, t1, v)
    onset = (mode == 0) & (ex1 > 0)
    q = jnp.clip(-ex0 / jnp.where(onset, ex1 - ex0, 1.0), 0.0, 1.0)
    tq = t + q * dt
    _, Fq = _excess(p, tq, v)
    sq = jnp.sign(jnp.where(Fq == 0, F1, Fq))
    v3, vd3, a3 = _slip_step(p, sq, (1.0 - q) * dt, t1, v, 0.0, 0.0)
    w_on = p.beta * 0.5 * (n(tq) + n(t1)) * jnp.abs(v3 - v)

    slip_ok = (mode != 0) & ~reversed_
    out_v = jnp.where(slip_ok, v1, jnp.where(reversed_, v2, jnp.where(onset, v3, v)))
    out_vd = jnp.where(slip_ok, vd1, jnp.where(reversed_, vd2, jnp.where(onset, vd3, 0.0)))
    out_a = jnp.where(slip_ok, a1, jnp.where(reversed_, a2, jnp.where(onset, a3, 0.0)))
    out_m = jnp.where(slip_ok, mode, jnp.where(reversed_, m_r.astype(mode.dtype), jnp.where(onset, sq.astype(mode.dtype), 0)))
    dw = jnp.where(slip_ok, w_slip, jnp.where(reversed_, w_rev, jnp.where(onset, w_on, 0.0)))
    entered = reversed_ & (m_r == 0)
    return out_v, out_vd, out_a, out_m, entered, dw


def simulate_newmark(p: Params, *, steps_per_period: int = 2000, max_cycles: int = 400, min_cycles: int = 4,
                     tol: float = 1e-4) -> NewmarkResult:
    """March from rest to the steady state; Δτ = T/N with N = ceil(steps_per_period·max(1, Ω)/Ω) steps per cycle.

    ``steps_per_period`` counts steps per shortest period (natural or forcing). Scalar ``p``; vmappable.
    """
    f64 = jnp.float64
    T = 2.0 * jnp.pi / p.omega
    N = jnp.ceil(steps_per_period * jnp.maximum(1.0, p.omega) / p.omega).astype(jnp.int32)
    dt = T / N
    z = jnp.zeros((), f64)

    def cycle(c):
        k, v, vd, a, mode, w1, w2, st1, res, done = c

        def step(i, s):
            v, vd, a, mode, W, st, vmax, vmin, vdmax = s
            t = (k * N + i) * dt
            v, vd, a, mode, ent, dw = _step(p, dt, t, v, vd, a, mode)
            return (v, vd, a, mode, W + dw, st + ent.astype(jnp.int32), jnp.maximum(vmax, v), jnp.minimum(vmin, v),
                    jnp.maximum(vdmax, jnp.abs(vd)))

        v, vd, a, mode, W, st, vmax, vmin, vdmax = lax.fori_loop(
            0, N, step, (v, vd, a, mode, z, jnp.zeros((), jnp.int32), v, v, jnp.abs(vd))
        )
        conv = (k + 1 >= min_cycles) & (jnp.abs(W - w1) <= tol * jnp.abs(W) + 1e-13) & (
            jnp.abs(w1 - w2) <= tol * jnp.abs(w1) + 1e-13) & (st == st1)
        res = (jnp.maximum(vmax, -vmin), vmax, vmin, vdmax, W, st)
        return k + 1, v, vd, a, mode, W, w1, st, res, conv

    init = (jnp.zeros((), jnp.int32), z, z, z, jnp.zeros((), jnp.int32), jnp.array(-1.0), jnp.array(-2.0),
            jnp.array(-1), (z, z, z, z, z, jnp.zeros((), jnp.int32)), jnp.array(False))
    out = lax.while_loop(lambda c: (~c[-1]) & (c[0] < max_cycles), cycle, init)
    k, res, done = out[0], out[8], out[9]
    return NewmarkResult(*res[:4], dissipation=res[4], stops=res[5], cycles=k,
                         status=jnp.where(done, 0, 1).astype(jnp.int32))


def newmark_batch(beta, omega, eta=0.0, delta=0.0, xi=0.0, **options) -> NewmarkResult:
    """:func:`simulate_newmark` vmapped over broadcast parameter arrays."""
    return over_broadcast_params(_batched, beta, omega, eta, delta, xi, options)


@functools.partial(jit, static_argnums=(1,))
def _batched(p: Params, options) -> NewmarkResult:
    return jax.vmap(lambda q: simulate_newmark(q, **dict(options)))(p)


def newmark_history(beta, omega, eta=0.0, delta=0.0, xi=0.0, *, cycles: int = 10, steps_per_period: int = 400):
    """Time history from rest over ``cycles`` forcing cycles: numpy arrays (tau, v, vd) (for plots, Fig 7.4)."""
    import numpy as np

    p = make_params(beta, omega, eta, delta, xi)
    N = int(np.ceil(steps_per_period * max(1.0, float(p.omega)) / float(p.omega)))
    dt = 2 * np.pi / float(p.omega) / N
    v, vd, mode = _history(p, jnp.float64(dt), N * cycles)
    tau = dt * np.arange(N * cycles + 1)
    return tau, np.concatenate([[0.0], np.asarray(v)]), np.concatenate([[0.0], np.asarray(vd)])


@functools.partial(jit, static_argnums=(2,))
def _history(p, dt, n):
    z = jnp.zeros((), jnp.float64)

    def f(c, i):
        v, vd, a, mode = c
        v, vd, a, mode, _, _ = _step(p, dt, i * dt, v, vd, a, mode)
        return (v, vd, a, mode), (v, vd, mode)

    _, out = lax.scan(f, (z, z, z, jnp.zeros((), jnp.int32)), jnp.arange(n, dtype=jnp.float64))
    return out
