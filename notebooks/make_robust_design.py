"""Write notebooks/robust_design.ipynb (run: .venv/bin/python notebooks/make_robust_design.py [--execute]).

Executed by tests/test_notebooks.py with HBJAX_SMALL=1 (a small sample, H = 3); the figure is shown inline and
also written to $HBJAX_NOTEBOOK_OUT/robust_design/ when that is set.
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

The stored outputs are from a `HBJAX_SMALL` run (24 samples, H = 3).""")

nb.setup(r"""
import tempfile
N = 24 if SMALL else 2000
H = 3 if SMALL else 5
OMEGA = (0.5, 2.5)
NOMINAL = dict(beta=1.1, kd_over_k=1.5, zeta=0.1)      # η = 0.9, δ = 90° (the model's defaults)
print("settings:", "small (CI)" if SMALL else "full", f"N = {N}, H = {H}")""")

md(r"""## The nominal design and the sample

`scatter:NOMINAL:0.2` draws uniformly in NOMINAL·[0.8, 1.2], independently per parameter (one seeded
generator per parameter).""")

code(r"""nominal = hb.studies.peak(hb.models.griffin(**NOMINAL), omega=OMEGA, harmonics=H)
print(f"nominal peak max|v| = {float(nominal.amplitude):.6f} Q1/k at Ω = {float(nominal.omega):.6f}")

sets = hb.sweep.sample(N, seed=0, **{k: ("scatter", v, 0.2) for k, v in NOMINAL.items()})
table = hb.sweep.run(sets, hb.sweep.Peak(omega=OMEGA, harmonics=H), model=hb.models.griffin,
                     out=tempfile.mkdtemp(), chunk=8)
print(table, "| statuses:", dict(zip(*np.unique(table["status"], return_counts=True))))
assert table.complete and table.ok.all()""")

md(r"""## Checks

The sweep's peak of a set equals `hb.studies.peak` called on that set alone; every sampled design's peak is a
local maximum of its FRF, so it is at least the FRF's largest branch point (an independent, coarser
measure); and viscous damping lowers the peak: the regression of ln(peak) on the logarithms of the three
parameters has a negative ζ coefficient.""")

code(r"""for i in (0, N - 1):
    one = hb.studies.peak(hb.models.griffin(**sets.row(i)), omega=OMEGA, harmonics=H)
    assert abs(float(one.amplitude) - table["amplitude"][i]) < 1e-9 * float(one.amplitude)
    br = hb.frf(hb.models.griffin(**sets.row(i)), omega=OMEGA, harmonics=H)
    assert table["amplitude"][i] >= br.amplitude(0).max() * (1 - 1e-12)
A = np.column_stack([np.ones(N)] + [np.log(table[k]) for k in NOMINAL])
coef = np.linalg.lstsq(A, np.log(table["amplitude"]), rcond=None)[0]
print("d ln(peak) / d ln(p):", {k: round(float(c), 3) for k, c in zip(NOMINAL, coef[1:])})
assert coef[3] < 0""")

md(r"""## The distribution of the peak

Quantiles of the peak over the sample (5 %, 50 %, 95 %) against the nominal design.""")

code(r"""q = table.quantiles("amplitude", (0.05, 0.5, 0.95))
print("quantiles of the peak (Q1/k):", {f"{100 * p:g} %": round(v, 5) for p, v in q.items()})
print(f"95 % quantile / nominal = {q[0.95] / float(nominal.amplitude):.4f}")
assert q[0.05] <= q[0.5] <= q[0.95]
fig = hb.plot.sweep_histogram(table, "amplitude", nominal=float(nominal.amplitude), bins=12 if SMALL else 40,
                              title=f"Griffin damper, β, k_d/k, ζ ± 20 %, {N} samples, H = {H}")
save(fig, "peak_distribution")""", figure=True)

nb.write()
