"""The single-cluster classifier and the canonical symmetry keys of ring states (hand-made states, H = 1 and (1, 3)).

References are exact: the images of a state under D_12 × sign × time shift (``symmetry_images``, whose residual
invariance tests/test_ring.py checks) must give the same key; patterns built to differ must differ; the
classifier's verdict on states built with a known arc, known phases and energies either side of the threshold.
"""

import numpy as np
import pytest

from hbjax.fourier import HarmonicBasis
from hbjax.studies.isolas import symmetry_images
from hbjax.thesis.ch9_ring.patterns import (
    QUARTER,
    VIB_FRAC,
    StateIndex,
    canonical_key,
    classify,
    key_hash,
    pattern_symbols,
)

N = 12
B1 = HarmonicBasis((1,), N, 16)
B13 = HarmonicBasis((1, 3), N, 32)


def state(basis, amps, phases_deg, third=0.0):
    """X with first-harmonic phasors amps·e^{iφ} per mass (and a small third harmonic in phase)."""
    z = np.asarray(amps, float) * np.exp(1j * np.deg2rad(np.asarray(phases_deg, float)))
    X = np.zeros((basis.n_rows, basis.n_dof))
    X[basis.cos_row(1)], X[basis.sin_row(1)] = z.real, -z.imag
    if 3 in basis.harmonics:
        X[basis.cos_row(3)], X[basis.sin_row(3)] = third * z.real, -third * z.imag
    return X.reshape(-1)


def block(signs, start=0, amp=0.5, jitter=0.0):
    """Masses start.. start+len(signs)-1 vibrating with ± phases (plus a phase jitter in degrees), others at rest."""
    a, p = np.zeros(N), np.zeros(N)
    for j, s in enumerate(signs):
        a[(start + j) % N] = amp * (1.0 + 0.1 * j)
        p[(start + j) % N] = (0.0 if s == "+" else 180.0) + jitter * (-1) ** j
    return a, p


@pytest.mark.parametrize("basis", [B1, B13], ids=["H1", "H13"])
def test_images_under_the_group_share_the_key(basis):
    a, p = block("+-++-", start=3, jitter=12.0)
    X = state(basis, a, p + 37.0, third=0.05)
    key = classify(basis, X).key
    assert classify(basis, X).single_cluster and classify(basis, X).n_vibrating == 5
    n_img = 0
    for k in range(N):
        for reflect in (False, True):
            for sign in (1.0, -1.0):
                for phase in (0.0, 0.7, np.pi, 2.9):
                    Y = symmetry_images(basis, X, k=k, reflect=reflect, sign=sign, phase=phase)
                    assert classify(basis, Y).key == key
                    n_img += 1
    assert n_img == 2 * N * 2 * 4
    assert key_hash(key) == key_hash(canonical_key(pattern_symbols(basis, X)))


def test_different_patterns_have_different_keys():
    pats = ["+", "++", "+-", "+++", "++-", "+-+", "++++", "+++-", "++-+", "++--", "+-+-", "+-++-"]
    keys = [classify(B1, state(B1, *block(s, start=2))).key for s in pats]
    # "++-" and "+--" are one pattern (sign flip of the last two and reflection): not in the list
    assert len(set(keys)) == len(pats)
    # the same arc moved and reflected is the same key, a gap makes another one
    assert classify(B1, state(B1, *block("++-", start=7))).key == keys[pats.index("++-")]
    a, p = block("+-+", start=0)
    a[5], p[5] = 0.5, 0.0
    assert classify(B1, state(B1, a, p)).key not in keys


def test_single_cluster_rule():
    # one arc, neighbours 30° off anti-phase (the tolerance is 45°): single-cluster
    assert classify(B1, state(B1, *block("+-+-", start=10, jitter=15.0))).single_cluster  # wraps around 12 → 1
    # two arcs
    a, p = block("+-", start=0)
    a[6], p[6] = 0.4, 0.0
    pat = classify(B1, state(B1, a, p))
    assert not pat.single_cluster and "more than one arc" in pat.why and pat.n_vibrating == 3
    # quadrature neighbours (the travelling +i-j pattern)
    a, p = block("++++", start=0)
    p[:4] = [0.0, 90.0, 180.0, 270.0]
    pat = classify(B1, state(B1, a, p))
    assert not pat.single_cluster and "not within 45° of 0, 180°" in pat.why
    # admitted with the quarter-period variant (one-harmonic states lock a quarter period apart)
    assert classify(B1, state(B1, a, p), phase_tol_deg=22.5, phases=QUARTER).single_cluster
    p[1] = 45.0
    assert not classify(B1, state(B1, a, p), phase_tol_deg=22.5, phases=QUARTER).single_cluster
    # 50° off anti-phase fails, 40° passes (the stated tolerance is 45°)
    a, p = block("+-", start=0)
    p[1] = 180.0 - 50.0
    assert not classify(B1, state(B1, a, p)).single_cluster
    p[1] = 180.0 - 40.0
    assert classify(B1, state(B1, a, p)).single_cluster
    # the whole ring vibrating, alternating: a single cluster (the 12th step)
    pat = classify(B1, state(B1, np.ones(N), [0.0, 180.0] * 6))
    assert pat.single_cluster and pat.n_vibrating == N


def test_energy_threshold():
    a, p = block("+-+", start=0, amp=1.0)
    # a fourth mass at energy share just above / below VIB_FRAC (u = r²/max r², max r = 1.2)
    for share, vib in ((1.05 * VIB_FRAC, True), (0.95 * VIB_FRAC, False)):
        a2 = a.copy()
        a2[3] = 1.2 * np.sqrt(share)
        pat = classify(B1, state(B1, a2, p))
        assert pat.n_vibrating == (4 if vib else 3)
        assert pat.single_cluster  # in phase with its neighbour, on the arc
    a2 = a.copy()
    a2[7] = 1.2 * np.sqrt(1.05 * VIB_FRAC)  # off the arc, above the threshold: a second cluster
    assert not classify(B1, state(B1, a2, p)).single_cluster
    with pytest.raises(ValueError, match="vib_frac"):
        classify(B1, state(B1, a, p), vib_frac=1.5)


def test_state_index_finds_images_and_rejects_others():
    # a "branch": the 3-mass block growing a fourth mass through the threshold
    rows = []
    for t in np.linspace(0.0, 0.4, 21):
        a, p = block("+-+", start=0)
        a[3] = t
        rows.append(np.concatenate([state(B1, a, p), [1.0, 0.05 + 0.1 * t]]))
    Y = np.array(rows)
    idx = StateIndex(B1)
    idx.add(7, Y)
    assert idx.n_points == 21
    rng = np.random.default_rng(1)
    for i in (0, 4, 5, 6, 12, 20):  # 4-6: the fourth mass near the threshold (other key readings)
        X = symmetry_images(B1, Y[i, :-2], k=int(rng.integers(N)), reflect=bool(i % 2), sign=(-1.0) ** i,
                            phase=float(rng.uniform(0, 2 * np.pi)))
        bid, d = idx.distance(np.concatenate([X, Y[i, -2:]]))
        assert bid == 7 and d < 1e-6  # sqrt of a round-off-sized squared distance
    # the same shapes at another parameter value, and another pattern: not on the branch
    assert idx.find(Y[10] + np.r_[np.zeros(Y.shape[1] - 1), 0.05], tol=0.015) is None
    a, p = block("+++", start=0)
    assert idx.find(np.concatenate([state(B1, a, p), [1.0, 0.05]]), tol=0.015) is None
    assert idx.find(Y[10], tol=0.015, exclude=(7,)) is None
