r"""Chapter 9, §9.4.4: the open tree of issue 33 — the snaking catalogue's seeds with every located branch point
switched (no single-cluster rule), for a budget of sides; its growth by localisation pattern and where it would
end.

The run (:func:`hbjax.thesis.ch9_ring.catalogue.snaking_catalogue` with ``rule=False, max_sides=budget``) is
stored as its journal ``docs/reproduction/snaking-h1-open/catalogue.json`` (the branches' points are not
stored: the journal holds per branch its canonical pattern keys and ranges, per visited side its outcome and
the branch it found).

**Classes.** A branch's class is read from its canonical pattern keys (:mod:`.patterns`: one symbol per mass,
``0`` at rest, ``+ i - j`` the quarter-period sector of the phase): ``clusters`` — the largest number of
separate arcs of vibrating masses on the ring over its keys (1: single-cluster localised, the patterns of Figs
9.5 and 9.8); ``phases`` — ``±`` when every vibrating mass of every key is in phase or anti-phase with the
others, ``i/j`` when some key has a quarter-period sector; ``k`` — the largest number of vibrating masses along
it (from the journal). :func:`growth_by_class` counts the unique branches of each class against the sides
visited, from the journal's side log (a followed side creates the branch it names; the seeds' branches are
there at side 0).

**Where it would end** (:func:`end_estimate`). Visiting a side removes it from the queue; a followed side adds
the 2·b sides of the new branch's b located branch points: P(s + 1) = P(s) − 1 + 2 b f(s), f the fraction of
sides that find a new branch. The tree ends when P reaches 0, which needs the *branching ratio* 2 b̄ f below 1
on average. The estimate fits f(s) by least squares on a straight line over the last half of the visited
sides (b̄ the mean over the branches found there) and integrates P forward: when the fitted f falls, the end is
the first s with P(s) = 0 (f clipped at 0, after which the queue drains at one side per side) and the branches
then are F + ∫ f ds; when it does not fall the curve gives no end (reported as such).
"""

from __future__ import annotations

import json
import tempfile
from collections import Counter
from pathlib import Path

import numpy as np

from ..registry import Claim, figure, register, style

__all__ = ["JOURNAL", "key_class", "branch_classes", "growth_by_class", "end_estimate", "extrapolate", "write_diagram"]

#: the stored journal of the open tree
JOURNAL = Path(__file__).resolve().parents[3] / "docs" / "reproduction" / "snaking-h1-open" / "catalogue.json"
#: the budget of sides of the stored run (issue 33 asks for about 2 000)
BUDGET = 2000


def key_class(key: str) -> tuple[int, int, str]:
    """(vibrating masses, separate arcs of them on the ring, ``"±"`` or ``"i/j"``) of one pattern key."""
    vib = [c != "0" for c in key]
    n = len(vib)
    arcs = 1 if all(vib) else sum(vib[i] and not vib[i - 1] for i in range(n))
    return sum(vib), arcs, "i/j" if any(c in "ij" for c in key) else "±"


def branch_classes(meta: dict) -> list[dict]:
    """Per branch of the journal: ``id``, ``k`` (largest number of vibrating masses), ``clusters`` (largest number
    of arcs over its keys), ``phases`` (``"i/j"`` if any key has a quarter-period sector, else ``"±"``)."""
    out = []
    for r in meta["branches"]:
        cl = [key_class(k) for k in r["keys"]] or [(0, 0, "±")]
        out.append({"id": int(r["id"]), "k": int(r["n_vibrating"][1]), "clusters": max(c[1] for c in cl),
                    "phases": "i/j" if any(c[2] == "i/j" for c in cl) else "±"})
    return out


def _born(meta: dict) -> dict:
    """Branch id → the number of sides visited when it was stored (0 for the seeds' branches)."""
    born = {int(r["id"]): 0 for r in meta["branches"] if r["origin"]["kind"] == "seed"}
    for s, side in enumerate(meta["sides"], start=1):
        if side["outcome"] == "followed":
            born[int(side["target"])] = s
    return born


def growth_by_class(meta: dict) -> dict:
    """Unique branches against sides visited (0 … S), in total and per class: columns ``sides``, ``branches``,
    ``single_cluster``, ``multi_cluster``, ``in_anti`` (``±`` phases), ``quarter`` (``i/j``), ``k1_3``, ``k4_6``,
    ``k7_9``, ``k10_12`` (largest number of vibrating masses), ``pending`` (sides queued)."""
    born = _born(meta)
    S = len(meta["sides"])
    cls = branch_classes(meta)
    tests = {"branches": lambda c: True, "single_cluster": lambda c: c["clusters"] == 1,
             "multi_cluster": lambda c: c["clusters"] > 1, "in_anti": lambda c: c["phases"] == "±",
             "quarter": lambda c: c["phases"] == "i/j"}
    for lo in (1, 4, 7, 10):
        tests[f"k{lo}_{lo + 2}"] = lambda c, lo=lo: lo <= c["k"] <= lo + 2
    cols = {"sides": np.arange(S + 1, dtype=float)}
    for name, test in tests.items():
        hist = np.bincount([born[c["id"]] for c in cls if test(c)], minlength=S + 1)[: S + 1]
        cols[name] = np.cumsum(hist).astype(float)
    bps = {int(r["id"]): int(r["n_branch_points"]) for r in meta["branches"] if not r["exit"]}
    added = np.bincount([born[i] for i in bps], weights=[2 * bps[i] for i in bps], minlength=S + 1)[: S + 1]
    cols["pending"] = np.cumsum(added) - cols["sides"]
    return cols


def end_estimate(meta: dict, fit_from: float = 0.5, horizon: int = 2_000_000) -> dict:
    """Where the open tree would end (module docstring): ``f0``, ``slope`` (the fitted f(s) = f0 + slope·s over the
    sides from ``fit_from``·S on), ``b`` (mean branch points of the branches found there), ``ratio`` (2 b f at
    the last side, f clipped to [0, 1]), ``ends`` (whether P reaches 0 within ``horizon`` more sides of the
    recurrence P(s + 1) = P(s) − 1 + 2 b f(s)), ``sides_end`` and ``branches_end`` = F + Σ f (NaN when not)."""
    born = _born(meta)
    S = len(meta["sides"])
    followed = np.array([s["outcome"] == "followed" for s in meta["sides"]], float)
    s0 = int(fit_from * S)
    if S - s0 >= 2:
        slope, f0 = np.polyfit(np.arange(s0 + 1, S + 1, dtype=float), followed[s0:], 1)
    else:
        slope, f0 = 0.0, float(followed.mean()) if S else 0.0
    late = [int(r["n_branch_points"]) for r in meta["branches"] if born.get(int(r["id"]), 0) > s0 and not r["exit"]]
    b = float(np.mean(late)) if late else 0.0
    g = growth_by_class(meta)
    P, F = float(g["pending"][-1]), float(g["branches"][-1])
    return {"f0": float(f0), "slope": float(slope), "b": b, "pending": P, "branches": F, "sides": S,
            **extrapolate(P, F, S, float(f0), float(slope), b, horizon)}


def extrapolate(P: float, F: float, S: int, f0: float, slope: float, b: float, horizon: int = 2_000_000) -> dict:
    """The recurrence P(s + 1) = P(s) − 1 + 2 b f(s), F(s + 1) = F(s) + f(s), f(s) = clip(f0 + slope·s, 0, 1), from
    (P, F) at side S: ``ratio`` (2 b f(S + 1)), ``ends`` (P reaches 0 within ``horizon`` sides), ``sides_end``,
    ``branches_end`` (NaN when it does not end)."""
    f = np.clip(f0 + slope * np.arange(S + 1, S + horizon + 1, dtype=float), 0.0, 1.0)
    out = {"ratio": float(2 * b * f[0]), "ends": False, "sides_end": np.nan, "branches_end": np.nan}
    hit = np.flatnonzero(P + np.cumsum(2 * b * f - 1.0) <= 0)
    if P <= 0 or hit.size:
        n = 0 if P <= 0 else int(hit[0]) + 1
        out.update(ends=True, sides_end=float(S + n), branches_end=float(F + np.sum(f[:n])))
    return out


def write_diagram(run_dir, out=None, max_points: int = 60) -> Path:
    """The (ξ1, U_max) curves of an open-tree run's branches (``run_dir/branch_XXXX.npz``, the journal's
    branches), each thinned to at most ``max_points`` points, as ``diagram.npz`` next to the stored journal
    (columns ``id``, ``xi1``, ``U_max``, NaN between branches): the Fig 9.8-style picture of the tree."""
    run_dir = Path(run_dir)
    meta = json.loads((run_dir / "catalogue.json").read_text())
    cols = {"id": [], "xi1": [], "U_max": []}
    for r in meta["branches"]:
        with np.load(run_dir / f"branch_{r['id']:04d}.npz") as a:
            lam, U = a["y"][:, -1], a["U_max"]
        idx = np.unique(np.linspace(0, len(lam) - 1, min(max_points, len(lam))).astype(int))
        for k, v in (("id", np.full(idx.size, r["id"], float)), ("xi1", lam[idx]), ("U_max", U[idx])):
            cols[k] += list(v) + [np.nan]
    path = Path(out) if out is not None else JOURNAL.parent / "diagram.npz"
    np.savez_compressed(path, **{k: np.asarray(v, float) for k, v in cols.items()})
    return path


def _meta(small: bool) -> dict:
    if not small:
        if not JOURNAL.exists():
            raise FileNotFoundError(f"{JOURNAL}: the open tree's journal (run snaking_catalogue(..., rule=False, "
                                    f"max_sides={BUDGET}, out={JOURNAL.parent}) first)")
        return json.loads(JOURNAL.read_text())
    from ...models.ring import ring
    from .catalogue import snaking_catalogue, step_seeds

    m = ring(n=4, xi1=0.1)
    _, seeds = step_seeds(m, ("in_phase", "alternating", "quadrature", "travelling"))
    with tempfile.TemporaryDirectory() as tmp:
        snaking_catalogue(m, seeds, out=Path(tmp) / "open", rule=False, max_sides=30, max_points=300, batch=4,
                          progress=None)
        return json.loads((Path(tmp) / "open" / "catalogue.json").read_text())


def _open_tree(small):
    """The open tree (no rule): its journal's growth record and per-pattern counts (the branches are not loaded)."""
    meta = _meta(small)
    tables = {}
    g = meta["growth"]
    tables["open-growth"] = {k: np.array([r[k] for r in g], float) for k in ("sides", "branches", "pending", "seconds")}
    by = Counter((r["n_vibrating"][0], r["n_vibrating"][1]) for r in meta["branches"])
    tables["open-patterns"] = {"n_vib_min": np.array([k[0] for k in sorted(by)], float),
                               "n_vib_max": np.array([k[1] for k in sorted(by)], float),
                               "branches": np.array([by[k] for k in sorted(by)], float)}
    tables["open-classes"] = growth_by_class(meta)
    tables["open-fit"] = _fit_table(meta)
    dia = JOURNAL.parent / "diagram.npz"
    if not small and dia.exists():
        with np.load(dia) as a:
            tables["open-diagram"] = {k: a[k] for k in ("id", "xi1", "U_max")}
    s = meta["summary"]
    half = [r for r in g if r["sides"] >= g[-1]["sides"] / 2] if g else []
    rate = ((half[-1]["branches"] - half[0]["branches"]) / max(half[-1]["sides"] - half[0]["sides"], 1)) if half else 0
    size = "4-mass ring (CI size)" if small else "12-mass ring"
    where = "§9.4.4 (Figs 9.5, 9.8)"
    claims = [
        Claim("9.8-open-branches", where, "In obtaining the snaking picture we found and plotted 53 isolas and "
              "connecting branches", f"the open tree (every located branch point switched, no rule), {size}, H = 1: "
              f"symmetry-unique branches after {s['sides']} sides ({s['pending']} pending, {s['seconds']:.0f} s)",
              s["branches"], note="by vibrating masses (min–max): " + ", ".join(
                  f"{a}–{b}: {n}" for (a, b), n in sorted(by.items()))),
        Claim("9.8-open-rate", where, "(does the open tree end?)", f"new branches per side visited over the second "
              f"half of the budget, {size}", rate, note="pending sides grow with the sides visited: "
              + ", ".join(f"{r['sides']}: {r['pending']}" for r in g[:: max(1, len(g) // 6)])),
    ]
    return tables, claims + _class_claims(meta, tables["open-classes"], size, where)


def _fit_table(meta, window: int = 100) -> dict:
    """Per side: ``followed`` (1: it found a new branch), its running mean over ``window`` sides, the line that
    :func:`end_estimate` fits (NaN before the fitted half) and ``threshold`` 1/(2b̄), below which the queue
    shrinks."""
    S = len(meta["sides"])
    f = np.array([s["outcome"] == "followed" for s in meta["sides"]], float)
    w = max(1, min(window, S))
    run = np.convolve(f, np.ones(w) / w, mode="full")[:S] * w / np.minimum(np.arange(1, S + 1), w)
    est = end_estimate(meta)
    s = np.arange(1, S + 1, dtype=float)
    line = np.where(s > int(0.5 * S), est["f0"] + est["slope"] * s, np.nan)
    return {"sides": s, "followed": f, "running": run, "fit": line,
            "threshold": np.full(S, 1 / (2 * est["b"]) if est["b"] > 0 else np.nan)}


def _class_claims(meta, cl, size, where):
    """The growth by class, the side where the count passed 53, and the end estimate."""
    est = end_estimate(meta)
    last = {k: int(v[-1]) for k, v in cl.items()}
    past = np.flatnonzero(cl["branches"] >= 53)
    at53 = int(cl["sides"][past[0]]) if past.size else -1
    after = (f"the count passed 53 at side {at53} and was {last['branches']} at side {last['sides']}" if past.size
             else f"the count stayed below 53 ({last['branches']}) up to side {last['sides']}")
    def says(e, part):
        return (f"fitted on the {part}, f(s) = {e['f0']:.4f} {e['slope']:+.2e}·s gives an end after ≈ "
                f"{e['sides_end']:.0f} sides with ≈ {e['branches_end']:.0f} branches" if e["ends"] else
                f"fitted on the {part}, f(s) = {e['f0']:.4f} {e['slope']:+.2e}·s (2bf = {e['ratio']:.2f}) gives no "
                f"end within {2_000_000:,} more sides")

    late = end_estimate(meta, fit_from=0.75)
    end = says(est, "second half") + "; " + says(late, "last quarter")
    return [
        Claim("9.8-open-single-cluster", where, "In obtaining the snaking picture we found and plotted 53 isolas and "
              "connecting branches", f"the open tree's symmetry-unique branches whose every pattern key is one arc of "
              f"vibrating masses (single-cluster), {size}, after {last['sides']} sides", last["single_cluster"],
              note=f"several arcs: {last['multi_cluster']}; phases ± only: {last['in_anti']}, with quarter-period "
                   f"sectors (i/j): {last['quarter']}; largest number of vibrating masses 1–3: {last['k1_3']}, "
                   f"4–6: {last['k4_6']}, 7–9: {last['k7_9']}, 10–12: {last['k10_12']}"),
        Claim("9.8-open-53", where, "In obtaining the snaking picture we found and plotted 53 isolas and connecting "
              "branches", f"sides visited when the open tree's count of symmetry-unique branches first reached 53 "
              f"(−1: not reached), {size}", at53, note=after),
        Claim("9.8-open-ratio", where, "(does the open tree end?)", f"branching ratio 2·b·f at the last side: new "
              f"sides queued per side visited (the tree can end only below 1), {size}", est["ratio"],
              note=f"f = fraction of sides that find a new branch, fitted on a line over the second half "
                   f"(f0 = {est['f0']:.4f}, slope {est['slope']:+.3e} per side); b = {est['b']:.2f} located branch "
                   f"points per new branch there; {end}"),
    ]


def _draw_open(t):
    fig, axs = figure(2, 3, w=5.4, h=4.0)
    a, b, c, d, e, h = axs
    if "open-diagram" in t:
        dg = t["open-diagram"]
        a.plot(dg["xi1"], dg["U_max"], "k-", lw=0.4)
        style(a, "ξ1 (–)", "U_max (–)", f"the open tree: {int(t['open-classes']['branches'][-1])} branches "
              "(Fig 9.8 style)", legend=False)
    else:
        a.set_axis_off()
    g = t["open-growth"]
    b.plot(g["sides"], g["branches"], "k-", label="symmetry-unique branches")
    b.plot(g["sides"], g["pending"], "k:", label="sides pending")
    b.axhline(53, color="r", lw=0.7, label="the thesis's 53")
    style(b, "sides visited", "count", "growth", fontsize=7)
    cl = t["open-classes"]
    for name, lab, ls in (("single_cluster", "one arc (single-cluster)", "-"), ("multi_cluster", "several arcs", "--"),
                          ("in_anti", "phases ± only", "-."), ("quarter", "quarter-period sectors (i/j)", ":")):
        c.plot(cl["sides"], cl[name], ls, label=lab)
    c.axhline(53, color="r", lw=0.7)
    style(c, "sides visited", "unique branches", "by localisation pattern", fontsize=7)
    for lo in (1, 4, 7, 10):
        d.plot(cl["sides"], cl[f"k{lo}_{lo + 2}"], label=f"{lo}–{lo + 2} vibrating masses (largest)")
    style(d, "sides visited", "unique branches", "by the number of vibrating masses", fontsize=7)
    ft = t["open-fit"]
    e.plot(ft["sides"], ft["running"], "k-", lw=0.8, label="new branch per side (running mean, 100 sides)")
    e.plot(ft["sides"], ft["fit"], "r--", label="line fitted on the second half")
    e.plot(ft["sides"], ft["threshold"], "b:", label="1/(2b): below it the queue shrinks")
    style(e, "sides visited", "fraction f", "where it would end: 2·b·f < 1 needed", fontsize=7)
    p = t["open-patterns"]
    lab = [f"{int(x)}–{int(y)}" for x, y in zip(p["n_vib_min"], p["n_vib_max"])]
    h.bar(np.arange(len(lab)), p["branches"], color="0.4")
    h.set_xticks(np.arange(len(lab)), lab, rotation=90, fontsize=4)
    style(h, "vibrating masses along the branch (min–max)", "branches", "at the end of the run", legend=False)
    fig.tight_layout()
    return fig


register("snaking-open", 9, "Figs 9.5, 9.8: the open tree without the single-cluster rule (a budget of sides)",
         "Closer study shows that our isolas are actually not strictly speaking isolated […] there are further "
         "bifurcations and interlinking solutions and connecting branches involved (§9.4.4).", draw=_draw_open,
         drawn_in_thesis=False, version=2,
         remark=("The same seeds as the `quarter` catalogue (the 48 step seeds of four phase kinds, 16 of which "
                 "converge at H = 1), every located branch point switched (both sides), H = 1, ξ1 ∈ [0, 0.2025], to "
                 f"a budget of {BUDGET} sides (issue 33); the journal is `snaking-h1-open/catalogue.json`, the thinned "
                 "branch curves of the first panel `snaking-h1-open/diagram.npz`. **Classes**, from each branch's "
                 "canonical pattern keys: one arc or several arcs of vibrating masses on the ring; phases ± only or "
                 "with quarter-period sectors (i/j); the largest number of vibrating masses. **What the curve says "
                 "about the thesis's 53** (rows `9.8-open-53`, `9.8-open-branches`): the count of symmetry-unique "
                 "branches passes 53 early and keeps rising, with more sides queued than visited all along; 53 is a "
                 "point on the growth curve — where a search stops — not a property of the tree. **Where it would "
                 "end** (row `9.8-open-ratio`): the tree can close only when the branching ratio 2·b·f (sides "
                 "queued per side visited: b located branch points per new branch, f the fraction of sides that "
                 "find a new branch) falls below 1; over the budget it stays above 1, and straight-line "
                 "extrapolations of f over the second half and over the last quarter of the budget disagree (the "
                 "note gives both): the curve sets no reliable end, only that an end, if there is one, lies far "
                 "beyond 53 branches."))(_open_tree)
