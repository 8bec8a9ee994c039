"""Write notebooks/nonlinear_modes.ipynb (run: .venv/bin/python notebooks/make_nonlinear_modes.py
[--execute [--full]]).

Executed by tests/test_notebooks.py with HBJAX_SMALL=1 (one loading case, coarse sweeps); figures are shown
inline and also written to $HBJAX_NOTEBOOK_OUT/nonlinear_modes/ when that is set.
"""

from _nbgen import Notebook

nb = Notebook("nonlinear_modes")
md, code = nb.md, nb.code

md(r"""# Nonlinear modes of the Griffin friction damper: backbones, synthesis, design, harmonics

The extended periodic motion concept (EPMC, Krack 2015) adds the negative damping $-\xi M\dot x$ that makes the
damped free vibration periodic; continued over the modal amplitude $a$ it gives the **backbone** ω(a) and the
**modal damping ratio** $D(a) = \xi/(2\omega)$ of a friction-damped structure (`hb.nonlinear_mode`).

1. The backbone of the Griffin damper ($k_d/k = 1.5$): from the stuck frequency $\sqrt{1 + k_d/k}$ to the free one.
2. Single nonlinear mode theory: the forced response synthesised from the backbone against the full FRF.
3. Damper design by modes vs by the forced peak (thesis Fig 8.7): where the two optimal β differ, and why.
4. Adaptive harmonic truncation: the error estimate and `harmonics="auto"` on the damper and on the ring.

""" + nb.stored("one harmonic throughout, η = 0 only and 5 β values in §3, in §4 the truncation bound along the "
                "one-harmonic branches",
                "H = 5 in §1, H = 3 in §2, η = 0 and η = 0.9 at δ = 0° and 90° with 25 β values in §3, "
                "`harmonics=\"auto\"` on the damper and the ring in §4"))

nb.setup(r"""
import jax, jax.numpy as jnp
from hbjax.elements import griffin_describing_function
from hbjax.studies.modal_design import ModalDamping
print("settings:", "small (CI)" if SMALL else "full")""")

md(r"""## 1. The backbone

Unknowns: the normalised shape Ψ = X/a, ω and ξ; equations: HB of the unforced system with $C - \xi M$, the
mass-weighted amplitude of the fundamental $\hat X_1^H M\hat X_1 = a^2$, and a phase condition (the modal
coordinate in quadrature with the modal forcing, i.e. the phase of the forced resonance). With one harmonic and
constant normal load, ω(a) and D(a) are Griffin's describing function in closed form: the first check.""")

code(r"""griffin = lambda beta=1.1, zeta=0.1, eta=0.0, delta=0.0: hb.models.griffin(kd_over_k=1.5, zeta=zeta, beta=beta,
                                                                              eta=eta, delta=delta)
m0 = griffin()
mode1 = hb.nonlinear_mode(m0, amplitude=(0.1, 100.0), harmonics=1)
H_HI = 1 if SMALL else 5  # CI settings: one harmonic only (one compiled continuation for the whole notebook)
mode5 = mode1 if SMALL else hb.nonlinear_mode(m0, amplitude=(0.1, 100.0), harmonics=H_HI)
a = mode1.amplitude()
c1, s1 = griffin_describing_function(a, 1.5, 1.1)
w_cf = np.sqrt(1 + c1 / a)
D_cf = (0.2 - s1 / (a * w_cf)) / (2 * w_cf)
print(f"H = 1 vs closed form: max |Δω| = {np.max(abs(mode1.omega - w_cf)):.1e}, max |ΔD| = {np.max(abs(mode1.modal_damping - D_cf)):.1e}")
assert np.max(abs(mode1.omega - w_cf)) < 1e-10 and np.max(abs(mode1.modal_damping - D_cf)) < 1e-10
k = np.argmax(mode5.modal_damping)
print(f"H = {H_HI}: {mode5.n_points} points; largest damping ratio D = {mode5.modal_damping[k]:.4f} at a = {mode5.amplitude()[k]:.3f}"
      f" (ω = {mode5.omega[k]:.4f}); stick limit a = β/k_d = {1.1 / 1.5:.4f}")
fig = hb.plot.backbone([mode1] if SMALL else [mode1, mode5], labels=["H = 1 (= closed form)", f"H = {H_HI}"],
                       title="Griffin damper, k_d/k = 1.5, β = 1.1, ζ = 0.1, η = 0")
save(fig, "backbone")""", figure=True)

md(r"""## 2. Forced response from the mode

At each level a the forced response reaches the Ω that solve
$(\omega^2-\Omega^2)^2 + (c\,\Omega + \omega(\xi - c))^2 = |\psi_1^H\hat f|^2/a^2$ (the structure's viscous part
$c = \psi_1^H C\psi_1$ scales with Ω, the friction part does not). A lightly damped damper (ζ = 0.01) against the
full HB continuation at the same H: the peaks agree within 1 %.""")

code(r"""H = 1 if SMALL else 3
m_light = griffin(zeta=0.01)
mode_light = hb.nonlinear_mode(m_light, amplitude=(0.1, 100.0), harmonics=H)
syn = hb.synthesise_frf(mode_light)
full = hb.frf(m_light, omega=(0.8, 2.0), harmonics=H, events=(hb.AmplitudePeak(measure="h1"),))
top = max((e for e in full.events if e.kind == "peak"), key=lambda e: float(full.basis.harmonic_amplitude(e.X, 0, 1)))
a_full = float(full.basis.harmonic_amplitude(top.X, 0, 1))
print(f"peak: synthesised a = {float(syn.peak.modal_amplitude):.5f} at Ω = {float(syn.peak.omega):.5f}; "
      f"full FRF a = {a_full:.5f} at Ω = {top.omega:.5f} ({100 * (float(syn.peak.modal_amplitude) / a_full - 1):+.2f} %)")
assert abs(float(syn.peak.modal_amplitude) / a_full - 1) < 1e-2
fig = hb.plot.synthesis(syn, full, title=f"ζ = 0.01, β = 1.1, H = {H}: one mode vs the full FRF")
fig.axes[0].set_xlim(0.9, 1.8); fig.axes[0].set_ylim(0, 1.3 * a_full)
save(fig, "synthesis")""", figure=True)

md(r"""## 3. Design by modes vs by the forced peak (Fig 8.7)

Fig 8.7 of the thesis picks β by the peak of the forced response (ζ = 0.1, one harmonic). Here the same two
ways, both by `hb.studies.optimise` (gradients by the implicit function theorem, optimistix L-BFGS on log β,
then Newton on the optimality condition):

- **forced peak**: minimise the peak of the response synthesised from the mode (`objective="synthesised_peak"`);
- **modal damping**: maximise D at the design level a* (`objective="modal_damping"`), a* = the optimal peak level.

They differ. At the peak the input balances the dissipation, $|F| \approx a\,\xi\omega = 2D\omega^2 a$, so the
smallest peak maximises the dissipation per cycle $D\omega^2$ at the peak level (envelope theorem), not
$D = \xi/(2\omega)$. More slip (smaller β) lowers ω, and D gains from it at the same dissipation: the modal optimum
lies at a smaller β, and its forced peak is higher. Maximising $D\omega^2$ (`measure="dissipation"`) at a*
(`ModalDamping((a*,), measure="dissipation")`) recovers the forced optimum. Each mode of the sweep is one compiled
continuation, each peak one Newton solve.""")

code(r"""cases = [(0.0, 0.0)] if SMALL else [(0.0, 0.0), (0.9, 0.0), (0.9, np.pi / 2)]
betas = np.linspace(0.6, 3.0, 5 if SMALL else 25)

results = {}
for eta, delta in cases:
    build = lambda beta, eta=eta, delta=delta: griffin(beta=beta, eta=eta, delta=delta)
    modes = [hb.nonlinear_mode(build(b), amplitude=(0.1, 100.0), harmonics=1) for b in betas]
    sweep = np.array([float(hb.synthesised_peak(build(b), guess=m).modal_amplitude) for b, m in zip(betas, modes)])
    res_peak = hb.studies.optimise(build(1.0), params=("beta",), objective="synthesised_peak", amplitude=(0.1, 100.0),
                                   harmonics=1)
    beta_peak, a_star = res_peak.params["beta"], res_peak.value
    D_star = np.array([np.interp(np.log10(a_star), np.log10(m.amplitude()), m.modal_damping) for m in modes])
    opt_modal = {}
    for measure in ("ratio", "dissipation"):
        res_modal = hb.studies.optimise(build(beta_peak), params=("beta",), objective=ModalDamping((a_star,), measure),
                                        harmonics=1)
        opt_modal[measure] = res_modal.params["beta"]
    peak_at_modal = float(hb.synthesised_peak(build(opt_modal["ratio"]), guess=hb.nonlinear_mode(
        build(opt_modal["ratio"]), amplitude=(0.1, 100.0), harmonics=1)).modal_amplitude)
    results[(eta, delta)] = dict(sweep=sweep, a_star=a_star, beta_peak=beta_peak, D_star=D_star, **opt_modal,
                                 peak_at_modal=peak_at_modal)
    print(f"η = {eta}, δ = {np.degrees(delta):.0f}°: β_peak = {beta_peak:.4f} (peak a* = {a_star:.4f}); "
          f"max D at a*: β = {opt_modal['ratio']:.4f} (its peak {peak_at_modal:.4f}, "
          f"+{100 * (peak_at_modal / a_star - 1):.1f} %); max Dω² at a*: β = {opt_modal['dissipation']:.4f}")
    assert sweep.min() >= a_star * (1 - 1e-9)                        # the optimiser beats the sweep
    if eta == 0.0:  # (checked in the CI run)
        assert opt_modal["ratio"] < 0.8 * beta_peak                   # the modal optimum: more slip
        assert abs(opt_modal["dissipation"] / beta_peak - 1) < 0.05   # dissipation at a* ~ the forced optimum""")

md(r"""**Checks** (η = 0, one harmonic, one DOF): the mode is then Griffin's describing function in closed form,
$\omega^2 = 1 + c_1/a$, $\xi = 2\zeta - s_1/(a\omega)$, and the synthesised response is the one-harmonic HB
equation $[(1 + c_1/a - \Omega^2)^2 + (2\zeta\Omega - s_1/a)^2]\,a^2 = 1$, whose largest root over Ω is the peak.
Against these: both objectives' values, their implicit gradients (finite differences of the closed forms) and
both optima (SciPy on the closed forms). The values and gradients are those of the core functions the objectives
are made of (`hb.nonlinear_mode_at`, `hb.synthesised_peak`, differentiated by `jax.grad`).""")

code(r"""from scipy.optimize import brentq, minimize_scalar
KD, ZETA = 1.5, 0.1

def D_cf(beta, a):
    c1, s1 = griffin_describing_function(a, KD, beta)
    w = np.sqrt(1 + c1 / a)
    return (2 * ZETA - s1 / (a * w)) / (2 * w)

def peak_cf(beta):
    def g(a):  # min over Ω of the one-harmonic equation, minus 1 (stationary Ω: a cubic)
        c1, s1 = griffin_describing_function(a, KD, beta)
        w2, d = 1 + c1 / a, -s1 / a
        r = np.roots([4.0, 0.0, 8 * ZETA**2 - 4 * w2, 4 * ZETA * d])
        om = r[(abs(r.imag) < 1e-12) & (r.real > 0)].real
        return min((w2 - o**2) ** 2 + (2 * ZETA * o + d) ** 2 for o in om) * a**2 - 1.0
    grid = np.geomspace(0.1, 100.0, 120)
    vals = [g(a) for a in grid]
    k = max(i for i in range(len(grid) - 1) if vals[i] <= 0 < vals[i + 1])
    return brentq(g, grid[k], grid[k + 1], xtol=1e-15, rtol=1e-15)

build0 = lambda beta: griffin(beta=beta)
r, h = results[(0.0, 0.0)], 1e-5
mode_b1 = hb.nonlinear_mode(build0(1.0), amplitude=(0.1, 100.0), harmonics=1)
v, g = jax.value_and_grad(lambda lb: hb.nonlinear_mode_at(build0(jnp.exp(lb)), r["a_star"], guess=mode_b1,
                                                          warn=False).modal_damping)(0.0)
fd = (D_cf(np.exp(h), r["a_star"]) - D_cf(np.exp(-h), r["a_star"])) / (2 * h)
mode_b12 = hb.nonlinear_mode(build0(1.2), amplitude=(0.1, 100.0), harmonics=1)
vp, gp = jax.value_and_grad(lambda lb: hb.synthesised_peak(build0(1.2 * jnp.exp(lb)), guess=mode_b12,
                                                           warn=False).modal_amplitude)(0.0)
fdp = (peak_cf(1.2 * np.exp(h)) - peak_cf(1.2 * np.exp(-h))) / (2 * h)
b_peak = minimize_scalar(peak_cf, bounds=(0.6, 3.0), method="bounded", options={"xatol": 1e-9}).x
b_modal = minimize_scalar(lambda b: -D_cf(b, r["a_star"]), bounds=(0.2, 2.0), method="bounded",
                          options={"xatol": 1e-10}).x
checks = {"D(a*; 1.0)": (float(v), D_cf(1.0, r["a_star"])), "dD/dlogβ": (float(g), fd),
          "peak(1.2)": (float(vp), peak_cf(1.2)), "dpeak/dlogβ": (float(gp), fdp),
          "β_peak": (r["beta_peak"], b_peak), "β maximising D(a*)": (r["ratio"], b_modal)}
for name, (ours, ref) in checks.items():
    print(f"{name:>20}: hbjax {ours:.10f}   closed form {ref:.10f}   rel. diff {abs(ours / ref - 1):.1e}")
tol = {"D(a*; 1.0)": 1e-10, "dD/dlogβ": 1e-6, "peak(1.2)": 1e-9, "dpeak/dlogβ": 1e-5, "β_peak": 1e-5,
       "β maximising D(a*)": 1e-5}
assert all(abs(ours / ref - 1) < tol[name] for name, (ours, ref) in checks.items())""")

code(r"""r = results[(0.0, 0.0)]
fig, axes = plt.subplots(1, 2, figsize=(11, 4))
hb.plot.curves(betas, {f"η={eta}, δ={np.degrees(delta):.0f}°": v["sweep"] for (eta, delta), v in results.items()},
               ax=axes[0], xlabel="β = fN₀/Q₁ (–)", ylabel="synthesised peak a (units of Q₁/k)",
               title="forced peak from the modes (Fig 8.7 a)")
for line, v in zip(axes[0].get_lines(), results.values()):
    axes[0].plot(v["beta_peak"], v["a_star"], "*", ms=12, color=line.get_color())
hb.plot.curves(betas, {"D(a*)": r["D_star"]}, ax=axes[1], xlabel="β = fN₀/Q₁ (–)",
               ylabel="modal damping ratio D at a* (–)", title=f"modal damping at the design level a* = {r['a_star']:.3f}")
axes[1].axvline(r["beta_peak"], color="k", ls=":", lw=1, label="β minimising the forced peak")
axes[1].axvline(r["ratio"], color="tab:red", ls="--", lw=1, label="β maximising D(a*)")
hb.plot.legend(axes[1])
save(fig, "design_by_modes")""", figure=True)

md(r"""With varying normal load (full run) the mode sees the load with the phase of the forced resonance (its phase
condition), so the same comparison holds per loading case; the modal optimum stays on the slip side.

## 4. How many harmonics?

`hb.truncation_error` embeds a solution in a basis with more harmonics and takes one Newton step there: the step
is the first-order error of the truncation (displacement RMS, frequency, damping ratio). `harmonics="auto"` grows
H until 1.5 × that estimate is below `tol`, solving each trial on one compiled reference basis with the higher
harmonics pinned to zero. On the damper, the kinks of stick–slip make the coefficients decay slowly; on the ring
(chapter 9) the velocity polynomial at the thesis's scaling needs H = 7 for 10⁻³, and one harmonic is 6 % off —
which is also why one harmonic gets the ring's stability wrong (README, chapter 9). With the full settings the
cell below runs `harmonics="auto"`: the damper's mode (ζ = 0.02, a = 0.5..20) gets H = 3 for 10⁻² (bounds 0.038,
0.038, 0.006 for H = 1, 2, 3: odd harmonics only, so H = 2 gains nothing), the ring's two-mass state H = 7 for
10⁻³ (0.061 at H = 1); both are tests in `tests/test_truncation.py`. The CI settings show the bound along the
one-harmonic branches instead.""")

code(r"""if SMALL:  # CI: the bound along the one-harmonic branches above; harmonics="auto" in the full settings
    errs = {"ζ = 0.1": (mode1, hb.truncation_error(mode1)), "ζ = 0.01": (mode_light, hb.truncation_error(mode_light))}
    fig, ax = plt.subplots(figsize=(6.4, 4))
    for label, (m, e) in errs.items():
        ax.loglog(m.amplitude(), e.displacement, label=f"{label}: displacement (relative RMS)")
        ax.loglog(m.amplitude(), abs(e.damping), "--", label=f"{label}: damping ratio (relative)")
    ax.set(xlabel="modal amplitude a", ylabel="estimated truncation error (–)",
           title="hb.truncation_error along the one-harmonic Griffin modes")
    hb.plot.legend(ax)
    print("bound (1.5 × the largest estimate) per branch:", {k: f"{e.value:.2g}" for k, (m, e) in errs.items()})
    assert all(0 < e.value < 0.1 for m, e in errs.values())  # one harmonic: a few per cent (full run: H = 3)
else:
    auto_mode = hb.nonlinear_mode(griffin(zeta=0.02), amplitude=(0.5, 20.0), harmonics="auto", tol=1e-2)
    tr = auto_mode.info["truncation"]
    print("Griffin mode, tol 1e-2: H =", tr.harmonics, "| bound per trial H:",
          {h: f"{v:.2g}" for h, v in tr.estimates.items()})
    assert tr.estimates[tr.harmonics] <= 1e-2 and all(v > 1e-2 for h, v in tr.estimates.items() if h < tr.harmonics)
    fig = hb.plot.curves(list(tr.estimates), {"Griffin mode (branch, tol 1e-2)": list(tr.estimates.values())},
                         logy=True, xlabel="harmonics H", ylabel="truncation-error bound (–)",
                         reference=("tol = 1e-2", 1e-2), title="harmonics='auto': the estimate per trial H")
    # the ring (chapter 9): a 12-DOF solve up to H = 7, also checked in tests/test_truncation.py
    from hbjax.models.ring import single_oscillator_amplitude
    n = 12
    ring = hb.models.ring(n=n, xi1=0.1)
    X = np.zeros((2, n)); X[0, :2] = single_oscillator_amplitude(0.1)[1]
    s1 = hb.solve(ring, omega=1.0, harmonics=(1,), guess=X.reshape(-1))
    auto_ring = hb.auto_harmonics(ring, float(s1.omega), tol=1e-3, guess=s1)
    print("ring, two-mass in-phase state, tol 1e-3: H =", auto_ring.harmonics,
          "| bound per trial H:", {h: f"{v:.2g}" for h, v in auto_ring.estimates.items()})
    ax = fig.axes[0]
    ax.plot(list(auto_ring.estimates), list(auto_ring.estimates.values()), "s-", ms=4,
            label="ring state (solve, tol 1e-3)")
    hb.plot.legend(ax)
save(fig, "auto_harmonics")""", figure=True)

nb.write()
