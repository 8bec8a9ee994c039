"""Structures: finite-element models in (:mod:`._intake`, :mod:`._readers`, :mod:`._build`), reduction
(:mod:`._reduce`, public as :mod:`hbjax.reduce`), condensation onto the nonlinear DOFs (:mod:`._condense`) with
its Jacobians by structure (:mod:`._jacobian`; uncondensed: :mod:`._full`), and the DOF maps of elements
(:mod:`._dofs`)."""

from ._build import from_file as from_file, from_matrices as from_matrices
from ._readers import read_matrices as read_matrices
from ._reduce import ReducedModel as ReducedModel
from ._reduce import craig_bampton as craig_bampton, modal_truncation as modal_truncation
from ._condense import expand as expand, plan as plan, starts as starts, modal_concrete as modal_concrete
from ._dofs import restrict_element as restrict_element, support as support
from ._full import StructuredFRF as StructuredFRF, full_problem as full_problem

__all__ = ["from_matrices", "from_file", "read_matrices", "ReducedModel", "craig_bampton", "modal_truncation",
           "plan", "expand", "starts", "modal_concrete", "restrict_element", "support",
           "StructuredFRF", "full_problem"]
