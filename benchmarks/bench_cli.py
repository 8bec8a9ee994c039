"""CLI start-up benchmark (issue 17): how long a *second* ``hbjax frf`` run takes, against bare JAX.

Commands, each in a fresh process, with a fresh cache folder (``HBJAX_CACHE_DIR``) per configuration:

* ``jax``: ``python -c "import jax; jax.numpy.ones(3).sum()"`` -- the floor any JAX program pays;
* ``frf duffing``: ``hbjax frf duffing --zeta 0.05 --gamma 0.5 --force 0.1 --harmonics 5 --omega-min 0.5
  --omega-max 2 --out DIR --json``;
* ``frf griffin``: ``hbjax frf griffin --harmonics 5 --omega-min 0.2 --omega-max 2.5 --out DIR --json``;
* the same two with ``HBJAX_AOT=0`` (JAX's persistent compilation cache only), and ``frf duffing --plot
  --stability`` with ``HBJAX_AOT=0``: the work the command did before issue 17;
* ``frf duffing --plot`` (the figure on top) and ``frf duffing --stability`` (Floquet stability on top).

Each CLI command runs once to fill its cache (timed as ``first``), then ``--repeat`` more times; the
baseline runs interleaved with them (one baseline run before each CLI run), so machine load hits both
alike. Reported: the median wall time of each, the ratio of medians to the baseline's, and each run's
own ratio to the baseline run next to it (median and max). The target of issue 17 is a ratio <= 1.5 for
the two plain ``frf`` commands. One ``--timings`` run of each shows where the time went.

Writes ``benchmarks/results/cli.json``; prints a table. Not a test.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
PY = sys.executable
BASELINE = [PY, "-c", "import jax; jax.numpy.ones(3).sum()"]
DUFFING = ["frf", "duffing", "--zeta", "0.05", "--gamma", "0.5", "--force", "0.1", "--harmonics", "5",
           "--omega-min", "0.5", "--omega-max", "2"]
GRIFFIN = ["frf", "griffin", "--harmonics", "5", "--omega-min", "0.2", "--omega-max", "2.5"]

#: name -> (hbjax arguments, extra environment)
CASES = {
    "frf duffing": (DUFFING, {}),
    "frf griffin": (GRIFFIN, {}),
    "frf duffing --plot": (DUFFING + ["--plot"], {}),
    "frf duffing --stability": (DUFFING + ["--stability"], {}),
    "frf duffing, HBJAX_AOT=0": (DUFFING, {"HBJAX_AOT": "0"}),
    "frf griffin, HBJAX_AOT=0": (GRIFFIN, {"HBJAX_AOT": "0"}),
    # what `hbjax frf duffing ... --out DIR --json` did before issue 17: figure and stability always, JAX's cache only
    "frf duffing --plot --stability, HBJAX_AOT=0": (DUFFING + ["--plot", "--stability"], {"HBJAX_AOT": "0"}),
}
TARGETS = ("frf duffing", "frf griffin")


def timed(cmd, env) -> tuple[float, subprocess.CompletedProcess]:
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, env=env, capture_output=True, text=True, cwd=ROOT)
    return time.perf_counter() - t0, proc


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=7, help="timed second runs per command (default 7)")
    ap.add_argument("--cases", nargs="+", default=list(CASES), choices=list(CASES))
    args = ap.parse_args()
    base_env = {**os.environ, "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    scratch = Path(tempfile.mkdtemp(prefix="hbjax-bench-cli-"))
    load_before = os.getloadavg()
    results = {}
    try:
        for name in args.cases:
            hb_args, extra = CASES[name]
            env = {**base_env, "HBJAX_CACHE_DIR": str(scratch / name.replace(" ", "_") / "jax"), **extra}
            cmd = [PY, "-m", "hbjax.cli", *hb_args, "--out", str(scratch / "out"), "--json"]
            first, proc = timed(cmd, env)
            if proc.returncode != 0:
                print(proc.stderr[-2000:], file=sys.stderr)
                raise SystemExit(f"{name}: exit {proc.returncode}")
            base, runs, own = [], [], []
            for _ in range(args.repeat):
                b, _p = timed(BASELINE, base_env)
                c, proc = timed(cmd, env)
                if proc.returncode != 0:
                    raise SystemExit(f"{name}: exit {proc.returncode}: {proc.stderr[-1000:]}")
                base.append(b)
                runs.append(c)
                own.append(c / b)
            _t, tproc = timed(cmd + ["--timings"], env)
            summary = json.loads(proc.stdout.strip().splitlines()[-1])
            results[name] = {
                "command": "hbjax " + " ".join(hb_args) + " --out DIR --json", "env": extra,
                "first_s": round(first, 3), "second_s_median": round(statistics.median(runs), 3),
                "second_s": [round(x, 3) for x in runs], "baseline_s_median": round(statistics.median(base), 3),
                "baseline_s": [round(x, 3) for x in base],
                "ratio_of_medians": round(statistics.median(runs) / statistics.median(base), 3),
                "ratio_per_pair_median": round(statistics.median(own), 3), "ratio_per_pair_max": round(max(own), 3),
                "points": summary["points"], "timings": tproc.stderr.strip().splitlines(),
            }
            r = results[name]
            print(f"{name:28s} first {r['first_s']:6.2f} s  second {r['second_s_median']:6.3f} s  jax "
                  f"{r['baseline_s_median']:6.3f} s  ratio {r['ratio_of_medians']:.2f} "
                  f"(per pair median {r['ratio_per_pair_median']:.2f}, max {r['ratio_per_pair_max']:.2f})", flush=True)
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
    machine = {"cpus": os.cpu_count(), "platform": platform.platform(), "python": platform.python_version(),
               "loadavg_before": [round(x, 2) for x in load_before],
               "loadavg_after": [round(x, 2) for x in os.getloadavg()]}
    print()
    print("| command | first run (s) | second run, median (s) | `import jax` + 1 op, median (s) | ratio | target |")
    print("|---|---|---|---|---|---|")
    for name, r in results.items():
        target = "<= 1.5" if name in TARGETS else ""
        print(f"| `{name}` | {r['first_s']:.2f} | {r['second_s_median']:.3f} | {r['baseline_s_median']:.3f} | "
              f"{r['ratio_of_medians']:.2f} | {target} |")
    print(f"\nmachine: {machine}")
    for name, r in results.items():
        print(f"\n{name} --timings:\n  " + "\n  ".join(r["timings"]))
    out = HERE / "results"
    out.mkdir(exist_ok=True)
    (out / "cli.json").write_text(json.dumps({"machine": machine, "results": results}, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
