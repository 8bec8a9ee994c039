"""Write notebooks/damper_optimisation.ipynb (run: .venv/bin/python notebooks/make_damper_optimisation.py
[--execute [--full]]).

Executed by tests/test_notebooks.py with HBJAX_SMALL=1 (small sweeps); figures are shown inline and also
written to $HBJAX_NOTEBOOK_OUT/damper_optimisation/ when that is set.
"""

from _nbgen import Notebook

nb = Notebook("damper_optimisation")
md, code = nb.md, nb.code

md(r"""# Differentiable damper design: FRF peaks, implicit gradients, optax

The thesis (§8.4, Fig 8.7) finds the optimal mean normal load $\beta_{opt}$ of the Griffin friction damper by
sweeping β and computing an FRF for each value. Here the peak of the FRF is *tracked*: located exactly by an
extended system ($R = 0$ and $dA/ds = 0$ along the branch), differentiated by the implicit function theorem,
and minimised with optax L-BFGS — a handful of warm-started peak solves instead of a sweep of continuations.

1. Den Hartog's tuned-mass damper: the min–max (equal-peak) optimum vs the exact closed form of
   Nishihara & Asami (2002).
2. Griffin damper, Fig 8.7: $\beta_{opt}$ by gradient vs the dense β sweep, for η = 0 and η = 0.9 at δ = 0°, 90°.
3. Robust design: the worst-case peak over β ± 20 % lands on the strengthening side β > β_opt.

""" + nb.stored("η = 0 only, 8 β values in the sweep, 3 robust scenarios",
                "η = 0 and η = 0.9 at δ = 0° and 90°, 36 β values, 5 robust scenarios"))

nb.setup(r"""
import jax, jax.numpy as jnp
from hbjax.studies.optimise import tuned_mass_damper, den_hartog, nishihara_asami, receptance_peaks

def summary(res):
    return {k: v for k, v in res.summary().items() if k != "seconds"}  # wall time depends on the machine
print("settings:", "small (CI)" if SMALL else "full")""")

md(r"""## 1. Tuned-mass damper: equal peaks, exactly

Primary m = k = 1 (undamped), absorber mass ratio μ = 0.05, tuning f, damping ratio ζ. The largest of the two
FRF peaks of the primary is not smooth at the optimum (the peaks are equal there), so the optimiser minimises a
smooth maximum with a small temperature and then solves the KKT conditions of the epigraph problem
$\min t$ s.t. $P_i(f, ζ) \le t$ exactly.""")

code(r"""mu = 0.05
f_dh, z_dh = den_hartog(mu)
f_na, z_na, H_na = nishihara_asami(mu)
res_tmd = hb.studies.optimise(tuned_mass_damper(mu=mu, f=f_dh, zeta=z_dh), params=("f", "zeta"),
                              omega=(0.6, 1.4), harmonics=1, measure="h1", temperatures=(1e-2,),
                              max_points=1500, ds_max=0.5)
print(summary(res_tmd))
print(f"optimum   f = {res_tmd.params['f']:.10f}  zeta = {res_tmd.params['zeta']:.10f}  peak = {res_tmd.value:.10f}")
print(f"N&A 2002  f = {f_na:.10f}  zeta = {z_na:.10f}  peak = {H_na:.10f}")
print(f"Den Hartog f = {f_dh:.10f}  zeta = {z_dh:.10f}  peaks = {receptance_peaks(mu, f_dh, z_dh)}")
assert abs(res_tmd.params["f"] - f_na) < 1e-5 and abs(res_tmd.params["zeta"] - z_na) < 1e-5
assert abs(res_tmd.value - H_na) < 1e-5
assert abs(res_tmd.peaks[0] - res_tmd.peaks[1]) < 1e-3 * res_tmd.value""")

code(r"""w = np.linspace(0.7, 1.3, 2000)
def H11(f, z):
    m = tuned_mass_damper(mu=mu, f=f, zeta=z)
    M, C, K = (np.asarray(a) for a in (m.M, m.C, m.K))
    return np.array([abs(np.linalg.solve(K - x * x * M + 1j * x * C, [1.0, 0.0])[0]) for x in w])
fig = hb.plot.curves(w, {f"Den Hartog f={f_dh:.5f}, ζ={z_dh:.5f}": H11(f_dh, z_dh),
                         f"optimised f={res_tmd.x[0]:.5f}, ζ={res_tmd.x[1]:.5f}": H11(*res_tmd.x)},
                     markers=["-", "-"], reference=("Nishihara & Asami peak", H_na),
                     xlabel="excitation frequency ω (rad/s)", ylabel="receptance |x₁/F| (m/N)",
                     title=f"tuned-mass damper, μ = {mu}: equal peaks")
fig.axes[0].set_ylim(2, 8)
save(fig, "tmd_equal_peaks")""", figure=True)

md(r"""## 2. Griffin damper: β_opt of Fig 8.7

k_d/k = 1.5, ζ = 0.1, first-order HB as in the thesis (measure: first-harmonic amplitude of the mass,
$\tilde v = |v_1^*|/(Q_1/k)$). The dense sweep runs one continuation per β (a batch of FRFs is one vmapped
call); the optimiser runs L-BFGS on log β from β = 1.""")

code(r"""cases = [(0.0, 0.0)] if SMALL else [(0.0, 0.0), (0.9, 0.0), (0.9, np.pi / 2)]
betas = np.linspace(0.6, 2.0, 8 if SMALL else 36)
omega = (0.5, 2.5)
sweeps, opts = {}, {}
for eta, delta in cases:
    base = hb.models.griffin(kd_over_k=1.5, zeta=0.1, beta=1.0, eta=eta, delta=delta)
    models = [base.with_params(beta=float(b)) for b in betas]
    branches = hb.frf(models, omega=omega, harmonics=1)
    sweeps[(eta, delta)] = np.array([float(hb.studies.peak(m, omega=omega, harmonics=1, measure="h1",
                                                           branch=br).amplitude) for m, br in zip(models, branches)])
    opts[(eta, delta)] = hb.studies.optimise(base, params=("beta",), omega=omega, harmonics=1, measure="h1",
                                             bounds={"beta": (0.3, 5.0)})
    r = opts[(eta, delta)]
    s = sweeps[(eta, delta)]
    print(f"eta={eta} delta={np.degrees(delta):.0f}deg: beta_opt = {r.params['beta']:.6f}, peak = {r.value:.6f} "
          f"({r.n_evaluations} peak solves, {r.frf_evaluations} continuations) | sweep min {s.min():.6f} at "
          f"beta = {betas[s.argmin()]:.3f} ({len(betas)} continuations)")
    assert r.converged and r.value <= s.min() * (1 + 1e-9)
    assert 10 * r.frf_evaluations <= len(betas) or SMALL""")

code(r"""fig = hb.plot.curves(betas, {f"η={eta}, δ={np.degrees(delta):.0f}° sweep": s for (eta, delta), s in sweeps.items()},
                     xlabel="β = fN₀/Q₁ (–)", ylabel="peak |v₁|/(Q₁/k) (–)", title="Fig 8.7: β_opt by gradient vs sweep")
ax = fig.axes[0]
for line, ((eta, delta), r) in zip(ax.get_lines(), opts.items()):
    ax.plot(r.params["beta"], r.value, "*", ms=13, color=line.get_color(), label=f"η={eta}, δ={np.degrees(delta):.0f}° optimum")
hb.plot.legend(ax)
save(fig, "fig8_7_beta_opt")
r0 = opts[(0.0, 0.0)]
fig = hb.plot.convergence(r0.history, measure="peak |v₁|/(Q₁/k)", title="L-BFGS on log β (η = 0)")
save(fig, "convergence")
print("iterates beta:", np.round(r0.history["beta"], 6))""", figure=True)

md(r"""## 3. Robust design

The thesis warns that β_opt is fragile: the peak rises steeply for β < β_opt. Minimising the worst case over
β·(1 + 0.2ξ), ξ ∈ [−1, 1] (5 scenarios at full settings, 3 in CI, each its own tracked peak, one vmapped call;
smooth maximum, then the exact epigraph polish where it converges: the printed message says how the optimiser
stopped) moves the design to the strengthening side.""")

code(r"""base = hb.models.griffin(kd_over_k=1.5, zeta=0.1, beta=1.0, eta=0.0, delta=0.0)
r_opt = opts[(0.0, 0.0)]
r_rob = hb.studies.optimise(base.with_params(beta=1.1 * r_opt.params["beta"]), params=("beta",), omega=omega,
                            harmonics=1, measure="h1", bounds={"beta": (0.3, 5.0)},
                            robust={"param": "beta", "rel": 0.2, "n": 3 if SMALL else 5, "kind": "worst"},
                            temperatures=(1e-2,))
nominal_at_rob = float(hb.studies.peak(base.with_params(beta=r_rob.params["beta"]), omega=omega, harmonics=1,
                                       measure="h1").amplitude)
worst_at_opt = max(float(hb.studies.peak(base.with_params(beta=r_opt.params["beta"] * (1 + 0.2 * x)), omega=omega,
                                         harmonics=1, measure="h1").amplitude) for x in (-1.0, 0.0, 1.0))
print(f"beta_opt = {r_opt.params['beta']:.5f}: nominal {r_opt.value:.5f}, worst case over ±20 % {worst_at_opt:.5f}")
print(f"beta_rob = {r_rob.params['beta']:.5f}: nominal {nominal_at_rob:.5f}, worst case {r_rob.value:.5f} "
      f"({r_rob.message}; polish converged: {r_rob.info['polish_converged']})")
print(f"robustness costs {100 * (nominal_at_rob / r_opt.value - 1):.2f} % nominal peak and saves "
      f"{100 * (1 - r_rob.value / worst_at_opt):.2f} % worst-case peak")
# the min-max vertex: the two end scenarios' peaks, solved afresh, are equal and are the worst case
ends = [float(hb.studies.peak(base.with_params(beta=r_rob.params["beta"] * (1 + 0.2 * x)), omega=omega, harmonics=1,
                              measure="h1").amplitude) for x in (-1.0, 1.0)]
print(f"end scenarios at beta_rob: {ends[0]:.9f}, {ends[1]:.9f}")
assert r_rob.info["polish_converged"] and abs(ends[0] / ends[1] - 1) < 1e-8 and abs(max(ends) / r_rob.value - 1) < 1e-8
assert r_rob.params["beta"] > r_opt.params["beta"]      # the strengthening side
assert nominal_at_rob >= r_opt.value * (1 - 1e-9)       # nominally worse ...
assert r_rob.value <= worst_at_opt * (1 + 1e-9)         # ... but better in the worst case""")

nb.write()
