"""The Numba kernels behind :mod:`._lu`: LU factorisation with partial pivoting of small dense matrices and the
solve with its factors, and the typed-FFI handlers that XLA calls (:mod:`._native._ffi`). Imported only on first
use; compiled once per machine into Numba's on-disk cache."""

from __future__ import annotations

import numpy as np
from numba import carray, cfunc, njit, types

from ._native._ffi import buffer, frame, ptr

_jit = njit(cache=True, fastmath=False, error_model="numpy")


@_jit
def _factor(A, piv):
    """A = P L U in place, LAPACK's ``getf2`` (right-looking, the pivot the first of largest magnitude): L's
    multipliers below the diagonal, U on and above it, ``piv[k]`` the row swapped with row k at step k. A zero
    pivot column is left as it is (LAPACK's INFO > 0), so the solve gives non-finite values."""
    n = A.shape[0]
    for k in range(n):
        p, best = k, abs(A[k, k])
        for i in range(k + 1, n):
            if abs(A[i, k]) > best:
                p, best = i, abs(A[i, k])
        piv[k] = p
        if best == 0.0:
            continue
        if p != k:
            for j in range(n):
                A[k, j], A[p, j] = A[p, j], A[k, j]
        inv = 1.0 / A[k, k]
        for i in range(k + 1, n):
            m = A[i, k] * inv
            A[i, k] = m
            for j in range(k + 1, n):
                A[i, j] -= m * A[k, j]


@_jit
def _solve(A, piv, x):
    """x ← (P L U)⁻¹ x with the factors of :func:`_factor`."""
    n = A.shape[0]
    for k in range(n):
        p = piv[k]
        if p != k:
            x[k], x[p] = x[p], x[k]
    for i in range(n):
        s = x[i]
        for j in range(i):
            s -= A[i, j] * x[j]
        x[i] = s
    for i in range(n - 1, -1, -1):
        s = x[i]
        for j in range(i + 1, n):
            s -= A[i, j] * x[j]
        x[i] = s / A[i, i]


@_jit
def _square(address):
    """A float64 buffer of shape (..., n, n) as (batch, n, n)."""
    data, dims = buffer(address)
    r = dims.shape[0]
    batch = 1
    for k in range(r - 2):
        batch *= dims[k]
    return carray(ptr(data), (batch, dims[r - 1], dims[r - 1]), np.float64)


@_jit
def _rows(address, shape):
    """A float64 buffer of shape (..., n) as ``shape`` = (batch, n)."""
    return carray(ptr(buffer(address)[0]), shape, np.float64)


@_jit
def _pivots(address, shape):
    """An int32 buffer of shape (..., n) as ``shape`` = (batch, n)."""
    return carray(ptr(buffer(address)[0]), shape, np.int32)


@cfunc(types.voidptr(types.voidptr), cache=True)
def factor_solve_handler(call_frame):
    """J (..., n, n), b (..., n) → LU factors (..., n, n), pivots (..., n) int32, x = J⁻¹b (..., n)."""
    run, args, rets = frame(call_frame, 2, 3)
    if not run:
        return ptr(0)
    J, lu = _square(args[0]), _square(rets[0])
    shape = J.shape[:2]
    b, piv, x = _rows(args[1], shape), _pivots(rets[1], shape), _rows(rets[2], shape)
    for q in range(shape[0]):
        lu[q, :, :] = J[q]
        x[q, :] = b[q]
        _factor(lu[q], piv[q])
        _solve(lu[q], piv[q], x[q])
    return ptr(0)


@cfunc(types.voidptr(types.voidptr), cache=True)
def solve_handler(call_frame):
    """LU factors (..., n, n), pivots (..., n) int32, b (..., n) → x = J⁻¹b (..., n)."""
    run, args, rets = frame(call_frame, 3, 1)
    if not run:
        return ptr(0)
    lu = _square(args[0])
    shape = lu.shape[:2]
    piv, b, x = _pivots(args[1], shape), _rows(args[2], shape), _rows(rets[0], shape)
    for q in range(shape[0]):
        x[q, :] = b[q]
        _solve(lu[q], piv[q], x[q])
    return ptr(0)
