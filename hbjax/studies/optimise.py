r"""Gradient-based design of FRF peaks and of nonlinear modes: nominal, min–max (several peaks) and robust.

``hb.studies.optimise(model, params=("beta",), omega=(a, b), harmonics=H, ...)`` minimises the tracked
FRF peak (:mod:`hbjax.studies.peak`) over named model parameters.

**Objectives** (``objective=``, :mod:`hbjax.studies.modal_design` for the modal ones):

- ``"peak"`` (default): the largest tracked FRF peak :math:`\max_k A_k(p)` of ``measure`` at ``dof`` over
  ``omega``, minimised;
- ``"modal_damping"`` with ``amplitude=[a_1, ...]``: the smallest modal damping ratio of the nonlinear mode
  (:func:`hbjax.nonlinear_mode`) over the levels, :math:`\min_i D(a_i; p)`, :math:`D = ξ/(2ω)`,
  *maximised* (the entries minimised are :math:`-D(a_i)`; ``result.value`` is min D);
- ``"synthesised_peak"`` with ``amplitude=(a_min, a_max)``: the peak modal amplitude of the forced response
  synthesised from the mode (:func:`hbjax.synthesised_peak`), minimised;
- a :class:`~hbjax.studies.modal_design.ModalDamping` or
  :class:`~hbjax.studies.modal_design.SynthesisedPeakLoss` object (measure ``"dissipation"`` = Dω², another
  mode, the seeding range).

All share the machinery below (smooth max, L-BFGS, KKT polish, robust scenarios, exact Hessians).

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
``∇v = −λᵀ ∂R/∂p`` with ``[J; bᵀ]ᵀ [λ; μ] = [∇A; 0]`` at the peak ``y* = (X*, ω*)``; its Hessian is the
second-order sensitivity of the peak as a parametric optimum (:func:`hbjax.studies.design.peak_derivatives`),
from first and second derivatives of the residual by autodiff. It gives the Newton matrix of the polish and
the preconditioning; no finite differences. The modal objectives' entries are values at roots of square systems:
gradient by the adjoint, Hessian by the second-order adjoint (:func:`hbjax.studies.design.root_derivatives`;
the exact Jenkins element's second derivatives include the motion of its transition angles).

**Compiled programs.** The L-BFGS step and the KKT Newton step are each one compiled program (the
optimistix solvers driven step by step, their structures passed in so nothing is traced twice); plain
evaluations go through the Newton step with every entry inactive. Both are cached across calls: another
design of the same model structure does not compile again.

**Robust design.** ``robust={"param": "beta", "rel": 0.2, "n": 5, "kind": "worst"|"mean"}`` evaluates the
peak at ``p·(1 + rel·ξ_j)``, ``ξ_j`` equispaced in [−1, 1] (one tracked seed per scenario, one vmapped
call), and minimises their maximum (``"worst"``, min–max as above) or mean (``"mean"``).
``robust={"samples": {name: values (m, ...)}, "kind": ...}`` instead takes m scenarios that set other (not
optimised) parameters of the same model, scalars or arrays: a fixed sample of uncertain parameters, e.g. the
per-blade stiffness deviations of a mistuned disk (``model.params["mistuning_stiffness"]``,
:func:`hbjax.studies.mistuned_design`); the scenario models share one structure, so they are stacked and vmapped.

Evaluation counts: ``n_evaluations`` counts compiled evaluations of all tracked peaks (Newton on the
extended system from a warm start, with first or second derivatives), ``frf_evaluations`` the
continuations (seeding and the final check).
"""

from __future__ import annotations

import time
import warnings
from dataclasses import dataclass, field
from typing import Callable, Sequence

import jax
import jax.numpy as jnp
import numpy as np

from .. import _validate
from .._newton import Newton
from .._residual import make_basis
from .._results import RESULTS
from ..fourier import HarmonicBasis
from ..model import Model

# closed-form references of the classic test problem, kept importable here for the damper notebook
from ..models.tmd import den_hartog, nishihara_asami, receptance_peaks, tuned_mass_damper  # noqa: F401
from .design import Design, Evaluation, param_map, smooth_max
from .modal_design import MODAL_OBJECTIVES, ModalDamping, SynthesisedPeakLoss
from .peak import PeakSeed, peak

__all__ = ["optimise", "OptimiseResult", "smooth_max", "LOG_PARAMS", "OBJECTIVES"]

#: parameters log-parametrised by default (positive scales)
LOG_PARAMS = ("beta", "kd_over_k", "zeta", "f", "mu", "force", "gamma_pos")

#: admissible ``objective`` names
OBJECTIVES = ("peak", *MODAL_OBJECTIVES)


@dataclass
class OptimiseResult:
    """``params`` (dict name → value), ``x`` (array, same order as ``names``), ``value`` (objective at x:
    largest peak, or the robust aggregate; for ``objective="modal_damping"`` the smallest damping ratio),
    ``peaks`` (the entries at x, flattened over scenarios: tracked peak values, or D(a_i), or the synthesised
    peak), ``objective`` (its name),
    ``history`` (dict of arrays: ``iteration, value, grad_norm, n_evaluations, tau`` and one column per
    parameter; ``grad_norm`` in the scaled variables, 0 after the KKT polish),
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
    objective: str = "peak"

    @property
    def params(self) -> dict[str, float]:
        return {k: float(v) for k, v in zip(self.names, self.x)}

    def summary(self) -> dict:
        return {"objective": self.objective, "params": self.params, "value": float(self.value),
                "peaks": [float(v) for v in self.peaks],
                "n_evaluations": int(self.n_evaluations), "frf_evaluations": int(self.frf_evaluations),
                "converged": bool(self.converged), "message": self.message, "seconds": float(self.seconds),
                "check": None if self.check is None else float(self.check)}


# ---------------------------------------------------------------------------------------------
# seeding from continuations (Python: between compiled calls)
# ---------------------------------------------------------------------------------------------
@dataclass
class _Seeder:
    """Seeds of the tracked peaks from full continuations (:func:`hbjax.studies.peak`), or of a modal
    target's entries from a continuation of the mode; counted in ``frf_evaluations``."""

    design: Design
    omega: tuple[float, float]
    n_peaks: int | None
    frf_kwargs: dict
    frf_evaluations: int = 0

    def one(self, p, j: int = 0) -> PeakSeed:
        """The seeds of scenario j at the parameter values p (already scaled by the scenario's factors)."""
        d = self.design
        sample = {} if d.samples is None else {k: v[j] for k, v in d.samples.items()}
        model = d.model.with_params(**{k: float(p[i]) for i, k in enumerate(d.names)}, **sample)
        if d.target is not None:
            self.frf_evaluations += 1
            return d.target.seed(model, d.basis, self.frf_kwargs)
        pk = peak(model, self.omega,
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
        seeds = [self.one(np.asarray(p) * np.asarray(s), j) for j, s in enumerate(self.design.scenarios)]
        return jax.tree_util.tree_map(lambda *a: jnp.stack(a), *seeds)

    def refresh(self, p, seeds: PeakSeed, aux) -> PeakSeed:
        """Warm start from the converged entries in the objective's ``aux = (v, ∇F, seeds, status, valid)``;
        a fresh continuation where tracking failed or the tracked point is no longer valid (a peak: a maximum)."""
        _, _, new, status, valid = aux
        if new is None:  # a user function: nothing to seed
            return seeds
        bad = (np.asarray(status) != RESULTS.CONVERGED) | ~np.asarray(valid)
        for j in np.unique(np.nonzero(bad)[0]):
            fresh = self.one(np.asarray(p) * np.asarray(self.design.scenarios[j]), int(j))
            new = jax.tree_util.tree_map(lambda a, f: a.at[j].set(f), new, fresh)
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


class _History:
    def __init__(self, names, sign: float = 1.0):
        self.names, self.sign = names, sign
        self.cols = {"iteration": [], "value": [], "grad_norm": [], "n_evaluations": [], "tau": [],
                     **{k: [] for k in names}}

    def record(self, it, p, val, grad, n_eval, tau, progress):
        """One row; ``grad``: ∇F in the optimiser's (scaled) variables."""
        row = (("iteration", it), ("value", self.sign * float(val)), ("grad_norm", float(np.linalg.norm(np.asarray(grad)))),
               ("n_evaluations", n_eval), ("tau", float(tau)))
        for key, x in row:
            self.cols[key].append(x)
        for i, k in enumerate(self.names):
            self.cols[k].append(float(p[i]))
        if progress:
            print(f"  it {it:3d}  value {self.sign * float(val):.10g}  evaluations {n_eval}  p {np.asarray(p)}")

    def arrays(self) -> dict:
        return {k: np.asarray(v) for k, v in self.cols.items()}


def _final_value(v, kind: str) -> float:
    v = np.asarray(v)
    return float(np.max(v)) if kind == "worst" else float(np.mean(np.max(v, axis=1)))


# ---------------------------------------------------------------------------------------------
# the driver
# ---------------------------------------------------------------------------------------------
def _target(objective, amplitude, model):
    """The modal target of ``objective`` (None for FRF peaks), validated."""
    if isinstance(objective, (ModalDamping, SynthesisedPeakLoss)):
        if amplitude is not None:
            raise ValueError("amplitude: give the levels in the objective object, not both")
        target = objective
    elif isinstance(objective, str) and objective in OBJECTIVES:
        if objective == "peak":
            if amplitude is not None:
                raise ValueError("amplitude: only with objective='modal_damping' or 'synthesised_peak'")
            return None
        if objective == "modal_damping" and amplitude is None:
            raise ValueError("amplitude: objective='modal_damping' needs the design levels (modal amplitudes > 0)")
        target = MODAL_OBJECTIVES[objective](*(() if amplitude is None else (amplitude,)))
    else:
        raise ValueError(f"objective: expected one of {OBJECTIVES} or a ModalDamping/SynthesisedPeakLoss object, "
                         f"got {objective!r}")
    if model is None:
        raise ValueError("objective: a modal objective needs an hb.Model, not a callable")
    return target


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
        if robust is not None and "samples" not in robust and robust.get("param") not in model.params:
            raise ValueError(f"robust['param']: must be a model parameter, got {robust.get('param')!r}")
        start = {k: float(model.params[k]) for k in names}
        start.update({k: float(v) for k, v in (x0 or {}).items()})
        return model, np.array([start[k] for k in names])
    if not callable(objective_or_model):
        raise ValueError("objective_or_model: expected an hb.Model or a callable f(p) -> scalar")
    if x0 is None:
        raise ValueError("x0: a callable objective needs start values {name: value}")
    return None, np.array([float(x0[k]) for k in names])


def _samples(robust, names, model) -> dict:
    """``robust["samples"]`` validated: {name: (m, *shape)} of model parameters that are not optimised, all with the
    same number m ≥ 1 of rows, each row shaped like the model's value."""
    samples = robust["samples"]
    extra = set(robust) - {"samples", "kind"}
    if extra:
        raise ValueError(f"robust: with 'samples' only 'kind' may be given too, got {sorted(extra)}")
    if not isinstance(samples, dict) or not samples:
        raise ValueError("robust['samples']: a non-empty dict {parameter name: values (m, ...)}")
    out, m = {}, None
    for k, v in samples.items():
        if k not in model.params:
            raise ValueError(f"robust['samples']: {k!r} is not a parameter of the model ({sorted(model.params)})")
        if k in names:
            raise ValueError(f"robust['samples']: {k!r} is optimised; the samples set the other parameters")
        arr = np.asarray(v, dtype=float)
        shape = np.shape(model.params[k])
        if arr.ndim != len(shape) + 1 or arr.shape[1:] != shape or arr.shape[0] < 1:
            raise ValueError(f"robust['samples'][{k!r}]: one value of shape {shape} per scenario, i.e. (m,) + "
                             f"{shape} with m >= 1, got {arr.shape}")
        if not np.all(np.isfinite(arr)):
            raise ValueError(f"robust['samples'][{k!r}]: values must be finite")
        if m is not None and arr.shape[0] != m:
            raise ValueError(f"robust['samples']: every parameter needs the same number of scenarios, got "
                             f"{arr.shape[0]} for {k!r} and {m} before")
        m, out[k] = arr.shape[0], jnp.asarray(arr)
    return out


def _scenarios(robust, names, model=None) -> tuple[np.ndarray, str, dict | None]:
    """Multiplicative factors (m, n) of the parameters, the aggregation kind, and the sampled parameter values
    (``robust["samples"]``, or None)."""
    if robust is None:
        return np.ones((1, len(names))), "worst", None
    kind = robust.get("kind", "worst")
    if kind not in ("worst", "mean"):
        raise ValueError(f"robust['kind']: 'worst' or 'mean', got {kind!r}")
    if "samples" in robust:
        samples = _samples(robust, names, model)
        return np.ones((next(iter(samples.values())).shape[0], len(names))), kind, samples
    rel, n_s = float(robust.get("rel", 0.2)), int(robust.get("n", 5))
    _validate.in_range("robust['rel']", rel, 0.0, 1.0, lo_open=True, hi_open=True)
    if n_s < 2:
        raise ValueError(f"robust['n']: need >= 2 scenarios, got {n_s}")
    rp = robust["param"]
    if rp not in names:  # the uncertain parameter is scaled, so it must be one of the optimised ones
        raise ValueError(f"robust['param']: {rp!r} must be one of the optimised params {names}")
    scen = np.ones((n_s, len(names)))
    scen[:, names.index(rp)] = 1.0 + rel * np.linspace(-1.0, 1.0, n_s)
    return scen, kind, None


def optimise(
    objective_or_model: Model | Callable,
    params: Sequence[str] = ("beta",),
    *,
    objective: str | ModalDamping | SynthesisedPeakLoss = "peak",
    amplitude=None,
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
    options: Newton = Newton(),
    progress: bool = False,
    **frf_kwargs,
) -> OptimiseResult:
    """Minimise an FRF peak, maximise a modal damping, minimise a synthesised peak (or a user objective)
    over named parameters.

    - ``objective_or_model``: an :class:`hbjax.Model` built by a ``@model_constructor``, or a callable
      ``f(p) -> scalar`` of the parameter array ``p`` (JAX-differentiable twice; then ``x0`` is required).
    - ``objective`` (with a model; module notes): ``"peak"`` (default: its tracked peak of ``measure`` at
      ``dof`` over ``omega`` is minimised), ``"modal_damping"`` (``amplitude``: the design level(s) a_i; maximise
      ``min_i D(a_i)``, D = ξ/(2ω) of mode 1 at ``harmonics``), ``"synthesised_peak"`` (``amplitude``: the mode's
      range (a_min, a_max), default (1e-2, 1e2); minimise the peak modal amplitude of the synthesised forced
      response), or a :class:`~hbjax.studies.modal_design.ModalDamping` /
      :class:`~hbjax.studies.modal_design.SynthesisedPeakLoss` object. For the modal objectives ``omega``,
      ``dof`` and ``measure`` are unused and extra keywords go to :func:`hbjax.nonlinear_mode` (seeding).
    - ``params``: names; ``x0``: start values (default: the model's); ``bounds``: ``{name: (lo, hi)}``;
      ``log``: ``{name: bool}`` (default True for positive scale parameters, see :data:`LOG_PARAMS`).
    - ``robust``: ``{"param", "rel", "n", "kind"}`` (scaled copies of one optimised parameter) or
      ``{"samples": {name: (m, ...)}, "kind"}`` (m scenarios setting other parameters); see the module docstring.
    - ``method``: ``"lbfgs"`` (:class:`optimistix.LBFGS`) or ``"adam"``; ``max_steps`` per stage;
      ``gtol``: a stage ends when ``‖∇F‖ ≤ gtol·(1 + |F|)`` in the preconditioned variables (or by
      optimistix's own test, ``rtol = atol = gtol`` on steps and values).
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
    target = _target(objective, amplitude, model)
    sign = 1.0 if target is None else target.sign
    logs = {k: (k in LOG_PARAMS and x0_arr[i] > 0) for i, k in enumerate(names)}
    logs.update(log or {})
    pmap = param_map(names, x0_arr, bounds, logs)
    pmap = pmap.replace(s0=pmap.to_u(x0_arr))  # u = 0 at the start
    scen, kind, samples = (_scenarios(robust, names, model) if model is not None
                           else (np.ones((1, len(names))), "worst", None))
    basis: HarmonicBasis | None = make_basis(model, harmonics, frf_kwargs.pop("n_time", None)) if model else None
    design = Design(model=model, scenarios=jnp.asarray(scen), samples=samples, pmap=pmap, names=names, basis=basis, dof=dof,
                    measure=measure, options=options, kind=kind,
                    fn=None if model is not None else objective_or_model, target=target)
    seeder = _Seeder(design, tuple(omega), n_peaks, frf_kwargs)
    seeds = seeder.all(x0_arr) if model is not None else None

    from ._optimise_stages import descend, evaluate, kkt_polish  # equinox, optax, optimistix: on first use

    u = jnp.zeros(len(names))
    ev = evaluate(u, design, seeds, 1.0)
    scale = float(np.max(np.abs(np.asarray(ev.v)))) or 1.0
    smooth_needed = kind == "worst" and ev.v.size > 1
    taus = [t * scale for t in temperatures] if smooth_needed else [1.0]
    ev = evaluate(u, design, seeds, taus[0]) if smooth_needed else ev
    design = _precondition(design, ev)
    counters = {"it": 0, "n_eval": 1}  # the start value with its exact Hessian
    hist = _History(names, sign)
    hist.record(0, x0_arr, ev.F, design.pmap.sigma * ev.g, counters["n_eval"], taus[0], progress)
    converged, message = False, "reached max_steps"
    for tau in taus:
        u, seeds, converged, message = descend(design, seeds, seeder, u, tau, method=method, max_steps=max_steps,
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
        ok = ok and float(np.max(ev_pol.v)) <= float(np.max(ev.v)) + 1e-7 * abs(float(np.max(ev.v)))
        if ok:
            u, ev, converged = u_pol, ev_pol, True
            message = "KKT polish of the epigraph problem converged"
            counters["it"] += 1
            hist.record(counters["it"], design.pmap.to_p(u), float(np.max(ev.v)), np.zeros(len(names)), counters["n_eval"],
                        0.0, progress)
        info.update(polish_converged=ok, multipliers=lam)
    x = np.asarray(design.pmap.to_p(u))
    check = None
    if verify and model is not None:
        check = sign * _final_value(evaluate(u, design, seeder.all(x), 1.0).v, kind)
    if not converged:
        warnings.warn(f"hb.studies.optimise: {message}", RuntimeWarning, stacklevel=2)
    return OptimiseResult(names=names, x=x, value=sign * _final_value(ev.v, kind),
                          peaks=sign * np.asarray(ev.v).reshape(-1),
                          history=hist.arrays(), n_evaluations=counters["n_eval"],
                          frf_evaluations=seeder.frf_evaluations, converged=converged, message=message,
                          seconds=time.perf_counter() - t_start, check=check,
                          peak_omegas=None if ev.omega is None else np.asarray(ev.omega).reshape(-1), info=info,
                          objective="peak" if target is None else target.name)
