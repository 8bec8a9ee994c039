r"""``hb.shooting``: one periodic orbit by shooting, its start state from an HB orbit, and its FRF.

:func:`shooting` solves :math:`\varphi_T(z_0) = z_0` (:mod:`hbjax._shooting._problem`) by the same Newton as
:func:`hbjax.solve` and returns a :class:`ShootingSolution` with the Floquet multipliers of the orbit (the
eigenvalues of the monodromy matrix, the Jacobian of the period map; :class:`ShootingFloquet`).
:func:`state_of` turns an HB orbit into a shooting start: ``x(0)``, ``ẋ(0)`` from the Fourier series and, for
Jenkins contacts, the slider positions at t = 0 from the play operator of the contact (the slider stays
where it is while :math:`|k(u - y)| \le S`, else it is dragged: :math:`y \leftarrow
\mathrm{clip}(y, u - S/k, u + S/k)`) run over two periods of the sampled relative displacement
(Krasnosel'skii & Pokrovskii, *Systems with Hysteresis*, 1989). :func:`shooting_frf` continues a forced orbit
in ω with :func:`hbjax.continue_branch` (the same engine as :func:`hbjax.frf`).
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np

from .. import _validate
from .._newton import Newton
from .._pytree import Pytree
from .._results import RESULTS, report
from ..model import Model
from ._friction import contacts_of
from ._problem import Integrator, ShootingAutonomous, ShootingFloquet, ShootingForced, monodromy_matrix, \
    principal_multipliers

__all__ = ["ShootingSolution", "shooting", "state_of", "shooting_frf"]


class ShootingSolution(Pytree):
    """One orbit by shooting: ``z`` the state at t = 0 (``[x, v]``, plus the sliders of Jenkins contacts),
    ``omega`` (rad/s), ``status`` (:class:`hbjax.RESULTS`), ``iterations``, ``multipliers`` (the Floquet
    multipliers, by decreasing modulus, without the trivial ones), ``model``, ``problem``."""

    _data = ("z", "omega", "status", "iterations", "multipliers", "model", "problem")
    _static = ()

    @property
    def x0(self):
        return self.z[: self.model.n_dof]

    @property
    def v0(self):
        n = self.model.n_dof
        return self.z[n:2 * n]

    @property
    def stable(self) -> bool:
        return bool(np.all(np.abs(np.asarray(self.multipliers)) <= 1.0 + 1e-6))

    @property
    def converged(self) -> bool:
        return int(self.status) == RESULTS.CONVERGED

    def time_series(self):
        """``(t, x, v)`` at the ends of the integrator's equal steps over one period (t (n_steps,), x, v
        (n_steps, n_dof))."""
        xs, vs = _period_samples(self.problem, jnp.asarray(self.z), jnp.asarray(self.omega))
        n = xs.shape[0]
        T = 2 * np.pi / float(self.omega)
        return T * np.arange(1, n + 1) / n, np.asarray(xs), np.asarray(vs)

    def harmonic_amplitude(self, dof: int = 0, h: int = 1) -> float:
        """|c_h + i s_h| of ``x_dof`` from the equal-step samples (exact for harmonics below half their number)."""
        _, x, _ = self.time_series()
        c = np.fft.rfft(x[:, dof]) / x.shape[0]
        return float(2 * np.abs(c[h]))


def play_sliders(model: Model, x_samples, theta):
    """Slider positions at θ = 0 of every Jenkins contact of ``model`` for the periodic motion sampled at
    ``x_samples`` (k, n) on the angles ``theta`` (k,) in [0, 2π): the play operator (module notes) run over
    two periods from the centre of the first admissible interval; (m,) array (empty without contacts)."""
    arrays, _ = contacts_of(model)
    if arrays is None:
        return np.zeros(0)
    W, kd, S0, A, B, Cp = (np.asarray(a) for a in arrays)
    hn = np.arange(1, A.shape[1] + 1)
    x = np.asarray(x_samples)
    S = S0[None] * (1 + np.cos(np.outer(theta, hn)) @ A.T + np.sin(np.outer(theta, hn)) @ B.T) + x @ Cp.T
    u = x @ W.T
    y = u[0].copy()
    for _ in range(2):
        for k in list(range(1, len(theta))) + [0]:
            y = np.clip(y, u[k] - S[k] / kd, u[k] + S[k] / kd)
    return y


def state_of(solution, n_samples: int = 4096) -> np.ndarray:
    """The shooting start ``z0`` of an HB orbit (:class:`hbjax.Solution`, forced): ``[x(0), ẋ(0)]`` and the
    sliders at t = 0 of the Jenkins contacts (module notes)."""
    basis, model = solution.basis, solution.model
    Xm = np.asarray(basis.as_matrix(solution.X))
    theta = 2 * np.pi * np.arange(n_samples) / n_samples
    S = np.asarray(basis.synthesis(theta))
    x = S @ Xm
    v = float(solution.omega) * (S @ (np.asarray(basis.D) @ Xm))
    return np.concatenate([x[0], v[0], play_sliders(model, x, theta)])


def _problem(model: Model, integrator):
    return ShootingAutonomous(model, integrator) if model.autonomous else ShootingForced(model, integrator)


@jax.jit
def _period_samples(problem, z, omega):
    return problem.period(z, problem.model, omega, save=True)[4]


@jax.jit
def _multipliers(problem, z, omega):
    model = problem.model
    Phi, slipped = monodromy_matrix(problem, z, model, omega)
    return principal_multipliers(Phi, slipped, problem.n_contacts, problem.autonomous)


def shooting(model: Model, omega: float, guess=None, *, integrator: Integrator | None = None,
             solver: Newton | None = None, throw: bool = False, warn: bool = True) -> ShootingSolution:
    r"""One periodic orbit by shooting on the period map (module notes of :mod:`hbjax._shooting`).

    - ``model``: forced (T = 2π/ω, ``omega`` the excitation frequency in rad/s) or autonomous (``omega``
      the guess of the orbit's frequency; the phase condition is the Poincaré section through the guess).
    - ``guess``: the state at t = 0 (``z0``, length 2n plus one slider per Jenkins contact) or an HB
      :class:`hbjax.Solution` (converted by :func:`state_of`); default for a forced model: the HB orbit of
      :func:`hbjax.solve` at 7 harmonics. An autonomous model needs a guess.
    - ``integrator``: :class:`hbjax.ShootingIntegrator` (diffrax Dormand–Prince 8(7), 256 equal steps per
      period for a smooth model; RK4 with located stick/slip events, 2048 steps, for Jenkins friction).

    Returns a :class:`ShootingSolution` whose ``multipliers`` are the eigenvalues of the monodromy matrix
    (forward-mode derivative of the period map: the variational equations on the same steps).
    """
    from .._solve import Solution, solve_compiled, solve

    if not isinstance(model, Model):
        raise ValueError(f"model: expected hb.Model, got {type(model).__name__}")
    _validate.positive("omega", omega)
    om = float(omega)
    problem = _problem(model, integrator)
    nz = problem.n_state
    if guess is None:
        if model.autonomous:
            raise ValueError("guess: an autonomous orbit needs a guess (a state z0 or an HB hb.Solution)")
        guess = solve(model, om, 7, warn=False)
    if isinstance(guess, Solution):
        if guess.model.n_dof != model.n_dof:
            raise ValueError(f"guess: an hb.Solution of a {guess.model.n_dof}-DOF model, this one has {model.n_dof}")
        z0 = state_of(guess.replace(model=model))
    else:
        z0 = np.asarray(guess, dtype=float)
        if z0.shape != (nz,):
            raise ValueError(f"guess: expected a state of shape ({nz},) (x, v{', sliders' if problem.friction else ''}),"
                             f" got {z0.shape}")
    solver = solver or Newton()
    if model.autonomous:
        y0 = jnp.append(jnp.asarray(z0), om)
        res = solve_compiled(problem, y0, 0.0, solver)
        z, om_out = res.y[:-1], res.y[-1]
    else:
        res = solve_compiled(problem, jnp.asarray(z0), jnp.asarray(om), solver)
        z, om_out = res.y, jnp.asarray(om)
    mu = _multipliers(problem, z, om_out)
    status = RESULTS(int(res.status))
    out = ShootingSolution(z=np.asarray(z), omega=float(om_out), status=status, iterations=int(res.iterations),
                           multipliers=np.asarray(mu), model=model, problem=problem)
    if warn or throw:
        report(status, "hb.shooting", throw=throw)
    return out


def shooting_frf(model: Model, omega: tuple[float, float], *, start=None, integrator: Integrator | None = None,
                 **continuation):
    """Forced response over ``omega = (ω_min, ω_max)`` by shooting, continued by :func:`hbjax.continue_branch`
    from ``start`` (a :class:`ShootingSolution` inside the range; default: :func:`shooting` at ω_min).
    ``continuation``: the keywords of :func:`hbjax.continue_branch` (``palc``, ``events``, ``max_points``, ...).
    ``hb.stability(branch, method=hb.ShootingFloquet())`` adds the multipliers and the Floquet events."""
    from .._continuation import continue_branch

    if model.autonomous:
        raise ValueError("model: shooting_frf needs a forced model")
    lo, hi = _validate.interval("omega", omega)
    if start is None:
        start = shooting(model, lo, integrator=integrator)
        if not start.converged:
            return continue_branch(ShootingForced(model, integrator), np.append(start.z, lo), (lo, hi),
                                   max_points=1, **continuation)
    elif not isinstance(start, ShootingSolution):
        raise ValueError(f"start: expected an hb.ShootingSolution, got {type(start).__name__}")
    elif start.model.n_dof != model.n_dof or start.z.shape[0] != ShootingForced(model, integrator).n_state:
        raise ValueError("start: a shooting solution of another model (its state has the wrong shape)")
    problem = ShootingForced(model, integrator)
    return continue_branch(problem, np.append(start.z, start.omega), (lo, hi),
                           where="continuation (hb.shooting_frf)", **continuation)


__all__ += ["ShootingFloquet", "Integrator", "play_sliders"]
