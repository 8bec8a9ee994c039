"""``hbjax frf MODEL [--PARAM VALUE ...] --harmonics H --omega-min A --omega-max B [--stability] [--plot]
[--out DIR] [--json] [--timings]``.

Writes ``DIR/branch.csv``, ``branch.npz`` and ``branch.json``; ``DIR/frf.png`` with ``--plot`` (matplotlib's
import and the drawing cost about a third of a second, a third of a second run). Floquet stability (and
the stability events) only with ``--stability``: without it the CSV's ``stable`` column is empty and the
figure draws the whole branch solid. The compiled programs are kept across runs (:mod:`hbjax._aot`).
"""

from __future__ import annotations

#: forced models with an FRF subcommand (constructors in hbjax.models)
FRF_MODELS = ("duffing", "griffin")


def register(sub) -> None:
    from .common import add_output_options, model_parsers

    for mp in model_parsers(sub, "frf", "forced response curve of a model (CSV, NPZ, PNG)", FRF_MODELS, run):
        mp.add_argument("--harmonics", type=int, default=5, help="harmonics 0..H (default 5)")
        mp.add_argument("--omega-min", type=float, default=0.5)
        mp.add_argument("--omega-max", type=float, default=2.0)
        mp.add_argument("--max-points", type=int, default=500)
        mp.add_argument("--stability", action="store_true",
                        help="Floquet stability at every point (exact saltation monodromy for Jenkins friction, Hill "
                             "elsewhere) and the stability events")
        mp.add_argument("--plot", action="store_true", help="also write DIR/frf.png (hb.plot.frf)")
        add_output_options(mp, "out/frf")


def run(args) -> int:
    import time

    from .. import _aot, io, stability
    from .. import frf as compute_frf
    from .common import Timings, branch_summary, out_dir, report

    tm = Timings()
    model = args.constructor(**{k: getattr(args, k) for k in args.param_names})
    t0 = time.perf_counter()
    with _aot.persisted():
        with tm.phase("continuation (hb.frf)"):
            branch = compute_frf(model, omega=(args.omega_min, args.omega_max), harmonics=args.harmonics,
                                 max_points=args.max_points)
        if args.stability:
            with tm.phase("stability (hb.stability)"):
                branch = stability(branch)
        seconds = time.perf_counter() - t0
        d = out_dir(args.out)
        with tm.phase("branch.csv, .npz, .json"):
            io.save_branch(branch, d)
            summary = branch_summary(branch, seconds)
    written = "branch.csv, branch.npz, branch.json"
    if args.plot:
        with tm.phase("frf.png (hb.plot.frf)"):
            from .. import plot

            plot.frf(branch).savefig(d / "frf.png", dpi=130, bbox_inches="tight")
        written += ", frf.png"
    report(args, summary, f"{args.model}: {summary['points']} points in {seconds:.2f} s, peak "
                          f"{summary['peak']['amplitude']:.6g} at ω = {summary['peak']['omega']:.6g}; "
                          f"wrote {d}/{written}")
    if args.timings:
        tm.report()
    return 0 if branch.ok else 1
