r"""Branches of any length: the Python driver of the compiled PALC chunks (the entry points ``hb.frf`` and
``hb.continuation`` that call it are :mod:`._entry`).

:func:`continue_branch` traces one branch of any :mod:`problem <hbjax._problem>` (or a batch of
them with one structure) by calling the compiled chunk of :mod:`hbjax._continuation._palc` until every branch has
reached a bound, closed or failed. Each call resumes from the loop state of the last with the same
executable, so a long branch costs no recompilation; ``progress=True`` shows a bar (points, current
λ) and ``save_to=DIR`` writes every finished chunk to ``DIR/chunk_XXXXX.npz`` as it comes, so an
interrupted long branch keeps what it computed (``format_version``: :data:`CHUNK_FORMAT`; ``status``; per lane
``b`` the chunk's points ``Y_b`` and tangents ``T_b``). A batch runs as one compiled call per chunk, vmapped
on accelerators and ``lax.map``-ped over the lanes on a CPU (where vmap gains nothing: every lane
would wait for the longest, and both sides of every select run), see ``batching``.

A failed lane warns once with its index, its parameters and its status (``throw=True`` raises
:class:`hbjax.HBError` instead, after the whole batch has run); ``Branch.status`` says how each ended.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from functools import partial
from pathlib import Path

import jax
import numpy as np
from jax.flatten_util import ravel_pytree

from .. import _validate
from .._jit import jit
from .._newton import Newton
from .._pytree import stack
from .._problem import AbstractProblem
from .._results import RESULTS, HBError, report
from ._branch import Branch, Event
from ._events import DEFAULT_EVENTS, AbstractEvent
from ._corner import pass_corner
from ._jump import jump_over, off_branch, singular
from ._palc import PALC, STEP, LoopConfig, flat_state, initial_state, make_settings, run_chunk

__all__ = ["ContinuationOptions", "continue_branch", "batch_mode", "resolve"]

#: corners (._corner) one branch may pass after the compiled loop gave up at them
MAX_CORNERS = 16
#: nearly singular stretches (._jump) one branch may jump over (each jump moves it on by at least 0.02 in the scaled
#: arclength; NLvib 04's tongue tips take about ten each)
MAX_JUMPS = 128

#: version of the layout of the ``save_to`` chunk files (stored in each as ``format_version``)
CHUNK_FORMAT = 1


@dataclass(frozen=True)
class ContinuationOptions:
    """Former options object (kept for existing callers): limits and batching of the continuation.

    ``max_points`` (None: no cap), ``max_events`` (event slots per chunk), ``max_corrector``, ``n_opt``,
    ``newton`` (:class:`hbjax.Newton`), ``batching`` (see :func:`batch_mode`). New code passes
    :class:`hbjax.PALC` and keywords to the entry points instead.
    """

    max_points: int | None = None
    max_events: int = 8
    max_corrector: int = 10
    n_opt: int = 3
    newton: Newton = Newton()
    batching: str = "auto"

    def __post_init__(self):
        for name in ("max_events", "max_corrector", "n_opt"):
            v = getattr(self, name)
            if not isinstance(v, (int, np.integer)) or v < 1:
                raise ValueError(f"{name}: must be an integer >= 1, got {v!r}")
        _check_max_points(self.max_points)
        batch_mode(self.batching)


def _check_max_points(max_points):
    if max_points is not None and (not isinstance(max_points, (int, np.integer)) or max_points < 2):
        raise ValueError(f"max_points: must be None (no cap) or an integer >= 2, got {max_points!r}")


def batch_mode(batching: str = "auto") -> str:
    """``"vmap"`` or ``"map"``: ``batching``, with ``"auto"`` resolved by ``$HBJAX_BATCHING`` if set, else
    ``"map"`` on a CPU and ``"vmap"`` on accelerators."""
    if batching not in ("auto", "vmap", "map"):
        raise ValueError(f"batching: must be 'auto', 'vmap' or 'map', got {batching!r}")
    if batching != "auto":
        return batching
    env = os.environ.get("HBJAX_BATCHING", "")
    if env:
        if env not in ("vmap", "map"):
            raise ValueError(f"HBJAX_BATCHING: must be 'vmap' or 'map', got {env!r}")
        return env
    return "map" if jax.default_backend() == "cpu" else "vmap"


def smooth(problem) -> bool:
    """Whether every nonlinear element of ``problem``'s model declares its force law smooth (``Element.smooth``:
    polynomials, the tanh friction law); then its branches have no corners, and :func:`._corner.pass_corner` is not
    tried after a collapse (at a branch point of a smooth system it would accept a point of the crossing branch:
    ``tests/test_engine.py``, the antiphase Duffing pair). The loop's own corner steps (natural steps after three
    failures, :mod:`._palc`) do not depend on it. A problem without a model or with
    an element that does not declare it is not smooth."""
    model = getattr(problem, "model", None)
    elements = getattr(model, "elements", None)
    return elements is not None and all(getattr(el, "smooth", False) for el in elements)


# -- the compiled pieces -------------------------------------------------------------------------------
def _start_state(problem, y_init, direction, ds, fixed_scale, n_events: int) -> np.ndarray:
    """The flat loop state before the start (host side: no compiled call)."""
    groups = np.asarray(problem.scale_groups)
    n_groups = int(np.max(groups)) + 1
    if fixed_scale is None:
        z = np.abs(np.asarray(y_init[:-1], dtype=float))
        scale0 = np.maximum(np.array([z[groups == g].max(initial=0.0) for g in range(n_groups)]), 1e-12)
    else:
        scale0 = np.full(n_groups, fixed_scale, dtype=float)
    return flat_state(initial_state(y_init, direction, ds, scale0, n_events))


_chunk_one = jit(run_chunk, static_argnames=("config",))


@partial(jit, static_argnames=("config",))
def _chunk_vmap(problems, states, st, config):
    return jax.vmap(run_chunk, in_axes=(0, 0, None, None))(problems, states, st, config)


@partial(jit, static_argnames=("config",))
def _chunk_map(problems, states, st, config):
    return jax.lax.map(lambda a: run_chunk(a[0], a[1], st, config), (problems, states))


# -- the driver ---------------------------------------------------------------------------------------
def continue_branch(
    problem: AbstractProblem | list[AbstractProblem],
    y_start,
    bounds: tuple[float, float],
    *,
    direction=1.0,
    palc: PALC | None = None,
    events: tuple[AbstractEvent, ...] = DEFAULT_EVENTS,
    max_points: int | None = None,
    chunk: int = 128,
    max_events: int = 8,
    newton: Newton = Newton(),
    batching: str = "auto",
    progress: bool = False,
    save_to=None,
    throw: bool = False,
    warn: bool = True,
    where: str = "continuation",
) -> Branch | list[Branch]:
    """Trace the branch of ``problem`` through ``y_start = [z, λ]`` within λ ∈ ``bounds``.

    ``direction`` ±1 (or one per lane) picks the initial sense of λ. A list of problems (one structure:
    same model constructor, harmonics and element types) with a list of starts is one batch and gives a
    list of :class:`hbjax.Branch`. ``events``: the in-loop events (:mod:`hbjax._continuation._events`) to locate.
    See the module notes for ``progress``, ``save_to``, ``throw``; ``chunk`` is the number of points per
    compiled call (shape-fixing: a new value compiles again). ``warn=False`` does not warn
    for failed branches (internal callers that read ``Branch.status`` themselves).
    """
    batched = isinstance(problem, (list, tuple))
    problems = list(problem) if batched else [problem]
    starts = [np.asarray(y, dtype=float) for y in (y_start if batched else [y_start])]
    if not problems or len(starts) != len(problems):
        raise ValueError(f"y_start: need one start per problem, got {len(starts)} for {len(problems)}")
    if len({jax.tree_util.tree_structure(p) for p in problems}) != 1:
        raise ValueError("problem: a batch must share one structure: same model constructor, harmonics and element types")
    n1 = problems[0].n_unknowns + 1
    for y in starts:
        if y.shape != (n1,):
            raise ValueError(f"y_start: expected [z, λ] of length {n1}, got shape {y.shape}")
    lo, hi = _validate.interval("bounds", bounds)
    for y in starts:
        if not lo <= y[-1] <= hi:
            raise ValueError(f"bounds: the start value λ = {y[-1]} lies outside {(lo, hi)}")
    dirs = np.broadcast_to(np.asarray(direction, dtype=float), (len(problems),))
    if not np.all(np.isin(dirs, (-1.0, 1.0))):
        raise ValueError(f"direction: must be +1 or -1, got {direction}")
    palc = palc or PALC()
    _check_max_points(max_points)
    if not (isinstance(chunk, (int, np.integer)) and chunk >= 2):
        raise ValueError(f"chunk: must be an integer >= 2, got {chunk!r}")
    events = tuple(events)
    for ev in events:
        if not isinstance(ev, AbstractEvent) or ev.needs_floquet:
            raise ValueError(f"events: {ev!r} is not an in-loop event (Floquet events are located by hb.locate_events)")
    if max_events < max(len(events), 1):
        raise ValueError(f"max_events: must be >= the number of events ({len(events)}), got {max_events}")
    config = LoopConfig(chunk=int(chunk), max_events=int(max_events), max_corrector=palc.max_corrector,
                        newton=newton, events=events, fixed_scale=palc.scale != "auto",
                        corners=not smooth(problems[0]))
    settings = make_settings(palc, (lo, hi), max_points)
    fixed = None if palc.scale == "auto" else float(palc.scale)
    mode = "one" if len(problems) == 1 else batch_mode(batching)

    states = np.stack([_start_state(p, y, d, palc.ds, fixed, len(events)) for p, y, d in zip(problems, starts, dirs)])
    if mode == "one":
        P, state = problems[0], states[0]
    else:
        P, state = stack(problems), states
    chunk_fn = {"one": _chunk_one, "vmap": _chunk_vmap, "map": _chunk_map}[mode]

    n_lanes = len(problems)
    pieces = [[] for _ in range(n_lanes)]
    found = [[] for _ in range(n_lanes)]
    bar = _progress_bar(progress, where)
    out_dir = Path(save_to) if save_to is not None else None
    if out_dir is not None:
        out_dir.mkdir(parents=True, exist_ok=True)
    n_chunks = 0
    resumed, kept, counts = [], set(), [[0, 0] for _ in problems]
    for _ in range(MAX_CORNERS + MAX_JUMPS + 1):
        state, status, n_chunks = _run_chunks(chunk_fn, P, state, settings, config, pieces, found, bar, out_dir,
                                              n_chunks, mode == "one")
        status = np.array(status)
        # a lane whose restart past a corner did not start keeps the collapse it had (not the restart's failure),
        # and is not tried again
        for b in resumed:
            if status[b] == RESULTS.START_FAILED:
                status[b] = RESULTS.STEP_COLLAPSED
                kept.add(b)
        # a branch that collapsed at a corner turning it by more than a right angle resumes past it (._corner)
        state, resumed = _resume(problems, state, status, pieces, palc, settings, config, newton, mode == "one",
                                 kept, counts)
        if not resumed:
            break
    if bar is not None:
        bar.close()

    branches = [_to_branch(problems[b], pieces[b], found[b], status[b], config, n_chunks) for b in range(n_lanes)]
    if warn or throw:
        _report_lanes(branches, problems, where, throw, batched)
    return branches if batched else branches[0]


def _run_chunks(chunk_fn, P, state, settings, config, pieces, found, bar, out_dir, n_chunks, one):
    """Call the compiled chunk until no lane runs; each lane's rows go into ``pieces`` and its events into ``found``
    (their rows counted from the lane's first point, over restarts past corners). Returns the state, the lanes'
    statuses and the number of chunks so far."""
    offsets = [sum(len(p["Y"]) for p in lane) for lane in pieces]
    while True:
        state, rows = chunk_fn(P, state, settings, config)
        rows = jax.tree_util.tree_map(np.asarray, rows)
        status = np.atleast_1d(rows["status"])
        if one:
            rows = {k: v[None] for k, v in rows.items()}
        for b in range(len(pieces)):
            n, ne = int(rows["n"][b]), int(rows["n_ev"][b])
            pieces[b].append({k: rows[k][b][:n] for k in ("Y", "T", "iters", "det")})
            found[b].extend((int(rows["ev_event"][b][j]), int(rows["ev_index"][b][j]) + offsets[b], rows["ev_y"][b][j],
                             bool(rows["ev_ok"][b][j])) for j in range(ne))
        if out_dir is not None:
            np.savez(out_dir / f"chunk_{n_chunks:05d}.npz", format_version=np.int64(CHUNK_FORMAT), status=status,
                     **{f"{k}_{b}": np.concatenate([p[k] for p in pieces[b][-1:]]) for b in range(len(pieces))
                        for k in ("Y", "T")})
        n_chunks += 1
        if bar is not None:
            last = [p[-1]["Y"][-1, -1] for p in pieces if len(p[-1]["Y"])]
            bar.update(int(np.sum(rows["n"])))
            if last:
                bar.set_postfix_str(f"λ = {last[-1]:.6g}, running {int(np.sum(status == RESULTS.RUNNING))}/{len(pieces)}")
        if not np.any(status == RESULTS.RUNNING):
            return state, status, n_chunks


def _resume(problems, state, status, pieces, palc: PALC, settings, config: LoopConfig, newton: Newton, one: bool,
            kept=frozenset(), counts=None):
    """The loop state with every lane that collapsed (and is not in ``kept``) restarted past the place where it
    collapsed, and the lanes that were: past a corner (:func:`._corner.pass_corner`), where the Jacobian is regular,
    or over a nearly singular stretch (:func:`._jump.jump_over`: the landing point is appended to the lane's
    points and the loop resumes from it with a step, not a start). A last point that is not a solution
    (:func:`._jump.off_branch`) is dropped first. ``counts``: per lane, the corners passed and the
    jumps made so far (updated; a lane past :data:`MAX_CORNERS` or :data:`MAX_JUMPS` is not resumed that way)."""
    counts = counts if counts is not None else [[0, 0] for _ in problems]
    resumed = []
    state = np.array(state)
    for b in np.flatnonzero(np.asarray(status) == RESULTS.STEP_COLLAPSED):
        if b in kept:
            continue
        Y = np.concatenate([p["Y"] for p in pieces[b]])
        T = np.concatenate([p["T"] for p in pieces[b]])
        if len(Y) < 2:
            continue
        problem = problems[b]
        if off_branch(problem, Y[-1]):
            # its last point is not a solution (._jump.off_branch): the branch ends, or resumes, at the one before
            _drop_last(pieces[b])
            Y, T = Y[:-1], T[:-1]
            if len(Y) < 2:
                continue
        flat = state if one else state[b]
        groups = np.asarray(problem.scale_groups)
        template = initial_state(np.zeros(Y.shape[1]), 1.0, 0.0, np.ones(int(groups.max()) + 1), len(config.events))
        scale = np.asarray(ravel_pytree(template)[1](np.asarray(flat)).scale)
        W = np.concatenate([(palc.weights[0] / scale[groups]) ** 2, [(palc.weights[1] / settings[4]) ** 2]])
        j_norm = singular(problem, Y[-1]) if counts[b][1] < MAX_JUMPS else None
        jumped = None if j_norm is None else jump_over(problem, Y[-1], T[-1], W, palc.max_angle, j_norm)
        if jumped is not None:
            counts[b][1] += 1
            y_new, t_new, h = jumped
            # the start, the reach and the count of points stay (closure, RETURNED and max_points see the whole
            # branch); no event is located on the first step (its test values at the jump's start are unknown)
            old = ravel_pytree(template)[1](np.asarray(flat))
            new = flat_state(old.replace(
                y=y_new, t=t_new, y_prev=y_new, t_prev=t_new, has_prev=False, ds=0.5 * h, fails=0, mode=STEP,
                status=RESULTS.RUNNING, ev_sign=np.zeros_like(old.ev_sign), ev_log=np.zeros_like(old.ev_log)))
            last = pieces[b][-1] if len(pieces[b][-1]["Y"]) else {"det": np.ones(1)}
            pieces[b].append({"Y": y_new[None], "T": t_new[None], "iters": np.zeros(1), "det": last["det"][-1:]})
        else:
            corners = config.corners and counts[b][0] < MAX_CORNERS
            past = pass_corner(problem, Y[-1], T[-1], W, newton) if corners else None
            if past is None:
                continue
            counts[b][0] += 1
            y_new, d = past
            new = flat_state(initial_state(y_new, 1.0, palc.ds_min * 1e4, scale, len(config.events)).replace(t=d, t0=d))
        if one:
            state = new
        else:
            state[b] = new
        resumed.append(int(b))
    return state, resumed


def _drop_last(lane):
    """Remove the last stored row of one lane's pieces."""
    for piece in reversed(lane):
        if len(piece["Y"]):
            for key in ("Y", "T", "iters", "det"):
                piece[key] = piece[key][:-1]
            return


def _progress_bar(progress, where):
    if not progress:
        return None
    from tqdm.auto import tqdm

    return tqdm(desc=where, unit="pt")


def _to_branch(problem, pieces, found, status, config: LoopConfig, n_chunks: int) -> Branch:
    cat = {k: np.concatenate([p[k] for p in pieces]) for k in ("Y", "T", "iters", "det")}
    evs = []
    for j, index, y, ok in found:
        kind = config.events[j].kind
        evs.append(Event(kind=kind, index=index, omega=float(problem.omega_of(y)), param=float(y[-1]),
                         X=problem.X_of(y), y=y, converged=ok))
    evs.sort(key=lambda e: e.index)
    return Branch(problem=problem, y=cat["Y"], tangent=cat["T"], iterations=cat["iters"], det_sign=cat["det"],
                  status=RESULTS(int(status)), events=tuple(evs), info={"chunks": n_chunks})


def _lane_label(problem, b, batched):
    params = getattr(problem.model, "params", {}) or {}
    shown = ", ".join(f"{k}={float(np.asarray(v)):.6g}" for k, v in params.items() if np.ndim(v) == 0)
    return (f"lane {b}" if batched else "") + (f" ({shown})" if shown else "")


def _report_lanes(branches, problems, where, throw, batched):
    failed = [(b, br) for b, br in enumerate(branches) if not br.ok]
    if not failed:
        return
    details = [f"{_lane_label(problems[b], b, batched).strip()}: {br.status.message} at λ = "
               f"{(br.param[-1] if br.n_points else float('nan')):.6g} after {br.n_points} points"
               for b, br in failed]
    if throw:
        raise HBError(f"{where}: {len(failed)} of {len(branches)} branches failed: " + "; ".join(details),
                      failed[0][1].status)
    for (_, br), text in zip(failed, details):
        report(br.status, where, throw=False, detail=text, stacklevel=4)


# -- public facades -----------------------------------------------------------------------------------
def resolve(palc=None, *, ds=None, ds_min=None, ds_max=None, weights=None, options=None, max_points=None,
            max_events=None, newton=None, batching="auto") -> tuple[PALC, dict]:
    """``(palc, loop keywords)`` from the entry points' arguments: a :class:`hbjax.PALC`, or its step fields
    given loosely (not both); ``options`` (:class:`ContinuationOptions`, the former object) fills what the
    keywords leave open and may not contradict them."""
    if palc is not None and any(v is not None for v in (ds, ds_min, ds_max, weights)):
        raise ValueError("palc: give either palc=hb.PALC(...) or the keywords ds/ds_min/ds_max/weights, not both")
    if palc is None:
        base = PALC()
        kw = {k: v for k, v in dict(ds=ds, ds_min=ds_min, ds_max=ds_max, weights=weights).items() if v is not None}
        if options is not None:
            kw.update(max_corrector=options.max_corrector, n_opt=options.n_opt)
        if "ds" in kw:
            kw.setdefault("ds_max", max(base.ds_max, kw["ds"]))
            kw.setdefault("ds_min", min(base.ds_min, kw["ds"]))
        elif "ds_max" in kw:
            kw["ds"] = min(base.ds, kw["ds_max"])
        palc = PALC(**{**base.__dict__, **kw})
    if options is not None:
        if max_points is not None and options.max_points is not None and max_points != options.max_points:
            raise ValueError("max_points: given both as a keyword and in options, with different values")
        max_points = max_points if max_points is not None else options.max_points
        newton = newton or options.newton
        batching = options.batching if batching == "auto" else batching
        max_events = max_events or options.max_events
    return palc, dict(max_points=max_points, max_events=max_events or 8, newton=newton or Newton(), batching=batching)


