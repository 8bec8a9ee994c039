"""NLvib's EPMC (Krack & Gross 2019) under GNU Octave: one nonlinear mode of the Griffin damper.

Usage: ``python nlvib_epmc_driver.py H LOG10A_MIN LOG10A_MAX DS KD BETA ZETA``; prints one JSON line
``{"points", "seconds", "first_s", "cpu_s", "a", "omega", "D"}`` (warm time = the second continuation in the same
Octave session; ``cpu_s``: its CPU time, Octave's ``cputime``). NLvib is not part of hbjax: ``$NLVIB_DIR`` must point at a checkout of github.com/maltekrack/NLvib
(its ``SRC`` is copied to a temporary folder, with ``optimset(@fsolve)`` replaced by ``optimset('fsolve')``, the
one change it needs under Octave). The system: ``SingleMassOscillator(1, 2ζ, 1)`` with an ``elasticDryFriction``
element (stiffness k_d, limit force β), N = 2^8 time samples, the NMA residual (modal amplitude a of the mass-
normalised fundamental, as hbjax), started at the stuck linear mode.
"""

import json
import sys

import nlvib

SCRIPT = r"""
addpath('{src}'); addpath('{src}/MechanicalSystems');
H = {H}; Ntd = 2^8; kd = {kd}; beta = {beta}; zeta = {zeta};
ne = struct('type', 'elasticDryFriction', 'stiffness', kd, 'friction_limit_force', beta, 'ishysteretic', 1);
osc = SingleMassOscillator(1, 2*zeta, 1, {{ne}});
n = osc.n;
om = sqrt(1 + kd); Psi = zeros((2*H+1)*n, 1); Psi(n+(1:n)) = 1;
x0 = [Psi; om; zeta/om];
fscl = 1;
res = @(X) HB_residual(X, osc, H, Ntd, 'NMA', 1, fscl);
Sopt = struct('dsmax', {ds}*5);
for rep = 1:2
  c0 = cputime; tic; X = solve_and_continue(x0, res, {la}, {lb}, {ds}, Sopt); t(rep) = toc; c(rep) = cputime - c0;
end
a = 10.^X(end,:); w = X(end-2,:); D = X(end-1,:);
printf('RESULT %d %.6f %.6f %.6f\n', size(X, 2), t(2), t(1), c(2));
printf('A %s\n', sprintf('%.12g ', a)); printf('W %s\n', sprintf('%.12g ', w)); printf('D %s\n', sprintf('%.12g ', D));
"""


def main(argv):
    H, la, lb, ds, kd, beta, zeta = argv[1:8]
    r = nlvib.run(SCRIPT, "run_epmc", ("A", "W", "D"), H=H, la=la, lb=lb, ds=ds, kd=kd, beta=beta, zeta=zeta)
    if "error" in r:
        print(json.dumps(r))
        return 1
    n, t_warm, t_first, cpu = r["result"]
    print(json.dumps({"points": int(n), "seconds": t_warm, "first_s": t_first, "cpu_s": cpu,
                      "a": r["A"], "omega": r["W"], "D": r["D"]}))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
