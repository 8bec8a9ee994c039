"""The Jenkins (elastic dry friction) element family: :class:`AbstractJenkins` (``_base``: contact geometry,
the time-domain law) and its two implementations, :class:`Jenkins` (``_exact``: Fourier coefficients from the
stick/slip transition angles, ``_trig`` their closed forms) and :class:`JenkinsAFT` (``_aft``: alternating
frequency/time). The loop search that finds the transition angles is :mod:`._loop` (JAX) with its native twin
:mod:`._loop_kernel` (Numba) behind :mod:`._loop_ffi` (the ``jax.ffi`` calls)."""

from ._base import AbstractJenkins as AbstractJenkins
from ._aft import JenkinsAFT as JenkinsAFT
from ._exact import Jenkins as Jenkins, JenkinsEvents as JenkinsEvents, jenkins as jenkins
from ._exact import griffin_describing_function as griffin_describing_function
# the native loop search (Numba behind jax.ffi): whether it is used here, and its registration with XLA
from ._loop_ffi import available as native_available, register as register_native

__all__ = ["AbstractJenkins", "JenkinsAFT", "Jenkins", "JenkinsEvents", "jenkins", "griffin_describing_function",
           "native_available", "register_native"]

# the trig-polynomial kernel, the root search and the sampled hysteresis, shared with the contact elements
# (hbjax.elements.unilateral, hbjax.elements.contact2d)
from ._trig import ProductIntegrals as ProductIntegrals, embed_matrix as embed_matrix, full_layout as full_layout
from ._trig import dmat as dmat, multiples as multiples, phi as phi, trig_eval as trig_eval
from ._loop import grid_roots as grid_roots
from ._aft import aft_hysteresis as aft_hysteresis
