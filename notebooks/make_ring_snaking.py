"""Generate notebooks/ring_snaking.ipynb (chapter 9: the self-excited ring) with nbformat.

Run: .venv/bin/python notebooks/make_ring_snaking.py [--execute [--full]] (stores its outputs, see _nbgen.py).
"""

from _nbgen import Notebook

nb = Notebook("ring_snaking")
md, code = nb.md, nb.code


md(r"""
# Chapter 9 — snaking in a self-excited oscillator chain with cyclic symmetry

The ring of `hb.models.ring` (eq. 9.3): $\tilde x_n'' + q_2\tilde x_n' - q_3\tilde x_n'^3 + q_4\tilde x_n'^5 + \tilde x_n -
\eta_\Delta(\tilde x_{n+1} + \tilde x_{n-1} - 2\tilde x_n) = 0$, $q_2 = 2\xi_1$, $q_3 = 2\xi_3\omega_0^2x_0^2$,
$q_4 = 2\xi_5\omega_0^4x_0^4$ with $\omega_0 = 2\pi$, $x_0 = 1$, $\xi_3 = 0.3$, $\xi_5 = 0.1$, $\eta_\Delta = 0.01$.

With `HBJAX_SMALL` set (CI) the notebook uses few seeds and short settling. """ + nb.stored(
    "2 time-integration points in Fig. 9.3, settling over t = 600 in Fig. 9.7, 2 anti-continuum seeds, "
    "300 points per branch",
    "6 time-integration points, settling over t = 2000, the 12 anti-continuum seeds of k = 1 … 12 alternating "
    "masses, 800 points per branch") + """ The full catalogue (with branch switching) is the CLI's job:
`hbjax ring isolas --out out/ring` (set `HBJAX_RING_CATALOGUE=out/ring/catalogue` to plot it here). Set
`HBJAX_NOTEBOOK_OUT` to also write every figure as a PNG.
""")

nb.setup(r"""
from hbjax.models.ring import (single_oscillator_fold, single_oscillator_amplitude, linear_frequencies,
                               linear_modes)
from hbjax.timeint import smooth
from hbjax.studies.isolas import (trace_isolas, anticontinuum_seeds, Catalogue, localisation_pattern,
                                  canonical_pattern, u_max)
warnings.simplefilter("ignore", RuntimeWarning)
XI1 = r"linear damping $\xi_1$ (–)"
U_LABEL = r"$\tilde U_{max} = \frac{1}{2}\sum_i x_{max,i}^2$ (–)"
print("settings:", "small (CI)" if SMALL else "full")
""")

md(r"""
## Fig. 9.3 — the single oscillator: subcritical Hopf at ξ1 = 0, fold at ξ1* = 9ξ3²/(40ξ5) = 0.2025

HB with one harmonic and with (1, 3), Floquet stability (Hill), and time-integration steady states.
""")

code(r"""
m1 = hb.models.ring(n=1, xi1=0.1, coupling=0.0)
branches = {}
for hs in [(1,), (1, 3)]:
    g = np.zeros(2 * len(hs)); g[0] = 0.28
    s = hb.solve(m1, omega=1.0, harmonics=hs, guess=g)
    br = hb.continuation(m1, "xi1", s, bounds=(-0.4, 0.6), direction=1, ds=0.01, ds_max=0.02, max_points=300)
    branches[hs] = hb.stability(br, locate=False)
xi_f, r_f = single_oscillator_fold()
fold = [e for e in branches[(1,)].folds() if e.param > 0.1][0]
assert abs(fold.param - 0.2025) < 1e-8 and abs(np.hypot(*fold.X[:2]) - r_f) < 1e-8
# time integration at a few xi1 (the model's parameters are traced: one compilation)
xis = np.array([-0.3, -0.1, 0.0, 0.05, 0.1, 0.15]) if not SMALL else np.array([-0.2, 0.1])
U_ti = []
for xi in xis:
    ss = smooth.steady_state(hb.models.ring(n=1, xi1=xi, coupling=0.0), np.array([[0.3]]), t_settle=300.0)
    U_ti.append(0.5 * ss.amplitude[0, 0] ** 2)
U_ti = np.array(U_ti)
U_max = u_max  # U = ½ Σ_i x_max,i² at every point (one mass here)
fig, ax = plt.subplots(figsize=(7, 4.5))
hb.plot.frf([branches[(1,)], branches[(1, 3)]], x="param", measure=U_max, ax=ax, labels=["HB, H = 1", "HB, H = (1, 3)"],
            xlabel=XI1, ylabel=U_LABEL, title="Fig. 9.3: single oscillator (dashed: unstable)")
ax.plot(xis, U_ti, "o", mfc="none", color="k", label="time integration")
ax.plot([-0.4, 0.6], [0, 0], color="C0", lw=1.6)
hb.plot.legend(ax, stability=True)
save(fig, "fig9_3")
# (1, 3) is closer to time integration than one harmonic, on the upper branch at xi1 = 0.1
i = np.argmin(np.abs(xis - 0.1))
U1 = 0.5 * single_oscillator_amplitude(0.1)[1] ** 2
b13 = branches[(1, 3)]
U13 = 0.5 * b13.amplitude(0)[0] ** 2
print(f"xi1 = 0.1: U_max TI {U_ti[i]:.5f}, HB(1,3) {U13:.5f}, HB(1) {U1:.5f}")
assert abs(U13 - U_ti[i]) < 0.025 * U_ti[i] and abs(U13 - U_ti[i]) < 0.5 * abs(U1 - U_ti[i])
""", figure=True)

md(r"""
## Linear ring (eqs 9.10–9.13, Fig. 9.4)

The model's natural frequencies are $\omega_p = \sqrt{1 + 2\eta_\Delta(1-\cos 2\pi p/N)}$: eq. 9.10 as printed is
$\omega_p^2$; the thesis's table is the square root (its ω5 = 1.019 rounds 1.01849 up).
""")

code(r"""
n = 12
m12 = hb.models.ring(n=n, xi1=0.1)
w_model = np.sqrt(np.linalg.eigvalsh(np.asarray(m12.K)))
w_closed = linear_frequencies(n, 0.01)
assert np.max(np.abs(w_model - np.sort(np.r_[w_closed, w_closed[1:-1]]))) < 1e-12
print("omega_p:", np.round(w_closed, 5), " thesis table: 1, 1.001, 1.005, 1.010, 1.015, 1.019, 1.020")
Phi, p = linear_modes(n)
fig = hb.plot.shapes((Phi / np.abs(Phi).max(axis=0)).T, titles=[f"p = {q}" for q in p], ncols=6,
                     suptitle="Fig. 9.4: cyclic normal modes")
save(fig, "fig9_4")
""", figure=True)

md(r"""
## Fig. 9.7 — time integration vs one-harmonic HB at ξ1 = 0.1 (1, 5, 8, 12 masses kicked)

Steady states by time integration (Dormand–Prince 8, rtol 1e-10), their stability from the monodromy matrix,
and the one-harmonic HB polish (Newton from the FFT of one period).
""")

code(r"""
kicks = {1: [1], 5: [1, -1, 1, -1, 1], 8: [1, -1] * 4, 12: [1, -1] * 6}
x0 = np.zeros((len(kicks), n))
for r, (k, sg) in enumerate(kicks.items()):
    x0[r, :k] = 0.3 * np.array(sg)
ss = smooth.steady_state(m12, x0, t_settle=600.0 if SMALL else 2000.0, harmonics=(1, 3, 5))
pol = smooth.to_solutions(m12, ss, harmonics=(1,), only_periodic=False)
fig, axs = plt.subplots(2, len(kicks), figsize=(13, 5.5))
ti_states, bars = [], []
for c, k in enumerate(kicks):
    tr = smooth.integrate(m12, ss.y[c:c + 1, :n], ss.y[c:c + 1, n:], (0.0, 3 * ss.period[c]), n_samples=300)
    hb.plot.time_history(tr.t, tr.x[0], ax=axs[0, c], xlabel="time (–)", ylabel="displacements x_i (–)",
                         title=f"{k} kicked: {smooth.SteadyStatus(int(ss.status[c])).name}", lw=0.8)
    r_hb = np.hypot(*np.asarray(pol[c].X).reshape(2, n))
    bars.append([0.5 * ss.amplitude[c] ** 2, 0.5 * r_hb ** 2])
    ti_states.append((k, ss.status[c], pol[c]))
hb.plot.shapes(np.array(bars), ax=axs[1], labels=["TI", "HB, H = 1"], ylabel="energy per mass (–)",
               titles=[f"{k} kicked" for k in kicks])
fig.suptitle("Fig. 9.7: time integration vs one-harmonic HB, xi1 = 0.1"); fig.tight_layout()
save(fig, "fig9_7")
# the 1-mass and the 12-mass (out-of-phase) states: periodic, and HB reproduces TI's energy per mass within 8 %
for c in (0, 3):
    assert int(ss.status[c]) == smooth.SteadyStatus.PERIODIC
    r_hb = np.hypot(*np.asarray(pol[c].X).reshape(2, n)); vib = ss.amplitude[c] > 0.1
    err = np.max(np.abs(r_hb[vib] ** 2 - ss.amplitude[c][vib] ** 2) / ss.amplitude[c][vib] ** 2)
    print(f"{list(kicks)[c]} masses: HB/TI energy error {err:.3%}")
    assert err < 0.08
""", figure=True)

md(r"""
## Isolas (Figs 9.5, 9.6, 9.8–9.12)

Seeds: the polished TI states and anti-continuum guesses (blocks of k masses on the single-oscillator upper
limit cycle, out of phase); every seed is continued in both directions with Hill stability; duplicates are
removed modulo rotations, reflections, sign and time shift.
""")

code(r"""
cat_dir = os.environ.get("HBJAX_RING_CATALOGUE")
if cat_dir and (Path(cat_dir) / "catalogue.json").exists():
    cat = Catalogue.load(cat_dir)
else:
    seeds = [s for k, st, s in ti_states if int(s.status) == 0]
    pats = ["+" + "0" * 11, "+-+" + "0" * 9] if SMALL else [
        "".join("+-"[j % 2] for j in range(k)) + "0" * (n - k) for k in range(1, n + 1)]
    seeds += anticontinuum_seeds(m12, pats)
    cat = trace_isolas(m12, seeds, bounds=(-0.4, 0.6), ds=0.005, ds_max=0.02, max_points=300 if SMALL else 800,
                       batch=8, switch=False, out=None if OUT is None else OUT / "catalogue")
print({k: v for k, v in cat.summary().items() if k != "seconds"})  # (wall time left out)
closed = [b for b in cat.unique if b.closed]
assert len(closed) >= 1
for b in closed:
    assert 0 < b.param.min() and b.param.max() <= 0.2025 + 1e-6  # isolas live in the bistability zone
""")

code(r"""
fig = hb.plot.catalogue(cat, at=0.1, title="Fig. 9.5: symmetry-unique branches; red: the steps at xi1 = 0.1")
ax = fig.axes[0]
# the 'steps': at xi1 = 0.1 the stable points with k = 1..12 vibrating masses
steps = {}
for b, i in hb.plot.stable_states_at(cat, 0.1):
    k = n - localisation_pattern(cat.basis, b.X[i]).count("0")
    if k not in steps:
        steps[k] = (b.param[i], b.U_max[i], b.X[i])
for k, (x, U, X) in steps.items():
    ax.plot(x, U, "o", color="tab:red"); ax.annotate(str(k), (x, U), fontsize=8)
save(fig, "fig9_5")
ks = sorted(steps)
fig = hb.plot.shapes([hb.plot.in_phase_shape(steps[k][2], n) for k in ks], titles=[f"{k} masses" for k in ks],
                     suptitle="Fig. 9.6: vibration shapes (in-phase component) at the steps")
save(fig, "fig9_6")
print("steps found (vibrating masses):", ks)
assert 1 in steps
""", figure=True)

md(r"""
With a kernel (and `pip install 'hbjax[widgets]'`) move through ξ1: the catalogue above is redrawn with the
slider's position, and the shapes of every stable state found there (no recomputation).
""")
code(r"""hb.plot.explore_catalogue(cat)""", widget=True)

code(r"""
# Figs 9.8-9.12: each closed isola with its shapes at its extreme-energy points
show = closed[:4]
fig, axs = plt.subplots(len(show), 3, figsize=(11, 2.8 * len(show)), squeeze=False)
for row, b in zip(axs, show):
    hb.plot.catalogue(cat, branches=[b], ax=row[0], xlabel=XI1, ylabel=r"$\tilde U_{max}$ (–)")
    ends = (int(np.argmin(b.U_max)), int(np.argmax(b.U_max)))
    hb.plot.shapes([hb.plot.in_phase_shape(b.X[i], n) for i in ends], ax=row[1:], color="C1",
                   titles=[f"xi1 = {b.param[i]:.3f}, {canonical_pattern(localisation_pattern(cat.basis, b.X[i]))}"
                           for i in ends])
    for i in ends:
        row[0].plot(b.param[i], b.U_max[i], "o", color="tab:red")
fig.suptitle("Figs 9.8-9.12: isolas and the shapes at their extreme energies"); fig.tight_layout()
save(fig, "fig9_8_12")
for b in show:
    gap = np.linalg.norm(b.y[-1] - b.y[0])
    assert gap < 0.05, gap  # closed on itself
""", figure=True)

nb.write()
