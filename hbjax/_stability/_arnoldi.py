r"""Hill's method at structural scale: the few Floquet exponents nearest a shift by shift-invert Arnoldi, without
the dense Hill matrix (issue 29).

Hill's quadratic eigenproblem (:mod:`._hill`) :math:`(\Lambda^2\Delta_2 + \Lambda\Delta_1 + J_X)Q = 0` has
``n_rows·n`` unknowns; its dense companion eigendecomposition costs :math:`O((2 n_r n)^3)`, hours at n = 1024.
For a model whose nonlinear elements act on a few DOFs N through ``w`` and whose damping is classical (what
condensation needs, :mod:`hbjax._structure._condense`), in the mass-normalised modes :math:`x = \Phi u`
(:math:`\Phi^TM\Phi = I`, :math:`\Phi^TK\Phi = \mathrm{diag}\,\lambda_j`, :math:`\Phi^TC\Phi = \mathrm{diag}\,c_j`)
the operator is block diagonal over the modes plus a coupling of rank :math:`n_r|N|`:

.. math::  P(\sigma) = \mathrm{blockdiag}_j L_j(\sigma) + B\,G(\sigma)\,S,\qquad
           L_j(\sigma) = \sigma^2 I + \sigma(2\omega D + c_jI) + \lambda_jI + \omega c_jD + \omega^2D^2,

with :math:`S u = u\Phi_N^T` (the contact DOFs' coefficients), :math:`BF = F\Phi_N` and
:math:`G(\sigma) = \partial F_{nl}/\partial X_N + \sigma\,\partial F_{nl}/\partial\dot X_N` (the elements on N,
by forward mode over the :math:`n_r|N|` contact coefficients). Its inverse by the Woodbury identity,
:math:`P^{-1} = L^{-1} - L^{-1}B(I + GSL^{-1}B)^{-1}GSL^{-1}`, costs :math:`O(n\,n_r^2)` per application after
the capacitance :math:`SL^{-1}B = \sum_j \varphi_{N,j}\varphi_{N,j}^T\otimes L_j^{-1}` (:math:`O(n|N|^2n_r^2)`,
once per point). The companion inverse :math:`(A-\sigma I)^{-1}[a; b] = [u; a + \sigma u]`,
:math:`P(\sigma)u = -b - (\Delta_1 + \sigma)a`, goes to ARPACK (``scipy.sparse.linalg.eigs``, implicitly
restarted Arnoldi; Lehoucq, Sorensen & Yang, *ARPACK Users' Guide*, SIAM 1998): its largest eigenvalues θ are
the Hill eigenvalues :math:`\Lambda = \sigma + 1/\theta` nearest σ, exact eigenvalues of the same Hill operator
(no truncation beyond Hill's own).

**Which exponents.** The shift is :math:`\sigma = i\,s\,\omega` (``shift`` = s, default 1: at the response
frequency, where the exponents of the modes near resonance lie, those that the contacts damp and that a fold
or a Neimark–Sacker point moves onto the unit circle). The ``2·pairs`` eigenvalues nearest σ and their complex
conjugates are the candidates; ``2·pairs`` of them, one per family :math:`\Lambda + ik\omega`, are kept by
Hill's criterion (``sorting``, :func:`._hill.select_floquet`; the spectral centroids from the eigenvectors in
physical coordinates). The other exponents are not computed: stability is decided on these (the modes far from
the shift keep their light linear damping unless the contacts reach them). On a small chain they equal the
full Hill spectrum's eigenvalues nearest σ to 1e-8 (``tests/test_stability_arnoldi.py``).

The per-point work runs in NumPy/SciPy through ``jax.pure_callback`` (sequential under vmap), so the method
works wherever a Floquet method does (:func:`hbjax.stability`, the events' location); it is not differentiable.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import partial

import jax
import jax.numpy as jnp
import numpy as np

from .._problem import AbstractProblem
from .._pytree import is_concrete
from .._residual import nonlinear_force
from .._structure import modal_concrete, restrict_element, support
from ..fourier import HarmonicBasis, embed
from ..model import Model
from ._base import AbstractFloquetMethod, Floquet
from ._hill import DEFAULT_TOL, SORTINGS, full_basis, select_floquet

__all__ = ["HillArnoldi", "hill_arnoldi_eigs"]


class _Structure:
    """The concrete modal data of one model (identity-hashed: a static part of :class:`HillArnoldi`)."""

    def __init__(self, lam, c, Phi, dofs):
        self.lam, self.c, self.Phi, self.dofs = lam, c, Phi, dofs
        self.PhiN = Phi[dofs]


@dataclass(frozen=True)
class HillArnoldi(AbstractFloquetMethod):
    """Hill's exponents nearest :math:`\\sigma = i\\,\\mathrm{shift}\\,\\omega` by shift-invert Arnoldi on the
    modal Woodbury form of the Hill operator (module notes): ``pairs`` (≥ 1) sets how many (2·pairs exponents),
    ``harmonics``, ``sorting``, ``tol`` as for :class:`hbjax.Hill`. For forced models with classical damping whose
    elements act through ``w`` (:class:`hbjax.elements.base.RelativeElement`); the modal data is attached by
    :meth:`resolved` (done by :func:`hbjax.stability`)."""

    pairs: int = 4
    shift: float = 1.0
    harmonics: int | None = None
    sorting: str = "weight"
    tol: float = DEFAULT_TOL
    data: _Structure | None = None

    def __post_init__(self):
        if not (isinstance(self.pairs, (int, np.integer)) and self.pairs >= 1):
            raise ValueError(f"pairs: must be an integer >= 1, got {self.pairs!r}")
        if not (isinstance(self.shift, (int, float)) and np.isfinite(self.shift)):
            raise ValueError(f"shift: must be a finite real number (σ = i·shift·ω), got {self.shift!r}")
        if self.sorting not in SORTINGS:
            raise ValueError(f"sorting: must be one of {SORTINGS}, got {self.sorting!r}")
        if self.harmonics is not None and (int(self.harmonics) != self.harmonics or self.harmonics < 1):
            raise ValueError(f"harmonics: must be an integer >= 1, got {self.harmonics!r}")
        self.check_tol()

    @staticmethod
    def applies(model: Model) -> bool:
        """Whether this method applies to ``model`` (forced, concrete matrices, elements through w, classical
        damping), without raising."""
        if model.autonomous or support(model.elements, model.n_dof) is None or \
                not is_concrete(model.M, model.K, model.C, model.force, model.force_sin):
            return False
        return modal_concrete(model)[1] <= 1e-9

    def check(self, problem: AbstractProblem) -> None:
        model = problem.model
        if problem.autonomous:
            raise ValueError("method: HillArnoldi is for forced responses (hb.frf / hb.solve branches)")
        if support(model.elements, model.n_dof) is None:
            raise ValueError("method: HillArnoldi needs elements acting through w only (hb.elements.RelativeElement)")
        if not is_concrete(model.M, model.K, model.C):
            raise ValueError("method: HillArnoldi needs concrete M, C, K (it solves their modes in NumPy)")

    def resolved(self, problem: AbstractProblem, Y) -> "HillArnoldi":
        """This method with the modal data of ``problem.model`` attached (concrete, cached with the condensation's
        :func:`hbjax._structure.modal_concrete`)."""
        if self.data is not None:
            return self
        self.check(problem)
        model = problem.model
        modes, off = modal_concrete(model)
        if off > 1e-9:
            raise ValueError(f"method: HillArnoldi needs classical damping (ΦᵀCΦ has off-diagonal entries {off:.2g} "
                             "of its largest); give modal or Rayleigh damping or use hb.Hill()")
        dofs = np.asarray(support(model.elements, model.n_dof), dtype=int)
        data = _Structure(np.asarray(modes.lam), np.asarray(modes.c), np.asarray(modes.Phi), dofs)
        return HillArnoldi(self.pairs, self.shift, self.harmonics, self.sorting, self.tol, data)

    def floquet_point(self, problem: AbstractProblem, y) -> Floquet:
        if self.data is None:
            raise ValueError("method: HillArnoldi.resolved(problem, Y) must attach the modal data first")
        basis = full_basis(problem.basis, problem.model, self.harmonics)
        X, omega, model = problem.split(y[:-1], y[-1])
        lam, cen = hill_arnoldi_eigs(model, basis, embed(problem.basis, basis, X), omega, self.data, self.pairs,
                                     self.shift)
        lam_all = jnp.concatenate([lam, jnp.conj(lam)])
        cen_all = jnp.concatenate([cen, -cen])
        return select_floquet(lam_all, cen_all, self.pairs, omega, sorting=self.sorting, tol=self.tol)


def contact_jacobians(model: Model, basis: HarmonicBasis, X, omega, dofs):
    """``(G_x, G_ẋ)`` (n_r|N|, n_r|N|): the elements' Fourier force on the DOFs N against their coefficients (the
    total derivative with Ẋ = ωDX, as in :func:`._hill.hill_matrices`' :math:`J_X`) and against the velocity
    coefficients alone."""
    nN = len(dofs)
    sb = HarmonicBasis(basis.harmonics, nN, basis.n_time)
    eye = jnp.eye(nN)
    small = Model(eye, 0 * eye, eye, None, tuple(restrict_element(e, dofs) for e in model.elements),
                  params=model.params, autonomous=False)
    D = jnp.asarray(basis.D)
    Xm = basis.as_matrix(X)[:, jnp.asarray(dofs)]
    Xd = omega * (D @ Xm)
    gx = jax.jacfwd(lambda v: sb.as_vector(nonlinear_force(small, sb, sb.as_matrix(v),
                                                           omega * (D @ sb.as_matrix(v)), omega)))
    gd = jax.jacfwd(lambda v: sb.as_vector(nonlinear_force(small, sb, Xm, sb.as_matrix(v), omega)))
    return gx(sb.as_vector(Xm)), gd(sb.as_vector(Xd))


def hill_arnoldi_eigs(model: Model, basis: HarmonicBasis, X, omega, data: _Structure, pairs: int, shift: float):
    """The ``2·pairs`` Hill eigenvalues nearest σ = i·shift·ω and their spectral centroids (module notes), X on the
    Hill basis ``basis`` (0..H); traceable (the eigensolver is a sequential ``pure_callback``)."""
    Gx, Gd = contact_jacobians(model, basis, X, omega, data.dofs)
    k = 2 * pairs
    out = (jax.ShapeDtypeStruct((k,), jnp.complex128), jax.ShapeDtypeStruct((k,), jnp.float64))
    return jax.pure_callback(partial(_eigs, data, basis, k, float(shift)), out, omega, Gx, Gd,
                             vmap_method="sequential")


def _eigs(data: _Structure, basis: HarmonicBasis, k: int, shift: float, omega, Gx, Gd):
    """NumPy/ARPACK part of :func:`hill_arnoldi_eigs`."""
    from scipy.sparse.linalg import LinearOperator, eigs

    om = float(omega)
    Gx, Gd = np.asarray(Gx), np.asarray(Gd)
    r, n, nN = basis.n_rows, data.lam.size, data.dofs.size
    D = np.asarray(basis.D)
    lam, c, PhiN = data.lam, data.c, data.PhiN
    sigma = 1j * shift * om
    L = ((sigma * sigma + sigma * c + lam)[:, None, None] * np.eye(r) + (2 * sigma * om + om * c)[:, None, None] * D
         + om * om * (D @ D))
    Linv = np.linalg.inv(L)                                                      # (n, r, r)
    G = Gx + sigma * Gd
    Kc = ((PhiN[:, None, :] * PhiN[None, :, :]).reshape(nN * nN, n) @ Linv.reshape(n, r * r))
    Kc = Kc.reshape(nN, nN, r, r).transpose(2, 0, 3, 1).reshape(r * nN, r * nN)  # [(row, b), (col, a)]
    cap = np.linalg.inv(np.eye(r * nN) + G @ Kc)

    def linv(U):
        return np.einsum("jrc,cj->rj", Linv, U)

    def solve(rhs):                                                              # P(σ)⁻¹ rhs, rhs (r, n)
        w = linv(rhs)
        t = cap @ (G @ (w @ PhiN.T).reshape(-1))
        return w - linv(t.reshape(r, nN) @ PhiN)

    def delta1(a):                                                               # Δ₁ a in the modes
        return 2 * om * (D @ a) + a * c + (Gd @ (a @ PhiN.T).reshape(-1)).reshape(r, nN) @ PhiN

    def matvec(v):
        a, b = v[: r * n].reshape(r, n), v[r * n:].reshape(r, n)
        u = solve(-b - delta1(a) - sigma * a)
        return np.concatenate([u.reshape(-1), (a + sigma * u).reshape(-1)])

    op = LinearOperator((2 * r * n, 2 * r * n), matvec=matvec, dtype=complex)
    theta, V = eigs(op, k=k, which="LM", tol=1e-14, v0=np.ones(2 * r * n, dtype=complex))
    Lam = sigma + 1.0 / theta
    Q = np.einsum("rjk,ij->rik", V[: r * n].reshape(r, n, k), data.Phi)          # physical (r, n_dof, k)
    return Lam.astype(np.complex128), _centroids(basis, Q).astype(np.float64)


def _centroids(basis: HarmonicBasis, Q) -> np.ndarray:
    """Spectral centroids k̄ of eigenvectors Q (n_rows, n_dof, k) (as :func:`._hill.hill_spectrum`'s)."""
    H = basis.h_max
    W = np.zeros((2 * H + 1, Q.shape[-1]))
    for h in basis.harmonics:
        cr = Q[basis.cos_row(h)]
        if h == 0:
            W[H] += np.sum(np.abs(cr) ** 2, axis=0)
            continue
        s = Q[basis.sin_row(h)]
        W[H + h] += np.sum(np.abs(0.5 * (cr - 1j * s)) ** 2, axis=0)
        W[H - h] += np.sum(np.abs(0.5 * (cr + 1j * s)) ** 2, axis=0)
    kk = np.arange(-H, H + 1, dtype=float)
    return (kk[:, None] * W).sum(axis=0) / np.maximum(W.sum(axis=0), 1e-300)
