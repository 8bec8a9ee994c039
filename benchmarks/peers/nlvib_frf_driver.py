"""NLvib's HB (Krack & Gross 2019) under GNU Octave: the forced FRF of the one-DOF Jenkins damper.

Usage: ``python nlvib_frf_driver.py H OM_START OM_END DS KD BETA ZETA [NTD]``; prints one JSON line
``{"points", "seconds", "first_s", "omega", "a"}`` (warm time = the second continuation in the same Octave
session; ``a`` the first-harmonic amplitude of the mass). NLvib is not part of hbjax: ``$NLVIB_DIR`` must point
at a checkout of github.com/maltekrack/NLvib (its ``SRC`` is copied to a temporary folder, with
``optimset(@fsolve)`` replaced by ``optimset('fsolve')``, the one change it needs under Octave).

The system: ``SingleMassOscillator(1, 2ζ, 1)`` with an ``elasticDryFriction`` element (stiffness k_d, limit
force β; NLvib's AFT marches the slider over two periods of NTD samples, default 2^8), unit cosine forcing
(the same amplitude response as hbjax's ``griffin(eta=0)`` with its unit sine forcing), started at the linear
stuck response at OM_START.
"""

import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

SCRIPT = r"""
addpath('{src}'); addpath('{src}/MechanicalSystems');
H = {H}; Ntd = {ntd}; kd = {kd}; beta = {beta}; zeta = {zeta}; Om_s = {om_s}; Om_e = {om_e}; ds = {ds};
ne = struct('type', 'elasticDryFriction', 'stiffness', kd, 'friction_limit_force', beta, 'ishysteretic', 1);
osc = SingleMassOscillator(1, 2*zeta, 1, {{ne}}, 1);
n = osc.n;
Q1 = (-Om_s^2*osc.M + 1i*Om_s*osc.D + osc.K + kd)\osc.Fex1;
y0 = zeros((2*H+1)*n, 1); y0(n+(1:2*n)) = [real(Q1); -imag(Q1)];
Sopt = struct('Dscale', [ones(size(y0)); Om_s]);
for rep = 1:2
  tic; X = solve_and_continue(y0, @(X) HB_residual(X, osc, H, Ntd, 'FRF'), Om_s, Om_e, ds, Sopt); t(rep) = toc;
end
w = X(end,:); a = sqrt(X(n+1,:).^2 + X(2*n+1,:).^2);
printf('RESULT %d %.6f %.6f\n', size(X, 2), t(2), t(1));
printf('W %s\n', sprintf('%.12g ', w)); printf('A %s\n', sprintf('%.12g ', a));
"""


def main(argv):
    H, om_s, om_e, ds, kd, beta, zeta = argv[1:8]
    ntd = argv[8] if len(argv) > 8 else "256"
    src0 = Path(os.environ.get("NLVIB_DIR", "")) / "SRC"
    if not src0.is_dir():
        print(json.dumps({"error": "NLVIB_DIR does not point at an NLvib checkout"}))
        return 1
    if shutil.which("octave") is None:
        print(json.dumps({"error": "octave not found"}))
        return 1
    with tempfile.TemporaryDirectory() as tmp:
        src = Path(tmp) / "SRC"
        shutil.copytree(src0, src)
        sc = src / "solve_and_continue.m"
        sc.write_text(sc.read_text().replace("optimset(@fsolve)", "optimset('fsolve')"))
        script = Path(tmp) / "run_frf.m"
        script.write_text(SCRIPT.format(src=src, H=H, ntd=ntd, kd=kd, beta=beta, zeta=zeta, om_s=om_s, om_e=om_e,
                                        ds=ds))
        out = subprocess.run(["octave", "--no-gui", "--quiet", str(script)], capture_output=True, text=True, cwd=tmp)
    text = out.stdout
    m = re.search(r"RESULT (\d+) ([\d.eE+-]+) ([\d.eE+-]+)", text)
    if not m:
        print(json.dumps({"error": "octave failed", "stderr": out.stderr[-2000:], "stdout": text[-2000:]}))
        return 1
    arr = {k: [float(v) for v in re.search(rf"^{k} (.*)$", text, re.M).group(1).split()] for k in ("W", "A")}
    print(json.dumps({"points": int(m.group(1)), "seconds": float(m.group(2)), "first_s": float(m.group(3)),
                      "omega": arr["W"], "a": arr["A"]}))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
