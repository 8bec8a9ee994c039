r"""Chapter 9, Figs 9.11–9.12 (``fig9.11-9.12``): two figure-eight isolas that approach each other, one linking
solutions localised on 2 and 3 masses, the other on 3 and 4, and the energy of each mass at paired points.

From the stored harmonics-(1, 3) catalogue of the 12-ring (:func:`.claims.full_catalogue`, both at full and
small settings: the search is cheap, the catalogue is not):

1. every symmetry-unique branch gets the localisation count of each of its points, n = #{i : ũ_i ≥ 0.05} with
   ũ_i = x̃²_max,i / max_j x̃²_max,j (eq 9.14, max over one period of the (1, 3) synthesis; 0.05 is the catalogue's
   ``vib_tol``);
2. the thesis's pair is a *closed* branch whose counts are exactly {2, 3} and a closed one whose counts are exactly
   {3, 4}: closed by the tracer, or closed modulo the ring's symmetry (an open branch that comes back onto a
   symmetric image of itself, :func:`hbjax.studies.isolas.symmetric_period`; counts over one lap); when the
   catalogue has none (it is not exhausted), the closest candidates are taken instead: branches on which both
   counts of the set occur and ≥ 90 % of the points carry one of them;
3. of those, the pair whose curves come closest in the (ξ1, Ũ_max) plane (distance of points at the *same* ξ1,
   relative to Ũ_max) is drawn; four points of branch A where the gap is smallest (spread along it) are paired
   with the point of B at the same ξ1 (the crossing of B with that ξ1 nearest in Ũ_max), and four more points are
   spread along each branch: labels 1–8 on A, 11–18 on B, pairs (1, 11) … (4, 14);
4. every marked point is re-solved by Newton (:func:`hbjax.solve`, harmonics (1, 3), float64) from the stored
   float32 point (B's paired points from the interpolated one); Ũ_max = ½ Σ x̃²_max,i and ũ_i are those of the
   re-solved points;
5. for each pair: the counts, the relative gap in Ũ_max, and three distances between the energy vectors (max over
   masses of |Δũ|): ``d_perm`` between the sorted vectors (0 iff one is a permutation of the other), ``d_sym``
   after the best element of the ring's group D_12 (rotations, reflections: the same distribution up to the
   ring's symmetry), ``d_swap`` after the best element of D_12 composed with one exchange of two adjacent masses
   (the thesis: "if in the subplot 18 [...] the mass 7 is exchanged with the mass 8 the same distribution that
   appears in the subplot 4 is obtained").
"""

from __future__ import annotations

import json

import numpy as np

from ..registry import Claim, register, style
from .claims import CATALOGUE_DIR, branch_curves, full_catalogue

#: ũ_i at or above which a mass counts as vibrating (the catalogue's ``vib_tol``, eq 9.14)
VIB_TOL = 0.05
#: the thesis's localisation counts of the two isolas of Fig 9.11 (thin: A, thick: B)
SET_A, SET_B = (2, 3), (3, 4)
#: fraction of a branch's points that must carry a count of the set for an open branch to be a candidate
CANDIDATE_FRACTION = 0.9
#: "the same distribution": energy vectors within this (max |Δũ|, units of the largest mass's ũ = 1)
SAME_TOL = 0.05
#: "broadly the same" overall energy: relative Ũ_max gap
ENERGY_TOL = 0.10


def energy_distances(u, v):
    """(d_perm, d_sym, d_swap, swap): max_i |Δũ_i| between ``u`` and ``v`` after sorting both, after the best
    element g of D_n (u∘g), and after the best u∘g∘τ_k with τ_k the exchange of masses k, k+1 (0-based k of the
    best, as ``swap``)."""
    u, v = np.asarray(u, float), np.asarray(v, float)
    if u.ndim != 1 or u.shape != v.shape or len(u) < 2:
        raise ValueError(f"u, v: must be two 1-D energy vectors of one length >= 2, got shapes {u.shape}, {v.shape}")
    n = len(u)
    d_perm = float(np.max(np.abs(np.sort(u) - np.sort(v))))
    from .study import ring_group

    group = ring_group(n).perms()
    d_sym = min(float(np.max(np.abs(u[g] - v))) for g in group)
    best = (np.inf, -1)
    for k in range(n):
        tau = np.arange(n)
        tau[[k, (k + 1) % n]] = tau[[(k + 1) % n, k]]
        for g in group:
            d = float(np.max(np.abs(u[g][tau] - v)))
            if d < best[0]:
                best = (d, k)
    return d_perm, d_sym, best[0], best[1]


def _counts(basis, b):
    from ...studies.isolas import energy_shares

    return np.sum(energy_shares(basis, b.X) >= VIB_TOL, axis=-1)


def _fraction(counts, want):
    """Share of points whose count is in ``want``; 0 unless every count of ``want`` occurs."""
    if not all(np.any(counts == w) for w in want):
        return 0.0
    return float(np.mean(np.isin(counts, want)))


def _crossing(b, xi, u_ref):
    """The point of branch ``b`` at ξ1 = ``xi`` (linear between stored points) nearest in Ũ_max to ``u_ref``:
    (relative gap |U - u_ref| / u_ref, interpolated y, segment index) or (inf, None, -1)."""
    lam = b.param
    idx = np.flatnonzero((lam[:-1] - xi) * (lam[1:] - xi) <= 0)
    best = (np.inf, None, -1)
    for i in idx:
        w = 0.0 if lam[i + 1] == lam[i] else (xi - lam[i]) / (lam[i + 1] - lam[i])
        U = (1 - w) * b.U_max[i] + w * b.U_max[i + 1]
        gap = abs(U - u_ref) / u_ref
        if gap < best[0]:
            y = (1 - w) * b.y[i] + w * b.y[i + 1]
            y[-1] = xi
            best = (gap, y, int(i))
    return best


def _plane(b, idx, scale):
    """Points ``idx`` of branch ``b`` in the (ξ1, Ũ_max) plane, each axis over ``scale``: (len(idx), 2)."""
    idx = np.asarray(idx, int)
    return np.stack([b.param[idx] / scale[0], b.U_max[idx] / scale[1]], axis=1)


def _spread(b, order, n_pick, min_dist, scale):
    """The first ``n_pick`` indices of ``order`` at least ``min_dist`` apart in the scaled plane (a branch that runs
    round its isola twice would otherwise give two marks on one spot)."""
    out = []
    for i in order:
        if not out or np.min(np.linalg.norm(_plane(b, out, scale) - _plane(b, [i], scale), axis=1)) >= min_dist:
            out.append(int(i))
        if len(out) == n_pick:
            break
    return out


def _farthest(b, lap, n_pick, taken, scale):
    """``n_pick`` indices of ``lap`` spread over branch ``b``'s curve: each the point farthest, in the scaled
    (ξ1, Ũ_max) plane, from the marks already ``taken``."""
    P = _plane(b, lap, scale)
    out = []
    for _ in range(n_pick):
        T = np.concatenate([_plane(b, list(taken) + out, scale)])
        d = np.min(np.linalg.norm(P[:, None, :] - T[None, :, :], axis=2), axis=1)
        out.append(int(lap[int(np.argmax(d))]))
    return sorted(out)


def _resolve(cat, y):
    """Newton from a stored/interpolated point y = [X, ω, ξ1] on the (1, 3) ring at that ξ1: (X, ω, converged)."""
    from ..._results import RESULTS
    from ..._solve import solve
    from ...models.ring import ring

    m = ring(cat.basis.n_dof).with_params(xi1=float(y[-1]))
    sol = solve(m, omega=float(y[-2]), harmonics=cat.basis.harmonics, n_time=cat.basis.n_time,
                guess=np.asarray(y[:-2], float), warn=False)
    return np.asarray(sol.X, float), float(sol.omega), int(sol.status) == RESULTS.CONVERGED


def _shape(basis, X):
    """The vibration shape: each mass's first-harmonic amplitude, signed by its phase against the strongest mass
    (in phase +, antiphase −), over the largest amplitude."""
    Xm = np.asarray(X).reshape(basis.n_rows, basis.n_dof)
    z = Xm[basis.cos_row(1)] - 1j * Xm[basis.sin_row(1)]
    ref = z[np.argmax(np.abs(z))]
    return np.real(z * np.conj(ref) / abs(ref)) / abs(ref)


def find_pair(cat):
    """The branches of Figs 9.11–9.12 in ``cat`` (a dict): ``A``, ``B`` (branches), ``lap_A``, ``lap_B`` (the
    indices of one lap: up to the :func:`~hbjax.studies.isolas.symmetric_period` of a branch closed modulo symmetry,
    else all), ``found`` (a closed pair with exactly the thesis's counts), ``n_closed_pairs`` (such pairs among the
    branches the tracer reports closed), ``table`` (per unique branch: counts, fractions, period), ``gaps`` (per
    point of A's lap: relative Ũ_max gap to B at the same ξ1)."""
    from ...studies.isolas import symmetric_period

    rows = {k: [] for k in ("id", "closed", "period", "n_min", "n_max", "fraction_A", "fraction_B")}
    counts, period = {}, {}
    for b in cat.unique:
        c = _counts(cat.basis, b)
        counts[b.id] = c
        fa, fb = _fraction(c, SET_A), _fraction(c, SET_B)
        if max(fa, fb) >= CANDIDATE_FRACTION:  # the period costs ~1 s a branch: candidates only
            p = symmetric_period(cat.basis, b, group=cat.group)
            period[b.id] = p if p is not None else (len(b.y) - 1 if b.closed else None)
        for k, v in (("id", b.id), ("closed", b.closed), ("n_min", c.min()), ("n_max", c.max()),
                     ("fraction_A", fa), ("fraction_B", fb),
                     ("period", np.nan if b.id not in period else -1 if period[b.id] is None else period[b.id])):
            rows[k].append(float(v))
    table = {k: np.asarray(v, float) for k, v in rows.items()}
    ids = {b.id: b for b in cat.unique}

    def lap(b):
        p = period.get(b.id)
        return np.arange(len(b.y) if p is None else p + 1)

    def exact(b, want, closed):
        return closed(b) and set(counts[b.id][lap(b)].tolist()) == set(want)

    def by_tracer(b):
        return b.closed

    def modulo_symmetry(b):
        return period.get(b.id) is not None

    n_closed_pairs = (sum(exact(b, SET_A, by_tracer) for b in cat.unique)
                      * sum(exact(b, SET_B, by_tracer) for b in cat.unique))
    closed_a = [b for b in cat.unique if b.id in period and exact(b, SET_A, modulo_symmetry)]
    closed_b = [b for b in cat.unique if b.id in period and exact(b, SET_B, modulo_symmetry)]
    found = bool(closed_a and closed_b)
    if found:
        cand_a, cand_b = closed_a, closed_b
    else:
        fa, fb = table["fraction_A"], table["fraction_B"]
        cand_a = [ids[int(i)] for i, f in zip(table["id"], fa) if f >= CANDIDATE_FRACTION] or [ids[int(table["id"][np.argmax(fa)])]]
        cand_b = [ids[int(i)] for i, f in zip(table["id"], fb) if f >= CANDIDATE_FRACTION] or [ids[int(table["id"][np.argmax(fb)])]]
    best = None
    for a in cand_a:
        for b in cand_b:
            if a.id == b.id:
                continue
            la = lap(a)
            g = np.array([_crossing(b, float(a.param[i]), float(a.U_max[i]))[0] for i in la])
            key = np.sort(g)[min(3, len(g) - 1)]  # four close points, not one accidental crossing
            if best is None or key < best[0]:
                best = (key, a, b, g)
    _, A, B, gaps = best
    return {"A": A, "B": B, "lap_A": lap(A), "lap_B": lap(B), "found": found, "n_closed_pairs": n_closed_pairs,
            "closed_A": len(closed_a), "closed_B": len(closed_b), "period_A": period.get(A.id),
            "period_B": period.get(B.id), "table": table, "gaps": gaps}


def _marked_points(cat, fp):
    """The points marked in Figs 9.11–9.12, re-solved: four of branch A where it comes closest to B (labels 1–4)
    and four far from them (5–8), B at those ξ1 (11–14) and four more of B (15–18); returns their table (ξ1, ω,
    Ũ_max, the stored Ũ_max, vibrating masses, energies ``u*`` and shapes ``s*`` per mass), the energy vectors and
    the canonical phase patterns."""
    from ...studies.isolas import canonical_pattern, energy_shares, localisation_pattern, u_max

    A, B, gaps, basis = fp["A"], fp["B"], fp["gaps"], cat.basis
    scale = (np.ptp(np.concatenate([A.param, B.param])), np.ptp(np.concatenate([A.U_max, B.U_max])))
    paired = _spread(A, fp["lap_A"][np.argsort(gaps)], 4, 0.03, scale)  # where A comes closest to B
    a_rest = _farthest(A, fp["lap_A"], 4, paired, scale)
    b_pts, b_idx = [], []
    for i in paired:
        _, y, j = _crossing(B, float(A.param[i]), float(A.U_max[i]))
        b_pts.append(y)
        b_idx.append(j)
    b_rest = _farthest(B, fp["lap_B"], 4, b_idx, scale)
    points = ([(k + 1, A, A.y[i], A.U_max[i]) for k, i in enumerate(paired)]
              + [(k + 5, A, A.y[i], A.U_max[i]) for k, i in enumerate(a_rest)]
              + [(k + 11, B, y, np.nan) for k, y in enumerate(b_pts)]
              + [(k + 15, B, B.y[i], B.U_max[i]) for k, i in enumerate(b_rest)])
    cols = {k: [] for k in ("label", "branch", "xi1", "omega", "U_max", "U_stored", "n_vibrating", "converged")}
    us, shapes, patterns = [], [], []
    for lab, br, y, u_stored in points:
        X, om, ok = _resolve(cat, y)
        patterns.append(canonical_pattern(localisation_pattern(basis, X, VIB_TOL), cat.group))
        u = energy_shares(basis, X)
        for k, v in (("label", lab), ("branch", br.id), ("xi1", y[-1]), ("omega", om), ("U_max", u_max(basis, X)),
                     ("U_stored", u_stored), ("n_vibrating", np.sum(u >= VIB_TOL)), ("converged", ok)):
            cols[k].append(float(v))
        us.append(u)
        shapes.append(_shape(basis, X))
    pts = {k: np.asarray(v, float) for k, v in cols.items()}
    n = basis.n_dof
    pts.update({f"u{j + 1}": np.asarray(us)[:, j] for j in range(n)})
    pts.update({f"s{j + 1}": np.asarray(shapes)[:, j] for j in range(n)})
    return pts, us, patterns


def _closure_claims(cat, fp, where):
    """For each of the pair's branches that the tracer left open but that comes back onto its own symmetry orbit
    (``period_A``/``period_B``): the claim that it is an isola modulo symmetry, checked by re-solving its point 0 and
    its point p at one ξ1 (their symmetric distance is 0 for a closed isola)."""
    from ...studies.isolas import symmetric_distance

    closure = []
    for name, b, p in (("A", fp["A"], fp["period_A"]), ("B", fp["B"], fp["period_B"])):
        if p is None or b.closed:
            continue
        y_p = np.array(b.y[p])
        y_p[-1] = b.param[0]  # both at the first point's ξ1: a closed isola gives the image of the same solution
        X0, X1 = _resolve(cat, b.y[0])[0], _resolve(cat, y_p)[0]
        closure.append(Claim(f"9.11-{name}-closed", where, "In this case the two patterns have both a figure eight "
                             "shape", f"branch {name} = {b.id} (open: max_points) back on its own D_12 orbit after {p} "
                             "stored points: symmetric distance of its point 0 and its point p, both re-solved at ξ1 of "
                             "point 0, over |X_0|", symmetric_distance(cat.basis, X0, X1, cat.group) / np.linalg.norm(X0),
                             check=0.0, check_abs=True, check_tol=1e-6, check_how="0 for a closed isola (Newton at 1e-10)",
                             note="so an isola modulo symmetry, not flagged closed by the tracer"))
    return closure


def _pairs(small):

    cat, _ = full_catalogue(progress=None)  # small settings too: the stored catalogue, the search is seconds
    fp = find_pair(cat)
    A, B, found, cand, gaps = fp["A"], fp["B"], fp["found"], fp["table"], fp["gaps"]
    basis = cat.basis
    pts, us, patterns = _marked_points(cat, fp)
    pr = {k: [] for k in ("a", "b", "xi1", "U_a", "U_b", "gap", "n_a", "n_b", "d_perm", "d_sym", "d_swap", "swap")}
    for k in range(4):
        ia, ib = k, 8 + k
        dp, ds, dw, sw = energy_distances(us[ia], us[ib])
        Ua, Ub = pts["U_max"][ia], pts["U_max"][ib]
        for c, v in (("a", pts["label"][ia]), ("b", pts["label"][ib]), ("xi1", pts["xi1"][ia]), ("U_a", Ua),
                     ("U_b", Ub), ("gap", abs(Ub - Ua) / Ua), ("n_a", pts["n_vibrating"][ia]),
                     ("n_b", pts["n_vibrating"][ib]), ("d_perm", dp), ("d_sym", ds), ("d_swap", dw), ("swap", sw + 1)):
            pr[c].append(float(v))
    pairs = {k: np.asarray(v, float) for k, v in pr.items()}
    pairs["same_pattern"] = np.array([float(patterns[k] == patterns[8 + k]) for k in range(4)])
    # the background: the catalogue's curves inside the window of the two branches (the full diagram is `isolas`)
    d = branch_curves(cat)
    x0, x1 = min(A.param.min(), B.param.min()), max(A.param.max(), B.param.max())
    y0, y1 = min(A.U_max.min(), B.U_max.min()), max(A.U_max.max(), B.U_max.max())
    pad_x, pad_y = 0.1 * (x1 - x0), 0.1 * (y1 - y0)
    keep = ~np.isfinite(d["xi1"]) | ((d["xi1"] > x0 - pad_x) & (d["xi1"] < x1 + pad_x)
                                     & (d["U_max"] > y0 - pad_y) & (d["U_max"] < y1 + pad_y))
    background = {k: v[keep] for k, v in d.items()}
    cnt_a, cnt_b = _counts(basis, A), _counts(basis, B)
    tables = {"points": pts, "pairs": pairs, "branches": branch_curves(cat, [A, B]), "background": background,
              "candidates": cand}
    # the independent references: the catalogue's own records (full-resolution points, first-harmonic classification)
    meta = json.loads((CATALOGUE_DIR / "catalogue.json").read_text())
    rec = {r["id"]: r for r in meta["branches"]}
    closed_rec = [r for r in meta["branches"] if r["closed"] and r["duplicate_of"] is None]
    n_pairs_rec = (sum(tuple(r["n_vibrating"]) == SET_A for r in closed_rec)
                   * sum(tuple(r["n_vibrating"]) == SET_B for r in closed_rec))
    size = "stored (1, 3) catalogue of the 12-ring (interrupted: not exhausted)"
    where, where12 = "§9.4.6 (Fig 9.11)", "§9.4.6 (Fig 9.12)"
    how_rec = "the branch's record in ring-h13/catalogue.json (every traced point, first-harmonic amplitudes)"
    stored = np.isfinite(pts["U_stored"])
    gap_min = float(np.min(gaps))
    same_n = int(np.sum(pairs["n_a"] == pairs["n_b"]))
    perm = int(np.sum(pairs["d_perm"] <= SAME_TOL))
    swap = int(np.sum(pairs["d_swap"] <= SAME_TOL))
    sym = int(np.sum(pairs["d_sym"] <= SAME_TOL))
    closure = _closure_claims(cat, fp, where)

    def kind(b, p):
        return "closed" if b.closed else (f"open, closed modulo symmetry after {p} stored points" if p is not None
                                          else "open")

    pick = (f"closed isolas {A.id} and {B.id}" if found else "not found in the stored catalogue; drawn: the closest "
            "candidates") + f": A = {A.id} ({kind(A, fp['period_A'])}), B = {B.id} ({kind(B, fp['period_B'])})"
    claims = [
        Claim("9.11-pair-found", where, "The isola of solutions drawn with a thin solid line connects solutions "
              "localised on two masses with others localised on three masses [...] The thick solid line isola, instead, "
              "links solutions with three vibrating masses with others with four vibrating masses",
              f"pairs of branches the tracer closed with counts exactly {{2, 3}} and {{3, 4}}, {size}",
              fp["n_closed_pairs"], check=n_pairs_rec, check_abs=True, check_tol=0, check_how=how_rec, note=pick),
        Claim("9.11-pair-found-sym", where, "In this case the two patterns have both a figure eight shape",
              "the same, counting branches closed modulo the ring's symmetry (an open branch that returns onto a "
              "symmetric image of itself): {2, 3} isolas × {3, 4} isolas", fp["closed_A"] * fp["closed_B"],
              note=f"{fp['closed_A']} × {fp['closed_B']}" + ("" if found else ": not found in the stored catalogue")),
    ] + closure + [
        Claim("9.11-A-min", where, "connects solutions localised on two masses with others localised on three masses",
              f"fewest vibrating masses (ũ_i ≥ {VIB_TOL:g}) on branch A = {A.id}", cnt_a.min(), thesis=2, thesis_tol=0,
              check=rec[A.id]["n_vibrating"][0], check_abs=True, check_tol=0, check_how=how_rec),
        Claim("9.11-A-max", where, "connects solutions localised on two masses with others localised on three masses",
              f"most vibrating masses on branch A = {A.id}", cnt_a.max(), thesis=3, thesis_tol=0,
              check=rec[A.id]["n_vibrating"][1], check_abs=True, check_tol=0, check_how=how_rec),
        Claim("9.11-B-min", where, "links solutions with three vibrating masses with others with four vibrating masses",
              f"fewest vibrating masses on branch B = {B.id}", cnt_b.min(), thesis=3, thesis_tol=0,
              check=rec[B.id]["n_vibrating"][0], check_abs=True, check_tol=0, check_how=how_rec),
        Claim("9.11-B-max", where, "links solutions with three vibrating masses with others with four vibrating masses",
              f"most vibrating masses on branch B = {B.id}", cnt_b.max(), thesis=4, thesis_tol=0,
              check=rec[B.id]["n_vibrating"][1], check_abs=True, check_tol=0, check_how=how_rec,
              note=f"{100 * _fraction(cnt_b, SET_B):.1f} % of its stored points carry 3 or 4"),
        Claim("9.11-approach", where, "The two branches are very close together but are not coincident",
              f"smallest relative gap |ΔŨ_max|/Ũ_max between branches {A.id} and {B.id} at the same ξ1 "
              "(stored points of A against B interpolated)", gap_min,
              note="not coincident: > 0" if gap_min > 0 else "coincident somewhere"),
        Claim("9.11-resolve", where, "the points marked with squares/circles in Fig. 9.11",
              f"Σ Ũ_max of the {int(stored.sum())} marked stored points, re-solved by Newton (harmonics (1, 3), "
              f"float64; {int(pts['converged'].sum())} of {len(pts['label'])} marked points converged)",
              np.sum(pts["U_max"][stored]), check=np.sum(pts["U_stored"][stored]), check_tol=1e-5,
              check_how="the stored catalogue's Ũ_max (float32)",
              note=f"largest relative difference {np.max(np.abs(pts['U_max'][stored] / pts['U_stored'][stored] - 1)):.1e}"),
        Claim("9.12-same-count", where12, "The solutions (18-4) (11-5) (12-6) (13-7) have the same number of masses "
              "involved in the vibration", "pairs (of 4) with the same number of vibrating masses", same_n,
              thesis=4, thesis_tol=0,
              check=sum(len(patterns[k]) - patterns[k].count("0") == len(patterns[8 + k]) - patterns[8 + k].count("0")
                        for k in range(4)), check_abs=True, check_tol=0,
              check_how="the same count from the first-harmonic amplitudes r_i²/max r² ≥ 0.05 (localisation_pattern)"),
        Claim("9.11-shape", where, "The solutions (18-4) (11-5) (12-6) (13-7) have the same number of masses involved "
              "in the vibration, but with a different shape", "pairs (of 4) whose phase patterns differ modulo the "
              "ring's symmetry and the sign (first harmonic, quarter-period sectors)", 4 - int(pairs["same_pattern"].sum()),
              thesis=4, thesis_tol=0, note="patterns: " + ", ".join(f"{patterns[k]} / {patterns[8 + k]}" for k in range(4))),
        Claim("9.12-energy", where12, "even if the overall energy of the solutions (in pairs) is broadly the same",
              "largest relative Ũ_max gap within a pair (same ξ1, re-solved)", np.max(pairs["gap"]), thesis=0,
              thesis_tol=ENERGY_TOL, note=f"read as within {100 * ENERGY_TOL:g} %"),
        Claim("9.12-permutation", where12, "it is just distributed differently among the masses due to the different "
              "shape", f"pairs (of 4) whose ũ vectors are a permutation of each other (sorted, max |Δũ| ≤ {SAME_TOL:g})",
              perm, thesis=4, thesis_tol=0, note="d_perm per pair: " + ", ".join(f"{v:.3f}" for v in pairs["d_perm"])),
        Claim("9.12-swap", where12, "if in the subplot 18 of Fig. 9.12 the mass 7 is exchanged with the mass 8 the "
              "same distribution that appears in the subplot 4 is obtained, and the same reasoning can be done for the "
              "other three pairs", f"pairs (of 4) mapped onto each other by a ring symmetry and one exchange of two "
              f"adjacent masses (max |Δũ| ≤ {SAME_TOL:g})", swap, thesis=4, thesis_tol=0,
              note="d_swap per pair: " + ", ".join(f"{v:.3f}" for v in pairs["d_swap"])
              + f"; by a ring symmetry alone: {sym} (d_sym " + ", ".join(f"{v:.3f}" for v in pairs["d_sym"]) + ")"),
    ]
    return tables, claims


def _draw_pairs(t):
    from matplotlib.figure import Figure

    pts, br = t["points"], t["branches"]
    fig = Figure(figsize=(17, 7.2))
    gs = fig.add_gridspec(4, 12, width_ratios=[1.1] * 3 + [0.45] + [1] * 8, hspace=0.85, wspace=0.45)
    a = fig.add_subplot(gs[:, :3])
    bg = t["background"]
    a.plot(bg["xi1"], bg["U_max"], color="0.85", lw=0.5)
    ids = br["id"][np.isfinite(br["id"])]
    first = ids[0]
    a.plot(br["xi1"], np.where(br["id"] == first, br["U_max"], np.nan), "k-", lw=0.9, label=f"A: branch {first:.0f}")
    a.plot(br["xi1"], np.where(br["id"] != first, br["U_max"], np.nan), "-", color="tab:blue", lw=2.2,
           label=f"B: branch {ids[-1]:.0f}")
    for j, lab in enumerate(pts["label"]):
        on_a = pts["branch"][j] == first
        a.plot(pts["xi1"][j], pts["U_max"][j], "o" if on_a else "s", mfc="none", color="tab:red", ms=6)
        a.annotate(f"{lab:.0f}", (pts["xi1"][j], pts["U_max"][j]), xytext=(4, 3 if on_a else -9),
                   textcoords="offset points", fontsize=7, color="tab:red")
    style(a, "ξ1 (–)", r"$\tilde U_{\max}$ (–)", "Fig 9.11: branches A (thin) and B (thick); pairs (1, 11) … (4, 14)", fontsize=7)
    a.title.set_fontsize(9)
    n = sum(k.startswith("u") and k[1:].isdigit() for k in pts)
    order = list(range(4)) + list(range(8, 12)) + list(range(4, 8)) + list(range(12, 16))  # pairs side by side
    for slot, j in enumerate(order):
        row, col = slot // 8, 4 + slot % 8
        for kind, r in (("s", row), ("u", row + 2)):
            ax = fig.add_subplot(gs[r, col])
            v = np.array([pts[f"{kind}{i + 1}"][j] for i in range(n)])
            ax.bar(np.arange(1, n + 1), v, color="k" if pts["branch"][j] == first else "tab:blue")
            ax.set_ylim((-1.05, 1.05) if kind == "s" else (0, 1.05))
            ax.set_title(f"{pts['label'][j]:.0f}: ξ1 = {pts['xi1'][j]:.3f}" if kind == "s" else
                         rf"{pts['label'][j]:.0f}: $\tilde u_i$, n = {pts['n_vibrating'][j]:.0f}", fontsize=6)
            ax.tick_params(labelsize=5)
            if slot % 8 == 0:
                ax.set_ylabel("shape\n(1st harmonic)" if kind == "s" else
                              "Fig 9.12: " + r"$\tilde u_i$" + "\n(eq 9.14)", fontsize=7)
    return fig


register("fig9.11-9.12", 9, "Figs 9.11–9.12: two figure-eight isolas (2↔3 and 3↔4 masses) and the energy per mass",
         "Fig 9.11 Left: two solution branches (Figure 9.9 (c)) in the plane (Ũ_max, ξ1). On each trajectory eight "
         "points are marked and labelled with a number. For each number the corresponding bar plot shows the shape of "
         "the vibration. Fig 9.12: Dimensionless energy plotted for each solution marked with the corresponding number "
         "from Figure 11.", draw=_draw_pairs,
         remark=("**Which branches.** Counting a mass as vibrating when ũ_i ≥ 0.05 (eq 9.14), the stored (1, 3) catalogue "
                 "has no branch the tracer closed with counts {2, 3} or {3, 4} (its closed isolas sit at fixed counts 2, "
                 "4, 5, 12), so the thesis's pair is **not found in the stored catalogue** (which is not exhausted: 122 "
                 "branch-point sides pending). The closest candidates: A = branch 59 (switched from the closed 2-mass "
                 "isola 43), counts {2, 3}; it stopped at max_points but is an isola modulo the ring's symmetry: after "
                 "69 stored points it is back on the D_12 orbit of its first point (re-solved: distance 1e-8 of |X|) and "
                 "retraces itself, a figure eight in the (ξ1, Ũ_max) plane from Ũ_max ≈ 0.004 to 0.089 between ξ1 ≈ "
                 "0.03 and 0.2. B = branch 44 (switched from the 2-mass branch 28), open, 97.5 % of its points on 3 or "
                 "4 masses but 4 points on 5. The two run within 0.02–0.4 % in Ũ_max of each other at the same ξ1 along "
                 "the right side of the figure eight (pairs at ξ1 = 0.136–0.194): the thesis's \"very close together but not "
                 "coincident\". **Pairs.** At four such ξ1 both carry 3 vibrating masses (the thesis: the same number) "
                 "with a different phase pattern (first-harmonic phases in quarter periods against the strongest mass, "
                 "modulo symmetry: A `+ + j`, B `+ − i`), Ũ_max equal within 0.4 %. Their energy vectors are **not** permutations of each "
                 "other within 0.05: sorted, they differ by 0.052–0.088 (ũ of the three masses: A 1, 0.80–0.86, 1; "
                 "B 0.86–0.90, 0.91–0.95, 1); the best ring symmetry alone leaves 0.096–0.144, a symmetry and one exchange "
                 "of adjacent masses (the thesis's \"mass 7 exchanged with mass 8\") reaches the sorted bound, i.e. "
                 "it is the best permutation, but the distributions are similar, not equal. We refute the exact "
                 "permutation for this pair, at this tolerance; the thesis's pair (one harmonic, its own branches) "
                 "may differ."))(_pairs)
