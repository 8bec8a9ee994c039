r"""The symmetry group of a chain of identical oscillators, as the isola tracer uses it.

A :class:`SymmetryGroup` acts on the coefficient vectors of an ``n``-mass chain by

- a **permutation of the masses** ``p`` (index arrays, ``new[:, j] = old[:, p[j]]``): the rotations of a ring
  (cyclic group C_n), its rotations and reflections (dihedral group D_n), or any other set closed under
  composition that maps the equations of motion onto themselves;
- the **sign flip** x → −x, when every force is odd (``sign_flip=True``);
- the **time shift** (S¹, harmonic h rotated by hφ), always: the tracer works on autonomous models, where it is a
  symmetry whatever the chain.

Two states are the same modulo the group when one element maps one onto the other up to a time shift; the tracer
(:func:`hbjax.studies.trace_isolas`) and its helpers (``symmetric_distance``, ``on_branch``, ``orbit_size``,
``canonical_pattern``) take the group as an argument and default to D_n × {±1} of the model's n masses (the ring of
:func:`hbjax.models.ring`). The group is validated once (every permutation is one of ``range(n)``, the set holds the
identity and is closed under composition), so a wrong table fails with a message instead of miscounting branches.

References: M. Golubitsky, I. Stewart & D. Schaeffer, *Singularities and Groups in Bifurcation Theory II*
(Springer 1988), ch. XVIII (D_n × S¹-equivariant Hopf bifurcation).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["SymmetryGroup"]

_FLIP = str.maketrans("+-ij", "-+ji")


@dataclass(frozen=True)
class SymmetryGroup:
    """Mass permutations × optional sign flip (× the time shift, implied) of an ``n``-mass chain.

    **Fields:** ``n`` (masses), ``permutations`` (tuples of length n, sorted, the identity among them),
    ``sign_flip`` (x → −x is a symmetry), ``name`` (for messages and the catalogue file).
    Build one with :meth:`dihedral`, :meth:`cyclic`, :meth:`trivial` or from explicit permutations."""

    n: int
    permutations: tuple
    sign_flip: bool = True
    name: str = ""

    def __post_init__(self):
        if not isinstance(self.n, (int, np.integer)) or self.n < 1:
            raise ValueError(f"n: must be an integer >= 1, got {self.n!r}")
        perms = sorted({tuple(int(i) for i in p) for p in self.permutations})
        ident = tuple(range(self.n))
        for p in perms:
            if sorted(p) != list(ident):
                raise ValueError(f"permutations: {p} is not a permutation of range({self.n})")
        if ident not in perms:
            raise ValueError("permutations: the identity must be one of them")
        have = set(perms)
        for p in perms:
            for q in perms:
                if tuple(p[i] for i in q) not in have:
                    raise ValueError(f"permutations: not closed under composition ({p} after {q} is missing)")
        object.__setattr__(self, "n", int(self.n))
        object.__setattr__(self, "permutations", tuple(perms))
        object.__setattr__(self, "sign_flip", bool(self.sign_flip))

    @classmethod
    def dihedral(cls, n: int, *, sign_flip: bool = True) -> "SymmetryGroup":
        """D_n: the n rotations and n reflections of a ring of n masses (2n elements; fewer for n ≤ 2)."""
        base = np.arange(n)
        perms = [np.roll(base, k) for k in range(n)] + [np.roll(base[::-1], k) for k in range(n)]
        return cls(n, tuple(tuple(p) for p in perms), sign_flip, f"D{n}")

    @classmethod
    def cyclic(cls, n: int, *, sign_flip: bool = True) -> "SymmetryGroup":
        """C_n: the n rotations of a ring of n masses (a chiral ring, e.g. with a direction of travel)."""
        base = np.arange(n)
        return cls(n, tuple(tuple(np.roll(base, k)) for k in range(n)), sign_flip, f"C{n}")

    @classmethod
    def trivial(cls, n: int, *, sign_flip: bool = False) -> "SymmetryGroup":
        """The identity only (and the sign flip if asked): every state is its own class up to a time shift."""
        return cls(n, (tuple(range(n)),), sign_flip, "1")

    @property
    def signs(self) -> tuple:
        """The sign factors: ``(1.0, -1.0)`` with the sign flip, ``(1.0,)`` without."""
        return (1.0, -1.0) if self.sign_flip else (1.0,)

    @property
    def order(self) -> int:
        """Number of elements, the time shift left out: permutations × signs."""
        return len(self.permutations) * len(self.signs)

    def perms(self) -> list[np.ndarray]:
        """The permutations as index arrays, in sorted order."""
        return [np.array(p) for p in self.permutations]

    def elements(self) -> list[tuple[np.ndarray, float]]:
        """``(permutation, sign)`` pairs, permutation-major (the order the tracer's ties are broken in)."""
        return [(p, s) for p in self.perms() for s in self.signs]

    def check(self, n_dof: int, what: str = "group") -> "SymmetryGroup":
        """This group, after checking that it acts on ``n_dof`` masses (else ValueError naming ``what``)."""
        if self.n != n_dof:
            raise ValueError(f"{what}: acts on {self.n} masses, the model has {n_dof}")
        return self

    def canonical_pattern(self, pattern: str) -> str:
        """The representative (smallest string) of a localisation pattern (one character per mass, see
        :func:`hbjax.studies.isolas.localisation_pattern`) over the group: its permutations and, with the sign
        flip, + ↔ − and i ↔ j."""
        if len(pattern) != self.n:
            raise ValueError(f"pattern: {pattern!r} must have {self.n} characters")
        words = (pattern, pattern.translate(_FLIP)) if self.sign_flip else (pattern,)
        return min("".join(w[i] for i in p) for w in words for p in self.permutations)

    def record(self) -> dict:
        """A JSON-able description (what :meth:`from_record` reads back)."""
        return {"name": self.name, "n": self.n, "sign_flip": self.sign_flip,
                "permutations": [list(p) for p in self.permutations]}

    @classmethod
    def from_record(cls, rec: dict) -> "SymmetryGroup":
        return cls(int(rec["n"]), tuple(tuple(p) for p in rec["permutations"]), bool(rec["sign_flip"]),
                   str(rec.get("name", "")))
