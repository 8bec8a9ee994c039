"""Hill's method with and without the odd/even block split (half-wave symmetric orbits), per point, same process.

    .venv/bin/python benchmarks/bench_hill.py

Cases: the 12-mass ring of chapter 9 at harmonics (1, 3) along the branch of the 2-mass alternating seed
(autonomous, Hill basis 0..3: companion 168 → blocks 96 + 72), and the Duffing FRF at odd harmonics (1, 3, 5, 7, 9)
(0..9: 38 → 20 + 18); :class:`hbjax.Monodromy` (Magnus, on the same orbits) as a third column. Each method runs
once to compile, then the best of three warm passes over the whole branch (:func:`hbjax.stability`,
``locate=False``). Reports ms per point, the ratio full/split, and the largest difference of the multipliers
(as sets) and of the classifications. Writes ``benchmarks/results/hill.json``.
"""

from __future__ import annotations

import json
import os
import time
from pathlib import Path

import numpy as np

import hbjax as hb
from hbjax._continuation._entry import continuation
from hbjax._residual import make_basis
from hbjax.models.ring import ring
from hbjax.studies.isolas._trace import _as_solutions
from hbjax.studies.isolas import anticontinuum_seeds
from hbjax.thesis.ch9_ring.study import block_patterns

OUT = Path(__file__).resolve().parent / "results" / "hill.json"


def ring_branch():
    model = ring(n=12, xi1=0.1)
    seeds = anticontinuum_seeds(model, block_patterns(12, ("alternating",)), (1, 3))
    start = _as_solutions(model, seeds, make_basis(model, (1, 3)))[1]
    return continuation(model, "xi1", start, direction=1.0, warn=False, bounds=(-0.4, 0.6), ds=0.005, ds_max=0.02,
                        max_points=800)


def duffing_branch():
    return hb.frf(hb.models.duffing(zeta=0.05, gamma=0.5, force=0.1), omega=(0.5, 2.0), harmonics=(1, 3, 5, 7, 9))


def timed(branch, method):
    hb.stability(branch, method=method, locate=False)  # compile
    best = np.inf
    for _ in range(3):
        t = time.perf_counter()
        out = hb.stability(branch, method=method, locate=False)
        best = min(best, time.perf_counter() - t)
    return out, best


def main():
    rows = []
    for name, make in (("ring n=12, harmonics (1, 3), autonomous", ring_branch),
                       ("Duffing FRF, harmonics (1, 3, 5, 7, 9)", duffing_branch)):
        branch = make()
        n = len(branch.y)
        res = {label: timed(branch, m) for label, m in (("split", hb.Hill()), ("full", hb.Hill(parity=False)),
                                                       ("monodromy", hb.Monodromy()))}
        (s, ts), (f, tf), (_, tm) = res["split"], res["full"], res["monodromy"]
        rows.append(dict(case=name, points=n, split_ms=1e3 * ts / n, full_ms=1e3 * tf / n, monodromy_ms=1e3 * tm / n,
                         ratio_full_over_split=tf / ts,
                         parity=bool(s.info["floquet_method"].parity),
                         max_multiplier_difference=float(np.max(np.abs(np.sort_complex(s.multipliers)
                                                                       - np.sort_complex(f.multipliers)))),
                         classifications_differ=int(np.sum(np.asarray(s.stable) != np.asarray(f.stable)))))
    print(f"{'case':42s} {'pts':>4s} {'full ms/pt':>10s} {'split ms/pt':>11s} {'full/split':>10s} "
          f"{'Monodromy ms/pt':>15s} {'max |Δμ|':>9s} {'class differ':>12s}")
    for r in rows:
        print(f"{r['case']:42s} {r['points']:4d} {r['full_ms']:10.3f} {r['split_ms']:11.3f} "
              f"{r['ratio_full_over_split']:10.2f} {r['monodromy_ms']:15.3f} {r['max_multiplier_difference']:9.1e} "
              f"{r['classifications_differ']:12d}")
    load = os.getloadavg()
    OUT.parent.mkdir(exist_ok=True)
    OUT.write_text(json.dumps({"rows": rows, "load_average": load, "cpus": os.cpu_count()}, indent=1))
    print(f"load average {load[0]:.2f}; wrote {OUT}")


if __name__ == "__main__":
    main()
