r"""Passing a corner that turns the branch by more than a right angle (host side, after the compiled loop gave up).

Where a stuck friction contact starts to slip, or a slipping one sticks for the whole period, the exact element's
Jacobian jumps (a full-stick state is not unique and the element's convention for it, the slider at the centre of
its admissible range, meets the slipping loops with a continuous force but not a continuous derivative,
:mod:`hbjax.elements.jenkins._exact`): the branch has a corner there. The loop's corner steps
(:mod:`hbjax._continuation._palc`: the tangent's hyperplane at twice the step, a natural step in λ) pass a corner
whose outgoing direction ``t₊`` lies less than a right angle from the incoming tangent ``t₋``; past 90° the
hyperplane ahead does not meet the branch, and λ often turns back there too (NLvib's example 07 has one of 96° at
Ω = 1.6577). The branch then ends ``STEP_COLLAPSED`` at the corner, and :func:`pass_corner` is tried from its last
point ``y_c``:

1. the outgoing direction: the null vector ``v`` of the Jacobian ``J(y_c + ε t₋)`` just past the corner, in the
   other regime (ε = 10⁻⁷, 10⁻⁶, 10⁻⁵ in the scaled arclength);
2. for both signs ``σ = ±1`` and a step ``δ`` = 10⁻⁴, 10⁻³: Newton on ``R(y) = 0``, ``(W v)ᵀ(y − y_c − σδ v) = 0``;
3. a converged point is accepted when it lies within 2δ of ``y_c`` and its direction from ``y_c`` is more than 30°
   from ``−t₋`` (not a point of the incoming branch); the branch resumes there with that direction as its tangent.

This is the corner treatment of piecewise-smooth continuation (cf. Leine & Nijmeijer, *Dynamics and Bifurcations of
Non-Smooth Mechanical Systems*, Springer 2004, §7: the generalised Jacobian's two limits at a discontinuity of
the derivative).
"""

from __future__ import annotations

from functools import partial

import jax
import jax.numpy as jnp
import numpy as np

from .._jit import jit
from .._newton import Newton, newton
from .._results import RESULTS

__all__ = ["pass_corner"]

PROBES = (1e-7, 1e-6, 1e-5)
STEPS = (1e-4, 1e-3)


@jit
def _null_vector(problem, y, ref):
    """Unit null vector (2-norm) of the Jacobian ``∂R/∂y`` of the residual at ``y`` (``ref``: the phase reference
    of an autonomous problem)."""
    J = jax.jacfwd(lambda v: problem.residual(v[:-1], v[-1], ref))(y)
    return jnp.linalg.svd(J)[2][-1]


@partial(jit, static_argnames=("solver",))
def _solve_on(problem, c, target, ref, scale, solver):
    res = newton(problem.bordered(c, target, ref), target, solver, scale=scale)
    return res.y, res.status


def pass_corner(problem, y, t, W, solver: Newton = Newton()):
    """The first point past a corner at ``y`` (the last point of a branch that collapsed there) and its unit tangent
    direction, or None (module notes). ``t``: the branch's tangent at ``y``; ``W``: the metric of the scaled
    arclength (one weight per unknown)."""
    y, t, W = (np.asarray(v, dtype=float) for v in (y, t, W))
    norm = lambda v: float(np.sqrt(np.sum(W * v * v)))  # noqa: E731
    t = t / norm(t)
    scale = 1.0 / np.sqrt(W)
    for eps in PROBES:
        v = np.asarray(_null_vector(problem, jnp.asarray(y + eps * t), jnp.asarray(y[:-1])))
        if not np.all(np.isfinite(v)):
            continue
        v = v / norm(v)
        for sign in (1.0, -1.0):
            for delta in STEPS:
                target = y + sign * delta * v
                y_new, status = _solve_on(problem, jnp.asarray(sign * W * v), jnp.asarray(target),
                                          jnp.asarray(y[:-1]), jnp.asarray(scale), solver)
                y_new = np.asarray(y_new)
                if int(status) != RESULTS.CONVERGED or not np.all(np.isfinite(y_new)):
                    continue
                step = y_new - y
                dist = norm(step)
                if not 0.0 < dist <= 2.0 * delta:
                    continue
                d = step / dist
                if np.sum(W * d * -t) > np.cos(np.pi / 6):   # a point of the incoming branch
                    continue
                return y_new, d
    return None
