r"""The 2-D contact's exact coefficient matrices (:mod:`._contact_kernel`, Numba) called from XLA.

On the CPU backend the kernel is one typed-FFI call (``jax.ffi.ffi_call``, as the Jenkins loop search of
:mod:`._loop_ffi`, behind the same switch ``HBJAX_NATIVE_SEARCH``); elsewhere (GPU) or with the switch at 0 the
same compiled function runs on the host through ``jax.pure_callback`` (same numbers, a device-host copy per call).
Without Numba there is no exact path (:func:`exact_available`) and the contact element uses its sampled loop.

Inputs (float64, one batch shape ``B``): U, V (B, 2P+1) (tangential displacement and normal gap function
n₀ + k_n u_n in the full layout), params (B, 3) = (k_t, μ, n_grid) and the basis rows (B, n_rows, 2) = (harmonic,
sine flag); outputs: the matrices (B, 4, n_rows, 2P+1) = A, B, E, Q (``c_T = k_t A U + B μV``, its extra
derivative ``E δV``, ``N_c = Q V``) and a failure flag (B,).
"""

from __future__ import annotations

import importlib
import importlib.util

import jax
import jax.numpy as jnp
import numpy as np

from ... import _native

__all__ = ["available", "contact_matrices", "exact_available", "register"]

_TARGET = "hbjax_contact2d"

_KERNELS = _native.Kernels("HBJAX_NATIVE_SEARCH", "hbjax.elements.jenkins._contact_kernel",
                           {_TARGET: "contact_handler"})
#: whether the FFI kernel is used (Numba, the CPU backend, the switch not 0); registering it with XLA
available, register = _KERNELS.available, _KERNELS.register


def exact_available() -> bool:
    """Whether the exact contact coefficients can be computed here (Numba installed)."""
    return importlib.util.find_spec("numba") is not None


def _host(U, V, par, rows):
    mod = importlib.import_module("hbjax.elements.jenkins._contact_kernel")
    shape = U.shape[:-1]
    flat = lambda a, k: np.ascontiguousarray(np.reshape(a, (-1,) + a.shape[len(shape):]), dtype=np.float64)
    Uf, Vf, pf, rf = flat(U, 1), flat(V, 1), flat(par, 1), flat(rows, 2)
    out = np.empty((Uf.shape[0], 4, rf.shape[1], Uf.shape[1]))
    flags = np.empty(Uf.shape[0])
    mod.contact_batch(Uf, Vf, pf, rf, out, flags)
    return out.reshape(shape + out.shape[1:]), flags.reshape(shape)


def contact_matrices(U, V, kt, mu, n_grid: int, row_harmonic, row_is_sin):
    """The matrices A, B, E, Q (..., n_rows, 2P+1) and failure flags (...) of contacts with leading batch axes
    (``U``, ``V`` (..., 2P+1), ``kt``, ``mu`` (...); no gradients: call with ``stop_gradient``-ed inputs)."""
    shape = jnp.broadcast_shapes(U.shape[:-1], V.shape[:-1], jnp.shape(kt), jnp.shape(mu))
    m = U.shape[-1]
    par = jnp.stack([jnp.broadcast_to(kt, shape), jnp.broadcast_to(mu, shape), jnp.full(shape, float(n_grid))], -1)
    rows = np.stack([np.asarray(row_harmonic, float), np.asarray(row_is_sin, float)], -1)
    args = (jnp.broadcast_to(U, shape + (m,)), jnp.broadcast_to(V, shape + (m,)), par,
            jnp.broadcast_to(jnp.asarray(rows), shape + rows.shape))
    types = (jax.ShapeDtypeStruct(shape + (4, len(row_harmonic), m), jnp.float64),
             jax.ShapeDtypeStruct(shape, jnp.float64))
    if available():
        register()
        mats, flags = jax.ffi.ffi_call(_TARGET, types, vmap_method="broadcast_all")(*args)
    else:
        mats, flags = jax.pure_callback(_host, types, *args, vmap_method="broadcast_all")
    return mats[..., 0, :, :], mats[..., 1, :, :], mats[..., 2, :, :], mats[..., 3, :, :], flags > 0.5
