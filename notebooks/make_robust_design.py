"""Write notebooks/robust_design.ipynb (run: .venv/bin/python notebooks/make_robust_design.py [--execute [--full]]).

Executed by tests/test_notebooks.py with HBJAX_SMALL=1 (8 samples, H = 1, one compiled chunk); its three figures (the
FRFs of the nominal and the extreme designs, the peak against each parameter, the peak's distribution) are shown inline
and also written to $HBJAX_NOTEBOOK_OUT/robust_design/ when that is set.
"""

from _nbgen import Notebook

nb = Notebook("robust_design")
md, code = nb.md, nb.code

md(r"""# Robust design: the Griffin damper's peak under manufacturing scatter

A friction damper is designed for a nominal slip load β = fN₀/Q₁, contact stiffness ratio k_d/k and damping
ratio ζ; a manufactured one has each within about ±20 %. What peak response should the designer expect?
Here the exact FRF peak (`hb.studies.peak`: Newton on $R = 0,\ dA/ds = 0$) is computed for a random sample
of designs with `hb.sweep` — compiled batches of sets, written chunk by chunk to a Parquet table — and its
distribution summarised by quantiles.

The full study is 10⁴ samples, from the command line (resumable, on all cores or a Dask cluster):

    hbjax sweep griffin --sample beta=scatter:1.1:0.2 --sample kd_over_k=scatter:1.5:0.2 \
        --sample zeta=scatter:0.1:0.2 --n 10000 --seed 0 --harmonics 5 --job peak --out out/robust \
        --scheduler local:2

""" + nb.stored("8 samples, H = 1: one compiled chunk", "10⁴ samples at H = 5"))

nb.setup(r"""
import tempfile
N = 8 if SMALL else 10_000
H = 1 if SMALL else 5
CHUNK = 8 if SMALL else 64                             # sets per compiled batch (and per Parquet part)
OMEGA = (0.5, 2.5)
NOMINAL = dict(beta=1.1, kd_over_k=1.5, zeta=0.1)      # η = 0.9, δ = 90° (the model's defaults)
print("settings:", "small (CI)" if SMALL else "full", f"N = {N}, H = {H}")""")

md(r"""## The nominal design and the sample

`scatter:NOMINAL:0.2` draws uniformly in NOMINAL·[0.8, 1.2], independently per parameter (one seeded
generator per parameter).""")

code(r"""job = hb.sweep.Peak(omega=OMEGA, harmonics=H)
sets = hb.sweep.sample(N, seed=0, **{k: ("scatter", v, 0.2) for k, v in NOMINAL.items()})
table = hb.sweep.run(sets, job, model=hb.models.griffin, out=tempfile.mkdtemp(), chunk=CHUNK, progress=PROGRESS)
print(table, "| statuses:", dict(zip(*np.unique(table["status"], return_counts=True))))
assert table.complete and table.ok.all()

# the nominal design: a one-set sweep (padded to the chunk size, so it reuses the compiled programs)
nominal = hb.sweep.run(hb.sweep.grid(**{k: [v] for k, v in NOMINAL.items()}), job, model=hb.models.griffin,
                       out=tempfile.mkdtemp(), chunk=CHUNK)
A0 = float(nominal["amplitude"][0])
print(f"nominal peak max|v| = {A0:.6f} Q1/k at Ω = {float(nominal['omega'][0]):.6f}")""")

md(r"""## Checks

Every sampled design's peak is a local maximum of its FRF, so it is at least the largest branch point of the
continued FRF (`hb.sweep.FRFSummary`, an independent, coarser measure) and close above it; viscous damping
lowers the peak: the regression of ln(peak) on the logarithms of the three parameters has a negative ζ
coefficient. In the full run, the sweep's peak of two sets is also compared with `hb.studies.peak` called on
each set alone (another compile, so not at the CI setting; `tests/test_sweep.py` checks the job against the
closed-form Duffing peak).""")

code(r"""frf = hb.sweep.run(sets, hb.sweep.FRFSummary(omega=OMEGA, harmonics=H), model=hb.models.griffin,
                   out=tempfile.mkdtemp(), chunk=CHUNK)
gap = (table["amplitude"] - frf["peak_amplitude"]) / table["amplitude"]
print(f"peak above the largest FRF point by {gap.min():.1e} .. {gap.max():.1e} (relative)")
assert np.all(gap >= -1e-12) and np.all(gap < 1e-2)
if not SMALL:
    for i in (0, N - 1):
        one = hb.studies.peak(hb.models.griffin(**sets.row(i)), omega=OMEGA, harmonics=H)
        assert abs(float(one.amplitude) - table["amplitude"][i]) < 1e-9 * float(one.amplitude)
A = np.column_stack([np.ones(N)] + [np.log(table[k]) for k in NOMINAL])
coef = np.linalg.lstsq(A, np.log(table["amplitude"]), rcond=None)[0]
print("d ln(peak) / d ln(p):", {k: round(float(c), 3) for k, c in zip(NOMINAL, coef[1:])})
assert coef[3] < 0""")

md(r"""## The nominal design and the extremes of the sample

The FRFs (max|v| over the period) of the nominal design and of the sampled designs with the lowest and the
highest peak, continued over the whole range and their stability computed (`hb.stability`: stable parts solid,
unstable parts dashed); the stars are the peaks the sweep located. Each star lies on or just above its curve's
highest point: the continued FRF is a second, independent route to the same peak.""")

code(r"""lo, hi = int(np.argmin(table["amplitude"])), int(np.argmax(table["amplitude"]))
designs = {"nominal": NOMINAL, f"lowest peak (set {lo})": sets.row(lo), f"highest peak (set {hi})": sets.row(hi)}
peaks = {"nominal": (float(nominal["omega"][0]), A0)} | {
    name: (float(table["omega"][i]), float(table["amplitude"][i])) for name, i in zip(list(designs)[1:], (lo, hi))}
branches = [hb.stability(b) for b in hb.frf([hb.models.griffin(**p) for p in designs.values()], omega=OMEGA,
                                           harmonics=H)]
colors = ["black", "tab:blue", "tab:red"]
SYMBOL = {"beta": "β", "kd_over_k": "k_d/k", "zeta": "ζ"}
fig = hb.plot.frf(branches, labels=[f"{n}: " + ", ".join(f"{SYMBOL[k]} = {v:.3g}" for k, v in p.items())
                                    for n, p in designs.items()], colors=colors, xlabel="excitation frequency Ω (–)",
                  ylabel="max|v| (Q1/k)", title=f"Griffin damper, H = {H}: the nominal design and the sample's extremes")
ax = fig.axes[0]
ax.set_ylim(top=1.4 * max(a for _, a in peaks.values()))   # room for the legend above the curves
hb.plot.legend(ax, stability=not all(b.stable.all() for b in branches), loc="upper right")
for (w_pk, a_pk), c in zip(peaks.values(), colors):
    ax.plot(w_pk, a_pk, "*", ms=13, color=c)
for b, (name, (w_pk, a_pk)) in zip(branches, peaks.items()):
    top = float(np.max(b.amplitude(0)))
    print(f"{name:>24}: {int((~b.stable).sum())} of {b.n_points} points unstable; "
          f"peak {a_pk:.6f} at Ω = {w_pk:.4f}, highest FRF point {top:.6f}")
    assert top <= a_pk * (1 + 1e-9) and a_pk - top < 1e-2 * a_pk
save(fig, "frf_extremes")""", figure=True)

md(r"""## The peak against each parameter

Each sampled design against β, k_d/k and ζ in turn, with the fitted power law through the nominal values of the
other two (the regression of the checks above): the scatter about the line is what the other two parameters add.""")

code(r"""fig, axs = plt.subplots(1, 3, figsize=(11, 3.6), sharey=True, layout="constrained")
for j, (ax, (k, v0)) in enumerate(zip(axs, NOMINAL.items())):
    ax.plot(table[k], table["amplitude"], "o", ms=3 if N > 100 else 5, alpha=0.35 if N > 100 else 0.8,
            color="tab:blue", label="sampled designs")
    grid = np.linspace(0.8 * v0, 1.2 * v0, 50)
    others = sum(c * np.log(NOMINAL[n]) for i, (n, c) in enumerate(zip(NOMINAL, coef[1:])) if i != j)
    ax.plot(grid, np.exp(coef[0] + others + coef[1 + j] * np.log(grid)), "k-", lw=1.2,
            label=f"fit: peak ∝ ({SYMBOL[k]})^{coef[1 + j]:.2f}")
    ax.plot(v0, A0, "*", ms=13, color="tab:red", label="nominal design")
    ax.set_xlabel(f"{SYMBOL[k]} (–)")
    ax.legend(fontsize=7)
axs[0].set_ylabel("peak max|v| (Q1/k)")
fig.suptitle(f"Griffin damper, {N} samples (±20 %), H = {H}", fontsize=9)
save(fig, "peak_vs_parameters")""", figure=True)

md(r"""## The distribution of the peak

Quantiles of the peak over the sample (5 %, 50 %, 95 %) against the nominal design.""")

code(r"""q = table.quantiles("amplitude", (0.05, 0.5, 0.95))
print("quantiles of the peak (Q1/k):", {f"{100 * p:g} %": round(v, 5) for p, v in q.items()})
print(f"95 % quantile / nominal = {q[0.95] / A0:.4f}")
assert q[0.05] <= q[0.5] <= q[0.95]
fig = hb.plot.sweep_histogram(table, "amplitude", nominal=A0, bins=12 if SMALL else 40,
                              title=f"Griffin damper, β, k_d/k, ζ ± 20 %, {N} samples, H = {H}")
save(fig, "peak_distribution")""", figure=True)

nb.write()
