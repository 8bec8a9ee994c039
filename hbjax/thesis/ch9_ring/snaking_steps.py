r"""The twelve 'steps' of the ring's snaking diagram (chapter 9, §9.4.3, Figs 9.5–9.7), by time integration.

The thesis reads twelve steps off Fig 9.5 ("at the first step one mass is moving ..., at the second step two
masses are moving and so on up to the twelfth"). :func:`snaking_steps` tests that statement dynamically:

1. **kick** k = 1 … n adjacent masses of the ring at ξ1 (displacement ±``amplitude``, in phase ``+ + +`` or in
   antiphase ``+ − +``; :func:`hbjax.studies.isolas.kicked_initial_conditions`) and integrate
   (:func:`hbjax.timeint.smooth.steady_state`, Dopri8) in chunks of ``t_chunk`` until the state is periodic or
   ``t_max`` is reached. The state **persists** when it neither decays to rest nor spreads: at the end exactly k
   masses vibrate (normalised energy u_i = x_max,i²/max x_max² > ``vib_tol``, eq. 9.14); it has **settled**
   when it is periodic;
2. every settled state gets its Floquet multipliers from the **monodromy** matrix of the time integration
   (:func:`hbjax.thesis.ch9_ring.study.ti_multipliers`; stable when all non-trivial |μ| < 1 + ``mu_tol``);
3. every persisting state is polished by Newton on ``harmonics`` (default (1, 3)) from its last period and
   analysed by **Hill's method** on that basis (:func:`hbjax.floquet`): the HB state's U_max and multipliers
   are the independent check of the time integration's;
4. with a ``catalogue`` (:class:`hbjax.studies.isolas.Catalogue` on the same basis) each polished state is
   **placed on the snaking diagram**: the branch crossing ξ1 nearest to it modulo the ring's symmetry group
   (:func:`hbjax.studies.isolas.symmetric_distance`), confirmed by a Newton solve from that crossing that must
   land on the same state (distance < ``match_tol``).

A step k is *found* when some kicked state with k vibrating masses has settled; *stable* when one of them is
stable by its monodromy.

References: A. Papangelo et al., *Snaking bifurcations in a self-excited oscillator chain with cyclic
symmetry*, CNSNS 44 (2017) 108–119; J. Burke & E. Knobloch, *Homoclinic snaking: structure and stability*,
Chaos 17 (2007) 037102.
"""

from __future__ import annotations

import time

import numpy as np

from ..._residual import make_basis
from ..._results import RESULTS
from ..._solve import solve
from ...fourier import embed
from ...studies.isolas import (
    Catalogue,
    canonical_pattern,
    kicked_initial_conditions,
    localisation_pattern,
    symmetric_distance,
    u_max,
)
from .study import ring_group, ti_multipliers

__all__ = ["snaking_steps", "place_on_catalogue"]


def place_on_catalogue(model, cat: Catalogue, X, omega: float, *, value: float | None = None, candidates: int = 3,
                       match_tol: float = 1e-6) -> dict | None:
    """The catalogued branch through the HB state ``(X, ω)`` at ``cat.param = value`` (modulo symmetry).

    Candidates: every crossing of ``value`` by a symmetry-unique branch, linearly interpolated; the
    ``candidates`` nearest by :func:`symmetric_distance` are Newton-solved at ``value`` and the first that lands
    within ``match_tol`` of X (modulo symmetry) is the match. Returns ``{branch, index, distance_interp,
    distance, stable_hill, n_vibrating}`` (``stable_hill``: Hill's verdict stored in the catalogue at both ends of
    the crossing segment; ``None`` when they differ), or ``None`` when no crossing matches.
    """
    basis = cat.basis
    value = float(model.params[cat.param]) if value is None else float(value)
    m = model.with_params(**{cat.param: value})
    X = np.asarray(X, dtype=float)
    cands = []
    for b in cat.unique:
        lam = b.param
        idx = np.flatnonzero((lam[:-1] - value) * (lam[1:] - value) <= 0)
        for i in idx:
            w = 0.0 if lam[i + 1] == lam[i] else (value - lam[i]) / (lam[i + 1] - lam[i])
            y = (1 - w) * b.y[i] + w * b.y[i + 1]
            cands.append((symmetric_distance(basis, X, y[:-2], cat.group), b, int(i), y))
    cands.sort(key=lambda c: c[0])
    for d0, b, i, y in cands[:candidates]:
        sol = solve(m, omega=float(y[-2]), harmonics=basis.harmonics, guess=y[:-2], warn=False)
        if int(sol.status) != RESULTS.CONVERGED:
            continue
        d = symmetric_distance(basis, X, np.asarray(sol.X), cat.group)
        if d < match_tol:
            st = None
            if b.stable is not None and bool(b.stable[i]) == bool(b.stable[i + 1]):
                st = bool(b.stable[i])
            pat = canonical_pattern(localisation_pattern(basis, y[:-2]), cat.group)
            return {"branch": int(b.id), "index": i, "distance_interp": float(d0), "distance": float(d),
                    "stable_hill": st, "n_vibrating": len(pat) - pat.count("0")}
    return None


def _integrate_until_periodic(model, x0, t_chunk, t_max, say):
    """Time integration from rest velocities at the displacements ``x0`` (m, n) in chunks of ``t_chunk`` until each
    is periodic or ``t_max`` (each chunk restarts from the last state of the previous one). Returns, per initial
    condition, ``(steady-state result, lane)`` of its last chunk and the time it ended at."""
    from ...timeint import smooth

    n = x0.shape[1]
    y = np.concatenate([x0, np.zeros_like(x0)], axis=1)
    t_end = np.zeros(len(x0))
    ss_final = [None] * len(x0)
    todo = np.arange(len(x0))
    t = 0.0
    while len(todo) and t < t_max:
        lanes = np.resize(todo, len(x0))  # padded to one fixed batch: one compilation for every chunk
        ss = smooth.steady_state(model, y[lanes, :n], y[lanes, n:], harmonics=(1, 3, 5), t_settle=t_chunk)
        t += t_chunk
        for j, i in enumerate(todo):
            ss_final[i] = (ss, j)
            y[i] = np.asarray(ss.y[j])
            t_end[i] = t
        todo = todo[~np.asarray(ss.periodic)[:len(todo)]]
        say(f"  t = {t:.0f}: {len(x0) - len(todo)}/{len(x0)} settled")
    return ss_final, t_end


def snaking_steps(n: int = 12, xi1: float = 0.1, *, ks=None, kinds=("in_phase", "alternating"),
                  amplitude: float = 0.3, t_chunk: float = 4000.0, t_max: float = 16000.0, harmonics=(1, 3),
                  refine=(1, 3, 5, 7), coarse=(1,),
                  catalogue: Catalogue | None = None, vib_tol: float = 0.05, mu_tol: float = 1e-3,
                  progress=print) -> dict:
    """Time integration from k adjacent kicked masses of ``hb.models.ring(n, xi1)`` (see the module docstring).

    **Arguments:** ``ks``: block lengths (default 1 … n); ``kinds``: ``in_phase`` and/or ``alternating``;
    ``amplitude``: initial displacement of the kicked masses (units of x0); ``t_chunk``/``t_max``: integration
    chunk and total time (τ = ω0 t) before a state still drifting is called not settled; ``harmonics``: the
    HB basis of the polish, the Hill check and the ``catalogue``; ``refine``: a larger odd set on which the
    polished state is solved again (``U_max_ref``, ``omega_ref``, ``mu_ref``; ``None``: skipped); ``coarse``: a
    smaller set (default one harmonic, the thesis's) polished from the same period, with Hill's verdict there
    (``U_max_coarse``, ``mu_coarse``, ``stable_coarse``; ``None``: skipped).

    **Returns:** ``{"states": [per initial condition: label, k, kind, status, t_end, n_vibrating, persists,
    settled, pattern, U_max_ti, mu_ti (largest non-trivial |μ| of the monodromy), stable_ti, hb_converged,
    n_vibrating_hb, U_max_hb, mu_hill, stable_hill, on_catalogue], "steps": {k: found, stable}, counts,
    seconds}``.
    """
    from ..._stability._hill import floquet
    from ...models.ring import ring
    from ...timeint import smooth

    if not isinstance(n, (int, np.integer)) or n < 2:
        raise ValueError(f"n: the ring needs an integer >= 2 masses, got {n!r}")
    ks = list(range(1, n + 1)) if ks is None else [int(k) for k in ks]
    if not ks or min(ks) < 1 or max(ks) > n:
        raise ValueError(f"ks: block lengths must lie in 1..{n}, got {ks}")
    if not (0 < t_chunk <= t_max):
        raise ValueError(f"t_chunk, t_max: need 0 < t_chunk <= t_max, got {t_chunk}, {t_max}")
    if catalogue is not None and (catalogue.basis.n_dof != n or tuple(catalogue.basis.harmonics) != tuple(harmonics)):
        raise ValueError("catalogue: must be on the basis of `harmonics` for the same ring size")
    say = progress or (lambda *_: None)
    t0 = time.perf_counter()
    model = ring(n=n, xi1=xi1)
    x0_all, labels_all = kicked_initial_conditions(n, amplitude=amplitude, kinds=kinds)
    keep = [i for i, lab in enumerate(labels_all) if int(lab.split()[0]) in ks]
    x0, labels = x0_all[keep], [labels_all[i] for i in keep]
    # 1. integrate in chunks until periodic
    ss_final, t_end = _integrate_until_periodic(model, x0, t_chunk, t_max, say)
    t_ti = time.perf_counter() - t0
    states = []
    basis_hb = None
    for i, lab in enumerate(labels):
        ss, j = ss_final[i]
        k = int(lab.split()[0])
        amp = np.asarray(ss.amplitude[j])
        u = amp**2 / max(float(amp.max()) ** 2, 1e-300)
        nv = int((u > vib_tol).sum()) if amp.max() > 1e-6 else 0
        rec = {"label": lab, "k": k, "kind": lab.split()[1], "status": smooth.SteadyStatus(int(ss.status[j])).name.lower(),
               "t_end": float(t_end[i]), "n_vibrating": nv, "persists": nv == k, "settled": bool(ss.periodic[j]),
               "pattern": canonical_pattern(localisation_pattern(ss.basis, np.asarray(ss.X[j]), vib_tol), ring_group(n)) if nv else "",
               "U_max_ti": float(0.5 * np.sum(amp**2)), "x_max_ti": amp.tolist(), "mu_ti": np.nan, "stable_ti": None, "hb_converged": False,
               "n_vibrating_hb": 0, "U_max_hb": np.nan, "mu_hill": np.nan, "stable_hill": None, "omega_ti":
               float(ss.omega[j]), "omega_hb": np.nan, "on_catalogue": None, "U_max_ref": np.nan, "omega_ref": np.nan,
               "mu_ref": np.nan, "U_max_coarse": np.nan, "mu_coarse": np.nan, "stable_coarse": None}
        states.append(rec)
    # 2. monodromy of the settled states (one batch per distinct steady-state call)
    by_call = {}
    for i in range(len(labels)):
        ss, j = ss_final[i]
        by_call.setdefault(id(ss), (ss, []))[1].append((i, j))
    for ss, pairs in by_call.values():
        mus = ti_multipliers(model, ss)
        for i, j in pairs:
            if states[i]["settled"]:
                states[i]["mu_ti"] = float(np.abs(mus[j, 0]))
                states[i]["stable_ti"] = bool(states[i]["mu_ti"] < 1 + mu_tol)
    # 3. HB polish (harmonics) of every persisting state and Hill's multipliers
    for i in range(len(labels)):
        if not states[i]["persists"]:
            continue
        ss, j = ss_final[i]
        sol = smooth.to_solutions(model, ss, harmonics=harmonics, only_periodic=False)[j]
        if sol is None or int(sol.status) != RESULTS.CONVERGED:
            continue
        basis_hb = sol.basis
        X = np.asarray(sol.X)
        pat = canonical_pattern(localisation_pattern(basis_hb, X, vib_tol), ring_group(n))
        fl = floquet(sol)
        mu = float(np.max(np.abs(np.asarray(fl.multipliers))))
        states[i].update(hb_converged=True, n_vibrating_hb=len(pat) - pat.count("0"), U_max_hb=float(u_max(basis_hb, X)),
                         mu_hill=mu, stable_hill=bool(fl.stable), omega_hb=float(sol.omega), X_hb=X.tolist())
        if coarse:
            # the thesis's truncation: Newton on `coarse` from the same last period, Hill's method there
            cs = smooth.to_solutions(model, ss, harmonics=coarse, only_periodic=False)[j]
            if cs is not None and int(cs.status) == RESULTS.CONVERGED:
                fc = floquet(cs)
                states[i].update(U_max_coarse=float(u_max(cs.basis, np.asarray(cs.X))), stable_coarse=bool(fc.stable),
                                 mu_coarse=float(np.max(np.abs(np.asarray(fc.multipliers)))))
        if refine:
            # the refined solve: the same state on the larger basis (U_max and ω converge to the time integration's)
            fine = make_basis(model, refine)
            ref = solve(model, omega=float(sol.omega), harmonics=refine, guess=embed(basis_hb, fine, X), warn=False)
            if int(ref.status) == RESULTS.CONVERGED:
                states[i].update(U_max_ref=float(u_max(fine, np.asarray(ref.X))), omega_ref=float(ref.omega),
                                 mu_ref=float(np.max(np.abs(np.asarray(floquet(ref).multipliers)))))
        # 4. where it lies on the snaking diagram
        if catalogue is not None:
            states[i]["on_catalogue"] = place_on_catalogue(model, catalogue, X, float(sol.omega), value=xi1)
    steps = {}
    for k in ks:
        mine = [s for s in states if s["k"] == k]
        steps[k] = {"found": any(s["persists"] and s["settled"] for s in mine),
                    "stable": any(s["persists"] and s["settled"] and s["stable_ti"] for s in mine)}
    out = {"n": n, "xi1": xi1, "harmonics": list(harmonics), "ks": ks, "states": states, "steps": steps,
           "initial_conditions": len(states), "persisting": sum(s["persists"] for s in states),
           "settled": sum(s["persists"] and s["settled"] for s in states),
           "stable_ti": sum(bool(s["persists"] and s["settled"] and s["stable_ti"]) for s in states),
           "stable_hill": sum(bool(s["stable_hill"]) for s in states),
           "steps_found": sum(v["found"] for v in steps.values()), "steps_stable": sum(v["stable"] for v in steps.values()),
           "on_catalogue": sum(s["on_catalogue"] is not None for s in states),
           "seconds_ti": t_ti, "seconds": time.perf_counter() - t0}
    say(f"snaking steps: {out['persisting']}/{len(states)} persist, {out['settled']} settled, {out['stable_ti']} "
        f"stable (monodromy), {out['stable_hill']} stable (Hill {tuple(harmonics)}); steps found "
        f"{out['steps_found']}/{len(ks)}, stable {out['steps_stable']}; {out['seconds']:.1f} s")
    return out
