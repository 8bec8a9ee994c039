r"""Scripted tracing of isolas and connecting branches of cyclic chains (chapter 9, Figs 9.5–9.12).

``hb.studies.trace_isolas(model, seeds, param="xi1", bounds=(-0.4, 0.6))``:

1. **correct** every seed (an :class:`hbjax.Solution`, or ``(X, ω)``) by Newton at the model's
   parameter value; drop non-converged and resting ones;
2. **continue** each new seed in both directions (pseudo-arclength; the seeds of one round advance
   together in one vmapped compiled call, :func:`hbjax.continuation` with a list of starts) until
   the branch closes on itself, leaves ``bounds`` or fails; a seed that already lies on a traced
   branch (modulo symmetry) is skipped;
3. **stability** (Hill's method, :func:`hbjax.stability`) and located branch points;
   with ``switch=True`` the crossing branch at every located branch point is followed
   (:func:`hbjax._continuation._switch.switch_start`, both sides; the new branches traced ``batch`` at a time by
   :func:`hbjax._continuation._switch.trace_switches`) and treated like a new branch;
   *How far the stability of a harmonics-(1, 3) catalogue goes* (measured on the 12-ring against the converged
   orbit, odd harmonics ≤ 15, where Hill's method and :class:`hbjax.Monodromy` agree to 1e-5): on the 2-mass
   alternating state at ξ1 = 0.1, |μ|max = 0.98383 by Hill (1, 3) against 0.98331 converged, while the exact
   linearisation of the (1, 3) orbit (:class:`hbjax.Monodromy`, or Hill on harmonics 0..15; equal to 1e-5) gives
   1.09096: the (1, 3) orbit itself is off (ω by −5.5e-3) and Hill's truncation happens to compensate. On the
   7-mass alternating branch at ξ1 = −0.181 the converged orbit has |μ|max = 3.595; Hill (1, 3) there selects
   spurious, strongly damped exponents (|μ|max 1e-5, or 1.017 without the odd/even split: the spectral-centroid
   criterion is ambiguous at that truncation) and the (1, 3) linearisation gives 3.624. A (1, 3) catalogue's
   stability is an approximation, to be trusted where the time-integration check (:func:`ring_snaking`) agrees.
4. **deduplicate modulo the symmetry group** of the ring: the dihedral group D_n of rotations and
   reflections of the n masses, the time shift (S¹, acting on harmonic h by the angle hφ) and the
   sign flip x → −x (the forces are odd). Two branches are the same when every sampled point of
   one, mapped by one group element and phase-aligned, lies on the other (distance to its
   polyline in the [X, λ] space below ``match_tol``); checked both ways when a branch is added (an
   earlier branch lying on the new one is a piece of it: ``subsumed_by``), with exact necessary
   conditions first (λ and U_max ranges, a distance bound from the sorted first-harmonic amplitudes);
5. **classify** every point by its localisation pattern: mass i vibrates when its normalised energy
   ``u_i = r_i²/max r²`` (eq. 9.14, ``r_i`` the first-harmonic amplitude) exceeds ``vib_tol``;
   its phase sign relative to the strongest mass is ``+``/``-`` (``0`` at rest); the pattern string
   is canonicalised over D_n × sign. A branch records its patterns, the range of vibrating-mass
   counts and its stability segments.

Output (``out=DIR``): ``DIR/catalogue.json`` (per branch: id, origin, status, closure, λ and
``U_max`` ranges, patterns, stability segments, duplicate-of; the switch log) and ``DIR/branch_XXXX.npz``
(points ``y = [X, ω, λ]``, ``U_max``, ``stable``, and the located branch points ``bp_y`` with the branch's
tangent there ``bp_t``), rewritten after every branch, so an interrupted run loses nothing; a rerun with
the same ``out`` loads the finished work, resumes at the first unfinished seed and re-queues every side of
a located branch point that the switch log lacks (for catalogues without ``bp_y``/``bp_t``, e.g. thinned
ones written before they were stored, the branch point is recomputed from the stored points around it). ``U_max = ½ Σ_i x_max,i²`` (= ½ Σ (a_i² + b_i²) with one harmonic, Fig. 9.5).

References: A. Papangelo et al., *Snaking bifurcations in a self-excited oscillator chain with
cyclic symmetry*, CNSNS 44 (2017) 108–119; E. Knobloch, *Spatial localization in dissipative
systems*, Annu. Rev. Condens. Matter Phys. 6 (2015) 325–359; J. Burke & E. Knobloch, *Homoclinic
snaking: structure and stability*, Chaos 17 (2007) 037102; A. V. Yulin & A. R. Champneys,
*Discrete snaking*, SIAM J. Appl. Dyn. Syst. 9 (2010) 391–431; M. Golubitsky, I. Stewart &
D. Schaeffer, *Singularities and Groups in Bifurcation Theory II* (Springer 1988) for the
D_n × S¹ equivariance.
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ... import _validate
from ..._problem import problem_for
from ..._residual import make_basis
from ..._results import RESULTS
from ..._solve import Solution, solve
from ...fourier import HarmonicBasis
from ...model import Model
from ._group import SymmetryGroup

__all__ = ["trace_isolas", "SymmetryGroup", "anticontinuum_seeds", "kicked_initial_conditions", "Catalogue", "CatalogueBranch",
           "symmetry_images", "symmetric_distance", "symmetric_period", "localisation_pattern", "canonical_pattern",
           "u_max", "x_max", "energy_shares", "orbit_size", "recount_unique", "phase_windings", "is_phase_loop"]


# -- symmetry ------------------------------------------------------------------------------------
def _the_group(group: SymmetryGroup | None, basis: HarmonicBasis) -> SymmetryGroup:
    """``group`` checked against the basis's masses; ``None``: the ring's D_n × {±1}."""
    if group is None:
        return SymmetryGroup.dihedral(basis.n_dof)
    if not isinstance(group, SymmetryGroup):
        raise ValueError(f"group: must be a hbjax.studies.isolas.SymmetryGroup (or None for D_n), got {group!r}")
    return group.check(basis.n_dof)


def _complex(basis: HarmonicBasis, X):
    """Complex harmonic amplitudes z_h = c_h − i s_h (..., n_h, n) and the constant row (..., n)."""
    Xm = np.asarray(X).reshape(X.shape[:-1] + (basis.n_rows, basis.n_dof))
    hs = [h for h in basis.harmonics if h > 0]
    z = np.stack([Xm[..., basis.cos_row(h), :] - 1j * Xm[..., basis.sin_row(h), :] for h in hs], axis=-2)
    c0 = Xm[..., basis.cos_row(0), :] if 0 in basis.harmonics else np.zeros(Xm.shape[:-2] + (basis.n_dof,))
    return z, np.array(hs), c0


def symmetry_images(basis: HarmonicBasis, X, *, k: int = 1, reflect: bool = False, sign: float = 1.0, phase=0.0):
    """Image of a coefficient vector X under (rotation by k masses, optional reflection, sign, time shift φ).

    The time shift advances the motion by φ/ω: harmonic h is rotated by hφ. Any image of a solution of
    the ring is a solution (``tests/test_ring.py`` checks the residual).
    """
    n = basis.n_dof
    base = np.arange(n)
    p = np.roll(base[::-1] if reflect else base, k)
    Xm = np.asarray(X, dtype=float).reshape(basis.n_rows, n)[:, p] * sign
    out = Xm.copy()
    for h in basis.harmonics:
        if h == 0:
            continue
        c, s = basis.cos_row(h), basis.sin_row(h)
        ca, sa = np.cos(h * phase), np.sin(h * phase)
        out[c] = ca * Xm[c] + sa * Xm[s]
        out[s] = -sa * Xm[c] + ca * Xm[s]
    return out.reshape(-1)


def _aligned_sq_dist(basis, A, B):
    """Squared distance between coefficient sets A (S, nc) and B (P, nc), minimised (approximately: by the
    first harmonic's optimal angle) over the time shift: (S, P)."""
    zA, hs, cA = _complex(basis, A)
    zB, _, cB = _complex(basis, B)
    inner = np.einsum("si,pi->sp", zA[:, 0, :], np.conj(zB[:, 0, :]))  # <z1_A, z1_B>
    phi = -np.angle(inner)  # rotate A by e^{iφ} onto B
    d2 = np.sum(np.abs(cA) ** 2, -1)[:, None] + np.sum(np.abs(cB) ** 2, -1)[None, :] - 2 * cA @ cB.T
    for j, h in enumerate(hs):
        cross = np.einsum("si,pi->sp", zA[:, j, :], np.conj(zB[:, j, :])) * np.exp(1j * h * phi)
        d2 = d2 + 0.5 * (np.sum(np.abs(zA[:, j]) ** 2, -1)[:, None] + np.sum(np.abs(zB[:, j]) ** 2, -1)[None, :]
                         - 2 * cross.real)
    return np.maximum(d2, 0.0), phi


def _mapped(basis, X, perm, sign):
    Xm = np.asarray(X).reshape(X.shape[:-1] + (basis.n_rows, basis.n_dof))
    return (sign * Xm[..., perm]).reshape(X.shape)


def symmetric_distance(basis: HarmonicBasis, a, b, group: SymmetryGroup | None = None):
    """min over ``group`` × S¹ (default D_n × {±1} × S¹) of the L2 distance (time-averaged, ½(c²+s²) per harmonic)
    between X_a and X_b."""
    a = np.atleast_2d(a)
    b = np.atleast_2d(b)
    best = np.inf
    for perm, sign in _the_group(group, basis).elements():
        d2, _ = _aligned_sq_dist(basis, _mapped(basis, a, perm, sign), b)
        best = min(best, float(np.sqrt(d2.min())))
    return best


def symmetric_period(basis: HarmonicBasis, branch, tol: float = 0.5, group: SymmetryGroup | None = None) -> int | None:
    """The number of stored points after which ``branch`` comes back onto a symmetric image of itself, or None.

    A branch that the tracer reports open (it stopped at ``max_points``) may be an isola closed modulo the ring's
    symmetry: it reaches g·X_0 (g in ``group`` × time shift, default D_n × {±1}, :func:`symmetric_distance`) at the same parameter
    and retraces the same curve from there, forward or backward (in the (λ, U_max) plane points 0…j then draw the
    whole branch). Returned: the first j in 3…n-3 with |λ_j - λ_0| < ``tol`` × (median |Δλ|) and d(X_k, X_{j±k}) <
    ``tol`` × (median spacing of consecutive points) for k = 0, 1, 2 (one sign for all k); j ≤ n - 3 rules out a
    branch whose two ends are images of each other (a symmetric branch between two bounds)."""
    X, lam = np.asarray(branch.X), np.asarray(branch.param)
    n = len(X)
    if n < 6:
        return None
    group = _the_group(group, basis)
    dist = lambda a, b: symmetric_distance(basis, a, b, group)  # noqa: E731
    spacing = float(np.median([dist(X[j], X[j + 1]) for j in range(0, n - 1, max(1, n // 20))]))
    dlam = float(np.median(np.abs(np.diff(lam))))
    for j in range(3, n - 2):
        if abs(lam[j] - lam[0]) < tol * dlam and dist(X[0], X[j]) < tol * spacing and any(
                all(dist(X[k], X[j + s * k]) < tol * spacing for k in (1, 2)) for s in (1, -1)):
            return j
    return None


def on_branch(basis, samples, lam_s, Y_X, Y_lam, tol, lam_weight=1.0, elements=None, group=None):
    """(match, element, distance): whether every sample lies on the polyline (Y_X, Y_lam) for one group element.

    Nearest-point distances for every element of ``group`` (a :class:`SymmetryGroup`, default D_n × {±1}; time
    shift aligned; ``elements``: only these ``(perm, sign)`` pairs), then, for the best element, the distance to the two segments around each nearest point.
    A group-invariant lower bound rejects far samples first (then the identity element and the bound are returned).
    """
    samples = np.asarray(samples)
    # a necessary condition first, on invariants of any permutation group (masses' first-harmonic amplitudes, sorted):
    # ½‖Δ sorted|z1|‖² + w·Δλ² ≤ ½‖Δz1‖² + w·Δλ² ≤ d², so a sample farther than 4·tol from every vertex by it
    # fails the test below as well
    amp = lambda X: np.sort(np.abs(_complex(basis, np.asarray(X))[0][..., 0, :]), axis=-1)  # noqa: E731
    lower = 0.5 * np.sum((amp(samples)[:, None, :] - amp(Y_X)[None, :, :]) ** 2, axis=-1) \
        + lam_weight * (np.asarray(lam_s)[:, None] - np.asarray(Y_lam)[None, :]) ** 2
    bound = float(np.sqrt(lower.min(axis=1).max()))
    if bound > 4 * tol:
        return False, (list(range(basis.n_dof)), 1.0), bound
    if elements is None:
        elements = _the_group(group, basis).elements()
    n_s = samples.shape[0]
    # all elements in one distance evaluation: (E·S, P)
    mapped_all = np.stack([_mapped(basis, samples, perm, sign) for perm, sign in elements])
    d2, _ = _aligned_sq_dist(basis, mapped_all.reshape(-1, samples.shape[1]), Y_X)
    d2 = d2.reshape(len(elements), n_s, -1) + lam_weight * (lam_s[None, :, None] - Y_lam[None, None, :]) ** 2
    i_all = np.argmin(d2, axis=2)
    worst_all = np.sqrt(np.take_along_axis(d2, i_all[..., None], axis=2)[..., 0].max(axis=1))
    e = int(np.argmin(worst_all))  # the first best element, as a loop with strict < would keep
    (perm, sign), mapped, i, worst = elements[e], mapped_all[e], i_all[e], float(worst_all[e])
    if worst > 4 * tol:
        return False, (perm.tolist(), sign), worst
    dmin = np.sqrt(np.array([min(
        [_seg_dist(basis, mapped[q], lam_s[q], Y_X[i[q]], Y_lam[i[q]], Y_X[j], Y_lam[j], lam_weight)
         for j in (i[q] - 1, i[q] + 1) if 0 <= j < len(Y_lam)] + [np.inf]) ** 2 for q in range(len(i))]))
    d_near = np.sqrt(np.array([float(_aligned_sq_dist(basis, mapped[q:q + 1], Y_X[i[q]:i[q] + 1])[0][0, 0])
                               + lam_weight * (lam_s[q] - Y_lam[i[q]]) ** 2 for q in range(len(i))]))
    worst = float(np.minimum(dmin, d_near).max())
    return worst < tol, (perm.tolist(), sign), worst


def _seg_dist(basis, x, lam, xa, la, xb, lb, w):
    _, phi = _aligned_sq_dist(basis, x[None], xa[None])
    xr = _rotate(basis, x, float(phi[0, 0]))
    p = np.concatenate([xr, [np.sqrt(w) * lam]])
    a = np.concatenate([xa, [np.sqrt(w) * la]])
    b = np.concatenate([xb, [np.sqrt(w) * lb]])
    # time-averaged metric: ½ on harmonic rows, 1 on the constant row
    wts = np.concatenate([np.where(basis.row_harmonic == 0, 1.0, 0.5).repeat(basis.n_dof), [1.0]])
    d = b - a
    s = np.clip(np.sum(wts * (p - a) * d) / max(np.sum(wts * d * d), 1e-300), 0.0, 1.0)
    r = p - a - s * d
    return float(np.sqrt(np.sum(wts * r * r)))


def _rotate(basis, X, phi):
    """Shift harmonic h of X by the angle hφ in the complex sense z_h → z_h e^{ihφ}."""
    Xm = np.asarray(X, dtype=float).reshape(basis.n_rows, basis.n_dof)
    out = Xm.copy()
    for h in basis.harmonics:
        if h == 0:
            continue
        c, s = basis.cos_row(h), basis.sin_row(h)
        z = (Xm[c] - 1j * Xm[s]) * np.exp(1j * h * phi)
        out[c], out[s] = z.real, -z.imag
    return out.reshape(-1)


def orbit_size(basis: HarmonicBasis, branch, tol: float = 0.015, group: SymmetryGroup | None = None) -> int:
    """Number of distinct images of a branch under the mass permutations of ``group`` (default D_n: rotations and
    reflections; each image taken modulo the time shift and the group's sign flip): |perms| / |stabiliser|, the
    stabiliser being the permutations that map eight sampled points of the branch onto its own polyline (within
    ``tol``). Summed over the symmetry-unique branches it counts the branches of the unreduced problem."""
    idx = _spread(len(branch.y))
    X, lam = branch.X, branch.param
    group = _the_group(group, basis)
    stab = sum(on_branch(basis, X[idx], lam[idx], X, lam, tol, elements=[(p, s) for s in group.signs])[0]
               for p in group.perms())
    return len(group.permutations) // max(stab, 1)


def recount_unique(cat, tol: float | None = None) -> int:
    """Symmetry-unique branches recounted from scratch: a branch is new unless its samples lie on a kept branch
    or a kept branch's samples lie on it (both directions, every kept branch; the tracing's own bookkeeping is
    one-directional and incremental), modulo the catalogue's group."""
    tol = 0.015 if tol is None else tol
    kept = []
    g = cat.group
    for b in cat.branches:
        si = _samples(b)
        if not any(_lies_on(cat.basis, b, si, k, tol, g) or _lies_on(cat.basis, k, sk, b, tol, g) for k, sk in kept):
            kept.append((b, si))
    return len(kept)


def _samples(b):
    """Indices of eight points spread along branch ``b`` (all of them if it has fewer)."""
    return _spread(len(b.y))


def _spread(n: int, k: int = 8):
    """Indices of ``k`` points spread over ``n`` (all of them if n ≤ k)."""
    return np.unique(np.linspace(0, n - 1, min(k, n)).astype(int))


def _near(lam, U, b, tol) -> bool:
    """Necessary conditions for points with parameters ``lam`` and energies ``U`` (U_max) to lie within ``tol`` of
    branch ``b`` (the cheap test before :func:`on_branch`): every λ within tol of b's λ range (the distance
    includes λ), every U_max (invariant under the group and the time shift) within b's U_max range widened by 0.1,
    far more than a distance tol can move it."""
    return not (lam.min() < b.param.min() - tol or lam.max() > b.param.max() + tol
                or U.min() < b.U_max.min() - 0.1 or U.max() > b.U_max.max() + 0.1)


def _lies_on(basis, a, sa, b, tol, group):
    """Whether the points ``sa`` of branch ``a`` lie on branch ``b`` modulo ``group`` (:func:`_near`, then
    :func:`on_branch`)."""
    lam = a.param[sa]
    return _near(lam, a.U_max[sa], b, tol) and on_branch(basis, a.X[sa], lam, b.X, b.param, tol, group=group)[0]


# -- classification ------------------------------------------------------------------------------
def u_max(basis: HarmonicBasis, X):
    """U_max = ½ Σ_i x_max,i² per point (X: (..., n_coef)); ½ Σ (a_i² + b_i²) for one harmonic (Fig. 9.5)."""
    X = np.asarray(X)
    if basis.harmonics == (1,):
        return 0.5 * np.sum(X * X, axis=-1)
    return 0.5 * np.sum(x_max(basis, X) ** 2, axis=-1)


def x_max(basis: HarmonicBasis, X, n_samples: int = 256):
    """max_τ |x_i(τ)| per mass (X: (..., n_coef) → (..., n_dof)), on ``n_samples`` points of one period."""
    X = np.asarray(X)
    Xm = X.reshape(X.shape[:-1] + (basis.n_rows, basis.n_dof))
    th = np.linspace(0, 2 * np.pi, n_samples, endpoint=False)
    return np.max(np.abs(np.einsum("tr,...rn->...tn", basis.synthesis(th), Xm)), axis=-2)


def energy_shares(basis: HarmonicBasis, X):
    """The dimensionless energy of each mass, ũ_i = x̃²_max,i / max_j x̃²_max,j (eq. 9.14): (..., n_dof) in [0, 1]."""
    xm2 = x_max(basis, X) ** 2
    return xm2 / np.maximum(xm2.max(axis=-1, keepdims=True), 1e-300)


def phase_windings(basis: HarmonicBasis, branch, vib_frac: float = 0.2) -> np.ndarray:
    """Turns made along ``branch`` by the first-harmonic phase of each mass relative to the first vibrating mass
    (``(n_dof,)``, 0 for masses that never exceed ``vib_frac`` of the largest first-harmonic amplitude); the phase
    is unwrapped point to point, so a branch that closes gives integers."""
    z1 = _complex(basis, np.asarray(branch.X))[0][:, 0, :]
    amp = np.abs(z1)
    vib = np.flatnonzero(amp.max(axis=0) > vib_frac * amp.max())
    turns = np.zeros(basis.n_dof)
    rel = np.unwrap(np.angle(z1[:, vib] * np.conj(z1[:, vib[:1]])), axis=0)
    turns[vib] = (rel[-1] - rel[0]) / (2 * np.pi)
    return turns


def is_phase_loop(basis: HarmonicBasis, branch, lam_tol: float = 1e-3, min_turns: float = 0.5) -> bool:
    """A branch at (nearly) constant parameter along which the relative phase of two groups of vibrating masses
    turns (:func:`phase_windings` ≥ ``min_turns``): groups separated by resting masses are coupled only weakly, so
    their relative phase is a nearly neutral direction and the branch is a loop of solutions at one λ (range <
    ``lam_tol``): a point in the (λ, U_max) plane of Figs 9.5–9.8."""
    return bool(np.ptp(branch.param) < lam_tol and np.max(np.abs(phase_windings(basis, branch))) >= min_turns)


def localisation_pattern(basis: HarmonicBasis, X, vib_tol: float = 0.05) -> str:
    """Pattern string of one point: per mass its first-harmonic phase relative to the strongest mass, in
    quarter-period sectors: ``+`` (|Δφ| < 45°), ``i`` (leading by 45°–135°), ``-`` (anti-phase), ``j``
    (lagging by 45°–135°), or ``0`` when u_i = r_i²/max r² < ``vib_tol`` (eq. 9.14)."""
    z, _, _ = _complex(basis, np.asarray(X)[None])
    z1 = z[0, 0]
    r2 = np.abs(z1) ** 2
    ref = z1[np.argmax(r2)]
    u = r2 / max(r2.max(), 1e-300)
    sector = np.round(np.angle(z1 * np.conj(ref)) / (np.pi / 2)).astype(int) % 4
    return "".join("0" if ui < vib_tol else "+i-j"[s] for ui, s in zip(u, sector))


def canonical_pattern(pattern: str, group: SymmetryGroup | None = None) -> str:
    """Representative of a pattern string under ``group`` (:meth:`SymmetryGroup.canonical_pattern`; default the
    ring's rotations, reflections and the global sign flip, +↔−, i↔j)."""
    return (SymmetryGroup.dihedral(len(pattern)) if group is None else group).canonical_pattern(pattern)


def _segments(stable):
    if stable is None:
        return []
    out, start = [], 0
    for i in range(1, len(stable) + 1):
        if i == len(stable) or stable[i] != stable[start]:
            out.append([int(start), int(i - 1), bool(stable[start])])
            start = i
    return out


# -- catalogue -----------------------------------------------------------------------------------
@dataclass
class CatalogueBranch:
    """One traced branch: points ``y`` (m, n_coef + 2) = [X, ω, λ], ``U_max``, ``stable``, metadata.

    ``bp_y``, ``bp_t`` (k, n_coef + 2): the located (converged) branch points, in the order of ``events``, and the
    branch's unit tangent there (what a resumed run needs to switch at them; ``None`` in catalogues written
    before they were stored: then they are recomputed from ``y``)."""

    id: int
    y: np.ndarray
    U_max: np.ndarray
    stable: np.ndarray | None
    status: str
    closed: bool
    origin: str
    duplicate_of: int | None = None
    symmetry: list | None = None
    patterns: dict = field(default_factory=dict)
    n_vibrating: tuple = (0, 0)
    events: list = field(default_factory=list)
    bp_y: np.ndarray | None = None
    bp_t: np.ndarray | None = None
    n_points: int | None = None  # points of the traced branch (``len(y)`` unless ``y`` is a thinned copy)
    subsumed_by: int | None = None  # a later branch of which this one is a piece (then it does not count)

    @property
    def param(self):
        return self.y[:, -1]

    @property
    def omega(self):
        return self.y[:, -2]

    @property
    def X(self):
        return self.y[:, :-2]

    def record(self) -> dict:
        return {
            "id": self.id, "origin": self.origin, "status": self.status, "closed": self.closed,
            "duplicate_of": self.duplicate_of, "subsumed_by": self.subsumed_by, "symmetry": self.symmetry, "n_points": int(self.n_points or len(self.y)),
            "param_range": [float(self.param.min()), float(self.param.max())],
            "U_max_range": [float(self.U_max.min()), float(self.U_max.max())],
            "patterns": self.patterns, "n_vibrating": list(self.n_vibrating),
            "stability_segments": _segments(self.stable), "events": self.events,
        }


#: version of the layout of ``catalogue.json`` + ``branch_XXXX.npz`` (and of ``summary.json`` beside them)
CATALOGUE_SCHEMA = 1


@dataclass
class Catalogue:
    """All traced branches (``branches``, including symmetric duplicates) and the bookkeeping to resume."""

    basis: HarmonicBasis
    param: str
    branches: list = field(default_factory=list)
    seeds_done: list = field(default_factory=list)
    seeds_skipped: dict = field(default_factory=dict)
    seconds: float = 0.0
    points: int = 0
    switches: list = field(default_factory=list)
    #: the symmetry group the branches are deduplicated modulo (``None``: D_n × {±1} of the basis's n masses)
    group: SymmetryGroup | None = None

    def __post_init__(self):
        self.group = _the_group(self.group, self.basis)

    @property
    def branch_points(self) -> int:
        """Located (converged) branch points on the branches that were new when traced (the symmetry-unique ones
        and the pieces of later ones): each is to be switched on both sides."""
        return sum(sum(e["kind"] == "branch_point" and e["converged"] for e in b.events)
                   for b in self.branches if b.duplicate_of is None)

    @property
    def switches_pending(self) -> int:
        """Branch-point sides not yet visited (0: switching ran to exhaustion; a run stopped by ``max_switches`` or
        interrupted leaves some, which a rerun with the same ``out`` visits)."""
        return 2 * self.branch_points - len(self.switches)

    @property
    def unique(self) -> list:
        """Branches that are not a symmetric image of an earlier one nor a piece of a later one (``subsumed_by``)."""
        return [b for b in self.branches if b.duplicate_of is None and b.subsumed_by is None]

    def summary(self) -> dict:
        return {"branches_raw": len(self.branches), "branches_unique": len(self.unique),
                "closed_unique": sum(b.closed for b in self.unique), "points": int(self.points),
                "seconds": float(self.seconds), "seeds_done": len(self.seeds_done),
                "seeds_skipped": len(self.seeds_skipped),
                "switches": {k: sum(s["outcome"] == k for s in self.switches) for k in ("followed", "known", "failed")},
                "branch_points": int(self.branch_points), "switches_pending": int(self.switches_pending)}

    def save(self, directory, *, stride: int = 1, dtype=np.float64) -> Path:
        """Write ``catalogue.json`` and one ``branch_XXXX.npz`` per branch (existing branch files are kept).

        ``stride``/``dtype``: a thinned copy for storage (every ``stride``-th point and the last, in ``dtype``;
        the JSON's counts, ranges and event indices stay those of the full branches); not for resuming."""
        if not isinstance(stride, int) or stride < 1:
            raise ValueError(f"stride: must be an integer >= 1, got {stride!r}")
        d = Path(directory)
        d.mkdir(parents=True, exist_ok=True)
        for b in self.branches:
            f = d / f"branch_{b.id:04d}.npz"
            if not f.exists():
                tmp = d / f"branch_{b.id:04d}.tmp.npz"
                keep = np.unique(np.append(np.arange(0, len(b.y), stride), len(b.y) - 1))
                # the branch points stay exact (float64, not thinned): a thinned copy resumes its switching too
                bp = {} if b.bp_y is None else {"bp_y": np.asarray(b.bp_y, float), "bp_t": np.asarray(b.bp_t, float)}
                np.savez(tmp, y=np.asarray(b.y[keep], dtype=dtype), U_max=np.asarray(b.U_max[keep], dtype=dtype),
                         stable=np.array([]) if b.stable is None else np.asarray(b.stable, dtype=bool)[keep], **bp)
                tmp.replace(f)
        from ... import __version__

        meta = {"schema_version": CATALOGUE_SCHEMA, "hbjax_version": __version__,
                "param": self.param, "harmonics": list(self.basis.harmonics), "n_dof": self.basis.n_dof,
                "n_time": self.basis.n_time, "layout": "y = [X (harmonic-major), omega, param]",
                "group": self.group.record(),
                "summary": self.summary(), "seeds_done": self.seeds_done,
                "seeds_skipped": {str(k): v for k, v in self.seeds_skipped.items()},
                "switches": self.switches, "branches": [b.record() for b in self.branches]}
        tmp = d / "catalogue.json.tmp"
        tmp.write_text(json.dumps(meta, indent=1))
        tmp.replace(d / "catalogue.json")
        return d / "catalogue.json"

    @classmethod
    def load(cls, directory) -> "Catalogue":
        d = Path(directory)
        meta = _catalogue_schema(json.loads((d / "catalogue.json").read_text()), d / "catalogue.json")
        basis = HarmonicBasis(tuple(meta["harmonics"]), int(meta["n_dof"]), int(meta["n_time"]))
        cat = cls(basis=basis, param=meta["param"], seeds_done=list(meta["seeds_done"]),
                  seeds_skipped={int(k): v for k, v in meta["seeds_skipped"].items()},
                  seconds=float(meta["summary"]["seconds"]), points=int(meta["summary"]["points"]),
                  switches=list(meta.get("switches", [])),
                  group=SymmetryGroup.from_record(meta["group"]) if "group" in meta else None)
        for r in meta["branches"]:
            with np.load(d / f"branch_{r['id']:04d}.npz") as a:
                stable = a["stable"] if a["stable"].size else None
                bp_y, bp_t = (a["bp_y"], a["bp_t"]) if "bp_y" in a.files else (None, None)
                cat.branches.append(CatalogueBranch(
                    id=r["id"], y=np.asarray(a["y"], dtype=float), U_max=np.asarray(a["U_max"], dtype=float),
                    stable=stable, status=r["status"], closed=r["closed"],
                    origin=r["origin"], duplicate_of=r["duplicate_of"], subsumed_by=r.get("subsumed_by"),
                    symmetry=r["symmetry"],
                    patterns=r["patterns"], n_vibrating=tuple(r["n_vibrating"]), events=r["events"],
                    bp_y=bp_y, bp_t=bp_t, n_points=int(r.get("n_points", len(a["y"])))))
        return cat


def _catalogue_schema(meta: dict, path) -> dict:
    """``meta`` (a catalogue.json) if this hbjax reads its version (no ``schema_version``: version 1, the first
    layout); a newer one is refused, so that a resume never misreads (or overwrites) a newer catalogue."""
    _validate.format_version(meta, CATALOGUE_SCHEMA, what="an isola catalogue", path=path,
                             hint="upgrade hbjax, or trace into another folder")
    return meta


_PHASOR = {"+": 1.0, "-": -1.0, "i": 1j, "j": -1j, "0": 0.0}


# -- seeds ---------------------------------------------------------------------------------------
def anticontinuum_seeds(model: Model, patterns, harmonics=(1,), *, level: str = "upper"):
    """Seeds ``(X, ω = 1)`` from the uncoupled (anti-continuum) limit: mass i gets the single-oscillator
    one-harmonic amplitude (``level`` "upper" or "lower") with the phasor of ``pattern[i]``: ``+`` (1),
    ``-`` (−1), ``i`` (a quarter period ahead), ``j`` (−i, behind), or rests (``0``). With one harmonic, adjacent
    vibrating masses lock near a quarter period apart (the amplitude-dependent frequency shift is absent),
    so quadrature patterns such as ``+i-j+`` converge where ``+-+-+`` often does not. The model must be a :func:`hbjax.models.ring`; the amplitude is taken at its ξ1.
    """
    from ...models.ring import single_oscillator_amplitude

    p = {k: float(v) for k, v in model.params.items()}
    rl, ru = single_oscillator_amplitude(p["xi1"], p["xi3"], p["xi5"], p["omega0"], p["x0"])
    r = float(ru if level == "upper" else rl)
    if not np.isfinite(r):
        raise ValueError(f"level: no {level} single-oscillator limit cycle at xi1 = {p['xi1']}")
    basis = make_basis(model, harmonics)
    out = []
    for pat in patterns:
        if len(pat) != basis.n_dof or set(pat) - set(_PHASOR):
            raise ValueError(f"patterns: {pat!r} must have {basis.n_dof} characters from '+', '-', 'i', 'j', '0'")
        z = r * np.array([_PHASOR[c] for c in pat])
        X = np.zeros((basis.n_rows, basis.n_dof))
        X[basis.cos_row(1)], X[basis.sin_row(1)] = z.real, -z.imag
        out.append((X.reshape(-1), 1.0))
    return out


def kicked_initial_conditions(n: int, *, amplitude: float = 0.3, kinds=("in_phase", "alternating"),
                              n_random: int = 0, seed: int = 0):
    """Initial displacements (m, n) for time integration: 1 to n adjacent masses displaced by ±amplitude
    (``in_phase``: all +, ``alternating``: + − + …, plus ``n_random`` random sign patterns per block
    length), the others at rest. Returns ``(x0, labels)``."""
    rng = np.random.default_rng(seed)
    x0, labels = [], []
    for k in range(1, n + 1):
        signs = []
        if "in_phase" in kinds:
            signs.append(("in_phase", np.ones(k)))
        if "alternating" in kinds and k > 1:
            signs.append(("alternating", (-1.0) ** np.arange(k)))
        for j in range(n_random if k > 2 else 0):
            signs.append((f"random{j}", np.where(rng.random(k) < 0.5, -1.0, 1.0)))
        for name, sg in signs:
            x = np.zeros(n)
            x[:k] = amplitude * sg
            x0.append(x)
            labels.append(f"{k} {name}")
    return np.array(x0), labels


# -- driver --------------------------------------------------------------------------------------
def _as_solutions(model, seeds, basis):
    out = []
    for s in seeds:
        if isinstance(s, Solution):
            out.append(s)
        elif s is None:
            out.append(None)
        else:
            X, om = s
            out.append(solve(model, omega=float(om), harmonics=basis.harmonics, guess=np.asarray(X, dtype=float),
                             warn=False))
    return out


def trace_isolas(
    model: Model,
    seeds,
    param: str = "xi1",
    bounds=(-0.4, 0.6),
    *,
    harmonics=(1,),
    out=None,
    ds: float = 0.005,
    ds_max: float = 0.02,
    max_points: int = 800,
    batch: int = 16,
    switch: bool = True,
    max_switches: int | None = None,
    stability: bool = True,
    match_tol: float | None = None,
    vib_tol: float = 0.05,
    rest_tol: float = 1e-6,
    group: SymmetryGroup | None = None,
    progress=print,
) -> Catalogue:
    """Trace the branches through ``seeds`` of an autonomous ``model`` in ``param`` (see the module docstring).

    **Arguments:**
    - ``seeds``: :class:`hbjax.Solution` s (e.g. from :func:`hbjax.timeint.smooth.to_solutions`) or
      ``(X, ω)`` pairs on the basis of ``harmonics``, at the model's current ``param`` value.
    - ``bounds``: the λ interval; ``ds``/``ds_max``: arclength steps; ``max_points`` per direction.
    - ``batch``: seeds advanced together in one vmapped compiled call.
    - ``switch``: follow the crossing branch at each located branch point, both sides, until every located
      branch point of every symmetry-unique branch has been followed or its crossing branch identified as a
      catalogued one (``Catalogue.switches`` logs each side: ``followed``, ``known`` or ``failed``);
      ``max_switches`` (``None``: no cap) is an optional safety cap, each side counting one; the branch-point
      sides left unvisited are ``Catalogue.switches_pending``.
    - ``match_tol``: distance below which a point counts as lying on a branch (default ``0.75·ds_max``).
    - ``group``: the :class:`SymmetryGroup` the branches are deduplicated and classified modulo (its permutations
      act on the model's masses; the time shift is always included); ``None``: the ring's D_n × {±1}
      (``SymmetryGroup.dihedral(n)``), right for :func:`hbjax.models.ring`. A resumed catalogue must have the same.
    - ``out``: catalogue directory, written after every branch and read back to resume.
    - ``progress``: callable receiving one line per branch (``None`` for silence).

    **Returns:** a :class:`Catalogue`.
    """
    if not isinstance(model, Model) or not model.autonomous:
        raise ValueError("model: trace_isolas needs an autonomous hb.Model (e.g. hb.models.ring)")
    if param not in model.params:
        raise ValueError(f"param: {param!r} is not a parameter of this model; choose one of {sorted(model.params)}")
    lo, hi = _validate.interval("bounds", bounds)
    _validate.positive("ds", ds)
    _validate.positive("ds_max", ds_max)
    if not isinstance(batch, int) or batch < 1:
        raise ValueError(f"batch: must be an integer >= 1, got {batch!r}")
    say = progress or (lambda *_: None)
    basis = make_basis(model, harmonics)
    group = _the_group(group, basis)
    tracer = _Tracer(
        model=model, param=param, basis=basis, group=group, bounds=(lo, hi),
        tol=0.75 * ds_max if match_tol is None else float(match_tol),
        steps=dict(ds=ds, ds_max=ds_max, max_points=max_points, max_events=32),
        batch=batch, switch=switch, stability=stability, vib_tol=vib_tol, out=out, say=say,
        cat=_open_catalogue(out, basis, param, group, say))
    # 1. correct the seeds
    sols, todo = tracer.correct_seeds(seeds, rest_tol)
    # 2. continue new seeds, `batch` at a time, both directions; a resumed run first re-queues the branch-point
    #    sides of the stored branches that its log lacks
    queue = _stored_switches(tracer.cat, problem_for(model, basis, param)) if switch else []
    queue = tracer.continue_seeds(sols, todo, queue)
    # 3. branch switching at located branch points, `batch` switches per batched continuation, until every
    #    located branch point of every unique branch has been followed (both sides) or its crossing branch
    #    identified as a catalogued one; `max_switches` is only a safety cap
    tracer.follow_switches(queue, np.inf if max_switches is None else max_switches)
    tracer.save()
    return tracer.cat


def _open_catalogue(out, basis, param, group, say) -> Catalogue:
    """The catalogue in ``out`` to resume (it must be for the same basis, parameter and group), else a new one."""
    if out is not None and (Path(out) / "catalogue.json").exists():
        cat = Catalogue.load(out)
        if cat.basis != basis or cat.param != param or cat.group != group:
            raise ValueError(f"out: {out} holds a catalogue for another basis/parameter/group; choose a new directory")
        say(f"resuming from {out}: {len(cat.branches)} branches, {len(cat.seeds_done)} seeds done")
        return cat
    return Catalogue(basis=basis, param=param, group=group)


class _Tracer:
    """One run of :func:`trace_isolas`: its settings, the catalogue it grows (saved after every change, with the
    run's time added to a resumed one's) and its stages."""

    def __init__(self, *, model, param, basis, group, bounds, tol, steps, batch, switch, stability, vib_tol, out,
                 say, cat):
        self.model, self.param, self.basis, self.group, self.bounds = model, param, basis, group, bounds
        self.tol, self.steps, self.batch, self.switch, self.stability = tol, steps, batch, switch, stability
        self.vib_tol, self.out, self.say, self.cat = vib_tol, out, say, cat
        self.t_start = time.perf_counter() - cat.seconds

    def save(self):
        self.cat.seconds = time.perf_counter() - self.t_start
        if self.out is not None:
            self.cat.save(self.out)

    def lies_on_any(self, Xs, lams):
        """The id of a catalogued branch the points (Xs, lams) lie on (modulo the group), or ``None``."""
        U = u_max(self.basis, Xs)
        for b in self.cat.branches:
            if _near(lams, U, b, self.tol) and on_branch(self.basis, Xs, lams, b.X, b.param, self.tol,
                                                         group=self.group)[0]:
                return b.id
        return None

    def at_param(self):
        return np.array([float(self.model.params[self.param])])

    # -- 1. seeds
    def correct_seeds(self, seeds, rest_tol):
        """The seeds corrected by Newton, and the indices of those to continue (converged, not at rest, not done
        before); the others are logged as skipped."""
        cat, basis = self.cat, self.basis
        sols = _as_solutions(self.model, seeds, basis)
        todo = []
        for i, s in enumerate(sols):
            if i in cat.seeds_done or i in cat.seeds_skipped:
                continue
            if s is None or int(s.status) != RESULTS.CONVERGED:
                cat.seeds_skipped[i] = "did not converge"
                continue
            if float(u_max(basis, np.asarray(s.X))) < rest_tol:
                cat.seeds_skipped[i] = "at rest"
                continue
            todo.append(i)
        self.save()
        return sols, todo

    # -- 2. continuation of the seeds
    def next_batch(self, sols, todo, pos):
        """Up to ``batch`` seeds from ``todo[pos:]`` that lie on no catalogued branch and are no symmetric image of
        another seed of the batch (those are logged as skipped), and the position after them."""
        cat, batch_ids = self.cat, []
        while pos < len(todo) and len(batch_ids) < self.batch:
            i = todo[pos]
            pos += 1
            s = sols[i]
            on = self.lies_on_any(np.asarray(s.X)[None], self.at_param())
            if on is not None:
                cat.seeds_skipped[i] = f"on branch {on}"
                cat.seeds_done.append(i)
                continue
            # also skip seeds equivalent to another seed of this batch
            if any(symmetric_distance(self.basis, np.asarray(s.X), np.asarray(sols[j].X), self.group) < self.tol
                   for j in batch_ids):
                cat.seeds_skipped[i] = "symmetric image of a seed in the same batch"
                cat.seeds_done.append(i)
                continue
            batch_ids.append(i)
        self.save()
        return batch_ids, pos

    def continue_seeds(self, sols, todo, queue):
        """Each new seed continued both ways (one batched continuation per direction and batch) and catalogued;
        returns the switch queue with the branch points of the new unique branches appended."""
        from ..._continuation._entry import continuation

        cont_kw = dict(bounds=self.bounds, **self.steps)
        pos = 0
        while pos < len(todo):
            batch_ids, pos = self.next_batch(sols, todo, pos)
            if not batch_ids:
                continue
            starts = [sols[i] for i in batch_ids]
            # padded to `batch` starts: every round reuses one compiled, vmapped executable
            fwd = continuation(self.model, self.param, _pad(starts, self.batch), direction=1.0, warn=False, **cont_kw)
            need = [k for k, b in enumerate(fwd[: len(batch_ids)]) if b.status.name != "CLOSED"]
            bwd = {}
            if need:
                back = [starts[k] for k in need]
                res = continuation(self.model, self.param, _pad(back, self.batch), direction=-1.0, warn=False,
                                   **cont_kw)
                bwd = {k: r for k, r in zip(need, res)}
            for k, i in enumerate(batch_ids):
                parts = [fwd[k]] + ([bwd[k]] if k in bwd else [])
                # a seed lying on a branch traced earlier in this same batch
                on = self.lies_on_any(np.asarray(sols[i].X)[None], self.at_param())
                entry, sb = self.finish(parts, f"seed {i}")
                if on is not None and entry.duplicate_of is None:
                    entry.duplicate_of, entry.symmetry = on, None
                    self.save()
                self.cat.seeds_done.append(i)
                if self.switch and entry.duplicate_of is None:
                    queue += _queued(entry.id, sb)
            self.save()
        return queue

    # -- 3. branch switching
    def log(self, bid, at, side, outcome, target=None):
        self.cat.switches.append({"branch": int(bid), "param": float(at), "side": int(side), "outcome": outcome,
                                  "target": None if target is None else int(target)})

    def switch_starts(self, queue, n_sw, cap):
        """Up to ``batch`` switch starts from the head of ``queue`` (each side of a branch point counts one
        towards ``cap``); the sides that fail or cross into a catalogued branch are logged. Returns the starts
        ``(branch id, λ, side, start)`` and the count of sides taken."""
        from ..._continuation._switch import switch_start

        starts, param, say = [], self.param, self.say
        while queue and len(starts) < self.batch and n_sw < cap:
            bid, at, sides, source = queue.pop(0)
            try:
                sb, ev = source()
            except (RuntimeError, ValueError) as err:  # a stored branch point that cannot be found again
                sb = None
                say(f"  branch point of branch {bid} at {param} = {at:.5f} not recovered: {err}")
            for side in sides:
                n_sw += 1
                where = f"switch at branch {bid}, {param} = {at:.5f} (side {side:+.0f})"
                if sb is None:
                    self.log(bid, at, side, "failed")
                    continue
                try:
                    st = switch_start(sb, ev, side=side, bounds=self.bounds)
                except (RuntimeError, ValueError) as err:
                    say(f"  {where} failed: {err}")
                    self.log(bid, at, side, "failed")
                    continue
                # the crossing branch may be catalogued already (e.g. traced through its other branch point)
                known = self.lies_on_any(st.y1[None, :-2], st.y1[-1:])
                if known is not None:
                    say(f"  {where}: known branch {known}")
                    self.log(bid, at, side, "known", known)
                    continue
                starts.append((bid, at, side, st))
        return starts, n_sw

    def follow_switches(self, queue, cap):
        """The crossing branches at the queued branch points, ``batch`` per batched continuation, catalogued
        (their own branch points queued in turn) until the queue is empty or ``cap`` sides were taken."""
        from ..._continuation._switch import trace_switches

        n_sw, param = 0, self.param
        while self.switch and queue and n_sw < cap:
            starts, n_sw = self.switch_starts(queue, n_sw, cap)
            if not starts:
                continue
            traced = trace_switches(_pad([st for *_, st in starts], self.batch), warn=False, **self.steps)
            for (bid, at, side, _), nb in zip(starts, traced):
                y = np.asarray(nb.y)
                probe = y[min(3, len(y) - 1)]
                known = self.lies_on_any(probe[None, :-2], probe[-1:])
                if known is not None:
                    self.say(f"  switch at branch {bid}, {param} = {at:.5f} (side {side:+.0f}): known branch {known}")
                    self.log(bid, at, side, "known", known)
                    continue
                entry, sb2 = self.finish([nb], f"switch from {bid} at {param}={at:.5f} side {side:+.0f}")
                self.log(bid, at, side, "followed", entry.id)
                if entry.duplicate_of is None:
                    queue += _queued(entry.id, sb2)

    # -- a traced branch into the catalogue
    def finish(self, parts, origin):
        """Join the two directions, run stability, add to the catalogue; returns (entry, stability branch)."""
        from ..._stability._along_branch import locate_events
        from ..._stability._along_branch import stability as _stability

        branch = join_directions(parts)
        y = np.asarray(branch.y)
        stable, sb = None, branch
        if self.stability:
            # event location (branch points) only where switching needs it: it is the expensive part
            sb = _stability(branch, locate=False)
            if self.switch and any(e.kind == "branch_point" for e in branch.events):
                sb = locate_events(sb, kinds=("branch_point",))
            stable = np.asarray(sb.stable)
        statuses = sorted({p.status.name.lower() for p in parts})
        closed = any(p.status.name == "CLOSED" for p in parts)
        events = [{"kind": e.kind, "index": int(e.index), "param": float(e.param), "converged": bool(e.converged)}
                  for e in sb.events]
        bps = [e for e in sb.events if e.kind == "branch_point" and e.converged]
        bp_y = np.array([np.asarray(e.y, float) for e in bps]).reshape(len(bps), y.shape[1])
        bp_t = np.array([np.asarray(sb.tangent[e.index], float) for e in bps]).reshape(len(bps), y.shape[1])
        return self.add_branch(y, stable, "+".join(statuses), closed, origin, events, bp_y, bp_t), sb

    def add_branch(self, y, stable, status, closed, origin, events, bp_y=None, bp_t=None):
        """A traced branch into the catalogue: matched against the catalogued ones both ways (a duplicate of one, or
        containing pieces of others), classified by localisation pattern, saved and reported."""
        cat, basis, group, tol = self.cat, self.basis, self.group, self.tol
        X, lam = y[:, :-2], y[:, -1]
        sample = _spread(len(y))
        dup, sym = None, None
        U = u_max(basis, X)
        for b in cat.branches:
            if not _near(lam[sample], U[sample], b, tol):
                continue
            ok, g, _ = on_branch(basis, X[sample], lam[sample], b.X, b.param, tol, group=group)
            if ok:
                # and the other way round (a half branch inside a closed one is a duplicate, not the reverse)
                dup, sym = b.id, g
                break
        pats = {}
        nv = []
        for x in X:
            p = group.canonical_pattern(localisation_pattern(basis, x, self.vib_tol))
            pats[p] = pats.get(p, 0) + 1
            nv.append(len(p) - p.count("0"))
        br = CatalogueBranch(id=len(cat.branches), y=y, U_max=U, stable=stable, status=status,
                             closed=closed, origin=origin, duplicate_of=dup, symmetry=sym, patterns=pats,
                             n_vibrating=(int(min(nv)), int(max(nv))), events=events, bp_y=bp_y, bp_t=bp_t)
        subsumed = []
        if dup is None:
            # and the other way round: an earlier branch that is a piece of this one (e.g. it stopped at max_points
            # or at a failed step) no longer counts; its branch points stay queued and logged
            for b in cat.unique:
                if _lies_on(basis, b, _samples(b), br, tol, group):
                    b.subsumed_by = br.id
                    subsumed.append(b.id)
        cat.branches.append(br)
        cat.points += len(y)
        self.save()
        seg = _segments(stable)
        n_st = sum(1 for s in seg if s[2])
        self.say(
            f"branch {br.id:3d} [{origin}] {status}{' closed' if closed else ''}: {len(y)} points, "
            f"{self.param} in [{lam.min():.4f}, {lam.max():.4f}], U_max in [{br.U_max.min():.4f}, "
            f"{br.U_max.max():.4f}], vibrating {br.n_vibrating[0]}-{br.n_vibrating[1]}, {n_st} stable segment(s)"
            + (f", duplicate of {dup}" if dup is not None else "")
            + (f", contains branch(es) {', '.join(map(str, subsumed))}" if subsumed else ""))
        return br


def _queued(bid, sb):
    """Switch-queue items ``(branch id, λ, sides, source)`` for the located branch points of a traced branch."""
    return [(bid, float(e.param), (1.0, -1.0), lambda e=e: (sb, e))
            for e in sb.events if e.kind == "branch_point" and e.converged]


def _stored_switches(cat, problem, tol: float = 1e-9):
    """Switch-queue items for the branch-point sides of ``cat``'s symmetry-unique branches that ``cat.switches``
    does not log (matched by branch id, side and λ to ``tol``, each log entry to one event: a branch may pass one
    branch point twice): the queue of an interrupted run, rebuilt.

    Each source yields a one-point branch (:func:`hbjax._continuation._switch.branch_point_source`): from the stored point
    and tangent (``bp_y``, ``bp_t``) or, for catalogues written without them, recomputed from the stored points
    around the event (:func:`hbjax._continuation._switch.branch_point_on_segment`; ``y`` may be a thinned copy)."""
    from ..._continuation._switch import branch_point_on_segment, branch_point_source

    done = {}
    for s in cat.switches:
        done.setdefault(int(s["branch"]), []).append([float(s["param"]), float(s["side"])])
    items = []
    for b in cat.branches:
        if b.duplicate_of is not None:  # never queued (a piece of a later branch was: it stays)
            continue
        bps = [e for e in b.events if e["kind"] == "branch_point" and e["converged"]]
        for j, e in enumerate(bps):
            lam = float(e["param"])
            logs = done.get(b.id, [])
            sides = []
            for side in (1.0, -1.0):
                hit = next((q for q in logs if q[1] == side and abs(q[0] - lam) <= tol), None)
                if hit is None:
                    sides.append(side)
                else:
                    logs.remove(hit)  # consumed: it logs this event, not a later one at the same λ
            sides = tuple(sides)
            if not sides:
                continue

            def source(b=b, j=j, e=e, lam=lam):
                if b.bp_y is not None:
                    return branch_point_source(problem, b.bp_y[j], b.bp_t[j], param=lam)
                err = None
                for k in _stored_rows(b, int(e["index"]), lam):
                    try:
                        y_star, t1 = branch_point_on_segment(problem, b.y[k], b.y[k + 1], param=lam)
                        return branch_point_source(problem, y_star, t1, param=lam)
                    except RuntimeError as why:
                        err = why
                raise err

            items.append((b.id, lam, sides, source))
    return items


def _stored_rows(b, index, lam):
    """Rows k of the stored points ``b.y``, best first, whose segment [k, k+1] may hold the event at ``index`` of the
    traced branch (``b.y`` holds every s-th point and the last of ``b.n_points``): that segment and its neighbours,
    those bracketing λ first."""
    n, m = int(b.n_points or len(b.y)), len(b.y)
    stride = next((s for s in range(1, n + 1) if len(range(0, n, s)) + ((n - 1) % s != 0) == m), 1)
    j = min(index // stride, m - 2)
    near = [k for k in (j, j - 1, j + 1) if 0 <= k <= m - 2]
    lams = b.param
    inside = [k for k in near if min(lams[k], lams[k + 1]) <= lam <= max(lams[k], lams[k + 1])]
    return inside + [k for k in near if k not in inside]


def _pad(items, size):
    return list(items) + [items[0]] * (size - len(items))


def join_directions(parts):
    """One branch from ``[forward]`` or ``[forward, backward]`` continuations from the same start: the backward
    part reversed, then the forward part (points, tangents, iterations, determinant signs and events)."""
    fwd = parts[0]
    if len(parts) == 1:
        return fwd
    bwd = parts[1]
    y = np.concatenate([np.asarray(bwd.y)[::-1], np.asarray(fwd.y)[1:]])
    return fwd.replace(y=y, tangent=np.concatenate([-np.asarray(bwd.tangent)[::-1], np.asarray(fwd.tangent)[1:]]),
                       iterations=np.concatenate([bwd.iterations[::-1], fwd.iterations[1:]]),
                       det_sign=np.concatenate([bwd.det_sign[::-1], fwd.det_sign[1:]]), events=_reindex(bwd, fwd))


def _reindex(bwd, fwd):
    """Events of the joined branch (backward part reversed, then the forward part)."""
    from dataclasses import replace

    nb = len(bwd.y)
    evs = [replace(e, index=nb - 2 - e.index) for e in bwd.events]
    evs += [replace(e, index=e.index + nb - 1) for e in fwd.events]
    return tuple(sorted(evs, key=lambda e: e.index))


# public names of the helpers above for the chapter-9 snaking catalogue (hbjax.thesis.ch9_ring.catalogue, .patterns)
complex_amplitudes = _complex
aligned_sq_dist = _aligned_sq_dist
as_solutions = _as_solutions
pad_batch = _pad
