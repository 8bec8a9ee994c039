r"""Fig 7.13: the dimensionless dissipation per cycle W̃ = W/(f N0 Q1/k) against Ω, DYN against QSTC.

Model of :mod:`hbjax.studies.coulomb` (m = k = Q1 = 1): ``v'' + v = sin(Ωt) - sign(v') β (1 + η sin(Ωt + δ))``;
W = ∮ β n(t) |dv| in Q1²/k, so W̃ = W/β (thesis eqs 7.30, 7.33). Four panels as in the thesis: β = 0.2 (a, c),
β = 0.9 (b, d), in phase δ = 0° (a, b), quadrature δ = 90° (c, d), each with the family η ∈ {0, 0.3, 0.6, 0.9}.

* **DYN**: exact periodic orbits (shooting on the event-driven period map, :func:`hbjax.studies.coulomb.sweep`);
  where β < π/4 the response is unbounded near Ω = 1 (no orbit: NaN, status ≠ 0).
* **QSTC**: the Ω-independent quasi-static closed forms (eqs 7.30 in phase, 7.33 in quadrature, as evaluated by
  :func:`hbjax.studies.qstc.general`), checked against the quasi-static march :func:`hbjax.studies.qstc.march`.
* **Independent checks of DYN**: Newmark time marching with a stick/slip state machine
  (:func:`hbjax.timeint.coulomb.newmark.newmark_batch`) at every frequency a claim reads a number from.

The thesis's statements (§7.5.6): "the dimensionless dissipation per cycle … shows a similar behavior with
respect to displacement. Moreover, since even in the in-phase loading case, the quasi-static prediction shows here
a dependence on normal load variation, the difference between quasi-static and dynamic prediction is somehow
smaller", and "the effect of normal load variation is important only at high β values (see Fig 7.12-13), while …
(small β) the effect is negligible". We read "important" as the 25 % of Fig 7.14's claim (``7.14-onset``) and
"negligible" as below 10 %.

Registered last (:mod:`hbjax.thesis` imports this module after chapter 9) so that the rows of the committed claims
table keep their numbers; its section is the last of chapter 7.
"""

from __future__ import annotations

import math

import numpy as np

from ...studies import qstc
from ...studies.coulomb import sweep
from ..registry import Claim, figure, register, style
from .claims import newmark

__all__ = ["PANELS", "ETAS", "typeset_dissipation"]

#: the four panels (label, β, δ in degrees) of Figs 7.12-7.13
PANELS = (("a", 0.2, 0), ("b", 0.9, 0), ("c", 0.2, 90), ("d", 0.9, 90))
#: the family of normal-load variations η drawn in each panel
ETAS = (0.0, 0.3, 0.6, 0.9)
#: the band of "intermediate frequencies" (before the resonance) of the DYN–QSTC gap claim
GAP_BAND = np.linspace(0.1, 0.8, 8)


def typeset_dissipation(beta, eta, delta_deg):
    """W̃ of eq 7.30 (δ = 0°) or eq 7.33 (δ = 90°) exactly as typeset in the thesis."""
    b, e = float(beta), float(eta)
    if delta_deg == 0:
        return 4.0 * (1 - b) * (1 - b * e * e) / (1 - b * b * e * e)
    if delta_deg == 90:
        r = math.sqrt(1 + b * b * e * e)
        return 4.0 * (r - b) / (1 + b * b * e * e)
    raise ValueError(f"delta_deg: eqs 7.30 / 7.33 cover 0 and 90 only, got {delta_deg!r}")


def _dyn(beta, omega, eta, delta_deg, *, multiplier=False):
    """DYN W̃ and v_a on a grid: arrays shaped (len(eta), len(omega)); NaN where no bounded orbit exists (and the
    orbits' largest |Floquet multiplier| with ``multiplier``)."""
    E, W = np.meshgrid(np.asarray(eta, float), np.asarray(omega, float), indexing="ij")
    r = sweep(beta, W, E, math.radians(delta_deg))
    ok = np.asarray(r.status) == 0
    out = (np.where(ok, np.asarray(r.dissipation) / beta, np.nan), np.where(ok, np.asarray(r.amplitude), np.nan))
    return out + (np.where(ok, np.asarray(r.multiplier), np.nan),) if multiplier else out


def _newmark_by_frequency(P, steps, lanes: int = 4):
    """Newmark at the points P = [(β, Ω, η, δ)], one batch per frequency (a vmapped batch steps every lane with the
    smallest Ω's step count per cycle), each padded to ``lanes`` (one compilation). Returns the fields of
    :func:`hbjax.thesis.ch7_coulomb.claims.newmark` per point."""
    out = {}
    for w in np.unique(P[:, 1]):
        idx = np.flatnonzero(P[:, 1] == w)
        for c0 in range(0, idx.size, lanes):
            j = idx[c0:c0 + lanes]
            q = P[np.resize(j, lanes)]
            r = newmark(q[:, 0], q[:, 1], q[:, 2], q[:, 3], steps=steps)
            if np.any(r["status"][: j.size] != 0):
                raise RuntimeError(f"Newmark did not settle at {P[j].tolist()} (status {r['status']})")
            for k, v in r.items():
                out.setdefault(k, np.zeros(len(P), np.asarray(v).dtype))[j] = np.asarray(v)[: j.size]
    return out


def _fig713(small):
    wv = np.geomspace(0.02, 1.5, 24 if small else 80)
    # left out of the η-effect maxima: the resonance band (unbounded for β < π/4), the superharmonic bands at
    # Ω = 1/2, 1/3 and the orbits that attract slowly (|μ|max > 0.98): there a march from rest (the Newmark check)
    # does not settle within its 2000 cycles
    off = (np.abs(wv - 1.0) > 0.2) & (np.abs(wv - 0.5) > 0.06) & (np.abs(wv - 1 / 3) > 0.04)
    steps = 500 if small else 1000
    tables, dyn, qs = {}, {}, {}
    slow = {}
    for lab, b, d in PANELS:
        W, _, mu = _dyn(b, wv, ETAS, d, multiplier=True)
        slow[lab] = ~(np.nan_to_num(mu, nan=1.0) <= 0.98)
        q = np.asarray(qstc.general(b, np.array(ETAS), math.radians(d)).dissipation_normalised)
        dyn[lab], qs[lab] = W, q
        tables[f"panel_{lab}"] = {"omega": wv, **{f"W_eta{e:g}": W[i] for i, e in enumerate(ETAS)}}
    tables["qstc"] = {"eta": np.array(ETAS), **{f"W_{lab}": qs[lab] for lab, _, _ in PANELS}}

    # Newmark points: (β, Ω, η, δ) of every DYN number a claim reads; one batch
    pts, where = [], {}

    def add(tag, b, w, e, d):
        where[tag] = len(pts)
        pts.append((b, w, e, math.radians(d)))

    e9 = ETAS[-1]
    for lab, b, d in PANELS:  # the low-frequency limit (Ω = 0.02) at η = 0.9
        add(("lim", lab), b, wv[0], e9, d)
    peak = {}
    for lab, b, d in PANELS:  # the largest η effect W̃(0.9)/W̃(0) off resonance: at its frequency
        r = np.abs(dyn[lab][-1] / dyn[lab][0] - 1)
        cand = off & np.isfinite(r) & ~slow[lab][0] & ~slow[lab][-1]
        r = np.where(cand if cand.any() else off & np.isfinite(r), r, -np.inf)
        j = int(np.argmax(r))
        peak[lab] = (j, float(r[j]))
        add(("eta0", lab), b, wv[j], 0.0, d)
        add(("eta9", lab), b, wv[j], e9, d)
    Wg, Ag = _dyn(0.9, GAP_BAND, (e9,), 0)  # the DYN-QSTC gap, panel b, η = 0.9
    for k, w in enumerate(GAP_BAND):
        add(("gap", k), 0.9, w, e9, 0)
    P = np.array(pts)
    nm = _newmark_by_frequency(P, steps)
    nmW = nm["dissipation"] / P[:, 0]
    how = f"Newmark ({steps} steps per period)"

    claims = []
    lim = max(abs(dyn[lab][-1, 0] / qs[lab][-1] - 1) for lab, _, _ in PANELS)
    lim_nm = max(abs(nmW[where[("lim", lab)]] / qs[lab][-1] - 1) for lab, _, _ in PANELS)
    claims.append(Claim("7.13-qstc-limit", "§7.5.6, Fig 7.13", "(DYN against QSTC: the quasi-static limit)",
                        f"max over the four panels of |W̃_DYN/W̃_QSTC - 1| at Ω = {wv[0]:g}, η = {e9:g}", lim,
                        check=lim_nm, check_how=how, check_tol=2e-3, check_abs=True))
    for lab, b, d in PANELS:
        j, r = peak[lab]
        small_beta = b < 0.5
        r_nm = nmW[where[("eta9", lab)]] / nmW[where[("eta0", lab)]] - 1
        claims.append(Claim(
            f"7.13-eta-effect-{lab}", f"§7.5.6, Fig 7.13{lab}",
            "for small amplitude of tangential force Q (small β) the effect is negligible" if small_beta else
            "The effect of normal load variation is important only at high β values",
            f"max over Ω (|Ω - 1| > 0.2, off Ω = 1/2, 1/3, |μ| ≤ 0.98) of |W̃(η = {e9:g})/W̃(η = 0) - 1|, β = {b:g}, δ = {d}° (at Ω = {wv[j]:.4f})",
            r, thesis=0.1 if small_beta else 0.25, relation="<" if small_beta else ">",
            check=abs(r_nm), check_how=f"{how} at that Ω", check_tol=5e-3,
            note="read as < 10 % (negligible)" if small_beta else "read as > 25 % (important, as for Fig 7.14)"))
    qa = float(qstc.general(0.9, e9, 0.0).amplitude)
    gap_W = float(np.mean(np.abs(Wg[0] / qs["b"][-1] - 1)))
    gap_a = float(np.mean(np.abs(Ag[0] / qa - 1)))
    idx = [where[("gap", k)] for k in range(GAP_BAND.size)]
    gap_W_nm = float(np.mean(np.abs(nmW[idx] / qs["b"][-1] - 1)))
    gap_a_nm = float(np.mean(np.abs(nm["amplitude"][idx] / qa - 1)))
    claims.append(Claim(
        "7.13-gap", "§7.5.6, Fig 7.13b", "since even in the in-phase loading case, the quasi-static prediction shows "
        "here a dependence on normal load variation, the difference between quasi-static and dynamic prediction is "
        "somehow smaller", f"mean |W̃_DYN/W̃_QSTC - 1| over mean |v_a,DYN/v_a,QSTC - 1|, β = 0.9, δ = 0°, η = {e9:g}, "
        f"{GAP_BAND.size} points Ω ∈ [{GAP_BAND[0]:g}, {GAP_BAND[-1]:g}]", gap_W / gap_a, thesis=1.0, relation="<",
        check=gap_W_nm / gap_a_nm, check_how=how, check_tol=5e-3,
        note=f"mean gaps: dissipation {gap_W:.3f}, amplitude {gap_a:.3f}"))
    nq = 20_000 if small else 200_000
    for lab, b, d in PANELS:
        m = float(qstc.march(b, e9, math.radians(d), n=nq).dissipation_normalised)
        eq = "7.30" if d == 0 else "7.33"
        claims.append(Claim(
            f"7.13-qstc-{lab}", f"§7.5.2-7.5.3, eq {eq}, Fig 7.13{lab}", f"W̃ (QSTC) of eq {eq} as typeset",
            f"QSTC W̃ at β = {b:g}, δ = {d}°, η = {e9:g} (our closed form, appendix B)", float(qs[lab][-1]),
            thesis=typeset_dissipation(b, e9, d), thesis_tol=1e-9, check=m,
            check_how="quasi-static march", check_tol=2e-3))
    return tables, claims


def _draw713(t):
    fig, axs = figure(2, 2, w=5.0, h=3.6)
    q = t["qstc"]
    order = {"a": 0, "b": 1, "c": 2, "d": 3}
    for lab, b, d in PANELS:
        ax = axs[order[lab]]
        c = t[f"panel_{lab}"]
        for i, e in enumerate(ETAS):
            (ln,) = ax.plot(c["omega"], c[f"W_eta{e:g}"], lw=1.0, label=f"η = {e:g} DYN")
            ax.axhline(q[f"W_{lab}"][i], color=ln.get_color(), lw=0.8, ls=":")
        ax.plot([], [], "k:", lw=0.8, label="QSTC (7.30, 7.33)")
        style(ax, "Ω (–)", "W̃ = W/(f N0 Q1/k) (–)", f"({lab}) β = {b:g}, δ = {d}°", logy=True, fontsize=6)
    fig.tight_layout()
    return fig


register("fig7.13", 7, "Fig 7.13: dimensionless dissipation against Ω (β = 0.2, 0.9; δ = 0°, 90°), DYN and QSTC",
         "Dimensionless dissipation for β = 0.2 (a,c), β = 0.9 (b,d) and either in phase loading δ = 0° (a,b) or "
         "quadrature δ = 90° (c,d).", draw=_draw713)(_fig713)
