r"""FRF peak tracking: the largest value of an amplitude measure over a forced response, located exactly.

**Measures** ``A(X)`` of DOF ``dof`` (units of the model's displacement, Q1/k for the Griffin damper):

- ``"max"``: :math:`\max_\theta |x_{dof}(\theta)|` (exact maximum of the trig polynomial, :func:`hbjax.fourier.max_abs`);
- ``"h1"``: first-harmonic amplitude :math:`\sqrt{c_1^2 + s_1^2}` (the thesis' :math:`|v_1^*|`, Fig 8.7);
- ``"rms"``: :math:`\sqrt{c_0^2 + \tfrac12\sum_h (c_h^2 + s_h^2)}`.

**Extended system.** A peak is a point of the branch ``R(X, ω) = 0`` where the measure is stationary
*along the branch*. With ``y = (X, ω)``, ``J = [R_X, R_ω]`` (n × (n+1)) and a fixed bordering vector
``b`` (the branch tangent at the seed), the tangent ``t(y)`` solves

.. math::  \begin{bmatrix} J(y) \\ b^T \end{bmatrix} t = e_{n+1}, \qquad
           F(y) = \begin{bmatrix} R(X, ω) \\ \nabla_X A(X)\cdot t_X(y) \end{bmatrix} = 0 .

``∇A·t_X`` is ``dA/ds`` along the branch up to a positive factor, so the system needs no
parametrisation by ω: it stays regular next to a fold (where ``t_ω = 0``), as on a hardening
Duffing branch whose peak lies just before its fold (cf. the minimally augmented fold system of
:mod:`hbjax._continuation._codim2`; Govaerts 2000, §4; Krack & Gross 2019, §4.5 on peak tracking / "extremum
continuation"). Newton on ``F`` converges quadratically from a seed on the continued branch.

**Derivatives.** The peak value ``P(p) = A(X*(p))`` has, by the implicit function theorem applied to
``F``, the derivative ``δP = ∇A·δX`` where ``[J; bᵀ] δy = [-R_p δp; 0]``; because ``∇A·t_X = 0`` at the
peak, the tangent component of δy drops out (envelope theorem), so only *first* derivatives of ``R``
enter: ``dP/dp = -λᵀ R_p`` with ``[J; bᵀ]ᵀ [λ; ·] = [∇A; 0]``. This is the ``custom_jvp`` of
:func:`peak_value` (reverse mode by transposition). The peak's location ``(X*, ω*)`` is differentiated
by the full IFT on ``F`` (second derivatives of ``R`` by autodiff) through
:func:`hbjax._newton.implicit_root`. Neither the continuation nor Newton's iterations are differentiated.

Usage::

    pk = hb.studies.peak(model, omega=(0.5, 2.0), harmonics=5, dof=0, measure="h1")
    pk.amplitude, pk.omega, pk.X, pk.peaks          # the largest peak, and all local peaks found
    jax.grad(lambda b: hb.studies.peak(model.with_params(beta=b), omega=(0.5, 2.0), seed=pk).amplitude)(1.1)
    f = hb.studies.peak_function(pk, params=("beta",))   # jit/grad/vmap-able: f(jnp.array([beta])) -> value
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from functools import partial
from typing import Callable, Sequence

import jax
import jax.numpy as jnp
import numpy as np

from .. import _validate
from .._jit import jit
from .._newton import Newton, implicit_root, newton
from .._problem import ForcedFRF
from .._pytree import Pytree, is_concrete
from .._residual import hb_residual, make_basis
from .._results import RESULTS, HBError
from .._solve import solve
from ..fourier import HarmonicBasis, max_abs
from ..model import Model

__all__ = ["MEASURES", "measure_function", "branch_measure", "peak", "peak_value", "track", "Peak", "PeakSeed", "peak_function"]

MEASURES = ("max", "h1", "rms")


# ---------------------------------------------------------------------------------------------
# measures
# ---------------------------------------------------------------------------------------------
def measure_function(basis: HarmonicBasis, dof: int, measure: str) -> Callable:
    """``A(X)`` for a coefficient vector X (n_coef,) (see the module docstring for the definitions)."""
    if measure == "max":
        return lambda X: max_abs(basis, basis.as_matrix(X)[:, dof])
    if measure == "h1":
        return lambda X: basis.harmonic_amplitude(X, dof, 1)
    if measure == "rms":
        w = jnp.asarray(np.where(basis.row_harmonic == 0, 1.0, 0.5))
        return lambda X: jnp.sqrt(jnp.sum(w * basis.as_matrix(X)[:, dof] ** 2))
    raise ValueError(f"measure: must be one of {MEASURES}, got {measure!r}")


def _check(model: Model, basis: HarmonicBasis, dof, measure):
    if measure not in MEASURES:
        raise ValueError(f"measure: must be one of {MEASURES}, got {measure!r}")
    if not isinstance(dof, (int, np.integer)) or not 0 <= dof < model.n_dof:
        raise ValueError(f"dof: must be an integer in [0, {model.n_dof - 1}], got {dof!r}")
    if measure == "h1" and 1 not in basis.harmonics:
        raise ValueError(f"measure: 'h1' needs harmonic 1 in the harmonic set, got {basis.harmonics}")
    if model.autonomous:
        raise ValueError("model: peak tracking needs a forced model (an FRF); this one is autonomous")


# ---------------------------------------------------------------------------------------------
# the extended system and its solution (pure JAX: jit / vmap / grad)
# ---------------------------------------------------------------------------------------------
def _R(model: Model, basis: HarmonicBasis, y):
    return hb_residual(model, basis, y[:-1], y[-1])


def _bordered(model, basis, y, b):
    """The bordered Jacobian ``[J; bᵀ]`` ((n+1) × (n+1)) at y."""
    J = jax.jacfwd(lambda v: _R(model, basis, v))(y)
    return jnp.vstack([J, b[None]])


def _tangent(model, basis, y, b):
    e = jnp.zeros(y.shape[0]).at[-1].set(1.0)
    return jnp.linalg.solve(_bordered(model, basis, y, b), e)


def extended_residual(y, args):
    r"""``F(y) = [R(X, ω); ∇A(X)·t_X(y)]`` (n_coef + 1); ``args = (model, b, basis, dof, measure)``."""
    model, b, (basis, dof, measure) = args[0], args[1], args[2]
    A = measure_function(basis, dof, measure)
    t = _tangent(model, basis, y, b)
    g = jnp.dot(jax.grad(A)(y[:-1]), t[:-1])
    return jnp.concatenate([_R(model, basis, y), g[None]])


class _Static:
    """Hashable (basis, dof, measure) triple carried as a non-differentiable, static argument."""

    def __init__(self, basis, dof, measure):
        self.key = (basis, int(dof), str(measure))

    def __hash__(self):
        return hash(self.key)

    def __eq__(self, other):
        return isinstance(other, _Static) and self.key == other.key

    def __iter__(self):
        return iter(self.key)


jax.tree_util.register_static(_Static)


@partial(jax.custom_jvp, nondiff_argnums=(0,))
def _value(static: _Static, model: Model, y, b):
    basis, dof, measure = static
    return measure_function(basis, dof, measure)(y[:-1])


@_value.defjvp
def _value_jvp(static, primals, tangents):
    """Envelope-theorem derivative: δP = -λᵀ R_p δp, λ from the transposed bordered system."""
    basis, dof, measure = static
    model, y, b = primals
    model_dot, y_dot, _ = tangents
    y = jax.lax.stop_gradient(y)
    A = measure_function(basis, dof, measure)
    P, gA = jax.value_and_grad(A)(y[:-1])
    Jb = _bordered(model, basis, y, b)
    lam = jnp.linalg.solve(Jb.T, jnp.concatenate([gA, jnp.zeros(1)]))[:-1]
    _, r_dot = jax.jvp(lambda m: _R(m, basis, y), (model,), (model_dot,))
    del y_dot  # y is the converged peak of `model` (passed stopped); its own tangent carries no information
    return P, -jnp.dot(lam, r_dot)


class PeakSeed(Pytree):
    """A warm start for the extended system: ``y = (X, ω)`` (n_coef + 1,) and the bordering vector ``b``."""

    _data = ("y", "b")


class Tracked(Pytree):
    """Output of :func:`track` (arrays with a leading peak axis ``k``).

    ``amplitude`` (k,) peak values (differentiable, envelope theorem); ``omega`` (k,) and ``X`` (k, n_coef)
    peak locations (differentiable, full IFT); ``y`` (k, n_coef+1) the converged points and ``b`` (k, n+1)
    the unit tangents there (to re-seed the next call); ``status`` (k,) :class:`hbjax.RESULTS`;
    ``curvature`` (k,) ``d²A/ds²`` sign check (negative at a maximum); ``iterations`` (k,).
    """

    _data = ("amplitude", "omega", "X", "y", "b", "status", "iterations", "second")


def _newton_extended(model, basis, static, y0, b, options: Newton):
    r"""Newton (:func:`hbjax._newton.newton`) on F(y) = [R; g], g = ∇A·t_X, t the tangent ([J; bᵀ] t = e).

    The rows of R use the exact Jacobian (forward mode). The last row, :math:`\nabla g = H_A t_X -
    \lambda^{\mathsf T}\,\partial(Jt)/\partial y` with :math:`[J; b^{\mathsf T}]^{\mathsf T}\lambda = (\nabla A, 0)`,
    needs the derivative of J along t only (the second derivative of R is symmetric): one central difference of
    the Jacobian along t (step 1e-6·(1+‖y‖∞)), and one of ∇A. Three Jacobian evaluations per iteration instead
    of the 2(n+1) + 1 of a difference per coordinate (issue 30: NLvib 07's four peaks, n = 46, took 116 s warm),
    and no forward mode nested through the elements (compile time). The root is exact (F is); the last row's
    ~1e-10 relative error only bounds the quadratic convergence.
    """
    _, dof, measure = static
    A = measure_function(basis, dof, measure)
    grad_A = jax.grad(A)
    e_last = jnp.zeros(y0.shape[0]).at[-1].set(1.0)
    jac = jax.jacfwd(lambda v: _R(model, basis, v))

    def value_and_jac(y):
        h = 1e-6 * (1.0 + jnp.max(jnp.abs(y)))
        J = jac(y)
        Jb = jnp.vstack([J, b[None]])
        t = jnp.linalg.solve(Jb, e_last)
        tn = jnp.linalg.norm(t)
        u = t / tn
        gA = grad_A(y[:-1])
        # one vmapped evaluation (a single copy of the element's Jacobian code) at y ± h u
        Jpm = jax.vmap(jac)(jnp.stack([y + h * u, y - h * u]))
        dJt = tn * (Jpm[0] - Jpm[1]) / (2.0 * h)                         # ∂(J t)/∂y, (n, n+1)
        HAt = tn * (grad_A(y[:-1] + h * u[:-1]) - grad_A(y[:-1] - h * u[:-1])) / (2.0 * h)
        lam = jnp.linalg.solve(Jb.T, jnp.concatenate([gA, jnp.zeros(1)]))
        dg = jnp.concatenate([HAt, jnp.zeros(1)]) - lam[:-1] @ dJt
        return jnp.concatenate([_R(model, basis, y), jnp.dot(gA, t[:-1])[None]]), jnp.vstack([J, dg[None]])

    return newton(None, y0, options, value_and_jac=value_and_jac)


def _track_one(model: Model, y0, b0, static: _Static, options: Newton, locate: bool = True):
    basis, dof, measure = static
    y0 = jax.lax.stop_gradient(y0)
    b0 = jax.lax.stop_gradient(b0)
    b0 = b0 / jnp.linalg.norm(b0)
    m0 = jax.lax.stop_gradient(model)
    res = _newton_extended(m0, basis, static, y0, b0, options)
    y_star = jax.lax.stop_gradient(res.y)
    # the location (X*, ω*) is differentiated by the full IFT on F (nested forward mode), only when asked for
    y_diff = implicit_root(extended_residual, y_star, (model, b0, static)) if locate else y_star
    P = _value(static, model, y_star, b0)
    # tangent at the peak, and d(dA/ds)/ds along b (central difference): < 0 at a maximum; one vmapped call
    h = 1e-4 * (1.0 + jnp.max(jnp.abs(y_star)))
    A = measure_function(basis, dof, measure)
    e_last = jnp.zeros(y_star.shape[0]).at[-1].set(1.0)

    def tg(y):
        t = jnp.linalg.solve(_bordered(m0, basis, y, b0), e_last)
        return t, jnp.dot(jax.grad(A)(y[:-1]), t[:-1])

    ts, gs = jax.vmap(tg)(jnp.stack([y_star, y_star + h * b0, y_star - h * b0]))
    t = ts[0] / jnp.linalg.norm(ts[0])
    second = (gs[1] - gs[2]) / (2 * h)
    status = jnp.where(jnp.isfinite(P), res.status, RESULTS.NON_FINITE)
    return Tracked(amplitude=P, omega=y_diff[-1], X=y_diff[:-1], y=y_star, b=t, status=status,
                   iterations=res.iterations, second=second)


def track(model: Model, seed: PeakSeed, basis: HarmonicBasis, dof: int = 0, measure: str = "max",
          options: Newton = Newton(), locate: bool = True) -> Tracked:
    """Compiled core: Newton on the extended system from each seed (``seed.y``: (k, n+1)) + IFT.

    Pure JAX: call it inside ``jit``/``grad``/``vmap`` (a batch of designs is ``jax.vmap`` over stacked
    models with the same seeds, or over seeds too). No validation here (see :func:`peak`).
    ``locate=False`` leaves ``omega``/``X`` without derivatives (the amplitude's derivative needs only
    first derivatives of R; that is what optimisation uses).
    """
    static = _Static(basis, dof, measure)
    return jax.vmap(lambda y, b: _track_one(model, y, b, static, options, locate))(seed.y, seed.b)


_track_jit = jit(track, static_argnames=("basis", "dof", "measure", "options", "locate"))


def peak_value(model: Model, seed: PeakSeed, basis: HarmonicBasis, dof: int = 0, measure: str = "max",
               options: Newton = Newton()):
    """Largest tracked peak value (differentiable scalar; pure JAX)."""
    return jnp.max(track(model, seed, basis, dof, measure, options).amplitude)


# ---------------------------------------------------------------------------------------------
# Python layer: seed from a continued branch, refine all local peaks, select the largest
# ---------------------------------------------------------------------------------------------
class Peak(Pytree):
    """Result of :func:`peak`.

    - ``amplitude``, ``omega``, ``X``: the largest peak (differentiable w.r.t. the model's parameters);
    - ``peaks``: :class:`Tracked` of all local peaks found (sorted by decreasing amplitude), ``n_peaks``;
    - ``status``: :class:`hbjax.RESULTS` of the selected peak; ``seed``: a :class:`PeakSeed` of all
      peaks, to warm-start :func:`peak` (``seed=pk``) or :func:`peak_function`;
    - ``branch``: the continued branch used for seeding (None when seeded); ``basis``, ``dof``, ``measure``;
    - ``frf_evaluations``: continuations run to produce this result (0 or 1);
    - ``method``: ``"extended"`` (Newton on the extended system), or ``"bracketed"`` where that failed or
      converged below the branch's highest sampled maximum (golden-section search over ω on exact solves,
      see :func:`_guard`; ``omega`` then carries no derivative).
    """

    _data = ("amplitude", "omega", "X", "status", "peaks", "seed", "model")
    _static = ("basis", "dof", "measure", "branch", "frf_evaluations", "method")

    @property
    def n_peaks(self) -> int:
        return int(self.peaks.amplitude.shape[0])

    @property
    def converged(self):
        return self.status == RESULTS.CONVERGED

    def summary(self) -> dict:
        return {"omega": float(self.omega), "amplitude": float(self.amplitude),
                "peaks": [{"omega": float(w), "amplitude": float(a)}
                          for w, a in zip(np.asarray(self.peaks.omega), np.asarray(self.peaks.amplitude))]}


_measure_cache: dict = {}


def branch_measure(basis, dof, measure, X) -> np.ndarray:
    """The measure at every row of ``X`` (k, n_coef), one compiled call. The rows are padded to a power of two
    (at least 64), so branches of different lengths share one program (a sweep traces thousands)."""
    key = (basis, dof, measure)
    if key not in _measure_cache:
        _measure_cache[key] = jit(jax.vmap(measure_function(basis, dof, measure)))
    X = np.asarray(X)
    k = X.shape[0]
    rows = max(64, 1 << max(k - 1, 0).bit_length())
    padded = np.concatenate([X, np.repeat(X[-1:], rows - k, axis=0)]) if 0 < k < rows else X
    return np.asarray(_measure_cache[key](jnp.asarray(padded)))[:k]


def local_maxima(values: np.ndarray) -> np.ndarray:
    """Indices of interior local maxima of a sampled curve (plateaus counted once)."""
    v = np.asarray(values)
    idx = [i for i in range(1, len(v) - 1) if v[i] >= v[i - 1] and v[i] > v[i + 1]]
    return np.array(idx, dtype=int)


def peak(
    model: Model,
    omega: tuple[float, float] = (0.5, 2.0),
    harmonics=5,
    dof: int = 0,
    measure: str = "max",
    *,
    seed: "Peak | PeakSeed | None" = None,
    branch=None,
    n_time: int | None = None,
    options: Newton = Newton(),
    max_peaks: int = 8,
    locate: bool = True,
    warn: bool = True,
    throw: bool = False,
    **frf_kwargs,
) -> Peak:
    """The peak of an amplitude measure over the forced response on ``omega = (ω_min, ω_max)``.

    Without ``seed``: one continuation (:func:`hbjax.frf`, extra keywords passed on) on the model's
    current values, the measure along it, every interior local maximum refined by Newton on the extended
    system (one vmapped compiled call), the largest selected. With ``seed`` (a previous :class:`Peak` or a
    :class:`PeakSeed`): only the compiled Newton from the seed (warm start) — usable inside ``jit``/``vmap``.
    Under ``jax.grad`` (eager) the seed branch is computed from the primal values automatically.

    ``locate=False``: ``omega``/``X`` of the result carry no derivatives (cheaper to compile under ``grad``).
    ``warn=False``: no warning when the refinement did not converge (callers that read ``status``).

    Peaks that never lie: when no continuation reached its bound (the forward branch and the one traced back from
    ω_max both stopped early), the result carries the branch's status (e.g. ``STEP_COLLAPSED``) instead of
    ``CONVERGED``, whatever the refinement did, since a larger peak may lie on the part never traced; a refinement
    that did not converge carries its own status. ``throw=True`` raises :class:`hbjax.HBError` in both cases.

    Raises ``ValueError`` for bad arguments, or when no interior peak exists on the range (the response
    is largest at a bound: widen ``omega``). A non-converged refinement warns and reports ``status``.
    """
    if not isinstance(model, Model):
        raise ValueError(f"model: expected hb.Model, got {type(model).__name__}")
    a, b = _validate.interval("omega", omega)
    if a <= 0:
        raise ValueError(f"omega: frequencies must be > 0, got {omega}")
    if seed is not None:
        basis = seed.basis if isinstance(seed, Peak) else make_basis(model, harmonics, n_time)
        if isinstance(seed, Peak):
            dof, measure = seed.dof, seed.measure
    else:
        basis = make_basis(model, harmonics, n_time)
    _check(model, basis, dof, measure)

    n_frf = 0
    if seed is None:
        primal = jax.lax.stop_gradient(model)
        if not is_concrete(primal):
            raise ValueError(
                "seed: inside jit/vmap the peak cannot be seeded by a continuation; call hb.studies.peak once "
                "outside and pass seed=<that Peak> (or use hb.studies.peak_function)")
        branches = [branch] if branch is not None else []
        if branch is None:
            from .._continuation._entry import frf

            branch = frf(primal, omega=(a, b), harmonics=basis.harmonics, n_time=basis.n_time, warn=False,
                         **frf_kwargs)
            n_frf = 1
            branches = [branch]
            if not branch.ok and frf_kwargs.get("start", "min") == "min":
                # the branch stopped early (e.g. a non-smooth stick/slip transition of a friction element):
                # trace the rest from the other end, and seed from both pieces
                back = frf(primal, omega=(a, b), harmonics=basis.harmonics, n_time=basis.n_time, warn=False,
                           **{**frf_kwargs, "start": "max"})
                n_frf = 2
                branches.append(back)
        seed_obj = _seed_from_branches(branches, dof, measure, max_peaks)
    else:
        seed_obj = seed.seed if isinstance(seed, Peak) else seed
    # jitted also under an eager jax.grad/jvp (tracer leaves): differentiating one jitted call compiles one
    # forward and one backward program, where the un-jitted core would compile op by op (6x slower for friction)
    out = _track_jit(model, seed_obj, basis, dof, measure, options, locate)

    if is_concrete(out.amplitude):  # traced: keep all, the selection is differentiable
        out = _dedupe_sort(out)
        best = jax.tree_util.tree_map(lambda v: jnp.asarray(np.asarray(v)[0]), out)   # sorted: the best first
    else:
        i = jnp.argmax(jnp.where(out.status == RESULTS.CONVERGED, out.amplitude, -jnp.inf))
        i = jnp.where(jnp.any(out.status == RESULTS.CONVERGED), i, 0)
        best = jax.tree_util.tree_map(lambda v: v[i], out)
    result = Peak(amplitude=best.amplitude, omega=best.omega, X=best.X, status=best.status, peaks=out,
                  seed=PeakSeed(y=out.y, b=out.b), model=model, basis=basis, dof=dof, measure=measure,
                  branch=branch if seed is None else None, frf_evaluations=n_frf, method="extended")
    if seed is None:
        result = _guard(result, model, primal, branches, options, warn)
        broken = _broken_status(branches)
        if broken is not None:
            result = _with_status(result, broken)
            detail = (f"no continuation reached the bound of omega = ({a:g}, {b:g}) ({broken.message}); the peak "
                      f"{float(jax.lax.stop_gradient(result.amplitude)):.6g} is the largest on the part traced")
            if throw:
                raise HBError(f"hb.studies.peak: {detail}", broken)
            if warn:
                warnings.warn(f"hb.studies.peak: {detail}", RuntimeWarning, stacklevel=2)
            return result
    if is_concrete(result.status) and int(result.status) != RESULTS.CONVERGED:
        message = f"hb.studies.peak: extended-system Newton: {RESULTS(int(result.status)).message}"
        if throw:
            raise HBError(message, RESULTS(int(result.status)))
        if warn:
            warnings.warn(message, RuntimeWarning, stacklevel=2)
    return result


def _broken_status(branches) -> "RESULTS | None":
    """The first branch's status when none of the continuations reached its bound (else None)."""
    if not branches or any(br.ok for br in branches):
        return None
    return RESULTS(int(branches[0].status))


def _with_status(result: "Peak", status: RESULTS) -> "Peak":
    """The same peak with another status."""
    fields = {k: getattr(result, k) for k in Peak._data + Peak._static}
    return Peak(**{**fields, "status": jnp.asarray(int(status))})


def _highest_sampled(branches, basis, dof, measure):
    """``(value, branch, index)`` of the highest interior local maximum of the measure over the branches."""
    best = None
    for br in branches:
        A = branch_measure(basis, dof, measure, br.X)
        for i in local_maxima(A):
            if best is None or A[i] > best[0]:
                best = (float(A[i]), br, int(i))
    return best


def golden_max(f, lo: float, hi: float, xatol: float):
    """Maximise ``f(x) -> (value, payload)`` on [lo, hi] by golden-section search (no smoothness assumed: a
    maximum at a kink is bracketed like a smooth one); ``(x, value, payload)`` of the best point evaluated."""
    g = (np.sqrt(5.0) - 1.0) / 2.0
    a, b = float(lo), float(hi)
    c, d = b - g * (b - a), a + g * (b - a)
    fc, fd = f(c), f(d)
    best = max([(c, *fc), (d, *fd)], key=lambda e: e[1])
    while b - a > xatol:
        if fc[0] >= fd[0]:
            b, d, fd = d, c, fc
            c = b - g * (b - a)
            fc = f(c)
            best = max(best, (c, *fc), key=lambda e: e[1])
        else:
            a, c, fc = c, d, fd
            d = a + g * (b - a)
            fd = f(d)
            best = max(best, (d, *fd), key=lambda e: e[1])
    return best


def _guard(result: "Peak", model: Model, primal: Model, branches, options: Newton, warn: bool) -> "Peak":
    """The refined peak, unless the extended-system Newton failed or converged to a peak below the highest
    interior maximum sampled on the branch (e.g. at a stick-slip kink of a friction element, where the measure
    is not smooth and Newton on ``dA/ds = 0`` has no root to converge to). Then the highest sampled maximum is
    refined by golden-section search over ω in ``[ω_{k-1}, ω_{k+1}]`` on exact solves at fixed ω (Newton from the
    nearest branch point), to 1e-9·(1 + ω); the value is never below the sampled one. The result has
    ``method = "bracketed"`` (``status`` is that of the exact solve at ω*, whose amplitude stays differentiable
    by the implicit function theorem of :func:`hbjax.solve`; ``omega`` carries no derivative)."""
    best = _highest_sampled(branches, result.basis, result.dof, result.measure)
    amp = jax.lax.stop_gradient(result.amplitude)
    if best is None or not is_concrete(amp):
        return result
    if int(result.status) == RESULTS.CONVERGED and float(amp) >= best[0] * (1.0 - 1e-7):
        return result
    basis, dof, measure = result.basis, result.dof, result.measure
    A_s, br, k = best
    w = np.asarray(br.omega)
    near = [j for j in (k - 1, k, k + 1) if 0 <= j < w.size]
    A = measure_function(basis, dof, measure)

    def f(x):
        j = min(near, key=lambda i: abs(w[i] - x))
        s = solve(primal, x, basis.harmonics, n_time=basis.n_time, guess=br.X[j], solver=options, warn=False)
        ok = int(s.status) == RESULTS.CONVERGED
        return (float(A(s.X)) if ok else -np.inf), np.asarray(s.X)

    lo, hi = float(w[near].min()), float(w[near].max())
    x, val, X = golden_max(f, lo, hi, 1e-9 * (1.0 + hi)) if hi > lo else (float(w[k]), -np.inf, None)
    if not val >= A_s:  # the search found nothing higher than the branch point itself (or no solve converged)
        x, X = float(w[k]), np.asarray(br.X[k])
    sol = solve(model, x, basis.harmonics, n_time=basis.n_time, guess=X, solver=options, warn=False)
    if warn:
        why = ("did not converge" if int(result.status) != RESULTS.CONVERGED else
               f"converged to a lower peak ({float(amp):.6g} < {A_s:.6g} sampled on the branch)")
        warnings.warn(f"hb.studies.peak: the extended-system refinement of the highest peak {why}; located by "
                      f"golden-section search over omega on exact solves instead (method='bracketed')",
                      RuntimeWarning, stacklevel=3)
    y = jnp.concatenate([jnp.asarray(X), jnp.array([x])])
    t = jnp.asarray(br.tangent[k])
    seed = PeakSeed(y=jnp.concatenate([y[None], result.seed.y]), b=jnp.concatenate([t[None], result.seed.b]))
    return Peak(amplitude=A(sol.X), omega=jnp.asarray(x), X=sol.X, status=sol.status, peaks=result.peaks, seed=seed,
                model=model, basis=basis, dof=dof, measure=measure, branch=result.branch,
                frf_evaluations=result.frf_evaluations, method="bracketed")


def seed_from_branch(branch, dof: int = 0, measure: str = "max", *, max_peaks: int = 8) -> PeakSeed:
    """Seeds at the interior local maxima of the measure along a continued branch (arclength order)."""
    if not isinstance(branch.problem, ForcedFRF):
        raise ValueError("branch: peak tracking needs a forced-response branch continued in omega (hb.frf)")
    A = branch_measure(branch.basis, dof, measure, branch.X)
    idx = local_maxima(A)
    if idx.size == 0:
        i = int(np.argmax(A))
        raise ValueError(
            f"omega: the measure has no interior maximum on the branch (largest {A[i]:.6g} at omega = "
            f"{branch.omega[i]:.6g}, a range bound or a branch end, status {branch.status.name}); widen omega")
    idx = idx[np.argsort(-A[idx])][:max_peaks]
    return PeakSeed(y=jnp.asarray(branch.y[idx]), b=jnp.asarray(branch.tangent[idx]))


def _seed_from_branches(branches, dof, measure, max_peaks) -> PeakSeed:
    seeds, errors = [], []
    for br in branches:
        try:
            seeds.append(seed_from_branch(br, dof, measure, max_peaks=max_peaks))
        except ValueError as err:
            errors.append(err)
    if not seeds:
        raise errors[0]
    if len(branches) > 1 and not all(br.ok for br in branches):
        warnings.warn("hb.studies.peak: the continuation stopped early ("
                      + "; ".join(f"{br.status.name} at omega = {br.omega[-1]:.6g}" for br in branches)
                      + "); peaks were seeded from the pieces traced from both ends", RuntimeWarning, stacklevel=3)
    # in NumPy: the seeds are concrete, and each eager jnp op would compile a program of its own
    y = np.concatenate([np.asarray(s.y) for s in seeds])[:max_peaks]
    b = np.concatenate([np.asarray(s.b) for s in seeds])[:max_peaks]
    # padded to a power of two (at least 4) by repeating the last seed, so that branches with 1 to 4 peaks share
    # one compiled refinement program (~12 s to compile for a friction element); repeats are deduplicated
    k = y.shape[0]
    rows = max(4, 1 << max(k - 1, 0).bit_length())
    pad = np.arange(rows).clip(max=k - 1)
    return PeakSeed(y=jnp.asarray(y[pad]), b=jnp.asarray(b[pad]))


def _dedupe_sort(out: Tracked) -> Tracked:
    """The distinct peaks of a concrete ``out``, converged ones first, highest first (indexed in NumPy)."""
    amp = np.asarray(out.amplitude)
    ok = np.asarray(out.status) == RESULTS.CONVERGED
    order = np.argsort(np.where(ok, -amp, np.inf), kind="stable")
    keep = []
    Y = np.asarray(out.y)
    for i in order:
        if any(np.max(np.abs(Y[i] - Y[j])) <= 1e-7 * (1 + np.max(np.abs(Y[j]))) for j in keep):
            continue
        keep.append(i)
    keep = np.array(keep)
    return jax.tree_util.tree_map(lambda v: jnp.asarray(np.asarray(v)[keep]), out)


# ---------------------------------------------------------------------------------------------
# the peak as a function of named parameters (for optimisation)
# ---------------------------------------------------------------------------------------------
@dataclass
class PeakFunction:
    """``f(p) -> Tracked`` of the peaks of ``model.with_params(**dict(zip(params, p)))``, warm-started.

    ``f.tracked(p)`` is pure JAX (jit/grad/vmap-able) and starts from ``f.seed``; ``f.reseed(...)`` moves
    the seed (Python, between compiled calls), ``f.refresh(p)`` recomputes it from a full continuation.
    """

    model: Model
    params: tuple[str, ...]
    omega: tuple[float, float]
    basis: HarmonicBasis
    dof: int
    measure: str
    seed: PeakSeed
    options: Newton = Newton()
    frf_kwargs: dict | None = None
    frf_evaluations: int = 0

    def model_at(self, p) -> Model:
        p = jnp.asarray(p, dtype=float)
        return self.model.with_params(**{k: p[i] for i, k in enumerate(self.params)})

    def tracked(self, p, seed: PeakSeed | None = None) -> Tracked:
        return track(self.model_at(p), self.seed if seed is None else seed, self.basis, self.dof, self.measure,
                     self.options)

    def __call__(self, p, seed: PeakSeed | None = None):
        return jnp.max(self.tracked(p, seed).amplitude)

    def refresh(self, p) -> Peak:
        pk = peak(self.model_at(np.asarray(p, dtype=float)), self.omega, self.basis.harmonics, self.dof,
                  self.measure, n_time=self.basis.n_time, options=self.options, **(self.frf_kwargs or {}))
        self.frf_evaluations += 1
        self.seed = pk.seed
        return pk


def peak_function(pk: Peak, params: Sequence[str], omega: tuple[float, float] | None = None,
                  n_peaks: int | None = None, **frf_kwargs) -> PeakFunction:
    """Build a :class:`PeakFunction` from a seeded :class:`Peak` (``omega``: the range for re-seeding)."""
    model = pk.model
    params = tuple(params)
    if model.builder is None:
        raise ValueError("params: the model has no named parameters (build it with a @model_constructor)")
    unknown = [p for p in params if p not in model.params]
    if unknown:
        raise ValueError(f"params: unknown {unknown}; this model has {sorted(model.params)}")
    if omega is None:
        if pk.branch is None:
            raise ValueError("omega: give the frequency range (needed to re-seed by continuation)")
        omega = (float(pk.branch.omega.min()), float(pk.branch.omega.max()))
    seed = pk.seed
    if n_peaks is not None:
        seed = PeakSeed(y=seed.y[:n_peaks], b=seed.b[:n_peaks])
    return PeakFunction(model=model, params=params, omega=tuple(omega), basis=pk.basis, dof=pk.dof,
                        measure=pk.measure, seed=seed, frf_kwargs=frf_kwargs, frf_evaluations=pk.frf_evaluations)
