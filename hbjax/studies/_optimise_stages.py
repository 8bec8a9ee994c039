"""The optimistix and optax stages of :func:`hbjax.studies.optimise`: the smooth descent (L-BFGS or Adam), the
exact evaluation at a point, and the KKT polish of the epigraph problem (the method is in that module's notes).

They live apart from the driver because equinox, lineax, optax and optimistix take ~0.5 s to import: the driver
imports this module on its first call, so ``import hbjax.studies`` (``hbjax demo``, the CLI's FRF commands)
does not pay for them.
"""

from __future__ import annotations

import equinox as eqx
import jax
import jax.numpy as jnp
import lineax as lx
import numpy as np
import optax
import optimistix as optx

from .._jit import jit
from .design import Design, Evaluation, aggregate, kkt_residual, kkt_structs, objective_structs
from .design import objective as loss

__all__ = ["descend", "evaluate", "kkt_polish"]

#: optimistix's L-BFGS in forward mode (the peak's envelope-theorem derivative is a custom_jvp)
_LBFGS_OPTIONS = {"autodiff_mode": "fwd"}


@eqx.filter_jit
def _lbfgs_init(solver, u, args, structs):
    return solver.init(loss, u, args, _LBFGS_OPTIONS, *structs, frozenset())


@eqx.filter_jit
def _lbfgs_step(solver, u, args, state):
    u, state, aux = solver.step(loss, u, args, _LBFGS_OPTIONS, state, frozenset())
    done, result = solver.terminate(loss, u, args, _LBFGS_OPTIONS, state, frozenset())
    return u, state, aux, done, result


@jit
def _adam_step(u, state, args, learning_rate):
    (val, aux), g = jax.value_and_grad(loss, has_aux=True)(u, args)
    d, state = optax.adam(learning_rate).update(g, state, u)
    return u + d, state, val, aux


def descend(design, seeds, seeder, u, tau, *, method, max_steps, gtol, learning_rate, hist, counters, progress):
    """One smooth stage at temperature τ: L-BFGS (optimistix) or Adam steps, re-seeding in between.

    Returns ``(u, seeds, converged, message)``; ``counters`` holds ``it`` and ``n_eval`` (updated).
    """
    args = (design, seeds, _scalar(tau))
    if method == "adam":
        state = optax.adam(learning_rate).init(u)
        for _ in range(max_steps):
            u_new, state, val, aux = _adam_step(u, state, args, learning_rate)
            counters["n_eval"] += 1
            counters["it"] += 1
            seeds = seeder.refresh(design.pmap.to_p(u), seeds, aux)
            hist.record(counters["it"], design.pmap.to_p(u), val, aux[1], counters["n_eval"], tau, progress)
            u, args = u_new, (design, seeds, _scalar(tau))
        return u, seeds, False, "reached max_steps (adam has no convergence test)"
    solver = optx.LBFGS(rtol=gtol, atol=gtol)
    state = _lbfgs_init(solver, u, args, objective_structs(design, seeds))
    recorded = u if counters["it"] == 0 else None  # the start is already the history's row 0
    for _ in range(max_steps):
        u_prev = u
        u, state, aux, done, result = _lbfgs_step(solver, u, args, state)
        counters["n_eval"] += 1
        v = aux[0]
        # the aux returned by a step belongs to the point the step started from (optimistix's convention)
        seeds = seeder.refresh(design.pmap.to_p(u_prev), seeds, aux)
        args = (design, seeds, _scalar(tau))
        if recorded is None or bool(jnp.any(u_prev != recorded)):
            recorded = u_prev
            counters["it"] += 1
            hist.record(counters["it"], design.pmap.to_p(u_prev), aggregate(v, design.kind, tau), aux[1],
                        counters["n_eval"], tau, progress)
        value = float(aggregate(v, design.kind, tau))
        if float(jnp.linalg.norm(aux[1])) <= gtol * (1.0 + abs(value)):
            # the point the step started from is converged (near the optimum the values' Newton noise would
            # otherwise make the Armijo search shorten steps many times)
            return u_prev, seeds, True, "gradient tolerance reached"
        if bool(done):
            if result != optx.RESULTS.successful:
                return u, seeds, False, f"L-BFGS stopped: {optx.RESULTS[result]}"
            return u, seeds, True, "L-BFGS converged"
    return u, seeds, False, "reached max_steps"


#: one solver configuration (its tolerances are static: another value would compile another program)
_NEWTON = optx.Newton(rtol=1e-10, atol=1e-10, linear_solver=lx.AutoLinearSolver(well_posed=False))


@eqx.filter_jit
def _newton_init(solver, z, args, structs):
    return solver.init(kkt_residual, z, args, {}, *structs, frozenset())


@eqx.filter_jit
def _newton_step(solver, z, args, state):
    """One optimistix Newton step on the KKT system; the aux is the :class:`Evaluation` at the input z."""
    z_new, state, ev = solver.step(kkt_residual, z, args, {}, state, frozenset())
    done, result = solver.terminate(kkt_residual, z_new, args, {}, state, frozenset())
    return z_new, state, ev, done, result


def evaluate(u, design: Design, seeds, tau) -> Evaluation:
    """Everything the driver needs at u outside the L-BFGS loop (exact values, gradients, Hessian),
    through the compiled KKT Newton step with every entry inactive."""
    N = design.scenarios.shape[0] * (1 if seeds is None else seeds.y.shape[1])
    z = jnp.concatenate([jnp.asarray(u), jnp.zeros(1 + N)])
    args = (design, seeds, jnp.zeros(N, bool), _scalar(tau))
    return _newton_step(_NEWTON, z, args, _newton_init(_NEWTON, z, args, kkt_structs(design, seeds)))[2]


def _scalar(x) -> jnp.ndarray:
    """A float64 scalar that is never weakly typed (a weak and a strong scalar would compile twice)."""
    return jnp.asarray(x, dtype=jnp.float64)


def _active_set(v, n: int, tol: float, scale: float) -> np.ndarray:
    """Mask of the entries within ``tol`` of the max; identical entries (duplicated seeds, padded peaks)
    count once; the n + 1 largest at most (a vertex of the epigraph in n parameters)."""
    v = np.asarray(v).reshape(-1)
    uniq: list[int] = []
    near = np.nonzero(v >= v.max() - tol)[0]
    for i in near[np.argsort(-v[near], kind="stable")]:  # largest first: a lower entry must not displace the max
        if not uniq or all(abs(v[i] - v[j]) > 1e-12 * scale for j in uniq):
            uniq.append(int(i))
    mask = np.zeros(v.size, bool)
    mask[uniq[: n + 1]] = True
    return mask


def kkt_polish(design: Design, seeds, u0, ev: Evaluation, tol: float, scale: float, max_steps: int = 12):
    """Exact min–max: optimistix Newton (exact Jacobian) on the KKT system of ``min t s.t. v_i(u) ≤ t``
    for the active set (entries within ``tol`` of the max in ``ev``, the evaluation at ``u0``).

    Returns ``(u, evaluation at u, n_evaluations, converged, λ)``; converged needs
    ``max|KKT| < 1e-8·max(1, scale)`` at the result and λ ≥ 0.
    """
    n = u0.shape[0]
    v0, G0 = np.asarray(ev.v).reshape(-1), np.asarray(ev.G).reshape(-1, n)
    active = _active_set(v0, n, tol, scale)
    # initial multipliers: least squares on Σ λ_i ∇v_i = 0, Σ λ = 1 over the active entries
    A = np.vstack([G0[active].T, np.ones((1, int(active.sum())))])
    lam0 = np.zeros(v0.size)
    lam0[active] = np.linalg.lstsq(A, np.concatenate([np.zeros(n), [1.0]]), rcond=None)[0]
    z = jnp.concatenate([jnp.asarray(u0), jnp.asarray([v0[active].max()]), jnp.asarray(lam0)])
    args = (design, seeds, jnp.asarray(active), _scalar(1.0))
    state = _newton_init(_NEWTON, z, args, kkt_structs(design, seeds))
    n_eval = 0
    for _ in range(max_steps):
        z, state, _, done, result = _newton_step(_NEWTON, z, args, state)
        n_eval += 1
        if bool(done):
            break
    u, t, lam = z[:n], float(z[n]), np.asarray(z[n + 1:])
    ev = evaluate(u, design, seeds, 1.0)
    v, G = np.asarray(ev.v).reshape(-1)[active], np.asarray(ev.G).reshape(-1, n)[active]
    F = np.concatenate([G.T @ lam[active], v - t, [lam.sum() - 1.0]])
    ok = bool(np.max(np.abs(F)) < 1e-8 * max(1.0, scale)) and bool(np.all(lam >= -1e-12))
    return u, ev, n_eval + 1, ok, lam[active]
