"""NLvib-PEACE's example PEACE03 (a friction-damped FE beam's nonlinear mode; Gross et al., CMAME 2024) under GNU Octave.

Usage: ``python nlvib_peace03_driver.py [TOL]``; prints one JSON line with, per stage, the points
``log10a, omega, D``, the wall seconds (Octave ``tic``/``toc`` with its own timer id: ``peace`` restarts the
global one) and CPU seconds (``cputime``): ``lo`` (the low-fidelity mode, 1 free-interface
mode, H = 1, continued), ``peace`` (each low-fidelity point refined to 5 modes, H = 11 by NLvib-PEACE's ``peace``;
``exitflag`` per point) and ``ref`` (the 5-mode, H = 11 mode continued directly, the reference). TOL (default 1e-13):
fsolve's TolFun/TolX in every stage (NLvib's default is 1e-6 in the continuation, 1e-12 at the first point).

NLvib-PEACE is not part of hbjax (GPL; nothing of it is copied here): ``$NLVIB_PEACE_DIR`` (default
``/work/peers/NLvib-PEACE``) must point at a checkout of github.com/maltekrack/NLvib, branch NLvib-PEACE. Its ``SRC`` is
copied to a temporary folder with two Octave patches: ``optimset(@fsolve)`` → ``optimset('fsolve')`` and, in
``peace.m``, ``optimoptions`` (not in Octave 7) → ``optimset`` with the same options plus TOL. The script below is
ours and sets the example up as its ``PEACE_frictionBeam_NM.m`` does: NLvib's ``FE_EulerBernoulliBeam`` (0.71 × 0.05 ×
0.06 m, E = 141.22 GPa, ρ = 7850 kg/m³, clamped-free, 30 nodes), an ``elasticDryFriction`` element on node 12's
deflection (k_t = 3e7 N/m, μN = 2400 N), D = βK with β = 2·0.01/ω₁ (ω₁ of the beam with the contact stuck),
mass-normalised free-interface modes as the ROM, N = 2^9 samples, log10 a from −3.5 to 0, ds = 0.01, the same
``Dscale``s; without the figures.
"""

import json
import os
import re
import sys

import nlvib

SCRIPT = r"""
addpath('{src}'); addpath('{src}/MechanicalSystems');
tol = {tol};
beam = FE_EulerBernoulliBeam(.710, .05, .06, 141.22e9, 7850, 'clamped-free', 30);
add_nonlinear_attachment(beam, ceil(0.4*30), 'trans', 'elasticDryFriction', 'stiffness', 3e7, ...
    'friction_limit_force', .8*3e3, 'ishysteretic', 1);
w = beam.nonlinear_elements{{1}}.force_direction;
om_st = sort(sqrt(eig(beam.K + 3e7*(w*w'), beam.M)));
beam.D = 2*1e-2/om_st(1)*beam.K;
N = 2^9; la = -3.5; lb = 0; ds = .010;
Solopt = optimset(optimset('fsolve'), 'Display', 'off', 'Jacobian', 'on', 'MaxIter', 50, 'TolFun', tol, 'TolX', tol);
function rom = truncate(model, nm)
  [V, L] = eig(model.K, model.M); [l, i] = sort(diag(L)); V = V(:, i(1:nm)); l = l(1:nm);
  V = V ./ sqrt(diag(V'*model.M*V))';
  rom.PHI = V; rom.M = eye(nm); rom.K = diag(l); rom.D = V'*model.D*V; rom.n = nm;
  rom.nonlinear_elements = model.nonlinear_elements;
  rom.nonlinear_elements{{1}}.force_direction = V'*model.nonlinear_elements{{1}}.force_direction;
end
function [X, info, t, c] = mode_of(rom, H, N, la, lb, ds, om1, Solopt)
  w = rom.nonlinear_elements{{1}}.force_direction;
  [V, L] = eig(rom.K + 3e7*(w*w'), rom.M); [om, i] = sort(sqrt(diag(L))); phi = V(:, i(1));
  n = rom.n; Psi = zeros((2*H+1)*n, 1); Psi(n+(1:n)) = phi; x0 = [Psi; om(1); 0];
  fscl = mean(abs(rom.K*phi));
  Sopt = struct('Dscale', [1e-1*max(abs(Psi))*ones(size(Psi)); om1/2; 1e-1; .1]);
  c0 = cputime; t0 = tic;
  [X, info] = solve_and_continue(x0, @(X) HB_residual(X, rom, H, N, 'NMA', 1, fscl), la, lb, ds, Sopt, {{}}, Solopt);
  t = toc(t0); c = cputime - c0;
end
rom_lo = truncate(beam, 1); rom_hi = truncate(beam, 5);
[X_lo, S_lo, t_lo, c_lo] = mode_of(rom_lo, 1, N, la, lb, ds, om_st(1), Solopt);
func = @(X) HB_residual(X, rom_hi, 11, N, 'NMA', 1);
nsp = size(X_lo, 2); X_hi = zeros(5*23 + 3, nsp); ex = zeros(1, nsp);
c0 = cputime; t0 = tic;
for ii = 1:nsp
  [X_hi(:, ii), ~, po] = peace(X_lo(1:end-3, ii), X_lo(end-2:end, ii), S_lo.tangents(:, ii), S_lo.Dscales(:, ii), ...
      1, 1, 5, 11, func);
  ex(ii) = po.exitflag;
end
t_pe = toc(t0); c_pe = cputime - c0;
% the reference's Dscale uses the 5-mode ROM's stuck frequency (as the example does)
w5 = rom_hi.nonlinear_elements{{1}}.force_direction; om5 = sort(sqrt(eig(rom_hi.K + 3e7*(w5*w5'))));
[X_ref, S_ref, t_ref, c_ref] = mode_of(rom_hi, 11, N, la, lb, ds, om5(1), Solopt);
printf('RESULT %.6f %.6f %.6f %.6f %.6f %.6f %.15g\n', t_lo, c_lo, t_pe, c_pe, t_ref, c_ref, om_st(1));
for k = {{'LO', X_lo; 'PE', X_hi; 'REF', X_ref}}'
  X = k{{2}};
  printf('%s_LA %s\n', k{{1}}, sprintf('%.16g ', X(end, :)));
  printf('%s_W %s\n', k{{1}}, sprintf('%.16g ', X(end-2, :)));
  printf('%s_D %s\n', k{{1}}, sprintf('%.16g ', X(end-1, :)));
end
printf('PE_EX %s\n', sprintf('%d ', ex));
printf('OMFREE %s\n', sprintf('%.16g ', sqrt(diag(rom_hi.K))));
"""

KEYS = tuple(f"{s}_{q}" for s in ("LO", "PE", "REF") for q in ("LA", "W", "D")) + ("PE_EX", "OMFREE")


def _octave_patches(src):
    """``peace.m``: ``optimoptions`` (absent from Octave 7) → ``optimset``, with TOL (module notes)."""
    p = src / "peace.m"
    text = re.sub(r"opts_fsolve = optimoptions\(.*?\);",
                  "opts_fsolve = optimset(optimset('fsolve'), 'Display', 'off', 'MaxIter', 50, 'Jacobian', 'on', "
                  f"'TolFun', {TOL}, 'TolX', {TOL});", p.read_text(), count=1, flags=re.S)
    p.write_text(text)


TOL = 1e-13


def run(tol: float = 1e-13) -> dict:
    """The example's three stages (module notes) as a dict of lists; ``{"error": ...}`` without Octave/NLvib-PEACE."""
    global TOL
    TOL = tol
    root = os.environ.get("NLVIB_PEACE_DIR", "/work/peers/NLvib-PEACE")
    r = nlvib.run(SCRIPT, "run_peace03", KEYS, root=root, edit=_octave_patches, tol=repr(tol))
    if "error" in r:
        return r
    t_lo, c_lo, t_pe, c_pe, t_ref, c_ref, om1 = r["result"]
    out = {"tol": tol, "omega_stuck_full": om1, "omega_free_rom": r["OMFREE"]}
    for key, name, t, c in (("LO", "lo", t_lo, c_lo), ("PE", "peace", t_pe, c_pe), ("REF", "ref", t_ref, c_ref)):
        out[name] = {"log10a": r[f"{key}_LA"], "omega": r[f"{key}_W"], "D": r[f"{key}_D"], "seconds": t, "cpu_s": c}
    out["peace"]["exitflag"] = [int(v) for v in r["PE_EX"]]
    return out


if __name__ == "__main__":
    res = run(float(sys.argv[1]) if len(sys.argv) > 1 else 1e-13)
    print(json.dumps(res))
    sys.exit(1 if "error" in res else 0)
