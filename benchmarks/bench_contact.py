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

Usage: ``python benchmarks/bench_contact.py [03 06 07]``.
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
}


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


def run_nlvib(name):
    r = nlvib.run(OCTAVE[name], f"ex{name}", ("W", "A"))
    if "error" in r:
        return r
    n, t_warm, t_first = r["result"]
    w, a = np.asarray(r["W"]), np.asarray(r["A"])
    i = int(np.argmax(a))
    pw, pa = parabola_peak(w, a)
    return {"points": int(n), "omega_range": [float(w.min()), float(w.max())], "sampled_peak": {
        "omega": float(w[i]), "amplitude": float(a[i])}, "peak": {"omega": pw, "amplitude": pa},
        "first_s": t_first, "seconds": t_warm}


def main(names):
    rows = {}
    for name in names:
        h = run_hbjax(name)
        p = run_nlvib(name)
        row = {"hbjax": h, "nlvib": p}
        if "error" not in p and "error" not in h:
            rel = abs(h["peak"]["amplitude"] - p["peak"]["amplitude"]) / p["peak"]["amplitude"]
            row |= {"peak_rel_diff": rel, "agree": bool(rel <= TOL), "tolerance": TOL,
                    "ratio_warm": p["seconds"] / h["seconds"], "ratio_first": p["first_s"] / h["first_s"]}
        rows[name] = row
    print(f"{'ex':>3} {'hbjax bound':>11} {'hbjax peak (Ω, a)':>24} {'NLvib peak (Ω, a)':>24} {'rel':>9} "
          f"{'hbjax s (first/warm)':>21} {'NLvib s (first/warm)':>21} {'NLvib/hbjax warm':>16}")
    for name, r in rows.items():
        h, p = r["hbjax"], r["nlvib"]
        hp = f"({h['peak']['omega']:.5f}, {h['peak']['amplitude']:.6f})" if "peak" in h else "-"
        if "error" in p or "error" in h:
            pp = f"({p['peak']['omega']:.5f}, {p['peak']['amplitude']:.6f})" if "peak" in p else "-"
            print(f"{name:>3} {str(h['reached_bound']):>11} {hp:>24} {pp:>24}  error: {h.get('error') or p['error']}")
            continue
        pp = f"({p['peak']['omega']:.5f}, {p['peak']['amplitude']:.6f})"
        print(f"{name:>3} {str(h['reached_bound']):>11} {hp:>24} {pp:>24} {r['peak_rel_diff']:9.2e} "
              f"{h['first_s']:9.2f}/{h['seconds']:<9.2f}   {p['first_s']:9.2f}/{p['seconds']:<9.2f}   "
              f"{r['ratio_warm']:10.2f}")
    out = Path(__file__).with_name("contact_results.json")
    out.write_text(json.dumps(rows, indent=1))
    print(f"wrote {out}")


if __name__ == "__main__":
    main(sys.argv[1:] or ["03", "06", "07"])
