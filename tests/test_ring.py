"""Chapter 9 ring: closed forms (eq. 9.8, fold, Hopf, linear frequencies) vs the generic HB/AFT path,
time integration vs HB, symmetry of solutions, and Floquet stability of time-integration states."""

import warnings

import numpy as np
import pytest

import hbjax as hb
from hbjax.models.ring import (linear_frequencies, linear_modes, one_harmonic_residual, single_oscillator_amplitude,
                               single_oscillator_fold)
from hbjax import stability
from hbjax.studies.isolas import symmetric_distance, symmetry_images
from hbjax.timeint import smooth


def test_scaling_eq_9_4():
    # q3 = 2 xi3 w0^2 x0^2, q4 = 2 xi5 w0^4 x0^4 from dividing eq. 9.2 by k x0 (derived in hbjax/models/ring.py)
    m = hb.models.ring(n=2, xi1=0.1, xi3=0.3, xi5=0.1, omega0=3.0, x0=0.5)
    q = np.asarray(m.elements[0].q)
    np.testing.assert_allclose(q, [0.2, 2 * 0.3 * 9 * 0.25, 2 * 0.1 * 81 * 0.0625], rtol=1e-15)


@pytest.mark.parametrize("n", [1, 3, 12])
def test_one_harmonic_closed_form_equals_aft(n):
    m = hb.models.ring(n=n, xi1=0.07, coupling=0.01 if n > 1 else 0.0)
    basis = hb.make_basis(m, (1,))
    rng = np.random.default_rng(n)
    for rho in (0.93, 1.0, 1.04):
        X = rng.normal(scale=0.3, size=basis.n_coef)
        R = np.asarray(hb.hb_residual(m, basis, X, rho))
        Xm = X.reshape(2, n)
        Rc, Rs = one_harmonic_residual(Xm[0], Xm[1], rho, xi1=0.07, coupling=0.01 if n > 1 else 0.0)
        ref = np.concatenate([Rc, Rs])
        # exact up to round-off (alias-free AFT with N = 7 samples for degree 5)
        assert np.max(np.abs(R - ref)) < 1e-13 * max(1.0, np.max(np.abs(ref)))


@pytest.mark.parametrize("hs", [(1, 3), (1, 3, 5)])
def test_odd_harmonic_sets_alias_free(hs):
    # default sample count vs a 512-sample quadrature: identical residuals (the degree-5 force is resolved exactly)
    m = hb.models.ring(n=4)
    b = hb.make_basis(m, hs)
    fine = hb.make_basis(m, hs, n_time=512)
    X = np.random.default_rng(1).normal(scale=0.2, size=b.n_coef)
    r1, r2 = (np.asarray(hb.hb_residual(m, bb, X, 0.98)) for bb in (b, fine))
    assert b.n_time == 6 * max(hs) + 1
    assert np.max(np.abs(r1 - r2)) < 1e-12 * np.max(np.abs(r2))


def test_linear_ring_frequencies_and_modes():
    n, eta = 12, 0.01
    m = hb.models.ring(n=n, coupling=eta)
    K = np.asarray(m.K)
    w_model = np.sqrt(np.linalg.eigvalsh(K))
    w_closed = linear_frequencies(n, eta)
    # pairwise degenerate except p = 0 and p = n/2
    expected = np.sort(np.concatenate([w_closed, w_closed[1:-1]]))
    np.testing.assert_allclose(w_model, expected, rtol=0, atol=1e-12)
    # eqs 9.11-9.13 are eigenvectors with eigenvalue omega_p^2 (not omega_p as eq. 9.10 prints)
    Phi, p = linear_modes(n)
    lam = 1 + 2 * eta * (1 - np.cos(2 * np.pi * p / n))
    np.testing.assert_allclose(K @ Phi, Phi * lam, atol=1e-12)
    # the thesis's table is sqrt(eq. 9.10): 1, 1.001, 1.005, 1.010, 1.015, 1.019 (1.01849 rounded up), 1.020
    table = np.array([1.0, 1.001, 1.005, 1.010, 1.015, 1.019, 1.020])
    assert np.max(np.abs(w_closed - table)) < 6e-4
    assert np.max(np.abs(lam[[0, 1, 3, 5, 7, 9, 11]] - table)) > 1.5e-2  # eq. 9.10 read literally disagrees


@pytest.fixture(scope="module")
def single_branch():
    m = hb.models.ring(n=1, xi1=0.1, coupling=0.0)
    s = hb.solve(m, omega=1.0, harmonics=(1,), guess=np.array([0.28, 0.0]))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        br = hb.continuation(m, "xi1", s, bounds=(-0.4, 0.6), direction=1, ds=0.01, ds_max=0.02, max_points=300)
        br = stability(br, locate=False)
    return br


def test_single_oscillator_fold_hopf_and_stability(single_branch):
    br = single_branch
    xi_f, r_f = single_oscillator_fold()
    assert abs(xi_f - 0.2025) < 1e-15  # 9 xi3^2 / (40 xi5)
    folds = [e for e in br.folds() if e.param > 0.1]
    assert folds, "the fold near xi1 = 0.2 was not detected"
    for e in folds:
        assert abs(e.param - xi_f) < 1e-8
        assert abs(np.hypot(e.X[0], e.X[1]) - r_f) < 1e-8
    # every point satisfies the amplitude equation q2 = 3/4 q3 R - 5/8 q4 R^2 (rho = 1)
    R = br.X[:, 0] ** 2 + br.X[:, 1] ** 2
    np.testing.assert_allclose(br.omega, 1.0, atol=1e-10)
    q2, q3, q4 = 2 * br.param, 2 * 0.3 * (2 * np.pi) ** 2, 2 * 0.1 * (2 * np.pi) ** 4
    assert np.max(np.abs(q2 - 0.75 * q3 * R + 0.625 * q4 * R**2)) < 1e-9
    # Hopf at xi1 = 0: the lower branch reaches R -> 0 as xi1 -> 0 (quadratic fit through the lower points)
    low = R < 0.5 * r_f**2
    c = np.polyfit(R[low], br.param[low], 2)
    assert abs(c[-1]) < 1e-9
    assert br.param[low].min() < 0.02
    # Floquet: upper branch (R > R*) stable, lower branch (0 < xi1 < fold, R < R*) unstable
    Rs = r_f**2
    up = (R > Rs * 1.02)
    lo = (R < Rs * 0.98) & (br.param > 0.01)
    assert up.sum() > 10 and lo.sum() > 10
    assert br.stable[up].all()
    assert not br.stable[lo].any()
    # one-harmonic closed-form amplitudes at xi1 = 0.1
    rl, ru = single_oscillator_amplitude(0.1)
    assert abs(np.hypot(*br.X[0]) - ru) < 1e-12


def test_single_oscillator_time_integration_vs_hb():
    m = hb.models.ring(n=1, xi1=0.1, coupling=0.0)
    ss = smooth.steady_state(m, np.array([[0.3], [0.05]]), t_settle=300.0, harmonics=(1, 3, 5))
    assert list(ss.status) == [smooth.SteadyStatus.PERIODIC, smooth.SteadyStatus.AT_REST]
    sol = smooth.to_solutions(m, ss)[0]
    assert int(sol.status) == 0
    a_hb = float(sol.amplitude(0))
    # TI amplitude: max of the sampled period's Fourier series (1, 3, 5) on a fine grid
    tb = ss.basis
    a_ti = float(np.max(np.abs(tb.synthesis(np.linspace(0, 2 * np.pi, 4001)) @ np.asarray(ss.X[0]).reshape(tb.n_rows, 1))))
    assert abs(a_ti - float(ss.amplitude[0, 0])) < 1e-3  # vs the sampled maximum
    # HB (1, 3, 5) vs time integration: amplitude within 0.5 % (measured 3e-4), frequency within 1e-3
    assert abs(a_hb - a_ti) / a_ti < 5e-3
    assert abs(float(sol.omega) - float(ss.omega[0])) < 1e-3
    # one harmonic is ~4 % low (Fig. 9.3: "never too far"); (1, 3, 5) is much closer
    _, ru = single_oscillator_amplitude(0.1)
    assert 0.02 < (a_ti - ru) / a_ti < 0.06
    # Floquet of the polished orbit: stable
    st = stability(hb.continuation(m, "xi1", sol, bounds=(0.09, 0.11), ds=0.002, ds_max=0.004, max_points=4),
                   locate=False)
    assert st.stable.all()


def _localised_state(n, pattern, xi1=0.1):
    m = hb.models.ring(n=n, xi1=xi1)
    _, ru = single_oscillator_amplitude(xi1)
    X = np.zeros((2, n))
    X[0] = [ru * (c == "+") - ru * (c == "-") for c in pattern]
    return m, hb.solve(m, omega=1.0, harmonics=(1,), guess=X.reshape(-1))


def test_symmetric_images_are_solutions():
    m, s = _localised_state(12, "+-+" + "0" * 9)
    assert int(s.status) == 0
    basis = s.basis
    other = _localised_state(12, "++" + "0" * 10)[1]
    for k, refl, sign, phase in [(1, False, 1, 0.0), (5, True, 1, 0.7), (0, True, -1, 2.0), (11, False, -1, -1.3)]:
        Y = symmetry_images(basis, np.asarray(s.X), k=k, reflect=refl, sign=sign, phase=phase)
        assert np.max(np.abs(np.asarray(hb.hb_residual(m, basis, Y, s.omega)))) < 1e-12
        assert symmetric_distance(basis, Y, np.asarray(s.X)) < 1e-8
        assert symmetric_distance(basis, Y, np.asarray(other.X)) > 0.1


def test_time_integration_states_are_stable_hb_points():
    # 1 mass kicked and all 12 kicked out of phase, xi1 = 0.1: steady TI states polish to stable HB points
    m = hb.models.ring(n=12, xi1=0.1)
    x0 = np.zeros((2, 12))
    x0[0, 0] = 0.3
    x0[1] = 0.3 * (-1.0) ** np.arange(12)
    ss = smooth.steady_state(m, x0, t_settle=400.0, harmonics=(1,))
    assert (ss.status == smooth.SteadyStatus.PERIODIC).all()
    sols = smooth.to_solutions(m, ss)
    for s, amp in zip(sols, ss.amplitude):
        assert int(s.status) == 0
        r = np.hypot(*np.asarray(s.X).reshape(2, 12))
        # one harmonic HB vs TI per-mass amplitude: within 4 % on the vibrating masses
        vib = amp > 0.1
        assert np.max(np.abs(r[vib] - amp[vib]) / amp[vib]) < 0.04
        br = hb.continuation(m, "xi1", s, bounds=(0.09, 0.11), ds=0.002, ds_max=0.004, max_points=4)
        assert stability(br, locate=False).stable.all()


def test_stability_at_harmonics_1_3_against_the_converged_orbit():
    # the 2-mass alternating state of the 12-ring at xi1 = 0.1 (hbjax.studies.isolas, "How far the stability of a
    # harmonics-(1, 3) catalogue goes"). Reference: the orbit at odd harmonics <= 15, where Hill's method and the
    # Magnus monodromy agree to 1e-5. The exact linearisation of the (1, 3) orbit (Monodromy, or Hill on 0..15: the
    # same number, an independent check of both) is 11 % off it, and unstable; Hill on the (1, 3) basis is within
    # 1e-3 of the converged multiplier (its truncation compensates the orbit's)
    from hbjax._residual import make_basis
    from hbjax.fourier import embed
    from hbjax.studies.isolas import anticontinuum_seeds
    from hbjax.thesis.ch9_ring.study import block_patterns

    model = hb.models.ring(n=12, xi1=0.1)
    X0, om0 = anticontinuum_seeds(model, block_patterns(12, ("alternating",)), (1, 3))[1]
    s13 = hb.solve(model, omega=float(om0), harmonics=(1, 3), guess=np.asarray(X0))
    hs = tuple(range(1, 16, 2))
    conv = hb.solve(model, omega=float(s13.omega), harmonics=hs,
                    guess=np.asarray(embed(s13.basis, make_basis(model, hs), s13.X)))
    assert int(s13.status) == 0 and int(conv.status) == 0
    mu = lambda s, m: float(np.max(np.abs(np.asarray(hb.floquet(s, method=m).multipliers))))
    ref, ref_mono = mu(conv, hb.Hill()), mu(conv, hb.Monodromy(steps_per_period=512))
    assert abs(ref - 0.98331) < 1e-5 and abs(ref_mono - ref) < 1e-5
    lin13, lin13_hill = mu(s13, hb.Monodromy(steps_per_period=512)), mu(s13, hb.Hill(harmonics=15))
    assert abs(lin13 - 1.09096) < 1e-4 and abs(lin13_hill - lin13) < 1e-5
    assert abs(mu(s13, hb.Hill()) - ref) < 1e-3
    assert abs(float(conv.omega) - float(s13.omega) + 5.49e-3) < 5e-5  # the (1, 3) orbit's own error
