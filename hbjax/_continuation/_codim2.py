r"""Two-parameter continuation of folds (limit points) of forced HB solutions: fold curves.

A fold of the forced response in ω at fixed parameter p is a solution of the *standard extended
system* (Moore & Spence 1980; Govaerts 2000, §4.1) in the unknowns ``(X, φ, ω)`` and parameter p:

.. math::  R(X, ω; p) = 0, \qquad J_X(X, ω; p)\, φ = 0, \qquad φ_{ref}^T φ - 1 = 0

(``2N + 1`` equations, ``2N + 2`` unknowns with p: a curve). ``J_X φ`` is a forward-mode JVP of
the HB residual, and the Jacobian of the whole system (second derivatives of R) comes from
autodiff of that JVP. ``φ_ref`` is the null vector at the previous point of the curve, so the
normalisation stays regular however far φ turns. The curve is followed by the same compiled
pseudo-arclength loop as branches (:func:`hbjax.continue_branch`), in p; its own folds in p are
**cusps** of the FRF family (where the two folds of the response curve merge and the bistable
interval closes), located in the loop like any fold (:class:`hbjax.Fold`).

Example: the Duffing bistability boundary in (force, ω), whose single-harmonic closed form is in
``tests/test_bifurcation.py``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import jax
import jax.numpy as jnp
import numpy as np

from .. import _validate
from .._problem import AbstractProblem, ForcedFRF
from .._residual import hb_residual
from .._results import RESULTS
from ..fourier import HarmonicBasis
from ..model import Model
from ._driver import continue_branch, resolve
from ._events import Fold

__all__ = ["FoldProblem", "FoldCurve", "fold_curve"]


class FoldProblem(AbstractProblem):
    """Extended fold system as a continuation problem: unknowns ``z = [X, φ, ω]``, λ = ``param``."""

    _data = ("model",)
    _static = ("basis", "param")

    def __init__(self, model: Model, basis: HarmonicBasis, param: str):
        self._set(model=model, basis=basis, param=param)

    @property
    def n_unknowns(self) -> int:
        return 2 * self.basis.n_coef + 1

    @property
    def scale_groups(self) -> np.ndarray:
        N = self.basis.n_coef
        return np.concatenate([np.zeros(N), np.ones(N), [2]]).astype(np.int32)

    def omega_of(self, y):
        return y[..., 2 * self.basis.n_coef]

    def parts(self, z):
        N = self.basis.n_coef
        return z[:N], z[N:2 * N], z[2 * N]

    def residual(self, z, lam, ref):
        X, phi, omega = self.parts(z)
        model = self.model.with_params(**{self.param: lam})
        f = lambda v: hb_residual(model, self.basis, v, omega)  # noqa: E731
        R, Jphi = jax.jvp(f, (X,), (phi,))
        _, phi_ref, _ = self.parts(ref)
        return jnp.concatenate([R, Jphi, (jnp.dot(phi_ref, phi) - 1.0)[None]])


@dataclass(frozen=True)
class FoldCurve:
    """A fold curve: per point ``omega``, ``param``, ``X`` (n_points, n_coef), ``phi`` (null vectors);
    ``cusps``: located folds of the curve in ``param`` (list of dicts with omega, param, X);
    ``status`` (:class:`hbjax.RESULTS`)."""

    problem: FoldProblem
    y: np.ndarray
    status: RESULTS
    cusps: tuple = ()
    info: dict = field(default_factory=dict)

    @property
    def X(self):
        return self.y[:, : self.problem.basis.n_coef]

    @property
    def phi(self):
        N = self.problem.basis.n_coef
        return self.y[:, N: 2 * N]

    @property
    def omega(self):
        return self.y[:, 2 * self.problem.basis.n_coef]

    @property
    def param(self):
        return self.y[:, -1]

    def harmonic_amplitude(self, dof: int = 0, h: int = 1):
        return np.asarray(self.problem.basis.harmonic_amplitude(self.X, dof, h))


def fold_curve(branch, event, param: str, bounds, *, direction: float = 1.0, palc=None, ds=None, ds_min=None,
               ds_max=None, max_points: int | None = None, max_events: int | None = None, throw: bool = False,
               **kwargs) -> FoldCurve:
    """Continue the fold ``event`` of a forced FRF ``branch`` in a second parameter ``param``.

    The start is the located fold (``event.X``, ``event.omega`` at the branch's value of ``param``)
    with φ the null vector of J_X there. ``bounds`` limit ``param``; ``direction`` ±1 picks the
    initial sense; step keywords as in :func:`hbjax.frf`. Returns a :class:`FoldCurve`; cusps met on
    the way are located.
    """
    problem = branch.problem
    if not isinstance(problem, ForcedFRF):
        raise ValueError("fold_curve: needs a forced response branch continued in omega (hb.frf)")
    if event.kind != "fold":
        raise ValueError(f"event: expected a 'fold' event, got {event.kind!r}")
    model = problem.model
    if param not in model.params:
        raise ValueError(f"param: {param!r} is not a parameter of this model; choose one of {sorted(model.params)}")
    lo, hi = _validate.interval("bounds", bounds)
    p0 = float(model.params[param])
    if not lo <= p0 <= hi:
        raise ValueError(f"bounds: the start value {param} = {p0} lies outside {bounds}")
    basis = problem.basis
    X0 = jnp.asarray(event.X, dtype=float)
    w0 = float(event.omega)
    J = jax.jacfwd(lambda v: hb_residual(model, basis, v, w0))(X0)
    _, _, Vt = np.linalg.svd(np.asarray(J))
    phi0 = Vt[-1] / np.linalg.norm(Vt[-1])
    fp = FoldProblem(model, basis, param)
    y0 = np.concatenate([np.asarray(X0), phi0, [w0, p0]])
    palc, loop = resolve(palc, ds=ds, ds_min=ds_min, ds_max=ds_max, max_points=max_points, max_events=max_events)
    curve = continue_branch(fp, y0, (lo, hi), direction=direction, palc=palc, events=(Fold(),), throw=throw,
                            where="fold_curve", **loop, **kwargs)
    N = basis.n_coef
    cusps = tuple({"omega": float(e.y[2 * N]), "param": float(e.y[-1]), "X": e.y[:N], "index": e.index,
                   "converged": e.converged} for e in curve.events if e.kind == "fold")
    return FoldCurve(problem=fp, y=curve.y, status=curve.status, cusps=cusps, info={"tangent": curve.tangent})
