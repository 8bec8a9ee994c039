r"""Shooting problems: periodic orbits as fixed points of the period map, for Newton and the continuation.

A periodic orbit of period T is a start state :math:`z_0` that the flow returns after T,
:math:`\varphi_T(z_0) = z_0` (Keller 1968; in nonlinear vibration, e.g. Peeters et al. 2009 and NLvib's
``shooting_residual``, Krack & Gross 2019, §3.1). The unknowns are the state at t = 0 (the forcing's phase 0):
``z = [x, v]`` for a smooth model (:mod:`hbjax._shooting._smooth`), ``z = [x, v, y]`` with the slider positions
of the Jenkins contacts for a friction model (:mod:`hbjax._shooting._friction`). The problem types follow the
interface of :mod:`hbjax._problem`, so :func:`hbjax.continue_branch` continues them as it does HB problems:

- :class:`ShootingForced`: a forced orbit, ``T = 2π/ω``; λ = ω (``param="omega"``, an FRF) or a model
  parameter at a fixed ω; ``R(z) = φ_T(z) − z`` (for a friction contact its slider equation of
  :mod:`hbjax._shooting._friction`);
- :class:`ShootingAutonomous`: a self-excited orbit, unknowns ``[z, ω]`` and the phase condition
  :math:`f(z_{ref})\cdot(z - z_{ref}) = 0` (the Poincaré section through the previous point, normal to its
  flow, over the displacements and velocities); λ = a model parameter or none.

The Jacobian of ``φ_T`` with respect to ``z`` is the monodromy matrix, so the Floquet multipliers come with
the Newton matrix (:class:`ShootingFloquet`, the default Floquet method of these problems in
:func:`hbjax.stability`); for a friction contact the slider rows add a multiplier 0 per contact that slips
(it forgets its start) and 1 per contact stuck all period, which are removed as in :class:`hbjax.Saltation`.
"""

from __future__ import annotations

from dataclasses import dataclass

import jax
import jax.numpy as jnp
import numpy as np

from .._problem import AbstractProblem
from ..model import Model
from ._friction import FrictionRun, check_friction_model, contacts_of
from ._smooth import SOLVERS, check_smooth_model, smooth_run

__all__ = ["Integrator", "AbstractShooting", "ShootingForced", "ShootingAutonomous", "ShootingFloquet"]


@dataclass(frozen=True)
class Integrator:
    """How the period map is integrated (static: changing it recompiles).

    ``steps_per_period``: equal steps over one period (default: 256 for a smooth model, Dormand–Prince 8(7);
    2048 for friction, RK4 with located stick/slip events); ``solver``: the diffrax solver of a smooth model
    (``"dopri8"``, ``"dopri5"``, ``"tsit5"``); ``max_events``: stick/slip events located per step (friction).
    """

    steps_per_period: int | None = None
    solver: str = "dopri8"
    max_events: int = 3

    def __post_init__(self):
        n = self.steps_per_period
        if n is not None and not (isinstance(n, (int, np.integer)) and n >= 4):
            raise ValueError(f"steps_per_period: must be None or an integer >= 4, got {n!r}")
        if self.solver not in SOLVERS:
            raise ValueError(f"solver: choose one of {sorted(SOLVERS)}, got {self.solver!r}")
        if not (isinstance(self.max_events, (int, np.integer)) and self.max_events >= 1):
            raise ValueError(f"max_events: must be an integer >= 1, got {self.max_events!r}")

    def steps(self, friction: bool) -> int:
        return int(self.steps_per_period or (2048 if friction else 256))


def _n_contacts(model: Model) -> int:
    arrays, _ = contacts_of(model)
    return 0 if arrays is None else int(arrays[0].shape[0])


class AbstractShooting(AbstractProblem):
    """What the shooting problems share: the state layout and one period of the flow."""

    basis = None

    def _setup(self, model: Model, integrator: Integrator | None):
        integrator = integrator or Integrator()
        if not isinstance(integrator, Integrator):
            raise ValueError(f"integrator: expected hb.ShootingIntegrator, got {type(integrator).__name__}")
        m = _n_contacts(model)
        (check_friction_model if m else check_smooth_model)(model)
        return integrator, m

    @property
    def n_dof(self) -> int:
        return self.model.n_dof

    @property
    def n_state(self) -> int:
        """Length of the state z: 2n, plus one slider per friction contact."""
        return 2 * self.model.n_dof + self.n_contacts

    @property
    def friction(self) -> bool:
        return self.n_contacts > 0

    def period(self, z, model: Model, omega, save: bool = False):
        """One period from the state z: ``(end state, slider residual, slipped, overflow, samples)``."""
        T = 2.0 * jnp.pi / omega
        if self.friction:
            out = FrictionRun(model, omega, T, self.integrator.steps(True), self.integrator.max_events).run(z, save)
            return out.end, out.slider_residual, out.slipped, out.overflow, out.samples
        end, samples = smooth_run(model, z, omega, T, self.integrator.steps(False), self.integrator.solver, save)
        if save:
            n = model.n_dof
            samples = (samples[:, :n], samples[:, n:])
        empty = jnp.zeros(0)
        return end, empty, empty.astype(bool), jnp.asarray(False), samples

    def state_residual(self, z, model: Model, omega):
        """``φ_T(z) − z`` (displacements and velocities) and the slider equations."""
        end, r_y, _, overflow, _ = self.period(z, model, omega)
        n2 = 2 * model.n_dof
        r = jnp.concatenate([end[:n2] - z[:n2], r_y])
        return jnp.where(overflow, jnp.nan, r)

    def X_of(self, y):
        return y[..., : self.n_state]

    @property
    def default_floquet_method(self):
        return ShootingFloquet()


class ShootingForced(AbstractShooting):
    """A forced orbit by shooting: unknowns ``z`` (module notes), T = 2π/ω; λ = ω (``param="omega"``) or the
    model parameter ``param`` at the fixed frequency ``omega``."""

    _data = ("model", "omega")
    _static = ("integrator", "param", "n_contacts")

    def __init__(self, model: Model, integrator: Integrator | None = None, param: str = "omega", omega=None):
        if model.autonomous:
            raise ValueError("model: ShootingForced needs a forced model; use ShootingAutonomous")
        if param != "omega":
            if param not in model.params:
                raise ValueError(f"param: {param!r} is not a parameter of this model; choose one of "
                                 f"{sorted(model.params)}")
            if omega is None:
                raise ValueError("omega: continuing a forced orbit in a model parameter needs the frequency")
        integrator, m = self._setup(model, integrator)
        self._set(model=model, integrator=integrator, param=param, n_contacts=m,
                  omega=None if omega is None else jnp.asarray(omega, dtype=float))

    @property
    def n_unknowns(self) -> int:
        return self.n_state

    def _at(self, lam):
        if self.param == "omega":
            return self.model, lam
        return self.model_at(lam), self.omega

    def residual(self, z, lam, ref):
        model, omega = self._at(lam)
        return self.state_residual(z, model, omega)

    def split(self, z, lam):
        model, omega = self._at(lam)
        return z, omega, model

    def omega_of(self, y):
        if self.param == "omega":
            return y[..., -1]
        xp = np if isinstance(y, np.ndarray) else jnp
        return xp.broadcast_to(xp.asarray(self.omega, dtype=float), y.shape[:-1])


class ShootingAutonomous(AbstractShooting):
    """A self-excited orbit by shooting: unknowns ``[z, ω]`` with the phase condition of the module notes;
    λ = the model parameter ``param`` (None: no continuation parameter, a single :func:`hbjax.shooting`)."""

    _data = ("model",)
    _static = ("integrator", "param", "n_contacts")
    autonomous = True

    def __init__(self, model: Model, integrator: Integrator | None = None, param: str | None = None):
        if param is not None and param not in model.params:
            raise ValueError(f"param: {param!r} is not a parameter of this model; choose one of {sorted(model.params)}")
        integrator, m = self._setup(model, integrator)
        self._set(model=model, integrator=integrator, param=param, n_contacts=m)

    @property
    def n_unknowns(self) -> int:
        return self.n_state + 1

    @property
    def scale_groups(self) -> np.ndarray:
        return np.concatenate([np.zeros(self.n_state), [1]]).astype(np.int32)

    def _model(self, lam):
        return self.model if self.param is None else self.model_at(lam)

    def residual(self, z, lam, ref):
        model = self._model(lam)
        u, omega = z[:-1], z[-1]
        n = model.n_dof
        from ..timeint.smooth import vector_field

        if self.friction:   # the flow of (x, v) with the contacts in their start modes
            run = FrictionRun(model, omega, 2 * jnp.pi / omega, 1)
            x, v, y = ref[:n], ref[n:2 * n], ref[2 * n:-1]
            mode, ys = run.start(x, v, y)
            f = jnp.concatenate(run.rhs(0.0, x, v, mode, ys))
        else:
            f = vector_field(model, omega)(0.0, ref[:-1], None)
        phase = jnp.dot(f, u[:2 * n] - ref[:2 * n])
        return jnp.concatenate([self.state_residual(u, model, omega), phase[None]])

    def split(self, z, lam):
        return z[:-1], z[-1], self._model(lam)

    def omega_of(self, y):
        return y[..., -2]


@dataclass(frozen=True)
class ShootingFloquet:
    """Floquet method of the shooting problems: the eigenvalues of the period map's Jacobian (module notes);
    ``tol``: the margin of the stability test ``|μ| > 1 + tol``."""

    tol: float = 1e-6

    def __post_init__(self):
        if not (isinstance(self.tol, (int, float)) and np.isfinite(self.tol) and self.tol >= 0):
            raise ValueError(f"tol: must be a finite number >= 0, got {self.tol!r}")

    def check(self, problem) -> None:
        if not isinstance(problem, AbstractShooting):
            raise ValueError("method: hb.ShootingFloquet applies to shooting problems (hb.ShootingForced, "
                             "hb.ShootingAutonomous); HB branches use hb.Hill, hb.Monodromy or hb.Saltation")

    def floquet_point(self, problem, y):
        from .._stability import Floquet

        z, omega, model = problem.split(y[:-1], y[-1])
        Phi, slipped = monodromy_matrix(problem, z, model, omega)
        mu = principal_multipliers(Phi, slipped, problem.n_contacts, problem.autonomous)
        T = 2.0 * jnp.pi / omega
        n_unstable = jnp.sum(jnp.abs(mu) > 1.0 + self.tol)
        return Floquet(exponents=jnp.log(mu.astype(complex)) / T, multipliers=mu, n_unstable=n_unstable,
                       stable=n_unstable == 0, centroid=jnp.zeros(mu.shape[0]), period=T)


def monodromy_matrix(problem: AbstractShooting, z, model: Model, omega):
    """``(Φ, slipped)``: the Jacobian of the period map at the state z, and which contacts slipped."""
    def end(u):
        e, _, slipped, _, _ = problem.period(u, model, omega)
        return e, slipped

    Phi, slipped = jax.jacfwd(end, has_aux=True)(z)
    return Phi, slipped


def principal_multipliers(Phi, slipped, n_contacts: int, autonomous: bool):
    """Eigenvalues of Φ by decreasing |μ| without the slider multipliers (0 for a contact that slipped, 1 for
    one stuck all period) and, for an autonomous orbit, the trivial one nearest 1."""
    mu = jnp.linalg.eigvals(Phi)
    mu = mu[jnp.argsort(-jnp.abs(mu), stable=True)]
    N = mu.shape[0]
    keep = jnp.ones(N, dtype=bool)
    targets = [jnp.where(slipped[i], 0.0, 1.0) for i in range(n_contacts)] + ([1.0] if autonomous else [])
    for tgt in targets:
        d = jnp.where(keep, jnp.abs(mu - tgt), jnp.inf)
        keep = keep.at[jnp.argmin(d)].set(False)
    return mu[jnp.argsort(~keep, stable=True)[: N - len(targets)]]
