"""``hb.reduce``: reduction of finite-element models to a few coordinates (implementation in
:mod:`hbjax._structure._reduce`): :func:`craig_bampton`, :func:`modal_truncation`; both return a
:class:`ReducedModel` (a :class:`hbjax.Model` with the recovery matrix to every physical DOF)."""

from .._structure import ReducedModel as ReducedModel
from .._structure import craig_bampton as craig_bampton, modal_truncation as modal_truncation

__all__ = ["ReducedModel", "craig_bampton", "modal_truncation"]
