r"""Localisation patterns of ring states, the single-cluster classifier and canonical symmetry keys (chapter 9).

A state of the n-mass ring is a coefficient vector X on a :class:`hbjax.fourier.HarmonicBasis`. Its **pattern**
is one symbol per mass:

* mass i **vibrates** when its dimensionless energy ũ_i = x_max,i² / max_j x_max,j² (eq. 9.14,
  :func:`hbjax.studies.isolas.energy_shares`) exceeds ``vib_frac`` (default :data:`VIB_FRAC` = 0.05, the
  threshold of the isola tracer's patterns); otherwise its symbol is ``0``;
* a vibrating mass's symbol is the quarter-period sector of its first-harmonic phase φ_i relative to the
  ring's phase axis θ = ½ arg Σ_j z_j² (z_j the first-harmonic phasors; for in-phase / anti-phase states the
  common axis): ``+`` (|φ_i − θ| < 45°), ``i`` (leading by 45°–135°), ``-`` (anti-phase), ``j`` (lagging).

The symbols are relative phases: the time shift leaves them as they are, except that the axis θ is defined modulo
π, so a time shift (the half period, or any that moves ½ arg Σ z² across its branch cut) may read every symbol
flipped (``+``/``-`` and ``i``/``j`` swapped) — as the sign flip x → −x does. The mass permutations of a
:class:`hbjax.studies.isolas.SymmetryGroup` (``group``; default D_n, the ring's rotations and reflections; any
group of a cyclic chain: C_n, D_n, the trivial one, with or without the sign flip) permute the symbols. The
**canonical key** of a state is the lexicographically least image of its pattern under the group's permutations ×
the symbol flip (:func:`canonical_key`): equal for states related by any element of the group × time shift,
different for patterns in different orbits; ``key_hash`` is a short hash of it.

A state is **single-cluster** (:func:`classify`, the rule of the snaking catalogue, issue 33) when its vibrating
masses form one contiguous arc of the ring (or the whole ring) and every two adjacent vibrating masses are in
phase or in anti-phase: |cos Δφ| > cos(``phase_tol``), ``phase_tol`` = 45° (:data:`PHASE_TOL_DEG`) — i.e. the
arc holds only ``+`` and ``-`` symbols. These are the patterns of Figs 9.5, 9.8 and 9.10–9.12.

:class:`StateIndex` replaces the pairwise polyline test of the tracer (every sample against every branch under
every one of the 4n group elements): each stored point is filed under its canonical key, mapped by the group
element that canonicalises its pattern; a query is compared, under the few elements that canonicalise its own
pattern (the pattern's stabiliser, times the group's signs), with the stored points of the same key only, the time shift aligned exactly
on the first harmonic. Masses near the energy threshold or a phase-sector boundary also look up the keys of
their other reading, so a point whose neighbours were filed under an adjacent key is still found.

References: A. Papangelo et al., *Snaking bifurcations in a self-excited oscillator chain with cyclic symmetry*,
CNSNS 44 (2017) 108–119 (the patterns); M. Golubitsky, I. Stewart & D. Schaeffer, *Singularities and Groups in
Bifurcation Theory II* (Springer 1988), the D_n × S¹ action.
"""

from __future__ import annotations

import functools
import hashlib
import itertools
from dataclasses import dataclass

import numpy as np

from ...fourier import HarmonicBasis
from ...studies.isolas import SymmetryGroup, aligned_sq_dist, complex_amplitudes, energy_shares

__all__ = ["VIB_FRAC", "PHASE_TOL_DEG", "IN_ANTI", "QUARTER", "Pattern", "pattern_symbols", "classify", "canonical_key", "key_hash",
           "canonicalising_elements", "classify_rows", "StateIndex"]

#: a mass vibrates when its energy share ũ_i (eq. 9.14) exceeds this fraction of the largest
VIB_FRAC = 0.05
#: adjacent vibrating masses are in phase / anti-phase when their first-harmonic phases differ by less than this
#: angle from 0 / 180 degrees
PHASE_TOL_DEG = 45.0
#: the relative phases of adjacent vibrating masses that the issue's rule admits (degrees): in phase, anti-phase
IN_ANTI = (0.0, 180.0)
#: the variant for one-harmonic states, whose neighbours lock a quarter period apart (``phase_tol_deg`` 22.5)
QUARTER = (0.0, 90.0, 180.0, 270.0)

_FLIP = str.maketrans("+-ij", "-+ji")


def _group(n: int, group):
    """``group`` (a :class:`hbjax.studies.isolas.SymmetryGroup`) checked on ``n`` masses; ``None``: the ring's
    D_n × sign."""
    if group is None:
        return _dihedral(n)
    if not isinstance(group, SymmetryGroup):
        raise ValueError(f"group: must be a hbjax.studies.isolas.SymmetryGroup (or None for D_n × sign), got {group!r}")
    return group.check(n, "group")


@functools.lru_cache(maxsize=64)
def _dihedral(n: int) -> SymmetryGroup:
    return SymmetryGroup.dihedral(n)


def _images(pattern: str, group: SymmetryGroup):
    """(image, permutation, flipped) for every mass permutation of ``group`` and both readings of the phase axis:
    image[j] = pattern[perm[j]], flipped: + ↔ −, i ↔ j. The flip is always there, with or without the group's
    sign flip: the symbols are read against an axis defined modulo π, and the half-period time shift (in every
    autonomous model's group) turns the first harmonic round by π."""
    words = ((pattern, False), (pattern.translate(_FLIP), True))
    return [("".join(w[i] for i in p), p, f) for w, f in words for p in group.permutations]


def _state_parts(basis: HarmonicBasis, X):
    """Energy shares ũ and first-harmonic phasors z1 of one state X (n_coef,) or of rows (n_points, n_coef)."""
    X = np.asarray(X, dtype=float)
    u = energy_shares(basis, X)
    z1 = complex_amplitudes(basis, X[None] if X.ndim == 1 else X)[0][:, 0]
    return u, (z1[0] if X.ndim == 1 else z1)


def _symbols(u, z1, vib_frac):
    # the phase axis: θ = ½ arg Σ z_i² (the direction of the largest Σ |z_i|² cos²(φ_i − θ)); defined modulo π,
    # i.e. modulo the sign flip; it is the common axis of in-phase / anti-phase states and does not depend on
    # which of two nearly equal masses is the largest
    s2 = np.sum(z1 * z1)
    ref = np.exp(0.5j * np.angle(s2)) if abs(s2) > 1e-12 * np.sum(np.abs(z1) ** 2) else z1[int(np.argmax(u))]
    ang = np.angle(z1 * np.conj(ref))
    sector = np.round(ang / (np.pi / 2)).astype(int) % 4
    return "".join("0" if ui <= vib_frac else "+i-j"[s] for ui, s in zip(u, sector)), ang


def pattern_symbols(basis: HarmonicBasis, X, vib_frac: float = VIB_FRAC) -> str:
    """The pattern string of one state X (module docstring): ``0``, ``+``, ``i``, ``-``, ``j`` per mass."""
    u, z1 = _state_parts(basis, X)
    return _symbols(u, z1, vib_frac)[0]


@functools.lru_cache(maxsize=1 << 16)
def _canonical(pattern: str, group: SymmetryGroup):
    """(least image, the permutations mapping ``pattern`` onto it, each once, in the group's order); cached:
    a branch's points repeat a few patterns."""
    imgs = _images(pattern, group)
    key = min(i for i, _, _ in imgs)
    perms = []
    for i, p, _ in imgs:
        if i == key and p not in perms:
            perms.append(p)
    return key, tuple(perms)


def canonical_key(pattern: str, group: SymmetryGroup | None = None) -> str:
    """The least image of ``pattern`` under ``group``'s mass permutations × the symbol flip (+ ↔ −, i ↔ j;
    module docstring). ``group``: a :class:`hbjax.studies.isolas.SymmetryGroup` on ``len(pattern)`` masses
    (default ``None``: D_n, the ring's rotations and reflections)."""
    return _canonical(pattern, _group(len(pattern), group))[0]


def canonicalising_elements(pattern: str, group: SymmetryGroup | None = None):
    """(canonical key, the mass permutations of ``group`` that map ``pattern`` onto it, with or without the
    symbol flip; each once, in the group's order)."""
    key, perms = _canonical(pattern, _group(len(pattern), group))
    return key, list(perms)


def key_hash(key: str) -> str:
    """A 12-hex-digit hash of a canonical key (for file names and tables)."""
    return hashlib.sha1(key.encode()).hexdigest()[:12]


@dataclass(frozen=True)
class Pattern:
    """The classification of one state: ``symbols`` (per mass), ``key`` (:func:`canonical_key`), ``n_vibrating``,
    ``single_cluster`` (one contiguous arc, neighbours in phase or anti-phase), ``why`` (when it is not)."""

    symbols: str
    key: str
    n_vibrating: int
    single_cluster: bool
    why: str = ""

    @property
    def hash(self) -> str:
        return key_hash(self.key)


def _arc(vib: np.ndarray):
    """Start and length of the single cyclic run of True in ``vib`` (None when there is not exactly one)."""
    n = vib.size
    if vib.all():
        return 0, n
    starts = [i for i in range(n) if vib[i] and not vib[i - 1]]
    if len(starts) != 1:
        return None
    s = starts[0]
    k = 0
    while vib[(s + k) % n]:
        k += 1
    return s, k


def classify(basis: HarmonicBasis, X, vib_frac: float = VIB_FRAC, phase_tol_deg: float = PHASE_TOL_DEG,
             phases=IN_ANTI, group: SymmetryGroup | None = None) -> Pattern:
    """The pattern of state X and whether it is single-cluster localised (module docstring).

    ``vib_frac`` ∈ (0, 1): energy share above which a mass vibrates; ``phases``: the admitted relative phases of
    adjacent vibrating masses in degrees (default :data:`IN_ANTI`, in phase or anti-phase; :data:`QUARTER` adds
    ±90°); ``phase_tol_deg`` ∈ (0, 90): the tolerance on them; ``group``: the symmetry group of the key
    (:func:`canonical_key`, default D_n × sign). The arc is read on the ring (mass n next to mass 1)."""
    return classify_rows(basis, np.asarray(X, float)[None], vib_frac, phase_tol_deg, phases, group)[0]


def classify_rows(basis: HarmonicBasis, Xs, vib_frac: float = VIB_FRAC, phase_tol_deg: float = PHASE_TOL_DEG,
                  phases=IN_ANTI, group: SymmetryGroup | None = None) -> list:
    """:func:`classify` of every row of ``Xs`` (n_points, n_coef), the energies and phasors computed at once."""
    if not 0.0 < vib_frac < 1.0:
        raise ValueError(f"vib_frac: must lie in (0, 1), got {vib_frac!r}")
    if not 0.0 < phase_tol_deg < 90.0:
        raise ValueError(f"phase_tol_deg: must lie in (0, 90) degrees, got {phase_tol_deg!r}")
    allowed = np.deg2rad(np.asarray(phases, float))
    if allowed.size == 0:
        raise ValueError("phases: give at least one admitted relative phase (degrees)")
    Xs = np.atleast_2d(np.asarray(Xs, float))
    group = _group(basis.n_dof, group)
    U, Z1 = _state_parts(basis, Xs)
    return [_pattern(u, z1, vib_frac, phase_tol_deg, phases, allowed, group) for u, z1 in zip(U, Z1)]


def _pattern(u, z1, vib_frac, phase_tol_deg, phases, allowed, group) -> Pattern:
    sym, _ = _symbols(u, z1, vib_frac)
    vib = u > vib_frac
    nv = int(vib.sum())
    key = _canonical(sym, group)[0]
    arc = _arc(vib)
    if arc is None:
        return Pattern(sym, key, nv, False, "vibrating masses in more than one arc")
    s, k = arc
    n = vib.size
    pairs = [((s + j) % n, (s + j + 1) % n) for j in range(k - 1 if k < n else n)]
    tol = np.deg2rad(phase_tol_deg)
    for a, b in pairs:
        dphi = float(np.angle(z1[b] * np.conj(z1[a])))
        off = np.abs(np.angle(np.exp(1j * (dphi - allowed))))
        if off.min() >= tol:
            return Pattern(sym, key, nv, False, f"masses {a + 1}, {b + 1} at Δφ = {np.degrees(dphi):+.1f}°, not "
                                                f"within {phase_tol_deg:g}° of {', '.join(f'{x:g}' for x in phases)}°")
    return Pattern(sym, key, nv, True)


def _readings(u, ang, vib_frac, band=2.0, sector_deg=10.0, cap=16):
    """Pattern strings of the state and of its ambiguous readings: masses with ũ within a factor ``band`` of the
    threshold read either way, phases within ``sector_deg`` of a sector boundary read as either sector."""
    ref_sector = np.round(ang / (np.pi / 2)).astype(int) % 4
    choices = []
    for ui, a, s in zip(u, ang, ref_sector):
        opts = {"0"} if ui <= vib_frac else {"+i-j"[s]}
        if vib_frac / band < ui <= vib_frac * band:
            opts |= {"0", "+i-j"[s]}
        if ui > vib_frac / band:
            frac = a / (np.pi / 2) - np.round(a / (np.pi / 2))
            if abs(abs(frac) - 0.5) < sector_deg / 90.0:
                other = (s + (1 if frac > 0 else -1)) % 4
                opts |= {"+i-j"[other]}
        choices.append(sorted(opts))
    out = []
    for combo in itertools.product(*choices):
        out.append("".join(combo))
        if len(out) >= cap:
            break
    return out


class StateIndex:
    """Points of branches filed by canonical key, for "does this state lie on a stored branch?" (module docstring).

    ``add(branch_id, Y)`` files the rows of Y = [X, ω, λ]; ``find(y, tol)`` returns the id of a branch with a
    stored point within ``tol`` of y (time-averaged L2 norm of X modulo the group, plus |Δλ|), else None.
    ``group``: a :class:`hbjax.studies.isolas.SymmetryGroup` on the basis's masses (default ``None``: D_n × sign ×
    time shift, the ring's); the time shift is always in it (autonomous models), the sign flip x → −x when the
    group has it.
    """

    def __init__(self, basis: HarmonicBasis, vib_frac: float = VIB_FRAC, group: SymmetryGroup | None = None):
        self.basis = basis
        self.vib_frac = float(vib_frac)
        self.group = _group(basis.n_dof, group)
        self._buckets: dict[str, list] = {}
        self._stacked: dict[str, tuple] = {}
        self.n_points = 0

    def _map(self, X, perm):
        Xm = np.asarray(X, float).reshape(self.basis.n_rows, self.basis.n_dof)[:, list(perm)]
        return Xm.reshape(-1)

    def add(self, branch_id: int, Y) -> None:
        Y = np.atleast_2d(np.asarray(Y, float))
        U, Z1 = _state_parts(self.basis, Y[:, :-2])
        for y, u, z1 in zip(Y, U, Z1):
            sym, _ = _symbols(u, z1, self.vib_frac)
            key, perms = canonicalising_elements(sym, self.group)
            self._buckets.setdefault(key, []).append((int(branch_id), self._map(y[:-2], perms[0]), float(y[-1])))
            self._stacked.pop(key, None)
            self.n_points += 1

    def _bucket(self, key):
        if key not in self._stacked:
            rows = self._buckets.get(key, [])
            self._stacked[key] = (np.array([r[0] for r in rows], int), np.array([r[1] for r in rows]),
                                  np.array([r[2] for r in rows]))
        return self._stacked[key]

    def distance(self, y, exclude=()):
        """(branch id, distance) of the nearest stored point to y modulo the group (None, inf when none)."""
        y = np.asarray(y, float)
        X, lam = y[:-2], float(y[-1])
        u, z1 = _state_parts(self.basis, X)
        _, ang = _symbols(u, z1, self.vib_frac)
        best = (None, np.inf)
        seen = set()
        for reading in _readings(u, ang, self.vib_frac):
            key, perms = canonicalising_elements(reading, self.group)
            if key in seen or key not in self._buckets:
                continue
            seen.add(key)
            ids, P, L = self._bucket(key)
            keep = ~np.isin(ids, list(exclude)) if exclude else np.ones(ids.size, bool)
            if not keep.any():
                continue
            # stored points are filed by permutation only; the symbol flip is the half-period time shift, which
            # the alignment covers, or the group's sign flip x → −x (both signs tried)
            imgs = np.array([sg * self._map(X, p) for p in perms for sg in self.group.signs])
            d2, _ = aligned_sq_dist(self.basis, imgs, P[keep])
            d = np.sqrt(d2 + (lam - L[keep])[None, :] ** 2)
            j = np.unravel_index(int(np.argmin(d)), d.shape)
            if d[j] < best[1]:
                best = (int(ids[keep][j[1]]), float(d[j]))
        return best

    def find(self, y, tol: float, exclude=()):
        bid, d = self.distance(y, exclude)
        return bid if d < tol else None
