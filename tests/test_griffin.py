"""Griffin damper model (thesis ch. 8): closed-form single-harmonic FRF, FRF families, bad input."""

import numpy as np
import pytest
from scipy.optimize import fsolve

import hbjax as hb
from hbjax.elements.jenkins import griffin_describing_function
from hbjax.thesis.ch8_griffin import study as G


def closed_form_single_harmonic(w, kd, beta, zeta):
    """Independent reference: (1 - ω²) V + 2iζω V + K_eq(|V|) V = -i (Q1 sin ωt), with Griffin's
    describing function; V = c1 - i s1 for v = c1 cos + s1 sin."""

    def eqs(z):
        c, s = z
        A = np.hypot(c, s)
        k_c, k_s = (np.array(griffin_describing_function(A, kd, beta)) / A) if A > 0 else (kd, 0.0)
        # force on u = A cos(θ - φ): rotate the describing function (c1 along u, s1 along u shifted by 90°)
        Tc = k_c * c - k_s * s
        Ts = k_c * s + k_s * c
        r_c = (1 - w**2) * c + 2 * zeta * w * s + Tc
        r_s = (1 - w**2) * s - 2 * zeta * w * c + Ts - 1.0
        return [r_c, r_s]

    return fsolve(eqs, [0.5, 0.5], xtol=1e-14)


def test_single_harmonic_hb_equals_griffin_closed_form():
    """H = {1}, constant N: HB reproduces the closed-form describing-function FRF to 1e-9."""
    model = hb.models.griffin(kd_over_k=1.5, zeta=0.1, beta=1.1, eta=0.0)
    for w in (0.8, 1.2, 1.5, 2.0):
        sol = hb.solve(model, w, harmonics=(1,))
        X = np.asarray(sol.X)
        c, s = closed_form_single_harmonic(w, 1.5, 1.1, 0.1)
        assert abs(X[0] - c) < 1e-9 and abs(X[1] - s) < 1e-9, (w, X, c, s)


def test_fig83_family_converges_everywhere_and_peaks_move():
    """Fig 8.3 (k_d/k = 1.5, η = 0.9, δ = 90°, ζ = 0.1): every point converges, correctors need ≤ 5
    iterations, small β peaks near Ω_f = 1, large β near √(1 + k_d/k) = 1.58, optimum in between."""
    res = G.fig83_family(None, harmonics=3, batch=8)  # the notebook's batch size: the same compiled programs
    assert res.ok
    for br in res.branches:
        assert int(np.max(br.iterations)) <= 5
        assert br.n_points > 10
    om, amp = res.peaks[:, 0], res.peaks[:, 1]
    assert abs(om[0] - 1.0) < 0.05
    assert abs(om[-1] / np.sqrt(2.5) - 1) < 0.05
    assert np.argmin(amp) in (1, 2, 3)
    # exact element vs AFT (256 samples) on the β = 1.5 FRF peak: agree to 0.5 %
    m_aft = hb.models.griffin(beta=1.5, eta=0.9, delta=np.pi / 2, method="aft", n_samples=256)
    br = G.frf_family([m_aft], (0.2, 2.5), 3)[0]
    assert br.ok
    assert abs(G.peak_of(br)[1] / amp[2] - 1) < 5e-3


def test_bad_input_before_compiling():
    with pytest.raises(ValueError, match="eta"):
        hb.models.griffin(eta=1.0)
    with pytest.raises(ValueError, match="eta"):
        hb.models.griffin(eta=1.3)
    with pytest.raises(ValueError, match="beta"):
        hb.models.griffin(beta=-0.5)
    with pytest.raises(ValueError, match="kd_over_k"):
        hb.models.griffin(kd_over_k=0.0)
    with pytest.raises(ValueError, match="zeta"):
        hb.models.griffin(zeta=-0.1)
