r"""The generic second-order system, as an immutable pytree.

.. math::  M\ddot x + C\dot x + Kx + \sum_e f_e(x, \dot x, \omega t)
           = f_c \cos(\omega t) + f_s \sin(\omega t)

``M, C, K`` are ``(n, n)``; ``force`` (f_c) and ``force_sin`` (f_s) are n-vectors acting at the
fundamental harmonic. A model without forcing is *autonomous* (self-excited): its frequency is
an unknown of the HB problem.

A model made by a constructor in :mod:`hbjax.models` remembers the constructor and its keyword
parameters (``model.params``), so that any of them can be continued or differentiated:
``model.with_params(beta=1.3)`` rebuilds it, also with traced values inside ``jit``/``grad``.
"""

from __future__ import annotations

import importlib

from dataclasses import dataclass
from typing import Callable, Sequence

import jax.numpy as jnp
import numpy as np

from ._pytree import Pytree, is_concrete
from .elements.base import Element


class Model(Pytree):
    """``hb.Model(M, C, K, force, elements, force_sin=None, autonomous=None)``.

    **Arguments:**
    - ``M``, ``C``, ``K``: mass, damping and stiffness matrices (n×n, or scalars for one DOF).
    - ``force``: cosine forcing amplitudes (n,) at the fundamental; ``force_sin``: sine amplitudes.
    - ``elements``: nonlinear elements (:mod:`hbjax.elements`).
    - ``autonomous``: defaults to "no forcing given"; set it explicitly for a forced model whose
      forcing starts at zero.
    - ``dof_labels``: optional names of the DOFs (distinct strings), see :meth:`dof`.

    Finite-element matrices (dense or ``scipy.sparse``, modal or Rayleigh damping, files): :meth:`from_matrices`,
    :meth:`from_file` (:mod:`hbjax._structure`).
    """

    _data = ("M", "C", "K", "force", "force_sin", "elements", "params")
    _static = ("builder", "autonomous", "dof_labels")

    def __init__(
        self,
        M,
        C,
        K,
        force=None,
        elements: Sequence[Element] = (),
        *,
        force_sin=None,
        autonomous: bool | None = None,
        params: dict | None = None,
        builder: Callable | None = None,
        dof_labels: Sequence[str] | None = None,
    ):
        M, C, K = (jnp.atleast_2d(jnp.asarray(_dense(a), dtype=float)) for a in (M, C, K))
        n = M.shape[0]
        for name, A in (("M", M), ("C", C), ("K", K)):
            if A.shape != (n, n):
                raise ValueError(f"{name}: must be a square ({n}, {n}) matrix, got shape {A.shape}")
        fc = jnp.zeros(n) if force is None else jnp.broadcast_to(jnp.asarray(force, dtype=float), (n,))
        fs = jnp.zeros(n) if force_sin is None else jnp.broadcast_to(jnp.asarray(force_sin, dtype=float), (n,))
        elements = tuple(elements)
        for i, e in enumerate(elements):
            if not isinstance(e, Element):
                raise ValueError(f"elements[{i}]: expected an hbjax element, got {type(e).__name__}")
            w = getattr(e, "w", None)
            if w is not None and (jnp.ndim(w) not in (1, 2) or jnp.shape(w)[-1] != n):   # (n,) or one row per contact
                raise ValueError(f"elements[{i}].w: must have length n_dof = {n}, got shape {jnp.shape(w)}")
        if is_concrete(M, C, K, fc, fs):
            _check_matrices(np.asarray(M), np.asarray(C), np.asarray(K), np.asarray(fc), np.asarray(fs))
            if autonomous is None:
                autonomous = not (np.any(np.asarray(fc) != 0) or np.any(np.asarray(fs) != 0))
        if dof_labels is not None:
            dof_labels = resolve_labels(dof_labels, n)
        self._set(M=M, C=C, K=K, force=fc, force_sin=fs, elements=elements,
                  params=dict(params or {}), builder=builder, autonomous=bool(autonomous), dof_labels=dof_labels)

    @classmethod
    def from_matrices(cls, M, K, C=None, **kwargs) -> "Model":
        """A model from finite-element matrices: see :func:`hbjax._structure.from_matrices`."""
        return importlib.import_module("hbjax._structure").from_matrices(M, K, C, **kwargs)   # a lazy binding

    @classmethod
    def from_file(cls, path, **kwargs) -> "Model":
        """A model from a ``.mat``, ``.npz`` or ``.mtx`` file: see :func:`hbjax._structure.from_file`."""
        return importlib.import_module("hbjax._structure").from_file(path, **kwargs)

    def dof(self, label) -> int:
        """The index of a DOF given by its label (or an index, checked)."""
        return dof_index(self.dof_labels, self.n_dof, label)

    @property
    def n_dof(self) -> int:
        return self.M.shape[0]

    @property
    def degree(self) -> int | None:
        """Highest polynomial degree of the elements (1 if linear, None if any is non-polynomial)."""
        degrees = [e.degree for e in self.elements]
        if any(d is None for d in degrees):
            return None
        return max(degrees, default=1)

    @property
    def hysteretic(self) -> bool:
        return any(e.hysteretic for e in self.elements)

    def with_params(self, **values) -> "Model":
        """Rebuild from the constructor with some parameters changed (works on traced values)."""
        if self.builder is None:
            raise ValueError(
                "with_params: this model was built directly with hb.Model, so it has no named parameters; "
                "pass a function param -> Model to the continuation or optimiser instead"
            )
        unknown = set(values) - set(self.params)
        if unknown:
            raise ValueError(f"unknown parameter(s) {sorted(unknown)}; this model has {sorted(self.params)}")
        return self.builder(**{**self.params, **values})


def _dense(A):
    """A ``scipy.sparse`` matrix as a dense array (the uncondensed HB residual uses dense M, C, K)."""
    return A.toarray() if is_sparse(A) else A


def is_sparse(A) -> bool:
    """Whether ``A`` is a ``scipy.sparse`` matrix or array (scipy imported only if it already is)."""
    import sys

    sp = sys.modules.get("scipy.sparse")
    return sp is not None and sp.issparse(A)


def resolve_labels(labels, n: int) -> tuple[str, ...] | None:
    """``dof_labels`` as a tuple of n distinct strings (None stays None)."""
    if labels is None:
        return None
    out = tuple(str(v) for v in labels)
    if len(out) != n:
        raise ValueError(f"dof_labels: expected one label per DOF ({n}), got {len(out)}")
    if len(set(out)) != n:
        dup = sorted({v for v in out if out.count(v) > 1})[:5]
        raise ValueError(f"dof_labels: labels must be distinct, repeated: {dup}")
    return out


def dof_index(labels: Sequence[str] | None, n: int, dof) -> int:
    """The index of ``dof`` (an int in [0, n) or a label). ValueError naming ``dof``."""
    if isinstance(dof, (int, np.integer)) and not isinstance(dof, bool):
        if not 0 <= int(dof) < n:
            raise ValueError(f"dof: index {dof} out of range [0, {n})")
        return int(dof)
    if isinstance(dof, str):
        if labels is None:
            raise ValueError(f"dof: {dof!r} is a label, but this model has no dof_labels")
        try:
            return labels.index(dof)
        except ValueError:
            near = [v for v in labels if dof.split(".")[0] in v][:5]
            raise ValueError(f"dof: no DOF labelled {dof!r}" + (f" (similar: {near})" if near else "")) from None
    raise ValueError(f"dof: expected an index or a label, got {dof!r}")


def _check_matrices(M, C, K, fc, fs):
    for name, A in (("M", M), ("C", C), ("K", K), ("force", fc), ("force_sin", fs)):
        if not np.all(np.isfinite(A)):
            raise ValueError(f"{name}: all entries must be finite")
    sym = lambda A: np.allclose(A, A.T, rtol=1e-12, atol=1e-14 * (1 + np.abs(A).max()))
    if not sym(M):
        raise ValueError("M: must be symmetric")
    eig = np.linalg.eigvalsh(M)
    if eig.min() <= 0:
        raise ValueError(f"M: must be positive definite (masses > 0), smallest eigenvalue {eig.min():.3g}")


def model_constructor(*, static: tuple[str, ...] = ()) -> Callable:
    """Decorator for model constructors: the model remembers the constructor and its parameters.

    Parameters named in ``static`` (sizes, flags) are fixed; all others are numeric leaves in
    ``model.params`` that continuation, ``vmap`` and ``grad`` can reach.
    """
    import functools
    import inspect

    def decorate(fn: Callable) -> Callable:
        sig = inspect.signature(fn)

        @functools.wraps(fn)
        def build(*args, **kwargs):
            bound = sig.bind(*args, **kwargs)
            bound.apply_defaults()
            model = fn(**bound.arguments)
            fixed = tuple((k, bound.arguments[k]) for k in static)
            params = {k: jnp.asarray(v, dtype=float) for k, v in bound.arguments.items() if k not in static}
            return model.replace(params=params, builder=_Builder(build, fixed))

        return build

    return decorate


@dataclass(frozen=True)
class _Builder:
    """Hashable (constructor, static arguments) pair: equal builders share compiled code."""

    fn: Callable
    static_items: tuple

    def __call__(self, **numeric):
        return self.fn(**dict(self.static_items), **numeric)


def as_models(model) -> list[Model]:
    """``model`` (one :class:`Model`, or a list/tuple of them for a batch) as a non-empty list of models; a
    ValueError naming ``model`` otherwise."""
    models = list(model) if isinstance(model, (list, tuple)) else [model]
    if not models:
        raise ValueError("model: the batch of models is empty")
    for m in models:
        if not isinstance(m, Model):
            raise ValueError(f"model: expected hb.Model, got {type(m).__name__}")
    return models
