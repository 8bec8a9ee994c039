"""Newton's LU (:mod:`hbjax._lu`): the factors and solutions of the native kernel (CPU) or of JAX's LAPACK path.

References: NumPy's solve (LAPACK gesv), the reconstruction P L U = J, the pivots of
``jax.scipy.linalg.lu_factor`` (LAPACK getrf) and the closed-form derivative of a linear solve.
"""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from hbjax import _lu


def matrices(rng, n, count):
    """Random matrices with rows and columns scaled over six decades (as HB Jacobians are), and a right-hand side."""
    J = rng.normal(size=(count, n, n)) * np.logspace(-3, 3, n)[None, :, None] * rng.uniform(0.5, 2.0, (count, 1, n))
    return J, rng.normal(size=(count, n))


def reconstruct(lu, piv):
    """P L U from the packed factors and 0-based row swaps."""
    n = lu.shape[0]
    L, U = np.tril(lu, -1) + np.eye(n), np.triu(lu)
    A = L @ U
    for k in reversed(range(n)):
        A[[k, piv[k]]] = A[[piv[k], k]]
    return A


@pytest.mark.parametrize("n", [1, 3, 16, 41])
def test_factors_and_solution(n):
    """x = NumPy's solve to 1e-11 (relative to ‖x‖, condition numbers up to ~1e6 here), P L U = J to 1e-14
    (relative to ‖J‖), the pivots = LAPACK getrf's, and solve(factors, b) = x bit for bit."""
    rng = np.random.default_rng(n)
    Js, bs = matrices(rng, n, 8)
    run = jax.jit(_lu.factor_solve)
    again = jax.jit(_lu.solve)
    for J, b in zip(Js, bs):
        lu, piv, x = (np.asarray(a) for a in run(jnp.asarray(J), jnp.asarray(b)))
        ref = np.linalg.solve(J, b)
        assert np.max(np.abs(x - ref)) <= 1e-11 * np.max(np.abs(ref))
        assert np.max(np.abs(reconstruct(lu, piv) - J)) <= 1e-14 * np.max(np.abs(J))
        assert np.array_equal(piv, np.asarray(jax.scipy.linalg.lu_factor(jnp.asarray(J))[1]))
        assert np.array_equal(np.asarray(again(jnp.asarray(lu), jnp.asarray(piv), jnp.asarray(b))), x)


def test_batched_equals_one_at_a_time():
    """vmap and leading batch axes (the FFI's broadcast_all batching) = separate calls, bit for bit; an
    unbatched J broadcasts against batched b."""
    rng = np.random.default_rng(5)
    Js, bs = (jnp.asarray(a) for a in matrices(rng, 7, 6))
    batched = jax.jit(jax.vmap(_lu.factor_solve))(Js, bs)
    shared = jax.jit(jax.vmap(_lu.factor_solve, in_axes=(None, 0)))(Js[0], bs)
    for i in range(6):
        one = jax.jit(_lu.factor_solve)(Js[i], bs[i])
        for a, b in zip(batched, one):
            assert np.array_equal(np.asarray(a)[i], np.asarray(b))
        assert np.array_equal(np.asarray(shared[2])[i], np.asarray(jax.jit(_lu.factor_solve)(Js[0], bs[i])[2]))


def test_singular_gives_non_finite():
    """A singular J gives a non-finite x (Newton reads it as SINGULAR), as LAPACK's path does."""
    J = jnp.asarray([[1.0, 2.0, 3.0], [2.0, 4.0, 6.0], [0.0, 1.0, 1.0]])
    x = jax.jit(_lu.factor_solve)(J, jnp.ones(3))[2]
    assert not np.all(np.isfinite(np.asarray(x)))


def test_derivative_of_the_solution():
    """jvp of x in (J, b) = that of jnp.linalg.solve to 1e-10 (relative); under jit and vmap."""
    rng = np.random.default_rng(2)
    Js, bs = (jnp.asarray(a) for a in matrices(rng, 5, 3))
    dJ, db = jnp.asarray(rng.normal(size=Js.shape)), jnp.asarray(rng.normal(size=bs.shape))
    got = jax.jit(jax.vmap(lambda *a: jax.jvp(lambda J, b: _lu.factor_solve(J, b)[2], a[:2], a[2:])[1]))(Js, bs, dJ, db)
    ref = jax.vmap(lambda *a: jax.jvp(jnp.linalg.solve, a[:2], a[2:])[1])(Js, bs, dJ, db)
    assert np.max(np.abs(np.asarray(got - ref))) <= 1e-10 * np.max(np.abs(np.asarray(ref)))


def test_native_and_jax_paths_agree(monkeypatch):
    """With ``HBJAX_NATIVE_LU=0`` the functions trace JAX's LAPACK path: the same pivots, factors and solution to
    1e-13 (relative)."""
    if not _lu.available():
        pytest.skip("the native LU kernel is not used here (a non-CPU backend, no Numba, or HBJAX_NATIVE_LU=0): "
                    "both calls trace JAX's LAPACK path, so there is nothing to compare")
    rng = np.random.default_rng(9)
    J, b = (jnp.asarray(a[0]) for a in matrices(rng, 12, 1))
    native = [np.asarray(a) for a in jax.jit(_lu.factor_solve)(J, b)]
    monkeypatch.setenv("HBJAX_NATIVE_LU", "0")
    assert not _lu.available()
    lapack = [np.asarray(a) for a in jax.jit(_lu.factor_solve)(J, b)]
    assert np.array_equal(native[1], lapack[1])
    for a, r in ((native[0], lapack[0]), (native[2], lapack[2])):
        assert np.max(np.abs(a - r)) <= 1e-13 * np.max(np.abs(r))
