"""hbjax driver: one Duffing FRF (and, with --batch, the vmapped family of 64), timings as JSON.

Run in a fresh process by bench_duffing.py, so the first call includes tracing and compilation.
``--cache on`` enables hbjax's persistent compilation cache (``HBJAX_CACHE_DIR`` set by the parent);
``--cache off`` disables JAX's persistent cache altogether.
"""

from __future__ import annotations

import os
import sys
import time

T_START = time.time()
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import argparse  # noqa: E402

p = argparse.ArgumentParser()
p.add_argument("--harmonics", type=int, default=5)
p.add_argument("--repeats", type=int, default=7)
p.add_argument("--cache", choices=("on", "off"), default="off")
p.add_argument("--batch", type=int, default=0, help="also time a vmapped family of this many FRFs")
p.add_argument("--profile", action="store_true", help="XLA cost analysis and a corrector breakdown")
p.add_argument("--t-launch", type=float, default=None)
a = p.parse_args()

if a.cache == "off":
    os.environ["JAX_ENABLE_COMPILATION_CACHE"] = "false"

import jax  # noqa: E402
import numpy as np  # noqa: E402

import common  # noqa: E402
import hbjax as hb  # noqa: E402

if a.cache == "on":
    hb._config.enable_compilation_cache()
else:
    jax.config.update("jax_enable_compilation_cache", False)
T_IMPORT = time.time()

H = a.harmonics
m = hb.models.duffing(zeta=common.ZETA, gamma=common.GAMMA, force=common.FORCE)
t = time.perf_counter()
b = hb.frf(m, omega=common.OMEGA, harmonics=H)
first = time.perf_counter() - t
t_first_end = time.time()
warm = []
for _ in range(a.repeats):
    t = time.perf_counter()
    b = hb.frf(m, omega=common.OMEGA, harmonics=H)
    warm.append(time.perf_counter() - t)

folds = [e.omega for e in b.events if e.kind == "fold"]


def exact_peak(branch):
    """The FRF's true peak, for checking everyone's: golden section on max_t|x| over omega, each
    amplitude from hb.solve warm-started at the largest-amplitude branch point."""
    amp = branch.amplitude(0)
    i = int(np.argmax(amp))
    w_i, X_i = float(branch.omega[i]), np.asarray(branch.X[i])
    lo = float(branch.omega[max(i - 1, 0)])
    hi = float(branch.omega[min(i + 1, branch.n_points - 1)])
    d = 0.5 * min(abs(w_i - lo), abs(hi - w_i)) or 1e-3
    a_, b_ = w_i - d, w_i + d
    guess = {"X": X_i}

    def A(w):
        sol = hb.solve(m, omega=w, harmonics=H, guess=guess["X"])
        guess["X"] = np.asarray(sol.X)
        return float(common.hb_amplitude(np.asarray(sol.X).reshape(1, -1))[0])

    g = (np.sqrt(5) - 1) / 2
    c_, d_ = b_ - g * (b_ - a_), a_ + g * (b_ - a_)
    fc, fd = A(c_), A(d_)
    for _ in range(60):
        if fc > fd:
            b_, d_, fd = d_, c_, fc
            c_ = b_ - g * (b_ - a_)
            fc = A(c_)
        else:
            a_, c_, fc = c_, d_, fd
            d_ = a_ + g * (b_ - a_)
            fd = A(d_)
        if b_ - a_ < 1e-10:
            break
    w = 0.5 * (a_ + b_)
    return dict(omega=w, amplitude=A(w), at_edge=bool(min(w - (w_i - d), (w_i + d) - w) < 1e-8))


try:
    ref_peak = exact_peak(b)
except Exception as err:  # a check helper, never a reason to lose the timings
    ref_peak = {"error": repr(err)}
extra = dict(
    import_s=T_IMPORT - (a.t_launch or T_START), cache=a.cache, status=b.status.name,
    corrector_iterations=int(np.sum(b.iterations[1:])), jax=jax.__version__, exact_peak=ref_peak,
)

if a.batch:
    Fs = np.linspace(0.02, 0.2, a.batch)
    models = [hb.models.duffing(common.ZETA, common.GAMMA, float(F)) for F in Fs]
    t = time.perf_counter()
    bs = hb.frf(models, omega=common.OMEGA, harmonics=H)
    batch_first = time.perf_counter() - t
    batch_warm = []
    for _ in range(max(3, a.repeats // 2)):
        t = time.perf_counter()
        bs = hb.frf(models, omega=common.OMEGA, harmonics=H)
        batch_warm.append(time.perf_counter() - t)
    # the same 64 one by one (same compiled single-branch program: the force is data, not static)
    seq = []
    for _ in range(2):
        t = time.perf_counter()
        for mm in models:
            hb.frf(mm, omega=common.OMEGA, harmonics=H)
        seq.append(time.perf_counter() - t)
    extra["batch"] = dict(
        n=a.batch, first_call_s=batch_first, warm_s=batch_warm, sequential_s=seq,
        points=[int(x.n_points) for x in bs], ok=[bool(x.ok) for x in bs],
    )

if a.profile:
    prof = {}
    try:  # reaches into the compiled chunk of the continuation (hbjax._continuation._driver), which may move
        import jax.numpy as jnp
        from hbjax._continuation import _driver as C
        from hbjax._continuation._palc import LoopConfig, make_settings
        from hbjax._solve import linear_guess

        basis = hb.make_basis(m, H, None)
        problem = hb.ForcedFRF(m, basis)
        y0 = jnp.append(linear_guess(m, basis, common.OMEGA[0]), common.OMEGA[0])
        state = C._start_state(problem, np.asarray(y0), 1.0, hb.PALC().ds, None, 2)
        settings, config = make_settings(hb.PALC(), common.OMEGA), LoopConfig()
        lowered = C._chunk_one.lower(problem, state, settings, config)
        t = time.perf_counter()
        compiled = lowered.compile()
        prof["compile_s"] = time.perf_counter() - t
        ca = compiled.cost_analysis()
        ca = ca[0] if isinstance(ca, (list, tuple)) else ca
        prof["cost_analysis"] = {k: float(v) for k, v in (ca or {}).items()
                                 if k in ("flops", "bytes accessed", "transcendentals", "optimal_seconds")}
        prof["hlo_ops"] = lowered.as_text().count("\n")
        ts = []
        for _ in range(7):
            t = time.perf_counter()
            out = compiled(problem, state, settings)
            jax.block_until_ready(out)
            ts.append(time.perf_counter() - t)
        prof["compiled_call_s"] = float(np.median(ts))
        prof["n_unknowns"] = int(basis.n_coef)
    except Exception as err:
        prof["error"] = repr(err)
    extra["profile"] = prof

amp = b.amplitude(0)
common.emit("hbjax", H, b.omega, amp, folds, t_launch=a.t_launch or T_START, t_first_end=t_first_end,
            first_s=first, warm_s=warm, version=hb.__version__, method=f"HB H={H}, AFT, one compiled while_loop",
            extra=extra)
