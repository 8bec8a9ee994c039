r"""Problem types: what Newton and the continuation solve, ``R(z, λ; ref) = 0``.

A problem holds a model, a harmonic basis and the meaning of the continuation parameter λ. Its
unknowns are ``y = [z, λ]`` (``z`` has ``n_unknowns`` entries, as many as there are equations);
``ref`` is the previous point's ``z`` (the autonomous phase condition and the fold system's
normalisation refer to it). Every problem gives:

- ``residual(z, lam, ref)``: the ``n_unknowns`` equations;
- ``split(z, lam) -> (X, ω, model)``: the HB solution a point represents;
- ``omega_of(y)``, ``X_of(y)``: the same on arrays of points (leading axes allowed, NumPy or JAX);
- ``scale_groups``: which unknowns share an automatic scale in the continuation's arclength
  (0: the HB coefficients X; other groups: ω of an autonomous orbit, the fold system's null vector);
- optionally ``value_and_jacobian(z, lam, ref) -> (R, ∂R/∂z, ∂R/∂λ)``: the Jacobian formed by the problem
  itself (:mod:`hbjax._structure`), which :meth:`~AbstractProblem.bordered` hands to Newton instead of forward
  mode over every unknown.

The types:

- :class:`ForcedFRF`: forced response, λ = ω, ``z = X``;
- :class:`ForcedInParam`: forced response at a fixed ω, λ = a model parameter, ``z = X``;
- :class:`Autonomous`: self-excited orbit, λ = a model parameter (or none), ``z = [X, ω]`` with the
  integral phase condition :math:`\langle D X_{ref}, X - X_{ref}\rangle = 0` (no DOF is pinned, so it
  stays regular for localised states where some masses are at rest; cf. Doedel's AUTO).

The fold system of two-parameter continuation lives with it in :mod:`hbjax._continuation._codim2`.
"""

from __future__ import annotations

import jax.numpy as jnp
import numpy as np

from ._pytree import Pytree
from ._krylov import blocks_of
from ._residual import hb_residual, phase_condition
from .fourier import HarmonicBasis
from .model import Model

__all__ = ["AbstractProblem", "ForcedFRF", "ForcedInParam", "Autonomous", "problem_for"]


class AbstractProblem(Pytree):
    """Interface shared by all problem types (see the module docstring). ``param``: name of λ."""

    autonomous: bool = False

    @property
    def n_unknowns(self) -> int:
        raise NotImplementedError

    @property
    def scale_groups(self) -> np.ndarray:
        return np.zeros(self.n_unknowns, dtype=np.int32)

    def residual(self, z, lam, ref):
        raise NotImplementedError

    def split(self, z, lam):
        raise NotImplementedError

    def model_at(self, lam) -> Model:
        if self.param in (None, "omega"):
            return self.model
        return self.model.with_params(**{self.param: lam})

    def bordered(self, c, target, ref):
        """``y ↦ [R(y); cᵀ(y − target)]``: the residual closed by one linear constraint (the arclength
        hyperplane of a continuation step, λ fixed at a start or a bound, or a secant's normal plane), the
        square system of every corrector."""
        def F(v):
            return jnp.concatenate([self.residual(v[:-1], v[-1], ref), jnp.dot(c, v - target)[None]])

        vj = getattr(self, "value_and_jacobian", None)
        if vj is not None:   # a problem that forms its Jacobian itself (issue 29: structures); Newton reads it
            def value_and_jac(v):
                r, Jz, r_lam = vj(v[:-1], v[-1], ref)
                J = jnp.concatenate([jnp.concatenate([Jz, r_lam[:, None]], axis=1), c[None]], axis=0)
                return jnp.concatenate([r, jnp.dot(c, v - target)[None]]), J

            F.value_and_jac = value_and_jac
        F.harmonic_blocks = blocks_of(self, 1)        # Newton(linear_solver="gmres") calls it, only then
        return F

    def X_of(self, y):
        return y[..., : self.basis.n_coef]

    def omega_of(self, y):
        raise NotImplementedError

    def param_of(self, y):
        return y[..., -1]


def _check_param(model: Model, param: str):
    if param not in model.params:
        raise ValueError(f"param: {param!r} is not a parameter of this model; choose one of {sorted(model.params)}")


class ForcedFRF(AbstractProblem):
    """Forced response curve: unknowns ``X``, continuation parameter ω (excitation frequency)."""

    _data = ("model",)
    _static = ("basis",)
    param = "omega"

    def __init__(self, model: Model, basis: HarmonicBasis):
        self._set(model=model, basis=basis)

    @property
    def n_unknowns(self) -> int:
        return self.basis.n_coef

    def residual(self, z, lam, ref):
        return hb_residual(self.model, self.basis, z, lam)

    def split(self, z, lam):
        return z, lam, self.model

    def omega_of(self, y):
        return y[..., -1]


class ForcedInParam(AbstractProblem):
    """Forced response at the fixed frequency ``omega``, continued in the model parameter ``param``."""

    _data = ("model", "omega")
    _static = ("basis", "param")

    def __init__(self, model: Model, basis: HarmonicBasis, param: str, omega):
        _check_param(model, param)
        self._set(model=model, basis=basis, param=param, omega=jnp.asarray(omega, dtype=float))

    @property
    def n_unknowns(self) -> int:
        return self.basis.n_coef

    def residual(self, z, lam, ref):
        return hb_residual(self.model_at(lam), self.basis, z, self.omega)

    def split(self, z, lam):
        return z, self.omega, self.model_at(lam)

    def omega_of(self, y):
        xp = np if isinstance(y, np.ndarray) else jnp
        return xp.broadcast_to(xp.asarray(self.omega, dtype=float), y.shape[:-1])


class Autonomous(AbstractProblem):
    """Self-excited periodic orbit: unknowns ``[X, ω]`` plus the integral phase condition; λ = ``param``
    (None: no continuation parameter, as for a single :func:`hbjax.solve`)."""

    _data = ("model",)
    _static = ("basis", "param")
    autonomous = True

    def __init__(self, model: Model, basis: HarmonicBasis, param: str | None = None):
        if param is not None:
            _check_param(model, param)
        self._set(model=model, basis=basis, param=param)

    @property
    def n_unknowns(self) -> int:
        return self.basis.n_coef + 1

    @property
    def scale_groups(self) -> np.ndarray:
        return np.concatenate([np.zeros(self.basis.n_coef, dtype=np.int32), [1]]).astype(np.int32)

    def residual(self, z, lam, ref):
        X, omega = z[:-1], z[-1]
        R = hb_residual(self.model_at(lam), self.basis, X, omega)
        return jnp.concatenate([R, phase_condition(self.basis, X, ref[:-1])[None]])

    def split(self, z, lam):
        return z[:-1], z[-1], self.model_at(lam)

    def omega_of(self, y):
        return y[..., -2]


def problem_for(model: Model, basis: HarmonicBasis, param: str, omega=None) -> AbstractProblem:
    """The problem type for continuing ``model`` in ``param`` (``"omega"``: an FRF; a forced model in
    another parameter is held at ``omega``)."""
    if model.autonomous:
        if param == "omega":
            raise ValueError("param: an autonomous model has ω as an unknown; continue in one of its parameters")
        return Autonomous(model, basis, param)
    if param == "omega":
        return ForcedFRF(model, basis)
    return ForcedInParam(model, basis, param, omega)
