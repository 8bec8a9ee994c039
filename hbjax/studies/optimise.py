r"""Gradient-based design of FRF peaks: nominal, min–max (several peaks) and robust.

``hb.studies.optimise(model, params=("beta",), omega=(a, b), harmonics=H, ...)`` minimises the tracked
FRF peak (:mod:`hbjax.studies.peak`) over named model parameters.

**Parametrisation and bounds.** Each parameter ``p`` is mapped from an unconstrained ``u``: with bounds
``(lo, hi)``, ``p = lo + (hi − lo)·σ(s)`` (σ the logistic function), in ``log p`` when the parameter is
log-parametrised (default for β, k_d/k, ζ, f: positive scale parameters); without bounds ``p = exp(s)``
(log) or ``p = s``; and ``s = s_0 + σ_u u`` with ``σ_u = 1/\sqrt{|∂²F/∂s²|}`` at the start (exact
second derivatives, see below), so that unit steps in ``u`` are Newton-sized. The optimiser never
evaluates outside the bounds, also inside its line search.

**Optimiser.** :class:`optimistix.LBFGS` (its backtracking Armijo line search, gradients in forward
mode through the envelope-theorem ``custom_jvp`` of the peak), one compiled step per call. The Python
loop between steps re-seeds the peak tracking from the last accepted peaks (warm start) and, if the
extended-system Newton failed or the tracked point is no longer a maximum, from a full continuation
(counted in ``frf_evaluations``). ``method="adam"`` is :func:`optax.adam` for comparison.

**Several peaks / worst case.** The objective is the maximum of a vector ``v(p)`` (all tracked peaks of
all scenarios), not smooth where two entries are equal — exactly where the min–max optimum usually sits
(Den Hartog's equal peaks). It is minimised first through the smooth maximum
``τ log Σ exp(v_i/τ)`` with a decreasing temperature ``τ`` (each stage warm-started), then *polished*
exactly: :func:`optimistix.root_find` (Newton) on the KKT conditions of the epigraph problem
``min t s.t. v_i(p) ≤ t`` with the active set from the smooth stage (``Σ λ_i ∇v_i = 0``, ``v_i = t``,
``Σ λ_i = 1``). With one peak the polish is Newton on ``∇v = 0``.

**Exact second derivatives.** The gradient of a peak value is the envelope theorem's
``∇v = −λᵀ ∂R/∂p`` with ``[J; bᵀ]ᵀ [λ; μ] = [∇A; 0]`` at the peak ``y* = (X*, ω*)``. Written in plain JAX
(:func:`peak_gradients`) with ``y*`` carrying its implicit-function-theorem derivative, its forward-mode
Jacobian is the exact Hessian (second derivatives of the residual only): it gives the Newton matrix
of the polish and the preconditioning, no finite differences.

**Robust design.** ``robust={"param": "beta", "rel": 0.2, "n": 5, "kind": "worst"|"mean"}`` evaluates the
peak at ``p·(1 + rel·ξ_j)``, ``ξ_j`` equispaced in [−1, 1] (one tracked seed per scenario, one vmapped
call), and minimises their maximum (``"worst"``, min–max as above) or mean (``"mean"``).

Evaluation counts: ``n_evaluations`` counts compiled evaluations of all tracked peaks (Newton on the
extended system from a warm start, with first or second derivatives), ``frf_evaluations`` the
continuations (seeding and the final check).
"""

from __future__ import annotations

import time
import warnings
from dataclasses import dataclass, field
from typing import Callable, Sequence

import equinox as eqx
import jax
import jax.numpy as jnp
import lineax as lx
import numpy as np
import optax
import optimistix as optx

from .. import _validate
from .._pytree import Pytree
from ..fourier import HarmonicBasis
from ..model import Model
from ..residual import hb_residual, make_basis
from ..solve import NewtonOptions, NewtonStatus
from .peak import PeakSeed, measure_function, peak, track

# closed-form references of the classic test problem, kept importable here for the damper notebook
from ..models.tmd import den_hartog, nishihara_asami, receptance_peaks, tuned_mass_damper  # noqa: F401

__all__ = ["optimise", "OptimiseResult", "smooth_max", "peak_gradients", "LOG_PARAMS"]

#: parameters log-parametrised by default (positive scales)
LOG_PARAMS = ("beta", "kd_over_k", "zeta", "f", "mu", "force", "gamma_pos")

#: L-BFGS gradients in forward mode: n_params directions through the envelope custom_jvp
_LBFGS_OPTIONS = {"autodiff_mode": "fwd"}


def smooth_max(v, tau):
    """``τ log Σ exp(v_i / τ)``: ≥ max v, within τ·log(len v) of it, smooth."""
    v = jnp.asarray(v)
    return tau * jax.scipy.special.logsumexp(v / tau)


@dataclass
class OptimiseResult:
    """``params`` (dict name → value), ``x`` (array, same order as ``names``), ``value`` (objective at x:
    largest peak, or the robust aggregate), ``peaks`` (tracked peak values at x, flattened over scenarios),
    ``history`` (dict of arrays: ``iteration, value, n_evaluations, tau`` and one column per parameter),
    ``n_evaluations`` (compiled peak evaluations), ``frf_evaluations`` (continuations), ``converged``,
    ``message``, ``seconds``, ``check`` (the objective re-evaluated from fresh continuations at x)."""

    names: tuple[str, ...]
    x: np.ndarray
    value: float
    peaks: np.ndarray
    history: dict
    n_evaluations: int
    frf_evaluations: int
    converged: bool
    message: str
    seconds: float
    check: float | None = None
    peak_omegas: np.ndarray | None = None
    info: dict = field(default_factory=dict)

    @property
    def params(self) -> dict[str, float]:
        return {k: float(v) for k, v in zip(self.names, self.x)}

    def summary(self) -> dict:
        return {"params": self.params, "value": float(self.value), "peaks": [float(v) for v in self.peaks],
                "n_evaluations": int(self.n_evaluations), "frf_evaluations": int(self.frf_evaluations),
                "converged": bool(self.converged), "message": self.message, "seconds": float(self.seconds),
                "check": None if self.check is None else float(self.check)}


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

    Either the tracked peaks of ``model`` (``measure`` of DOF ``dof``) at ``p·scenarios[j]`` from seeds,
    or a user function ``fn(p) -> scalar`` (then ``model`` is None). ``kind``: ``"worst"`` (smooth max
    over all entries) or ``"mean"`` (mean over scenarios of the smooth max over peaks).
    """

    _data = ("model", "scenarios", "pmap")
    _static = ("names", "basis", "dof", "measure", "options", "kind", "fn")

    def model_at(self, p, scenario) -> Model:
        p = p * scenario
        return self.model.with_params(**{k: p[i] for i, k in enumerate(self.names)})


def _peak_values(u, design: Design, seeds: PeakSeed | None, locate: bool = False):
    """``v`` (m, k) and the :class:`hbjax.studies.peak.Tracked` peaks (None for a user function)."""
    p = design.pmap.to_p(u)
    if design.fn is not None:
        return jnp.reshape(design.fn(p), (1, 1)), None

    def one(scenario, seed):
        return track(design.model_at(p, scenario), seed, design.basis, design.dof, design.measure,
                     design.options, locate=locate)

    tr = jax.vmap(one)(design.scenarios, seeds)
    return tr.amplitude, tr


def aggregate(v, kind: str, tau):
    """v: (m, k) peaks. ``"worst"``: smooth max over all; ``"mean"``: mean over scenarios of the smooth max."""
    if kind == "worst":
        return smooth_max(v.reshape(-1), tau) if v.size > 1 else v.reshape(())
    inner = jax.vmap(lambda r: smooth_max(r, tau))(v) if v.shape[1] > 1 else v[:, 0]
    return jnp.mean(inner)


def _envelope_gradient(design: Design, u, scenario, y, b):
    """``dv/du = −λᵀ ∂R/∂u`` at the peak ``y = (X, ω)``, ``[J; bᵀ]ᵀ [λ; μ] = [∇A; 0]`` (μ = 0 at a peak)."""
    A = measure_function(design.basis, design.dof, design.measure)

    def R(w, v):
        return hb_residual(design.model_at(design.pmap.to_p(w), scenario), design.basis, v[:-1], v[-1])

    Jb = jnp.vstack([jax.jacfwd(R, argnums=1)(u, y), (b / jnp.linalg.norm(b))[None]])
    lam = jnp.linalg.solve(Jb.T, jnp.concatenate([jax.grad(A)(y[:-1]), jnp.zeros(1)]))[:-1]
    return -lam @ jax.jacfwd(R, argnums=0)(u, y)


def peak_gradients(u, design: Design, seeds: PeakSeed | None):
    """``(v, G, tracked)``: the tracked peak values (m, k), their exact gradients dv/du (m, k, n) and the
    :class:`hbjax.studies.peak.Tracked` peaks (None for a user function).

    Plain JAX: ``jax.jacfwd`` of ``G`` is the exact Hessian of each peak value (the peak location enters
    through its implicit-function-theorem derivative), which the KKT polish and the preconditioning use.
    """
    if design.fn is not None:
        def f(w):
            return _peak_values(w, design, None)[0]

        return f(u), jax.jacfwd(f)(u), None
    v, tr = _peak_values(u, design, seeds, locate=True)
    y = jnp.concatenate([tr.X, tr.omega[..., None]], axis=-1)
    per_peak = jax.vmap(lambda yy, bb, s: _envelope_gradient(design, u, s, yy, bb), in_axes=(0, 0, None))
    G = jax.vmap(per_peak)(y, seeds.b, design.scenarios)
    return v, G, tr


@jax.custom_jvp
def _attach(u, value, derivative):
    """``value`` with the derivative ``d value/du = derivative`` (both computed beforehand, not traced
    through again): the libraries' autodiff then costs nothing beyond the evaluation itself."""
    return value


@_attach.defjvp
def _attach_jvp(primals, tangents):
    _, value, derivative = primals
    return value, derivative @ tangents[0]


def _second_order(u, design: Design, seeds):
    """``(v, G, H, tracked)``: peak values (m, k), gradients (m, k, n), exact Hessians (m, k, n, n)."""
    def vg(w):
        v, G, tr = peak_gradients(w, design, seeds)
        return G, (v, G, tr)

    H, (v, G, tr) = jax.jacfwd(vg, has_aux=True)(u)
    return v, G, H, tr


def _aggregate_derivatives(v, G, H, kind, tau):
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


def _evaluation(u, design: Design, seeds, tau):
    v, G, Hv, tr = _second_order(u, design, seeds)
    F, g, H = _aggregate_derivatives(v, G, Hv, design.kind, tau)
    return Evaluation(v=v, G=G, F=F, g=g, H=H, omega=None if tr is None else tr.omega), Hv


def _objective(u, args):
    """``F(u)`` for optimistix, with aux ``(v, tracked)``; its derivative is the envelope gradient.
    +inf where a tracked peak did not converge (the line search then shortens the step)."""
    design, seeds, tau = args
    v, G, tr = peak_gradients(jax.lax.stop_gradient(u), design, seeds)
    val = aggregate(v, design.kind, tau)
    ok = jnp.isfinite(val)
    if tr is not None:
        ok = ok & jnp.all(tr.status == NewtonStatus.CONVERGED)
    g = jnp.einsum("mk,mkn->n", jax.grad(lambda vv: aggregate(vv, design.kind, tau))(v), G)
    return _attach(u, jnp.where(ok, val, jnp.inf), g), (v, tr)


# ---------------------------------------------------------------------------------------------
# seeding from continuations (Python: between compiled calls)
# ---------------------------------------------------------------------------------------------
@dataclass
class _Seeder:
    """Seeds of the tracked peaks from full continuations (:func:`hbjax.studies.peak`), counted."""

    design: Design
    omega: tuple[float, float]
    n_peaks: int | None
    frf_kwargs: dict
    frf_evaluations: int = 0

    def one(self, p) -> PeakSeed:
        d = self.design
        pk = peak(d.model.with_params(**{k: float(p[i]) for i, k in enumerate(d.names)}), self.omega,
                  d.basis.harmonics, d.dof, d.measure, n_time=d.basis.n_time, options=d.options, **self.frf_kwargs)
        self.frf_evaluations += pk.frf_evaluations
        y, b = pk.seed.y, pk.seed.b
        k = self.n_peaks or y.shape[0]
        if y.shape[0] < k:  # pad with copies of the largest peak (duplicates do not change a max)
            y = jnp.concatenate([y, jnp.repeat(y[:1], k - y.shape[0], 0)])
            b = jnp.concatenate([b, jnp.repeat(b[:1], k - b.shape[0], 0)])
        self.n_peaks = k
        return PeakSeed(y=y[:k], b=b[:k])

    def all(self, p) -> PeakSeed:
        seeds = [self.one(np.asarray(p) * np.asarray(s)) for s in self.design.scenarios]
        return jax.tree_util.tree_map(lambda *a: jnp.stack(a), *seeds)

    def refresh(self, p, seeds: PeakSeed, tr) -> PeakSeed:
        """Warm start from the converged peaks; a fresh continuation where tracking failed or the tracked
        point is no longer a maximum."""
        bad = (np.asarray(tr.status) != NewtonStatus.CONVERGED) | ~(np.asarray(tr.second) < 0)
        new = PeakSeed(y=tr.y, b=tr.b)
        for j in np.unique(np.nonzero(bad)[0]):
            fresh = self.one(np.asarray(p) * np.asarray(self.design.scenarios[j]))
            new = PeakSeed(y=new.y.at[j].set(fresh.y), b=new.b.at[j].set(fresh.b))
        return new


# ---------------------------------------------------------------------------------------------
# the stages: preconditioning, quasi-Newton descent, KKT polish, verification
# ---------------------------------------------------------------------------------------------
def _precondition(design: Design, ev: Evaluation) -> Design:
    """σ_i = 1/sqrt|∂²F/∂s_i²| from the exact Hessian at the start, at most a 0.1 step in s where the
    curvature is tiny or negative."""
    curv = np.maximum(np.abs(np.diag(np.asarray(ev.H))), np.abs(np.asarray(ev.g)) / 0.1)
    curv = np.where(curv > 0, curv, 1.0)
    return design.replace(pmap=design.pmap.replace(sigma=jnp.asarray(1.0 / np.sqrt(curv))))


@eqx.filter_jit
def _lbfgs_init(solver, u, args):
    f_struct, aux_struct = jax.eval_shape(lambda: _objective(u, args))
    return solver.init(_objective, u, args, _LBFGS_OPTIONS, f_struct, aux_struct, frozenset())


@eqx.filter_jit
def _lbfgs_step(solver, u, args, state):
    u, state, aux = solver.step(_objective, u, args, _LBFGS_OPTIONS, state, frozenset())
    done, result = solver.terminate(_objective, u, args, _LBFGS_OPTIONS, state, frozenset())
    return u, state, aux, done, result


@jax.jit
def _adam_step(u, state, args, learning_rate):
    (val, aux), g = jax.value_and_grad(_objective, has_aux=True)(u, args)
    d, state = optax.adam(learning_rate).update(g, state, u)
    return u + d, state, val, aux


class _History:
    def __init__(self, names):
        self.names = names
        self.cols = {"iteration": [], "value": [], "n_evaluations": [], "tau": [], **{k: [] for k in names}}

    def record(self, it, p, val, n_eval, tau, progress):
        for key, x in (("iteration", it), ("value", float(val)), ("n_evaluations", n_eval), ("tau", float(tau))):
            self.cols[key].append(x)
        for i, k in enumerate(self.names):
            self.cols[k].append(float(p[i]))
        if progress:
            print(f"  it {it:3d}  value {float(val):.10g}  evaluations {n_eval}  p {np.asarray(p)}")

    def arrays(self) -> dict:
        return {k: np.asarray(v) for k, v in self.cols.items()}


def _descend(design, seeds, seeder, u, tau, *, method, max_steps, gtol, learning_rate, hist, counters, progress):
    """One smooth stage at temperature τ: L-BFGS (optimistix) or Adam steps, re-seeding in between.

    Returns ``(u, seeds, converged, message)``; ``counters`` holds ``it`` and ``n_eval`` (updated).
    """
    args = (design, seeds, jnp.asarray(tau))
    if method == "adam":
        state = optax.adam(learning_rate).init(u)
        for _ in range(max_steps):
            u_new, state, val, (v, tr) = _adam_step(u, state, args, learning_rate)
            counters["n_eval"] += 1
            counters["it"] += 1
            if tr is not None:
                seeds = seeder.refresh(design.pmap.to_p(u), seeds, tr)
            hist.record(counters["it"], design.pmap.to_p(u), val, counters["n_eval"], tau, progress)
            u, args = u_new, (design, seeds, jnp.asarray(tau))
        return u, seeds, False, "reached max_steps (adam has no convergence test)"
    solver = optx.LBFGS(rtol=gtol, atol=gtol)
    state = _lbfgs_init(solver, u, args)
    recorded = None
    for _ in range(max_steps):
        u_prev = u
        u, state, (v, tr), done, result = _lbfgs_step(solver, u, args, state)
        counters["n_eval"] += 1
        # the aux returned by a step belongs to the point the step started from (optimistix's convention)
        if tr is not None:
            seeds = seeder.refresh(design.pmap.to_p(u_prev), seeds, tr)
            args = (design, seeds, jnp.asarray(tau))
        if recorded is None or bool(jnp.any(u_prev != recorded)):
            recorded = u_prev
            counters["it"] += 1
            hist.record(counters["it"], design.pmap.to_p(u_prev), aggregate(v, design.kind, tau),
                        counters["n_eval"], tau, progress)
        if bool(done):
            if result != optx.RESULTS.successful:
                return u, seeds, False, f"L-BFGS stopped: {optx.RESULTS[result]}"
            return u, seeds, True, "L-BFGS converged"
    return u, seeds, False, "reached max_steps"


def _kkt_residual(z, args):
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
    ev, Hv = _evaluation(u, design, seeds, tau)
    N = lam.shape[0]
    v, G, H = ev.v.reshape(N), ev.G.reshape(N, n), Hv.reshape(N, n, n)
    a = active.astype(float)
    F = jnp.concatenate([G.T @ lam, jnp.where(active, v - t, lam), (jnp.sum(lam) - 1.0)[None]])
    J = jnp.block([[jnp.einsum("a,aij->ij", lam, H), jnp.zeros((n, 1)), G.T],
                   [a[:, None] * G, -a[:, None], jnp.diag(1.0 - a)],
                   [jnp.zeros((1, n)), jnp.zeros((1, 1)), jnp.ones((1, N))]])
    return _attach(z, F, J), ev


#: one solver configuration (its tolerances are static: another value would compile another program)
_NEWTON = optx.Newton(rtol=1e-10, atol=1e-10, linear_solver=lx.AutoLinearSolver(well_posed=False))


@eqx.filter_jit
def _newton_init(solver, z, args):
    f_struct, aux_struct = jax.eval_shape(lambda: _kkt_residual(z, args))
    return solver.init(_kkt_residual, z, args, {}, f_struct, aux_struct, frozenset())


@eqx.filter_jit
def _newton_step(solver, z, args, state):
    """One optimistix Newton step on the KKT system; the aux is the :class:`Evaluation` at the input z."""
    z_new, state, ev = solver.step(_kkt_residual, z, args, {}, state, frozenset())
    done, result = solver.terminate(_kkt_residual, z_new, args, {}, state, frozenset())
    return z_new, state, ev, done, result


def evaluate(u, design: Design, seeds, tau) -> Evaluation:
    """Everything the driver needs at u outside the L-BFGS loop (exact values, gradients, Hessian),
    through the compiled KKT Newton step with every entry inactive."""
    N = design.scenarios.shape[0] * (1 if seeds is None else seeds.y.shape[1])
    z = jnp.concatenate([jnp.asarray(u), jnp.zeros(1 + N)])
    args = (design, seeds, jnp.zeros(N, bool), jnp.asarray(tau, float))
    return _newton_step(_NEWTON, z, args, _newton_init(_NEWTON, z, args))[2]


def _active_set(v, n: int, tol: float, scale: float) -> np.ndarray:
    """Mask of the entries within ``tol`` of the max; identical entries (duplicated seeds, padded peaks)
    count once; at most n + 1 (a vertex of the epigraph in n parameters)."""
    v = np.asarray(v).reshape(-1)
    uniq: list[int] = []
    for i in np.nonzero(v >= v.max() - tol)[0]:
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
    args = (design, seeds, jnp.asarray(active), jnp.asarray(1.0))
    state = _newton_init(_NEWTON, z, args)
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


def _final_value(v, kind: str) -> float:
    v = np.asarray(v)
    return float(np.max(v)) if kind == "worst" else float(np.mean(np.max(v, axis=1)))


# ---------------------------------------------------------------------------------------------
# the driver
# ---------------------------------------------------------------------------------------------
def _check_args(names, method, max_steps, gtol, bounds):
    if not names:
        raise ValueError("params: give at least one parameter name")
    if method not in ("lbfgs", "adam"):
        raise ValueError(f"method: must be 'lbfgs' or 'adam', got {method!r}")
    if not isinstance(max_steps, (int, np.integer)) or max_steps < 1:
        raise ValueError(f"max_steps: must be an integer >= 1, got {max_steps!r}")
    _validate.positive("gtol", gtol)
    for k in bounds:
        if k not in names:
            raise ValueError(f"bounds: {k!r} is not one of the optimised params {names}")


def _start(objective_or_model, names, x0, robust) -> tuple[Model | None, np.ndarray]:
    if isinstance(objective_or_model, Model):
        model = objective_or_model
        if model.builder is None:
            raise ValueError("objective_or_model: the model has no named parameters; build it with a "
                             "@model_constructor or pass a callable objective")
        unknown = [k for k in names if k not in model.params]
        if unknown:
            raise ValueError(f"params: unknown {unknown}; this model has {sorted(model.params)}")
        if robust is not None and robust.get("param") not in model.params:
            raise ValueError(f"robust['param']: must be a model parameter, got {robust.get('param')!r}")
        start = {k: float(model.params[k]) for k in names}
        start.update({k: float(v) for k, v in (x0 or {}).items()})
        return model, np.array([start[k] for k in names])
    if not callable(objective_or_model):
        raise ValueError("objective_or_model: expected an hb.Model or a callable f(p) -> scalar")
    if x0 is None:
        raise ValueError("x0: a callable objective needs start values {name: value}")
    return None, np.array([float(x0[k]) for k in names])


def _scenarios(robust, names) -> tuple[np.ndarray, str]:
    """Multiplicative factors (m, n) of the parameters, and the aggregation kind."""
    if robust is None:
        return np.ones((1, len(names))), "worst"
    rel, n_s, kind = float(robust.get("rel", 0.2)), int(robust.get("n", 5)), robust.get("kind", "worst")
    if kind not in ("worst", "mean"):
        raise ValueError(f"robust['kind']: 'worst' or 'mean', got {kind!r}")
    _validate.in_range("robust['rel']", rel, 0.0, 1.0, lo_open=True, hi_open=True)
    if n_s < 2:
        raise ValueError(f"robust['n']: need >= 2 scenarios, got {n_s}")
    rp = robust["param"]
    if rp not in names:  # the uncertain parameter is scaled, so it must be one of the optimised ones
        raise ValueError(f"robust['param']: {rp!r} must be one of the optimised params {names}")
    scen = np.ones((n_s, len(names)))
    scen[:, names.index(rp)] = 1.0 + rel * np.linspace(-1.0, 1.0, n_s)
    return scen, kind


def optimise(
    objective_or_model: Model | Callable,
    params: Sequence[str] = ("beta",),
    *,
    x0: dict | None = None,
    bounds: dict | None = None,
    log: dict | None = None,
    omega: tuple[float, float] = (0.5, 2.5),
    harmonics=1,
    dof: int = 0,
    measure: str = "h1",
    robust: dict | None = None,
    n_peaks: int | None = None,
    method: str = "lbfgs",
    learning_rate: float = 0.05,
    max_steps: int = 40,
    gtol: float = 1e-9,
    temperatures: Sequence[float] = (1e-2, 1e-3, 1e-4),
    polish: bool = True,
    verify: bool = True,
    options: NewtonOptions = NewtonOptions(),
    progress: bool = False,
    **frf_kwargs,
) -> OptimiseResult:
    """Minimise an FRF peak (or a user objective) over named parameters.

    - ``objective_or_model``: an :class:`hbjax.Model` built by a ``@model_constructor`` (its tracked peak of
      ``measure`` at ``dof`` over ``omega`` is minimised), or a callable ``f(p) -> scalar`` of the parameter
      array ``p`` (JAX-differentiable twice; then ``x0`` is required).
    - ``params``: names; ``x0``: start values (default: the model's); ``bounds``: ``{name: (lo, hi)}``;
      ``log``: ``{name: bool}`` (default True for positive scale parameters, see :data:`LOG_PARAMS`).
    - ``robust``: ``{"param", "rel", "n", "kind"}`` (see the module docstring).
    - ``method``: ``"lbfgs"`` (:class:`optimistix.LBFGS`) or ``"adam"``; ``max_steps`` per stage;
      ``gtol``: L-BFGS ``rtol = atol`` (steps in the preconditioned variable are Newton-sized, so this is
      about the relative gradient norm at termination).
    - ``temperatures``: relative smooth-max temperatures (× the start value) when the objective is a max
      over several peaks/scenarios; ``polish``: exact epigraph KKT Newton afterwards.
    - ``verify``: re-evaluate the result from fresh continuations (guards against a peak that appeared away
      from the tracked ones); stored in ``result.check``.
    """
    t_start = time.perf_counter()
    names = tuple(params)
    bounds = dict(bounds or {})
    _check_args(names, method, max_steps, gtol, bounds)
    model, x0_arr = _start(objective_or_model, names, x0, robust)
    logs = {k: (k in LOG_PARAMS and x0_arr[i] > 0) for i, k in enumerate(names)}
    logs.update(log or {})
    pmap = param_map(names, x0_arr, bounds, logs)
    pmap = pmap.replace(s0=pmap.to_u(x0_arr))  # u = 0 at the start
    scen, kind = _scenarios(robust, names) if model is not None else (np.ones((1, len(names))), "worst")
    basis: HarmonicBasis | None = make_basis(model, harmonics, frf_kwargs.pop("n_time", None)) if model else None
    design = Design(model=model, scenarios=jnp.asarray(scen), pmap=pmap, names=names, basis=basis, dof=dof,
                    measure=measure, options=options, kind=kind,
                    fn=None if model is not None else objective_or_model)
    seeder = _Seeder(design, tuple(omega), n_peaks, frf_kwargs)
    seeds = seeder.all(x0_arr) if model is not None else None

    u = jnp.zeros(len(names))
    ev = evaluate(u, design, seeds, 1.0)
    scale = float(np.max(np.abs(np.asarray(ev.v)))) or 1.0
    smooth_needed = kind == "worst" and ev.v.size > 1
    taus = [t * scale for t in temperatures] if smooth_needed else [1.0]
    ev = evaluate(u, design, seeds, taus[0]) if smooth_needed else ev
    design = _precondition(design, ev)
    counters = {"it": 0, "n_eval": 1}  # the start value with its exact Hessian
    hist = _History(names)
    hist.record(0, x0_arr, ev.F, counters["n_eval"], taus[0], progress)
    converged, message = False, "reached max_steps"
    for tau in taus:
        u, seeds, converged, message = _descend(design, seeds, seeder, u, tau, method=method, max_steps=max_steps,
                                                gtol=gtol, learning_rate=learning_rate, hist=hist,
                                                counters=counters, progress=progress)
    ev = evaluate(u, design, seeds, taus[-1])
    counters["n_eval"] += 1
    info = {}
    if polish and model is not None and kind == "worst":
        # active set: the entries with a softmax weight above e^-4 at the last temperature
        tol = 4.0 * taus[-1] if smooth_needed else 1e-3 * scale
        u_pol, ev_pol, n_pol, ok, lam = kkt_polish(design, seeds, u, ev, tol, scale)
        counters["n_eval"] += n_pol
        # a KKT point of the wrong active set can be worse: keep the polish only if it does not lose
        ok = ok and float(np.max(ev_pol.v)) <= float(np.max(ev.v)) * (1 + 1e-7)
        if ok:
            u, ev, converged = u_pol, ev_pol, True
            message = "KKT polish of the epigraph problem converged"
            counters["it"] += 1
            hist.record(counters["it"], design.pmap.to_p(u), float(np.max(ev.v)), counters["n_eval"], 0.0, progress)
        info.update(polish_converged=ok, multipliers=lam)
    x = np.asarray(design.pmap.to_p(u))
    check = None
    if verify and model is not None:
        check = _final_value(evaluate(u, design, seeder.all(x), 1.0).v, kind)
    if not converged:
        warnings.warn(f"hb.studies.optimise: {message}", RuntimeWarning, stacklevel=2)
    return OptimiseResult(names=names, x=x, value=_final_value(ev.v, kind), peaks=np.asarray(ev.v).reshape(-1),
                          history=hist.arrays(), n_evaluations=counters["n_eval"],
                          frf_evaluations=seeder.frf_evaluations, converged=converged, message=message,
                          seconds=time.perf_counter() - t_start, check=check,
                          peak_omegas=None if ev.omega is None else np.asarray(ev.omega).reshape(-1), info=info)
