r"""Exact monodromy of piecewise-smooth periodic orbits with Jenkins friction contacts.

**System.** :math:`M\ddot x + C\dot x + Kx + \sum_e f_e(x, \dot x, \theta) + \sum_i w_i T_i
= f_c\cos\theta + f_s\sin\theta`, θ = ωt, with smooth elements :math:`f_e` (polynomials, or any
element with a time-domain law) and Jenkins contacts i (:mod:`hbjax.elements.jenkins`):
spring force :math:`T_i = k_i(w_i\cdot x - y_i)`, :math:`|T_i| \le S_i = S_{0,i}s_i(\theta) + c_i\cdot x`.

**State.** :math:`z = (x, v, y) \in \mathbb R^{2n+m}` (displacements, velocities, slider positions),
the state of the Newmark stick/slip integrator (:func:`hbjax.timeint.newmark.newmark_period_map`), at
θ ≡ 0 (mod 2π). The monodromy matrix is the derivative of the period map :math:`z(0) \mapsto z(T)`,
:math:`T = 2\pi/\omega`, along the HB orbit.

**Phases.** Between transitions every contact keeps its mode and the perturbation
:math:`\delta z` obeys a linear ODE :math:`\delta\dot z = A(t)\,\delta z`:

- :math:`\delta\dot x = \delta v`, :math:`M\delta\dot v = -(K + \partial_x f)\,\delta x - (C + \partial_v f)\,\delta v
  - \sum_i w_i\,\delta T_i`;
- stick: :math:`\delta T_i = k_i(w_i\cdot\delta x - \delta y_i)`, :math:`\delta\dot y_i = 0`;
- slip± (:math:`T_i = \pm S_i`, :math:`y_i = w_i\cdot x \mp S_i/k_i`): :math:`\delta T_i = \pm c_i\cdot\delta x`,
  :math:`\delta\dot y_i = (w_i \mp c_i/k_i)\cdot\delta v`.

With linear smooth parts A is constant per phase and the phase flow is :math:`e^{A\,\Delta t}`
(exact); with nonlinear smooth elements A(t) is the linearisation along the HB orbit and the flow is
integrated (RK4, ``n_sub`` steps per phase).

**Transitions (saltation).** A transition at :math:`t_e` is a zero of an event function
:math:`h(z, t)`; a perturbed orbit crosses it at :math:`t_e + \delta t_e`,
:math:`\delta t_e = -\nabla h\cdot\delta z/\dot h` (:math:`\dot h = \nabla h\cdot F^- + \partial_t h \ne 0`,
transversal crossing), and the state perturbation jumps by :math:`(F^- - F^+)\,\delta t_e`, i.e.
:math:`\delta z^+ = [I + (F^+ - F^-)\nabla h^\top/\dot h]\,\delta z^-` (Aizerman & Gantmacher 1958;
Leine & Nijmeijer 2004, §7). Here F is continuous in (x, v) at every transition because T is:

- **stick → slip±**, :math:`h = k_i(w_i\cdot x - y_i) \mp S_i`: :math:`F^+ - F^- = (0, 0, \dot y_i^{slip} e_i)`
  and :math:`\dot h = k_i\dot y_i^{slip}` (h rises along the stick flow exactly as fast as the
  slider would move), so the saltation replaces :math:`\delta y_i` by
  :math:`\delta y_i + \nabla h\cdot\delta z/k_i = (w_i \mp c_i/k_i)\cdot\delta x`: the slider becomes a
  slave of the displacement, and the perturbation of the transition time enters only through
  this projection. It needs no :math:`\dot h`, so it stays bounded at grazing starts.
- **slip± → stick**, :math:`h = \dot y_i = 0`: the slider velocity vanishes there, so
  :math:`F^+ = F^-` and the saltation matrix is the identity (the transition-time perturbation
  has no first-order effect).

At θ = 0 a slipping contact's :math:`\delta y_i` is slaved in the same way (the period map does not
depend on the slider position of a slipping contact, as in the Newmark map's consistent start).
So :math:`\Phi = F_E P_E F_{E-1}\cdots P_1 F_0 P_0` over the merged, ordered transitions of all
contacts (:math:`P_e` the slaving projection at slip starts, identity at stops).

**Multipliers.** Every contact that slips somewhere in the period forgets its slider state
(a multiplier 0); a contact stuck all period keeps a neutral multiplier 1 (the stuck state is not
unique). ``multipliers`` returns the other 2n (comparable with Hill's method), ``all_multipliers``
the full spectrum of Φ.

Transition angles come from the exact element's loop search (:meth:`hbjax.elements.Jenkins.loops`),
so this is exact up to the HB truncation of the orbit and the round-off of :math:`e^{A\Delta t}`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import jax
import jax.numpy as jnp
import numpy as np

from .._results import Status
from ..elements import AbstractJenkins, Jenkins
from ..fourier import HarmonicBasis
from ..model import Model
from ._base import AbstractFloquetMethod, Floquet

__all__ = ["Saltation", "FrictionMonodromy", "friction_monodromy", "orbit_state", "STATUS_OK", "STATUS_EVENTS",
           "STATUS_NONFINITE", "SaltationStatus", "contacts"]

class SaltationStatus(Status):
    """Status of :func:`friction_monodromy` (a :class:`hbjax._results.Status`; the compiled code uses the integer
    constants ``STATUS_*``)."""

    OK = 0, "monodromy computed"
    EVENTS = 1, "the transition search failed (event overflow or contact separation)"
    NONFINITE = 2, "non-finite monodromy matrix"


STATUS_OK, STATUS_EVENTS, STATUS_NONFINITE = (int(s) for s in SaltationStatus)


class FrictionMonodromy(NamedTuple):
    """``Phi`` (2n+m, 2n+m) monodromy of z = (x, v, y) at θ = 0; ``multipliers`` (2n,) by decreasing |μ|
    (the m slider multipliers removed: 0 for a contact that slips, 1 for one stuck all period);
    ``all_multipliers`` (2n+m,) eigenvalues of Phi by decreasing |μ|; ``status`` 0 ok, 1 transition
    search failed (event overflow or contact separation), 2 non-finite Phi; ``n_phases`` phases
    with nonzero duration."""

    Phi: jax.Array
    multipliers: jax.Array
    all_multipliers: jax.Array
    status: jax.Array
    n_phases: jax.Array


def contacts(model: Model):
    """Jenkins elements (exact), the smooth rest, and the stacked contact arrays."""
    fr, smooth = [], []
    for i, e in enumerate(model.elements):
        if isinstance(e, AbstractJenkins):
            if not isinstance(e, Jenkins):
                raise ValueError(f"elements[{i}]: friction_monodromy needs the exact Jenkins element (method='exact'); "
                                 f"the AFT element has no transition angles")
            fr.append(e)
        elif getattr(e, "hysteretic", False):
            raise ValueError(f"elements[{i}]: {type(e).__name__} is hysteretic but not a Jenkins element")
        else:
            smooth.append(e)
    if not fr:
        raise ValueError("model: no Jenkins element; use hbjax.Monodromy or hbjax.Hill for smooth systems")
    return fr, smooth


def _events(e: Jenkins, basis: HarmonicBasis, Xm):
    """Per contact of element e: transition angles in [0, 2π) (E,), mode after each (0 stick, ±1 slip),
    validity, and the failure flag; E = 2C slots (C stop slots of the loop search)."""
    U, S, P = e.trig_coeffs(basis, Xm)
    lp = e.loops(basis, U, S, e.contact_arrays()[1], P)
    two_pi = 2 * np.pi
    ang = jnp.concatenate([jnp.mod(lp.sigma, two_pi), jnp.mod(lp.theta, two_pi)], axis=1)
    mode = jnp.concatenate([lp.slip_dir, jnp.zeros_like(lp.slip_dir)], axis=1)
    valid = jnp.concatenate([lp.on, lp.on], axis=1)
    return ang, mode, valid, lp.overflow | lp.separated


def _trig_value(c, theta):
    """Full-layout trig polynomial ``c`` (2P+1,) at angles θ."""
    hh = jnp.arange(1, (c.shape[-1] - 1) // 2 + 1)
    arg = jnp.asarray(theta)[..., None] * hh
    return c[0] + jnp.sum(c[1::2] * jnp.cos(arg) + c[2::2] * jnp.sin(arg), -1)


def orbit_state(model: Model, basis: HarmonicBasis, X, omega):
    """State ``z(0) = (x, v, y)`` of the HB orbit at θ = 0, where :func:`friction_monodromy`'s period
    map starts: slider positions from the exact element's loop (slipping: u ∓ S/k_d; stuck: the
    position left by the stop that began the stick; full stick: centre of the admissible range)."""
    fr, _ = contacts(model)
    Xm = basis.as_matrix(jnp.asarray(X)) if jnp.ndim(X) == 1 else jnp.asarray(X)
    e0 = jnp.asarray(basis.synthesis(np.zeros(1)))[0]
    x, v = e0 @ Xm, omega * (e0 @ (jnp.asarray(basis.D) @ Xm))
    two_pi = 2 * np.pi

    def slider(u, S, kd, lp):
        # the loop arc [θ_c, τ_c) that contains θ ≡ 0 (unwrapped to 2π when it crosses the period end)
        z = jnp.where(lp.tau > two_pi, two_pi, 0.0)
        arc = lp.on & ((lp.tau > two_pi) | (lp.theta == 0))
        y_stop = _trig_value(u, lp.theta) - lp.direction * _trig_value(S, lp.theta) / kd
        y_slip = _trig_value(u, 0.0) - lp.slip_dir * _trig_value(S, 0.0) / kd
        y_arc = jnp.where(z < lp.sigma, y_stop, y_slip)
        y_loop = jnp.sum(jnp.where(arc, y_arc, 0.0)) / jnp.maximum(jnp.sum(arc), 1)
        a, b = lp.range_ends
        centre = 0.5 * (_trig_value(u, a) - _trig_value(S, a) / kd + _trig_value(u, b) + _trig_value(S, b) / kd)
        return jnp.where(lp.full_stick, centre, y_loop)

    ys = []
    for e in fr:
        U, S, P = e.trig_coeffs(basis, Xm)
        kd = e.contact_arrays()[1]
        ys.append(jax.vmap(slider)(U, S, kd, e.loops(basis, U, S, kd, P)))
    return jnp.concatenate([x, v] + ys)


def _flow_linear(A, dt):
    return jax.vmap(jax.scipy.linalg.expm)(A * dt[:, None, None])


def friction_monodromy(model: Model, basis: HarmonicBasis, X, omega, *, n_sub: int = 64,
                       autonomous: bool | None = None) -> FrictionMonodromy:
    r"""Monodromy matrix and Floquet multipliers of a periodic HB orbit with Jenkins friction contacts.

    **Contract.** Pure JAX (``jit``/``vmap`` over X, ω and model leaves). ``model``: a
    :class:`hbjax.Model` whose hysteretic elements are exact Jenkins elements
    (``hb.elements.jenkins(..., method="exact")``, one or several contacts each); other elements
    need a time-domain law (polynomials: linearised along the orbit). ``basis``, ``X``: the HB
    solution (coefficient vector ``(n_coef,)`` or matrix ``(n_rows, n)``) at frequency ``omega``
    (θ = ωt; the period map starts at θ = 0). Returns :class:`FrictionMonodromy`; its
    ``multipliers`` (2n) play the role of Hill's, and :math:`|\mu| > 1` means unstable. With
    only linear smooth parts the result is exact (matrix exponentials between the transitions);
    otherwise ``n_sub`` RK4 steps per phase. ``autonomous`` (default: ``model.autonomous``) also
    removes the trivial multiplier nearest 1. Failures are reported in ``status``, not by raising.
    Derivation: module notes.
    """
    fr, smooth = contacts(model)
    autonomous = bool(model.autonomous if autonomous is None else autonomous)
    n = model.n_dof
    Xm = basis.as_matrix(jnp.asarray(X)) if jnp.ndim(X) == 1 else jnp.asarray(X)
    omega = jnp.asarray(omega, dtype=float)
    arrays = [e.contact_arrays() for e in fr]
    W, kd = jnp.concatenate([a[0] for a in arrays]), jnp.concatenate([a[1] for a in arrays])
    Cp = jnp.concatenate([a[5] for a in arrays])
    m = W.shape[0]
    N = 2 * n + m

    # merged transitions of all contacts, ordered in θ
    parts = [_events(e, basis, Xm) for e in fr]
    ang = jnp.concatenate([p[0] for p in parts])               # (m, E)
    mode = jnp.concatenate([p[1] for p in parts])
    valid = jnp.concatenate([p[2] for p in parts])
    failed = jnp.any(jnp.concatenate([jnp.atleast_1d(p[3]) for p in parts]))
    E = ang.shape[1]
    contact = jnp.broadcast_to(jnp.arange(m)[:, None], (m, E))
    key = jnp.where(valid, ang, 2 * np.pi).reshape(-1)
    order = jnp.argsort(key)
    a_ev = key[order]
    c_ev = contact.reshape(-1)[order]
    m_ev = mode.reshape(-1)[order]
    v_ev = valid.reshape(-1)[order]
    # mode of every contact in every phase: after its last transition at or before the phase start
    # (its last transition of the period before the first one: periodicity)
    starts = jnp.concatenate([jnp.zeros(1), a_ev])            # phase k starts at starts[k]

    def contact_modes(a_i, m_i, v_i):
        a_s = jnp.where(v_i, a_i, jnp.inf)
        o = jnp.argsort(a_s)
        a_s, m_s = a_s[o], m_i[o]
        cnt = jnp.sum(v_i)
        last = m_s[jnp.maximum(cnt - 1, 0)]
        k = jnp.searchsorted(a_s, starts, side="right") - 1
        return jnp.where(cnt == 0, 0.0, jnp.where(k < 0, last, m_s[jnp.clip(k, 0, E - 1)]))

    modes = jax.vmap(contact_modes)(ang, mode, valid).T        # (n_phases, m)
    ends = jnp.concatenate([a_ev, jnp.full(1, 2 * np.pi)])
    dt = (ends - starts) / omega                               # (n_phases,)

    # generator of each phase
    Minv = jnp.linalg.inv(model.M)
    stick = (modes == 0).astype(float)                         # (n_phases, m)
    slip = modes                                               # ±1 in slip, 0 in stick
    Kc = jnp.einsum("pi,i,ia,ib->pab", stick, kd, W, W) + jnp.einsum("pi,ia,ib->pab", slip, W, Cp)
    Ky = jnp.einsum("pi,i,ia->pai", stick, kd, W)              # force on x per unit y (stuck contacts)
    Vy = jnp.einsum("pi,pia->pia", 1.0 - stick, W[None] - slip[..., None] * Cp[None] / kd[None, :, None])
    n_ph = modes.shape[0]
    A = jnp.zeros((n_ph, N, N))
    A = A.at[:, :n, n:2 * n].set(jnp.eye(n))
    A = A.at[:, n:2 * n, :n].set(-Minv @ (model.K[None] + Kc))
    A = A.at[:, n:2 * n, n:2 * n].set(jnp.broadcast_to(-Minv @ model.C, (n_ph, n, n)))
    A = A.at[:, n:2 * n, 2 * n:].set(Minv @ Ky)
    A = A.at[:, 2 * n:, n:2 * n].set(Vy)
    if smooth:
        F = _flow_smooth(A, smooth, model, basis, Xm, omega, starts / omega, dt, int(n_sub))
    else:
        F = _flow_linear(A, dt)

    # slaving projections: at each slip start (and at θ = 0 for contacts slipping there)
    def slave(i, s):
        row = jnp.concatenate([W[i] - s * Cp[i] / kd[i], jnp.zeros(n + m)])
        P = jnp.eye(N).at[2 * n + i].set(row)
        return P

    P_ev = jax.vmap(lambda i, s, v: jnp.where(v & (s != 0), slave(i, s), jnp.eye(N)))(c_ev, m_ev, v_ev)
    P0 = jnp.eye(N)
    for i in range(m):
        P0 = jnp.where(modes[0, i] != 0, slave(i, modes[0, i]) @ P0, P0)
    # Φ = F_E P_E ... F_1 P_1 F_0 P_0: step k = F_k P_k (P_k for k ≥ 1 is the event at the start of phase k)
    steps = F @ jnp.concatenate([P0[None], P_ev], axis=0)
    prefix = jax.lax.associative_scan(lambda a, b: b @ a, steps)
    Phi = prefix[-1]

    mu = jnp.linalg.eigvals(Phi)
    mu = mu[jnp.argsort(-jnp.abs(mu), stable=True)]
    slipping = jnp.any(jnp.abs(modes) > 0, axis=0)             # (m,) contact slips somewhere
    keep = jnp.ones(N, dtype=bool)
    targets = [jnp.where(slipping[i], 0.0, 1.0) for i in range(m)] + ([1.0] if autonomous else [])
    for tgt in targets:
        d = jnp.where(keep, jnp.abs(mu - tgt), jnp.inf)
        keep = keep.at[jnp.argmin(d)].set(False)
    principal = mu[jnp.argsort(~keep, stable=True)[: N - len(targets)]]
    status = jnp.where(failed, STATUS_EVENTS, jnp.where(jnp.all(jnp.isfinite(Phi)), STATUS_OK, STATUS_NONFINITE))
    return FrictionMonodromy(Phi=Phi, multipliers=principal, all_multipliers=mu, status=status,
                             n_phases=jnp.sum(dt > 0))


def _flow_smooth(A, smooth, model, basis, Xm, omega, t0, dt, n_sub):
    """Phase flows with the smooth elements linearised along the orbit: RK4, n_sub steps per phase."""
    n = model.n_dof
    Minv = jnp.linalg.inv(model.M)
    D = jnp.asarray(basis.D)

    def smooth_jac(t):
        th = omega * t
        e0 = jnp.asarray(basis.synthesis(jnp.atleast_1d(th)))[0]
        x, v = e0 @ Xm, omega * (e0 @ (D @ Xm))

        def force(x, v):
            return sum(e.time_force(x[None], v[None], jnp.atleast_1d(th))[0] for e in smooth)

        Jx, Jv = jax.jacfwd(force, argnums=(0, 1))(x, v)
        return jnp.zeros_like(A[0]).at[n:2 * n, :n].set(-Minv @ Jx).at[n:2 * n, n:2 * n].set(-Minv @ Jv)

    def one(A0, ta, h):
        hs = h / n_sub

        def step(Phi, k):
            t = ta + k * hs
            G = lambda tt, Y: (A0 + smooth_jac(tt)) @ Y
            k1 = G(t, Phi)
            k2 = G(t + hs / 2, Phi + hs / 2 * k1)
            k3 = G(t + hs / 2, Phi + hs / 2 * k2)
            k4 = G(t + hs, Phi + hs * k3)
            return Phi + hs / 6 * (k1 + 2 * k2 + 2 * k3 + k4), None

        Phi, _ = jax.lax.scan(step, jnp.eye(A0.shape[0]), jnp.arange(n_sub, dtype=float))
        return Phi

    return jax.vmap(one)(A, t0, dt)


@dataclass(frozen=True)
class Saltation(AbstractFloquetMethod):
    """Floquet method for models with exact Jenkins friction contacts, the default of :func:`hbjax.stability`
    for them (:func:`default_floquet_method`; :class:`hbjax.Hill`, approximate for hysteresis, with
    ``method=hb.Hill()``): the monodromy of the piecewise-smooth orbit from the phase flows and the saltation at
    every stick/slip transition (:func:`friction_monodromy`, module notes). ``n_sub``: RK4 steps per phase when the model
    has smooth nonlinear elements; ``tol``: margin of the stability test ``|μ| > 1 + tol``. A failed
    transition search (:data:`STATUS_EVENTS`) or a non-finite Φ gives NaN multipliers and ``stable`` False."""

    n_sub: int = 64
    tol: float = 1e-6

    def __post_init__(self):
        if not (isinstance(self.n_sub, int) and self.n_sub >= 1):
            raise ValueError(f"n_sub: must be an integer >= 1, got {self.n_sub!r}")
        self.check_tol()

    def check(self, problem) -> None:
        contacts(problem.model)

    def floquet_point(self, problem, y) -> Floquet:
        X, omega, model = problem.split(y[:-1], y[-1])
        fm = friction_monodromy(model, problem.basis, X, omega, n_sub=self.n_sub, autonomous=problem.autonomous)
        ok = fm.status == STATUS_OK
        return self.from_multipliers(jnp.where(ok, fm.multipliers, jnp.nan), omega, ok)


