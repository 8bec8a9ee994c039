"""Jenkins friction element: exact transition-angle coefficients against independent references.

References: Griffin's closed-form describing function (derived in
``hbjax.elements.jenkins.griffin_describing_function``), a time-marched hysteresis sampled at 2^16
points per period (AFT), a sequential event march with quadrature (``tests/helpers.py``), the
sequential sampled march, central finite differences, separate one-contact elements.
"""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import hbjax as hb
from hbjax.elements.jenkins import griffin_describing_function

from helpers import reference_aft, reference_jenkins

KD, S0 = 1.5, 1.0
BASIS = hb.HarmonicBasis(tuple(range(0, 6)), 1, 64)

# one compiled program per element structure, shared by every test and load case (the element is an
# argument, not a constant): compiling the exact element dominates this file's run time
coef_of = jax.jit(lambda e, basis, X: e.scalar_coefficients(basis, X), static_argnums=1)
events_of = jax.jit(lambda e, basis, X: e.events(basis, X), static_argnums=1)
force_of = jax.jit(lambda e, basis, v: e.fourier_force(basis, v.reshape(basis.n_rows, -1), None, 1.0).reshape(-1),
                   static_argnums=1)
force_jac = jax.jit(jax.jacfwd(force_of, argnums=2), static_argnums=1)
hysteresis_of = jax.jit(lambda e, basis, X: e.hysteresis(basis, X), static_argnums=1)


def coeffs_X(c1=0.0, s1=0.0, basis=BASIS, extra=None):
    X = np.zeros((basis.n_rows, 1))
    X[basis.cos_row(1), 0] = c1
    X[basis.sin_row(1), 0] = s1
    if extra is not None:
        X[:, 0] += extra
    return jnp.asarray(X)


def random_X(seed, scale=2.0, basis=BASIS):
    rng = np.random.default_rng(seed)
    decay = (1.0 + basis.row_harmonic) ** -2.0
    return jnp.asarray((rng.normal(size=basis.n_rows) * decay * scale)[:, None])


def test_griffin_closed_form_1e12():
    """Constant N, u = A cos θ: c1, s1 equal the closed form to 1e-12 from 1.001× to 100× the stick limit."""
    e = hb.elements.jenkins([1.0], kd=KD, slip_force=S0)
    A_stick = S0 / KD
    A = A_stick * np.geomspace(1.001, 100.0, 25)
    C = np.stack([np.asarray(coef_of(e, BASIS, coeffs_X(a))) for a in A])
    c1, s1 = griffin_describing_function(A, KD, S0)
    scale = KD * A
    assert np.max(np.abs(C[:, BASIS.cos_row(1)] - c1) / scale) < 1e-12
    assert np.max(np.abs(C[:, BASIS.sin_row(1)] - s1) / scale) < 1e-12
    # odd symmetry of the loop: no mean, no even harmonics
    even = [BASIS.cos_row(0), BASIS.cos_row(2), BASIS.sin_row(2), BASIS.cos_row(4), BASIS.sin_row(4)]
    assert np.max(np.abs(C[:, even]) / scale[:, None]) < 1e-12
    # dissipated energy from the coefficients: -π A s1 = 4 S (A - S/kd) (Griffin 1980)
    W = -np.pi * A * C[:, BASIS.sin_row(1)]
    assert np.max(np.abs(W - 4 * S0 * (A - S0 / KD)) / (S0 * A)) < 1e-12


def test_full_stick_is_linear_spring_and_full_slip_is_4S_over_pi():
    e = hb.elements.jenkins([1.0], kd=KD, slip_force=S0, eta=0.5, delta=0.3)
    # small multi-harmonic u: full stick, T = kd (u - y_s): every harmonic h >= 1 is kd times u's
    X = 0.05 * random_X(3)
    c = np.asarray(coef_of(e, BASIS, X))
    ev = events_of(e, BASIS, X)
    assert bool(ev.full_stick) and int(ev.count) == 0
    np.testing.assert_allclose(c[1:], KD * np.asarray(X[1:, 0]), rtol=0, atol=1e-14)
    # centre-of-range convention: y_s = ½[max(u - S/kd) + min(u + S/kd)] (checked on a fine grid)
    th = np.linspace(0, 2 * np.pi, 200001)
    u = BASIS.synthesis(th) @ np.asarray(X[:, 0])
    S = np.asarray(e.slip_force_samples(BASIS, X, th))
    ys = 0.5 * (np.max(u - S / KD) + np.min(u + S / KD))
    assert abs(c[0] - KD * (X[0, 0] - ys)) < 1e-9
    # huge amplitude, constant N: the fundamental tends to 4S/π (error S/(kd A) relative)
    e0 = hb.elements.jenkins([1.0], kd=KD, slip_force=S0)
    A = 1e4
    c = np.asarray(coef_of(e0, BASIS, coeffs_X(A)))
    amp = np.hypot(c[BASIS.cos_row(1)], c[BASIS.sin_row(1)])
    assert abs(amp / (4 * S0 / np.pi) - 1) < 2 * S0 / (KD * A)


CASES = [(0.0, 0.0), (0.5, 0.0), (0.9, np.pi / 2), (0.95, 1.0), (0.95, -2.5), (0.7, np.pi)]


@pytest.mark.parametrize("eta,delta", CASES)
def test_multiharmonic_matches_aft_2_16(eta, delta):
    """Multi-harmonic u, varying N: exact coefficients match the 2^16-sample marched hysteresis to 1e-6."""
    ex = hb.elements.jenkins([1.0], kd=KD, slip_force=S0, eta=eta, delta=delta)
    af = hb.elements.jenkins([1.0], kd=KD, slip_force=S0, eta=eta, delta=delta, method="aft", n_samples=2**16)
    for seed in range(3):
        X = random_X(seed, scale=3.0)
        ev = events_of(ex, BASIS, X)
        assert int(ev.count) >= 2 and not bool(ev.overflow)
        c = np.asarray(coef_of(ex, BASIS, X))
        ca = np.asarray(coef_of(af, BASIS, X))
        assert np.max(np.abs(c - ca)) < 1e-6 * max(1.0, np.max(np.abs(c)))


def test_vectorised_march_equals_sequential_scan():
    """Second, independent event search (sequential march over grid intervals, Brent roots, quadrature of
    each segment: ``tests/helpers.py``) gives the same coefficients to 1e-11 on loops without grazing
    slips shorter than its grid interval (the march can miss those; the loop search cannot, it uses
    the analytic local maxima)."""
    ex = hb.elements.jenkins([1.0], kd=KD, slip_force=S0, eta=0.5, delta=0.0)
    for seed in (1, 2):
        X = random_X(seed, scale=3.0)
        c = np.asarray(coef_of(ex, BASIS, X))
        U, S, _ = ex.trig_coeffs(BASIS, X)
        cs, _ = reference_jenkins(BASIS, U[0], S[0], KD)
        assert int(events_of(ex, BASIS, X).count) == 6
        assert np.max(np.abs(c - np.asarray(cs))) < 1e-11 * np.max(np.abs(c))


@pytest.mark.parametrize("eta,delta", CASES)
def test_same_coefficients_as_the_sequential_reference_1e12(eta, delta):
    """Every existing load case, small to large multi-harmonic amplitudes (full stick, few and many
    events): the coefficients equal the sequential reference march to 1e-12 (relative to max(1, |c|)),
    including the full-stick convention (centre of the admissible range)."""
    ex = hb.elements.jenkins([1.0], kd=KD, slip_force=S0, eta=eta, delta=delta)
    counts = set()
    for seed, scale in [(0, 0.05), (1, 0.3), (2, 1.0), (3, 3.0), (4, 10.0), (5, 3.0)]:
        X = random_X(seed, scale=scale)
        U, S, _ = ex.trig_coeffs(BASIS, X)
        ref, n_ev = reference_jenkins(BASIS, U[0], S[0], KD)
        counts.add(n_ev)
        c = np.asarray(coef_of(ex, BASIS, X))
        assert int(events_of(ex, BASIS, X).count) == n_ev
        assert np.max(np.abs(c - ref)) < 1e-12 * max(1.0, np.max(np.abs(ref))), (seed, scale)
    assert 0 in counts and max(counts) >= 6


def test_slip_start_far_into_its_bracket():
    """A slip+ start 1.03 rad after its stop, in a bracket 2.4 rad long (sigmoid rise of k_d(u - y_c) - S):
    the coefficients equal the sequential reference march to 1e-12 (7 safeguarded Newton steps left it
    0.04 rad off, a coefficient error of 3e-5; the point is on the FRF of test_engine's random Griffin lane 19)."""
    ex = hb.elements.jenkins([1.0], kd=2.3536190897580935, slip_force=0.1359502521857372,
                             load=([0.6095741063800373], [-0.4812612553232544]))
    X = jnp.asarray([[-0.010124951189790302], [-0.1588821253428441], [1.0100886565414209], [-0.14910032500178458],
                     [0.03230771271201351], [-0.054074462308806207], [0.09765373708663923], [-0.1281906264197351],
                     [-0.029763080605010313], [-0.02708643518177736], [-0.009653181921318765]])
    U, S, _ = ex.trig_coeffs(BASIS, X)
    ref, n_ev = reference_jenkins(BASIS, U[0], S[0], ex.kd)
    assert n_ev == 8 and int(events_of(ex, BASIS, X).count) == 8
    assert np.max(np.abs(np.asarray(coef_of(ex, BASIS, X)) - ref)) < 1e-12 * max(1.0, np.max(np.abs(ref)))


def test_several_contacts_equal_separate_elements():
    """One element with 4 contacts (different directions, stiffnesses, loads, a wedge coupling) equals the
    sum of 4 one-contact elements to 1e-12, forces and Jacobians, under jit; events per contact too."""
    basis = hb.HarmonicBasis(tuple(range(0, 5)), 3, 32)
    W = np.array([[1.0, 0, 0], [0, 1.0, -1.0], [0.5, 0, 1.0], [1.0, -1.0, 0]])
    kd, sf = np.array([1.5, 2.0, 0.7, 1.1]), np.array([1.0, 0.4, 0.9, 0.6])
    eta, delta = np.array([0.0, 0.5, 0.9, 0.3]), np.array([0.0, 1.0, np.pi / 2, -2.0])
    wn = np.array([[0, 0, 0.0], [0, 0, 1.0], [1.0, 0, 0], [0, 1.0, 0]])
    kn = np.array([0.0, 0.3, 0.2, 0.1])
    many = hb.elements.jenkins(W, kd=kd, slip_force=sf, eta=eta, delta=delta, normal_coupling=(wn, kn), mu=0.5)
    ones = [hb.elements.jenkins(W[i], kd=kd[i], slip_force=sf[i], eta=eta[i], delta=delta[i],
                                normal_coupling=(wn[i] if kn[i] else [1.0, 0, 0], kn[i]), mu=0.5) for i in range(4)]
    rng = np.random.default_rng(3)
    X = jnp.asarray(rng.normal(size=(basis.n_rows, 3)) * 2.0 / (1 + basis.row_harmonic[:, None]) ** 2)
    v = X.reshape(-1)
    Fm = force_of(many, basis, v)
    Fs = sum(force_of(e, basis, v) for e in ones)
    assert np.max(np.abs(np.asarray(Fm - Fs))) < 1e-12 * np.max(np.abs(np.asarray(Fs)))
    Jm = force_jac(many, basis, v)
    Js = sum(force_jac(e, basis, v) for e in ones)
    assert np.max(np.abs(np.asarray(Jm - Js))) < 1e-12 * np.max(np.abs(np.asarray(Js)))
    ev = events_of(many, basis, X)
    counts = [int(events_of(e, basis, X).count) for e in ones]
    assert [int(c) for c in ev.count] == counts and max(counts) >= 2
    assert np.asarray(coef_of(many, basis, X)).shape == (4, basis.n_rows)


@pytest.mark.parametrize("N", [64, 256, 1024, 4096])
def test_aft_associative_scan_equals_sequential_march(N):
    """The parallel-prefix AFT equals the sequential sampled march (same full-stick convention) to 1e-12,
    with slipping, full-stick and varying-load loops."""
    for eta, delta, scale, seed in [(0.0, 0.0, 3.0, 1), (0.9, np.pi / 2, 3.0, 2), (0.5, 1.0, 0.05, 3), (0.95, -2.5, 10.0, 4)]:
        af = hb.elements.jenkins([1.0], kd=KD, slip_force=S0, eta=eta, delta=delta, method="aft", n_samples=N)
        X = random_X(seed, scale=scale)
        th, u, T = (np.asarray(a) for a in hysteresis_of(af, BASIS, X))
        S = np.asarray(af.slip_force_samples(BASIS, X, th))
        Tr = reference_aft(u, S, KD)
        assert np.max(np.abs(T - Tr)) < 1e-12 * max(1.0, np.max(np.abs(Tr)))
        c = np.asarray(coef_of(af, BASIS, X))
        cr = BASIS.synthesis(th).T @ Tr * np.where(BASIS.row_harmonic == 0, 1.0, 2.0) / N
        assert np.max(np.abs(c - cr)) < 1e-12 * max(1.0, np.max(np.abs(cr)))


def test_aft_converges_second_order():
    """AFT error vs the exact element falls as N^-2 (fitted slope in [-2.4, -1.6])."""
    ex = hb.elements.jenkins([1.0], kd=KD, slip_force=S0, eta=0.8, delta=0.4)
    X = random_X(7, scale=3.0)
    c = np.asarray(coef_of(ex, BASIS, X))
    Ns = [2**8, 2**10, 2**12, 2**14]
    errs = []
    for n in Ns:
        af = hb.elements.jenkins([1.0], kd=KD, slip_force=S0, eta=0.8, delta=0.4, method="aft", n_samples=n)
        errs.append(np.max(np.abs(np.asarray(coef_of(af, BASIS, X)) - c)))
    slope = np.polyfit(np.log(Ns), np.log(errs), 1)[0]
    assert -2.4 < slope < -1.6, (errs, slope)


@pytest.mark.parametrize("eta,delta", [(0.0, 0.0), (0.9, np.pi / 2), (0.95, 0.0)])
def test_energy_per_period(eta, delta):
    """∮T du from the time-marched loop (2^16 samples) is ≥ 0 and equals the coefficient formula
    π Σ_h h (s_h^u c_h^T − c_h^u s_h^T) to 1e-6."""
    ex = hb.elements.jenkins([1.0], kd=KD, slip_force=S0, eta=eta, delta=delta)
    af = hb.elements.jenkins([1.0], kd=KD, slip_force=S0, eta=eta, delta=delta, method="aft", n_samples=2**16)
    for seed in (11, 12):
        X = random_X(seed, scale=3.0)
        c = np.asarray(coef_of(ex, BASIS, X))
        U = np.asarray(X[:, 0])
        W_coef = 0.0
        for h in BASIS.harmonics[1:]:
            ci, si = BASIS.cos_row(h), BASIS.sin_row(h)
            W_coef += np.pi * h * (U[si] * c[ci] - U[ci] * c[si])
        th, u, T = (np.asarray(a) for a in hysteresis_of(af, BASIS, X))
        du = np.diff(np.concatenate([u, u[:1]]))
        Tm = 0.5 * (T + np.roll(T, -1))
        W_loop = np.sum(Tm * du)
        assert W_loop > 0 and W_coef > 0
        assert abs(W_loop - W_coef) < 1e-6 * max(1.0, W_coef)


coef_jacfwd = jax.jit(jax.jacfwd(lambda e, v: e.scalar_coefficients(BASIS, v[:, None]), argnums=1))
coef_jacrev = jax.jit(jax.jacrev(lambda e, v: e.scalar_coefficients(BASIS, v[:, None]), argnums=1))


@pytest.mark.parametrize("eta,delta", [(0.0, 0.0), (0.9, np.pi / 2), (0.95, 0.7)])
def test_jacobian_matches_central_differences(eta, delta):
    ex = hb.elements.jenkins([1.0], kd=KD, slip_force=S0, eta=eta, delta=delta)
    f = lambda v: coef_of(ex, BASIS, v[:, None])
    J = np.asarray(coef_jacfwd(ex, random_X(21, 3.0)[:, 0]))
    Jr = np.asarray(coef_jacrev(ex, random_X(21, 3.0)[:, 0]))
    x0 = np.asarray(random_X(21, 3.0)[:, 0])
    eps = 1e-6
    Jfd = np.stack([(np.asarray(f(jnp.asarray(x0 + eps * e))) - np.asarray(f(jnp.asarray(x0 - eps * e)))) / (2 * eps)
                    for e in np.eye(x0.size)], axis=1)
    assert np.max(np.abs(J - Jfd)) < 1e-6 * max(1.0, np.max(np.abs(J)))
    assert np.max(np.abs(J - Jr)) < 1e-12 * np.max(np.abs(J))


def _coef_in(v, p, eta, delta):
    """Coefficients as a function of the displacement coefficients v and the element's (k_d, μN0)."""
    ex = hb.elements.jenkins([1.0], kd=p[0], slip_force=p[1], eta=eta, delta=delta)
    return ex.scalar_coefficients(BASIS, v[:, None])


coef_jac_all = jax.jit(jax.jacfwd(_coef_in, argnums=(0, 1)), static_argnums=(2, 3))
coef_hessian = jax.jit(jax.hessian(_coef_in, argnums=(0, 1)), static_argnums=(2, 3))


@pytest.mark.parametrize("eta,delta", [(0.0, 0.0), (0.9, np.pi / 2)])
def test_second_derivatives_match_central_differences_of_the_jacobian(eta, delta):
    """Hessians (in X and in k_d, μN0) = central differences of the exact Jacobian to 1e-6: the angles move
    with X (implicit function theorem), which first derivatives may ignore but second derivatives may not."""
    x0, p0 = np.asarray(random_X(21, 3.0)[:, 0]), np.array([KD, S0])
    assert int(events_of(hb.elements.jenkins([1.0], kd=KD, slip_force=S0, eta=eta, delta=delta), BASIS,
                         jnp.asarray(x0)[:, None]).count) >= 4
    (Hxx, Hxp), (_, Hpp) = coef_hessian(jnp.asarray(x0), jnp.asarray(p0), eta, delta)
    z0, n = np.concatenate([x0, p0]), x0.size
    eps = 1e-5

    def jac(z):
        Jx, Jp = coef_jac_all(jnp.asarray(z[:n]), jnp.asarray(z[n:]), eta, delta)
        return np.concatenate([np.asarray(Jx), np.asarray(Jp)], 1)

    Hfd = np.stack([(jac(z0 + eps * e) - jac(z0 - eps * e)) / (2 * eps) for e in np.eye(z0.size)], -1)
    H = np.concatenate([np.concatenate([np.asarray(Hxx), np.asarray(Hxp)], 2),
                        np.concatenate([np.swapaxes(np.asarray(Hxp), 1, 2), np.asarray(Hpp)], 2)], 1)
    scale = np.max(np.abs(Hfd))
    assert scale > 0.1                                  # a real curvature, not a vanishing one
    assert np.max(np.abs(H - Hfd)) < 1e-6 * scale


def test_second_derivative_equals_griffin_closed_form():
    """d²c1/dA², d²s1/dA² of u = A cos θ (one harmonic, constant N) = central differences of Griffin's closed
    form to 1e-6 (relative) from just above the stick limit to 100×."""
    A = (S0 / KD) * np.geomspace(1.05, 100.0, 6)
    ex = hb.elements.jenkins([1.0], kd=KD, slip_force=S0)
    cos1 = jnp.asarray(coeffs_X(1.0))
    row = lambda r: jax.jit(jax.grad(jax.grad(lambda a: ex.scalar_coefficients(BASIS, a * cos1)[r])))
    d2c1, d2s1 = row(BASIS.cos_row(1)), row(BASIS.sin_row(1))
    h = 1e-4
    closed = lambda a: np.array(griffin_describing_function(a, KD, S0))
    for a in A:
        fd = (closed(a + h) - 2 * closed(a) + closed(a - h)) / h ** 2
        got = np.array([float(d2c1(a)), float(d2s1(a))])
        assert np.max(np.abs(got - fd)) < 1e-6 * max(1.0, np.max(np.abs(fd)))


def test_solution_dependent_normal_load_and_two_dofs():
    """Wedge coupling N = N0 + k_n w_n·x, element between two DOFs: exact vs AFT (2^16) to 1e-6."""
    basis = hb.HarmonicBasis(tuple(range(0, 4)), 2, 32)
    kw = dict(kd=2.0, slip_force=1.0, eta=0.3, delta=0.2, normal_coupling=([0.0, 1.0], 0.4), mu=0.5)
    ex = hb.elements.jenkins([1.0, -1.0], **kw)
    af = hb.elements.jenkins([1.0, -1.0], method="aft", n_samples=2**16, **kw)
    rng = np.random.default_rng(5)
    X = jnp.asarray(rng.normal(size=(basis.n_rows, 2)) * np.array([[1.5, 0.6]]) / (1 + basis.row_harmonic[:, None]) ** 2)
    F = np.asarray(force_of(ex, basis, X.reshape(-1))).reshape(X.shape)
    Fa = np.asarray(force_of(af, basis, X.reshape(-1))).reshape(X.shape)
    assert int(events_of(ex, basis, X).count) >= 2
    np.testing.assert_allclose(F[:, 0], -F[:, 1], rtol=0, atol=1e-15)
    assert np.max(np.abs(F - Fa)) < 1e-6


def test_vmap_equals_loop_and_bad_inputs():
    ex = hb.elements.jenkins([1.0], kd=KD, slip_force=S0, eta=0.9, delta=0.3)
    Xs = jnp.stack([random_X(s) for s in range(4)])
    batched = np.asarray(jax.jit(jax.vmap(lambda X: ex.scalar_coefficients(BASIS, X)))(Xs))
    loop = np.stack([np.asarray(coef_of(ex, BASIS, X)) for X in Xs])
    assert np.max(np.abs(batched - loop)) < 1e-13
    with pytest.raises(ValueError, match="eta"):
        hb.elements.jenkins([1.0], kd=KD, slip_force=S0, eta=1.0)
    with pytest.raises(ValueError, match="eta"):
        hb.elements.jenkins([1.0], kd=KD, slip_force=S0, eta=-0.1)
    with pytest.raises(ValueError, match="kd"):
        hb.elements.jenkins([1.0], kd=0.0, slip_force=S0)
    with pytest.raises(ValueError, match="slip_force"):
        hb.elements.jenkins([1.0], kd=KD, slip_force=-1.0)
    with pytest.raises(ValueError, match="load"):
        hb.elements.jenkins([1.0], kd=KD, slip_force=S0, eta=0.6, load=([0.9], [0.0]))  # min N/N0 = 1 - 1.08
    with pytest.raises(ValueError, match="method"):
        hb.elements.jenkins([1.0], kd=KD, slip_force=S0, method="spline")
