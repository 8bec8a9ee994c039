"""Canonical pattern keys and the key index modulo a symmetry group (any group of a cyclic chain).

References, independent of the code under test:

* a brute-force orbit enumeration: every pattern over {0, +, i, -, j} on n = 4, 5, 6 masses, its orbit built by
  breadth-first search from the group's generators (rotation j → j + 1, reflection j → −j, the symbol flip
  + ↔ −, i ↔ j) written out here, not taken from :class:`SymmetryGroup`'s tables: keys equal iff orbits equal,
  and the key is the least member of its orbit;
* Burnside's lemma from the cycle types of the rotations and reflections (closed forms): the number of orbits
  equals the number of distinct keys;
* the key index with hand-made states: images under the group's elements and a time shift are found (distance
  at round-off), images under elements outside the group are not.
"""

import itertools
from math import gcd

import numpy as np
import pytest

from hbjax.fourier import HarmonicBasis
from hbjax.studies.isolas import SymmetryGroup, symmetry_images
from hbjax.thesis.ch9_ring.patterns import StateIndex, canonical_key, canonicalising_elements

SYMBOLS = "0+i-j"
FLIP = str.maketrans("+-ij", "-+ji")


def rotate(p):
    return p[-1] + p[:-1]


def reflect(p):
    return p[0] + p[1:][::-1]


def chain_reverse(p):
    return p[::-1]


def flip(p):
    return p.translate(FLIP)


GENERATORS = {"D": (rotate, reflect, flip), "C": (rotate, flip), "1": (flip,), "chain": (chain_reverse, flip)}


def group_of(kind, n, sign_flip=True):
    if kind == "D":
        return SymmetryGroup.dihedral(n, sign_flip=sign_flip)
    if kind == "C":
        return SymmetryGroup.cyclic(n, sign_flip=sign_flip)
    if kind == "1":
        return SymmetryGroup.trivial(n, sign_flip=sign_flip)
    return SymmetryGroup(n, (tuple(range(n)), tuple(range(n))[::-1]), sign_flip, "chain")


def orbits(n, gens):
    """Partition of all 5^n patterns into orbits by breadth-first search over the generators."""
    label = {}
    for p in map("".join, itertools.product(SYMBOLS, repeat=n)):
        if p in label:
            continue
        label[p] = p
        todo = [p]
        while todo:
            q = todo.pop()
            for g in gens:
                r = g(q)
                if r not in label:
                    label[r] = p
                    todo.append(r)
    return label


def cycle_types(kind, n):
    """Cycle lengths of each mass permutation of the group (closed forms, not the group's tables)."""
    rot = [[n // gcd(k, n)] * gcd(k, n) for k in range(n)]
    if kind == "C":
        return rot
    if kind == "1":
        return [[1] * n]
    if kind == "chain":
        return [[1] * n, [2] * (n // 2) + [1] * (n % 2)]
    if n % 2:
        refl = [[1] + [2] * ((n - 1) // 2)] * n
    else:
        refl = [[1, 1] + [2] * ((n - 2) // 2)] * (n // 2) + [[2] * (n // 2)] * (n // 2)
    return rot + refl


def burnside(kind, n, c=len(SYMBOLS)):
    """Orbits of the permutations × symbol flip on c-symbol patterns: mean number of fixed patterns. A permutation
    fixes c^(cycles) patterns; with the flip, a cycle of even length has c fixed colourings, of odd length only
    the flip-invariant symbol 0."""
    types = cycle_types(kind, n)
    fixed = sum(c ** len(t) + np.prod([c if L % 2 == 0 else 1 for L in t]) for t in types)
    assert fixed % (2 * len(types)) == 0
    return fixed // (2 * len(types))


@pytest.mark.parametrize("n", [4, 5, 6])
@pytest.mark.parametrize("kind", ["D", "C", "1", "chain"])
def test_keys_are_the_orbits(kind, n):
    group = group_of(kind, n)
    label = orbits(n, GENERATORS[kind])
    keys = {p: canonical_key(p, group) for p in label}
    members = {}
    for p, o in label.items():
        members.setdefault(o, []).append(p)
    # one key per orbit, the least member; different orbits, different keys
    for ps in members.values():
        assert {keys[p] for p in ps} == {min(ps)}
    assert len(set(keys.values())) == len(members) == burnside(kind, n)
    # the group's sign flip does not change the pattern classes (the flip of the symbols is a time shift)
    unsigned = group_of(kind, n, sign_flip=False)
    assert all(canonical_key(p, unsigned) == k for p, k in itertools.islice(keys.items(), 0, None, 7))


def test_cycle_types_against_published_counts():
    # the cycle types give the published numbers of binary necklaces (OEIS A000031) and bracelets (A000029)
    plain = lambda kind, n: sum(2 ** len(t) for t in cycle_types(kind, n)) // len(cycle_types(kind, n))  # noqa: E731
    assert [plain("C", n) for n in range(1, 13)] == [2, 3, 4, 6, 8, 14, 20, 36, 60, 108, 188, 352]
    assert [plain("D", n) for n in range(1, 13)] == [2, 3, 4, 6, 8, 13, 18, 30, 46, 78, 126, 224]
    # hand counts with the flip: n = 1: {0}, {+, -}, {i, j}; n = 2: 15 unordered pairs, 9 up to the flip
    assert burnside("D", 1) == 3 and burnside("D", 2) == 9
    assert len({canonical_key("".join(p)) for p in itertools.product(SYMBOLS, repeat=2)}) == 9
    # the trivial group: patterns up to the flip, only 0…0 fixed by it
    assert burnside("1", 4) == (5 ** 4 + 1) // 2


def test_canonicalising_elements_map_onto_the_key():
    group = SymmetryGroup.dihedral(6)
    for p in ("+-0000", "+i-j00", "++0-00", "+-+-+-"):
        key, perms = canonicalising_elements(p, group)
        assert perms and all("".join(p[i] for i in q) in (key, flip(key)) for q in perms)
        # the stabiliser's size: |orbit| · |stabiliser| = 2 |D_6| (permutations × the symbol flip)
        orbit = {"".join(w[i] for i in q) for w in (p, flip(p)) for q in group.permutations}
        stab = sum("".join(w[i] for i in q) == p for w in (p, flip(p)) for q in group.permutations)
        assert len(orbit) * stab == 2 * len(group.permutations)
    with pytest.raises(ValueError, match="group"):
        canonical_key("+-0", SymmetryGroup.dihedral(4))


N = 6
B1 = HarmonicBasis((1,), N, 16)
B12 = HarmonicBasis((1, 2), N, 16)


def state(basis, amps, phases_deg, second=0.0):
    z = np.asarray(amps, float) * np.exp(1j * np.deg2rad(np.asarray(phases_deg, float)))
    X = np.zeros((basis.n_rows, basis.n_dof))
    X[basis.cos_row(1)], X[basis.sin_row(1)] = z.real, -z.imag
    if 2 in basis.harmonics:
        z2 = second * z ** 2 / np.maximum(np.abs(z), 1e-300)
        X[basis.cos_row(2)], X[basis.sin_row(2)] = z2.real, -z2.imag
    return X.reshape(-1)


def row(X, lam=0.1):
    return np.concatenate([X, [1.0, lam]])


def chiral():
    """Masses 1-3 vibrating with unequal amplitudes and a quarter-period step (+ i -): not mapped onto itself by
    a reflection of the ring."""
    return [0.6, 0.45, 0.3, 0, 0, 0], [0.0, 90.0, 180.0, 0, 0, 0]


def test_index_modulo_the_cyclic_group():
    X = state(B1, *chiral())
    idx_c = StateIndex(B1, group=SymmetryGroup.cyclic(N))
    idx_d = StateIndex(B1)  # D_6 × sign
    for idx in (idx_c, idx_d):
        idx.add(3, row(X)[None])
    for k in range(N):
        for sign in (1.0, -1.0):
            Y = symmetry_images(B1, X, k=k, sign=sign, phase=0.4 + k)
            for idx in (idx_c, idx_d):
                bid, d = idx.distance(row(Y))
                assert bid == 3 and d < 1e-6
            R = symmetry_images(B1, X, k=k, reflect=True, sign=sign, phase=0.4 + k)
            assert idx_d.distance(row(R)) == (3, pytest.approx(0.0, abs=1e-6))
            # C_6 holds no reflection: the mirror image lies a distance of order the amplitudes away
            bid, d = idx_c.distance(row(R))
            assert d > 0.1
            assert idx_c.find(row(R), tol=0.015) is None


def test_index_without_the_sign_flip():
    # with a second harmonic, x → −x is not a time shift: found modulo D_6 × sign, not modulo D_6 alone
    a, p = chiral()
    X = state(B12, a, p, second=0.2)
    with_sign, without = StateIndex(B12), StateIndex(B12, group=SymmetryGroup.dihedral(N, sign_flip=False))
    for idx in (with_sign, without):
        idx.add(0, row(X)[None])
    shifted = symmetry_images(B12, X, k=2, phase=np.pi)  # half a period later: always a symmetry
    minus = symmetry_images(B12, X, k=2, sign=-1.0)
    for idx in (with_sign, without):
        assert idx.distance(row(shifted)) == (0, pytest.approx(0.0, abs=1e-6))
    assert with_sign.distance(row(minus)) == (0, pytest.approx(0.0, abs=1e-6))
    # the distance modulo D_6 × S¹ of −X from X: the second harmonic reversed, |2 z2| per mass, time-averaged
    z2 = 0.2 * np.asarray(a)
    expect = np.sqrt(0.5 * np.sum((2 * z2) ** 2))
    assert without.distance(row(minus))[1] == pytest.approx(expect, rel=1e-9)
    with pytest.raises(ValueError, match="group"):
        StateIndex(B1, group=SymmetryGroup.dihedral(4))
