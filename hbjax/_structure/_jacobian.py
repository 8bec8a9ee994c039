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
from jax.custom_derivatives import SymbolicZero

from ..elements.jenkins._trig import embed_matrix
from ..elements.jenkins._base import AbstractJenkins, _known_zero

__all__ = ["structured", "contact_blocks", "residual"]


def structured(e) -> bool:
    """Whether element e's Jacobian is taken contact by contact: a Jenkins element whose normal load does not
    depend on the motion (no ``coupling``)."""
    return isinstance(e, AbstractJenkins) and _known_zero(e.coupling)


def contact_blocks(e, basis, Xm):
    """``G (m, n_rows, n_rows)``: d(force coefficients of contact i)/d(coefficients of u_i), for every contact."""
    P = e.degree_of(basis)
    E = jnp.asarray(embed_matrix(basis, P))
    U, S, _ = e.trig_coeffs(basis, Xm)
    W, kd = e.contact_arrays()[:2]
    u = Xm @ W.T                                     # (n_rows, m)

    def one(ui, si, ki):
        return jax.jacfwd(lambda v: e.contact_coefficients(basis, (E @ v)[None], si[None], ki[None], P)[0])(ui)

    return jax.vmap(one)(u.T, S, kd)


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
    from ._condense import _from_complex, _to_complex

    basis = problem.basis
    Z, _ = problem.linear_blocks(lam)
    dR = _from_complex(basis, jnp.einsum("kab,kb->ka", Z, _to_complex(basis, dXm)))
    for e in problem.model.elements:
        if structured(e):
            G = contact_blocks(e, basis, Xm)
            W = e.contact_arrays()[0]
            dT = jnp.einsum("mab,bm->am", G, dXm @ W.T)
            dR = dR + dT @ W
        else:
            f = lambda X, e=e: e.fourier_force(basis, X, lam * (jnp.asarray(basis.D) @ X), lam)  # noqa: E731
            dR = dR + jax.jvp(f, (Xm,), (dXm,))[1]
    return basis.as_vector(dR)
