"""Benchmark: the full Fig 7.5 stops maps (2 × 50 × 50 = 5000 steady states) solved as exact periodic orbits
(hb.studies.stops_map: shooting on the event-driven period map, balanced batches), constant load and varying load
(η = 0.5, δ = 90°), against plain NumPy/SciPy loops per simulation in the same run:

* ``numpy_thesis``: the thesis's method (§7.4.3) as a plain loop: closed-form slip phases, ``brentq`` on v' = 0,
  closed-form stick ends, marched from rest until the dissipation per cycle changes by < 0.01 % over two cycles
  (the accuracy the thesis reports), on a random subset of the grid;
* ``numpy_exact``: ``tests/coulomb_reference.py``, the independent event-driven march used by the tests, run until
  the state repeats to 1e-12 (the accuracy hbjax delivers), on a smaller subset; its stop counts and maxima are the
  agreement check.

It also times the three ways of batching the lanes on the low-Ω grid (re-queued chunks, ``lax.map`` over small
vmapped blocks, one vmapped batch), and with ``--bands`` measures the width of the one-stop bands between the
zero- and two-stop regions (bisection on the stop count, tol 1e-7 in Ω).

    .venv/bin/python benchmarks/bench_coulomb.py [--n 50] [--subset 200] [--exact-subset 12] [--bands] [--out DIR]

Prints a table and writes ``OUT/coulomb.json``.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from pathlib import Path

import numpy as np
from scipy.optimize import brentq

import hbjax  # noqa: F401
from hbjax.studies import coulomb as C
from hbjax.timeint.coulomb import shooting as CS

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests"))
import coulomb_reference


def numpy_steady_state(beta, omega, eta=0.0, delta=0.0, tol=1e-4, max_cycles=400, n_per=8):
    """Plain NumPy/SciPy loop of the thesis's method (ξ = 0): returns (stops, max|v|, W)."""
    T = 2 * math.pi / omega
    h = 2 * math.pi / (n_per * max(1.0, omega))
    A = 1.0 / (1.0 - omega**2)
    be = beta * eta
    n = lambda t: 1.0 + eta * math.sin(omega * t + delta)
    # sin θ ∓ βη sin(θ + δ) = R sin(θ ∓ α): forward (-), backward (+)
    rf, af = math.hypot(1 - be * math.cos(delta), be * math.sin(delta)), math.atan2(be * math.sin(delta), 1 - be * math.cos(delta))
    rb, ab = math.hypot(1 + be * math.cos(delta), be * math.sin(delta)), math.atan2(be * math.sin(delta), 1 + be * math.cos(delta))

    def seg(s, t0, v0):
        # v = a sin Ωt + b cos Ωt - sβ + c1 cos(t - t0) + c2 sin(t - t0), v(t0) = v0, v'(t0) = 0
        a, b = (1 - s * be * math.cos(delta)) * A, -s * be * math.sin(delta) * A
        c1 = v0 - a * math.sin(omega * t0) - b * math.cos(omega * t0) + s * beta
        c2 = -omega * (a * math.cos(omega * t0) - b * math.sin(omega * t0))
        v = lambda t: a * math.sin(omega * t) + b * math.cos(omega * t) - s * beta + c1 * math.cos(t - t0) + c2 * math.sin(t - t0)
        vd = lambda t: omega * (a * math.cos(omega * t) - b * math.sin(omega * t)) - c1 * math.sin(t - t0) + c2 * math.cos(t - t0)
        return v, vd

    def stick_end(t, v):
        cands = []
        if abs((beta + v) / rf) <= 1:
            base = af + math.asin((beta + v) / rf)
            cands.append((base + 2 * math.pi * math.ceil((omega * t - base) / (2 * math.pi)), 1))
        if abs((v - beta) / rb) <= 1:
            base = math.pi - math.asin((v - beta) / rb) - ab
            cands.append((base + 2 * math.pi * math.ceil((omega * t - base) / (2 * math.pi)), -1))
        if not cands:
            return math.inf, 0
        th, m = min(cands)
        return th / omega, m

    t, v, mode = 0.0, 0.0, 0
    te, me = stick_end(0.0, 0.0)
    W_hist, st_hist = [], []
    W, stops, vmax, vmax_last = 0.0, 1, 0.0, 0.0
    k, bound = 0, T
    while k < max_cycles:
        if mode == 0:
            if te > bound:
                t = bound
            else:
                t, mode = te, me
                f_v, f_vd = seg(mode, t, v)
        else:
            b = min(t + h, bound)
            a0 = t + 1e-6 * (b - t)  # v' = 0 (and often v'' = 0) at a segment start: bracket from just after it
            if mode * f_vd(b) <= 0 and mode * f_vd(a0) > 0:
                r = brentq(f_vd, a0, b, xtol=1e-13)
                vr = f_v(r)
                W += beta * n(0.5 * (t + r)) * abs(vr - v)
                t, v = r, vr
                vmax = max(vmax, abs(v))
                F = math.sin(omega * t) - v
                L = beta * n(t)
                mode = 1 if F > L else (-1 if F < -L else 0)
                if mode == 0:
                    te, me = stick_end(t, v)
                    stops += 1
                else:
                    f_v, f_vd = seg(mode, t, v)
            else:
                vb = f_v(b)
                W += beta * n(0.5 * (t + b)) * abs(vb - v)
                t, v = b, vb
                vmax = max(vmax, abs(v))
        if t >= bound:
            W_hist.append(W)
            st_hist.append(stops)
            k += 1
            if (k >= 4 and abs(W_hist[-1] - W_hist[-2]) <= tol * W_hist[-1] + 1e-13
                    and abs(W_hist[-2] - W_hist[-3]) <= tol * W_hist[-2] + 1e-13 and st_hist[-1] == st_hist[-2]):
                return stops, vmax_last, W
            W, stops, vmax_last, vmax = 0.0, 0, vmax, abs(v)
            bound = (k + 1) * T
    return stops, vmax, W


def timed(f, *a, **k):
    t0, c0 = time.perf_counter(), time.process_time()
    out = f(*a, **k)
    return out, time.perf_counter() - t0, time.process_time() - c0


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, default=50)
    ap.add_argument("--batch", type=int, default=256)
    ap.add_argument("--subset", type=int, default=200, help="points for the thesis-method NumPy loop")
    ap.add_argument("--exact-subset", type=int, default=12, help="points for the exact NumPy reference")
    ap.add_argument("--bands", action="store_true", help="measure the one-stop band widths (Fig 7.5b)")
    ap.add_argument("--no-batching", action="store_true", help="skip the batching comparison")
    ap.add_argument("--out", default="out/bench")
    a = ap.parse_args()
    load0 = os.getloadavg()
    betas = np.linspace(0.02, 0.98, a.n)
    grids = {"low": np.linspace(0.02, 0.1, a.n), "high": np.linspace(0.1, 1.5, a.n)}
    loads = {"constant": (0.0, 0.0), "varying": (0.5, math.pi / 2)}
    out = {"machine": {"cpu_count": os.cpu_count(), "load_average_start": [round(x, 2) for x in load0]}}

    # ---------------------------------------------------------------- hbjax: compile and warm up, then the full maps
    _, t_compile, _ = timed(C.stops_map, betas[:16], grids["low"][:16], batch=a.batch, progress=False)
    for w in grids.values():  # the same shapes once more: the small eager ops around the batches compile per shape
        C.stops_map(betas, w, batch=a.batch, progress=False)
    maps, rows = {}, []
    for lname, (eta, delta) in loads.items():
        tot_w, tot_c = 0.0, 0.0
        for gname, w in grids.items():
            m, tw, tc = timed(C.stops_map, betas, w, eta, delta, batch=a.batch, progress=False)
            maps[lname, gname] = m
            tot_w += tw
            tot_c += tc
        n_sims = sum(maps[lname, g].stops.size for g in grids)
        fails = {lname + "/" + g: {str(k): int(v) for k, v in zip(*np.unique(maps[lname, g].message[maps[lname, g].status != 0], return_counts=True))} for g in grids}
        rows.append(dict(load=lname, sims=n_sims, wall_s=round(tot_w, 3), cpu_s=round(tot_c, 3),
                         sims_per_s=round(n_sims / tot_w, 1), failures=fails,
                         max_residual=float(max(np.max(maps[lname, g].residual[maps[lname, g].status == 0]) for g in grids))))
    out["hbjax"] = rows
    out["compile_s"] = round(t_compile, 1)

    # ---------------------------------------------------------------- peers on random subsets of the same grids
    rng = np.random.default_rng(0)

    def subset(k):
        pts = []
        for lname in loads:
            for gname in grids:
                for _ in range(max(1, k // 4)):
                    pts.append((lname, gname, int(rng.integers(a.n)), int(rng.integers(a.n))))
        return pts

    pts = subset(a.subset)
    res_np, t_np, c_np = timed(lambda: [numpy_steady_state(betas[i], grids[g][j], *loads[ln]) for ln, g, i, j in pts])
    pts_x = subset(a.exact_subset)
    res_x, t_x, c_x = timed(lambda: [coulomb_reference.steady_state(betas[i], grids[g][j], *loads[ln])
                                     for ln, g, i, j in pts_x])
    agree = sum(int(maps[ln, g].stops[i, j]) == r["stops"] for (ln, g, i, j), r in zip(pts_x, res_x))
    dmax = max(abs(float(maps[ln, g].max_displacement[i, j]) - max(r["v_max"], -r["v_min"])) / max(r["v_max"], -r["v_min"])
               for (ln, g, i, j), r in zip(pts_x, res_x))
    agree_thesis = sum(int(maps[ln, g].stops[i, j]) == r[0] for (ln, g, i, j), r in zip(pts, res_np))
    out["numpy_thesis"] = dict(points=len(pts), wall_s=round(t_np, 2), cpu_s=round(c_np, 2),
                               sims_per_s=round(len(pts) / t_np, 2), stops_agree_with_hbjax=f"{agree_thesis}/{len(pts)}")
    out["numpy_exact"] = dict(points=len(pts_x), wall_s=round(t_x, 2), cpu_s=round(c_x, 2),
                              sims_per_s=round(len(pts_x) / t_x, 3), stops_agree_with_hbjax=f"{agree}/{len(pts_x)}",
                              max_rel_diff_max_displacement=dmax)
    for r in out["hbjax"]:
        r["speedup_vs_numpy_thesis_per_sim"] = round(r["sims_per_s"] / (len(pts) / t_np), 1)
        r["speedup_vs_numpy_exact_per_sim"] = round(r["sims_per_s"] / (len(pts_x) / t_x), 1)

    # ---------------------------------------------------------------- batching: which way is faster
    if not a.no_batching:
        B, W = np.meshgrid(betas, grids["low"], indexing="ij")
        o = CS.Options(regime="undamped")
        ways = {
            "queued chunks (batch 256, 64 steps, 2 host threads)": lambda: CS.solve_queued(B, W, options=o),
            "queued chunks (batch 256, 64 steps, 1 host thread)": lambda: CS.solve_queued(B, W, options=o, workers=1),
            "lax.map over blocks of 16": lambda: CS.solve_blocks(B, W, options=o, block=16),
            "lax.map over blocks of 128": lambda: CS.solve_blocks(B, W, options=o, block=128),
            "one vmapped batch (2500 lanes)": lambda: CS.solve_batch(B, W, options=o),
        }
        bt = {}
        for name, f in ways.items():
            _, tw1, _ = timed(f)  # first call compiles
            r, tw, tc = timed(f)
            st = np.asarray(r.status)
            bt[name] = dict(first_call_s=round(tw1, 1), warm_wall_s=round(tw, 3), warm_cpu_s=round(tc, 3),
                            failures=int(np.sum(st != 0)))
        out["batching_low_grid"] = bt

    # ---------------------------------------------------------------- one-stop band widths (constant load)
    if a.bands:
        out["one_stop_bands"] = band_widths(maps["constant", "high"])

    out["machine"]["load_average_end"] = [round(x, 2) for x in os.getloadavg()]
    print(f"{'':44s}{'sims':>6s}{'wall s':>9s}{'cpu s':>8s}{'sims/s':>10s}{'x numpy/sim':>13s}")
    for r in out["hbjax"]:
        print(f"{'hbjax periodic orbits, ' + r['load'] + ' load':44s}{r['sims']:6d}{r['wall_s']:9.2f}{r['cpu_s']:8.2f}"
              f"{r['sims_per_s']:10.1f}{r['speedup_vs_numpy_thesis_per_sim']:13.1f}")
    for key, label in (("numpy_thesis", "NumPy/SciPy loop, thesis criterion"), ("numpy_exact", "NumPy/SciPy exact reference")):
        r = out[key]
        print(f"{label:44s}{r['points']:6d}{r['wall_s']:9.2f}{r['cpu_s']:8.2f}{r['sims_per_s']:10.2f}{'':>13s}")
    for name, r in out.get("batching_low_grid", {}).items():
        print(f"  low grid, {name:40s} warm {r['warm_wall_s']:.2f} s wall, {r['warm_cpu_s']:.2f} s cpu")
    print(json.dumps(out))
    d = Path(a.out)
    d.mkdir(parents=True, exist_ok=True)
    (d / "coulomb.json").write_text(json.dumps(out, indent=1))


def band_widths(m):
    """Per β: bracket the 2 → 0 transition on the map (beside the commensurate line Ω = 1/2), then bisect."""
    rows = []
    for i, b in enumerate(m.beta):
        st, w = m.stops[i], m.omega
        j = next((j for j in range(len(st) - 1) if st[j] == 2 and np.any(st[j + 1:] == 0)
                  and np.all(st[j + 1: j + 1 + int(np.argmax(st[j + 1:] == 0))] <= 1)), None)
        if j is None:
            continue
        k = j + 1 + int(np.argmax(st[j + 1:] == 0))
        lo, hi = w[j], w[k]
        if lo < 0.5 < hi:
            if int(C.sweep(b, 0.5 - 1e-4).stops_per_cycle) == 0:
                hi = 0.5 - 1e-4
            else:
                lo = 0.5 + 1e-4
        rows.append((b, lo, hi))
    b, lo, hi = (np.array(x) for x in zip(*rows))
    (w21, w10, width), t, _ = timed(C.one_stop_band_widths, b, lo, hi, tol=1e-7)
    return dict(seconds=round(t, 1), beta=b.tolist(), omega_2to1=w21.tolist(), omega_1to0=w10.tolist(),
                width=width.tolist(), max_width=float(width.max()), beta_at_max=float(b[np.argmax(width)]))


if __name__ == "__main__":
    main()
