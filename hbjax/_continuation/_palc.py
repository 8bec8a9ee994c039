r"""Pseudo-arclength continuation (PALC) with scaled unknowns, compiled as resumable chunks.

Unknowns ``y = [z, λ]`` with ``R(z, λ) = 0`` (``nz`` equations, :mod:`hbjax._problem`). Each step
(Keller 1977; Allgower & Georg, *Introduction to Numerical Continuation Methods*, 2003):

1. predictor ``y_p``: the cubic through the last two points and their tangents (the tangent
   ``y_k + Δs·t_k`` at the first step);
2. corrector: Newton on ``[R(y); (W t_k)ᵀ(y − y_p)] = 0``;
3. the tangent at the new point solves ``[J_R; (W t_k)ᵀ] t = e`` — the corrector's own last Jacobian,
   so it costs one back-substitution with its LU factors — and is normalised and oriented along t_k;
4. step control (below).

**Scaled arclength.** All lengths use ``‖v‖²_W = Σ (v_i / s_i)²``: the HB coefficients share one
scale ``s_X``, the running maximum of ``max|X|`` along the branch (grown, never shrunk, so a resonance
peak of amplitude 25 is crossed in about as many steps as one of amplitude 0.1; at the start it is at
least a tenth of the change the start tangent predicts over the λ-range, for branches that start at
rest); each other group of unknowns (ω of an autonomous orbit, ...) its own running maximum; λ the
width of its bounds. Steps are then dimensionless: ``ds`` is a fraction of the λ-range or of the
amplitude (cf. the ``Dscale`` of NLvib, Krack & Gross 2019, §4.4, where the user chooses them).

**Step control.** A step is accepted when the corrector converged within ``max_corrector``
iterations (and twice as many evaluations, line-search trials included) and the tangent turned by less
than ``max_angle``; then
``Δs ← clip(Δs · clip(min(n_opt/iterations, target_angle/angle), ½, 2), Δs_min, Δs_max)``: long steps
where the branch is straight and Newton is easy, short ones where it turns. A rejected step halves
``Δs``; below ``Δs_min`` the branch stops with ``STEP_COLLAPSED``. After three failures in a row the
next attempts are natural-parameter steps (the constraint ``λ = λ_k ± 2Δs·(λ-range)``, no angle test,
the tangent oriented along the step): they pass a *corner* of the branch, where the tangent jumps and
the arclength hyperplane no longer meets the branch ahead, as where a friction contact starts to slip.
Three halvings that leave the turn too large say the tangent jumps (on a smooth branch the turn
shrinks with the step); the natural step is as long as the last rejected one (2Δs), so it reaches at
least as far in λ as that converged point beyond the corner did. A shorter one can land short of the
corner, and every further round then approaches it by a fixed fraction (steps of 10⁻⁶ and some twenty
points at each stick–slip corner of a Jenkins FRF). The step after it predicts along the new tangent,
not along the cubic through the corner. A natural step whose chord is nearly normal to its new tangent (cosine < 0.25) has not passed a
corner but landed on a branch that crosses this one past a fold in λ (the tip of a thin internal-resonance tongue,
where the fundamental vanishes): it is rejected like any failed step.

**Events** (:mod:`hbjax._continuation._events`) without Floquet multipliers are evaluated at every point; where one
changes sign between two points it is located in the loop by the Illinois solver (:mod:`hbjax._bracket`)
on the corrected points ``y(σ)`` of the step's secant ``d = y_{k+1} − y_k``, each solved on the
hyperplane ``dᵀ(y − y_k − σ d) = 0``.

**Stops.** At a bound of λ (the last point is solved exactly on it), at ``max_points`` if given, or
when the branch returns to its start (closure, ``CLOSED``: the start lies within half a step of the last
segment, in the running scale and in the start's own, with the tangent within ``max_angle`` of the start's;
isolas need it; never for a start on a bound of λ, through which a branch cannot return heading the same way).
A branch that ends on the bound it started from has come back (``RETURNED``, not ``REACHED_BOUND``).
A corrector that ends farther from its predictor than the step is long has jumped to another part of the
solution set that crosses the hyperplane (inside a superharmonic loop, say): the step is rejected and halved;
so is one whose chord disagrees with the trapezoid rule on its two tangents, ``‖y₊ − y − h(t + t₊)/2‖ > 0.1 h``
(about θ²/12 ≤ 0.01 for a smooth step that turns by θ ≤ ``max_angle``; a jump between two nearby sheets gives more).

**Chunks.** One call of :func:`run_chunk` advances the loop until ``chunk`` new points (or the event
slots) are filled, or the branch ends, and returns the loop state with the rows: the next call
resumes from that state with the same executable, so a branch of any length costs no recompilation.
Every iteration of the ``lax.while_loop`` is one corrector solve; the mode of the iteration (start,
step, bound, locate) selects the constraint row, and what follows the solve is one of two branches of
a ``lax.switch``: locating an event, or the other three modes together (store the point, go to the
bound, or retry), each choosing among its outcomes by ``select``, leaf by leaf, before it packs the
state once (a branch per mode repeated the point's acceptance three times: more fusions, longer compiles and a
longer step; the counts: ``benchmarks/README.md``, "Measurements moved out of docstrings"). The iteration's stages
are the methods of :class:`_Chunk`; the loop state, field by field, is :class:`LoopState`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import jax
import jax.numpy as jnp
import numpy as np
from jax.flatten_util import ravel_pytree

from .. import _bracket
from .._lu import solve as lu_solve
from .._newton import Newton, newton
from .._pytree import Pytree
from .._results import RESULTS
from ._events import DEFAULT_EVENTS, AbstractEvent, PointInfo

__all__ = ["PALC", "LoopConfig", "Settings", "LoopState", "initial_state", "run_chunk"]

START, STEP, BOUND, LOCATE = 0, 1, 2, 3


@dataclass(frozen=True)
class PALC:
    """Settings of the pseudo-arclength continuation (all lengths in the scaled arclength, see the module notes).

    - ``ds``: first step (default 0.01); ``ds_min`` (1e-8), ``ds_max`` (0.15): step limits;
    - ``max_angle``: largest accepted turn of the tangent per step, rad (0.35);
    - ``target_angle``: the turn per step the step control aims at, rad (0.12);
    - ``n_opt``: the corrector iterations it aims at (4); ``max_corrector``: at most (10), and at most twice as
      many evaluations of R and J, the line search's trials included (a failing corrector then costs 20 of them,
      not ~100, before its step is halved);
    - ``weights``: ``(w_x, w_p)`` multiply the automatic inverse scales of the unknowns and of λ;
    - ``scale``: ``"auto"`` (running maximum of the amplitude) or a fixed positive number for s_X.
    """

    ds: float = 0.01
    ds_min: float = 1e-8
    ds_max: float = 0.15
    max_angle: float = 0.35
    target_angle: float = 0.12
    n_opt: int = 4
    max_corrector: int = 10
    weights: tuple = (1.0, 1.0)
    scale: object = "auto"

    def __post_init__(self):
        for name in ("ds", "ds_min", "ds_max", "max_angle", "target_angle"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float, np.floating)) and np.isfinite(v) and v > 0):
                raise ValueError(f"{name}: must be a finite number > 0, got {v!r}")
        if not self.ds_min <= self.ds <= self.ds_max:
            raise ValueError(f"ds: need ds_min <= ds <= ds_max, got {self.ds_min} <= {self.ds} <= {self.ds_max}")
        if not self.max_angle < np.pi:
            raise ValueError(f"max_angle: must be < π rad, got {self.max_angle}")
        for name in ("n_opt", "max_corrector"):
            v = getattr(self, name)
            if not (isinstance(v, (int, np.integer)) and v >= 1):
                raise ValueError(f"{name}: must be an integer >= 1, got {v!r}")
        w = np.asarray(self.weights, dtype=float)
        if w.shape != (2,) or not np.all(np.isfinite(w)) or np.any(w <= 0):
            raise ValueError(f"weights: must be two finite numbers > 0 (w_x, w_p), got {self.weights!r}")
        if not (self.scale == "auto" or (isinstance(self.scale, (int, float)) and self.scale > 0)):
            raise ValueError(f"scale: must be 'auto' or a number > 0, got {self.scale!r}")


@dataclass(frozen=True)
class LoopConfig:
    """Static (shape-fixing) settings of the compiled loop: changing them recompiles."""

    chunk: int = 128
    max_events: int = 8
    max_corrector: int = 10
    newton: Newton = Newton()
    events: tuple[AbstractEvent, ...] = DEFAULT_EVENTS
    fixed_scale: bool = False
    #: whether the problem may have corners (False for a smooth one, :func:`hbjax._continuation._driver.smooth`):
    #: the driver passes corners after the loop only then
    corners: bool = True

    def __post_init__(self):
        if self.newton.linear_solver != "lu":
            raise ValueError(f"newton.linear_solver: the continuation reuses Newton's LU factors for its tangent "
                             f"and its branch-point test, so it needs 'lu', got {self.newton.linear_solver!r} "
                             f"('gmres' is for hb.solve)")


class Settings(Pytree):
    """Numeric settings of the loop (traced: changing them does not recompile); passed to the compiled chunk
    as one vector (:func:`make_settings`), which keeps the per-call dispatch cheap."""

    _data = ("ds_min", "ds_max", "lam_min", "lam_max", "lam_scale", "max_angle", "target_angle", "n_opt",
             "w_x", "w_p", "max_points")


def make_settings(palc: PALC, bounds, max_points=None) -> np.ndarray:
    """The settings vector (the fields of :class:`Settings` in order)."""
    lo, hi = bounds
    cap = np.iinfo(np.int32).max if max_points is None else max_points
    return np.array([palc.ds_min, palc.ds_max, lo, hi, hi - lo, palc.max_angle, palc.target_angle, palc.n_opt,
                     palc.weights[0], palc.weights[1], cap], dtype=float)


def _settings(vec) -> Settings:
    names = Settings._data
    return Settings(**{k: vec[i] for i, k in enumerate(names[:-1])}, max_points=vec[len(names) - 1].astype(int))


class LoopState(Pytree):
    """Everything the loop needs to resume (one branch; a batch stacks it). ``n1 = nz + 1`` unknowns ``y = [z, λ]``,
    ``nE`` event slots (one per in-loop event, at least one).

    The current point and the step:

    - ``y``, ``t`` (n1): the last stored point and its tangent (unit in the scaled metric, oriented along the branch);
    - ``y_prev``, ``t_prev`` (n1), ``has_prev``: the point before it, for the cubic predictor (False at the start
      and after a natural-parameter step, where the predictor is the tangent line);
    - ``ds``: the signed next step in the scaled arclength; ``fails``: rejected steps in a row (≥ 3: natural steps);
    - ``k``: points stored so far; ``scale`` (groups): the running maxima s_g of the unknowns' groups;
    - ``mode``: START, STEP, BOUND or LOCATE (module notes); ``status``: a :class:`RESULTS` code (RUNNING until
      the branch ends); ``target`` (n1): the corrector's target in modes START and BOUND (λ fixed there);
    - ``y0``, ``t0`` (n1), ``reach``, ``scale0`` (groups): the start point and tangent, the farthest distance from
      it reached and the group scales at the start, for the closure test.

    The events (test functions and their location on the step's secant):

    - ``ev_sign``, ``ev_log`` (nE): sign and log-magnitude of each test function at ``y``;
    - ``seg_a``, ``seg_t``, ``seg_b`` (n1): the step in which tests changed sign: its start, tangent there, end;
    - ``seg_sign``, ``seg_log`` (nE): the tests at ``seg_a``; ``seg_index``: the row of ``seg_a`` on the branch;
    - ``pending`` (nE, bool): tests still to locate in that step; ``loc_j``: the one being located, ``loc_ref`` the
      log scale its values are normalised by; ``brk``: its Illinois bracket in σ ∈ [0, 1] along the secant;
    - ``loc_y`` (n1), ``loc_ok``: the best located point so far and whether any evaluation converged;
    - ``then_status``: the status the branch resumes with once the location ends (e.g. REACHED_BOUND).
    """

    _data = ("y", "t", "ds", "status", "mode", "k", "scale", "scale0", "y0", "t0", "target", "ev_sign", "ev_log",
             "seg_a", "seg_t", "seg_b", "seg_sign", "seg_log", "seg_index", "pending", "loc_j", "loc_ref",
             "brk", "loc_y", "loc_ok", "then_status", "fails", "reach", "y_prev", "t_prev", "has_prev")


def initial_state(y_init, direction, ds, scale0, n_events: int, xp=np) -> LoopState:
    """The state before the start point is solved (λ fixed at ``y_init[-1]``); ``scale0``: initial group scales;
    ``n_events``: the number of in-loop events (at least one slot). ``xp``: NumPy (host) or jax.numpy."""
    y_init = xp.asarray(y_init, dtype=float)
    n = y_init.shape[0]
    n_events = max(n_events, 1)
    zero = xp.zeros(n)
    e = xp.asarray(np.eye(n)[-1])
    ev = xp.zeros(n_events)
    i = lambda v: xp.asarray(v, dtype=xp.int64)  # noqa: E731
    f = lambda v: xp.asarray(v, dtype=float)  # noqa: E731
    brk = _bracket.Bracket(lo=f([0.0, -1.0]), hi=f([1.0, 1.0]), side=i(0), it=i(0))
    return LoopState(
        y=y_init, t=direction * e, ds=f(ds), status=i(RESULTS.RUNNING), mode=i(START), k=i(0),
        scale=f(scale0), scale0=f(scale0), y0=y_init, t0=direction * e, target=y_init, ev_sign=ev, ev_log=ev, seg_a=zero,
        seg_t=zero, seg_b=zero, seg_sign=ev, seg_log=ev, seg_index=i(0), pending=xp.zeros(n_events, dtype=bool),
        loc_j=i(0), loc_ref=f(0.0), brk=brk, loc_y=zero, loc_ok=xp.asarray(False), then_status=i(RESULTS.RUNNING),
        fails=i(0), reach=f(0.0), y_prev=y_init, t_prev=direction * e, has_prev=xp.asarray(False))


def flat_state(state: LoopState) -> np.ndarray:
    """The state as one float vector, in the order and layout of ``jax.flatten_util.ravel_pytree``."""
    return np.concatenate([np.ravel(np.asarray(leaf, dtype=float)) for leaf in jax.tree_util.tree_leaves(state)])


def _wnorm(v, W):
    return jnp.sqrt(jnp.sum(W * v * v))


def _distance_to_segment(p, a, b, W):
    d = b - a
    s = jnp.clip(jnp.sum(W * (p - a) * d) / jnp.maximum(jnp.sum(W * d * d), 1e-300), 0.0, 1.0)
    return _wnorm(p - a - s * d, W), _wnorm(d, W)


def _hermite(y, t, y_prev, t_prev, ds, W):
    """Cubic predictor ``p(ds)``: the cubic in the arclength s through the last two points with their unit
    tangents (p(0) = y, p'(0) = t, p(−h) = y_prev, p'(−h) = t_prev, h the chord). Its error is O(ds⁴)
    against O(ds²) for the tangent ``y + ds·t``, which saves about one Newton evaluation per step."""
    h = jnp.maximum(_wnorm(y - y_prev, W), 1e-300)
    r1 = y_prev - y + h * t
    r2 = t_prev - t
    b = (2.0 * r1 / h + r2) / (h * h)
    a = (r1 + b * h ** 3) / (h * h)
    return y + ds * t + a * ds * ds + b * ds ** 3


def _lu_det(lu, piv):
    """(sign, log|det|) of a matrix from its LU factors."""
    d = jnp.diag(lu)
    swaps = jnp.sum(piv != jnp.arange(piv.shape[0]))
    return jnp.prod(jnp.sign(d)) * (1 - 2 * (swaps % 2)), jnp.sum(jnp.log(jnp.maximum(jnp.abs(d), 1e-300)))


def run_chunk(problem, flat, settings, config: LoopConfig):
    """Advance one branch by at most ``config.chunk`` points (see the module notes). ``flat``: the loop state
    as one vector (:func:`flat_state`), ``settings``: the vector of :func:`make_settings`. Returns the new flat
    state and ``rows``, a dict of the chunk's points (``Y``, ``T``, ``iters``, ``det``, ``n``), located events
    (``ev_y``, ``ev_event``, ``ev_index``, ``ev_ok``, ``n_ev``) and the branch's ``status``.

    One iteration of the loop is four named stages of :class:`_Chunk`: :meth:`~_Chunk.constraint` (the mode's
    bordering row and target), :meth:`~_Chunk.correct` (Newton, tangent, test functions), then one of
    :meth:`~_Chunk.advance` (START, STEP, BOUND) or :meth:`~_Chunk.locate` (LOCATE), and :meth:`~_Chunk.record`
    (the chunk's rows)."""
    ch = _Chunk(problem, _settings(settings), config)
    C, E, n1 = config.chunk, config.max_events, ch.n1
    # one buffer for the points' rows [Y | T | iterations | det sign] and one for the events' [y | event | index |
    # ok]: one dynamic-update-slice each per iteration (the integers are exact in float64)
    carry0 = (flat, jnp.zeros((C + 1, 2 * n1 + 2)), jnp.zeros((E + 1, n1 + 3)), jnp.asarray(0), jnp.asarray(0),
              jnp.asarray(0))
    v, pts, evs, n, n_ev, guard = jax.lax.while_loop(ch.cond, ch.body, carry0)
    s = _cast(ch.unravel(v))
    s = s.replace(status=jnp.where((s.status == RESULTS.RUNNING) & (guard >= 64 * C), RESULTS.STEP_COLLAPSED,
                                   s.status))
    pts, evs = pts[:C], evs[:E]
    rows = dict(Y=pts[:, :n1], T=pts[:, n1:2 * n1], iters=pts[:, 2 * n1].astype(int), det=pts[:, 2 * n1 + 1], n=n,
                ev_y=evs[:, :n1], ev_event=evs[:, n1].astype(int), ev_index=evs[:, n1 + 1].astype(int),
                ev_ok=evs[:, n1 + 2] != 0, n_ev=n_ev, status=s.status)
    return ravel_pytree(s)[0], rows


class _Constraint(NamedTuple):
    """What :meth:`_Chunk.constraint` sets up for the corrector: the bordering row ``c`` and the ``target``
    (``cᵀ(y − target) = 0``), the point the tangent is oriented against (``t_ref``), the mode flags, the secant
    ``d`` and abscissa ``sigma`` of an event location, and the unit tangent ``t`` in the current metric ``W``."""

    W: jax.Array
    t: jax.Array
    c: jax.Array
    target: jax.Array
    ref: jax.Array
    t_ref: jax.Array
    locate: jax.Array
    natural: jax.Array
    corner: jax.Array
    d: jax.Array
    sigma: jax.Array


class _Corrected(NamedTuple):
    """What :meth:`_Chunk.correct` returns: the corrector's result ``res`` (iterations, status, LU factors), the
    point ``y_new``, its oriented unit tangent ``t_new``, the test functions' signs and logs (``vs``, ``vl``),
    the bifurcation-test sign ``det`` and whether the point is usable (``ok``)."""

    res: object
    y_new: jax.Array
    t_new: jax.Array
    vs: jax.Array
    vl: jax.Array
    det: jax.Array
    ok: jax.Array


def _normalised(sign, log, ref):
    return sign * jnp.exp(jnp.clip(log - ref, -700.0, 700.0))


class _Chunk:
    """The compiled loop of one chunk, built at trace time: the static context (problem, settings ``st``, config,
    scale groups, events) and the stages of one iteration as methods."""

    def __init__(self, problem, st: Settings, config: LoopConfig):
        self.problem, self.st, self.config = problem, st, config
        self.n1 = problem.n_unknowns + 1
        self.events = config.events
        self.nE = max(len(self.events), 1)
        self.n_groups = int(np.max(problem.scale_groups)) + 1
        self.groups = np.asarray(problem.scale_groups)
        self.single_group = self.n_groups == 1
        self.e_lam = jnp.zeros(self.n1).at[-1].set(1.0)
        self.directions = jnp.asarray([ev.direction for ev in self.events] or [0], dtype=float)
        template = initial_state(jnp.zeros(self.n1), 1.0, 0.0, jnp.ones(self.n_groups), len(self.events), xp=jnp)
        self.unravel = ravel_pytree(template)[1]

    # -- helpers ------------------------------------------------------------------------------------------------
    def values(self, info):
        """The event test functions at a point: (signs, logs)."""
        if not self.events:  # one dummy test function that never changes sign keeps the shapes non-empty
            return jnp.ones(1), jnp.zeros(1)
        sl = [ev.value(self.problem, info) for ev in self.events]
        return jnp.stack([a for a, _ in sl]), jnp.stack([b for _, b in sl])

    def group_max(self, z):
        if self.single_group:
            return jnp.max(jnp.abs(z))[None]
        return jax.ops.segment_max(jnp.abs(z), jnp.asarray(self.groups), num_segments=self.n_groups)

    def weights(self, scale):
        """The metric W of the scaled arclength (module notes): ``(w_x/s_g)²`` per unknown, ``(w_p/Δλ)²`` for λ."""
        st = self.st
        wz = st.w_x / (scale[0] if self.single_group else scale[jnp.asarray(self.groups)])
        return jnp.concatenate([jnp.broadcast_to(wz * wz, (self.n1 - 1,)), (st.w_p / st.lam_scale)[None] ** 2])

    @staticmethod
    def bracket_for(j, ref_j, sa, la, sb, lb):
        return _bracket.start(0.0, _normalised(sa[j], la[j], ref_j), 1.0, _normalised(sb[j], lb[j], ref_j))

    def accept(self, s, y_new, t_new, vs, vl, end_status, first):
        """Store (y_new, t_new) as the next point; locate the events whose test changed sign on the way (none
        at the ``first`` point)."""
        changed = (s.ev_sign * vs < 0) & ((self.directions == 0) | (jnp.sign(vs - s.ev_sign) == self.directions)) \
            & ~first
        any_change = jnp.any(changed)
        j0 = jnp.argmax(changed)
        ref0 = 0.5 * (s.ev_log[j0] + vl[j0])
        scale = s.scale if self.config.fixed_scale else jnp.maximum(s.scale, self.group_max(y_new[:-1]))
        return s.replace(
            y=y_new, t=t_new, k=s.k + 1, scale=scale, ev_sign=vs, ev_log=vl, y_prev=s.y, t_prev=s.t,
            has_prev=~first,
            mode=jnp.where(any_change, LOCATE, STEP), status=jnp.where(any_change, RESULTS.RUNNING, end_status),
            then_status=end_status,
            seg_a=jnp.where(any_change, s.y, s.seg_a), seg_t=jnp.where(any_change, s.t, s.seg_t),
            seg_b=jnp.where(any_change, y_new, s.seg_b),
            seg_sign=jnp.where(any_change, s.ev_sign, s.seg_sign), seg_log=jnp.where(any_change, s.ev_log, s.seg_log),
            seg_index=jnp.where(any_change, s.k - 1, s.seg_index), pending=changed,
            loc_j=jnp.where(any_change, j0, s.loc_j), loc_ref=jnp.where(any_change, ref0, s.loc_ref),
            loc_ok=jnp.where(any_change, False, s.loc_ok),
            brk=jax.tree_util.tree_map(lambda a, b: jnp.where(any_change, a, b),
                                       self.bracket_for(j0, ref0, s.ev_sign, s.ev_log, vs, vl), s.brk))

    def halve(self, s):
        ds = 0.5 * s.ds
        return s.replace(ds=ds, mode=STEP, status=jnp.where(jnp.abs(ds) < self.st.ds_min, RESULTS.STEP_COLLAPSED,
                                                               RESULTS.RUNNING))

    # -- the stages of one iteration ------------------------------------------------------------------------------
    def constraint(self, s) -> _Constraint:
        """Stage 1: the mode's constraint row and target: the arclength hyperplane through the Hermite predictor
        (STEP), a natural-parameter step after three failures (STEP), the secant's hyperplane at the bracket's
        abscissa (LOCATE), or λ fixed (START, BOUND)."""
        st = self.st
        W = self.weights(s.scale)
        t = s.t / _wnorm(s.t, W)
        locate = s.mode == LOCATE
        d = s.seg_b - s.seg_a
        sigma = _bracket.point(s.brk)
        natural = (s.mode == STEP) & (s.fails >= 3)
        arc = (s.mode == STEP) & ~natural
        # where the tangent runs along an unknown of z more than along λ (a steep stretch), the step after three
        # failures is a corner step instead: the tangent's hyperplane at twice the step, its turn not tested, as a
        # natural step in λ would fail where λ turns back at the corner (a stuck contact that starts to slip on a
        # steep branch); from the sixth failure on, every other step tries the other of the two
        j = jnp.argmax(jnp.abs(t[:-1]) * jnp.sqrt(W[:-1]))
        steep = jnp.abs(t[j]) * jnp.sqrt(W[j]) > jnp.abs(t[-1]) * jnp.sqrt(W[-1])
        corner = natural & (steep != ((s.fails >= 6) & (s.fails % 2 == 1)))
        natural_step = self.e_lam * (jnp.where(t[-1] < 0, -1.0, 1.0) * 2.0 * jnp.abs(s.ds) * st.lam_scale / st.w_p)
        c = jnp.select([arc | corner, locate], [W * t, d], self.e_lam)
        predictor = jnp.where(s.has_prev, _hermite(s.y, t, s.y_prev, s.t_prev / _wnorm(s.t_prev, W), s.ds, W),
                              s.y + s.ds * t)
        target = jnp.select([arc, corner, natural, locate], [predictor, s.y + 2.0 * s.ds * t, s.y + natural_step,
                                                           s.seg_a + sigma * d], s.target)
        ref = jnp.where(locate, s.seg_a, s.y)[:-1]
        t_ref = jnp.select([locate, corner, natural], [s.seg_t, t, natural_step], t)
        return _Constraint(W, t, c, target, ref, t_ref, locate, natural, corner, d, sigma)

    def correct(self, s, k: _Constraint) -> _Corrected:
        """Stage 2: Newton on the bordered system, the tangent from its last factors, the event test functions."""
        solver, config = self.config.newton, self.config
        full = k.locate | (s.mode == START)  # a start or an event location has no shorter step to fall back on
        res = newton(self.problem.bordered(k.c, k.target, k.ref), k.target, solver, scale=jax.lax.rsqrt(k.W),
                     max_iter=jnp.where(full, solver.max_iter, config.max_corrector),
                     max_evals=jnp.where(full, jnp.iinfo(jnp.int32).max, 2 * config.max_corrector))
        y_new = res.y
        t_raw = lu_solve(res.lu, res.pivots, self.e_lam)
        orient = jnp.where(jnp.sum(k.W * t_raw * k.t_ref) < 0, -1.0, 1.0)
        norm_t = _wnorm(t_raw, k.W)
        t_new = orient * t_raw / norm_t
        det_sign, det_log = _lu_det(res.lu, res.pivots)
        info = PointInfo(y=y_new, tangent=t_new, bp_sign=det_sign * orient, bp_log=det_log + jnp.log(norm_t),
                         multipliers=None)
        vs, vl = self.values(info)
        ok = (res.status == RESULTS.CONVERGED) & jnp.all(jnp.isfinite(t_new)) & jnp.all(jnp.isfinite(y_new))
        return _Corrected(res, y_new, t_new, vs, vl, info.bp_sign, ok)

    def advance(self, s, k: _Constraint, r: _Corrected):
        """Stage 3 of START, STEP and BOUND: the corrector's point is stored (step control, closure and end
        tests), sent on to the bound, or retried with half the step. Returns (state, stored?, event recorded?)."""
        st, y_new, t_new, W = self.st, r.y_new, r.t_new, k.W
        start, step = s.mode == START, s.mode == STEP
        angle = jnp.arccos(jnp.clip(jnp.sum(W * t_new * s.t), -1.0, 1.0))
        # a corrector that ends farther from its predictor than the step is long has slid onto another part of the
        # solution set that crosses the hyperplane (a jump, e.g. inside a superharmonic loop): rejected, and so is
        # one whose chord disagrees with the trapezoid rule on its two tangents, y_new − y ≈ h (t + t_new)/2
        # (relative error ~θ²/12 ≤ 0.01 for a turn θ ≤ max_angle; a jump between two sheets that are near in the
        # scaled norm, as the two sides of a superharmonic loop, gives 0.05-0.2)
        h = jnp.sum(W * (y_new - s.y) * k.t)
        trapezoid = _wnorm(y_new - s.y - 0.5 * h * (k.t + t_new), W) <= 0.1 * jnp.abs(h)
        # a natural step passes a corner: its chord runs along the tangent beyond it; one whose chord is nearly
        # normal to the new tangent has landed on a crossing branch (past a fold in λ it cannot follow). A corner
        # step: within twice its length of its target, the trapezoid rule not tested (the tangent jumps)
        onward = jnp.sum(W * (y_new - s.y) * t_new) >= 0.25 * _wnorm(y_new - s.y, W)
        near = (k.natural & ~k.corner & onward) | ~step | (
            (_wnorm(y_new - k.target, W) <= jnp.where(k.corner, 2.0, 1.0) * jnp.abs(s.ds)) & (trapezoid | k.corner))
        good = r.ok & near & (~step | (angle <= st.max_angle) | k.natural | (jnp.abs(s.ds) <= 2.0 * st.ds_min))
        lam = y_new[-1]
        over = step & ((lam > st.lam_max) | (lam < st.lam_min))
        factor = jnp.minimum(st.n_opt / jnp.maximum(r.res.iterations, 1), st.target_angle / jnp.maximum(angle, 1e-12))
        ds = jnp.sign(s.ds) * jnp.clip(jnp.abs(s.ds) * jnp.clip(factor, 0.5, 2.0), st.ds_min, st.ds_max)
        dist, seg = _distance_to_segment(s.y0, s.y, y_new, W)
        # closure: back within half a step of the start with the start's tangent (within max_angle), after having
        # been away from it, in the scale of the start point (a scale grown along the branch would make far points
        # near), and never for a start on a bound: a branch through a bound cannot come back to it heading the same
        # way (inside the range)
        W0 = self.weights(s.scale0)
        dist0, seg0 = _distance_to_segment(s.y0, s.y, y_new, W0)
        reach = jnp.maximum(s.reach, _wnorm(y_new - s.y0, W))
        tol_lam = 1e-12 * st.lam_scale
        inside = (s.y0[-1] > st.lam_min + tol_lam) & (s.y0[-1] < st.lam_max - tol_lam)
        same_way = jnp.sum(W * t_new * s.t0) > jnp.cos(st.max_angle) * _wnorm(s.t0, W)
        closed = inside & (s.k >= 4) & (dist < 0.5 * seg) & (dist0 < 0.5 * seg0) & same_way & (reach > 4.0 * seg)
        # at the bound the branch started from: it came back (a turn it could not pass), not "reached"
        returned = (s.mode == BOUND) & (jnp.abs(y_new[-1] - s.y0[-1]) <= tol_lam)
        end = jnp.select([start, returned, s.mode == BOUND, closed, s.k + 1 >= st.max_points],
                         [jnp.where(st.max_points <= 1, RESULTS.MAX_POINTS, RESULTS.RUNNING), RESULTS.RETURNED,
                          RESULTS.REACHED_BOUND, RESULTS.CLOSED, RESULTS.MAX_POINTS], RESULTS.RUNNING)
        stored = self.accept(s, y_new, t_new, r.vs, r.vl, end, start)
        scale = stored.scale
        if not self.config.fixed_scale:
            # a branch that starts at rest: at least a tenth of the change the start tangent predicts over the
            # λ-range (only where the start tangent runs mostly along λ, so the prediction is finite)
            predicted = 0.1 * st.lam_scale * self.group_max(t_new[:-1]) / jnp.abs(t_new[-1])
            along_lam = jnp.abs(t_new[-1]) * st.w_p / st.lam_scale > 0.1
            scale = jnp.where(start & along_lam, jnp.maximum(scale, predicted), scale)
        stored = stored.replace(
            scale=scale, scale0=jnp.where(start, scale, s.scale0), y0=jnp.where(start, y_new, s.y0),
            t0=jnp.where(start, t_new, s.t0),
            ds=jnp.where(step & ~k.natural, ds, s.ds), fails=jnp.where(step, 0, s.fails),
            reach=jnp.where(step, reach, s.reach), has_prev=jnp.where(step, ~k.natural, stored.has_prev))
        bound = jnp.where(lam > st.lam_max, st.lam_max, st.lam_min)
        frac = (bound - s.y[-1]) / jnp.where(lam != s.y[-1], lam - s.y[-1], 1.0)
        to_bound = s.replace(mode=BOUND, target=(s.y + frac * (y_new - s.y)).at[-1].set(bound))
        failed = s.replace(status=RESULTS.START_FAILED)
        retry = self.halve(s).replace(fails=jnp.where(step, s.fails + 1, s.fails))
        store = good & ~over
        return _select([store, good & over, start], [stored, to_bound, failed], retry), store, False

    def locate(self, s, k: _Constraint, r: _Corrected):
        """Stage 3 of LOCATE: one Illinois update of the event's bracket on the secant; at its end the next
        pending event of the step, or back to STEP. Returns (state, stored?, event recorded?)."""
        # a corrector that ends far from its start on the secant has slid onto another branch (next to a
        # branch point both cross the hyperplane): that evaluation is a failure, the last good one stands
        good = r.ok & (_wnorm(r.y_new - k.target, k.W) <= 0.25 * _wnorm(k.d, k.W))
        j = s.loc_j
        g = _normalised(r.vs[j], r.vl[j], s.loc_ref)
        brk = _select([good], [_bracket.update(s.brk, k.sigma, g)], s.brk)
        small = r.vl[j] - jnp.maximum(s.seg_log[j], s.ev_log[j]) < jnp.log(1e-11)
        finish = (~good) | small | (_bracket.width(brk) < 1e-10) | (brk.it >= 40)
        s = s.replace(loc_y=jnp.where(good, r.y_new, s.loc_y), loc_ok=s.loc_ok | good)
        pending = s.pending.at[j].set(s.pending[j] & ~finish)
        more = jnp.any(pending)
        j_next = jnp.argmax(pending)
        ref_next = 0.5 * (s.seg_log[j_next] + s.ev_log[j_next])
        next_brk = self.bracket_for(j_next, ref_next, s.seg_sign, s.seg_log, s.ev_sign, s.ev_log)
        going = s.replace(brk=brk)
        nxt = s.replace(pending=pending, loc_j=j_next, loc_ref=ref_next, brk=next_brk, loc_ok=False)
        resume = s.replace(pending=pending, mode=STEP, status=s.then_status)
        return _select([finish & more, finish], [nxt, resume], going), jnp.asarray(False), finish

    def record(self, s, k: _Constraint, r: _Corrected, new, pts, evs, rows, n_ev, store, record):
        """Stage 4: the stored point into the chunk's rows ``[y | t | iterations | det sign]``, the located event
        into its slots ``[y | event | index | ok]`` (row C and event slot E are scratch, written when nothing is
        stored)."""
        C, E = self.config.chunk, self.config.max_events
        row = jnp.where(store, rows, C)
        pts = pts.at[row].set(jnp.concatenate([r.y_new, r.t_new, jnp.stack([r.res.iterations.astype(float),
                                                                             r.det.astype(float)])]))
        slot = jnp.where(record, n_ev, E)
        evs = evs.at[slot].set(jnp.concatenate([jnp.where(new.loc_ok, new.loc_y, k.target),
                                                jnp.stack([s.loc_j, s.seg_index, new.loc_ok]).astype(float)]))
        return pts, evs

    # -- the loop -------------------------------------------------------------------------------------------------
    def body(self, carry):
        v, pts, evs, rows, n_ev, guard = carry
        s = _cast(self.unravel(v))
        k = self.constraint(s)
        r = self.correct(s, k)

        # the branches take the flat state and unravel it themselves: a state passed into the switch would be
        # sliced into ~20 separate kernels per iteration, where inside a branch the slices fuse into their
        # consumers; each branch selects among its outcomes leaf by leaf and ravels once
        def unravelled(stage):
            def run(v_):
                out, store_, record_ = stage(_cast(self.unravel(v_)).replace(t=k.t), k, r)
                return ravel_pytree(_cast(out))[0], store_, record_
            return run

        v2, store, record = jax.lax.switch(k.locate.astype(int), [unravelled(self.advance), unravelled(self.locate)],
                                           v)
        pts, evs = self.record(s, k, r, self.unravel(v2), pts, evs, rows, n_ev, store, record)
        return v2, pts, evs, rows + store.astype(int), n_ev + record.astype(int), guard + 1

    def cond(self, carry):
        v, _, _, rows, n_ev, guard = carry
        s = self.unravel(v)
        room = (rows < self.config.chunk) & (n_ev <= self.config.max_events - self.nE)
        return (s.status == RESULTS.RUNNING) & (room | (s.mode == LOCATE)) & (guard < 64 * self.config.chunk)


def _select(conditions, cases, default):
    """``jnp.select`` leaf by leaf over pytrees of one structure."""
    return jax.tree_util.tree_map(lambda d, *c: jnp.select(conditions, list(c), d), default, *cases)


def _cast(state: LoopState) -> LoopState:
    """Fix the dtypes of the loop state (so the switch branches and the carry agree)."""
    return state.replace(status=jnp.asarray(state.status, dtype=int), mode=jnp.asarray(state.mode, dtype=int),
                         k=jnp.asarray(state.k, dtype=int), seg_index=jnp.asarray(state.seg_index, dtype=int),
                         loc_j=jnp.asarray(state.loc_j, dtype=int), then_status=jnp.asarray(state.then_status, dtype=int))
