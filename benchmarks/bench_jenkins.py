"""Jenkins friction element benchmark (issue 12), every number against a peer measured in the same run.

1. **One evaluation**: the compiled HB residual, and the residual with its forward-mode Jacobian from one
   forward pass (``jacfwd(..., has_aux=True)``, as ``hb.Newton`` evaluates them) at H = 7 (one DOF, a slipping
   point of the Griffin damper k_d/k = 1, ζ = 0.01, β = 1 at ω = 1.2), exact element (η = 0 and η = 0.9) and
   AFT (N = 256), against the Duffing residual + Jacobian at H = 7 (µs per evaluation inside one compiled
   loop of 100, median of 7).
2. **FRF cost per point**: warm ``hb.frf`` of the Griffin damper (η = 0, ω 0.7 → 1.8, H = 7, β = 0.4, 1, 2;
   exact and AFT N = 256) against the Duffing FRF at H = 7 (ζ = 0.05, γ = 0.5, F = 0.1, ω 0.5 → 2):
   whole-FRF seconds (best of ``--repeat`` warm calls, the seven FRFs called in turn in each round), points,
   ms/point, and the ratio of per-point costs.
3. **NLvib** (Krack & Gross, MATLAB, run under GNU Octave) for the same three FRFs (AFT, N = 2^8, its own
   arc-length continuation; ``benchmarks/peers/nlvib_frf_driver.py``, needs ``$NLVIB_DIR``): warm seconds (best
   of ``--nlvib-warm`` continuations after the first in one Octave session), points, and NLvib / hbjax for the
   whole FRF.
4. **Compile time of a Griffin branch program**: a fresh process with JAX's persistent cache off; first
   ``hb.frf`` call minus a warm one (tracing + lowering + XLA compilation of every program of the branch),
   with hbjax's XLA compile options and with XLA's defaults (``HBJAX_XLA_OPTIONS=0``), side by side.
5. **``hbjax demo``** (the thesis Fig 8.3 family) twice with one fresh ``HBJAX_CACHE_DIR``: the second run is
   the filled-cache time.
6. **Thesis Fig 8.7 as one batched call**: 60 β (0.1 → 10, log-spaced) × 3 loading cases (η = 0; η = 0.9 in
   phase, δ = 0; η = 0.9 in quadrature, δ = 90°), k_d/k = 1.5, ζ = 0.1, H = 5, full FRFs ω 0.2 → 2.5 as one
   ``hb.studies.griffin.frf_family`` call (180 lanes): first call and warm call, seconds and points.

Usage: ``python benchmarks/bench_jenkins.py [--repeat 2] [--no-nlvib] [--no-demo]``. Prints a table and writes
``benchmarks/results/jenkins.json``. Report the machine load (``uptime``) with the numbers.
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

import jax
import jax.numpy as jnp
import numpy as np

import hbjax as hb

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
H = 7
OMEGA = (0.7, 1.8)
BETAS = (0.4, 1.0, 2.0)


def griffin(beta=1.0, eta=0.0, method="exact"):
    return hb.models.griffin(kd_over_k=1.0, zeta=0.01, beta=beta, eta=eta, delta=np.pi / 2, method=method,
                             n_samples=256 if method == "aft" else None)


def duffing():
    return hb.models.duffing(0.05, 0.5, 0.1)


def eval_cost(model, omega=1.2, n=100):
    """(µs residual, µs residual + Jacobian) of one evaluation at the HB solution at ω, inside one compiled
    sequential loop over n slightly different points (``lax.map``), so Python dispatch is not counted."""
    basis = hb.make_basis(model, H)
    x = jnp.asarray(hb.solve(model, omega, H).X)
    xs = x[None] * (1.0 + 1e-9 * jnp.arange(n))[:, None]
    R = lambda v: hb.hb_residual(model, basis, v, omega)
    out = []
    def value_and_jacobian(v):                    # as hb.Newton takes them: one forward pass gives both
        J, r = jax.jacfwd(lambda u: (lambda q: (q, q))(R(u)), has_aux=True)(v)
        return r, J

    for f in (R, value_and_jacobian):
        g = jax.jit(lambda xs, f=f: jax.lax.map(f, xs))
        jax.block_until_ready(g(xs))
        ts = []
        for _ in range(7):
            t0 = time.perf_counter()
            jax.block_until_ready(g(xs))
            ts.append((time.perf_counter() - t0) / n)
        out.append(float(np.median(ts)) * 1e6)
    return out


def frf_costs(cases, repeat):
    """{name: (best warm seconds, points, first-call seconds, status)} of whole FRFs at H = 7, ``cases`` {name:
    (model, ω range)}: each is called once cold, then ``repeat`` rounds call every case once in turn, so that the
    per-point ratios compare FRFs measured in the same minutes of a machine whose speed drifts."""
    def run(model, omega):
        t0 = time.perf_counter()
        b = hb.frf(model, omega=omega, harmonics=H, warn=False)
        return time.perf_counter() - t0, b

    out = {}
    for name, (model, omega) in cases.items():
        first, b = run(model, omega)
        out[name] = [np.inf, int(len(b.omega)), first, str(b.status.name)]
    for _ in range(repeat):
        for name, (model, omega) in cases.items():
            out[name][0] = min(out[name][0], run(model, omega)[0])
    return {k: tuple(v) for k, v in out.items()}


COMPILE_SCRIPT = r"""
import collections, time, jax
jax.config.update("jax_enable_compilation_cache", False)
phases = collections.Counter()
timing = [False]
def listen(event, seconds, **kw):
    if timing[0]:
        phases[event.rsplit("/", 1)[-1]] += seconds
jax.monitoring.register_event_duration_secs_listener(listen)
import numpy as np, hbjax as hb
m = hb.models.griffin(kd_over_k=1.0, zeta=0.01, beta=1.0, eta=0.0)
hb.frf(hb.models.duffing(), omega=(0.5, 2.0), harmonics=1, warn=False)    # the engine's own first-call costs
timing[0] = True
t0 = time.perf_counter(); hb.frf(m, omega=(0.7, 1.8), harmonics=7, warn=False); t1 = time.perf_counter()
timing[0] = False
hb.frf(m, omega=(0.7, 1.8), harmonics=7, warn=False); t2 = time.perf_counter()
print((t1 - t0) - (t2 - t1), t2 - t1, phases["jaxpr_trace_duration"], phases["backend_compile_duration"])
"""


def compile_time():
    """First call minus warm call in a fresh process, with hbjax's XLA options (``hbjax/_jit.py``) and with
    XLA's defaults (``HBJAX_XLA_OPTIONS=0``); also the tracing and XLA-compile parts of the first call."""
    out_all = {}
    for label, flag in (("hbjax_options", "1"), ("xla_defaults", "0")):
        env = dict(os.environ, PYTHONPATH=str(ROOT), HBJAX_XLA_OPTIONS=flag)
        out = subprocess.run([sys.executable, "-c", COMPILE_SCRIPT], capture_output=True, text=True, env=env)
        if out.returncode:
            out_all[label] = {"error": out.stderr[-800:]}
            continue
        c, w, tr, xla = (float(v) for v in out.stdout.split()[-4:])
        out_all[label] = {"compile_s": c, "warm_s": w, "trace_s": tr, "xla_compile_s": xla}
    return out_all


def demo_time():
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    with tempfile.TemporaryDirectory() as tmp:
        env["HBJAX_CACHE_DIR"] = str(Path(tmp) / "cache")
        walls = []
        for k in range(2):
            t0 = time.perf_counter()
            out = subprocess.run([sys.executable, "-m", "hbjax.cli", "demo", "--out", str(Path(tmp) / f"out{k}")],
                                 capture_output=True, text=True, env=env)
            walls.append(time.perf_counter() - t0)
            if out.returncode:
                return {"error": out.stderr[-800:]}
    return {"first_s": walls[0], "filled_cache_s": walls[1]}


def fig87_batched():
    from hbjax.thesis.ch8_griffin.study import frf_family
    cases = ((0.0, 0.0), (0.9, 0.0), (0.9, np.pi / 2))
    models = [hb.models.griffin(kd_over_k=1.5, zeta=0.1, beta=b, eta=e, delta=d)
              for e, d in cases for b in np.geomspace(0.1, 10.0, 60)]
    walls = []
    for _ in range(2):
        t0 = time.perf_counter()
        branches = frf_family(models, (0.2, 2.5), 5, warn=False)
        walls.append(time.perf_counter() - t0)
    return {"lanes": len(models), "first_s": walls[0], "warm_s": walls[1],
            "points": int(sum(len(b.omega) for b in branches)), "ok": int(sum(bool(b.ok) for b in branches))}


def nlvib(beta, ds, warm):
    if not os.environ.get("NLVIB_DIR"):
        return {"error": "NLVIB_DIR not set"}
    out = subprocess.run([sys.executable, str(HERE / "peers" / "nlvib_frf_driver.py"), str(H), str(OMEGA[0]),
                          str(OMEGA[1]), str(ds), "1", str(beta), "0.01", "256", str(warm)], capture_output=True,
                         text=True)
    try:
        res = json.loads(out.stdout.strip().splitlines()[-1])
    except (IndexError, json.JSONDecodeError):
        return {"error": out.stderr[-800:]}
    return {k: res[k] for k in ("points", "seconds", "first_s")} if "error" not in res else res


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=2)
    ap.add_argument("--nlvib-ds", type=float, default=0.05)
    ap.add_argument("--nlvib-warm", type=int, default=3)
    ap.add_argument("--no-nlvib", action="store_true")
    ap.add_argument("--no-demo", action="store_true")
    ap.add_argument("--no-compile", action="store_true")
    ap.add_argument("--no-fig87", action="store_true")
    a = ap.parse_args()
    res = {"load_before": os.getloadavg()}

    ev = {"duffing": eval_cost(duffing()), "exact": eval_cost(griffin()), "exact_eta0.9": eval_cost(griffin(eta=0.9)),
          "aft256": eval_cost(griffin(method="aft"))}
    res["eval_us"] = ev
    print(f"one evaluation at H = {H} (µs)          residual   residual+Jacobian   ×Duffing (R+J)")
    for k, (r, rj) in ev.items():
        print(f"  {k:14s}                    {r:8.1f}   {rj:8.1f}            {rj / ev['duffing'][1]:6.1f}")

    cases = {"duffing": (duffing(), (0.5, 2.0))}
    cases |= {(beta, method): (griffin(beta, method=method), OMEGA) for beta in BETAS for method in ("exact", "aft")}
    costs = frf_costs(cases, a.repeat)
    dw, dn, _, _ = costs["duffing"]
    res["duffing_frf"] = {"seconds": dw, "points": dn}
    print(f"\nDuffing FRF H = {H}: {dw:.3f} s, {dn} points, {1e3 * dw / dn:.3f} ms/point")
    rows = []
    for beta in BETAS:
        row = {"beta": beta}
        for method in ("exact", "aft"):
            w, n, first, status = costs[beta, method]
            row[method] = {"seconds": w, "points": n, "first_s": first, "status": status,
                           "per_point_vs_duffing": (w / n) / (dw / dn)}
        if not a.no_nlvib:
            row["nlvib"] = nlvib(beta, a.nlvib_ds, a.nlvib_warm)
        rows.append(row)
    res["griffin_frf"] = rows
    print(f"\nGriffin FRF (k_d/k = 1, ζ = 0.01, H = {H}, ω {OMEGA[0]} → {OMEGA[1]}), warm, best of {a.repeat}")
    print("  β    method  seconds  points  ms/point  ×Duffing/point   NLvib s (points)   NLvib/hbjax")
    for row in rows:
        nl = row.get("nlvib", {})
        for method in ("exact", "aft"):
            r = row[method]
            nls = f"{nl['seconds']:8.2f} ({nl['points']:4d})   {nl['seconds'] / r['seconds']:8.1f}" if "seconds" in nl else ""
            print(f"  {row['beta']:<4} {method:6s} {r['seconds']:8.3f} {r['points']:7d} {1e3 * r['seconds'] / r['points']:9.3f}"
                  f"  {r['per_point_vs_duffing']:10.2f}       {nls}")
    if not a.no_compile:
        res["compile"] = compile_time()
        print("\nGriffin branch program, first call minus warm (cache off), s:")
        for label, r in res["compile"].items():
            print(f"  {label:14s} " + ("  ".join(f"{k} {v:.2f}" for k, v in r.items()) if "error" not in r else r["error"]))
    if not a.no_demo:
        res["demo"] = demo_time()
        print(f"hbjax demo: {res['demo']}")
    if not a.no_fig87:
        res["fig87_batched"] = fig87_batched()
        print(f"Fig 8.7 as one batched call (60 β × 3 loads, H = 5): {res['fig87_batched']}")
    res["load_after"] = os.getloadavg()
    print(f"load average before {res['load_before']}, after {res['load_after']}")
    d = HERE / "results"
    d.mkdir(exist_ok=True)
    (d / "jenkins.json").write_text(json.dumps(res, indent=1))


if __name__ == "__main__":
    main()
