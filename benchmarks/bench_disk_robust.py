"""Robust damper design of a mistuned bladed disk: the tuned optimum against the optimum across a mistuning sample.

    nice -n 15 .venv/bin/python benchmarks/bench_disk_robust.py [--sectors 24] [--engine-order 3] [--harmonics 1]
        [--samples 5] [--sigma 0.05] [--seed 0] [--candidates 0.95]

1. The tuned optimum: ``hb.studies.optimise`` of the blade-tip peak over the damper mass m_D (normal load
   N = m_D r Ω0²) on the travelling-wave sector.
2. Every blade's peak of every mistuned sample at that load (one batch of full-assembly continuations): the worst blade.
3. The robust optimum: ``hb.studies.mistuned_design`` (min over m_D of the worst blade's peak across the sample),
   started at the tuned optimum; every blade's peak of every sample at the result.
4. The gradient of the robust objective at the tuned optimum (IFT through the peak of the worst blade: ``jax.grad``
   through ``hb.studies.peak``) against central differences of fresh peak solves (h = 1e-5 relative).

Writes ``benchmarks/results/disk_robust.json`` (with the machine's load average and the wall/CPU times).
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--sectors", type=int, default=24)
    ap.add_argument("--engine-order", type=int, default=3)
    ap.add_argument("--harmonics", type=int, default=1)
    ap.add_argument("--samples", type=int, default=5)
    ap.add_argument("--sigma", type=float, default=0.05)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--candidates", type=float, default=0.95)
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results" / "disk_robust.json"))
    args = ap.parse_args()

    import jax
    import jax.numpy as jnp

    import hbjax as hb
    from hbjax.models.bladed_disk import TIP
    from hbjax.studies.mistuned_design import blade_peaks, rotated_samples

    N, EO, H = args.sectors, args.engine_order, args.harmonics
    disk = hb.models.bladed_disk(n_sectors=N, engine_order=EO)
    zz_free, zz_stuck = disk.frequencies("free")[EO, 0], disk.frequencies("stuck")[EO, 0]
    omega = (float(zz_free - 0.06), float(zz_stuck + 0.08))
    bounds = {"damper_mass": (1e-3, 0.5)}
    load0, t0, c0 = os.getloadavg(), time.perf_counter(), time.process_time()
    tuned = hb.studies.optimise(disk, params=("damper_mass",), bounds=bounds, omega=omega, harmonics=H, dof=TIP,
                                measure="h1")
    t_tuned = time.perf_counter() - t0
    m_t = tuned.params["damper_mass"]
    dev = hb.studies.sample_deviations(args.sigma, args.samples, N, seed=args.seed)
    full = hb.models.bladed_disk(n_sectors=N, engine_order=EO, mistuning=np.zeros(N))
    key = "mistuning_stiffness"
    print(f"tuned optimum m_D = {m_t:.10g} ({t_tuned:.1f} s)", flush=True)
    peaks_t = blade_peaks(full, dev, {"damper_mass": m_t}, omega, H, key)
    print(f"worst blade at the tuned optimum {peaks_t.max():.8g}", flush=True)
    t1 = time.perf_counter()
    rob = hb.studies.mistuned_design(full, dev, ("damper_mass",), omega=omega, harmonics=H, x0={"damper_mass": m_t},
                                     bounds=bounds, candidates=args.candidates)
    t_rob = time.perf_counter() - t1
    m_r = rob.params["damper_mass"]
    print(f"robust optimum m_D = {m_r:.10g} ({t_rob:.1f} s)", flush=True)

    # the gradient at the tuned optimum: the worst blade's peak, IFT through the peak, against central differences
    s, j = np.unravel_index(np.argmax(peaks_t), peaks_t.shape)
    row = rotated_samples(dev, [[s, j]])[0]

    pk = hb.studies.peak(full.with_params(damper_mass=m_t, **{key: row}), omega, H, dof=TIP, measure="h1")
    f = hb.studies.peak_function(pk, ("damper_mass",))          # warm-started peak solve, jit/grad-able
    g = float(jax.jit(jax.grad(f))(jnp.array([m_t]))[0])
    h = 1e-5 * m_t
    fj = jax.jit(lambda p: f(p))
    cd = float((fj(jnp.array([m_t + h])) - fj(jnp.array([m_t - h]))) / (2 * h))
    load1 = os.getloadavg()
    normal = lambda m: float(m * disk.params["radius"] * disk.params["speed"] ** 2)
    out = {
        "sectors": N, "engine_order": EO, "harmonics": H, "samples": args.samples, "sigma": args.sigma,
        "seed": args.seed, "omega": omega, "candidates": args.candidates,
        "tuned": {"damper_mass": m_t, "normal_load": normal(m_t), "tuned_peak": float(tuned.value),
                  "worst_blade_peak": float(peaks_t.max()), "worst_blade": [int(s), int(j)], "seconds": t_tuned},
        "robust": {"damper_mass": m_r, "normal_load": normal(m_r), "objective": float(rob.value),
                   "worst_blade_peak": rob.worst, "tracked_pairs": rob.pairs.tolist(), "rounds": rob.rounds,
                   "converged": bool(rob.result.converged), "message": rob.result.message,
                   "n_evaluations": int(rob.result.n_evaluations), "frf_evaluations": int(rob.result.frf_evaluations),
                   "seconds": t_rob},
        "peaks_at_tuned_optimum": peaks_t.tolist(), "peaks_at_robust_optimum": rob.peaks.tolist(),
        "gradient_at_tuned_optimum": {"ift": g, "central_difference": cd, "relative_error": abs(g - cd) / abs(cd),
                                      "h": h},
        "load_average_start": load0, "load_average_end": load1,
        "wall_seconds": time.perf_counter() - t0, "cpu_seconds": time.process_time() - c0,
    }
    Path(args.out).write_text(json.dumps(out, indent=1))
    print(f"N = {N}, EO = {EO}, H = {H}, {args.samples} samples sigma = {args.sigma}; band {omega}")
    print(f"{'':10s} {'m_D':>14s} {'normal load':>14s} {'worst blade peak':>18s}")
    print(f"{'tuned':10s} {m_t:14.8f} {normal(m_t):14.8f} {peaks_t.max():18.8f}   (tuned peak {tuned.value:.8f})")
    print(f"{'robust':10s} {m_r:14.8f} {normal(m_r):14.8f} {rob.worst:18.8f}   (objective {rob.value:.8f})")
    print(f"gradient at the tuned optimum: IFT {g:.12g}, central difference {cd:.12g}, rel. error {abs(g - cd) / abs(cd):.2e}")
    print(f"load average {load0} -> {load1}; wall {out['wall_seconds']:.1f} s, CPU {out['cpu_seconds']:.1f} s")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
