"""Elements in other coordinates: which DOFs an element touches, and the element in reduced or condensed
coordinates.

An element of :class:`hbjax.elements.RelativeElement` acts through its fields over the DOFs only: the direction(s)
``w`` (``(n,)`` or ``(m, n)``) and, for the Jenkins elements, the normal-load ``coupling`` (same shape). Its force
depends on ``x`` only through ``w·x`` (and ``coupling·x``) and pushes back along them, so in coordinates ``x = T q``
the same element with ``w T`` (and ``coupling T``) gives the generalized force :math:`T^T f` exactly. Other
elements (a user's ``time_force`` on the whole ``x``) are not mapped: :func:`support` returns None for them.
"""

from __future__ import annotations

import jax.numpy as jnp
import numpy as np

from ..elements.base import RelativeElement

__all__ = ["DOF_FIELDS", "support", "map_element", "map_elements"]

#: element fields whose last axis runs over the DOFs
DOF_FIELDS = ("w", "coupling")


def _fields(e):
    return [k for k in DOF_FIELDS if k in type(e)._data and getattr(e, k, None) is not None]


def support(elements, n: int) -> np.ndarray | None:
    """The sorted DOF indices that any element touches (a nonzero entry of a DOF field), or None when an element
    is not a :class:`RelativeElement` (its force may depend on every DOF) or its fields are traced."""
    used = np.zeros(n, dtype=bool)
    for e in elements:
        if not isinstance(e, RelativeElement):
            return None
        for k in _fields(e):
            try:
                a = np.asarray(getattr(e, k))
            except Exception:          # a tracer: the support is not known in Python
                return None
            used |= np.any(np.atleast_2d(a) != 0, axis=0)
    return np.flatnonzero(used)


def map_element(e, T):
    """The element in coordinates q with x = T q (T (n, r)): its DOF fields times T."""
    T = jnp.asarray(T)
    return e.replace(**{k: jnp.asarray(getattr(e, k)) @ T for k in _fields(e)})


def map_elements(elements, T) -> tuple:
    for i, e in enumerate(elements):
        if not isinstance(e, RelativeElement):
            raise ValueError(f"elements[{i}]: only elements acting through w (hb.elements.RelativeElement) can be "
                             f"written in reduced coordinates, got {type(e).__name__}")
    return tuple(map_element(e, T) for e in elements)


def restrict_element(e, dofs):
    """The element on the DOFs ``dofs`` only (its DOF fields' columns ``dofs``)."""
    idx = jnp.asarray(np.asarray(dofs, dtype=int))
    return e.replace(**{k: jnp.asarray(getattr(e, k))[..., idx] for k in _fields(e)})
