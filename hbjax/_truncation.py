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

from dataclasses import dataclass, field
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np

from ._jit import jit
from ._problem import AbstractProblem
from ._residual import make_basis
from ._results import RESULTS, HBError
from .fourier import HarmonicBasis, embed
from .model import Model

__all__ = ["TruncationError", "Truncated", "truncation_error", "AutoHarmonics", "check_tol", "ladder_search",
           "restrict_rows", "estimates"]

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


def estimates(problem: AbstractProblem, Y, k: int):
    d, o, m = (np.asarray(v)[:k] for v in _estimate_rows(problem, _padded(jnp.asarray(Y))))
    autonomous_omega = bool(problem.autonomous)
    return d, (o if autonomous_omega else None), (m if hasattr(problem, "xi_of") else None)


def truncation_error(result, reference: int | None = None) -> TruncationError:
    """Estimated truncation error of a :class:`hbjax.Solution`, :class:`hbjax.Branch` (any problem: FRF,
    continuation, nonlinear mode) or :class:`hbjax.ModeSolution` (module notes), against a reference basis with
    ``reference`` harmonics (default 2H + 1). Any result with a ``problem`` and its rows ``y`` (one point
    ``[z, λ]``, or a branch of them) will do."""
    problem, y = getattr(result, "problem", None), getattr(result, "y", None)
    if not isinstance(problem, AbstractProblem) or y is None:
        raise ValueError(f"result: expected a hb.Solution, hb.Branch or hb.ModeSolution, got {type(result).__name__}")
    y = np.asarray(y, dtype=float)
    scalar = y.ndim == 1
    Y = np.atleast_2d(y)
    if len(Y) == 0:
        raise ValueError("result: the branch has no points")
    ref = _reference_basis(problem.model, problem.basis, reference)
    P = problem.replace(basis=ref)
    d, o, m = estimates(P, _embed_rows(problem, ref, Y), len(Y))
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


def check_tol(tol, max_harmonics):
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


def restrict_rows(problem: AbstractProblem, H: int, Y):
    """Columns of rows ``Y`` (points or tangents, ``[z, λ]``) of the harmonics 0..H only."""
    b = problem.basis
    keep = np.concatenate([np.repeat(b.row_harmonic, b.n_dof) <= H, np.ones(Y.shape[-1] - b.n_coef, dtype=bool)])
    return np.asarray(Y)[..., keep]


def ladder_search(make_trial, restrict, tol, max_h, where):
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


