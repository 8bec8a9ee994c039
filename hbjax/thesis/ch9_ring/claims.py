r"""Chapter 9 (the self-excited ring): the statements with numbers that need no isola catalogue.

* §9.4.2, eq 9.10 and its table: the natural frequencies of the linear ring (η_Δ = 0.01, N = 12), from the
  eigenvalues of the model's stiffness matrix against ω_p² = 1 + 2η_Δ(1 - cos(2πp/N)) (the typeset 9.10 lacks
  the square: it gives ω_p², its root is the table).
* §9.4.1, Fig 9.3b: the single oscillator's limit-cycle fold ("0 < ξ1 ≲ 0.2"), by continuation of the one-harmonic
  HB against its closed form: with velocity amplitude A (ρ = 1), 2ξ1 = (3/2)ξ3 ω0² A² - (5/4)ξ5 ω0⁴ A⁴, whose
  maximum over A is ξ1 = 9ξ3²/(40ξ5) at ω0² A² = 3ξ3/(5ξ5).
* Fig 9.3a (not drawn before): the velocity-dependent force F = -2ξ1 ẋ + 2ξ3 ω0² x0² ẋ³ - 2ξ5 ω0⁴ x0⁴ ẋ⁵.

* §9.4.4, Figs 9.5, 9.8, 9.9 (``isolas``): the harmonics-(1, 3) catalogue of the 12-ring with branch switching
  run to exhaustion, counted raw and modulo the ring's symmetry group, against the thesis's "53 isolas and
  connecting branches". The catalogue is stored thinned (every 5th point, float32) in ``docs/reproduction/ring-h13/``
  and loaded from there by a full run (``hbjax ring isolas --harmonics 1,3 --switch`` recomputes it); a small
  run traces a 3-mass ring.
* §9.4.3, Figs 9.5–9.7 (``steps``): the twelve steps by time integration from k adjacent kicked masses
  (:func:`hbjax.thesis.ch9_ring.snaking_steps.snaking_steps`), their monodromy against Hill's method (1, 3), their U_max
  against a refined solve (1, 3, 5, 7) and their place on the stored catalogue.
"""

from __future__ import annotations

import json
import tempfile
from pathlib import Path

import numpy as np

from ...models.ring import ring
from ..registry import Claim, figure, register, style

#: the stored harmonics-(1, 3) catalogue of the 12-ring (thinned copy, JSON + NPZ)
CATALOGUE_DIR = Path(__file__).resolve().parents[3] / "docs" / "reproduction" / "ring-h13"

THESIS_OMEGA = (1.0, 1.001, 1.005, 1.010, 1.015, 1.019, 1.020)


def _linear(small):
    m = ring(12, coupling=0.01)
    lam = np.sort(np.linalg.eigvalsh(np.asarray(m.K, float)))
    distinct = np.sqrt(lam[[0, 1, 3, 5, 7, 9, 11]])  # p = 0 single, p = 1…5 pairs, p = 6 single
    p = np.arange(7)
    closed = np.sqrt(1 + 2 * 0.01 * (1 - np.cos(2 * np.pi * p / 12)))
    claims = [Claim(f"9.10-omega{k}", "§9.4.2, table after eq 9.10", f"ω_{k} = {THESIS_OMEGA[k]:.3f}",
                    f"ω_{k} = √(eigenvalue {k}) of K (rad per unit time, τ = ω0 t)", distinct[k], thesis=THESIS_OMEGA[k],
                    thesis_tol=5e-4 + 1e-12, check=closed[k], check_how="ω_p² = 1 + 2η_Δ(1 - cos 2πp/N)",
                    check_tol=1e-12) for k in p]
    claims.append(Claim("9.10-typeset", "§9.4.2, eq 9.10", "ω_p = 1 + 2η_Δ(1 - cos(2pπ/N)) (as typeset)",
                        "eq 9.10 as typeset at p = 6 (it is ω_p²)", 1 + 2 * 0.01 * 2, thesis=THESIS_OMEGA[6],
                        thesis_tol=5e-4, note="the typeset formula gives ω_p²; its square root is the table"))
    return {"frequencies": {"p": p, "omega": distinct, "closed_form": closed}}, claims


register("eq9.10", 9, "§9.4.2: natural frequencies of the linear ring (N = 12, η_Δ = 0.01)",
         "The following table lists the natural frequencies [rad/s]: ω0 = 1, ω1 = 1.001, ω2 = 1.005, ω3 = 1.010, "
         "ω4 = 1.015, ω5 = 1.019, ω6 = 1.020", drawn_in_thesis=False)(_linear)


def _single(small):
    from ..._continuation._entry import continuation
    from ..._solve import solve

    xi3, xi5, w0 = 0.3, 0.1, 2 * np.pi
    m = ring(1, xi1=0.1, coupling=0.0)
    s_up = (0.45 + np.sqrt(0.45**2 - 0.5 * 0.2)) / 0.25  # ω0²A² on the upper branch at ξ1 = 0.1
    A = np.sqrt(s_up) / w0
    sol = solve(m, 1.0, harmonics=1, guess=np.array([0.0, A, 0.0]), warn=False)
    br = continuation(m, "xi1", sol, (0.0, 0.3), direction=1.0, warn=False)
    folds = br.folds()
    fold = float(folds[0].param) if folds else np.nan
    closed = 9 * xi3**2 / (40 * xi5)
    # Fig 9.3a: the force law
    v = np.linspace(-0.25, 0.25, 201)
    cols = {"velocity": v}
    for x1 in (-0.4, -0.25, -0.1, 0.05, 0.2, 0.35, 0.6):
        cols[f"xi1={x1:g}"] = -2 * x1 * v + 2 * xi3 * w0**2 * v**3 - 2 * xi5 * w0**4 * v**5
    U = 0.5 * np.asarray(br.harmonic_amplitude(0, 1)) ** 2
    claims = [Claim("9.3-fold", "§9.4.1, Fig 9.3b", "in the range 0 < ξ1 ≲ 0.2 another solution appears (a stable "
                    "limit cycle of finite amplitude): the subcritical Hopf's fold", "ξ1 of the limit-cycle fold, "
                    "one-harmonic HB continuation", fold, thesis=0.2, thesis_tol=0.01, check=closed,
                    check_how="closed form 9ξ3²/(40ξ5) of the one-harmonic balance", check_tol=1e-6)]
    return {"force": cols, "branch": {"xi1": np.asarray(br.param), "U_max": U}}, claims


def _draw_single(t):
    fig, (a, b) = figure(2)
    c = t["force"]
    for k in [k for k in c if k != "velocity"]:
        a.plot(c["velocity"], c[k], label=k.replace("xi1", "ξ1"))
    style(a, "dimensionless velocity (–)", "velocity-dependent force (–)", "Fig 9.3a", fontsize=7)
    br = t["branch"]
    b.plot(br["xi1"], br["U_max"], "-")
    style(b, "ξ1 (–)", "U_max = ½ x_max² (–)", "Fig 9.3b: single oscillator, HB (H = 1)", legend=False)
    return fig


register("fig9.3", 9, "Fig 9.3: force law (a, not drawn before) and single-oscillator bifurcation (b)",
         "(a) Dimensionless velocity dependent force plotted versus the velocity for ξ1 = [-0.4, -0.25, -0.1, ..., "
         "0.6], ξ3 = 0.3, ξ5 = 0.1, ω0 = 2π, x0 = 1. (b) Maximum potential energy of one single oscillator plotted "
         "against the bifurcation parameter ξ1.", draw=_draw_single)(_single)


# ------------------------------------------------------------------------------------------------ the catalogue


def full_catalogue(progress=print):
    """The harmonics-(1, 3) catalogue of the 12-ring and its run summary: loaded from :data:`CATALOGUE_DIR`, or
    computed by :func:`hbjax.thesis.ch9_ring.study.ring_snaking` (switching to exhaustion) and stored there, thinned."""
    from ...studies.isolas import Catalogue
    from .study import ring_snaking

    if not (CATALOGUE_DIR / "catalogue.json").exists():
        with tempfile.TemporaryDirectory() as tmp:
            res = ring_snaking(n=12, xi1=0.1, harmonics=(1, 3), out=tmp, switch=True, max_switches=None,
                               progress=progress)
            res.pop("catalogue").save(CATALOGUE_DIR, stride=5, dtype=np.float32)
            (CATALOGUE_DIR / "summary.json").write_text((Path(tmp) / "summary.json").read_text())
    return Catalogue.load(CATALOGUE_DIR), json.loads((CATALOGUE_DIR / "summary.json").read_text())


def small_catalogue(progress=None):
    """A 3-mass ring, harmonics (1, 3), the anti-continuum seeds ``+00``, ``+-0``, ``+-+``, at most 300 points per
    branch, switching to exhaustion (CI size: ~20 CPU s)."""
    from ...studies.isolas import anticontinuum_seeds, trace_isolas
    from .study import block_patterns, ring_group

    m = ring(n=3, xi1=0.1)
    seeds = anticontinuum_seeds(m, block_patterns(3, ("alternating",)), (1, 3))
    cat = trace_isolas(m, seeds, harmonics=(1, 3), group=ring_group(3), switch=True, max_switches=None, max_points=300, batch=4,
                       progress=progress)
    return cat, {"seconds": cat.seconds}


def branch_curves(cat, branches=None):
    """Branches as NaN-separated polylines: id, xi1, U_max, stable (1/0/NaN), closed."""
    cols = {k: [] for k in ("id", "xi1", "U_max", "stable", "closed")}
    for b in (cat.unique if branches is None else branches):
        st = np.full(len(b.y), np.nan) if b.stable is None else np.asarray(b.stable, float)
        for k, v in (("id", np.full(len(b.y), b.id)), ("xi1", b.param), ("U_max", b.U_max), ("stable", st),
                     ("closed", np.full(len(b.y), float(b.closed)))):
            cols[k] += list(v) + [np.nan]
    return {k: np.asarray(v, float) for k, v in cols.items()}


def _shapes(cat, branches, per_branch: int = 4):
    """Figs 9.10–9.12: ``per_branch`` points spread along each branch, with u_i = x_max,i²/max x_max² (eq 9.14)."""
    from ...studies.isolas import energy_shares

    rows = {"branch": [], "xi1": [], "U_max": []}
    us = []
    for b in branches:
        for i in np.linspace(0, len(b.y) - 1, per_branch + 2).astype(int)[1:-1]:
            us.append(energy_shares(cat.basis, b.X[i]))
            rows["branch"].append(float(b.id))
            rows["xi1"].append(float(b.param[i]))
            rows["U_max"].append(float(b.U_max[i]))
    out = {k: np.asarray(v, float) for k, v in rows.items()}
    us = np.asarray(us).reshape(-1, cat.basis.n_dof)
    out.update({f"u{j + 1}": us[:, j] for j in range(cat.basis.n_dof)})
    return out


def _isolas(small):
    from ...studies.isolas import recount_unique

    cat, summary = small_catalogue() if small else full_catalogue()
    s = cat.summary()
    n_bp = cat.branch_points
    log = cat.switches
    followed = [e for e in log if e["outcome"] == "followed"]
    # Fig 9.9's "ladder": the unique branch with the most branches switched from it, and those branches
    src = {}
    for e in followed:
        src.setdefault(e["branch"], []).append(e["target"])
    ids = {b.id: b for b in cat.branches}
    ladder = max(src, key=lambda k: len(src[k])) if src else None
    ladder_set = [] if ladder is None else [ids[ladder]] + [ids[t] for t in src[ladder]]
    counts = {"raw": s["branches_raw"], "unique": s["branches_unique"], "closed": s["closed_unique"],
              "open": s["branches_unique"] - s["closed_unique"], "branch_points": n_bp, "followed": len(followed),
              "known": sum(e["outcome"] == "known" for e in log), "failed": sum(e["outcome"] == "failed" for e in log),
              "pending": s["switches_pending"], "seconds": float(summary.get("seconds", s["seconds"]))}
    nv = {"id": np.array([b.id for b in cat.unique], float),
          "closed": np.array([b.closed for b in cat.unique], float),
          "n_vib_min": np.array([b.n_vibrating[0] for b in cat.unique], float),
          "n_vib_max": np.array([b.n_vibrating[1] for b in cat.unique], float),
          "xi1_min": np.array([b.param.min() for b in cat.unique]), "xi1_max": np.array([b.param.max() for b in cat.unique]),
          "origin_switch": np.array([b.origin.startswith("switch") for b in cat.unique], float)}
    from ...studies.isolas import is_phase_loop, orbit_size, phase_windings, symmetric_period

    nv["orbit"] = np.array([orbit_size(cat.basis, b, group=cat.group) for b in cat.unique], float)
    counts["unreduced"] = int(nv["orbit"].sum())
    # open as traced (stopped at max_points) but back on a symmetric image of their first point: isolas too
    nv["symmetric_period"] = np.array([np.nan if b.closed or (j := symmetric_period(cat.basis, b, group=cat.group)) is None else j
                                       for b in cat.unique], float)
    counts["closed_modulo_symmetry"] = int(np.isfinite(nv["symmetric_period"]).sum())
    # loops at one ξ1 along which separated groups of vibrating masses turn their relative phase: points in Fig 9.5
    nv["xi1_range"] = np.array([np.ptp(b.param) for b in cat.unique])
    nv["phase_turns"] = np.array([np.max(np.abs(phase_windings(cat.basis, b))) for b in cat.unique])
    loops = [b for b in cat.unique if is_phase_loop(cat.basis, b)]
    counts["phase_loops"] = len(loops)
    tables = {"counts": {k: np.array([float(v)]) for k, v in counts.items()}, "branches": nv,
              "diagram": branch_curves(cat), "ladder": branch_curves(cat, ladder_set), "shapes": _shapes(cat, ladder_set[:2])}
    size = "3-mass ring (CI size)" if small else "12-mass ring"
    where = "§9.4.4 (Fig 9.8)"
    claims = [
        Claim("9.8-branches", where, "In obtaining the snaking picture we found and plotted 53 isolas and connecting "
              "branches", f"symmetry-unique branches, {size}, harmonics (1, 3), switching at every located branch point "
              + ("to exhaustion" if counts["pending"] == 0 else f"({counts['pending']} sides pending: not exhausted)"),
              s["branches_unique"],
              thesis=None if small else 53, thesis_tol=0, check=recount_unique(cat), check_abs=True, check_tol=0,
              check_how="recount from scratch, both directions against every kept branch",
              note="the thesis's 53 are one-harmonic branches counted without a symmetry reduction (see the remark)"),
        Claim("9.8-raw", where, "53 isolas and connecting branches", f"branches traced (raw), {size}",
              s["branches_raw"], note="images are recognised before tracing, so raw = unique"),
        Claim("9.8-unreduced", where, "53 isolas and connecting branches", f"branches without the symmetry reduction "
              f"(Σ over unique branches of the D_n orbit size |D_n|/|stabiliser|), {size}", counts["unreduced"]),
        Claim("9.8-closed", where, "we will refer to these branches as isolas, since they are isolated",
              f"closed symmetry-unique branches (isolas), {size}", s["closed_unique"]),
        Claim("9.8-closed-symmetry", where, "we will refer to these branches as isolas, since they are isolated",
              f"open symmetry-unique branches (stopped at the point cap) that come back onto a symmetric image of "
              f"their first point and retrace it (isolas closed modulo D_n × {{±1}} × time shift), {size}",
              counts["closed_modulo_symmetry"], note="branches " + ", ".join(
                  f"{int(i)} (after {int(j)} stored points)" for i, j in zip(nv["id"], nv["symmetric_period"])
                  if np.isfinite(j))),
        Claim("9.8-phase-loops", where, "In obtaining the snaking picture we found and plotted 53 isolas and connecting "
              "branches", f"symmetry-unique branches that are loops at one ξ1 (range < 1e-3) along which the relative "
              f"first-harmonic phase of separated groups of vibrating masses turns (≥ ½ turn): points, not curves, in "
              f"the (ξ1, U_max) plane, {size}", len(loops),
              check=int(np.sum(nv["xi1_range"] < 1e-3)), check_abs=True, check_tol=0,
              check_how="the branches whose ξ1 range is < 1e-3, whatever their phases",
              note="branches " + ", ".join(f"{b.id} ({'closed' if b.closed else 'open'}, "
                                           f"{np.max(np.abs(phase_windings(cat.basis, b))):.2f} turns)"
                                           for b in loops) if loops else "none"),
        Claim("9.9-exhausted", "§9.4.4 (Fig 9.9)", "further bifurcations and interlinking solutions and connecting "
              "branches", "branch-point sides left unvisited (0: switching ran to exhaustion)", counts["pending"]),
    ]
    return tables, claims


def _draw_isolas(t):
    from matplotlib.figure import Figure

    sh = t["shapes"]
    n_pts = len(sh["xi1"])
    fig = Figure(figsize=(15.6, 7.4))
    gs = fig.add_gridspec(2, max(n_pts, 3) * 2, height_ratios=[3, 1.2], hspace=0.4, wspace=0.6)
    w = max(n_pts, 3) * 2 // 3
    a, b, c = (fig.add_subplot(gs[0, k * w:(k + 1) * w]) for k in range(3))
    d = t["diagram"]
    st = d["stable"] == 1
    for ax in (a, b, c):
        ax.plot(d["xi1"], d["U_max"], color="0.8", lw=0.5)
    a.plot(d["xi1"], np.where(st, d["U_max"], np.nan), color="tab:blue", lw=0.9)
    style(a, "ξ1 (–)", "U_max (–)", f"Fig 9.5: {int(t['counts']['unique'][0])} unique branches (stable blue)", legend=False)
    cl = d["closed"] == 1
    b.plot(d["xi1"], np.where(cl, d["U_max"], np.nan), color="tab:red", lw=0.8)
    style(b, "ξ1 (–)", "U_max (–)", f"Fig 9.8: {int(t['counts']['closed'][0])} closed isolas", legend=False)
    lad = t["ladder"]
    ids = lad["id"]
    first = ids[np.isfinite(ids)][0] if np.isfinite(ids).any() else np.nan
    c.plot(lad["xi1"], np.where(ids == first, lad["U_max"], np.nan), "k-", lw=1.2, label=f"branch {first:.0f}")
    c.plot(lad["xi1"], np.where(ids != first, lad["U_max"], np.nan), "--", color="tab:orange", lw=1.2,
           label="branches switched from it")
    if np.isfinite(lad["xi1"]).any():
        x0, x1 = np.nanmin(lad["xi1"]), np.nanmax(lad["xi1"])
        y0, y1 = np.nanmin(lad["U_max"]), np.nanmax(lad["U_max"])
        c.set_xlim(x0 - 0.05 * (x1 - x0), x1 + 0.05 * (x1 - x0))
        c.set_ylim(y0 - 0.05 * (y1 - y0), y1 + 0.05 * (y1 - y0))
    for j in range(n_pts):
        c.annotate(str(j + 1), (sh["xi1"][j], sh["U_max"][j]), fontsize=7, color="tab:red")
        ax = fig.add_subplot(gs[1, 2 * j:2 * j + 2])
        u = np.array([sh[f"u{i + 1}"][j] for i in range(sum(k.startswith("u") and k[1:].isdigit() for k in sh))])
        ax.bar(np.arange(1, len(u) + 1), u, color="k" if sh["branch"][j] == first else "tab:orange")
        ax.set_title(f"{j + 1}: ξ1 = {sh['xi1'][j]:.3f}", fontsize=7)
        ax.set_ylim(0, 1.05)
        ax.tick_params(labelsize=5)
    style(c, "ξ1 (–)", "U_max (–)", "Figs 9.9–9.10: the branch with most switches; points 1–8: ũ_i (eq 9.14)",
          fontsize=7)
    c.title.set_fontsize(9)
    return fig


register("isolas", 9, "Figs 9.5, 9.8, 9.9: the harmonics-(1, 3) catalogue of isolas and connecting branches",
         "Left: bifurcation diagram for the non-linear oscillator chain [...] the complex snaking pattern linking "
         "the spatially homogeneous stationary static state with the state where all oscillators are vibrating fills "
         "the zone of bistability (Fig 9.5). In obtaining the snaking picture we found and plotted 53 isolas and "
         "connecting branches (§9.4.4).", draw=_draw_isolas,
         remark=("**What the thesis counted:** \"53 isolas and connecting branches\" found and plotted with one "
                 "harmonic, continued from time-integration states; it states no symmetry reduction (a branch and its "
                 "rotated or reflected copy fall on the same curve of the (ξ1, U_max) plane) and no stopping rule. "
                 "**What we count** (harmonics (1, 3), the truncation whose stability agrees with the time integration "
                 "on the states it finds; elsewhere an approximation, see `hbjax.studies.isolas`; "
                 "seeds: 8 settled time-integration states and 54 anti-continuum block patterns; switching at every "
                 "located branch point, both sides; deduplicated modulo D_12 × time shift × sign): the stored run was "
                 "interrupted after 2307 s of tracing (40 min wall at load 7–11 on 2 shared cores) with 66 "
                 "symmetry-unique branches (7 closed isolas, 59 open: 15 reach ξ1 = −0.4, 32 end at max_points = 800, "
                 "8 at a collapsed step), 887 without the symmetry reduction (Σ of the D_12 orbit sizes), and 122 of "
                 "392 branch-point sides still pending: **not exhausted**, and the 15-minute target is not met on this "
                 "machine. **Which differ:** the thesis's 53 and our 66 are not comparable counts: ours is modulo "
                 "symmetry and incomplete, the thesis's is not reduced and of unstated completeness; neither lists its "
                 "branches, so no one-to-one comparison is possible. Our closed isolas link 2, 4, 5 and 12 vibrating "
                 "masses, each at a fixed count (ids 18, 22, 24, 37, 43, 45, 46), none of them the 1↔3, 3↔5 out-of-phase "
                 "figure eights of Fig 9.8; two of them (43, 45) are *phase loops*, at one ξ1 (range < 3e-4): two "
                 "groups of vibrating masses with a resting mass between them turn their relative phase by two full "
                 "turns along the loop, a point in the (ξ1, U_max) plane the thesis plots, so it could not have drawn "
                 "them as branches. The time integration of the 12 steps (study `steps`) finds 6 polished states on no "
                 "stored branch, 2 of them stable: the catalogue misses stable states. The counts, switch log and "
                 "branches are in ring-h13/catalogue.json."), version=3)(_isolas)


# ------------------------------------------------------------------------------------------------ the 12 steps

_STEP_COLS = ("k", "alternating", "persists", "settled", "n_vibrating", "stable_ti", "stable_hill", "U_max_ti",
              "U_max_hb", "U_max_ref", "mu_ti", "mu_hill", "mu_ref", "omega_ti", "omega_hb", "omega_ref", "t_end",
              "branch", "branch_stable_hill", "U_max_coarse", "mu_coarse", "stable_coarse")


def _steps(small):
    from .snaking_steps import snaking_steps

    cat, _ = full_catalogue()  # the stored (1, 3) catalogue: a file read, at either size
    if small:  # k = 12 for the last-mode statement (its state need not settle in the short integration)
        res = snaking_steps(ks=(1, 2, 12), t_chunk=300.0, t_max=600.0, catalogue=cat, progress=None)
    else:
        res = snaking_steps(catalogue=cat, progress=None)
    st = res["states"]

    def col(name):
        out = []
        for s in st:
            if name == "alternating":
                v = s["kind"] == "alternating"
            elif name == "branch":
                v = -1 if s["on_catalogue"] is None else s["on_catalogue"]["branch"]
            elif name == "branch_stable_hill":
                oc = s["on_catalogue"]
                v = np.nan if oc is None or oc["stable_hill"] is None else oc["stable_hill"]
            else:
                v = s[name]
            out.append(np.nan if v is None else float(v))
        return np.array(out)

    tables = {"states": {c: col(c) for c in _STEP_COLS}}
    u = np.array([np.asarray(s["x_max_ti"]) ** 2 / max(max(s["x_max_ti"]) ** 2, 1e-300) for s in st])  # eq 9.14
    tables["shapes"] = {f"u{i + 1}": u[:, i] for i in range(res["n"])}
    if cat is not None:
        tables["diagram"] = branch_curves(cat)
    n_k = len(res["ks"])
    found_hb = sum(any(s["k"] == k and s["settled"] and s["persists"] and s["hb_converged"] and s["n_vibrating_hb"] == k
                       for s in st) for k in res["ks"])
    stable_hill = sum(any(s["k"] == k and s["settled"] and s["persists"] and s["stable_hill"] for s in st)
                      for k in res["ks"])
    where = "§9.4.3 (Fig 9.5)"
    claims = [
        Claim("9.5-steps", where, "twelve 'steps' (corresponding to the number of oscillators) can be identified [...] "
              "at the first step one mass is moving [...] at the second step two masses are moving and so on up to the "
              "twelfth", f"block lengths k of {n_k} whose kicked state (in phase or antiphase) settles on a periodic "
              "orbit with k vibrating masses (time integration)", res["steps_found"], thesis=n_k, thesis_tol=0,
              check=found_hb, check_abs=True, check_tol=0,
              check_how="the same count from the Newton-polished HB (1, 3) states' vibrating masses"),
        Claim("9.5-steps-stable", where, "twelve 'steps' [...] each step can be easily related to the number of masses "
              "on which the vibration is localised", "steps with a state stable by its monodromy",
              res["steps_stable"], check=stable_hill, check_abs=True, check_tol=0,
              check_how="the same count by Hill's method, harmonics (1, 3)"),
        Claim("9.5-persist", where, "each step can be easily related to the number of masses on which the vibration "
              "is localised", f"kicked states (of {len(st)}) still localised on the k kicked masses at the end",
              res["persisting"]),
        Claim("9.5-settled", where, "the 12 equilibrium solutions", f"kicked states (of {len(st)}) settled on a "
              f"periodic localised orbit within τ = {max(s['t_end'] for s in st):g}", res["settled"]),
    ]
    persist_k = sum(any(s["k"] == k and s["persists"] for s in st) for k in res["ks"])
    claims.insert(2, Claim("9.5-steps-persist", where, "each step can be easily related to the number of masses on "
                           "which the vibration is localised", f"block lengths k of {n_k} whose kicked state is still "
                           f"localised on k masses at the end (settled or not)", persist_k, thesis=n_k, thesis_tol=0))
    settled = [s for s in st if s["settled"] and s["persists"]]
    h1 = [s for s in settled if s["stable_coarse"] is not None]
    wrong = [s["label"] for s in h1 if s["stable_coarse"] != s["stable_ti"]]
    claims.append(Claim("9.8-hill-h1", "§9.4.4 (Fig 9.8)", "points obtained via time integration are denoted as red "
                        "stars to show which branch of the isola is stable", f"settled states (of {len(h1)} polished "
                        "with one harmonic) whose stability one-harmonic Hill gets wrong against the monodromy",
                        len(wrong), note=("wrong: " + ", ".join(wrong)) if wrong else ""))
    claims.append(Claim("9.8-hill-h13", "§9.4.4 (Fig 9.8)", "points obtained via time integration are denoted as red "
                        "stars to show which branch of the isola is stable", f"settled states (of {len(settled)}) "
                        "whose stability Hill (1, 3) gets wrong against the monodromy",
                        sum(s["stable_hill"] != s["stable_ti"] for s in settled)))
    if h1:
        red = max(1 - s["U_max_coarse"] / s["U_max_ti"] for s in h1)
        claims.append(Claim("9.7-h1-energy", "§9.4.3 (Fig 9.7)", "the low-order approximation causes only a very "
                            "small reduction in the potential energy of each mass", "largest relative reduction of "
                            "U_max by one-harmonic HB against the time integration (settled states)", red))
    if cat is not None:
        missing = [s["label"] for s in st if s["hb_converged"] and s["on_catalogue"] is None]
        claims.append(Claim("9.5-off-catalogue", where, "Each step is labelled with a red circle [on the snaking "
                            "pattern]", "polished step states on no branch of the stored (1, 3) catalogue (of "
                            f"{sum(s['hb_converged'] for s in st)} polished)", len(missing),
                            note=("the stored catalogue is not exhausted; missing: " + ", ".join(missing))
                            if missing else ""))
    for s in st:
        if not (s["settled"] and s["persists"] and s["hb_converged"]):
            continue
        lab = s["label"].replace(" ", "-")
        claims.append(Claim(f"9.5-U-{lab}", "§9.4.3 (Fig 9.7)", "the low-order approximation causes only a very small "
                            "reduction in the potential energy of each mass", f"U_max of the settled state from "
                            f"{s['label']} kicked masses (time integration)", s["U_max_ti"], check=s["U_max_ref"],
                            check_tol=2e-3, check_how="refined HB solve, harmonics (1, 3, 5, 7)",
                            note=f"HB (1, 3): {s['U_max_hb']:.6g}"))
        claims.append(Claim(f"9.5-mu-{lab}", "§9.4.4 (Fig 9.8)", "points obtained via time integration are denoted "
                            "as red stars to show which branch of the isola is stable", f"largest non-trivial |μ|, "
                            f"monodromy of the settled state from {s['label']} kicked masses", s["mu_ti"],
                            check=s["mu_hill"], check_abs=True, check_tol=3e-3,
                            check_how="Hill's method on the polished HB (1, 3) state",
                            note=f"Hill (1, 3, 5, 7): {s['mu_ref']:.6g}"))
    last = [s for s in st if s["k"] == res["n"] and s["kind"] == "alternating" and s["hb_converged"]]
    if last:
        from ...models.ring import linear_modes

        Phi, p = linear_modes(res["n"])
        phi = Phi[:, list(p).index(res["n"] // 2)]
        X = np.asarray(last[0]["X_hb"]).reshape(-1, res["n"])
        corr = max(abs(X[r] @ phi) / np.linalg.norm(phi) for r in (0, 1)) / np.linalg.norm(X[:2])
        claims.append(Claim("9.7-last-mode", "§9.4.3 (Fig 9.7)", "the shape of the solution with all the masses "
                            "vibrating corresponds very well to the last mode of the linearised system, in which the "
                            "motion is out-of-phase", "|⟨first harmonic, mode p = N/2⟩| / norms (1 = that mode)", corr,
                            thesis=1.0, thesis_tol=0.02))
    return tables, claims


def _draw_steps(t):
    from matplotlib.figure import Figure

    s = t["states"]
    fig = Figure(figsize=(13, 5.2))
    gs = fig.add_gridspec(3, 7, width_ratios=[3.2, 1, 1, 1, 1, 0.01, 0.01])
    a = fig.add_subplot(gs[:, 0])
    if "diagram" in t:
        d = t["diagram"]
        a.plot(d["xi1"], d["U_max"], color="0.8", lw=0.5)
        a.plot(d["xi1"], np.where(d["stable"] == 1, d["U_max"], np.nan), color="0.45", lw=0.7)
    ok = (s["settled"] == 1) & (s["persists"] == 1)
    x = np.full(ok.sum(), 0.1)
    stab = s["stable_ti"][ok] == 1
    a.plot(x[stab], s["U_max_hb"][ok][stab], "o", color="tab:red", ms=6, label="stable (monodromy)")
    a.plot(x[~stab], s["U_max_hb"][ok][~stab], "o", mfc="none", color="tab:red", ms=6, label="unstable (monodromy)")
    for k, u, alt in zip(s["k"][ok], s["U_max_hb"][ok], s["alternating"][ok]):
        a.annotate(f"{int(k)}{'−' if alt else '+'}", (0.1, u), xytext=(5 if alt else -16, 0), textcoords="offset points",
                   fontsize=6)
    style(a, "ξ1 (–)", "U_max (–), HB (1, 3)", "Fig 9.5: steps at ξ1 = 0.1 (k kicked: + in phase, − antiphase)",
          fontsize=7)
    a.title.set_fontsize(9)
    fig.subplots_adjust(wspace=0.3, hspace=0.45)
    # bar plots: per k the first settled state (the stable one when there is one)
    u = np.stack([t["shapes"][f"u{i + 1}"] for i in range(len(t["shapes"]))], axis=1)
    ks = sorted({int(k) for k in s["k"][ok]})
    for j, k in enumerate(ks[:12]):
        rows = np.flatnonzero(ok & (s["k"] == k))
        pick = next((r for r in rows if s["stable_ti"][r] == 1), rows[0])
        ax = fig.add_subplot(gs[j // 4, 1 + j % 4])
        ax.bar(np.arange(1, u.shape[1] + 1), u[pick], color="tab:blue" if s["stable_ti"][pick] == 1 else "0.6")
        ax.set_title(f"step {k} ({'−' if s['alternating'][pick] else '+'})", fontsize=7)
        ax.set_ylim(0, 1.05)
        ax.tick_params(labelsize=5)
    return fig


register("steps", 9, "Figs 9.5–9.7: the twelve steps by time integration from k kicked masses",
         "Middle and Right: the average dimensionless energy of each mass for the 12 equilibrium solutions which are "
         "marked with a red circle in the snaking pattern (Fig 9.5); bar height ũ_i = x̃²_max,i / max x̃²_max (eq 9.14).",
         draw=_draw_steps,
         remark=("Time integration (Dopri8) at ξ1 = 0.1 from k = 1…12 adjacent masses displaced by ±0.3 (in phase and "
                 "in antiphase, 23 initial conditions), in chunks of τ = 4000 up to τ = 16000. Bars: the normalised "
                 "energy per mass of the time integration, eq 9.14; blue: stable by its monodromy, grey: "
                 "unstable. Initial conditions symmetric under a reflection keep that symmetry in time integration, so "
                 "some settle on unstable symmetric states (μ slightly above 1): the monodromy tells them apart. "
                 "**Result:** all 23 kicked states stay localised on the k kicked masses (every k = 1…12 in that "
                 "sense); 17 settle on a periodic orbit within τ = 16000, covering 10 of the 12 steps (k = 4 and 8 "
                 "still drift in both phase patterns); 5 steps have a state stable by its monodromy (k = 1, 2, 6, 10, "
                 "12, all but k = 1 in antiphase); Hill's method with harmonics (1, 3) agrees with the monodromy on "
                 "all 17 (|Δμ| ≤ 1.8e-3), one harmonic gets 6 wrong. The thesis's twelve steps are read off the HB "
                 "diagram; as settled time-integration states from these kicks we confirm 10, as stable states 5."))(_steps)
