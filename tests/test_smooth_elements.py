"""Regularised (tanh) friction and the multivariate polynomial element: coefficients vs an independent sampled
march (2^16 samples), Jacobians vs central differences, the stuck tangents, a solve vs a time integration,
bad input."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import hbjax as hb
from hbjax._residual import make_basis
from hbjax.fourier import HarmonicBasis

N_REF = 2 ** 16
TH = 2 * np.pi * np.arange(N_REF) / N_REF


def _rows(basis, deriv=False):
    """Basis functions (or their θ-derivatives) on the reference grid (N_REF, n_rows), plain NumPy."""
    if deriv:
        return np.stack([np.where(s, h * np.cos(h * TH), -h * np.sin(h * TH))
                         for h, s in zip(basis.row_harmonic, basis.row_is_sin)], 1)
    return np.stack([np.where(s, np.sin(h * TH), np.cos(h * TH)) for h, s in zip(basis.row_harmonic, basis.row_is_sin)], 1)


def project(basis, f):
    w = np.where(basis.row_harmonic == 0, 1.0, 2.0) / N_REF
    return (_rows(basis) * w).T @ f


def central_jacobian(fn, X, h=1e-6):
    cols = []
    for i in range(X.size):
        d = jnp.zeros(X.size).at[i].set(h).reshape(X.shape)
        cols.append(np.asarray(fn(X + d) - fn(X - d)).ravel() / (2 * h))
    return np.stack(cols, 1)


def motion(rng, basis, decay=0.5):
    amp = np.array([1.0 if h == 0 else decay ** h for h in basis.row_harmonic])
    return jnp.asarray(rng.normal(size=(basis.n_rows, basis.n_dof)) * amp[:, None])


@pytest.mark.parametrize("eps,n_samples", [(0.5, None), (0.05, 2048)])
def test_tanh_equals_sampled_march(eps, n_samples):
    rng = np.random.default_rng(11)
    basis = HarmonicBasis(tuple(range(6)), 2, 128)
    w, S, om = np.array([1.0, -1.0]), 0.3, 1.3
    e = hb.elements.tanh_friction(w, S, eps, n_samples=n_samples)
    X = motion(rng, basis)
    Xd = om * jnp.asarray(project(basis, _rows(basis, True) @ np.asarray(X)))      # ẋ's coefficients
    ff = jax.jit(lambda X, Xd: e.fourier_force(basis, X, Xd, om))
    F = np.asarray(ff(X, Xd))
    ud = om * (_rows(basis, True) @ np.asarray(X)) @ w
    ref = np.outer(project(basis, S * np.tanh(ud / eps)), w)
    assert np.abs(F - ref).max() <= 1e-6 * np.abs(ref).max()
    J = np.asarray(jax.jit(jax.jacfwd(ff, argnums=1))(X, Xd)).reshape(X.size, X.size)
    Jfd = central_jacobian(lambda Y: ff(X, Y), Xd)
    assert np.abs(J - Jfd).max() <= 1e-6 * np.abs(Jfd).max()


def test_tanh_tends_to_coulomb():
    """u = A sin θ, ε → 0: the first cosine coefficient of S·tanh(u̇/ε) tends to Coulomb's 4S/π (error O((ε/A)²))."""
    basis = HarmonicBasis((0, 1, 2, 3), 1, 64)
    X = jnp.zeros((basis.n_rows, 1)).at[2, 0].set(1.0)                  # sin θ
    Xd = jnp.zeros((basis.n_rows, 1)).at[1, 0].set(1.0)                 # cos θ
    S = 0.7
    errs = []
    for eps in (1e-2, 5e-3):
        F = hb.elements.tanh_friction([1.0], S, eps, n_samples=2 ** 14).fourier_force(basis, X, Xd, 1.0)
        errs.append(abs(float(F[1, 0]) - 4 * S / np.pi) / (4 * S / np.pi))
    assert errs[0] < 1e-3 and errs[1] < errs[0] / 3                      # quadratic in ε


def test_tanh_solve_matches_time_integration():
    """x'' + 0.04 x' + x + 0.05 tanh(x'/0.2) = 0.1 cos Ωt at Ω = 1: HB (H = 15) vs diffrax from the HB state."""
    m = hb.Model(M=[[1.0]], C=[[0.04]], K=[[1.0]], force=[0.1],
                 elements=[hb.elements.tanh_friction([1.0], 0.05, 0.2)])
    s = hb.solve(m, omega=1.0, harmonics=15, n_time=512)
    assert s.status == 0
    b = s.basis
    th = 2 * np.pi * np.arange(200) / 200
    X = np.asarray(b.as_matrix(s.X))
    x = b.synthesis(th) @ X
    dS = np.stack([np.where(sn, h * np.cos(h * th), -h * np.sin(h * th)) for h, sn in zip(b.row_harmonic, b.row_is_sin)], 1)
    tr = hb.timeint.smooth.integrate(m, x[0], (dS @ X)[0], (0.0, 2 * np.pi), ts=th, omega=1.0)
    assert np.abs(np.asarray(tr.x)[0] - x).max() <= 1e-5 * np.abs(x).max()
    K, C = m.elements[0].stuck_tangent(1)
    assert float(C[0, 0]) == pytest.approx(0.25) and not np.any(K)


# NLvib example 06: two springs with geometric nonlinearity (ω1 = 1.13, ω2 = 2)
OM1, OM2 = 1.13, 2.0
P06 = [[2, 0], [1, 1], [0, 2], [3, 0], [2, 1], [1, 2], [0, 3]]
E06 = np.array([[3 * OM1 ** 2 / 2, OM2 ** 2 / 2], [OM2 ** 2, OM1 ** 2], [OM1 ** 2 / 2, 3 * OM2 ** 2 / 2]]
               + [list(r) for r in (OM1 ** 2 + OM2 ** 2) / 2 * np.array([[1, 0], [0, 1], [1, 0], [0, 1]])])


def force06(q1, q2):
    """Example 06's force written out by hand (its comment's formulas)."""
    f1 = OM1 ** 2 / 2 * (3 * q1 ** 2 + q2 ** 2) + OM2 ** 2 * q1 * q2 + (OM1 ** 2 + OM2 ** 2) / 2 * q1 * (q1 ** 2 + q2 ** 2)
    f2 = OM2 ** 2 / 2 * (3 * q2 ** 2 + q1 ** 2) + OM1 ** 2 * q1 * q2 + (OM1 ** 2 + OM2 ** 2) / 2 * q2 * (q1 ** 2 + q2 ** 2)
    return np.stack([f1, f2], -1)


def test_polynomial_equals_sampled_march_and_fd():
    rng = np.random.default_rng(2)
    e = hb.elements.polynomial(np.eye(2), P06, E06)
    assert e.degree == 3
    m = hb.Model(M=np.eye(2), C=np.zeros((2, 2)), K=np.diag([OM1 ** 2, OM2 ** 2]), force=[1.0, 1.0], elements=[e])
    basis = make_basis(m, 7)
    assert basis.n_time < 64                                             # the alias-free grid, not a fine one
    X = motion(rng, basis)
    ff = jax.jit(lambda X: e.fourier_force(basis, X, X, 1.0))
    F = np.asarray(ff(X))
    x = _rows(basis) @ np.asarray(X)
    ref = project(basis, force06(x[:, 0], x[:, 1]))
    assert np.abs(F - ref).max() <= 1e-12 * np.abs(ref).max()
    J = np.asarray(jax.jit(jax.jacfwd(ff))(X)).reshape(X.size, X.size)
    Jfd = central_jacobian(ff, X)
    assert np.abs(J - Jfd).max() <= 1e-6 * np.abs(Jfd).max()


def test_polynomial_in_local_coordinates():
    """One term on u = w·x: equals the cubic spring (to 1e-12); a damper on W ẋ; the stuck tangent of the linear
    terms; the velocity form's damping tangent."""
    rng = np.random.default_rng(4)
    basis = HarmonicBasis(tuple(range(6)), 3, 64)
    w = np.array([1.0, -0.5, 0.2])
    X, Xd = motion(rng, basis), motion(rng, basis)
    a = hb.elements.polynomial(w, [[3]], [[2.5]]).fourier_force(basis, X, Xd, 1.0)
    b = hb.elements.cubic_spring(w, 2.5).fourier_force(basis, X, Xd, 1.0)
    assert np.abs(a - b).max() <= 1e-12 * np.abs(b).max()
    W = np.array([[1.0, 0.0, -1.0], [0.0, 2.0, 1.0]])
    e = hb.elements.polynomial(W, [[1, 0], [0, 1], [2, 1]], [[3.0, 1.0], [1.0, 4.0], [0.5, -0.2]])
    K, C = e.stuck_tangent(3)
    np.testing.assert_allclose(K, W.T @ np.array([[3.0, 1.0], [1.0, 4.0]]) @ W, rtol=1e-14)
    assert not np.any(C)
    ev = hb.elements.polynomial(W, [[1, 0], [0, 1], [2, 1]], [[3.0, 1.0], [1.0, 4.0], [0.5, -0.2]], velocity=True)
    K, C = ev.stuck_tangent(3)
    np.testing.assert_allclose(C, W.T @ np.array([[3.0, 1.0], [1.0, 4.0]]) @ W, rtol=1e-14)
    F = ev.fourier_force(basis, X, Xd, 1.0)
    q = (_rows(basis) @ np.asarray(Xd)) @ W.T
    g = np.stack([3 * q[:, 0] + q[:, 1] + 0.5 * q[:, 0] ** 2 * q[:, 1],
                  q[:, 0] + 4 * q[:, 1] - 0.2 * q[:, 0] ** 2 * q[:, 1]], 1)
    ref = project(basis, g @ W)
    assert np.abs(np.asarray(F) - ref).max() <= 1e-12 * np.abs(ref).max()


@pytest.mark.parametrize("call,name", [
    (lambda: hb.elements.tanh_friction([1.0], 1.0, 0.0), "eps"),
    (lambda: hb.elements.tanh_friction([1.0], 1.0, -1.0), "eps"),
    (lambda: hb.elements.tanh_friction([1.0], -1.0, 1.0), "slip_force"),
    (lambda: hb.elements.tanh_friction([0.0], 1.0, 1.0), "w"),
    (lambda: hb.elements.tanh_friction([1.0], 1.0, 1.0, n_samples=3), "n_samples"),
    (lambda: hb.elements.polynomial(np.eye(2), [[1, 0]], [[1.0]]), "coeffs"),
    (lambda: hb.elements.polynomial(np.eye(2), [[1, 0, 0]], [[1.0, 0.0, 0.0]]), "exponents"),
    (lambda: hb.elements.polynomial(np.eye(2), [[-1, 0]], [[1.0, 0.0]]), "exponents"),
    (lambda: hb.elements.polynomial(np.eye(2), [[1.5, 0]], [[1.0, 0.0]]), "exponents"),
    (lambda: hb.elements.polynomial([[1.0, 0.0], [0.0, 0.0]], [[1, 0]], [[1.0, 0.0]]), "W"),
    (lambda: hb.elements.polynomial(np.eye(2), [[1, 0]], [[np.nan, 0.0]]), "coeffs"),
])
def test_bad_input(call, name):
    with pytest.raises(ValueError, match=name):
        call()
