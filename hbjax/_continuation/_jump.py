r"""Jumping over a nearly singular stretch of a smooth branch (host side, after the compiled loop gave up there).

**Where it is needed.** At the tip of a thin internal-resonance tongue the solution set is almost two-dimensional:
near NLvib's example 04's 1:5 tongue (ω = 1.4115199, a ≈ 11.3) the motion is a fifth-harmonic oscillation of the
stiffened DOF and a fundamental of the other, and their relative phase is held only by the resonant coupling term,
of the fifth order in the small fundamental. The Jacobian of the bordered system then has a singular value of
10⁻¹⁰ to 10⁻¹² (relative to one) along a stretch of the branch, the branch passes through the point where that
fundamental vanishes (where the time shift by T/5 maps the orbit onto itself, a branch point of the discretised
equations, crossed by the orbit's shifted copies), and the corrector can place a point along the almost-null
direction only to ~10⁻⁵ (the rounding of ``R`` over that singular value): Newton stagnates at ``‖R‖ ≈ 10⁻⁹``, short
steps fail the chord tests, and the step collapses. (NLvib with fsolve's default tolerance 10⁻⁶ passes; at 10⁻¹³ it
stalls at the same tip.)

**The jump** (:func:`jump_over`), tried from the last point ``y`` with its unit tangent ``t`` when the branch ended
``STEP_COLLAPSED`` and the Jacobian there is numerically singular (smallest singular value below
:data:`SINGULAR` of the largest):

1. for the steps ``h`` of :data:`STEPS` (scaled arclength) in turn: Newton on ``R(y') = 0``,
   ``(W t)ᵀ(y' − y − h t) = 0`` from the tangent predictor (:data:`POLISH`);
2. its last iterate is accepted when ``‖R‖∞ ≤`` :data:`RESIDUAL` ``‖J‖₂`` there (Newton's status aside: it stagnates at
   the attainable accuracy), it lies within ``h/4`` of the predictor
   (not on a crossing branch, which leaves the tangent line at a finite angle), its tangent (from the
   Jacobian's null vector, oriented along ``t``) is within ``max_angle`` of ``t``, and the chord agrees with the
   trapezoid rule on the two tangents to ``0.1 h`` (the tests of a loop step);
3. the branch resumes there (:mod:`._driver`) with that tangent and a first step of ``h/2``.

This is the jump of Allgower & Georg (*Introduction to Numerical Continuation Methods*, 2003, §8.1: a simple
bifurcation point is "jumped over" by a step whose predictor stays on the incoming branch's tangent), with the
acceptance tests of a loop step in place of the orientation test of the determinant.
"""

from __future__ import annotations

from functools import partial

import jax
import jax.numpy as jnp
import numpy as np

from .._jit import jit
from .._newton import Newton, newton

__all__ = ["jump_over", "off_branch", "SINGULAR", "STEPS", "POLISH", "RESIDUAL"]

#: the Jacobian counts as singular below this ratio of its smallest to its largest singular value
SINGULAR = 1e-8
#: the jumps tried, in the scaled arclength, shortest first
STEPS = (0.05, 0.1, 0.2, 0.3)
#: Newton's settings for the jump: the loop's tolerances, at most 20 iterations (it stagnates where a singular value
#: is ~1e-10, and the landing point is judged by its residual, not by Newton's status)
POLISH = Newton(max_iter=20)
#: the largest residual ‖R‖∞ accepted at the landing point, relative to the largest singular value of the Jacobian
#: at the jump's start (Newton stagnates at ~1e-11 of it near NLvib 04's tongue tips)
RESIDUAL = 1e-9


@jit
def _jacobian(problem, y, ref):
    return jax.jacfwd(lambda v: problem.residual(v[:-1], v[-1], ref))(y)


@partial(jit, static_argnames=("solver",))
def _land(problem, c, target, ref, scale, solver):
    res = newton(problem.bordered(c, target, ref), target, solver, scale=scale)
    y = res.y
    return y, jnp.max(jnp.abs(problem.residual(y[:-1], y[-1], ref)))


def _null_tangent(J, t, W):
    """The unit (scaled) null vector of the (n × n+1) Jacobian ``J`` oriented along ``t``, from the bordered
    system ``[J; (W t)ᵀ] v = e``."""
    v = np.linalg.solve(np.vstack([J, (W * t)[None]]), np.eye(J.shape[1])[-1])
    v = v / np.sqrt(np.sum(W * v * v))
    return v if np.sum(W * v * t) >= 0 else -v


def singular(problem, y) -> float | None:
    """``‖J‖₂`` where the Jacobian of ``problem``'s residual at ``y`` is numerically rank deficient (its smallest
    singular value below :data:`SINGULAR` of its largest), else None."""
    J = np.asarray(_jacobian(problem, jnp.asarray(y), jnp.asarray(y[:-1])))
    if not np.all(np.isfinite(J)):
        return None
    try:
        s = np.linalg.svd(J, compute_uv=False)
    except np.linalg.LinAlgError:
        return None
    return float(s[0]) if s[-1] <= SINGULAR * s[0] else None


def off_branch(problem, y) -> bool:
    """Whether ``y`` fails the residual test of a landing point, ``‖R(y)‖∞ >`` :data:`RESIDUAL` ``‖J(y)‖₂``: not a
    point of the branch. The driver drops such a last point of a collapsed branch before it tries to resume (Newton
    converged by ``‖F‖ ≤ ftol`` at its last evaluation returns ``y + Δ``, and next to a singular Jacobian that
    predicted step is large: on NLvib 04's 1:7 tongue a point with ``‖R‖∞ = 11`` was stored this way and every step
    from it failed)."""
    y = jnp.asarray(y)
    J = np.asarray(_jacobian(problem, y, y[:-1]))
    r = np.asarray(problem.residual(y[:-1], y[-1], y[:-1]))
    if not (np.all(np.isfinite(J)) and np.all(np.isfinite(r))):
        return True
    return float(np.max(np.abs(r))) > RESIDUAL * float(np.linalg.norm(J, 2))


def jump_over(problem, y, t, W, max_angle: float, j_norm: float):
    """``(y', t', h)``: the first point past a nearly singular stretch of the branch at ``y`` (its last point), its
    unit tangent and the jump's length, or None (module notes). ``t``: the branch's tangent at ``y``; ``W``: the
    metric of the scaled arclength (one weight per unknown); ``max_angle``: the largest accepted turn, rad; ``j_norm``:
    ``‖J‖₂`` at ``y`` (:func:`singular`)."""
    y, t, W = (np.asarray(v, dtype=float) for v in (y, t, W))
    norm = lambda v: float(np.sqrt(np.sum(W * v * v)))  # noqa: E731
    t = t / norm(t)
    ref = jnp.asarray(y[:-1])
    for h in STEPS:
        target = y + h * t
        y_new, res = _land(problem, jnp.asarray(W * t), jnp.asarray(target), ref,
                                   jnp.asarray(1.0 / np.sqrt(W)), POLISH)
        y_new = np.asarray(y_new)
        if not (np.all(np.isfinite(y_new)) and float(res) <= RESIDUAL * j_norm):
            continue
        if norm(y_new - target) > 0.25 * h:
            continue
        t_new = _null_tangent(np.asarray(_jacobian(problem, jnp.asarray(y_new), ref)), t, W)
        if not np.all(np.isfinite(t_new)) or np.arccos(np.clip(np.sum(W * t_new * t), -1.0, 1.0)) > max_angle:
            continue
        if norm(y_new - y - 0.5 * h * (t + t_new)) > 0.1 * h:
            continue
        return y_new, t_new, h
    return None
