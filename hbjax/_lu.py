r"""LU factorisation and solve of the small dense systems of Newton's method and the continuation.

Newton's iteration factors its Jacobian (n ≈ 10–100) and solves with it; the continuation solves once more
with the same factors for the tangent. On the CPU, ``jax.scipy.linalg.lu_factor`` + ``lu_solve`` are
about ten XLA kernels (a layout copy, LAPACK's getrf, the pivots' permutation loop, a gather, two trsm
calls and their fix-ups): ~5 µs at n = 16, most of it launching them. :func:`factor_solve` and
:func:`solve` are one native kernel each there (:mod:`._lu_kernel`, LAPACK's unblocked getf2 with partial
pivoting, ~2.5 µs), and JAX's own operations elsewhere (GPU) or with ``HBJAX_NATIVE_LU=0``. Both return
the factors in LAPACK's convention (as ``lu_factor``: L's multipliers below the diagonal, U on and above,
0-based row swaps), so :func:`hbjax._continuation._palc._lu_det` reads either.

Derivatives: the solution x carries its tangent :math:`\dot x = J^{-1}(\dot b - \dot J x)`; the factors
carry none (nothing in hbjax differentiates them: the continuation and Newton's iterations are never
differentiated, :func:`hbjax._newton.implicit_root` differentiates the converged point).
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np

from . import _native

__all__ = ["available", "factor_solve", "register", "solve"]

_FACTOR_SOLVE = "hbjax_lu_factor_solve"
_SOLVE = "hbjax_lu_solve"
_KERNELS = _native.Kernels("HBJAX_NATIVE_LU", "hbjax._lu_kernel",
                           {_FACTOR_SOLVE: "factor_solve_handler", _SOLVE: "solve_handler"})
#: whether the native kernels are used (Numba, the CPU backend, ``HBJAX_NATIVE_LU`` not 0); registering them
available, register = _KERNELS.available, _KERNELS.register


#: the native (unblocked) kernel up to this size; LAPACK's blocked getrf above. Measured on the 2-core CPU
#: (benchmarks/bench_structure.py, section "lu"): native/LAPACK 0.5-0.9 at n <= 48, ~1 at 64, 1.5-2.5 at 96-128,
#: 6-14 at 192-1024 (issue 29: 12x at 960)
NATIVE_MAX = 64


def _native(n: int) -> bool:
    return n <= NATIVE_MAX and available()


def factor_solve(J, b):
    """(lu, pivots, x): the LU factors of J (..., n, n) with partial pivoting and the solution of J x = b
    (b (..., n)). A singular J gives a non-finite x. The kernel by size: :data:`NATIVE_MAX`."""
    if _native(jnp.shape(J)[-1]):
        return _native_factor_solve(J, b)
    lu, piv = jax.scipy.linalg.lu_factor(J)
    return lu, piv, jax.scipy.linalg.lu_solve((lu, piv), b)


def solve(lu, pivots, b):
    """x with J x = b, from the factors (lu, pivots) of :func:`factor_solve`."""
    if _native(jnp.shape(lu)[-1]):
        return _native_solve(lu, pivots, b)
    return jax.scipy.linalg.lu_solve((lu, pivots), b)


@jax.custom_jvp
def _native_factor_solve(J, b):
    register()
    J, b = jnp.asarray(J, float), jnp.asarray(b, float)
    shapes = (jax.ShapeDtypeStruct(J.shape, jnp.float64), jax.ShapeDtypeStruct(b.shape, jnp.int32),
              jax.ShapeDtypeStruct(b.shape, jnp.float64))
    return tuple(jax.ffi.ffi_call(_FACTOR_SOLVE, shapes, vmap_method="broadcast_all")(J, b))


@_native_factor_solve.defjvp
def _factor_solve_jvp(primals, tangents):
    J, b = primals
    dJ, db = tangents
    lu, piv, x = _native_factor_solve(J, b)
    dx = _native_solve(lu, piv, db - jnp.einsum("...ij,...j->...i", dJ, x))
    return (lu, piv, x), (jnp.zeros_like(lu), np.zeros(piv.shape, jax.dtypes.float0), dx)


@jax.custom_jvp
def _native_solve(lu, pivots, b):
    register()
    b = jnp.asarray(b, float)
    out = jax.ShapeDtypeStruct(b.shape, jnp.float64)
    return jax.ffi.ffi_call(_SOLVE, out, vmap_method="broadcast_all")(jnp.asarray(lu, float),
                                                                       jnp.asarray(pivots, jnp.int32), b)


@_native_solve.defjvp
def _solve_jvp(primals, tangents):
    lu, piv, b = primals
    return _native_solve(lu, piv, b), _native_solve(lu, piv, tangents[2])
