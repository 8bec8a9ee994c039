r"""Peaks of the Griffin damper's FRF against β, their extrema, and the independent references (chapter 8).

* :func:`peak_scan`: the exact FRF peak (:func:`hbjax.studies.peak`, measure ``h1`` = |v_1|, units Q1/k) at
  each β of a grid, each from its own continuation (no warm start: a peak that appears away from the
  tracked ones is not missed).
* :func:`ratio_extremum`: the extremum over β of a ratio of two peak curves, ``P_a(β)/P_b(β)``, located as an
  extremum: bracketed by the grid, then Brent's method (:func:`scipy.optimize.minimize_scalar`, bounded, in
  log β) on peaks warm-started from the nearest grid peaks (Newton on the extended system, milliseconds).
* :func:`griffin_single_harmonic_peak`: the independent reference for η = 0 at one harmonic, Griffin's (1980)
  closed-form describing function and the peak of the resulting amplitude equation, in numpy/scipy only:

  .. math::  A^2\big[(1 + k_{eq}(A) - Ω^2)^2 + (2ζΩ + d_{eq}(A))^2\big] = 1,

  with :math:`k_{eq} = c_1/A`, :math:`d_{eq} = -s_1/A`, :math:`\cos θ^* = 1 - 2β/(k_d A)`,
  :math:`c_1 = k_d A(θ^* - \tfrac12\sin 2θ^*)/π`, :math:`s_1 = -4β(1 - β/(k_d A))/π` (stick: :math:`c_1 = k_d A`,
  :math:`s_1 = 0`). The peak is the largest A for which the bracket, minimised over Ω (a cubic), is ≤ 1/A².
* :func:`newmark_h1`: |v_1| of the steady state by Newmark time integration with a stick/slip state machine
  (:func:`hbjax.timeint.newmark.newmark_steady`), the time-domain reference.
"""

from __future__ import annotations

import warnings

import numpy as np
from scipy import optimize

from ...models.griffin import griffin
from ...studies.peak import peak
from ...timeint.newmark import newmark_steady

__all__ = ["peak_scan", "peak_at", "main_window", "ratio_extremum", "curve_minimum", "griffin_describing", "griffin_single_harmonic_peak",
           "griffin_beta_opt", "newmark_h1", "stuck_peak"]


def _omega_range(kd_over_k: float) -> tuple[float, float]:
    return 0.2, 1.6 * float(np.sqrt(1.0 + kd_over_k))  # the stuck resonance √(1 + k_d/k) inside


#: lower end of the main-resonance window, as a fraction of the one-harmonic peak frequency (see main_window)
MAIN_FRACTION = 0.75


def main_window(beta, *, kd_over_k=1.5, zeta=0.1, eta=0.0, delta=0.0) -> tuple[float, float]:
    """The frequency window of the main (fundamental) resonance: ``(0.75 Ω_1, 1.6 √(1 + k_d/k))``.

    ``Ω_1`` is the peak frequency of the one-harmonic FRF (the thesis's HB, §8.3.2), which has the main
    resonance only. A varying normal load (η > 0) also drives superharmonic resonances n Ω ≈ Ω_main (n ≥ 2, the
    normal load's harmonic Ω beating with the response), at Ω_main/n ≤ Ω_1/2 + the shift of Ω_main from Ω_1,
    well below 0.75 Ω_1; Fig 8.10 (like Figs 8.3 and 8.7) is about the main resonance peak.
    """
    p1 = peak_at(beta, harmonics=1, kd_over_k=kd_over_k, zeta=zeta, eta=eta, delta=delta)
    return MAIN_FRACTION * float(p1.omega), _omega_range(kd_over_k)[1]


def peak_at(beta, *, harmonics, kd_over_k=1.5, zeta=0.1, eta=0.0, delta=0.0, seed=None, main=False):
    """The exact highest FRF peak (|v_1|) of ``griffin(...)`` at ``beta``; from ``seed`` (a Peak) if given.

    :func:`hbjax.studies.peak` guards the refinement (a failed or lower refined peak falls back to a bracketed
    search on exact solves, ``method = "bracketed"``). ``main=True``: only the main resonance
    (:func:`main_window`), else the whole range ``(0.2, 1.6 √(1 + k_d/k))``."""
    kw = dict(kd_over_k=kd_over_k, zeta=zeta, eta=eta, delta=delta)
    omega = main_window(beta, **kw) if main and seed is None else _omega_range(kd_over_k)
    m = griffin(beta=float(beta), **kw)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return peak(m, omega=omega, harmonics=harmonics, measure="h1", seed=seed, warn=False)


def peak_scan(betas, *, harmonics, kd_over_k=1.5, zeta=0.1, eta=0.0, delta=0.0, main=False):
    """Highest peaks (:func:`peak_at`) at each β of a grid, each from a fresh continuation:
    ``(peaks, omega, amplitude, ok)``."""
    pks = [peak_at(b, harmonics=harmonics, kd_over_k=kd_over_k, zeta=zeta, eta=eta, delta=delta, main=main)
           for b in betas]
    ok = np.array([int(p.status) == 0 and (p.branch is None or p.branch.ok) for p in pks])
    return pks, np.array([float(p.omega) for p in pks]), np.array([float(p.amplitude) for p in pks]), ok


def _warm(pks, betas, beta, **kw):
    k = int(np.argmin(np.abs(np.log(np.asarray(betas) / beta))))
    if pks[k].method != "extended":  # a kinked peak: no smooth seed to track
        return peak_at(beta, **kw)
    p = peak_at(beta, seed=pks[k], **kw)
    if int(p.status) != 0:  # fall back to a fresh continuation
        p = peak_at(beta, **kw)
    return p


def ratio_extremum(betas, pks_a, pks_b, kind: str, *, harmonics, kw_a: dict, kw_b: dict, xatol: float = 1e-5):
    """Extremum (``kind`` "min" or "max") over β of ``P_a(β)/P_b(β)``.

    Bracketed by the grid ``betas`` (peaks ``pks_a``, ``pks_b`` from :func:`peak_scan`), refined by bounded Brent
    in log β to ``xatol``. Returns a dict: ``beta``, ``ratio``, ``omega_a``, ``omega_b``, ``amp_a``, ``amp_b``,
    ``interior`` (the extremum is not at a grid end), ``evaluations``, ``status`` (0 if every peak converged).
    """
    betas = np.asarray(betas, dtype=float)
    r = np.array([float(a.amplitude) / float(b.amplitude) for a, b in zip(pks_a, pks_b)])
    sgn = 1.0 if kind == "min" else -1.0
    k = int(np.argmin(sgn * r))
    lo, hi = betas[max(k - 1, 0)], betas[min(k + 1, betas.size - 1)]
    cache, statuses = {}, []

    def pair(u):
        b = float(np.exp(u))
        if b not in cache:
            pa = _warm(pks_a, betas, b, harmonics=harmonics, **kw_a)
            pb = _warm(pks_b, betas, b, harmonics=harmonics, **kw_b)
            statuses.append(int(pa.status) | int(pb.status))
            cache[b] = (pa, pb)
        return cache[b]

    def f(u):
        pa, pb = pair(u)
        return sgn * float(pa.amplitude) / float(pb.amplitude)

    res = optimize.minimize_scalar(f, bounds=(np.log(lo), np.log(hi)), method="bounded",
                                   options={"xatol": xatol})
    pa, pb = pair(res.x)
    return {"beta": float(np.exp(res.x)), "ratio": float(pa.amplitude) / float(pb.amplitude),
            "omega_a": float(pa.omega), "omega_b": float(pb.omega), "amp_a": float(pa.amplitude),
            "amp_b": float(pb.amplitude), "interior": 0 < k < betas.size - 1, "evaluations": len(cache),
            "status": int(max(statuses) if statuses else 0), "grid_ratio": r}


def curve_minimum(betas, pks, *, harmonics, kw: dict, xatol: float = 1e-6):
    """Minimum over β of the peak curve ``P(β)``: ``(beta_opt, peak, omega)`` (grid bracket, then bounded Brent)."""
    betas = np.asarray(betas, dtype=float)
    amp = np.array([float(p.amplitude) for p in pks])
    k = int(np.argmin(amp))
    lo, hi = betas[max(k - 1, 0)], betas[min(k + 1, betas.size - 1)]
    memo = {}

    def f(u):
        b = float(np.exp(u))
        if b not in memo:
            memo[b] = _warm(pks, betas, b, harmonics=harmonics, **kw)
        return float(memo[b].amplitude)

    res = optimize.minimize_scalar(f, bounds=(np.log(lo), np.log(hi)), method="bounded", options={"xatol": xatol})
    p = memo[float(np.exp(res.x))] if float(np.exp(res.x)) in memo else _warm(pks, betas, float(np.exp(res.x)),
                                                                           harmonics=harmonics, **kw)
    return float(np.exp(res.x)), float(p.amplitude), float(p.omega)


# ----------------------------------------------------------------------------- independent references


def griffin_describing(A, kd, slip):
    """Griffin's (1980) first-harmonic coefficients ``(k_eq, d_eq) = (c_1/A, -s_1/A)`` of the Jenkins element
    for u = A cos θ and a constant slip force (numpy, scalar A)."""
    if kd * A <= slip:
        return kd, 0.0
    ct = 1.0 - 2.0 * slip / (kd * A)
    th = np.arccos(ct)
    c1 = kd * A * (th - 0.5 * np.sin(2 * th)) / np.pi
    s1 = -4.0 * slip / np.pi * (1.0 - slip / (kd * A))
    return c1 / A, -s1 / A


def _gmin(A, kd, zeta, beta):
    """min over Ω > 0 of (1 + k_eq - Ω²)² + (2ζΩ + d_eq)², and the minimiser."""
    ke, de = griffin_describing(A, kd, beta)
    roots = np.roots([4.0, 0.0, -4.0 * (1.0 + ke) + 8.0 * zeta**2, 4.0 * zeta * de])
    w = np.concatenate([roots[np.abs(roots.imag) < 1e-9].real, [1e-9]])
    w = w[w > 0]
    g = (1.0 + ke - w**2) ** 2 + (2 * zeta * w + de) ** 2
    i = int(np.argmin(g))
    return float(g[i]), float(w[i])


def griffin_single_harmonic_peak(beta, kd_over_k=1.5, zeta=0.1):
    """Peak ``(A, Ω)`` of the single-harmonic Griffin FRF (constant N), from the closed form (module docstring)."""
    h = lambda A: A * A * _gmin(A, kd_over_k, zeta, beta)[0] - 1.0  # noqa: E731
    grid = np.geomspace(1e-2, 1e2, 300)
    vals = np.array([h(a) for a in grid])
    idx = np.nonzero((vals[:-1] <= 0) & (vals[1:] > 0))[0]
    if idx.size == 0:
        raise ValueError(f"beta: no bounded peak found for beta = {beta}")
    i = idx[-1]
    A = optimize.brentq(h, grid[i], grid[i + 1], xtol=1e-14, rtol=1e-14)
    return A, _gmin(A, kd_over_k, zeta, beta)[1]


def griffin_beta_opt(kd_over_k=1.5, zeta=0.1, bounds=(0.3, 5.0)):
    """β minimising the single-harmonic Griffin peak (closed form + bounded Brent): ``(beta_opt, peak)``."""
    res = optimize.minimize_scalar(lambda u: griffin_single_harmonic_peak(np.exp(u), kd_over_k, zeta)[0],
                                   bounds=np.log(bounds), method="bounded", options={"xatol": 1e-10})
    return float(np.exp(res.x)), float(res.fun)


def stuck_peak(kd_over_k=1.5, zeta=0.1):
    """Peak ``(A, Ω)`` of the linear stuck system m, k + k_d, c = 2ζ: A = 1/(2ζ√(K - ζ²)), Ω = √(K - 2ζ²)."""
    K = 1.0 + kd_over_k
    return 1.0 / (2 * zeta * np.sqrt(K - zeta**2)), float(np.sqrt(K - 2 * zeta**2))


def newmark_h1(beta, omega, *, kd_over_k=1.5, zeta=0.1, eta=0.0, delta=0.0, steps_per_period=1024):
    """|v_1| and dissipation per cycle of the Newmark steady state at ``omega`` (tight steadiness, 1e-7)."""
    m = griffin(kd_over_k=kd_over_k, zeta=zeta, beta=float(beta), eta=eta, delta=delta)
    st = newmark_steady(m, float(omega), steps_per_period=steps_per_period, max_periods=600, min_periods=20,
                        tol=1e-7)
    return float(st.harmonic_amplitude(0, 1)), float(np.sum(st.dissipation)), bool(st.steady)
