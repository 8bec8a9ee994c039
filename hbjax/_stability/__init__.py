"""Floquet stability (private: :mod:`hbjax` re-exports the public names).

- :mod:`._base`: :class:`AbstractFloquetMethod` (what every method provides), :class:`Floquet` (its result) and
  the batched passes over the rows of a branch;
- the methods: :mod:`._hill` (:class:`Hill`, Hill's method in the frequency domain), :mod:`._monodromy`
  (:class:`Monodromy`, the monodromy matrix of a smooth orbit) and :mod:`._saltation` (:class:`Saltation`, the
  exact monodromy of an orbit with Jenkins friction contacts), :mod:`._arnoldi` (:class:`HillArnoldi`, Hill's
  exponents nearest a shift at structural scale, without the dense Hill matrix);
- :mod:`._along_branch`: :func:`stability` and :func:`locate_events` along a branch, and the default method per
  model.
"""

from ._base import AbstractFloquetMethod as AbstractFloquetMethod, Floquet as Floquet
from ._hill import Hill as Hill, floquet as floquet
from ._monodromy import Monodromy as Monodromy
from ._saltation import Saltation as Saltation
from ._arnoldi import HillArnoldi as HillArnoldi
from ._along_branch import stability as stability, locate_events as locate_events
from ._along_branch import default_floquet_method as default_floquet_method
