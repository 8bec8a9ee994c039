"""Writes notebooks/griffin_damper.ipynb (run: .venv/bin/python notebooks/make_griffin_damper.py
[--execute [--full]])."""
from _nbgen import Notebook

nb = Notebook("griffin_damper")
md, code = nb.md, nb.code

md("""# Griffin friction damper with a varying normal load (thesis chapter 8)

Mass–spring–dashpot (m = k = Q1 = 1) linked by a contact spring k_d to a massless Coulomb damper;
Q(t) = Q1 sin(ωt) on the mass, N(t) = N0(1 + η sin(ωt + δ)) on the damper; β = fN0/Q1, Ω_f = ω.
HB with the **exact** Jenkins element (transition angles, `hb.elements.jenkins`), FRFs by continuation
in vmapped batches (`hb.studies.griffin`), Newmark with a stick/slip state machine as the time-domain check.
Amplitudes are the first-harmonic amplitude of the mass |v1| (the thesis's ṽ, from its single-harmonic HB),
in units of Q1/k; we use H harmonics (H = 5; 3 with `HBJAX_SMALL`, which also makes the sweeps coarser).
""" + nb.stored("H = 3, 8 β values in Fig 8.7, k_d/k = 0.3 and 3 with 8 β values in Fig 8.10",
                "H = 5, 40 β values in Fig 8.7, k_d/k = 0.1 … 10 with 24 β values each in Fig 8.10")
   + " Set `HBJAX_NOTEBOOK_OUT` to also write every figure as a PNG.")

nb.setup("""
from hbjax.thesis.ch8_griffin import study as G
from hbjax.timeint.newmark import newmark_steady, newmark_transient

H = 3 if SMALL else 5
B = 8                      # batch size of every vmapped FRF family (one compiled program for all)
OMEGA_F = r"$\\Omega_f = \\omega/\\sqrt{k/m}$ (–)"
V1 = r"$\\tilde v = |v_1|k/Q_1$ (–)"
BETA = r"$\\beta = fN_0/Q_1$ (–)"
print("settings:", "small (CI)" if SMALL else "full", "| H =", H)""")

md("## Check: the exact element reproduces Griffin's closed form (constant N, one harmonic)")
code("""el = hb.elements.jenkins([1.0], kd=1.5, slip_force=1.0)
basis = hb.HarmonicBasis((0, 1, 2, 3), 1, 32)
A = np.array([0.7, 1.0, 3.0, 30.0])
C = np.array([np.asarray(el.scalar_coefficients(basis, np.array([[0.0], [a], [0], [0], [0], [0], [0]]))) for a in A])
c1, s1 = hb.elements.griffin_describing_function(A, 1.5, 1.0)
err = max(np.max(np.abs(C[:, 1] - c1)), np.max(np.abs(C[:, 2] - s1)))
print("max |exact - closed form| =", err)
assert err < 1e-12""")

md("## Fig 8.3: FRF for k_d/k = 1.5, η = 0.9, δ = 90°, ζ = 0.1, β = 0.2 … 4")
code("""r83 = G.fig83_family(OUT, harmonics=H, batch=B, plot=False)
assert r83.ok
for b, (w, a), br in zip(r83.values, r83.peaks, r83.branches):
    print(f"beta = {b:4.1f}: peak {a:.3f} at Omega_f = {w:.3f}  ({br.n_points} points, max corrector iterations {int(br.iterations.max())})")
fig = hb.plot.family(r83.branches, r83.values, BETA, xlabel=OMEGA_F, ylabel=V1,
                     title=f"Fig 8.3: k_d/k = 1.5, η = 0.9, δ = 90°, ζ = 0.1, H = {H}")
save(fig, "griffin_fig83")
assert abs(r83.peaks[0, 0] - 1.0) < 0.05 and abs(r83.peaks[-1, 0] - np.sqrt(2.5)) < 0.08
assert r83.peaks[:, 1].argmin() in (1, 2, 3)""", figure=True)

md("""With a kernel (and `pip install 'hbjax[widgets]'`), move through the β family: the FRF at the slider is drawn
on top of the others, from the branches computed above (nothing is recomputed).""")
code("""hb.plot.explore_family(r83.branches, r83.values, "β", xlabel=OMEGA_F, ylabel=V1)""", widget=True)

md("## Fig 8.4: phase δ at β = 1.1, η = 0.9 (ratio to η = 0)")
code("""deltas = np.radians([0, 10, 30, 50, 70, 90])
W = (0.2, 2.5)
fam = G.frf_family([hb.models.griffin(beta=1.1, eta=0.9, delta=d) for d in deltas] + [hb.models.griffin(beta=1.1, eta=0.0)],
                   W, H, batch=B)
assert all(b.ok for b in fam)
grid = np.linspace(0.3, 2.4, 400)
def interp(br):
    order = np.argsort(br.omega)
    return np.interp(grid, np.asarray(br.omega)[order], np.asarray(br.harmonic_amplitude(0, 1))[order])
ref = interp(fam[-1])
ratios84 = {round(np.degrees(d)): interp(br) / ref for d, br in zip(deltas, fam[:-1])}
fig, ax = plt.subplots(1, 2, figsize=(12, 4))
hb.plot.family(fam[:-1], np.degrees(deltas), "phase δ (deg)", ax=ax[0], xlabel=OMEGA_F, ylabel=V1)
ax[0].plot(fam[-1].omega, fam[-1].harmonic_amplitude(0, 1), "k:", lw=1.5, label="η = 0"); hb.plot.legend(ax[0])
hb.plot.curves(grid, {f"δ = {k}°": r for k, r in ratios84.items()}, ax=ax[1], markers=["-"] * len(ratios84),
               xlabel=OMEGA_F, ylabel="ṽ / ṽ(η = 0) (–)", title="ratio to constant normal load")
save(fig, "griffin_fig84")
r90 = ratios84[90]
print(f"delta = 90: ratio max {r90.max():.3f} at Omega_f = {grid[r90.argmax()]:.2f}, min {r90.min():.3f} at {grid[r90.argmin()]:.2f}")
print(f"delta = 0 : ratio max {ratios84[0].max():.3f}, min {ratios84[0].min():.3f}")""", figure=True)

md("## Fig 8.5 / 8.6: η sweeps at δ = 0° and δ = 90° (β = 1.1)")
code("""etas = [0.0, 0.3, 0.6, 0.75, 0.9]
res56 = {}
fig, ax = plt.subplots(2, 2, figsize=(12, 8))
for row, d in enumerate((0.0, np.pi / 2)):
    fam = G.frf_family([hb.models.griffin(beta=1.1, eta=e, delta=d) for e in etas], W, H, batch=B)
    assert all(b.ok for b in fam)
    ref = interp(fam[0])
    for e, br in zip(etas, fam):
        res56[(round(np.degrees(d)), e)] = interp(br) / ref
    hb.plot.family(fam, etas, "load variation η = N1/N0 (–)", ax=ax[row, 0], xlabel=OMEGA_F, ylabel=V1,
                   title=f"δ = {np.degrees(d):.0f}°")
    hb.plot.curves(grid, {f"η = {e}": res56[(round(np.degrees(d)), e)] for e in etas}, ax=ax[row, 1],
                   markers=["-"] * len(etas), xlabel=OMEGA_F, ylabel="ṽ / ṽ(η = 0) (–)")
fig.tight_layout()
save(fig, "griffin_fig85_86")
for key in [(0, 0.9), (90, 0.9)]:
    r = res56[key]
    print(f"delta = {key[0]:2d}, eta = 0.9: ratio in [{r.min():.3f}, {r.max():.3f}]")""", figure=True)

md("## Fig 8.7: peak amplitude against β (η = 0; η = 0.9 at δ = 0° and 90°)")
code("""betas = np.geomspace(0.2, 12, 8 if SMALL else 40)
runs87, curves = {}, {}
for name, eta, d in [("η = 0", 0.0, 0.0), ("η = 0.9, δ = 0°", 0.9, 0.0), ("η = 0.9, δ = 90°", 0.9, np.pi / 2)]:
    r = G.peak_curve(betas, eta=eta, delta=d, harmonics=H, batch=B)
    assert r.ok, name
    runs87[name], curves[name] = r, r.peaks[:, 1]
base = curves["η = 0"]
fig, ax = plt.subplots(1, 2, figsize=(12, 4))
hb.plot.curves(betas, curves, ax=ax[0], markers=["^-", "*-", "o-"], logx=True, xlabel=BETA, ylabel="peak " + V1,
               reference=("linear stuck resonance 1/(2ζ√2.5)", 1 / (0.2 * np.sqrt(2.5))))
hb.plot.curves(betas, {k: v / base for k, v in curves.items()}, ax=ax[1], markers=["^-", "*-", "o-"], logx=True,
               xlabel=BETA, ylabel="peak ratio to η = 0 (–)")
save(fig, "griffin_fig87")
k = np.argmin(base)
print("beta_opt (eta = 0) ~", round(betas[k], 2), "peak", round(base[k], 3))
for name in ("η = 0.9, δ = 0°", "η = 0.9, δ = 90°"):
    r = curves[name] / base
    print(f"{name}: ratio min {r.min():.3f} at beta = {betas[r.argmin()]:.2f}, max {r.max():.3f} at beta = {betas[r.argmax()]:.2f}")
print("stuck peak at the largest beta:", round(base[-1], 3), " linear stuck resonance 1/(2 zeta sqrt(2.5)) =", round(1 / (0.2 * np.sqrt(2.5)), 3))
assert 0.4 < betas[k] < 2.5
assert abs(base[-1] - 1 / (0.2 * np.sqrt(2.5))) < 0.05""", figure=True)

md("""The peak curve is read off a family of FRFs, one per β; with a kernel the slider shows each of them (η = 0)
next to the peak curve, again without recomputing.""")
code("""fam87 = runs87["η = 0"]
def draw87(i):
    fig, ax = plt.subplots(1, 2, figsize=(12, 4))
    hb.plot.curves(betas, {"η = 0": base}, ax=ax[0], markers=["^-"], logx=True, xlabel=BETA, ylabel="peak " + V1)
    ax[0].plot(betas[i], base[i], "o", color="tab:red", ms=9, mfc="none")
    hb.plot.family(fam87.branches, betas, BETA, ax=ax[1], highlight=i, xlabel=OMEGA_F, ylabel=V1,
                   title=f"β = {betas[i]:.3g}: peak {base[i]:.3f}")
    return fig
hb.plot.explore(betas, draw87, name="β", start=int(k))""", widget=True)

md("## Fig 8.8: Newmark transients and damper loops at β = 5, η = 0.9 (δ = 0°, 90°), and HB vs Newmark")
code("""w88 = 1.5
fig, ax = plt.subplots(2, 2, figsize=(12, 7))
agree88 = {}
for col, d in enumerate((0.0, np.pi / 2)):
    m = hb.models.griffin(beta=5.0, eta=0.9, delta=d)
    hist = newmark_transient(m, w88, n_periods=25 if SMALL else 60, steps_per_period=256)
    hb.plot.time_history(hist.t, hist.x[:, 0], ax=ax[0, col], xlabel="time t (units of √(m/k))",
                         ylabel="mass displacement v (Q1/k)", title=f"δ = {np.degrees(d):.0f}°, Ω_f = {w88}", lw=0.6)
    last = slice(-256, None)
    hb.plot.hysteresis(hist.x[last, 0], hist.T[last, 0], ax=ax[1, col], xlabel="mass displacement v (Q1/k)",
                       ylabel="damper force T (Q1)", title="last period")
    st = newmark_steady(m, w88, steps_per_period=512)
    sol = hb.solve(m, w88, harmonics=9)
    a_nm, a_hb = float(st.harmonic_amplitude(0, 1)), float(sol.harmonic_amplitude(0, 1))
    agree88[round(np.degrees(d))] = abs(a_nm / a_hb - 1)
    print(f"delta = {np.degrees(d):.0f}: Newmark |v1| = {a_nm:.5f} ({int(st.cycles)} cycles), HB(H=9) |v1| = {a_hb:.5f}, "
          f"dissipation/cycle {float(st.dissipation[0]):.4f}")
    assert abs(a_nm / a_hb - 1) < 0.01
fig.tight_layout()
save(fig, "griffin_fig88")""", figure=True)

md("## Fig 8.10: max (δ = 90°) and min (δ = 0°) of the ratio to η = 0 against k_d/k")
code("""kds = [0.3, 3.0] if SMALL else [0.1, 0.3, 1.0, 3.0, 10.0]
b10 = np.geomspace(0.3, 12, 8 if SMALL else 24)
rows, quad810 = [], {}
for kd in kds:
    bb = b10 * max(1.0, kd / 1.5) ** 0.5
    p0 = G.peak_curve(bb, eta=0.0, kd_over_k=kd, harmonics=H, batch=B).peaks[:, 1]
    p1 = G.peak_curve(bb, eta=0.9, delta=0.0, kd_over_k=kd, harmonics=H, batch=B).peaks[:, 1]
    r2 = G.peak_curve(bb, eta=0.9, delta=np.pi / 2, kd_over_k=kd, harmonics=H, batch=B)
    p2 = r2.peaks[:, 1]
    quad810[kd] = (bb, p2 / p0, r2.peaks)
    rows.append((kd, (p2 / p0).max(), (p1 / p0).min()))
    print(f"kd/k = {kd:5.2f}: max ratio (delta=90) {rows[-1][1]:.3f}, min ratio (delta=0) {rows[-1][2]:.3f}")
rows = np.array(rows)
fig = hb.plot.curves(rows[:, 0], {"δ = 90°, max": rows[:, 1], "δ = 0°, min": rows[:, 2]}, markers=["ro-", "bs-"],
                     logx=True, xlabel="contact stiffness ratio k_d/k (–)", ylabel="ṽ / ṽ(η = 0) (–)",
                     title="Fig 8.10: extreme peak ratios, η = 0.9")
save(fig, "griffin_fig810")""", figure=True)

md("""Where the largest quadrature ratio at the stiffest contact of the run comes from: the β and Ω_f of that peak,
and the response there by Newmark time integration (independent of HB), by HB with 9 harmonics and with one
(the thesis's single-harmonic HB).""")
code("""kd = kds[-1]
bb, ratio, pk = quad810[kd]
i = int(np.argmax(ratio))
w_pk = float(pk[i, 0])
m = hb.models.griffin(beta=float(bb[i]), eta=0.9, delta=np.pi / 2, kd_over_k=kd)
a_nm = float(newmark_steady(m, w_pk, steps_per_period=1024).harmonic_amplitude(0, 1))
a_h9, a_h1 = (float(hb.solve(m, w_pk, harmonics=h).harmonic_amplitude(0, 1)) for h in (9, 1))
print(f"k_d/k = {kd:g}: largest delta = 90 ratio {ratio[i]:.3f} at beta = {bb[i]:.3f}, peak at Omega_f = {w_pk:.3f} "
      f"(stuck resonance sqrt(1 + k_d/k) = {np.sqrt(1 + kd):.3f})")
print(f"|v1| there: HB(H={H}) {pk[i, 1]:.4f}, HB(H=9) {a_h9:.4f}, Newmark {a_nm:.4f}, HB(H=1) {a_h1:.4f}")
assert abs(a_nm / a_h9 - 1) < 0.01""")

md("""## Agreement with the thesis

The left column is the thesis's statement; the right column is computed by the cells above, so it comes from
the run whose outputs are stored (its settings are printed by the first code cell).""")
code("""from IPython.display import Markdown
r0 = res56[(0, 0.9)]
in_phase = curves["η = 0.9, δ = 0°"] / base
quad = curves["η = 0.9, δ = 90°"] / base
kq = int(np.argmin(np.abs(np.log(betas / betas[k]))))
table = [
    ("β_opt ≈ 1 (Fig 8.7)", f"β_opt ≈ {betas[k]:.2f} on the β grid, peak ṽ ≈ {base[k]:.2f}"),
    ("peak moves from Ω_f = 1 to √(1 + k_d/k) ≈ 1.58 (Fig 8.3)",
     f"{r83.peaks[0, 0]:.3f} (β = {r83.values[0]:g}) → {r83.peaks[-1, 0]:.3f} (β = {r83.values[-1]:g})"),
    ("stuck peak ≈ 3", f"{base[-1]:.3f} at β = {betas[-1]:g} (linear stuck value 1/(2ζ√2.5) = {1 / (0.2 * np.sqrt(2.5)):.3f})"),
    ("δ = 0°: η changes the FRF by only ±5 % (Fig 8.5)", f"ratio in [{r0.min():.3f}, {r0.max():.3f}]"),
    ("δ = 90°: +60 % near resonance, −15 % after (Fig 8.4/8.6)",
     f"{100 * (r90.max() - 1):+.0f} % (Ω_f ≈ {grid[r90.argmax()]:.2f}), {100 * (r90.min() - 1):+.0f} % (Ω_f ≈ {grid[r90.argmin()]:.2f})"),
    ("in-phase: peak reduced by > 30 % near β = 5 (Fig 8.7b)",
     f"{100 * (in_phase.min() - 1):+.1f} % at β = {betas[in_phase.argmin()]:.2f}"),
    ("quadrature: peak raised ~25 % near β_opt", f"{100 * (quad[kq] - 1):+.0f} % at β = {betas[kq]:.2f}"),
    ("Fig 8.10: ratios → 1 as k_d/k → 0; ≈ +40 % / −40 % at k_d/k = 10",
     "; ".join(f"k_d/k = {kd:g}: {mx:.2f} / {mn:.2f}" for kd, mx, mn in rows)),
    ("Newmark and HB agree (Fig 8.8)", "; ".join(f"δ = {d}°: {100 * e:.2f} %" for d, e in agree88.items())),
]
Markdown("| thesis statement | ours |\\n|---|---|\\n" + "\\n".join(f"| {a} | {b} |" for a, b in table))""")

md("""The thesis used single-harmonic HB; we balance H harmonics with the exact multi-harmonic element, and with a
varying normal load the friction force carries strong 0th and 2nd harmonics, a plausible source of ratios that
differ from the thesis's (compare the rows above). The check after Fig 8.10 tests this where the largest
quadrature ratio of the run is: the printed Newmark and HB(H = 9) amplitudes against HB(H = 1) there say whether
that peak is one that single-harmonic HB can see.""")

nb.write()
