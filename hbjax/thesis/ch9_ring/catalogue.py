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

**Resumable** (``out``): each new branch is written as ``branch_XXXX.npz`` and the journal ``catalogue.json``
(atomic renames), which logs every visited side, after every seed and every batch of switched sides; a run
killed at any moment and restarted with the same ``out`` reloads the branches of the journal, rebuilds the
queue of unvisited sides in the same order, and goes on: nothing logged is traced again (the sides of a batch
killed before its journal was written, and their branch files, are traced again and overwritten).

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
from ...studies.isolas import SymmetryGroup, as_solutions, join_directions, pad_batch, u_max
from .patterns import IN_ANTI, PHASE_TOL_DEG, VIB_FRAC, StateIndex, classify, classify_rows

__all__ = ["WINDOW", "SnakingBranch", "SnakingCatalogue", "snaking_catalogue", "step_seeds"]

#: the bistability zone of Fig 9.5 in ξ1: from the Hopf point 0 to the single oscillator's fold 0.2025
WINDOW = (0.0, 0.2025)
_FORMAT = 1


def step_seeds(model: Model, kinds=("in_phase", "alternating")):
    """Anti-continuum seeds of the steps of Fig 9.5: blocks of k = 1 … n adjacent masses at the single
    oscillator's upper amplitude, the rest at rest, with the phase patterns ``kinds`` of
    :func:`hbjax.thesis.ch9_ring.study.block_patterns` (``in_phase`` + + +, ``alternating`` + − +, ``quadrature``
    + i + j, ``travelling`` + i − j); returns (patterns, seeds)."""
    from ...studies.isolas import anticontinuum_seeds
    from .study import block_patterns

    pats = block_patterns(model.n_dof, kinds)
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
    settings: dict = field(default_factory=dict)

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
                "n_time": self.basis.n_time, "rule": self.rule, "window": list(self.window), "settings": self.settings,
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
        _validate.format_version(meta, _FORMAT, what="a snaking catalogue", path=d / "catalogue.json", key="format",
                                 name="format", hint="upgrade hbjax, or trace into another folder")
        basis = HarmonicBasis(tuple(meta["harmonics"]), int(meta["n_dof"]), int(meta["n_time"]))
        cat = cls(basis=basis, rule=bool(meta["rule"]), window=tuple(meta["window"]), sides=list(meta["sides"]),
                  seeds_done=list(meta["seeds_done"]), seeds_skipped={int(k): v for k, v in meta["seeds_skipped"].items()},
                  growth=list(meta["growth"]), seconds=float(meta["summary"]["seconds"]),
                  settings=dict(meta.get("settings", {})))
        for r in meta["branches"]:
            with np.load(d / f"branch_{r['id']:04d}.npz") as a:
                cat.branches.append(SnakingBranch(
                    id=r["id"], y=a["y"], U_max=a["U_max"], stable=a["stable"], bp_y=a["bp_y"], bp_t=a["bp_t"],
                    origin=r["origin"], status=r["status"], closed=r["closed"], exit=r["exit"], keys=list(r["keys"]),
                    n_vibrating=tuple(r["n_vibrating"])))
        return cat


def snaking_catalogue(model: Model, seeds, *, out=None, window=WINDOW, rule: bool = True, max_sides: int | None = None,
                      harmonics=(1,), ds: float = 0.005, ds_max: float = 0.02, max_points: int = 800, batch: int = 8,
                      vib_frac: float = VIB_FRAC, phase_tol_deg: float = PHASE_TOL_DEG, phases=IN_ANTI,
                      match_tol: float | None = None, group: SymmetryGroup | None = None,
                      progress=print) -> SnakingCatalogue:
    """The snaking catalogue (``rule=True``) or the open tree (``rule=False``, ``max_sides``) from ``seeds``
    (module docstring). ``window``: the ξ1 interval; ``ds``/``ds_max``/``max_points``: continuation steps and the
    point cap per direction; ``batch``: continuations advanced together; ``vib_frac``, ``phases``,
    ``phase_tol_deg``: the rule (:func:`hbjax.thesis.ch9_ring.patterns.classify`); ``match_tol``: the distance below
    which a point lies on a catalogued branch (default 0.75·ds_max); ``group``: the
    :class:`hbjax.studies.isolas.SymmetryGroup` the branches are unique modulo (default ``None``: D_n × sign × time
    shift of the ring's n masses; :class:`hbjax.thesis.ch9_ring.patterns.StateIndex`); ``out``: the resumable
    directory."""
    if not isinstance(model, Model) or not model.autonomous or "xi1" not in model.params:
        raise ValueError("model: snaking_catalogue needs an autonomous ring model (hbjax.models.ring)")
    lo, hi = _validate.interval("window", window)
    if not isinstance(batch, int) or batch < 1:
        raise ValueError(f"batch: must be an integer >= 1, got {batch!r}")
    if max_sides is not None and (not isinstance(max_sides, int) or max_sides < 0):
        raise ValueError(f"max_sides: must be None or an integer >= 0, got {max_sides!r}")
    _validate.positive("ds", ds)
    _validate.positive("ds_max", ds_max)
    group = SymmetryGroup.dihedral(model.n_dof) if group is None else group
    if not isinstance(group, SymmetryGroup):
        raise ValueError(f"group: must be a hbjax.studies.isolas.SymmetryGroup (or None for D_n), got {group!r}")
    group.check(model.n_dof, "group")
    run = _Run(model, (lo, hi), rule, harmonics, dict(ds=ds, ds_max=ds_max, max_points=max_points), batch,
               dict(vib_frac=vib_frac, phase_tol_deg=phase_tol_deg, phases=tuple(float(x) for x in phases),
                    group=group), 0.75 * ds_max if match_tol is None else float(match_tol), out, progress)
    run.seeds(seeds)
    run.switches(np.inf if max_sides is None else max_sides)
    run.save()
    return run.cat


def _settings(how, steps) -> dict:
    """The settings as the journal stores them (tuples as lists, the group as its record)."""
    return json.loads(json.dumps({**how, "group": how["group"].record(), **steps}))


def _stored_settings(cat: "SnakingCatalogue") -> dict:
    """A loaded journal's settings; journals written before the group was an argument are D_n × sign."""
    return {"group": SymmetryGroup.dihedral(cat.basis.n_dof).record(), **cat.settings}


class _Run:
    """One (possibly resumed) catalogue run: the catalogue, its key index and the steps of the algorithm."""

    def __init__(self, model, window, rule, harmonics, steps, batch, how, tol, out, progress):
        self.model, self.window, self.rule, self.batch, self.tol = model, window, rule, batch, tol
        self.how, self.steps = how, steps  # how: the classifier's settings
        self.say = progress or (lambda *_: None)
        self.basis = make_basis(model, harmonics)
        self.problem = problem_for(model, self.basis, "xi1")
        self.dir = None if out is None else Path(out)
        if self.dir is not None and (self.dir / "catalogue.json").exists():
            self.cat = SnakingCatalogue.load(self.dir)
            if (self.cat.basis != self.basis or self.cat.rule != rule or tuple(self.cat.window) != tuple(window)
                    or _stored_settings(self.cat) != _settings(how, steps)):
                raise ValueError(f"out: {self.dir} holds a catalogue of other settings; choose a new directory")
            self.say(f"resuming from {self.dir}: {len(self.cat.branches)} branches, {len(self.cat.sides)} sides visited")
        else:
            self.cat = SnakingCatalogue(basis=self.basis, rule=rule, window=tuple(window), settings=_settings(how, steps))
        self.index = StateIndex(self.basis, how["vib_frac"], how["group"])
        for b in self.cat.branches:
            self.index.add(b.id, b.y)
        self.t_start = time.perf_counter() - self.cat.seconds

    # -- bookkeeping
    def save(self, branch=None):
        self.cat.seconds = time.perf_counter() - self.t_start
        if self.dir is not None:
            self.dir.mkdir(parents=True, exist_ok=True)
            if branch is not None:
                self.cat._write_branch(self.dir, branch)  # the branch first, then the journal that names it
            self.cat.save(self.dir)

    def log(self, bid, j, side, outcome, target=None, branch=None):
        """Log a visited side (and write its new branch's file); the journal is saved after each batch."""
        self.cat.sides.append({"branch": int(bid), "bp": int(j), "side": int(side), "outcome": outcome,
                               "target": None if target is None else int(target)})
        c = self.cat
        c.growth.append({"sides": len(c.sides), "branches": len(c.branches), "exits": sum(b.exit for b in c.branches),
                         "pending": c.pending, "seconds": round(time.perf_counter() - self.t_start, 3)})
        if branch is not None and self.dir is not None:
            self.dir.mkdir(parents=True, exist_ok=True)
            self.cat._write_branch(self.dir, branch)

    def line(self, br):
        o = br.origin
        self.say(f"branch {br.id:3d} [{o['kind']} {o.get('from', o.get('seed'))}] {br.status}: {len(br.y)} points, "
                 f"xi1 in [{br.param.min():.4f}, {br.param.max():.4f}], vibrating {br.n_vibrating[0]}-"
                 f"{br.n_vibrating[1]}, {len(br.bp_y)} branch points" + (" (exit)" if br.exit else "")
                 + f"; {len(self.cat.branches)} kept, {self.cat.pending} sides pending")

    # -- one traced branch
    def analyse(self, parts):
        """Join the two directions, stability and located branch points: (y, stable, bp_y, bp_t, bp index,
        status, closed)."""
        from ..._stability._along_branch import locate_events
        from ..._stability._along_branch import stability as _stability

        br = join_directions(parts)
        sb = _stability(br, locate=False)
        if any(e.kind == "branch_point" for e in br.events):
            sb = locate_events(sb, kinds=("branch_point",))
        y = np.asarray(sb.y)
        bps = [e for e in sb.events if e.kind == "branch_point" and e.converged]
        idx = np.array([int(e.index) for e in bps], int)
        bp_y = np.array([np.asarray(e.y, float) for e in bps]).reshape(len(bps), y.shape[1])
        bp_t = np.array([np.asarray(sb.tangent[e.index], float) for e in bps]).reshape(len(bps), y.shape[1])
        status = "+".join(sorted({p.status.name.lower() for p in parts}))
        return y, np.asarray(sb.stable, bool), bp_y, bp_t, idx, status, any(p.status.name == "CLOSED" for p in parts)

    def cut(self, pats, start, switched):
        """The kept stretch [a, b] of a branch under the rule, and whether it left the class."""
        a, b = 0, len(pats) - 1
        if not self.rule:
            return a, b, False
        inside = np.array([p.single_cluster for p in pats])
        if not inside[start]:
            return start, start, True
        out_hi = np.flatnonzero(~inside[start:])
        out_lo = np.flatnonzero(~inside[: start + 1][::-1])
        b = start + int(out_hi[0]) if out_hi.size else b
        a = start - int(out_lo[0]) if out_lo.size else a
        left = bool(out_hi.size or out_lo.size)
        return (start if (left and switched) else a), b, left

    def keep(self, traced, origin, start=0):
        """Classify, apply the rule around point ``start``, store the branch; returns it."""
        y, stable, bp_y, bp_t, idx, status, closed = traced
        basis = self.basis
        pats = classify_rows(basis, y[:, :-2], **self.how)
        switched = origin["kind"] == "switch"
        a, b, left = self.cut(pats, start, switched)
        exit_ = left and switched
        m = (idx >= a) & (idx <= b) & (not exit_)
        sel = slice(a, b + 1)
        y2 = y[sel]
        nv = [p.n_vibrating for p in pats[sel]]
        br = SnakingBranch(id=len(self.cat.branches), y=y2, U_max=u_max(basis, y2[:, :-2]), stable=stable[sel],
                           bp_y=bp_y[m], bp_t=bp_t[m], origin=dict(origin, cut=None if (a, b) == (0, len(y) - 1)
                                                                   else [int(a), int(b)]),
                           status=status + ("+left_class" if left else ""), closed=closed and not left, exit=exit_,
                           keys=[p.key for p in pats[sel]], n_vibrating=(min(nv), max(nv)))
        self.cat.branches.append(br)
        self.index.add(br.id, br.y)
        return br

    # -- 1. seeds
    def seeds(self, seeds):
        from ..._continuation._entry import continuation

        cat, basis = self.cat, self.basis
        sols = as_solutions(self.model, seeds, basis)
        lam0 = float(self.model.params["xi1"])
        todo = []
        for i, s in enumerate(sols):
            if i in cat.seeds_done or i in cat.seeds_skipped:
                continue
            if s is None or int(s.status) != RESULTS.CONVERGED:
                cat.seeds_skipped[i] = "did not converge"
            elif float(u_max(basis, np.asarray(s.X))) < 1e-6:
                cat.seeds_skipped[i] = "at rest"
            elif self.rule and not classify(basis, np.asarray(s.X), **self.how).single_cluster:
                cat.seeds_skipped[i] = "not single-cluster"
            else:
                todo.append(i)
        point = {i: np.concatenate([np.asarray(sols[i].X), [float(sols[i].omega), lam0]]) for i in todo}
        kw = dict(bounds=self.window, max_events=32, warn=False, **self.steps)
        for g0 in range(0, len(todo), self.batch):
            group = [i for i in todo[g0:g0 + self.batch] if self._seed_known(i, point[i]) is None]
            if not group:
                self.save()
                continue
            starts = pad_batch([sols[i] for i in group], self.batch)
            fwd = continuation(self.model, "xi1", starts, direction=1.0, **kw)
            bwd = continuation(self.model, "xi1", starts, direction=-1.0, **kw)
            for k, i in enumerate(group):
                if self._seed_known(i, point[i]) is not None:  # on a branch traced earlier in this group
                    self.save()
                    continue
                parts = [fwd[k]] if fwd[k].status.name == "CLOSED" else [fwd[k], bwd[k]]
                start = 0 if len(parts) == 1 else len(np.asarray(bwd[k].y)) - 1
                br = self.keep(self.analyse(parts), {"kind": "seed", "seed": int(i)}, start)
                cat.seeds_done.append(i)
                self.save(br)
                self.line(br)

    def _seed_known(self, i, y0):
        on = self.index.find(y0, self.tol)
        if on is not None:
            self.cat.seeds_skipped[i] = f"on branch {on}"
            self.cat.seeds_done.append(i)
        return on

    # -- 2.-4. switching
    def queue(self):
        """The unvisited sides of the kept, non-exit branches, in (branch, branch point, side) order."""
        done = {(s["branch"], s["bp"], s["side"]) for s in self.cat.sides}
        return [(b.id, j, side) for b in self.cat.branches if not b.exit for j in range(len(b.bp_y))
                for side in (1, -1) if (b.id, j, side) not in done]

    def switches(self, cap):
        from ..._continuation._switch import trace_switches

        while len(self.cat.sides) < cap:
            q = self.queue()
            if not q:
                return
            starts = self._starts(q, cap)
            if not starts:
                self.save()
                continue
            traced = trace_switches(pad_batch([st for *_, st in starts], self.batch), max_events=32, warn=False,
                                    **self.steps)
            for (bid, j, side, _), nb in zip(starts, traced):
                y = np.asarray(nb.y)
                known = self.index.find(y[min(3, len(y) - 1)], self.tol)
                if known is not None:
                    self.log(bid, j, side, "known", known)
                    continue
                br = self.keep(self.analyse([nb]), {"kind": "switch", "from": int(bid), "bp": int(j), "side": int(side)})
                self.log(bid, j, side, "followed", br.id, branch=br)
                self.line(br)
            self.save()

    def _starts(self, q, cap):
        """The first points of up to ``batch`` new switched branches from the queue (known and failed sides are
        logged on the way)."""
        from ..._continuation._switch import branch_point_source, switch_start

        ids = {b.id: b for b in self.cat.branches}
        starts = []
        for bid, j, side in q:
            if len(starts) >= self.batch or len(self.cat.sides) + len(starts) >= cap:
                break
            b = ids[bid]
            try:
                src, ev = branch_point_source(self.problem, b.bp_y[j], b.bp_t[j])
                st = switch_start(src, ev, side=float(side), bounds=self.window)
            except (RuntimeError, ValueError) as err:  # HBError is a RuntimeError
                self.say(f"  switch at branch {bid} bp {j} (xi1 = {b.bp_y[j, -1]:.5f}, side {side:+d}) failed: {err}")
                self.log(bid, j, side, "failed")
                continue
            known = self.index.find(np.asarray(st.y1), self.tol, exclude=(bid,))
            if known is not None:
                self.log(bid, j, side, "known", known)
                continue
            starts.append((bid, j, side, st))
        return starts


def ci_catalogue(out=None, progress=None) -> SnakingCatalogue:
    """The CI-size snaking catalogue: a 4-mass ring at ξ1 = 0.1, H = 1, the step seeds (k = 1 … 4, in phase and
    alternating), at most 300 points per direction, batches of 4 (``tests/data/snaking_ci.json`` stores its keys)."""
    from ...models.ring import ring

    m = ring(n=4, xi1=0.1)
    _, seeds = step_seeds(m)
    return snaking_catalogue(m, seeds, out=out, max_points=300, batch=4, progress=progress)
