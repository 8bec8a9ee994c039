"""hb.studies.isolas.SymmetryGroup, the group the isola tracer works modulo: pattern classes counted against
Burnside's lemma, distances between a travelling state and its mirror image under D_n (zero) and C_n (the
closed form 2r), the catalogue file keeping its group, and the validation of wrong tables."""

import itertools
import math

import numpy as np
import pytest

import hbjax as hb
from hbjax.fourier import HarmonicBasis
from hbjax.studies.isolas import Catalogue, SymmetryGroup, anticontinuum_seeds, canonical_pattern
from hbjax.studies.isolas import symmetric_distance, symmetry_images, trace_isolas

CHARS = "+-ij0"


def _cycles(p):
    seen, out = set(), []
    for i in range(len(p)):
        if i in seen:
            continue
        n, j = 0, i
        while j not in seen:
            seen.add(j)
            j = p[j]
            n += 1
        out.append(n)
    return out


def _burnside(n: int, reflections: bool, flip: bool) -> int:
    """Orbits of the 5^n patterns by Burnside's lemma, the fixed points counted from the cycle type: a pattern is
    fixed by (p, +) when it is constant on each cycle of p (5 choices per cycle), by (p, flip) when each cycle's
    character c satisfies flip^L(c) = c: 5 choices for an even length L, only '0' for an odd one."""
    rot = [tuple((j - k) % n for j in range(n)) for k in range(n)]
    perms = set(rot) | ({tuple((k - j) % n for j in range(n)) for k in range(n)} if reflections else set())
    total = 0
    for p in perms:
        cyc = _cycles(p)
        total += 5 ** len(cyc)
        if flip:
            total += math.prod(5 if L % 2 == 0 else 1 for L in cyc)
    order = len(perms) * (2 if flip else 1)
    assert total % order == 0
    return total // order


@pytest.mark.parametrize("n", [4, 5])
def test_pattern_classes_match_burnside(n):
    patterns = ["".join(c) for c in itertools.product(CHARS, repeat=n)]
    for group, refl, flip in [(SymmetryGroup.dihedral(n), True, True), (SymmetryGroup.cyclic(n), False, True),
                              (SymmetryGroup.cyclic(n, sign_flip=False), False, False)]:
        classes = {group.canonical_pattern(p) for p in patterns}
        assert len(classes) == _burnside(n, refl, flip), group.name
    # the default of canonical_pattern is the ring's D_n x {±1}
    assert {canonical_pattern(p) for p in patterns} == {SymmetryGroup.dihedral(n).canonical_pattern(p)
                                                         for p in patterns}
    assert SymmetryGroup.dihedral(n).order == 4 * n and SymmetryGroup.cyclic(n).order == 2 * n


def test_a_travelling_state_and_its_mirror_differ_under_rotations_only():
    # the quarter-period travelling pattern +i-j on a 4-ring (anti-continuum seed, one harmonic): its mirror image
    # travels the other way, a discrete Fourier mode of opposite wavenumber; rotations, the sign and the time shift
    # keep the wavenumber, so under C_4 the two are orthogonal: d^2 = ½(|z|^2 + |z'|^2) = ½(4r^2 + 4r^2), d = 2r
    model = hb.models.ring(n=4, xi1=0.1)
    (X, _), = anticontinuum_seeds(model, ["+i-j"])
    basis = HarmonicBasis((1,), 4, 16)
    mirror = symmetry_images(basis, X, k=1, reflect=True)
    r = float(np.hypot(X[0], X[4]))  # mass 0's first-harmonic amplitude
    assert symmetric_distance(basis, X, mirror, SymmetryGroup.dihedral(4)) < 1e-12
    assert symmetric_distance(basis, X, mirror) < 1e-12  # default D_4
    assert symmetric_distance(basis, X, mirror, SymmetryGroup.cyclic(4)) == pytest.approx(2 * r, rel=1e-12)
    # a rotation by one mass is in both groups
    rotated = symmetry_images(basis, X, k=1, phase=0.3, sign=-1.0)
    assert symmetric_distance(basis, X, rotated, SymmetryGroup.cyclic(4)) < 1e-12


def test_the_catalogue_keeps_its_group(tmp_path):
    basis = HarmonicBasis((1, 3), 5, 32)
    Catalogue(basis=basis, param="xi1", group=SymmetryGroup.cyclic(5)).save(tmp_path)
    back = Catalogue.load(tmp_path)
    assert back.group == SymmetryGroup.cyclic(5) and back.group.order == 10
    assert Catalogue(basis=basis, param="xi1").group == SymmetryGroup.dihedral(5)


def test_wrong_groups_are_refused():
    with pytest.raises(ValueError, match="permutations: not closed"):
        SymmetryGroup(4, ((0, 1, 2, 3), (1, 2, 3, 0)))  # a rotation without its powers
    with pytest.raises(ValueError, match="is not a permutation"):
        SymmetryGroup(3, ((0, 1, 2), (0, 0, 1)))
    with pytest.raises(ValueError, match="the identity"):
        SymmetryGroup(2, ((1, 0),))
    model = hb.models.ring(n=3, xi1=0.1)
    with pytest.raises(ValueError, match="group: acts on 4 masses, the model has 3"):
        trace_isolas(model, [], group=SymmetryGroup.dihedral(4), progress=None)
    with pytest.raises(ValueError, match="group: must be"):
        trace_isolas(model, [], group="D3", progress=None)
