"""The unilateral spring: exact coefficients vs an independent sampled march, Jacobian vs central differences,
several contacts vs single elements, the AFT fallback, a solve, bad input."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import hbjax as hb
from hbjax.fourier import HarmonicBasis

N_REF = 2 ** 16
TH = 2 * np.pi * np.arange(N_REF) / N_REF


def sampled_coefficients(basis, f):
    """Fourier coefficients (basis rows) of samples f (N_REF, ...) by the rectangle rule (plain NumPy)."""
    rows = [np.where(s, np.sin(h * TH), np.cos(h * TH)) * (1.0 if h == 0 else 2.0)
            for h, s in zip(basis.row_harmonic, basis.row_is_sin)]
    return np.stack(rows) @ f / N_REF


def synth(basis, X):
    """x(θ) on the reference grid (N_REF, n) from coefficients X (n_rows, n) (plain NumPy)."""
    cols = [np.where(s, np.sin(h * TH), np.cos(h * TH)) for h, s in zip(basis.row_harmonic, basis.row_is_sin)]
    return np.stack(cols, 1) @ np.asarray(X)


def force_fn(basis):
    """Compiled ``(element, X) -> fourier_force`` for one basis (the element is a pytree argument)."""
    return jax.jit(lambda e, X: e.fourier_force(basis, X, X, 1.0))


def random_motion(rng, basis, scale=1.0, decay=0.6):
    amp = np.array([1.0 if h == 0 else decay ** h for h in basis.row_harmonic])
    return jnp.asarray(scale * rng.normal(size=(basis.n_rows, basis.n_dof)) * amp[:, None])


# motions: partly closed (one or several contact intervals), always open, always closed, interference, odd basis
CASES = [(tuple(range(6)), 0.3, 1.0), (tuple(range(8)), 0.0, 1.0), (tuple(range(4)), 50.0, 1.0),
         (tuple(range(4)), -50.0, 1.0), (tuple(range(6)), -0.4, 1.0), ((1, 3, 5, 7), 0.2, 1.0),
         (tuple(range(12)), 0.1, 0.9)]


@pytest.mark.parametrize("harmonics,gap,decay", CASES)
def test_exact_equals_sampled_march(harmonics, gap, decay):
    rng = np.random.default_rng(hash((harmonics, gap)) % 2 ** 32)
    basis = HarmonicBasis(harmonics, 2, 64)
    w = np.array([1.0, -0.5])
    e = hb.elements.unilateral(w, 3.0, gap=gap)
    ff = force_fn(basis)
    frac_fn = jax.jit(lambda e, X: e.contact_fraction(basis, X))
    for _ in range(3):
        X = random_motion(rng, basis, decay=decay)
        F = np.asarray(ff(e, X))
        u = synth(basis, X) @ w
        ref = np.outer(sampled_coefficients(basis, 3.0 * np.maximum(u - gap, 0.0)), w)
        scale = max(np.abs(ref).max(), 1e-300)
        assert np.abs(F - ref).max() <= 1e-6 * scale if scale > 1e-300 else np.abs(F).max() == 0
        frac = float(frac_fn(e, X))
        assert abs(frac - np.mean(u > gap)) < 1e-3                     # grid fraction: 1/N_REF per crossing


def test_jacobian_equals_central_differences():
    rng = np.random.default_rng(3)
    basis = HarmonicBasis(tuple(range(6)), 2, 64)
    e = hb.elements.unilateral([1.0, 0.7], 2.0, gap=0.2)
    X = random_motion(rng, basis)
    fx = jax.jit(lambda X: e.fourier_force(basis, X, X, 1.0))
    jac = jax.jit(jax.jacfwd(fx))
    J = np.asarray(jac(X)).reshape(X.size, X.size)
    Jr = np.asarray(jax.jit(jax.jacrev(fx))(X)).reshape(X.size, X.size)
    h = 1e-6
    cols = []
    for i in range(X.size):
        d = jnp.zeros(X.size).at[i].set(h).reshape(X.shape)
        cols.append(np.asarray(fx(X + d) - fx(X - d)).ravel() / (2 * h))
    Jfd = np.stack(cols, 1)
    assert np.abs(J - Jfd).max() <= 1e-6 * np.abs(Jfd).max()
    assert np.abs(J - Jr).max() <= 1e-12 * np.abs(J).max()
    # second derivative (angles moved by the implicit function theorem) vs central differences of the Jacobian
    v = jnp.asarray(rng.normal(size=X.shape))
    Hv = np.asarray(jax.jit(lambda X: jax.jvp(jax.jacfwd(fx), (X,), (v,))[1])(X))
    Hfd = np.asarray(jac(X + h * v) - jac(X - h * v)) / (2 * h)
    assert np.abs(Hv - Hfd).max() <= 1e-5 * np.abs(Hfd).max()
    # parameters: k and gap
    c10 = jax.jit(lambda k, g: hb.elements.unilateral([1.0, 0.7], k, gap=g).fourier_force(basis, X, X, 1.0)[1, 0])
    dk, dg = jax.jit(jax.grad(c10, argnums=(0, 1)))(2.0, 0.2)
    assert abs(dk - (c10(2.0 + h, 0.2) - c10(2.0 - h, 0.2)) / (2 * h)) <= 1e-6 * abs(dk)
    assert abs(dg - (c10(2.0, 0.2 + h) - c10(2.0, 0.2 - h)) / (2 * h)) <= 1e-6 * abs(dg)


def test_several_contacts_equal_single_elements():
    rng = np.random.default_rng(5)
    basis = HarmonicBasis(tuple(range(7)), 3, 64)
    W = rng.normal(size=(4, 3))
    k, g = np.array([1.0, 2.0, 0.5, 3.0]), np.array([0.1, -0.2, 0.0, 5.0])
    X = random_motion(rng, basis)
    multi = hb.elements.unilateral(W, k, gap=g)
    singles = [hb.elements.unilateral(W[i], k[i], gap=g[i]) for i in range(4)]
    f_multi = jax.jit(lambda X: multi.fourier_force(basis, X, X, 1.0))
    f_singles = jax.jit(lambda X: sum(e.fourier_force(basis, X, X, 1.0) for e in singles))
    F, Fs = f_multi(X), f_singles(X)
    assert np.abs(F - Fs).max() <= 1e-12 * np.abs(Fs).max()
    J, Js = jax.jit(jax.jacfwd(f_multi))(X), jax.jit(jax.jacfwd(f_singles))(X)
    assert np.abs(J - Js).max() <= 1e-12 * np.abs(Js).max()


def test_aft_fallback_converges_to_exact():
    rng = np.random.default_rng(7)
    X = random_motion(rng, HarmonicBasis(tuple(range(5)), 1, 64))
    exact = hb.elements.unilateral([1.0], 1.0, gap=0.1).fourier_force(HarmonicBasis(tuple(range(5)), 1, 64), X, X, 1.0)
    errs = []
    for n in (256, 1024):
        basis = HarmonicBasis(tuple(range(5)), 1, n)
        aft = hb.elements.unilateral([1.0], 1.0, gap=0.1, method="aft").fourier_force(basis, X, X, 1.0)
        errs.append(float(np.abs(aft - exact).max()))
    assert errs[1] < errs[0] / 8                 # second order in 1/N (kinks)
    assert errs[1] < 1e-4 * np.abs(exact).max()


def test_stuck_tangent():
    for gap, frac in ((-0.1, 1.0), (0.1, 0.0), (0.0, 0.5)):
        K, C = hb.elements.unilateral([1.0, -1.0], 4.0, gap=gap).stuck_tangent(2)
        np.testing.assert_allclose(K, 4.0 * frac * np.array([[1, -1], [-1, 1]]), atol=0)
        assert not np.any(C)


def test_solve_matches_aft_solve():
    """NLvib example 03's chain at one frequency: exact and fine AFT (2^12 samples) agree to 1e-6."""
    M, K, C = np.eye(2), np.array([[2.0, -1.0], [-1.0, 2.0]]), 0.02 * np.array([[2.0, -1.0], [-1.0, 2.0]])
    sols = []
    for method, nt in (("exact", None), ("aft", 4096)):
        m = hb.Model(M=M, C=C, K=K, force=[0.1, 0.0],
                     elements=[hb.elements.unilateral([1.0, 0.0], 100.0, gap=1.0, method=method)])
        s = hb.solve(m, omega=0.9, harmonics=9, n_time=nt, guess=None)
        sols.append(s)
    a, b = (s.harmonic_amplitude(dof=0, h=1) for s in sols)
    assert abs(a - b) <= 1e-6 * abs(a)


def test_solve_matches_time_integration():
    """NLvib example 03's chain (k_i = 0, 1, 1, D = 0.03 K, force 0.1 on x2) with a softer, nearer stop (k = 5,
    gap 0.2 on x1) at Ω = 0.7, where x1 hits the stop: a diffrax integration (Dormand–Prince 8, rtol 1e-10) from
    the HB state over one period stays on the HB orbit to the truncation error, which falls with H."""
    M, K = np.eye(2), np.array([[1.0, -1.0], [-1.0, 2.0]])
    m = hb.Model(M=M, C=0.03 * K, K=K, force=[0.0, 0.1],
                 elements=[hb.elements.unilateral([1.0, 0.0], 5.0, gap=0.2)])
    w = 0.7
    th = 2 * np.pi * np.arange(256) / 256
    devs = []
    for H in (15, 25):
        s = hb.solve(m, omega=w, harmonics=H)
        assert s.status == 0
        b = s.basis
        X = np.asarray(b.as_matrix(s.X))
        x = b.synthesis(th) @ X
        dS = np.stack([np.where(sn, h * np.cos(h * th), -h * np.sin(h * th))
                       for h, sn in zip(b.row_harmonic, b.row_is_sin)], 1)
        assert np.abs(x[:, 0]).max() > 0.2 + 0.1                     # the stop is hit
        tr = hb.timeint.smooth.integrate(m, x[0], w * (dS @ X)[0], (0.0, 2 * np.pi / w), ts=th / w, omega=w)
        assert bool(np.all(tr.ok))
        devs.append(np.abs(np.asarray(tr.x)[0] - x).max() / np.abs(x).max())
    assert devs[1] < 1e-3 and devs[1] < devs[0] / 2, devs


@pytest.mark.parametrize("kwargs,name", [(dict(k=0.0), "k"), (dict(k=-1.0), "k"), (dict(k=np.nan), "k"),
                                         (dict(gap=np.inf), "gap"), (dict(method="fft"), "method"),
                                         (dict(k=[1.0, 2.0, 3.0]), "k"), (dict(w=[0.0, 0.0]), "w"),
                                         (dict(w=[[1.0, 0.0], [0.0, 1.0]], gap=[0.0, 1.0, 2.0]), "gap")])
def test_bad_input(kwargs, name):
    args = dict(w=[1.0, 0.0], k=1.0, gap=0.0) | kwargs
    with pytest.raises(ValueError, match=name):
        hb.elements.unilateral(args.pop("w"), args.pop("k"), **args)
