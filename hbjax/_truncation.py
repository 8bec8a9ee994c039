r"""Harmonic truncation: an a-posteriori error estimate, and ``harmonics="auto"``.

**The estimate** (:func:`truncation_error`). A solution z_H on the harmonics 0..H is embedded in a reference
basis with more harmonics (default 2H + 1; the new coefficients zero) and one Newton step of the *same*
problem is taken there:

.. math::  δz = -J_{ref}(z_H)^{-1} R_{ref}(z_H),

where R_ref vanishes on the first H harmonics (z_H solves them) and holds the residual the truncation left
in the higher ones, plus their coupling back. δz is the first-order difference between z_H and the
solution on the reference basis (Newton converges quadratically from z_H, so the second-order remainder is
of the order of δz²). Reported, relative: the displacement ``‖δx‖_rms / ‖x‖_rms`` (RMS over a period and all
DOFs, by Parseval: :math:`c_0^2 + ½Σ(c_h^2 + s_h^2)`), the frequency ``|δω|/ω`` (autonomous orbits,
nonlinear modes) and the modal damping ratio ``|δD|/(|D| + 10⁻⁴)`` (modes; the floor keeps a conservative
mode's zero damping from demanding infinite precision). These estimates are accurate to a few per cent
(measured 0.97–1.03 × the true error against H = 40 on the Griffin damper); ``value``, the *bound* the
tolerance is checked against, is :data:`SAFETY` = 1.5 × the largest of them (over the points of a branch),
which covers the harmonics beyond the reference and the Newton remainder.

**``harmonics="auto"``** (:func:`auto_harmonics`, ``hb.solve``, ``hb.nonlinear_mode``): H = 1, 2, 3, ... until
the estimate is ≤ ``tol``, so the H chosen is the smallest that meets it (per branch: the estimate is the
maximum over the points). To compile once per reference rather than once per H, each trial H is solved on the
reference basis with the harmonics above H pinned to zero (:class:`Truncated`: their equations replaced by
X_h = 0), which is the H-basis problem exactly, and the estimate of that point is the unpinned Newton step on
the same basis. The reference grows as 8, 16, 32, ... harmonics so that it always holds at least 2H; the
result is returned on its own basis 0..H.

Cost: one compiled program (solve or continuation, and the estimate) per reference size; each trial is a
call of it.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields, replace
from functools import partial
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np

from ._branch import Branch
from ._jit import jit
from ._newton import Newton
from ._problem import AbstractProblem, Autonomous, ForcedFRF
from ._residual import make_basis
from ._results import RESULTS, HBError
from .fourier import HarmonicBasis, embed
from .model import Model

__all__ = ["TruncationError", "Truncated", "truncation_error", "AutoHarmonics", "auto_harmonics"]

#: floor of |D| in the relative damping-ratio estimate
DAMPING_FLOOR = 1e-4
#: the bound is this multiple of the one-step estimate: it covers the harmonics beyond the reference and the
#: Newton remainder (estimate/true error measured 0.97–1.03 on the Griffin damper and the ring)
SAFETY = 1.5


@dataclass(frozen=True)
class TruncationError:
    """Estimated truncation error (module notes): ``displacement`` (relative RMS), ``omega`` (relative, or None
    for a forced problem, whose ω is given), ``damping`` (relative modal damping ratio, modes only, else None);
    per point for a branch (arrays), scalars for one solution. ``harmonics``: H of the result;
    ``reference``: the harmonics of the basis the estimate used."""

    displacement: Any
    omega: Any
    damping: Any
    harmonics: int
    reference: int

    @property
    def value(self) -> float:
        """The bound the tolerance is checked against: :data:`SAFETY` × the largest estimate over the kinds
        and the points."""
        parts = [np.nanmax(np.asarray(v)) for v in (self.displacement, self.omega, self.damping) if v is not None]
        return SAFETY * float(max(parts))


class Truncated(AbstractProblem):
    """``inner`` on its (reference) basis with the harmonics above ``h`` pinned to zero: their equations are
    replaced by ``X_h = 0``, which leaves exactly the problem on the harmonics 0..h. ``h`` is traced, so one
    compiled program serves every h."""

    _data = ("inner", "h")
    _static = ()

    def __init__(self, inner: AbstractProblem, h):
        self._set(inner=inner, h=jnp.asarray(h, dtype=jnp.int32))

    basis = property(lambda self: self.inner.basis)
    model = property(lambda self: self.inner.model)
    param = property(lambda self: self.inner.param)
    autonomous = property(lambda self: self.inner.autonomous)
    n_unknowns = property(lambda self: self.inner.n_unknowns)
    scale_groups = property(lambda self: self.inner.scale_groups)

    def _mask(self):
        b = self.basis
        return jnp.asarray(np.repeat(b.row_harmonic, b.n_dof)) > self.h

    def residual(self, z, lam, ref):
        N = self.basis.n_coef
        mask = self._mask()
        pin = lambda v: jnp.concatenate([jnp.where(mask, 0.0, v[:N]), v[N:]])  # noqa: E731
        R = self.inner.residual(pin(z), lam, pin(ref))
        return jnp.concatenate([jnp.where(mask, z[:N], R[:N]), R[N:]])

    def split(self, z, lam):
        return self.inner.split(z, lam)

    def X_of(self, y):
        return self.inner.X_of(y)

    def omega_of(self, y):
        return self.inner.omega_of(y)

    def param_of(self, y):
        return self.inner.param_of(y)


# -- the estimate -------------------------------------------------------------------------------------
def _rms_weights(basis: HarmonicBasis) -> np.ndarray:
    return np.repeat(np.where(basis.row_harmonic == 0, 1.0, 0.5), basis.n_dof)


def _estimate_point(problem: AbstractProblem, y):
    """(relative displacement, relative ω, relative D) estimates of one point ``y = [z, λ]`` of ``problem``
    (already on the reference basis, higher harmonics zero)."""
    z, lam = y[:-1], y[-1]
    N = problem.basis.n_coef
    r = problem.residual(z, lam, z)
    J = jax.jacfwd(lambda v: problem.residual(v, lam, z))(z)
    dz = -jnp.linalg.solve(J, r)
    w = jnp.asarray(_rms_weights(problem.basis))
    X = problem.X_of(y)
    dX = problem.X_of(jnp.concatenate([dz, lam[None]]))
    disp = jnp.sqrt(jnp.sum(w * dX * dX) / jnp.maximum(jnp.sum(w * (X + dX) ** 2), 1e-300))
    n_extra = problem.n_unknowns - N
    om = jnp.asarray(jnp.nan)
    damp = jnp.asarray(jnp.nan)
    if n_extra >= 1 and problem.autonomous:
        om0 = z[N]
        om = jnp.abs(dz[N]) / jnp.abs(om0 + dz[N])
    if n_extra >= 2 and hasattr(problem, "xi_of"):
        om0, xi0 = z[N], z[N + 1]
        D0 = xi0 / (2 * om0)
        D1 = (xi0 + dz[N + 1]) / (2 * (om0 + dz[N]))
        damp = jnp.abs(D1 - D0) / (jnp.abs(D1) + DAMPING_FLOOR)
    return disp, om, damp


@jit
def _estimate_rows(problem, Y):
    return jax.lax.map(lambda y: _estimate_point(problem, y), Y)


def _reference_basis(model: Model, basis: HarmonicBasis, reference: int | None) -> HarmonicBasis:
    H = basis.h_max
    R = 2 * H + 1 if reference is None else int(reference)
    if R <= H:
        raise ValueError(f"reference: must exceed the result's H = {H}, got {reference}")
    if basis.harmonics != tuple(range(H + 1)):
        raise ValueError(f"truncation_error: needs the full harmonic set 0..H, got {basis.harmonics}")
    return make_basis(model, R)


def _embed_rows(problem: AbstractProblem, target: HarmonicBasis, Y):
    N = problem.basis.n_coef
    Y = jnp.asarray(Y)
    Xe = jax.vmap(lambda x: embed(problem.basis, target, x))(Y[:, :N])
    return jnp.concatenate([Xe, Y[:, N:]], axis=1)


def _padded(Y):
    k = Y.shape[0]
    size = 1 << max(int(np.ceil(np.log2(max(k, 1)))), 0)
    return jnp.concatenate([Y, jnp.repeat(Y[-1:], size - k, axis=0)]) if size > k else Y


def _estimates(problem: AbstractProblem, Y, k: int):
    d, o, m = (np.asarray(v)[:k] for v in _estimate_rows(problem, _padded(jnp.asarray(Y))))
    autonomous_omega = bool(problem.autonomous)
    return d, (o if autonomous_omega else None), (m if hasattr(problem, "xi_of") else None)


def truncation_error(result, reference: int | None = None) -> TruncationError:
    """Estimated truncation error of a :class:`hbjax.Solution`, :class:`hbjax.Branch` (any problem: FRF,
    continuation, nonlinear mode) or :class:`hbjax.ModeSolution` (module notes), against a reference basis with
    ``reference`` harmonics (default 2H + 1)."""
    from ._modes import ModeSolution
    from ._solve import Solution

    if isinstance(result, Branch):
        problem, Y = result.problem, np.asarray(result.y)
    elif isinstance(result, ModeSolution):
        problem, Y = result.problem, np.asarray(result.y)[None]
    elif isinstance(result, Solution):
        if result.model.autonomous:
            problem = Autonomous(result.model, result.basis)
            Y = np.append(np.append(np.asarray(result.X), float(result.omega)), 0.0)[None]
        else:
            problem = ForcedFRF(result.model, result.basis)
            Y = np.append(np.asarray(result.X), float(result.omega))[None]
    else:
        raise ValueError(f"result: expected a hb.Solution, hb.Branch or hb.ModeSolution, got {type(result).__name__}")
    if len(Y) == 0:
        raise ValueError("result: the branch has no points")
    ref = _reference_basis(problem.model, problem.basis, reference)
    P = problem.replace(basis=ref)
    d, o, m = _estimates(P, _embed_rows(problem, ref, Y), len(Y))
    scalar = not isinstance(result, Branch)
    pick = (lambda v: None if v is None else float(v[0])) if scalar else (lambda v: v)
    return TruncationError(displacement=pick(d), omega=pick(o), damping=pick(m), harmonics=problem.basis.h_max,
                           reference=ref.h_max)


# -- harmonics="auto" ---------------------------------------------------------------------------------
@dataclass(frozen=True)
class AutoHarmonics:
    """What ``harmonics="auto"`` chose: ``harmonics`` (H), ``tol``, ``estimates`` ({H: value} for every trial,
    in order), ``result`` (the solution or branch at H, on the basis 0..H)."""

    harmonics: int
    tol: float
    estimates: dict
    result: Any
    errors: dict = field(default_factory=dict)


def _check_tol(tol, max_harmonics):
    tol = 1e-3 if tol is None else tol
    if not (isinstance(tol, (int, float)) and np.isfinite(tol) and tol > 0):
        raise ValueError(f"tol: must be a finite number > 0 (a relative error), got {tol!r}")
    max_h = 32 if max_harmonics is None else max_harmonics
    if not (isinstance(max_h, (int, np.integer)) and max_h >= 1):
        raise ValueError(f"max_harmonics: must be an integer >= 1, got {max_harmonics!r}")
    return float(tol), int(max_h)


def _ladder(max_h: int):
    """(reference size, trial H's) rungs: 8 → 1..4, 16 → 5..8, 32 → 9..16, ..."""
    lo, ref = 1, 8
    while lo <= max_h:
        hi = min(ref // 2, max_h)
        yield ref, range(lo, hi + 1)
        lo, ref = hi + 1, 2 * ref


def _restrict_rows(problem: AbstractProblem, H: int, Y):
    """Columns of rows ``Y`` (points or tangents, ``[z, λ]``) of the harmonics 0..H only."""
    b = problem.basis
    keep = np.concatenate([np.repeat(b.row_harmonic, b.n_dof) <= H, np.ones(Y.shape[-1] - b.n_coef, dtype=bool)])
    return np.asarray(Y)[..., keep]


def _restrict_branch(branch: Branch, inner: AbstractProblem, H: int, model: Model) -> Branch:
    basis = make_basis(model, H)
    P = inner.replace(basis=basis)
    cut = partial(_restrict_rows, inner, H)
    evs = tuple(replace(e, y=cut(e.y), X=P.X_of(cut(e.y))) for e in branch.events)
    return Branch(**{**{f.name: getattr(branch, f.name) for f in fields(Branch)}, "problem": P, "y": cut(branch.y),
                     "tangent": cut(branch.tangent), "events": evs})


def _auto(make_trial, restrict, tol, max_h, where):
    """The ladder loop: ``make_trial(ref_basis_size)`` -> ``run(H) -> (result on ref basis, estimate rows)``."""
    estimates, errors = {}, {}
    for ref, trials in _ladder(max_h):
        run = make_trial(ref)
        for H in trials:
            res, est = run(H)
            estimates[H] = est.value
            errors[H] = est
            if est.value <= tol:
                return AutoHarmonics(harmonics=H, tol=tol, estimates=estimates, result=restrict(res, H), errors=errors)
    raise HBError(f"{where}: no H <= max_harmonics = {max_h} meets the truncation tolerance {tol:g} "
                  f"(estimates {', '.join(f'H={h}: {v:.3g}' for h, v in estimates.items())}); raise max_harmonics "
                  "or tol", RESULTS.MAX_ITERATIONS)


def auto_harmonics(model: Model, omega=None, *, tol: float | None = None, max_harmonics: int | None = None,
                   guess=None, n_time: int | None = None, solver: Newton | None = None) -> AutoHarmonics:
    """The smallest H whose truncation-error estimate of one periodic solution (``hb.solve``'s problem at
    ``omega``; an autonomous model needs ``guess``: a :class:`hbjax.Solution`, or coefficients on a basis
    0..H_g, with ``omega`` the guess of its frequency) is ≤ ``tol`` (default
    1e-3), trying H = 1, 2, ... up to ``max_harmonics`` (default 32). Returns an :class:`AutoHarmonics`."""
    from ._newton import newton
    from ._solve import Solution, linear_guess

    tol, max_h = _check_tol(tol, max_harmonics)
    solver = solver or Newton()
    if n_time is not None:
        raise ValueError("n_time: harmonics='auto' picks the sample count per H (leave n_time None)")
    if omega is None or not np.isfinite(omega) or omega <= 0:
        raise ValueError(f"omega: must be a frequency > 0, got {omega!r}")
    guess_basis = None
    if model.autonomous:
        if guess is None:
            raise ValueError("guess: an autonomous model needs an initial guess (a hb.Solution, or X on 0..H)")
        if isinstance(guess, Solution):
            guess_basis = (guess.basis, np.asarray(guess.X))
        else:
            g = np.asarray(guess, dtype=float).reshape(-1)
            rows, rem = divmod(g.size, model.n_dof)
            if rem or rows % 2 == 0:
                raise ValueError(f"guess: {g.size} coefficients are not a basis 0..H for {model.n_dof} DOFs")
            guess_basis = (make_basis(model, rows // 2), g)

    @partial(jit, static_argnames=("solver",))
    def solve_masked(P, z0, lam, solver):
        return newton(lambda z: P.residual(z, lam, z0), z0, solver)

    def make_trial(ref):
        basis = make_basis(model, ref)
        if model.autonomous:
            gb, g = guess_basis
            inner = Autonomous(model, basis)
            z0 = np.append(np.asarray(embed(gb, basis, jnp.asarray(g))), float(omega))
            lam = 0.0
        else:
            inner = ForcedFRF(model, basis)
            z0 = np.asarray(linear_guess(model, basis, omega))
            lam = float(omega)

        def run(H):
            P = Truncated(inner, H)
            z_init = np.where(np.concatenate([np.repeat(basis.row_harmonic, model.n_dof) > H,
                                              np.zeros(len(z0) - basis.n_coef, bool)]), 0.0, z0)
            res = solve_masked(P, jnp.asarray(z_init), lam, solver)
            if int(res.status) != RESULTS.CONVERGED:
                raise HBError(f"hb.solve (harmonics='auto'): H = {H}: {RESULTS(int(res.status)).message}",
                              RESULTS(int(res.status)))
            y = np.append(np.asarray(res.y), lam)
            d, o, m = _estimates(inner, y[None], 1)
            est = TruncationError(displacement=float(d[0]), omega=None if o is None else float(o[0]), damping=None,
                                  harmonics=H, reference=ref)
            return (inner, y), est
        return run

    def restrict(res, H):
        inner, y = res
        b = make_basis(model, H)
        y = _restrict_rows(inner, H, y)
        N = b.n_coef
        om = y[N] if model.autonomous else omega
        return Solution(X=jnp.asarray(y[:N]), omega=jnp.asarray(float(om)), status=jnp.asarray(RESULTS.CONVERGED),
                        iterations=jnp.asarray(0), residual_norm=jnp.asarray(0.0), model=model, basis=b)

    return _auto(make_trial, restrict, tol, max_h, "hb.solve (harmonics='auto')")


def auto_mode(model, *, mode: int, amplitude, tol, max_harmonics, n_time, palc, ds, ds_min, ds_max, weights, events,
              max_points, max_events, chunk, newton, batching, throw, warn):
    """``hb.nonlinear_mode(..., harmonics="auto")``: the ladder of :func:`auto_harmonics` over whole branches
    (module notes); the returned :class:`hbjax.ModeBranch` has ``info["truncation"]`` (an :class:`AutoHarmonics`
    without its result)."""
    from ._continuation import continue_branch, resolve
    from ._modes import _as_mode_branch, _check_models, _start_compiled

    if isinstance(model, (list, tuple)):
        raise ValueError("harmonics='auto': one model at a time (each model may need another H)")
    (model,) = _check_models(model)
    if n_time is not None:
        raise ValueError("n_time: harmonics='auto' picks the sample count per H (leave n_time None)")
    tol, max_h = _check_tol(tol, max_harmonics)
    palc, loop = resolve(palc, ds=ds, ds_min=ds_min, ds_max=ds_max, weights=weights, max_points=max_points,
                         max_events=max_events, newton=newton, batching=batching)
    lam0, lam1 = float(np.log10(amplitude[0])), float(np.log10(amplitude[1]))

    def make_trial(ref):
        basis = make_basis(model, ref)
        p, z0 = _start_compiled(model, basis, mode - 1, lam0)
        inner = p.replace(model=model)

        def run(H):
            br = continue_branch(Truncated(inner, H), np.append(np.asarray(z0), lam0), (lam0, lam1), palc=palc,
                                 events=events, chunk=chunk, throw=throw, warn=warn,
                                 where=f"nonlinear mode (hb.nonlinear_mode, auto: H = {H})", **loop)
            d, o, m = _estimates(inner, br.y, br.n_points)
            est = TruncationError(displacement=d, omega=o, damping=m, harmonics=H, reference=ref)
            return (br, inner), est
        return run

    def restrict(res, H):
        br, inner = res
        return _restrict_branch(br, inner, H, model)

    auto = _auto(make_trial, restrict, tol, max_h, "hb.nonlinear_mode (harmonics='auto')")
    out = _as_mode_branch(auto.result)
    return out.replace(info={**out.info, "truncation": replace(auto, result=None)})


def auto_frf(model, omega, *, tol, max_harmonics, n_time, start, direction, palc, loop, events, chunk, progress,
             save_to, throw, warn):
    """``hb.frf(..., harmonics="auto")``: the ladder of :func:`auto_harmonics` over whole FRF branches from the
    linear start at ``omega[0]`` (``start="min"``) or ``omega[1]`` (``"max"``); ``Branch.info["truncation"]``."""
    from ._continuation import continue_branch
    from ._solve import linear_guess

    if isinstance(model, (list, tuple)):
        raise ValueError("harmonics='auto': one model at a time (each model may need another H)")
    if n_time is not None:
        raise ValueError("n_time: harmonics='auto' picks the sample count per H (leave n_time None)")
    if not isinstance(start, str) or direction is not None:
        raise ValueError("start: harmonics='auto' starts from the linear response (start='min' or 'max')")
    tol, max_h = _check_tol(tol, max_harmonics)
    a, b = omega
    w0, sense = (a, 1.0) if start == "min" else (b, -1.0)

    def make_trial(ref):
        basis = make_basis(model, ref)
        inner = ForcedFRF(model, basis)
        y0 = np.append(np.asarray(linear_guess(model, basis, w0)), w0)

        def run(H):
            keep = np.append(np.repeat(basis.row_harmonic, model.n_dof) <= H, True)
            br = continue_branch(Truncated(inner, H), np.where(keep, y0, 0.0), (a, b), direction=sense, palc=palc,
                                 events=events, chunk=chunk, progress=progress, save_to=save_to, throw=throw,
                                 warn=warn, where=f"continuation (hb.frf, auto: H = {H})", **loop)
            d, _, _ = _estimates(inner, br.y, br.n_points)
            return (br, inner), TruncationError(displacement=d, omega=None, damping=None, harmonics=H, reference=ref)
        return run

    def restrict(res, H):
        br, inner = res
        return _restrict_branch(br, inner, H, model)

    auto = _auto(make_trial, restrict, tol, max_h, "hb.frf (harmonics='auto')")
    return auto.result.replace(info={**auto.result.info, "truncation": replace(auto, result=None)})
