"""NLvib's HB (Krack & Gross 2019) under GNU Octave: the forced FRF of the one-DOF Jenkins damper.

Usage: ``python nlvib_frf_driver.py H OM_START OM_END DS KD BETA ZETA [NTD [WARM]]``; prints one JSON line
``{"points", "seconds", "first_s", "omega", "a"}`` (``seconds``: the best of WARM (default 3) continuations after
the first in the same Octave session, as hbjax's warm times are a best of several; ``a`` the first-harmonic
amplitude of the mass). NLvib is not part of hbjax: ``$NLVIB_DIR`` must point
at a checkout of github.com/maltekrack/NLvib (its ``SRC`` is copied to a temporary folder, with
``optimset(@fsolve)`` replaced by ``optimset('fsolve')``, the one change it needs under Octave).

The system: ``SingleMassOscillator(1, 2ζ, 1)`` with an ``elasticDryFriction`` element (stiffness k_d, limit
force β; NLvib's AFT marches the slider over two periods of NTD samples, default 2^8), unit cosine forcing
(the same amplitude response as hbjax's ``griffin(eta=0)`` with its unit sine forcing), started at the linear
stuck response at OM_START.
"""

import json
import sys

import nlvib

SCRIPT = r"""
addpath('{src}'); addpath('{src}/MechanicalSystems');
H = {H}; Ntd = {ntd}; kd = {kd}; beta = {beta}; zeta = {zeta}; Om_s = {om_s}; Om_e = {om_e}; ds = {ds};
ne = struct('type', 'elasticDryFriction', 'stiffness', kd, 'friction_limit_force', beta, 'ishysteretic', 1);
osc = SingleMassOscillator(1, 2*zeta, 1, {{ne}}, 1);
n = osc.n;
Q1 = (-Om_s^2*osc.M + 1i*Om_s*osc.D + osc.K + kd)\osc.Fex1;
y0 = zeros((2*H+1)*n, 1); y0(n+(1:2*n)) = [real(Q1); -imag(Q1)];
Sopt = struct('Dscale', [ones(size(y0)); Om_s]);
for rep = 1:(1 + {warm})
  tic; X = solve_and_continue(y0, @(X) HB_residual(X, osc, H, Ntd, 'FRF'), Om_s, Om_e, ds, Sopt); t(rep) = toc;
end
w = X(end,:); a = sqrt(X(n+1,:).^2 + X(2*n+1,:).^2);
printf('RESULT %d %.6f %.6f\n', size(X, 2), min(t(2:end)), t(1));
printf('W %s\n', sprintf('%.12g ', w)); printf('A %s\n', sprintf('%.12g ', a));
"""


def main(argv):
    H, om_s, om_e, ds, kd, beta, zeta = argv[1:8]
    ntd = argv[8] if len(argv) > 8 else "256"
    warm = argv[9] if len(argv) > 9 else "3"
    r = nlvib.run(SCRIPT, "run_frf", ("W", "A"), H=H, ntd=ntd, kd=kd, beta=beta, zeta=zeta, om_s=om_s,
                  om_e=om_e, ds=ds, warm=warm)
    if "error" in r:
        print(json.dumps(r))
        return 1
    n, t_warm, t_first = r["result"]
    print(json.dumps({"points": int(n), "seconds": t_warm, "first_s": t_first, "omega": r["W"], "a": r["A"]}))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
