"""Write notebooks/bladed_disk.ipynb (run: .venv/bin/python notebooks/make_bladed_disk.py [--execute [--full]]).

Executed by tests/test_notebooks.py with HBJAX_SMALL=1 (H = 1, five damper loads, N = 6 for the mistuning with two
scatters, 40 linear and 2 HB samples each);
the figures are shown inline and also written to $HBJAX_NOTEBOOK_OUT/bladed_disk/ when that is set.
"""

from _nbgen import Notebook

nb = Notebook("bladed_disk")
md, code = nb.md, nb.code

md(r"""# Bladed disk with under-platform dampers

A disk of N identical sectors, each a rim mass, a platform and a blade tip (`hb.models.bladed_disk`, whose docstring
writes out the equations), with a friction damper between neighbouring platforms: a Jenkins contact whose slip force is
μ times the damper's centrifugal load $N = m_D r \Omega_0^2$. The blades are excited by engine order EO: blade j by
$Q\cos(\omega t + 2\pi\,\mathrm{EO}\,j/N)$.

- **Tuned**, the response is a travelling wave: sector j+1 is sector j shifted in time by $2\pi\mathrm{EO}/(N\omega)$,
  so `hb.frf(disk, ...)` solves **one sector** whose interface sees its neighbours by that shift (cost independent
  of N; `tests/test_cyclic.py` checks it against the full 24-sector HB to 1e-10).
- **Mistuned** (blade stiffnesses scattered), the symmetry is gone: `hb.studies.mistuned_peaks` solves the full
  assembly of every sample (linear: one complex solve per frequency; with friction: a batch of full HB FRFs) and
  reports each blade's peak, the amplification factor against the tuned disk and the localisation.

""" + nb.stored("H = 1, five damper loads; mistuning on N = 6, two scatters, 40 linear and 2 HB samples each",
                "H = 3; mistuning on N = 12 with 100 linear and 100 HB samples per scatter"))

nb.setup(r"""
from hbjax.models.bladed_disk import TIP
H = 1 if SMALL else 3
N, EO = 24, 3
N_MIS = 6 if SMALL else 12                      # sectors of the mistuning study
N_LIN, N_HB = (40, 2) if SMALL else (100, 100)  # samples per scatter: linear, full HB with friction
SIGMAS = (0.02, 0.05) if SMALL else (0.01, 0.03, 0.05)
disk = hb.models.bladed_disk(n_sectors=N, engine_order=EO)
print("settings:", "small (CI)" if SMALL else "full", f"H = {H}, mistuning on N = {N_MIS}, {N_HB} HB samples per σ")""")

md(r"""## Frequencies against nodal diameter (the ZZENF diagram)

`disk.frequencies()` solves one 3×3 eigenproblem per nodal diameter k (the block-circulant full matrices in the
Fourier basis over sectors), with the dampers stuck (their contact stiffness joins the platforms) or free (no
stiffness). Nodal diameters k and N−k have the same frequencies (travelling-wave pairs), so k = 0..N/2 is drawn.
The engine order EO = 3 excites nodal diameter 3 only (tuned); its crossing with the blade family is the resonance
the FRFs below sweep. Here the frequencies are also checked against the eigenvalues of the full 72-DOF assembly.""")

code(r"""stuck, free = disk.frequencies("stuck"), disk.frequencies("free")
full = disk.full()
from hbjax._cyclic.linear import full_tangent
K, _ = full_tangent(full, "stuck")
m = np.sqrt(np.diag(np.asarray(full.M)))
ref = np.sqrt(np.linalg.eigvalsh(K / m[:, None] / m[None, :]))
print(f"nodal-diameter frequencies vs the full assembly's eigenvalues: {np.max(np.abs(np.sort(stuck.ravel()) - ref)):.1e}")
assert np.max(np.abs(np.sort(stuck.ravel()) - ref)) < 1e-10
k = np.arange(N // 2 + 1)
fig, ax = plt.subplots(figsize=(6.5, 4))
for f in range(3):
    ax.plot(k, stuck[: N // 2 + 1, f], "o-", color="C0", ms=4, label="dampers stuck" if f == 0 else None)
    ax.plot(k, free[: N // 2 + 1, f], "s--", color="C1", ms=3, label="dampers free" if f == 0 else None)
ax.axvline(EO, color="0.5", lw=0.8)
ax.text(EO + 0.2, 6.5, f"EO = {EO}", color="0.4")
ax.set(xlabel="nodal diameter k", ylabel="natural frequency ω", ylim=(0, 8.5),
       title=f"Bladed disk, N = {N}: frequencies against nodal diameter")
ax.legend(loc="center right")
save(fig, "zzenf")
print("EO = 3, lowest family: stuck", round(stuck[EO, 0], 5), " free", round(free[EO, 0], 5))""", figure=True)

md(r"""## The tuned disk's forced response for several damper loads

The damper mass $m_D$ sets the normal load and so the slip force $S = \mu m_D r\Omega_0^2$. Light dampers slip freely
(the response approaches the free-damper resonance), heavy ones stick (the stuck resonance); in between, friction
dissipates and the peak has a minimum: the optimal normal load (Griffin 1980; the thesis's β_opt for one blade). All
loads are one batch of travelling-wave FRFs on the 3-DOF sector.""")

code(r"""masses = np.array([0.002, 0.01, 0.05, 0.3, 1.0] if SMALL else [0.002, 0.005, 0.01, 0.02, 0.05, 0.1, 0.3, 1.0])
BAND = (0.72, 0.95)                             # the free (0.780) and the stuck (0.844) resonances of ND 3
branches = hb.frf([disk.with_params(damper_mass=float(md_)) for md_ in masses], BAND, H, ds_max=0.01)
assert all(br.ok for br in branches)
w = np.linspace(*BAND, 800)
lin_stuck = np.abs(disk.linear_response(w, "stuck")[:, TIP])
lin_free = np.abs(disk.linear_response(w, "free")[:, TIP])
peaks = np.array([br.harmonic_amplitude(dof=TIP).max() for br in branches])
fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4))
a1.plot(w, lin_free, "k:", lw=1, label="free (no friction)")
a1.plot(w, lin_stuck, "k--", lw=1, label="stuck")
for md_, br in zip(masses, branches):
    a1.plot(br.omega, br.harmonic_amplitude(dof=TIP), lw=1.2, label=f"m_D = {md_:g}")
a1.set(xlabel="ω", ylabel="blade tip, first harmonic", yscale="log", title=f"Tuned disk, EO = {EO}, H = {H}")
a1.legend(fontsize=7, ncol=2)
slip = np.asarray(disk.params["mu"]) * masses * float(disk.params["radius"]) * float(disk.params["speed"]) ** 2
a2.loglog(slip, peaks, "o-")
a2.axhline(lin_stuck.max(), color="k", ls="--", lw=0.8)
a2.axhline(lin_free.max(), color="k", ls=":", lw=0.8)
a2.set(xlabel="slip force S = μ m_D r Ω0²", ylabel="peak amplitude", title="peak against damper load")
save(fig, "tuned_frf")
best = int(np.argmin(peaks))
print(f"lowest sampled peak {peaks[best]:.4f} at S = {slip[best]:.4g} (m_D = {masses[best]}); "
      f"free {lin_free.max():.3f}, stuck {lin_stuck.max():.3f}")
assert peaks[best] < 0.8 * min(lin_free.max(), lin_stuck.max()) and 0 < best < len(masses) - 1""", figure=True)

md(r"""## Mistuning: amplification and localisation

Each blade's airfoil stiffness is scaled by $1 + \delta_j$, $\delta_j \sim N(0, \sigma^2)$ (fixed seeds). The
amplification factor is the largest blade peak over the tuned peak; Whitehead (1966) bounds it by $(1 + \sqrt N)/2$
for a linear, lightly damped disk. Three cases per σ: no dampers (`damper=False`), dampers stuck (linear, the contact
stiffness couples the blades more strongly), and friction dampers at the damper load used above (full HB of every
mistuned sample, H = 1, one batch). The tuned reference of each case is its own tuned disk.""")

code(r"""mdisk = hb.models.bladed_disk(n_sectors=N_MIS, engine_order=EO)
nodamp = hb.models.bladed_disk(n_sectors=N_MIS, engine_order=EO, damper=False)
grid = np.linspace(0.80, 1.10, 301)
BAND_MIS = (0.82, 1.06)                         # the blade family of N = 6 or 12 (EO 3) and its mistuned spread
cases = {"no damper": [], "dampers stuck": [], "friction (HB)": []}
for i, sigma in enumerate(SIGMAS):
    dev = hb.studies.sample_deviations(sigma, N_LIN, N_MIS, seed=i)
    cases["no damper"].append(hb.studies.mistuned_peaks(nodamp, dev, grid, dampers="free"))
    cases["dampers stuck"].append(hb.studies.mistuned_peaks(mdisk, dev, grid))
    cases["friction (HB)"].append(hb.studies.mistuned_peaks(mdisk, dev[:N_HB], BAND_MIS, method="hb", harmonics=1,
                                                            ds_max=0.01))
bound = hb.studies.whitehead_bound(N_MIS)
print(f"Whitehead bound (1 + sqrt({N_MIS}))/2 = {bound:.3f}")
print(f"{'sigma':>6} " + " ".join(f"{c + ' mean/max':>26}" for c in cases))
for i, sigma in enumerate(SIGMAS):
    print(f"{sigma:6.2f} " + " ".join(f"{r[i].amplification.mean():12.3f} {r[i].amplification.max():12.3f} "
                                      for r in cases.values()))
for c in ("no damper", "dampers stuck"):
    assert all(np.all(r.amplification <= bound) for r in cases[c])
fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4))
for j, (c, rs) in enumerate(cases.items()):
    a1.plot(SIGMAS, [r.amplification.mean() for r in rs], "o-", color=f"C{j}", label=f"{c}: mean")
    a1.plot(SIGMAS, [r.amplification.max() for r in rs], "^:", color=f"C{j}", label=f"{c}: max")
a1.axhline(bound, color="k", lw=0.8)
a1.text(SIGMAS[0], bound * 0.97, "Whitehead bound", va="top", fontsize=8)
a1.set(xlabel="σ (blade stiffness scatter)", ylabel="amplification factor", title=f"N = {N_MIS}, EO = {EO}")
a1.legend(fontsize=7)
for j, (c, rs) in enumerate(cases.items()):
    a2.hist(rs[-1].amplification, bins=20, alpha=0.5, color=f"C{j}", label=c, density=True)
a2.axvline(bound, color="k", lw=0.8)
a2.set(xlabel="amplification factor", ylabel="density", title=f"σ = {SIGMAS[-1]}")
a2.legend(fontsize=8)
save(fig, "mistuning")""", figure=True)

md(r"""The friction column is a handful of samples in the CI run (the full run: 100 per σ), so its spread is only
indicative there. Checks of these numbers live in `tests/test_mistuning.py`: the linear peaks against a direct solve of
the hand-built full matrices (1e-10), Whitehead's bound on 2×100 samples, the full HB at zero mistuning against the
travelling-wave sector, and the HB blade peaks against independent solves.""")

nb.write()
