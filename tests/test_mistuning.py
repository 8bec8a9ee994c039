"""Mistuned bladed disks (issue 32): the linear mistuned FRF and peaks against a direct solve of the full matrices
written out blade by blade, Whitehead's bound, zero mistuning = the tuned travelling wave, the full mistuned HB with
stuck dampers = the linear solve, and the located HB blade peaks against independent HB solves.
"""

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

import hbjax as hb
from hbjax.models.bladed_disk import PLATFORM, TIP

from test_cyclic import _full_by_hand


def _mistuned_by_hand(disk, delta):
    """K (stuck dampers), C, M, f_c - i f_s of the mistuned disk: blade j's airfoil spring k_b (1 + δ_j)."""
    p = {k: float(v) for k, v in disk.params.items()}
    N = disk.n_sectors
    K, M, fc, fs = _full_by_hand(p, N, disk.engine_order)
    C = np.asarray(disk.full().C)
    for j in range(N):
        q, b = 3 * j + PLATFORM, 3 * j + TIP
        K[np.ix_([q, b], [q, b])] += delta[j] * p["k_blade"] * np.array([[1, -1], [-1, 1]])
    return K, C, M, fc - 1j * fs


def test_sampled_mistuning_is_the_first_sample():
    dev = hb.studies.sample_deviations(0.03, 4, 12, seed=7)
    m = hb.models.bladed_disk(n_sectors=12, engine_order=2, mistuning=("normal", 0.03, 7))
    assert np.max(np.abs(np.asarray(m.mistuning["stiffness"]) - dev[0])) == 0
    with pytest.raises(ValueError, match="sigma"):
        hb.studies.sample_deviations(-0.1, 4, 12)
    disk = hb.models.bladed_disk(n_sectors=12, engine_order=2)
    with pytest.raises(ValueError, match=r"\(n_samples, N = 12\)"):
        hb.studies.mistuned_peaks(disk, np.zeros((3, 11)), np.linspace(0.7, 1.0, 11))
    with pytest.raises(ValueError, match="method"):
        hb.studies.mistuned_peaks(disk, np.zeros((1, 12)), np.linspace(0.7, 1.0, 11), method="cms")
    with pytest.raises(ValueError, match="widen omega"):      # stuck ND-2 resonance 0.90: not in the grid
        hb.studies.mistuned_peaks(disk, np.zeros((1, 12)), np.linspace(0.7, 0.8, 11))
    with pytest.raises(ValueError, match="tuned"):
        hb.studies.mistuned_peaks(m, np.zeros((1, 12)), np.linspace(0.7, 1.0, 11))


def test_linear_mistuned_frf_and_peaks_equal_direct_solve():
    """N = 24, EO = 3, σ = 0.05: the mistuned model's linear FRF = the direct solve of the hand-built matrices to 1e-10
    (relative), and every blade's located peak = the bounded scalar maximisation of that solve to 1e-10."""
    N = 24
    disk = hb.models.bladed_disk(n_sectors=N, engine_order=3)
    dev = hb.studies.sample_deviations(0.05, 2, N, seed=11)
    omega = np.linspace(0.75, 1.0, 251)
    res = hb.studies.mistuned_peaks(disk, dev, omega)
    for s in range(2):
        K, C, M, f = _mistuned_by_hand(disk, dev[s])
        tip = lambda w, j: abs(np.linalg.solve(K + 1j * w * C - w * w * M, f)[3 * j + TIP])
        x = disk.mistune(stiffness=dev[s]).linear_response(omega[::25])
        ref = np.array([np.linalg.solve(K + 1j * w * C - w * w * M, f) for w in omega[::25]])
        assert np.max(np.abs(x - ref)) < 1e-10 * np.max(np.abs(ref))
        for j in range(N):
            w0 = res.omega_peak[s, j]
            opt = minimize_scalar(lambda w: -tip(w, j), bounds=(w0 - 2e-3, w0 + 2e-3), method="bounded",
                                  options=dict(xatol=1e-10))
            assert abs(res.peaks[s, j] + opt.fun) < 1e-10 * res.peaks[s, j]
    # the tuned peak: the nodal-diameter-3 complex solve, maximised the same way
    K0, C, M, f = _mistuned_by_hand(disk, np.zeros(N))
    opt = minimize_scalar(lambda w: -abs(np.linalg.solve(K0 + 1j * w * C - w * w * M, f)[TIP]), bounds=(0.8, 0.9),
                          method="bounded", options=dict(xatol=1e-10))
    assert abs(res.tuned_peak + opt.fun) < 1e-10 * res.tuned_peak
    assert np.allclose(res.amplification, res.peaks.max(1) / res.tuned_peak, rtol=1e-15)


def test_whitehead_bound_and_zero_mistuning():
    """Linear, N = 24, EO = 3, 100 samples at each σ: every amplification factor ≤ (1 + √24)/2 ≈ 2.95; at σ = 0 every
    blade's peak = the tuned travelling-wave peak to 1e-12, the localisation 1."""
    N = 24
    disk = hb.models.bladed_disk(n_sectors=N, engine_order=3)
    omega = np.linspace(0.75, 1.0, 126)
    zero = hb.studies.mistuned_peaks(disk, np.zeros((1, N)), omega)
    assert np.max(np.abs(zero.peaks / zero.tuned_peak - 1)) < 1e-12 and abs(zero.localisation[0] - 1) < 1e-12
    bound = (1 + np.sqrt(N)) / 2
    worst = []
    for sigma in (0.01, 0.05):
        res = hb.studies.mistuned_peaks(disk, hb.studies.sample_deviations(sigma, 100, N, seed=1), omega)
        assert res.bound == bound and np.all(res.amplification <= bound)
        assert np.all(res.amplification > 1.0) and np.all((res.localisation >= 1) & (res.localisation <= N))
        worst.append(res.amplification.max())
    assert worst[1] > 1.2                       # mistuning does amplify (not a vacuous bound check)


@pytest.fixture(scope="module")
def hb_study():
    """N = 12, EO = 3, slipping dampers, H = 1: zero mistuning and two samples at σ = 0.05, one batch of FRFs."""
    N = 12
    disk = hb.models.bladed_disk(n_sectors=N, engine_order=3)
    dev = np.vstack([np.zeros(N), hb.studies.sample_deviations(0.05, 2, N, seed=1)])
    return disk, dev, hb.studies.mistuned_peaks(disk, dev, (0.8, 0.95), method="hb", harmonics=1, ds_max=0.01)


def test_hb_zero_mistuning_is_the_travelling_wave(hb_study):
    """The full 12-sector HB at zero deviations: every blade's peak = the tuned sector's exactly located peak to 1e-7
    (the parabola's stated O(Δω³) error at ds_max = 0.01), localisation 1; mistuned samples amplify."""
    disk, dev, res = hb_study
    assert np.max(np.abs(res.peaks[0] / res.tuned_peak - 1)) < 1e-7
    assert abs(res.amplification[0] - 1) < 1e-7 and abs(res.localisation[0] - 1) < 1e-6
    assert np.all(res.amplification[1:] > 1.05) and np.all(res.localisation[1:] > 1.01)


def test_hb_blade_peaks_against_independent_solves(hb_study):
    """Each mistuned blade's located HB peak (ω*, a*): hb.solve of the full mistuned model at ω* gives a* to 1e-6, and
    the solves at ω* ± 2e-3 lie lower (it is a maximum)."""
    disk, dev, res = hb_study
    n = disk.n_sector_dofs
    for s in (1, 2):
        full = disk.mistune(stiffness=dev[s]).full()
        for j in (int(np.argmax(res.peaks[s])), int(np.argmin(res.peaks[s]))):
            amp = []
            for w in (res.omega_peak[s, j] - 2e-3, res.omega_peak[s, j], res.omega_peak[s, j] + 2e-3):
                sol = hb.solve(full, float(w), 1)
                assert sol.converged
                amp.append(float(sol.basis.harmonic_amplitude(sol.X, j * n + TIP, 1)))
            assert abs(amp[1] - res.peaks[s, j]) < 1e-6 * res.peaks[s, j] and amp[0] < amp[1] > amp[2]


def test_mistuned_hb_stuck_dampers_equals_linear():
    """Dampers stuck (μ = 1e6), N = 12, σ = 0.05: the full mistuned HB solve = the direct complex solve of the
    hand-built matrices to 1e-10; the HB method's blade peaks = the linear method's to 1e-6 (parabola at ds_max = 0.005)."""
    N = 12
    disk = hb.models.bladed_disk(n_sectors=N, engine_order=3).with_params(mu=1e6)
    dev = hb.studies.sample_deviations(0.05, 1, N, seed=5)
    K, C, M, f = _mistuned_by_hand(disk, dev[0])
    full = disk.mistune(stiffness=dev[0]).full()
    for w in (0.82, 0.87, 0.93):
        x = np.linalg.solve(K + 1j * w * C - w * w * M, f)
        sol = hb.solve(full, w, 1)
        Xm = np.asarray(sol.basis.as_matrix(sol.X))
        assert np.max(np.abs(Xm[1] - x.real)) < 1e-10 * np.max(np.abs(x))
        assert np.max(np.abs(Xm[2] + x.imag)) < 1e-10 * np.max(np.abs(x))
    lin = hb.studies.mistuned_peaks(disk, dev, np.linspace(0.8, 0.95, 151))
    nl = hb.studies.mistuned_peaks(disk, dev, (0.8, 0.95), method="hb", harmonics=1, ds_max=0.005)
    assert np.max(np.abs(nl.peaks / lin.peaks - 1)) < 1e-6
    assert abs(nl.tuned_peak / lin.tuned_peak - 1) < 1e-8
