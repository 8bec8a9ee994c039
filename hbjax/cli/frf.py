"""``hbjax frf MODEL [--PARAM VALUE ...] --harmonics H --omega-min A --omega-max B [--out DIR] [--json]``."""

from __future__ import annotations

import time

#: forced models with an FRF subcommand (constructors in hbjax.models)
FRF_MODELS = ("duffing", "griffin")


def register(sub) -> None:
    from .common import model_parsers

    for mp in model_parsers(sub, "frf", "forced response curve of a model (CSV, NPZ, PNG)", FRF_MODELS, run):
        mp.add_argument("--harmonics", type=int, default=5, help="harmonics 0..H (default 5)")
        mp.add_argument("--omega-min", type=float, default=0.5)
        mp.add_argument("--omega-max", type=float, default=2.0)
        mp.add_argument("--max-points", type=int, default=500)
        mp.add_argument("--out", default="out/frf", help="output folder (default out/frf)")
        mp.add_argument("--json", action="store_true", help="print a JSON summary on stdout")


def run(args) -> int:
    from .. import io, plot
    from .._continuation import frf as compute_frf
    from .common import branch_summary, out_dir, report

    model = args.constructor(**{k: getattr(args, k) for k in args.param_names})
    t0 = time.perf_counter()
    branch = compute_frf(model, omega=(args.omega_min, args.omega_max), harmonics=args.harmonics,
                         max_points=args.max_points)
    branch = _with_stability(branch)
    seconds = time.perf_counter() - t0
    d = out_dir(args.out)
    io.save_branch(branch, d)
    fig = plot.frf(branch)
    fig.savefig(d / "frf.png", dpi=130, bbox_inches="tight")
    summary = branch_summary(branch, seconds)
    report(args, summary, f"{args.model}: {summary['points']} points in {seconds:.2f} s, peak "
                          f"{summary['peak']['amplitude']:.6g} at ω = {summary['peak']['omega']:.6g}; "
                          f"wrote {d}/branch.csv, branch.npz, frf.png")
    return 0 if branch.ok else 1


def _with_stability(branch):
    """Floquet stability (Hill's method) at every point, and the stability events located."""
    from .._bifurcation import stability

    return stability(branch)
