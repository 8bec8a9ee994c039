"""Writes notebooks/coulomb_oscillator.ipynb (thesis chapter 7). Run: python notebooks/make_coulomb_oscillator.py
[--execute [--full]]"""


from _nbgen import Notebook

nb = Notebook("coulomb_oscillator")
md, code = nb.md, nb.code


md(r"""
# The Coulomb frictional oscillator (thesis chapter 7)

$m\ddot v + c\dot v + kv = Q_1\sin\omega t - \mathrm{sign}(\dot v)\, f N(t)$, $N = N_0 + N_1\sin(\omega t+\delta)$,
with $\beta = fN_0/Q_1$, $\eta = N_1/N_0$, $\Omega = \omega/\omega_n$, $\xi = c/2\sqrt{km}$.
Dimensionless ($m = k = Q_1 = 1$): displacement in $Q_1/k$, velocity in $\omega Q_1/k$, dissipation in $Q_1^2/k$
(the thesis's $\tilde W = W/(fN_0Q_1/k) = W/\beta$ where stated).

DYN = the exact piecewise-analytical event-driven solution (`hbjax.timeint.coulomb.exact`); steady states are
exact periodic orbits (shooting on its period map, `hbjax.timeint.coulomb.shooting`, through
`hb.studies.coulomb_steady_state` / `sweep`), checked against Newmark time marching (`coulomb_newmark`).
QSTC = the massless closed forms (`hbjax.studies.qstc`, each checked against a numerical quasi-static march in
`tests/test_coulomb_qstc.py`). """ + nb.stored("coarse grids: 8 × 8 stop maps, 4 η × 8 Ω in Figs 7.16–7.17",
                                                 "50 × 50 stop maps, 10 η × 40 Ω in Figs 7.16–7.17") + """ Every
number we compare with the thesis is printed by the code cells, so it is the stored run's. Set
`HBJAX_NOTEBOOK_OUT` to also write every figure as a PNG.
""")

nb.setup(r"""
import math
import jax
from hbjax.studies import coulomb as C, qstc
from hbjax.timeint.coulomb import exact as CE, newmark as CN

B = 32 if SMALL else 625          # one batch size for every dynamic call: one compiled executable
OPTS = dict(n_per=8, max_cycles=400, tol=1e-4, regime="general")   # the march to the thesis's criterion (raw)
ORBIT = dict(max_cycles=400, regime="general")                    # periodic orbits (sweep, stops_map)
TH = r"cycle angle $\theta = \omega t$ (rad)"
V = r"displacement $v$ ($Q_1/k$)"
VD = r"velocity $\dot v$ ($\omega Q_1/k$)"
OM = r"frequency ratio $\Omega = \omega/\omega_n$ (–)"
print("settings:", "small (CI)" if SMALL else "full")

def sweep(beta, omega, eta=0.0, delta=0.0, xi=0.0):
    return C.sweep(beta, omega, eta, delta, xi, batch=B, **ORBIT)

def raw(beta, omega, eta=0.0, delta=0.0, xi=0.0):
    # the solver's own result (segment buffers for trajectories), padded to the same batch size B
    cols = np.broadcast_arrays(*(np.asarray(x, float) for x in (beta, omega, eta, delta, xi)))
    m = cols[0].size
    cols = [np.concatenate([c.ravel(), np.full(B - m, c.ravel()[-1])]) for c in cols]
    r = CE.simulate_batch(*cols, **OPTS)
    lanes = [jax.tree_util.tree_map(lambda x: x[i], r) for i in range(m)]
    params = [CE.make_params(*(c[i] for c in cols)) for i in range(m)]
    return lanes, params

def qstc_history(beta, n=2000, eta=0.0, delta=0.0, cycles=2):
    th = np.linspace(0, 2 * np.pi * cycles, n * cycles + 1)
    v = np.zeros_like(th)
    for i in range(1, th.size):
        nn = beta * (1 + eta * np.sin(th[i] + delta))
        v[i] = min(max(v[i - 1], np.sin(th[i]) - nn), np.sin(th[i]) + nn)
    return th[-n - 1:] - th[-n - 1], v[-n - 1:]
""")

md(r"""
## Fig 7.3 — time histories and phase plane, β = 0.51

Steady-state cycle (θ = ωt from the start of the cycle) for Ω = 0.05, 0.09, 0.47, 0.76, DYN (solid) against QSTC
(dashed); the phase plane uses $\dot v/(\omega Q_1/k)$.
""")

code(r"""
oms = [0.05, 0.09, 0.47, 0.76]
lanes, params = raw(0.51, np.array(oms))
stops = [int(l.stops) for l in lanes]
fig, ax = plt.subplots(4, 2, figsize=(11, 12))
thq, vq = qstc_history(0.51)
vdq = np.gradient(vq, thq)
for k, (l, p, om) in enumerate(zip(lanes, params, oms)):
    tau, v, vd, mode = CE.trajectory(l, p, n=3000)
    th = om * (tau - tau[0])
    hb.plot.time_history(None, [(th, v), (thq, vq)], ax=ax[k, 0], styles=["k-", "k--"], labels=["DYN", "QSTC"],
                         xlabel=TH, ylabel=V, title=f"Omega = {om}: {stops[k]} stops per cycle")
    hb.plot.hysteresis(None, [(v, vd / om), (vq, vdq)], ax=ax[k, 1], styles=["k-", "k--"], xlabel=V, ylabel=VD,
                       title="phase plane")
fig.tight_layout(); save(fig, "coulomb_fig7_3")
print("stops per cycle:", stops)
print("max |v|:", [round(float(l.max_displacement), 4) for l in lanes], " QSTC 1-beta =", 1 - 0.51)
print("max v'/(w Q1/k):", [round(float(l.max_velocity_tau) / om, 4) for l, om in zip(lanes, oms)],
      " QSTC (7.12) =", round(float(qstc.constant_normal(0.51).max_velocity), 4))
print(f"Omega = 0.05: max|v| / QSTC = {float(lanes[0].max_displacement) / 0.49:.3f}, max v' / QSTC = "
      f"{float(lanes[0].max_velocity_tau) / 0.05 / float(qstc.constant_normal(0.51).max_velocity):.3f}")
assert stops == [10, 6, 2, 0]
""", figure=True)

md(r"""
**Agreement with the thesis.** The stop counts are exactly the thesis's 10, 6, 2 and 0 per cycle (asserted above;
Newmark gives the same counts, `tests/test_coulomb.py`). At Ω = 0.05 the maximum displacement is within a few per
cent of the QSTC value 1 − β, while the maximum velocity is about twice the QSTC one (the printed ratios). The
2-stop solution at Ω = 0.47 has its plateaus at the displacement extremes, as the thesis describes.
""")

md(r"""
## Fig 7.4 — added viscous damping (β = 0.51, Ω = 0.05, ξ = 0, 0.15, 1, 3)
""")

code(r"""
xis = [0.0, 0.15, 1.0, 3.0]
lanes4, params4 = raw(0.51, 0.05, xi=np.array(xis))
styles = ["-", ":", "-.", "--"]
hist, loops = [], []
for l, p, xi in zip(lanes4, params4, xis):
    tau, v, vd, _ = CE.trajectory(l, p, n=3000)
    hist.append((0.05 * (tau - tau[0]), v)); loops.append((v, vd / 0.05))
fig, ax = plt.subplots(1, 2, figsize=(11, 4))
hb.plot.time_history(None, hist + [(thq, vq)], ax=ax[0], styles=["k" + st for st in styles] + ["C3--"],
                     labels=[f"xi = {xi}" for xi in xis] + ["QSTC"], xlabel=TH, ylabel=V)
hb.plot.hysteresis(None, loops + [(vq, vdq)], ax=ax[1], styles=["k" + st for st in styles] + ["C3--"], xlabel=V,
                   ylabel=VD, title="phase plane")
fig.tight_layout(); save(fig, "coulomb_fig7_4")
vel_ratio = [float(l.max_velocity_tau) / 0.05 / float(qstc.constant_normal(0.51).max_velocity) for l in lanes4]
print("stops:", [int(l.stops) for l in lanes4])
print("max velocity / QSTC:", np.round(vel_ratio, 3))
print("max |v| / QSTC:", np.round([float(l.max_displacement) / 0.49 for l in lanes4], 4))
assert vel_ratio[0] > 1.5 and abs(vel_ratio[2] - 1) < 0.2 * abs(vel_ratio[0] - 1)
""", figure=True)

md(r"""
**Agreement.** Damping removes most stops (the printed counts: 10 undamped, the QSTC count 2 with damping), but
light damping (ξ = 0.15) still leaves a velocity peak well above QSTC's; critical damping (ξ = 1) brings velocity
and displacement close to QSTC, and ξ = 3 overdamps (both below QSTC): the printed ratios. As in the thesis, only
damping of the order of critical makes DYN approach QSTC.
""")

md(r"""
## Fig 7.5 — stops per cycle over (β, Ω)

Two grids, β ∈ [0.02, 0.98] with Ω ∈ [0.02, 0.1] and Ω ∈ [0.1, 1.5] (50 × 50 each = 5000 simulations in the
full run; 8 × 8 with `HBJAX_SMALL`), as vmapped batches.
""")

code(r"""
nb, nw = (8, 8) if SMALL else (50, 50)
betas = np.linspace(0.02, 0.98, nb)
maps = {}
for key, (w0, w1) in {"low": (0.02, 0.1), "high": (0.1, 1.5)}.items():
    maps[key] = C.stops_map(betas, np.linspace(w0, w1, nw), batch=B, progress=PROGRESS, **ORBIT)
    bad = maps[key].status != 0
    print(key, f"{maps[key].stops.size} periodic orbits,", f"{int(bad.sum())} without one:",
          dict(zip(*np.unique(maps[key].message[bad], return_counts=True))), f"{int(maps[key].neutral.sum())} neutral")
fig, ax = plt.subplots(1, 2, figsize=(12, 4.4))
for a, (key, m) in zip(ax, maps.items()):   # points without a steady state: red crosses; neutral orbits: circles
    hb.plot.stops_map(m.beta, m.omega, m.stops, ax=a, title=f"Fig 7.5, {key} frequencies", status=m.status,
                      messages=m.message, neutral=m.neutral)
fig.tight_layout(); save(fig, "coulomb_fig7_5")
hi = maps["high"]
print("stops at Omega=1.5:", hi.stops[:, -1])
print("stops at Omega=0.02:", maps["low"].stops[:, 0])
assert np.all(hi.stops[:, -1][hi.beta < 0.6] == 0)        # far right: the zero-stop region
assert np.all(maps["low"].stops[:, 0][maps["low"].beta > 0.1] >= 4)  # many stops towards the QSTC limit
""", figure=True)

md(r"""
**Agreement / disagreement.** The map has the thesis's structure: the 0-stop region at the far right
(above resonance), many stops at low Ω, with a herringbone of bands whose stop count grows as Ω → 0. Every
grid point is an exact periodic orbit (shooting on the exact period map; a point without a steady state would
be a red cross with its reason). Between the 0- and 2-stop regions the transition is direct almost
everywhere: bisecting the stop count in Ω (`benchmarks/bench_coulomb.py --bands`, full grid) finds one-stop
bands wider than 1e-7 only next to the 2:1 commensurability Ω = 1/2, where asymmetric one-stop orbits coexist
with the symmetric ones (their widths are in `benchmarks/README.md`). On the grid column Ω = 1/2 itself, for
small β, the steady states are neutral (multiplier 1, not isolated; circles): the one-stop state there has a
stop of zero length (v_max = 1 + β), which a march approaches only like 1/k. So the thesis's "continuous
transition" from 0 to 2 stops holds; the odd counts belong to this commensurate line.
""")

md(r"""
## Figs 7.6–7.9 — maximum displacement and velocity vs Ω; Den Hartog and Hong–Liu (0 stops)
""")

code(r"""
bvals = np.round(np.arange(0.1, 0.91, 0.1), 2)
wgrid = np.geomspace(0.02, 1.5, 12 if SMALL else 80)
BB, WW = np.meshgrid(bvals, wgrid, indexing="ij")
r = sweep(BB, WW)
dq = np.asarray(qstc.constant_normal(BB).max_displacement)
vq = np.asarray(qstc.constant_normal(BB).max_velocity)
fig, ax = plt.subplots(2, 2, figsize=(12, 8.5))
lab = [f"beta={b}" for b in bvals]
panels = [(r.max_displacement, r"max $|v|$ ($Q_1/k$)"), (r.max_displacement / dq, "max |v| / QSTC (–)"),
          (r.max_velocity, r"max $|\dot v|$ ($\omega Q_1/k$)"), (r.max_velocity / vq, "max |v'| / QSTC (–)")]
for a, (data, ylabel) in zip(ax.ravel(), panels):
    hb.plot.curves(wgrid, dict(zip(lab, data)), ax=a, markers=["-"] * len(lab), logx=True, logy=True, xlabel=OM,
                   ylabel=ylabel)
for a in ax.ravel()[1:]:
    a.get_legend().remove()
fig.tight_layout(); save(fig, "coulomb_fig7_6_7")
ratio_d0 = r.max_displacement[:, 0] / dq[:, 0]
ratio_v0 = r.max_velocity[:, 0] / vq[:, 0]
print("Omega = 0.02: max|v|/QSTC =", np.round(ratio_d0, 3))
print("Omega = 0.02: max|v'|/QSTC =", np.round(ratio_v0, 3))
assert np.all(np.abs(ratio_d0 - 1) < 0.05)
assert np.all((ratio_v0 > 1.5) & (ratio_v0 < 2.0))
""", figure=True)

code(r"""
# Figs 7.8-7.9: zero-stop region; Den Hartog (7.16), the symmetric closed form, Hong-Liu, DYN and Newmark
w_zs = np.linspace(0.8, 1.5, 8 if SMALL else 30)
bz = np.array([0.1, 0.3, 0.5])
BZ, WZ = np.meshgrid(bz, w_zs, indexing="ij")
rz = sweep(BZ, WZ)
dh = C.den_hartog_max_displacement(BZ, WZ)
zv = C.zero_stop_max_velocity(BZ, WZ)
hl = C.hong_liu_max_velocity(BZ, WZ)
nm_pts = (np.full(4, 0.3), np.array([0.9, 1.1, 1.3, 1.5]))
nm = CN.newmark_batch(*nm_pts, steps_per_period=500 if SMALL else 2000)
zero = (rz.stops_per_cycle == 0) & (rz.status == 0)
err_dh = np.nanmax(np.abs(rz.max_displacement - dh)[zero] / dh[zero])
err_zv = np.nanmax(np.abs(rz.max_velocity - zv)[zero] / zv[zero])
err_hl = np.nanmax(np.abs(rz.max_velocity - hl)[zero] / zv[zero])
print(f"0-stop points: {int(zero.sum())}/{zero.size}; DYN vs Den Hartog max|v|: {err_dh:.2e};"
      f" vs symmetric closed-form velocity: {err_zv:.2e}; vs Hong-Liu formula: {err_hl:.2e} (relative, max)")
fig, ax = plt.subplots(1, 2, figsize=(12, 4.4))
hb.plot.curves(w_zs, {f"Den Hartog, beta={b}": dh[i] for i, b in enumerate(bz)}, ax=ax[0], markers=["k-"] * len(bz),
               xlabel=OM, ylabel=V, title="max|v|: Den Hartog (line), DYN (dots), Newmark (x)")
hb.plot.curves(w_zs, {**{f"Hong-Liu, beta={b}": hl[i] for i, b in enumerate(bz)},
                      **{f"closed form, beta={b}": zv[i] for i, b in enumerate(bz)}}, ax=ax[1],
               markers=["k-"] * len(bz) + ["k:"] * len(bz), xlabel=OM, ylabel=VD,
               title="max|v'|: Hong-Liu (line), closed form (dotted), DYN, Newmark")
for i in range(len(bz)):
    ax[0].plot(w_zs, rz.max_displacement[i], "ko", ms=3, label="DYN" if i == 0 else None)
    ax[1].plot(w_zs, rz.max_velocity[i], "ko", ms=3, label="DYN" if i == 0 else None)
ax[0].plot(nm_pts[1], np.asarray(nm.max_displacement), "kx", label="Newmark, beta=0.3")
ax[1].plot(nm_pts[1], np.asarray(nm.max_velocity_tau) / nm_pts[1], "kx", label="Newmark, beta=0.3")
for a in ax:
    a.get_legend().remove()
fig.tight_layout(); save(fig, "coulomb_fig7_8_9")
bh = np.round(np.arange(0.1, 0.51, 0.1), 2)
hl_excess = np.asarray(C.hong_liu_max_velocity(bh, 1.2)) / np.asarray(C.zero_stop_max_velocity(bh, 1.2)) - 1
print("Omega = 1.2: Hong-Liu velocity above the exact zero-stop one for beta =", bh, ":", np.round(100 * hl_excess, 2), "%")
print(f"largest Hong-Liu excess on the grid above: {100 * np.nanmax(((hl - zv) / zv)[zero]):.1f} %")
assert err_dh < 1e-3 and err_zv < 1e-3
""", figure=True)

md(r"""
**Agreement / disagreement.**
* Fig 7.6: max |v| → 1 − β (QSTC, 7.8) as Ω → 0 for every β (at Ω = 0.02 within 5 %, asserted), with jumps where
  the stop count changes; the displacement rises markedly once the solution leaves the multi-stop region — as in
  the thesis.
* Fig 7.7: the velocity ratio to QSTC (7.12) at Ω = 0.02 lies between 1.5 and 2 for all β = 0.1…0.9 (asserted;
  the printed values rise with β to a maximum near β = 0.5, then fall slightly) — agreeing with §7.4.4: the QSTC
  velocity is never recovered as Ω → 0.
* Figs 7.8–7.9: wherever DYN has 0 stops it coincides with Den Hartog's displacement to round-off (the steady
  states are exact periodic orbits): we derived that Den Hartog's antisymmetric half-cycle *is* the exact zero-stop
  steady state, so the match is expected, and better than "compare favorably". The Hong–Liu velocity formula
  (7.16, second line, with Δ1 taken from the same closed form) adds the speeds of the forced and free parts; it
  matches for small β and overestimates as β grows (the printed excess at Ω = 1.2 for β = 0.1 … 0.5, and the
  largest on the grid), because the free part moves backwards at the instant of peak velocity. The thesis reports
  a good match for β ≤ 0.4 and discrepancies at β = 0.5–0.6 above resonance — the same trend, but by our reading
  of 7.16 the discrepancy is already several per cent at β = 0.3–0.4.
""")

md(r"""
## Fig 7.11 — shakedown limit $1/\beta_{cr}$ vs η (eq. 7.36)
""")

code(r"""
eta = np.linspace(0, 0.99, 200)
fig = hb.plot.curves(eta, {f"delta={dd} deg": 1 / np.asarray(qstc.beta_cr(eta, math.radians(dd))) for dd in [0, 30, 60, 90]},
                     markers=["-"] * 4, xlabel=r"load variation $\eta = N_1/N_0$ (–)",
                     ylabel=r"shakedown limit $1/\beta_{cr}$ (–)", title="Fig 7.11 (eq. 7.36)")
save(fig, "coulomb_fig7_11")
# dynamic check: just above beta_cr the oscillator ends stuck, just below it keeps slipping
bc = float(qstc.beta_cr(0.6, math.radians(60)))
rs = sweep(np.array([1.02 * bc, 0.98 * bc]), 0.5, 0.6, math.radians(60))
print(f"beta_cr(0.6, 60 deg) = {bc:.4f}; DYN dissipation just above / below: {rs.dissipation}")
assert rs.dissipation[0] == 0.0 and rs.dissipation[1] > 0
""", figure=True)

md(r"""
**Agreement.** Eq. 7.36 is correct as typeset (derived from 7.35 and confirmed by the quasi-static march and by
the dynamic solver above): β_cr = 1 for δ = 0 at every η, and β_cr → ∞ as η → 1 for δ > 0, largest for
quadrature.
""")

md(r"""
## Figs 7.12–7.14 — varying normal load: amplitude and dissipation vs Ω
""")

code(r"""
etas = np.array([0.0, 0.3, 0.6, 0.9])
wv = np.geomspace(0.05, 2.0, 10 if SMALL else 60)
res = {}
for b in (0.2, 0.9):
    for dd in (0, 90):
        E, W = np.meshgrid(etas, wv, indexing="ij")
        res[b, dd] = sweep(b, W, E, math.radians(dd))
fig, ax = plt.subplots(2, 4, figsize=(16, 7))
for k, ((b, dd), rr) in enumerate(res.items()):
    lab = [f"eta={e}" for e in etas]
    hb.plot.curves(wv, dict(zip(lab, rr.amplitude)), ax=ax[0, k], markers=["-"] * len(etas), logx=True, logy=True,
                   xlabel=OM, ylabel=r"amplitude $v_a$ ($Q_1/k$)", title=f"beta={b}, delta={dd}")
    hb.plot.curves(wv, dict(zip(lab, rr.dissipation / b)), ax=ax[1, k], markers=["-"] * len(etas), logx=True, logy=True,
                   xlabel=OM, ylabel=r"$W/(fN_0Q_1/k)$ (–)")
    if k:
        ax[0, k].get_legend().remove()
    ax[1, k].get_legend().remove()
fig.tight_layout(); save(fig, "coulomb_fig7_12_13")
# low-frequency end against the QSTC closed forms (7.28 / 7.31 amplitude; 7.30 / 7.33 dissipation)
for (b, dd), rr in res.items():
    q = qstc.general(b, etas, math.radians(dd))
    print(f"beta={b} delta={dd}: v_a(Omega={wv[0]:.2f}) / QSTC =", np.round(rr.amplitude[:, 0] / np.asarray(q.amplitude), 3),
          " W / QSTC =", np.round(rr.dissipation[:, 0] / np.asarray(q.dissipation), 3))
spread = {key: float(np.max(rr.amplitude.max(axis=1)) / np.min(rr.amplitude.max(axis=1))) for key, rr in res.items()}
print("peak amplitude spread over eta (max/min):", {k: round(v, 3) for k, v in spread.items()})
assert spread[0.9, 90] > spread[0.2, 90]
""", figure=True)

md(r"""
**Agreement.** For β = 0.2 the normal-load variation changes little and the response is unbounded (resonance
peak); for β = 0.9 the variation matters, for δ = 90° at all Ω (amplitude increasing with η), for δ = 0 mainly at
intermediate Ω, although QSTC predicts no η-dependence of the amplitude for δ = 0 (7.28). At the lowest Ω the
printed DYN/QSTC ratios (amplitude 7.28/7.31/B.14 and dissipation 7.30/7.33) are closer to 1 for β = 0.2 than for
β = 0.9: the approach to the quasi-static limit is slower at high β.
""")

md(r"""
## Fig 7.15 — bounded regime: peak amplitude over Ω vs β (η = 0.5)

A β is marked unbounded when the solver finds no steady state (status unbounded, or none within 400 cycles)
at some Ω near resonance.
""")

code(r"""
bgrid = np.linspace(0.7, 0.98, 5 if SMALL else 15)
wr = np.linspace(0.8, 1.2, 5 if SMALL else 21)
fig, ax = plt.subplots(figsize=(6, 4.2))
bounded = {}
for dd in (0, 90):
    BG, WR = np.meshgrid(bgrid, wr, indexing="ij")
    rr = sweep(BG, WR, 0.5, math.radians(dd))
    ok = np.all(rr.status == 0, axis=1)
    bounded[dd] = ok
    ax.plot(bgrid[ok], rr.amplitude.max(axis=1)[ok], "o-", label=f"delta={dd}")
ax.axvline(math.pi / 4, color="k", ls=":", label="beta = pi/4"); ax.set_yscale("log")
ax.set_xlabel(r"friction ratio $\beta$ (–)"); ax.set_ylabel(r"peak amplitude $v_a$ ($Q_1/k$)")
hb.plot.legend(ax); ax.grid(alpha=0.3); fig.tight_layout(); save(fig, "coulomb_fig7_15")
for dd in bounded:
    print(f"delta={dd}: bounded for beta =", np.round(bgrid[bounded[dd]], 3), "; unbounded for", np.round(bgrid[~bounded[dd]], 3))
assert all(np.all(bounded[dd][bgrid >= 0.8]) and not np.any(bounded[dd][bgrid < 0.75]) for dd in bounded)
""", figure=True)

md(r"""
**Agreement.** The lower bound of the bounded regime is β = π/4 ≈ 0.785 for both δ = 0 and δ = 90° with η = 0.5,
as the thesis finds. A one-line argument confirms it for any η, δ: at resonance the load does work π X per cycle
on v = −X cos θ, and the friction dissipates β X ∮(1 + η sin(θ+δ))|sin θ| dθ = 4βX whatever η and δ.
""")

md(r"""
## Figs 7.16–7.17 — effect of η on the peak amplitude, dissipation and loss factor (β = 0.9)
""")

code(r"""
eta16 = np.linspace(0.0, 0.9, 4 if SMALL else 10)
w16 = np.linspace(0.3, 1.5, 8 if SMALL else 40)
out16 = {}
for dd in (0, 90):
    E, W = np.meshgrid(eta16, w16, indexing="ij")
    rr = sweep(0.9, W, E, math.radians(dd))
    k = np.argmax(rr.amplitude, axis=1)
    va = rr.amplitude[np.arange(eta16.size), k]
    Wd = rr.dissipation[np.arange(eta16.size), k]
    q = qstc.general(0.9, eta16, math.radians(dd))
    out16[dd] = dict(va=va / va[0], W=Wd / Wd[0], loss=Wd / (0.5 * va**2),
                     va_q=np.asarray(q.amplitude) / float(q.amplitude[0]), W_q=np.asarray(q.dissipation) / float(q.dissipation[0]))
fig, ax = plt.subplots(1, 3, figsize=(15, 4))
ETA = r"load variation $\eta$ (–)"
hb.plot.curves(eta16, {"delta=0 DYN": out16[0]["va"], "delta=0 QSTC": out16[0]["va_q"], "delta=90 DYN": out16[90]["va"],
                       "delta=90 QSTC": out16[90]["va_q"]}, ax=ax[0], markers=["ko-", "ko:", "ks-", "ks:"], xlabel=ETA,
               ylabel="v_a / v_a(eta=0) (–)", title="peak amplitude")
hb.plot.curves(eta16, {"delta=0 DYN": out16[0]["W"], "delta=0 QSTC": out16[0]["W_q"], "delta=90 DYN": out16[90]["W"],
                       "delta=90 QSTC": out16[90]["W_q"]}, ax=ax[1], markers=["ko-", "ko:", "ks-", "ks:"], xlabel=ETA,
               ylabel="W / W(eta=0) (–)", title="dissipation at the peak")
hb.plot.curves(eta16, {"delta=0": out16[0]["loss"], "delta=90": out16[90]["loss"]}, ax=ax[2], markers=["ko-", "ks-"],
               xlabel=ETA, ylabel=r"loss factor $W/(k v_a^2/2)$ (–)", title="loss factor")
for dd in (0, 90):
    o = out16[dd]
    print(f"delta={dd}: peak v_a ratio", np.round(o["va"], 3), " QSTC", np.round(o["va_q"], 3))
    print(f"          W ratio", np.round(o["W"], 3), " QSTC", np.round(o["W_q"], 3), " loss factor", np.round(o["loss"], 3))
fig.tight_layout(); save(fig, "coulomb_fig7_16_17")
# QSTC ratios equal eqs 7.39-7.42
e9 = eta16
np.testing.assert_allclose(out16[0]["va_q"], 1.0, atol=1e-12)
np.testing.assert_allclose(out16[90]["va_q"], (np.sqrt(1 + 0.81 * e9**2) - 0.9) / 0.1, rtol=1e-12)
np.testing.assert_allclose(out16[0]["W_q"], (1 - 0.9 * e9**2) / (1 - 0.81 * e9**2), rtol=1e-12)
np.testing.assert_allclose(out16[90]["W_q"], (np.sqrt(1 + 0.81 * e9**2) - 0.9) / (0.1 * (1 + 0.81 * e9**2)), rtol=1e-12)
assert out16[0]["va"][-1] < 1.0 < out16[90]["va"][-1]
assert out16[0]["loss"][-1] > out16[90]["loss"][-1]
""", figure=True)

code(r"""
from IPython.display import Markdown
o0, o9 = out16[0], out16[90]
rows = [("in phase: peak amplitude ratio", "≈ 0.25", o0["va"][-1], o0["va_q"][-1]),
        ("in phase: dissipation ratio", "≈ 0.2", o0["W"][-1], o0["W_q"][-1]),
        ("quadrature: peak amplitude ratio", "≈ 3", o9["va"][-1], o9["va_q"][-1]),
        ("quadrature: dissipation ratio", "≈ 2.5", o9["W"][-1], o9["W_q"][-1])]
Markdown(f"At η = {eta16[-1]:.2f} (β = 0.9, peak over the Ω grid of this run):\n\n| quantity | thesis | DYN (ours) | QSTC (7.39–7.42) |\n"
         "|---|---|---|---|\n" + "\n".join(f"| {a} | {t} | {d:.3f} | {q:.3f} |" for a, t, d, q in rows)
         + f"\n\nloss factor W/(½kv_a²): in phase {o0['loss'][0]:.1f} → {o0['loss'][-1]:.1f}, in quadrature → {o9['loss'][-1]:.1f}")
""")

md(r"""
**Agreement / disagreement** (the table above; the full-size run has η = 0…0.9 in steps of 0.1 and 40 Ω in
[0.3, 1.5]). In phase (δ = 0) the peak amplitude and the dissipation fall with η, whereas QSTC predicts an
amplitude ratio of 1 (7.39); in quadrature both rise. The loss factor grows in phase and falls in quadrature:
in-phase loading is the favourable one, as the thesis concludes. Compare the DYN column with the thesis's
factors for how close the in-phase reduction and the quadrature increase come. Eqs 7.39–7.42 are consistent with
7.28, 7.30, 7.31, 7.33 (asserted above); the in-phase amplitude reduction is a purely dynamic effect.
""")

nb.write()
