"""Harmonic bookkeeping: round trips, d/dθ and AFT are exact on trig polynomials."""

import jax.numpy as jnp
import numpy as np
import pytest

import hbjax as hb
from hbjax.fourier import HarmonicBasis, alias_free_samples, as_harmonic_set, max_abs


def _random_coeffs(basis, seed=0):
    return np.random.default_rng(seed).normal(size=(basis.n_rows, basis.n_dof))


@pytest.mark.parametrize("harmonics", [(0, 1, 2, 3), (1, 3, 5), (0, 2, 7)])
def test_round_trip_and_layout(harmonics):
    basis = HarmonicBasis(harmonics, 2, 32)
    X = _random_coeffs(basis)
    x = basis.to_time(X)
    np.testing.assert_allclose(basis.to_freq(x), X, atol=1e-13)
    # layout: x(θ) = c0 + Σ c_h cos hθ + s_h sin hθ, evaluated independently
    th = basis.theta
    expect = np.zeros((len(th), 2))
    for h in harmonics:
        c = X[basis.cos_row(h)]
        expect += np.outer(np.cos(h * th), c)
        if h:
            expect += np.outer(np.sin(h * th), X[basis.sin_row(h)])
    np.testing.assert_allclose(x, expect, atol=1e-13)


def test_derivative_operator_exact():
    basis = HarmonicBasis((0, 1, 2, 5), 1, 64)
    X = _random_coeffs(basis, 1)
    th = np.linspace(0, 2 * np.pi, 17)
    # analytic derivative of the trig polynomial
    d = np.zeros_like(th)
    for h in basis.harmonics[1:]:
        c, s = X[basis.cos_row(h), 0], X[basis.sin_row(h), 0]
        d += -h * c * np.sin(h * th) + h * s * np.cos(h * th)
    np.testing.assert_allclose(basis.synthesis(th) @ (basis.D @ X[:, 0]), d, atol=1e-12)


def test_alias_free_polynomial_force_matches_oversampled():
    H = 5
    x_coeffs = [0.0, 0.3, -0.2, 1.1]  # cubic
    el = hb.elements.Polynomial([1.0], x_coeffs=x_coeffs, v_coeffs=[0.0, 0.1, 0.0, 0.05])
    N = alias_free_samples(H, 3)
    assert N == 4 * H + 1
    exact = HarmonicBasis(as_harmonic_set(H), 1, N)
    fine = HarmonicBasis(as_harmonic_set(H), 1, 4 * N)
    X = _random_coeffs(exact, 2) * 0.5
    Xd = 1.3 * (exact.D @ X)
    F1 = el.fourier_force(exact, X, Xd, 1.3)
    F2 = el.fourier_force(fine, X, Xd, 1.3)
    np.testing.assert_allclose(F1, F2, atol=1e-13)
    # and too few samples alias: the error is then far above round-off
    coarse = HarmonicBasis(as_harmonic_set(H), 1, 2 * H + 1)
    assert np.max(np.abs(el.fourier_force(coarse, X, Xd, 1.3) - F2)) > 1e-3


def test_max_abs_exact():
    basis = HarmonicBasis((0, 1, 3), 1, 16)
    X = np.array([0.1, 0.8, -0.3, 0.25, 0.05])
    th = np.linspace(0, 2 * np.pi, 2_000_001)
    ref = np.max(np.abs(basis.synthesis(th) @ X))
    assert abs(float(max_abs(basis, X)) - ref) < 1e-11


def test_max_abs_numpy_stack_equals_jax():
    """A stack of NumPy coefficient vectors (computed in NumPy) = the JAX path one vector at a time to 1e-13, and
    each = the maximum over 2·10^6 samples to 1e-11."""
    basis = HarmonicBasis((0, 1, 2, 5), 1, 16)
    rng = np.random.default_rng(4)
    X = rng.normal(size=(6, basis.n_rows)) / (1.0 + basis.row_harmonic) ** 2
    stacked = max_abs(basis, X)
    assert isinstance(stacked, np.ndarray) and stacked.shape == (6,)
    th = np.linspace(0, 2 * np.pi, 2_000_001)
    for row, got in zip(X, stacked):
        assert abs(float(max_abs(basis, jnp.asarray(row))) - got) < 1e-13
        assert abs(np.max(np.abs(basis.synthesis(th) @ row)) - got) < 1e-11


@pytest.mark.parametrize("bad", [0, -1, (), (2, 1), (0,), (1, 1)])
def test_bad_harmonic_sets(bad):
    with pytest.raises(ValueError, match="harmonics"):
        as_harmonic_set(bad)


def test_too_few_samples_rejected():
    with pytest.raises(ValueError, match="n_time"):
        HarmonicBasis((0, 1, 2), 1, 4)
    with pytest.raises(ValueError, match="n_time"):
        hb.make_basis(hb.models.duffing(), 5, n_time=12)


def _cubic(u, udot, k):
    return k * u**3


def test_custom_function_element_equals_builtin():
    """A user force law in one line gives the same HB solution as the built-in cubic spring."""
    H = 5
    builtin = hb.Model(1.0, 0.1, 1.0, force=0.1, elements=[hb.elements.cubic_spring([1.0], 0.5)])
    custom = hb.Model(1.0, 0.1, 1.0, force=0.1, elements=[hb.elements.custom([1.0], _cubic, params=0.5, degree=3)])
    a = hb.solve(builtin, omega=1.05, harmonics=H)
    b = hb.solve(custom, omega=1.05, harmonics=H)
    np.testing.assert_allclose(np.asarray(b.X), np.asarray(a.X), atol=1e-14)
