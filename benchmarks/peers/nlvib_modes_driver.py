"""NLvib's own nonlinear-mode examples 04, 05 and 09 under GNU Octave, run as the peer of ``hb.nonlinear_mode``.

Usage: ``NLVIB_DIR=/path/to/NLvib python nlvib_modes_driver.py [04 04_tight 05 09] [--out FILE]``. Each example is run with
the settings of its own script in ``EXAMPLES/`` (harmonics, samples, start and end levels, ds, Dscale, the
example's start guess), through NLvib's ``solve_and_continue`` with its defaults otherwise (at most 1000 steps,
``stepmax``). Printed per example: the branch's modal amplitude a (NLvib's: the mass of the shape over all
harmonics 0..H is 1), ω, the modal damping ratio D = ``del``, the number of points and the run time; for 04 also
ρ_3, the share of harmonic 3 in the shape's mass (its 1:3 internal resonance, hb.HarmonicContent's reference); for 09 also
the beam's mass and stiffness matrices (the FE model NLvib builds), so that hbjax solves the same system.
Results go to ``benchmarks/peers/nlvib_modes.json`` (``--out``), which the tests read.
"""

import json
import sys
import time
from pathlib import Path

import nlvib

_HEAD = r"""
addpath('{src}'); addpath('{src}/MechanicalSystems');
"""

_TAIL = r"""
a = 10.^X(end,:); w = X(end-2,:); D = X(end-1,:);
printf('RESULT %d %.6f\n', size(X, 2), t);
printf('A %s\n', sprintf('%.15g ', a)); printf('W %s\n', sprintf('%.15g ', w)); printf('D %s\n', sprintf('%.15g ', D));
"""

# example 04: 2-DOF chain, cubic spring 0.5 on DOF 1, H = 9, N = 4H+1, its Dscale and dynamic Dscale
EX04 = _HEAD + r"""
mi = [1 1]; ki = [1 1 1]; di = 0*ki;
ne = struct('type','cubicSpring','stiffness',.5,'force_direction',[1;0]);
osc = ChainOfOscillators(mi,di,ki,ne); n = osc.n;
[PHI_lin,OM2] = eig(osc.K,osc.M); [om_lin,ind] = sort(sqrt(diag(OM2))); PHI_lin = PHI_lin(:,ind);
H = 9; N = 4*H+1; imod = 1; inorm = 2;
om = om_lin(imod); phi = PHI_lin(:,imod);
Psi = zeros((2*H+1)*n,1); Psi(n+(1:n)) = phi; x0 = [Psi;om;0];
ds = .013;
Sopt = struct('Dscale',[1e-1*ones(size(x0,1)-2,1);1;1e-8;1],'dynamicDscale',1);
tic; X = solve_and_continue(x0, @(X) HB_residual(X,osc,H,N,'NMA',inorm), -1, pi, ds, Sopt); t = toc;
E = zeros(H+1, size(X,2)); E(1,:) = sum(X(1:n,:).^2, 1);
for h = 1:H, E(h+1,:) = sum(X(n+(h-1)*2*n+(1:2*n),:).^2, 1); end
printf('R3 %s\n', sprintf('%.15g ', E(4,:)./sum(E,1)));
""" + _TAIL

# example 04 with fsolve's TolFun = TolX = 1e-13 (its defaults are 1e-6): at the tip of the thin tongue at
# a = 11.29, omega = 1.4115199 (the fundamental passes through zero there, the Jacobian is singular to machine
# precision) the steps fall to dsmin and the branch turns back on the side it came from; it ends at stepmax = 1000
EX04_TIGHT = EX04.replace("Sopt); t = toc;", "Sopt, [], Solopt); t = toc;").replace(
    "tic; X", "Solopt = optimset(optimset('fsolve'),'Display','off','Jacobian','on','MaxIter',50,"
    "'TolFun',1e-13,'TolX',1e-13);\ntic; X")

# example 05: 2-DOF chain, tanh dry friction on DOF 1, H = 21, 2^10 samples, started from the fixed-contact mode
EX05 = _HEAD + r"""
mi = [.02 1]; ki = [0 40 600]; di = 0*ki;
ne = struct('type','tanhDryFriction','eps',.05,'friction_limit_force',5,'force_direction',[1;0]);
osc = ChainOfOscillators(mi,di,ki,ne); n = osc.n;
W = [1;0]; inl = find(W); B = eye(length(osc.M)); B(:,inl) = [];
[PHI_fixed,OM2] = eig(B'*osc.K*B,B'*osc.M*B); om_fixed = sqrt(diag(OM2));
[om_fixed,ind] = sort(om_fixed); PHI_fixed = B*PHI_fixed(:,ind);
H = 21; Ntd = 2^10; imod = 1; inorm = 2;
om = om_fixed(imod); phi = PHI_fixed(:,imod);
Psi = zeros((2*H+1)*n,1); Psi(n+(1:n)) = phi; x0 = [Psi;om;0];
ds = .01; fscl = mean(abs(osc.K*phi));
tic; X = solve_and_continue(x0, @(X) HB_residual(X,osc,H,Ntd,'NMA',inorm,fscl), -1.5, 1, ds); t = toc;
""" + _TAIL

# example 09: 38-DOF clamped-free FE beam, cubic tip spring 6e9, H = 5, N = 4H+1
EX09 = _HEAD + r"""
beam = FE_EulerBernoulliBeam(.7,.014,.014,2.05e11,7800,'clamped-free',20);
add_nonlinear_attachment(beam,20,'trans','cubicSpring','stiffness',6e9);
n = beam.n;
[PHI_lin,OM2] = eig(beam.K,beam.M); om_lin = sqrt(diag(OM2)); [om_lin,ind] = sort(om_lin); PHI_lin = PHI_lin(:,ind);
H = 5; N = 4*H+1; imod = 1; inorm = n-1;
om = om_lin(imod); phi = PHI_lin(:,imod);
Psi = zeros((2*H+1)*n,1); Psi(n+(1:n)) = phi; x0 = [Psi;om;0];
qscl = max(abs(Psi)); ds = .6;
Sopt = struct('Dscale',[qscl*1e-2*ones(size(x0,1)-2,1);om;1e0;1e0],'dynamicDscale',1);
fscl = mean(abs(beam.K*phi));
tic; X = solve_and_continue(x0, @(X) HB_residual(X,beam,H,N,'NMA',inorm,fscl), -5, -3, ds, Sopt); t = toc;
w_nl = beam.nonlinear_elements{{1}}.force_direction;
printf('MM %s\n', sprintf('%.17g ', beam.M(:)));
printf('KK %s\n', sprintf('%.17g ', beam.K(:)));
printf('WNL %s\n', sprintf('%.17g ', w_nl(:)));
""" + _TAIL

EXAMPLES = {"04": (EX04, ("A", "W", "D", "R3")), "04_tight": (EX04_TIGHT, ("A", "W", "D")), "05": (EX05, ("A", "W", "D")),
            "09": (EX09, ("A", "W", "D", "MM", "KK", "WNL"))}


def run(example: str) -> dict:
    script, arrays = EXAMPLES[example]
    t0 = time.perf_counter()
    r = nlvib.run(script, f"nlvib_mode_{example}", arrays)
    if "error" in r:
        return r
    n, t = r["result"]
    out = {"points": int(n), "seconds": t, "wall_s": time.perf_counter() - t0,
           "a": r["A"], "omega": r["W"], "D": r["D"]}
    if "R3" in r:                     # example 04: the share of harmonic 3 in NLvib's shapes (Σ over DOFs, M = I)
        out["rho3"] = r["R3"]
    if example == "09":
        m = int(round(len(r["MM"]) ** 0.5))
        out.update(M=r["MM"], K=r["KK"], n_dof=m, w_nl=r["WNL"])
    return out


def main(argv):
    args = [a for a in argv[1:] if not a.startswith("--")]
    out = Path(__file__).with_name("nlvib_modes.json")
    if "--out" in argv:
        out = Path(argv[argv.index("--out") + 1])
        args = [a for a in args if a != str(out)]
    todo = args or sorted(EXAMPLES)
    data = json.loads(out.read_text()) if out.exists() else {}
    for ex in todo:
        data[ex] = run(ex)
        r = data[ex]
        if "error" in r:
            print(ex, json.dumps(r)[:2000])
        else:
            print(f"{ex}: {r['points']} points in {r['seconds']:.1f} s, a {r['a'][0]:.6g} -> {r['a'][-1]:.6g}, "
                  f"omega {r['omega'][0]:.6f} -> {r['omega'][-1]:.6f}, max D {max(r['D']):.6g}")
        out.write_text(json.dumps(data))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
