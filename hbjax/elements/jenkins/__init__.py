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
from ._loop_ffi import available as native_available, register as _register_loop
from ._contact_ffi import register as _register_contact
# the 2-D contact's exact coefficient matrices (hbjax.elements.contact2d): its own kernel behind the same switch
from ._contact_ffi import contact_matrices as contact_matrices, exact_available as contact_exact_available



__all__ = ["AbstractJenkins", "JenkinsAFT", "Jenkins", "JenkinsEvents", "jenkins", "griffin_describing_function",
           "native_available", "register_native", "contact_matrices", "contact_exact_available"]

# the trig-polynomial kernel, the root search and the sampled hysteresis, shared with the contact elements
# (hbjax.elements.unilateral, hbjax.elements.contact2d)
from ._trig import ProductIntegrals as ProductIntegrals, embed_matrix as embed_matrix, full_layout as full_layout
from ._trig import dmat as dmat, multiples as multiples, phi as phi, trig_eval as trig_eval
from ._loop import grid_roots as grid_roots
from ._aft import aft_hysteresis as aft_hysteresis


def register_native() -> None:
    """Register the native kernels of this family (the Jenkins loop search, the 2-D contact's matrices) with XLA
    (once per process; also before AOT executables load)."""
    _register_loop()
    _register_contact()
