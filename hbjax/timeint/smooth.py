r"""Time integration of smooth models, steady states, and HB initial guesses from them.

For any :class:`hbjax.Model` whose elements have an instantaneous force law (``time_force``):

.. math::  \dot x = v, \qquad M\dot v = f_c\cos\omega t + f_s\sin\omega t - Cv - Kx
           - \sum_e f_e(x, v, \omega t)

integrated by diffrax (Kidger, *On Neural Differential Equations*, 2021) with an adaptive
explicit Runge–Kutta pair (default Dormand–Prince 8(7), PID step control, tight tolerances).
Every function takes a batch of initial conditions (leading axis) and runs as one vmapped,
compiled call. Times are in the model's time unit (τ = ω0 t for :func:`hbjax.models.ring`).

- :func:`integrate`: trajectories sampled at given times.
- :func:`flow`: the end state after a time span; :func:`monodromy`: its Jacobian by forward-mode
  autodiff through the solver (the variational equations, integrated with the same steps), the
  monodromy matrix when the span is one period of a periodic orbit.
- :func:`steady_state`: integrate a settling time, detect the period from upward zero crossings
  of the most active DOF, check stationarity (amplitudes of two successive windows agree, the
  state returns after one period), and sample one period on an exact grid whose real DFT is an
  HB coefficient vector (:mod:`hbjax.fourier` layout) with frequency ω = 2π/T.
- :func:`to_solutions`: the Newton polish of those guesses with :func:`hbjax.solve`.
"""

from __future__ import annotations

from functools import partial

import jax
import jax.numpy as jnp
import numpy as np

from .. import _validate
from .._jit import jit
from .._pytree import Pytree
from .._results import Status
from ..fourier import HarmonicBasis, as_harmonic_set
from ..model import Model

__all__ = ["vector_field", "integrate", "flow", "monodromy", "steady_state", "SteadyState", "SteadyStatus",
           "to_solutions", "Trajectory"]

# diffrax is imported where a program using it is traced: its import (~0.3 s on this machine) is not paid by `import hbjax`
_SOLVERS = {"dopri8": "Dopri8", "dopri5": "Dopri5", "tsit5": "Tsit5"}


class SteadyStatus(Status):
    """Outcome of :func:`steady_state` per initial condition (a :class:`hbjax._results.Status`: ``.ok`` for
    PERIODIC, ``.label``, ``.message``)."""

    #: stationary periodic oscillation, period detected
    PERIODIC = 0, "periodic steady state"
    #: decayed to the static equilibrium (all amplitudes below ``rest_tol``)
    AT_REST = 1, "at rest (the motion decayed)"
    #: amplitudes still drifting or the state does not return after one period
    NOT_STEADY = 2, "not steady: integrate longer (t_settle) or the motion is not periodic"
    #: fewer than two upward zero crossings in the window
    NO_PERIOD = 3, "no period detected in the window: integrate longer or widen the window"
    #: diffrax did not reach the end time (max_steps)
    SOLVER_FAILED = 4, "the integrator hit max_steps: raise max_steps or loosen rtol"


def _check_smooth(model: Model):
    if not isinstance(model, Model):
        raise ValueError(f"model: expected hb.Model, got {type(model).__name__}")
    for i, e in enumerate(model.elements):
        if e.hysteretic:
            raise ValueError(f"model.elements[{i}] ({type(e).__name__}) is hysteretic: no instantaneous force law; "
                             "use the friction integrators in hbjax.timeint")


def vector_field(model: Model, omega=1.0):
    """``f(t, y, args)`` for ``y = [x, v]`` (2n,): first-order form of the model (ω: forcing frequency)."""
    n = model.n_dof

    def f(t, y, args):
        x, v = y[:n], y[n:]
        th = omega * t
        force = model.force * jnp.cos(th) + model.force_sin * jnp.sin(th) - model.C @ v - model.K @ x
        for e in model.elements:
            force = force - e.time_force(x[None], v[None], jnp.atleast_1d(th))[0]
        return jnp.concatenate([v, jnp.linalg.solve(model.M, force)])

    return f


def _solve(model, y0, t0, t1, saveat, omega, rtol, atol, solver, max_steps, adjoint=None, n_steps=None):
    """diffrax solve: adaptive (PID controller, ``rtol``/``atol``) or ``n_steps`` equal steps."""
    import diffrax

    term = diffrax.ODETerm(vector_field(model, omega))
    kw = {} if adjoint is None else {"adjoint": adjoint}
    if n_steps is None:
        control, dt0 = diffrax.PIDController(rtol=rtol, atol=atol, dtmin=None), None
    else:
        control, dt0 = diffrax.ConstantStepSize(), (t1 - t0) / n_steps
        max_steps = max(max_steps, int(n_steps) + 1)
    return diffrax.diffeqsolve(term, getattr(diffrax, _SOLVERS[solver])(), t0, t1, dt0, y0, saveat=saveat, stepsize_controller=control,
                               max_steps=max_steps, throw=False, **kw)


class Trajectory(Pytree):
    """Sampled trajectories: ``t`` (m,), ``x``, ``v`` (batch, m, n), ``ok`` (batch,) solver reached the end."""

    _data = ("t", "x", "v", "ok")


def _states(model, x0, v0):
    n = model.n_dof
    x0 = jnp.atleast_2d(jnp.asarray(x0, dtype=float))
    v0 = jnp.zeros_like(x0) if v0 is None else jnp.atleast_2d(jnp.asarray(v0, dtype=float))
    if x0.shape[-1] != n or v0.shape != x0.shape:
        raise ValueError(f"x0, v0: expected shape (batch, {n}) (or ({n},)), got {x0.shape} and {v0.shape}")
    _validate.finite("x0", x0)
    _validate.finite("v0", v0)
    return jnp.concatenate([x0, v0], axis=1)


def _check_tol(rtol, atol, solver):
    _validate.positive("rtol", rtol)
    _validate.positive("atol", atol)
    if solver not in _SOLVERS:
        raise ValueError(f"solver: choose one of {sorted(_SOLVERS)}, got {solver!r}")


@partial(jit, static_argnames=("solver", "max_steps"))
def _integrate_batch(model, Y0, ts, omega, rtol, atol, solver, max_steps):
    import diffrax

    def one(y0):
        sol = _solve(model, y0, ts[0], ts[-1], diffrax.SaveAt(ts=ts), omega, rtol, atol, solver, max_steps)
        return sol.ys, sol.result == diffrax.RESULTS.successful

    return jax.vmap(one)(Y0)


def integrate(model: Model, x0, v0=None, t_span=(0.0, 100.0), *, ts=None, n_samples: int = 1000, omega=1.0,
              rtol=1e-10, atol=1e-12, solver: str = "dopri8", max_steps: int = 1_000_000) -> Trajectory:
    """Integrate ``model`` from ``(x0, v0)`` (each (n,) or (batch, n)) over ``t_span``, one vmapped call.

    Samples at ``ts`` (default ``n_samples`` equidistant times spanning ``t_span``); ``omega`` is the
    forcing frequency of a forced model (ignored by autonomous ones). Tolerances are diffrax's
    PID controller ``rtol``/``atol``; ``ok`` is False where the solver stopped early.
    """
    _check_smooth(model)
    _check_tol(rtol, atol, solver)
    Y0 = _states(model, x0, v0)
    t0, t1 = _validate.interval("t_span", t_span)
    ts = jnp.linspace(t0, t1, int(n_samples)) if ts is None else jnp.asarray(ts, dtype=float)
    ys, ok = _integrate_batch(model, Y0, ts, jnp.asarray(omega, dtype=float), rtol, atol, solver, int(max_steps))
    n = model.n_dof
    return Trajectory(t=ts, x=ys[..., :n], v=ys[..., n:], ok=ok)


@partial(jit, static_argnames=("solver", "max_steps", "n_steps"))
def _flow_batch(model, Y0, t0, t1, omega, rtol, atol, solver, max_steps, n_steps=None):
    import diffrax

    def one(y0):
        sol = _solve(model, y0, t0, t1, diffrax.SaveAt(t1=True), omega, rtol, atol, solver, max_steps,
                     n_steps=n_steps)
        return sol.ys[-1], sol.result == diffrax.RESULTS.successful

    return jax.vmap(one)(Y0)


def flow(model: Model, x0, v0=None, t_span=(0.0, 1.0), *, omega=1.0, rtol=1e-10, atol=1e-12,
         solver: str = "dopri8", max_steps: int = 1_000_000, n_steps: int | None = None):
    """End states ``(batch, 2n)`` = [x, v] at ``t_span[1]``, and ``ok`` (batch,); ``n_steps``: equal steps
    instead of the adaptive ones."""
    _check_smooth(model)
    _check_tol(rtol, atol, solver)
    t0, t1 = _validate.interval("t_span", t_span)
    return _flow_batch(model, _states(model, x0, v0), t0, t1, jnp.asarray(omega, dtype=float), rtol, atol,
                       solver, int(max_steps), None if n_steps is None else int(n_steps))


@partial(jit, static_argnames=("solver", "max_steps", "n_steps"))
def _monodromy_batch(model, Y0, t0, t1, omega, rtol, atol, solver, max_steps, n_steps=None):
    import diffrax

    def end(y0):
        sol = _solve(model, y0, t0, t1, diffrax.SaveAt(t1=True), omega, rtol, atol, solver, max_steps,
                     adjoint=diffrax.ForwardMode(), n_steps=n_steps)
        return sol.ys[-1]

    return jax.vmap(jax.jacfwd(end))(Y0)


def monodromy(model: Model, x0, v0=None, period=2 * np.pi, *, t0=0.0, omega=1.0, rtol=1e-11, atol=1e-13,
              solver: str = "dopri8", max_steps: int = 1_000_000, n_steps: int | None = None):
    """Jacobian ``∂y(t0 + period)/∂y(t0)`` (batch, 2n, 2n) of the flow, y = [x, v].

    At a point of a periodic orbit and ``period`` = its period this is the monodromy matrix: its
    eigenvalues are the Floquet multipliers (one of them 1 for an autonomous orbit). Computed by
    ``jax.jacfwd`` through diffrax (``ForwardMode`` adjoint), i.e. the variational equations;
    ``n_steps``: equal steps instead of the adaptive ones.
    """
    _check_smooth(model)
    _check_tol(rtol, atol, solver)
    _validate.positive("period", period)
    return _monodromy_batch(model, _states(model, x0, v0), jnp.asarray(t0, dtype=float),
                            jnp.asarray(t0 + period, dtype=float), jnp.asarray(omega, dtype=float), rtol, atol,
                            solver, int(max_steps), None if n_steps is None else int(n_steps))


# -- steady states -------------------------------------------------------------------------------
class SteadyState(Pytree):
    """Per initial condition (leading batch axis):

    - ``status`` (:class:`SteadyStatus`), ``period`` T and ``omega`` = 2π/T (model time units);
    - ``X``: HB coefficient vector of the last period (basis ``basis``; time origin = ``y``'s time);
    - ``y``: the state [x, v] at the start of that period; ``amplitude`` (n,): max |x_i| over it;
    - ``drift``: relative change of the amplitudes between two successive windows;
    - ``return_error``: ‖y(T) − y(0)‖∞ / max amplitude over the sampled period.
    """

    _data = ("status", "period", "omega", "X", "y", "amplitude", "drift", "return_error")
    _static = ("basis",)

    @property
    def periodic(self):
        return np.asarray(self.status) == SteadyStatus.PERIODIC


@partial(jit, static_argnames=("basis", "n_window", "samples", "solver", "max_steps"))
def _steady_batch(model, Y0, t_settle, period_guess, rest_tol, steady_tol, omega, rtol, atol, basis, n_window,
                  samples, solver, max_steps):
    import diffrax

    n = model.n_dof
    m = n_window * samples
    grid = jnp.arange(m + 1) / m
    # the DFT of one period sampled at m points (the period grid reuses the window's shape)
    E_inv = jnp.asarray(HarmonicBasis(basis.harmonics, n, m).E_inv)

    def period_of(tw, xw):
        d = jnp.argmax(jnp.max(jnp.abs(xw), axis=0))
        u = xw[:, d] - 0.5 * (jnp.max(xw[:, d]) + jnp.min(xw[:, d]))
        up = (u[:-1] < 0) & (u[1:] >= 0)
        frac = u[:-1] / jnp.where(up, u[:-1] - u[1:], 1.0)
        tc = tw[:-1] + frac * (tw[1:] - tw[:-1])
        count = jnp.sum(up)
        t_first = jnp.min(jnp.where(up, tc, jnp.inf))
        t_last = jnp.max(jnp.where(up, tc, -jnp.inf))
        return jnp.where(count >= 2, (t_last - t_first) / jnp.maximum(count - 1, 1), period_guess), count

    def one(y0):
        # phase 0: settle and sample a window of n_window guessed periods; phase 1: one detected period.
        # One diffeqsolve inside a scan of length 2 keeps a single copy of the solver in the program.
        def body(carry, k):
            y_start, t_start, T = carry
            ts = jnp.where(k == 0, t_settle + period_guess * n_window * grid, t_start + T * grid)
            t0 = jnp.where(k == 0, 0.0, t_start)
            sol = _solve(model, y_start, t0, ts[-1], diffrax.SaveAt(ts=ts), omega, rtol, atol, solver, max_steps)
            T_new, count = period_of(ts, sol.ys[:, :n])
            T_next = jnp.where(k == 0, T_new, T)
            return (sol.ys[-1], ts[-1], T_next), (sol.ys, sol.result == diffrax.RESULTS.successful, count)

        (_, _, T), (ys, ok, counts) = jax.lax.scan(body, (y0, jnp.asarray(0.0), period_guess), jnp.arange(2))
        xw = ys[0, :, :n]
        half = m // 2
        amp1 = jnp.max(jnp.abs(xw[:half]), axis=0)
        amp2 = jnp.max(jnp.abs(xw[half:]), axis=0)
        amax = jnp.max(amp2)
        drift = jnp.max(jnp.abs(amp2 - amp1)) / jnp.maximum(amax, 1e-300)
        yp = ys[1]
        xp = yp[:-1, :n]
        ret = jnp.max(jnp.abs(yp[-1] - yp[0])) / jnp.maximum(jnp.max(jnp.abs(xp)), 1e-300)
        X = (E_inv @ xp).reshape(-1)
        amp = jnp.max(jnp.abs(xp), axis=0)
        status = jnp.select(
            [~jnp.all(ok), amax < rest_tol, counts[0] < 2, (drift > steady_tol) | (ret > steady_tol)],
            [SteadyStatus.SOLVER_FAILED, SteadyStatus.AT_REST, SteadyStatus.NO_PERIOD, SteadyStatus.NOT_STEADY],
            SteadyStatus.PERIODIC,
        )
        return status, T, 2 * jnp.pi / T, X, yp[0], amp, drift, ret

    return jax.vmap(one)(Y0)


def steady_state(model: Model, x0, v0=None, *, harmonics=(1, 3, 5), t_settle=400.0, period_guess=2 * np.pi,
                 n_window: int = 8, samples: int = 64, rest_tol=1e-6, steady_tol=1e-3, omega=1.0,
                 rtol=1e-10, atol=1e-12, solver: str = "dopri8", max_steps: int = 1_000_000) -> SteadyState:
    """Steady states reached from a batch of initial conditions, with HB guesses (one vmapped call).

    1. integrate to ``t_settle``; 2. sample a window of ``n_window·period_guess`` (``samples`` per
    guessed period); the period T is the mean spacing of the upward zero crossings of the most
    active DOF; the state is steady when its amplitudes in the two halves of the window agree to
    ``steady_tol`` (relative) and it returns after T to ``steady_tol``; 3. integrate one more period
    sampled at ``t_k = kT/(n_window·samples)`` and take the real DFT: ``X`` on the harmonic set ``harmonics``
    (frequency ω = 2π/T), the initial guess for :func:`hbjax.solve`. ``omega``: forcing frequency
    of a forced model (for those the period is 2π/ω; pass ``period_guess`` accordingly).
    """
    _check_smooth(model)
    _check_tol(rtol, atol, solver)
    _validate.positive("t_settle", t_settle)
    _validate.positive("period_guess", period_guess)
    _validate.positive("steady_tol", steady_tol)
    _validate.positive("rest_tol", rest_tol)
    hs = as_harmonic_set(harmonics)
    if samples <= 2 * max(hs):
        raise ValueError(f"samples: must exceed 2*H_max = {2 * max(hs)}, got {samples}")
    if n_window < 4:
        raise ValueError(f"n_window: need at least 4 guessed periods, got {n_window}")
    basis = HarmonicBasis(hs, model.n_dof, int(samples) * int(n_window))
    out = _steady_batch(model, _states(model, x0, v0), jnp.asarray(t_settle, dtype=float),
                        jnp.asarray(period_guess, dtype=float), rest_tol, steady_tol,
                        jnp.asarray(omega, dtype=float), rtol, atol, basis, int(n_window), int(samples), solver,
                        int(max_steps))
    out = [np.asarray(o) for o in out]
    return SteadyState(**dict(zip(SteadyState._data, out)), basis=basis)


def to_solutions(model: Model, steady: SteadyState, *, harmonics=None, only_periodic: bool = True):
    """Newton-polish the steady states into :class:`hbjax.Solution` s of the autonomous ``model``.

    ``harmonics``: the HB set (default: the set of the steady-state guesses; a different set takes
    the guess's matching coefficients, zeros elsewhere). Returns a list with ``None`` where the
    steady state was not periodic (``only_periodic``).
    """
    from .._residual import make_basis
    from .._solve import solve

    if not model.autonomous:
        raise ValueError("to_solutions: the model must be autonomous (its frequency is an unknown)")
    src = steady.basis
    hs = src.harmonics if harmonics is None else as_harmonic_set(harmonics)
    dst = make_basis(model, hs)
    out = []
    for i in range(np.asarray(steady.status).shape[0]):
        if only_periodic and int(steady.status[i]) != SteadyStatus.PERIODIC:
            out.append(None)
            continue
        Xs = np.asarray(steady.X[i]).reshape(src.n_rows, src.n_dof)
        G = np.zeros((dst.n_rows, dst.n_dof))
        for h in dst.harmonics:
            if h in src.harmonics:
                G[dst.cos_row(h)] = Xs[src.cos_row(h)]
                if h > 0:
                    G[dst.sin_row(h)] = Xs[src.sin_row(h)]
        out.append(solve(model, omega=float(steady.omega[i]), harmonics=hs, guess=G.reshape(-1), warn=False))
    return out
