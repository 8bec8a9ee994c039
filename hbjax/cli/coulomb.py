"""``hbjax coulomb stops-map``: stops per cycle of the Coulomb oscillator over a (β, Ω) grid (thesis Fig 7.5).

Every grid point is a periodic orbit (shooting on the exact event-driven period map). Writes
``DIR/stops_map.csv`` (columns beta, omega, stops, max_displacement, max_velocity, dissipation, status, shakedown,
residual) and ``DIR/stops_map.png`` (points without a steady state marked); with ``--json`` prints
``{"simulations", "seconds", "stops_max", "status", "failures": {reason: count}, ...}`` on stdout.
"""

from __future__ import annotations

import math
import time


def register(sub) -> None:
    from .common import command_group

    cs = command_group(sub, "coulomb", "Coulomb frictional oscillator studies (thesis chapter 7)")
    m = cs.add_parser("stops-map", help="stops per cycle over a (beta, omega) grid (Fig 7.5)")
    m.add_argument("--out", default="out/coulomb", help="output folder (default out/coulomb)")
    m.add_argument("--n-beta", type=int, default=50, help="grid points in beta (default 50)")
    m.add_argument("--n-omega", type=int, default=50, help="grid points in omega (default 50)")
    m.add_argument("--beta-min", type=float, default=0.02)
    m.add_argument("--beta-max", type=float, default=0.98)
    m.add_argument("--omega-min", type=float, default=0.1)
    m.add_argument("--omega-max", type=float, default=1.5)
    m.add_argument("--eta", type=float, default=0.0, help="N1/N0 (default 0)")
    m.add_argument("--delta", type=float, default=0.0, help="phase of the normal load in degrees (default 0)")
    m.add_argument("--xi", type=float, default=0.0, help="viscous damping ratio (default 0)")
    m.add_argument("--batch", type=int, default=256, help="lanes per compiled batch (default 256)")
    m.add_argument("--json", action="store_true", help="print a JSON summary on stdout")
    m.set_defaults(run=run_stops_map)


def run_stops_map(args) -> int:
    import numpy as np

    from .. import _validate
    from ..studies.coulomb import stops_map, validate
    from .common import emit_json, out_dir

    for name in ("n_beta", "n_omega", "batch"):
        if getattr(args, name) < 1:
            raise ValueError(f"--{name.replace('_', '-')}: must be >= 1, got {getattr(args, name)}")
    bmin, bmax = _validate.interval("--beta-min/--beta-max", (args.beta_min, args.beta_max))
    wmin, wmax = _validate.interval("--omega-min/--omega-max", (args.omega_min, args.omega_max))
    validate(bmin, wmin, args.eta, 0.0, args.xi)
    beta = np.linspace(bmin, bmax, args.n_beta)
    omega = np.linspace(wmin, wmax, args.n_omega)
    d = out_dir(args.out)
    t0 = time.perf_counter()
    sm = stops_map(beta, omega, args.eta, math.radians(args.delta), args.xi, batch=args.batch,
                   progress=not args.json)
    seconds = time.perf_counter() - t0
    B, W = np.meshgrid(beta, omega, indexing="ij")
    cols = np.column_stack([B.ravel(), W.ravel(), sm.stops.ravel(), sm.max_displacement.ravel(),
                            sm.max_velocity.ravel(), sm.dissipation.ravel(), sm.status.ravel(),
                            sm.shakedown.ravel().astype(int), sm.residual.ravel()])
    np.savetxt(d / "stops_map.csv", cols, delimiter=",", comments="",
               header="beta,omega,stops,max_displacement,max_velocity,dissipation,status,shakedown,residual",
               fmt=["%.6g", "%.6g", "%d", "%.12g", "%.12g", "%.12g", "%d", "%d", "%.3g"])
    from .. import plot

    plot.stops_map(beta, omega, sm.stops, status=sm.status, messages=sm.message, neutral=sm.neutral,
                   title=f"Coulomb oscillator, eta={args.eta:g}, delta={args.delta:g} deg").savefig(
        d / "stops_map.png", dpi=120, bbox_inches="tight")
    bad = sm.status != 0
    if args.json:
        emit_json({
            "simulations": int(B.size), "seconds": round(seconds, 3),
            "simulations_per_second": round(B.size / seconds, 2),
            "stops_max": int(sm.stops[~bad].max(initial=0)), "stops_min": int(sm.stops[~bad].min(initial=0)),
            "not_converged": int(bad.sum()), "neutral": int(sm.neutral.sum()),
            "failures": {msg: int(np.sum(sm.message[bad] == msg)) for msg in sorted(set(sm.message[bad]))},
            "status": "ok" if not bad.any() else "not_converged",
            "csv": str(d / "stops_map.csv"), "png": str(d / "stops_map.png"),
        })
    return 0
