"""``hbjax reproduce``: the studies of the thesis's chapters 7–9, with a self-checking report.

Runs every registered study (:mod:`hbjax.thesis`) of the chosen chapters, resumable: each study's
data is cached under ``DIR/cache`` (npz + json) and a rerun skips what is done (``--force`` recomputes). Writes
``DIR/report.md`` (the table of every quantitative statement, one section per figure), one PNG per figure and
one CSV per data table. ``--small`` uses the CI settings (fewer harmonics and grid points); exit status 1 if an
independent check fails. ``--compare DIR`` checks the run against the full run stored in DIR (e.g.
``docs/reproduction``): every row of DIR's table must be in this run's, and a full run's numbers must equal DIR's
to 1e-6 (relative); exit status 1 otherwise. The verdict is written into the report.
"""

from __future__ import annotations

import time


def register(sub) -> None:
    p = sub.add_parser("reproduce", help="reproduce the thesis's chapters 7-9 (figures, claims, checks, report)")
    p.add_argument("--chapter", type=int, action="append", choices=(7, 8, 9),
                   help="only this chapter (repeatable; default all)")
    p.add_argument("--only", action="append", metavar="KEY", help="only this study (repeatable), e.g. fig8.7")
    p.add_argument("--out", default="out/reproduction", help="output folder (default out/reproduction)")
    p.add_argument("--small", action="store_true", help="small (CI) settings")
    p.add_argument("--force", action="store_true", help="recompute cached studies")
    p.add_argument("--list", action="store_true", help="list the studies and exit")
    p.add_argument("--compare", metavar="DIR", help="check the rows (and, at full settings, the numbers) against "
                   "the full run stored in DIR, e.g. docs/reproduction")
    p.set_defaults(run=run)


def run(args) -> int:
    import sys

    from .. import thesis as rep
    from .common import out_dir

    studies = rep.select(args.chapter, args.only)
    if args.list:
        for s in studies:
            print(f"{s.key:14s} ch. {s.chapter}  {s.title}")
        return 0
    d = out_dir(args.out)
    t0 = time.perf_counter()
    outcomes = rep.run(studies, d, small=args.small, force=args.force,
                       progress=lambda line: print(line, file=sys.stderr, flush=True))
    seconds = time.perf_counter() - t0
    cmp = rep.compare(outcomes, args.compare, small=args.small) if args.compare else None
    path = rep.write_report(outcomes, d, small=args.small, seconds=seconds, header=cmp.summary() if cmp else "")
    claims = [c for o in outcomes for c in o.claims]
    failed = [c.key for c in claims if c.check_ok is False] + [o.study.key for o in outcomes if o.error]
    if cmp is not None:
        print(cmp.summary())
        if not cmp.ok:
            failed.append(f"--compare {args.compare}")
    print(f"{path}: {len(claims)} claims, {sum(c.thesis_ok is True for c in claims)} agree with the thesis, "
          f"{sum(c.thesis_ok is False for c in claims)} refuted; independent checks: "
          f"{'all pass' if not failed else 'FAILED ' + ', '.join(failed)} ({seconds:.0f} s)")
    return 1 if failed else 0
