"""The open tree's cost per side (issue 33): the same sides resumed by two versions of hbjax, alternated.

    .venv/bin/python benchmarks/bench_catalogue.py RUN_DIR --old OLD_TREE [--at 300] [--sides 60] [--repeat 2]

``RUN_DIR`` is an open-tree run of :func:`hbjax.thesis.ch9_ring.catalogue.snaking_catalogue` (its journal and
branch files, e.g. the run that ``docs/reproduction/snaking-h1-open`` stores); ``OLD_TREE`` a checkout of an
older hbjax (e.g. ``git archive b2d04cc hbjax | tar -x -C /tmp/old``). Each measurement copies the run cut to
its first ``--at`` sides (the branches found after them dropped) and resumes it for ``--sides`` more sides in a
fresh process (``nice`` as the caller), once with this tree and once with the old one, alternated ``--repeat``
times. Reported: wall and CPU seconds of the child (compilation included, the same in both), seconds per side,
the ratio old/new, and whether both visited the same sides with the same outcomes (they must). Writes
``benchmarks/results/catalogue.json``. No peer traces these catalogues: the comparison is between versions.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

_CHILD = r"""
import sys
from hbjax.models.ring import ring
from hbjax.thesis.ch9_ring.catalogue import snaking_catalogue, step_seeds
m = ring(n=12, xi1=0.1)
_, seeds = step_seeds(m, ("in_phase", "alternating", "quadrature", "travelling"))
snaking_catalogue(m, seeds, out=sys.argv[1], rule=False, max_sides=int(sys.argv[2]), batch=8, progress=None)
"""


def cut(run_dir: Path, dest: Path, at: int, old_format: bool) -> None:
    """``run_dir``'s journal cut to its first ``at`` sides, with the branch files it names, into ``dest``."""
    meta = json.loads((run_dir / "catalogue.json").read_text())
    n_br = meta["growth"][at - 1]["branches"]
    meta["sides"], meta["growth"] = meta["sides"][:at], meta["growth"][:at]
    meta["branches"] = meta["branches"][:n_br]
    meta["summary"]["seconds"] = meta["growth"][-1]["seconds"]
    if old_format:
        meta["settings"].pop("group", None)  # journals before the group was an argument
    dest.mkdir(parents=True)
    for r in meta["branches"]:
        shutil.copy(run_dir / f"branch_{r['id']:04d}.npz", dest)
    (dest / "catalogue.json").write_text(json.dumps(meta, indent=1))


def measure(tree: Path, run_dir: Path, at: int, sides: int, old_format: bool) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp) / "run"
        cut(run_dir, d, at, old_format)
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.perf_counter()
        p = subprocess.run([sys.executable, "-c", _CHILD, str(d), str(at + sides)], capture_output=True, text=True,
                           env={**os.environ, "PYTHONPATH": str(tree)})
        wall = time.perf_counter() - t0
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        if p.returncode != 0:
            raise RuntimeError(f"child ({tree}) failed:\n{p.stderr[-3000:]}")
        meta = json.loads((d / "catalogue.json").read_text())
        log = [(s["branch"], s["bp"], s["side"], s["outcome"]) for s in meta["sides"][at:]]
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return {"tree": str(tree), "wall_s": wall, "cpu_s": cpu, "sides": len(log), "log": log,
            "load": os.getloadavg()[0]}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run_dir", type=Path)
    ap.add_argument("--old", type=Path, required=True, help="the older hbjax tree (its folder holding hbjax/)")
    ap.add_argument("--at", type=int, default=300)
    ap.add_argument("--sides", type=int, default=60)
    ap.add_argument("--repeat", type=int, default=2)
    a = ap.parse_args(argv)
    rows = []
    for _ in range(a.repeat):
        for name, tree, old in (("new", ROOT, False), ("old", a.old, True)):
            r = measure(tree, a.run_dir, a.at, a.sides, old)
            rows.append({"version": name, **r})
            print(f"{name}: {r['sides']} sides in {r['wall_s']:.1f} s wall, {r['cpu_s']:.1f} s CPU "
                  f"(load {r['load']:.1f})", flush=True)
    same = all(r["log"] == rows[0]["log"] for r in rows)
    print(f"\n{'version':8s} {'wall s':>8s} {'CPU s':>8s} {'CPU s/side':>11s}")
    best = {}
    for name in ("new", "old"):
        rs = [r for r in rows if r["version"] == name]
        w, c = min(r["wall_s"] for r in rs), min(r["cpu_s"] for r in rs)
        best[name] = {"wall_s": w, "cpu_s": c, "cpu_per_side": c / max(rs[0]["sides"], 1)}
        print(f"{name:8s} {w:8.1f} {c:8.1f} {best[name]['cpu_per_side']:11.3f}")
    ratio = best["old"]["cpu_s"] / best["new"]["cpu_s"]
    print(f"\nold/new CPU: {ratio:.2f}; same sides and outcomes: {same}")
    out = ROOT / "benchmarks" / "results"
    out.mkdir(parents=True, exist_ok=True)
    (out / "catalogue.json").write_text(json.dumps({"at": a.at, "sides": a.sides, "rows": [
        {k: v for k, v in r.items() if k != "log"} for r in rows], "best": best, "ratio_cpu": ratio, "same": same},
        indent=1))
    return 0 if same else 1


if __name__ == "__main__":
    raise SystemExit(main())
