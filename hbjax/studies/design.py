r"""The design problem of :func:`hbjax.studies.optimise` as pure JAX: parameter map, peaks, derivatives.

``u`` (unconstrained, preconditioned) → ``p`` (:class:`ParamMap`) → the tracked FRF peaks ``v`` (m scenarios ×
k peaks, :class:`Design`) → their aggregate ``F`` (smooth max or mean). :func:`peak_derivatives` gives ``∇v``
(envelope theorem) and ``∇²v`` (second-order sensitivity of the peak as a parametric optimum) explicitly from
first and second derivatives of the residual; :func:`objective` (for
the L-BFGS) and :func:`kkt_residual` (for the KKT Newton) hand the optimistix solvers these derivatives
through :func:`attach_derivative`, so a solver's own autodiff does not trace the peak solve a second time.

With a modal ``target`` (:mod:`hbjax.studies.modal_design`) the entries ``v`` are the values of roots of square
systems (a mode at fixed levels, the synthesised peak) instead of FRF peaks; their derivatives are those of an
implicit function (:func:`root_derivatives`), and all the rest (aggregation, KKT system) is shared.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np

from .._pytree import Pytree
from ..model import Model
from .._residual import hb_residual
from .._results import RESULTS
from .peak import PeakSeed, measure_function, track

__all__ = ["smooth_max", "aggregate", "ParamMap", "param_map", "Design", "Evaluation", "peak_values",
           "peak_derivatives", "peak_gradients", "root_derivatives", "next_seeds", "second_order", "aggregate_derivatives", "evaluation", "objective", "kkt_residual",
           "attach_derivative", "objective_structs", "kkt_structs"]


def smooth_max(v, tau):
    """``τ log Σ exp(v_i / τ)``: ≥ max v, within τ·log(len v) of it, smooth."""
    v = jnp.asarray(v)
    return tau * jax.scipy.special.logsumexp(v / tau)


# ---------------------------------------------------------------------------------------------
# the design problem: parameter map, peaks over scenarios, aggregation (pure JAX pytrees)
# ---------------------------------------------------------------------------------------------
class ParamMap(Pytree):
    """``p(u)``: logistic bounds, log scales, and the affine preconditioning ``s = s0 + σ u``."""

    _data = ("lo", "hi", "s0", "sigma")
    _static = ("log", "bounded")

    def to_p(self, u):
        s = self.s0 + self.sigma * jnp.asarray(u)
        lo, hi = jnp.nan_to_num(self.lo), jnp.nan_to_num(self.hi)
        s = jnp.where(np.array(self.bounded), lo + (hi - lo) * jax.nn.sigmoid(s), s)
        return jnp.where(np.array(self.log), jnp.exp(s), s)

    def to_u(self, p) -> jnp.ndarray:
        p = np.asarray(p, dtype=float)
        log, bounded = np.array(self.log), np.array(self.bounded)
        s = np.where(log, np.log(np.abs(p) + (p == 0)), p)
        with np.errstate(divide="ignore", invalid="ignore"):
            r = (s - np.asarray(self.lo)) / (np.asarray(self.hi) - np.asarray(self.lo))
            s = np.where(bounded, np.log(r) - np.log1p(-r), s)
        return (jnp.asarray(s) - self.s0) / self.sigma


def param_map(names: tuple[str, ...], x0: np.ndarray, bounds: dict, log: dict) -> ParamMap:
    """Validate bounds and start values (ValueError naming the parameter) and build the identity-scaled map."""
    logs = np.array([bool(log[k]) for k in names])
    lo = np.array([bounds[k][0] if bounds.get(k) else np.nan for k in names], float)
    hi = np.array([bounds[k][1] if bounds.get(k) else np.nan for k in names], float)
    bounded = np.isfinite(lo) & np.isfinite(hi)
    for i, k in enumerate(names):
        if bounded[i]:
            if not lo[i] < hi[i]:
                raise ValueError(f"bounds[{k!r}]: need lower < upper, got ({lo[i]}, {hi[i]})")
            if logs[i] and lo[i] <= 0:
                raise ValueError(f"bounds[{k!r}]: a log-parametrised parameter needs lower > 0, got {lo[i]}")
            if not lo[i] < x0[i] < hi[i]:
                raise ValueError(f"x0[{k!r}] = {x0[i]} must lie strictly inside its bounds ({lo[i]}, {hi[i]})")
        elif logs[i] and x0[i] <= 0:
            raise ValueError(f"x0[{k!r}]: a log-parametrised parameter must start > 0, got {x0[i]}")
    with np.errstate(divide="ignore", invalid="ignore"):
        lo = np.where(logs & bounded, np.log(np.where(lo > 0, lo, 1.0)), lo)
        hi = np.where(logs & bounded, np.log(np.where(hi > 0, hi, 1.0)), hi)
    n = len(names)
    return ParamMap(lo=jnp.asarray(lo), hi=jnp.asarray(hi), s0=jnp.zeros(n), sigma=jnp.ones(n),
                    log=tuple(bool(b) for b in logs), bounded=tuple(bool(b) for b in bounded))


class Design(Pytree):
    """What is minimised: ``v(u)`` (m scenarios × k peaks) and its aggregate ``F(u)``.

    Either the tracked peaks of ``model`` (``measure`` of DOF ``dof``) at ``p·scenarios[j]`` from seeds (with the
    other model parameters of ``samples[name][j]`` where ``samples`` is a dict: each scenario another sample of the
    same model structure, e.g. the per-blade deviations of a mistuned disk, stacked and vmapped),
    or a user function ``fn(p) -> scalar`` (then ``model`` is None), or the entries of a modal ``target``
    (:class:`hbjax.studies.modal_design.ModalDamping` or ``SynthesisedPeakLoss``; None: FRF peaks) from
    :class:`hbjax.studies.modal_design.ModeSeed` seeds. ``kind``: ``"worst"`` (smooth max over all entries)
    or ``"mean"`` (mean over scenarios of the smooth max over peaks).
    """

    _data = ("model", "scenarios", "pmap", "samples")
    _static = ("names", "basis", "dof", "measure", "options", "kind", "fn", "target")

    def model_at(self, p, scenario, sample=None) -> Model:
        """The model at ``p·scenario`` with the parameter values ``sample`` (one row of ``samples``, or None)."""
        p = p * scenario
        return self.model.with_params(**{k: p[i] for i, k in enumerate(self.names)}, **(sample or {}))


def peak_values(u, design: Design, seeds: PeakSeed | None, locate: bool = False):
    """``v`` (m, k) and the :class:`hbjax.studies.peak.Tracked` peaks (None for a user function)."""
    p = design.pmap.to_p(u)
    if design.fn is not None:
        return jnp.reshape(design.fn(p), (1, 1)), None
    if design.target is not None:
        pts = jax.vmap(lambda sc, sa, seed: design.target.solve(design.model_at(p, sc, sa), seed, design.basis,
                                                                design.options))(design.scenarios, design.samples, seeds)
        return pts.value, pts

    def one(scenario, sample, seed):
        return track(design.model_at(p, scenario, sample), seed, design.basis, design.dof, design.measure,
                     design.options, locate=locate)

    tr = jax.vmap(one)(design.scenarios, design.samples, seeds)
    return tr.amplitude, tr


def aggregate(v, kind: str, tau):
    """v: (m, k) peaks. ``"worst"``: smooth max over all; ``"mean"``: mean over scenarios of the smooth max."""
    if kind == "worst":
        return smooth_max(v.reshape(-1), tau) if v.size > 1 else v.reshape(())
    inner = jax.vmap(lambda r: smooth_max(r, tau))(v) if v.shape[1] > 1 else v[:, 0]
    return jnp.mean(inner)


def _peak_derivatives(design: Design, u, scenario, sample, y, b, second: bool):
    r"""Gradient (and Hessian) of one peak value ``P(u) = max_branch A`` at its converged point ``y = (X, ω)``.

    The peak maximises ``A(X)`` over the branch ``R(y, u) = 0``: with ``λ`` from
    ``[R_y; bᵀ]ᵀ [λ; μ] = [∇A; 0]`` (μ = 0 at a peak) and ``ℒ(y, u) = A(X) − λᵀR(y, u)``, the envelope theorem
    gives ``∇P = ℒ_u = −λᵀR_u``, and the second-order sensitivity of a parametric optimum (Fiacco 1976,
    *Math. Programming* 10, 287–311) ``∇²P = ℒ_uu + ℒ_uy Y − R_uᵀ Λ`` with
    ``[[ℒ_yy, −R_yᵀ], [R_y, 0]] [Y; Λ] = −[ℒ_yu; R_u]`` (``Y = dy/du``, ``Λ = dλ/du``). Only first and second
    derivatives of the residual enter, by autodiff (one Hessian of the scalar ℒ).
    """
    A = measure_function(design.basis, design.dof, design.measure)
    n1 = y.shape[0]

    def R(yy, w):
        return hb_residual(design.model_at(design.pmap.to_p(w), scenario, sample), design.basis, yy[:-1], yy[-1])

    Ry, Ru = jax.jacfwd(R, argnums=(0, 1))(y, u)
    Jb = jnp.vstack([Ry, (b / jnp.linalg.norm(b))[None]])
    lam = jnp.linalg.solve(Jb.T, jnp.concatenate([jax.grad(A)(y[:-1]), jnp.zeros(1)]))[:-1]
    g = -lam @ Ru
    if not second:
        return g, None
    HL = jax.hessian(lambda z: A(z[: n1 - 1]) - lam @ R(z[:n1], z[n1:]))(jnp.concatenate([y, u]))
    Lyy, Lyu, Luu = HL[:n1, :n1], HL[:n1, n1:], HL[n1:, n1:]
    n = Ry.shape[0]
    K = jnp.block([[Lyy, -Ry.T], [Ry, jnp.zeros((n, n))]])
    sol = jnp.linalg.solve(K, -jnp.concatenate([Lyu, Ru]))
    Y, Lam = sol[:n1], sol[n1:]
    return g, Luu + Lyu.T @ Y - Ru.T @ Lam


def root_derivatives(R, q, y, u, second: bool):
    r"""Gradient (and Hessian) of ``P(u) = q(y(u))`` where ``R(y(u), u) = 0`` (R square, regular at y).

    Adjoint ``λ = R_y^{-T}∇q``; with ``ℒ(y, u) = q(y) − λᵀR(y, u)`` (λ held fixed, ℒ = P on the solution set
    and ``ℒ_y = 0`` at y): ``∇P = ℒ_u = −λᵀR_u`` and ``∇²P = Tᵀ ∇²ℒ T`` with ``T = [Y; I]``,
    ``Y = dy/du = −R_y^{-1}R_u`` (second-order adjoint sensitivity). First and second derivatives of R by
    autodiff, none of the solve.
    """
    Ry, Ru = jax.jacfwd(R, argnums=(0, 1))(y, u)
    lam = jnp.linalg.solve(Ry.T, jax.grad(q)(y))
    g = -lam @ Ru
    if not second:
        return g, None
    n1 = y.shape[0]
    HL = jax.hessian(lambda z: q(z[:n1]) - lam @ R(z[:n1], z[n1:]))(jnp.concatenate([y, u]))
    T = jnp.vstack([-jnp.linalg.solve(Ry, Ru), jnp.eye(u.shape[0])])
    return g, T.T @ HL @ T


def _target_derivatives(u, design: Design, seeds, second: bool):
    """``(v, G, H, points)`` of a modal target's entries (:func:`root_derivatives` per entry: exact gradients
    by the adjoint and Hessians by the second-order adjoint; the exact Jenkins element has exact second
    derivatives too)."""
    tgt = design.target
    v, pts = peak_values(u, design, seeds)

    def one(scenario, sample, seed, ys):
        def entry(i, y):
            def R(yy, ww):
                return tgt.residual(design.model_at(design.pmap.to_p(ww), scenario, sample), seed, design.basis, yy, i)

            return root_derivatives(R, lambda yy: tgt.value(yy, design.basis), y, u, second)

        return jax.vmap(entry)(jnp.arange(ys.shape[0]), ys)

    G, H = jax.vmap(one)(design.scenarios, design.samples, seeds, pts.y)
    return v, G, H, pts


def next_seeds(design: Design, seeds, tracked):
    """``(seeds, valid)``: warm starts from the converged entries and where they may be reused (an FRF peak
    must still be a maximum, ``d²A/ds² < 0``); re-seeding from a continuation is needed elsewhere."""
    if design.target is None:
        return PeakSeed(y=tracked.y, b=tracked.b), tracked.second < 0
    return seeds.replace(y=tracked.y), jnp.ones(tracked.status.shape, bool)


def peak_derivatives(u, design: Design, seeds: PeakSeed | None, second: bool = False):
    """``(v, G, H, tracked)``: the tracked peak values (m, k), their exact gradients dv/du (m, k, n), their
    exact Hessians (m, k, n, n; None unless ``second``) and the :class:`hbjax.studies.peak.Tracked` peaks
    (None for a user function). Derivatives are formed explicitly (:func:`_peak_derivatives`), not by
    differentiating the peak solve."""
    u = jax.lax.stop_gradient(u)
    if design.fn is not None:
        def f(w):
            return peak_values(w, design, None)[0]

        return f(u), jax.jacfwd(f)(u), jax.hessian(f)(u) if second else None, None
    if design.target is not None:
        return _target_derivatives(u, design, seeds, second)
    v, tr = peak_values(u, design, seeds)
    y = jnp.concatenate([tr.X, tr.omega[..., None]], axis=-1)
    per_peak = jax.vmap(lambda yy, bb, s, sa: _peak_derivatives(design, u, s, sa, yy, bb, second),
                        in_axes=(0, 0, None, None))
    G, H = jax.vmap(per_peak)(y, seeds.b, design.scenarios, design.samples)
    return v, G, H, tr


def peak_gradients(u, design: Design, seeds: PeakSeed | None):
    """``(v, G)``: peak values (m, k) and their exact gradients (m, k, n)."""
    return peak_derivatives(u, design, seeds)[:2]


@jax.custom_jvp
def attach_derivative(u, value, derivative):
    """``value`` with the derivative ``d value/du = derivative`` (both computed beforehand, not traced
    through again): the libraries' autodiff then costs nothing beyond the evaluation itself."""
    return value


@attach_derivative.defjvp
def _attach_derivative_jvp(primals, tangents):
    _, value, derivative = primals
    return value, derivative @ tangents[0]


def second_order(u, design: Design, seeds):
    """``(v, G, H, tracked)``: peak values (m, k), gradients (m, k, n), exact Hessians (m, k, n, n)."""
    return peak_derivatives(u, design, seeds, second=True)


def aggregate_derivatives(v, G, H, kind, tau):
    """Value, gradient and Hessian of ``F = aggregate(v(u))`` from those of the entries (chain rule)."""
    def agg(vv):
        return aggregate(vv, kind, tau)

    w = jax.grad(agg)(v)
    Hv = jax.hessian(agg)(v)  # (m, k, m, k)
    g = jnp.einsum("mk,mkn->n", w, G)
    hess = jnp.einsum("mk,mkij->ij", w, H) + jnp.einsum("ai,ab,bj->ij", G.reshape(v.size, -1),
                                                          Hv.reshape(v.size, v.size), G.reshape(v.size, -1))
    return agg(v), g, hess


class Evaluation(Pytree):
    """One exact evaluation at u: peak values ``v`` (m, k), gradients ``G`` (m, k, n), the aggregate's
    value ``F``, gradient ``g`` and Hessian ``H``, and the peaks' frequencies ``omega`` (m, k)."""

    _data = ("v", "G", "F", "g", "H", "omega")


def evaluation(u, design: Design, seeds, tau):
    v, G, Hv, tr = second_order(u, design, seeds)
    F, g, H = aggregate_derivatives(v, G, Hv, design.kind, tau)
    return Evaluation(v=v, G=G, F=F, g=g, H=H, omega=None if tr is None else tr.omega), Hv


def objective(u, args):
    """``F(u)`` for optimistix, with aux ``(v, ∇F, seeds, status, valid)`` (values, gradient, and what
    re-seeding needs: :func:`next_seeds`; :func:`objective_structs`); its derivative is the envelope gradient.
    +inf where a tracked entry did not converge (the line search then shortens the step)."""
    design, seeds, tau = args
    v, G, _, tr = peak_derivatives(u, design, seeds)
    val = aggregate(v, design.kind, tau)
    ok = jnp.isfinite(val)
    g = jnp.einsum("mk,mkn->n", jax.grad(lambda vv: aggregate(vv, design.kind, tau))(v), G)
    if tr is not None:
        ok = ok & jnp.all(tr.status == RESULTS.CONVERGED)
        new, valid = next_seeds(design, seeds, tr)
        aux = (v, g, new, tr.status.astype(jnp.int32), valid)
    else:
        aux = (v, g, None, None, None)
    return attach_derivative(u, jnp.where(ok, val, jnp.inf), g), aux


def _shapes(design: Design, seeds):
    """(m, k, n, n1): scenarios, peaks per scenario, parameters, unknowns of one peak."""
    m, n = design.scenarios.shape
    k, n1 = (1, 0) if seeds is None else seeds.y.shape[1:]
    return m, k, n, n1


def objective_structs(design: Design, seeds):
    """Shapes of :func:`objective`'s value and aux, without tracing it (a trace costs as much as a compile)."""
    m, k, n, n1 = _shapes(design, seeds)
    f = jax.ShapeDtypeStruct((), jnp.float64)
    g = jax.ShapeDtypeStruct((n,), jnp.float64)
    if design.fn is not None:
        return f, (jax.ShapeDtypeStruct((1, 1), jnp.float64), g, None, None, None)
    seed_structs = jax.tree_util.tree_map(lambda x: jax.ShapeDtypeStruct(x.shape, x.dtype), seeds)
    a = (jax.ShapeDtypeStruct((m, k), jnp.float64), g, seed_structs, jax.ShapeDtypeStruct((m, k), jnp.int32),
         jax.ShapeDtypeStruct((m, k), jnp.bool_))
    return f, a


def kkt_structs(design: Design, seeds):
    """Shapes of :func:`kkt_residual`'s value and aux (an :class:`Evaluation`), without tracing it."""
    m, k, n, _ = _shapes(design, seeds)
    f64 = jnp.float64
    ev = Evaluation(v=jax.ShapeDtypeStruct((m, k), f64), G=jax.ShapeDtypeStruct((m, k, n), f64),
                    F=jax.ShapeDtypeStruct((), f64), g=jax.ShapeDtypeStruct((n,), f64),
                    H=jax.ShapeDtypeStruct((n, n), f64),
                    omega=None if design.fn is not None else jax.ShapeDtypeStruct((m, k), f64))
    return jax.ShapeDtypeStruct((n + 1 + m * k,), f64), ev


def kkt_residual(z, args):
    """The KKT system of ``min t s.t. v_i(u) ≤ t`` over all N = m·k entries, the inactive ones masked.

    Unknowns ``z = (u, t, λ)`` (n + 1 + N); rows ``Σ λ_i ∇v_i`` (n), ``v_i − t`` where ``active_i`` else
    ``λ_i`` (N), ``Σ λ_i − 1`` (1). Its Jacobian ``[[Σ λ_i ∇²v_i, 0, Gᵀ], [G, −1, 0], [0, 0, 1ᵀ]]`` (masked
    alike) comes from one second-order evaluation. Aux: the :class:`Evaluation` at u. Fixed shapes, so one
    compiled Newton step serves every active set, and plain evaluations (all entries inactive) too.
    """
    design, seeds, active, tau = args
    n = len(design.names)
    zs = jax.lax.stop_gradient(z)  # the derivative is attached below, not traced through the evaluation
    u, t, lam = zs[:n], zs[n], zs[n + 1:]
    ev, Hv = evaluation(u, design, seeds, tau)
    N = lam.shape[0]
    v, G, H = ev.v.reshape(N), ev.G.reshape(N, n), Hv.reshape(N, n, n)
    a = active.astype(float)
    F = jnp.concatenate([G.T @ lam, jnp.where(active, v - t, lam), (jnp.sum(lam) - 1.0)[None]])
    J = jnp.block([[jnp.einsum("a,aij->ij", lam, H), jnp.zeros((n, 1)), G.T],
                   [a[:, None] * G, -a[:, None], jnp.diag(1.0 - a)],
                   [jnp.zeros((1, n)), jnp.zeros((1, 1)), jnp.ones((1, N))]])
    return attach_derivative(z, F, J), ev


