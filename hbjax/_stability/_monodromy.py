r"""Monodromy matrices: of the HB orbit (a fast Floquet method), of the time-domain equations, of period maps.

First-order form of ``M ẍ + C ẋ + K x + f_nl(x, ẋ, ωt) = f_c cos ωt + f_s sin ωt`` with state ``u = [x, v]``
(:func:`hbjax.timeint.smooth.vector_field`, the one vector field of the package). Its variational
equation along a T-periodic orbit ``u*(t)`` is

.. math::  \dot\Phi = A(t)\,\Phi,\qquad A(t) = \begin{bmatrix} 0 & I \\ -M^{-1}(K + \partial_x f_{nl})
           & -M^{-1}(C + \partial_{\dot x} f_{nl}) \end{bmatrix}_{u^*(t)},\qquad \Phi(0) = I,

and the eigenvalues of ``Φ(T)`` are the Floquet multipliers.

- :class:`Monodromy` (a Floquet method for :func:`hbjax.stability`, beside :class:`hbjax.Hill`): ``A(t)``
  is sampled on the HB orbit itself (coefficients → ``x*(t), ẋ*(t)``, the elements' Jacobians by
  autodiff of their time-domain force laws) and ``Φ(T)`` is the product of the exponentials of the
  fourth-order Magnus expansion on ``N`` equal steps (two Gauss points per step:
  ``Ω_k = h/2 (A_1 + A_2) + (√3/12) h² [A_2, A_1]``; Iserles & Nørsett, *On the solution of linear
  differential equations in Lie groups*, Phil. Trans. R. Soc. A 357 (1999)); global error O(h⁴). All
  exponentials of a point are computed together and multiplied by a log-depth product, so one point
  costs a few batched 2n×2n operations instead of Hill's eigenproblem of size 2n(2H+1). Smooth
  elements only (a time-domain force law); it needs no eigenvalue sorting, and it is exact for the HB
  orbit up to the integration error, so it also shows Hill's truncation error.
- :func:`monodromy`: the time-domain check of one :class:`hbjax.Solution`: the nonlinear equations and
  their variational equations integrated by diffrax from the HB initial condition
  (:func:`hbjax.timeint.smooth.monodromy`), with the periodicity defect ``‖u(T) − u(0)‖∞``.
- :func:`fd_monodromy`: central differences of any (possibly non-smooth) period map, e.g.
  :func:`hbjax.timeint.newmark.newmark_period_map` for friction.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import jax
import jax.numpy as jnp
import numpy as np

from .._pytree import Pytree
from ..elements.base import RelativeElement
from ..model import Model
from ._base import AbstractFloquetMethod, Floquet

__all__ = ["Monodromy", "MonodromyResult", "monodromy", "fd_monodromy", "multipliers_of", "initial_state",
           "orbit_monodromy"]

_G = 0.5 * np.sqrt(3.0) / 3.0  # Gauss points of a step: 1/2 ∓ √3/6


class MonodromyResult(Pytree):
    """``Phi`` (2n, 2n) monodromy matrix, ``multipliers`` (eigenvalues, by decreasing |μ|; for an
    autonomous orbit the one closest to 1 is removed), ``defect`` ‖u(T) − u(0)‖∞, ``period`` T."""

    _data = ("Phi", "multipliers", "defect", "period")


def _check_smooth(model: Model):
    for i, e in enumerate(model.elements):
        if e.hysteretic:
            raise ValueError(f"model.elements[{i}] ({type(e).__name__}) is hysteretic (no time-domain force law): "
                             "use hb.Hill, or fd_monodromy with newmark_period_map")


def multipliers_of(Phi, autonomous: bool = False):
    """Eigenvalues of Φ by decreasing |μ| (for an autonomous orbit without the one closest to 1)."""
    mu = jnp.linalg.eigvals(Phi)
    mu = mu[jnp.argsort(-jnp.abs(mu), stable=True)]
    if autonomous:
        drop = jnp.argmin(jnp.abs(mu - 1.0))
        keep = jnp.argsort(jnp.where(jnp.arange(mu.shape[0]) == drop, 1, 0), stable=True)[:-1]
        mu = mu[keep]
    return mu


def initial_state(basis, X, omega):
    """``[x(0), ẋ(0)]`` of the HB solution X (coefficient vector) at frequency ω."""
    Xm = basis.as_matrix(jnp.asarray(X))
    e0 = jnp.asarray(basis.synthesis(np.zeros(1)))[0]
    D = jnp.asarray(basis.D)
    return jnp.concatenate([e0 @ Xm, omega * (e0 @ (D @ Xm))])


def _element_jacobians(e, x, v, theta):
    """(∂f/∂x, ∂f/∂v) (m, n, n) of one element at m samples: for a force ``f(u, u̇, θ)·w`` along ``u = w·x`` the
    outer products ``f_u w wᵀ``, ``f_u̇ w wᵀ`` from scalar derivatives; otherwise forward mode per sample."""
    w = getattr(e, "w", None)
    if isinstance(e, RelativeElement) and w is not None and jnp.ndim(w) == 1:
        def f(u, ud, th):
            return e.scalar_force(u[None], ud[None], th[None])[0]

        fu, fv = jax.vmap(jax.grad(f, argnums=(0, 1)))(x @ w, v @ w, theta)
        ww = jnp.outer(w, w)
        return fu[:, None, None] * ww, fv[:, None, None] * ww

    def force(x, v, th):
        return e.time_force(x[None], v[None], jnp.atleast_1d(th))[0]

    return jax.vmap(jax.jacfwd(force, argnums=(0, 1)))(x, v, theta)


def _system_matrices(model: Model, x, v, theta):
    """A(t) (m, 2n, 2n) at the states (x, v) (m, n) and angles θ = ωt (m,)."""
    n = model.n_dof
    Kt = jnp.broadcast_to(model.K, (x.shape[0], n, n))
    Ct = jnp.broadcast_to(model.C, (x.shape[0], n, n))
    for e in model.elements:
        dK, dC = _element_jacobians(e, x, v, theta)
        Kt, Ct = Kt + dK, Ct + dC
    Minv = jnp.linalg.inv(model.M)
    lower = -jnp.concatenate([jnp.einsum("ij,kjl->kil", Minv, Kt), jnp.einsum("ij,kjl->kil", Minv, Ct)], axis=-1)
    upper = jnp.broadcast_to(jnp.concatenate([jnp.zeros((n, n)), jnp.eye(n)], axis=-1), lower.shape)
    return jnp.concatenate([upper, lower], axis=-2)


def _mm(A, B):
    """Batched product of small matrices as one elementwise fusion (faster than dot_general at 2n ≤ 8 or so)."""
    return jnp.sum(A[..., :, :, None] * B[..., None, :, :], axis=-2)


def _expm_batch(Om):
    """exp of a batch of small matrices (k, m, m): degree-10 Taylor series (Horner) after scaling all by one power
    of two so that every 1-norm is at most 1/4 (truncation error below 1e-14 relative), then squared back."""
    norm = jnp.max(jnp.sum(jnp.abs(Om), axis=-2))
    s = jnp.maximum(0, jnp.ceil(jnp.log2(jnp.maximum(norm, 1e-300) / 0.25))).astype(int)
    Om = Om / (2.0 ** s)
    eye = jnp.broadcast_to(jnp.eye(Om.shape[-1]), Om.shape)
    E = eye
    for j in range(10, 0, -1):
        E = eye + _mm(Om, E) / j
    return jax.lax.fori_loop(0, s, lambda _, P: _mm(P, P), E)


def _product(mats):
    """``mats[N-1] @ ... @ mats[0]`` by a log-depth pairwise product (N a power of two)."""
    while mats.shape[0] > 1:
        mats = _mm(mats[1::2], mats[0::2])
    return mats[0]


def orbit_monodromy(model: Model, basis, X, omega, n_steps: int):
    """Φ(T) of the variational equation along the HB orbit X at ω (module notes), ``n_steps`` a power of two."""
    T = 2.0 * jnp.pi / omega
    h = T / n_steps
    t = h * (jnp.arange(n_steps)[:, None] + jnp.asarray([0.5 - _G, 0.5 + _G])[None, :])  # (N, 2)
    theta = omega * t.reshape(-1)
    Xm = basis.as_matrix(X)
    E = basis.synthesis(theta)
    x = E @ Xm
    v = omega * (E @ (jnp.asarray(basis.D) @ Xm))
    m = 2 * model.n_dof
    A = _system_matrices(model, x, v, theta).reshape(n_steps, 2, m, m)
    A1, A2 = A[:, 0], A[:, 1]
    comm = _mm(A2, A1) - _mm(A1, A2)
    Omega = 0.5 * h * (A1 + A2) + (np.sqrt(3.0) / 12.0) * h * h * comm
    return _product(_expm_batch(Omega))


@dataclass(frozen=True)
class Monodromy(AbstractFloquetMethod):
    """Floquet method: multipliers from the monodromy matrix of the HB orbit (module notes).

    ``steps_per_period``: Magnus steps (rounded up to a power of two; None: ``8·(p−1)·H_max`` for
    polynomial forces of degree p, ``16·H_max`` otherwise, at least 128); ``tol``: the margin of the
    stability test ``|μ| > 1 + tol``. Smooth elements only."""

    steps_per_period: int | None = None
    tol: float = 1e-6

    def __post_init__(self):
        if self.steps_per_period is not None and not (isinstance(self.steps_per_period, int)
                                                       and self.steps_per_period >= 2):
            raise ValueError(f"steps_per_period: must be an integer >= 2, got {self.steps_per_period!r}")
        self.check_tol()

    def n_steps(self, model: Model, basis) -> int:
        if self.steps_per_period is not None:
            n = self.steps_per_period
        else:
            degree = model.degree
            n = 8 * max(degree - 1, 1) * basis.h_max if degree is not None else 16 * basis.h_max
        return int(max(128 if self.steps_per_period is None else 2, 1 << (int(n) - 1).bit_length()))

    def check(self, problem) -> None:
        _check_smooth(problem.model)

    def floquet_point(self, problem, y) -> Floquet:
        X, omega, model = problem.split(y[:-1], y[-1])
        Phi = orbit_monodromy(model, problem.basis, X, omega, self.n_steps(problem.model, problem.basis))
        return self.from_multipliers(multipliers_of(Phi, problem.autonomous), omega)


def monodromy(solution, *, n_steps: int | None = None, method: str | None = None, rtol: float = 1e-12,
              atol: float = 1e-12) -> MonodromyResult:
    """Monodromy matrix of an HB :class:`hbjax.Solution` from the time-domain equations of motion.

    The nonlinear equations and their variational equations are integrated over one period from the HB
    initial condition with diffrax's Dopri8, adaptive (tolerances ``rtol``, ``atol``) or on ``n_steps``
    equal steps; ``defect`` ‖u(T) − u(0)‖∞ checks the HB solution itself. ``method`` ("rk4", "dopri8") is
    accepted for existing callers: "rk4" means the equal steps. Smooth systems only; for friction use
    :func:`fd_monodromy`.
    """
    from ..timeint import smooth

    if method not in (None, "rk4", "dopri8"):
        raise ValueError(f"method: must be 'rk4' (equal steps) or 'dopri8' (adaptive), got {method!r}")
    model = solution.model
    _check_smooth(model)
    if method == "rk4" and n_steps is None:
        n_steps = 2000
    if n_steps is not None and int(n_steps) < 1:
        raise ValueError(f"n_steps: must be >= 1, got {n_steps}")
    omega = jnp.asarray(solution.omega, dtype=float)
    T = 2 * jnp.pi / omega
    u0 = initial_state(solution.basis, solution.X, omega)
    n = model.n_dof
    steps = None if (method == "dopri8" or n_steps is None) else int(n_steps)
    Phi = smooth.monodromy(model, u0[:n], u0[n:], float(T), omega=omega, rtol=rtol, atol=atol, n_steps=steps)[0]
    uT, _ = smooth.flow(model, u0[:n], u0[n:], (0.0, float(T)), omega=omega, rtol=rtol, atol=atol, n_steps=steps)
    mu = multipliers_of(Phi, bool(model.autonomous))
    return MonodromyResult(Phi=Phi, multipliers=mu, defect=jnp.max(jnp.abs(uT[0] - u0)), period=T)


def fd_monodromy(period_map: Callable, u0, *, eps: float = 1e-6, autonomous: bool = False) -> MonodromyResult:
    """Monodromy of a (possibly non-smooth) period map ``P: u0 ↦ u(T)`` by central differences.

    ``period_map`` takes and returns a state vector (e.g. displacement, velocity and slider states
    of a Newmark integrator); ``eps`` is the absolute perturbation (error O(ε²) for a smooth map,
    O(ε) where a perturbation moves a stick/slip transition across a time step).
    """
    u0 = jnp.asarray(u0, dtype=float)
    m = u0.shape[0]
    E = eps * jnp.eye(m)
    plus = jnp.stack([jnp.asarray(period_map(u0 + E[j])) for j in range(m)], axis=1)
    minus = jnp.stack([jnp.asarray(period_map(u0 - E[j])) for j in range(m)], axis=1)
    Phi = (plus - minus) / (2 * eps)
    uT = jnp.asarray(period_map(u0))
    return MonodromyResult(Phi=Phi, multipliers=multipliers_of(Phi, autonomous), defect=jnp.max(jnp.abs(uT - u0)),
                           period=jnp.asarray(jnp.nan))
