r"""Gradient-based design of FRF peaks with optax: nominal, min–max (several peaks) and robust.

``hb.studies.optimise(model, params=("beta",), omega=(a, b), harmonics=H, ...)`` minimises the tracked
FRF peak (:mod:`hbjax.studies.peak`) over named model parameters.

**Parametrisation and bounds.** Each parameter ``p`` is mapped from an unconstrained ``u``: with bounds
``(lo, hi)``, ``p = lo + (hi − lo)·σ(u)`` (σ the logistic function), in ``log p`` when the parameter is
log-parametrised (default for β, k_d/k, ζ, f: positive scale parameters); without bounds ``p = exp(u)``
(log) or ``p = u``. The optimiser never evaluates outside the bounds, also inside its line search.

**Optimiser.** ``optax.lbfgs`` with its zoom line search (strong Wolfe), one compiled step per
iteration; a Python loop in between re-seeds the peak tracking from the last converged peak (warm start)
and, if the extended-system Newton fails or the tracked point is no longer a maximum, re-seeds from a full
continuation (counted in ``frf_evaluations``). ``"adam"`` is available for comparison.

**Several peaks / worst case.** The objective is the maximum of a vector ``v(p)`` (all tracked peaks of
all scenarios), not smooth where two entries are equal — exactly where the min–max optimum usually sits
(Den Hartog's equal peaks). It is minimised first through the smooth maximum
``τ log Σ exp(v_i/τ)`` with a decreasing temperature ``τ`` (each stage warm-started), then *polished*
exactly: Newton on the KKT conditions of the epigraph problem ``min t s.t. v_i(p) ≤ t`` with the active
set from the smooth stage (``Σ λ_i ∇v_i = 0``, ``v_i = t``, ``Σ λ_i = 1``; Jacobian by central
differences of the exact IFT gradients). With one peak the polish is Newton on ``∇v = 0``.

**Robust design.** ``robust={"param": "beta", "rel": 0.2, "n": 5, "kind": "worst"|"mean"}`` evaluates the
peak at ``p·(1 + rel·ξ_j)``, ``ξ_j`` equispaced in [−1, 1] (one tracked seed per scenario, one vmapped
call), and minimises their maximum (``"worst"``, min–max as above) or mean (``"mean"``).

Evaluation counts: ``n_evaluations`` counts peak solves (Newton on the extended system from a warm
start, each ~ the cost of a few HB Newton solves), ``frf_evaluations`` the continuations (seeding).
"""

from __future__ import annotations

import time
import warnings
from dataclasses import dataclass, field
from typing import Callable, Sequence

import jax
import jax.numpy as jnp
import numpy as np
import optax

from .. import _validate
from ..model import Model
from .._newton import Newton as NewtonOptions
from .._results import RESULTS as NewtonStatus
from .peak import Peak, PeakSeed, peak, track

__all__ = ["optimise", "OptimiseResult", "smooth_max", "LOG_PARAMS"]

#: parameters log-parametrised by default (positive scales)
LOG_PARAMS = ("beta", "kd_over_k", "zeta", "f", "mu", "force", "gamma_pos")


def smooth_max(v, tau):
    """``τ log Σ exp(v_i / τ)``: ≥ max v, within τ·log(len v) of it, smooth."""
    v = jnp.asarray(v)
    return tau * jax.scipy.special.logsumexp(v / tau)


@dataclass
class OptimiseResult:
    """``params`` (dict name → value), ``x`` (array, same order as ``names``), ``value`` (objective at x:
    largest peak, or the robust aggregate), ``peaks`` (tracked peak values at x, flattened over scenarios),
    ``history`` (dict of arrays: ``iteration, value, grad_norm, n_evaluations`` and one column per
    parameter), ``n_evaluations`` (peak solves), ``frf_evaluations`` (continuations), ``converged``,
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
    def params(self) -> dict:
        return {k: float(v) for k, v in zip(self.names, self.x)}

    def summary(self) -> dict:
        return {"params": self.params, "value": float(self.value), "peaks": [float(v) for v in self.peaks],
                "n_evaluations": int(self.n_evaluations), "frf_evaluations": int(self.frf_evaluations),
                "converged": bool(self.converged), "message": self.message, "seconds": float(self.seconds),
                "check": None if self.check is None else float(self.check)}


# ---------------------------------------------------------------------------------------------
# parameter maps
# ---------------------------------------------------------------------------------------------
class _Map:
    def __init__(self, names, x0, bounds, log):
        self.names = tuple(names)
        n = len(self.names)
        self.log = np.array([bool(log[k]) for k in self.names])
        lo = np.array([bounds.get(k, (None, None))[0] if bounds.get(k) else np.nan for k in self.names], float)
        hi = np.array([bounds.get(k, (None, None))[1] if bounds.get(k) else np.nan for k in self.names], float)
        self.bounded = np.isfinite(lo) & np.isfinite(hi)
        for i, k in enumerate(self.names):
            if self.bounded[i]:
                if not lo[i] < hi[i]:
                    raise ValueError(f"bounds[{k!r}]: need lower < upper, got ({lo[i]}, {hi[i]})")
                if self.log[i] and lo[i] <= 0:
                    raise ValueError(f"bounds[{k!r}]: a log-parametrised parameter needs lower > 0, got {lo[i]}")
                if not lo[i] < x0[i] < hi[i]:
                    raise ValueError(f"x0[{k!r}] = {x0[i]} must lie strictly inside its bounds ({lo[i]}, {hi[i]})")
            elif self.log[i] and x0[i] <= 0:
                raise ValueError(f"x0[{k!r}]: a log-parametrised parameter must start > 0, got {x0[i]}")
        self.lo = np.where(self.log & self.bounded, np.log(np.where(lo > 0, lo, 1.0)), lo)
        self.hi = np.where(self.log & self.bounded, np.log(np.where(hi > 0, hi, 1.0)), hi)
        del n

    #: affine preconditioning of the optimiser's variable: s = s0 + σ u (set by ``precondition``)
    s0 = 0.0
    sigma = 1.0

    def precondition(self, s0, sigma):
        self.s0, self.sigma = jnp.asarray(s0), jnp.asarray(sigma)

    @property
    def pre(self):
        return (jnp.asarray(self.s0) + jnp.zeros(len(self.names)), jnp.asarray(self.sigma) + jnp.zeros(len(self.names)))

    def to_p(self, u, pre=None):
        s0, sigma = self.pre if pre is None else pre
        u = s0 + sigma * jnp.asarray(u)
        s = jnp.where(self.bounded, jnp.nan_to_num(self.lo) + (jnp.nan_to_num(self.hi) - jnp.nan_to_num(self.lo))
                      * jax.nn.sigmoid(u), u)
        return jnp.where(self.log, jnp.exp(s), s)

    def to_u(self, p, pre=None):
        p = np.asarray(p, dtype=float)
        s = np.where(self.log, np.log(np.abs(p) + (p == 0)), p)
        with np.errstate(divide="ignore", invalid="ignore"):
            r = (s - self.lo) / (self.hi - self.lo)
            u = np.where(self.bounded, np.log(r) - np.log1p(-r), s)
        s0, sigma = self.pre if pre is None else pre
        return (jnp.asarray(u) - s0) / sigma


# ---------------------------------------------------------------------------------------------
# the peak objective with scenarios and warm starts
# ---------------------------------------------------------------------------------------------
class PeakObjective:
    """Vector of tracked peaks over scenarios: ``values(p, seeds)`` → (m, k) amplitudes (pure JAX)."""

    def __init__(self, model: Model, names, omega, harmonics, dof, measure, scenarios, n_peaks,
                 options: NewtonOptions, frf_kwargs: dict):
        self.model, self.names, self.omega = model, tuple(names), tuple(omega)
        self.harmonics, self.dof, self.measure = harmonics, dof, measure
        self.scenarios = jnp.asarray(scenarios, dtype=float)  # (m, n) multiplicative factors
        self.n_peaks, self.options, self.frf_kwargs = n_peaks, options, frf_kwargs
        self.basis = None
        self.frf_evaluations = 0

    def model_at(self, p):
        return self.model.with_params(**{k: p[i] for i, k in enumerate(self.names)})

    def seed_all(self, p) -> PeakSeed:
        seeds = [self.seed_one(np.asarray(p) * np.asarray(s)) for s in self.scenarios]
        return jax.tree_util.tree_map(lambda *a: jnp.stack(a), *seeds)

    def seed_one(self, p) -> PeakSeed:
        pk = peak(self.model_at(jnp.asarray(p, dtype=float)), self.omega, self.harmonics, self.dof, self.measure,
                  options=self.options, **self.frf_kwargs)
        self.frf_evaluations += pk.frf_evaluations
        self.basis = pk.basis
        y, b = pk.seed.y, pk.seed.b
        k = self.n_peaks or y.shape[0]
        if y.shape[0] < k:  # pad with copies of the largest peak (duplicates do not change a max)
            y = jnp.concatenate([y, jnp.repeat(y[:1], k - y.shape[0], 0)])
            b = jnp.concatenate([b, jnp.repeat(b[:1], k - b.shape[0], 0)])
        if self.n_peaks is None:
            self.n_peaks = k
        return PeakSeed(y=y[:k], b=b[:k])

    def tracked(self, p, seeds: PeakSeed):
        def one(s, seed):
            return track(self.model_at(p * s), seed, self.basis, self.dof, self.measure, self.options,
                         locate=False)

        return jax.vmap(one)(self.scenarios, seeds)


def _aggregate(v, kind, tau):
    """v: (m, k) peaks. 'worst': smooth max over all; 'mean': mean over scenarios of smooth max over peaks."""
    if kind == "worst":
        return smooth_max(v.reshape(-1), tau) if v.size > 1 else v.reshape(())
    inner = jax.vmap(lambda r: smooth_max(r, tau))(v) if v.shape[1] > 1 else v[:, 0]
    return jnp.mean(inner)


# ---------------------------------------------------------------------------------------------
# the driver
# ---------------------------------------------------------------------------------------------
def optimise(
    objective_or_model,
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
    """Minimise an FRF peak (or a user objective) over named parameters with optax.

    - ``objective_or_model``: an :class:`hbjax.Model` built by a ``@model_constructor`` (its tracked peak of
      ``measure`` at ``dof`` over ``omega`` is minimised), or a callable ``f(p) -> scalar`` of the parameter
      array ``p`` (JAX-differentiable; then ``x0`` is required).
    - ``params``: names; ``x0``: start values (default: the model's); ``bounds``: ``{name: (lo, hi)}``;
      ``log``: ``{name: bool}`` (default True for positive scale parameters, see :data:`LOG_PARAMS`).
    - ``robust``: ``{"param", "rel", "n", "kind"}`` (see the module docstring).
    - ``temperatures``: relative smooth-max temperatures (× the start value) when the objective is a max
      over several peaks/scenarios; ``polish``: exact epigraph KKT Newton afterwards.
    - ``verify``: re-evaluate the result from fresh continuations (guards against a peak that appeared away
      from the tracked ones); stored in ``result.check``.
    """
    t_start = time.perf_counter()
    names = tuple(params)
    if not names:
        raise ValueError("params: give at least one parameter name")
    if method not in ("lbfgs", "adam"):
        raise ValueError(f"method: must be 'lbfgs' or 'adam', got {method!r}")
    if not isinstance(max_steps, (int, np.integer)) or max_steps < 1:
        raise ValueError(f"max_steps: must be an integer >= 1, got {max_steps!r}")
    _validate.positive("gtol", gtol)
    bounds = dict(bounds or {})
    for k in bounds:
        if k not in names:
            raise ValueError(f"bounds: {k!r} is not one of the optimised params {names}")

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
        x0_arr = np.array([start[k] for k in names])
    else:
        if not callable(objective_or_model):
            raise ValueError("objective_or_model: expected an hb.Model or a callable f(p) -> scalar")
        if x0 is None:
            raise ValueError("x0: a callable objective needs start values {name: value}")
        model = None
        x0_arr = np.array([float(x0[k]) for k in names])
    logs = {k: (k in LOG_PARAMS and x0_arr[i] > 0) for i, k in enumerate(names)}
    logs.update(log or {})
    pmap = _Map(names, x0_arr, bounds, logs)

    kind = "worst"
    if model is not None:
        scen = np.ones((1, len(names)))
        if robust is not None:
            rel, n_s, kind = float(robust.get("rel", 0.2)), int(robust.get("n", 5)), robust.get("kind", "worst")
            if kind not in ("worst", "mean"):
                raise ValueError(f"robust['kind']: 'worst' or 'mean', got {kind!r}")
            _validate.in_range("robust['rel']", rel, 0.0, 1.0, lo_open=True, hi_open=True)
            if n_s < 2:
                raise ValueError(f"robust['n']: need >= 2 scenarios, got {n_s}")
            # the uncertain parameter is scaled: it is either optimised or fixed in the model
            rp = robust["param"]
            if rp not in names:
                names_all = names + (rp,)
                pmap_names = names_all
                raise ValueError(f"robust['param']: {rp!r} must be one of the optimised params {names} "
                                 f"(got {pmap_names})")
            scen = np.ones((n_s, len(names)))
            scen[:, names.index(rp)] = 1.0 + rel * np.linspace(-1.0, 1.0, n_s)
        obj = PeakObjective(model, names, omega, harmonics, dof, measure, scen, n_peaks, options, frf_kwargs)
        seeds = obj.seed_all(x0_arr)
        n_vec = int(np.prod(seeds.y.shape[:2]))
    else:
        obj, seeds, n_vec = None, None, 1

    def values(u, seeds, pre):
        p = pmap.to_p(u, pre)
        if obj is None:
            return jnp.reshape(objective_or_model(p), (1, -1)), None
        tr = obj.tracked(p, seeds)
        return tr.amplitude, tr

    # ONE compiled function of the objective: all peak values v (m, k), their Jacobian dv/du (forward mode
    # through the envelope-theorem custom_jvp, n directions) and the tracked peaks. Aggregation, line search,
    # polish and verification all reuse it (compiling the element code once is what dominates run time).
    @jax.jit
    def vjac(u, seeds, pre):
        def f(w):
            v, tr = values(w, seeds, pre)
            return v, (v, tr)

        J, (v, tr) = jax.jacfwd(f, has_aux=True)(u)
        return v, J, tr

    def agg(v, J, tau):
        """Aggregate value and gradient (numpy): smooth max (worst) or mean of per-scenario smooth maxima."""
        v, J = np.asarray(v), np.asarray(J)
        n = J.shape[-1]
        if kind == "worst":
            vf, Jf = v.reshape(-1), J.reshape(-1, n)
            if vf.size == 1:
                return float(vf[0]), Jf[0]
            w = np.exp((vf - vf.max()) / tau)
            val = vf.max() + tau * np.log(w.sum())
            return float(val), (w / w.sum()) @ Jf
        vals, grads = [], []
        for j in range(v.shape[0]):
            if v.shape[1] == 1:
                vals.append(v[j, 0]); grads.append(J[j, 0])
            else:
                w = np.exp((v[j] - v[j].max()) / tau)
                vals.append(v[j].max() + tau * np.log(w.sum())); grads.append((w / w.sum()) @ J[j])
        return float(np.mean(vals)), np.mean(grads, axis=0)

    def evaluate(u, seeds, tau):
        v, J, tr = vjac(u, seeds, pmap.pre)
        val, g = agg(v, J, tau)
        return val, jnp.asarray(g), (v, tr)

    pre_id = (jnp.zeros(len(names)), jnp.ones(len(names)))
    v0 = np.asarray(vjac(pmap.to_u(x0_arr, pre_id), seeds, pre_id)[0])
    scale = float(np.max(np.abs(v0))) or 1.0
    smooth_needed = kind == "worst" and n_vec > 1
    taus = [t * scale for t in temperatures] if smooth_needed else [1.0]

    # precondition: s = s0 + σ u with σ_i = 1/sqrt|∂²F/∂s_i²| (central differences of the exact gradient at the
    # start, 2n evaluations), so that unit steps in u are Newton-sized and the first L-BFGS step is safe
    n_eval = 1
    s_start = pmap.to_u(x0_arr, pre_id)

    def grad0(w):
        v, J, _ = vjac(w, seeds, pre_id)
        return agg(v, J, taus[0])[1]

    g0 = np.asarray(grad0(s_start))
    diag = np.zeros(len(names))
    for i in range(len(names)):
        e = np.zeros(len(names))
        e[i] = 1e-4
        diag[i] = (grad0(s_start + e)[i] - grad0(s_start - e)[i]) / 2e-4
    n_eval += 1 + 2 * len(names)
    curv = np.maximum(np.abs(diag), np.abs(g0) / 0.1)  # at most a 0.1 step in s where curvature is tiny/negative
    curv = np.where(curv > 0, curv, 1.0)
    pmap.precondition(np.asarray(s_start), 1.0 / np.sqrt(curv))

    if method == "lbfgs":
        opt = optax.scale_by_lbfgs(memory_size=10)  # the L-BFGS two-loop preconditioner
    else:
        opt = optax.adam(learning_rate)

    @jax.jit
    def direction(g, state, u):
        """Search direction (cheap compiled call; the objective itself is only in ``vjac``)."""
        d, state = opt.update(g, state, u)
        return (-d if method == "lbfgs" else d), state

    hist = {"iteration": [], "value": [], "grad_norm": [], "n_evaluations": [], "tau": [], **{k: [] for k in names}}
    u = pmap.to_u(x0_arr)
    converged = False
    message = "reached max_steps"
    it = 0

    def record(u, val, g, tau):
        p = np.asarray(pmap.to_p(u))
        hist["iteration"].append(it)
        hist["value"].append(float(val))
        hist["grad_norm"].append(float(np.linalg.norm(np.asarray(g))))
        hist["n_evaluations"].append(n_eval)
        hist["tau"].append(float(tau))
        for i, k in enumerate(names):
            hist[k].append(float(p[i]))
        if progress:
            print(f"  it {it:3d}  value {float(val):.10g}  |g| {hist['grad_norm'][-1]:.3g}  p {p}")

    def reseed_if_needed(u, seeds, aux):
        """Warm start from the converged peaks; a fresh continuation where tracking failed."""
        nonlocal n_eval
        if obj is None:
            return seeds
        _, tr = aux
        status = np.asarray(tr.status)
        second = np.asarray(tr.second)
        bad = (status != NewtonStatus.CONVERGED) | ~(second < 0)
        new = PeakSeed(y=tr.y, b=tr.b)
        if np.any(bad):
            p = np.asarray(pmap.to_p(u))
            for j in np.unique(np.nonzero(bad)[0]):
                fresh = obj.seed_one(p * np.asarray(obj.scenarios[j]))
                new = PeakSeed(y=new.y.at[j].set(fresh.y), b=new.b.at[j].set(fresh.b))
        return new

    for tau in taus:
        state = opt.init(u)
        val, g, aux = evaluate(u, seeds, tau)
        n_eval += 1
        seeds = reseed_if_needed(u, seeds, aux)
        record(u, val, g, tau)
        for _ in range(max_steps):
            it += 1
            d, state_new = direction(g, state, u)
            slope = float(jnp.dot(g, d))
            if method == "lbfgs" and not slope < 0:  # not a descent direction: restart from steepest descent
                state_new = opt.init(u)
                d, state_new = direction(g, state_new, u)
                slope = float(jnp.dot(g, d))
            # backtracking (Armijo) line search, each trial one compiled evaluation; adam takes its step as is
            alpha, accepted = 1.0, False
            for _ls in range(20):
                u_new = u + alpha * d
                val_new, g_new, aux = evaluate(u_new, seeds, tau)
                n_eval += 1
                ok = np.isfinite(float(val_new)) and (
                    aux[1] is None or bool(np.all(np.asarray(aux[1].status) == NewtonStatus.CONVERGED)))
                if method != "lbfgs" or (ok and float(val_new) <= float(val) + 1e-4 * alpha * slope):
                    accepted = ok
                    break
                alpha *= 0.5
            if not accepted:
                message = "line search failed (tracked peak lost or no decrease)"
                break
            state = state_new
            seeds = reseed_if_needed(u_new, seeds, aux)
            du = float(np.max(np.abs(np.asarray(u_new - u))))
            u, val, g = u_new, val_new, g_new
            record(u, val, g, tau)
            if float(np.linalg.norm(np.asarray(g))) <= gtol * (1.0 + abs(float(val))) or du <= 1e-13:
                converged = True
                message = "gradient tolerance reached" if du > 1e-13 else "step below 1e-13"
                break

    x = np.asarray(pmap.to_p(u))
    v_final = np.asarray(vjac(u, seeds, pmap.pre)[0])
    info = {}
    if polish and obj is not None and (smooth_needed or kind == "worst"):
        def vec_jac(w):
            v, J, _ = vjac(jnp.asarray(w), seeds, pmap.pre)
            return np.asarray(v).reshape(-1), np.asarray(J).reshape(-1, len(names))

        # active set: the entries with a softmax weight above e^-4 at the last temperature
        tol = 4.0 * taus[-1] if smooth_needed else 1e-3 * scale
        u_pol, n_pol, ok, lam = _kkt_polish(vec_jac, np.asarray(u), v_final.reshape(-1), scale, tol=tol)
        n_eval += n_pol
        if ok:  # a KKT point of the wrong active set can be worse: keep the polish only if it does not lose
            v_pol = np.asarray(vjac(jnp.asarray(u_pol), seeds, pmap.pre)[0])
            ok = float(np.max(v_pol)) <= float(np.max(v_final)) * (1 + 1e-7)
        if ok:
            u = jnp.asarray(u_pol)
            x = np.asarray(pmap.to_p(u))
            v_final = np.asarray(vjac(u, seeds, pmap.pre)[0])
            converged = True
            message = "KKT polish of the epigraph problem converged"
            it += 1
            record(u, float(np.max(v_final)), np.zeros(len(names)), 0.0)
        info.update(polish_converged=ok, multipliers=lam)
    value = float(np.max(v_final)) if kind == "worst" else float(np.mean(np.max(v_final, axis=1)))
    check = None
    if verify and obj is not None:
        fresh = obj.seed_all(x)
        vf = np.asarray(vjac(u, fresh, pmap.pre)[0])
        check = float(np.max(vf)) if kind == "worst" else float(np.mean(np.max(vf, axis=1)))
    tr = vjac(u, seeds, pmap.pre)[2] if obj is not None else None
    history = {k: np.asarray(v) for k, v in hist.items()}
    res = OptimiseResult(names=names, x=x, value=value, peaks=np.asarray(v_final).reshape(-1), history=history,
                         n_evaluations=n_eval, frf_evaluations=obj.frf_evaluations if obj is not None else 0,
                         converged=converged, message=message, seconds=time.perf_counter() - t_start,
                         check=check, peak_omegas=None if tr is None else np.asarray(tr.omega).reshape(-1),
                         info=info)
    if not converged:
        warnings.warn(f"hb.studies.optimise: {message}", RuntimeWarning, stacklevel=2)
    return res


def _kkt_polish(vec, u0, v0, scale, *, tol=None, max_iter=12, h=1e-6):
    """Exact min–max: Newton on the KKT system of ``min t s.t. v_i(u) <= t`` for the active set.

    Active set: entries within ``tol`` of the max at the start (the caller passes 4τ of the last smooth stage). Unknowns ``(u, t, λ_active)``:
    ``Σ λ_i ∇v_i = 0``, ``v_i − t = 0`` (active), ``Σ λ_i − 1 = 0``. Needs as many active entries as
    ``len(u) + 1`` at most; the Jacobian uses central differences of the exact (IFT) gradients.
    Returns ``(u, n_evaluations, converged, λ)``.
    """
    n = u0.shape[0]
    v0 = np.asarray(v0)
    tol = 1e-3 * scale if tol is None else tol
    active = np.nonzero(v0 >= v0.max() - tol)[0]
    # identical entries (duplicated seeds, padded peaks) collapse to one constraint
    uniq = []
    for i in active:
        if all(abs(v0[i] - v0[j]) > 1e-12 * scale for j in uniq) or not uniq:
            uniq.append(i)
    active = np.array(uniq[: n + 1])
    m = len(active)
    def jac_v(w):
        v, J = vec(w)
        return v[active], J[active]

    def kkt(z):
        u, t, lam = z[:n], z[n], z[n + 1:]
        vals, G = jac_v(u)
        vals, G = np.asarray(vals), np.asarray(G)
        return np.concatenate([G.T @ lam, vals - t, [lam.sum() - 1.0]]), vals

    vals0, G0 = jac_v(np.asarray(u0))
    # initial multipliers: least squares on Σ λ_i ∇v_i = 0, Σ λ = 1
    A = np.vstack([G0.T, np.ones((1, m))])
    rhs = np.concatenate([np.zeros(n), [1.0]])
    lam = np.linalg.lstsq(A, rhs, rcond=None)[0]
    z = np.concatenate([np.asarray(u0), [vals0.max()], lam])
    n_eval = 1
    ok = False
    for _ in range(max_iter):
        F, _ = kkt(z)
        n_eval += 1
        if np.max(np.abs(F)) < 1e-11 * max(1.0, scale):
            ok = True
            break
        J = np.zeros((z.size, z.size))
        for j in range(z.size):
            e = np.zeros(z.size)
            e[j] = h * (1.0 + abs(z[j]))
            J[:, j] = (kkt(z + e)[0] - kkt(z - e)[0]) / (2 * e[j])
            n_eval += 2 if j < n else 0
        try:
            dz = np.linalg.lstsq(J, -F, rcond=None)[0]
        except np.linalg.LinAlgError:
            break
        z = z + dz
    if not ok:
        F, _ = kkt(z)
        ok = bool(np.max(np.abs(F)) < 1e-8 * max(1.0, scale))
    return z[:n], n_eval, ok and bool(np.all(z[n + 1:] >= -1e-12)), z[n + 1:]


# ---------------------------------------------------------------------------------------------
# the classic test problem: a tuned-mass damper on an undamped primary system
# ---------------------------------------------------------------------------------------------
from ..model import model_constructor  # noqa: E402


@model_constructor()
def tuned_mass_damper(mu=0.05, f=1.0, zeta=0.1) -> Model:
    r"""Undamped primary (m = k = 1, force cos ωt on it) with an absorber of mass μ, tuning f = ω_a/ω_p,
    damping ratio ζ = c_a/(2 m_a ω_a): ``M = diag(1, μ)``, ``k_a = μ f²``, ``c_a = 2 μ ζ f``."""
    _validate.positive("mu", mu)
    _validate.positive("f", f)
    _validate.positive("zeta", zeta, strict=False)
    ka, ca = mu * f * f, 2.0 * mu * zeta * f
    M = jnp.diag(jnp.stack([jnp.asarray(1.0), jnp.asarray(mu, dtype=float)]))
    S = jnp.array([[1.0, -1.0], [-1.0, 1.0]])
    K = jnp.array([[1.0, 0.0], [0.0, 0.0]]) + ka * S
    return Model(M, ca * S, K, force=[1.0, 0.0], autonomous=False)


def den_hartog(mu):
    """Den Hartog's fixed-point design: ``f = 1/(1 + μ)``, ``ζ = sqrt(3μ / (8 (1 + μ)³))``
    (Den Hartog, *Mechanical Vibrations*, 1956, §3.3)."""
    return 1.0 / (1.0 + mu), float(np.sqrt(3 * mu / (8 * (1 + mu) ** 3)))


def nishihara_asami(mu):
    r"""Exact H∞ (equal-peak min–max) optimum of the absorber on an undamped primary, in closed form
    (O. Nishihara & T. Asami, *Closed-form solutions to the exact optimizations of dynamic vibration
    absorbers*, J. Vib. Acoust. 124 (2002) 576–582):

    .. math:: f = \frac{2}{1+μ}\sqrt{\frac{2\,(16 + 23μ + 9μ^2 + 2(2+μ)\sqrt{4+3μ})}{3\,(64 + 80μ + 27μ^2)}},
              \qquad ζ = \frac14\sqrt{\frac{8 + 9μ - 4\sqrt{4+3μ}}{1+μ}} .

    Returns ``(f, ζ, H)`` with H the peak receptance max_ω |x_1/F| there, from the exact stationary points
    of the rational function |H_11(ω)|² (roots of a polynomial in ω²; no sampling).
    """
    s = np.sqrt(4 + 3 * mu)
    f = 2 / (1 + mu) * np.sqrt(2 * (16 + 23 * mu + 9 * mu**2 + 2 * (2 + mu) * s) / (3 * (64 + 80 * mu + 27 * mu**2)))
    z = 0.25 * np.sqrt((8 + 9 * mu - 4 * s) / (1 + mu))
    return float(f), float(z), float(max(receptance_peaks(mu, f, z)))


def receptance_peaks(mu, f, zeta):
    """Local maxima of |H_11(ω)| of :func:`tuned_mass_damper`, exactly: |H|² = N(w)/D(w) in w = ω²,
    stationary where N'D − ND' = 0 (polynomial roots)."""
    P = np.polynomial.Polynomial
    ka, ca = mu * f * f, 2 * mu * zeta * f
    # x1/F = (ka - μ ω² + i ω ca) / det,  det = (1 + ka - ω²)(ka - μω²) - ka² + i ω ca (1 + ka - ω² - μ ω² + ka) ... in w
    w = P([0, 1])
    re_num, im_num2 = ka - mu * w, ca * ca * w  # |num|² = re² + ω² ca²
    N = re_num**2 + im_num2
    re_det = (1 + ka - w) * (ka - mu * w) - ka * ka
    im_det_over_omega = ca * (1 - w - mu * w)  # Im det = ω ca (1 - ω² - μ ω²)
    D = re_det**2 + w * im_det_over_omega**2
    G = N.deriv() * D - N * D.deriv()
    roots = G.roots()
    roots = np.real(roots[(np.abs(roots.imag) < 1e-9) & (roots.real > 0)])
    vals = np.sqrt(N(roots) / D(roots))
    # keep maxima: second-order check by neighbouring values
    keep = [v for r, v in zip(roots, vals)
            if np.sqrt(N(r * (1 + 1e-6)) / D(r * (1 + 1e-6))) < v and np.sqrt(N(r * (1 - 1e-6)) / D(r * (1 - 1e-6))) < v]
    return sorted(keep, reverse=True)
