"""Benchmark: one nonlinear mode (EPMC) of the Griffin damper over three decades of amplitude, H = 7.

``python benchmarks/bench_modes.py [--repeat 5]`` (from the repository root). hbjax: ``hb.nonlinear_mode`` with the
exact Jenkins element (and its AFT with NLvib's 2^8 samples), first call (compilation included) and the median of ``--repeat`` warm calls; the peer:
NLvib's EPMC under GNU Octave (``benchmarks/peers/nlvib_epmc_driver.py``; needs ``octave`` and ``$NLVIB_DIR`` =
an NLvib checkout, else skipped), same system, same H, its own AFT of the elastic dry friction element with 2^8
samples, its warm time = the second continuation in one Octave session. Both run in this process's machine state;
the load average is recorded. Agreement: NLvib's (ω, D) at its points against ``hb.nonlinear_mode_at`` at the same
amplitudes. Wall and CPU time (``time.process_time``, all threads; Octave's ``cputime``) of the warm calls: on a
shared machine the CPU time is the less load-dependent measure. Writes ``benchmarks/results/modes.json``.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import hbjax as hb  # noqa: E402

PARAMS = dict(kd_over_k=1.5, zeta=0.1, beta=1.1, eta=0.0)
H, A_MIN, A_MAX = 7, 0.1, 100.0


def run_hbjax(repeat: int, **method):
    model = hb.models.griffin(**PARAMS, **method)
    t = time.perf_counter()
    br = hb.nonlinear_mode(model, amplitude=(A_MIN, A_MAX), harmonics=H)
    first = time.perf_counter() - t
    warm, cpu = [], []
    for _ in range(repeat):
        t, c = time.perf_counter(), time.process_time()
        br = hb.nonlinear_mode(model, amplitude=(A_MIN, A_MAX), harmonics=H)
        warm.append(time.perf_counter() - t)
        cpu.append(time.process_time() - c)
    err = hb.truncation_error(br)
    return br, {"points": int(br.n_points), "first_s": first, "warm_s": statistics.median(warm), "warm_min_s": min(warm),
                "warm_cpu_s": statistics.median(cpu),
                "status": br.status.name, "truncation_bound": err.value,
                "max_D": float(br.modal_damping.max()), "a_at_max_D": float(br.amplitude()[np.argmax(br.modal_damping)])}


def run_nlvib():
    driver = ROOT / "benchmarks" / "peers" / "nlvib_epmc_driver.py"
    args = [sys.executable, str(driver), str(H), str(np.log10(A_MIN)), str(np.log10(A_MAX)), "0.02",
            str(PARAMS["kd_over_k"]), str(PARAMS["beta"]), str(PARAMS["zeta"])]
    t = time.perf_counter()
    out = subprocess.run(args, capture_output=True, text=True)
    wall = time.perf_counter() - t
    try:
        res = json.loads(out.stdout.strip().splitlines()[-1])
    except (IndexError, json.JSONDecodeError):
        return {"error": "driver failed: " + out.stderr[-500:]}
    res["process_s"] = wall
    return res


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    load0 = os.getloadavg()
    br, hbj = run_hbjax(args.repeat)
    br_aft, aft = run_hbjax(args.repeat, method="aft", n_samples=256)
    peer = run_nlvib()
    load1 = os.getloadavg()
    rows = [("hbjax (exact Jenkins)", hbj["points"], hbj["first_s"], hbj["warm_s"], hbj["warm_cpu_s"]),
            ("hbjax (AFT, 2^8 samples)", aft["points"], aft["first_s"], aft["warm_s"], aft["warm_cpu_s"])]
    if "error" not in peer:
        inside = [i for i, a in enumerate(peer["a"]) if A_MIN <= a <= A_MAX]
        model = hb.models.griffin(**PARAMS)
        pts = [hb.nonlinear_mode_at(model, peer["a"][i], guess=br, warn=False) for i in inside]
        dw = max(abs(float(p.omega) - peer["omega"][i]) for p, i in zip(pts, inside))
        dD = max(abs(float(p.modal_damping) - peer["D"][i]) for p, i in zip(pts, inside))
        peer["agreement"] = {"max_abs_omega": dw, "max_abs_D": dD, "points_compared": len(inside)}
        model_aft = hb.models.griffin(**PARAMS, method="aft", n_samples=256)
        pts = [hb.nonlinear_mode_at(model_aft, peer["a"][i], guess=br_aft, warn=False) for i in inside]
        peer["agreement_aft"] = {"max_abs_omega": max(abs(float(p.omega) - peer["omega"][i]) for p, i in zip(pts, inside)),
                                 "max_abs_D": max(abs(float(p.modal_damping) - peer["D"][i]) for p, i in zip(pts, inside))}
        warm_peer = min(peer["seconds"], peer["first_s"])
        peer["warm_s"] = warm_peer
        rows.append(("NLvib EPMC (Octave)", peer["points"], peer["first_s"], warm_peer, peer["cpu_s"]))
    print(f"Griffin damper mode, H = {H}, a = {A_MIN}..{A_MAX}; load average {load0[0]:.1f} -> {load1[0]:.1f}")
    print("| tool | points | first call s | warm s | µs/point | ×hbjax (per point) | warm CPU s | ×hbjax (CPU per point) |")
    print("|---|---|---|---|---|---|---|---|")
    per_hb, cpu_hb = hbj["warm_s"] / hbj["points"], hbj["warm_cpu_s"] / hbj["points"]
    for name, n, first, warm, cpu in rows:
        print(f"| {name} | {n} | {first:.3g} | {warm:.4g} | {1e6 * warm / n:.4g} | {warm / n / per_hb:.3g} | "
              f"{cpu:.4g} | {cpu / n / cpu_hb:.3g} |")
    if "agreement" in peer:
        print(f"agreement at NLvib's {peer['agreement']['points_compared']} points: max |Δω| = "
              f"{peer['agreement']['max_abs_omega']:.2e}, max |ΔD| = {peer['agreement']['max_abs_D']:.2e} (hbjax exact); "
              f"{peer['agreement_aft']['max_abs_omega']:.2e}, {peer['agreement_aft']['max_abs_D']:.2e} (hbjax AFT)")
    else:
        print("NLvib:", peer.get("error"))
    for k in ("a", "omega", "D"):
        peer.pop(k, None)
    out = {"problem": {"model": "griffin", **PARAMS, "harmonics": H, "amplitude": [A_MIN, A_MAX]}, "hbjax": hbj, "hbjax_aft": aft,
           "nlvib": peer, "load_average": [load0[0], load1[0]], "nproc": os.cpu_count(),
           "date_utc": time.strftime("%Y-%m-%d %H:%M", time.gmtime())}
    (ROOT / "benchmarks" / "results").mkdir(exist_ok=True)
    (ROOT / "benchmarks" / "results" / "modes.json").write_text(json.dumps(out, indent=2))
    print("wrote benchmarks/results/modes.json")


if __name__ == "__main__":
    main()
