"""Benchmark of hb.studies.optimise: accuracy, evaluation counts and time, each case in a fresh process.

Cases: the tuned-mass damper min–max (2 parameters, 2 peaks; reference: the closed-form H∞ optimum of
Nishihara & Asami 2002) and the Griffin damper β_opt (1 parameter; reference: the best point of a dense
41-point β sweep, each point its own continuation and exact peak, run as the peer in the same run). Each case
is run cold (imports and compilation included) and then warm (a second call in the same process).

``--tree DIR`` adds the same cases run from another checkout (PYTHONPATH=DIR), e.g. a worktree of the
previous commit, side by side. Writes benchmarks/results/optimise.json and prints a table.

    python benchmarks/bench_optimise.py [--tree ../main] [--no-sweep]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

DRIVER = r'''
import json, sys, time, warnings
t0 = time.perf_counter()
import numpy as np
import hbjax as hb
case = sys.argv[1]
out = {"case": case}
if case == "tmd":
    try:
        from hbjax.models.tmd import den_hartog, nishihara_asami, tuned_mass_damper
    except ImportError:  # before hbjax.models.tmd
        from hbjax.studies.optimise import den_hartog, nishihara_asami, tuned_mass_damper
    mu = 0.05
    f0, z0 = den_hartog(mu)
    f_na, z_na, H_na = nishihara_asami(mu)
    run = lambda: hb.studies.optimise(tuned_mass_damper(mu=mu, f=f0, zeta=z0), params=("f", "zeta"), omega=(0.6, 1.4),
                                      harmonics=1, measure="h1", temperatures=(1e-2,), max_points=1500, ds_max=0.5)
    ref = {"f": f_na, "zeta": z_na, "value": H_na}
elif case == "griffin":
    base = hb.models.griffin(kd_over_k=1.5, zeta=0.1, beta=1.0, eta=0.0, delta=0.0)
    run = lambda: hb.studies.optimise(base, params=("beta",), omega=(0.5, 2.5), harmonics=1, measure="h1",
                                      bounds={"beta": (0.5, 3.0)})
    ref = None
elif case == "sweep":
    base = hb.models.griffin(kd_over_k=1.5, zeta=0.1, beta=1.0, eta=0.0, delta=0.0)
    betas = np.linspace(0.9, 1.3, 41)
    def run():
        models = [base.with_params(beta=float(b)) for b in betas]
        branches = hb.frf(models, omega=(0.5, 2.5), harmonics=1)
        v = np.array([float(hb.studies.peak(m, omega=(0.5, 2.5), harmonics=1, measure="h1", branch=br).amplitude)
                      for m, br in zip(models, branches)])
        return {"beta": float(betas[np.argmin(v)]), "value": float(v.min()), "frf_evaluations": len(betas)}
with warnings.catch_warnings():
    warnings.simplefilter("ignore")
    t1 = time.perf_counter(); r = run(); cold = time.perf_counter() - t1
    t1 = time.perf_counter(); r = run(); warm = time.perf_counter() - t1
out.update(process_s=time.perf_counter() - t0, cold_s=cold, warm_s=warm)
if case == "sweep":
    out.update(r)
else:
    out.update(params=r.params, value=r.value, n_evaluations=r.n_evaluations, frf_evaluations=r.frf_evaluations,
               converged=r.converged, message=r.message, check=r.check)
    if ref:
        out["error"] = {k: (r.params[k] if k in r.params else r.value) - v for k, v in ref.items()}
print(json.dumps(out))
'''


def run_case(case: str, tree: Path) -> dict:
    env = {**os.environ, "PYTHONPATH": str(tree)}
    t0 = time.perf_counter()
    # cwd = the tree: `python -c` puts the working directory first on sys.path, before PYTHONPATH
    p = subprocess.run([sys.executable, "-c", DRIVER, case], env=env, cwd=tree, capture_output=True, text=True,
                       timeout=1800)
    if p.returncode != 0:
        raise RuntimeError(f"{case} from {tree} failed:\n{p.stderr[-3000:]}")
    out = json.loads(p.stdout.strip().splitlines()[-1])
    out.update(tree=str(tree), wall_s=time.perf_counter() - t0)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--tree", action="append", default=[], help="another checkout to run side by side")
    ap.add_argument("--no-sweep", action="store_true", help="skip the dense-sweep peer")
    args = ap.parse_args()
    load = os.getloadavg()
    rows = []
    for tree in [ROOT] + [Path(t).resolve() for t in args.tree]:
        for case in ("tmd", "griffin"):
            rows.append(run_case(case, tree))
    if not args.no_sweep:
        rows.append(run_case("sweep", ROOT))
    print(f"load average at start {load[0]:.2f}, at end {os.getloadavg()[0]:.2f}")
    print(f"{'case':8s} {'tree':28s} {'cold s':>8s} {'warm s':>8s} {'evals':>6s} {'FRFs':>5s}  result")
    for r in rows:
        res = (f"beta = {r['beta']:.7f}, peak {r['value']:.10f}" if "beta" in r else
               f"{r.get('params')}, value {r['value']:.12f}, error {r.get('error')}")
        print(f"{r['case']:8s} {Path(r['tree']).name:28s} {r['cold_s']:8.2f} {r['warm_s']:8.3f} "
              f"{r.get('n_evaluations', '-')!s:>6s} {r['frf_evaluations']:>5d}  {res}")
    out = ROOT / "benchmarks" / "results"
    out.mkdir(parents=True, exist_ok=True)
    (out / "optimise.json").write_text(json.dumps({"load_start": load, "rows": rows}, indent=2))


if __name__ == "__main__":
    main()
