"""hb.sweep throughput: a Griffin peak map (exact peaks, hb.studies.peak) over a (β, ζ) grid, in sets per second.

Peers in the same run: the same sets called one by one (hb.studies.peak per set, on --n-one sets strided over the grid),
the sweep in this process, on 2 forced CPU devices (a subprocess with XLA_FLAGS), and on a 2-worker Dask
LocalCluster. For each: the wall time of the whole run (compiles included) and the steady rate (the part
files' logs without each process's first chunk, which compiles). Overheads per set: the Parquet store
(writing one chunk's table), and the scheduler (a trivial Function job on the cluster against in-process).

    python benchmarks/bench_sweep.py                         # 1000 sets (40 β × 25 ζ), H = 5
    python benchmarks/bench_sweep.py --n-beta 8 --n-zeta 6 --harmonics 3 --chunk 16   # a small run

Writes benchmarks/sweep_results.json. A persistent compilation cache in a temporary folder is shared by
the processes (so the devices and cluster runs load the in-process run's programs from disk).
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

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))


def steady_rate(out) -> float:
    log = [json.loads(line) for line in (Path(out) / "log.jsonl").read_text().splitlines()]
    first = {}
    for e in sorted(log, key=lambda e: e["time"]):
        first.setdefault(e["worker"], e["chunk"])
    rest = [e for e in log if first[e["worker"]] != e["chunk"]]
    if not rest:
        return float("nan")
    # chunks of different workers overlap: rate = sets / wall span of those chunks
    span = max(e["time"] for e in rest) - min(e["time"] - e["seconds"] for e in rest)
    return sum(e["sets"] for e in rest) / span


def sweep_args(a):
    import hbjax as hb

    sets = hb.sweep.grid(beta=np.linspace(0.3, 3.0, a.n_beta), zeta=np.linspace(0.005, 0.05, a.n_zeta))
    job = hb.sweep.Peak(omega=(0.5, 2.5), harmonics=a.harmonics)
    return sets, job


def run_mode(a, out, **kw) -> dict:
    import hbjax as hb

    sets, job = sweep_args(a)
    t0 = time.perf_counter()
    t = hb.sweep.run(sets, job, model=hb.models.griffin, out=out, chunk=a.chunk, **kw)
    wall = time.perf_counter() - t0
    return {"sets": len(t), "failed": int((~t.ok).sum()), "wall_s": wall, "sets_per_s_wall": len(t) / wall,
            "sets_per_s_steady": steady_rate(out), "amplitude": t["amplitude"].tolist()}


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--n-beta", type=int, default=40)
    p.add_argument("--n-zeta", type=int, default=25)
    p.add_argument("--harmonics", type=int, default=5)
    p.add_argument("--chunk", type=int, default=50)
    p.add_argument("--n-one", type=int, default=50)
    p.add_argument("--mode", default="all", choices=("all", "devices"))
    p.add_argument("--out", default=None)
    p.add_argument("--json", default=str(ROOT / "benchmarks" / "sweep_results.json"))
    a = p.parse_args()
    import hbjax as hb
    from hbjax._config import enable_compilation_cache

    enable_compilation_cache()
    if a.mode == "devices":
        print(json.dumps(run_mode(a, a.out, devices=2)))
        return
    tmp = Path(tempfile.mkdtemp(prefix="bench_sweep_"))
    res = {"machine": {"uptime": os.popen("uptime").read().strip(), "cpus": os.cpu_count()},
           "sets": a.n_beta * a.n_zeta, "harmonics": a.harmonics, "chunk": a.chunk}

    sets, job = sweep_args(a)
    # one by one: hb.studies.peak per set (its own FRF and Newton), first call (compile) timed apart
    t0 = time.perf_counter()
    hb.studies.peak(hb.models.griffin(**sets.row(0)), omega=job.omega, harmonics=a.harmonics, warn=False)
    first = time.perf_counter() - t0
    # a strided subset over the whole grid: the cost of a set varies a lot with beta, so the first sets alone
    # would not be a fair sample of the sweep's mean cost per set
    n_one = min(a.n_one, len(sets) - 1)
    pick = np.unique(np.linspace(1, len(sets) - 1, n_one).round().astype(int))
    t0 = time.perf_counter()
    one = [float(hb.studies.peak(hb.models.griffin(**sets.row(int(i))), omega=job.omega, harmonics=a.harmonics,
                                 warn=False).amplitude) for i in pick]
    dt = time.perf_counter() - t0
    # the same sets again: the first pass is slower on a few sets (probably a Newton compiled per new number of
    # seeds, i.e. of peaks per FRF); the warm pass is what a long loop of calls settles to
    t0 = time.perf_counter()
    for i in pick:
        hb.studies.peak(hb.models.griffin(**sets.row(int(i))), omega=job.omega, harmonics=a.harmonics, warn=False)
    dt_warm = time.perf_counter() - t0
    res["one_by_one"] = {"sets_timed": int(pick.size), "first_call_s": first, "sets_per_s_first_pass": pick.size / dt,
                         "sets_per_s_steady": pick.size / dt_warm}
    print(f"one by one      {pick.size / dt_warm:8.3f} sets/s warm, {pick.size / dt:.3f} first pass "
          f"(first call {first:.1f} s)")

    res["in_process"] = run_mode(a, tmp / "inproc")
    print(f"in-process      {res['in_process']['sets_per_s_steady']:8.3f} sets/s steady, "
          f"{res['in_process']['sets_per_s_wall']:.3f} wall")
    ref = np.array(res["in_process"]["amplitude"])
    res["one_by_one"]["max_rel_diff_vs_sweep"] = float(np.nanmax(np.abs(np.array(one) - ref[pick]) / ref[pick]))

    env = {**os.environ, "PYTHONPATH": str(ROOT), "XLA_FLAGS": "--xla_force_host_platform_device_count=2"}
    cmd = [sys.executable, __file__, "--mode", "devices", "--out", str(tmp / "dev"), "--n-beta", str(a.n_beta),
           "--n-zeta", str(a.n_zeta), "--harmonics", str(a.harmonics), "--chunk", str(a.chunk)]
    r = subprocess.run(cmd, env=env, capture_output=True, text=True)
    res["devices_2"] = json.loads(r.stdout.strip().splitlines()[-1]) if r.returncode == 0 else {"error": r.stderr[-2000:]}
    print(f"2 devices       {res['devices_2'].get('sets_per_s_steady', float('nan')):8.3f} sets/s steady")

    res["cluster_2"] = run_mode(a, tmp / "cluster", scheduler="local:2")
    print(f"LocalCluster(2) {res['cluster_2']['sets_per_s_steady']:8.3f} sets/s steady")
    for k in ("devices_2", "cluster_2"):
        if "amplitude" in res[k]:
            d = np.array(res[k]["amplitude"]) - ref
            res[k]["max_abs_diff_vs_in_process"] = float(np.nanmax(np.abs(d)))

    # overheads per set: the store (one chunk's table written), the scheduler (a trivial job)
    from hbjax.sweep.runner import Plan, compute_chunk
    from hbjax.sweep.devices import Devices
    from hbjax.sweep.store import Store

    fn_job = hb.sweep.Function(lambda m: {"k": m.K[0, 0]}, outputs=("k",))
    big = hb.sweep.grid(beta=np.linspace(0.3, 3, 100), zeta=np.linspace(0.005, 0.05, 10))
    from hbjax.sweep.runner import ModelFactory

    plan = Plan(fn_job, ModelFactory(hb.models.griffin), (), big, a.chunk)
    cols, _ = compute_chunk(plan, 0, Devices(1))
    st = Store.open(tmp / "store", {"identity": "x", "sets": {"n_sets": len(big)}})
    t0 = time.perf_counter()
    for c in range(20):
        st.write(c, cols, {})
    res["store_s_per_set"] = (time.perf_counter() - t0) / (20 * len(cols["set"]))
    timings = {}
    for name, kw in (("in_process", {}), ("cluster_2", {"scheduler": "local:2"})):
        t0 = time.perf_counter()
        hb.sweep.run(big, fn_job, model=hb.models.griffin, out=tmp / f"fn_{name}", chunk=a.chunk, **kw)
        timings[name] = time.perf_counter() - t0
    res["function_job_1000_sets_s"] = timings
    res["scheduler_s_per_set"] = (timings["cluster_2"] - timings["in_process"]) / len(big)
    print(f"store {1e6 * res['store_s_per_set']:.1f} µs/set, scheduler (incl. cluster start) "
          f"{1e3 * res['scheduler_s_per_set']:.2f} ms/set")
    for k in ("in_process", "devices_2", "cluster_2"):
        res.get(k, {}).pop("amplitude", None)
    res["ratios_steady_vs_one_by_one"] = {k: res[k].get("sets_per_s_steady", float("nan")) /
                                          res["one_by_one"]["sets_per_s_steady"]
                                          for k in ("in_process", "devices_2", "cluster_2")}
    print(json.dumps(res["ratios_steady_vs_one_by_one"]))
    Path(a.json).write_text(json.dumps(res, indent=1))


if __name__ == "__main__":
    main()
