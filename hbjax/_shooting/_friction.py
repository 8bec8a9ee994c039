r"""The period map of a model with Jenkins friction contacts: fixed RK4 steps with located stick/slip events.

**System** (as :mod:`hbjax.timeint.newmark`): :math:`M\ddot x + C\dot x + Kx + \sum_e f_e(x, \dot x, \omega t)
+ \sum_i w_i T_i = f_c\cos\omega t + f_s\sin\omega t`, with smooth elements :math:`f_e` (any element with a
time-domain law) and the contacts i of the Jenkins elements (:mod:`hbjax.elements.jenkins._base`): spring
:math:`k_i` in series with a massless Coulomb slider :math:`y_i`, slip force
:math:`S_i(t, x) = S_{0,i}\,(1 + \sum_h a_{ih}\cos h\omega t + b_{ih}\sin h\omega t) + c_i\cdot x`.

**State** ``z = (x, v, y)`` (n, n, m). Each contact is in one of three modes:

- stick (0): :math:`T_i = k_i(u_i - y_{s,i})`, the slider fixed at its anchor :math:`y_{s,i}`; it breaks loose
  where :math:`g = |T_i| - S_i` rises through 0, and slips in the direction of :math:`T_i`;
- slip ±1: :math:`T_i = \pm S_i`, the slider slaved, :math:`y_i = u_i \mp S_i/k_i`; it sticks where its
  velocity :math:`\dot y_i = \dot u_i \mp \dot S_i/k_i` turns against the slip direction, i.e. where
  :math:`g = \mp\dot u_i + \dot S_i/k_i` rises through 0; the anchor is then :math:`y_i` there.

Between events the motion is smooth, and ``n_steps`` equal classical Runge–Kutta steps per period integrate
it (global error O(h⁴)). A step at whose end some contact's g is positive holds an event: the earliest
(by linear interpolation of the g's) is located as the root of :math:`\tau \mapsto g(\mathrm{RK4}(z, \tau))`
on the step (Illinois, :mod:`hbjax._bracket`), the state is advanced to it, the contact switches mode, and
the rest of the step is integrated again (up to ``max_events`` events per step; more are reported as an
overflow). The event time is exact for the RK4 sub-step, so an event costs no order of accuracy (a fixed-step
scheme that switches on the step grid, as Newmark's, is first order there). Its derivative with respect to
the state comes from the implicit-function theorem, :math:`\delta\tau = -\delta g/g'`, attached to the
located root by one Newton step whose primal part is zero, so ``jax.jacfwd`` of the period map is the exact
derivative of the discrete map: the monodromy matrix, saltation included (Leine & Nijmeijer, *Dynamics and
Bifurcations of Non-Smooth Mechanical Systems*, 2004, §7), without differentiating the root finder.

**Start** at t = 0 from ``(x, v, y)``: a contact whose trial force :math:`k_i(u_i - y_i)` lies within
:math:`\pm S_i` sticks at :math:`y_i`; otherwise it slips in the direction of the trial force (as the Newmark
period map of :func:`hbjax.timeint.newmark.newmark_period_map`).

**Slider equation of the shooting residual.** A contact that slipped during the period forgets its start,
and its residual is :math:`y_i(T) - y_i(0)` (its derivative with respect to :math:`y_i(0)` is −1). A contact
stuck over the whole period keeps any slider position (a family of orbits); the residual then puts the slider
at the centre of the admissible range, :math:`y_i(0) = \tfrac12[\max_t(u_i - S_i/k_i) + \min_t(u_i + S_i/k_i)]`,
the convention of the exact HB element (:mod:`hbjax.elements.jenkins`), the extremes taken over the step ends.
"""

from __future__ import annotations

from typing import NamedTuple

import jax
import jax.numpy as jnp

from .. import _bracket
from ..elements.jenkins import AbstractJenkins
from ..model import Model

__all__ = ["contacts_of", "Period", "FrictionRun", "friction_run", "check_friction_model"]


def check_friction_model(model: Model) -> None:
    """Refuse models the stick/slip integrator cannot run (a hysteretic element that is no Jenkins element)."""
    for i, e in enumerate(model.elements):
        if e.hysteretic and not isinstance(e, AbstractJenkins):
            raise ValueError(f"model.elements[{i}] ({type(e).__name__}) is hysteretic but no Jenkins element: "
                             "the shooting integrator knows the stick/slip law of Jenkins contacts only")


def contacts_of(model: Model):
    """Stacked contact arrays ``(W (m, n), kd, S0 (m,), A, B (m, H_N), coupling (m, n))`` of all Jenkins
    elements, and the smooth elements."""
    fr = [e for e in model.elements if isinstance(e, AbstractJenkins)]
    smooth = [e for e in model.elements if not isinstance(e, AbstractJenkins)]
    if not fr:
        return None, smooth
    parts = [e.contact_arrays() for e in fr]
    hn = max(int(p[3].shape[1]) for p in parts)
    pad = lambda a: jnp.pad(a, ((0, 0), (0, hn - a.shape[1])))  # noqa: E731
    arrays = tuple(jnp.concatenate([pad(p[k]) if k in (3, 4) else p[k] for p in parts]) for k in range(6))
    return arrays, smooth


class Period(NamedTuple):
    """One period of the integrator: ``end`` z(T) = (x, v, y); ``slider_residual`` (m,) (module notes);
    ``slipped`` (m,) whether each contact slipped; ``overflow`` more events in a step than it may locate;
    ``samples`` (x, v) at the step ends, each (n_steps, n), when asked for (else None)."""

    end: jax.Array
    slider_residual: jax.Array
    slipped: jax.Array
    overflow: jax.Array
    samples: tuple | None


class FrictionRun:
    """The integrator for one model at frequency ω over one period T (both may be traced)."""

    def __init__(self, model: Model, omega, period, n_steps: int, max_events: int = 3):
        arrays, smooth = contacts_of(model)
        self.W, self.kd, self.S0, self.A, self.B, self.Cp = arrays
        self.smooth = smooth
        self.model = model
        self.omega = omega
        self.h = period / n_steps
        self.n_steps = n_steps
        self.max_events = max_events
        self.n = model.n_dof
        self.m = self.W.shape[0]
        self.Minv = jnp.linalg.inv(model.M)
        self.hn = jnp.arange(1, self.A.shape[1] + 1)

    # -- laws -----------------------------------------------------------------------------------------
    def slip_force(self, t, x, v):
        """``(S, Ṡ)`` per contact at time t."""
        th = self.omega * t
        c, s = jnp.cos(self.hn * th), jnp.sin(self.hn * th)
        S = self.S0 * (1.0 + self.A @ c + self.B @ s) + self.Cp @ x
        Sd = self.S0 * (self.omega * (self.B @ (self.hn * c) - self.A @ (self.hn * s))) + self.Cp @ v
        return S, Sd

    def contact_force(self, t, x, v, mode, ys):
        u = self.W @ x
        S, _ = self.slip_force(t, x, v)
        return jnp.where(mode == 0, self.kd * (u - ys), mode * S)

    def rhs(self, t, x, v, mode, ys):
        m = self.model
        th = self.omega * t
        f = m.force * jnp.cos(th) + m.force_sin * jnp.sin(th) - m.C @ v - m.K @ x
        for e in self.smooth:
            f = f - e.time_force(x[None], v[None], jnp.atleast_1d(th))[0]
        f = f - self.W.T @ self.contact_force(t, x, v, mode, ys)
        return v, self.Minv @ f

    def rk4(self, t, x, v, dt, mode, ys):
        def F(tt, xx, vv):
            return self.rhs(tt, xx, vv, mode, ys)

        k1x, k1v = F(t, x, v)
        k2x, k2v = F(t + dt / 2, x + dt / 2 * k1x, v + dt / 2 * k1v)
        k3x, k3v = F(t + dt / 2, x + dt / 2 * k2x, v + dt / 2 * k2v)
        k4x, k4v = F(t + dt, x + dt * k3x, v + dt * k3v)
        return (x + dt / 6 * (k1x + 2 * k2x + 2 * k3x + k4x), v + dt / 6 * (k1v + 2 * k2v + 2 * k3v + k4v))

    def violation(self, t, x, v, mode, ys):
        """g per contact: > 0 where the current mode no longer holds (module notes)."""
        u, ud = self.W @ x, self.W @ v
        S, Sd = self.slip_force(t, x, v)
        stick = jnp.abs(self.kd * (u - ys)) - S
        slip = -mode * ud + Sd / self.kd
        return jnp.where(mode == 0, stick, slip)

    def slider(self, t, x, v, mode, ys):
        S, _ = self.slip_force(t, x, v)
        return jnp.where(mode == 0, ys, self.W @ x - mode * S / self.kd)

    # -- start ----------------------------------------------------------------------------------------
    def start(self, x, v, y):
        """Modes and anchors at t = 0 from the slider positions y (module notes)."""
        S, _ = self.slip_force(0.0, x, v)
        trial = self.kd * (self.W @ x - y)
        slip = jnp.abs(trial) > S
        mode = jnp.where(slip, jnp.sign(trial), 0.0)
        return mode, y

    # -- one step with its events ---------------------------------------------------------------------
    def _locate(self, t, x, v, dt, mode, ys, j, g0, g1):
        """The time τ ∈ (0, dt] of contact j's event on the sub-step from t (module notes: IFT tangent)."""
        sg = jax.lax.stop_gradient

        def G_of(run, t, x, v, ys):
            def G(tau):
                xe, ve = run.rk4(t, x, v, tau, mode, ys)
                return run.violation(t + tau, xe, ve, mode, ys)[j]
            return G

        # the root finder sees no tangents (a copy of the integrator on stop-gradient values) ...
        quiet = FrictionRun(sg(self.model), sg(self.omega), sg(self.h) * self.n_steps, self.n_steps, self.max_events)
        G_quiet = G_of(quiet, sg(t), sg(x), sg(v), sg(ys))
        tau, _, _, _ = _bracket.find_root(lambda s: (G_quiet(s), 0.0), 0.0, sg(jnp.minimum(g0, -1e-300)), sg(dt),
                                          sg(g1), xtol=1e-15 * (1.0 + sg(dt)), max_iter=60)
        tau = sg(tau)
        # ... and one Newton step with a zero primal part carries the implicit-function tangent -δg/g'
        g, dg = jax.jvp(G_of(self, t, x, v, ys), (tau,), (jnp.ones_like(tau),))
        return tau - (g - sg(g)) / sg(jnp.where(dg != 0, dg, 1.0))

    def step(self, carry, k):
        """One RK4 step [k h, (k+1) h] with up to ``max_events`` located events."""
        x, v, mode, ys, slipped, hi_range, lo_range, overflow = carry
        t_end = (k + 1) * self.h

        def attempt(c, _):
            x, v, mode, ys, slipped, t, done = c
            dt = t_end - t
            x1, v1 = self.rk4(t, x, v, dt, mode, ys)
            g1 = self.violation(t_end, x1, v1, mode, ys)
            g0 = jnp.minimum(self.violation(t, x, v, mode, ys), 0.0)
            viol = (g1 > 0) & ~done
            hit = jnp.any(viol)
            frac = jnp.where(viol, g0 / jnp.where(viol, g0 - g1, 1.0), jnp.inf)
            j = jnp.argmin(frac)

            def event(_):
                tau = self._locate(t, x, v, dt, mode, ys, j, g0[j], g1[j])
                xe, ve = self.rk4(t, x, v, tau, mode, ys)
                te = t + tau
                u = self.W[j] @ xe
                S, _ = self.slip_force(te, xe, ve)
                T = self.kd[j] * (u - ys[j])
                y_now = u - mode[j] * S[j] / self.kd[j]
                new_mode = jnp.where(mode[j] == 0, jnp.sign(T), 0.0)
                new_ys = jnp.where(mode[j] == 0, ys[j], y_now)
                return (xe, ve, mode.at[j].set(new_mode), ys.at[j].set(new_ys),
                        slipped.at[j].set(slipped[j] | (mode[j] == 0)), te, jnp.asarray(False))

            def smooth(_):
                return x1, v1, mode, ys, slipped, jnp.asarray(t_end, dtype=x.dtype), jnp.asarray(True)

            out = jax.lax.cond(hit, event, smooth, None)
            out = jax.tree_util.tree_map(lambda a, b: jnp.where(done, a, b), (x, v, mode, ys, slipped, t, done), out)
            return out, None

        c0 = (x, v, mode, ys, slipped, jnp.asarray(k * self.h, dtype=x.dtype), jnp.asarray(False))
        (x, v, mode, ys, slipped, t, done), _ = jax.lax.scan(attempt, c0, None, length=self.max_events)
        # more events in this step than attempts: finish it without looking further (reported)
        xf, vf = self.rk4(t, x, v, t_end - t, mode, ys)
        x, v = jnp.where(done, x, xf), jnp.where(done, v, vf)
        overflow = overflow | ~done
        S, _ = self.slip_force(t_end, x, v)
        u = self.W @ x
        hi_range = jnp.maximum(hi_range, u - S / self.kd)
        lo_range = jnp.minimum(lo_range, u + S / self.kd)
        return (x, v, mode, ys, slipped, hi_range, lo_range, overflow), (x, v)

    def run(self, z0, save: bool = False) -> "Period":
        """Integrate one period from ``z0 = (x, v, y)`` (:class:`Period`)."""
        n, m = self.n, self.m
        x, v, y = z0[:n], z0[n:2 * n], z0[2 * n:2 * n + m]
        mode, ys = self.start(x, v, y)
        S, _ = self.slip_force(0.0, x, v)
        u = self.W @ x
        carry = (x, v, mode, ys, mode != 0, u - S / self.kd, u + S / self.kd, jnp.asarray(False))
        carry, samples = jax.lax.scan(self.step, carry, jnp.arange(self.n_steps))
        xT, vT, mode, ys, slipped, hi_range, lo_range, overflow = carry
        T = self.h * self.n_steps
        yT = self.slider(T, xT, vT, mode, ys)
        r_y = jnp.where(slipped, yT - y, y - 0.5 * (hi_range + lo_range))
        return Period(end=jnp.concatenate([xT, vT, yT]), slider_residual=r_y, slipped=slipped, overflow=overflow,
                      samples=samples if save else None)


def friction_run(model: Model, z0, omega, period, n_steps: int, save: bool = False, max_events: int = 3):
    """:meth:`FrictionRun.run` for ``model`` (module notes)."""
    return FrictionRun(model, omega, period, n_steps, max_events).run(z0, save)
