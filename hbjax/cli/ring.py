"""``hbjax ring isolas --out DIR [--n 12] [--xi1 0.1] [--harmonics 1] [--small] [--switch] [--json]``.

Runs :func:`hbjax.thesis.ch9_ring.study.ring_snaking` (time-integration seeds, anti-continuum seeds, isola
tracing with stability, the TI check) and writes ``DIR/catalogue/`` (NPZ + JSON, resumable),
``DIR/summary.json`` and ``DIR/snaking.png`` (U_max vs ξ1, Fig. 9.5).
"""

from __future__ import annotations

import json
import sys


def register(sub) -> None:
    from .common import add_output_options, command_group

    rsub = command_group(sub, "ring", "the self-excited ring of chapter 9")
    q = rsub.add_parser("isolas", help="trace isolas and connecting branches (Fig. 9.5); resumable catalogue")
    q.add_argument("--n", type=int, default=12, help="number of masses (default 12)")
    q.add_argument("--xi1", type=float, default=0.1, help="xi1 of the seeds (default 0.1)")
    q.add_argument("--harmonics", default="1", help="odd harmonic set, e.g. 1 or 1,3 (default 1)")
    q.add_argument("--small", action="store_true", help="few seeds, short settling (CI size)")
    q.add_argument("--switch", action="store_true", help="switch onto branches at located branch points")
    q.add_argument("--max-switches", type=int, default=None,
                   help="safety cap on branch switches, each side of a branch point counting one (default: none, "
                        "switch until every located branch point is followed or lies on a known branch)")
    q.add_argument("--max-points", type=int, default=800, help="points per direction and branch (default 800)")
    q.add_argument("--batch", type=int, default=16, help="branches per compiled batch call (default 16)")
    add_output_options(q, "out/ring")
    q.set_defaults(run=run)


def run(args) -> int:
    from pathlib import Path

    from .. import _aot
    from ..thesis.ch9_ring.study import ring_snaking
    from .common import Timings

    tm = Timings()
    try:
        hs = tuple(int(h) for h in str(args.harmonics).split(","))
    except ValueError:
        raise ValueError(f"--harmonics: expected integers separated by commas, got {args.harmonics!r}") from None
    if args.n < 2:
        raise ValueError(f"--n: the ring needs at least 2 masses, got {args.n}")
    log = (lambda line: print(line, file=sys.stderr, flush=True)) if args.json else (lambda line: print(line, flush=True))
    with _aot.persisted(), tm.phase("ring_snaking (seeds, isolas, TI check)"):
        res = ring_snaking(n=args.n, xi1=args.xi1, harmonics=hs, out=args.out, small=args.small,
                           switch=args.switch, max_switches=args.max_switches, max_points=args.max_points,
                           batch=args.batch, progress=log)
    cat = res.pop("catalogue")
    res.pop("ti")
    summary = json.loads((Path(args.out) / "summary.json").read_text())
    with tm.phase("snaking.png (hb.plot.catalogue)"):
        from .. import plot

        plot.catalogue(cat, at=args.xi1, title="ring: symmetry-unique branches, stable solid, unstable dashed").savefig(
            Path(args.out) / "snaking.png", dpi=130, bbox_inches="tight")
    if args.json:
        print(json.dumps({k: v for k, v in summary.items() if k != "ti_checks"}))
    else:
        print(f"ring n={args.n}: {summary['branches_raw']} branches ({summary['branches_unique']} modulo symmetry, "
              f"{summary['closed_unique']} closed), {summary['points']} points in {summary['trace_seconds']:.1f} s "
              f"({summary['points_per_second']:.0f} points/s); TI-stable states on a branch: "
              f"{summary['ti_stable_on_branch']}/{summary['ti_stable_checked']}, on a stable point: "
              f"{summary['ti_stable_on_stable_point']}; wrote {args.out}")
    if args.timings:
        tm.report()
    return 0

