r"""Newmark time integration with a stick/slip state machine for massless Jenkins elements (thesis §8.3.1).

System :math:`M\ddot x + C\dot x + Kx + f_{nl}(x, \dot x, \omega t) + \sum_j T_j w_j = f_c\cos\omega t
+ f_s\sin\omega t`, :math:`f_{nl}` the smooth elements (polynomials: any element with a time-domain law), each
:math:`T_j` a massless Jenkins element (:class:`hbjax.elements.Jenkins`): spring :math:`k_d` in
series with a Coulomb slider, slip force :math:`S_j(t) = S_0(1 + \sum_h a_h\cos h\omega t + b_h\sin
h\omega t) + c_j\cdot x` (prescribed normal load, optional wedge coupling).

Newmark with :math:`\gamma = 1/2`, :math:`\beta_N = 1/4` (average acceleration: unconditionally
stable, no numerical dissipation; Newmark 1959)

.. math::  x_{n+1} = x_n + \Delta t\,\dot x_n + \tfrac{\Delta t^2}{4}(\ddot x_n + \ddot x_{n+1}),\qquad
           \dot x_{n+1} = \dot x_n + \tfrac{\Delta t}{2}(\ddot x_n + \ddot x_{n+1}).

Each step the damper *states* are guessed (the previous ones), the step is solved (linear in
:math:`x_{n+1}` for the guessed states: stick :math:`T = k_d(w\cdot x - y_s)`, slip
:math:`T = \pm S`), and the guess is checked: a stuck damper whose force exceeds :math:`S` slips
in the direction of the force; a slipping damper whose slider would move backwards sticks at its
last position. Until consistent (at most ``n_state_iter`` passes; the count of inconsistent steps
is reported). With smooth elements each solve is Newton on
:math:`K_{eff}x_{n+1} + f_{nl}(x_{n+1}, \dot x_{n+1}(x_{n+1})) = r` (``n_newton`` iterations from
:math:`x_n`; ``∂ẋ_{n+1}/∂x_{n+1} = 2/Δt``).

Steady state (thesis): per cycle, the energy dissipated by the dampers
:math:`\oint T\,dy`, the RMS of the displacements and the RMS of the slider positions each change
by less than ``tol`` (0.1 %) over the last 3 cycles. Everything is one compiled
``lax.while_loop`` over cycles of ``lax.scan`` steps; ``jax.vmap`` over models (parameter sets) works.
"""

from __future__ import annotations

from functools import partial

import jax
import jax.numpy as jnp
import numpy as np

from .._jit import jit
from .._pytree import Pytree
from ..elements.jenkins import AbstractJenkins
from ..model import Model

__all__ = ["newmark_steady", "newmark_transient", "newmark_period_map", "NewmarkResult", "NewmarkHistory"]


def _smooth(model: Model):
    """The elements with a time-domain law (everything but the Jenkins contacts)."""
    out = []
    for i, e in enumerate(model.elements):
        if isinstance(e, AbstractJenkins):
            continue
        if e.hysteretic:
            raise ValueError(f"elements[{i}]: Newmark handles Jenkins friction and smooth elements, got the "
                             f"hysteretic {type(e).__name__}")
        out.append(e)
    return out


def _smooth_force(smooth, x, v, theta):
    """``f_nl(x, ẋ, θ)`` (n,) of the smooth elements at one instant (0 without any)."""
    if not smooth:
        return jnp.zeros_like(x)
    return sum(e.time_force(x[None], v[None], jnp.atleast_1d(theta))[0] for e in smooth)


def _dampers(model: Model):
    els = [e for e in model.elements if isinstance(e, AbstractJenkins)]
    _smooth(model)
    if not els:
        raise ValueError("model: no Jenkins element; use a linear or smooth integrator")
    parts = [e.contact_arrays() for e in els]               # each (W, kd, S0, A, B, coupling), one row per contact
    Hn = max(int(p[3].shape[1]) for p in parts)
    pad = lambda a: jnp.pad(a, ((0, 0), (0, Hn - a.shape[1])))
    W, kd, S0, A, B, Cp = (jnp.concatenate([pad(p[k]) if k in (3, 4) else p[k] for p in parts]) for k in range(6))
    return W, kd, S0, A, B, Cp


def _stepper(model: Model, omega, dt, n_state_iter, n_newton: int = 4):
    W, kd, S0, A, B, Cp = _dampers(model)
    smooth = _smooth(model)
    M, C, K = model.M, model.C, model.K
    hn = jnp.arange(1, A.shape[1] + 1)
    Kbase = 4.0 / dt**2 * M + 2.0 / dt * C + K

    def prescribed(t):
        th = omega * t
        return S0 * (1.0 + jnp.sum(A * jnp.cos(hn * th), -1) + jnp.sum(B * jnp.sin(hn * th), -1))

    def step(state, t1):
        x, v, a, mode, ys, y = state                         # mode: 0 stick, ±1 slip; y: slider position
        F = model.force * jnp.cos(omega * t1) + model.force_sin * jnp.sin(omega * t1)
        Sp = prescribed(t1)
        base_rhs = F + M @ (4.0 / dt**2 * x + 4.0 / dt * v + a) + C @ (2.0 / dt * x + v)

        def solve_for(mode, ys):
            stick = (mode == 0).astype(float)
            sgn = mode.astype(float)
            Keff = Kbase + (W.T * (stick * kd)) @ W + (W.T * sgn) @ Cp
            rhs = base_rhs + W.T @ (stick * kd * ys) - W.T @ (sgn * Sp)
            if not smooth:
                return jnp.linalg.solve(Keff, rhs)

            def r(x1):  # Newmark's v_{n+1}(x_{n+1}) inside the smooth force
                return Keff @ x1 + _smooth_force(smooth, x1, 2.0 / dt * (x1 - x) - v, omega * t1) - rhs

            def newton(x1, _):
                return x1 - jnp.linalg.solve(jax.jacfwd(r)(x1), r(x1)), None

            x1, _ = jax.lax.scan(newton, x, None, length=n_newton)
            return x1

        def check(it_state, _):
            mode_g, ys_g, _, bad = it_state
            x1 = solve_for(mode_g, ys_g)
            u1 = W @ x1
            S1 = Sp + Cp @ x1
            T_stick = kd * (u1 - ys_g)
            y_slip = u1 - mode_g * S1 / kd
            slip_now = (mode_g == 0) & (jnp.abs(T_stick) > S1)
            back = (mode_g != 0) & (mode_g * (y_slip - y) < 0)
            new_mode = jnp.where(slip_now, jnp.sign(T_stick).astype(mode_g.dtype), jnp.where(back, 0, mode_g))
            new_ys = jnp.where(back, y, ys_g)
            changed = jnp.any(slip_now | back)
            return (new_mode, new_ys, x1, bad | changed), changed

        (mode1, ys1, _, _), changed = jax.lax.scan(check, (mode, ys, x, False), None, length=n_state_iter)
        x1 = solve_for(mode1, ys1)
        inconsistent = changed[-1]
        u1 = W @ x1
        S1 = Sp + Cp @ x1
        T = jnp.where(mode1 == 0, kd * (u1 - ys1), mode1 * S1)
        y1 = jnp.where(mode1 == 0, ys1, u1 - T / kd)
        v1 = 2.0 / dt * (x1 - x) - v
        a1 = 4.0 / dt**2 * (x1 - x - dt * v) - a
        return (x1, v1, a1, mode1, ys1, y1), (x1, v1, y1, T, S1, inconsistent)

    return step, W.shape[0]


def _initial(model: Model, m: int, initial=None):
    """Rest, or ``initial = (x0, v0, y0)`` with every slider stuck at y0; a0 from the equation of motion."""
    n = model.n_dof
    if initial is None:
        f0 = model.force - _smooth_force(_smooth(model), jnp.zeros(n), jnp.zeros(n), 0.0)
        return (jnp.zeros(n), jnp.zeros(n), jnp.linalg.solve(model.M, f0), jnp.zeros(m, dtype=jnp.int32),
                jnp.zeros(m), jnp.zeros(m))
    x0, v0, y0 = (jnp.asarray(v, dtype=float) for v in initial)
    W, kd = _dampers(model)[:2]
    T0 = kd * (W @ x0 - y0)
    a0 = jnp.linalg.solve(model.M, model.force - model.C @ v0 - model.K @ x0 - W.T @ T0
                          - _smooth_force(_smooth(model), x0, v0, 0.0))
    return (x0, v0, a0, jnp.zeros(m, dtype=jnp.int32), y0, y0)


class NewmarkResult(Pytree):
    """Steady state by Newmark. ``t`` (N,), ``x`` (N, n), ``v`` (N, n) of the last cycle; ``y``, ``T``, ``S``
    (N, m) slider positions, damper forces and slip forces; ``cycles`` integrated; ``steady`` (bool);
    ``dissipation`` per cycle (m,); ``rms_history`` (max_periods, 3): dissipation, RMS x, RMS y per cycle;
    ``inconsistent_steps`` (steps whose state guess did not settle)."""

    _data = ("t", "x", "v", "y", "T", "S", "cycles", "steady", "dissipation", "history", "inconsistent_steps")

    def harmonic(self, dof: int = 0, h: int = 1):
        """(c_h, s_h) of x_dof over the last cycle, phase θ = ωt as in HB."""
        x = self.x[..., dof]
        n = x.shape[-1]
        th = 2 * np.pi * np.arange(1, n + 1) / n
        return 2 * jnp.mean(x * jnp.cos(h * th), -1), 2 * jnp.mean(x * jnp.sin(h * th), -1)

    def harmonic_amplitude(self, dof: int = 0, h: int = 1):
        c, s = self.harmonic(dof, h)
        return jnp.sqrt(c * c + s * s)

    def max_displacement(self, dof: int = 0):
        return jnp.max(jnp.abs(self.x[..., dof]), -1)


@partial(jit, static_argnames=("steps_per_period", "max_periods", "min_periods", "n_state_iter"))
def newmark_steady(model: Model, omega, *, steps_per_period: int = 1024, max_periods: int = 400,
                   min_periods: int = 6, tol: float = 1e-3, n_state_iter: int = 4) -> NewmarkResult:
    """Integrate from rest until the steady state (changes < ``tol`` over 3 cycles) or ``max_periods``."""
    omega = jnp.asarray(omega, dtype=float)
    period = 2 * np.pi / omega
    N = steps_per_period
    dt = period / N
    step, m = _stepper(model, omega, dt, n_state_iter)
    n = model.n_dof
    state0 = _initial(model, m)

    def cycle(state, k):
        ts = (k * N + jnp.arange(1, N + 1)) * dt
        state, (x, v, y, T, S, inc) = jax.lax.scan(step, state, ts)
        return state, (ts, x, v, y, T, S, inc)

    def metrics(y_prev_last, out):
        ts, x, v, y, T, S, inc = out
        y_all = jnp.concatenate([y_prev_last[None], y], 0)
        Tm = jnp.concatenate([T[:1], T], 0)
        dy = jnp.diff(y_all, axis=0)
        diss = jnp.sum(0.5 * (Tm[1:] + Tm[:-1]) * dy, 0)     # ∮ T dy per damper
        return jnp.stack([jnp.sum(diss), jnp.sqrt(jnp.mean(x**2)), jnp.sqrt(jnp.mean(y**2))]), diss

    def cond(c):
        k, state, last, hist, done, inc = c
        return (~done) & (k < max_periods)

    def body(c):
        k, state, last, hist, done, inc = c
        y_prev = state[5]
        state, out = cycle(state, k)
        met, _ = metrics(y_prev, out)
        hist = hist.at[k].set(met)
        rel = lambda a, b: jnp.abs(a - b) <= tol * jnp.maximum(jnp.abs(b), 1e-12)
        ok3 = jnp.all(jnp.stack([rel(hist[k - i], hist[k - i - 1]) for i in range(3)]))
        done = (k + 1 >= min_periods) & ok3
        return k + 1, state, (out, y_prev), hist, done, inc + jnp.sum(out[-1])

    hist0 = jnp.full((max_periods, 3), jnp.nan)
    zeros_out = (jnp.zeros(N), jnp.zeros((N, n)), jnp.zeros((N, n)), jnp.zeros((N, m)), jnp.zeros((N, m)),
                 jnp.zeros((N, m)), jnp.zeros(N, dtype=bool))
    init = (jnp.asarray(0), state0, (zeros_out, jnp.zeros(m)), hist0, jnp.asarray(False), jnp.asarray(0))
    k, state, (out, y_prev), hist, done, inc = jax.lax.while_loop(cond, body, init)
    ts, x, v, y, T, S, _ = out
    _, diss = metrics(y_prev, out)
    return NewmarkResult(t=ts, x=x, v=v, y=y, T=T, S=S, cycles=k, steady=done, dissipation=diss,
                         history=hist, inconsistent_steps=inc)


class NewmarkHistory(Pytree):
    """Full time history: ``t`` (N,), ``x``, ``v`` (N, n), ``y``, ``T``, ``S`` (N, m), ``inconsistent`` (N,)."""

    _data = ("t", "x", "v", "y", "T", "S", "inconsistent")


@partial(jit, static_argnames=("n_periods", "steps_per_period", "n_state_iter"))
def newmark_transient(model: Model, omega, *, n_periods: int = 60, steps_per_period: int = 256,
                      n_state_iter: int = 4, initial=None) -> NewmarkHistory:
    """Integrate from rest (or from ``initial = (x0, v0, y0)``: displacements, velocities and slider positions,
    the sliders stuck) over ``n_periods`` of 2π/ω and return the whole history (transients, loops, free decay)."""
    omega = jnp.asarray(omega, dtype=float)
    dt = 2 * np.pi / omega / steps_per_period
    step, m = _stepper(model, omega, dt, n_state_iter)
    ts = dt * jnp.arange(1, n_periods * steps_per_period + 1)
    _, (x, v, y, T, S, inc) = jax.lax.scan(step, _initial(model, m, initial), ts)
    return NewmarkHistory(t=ts, x=x, v=v, y=y, T=T, S=S, inconsistent=inc)


def newmark_period_map(model: Model, omega, *, steps_per_period: int = 1024, n_state_iter: int = 4):
    """Period map ``P(u0)`` of the Newmark stick/slip integrator (:mod:`hbjax.timeint.newmark`).

    State ``u = [x, v, y]`` (n DOFs, n DOFs, m slider positions) at ``t ≡ 0 (mod T)``. The start
    of each map evaluation is made consistent: a damper whose trial force ``k_d(w·x − y)`` stays
    within the slip force sticks at ``y``; otherwise it slips (``T = ±S``) and its slider is
    re-placed at ``u ∓ S/k_d``. The acceleration follows from the equations of motion. Returns a
    jitted function ``P`` for :func:`hbjax.fd_monodromy`. Note: stick/slip transitions fall on time
    steps, so the derivative of P misses the transition-time sensitivity at O(Δt): the multipliers
    carry an O(1/steps_per_period) error.
    """
    omega = jnp.asarray(omega, dtype=float)
    N = int(steps_per_period)
    dt = 2 * jnp.pi / omega / N
    step, m = _stepper(model, omega, dt, int(n_state_iter))
    W, kd, S0, A, B, Cp = _dampers(model)
    smooth = _smooth(model)
    n = model.n_dof

    @jit
    def P(u0):
        x, v, y = u0[:n], u0[n:2 * n], u0[2 * n:]
        S = S0 * (1.0 + jnp.sum(A, -1)) + Cp @ x          # slip force at θ = 0 (cos terms = 1, sin = 0)
        T_trial = kd * (W @ x - y)
        slip = jnp.abs(T_trial) > S
        mode = jnp.where(slip, jnp.sign(T_trial), 0).astype(jnp.int32)
        T = jnp.where(slip, jnp.sign(T_trial) * S, T_trial)
        y = jnp.where(slip, W @ x - T / kd, y)
        a = jnp.linalg.solve(model.M, model.force - model.C @ v - model.K @ x - W.T @ T
                             - _smooth_force(smooth, x, v, 0.0))
        state = (x, v, a, mode, y, y)
        ts = dt * jnp.arange(1, N + 1)
        (x1, v1, _, _, _, y1), _ = jax.lax.scan(step, state, ts)
        return jnp.concatenate([x1, v1, y1])

    return P
