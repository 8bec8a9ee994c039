r"""Pseudo-arclength continuation, one compiled call per branch (or per vmapped batch of branches).

Unknowns ``y = [z, λ]`` with ``R(z, λ) = 0`` (``nz`` equations, see :class:`hbjax.residual.Problem`).
Each step (Keller 1977; Allgower & Georg, *Introduction to Numerical Continuation Methods*, 2003):

1. predictor ``y_p = y_k + Δs·t_k`` along the unit tangent (weighted norm ``‖v‖² = vᵀWv``,
   ``W = diag(w_x, …, w_x, w_p)``: unknowns vs parameter);
2. corrector: Newton on ``[R(y); t_kᵀW(y − y_p)] = 0``;
3. accepted if converged and the new tangent turned by less than ``max_turn``; the tangent is the
   solution of ``[J_R; t_kᵀW] t = [0; 1]``, normalised (which keeps the orientation);
4. ``Δs ← clip(Δs·n_opt/iterations, Δs_min, Δs_max)``; a failed step halves ``Δs``, and the branch
   stops with ``STEP_COLLAPSED`` once ``|Δs| < Δs_min``.

The loop stops at a parameter bound (the last point is solved exactly *on* the bound), at
``max_points``, or when the branch returns to its start (closure: the start lies within half a
step of the last segment, with the tangent pointing the same way; isolas need it).

Folds are detected as sign changes of the tangent's λ-component and located by the minimally
augmented system in :mod:`hbjax.bifurcation`. The sign of ``det [J_R; tᵀ]`` is stored per point:
it changes at simple branch points.

Everything between the start and the located events is one ``lax.while_loop`` writing into
preallocated ``(max_points, nz + 1)`` buffers, and the same function is ``vmap``-ed over a batch
of problems (stacked models) and start points.
"""

from __future__ import annotations

import os
import warnings
from dataclasses import dataclass
from functools import partial

import jax
import jax.numpy as jnp
import numpy as np

from . import _validate
from ._pytree import Pytree
from .branch import Branch, BranchStatus, Event, EventKind
from .model import Model
from .residual import Problem, make_basis
from .solve import NewtonOptions, NewtonStatus, Solution, linear_guess, newton


@dataclass(frozen=True)
class ContinuationOptions:
    """Shape-fixing and iteration limits (static: changing them recompiles).

    ``batching`` says how a batch of branches runs, always as one compiled program: ``"vmap"``
    advances all lanes together (what an accelerator wants); ``"map"`` runs the lanes one after
    another (``lax.map``), so each lane stops when it is done and every ``lax.cond`` really skips
    work. On a CPU, vmap gains nothing (every lane waits for the longest, both sides of every cond
    run) and compiles ~2× longer, so ``"auto"`` (default) picks ``"map"`` on CPU, ``"vmap"`` elsewhere.
    """

    max_points: int = 500
    max_events: int = 16
    max_corrector: int = 10
    n_opt: int = 4
    newton: NewtonOptions = NewtonOptions()
    batching: str = "auto"

    def __post_init__(self):
        for name in ("max_points", "max_events", "max_corrector", "n_opt"):
            v = getattr(self, name)
            if not isinstance(v, (int, np.integer)) or v < 1:
                raise ValueError(f"{name}: must be an integer >= 1, got {v!r}")
        if self.max_points < 2:
            raise ValueError(f"max_points: must be >= 2, got {self.max_points}")
        if self.batching not in ("auto", "vmap", "map"):
            raise ValueError(f"batching: must be 'auto', 'vmap' or 'map', got {self.batching!r}")

    def batch_mode(self) -> str:
        """``"vmap"`` or ``"map"``: :attr:`batching`, with ``"auto"`` resolved by ``$HBJAX_BATCHING``
        (``vmap``/``map``) if set, else for the default backend."""
        if self.batching != "auto":
            return self.batching
        env = os.environ.get("HBJAX_BATCHING", "")
        if env:
            if env not in ("vmap", "map"):
                raise ValueError(f"HBJAX_BATCHING: must be 'vmap' or 'map', got {env!r}")
            return env
        return "map" if jax.default_backend() == "cpu" else "vmap"


class StepSettings(Pytree):
    """Numeric step control (traced: changing them does not recompile)."""

    _data = ("ds", "ds_min", "ds_max", "lam_min", "lam_max", "w_x", "w_p", "max_turn")


def _check_steps(ds, ds_min, ds_max):
    for name, v in (("ds", ds), ("ds_min", ds_min), ("ds_max", ds_max)):
        _validate.positive(name, v)
    if not ds_min <= ds <= ds_max:
        raise ValueError(f"ds: need ds_min <= ds <= ds_max, got {ds_min} <= {ds} <= {ds_max}")


# loop modes: which constraint closes the corrector ``[R(y); cᵀ(y - target)] = 0`` in this iteration
_START, _STEP, _BOUND, _FOLD = 0, 1, 2, 3


class _State(Pytree):
    """The loop's small state. The (max_points, ·) buffers are carried beside it and written
    outside every lax.cond/switch (a masked write to a scratch row), so they are never copied."""

    _data = ("y", "t", "ds", "k", "attempts", "status", "mode", "stored", "det_prev",
             "ev_index", "ev_kind", "ev_y", "ev_ok", "n_events", "y0", "t0", "target",
             "fold_y", "fold_t", "fold_lo", "fold_hi", "fold_side", "fold_it", "fold_slot")


def _bordered_tangent(J, t_prev, W):
    """Unit tangent t with ``J t = 0`` and ``(W t_prev)ᵀ t > 0``, and sign det [J; tᵀ].

    sign det [J; tᵀ] = sign det [J; (W t_prev)ᵀ] because adding rows of J to the last row leaves
    the determinant unchanged, so one LU factorisation gives both.
    """
    A = jnp.vstack([J, (W * t_prev)[None]])
    lu, piv = jax.scipy.linalg.lu_factor(A)
    e = jnp.zeros(A.shape[0]).at[-1].set(1.0)
    t = jax.scipy.linalg.lu_solve((lu, piv), e)
    t = t / jnp.sqrt(jnp.sum(W * t * t))
    swaps = jnp.sum(piv != jnp.arange(piv.shape[0]))
    sign = jnp.prod(jnp.sign(jnp.diag(lu))) * (1 - 2 * (swaps % 2))
    return t, sign


def _distance_to_segment(p, a, b, W):
    d = b - a
    s = jnp.clip(jnp.sum(W * (p - a) * d) / jnp.maximum(jnp.sum(W * d * d), 1e-300), 0.0, 1.0)
    r = p - a - s * d
    return jnp.sqrt(jnp.sum(W * r * r)), jnp.sqrt(jnp.sum(W * d * d))


def trace(problem: Problem, z0, lam0, direction, steps: StepSettings, options: ContinuationOptions):
    """Compiled core: one ``while_loop`` whose every iteration is one corrector solve.

    The iteration's mode picks the constraint row: START (λ = λ0), STEP (pseudo-arclength),
    BOUND (λ = the crossed bound) or FOLD (regula falsi with the Illinois rule on the tangent's
    λ-component along the bracketing step, which locates a fold to ``|t_λ| < 1e-11``). One
    Newton instance in the loop keeps compilation short. Returns a dict of arrays.
    """
    nz = problem.n_unknowns
    P, E = options.max_points, options.max_events
    W = jnp.concatenate([jnp.full(nz, steps.w_x), jnp.array([steps.w_p])])
    e_lam = jnp.zeros(nz + 1).at[-1].set(1.0)
    # Armijo damping is nearly free here (the full step's residual is needed anyway) and rescues poor starts
    corr_opts = NewtonOptions(options.newton.xtol, options.newton.ftol, options.max_corrector, True)
    y_init = jnp.concatenate([jnp.asarray(z0, dtype=float), jnp.atleast_1d(jnp.asarray(lam0, dtype=float))])
    zero = jnp.zeros(nz + 1)

    s0 = _State(
        y=y_init, t=direction * e_lam, ds=steps.ds, k=jnp.asarray(0), attempts=jnp.asarray(0),
        status=jnp.asarray(BranchStatus.RUNNING), mode=jnp.asarray(_START), stored=jnp.asarray(False),
        det_prev=jnp.asarray(1.0),
        ev_index=jnp.zeros(E, dtype=int), ev_kind=jnp.zeros(E, dtype=int), ev_y=jnp.zeros((E, nz + 1)),
        ev_ok=jnp.zeros(E, dtype=bool), n_events=jnp.asarray(0), y0=y_init, t0=direction * e_lam, target=y_init,
        fold_y=zero, fold_t=zero, fold_lo=jnp.zeros(2), fold_hi=jnp.zeros(2), fold_side=jnp.asarray(0),
        fold_it=jnp.asarray(0), fold_slot=jnp.asarray(0),
    )

    def cast(s: _State) -> _State:
        """Give every field its initial dtype, so that lax.cond/switch branches agree."""
        return jax.tree_util.tree_map(lambda x, ref: jnp.asarray(x, dtype=ref.dtype), s, s0)

    def cond(pred, f_true, f_false, x):
        return jax.lax.cond(pred, lambda v: cast(f_true(v)), lambda v: cast(f_false(v)), x)

    def constraint(s: _State):
        """(c, target, ref, t_prev) for the current mode."""
        fold_point = s.fold_y + _falsi(s.fold_lo, s.fold_hi) * s.fold_t
        c = jnp.select([s.mode == _STEP, s.mode == _FOLD], [W * s.t, W * s.fold_t], e_lam)
        target = jnp.select([s.mode == _STEP, s.mode == _FOLD], [s.y + s.ds * s.t, fold_point], s.target)
        ref = jnp.where(s.mode == _FOLD, s.fold_y, s.y)[:-1]
        t_prev = jnp.where(s.mode == _FOLD, s.fold_t, s.t)
        return c, target, ref, t_prev

    def store(s: _State, y, t, det) -> _State:
        """Accept (y, t) as point k (the buffers are written after the mode's update, from ``stored``)."""
        return s.replace(k=s.k + 1, y=y, t=t, stored=True, det_prev=det)

    def record_event(s: _State, happened, kind, y, ok) -> _State:
        slot = jnp.minimum(s.n_events, E - 1)
        write = happened & (s.n_events < E)
        return s.replace(
            ev_index=s.ev_index.at[slot].set(jnp.where(write, s.k - 2, s.ev_index[slot])),
            ev_kind=s.ev_kind.at[slot].set(jnp.where(write, kind, s.ev_kind[slot])),
            ev_y=s.ev_y.at[slot].set(jnp.where(write, y, s.ev_y[slot])),
            ev_ok=s.ev_ok.at[slot].set(jnp.where(write, ok, s.ev_ok[slot])),
            n_events=s.n_events + happened.astype(int),
        )

    def body(carry):
        s, bufs = carry
        s = s.replace(stored=False)
        c, target, ref, t_prev = constraint(s)
        res = newton(
            lambda v: jnp.concatenate([problem.residual(v[:-1], v[-1], ref), jnp.dot(c, v - target)[None]]),
            target, corr_opts,
        )
        t_new, det = _bordered_tangent(res.jacobian[:nz], t_prev, W)
        ok = (res.status == NewtonStatus.CONVERGED) & jnp.all(jnp.isfinite(t_new))

        def after_start(s):
            s2 = store(s, res.y, t_new, det).replace(y0=res.y, t0=t_new, mode=_STEP)
            return cond(ok, lambda _: s2, lambda _: s.replace(status=BranchStatus.START_FAILED), None)

        def halve(s):
            ds = 0.5 * s.ds
            return s.replace(ds=ds, mode=_STEP, status=jnp.where(
                jnp.abs(ds) < steps.ds_min, BranchStatus.STEP_COLLAPSED, BranchStatus.RUNNING))

        def after_step(s):
            turn_ok = (jnp.sum(W * t_new * s.t) > steps.max_turn) | (jnp.abs(s.ds) <= 2 * steps.ds_min)
            lam = res.y[-1]
            over = (lam > steps.lam_max) | (lam < steps.lam_min)
            bound = jnp.where(lam > steps.lam_max, steps.lam_max, steps.lam_min)
            frac = (bound - s.y[-1]) / jnp.where(lam != s.y[-1], lam - s.y[-1], 1.0)
            to_bound = s.replace(mode=_BOUND, target=(s.y + frac * (res.y - s.y)).at[-1].set(bound))

            def accept(s):
                s2 = store(s, res.y, t_new, det)
                fold = jnp.sign(t_new[-1]) * jnp.sign(s.t[-1]) < 0
                s2 = record_event(s2, det * s.det_prev < 0, EventKind.BRANCH_POINT,
                                  0.5 * (s.y + res.y), jnp.asarray(False))
                dist, seg = _distance_to_segment(s.y0, s.y, res.y, W)
                closed = (s.k >= 4) & (dist < 0.5 * seg) & (jnp.sum(W * t_new * s.t0) > 0.5)
                factor = jnp.clip(options.n_opt / jnp.maximum(res.iterations, 1), 0.5, 2.0)
                ds = jnp.sign(s.ds) * jnp.clip(jnp.abs(s.ds) * factor, steps.ds_min, steps.ds_max)
                status = jnp.select([closed, s2.k >= P], [BranchStatus.CLOSED, BranchStatus.MAX_POINTS],
                                    BranchStatus.RUNNING)
                # a fold: bracket (s=0, t_λ(a)) .. (s=ds, t_λ(b)) along the old tangent, then locate it
                located = s2.replace(
                    mode=_FOLD, fold_y=s.y, fold_t=s.t, fold_lo=jnp.stack([0.0, s.t[-1]]),
                    fold_hi=jnp.stack([s.ds, t_new[-1]]), fold_side=0, fold_it=0,
                    fold_slot=jnp.minimum(s2.n_events, E - 1),
                )
                located = record_event(located, jnp.asarray(True), EventKind.FOLD, res.y, jnp.asarray(False))
                s3 = cond(fold & (status == BranchStatus.RUNNING), lambda _: located, lambda _: s2, None)
                return s3.replace(ds=ds, status=status)

            return cond(ok & turn_ok, lambda s: cond(over, lambda _: to_bound, accept, s), halve, s)

        def after_bound(s):
            done = store(s, res.y, t_new, det).replace(status=BranchStatus.REACHED_BOUND)
            return cond(ok, lambda _: done, halve, s)

        def after_fold(s):
            g = t_new[-1]
            x = _falsi(s.fold_lo, s.fold_hi)
            same_as_hi = jnp.sign(g) == jnp.sign(s.fold_hi[1])
            # Illinois: halve the stale end's value when the same end is kept twice
            lo = jnp.where(same_as_hi, s.fold_lo.at[1].multiply(jnp.where(s.fold_side == 1, 0.5, 1.0)),
                           jnp.stack([x, g]))
            hi = jnp.where(same_as_hi, jnp.stack([x, g]),
                           s.fold_hi.at[1].multiply(jnp.where(s.fold_side == -1, 0.5, 1.0)))
            it = s.fold_it + 1
            done = (~ok) | (jnp.abs(g) < 1e-11) | (jnp.abs(hi[0] - lo[0]) < 1e-13 * jnp.abs(s.ds)) | (it >= 40)
            slot = s.fold_slot
            finished = s.replace(mode=_STEP, ev_y=s.ev_y.at[slot].set(jnp.where(ok, res.y, s.ev_y[slot])),
                                 ev_ok=s.ev_ok.at[slot].set(ok))
            going = s.replace(fold_lo=lo, fold_hi=hi, fold_side=jnp.where(same_as_hi, 1, -1), fold_it=it)
            return cond(done, lambda _: finished, lambda _: going, None)

        k_before = s.k
        s = jax.lax.switch(s.mode, [lambda v, f=f: cast(f(v)) for f in (after_start, after_step, after_bound, after_fold)], s)
        row = jnp.where(s.stored, k_before, P)  # row P is scratch
        Y, T, iters, dets = bufs
        bufs = (Y.at[row].set(s.y), T.at[row].set(s.t), iters.at[row].set(res.iterations), dets.at[row].set(det))
        attempts = s.attempts + 1
        status = jnp.where((s.status == BranchStatus.RUNNING) & (attempts >= 10 * P), BranchStatus.STEP_COLLAPSED,
                           s.status)
        return s.replace(attempts=attempts, status=status), bufs

    bufs0 = (jnp.zeros((P + 1, nz + 1)), jnp.zeros((P + 1, nz + 1)), jnp.zeros(P + 1, dtype=int), jnp.zeros(P + 1))
    final, (Y, T, iters, dets) = jax.lax.while_loop(lambda c: c[0].status == BranchStatus.RUNNING, body, (s0, bufs0))
    return dict(
        Y=Y[:P], T=T[:P], iters=iters[:P], dets=dets[:P], n_points=final.k, status=final.status,
        ev_index=final.ev_index, ev_kind=final.ev_kind, n_events=final.n_events, ev_y=final.ev_y,
        ev_converged=final.ev_ok,
    )


def _falsi(lo, hi):
    """Regula falsi point of brackets ``lo = (s, g)``, ``hi = (s, g)`` with g of opposite signs."""
    denom = hi[1] - lo[1]
    return jnp.where(denom != 0, (lo[0] * hi[1] - hi[0] * lo[1]) / jnp.where(denom != 0, denom, 1.0),
                     0.5 * (lo[0] + hi[0]))


@partial(jax.jit, static_argnames=("options",))
def _trace_batch(problems, z0s, lam0s, directions, steps, options):
    return jax.vmap(trace, in_axes=(0, 0, 0, 0, None, None))(problems, z0s, lam0s, directions, steps, options)


@partial(jax.jit, static_argnames=("options",))
def _trace_map(problems, z0s, lam0s, directions, steps, options):
    return jax.lax.map(lambda a: trace(*a, steps, options), (problems, z0s, lam0s, directions))


# one branch alone runs unbatched: its lax.cond branches then really skip work (under vmap they become selects)
_trace_single = jax.jit(trace, static_argnames=("options",))


def stack(trees):
    """Stack pytrees with equal structure along a new leading axis (a batch of models or problems)."""
    return jax.tree_util.tree_map(lambda *xs: jnp.stack([jnp.asarray(x) for x in xs]), *trees)


def unstack(tree, n):
    return [jax.tree_util.tree_map(lambda x: x[i], tree) for i in range(n)]


def run(problems: list[Problem], z0s, lam0s, directions, steps: StepSettings, options: ContinuationOptions,
        *, warn: bool = True) -> list[Branch]:
    """Trace a batch of branches in one compiled call (vmapped or mapped, see
    :class:`ContinuationOptions`); returns one :class:`Branch` each."""
    structures = {jax.tree_util.tree_structure(p) for p in problems}
    if len(structures) != 1:
        raise ValueError("a batch must share one structure: same model constructor, harmonics and element types")
    if len(problems) == 1:
        out = _trace_single(problems[0], jnp.asarray(z0s[0]), jnp.asarray(lam0s[0], dtype=float),
                            jnp.asarray(directions[0], dtype=float), steps, options)
        out = jax.tree_util.tree_map(lambda v: np.asarray(v)[None], out)
    else:
        batched = _trace_batch if options.batch_mode() == "vmap" else _trace_map
        out = batched(stack(problems), jnp.stack(z0s), jnp.asarray(lam0s, dtype=float),
                      jnp.asarray(directions, dtype=float), steps, options)
        out = jax.tree_util.tree_map(np.asarray, out)
    branches = []
    for b, problem in enumerate(problems):
        branch = _to_branch(problem, {k: v[b] for k, v in out.items()}, options)
        if warn and not branch.ok:
            warnings.warn(f"continuation: {branch.status.message}", RuntimeWarning, stacklevel=3)
        branches.append(branch)
    return branches


def _to_branch(problem: Problem, a: dict, options: ContinuationOptions) -> Branch:
    n = int(a["n_points"])
    nc = problem.basis.n_coef
    events = []
    n_ev = int(a["n_events"])
    for j in range(min(n_ev, options.max_events)):
        kind = EventKind(int(a["ev_kind"][j]))
        i = int(a["ev_index"][j])
        # folds are located in the loop; other kinds are bracketed (midpoint) for hbjax.bifurcation to locate
        y, ok = a["ev_y"][j], bool(a["ev_converged"][j])
        omega = _omega_of(problem, y)
        events.append(Event(kind=kind.label, index=i, omega=omega, param=float(y[-1]), X=y[:nc], y=y, converged=ok))
    info = {"events_overflow": n_ev > options.max_events}
    if info["events_overflow"]:
        warnings.warn(f"continuation: more than max_events={options.max_events} events; raise max_events",
                      RuntimeWarning, stacklevel=4)
    return Branch(problem=problem, y=a["Y"][:n], tangent=a["T"][:n], iterations=a["iters"][:n],
                  det_sign=a["dets"][:n], status=BranchStatus(int(a["status"])), events=tuple(events), info=info)


def _omega_of(problem: Problem, y) -> float:
    if problem.kind == "autonomous":
        return float(y[-2])
    return float(y[-1]) if problem.param == "omega" else float(problem.omega)


def step_settings(span, bounds, *, ds=None, ds_min=None, ds_max=None, weights=(1.0, 1.0), max_turn=0.8):
    ds = span / 100 if ds is None else ds
    ds_max = span / 40 if ds_max is None else ds_max
    ds_min = 1e-7 * span if ds_min is None else ds_min
    ds_max = max(ds_max, ds)
    _check_steps(ds, ds_min, ds_max)
    w_x, w_p = weights
    _validate.positive("weights", [w_x, w_p])
    _validate.in_range("max_turn", max_turn, -1.0, 1.0, hi_open=True)
    return StepSettings(ds=jnp.asarray(ds, dtype=float), ds_min=jnp.asarray(ds_min, dtype=float),
                        ds_max=jnp.asarray(ds_max, dtype=float), lam_min=jnp.asarray(bounds[0], dtype=float),
                        lam_max=jnp.asarray(bounds[1], dtype=float), w_x=jnp.asarray(w_x, dtype=float),
                        w_p=jnp.asarray(w_p, dtype=float), max_turn=jnp.asarray(max_turn, dtype=float))


def frf(
    model: Model | list[Model],
    omega: tuple[float, float] = (0.5, 2.0),
    harmonics=5,
    *,
    n_time: int | None = None,
    start: str = "min",
    ds: float | None = None,
    ds_min: float | None = None,
    ds_max: float | None = None,
    weights=(1.0, 1.0),
    max_points: int = 500,
    max_events: int = 16,
    options: ContinuationOptions | None = None,
) -> Branch | list[Branch]:
    """Forced response curve over ``omega = (ω_min, ω_max)`` by pseudo-arclength continuation.

    Starts from the linear response at ``ω_min`` (``start="min"``) or ``ω_max`` (``"max"``) and
    follows the branch through folds to the other bound. A list of models (same constructor and
    element types, different parameter values) is traced as one vmapped batch and gives a list of
    branches. Step sizes are in the weighted arclength (defaults: ``ds = span/100``, ``ds_max =
    span/40``, ``span = ω_max − ω_min``).
    """
    a, b = _validate.interval("omega", omega)
    if a <= 0:
        raise ValueError(f"omega: frequencies must be > 0, got {omega}")
    if start not in ("min", "max"):
        raise ValueError(f"start: must be 'min' or 'max', got {start!r}")
    models = list(model) if isinstance(model, (list, tuple)) else [model]
    if not models:
        raise ValueError("model: the batch of models is empty")
    for m in models:
        if not isinstance(m, Model):
            raise ValueError(f"model: expected hb.Model, got {type(m).__name__}")
        if m.autonomous:
            raise ValueError("model: hb.frf needs a forced model; use hb.continuation for autonomous ones")
    basis = make_basis(models[0], harmonics, n_time)
    opts = options or ContinuationOptions(max_points=max_points, max_events=max_events)
    w0 = a if start == "min" else b
    problems = [Problem(m, basis, "omega", w0) for m in models]
    z0s = [linear_guess(m, basis, w0) for m in models]
    steps = step_settings(b - a, (a, b), ds=ds, ds_min=ds_min, ds_max=ds_max, weights=weights)
    branches = run(problems, z0s, [w0] * len(models), [1.0 if start == "min" else -1.0] * len(models), steps, opts)
    return branches if isinstance(model, (list, tuple)) else branches[0]


def continuation(
    model: Model,
    param: str,
    start: Solution | list[Solution],
    bounds: tuple[float, float],
    *,
    direction: float = 1.0,
    ds: float | None = None,
    ds_min: float | None = None,
    ds_max: float | None = None,
    weights=(1.0, 1.0),
    max_points: int = 500,
    max_events: int = 16,
    options: ContinuationOptions | None = None,
) -> Branch | list[Branch]:
    """Continue a solution (or a batch of them) in ``param``, a name in ``model.params``.

    ``start`` is a :class:`hbjax.Solution` (from :func:`hbjax.solve`) of ``model``; for a forced
    model the frequency stays at ``start.omega``; for an autonomous model ω is an unknown.
    ``direction`` ±1 chooses increasing or decreasing ``param`` at the start.
    """
    lo, hi = _validate.interval("bounds", bounds)
    if param not in model.params:
        raise ValueError(f"param: {param!r} is not a parameter of this model; choose one of {sorted(model.params)}")
    starts = list(start) if isinstance(start, (list, tuple)) else [start]
    if not starts:
        raise ValueError("start: the batch of start solutions is empty")
    lam0 = float(model.params[param])
    if not lo <= lam0 <= hi:
        raise ValueError(f"bounds: the start value {param} = {lam0} lies outside {bounds}")
    if direction not in (1, -1, 1.0, -1.0):
        raise ValueError(f"direction: must be +1 or -1, got {direction}")
    opts = options or ContinuationOptions(max_points=max_points, max_events=max_events)
    problems, z0s = [], []
    for s in starts:
        if not isinstance(s, Solution):
            raise ValueError(f"start: expected hb.Solution, got {type(s).__name__}")
        problems.append(Problem(s.model, s.basis, param, s.omega))
        z0 = jnp.asarray(s.X)
        if model.autonomous:
            z0 = jnp.concatenate([z0, jnp.atleast_1d(s.omega)])
        z0s.append(z0)
    steps = step_settings(hi - lo, (lo, hi), ds=ds, ds_min=ds_min, ds_max=ds_max, weights=weights)
    lam0s = [float(s.model.params[param]) for s in starts]
    branches = run(problems, z0s, lam0s, [float(direction)] * len(starts), steps, opts)
    return branches if isinstance(start, (list, tuple)) else branches[0]
