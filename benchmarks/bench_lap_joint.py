"""Benchmark: the lap-jointed cantilever's first bending mode against amplitude, by EPMC and by forced response.

``python benchmarks/bench_lap_joint.py [--contacts 41] [--plot]`` (from the repository root). The structure
(:func:`hbjax.models.lap_joint`): two 0.3 m steel frame beams (10 × 30 mm) overlapping over 0.12 m, bolted through
``--contacts`` Jenkins contacts (μ = 0.6, preload 10 kN shared uniformly, k_t = 2e8 N/m, k_n = 1e9 N/m per contact),
ζ = 0.1 % stuck, harmonics (1, 3, 5) (the joint's hysteresis is odd; the constant term would need a restrained
axial slip of the free beam).

- **EPMC** (:func:`hbjax.nonlinear_mode`) on the Craig–Bampton model (the slip DOFs and 10 fixed-interface modes;
  EPMC does not condense) over a = 1e-4 … 1 (modal amplitude, √kg·m).
- **Forced response** on the full model, condensed onto the slip DOFs (``condense=True``; exact), tip force
  F cos Ωt at several levels F: ``hb.frf`` over the resonance, then its **phase resonance** (tip lagging the force by
  90°) by :func:`hbjax.studies.phase_resonance`, which gives ω and the damping ratio from the energy balance
  D = W/(2πΩ²Σh²X̂ᴴMX̂) (W the force's work per period) at the response's modal amplitude a. This is what a phase
  resonance test measures (Scheel et al., JSV 2018) and what EPMC models: a mode whose dissipation is compensated by
  the force. Each level's ω and D are compared with EPMC's at the same a (``hb.nonlinear_mode_at``).
- The **stuck limit**: EPMC's ω at a = 1e-4 against the linear eigenfrequency of the full model with every contact
  stuck (K + k_t ΣeeT), and the Craig–Bampton model's own.

The FRF starts from a full (uncondensed) ``hb.solve`` at its lower bound: the condensed problem's own start is the
linear response with the contacts dropped, which for a joint (whose contacts carry the load) is far from the stuck
one and fails to converge at small forces. Wall and CPU times (``time.process_time``) and the load average are
recorded. Writes ``benchmarks/lap_joint_results.json``; ``--plot`` draws ``docs/gallery/lap_joint_backbone.png``.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

import numpy as np
import scipy.linalg as sl

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import hbjax as hb  # noqa: E402

HARMONICS = (1, 3, 5)
FORCES = (0.1, 0.3, 1.0, 3.0, 5.0, 10.0, 20.0)
OUT = ROOT / "benchmarks" / "lap_joint_results.json"
FIG = ROOT / "docs" / "gallery" / "lap_joint_backbone.png"


def stuck_frequency(model, slip, kt):
    """Lowest natural frequency (rad/s) of ``model`` with its contacts stuck: K + k_t Σ e_s e_sᵀ."""
    K = np.asarray(model.K).copy()
    K[slip, slip] += kt
    return float(np.sqrt(sl.eigh(K, np.asarray(model.M), eigvals_only=True, subset_by_index=[0, 0])[0]))


def timed(fn):
    t, c = time.perf_counter(), time.process_time()
    out = fn()
    return out, time.perf_counter() - t, time.process_time() - c


def run(n_contacts: int, forces=FORCES, n_modes: int = 10):
    d = hb.models.lap_joint_dofs(n_contacts)
    cb = hb.models.lap_joint(n_contacts, n_modes=n_modes)
    full = hb.models.lap_joint(n_contacts)
    kt = 2e8
    w_stuck = stuck_frequency(full, d["slip"], kt)
    w_stuck_cb = stuck_frequency(cb, np.arange(n_contacts), kt)
    mode = lambda: hb.nonlinear_mode(cb, amplitude=(1e-4, 1.0), harmonics=HARMONICS, ds_max=0.05)
    br, first, _ = timed(mode)
    br, warm, warm_cpu = timed(mode)
    out = {"n_contacts": n_contacts, "n_dof": full.n_dof, "n_dof_cb": cb.n_dof, "harmonics": HARMONICS,
           "omega_stuck": w_stuck, "omega_stuck_cb": w_stuck_cb,
           "stuck_limit": {"epmc_omega": float(br.omega[0]), "rel_to_cb": float(br.omega[0] / w_stuck_cb - 1),
                           "rel_to_full": float(br.omega[0] / w_stuck - 1), "epmc_D": float(br.modal_damping[0])},
           "epmc": {"points": int(br.n_points), "first_s": first, "warm_s": warm, "warm_cpu_s": warm_cpu,
                    "amplitude": br.modal_amplitude.tolist(), "omega": np.asarray(br.omega).tolist(),
                    "D": np.asarray(br.modal_damping).tolist()},
           "forced": []}
    lo, hi = 0.97 * float(np.min(br.omega)), 1.01 * w_stuck
    for F in forces:
        m = hb.models.lap_joint(n_contacts, force=F)
        s0 = hb.solve(m, lo, HARMONICS, condense=False, warn=False)
        if not s0.converged:
            out["forced"].append({"force": F, "error": f"the start at Ω = {lo:.4f} did not converge"})
            continue
        fr, t_frf, c_frf = timed(lambda: hb.frf(m, omega=(lo, hi), harmonics=HARMONICS, condense=True, start=s0))
        prs, t_pr, c_pr = timed(lambda: hb.studies.phase_resonance(fr, d["tip"], condense=True))
        for p in prs:
            e = hb.nonlinear_mode_at(cb, p.amplitude, harmonics=HARMONICS, guess=br)
            we, De = float(e.omega), float(e.xi) / (2 * float(e.omega))
            out["forced"].append({"force": F, "points": int(fr.n_points), "frf_s": t_frf, "frf_cpu_s": c_frf,
                                  "phase_resonance_s": t_pr, "amplitude": p.amplitude, "omega": p.omega,
                                  "D": p.damping, "epmc_omega": we, "epmc_D": De,
                                  "rel_omega": p.omega / we - 1, "rel_D": p.damping / De - 1})
            print(f"F = {F}: a = {p.amplitude:.3e}, dω/ω = {p.omega / we - 1:.1e}, dD/D = {p.damping / De - 1:.1e} "
                  f"(frf {t_frf:.1f} s, {fr.n_points} points)", flush=True)
    out["forced"], out["failed"] = [r for r in out["forced"] if "error" not in r], \
        [r for r in out["forced"] if "error" in r]
    out["max_rel_omega"] = max(abs(r["rel_omega"]) for r in out["forced"])
    out["max_rel_D"] = max(abs(r["rel_D"]) for r in out["forced"])
    return out


def plot(out, path=FIG):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    e, f = out["epmc"], out["forced"]
    w0 = out["omega_stuck"]
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(6.0, 5.6), sharex=True)
    ax1.semilogx(e["amplitude"], np.asarray(e["omega"]) / w0, "k-", label="EPMC (Craig–Bampton model)")
    ax1.semilogx([r["amplitude"] for r in f], [r["omega"] / w0 for r in f], "o", mfc="none", color="C3",
                 label="forced response, phase resonance (condensed)")
    ax1.set_ylabel(r"$\omega/\omega_{\rm stuck}$")
    ax1.legend(frameon=False, fontsize=8)
    ax2.semilogx(e["amplitude"], 100 * np.asarray(e["D"]), "k-")
    ax2.semilogx([r["amplitude"] for r in f], [100 * r["D"] for r in f], "o", mfc="none", color="C3")
    ax2.set_ylabel("damping ratio D (%)")
    ax2.set_xlabel(r"modal amplitude $a$ ($\sqrt{\rm kg}\,$m)")
    fig.suptitle(f"Lap joint, {out['n_contacts']} Jenkins contacts: first bending mode", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--contacts", type=int, default=41)
    ap.add_argument("--plot", action="store_true")
    ap.add_argument("--out", type=Path, default=OUT, help="the JSON to write (default benchmarks/lap_joint_results.json)")
    args = ap.parse_args(argv)
    out = run(args.contacts)
    out["load_average"] = os.getloadavg()
    e, s = out["epmc"], out["stuck_limit"]
    print(f"lap joint: {out['n_contacts']} contacts, {out['n_dof']} DOFs (Craig–Bampton {out['n_dof_cb']}), "
          f"H = {out['harmonics']}; load {out['load_average'][0]:.1f}")
    print(f"stuck: f = {out['omega_stuck'] / 2 / np.pi:.6f} Hz; EPMC at a = 1e-4: {s['rel_to_cb']:.1e} from the CB "
          f"model's, {s['rel_to_full']:.1e} from the full model's; D = {s['epmc_D']:.6f}")
    print(f"EPMC: {e['points']} points, warm {e['warm_s']:.2f} s (CPU {e['warm_cpu_s']:.2f} s), first {e['first_s']:.1f} s")
    print(f"{'F (N)':>7s} {'a':>10s} {'f (Hz)':>10s} {'D (%)':>8s} {'EPMC f':>10s} {'EPMC D':>8s} {'dω/ω':>9s} "
          f"{'dD/D':>9s} {'frf s':>6s} {'pts':>4s}")
    for r in out["forced"]:
        print(f"{r['force']:7.2f} {r['amplitude']:10.3e} {r['omega'] / 2 / np.pi:10.5f} {100 * r['D']:8.4f} "
              f"{r['epmc_omega'] / 2 / np.pi:10.5f} {100 * r['epmc_D']:8.4f} {r['rel_omega']:9.1e} {r['rel_D']:9.1e} "
              f"{r['frf_s']:6.1f} {r['points']:4d}")
    print(f"max |dω/ω| = {out['max_rel_omega']:.1e}, max |dD/D| = {out['max_rel_D']:.1e}")
    for r in out["failed"]:
        print(f"F = {r['force']}: {r['error']}")
    args.out.write_text(json.dumps(out, indent=1) + "\n")
    print(f"wrote {args.out}")
    if args.plot:
        plot(out)
        print(f"wrote {FIG.relative_to(ROOT)}")


if __name__ == "__main__":
    main()
