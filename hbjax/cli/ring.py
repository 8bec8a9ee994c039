"""``hbjax ring isolas --out DIR [--n 12] [--xi1 0.1] [--harmonics 1] [--small] [--switch] [--json]``.

Runs :func:`hbjax.studies.isolas.ring_snaking` (time-integration seeds, anti-continuum seeds, isola
tracing with stability, the TI check) and writes ``DIR/catalogue/`` (NPZ + JSON, resumable),
``DIR/summary.json`` and ``DIR/snaking.png`` (U_max vs ξ1, Fig. 9.5).
"""

from __future__ import annotations

import json
import sys


def register(sub) -> None:
    from .common import command_group

    rsub = command_group(sub, "ring", "the self-excited ring of chapter 9")
    q = rsub.add_parser("isolas", help="trace isolas and connecting branches (Fig. 9.5); resumable catalogue")
    q.add_argument("--out", default="out/ring", help="output folder (default out/ring)")
    q.add_argument("--n", type=int, default=12, help="number of masses (default 12)")
    q.add_argument("--xi1", type=float, default=0.1, help="xi1 of the seeds (default 0.1)")
    q.add_argument("--harmonics", default="1", help="odd harmonic set, e.g. 1 or 1,3 (default 1)")
    q.add_argument("--small", action="store_true", help="few seeds, short settling (CI size)")
    q.add_argument("--switch", action="store_true", help="switch onto branches at located branch points")
    q.add_argument("--max-switches", type=int, default=64,
                   help="branch switches at most, each side of a branch point counting one (default 64)")
    q.add_argument("--max-points", type=int, default=800, help="points per direction and branch (default 800)")
    q.add_argument("--batch", type=int, default=16, help="branches per compiled batch call (default 16)")
    q.add_argument("--json", action="store_true", help="print the JSON summary on stdout")
    q.set_defaults(run=run)


def run(args) -> int:
    from pathlib import Path

    from ..studies.isolas import ring_snaking

    try:
        hs = tuple(int(h) for h in str(args.harmonics).split(","))
    except ValueError:
        raise ValueError(f"--harmonics: expected integers separated by commas, got {args.harmonics!r}") from None
    if args.n < 2:
        raise ValueError(f"--n: the ring needs at least 2 masses, got {args.n}")
    log = (lambda line: print(line, file=sys.stderr, flush=True)) if args.json else (lambda line: print(line, flush=True))
    res = ring_snaking(n=args.n, xi1=args.xi1, harmonics=hs, out=args.out, small=args.small, switch=args.switch,
                       max_switches=args.max_switches, max_points=args.max_points, batch=args.batch, progress=log)
    cat = res.pop("catalogue")
    res.pop("ti")
    summary = json.loads((Path(args.out) / "summary.json").read_text())
    _figure(cat, Path(args.out) / "snaking.png", args.xi1)
    if args.json:
        print(json.dumps({k: v for k, v in summary.items() if k != "ti_checks"}))
    else:
        print(f"ring n={args.n}: {summary['branches_raw']} branches ({summary['branches_unique']} modulo symmetry, "
              f"{summary['closed_unique']} closed), {summary['points']} points in {summary['trace_seconds']:.1f} s "
              f"({summary['points_per_second']:.0f} points/s); TI-stable states on a branch: "
              f"{summary['ti_stable_on_branch']}/{summary['ti_stable_checked']}, on a stable point: "
              f"{summary['ti_stable_on_stable_point']}; wrote {args.out}")
    return 0


def _figure(cat, path, xi1):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 5))
    for b in cat.unique:
        st = b.stable if b.stable is not None else None
        ax.plot(b.param, b.U_max, color="0.6", lw=0.8)
        if st is not None:
            ax.plot(b.param, b.U_max * 1.0 + 0 * st, lw=0)  # keep the limits
            y = b.U_max.copy()
            y[~st] = float("nan")
            ax.plot(b.param, y, color="C0", lw=1.4)
    ax.axvline(xi1, color="C3", lw=0.6, ls=":")
    ax.set_xlabel(r"$\xi_1$")
    ax.set_ylabel(r"$\tilde U_{max}$")
    ax.set_title("ring: branches (grey), stable parts (blue)")
    fig.savefig(path, dpi=130, bbox_inches="tight")
    plt.close(fig)
