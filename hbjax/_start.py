r"""Default starts that know the contact: the stuck linear response, and what to do when Newton fails from it.

**The elements' tangent at rest.** An element that declares its small-amplitude tangent
(:meth:`hbjax.elements.base.Element.stuck_tangent`: a stuck friction contact, a closed contact, a spring's
linear part) contributes that ``(K_e, C_e)``; the others contribute the Jacobian of their first-harmonic
Fourier force at a tiny motion ``ε d cos θ`` (ω = 1; ``K_e = ∂f_{c1}/∂c_1``, ``C_e = −∂f_{s1}/∂c_1``), which is
the same thing where the force is smooth at rest. :func:`linear_response` is the exact linear forced response
of ``(M, C + C_e, K + K_e)``: the **stuck linear response**, the default guess of :func:`hbjax.solve` and the
start of :func:`hbjax.frf` (a friction damper that sticks at the start frequency is then started stuck,
not free: with k_d = 20 on a K of 2 the free guess is far from the orbit).

**When Newton fails from it** (:func:`start_point`), in this order:

1. the **free** linear response (elements dropped: a contact that is open, or slipping, at the start);
2. a **homotopy in the forcing amplitude** (:class:`ForceHomotopy`): the same frequency, the forcing scaled by
   s, continued by :func:`hbjax.continue_branch` from s = 10⁻³ (where the stuck linear response is accurate)
   to s = 1. Inside a resonance region (several solutions at the start frequency) the homotopy branch folds
   in s, and its end is the solution it connects to the small-force one; the folds are counted
   (``folds_in_force``) and reported, since they mean other solutions at that frequency.

:func:`hbjax.frf` records which start it used in ``Branch.info["start"]`` (``method``: ``"stuck linear"``,
``"free linear"``, ``"force homotopy"``, ``"solution"``; after a homotopy ``folds_in_force``: two or more mean several solutions at the start frequency, and the start is the one connected to the small-force response).
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np

from ._problem import AbstractProblem
from ._residual import hb_residual, make_basis, nonlinear_force
from .elements.base import Element
from .fourier import HarmonicBasis
from .model import Model

__all__ = ["declares_tangent", "linearised", "element_tangent", "linear_response", "ForceHomotopy", "start_point",
           "HOMOTOPY_START"]

HOMOTOPY_START = 1e-3  # the force scale where the homotopy starts from the stuck linear response


def declares_tangent(element: Element) -> bool:
    """Whether the element declares its stuck tangent (overrides :meth:`Element.stuck_tangent`)."""
    return type(element).stuck_tangent is not Element.stuck_tangent


def linearised(model: Model, elements, eps: float = 1e-9, basis: HarmonicBasis | None = None):
    """``(K_e, C_e)`` of ``elements`` from their first-harmonic force at the tiny motion ``ε d cos θ`` (ω = 1;
    ``K_e = ∂f_{c1}/∂c_1``, ``C_e = −∂f_{s1}/∂c_1``), on ``basis`` (default: one harmonic)."""
    n = model.n_dof
    if not elements:
        return jnp.zeros((n, n)), jnp.zeros((n, n))
    sub = model.replace(elements=tuple(elements))
    basis = basis or make_basis(sub, 1)
    c, s = basis.cos_row(1), basis.sin_row(1)
    D = jnp.asarray(basis.D)
    d = jnp.linspace(1.0, 2.0, n)

    def f1(v):
        Xm = jnp.zeros((basis.n_rows, n)).at[c].set(v)
        F = nonlinear_force(sub, basis, Xm, D @ Xm, 1.0)
        return F[c], F[s]

    Jc, Js = jax.jacfwd(f1)(eps * d)
    return Jc, -Js


def element_tangent(model: Model):
    """``(K_e, C_e)``: the elements' tangent stiffness and damping at rest (module notes), two (n, n) arrays."""
    n = model.n_dof
    K = jnp.zeros((n, n))
    C = jnp.zeros((n, n))
    for e in model.elements:
        if declares_tangent(e):
            Ke, Ce = e.stuck_tangent(n)
            K, C = K + Ke, C + Ce
    Ku, Cu = linearised(model, [e for e in model.elements if not declares_tangent(e)])
    return K + Ku, C + Cu


def linear_response(model: Model, basis: HarmonicBasis, omega, stuck: bool = True):
    """The exact linear forced response at ω of ``M, C + C_e, K + K_e`` (``stuck``) or of ``M, C, K``
    (:func:`hbjax._solve.linear_guess` of the model with the elements' tangent added); traceable."""
    from ._solve import linear_guess

    if stuck and model.elements:
        Ke, Ce = element_tangent(model)
        model = model.replace(K=model.K + Ke, C=model.C + Ce)
    return linear_guess(model, basis, omega)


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
    from ._continuation import continue_branch
    from ._continuation import Fold

    s0 = HOMOTOPY_START
    X0 = np.asarray(linear_response(model.replace(force=s0 * model.force, force_sin=s0 * model.force_sin),
                                    basis, omega))
    problem = ForceHomotopy(model, basis, omega)
    br = continue_branch(problem, np.append(X0, s0), (s0, 1.0), events=(Fold(),), max_points=max_points,
                         warn=False, where="force homotopy")
    from ._results import RESULTS

    done = br.status == RESULTS.REACHED_BOUND and br.n_points and abs(br.param[-1] - 1.0) < 1e-12
    return (np.asarray(br.X[-1]) if done else None), len(br.folds()), br.status


def start_point(model: Model, basis: HarmonicBasis, omega: float, solver=None, *, first=None):
    """A converged forced solution at ω by the chain of the module notes: ``(X, info)`` with ``info["method"]``
    (and ``folds_in_force`` after a homotopy), or ``(None, info)`` when every way failed. ``first``: the
    methods already tried (skipped)."""
    from ._newton import Newton
    from ._problem import ForcedFRF
    from ._results import RESULTS
    from ._solve import _solve_compiled

    solver = solver or Newton()
    tried = set(first or ())
    problem = ForcedFRF(model, basis)
    for method, stuck in (("stuck linear", True), ("free linear", False)):
        if method in tried or (method == "free linear" and not model.elements):
            continue
        z0 = linear_response(model, basis, omega, stuck=stuck)
        res = _solve_compiled(problem, z0, jnp.asarray(omega, dtype=float), solver)
        if int(res.status) == RESULTS.CONVERGED:
            return np.asarray(res.y), {"method": method, "omega": float(omega)}
    X, folds, status = homotopy(model, basis, omega)
    info = {"method": "force homotopy", "omega": float(omega), "folds_in_force": folds,
            "homotopy_status": status.name}
    if X is not None:
        res = _solve_compiled(problem, jnp.asarray(X), jnp.asarray(omega, dtype=float), solver)
        if int(res.status) == RESULTS.CONVERGED:
            return np.asarray(res.y), info
    return None, info
