"""FRF peak tracking (hb.studies.peak): exact location by the extended system, IFT gradients.

References: the closed-form peak of a linear oscillator; the maximum of the Duffing branch found by an
independent route (Brent's method over ω on solutions of the plain HB equations, hb.solve warm-started
on the upper branch); central finite differences of the tracked peak for the gradients.
"""

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from scipy.optimize import minimize_scalar

import hbjax as hb
from hbjax.model import model_constructor


@model_constructor()
def tmd(mu=0.05, f=1.0, zeta=0.1):
    """Undamped primary (m = k = 1) with a tuned-mass damper: mass μ, frequency ratio f, damping ratio ζ."""
    ka, ca = mu * f * f, 2.0 * mu * zeta * f
    M = jnp.diag(jnp.stack([jnp.asarray(1.0), jnp.asarray(mu, dtype=float)]))
    K = jnp.array([[1.0, 0.0], [0.0, 0.0]]) + ka * jnp.array([[1.0, -1.0], [-1.0, 1.0]])
    C = ca * jnp.array([[1.0, -1.0], [-1.0, 1.0]])
    return hb.Model(M, C, K, force=[1.0, 0.0], autonomous=False)


def test_linear_sdof_peak_closed_form():
    zeta = 0.05
    model = hb.Model(1.0, 2 * zeta, 1.0, force=1.0)
    w_ref, a_ref = np.sqrt(1 - 2 * zeta**2), 1 / (2 * zeta * np.sqrt(1 - zeta**2))
    pk = hb.studies.peak(model, omega=(0.5, 1.5), harmonics=1, measure="h1")
    assert int(pk.status) == 0 and pk.n_peaks == 1
    assert abs(float(pk.omega) - w_ref) < 1e-10
    assert abs(float(pk.amplitude) - a_ref) < 1e-10
    # the exact maximum over time equals the first-harmonic amplitude for a linear response
    pk_max = hb.studies.peak(model, omega=(0.5, 1.5), harmonics=1, measure="max", branch=pk.branch)
    assert abs(float(pk_max.amplitude) - a_ref) < 1e-10
    assert float(pk.peaks.second[0]) < 0  # a maximum along the branch


@pytest.fixture(scope="module")
def duffing_peak():
    model = hb.models.duffing(zeta=0.05, gamma=0.5, force=0.1)
    return model, hb.studies.peak(model, omega=(0.5, 2.0), harmonics=5, measure="max")


def test_duffing_peak_is_branch_maximum_next_to_fold(duffing_peak):
    model, pk = duffing_peak
    assert int(pk.status) == 0
    folds = [e.omega for e in pk.branch.folds()]
    assert len(folds) == 2
    # the peak sits just before the upper fold (hardening): the tracked system is regular there anyway
    assert 0 < max(folds) - float(pk.omega) < 0.01
    # independent reference: maximise max|x(t)| over ω on the upper branch, each point by plain Newton
    i = int(np.argmax(pk.branch.amplitude(0)))
    guess = {"X": np.asarray(pk.branch.X[i])}

    def neg_amp(w):
        sol = hb.solve(model, omega=float(w), harmonics=5, guess=guess["X"])
        assert int(sol.status) == 0
        guess["X"] = np.asarray(sol.X)
        return -float(sol.amplitude(0))

    w_pk = float(pk.omega)
    ref = minimize_scalar(neg_amp, bracket=(w_pk - 4e-3, w_pk, w_pk + 3e-3), tol=1e-12)
    assert abs(float(pk.amplitude) - (-ref.fun)) < 1e-8
    assert abs(float(pk.omega) - ref.x) < 1e-5  # flat maximum: ω is determined to ~sqrt(tol)
    # the sampled branch itself never exceeds the tracked peak
    assert pk.branch.amplitude(0).max() <= float(pk.amplitude) + 1e-12


def test_duffing_peak_gradients_match_finite_differences(duffing_peak):
    model, pk = duffing_peak

    def value(params):
        return hb.studies.peak(model.with_params(force=params[0], zeta=params[1]), seed=pk).amplitude

    def location(params):
        return hb.studies.peak(model.with_params(force=params[0], zeta=params[1]), seed=pk).omega

    p0 = jnp.array([0.1, 0.05])
    g = np.asarray(jax.jit(jax.grad(value))(p0))
    g_w = np.asarray(jax.jit(jax.grad(location))(p0))
    f_jit = jax.jit(lambda p: jnp.stack([value(p), location(p)]))
    for k in range(2):
        h = 1e-5 * float(p0[k])
        e = jnp.zeros(2).at[k].set(h)
        fd = (np.asarray(f_jit(p0 + e)) - np.asarray(f_jit(p0 - e))) / (2 * h)
        assert abs(g[k] - fd[0]) <= 1e-6 * abs(fd[0]), (k, g[k], fd[0])
        assert abs(g_w[k] - fd[1]) <= 1e-5 * abs(fd[1]), (k, g_w[k], fd[1])


def test_duffing_peak_vmapped_over_designs(duffing_peak):
    model, pk = duffing_peak
    forces = jnp.array([0.095, 0.1, 0.105])
    batch = jax.jit(jax.vmap(lambda F: hb.studies.peak(model.with_params(force=F), seed=pk).amplitude))(forces)
    for F, a in zip(forces, np.asarray(batch)):
        ref = hb.studies.peak(model.with_params(force=float(F)), omega=(0.5, 2.0), harmonics=5)
        assert abs(a - float(ref.amplitude)) < 1e-10


def test_tmd_two_peaks_reported_largest_selected():
    model = tmd(mu=0.05, f=0.9, zeta=0.05)
    pk = hb.studies.peak(model, omega=(0.6, 1.4), harmonics=1, measure="h1", dof=0)
    assert pk.n_peaks == 2
    # reference: the linear receptance |H_11(ω)| maximised by Brent around each tracked peak
    M, C, K = (np.asarray(a) for a in (model.M, model.C, model.K))
    H = lambda w: abs(np.linalg.solve(K - w * w * M + 1j * w * C, [1.0, 0.0])[0])
    for w, a in zip(np.asarray(pk.peaks.omega), np.asarray(pk.peaks.amplitude)):
        ref = minimize_scalar(lambda v: -H(v), bracket=(w - 1e-3, w, w + 1e-3), tol=1e-12)
        assert abs(a - (-ref.fun)) < 1e-9 * a
    assert float(pk.amplitude) == pytest.approx(float(np.max(np.asarray(pk.peaks.amplitude))), rel=0, abs=0)


def test_peak_at_a_stick_slip_kink_is_the_branch_maximum():
    """Griffin damper, k_d/k = 10, in-phase load (η = 0.9, δ = 0°), β = 12.82, one harmonic: the two highest branch
    maxima are stick-slip kinks where Newton on the extended system does not converge (it ended at 0.086,
    Ω = 0.997, which used to be returned instead of the branch's 0.855 at Ω = 3.165). References: the maximum
    of a dense grid of exact fixed-Ω solves around the reported Ω and between
    the branch's neighbours of its maximum (plain Newton from the nearest branch point), and the Newmark
    steady state at the reported Ω."""
    from hbjax.timeint.newmark import newmark_steady

    model = hb.models.griffin(kd_over_k=10.0, zeta=0.1, beta=12.82426833, eta=0.9, delta=0.0)
    with pytest.warns(RuntimeWarning, match="golden-section"):
        pk = hb.studies.peak(model, omega=(0.5, 4.0), harmonics=1, measure="h1")
    assert pk.method == "bracketed" and int(pk.status) == 0
    w, a = np.asarray(pk.branch.omega), np.asarray(pk.branch.harmonic_amplitude(0, 1))
    A, W = float(pk.amplitude), float(pk.omega)
    assert A >= a.max()  # never below a point of the branch
    k = int(np.argmax(a))
    dense = []
    for x in np.linspace(W - 4e-4, W + 4e-4, 81):   # spacing 1e-5 around the reported peak
        s = hb.solve(model, x, 1, guess=pk.branch.X[int(np.argmin(np.abs(w - x)))], warn=False)
        assert int(s.status) == 0
        dense.append(float(s.harmonic_amplitude(0, 1)))
    # the kink's slope (measured ≤ 3.4) times the grid spacing; the grid's centre is the reported Ω itself, whose solve
    # may round 1 ulp above the refinement's value
    assert -1e-12 * A <= A - max(dense) < 2e-5 * A
    coarse = [float(hb.solve(model, x, 1, guess=pk.branch.X[int(np.argmin(np.abs(w - x)))], warn=False)
                    .harmonic_amplitude(0, 1)) for x in np.linspace(w[k - 1], w[k + 1], 81)]
    assert max(coarse) <= A  # and nothing higher between the branch's neighbours of its maximum
    st = newmark_steady(model, W, steps_per_period=1024, max_periods=600, min_periods=20, tol=1e-7)
    assert abs(A / float(st.harmonic_amplitude(0, 1)) - 1) < 1e-4


def test_peak_validation():
    model = hb.models.duffing()
    with pytest.raises(ValueError, match="measure"):
        hb.studies.peak(model, omega=(0.5, 2.0), measure="peak")
    with pytest.raises(ValueError, match="dof"):
        hb.studies.peak(model, omega=(0.5, 2.0), dof=3)
    with pytest.raises(ValueError, match="omega"):
        hb.studies.peak(model, omega=(2.0, 0.5))
