"""The lap-jointed cantilever (`hb.models.lap_joint`): its first bending mode by EPMC against forced response at phase
resonance, and its stuck limit against the linear eigenproblem. A small case (6 contacts, 57 DOFs); the 41-contact
structure is benchmarks/bench_lap_joint.py's."""

import numpy as np
import pytest
import scipy.linalg as sl

import hbjax as hb

H = (1, 3, 5)
SMALL = dict(n_contacts=6, n_outside=4)
KT = 2e8


def _stuck(model, slip):
    K = np.asarray(model.K).copy()
    K[slip, slip] += KT
    return float(np.sqrt(sl.eigh(K, np.asarray(model.M), eigvals_only=True, subset_by_index=[0, 0])[0]))


def _stuck_epmc(model, slip, w0):
    """The EPMC limit of the stuck (linear) joint: ξ such that λ²M + λ(C − ξM) + K_stuck has an eigenvalue λ = iω on
    the imaginary axis (the one nearest i·w0), by Brent's method on Re λ(ξ); returns (ω, ξ). C = βK is not
    proportional to K_stuck, so ω differs from the undamped eigenfrequency at O(ζ²)."""
    from scipy.optimize import brentq

    M, C, K = (np.asarray(a) for a in (model.M, model.C, model.K))
    K = K.copy()
    K[slip, slip] += KT
    n = M.shape[0]

    def lam(xi):
        A = np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(M, K), -np.linalg.solve(M, C - xi * M)]])
        ev = np.linalg.eigvals(A)
        return ev[np.argmin(np.abs(ev - 1j * w0))]

    xi = brentq(lambda x: lam(x).real, 0.0, 1.0, xtol=1e-15, rtol=1e-15)
    return abs(lam(xi).imag), xi


@pytest.fixture(scope="module")
def mode():
    cb = hb.models.lap_joint(**SMALL, n_modes=6)
    return cb, hb.nonlinear_mode(cb, amplitude=(1e-6, 0.3), harmonics=H, ds_max=0.05)


def test_stuck_limit_is_the_linear_eigenfrequency_with_stuck_contacts(mode):
    """At a = 1e-6 every contact sticks, so the mode is the linear one of K + k_t Σ e eᵀ: EPMC's ω and ξ equal the
    damped linear EPMC mode (`_stuck_epmc`, an eigenproblem) to 1e-10 and 1e-8, ω the undamped eigenfrequency to 1e-7
    (measured 1.1e-8: the O(ζ²) of non-proportional damping), and the Craig–Bampton model's eigenfrequency the full
    model's to 1e-5 (6 fixed-interface modes; measured 1e-6)."""
    cb, br = mode
    full = hb.models.lap_joint(**SMALL)
    w_cb, w_full = _stuck(cb, np.arange(6)), _stuck(full, hb.models.lap_joint_dofs(**SMALL)["slip"])
    w_e, xi_e = _stuck_epmc(cb, np.arange(6), w_cb)
    assert br.status == hb.RESULTS.REACHED_BOUND
    assert abs(float(br.omega[0]) / w_e - 1) <= 1e-10 and abs(float(br.xi[0]) / xi_e - 1) <= 1e-8
    assert abs(float(br.omega[0]) / w_cb - 1) <= 1e-7
    assert abs(w_cb / w_full - 1) <= 1e-5
    # the backbone: frequency drops and damping rises with amplitude (slip)
    assert br.omega[-1] < 0.99 * br.omega[0] and br.modal_damping.max() > 2 * br.modal_damping[0]


def test_epmc_equals_forced_response_at_phase_resonance(mode):
    """Forced response of the full model condensed onto the 6 slip DOFs (tip force 1 and 5 N, in the microslip range),
    its phase resonance (tip 90° behind the force) by `hb.studies.phase_resonance`: ω and the energy-balance damping
    ratio equal EPMC's at the same modal amplitude to 1e-3 (the issue asks 1 %; measured 2.7e-5 in ω, 7.1e-5 in D): a single
    tip force nearly compensates the mode's dissipation as EPMC's mass-proportional term does."""
    cb, br = mode
    tip = hb.models.lap_joint_dofs(**SMALL)["tip"]
    lo, hi = 0.97 * float(br.omega.min()), 1.01 * float(br.omega[0])
    for F in (1.0, 5.0):
        m = hb.models.lap_joint(**SMALL, force=F)
        fr = hb.frf(m, omega=(lo, hi), harmonics=H, condense=True)        # the default start (condensed, stuck)
        assert fr.status == hb.RESULTS.REACHED_BOUND
        (p,) = hb.studies.phase_resonance(fr, tip, condense=True)
        e = hb.nonlinear_mode_at(cb, p.amplitude, harmonics=H, guess=br)
        assert abs(p.omega / float(e.omega) - 1) <= 1e-3
        assert abs(p.damping / (float(e.xi) / (2 * float(e.omega))) - 1) <= 1e-3
        assert p.damping > 1.5 * float(br.modal_damping[0])          # the joint dissipates: slip at this level
