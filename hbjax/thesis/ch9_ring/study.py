r"""The ring's snaking study of chapter 9 (Figs 9.5–9.10): the seeds (blocks of the anti-continuum limit), the
traced catalogue (:func:`hbjax.studies.trace_isolas`) and its time-integration checks (:func:`ring_snaking`,
:func:`ti_multipliers`, :func:`hb_stable_states_by_ti`).
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np

from ..._results import RESULTS
from ..._solve import solve
from ...studies.isolas import (
    CATALOGUE_SCHEMA,
    SymmetryGroup,
    anticontinuum_seeds,
    canonical_pattern,
    kicked_initial_conditions,
    localisation_pattern,
    on_branch,
    trace_isolas,
    u_max,
)

__all__ = ["block_patterns", "ring_group", "ring_snaking", "ti_multipliers", "hb_stable_states_by_ti"]


def ring_group(n: int) -> SymmetryGroup:
    """The symmetry group of the ring of ``n`` identical self-excited oscillators (eq. 9.1, :func:`hbjax.models.ring`):
    D_n (its rotations and reflections: every mass couples to its two neighbours alike) × the sign flip (the forces
    are odd), the time shift implied; the group chapter 9 counts its branches modulo (D_12 for the thesis's ring)."""
    return SymmetryGroup.dihedral(n, sign_flip=True)


# -- the chapter-9 study -------------------------------------------------------------------------
def block_patterns(n: int, kinds=("alternating", "in_phase", "pairs", "travelling", "quadrature")):
    """Contiguous blocks of k = 1..n vibrating masses with phase patterns: ``alternating`` (+-+-),
    ``in_phase`` (++++), ``pairs`` (++--++), ``travelling`` (+i-j: a quarter period per mass),
    ``quadrature`` (+i+j); the rest at rest. Duplicates removed (order kept)."""
    pats = []
    for k in range(1, n + 1):
        for kind in kinds:
            if kind == "alternating":
                b = "".join("+-"[j % 2] for j in range(k))
            elif kind == "in_phase":
                b = "+" * k
            elif kind == "pairs":
                b = "".join("+-"[(j // 2) % 2] for j in range(k))
            elif kind == "travelling":
                b = "".join("+i-j"[j % 4] for j in range(k))
            elif kind == "quadrature":
                b = "".join("+i+j"[j % 4] for j in range(k))
            else:
                raise ValueError(f"kinds: unknown pattern kind {kind!r}")
            p = b + "0" * (n - k)
            if p not in pats:
                pats.append(p)
    return pats



def ring_snaking(n: int = 12, xi1: float = 0.1, harmonics=(1,), *, out=None, small: bool = False,
                 t_settle: float | None = None, n_random: int | None = None, kinds=None, switch: bool = False,
                 max_switches: int | None = None, max_points: int = 800, batch: int = 16, progress=print) -> dict:
    """Chapter 9 pipeline: time-integration seeds at ξ1, anti-continuum seeds, isola tracing, TI check.

    1. time integration (:func:`hbjax.timeint.smooth.steady_state`, harmonics (1, 3, 5) for the guess)
       from 1..n adjacent masses kicked (:func:`kicked_initial_conditions`); the periodic steady
       states get their Floquet multipliers from the monodromy matrix (:func:`~hbjax.timeint.smooth.monodromy`):
       *TI-stable* when all non-trivial |μ| < 1 + 1e-3;
    2. those states polished by Newton on ``harmonics`` and the anti-continuum block seeds
       (:func:`block_patterns`) are traced by :func:`trace_isolas` (catalogue in ``out/catalogue``);
    3. every TI-stable state's polished HB point is looked up on the traced branches (modulo symmetry):
       on a branch, and stable there?

    Returns a JSON-able summary (counts raw and modulo symmetry, times, points per second, the TI check)
    plus ``"catalogue"`` (the :class:`Catalogue`) and ``"ti"`` (per-state arrays).
    """
    from ...models.ring import ring
    from ...timeint import smooth

    say = progress or (lambda *_: None)
    model = ring(n=n, xi1=xi1)
    t0 = time.perf_counter()
    x0, labels = kicked_initial_conditions(n, n_random=(0 if small else 2) if n_random is None else n_random)
    t_settle = (600.0 if small else 2000.0) if t_settle is None else t_settle
    ss = smooth.steady_state(model, x0, harmonics=(1, 3, 5), t_settle=t_settle)
    periodic = np.flatnonzero(ss.periodic)
    mu_max = _ti_mu_max(model, ss)
    ti_stable = np.isfinite(mu_max) & (mu_max < 1 + 1e-3)
    t_ti = time.perf_counter() - t0
    say(f"time integration: {len(x0)} initial conditions, {len(periodic)} periodic, {int(ti_stable.sum())} stable "
        f"(monodromy), {t_ti:.1f} s")
    polished = smooth.to_solutions(model, ss, harmonics=harmonics)
    ti_seeds = [s for s in polished if s is not None and int(s.status) == RESULTS.CONVERGED]
    kinds = ((("alternating", "travelling") if small else ("alternating", "in_phase", "pairs", "travelling", "quadrature"))
             if kinds is None else kinds)
    ac = anticontinuum_seeds(model, block_patterns(n, kinds), harmonics)
    seeds = ti_seeds + ac
    t1 = time.perf_counter()
    cat = trace_isolas(model, seeds, harmonics=harmonics, out=None if out is None else Path(out) / "catalogue",
                       group=ring_group(n), switch=switch, max_switches=max_switches, max_points=max_points, batch=batch, progress=say)
    t_trace = time.perf_counter() - t1
    basis = cat.basis
    checks = []
    for i in range(len(x0)):
        s = polished[i]
        rec = {"label": labels[i], "status": smooth.SteadyStatus(int(ss.status[i])).name.lower(),
               "mu_max": None if not np.isfinite(mu_max[i]) else float(mu_max[i]), "ti_stable": bool(ti_stable[i])}
        if ti_stable[i] and s is not None and int(s.status) == RESULTS.CONVERGED:
            x = np.asarray(s.X)
            hit = None
            for b in cat.branches:
                ok, _, d = on_branch(basis, x[None], np.array([xi1]), b.X, b.param, 1e-3, group=cat.group)
                if ok:
                    near = int(np.argmin(np.abs(b.param - xi1) * 10 + np.abs(b.U_max - float(u_max(basis, x)))))
                    hit = {"branch": b.id, "distance": d, "stable_hb": None if b.stable is None else bool(b.stable[near])}
                    break
            rec.update(pattern=canonical_pattern(localisation_pattern(basis, x), cat.group), on_branch=hit,
                       U_max_hb=float(u_max(basis, x)))
        checks.append(rec)
    stable_checks = [c for c in checks if c["ti_stable"] and "on_branch" in c]
    t2 = time.perf_counter()
    reverse = hb_stable_states_by_ti(model, cat, xi1, t_settle=t_settle)
    say(f"HB-stable states at {cat.param} = {xi1}: {len(reverse)} (one per branch and pattern); time integration "
        f"from each stays on it for {sum(r['confirmed'] for r in reverse)}, {time.perf_counter() - t2:.1f} s")
    summary = {
        "n": n, "xi1": xi1, "harmonics": list(harmonics), "small": small,
        "ti": {"initial_conditions": len(x0), "periodic": int(len(periodic)), "stable": int(ti_stable.sum()),
               "seconds": t_ti},
        "seeds": {"ti": len(ti_seeds), "anticontinuum": len(ac)},
        "branches_raw": len(cat.branches), "branches_unique": len(cat.unique),
        "closed_unique": sum(b.closed for b in cat.unique),
        "points": int(cat.points), "trace_seconds": t_trace,
        "points_per_second": float(cat.points / max(t_trace, 1e-9)),
        "ti_stable_on_branch": sum(1 for c in stable_checks if c["on_branch"] is not None),
        "ti_stable_on_stable_point": sum(1 for c in stable_checks if c["on_branch"] and c["on_branch"]["stable_hb"]),
        "ti_stable_checked": len(stable_checks), "ti_checks": checks,
        "hb_stable_states": len(reverse), "hb_stable_confirmed_by_ti": sum(r["confirmed"] for r in reverse),
        "hb_stable_vibrating_masses": sorted({r["n_vibrating"] for r in reverse}),
        "hb_stable_checks": reverse,
        "seconds": time.perf_counter() - t0,
    }
    if out is not None:
        Path(out).mkdir(parents=True, exist_ok=True)
        (Path(out) / "summary.json").write_text(json.dumps({"schema_version": CATALOGUE_SCHEMA, **summary}, indent=1))
    summary["catalogue"] = cat
    summary["ti"]["state"] = ss
    summary["ti"]["polished"] = polished
    summary["ti"]["labels"] = labels
    summary["ti"]["mu_max"] = mu_max
    return summary



def ti_multipliers(model, ss):
    """Floquet multipliers (m, 2n − 1) of each periodic steady state ``ss`` of
    :func:`hbjax.timeint.smooth.steady_state`, from the monodromy matrix of the time integration over its own
    period (:func:`hbjax.timeint.smooth.monodromy`), the trivial multiplier 1 of the autonomous orbit (the one
    nearest 1) removed, ordered by decreasing |μ|; NaN rows where the state is not periodic."""
    from ...timeint import smooth

    n = model.n_dof
    mus = np.full((len(ss.period), 2 * n - 1), np.nan + 0j)
    for i in np.flatnonzero(ss.periodic):  # one state per call (same shapes: one compilation)
        Mi = np.asarray(smooth.monodromy(model, ss.y[i:i + 1, :n], ss.y[i:i + 1, n:], period=float(ss.period[i]))[0])
        ev = np.linalg.eigvals(Mi)
        ev = np.delete(ev, np.argmin(np.abs(ev - 1.0)))
        mus[i] = ev[np.argsort(-np.abs(ev))]
    return mus



def _ti_mu_max(model, ss):
    """Largest non-trivial |Floquet multiplier| of each periodic steady state (:func:`ti_multipliers`)."""
    return np.abs(ti_multipliers(model, ss))[:, 0]



def hb_stable_states_by_ti(model, cat, value: float, *, t_settle: float = 2000.0, energy_tol: float = 0.1,
                           limit: int = 48) -> list[dict]:
    """The reverse of the time-integration check: every HB state that Hill's method calls stable at
    ``param = value`` (one per catalogued branch and localisation pattern, at most ``limit``) is
    polished by Newton there and integrated in time from its own initial state.

    *Confirmed* when the integration settles on a periodic orbit whose monodromy is stable, with the
    same number of vibrating masses and the energy per vibrating mass, ½ max_t x_i², within
    ``energy_tol`` (relative) of HB's (one harmonic: ½(a_i² + b_i²)). Returns one record per state (with the polished ``X``, ``omega``).

    With one harmonic, Hill's method misses the slow phase dynamics between neighbouring vibrating
    masses (their multipliers sit within ~0.03 of 1), so some one-harmonic "stable" states fail this
    check; harmonics (1, 3) classify them as the monodromy does.
    """
    from ..._stability._monodromy import initial_state
    from ...timeint import smooth

    basis = cat.basis
    param = cat.param
    m = model.with_params(**{param: value})
    picks, seen = [], set()
    for b in cat.branches:
        if b.stable is None or b.duplicate_of is not None:
            continue
        lam = b.param
        for i in range(len(lam) - 1):
            if (lam[i] - value) * (lam[i + 1] - value) > 0 or not (b.stable[i] and b.stable[i + 1]):
                continue
            w = 0.0 if lam[i + 1] == lam[i] else (value - lam[i]) / (lam[i + 1] - lam[i])
            y = (1 - w) * b.y[i] + w * b.y[i + 1]
            pat = canonical_pattern(localisation_pattern(basis, y[:-2]), cat.group)
            if (b.id, pat) not in seen and len(picks) < limit:
                seen.add((b.id, pat))
                picks.append((b.id, pat, y))
    records, sols = [], []
    for bid, pat, y in picks:
        sol = solve(m, omega=float(y[-2]), harmonics=basis.harmonics, guess=y[:-2], warn=False)
        if int(sol.status) == RESULTS.CONVERGED:
            records.append({"branch": int(bid), "pattern": pat, "n_vibrating": len(pat) - pat.count("0"),
                            "omega": float(sol.omega), "X": np.asarray(sol.X).tolist()})
            sols.append(sol)
    if not sols:
        return records
    n = m.n_dof
    u0 = np.stack([np.asarray(initial_state(basis, s.X, float(s.omega))) for s in sols])
    ss = smooth.steady_state(m, u0[:, :n], u0[:, n:], harmonics=(1, 3, 5), t_settle=t_settle)
    mu = _ti_mu_max(m, ss)
    th = np.linspace(0, 2 * np.pi, 256, endpoint=False)
    for r, s, k in zip(records, sols, range(len(sols))):
        r_hb = np.abs(basis.synthesis(th) @ np.asarray(basis.as_matrix(s.X))).max(axis=0)  # max_t |x_i|
        amp = np.asarray(ss.amplitude[k])
        vib = amp > 0.1 * amp.max()
        err = float(np.max(np.abs(r_hb[vib] ** 2 - amp[vib] ** 2) / amp[vib] ** 2))
        periodic = bool(ss.periodic[k])
        r.update(ti_status=smooth.SteadyStatus(int(ss.status[k])).name.lower(), ti_mu_max=None if not np.isfinite(mu[k])
                 else float(mu[k]), ti_n_vibrating=int(vib.sum()), energy_error=err)
        r["confirmed"] = bool(periodic and np.isfinite(mu[k]) and mu[k] < 1 + 1e-3 and int(vib.sum()) == r["n_vibrating"]
                              and err < energy_tol)
    return records
