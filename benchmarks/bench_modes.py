"""Benchmark: one nonlinear mode (EPMC) of the Griffin damper over three decades of amplitude, H = 7.

``python benchmarks/bench_modes.py [--repeat 5]`` (from the repository root). hbjax: ``hb.nonlinear_mode`` with the
exact Jenkins element (and its AFT with NLvib's 2^8 samples), first call (compilation included) and the median of ``--repeat`` warm calls; the peer:
NLvib's EPMC under GNU Octave (``benchmarks/peers/nlvib_epmc_driver.py``; needs ``octave`` and ``$NLVIB_DIR`` =
an NLvib checkout, else skipped), same system, same H, its own AFT of the elastic dry friction element with 2^8
samples, its warm time = the second continuation in one Octave session. Both run in this process's machine state;
the load average is recorded. Agreement: NLvib's (ω, D) at its points against ``hb.nonlinear_mode_at`` at the same
amplitudes. Wall and CPU time (``time.process_time``, all threads; Octave's ``cputime``) of the warm calls: on a
shared machine the CPU time is the less load-dependent measure. Writes ``benchmarks/results/modes.json``.

``--example 04`` (or ``all``, the default): NLvib's example 04 (2-DOF chain, cubic spring 0.5, H = 9) with
``normalisation="all"`` from a = 0.1 to 10^π, default continuation, against NLvib's own run of its script under
Octave in the same process (``benchmarks/peers/nlvib_modes_driver.py``, fsolve's default tolerances) and, from
``benchmarks/peers/nlvib_modes.json``, the same script with TolFun = TolX = 1e-13 (``04_tight``, 20 min: rerun
it with ``--tight``). Reported: points, times, the end (status, a, ω), the turns of a, and max |Δω| at NLvib's
points on each monotone stretch (``hb.nonlinear_mode_at`` from that stretch, ≥ 3 % from its ends).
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


def _nlvib_04_model():
    K = np.array([[2.0, -1.0], [-1.0, 2.0]])
    return hb.Model(M=np.eye(2), C=np.zeros((2, 2)), K=K, force=[0.0, 0.0],
                    elements=[hb.elements.cubic_spring(w=[1, 0], k=0.5)])


def _turns(a):
    d = np.sign(np.diff(a))
    return [0] + [i + 1 for i in range(len(d) - 1) if d[i] != d[i + 1]] + [len(a) - 1]


def _nlvib_04_peer(name):
    driver = ROOT / "benchmarks" / "peers" / "nlvib_modes_driver.py"
    out = ROOT / "benchmarks" / "results" / f"nlvib_{name}.json"
    t = time.perf_counter()
    done = subprocess.run([sys.executable, str(driver), name, "--out", str(out)], capture_output=True, text=True)
    if done.returncode != 0 or not out.exists():
        return {"error": "driver failed: " + done.stderr[-500:]}
    res = json.loads(out.read_text())[name]
    res["process_s"] = time.perf_counter() - t
    return res


def run_nlvib_04(repeat: int, tight: bool):
    """NLvib example 04, normalisation="all" (module notes): hbjax and NLvib side by side."""
    m = _nlvib_04_model()
    run = lambda: hb.nonlinear_mode(m, amplitude=(0.1, 10 ** np.pi), harmonics=9,  # noqa: E731
                                    normalisation="all", warn=False)
    t = time.perf_counter()
    br = run()
    first = time.perf_counter() - t
    warm = []
    for _ in range(repeat):
        t = time.perf_counter()
        br = run()
        warm.append(time.perf_counter() - t)
    a = br.modal_amplitude
    mine = _turns(a)
    hbj = {"points": int(br.n_points), "first_s": first, "warm_s": statistics.median(warm), "status": br.status.name,
           "end_a": float(a[-1]), "end_omega": float(br.omega[-1]), "max_a": float(a.max()),
           "turns_a": [float(a[i]) for i in mine[1:-1]], "turns_omega": [float(br.omega[i]) for i in mine[1:-1]]}
    stored = json.loads((ROOT / "benchmarks" / "peers" / "nlvib_modes.json").read_text())
    peers = {"04": _nlvib_04_peer("04"), "04_tight": _nlvib_04_peer("04_tight") if tight else stored["04_tight"]}
    for peer in peers.values():
        if "error" in peer:
            continue
        pa, pw = np.asarray(peer["a"]), np.asarray(peer["omega"])
        theirs = _turns(pa)
        peer.update(end_a=float(pa[-1]), end_omega=float(pw[-1]), max_a=float(pa.max()),
                    omega_at_max_a=float(pw[np.argmax(pa)]), turns_a=[float(pa[i]) for i in theirs[1:8]],
                    turns_omega=[float(pw[i]) for i in theirs[1:8]])
        stretches = []
        for j in range(min(len(mine), len(theirs)) - 1):
            ends = (a[mine[j]], pa[theirs[j]], a[mine[j + 1]], pa[theirs[j + 1]])
            lo = max(min(ends[0], ends[1]), min(ends[2], ends[3]))
            hi = min(max(ends[0], ends[1]), max(ends[2], ends[3]))
            lo, hi = min(lo, hi), max(lo, hi)
            pts = [i for i in range(theirs[j], theirs[j + 1]) if 1.03 * lo < pa[i] < hi / 1.03]
            errs = [abs(float(hb.nonlinear_mode_at(m, float(pa[i]), guess=br.guess(float(pa[i]), j), warn=False).omega)
                        - pw[i]) for i in pts]
            stretches.append({"points": len(pts), "max_abs_omega": max(errs) if errs else None})
        peer["agreement_by_stretch"] = stretches
        for k in ("a", "omega", "D", "rho3"):
            peer.pop(k, None)
    return {"hbjax": hbj, **{f"nlvib_{k}": v for k, v in peers.items()}}


def print_nlvib_04(res):
    print("NLvib example 04, normalisation='all', H = 9, a = 0.1 -> 10^pi")
    print("| tool | points | first call s | warm s | end | end a | end ω | max a | turns of a |")
    print("|---|---|---|---|---|---|---|---|---|")
    h = res["hbjax"]
    print(f"| hbjax | {h['points']} | {h['first_s']:.3g} | {h['warm_s']:.3g} | {h['status']} | {h['end_a']:.6g} | "
          f"{h['end_omega']:.7f} | {h['max_a']:.6g} | {', '.join(f'{x:.4g}' for x in h['turns_a'])} |")
    for name in ("nlvib_04", "nlvib_04_tight"):
        p = res[name]
        if "error" in p:
            print(f"| {name} | {p['error'][:80]} |")
            continue
        print(f"| {name} (Octave) | {p['points']} | | {p['seconds']:.3g} | | {p['end_a']:.6g} | {p['end_omega']:.7f} | "
              f"{p['max_a']:.6g} (ω {p['omega_at_max_a']:.6f}) | {', '.join(f'{x:.4g}' for x in p['turns_a'])} |")
        print(f"  max |Δω| at {name}'s points per stretch: "
              + ", ".join("-" if s["max_abs_omega"] is None else f"{s['max_abs_omega']:.1e} ({s['points']})"
                          for s in p["agreement_by_stretch"]))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--example", choices=("griffin", "04", "all"), default="all")
    ap.add_argument("--tight", action="store_true", help="rerun NLvib 04 with TolFun = TolX = 1e-13 (20 min)")
    args = ap.parse_args()
    (ROOT / "benchmarks" / "results").mkdir(exist_ok=True)
    path = ROOT / "benchmarks" / "results" / "modes.json"
    if args.example in ("04", "all"):
        load0 = os.getloadavg()
        res = run_nlvib_04(min(args.repeat, 2), args.tight)
        res["load_average"] = [load0[0], os.getloadavg()[0]]
        res["date_utc"] = time.strftime("%Y-%m-%d %H:%M", time.gmtime())
        print_nlvib_04(res)
        old = json.loads(path.read_text()) if path.exists() else {}
        path.write_text(json.dumps({**old, "nlvib_04": res}, indent=2))
        if args.example == "04":
            return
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
    old = json.loads(path.read_text()) if path.exists() else {}
    path.write_text(json.dumps({**out, **{k: v for k, v in old.items() if k == "nlvib_04"}}, indent=2))
    print("wrote benchmarks/results/modes.json")


if __name__ == "__main__":
    main()
