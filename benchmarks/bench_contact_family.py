"""60 random contact FRFs with lift-off by default settings (issue 30): every run reaches its bound or ends with a
status that says why, and no start fails.

Each member is a 1-DOF oscillator (m = k = 1, Q cos ωt) on a wedge-type 2-D contact (``hb.elements.contact``):
u_t = x, u_n = r·x, N = max(0, n0 + kn·r·x), |T| ≤ μN, with k_t, k_n ∈ U(0.5, 3), r ∈ U(0.2, 1), μ ∈ U(0.2, 0.8),
n0 ∈ U(−0.3, 0.6) (a negative n0 is a gap −n0/kn: the contact is open at rest and closes at larger amplitudes),
ζ ∈ U(0.01, 0.05), Q ∈ U(0.1, 0.5); seed 30. ``hb.frf(model, omega=(0.3, 3.0))`` with every default (H = 5,
the default start, steps and corner passes). Per member: the status, the points, the last ω, the largest lift-off
fraction along the branch (``hb.elements.liftoff_fraction``), the first-harmonic peak among the points, seconds.
The counts by status and the timing are printed and written to ``contact_family_results.json`` beside this file;
``tests/test_random_families.py`` recomputes a few members against it.

Why the former family test ran past 900 s: it computed the lift-off fraction with 20 eager (uncompiled) calls of
``Contact2D.liftoff_fraction`` per FRF, 24–62 s per FRF at load 8 (the FRF itself: 2–3 s after the first, which
compiles in 30–45 s); ``liftoff_fraction`` is one compiled call per branch.

Usage: ``python benchmarks/bench_contact_family.py [--n 60]``.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import hbjax as hb  # noqa: E402

OMEGA = (0.3, 3.0)
JSON = Path(__file__).resolve().parent / "contact_family_results.json"


def family(n: int, seed: int = 30) -> list[dict]:
    """The members' parameters (plain floats), drawn in a fixed order."""
    rng = np.random.default_rng(seed)
    keys = ("kt", "kn", "r", "mu", "n0", "zeta", "force")
    ranges = ((0.5, 3.0), (0.5, 3.0), (0.2, 1.0), (0.2, 0.8), (-0.3, 0.6), (0.01, 0.05), (0.1, 0.5))
    return [{k: float(rng.uniform(*lim)) for k, lim in zip(keys, ranges)} for _ in range(n)]


def member(p: dict):
    """``(model, contact element)`` of one member."""
    el = hb.elements.contact([1.0], [p["r"]], kt=p["kt"], kn=p["kn"], mu=p["mu"], n0=p["n0"])
    return hb.Model(M=1.0, C=2 * p["zeta"], K=1.0, force=p["force"], elements=[el]), el


def run_member(p: dict) -> dict:
    """One default FRF and what the family records of it."""
    model, el = member(p)
    t = time.perf_counter()
    br = hb.frf(model, omega=OMEGA, harmonics=5, warn=False)
    seconds = time.perf_counter() - t
    frac = hb.elements.liftoff_fraction(el, br.basis, br.X)
    a = np.asarray(br.harmonic_amplitude(0, 1))
    return {"status": br.status.name, "message": br.status.message, "n_points": int(br.n_points),
            "omega_end": float(np.asarray(br.omega)[-1]), "start": br.info["start"]["method"],
            "max_liftoff": float(frac.max()), "min_liftoff": float(frac.min()), "peak_h1": float(a.max()),
            "seconds": seconds}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=60)
    ap.add_argument("--json", default=str(JSON))
    args = ap.parse_args()
    rows = []
    t0 = time.perf_counter()
    for i, p in enumerate(family(args.n)):
        r = run_member(p)
        rows.append({"params": p, **r})
        print(f"{i:3d} {r['status']:<15} pts {r['n_points']:4d} ω_end {r['omega_end']:.4f} "
              f"open≤{r['max_liftoff']:.2f} peak {r['peak_h1']:.4f} n0 {p['n0']:+.3f} {r['seconds']:.1f}s", flush=True)
    total = time.perf_counter() - t0
    counts = {s: sum(r["status"] == s for r in rows) for s in sorted({r["status"] for r in rows})}
    summary = {"n": len(rows), "counts": counts, "opened": sum(r["max_liftoff"] > 0 for r in rows),
               "gap_members": sum(r["params"]["n0"] < 0 for r in rows),
               "start_failures": counts.get("START_FAILED", 0), "total_seconds": total,
               "first_seconds": rows[0]["seconds"], "median_seconds": float(np.median([r["seconds"] for r in rows])),
               "load_average": os.getloadavg()[0], "omega": OMEGA, "harmonics": 5, "seed": 30}
    print("\n| status | members |\n|---|---|")
    for s, c in counts.items():
        print(f"| {s} | {c} |")
    print(json.dumps({k: v for k, v in summary.items() if k != "counts"}))
    Path(args.json).write_text(json.dumps({"summary": summary, "members": rows}, indent=1))


if __name__ == "__main__":
    main()
