r"""The start of :func:`hbjax.frf` when Newton fails from the stuck linear response
(:func:`hbjax._solve.linear_response`): the free linear response, then a homotopy in the forcing amplitude
(the chain of :mod:`hbjax._solve`'s notes)."""

from __future__ import annotations

import jax.numpy as jnp
import numpy as np

from .._newton import Newton
from .._problem import AbstractProblem, ForcedFRF
from .._residual import hb_residual
from .._results import RESULTS
from .._solve import linear_response, solve_compiled
from ..fourier import HarmonicBasis
from ..model import Model
from ._driver import continue_branch
from ._events import Fold

__all__ = ["ForceHomotopy", "homotopy", "start_point", "HOMOTOPY_START"]

HOMOTOPY_START = 1e-3  # the force scale where the homotopy starts from the stuck linear response


class ForceHomotopy(AbstractProblem):
    """The forced HB problem at the fixed frequency ``omega`` with the forcing scaled by λ = s (module notes)."""

    _data = ("model", "omega")
    _static = ("basis",)
    param = "force_scale"

    def __init__(self, model: Model, basis: HarmonicBasis, omega):
        self._set(model=model, basis=basis, omega=jnp.asarray(omega, dtype=float))

    @property
    def n_unknowns(self) -> int:
        return self.basis.n_coef

    def scaled(self, lam) -> Model:
        return self.model.replace(force=lam * self.model.force, force_sin=lam * self.model.force_sin)

    def residual(self, z, lam, ref):
        return hb_residual(self.scaled(lam), self.basis, z, self.omega)

    def split(self, z, lam):
        return z, self.omega, self.scaled(lam)

    def model_at(self, lam) -> Model:
        return self.scaled(lam)

    def omega_of(self, y):
        xp = np if isinstance(y, np.ndarray) else jnp
        return xp.broadcast_to(xp.asarray(self.omega, dtype=float), y.shape[:-1])


def homotopy(model: Model, basis: HarmonicBasis, omega: float, *, max_points: int = 400):
    """The solution at ω reached from the small-force stuck linear response by continuation in the force scale:
    ``(X or None, folds_in_force, status)``."""
    s0 = HOMOTOPY_START
    X0 = np.asarray(linear_response(model.replace(force=s0 * model.force, force_sin=s0 * model.force_sin),
                                    basis, omega))
    problem = ForceHomotopy(model, basis, omega)
    br = continue_branch(problem, np.append(X0, s0), (s0, 1.0), events=(Fold(),), max_points=max_points,
                         warn=False, where="force homotopy")
    done = br.status == RESULTS.REACHED_BOUND and br.n_points and abs(br.param[-1] - 1.0) < 1e-12
    return (np.asarray(br.X[-1]) if done else None), len(br.folds()), br.status


def start_point(model: Model, basis: HarmonicBasis, omega: float, solver=None, *, first=None):
    """A converged forced solution at ω by the chain of the module notes: ``(X, info)`` with ``info["method"]``
    (and ``folds_in_force`` after a homotopy), or ``(None, info)`` when every way failed. ``first``: the
    methods already tried (skipped)."""
    solver = solver or Newton()
    tried = set(first or ())
    problem = ForcedFRF(model, basis)
    for method, stuck in (("stuck linear", True), ("free linear", False)):
        if method in tried or (method == "free linear" and not model.elements):
            continue
        z0 = linear_response(model, basis, omega, stuck=stuck)
        res = solve_compiled(problem, z0, jnp.asarray(omega, dtype=float), solver)
        if int(res.status) == RESULTS.CONVERGED:
            return np.asarray(res.y), {"method": method, "omega": float(omega)}
    X, folds, status = homotopy(model, basis, omega)
    info = {"method": "force homotopy", "omega": float(omega), "folds_in_force": folds,
            "homotopy_status": status.name}
    if X is not None:
        res = solve_compiled(problem, jnp.asarray(X), jnp.asarray(omega, dtype=float), solver)
        if int(res.status) == RESULTS.CONVERGED:
            return np.asarray(res.y), info
    return None, info
