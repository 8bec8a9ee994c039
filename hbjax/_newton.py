r"""The one Newton solver of hbjax (``lax.while_loop``, jit/vmap friendly) and implicit differentiation.

Newton on a square system ``F(y) = 0``: ``J Δ = −F`` with the Jacobian from forward-mode autodiff
(or a user ``value_and_jac``), a backtracking line search on ``‖F‖₂`` (Armijo, halving up to 10
times), and the convergence test on the *predicted* step: when ``‖Δ/s‖∞ ≤ xtol`` at ``y`` (``s`` the
scale of the unknowns), or when the contraction ``θ = ‖Δ‖/‖Δ_prev‖ < ½`` gives the error estimate
``θ‖Δ/s‖∞ ≤ xtol`` of ``y + Δ`` (Deuflhard 2004, §2.1), ``y + Δ`` is returned without another
evaluation; or when ``‖F‖∞ ≤ ftol``. The LU factors of the Jacobian at the last
evaluated point come back with the result, so a caller can reuse them (the continuation gets its
tangent and its branch-point test from them, for free).

Implicit differentiation: at a root, ``F(y*(p), p) = 0`` gives ``dy*/dp = −F_y⁻¹ F_p``; the converged
value is passed through a ``custom_jvp`` whose tangent is that solve, so ``jax.grad`` and ``jax.jvp``
never differentiate the iterations (Blondel et al., *Efficient and Modular Implicit Differentiation*,
NeurIPS 2022).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import partial
from typing import Callable

import jax
import jax.numpy as jnp

from ._krylov import gmres_solve
from ._lu import factor_solve
from ._pytree import Pytree
from ._results import RESULTS

__all__ = ["Newton", "NewtonResult", "newton", "implicit_root", "LINEAR_SOLVERS"]

#: the values of ``Newton.linear_solver``
LINEAR_SOLVERS = ("lu", "gmres")


@dataclass(frozen=True)
class Newton:
    """Tolerances and limits of Newton's method (hashable: static under jit).

    - ``xtol``: converged when the predicted step is ``≤ xtol`` in scaled units (relative to the
      unknowns' scale; the default scale is ``1 + ‖y‖∞``);
    - ``ftol``: or when ``‖F‖∞ ≤ ftol`` (absolute, in the residual's units);
    - ``max_iter``: Jacobian evaluations at most; ``line_search``: Armijo backtracking on ‖F‖₂;
    - ``linear_solver``: how each step ``J Δ = −F`` is solved: ``"lu"`` (default; the native small LU or
      LAPACK's blocked LU by size, :mod:`hbjax._lu`) or ``"gmres"`` (restarted GMRES with the harmonic-block
      preconditioner, :mod:`hbjax._krylov._gmres`; for a harmonic-balance problem's bordered system, whose function
      carries its ``harmonic_blocks``), to the relative tolerance ``gmres_rtol``, restarted every
      ``gmres_restart`` steps, at most ``gmres_max_steps`` steps (not converged: ``RESULTS.LINEAR_SOLVE_FAILED``).
      With ``"gmres"`` no LU factors of J exist: ``NewtonResult.lu``/``pivots`` are ``(1, 1)``/``(1,)`` zeros,
      so it is for single solves (:func:`hbjax.solve`, ``correct``), not the continuation (whose tangent
      reuses the factors).
    """

    xtol: float = 1e-11
    ftol: float = 1e-12
    max_iter: int = 30
    line_search: bool = True
    linear_solver: str = "lu"
    gmres_rtol: float = 1e-12
    gmres_restart: int = 40
    gmres_max_steps: int = 400

    def __post_init__(self):
        for name in ("xtol", "ftol"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and v >= 0):
                raise ValueError(f"{name}: must be a number >= 0, got {v!r}")
        if not (isinstance(self.max_iter, int) and self.max_iter >= 1):
            raise ValueError(f"max_iter: must be an integer >= 1, got {self.max_iter!r}")
        if self.linear_solver not in LINEAR_SOLVERS:
            raise ValueError(f"linear_solver: must be one of {LINEAR_SOLVERS}, got {self.linear_solver!r}")
        if not (isinstance(self.gmres_rtol, (int, float)) and 0 < self.gmres_rtol < 1):
            raise ValueError(f"gmres_rtol: must be a number in (0, 1), got {self.gmres_rtol!r}")
        for name in ("gmres_restart", "gmres_max_steps"):
            v = getattr(self, name)
            if not (isinstance(v, int) and not isinstance(v, bool) and v >= 1):
                raise ValueError(f"{name}: must be an integer >= 1, got {v!r}")


class NewtonResult(Pytree):
    """``y``; ``status`` (:class:`hbjax.RESULTS`); ``iterations`` (Jacobian evaluations);
    ``residual_norm`` (‖F‖∞ at the last evaluated point); ``jacobian`` and its LU factors ``lu``,
    ``pivots`` at the last evaluated point (one predicted step before ``y`` when the step test ended it)."""

    _data = ("y", "status", "iterations", "residual_norm", "jacobian", "lu", "pivots")


def _norm2(r):
    return jnp.sqrt(jnp.sum(r * r))


def newton(fun: Callable, y0, solver: Newton = Newton(), *, scale=None,
           value_and_jac: Callable | None = None, max_iter=None, max_evals=None) -> NewtonResult:
    """Solve ``fun(y) = 0`` (square) from ``y0`` by damped Newton in one ``lax.while_loop``.

    ``scale``: positive scale of the unknowns (scalar or vector) for the step test (default
    ``1 + ‖y0‖∞``). ``value_and_jac(y) -> (F, J)`` replaces forward-mode autodiff of ``fun`` (default: ``fun``'s
    attribute ``value_and_jac`` if it has one, as :meth:`hbjax.AbstractProblem.bordered` gives).
    ``max_iter`` (may be traced) overrides ``solver.max_iter``; ``max_evals`` (may be traced) also ends the
    solve with ``MAX_ITERATIONS`` after that many evaluations, the line search's trials included (a continuation
    corrector that backtracks ten times per iteration would otherwise cost up to 11·max_iter evaluations before
    its step is halved; default: no such limit).
    Each loop iteration evaluates the residual and its Jacobian together at one trial point ``y + αΔ``
    (the primal comes with the forward-mode tangents), so the residual appears once in the compiled
    loop: that keeps the compile time of large elements (exact friction) down.
    """
    y0 = jnp.asarray(y0, dtype=float)
    value_and_jac = value_and_jac or getattr(fun, "value_and_jac", None)   # a problem's own Jacobian (bordered)
    if value_and_jac is None:
        def with_value(u):
            r = fun(u)
            return r, r

        def value_and_jac(v):
            J, r = jax.jacfwd(with_value, has_aux=True)(v)
            return r, J
    s = (1.0 + jnp.max(jnp.abs(y0))) if scale is None else jnp.asarray(scale, dtype=float)
    limit = solver.max_iter if max_iter is None else max_iter
    eval_limit = jnp.iinfo(jnp.int32).max if max_evals is None else max_evals
    n = y0.shape[0]
    step_solve, n_lu = _step_solver(fun, solver, n)

    def body(state):
        y, r, J, lu, piv, dy, alpha, halvings, it, evals, _ = state
        first = it == 0
        taken = jnp.where(first, 0.0, jnp.max(jnp.abs(alpha * dy) / s))  # θ is undefined at the first evaluation
        y_t = y + alpha * dy
        r_t, J_t = value_and_jac(y_t)
        f_t = _norm2(r_t)
        finite = jnp.isfinite(f_t)
        armijo = finite & (f_t <= (1.0 - 1e-4 * alpha) * _norm2(r))
        accept = armijo | (halvings >= 10) | (not solver.line_search) | first
        take = accept & finite
        y, r, J = jnp.where(take, y_t, y), jnp.where(take, r_t, r), jnp.where(take, J_t, J)
        lu, piv, minus_dy, failed = step_solve(J, r)   # J (−Δ) = r: solving for −r would add a negation kernel
        dy_new = -minus_dy
        it = jnp.where(accept, it + 1, it)
        singular = ~jnp.all(jnp.isfinite(dy_new))
        step = jnp.max(jnp.abs(dy_new) / s)
        # error of y + Δ ≈ θ‖Δ‖ with the contraction θ = ‖Δ‖/‖Δ_prev‖ (Deuflhard, Newton Methods for
        # Nonlinear Problems, 2004, §2.1): once Newton contracts, a step above xtol may already be enough
        theta = step / jnp.maximum(taken, 1e-300)
        small = (step <= solver.xtol) | ((theta < 0.5) & (theta * step <= solver.xtol)) | \
            (jnp.max(jnp.abs(r)) <= solver.ftol)
        status = jnp.select(
            [accept & ~finite, take & failed, take & singular, take & small, (accept & (it >= limit)) | (evals + 1 >= eval_limit)],
            [RESULTS.NON_FINITE, RESULTS.LINEAR_SOLVE_FAILED, RESULTS.SINGULAR, RESULTS.CONVERGED, RESULTS.MAX_ITERATIONS],
            RESULTS.RUNNING,
        )
        # the predicted step that passed the test is taken without another evaluation
        y = jnp.where(status == RESULTS.CONVERGED, y + jnp.where(singular, 0.0, dy_new), y)
        dy = jnp.where(accept, jnp.where(singular, 0.0, dy_new), dy)
        alpha = jnp.where(accept, 1.0, 0.5 * alpha)
        halvings = jnp.where(accept, 0, halvings + 1)
        return y, r, J, lu, piv, dy, alpha, halvings, it, evals + 1, status

    init = (y0, jnp.full(n, jnp.inf), jnp.zeros((n, n)), jnp.zeros((n_lu, n_lu)), jnp.zeros(n_lu, dtype=jnp.int32),
            jnp.zeros_like(y0), jnp.asarray(1.0), jnp.asarray(0), jnp.asarray(0), jnp.asarray(0), jnp.asarray(RESULTS.RUNNING))
    y, r, J, lu, piv, _, _, _, it, _, status = jax.lax.while_loop(lambda c: c[-1] == RESULTS.RUNNING, body, init)
    return NewtonResult(y=y, status=status, iterations=it, residual_norm=jnp.max(jnp.abs(r)), jacobian=J,
                        lu=lu, pivots=piv)


def _step_solver(fun, solver: Newton, n: int):
    """``(solve, n_lu)``: ``solve(J, r) -> (lu, pivots, x, failed)`` with ``J x = r`` by ``solver.linear_solver``,
    and the size of the factors it returns (``n``; 1 for GMRES, which has none)."""
    if solver.linear_solver == "lu":
        return (lambda J, r: (*factor_solve(J, r), jnp.asarray(False))), n
    blocks = getattr(fun, "harmonic_blocks", None)
    blocks = None if blocks is None else blocks()
    if blocks is None:
        raise ValueError("linear_solver: 'gmres' needs a harmonic-balance problem's bordered system (a function "
                         "with harmonic_blocks, AbstractProblem.bordered); use 'lu' for this function")
    idx, mask = blocks

    def solve(J, r):
        x, ok, _ = gmres_solve(J, r, idx, mask, solver.gmres_rtol, solver.gmres_restart, solver.gmres_max_steps)
        return jnp.zeros((1, 1)), jnp.zeros(1, dtype=jnp.int32), x, ~ok
    return solve, 1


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
