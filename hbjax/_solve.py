r"""``hb.solve``: one periodic solution by Newton (:mod:`hbjax._newton`), differentiable by the
implicit function theorem; the linear response as the default guess; the :class:`Solution` type; and
``harmonics="auto"`` (:func:`auto_harmonics`, the ladder of :mod:`hbjax._truncation` over single solutions).

Default starts that know the contact: the stuck linear response, and what to do when Newton fails from it.

**The elements' tangent at rest.** An element that declares its small-amplitude tangent
(:meth:`hbjax.elements.base.Element.stuck_tangent`: a stuck friction contact, a closed contact, a spring's
linear part) contributes that ``(K_e, C_e)``; the others contribute the Jacobian of their first-harmonic
Fourier force at a tiny motion ``ε d cos θ`` (ω = 1; ``K_e = ∂f_{c1}/∂c_1``, ``C_e = −∂f_{s1}/∂c_1``), which is
the same thing where the force is smooth at rest. :func:`linear_response` is the exact linear forced response
of ``(M, C + C_e, K + K_e)``: the **stuck linear response**, the default guess of :func:`hbjax.solve` and the
start of :func:`hbjax.frf` (a friction damper that sticks at the start frequency is then started stuck,
not free: with k_d = 20 on a K of 2 the free guess is far from the orbit).

**When Newton fails from it** (:func:`hbjax._continuation._start.start_point`, the chain of :func:`hbjax.frf`),
in this order:

1. the **free** linear response (elements dropped: a contact that is open, or slipping, at the start);
2. a **homotopy in the forcing amplitude** (:class:`hbjax._continuation._start.ForceHomotopy`): the same frequency, the forcing scaled by
   s, continued by :func:`hbjax.continue_branch` from s = 10⁻³ (where the stuck linear response is accurate)
   to s = 1. Inside a resonance region (several solutions at the start frequency) the homotopy branch folds
   in s, and its end is the solution it connects to the small-force one; the folds are counted
   (``folds_in_force``) and reported, since they mean other solutions at that frequency.

:func:`hbjax.frf` records which start it used in ``Branch.info["start"]`` (``method``: ``"stuck linear"``,
``"free linear"``, ``"force homotopy"``, ``"solution"``; after a homotopy ``folds_in_force``: two or more mean several solutions at the start frequency, and the start is the one connected to the small-force response). Where the whole chain fails at the start bound (an undamped system started on its
linear resonance: the linear response is singular), :func:`hbjax.frf` runs it at the far bound and continues back
from there (``info["start"]["bound"] = "far"``); ``info["start"]["provenance"]`` says in words which branch the
start lies on.
"""

from __future__ import annotations

from functools import partial

import jax
import jax.numpy as jnp
import numpy as np

from . import _validate
from ._jit import jit
from ._krylov import blocks_of
from ._newton import Newton, NewtonResult, implicit_root, newton
from ._problem import AbstractProblem, Autonomous, ForcedFRF
from ._pytree import Pytree, is_concrete
from ._residual import external_force, make_basis, nonlinear_force
from ._results import RESULTS, HBError, as_status, report
from .elements.base import Element
from ._truncation import AutoHarmonics, Truncated, TruncationError, check_tol, estimates, ladder_search, restrict_rows
from .fourier import HarmonicBasis, embed, max_abs
from .model import Model


# --- default guesses: the linear response with the elements' tangent at rest (the notes below) ---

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


@partial(jit, static_argnames=("basis",))
def linear_guess(model: Model, basis: HarmonicBasis, omega):
    """The linear forced response (elements dropped): exact FRF of ``M, C, K`` at ω."""
    D = jnp.asarray(basis.D)
    eye_r = jnp.eye(basis.n_rows)
    # vec(X K^T) = (I_r ⊗ K) vec(X) in harmonic-major (row-major over (rows, dofs)) layout
    A = jnp.kron(eye_r, model.K) + omega * jnp.kron(D, model.C) + omega**2 * jnp.kron(D @ D, model.M)
    F = basis.as_vector(external_force(model, basis))
    return jnp.linalg.solve(A, F)


def linear_response(model: Model, basis: HarmonicBasis, omega, stuck: bool = True):
    """The exact linear forced response at ω of ``M, C + C_e, K + K_e`` (``stuck``) or of ``M, C, K``
    (:func:`linear_guess` of the model with the elements' tangent added); traceable."""
    if stuck and model.elements:
        Ke, Ce = element_tangent(model)
        model = model.replace(K=model.K + Ke, C=model.C + Ce)
    return linear_guess(model, basis, omega)


def default_start(model: Model, basis: HarmonicBasis, omega):
    """The default guess of a forced solve: the stuck linear response (:func:`linear_response`: the
    linear response with the elements' tangent at rest). The fallbacks of
    :func:`hbjax._continuation._start.start_point` (the
    free response, a homotopy in the force) are :func:`hbjax.frf`'s: here the solver's settings and its failure
    report stay the caller's."""
    return linear_response(model, basis, omega)


class Solution(Pytree):
    """One periodic solution: ``X`` (n_coef,), ``omega``, ``status`` (:class:`hbjax.RESULTS`), ``iterations``."""

    _data = ("X", "omega", "status", "iterations", "residual_norm", "model")
    _static = ("basis",)

    def __init__(self, **fields):
        # a concrete status as its RESULTS member: print(sol.status) -> "CONVERGED: converged"
        super().__init__(**{**fields, **({"status": as_status(fields["status"])} if "status" in fields else {})})

    def harmonic_amplitude(self, dof: int = 0, h: int = 1):
        """sqrt(c_h² + s_h²) of DOF ``dof``."""
        return self.basis.harmonic_amplitude(self.X, dof, h)

    def amplitude(self, dof: int = 0):
        """max_t |x_dof(t)|."""
        return max_abs(self.basis, self.basis.as_matrix(self.X)[:, dof])

    def time_series(self, n: int = 256):
        """(t, x) over one period: t (n,), x (n, n_dof)."""
        theta = np.linspace(0, 2 * np.pi, n)
        x = self.basis.synthesis(theta) @ np.asarray(self.basis.as_matrix(self.X))
        return theta / float(self.omega), x

    @property
    def converged(self):
        return self.status == RESULTS.CONVERGED

    @property
    def problem(self) -> AbstractProblem:
        """The problem this solution solves: :class:`hbjax.Autonomous` or :class:`hbjax.ForcedFRF` on its basis."""
        return Autonomous(self.model, self.basis) if self.model.autonomous else ForcedFRF(self.model, self.basis)

    @property
    def y(self):
        """The solution as a row of its :attr:`problem`: ``[X, ω]`` (forced) or ``[X, ω, 0]`` (autonomous)."""
        tail = [self.omega, 0.0] if self.model.autonomous else [self.omega]
        return jnp.concatenate([jnp.asarray(self.X), jnp.asarray(tail, dtype=float)])


def _problem_residual(z, args):
    problem, lam, ref = args
    return problem.residual(z, lam, ref)


def correct(problem: AbstractProblem, z0, lam, ref=None, solver: Newton = Newton()) -> NewtonResult:
    """Newton on ``problem.residual(·, λ, ref) = 0`` from z0; the returned ``y`` is differentiable (IFT)."""
    ref = z0 if ref is None else ref
    ref = jax.lax.stop_gradient(ref)
    z0 = jax.lax.stop_gradient(z0)
    lam_c = jax.lax.stop_gradient(lam)
    vj = getattr(problem, "value_and_jacobian", None)      # a problem that forms its own Jacobian (structures)
    def F(z):
        return problem.residual(z, lam_c, ref)

    F.harmonic_blocks = blocks_of(problem, 0)     # Newton(linear_solver="gmres") calls it, only then
    res = newton(F, z0, solver, value_and_jac=None if vj is None else (lambda z: vj(z, lam_c, ref)[:2]))
    z = implicit_root(_problem_residual, res.y, (problem, lam, ref))
    return res.replace(y=z)


@partial(jit, static_argnames=("solver",))
def solve_compiled(problem: AbstractProblem, z0, lam, solver: Newton):
    return correct(problem, z0, lam, solver=solver)


def solve(
    model: Model,
    omega: float,
    harmonics=5,
    *,
    guess=None,
    n_time: int | None = None,
    solver: Newton | None = None,
    options: Newton | None = None,
    tol: float | None = None,
    max_harmonics: int | None = None,
    throw: bool = False,
    warn: bool = True,
    condense="auto",
) -> Solution:
    """One periodic solution by Newton (:class:`hbjax.Newton` settings in ``solver``).

    - Forced model: ``omega`` is the excitation frequency; the default guess is the stuck linear response (the
      elements' tangent at rest, :mod:`hbjax._solve`).
    - Autonomous model: ``omega`` is the initial guess of the frequency and ``guess`` (X) is required.

    ``jax.grad`` of any scalar of the result with respect to model parameters uses the implicit
    function theorem. A non-converged solve warns (outside transformations; raises
    :class:`hbjax.HBError` with ``throw=True``; says nothing with ``warn=False``) and reports ``status``
    (:class:`hbjax.RESULTS`). ``options`` is the former name of ``solver``.

    ``harmonics="auto"``: the smallest H whose truncation-error estimate is ≤ ``tol`` (default 1e-3), up to
    ``max_harmonics`` (:func:`hbjax.auto_harmonics`, which also reports the estimates of every trial).

    ``condense``: solve for the nonlinear DOFs' coefficients only, the linear DOFs eliminated exactly per
    harmonic, every DOF recovered (:mod:`hbjax._structure._condense`); ``"auto"`` does so for structures whose
    nonlinear DOFs are a small part of the model.
    """
    solver = solver or options or Newton()
    if isinstance(harmonics, str):
        if harmonics != "auto":
            raise ValueError(f"harmonics: expected an int H, a harmonic set or 'auto', got {harmonics!r}")
        return auto_harmonics(model, omega, tol=tol, max_harmonics=max_harmonics, guess=guess, n_time=n_time,
                              solver=solver).result
    if tol is not None or max_harmonics is not None:
        raise ValueError("tol/max_harmonics: only with harmonics='auto'")
    _validate.finite("omega", omega)
    if is_concrete(omega) and float(np.asarray(omega)) <= 0:
        raise ValueError(f"omega: must be > 0, got {omega}")
    basis = make_basis(model, harmonics, n_time)
    if model.autonomous:
        if guess is None:
            raise ValueError("guess: an autonomous model needs an initial guess X (e.g. from time integration)")
        z0 = jnp.concatenate([jnp.asarray(guess, dtype=float).reshape(-1), jnp.atleast_1d(jnp.asarray(omega, dtype=float))])
        if z0.shape[0] != basis.n_coef + 1:
            raise ValueError(f"guess: expected {basis.n_coef} coefficients for this basis, got {z0.shape[0] - 1}")
        res = solve_compiled(Autonomous(model, basis), z0, 0.0, solver)
        X, om = res.y[:-1], res.y[-1]
    else:
        from ._structure import plan

        cond = plan(model, basis, condense)
        om = jnp.asarray(omega, dtype=float)
        if guess is not None and jnp.shape(guess) != (basis.n_coef,):
            raise ValueError(f"guess: expected shape ({basis.n_coef},), got {jnp.shape(guess)}")
        if cond is not None:
            z0 = (cond.problem.stuck_guess(om, *element_tangent(cond.problem.model)) if guess is None
                  else cond.restrict(jnp.asarray(guess, dtype=float)))
            res = solve_compiled(cond.problem, z0, om, solver)
            X = cond.recover(res.y, om)
        else:
            from ._structure import full_problem

            z0 = default_start(model, basis, omega) if guess is None else jnp.asarray(guess, dtype=float)
            res = solve_compiled(full_problem(model, basis), z0, om, solver)
            X = res.y
    sol = Solution(X=X, omega=om, status=res.status, iterations=res.iterations,
                   residual_norm=res.residual_norm, model=model, basis=basis)
    if is_concrete(res.status) and (warn or throw):
        report(res.status, "hb.solve", throw=throw)
    return sol


def auto_harmonics(model: Model, omega=None, *, tol: float | None = None, max_harmonics: int | None = None,
                   guess=None, n_time: int | None = None, solver: Newton | None = None) -> AutoHarmonics:
    """The smallest H whose truncation-error estimate of one periodic solution (``hb.solve``'s problem at
    ``omega``; an autonomous model needs ``guess``: a :class:`hbjax.Solution`, or coefficients on a basis
    0..H_g, with ``omega`` the guess of its frequency) is ≤ ``tol`` (default
    1e-3), trying H = 1, 2, ... up to ``max_harmonics`` (default 32). Returns an :class:`AutoHarmonics`."""
    tol, max_h = check_tol(tol, max_harmonics)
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
            d, o, m = estimates(inner, y[None], 1)
            est = TruncationError(displacement=float(d[0]), omega=None if o is None else float(o[0]), damping=None,
                                  harmonics=H, reference=ref)
            return (inner, y), est
        return run

    def restrict(res, H):
        inner, y = res
        b = make_basis(model, H)
        y = restrict_rows(inner, H, y)
        N = b.n_coef
        om = y[N] if model.autonomous else omega
        return Solution(X=jnp.asarray(y[:N]), omega=jnp.asarray(float(om)), status=jnp.asarray(RESULTS.CONVERGED),
                        iterations=jnp.asarray(0), residual_norm=jnp.asarray(0.0), model=model, basis=b)

    return ladder_search(make_trial, restrict, tol, max_h, "hb.solve (harmonics='auto')")
