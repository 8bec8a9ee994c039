"""The native (Numba, typed FFI) Jenkins loop search against the XLA one it replaces on the CPU.

References: :func:`hbjax.elements.jenkins._loop.find_loop` (the loop search written in JAX, still what a GPU
runs) and :func:`hbjax.elements.jenkins._exact._loop_coefficients` (the closed form written in JAX); the element's
coefficients, Jacobian and Hessian with the native kernel switched off.
"""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import hbjax as hb
from hbjax.elements.jenkins import _loop_ffi as _loop_native
from hbjax.elements.jenkins._loop import find_loop
from hbjax.elements.jenkins._trig import ProductIntegrals, embed_matrix
from hbjax.elements.jenkins._exact import _loop_coefficients

# the native kernel exists only for the CPU backend: elsewhere (GPU) the element runs the JAX search these tests
# compare against, so there is nothing to compare
pytestmark = pytest.mark.skipif(not _loop_native.available(),
                                reason="the native kernel is used only on the CPU backend (here the JAX search runs)")

jax_loop = jax.jit(find_loop, static_argnums=(3, 4))
native = jax.jit(_loop_native.loop_matrices, static_argnums=(3, 4, 5, 6))


def random_contact(rng, P):
    """u with decaying random harmonics, S = S0 (1 + η sin(θ + δ)) half the time; amplitudes from full stick
    to deep slip."""
    U = np.zeros(2 * P + 1)
    decay = np.arange(1, P + 1) ** -rng.uniform(0.5, 3.0)
    U[1::2], U[2::2], U[0] = rng.normal(size=P) * decay, rng.normal(size=P) * decay, 0.1 * rng.normal()
    S = np.zeros(2 * P + 1)
    S[0] = rng.uniform(0.05, 2.5)
    if rng.uniform() < 0.5:
        eta, d = rng.uniform(0.0, 0.9), rng.uniform(0.0, 2 * np.pi)
        S[1], S[2] = S[0] * eta * np.sin(d), S[0] * eta * np.cos(d)
    return U, S, rng.uniform(0.5, 3.0)


@pytest.mark.parametrize("harmonics", [(0, 1, 2, 3, 4), (1, 3, 5)])
def test_same_loops_and_coefficients_as_the_jax_search(harmonics):
    """40 random contacts per basis: the same stops, slip directions and flags, angles to 1e-12, and
    k_d A U + B S = the JAX closed form at the JAX loop to 1e-12 (relative to the largest coefficient)."""
    basis = hb.HarmonicBasis(harmonics, 1, 64)
    P = basis.h_max
    pint, rows = ProductIntegrals(basis, P), embed_matrix(basis, P).T
    rng = np.random.default_rng(sum(harmonics))
    kinds = set()
    for _ in range(40):
        U, S, kd = random_contact(rng, P)
        a = jax_loop(jnp.asarray(U), jnp.asarray(S), kd, P, max(64, 16 * P))
        b, A, B = native(jnp.asarray(U), jnp.asarray(S), jnp.asarray(kd), P, max(64, 16 * P),
                         tuple(basis.row_harmonic), tuple(basis.row_is_sin))
        on = np.asarray(a.on)
        for flag in ("on", "full_stick", "has_stops", "overflow", "separated"):
            assert np.array_equal(np.asarray(getattr(a, flag)), np.asarray(getattr(b, flag))), flag
        for name in ("theta", "sigma", "tau", "direction", "slip_dir"):
            assert np.max(np.abs(np.asarray(getattr(a, name))[on] - np.asarray(getattr(b, name))[on]), initial=0) < 1e-12
        if bool(a.has_stops):
            assert np.max(np.abs(np.asarray(a.range_ends) - np.asarray(b.range_ends))) < 1e-12
        ref = np.asarray(_loop_coefficients(pint, rows, jnp.asarray(U), jnp.asarray(S), kd, a, P))
        got = kd * np.asarray(A) @ U + np.asarray(B) @ S
        assert np.max(np.abs(got - ref)) < 1e-12 * max(1.0, np.max(np.abs(ref)))
        kinds.add("stick" if bool(a.full_stick) else f"{int(on.sum())} stops")
    assert "stick" in kinds and len(kinds) >= 3          # full stick, and loops of several stop counts


def test_element_hessian_unchanged(monkeypatch):
    """Griffin damper at H = 3, η = 0.9, δ = 90°: the element's Hessian (in X and k_d; its second-order path
    differs most from the JAX one's) with the native kernel equals that of the JAX search and closed form to
    1e-12 (values and Jacobians: the test above and tests/test_jenkins.py)."""
    basis = hb.HarmonicBasis(tuple(range(0, 4)), 1, 64)
    rng = np.random.default_rng(3)
    x0 = jnp.asarray(rng.normal(size=basis.n_rows) * (1.0 + basis.row_harmonic) ** -2.0 * 3.0)

    def coef(v, kd):
        e = hb.elements.jenkins([1.0], kd=kd, slip_force=1.0, eta=0.9, delta=np.pi / 2)
        return e.scalar_coefficients(basis, v[:, None])

    hessian = lambda: jax.tree_util.tree_map(np.asarray, jax.jit(jax.hessian(coef, argnums=(0, 1)))(x0, 1.5))
    with_native = hessian()
    monkeypatch.setenv("HBJAX_NATIVE_SEARCH", "0")
    assert not _loop_native.available()
    without = hessian()
    for got, ref in zip(jax.tree_util.tree_leaves(with_native), jax.tree_util.tree_leaves(without)):
        assert np.max(np.abs(got - ref)) < 1e-12 * max(1.0, np.max(np.abs(ref)))
    assert np.max(np.abs(with_native[0][0])) > 0.1        # a real curvature: the angles moved


def test_batched_native_search_equals_one_at_a_time():
    """vmap over contacts (the FFI's broadcast_all batching) = separate calls, bit for bit."""
    rng = np.random.default_rng(7)
    P = 3
    cases = [random_contact(rng, P) for _ in range(6)]
    U, S, kd = (jnp.asarray(np.stack(c)) for c in zip(*cases))
    run = lambda u, s, k: _loop_native.find_loop_native(u, s, k, P, 64)
    batched = jax.jit(jax.vmap(run))(U, S, kd)
    for i in range(len(cases)):
        one = jax.jit(run)(U[i], S[i], kd[i])
        for x, y in zip(batched, one):
            assert np.array_equal(np.asarray(x)[i], np.asarray(y))


@pytest.mark.parametrize("n_samples", [64, 1024])
def test_native_aft_equals_the_parallel_prefix(monkeypatch, n_samples):
    """JenkinsAFT's native march (projected force k_d A U + B S) = the parallel-prefix march and its gather
    derivative: coefficients and Jacobians to 1e-12, constant and varying normal load."""
    basis = hb.HarmonicBasis(tuple(range(0, 6)), 1, 64)
    rng = np.random.default_rng(n_samples)
    x = jnp.asarray(rng.normal(size=basis.n_rows) * (1.0 + basis.row_harmonic) ** -2.0 * 3.0)

    def both():
        out = []
        for eta in (0.0, 0.9):
            e = hb.elements.jenkins([1.0], kd=1.5, slip_force=1.0, eta=eta, delta=0.7, method="aft",
                                    n_samples=n_samples)
            f = lambda v: e.scalar_coefficients(basis, v[:, None])
            out += [np.asarray(jax.jit(f)(x)), np.asarray(jax.jit(jax.jacfwd(f))(x))]
        return out

    native_run = both()
    monkeypatch.setenv("HBJAX_NATIVE_SEARCH", "0")
    for got, ref in zip(native_run, both()):
        assert np.max(np.abs(got - ref)) < 1e-12 * max(1.0, np.max(np.abs(ref)))
    assert np.max(np.abs(native_run[1])) > 0.1
