"""Structures at scale (issue 29): per-point cost of a friction-damped chain against its size and its number of
contacts, full HB model vs condensed onto the contacts vs Craig–Bampton reduced; the LU kernel by size; one Newton
iteration with many contacts against a bare LAPACK solve of the same size.

    nice -n 10 .venv/bin/python benchmarks/bench_structure.py [--quick] [--max-n 2048] [--out FILE]

**The problem** (the issue's "What was measured"): a fixed-free chain of n unit masses and unit springs, modal
damping ζ = 1 %, m Jenkins contacts to ground (k_d = 0.5) on the last m masses, a unit tip force, H = 5; Ω over
the first resonance, from 0.85 × the free structure's first frequency to 1.15 × the stuck one's. The slip forces
are 0.3 k_d × the stuck linear response of each contact at the stuck resonance, so every contact slips there
whatever n and m.

**How it measures.** One process; each FRF is called once to compile and then ``--repeat`` times (default 2),
the best wall time counts ("warm"); per point = warm / points. The full model runs to n = 64 over the whole
branch; at n = 128 it is capped at 40 points (marked "partial": a cost per point, not a branch); from 256 unknowns
it forms its Jacobian as a matrix (:class:`hbjax._structure.StructuredFRF`). Condensed:
``condense=True`` (what ``"auto"`` picks for these models); reduced: ``hb.reduce.craig_bampton`` with the contact
DOFs and the tip as the boundary and 8 fixed-interface modes, solved as a small full model. Accuracy: the peak
tip amplitude against the condensed branch's (condensed = full to 1e-10 is a test, tests/test_condense.py).
Growth exponents: least-squares slopes of log(per point) against log(n) (fixed contacts) and log(m) (fixed n).

Writes ``benchmarks/structure_results.json`` (with the date and the load average at start and end). No peer in the same run: the issue's own measurement of the full
model (2.3, 19.5, 111, 814 ms per point at n = 16 … 128) is the "before".
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np
import scipy.linalg as sl

jax.config.update("jax_enable_x64", True)

import hbjax as hb  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
H = 5
KD = 0.5
ZETA = 0.01


def chain(n: int, m: int, harmonics=H):
    """The chain model, its Ω range and the contact DOFs (module docstring)."""
    K = 2.0 * np.eye(n) - np.eye(n, k=1) - np.eye(n, k=-1)
    K[-1, -1] = 1.0
    M = np.eye(n)
    contacts = np.arange(n - m, n)
    free = hb.Model.from_matrices(M, K, damping_ratios=ZETA)
    Ks = K.copy()
    Ks[contacts, contacts] += KD
    w_free = np.sqrt(sl.eigh(K, M, eigvals_only=True, subset_by_index=[0, 0])[0])
    w_stuck = np.sqrt(sl.eigh(Ks, M, eigvals_only=True, subset_by_index=[0, 0])[0])
    f = np.zeros(n)
    f[-1] = 1.0
    C = np.asarray(free.C)
    x = np.linalg.solve(Ks - w_stuck**2 * M + 1j * w_stuck * C, f)
    slip = 0.3 * KD * np.abs(x[contacts])
    W = np.zeros((m, n))
    W[np.arange(m), contacts] = 1.0
    el = hb.elements.jenkins(W, kd=KD, slip_force=slip)
    model = hb.Model(M, C, K, f, (el,))
    return model, (0.85 * w_free, 1.15 * w_stuck), contacts


def timed(fn, repeat: int, cpu: list | None = None):
    """(output, best warm wall time); ``cpu`` gets the best warm CPU time of the process (all threads), which a
    loaded machine inflates far less than the wall time."""
    out = fn()                                   # compile
    best, best_cpu = np.inf, np.inf
    for _ in range(repeat):
        t, c = time.perf_counter(), time.process_time()
        out = fn()
        best, best_cpu = min(best, time.perf_counter() - t), min(best_cpu, time.process_time() - c)
    if cpu is not None:
        cpu.append(best_cpu)
    return out, best


def frf_row(n, m, kind, repeat, max_points=None):
    model, rng, contacts = chain(n, m)
    if kind == "reduced":
        red = hb.reduce.craig_bampton(model.M, model.K, list(contacts) + ([n - 1] if n - 1 not in contacts else []),
                                      8, C=model.C, force=model.force, elements=model.elements)
        call = lambda: hb.frf(red, rng, H, condense=False, max_points=max_points)   # noqa: E731
    else:
        call = lambda: hb.frf(model, rng, H, condense=(kind == "condensed"), max_points=max_points)  # noqa: E731
    t0 = time.perf_counter()
    cpu = []
    br, warm = timed(call, repeat, cpu)
    total = time.perf_counter() - t0
    if kind == "reduced":
        X = np.asarray(red.recover(br.X))
        basis = hb.HarmonicBasis(br.basis.harmonics, n, br.basis.n_time)
        amp = np.asarray(basis.harmonic_amplitude(X, n - 1, 1))
    else:
        amp = br.harmonic_amplitude(n - 1, 1)
    return {"n": n, "contacts": m, "kind": kind, "unknowns": (m if kind == "condensed" else
                                                               (red.n_dof if kind == "reduced" else n)) * (2 * H + 1),
            "points": int(br.n_points), "status": br.status.name, "partial": max_points is not None,
            "warm_s": warm, "per_point_ms": 1e3 * warm / max(br.n_points, 1),
            "cpu_per_point_ms": 1e3 * cpu[0] / max(br.n_points, 1), "first_call_s": total - repeat * warm,
            "peak_tip": float(amp.max()), "peak_omega": float(br.omega[int(np.argmax(amp))])}


def lu_rows(sizes, repeat=5):
    """The native LU kernel against LAPACK's (jax.scipy.linalg.lu_factor + lu_solve), same matrices."""
    from hbjax import _lu

    nat = jax.jit(_lu._native_factor_solve)

    @jax.jit
    def lap(J, b):
        lu, piv = jax.scipy.linalg.lu_factor(J)
        return lu, piv, jax.scipy.linalg.lu_solve((lu, piv), b)

    rng = np.random.default_rng(0)
    rows = []
    for n in sizes:
        J = jnp.asarray(rng.standard_normal((n, n)) + n * np.eye(n))
        b = jnp.asarray(rng.standard_normal(n))
        t = {}
        for name, f in (("native", nat), ("lapack", lap)):
            jax.block_until_ready(f(J, b))
            reps = max(3, int(2e7 / n**3))
            best = np.inf
            for _ in range(repeat):
                t0 = time.perf_counter()
                for _ in range(reps):
                    r = f(J, b)
                jax.block_until_ready(r)
                best = min(best, (time.perf_counter() - t0) / reps)
            t[name] = best
        rows.append({"n": n, "native_us": 1e6 * t["native"], "lapack_us": 1e6 * t["lapack"],
                     "ratio": t["native"] / t["lapack"]})
    return rows


def newton_iteration(n=200, m=100, harmonics=7, repeat=3):
    """One Newton iteration (residual + Jacobian + LU solve) of the uncondensed problem with m contacts on n DOFs
    (n·(2H+1) unknowns): the Jacobian as a matrix (:class:`hbjax._structure.StructuredFRF`, what hb.frf/hb.solve
    use from 256 unknowns) and by ``jax.jacfwd`` over every unknown (before), against a bare LAPACK solve of the
    same size in the same process; the pieces (residual, Jacobian) timed apart."""
    from hbjax._lu import factor_solve
    from hbjax._residual import make_basis
    from hbjax._solve import linear_guess
    from hbjax._structure import StructuredFRF

    model, rng, _ = chain(n, m, harmonics)
    basis = make_basis(model, harmonics)
    P = StructuredFRF(model, basis)
    om = 0.5 * (rng[0] + rng[1])
    z = 3.0 * linear_guess(model, basis, om)          # three times the free response: the contacts slip

    @jax.jit
    def structured(P, z):
        r, J, _ = P.value_and_jacobian(z, om, z)
        return factor_solve(J, r)[2]

    @jax.jit
    def jacobian_only(P, z):
        return P.value_and_jacobian(z, om, z)[1]

    @jax.jit
    def residual_only(P, z):
        return P.residual(z, om, z)

    @jax.jit
    def forward_mode(P, z):
        J, r = jax.jacfwd(lambda v: (P.residual(v, om, v),) * 2, has_aux=True)(z)
        return factor_solve(J[0] if isinstance(J, tuple) else J, r)[2]

    @jax.jit
    def bare(J, r):
        lu, piv = jax.scipy.linalg.lu_factor(J)
        return jax.scipy.linalg.lu_solve((lu, piv), r)

    k = basis.n_coef
    Jr = jnp.asarray(np.random.default_rng(1).standard_normal((k, k)) + k * np.eye(k))
    rr = jnp.ones(k)
    out = {}
    cases = (("lapack_solve", bare, (Jr, rr)), ("iteration", structured, (P, z)),
             ("jacobian", jacobian_only, (P, z)), ("residual", residual_only, (P, z)),
             ("iteration_jacfwd", forward_mode, (P, z)), ("lapack_solve_again", bare, (Jr, rr)))
    for name, f, args in cases:
        jax.block_until_ready(f(*args))
        best = np.inf
        for _ in range(repeat if name != "iteration_jacfwd" else 1):
            t0 = time.perf_counter()
            jax.block_until_ready(f(*args))
            best = min(best, time.perf_counter() - t0)
        out[name + "_s"] = best
        print(f"    {name}: {1e3 * best:.1f} ms", flush=True)
    lap = min(out["lapack_solve_s"], out["lapack_solve_again_s"])
    return {"n": n, "contacts": m, "H": harmonics, "unknowns": k, **out, "ratio": out["iteration_s"] / lap,
            "ratio_jacfwd": out["iteration_jacfwd_s"] / lap}


def alternated(ns=(128, 1024), rounds=5):
    """The issue's target (condensed chain, 8 contacts, defaults): n = 128 and n = 1024 called in turn in one
    process, ``rounds`` warm calls each (after one to compile), so that both see the same machine load; per point
    the wall and the CPU time (``time.process_time``, all threads) of every call, their medians and minima, and
    the load average. The ratio n = 1024 / n = 128 of the medians is the issue's "≤ 3×"."""
    cases = {}
    for n in ns:
        model, rng, _ = chain(n, 8)
        call = (lambda model=model, rng=rng: hb.frf(model, rng, H))   # noqa: E731  (condense="auto" picks it)
        br = call()
        assert br.info.get("condensed") is not None, "condense='auto' did not condense the chain"
        cases[n] = (call, br.n_points)
    wall = {n: [] for n in ns}
    cpu = {n: [] for n in ns}
    loads = []
    for _ in range(rounds):
        for n in ns:
            call, pts = cases[n]
            t, c = time.perf_counter(), time.process_time()
            call()
            wall[n].append(1e3 * (time.perf_counter() - t) / pts)
            cpu[n].append(1e3 * (time.process_time() - c) / pts)
            loads.append(os.getloadavg()[0])
    rows = [{"n": n, "points": cases[n][1], "wall_ms": wall[n], "cpu_ms": cpu[n],
             "wall_median_ms": float(np.median(wall[n])), "wall_min_ms": float(np.min(wall[n])),
             "cpu_median_ms": float(np.median(cpu[n])), "cpu_min_ms": float(np.min(cpu[n]))} for n in ns]
    a, b = rows[0], rows[-1]
    return {"rows": rows, "load": [min(loads), max(loads)],
            "ratio_wall_median": b["wall_median_ms"] / a["wall_median_ms"],
            "ratio_cpu_median": b["cpu_median_ms"] / a["cpu_median_ms"]}


def stability_rows(ns=(24, 1024), points=8):
    """``hb.stability`` on the condensed chain (8 contacts, H = 5): :class:`hbjax.HillArnoldi` (the default from
    256 DOFs) at ``points`` points of the branch, per point warm, against the dense :class:`hbjax.Hill` where it
    fits (n = 24: a 528-square companion matrix, per padded block of 32 points; n = 1024 would be 22 528-square);
    at n = 24 the largest distance of HillArnoldi's exponents to the dense spectrum's eigenvalues
    (hbjax._stability._hill.hill_eigen)."""
    from hbjax._stability._hill import full_basis, hill_eigen
    from hbjax.fourier import embed

    rows = []
    for n in ns:
        model, rng, _ = chain(n, 8)
        br = hb.frf(model, rng, H)
        idx = np.linspace(0, br.n_points - 1, points).astype(int)
        sub = br.replace(y=br.y[idx], tangent=br.tangent[idx], iterations=br.iterations[idx],
                         det_sign=br.det_sign[idx], events=())
        row = {"n": n, "points": points}
        methods = [("arnoldi", hb.HillArnoldi())] + ([("hill", hb.Hill())] if n <= 24 else [])
        for name, meth in methods:
            cpu = []
            out, wall = timed(lambda meth=meth: hb.stability(sub, method=meth, locate=False), 1, cpu)
            row[f"{name}_ms"] = 1e3 * wall / points
            row[f"{name}_cpu_ms"] = 1e3 * cpu[0] / points
            row[f"{name}_max_mu"] = float(np.abs(out.multipliers).max())
            if name == "arnoldi" and n <= 24:
                prob = sub.problem
                basis = full_basis(prob.basis, prob.model, None)
                err = 0.0
                for i in range(points):
                    X, om, m = prob.split(jnp.asarray(sub.y[i, :-1]), jnp.asarray(sub.y[i, -1]))
                    full = np.asarray(hill_eigen(m, basis, embed(prob.basis, basis, X), om)[0])
                    lam = np.asarray(out.info["exponents"][i])
                    err = max(err, float(np.abs(lam[:, None] - full[None]).min(axis=1).max() / float(om)))
                row["arnoldi_err_rel"] = err
        print(f"  {row}", flush=True)
        rows.append(row)
    return rows


def slope(x, y):
    return float(np.polyfit(np.log(x), np.log(y), 1)[0]) if len(x) > 1 else float("nan")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true",
                    help="full model at n = 16 and reduced to n = 64, 40 points each; contacts to 32 at n = 128")
    ap.add_argument("--max-n", type=int, default=1024, help="largest chain (default 1024)")
    ap.add_argument("--repeat", type=int, default=2, help="warm calls per FRF, the best counts (default 2)")
    ap.add_argument("--sections", default="target,lu,chain,contacts,stability,newton", help="comma list of sections to run")
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "structure_results.json"))
    args = ap.parse_args(argv)
    sections = set(args.sections.split(","))
    max_n = args.max_n
    res = {"cpu_count": os.cpu_count(), "H": H, "quick": args.quick, "load_start": os.getloadavg(),
           "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())}

    if "lu" in sections:
        res["lu"] = lu_rows([16, 32, 48, 64, 96, 128, 256, 512] + ([] if args.quick else [1024]))
        print("\nLU: native kernel vs LAPACK (factor + solve), best of 5")
        print(f"{'n':>5} {'native us':>10} {'LAPACK us':>10} {'native/LAPACK':>13}")
        for r in res["lu"]:
            print(f"{r['n']:>5} {r['native_us']:10.1f} {r['lapack_us']:10.1f} {r['ratio']:13.2f}")

    if "target" in sections:
        r = alternated()
        res["target"] = r
        print(f"\nTarget: condensed chain, 8 contacts, H = {H}, defaults; n = 128 and 1024 alternated, 5 warm calls "
              f"each; load {r['load'][0]:.1f}-{r['load'][1]:.1f}")
        print(f"{'n':>5} {'points':>6} {'wall med':>9} {'wall min':>9} {'cpu med':>8} {'cpu min':>8}  (ms per point)")
        for q in r["rows"]:
            print(f"{q['n']:>5} {q['points']:>6} {q['wall_median_ms']:9.2f} {q['wall_min_ms']:9.2f} "
                  f"{q['cpu_median_ms']:8.2f} {q['cpu_min_ms']:8.2f}")
        print(f"n = 1024 / n = 128 (medians): wall {r['ratio_wall_median']:.2f}, CPU {r['ratio_cpu_median']:.2f} "
              "(target <= 3); n = 1024 <= 20 ms per point")

    if "chain" in sections:
        rows = []
        ns = [n for n in (16, 32, 64, 128, 256, 512, 1024, 2048, 4096) if n <= max_n]
        for n in ns:
            for kind in ("condensed", "reduced", "full"):
                if kind == "full" and n > (16 if args.quick else 128):
                    continue
                if kind == "reduced" and n > (64 if args.quick else 256):
                    continue
                mp = 40 if (kind == "full" and n >= 128) or (args.quick and kind != "condensed") else None
                rows.append(frf_row(n, 8, kind, args.repeat, mp))
                print(f"  {rows[-1]}", flush=True)
        res["chain"] = rows
        cond = {r["n"]: r for r in rows if r["kind"] == "condensed"}
        print(f"\nChain, 8 contacts, H = {H}: per point (warm, best of {args.repeat})")
        print(f"{'n':>5} {'kind':>10} {'unknowns':>8} {'points':>6} {'ms/pt':>8} {'x cond':>7} {'peak tip':>10} "
              f"{'peak err':>9} {'first s':>8}")
        for r in rows:
            c = cond[r["n"]]
            print(f"{r['n']:>5} {r['kind']:>10} {r['unknowns']:>8} {r['points']:>6}{'*' if r['partial'] else ' '}"
                  f"{r['per_point_ms']:8.2f} {r['per_point_ms'] / c['per_point_ms']:7.2f} {r['peak_tip']:10.4g} "
                  f"{abs(r['peak_tip'] / c['peak_tip'] - 1):9.1e} {r['first_call_s']:8.1f}")
        for kind in ("condensed", "reduced", "full"):
            sel = [r for r in rows if r["kind"] == kind]
            res[f"exponent_n_{kind}"] = slope([r["n"] for r in sel], [r["per_point_ms"] for r in sel])
            print(f"growth exponent in n ({kind}): {res[f'exponent_n_{kind}']:.2f}")
        if 128 in cond and 1024 in cond:
            res["ratio_1024_128_condensed"] = cond[1024]["per_point_ms"] / cond[128]["per_point_ms"]
            print(f"condensed per point n = 1024 / n = 128: {res['ratio_1024_128_condensed']:.2f} (target <= 3); "
                  f"n = 1024: {cond[1024]['per_point_ms']:.1f} ms (target <= 20)")
        print("(* partial branch: 40 points; the issue's full model: 2.3, 19.5, 111, 814 ms at n = 16, 32, 64, 128)")

    if "contacts" in sections:
        n = 128 if args.quick else 512
        ms = [8, 16, 32] + ([] if args.quick else [64, 128, 256])
        rows = []
        for m in ms:   # from 64 contacts (704+ unknowns) a 20-point cost, from 256 (2816 unknowns) an 8-point one
            rows.append(frf_row(n, m, "condensed", args.repeat, 8 if m >= 256 else (20 if m >= 64 else None)))
            print(f"  {rows[-1]}", flush=True)
        res["contacts"] = rows
        res["exponent_contacts_condensed"] = slope(ms, [r["per_point_ms"] for r in rows])
        big = [r for r in rows if r["contacts"] >= 32]
        res["exponent_contacts_condensed_from_32"] = slope([r["contacts"] for r in big],
                                                           [r["per_point_ms"] for r in big])
        print(f"\nChain n = {n}, condensed: per point against the number of contacts")
        print(f"{'contacts':>8} {'unknowns':>8} {'points':>6} {'ms/pt':>8}")
        for r in rows:
            print(f"{r['contacts']:>8} {r['unknowns']:>8} {r['points']:>6}{'*' if r['partial'] else ' '}"
                  f"{r['per_point_ms']:8.2f}")
        print(f"growth exponent in contacts: {res['exponent_contacts_condensed']:.2f} (from 32 contacts: "
              f"{res['exponent_contacts_condensed_from_32']:.2f})")

    if "stability" in sections:
        res["stability"] = stability_rows()
        print(f"\nStability on the condensed chain (8 contacts, H = {H}), per point (warm, ms wall / CPU)")
        print(f"{'n':>5} {'HillArnoldi':>16} {'dense Hill':>16} {'err/omega':>10}")
        for r in res["stability"]:
            dense = f"{r['hill_ms']:7.1f}/{r['hill_cpu_ms']:7.1f}" if "hill_ms" in r else f"{'-':>15}"
            print(f"{r['n']:>5} {r['arnoldi_ms']:7.1f}/{r['arnoldi_cpu_ms']:7.1f} {dense:>16} "
                  f"{r.get('arnoldi_err_rel', float('nan')):10.1e}")

    if "newton" in sections:
        r = newton_iteration(200, 100, 7)
        res["newton"] = r
        print(f"\nOne Newton iteration, n = {r['n']}, {r['contacts']} contacts, H = {r['H']}, uncondensed, "
              f"{r['unknowns']} unknowns: {1e3 * r['iteration_s']:.1f} ms (Jacobian as a matrix; by jacfwd "
              f"{1e3 * r['iteration_jacfwd_s']:.1f} ms); bare LAPACK solve of that size: "
              f"{1e3 * r['lapack_solve_s']:.1f} ms; ratio {r['ratio']:.2f} (target <= 3; jacfwd "
              f"{r['ratio_jacfwd']:.2f})")

    res["load_end"] = os.getloadavg()
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    if out.exists() and sections != set(ap.get_default("sections").split(",")):
        # a subset of the sections: the others' stored results kept, this run's under "runs" by section
        old = json.loads(out.read_text())
        old.setdefault("runs", {}).update({s: {k: res[k] for k in ("date", "load_start", "load_end")}
                                           for s in sections})
        res = {**old, **{k: v for k, v in res.items() if k not in ("date", "load_start", "load_end", "quick")}}
    out.write_text(json.dumps(res, indent=1))
    print(f"\nwrote {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
