r"""Chapter 7 (Coulomb oscillator, constant and varying normal load): the figures and their claims.

Model of :mod:`hbjax.studies.coulomb` (m = k = Q1 = 1): ``v'' + v = sin(Ωt) - sign(v') β (1 + η sin(Ωt + δ))``.
Our numbers are exact periodic orbits (shooting on the event-driven period map, :func:`coulomb_steady_state`);
the independent reference is Newmark time marching with a stick/slip state machine
(:func:`hbjax.timeint.coulomb.newmark.newmark_batch`, none of the closed forms), the closed forms of Den Hartog
(1931), Hong & Liu (2001) and the quasi-static eqs 7.39-7.42, or the quasi-static march (:func:`qstc.march`).
Amplitudes v_a = (v_max - v_min)/2 in Q1/k, velocities in ω Q1/k, dissipation per cycle in Q1²/k.
"""

from __future__ import annotations

import math

import numpy as np
from scipy import optimize

from ...studies import qstc
from ...studies.coulomb import (
    den_hartog_max_displacement,
    hong_liu_max_velocity,
    one_stop_band_widths,
    sweep,
    trajectory,
)
from ...timeint.coulomb.newmark import newmark_batch
from ..registry import Claim, figure, register, style

__all__ = ["coulomb_peak", "newmark"]


def newmark(beta, omega, eta=0.0, delta=0.0, steps=4000):
    """The Newmark steady state (numpy fields): amplitude, max_displacement, max_velocity (ω Q1/k), dissipation,
    stops, status."""
    r = newmark_batch(np.asarray(beta, float), np.asarray(omega, float), eta, delta, steps_per_period=steps,
                      max_cycles=2000, tol=1e-9)
    om = np.asarray(omega, float)
    return {"amplitude": 0.5 * (np.asarray(r.v_max) - np.asarray(r.v_min)),
            "max_displacement": np.asarray(r.max_displacement), "max_velocity": np.asarray(r.max_velocity_tau) / om,
            "dissipation": np.asarray(r.dissipation), "stops": np.asarray(r.stops), "status": np.asarray(r.status)}


def coulomb_peak(beta, eta, delta, window=(0.3, 1.5), n=40):
    """Peak over Ω of the amplitude v_a: grid of ``n`` points on ``window``, then bounded Brent on exact orbits.
    Returns ``(omega, amplitude, dissipation, status)``."""
    w = np.linspace(*window, n)
    r = sweep(beta, w, eta, delta)
    k = int(np.argmax(np.where(np.asarray(r.status) == 0, np.asarray(r.amplitude), -np.inf)))

    def one(x):
        s = sweep(beta, np.array([x]), eta, delta)
        return s

    res = optimize.minimize_scalar(lambda x: -float(one(x).amplitude[0]), bounds=(w[max(k - 1, 0)], w[min(k + 1, n - 1)]),
                                   method="bounded", options={"xatol": 1e-7})
    s = one(res.x)
    return float(res.x), float(s.amplitude[0]), float(s.dissipation[0]), int(s.status[0])


# ------------------------------------------------------------------------------------------ Fig 7.3


def _fig73(small):
    beta, omegas, stops = 0.51, (0.05, 0.09, 0.47, 0.76), (10, 6, 2, 0)
    r = sweep(beta, np.array(omegas))
    nm = newmark(np.full(4, beta), np.array(omegas), steps=1000 if small else 4000)
    claims = [Claim(f"7.3-stops-{w}", "§7.4.4, Fig 7.3", f"the solutions (β = 0.51, Ω = {w}) are characterized by "
                    f"{s} stops", f"stops per cycle at Ω = {w} (exact orbit, status {int(r.status[i])})",
                    int(r.stops_per_cycle[i]), thesis=s, thesis_tol=0, check=int(nm["stops"][i]),
                    check_how="Newmark stick/slip march", check_tol=0, check_abs=True)
              for i, (w, s) in enumerate(zip(omegas, stops))]
    tables = {}
    for w in omegas:
        t, v, vd, _ = trajectory(beta, w, n=1500, cycles=1)
        tables[f"omega{w}"] = {"t": t, "v": v, "v_dot": vd}
    return tables, claims


def _draw73(t):
    fig, axs = figure(4, 2, w=3.6, h=3.0)
    for k, (name, c) in enumerate(t.items()):
        w = float(name[5:])
        theta = w * (c["t"] - c["t"][0])
        axs[k].plot(theta, c["v"], lw=1.0, label="DYN")
        axs[k].set_title(f"Ω = {w}")
        axs[k].set_xlabel("θ = Ωt (rad)")
        axs[k].set_ylabel("v (Q1/k)")
        axs[4 + k].plot(c["v"], c["v_dot"] / w, lw=1.0)
        axs[4 + k].set_xlabel("v (Q1/k)")
        axs[4 + k].set_ylabel("dv/dt (ω Q1/k)")
    fig.tight_layout()
    return fig


register("fig7.3", 7, "Fig 7.3: steady states at β = 0.51 (10, 6, 2, 0 stops)",
         "On the left column: displacements vs time. Right column: phase and state plane for (a-b) Ω = 0.05, (c-d) "
         "Ω = 0.09, (e-f) Ω = 0.47, (g-h) Ω = 0.76. All the simulations were run using β = 0.51. From the top to "
         "the bottom the solutions are characterized by 10 - 6 - 2 - 0 stops.", draw=_draw73)(_fig73)


# ------------------------------------------------------------------------------ exact orbits (issue item)


def _orbit(small):
    # slowly settling: small β near resonance (a march from rest needs ~1/β cycles per e-fold)
    cases = [(0.05, 0.9), (0.1, 0.95), (0.2, 1.1)]
    b = np.array([c[0] for c in cases])
    w = np.array([c[1] for c in cases])
    r = sweep(b, w)
    dh = den_hartog_max_displacement(b, w)
    claims = []
    for i, (bb, ww) in enumerate(cases):
        claims += [
            Claim(f"7.orbit-period-{bb}", "§7.4.1 (exact solution)", "steady state as a periodic orbit",
                  f"periodicity |P(x) - x|/|x| of the orbit, β = {bb}, Ω = {ww} (status {int(r.status[i])})",
                  float(r.residual[i]), check=0.0, check_how="zero", check_tol=1e-10, check_abs=True),
            Claim(f"7.orbit-energy-{bb}", "§7.4.1 (exact solution)", "input work = friction dissipation per cycle",
                  f"∮ Q dv (Q1²/k), β = {bb}, Ω = {ww}", float(r.work_load[i]), check=float(r.dissipation[i]),
                  check_how="∮ fN |dv| on the same orbit", check_tol=1e-10),
            Claim(f"7.orbit-denhartog-{bb}", "§7.4.2, eq 7.16", "zero-stop motion (Den Hartog 1931)",
                  f"max |v| (Q1/k), β = {bb}, Ω = {ww}, {int(r.stops_per_cycle[i])} stops", float(r.max_displacement[i]),
                  check=float(dh[i]), check_how="Den Hartog closed form (7.16)", check_tol=1e-10),
        ]
    return {"orbits": {"beta": b, "omega": w, "residual": np.asarray(r.residual),
                       "work": np.asarray(r.work_load), "dissipation": np.asarray(r.dissipation),
                       "v_max": np.asarray(r.v_max), "v_min": np.asarray(r.v_min)}}, claims


register("orbits", 7, "Exact periodic orbits of slowly settling cases (periodicity and energy balance)",
         "the steady state is reached when … (the thesis marches until a periodicity test; here the orbit is solved "
         "by shooting on the exact period map)", drawn_in_thesis=False)(_orbit)


# ------------------------------------------------------------------------------------------ Fig 7.5


def _fig75(small):
    betas = np.array([0.2, 0.4, 0.6, 0.8]) if small else np.round(np.arange(0.1, 0.91, 0.1), 2)
    wv = np.linspace(0.2, 1.5, 66 if small else 261)
    B, W = np.meshgrid(betas, wv, indexing="ij")
    st = np.asarray(sweep(B, W).stops_per_cycle)
    keep, lo, hi = [], [], []
    for i in range(betas.size):  # bracket: the last 2-stop Ω below the first 0-stop Ω (skip β without one)
        zero = np.flatnonzero(st[i] == 0)
        two = np.flatnonzero(st[i, : zero[0]] == 2) if zero.size else zero
        if two.size:
            keep.append(i)
            lo.append(wv[two[-1]])
            hi.append(wv[zero[0]])
    all_betas, betas = betas, betas[keep]
    st_all = st
    w21, w10, width = one_stop_band_widths(betas, np.array(lo), np.array(hi), tol=1e-7)
    # either side of the band: the orbit's stop count against a Newmark march from rest
    side = np.concatenate([w21 - 2e-3, w10 + 2e-3])
    bb = np.concatenate([betas, betas])
    nm = newmark(bb, side, steps=1000 if small else 4000)["stops"]
    orb = np.asarray(sweep(bb, side).stops_per_cycle)
    claims = [Claim("7.5-one-stop", "§7.4.4, Fig 7.5b", "we always find a continuous transition in number of stops — "
                    "from 0 stop … to 2 stops per cycle", f"widest one-stop band in Ω between the 2- and 0-stop "
                    f"regions over β = {betas.min():g} … {betas.max():g} (bisection on the orbits' stop count, 1e-7; "
                    f"{all_betas.size - betas.size} β without a 2→0 transition on the Ω grid)",
                    float(width.max()), thesis=0.0, relation=">", note="edges 2→1, 1→0: " + ", ".join(
                        f"β = {b:g}: [{a:.6f}, {c:.6f}]" for b, a, c in zip(betas, w21, w10))
                    + ". Where a one-stop orbit coexists with the 2- or 0-stop one (see hb.studies.coulomb."
                      "one_stop_band_widths) the shooting reaches the one its marched guess approaches"),
              Claim("7.5-sides", "§7.4.4, Fig 7.5b", "(2 stops just below the transition, 0 just above)",
                    "points Ω_edge ∓ 0.002 (2 per β) where the orbit has 2 resp. 0 stops",
                    int(np.sum(orb[: betas.size] == 2) + np.sum(orb[betas.size:] == 0)), thesis=2 * betas.size,
                    thesis_tol=0, check=int(np.sum(nm[: betas.size] == 2) + np.sum(nm[betas.size:] == 0)),
                    check_how="Newmark stop counts (march from rest) at the same points", check_tol=0,
                    check_abs=True)]
    tables = {"stops": {"omega": wv, **{f"beta{b:g}": st_all[i] for i, b in enumerate(all_betas)}},
              "bands": {"beta": betas, "omega_2to1": w21, "omega_1to0": w10, "width": width}}
    return tables, claims


def _draw75(t):
    fig, (a,) = figure()
    c = t["stops"]
    for k in [k for k in c if k != "omega"]:
        a.step(c["omega"], c[k], where="mid", label=k.replace("beta", "β = "))
    b = t["bands"]
    a.plot(b["omega_2to1"], np.full(b["beta"].size, 1.0), "k|", ms=12, label="band edges (bisection)")
    a.plot(b["omega_1to0"], np.full(b["beta"].size, 1.0), "k|", ms=12)
    style(a, "Ω (–)", "stops per cycle", "one-stop bands between the 2- and 0-stop regions", fontsize=7)
    a.set_ylim(-0.3, 6.3)
    return fig


register("fig7.5", 7, "Fig 7.5b: the one-stop bands between the zero- and two-stop regions",
         "Number of stops of the solution as a function of β and Ω. We set for β, 50 points ranging from 0.02 to "
         "0.98; on the right side Ω ∈ [0.1, 1.5].", draw=_draw75)(_fig75)


# ------------------------------------------------------------------------------------------ Figs 7.6-7.9


def _fig76_79(small):
    betas = np.round(np.arange(0.1, 0.91, 0.1), 2)
    wv = np.geomspace(0.02, 1.5, 30 if small else 120)
    B, W = np.meshgrid(betas, wv, indexing="ij")
    r = sweep(B, W)
    md, mv, st = np.asarray(r.max_displacement), np.asarray(r.max_velocity), np.asarray(r.stops_per_cycle)
    q = qstc.constant_normal(betas)
    nm0 = newmark(betas, np.full(betas.size, 0.02), steps=500 if small else 4000)
    # the Newmark max velocity at Ω = 1.5 is off by 6e-3 at 500 steps per period (the check tolerance is 5e-3)
    nm15 = newmark(betas, np.full(betas.size, 1.5), steps=1000 if small else 4000)
    lim = np.max(np.abs(md[:, 0] / (1 - betas) - 1))
    lim_nm = np.max(np.abs(nm0["max_displacement"] / (1 - betas) - 1))
    vr = mv[:, 0] / np.asarray(q.max_velocity)
    vr_nm = nm0["max_velocity"] / np.asarray(q.max_velocity)
    zero = (st == 0) & (np.asarray(r.status) == 0) & np.isfinite(den_hartog_max_displacement(B, W))
    dh_err = np.max(np.abs(md[zero] / den_hartog_max_displacement(B, W)[zero] - 1))
    hl = hong_liu_max_velocity(B, W)
    low = zero & (B <= 0.4 + 1e-9) & np.isfinite(hl)
    hl_err = np.nanmax(np.abs(mv[low] / hl[low] - 1))
    claims = [
        Claim("7.6-qstc-limit", "§7.4.4, Fig 7.6a", "when Ω → 0 each curve tends to 1 - β",
              "max over β = 0.1…0.9 of |max|v|/(1 - β) - 1| at Ω = 0.02", lim, thesis=0.05, relation="<",
              check=lim_nm, check_how="Newmark at Ω = 0.02", check_tol=2e-3, check_abs=True),
        Claim("7.7-vel-ratio-min", "§7.4.4, Fig 7.7b", "for Ω → 0 the curves tend to a factor comprised between 1.5-2",
              "min over β of max velocity / QSTC (7.12) at Ω = 0.02", float(vr.min()), thesis=1.5, relation=">",
              check=float(vr_nm.min()), check_how="Newmark at Ω = 0.02", check_tol=5e-3),
        Claim("7.7-vel-ratio-max", "§7.4.4, Fig 7.7b", "(same) … between 1.5-2",
              "max over β of max velocity / QSTC at Ω = 0.02", float(vr.max()), thesis=2.0, relation="<",
              check=float(vr_nm.max()), check_how="Newmark at Ω = 0.02", check_tol=5e-3),
        Claim("7.7-omega1.5", "§7.4.4, Fig 7.7a", "at Ω = 1.5 all the curves are below 1",
              "max over β of max velocity (ω Q1/k) at Ω = 1.5", float(mv[:, -1].max()), thesis=1.0, relation="<",
              check=float(nm15["max_velocity"].max()), check_how="Newmark at Ω = 1.5", check_tol=5e-3),
        Claim("7.8-denhartog", "§7.4.4, Fig 7.8", "the displacements compare favorably [with Den Hartog] for all β",
              f"max |DYN/Den Hartog - 1| over the {int(zero.sum())} zero-stop grid points", dh_err, thesis=0.01,
              relation="<", check=0.0, check_how="exact (the zero-stop orbit is Den Hartog's)", check_tol=1e-9,
              check_abs=True),
        Claim("7.9-hongliu", "§7.4.4, Fig 7.9", "a good match [with Hong & Liu] for β = 0.1 – 0.4",
              f"max |DYN/Hong-Liu - 1| over the {int(low.sum())} zero-stop points with β ≤ 0.4", hl_err, thesis=0.05,
              relation="<"),
    ]
    return {"max_displacement": {"omega": wv, **{f"beta{b:g}": md[i] for i, b in enumerate(betas)}},
            "max_velocity": {"omega": wv, **{f"beta{b:g}": mv[i] for i, b in enumerate(betas)}}}, claims


def _draw76(t):
    fig, (a, b) = figure(2)
    for ax, name, yl in ((a, "max_displacement", "max |v| (Q1/k)"), (b, "max_velocity", "max |dv/dt| (ω Q1/k)")):
        c = t[name]
        for k in [k for k in c if k != "omega"]:
            ax.plot(c["omega"], c[k], lw=1.0, label=k.replace("beta", "β = "))
        style(ax, "Ω (–)", yl, logx=True, logy=True, fontsize=6)
    return fig


register("fig7.6-7.9", 7, "Figs 7.6-7.9: maximum displacement and velocity against Ω (β = 0.1 … 0.9)",
         "Fig 7.6: the maximum displacement made dimensionless by Q1/k; Fig 7.7: the maximum velocity made "
         "dimensionless by ω Q1/k; Figs 7.8-7.9: Den Hartog / Hong and Liu estimations against the piecewise "
         "analytical solution and the time-marching algorithm", draw=_draw76)(_fig76_79)


# ------------------------------------------------------------------------------------------ Fig 7.14


def _fig714(small):
    betas = np.array([0.2, 0.4, 0.6, 0.7, 0.8, 0.9])
    wv = np.linspace(0.3, 1.5, 25 if small else 100)
    off = np.abs(wv - 1.0) > 0.1  # below π/4 the response is unbounded at resonance
    tables, dev = {}, []
    B, W = np.meshgrid(betas, wv, indexing="ij")
    r0, r9 = sweep(B, W, 0.9, 0.0), sweep(B, W, 0.9, np.pi / 2)
    a0, a9 = np.asarray(r0.amplitude), np.asarray(r9.amplitude)
    ok = (np.asarray(r0.status) == 0) & (np.asarray(r9.status) == 0)
    for i in range(betas.size):
        m = ok[i] & off
        d = np.abs(a9[i][m] / a0[i][m] - 1)
        dev.append(float(d.max()) if d.size else np.nan)
    dev = np.array(dev)
    first = float(betas[np.argmax(dev > 0.25)]) if np.any(dev > 0.25) else np.nan
    k = int(np.argmin(np.abs(betas - 0.9)))
    m = ok[k] & off
    j = np.flatnonzero(m)[int(np.argmax(np.abs(a9[k][m] / a0[k][m] - 1)))]
    nm = newmark(np.full(2, 0.9), np.full(2, wv[j]), 0.9, np.array([0.0, np.pi / 2]))
    claims = [
        Claim("7.14-onset", "§7.5.6, Fig 7.14", "the normal load variation and its phase are important approximately "
              "for β ≳ 0.7", "smallest β of [0.2 … 0.9] where v_a(δ = 90°)/v_a(δ = 0°) departs from 1 by > 25 % "
              "(|Ω - 1| > 0.1)", first, thesis=0.7, thesis_tol=0.1,
              note="max |ratio - 1| per β: " + ", ".join(f"{b:g}: {x:.3f}" for b, x in zip(betas, dev))),
        Claim("7.14-ratio-0.9", "§7.5.6, Fig 7.14", "(β = 0.9: effect of the phase)",
              f"v_a(δ = 90°)/v_a(δ = 0°) at β = 0.9, Ω = {wv[j]:.3f}", float(a9[k, j] / a0[k, j]),
              check=float(nm["amplitude"][1] / nm["amplitude"][0]), check_how="Newmark", check_tol=5e-3),
    ]
    for i, b in enumerate(betas):
        tables[f"beta{b:g}"] = {"omega": wv, "amp_delta0": np.where(ok[i], a0[i], np.nan),
                                "amp_delta90": np.where(ok[i], a9[i], np.nan)}
    tables["deviation"] = {"beta": betas, "max_rel_dev": dev}
    return tables, claims


def _draw714(t):
    fig, (a, b) = figure(2)
    for name, c in t.items():
        if not name.startswith("beta"):
            continue
        a.plot(c["omega"], c["amp_delta0"], label=name.replace("beta", "β = "))
        b.plot(c["omega"], c["amp_delta90"], label=name.replace("beta", "β = "))
    for ax, title in ((a, "(a) in phase δ = 0°"), (b, "(b) quadrature δ = 90°")):
        style(ax, "Ω (–)", "amplitude v_a (Q1/k)", title + ", η = 0.9", logy=True, fontsize=7)
    return fig


register("fig7.14", 7, "Fig 7.14: FRFs at η = 0.9 for β = 0.2 … 0.9 (δ = 0°, 90°)",
         "Dimensionless displacement amplitude for β = [0.2, 0.4, 0.6, 0.7, 0.8, 0.9] and η = 0.9. (a) in phase "
         "loading δ = 0° (b) quadrature loading δ = 90°.", draw=_draw714)(_fig714)


# ------------------------------------------------------------------------------------------ Fig 7.15


def _fig715(small):
    etas = (0.3, 0.6, 0.9)
    bgrid = np.linspace(0.8, 0.98, 5 if small else 19)
    tables, claims, consistent = {}, [], 0
    pk = {}
    for d in (0, 90):
        for e in (0.0,) + etas:
            amps = [coulomb_peak(b, e, math.radians(d), window=(0.7, 1.3), n=8 if small else 16)[1] for b in bgrid]
            pk[(d, e)] = np.array(amps)
        # bounded iff β > π/4: at Ω = 1 just below / above
        r = sweep(np.array([0.97, 1.03]) * math.pi / 4, 1.0, np.array(etas)[:, None], math.radians(d))
        st = np.asarray(r.status)
        consistent += int(np.sum((st[:, 0] != 0) & (st[:, 1] == 0)))
        tables[f"delta{d}"] = {"beta": bgrid, **{f"eta{e:g}": pk[(d, e)] for e in (0.0,) + etas}}
    claims.append(Claim("7.15-pi4", "§7.5.7, Fig 7.15", "the same inferior boundary (β = π/4 ≃ 0.78) for both the case "
                        "in phase and quadrature, to have a bounded solution",
                        "cases (η ∈ {0.3, 0.6, 0.9}, δ ∈ {0°, 90°}) unbounded at β = 0.97π/4 and bounded at 1.03π/4, "
                        "Ω = 1", consistent, thesis=6, thesis_tol=0))

    def crossing_ratio(b):
        return (coulomb_peak(b, 0.9, 0.0, window=(0.7, 1.3), n=8 if small else 16)[1]
                / coulomb_peak(b, 0.0, 0.0, window=(0.7, 1.3), n=8 if small else 16)[1] - 1.0)

    r = pk[(0, 0.9)] / pk[(0, 0.0)] - 1.0
    sgn = np.flatnonzero(np.diff(np.sign(r)) != 0)
    if sgn.size:
        bx = optimize.brentq(crossing_ratio, bgrid[sgn[0]], bgrid[sgn[0] + 1], xtol=1e-6)
    else:
        bx = math.nan
    claims.append(Claim("7.15-crossover", "§7.5.7, Fig 7.15a", "for in phase loading, a first range (0.78 ≲ β ≲ 0.85) "
                        "where the amplification increases with η, and a second (0.85 ≲ β ≲ 1) where it decreases",
                        "β where peak v_a(η = 0.9, δ = 0°) = peak v_a(η = 0)", bx, thesis=0.85, thesis_tol=0.03))
    return tables, claims


def _draw715(t):
    fig, axs = figure(2)
    for ax, d in zip(axs, (0, 90)):
        c = t[f"delta{d}"]
        for k in [k for k in c if k != "beta"]:
            ax.plot(c["beta"], c[k], "o-", ms=3, label=k.replace("eta", "η = "))
        ax.axvline(math.pi / 4, color="k", lw=0.6, ls=":")
        style(ax, "β (–)", "peak amplitude over Ω (Q1/k)", f"δ = {d}°", logy=True, fontsize=7)
    return fig


register("fig7.15", 7, "Fig 7.15: peak amplitude against β in the bounded regime (η family, δ = 0°, 90°)",
         "Dimensionless displacement amplitude vs β for in phase loading (a), and quadrature loading (b).",
         draw=_draw715)(_fig715)


# ------------------------------------------------------------------------------------------ Figs 7.16-7.17


def _fig716_717(small):
    beta = 0.9
    etas = np.linspace(0.0, 0.9, 4 if small else 10)
    tables, res = {}, {}
    for d in (0, 90):
        rows = [coulomb_peak(beta, e, math.radians(d), window=(0.1, 1.5), n=15 if small else 60) for e in etas]
        w = np.array([x[0] for x in rows])
        va = np.array([x[1] for x in rows])
        W = np.array([x[2] for x in rows])
        q = qstc.general(beta, etas, math.radians(d))
        qm = qstc.march(beta, etas, math.radians(d), n=20_000 if small else 200_000)
        res[d] = dict(w=w, va=va, W=W, q=q, qm=qm)
        tables[f"delta{d}"] = {"eta": etas, "omega_peak": w, "va": va, "W": W, "va_ratio": va / va[0], "W_ratio": W / W[0],
                               "loss_factor": W / (0.5 * va**2),
                               "va_ratio_qstc": np.asarray(q.amplitude) / float(q.amplitude[0]),
                               "W_ratio_qstc": np.asarray(q.dissipation) / float(q.dissipation[0])}
    nm = {d: newmark(np.full(2, beta), np.array([res[d]["w"][0], res[d]["w"][-1]]), np.array([0.0, etas[-1]]),
                     math.radians(d)) for d in (0, 90)}
    how = "Newmark at the two peak frequencies"
    e9 = etas[-1]
    claims = []
    for d, words_a, th_a, words_w, th_w in ((0, "the maximum vibration amplitude reduction to about 0.25", 0.25,
                                             "it decreases to a factor ~ 0.2 for in-phase loading", 0.2),
                                            (90, "while the maximum increment is about 3", 3.0,
                                             "Dissipation increases for the case δ = 90° up to a factor ~ 2.5", 2.5)):
        o, n = res[d], nm[d]
        claims += [
            Claim(f"7.16-va-{d}", "§7.5.7, Fig 7.16", words_a,
                  f"peak v_a(η = {e9:g})/peak v_a(η = 0), β = 0.9, δ = {d}° (DYN)", o["va"][-1] / o["va"][0],
                  thesis=th_a, thesis_tol=0.1 * th_a, check=n["amplitude"][1] / n["amplitude"][0], check_how=how),
            Claim(f"7.17-W-{d}", "§7.5.7, Fig 7.17a", words_w,
                  f"W(η = {e9:g})/W(η = 0) at the peak, δ = {d}° (DYN)", o["W"][-1] / o["W"][0], thesis=th_w,
                  thesis_tol=0.1 * th_w, check=n["dissipation"][1] / n["dissipation"][0], check_how=how),
        ]
    q0, q9 = res[0]["q"], res[90]["q"]
    b, e = beta, e9
    claims += [
        Claim("7.39-qstc-va90", "§7.5.7, eq 7.40", "v_a/v_a,η=0 (δ = 90°) = (√(1+β²η²) - β)/(1 - β)",
              f"QSTC amplitude ratio, δ = 90°, η = {e:g} (closed form 7.31)", float(q9.amplitude[-1] / q9.amplitude[0]),
              thesis=(math.sqrt(1 + b * b * e * e) - b) / (1 - b), thesis_tol=1e-9,
              check=float(res[90]["qm"].amplitude[-1] / res[90]["qm"].amplitude[0]),
              check_how="quasi-static march", check_tol=2e-3),
        Claim("7.41-qstc-W0", "§7.5.7, eq 7.41", "W/W_η=0 (δ = 0°) = (1 - βη²)/(1 - β²η²)",
              f"QSTC dissipation ratio, δ = 0°, η = {e:g} (closed form 7.30)", float(q0.dissipation[-1] / q0.dissipation[0]),
              thesis=(1 - b * e * e) / (1 - b * b * e * e), thesis_tol=1e-9,
              check=float(res[0]["qm"].dissipation[-1] / res[0]["qm"].dissipation[0]),
              check_how="quasi-static march", check_tol=2e-3),
        Claim("7.42-qstc-W90", "§7.5.7, eq 7.42", "W/W_η=0 (δ = 90°) = (√(1+β²η²) - β)/((1 - β)(1 + β²η²))",
              f"QSTC dissipation ratio, δ = 90°, η = {e:g} (closed form 7.33)", float(q9.dissipation[-1] / q9.dissipation[0]),
              thesis=(math.sqrt(1 + b * b * e * e) - b) / ((1 - b) * (1 + b * b * e * e)), thesis_tol=1e-9,
              check=float(res[90]["qm"].dissipation[-1] / res[90]["qm"].dissipation[0]),
              check_how="quasi-static march", check_tol=2e-3),
        Claim("7.17-loss", "§7.5.7, Fig 7.17b", "the loss factor confirms that the in-phase case is favorable",
              f"loss factor W/(½ v_a²) in phase / in quadrature at η = {e:g}",
              (res[0]["W"][-1] / res[0]["va"][-1] ** 2) / (res[90]["W"][-1] / res[90]["va"][-1] ** 2), thesis=1.0,
              relation=">"),
    ]
    return tables, claims


def _draw716(t):
    fig, axs = figure(3, w=5.0)
    for d, mk in ((0, "o"), (90, "s")):
        c = t[f"delta{d}"]
        axs[0].plot(c["eta"], c["va_ratio"], "k" + mk + "-", label=f"δ = {d}° DYN")
        axs[0].plot(c["eta"], c["va_ratio_qstc"], "k" + mk + ":", label=f"δ = {d}° QSTC")
        axs[1].plot(c["eta"], c["W_ratio"], "k" + mk + "-", label=f"δ = {d}° DYN")
        axs[1].plot(c["eta"], c["W_ratio_qstc"], "k" + mk + ":", label=f"δ = {d}° QSTC")
        axs[2].plot(c["eta"], c["loss_factor"], "k" + mk + "-", label=f"δ = {d}°")
    for ax, yl in zip(axs, ("v_a / v_a(η=0) (–)", "W / W(η=0) (–)", "loss factor W/(½ k v_a²) (–)")):
        style(ax, "η (–)", yl, fontsize=7)
    fig.tight_layout()
    return fig


register("fig7.16-7.17", 7, "Figs 7.16-7.17: peak amplitude, dissipation and loss factor against η (β = 0.9)",
         "Fig 7.16: the ratio between the dimensionless displacement amplitude and the respective but with constant "
         "normal load, for δ = 0° (circle) and δ = 90° (square), β = 0.9; dotted: quasi-static, solid: dynamic. "
         "Fig 7.17: (a) the same for the dissipation, (b) the loss factor ξ = W/(½ k v_a²) versus η.",
         draw=_draw716)(_fig716_717)
