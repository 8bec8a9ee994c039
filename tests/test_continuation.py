"""Continuation of Duffing FRFs against the closed-form single-harmonic relation and time integration."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import fsolve

import hbjax as hb
from hbjax._continuation._driver import _chunk_one
from hbjax.models.duffing import single_harmonic_omega

CASES = [dict(zeta=0.05, gamma=0.5, force=0.1), dict(zeta=0.02, gamma=1.0, force=0.05)]


def closed_form_folds(zeta, gamma, force):
    """Folds of the single-harmonic relation G(a, ω) = [(1-ω²+¾γa²)² + (2ζω)²]a² - F² = 0: G = ∂G/∂a = 0."""

    def G(a, w):
        return ((1 - w**2 + 0.75 * gamma * a**2) ** 2 + (2 * zeta * w) ** 2) * a**2 - force**2

    def dG_da(a, w):
        k = 1 - w**2 + 0.75 * gamma * a**2
        return 2 * a * (k**2 + (2 * zeta * w) ** 2) + a**2 * 2 * k * 1.5 * gamma * a

    def eqs(v):
        a, w = v
        return [G(a, w), dG_da(a, w)]

    # guesses from a dense scan of ω_-(a), ω_+(a): local extrema in ω along the curve
    a = np.linspace(1e-3, 3.0, 200_001)
    folds = []
    for w in single_harmonic_omega(a, zeta, gamma, force):
        ok = np.isfinite(w)
        dw = np.diff(w)
        for i in np.where(ok[1:-1] & ok[2:] & ok[:-2] & (np.sign(dw[:-1]) != np.sign(dw[1:])))[0]:
            folds.append(fsolve(eqs, [a[i + 1], w[i + 1]], xtol=1e-14))
    return sorted(float(w) for _, w in folds)


@pytest.mark.parametrize("case", CASES, ids=["F0.1", "F0.05"])
def test_duffing_h1_matches_closed_form_with_folds(case):
    branch = hb.frf(hb.models.duffing(**case), omega=(0.5, 2.0), harmonics=1)
    assert branch.status == hb.RESULTS.REACHED_BOUND
    assert branch.omega[0] == 0.5 and abs(branch.omega[-1] - 2.0) < 1e-14
    a = branch.harmonic_amplitude(0, 1)
    wm, wp = single_harmonic_omega(a, case["zeta"], case["gamma"], case["force"])
    err = np.fmin(np.abs(branch.omega - wm), np.abs(branch.omega - wp))
    assert np.nanmax(err) < 1e-8 and np.all(np.isfinite(err))
    folds = sorted(e.omega for e in branch.folds())
    ref = closed_form_folds(**case)
    assert len(folds) == 2 and len(ref) == 2
    assert all(e.converged for e in branch.folds())
    np.testing.assert_allclose(folds, ref, atol=1e-6)
    # the branch passes both turning points: ω decreases between them
    i, j = sorted(e.index for e in branch.folds())
    assert np.all(np.diff(branch.omega[i + 1 : j + 1]) < 0)


def test_duffing_converges_in_harmonics():
    peaks = {}
    for H in (5, 9):
        branch = hb.frf(hb.models.duffing(zeta=0.05, gamma=0.5, force=0.1), omega=(0.5, 2.0), harmonics=H)
        peaks[H] = branch.amplitude(0).max()
    assert abs(peaks[5] - peaks[9]) / peaks[9] < 1e-4


def _duffing_rhs(t, y, zeta, gamma, force, omega):
    x, v = y
    return [v, force * np.cos(omega * t) - 2 * zeta * v - x - gamma * x**3]


@pytest.mark.parametrize("omega", [1.0, 1.1])
def test_upper_branch_matches_time_integration(omega):
    p = dict(zeta=0.05, gamma=0.5, force=0.1)
    branch = hb.frf(hb.models.duffing(**p), omega=(0.5, 2.0), harmonics=5)
    near = np.where(np.abs(branch.omega - omega) < 0.03)[0]
    k = near[np.argmax(branch.amplitude(0)[near])]
    sol = hb.solve(hb.models.duffing(**p), omega=omega, harmonics=5, guess=branch.X[k])
    hb_amp = float(sol.amplitude(0))
    # start the integration 10 % off the HB state and let it settle for 150 periods
    t, x = sol.time_series(8)
    v0 = float((sol.basis.synthesis(np.array([0.0])) @ (omega * sol.basis.D @ np.asarray(sol.X)))[0])
    y0 = [1.1 * float(x[0, 0]), 1.1 * v0]
    T = 2 * np.pi / omega
    out = solve_ivp(_duffing_rhs, (0, 150 * T), y0, args=(*p.values(), omega), method="DOP853", rtol=1e-11,
                    atol=1e-12, t_eval=np.linspace(149 * T, 150 * T, 4001))
    ti_amp = np.max(np.abs(out.y[0]))
    assert hb_amp > 0.6
    assert abs(ti_amp - hb_amp) / hb_amp < 1e-3


def test_batch_equals_one_by_one():
    forces = [0.05, 0.1, 0.15]
    models = [hb.models.duffing(zeta=0.05, gamma=0.5, force=f) for f in forces]
    batch = hb.frf(models, omega=(0.5, 2.0), harmonics=3)
    for m, b in zip(models, batch):
        single = hb.frf(m, omega=(0.5, 2.0), harmonics=3)
        assert single.n_points == b.n_points and single.status == b.status
        np.testing.assert_allclose(b.y, single.y, atol=1e-10)
        assert [e.kind for e in b.events] == [e.kind for e in single.events]


def test_second_call_does_not_recompile():
    m1 = hb.models.duffing(zeta=0.05, gamma=0.5, force=0.1)
    hb.frf(m1, omega=(0.5, 2.0), harmonics=2)
    before = _chunk_one._cache_size()
    b = hb.frf(hb.models.duffing(zeta=0.07, gamma=0.4, force=0.12), omega=(0.6, 1.9), harmonics=2, ds=0.01)
    assert _chunk_one._cache_size() == before
    assert b.ok


def test_continuation_in_a_model_parameter_at_fixed_omega():
    """Continue the Duffing response in its forcing F at ω = 1.2: each point satisfies the closed form."""
    model = hb.models.duffing(zeta=0.05, gamma=0.5, force=0.01)
    start = hb.solve(model, omega=1.2, harmonics=1)
    branch = hb.continuation(model, "force", start, bounds=(0.0, 0.3))
    assert branch.status == hb.RESULTS.REACHED_BOUND and abs(branch.param[-1] - 0.3) < 1e-14
    a = branch.harmonic_amplitude(0, 1)
    k = 1 - 1.2**2 + 0.75 * 0.5 * a**2
    F = a * np.sqrt(k**2 + (2 * 0.05 * 1.2) ** 2)
    np.testing.assert_allclose(branch.param, F, atol=1e-9)
    assert len(branch.folds()) == 2  # the jump-up/jump-down pair of the bistable range in F
