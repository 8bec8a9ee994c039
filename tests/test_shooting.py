"""Shooting (issue 31, item 4): periodic orbits on the period map, their monodromy, and their continuation by
the same engine, cross-checked against harmonic balance on the same systems.

References: HB at H = 7 (NLvib example 02: a 2-DOF chain with cubic springs; its truncation error is ~3e-8 in
the state) with Hill's multipliers; the exact Jenkins HB element at H = 31 (Griffin damper); an autonomous
oscillator's HB orbit (H = 9); the time integration of scipy (DOP853) for the slider start.
"""

import numpy as np
import pytest

import hbjax as hb
from hbjax._shooting import play_sliders


def nlvib_example_02():
    """NLvib example 02: masses (1, 0.05), springs (1, 0.0453), dampers (0.002, 0.013) in a chain, cubic springs
    1 on x1 and 0.0042 on x1 − x2, force 0.11 cos Ωt on x1."""
    M = np.diag([1.0, 0.05])
    K = np.array([[1.0453, -0.0453], [-0.0453, 0.0453]])
    C = np.array([[0.015, -0.013], [-0.013, 0.013]])
    els = [hb.elements.cubic_spring(w=[1, 0], k=1.0), hb.elements.cubic_spring(w=[1, -1], k=0.0042)]
    return hb.Model(M=M, C=C, K=K, force=[0.11, 0], elements=els)


def _matched(mu_a, mu_b):
    """max |μ_a − μ_b| after pairing each μ_a with its nearest μ_b."""
    mu_b = list(mu_b)
    worst = 0.0
    for m in mu_a:
        j = int(np.argmin([abs(m - b) for b in mu_b]))
        worst = max(worst, abs(m - mu_b.pop(j)))
    return worst


def _samples(sol, n):
    """x(t) of an HB solution at the ends of n equal steps (the shooting integrator's sample times)."""
    th = 2 * np.pi * np.arange(1, n + 1) / n
    return np.asarray(sol.basis.synthesis(th)) @ np.asarray(sol.basis.as_matrix(sol.X))


@pytest.mark.parametrize("omega", [0.9, 1.15])
def test_nlvib_02_orbit_and_multipliers_equal_hb_and_hill(omega):
    """At Ω = 0.9 and 1.15 (between the Neimark–Sacker points: unstable) the shooting orbit is the HB orbit
    (state at t = 0 within 1e-6 of max|z|, measured 3e-8) and its multipliers (eigenvalues of the monodromy
    matrix from the variational equations) are Hill's to 1e-6."""
    m = nlvib_example_02()
    sol = hb.solve(m, omega, 7)
    sh = hb.shooting(m, omega, sol)
    assert sh.converged and sh.iterations <= 4
    z = hb.shooting_state(sol)
    assert np.max(np.abs(sh.z - z)) < 1e-6 * np.max(np.abs(z))
    mu_hill = np.asarray(hb.floquet(sol).multipliers)
    assert len(sh.multipliers) == 4 and _matched(sh.multipliers, mu_hill) < 1e-6
    assert sh.stable == bool(np.all(np.abs(mu_hill) <= 1)) == (omega == 0.9)


def test_jenkins_orbits_by_shooting_equal_the_exact_hb_element():
    """The Griffin damper with a varying normal load (η = 0.5, δ = 1; slip, stick and the load's
    modulation): the stick/slip-aware integrator's orbit equals the exact HB element at H = 31 to 1e-4 of the
    amplitude over the whole period (x at the 2048 step ends) and in the first harmonic."""
    m = hb.models.griffin(kd_over_k=1.5, zeta=0.05, beta=0.5, eta=0.5, delta=1.0)
    for omega in (0.8, 1.6):
        sol = hb.solve(m, omega, 31)
        sh = hb.shooting(m, omega, sol)
        assert sh.converged
        _, x, _ = sh.time_series()
        xh = _samples(sol, x.shape[0])
        assert np.max(np.abs(x - xh)) < 1e-4 * np.max(np.abs(xh)), omega
        assert sh.harmonic_amplitude(0, 1) == pytest.approx(float(sol.harmonic_amplitude(0, 1)), rel=1e-4)
        assert np.all(np.abs(sh.multipliers) < 1.0)


def test_play_operator_sliders_match_a_time_integration():
    """The slider at t = 0 of an HB orbit's start state (the play operator over two periods) equals the
    slider of a stick/slip march of the same prescribed motion u = 2 sin θ + 0.5 cos 3θ with S = 1, k = 1
    (an event-free Euler march on 200 000 steps: y ← clip(y, u − S/k, u + S/k))."""
    m = hb.Model(M=1.0, C=0.1, K=1.0, force=1.0, elements=[hb.elements.jenkins([1.0], kd=1.0, slip_force=1.0)])
    n = 512
    th = 2 * np.pi * np.arange(n) / n
    u = lambda t: 2 * np.sin(t) + 0.5 * np.cos(3 * t)  # noqa: E731
    y_play = play_sliders(m, u(th)[:, None], th)
    tt = np.linspace(0, 6 * np.pi, 600_001)
    y = 0.0
    for uk in u(tt):
        y = min(max(y, uk - 1.0), uk + 1.0)
    assert y_play[0] == pytest.approx(y, abs=1e-3)


@pytest.mark.slow
def test_autonomous_orbit_by_shooting_equals_hb():
    """ẍ + x + ε f(ẋ) = 0 (the circle oscillator of test_autonomous, λ = 0.5, ε = 0.1): the limit cycle by
    shooting has the HB frequency (H = 1..25 odd) to 1e-9 and the state to 1e-6; one non-trivial multiplier,
    Hill's to 1e-6 (relative), and stable."""
    from tests.test_autonomous import circle_oscillator

    model = circle_oscillator(lam=0.5, eps=0.1)
    A = np.sqrt(2 + np.sqrt(1 - 0.25))
    H = tuple(range(1, 26, 2))
    sol = hb.solve(model, omega=1.0, harmonics=H, guess=np.r_[A, 0.0, np.zeros(2 * len(H) - 2)])
    assert sol.converged
    sh = hb.shooting(model, float(sol.omega) * 1.001, hb.shooting_state(sol))
    assert sh.converged
    assert sh.omega == pytest.approx(float(sol.omega), abs=1e-9)
    _, x, _ = sh.time_series()
    assert np.max(np.abs(x - _samples(sol, x.shape[0]))) < 1e-6 * np.max(np.abs(x))
    mu_hill = np.asarray(hb.floquet(sol).multipliers)
    assert len(mu_hill) == 1                                            # the trivial one is not listed
    assert len(sh.multipliers) == 1 and _matched(sh.multipliers, mu_hill) < 1e-6 * abs(mu_hill[0])
    assert sh.stable and abs(sh.multipliers[0]) < 1


def test_bad_input_names_the_argument():
    m = nlvib_example_02()
    with pytest.raises(ValueError, match="guess: expected a state of shape"):
        hb.shooting(m, 1.0, np.zeros(3))
    with pytest.raises(ValueError, match="omega"):
        hb.shooting(m, -1.0)
    with pytest.raises(ValueError, match="steps_per_period"):
        hb.ShootingIntegrator(steps_per_period=2)
    with pytest.raises(ValueError, match="solver"):
        hb.ShootingIntegrator(solver="euler")
    with pytest.raises(ValueError, match="integrator"):
        hb.shooting(m, 1.0, integrator="dopri8")
    with pytest.raises(ValueError, match="guess: an autonomous orbit needs a guess"):
        from tests.test_autonomous import circle_oscillator

        hb.shooting(circle_oscillator(), 1.0)
    with pytest.raises(ValueError, match="start: expected an hb.ShootingSolution"):
        hb.shooting_frf(m, (0.8, 1.4), start=hb.solve(m, 0.8, 3))
    with pytest.raises(ValueError, match="guess: an hb.Solution of a 1-DOF model"):
        hb.shooting(m, 1.0, hb.solve(hb.models.duffing(), 1.0, 3))


@pytest.mark.slow
def test_nlvib_02_frf_by_shooting_equals_hb():
    """NLvib example 02's FRF, Ω 0.8 → 1.4, by shooting (continued by hb.continue_branch) and by HB (H = 7):
    both reach Ω = 1.4; the Neimark–Sacker points and the folds at the same frequencies to 1e-5; at the HB
    branch's points the shooting orbit (from the HB state) is the HB orbit to 1e-6 and its multipliers Hill's
    to 1e-6."""
    m = nlvib_example_02()
    br = hb.stability(hb.frf(m, (0.8, 1.4), 7))
    sb = hb.stability(hb.shooting_frf(m, (0.8, 1.4)), method=hb.ShootingFloquet())
    assert br.status == sb.status == hb.RESULTS.REACHED_BOUND
    for kind in ("neimark_sacker", "fold"):
        a = sorted(e.omega for e in br.events if e.kind == kind)
        b = sorted(e.omega for e in sb.events if e.kind == kind)
        assert len(a) == len(b) == 2, (kind, a, b)
        np.testing.assert_allclose(b, a, atol=1e-5)
    for k in range(0, br.n_points, 6):
        sol = hb.solve(m, float(br.omega[k]), 7, guess=br.X[k])
        sh = hb.shooting(m, float(br.omega[k]), sol)
        z = hb.shooting_state(sol)
        assert np.max(np.abs(sh.z - z)) < 1e-6 * np.max(np.abs(z))
        assert _matched(sh.multipliers, br.multipliers[k]) < 1e-6


@pytest.mark.slow
def test_jenkins_frf_by_shooting_equals_the_exact_hb_element():
    """The Griffin damper's FRF (η = 0.5, δ = 1), Ω 0.6 → 2, by shooting (stick/slip-aware integrator,
    continued by hb.continue_branch) reaches Ω = 2; at every one of its points the exact HB element at H = 31
    gives the same orbit to 1e-4 of the amplitude (x at the 2048 step ends)."""
    from hbjax._shooting._api import _period_samples

    m = hb.models.griffin(kd_over_k=1.5, zeta=0.05, beta=0.5, eta=0.5, delta=1.0)
    sb = hb.shooting_frf(m, (0.6, 2.0))
    assert sb.status == hb.RESULTS.REACHED_BOUND and sb.omega[-1] == pytest.approx(2.0, abs=1e-12)
    worst = 0.0
    for k in range(sb.n_points):
        sol = hb.solve(m, float(sb.omega[k]), 31)
        x = np.asarray(_period_samples(sb.problem, sb.y[k, :-1], sb.omega[k])[0])
        xh = _samples(sol, x.shape[0])
        worst = max(worst, np.max(np.abs(x - xh)) / np.max(np.abs(xh)))
    assert worst < 1e-4
