r"""What every Floquet method is and returns: :class:`AbstractFloquetMethod`, :class:`Floquet`, and the batched
passes over the rows of a branch (:func:`floquet_points`, :func:`floquet_rows`).

A method (:class:`hbjax.Hill`, :class:`hbjax.Monodromy`, :class:`hbjax.Saltation`) is a frozen dataclass, hashable,
so that it is a static argument of the compiled passes. It provides ``floquet_point(problem, y)`` (pure JAX: the
:class:`Floquet` result of one point ``y = [z, λ]``), ``check(problem)`` (Python: raise ValueError where the method
does not apply) and ``resolved(problem, Y)`` (the method with its problem-dependent choices made, e.g. Hill's
parity split). Its ``tol`` is the margin of the stability test :math:`|μ| > 1 + tol`.
"""

from __future__ import annotations

import abc
from functools import partial

import jax
import jax.numpy as jnp
import numpy as np

from .._jit import jit
from .._problem import AbstractProblem
from .._pytree import Pytree

__all__ = ["AbstractFloquetMethod", "Floquet", "floquet_points", "floquet_rows", "BLOCK", "resolved"]


class Floquet(Pytree):
    """Floquet result of one periodic solution (or a batch: leading axis).

    - ``exponents`` (m,) complex: the selected Floquet exponents Λ [1/time], ``m = 2n`` (forced)
      or ``2n − 1`` (autonomous, trivial exponent removed), ordered by decreasing ``|μ|``;
    - ``multipliers`` (m,) complex: ``μ = exp(Λ T)``, ``T = 2π/ω``;
    - ``n_unstable``: number of multipliers with ``|μ| > 1 + tol``; ``stable``: ``n_unstable == 0``;
    - ``centroid`` (m,): spectral centroid ``k̄`` of the selected eigenvectors (≈ 0 when well resolved);
    - ``period``: T.
    """

    _data = ("exponents", "multipliers", "n_unstable", "stable", "centroid", "period")


class AbstractFloquetMethod(abc.ABC):
    """Base of the Floquet methods (module notes). Subclasses are frozen dataclasses with a field ``tol``; their
    ``__post_init__`` calls :meth:`check_tol`."""

    tol: float

    def check_tol(self) -> None:
        """ValueError unless ``tol`` is a finite number ≥ 0."""
        if not (isinstance(self.tol, (int, float)) and np.isfinite(self.tol) and self.tol >= 0):
            raise ValueError(f"tol: must be a finite number >= 0, got {self.tol!r}")

    def check(self, problem) -> None:
        """Raise ValueError where this method does not apply to ``problem`` (default: it applies)."""
        return None

    def resolved(self, problem: AbstractProblem, Y) -> "AbstractFloquetMethod":
        """This method with its problem-dependent choices made for the rows ``Y`` of ``problem`` (default: none)."""
        return self

    @abc.abstractmethod
    def floquet_point(self, problem: AbstractProblem, y) -> Floquet:
        """The Floquet result of the point ``y = [z, λ]`` of ``problem`` (pure JAX)."""

    def from_multipliers(self, mu, omega, ok=True) -> Floquet:
        """The :class:`Floquet` of multipliers ``mu`` (no spectral centroid: zeros) at frequency ω; ``ok`` False
        (traced) marks a point whose multipliers could not be computed (not stable)."""
        T = 2.0 * jnp.pi / omega
        n_unstable = jnp.sum(jnp.abs(mu) > 1.0 + self.tol)
        return Floquet(exponents=jnp.log(mu.astype(complex)) / T, multipliers=mu, n_unstable=n_unstable,
                       stable=ok & (n_unstable == 0), centroid=jnp.zeros(mu.shape[0]), period=T)


def resolved(method, problem: AbstractProblem, Y):
    """``method`` with its problem-dependent choices made (:meth:`AbstractFloquetMethod.resolved`; a duck-typed
    method without ``resolved`` as it is)."""
    resolve = getattr(method, "resolved", None)
    return resolve(problem, Y) if resolve is not None else method


@partial(jit, static_argnames=("method",))
def floquet_points(problem: AbstractProblem, Y, method) -> Floquet:
    """``method.floquet_point`` at every row of ``Y`` (one vmapped, compiled pass)."""
    return jax.vmap(lambda y: method.floquet_point(problem, y))(Y)


BLOCK = 32  # rows per compiled Floquet pass: every branch length reuses one executable


def floquet_rows(problem: AbstractProblem, Y, method) -> Floquet:
    """Floquet results (NumPy) for the rows ``Y`` (n, nz+1) of ``problem`` with ``method``, in blocks of
    :data:`BLOCK` rows (the last one padded), each one vmapped compiled call."""
    method.check(problem)
    Y = np.asarray(Y)
    method = resolved(method, problem, Y)
    n = len(Y)
    Yp = np.concatenate([Y, np.repeat(Y[-1:], -n % BLOCK, axis=0)])
    parts = [floquet_points(problem, jnp.asarray(Yp[i:i + BLOCK]), method) for i in range(0, len(Yp), BLOCK)]
    return jax.tree_util.tree_map(lambda *v: np.concatenate([np.asarray(a) for a in v])[:n], *parts)
