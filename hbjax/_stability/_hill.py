r"""Floquet stability of harmonic-balance solutions by Hill's method.

A perturbation of a T-periodic solution ``x*(t)`` (``T = 2π/ω``) is sought in Floquet form
``y(t) = e^{Λt} q(t)`` with ``q`` T-periodic and expanded on the same Fourier functions as ``x*``
(coefficient vector ``Q``). Since ``ẏ = e^{Λt}(q̇ + Λq)`` and ``ÿ = e^{Λt}(q̈ + 2Λq̇ + Λ²q)``,
linearising ``M ẍ + C ẋ + K x + f_nl(x, ẋ, ωt) = f_ext`` about ``x*`` and projecting on the basis
(Galerkin, exactly like the HB residual) gives the quadratic eigenvalue problem (Hill's method)

.. math::  (Λ^2 Δ_2 + Λ Δ_1 + J_X)\, Q = 0,

.. math::  Δ_2 = I_r ⊗ M, \qquad
           Δ_1 = 2ω\, D ⊗ M + I_r ⊗ C + \partial F_{nl}/\partial \dot X, \qquad
           J_X = \partial R / \partial X

where ``D`` is d/dθ on the coefficient rows, ``R`` the HB residual (:func:`hbjax.hb_residual`)
and ``∂F_nl/∂Ẋ`` the derivative of the elements' Fourier force with respect to its velocity
argument (autodiff). The velocity term matters: a force polynomial in ẋ (van der Pol, the ring's
damping) contributes to Δ₁, and leaving it out gives wrong stability. Units: Λ is in 1/[time]
(the model's time), the Floquet multipliers are ``μ = exp(Λ T)``.

Linearisation: with ``Δ₂`` invertible (M is positive definite) the companion form
``A = [[0, I], [−Δ₂⁻¹J_X, −Δ₂⁻¹Δ₁]]`` has the ``2·n_r·n`` Hill eigenvalues (Lazarus & Thomas 2010).

**Selecting the 2n meaningful exponents.** The Hill spectrum of the untruncated problem is the
set ``{Λ_j + i k ω : k ∈ ℤ}``; every member gives the same multiplier, but truncation makes only
the members whose eigenvectors live on the central harmonics accurate. For each eigenvector Q we
form its complex-harmonic weights ``w_k = Σ_dof |q_k|²`` (``q_{±h} = (c_h ∓ i s_h)/2``,
``k = −H..H``) and its spectral centroid ``k̄ = Σ k w_k / Σ w_k``; shifting Λ by ``ikω`` shifts
the eigenvector by k harmonics, so the physical representative is the one with ``k̄ ≈ 0``.
``sorting="weight"`` (default) keeps the 2n eigenvalues with the smallest ``|k̄|`` (an
eigenvector-based criterion, in the spirit of the symmetry/weight criteria of Lazarus & Thomas
2010, Peletan et al. 2013 and Bayer & Leine 2023). ``sorting="imag"`` is the classical
smallest-``|Im Λ|`` criterion. With either, at most one member of each family is kept (a
greedy pass in criterion order skips a candidate that equals an already chosen exponent up to
``ikω``, k ≠ 0): at a real negative multiplier (Im Λ = ±ω/2, period doubling) both criteria tie
between Λ and Λ − iω, and without this rule one multiplier would be counted twice.

Comparison (measured in ``tests/test_stability.py``): on the Duffing FRF (H = 9) both
criteria give the same multipliers to 1e-9 at every tested point, and for the linear damped
oscillator both give exp(λT) to 1e-10, although "imag" then returns the shifted representatives
(e.g. ``λ − iω`` near resonance, same multiplier) while "weight" returns λ itself (centroid 0).
The weight criterion additionally reports its own diagnostic: ``|k̄|`` of the selected vectors
stays ≈ 0 while the truncation is adequate (a selected ``|k̄|`` approaching the truncation edge
means more harmonics are needed), whereas ``|Im Λ|`` carries no such information. We did not find
a case in our tests where the two criteria disagree once one member per family is enforced.

The Hill matrix is always built on the *full* harmonic set ``0..H`` (``H`` = the solution's
largest harmonic, or ``harmonics=`` if larger): an odd-only solution set such as ``(1, 3, 5)``
cannot represent perturbations with even harmonics, which carry e.g. the symmetry-breaking
multipliers. The solution is embedded (zero coefficients on the added rows).

**Autonomous orbits** have the trivial exponent Λ = 0 (eigenvector ``D X``: the phase shift);
among the selected exponents the one of smallest ``|Λ|`` is removed, leaving ``2n − 1``.

Stability: ``n_unstable = #{ |μ| > 1 + tol }``, ``stable = (n_unstable == 0)``.

**Half-wave symmetry** (``Hill(parity=None)``, the default: decided per problem). When every element is
half-wave odd, ``f(−x, −ẋ, θ + π) = −f(x, ẋ, θ)`` (odd polynomials, the ring's damper, Jenkins elements with
a constant normal load: :meth:`hbjax.elements.base.Element.half_wave_odd`), and the solution has odd harmonics
only, the operator ``P: q(θ) ↦ −q(θ + π)`` (+1 on odd harmonics, −1 on even ones) maps solutions to solutions
and fixes this one, so the linearisation commutes with ``P``: the Hill matrix has no block coupling odd and
even harmonics (the coefficients of ``∂f/∂x`` along the orbit are π-periodic). The companion matrix is then
decomposed into its odd block (the perturbations that keep the symmetry) and its even block (those that break
it: period doubling lives there) and the two are solved separately: the same spectrum, at
``(N_o³ + N_e³)/(N_o + N_e)³`` of the flops (harmonics (1, 3) on 0..3 give blocks 4/7 and 3/7; the time saved on
the 12-ring: ``benchmarks/README.md``, "Measurements moved out of docstrings"). The
eigenvalues are the full matrix's (to 1e-12); the eigenvectors are of one parity each, where the full eigensolver
may mix the two at nearly coincident eigenvalues of both blocks, so the weight criterion can then select other
representatives than before: on a large-amplitude branch of the 12-ring at harmonics (1, 3) (80 of 976 points)
both selections were spurious, see :mod:`hbjax.studies.isolas` (a truncation too low for Hill's method there).

**Hysteretic elements** (Jenkins friction): the HB Jacobian of the exact coefficients is the
response of the periodic force to *periodic* perturbations; the Floquet ansatz ``e^{Λt}q(t)`` is
not exact for hysteresis (the force depends on the history), so Hill's multipliers are an
approximation there. Measured on the Griffin damper at ω = 1.2: the dominant multiplier agrees
with the finite-difference Newmark period map (0.564 vs 0.558) and the classification agrees,
the second does not (0.094 vs −0.150). :func:`hbjax.stability` therefore uses the exact saltation
monodromy (:class:`hbjax.Saltation`) for models with exact Jenkins elements unless ``method=Hill()`` is
given; :func:`floquet` (one solution) keeps Hill unless told otherwise.

References: G. W. Hill, Acta Math. 8 (1886); A. Lazarus & O. Thomas, *A harmonic-based method
for computing the stability of periodic solutions of dynamical systems*, C. R. Mécanique 338
(2010) 510–517; L. Peletan, S. Baguet, M. Torkhani, G. Jacquet-Richardet, *A comparison of
stability computational methods for periodic solution of nonlinear problems with application to
rotordynamics*, Nonlinear Dyn. 72 (2013) 671–682; F. Bayer & R. I. Leine, *Sorting-free
Hill-based stability analysis of periodic solutions through Koopman analysis*, Nonlinear Dyn.
111 (2023) 8439–8466.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from functools import partial

import jax
import jax.numpy as jnp
import numpy as np

from .._jit import jit
from .._lapack import after
from .._problem import AbstractProblem, Autonomous, ForcedFRF
from .._residual import default_n_time, hb_residual, nonlinear_force
from ..fourier import HarmonicBasis, embed
from ..model import Model
from ._base import AbstractFloquetMethod, Floquet, floquet_points, floquet_rows

__all__ = ["Floquet", "Hill", "hill_matrices", "hill_eigen", "hill_floquet", "floquet", "floquet_points",
           "floquet_rows", "branch_floquet", "SORTINGS", "hill_spectrum", "select_floquet",
           "check_hill_fields"]

SORTINGS = ("weight", "imag")
DEFAULT_TOL = 1e-6


@dataclass(frozen=True)
class Hill(AbstractFloquetMethod):
    """Hill's method (the module notes): ``harmonics`` the largest harmonic of the Hill basis (None: the
    solution's), ``sorting`` ``"weight"`` (spectral centroid, default) or ``"imag"``, ``tol`` the margin of
    the stability test ``|μ| > 1 + tol``. Hashable: it is a static argument of the compiled passes."""

    harmonics: int | None = None
    sorting: str = "weight"
    tol: float = DEFAULT_TOL
    #: split the Hill matrix into its odd- and even-harmonic blocks (module notes): None decides it per problem
    #: (:meth:`resolved`), False never; True is what ``resolved`` gives where the split is exact.
    parity: bool | None = None
    #: set by :meth:`resolved`: ``parity`` has been decided (or checked) for the problem at hand
    decided: bool = field(default=False, repr=False, compare=False)

    def __post_init__(self):
        check_hill_fields(self)

    def basis_for(self, basis: HarmonicBasis, model: Model) -> HarmonicBasis:
        return full_basis(basis, model, self.harmonics)

    def check(self, problem) -> None:
        """Any element with Fourier coefficients will do (approximate for hysteretic ones, see the notes)."""

    def resolved(self, problem: AbstractProblem, Y) -> "Hill":
        """This method with ``parity`` decided for ``problem`` along the rows ``Y`` (n, nz+1) (Python, concrete
        values): True where the solution basis is odd-only and the model is half-wave odd at the first, middle
        and last row's parameter value (:func:`half_wave_decoupled`)."""
        if self.parity is False or self.decided:
            return self
        ok = half_wave_decoupled(problem, Y)
        if self.parity and not ok:
            raise ValueError("parity: the Hill matrix splits into odd and even harmonics only for an odd-harmonic "
                             "basis and half-wave odd elements; give parity=None or False")
        return replace(self, parity=ok, decided=True)

    def floquet_point(self, problem: AbstractProblem, y) -> "Floquet":
        """Floquet result of the point ``y = [z, λ]`` of ``problem`` (pure JAX)."""
        hill_basis = self.basis_for(problem.basis, problem.model)
        X, omega, model = problem.split(y[:-1], y[-1])
        Xf = embed(problem.basis, hill_basis, X)
        return hill_floquet(model, hill_basis, Xf, omega, autonomous=problem.autonomous, sorting=self.sorting,
                            tol=self.tol, split=bool(self.parity))


def check_hill_fields(method) -> None:
    """ValueError unless a Hill-type method's ``sorting``, ``tol`` and ``harmonics`` are admissible."""
    if method.sorting not in SORTINGS:
        raise ValueError(f"sorting: must be one of {SORTINGS}, got {method.sorting!r}")
    method.check_tol()
    if method.harmonics is not None and (int(method.harmonics) != method.harmonics or method.harmonics < 1):
        raise ValueError(f"harmonics: must be an integer >= 1, got {method.harmonics!r}")


def half_wave_decoupled(problem: AbstractProblem, Y) -> bool:
    """Whether Hill's matrix of ``problem`` splits into odd and even harmonics at the rows ``Y`` (module notes):
    the solution basis has odd harmonics only and every element of the model, at the first, middle and last
    row's parameter value, is half-wave odd (concrete check; a traced model gives False)."""
    if not all(h % 2 == 1 for h in problem.basis.harmonics):
        return False
    Y = np.asarray(Y)
    for y in Y[[0, len(Y) // 2, -1]]:
        model = problem.split(jnp.asarray(y[:-1]), jnp.asarray(y[-1]))[2]
        if not all(e.half_wave_odd() for e in model.elements):
            return False
    return True


def full_basis(basis: HarmonicBasis, model: Model, harmonics: int | None = None) -> HarmonicBasis:
    """The Hill basis: harmonics ``0..H`` with ``H = max(harmonics or 0, basis.h_max)``, alias-free N."""
    H = max(int(harmonics or 0), basis.h_max)
    hs = tuple(range(0, H + 1))
    n_time = max(basis.n_time, default_n_time(model, hs))
    return HarmonicBasis(hs, basis.n_dof, int(n_time))


def hill_matrices(model: Model, basis: HarmonicBasis, X, omega):
    """``(Δ₂, Δ₁, J_X)`` of Hill's quadratic eigenproblem, each ``(n_coef, n_coef)`` on ``basis``.

    Layout of the coefficient vector: harmonic-major (row r, DOF i at index ``r·n + i``), so
    ``X Kᵀ ↔ I_r ⊗ K`` and ``D X ↔ D ⊗ I_n``.
    """
    n_r = basis.n_rows
    D = jnp.asarray(basis.D)
    eye_r = jnp.eye(n_r)
    J = jax.jacfwd(lambda v: hb_residual(model, basis, v, omega))(X)
    Xm = basis.as_matrix(X)
    Xd = omega * (D @ Xm)

    def f_of_xdot(vd):
        return basis.as_vector(nonlinear_force(model, basis, Xm, basis.as_matrix(vd), omega))

    dF_dXd = jax.jacfwd(f_of_xdot)(basis.as_vector(Xd))
    D1 = 2.0 * omega * jnp.kron(D, model.M) + jnp.kron(eye_r, model.C) + dF_dXd
    D2 = jnp.kron(eye_r, model.M)
    return D2, D1, J


def _complex_harmonic_weights(basis: HarmonicBasis, Q):
    """|q_k|² summed over DOFs for k = −H..H (Q: (n_coef, n_vec) complex). Returns (2H+1, n_vec)."""
    H = basis.h_max
    Qm = jnp.reshape(Q, (basis.n_rows, basis.n_dof, Q.shape[-1]))
    W = jnp.zeros((2 * H + 1, Q.shape[-1]))
    for h in basis.harmonics:
        c = Qm[basis.cos_row(h)]
        if h == 0:
            W = W.at[H].add(jnp.sum(jnp.abs(c) ** 2, axis=0))
            continue
        s = Qm[basis.sin_row(h)]
        qp = 0.5 * (c - 1j * s)
        qm = 0.5 * (c + 1j * s)
        W = W.at[H + h].add(jnp.sum(jnp.abs(qp) ** 2, axis=0))
        W = W.at[H - h].add(jnp.sum(jnp.abs(qm) ** 2, axis=0))
    return W


def parity_indices(basis: HarmonicBasis):
    """Coefficient indices (harmonic-major layout) of the odd-harmonic rows and of the even-harmonic ones."""
    idx = np.arange(basis.n_coef).reshape(basis.n_rows, basis.n_dof)
    odd = np.asarray(basis.row_harmonic) % 2 == 1
    return idx[odd].ravel(), idx[~odd].ravel()


def hill_eigen(model: Model, basis: HarmonicBasis, X, omega, split: bool = False):
    """All Hill eigenvalues ``(2 n_coef,)`` and their spectral centroids k̄ (companion linearisation);
    ``split``: solve the odd- and even-harmonic blocks separately (exact for half-wave symmetric orbits only,
    the module notes)."""
    _, D1, J = hill_matrices(model, basis, X, omega)
    return hill_spectrum(basis, model.M, D1, J, split)


def hill_spectrum(basis: HarmonicBasis, M, D1, J, split: bool = False):
    """The eigenvalues ``(2 n_coef,)`` and spectral centroids of :math:`(Λ^2 I_r⊗M + ΛΔ_1 + J)Q = 0` for given
    ``Δ₁`` and ``J`` (real, or complex as in the nodal-diameter problems of :mod:`hbjax._cyclic.floquet`), by the
    companion linearisation of :func:`hill_eigen`."""
    N = J.shape[0]
    Minv = jnp.linalg.inv(M)
    D2inv = jnp.kron(jnp.eye(basis.n_rows), Minv)
    A = jnp.block([[jnp.zeros((N, N), dtype=J.dtype), jnp.eye(N, dtype=J.dtype)], [-D2inv @ J, -D2inv @ D1]])
    if split:
        lams, Q = [], jnp.zeros((N, 0), dtype=complex)
        for rows in parity_indices(basis):
            block = np.concatenate([rows, N + rows])
            lam_b, V_b = jnp.linalg.eig(after(A[np.ix_(block, block)], *lams))
            lams.append(lam_b)
            Q = jnp.concatenate([Q, jnp.zeros((N, len(block)), dtype=complex).at[rows].set(V_b[:len(rows)])], axis=1)
        lam = jnp.concatenate(lams)
    else:
        lam, V = jnp.linalg.eig(A)
        Q = V[:N]
    W = _complex_harmonic_weights(basis, Q)
    k = jnp.arange(-basis.h_max, basis.h_max + 1, dtype=float)
    centroid = jnp.sum(k[:, None] * W, axis=0) / jnp.maximum(jnp.sum(W, axis=0), 1e-300)
    return lam, centroid


def _select_one_per_family(lam, order, m, omega, rtol=1e-6):
    """The first ``m`` entries of ``order`` such that no two are members of one family Λ + ikω, k ≠ 0.

    Needed where the criterion ties between two members of the same family, i.e. exponents with
    Im Λ = ±ω/2 (a real negative multiplier, period doubling): the members Λ and Λ − iω then have
    centroids ±1/2 (and equal |Im Λ|), and taking both would duplicate one multiplier and lose
    its partner. Compiled greedy pass over the candidates in criterion order (fixed shapes).
    """
    n_all = order.shape[0]
    scale = rtol * jnp.maximum(omega, 1e-300)

    def body(j, c):
        chosen, count = c
        cand = lam[order[j]]
        prev = lam[chosen]
        dk = jnp.round(jnp.imag(cand - prev) / omega)
        same_family = (dk != 0) & (jnp.abs(cand - prev - 1j * dk * omega) < scale * (1 + jnp.abs(cand) / omega))
        clash = jnp.any(same_family & (jnp.arange(m) < count))
        take = (~clash) & (count < m)
        chosen = jnp.where(take, chosen.at[jnp.minimum(count, m - 1)].set(order[j]), chosen)
        return chosen, count + take.astype(int)

    chosen, count = jax.lax.fori_loop(0, n_all, body, (jnp.full(m, order[0]), jnp.asarray(0)))
    # (count < m only if the spectrum had fewer than m families: fall back to the plain order)
    return jnp.where(count >= m, chosen, order[:m])


def hill_floquet(model: Model, basis: HarmonicBasis, X, omega, *, autonomous: bool = False,
                 sorting: str = "weight", tol: float = DEFAULT_TOL, split: bool = False) -> Floquet:
    """Floquet exponents and multipliers of one HB solution (pure JAX: jit/vmap-able).

    ``basis`` must already be the Hill basis (full harmonic set, see :func:`full_basis`) and X
    given on it. ``sorting``: ``"weight"`` (spectral centroid) or ``"imag"`` (smallest |Im Λ|);
    ``split``: the odd/even block decomposition (:func:`hill_eigen`).
    """
    if sorting not in SORTINGS:
        raise ValueError(f"sorting: must be one of {SORTINGS}, got {sorting!r}")
    lam, centroid = hill_eigen(model, basis, X, omega, split=split)
    return select_floquet(lam, centroid, basis.n_dof, omega, autonomous=autonomous, sorting=sorting, tol=tol)


def select_floquet(lam, centroid, n: int, omega, *, autonomous: bool = False, sorting: str = "weight",
                   tol: float = DEFAULT_TOL) -> Floquet:
    """The :class:`Floquet` result of ``n`` DOFs from all Hill eigenvalues and their centroids (:func:`hill_eigen`,
    :func:`hill_spectrum`): the 2n (2n − 1 autonomous) exponents of the ``sorting`` criterion, one per family
    (module notes), ordered by decreasing |μ|."""
    key = jnp.abs(centroid) if sorting == "weight" else jnp.abs(jnp.imag(lam))
    # tie-break by |Im Λ| (weight) so that equal centroids (real eigenvectors) keep a fixed order
    key = key + 1e-9 * jnp.abs(jnp.imag(lam)) / jnp.maximum(omega, 1e-300)
    sel = _select_one_per_family(lam, jnp.argsort(key), 2 * n, omega)
    lam_s, cen_s = lam[sel], centroid[sel]
    if autonomous:
        drop = jnp.argmin(jnp.abs(lam_s))
        keep = jnp.argsort(jnp.where(jnp.arange(2 * n) == drop, 1, 0), stable=True)[: 2 * n - 1]
        lam_s, cen_s = lam_s[keep], cen_s[keep]
    T = 2.0 * jnp.pi / omega
    mu = jnp.exp(lam_s * T)
    order = jnp.argsort(-jnp.abs(mu), stable=True)
    lam_s, cen_s, mu = lam_s[order], cen_s[order], mu[order]
    n_unstable = jnp.sum(jnp.abs(mu) > 1.0 + tol)
    return Floquet(exponents=lam_s, multipliers=mu, n_unstable=n_unstable, stable=n_unstable == 0,
                   centroid=cen_s, period=T)


@partial(jit, static_argnames=("basis", "hill_basis", "autonomous", "sorting", "split"))
def _floquet_one(model, X, omega, basis, hill_basis, autonomous, sorting, tol, split):
    Xf = embed(basis, hill_basis, X)
    return hill_floquet(model, hill_basis, Xf, omega, autonomous=autonomous, sorting=sorting, tol=tol, split=split)


def floquet_method(method, harmonics, sorting, tol):
    """The Floquet method from ``method`` (:class:`Hill`, :class:`hbjax.Monodromy`, ...) or Hill's former keyword
    arguments (not both)."""
    if method is None:
        return Hill(harmonics=harmonics, sorting=sorting or "weight", tol=DEFAULT_TOL if tol is None else tol)
    if not callable(getattr(method, "floquet_point", None)):
        raise ValueError(f"method: expected a Floquet method such as hb.Hill(...) or hb.Monodromy(...), got {method!r}")
    if any(v is not None for v in (harmonics, sorting, tol)):
        raise ValueError("method: give either method=... or Hill's harmonics/sorting/tol, not both")
    return method


def floquet(solution, *, method=None, harmonics: int | None = None, sorting: str | None = None,
            tol: float | None = None) -> Floquet:
    """Floquet analysis of one :class:`hbjax.Solution` (forced or autonomous).

    ``method``: :class:`Hill` (default; or its fields ``harmonics``, ``sorting``, ``tol`` as keywords: a Hill
    basis larger than the solution's refines the exponents, the solution is zero-padded) or another Floquet
    method such as :class:`hbjax.Monodromy`. Returns :class:`Floquet`.
    """
    method = floquet_method(method, harmonics, sorting, tol)
    model, basis = solution.model, solution.basis
    if model.autonomous:
        problem, y = Autonomous(model, basis), jnp.concatenate([jnp.asarray(solution.X), jnp.stack([solution.omega, 0.0])])
    else:
        problem, y = ForcedFRF(model, basis), jnp.append(jnp.asarray(solution.X), solution.omega)
    if isinstance(method, Hill):
        method = method.resolved(problem, y[None])
        return _floquet_one(model, jnp.asarray(solution.X), jnp.asarray(solution.omega, dtype=float), basis,
                            method.basis_for(basis, model), bool(model.autonomous), method.sorting, float(method.tol),
                            bool(method.parity))
    method.check(problem)
    return jax.tree_util.tree_map(lambda v: v[0], floquet_points(problem, y[None], method))


def branch_floquet(branch, *, method: Hill | None = None, harmonics: int | None = None, sorting: str | None = None,
                   tol: float | None = None) -> Floquet:
    """Floquet results at every point of a branch: one compiled, vmapped pass (batched Floquet)."""
    return floquet_rows(branch.problem, branch.y, floquet_method(method, harmonics, sorting, tol))
