"""``hbjax sweep MODEL (--grid NAME=A:B:N | NAME=V1,V2,... ... | --sample NAME=DIST:A:B ... --n N [--seed S])
[--PARAM VALUE ...] --omega A B --harmonics H --job {peak,frf} --out DIR [--chunk C] [--devices N]
[--scheduler local:N | ADDRESS] [--resume] [--json] [--no-plot]``, and ``hbjax sweep coulomb ...`` (job
``coulomb``: sets of ``beta, omega, eta, delta, xi``).

Writes the table to ``DIR`` (:mod:`hbjax.sweep.store`: ``DIR/parts/*.parquet``, ``DIR/sweep.json``) as the
chunks finish, with a progress bar on stderr (sets done, sets per second, time left), and ``DIR/sweep.png``
(a map for two swept parameters, curves for one, a histogram for a sample). ``--resume`` completes an
interrupted sweep in the same folder (finished chunks are not computed again). ``--devices N`` on a CPU
makes N host devices (``XLA_FLAGS=--xla_force_host_platform_device_count``, set before JAX starts).
"""

from __future__ import annotations

import os
import time

#: model constructors with a sweep subcommand (forced models: the FRF and peak jobs)
SWEEP_MODELS = ("griffin", "duffing")
#: parameters of hb.studies.coulomb_steady_state a coulomb sweep may fix or sweep
COULOMB_PARAMS = ("beta", "omega", "eta", "delta", "xi")


def _common(p, *, with_model: bool) -> None:
    from .common import add_output_options

    p.add_argument("--grid", action="append", default=[], metavar="NAME=A:B:N|V1,V2,...",
                   help="a swept parameter of the grid (repeat for more; the last varies fastest)")
    p.add_argument("--sample", action="append", default=[], metavar="NAME=DIST:A:B",
                   help="a sampled parameter: uniform:LO:HI, normal:MEAN:SD, lognormal:MEDIAN:SIGMA, scatter:NOMINAL:REL")
    p.add_argument("--n", type=int, default=None, help="number of random sets (with --sample)")
    p.add_argument("--seed", type=int, default=0, help="seed of the random sample (default 0)")
    if with_model:
        p.add_argument("--job", choices=("peak", "frf"), default="peak",
                       help="peak: exact FRF peak (hb.studies.peak); frf: FRF summary (default peak)")
        p.add_argument("--omega", type=float, nargs=2, default=(0.5, 2.5), metavar=("MIN", "MAX"))
        p.add_argument("--harmonics", type=int, default=5, help="harmonics 0..H (default 5)")
        p.add_argument("--measure", choices=("max", "h1"), default="max",
                       help="amplitude measure: max|x(t)| or the first harmonic (default max)")
        p.add_argument("--max-points", type=int, default=2000)
    p.add_argument("--chunk", type=int, default=32, help="sets per compiled batch and per part file (default 32)")
    p.add_argument("--devices", type=int, default=None, help="local devices to shard each chunk over (default all)")
    p.add_argument("--scheduler", default=None, metavar="local:N|ADDRESS",
                   help="Dask: a LocalCluster of N workers, or a scheduler address (pip install 'hbjax[distributed]')")
    p.add_argument("--resume", action="store_true", help="complete the sweep already in --out")
    p.add_argument("--no-plot", action="store_true", help="do not write DIR/sweep.png")
    p.add_argument("--progress", choices=("auto", "on", "off"), default="auto",
                   help="progress bar on stderr (auto: unless --json)")
    add_output_options(p, "out/sweep")


def register(sub) -> None:
    from .common import model_parsers

    msub = sub.add_parser("sweep", help="a parameter sweep: grid or random sample, one job per set (Parquet table)")
    msub = msub.add_subparsers(dest="model", required=True)

    class _Sub:  # model_parsers makes "sweep" itself; reuse its per-model logic on our subparsers
        def add_parser(self, name, help):
            return _Holder(msub)

    class _Holder:
        def __init__(self, s):
            self.s = s

        def add_subparsers(self, **kw):
            return self.s

    for mp in model_parsers(_Sub(), "sweep", "", SWEEP_MODELS, run):
        _common(mp, with_model=True)
    cp = msub.add_parser("coulomb", help="steady states of the Coulomb oscillator (hb.studies.coulomb_steady_state)")
    # the entry point's parameters, named here so that the parser imports no study (diffrax) at start-up
    for name in COULOMB_PARAMS:
        cp.add_argument("--" + name, type=float, default=None, help=f"fixed {name} (default: the entry point's)")
    cp.set_defaults(param_names=list(COULOMB_PARAMS), constructor=None, run=run)
    _common(cp, with_model=False)


def _force_host_devices(n: int) -> None:
    flag = "--xla_force_host_platform_device_count"
    flags = os.environ.get("XLA_FLAGS", "")
    if flag not in flags:
        os.environ["XLA_FLAGS"] = f"{flags} {flag}={n}".strip()


def run(args) -> int:
    from .. import sweep as hs
    from .common import emit_json, out_dir

    if bool(args.grid) == bool(args.sample):
        raise ValueError("--grid/--sample: give swept parameters either as --grid NAME=... or as --sample NAME=...")
    if args.sample and args.n is None:
        raise ValueError("--n: a random sample needs its size, e.g. --n 10000")
    if args.grid and args.n is not None:
        raise ValueError("--n: only with --sample")
    if args.devices is not None and args.devices > 1 and args.scheduler is None:
        _force_host_devices(args.devices)
    sets = hs.parse_grid(args.grid) if args.grid else hs.parse_sample(args.sample, args.n, args.seed)
    given = [k for k in args.param_names if k not in sets.names]
    fixed = {k: getattr(args, k) for k in given}
    if args.constructor is None:
        job = hs.Coulomb()
        fixed = {k: v for k, v in fixed.items() if v is not None}
    else:
        cls = hs.Peak if args.job == "peak" else hs.FRFSummary
        job = cls(omega=tuple(args.omega), harmonics=args.harmonics, measure=args.measure, max_points=args.max_points)
    d = out_dir(args.out)
    progress = args.progress == "on" or (args.progress == "auto" and not args.json)
    t0 = time.perf_counter()
    table = hs.run(sets, job, model=args.constructor, fixed=fixed, out=d, chunk=args.chunk, devices=args.devices,
                   scheduler=args.scheduler, resume=args.resume, progress=progress)
    seconds = time.perf_counter() - t0
    value = job.outputs[0]
    written = [str(d / "parts")]
    if not args.no_plot:
        from .. import plot

        title = f"{args.model}: {job.kind} job, {len(table)} sets"
        plot.sweep(table, value, title=title).savefig(d / "sweep.png", dpi=120, bbox_inches="tight")
        written.append(str(d / "sweep.png"))
    n_fail = int((~table.ok).sum())
    summary = {"sets": len(table), "failed": n_fail, "seconds": round(seconds, 3),
               "sets_per_second": round(len(table) / seconds, 3), "chunks": table.meta["n_chunks"],
               "value": value, "quantiles": table.quantiles(value) if n_fail < len(table) else {},
               "out": str(d), "complete": table.complete}
    if args.json:
        emit_json(summary)
    else:
        print(f"{args.model}: {len(table)} sets ({n_fail} failed) in {seconds:.1f} s "
              f"({len(table) / seconds:.3g} sets/s); wrote {', '.join(written)}")
    return 0 if table.complete else 1
