"""``hbjax demo --out DIR``: the default study — the Griffin damper FRF family of thesis Fig 8.3."""

from __future__ import annotations

import time


def register(sub) -> None:
    p = sub.add_parser("demo", help="run the default study (Griffin damper FRFs, thesis Fig 8.3): plot + CSV")
    p.add_argument("--out", default="out/demo")
    p.add_argument("--harmonics", type=int, default=5)
    p.set_defaults(run=run)


def run(args) -> int:
    from .. import _aot
    from ..thesis.ch8_griffin.study import fig83_family
    from .common import out_dir

    d = out_dir(args.out)
    t0 = time.perf_counter()
    with _aot.persisted():  # a later run loads the compiled programs without tracing them
        res = fig83_family(d, harmonics=args.harmonics)
    seconds = time.perf_counter() - t0
    print("demo: Griffin damper, k_d/k = 1.5, η = 0.9, δ = 90°, ζ = 0.1, H = %d (thesis Fig 8.3)" % args.harmonics)
    for beta, (w, a) in zip(res.values, res.peaks):
        print(f"  β = {beta:<4g} peak |v1| = {a:.4f} at Ω_f = {w:.4f}")
    print(f"demo: {len(res.values)} FRFs in one compiled call, {seconds:.1f} s; "
          f"plot {d / 'griffin_fig83.png'}, data {d / 'griffin_fig83.csv'}")
    return 0 if res.ok else 1
