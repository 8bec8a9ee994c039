r"""The entry points ``hb.frf`` (forced response curves over ω) and ``hb.continuation`` (any parameter of the model,
forced or autonomous), which build the problem and its start and hand it to :func:`continue_branch`
(:mod:`._driver`); and frf's ``harmonics="auto"`` (:func:`auto_frf`, the ladder of :mod:`hbjax._truncation` over
whole branches), with :func:`restrict_branch` (a branch on the reference basis cut to the harmonics 0..H), which
``hb.nonlinear_mode``'s ladder shares.
"""

from __future__ import annotations

from dataclasses import fields, replace
from functools import partial

import jax.numpy as jnp
import numpy as np

from .. import _validate
from .._newton import Newton
from .._problem import AbstractProblem, ForcedFRF, problem_for
from .._residual import make_basis
from .._results import RESULTS
from .._solve import Solution, element_tangent, linear_guess, solve_compiled
from .._truncation import Truncated, TruncationError, check_tol, estimates, ladder_search, restrict_rows
from ..model import Model, as_models
from ._branch import Branch
from ._driver import continue_branch, resolve
from ._events import DEFAULT_EVENTS, AbstractEvent
from ._palc import PALC
from ._start import HOMOTOPY_START, start_point


#: keywords of :func:`frf` and :func:`continuation` beyond what a user usually sets, still accepted (with these
#: defaults): the step fields of :class:`hbjax.PALC` given loosely (``ds``, ``ds_min``, ``ds_max``, ``weights``),
#: the chunk's sizes (``chunk`` points, ``max_events`` event slots), the former options object (``options``,
#: :class:`ContinuationOptions`), ``batching`` (``"auto"``, ``"vmap"``, ``"map"``) and, for frf, ``n_time``
MORE_KEYWORDS = {"ds": None, "ds_min": None, "ds_max": None, "weights": None, "max_events": None, "chunk": 128,
                 "options": None, "batching": "auto", "n_time": None}


def _more(where: str, given: dict, allowed=tuple(MORE_KEYWORDS)) -> dict:
    unknown = sorted(set(given) - set(allowed))
    if unknown:
        raise TypeError(f"{where}() got an unexpected keyword argument {unknown[0]!r}")
    return {**{k: MORE_KEYWORDS[k] for k in allowed}, **given}


def frf(
    model: Model | list[Model],
    omega: tuple[float, float] = (0.5, 2.0),
    harmonics=5,
    *,
    start="min",
    direction: float | None = None,
    palc: PALC | None = None,
    events: tuple[AbstractEvent, ...] = DEFAULT_EVENTS,
    max_points: int | None = None,
    newton: Newton | None = None,
    progress: bool = False,
    save_to=None,
    throw: bool = False,
    warn: bool = True,
    tol: float | None = None,
    max_harmonics: int | None = None,
    condense="auto",
    **more,
) -> Branch | list[Branch]:
    """Forced response curve over ``omega = (ω_min, ω_max)`` by pseudo-arclength continuation.

    Starts from a converged solution at ``ω_min`` (``start="min"``) or ``ω_max`` (``"max"``) reached from the
    stuck linear response, the free one or a homotopy in the force (:mod:`hbjax._solve`; ``Branch.info["start"]``
    says which, and how many folds the homotopy met: several solutions at the start frequency; its
    ``"provenance"`` says it in words); where all of them fail at that bound, by the same chain at the other
    bound, running back (``info["start"]["bound"] == "far"``, :func:`far_bound_start`), or from a
    :class:`hbjax.Solution` (or one per model) of ``hb.solve`` inside the range (``direction`` ±1, default +1),
    and follows the branch through folds to a bound. A list of models (same constructor and element
    types, different parameter values) is one batch and gives a list of branches. Steps are in the
    scaled arclength of :class:`hbjax.PALC` (``palc``; its fields ``ds``, ``ds_min``, ``ds_max``, ``weights``
    may also be given as keywords). No point cap unless ``max_points``; ``newton``: the corrector's
    :class:`hbjax.Newton`. Folds and branch points are located (``events``); ``progress``, ``save_to``,
    ``throw``, ``warn`` as in :func:`continue_branch`. ``harmonics="auto"``: the smallest H whose
    truncation-error bound over the branch is ≤ ``tol`` (:mod:`hbjax._truncation`; ``Branch.info["truncation"]``
    has the trials). Further keywords (:data:`MORE_KEYWORDS`): ``ds``, ``ds_min``, ``ds_max``, ``weights``,
    ``n_time`` (AFT samples), ``chunk``, ``max_events``, ``batching``, ``options``.
    ``condense``: continue the nonlinear DOFs' coefficients only, the linear DOFs eliminated exactly per harmonic
    and every DOF recovered at every point (:mod:`hbjax._structure._condense`; ``"auto"``: for structures whose
    nonlinear DOFs are a small part of the model; ``Branch.info["condensed"]``: those DOFs).
    """
    more = _more("frf", more)
    n_time, chunk = more["n_time"], more["chunk"]
    a, b = _validate.interval("omega", omega)
    if a <= 0:
        raise ValueError(f"omega: frequencies must be > 0, got {omega}")
    models = as_models(model)
    for m in models:
        if m.autonomous:
            raise ValueError("model: hb.frf needs a forced model; use hb.continuation for autonomous ones")
    palc, loop = _resolve(palc, more, max_points, newton)
    if isinstance(harmonics, str):  # hook of issue 14: harmonics="auto" (hbjax._truncation)
        if harmonics != "auto":
            raise ValueError(f"harmonics: expected an int H, a harmonic set or 'auto', got {harmonics!r}")
        return auto_frf(model, (a, b), tol=tol, max_harmonics=max_harmonics, n_time=n_time, start=start,
                        direction=direction, palc=palc, loop=loop, events=events, chunk=chunk, progress=progress,
                        save_to=save_to, throw=throw, warn=warn)
    if tol is not None or max_harmonics is not None:
        raise ValueError("tol/max_harmonics: only with harmonics='auto'")
    if isinstance(start, str):
        if start not in ("min", "max"):
            raise ValueError(f"start: must be 'min', 'max' or a hb.Solution, got {start!r}")
        basis = make_basis(models[0], harmonics, n_time)
        w0 = a if start == "min" else b
        y0s = None                       # the start at w0, below (of the condensed problem, if any)
        dirs = 1.0 if start == "min" else -1.0
        if direction is not None:
            raise ValueError("direction: only with start=<hb.Solution>; 'min'/'max' fix the direction")
    else:
        sols = list(start) if isinstance(start, (list, tuple)) else [start] * len(models)
        if len(sols) != len(models) or not all(isinstance(s, Solution) for s in sols):
            raise ValueError("start: expected 'min', 'max', a hb.Solution or one hb.Solution per model")
        basis = sols[0].basis
        y0s = [np.append(np.asarray(s.X), float(s.omega)) for s in sols]
        start_info = [{"method": "solution", "omega": float(s.omega)} for s in sols]
        dirs = 1.0 if direction is None else direction
    from .._structure import expand, full_problem, plan, starts   # issue 29: the linear DOFs eliminated exactly

    plans = [plan(m, basis, condense) for m in models]
    if any(p is None for p in plans):
        plans = None
    problems = [p.problem for p in plans] if plans else [full_problem(m, basis) for m in models]
    if y0s is None and plans:      # the condensed chain; where it fails, the full model's (below), restricted to N
        y0s, start_info, lanes = [], [], []
        for m, p in zip(models, plans):
            y0, info = condensed_start(p.problem, w0, loop["newton"])
            d = dirs
            if y0 is None:
                y0, info, d = far_bound_start(m, basis, (w0, b if w0 == a else a), dirs, loop["newton"])
                y0 = starts([p], [y0])[0]
            y0s.append(y0)
            start_info.append(info)
            lanes.append(d)
        dirs = lanes
    elif y0s is None:   # issue 31: the stuck linear response, the free one, a homotopy in the force (hbjax._solve)
        y0s, start_info, lanes = [], [], []
        for m in models:
            y0, info, d = far_bound_start(m, basis, (w0, b if w0 == a else a), dirs, loop["newton"])
            y0s.append(y0)
            start_info.append(info)
            lanes.append(d)
        dirs = lanes
    elif plans:
        y0s = starts(plans, y0s)
    branches = continue_branch(problems, y0s, (a, b), direction=dirs, palc=palc, events=events, chunk=chunk,
                               progress=progress, save_to=save_to, throw=throw, warn=warn,
                               where="continuation (hb.frf)",
                               **loop)
    if plans:
        branches = [expand(p, br) for p, br in zip(plans, branches)]
    for br, info in zip(branches, start_info):
        br.info["start"] = info
    return branches if isinstance(model, (list, tuple)) else branches[0]


def condensed_start(problem, w0: float, newton):
    """``(y0, info)``: the start of :func:`frf` on a condensed problem (:class:`hbjax._structure.CondensedFRF`),
    Newton from its stuck linear response, then from the free one; ``(None, info)`` when both fail (then
    :func:`frf` runs the full model's chain, :func:`far_bound_start`)."""
    w = jnp.asarray(w0, dtype=float)
    guesses = (("stuck linear (condensed)", lambda: problem.stuck_guess(w, *element_tangent(problem.model))),
               ("free linear (condensed)", lambda: problem.linear_guess(w)))
    for method, guess in guesses:
        res = solve_compiled(problem, guess(), w, newton)
        if int(res.status) == RESULTS.CONVERGED:
            info = {"method": method, "omega": float(w0), "bound": "start"}
            return np.append(np.asarray(res.y), w0), {**info, "provenance": provenance(info)}
    return None, {"method": "condensed", "omega": float(w0)}


def far_bound_start(model: Model, basis, bounds, direction: float, newton):
    """``(y0, info, direction)``: the start of :func:`frf` at the start bound ``bounds[0]`` by the chain of
    :func:`hbjax._continuation._start.start_point`; where every way fails there (an undamped system started on its
    linear resonance, where the linear response is singular), the same chain at the far bound ``bounds[1]``, and
    the branch runs back from it (``direction`` reversed; ``info["bound"] = "far"``, ``info["near"]`` the failed
    attempt). ``info["provenance"]`` says in words which branch it starts on."""
    w0, w1 = bounds
    X0, info = start_point(model, basis, w0, newton)
    if X0 is not None:
        return np.append(X0, w0), {**info, "bound": "start", "provenance": provenance(info)}, direction
    X1, far = start_point(model, basis, w1, newton)
    if X1 is None:   # nothing converged: the linear guess at the start bound, and START_FAILED says so
        info = {**info, "bound": "start", "far": far, "provenance": "none: every start failed at both bounds"}
        return np.append(np.asarray(linear_guess(model, basis, w0)), w0), info, direction
    far = {**far, "bound": "far", "near": info,
           "provenance": f"far bound: {provenance(far)} (every start at Ω = {w0:.6g} failed)"}
    return np.append(X1, w1), far, -direction


def provenance(info: dict) -> str:
    """Which branch a start of :func:`frf` lies on, in words, from its ``info["start"]``."""
    w = f"Ω = {info['omega']:.6g}"
    method = info["method"]
    if method == "stuck linear":
        return f"Newton from the stuck linear response at {w} (the branch connected to the small-motion response)"
    if method == "free linear":
        return f"Newton from the free linear response at {w} (the elements dropped: an open or slipping contact)"
    if method == "force homotopy":
        n = info.get("folds_in_force", 0)
        more = (f"; {n} folds in the force scale: one of several solutions at {w}, the one connected to the "
                f"small-force response" if n else "")
        return f"force homotopy at {w} from {HOMOTOPY_START:g}·F (the stuck linear response) to F{more}"
    return f"{method} at {w}"


def continuation(
    model: Model,
    param: str,
    start: Solution | list[Solution],
    bounds: tuple[float, float],
    *,
    direction: float = 1.0,
    palc: PALC | None = None,
    events: tuple[AbstractEvent, ...] = DEFAULT_EVENTS,
    max_points: int | None = None,
    newton: Newton | None = None,
    progress: bool = False,
    save_to=None,
    throw: bool = False,
    warn: bool = True,
    **more,
) -> Branch | list[Branch]:
    """Continue a solution (or a batch of them) in ``param``, a name in ``model.params``.

    ``start`` is a :class:`hbjax.Solution` (from :func:`hbjax.solve`) of ``model``; for a forced
    model the frequency stays at ``start.omega``; for an autonomous model ω is an unknown.
    ``direction`` ±1 chooses increasing or decreasing ``param`` at the start. Other keywords as in
    :func:`frf` (``n_time`` aside: the basis is the start's).
    """
    more = _more("continuation", more, [k for k in MORE_KEYWORDS if k != "n_time"])
    chunk = more["chunk"]
    lo, hi = _validate.interval("bounds", bounds)
    if param not in model.params:
        raise ValueError(f"param: {param!r} is not a parameter of this model; choose one of {sorted(model.params)}")
    starts = list(start) if isinstance(start, (list, tuple)) else [start]
    if not starts:
        raise ValueError("start: the batch of start solutions is empty")
    lam0 = float(model.params[param])
    if not lo <= lam0 <= hi:
        raise ValueError(f"bounds: the start value {param} = {lam0} lies outside {bounds}")
    palc, loop = _resolve(palc, more, max_points, newton)
    problems, y0s = [], []
    for s in starts:
        if not isinstance(s, Solution):
            raise ValueError(f"start: expected hb.Solution, got {type(s).__name__}")
        problems.append(problem_for(s.model, s.basis, param, s.omega))
        z0 = np.asarray(s.X)
        if model.autonomous:
            z0 = np.append(z0, float(s.omega))
        y0s.append(np.append(z0, float(s.model.params[param])))
    branches = continue_branch(problems, y0s, (lo, hi), direction=direction, palc=palc, events=events,
                               chunk=chunk, progress=progress, save_to=save_to, throw=throw, warn=warn,
                               where="continuation", **loop)
    return branches if isinstance(start, (list, tuple)) else branches[0]


def _resolve(palc, more, max_points, newton):
    return resolve(palc, ds=more["ds"], ds_min=more["ds_min"], ds_max=more["ds_max"], weights=more["weights"],
                   options=more["options"], max_points=max_points, max_events=more["max_events"], newton=newton,
                   batching=more["batching"])


def restrict_branch(branch: Branch, inner: AbstractProblem, H: int, model: Model) -> Branch:
    basis = make_basis(model, H)
    P = inner.replace(basis=basis)
    cut = partial(restrict_rows, inner, H)
    evs = tuple(replace(e, y=cut(e.y), X=P.X_of(cut(e.y))) for e in branch.events)
    return Branch(**{**{f.name: getattr(branch, f.name) for f in fields(Branch)}, "problem": P, "y": cut(branch.y),
                     "tangent": cut(branch.tangent), "events": evs})


def auto_frf(model, omega, *, tol, max_harmonics, n_time, start, direction, palc, loop, events, chunk, progress,
             save_to, throw, warn):
    """``hb.frf(..., harmonics="auto")``: the ladder of :func:`auto_harmonics` over whole FRF branches from
    hb.frf's start (:func:`hbjax._continuation._start.start_point`) at ``omega[0]`` (``start="min"``) or ``omega[1]`` (``"max"``); ``Branch.info["truncation"]``."""
    if isinstance(model, (list, tuple)):
        raise ValueError("harmonics='auto': one model at a time (each model may need another H)")
    if n_time is not None:
        raise ValueError("n_time: harmonics='auto' picks the sample count per H (leave n_time None)")
    if not isinstance(start, str) or direction is not None:
        raise ValueError("start: harmonics='auto' starts from the linear response (start='min' or 'max')")
    tol, max_h = check_tol(tol, max_harmonics)
    a, b = omega
    w0, sense = (a, 1.0) if start == "min" else (b, -1.0)

    def make_trial(ref):
        basis = make_basis(model, ref)
        inner = ForcedFRF(model, basis)

        def run(H):
            keep = np.append(np.repeat(basis.row_harmonic, model.n_dof) <= H, True)
            # the start of hb.frf at H (the same point, so the branch is hb.frf's at H), zero above H
            X0, _ = start_point(model, make_basis(model, H), w0, loop.get("newton"))
            y0 = np.zeros(keep.size)
            y0[keep] = np.append(np.asarray(linear_guess(model, make_basis(model, H), w0)) if X0 is None else X0, w0)
            br = continue_branch(Truncated(inner, H), y0, (a, b), direction=sense, palc=palc,
                                 events=events, chunk=chunk, progress=progress, save_to=save_to, throw=throw,
                                 warn=warn, where=f"continuation (hb.frf, auto: H = {H})", **loop)
            d, _, _ = estimates(inner, br.y, br.n_points)
            return (br, inner), TruncationError(displacement=d, omega=None, damping=None, harmonics=H, reference=ref)
        return run

    def restrict(res, H):
        br, inner = res
        return restrict_branch(br, inner, H, model)

    auto = ladder_search(make_trial, restrict, tol, max_h, "hb.frf (harmonics='auto')")
    return auto.result.replace(info={**auto.result.info, "truncation": replace(auto, result=None)})
