"""Independent NumPy/SciPy reference for the Coulomb oscillator: an event-driven march from rest, many cycles.

    v'' + 2ξv' + v = sin(Ωτ) - sign(v') β (1 + η sin(Ωτ + δ))

Shares no code with hbjax. Slip phases: the state z = (v, v') solves z' = A z + b(τ), written as
z(τ) = e^{A(τ-τ_i)} (z_i - z_p(τ_i)) + z_p(τ) with e^{At} from the eigen-decomposition of A and the periodic
particular solution z_p from complex amplitudes. Events are found on dense samples (64 per natural period):
the first sample where s·v' ≤ 0, or a sampled local minimum of s·v' refined by ``minimize_scalar`` when it
comes near zero, then ``brentq`` on v' = 0. A stick phase ends at the first sampled crossing of |F| = βn over
the next period, refined by ``brentq`` (none: shakedown). The steady state is reached when the state at
phase 0 repeats to ``tol`` (or after ``max_cycles``); the statistics are those of the next cycle: stops (stick
phases entered lasting over 1e-8 of the period), v extremes, max |v'| (samples refined by ``minimize_scalar``)
and the friction and load work by ``quad`` on every slip segment.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.integrate import quad
from scipy.optimize import brentq, minimize_scalar

STOP_MIN_FRACTION = 1e-8


class Oscillator:
    def __init__(self, beta, omega, eta=0.0, delta=0.0, xi=0.0):
        self.b, self.w, self.e, self.d, self.xi = (float(x) for x in (beta, omega, eta, delta, xi))
        self.T = 2 * math.pi / self.w
        A = np.array([[0.0, 1.0], [-1.0, -2.0 * self.xi]])
        lam, V = np.linalg.eig(A.astype(complex))
        if abs(lam[0] - lam[1]) < 1e-9:  # critical damping: not needed by the tests
            raise ValueError("reference: critical damping not supported")
        self.lam, self.V, self.Vi = lam, V, np.linalg.inv(V)
        self.h = 2 * math.pi / max(1.0, self.w) / 64.0

    # forcing in slip s: sin Ωτ - sβ(1 + η sin(Ωτ + δ)) = c0 + Re[C e^{iΩτ}]
    def _forcing(self, s):
        c0 = -s * self.b
        C = -1j + s * self.b * self.e * 1j * np.exp(1j * self.d)  # sin x = Re[-i e^{ix}], sin(x+δ) = Re[-i e^{iδ} e^{ix}]
        return c0, C

    def particular(self, s, tau):
        c0, C = self._forcing(s)
        H = 1.0 / (1.0 - self.w**2 + 2j * self.xi * self.w)
        e = np.exp(1j * self.w * np.asarray(tau))
        return c0 + np.real(C * H * e), np.real(1j * self.w * C * H * e)

    def slip(self, s, t0, v0, vd0, tau):
        """(v, v') at times tau of the slip s started at (t0, v0, vd0)."""
        p0, pd0 = self.particular(s, t0)
        c = self.Vi @ np.array([v0 - p0, vd0 - pd0], dtype=complex)
        dt = np.asarray(tau, dtype=float) - t0
        E = np.exp(np.multiply.outer(dt, self.lam))  # (..., 2)
        z = (E * c) @ self.V.T
        p, pd = self.particular(s, tau)
        return np.real(z[..., 0]) + p, np.real(z[..., 1]) + pd

    def force_excess(self, tau, v):
        """|sin Ωτ - v| - βn(τ) and the sign of the force."""
        F = np.sin(self.w * tau) - v
        return np.abs(F) - self.b * (1.0 + self.e * np.sin(self.w * tau + self.d)), np.sign(F)

    # ------------------------------------------------------------------------------------------ events
    def next_zero(self, s, t0, v0, vd0, t_end):
        """First zero of v' after t0 in slip s (or None before t_end)."""
        g = lambda t: s * self.slip(s, t0, v0, vd0, t)[1]
        a = t0
        while a < t_end:
            b = min(a + 64 * self.h, t_end)
            ts = np.linspace(a, b, 65)
            gs = g(ts)
            gs[0] = abs(gs[0]) if a == t0 else gs[0]
            neg = np.flatnonzero(gs[1:] <= 0)
            # sampled local minima close to zero: refine, a dip through zero between the samples is a zero
            mins = np.flatnonzero((gs[1:-1] < gs[:-2]) & (gs[1:-1] <= gs[2:])) + 1
            first = ts[neg[0] + 1] if neg.size else None
            for m in mins:
                if first is not None and ts[m] >= first:
                    break
                if gs[m] > 1e-2 * (np.max(np.abs(gs)) + 1e-300):
                    continue
                r = minimize_scalar(g, bounds=(ts[m - 1], ts[m + 1]), method="bounded",
                                    options={"xatol": 1e-13 * max(1.0, abs(ts[m]))})
                if r.fun <= 0:
                    first = r.x
                    lo = ts[m - 1]
                    return brentq(lambda t: self.slip(s, t0, v0, vd0, t)[1], lo if lo > t0 else t0 + 1e-12 * self.T,
                                  first, xtol=1e-15, rtol=1e-15, maxiter=200)
            if first is not None:
                k = neg[0] + 1
                lo = ts[k - 1] if k > 1 else ts[0] + 1e-9 * (ts[1] - ts[0])
                while g(lo) <= 0:  # the step start itself (v' = 0 there): move off it
                    lo = 0.5 * (lo + ts[k])
                return brentq(lambda t: self.slip(s, t0, v0, vd0, t)[1], lo, first, xtol=1e-15, rtol=1e-15,
                              maxiter=200)
            a = b
        return None

    def stick_end(self, t0, v):
        """(τ, mode) where the stuck mass at v starts slipping after t0; (inf, 0) if never (shakedown)."""
        ts = t0 + np.linspace(0.0, self.T, 2049)
        ex, sg = self.force_excess(ts, v)
        k = np.flatnonzero(ex[1:] > 0)
        if not k.size:
            return math.inf, 0
        k = k[0] + 1
        te = brentq(lambda t: self.force_excess(t, v)[0], ts[k - 1], ts[k], xtol=1e-15, rtol=1e-15, maxiter=200)
        return te, int(sg[k])

    # ------------------------------------------------------------------------------------------ a cycle
    def cycle(self, t0, v, vd, mode, stats=False):
        """March one forcing period from (t0, v, vd) in mode (0: stuck): (v, vd, mode) at t0 + T, stats."""
        t_end = t0 + self.T
        t = t0
        st = dict(stops=0, vmax=v, vmin=v, vdmax=abs(vd), wf=0.0, wl=0.0)
        stuck_end = None
        if mode == 0:
            stuck_end = self.stick_end(t, v)
        while True:
            if mode == 0:
                te, m = stuck_end
                if te >= t_end:
                    return (v, 0.0, 0), st
                t, mode, vd = te, m, 0.0
                continue
            s = mode
            tz = self.next_zero(s, t, v, vd, t_end)
            t1 = t_end if tz is None else tz
            if stats:
                self._segment_stats(s, t, v, vd, t1, st)
            v1, vd1 = self.slip(s, t, v, vd, t1)
            if tz is None:
                st["vmax"], st["vmin"] = max(st["vmax"], v1), min(st["vmin"], v1)
                return (float(v1), float(vd1), s), st
            t, v, vd = tz, float(v1), 0.0
            st["vmax"], st["vmin"] = max(st["vmax"], v), min(st["vmin"], v)
            ex, sg = self.force_excess(t, v)
            if ex > 0:
                mode = int(sg)
            else:
                mode = 0
                stuck_end = self.stick_end(t, v)
                if stuck_end[0] - t > STOP_MIN_FRACTION * self.T:
                    st["stops"] += 1

    def _segment_stats(self, s, t0, v0, vd0, t1, st):
        vd = lambda t: self.slip(s, t0, v0, vd0, t)[1]
        ts = np.linspace(t0, t1, max(3, math.ceil((t1 - t0) / self.h) + 1))
        g = np.abs(vd(ts))
        st["vdmax"] = max(st["vdmax"], float(g.max()))
        gp = np.concatenate([[-np.inf], g, [-np.inf]])
        peaks = np.flatnonzero((gp[1:-1] >= gp[:-2]) & (gp[1:-1] >= gp[2:]) & (g >= 0.99 * g.max()))
        for k in peaks:  # every sampled local maximum near the largest: refined
            lo, hi = ts[max(k - 1, 0)], ts[min(k + 1, ts.size - 1)]
            r = minimize_scalar(lambda t: -abs(vd(t)), bounds=(lo, hi), method="bounded",
                                options={"xatol": 1e-12 * max(1.0, abs(ts[k]))})
            st["vdmax"] = max(st["vdmax"], -r.fun)
        n = lambda t: 1.0 + self.e * math.sin(self.w * t + self.d)
        pts = list(ts[1:-1][:: max(1, ts.size // 40)])
        st["wf"] += quad(lambda t: self.b * n(t) * abs(vd(t)), t0, t1, epsabs=1e-15 * self.T, epsrel=1e-11, limit=400,
                         points=pts or None)[0]
        st["wl"] += quad(lambda t: math.sin(self.w * t) * vd(t), t0, t1, epsabs=1e-15 * self.T, epsrel=1e-11, limit=400,
                         points=pts or None)[0]


def steady_state(beta, omega, eta=0.0, delta=0.0, xi=0.0, *, tol=1e-12, max_cycles=3000, min_cycles=10):
    """March from rest until the state at phase 0 repeats to ``tol``; the next cycle's statistics.

    Returns a dict: stops, v_max, v_min, max_velocity_tau, dissipation, work_load, cycles, periodicity (the
    change of the phase-0 state over the last cycle, relative to |x|).
    """
    osc = Oscillator(beta, omega, eta, delta, xi)
    ex0, _ = osc.force_excess(0.0, 0.0)
    x = (0.0, 0.0, 0 if ex0 <= 0 else 1)
    change = math.inf
    k = 0
    for k in range(1, max_cycles + 1):
        y, _ = osc.cycle(0.0, *x)
        change = max(abs(y[0] - x[0]), abs(y[1] - x[1])) / max(1e-300, abs(y[0]), abs(y[1]))
        x = y
        if k >= min_cycles and change <= tol:
            break
    _, st = osc.cycle(0.0, *x, stats=True)
    return dict(stops=st["stops"], v_max=st["vmax"], v_min=st["vmin"], max_velocity_tau=st["vdmax"],
                dissipation=st["wf"], work_load=st["wl"], cycles=k, periodicity=change)
