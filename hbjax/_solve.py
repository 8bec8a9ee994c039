r"""``hb.solve``: one periodic solution by Newton (:mod:`hbjax._newton`), differentiable by the
implicit function theorem; the linear response as the default guess; the :class:`Solution` type.
"""

from __future__ import annotations

from functools import partial

import jax
import jax.numpy as jnp
import numpy as np

from . import _validate
from ._jit import jit
from ._newton import Newton, NewtonResult, implicit_root, newton
from ._problem import AbstractProblem, Autonomous, ForcedFRF
from ._pytree import Pytree, is_concrete
from ._residual import external_force, make_basis
from ._results import RESULTS, report
from .fourier import HarmonicBasis, max_abs
from .model import Model


@partial(jit, static_argnames=("basis",))
def linear_guess(model: Model, basis: HarmonicBasis, omega):
    """The linear forced response (elements dropped): exact FRF of ``M, C, K`` at ω."""
    D = jnp.asarray(basis.D)
    eye_r = jnp.eye(basis.n_rows)
    # vec(X K^T) = (I_r ⊗ K) vec(X) in harmonic-major (row-major over (rows, dofs)) layout
    A = jnp.kron(eye_r, model.K) + omega * jnp.kron(D, model.C) + omega**2 * jnp.kron(D @ D, model.M)
    F = basis.as_vector(external_force(model, basis))
    return jnp.linalg.solve(A, F)


class Solution(Pytree):
    """One periodic solution: ``X`` (n_coef,), ``omega``, ``status`` (:class:`hbjax.RESULTS`), ``iterations``."""

    _data = ("X", "omega", "status", "iterations", "residual_norm", "model")
    _static = ("basis",)

    def harmonic_amplitude(self, dof: int = 0, h: int = 1):
        """sqrt(c_h² + s_h²) of DOF ``dof``."""
        return self.basis.harmonic_amplitude(self.X, dof, h)

    def amplitude(self, dof: int = 0):
        """max_t |x_dof(t)|."""
        return max_abs(self.basis, self.basis.as_matrix(self.X)[:, dof])

    def time_series(self, n: int = 256):
        """(t, x) over one period: t (n,), x (n, n_dof)."""
        theta = np.linspace(0, 2 * np.pi, n)
        x = self.basis.synthesis(theta) @ np.asarray(self.basis.as_matrix(self.X))
        return theta / float(self.omega), x

    @property
    def converged(self):
        return self.status == RESULTS.CONVERGED


def _problem_residual(z, args):
    problem, lam, ref = args
    return problem.residual(z, lam, ref)


def correct(problem: AbstractProblem, z0, lam, ref=None, solver: Newton = Newton()) -> NewtonResult:
    """Newton on ``problem.residual(·, λ, ref) = 0`` from z0; the returned ``y`` is differentiable (IFT)."""
    ref = z0 if ref is None else ref
    ref = jax.lax.stop_gradient(ref)
    z0 = jax.lax.stop_gradient(z0)
    res = newton(lambda z: problem.residual(z, jax.lax.stop_gradient(lam), ref), z0, solver)
    z = implicit_root(_problem_residual, res.y, (problem, lam, ref))
    return res.replace(y=z)


@partial(jit, static_argnames=("solver",))
def _solve_compiled(problem: AbstractProblem, z0, lam, solver: Newton):
    return correct(problem, z0, lam, solver=solver)


def solve(
    model: Model,
    omega: float,
    harmonics=5,
    *,
    guess=None,
    n_time: int | None = None,
    solver: Newton | None = None,
    options: Newton | None = None,
    tol: float | None = None,
    max_harmonics: int | None = None,
    throw: bool = False,
    warn: bool = True,
) -> Solution:
    """One periodic solution by Newton (:class:`hbjax.Newton` settings in ``solver``).

    - Forced model: ``omega`` is the excitation frequency; the default guess is the linear response.
    - Autonomous model: ``omega`` is the initial guess of the frequency and ``guess`` (X) is required.

    ``jax.grad`` of any scalar of the result with respect to model parameters uses the implicit
    function theorem. A non-converged solve warns (outside transformations; raises
    :class:`hbjax.HBError` with ``throw=True``; says nothing with ``warn=False``) and reports ``status``
    (:class:`hbjax.RESULTS`). ``options`` is the former name of ``solver``.

    ``harmonics="auto"``: the smallest H whose truncation-error estimate is ≤ ``tol`` (default 1e-3), up to
    ``max_harmonics`` (:func:`hbjax.auto_harmonics`, which also reports the estimates of every trial).
    """
    solver = solver or options or Newton()
    if isinstance(harmonics, str):
        if harmonics != "auto":
            raise ValueError(f"harmonics: expected an int H, a harmonic set or 'auto', got {harmonics!r}")
        from ._truncation import auto_harmonics

        return auto_harmonics(model, omega, tol=tol, max_harmonics=max_harmonics, guess=guess, n_time=n_time,
                              solver=solver).result
    if tol is not None or max_harmonics is not None:
        raise ValueError("tol/max_harmonics: only with harmonics='auto'")
    _validate.finite("omega", omega)
    if is_concrete(omega) and float(np.asarray(omega)) <= 0:
        raise ValueError(f"omega: must be > 0, got {omega}")
    basis = make_basis(model, harmonics, n_time)
    if model.autonomous:
        if guess is None:
            raise ValueError("guess: an autonomous model needs an initial guess X (e.g. from time integration)")
        z0 = jnp.concatenate([jnp.asarray(guess, dtype=float).reshape(-1), jnp.atleast_1d(jnp.asarray(omega, dtype=float))])
        if z0.shape[0] != basis.n_coef + 1:
            raise ValueError(f"guess: expected {basis.n_coef} coefficients for this basis, got {z0.shape[0] - 1}")
        res = _solve_compiled(Autonomous(model, basis), z0, 0.0, solver)
        X, om = res.y[:-1], res.y[-1]
    else:
        z0 = linear_guess(model, basis, omega) if guess is None else jnp.asarray(guess, dtype=float)
        if z0.shape != (basis.n_coef,):
            raise ValueError(f"guess: expected shape ({basis.n_coef},), got {z0.shape}")
        res = _solve_compiled(ForcedFRF(model, basis), z0, jnp.asarray(omega, dtype=float), solver)
        X, om = res.y, jnp.asarray(omega, dtype=float)
    sol = Solution(X=X, omega=om, status=res.status, iterations=res.iterations,
                   residual_norm=res.residual_norm, model=model, basis=basis)
    if is_concrete(res.status) and (warn or throw):
        report(res.status, "hb.solve", throw=throw)
    return sol
