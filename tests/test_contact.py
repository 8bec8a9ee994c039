"""The 2-D friction contact with normal load from the gap: coefficients (exact transition angles, and the sampled
loop ``method="aft"``) vs an independent sequential march (2^16 samples) for motions that stick, slip, open and
re-close, on fixed cases and a random fixed-seed family; without lift-off vs the exact Jenkins element with wedge
coupling (to 1e-12, forces and Jacobians); Jacobian vs central differences; several contacts vs single elements;
the host-callback path (other backends) vs the FFI kernel; HB vs a central-difference time integration
(amplitude, lift-off fraction, dissipation per cycle); stuck tangent; bad input."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from contact_reference import central_difference, march_loop

import hbjax as hb
from hbjax.fourier import HarmonicBasis

N_REF = 2 ** 16
TH = 2 * np.pi * np.arange(N_REF) / N_REF
BASIS = HarmonicBasis(tuple(range(6)), 2, 64)
WT, WN = np.array([1.0, -0.5]), np.array([0.3, 1.0])


def rows(basis, th=TH):
    return np.stack([np.where(s, np.sin(h * th), np.cos(h * th)) for h, s in zip(basis.row_harmonic, basis.row_is_sin)], 1)


def project(basis, f):
    return (rows(basis) * (np.where(basis.row_harmonic == 0, 1.0, 2.0) / N_REF)).T @ f


def motion(seed, basis=BASIS, decay=0.6):
    rng = np.random.default_rng(seed)
    amp = np.array([1.0 if h == 0 else decay ** h for h in basis.row_harmonic])
    return jnp.asarray(rng.normal(size=(basis.n_rows, basis.n_dof)) * amp[:, None])


def reference_force(basis, X, wt, wn, kt, kn, mu, n0):
    """Element force coefficients from the sequential march (with exact re-contact angles by Brent's method)."""
    x = rows(basis) @ np.asarray(X)
    ut, un = x @ wt, x @ wn
    N = np.maximum(n0 + kn * un, 0.0)

    def at(w, off=0.0, k=1.0):
        return lambda th: off + k * float((rows(basis, np.atleast_1d(th)) @ np.asarray(X) @ w)[0])

    T = march_loop(ut, N, kt, mu, recontact=(at(wn, n0, kn), at(wt)))
    return np.outer(project(basis, T), wt) + np.outer(project(basis, N), wn), np.mean(N <= 0)


FF = jax.jit(lambda e, X: e.fourier_force(BASIS, X, X, 1.0))
LIFT = jax.jit(lambda e, X: e.liftoff_fraction(BASIS, X))
# value and Jacobian in one compiled call, shared by every element of the same structure
VJ = jax.jit(lambda e, X: (e.fourier_force(BASIS, X, X, 1.0), jax.jacfwd(lambda Y: e.fourier_force(BASIS, Y, Y, 1.0))(X)))

# (seed, mu, n0): slip + stick closed; open and re-closed (twice for seed 3); always open; full stick; touching
CASES = [(0, 0.3, 2.0), (1, 0.3, 0.3), (3, 0.5, 0.2), (2, 0.3, -5.0), (4, 50.0, 2.0), (5, 0.5, 0.0)]


@pytest.mark.parametrize("seed,mu,n0,method", [c + ("exact",) for c in CASES] + [(1, 0.3, 0.3, "aft"),
                                                                                  (5, 0.5, 0.0, "aft")])
def test_equals_sequential_march(seed, mu, n0, method):
    X = motion(seed)
    e = hb.elements.contact(WT, WN, kt=2.0, kn=1.5, mu=mu, n0=n0, n_samples=2 ** 14, method=method)
    ref, open_frac = reference_force(BASIS, X, WT, WN, 2.0, 1.5, mu, n0)
    F = np.asarray(FF(e, X))
    scale = np.abs(ref).max()
    if scale == 0:
        assert np.abs(F).max() == 0
    else:
        assert np.abs(F - ref).max() <= 1e-6 * scale
    assert abs(float(LIFT(e, X)) - open_frac) <= 2 / N_REF * 4       # the grid's fraction: ≤ 1/N per crossing


def closed_intervals(basis, X, wn, kn, n0):
    """Number of closed intervals (N > 0) per period on the reference grid."""
    pos = n0 + kn * (rows(basis) @ np.asarray(X) @ wn) > 0
    return int(np.sum(pos & ~np.roll(pos, 1)))


def test_random_family_equals_sequential_march():
    """30 random motions and contacts (fixed seed): the exact coefficients = the sequential march (2^16 samples)
    to 1e-6 of the largest coefficient; the family holds contacts that never open, open once and open twice or
    more per period."""
    rng = np.random.default_rng(30)
    counts = []
    for k in range(30):
        X = motion(100 + k, decay=0.6 if k % 2 else 0.95)                  # every other one rich in harmonics
        kt, kn, mu, n0 = rng.uniform(0.5, 3.0), rng.uniform(0.5, 3.0), rng.uniform(0.05, 2.0), rng.uniform(-0.5, 2.0)
        e = hb.elements.contact(WT, WN, kt=kt, kn=kn, mu=mu, n0=n0)
        ref, _ = reference_force(BASIS, X, WT, WN, kt, kn, mu, n0)
        F = np.asarray(FF(e, X))
        assert np.abs(F - ref).max() <= 1e-6 * np.abs(ref).max(), (k, kt, kn, mu, n0)
        counts.append(closed_intervals(BASIS, X, WN, kn, n0))
    counts = np.array(counts)
    assert np.sum(counts == 0) >= 1 and np.sum(counts == 1) >= 5 and np.sum(counts >= 2) >= 5, counts


def test_without_liftoff_equals_exact_jenkins():
    """N > 0 throughout: the contact is the exact Jenkins element with slip force μ n0 and coupling μ kn w_n plus
    the normal spring, forces and Jacobians to 1e-12 (slipping, and stuck throughout at μ = 50)."""
    for seed, mu in ((0, 0.3), (4, 50.0)):
        X = motion(seed)
        n0, kn, kt = 2.0, 1.5, 2.0
        e = hb.elements.contact(WT, WN, kt=kt, kn=kn, mu=mu, n0=n0)
        assert abs(float(LIFT(e, X))) <= 1e-15
        j = hb.elements.jenkins(WT, kt, mu * n0, normal_coupling=(WN, kn), mu=mu)
        normal = hb.elements.unilateral(WN, kn, gap=-n0 / kn)               # kn·max(u_n + n0/kn, 0) along w_n
        F, J = VJ(e, X)
        Fj, Jj = VJ(j, X)
        Fn, Jn = VJ(normal, X)
        assert np.abs(F - Fj - Fn).max() <= 1e-12 * np.abs(Fj).max()
        assert np.abs(J - Jj - Jn).max() <= 1e-12 * np.abs(Jj).max()


@pytest.mark.parametrize("seed,mu,n0", [(1, 0.3, 0.3), (202, 1.34, 0.07), (203, 3.0, 0.98), (4, 50.0, 2.0)])
def test_jacobian_equals_central_differences(seed, mu, n0):
    """Slip and lift-off (once, twice per period), sticking after re-contact, and stuck throughout: the
    re-contact angle's motion (the matrix E) is part of the derivative."""
    X = motion(seed)
    e = hb.elements.contact(WT, WN, kt=2.0, kn=1.5, mu=mu, n0=n0)
    J = np.asarray(VJ(e, X)[1]).reshape(X.size, X.size)
    h = 1e-6
    cols = []
    for i in range(X.size):
        d = jnp.zeros(X.size).at[i].set(h).reshape(X.shape)
        cols.append(np.asarray(FF(e, X + d) - FF(e, X - d)).ravel() / (2 * h))
    Jfd = np.stack(cols, 1)
    assert np.abs(J - Jfd).max() <= 1e-6 * np.abs(Jfd).max()


@pytest.mark.parametrize("seed,mu,n0", [(1, 0.3, 0.3), (202, 1.34, 0.07)])
def test_second_derivative_equals_central_differences(seed, mu, n0):
    """d/dX (J v) along w (as the peak's extended system takes it) = central differences of J v to 1e-6."""
    X = motion(seed)
    e = hb.elements.contact(WT, WN, kt=2.0, kn=1.5, mu=mu, n0=n0)
    rng = np.random.default_rng(seed)
    v, w = (jnp.asarray(rng.normal(size=X.shape)) for _ in range(2))
    Jv = jax.jit(lambda Y: jax.jvp(lambda Z: e.fourier_force(BASIS, Z, Z, 1.0), (Y,), (v,))[1])
    H = jax.jit(lambda Y: jax.jvp(Jv, (Y,), (w,))[1])(X)
    h = 1e-5
    Hfd = (Jv(X + h * w) - Jv(X - h * w)) / (2 * h)
    assert np.abs(H - Hfd).max() <= 1e-6 * np.abs(Hfd).max()


def test_host_callback_equals_kernel(monkeypatch):
    """``HBJAX_NATIVE_SEARCH=0`` (as on other backends): the same kernel on the host through ``pure_callback``
    gives the FFI call's forces and Jacobians to round-off."""
    X = motion(3)
    e = hb.elements.contact(WT, WN, kt=2.0, kn=1.5, mu=0.5, n0=0.6)
    F, J = VJ(e, X)
    monkeypatch.setenv("HBJAX_NATIVE_SEARCH", "0")
    Fh, Jh = jax.jit(lambda X: (e.fourier_force(BASIS, X, X, 1.0),
                                jax.jacfwd(lambda Y: e.fourier_force(BASIS, Y, Y, 1.0))(X)))(X)
    assert np.abs(F - Fh).max() <= 1e-14 * np.abs(F).max()
    assert np.abs(J - Jh).max() <= 1e-14 * np.abs(J).max()


def test_several_contacts_equal_single_elements():
    X = motion(7)
    Wt = np.array([[1.0, -0.5], [0.2, 1.0], [1.0, 1.0]])
    Wn = np.array([[0.3, 1.0], [1.0, 0.0], [-0.5, 0.4]])
    kt, kn, mu, n0 = np.array([2.0, 1.0, 3.0]), np.array([1.5, 0.7, 2.0]), np.array([0.3, 0.5, 0.2]), \
        np.array([0.3, 0.1, 1.0])
    multi = hb.elements.contact(Wt, Wn, kt=kt, kn=kn, mu=mu, n0=n0)
    singles = [hb.elements.contact(Wt[i], Wn[i], kt=kt[i], kn=kn[i], mu=mu[i], n0=n0[i]) for i in range(3)]
    F, J = VJ(multi, X)
    parts = [VJ(e, X) for e in singles]
    Fs, Js = sum(p[0] for p in parts), sum(p[1] for p in parts)
    assert np.abs(F - Fs).max() <= 1e-12 * np.abs(Fs).max()
    assert np.abs(J - Js).max() <= 1e-12 * np.abs(Js).max()
    fr = np.asarray(multi.liftoff_fraction(BASIS, X))
    assert fr.shape == (3,) and np.all((fr >= 0) & (fr <= 1))


def wedge_model(force=0.3, n0=0.1):
    """A 1-DOF oscillator (m = k = 1, c = 0.1) on a wedge-type contact: u_t = x, u_n = 0.5 x (kt 1.5, kn 1,
    μ 0.5): the normal load 0.1 + 0.5 x opens over part of the cycle."""
    el = hb.elements.contact([1.0], [0.5], kt=1.5, kn=1.0, mu=0.5, n0=n0)
    return hb.Model(M=[[1.0]], C=[[0.1]], K=[[1.0]], force=[force], elements=[el]), el


def compare_with_time_integration(om, H):
    m, el = wedge_model()
    s = hb.solve(m, omega=om, harmonics=H)
    assert s.status == 0
    b = s.basis
    X = jnp.asarray(b.as_matrix(s.X))
    th, ut, Nv, T = el.loop(b, X)
    Xn = np.asarray(X)[:, 0]
    x0 = float(rows(b, np.zeros(1))[0] @ Xn)
    v0 = om * float(np.where(b.row_is_sin, b.row_harmonic, 0.0) @ Xn)
    t, x, y, Tt, Nt = central_difference([[1.0]], [[0.1]], [[1.0]], [0.3], om, ([1.0], [0.5], [1.5], [1.0], [0.5], [0.1]),
                                         [x0], [v0], [float(ut[0] - T[0] / 1.5)], 80, 4096)
    a1 = 2 * np.hypot(np.mean(x[:, 0] * np.cos(om * t)), np.mean(x[:, 0] * np.sin(om * t)))
    du = np.diff(np.concatenate([x[:, 0], x[:1, 0]]))
    diss = np.sum(0.5 * (Tt[:, 0] + np.roll(Tt[:, 0], -1)) * du)            # ∮ T du_t (trapezoidal)
    return (float(s.harmonic_amplitude(0, 1)), a1), (float(el.liftoff_fraction(b, X)), np.mean(Nt[:, 0] <= 0)), \
        (float(el.dissipation(b, X)), diss)


def test_solve_matches_time_integration():
    """Ω = 1.1, H = 15: the contact is open about half the cycle; the HB amplitude, lift-off fraction and energy
    dissipated per cycle equal a central-difference integration (4096 steps per period, 80 periods from the HB
    state) to 1e-4 (amplitude, dissipation) and 1e-3 (fraction: the integration's grid)."""
    (a, a_ref), (f, f_ref), (d, d_ref) = compare_with_time_integration(1.1, 15)
    assert 0.3 < f < 0.7
    assert abs(a - a_ref) <= 1e-4 * a_ref
    assert abs(f - f_ref) <= 1e-3
    assert abs(d - d_ref) <= 1e-4 * d_ref


@pytest.mark.slow
@pytest.mark.parametrize("om", [0.8, 1.4, 1.8])
def test_solve_matches_time_integration_more_frequencies(om):
    (a, a_ref), (f, f_ref), (d, d_ref) = compare_with_time_integration(om, 15)
    assert abs(a - a_ref) <= 1e-4 * a_ref
    assert abs(f - f_ref) <= 1e-3
    assert abs(d - d_ref) <= 1e-4 * max(d_ref, 1e-12)


def test_stuck_tangent():
    wt, wn = np.array([1.0, 0.0]), np.array([0.5, 1.0])
    K, C = hb.elements.contact(wt, wn, kt=2.0, kn=3.0, mu=0.3, n0=1.0).stuck_tangent(2)
    np.testing.assert_allclose(K, 2.0 * np.outer(wt, wt) + 3.0 * np.outer(wn, wn), rtol=1e-15)
    assert not np.any(C)
    K, _ = hb.elements.contact(wt, wn, kt=2.0, kn=3.0, mu=0.3, n0=-1.0).stuck_tangent(2)
    assert not np.any(K)


@pytest.mark.parametrize("kwargs,name", [
    (dict(kn=0.0), "kn"), (dict(kn=-1.0), "kn"), (dict(kt=0.0), "kt"), (dict(mu=-0.1), "mu"), (dict(n0=np.nan), "n0"),
    (dict(w_n=[1.0, 0.0, 0.0]), "w_n"), (dict(w_t=[0.0, 0.0]), "w_t"), (dict(n_samples=8), "n_samples"),
    (dict(method="sampled"), "method"),
    (dict(w_t=[[1.0, 0.0], [0.0, 1.0]], w_n=[[0.0, 1.0], [1.0, 0.0]], mu=[0.1, 0.2, 0.3]), "mu")])
def test_bad_input(kwargs, name):
    args = dict(w_t=[1.0, 0.0], w_n=[0.0, 1.0], kt=1.0, kn=1.0, mu=0.3, n0=1.0) | kwargs
    with pytest.raises(ValueError, match=name):
        hb.elements.contact(args.pop("w_t"), args.pop("w_n"), **args)
