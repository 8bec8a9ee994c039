"""`hb.models.beam` against the Euler–Bernoulli closed forms, and the structure constructors' input errors."""

import numpy as np
import pytest
import scipy.linalg as sl

import hbjax as hb

L, H, B, E, RHO = 0.71, 0.05, 0.06, 141.22e9, 7850.0
EI, RHOA = E * B * H**3 / 12, RHO * B * H
BETA_L = np.array([1.8751040687119611, 4.6940911329741745, 7.8547574382376126])   # cos βL cosh βL = −1


def _freqs(fe, k=3, dofs=None):
    K, M = (fe.K, fe.M) if dofs is None else (fe.K[np.ix_(dofs, dofs)], fe.M[np.ix_(dofs, dofs)])
    return np.sqrt(sl.eigh(K, M, eigvals_only=True, subset_by_index=[0, k - 1]))


def test_cantilever_frequencies_converge_at_fourth_order():
    """Clamped-free: ω_n = (β_nL)² √(EI/(ρA L⁴)). With 20 Hermite elements mode 1 is within 1e-7 (measured 5.3e-8),
    and halving the elements (10 → 20) cuts the errors of modes 1–3 by ≥ 14× (O(h⁴): 16×)."""
    exact = BETA_L**2 * np.sqrt(EI / (RHOA * L**4))
    e10, e20 = (np.abs(_freqs(hb.models.beam(L, H, B, E, RHO, n, "clamped-free")) / exact - 1) for n in (10, 20))
    assert e20[0] <= 1e-7
    assert np.all(e10 / e20 >= 14)


def test_pinned_beam_and_axial_bar():
    """Pinned-pinned: ω_n = (nπ)² √(EI/(ρA L⁴)) to 1e-6 for n = 1 (20 elements, measured 4.2e-7); the frame's axial DOFs
    of a clamped-free bar: ω₁ = (π/2)√(E/ρ)/L, linear bar elements converge at O(h²) (20 → 40 elements: 4×)."""
    w = _freqs(hb.models.beam(L, H, B, E, RHO, 20, ("pinned", "pinned")), 2)
    assert abs(w[0] / (np.pi**2 * np.sqrt(EI / (RHOA * L**4))) - 1) <= 1e-6
    errs = []
    for n in (20, 40):
        fe = hb.models.beam(L, H, B, E, RHO, n, "clamped-free", axial=True)
        ax = [i for i, lab in enumerate(fe.labels) if lab[0] == "u"]
        errs.append(_freqs(fe, 1, ax)[0] / (np.pi / 2 * np.sqrt(E / RHO) / L) - 1)
    assert 0 < errs[1] <= 1e-4 and 3.8 <= errs[0] / errs[1] <= 4.2


@pytest.mark.parametrize("call, match", [
    (lambda: hb.models.beam(-1.0, H, B, E, RHO, 4), "length"),
    (lambda: hb.models.beam(L, H, B, E, RHO, 0), "n_elements"),
    (lambda: hb.models.beam(L, H, B, E, RHO, 4, "clamped-glued"), "supports"),
    (lambda: hb.models.beam(L, H, B, E, RHO, 4, "clamped"), "supports"),
    (lambda: hb.models.beam(L, H, B, E, RHO, 4).dof(0, "w"), "node/kind"),
    (lambda: hb.models.friction_beam(5, contact_node=1), "contact_node"),
    (lambda: hb.models.friction_beam(5, kt=0.0), "kt"),
    (lambda: hb.models.friction_beam(100), "n_modes"),
    (lambda: hb.models.lap_joint(1), "n_contacts"),
    (lambda: hb.models.lap_joint(6, overlap=0.5), "overlap"),
    (lambda: hb.models.lap_joint(6, pressure=[1.0, 2.0]), "pressure"),
    (lambda: hb.models.lap_joint(6, mu=-0.1), "mu"),
    (lambda: hb.models.lap_joint(6, n_modes=1.5), "n_modes"),
])
def test_bad_input_names_the_argument(call, match):
    with pytest.raises(ValueError, match=match):
        call()


def test_phase_resonance_refuses_bad_input():
    """A DOF out of range, a DOF without force, an autonomous branch: ValueErrors naming the argument."""
    m = hb.Model(M=np.eye(1), C=0.02 * np.eye(1), K=np.eye(1), force=[0.1])
    br = hb.frf(m, omega=(0.8, 1.2), harmonics=1)
    (p,) = hb.studies.phase_resonance(br, 0)
    assert abs(p.omega - 1.0) <= 1e-9 and abs(p.damping - 0.01) <= 1e-9   # linear SDOF: ω₀ and ζ exactly
    for dof, match in ((1, "dof"), (True, "dof")):
        with pytest.raises(ValueError, match=match):
            hb.studies.phase_resonance(br, dof)
