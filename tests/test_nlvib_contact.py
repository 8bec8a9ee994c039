"""NLvib's example 06 (two springs with geometric nonlinearity: a multivariate polynomial stiffness) rebuilt with
``hb.elements.polynomial`` and default settings: the FRF reaches both bounds and its located peak equals NLvib's
(stored from benchmarks/bench_contact.py's Octave run, tests/data/nlvib_contact_peaks.json) to 1e-4. The same
discretisation (H = 7, alias-free), so the difference is NLvib's sampling of the branch (step 0.005)."""

import json
from pathlib import Path

import numpy as np
import pytest

import hbjax as hb

PEER = json.loads((Path(__file__).parent / "data" / "nlvib_contact_peaks.json").read_text())


def test_example_06_peak_equals_nlvib():
    om1, om2 = 1.13, 2.0
    c = (om1 ** 2 + om2 ** 2) / 2
    p = [[2, 0], [1, 1], [0, 2], [3, 0], [2, 1], [1, 2], [0, 3]]
    E = [[3 * om1 ** 2 / 2, om2 ** 2 / 2], [om2 ** 2, om1 ** 2], [om1 ** 2 / 2, 3 * om2 ** 2 / 2],
         [c, 0], [0, c], [c, 0], [0, c]]
    m = hb.Model(M=np.eye(2), C=np.diag([2e-3 * om1, 1e-2 * om2]), K=np.diag([om1 ** 2, om2 ** 2]),
                 force=[1e-3, 1e-3], elements=[hb.elements.polynomial(np.eye(2), p, E)])
    br = hb.frf(m, omega=(0.8, 1.6), harmonics=7)
    w = np.asarray(br.omega)
    assert br.ok and w.min() <= 0.8 + 1e-9 and w.max() >= 1.6 - 1e-9
    pk = hb.studies.peak(m, omega=(0.8, 1.6), harmonics=7, dof=0, measure="h1", branch=br)
    ref = PEER["06"]["peak"]
    assert int(pk.status) == 0
    assert abs(float(pk.amplitude) - ref["amplitude"]) <= 1e-4 * ref["amplitude"]
    assert abs(float(pk.omega) - ref["omega"]) <= 1e-4
    assert float(pk.amplitude) >= PEER["06"]["sampled_peak"]["amplitude"]        # located, not sampled


def _chain(m, d_factor, k, force):
    """NLvib's ChainOfOscillators: masses m, springs k_0..k_n (k_0 to ground at the left, k_n at the right)."""
    n = len(m)
    K = np.zeros((n, n))
    K[0, 0] += k[0]
    K[n - 1, n - 1] += k[n]
    for i in range(1, n):
        K[i - 1:i + 1, i - 1:i + 1] += k[i] * np.array([[1.0, -1.0], [-1.0, 1.0]])
    return np.diag(m), d_factor * K, K, np.asarray(force, float)


def _vertex(w, a):
    """The vertex of the parabolas a(s), Ω(s) in the arclength s through the largest sample and its neighbours (the
    peak NLvib's numbers were read with, benchmarks/bench_contact.py)."""
    i = int(np.argmax(a))
    s = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(w[i - 1:i + 2]), np.diff(a[i - 1:i + 2])))])
    A = np.polyfit(s, a[i - 1:i + 2], 2)
    sv = -A[1] / (2 * A[0])
    return float(np.polyval(np.polyfit(s, w[i - 1:i + 2], 2), sv)), float(np.polyval(A, sv))


def test_example_07_reaches_2_and_its_peak_equals_nlvib():
    """NLvib's example 07 (two Jenkins elements, two cubic springs, a unilateral spring; H = 7) by defaults: the
    branch passes the corners where the second Jenkins element sticks for the whole period and starts to slip again
    (one of them turns the branch by 96°, passed by hbjax._continuation._corner) and reaches Ω = 2 from 0.5; the
    vertex of its sampled peak equals NLvib's (its Octave run, AFT with N = 2^10, step 0.005 with step control) to
    1e-3 (each vertex read from samples spaced ~0.02 in Ω; the located peak of hb.studies.peak, 0.289269, is 8e-5
    from NLvib's in benchmarks/contact_results.json)."""
    M, C, K, f = _chain([1, 1, 1], 0.02, [1, 1, 1, 1], [0, 1, 0])
    E = hb.elements
    els = [E.jenkins([1, 0, 0], 20.0, 1.0), E.jenkins([-1, 1, 0], 20.0, 1.0), E.cubic_spring([0, 1, 0], 1.0),
           E.cubic_spring([0, -1, 1], 1.0), E.unilateral([0, 0, 1], 1.0, gap=0.25)]
    br = hb.frf(hb.Model(M=M, C=C, K=K, force=f, elements=els), omega=(0.5, 2.0), harmonics=7)
    w = np.asarray(br.omega)
    assert br.status == hb.RESULTS.REACHED_BOUND
    assert w[0] == 0.5 and abs(w[-1] - 2.0) <= 1e-12 and w.min() >= 0.5 - 1e-12
    X = np.asarray(br.X).reshape(len(w), 15, 3)
    pw, pa = _vertex(w, np.hypot(X[:, 1, 1], X[:, 2, 1]))
    ref = PEER["07"]["peak"]
    assert abs(pa - ref["amplitude"]) <= 1e-3 * ref["amplitude"]
    assert abs(pw - ref["omega"]) <= 2e-3


def _vertex_in(x, y):
    """The vertex of the parabola through the largest y and its neighbours, in x: (x_v, y_v)."""
    i = int(np.argmax(y))
    A = np.polyfit(x[i - 1:i + 2], y[i - 1:i + 2], 2)
    xv = -A[1] / (2 * A[0])
    return float(xv), float(np.polyval(A, xv))


def test_example_05_mode_damping_peak_equals_nlvib():
    """NLvib's example 05 (2-DOF chain, tanh friction μN = 5, ε = 0.05 on x1): its first nonlinear mode by EPMC
    (hb.nonlinear_mode, H = 21, NLvib's normalisation over all harmonics) from log10 a = −1.5 to 1 by defaults; the
    peak of the modal damping ratio along the amplitude (vertex through the largest sample) equals NLvib's (its Octave
    run, the same vertex) to 1e-3, at the same amplitude to 2e-3 decades; ω there by the same interpolation to 1e-4."""
    M, C, K, _ = _chain([0.02, 1], 0.0, [0, 40, 600], [0, 0])
    m = hb.Model(M=M, C=C, K=K, elements=[hb.elements.tanh_friction([1, 0], 5.0, 0.05)])
    br = hb.nonlinear_mode(m, mode=1, amplitude=(10 ** -1.5, 10.0), harmonics=21, normalisation="all")
    L, D, W = np.asarray(br.param), np.asarray(br.modal_damping), np.asarray(br.omega)
    assert br.status == hb.RESULTS.REACHED_BOUND and abs(L[-1] - 1.0) <= 1e-12
    lv, dv = _vertex_in(L, D)
    ref = PEER["05"]["peak"]
    assert abs(dv - ref["damping"]) <= 1e-3 * ref["damping"]
    assert abs(lv - ref["log10a"]) <= 2e-3
    o = np.argsort(L)
    assert abs(np.interp(lv, L[o], W[o]) - ref["omega"]) <= 1e-4 * ref["omega"]


def _cantilever_08(n_el=8, length=2.0, height=0.1, width=0.3, E=185e9, rho=7830.0, zeta=0.01):
    """The clamped-free steel beam of NLvib's example 08, built by `hb.models.beam` (``n_el`` Euler–Bernoulli Hermite
    elements, the clamped node removed), with stiffness-proportional damping C = βK, ζ = 1 % at the first mode of the
    beam with the friction DOF (index 4) held, β = 2ζ/ω₁. Equals the example's beam.mat to 2e-16 (M, K) and 5e-12 (C),
    checked once against the file."""
    fe = hb.models.beam(length, height, width, E, rho, n_el, "clamped-free")
    M, K = fe.M, fe.K
    held = np.delete(np.arange(M.shape[0]), 4)
    lam = np.linalg.eigvals(np.linalg.solve(M[np.ix_(held, held)], K[np.ix_(held, held)])).real
    return M, 2 * zeta / np.sqrt(lam.min()) * K, K


def test_example_08_beam_peak_equals_nlvib():
    """NLvib's example 08 (a 16-DOF cantilever, its beam.mat rebuilt by `_cantilever_08`, with tanh friction μN = 1.5, ε = 6e-7; H = 7, AFT on
    128 samples in both: hbjax's default grid at H = 7 is NLvib's N = 2^7) by defaults from Ω = 370 down to 110: the
    vertex of the sampled peak of NLvib's tip measure √(Σ_h Q_h²)/√2 equals NLvib's (its Octave run stepping Ω by 1) to
    2e-4 (measured 2.6e-5), in Ω to 0.5 (hbjax's samples near the peak are ~4 apart in Ω)."""
    M, C, K = _cantilever_08()
    w, f = np.zeros(16), np.zeros(16)
    w[4], f[14] = 1.0, 0.2  # friction on node 3's deflection, the force on the tip's
    el = hb.elements.tanh_friction(w, 1.5, 6e-7)
    m = hb.Model(M=M, C=C, K=K, force=f, elements=[el])
    br = hb.frf(m, omega=(110.0, 370.0), harmonics=7, start="max")
    w = np.asarray(br.omega)
    assert br.status == hb.RESULTS.REACHED_BOUND and w[0] == 370.0 and abs(w[-1] - 110.0) <= 1e-9
    a = np.sqrt(np.sum(np.asarray(br.X).reshape(len(w), 15, 16)[:, :, 14] ** 2, axis=1) / 2)
    pw, pa = _vertex(w, a)
    ref = PEER["08"]["peak"]
    assert abs(pa - ref["amplitude"]) <= 2e-4 * ref["amplitude"]
    assert abs(pw - ref["omega"]) <= 0.5


@pytest.mark.slow
def test_example_03_nlvib_point_is_its_1024_sample_aft():
    """Why 03's peak differs from NLvib's by 1.5e-4 (issue 30): NLvib samples the k = 100 unilateral spring on
    N = 2^10 points. At NLvib's highest sampled point (Ω = 0.751697, stored), hbjax's unilateral spring by AFT on the
    same 1024 samples (H = 21) gives NLvib's amplitude to 1e-9 (measured 8e-12), while its exact contact angles give
    0.937118, 2.8e-4 lower; more samples approach the exact value (4096: 3.5e-6 above it, 16384: 1.2e-6)."""
    M, C, K, f = _chain([1, 1], 0.03, [0, 1, 1], [0, 0.1])
    model = lambda method: hb.Model(M=M, C=C, K=K, force=f,
                                    elements=[hb.elements.unilateral([1, 0], 100.0, gap=1.0, method=method)])
    br = hb.frf(model("exact"), omega=(0.5, 0.8), harmonics=21, start="max", warn=False)
    w, a = np.asarray(br.omega), np.asarray(br.harmonic_amplitude(1, 1))
    ref = PEER["03"]["sampled_peak"]
    i = int(np.argmin(np.abs(w - ref["omega"]) + 10 * (a < 0.5)))            # the upper branch near NLvib's point
    exact = hb.solve(model("exact"), omega=ref["omega"], harmonics=21, guess=br.X[i])
    aft = hb.solve(model("aft"), omega=ref["omega"], harmonics=21, n_time=1024, guess=exact.X)
    assert int(exact.status) == 0 and int(aft.status) == 0
    a_exact, a_aft = float(exact.harmonic_amplitude(1, 1)), float(aft.harmonic_amplitude(1, 1))
    assert abs(a_aft - ref["amplitude"]) <= 1e-9 * ref["amplitude"]
    assert 2e-4 <= (a_aft - a_exact) / a_exact <= 4e-4
