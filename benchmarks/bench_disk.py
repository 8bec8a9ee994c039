"""Bladed disk benchmark: the one-sector travelling-wave HB against the full N-sector HB, per FRF point.

    .venv/bin/python benchmarks/bench_disk.py [--sectors 12,24,48,96] [--max-full 48] [--harmonics 3] [--repeat 7]

For each N, the tuned ``hb.models.bladed_disk(n_sectors=N, engine_order=3)`` with its under-platform dampers
(slipping: the default load) is continued over the band around *its* engine-order resonance,
``(ω_free − 0.04, ω_stuck + 0.06)`` with ω_free, ω_stuck the lowest natural frequency of nodal diameter 3 with the
dampers free and stuck (``disk.frequencies``: for N = 24 (0.740, 0.904); the ND-3 frequency falls with N, so one fixed
band would leave the larger disks off resonance), three ways, each compiled first and then timed (best of
``--repeat`` rounds, sector and fixed alternated within a round):

- ``sector``: the travelling-wave sector (3 DOFs, the neighbours by rotation), what ``hb.frf(disk, ...)`` runs;
- ``fixed``: one sector with its neighbours held at rest (``disk.fixed_interface()``), the reference cost of a
  single sector: the issue asks the travelling-wave sector to cost at most 1.5x this, whatever N;
- ``full``: the full 3N-DOF assembly (``disk.full()``), for N <= ``--max-full`` (its dense Newton grows as N^3).

Per-point cost = the FRF's wall time / its number of points; per Newton iteration = wall time / the branch's total
corrector iterations (so that a model needing more iterations per point is told apart from a dearer iteration); and,
separately, one compiled ``hb.solve`` at
ω = 0.87 (best of 5 after a warm-up). The sector's and the full disk's peak amplitudes are printed side by side
(they agree to the continuation's sampling). No open friction-HB code offers cyclic symmetry (the issue), so the
comparison is between ways of running hbjax. Writes ``benchmarks/results/disk.json``.
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def _best(fn, repeat: int):
    best, out = float("inf"), None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def band(disk) -> tuple[float, float]:
    """The continuation band around the disk's EO resonance (module notes)."""
    eo = disk.engine_order
    return float(disk.frequencies("free")[eo, 0]) - 0.04, float(disk.frequencies("stuck")[eo, 0]) + 0.06


def measure(model, tip: int, harmonics: int, ds_max: float, omega) -> tuple[dict, callable]:
    """Compile and run ``model``'s FRF and solve once; returns the row and the timed FRF run (module notes)."""
    import hbjax as hb

    run = lambda: hb.frf(model, omega, harmonics, ds_max=ds_max)
    t0 = time.perf_counter()
    br = run()                                                  # compile + first run
    first = time.perf_counter() - t0
    w_mid = 0.5 * (omega[0] + omega[1])
    hb.solve(model, w_mid, harmonics)
    solve_s, sol = _best(lambda: hb.solve(model, w_mid, harmonics), 5)
    amp = br.harmonic_amplitude(dof=tip)
    iters = int(np.sum(np.asarray(br.iterations)))
    row = {"n_dof": model.n_dof, "omega": list(omega), "points": br.n_points, "status": br.status.name,
           "first_s": first, "newton_iterations": iters, "solve_s": solve_s, "solve_iterations": int(sol.iterations),
           "peak": float(amp.max()), "peak_omega": float(np.asarray(br.omega)[int(np.argmax(amp))])}
    return row, run


def timed(rows: dict, runs: dict, repeat: int) -> None:
    """Best wall time of each FRF over ``repeat`` rounds, the models alternated within a round (a load that drifts
    during the run then hits them alike); fills ``frf_s``, ``per_point_s``, ``per_iteration_s``."""
    best = {k: float("inf") for k in runs}
    for _ in range(repeat):
        for k, run in runs.items():
            t0 = time.perf_counter()
            run()
            best[k] = min(best[k], time.perf_counter() - t0)
    for k, t in best.items():
        r = rows[k]
        r.update(frf_s=t, per_point_s=t / r["points"], per_iteration_s=t / max(r["newton_iterations"], 1))


def table(rows, args) -> None:
    """The table of per-point costs and ratios (module notes)."""
    print(f"\nbladed disk, EO = 3, H = {args.harmonics}, omega around each N's EO resonance, ds_max = {args.ds_max}; "
          f"per FRF point (wall / points), per Newton iteration, one compiled hb.solve; best of {args.repeat} (full: 1)")
    print(f"{'N':>4} {'band':>13} {'pts s/f':>8} {'it/pt s/f':>10} {'sector/fixed per pt':>19} {'per it':>7} "
          f"{'sector ms/pt':>12} {'fixed ms/pt':>11} {'full ms/pt':>10} "
          f"{'full/sector':>11} {'solve: sector':>13} {'fixed':>7} {'full ms':>8} {'peak sector':>11} {'peak full':>10}")
    for r in rows:
        s, f, u = r["sector"], r["fixed"], r.get("full")
        print(f"{r['N']:>4} {s['omega'][0]:6.3f}-{s['omega'][1]:.3f} {s['points']:>3}/{f['points']:<4} "
              f"{s['newton_iterations'] / s['points']:4.2f}/{f['newton_iterations'] / f['points']:<5.2f} "
              f"{s['per_point_s'] / f['per_point_s']:19.2f} {s['per_iteration_s'] / f['per_iteration_s']:7.2f}", end=" ")
        full_pt = f"{1e3 * u['per_point_s']:10.2f} {u['per_point_s'] / s['per_point_s']:11.1f}" if u else f"{'-':>10} {'-':>11}"
        full_solve = f"{1e3 * u['solve_s']:8.2f}" if u else f"{'-':>8}"
        print(f"{1e3 * s['per_point_s']:12.3f} {1e3 * f['per_point_s']:11.3f} {full_pt} {1e3 * s['solve_s']:13.3f} "
              f"{1e3 * f['solve_s']:7.3f} {full_solve} {s['peak']:11.6f} "
              f"{u['peak'] if u else float('nan'):10.6f}")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sectors", default="12,24,48,96", help="comma-separated N (default 12,24,48,96)")
    ap.add_argument("--max-full", type=int, default=48, help="largest N whose full assembly is run (default 48)")
    ap.add_argument("--harmonics", type=int, default=3, help="H (default 3)")
    ap.add_argument("--repeat", type=int, default=7, help="rounds of timed FRF runs (sector and fixed alternated), best kept (default 7)")
    ap.add_argument("--ds-max", type=float, default=0.01, help="largest continuation step (default 0.01)")
    args = ap.parse_args(argv)
    import hbjax as hb
    from hbjax.models.bladed_disk import TIP

    rows = []
    out = ROOT / "benchmarks" / "results"
    out.mkdir(parents=True, exist_ok=True)
    for N in (int(s) for s in args.sectors.split(",")):
        disk = hb.models.bladed_disk(n_sectors=N, engine_order=3)
        omega = band(disk)
        row = {"N": N, "omega": list(omega)}
        runs = {}
        for name, model, tip in (("sector", disk, TIP), ("fixed", disk.fixed_interface(), TIP),
                                 ("full", disk.full() if N <= args.max_full else None, TIP)):
            if model is None:
                continue
            print(f"N = {N}: {name} ({model.n_dof} DOFs) ...", flush=True)
            row[name], run = measure(model, tip, args.harmonics, args.ds_max, omega)
            if name == "full":
                timed({"full": row[name]}, {"full": run}, 1)
            else:
                runs[name] = run
        timed(row, runs, args.repeat)
        for name in ("sector", "fixed", "full"):
            if name in row:
                print(f"    {name}:", json.dumps(row[name]), flush=True)
        rows.append(row)
        # written after every N, so that an interrupted run keeps what it measured
        (out / "disk.json").write_text(json.dumps({"rows": rows, "harmonics": args.harmonics, "ds_max": args.ds_max,
                                                   "repeat": args.repeat, "cpu_count": os.cpu_count()}, indent=1))
    table(rows, args)
    print(f"wrote {out / 'disk.json'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
