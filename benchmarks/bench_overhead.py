"""The engine's overhead per point: ``hb.frf`` on the Duffing FRF (H = 5) against a minimal compiled PALC loop in
the same process (issue 28).

**The problem.** ẍ + 2ζẋ + x + γx³ = F cos ωt, ζ = 0.05, γ = 0.5, F = 0.1, ω from 0.5 to 2, H = 5 (the problem of
``bench_duffing.py``).

**The minimal loop** (:func:`minimal_frf`, about 60 lines): the same HB residual (``hb.hb_residual``, the same
AFT), the Jacobian by ``jax.jacfwd`` and a dense ``jnp.linalg.solve``, Keller's pseudo-arclength in unscaled
unknowns with the secant predictor and a fixed step, all in one ``lax.while_loop`` (one corrector per iteration)
and one compiled call. It has no events, no chunks, no step control, no closure test, no scaled arclength: what is
left when the engine's bookkeeping is taken away. Its step is chosen so that both curves reach ω = 2 through the
two folds (the minimal loop, with fewer means, takes more points).

**Measured.** The median and the minimum of ``--repeats`` warm calls of each (after one call that compiles), the
median CPU time of the process per call (less sensitive to other processes on a shared machine than wall time),
the points each returns, and per point: ``µs/point = time / points``; the ratios engine / minimal per point; the
kernels of the compiled chunk program (:func:`chunk_kernels`). Both
FRFs are checked against each other: the largest amplitude agrees to 1e-3 (the curves sample the peak at other
points). Prints a table and writes ``benchmarks/results/overhead.json``.

``python benchmarks/bench_overhead.py [--repeats 15] [--out benchmarks/results/overhead.json]``
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time
from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np

import hbjax as hb

ZETA, GAMMA, FORCE, OMEGA, H = 0.05, 0.5, 0.1, (0.5, 2.0), 5


def minimal_frf(model, basis, omega=OMEGA, ds=0.02, max_points=400, tol=1e-10, max_iter=12):
    """The minimal PALC loop: points y = [X, ω] (``max_points`` rows, ``n`` of them filled) from the linear
    response at ω_min to ω_max. Unscaled arclength, secant predictor (tangent from the bordered Jacobian at the
    start), fixed step ``ds``, Newton on [R; tᵀ(y − y_p)] with ``jax.jacfwd`` and a dense solve."""
    lo, hi = omega

    def R(y):
        return hb.hb_residual(model, basis, y[:-1], y[-1])

    J = jax.jacfwd(R)

    def corrector(y_p, t):
        def body(c):
            y, _, k = c
            r = jnp.concatenate([R(y), (t @ (y - y_p))[None]])
            A = jnp.concatenate([J(y), t[None]], axis=0)
            dy = jnp.linalg.solve(A, r)
            return y - dy, jnp.max(jnp.abs(r)), k + 1

        y, err, k = jax.lax.while_loop(lambda c: (c[1] > tol) & (c[2] < max_iter), body, (y_p, jnp.inf, 0))
        return y, err <= tol

    def tangent(y, t_old):
        A = jnp.concatenate([J(y), t_old[None]], axis=0)
        t = jnp.linalg.solve(A, jnp.zeros(y.shape[0]).at[-1].set(1.0))
        t = t / jnp.linalg.norm(t)
        return jnp.where(t @ t_old < 0, -t, t)

    @jax.jit
    def run(y0):
        e = jnp.zeros(y0.shape[0]).at[-1].set(1.0)
        # the start: Newton at fixed ω = lo
        y0, _ = corrector(y0, e)
        t0 = tangent(y0, e)
        Y = jnp.zeros((max_points, y0.shape[0])).at[0].set(y0)

        def cond(c):
            y, _, _, n, ok = c
            return ok & (y[-1] < hi) & (n < max_points)

        def body(c):
            y, t, Y, n, _ = c
            y_new, ok = corrector(y + ds * t, t)
            t_new = tangent(y_new, t)
            return y_new, t_new, Y.at[n].set(y_new), n + 1, ok

        _, _, Y, n, ok = jax.lax.while_loop(cond, body, (y0, t0, Y, 1, True))
        return Y, n, ok

    X0 = np.asarray(hb.solve(model, omega=lo, harmonics=basis.harmonics).X)  # the start's guess
    y0 = jnp.concatenate([jnp.asarray(X0), jnp.asarray([lo])])
    return lambda: run(y0)


_FREE = ("parameter", "constant", "get-tuple-element", "tuple", "bitcast")


def chunk_kernels(model, basis):
    """Kernels of the compiled chunk program (``hbjax._continuation._palc.run_chunk``, Duffing H = 5): the
    instructions of every computation that runs as thunks (not inside a fusion), parameters, constants, tuples and
    bitcasts left out; a static proxy of the XLA thunks launched per continuation step (the loop body, Newton's
    loop inside it, the switch's branches)."""
    import re

    from hbjax._continuation import _driver as C
    from hbjax._continuation._palc import LoopConfig, make_settings
    from hbjax._solve import linear_guess

    problem = hb.ForcedFRF(model, basis)
    y0 = jnp.append(linear_guess(model, basis, OMEGA[0]), OMEGA[0])
    state = C._start_state(problem, np.asarray(y0), 1.0, hb.PALC().ds, None, 2)
    text = C._chunk_one.lower(problem, state, make_settings(hb.PALC(), OMEGA), LoopConfig()).compile().as_text()
    fused = set(re.findall(r"calls=%?([\w.\-]+)", " ".join(ln for ln in text.splitlines() if " fusion(" in ln)))
    count, name = 0, None
    for line in text.splitlines():
        head = re.match(r"^(?:ENTRY )?%?([\w.\-]+) .*\{$", line)
        if head:
            name = head.group(1)
            continue
        if name is None or name in fused or name.startswith("fused") or "=" not in line:
            continue
        op = re.search(r"= \S+ ([\w\-]+)\(", line)
        if op and op.group(1) not in _FREE:
            count += 1
    return count


def _timed(fn, repeats):
    fn()  # compile
    out, ts, cpu = None, [], []
    for _ in range(repeats):
        t, c = time.perf_counter(), time.process_time()
        out = fn()
        jax.block_until_ready(out)
        ts.append(time.perf_counter() - t)
        cpu.append(time.process_time() - c)
    return out, (ts, cpu)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--repeats", type=int, default=15)
    p.add_argument("--out", default=str(Path(__file__).parent / "results" / "overhead.json"))
    p.add_argument("--label", default="", help="a name for this run in the JSON (e.g. the commit)")
    a = p.parse_args(argv)

    model = hb.models.duffing(zeta=ZETA, gamma=GAMMA, force=FORCE)
    basis = hb.make_basis(model, H)

    branch, t_engine = _timed(lambda: hb.frf(model, omega=OMEGA, harmonics=H, warn=False), a.repeats)
    (Y, n, ok), t_min = _timed(minimal_frf(model, basis), a.repeats)
    n = int(n)
    Y = np.asarray(Y)[:n]
    if not bool(ok) or Y[-1, -1] < OMEGA[1]:
        raise SystemExit(f"the minimal loop stopped early at ω = {Y[-1, -1]:.4f} ({n} points)")
    inside = (Y[:, -1] >= OMEGA[0]) & (Y[:, -1] <= OMEGA[1])
    n_min = int(inside.sum())
    n_eng = int(branch.n_points)
    amp_eng = float(np.max(branch.amplitude(0)))
    amp_min = float(np.max(np.abs(np.einsum("tr,mr->mt", basis.synthesis(np.linspace(0, 2 * np.pi, 256,
                                                                                            endpoint=False)),
                                            Y[inside, :-1]))))
    if abs(amp_eng - amp_min) > 1e-3 * amp_eng:
        raise SystemExit(f"the two FRFs disagree: max amplitude {amp_eng:.6f} (hb.frf) vs {amp_min:.6f} (minimal)")

    rows = []
    for name, (ts, cpu), pts in (("hb.frf", t_engine, n_eng), ("minimal loop", t_min, n_min)):
        med, best, cpu_med = float(np.median(ts)), float(np.min(ts)), float(np.median(cpu))
        rows.append(dict(name=name, points=pts, median_s=med, min_s=best, cpu_median_s=cpu_med,
                         us_per_point_median=1e6 * med / pts, us_per_point_min=1e6 * best / pts,
                         cpu_us_per_point_median=1e6 * cpu_med / pts))
    kernels = chunk_kernels(model, basis)
    ratio_med = rows[0]["us_per_point_median"] / rows[1]["us_per_point_median"]
    ratio_min = rows[0]["us_per_point_min"] / rows[1]["us_per_point_min"]
    ratio_cpu = rows[0]["cpu_us_per_point_median"] / rows[1]["cpu_us_per_point_median"]

    print(f"Duffing H = {H}, ω in {OMEGA}, {a.repeats} warm calls each, load {os.getloadavg()[0]:.1f}")
    print(f"{'':14s} {'points':>7s} {'median ms':>10s} {'min ms':>8s} {'µs/pt med':>10s} {'µs/pt min':>10s} "
          f"{'CPU µs/pt':>10s}")
    for r in rows:
        print(f"{r['name']:14s} {r['points']:7d} {1e3 * r['median_s']:10.3f} {1e3 * r['min_s']:8.3f} "
              f"{r['us_per_point_median']:10.1f} {r['us_per_point_min']:10.1f} {r['cpu_us_per_point_median']:10.1f}")
    print(f"engine / minimal per point: {ratio_med:.2f} (wall medians), {ratio_min:.2f} (wall minima), "
          f"{ratio_cpu:.2f} (CPU medians); "
          f"max amplitude {amp_eng:.6f} vs {amp_min:.6f}")
    print(f"kernels of the compiled chunk program (outside fusions): {kernels}")

    out = Path(a.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps({
        "label": a.label, "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
        "machine": {"cpu": platform.processor() or platform.machine(), "nproc": os.cpu_count(),
                    "load": os.getloadavg()[0], "jax": jax.__version__},
        "problem": {"zeta": ZETA, "gamma": GAMMA, "force": FORCE, "omega": OMEGA, "harmonics": H},
        "rows": rows, "chunk_kernels": kernels, "ratio_per_point_median": ratio_med, "ratio_per_point_cpu": ratio_cpu, "ratio_per_point_min": ratio_min,
        "max_amplitude": {"hb.frf": amp_eng, "minimal": amp_min}}, indent=1))
    print(f"written: {out}")
    return rows, ratio_med, ratio_min, ratio_cpu


if __name__ == "__main__":
    main()
