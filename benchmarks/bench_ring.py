"""Chapter-9 catalogue benchmark: the whole Fig 9.5 isola catalogue of the 12-mass ring on this machine.

    .venv/bin/python benchmarks/bench_ring.py [--harmonics 1] [--no-switch] [--compare]

Runs :func:`hbjax.thesis.ch9_ring.study.ring_snaking` (time-integration seeds, anti-continuum seeds, isola
tracing with Hill stability, branch switching, the TI checks both ways) in a fresh process per
configuration and reports wall time, branches (raw, modulo symmetry, closed), points and points per
second. ``--compare`` also runs the same catalogue with ``batch=1`` (one branch per compiled call:
what a continuation code without batching does) and with vmapped batches, and prints the ratios.
Writes ``benchmarks/results/ring.json``. No peer traces isola catalogues, so the comparison is
between ways of running hbjax; the thesis's count (53 isolas and connecting branches) is quoted.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

_CHILD = r"""
import json, sys, time
from hbjax.studies.isolas import ring_snaking
cfg = json.loads(sys.argv[1])
t0 = time.perf_counter()
res = ring_snaking(n=12, xi1=0.1, harmonics=tuple(cfg["harmonics"]), out=cfg["out"], switch=cfg["switch"],
                   max_switches=cfg["max_switches"], batch=cfg["batch"],
                   progress=lambda line: print(line, file=sys.stderr, flush=True))
wall = time.perf_counter() - t0
keys = ("branches_raw", "branches_unique", "closed_unique", "points", "trace_seconds", "points_per_second",
        "ti_stable_checked", "ti_stable_on_branch", "ti_stable_on_stable_point", "hb_stable_states",
        "hb_stable_confirmed_by_ti", "hb_stable_vibrating_masses")
print(json.dumps({"wall_s": wall, **{k: res[k] for k in keys}}))
"""


def run(cfg: dict) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        cfg = {**cfg, "out": tmp}
        t0 = time.perf_counter()
        p = subprocess.run([sys.executable, "-c", _CHILD, json.dumps(cfg)], capture_output=True, text=True,
                           cwd=ROOT, env={**os.environ, "PYTHONPATH": str(ROOT),
                                                       "HBJAX_BATCHING": "" if cfg["batching"] == "auto" else cfg["batching"]})
        if p.returncode != 0:
            raise RuntimeError(f"benchmark child failed:\n{p.stderr[-4000:]}")
        out = json.loads(p.stdout.strip().splitlines()[-1])
        out["process_s"] = time.perf_counter() - t0
        return {**{k: v for k, v in cfg.items() if k != "out"}, **out}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--harmonics", default="1", help="odd harmonic set, e.g. 1 or 1,3 (default 1)")
    ap.add_argument("--no-switch", action="store_true", help="no branch switching")
    ap.add_argument("--compare", action="store_true", help="also batch=1 and vmapped batches")
    ap.add_argument("--max-switches", type=int, default=64,
                    help="cap on branch switches (default 64, the cap of the README's table; 0: none, to exhaustion)")
    args = ap.parse_args(argv)
    hs = [int(h) for h in args.harmonics.split(",")]
    base = {"harmonics": hs, "switch": not args.no_switch, "max_switches": args.max_switches or None}
    configs = [{**base, "batch": 16, "batching": "auto"}]
    if args.compare:
        configs += [{**base, "batch": 16, "batching": "vmap"}, {**base, "batch": 1, "batching": "auto"}]
    rows = []
    for cfg in configs:
        print(f"running {cfg} ...", flush=True)
        rows.append(run(cfg))
    ref = rows[0]["wall_s"]
    print(f"\n12-mass ring, xi1 in [-0.4, 0.6], harmonics {hs}, switching {base['switch']} (thesis: 53 isolas and "
          "connecting branches)")
    print(f"{'batch':>5} {'batching':>8} {'wall s':>8} {'x first':>7} {'branches':>8} {'unique':>6} {'closed':>6} "
          f"{'points':>7} {'pts/s':>6} {'TI->HB':>7} {'HB->TI':>7}")
    for r in rows:
        print(f"{r['batch']:>5} {r['batching']:>8} {r['wall_s']:8.1f} {r['wall_s'] / ref:7.2f} {r['branches_raw']:>8} "
              f"{r['branches_unique']:>6} {r['closed_unique']:>6} {r['points']:>7} {r['points_per_second']:6.1f} "
              f"{r['ti_stable_on_stable_point']:>3}/{r['ti_stable_checked']:<3} "
              f"{r['hb_stable_confirmed_by_ti']:>3}/{r['hb_stable_states']:<3}")
    out = ROOT / "benchmarks" / "results"
    out.mkdir(parents=True, exist_ok=True)
    (out / "ring.json").write_text(json.dumps({"rows": rows, "cpu_count": os.cpu_count()}, indent=1))
    print(f"wrote {out / 'ring.json'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
