r"""Newton's method inside ``lax.while_loop``, implicit differentiation, and ``hb.solve``.

Newton: ``J Δ = -R`` with the Jacobian from forward-mode autodiff, a backtracking line search
on ``‖R‖₂`` (Armijo, halving up to 10 times), stop when ``‖Δ‖∞ ≤ xtol·(1 + ‖y‖∞)`` or
``‖R‖∞ ≤ ftol``. The result carries a status code (:class:`NewtonStatus`), never an exception.

Implicit differentiation: at a root, ``R(y*(p), p) = 0`` gives ``dy*/dp = -R_y⁻¹ R_p``; the
converged value is passed through a ``custom_jvp`` whose tangent is that solve, so ``jax.grad``
and ``jax.jvp`` never differentiate the iterations (cf. Blondel et al., *Efficient and Modular
Implicit Differentiation*, NeurIPS 2022).
"""

from __future__ import annotations

import enum
import warnings
from dataclasses import dataclass
from functools import partial
from typing import Callable

import jax
import jax.numpy as jnp
import numpy as np

from . import _validate
from ._pytree import Pytree, is_concrete
from .fourier import HarmonicBasis, max_abs
from .model import Model
from .residual import Problem, external_force, make_basis


class NewtonStatus(enum.IntEnum):
    CONVERGED = 0
    MAX_ITERATIONS = 1
    SINGULAR = 2
    NON_FINITE = 3

    @property
    def message(self) -> str:
        return {
            0: "converged",
            1: "Newton reached its iteration limit: give a better initial guess or raise max_iter",
            2: "singular Jacobian: the point may be a fold or branch point; use continuation instead",
            3: "non-finite residual: the guess or the parameters produce inf/NaN forces",
        }[int(self)]


@dataclass(frozen=True)
class NewtonOptions:
    """Tolerances and limits of the Newton corrector (hashable, static under jit)."""

    xtol: float = 1e-11
    ftol: float = 1e-12
    max_iter: int = 30
    line_search: bool = True


class NewtonResult(Pytree):
    """``y``, ``status`` (:class:`NewtonStatus`), ``iterations``, ``residual_norm`` (‖R‖∞ at y) and
    ``jacobian`` (at ``y``)."""

    _data = ("y", "status", "iterations", "residual_norm", "jacobian")


def newton(fun: Callable, y0, options: NewtonOptions = NewtonOptions()) -> NewtonResult:
    """Solve ``fun(y) = 0`` (square) by damped Newton in one ``lax.while_loop``; jit/vmap friendly.

    Each loop iteration evaluates the residual and its Jacobian together at one trial point
    ``y + α Δ`` (one forward-mode pass: the primal comes with the tangents). A trial that passes the
    Armijo test on ‖R‖₂ (or the 10th halving, or any trial without line search) is accepted and the
    next step ``J Δ = −R`` is solved there; otherwise α is halved. So the residual appears once in
    the compiled loop, which keeps the compile time of large elements (exact friction) down.
    Takes at least one Newton step; the returned Jacobian is the one at the returned ``y``.
    """

    def with_value(v):
        r = fun(v)
        return r, r

    value_and_jac = jax.jacfwd(with_value, has_aux=True)

    def norm2(r):
        return jnp.sqrt(jnp.sum(r * r))

    def body(state):
        y, r, J, dy, alpha, halvings, it, _ = state
        first = it < 0  # the evaluation at y0 is not a step
        y_t = y + alpha * dy
        J_t, r_t = value_and_jac(y_t)
        f_t = norm2(r_t)
        finite = jnp.isfinite(f_t)
        armijo = finite & (first | (f_t <= (1.0 - 1e-4 * alpha) * norm2(r)))
        accept = armijo | (halvings >= 10) | (not options.line_search) | first
        take = accept & finite
        y, r, J = jnp.where(take, y_t, y), jnp.where(take, r_t, r), jnp.where(take, J_t, J)
        step = jnp.max(jnp.abs(alpha * dy))
        it = jnp.where(accept, it + 1, it)
        dy_new = jnp.linalg.solve(J, -r)
        singular = ~jnp.all(jnp.isfinite(dy_new))
        small = (step <= options.xtol * (1.0 + jnp.max(jnp.abs(y)))) | (jnp.max(jnp.abs(r)) <= options.ftol)
        status = jnp.select(
            [accept & ~finite, take & (it >= 1) & small, take & singular, accept & (it >= options.max_iter)],
            [NewtonStatus.NON_FINITE, NewtonStatus.CONVERGED, NewtonStatus.SINGULAR, NewtonStatus.MAX_ITERATIONS],
            -1,
        )
        dy = jnp.where(accept, jnp.where(singular, 0.0, dy_new), dy)
        alpha = jnp.where(accept, 1.0, 0.5 * alpha)
        halvings = jnp.where(accept, 0, halvings + 1)
        return y, r, J, dy, alpha, halvings, it, status

    y0 = jnp.asarray(y0, dtype=float)
    r_shape = jax.eval_shape(fun, y0).shape
    init = (y0, jnp.full(r_shape, jnp.inf), jnp.zeros(r_shape + y0.shape), jnp.zeros_like(y0), jnp.asarray(1.0),
            jnp.asarray(0), jnp.asarray(-1), jnp.asarray(-1))
    y, r, J, _, _, _, it, status = jax.lax.while_loop(lambda s: s[7] < 0, body, init)
    return NewtonResult(y=y, status=status, iterations=jnp.maximum(it, 0), residual_norm=jnp.max(jnp.abs(r)),
                        jacobian=J)


@partial(jax.custom_jvp, nondiff_argnums=(0,))
def implicit_root(residual: Callable, y_star, args):
    """Return ``y_star`` (a root of ``residual(y, args)``) with derivatives from the implicit function theorem."""
    return y_star


@implicit_root.defjvp
def _implicit_root_jvp(residual, primals, tangents):
    y_star, args = primals
    _, args_dot = tangents
    y_star = jax.lax.stop_gradient(y_star)
    J = jax.jacfwd(residual)(y_star, args)
    _, r_dot = jax.jvp(lambda a: residual(y_star, a), (args,), (args_dot,))
    return y_star, -jnp.linalg.solve(J, r_dot)


def _problem_residual(z, args):
    problem, lam, ref = args
    return problem.residual(z, lam, ref)


def correct(problem: Problem, z0, lam, ref=None, options: NewtonOptions = NewtonOptions()) -> NewtonResult:
    """Newton on ``problem.residual(·, λ, ref) = 0`` from z0; the returned ``y`` is differentiable (IFT)."""
    ref = z0 if ref is None else ref
    ref = jax.lax.stop_gradient(ref)
    z0 = jax.lax.stop_gradient(z0)
    res = newton(lambda z: problem.residual(z, jax.lax.stop_gradient(lam), ref), z0, options)
    z = implicit_root(_problem_residual, res.y, (problem, lam, ref))
    return res.replace(y=z)


@partial(jax.jit, static_argnames=("basis",))
def linear_guess(model: Model, basis: HarmonicBasis, omega):
    """The linear forced response (elements dropped): exact FRF of ``M, C, K`` at ω."""
    D = jnp.asarray(basis.D)
    eye_r = jnp.eye(basis.n_rows)
    # vec(X K^T) = (I_r ⊗ K) vec(X) in harmonic-major (row-major over (rows, dofs)) layout
    A = jnp.kron(eye_r, model.K) + omega * jnp.kron(D, model.C) + omega**2 * jnp.kron(D @ D, model.M)
    F = basis.as_vector(external_force(model, basis))
    return jnp.linalg.solve(A, F)


class Solution(Pytree):
    """One periodic solution: ``X`` (n_coef,), ``omega``, ``status`` (:class:`NewtonStatus`), ``iterations``."""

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
        return self.status == NewtonStatus.CONVERGED


@partial(jax.jit, static_argnames=("options",))
def _solve_compiled(problem: Problem, z0, lam, options: NewtonOptions):
    return correct(problem, z0, lam, options=options)


def solve(
    model: Model,
    omega: float,
    harmonics=5,
    *,
    guess=None,
    n_time: int | None = None,
    options: NewtonOptions = NewtonOptions(),
) -> Solution:
    """One periodic solution by Newton.

    - Forced model: ``omega`` is the excitation frequency; the default guess is the linear response.
    - Autonomous model: ``omega`` is the initial guess of the frequency and ``guess`` (X) is required.

    ``jax.grad`` of any scalar of the result with respect to model parameters uses the implicit
    function theorem. A non-converged solve warns (outside transformations) and reports ``status``.
    """
    _validate.finite("omega", omega)
    if is_concrete(omega) and float(np.asarray(omega)) <= 0:
        raise ValueError(f"omega: must be > 0, got {omega}")
    basis = make_basis(model, harmonics, n_time)
    problem = Problem(model, basis, None if model.autonomous else "omega", omega)
    if model.autonomous:
        if guess is None:
            raise ValueError("guess: an autonomous model needs an initial guess X (e.g. from time integration)")
        z0 = jnp.concatenate([jnp.asarray(guess, dtype=float).reshape(-1), jnp.atleast_1d(jnp.asarray(omega, dtype=float))])
        if z0.shape[0] != basis.n_coef + 1:
            raise ValueError(f"guess: expected {basis.n_coef} coefficients for this basis, got {z0.shape[0] - 1}")
        res = _solve_compiled(problem, z0, 0.0, options)
        X, om = res.y[:-1], res.y[-1]
    else:
        z0 = linear_guess(model, basis, omega) if guess is None else jnp.asarray(guess, dtype=float)
        if z0.shape != (basis.n_coef,):
            raise ValueError(f"guess: expected shape ({basis.n_coef},), got {z0.shape}")
        res = _solve_compiled(problem, z0, jnp.asarray(omega, dtype=float), options)
        X, om = res.y, jnp.asarray(omega, dtype=float)
    sol = Solution(X=X, omega=om, status=res.status, iterations=res.iterations,
                   residual_norm=res.residual_norm, model=model, basis=basis)
    if is_concrete(res.status) and int(res.status) != NewtonStatus.CONVERGED:
        warnings.warn(f"hb.solve: {NewtonStatus(int(res.status)).message}", RuntimeWarning, stacklevel=2)
    return sol


