r"""The Jenkins loop search (:func:`._loop.find_loop`) as one native CPU kernel.

:func:`~._loop.find_loop` is a few hundred small XLA kernels (grid brackets, lanes, two
``while_loop`` Newton refinements, small reductions): on a CPU their launch cost, not their
arithmetic, made one evaluation of the exact element ~100 µs. This module runs the *same algorithm*
(the same grid, the same Hermite brackets and starts, the same safeguarded Newton steps and stopping
rules, the same loop and slip-start selection; the module notes of :mod:`._loop` derive it)
as scalar loops compiled by Numba and called from the XLA program through the typed FFI
(``jax.ffi.ffi_call``): one kernel per call, a few µs.

The kernel also returns the closed form's matrices at the loop's angles, :math:`c_T = k_d A U + B S`
(:func:`loop_matrices`), so the element's value and first derivatives are two small products; it is never
differentiated (stop_gradient-ed inputs), and second derivatives move the angles in the JAX closed form
(:func:`._exact._matrix_coefficients`). A second kernel marches :class:`~._aft.JenkinsAFT`'s sampled
hysteresis and returns its A, B the same way (:func:`aft_matrices`). The kernels are used on the CPU backend
(:func:`available`); elsewhere (GPU) and with ``HBJAX_NATIVE_SEARCH=0`` the elements trace the JAX versions
(:func:`~._loop.find_loop`, :func:`._exact._loop_coefficients`, :func:`._aft.aft_hysteresis`).
``tests/test_loop_native.py`` checks both give the same numbers on random cases.

**The FFI bridge** (:mod:`hbjax._native`, :mod:`hbjax._native._ffi`). Inputs (float64, broadcast to one batch
shape ``B``, :func:`_kernel_inputs`): U, S (B, 2P+1), ``params`` (B, 2) = (k_d, n_grid or n_samples) and the
basis rows (B, n_rows, 2); outputs: the packed loop (B, 6L+6),
L = 2P, unpacked by :func:`loop_matrices`, and A, B (B, 2, n_rows, 2P+1).
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np

from ... import _native
from ._loop import Loop

__all__ = ["aft_matrices", "available", "find_loop_native", "loop_matrices", "register"]

_TARGET = "hbjax_jenkins_loop"
_AFT_TARGET = "hbjax_jenkins_aft"


_KERNELS = _native.Kernels("HBJAX_NATIVE_SEARCH", "hbjax.elements.jenkins._loop_kernel",
                           {_TARGET: "handler", _AFT_TARGET: "aft_handler"})
#: whether the native search is used (Numba, the CPU backend, ``HBJAX_NATIVE_SEARCH`` not 0); registering both
#: handlers with XLA (once per process; also called before AOT executables load)
available, register = _KERNELS.available, _KERNELS.register


def _kernel_inputs(U, S, kd, n, row_harmonic, row_is_sin):
    """The four inputs both kernels read, broadcast to one batch shape: U, S (..., 2P+1), params (..., 2) =
    (k_d, n) and the basis rows (..., n_rows, 2) = (harmonic, sine flag); and that shape. Registers the kernels."""
    register()
    shape = jnp.broadcast_shapes(U.shape[:-1], S.shape[:-1], jnp.shape(kd))
    m = U.shape[-1]
    params = jnp.stack([jnp.broadcast_to(kd, shape), jnp.full(shape, float(n))], -1)
    rows = np.stack([np.asarray(row_harmonic, float), np.asarray(row_is_sin, float)], -1)
    return (jnp.broadcast_to(U, shape + (m,)), jnp.broadcast_to(S, shape + (m,)), params,
            jnp.broadcast_to(jnp.asarray(rows), shape + rows.shape)), shape


def loop_matrices(U, S, kd, P: int, n_grid: int, row_harmonic, row_is_sin):
    """The loops of contacts with leading batch axes (``U``, ``S`` (..., 2P+1), ``kd`` (...); no gradients:
    call with ``stop_gradient``-ed inputs) and each contact's coefficient matrices A, B (..., n_rows, 2P+1)
    at its loop's angles, :math:`c_T = k_d A U + B S` (NaN on a failed search), for basis rows of the given
    harmonics and sine flags. The same loop as :func:`~._loop.find_loop`."""
    args, shape = _kernel_inputs(U, S, kd, n_grid, row_harmonic, row_is_sin)
    m, L = 2 * P + 1, 2 * P
    out, AB = jax.ffi.ffi_call(_TARGET, (jax.ShapeDtypeStruct(shape + (6 * L + 6,), jnp.float64),
                                         jax.ShapeDtypeStruct(shape + (2, len(row_harmonic), m), jnp.float64)),
                               vmap_method="broadcast_all")(*args)
    part = lambda k: out[..., k * L:(k + 1) * L]
    flag = lambda k: out[..., 6 * L + k] > 0.5
    loop = Loop(theta=part(0), direction=part(1), sigma=part(2), tau=part(3), slip_dir=part(4), on=part(5) > 0.5,
                full_stick=flag(0), range_ends=out[..., 6 * L + 1:6 * L + 3], has_stops=flag(3), overflow=flag(4),
                separated=flag(5))
    return loop, AB[..., 0, :, :], AB[..., 1, :, :]


def find_loop_native(U, S, kd, P: int, n_grid: int) -> Loop:
    """:func:`~._loop.find_loop` for contacts with leading batch axes (see :func:`loop_matrices`)."""
    return loop_matrices(U, S, kd, P, n_grid, [0], [False])[0]


def aft_matrices(U, S, kd, n_samples: int, row_harmonic, row_is_sin):
    r"""The sampled hysteresis of :class:`~._aft.JenkinsAFT` on ``n_samples`` samples per period, by a
    sequential march in the native kernel, projected on the basis rows: matrices A, B (..., n_rows, 2P+1) with
    :math:`c_T = k_d A U + B S` (exact given where the march clamps; NaN on separation). Leading batch axes as in
    :func:`loop_matrices`; no gradients."""
    args, shape = _kernel_inputs(U, S, kd, n_samples, row_harmonic, row_is_sin)
    out = jax.ShapeDtypeStruct(shape + (2, len(row_harmonic), U.shape[-1]), jnp.float64)
    AB = jax.ffi.ffi_call(_AFT_TARGET, out, vmap_method="broadcast_all")(*args)
    return AB[..., 0, :, :], AB[..., 1, :, :]
