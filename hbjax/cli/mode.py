"""``hbjax mode MODEL [--PARAM VALUE ...] [--mode 1] --harmonics H --amplitude-min A --amplitude-max B [--plot]
[--out DIR] [--json] [--timings]``.

The nonlinear mode (EPMC, :func:`hbjax.nonlinear_mode`) of a model over a range of modal amplitudes; a forced
model's forcing is ignored (it fixes the phase convention only). Writes ``DIR/backbone.csv`` (columns
``amplitude, omega, modal_damping, xi, energy, dissipation, max_abs_x0``), ``DIR/backbone.png`` with ``--plot``
(:func:`hbjax.plot.backbone`), and with ``--json`` prints ``{"points": n, "harmonics": H, "status": s,
"seconds": t, "omega": [ω at a_min, ω at a_max], "max_damping": {"amplitude": a, "omega": w,
"modal_damping": D}, "truncation_error": e}`` on stdout (``e``: :func:`hbjax.truncation_error`'s bound over the
branch; ``--harmonics 0`` chooses H automatically for ``--tol``).
"""

from __future__ import annotations

import csv

#: models with a mode subcommand (constructors in hbjax.models)
MODE_MODELS = ("griffin", "duffing")


def register(sub) -> None:
    from .common import add_output_options, model_parsers

    for mp in model_parsers(sub, "mode", "nonlinear mode: frequency and damping vs amplitude (CSV, PNG)",
                            MODE_MODELS, run):
        mp.add_argument("--mode", type=int, default=1, help="which mode (1 = lowest frequency)")
        mp.add_argument("--harmonics", type=int, default=5, help="harmonics 0..H (default 5; 0: automatic for --tol)")
        mp.add_argument("--tol", type=float, default=1e-3, help="truncation tolerance for --harmonics 0")
        mp.add_argument("--amplitude-min", type=float, default=0.1)
        mp.add_argument("--amplitude-max", type=float, default=100.0)
        mp.add_argument("--max-points", type=int, default=1000)
        mp.add_argument("--plot", action="store_true", help="also write DIR/backbone.png (hb.plot.backbone)")
        add_output_options(mp, "out/mode")


def run(args) -> int:
    import time

    import numpy as np

    from .. import _aot, nonlinear_mode, truncation_error
    from .common import Timings, out_dir, report

    tm = Timings()
    if args.harmonics < 0:
        raise ValueError(f"--harmonics: must be >= 1 (or 0: automatic), got {args.harmonics}")
    model = args.constructor(**{k: getattr(args, k) for k in args.param_names})
    t0 = time.perf_counter()
    with _aot.persisted():
        with tm.phase("continuation (hb.nonlinear_mode)"):
            auto = args.harmonics == 0
            mode = nonlinear_mode(model, mode=args.mode, amplitude=(args.amplitude_min, args.amplitude_max),
                                  harmonics="auto" if auto else args.harmonics, tol=args.tol if auto else None,
                                  max_points=args.max_points)
        with tm.phase("truncation error (hb.truncation_error)"):
            err = truncation_error(mode).value if mode.n_points else float("nan")
        seconds = time.perf_counter() - t0
        d = out_dir(args.out)
        with tm.phase("backbone.csv"):
            a, w, D = mode.amplitude(), mode.omega, mode.modal_damping
            cols = {"amplitude": a, "omega": w, "modal_damping": D, "xi": mode.xi, "energy": mode.energy,
                    "dissipation": mode.dissipation, "max_abs_x0": mode.amplitude(0)}
            with open(d / "backbone.csv", "w", newline="") as fh:
                wr = csv.writer(fh)
                wr.writerow(list(cols))
                wr.writerows(zip(*(np.asarray(v).tolist() for v in cols.values())))
    written = "backbone.csv"
    if args.plot:
        with tm.phase("backbone.png (hb.plot.backbone)"):
            from .. import plot

            plot.backbone(mode, title=f"{args.model}: mode {args.mode}, H = {mode.basis.h_max}").savefig(
                d / "backbone.png", dpi=130, bbox_inches="tight")
        written += ", backbone.png"
    k = int(np.argmax(D)) if mode.n_points else 0
    summary = {
        "points": int(mode.n_points), "harmonics": int(mode.basis.h_max),
        "status": "ok" if mode.ok else mode.status.name.lower(), "seconds": round(seconds, 4),
        "omega": [float(w[0]), float(w[-1])] if mode.n_points else [],
        "max_damping": {"amplitude": float(a[k]), "omega": float(w[k]), "modal_damping": float(D[k])}
        if mode.n_points else {},
        "truncation_error": float(err),
    }
    report(args, summary, f"{args.model}: mode {args.mode}, {summary['points']} points (H = {summary['harmonics']}) "
                          f"in {seconds:.2f} s; largest damping ratio {summary['max_damping'].get('modal_damping', 0):.4g}"
                          f" at a = {summary['max_damping'].get('amplitude', 0):.4g}; wrote {d}/{written}")
    if args.timings:
        tm.report()
    return 0 if mode.ok else 1
