r"""The ring's snaking catalogue (chapter 9, issue 33): branches switched onto single-cluster states only, to a
finite end, resumable branch by branch; and the open tree without the rule, for a budget of sides.

:func:`snaking_catalogue` (``model`` a :func:`hbjax.models.ring`, ``seeds`` ``(X, ω)`` pairs or
:class:`hbjax.Solution` s at the model's ξ1):

1. every seed is corrected by Newton and continued both ways in ξ1 inside ``window`` (default [0, 0.2025], the
   bistability zone of Fig 9.5, up to the single oscillator's fold; a branch stops where it leaves the window —
   a bound, not a failure); stability (Hill) and its located branch points as in
   :func:`hbjax.studies.trace_isolas`;
2. at every located branch point of a kept branch both sides are switched
   (:func:`hbjax._continuation._switch.switch_start`, traced ``batch`` at a time by ``trace_switches``), queue
   first in, first out, in the order (branch id, branch point, side);
3. **the rule** (``rule=True``): every point of a traced branch is classified
   (:func:`hbjax.thesis.ch9_ring.patterns.classify`: vibrating masses — energy share above ``vib_frac`` — in one
   contiguous arc, neighbours in phase or anti-phase within ``phase_tol_deg``). A switched branch that leaves the
   class is cut at its first point outside it, kept as an **exit** and not switched further; a seed's branch keeps
   the in-class stretch around the seed (with the first outside point at either end) and is switched on it.
   ``rule=False`` (the open tree) switches everywhere; ``max_sides`` then caps the sides visited;
4. **symmetry** modulo D_n × sign × time shift by canonical keys
   (:class:`hbjax.thesis.ch9_ring.patterns.StateIndex`): a switch whose first point (parent excluded) or whose
   fourth traced point lies on a catalogued branch is ``known``; only new branches are stored.

**Resumable** (``out``): each new branch is written as ``branch_XXXX.npz`` and then the journal
``catalogue.json`` (atomic renames), which logs every visited side; a run killed at any moment and restarted
with the same ``out`` reloads the branches of the journal, rebuilds the queue of unvisited sides in the same
order, and goes on: nothing logged is traced again (a branch file without its journal entry — killed between
the two writes — is traced again and overwritten).

The catalogue's identity: :attr:`SnakingCatalogue.keys` — per kept branch a hash of its sorted canonical
pattern keys and its ξ1 / U_max ranges (rounded to 1e-4), the multiset that a resumed run must reproduce.

References: A. Papangelo et al., *Snaking bifurcations in a self-excited oscillator chain with cyclic symmetry*,
CNSNS 44 (2017) 108–119; J. Burke & E. Knobloch, *Homoclinic snaking: structure and stability*, Chaos 17 (2007)
037102; H. B. Keller (1977) and E. Doedel's AUTO notes for the branch switching.
"""

from __future__ import annotations

import hashlib
import json
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ... import _validate
from ..._problem import problem_for
from ..._residual import make_basis
from ..._results import RESULTS
from ...fourier import HarmonicBasis
from ...model import Model
from ...studies.isolas._trace import _as_solutions, _pad, _reindex, u_max
from .patterns import PHASE_TOL_DEG, VIB_FRAC, StateIndex, classify

__all__ = ["WINDOW", "SnakingBranch", "SnakingCatalogue", "snaking_catalogue", "step_seeds"]

#: the bistability zone of Fig 9.5 in ξ1: from the Hopf point 0 to the single oscillator's fold 0.2025
WINDOW = (0.0, 0.2025)
_FORMAT = 1


def step_seeds(model: Model, ks=None, kinds=("in_phase", "alternating")):
    """Anti-continuum seeds of the steps of Fig 9.5: k = 1 … n adjacent masses at the single oscillator's upper
    amplitude, in phase (``+ + +``) and alternating (``+ − +``), the rest at rest; returns (patterns, seeds)."""
    from ...studies.isolas._trace import anticontinuum_seeds

    n = model.n_dof
    ks = range(1, n + 1) if ks is None else ks
    pats = []
    for k in ks:
        for kind in kinds:
            b = "+" * k if kind == "in_phase" else "".join("+-"[j % 2] for j in range(k))
            p = b + "0" * (n - k)
            if p not in pats:
                pats.append(p)
    return pats, anticontinuum_seeds(model, pats, (1,))


@dataclass
class SnakingBranch:
    """One kept branch: points ``y`` = [X, ω, ξ1], ``U_max``, ``stable`` (Hill, on the catalogue's harmonics),
    located branch points ``bp_y``/``bp_t`` (switched unless ``exit``), ``origin``, ``status``, ``closed``, ``exit``
    (it left the single-cluster class: cut at ``y[-1]``, or ``y[0]`` for the lower end of a seed's branch)."""

    id: int
    y: np.ndarray
    U_max: np.ndarray
    stable: np.ndarray
    bp_y: np.ndarray
    bp_t: np.ndarray
    origin: dict
    status: str
    closed: bool
    exit: bool
    keys: list = field(default_factory=list)
    n_vibrating: tuple = (0, 0)

    @property
    def param(self):
        return self.y[:, -1]

    @property
    def X(self):
        return self.y[:, :-2]

    def identity(self) -> str:
        """Hash of the sorted pattern keys and the rounded ξ1 and U_max ranges (module docstring)."""
        r = lambda x: round(float(x), 4) + 0.0  # noqa: E731  (+0.0: no "-0.0")
        s = json.dumps([sorted(set(self.keys)), [r(self.param.min()), r(self.param.max())],
                        [r(self.U_max.min()), r(self.U_max.max())], bool(self.exit)])
        return hashlib.sha1(s.encode()).hexdigest()[:16]

    def record(self) -> dict:
        return {"id": self.id, "origin": self.origin, "status": self.status, "closed": self.closed, "exit": self.exit,
                "n_points": int(len(self.y)), "n_branch_points": int(len(self.bp_y)),
                "param_range": [float(self.param.min()), float(self.param.max())],
                "U_max_range": [float(self.U_max.min()), float(self.U_max.max())],
                "n_vibrating": list(self.n_vibrating), "keys": sorted(set(self.keys)), "identity": self.identity()}


@dataclass
class SnakingCatalogue:
    """The kept branches, the log of visited sides and the growth record (one row per visited side)."""

    basis: HarmonicBasis
    rule: bool
    window: tuple
    branches: list = field(default_factory=list)
    sides: list = field(default_factory=list)
    seeds_done: list = field(default_factory=list)
    seeds_skipped: dict = field(default_factory=dict)
    growth: list = field(default_factory=list)
    seconds: float = 0.0

    @property
    def pending(self) -> int:
        """Branch-point sides of kept, non-exit branches not yet visited (0: run to exhaustion)."""
        return 2 * sum(len(b.bp_y) for b in self.branches if not b.exit) - len(self.sides)

    @property
    def keys(self) -> list:
        return sorted(b.identity() for b in self.branches)

    def summary(self) -> dict:
        out = {k: sum(s["outcome"] == k for s in self.sides) for k in ("followed", "known", "failed")}
        return {"branches": len(self.branches), "exits": sum(b.exit for b in self.branches),
                "closed": sum(b.closed for b in self.branches), "sides": len(self.sides), "pending": self.pending,
                **out, "seconds": float(self.seconds), "rule": self.rule}

    def save(self, directory) -> Path:
        d = Path(directory)
        d.mkdir(parents=True, exist_ok=True)
        meta = {"format": _FORMAT, "harmonics": list(self.basis.harmonics), "n_dof": self.basis.n_dof,
                "n_time": self.basis.n_time, "rule": self.rule, "window": list(self.window),
                "summary": self.summary(), "seeds_done": self.seeds_done,
                "seeds_skipped": {str(k): v for k, v in self.seeds_skipped.items()}, "sides": self.sides,
                "growth": self.growth, "branches": [b.record() for b in self.branches]}
        tmp = d / "catalogue.json.tmp"
        tmp.write_text(json.dumps(meta, indent=1))
        tmp.replace(d / "catalogue.json")
        return d / "catalogue.json"

    @staticmethod
    def _write_branch(d: Path, b: SnakingBranch) -> None:
        tmp = d / f"branch_{b.id:04d}.tmp.npz"
        np.savez(tmp, y=b.y, U_max=b.U_max, stable=b.stable, bp_y=b.bp_y, bp_t=b.bp_t)
        tmp.replace(d / f"branch_{b.id:04d}.npz")

    @classmethod
    def load(cls, directory) -> "SnakingCatalogue":
        d = Path(directory)
        meta = json.loads((d / "catalogue.json").read_text())
        if meta.get("format") != _FORMAT:
            raise ValueError(f"out: {d} holds a catalogue of another format ({meta.get('format')})")
        basis = HarmonicBasis(tuple(meta["harmonics"]), int(meta["n_dof"]), int(meta["n_time"]))
        cat = cls(basis=basis, rule=bool(meta["rule"]), window=tuple(meta["window"]), sides=list(meta["sides"]),
                  seeds_done=list(meta["seeds_done"]), seeds_skipped={int(k): v for k, v in meta["seeds_skipped"].items()},
                  growth=list(meta["growth"]), seconds=float(meta["summary"]["seconds"]))
        for r in meta["branches"]:
            with np.load(d / f"branch_{r['id']:04d}.npz") as a:
                cat.branches.append(SnakingBranch(
                    id=r["id"], y=a["y"], U_max=a["U_max"], stable=a["stable"], bp_y=a["bp_y"], bp_t=a["bp_t"],
                    origin=r["origin"], status=r["status"], closed=r["closed"], exit=r["exit"], keys=list(r["keys"]),
                    n_vibrating=tuple(r["n_vibrating"])))
        return cat


def _classify_all(basis, X, vib_frac, phase_tol_deg):
    return [classify(basis, x, vib_frac, phase_tol_deg) for x in X]


def snaking_catalogue(model: Model, seeds, *, out=None, window=WINDOW, rule: bool = True, max_sides: int | None = None,
                      harmonics=(1,), ds: float = 0.005, ds_max: float = 0.02, max_points: int = 800, batch: int = 8,
                      vib_frac: float = VIB_FRAC, phase_tol_deg: float = PHASE_TOL_DEG, match_tol: float | None = None,
                      progress=print) -> SnakingCatalogue:
    """The snaking catalogue (``rule=True``) or the open tree (``rule=False``, ``max_sides``) from ``seeds``
    (module docstring). ``window``: the ξ1 interval; ``ds``/``ds_max``/``max_points``: continuation steps and the
    point cap per direction; ``batch``: continuations advanced together; ``match_tol``: the distance below which a
    point lies on a catalogued branch (default 0.75·ds_max); ``out``: the resumable directory."""
    from ..._continuation._entry import continuation
    from ..._continuation._switch import branch_point_source, switch_start, trace_switches
    from ..._stability._along_branch import locate_events
    from ..._stability._along_branch import stability as _stability

    if not isinstance(model, Model) or not model.autonomous or "xi1" not in model.params:
        raise ValueError("model: snaking_catalogue needs an autonomous ring model (hbjax.models.ring)")
    lo, hi = _validate.interval("window", window)
    if not isinstance(batch, int) or batch < 1:
        raise ValueError(f"batch: must be an integer >= 1, got {batch!r}")
    if max_sides is not None and (not isinstance(max_sides, int) or max_sides < 0):
        raise ValueError(f"max_sides: must be None or an integer >= 0, got {max_sides!r}")
    say = progress or (lambda *_: None)
    basis = make_basis(model, harmonics)
    problem = problem_for(model, basis, "xi1")
    tol = 0.75 * ds_max if match_tol is None else float(match_tol)
    cont_kw = dict(bounds=(lo, hi), ds=ds, ds_max=ds_max, max_points=max_points, max_events=32)
    d = None if out is None else Path(out)

    if d is not None and (d / "catalogue.json").exists():
        cat = SnakingCatalogue.load(d)
        if cat.basis != basis or cat.rule != rule or tuple(cat.window) != (lo, hi):
            raise ValueError(f"out: {d} holds a catalogue of other settings; choose a new directory")
        say(f"resuming from {d}: {len(cat.branches)} branches, {len(cat.sides)} sides visited")
    else:
        cat = SnakingCatalogue(basis=basis, rule=rule, window=(lo, hi))
    index = StateIndex(basis, vib_frac)
    for b in cat.branches:
        index.add(b.id, b.y)
    t_start = time.perf_counter() - cat.seconds

    def save(branch=None):
        cat.seconds = time.perf_counter() - t_start
        if d is not None:
            d.mkdir(parents=True, exist_ok=True)
            if branch is not None:
                cat._write_branch(d, branch)
            cat.save(d)

    def analyse(parts):
        """Join the two directions, stability and located branch points: (y, stable, bp_y, bp_t, status, closed)."""
        fwd = parts[0]
        if len(parts) == 1:
            br = fwd
        else:
            bwd = parts[1]
            y = np.concatenate([np.asarray(bwd.y)[::-1], np.asarray(fwd.y)[1:]])
            br = fwd.replace(y=y, tangent=np.concatenate([-np.asarray(bwd.tangent)[::-1], np.asarray(fwd.tangent)[1:]]),
                             iterations=np.concatenate([bwd.iterations[::-1], fwd.iterations[1:]]),
                             det_sign=np.concatenate([bwd.det_sign[::-1], fwd.det_sign[1:]]), events=_reindex(bwd, fwd))
        sb = _stability(br, locate=False)
        if any(e.kind == "branch_point" for e in br.events):
            sb = locate_events(sb, kinds=("branch_point",))
        y = np.asarray(sb.y)
        bps = [e for e in sb.events if e.kind == "branch_point" and e.converged]
        idx = np.array([int(e.index) for e in bps], int)
        bp_y = np.array([np.asarray(e.y, float) for e in bps]).reshape(len(bps), y.shape[1])
        bp_t = np.array([np.asarray(sb.tangent[e.index], float) for e in bps]).reshape(len(bps), y.shape[1])
        statuses = "+".join(sorted({p.status.name.lower() for p in parts}))
        closed = any(p.status.name == "CLOSED" for p in parts)
        return y, np.asarray(sb.stable, bool), bp_y, bp_t, idx, statuses, closed

    def keep(y, stable, bp_y, bp_t, idx, status, closed, origin, start=0):
        """Apply the rule around point ``start``; store the branch; returns it."""
        pats = _classify_all(basis, y[:, :-2], vib_frac, phase_tol_deg)
        a, b, is_exit = 0, len(y) - 1, False
        if rule:
            inside = np.array([p.single_cluster for p in pats])
            if not inside[start]:
                a = b = start
                is_exit = True
            else:
                out_hi = np.flatnonzero(~inside[start:])
                out_lo = np.flatnonzero(~inside[: start + 1][::-1])
                if out_hi.size:
                    b, is_exit = start + int(out_hi[0]), True
                if out_lo.size:
                    a, is_exit = start - int(out_lo[0]), True
            if is_exit and origin["kind"] == "switch":
                a = start  # a switched exit: from its start to its first point outside the class
        sel = slice(a, b + 1)
        m = (idx >= a) & (idx <= b)
        switched = not (is_exit and origin["kind"] == "switch")
        y2 = y[sel]
        br = SnakingBranch(id=len(cat.branches), y=y2, U_max=u_max(basis, y2[:, :-2]), stable=stable[sel],
                           bp_y=bp_y[m] if switched else bp_y[:0], bp_t=bp_t[m] if switched else bp_t[:0],
                           origin=origin, status=status + ("+exit" if is_exit else ""), closed=closed and not is_exit,
                           exit=is_exit if origin["kind"] == "switch" else False,
                           keys=[p.key for p in pats[sel]],
                           n_vibrating=(min(p.n_vibrating for p in pats[sel]), max(p.n_vibrating for p in pats[sel])))
        br.origin = dict(origin, cut=[int(a), int(b)] if (a, b) != (0, len(y) - 1) else None)
        cat.branches.append(br)
        index.add(br.id, br.y)
        return br

    def grow():
        cat.growth.append({"sides": len(cat.sides), "branches": len(cat.branches),
                           "exits": sum(b.exit for b in cat.branches), "pending": cat.pending,
                           "seconds": round(time.perf_counter() - t_start, 3)})

    def line(br):
        say(f"branch {br.id:3d} [{br.origin['kind']} {br.origin.get('from', br.origin.get('seed'))}] {br.status}: "
            f"{len(br.y)} points, xi1 in [{br.param.min():.4f}, {br.param.max():.4f}], vibrating "
            f"{br.n_vibrating[0]}-{br.n_vibrating[1]}, {len(br.bp_y)} branch points"
            + (" (exit)" if br.exit else "") + f"; {len(cat.branches)} kept, {cat.pending} sides pending")

    # 1. seeds: corrected, both directions, `batch` at a time
    sols = _as_solutions(model, seeds, basis)
    lam0 = float(model.params["xi1"])
    todo = []
    for i, s in enumerate(sols):
        if i in cat.seeds_done or i in cat.seeds_skipped:
            continue
        if s is None or int(s.status) != RESULTS.CONVERGED:
            cat.seeds_skipped[i] = "did not converge"
        elif float(u_max(basis, np.asarray(s.X))) < 1e-6:
            cat.seeds_skipped[i] = "at rest"
        elif rule and not classify(basis, np.asarray(s.X), vib_frac, phase_tol_deg).single_cluster:
            cat.seeds_skipped[i] = "not single-cluster"
        else:
            todo.append(i)
    for g0 in range(0, len(todo), batch):
        group = []
        for i in todo[g0:g0 + batch]:
            y0 = np.concatenate([np.asarray(sols[i].X), [float(sols[i].omega), lam0]])
            on = index.find(y0, tol)
            if on is not None:
                cat.seeds_skipped[i] = f"on branch {on}"
                cat.seeds_done.append(i)
            else:
                group.append(i)
        if not group:
            save()
            continue
        starts = [sols[i] for i in group]
        fwd = continuation(model, "xi1", _pad(starts, batch), direction=1.0, warn=False, **cont_kw)
        bwd = continuation(model, "xi1", _pad(starts, batch), direction=-1.0, warn=False, **cont_kw)
        for k, i in enumerate(group):
            y0 = np.concatenate([np.asarray(sols[i].X), [float(sols[i].omega), lam0]])
            on = index.find(y0, tol)  # on a branch traced earlier in this group
            if on is not None:
                cat.seeds_skipped[i] = f"on branch {on}"
                cat.seeds_done.append(i)
                save()
                continue
            parts = [fwd[k]] if fwd[k].status.name == "CLOSED" else [fwd[k], bwd[k]]
            y, stable, bp_y, bp_t, idx, status, closed = analyse(parts)
            start = 0 if len(parts) == 1 else len(np.asarray(bwd[k].y)) - 1
            br = keep(y, stable, bp_y, bp_t, idx + 0, status, closed, {"kind": "seed", "seed": int(i)}, start)
            cat.seeds_done.append(i)
            save(br)
            line(br)

    # 2. the queue of unvisited sides, in (branch, branch point, side) order
    def queue():
        done = {(s["branch"], s["bp"], s["side"]) for s in cat.sides}
        return [(b.id, j, side) for b in cat.branches if not b.exit for j in range(len(b.bp_y))
                for side in (1, -1) if (b.id, j, side) not in done]

    def log(bid, j, side, outcome, target=None):
        cat.sides.append({"branch": int(bid), "bp": int(j), "side": int(side), "outcome": outcome,
                          "target": None if target is None else int(target)})

    cap = np.inf if max_sides is None else max_sides
    while len(cat.sides) < cap:
        q = queue()
        if not q:
            break
        starts = []
        ids = {b.id: b for b in cat.branches}
        for bid, j, side in q:
            if len(starts) >= batch or len(cat.sides) + len(starts) >= cap:
                break
            b = ids[bid]
            where = f"switch at branch {bid} bp {j} (xi1 = {b.bp_y[j, -1]:.5f}, side {side:+d})"
            try:
                src, ev = branch_point_source(problem, b.bp_y[j], b.bp_t[j])
                st = switch_start(src, ev, side=float(side), bounds=(lo, hi))
            except (RuntimeError, ValueError) as err:  # HBError is a RuntimeError
                say(f"  {where} failed: {err}")
                log(bid, j, side, "failed")
                grow()
                save()
                continue
            known = index.find(np.asarray(st.y1), tol, exclude=(bid,))
            if known is not None:
                log(bid, j, side, "known", known)
                grow()
                save()
                continue
            starts.append((bid, j, side, st))
        if not starts:
            continue
        traced = trace_switches(_pad([st for *_, st in starts], batch), ds=ds, ds_max=ds_max, max_points=max_points,
                                max_events=32, warn=False)
        for (bid, j, side, _), nb in zip(starts, traced):
            y = np.asarray(nb.y)
            known = index.find(y[min(3, len(y) - 1)], tol)
            if known is not None:
                log(bid, j, side, "known", known)
                grow()
                save()
                continue
            yy, stable, bp_y, bp_t, idx, status, closed = analyse([nb])
            br = keep(yy, stable, bp_y, bp_t, idx, status, closed,
                      {"kind": "switch", "from": int(bid), "bp": int(j), "side": int(side)}, 0)
            log(bid, j, side, "followed", br.id)
            grow()
            save(br)
            line(br)
    save()
    return cat
