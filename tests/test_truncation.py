"""Harmonic truncation: the one-step error estimate against converged high-H solutions, and harmonics='auto'."""

import numpy as np
import pytest

import hbjax as hb
from hbjax.models.ring import single_oscillator_amplitude


def _rms_error(sol, ref):
    """Relative RMS (over a period and the DOFs) distance of ``sol`` to the converged ``ref``."""
    b = ref.basis
    w = np.repeat(np.where(b.row_harmonic == 0, 1.0, 0.5), b.n_dof)
    d = np.asarray(hb.embed(sol.basis, b, sol.X)) - np.asarray(ref.X)
    return float(np.sqrt(np.sum(w * d * d) / np.sum(w * np.asarray(ref.X) ** 2)))


def _check_auto(auto, true_error, tol):
    H = auto.harmonics
    assert auto.estimates[H] <= tol < auto.estimates[H - 1] if H > 1 else auto.estimates[H] <= tol
    assert all(auto.estimates[h] > tol for h in range(1, H))  # every smaller H was tried and failed
    for h in (H - 1, H):
        err = auto.errors[h]
        assert err.value >= true_error[h]  # the bound holds
        assert err.displacement == pytest.approx(true_error[h], rel=0.1)  # and the estimate is accurate
    assert true_error[H] <= tol


def test_auto_harmonics_griffin_damper():
    # discontinuous force derivative (stick/slip kinks): the coefficients decay slowly, H ≈ 5 for 1e-3
    model = hb.models.griffin(kd_over_k=1.5, zeta=0.1, beta=1.1, eta=0.0)
    omega, tol = 1.2, 1e-3
    auto = hb.auto_harmonics(model, omega, tol=tol)
    H = auto.harmonics
    assert auto.result.basis.harmonics == tuple(range(H + 1))
    ref = hb.solve(model, omega, harmonics=40)
    lower = hb.solve(model, omega, harmonics=H - 1)
    true = {H: _rms_error(auto.result, ref), H - 1: _rms_error(lower, ref)}
    _check_auto(auto, true, tol)
    # hb.solve(harmonics="auto") is the same solution; hb.truncation_error of it is the same estimate
    s = hb.solve(model, omega, harmonics="auto", tol=tol)
    assert s.basis.h_max == H and np.max(np.abs(np.asarray(s.X) - np.asarray(auto.result.X))) < 1e-12
    assert hb.truncation_error(s).displacement == pytest.approx(true[H], rel=0.1)


def test_auto_harmonics_ring_localised_state():
    # the two-mass in-phase state of the 12-ring at ξ1 = 0.1 (README, ch. 9: one harmonic gets its stability
    # wrong); its velocity-polynomial damping needs H = 7 for 1e-3, one harmonic is 6 % off
    n = 12
    model = hb.models.ring(n=n, xi1=0.1)
    _, ru = single_oscillator_amplitude(0.1)
    X = np.zeros((2, n))
    X[0, :2] = ru
    s1 = hb.solve(model, omega=1.0, harmonics=(1,), guess=X.reshape(-1))
    tol = 1e-3
    auto = hb.auto_harmonics(model, float(s1.omega), tol=tol, guess=s1)
    H = auto.harmonics
    assert auto.estimates[1] > 0.05
    ref = hb.solve(model, float(auto.result.omega), harmonics=25, guess=hb.embed(auto.result.basis,
                                                                                  hb.make_basis(model, 25),
                                                                                  auto.result.X))
    lower = hb.solve(model, float(auto.result.omega), harmonics=H - 1,
                     guess=np.asarray(auto.result.X)[: (2 * H - 1) * n])
    true = {H: _rms_error(auto.result, ref), H - 1: _rms_error(lower, ref)}
    _check_auto(auto, true, tol)
    # the frequency estimate, too
    err = auto.errors[H]
    assert abs(float(auto.result.omega) - float(ref.omega)) <= err.value * float(ref.omega)


def test_auto_harmonics_nonlinear_mode_and_validation():
    model = hb.models.griffin(kd_over_k=1.5, zeta=0.02, beta=1.1, eta=0.0)
    tol = 1e-2
    br = hb.nonlinear_mode(model, amplitude=(0.5, 20.0), harmonics="auto", tol=tol)
    tr = br.info["truncation"]
    H = tr.harmonics
    assert br.ok and br.basis.h_max == H
    assert tr.estimates[H] <= tol and all(tr.estimates[h] > tol for h in range(1, H))
    # the damping ratio is what needs the harmonics here: check it against a converged H = 15 mode
    pts = [hb.nonlinear_mode_at(model, a, harmonics=15, guess=None, warn=False) for a in br.amplitude()[::6]]
    D_ref = np.array([float(p.modal_damping) for p in pts])
    D = br.modal_damping[::6]
    assert np.all(np.abs(D - D_ref) <= tol * (np.abs(D_ref) + 1e-4))
    with pytest.raises(ValueError, match="tol"):
        hb.solve(model, 1.2, harmonics="auto", tol=-1.0)
    with pytest.raises(ValueError, match="tol"):
        hb.solve(model, 1.2, harmonics=3, tol=1e-3)
    with pytest.raises(ValueError, match="harmonics"):
        hb.solve(model, 1.2, harmonics="best")
    with pytest.raises(ValueError, match="guess"):
        hb.auto_harmonics(hb.models.ring(n=2), 1.0)


def test_auto_harmonics_frf_is_the_branch_at_the_chosen_h():
    model = hb.models.duffing(zeta=0.05, gamma=0.5, force=0.1)
    tol = 1e-4
    br = hb.frf(model, omega=(0.5, 2.0), harmonics="auto", tol=tol)
    tr = br.info["truncation"]
    H = tr.harmonics
    assert tr.estimates[H] <= tol and all(tr.estimates[h] > tol for h in range(1, H))
    plain = hb.frf(model, omega=(0.5, 2.0), harmonics=H)  # pinning the harmonics above H is the H-basis problem
    assert br.basis == plain.basis and br.y.shape == plain.y.shape
    assert np.max(np.abs(br.y - plain.y)) < 1e-10
    assert hb.truncation_error(plain).value == pytest.approx(tr.estimates[H], rel=1e-3)  # reference 2H+1 vs 8
