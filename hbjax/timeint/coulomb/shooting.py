"""Steady states of the Coulomb oscillator as exact periodic orbits: shooting on the event-driven period map.

Model and units as in :mod:`hbjax.timeint.coulomb.exact`. The period map P takes the state x = (v, v') at a
section time τ_s to the state one forcing period T = 2π/Ω later; one cycle of
:func:`hbjax.timeint.coulomb.exact.advance` gives P(x) and its exact Jacobian DP (closed-form slip and stick
phases; event times differentiated by the implicit-function theorem, stick ends through their closed form).
A steady state is a fixed point, found per oscillator by the lane program below:

1. **march** ``n_march`` cycles from rest (the physical transient, as in the thesis); the section τ_s is the time
   of the largest |v'| in the last cycle (the mass slips there, so P is smooth near the orbit);
2. **Newton** x ← x - (DP - I)⁻¹(P(x) - x), globalised by a watchdog (a step may raise the residual tenfold
   over the best, else it is halved) and a fixed-point step x ← P(x) where DP - I is singular; a linear rate
   q = (m-1)/m (a multiple root, at a non-hyperbolic orbit) lengthens the step towards m; a march cycle that
   already returns to its start goes straight to 3;
3. **final cycle** from the converged x: it must return to x within ``tol`` (relative to max(|x|, max|v|)),
   with a Newton correction as small (the distance to the orbit, res/(1 - ρ) for slow contraction ρ),
   the orbit must be stable (Floquet multipliers = eigenvalues of DP inside the unit circle: the attractor a
   march from rest would reach, not a saddle), and its statistics are the result: stops per cycle (stick phases
   entered), v extremes, max |v'| (local maxima refined by Newton on v'' = 0), the friction work and the work of
   the load in closed form (equal to round-off at a periodic orbit for ξ = 0).

A failed attempt (Newton diverging or stalling, an unstable orbit) resumes the march from where it stopped, with
twice as many cycles before the next attempt, until ``max_cycles``. Every lane ends with a status
(:data:`MESSAGES`): a mass stuck for good is **shakedown** (status 0, ``shakedown`` set); an amplitude above
``v_cap`` or still growing after ``max_cycles`` is **unbounded** (Ω = 1 with β < π/4, §7.5.7); a march that
alternates between two states is **multi-periodic**.

A multiplier of 1 (``multiplier``; on the line Ω = 1/2 two natural periods fit one forcing period) means the
orbit is not isolated: it is periodic, but which neighbour a march reaches depends on the transient. Where two
stable orbits coexist (near the symmetry-breaking of the two-stop orbit, Ω ≈ 1/2), the one found is the one
Newton reaches from the short march, not necessarily the one a long march from rest settles on.

The lane program is a fixed-cost step machine (:func:`step`), so batches can be run three ways: one vmapped
``while_loop`` (:func:`solve_batch`: lanes wait for the slowest), ``lax.map`` over small vmapped blocks
(:func:`solve_blocks`), or chunks of a fixed number of steps with finished lanes replaced by queued ones
(:func:`solve_queued`, host-driven; no lane waits for another for more than one chunk). On this 2-core CPU the
queued chunks are the fastest (``benchmarks/bench_coulomb.py``: 2-4× the others on the low-Ω grid of Fig 7.5).
"""

from __future__ import annotations

import functools
from typing import NamedTuple

import jax
import jax.numpy as jnp
import numpy as np
from jax import lax

from ..._jit import jit
from ..._results import Status
from .exact import Consts, Cycle, Params, advance, consts, keep, make_params, prepare, start_cycle

class CoulombStatus(Status):
    """The lane statuses of :func:`steady_states` (a :class:`hbjax._results.Status`: ``.ok`` for OK, ``.label``,
    ``.message``); the compiled code uses the integer constants below."""

    OK = 0
    NO_ORBIT = 1
    UNBOUNDED = 2
    UNSTABLE = 3
    MULTI_PERIODIC = 4
    MAX_ITER = 5

    @classmethod
    def _messages(cls) -> dict:
        return MESSAGES


#: lane statuses (plain integers for the compiled code) and their explanations
OK, NO_ORBIT, UNBOUNDED, UNSTABLE, MULTI_PERIODIC, MAX_ITER = (int(s) for s in CoulombStatus)
MESSAGES = {
    OK: "periodic orbit (or shakedown) found; periodic to tol, stable",
    NO_ORBIT: "no periodic orbit found: Newton on the period map from the marched states did not converge within "
              "max_cycles cycles (try a larger max_cycles)",
    UNBOUNDED: "unbounded response: the amplitude exceeded v_cap or was still growing after max_cycles cycles "
               "(resonance with weak friction: at Omega = 1 the response is unbounded for beta < pi/4)",
    UNSTABLE: "only unstable periodic orbits found near the marched states (Floquet multiplier outside the unit "
              "circle) within max_cycles cycles",
    MULTI_PERIODIC: "the steady state is not 1-periodic: the march alternates between two states",
    MAX_ITER: "iteration cap reached (max_iter)",
}

MARCH, NEWTON, FINAL, DONE = 0, 1, 2, 3


class Options(NamedTuple):
    """Static options of the lane program (hashable: one compiled executable per set)."""

    n_per: int = 6  # grid steps per shortest period (bracketing of events only)
    n_march: int = 3  # cycles marched from rest before the first Newton attempt
    max_newton: int = 30  # Newton steps per attempt
    max_cycles: int = 400  # cycles in all (march + Newton + final) before giving up
    tol: float = 1e-11  # periodicity |P(x) - x| / max(|x|, max|v|)
    v_cap: float = 1e4  # amplitudes above this (Q1/k) count as unbounded
    max_iter: int = 2_000_000  # iterations (closed-form evaluations) per lane
    regime: str = "general"  # damping regime of the closed form (see coulomb_exact.damping_regime)


#: the default options
DEFAULT = Options()


class Lane(NamedTuple):
    """State of one oscillator's lane program (see the module text); ``r_*`` fields hold the result."""

    cyc: Cycle
    stage: jax.Array
    its: jax.Array  # closed-form evaluations so far
    ncyc: jax.Array  # cycles so far
    nmarch: jax.Array  # cycles marched
    target: jax.Array  # march cycles before the next Newton attempt
    fr: jax.Array  # (2,) march frontier (state at phase 0), stuck there?, the two before (period-2 test)
    fr_stuck: jax.Array
    fr1: jax.Array
    fr2: jax.Array
    amps: jax.Array  # (3,) march amplitude every 16 cycles (growth test), cycles of growing amplitude in a row
    grow: jax.Array
    amp_prev: jax.Array
    sec_t: jax.Array  # section time and the point being evaluated there
    x0: jax.Array
    k: jax.Array  # evaluations in this attempt, Newton steps in all
    kt: jax.Array
    x_acc: jax.Array  # last accepted iterate, its plain Newton step, residual; step length tried; backtracks
    d_acc: jax.Array
    r_acc: jax.Array
    r_best: jax.Array  # smallest residual of the attempt
    lam: jax.Array
    nback: jax.Array
    q1: jax.Array  # the last two residual ratios of accepted iterates (linear convergence test)
    q2: jax.Array
    fail: jax.Array  # reason of the last failed attempt
    wait: jax.Array  # batch steps this lane's finished cycle has waited for the stage logic (see _batch_step)
    r_status: jax.Array
    r_shake: jax.Array
    r_stops: jax.Array
    r_vmax: jax.Array
    r_vmin: jax.Array
    r_vdmax: jax.Array
    r_wf: jax.Array
    r_wl: jax.Array
    r_resid: jax.Array
    r_rho: jax.Array


class OrbitResult(NamedTuple):
    """Steady state per oscillator (leading batch axes). Displacements Q1/k, τ-velocities ω_n Q1/k, work Q1²/k."""

    status: jax.Array  # OK, NO_ORBIT, UNBOUNDED, UNSTABLE, MULTI_PERIODIC, MAX_ITER (see MESSAGES)
    shakedown: jax.Array  # stuck for good (status OK)
    stops: jax.Array  # stick phases entered per cycle
    v_max: jax.Array
    v_min: jax.Array
    max_velocity_tau: jax.Array  # max |dv/dτ|
    dissipation: jax.Array  # friction work per cycle ∮ βn|dv|
    work_load: jax.Array  # work of the load per cycle ∮ sin(Ωτ) dv
    residual: jax.Array  # |P(x) - x| / max(|x|, max|v|) of the final cycle
    multiplier: jax.Array  # largest |Floquet multiplier| (eigenvalue of DP)
    section_tau: jax.Array  # the section time τ_s ∈ [0, T] and the orbit's state there
    section_v: jax.Array
    section_vd: jax.Array
    cycles: jax.Array  # forcing cycles computed (march + Newton + final)
    newton_steps: jax.Array
    iterations: jax.Array  # closed-form evaluations


def init_lane(c: Consts, o: Options) -> Lane:
    """A lane at rest at τ = 0, about to march."""
    f = jnp.float64
    z = jnp.zeros((), f)
    i0 = jnp.zeros((), jnp.int32)
    z2 = jnp.zeros(2, f)
    inf = jnp.full((), jnp.inf, f)
    cyc = prepare(c, start_cycle(z, z, z, c.T, False, jnp.ones((), bool)), o.regime)
    return Lane(
        cyc=cyc, stage=jnp.int32(MARCH), its=i0, ncyc=i0, nmarch=i0, target=jnp.int32(o.n_march), fr=z2,
        fr_stuck=jnp.ones((), bool), fr1=z2 + jnp.inf, fr2=z2 - jnp.inf, amps=jnp.zeros(3, f), grow=i0, amp_prev=z,
        sec_t=z, x0=z2, k=i0, kt=i0, x_acc=z2, d_acc=z2, r_acc=inf, r_best=inf, lam=jnp.ones((), f), nback=i0, q1=inf, q2=inf,
        fail=jnp.int32(NO_ORBIT), wait=i0, r_status=jnp.int32(MAX_ITER), r_shake=jnp.zeros((), bool), r_stops=i0, r_vmax=z,
        r_vmin=z, r_vdmax=z, r_wf=z, r_wl=z, r_resid=inf, r_rho=inf,
    )


def _multiplier(M):
    """Largest |eigenvalue| of a 2×2 matrix."""
    tr = M[0, 0] + M[1, 1]
    det = M[0, 0] * M[1, 1] - M[0, 1] * M[1, 0]
    disc = tr * tr - 4.0 * det
    sq = jnp.sqrt(jnp.abs(disc))
    return jnp.where(disc >= 0, 0.5 * (jnp.abs(tr) + sq), jnp.sqrt(jnp.abs(det)))


def _newton_step(DP, r, scale):
    """(d, ok): the Newton correction d = −(DP − I)⁻¹ r of the period map's fixed point (2 × 2, by its adjugate),
    and whether it is usable (DP − I regular, d finite and at most 10 orbit sizes)."""
    A = DP - jnp.eye(2)
    det = A[0, 0] * A[1, 1] - A[0, 1] * A[1, 0]
    det_ok = jnp.isfinite(det) & (jnp.abs(det) > 1e-14 * (1.0 + jnp.max(jnp.abs(A))) ** 2)
    dets = jnp.where(det_ok, det, 1.0)
    d = -jnp.stack([A[1, 1] * r[0] - A[0, 1] * r[1], -A[1, 0] * r[0] + A[0, 0] * r[1]]) / dets
    return d, det_ok & jnp.all(jnp.isfinite(d)) & (jnp.max(jnp.abs(d)) <= 10.0 * scale)


def _give_up_status(L: Lane, last_fail):
    """The status of a lane out of cycles: UNBOUNDED when the amplitude grows at least linearly, MULTI_PERIODIC
    when the march alternates between two states, else the last failure's reason."""
    d01 = jnp.max(jnp.abs(L.fr - L.fr1))
    d02 = jnp.max(jnp.abs(L.fr - L.fr2))
    fr_scale = 1.0 + jnp.max(jnp.abs(L.fr))
    period2 = (d02 <= 1e-6 * fr_scale) & (d01 > 1e-3 * fr_scale)
    inc1, inc2 = L.amps[0] - L.amps[1], L.amps[1] - L.amps[2]
    growing = (L.grow >= 16) & (inc1 > 0) & (inc1 >= 0.8 * inc2)  # at least linear growth: no bound in sight
    return jnp.where(growing, UNBOUNDED, jnp.where(period2, MULTI_PERIODIC, last_fail))


def _cycle_end(c: Consts, o: Options, L: Lane) -> Lane:
    """Stage logic at the end of a cycle: next stage and the next cycle (computed for every lane, used where the
    cycle ended)."""
    cyc = L.cyc
    x1, DP = cyc.x1, cyc.dx1
    ncyc = L.ncyc + (L.stage != DONE).astype(jnp.int32)
    amp = jnp.maximum(cyc.vmax, -cyc.vmin)
    in_march, in_newton, in_final = L.stage == MARCH, L.stage == NEWTON, L.stage == FINAL
    iterating = in_newton | in_final

    # ------------------------------------------------------------------ march cycle
    nmarch = L.nmarch + in_march.astype(jnp.int32)
    grow = jnp.where(amp > L.amp_prev * (1.0 + 1e-9), L.grow + 1, 0)
    checkpoint = in_march & (nmarch % 16 == 0)
    amps = jnp.where(checkpoint, jnp.stack([amp, L.amps[0], L.amps[1]]), L.amps)
    too_big = amp > o.v_cap
    shake = in_march & cyc.shake
    # a march cycle that already returns to its start (the march converged: e.g. where DP - I is singular and
    # Newton cannot step) goes straight to the final cycle, with the section at phase 0
    m_scale = jnp.maximum(jnp.maximum(1e-12, jnp.max(jnp.abs(L.fr))), amp)
    m_conv = in_march & ~shake & (jnp.max(jnp.abs(x1 - L.fr)) <= 1e-9 * m_scale) & (cyc.mode != 0)
    go_newton = in_march & ~shake & ~too_big & ~m_conv & (nmarch >= L.target) & (cyc.vd_sec > 0)

    # ------------------------------------------------------------------ Newton / final cycle at x0 = x_acc + λ d_acc
    r = x1 - L.x0
    # relative to the orbit's own size (small motions near shakedown are resolved as well as large ones)
    scale = jnp.maximum(jnp.maximum(1e-12, jnp.max(jnp.abs(L.x0))), amp)
    res = jnp.max(jnp.abs(r)) / scale
    d, step_ok = _newton_step(DP, r, scale)
    rho = _multiplier(DP)
    stable = rho <= 1.0 + 1e-6
    # near Ω = 1 (undamped) the closed form's terms ~ 1/|1-Ω²| cancel: periodicity holds to that round-off only
    tol = jnp.maximum(o.tol, 1e-13 * jnp.hypot(c.ap, c.bp) / scale)
    # converged: returns to itself, and the Newton correction (the distance to the fixed point, res/(1 - ρ) for a
    # slowly contracting orbit) is as small, unless the orbit is neutral (multiplier 1: no unique fixed point)
    neutral = rho > 1.0 - 1e-5
    small_step = jnp.max(jnp.abs(d)) <= tol * scale
    converged = in_final & (res <= tol) & (small_step | ~step_ok | neutral)
    ok = converged & stable
    unstable = converged & ~stable
    # non-monotone acceptance (a watchdog): Newton's path to the orbit may climb out of a narrow valley first
    accept = iterating & ((L.k == 0) | (res < 10.0 * L.r_best)) & jnp.isfinite(res)
    q = res / L.r_acc
    # a multiple root of P(x) - x (a non-hyperbolic orbit, multiplier 1, e.g. at Ω = 1/2 where two natural
    # periods fit in one forcing period) makes Newton converge linearly, at rate q = (m-1)/m for a root of
    # order m: after three equal ratios the step is lengthened to 0.9(m-1) + 1 (backtracking if it fails)
    linear = (L.k >= 3) & (q > 0.3) & (q < 0.7) & (jnp.abs(q - L.q1) < 0.05) & (jnp.abs(L.q1 - L.q2) < 0.05)
    lam_acc = jnp.where(linear, 1.0 + 0.9 * q / (1.0 - jnp.where(linear, q, 0.0)), 1.0)
    lam_back = jnp.where(L.lam > 1.0, 1.0, 0.5 * L.lam)
    room = iterating & ~converged & (L.k < o.max_newton) & (amp <= o.v_cap)
    go_on = room & jnp.where(accept, step_ok, L.nback < 3)
    picard = accept & ~step_ok  # no Newton step (DP - I singular, or a huge step): x <- P(x) instead
    go_on = go_on | (room & picard)
    x_acc = jnp.where(accept, L.x0, L.x_acc)
    d_acc = jnp.where(accept, jnp.where(step_ok, d, r), L.d_acc)
    r_acc = jnp.where(accept, res, L.r_acc)
    lam = jnp.where(accept, jnp.where(step_ok, lam_acc, 1.0), lam_back)
    x_next = x_acc + lam * d_acc
    to_final = go_on & (r_acc <= 1e-6)
    fail_now = iterating & ~ok & ~go_on
    fail_reason = jnp.where(unstable, UNSTABLE, jnp.where(iterating & (amp > o.v_cap), UNBOUNDED, NO_ORBIT))

    # ------------------------------------------------------------------ out of cycles: classify the failure
    out = ncyc >= o.max_cycles
    last_fail = jnp.where(fail_now, fail_reason, L.fail)
    give_up_status = _give_up_status(L, last_fail)
    done_ok = ok | shake
    was_done = L.stage == DONE
    done = (done_ok | (in_march & too_big) | out) & ~was_done
    status = jnp.where(done_ok, OK, jnp.where(in_march & too_big, UNBOUNDED, give_up_status))

    # ------------------------------------------------------------------ the next stage and cycle
    new_stage = jnp.where(done | was_done, DONE, jnp.where(go_newton, NEWTON, jnp.where(
        fail_now, MARCH, jnp.where(to_final | (in_final & go_on) | m_conv, FINAL, L.stage))))
    fr = jnp.where(in_march, x1, L.fr)
    fr_stuck = jnp.where(in_march, cyc.mode == 0, L.fr_stuck)
    target = jnp.where(fail_now, nmarch + jnp.maximum(o.n_march, nmarch), L.target)
    x_new = jnp.where(go_newton, jnp.stack([cyc.v_vd, cyc.vd_vd]), jnp.where(m_conv, x1, x_next))
    # in [0, T]: t_end = T for a march cycle
    sec_t = jnp.where(go_newton, cyc.t_vd - cyc.t_end + c.T, jnp.where(m_conv, 0.0, L.sec_t))
    new_stage, sec_t, x_new, fr, fr_stuck, done = keep(c, new_stage, sec_t, x_new, fr, fr_stuck, done)
    start_march = new_stage == MARCH
    t0 = jnp.where(start_march, 0.0, sec_t)
    y0 = jnp.where(start_march, fr, x_new)
    stuck0 = start_march & fr_stuck
    nxt = start_cycle(t0, y0[0], jnp.where(stuck0, 0.0, y0[1]), t0 + c.T, new_stage == FINAL, stuck0)
    fresh = go_newton | fail_now | m_conv
    fresh, accept, go_on, iterating, shake, status, res, rho = keep(c, fresh, accept, go_on, iterating, shake, status,
                                                                   res, rho)

    def res_(ok_val, shake_val, old):
        return jnp.where(done, jnp.where(shake, shake_val, ok_val), old)

    return L._replace(
        cyc=nxt, stage=new_stage.astype(jnp.int32), ncyc=ncyc, nmarch=nmarch, target=target.astype(jnp.int32),
        fr=fr, fr_stuck=fr_stuck, fr1=jnp.where(in_march, L.fr, L.fr1), fr2=jnp.where(in_march, L.fr1, L.fr2),
        amps=amps, grow=jnp.where(in_march, grow, L.grow), amp_prev=jnp.where(in_march, amp, L.amp_prev),
        sec_t=sec_t, x0=jnp.where(start_march | done | was_done, L.x0, x_new),
        k=jnp.where(fresh, 0, L.k + iterating.astype(jnp.int32)).astype(jnp.int32),
        kt=L.kt + (go_on & accept).astype(jnp.int32),
        x_acc=x_acc, d_acc=d_acc, r_acc=jnp.where(fresh, jnp.inf, r_acc), lam=jnp.where(fresh, 1.0, lam),
        r_best=jnp.where(fresh, jnp.inf, jnp.where(accept, jnp.minimum(L.r_best, res), L.r_best)),
        nback=jnp.where(fresh | accept, 0, L.nback + iterating.astype(jnp.int32)).astype(jnp.int32),
        q1=jnp.where(fresh, jnp.inf, jnp.where(accept, q, L.q1)),
        q2=jnp.where(fresh, jnp.inf, jnp.where(accept, L.q1, L.q2)),
        fail=last_fail.astype(jnp.int32),
        r_status=jnp.where(done, status, L.r_status).astype(jnp.int32),
        r_shake=jnp.where(done, shake, L.r_shake),
        r_stops=res_(cyc.stops, 0, L.r_stops), r_vmax=res_(cyc.vmax, x1[0], L.r_vmax),
        r_vmin=res_(cyc.vmin, x1[0], L.r_vmin), r_vdmax=res_(cyc.vdmax, 0.0, L.r_vdmax),
        r_wf=res_(cyc.wf, 0.0, L.r_wf), r_wl=res_(cyc.wl, 0.0, L.r_wl),
        r_resid=res_(jnp.where(iterating, res, jnp.inf), 0.0, L.r_resid),
        r_rho=res_(jnp.where(iterating, rho, jnp.inf), 0.0, L.r_rho),
    )


def step(c: Consts, o: Options, L: Lane) -> Lane:
    """One iteration of the lane program (once DONE, the results no longer change)."""
    cyc = advance(c, L.cyc)
    L1 = L._replace(cyc=cyc, its=L.its + (L.stage != DONE).astype(jnp.int32))
    L2 = _cycle_end(c, o, L1)
    L1 = jax.tree_util.tree_map(lambda x, y: jnp.where(cyc.done, x, y), L2, L1)
    L1 = L1._replace(cyc=prepare(c, L1.cyc, o.regime))
    over = (L1.its >= o.max_iter) & (L1.stage != DONE)
    return L1._replace(stage=jnp.where(over, DONE, L1.stage).astype(jnp.int32),
                       r_status=jnp.where(over, MAX_ITER, L1.r_status).astype(jnp.int32))


def result(c: Consts, L: Lane) -> OrbitResult:
    """The :class:`OrbitResult` of a finished lane."""
    return OrbitResult(
        status=L.r_status, shakedown=L.r_shake, stops=L.r_stops, v_max=L.r_vmax, v_min=L.r_vmin,
        max_velocity_tau=L.r_vdmax, dissipation=L.r_wf, work_load=L.r_wl, residual=L.r_resid, multiplier=L.r_rho,
        section_tau=L.sec_t, section_v=L.x0[..., 0], section_vd=L.x0[..., 1], cycles=L.ncyc, newton_steps=L.kt,
        iterations=L.its,
    )


def solve(p: Params, o: Options | None = None) -> OrbitResult:
    """The steady state of one oscillator (scalar ``p``; jittable and vmappable): the lane program to the end."""
    o = DEFAULT if o is None else o
    c = consts(p, o.n_per)
    L = lax.while_loop(lambda L: L.stage != DONE, lambda L: step(c, o, L), init_lane(c, o))
    return result(c, L)


# ----------------------------------------------------------------------------------------------- batches


def _bcast(mask, x):
    return mask.reshape(mask.shape + (1,) * (x.ndim - mask.ndim))


_BLOCK = 4  # event-stepping iterations per batch step (see _batch_step)


def _batch_step(C: Consts, o: Options, L: Lane) -> Lane:
    """:func:`step` on a batch (leading axis): ``_BLOCK`` iterations of event stepping, then the stage logic
    for the lanes whose cycle ended, but only once a sixteenth of the running lanes are waiting for it or one has
    waited two batch steps (a finished cycle's :func:`advance` is a no-op). The stage logic with its merge into
    the state costs several times an iteration, so it is batched up; the loop and branch boundaries also keep
    XLA's CPU fusion from recomputing the cycle's cones inside the stage logic's many outputs."""
    active = L.stage != DONE

    def inner(_, L):
        cyc = jax.vmap(lambda c, st: prepare(c, advance(c, st), o.regime))(C, L.cyc)
        return L._replace(cyc=cyc, its=L.its + (active & ~L.cyc.done).astype(jnp.int32))

    L1 = lax.fori_loop(0, _BLOCK, inner, L)
    ended = L1.cyc.done
    waited = jnp.where(ended, L.wait + 1, 0).astype(jnp.int32)
    L1 = L1._replace(wait=waited)
    n_end = jnp.sum(ended & active)
    fire = (n_end * 8 >= jnp.maximum(jnp.sum(active), 1)) | jnp.any(ended & active & (waited >= 3)) | (
        (n_end > 0) & jnp.all(ended | ~active))

    def end(L1):
        L2 = jax.vmap(lambda c, l: _cycle_end(c, o, l))(C, L1)
        L2 = L2._replace(cyc=jax.vmap(lambda c, st: prepare(c, st, o.regime))(C, L2.cyc),
                         wait=jnp.zeros_like(L1.wait))
        return jax.tree_util.tree_map(lambda a, b: jnp.where(_bcast(ended, a), a, b), L2, L1)

    L1 = lax.cond(fire, end, lambda L1: L1, L1)
    over = (L1.its >= o.max_iter) & (L1.stage != DONE)
    # finished lanes keep stepping (cheaper than freezing the whole state): their results no longer change
    return L1._replace(stage=jnp.where(over, DONE, L1.stage).astype(jnp.int32),
                       r_status=jnp.where(over, MAX_ITER, L1.r_status).astype(jnp.int32))


def _run_batch(C: Consts, o: Options, L: Lane, n_steps=None) -> Lane:
    """Batch steps until every lane is done (or about ``n_steps`` iterations)."""
    def cond(s):
        more = jnp.any(s[1].stage != DONE)
        return more if n_steps is None else more & (s[0] < max(1, n_steps // _BLOCK))

    return lax.while_loop(cond, lambda s: (s[0] + 1, _batch_step(C, o, s[1])), (jnp.int32(0), L))[1]


def flat_params(beta, omega, eta, delta, xi):
    arrs = jnp.broadcast_arrays(*(jnp.asarray(x, jnp.float64) for x in (beta, omega, eta, delta, xi)))
    p = make_params(*arrs)
    return p.beta.shape, Params(*(x.reshape(-1) for x in p))


def _consts(p: Params, o: Options) -> Consts:
    return jax.vmap(lambda q: consts(q, o.n_per))(p)


@functools.partial(jit, static_argnums=(1,))
def _init_lanes(p: Params, o: Options) -> Lane:
    return jax.vmap(lambda c: init_lane(c, o))(_consts(p, o))


@functools.partial(jit, static_argnums=(1,))
def _solve_all(p: Params, o: Options) -> OrbitResult:
    C = _consts(p, o)
    return result(C, _run_batch(C, o, jax.vmap(lambda c: init_lane(c, o))(C)))


def solve_batch(beta, omega, eta=0.0, delta=0.0, xi=0.0, options: Options | None = None) -> OrbitResult:
    """All lanes in one compiled batch ``while_loop`` (every lane waits for the slowest); leading axes = the
    broadcast shape of the parameters. Under ``jax.vmap``/``jit`` of the caller, use :func:`solve` instead."""
    options = DEFAULT if options is None else options
    shape, p = flat_params(beta, omega, eta, delta, xi)
    out = _solve_all(p, options)
    return jax.tree_util.tree_map(lambda x: x.reshape(shape + x.shape[1:]), out)


@functools.partial(jit, static_argnums=(1, 2))
def _solve_blocks(p: Params, o: Options, block: int) -> OrbitResult:
    blocks = jax.tree_util.tree_map(lambda x: x.reshape((-1, block) + x.shape[1:]), p)

    def one(q):
        C = _consts(q, o)
        return result(C, _run_batch(C, o, jax.vmap(lambda c: init_lane(c, o))(C)))

    out = lax.map(one, blocks)
    return jax.tree_util.tree_map(lambda x: x.reshape((-1,) + x.shape[2:]), out)


def solve_blocks(beta, omega, eta=0.0, delta=0.0, xi=0.0, options: Options | None = None, block: int = 16):
    """``lax.map`` over blocks of ``block`` lanes (padded): a lane waits only for the slowest of its block."""
    options = DEFAULT if options is None else options
    shape, p = flat_params(beta, omega, eta, delta, xi)
    n = p.beta.shape[0]
    m = -(-n // block) * block
    pad = jax.tree_util.tree_map(lambda x: jnp.concatenate([x, jnp.broadcast_to(x[-1:], (m - n,))]), p)
    out = _solve_blocks(pad, options, int(block))
    return jax.tree_util.tree_map(lambda x: x[:n].reshape(shape + x.shape[1:]), out)


@functools.partial(jit, static_argnums=(3, 4))
def _chunk(p: Params, L: Lane, fresh, o: Options, n_steps: int):
    """Re-initialise the ``fresh`` lanes, then run the batch ``n_steps`` steps (or until all are done)."""
    C = _consts(p, o)
    L0 = jax.vmap(lambda c: init_lane(c, o))(C)
    L = jax.tree_util.tree_map(lambda a, b: jnp.where(_bcast(fresh, a), a, b), L0, L)
    return _run_batch(C, o, L, n_steps)


def solve_queued(beta, omega, eta=0.0, delta=0.0, xi=0.0, options: Options | None = None, batch: int = 256,
                 n_steps: int = 64, progress=None, workers: int | None = None) -> OrbitResult:
    """Host-driven balanced batches: ``batch`` lanes run ``n_steps`` steps per compiled call; finished lanes are
    replaced by queued points, so a slow lane holds up the others for at most one call.

    Points are queued in decreasing expected cost (cycle length 2π/Ω), which keeps the tail short; ``workers``
    host threads (default: 2 if the machine has 2 cores or more) each run such a queue on an interleaved share of
    the points, so the cores are kept busy (XLA runs one small batch on one core). Concrete inputs only.
    ``progress``: an optional callable taking the number of finished points.
    """
    import os
    import threading

    options = DEFAULT if options is None else options
    shape, p = flat_params(beta, omega, eta, delta, xi)
    P = jax.tree_util.tree_map(np.asarray, p)
    n = P.beta.shape[0]
    order = np.argsort(-1.0 / P.omega, kind="stable")
    if workers is None:
        workers = 2 if (os.cpu_count() or 1) >= 2 else 1
    workers = max(1, min(int(workers), n // 64 + 1))
    results = [None] * n
    done = [0]
    lock = threading.Lock()

    def tick(k):
        with lock:
            done[0] += k
            if progress is not None:
                progress(done[0])

    shares = [order[w::workers] for w in range(workers)]
    if workers == 1:
        _queue(P, shares[0], options, batch, n_steps, results, tick)
    else:
        errors = []

        def run(share):
            try:
                _queue(P, share, options, batch, n_steps, results, tick)
            except Exception as e:  # noqa: BLE001  (re-raised in the caller's thread)
                errors.append(e)

        threads = [threading.Thread(target=run, args=(sh,)) for sh in shares]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        if errors:
            raise errors[0]
    cols = [np.array(col) for col in zip(*results)]
    return OrbitResult(*(x.reshape(shape) for x in cols))


def _queue(P: Params, order, options, batch, n_steps, results, tick) -> None:
    """One host queue of :func:`solve_queued`: the points ``order`` (indices into ``P``), results written in place."""
    n = len(order)
    B = min(int(batch), max(8, 1 << (n - 1).bit_length()))  # few distinct sizes: few compilations
    slot_pt = np.full(B, -1)  # the point each slot works on (-1: none)
    nxt = 0
    pb = Params(*(np.zeros(B) for _ in range(5)))
    fresh = np.zeros(B, bool)

    def fill(i):
        nonlocal nxt
        if nxt < n:
            j = order[nxt]
            nxt += 1
            slot_pt[i] = j
            for f_out, f_in in zip(pb, P):
                f_out[i] = f_in[j]
            fresh[i] = True
        else:
            slot_pt[i] = -1

    for i in range(B):
        fill(i)
    for f_out in pb:  # empty slots: copies of a real point (they finish as fast as it does)
        f_out[slot_pt < 0] = f_out[0]
    L = _init_lanes(jax.tree_util.tree_map(jnp.asarray, pb), options)
    finished = 0
    while finished < n:
        L = _chunk(jax.tree_util.tree_map(jnp.asarray, pb), L, jnp.asarray(fresh), options, int(n_steps))
        fresh[:] = False
        stage = np.asarray(L.stage)
        done_slots = np.flatnonzero((stage == DONE) & (slot_pt >= 0))
        if done_slots.size:
            res = jax.tree_util.tree_map(np.asarray, result(None, L))
            for i in done_slots:
                results[slot_pt[i]] = tuple(f[i] for f in res)
                fill(i)
            finished += done_slots.size
            tick(int(done_slots.size))


# ----------------------------------------------------------------------------------------------- the orbit's segments


@functools.partial(jit, static_argnums=(3, 4, 5, 6))
def _segments(p: Params, t0, x, cycles: int, n_buf: int, n_per: int, regime: str):
    c = consts(p, n_per)
    cyc = prepare(c, start_cycle(t0, x[0], x[1], t0 + cycles * c.T, False), regime)
    f = jnp.float64
    buf = (jnp.zeros(n_buf, f), jnp.zeros(n_buf, f), jnp.zeros(n_buf, f), jnp.zeros(n_buf, jnp.int32))

    def body(s):
        cyc, buf, k = s
        new = prepare(c, advance(c, cyc), regime)
        rec = new.nseg > cyc.nseg
        i = jnp.minimum(k, n_buf - 1)
        vd0 = jnp.where(new.mode == 0, 0.0, new.s_vp1 + new.s_ud)
        vals = (new.s_tau, new.s_v, vd0, new.mode)
        buf = tuple(b.at[i].set(jnp.where(rec, v, b[i])) for b, v in zip(buf, vals))
        return new, buf, k + rec.astype(jnp.int32)

    _, buf, k = lax.while_loop(lambda s: ~s[0].done, body, (cyc, buf, jnp.int32(0)))
    return buf, k


def orbit_segments(p: Params, r: OrbitResult, o: Options | None = None, cycles: int = 1, n_buf: int = 1024):
    """The slip/stick segments of ``cycles`` periods of a found orbit (scalar ``p``, ``r`` from :func:`solve_batch`),
    from its section: numpy (start times, start v, start v', modes), for
    :func:`hbjax.timeint.coulomb.exact.segments_on_grid`."""
    o = DEFAULT if o is None else o
    x = jnp.stack([jnp.asarray(r.section_v, jnp.float64), jnp.asarray(r.section_vd, jnp.float64)])
    buf, k = _segments(p, jnp.asarray(r.section_tau, jnp.float64), x, int(cycles), int(n_buf), o.n_per, o.regime)
    k = int(k)
    if k >= n_buf:
        raise ValueError(f"orbit_segments: more than n_buf={n_buf} segments; raise n_buf")
    return tuple(np.asarray(b)[:k] for b in buf)
