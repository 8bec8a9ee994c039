r"""Chapter 9, §9.4.4 (Figs 9.5, 9.8): the one-harmonic snaking catalogue of issue 33 against the thesis's 53.

The catalogue (:func:`hbjax.thesis.ch9_ring.catalogue.snaking_catalogue`): the 12-ring at H = 1, ξ1 ∈ [0, 0.2025],
from the step seeds of Fig 9.5, switching only onto single-cluster branches, to exhaustion. Two readings of the
rule's phase condition are run:

* ``in_anti`` — the issue's rule: adjacent vibrating masses in phase or anti-phase (within 45°);
* ``quarter`` — adjacent vibrating masses locked at a multiple of a quarter period (within 22.5°). With one
  harmonic the ring's neighbours lock a quarter period apart: the velocity-only nonlinearity gives no
  amplitude-dependent frequency, so the averaged phase equations φ̇_i ∝ -Σ_j (r_j/r_i) cos(φ_j - φ_i) equalise
  the masses' frequencies only with cos Δφ = 0 between neighbours of a block longer than two (Newton from the
  anti-continuum ``+ − +`` lands on ``+ j +``, Δφ = 90.000°); in-phase / anti-phase blocks of k ≥ 3 masses do
  not exist at H = 1, so the issue's rule keeps only k = 1, 2 and the whole ring.

The full run loads the stored catalogues (journal and branches) from ``docs/reproduction/snaking-h1-<rule>/``
(computing and storing them when absent); the small run computes the CI-size catalogue (4 masses, issue's rule).
Independent check of the count: the branches recounted with the isola tracer's pairwise polyline test
(:func:`hbjax.studies.isolas.on_branch` both ways, every group element), not the canonical keys.
"""

from __future__ import annotations

import tempfile
from collections import Counter
from pathlib import Path

import numpy as np

from ..registry import Claim, figure, register, style

__all__ = ["STORE", "full_catalogues", "recount_pairwise", "h13_verdicts"]

#: where the full runs' catalogues are stored (one directory per reading of the rule)
STORE = Path(__file__).resolve().parents[3] / "docs" / "reproduction"
RULES = ("in_anti", "quarter")


def _seed_patterns(rule, n):
    from .study import block_patterns

    return block_patterns(n, ("in_phase", "alternating") if rule == "in_anti" else
                          ("in_phase", "alternating", "quadrature", "travelling"))


def _run(rule, out, progress=print):
    from ...models.ring import ring
    from .catalogue import snaking_catalogue, step_seeds
    from .patterns import QUARTER

    m = ring(n=12, xi1=0.1)
    if rule == "quarter":
        _, seeds = step_seeds(m, ("in_phase", "alternating", "quadrature", "travelling"))
        return snaking_catalogue(m, seeds, out=out, batch=8, phases=QUARTER, phase_tol_deg=22.5, progress=progress)
    _, seeds = step_seeds(m)
    return snaking_catalogue(m, seeds, out=out, batch=8, progress=progress)


def full_catalogues(progress=print) -> dict:
    """The two stored 12-ring catalogues (computed into ``STORE/snaking-h1-<rule>`` when absent: resumable)."""
    from .catalogue import SnakingCatalogue

    out = {}
    for rule in RULES:
        d = STORE / f"snaking-h1-{rule}"
        cat = SnakingCatalogue.load(d) if (d / "catalogue.json").exists() else None
        if cat is None or cat.pending:
            cat = _run(rule, d, progress)
        out[rule] = cat
    return out


def recount_pairwise(cat, tol: float = 0.015) -> int:
    """Distinct branches among the kept non-exit ones by the pairwise polyline test (both ways)."""
    from ...studies.isolas import on_branch

    kept = []
    for b in (b for b in cat.branches if not b.exit):
        s = np.unique(np.linspace(0, len(b.y) - 1, min(8, len(b.y))).astype(int))
        same = False
        for k in kept:
            ks = np.unique(np.linspace(0, len(k.y) - 1, min(8, len(k.y))).astype(int))
            if (on_branch(cat.basis, b.X[s], b.param[s], k.X, k.param, tol)[0]
                    or on_branch(cat.basis, k.X[ks], k.param[ks], b.X, b.param, tol)[0]):
                same = True
                break
        if not same:
            kept.append(b)
    return len(kept)


def h13_verdicts(cat, xi1: float = 0.1) -> dict:
    """Every crossing of ξ1 by a kept non-exit branch, re-solved on harmonics (1, 3) (Newton from the one-harmonic
    state embedded) and analysed by Hill's method (1, 3): per state the branch, n_vibrating, U_max at H = 1 and
    (1, 3), the largest |μ| and the verdicts (H = 1 Hill, stored; (1, 3) Hill), the distance of the (1, 3)
    state's first harmonic from the H = 1 state (time-averaged norm)."""
    from ..._residual import make_basis
    from ..._results import RESULTS
    from ..._solve import solve
    from ..._stability._hill import floquet
    from ...fourier import embed
    from ...models.ring import ring
    from ...studies.isolas import u_max
    from .patterns import classify

    m = ring(n=cat.basis.n_dof, xi1=xi1)
    b13 = make_basis(m, (1, 3))
    rows = {k: [] for k in ("branch", "n_vibrating", "U_max_h1", "U_max_h13", "mu_h13", "stable_h1", "stable_h13",
                            "converged", "shift")}
    for b in (b for b in cat.branches if not b.exit):
        lam = b.param
        a, c = lam[:-1] - xi1, lam[1:] - xi1
        for i in np.flatnonzero(((a <= 0) & (c > 0)) | ((a >= 0) & (c < 0))):  # each crossing once
            w = 0.0 if lam[i + 1] == lam[i] else (xi1 - lam[i]) / (lam[i + 1] - lam[i])
            y = (1 - w) * b.y[i] + w * b.y[i + 1]
            sol = solve(m, omega=float(y[-2]), harmonics=(1, 3), guess=embed(cat.basis, b13, y[:-2]), warn=False)
            ok = int(sol.status) == RESULTS.CONVERGED
            X13 = np.asarray(sol.X)
            fl = floquet(sol) if ok else None
            n = cat.basis.n_dof
            X1 = y[:-2].reshape(cat.basis.n_rows, n)[[cat.basis.cos_row(1), cat.basis.sin_row(1)]]
            first = X13.reshape(b13.n_rows, n)[[b13.cos_row(1), b13.sin_row(1)]] if ok else np.full_like(X1, np.nan)
            rows["branch"].append(b.id)
            rows["n_vibrating"].append(classify(cat.basis, y[:-2]).n_vibrating)
            rows["U_max_h1"].append(float(u_max(cat.basis, y[:-2])))
            rows["U_max_h13"].append(float(u_max(b13, X13)) if ok else np.nan)
            rows["mu_h13"].append(float(np.max(np.abs(np.asarray(fl.multipliers)))) if ok else np.nan)
            rows["stable_h1"].append(float(bool(b.stable[i]) and bool(b.stable[i + 1])))
            rows["stable_h13"].append(float(bool(fl.stable)) if ok else np.nan)
            rows["converged"].append(float(ok))
            rows["shift"].append(float(np.sqrt(0.5 * np.sum((first - X1) ** 2))))
    return {k: np.asarray(v, float) for k, v in rows.items()}


def seed_branches(cat, patterns) -> dict:
    """Per step seed (``patterns``, in seed order): its number of vibrating masses k and the kept branch it lies on
    (−1: none; the reason is in ``cat.seeds_skipped``)."""
    by_seed = {b.origin.get("seed"): b.id for b in cat.branches if b.origin["kind"] == "seed"}
    out = {"seed": [], "k": [], "branch": [], "exit": []}
    ids = {b.id: b for b in cat.branches}
    for i, p in enumerate(patterns):
        why = cat.seeds_skipped.get(i, "")
        bid = by_seed.get(i, int(why.split()[-1]) if why.startswith("on branch") else -1)
        out["seed"].append(i)
        out["k"].append(len(p) - p.count("0"))
        out["branch"].append(bid)
        out["exit"].append(float(ids[bid].exit) if bid >= 0 else np.nan)
    return {k: np.asarray(v, float) for k, v in out.items()}


def _classified(cat) -> dict:
    """Per kept non-exit branch id, the patterns of its points under the catalogue's own rule settings."""
    from .patterns import classify

    from ...studies.isolas import SymmetryGroup

    how = {k: (tuple(v) if k == "phases" else v) for k, v in cat.settings.items()
           if k in ("vib_frac", "phase_tol_deg", "phases")}
    if "group" in cat.settings:
        how["group"] = SymmetryGroup.from_record(cat.settings["group"])
    return {b.id: [classify(cat.basis, x, **how) for x in b.X] for b in cat.branches if not b.exit}


def _ks_inside(pats) -> set:
    """The numbers of vibrating masses of the single-cluster states of the kept branches (a seed's branch cut by
    the rule ends on its first point outside the class: that point is left out)."""
    return {p.n_vibrating for ps in pats.values() for p in ps if p.single_cluster}


def _tables(cat):
    br = [b for b in cat.branches]
    rows = {"id": [b.id for b in br], "exit": [float(b.exit) for b in br], "closed": [float(b.closed) for b in br],
            "n_vib_min": [b.n_vibrating[0] for b in br], "n_vib_max": [b.n_vibrating[1] for b in br],
            "xi1_min": [float(b.param.min()) for b in br], "xi1_max": [float(b.param.max()) for b in br],
            "U_max_min": [float(b.U_max.min()) for b in br], "U_max_max": [float(b.U_max.max()) for b in br],
            "n_points": [len(b.y) for b in br], "branch_points": [len(b.bp_y) for b in br]}
    curves = {k: [] for k in ("id", "xi1", "U_max", "exit")}
    for b in br:
        for k, v in (("id", np.full(len(b.y), b.id)), ("xi1", b.param), ("U_max", b.U_max),
                     ("exit", np.full(len(b.y), float(b.exit)))):
            curves[k] += list(v) + [np.nan]
    growth = {k: np.array([g[k] for g in cat.growth], float) for k in ("sides", "branches", "exits", "pending")} \
        if cat.growth else {"sides": np.zeros(0)}
    return ({k: np.asarray(v, float) for k, v in rows.items()}, {k: np.asarray(v, float) for k, v in curves.items()},
            growth)


def _patterns_note(cat, pats):
    """Kept branches by (range of vibrating masses, most frequent canonical pattern of their single-cluster states)."""
    by = Counter()
    for b in (b for b in cat.branches if not b.exit):
        inside = [p.key for p in pats[b.id] if p.single_cluster] or [p.key for p in pats[b.id]]
        by[(b.n_vibrating, Counter(inside).most_common(1)[0][0])] += 1
    return "; ".join(f"{lo}–{hi} masses, mostly {key}: {n}" for ((lo, hi), key), n in sorted(by.items()))


def _snaking(small):
    from .catalogue import ci_catalogue

    if small:
        with tempfile.TemporaryDirectory() as tmp:
            cats = {"in_anti": ci_catalogue(out=Path(tmp) / "ci")}
    else:
        cats = full_catalogues()
    size = "4-mass ring (CI size)" if small else "12-mass ring"
    tables, claims = {}, []
    for rule, cat in cats.items():
        rows, curves, growth = _tables(cat)
        tables[f"{rule}-branches"], tables[f"{rule}-diagram"] = rows, curves
        tables[f"{rule}-growth"] = growth
        s = cat.summary()
        kept = s["branches"] - s["exits"]
        classes = _classified(cat)
        words = ("adjacent vibrating masses in phase or anti-phase (the issue's rule)" if rule == "in_anti" else
                 "adjacent vibrating masses a multiple of a quarter period apart (the one-harmonic reading)")
        where = "§9.4.4 (Figs 9.5, 9.8)"
        claims += [
            Claim(f"9.8-snake-{rule}-branches", where, "In obtaining the snaking picture we found and plotted 53 isolas "
                  "and connecting branches", f"single-cluster branches, {size}, H = 1, ξ1 ∈ [0, 0.2025], {words}, "
                  f"modulo D_n × sign × time shift ({s['pending']} sides pending)", kept,
                  thesis=None if small else 53, thesis_tol=0, check=recount_pairwise(cat), check_abs=True,
                  check_tol=0, check_how="recount by the pairwise polyline test (both ways), not the keys",
                  note=_patterns_note(cat, classes)),
            Claim(f"9.8-snake-{rule}-exits", where, "(switched branches that leave the single-cluster class)",
                  f"exits (traced to their first point outside the class), {size}, {rule}", s["exits"]),
        ]
        pats = _seed_patterns(rule, cat.basis.n_dof)
        st = seed_branches(cat, pats)
        tables[f"{rule}-steps"] = st
        found = sorted({int(k) for k, b in zip(st["k"], st["branch"]) if b >= 0})
        blocks = "+ + +, + − +" if rule == "in_anti" else "+ + +, + − +, + i + j, + i − j"
        claims.append(Claim(
            f"9.5-steps-{rule}", "§9.4.3, Fig 9.5", "twelve 'steps' (corresponding to the number of oscillators) can be "
            "identified", f"step sizes k (vibrating masses) whose seed ({blocks} blocks, Newton at H = 1) lies on a "
            f"catalogued branch, {size}, {rule}",
            len(found), thesis=None if small else 12, thesis_tol=0,
            note="k = " + ", ".join(map(str, found)) + "; per seed (pattern → branch): " + ", ".join(
                f"{p.rstrip('0')} → {int(b) if b >= 0 else cat.seeds_skipped.get(i, '?')}"
                for i, (p, b) in enumerate(zip(pats, st["branch"])))))
        ks = sorted(_ks_inside(classes))
        claims.append(Claim(
            f"9.5-steps-{rule}-covered", "§9.4.3, Fig 9.5", "at the first step one mass is moving …, at the second step "
            "two masses are moving and so on up to the twelfth", f"numbers k of vibrating masses met by some state of a "
            f"kept single-cluster branch, {size}, {rule}", len(ks), thesis=None if small else cat.basis.n_dof,
            thesis_tol=0, note="k = " + ", ".join(map(str, ks))))
        v = h13_verdicts(cat)
        tables[f"{rule}-h13"] = v
        ok = v["converged"] == 1
        agree = int(np.sum(ok & (v["stable_h1"] == v["stable_h13"])))
        claims += [
            Claim(f"9.8-snake-{rule}-h13", where, "(stability of the catalogue's states with harmonics (1, 3))",
                  f"states where a kept branch crosses ξ1 = 0.1, re-solved on harmonics (1, 3): stable by Hill (1, 3), "
                  f"{size}, {rule}", int(np.sum(v["stable_h13"] == 1)),
                  note=f"{int(ok.sum())} of {v['branch'].size} crossings converged on (1, 3); H = 1 and (1, 3) "
                       f"verdicts agree on {agree}; stable at (1, 3) on branches "
                       + (", ".join(f"{int(b)} ({int(k)} masses)" for b, k, st in
                                    zip(v["branch"], v["n_vibrating"], v["stable_h13"]) if st == 1) or "none")),
            Claim(f"9.8-snake-{rule}-pending", where, "(the catalogue run to exhaustion)",
                  f"branch-point sides left unvisited, {size}, {rule} (sides: {s['followed']} followed, "
                  f"{s['known']} known, {s['failed']} failed)", s["pending"]),
        ]
    return tables, claims


def _draw(t):
    rules = [r for r in RULES if f"{r}-diagram" in t]
    fig, axs = figure(len(rules) + 1, w=5.4, h=4.2)
    for ax, rule in zip(axs, rules):
        d = t[f"{rule}-diagram"]
        ex = d["exit"] == 1
        ax.plot(d["xi1"], np.where(~ex | np.isnan(d["exit"]), d["U_max"], np.nan), "k-", lw=0.7, label="kept")
        ax.plot(d["xi1"], np.where(ex, d["U_max"], np.nan), "r-", lw=0.7, label="exits")
        n = int(np.sum(t[f"{rule}-branches"]["exit"] == 0))
        style(ax, "ξ1 (–)", "U_max (–)", f"{rule}: {n} single-cluster branches", fontsize=7)
    ax = axs[-1]
    for rule in rules:
        g = t[f"{rule}-growth"]
        if g["sides"].size:
            (ln,) = ax.plot(g["sides"], g["branches"], label=f"{rule}: branches")
            ax.plot(g["sides"], g["pending"], ":", color=ln.get_color(), label=f"{rule}: sides pending")
    style(ax, "sides visited", "count", "growth of the catalogues", fontsize=7)
    fig.tight_layout()
    return fig


register("snaking", 9, "Figs 9.5, 9.8: the one-harmonic snaking catalogue (single-cluster branches, to exhaustion)",
         "In obtaining the snaking picture we found and plotted 53 isolas and connecting branches (§9.4.4); the "
         "twelve steps of Fig 9.5 (one to twelve vibrating masses).", draw=_draw, drawn_in_thesis=True,
         remark=("**The rule** (issue 33): one harmonic, as the thesis; branches traced and switched inside ξ1 ∈ [0, "
                 "0.2025] (the bistability zone; cut at its edges); a switched branch is kept when its states stay "
                 "single-cluster — the vibrating masses (energy share ũ_i = x_max,i²/max x_max² > 0.05, eq 9.14) one "
                 "contiguous arc — else it is traced to its first point outside the class (an *exit*) and not "
                 "switched further; symmetry-unique modulo D_12 × sign × time shift by canonical pattern keys "
                 "(`hbjax.thesis.ch9_ring.patterns`). **The phase condition.** With one harmonic, adjacent vibrating "
                 "masses lock a quarter period apart: Newton from the anti-continuum + − + lands on + j + (Δφ = "
                 "90.000°), and in-phase or anti-phase blocks of three or more masses do not converge (the "
                 "velocity-only nonlinearity gives no amplitude-dependent frequency, so the averaged phase equations "
                 "equalise the masses' frequencies only with cos Δφ = 0 between neighbours). The issue's reading "
                 "(neighbours in phase or anti-phase, `in_anti`) therefore keeps only one, two and twelve vibrating "
                 "masses; the reading `quarter` (neighbours at a multiple of 90° ± 22.5°) is the one-harmonic "
                 "counterpart of the thesis's in/out-of-phase shapes and gives the figure-eight isolas between k and "
                 "k + 1 … k + 2 masses. **The open tree**: the same seeds, every located branch point switched, a "
                 "budget of sides; its growth curve is the last panel.")
         )(_snaking)

