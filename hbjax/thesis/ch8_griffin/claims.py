r"""Chapter 8 (Griffin damper with a varying normal load): the figures and their claims.

Model :func:`hbjax.models.griffin` (m = k = Q1 = 1, ζ = 0.1, k_d/k = 1.5 unless stated); amplitudes are the
first-harmonic amplitude |v_1| of the mass (the thesis's ṽ, units Q1/k). Full settings balance H = 5 harmonics
(|v_1| within 2e-4 of a Newmark integration with 2048 steps per period, and of H = 15), H = 9 at k_d/k = 10
(checked against H = 13); small settings H = 3 and coarser grids. Every extremum is located as an extremum
(:mod:`.peaks`); Fig 8.10's on the main resonance (:func:`.peaks.main_window`).
"""

from __future__ import annotations

import numpy as np
from scipy import optimize

from ..._solve import solve
from ...models.griffin import griffin
from ..registry import Claim, figure, register, style
from .peaks import (
    MAIN_FRACTION,
    curve_minimum,
    griffin_beta_opt,
    newmark_h1,
    peak_at,
    peak_scan,
    ratio_extremum,
    stuck_peak,
)

__all__ = ["settings", "ratio_over_omega"]

LOADS = (("η = 0", 0.0, 0.0), ("η = 0.9, δ = 0°", 0.9, 0.0), ("η = 0.9, δ = 90°", 0.9, np.pi / 2))


def settings(small: bool) -> dict:
    """Harmonics and grid sizes of chapter 8 (full or small/CI)."""
    if small:
        return {"H": 3, "n_beta": 7, "kds": (0.1, 10.0), "n_beta10": 6, "nm_steps": 512, "H10": 3, "H10_conv": 5}
    return {"H": 5, "n_beta": 40, "kds": (0.1, 0.3, 1.0, 3.0, 10.0), "n_beta10": 24, "nm_steps": 1024, "H10": 9,
            "H10_conv": 13}


def _nm_ratio(beta, wa, wb, kw_a, kw_b, steps):
    kw_a, kw_b = ({k: v for k, v in kw.items() if k != "main"} for kw in (kw_a, kw_b))
    a = newmark_h1(beta, wa, steps_per_period=steps, **kw_a)
    b = newmark_h1(beta, wb, steps_per_period=steps, **kw_b)
    return a[0] / b[0]


# ------------------------------------------------------------------------------------------ Fig 8.3


def _fig83(small):
    st = settings(small)
    betas = (0.2, 0.6, 1.5, 2.5, 4.0)
    cols, peaks = {}, []
    for b in betas:
        p = peak_at(b, harmonics=st["H"], eta=0.9, delta=np.pi / 2)
        peaks.append(p)
        cols[f"omega_{b:g}"], cols[f"h1_{b:g}"] = p.branch.omega, p.branch.harmonic_amplitude(0, 1)
    ok = all(int(p.status) == 0 and p.branch.ok for p in peaks)
    w0, w4 = float(peaks[0].omega), float(peaks[-1].omega)
    nm = newmark_h1(4.0, w4, eta=0.9, delta=np.pi / 2, steps_per_period=st["nm_steps"])[0]
    a4 = float(peaks[-1].amplitude)
    claims = [
        Claim("8.3-omega-free", "§8.4.1, Fig 8.3", "the resonance peak shifts from Ω_f = 1 …",
              "peak frequency Ω_f at β = 0.2 (η = 0.9, δ = 90°)", w0, thesis=1.0, thesis_tol=0.05,
              note=f"every branch .ok: {ok}"),
        Claim("8.3-omega-stuck", "§8.4.1, Fig 8.3", "… to Ω_f ≃ 1.6, approximately √(1 + k_d/k) ≃ 1.58",
              "peak frequency Ω_f at β = 4", w4, thesis=1.58, thesis_tol=0.02,
              note=f"the stuck system's resonance is √(K - 2ζ²) = {stuck_peak()[1]:.4f}; β = 4 still slips"),
        Claim("8.3-peak-nm", "§8.4.1, Fig 8.3", "FRF (HB) at β = 4", "peak |v_1| at β = 4 (Q1/k)", a4,
              check=nm, check_how=f"Newmark at the peak frequency ({st['nm_steps']} steps/period)", check_tol=5e-3),
    ]
    return {"frf": cols}, claims


def _draw83(t):
    fig, (ax,) = figure()
    c = t["frf"]
    for k in [k for k in c if k.startswith("omega_")]:
        b = k.split("_", 1)[1]
        ax.plot(c[k], c[f"h1_{b}"], label=f"β = {b}")
    style(ax, r"$\Omega_f = \omega/\sqrt{k/m}$ (–)", r"$\tilde v = |v_1| k/Q_1$ (–)")
    return fig


register("fig8.3", 8, "Fig 8.3: FRFs for k_d/k = 1.5, η = 0.9, δ = 90°, ζ = 0.1",
         "FRF for k_d/k = 1.5, η = 0.9, ζ = 0.1, β = [0.2 - 0.6 - 1.5 - 2.5 - 4]", draw=_draw83)(_fig83)


# ------------------------------------------------------------------------------ Figs 8.4-8.6 (ratios in Ω)


def ratio_over_omega(branch_a, branch_b, model_a, model_b, H, kind: str, window=(0.3, 2.4)):
    """Extremum over Ω of |v_1|_a(Ω)/|v_1|_b(Ω) of two FRFs: bracketed on a fine interpolated grid, refined by
    bounded Brent on exact HB solves (Newton at fixed Ω from the nearest branch point). ``(omega, ratio, grid,
    ratios on the grid)``."""
    grid = np.linspace(*window, 800)

    def interp(br):
        o = np.argsort(br.omega)
        return np.interp(grid, np.asarray(br.omega)[o], np.asarray(br.harmonic_amplitude(0, 1))[o])

    r = interp(branch_a) / interp(branch_b)
    sgn = 1.0 if kind == "min" else -1.0
    k = int(np.argmin(sgn * r))

    def h1(br, m, w):
        i = int(np.argmin(np.abs(br.omega - w)))
        s = solve(m, w, H, guess=br.X[i], warn=False)
        return float(s.harmonic_amplitude(0, 1)) if int(s.status) == 0 else np.nan

    f = lambda w: sgn * h1(branch_a, model_a, w) / h1(branch_b, model_b, w)  # noqa: E731
    res = optimize.minimize_scalar(f, bounds=(grid[max(k - 2, 0)], grid[min(k + 2, grid.size - 1)]),
                                   method="bounded", options={"xatol": 1e-6})
    return float(res.x), float(sgn * res.fun), grid, r


def _ratio_family(params, ref_params, H):
    """FRFs (from the peak continuations) of several loadings and of the reference loading at β = 1.1."""
    out = []
    for p in list(params) + [ref_params]:
        pk = peak_at(1.1, harmonics=H, **p)
        out.append((griffin(beta=1.1, **p), pk.branch))
    return out[:-1], out[-1]


def _fig84_86(small):
    st = settings(small)
    H, steps = st["H"], st["nm_steps"]
    tables, claims = {}, []
    cases = {
        "fig84": ("δ", [dict(eta=0.9, delta=np.radians(d)) for d in (0, 10, 30, 50, 70, 90)]),
        "fig85": ("η, δ = 0°", [dict(eta=e, delta=0.0) for e in (0.3, 0.6, 0.9)]),
        "fig86": ("η, δ = 90°", [dict(eta=e, delta=np.pi / 2) for e in (0.3, 0.6, 0.75, 0.9)]),
    }
    ref = dict(eta=0.0, delta=0.0)
    ext = {}
    for name, (_label, params) in cases.items():
        fam, (mref, bref) = _ratio_family(params, ref, H)
        cols = {}
        for p, (m, br) in zip(params, fam):
            tag = f"eta{p['eta']:g}_delta{np.degrees(p['delta']):.0f}"
            w_hi, r_hi, grid, r = ratio_over_omega(br, bref, m, mref, H, "max")
            w_lo, r_lo, _, _ = ratio_over_omega(br, bref, m, mref, H, "min")
            cols["omega"], cols[tag] = grid, r
            ext[(name, tag)] = (w_hi, r_hi, w_lo, r_lo, p)
        tables[name] = cols
    # Fig 8.4b: quadrature at η = 0.9: increment ~60 %, decrement after the peak ~10 %
    w_hi, r_hi, w_lo, r_lo, p = ext[("fig84", "eta0.9_delta90")]
    nm_hi = _nm_ratio(1.1, w_hi, w_hi, p, ref, steps)
    nm_lo = _nm_ratio(1.1, w_lo, w_lo, p, ref, steps)
    how = f"Newmark ratio at the same Ω ({steps} steps/period)"
    claims += [
        Claim("8.4-quad-max", "§8.4.1, Fig 8.4b", "for quadrature loading the displacement increment is around 60%",
              f"max over Ω of ṽ/ṽ(η=0), δ = 90°, η = 0.9, β = 1.1 (at Ω_f = {w_hi:.3f})", r_hi, thesis=1.60,
              thesis_tol=0.1, check=nm_hi, check_how=how),
        Claim("8.4-quad-min", "§8.4.1, Fig 8.4b", "while the decrement after the peak is only of the 10%",
              f"min over Ω of ṽ/ṽ(η=0), δ = 90° (at Ω_f = {w_lo:.3f})", r_lo, thesis=0.90, thesis_tol=0.05,
              check=nm_lo, check_how=how),
    ]
    # Fig 8.5b: in phase, η changes the response within ±5 %
    dev = []
    for tag in ("eta0.3_delta0", "eta0.6_delta0", "eta0.9_delta0"):
        w_hi, r_hi, w_lo, r_lo, p = ext[("fig85", tag)]
        dev += [(abs(r_hi - 1), w_hi, p), (abs(r_lo - 1), w_lo, p)]
    d, w, p = max(dev, key=lambda x: x[0])
    nm = _nm_ratio(1.1, w, w, p, ref, steps)
    claims.append(Claim("8.5-inphase-band", "§8.4.1, Fig 8.5b",
                        "for in-phase loading η has a little influence, a variation within ±5%",
                        f"max over Ω and η of |ṽ/ṽ(η=0) - 1|, δ = 0° (η = {p['eta']:g}, Ω_f = {w:.3f})", d,
                        thesis=0.05, relation="<", check=abs(nm - 1), check_how=how + ", |ratio - 1|",
                        check_tol=2e-3, check_abs=True))
    # Fig 8.6b: quadrature: +60 % near resonance, -15 % afterwards
    w_hi, r_hi, w_lo, r_lo, p = ext[("fig86", "eta0.9_delta90")]
    claims += [
        Claim("8.6-quad-max", "§8.4.1, Fig 8.6b", "the increment in vibration can be around 60% in the zone of the "
              "system resonance", f"max over Ω of ṽ/ṽ(η=0), δ = 90°, η = 0.9 (Ω_f = {w_hi:.3f})", r_hi,
              thesis=1.60, thesis_tol=0.1, check=_nm_ratio(1.1, w_hi, w_hi, p, ref, steps), check_how=how),
        Claim("8.6-quad-min", "§8.4.1, Fig 8.6b", "whereas afterwards a decrement of 15% can be reached",
              f"min over Ω of ṽ/ṽ(η=0), δ = 90°, η = 0.9 (Ω_f = {w_lo:.3f})", r_lo, thesis=0.85, thesis_tol=0.05,
              check=_nm_ratio(1.1, w_lo, w_lo, p, ref, steps), check_how=how),
    ]
    return tables, claims


def _draw84_86(t):
    fig, axs = figure(3, 1, w=5.2)
    for ax, (name, title) in zip(axs, [("fig84", "Fig 8.4b: δ sweep, η = 0.9"), ("fig85", "Fig 8.5b: η, δ = 0°"),
                                       ("fig86", "Fig 8.6b: η, δ = 90°")]):
        c = t[name]
        for k in [k for k in c if k != "omega"]:
            ax.plot(c["omega"], c[k], label=k.replace("eta", "η=").replace("_delta", ", δ=") + "°")
        ax.axhline(1.0, color="k", lw=0.6, ls=":")
        style(ax, r"$\Omega_f$ (–)", r"$\tilde v/\tilde v_{\eta=0}$ (–)", title + ", β = 1.1", fontsize=7)
    return fig


register("fig8.4-8.6", 8, "Figs 8.4b, 8.5b, 8.6b: ratio to constant normal load against Ω (β = 1.1)",
         "Fig 8.4: FRF for k_d/k = 1.5, η = 0.9, ζ = 0.1, β = 1.1, δ = [0° - 10° - 30° - 50° - 70° - 90°]; Fig 8.5: "
         "δ = 0°, η = [0 - 0.3 - 0.6 - 0.9]; Fig 8.6: δ = 90°, η = [0 - 0.3 - 0.6 - 0.75 - 0.9]",
         draw=_draw84_86)(_fig84_86)


# ------------------------------------------------------------------------------------------ Fig 8.7


def _curves(betas, H, kd, main=False):
    out = {}
    for name, eta, delta in LOADS:
        kw = dict(kd_over_k=kd, eta=eta, delta=delta, **({"main": True} if main else {}))
        out[name] = (kw, *peak_scan(betas, harmonics=H, **kw))
    return out


def _fig87(small):
    st = settings(small)
    H, steps = st["H"], st["nm_steps"]
    betas = np.geomspace(0.2, 12.0, st["n_beta"])
    cur = _curves(betas, H, 1.5)
    kw0, pk0, w0, a0, ok0 = cur["η = 0"]
    kwi, pki, wi, ai, oki = cur["η = 0.9, δ = 0°"]
    kwq, pkq, wq, aq, okq = cur["η = 0.9, δ = 90°"]
    all_ok = bool(np.all(ok0) and np.all(oki) and np.all(okq))
    claims = []
    # β_opt, η = 0, at H (Brent on warm-started exact peaks); check: vertex of the parabola in log β through
    # three peaks from fresh continuations at β_opt·e^{-h}, β_opt, β_opt·e^{h}
    b_opt, p_opt, w_opt = curve_minimum(betas, pk0, harmonics=H, kw=kw0)
    hstep = 0.02
    u3 = np.log(b_opt) + np.array([-hstep, 0.0, hstep])
    P3 = np.array([float(peak_at(np.exp(u), harmonics=H, **kw0).amplitude) for u in u3])
    vertex = float(np.exp(u3[1] - hstep * (P3[2] - P3[0]) / (2 * (P3[2] - 2 * P3[1] + P3[0]))))
    claims.append(Claim("8.7-beta-opt", "§8.4.1, Fig 8.7a; §8.5", "reaches a minimum near β ≃ 1 … β_opt = 1 "
                        "(where predicted by Griffin for constant normal load)",
                        f"β_opt (η = 0, H = {H}): argmin of the peak |v_1| over β (peak {p_opt:.5f})", b_opt,
                        thesis=1.0, thesis_tol=0.1, check=vertex,
                        check_how="parabola vertex through 3 peaks from fresh continuations (β_opt e^{±0.02})",
                        check_tol=1e-3))
    # β_opt at one harmonic (the thesis's HB) against Griffin's closed form
    pk1 = [peak_at(b, harmonics=1, **kw0) for b in betas[max(int(np.argmin(a0)) - 2, 0):int(np.argmin(a0)) + 3]]
    sub = betas[max(int(np.argmin(a0)) - 2, 0):int(np.argmin(a0)) + 3]
    b1, p1, _ = curve_minimum(sub, pk1, harmonics=1, kw=kw0)
    bg, pg = griffin_beta_opt()
    claims += [
        Claim("8.7-beta-opt-H1", "§8.4.1, Fig 8.7a", "β_opt = 1 with single-harmonic HB (the thesis's method)",
              "β_opt (η = 0, H = 1)", b1, thesis=1.0, thesis_tol=0.1, check=bg,
              check_how="Griffin (1980) closed-form describing function, scipy only", check_tol=1e-5),
        Claim("8.7-peak-opt-H1", "§8.4.1, Fig 8.7a", "peak amplitude at the optimum (not stated)",
              "min over β of the peak |v_1| (η = 0, H = 1)", p1, check=pg,
              check_how="Griffin (1980) closed form", check_tol=1e-8),
    ]
    # stuck resonance, η = 0 at the largest β
    A_st, w_st = stuck_peak()
    claims += [
        Claim("8.7-stuck-peak", "§8.4.1, Fig 8.7a", "the peak remains stuck at the same value (≃ 3) for all β",
              f"peak |v_1| at β = {betas[-1]:g}, η = 0", a0[-1], thesis=3.0, thesis_tol=0.5, check=A_st,
              check_how="closed form 1/(2ζ√(1 + k_d/k - ζ²)) of the stuck linear system", check_tol=1e-6),
        Claim("8.7-stuck-omega", "§8.4.1, Fig 8.3/8.7", "the natural frequency of the system when the damper sticks, "
              "Ω_f = √(1 + k_d/k) ≃ 1.58", f"peak frequency at β = {betas[-1]:g}, η = 0", w0[-1], thesis=1.58,
              thesis_tol=0.01, check=w_st, check_how="closed form √(1 + k_d/k - 2ζ²)", check_tol=1e-6),
        Claim("8.7-collapse", "§8.4.1, Fig 8.7", "Above β = 11, all the curves collapse to the stick system response",
              f"max over the η = 0.9 curves of |P/P_stuck - 1| at β = {betas[-1]:g}",
              max(abs(ai[-1] / A_st - 1), abs(aq[-1] / A_st - 1)), thesis=0.01, relation="<"),
    ]
    # extremal ratios, located as extrema
    mn = ratio_extremum(betas, pki, pk0, "min", harmonics=H, kw_a=kwi, kw_b=kw0)
    mx = ratio_extremum(betas, pkq, pk0, "max", harmonics=H, kw_a=kwq, kw_b=kw0)
    how = f"Newmark |v_1| ratio at (β*, Ω*) of both peaks ({steps} steps/period)"
    nm_mn = _nm_ratio(mn["beta"], mn["omega_a"], mn["omega_b"], kwi, kw0, steps)
    nm_mx = _nm_ratio(mx["beta"], mx["omega_a"], mx["omega_b"], kwq, kw0, steps)
    claims += [
        Claim("8.7-inphase-min", "§8.4.1, Fig 8.7b", "the decrement can be larger than 30% for β around 5",
              f"min over β of P(η=0.9, δ=0°)/P(η=0) (status {mn['status']}, interior {mn['interior']})", mn["ratio"],
              thesis=0.70, relation="<", check=nm_mn, check_how=how),
        Claim("8.7-inphase-min-beta", "§8.4.1, Fig 8.7b; Fig 8.8", "… for β around 5",
              "β of that minimum", mn["beta"], thesis=5.0, thesis_tol=1.0, check=1.5 * A_st,
              check_how="k_d·A_stuck, where the η = 0 peak enters full stick (the ratio's kink)", check_tol=1e-4),
        Claim("8.7-quad-max", "§8.4.1, Fig 8.7b", "for quadrature loading the vibration amplitude increases near the "
              "minimum, with an increment that is around the 25%",
              f"max over β of P(η=0.9, δ=90°)/P(η=0) (status {mx['status']}, interior {mx['interior']})", mx["ratio"],
              thesis=1.25, thesis_tol=0.05, check=nm_mx, check_how=how),
        Claim("8.7-quad-max-beta", "§8.4.1, Fig 8.7b", "… near the minimum (β_opt = 1)", "β of that maximum",
              mx["beta"], thesis=1.0, thesis_tol=0.3),
    ]
    # §8.5: the optimum β is not affected by the normal load variation
    bi, _, _ = curve_minimum(betas, pki, harmonics=H, kw=kwi)
    bq, _, _ = curve_minimum(betas, pkq, harmonics=H, kw=kwq)
    claims += [
        Claim("8.7-opt-inphase", "§8.5", "the minimum of the optimization curve seems not affected by the normal load "
              "variation", "β_opt(η = 0.9, δ = 0°) / β_opt(η = 0)", bi / b_opt, thesis=1.0, thesis_tol=0.1),
        Claim("8.7-opt-quad", "§8.5", "(same, quadrature)", "β_opt(η = 0.9, δ = 90°) / β_opt(η = 0)", bq / b_opt,
              thesis=1.0, thesis_tol=0.1, note=f"every peak converged and every branch .ok: {all_ok}"),
    ]
    tables = {"curves": {"beta": betas, "peak_eta0": a0, "omega_eta0": w0, "peak_inphase": ai, "omega_inphase": wi,
                         "peak_quad": aq, "omega_quad": wq},
              "extrema": {"kind": np.array([0, 1]), "beta": np.array([mn["beta"], mx["beta"]]),
                          "ratio": np.array([mn["ratio"], mx["ratio"]])}}
    return tables, claims


def _draw87(t):
    fig, (a, b) = figure(2)
    c, e = t["curves"], t["extrema"]
    for key, lab, mk in (("peak_eta0", "η = 0", "^-"), ("peak_inphase", "η = 0.9, δ = 0°", "*-"),
                         ("peak_quad", "η = 0.9, δ = 90°", "o-")):
        a.plot(c["beta"], c[key], mk, ms=4, label=lab)
        if key != "peak_eta0":
            b.plot(c["beta"], c[key] / c["peak_eta0"], mk, ms=4, label=lab)
    b.plot(e["beta"], e["ratio"], "kx", ms=9, label="extrema (Brent)")
    for ax, yl in ((a, r"peak $\tilde v$ (–)"), (b, r"$\tilde v/\tilde v_{\eta=0}$ (–)")):
        style(ax, r"$\beta = fN_0/Q_1$ (–)", yl, logx=True)
    return fig


register("fig8.7", 8, "Fig 8.7: peak amplitude against β (k_d/k = 1.5) and its ratio to η = 0",
         "(a) Displacement amplitude against β for k_d/k = 1.5 (b) v/v_{η=0} plotted versus β",
         draw=_draw87, version=3)(_fig87)


# ------------------------------------------------------------------------------------------ Fig 8.8


def _fig88(small):
    from ...timeint.newmark import newmark_transient

    st = settings(small)
    w = 1.5
    tables, claims, amp, diss = {}, [], {}, {}
    for d in (0, 90):
        m = griffin(beta=5.0, eta=0.9, delta=np.radians(d))
        hist = newmark_transient(m, w, n_periods=25 if small else 60, steps_per_period=256)
        a_nm, W, _ = newmark_h1(5.0, w, eta=0.9, delta=np.radians(d), steps_per_period=st["nm_steps"])
        sol = solve(m, w, st["H"], warn=False)
        amp[d], diss[d] = (a_nm, float(sol.harmonic_amplitude(0, 1))), W
        t, v, T = np.asarray(hist.t), np.asarray(hist.x[:, 0]), np.asarray(hist.T[:, 0])
        tables[f"delta{d}"] = {"t": t[::4], "v": v[::4]}  # the transient, 64 samples per period
        tables[f"loop{d}"] = {"v": v[-256:], "T": T[-256:]}  # the last period, 256 samples
    claims += [
        Claim("8.8-amp", "§8.4.1, Fig 8.8a-b", "the mass reaches a steady state with a higher amplitude for δ = 90°",
              "|v_1|(δ = 90°)/|v_1|(δ = 0°), β = 5, η = 0.9, Ω_f = 1.5 (HB)", amp[90][1] / amp[0][1], thesis=1.0,
              relation=">", check=amp[90][0] / amp[0][0], check_how="Newmark steady states", check_tol=5e-3),
        Claim("8.8-diss", "§8.4.1, Fig 8.8c-d", "the hysteresis loops show a higher dissipation for δ = 0° than for 90°",
              "dissipation per cycle W(δ = 0°)/W(δ = 90°) (Newmark)", diss[0] / diss[90], thesis=1.0, relation=">"),
    ]
    return tables, claims


def _draw88(t):
    fig, axs = figure(2, 2, w=5.5, h=3.4)
    for col, d in enumerate((0, 90)):
        c, loop = t[f"delta{d}"], t[f"loop{d}"]
        axs[col].plot(c["t"], c["v"], lw=0.6)
        axs[col].set_title(f"δ = {d}°: mass displacement v (Q1/k)")
        axs[col].set_xlabel("time (√(m/k))")
        axs[2 + col].plot(loop["v"], loop["T"])
        axs[2 + col].set_xlabel("v (Q1/k)")
        axs[2 + col].set_ylabel("damper force (Q1)")
        axs[2 + col].set_title("last period")
    fig.tight_layout()
    return fig


register("fig8.8", 8, "Fig 8.8: Newmark transients and damper loops, β = 5, η = 0.9 (Ω_f = 1.5)",
         "(a-b) Dimensionless displacement of the mass against the time for k_d/k = 1.5, η = 0.9, β = 5, δ = 0° and "
         "δ = 90°. (c-d) For the same simulations, phase plot for the damper.", draw=_draw88, version=2)(_fig88)


# ------------------------------------------------------------------------------------------ Fig 8.9


def _fig89(small):
    st = settings(small)
    w = 0.05
    betas = np.geomspace(0.05, 12.0, 8 if small else 30)
    cols = {"beta": betas}
    for name, eta, delta in LOADS:
        vals = []
        for b in betas:
            s = solve(griffin(beta=float(b), eta=eta, delta=delta), w, st["H"], warn=False)
            vals.append(float(s.harmonic_amplitude(0, 1)) if int(s.status) == 0 else np.nan)
        cols[name] = np.array(vals)
    k1 = int(np.argmin(np.abs(betas - 1.0)))
    stuck = 1.0 / 2.5
    spread = max(abs(cols[n][k1] / stuck - 1) for n, _, _ in LOADS)
    nm = newmark_h1(float(betas[k1]), w, eta=0.9, delta=0.0, steps_per_period=4 * st["nm_steps"])[0]
    claims = [
        Claim("8.9-stuck", "§8.4.2, Fig 8.9", "near β = 1 all the curves approach ṽ = 0.4, the static solution when "
              "the damper sticks", f"max over the three loadings of |ṽ/0.4 - 1| at Ω_f = 0.05, β = {betas[k1]:.3g}",
              spread, thesis=0.05, relation="<"),
        Claim("8.9-same", "§8.4.2, Fig 8.9", "the β dependence towards the stick quasi-static value is the same for "
              "constant normal load and in-phase loading", "max over β of |ṽ(η = 0.9, δ = 0°)/ṽ(η = 0) - 1|, "
              "Ω_f = 0.05", float(np.nanmax(np.abs(cols["η = 0.9, δ = 0°"] / cols["η = 0"] - 1))), thesis=0.05,
              relation="<"),
        Claim("8.9-nm", "§8.4.2, Fig 8.9", "quasi-static response, in-phase loading",
              f"ṽ at Ω_f = 0.05, β = {betas[k1]:.3g}, η = 0.9, δ = 0° (HB)", cols["η = 0.9, δ = 0°"][k1], check=nm,
              check_how="Newmark at Ω_f = 0.05", check_tol=5e-3),
    ]
    return {"quasi_static": cols}, claims


def _draw89(t):
    fig, (ax,) = figure()
    c = t["quasi_static"]
    for (name, _, _), mk in zip(LOADS, ("^-", "*-", "o-")):
        ax.plot(c["beta"], c[name], mk, ms=4, label=name)
    ax.axhline(0.4, color="k", lw=0.6, ls=":", label="stuck 1/(1 + k_d/k)")
    style(ax, r"$\beta$ (–)", r"$\tilde v$ at $\Omega_f = 0.05$ (–)", logx=True)
    return fig


register("fig8.9", 8, "Fig 8.9: quasi-static displacement against β (Ω_f = 0.05)",
         "Quasi-static displacement as a function of β. Triangle marker for η = 0, asterisk marker for in-phase "
         "loading η = 0.9, dot marker for quadrature loading η = 0.9.", draw=_draw89, version=2)(_fig89)


# ------------------------------------------------------------------------------------------ Fig 8.10


#: β of the highest full-range FRF peak at k_d/k = 10, δ = 90° (the superharmonic resonance of the H = 5 run)
BETA_SUPER = 0.948


def _ratio_at(beta, H, kw_a, kw_b):
    """P_a(β)/P_b(β) from fresh (main-window) peaks at H harmonics."""
    return float(peak_at(beta, harmonics=H, **kw_a).amplitude) / float(peak_at(beta, harmonics=H, **kw_b).amplitude)


def _superharmonic(st, small):
    """The highest FRF peak over the whole range at k_d/k = 10, δ = 90°, β = 0.948, at H10 and H10_conv (small:
    at H10 only, not converged there, and no Newmark check)."""
    kw = dict(kd_over_k=10.0, eta=0.9, delta=np.pi / 2)
    p = peak_at(BETA_SUPER, harmonics=st["H10"], **kw)
    q = p if small else peak_at(BETA_SUPER, harmonics=st["H10_conv"], **kw)
    nm = None if small else newmark_h1(BETA_SUPER, float(q.omega), steps_per_period=st["nm_steps"], **kw)[0]
    main = peak_at(BETA_SUPER, harmonics=st["H10"], main=True, **kw)
    return p, q, nm, main


def _fig810(small):
    st = settings(small)
    steps = st["nm_steps"]
    rows, claims, all_ok = [], [], True
    for kd in st["kds"]:
        H = st["H10"] if kd >= 10 else st["H"]
        betas = np.geomspace(0.3, 12.0, st["n_beta10"]) * max(1.0, kd / 1.5) ** 0.5
        cur = _curves(betas, H, kd, main=True)
        kw0, pk0, _, _, ok0 = cur["η = 0"]
        kwi, pki, _, _, oki = cur["η = 0.9, δ = 0°"]
        kwq, pkq, _, _, okq = cur["η = 0.9, δ = 90°"]
        ok = bool(np.all(ok0) and np.all(oki) and np.all(okq))
        all_ok &= ok
        mn = ratio_extremum(betas, pki, pk0, "min", harmonics=H, kw_a=kwi, kw_b=kw0)
        mx = ratio_extremum(betas, pkq, pk0, "max", harmonics=H, kw_a=kwq, kw_b=kw0)
        rows.append((kd, mx["ratio"], mn["ratio"], mx["beta"], mn["beta"], ok, mx["interior"], mn["interior"], H))
        if kd == 10.0:
            how = f"Newmark |v_1| ratio at (β*, Ω*) of both peaks ({steps} steps/period)"
            Hc = st["H10_conv"]
            conv = f"the same ratio at H = {Hc} (fresh main-resonance peaks at the same β*): convergence in H"
            win = f"main resonance, Ω_f ≥ {MAIN_FRACTION:g} Ω_f(H = 1 peak); H = {H}"
            claims += [
                Claim("8.10-quad-kd10", "§8.4.2, Fig 8.10", "a large increment for quadrature loading that seems to "
                      "saturate when k_d/k → 10 just over the 40%",
                      f"max over β of P(δ=90°)/P(η=0) at k_d/k = 10 ({win}; β* = {mx['beta']:.3g}, "
                      f"Ω_f* = {mx['omega_a']:.3f}; branches .ok: {ok})", mx["ratio"], thesis=1.42, thesis_tol=0.05,
                      check=_nm_ratio(mx["beta"], mx["omega_a"], mx["omega_b"], kwq, kw0, steps), check_how=how),
                Claim("8.10-quad-kd10-H", "§8.4.2, Fig 8.10", "(the same, converged in the number of harmonics)",
                      f"P(δ=90°)/P(η=0) at k_d/k = 10, β* = {mx['beta']:.3g}, H = {H}", mx["ratio"],
                      check=_ratio_at(mx["beta"], Hc, kwq, kw0), check_how=conv),
                Claim("8.10-inphase-kd10", "§8.4.2, Fig 8.10", "for in-phase loading a decrement of 40% when k_d/k → 10",
                      f"min over β of P(δ=0°)/P(η=0) at k_d/k = 10 ({win}; β* = {mn['beta']:.3g})", mn["ratio"],
                      thesis=0.60, thesis_tol=0.05,
                      check=_nm_ratio(mn["beta"], mn["omega_a"], mn["omega_b"], kwi, kw0, steps), check_how=how),
                Claim("8.10-inphase-kd10-H", "§8.4.2, Fig 8.10", "(the same, converged in the number of harmonics)",
                      f"P(δ=0°)/P(η=0) at k_d/k = 10, β* = {mn['beta']:.3g}, H = {H}", mn["ratio"],
                      check=_ratio_at(mn["beta"], Hc, kwi, kw0), check_how=conv),
            ]
            # the thesis's own method (one harmonic) on the same window: where its 40 % may come from
            kw1q, kw10 = ({k: v for k, v in kw.items() if k != "main"} for kw in (kwq, kw0))
            mx1 = ratio_extremum(betas, peak_scan(betas, harmonics=1, **kw1q)[0], peak_scan(betas, harmonics=1, **kw10)[0],
                                 "max", harmonics=1, kw_a=kw1q, kw_b=kw10)
            claims.append(Claim("8.10-quad-kd10-H1", "§8.4.2, Fig 8.10", "a large increment for quadrature loading that "
                                "seems to saturate when k_d/k → 10 just over the 40%",
                                f"max over β of P(δ=90°)/P(η=0) at k_d/k = 10, H = 1 (the thesis's HB; β* = "
                                f"{mx1['beta']:.3g}, Ω_f* = {mx1['omega_a']:.3f})", mx1["ratio"], thesis=1.42,
                                thesis_tol=0.05, note="one harmonic has the main resonance only"))
            p, q, nm, main = _superharmonic(st, small)
            claims.append(Claim(
                "8.10-super-kd10", "§8.4.2, Fig 8.10", "(not in the thesis: one harmonic cannot show it)",
                f"highest FRF peak |v_1| over Ω_f ∈ (0.2, 5.3) at k_d/k = 10, δ = 90°, η = 0.9, β = {BETA_SUPER}, "
                f"H = {H if small else Hc}: a superharmonic resonance at Ω_f = {float(q.omega):.3f} (H = {H}: "
                f"{float(p.amplitude):.5f} "
                f"at Ω_f = {float(p.omega):.4f}; the main resonance there: {float(main.amplitude):.4f} at "
                f"Ω_f = {float(main.omega):.3f})", float(q.amplitude),
                check=nm, check_how=f"Newmark at the same Ω_f ({steps} steps/period)",
                note="small size: H = 3 does not converge this resonance (no check)" if small else ""))
        if kd == 0.1:
            claims.append(Claim("8.10-kd0", "§8.4.2, Fig 8.10", "for k_d/k → 0 both the ratios go to 1",
                                "max(|max ratio - 1|, |min ratio - 1|) at k_d/k = 0.1",
                                max(abs(mx["ratio"] - 1), abs(mn["ratio"] - 1)), thesis=0.05, relation="<"))
    claims.append(Claim("8.10-ok", "§8.4.2, Fig 8.10", "(every FRF of the figure traced to its end)",
                        "number of (k_d/k, loading) cells with a failed branch or peak", sum(not r[5] for r in rows),
                        thesis=0.0, thesis_tol=0.0))
    r = np.array(rows, dtype=float)
    return {"extrema": {"kd_over_k": r[:, 0], "max_ratio_quad": r[:, 1], "min_ratio_inphase": r[:, 2],
                        "beta_max": r[:, 3], "beta_min": r[:, 4], "ok": r[:, 5].astype(int),
                        "harmonics": r[:, 8].astype(int)}}, claims


def _draw810(t):
    fig, (ax,) = figure()
    c = t["extrema"]
    ax.plot(c["kd_over_k"], c["max_ratio_quad"], "ro-", label="δ = 90°, max")
    ax.plot(c["kd_over_k"], c["min_ratio_inphase"], "bs-", label="δ = 0°, min")
    ax.axhline(1.0, color="k", lw=0.6, ls=":")
    style(ax, r"$k_d/k$ (–)", r"$(\tilde v/\tilde v_{\eta=0})_{max/min}$ (–)", logx=True)
    return fig


register("fig8.10", 8, "Fig 8.10: extreme peak ratios against k_d/k (η = 0.9)",
         "The ratio v/v_{η=0} is plotted versus the ratio k_d/k. The red solid line (circle markers) refers to δ = 90° "
         "and reports (v/v_{η=0})_max, the blue solid line (square markers) refers to δ = 0° and reports "
         "(v/v_{η=0})_min.", draw=_draw810, version=3,
         remark="Every peak of this figure is the main (fundamental) resonance peak, the one the thesis's "
                "one-harmonic HB computes: the FRF is searched on Ω_f ≥ 0.75 Ω_f1 (Ω_f1: the one-harmonic peak "
                "frequency; griffin_peaks.main_window). Over the whole range, the highest FRF peak at k_d/k = 10, "
                "δ = 90°, β ≈ 0.95 is a superharmonic resonance at Ω_f ≈ 0.58 (claim 8.10-super-kd10: 0.9971 at "
                "H = 13, 0.9970 at H = 9, 0.9865 at H = 5; Newmark 0.9975), driven by the varying normal load, far "
                "above the main peak (0.346 at Ω_f = 1.84); taking it gave the earlier ratio 3.09 (H = 5, against "
                "Newmark's 2.94). H = 9 at k_d/k = 10 (checked against H = 13), H = 5 below. On the main resonance "
                "the quadrature maximum at k_d/k = 10 is 1.168 (β* = 1.80), not the thesis's ≈ 1.42; one harmonic "
                "(the thesis's method) gives 1.44 at β ≈ 1: the thesis's 40 % is the single-harmonic truncation. "
                "Peaks are guarded by hb.studies.peak (method = 'bracketed'): where the extended-system refinement "
                "fails at a stick-slip kink (e.g. k_d/k = 10, δ = 0°, β = 12.8: it ended at 0.086, Ω_f = 0.997, "
                "below the branch's 0.855 at 3.165), the highest branch maximum is located by golden-section search "
                "over Ω_f on exact solves.")(_fig810)


# ------------------------------------------------------------------------ one harmonic (the thesis's HB)


def _single_harmonic(small):
    """The extremal ratios of Figs 8.4b/8.6b and 8.7b with one harmonic, the thesis's HB (§8.3.2)."""
    H = 1
    ref, quad, inph = dict(eta=0.0, delta=0.0), dict(eta=0.9, delta=np.pi / 2), dict(eta=0.9, delta=0.0)
    (fam,), (mref, bref) = _ratio_family([quad], ref, H)
    m, br = fam
    w_hi, r_hi, grid, r = ratio_over_omega(br, bref, m, mref, H, "max")
    w_lo, r_lo, _, _ = ratio_over_omega(br, bref, m, mref, H, "min")
    betas = np.geomspace(0.2, 12.0, 8 if small else 24)
    kw0, kwq, kwi = ({"kd_over_k": 1.5, **p} for p in (ref, quad, inph))
    p0 = peak_scan(betas, harmonics=H, **kw0)[0]
    mx = ratio_extremum(betas, peak_scan(betas, harmonics=H, **kwq)[0], p0, "max", harmonics=H, kw_a=kwq, kw_b=kw0)
    mn = ratio_extremum(betas, peak_scan(betas, harmonics=H, **kwi)[0], p0, "min", harmonics=H, kw_a=kwi, kw_b=kw0)
    note = "H = 1 is the thesis's method; its truncation error is the gap to the H = 5 value, which Newmark confirms"
    claims = [
        Claim("8.4-quad-max-H1", "§8.4.1, Fig 8.4b/8.6b", "for quadrature loading the displacement increment is "
              "around 60%", f"max over Ω of ṽ/ṽ(η=0), δ = 90°, η = 0.9, β = 1.1, H = 1 (Ω_f = {w_hi:.3f})", r_hi,
              thesis=1.60, thesis_tol=0.1, note=note),
        Claim("8.4-quad-min-H1", "§8.4.1, Fig 8.4b", "the decrement after the peak is only of the 10%",
              f"min over Ω, H = 1 (Ω_f = {w_lo:.3f})", r_lo, thesis=0.90, thesis_tol=0.05, note=note),
        Claim("8.7-quad-max-H1", "§8.4.1, Fig 8.7b", "an increment that is around the 25%",
              f"max over β of P(δ=90°)/P(η=0), H = 1 (β* = {mx['beta']:.3g})", mx["ratio"], thesis=1.25,
              thesis_tol=0.05, note=note),
        Claim("8.7-inphase-min-H1", "§8.4.1, Fig 8.7b", "the decrement can be larger than 30% for β around 5",
              f"min over β of P(δ=0°)/P(η=0), H = 1 (β* = {mn['beta']:.3g})", mn["ratio"], thesis=0.70,
              relation="<", note=note),
    ]
    return {"ratio_h1": {"omega": grid, "quad_eta0.9": r}}, claims


register("h1", 8, "Figs 8.4b, 8.7b with one harmonic (the thesis's HB)",
         "the first order harmonic balance formulation (§8.3.2): all responses harmonic, only the first Fourier "
         "component of the non-linear force", drawn_in_thesis=False, version=2)(_single_harmonic)
