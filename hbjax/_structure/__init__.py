"""Structures: finite-element models in (:mod:`._intake`, :mod:`._readers`, :mod:`._build`), reduction
(:mod:`hbjax.reduce`) and condensation onto the nonlinear DOFs (:mod:`._condense`)."""

from ._build import from_file as from_file, from_matrices as from_matrices
from ._readers import read_matrices as read_matrices

__all__ = ["from_matrices", "from_file", "read_matrices"]
