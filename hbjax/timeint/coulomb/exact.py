"""Exact piecewise-analytical (event-driven) solution of the Coulomb frictional oscillator (thesis §7.4.1, §7.5.5).

Dimensionless model (m = k = Q1 = 1, time τ = ω_n t, θ = Ωτ):

    v'' + 2ξ v' + v = sin(Ωτ) - sign(v') β n(τ),      n(τ) = 1 + η sin(Ωτ + δ)

Displacements are in units of Q1/k, τ-velocities ``dv/dτ`` in units of ω_n Q1/k, energies in Q1²/k.

Slip phases (sign s of v' fixed) are linear ODEs with the closed form (our own derivation; it is the thesis's
eq. 7.38 with viscous damping added and without the typesetting slips of eq. 7.15):

    v(τ) = a_s sin Ωτ + b_s cos Ωτ - sβ + e^{-ξt}[u0 C(t) + (u0' + ξ u0) S(t)],    t = τ - τ_i
    [[1-Ω², -2ξΩ], [2ξΩ, 1-Ω²]] (a_s, b_s) = (1 - sβη cos δ, -sβη sin δ)

with C = cos wt, S = sin(wt)/w, w = √(1-ξ²) (cosh/sinh for ξ > 1) and u0, u0' the initial departure from the
particular solution. A slip phase lasts until v' vanishes. Writing g = s v' (positive in slip), each grid step
[a, b] (h = 2π/(n_per·max(1, Ω))) is checked through the cubic Hermite interpolant H of g from g, g' = s v'' at
both ends: |g - H| ≤ M4 h⁴/384 with M4 a bound of |g''''| from the closed form, so an interior minimum of H
below that margin (a possible dip of v' through zero between the grid points) is refined by Newton on v'' = 0
before the step is accepted; a sign change is refined by safeguarded Newton on v' = 0 to round-off. At a zero
the tangential force ``F = sin Ωτ - v`` is compared with ``βn``: the mass reverses (|F| > βn) or sticks. A
stick phase ends in closed form, at the first upward crossing of ``R_f sin(θ - α_f) = β + v_s`` (forward) or
downward crossing of ``R_b sin(θ + α_b) = v_s - β`` (backward), with R_f,b e^{iα_f,b} = 1 ∓ βη cos δ ± iβη sin δ
(the rotating vectors of appendix B); if neither exists the mass is in shakedown (stuck for good).

Per slip segment the friction work ``sβ(Δv + η∫ sin(Ωτ+δ) v' dτ)`` and the work of the load ``∫ sin(Ωτ) v' dτ``
are integrated in closed form (complex exponentials), so energies are exact to round-off too.

:func:`advance` does one fixed-cost iteration (one closed-form evaluation: a grid step, a Newton step of an
event or of an extremum, or a whole stick phase) of one forcing cycle, carrying the exact derivative of the
state at the segment start with respect to the state at the cycle start: event times are differentiated by the
implicit-function theorem (τ_e: v'(τ_e; q) = 0 ⇒ dτ_e = -∂_q v' dq / v''), stick ends through their closed
form. So one cycle gives the period map and its Jacobian (:mod:`hbjax.timeint.coulomb.shooting` solves for
periodic orbits with it), and :func:`simulate` marches from rest to the thesis's steady-state criterion
(§7.4.3: the dissipation per cycle changed by less than ``tol`` over each of the last two cycles, equal stop
counts), one ``lax.while_loop`` that vmaps over parameter sets.
"""

from __future__ import annotations

import functools
from types import SimpleNamespace
from typing import NamedTuple

import jax
import jax.numpy as jnp
import numpy as np
from jax import lax

from ..._jit import jit
from ..._results import Status

class MarchStatus(Status):
    """Status codes of :func:`simulate` (a :class:`hbjax._results.Status`; the compiled code uses the integer
    constants ``STATUS_*``)."""

    OK = 0, "steady state reached"
    MAX_CYCLES = 1, "the steady-state criterion was not met within max_cycles"
    MAX_ITER = 2, "iteration cap hit (should not happen with the defaults)"


#: status codes of :func:`simulate`, as plain integers
STATUS_OK = int(MarchStatus.OK)
STATUS_MAX_CYCLES = int(MarchStatus.MAX_CYCLES)  # steady-state criterion not met within max_cycles
STATUS_MAX_ITER = int(MarchStatus.MAX_ITER)  # iteration cap hit (should not happen with the defaults)

#: phases of :func:`advance`
INIT, SCAN, EXT, REFINE, STICK = 0, 1, 2, 3, 4

#: a stop is a stick phase lasting more than this fraction of the forcing period
STOP_MIN_FRACTION = 1e-8

_N_EXT = 3  # closed-form evaluations per refined extremum of v' (Newton on v'' = 0 from the cubic's estimate)
_DIP, _PEAK = 1, 2


class Params(NamedTuple):
    """Dimensionless parameters of one oscillator (scalars, or arrays under vmap)."""

    beta: jax.Array  # fN0/Q1
    omega: jax.Array  # Ω = ω/ω_n
    eta: jax.Array  # N1/N0
    delta: jax.Array  # phase of the normal load (rad)
    xi: jax.Array  # viscous damping ratio c/(2√(km))


def make_params(beta, omega, eta=0.0, delta=0.0, xi=0.0) -> Params:
    """Params as float64 arrays, with two singular cases moved off by a little.

    An undamped exactly-resonant Ω (|1-Ω²| < 1e-7, ξ < 1e-7) is moved by 1e-7: the closed form has the factor
    1/(1-Ω²) of eq. 7.38. A critically damped ξ (|ξ - 1| < 1e-6) is moved to 1 + 1e-6 (overdamped), where the
    closed forms in e^{λ±t} stay exact with λ+ ≠ λ-. Results change by O(1e-7) resp. O(1e-6).
    """
    f = lambda x: jnp.asarray(x, dtype=jnp.float64)
    beta, omega, eta, delta, xi = map(f, (beta, omega, eta, delta, xi))
    near = (jnp.abs(1.0 - omega**2) < 1e-7) & (xi < 1e-7)
    omega = jnp.where(near, jnp.where(omega < 1.0, 1.0 - 1e-7, 1.0 + 1e-7), omega)
    xi = jnp.where(jnp.abs(xi - 1.0) < 1e-6, 1.0 + 1e-6, xi)
    return Params(beta, omega, eta, delta, xi)


# ----------------------------------------------------------------------------------------------- closed forms


REGIMES = ("undamped", "under", "over", "general")


def damping_regime(xi) -> str:
    """Static damping regime for concrete ξ values: all 0 "undamped", all < 1 "under", all > 1 "over", else "general".

    ξ within 1e-6 of 1 counts as overdamped (see :func:`make_params`).
    """
    from ..._pytree import is_concrete

    if not is_concrete(xi):
        return "general"
    x = np.asarray(xi, dtype=float)
    if np.all(x == 0.0):
        return "undamped"
    if np.all(x < 1.0 - 1e-6):
        return "under"
    if np.all(x > 1.0 - 1e-6):
        return "over"
    return "general"


def _hom(xi, t, regime="general"):
    """(e^{-ξt} C(t), e^{-ξt} S(t)): C = cos wt, S = sin(wt)/w, w = √(1-ξ²) (cosh, sinh(μt)/μ, μ = √(ξ²-1), above 1)."""
    if regime == "undamped":
        return jnp.cos(t), jnp.sin(t)
    q = 1.0 - xi * xi
    e = jnp.exp(-xi * t)
    if regime == "under":
        w = jnp.sqrt(jnp.maximum(q, 1e-300))
        return e * jnp.cos(w * t), e * jnp.sin(w * t) / w
    mu = jnp.sqrt(jnp.maximum(-q, 1e-300))
    g = jnp.exp((mu - xi) * t)
    em1 = -jnp.expm1(-2.0 * mu * t)
    c_o, s_o = g * (1.0 - 0.5 * em1), g * em1 / (2.0 * mu)
    if regime == "over":
        return c_o, s_o
    under = q > 0
    w = jnp.sqrt(jnp.where(under, q, 1.0))
    return jnp.where(under, e * jnp.cos(w * t), c_o), jnp.where(under, e * jnp.sin(w * t) / w, s_o)


def _particular(p: Params, s):
    """Coefficients (a, b) of the particular solution a sin Ωτ + b cos Ωτ - sβ in slip of sign s."""
    A = 1.0 - s * p.beta * p.eta * jnp.cos(p.delta)
    B = -s * p.beta * p.eta * jnp.sin(p.delta)
    d1 = 1.0 - p.omega**2
    d2 = 2.0 * p.xi * p.omega
    D = d1 * d1 + d2 * d2
    return (d1 * A + d2 * B) / D, (d1 * B - d2 * A) / D


def normal_load(p: Params, tau):
    """n(τ) = N(τ)/N0 = 1 + η sin(Ωτ + δ)."""
    return 1.0 + p.eta * jnp.sin(p.omega * tau + p.delta)


def _vp(p: Params, s, tau):
    """Particular solution and its τ-derivative in slip s (0 for stick)."""
    a, b = _particular(p, s)
    sn, cs = jnp.sin(p.omega * tau), jnp.cos(p.omega * tau)
    return a * sn + b * cs - s * p.beta, p.omega * (a * cs - b * sn)


def eval_segment(p: Params, s, tau0, v0, vd0, tau, regime="general"):
    """(v, v') at time τ of the segment started at (τ0, v0, v0') in mode s (0: stick, ±1: slip)."""
    vp0, vpd0 = _vp(p, s, tau0)
    u0, ud0 = v0 - vp0, vd0 - vpd0
    vp, vpd = _vp(p, s, tau)
    ec, es = _hom(p.xi, tau - tau0, regime)
    u = ec * u0 + es * (ud0 + p.xi * u0)
    ud = ec * ud0 - es * (u0 + p.xi * ud0)
    slip = s != 0
    return jnp.where(slip, vp + u, v0), jnp.where(slip, vpd + ud, 0.0)


def rotating_vectors(p: Params):
    """(R_f, α_f, R_b, α_b): sin θ ∓ βη sin(θ+δ) = R_f sin(θ - α_f) (forward), R_b sin(θ + α_b) (backward).

    Appendix B, eqs B.3-B.4 and B.7-B.8, written with atan2 (the second branch of B.8 as typeset has -2βη cos δ
    under the root where it must read +2βη cos δ, as in B.7).
    """
    be = p.beta * p.eta
    sd, cd = jnp.sin(p.delta), jnp.cos(p.delta)
    rf = jnp.hypot(1.0 - be * cd, be * sd)
    af = jnp.arctan2(be * sd, 1.0 - be * cd)
    rb = jnp.hypot(1.0 + be * cd, be * sd)
    ab = jnp.arctan2(be * sd, 1.0 + be * cd)
    return rf, af, rb, ab


# ----------------------------------------------------------------------------------------------- lane constants


class Consts(NamedTuple):
    """Per-oscillator constants of the event stepping (from :func:`consts`)."""

    p: Params
    T: jax.Array  # forcing period 2π/Ω
    h: jax.Array  # grid step
    cd: jax.Array  # cos δ, sin δ
    sd: jax.Array
    ap: jax.Array  # particular coefficients (a, b) for s = +1 and s = -1
    bp: jax.Array
    am: jax.Array
    bm: jax.Array
    rf: jax.Array  # rotating vectors R_f e^{iα_f}, R_b e^{iα_b}
    af: jax.Array
    rb: jax.Array
    ab: jax.Array
    lam_p: jax.Array  # λ± = -ξ ± √(ξ²-1) (complex)
    lam_m: jax.Array
    disc: jax.Array  # √(ξ²-1) (complex: iw below critical damping)
    l5p: jax.Array  # |λ±|⁵
    l5m: jax.Array
    one: jax.Array  # 1.0, opaque to XLA (see :func:`keep`)


def consts(p: Params, n_per: int) -> Consts:
    """Constants of one oscillator for :func:`advance`; ``n_per`` grid steps per shortest period (bracketing only)."""
    ap, bp = _particular(p, 1.0)
    am, bm = _particular(p, -1.0)
    disc = jnp.sqrt((p.xi * p.xi - 1.0).astype(jnp.complex128))
    lam_p, lam_m = -p.xi + disc, -p.xi - disc
    rf, af, rb, ab = rotating_vectors(p)
    return Consts(
        p=p, T=2.0 * jnp.pi / p.omega, h=2.0 * jnp.pi / (n_per * jnp.maximum(1.0, p.omega)),
        cd=jnp.cos(p.delta), sd=jnp.sin(p.delta), ap=ap, bp=bp, am=am, bm=bm, rf=rf, af=af, rb=rb, ab=ab,
        lam_p=lam_p, lam_m=lam_m, disc=disc, l5p=jnp.abs(lam_p) ** 5, l5m=jnp.abs(lam_m) ** 5,
        one=jnp.where(p.beta > -1.0, 1.0, 2.0),
    )


def _coef(c: Consts, sf):
    return jnp.where(sf > 0, c.ap, c.am), jnp.where(sf > 0, c.bp, c.bm)


# ----------------------------------------------------------------------------------------------- one cycle


class Cycle(NamedTuple):
    """State of one forcing cycle being stepped by :func:`advance` (all scalars per oscillator)."""

    tau: jax.Array  # current point a of the scan, its state and g'(a) = s v''(a)
    v: jax.Array
    vd: jax.Array
    gpa: jax.Array
    mode: jax.Array  # -1/+1 slip, 0 stick (2: not yet decided, at the cycle start)
    phase: jax.Array  # INIT, SCAN, EXT, REFINE, STICK
    s_tau: jax.Array  # segment start: time, state, homogeneous departures, sin/cos Ωτ_i, vp'(τ_i), vp''(τ_i)
    s_v: jax.Array
    s_u: jax.Array
    s_ud: jax.Array
    s_sn: jax.Array
    s_cs: jax.Array
    s_vp1: jax.Array
    s_vp2: jax.Array
    s_m4: jax.Array  # bound of |v^(5)| on the segment (Hermite error margin)
    s_nz: jax.Array  # round-off level of v' on the segment (its terms cancel near resonance)
    s_ev: jax.Array  # the segment began at a velocity zero of this cycle (a stick phase entered: a stop)
    e_t: jax.Array  # next evaluation time and the transcendental parts there (computed by :func:`prepare`):
    e_sn: jax.Array  # sin Ωt, cos Ωt, e^{-ξΔ}C(Δ), e^{-ξΔ}S(Δ), Δ = t - τ_i
    e_cs: jax.Array
    e_ec: jax.Array
    e_es: jax.Array
    e_asf: jax.Array  # arcsin((β + v_i)/R_f), arcsin((v_i - β)/R_b): the stick end of a stick segment
    e_asb: jax.Array
    J: jax.Array  # (3, 2): d(τ_i, v_i, v'_i)/d(v0, v'0) of the segment start w.r.t. the cycle's initial state
    b: jax.Array  # the grid step in progress: end point, its state and closed-form parts
    vb: jax.Array
    vdb: jax.Array
    gpb: jax.Array
    b_ec: jax.Array
    b_es: jax.Array
    b_sn: jax.Array
    b_cs: jax.Array
    c2: jax.Array  # second extremum candidate of the step; kinds (0 none, _DIP, _PEAK); the one being refined
    k1: jax.Array
    k2: jax.Array
    cur: jax.Array
    ne: jax.Array
    lp: jax.Array  # last point of the step known to have g > 0, and g there
    glp: jax.Array
    ra: jax.Array  # root bracket (the iterate is e_t)
    rb: jax.Array
    rn: jax.Array
    stops: jax.Array  # statistics of the cycle
    vmax: jax.Array
    vmin: jax.Array
    vdmax: jax.Array
    t_vd: jax.Array  # time, state and |v'| at the largest |v'| evaluated in slip (a section for shooting)
    v_vd: jax.Array
    vd_vd: jax.Array
    vd_sec: jax.Array
    wf: jax.Array  # friction work ∮ βn|dv|
    wl: jax.Array  # work of the load ∮ sin(Ωτ) dv
    t_end: jax.Array
    peaks: jax.Array  # refine the maxima of |v'| (for the reported max velocity)
    nseg: jax.Array  # segments started in this cycle
    done: jax.Array
    shake: jax.Array  # stuck for good
    x1: jax.Array  # (2,) state at t_end and its Jacobian (2, 2) w.r.t. the initial state
    dx1: jax.Array


def start_cycle(tau0, v0, vd0, t_end, peaks, stuck=None) -> Cycle:
    """A cycle from state (v0, v0') at τ0 up to t_end (phase INIT: the first :func:`advance` sets the mode).

    ``stuck`` (bool): the mass is stuck at τ0 (v0' = 0); default: decided from the force if v0' = 0. ``peaks``:
    refine the maxima of |v'| in this cycle. Call :func:`prepare` before the first :func:`advance`.
    """
    f = jnp.float64
    z = jnp.zeros((), f)
    i0 = jnp.zeros((), jnp.int32)
    tau0, v0, vd0, t_end = (jnp.asarray(x, f) for x in (tau0, v0, vd0, t_end))
    if stuck is None:
        stuck = jnp.zeros((), bool)
    J0 = jnp.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    fa = jnp.zeros((), bool)
    return Cycle(
        tau=tau0, v=v0, vd=vd0, gpa=z, mode=jnp.where(stuck, 0, 2).astype(jnp.int32), phase=jnp.int32(INIT),
        s_tau=tau0, s_v=v0, s_u=z, s_ud=z, s_sn=z, s_cs=z, s_vp1=z, s_vp2=z, s_m4=z, s_nz=z, s_ev=fa,
        e_t=tau0, e_sn=z, e_cs=z, e_ec=z, e_es=z, e_asf=z, e_asb=z,
        J=J0, b=z, vb=z, vdb=z, gpb=z, b_ec=z, b_es=z, b_sn=z, b_cs=z, c2=z, k1=i0, k2=i0,
        cur=i0, ne=i0, lp=z, glp=z, ra=z, rb=z, rn=i0, stops=i0, vmax=v0, vmin=v0, vdmax=jnp.abs(vd0),
        t_vd=tau0, v_vd=v0, vd_vd=vd0, vd_sec=jnp.abs(vd0), wf=z, wl=z, t_end=t_end, peaks=jnp.asarray(peaks, bool),
        nseg=i0, done=fa, shake=fa, x1=jnp.zeros(2, f), dx1=jnp.zeros((2, 2), f),
    )


def prepare(c: Consts, st: Cycle, regime: str = "general") -> Cycle:
    """The transcendental parts of the next :func:`advance` (at ``st.e_t``, and the current stick's end).

    Kept apart so that each is computed once per iteration: inside one large elementwise body XLA would
    otherwise recompute them in every consumer.
    """
    p = c.p
    ec, es = _hom(p.xi, st.e_t - st.s_tau, regime)
    th = p.omega * st.e_t
    asf = jnp.arcsin(jnp.clip((p.beta + st.s_v) / c.rf, -1.0, 1.0))
    asb = jnp.arcsin(jnp.clip((st.s_v - p.beta) / c.rb, -1.0, 1.0))
    return st._replace(e_sn=jnp.sin(th), e_cs=jnp.cos(th), e_ec=ec, e_es=es, e_asf=asf, e_asb=asb)


def _phi1(z, ez):
    """(e^z - 1)/z for complex z given e^z, accurate near 0 (series below |z| = 0.1, truncation < 3e-14)."""
    small = jnp.abs(z) < 0.1
    zs = jnp.where(small, z, 0.0)
    acc = jnp.ones_like(z)
    for k in range(7, 0, -1):
        acc = 1.0 + acc * zs / (k + 1)
    zb = jnp.where(small, 1.0, z)
    return jnp.where(small, acc, (ez - 1.0) / zb)


def _segment_integrals(c: Consts, sf, s_sn, s_cs, u0, ud0, dt, sn, cs, ec, es):
    """(∫ sin(Ωτ+δ) v' dτ, ∫ sin(Ωτ) v' dτ) over a slip segment of length dt from τ_i (sin/cos Ωτ at both ends).

    v' = Re[c_p e^{iΩτ}] + h'(t), c_p = Ω(a + ib), h' = e^{-ξt}[u0' C - (u0 + ξu0') S] = Σ± k± e^{λ± t}:
    each product with sin(Ωτ + φ) = Im e^{i(Ωτ+φ)} integrates to complex exponentials, whose values at the
    segment end follow from those already known there (e^{λ±Δ} = e^{-ξΔ}(C ± √(ξ²-1) S)).
    """
    p = c.p
    a, b = _coef(c, sf)
    cp = p.omega * (a + 1j * b)
    zi, ze = s_cs + 1j * s_sn, cs + 1j * sn
    iw = 1j * p.omega
    # particular part: ½ Im[e^{iφ} (c_p (z_e² - z_i²)/(2iΩ) + conj(c_p) dt)]
    part = cp * (ze * ze - zi * zi) / (2.0 * iw) + jnp.conj(cp) * dt
    # homogeneous part: Im[e^{iφ} z_i K], K = ∫_0^dt e^{iΩt} h'(t) dt
    eiw = ze * jnp.conj(zi)  # e^{iΩΔ}
    mp, mm = (iw + c.lam_p) * dt, (iw + c.lam_m) * dt
    Ep = dt * _phi1(mp, eiw * (ec + c.disc * es))
    Em = dt * _phi1(mm, eiw * (ec - c.disc * es))
    K = ud0 * 0.5 * (Ep + Em) - (u0 + p.xi * ud0) * (Ep - Em) / (2.0 * c.disc)
    tot = 0.5 * part + zi * K
    ed = c.cd + 1j * c.sd
    return jnp.imag(ed * tot), jnp.imag(tot)


def _state(c: Consts, sf, slip, s_v, u0, ud0, ec, es, sn, cs):
    """v, v', v'', v''', vp, vp' of the current segment from the transcendental parts at the evaluation time."""
    p = c.p
    a, b = _coef(c, sf)
    vp = a * sn + b * cs - sf * p.beta
    vpd = p.omega * (a * cs - b * sn)
    u = ec * u0 + es * (ud0 + p.xi * u0)
    ud = ec * ud0 - es * (u0 + p.xi * ud0)
    v = jnp.where(slip, vp + u, s_v)
    vd = jnp.where(slip, vpd + ud, 0.0)
    sin_d = sn * c.cd + cs * c.sd
    cos_d = cs * c.cd - sn * c.sd
    f = sn - sf * p.beta * (1.0 + p.eta * sin_d)
    df = p.omega * (cs - sf * p.beta * p.eta * cos_d)
    vdd = f - 2.0 * p.xi * vd - v
    vddd = df - 2.0 * p.xi * vdd - vd
    return v, vd, vdd, vddd, vp, vpd


def _partials(c: Consts, ec, es, s_vp1, s_vp2, u, ud):
    """∂(v, v')(τ)/∂(τ_i, v_i, v'_i) of a slip segment, as (3,) each (u, ud: the homogeneous part at τ)."""
    xi = c.p.xi
    dv = (-(ec + xi * es) * s_vp1 - es * s_vp2 - ud, ec + xi * es, es)
    dvd = (es * s_vp1 - (ec - xi * es) * s_vp2 + u + 2.0 * xi * ud, -es, ec - xi * es)
    return dv, dvd


def _times_J(d, J):
    return d[0] * J[0] + d[1] * J[1] + d[2] * J[2]


def _cubic_candidates(ga, gpa, gb, gpb, hh):
    """Interior critical points of the cubic Hermite interpolant of g on [0, hh] (ends g, g'), in order:
    for each, (inside, x ∈ (0, 1), H(x), is a minimum)."""
    A2 = 6.0 * ga + 3.0 * hh * gpa - 6.0 * gb + 3.0 * hh * gpb
    A1 = -6.0 * ga - 4.0 * hh * gpa + 6.0 * gb - 2.0 * hh * gpb
    A0 = hh * gpa
    disc = A1 * A1 - 4.0 * A2 * A0
    sq = jnp.sqrt(jnp.maximum(disc, 0.0))
    quad = jnp.abs(A2) > 1e-12 * (jnp.abs(A1) + jnp.abs(A0) + 1e-300)
    A2s = jnp.where(quad, A2, 1.0)
    qq = -0.5 * (A1 + jnp.where(A1 >= 0, sq, -sq))  # numerically stable quadratic roots
    qs = jnp.where(qq == 0, 1e-300, qq)
    r1 = jnp.where(quad, qq / A2s, -A0 / jnp.where(A1 == 0, 1e-300, A1))
    r2 = jnp.where(quad, A0 / qs, jnp.inf)
    real = disc >= 0

    def H(x):
        x2, x3 = x * x, x * x * x
        return (ga * (2 * x3 - 3 * x2 + 1) + hh * gpa * (x3 - 2 * x2 + x) + gb * (-2 * x3 + 3 * x2)
                + hh * gpb * (x3 - x2))

    out = []
    for r in (jnp.minimum(r1, r2), jnp.maximum(r1, r2)):
        inside = real & (r > 0.0) & (r < 1.0)
        rr = jnp.where(inside, jnp.clip(r, 1e-6, 1.0 - 1e-6), 0.5)
        out += [inside, rr, H(rr), (2.0 * A2 * rr + A1) > 0]
    return out


def keep(c: Consts, *xs):
    """The values unchanged, but materialised once: XLA's CPU fusion would otherwise recompute a shared cheap
    subexpression inside each of its (here: dozens of) consumers, and a division by an opaque 1.0 is an
    'expensive' op it does not duplicate."""
    out = []
    for x in xs:
        if x.dtype == jnp.float64:
            out.append(x / c.one)
        else:
            out.append((x.astype(jnp.float64) / c.one).astype(x.dtype))
    return tuple(out)


def _sel(*pairs, default):
    out = default
    for cond, val in reversed(pairs):
        out = jnp.where(cond, val, out)
    return out


def advance(c: Consts, st: Cycle) -> Cycle:
    """One iteration of the event stepping of the cycle ``st`` (a no-op once ``st.done``); see the module text.

    Arithmetic only: the closed form's transcendental parts at the evaluation time come from :func:`prepare`,
    which must follow every call (``prepare(c, advance(c, st))``). Every phase's update is computed and the one
    of ``st.phase`` selected; the stages (each returns a namespace of named values) are the evaluation at
    ``st.e_t``, the grid step's cubic check (SCAN), a Newton step on an extremum (EXT), on a root (REFINE), the
    stick's end in closed form (STICK), the mode at a zero of v', the segment's end (tangent and work
    integrals), the next segment's start, and the assembly of the next state.
    """
    e = _evaluation(c, st)
    s = _scan_step(c, st, e)
    x = _extremum_step(c, st, e, s)
    r = _refine_step(c, st, e, s, x)
    k = _stick_end(c, st, e)
    z = _velocity_zero(c, st, e)
    g = _segment_end(c, st, e, s, x, r)
    n = _next_segment(c, st, e, r, k, z, g)
    return _assemble(c, st, e, s, x, r, k, z, g, n)


def _evaluation(c: Consts, st: Cycle) -> SimpleNamespace:
    """The phase masks and the state (v, v', v'', v''') at the evaluation time ``st.e_t``; g = s v' and its
    derivatives (s: the slip direction)."""
    p = c.p
    sf = jnp.where(st.mode == 2, 0, st.mode).astype(jnp.float64)
    slip = (st.mode == 1) | (st.mode == -1)
    live = ~st.done  # a finished cycle stays as it is (every update below is conditional on a phase)
    in_init, in_scan, in_ext = (st.phase == INIT) & live, (st.phase == SCAN) & live, (st.phase == EXT) & live
    in_ref, in_stick = (st.phase == REFINE) & live, (st.phase == STICK) & live
    sn, cs, ec, es = st.e_sn, st.e_cs, st.e_ec, st.e_es
    v, vd, vdd, vddd = keep(c, *_state(c, sf, slip & ~in_init, st.s_v, st.s_u, st.s_ud, ec, es, sn, cs)[:4])
    g, gp, gpp = sf * vd, sf * vdd, sf * vddd
    scale = 1.0 + jnp.abs(st.v) + p.beta
    tiny = 1e-14 * scale
    lsin_d = sn * c.cd + cs * c.sd  # sin(Ωt + δ) at t_ev
    return SimpleNamespace(
        sf=sf, slip=slip, in_init=in_init, in_scan=in_scan, in_ext=in_ext, in_ref=in_ref, in_stick=in_stick,
        a=st.tau, t_ev=st.e_t, sn=sn, cs=cs, ec=ec, es=es, v=v, vd=vd, vdd=vdd, g=g, gp=gp, gpp=gpp, tiny=tiny,
        lsin_d=lsin_d)


def _scan_step(c: Consts, st: Cycle, e) -> SimpleNamespace:
    """SCAN: the cubic check of the step [a, b = t_ev] (its candidates c1, c2 of kinds k1, k2 to refine), and the
    step's end data, from this evaluation (SCAN) or stored (EXT): B = (b, v, v', g')."""
    a, hh = e.a, e.t_ev - e.a
    margin = 1.5 * st.s_m4 * hh**4 / 384.0 + e.tiny
    in1, x1c, H1, min1, in2, x2c, H2, min2 = _cubic_candidates(e.sf * st.vd, st.gpa, e.g, e.gp, hh)
    peak_lim = st.vdmax - 2.0 * margin

    def kind(inside, H, is_min):
        dip = inside & is_min & (H < margin)
        peak = inside & ~is_min & st.peaks & (H > peak_lim)
        return jnp.where(dip, _DIP, jnp.where(peak, _PEAK, 0)).astype(jnp.int32)

    k1s, k2s = kind(in1, H1, min1), kind(in2, H2, min2)
    c1s = jnp.where(k1s > 0, a + x1c * hh, a + x2c * hh)  # the first candidate to refine
    kk1 = jnp.where(k1s > 0, k1s, k2s)
    c2s = a + x2c * hh
    kk2 = jnp.where(k1s > 0, k2s, 0)
    has_cand = e.in_scan & (kk1 > 0)
    c1s, kk1, c2s, kk2, has_cand = keep(c, c1s, kk1, c2s, kk2, has_cand)
    Bb = jnp.where(e.in_scan, e.t_ev, st.b)
    Bv = jnp.where(e.in_scan, e.v, st.vb)
    Bvd = jnp.where(e.in_scan, e.vd, st.vdb)
    Bgp = jnp.where(e.in_scan, e.gp, st.gpb)
    return SimpleNamespace(c1s=c1s, kk1=kk1, c2s=c2s, kk2=kk2, has_cand=has_cand, Bb=Bb, Bv=Bv, Bvd=Bvd, Bgp=Bgp,
                           gB=e.sf * Bvd)


def _extremum_step(c: Consts, st: Cycle, e, s) -> SimpleNamespace:
    """EXT: a Newton step on v'' = 0 at a candidate; the step's finish (a root in it, or accepted)."""
    g, gp, gpp, t_ev, a = e.g, e.gp, e.gpp, e.t_ev, e.a
    in_ext, in_scan = e.in_ext, e.in_scan
    ext_neg = in_ext & (g <= -st.s_nz)  # a zero of v' before this point: bracket [lp, t_ev]
    x_lo = a + 1e-6 * (st.b - a)  # off the step's start: there v'' = 0 after a stick, Newton would return to it
    xe_new = jnp.where(gpp == 0, t_ev, jnp.clip(t_ev - gp / jnp.where(gpp == 0, 1.0, gpp), x_lo, st.b))
    ne_new = st.ne + 1
    # Newton heading back to the step's start: the nearest zero of v'' is the start itself (g rises from it)
    at_start = xe_new <= x_lo
    ext_cand_done = in_ext & ~ext_neg & ((ne_new >= _N_EXT) | (at_start & (g > 0)))
    upd_lp = in_ext & (g > 0) & (t_ev > st.lp)
    lp_ext = jnp.where(upd_lp, t_ev, st.lp)
    glp_ext = jnp.where(upd_lp, g, st.glp)
    next_cand = ext_cand_done & (st.cur == 1) & (st.k2 > 0)
    step_finish = (in_scan & ~s.has_cand) | (ext_cand_done & ~next_cand)
    lp_fin = jnp.where(in_scan, a, lp_ext)
    glp_fin = jnp.where(in_scan, e.sf * st.vd, glp_ext)
    root_step = step_finish & (s.gB <= 0)
    accept = step_finish & ~root_step
    root_step, accept, next_cand, ext_neg = keep(c, root_step, accept, next_cand, ext_neg)
    return SimpleNamespace(ext_neg=ext_neg, xe_new=xe_new, ne_new=ne_new, lp_ext=lp_ext, glp_ext=glp_ext,
                           next_cand=next_cand, lp_fin=lp_fin, glp_fin=glp_fin, root_step=root_step, accept=accept)


def _refine_step(c: Consts, st: Cycle, e, s, x) -> SimpleNamespace:
    """REFINE: a safeguarded Newton step on v' = 0 in the bracket [ra, rb] (``event``: converged), or a new
    bracket [lo, hi] with its first iterate ``rx0`` (the secant, kept strictly inside)."""
    g, gp, t_ev, in_ref = e.g, e.gp, e.t_ev, e.in_ref
    pos = g > 0
    ra = jnp.where(in_ref & pos, t_ev, st.ra)
    rb = jnp.where(in_ref & ~pos, t_ev, st.rb)
    xn = t_ev - g / jnp.where(gp == 0, 1.0, gp)
    bad = (gp == 0) | ~(xn > ra) | ~(xn < rb) | (st.rn > 40)
    xn = jnp.where(bad, 0.5 * (ra + rb), xn)
    tol_t = 1e-14 * jnp.maximum(1.0, jnp.abs(t_ev))
    event = in_ref & ((jnp.abs(xn - t_ev) <= tol_t) | (jnp.abs(g) <= st.s_nz) | (rb - ra <= tol_t)
                      | (st.rn > 100))
    event, xn = keep(c, event, xn)
    new_br = x.root_step | x.ext_neg
    lo = jnp.where(x.ext_neg, st.lp, x.lp_fin)
    glo = jnp.where(x.ext_neg, st.glp, x.glp_fin)
    hi = jnp.where(x.ext_neg, t_ev, s.Bb)
    ghi = jnp.where(x.ext_neg, g, s.gB)
    den = glo - ghi
    sec = lo + (hi - lo) * glo / jnp.where(den == 0, 1.0, den)
    rx0 = jnp.where((den != 0) & (sec > lo) & (sec < hi), sec, 0.5 * (lo + hi))
    return SimpleNamespace(ra=ra, rb=rb, xn=xn, event=event, new_br=new_br, lo=lo, hi=hi, rx0=rx0)


def _stick_end(c: Consts, st: Cycle, e) -> SimpleNamespace:
    """STICK: the stick's end ``te`` in closed form (appendix B), its mode ``me``, dτ_e/dv_s and sin, cos of θ
    there; whether the mass slips again before the cycle's end, and whether this stick is a stop."""
    p = c.p
    in_stick = e.in_stick
    two_pi = 2.0 * jnp.pi
    th_r = p.omega * st.s_tau
    cf = (p.beta + st.s_v) / c.rf
    cb = (st.s_v - p.beta) / c.rb
    okf, okb = jnp.abs(cf) <= 1.0, jnp.abs(cb) <= 1.0
    base_f = c.af + st.e_asf
    th_f = jnp.where(okf, base_f + two_pi * jnp.ceil((th_r - base_f) / two_pi), jnp.inf)
    base_b = jnp.pi - st.e_asb - c.ab
    th_b = jnp.where(okb, base_b + two_pi * jnp.ceil((th_r - base_b) / two_pi), jnp.inf)
    fwd = th_f <= th_b
    te = jnp.minimum(th_f, th_b) / p.omega
    me = jnp.where(fwd, 1, -1).astype(jnp.int32)
    rcf = jnp.sqrt(jnp.maximum(1.0 - cf * cf, 0.0))  # cos of the arcsines
    rcb = jnp.sqrt(jnp.maximum(1.0 - cb * cb, 0.0))
    # dθ_end/dv_s = ±1/√(R² - (v ± β)²): infinite at a grazing stick end (a nonsmooth point of the flow)
    dts = jnp.where(fwd, 1.0 / (c.rf * jnp.maximum(rcf, 1e-300)), -1.0 / (c.rb * jnp.maximum(rcb, 1e-300))) / p.omega
    saf, caf, sab, cab = jnp.sin(c.af), jnp.cos(c.af), jnp.sin(c.ab), jnp.cos(c.ab)
    sn_te = jnp.where(fwd, saf * rcf + caf * cf, cb * cab + rcb * sab)  # sin, cos of θ at the stick end
    cs_te = jnp.where(fwd, caf * rcf - saf * cf, cb * sab - rcb * cab)
    te, me, dts, sn_te, cs_te = keep(c, te, me, dts, sn_te, cs_te)
    stick_slip = in_stick & (te < st.t_end)
    stick_at_end = in_stick & ~stick_slip
    stop_new = in_stick & st.s_ev & (te - st.s_tau > STOP_MIN_FRACTION * c.T)
    shake = in_stick & ~jnp.isfinite(te)
    return SimpleNamespace(te=te, me=me, dts=dts, sn_te=sn_te, cs_te=cs_te, stick_slip=stick_slip,
                           stick_at_end=stick_at_end, stop_new=stop_new, shake=shake)


def _velocity_zero(c: Consts, st: Cycle, e) -> SimpleNamespace:
    """At a zero of v' (``ve`` = v): the mode after it, reversal (±1) or stick (0); the first mode of a cycle."""
    p = c.p
    ve = e.v
    Le = p.beta * (1.0 + p.eta * e.lsin_d)
    m_zero = jnp.where(e.sn - ve > Le, 1, jnp.where(e.sn - ve < -Le, -1, 0))
    init_mode = jnp.where(st.mode == 0, 0, jnp.where(st.vd > 0, 1, jnp.where(st.vd < 0, -1, m_zero)))
    return SimpleNamespace(ve=ve, m_zero=m_zero, init_mode=init_mode)


def _segment_end(c: Consts, st: Cycle, e, s, x, r) -> SimpleNamespace:
    """A slip segment's end (an event, or an accepted step reaching the cycle's end): the derivatives (dV, dVD) of
    (v, v') there with respect to the cycle's start state, the friction and load work integrals, and the Jacobian
    of the event state (τ_e by the implicit-function theorem)."""
    p = c.p
    in_ref, in_scan = e.in_ref, e.in_scan
    seg_end = r.event | (x.accept & (s.Bb >= st.t_end))
    E_ec = jnp.where(in_ref, e.ec, st.b_ec)
    E_es = jnp.where(in_ref, e.es, st.b_es)
    E_sn = jnp.where(in_ref, e.sn, st.b_sn)
    E_cs = jnp.where(in_ref, e.cs, st.b_cs)
    E_ec, E_es, E_sn, E_cs = (jnp.where(in_scan, x, y)
                              for x, y in ((e.ec, E_ec), (e.es, E_es), (e.sn, E_sn), (e.cs, E_cs)))
    E_ec, E_es, E_sn, E_cs = keep(c, E_ec, E_es, E_sn, E_cs)
    E_t = jnp.where(in_ref, e.t_ev, s.Bb)
    E_v = jnp.where(in_ref, e.v, s.Bv)
    E_vd = jnp.where(in_ref, e.vd, s.Bvd)
    aa, bb = _coef(c, e.sf)
    E_vp = aa * E_sn + bb * E_cs - e.sf * p.beta
    E_vpd = p.omega * (aa * E_cs - bb * E_sn)
    dvq, dvdq = _partials(c, E_ec, E_es, st.s_vp1, st.s_vp2, E_v - E_vp, E_vd - E_vpd)
    dV, dVD = keep(c, _times_J(dvq, st.J), _times_J(dvdq, st.J))  # (2,) each
    i_d, i_0 = _segment_integrals(c, e.sf, st.s_sn, st.s_cs, st.s_u, st.s_ud, E_t - st.s_tau, E_sn, E_cs, E_ec,
                                  E_es)
    add_w = seg_end & e.slip
    wf = st.wf + jnp.where(add_w, e.sf * p.beta * ((E_v - st.s_v) + p.eta * i_d), 0.0)
    wl = st.wl + jnp.where(add_w, i_0, 0.0)
    dte = -dVD / jnp.where(e.vdd == 0, 1e-300, e.vdd)  # implicit-function derivative of τ_e: v'(τ_e; q) = 0
    J_event = jnp.stack([dte, dV + e.vd * dte, jnp.zeros(2, jnp.float64)])
    return SimpleNamespace(dV=dV, dVD=dVD, wf=wf, wl=wl, J_event=J_event)


def _next_segment(c: Consts, st: Cycle, e, r, k, z, g) -> SimpleNamespace:
    """The segment that starts at a cycle's start (INIT), at an event or at a stick's end: its start (t, v, v'),
    mode, the sin, cos of θ and the departure (u, u') from the particular solution there, the bound ``m4`` of
    v's fifth derivative on it, its noise level ``nz``, g' at its start and the Jacobian of its start state."""
    p = c.p
    f64 = jnp.float64
    in_init, event, stick_slip = e.in_init, r.event, k.stick_slip
    new_seg = in_init | event | stick_slip
    n_t = _sel((in_init, e.a), (event, e.t_ev), default=k.te)
    n_v = _sel((in_init, st.v), (event, z.ve), default=st.s_v)
    n_mode = _sel((in_init, z.init_mode), (event, z.m_zero), default=k.me).astype(jnp.int32)
    new_seg, n_t, n_v, n_mode = keep(c, new_seg, n_t, n_v, n_mode)
    n_vd = jnp.where(in_init & (n_mode != 0), st.vd, 0.0)
    n_sn = jnp.where(stick_slip, k.sn_te, e.sn)
    n_cs = jnp.where(stick_slip, k.cs_te, e.cs)
    nsf = n_mode.astype(f64)
    na, nb = _coef(c, nsf)
    n_vp = na * n_sn + nb * n_cs - nsf * p.beta
    n_vp1 = p.omega * (na * n_cs - nb * n_sn)
    n_vp2 = -p.omega**2 * (na * n_sn + nb * n_cs)
    n_u, n_ud = n_v - n_vp, n_vd - n_vp1
    n_sn, n_cs, n_vp1, n_vp2, n_u, n_ud = keep(c, n_sn, n_cs, n_vp1, n_vp2, n_u, n_ud)
    # bound of the fifth derivative of v on the segment: particular Ω⁵|(a, b)| + Σ|k±||λ±|⁵
    cpl = (n_ud - c.lam_m * n_u) / (c.lam_p - c.lam_m)
    cmi = (c.lam_p * n_u - n_ud) / (c.lam_p - c.lam_m)
    n_m4 = p.omega**5 * jnp.hypot(na, nb) + jnp.abs(cpl) * c.l5p + jnp.abs(cmi) * c.l5m
    n_nz = 1e-14 * (1.0 + (1.0 + p.omega) * jnp.hypot(na, nb) + jnp.abs(n_u) + jnp.abs(n_ud))
    n_lsd = n_sn * c.cd + n_cs * c.sd
    n_gpa = nsf * (n_sn - nsf * p.beta * (1.0 + p.eta * n_lsd) - 2.0 * p.xi * n_vd - n_v)
    J_init = jnp.where(n_mode == 0, jnp.array([[0.0, 0.0], [1.0, 0.0], [0.0, 0.0]]), st.J)
    J_stick = jnp.stack([k.dts * st.J[1], st.J[1], jnp.zeros(2, f64)])
    J_new = _sel((in_init, J_init), (event, g.J_event), default=J_stick)
    return SimpleNamespace(new_seg=new_seg, t=n_t, v=n_v, vd=n_vd, mode=n_mode, sn=n_sn, cs=n_cs, vp1=n_vp1,
                           vp2=n_vp2, u=n_u, ud=n_ud, m4=n_m4, nz=n_nz, gpa=n_gpa, J=J_new)


def _assemble(c: Consts, st: Cycle, e, s, x, r, k, z, g, n) -> Cycle:
    """The next cycle state: the phase that follows, the next evaluation time, each field from the stage that
    updates it (else kept), the running extrema and section candidate, and the cycle's end state and Jacobian."""
    f64 = jnp.float64
    in_scan, in_ext, in_ref, t_ev, a = e.in_scan, e.in_ext, e.in_ref, e.t_ev, e.a
    accept, next_cand, new_br, event, new_seg = x.accept, x.next_cand, r.new_br, r.event, n.new_seg
    Bb, Bv, Bvd = s.Bb, s.Bv, s.Bvd
    # cycle end: the state and its Jacobian
    end_slip = accept & (Bb >= st.t_end)
    cyc_end = end_slip | k.stick_at_end
    x1 = jnp.where(end_slip, jnp.stack([Bv, Bvd]), jnp.stack([st.s_v, 0.0]))
    dx1 = jnp.where(end_slip, jnp.stack([g.dV, g.dVD]), jnp.stack([st.J[1], jnp.zeros(2, f64)]))

    acc_vd = jnp.abs(Bvd)
    # section candidate: any evaluated slip point before the segment's end (accepted step end, extremum, root
    # iterate on the slipping side)
    c_ok = (accept & (s.gB > 0)) | ((in_ext | in_ref) & (e.g > 0))
    c_t = jnp.where(accept, Bb, t_ev)
    c_v = jnp.where(accept, Bv, e.v)
    c_vd = jnp.where(accept, Bvd, e.vd)
    better = c_ok & (jnp.abs(c_vd) > st.vd_sec)
    vdmax = jnp.maximum(st.vdmax, jnp.where(accept, acc_vd, 0.0))
    vdmax = jnp.where(in_ext & (e.g > 0), jnp.maximum(vdmax, jnp.abs(e.vd)), vdmax)
    phase = _sel(
        (new_seg, jnp.where(n.mode == 0, STICK, SCAN)),
        (s.has_cand | next_cand, EXT),
        (new_br, REFINE),
        (accept, SCAN),
        default=st.phase,
    ).astype(jnp.int32)
    tau = _sel((new_seg, n.t), (accept, Bb), (k.stick_at_end, st.t_end), default=a)
    s_tau = jnp.where(new_seg, n.t, st.s_tau)
    xe_next = _sel((s.has_cand, s.c1s), (next_cand, st.c2), default=x.xe_new)
    rx_next = jnp.where(new_br, r.rx0, r.xn)
    e_t = _sel((phase == SCAN, jnp.minimum(tau + c.h, st.t_end)), (phase == EXT, xe_next), (phase == REFINE, rx_next),
               default=s_tau)
    ve = z.ve
    return st._replace(
        tau=tau,
        v=_sel((new_seg, n.v), (accept, Bv), default=st.v),
        vd=_sel((new_seg, n.vd), (accept, Bvd), default=st.vd),
        gpa=_sel((new_seg, n.gpa), (accept, s.Bgp), default=st.gpa),
        mode=jnp.where(new_seg, n.mode, st.mode),
        phase=phase,
        s_tau=s_tau, s_v=jnp.where(new_seg, n.v, st.s_v),
        s_u=jnp.where(new_seg, n.u, st.s_u), s_ud=jnp.where(new_seg, n.ud, st.s_ud),
        s_sn=jnp.where(new_seg, n.sn, st.s_sn), s_cs=jnp.where(new_seg, n.cs, st.s_cs),
        s_vp1=jnp.where(new_seg, n.vp1, st.s_vp1), s_vp2=jnp.where(new_seg, n.vp2, st.s_vp2),
        s_m4=jnp.where(new_seg, n.m4, st.s_m4), s_nz=jnp.where(new_seg, n.nz, st.s_nz),
        s_ev=jnp.where(new_seg, event, st.s_ev),
        e_t=e_t,
        J=jnp.where(new_seg, n.J, st.J),
        b=jnp.where(in_scan, t_ev, st.b), vb=jnp.where(in_scan, e.v, st.vb), vdb=jnp.where(in_scan, e.vd, st.vdb),
        gpb=jnp.where(in_scan, e.gp, st.gpb), b_ec=jnp.where(in_scan, e.ec, st.b_ec),
        b_es=jnp.where(in_scan, e.es, st.b_es), b_sn=jnp.where(in_scan, e.sn, st.b_sn),
        b_cs=jnp.where(in_scan, e.cs, st.b_cs),
        c2=jnp.where(in_scan, s.c2s, st.c2),
        k1=jnp.where(in_scan, s.kk1, st.k1), k2=jnp.where(in_scan, s.kk2, st.k2),
        cur=_sel((in_scan, 1), (next_cand, 2), default=st.cur).astype(jnp.int32),
        ne=_sel((in_scan | next_cand, 0), (in_ext, x.ne_new), default=st.ne).astype(jnp.int32),
        lp=_sel((in_scan, a), (in_ext, x.lp_ext), default=st.lp),
        glp=_sel((in_scan, e.sf * st.vd), (in_ext, x.glp_ext), default=st.glp),
        ra=_sel((new_br, r.lo), (in_ref, r.ra), default=st.ra),
        rb=_sel((new_br, r.hi), (in_ref, r.rb), default=st.rb),
        rn=_sel((new_br, 0), (in_ref, st.rn + 1), default=st.rn).astype(jnp.int32),
        stops=st.stops + k.stop_new.astype(jnp.int32),
        vmax=jnp.maximum(st.vmax, _sel((event, ve), (accept, Bv), default=st.vmax)),
        vmin=jnp.minimum(st.vmin, _sel((event, ve), (accept, Bv), default=st.vmin)),
        vdmax=vdmax,
        t_vd=jnp.where(better, c_t, st.t_vd), v_vd=jnp.where(better, c_v, st.v_vd),
        vd_vd=jnp.where(better, c_vd, st.vd_vd), vd_sec=jnp.where(better, jnp.abs(c_vd), st.vd_sec),
        wf=g.wf, wl=g.wl,
        nseg=st.nseg + new_seg.astype(jnp.int32),
        done=st.done | cyc_end,
        shake=st.shake | k.shake,
        x1=jnp.where(cyc_end, x1, st.x1), dx1=jnp.where(cyc_end, dx1, st.dx1),
    )


# ----------------------------------------------------------------------------------------------- the march


class ExactResult(NamedTuple):
    """Steady-state cycle of :func:`simulate` (one trajectory; leading batch axes under vmap)."""

    max_displacement: jax.Array  # max |v| over the last cycle (Q1/k)
    v_max: jax.Array  # max v over the last cycle
    v_min: jax.Array  # min v over the last cycle
    max_velocity_tau: jax.Array  # max |dv/dτ| (ω_n Q1/k)
    dissipation: jax.Array  # ∮ βn|dv| over the last cycle (Q1²/k)
    work_load: jax.Array  # ∮ sin(Ωτ) dv over the last cycle (Q1²/k)
    stops: jax.Array  # stick phases entered in the last cycle
    cycles: jax.Array  # forcing cycles simulated
    status: jax.Array  # STATUS_*
    iterations: jax.Array
    buf_tau: jax.Array  # segment ring buffer: start time,
    buf_v: jax.Array  # start displacement,
    buf_vd: jax.Array  # start velocity,
    buf_mode: jax.Array  # -1/+1 slip, 0 stick
    buf_count: jax.Array  # segments pushed so far
    last_cycle_first: jax.Array  # index (unwrapped) of the first segment starting in the last complete cycle
    last_cycle_t0: jax.Array  # start time of the last complete cycle


def _push(buf, nbuf, tau, v, vd, mode, do):
    K = buf[0].shape[0]
    i = nbuf % K
    new = tuple(b.at[i].set(jnp.where(do, x, b[i])) for b, x in zip(buf, (tau, v, vd, mode)))
    return new, nbuf + do.astype(nbuf.dtype)


def simulate(
    p: Params, *, n_per: int = 8, max_cycles: int = 400, min_cycles: int = 4, tol: float = 1e-4, n_buf: int = 256,
    max_iter: int = 400_000, regime: str = "general",
) -> ExactResult:
    """Event-driven exact march from rest (v = v' = 0 at τ = 0) to the thesis's steady-state criterion (scalar ``p``).

    Jittable and vmappable (use :func:`simulate_batch` for arrays). Static: ``n_per`` grid steps per shortest period
    (bracketing only: results are exact to round-off), ``max_cycles``, ``min_cycles``, ``tol`` (relative change of
    the dissipation per cycle accepted over each of the last 2 cycles), ``n_buf`` (segment ring buffer for
    :func:`trajectory`; 0: none), ``regime`` (damping regime, see :func:`damping_regime`).
    """
    if regime not in REGIMES:
        raise ValueError(f"regime: must be one of {REGIMES}, got {regime!r}")
    c = consts(p, n_per)
    f64 = jnp.float64
    z = jnp.zeros((), f64)
    i0 = jnp.zeros((), jnp.int32)
    nb = max(int(n_buf), 1)
    buf0 = (jnp.zeros(nb, f64), jnp.zeros(nb, f64), jnp.zeros(nb, f64), jnp.zeros(nb, jnp.int32))

    class S(NamedTuple):
        cyc: Cycle
        it: jax.Array
        k: jax.Array
        w1: jax.Array
        w2: jax.Array
        st1: jax.Array
        res: tuple
        stop: jax.Array
        buf: tuple
        nbuf: jax.Array
        cyc_first: jax.Array
        last_first: jax.Array

    s0 = S(cyc=prepare(c, start_cycle(z, z, z, c.T, True), regime), it=i0, k=i0, w1=jnp.array(-1.0), w2=jnp.array(-2.0),
           st1=jnp.array(-1, jnp.int32), res=(z, z, z, z, z, z, i0), stop=jnp.array(False), buf=buf0, nbuf=i0,
           cyc_first=i0, last_first=i0)

    def body(s: S):
        cyc = advance(c, s.cyc)
        buf, nbuf = s.buf, s.nbuf
        if n_buf > 0:  # segment starts, in absolute time
            slip = cyc.mode != 0
            buf, nbuf = _push(buf, nbuf, cyc.s_tau + s.k * c.T, cyc.s_v, jnp.where(slip, cyc.s_vp1 + cyc.s_ud, 0.0),
                              cyc.mode, cyc.nseg > s.cyc.nseg)
        end = cyc.done
        W = cyc.wf
        conv = ((s.k + 1 >= min_cycles) & (jnp.abs(W - s.w1) <= tol * jnp.abs(W) + 1e-13)
                & (jnp.abs(s.w1 - s.w2) <= tol * jnp.abs(s.w1) + 1e-13) & (cyc.stops == s.st1))
        res_c = (jnp.maximum(cyc.vmax, -cyc.vmin), cyc.vmax, cyc.vmin, cyc.vdmax, W, cyc.wl, cyc.stops)
        res = tuple(jnp.where(end, x, y) for x, y in zip(res_c, s.res))
        k = s.k + end.astype(jnp.int32)
        stop = end & (conv | (k >= max_cycles))
        # the next cycle continues the trajectory from the same state at τ = 0 (times relative to the cycle)
        stuck = cyc.mode == 0
        nxt = start_cycle(z, cyc.x1[0], jnp.where(stuck, 0.0, cyc.x1[1]), c.T, True, stuck)
        cyc = jax.tree_util.tree_map(lambda a_, b_: jnp.where(end & ~stop, a_, b_), nxt, cyc)
        cyc = prepare(c, cyc, regime)
        return S(cyc=cyc, it=s.it + 1, k=k, w1=jnp.where(end, W, s.w1), w2=jnp.where(end, s.w1, s.w2),
                 st1=jnp.where(end, res_c[6], s.st1), res=res, stop=s.stop | stop, buf=buf, nbuf=nbuf,
                 cyc_first=jnp.where(end, nbuf, s.cyc_first),
                 last_first=jnp.where(end, s.cyc_first, s.last_first))

    s = lax.while_loop(lambda s: (~s.stop) & (s.it < max_iter), body, s0)
    conv_ok = s.stop & (s.k < max_cycles)
    status = jnp.where(conv_ok, STATUS_OK, jnp.where(s.stop, STATUS_MAX_CYCLES, STATUS_MAX_ITER))
    return ExactResult(
        max_displacement=s.res[0], v_max=s.res[1], v_min=s.res[2], max_velocity_tau=s.res[3],
        dissipation=s.res[4], work_load=s.res[5], stops=s.res[6], cycles=s.k, status=status.astype(jnp.int32),
        iterations=s.it, buf_tau=s.buf[0], buf_v=s.buf[1], buf_vd=s.buf[2], buf_mode=s.buf[3],
        buf_count=s.nbuf, last_cycle_first=s.last_first, last_cycle_t0=(s.k - 1) * c.T,
    )


def over_broadcast_params(batched, beta, omega, eta, delta, xi, options):
    """Run ``batched(flat_params, options)`` on broadcast parameter arrays; results take the broadcast shape."""
    p = make_params(*jnp.broadcast_arrays(*(jnp.asarray(x, jnp.float64) for x in (beta, omega, eta, delta, xi))))
    shape = p.beta.shape
    flat = Params(*(x.reshape(-1) for x in p))
    out = batched(flat, tuple(sorted(options.items())))
    return jax.tree_util.tree_map(lambda x: x.reshape(shape + x.shape[1:]), out)


def simulate_batch(beta, omega, eta=0.0, delta=0.0, xi=0.0, **options) -> ExactResult:
    """:func:`simulate` vmapped over broadcast parameter arrays (one compiled call); leading axes = broadcast shape."""
    options.setdefault("regime", damping_regime(xi))
    return over_broadcast_params(_batched, beta, omega, eta, delta, xi, options)


@functools.partial(jit, static_argnums=(1,))
def _batched(p: Params, options) -> ExactResult:
    return jax.vmap(lambda q: simulate(q, **dict(options)))(p)


def trajectory(res: ExactResult, p: Params, n: int = 2000, cycles: int = 1):
    """Evaluate one (unbatched) result's stored segments on ``n`` points of the last complete cycle(s).

    Returns numpy arrays ``(tau, v, vd, mode)`` with ``tau`` from the start of the last cycle (``cycles`` > 1 needs
    the run to have stored that many cycles: the buffer holds ``n_buf`` segments).
    """
    K = res.buf_tau.shape[0]
    count = int(res.buf_count)
    T = 2 * np.pi / float(p.omega)
    t0 = float(res.last_cycle_t0) - (cycles - 1) * T
    idx = np.arange(max(0, count - K), count)
    ring = idx % K
    seg_t = np.asarray(res.buf_tau)[ring]
    if seg_t[0] > t0 and count > K:
        raise ValueError("trajectory: the segment buffer does not reach back to the requested cycles; raise n_buf")
    return segments_on_grid(p, seg_t, np.asarray(res.buf_v)[ring], np.asarray(res.buf_vd)[ring],
                            np.asarray(res.buf_mode)[ring], t0 + np.linspace(0.0, cycles * T, n))


def segments_on_grid(p: Params, seg_t, seg_v, seg_vd, seg_mode, tau):
    """Evaluate a piecewise trajectory given by its segment starts (sorted times) at the times ``tau``: numpy
    ``(tau, v, v', mode)``."""
    j = np.clip(np.searchsorted(seg_t, tau, side="right") - 1, 0, len(seg_t) - 1)
    mode = np.asarray(seg_mode)[j]
    v, vd = eval_segment(
        Params(*(jnp.asarray(x, jnp.float64) for x in p)), jnp.asarray(mode, jnp.float64), jnp.asarray(seg_t[j]),
        jnp.asarray(np.asarray(seg_v)[j]), jnp.asarray(np.asarray(seg_vd)[j]), jnp.asarray(tau),
    )
    return tau, np.asarray(v), np.asarray(vd), mode
