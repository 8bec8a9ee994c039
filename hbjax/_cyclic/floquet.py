r"""Stability of the travelling wave of a tuned cyclic structure, one nodal diameter at a time (Hill's method).

**The problem.** A tuned disk's travelling wave :math:`x_j(\theta) = x_0(\theta + j\varphi)` (:mod:`.rotation`,
:math:`X_j = S_j X`, :math:`S_j = S(j\varphi)`) is a periodic solution of the full N-sector system; its Floquet problem
has :math:`2nN` exponents (n the sector DOFs). Sector j's force depends on sectors j−1, j, j+1, and the shift is an
equivariance of it, :math:`F(S_jX_{-}, S_jX, S_jX_{+}) = S_jF(X_{-}, X, X_{+})`, so its Jacobians along the wave are
those of sector 0 conjugated by :math:`S_j`: with :math:`J_{-}, J_0, J_{+}` the derivatives of sector 0's HB
residual with respect to the coefficients of sectors −1, 0, +1 (:func:`hbjax._cyclic.interface.coupling_force`) at
:math:`(S^TX, X, SX)`, the perturbation written in the frame of the wave, :math:`Q_j = S_jP_j`, obeys the
block-circulant system :math:`J_{-}S^TP_{j-1} + J_0P_j + J_{+}SP_{j+1}` (likewise for the velocity derivatives
:math:`E_{-}, E_0, E_{+}` of the force). A discrete Fourier transform over the sectors, :math:`P_j = P e^{ij\kappa}`,
:math:`\kappa = 2\pi p/N`, splits it into N Hill problems of one sector each,

.. math::  \big(\Lambda^2 I_r\otimes M + \Lambda\,\Delta_1(\kappa) + J(\kappa)\big)P = 0,\qquad
           J(\kappa) = J_0 + e^{i\kappa}J_{+}S + e^{-i\kappa}J_{-}S^T,

.. math::  \Delta_1(\kappa) = 2\omega D\otimes M + I_r\otimes C + E_0 + e^{i\kappa}E_{+}S + e^{-i\kappa}E_{-}S^T

(S, D acting on the coefficient rows; ``S ⊗ I_n`` on vectors), complex Hermitian-free matrices of the sector's size,
solved as in :mod:`hbjax._stability._hill` (companion form, spectral-centroid selection of 2n exponents). Their union
over p = 0..N−1 is the full assembly's Hill spectrum: the weights of a full eigenvector :math:`S_jPe^{ij\kappa}` per
harmonic are N times those of P (a shift changes only phases), so the selection picks the same exponents
(``tests/test_cyclic_stability.py`` checks both against the full assembly's :class:`hbjax.Hill`).

**Which nodal diameter.** The perturbation of sector j is :math:`e^{\Lambda t}P(\theta + j\varphi)e^{ijp2\pi/N}`; its
harmonic-0 part (the part a selected exponent, centroid ≈ 0, lives on) is a wave of nodal diameter p, its harmonic
h part one of nodal diameter :math:`p + h\,EO`. p = 0 keeps the travelling-wave shape (the sector's own Hill problem
with the travelling-wave element: :math:`J(0)` is its HB Jacobian); an unstable p ≠ 0 means the wave breaks up into a
response of another shape (standing, modulated or localised). p and N − p give complex-conjugate spectra of
different problems in general: the forced wave has a direction, so they are not mirror images.

Hysteretic elements: Hill's multipliers are an approximation there (:mod:`hbjax._stability._hill`); for Jenkins
contacts they are the full assembly's Hill multipliers, not its exact saltation monodromy.

References: Lazarus & Thomas 2010 (Hill's method, :mod:`hbjax._stability._hill`); D.L. Thomas, *Dynamics of rotationally
periodic structures*, Int. J. Numer. Meth. Eng. 14 (1979) 81–102 (the cyclic reduction by nodal diameter); A. Grolet,
F. Thouverez, *Free and forced vibration analysis of a nonlinear system with cyclic symmetry: application to a
simplified model*, J. Sound Vib. 331 (2012) 2911–2928 (localised responses of tuned nonlinear cyclic systems).
"""

from __future__ import annotations

from dataclasses import dataclass

import jax
import jax.numpy as jnp
import numpy as np

from .._stability import Floquet
from .._stability._base import AbstractFloquetMethod
from .._stability._hill import DEFAULT_TOL, check_hill_fields, full_basis, hill_spectrum, select_floquet
from .._residual import nonlinear_force
from ..fourier import HarmonicBasis, embed
from .interface import coupling_force
from .rotation import shift_matrix

__all__ = ["NodalHill", "NodalFloquet", "nodal_jacobians", "nodal_spectrum"]


class NodalFloquet(Floquet):
    """:class:`hbjax.Floquet` of a travelling wave, the ``2n`` exponents of each nodal diameter in turn
    (ND-major: entries ``p·2n .. (p+1)·2n − 1`` belong to ND p, ordered by decreasing |μ| within), and
    ``nodal_diameter`` (N·2n,) the ND of each entry."""

    _data = Floquet._data + ("nodal_diameter",)


def nodal_jacobians(model, basis: HarmonicBasis, X, omega):
    """``(J, E)`` with ``J = (J_-, J_0, J_+)`` and ``E = (E_-, E_0, E_+)``, each (n_coef, n_coef): the derivatives of
    sector 0's HB residual (J) and of its element and coupling forces with respect to the velocity coefficients (E) by
    the coefficients of sectors −1, 0, +1, along the travelling wave X (module notes). ``model`` a tuned
    :class:`hbjax.models.CyclicModel`, X on ``basis`` (sector DOFs)."""
    sector, coupling, n = model.sector, model.coupling, model.sector.n_dof
    S = jnp.asarray(shift_matrix(basis, model.phase))
    D = jnp.asarray(basis.D)
    mat, vec = basis.as_matrix, basis.as_vector
    X0 = mat(X)
    Xs = (S.T @ X0, X0, S @ X0)

    def force(Xp, Xc, Xn, Vp, Vc, Vn):
        F = nonlinear_force(sector, basis, Xc, Vc, omega)
        return F + coupling_force(coupling, basis, n, Xp, Xc, Xn, Vp, Vc, Vn, omega)

    def residual(xp, xc, xn):
        Xp, Xc, Xn = mat(xp), mat(xc), mat(xn)
        Vc = omega * (D @ Xc)
        lin = omega * (D @ Vc) @ sector.M.T + Vc @ sector.C.T + Xc @ sector.K.T
        return vec(lin + force(Xp, Xc, Xn, omega * (D @ Xp), Vc, omega * (D @ Xn)))

    def velocity_force(vp, vc, vn):
        return vec(force(*Xs, mat(vp), mat(vc), mat(vn)))

    J = jax.jacfwd(residual, argnums=(0, 1, 2))(*(vec(a) for a in Xs))
    E = jax.jacfwd(velocity_force, argnums=(0, 1, 2))(*(vec(omega * (D @ a)) for a in Xs))
    return J, E


def nodal_spectrum(model, basis: HarmonicBasis, J, E, omega, kappa):
    """All Hill eigenvalues and centroids of nodal diameter κ = 2πp/N (rad) from :func:`nodal_jacobians`."""
    n = model.sector.n_dof
    Sv = jnp.kron(jnp.asarray(shift_matrix(basis, model.phase)), jnp.eye(n))
    z = jnp.exp(1j * kappa)
    circ = lambda A: A[1] + z * (A[2] @ Sv) + (A[0] @ Sv.T) / z        # noqa: E731
    D1 = 2.0 * omega * jnp.kron(jnp.asarray(basis.D), model.sector.M) + jnp.kron(jnp.eye(basis.n_rows),
                                                                                  model.sector.C) + circ(E)
    return hill_spectrum(basis, model.sector.M, D1, circ(J))


@dataclass(frozen=True)
class NodalHill(AbstractFloquetMethod):
    """Hill's method on the travelling wave of a tuned cyclic model, nodal diameter by nodal diameter (module notes):
    the default Floquet method of :func:`hbjax.stability` on a tuned :class:`hbjax.models.CyclicModel`. Fields as
    :class:`hbjax.Hill` (``harmonics`` of the Hill basis, ``sorting``, ``tol``); ``floquet_point`` gives a
    :class:`NodalFloquet` (``2n·N`` multipliers, ND-major) and :func:`hbjax.stability` adds
    ``info["n_unstable_by_nd"]`` ((n_points, N): the unstable multipliers of each nodal diameter)."""

    harmonics: int | None = None
    sorting: str = "weight"
    tol: float = DEFAULT_TOL

    def __post_init__(self):
        check_hill_fields(self)

    def check(self, problem) -> None:
        model = problem.model
        if not (getattr(model, "tuned", False) and hasattr(model, "coupling")):
            raise ValueError("NodalHill: the stability of a travelling wave needs a tuned hb.models.CyclicModel "
                             f"(one sector); got {type(model).__name__}. A mistuned disk is a plain model: hb.Hill()")
        if problem.autonomous:
            raise ValueError("NodalHill: forced travelling waves only (an autonomous orbit has a trivial exponent in "
                             "nodal diameter 0 only); use hb.Hill() for the shape-preserving (ND 0) stability")

    def floquet_point(self, problem, y) -> NodalFloquet:
        X, omega, model = problem.split(y[:-1], y[-1])
        hill_basis = full_basis(problem.basis, model, self.harmonics)
        Xf = embed(problem.basis, hill_basis, X)
        J, E = nodal_jacobians(model, hill_basis, Xf, omega)
        N, n = model.n_sectors, model.sector.n_dof

        def one(kappa):
            lam, centroid = nodal_spectrum(model, hill_basis, J, E, omega, kappa)
            return select_floquet(lam, centroid, n, omega, sorting=self.sorting, tol=self.tol)

        fl = jax.vmap(one)(2.0 * jnp.pi * jnp.arange(N) / N)
        flat = lambda a: a.reshape(-1)                                  # noqa: E731
        n_unstable = jnp.sum(fl.n_unstable)
        return NodalFloquet(exponents=flat(fl.exponents), multipliers=flat(fl.multipliers), n_unstable=n_unstable,
                            stable=n_unstable == 0, centroid=flat(fl.centroid), period=fl.period[0],
                            nodal_diameter=jnp.repeat(jnp.arange(N), 2 * n))

    def branch_info(self, fl) -> dict:
        """What :func:`hbjax.stability` adds to ``info``: ``n_unstable_by_nd`` (n_points, N)."""
        nd = np.asarray(fl.nodal_diameter)[0]
        N = int(nd.max()) + 1
        mu = np.abs(np.asarray(fl.multipliers)).reshape(-1, N, len(nd) // N)
        return {"n_unstable_by_nd": np.sum(mu > 1.0 + self.tol, axis=-1)}
