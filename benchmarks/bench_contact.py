"""NLvib's contact examples side by side with hbjax's built-in contact elements (issue 30).

NLvib (Krack & Gross 2019, github.com/maltekrack/NLvib) runs under GNU Octave (``$NLVIB_DIR``, default
``/work/peers/NLvib``; see ``peers/nlvib.py``) with its example's own settings and fsolve's TolFun/TolX at 1e-13;
hbjax runs the same system with the built-in elements and **default settings** (``hb.frf``, ``hb.studies.peak``).
Per example: whether the FRF reached its bound, the peak (NLvib: the largest sampled point and the vertex of the
parabola in arclength through it and its neighbours; hbjax: the located peak), their relative difference against the stated
tolerance, and seconds per FRF (NLvib: one continuation in a warm Octave session; hbjax: first call with compiling
and a warm repeat), with ratios. A table is printed and ``contact_results.json`` written beside this file.

- 03: 2-DOF chain (k_i = 0, 1, 1; D = 0.03 K; 0.1 on x2) with a unilateral spring (k = 100, gap 1) on x1, H = 21,
  Ω from 0.8 down to 0.5 (NLvib), amplitude: first harmonic of x2.
- 06: two springs with geometric nonlinearity (multivariate polynomial stiffness), H = 7, excitation level 1e-3,
  Ω 1.6 → 0.8, amplitude: first harmonic of q1.
- 07: 3-DOF chain with two Jenkins elements (k = 20, μN = 1), two cubic springs and a unilateral spring (gap 0.25),
  H = 7, Ω 0.5 → 2.0, amplitude: first harmonic of x2.
- 05: 2-DOF chain (m = 0.02, 1; k = 0, 40, 600; no damping) with tanh friction (μN = 5, ε = 0.05) on x1, its first
  nonlinear mode by EPMC (NLvib's analysis; H = 21, N = 2^10, log10 a from −1.5 to 1, NLvib's normalisation over all
  harmonics): the peak of the modal damping ratio along the amplitude, and ω, D at log10 a = −1, 0, 0.5.
- 08: cantilevered Euler–Bernoulli beam (16 DOFs, NLvib's beam.mat) with tanh friction (μN = 1.5, ε = 6e-7) at one
  DOF, H = 7, Ω 370 → 110; amplitude: RMS of the tip displacement. NLvib's example steps Ω by 5 without step control;
  here by 1 (its own sequential continuation), for a peak the parabola resolves. hbjax: defaults (its AFT grid at
  H = 7 is N = 128, NLvib's 2^7: the same discretisation).
- 03-aft: the unilateral spring by AFT at NLvib's N = 2^10 (``method="aft"``) instead of its exact contact angles:
  the part of 03's difference that is NLvib's time grid, not its solver tolerance (already 1e-13).

- speed: the 2-D contact's residual + Jacobian at H = 7 (``hb.elements.contact``, exact transition angles) against
  the exact Jenkins element's in the same run: a 1-DOF wedge (u_t = x, u_n = x/2, k_t = 1.5, k_n = 1, μ = 0.5, force
  0.3, Ω = 1.1) closed throughout (n₀ = 2: the contact is the Jenkins element with the wedge coupling μ k_n w_n, which
  is the peer) and opening over about half the cycle (n₀ = 0.1), and the sampled loop (``method="aft"``, 1024
  samples); µs per evaluation inside one compiled loop over 100 points (as ``benchmarks/bench_jenkins.py``), the
  fastest of 80 interleaved rounds, ratios to the Jenkins element; written to ``contact_speed_results.json``.

Usage: ``python benchmarks/bench_contact.py [03 06 07 05 08 03-aft speed]``.
"""

from __future__ import annotations

import json
import os
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent / "peers"))
os.environ.setdefault("NLVIB_DIR", "/work/peers/NLvib")

import nlvib  # noqa: E402

import hbjax as hb  # noqa: E402

TOL = 2e-3        # peaks: NLvib samples the branch with its step ds; the parabola's vertex is good to ~ds²

HEAD = r"""
addpath('{src}'); addpath('{src}/MechanicalSystems');
Solopt = optimset(optimset('fsolve'), 'Display', 'off', 'Jacobian', 'on', 'MaxIter', 50, 'TolFun', 1e-13, 'TolX', 1e-13);
"""
TAIL = r"""
n = osc.n; Q1 = (-Om_s^2*osc.M + 1i*Om_s*osc.D + osc.K + dK)\osc.Fex1;
y0 = zeros((2*H+1)*n, 1); y0(n+(1:2*n)) = [real(Q1); -imag(Q1)];
for rep = 1:2
  tic; X = solve_and_continue(y0, @(X) HB_residual(X, osc, H, N, 'FRF'), Om_s, Om_e, ds, Sopt, [], Solopt); t(rep) = toc;
end
w = X(end,:); a = sqrt(X(n+idof,:).^2 + X(2*n+idof,:).^2);
printf('RESULT %d %.6f %.6f\n', size(X, 2), t(2), t(1));
printf('W %s\n', sprintf('%.12g ', w)); printf('A %s\n', sprintf('%.12g ', a));
"""
OCTAVE = {
    "03": HEAD + r"""
ne = struct('type','unilateralSpring','stiffness',1e2,'gap',1,'force_direction',[1;0]);
osc = ChainOfOscillators([1 1], .03*[0 1 1], [0 1 1], ne, [0;.1]); dK = 0;
H = 21; N = 2^10; Om_s = .8; Om_e = .5; ds = .0085; idof = 2;
Sopt = struct('Dscale', [ones((2*H+1)*2, 1); Om_s]);
""" + TAIL,
    "06": HEAD + r"""
om1 = 1.13; om2 = 2; M = eye(2); D = diag([2*1e-3*om1 2*5e-3*om2]); K = diag([om1^2 om2^2]);
p = [2 0; 1 1; 0 2; 3 0; 2 1; 1 2; 0 3];
E = [3*om1^2/2 om2^2/2; om2^2 om1^2; om1^2/2 3*om2^2/2; (om1^2+om2^2)/2*[1 0; 0 1; 1 0; 0 1]];
osc = System_with_PolynomialStiffnessNonlinearity(M, D, K, p, E, [1;1]*1e-3); dK = 0;
H = 7; N = 4*H+1; Om_s = 1.6; Om_e = .8; ds = .005; idof = 1;
qscl = max(abs((-om1^2*M + 1i*om1*D + K)\osc.Fex1));
Sopt = struct('Dscale', [qscl*ones((2*H+1)*2, 1); Om_s]);
""" + TAIL,
    "07": HEAD + r"""
ne = {{}};
ne{{1}} = struct('type','elasticDryFriction','stiffness',20,'friction_limit_force',1,'ishysteretic',true,'force_direction',[1;0;0]);
ne{{2}} = struct('type','elasticDryFriction','stiffness',20,'friction_limit_force',1,'ishysteretic',true,'force_direction',[-1;1;0]);
ne{{3}} = struct('type','cubicSpring','stiffness',1,'force_direction',[0;1;0]);
ne{{4}} = struct('type','cubicSpring','stiffness',1,'force_direction',[0;-1;1]);
ne{{5}} = struct('type','unilateralSpring','stiffness',1,'gap',.25,'force_direction',[0;0;1]);
osc = ChainOfOscillators([1 1 1], .02*[1 1 1 1], [1 1 1 1], ne, [0;1;0]);
dK = 20*([1;0;0]*[1 0 0] + [-1;1;0]*[-1 1 0]);
H = 7; N = 2^10; Om_s = .5; Om_e = 2; ds = .005; idof = 2;
Sopt = struct('Dscale', [ones((2*H+1)*3, 1); Om_s]);
""" + TAIL,
    "05": HEAD + r"""
ne = struct('type','tanhDryFriction','eps',.05,'friction_limit_force',5,'force_direction',[1;0]);
osc = ChainOfOscillators([.02 1], 0*[0 40 600], [0 40 600], ne); n = osc.n;
B = eye(n); B(:,1) = []; [PHI,OM2] = eig(B'*osc.K*B, B'*osc.M*B); [om,i] = sort(sqrt(diag(OM2))); PHI = B*PHI(:,i);
H = 21; Ntd = 2^10; inorm = 2; om = om(1); phi = PHI(:,1);
Psi = zeros((2*H+1)*n,1); Psi(n+(1:n)) = phi; x0 = [Psi;om;0]; fscl = mean(abs(osc.K*phi));
for rep = 1:2
  tic; X = solve_and_continue(x0, @(X) HB_residual(X,osc,H,Ntd,'NMA',inorm,fscl), -1.5, 1, .01, struct(), [], Solopt); t(rep) = toc;
end
printf('RESULT %d %.6f %.6f\n', size(X, 2), t(2), t(1));
printf('L %s\n', sprintf('%.12g ', X(end,:))); printf('W %s\n', sprintf('%.12g ', X(end-2,:)));
printf('D %s\n', sprintf('%.12g ', X(end-1,:)));
""",
    "08": HEAD + r"""
load('{examples}/08_beam_tanhDryFriction/beam.mat','M','D','K','Fex1','W','T_tip');
ne = {{}}; ne{{1}} = struct('type','tanhDryFriction','friction_limit_force',1.5,'eps',6e-7,'force_direction',W);
beam = MechanicalSystem(M,D,K,ne,Fex1);
H = 7; N = 2^7; x0 = zeros((2*H+1)*length(M),1);
Sopt = struct('flag',0,'stepadapt',0,'Dscale',[1e-7*ones(size(x0));370]);
for rep = 1:2
  tic; X = solve_and_continue(x0, @(X) HB_residual(X,beam,H,N,'FRF'), 370, 110, 1, Sopt, [], Solopt); t(rep) = toc;
end
Qtip = kron(eye(2*H+1),T_tip)*X(1:end-1,:); a = sqrt(sum(Qtip.^2))/sqrt(2);
printf('RESULT %d %.6f %.6f\n', size(X, 2), t(2), t(1));
printf('W %s\n', sprintf('%.12g ', X(end,:))); printf('A %s\n', sprintf('%.12g ', a));
""",
}
EXAMPLES = Path(os.environ["NLVIB_DIR"]) / "EXAMPLES"


def chain(m, d_factor, k, force):
    """ChainOfOscillators' matrices: masses m, springs k_0..k_n (k_0 to ground at the left), D = d_factor·K."""
    n = len(m)
    K = np.zeros((n, n))
    for i in range(n + 1):
        ki = k[i]
        if 0 < i < n:
            K[i - 1:i + 1, i - 1:i + 1] += ki * np.array([[1, -1], [-1, 1]])
        elif i == 0:
            K[0, 0] += ki
        else:
            K[n - 1, n - 1] += ki
    return np.diag(m), d_factor * K, K, np.asarray(force, float)


def hbjax_model(name):
    """The example's system with hbjax's built-in elements: (model, omega range, H, dof)."""
    E = hb.elements
    if name == "03":
        M, C, K, f = chain([1, 1], 0.03, [0, 1, 1], [0, 0.1])
        return hb.Model(M=M, C=C, K=K, force=f, elements=[E.unilateral([1, 0], 100.0, gap=1.0)]), (0.5, 0.8), 21, 1
    if name == "06":
        om1, om2 = 1.13, 2.0
        p = [[2, 0], [1, 1], [0, 2], [3, 0], [2, 1], [1, 2], [0, 3]]
        c = (om1 ** 2 + om2 ** 2) / 2
        Et = [[3 * om1 ** 2 / 2, om2 ** 2 / 2], [om2 ** 2, om1 ** 2], [om1 ** 2 / 2, 3 * om2 ** 2 / 2],
              [c, 0], [0, c], [c, 0], [0, c]]
        m = hb.Model(M=np.eye(2), C=np.diag([2e-3 * om1, 1e-2 * om2]), K=np.diag([om1 ** 2, om2 ** 2]),
                     force=[1e-3, 1e-3], elements=[E.polynomial(np.eye(2), p, Et)])
        return m, (0.8, 1.6), 7, 0
    if name == "07":
        M, C, K, f = chain([1, 1, 1], 0.02, [1, 1, 1, 1], [0, 1, 0])
        els = [E.jenkins([1, 0, 0], 20.0, 1.0), E.jenkins([-1, 1, 0], 20.0, 1.0), E.cubic_spring([0, 1, 0], 1.0),
               E.cubic_spring([0, -1, 1], 1.0), E.unilateral([0, 0, 1], 1.0, gap=0.25)]
        return hb.Model(M=M, C=C, K=K, force=f, elements=els), (0.5, 2.0), 7, 1
    raise ValueError(name)


def parabola_peak(w, a):
    """The vertex of the parabolas a(s), Ω(s) in the arclength s of the (Ω, a) curve through the largest sampled
    point and its neighbours (in s, not in Ω: near a fold a is not a function of Ω)."""
    w, a = np.asarray(w, float), np.asarray(a, float)
    i = int(np.argmax(a))
    if i == 0 or i == len(a) - 1:
        return float(w[i]), float(a[i])
    s = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(w[i - 1:i + 2]), np.diff(a[i - 1:i + 2])))])
    A = np.polyfit(s, a[i - 1:i + 2], 2)
    sv = -A[1] / (2 * A[0])
    return float(np.polyval(np.polyfit(s, w[i - 1:i + 2], 2), sv)), float(np.polyval(A, sv))


def run_hbjax(name):
    model, om, H, dof = hbjax_model(name)
    t0 = time.perf_counter()
    br = hb.frf(model, omega=om, harmonics=H)
    first = time.perf_counter() - t0
    t0 = time.perf_counter()
    br = hb.frf(model, omega=om, harmonics=H)
    warm = time.perf_counter() - t0
    w = np.asarray(br.omega)
    if w.size < 3:
        return {"reached_bound": False, "status": str(br.status), "points": int(w.size), "first_s": first,
                "seconds": warm, "error": f"hb.frf: {br.status.message}"}
    reached = bool(br.ok and w.min() <= om[0] + 1e-6 and w.max() >= om[1] - 1e-6)
    pk = hb.studies.peak(model, omega=om, harmonics=H, dof=dof, measure="h1", branch=br, warn=False)
    return {"reached_bound": reached, "status": str(br.status), "points": int(w.size), "omega_range": [float(w.min()),
            float(w.max())], "peak": {"omega": float(pk.omega), "amplitude": float(pk.amplitude),
                                      "status": int(pk.status)}, "first_s": first, "seconds": warm}


def beam08(n_samples=None):
    """NLvib's example 08 with ``hb.elements.tanh_friction`` (``n_samples``: the element's AFT grid, None: default)."""
    from scipy.io import loadmat

    d = loadmat(EXAMPLES / "08_beam_tanhDryFriction" / "beam.mat")
    el = hb.elements.tanh_friction(d["W"][:, 0], 1.5, 6e-7, n_samples=n_samples)
    return hb.Model(M=d["M"], C=d["D"], K=d["K"], force=d["Fex1"][:, 0], elements=[el])


def chain05():
    """NLvib's example 05: 2-DOF chain with tanh friction on x1 (no linear damping)."""
    M, C, K, _ = chain([0.02, 1], 0.0, [0, 40, 600], [0, 0])
    return hb.Model(M=M, C=C, K=K, elements=[hb.elements.tanh_friction([1, 0], 5.0, 0.05)])


LEVELS05 = (-1.0, 0.0, 0.5)


def mode_summary(L, W, D):
    """The peak of the modal damping ratio D along log10 a (parabola through the largest sample and its neighbours)
    and ω, D interpolated at ``LEVELS05``."""
    L, W, D = (np.asarray(v, float) for v in (L, W, D))
    i = int(np.argmax(D))
    A = np.polyfit(L[i - 1:i + 2], D[i - 1:i + 2], 2)
    lv = -A[1] / (2 * A[0])
    o = np.argsort(L)
    return {"peak": {"log10a": float(lv), "damping": float(np.polyval(A, lv)),
                     "omega": float(np.interp(lv, L[o], W[o]))},
            "levels": {str(lv_): {"omega": float(np.interp(lv_, L[o], W[o])), "damping": float(np.interp(lv_, L[o], D[o]))}
                       for lv_ in LEVELS05}}


def run_hbjax05():
    model = chain05()
    runs = []
    for _ in range(2):
        t0 = time.perf_counter()
        br = hb.nonlinear_mode(model, mode=1, amplitude=(10 ** -1.5, 10.0), harmonics=21, normalisation="all")
        runs.append(time.perf_counter() - t0)
    L = np.asarray(br.param)
    out = {"reached_bound": bool(br.ok and L.max() >= 1 - 1e-9), "status": str(br.status), "points": int(L.size),
           "first_s": runs[0], "seconds": runs[1]}
    return out | mode_summary(L, np.asarray(br.omega), np.asarray(br.modal_damping))


def run_hbjax08(n_samples=None):
    """08 by defaults; its peak, as NLvib's, the vertex through the largest sample of NLvib's measure
    √(Σ_h Q_h²)/√2 of the tip DOF (hb.studies.peak's refinement of this 16-DOF AFT model did not finish in 15 min
    on the loaded machine of 2026-12-25, so it is not run here)."""
    model = beam08(n_samples)
    om = (110.0, 370.0)
    runs = []
    for _ in range(2):
        t0 = time.perf_counter()
        br = hb.frf(model, omega=om, harmonics=7, start="max")
        runs.append(time.perf_counter() - t0)
    w = np.asarray(br.omega)
    a = np.sqrt(np.sum(np.asarray(br.X).reshape(len(w), -1, model.n_dof)[:, :, 14] ** 2, axis=1) / 2)
    pw, pa = parabola_peak(w, a)
    return {"reached_bound": bool(br.ok and w.min() <= om[0] + 1e-6 and w.max() >= om[1] - 1e-6),
            "status": str(br.status), "points": int(w.size), "omega_range": [float(w.min()), float(w.max())],
            "sampled_peak": {"omega": float(w[np.argmax(a)]), "amplitude": float(a.max())},
            "peak": {"omega": pw, "amplitude": pa}, "first_s": runs[0], "seconds": runs[1]}


def run_hbjax03_aft():
    """03 with the unilateral spring sampled on NLvib's grid (N = 2^10) instead of its exact contact angles."""
    E = hb.elements
    M, C, K, f = chain([1, 1], 0.03, [0, 1, 1], [0, 0.1])
    model = hb.Model(M=M, C=C, K=K, force=f, elements=[E.unilateral([1, 0], 100.0, gap=1.0, method="aft")])
    t0 = time.perf_counter()
    br = hb.frf(model, omega=(0.5, 0.8), harmonics=21, n_time=1024)
    first = time.perf_counter() - t0
    pk = hb.studies.peak(model, omega=(0.5, 0.8), harmonics=21, dof=1, measure="h1", branch=br, n_time=1024, warn=False)
    w = np.asarray(br.omega)
    return {"reached_bound": bool(br.ok and w.min() <= 0.5 + 1e-6 and w.max() >= 0.8 - 1e-6), "status": str(br.status),
            "points": int(w.size), "peak": {"omega": float(pk.omega), "amplitude": float(pk.amplitude),
                                            "status": int(pk.status)}, "first_s": first, "seconds": first}


def run_nlvib05():
    r = nlvib.run(OCTAVE["05"], "ex05", ("L", "W", "D"))
    if "error" in r:
        return r
    n, t_warm, t_first = r["result"]
    return {"points": int(n), "first_s": t_first, "seconds": t_warm} | mode_summary(r["L"], r["W"], r["D"])


def run_nlvib(name):
    if name == "05":
        return run_nlvib05()
    r = nlvib.run(OCTAVE[name.split("-")[0]], f"ex{name}", ("W", "A"), examples=EXAMPLES)
    if "error" in r:
        return r
    n, t_warm, t_first = r["result"]
    w, a = np.asarray(r["W"]), np.asarray(r["A"])
    i = int(np.argmax(a))
    pw, pa = parabola_peak(w, a)
    return {"points": int(n), "omega_range": [float(w.min()), float(w.max())], "sampled_peak": {
        "omega": float(w[i]), "amplitude": float(a[i])}, "peak": {"omega": pw, "amplitude": pa},
        "first_s": t_first, "seconds": t_warm}


def _pk(r):
    """(Ω, peak value) of a result (05: the modal damping ratio's peak), or '-'."""
    if "peak" not in r:
        return "-"
    return f"({r['peak']['omega']:.5f}, {r['peak'].get('amplitude', r['peak'].get('damping')):.6f})"


HBJAX = {"05": run_hbjax05, "08": run_hbjax08, "03-aft": run_hbjax03_aft}
KEY = {"05": "damping"}


def _eval_programs(model, omega, H, n=100):
    """Compiled programs (residual, residual + Jacobian) that evaluate n slightly different points near the HB
    solution at ω in one sequential loop (``lax.map``), the Jacobian by one forward pass as ``hb.Newton`` takes
    it; their input, and the solve's status."""
    import jax
    import jax.numpy as jnp

    basis = hb.make_basis(model, H)
    s = hb.solve(model, omega, H)
    xs = jnp.asarray(s.X)[None] * (1.0 + 1e-9 * jnp.arange(n))[:, None]
    R = lambda v: hb.hb_residual(model, basis, v, omega)

    def value_and_jacobian(v):
        J, r = jax.jacfwd(lambda u: (lambda q: (q, q))(R(u)), has_aux=True)(v)
        return r, J

    progs = [jax.jit(lambda xs, f=f: jax.lax.map(f, xs)) for f in (R, value_and_jacobian)]
    for g in progs:
        jax.block_until_ready(g(xs))
    return progs, xs, int(s.status)


def run_speed(omega=1.1, H=7, n=100, rounds=80):
    """Residual and residual + Jacobian costs (µs per evaluation) of the contact (closed, opening, sampled) and
    the Jenkins peer: every round times every program once in turn, and each keeps its fastest round (the least
    disturbed by other work on a shared machine, and all measured in the same minutes)."""
    import jax

    E = hb.elements
    wedge = lambda el: hb.Model(M=[[1.0]], C=[[0.1]], K=[[1.0]], force=[0.3], elements=[el])
    cases = {"jenkins exact (wedge coupling)": E.jenkins([1.0], 1.5, 0.5 * 2.0, normal_coupling=([0.5], 1.0), mu=0.5),
             "contact exact, closed (n0 = 2)": E.contact([1.0], [0.5], kt=1.5, kn=1.0, mu=0.5, n0=2.0),
             "contact exact, opens (n0 = 0.1)": E.contact([1.0], [0.5], kt=1.5, kn=1.0, mu=0.5, n0=0.1),
             "contact aft 1024, opens (n0 = 0.1)": E.contact([1.0], [0.5], kt=1.5, kn=1.0, mu=0.5, n0=0.1,
                                                            method="aft")}
    progs = {name: _eval_programs(wedge(el), omega, H, n) for name, el in cases.items()}
    best = {name: [np.inf, np.inf] for name in cases}
    for r in range(rounds):
        for name, (gs, xs, _) in progs.items():
            if name.startswith("contact aft") and r >= 5:        # ~1000x slower: a few rounds are enough
                continue
            for k, g in enumerate(gs):
                t0 = time.perf_counter()
                jax.block_until_ready(g(xs))
                best[name][k] = min(best[name][k], (time.perf_counter() - t0) / n * 1e6)
    res = {name: {"residual_us": best[name][0], "residual_jacobian_us": best[name][1], "solve_status": progs[name][2]}
           for name in cases}
    ref = res["jenkins exact (wedge coupling)"]
    for v in res.values():
        v["ratio_residual"] = v["residual_us"] / ref["residual_us"]
        v["ratio_residual_jacobian"] = v["residual_jacobian_us"] / ref["residual_jacobian_us"]
    res["load_1min"] = os.getloadavg()[0]
    res["cpus"] = os.cpu_count()
    print(f"{'H = 7, Ω = 1.1':>38} {'residual µs':>12} {'R + J µs':>10} {'R ratio':>8} {'R+J ratio':>9}")
    for name, v in res.items():
        if isinstance(v, dict):
            print(f"{name:>38} {v['residual_us']:12.1f} {v['residual_jacobian_us']:10.1f} {v['ratio_residual']:8.2f} "
                  f"{v['ratio_residual_jacobian']:9.2f}")
    print(f"load average (1 min) {res['load_1min']:.2f} on {res['cpus']} CPUs")
    return res


def main(names):
    out = Path(__file__).with_name("contact_results.json")
    rows = json.loads(out.read_text()) if out.exists() else {}
    if "speed" in names:                      # its own file: the speed rows are measured on their own
        speed = Path(__file__).with_name("contact_speed_results.json")
        speed.write_text(json.dumps(run_speed(), indent=1))
        print(f"wrote {speed}")
        names = [n for n in names if n != "speed"]
        if not names:
            return
    for name in names:
        h = HBJAX.get(name, run_hbjax)(*(() if name in HBJAX else (name,)))
        p = rows.get("03", {}).get("nlvib") if name == "03-aft" and "03" not in names else run_nlvib(name)
        row = {"hbjax": h, "nlvib": p}
        if "error" not in p and "error" not in h:
            key = KEY.get(name, "amplitude")
            rel = abs(h["peak"][key] - p["peak"][key]) / p["peak"][key]
            row |= {"peak_rel_diff": rel, "agree": bool(rel <= TOL), "tolerance": TOL,
                    "ratio_warm": p["seconds"] / h["seconds"], "ratio_first": p["first_s"] / h["first_s"]}
        rows[name] = row
    print(f"{'ex':>6} {'hbjax bound':>11} {'hbjax peak (Ω, a)':>24} {'NLvib peak (Ω, a)':>24} {'rel':>9} "
          f"{'hbjax s (first/warm)':>21} {'NLvib s (first/warm)':>21} {'NLvib/hbjax warm':>16}")
    for name, r in rows.items():
        h, p = r["hbjax"], r["nlvib"]
        hp = _pk(h)
        if "error" in p or "error" in h:
            pp = _pk(p)
            print(f"{name:>6} {str(h['reached_bound']):>11} {hp:>24} {pp:>24}  error: {h.get('error') or p['error']}")
            continue
        pp = _pk(p)
        print(f"{name:>6} {str(h['reached_bound']):>11} {hp:>24} {pp:>24} {r['peak_rel_diff']:9.2e} "
              f"{h['first_s']:9.2f}/{h['seconds']:<9.2f}   {p['first_s']:9.2f}/{p['seconds']:<9.2f}   "
              f"{r['ratio_warm']:10.2f}")
    out.write_text(json.dumps(rows, indent=1))
    print(f"wrote {out}")


if __name__ == "__main__":
    main(sys.argv[1:] or ["03", "06", "07"])
