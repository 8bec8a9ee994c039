"""Benchmark: NLvib-PEACE's example PEACE03, the nonlinear mode of a friction-damped FE beam, hbjax beside NLvib.

``python benchmarks/bench_peace03.py [--repeat 5] [--store]`` (from the repository root). The system
(:func:`hbjax.models.friction_beam`): a 30-node clamped-free Hermite beam with a Jenkins contact on node 12's
deflection, reduced to its free-interface modes; its first nonlinear mode by EPMC with NLvib's normalisation
(``normalisation="all"``) from log10 a = −3.5 to 0, in the example's three stages: ``lo`` (1 mode, H = 1), ``ref``
(5 modes, H = 11, continued directly) and ``peace`` (NLvib-PEACE's refinement of each ``lo`` point to 5 modes, H = 11;
hbjax has no refinement stage, so there its ``ref`` branch is evaluated at those points).

NLvib-PEACE runs under GNU Octave in the same run (``benchmarks/peers/nlvib_peace03_driver.py``, fsolve's TolFun = TolX
= 1e-13, its AFT with N = 2^9 samples; needs ``octave`` and ``$NLVIB_PEACE_DIR``, default ``/work/peers/NLvib-PEACE``);
without them the stored run ``benchmarks/peers/nlvib_peace03.json`` is read instead (said in the table and the JSON).
``--store`` writes a fresh NLvib run there (the file tests/test_peace03.py checks hbjax against).

Agreement: at each NLvib point (log10 a, ω, D), ``hb.nonlinear_mode_at`` at the same a (from hbjax's branch) gives
ω and D; reported max |Δω/ω| and max |ΔD/D| over the points (PEACE: only the points it reports converged, exitflag > 0),
for hbjax's exact Jenkins element and for its AFT with NLvib's N = 2^9 (and 2^11, to show the O(N⁻²) convergence of
AFT towards the exact element). Times: hbjax first call (compilation) and the median of ``--repeat`` warm calls of
the whole branch, wall and CPU (``time.process_time``); NLvib's wall and CPU (``cputime``) per stage, one run
(Octave compiles nothing). The load average is recorded. Writes ``benchmarks/peace03_results.json``.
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
sys.path.insert(0, str(ROOT / "benchmarks" / "peers"))

import hbjax as hb  # noqa: E402

STORED = ROOT / "benchmarks" / "peers" / "nlvib_peace03.json"
OUT = ROOT / "benchmarks" / "peace03_results.json"
A_RANGE = (10**-3.5, 1.5)        # NLvib's last step overshoots log10 a = 0 a little
STAGES = {"lo": (1, 1), "ref": (5, 11), "peace": (5, 11)}
METHODS = {"exact": {}, "aft512": {"method": "aft", "n_samples": 512}, "aft2048": {"method": "aft", "n_samples": 2048}}


def nlvib_run():
    """NLvib-PEACE in this run, or the stored run (with ``source`` saying which)."""
    import nlvib_peace03_driver as drv

    r = drv.run(1e-13)
    if "error" not in r:
        r["source"] = "run now (Octave)"
        return r
    stored = json.loads(STORED.read_text())
    stored["source"] = f"stored run {STORED.name} ({r['error']})"
    return stored


def branch(n_modes, H, method, repeat=0):
    """hbjax's mode and its timings (first call, median warm wall and CPU)."""
    model = hb.models.friction_beam(n_modes, **METHODS[method])
    run = lambda: hb.nonlinear_mode(model, amplitude=A_RANGE, harmonics=H, normalisation="all")
    t = time.perf_counter()
    br = run()
    first = time.perf_counter() - t
    warm, cpu = [], []
    for _ in range(repeat):
        t, c = time.perf_counter(), time.process_time()
        br = run()
        warm.append(time.perf_counter() - t)
        cpu.append(time.process_time() - c)
    times = {"first_s": first, "points": int(br.n_points), "status": br.status.name}
    if repeat:
        times.update(warm_s=statistics.median(warm), warm_cpu_s=statistics.median(cpu))
    return model, br, times


def at_points(model, br, H, stage: dict):
    """Relative errors of hbjax's ω and D against NLvib's points of one stage."""
    keep = np.ones(len(stage["omega"]), bool)
    if "exitflag" in stage:
        keep = np.asarray(stage["exitflag"]) > 0
    la, w, D = (np.asarray(stage[k])[keep] for k in ("log10a", "omega", "D"))
    hw, hD = [], []
    for lam in la:
        s = hb.nonlinear_mode_at(model, 10.0**lam, harmonics=H, guess=br)
        hw.append(float(s.omega))
        hD.append(float(s.xi) / (2.0 * float(s.omega)))
    ew, eD = np.abs(np.array(hw) / w - 1.0), np.abs(np.array(hD) / D - 1.0)
    return {"points": int(keep.sum()), "failed_at_nlvib": int((~keep).sum()), "max_rel_omega": float(ew.max()),
            "max_rel_D": float(eD.max()), "log10a_at_max_rel_D": float(la[eD.argmax()]),
            "hbjax": {"log10a": la.tolist(), "omega": hw, "D": hD}}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--store", action="store_true", help="write NLvib's run to benchmarks/peers/nlvib_peace03.json")
    args = ap.parse_args(argv)
    nl = nlvib_run()
    if args.store and nl["source"].startswith("run now"):
        STORED.write_text(json.dumps({k: v for k, v in nl.items() if k != "source"}, indent=1) + "\n")
    out = {"load_average": os.getloadavg(), "nlvib_source": nl["source"], "nlvib": {}, "hbjax": {}, "agreement": {}}
    for stage in ("lo", "ref", "peace"):
        out["nlvib"][stage] = {k: nl[stage][k] for k in ("seconds", "cpu_s")} | {"points": len(nl[stage]["omega"])}
    cache = {}
    for method in METHODS:
        for stage, (nm, H) in STAGES.items():
            if stage == "peace":
                model, br = cache[(method, "ref")]
            else:
                model, br, times = branch(nm, H, method, args.repeat if method != "aft2048" else 0)
                out["hbjax"][f"{stage}/{method}"] = times
                cache[(method, stage)] = (model, br)
            out["agreement"][f"{stage}/{method}"] = at_points(model, br, H, nl[stage])
    for method in ("aft512", "aft2048"):      # AFT against the exact element, at NLvib's points: O(N^-2)
        ex, af = out["agreement"]["ref/exact"]["hbjax"], out["agreement"][f"ref/{method}"]["hbjax"]
        out["agreement"][f"ref/{method} vs hbjax exact"] = {
            "points": len(ex["omega"]), "failed_at_nlvib": 0,
            "max_rel_omega": float(np.max(np.abs(np.array(af["omega"]) / ex["omega"] - 1))),
            "max_rel_D": float(np.max(np.abs(np.array(af["D"]) / ex["D"] - 1)))}
    print(f"PEACE03 (NLvib: {nl['source']}; load {out['load_average'][0]:.1f})")
    print(f"{'stage':7s} {'NLvib wall/cpu s':>17s} {'pts':>4s} | {'hbjax exact warm/cpu s':>22s} {'first s':>8s} "
          f"{'pts':>4s} {'ratio':>6s}")
    for stage in ("lo", "ref"):
        n, h = out["nlvib"][stage], out["hbjax"][f"{stage}/exact"]
        print(f"{stage:7s} {n['seconds']:8.2f}/{n['cpu_s']:<8.2f} {n['points']:4d} | {h['warm_s']:10.3f}/{h['warm_cpu_s']:<11.3f} "
              f"{h['first_s']:8.2f} {h['points']:4d} {n['seconds'] / h['warm_s']:6.0f}x")
    n = out["nlvib"]["peace"]
    print(f"{'peace':7s} {n['seconds']:8.2f}/{n['cpu_s']:<8.2f} {n['points']:4d} | (hbjax: the ref branch at PEACE's points)")
    print(f"\n{'stage/method':28s} {'points':>6s} {'max|dω/ω|':>10s} {'max|dD/D|':>10s}  (against NLvib's points)")
    for key, a in out["agreement"].items():
        print(f"{key:28s} {a['points']:6d} {a['max_rel_omega']:10.2e} {a['max_rel_D']:10.2e}"
              + (f"  ({a['failed_at_nlvib']} PEACE points not converged at NLvib, left out)" if a["failed_at_nlvib"] else ""))
    for a in out["agreement"].values():     # the per-point values served the AFT-vs-exact rows above
        a.pop("hbjax", None)
    OUT.write_text(json.dumps(out, indent=1) + "\n")
    print(f"\nwrote {OUT.relative_to(ROOT)}")


if __name__ == "__main__":
    main()
