r"""The uncondensed forced response of a large model with its Jacobian formed as a matrix (issue 29: many
contacts, where condensation does not pay).

:class:`StructuredFRF` is :class:`hbjax.ForcedFRF` with :meth:`~StructuredFRF.value_and_jacobian`: the residual
:func:`hbjax._residual.hb_residual` and

.. math::  \frac{\partial R}{\partial X} = I\otimes K + \omega D\otimes C + \omega^2 D^2\otimes M
           + \sum_i G_i \otimes w_i w_i^T ,

the linear part in closed form (:func:`._jacobian.linear_dense`), each Jenkins contact's ``(n_rows, n_rows)``
block :math:`G_i` by forward mode over that contact alone, scattered onto its own DOFs
(:func:`._jacobian.elements_dense`); the ω-column is one tangent of the residual. Forward mode over all
``n·n_rows`` unknowns (``jax.jacfwd``, what Newton does otherwise) costs ``n·n_rows`` tangents of the whole
residual, each through every contact's AFT. :func:`full_problem` picks it for models of at least
:data:`MIN_UNKNOWNS` unknowns; the branch is the same (Newton's iterates are the same to rounding).
"""

from __future__ import annotations

import jax
import jax.numpy as jnp

from .._problem import ForcedFRF
from .._pytree import is_concrete
from .._residual import hb_residual
from ..fourier import HarmonicBasis
from ..model import Model
from ._jacobian import contact_maps, elements_dense, linear_dense

__all__ = ["MIN_UNKNOWNS", "StructuredFRF", "full_problem"]

#: the Jacobian as a matrix from this many unknowns (below, forward mode is as fast and compiles less)
MIN_UNKNOWNS = 256


class StructuredFRF(ForcedFRF):
    """:class:`hbjax.ForcedFRF` whose Jacobian is formed by structure (module docstring); ``maps``: the elements'
    contact DOFs (:func:`._jacobian.contact_maps`)."""

    _data = ("model",)
    _static = ("basis", "maps")

    def __init__(self, model: Model, basis: HarmonicBasis):
        self._set(model=model, basis=basis, maps=contact_maps(model.elements))

    def value_and_jacobian(self, z, lam, ref):
        """``(R, ∂R/∂X, ∂R/∂ω)`` (module docstring)."""
        lam = jnp.asarray(lam, dtype=float)
        m, basis = self.model, self.basis
        r, r_w = jax.jvp(lambda w: hb_residual(m, basis, z, w), (lam,), (jnp.ones_like(lam),))
        J4 = elements_dense(linear_dense(basis, m.M, m.C, m.K, lam), m.elements, self.maps, basis,
                            basis.as_matrix(z), lam)
        n = basis.n_coef
        return r, J4.reshape(n, n), r_w


def full_problem(model: Model, basis: HarmonicBasis) -> ForcedFRF:
    """The forced-response problem of ``model`` uncondensed: :class:`StructuredFRF` from :data:`MIN_UNKNOWNS`
    unknowns on a concrete model, :class:`hbjax.ForcedFRF` otherwise."""
    if basis.n_coef >= MIN_UNKNOWNS and is_concrete(model.elements):
        return StructuredFRF(model, basis)
    return ForcedFRF(model, basis)
