r"""Linear algebra of cyclic structures by nodal diameter: block-circulant matrices, the ZZENF diagram, exact linear
responses (tuned: one complex solve per harmonic; mistuned: the direct solve of the full assembly).

**Block-circulant matrices.** With the interface selections :math:`R x = x[\mathrm{right}]`, :math:`L x = x[\mathrm{left}]`
and the coupling matrix :math:`K_q = [[K_{aa}, K_{ab}], [K_{ba}, K_{bb}]]` on :math:`q_j = [Rx_j; Lx_{j+1}]`, the force
on sector j is :math:`D_0 x_j + D_{+} x_{j+1} + D_{-} x_{j-1}` with

.. math::  D_0 = K_s + R^TK_{aa}R + L^TK_{bb}L,\qquad D_+ = R^TK_{ab}L,\qquad D_- = L^TK_{ba}R = D_+^T,

so the full stiffness is block-circulant and a wave :math:`x_j = \hat x\,e^{ij\kappa}` (:math:`\kappa = 2\pi k/N`, nodal
diameter k: the full assembly's DFT over sectors) sees the Hermitian

.. math::  K(\kappa) = D_0 + D_+ e^{i\kappa} + D_- e^{-i\kappa}

(the same for C). The natural frequencies of nodal diameter k are :math:`\omega^2` of
:math:`K(\kappa)\hat x = \omega^2 M_s\hat x` (the ZZENF or "frequency vs nodal diameter" diagram); k and N−k give the
same frequencies (complex-conjugate shapes, a travelling-wave pair).

**Elements in the linear limit** (``dampers="stuck"``): each element contributes its small-amplitude tangent, from the
HB Jacobian of its first harmonic at a tiny motion (a stuck Jenkins contact: :math:`k_d w w^T`; a polynomial: its
linear coefficients); ``"free"`` leaves the elements out (a contact that slips freely transmits no stiffness).

**Exact linear forced response.** An engine-order force :math:`f(\theta + j\varphi)`, :math:`\hat f = f_c - i f_s`, on the
tuned disk gives :math:`\hat x_j = \hat x\,e^{ij\varphi}` with
:math:`[K(\varphi) + i\omega C(\varphi) - \omega^2 M_s]\hat x = \hat f` (harmonic 1 only: the linear response has no other).
"""

from __future__ import annotations

from functools import partial

import jax
import jax.numpy as jnp
import numpy as np

from ..fourier import HarmonicBasis
from .interface import Coupling

__all__ = ["element_tangent", "circulant_blocks", "nodal_matrices", "nodal_frequencies", "tw_linear_response",
           "full_linear_response", "full_tangent", "circulant_full",
           "jenkins_tangents"]



def element_tangent(element, n_loc: int):
    """``(K_e, C_e)`` (n_loc, n_loc) of one element at rest: the HB Jacobian of its first harmonic at a tiny motion
    :math:`\\varepsilon d\\cos\\theta` (ω = 1), symmetrised: K_e = ∂f_c1/∂c_1, C_e = −∂f_s1/∂c_1. Compiled once per
    element structure and size."""
    return _element_tangent(element, int(n_loc))


@partial(jax.jit, static_argnums=1)
def _element_tangent(element, n_loc: int):
    basis = HarmonicBasis((0, 1), n_loc, 8 if element.degree is None else max(8, 2 * (element.degree + 1) + 1))
    D = jnp.asarray(basis.D)
    d = jnp.linspace(1.0, 2.0, n_loc)

    def f1(v):
        Xm = jnp.zeros((basis.n_rows, n_loc)).at[1].set(v)
        F = element.fourier_force(basis, Xm, D @ Xm, 1.0)
        return F[1], F[2]

    Jc, Js = jax.jacfwd(f1)(1e-9 * d)
    sym = lambda A: 0.5 * (A + A.T)
    return sym(Jc), sym(-Js)


def _coupling_linear(coupling: Coupling, dampers: str):
    K, C = coupling.K, coupling.C
    if dampers == "stuck":
        for e in coupling.elements:
            Ke, Ce = element_tangent(e, 2 * coupling.n_interface)
            K, C = K + Ke, C + Ce
    return K, C


def _sector_linear(sector, dampers: str):
    K, C = sector.K, sector.C
    if dampers == "stuck":
        for e in sector.elements:
            Ke, Ce = element_tangent(e, sector.n_dof)
            K, C = K + Ke, C + Ce
    return K, C


def check_dampers(dampers: str) -> None:
    if dampers not in ("stuck", "free"):
        raise ValueError(f"dampers: 'stuck' (elements by their tangent at rest) or 'free' (elements left out), "
                         f"got {dampers!r}")


def circulant_blocks(sector, coupling: Coupling, dampers: str = "stuck"):
    """``{"K": (D0, D+, D-), "C": (...)}`` of the block-circulant full matrices (module notes), NumPy."""
    check_dampers(dampers)
    n, n_i = sector.n_dof, coupling.n_interface
    R = np.zeros((n_i, n))
    R[np.arange(n_i), list(coupling.right)] = 1.0
    L = np.zeros((n_i, n))
    L[np.arange(n_i), list(coupling.left)] = 1.0
    Kq, Cq = (np.asarray(a) for a in _coupling_linear(coupling, dampers))
    Ks, Cs = (np.asarray(a) for a in _sector_linear(sector, dampers))
    out = {}
    for name, S, Q in (("K", Ks, Kq), ("C", Cs, Cq)):
        aa, ab, ba, bb = Q[:n_i, :n_i], Q[:n_i, n_i:], Q[n_i:, :n_i], Q[n_i:, n_i:]
        out[name] = (S + R.T @ aa @ R + L.T @ bb @ L, R.T @ ab @ L, L.T @ ba @ R)
    return out


def nodal_matrices(blocks, kappa: float):
    """``(K(κ), C(κ))`` complex (n, n) from :func:`circulant_blocks`."""
    z = np.exp(1j * kappa)
    return tuple(b[0] + b[1] * z + b[2] / z for b in (blocks["K"], blocks["C"]))


def nodal_frequencies(sector, coupling: Coupling, n_sectors: int, dampers: str = "stuck") -> np.ndarray:
    """(N, n): the natural frequencies of nodal diameter k = 0..N−1 (rows), ascending, in the model's units (rad per
    unit time): :math:`\\omega^2` of :math:`K(2\\pi k/N)\\hat x = \\omega^2 M_s \\hat x`."""
    blocks = circulant_blocks(sector, coupling, dampers)
    Lc = np.linalg.cholesky(np.asarray(sector.M))
    Li = np.linalg.inv(Lc)
    out = []
    for k in range(n_sectors):
        K = nodal_matrices(blocks, 2 * np.pi * k / n_sectors)[0]
        lam = np.linalg.eigvalsh(Li @ K @ Li.T)
        out.append(np.sqrt(np.maximum(lam, 0.0)))
    return np.array(out)


def tw_linear_response(sector, coupling: Coupling, phase: float, omega, dampers: str = "stuck") -> np.ndarray:
    """Complex sector amplitudes (len(ω), n) of the engine-order response of the tuned disk (module notes);
    sector j's are these times :math:`e^{ij\\varphi}`."""
    blocks = circulant_blocks(sector, coupling, dampers)
    K, C = nodal_matrices(blocks, phase)
    M = np.asarray(sector.M)
    f = np.asarray(sector.force) - 1j * np.asarray(sector.force_sin)
    return np.array([np.linalg.solve(K + 1j * w * C - w * w * M, f) for w in np.atleast_1d(omega)])


def circulant_full(blocks, n_sectors: int) -> np.ndarray:
    """The full block-circulant matrix (N·n, N·n), sector-major, from one set of blocks ``(D0, D+, D-)``: block (j, j)
    is D0, (j, j+1) is D+, (j, j−1) is D− (indices modulo N)."""
    P = np.roll(np.eye(int(n_sectors)), 1, axis=1)             # P[j, j+1] = 1
    D0, Dp, Dm = blocks
    return np.kron(np.eye(int(n_sectors)), D0) + np.kron(P, Dp) + np.kron(P.T, Dm)


def jenkins_tangents(sector, coupling: Coupling):
    """``(K_s, K_q)``: the stuck tangents of the Jenkins contacts alone, on the sector (n, n) and on the interface
    vector q (2n_i, 2n_i): what a relative deviation of every contact stiffness of one blade adds, per unit."""
    from ..elements.jenkins import AbstractJenkins

    Ks = sum((element_tangent(e, sector.n_dof)[0] for e in sector.elements if isinstance(e, AbstractJenkins)),
             np.zeros((sector.n_dof, sector.n_dof)))
    n_q = 2 * coupling.n_interface
    Kq = sum((element_tangent(e, n_q)[0] for e in coupling.elements if isinstance(e, AbstractJenkins)),
             np.zeros((n_q, n_q)))
    return np.asarray(Ks), np.asarray(Kq)


def full_tangent(model, dampers: str = "stuck"):
    """``(K, C)`` of a plain (full) model with its elements by their tangents at rest (or left out: "free")."""
    check_dampers(dampers)
    K, C = model.K, model.C
    if dampers == "stuck":
        for e in model.elements:
            Ke, Ce = element_tangent(e, model.n_dof)
            K, C = K + Ke, C + Ce
    return np.asarray(K), np.asarray(C)


def full_linear_response(model, omega, dampers: str = "stuck") -> np.ndarray:
    """Complex amplitudes (len(ω), n) of a plain (e.g. mistuned full) model's linear forced response at ω: the
    direct solve :math:`[K + i\\omega C - \\omega^2 M]\\hat x = f_c - i f_s`."""
    K, C = full_tangent(model, dampers)
    M = np.asarray(model.M)
    f = np.asarray(model.force) - 1j * np.asarray(model.force_sin)
    return np.array([np.linalg.solve(K + 1j * w * C - w * w * M, f) for w in np.atleast_1d(omega)])
