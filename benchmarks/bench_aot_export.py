"""Which way of keeping a compiled program across processes starts fastest (issue 17)?

For the largest program of ``hb.frf(duffing, H=5)`` (found generically: the jitted call of the CLI's
``_aot.persisted`` block that took longest to compile), a fresh process loads it and runs it once by:

* ``jit``: the plain jitted call with JAX's persistent compilation cache filled (trace + lower + cache load);
* ``export``: :mod:`jax.export` -- the StableHLO serialised once, deserialised and called under ``jax.jit``
  (lower the call + cache load; needs ``flatbuffers``, and custom pytrees must be flattened first);
* ``aot``: :mod:`hbjax._aot` -- the serialised executable, loaded and run (no trace, no lowering).

Each mode runs ``--repeat`` times, interleaved; medians are printed and written to
``benchmarks/results/aot_export.json``. Not a test.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent

CHILD = r"""
import os, pickle, sys, time
t0 = time.perf_counter()
import jax
import hbjax as hb
from hbjax import _aot
from hbjax._config import enable_compilation_cache
enable_compilation_cache()
work = sys.argv[2]
mode = sys.argv[1]
if mode == "prepare":
    calls = []
    orig = _aot._Persistent._compile
    def timed(self, key, args, kwargs):
        t = time.perf_counter(); out = orig(self, key, args, kwargs)
        calls.append((time.perf_counter() - t, self.jitted, args, kwargs)); return out
    _aot._Persistent._compile = timed
    with _aot.persisted():
        hb.frf(hb.models.duffing(zeta=0.05, gamma=0.5, force=0.1), omega=(0.5, 2.0), harmonics=5)
    sec, jitted, args, kwargs = max(calls, key=lambda c: c[0])
    mod, name = next((m.__name__, k) for m in list(sys.modules.values()) if m and m.__name__.startswith("hbjax")
                     for k, v in vars(m).items() if v is jitted)  # (the block restored the module attributes)
    pickle.dump((mod, name, args, kwargs), open(os.path.join(work, "call.pkl"), "wb"))
    jitted(*args, **kwargs)  # fills JAX's own cache for the "jit" mode
    info = jitted._jit_info
    dyn = [a for i, a in enumerate(args) if i not in info.static_argnums]
    statics = {i: a for i, a in enumerate(args) if i in info.static_argnums}
    leaves, tree = jax.tree_util.tree_flatten(dyn)
    def flat(*lv):
        d = list(jax.tree_util.tree_unflatten(tree, lv)); full = []
        for i in range(len(args)):
            full.append(statics[i] if i in statics else d.pop(0))
        return jax.tree_util.tree_leaves(jitted(*full, **kwargs))
    try:
        exp = jax.export.export(jax.jit(flat))(*leaves)
        open(os.path.join(work, "exported.bin"), "wb").write(exp.serialize())
        jax.jit(exp.call)(*leaves)
    except ImportError as err:
        print("export unavailable:", err, file=sys.stderr)
    print(f"{mod}.{name}: compiled in {sec:.2f} s")
    sys.exit()
mod, name, args, kwargs = pickle.load(open(os.path.join(work, "call.pkl"), "rb"))
jitted = vars(sys.modules[mod])[name]
t1 = time.perf_counter()
if mode == "jit":
    out = jitted(*args, **kwargs)
elif mode == "aot":
    out = _aot.persistent(jitted)(*args, **kwargs)
elif mode == "export":
    info = jitted._jit_info
    leaves = jax.tree_util.tree_leaves([a for i, a in enumerate(args) if i not in info.static_argnums])
    exp = jax.export.deserialize(bytearray(open(os.path.join(work, "exported.bin"), "rb").read()))
    out = jax.jit(exp.call)(*leaves)
jax.block_until_ready(out)
print(time.perf_counter() - t1)
"""


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    work = tempfile.mkdtemp(prefix="hbjax-aot-export-")
    env = {**os.environ, "PYTHONPATH": str(ROOT), "HBJAX_CACHE_DIR": os.path.join(work, "cache", "jax")}
    prep = subprocess.run([sys.executable, "-c", CHILD, "prepare", work], env=env, capture_output=True, text=True)
    if prep.returncode:
        raise SystemExit(prep.stderr[-3000:])
    print(prep.stdout.strip(), prep.stderr.strip())
    modes = ["jit", "aot"] + (["export"] if os.path.exists(os.path.join(work, "exported.bin")) else [])
    times = {m: [] for m in modes}
    for _ in range(args.repeat):
        for m in modes:
            r = subprocess.run([sys.executable, "-c", CHILD, m, work], env=env, capture_output=True, text=True)
            if r.returncode:
                raise SystemExit(f"{m}: {r.stderr[-2000:]}")
            times[m].append(float(r.stdout.strip().splitlines()[-1]))
    med = {m: statistics.median(t) for m, t in times.items()}
    for m in modes:
        print(f"{m:7s} load + first call, median of {args.repeat}: {med[m]:.3f} s  (x{med[m] / med['aot']:.2f} aot)")
    out = HERE / "results"
    out.mkdir(exist_ok=True)
    (out / "aot_export.json").write_text(json.dumps({"program": prep.stdout.strip(), "seconds": times,
                                                     "median_s": med, "loadavg": os.getloadavg()}, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
