"""A small immutable-pytree base: fields listed as data (JAX leaves) or static (part of the tree structure).

Unflattening bypasses ``__init__``, so constructors may validate and convert their inputs without
ever seeing tracers or placeholder leaves from JAX transformations.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np


class Pytree:
    """Subclass and declare ``_data = ("a", "b")`` and ``_static = ("n",)``; the subclass is registered."""

    _data: tuple[str, ...] = ()
    _static: tuple[str, ...] = ()

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        jax.tree_util.register_pytree_with_keys(
            cls,
            lambda obj: (
                [(jax.tree_util.GetAttrKey(k), getattr(obj, k)) for k in cls._data],
                tuple(getattr(obj, k) for k in cls._static),
            ),
            lambda aux, children: cls._rebuild(children, aux),
            flatten_func=lambda obj: (
                [getattr(obj, k) for k in cls._data],
                tuple(getattr(obj, k) for k in cls._static),
            ),
        )

    def __init__(self, **fields):
        missing = set(self._data) | set(self._static)
        missing -= set(fields)
        if missing or set(fields) - set(self._data) - set(self._static):
            raise TypeError(f"{type(self).__name__}: expected fields {self._data + self._static}, got {sorted(fields)}")
        self._set(**fields)

    @classmethod
    def _rebuild(cls, children, aux):
        obj = object.__new__(cls)
        for k, v in zip(cls._data, children):
            object.__setattr__(obj, k, v)
        for k, v in zip(cls._static, aux):
            object.__setattr__(obj, k, v)
        return obj

    def __setattr__(self, key, value):
        raise AttributeError(f"{type(self).__name__} is immutable; use .replace({key}=...)")

    def _set(self, **fields):
        for k, v in fields.items():
            object.__setattr__(self, k, v)

    def replace(self, **changes):
        """A copy with some fields changed (no validation: meant for use inside transformations)."""
        unknown = set(changes) - set(self._data) - set(self._static)
        if unknown:
            raise ValueError(f"{type(self).__name__}.replace: unknown fields {sorted(unknown)}")
        children = [changes.get(k, getattr(self, k)) for k in self._data]
        aux = tuple(changes.get(k, getattr(self, k)) for k in self._static)
        return type(self)._rebuild(children, aux)

    def __repr__(self):
        parts = [f"{k}={_short(getattr(self, k))}" for k in (*self._data, *self._static)]
        return f"{type(self).__name__}({', '.join(parts)})"


def _short(v):
    if hasattr(v, "shape") and getattr(v, "size", 0) > 6:
        return f"array{tuple(v.shape)}"
    if isinstance(v, (np.ndarray, jax.Array)):
        return np.array2string(np.asarray(v), precision=4, separator=",")
    return repr(v)


def is_concrete(*values) -> bool:
    """True when every value is a plain number/array (not a tracer): only then can Python validate it."""
    for v in jax.tree_util.tree_leaves(values):
        if isinstance(v, jax.core.Tracer):
            return False
    return True


def stack(trees):
    """Stack pytrees with equal structure along a new leading axis (a batch of models or problems)."""
    return jax.tree_util.tree_map(lambda *xs: jnp.stack([jnp.asarray(x) for x in xs]), *trees)
