"""``hbjax optimise griffin [--PARAM VALUE ...] [--params beta ...] [--objective peak|modal_damping|synthesised_peak
[--amplitude A ...]] [--robust-rel R] --out DIR [--json]``.

Minimises the tracked FRF peak of the model over the named parameters (:func:`hbjax.studies.optimise`), or with
``--objective modal_damping --amplitude A1 [A2 ...]`` maximises the smallest modal damping ratio of the nonlinear
mode at those modal amplitudes, or with ``--objective synthesised_peak [--amplitude A_MIN A_MAX]`` minimises the
peak of the forced response synthesised from the mode;
writes ``DIR/history.csv`` (one row per iteration: iteration, value, grad_norm, n_evaluations, tau and the
parameters), ``DIR/convergence.png`` and ``DIR/frf.png`` (start vs optimum), and with ``--json`` prints
``{"objective": name, "params": {...}, "value": v, "start_value": v0, "n_evaluations": n, "frf_evaluations": m,
"converged": bool, "message": str, "seconds": t, "check": v}`` on stdout.
"""

from __future__ import annotations

import csv
import time

#: models with an optimise subcommand
OPT_MODELS = ("griffin",)


def register(sub) -> None:
    from .common import add_output_options, model_parsers

    for mp in model_parsers(sub, "optimise", "minimise an FRF peak over model parameters (optax L-BFGS)", OPT_MODELS,
                            run):
        mp.add_argument("--params", nargs="+", default=["beta"], help="parameters to optimise (default beta)")
        mp.add_argument("--bounds", nargs="+", default=[], metavar="NAME:LO:HI",
                        help="bounds, e.g. beta:0.3:5 eta:0:0.95")
        mp.add_argument("--objective", default="peak", choices=("peak", "modal_damping", "synthesised_peak"),
                        help="peak: the FRF peak (default); modal_damping: maximise min D over --amplitude; "
                             "synthesised_peak: the peak synthesised from the nonlinear mode")
        mp.add_argument("--amplitude", type=float, nargs="+", default=None, metavar="A",
                        help="modal amplitudes: the design levels (modal_damping) or the mode's range A_MIN A_MAX "
                             "(synthesised_peak)")
        mp.add_argument("--harmonics", type=int, default=1, help="harmonics 0..H (default 1, as the thesis)")
        mp.add_argument("--measure", default="h1", choices=("h1", "max", "rms"))
        mp.add_argument("--omega-min", type=float, default=0.5)
        mp.add_argument("--omega-max", type=float, default=2.5)
        mp.add_argument("--max-steps", type=int, default=40)
        mp.add_argument("--robust-rel", type=float, default=None,
                        help="robust design: worst case over beta·(1 ± REL) (5 scenarios)")
        add_output_options(mp, "out/optimise")


def _parse_bounds(items):
    bounds = {}
    for item in items:
        try:
            name, lo, hi = item.split(":")
            bounds[name.replace("-", "_")] = (float(lo), float(hi))
        except ValueError:
            raise ValueError(f"--bounds: expected NAME:LO:HI, got {item!r}") from None
    return bounds


def run(args) -> int:
    from .. import _aot
    from .. import frf
    from ..studies.optimise import optimise
    from ..studies.peak import peak
    from .common import Timings, out_dir, report

    tm = Timings()
    model = args.constructor(**{k: getattr(args, k) for k in args.param_names})
    params = tuple(p.replace("-", "_") for p in args.params)
    bounds = _parse_bounds(args.bounds)
    if "eta" in params and "eta" not in bounds:
        bounds["eta"] = (0.0, 0.95)
    robust = None if args.robust_rel is None else {"param": "beta", "rel": args.robust_rel, "n": 5, "kind": "worst"}
    omega = (args.omega_min, args.omega_max)
    t0 = time.perf_counter()
    with _aot.persisted():
        with tm.phase("optimise (hb.studies.optimise)"):
            res = optimise(model, params=params, objective=args.objective, amplitude=args.amplitude, bounds=bounds,
                           omega=omega, harmonics=args.harmonics, measure=args.measure, max_steps=args.max_steps,
                           robust=robust)
        seconds = time.perf_counter() - t0
        with tm.phase("start and optimum FRFs, start peak"):
            start = frf(model, omega=omega, harmonics=args.harmonics)
            best = frf(model.with_params(**res.params), omega=omega, harmonics=args.harmonics)
            v0 = float(peak(model, omega=omega, harmonics=args.harmonics, measure=args.measure,
                            branch=start).amplitude) if args.objective == "peak" else float(res.history["value"][0])
    d = out_dir(args.out)
    h = res.history
    with tm.phase("history.csv"):
        cols = ["iteration", "value", "grad_norm", "n_evaluations", "tau", *res.names]
        with open(d / "history.csv", "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(cols)
            for i in range(len(h["iteration"])):
                w.writerow([h[c][i] for c in cols])
    with tm.phase("convergence.png, frf.png (hb.plot)"):
        from .. import plot

        label = f"peak ({args.measure})" if args.objective == "peak" else args.objective.replace("_", " ")
        plot.convergence(h, measure=label).savefig(d / "convergence.png", dpi=130)
        plot.frf([start, best], labels=["start", "optimum"]).savefig(d / "frf.png", dpi=130, bbox_inches="tight")
    summary = {**res.summary(), "start_value": v0, "seconds": round(seconds, 3)}
    report(args, summary, f"{args.model}: {args.objective} {v0:.6g} -> {res.value:.6g} at {res.params} ({res.n_evaluations} peak "
                          f"solves, {res.frf_evaluations} continuations, {seconds:.1f} s); wrote {d}/history.csv, "
                          "convergence.png, frf.png")
    if args.timings:
        tm.report()
    return 0 if res.converged else 1
