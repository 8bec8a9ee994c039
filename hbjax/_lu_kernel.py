"""The Numba kernels behind :mod:`._lu`: LU factorisation with partial pivoting of small dense matrices and the
solve with its factors, and the typed-FFI handlers that XLA calls (:mod:`._numba_ffi`). Imported only on first
use; compiled once per machine into Numba's on-disk cache."""

from __future__ import annotations

import numpy as np
from numba import carray, cfunc, njit, types

from ._numba_ffi import buffer, frame, ptr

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
def _matrices(address, n_lead):
    """(batch, n) of a buffer of shape (..., n) with ``n_lead`` dimensions after the batch ones."""
    data, dims = buffer(address)
    batch = 1
    for k in range(dims.shape[0] - n_lead):
        batch *= dims[k]
    return data, batch, dims[dims.shape[0] - 1]


@cfunc(types.voidptr(types.voidptr), cache=True)
def factor_solve_handler(call_frame):
    """J (..., n, n), b (..., n) → LU factors (..., n, n), pivots (..., n) int32, x = J⁻¹b (..., n)."""
    run, args, rets = frame(call_frame, 2, 3)
    if not run:
        return ptr(0)
    dj, batch, n = _matrices(args[0], 2)
    J = carray(ptr(dj), (batch, n, n), np.float64)
    b = carray(ptr(buffer(args[1])[0]), (batch, n), np.float64)
    lu = carray(ptr(buffer(rets[0])[0]), (batch, n, n), np.float64)
    piv = carray(ptr(buffer(rets[1])[0]), (batch, n), np.int32)
    x = carray(ptr(buffer(rets[2])[0]), (batch, n), np.float64)
    for q in range(batch):
        for i in range(n):
            x[q, i] = b[q, i]
            for j in range(n):
                lu[q, i, j] = J[q, i, j]
        _factor(lu[q], piv[q])
        _solve(lu[q], piv[q], x[q])
    return ptr(0)


@cfunc(types.voidptr(types.voidptr), cache=True)
def solve_handler(call_frame):
    """LU factors (..., n, n), pivots (..., n) int32, b (..., n) → x = J⁻¹b (..., n)."""
    run, args, rets = frame(call_frame, 3, 1)
    if not run:
        return ptr(0)
    dl, batch, n = _matrices(args[0], 2)
    lu = carray(ptr(dl), (batch, n, n), np.float64)
    piv = carray(ptr(buffer(args[1])[0]), (batch, n), np.int32)
    b = carray(ptr(buffer(args[2])[0]), (batch, n), np.float64)
    x = carray(ptr(buffer(rets[0])[0]), (batch, n), np.float64)
    for q in range(batch):
        for i in range(n):
            x[q, i] = b[q, i]
        _solve(lu[q], piv[q], x[q])
    return ptr(0)
