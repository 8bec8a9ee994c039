"""Benchmark: Floquet stability of friction branches, the saltation monodromy (``hb.Saltation``, the default for
exact Jenkins elements) against Hill's method, per point, on the same branch in the same process.

``python benchmarks/bench_friction_stability.py [--repeat 5]`` (from the repository root). Cases: the Griffin
damper family of thesis Fig 8.3 (k_d/k = 1.5, ζ = 0.1, η = 0.9, δ = 90°, the thesis's β = 0.2 … 4; linear smooth
part: matrix exponentials between the transitions) at H = 5, the same with η = 0.9, δ = 0, and the Jenkins + cubic spring branch with folds of
``tests/test_friction_stability.py`` at H = 5 (the cubic spring is linearised along the orbit: RK4 over every
phase). For each: first call (compilation included), median of ``--repeat`` warm calls of
``hb.stability(branch, method=..., locate=False)`` (wall and CPU time, ``time.process_time``), per point, the
ratio Saltation/Hill, and where the two classifications differ (β, ω). Writes ``benchmarks/results/friction_stability.json``.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import hbjax as hb  # noqa: E402
from hbjax.elements import cubic_spring, jenkins  # noqa: E402
from hbjax.thesis.ch8_griffin.study import THESIS_FIG83_BETAS  # noqa: E402


def cases():
    """(name, labels, models, ω range, H)."""
    for delta in (np.pi / 2, 0.0):
        yield (f"Griffin Fig 8.3 family (η=0.9, δ={np.degrees(delta):.0f}°), H=5", [f"β={b:g}" for b in THESIS_FIG83_BETAS],
               [hb.models.griffin(kd_over_k=1.5, zeta=0.1, beta=float(b), eta=0.9, delta=delta)
                for b in THESIS_FIG83_BETAS], (0.2, 2.5), 5)
    yield "Jenkins + cubic (folds), H=5", [""], [hb.Model(
        M=1.0, C=0.1, K=1.0, force=0.0, force_sin=1.0, autonomous=False,
        elements=[jenkins([1.0], kd=1.0, slip_force=0.2), cubic_spring([1.0], 0.5)])], (0.5, 4.0), 5


def timed(fn, repeat):
    t = time.perf_counter()
    out = fn()
    first = time.perf_counter() - t
    wall, cpu = [], []
    for _ in range(repeat):
        t, c = time.perf_counter(), time.process_time()
        fn()
        wall.append(time.perf_counter() - t)
        cpu.append(time.process_time() - c)
    return out, first, statistics.median(wall), statistics.median(cpu)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args(argv)
    rows = []
    for name, labels, models, omega, H in cases():
        branches = hb.frf(models, omega=omega, harmonics=H)
        n_points = sum(b.n_points for b in branches)
        res = {}
        for label, method in (("Hill", hb.Hill()), ("Saltation", hb.Saltation())):
            sts, first, wall, cpu = timed(lambda m=method: [hb.stability(b, method=m, locate=False) for b in branches],
                                          args.repeat)
            res[label] = dict(first_s=first, warm_s=wall, warm_cpu_s=cpu, per_point_ms=1e3 * wall / n_points,
                              n_unstable=int(sum(np.sum(~s.stable) for s in sts)),
                              stable=[s.stable for s in sts], mu=[np.asarray(s.multipliers) for s in sts])
        differ = [(lab, float(b.omega[i])) for lab, b, sh, ss in zip(labels, branches, res["Hill"]["stable"],
                                                                     res["Saltation"]["stable"])
                  for i in np.flatnonzero(sh != ss)]
        dmu = float(max(np.max(np.abs(np.abs(h[:, 0]) - np.abs(s[:, 0]))) for h, s in zip(res["Hill"]["mu"],
                                                                                           res["Saltation"]["mu"])))
        rows.append(dict(case=name, n_points=n_points, differ_at=differ,
                         max_abs_diff_leading_multiplier=dmu,
                         ratio_warm=res["Saltation"]["warm_s"] / res["Hill"]["warm_s"],
                         ratio_cpu=res["Saltation"]["warm_cpu_s"] / max(res["Hill"]["warm_cpu_s"], 1e-9),
                         **{f"{k}_{q}": v[q] for k, v in res.items() for q in ("first_s", "warm_s", "warm_cpu_s",
                                                                                "per_point_ms", "n_unstable")}))
    load = os.getloadavg()
    print(f"load average {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}")
    print(f"{'case':50s} {'pts':>4s} {'Hill ms/pt':>10s} {'Salt ms/pt':>10s} {'ratio':>6s} {'cpu ratio':>9s} "
          f"{'unstable H/S':>12s} {'max|Δ|μ₁||':>10s} differ")
    for r in rows:
        print(f"{r['case']:50s} {r['n_points']:4d} {r['Hill_per_point_ms']:10.3f} {r['Saltation_per_point_ms']:10.3f} "
              f"{r['ratio_warm']:6.1f} {r['ratio_cpu']:9.1f} {r['Hill_n_unstable']:5d}/{r['Saltation_n_unstable']:<6d} "
              f"{r['max_abs_diff_leading_multiplier']:10.2e} {r['differ_at']}")
    out = ROOT / "benchmarks" / "results" / "friction_stability.json"
    out.parent.mkdir(exist_ok=True)
    out.write_text(json.dumps(dict(load_average=load, rows=rows), indent=1))
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
