"""Writes notebooks/griffin_damper.ipynb (run: .venv/bin/python notebooks/make_griffin_damper.py)."""
from _nbgen import Notebook

nb = Notebook()
md, code = nb.md, nb.code

md("""# Griffin friction damper with a varying normal load (thesis chapter 8)

Mass–spring–dashpot (m = k = Q1 = 1) linked by a contact spring k_d to a massless Coulomb damper;
Q(t) = Q1 sin(ωt) on the mass, N(t) = N0(1 + η sin(ωt + δ)) on the damper; β = fN0/Q1, Ω_f = ω.
HB with the **exact** Jenkins element (transition angles, `hb.elements.jenkins`), FRFs by continuation
in vmapped batches (`hb.studies.griffin`), Newmark with a stick/slip state machine as the time-domain check.
Amplitudes are the first-harmonic amplitude of the mass |v1| (the thesis's ṽ, from its single-harmonic HB);
we use H harmonics (H = 5; 3 with `HBJAX_SMALL`). With `HBJAX_SMALL` set the sweeps are coarser.""")

code("""import os, time
import numpy as np
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import hbjax as hb
from hbjax.studies import griffin as G
from hbjax.timeint.newmark import newmark_steady, newmark_transient

SMALL = bool(os.environ.get("HBJAX_SMALL"))
OUT = G.out_dir()
H = 3 if SMALL else 5
B = 8                      # batch size of every vmapped FRF family (one compiled program for all)
T0 = time.perf_counter()
print("small:", SMALL, "H =", H, "out:", OUT)""")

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
code("""r83 = G.fig83_family(OUT, harmonics=H, batch=B)
assert r83.ok
for b, (w, a), br in zip(r83.values, r83.peaks, r83.branches):
    print(f"beta = {b:4.1f}: peak {a:.3f} at Omega_f = {w:.3f}  ({br.n_points} points, max corrector iterations {int(br.iterations.max())})")
print(f"batch of {len(r83.values)} FRFs: {r83.seconds:.1f} s (includes compilation)")
assert abs(r83.peaks[0, 0] - 1.0) < 0.05 and abs(r83.peaks[-1, 0] - np.sqrt(2.5)) < 0.08
assert r83.peaks[:, 1].argmin() in (1, 2, 3)""")

md("## Fig 8.4: phase δ at β = 1.1, η = 0.9 (ratio to η = 0)")
code("""deltas = np.radians([0, 10, 30, 50, 70, 90])
W = (0.2, 2.5)
fam = G.frf_family([hb.models.griffin(beta=1.1, eta=0.9, delta=d) for d in deltas] + [hb.models.griffin(beta=1.1, eta=0.0)],
                   W, H, batch=B)
assert all(b.ok for b in fam)
grid = np.linspace(0.3, 2.4, 400)
interp = lambda br: np.interp(grid, br.omega, br.harmonic_amplitude(0, 1)) if np.all(np.diff(br.omega) > 0) else \\
    np.interp(grid, np.sort(br.omega), np.asarray(br.harmonic_amplitude(0, 1))[np.argsort(br.omega)])
ref = interp(fam[-1])
fig, ax = plt.subplots(1, 2, figsize=(11, 4))
ratios84 = {}
for d, br in zip(deltas, fam[:-1]):
    ax[0].plot(br.omega, br.harmonic_amplitude(0, 1), label=f"δ = {np.degrees(d):.0f}°")
    ratios84[round(np.degrees(d))] = interp(br) / ref
    ax[1].plot(grid, ratios84[round(np.degrees(d))])
ax[0].plot(fam[-1].omega, fam[-1].harmonic_amplitude(0, 1), "k--", label="η = 0")
ax[0].set_xlabel("Ω_f"); ax[0].set_ylabel("ṽ"); ax[0].legend(); ax[1].set_xlabel("Ω_f"); ax[1].set_ylabel("ṽ / ṽ(η=0)")
fig.savefig(OUT / "griffin_fig84.png", dpi=110, bbox_inches="tight"); plt.close(fig)
r90 = ratios84[90]
print(f"delta = 90: ratio max {r90.max():.3f} at Omega_f = {grid[r90.argmax()]:.2f}, min {r90.min():.3f} at {grid[r90.argmin()]:.2f}")
print(f"delta = 0 : ratio max {ratios84[0].max():.3f}, min {ratios84[0].min():.3f}")""")

md("## Fig 8.5 / 8.6: η sweeps at δ = 0° and δ = 90° (β = 1.1)")
code("""etas = [0.0, 0.3, 0.6, 0.75, 0.9]
res56 = {}
fig, ax = plt.subplots(2, 2, figsize=(11, 8))
for row, d in enumerate((0.0, np.pi / 2)):
    fam = G.frf_family([hb.models.griffin(beta=1.1, eta=e, delta=d) for e in etas], W, H, batch=B)
    assert all(b.ok for b in fam)
    ref = interp(fam[0])
    for e, br in zip(etas, fam):
        ax[row, 0].plot(br.omega, br.harmonic_amplitude(0, 1), label=f"η = {e}")
        ax[row, 1].plot(grid, interp(br) / ref)
        res56[(round(np.degrees(d)), e)] = interp(br) / ref
    ax[row, 0].set_title(f"δ = {np.degrees(d):.0f}°"); ax[row, 0].legend()
fig.savefig(OUT / "griffin_fig85_86.png", dpi=110, bbox_inches="tight"); plt.close(fig)
for key in [(0, 0.9), (90, 0.9)]:
    r = res56[key]
    print(f"delta = {key[0]:2d}, eta = 0.9: ratio in [{r.min():.3f}, {r.max():.3f}]")""")

md("## Fig 8.7: peak amplitude against β (η = 0; η = 0.9 at δ = 0° and 90°)")
code("""betas = np.geomspace(0.2, 12, 8 if SMALL else 40)
curves = {}
for name, eta, d in [("eta=0", 0.0, 0.0), ("delta=0", 0.9, 0.0), ("delta=90", 0.9, np.pi / 2)]:
    r = G.peak_curve(betas, eta=eta, delta=d, harmonics=H, batch=B)
    assert r.ok, name
    curves[name] = r.peaks[:, 1]
fig, ax = plt.subplots(1, 2, figsize=(11, 4))
for name, mk in zip(curves, ("^-", "*-", "o-")):
    ax[0].semilogx(betas, curves[name], mk, label=name)
    ax[1].semilogx(betas, curves[name] / curves["eta=0"], mk, label=name)
ax[0].set_xlabel("β"); ax[0].set_ylabel("peak ṽ"); ax[0].legend(); ax[1].set_xlabel("β"); ax[1].set_ylabel("ratio to η = 0")
fig.savefig(OUT / "griffin_fig87.png", dpi=110, bbox_inches="tight"); plt.close(fig)
k = np.argmin(curves["eta=0"])
print("beta_opt (eta = 0) ~", round(betas[k], 2), "peak", round(curves["eta=0"][k], 3))
for name in ("delta=0", "delta=90"):
    r = curves[name] / curves["eta=0"]
    print(f"{name}: ratio min {r.min():.3f} at beta = {betas[r.argmin()]:.2f}, max {r.max():.3f} at beta = {betas[r.argmax()]:.2f}")
print("stuck peak at the largest beta:", round(curves["eta=0"][-1], 3), " linear stuck resonance 1/(2 zeta sqrt(2.5)) =", round(1 / (0.2 * np.sqrt(2.5)), 3))
assert 0.4 < betas[k] < 2.5
assert abs(curves["eta=0"][-1] - 1 / (0.2 * np.sqrt(2.5))) < 0.05""")

md("## Fig 8.8: Newmark transients and damper loops at β = 5, η = 0.9 (δ = 0°, 90°), and HB vs Newmark")
code("""w88 = 1.5
fig, ax = plt.subplots(2, 2, figsize=(11, 7))
for col, d in enumerate((0.0, np.pi / 2)):
    m = hb.models.griffin(beta=5.0, eta=0.9, delta=d)
    hist = newmark_transient(m, w88, n_periods=25 if SMALL else 60, steps_per_period=256)
    ax[0, col].plot(hist.t, hist.x[:, 0], lw=0.6); ax[0, col].set_title(f"δ = {np.degrees(d):.0f}°, Ω_f = {w88}")
    last = slice(-256, None)
    ax[1, col].plot(hist.x[last, 0], hist.T[last, 0]); ax[1, col].set_xlabel("v"); ax[1, col].set_ylabel("T")
    st = newmark_steady(m, w88, steps_per_period=512)
    sol = hb.solve(m, w88, harmonics=9)
    a_nm, a_hb = float(st.harmonic_amplitude(0, 1)), float(sol.harmonic_amplitude(0, 1))
    print(f"delta = {np.degrees(d):.0f}: Newmark |v1| = {a_nm:.5f} ({int(st.cycles)} cycles), HB(H=9) |v1| = {a_hb:.5f}, "
          f"dissipation/cycle {float(st.dissipation[0]):.4f}")
    assert abs(a_nm / a_hb - 1) < 0.01
fig.savefig(OUT / "griffin_fig88.png", dpi=110, bbox_inches="tight"); plt.close(fig)""")

md("## Fig 8.10: max (δ = 90°) and min (δ = 0°) of the ratio to η = 0 against k_d/k")
code("""kds = [0.3, 3.0] if SMALL else [0.1, 0.3, 1.0, 3.0, 10.0]
b10 = np.geomspace(0.3, 12, 8 if SMALL else 24)
rows = []
for kd in kds:
    p0 = G.peak_curve(b10 * max(1.0, kd / 1.5) ** 0.5, eta=0.0, kd_over_k=kd, harmonics=H, batch=B).peaks[:, 1]
    p1 = G.peak_curve(b10 * max(1.0, kd / 1.5) ** 0.5, eta=0.9, delta=0.0, kd_over_k=kd, harmonics=H, batch=B).peaks[:, 1]
    p2 = G.peak_curve(b10 * max(1.0, kd / 1.5) ** 0.5, eta=0.9, delta=np.pi / 2, kd_over_k=kd, harmonics=H, batch=B).peaks[:, 1]
    rows.append((kd, (p2 / p0).max(), (p1 / p0).min()))
    print(f"kd/k = {kd:5.2f}: max ratio (delta=90) {rows[-1][1]:.3f}, min ratio (delta=0) {rows[-1][2]:.3f}")
rows = np.array(rows)
fig, ax = plt.subplots(figsize=(6, 4))
ax.semilogx(rows[:, 0], rows[:, 1], "ro-", label="δ = 90°, max"); ax.semilogx(rows[:, 0], rows[:, 2], "bs-", label="δ = 0°, min")
ax.set_xlabel("k_d/k"); ax.set_ylabel("ṽ/ṽ(η=0)"); ax.legend()
fig.savefig(OUT / "griffin_fig810.png", dpi=110, bbox_inches="tight"); plt.close(fig)
print(f"total {time.perf_counter() - T0:.0f} s")""")

md("""## Agreement with the thesis (numbers from the HBJAX_SMALL run: H = 3, 8 β values; rerun without it for H = 5, 40 β)

| thesis statement | ours | verdict |
|---|---|---|
| β_opt ≈ 1 (Fig 8.7) | β_opt ≈ 1.16 on the coarse β grid, peak ṽ ≈ 1.35 | agree |
| peak moves from Ω_f = 1 to √(1 + k_d/k) ≈ 1.58 (Fig 8.3) | 0.997 (β = 0.2) → 1.563 (β = 4) | agree |
| stuck peak ≈ 3 | 3.169 at β = 12 (linear stuck value 1/(2ζ√2.5) = 3.162) | agree |
| δ = 0°: η changes the FRF by only ±5 % (Fig 8.5) | ratio in [0.954, 1.049] | agree |
| δ = 90°: +60 % near resonance, −15 % after (Fig 8.4/8.6) | +41 % (Ω_f ≈ 1.17), −14 % (Ω_f ≈ 1.95) | decrement agrees; increment smaller (41 % vs 60 %) |
| in-phase: peak reduced by > 30 % near β = 5 (Fig 8.7b) | −25.5 % at β = 3.7 (coarse grid) | same trend, somewhat smaller |
| quadrature: peak raised ~25 % near β_opt | +18 % at β = 1.16 | same trend, smaller |
| Fig 8.10: ratios → 1 as k_d/k → 0; ≈ +40 % / −40 % at k_d/k = 10 | k_d/k = 0.3: 1.10 / 0.84; k_d/k = 3: 1.18 / 0.69 | trend agrees (large k_d/k not run in small mode) |

The thesis used single-harmonic HB; we balance H harmonics with the exact multi-harmonic
element, and with a varying normal load the friction force carries strong 0th and 2nd
harmonics, which is a plausible source of the smaller ratios. Newmark (state machine) and HB
(H = 9) agree on |v1| to 0.03 % at β = 5 (Fig 8.8 cell).
""")

nb.write("griffin_damper.ipynb")
