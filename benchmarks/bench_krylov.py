"""Newton's linear solve at scale (issue 29, item 5): LAPACK's blocked LU of the whole Jacobian against GMRES with
the harmonic-block preconditioner (``hb.Newton(linear_solver="gmres")``, :mod:`hbjax._krylov`), one Newton iteration
of the uncondensed many-contacts chain, same process.

    nice -n 15 .venv/bin/python benchmarks/bench_krylov.py [--sizes 200 667 1333] [--repeat 2] [--out FILE]

**The problem**: ``benchmarks/bench_structure.py``'s chain (n unit masses and springs, ζ = 1 %, Jenkins contacts
to ground, k_d = 0.5, tip force) at H = 7 (15 rows per DOF), with m = n/2 contacts (the issue's "many contacts, no
condensation possible" case is n = 200, m = 100: 3 000 unknowns; n = 667 and 1 333 give ~10 000 and ~20 000), at
the middle of its Ω range and three times the free linear response (every contact slips: GMRES has the
inter-harmonic coupling of half the DOFs to resolve). The Jacobian is formed as a matrix
(:class:`hbjax._structure.StructuredFRF`), as hb.solve does from 256 unknowns.

**What is timed** (best of ``--repeat`` warm calls after a compiling one): ``jacobian`` (residual + J, common to
both), ``lu`` (``jax.scipy.linalg.lu_factor`` + ``lu_solve``, what ``linear_solver="lu"`` runs at this size),
``gmres`` (the blocks' LU + preconditioned GMRES to rtol 1e-12, what ``linear_solver="gmres"`` runs); one
iteration = jacobian + solve (above 12 000 unknowns one call each, compilation included); up to 3 000 unknowns also ``lineax.GMRES`` with the same preconditioner (one warm
call; the reason hbjax runs its own GMRES loop). Accuracy: ‖x_gmres − x_lu‖∞ / ‖x_lu‖∞. Writes ``benchmarks/krylov_results.json``
(with the date and the load average at start and end).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np

jax.config.update("jax_enable_x64", True)

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_structure import chain  # noqa: E402

from hbjax._krylov import gmres_solve, harmonic_blocks, lineax_gmres_solve  # noqa: E402
from hbjax._residual import make_basis  # noqa: E402
from hbjax._solve import linear_guess  # noqa: E402
from hbjax._structure import StructuredFRF  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
H = 7
LINEAX_MAX = 3000
COLD_FROM = 12000          # above this many unknowns one (compiling) call per case


def best_of(f, args, repeat):
    """(output, best of ``repeat`` warm calls); ``repeat = 0``: the first call, compilation included (the large
    sizes, where one LU takes minutes and compiling under a second)."""
    t0 = time.perf_counter()
    out = jax.block_until_ready(f(*args))
    best = time.perf_counter() - t0 if repeat == 0 else np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = jax.block_until_ready(f(*args))
        best = min(best, time.perf_counter() - t0)
    return out, best


def row(n: int, repeat: int) -> dict:
    m = n // 2
    repeat = 0 if n * (2 * H + 1) > COLD_FROM else repeat
    model, rng, _ = chain(n, m, H)
    basis = make_basis(model, H)
    P = StructuredFRF(model, basis)
    om = 0.5 * (rng[0] + rng[1])
    z = 3.0 * linear_guess(model, basis, om)
    idx, mask = harmonic_blocks(basis, basis.n_coef)

    jac = jax.jit(lambda P, z: P.value_and_jacobian(z, om, z)[:2])
    lu = jax.jit(lambda J, r: jax.scipy.linalg.lu_solve(jax.scipy.linalg.lu_factor(J), r))
    gm = jax.jit(lambda J, r: gmres_solve(J, r, idx, mask, 1e-12, 40, 400))
    (r, J), t_jac = best_of(jac, (P, z), repeat)
    x_lu, t_lu = best_of(lu, (J, r), repeat)
    (x_gm, ok, steps), t_gm = best_of(gm, (J, r), repeat)
    t_lx = steps_lx = None
    if basis.n_coef <= LINEAX_MAX:               # lineax.GMRES, the same preconditioner (too slow above)
        lxs = jax.jit(lambda J, r: lineax_gmres_solve(J, r, idx, mask, 1e-12, 40, 400))
        (_, _, steps_lx), t_lx = best_of(lxs, (J, r), 1)
        steps_lx = int(steps_lx)
    err = float(jnp.max(jnp.abs(x_gm - x_lu)) / jnp.max(jnp.abs(x_lu)))
    res = float(jnp.max(jnp.abs(J @ x_gm - r)) / jnp.max(jnp.abs(r)))
    del J
    out = {"n": n, "contacts": m, "H": H, "unknowns": basis.n_coef, "cold_call": repeat == 0, "jacobian_s": t_jac, "lu_s": t_lu,
           "gmres_s": t_gm, "lineax_gmres_s": t_lx, "lineax_gmres_steps": steps_lx, "gmres_ok": bool(ok), "gmres_steps": int(steps), "rel_diff": err, "rel_residual": res,
           "iteration_lu_s": t_jac + t_lu, "iteration_gmres_s": t_jac + t_gm,
           "ratio_iteration": (t_jac + t_gm) / (t_jac + t_lu), "ratio_solve": t_gm / t_lu}
    print(f"{basis.n_coef:>7} {m:>5} {1e3 * t_jac:10.1f} {1e3 * t_lu:10.1f} {1e3 * t_gm:10.1f} {int(steps):>6} "
          f"{out['ratio_solve']:8.3f} {out['ratio_iteration']:8.3f} {err:9.1e} "
          f"{'-' if t_lx is None else f'{1e3 * t_lx:.0f}':>10}", flush=True)
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[10, 20, 40, 67, 100, 200, 667],
                    help="chain DOFs n (unknowns 15 n); 1333 (~20 000 unknowns) takes minutes and ~14 GB")
    ap.add_argument("--repeat", type=int, default=2)
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "krylov_results.json"))
    a = ap.parse_args(argv)
    load0 = os.getloadavg()
    print(f"{'unknowns':>7} {'m':>5} {'jac ms':>10} {'lu ms':>10} {'gmres ms':>10} {'steps':>6} {'solve r':>8} "
          f"{'iter r':>8} {'rel diff':>9} {'lineax ms':>10}   (r = gmres / lu)")
    rows = [row(n, a.repeat) for n in a.sizes]
    wins = [r["unknowns"] for r in rows if r["ratio_iteration"] < 1.0]
    out = {"date": time.strftime("%Y-%m-%d %H:%M:%S", time.gmtime()), "load_start": load0,
           "load_end": os.getloadavg(), "cpu_count": os.cpu_count(), "rows": rows,
           "gmres_wins_from_unknowns": min(wins) if wins else None}
    Path(a.out).write_text(json.dumps(out, indent=1))
    print("GMRES wins from", out["gmres_wins_from_unknowns"], "unknowns" if wins else "(not at these sizes)")
    print("load average start", load0, "end", out["load_end"])
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
