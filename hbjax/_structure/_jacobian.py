r"""Jacobians by structure for the condensed problem (:mod:`._condense`): the linear blocks in closed form, each
friction contact's Jacobian in its own coordinates, automatic differentiation only inside a contact.

The condensed residual :math:`R(X, \omega) = \mathcal{R}\big(Z_N(h\omega)(\hat x_h - \hat x^{lin}_h)\big)
+ \sum_e F_e(X)` has, in the direction :math:`\dot X` (coefficient matrix over the |N| DOFs),

.. math::  \dot R = \mathcal{R}\big(Z_N(h\omega)\,\dot{\hat x}_h\big)
           + \sum_{i} \big(G_i\, \dot X w_i\big)\, w_i^T ,\qquad G_i = \frac{\partial T_i}{\partial u_i}

with :math:`u_i = X w_i` the basis-layout coefficients of contact i's relative displacement and :math:`T_i` the
coefficients of its force (:class:`hbjax.elements.jenkins._base.AbstractJenkins`). :math:`G_i` is one
``(n_rows, n_rows)`` block per contact, by forward mode over that contact alone (vmapped over the contacts), so
the Jacobian of m contacts costs m·n_rows single-contact tangents instead of :math:`m \cdot n_{rows}` tangents of
all m contacts; the linear part is block diagonal in the harmonics (one complex |N|² block each). The
ω-column is one tangent of the primal residual. Newton's forward-mode Jacobian (``jax.jacfwd`` over
``[X, ω]``) sees only these products (a ``custom_jvp``: the blocks are formed once, from the primals, and each
tangent column is applied to them). Elements other than the Jenkins ones without a normal-load coupling keep
their own forward-mode derivative.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np
from jax.custom_derivatives import SymbolicZero

from .._pytree import is_concrete
from ..elements.jenkins import AbstractJenkins
from ..fourier import HarmonicBasis

__all__ = ["structured", "contact_blocks", "residual", "to_complex", "from_complex", "contact_maps",
           "linear_dense", "condensed_dense", "elements_dense"]


def structured(e) -> bool:
    """Whether element e's Jacobian is taken contact by contact: a Jenkins element whose normal load does not
    depend on the motion (no ``coupling``)."""
    return isinstance(e, AbstractJenkins) and is_concrete(e.coupling) and not np.any(np.asarray(e.coupling))


def _embedding(basis: HarmonicBasis, P: int) -> np.ndarray:
    """``(2P+1, n_rows)``: basis-layout rows into the Jenkins elements' full layout (1, cos θ, sin θ, … sin Pθ)."""
    A = np.zeros((2 * P + 1, basis.n_rows))
    for r, (h, s) in enumerate(zip(basis.row_harmonic, basis.row_is_sin)):
        A[0 if h == 0 else 2 * h - 1 + int(s), r] = 1.0
    return A


def to_complex(basis: HarmonicBasis, Xm):
    """Coefficient matrix (..., n_rows, n) → complex amplitudes (..., nh, n), x̂_h = c_h − i s_h."""
    cos = np.array([basis.cos_row(h) for h in basis.harmonics])
    sin = np.array([basis.sin_row(h) if h else 0 for h in basis.harmonics])
    has = jnp.asarray([h > 0 for h in basis.harmonics])[:, None]
    return Xm[..., cos, :] - 1j * jnp.where(has, Xm[..., sin, :], 0.0)


def from_complex(basis: HarmonicBasis, Xh):
    """Inverse of :func:`to_complex`: rows c_h = Re x̂_h, s_h = −Im x̂_h."""
    rows = []
    for k, h in enumerate(basis.harmonics):
        rows.append(Xh[..., k, :].real)
        if h:
            rows.append(-Xh[..., k, :].imag)
    return jnp.stack(rows, axis=-2)




def contact_blocks(e, basis, Xm):
    """``G (m, n_rows, n_rows)``: d(force coefficients of contact i)/d(coefficients of u_i), for every contact."""
    P = e.degree_of(basis)
    E = jnp.asarray(_embedding(basis, P))
    U, S, _ = e.trig_coeffs(basis, Xm)
    W, kd = e.contact_arrays()[:2]
    u = Xm @ W.T                                     # (n_rows, m)

    def one(ui, si, ki):
        return jax.jacfwd(lambda v: e.contact_coefficients(basis, (E @ v)[None], si[None], ki[None], P)[0])(ui)

    return jax.vmap(one)(u.T, S, kd)


# -- the Jacobian as a matrix (Newton's value_and_jac): no forward mode over all unknowns --------------------------
def contact_maps(elements) -> tuple:
    """Per element, decided in Python on the concrete model (inside the compiled continuation the elements'
    fields are tracers): None (its Jacobian by forward mode over the coefficients) or, for a Jenkins element
    without coupling, ``(idx, mask)``: each contact's nonzero DOFs ``idx (m, k)`` (k = the most any contact has;
    padded with 0 where ``mask`` is 0), as nested tuples (static, hashable)."""
    out = []
    for e in elements:
        if not is_concrete(e) or not structured(e):
            out.append(None)
            continue
        W = np.atleast_2d(np.asarray(e.contact_arrays()[0]))
        nz = W != 0
        k = max(int(nz.sum(axis=1).max()), 1)
        idx = np.zeros((W.shape[0], k), dtype=int)
        mask = np.zeros((W.shape[0], k))
        for i, row in enumerate(nz):
            cols = np.flatnonzero(row)
            idx[i, :cols.size], mask[i, :cols.size] = cols, 1.0
        out.append((tuple(map(tuple, idx.tolist())), tuple(map(tuple, mask.tolist()))))
    return tuple(out)


def _selectors(basis: HarmonicBasis):
    r"""``(Sr, Si)`` (nh, n_rows, n_rows): the real form of a complex block per harmonic in the basis layout,
    :math:`[c_h; s_h]` rows of :math:`\mathcal{R}(Z(c_h - i s_h))` = ``[[Re Z, Im Z], [−Im Z, Re Z]]``."""
    nh, nr = len(basis.harmonics), basis.n_rows
    Sr, Si = np.zeros((nh, nr, nr)), np.zeros((nh, nr, nr))
    for k, h in enumerate(basis.harmonics):
        c = basis.cos_row(h)
        Sr[k, c, c] = 1.0
        if h:
            s = basis.sin_row(h)
            Sr[k, s, s] = 1.0
            Si[k, c, s], Si[k, s, c] = 1.0, -1.0
    return Sr, Si


def condensed_dense(basis: HarmonicBasis, Z):
    """``(n_rows, |N|, n_rows, |N|)``: the condensed linear part's Jacobian from the blocks Z (nh, |N|, |N|)."""
    Sr, Si = _selectors(basis)
    return jnp.einsum("kab,kpq->apbq", Sr, Z.real) + jnp.einsum("kab,kpq->apbq", Si, Z.imag)


def linear_dense(basis: HarmonicBasis, M, C, K, omega):
    r"""``(n_rows, n, n_rows, n)``: :math:`\partial R/\partial X` of :math:`XK^T + \omega DXC^T
    + \omega^2D^2XM^T` (:func:`hbjax._residual.hb_residual`), i.e. :math:`I\otimes K + \omega D\otimes C
    + \omega^2 D^2\otimes M` in the basis layout."""
    D = np.asarray(basis.D)
    out = jnp.einsum("ab,pq->apbq", np.eye(basis.n_rows), K) + omega * jnp.einsum("ab,pq->apbq", D, C)
    return out + (omega * omega) * jnp.einsum("ab,pq->apbq", D @ D, M)


def elements_dense(J4, elements, maps, basis: HarmonicBasis, Xm, lam):
    r"""``J4`` plus every element's :math:`\partial F_e/\partial X`: a structured Jenkins element (``maps``,
    :func:`contact_maps`) as :math:`\sum_i G_i \otimes w_iw_i^T` scattered onto its contacts' DOFs only (m·k²
    blocks of ``(n_rows, n_rows)``, :func:`contact_blocks`), any other by forward mode over X."""
    for e, mp in zip(elements, maps):
        if mp is None:
            f = lambda X, e=e: e.fourier_force(basis, X, lam * (jnp.asarray(basis.D) @ X), lam)  # noqa: E731
            J4 = J4 + jax.jacfwd(f)(Xm)
            continue
        idx, mask = np.asarray(mp[0]), np.asarray(mp[1])
        W = e.contact_arrays()[0]
        val = jnp.take_along_axis(W, jnp.asarray(idx), axis=1) * mask              # (m, k)
        G = contact_blocks(e, basis, Xm)                                             # (m, n_rows, n_rows)
        V = G[:, None, None] * (val[:, :, None] * val[:, None, :])[..., None, None]  # (m, k, k, n_rows, n_rows)
        J4 = J4.at[:, idx[:, :, None], :, idx[:, None, :]].add(V)
    return J4


def _zero(t):
    return t is None or isinstance(t, SymbolicZero)


@jax.custom_jvp
def residual(z, lam, problem):
    """The condensed residual (``problem._plain_residual``) with the structured forward-mode derivative."""
    return problem._plain_residual(z, lam)


def _residual_jvp(primals, tangents):
    z, lam, problem = primals
    dz, dlam, dprob = tangents
    out = problem._plain_residual(z, lam)
    basis = problem.basis
    Xm = basis.as_matrix(z)
    tan = jnp.zeros_like(out)
    if not _zero(dz):
        tan = tan + _apply_z(problem, Xm, lam, basis.as_matrix(dz))
    if not _zero(dlam):            # the ω column, once from the primals (under jacfwd only dλ is batched)
        r_w = jax.jvp(lambda w: problem._plain_residual(z, w), (lam,), (jnp.ones_like(lam),))[1]
        tan = tan + r_w * dlam
    leaves = jax.tree_util.tree_leaves(dprob, is_leaf=lambda t: t is None or isinstance(t, SymbolicZero))
    if not all(_zero(t) for t in leaves):         # model-parameter tangents (implicit differentiation)
        dprob = jax.tree_util.tree_map(lambda p, t: jnp.zeros_like(p) if _zero(t) else t, problem, dprob,
                                       is_leaf=lambda t: t is None or isinstance(t, SymbolicZero))
        tan = tan + jax.jvp(lambda p: p._plain_residual(z, lam), (problem,), (dprob,))[1]
    return out, tan


residual.defjvp(_residual_jvp, symbolic_zeros=True)


def _apply_z(problem, Xm, lam, dXm):
    """∂R/∂X · dX (module docstring), as a vector."""
    basis = problem.basis
    Z, _ = problem.linear_blocks(lam)
    dR = from_complex(basis, jnp.einsum("kab,kb->ka", Z, to_complex(basis, dXm)))
    for e, mp in zip(problem.model.elements, problem.maps):
        if mp is not None:
            G = contact_blocks(e, basis, Xm)
            W = e.contact_arrays()[0]
            dT = jnp.einsum("mab,bm->am", G, dXm @ W.T)
            dR = dR + dT @ W
        else:
            f = lambda X, e=e: e.fourier_force(basis, X, lam * (jnp.asarray(basis.D) @ X), lam)  # noqa: E731
            dR = dR + jax.jvp(f, (Xm,), (dXm,))[1]
    return basis.as_vector(dR)
