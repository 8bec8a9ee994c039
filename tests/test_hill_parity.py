"""Hill's odd/even block split for half-wave symmetric orbits (hbjax._stability._hill, "Half-wave symmetry").

References: each element's ``half_wave_odd`` flag against the numerical equivariance F(PX) = P F(X) of its
Fourier force; the split spectrum against the full Hill matrix's (same multipliers to round-off)."""

import numpy as np
import pytest

import hbjax as hb
from hbjax._stability import _hill as st
from hbjax._residual import make_basis, nonlinear_force
from hbjax.elements import JenkinsAFT
from hbjax.fourier import HarmonicBasis
from hbjax.models.ring import RingDamper, ring
from hbjax.studies.isolas import anticontinuum_seeds
from hbjax.thesis.ch9_ring.study import block_patterns

W = np.array([1.0, -1.0])


def _equivariance_defect(element, amplitude=1.5, seed=0):
    """max |F(PX) − P F(X)| / max |F(X)| at a random motion with all harmonics 0..3 (P: +1 on odd rows, −1 on
    even ones), two DOFs."""
    basis = HarmonicBasis(tuple(range(4)), 2, 64)
    model = hb.Model(M=np.eye(2), C=np.zeros((2, 2)), K=np.eye(2), elements=[element], autonomous=True)
    X = amplitude * np.random.default_rng(seed).standard_normal((basis.n_rows, 2))
    P = np.where(np.asarray(basis.row_harmonic) % 2 == 1, 1.0, -1.0)[:, None]
    omega = 1.3

    def F(Xm):
        return np.asarray(nonlinear_force(model, basis, Xm, omega * (np.asarray(basis.D) @ Xm), omega))

    return np.max(np.abs(F(P * X) - P * F(X))) / np.max(np.abs(F(X)))


@pytest.mark.parametrize("element, odd", [
    (hb.elements.cubic_spring(W, 0.7), True),
    (hb.elements.Polynomial(W, x_coeffs=(0.0, 0.1, 0.3, 0.7)), False),
    (hb.elements.Polynomial(W, x_coeffs=(0.05, 0.0, 0.0, 0.7)), False),
    (hb.elements.velocity_polynomial(W, (0.0, -0.2, 0.0, 0.6, 0.0, 0.1)), True),
    (RingDamper(0.2, 0.6, 0.1), True),
    (hb.elements.Jenkins(W, 1.0, 0.4), True),
    (JenkinsAFT(W, 1.0, 0.4), True),
    (JenkinsAFT(W, 1.0, 0.4, load_cos=(0.5,)), False),
    (JenkinsAFT(W, 1.0, 0.4, coupling=np.array([0.05, -0.02])), False),
])
def test_half_wave_odd_flag_matches_the_numerical_equivariance(element, odd):
    defect = _equivariance_defect(element)
    assert element.half_wave_odd() is odd
    # equivariant to round-off, or clearly not (a flag that claims symmetry wrongly would split a coupled matrix)
    assert defect < 1e-12 if odd else defect > 1e-3


def test_split_hill_equals_the_full_matrix_on_a_duffing_frf_with_odd_harmonics():
    model = hb.models.duffing(zeta=0.05, gamma=0.5, force=0.1)
    branch = hb.frf(model, omega=(0.8, 1.6), harmonics=(1, 3, 5))
    assert branch.ok
    split = hb.stability(branch, method=hb.Hill(), locate=False)
    full = hb.stability(branch, method=hb.Hill(parity=False), locate=False)
    assert split.info["floquet_method"].parity is True and full.info["floquet_method"].parity is False
    assert 0 < np.sum(~split.stable) < len(split.stable)  # the middle branch is unstable: a real test of the flag
    np.testing.assert_array_equal(split.stable, full.stable)
    np.testing.assert_allclose(np.abs(split.multipliers), np.abs(full.multipliers), atol=1e-10)
    # as sets (the order of a conjugate pair is not part of the result)
    np.testing.assert_allclose(np.sort_complex(split.multipliers), np.sort_complex(full.multipliers), atol=1e-10)


def test_split_hill_equals_the_full_matrix_on_a_localised_ring_orbit():
    model = ring(n=4, xi1=0.1)
    basis = make_basis(model, (1, 3))
    X, om = anticontinuum_seeds(model, block_patterns(4, ("alternating",)), (1, 3))[0]
    s = hb.solve(model, omega=float(om), harmonics=(1, 3), guess=np.asarray(X))
    assert int(s.status) == 0 and s.basis == basis
    f_split, f_full = hb.floquet(s), hb.floquet(s, method=hb.Hill(parity=False))
    assert f_split.multipliers.shape == (2 * 4 - 1,)  # the trivial multiplier removed in both
    np.testing.assert_allclose(np.sort_complex(f_split.multipliers), np.sort_complex(f_full.multipliers), atol=1e-10)
    assert bool(f_split.stable) == bool(f_full.stable)


def test_parity_is_decided_per_problem_and_refused_where_it_does_not_hold():
    duffing = hb.models.duffing(zeta=0.05, gamma=0.5, force=0.1)
    odd = hb.solve(duffing, omega=1.2, harmonics=(1, 3))
    full_set = hb.solve(duffing, omega=1.2, harmonics=3)  # 0..3: even harmonics carry no symmetry
    rows = lambda s: np.append(np.asarray(s.X), 1.2)[None]
    assert st.Hill().resolved(st.ForcedFRF(duffing, odd.basis), rows(odd)).parity is True
    assert st.Hill().resolved(st.ForcedFRF(duffing, full_set.basis), rows(full_set)).parity is False
    quadratic = hb.Model(M=1.0, C=0.1, K=1.0, force=0.1, elements=[hb.elements.Polynomial([1.0], (0, 0, 0.2, 0.5))])
    q = hb.solve(quadratic, omega=1.2, harmonics=(1, 3))
    assert st.Hill().resolved(st.ForcedFRF(quadratic, q.basis), rows(q)).parity is False
    with pytest.raises(ValueError, match="parity"):
        hb.floquet(q, method=hb.Hill(parity=True))
