r"""Locating special points of branches.

**Folds** (limit points in λ) are roots of the minimally augmented system (Govaerts, *Numerical
Methods for Bifurcations of Dynamical Equilibria*, SIAM 2000, §4):

.. math::  R(z, λ) = 0, \qquad g(z, λ) = 0, \qquad
           \begin{bmatrix} J_z & b \\ c^T & 0 \end{bmatrix}\begin{bmatrix} v \\ g \end{bmatrix}
           = \begin{bmatrix} 0 \\ 1 \end{bmatrix}

with ``b = c`` the z-part of the tangent at the bracketing point (a good approximation of the
null vectors of ``J_z`` at the fold, so the bordered matrix is regular there); ``g = 0`` exactly
where ``J_z`` is singular. Newton on the ``nz + 1`` unknowns ``[z, λ]`` converges quadratically
(autodiff differentiates through the bordered solve).
"""

from __future__ import annotations

import jax
import jax.numpy as jnp

from .residual import Problem
from .solve import NewtonOptions, NewtonStatus, newton


def fold_test_function(problem: Problem, y, ref, b, c):
    """g(z, λ) of the minimally augmented fold system (zero at a fold)."""
    J = jax.jacfwd(lambda z: problem.residual(z, y[-1], ref))(y[:-1])
    n = J.shape[0]
    A = jnp.block([[J, b[:, None]], [c[None, :], jnp.zeros((1, 1))]])
    rhs = jnp.zeros(n + 1).at[-1].set(1.0)
    return jnp.linalg.solve(A, rhs)[-1]


def locate_fold(problem: Problem, y_a, y_b, t_a, active, options: NewtonOptions = NewtonOptions()):
    """Fold between branch points ``y_a``, ``y_b`` (tangent ``t_a`` at y_a). Returns ``(y, converged)``.

    ``active`` masks unused event slots inside ``vmap`` (their result is ``y_a``, not converged).
    """
    b = t_a[:-1] / jnp.linalg.norm(t_a[:-1])
    ref = y_a[:-1]
    # initial guess: where the parameter component of the tangent vanishes, linearly interpolated
    y_g = 0.5 * (y_a + y_b)

    def system(y):
        return jnp.concatenate([problem.residual(y[:-1], y[-1], ref), fold_test_function(problem, y, ref, b, b)[None]])

    def solve(_):
        res = newton(system, y_g, options)
        return res.y, res.status == NewtonStatus.CONVERGED

    return jax.lax.cond(active, solve, lambda _: (y_a, jnp.asarray(False)), None)


# ------------------------------------------------------------------------------------------------
# Branch points, Neimark–Sacker and period doubling: located by Illinois bisection on the arclength
# of the bracketing step, with Floquet multipliers from Hill's method (hbjax.stability).
# ------------------------------------------------------------------------------------------------
r"""
Test functions (zero at the event, sign change across it), evaluated on the point ``y(s)`` of the
bracketing step ``[y_a, y_b]`` corrected on the hyperplane ``dᵀ(y − y_a − s d) = 0``, ``d = y_b − y_a``:

- **branch point** (simple): ``φ_BP = det [J_y; dᵀ]`` (J_y the ``nz × (nz+1)`` Jacobian of R in
  [z, λ]): it changes sign where a second branch crosses (Keller 1977; Allgower & Georg 2003 §8);
- **period doubling**: ``φ_PD = Π_i (1 + μ_i)`` (a real multiplier through −1);
- **Neimark–Sacker**: ``φ_NS = Π_{i<j} (μ_i μ_j − 1)`` (bialternate-product test: a complex pair
  through |μ| = 1, Kuznetsov, *Elements of Applied Bifurcation Theory*, 3rd ed. 2004, §10.2). It
  also vanishes at *neutral saddles* (real μ_i μ_j = 1); those are discarded after locating.

Each is scaled to ``sign(φ)·|φ|^{1/m}`` (m factors) so that its magnitude is O(|μ|) and float64
never over/underflows. Roots are found by the Illinois variant of regula falsi in one compiled
``lax.while_loop`` (superlinear; stops when the bracket is below ``1e-12`` of the step or after
60 iterations); every evaluation is a Newton correction plus a Hill eigen-decomposition.
"""

import numpy as _np  # noqa: E402
from dataclasses import dataclass  # noqa: E402
from functools import partial  # noqa: E402

from . import _validate  # noqa: E402

from .branch import Event as _Event  # noqa: E402

_KIND_CODES = {"branch_point": 0, "period_doubling": 1, "neimark_sacker": 2}


def _scaled(phi, m):
    return _np.sign(phi) * _np.abs(phi) ** (1.0 / m)


def multiplier_test_functions(mu):
    """``(φ_PD, φ_NS)`` of a set of Floquet multipliers (last axis), scaled as described above (NumPy:
    it runs once per branch on host arrays)."""
    mu = _np.asarray(mu)
    m = mu.shape[-1]
    pd = _np.real(_np.prod(1.0 + mu, axis=-1))
    iu, ju = _np.triu_indices(m, 1)
    if len(iu) == 0:
        ns = _np.ones(mu.shape[:-1])
    else:
        ns = _np.real(_np.prod(mu[..., iu] * mu[..., ju] - 1.0, axis=-1))
    return _scaled(pd, m), _scaled(ns, max(len(iu), 1))


def _bp_test(problem: Problem, y, ref, d):
    """(sign, log|·|) of det [J_y; dᵀ/‖d‖]."""
    J = jax.jacfwd(lambda v: problem.residual(v[:-1], v[-1], ref))(y)
    sign, logabs = jnp.linalg.slogdet(jnp.vstack([J, d[None] / jnp.linalg.norm(d)]))
    return sign, logabs


def _log_product(factors):
    """(sign, log|·|) of the real part of a product of complex factors closed under conjugation."""
    p = jnp.prod(factors / jnp.maximum(jnp.abs(factors), 1e-300))
    return jnp.sign(jnp.real(p)), jnp.sum(jnp.log(jnp.maximum(jnp.abs(factors), 1e-300)))


def _segment_point(problem: Problem, y_a, d, s, options: NewtonOptions):
    ref = y_a[:-1]
    target = y_a + s * d
    res = newton(lambda v: jnp.concatenate([problem.residual(v[:-1], v[-1], ref), jnp.dot(d, v - target)[None]]),
                 target, options)
    return res.y, res.status == NewtonStatus.CONVERGED


def _test_value(problem, y, y_a, d, code: int, hill_basis, sorting, tol):
    """(sign, log|φ|) of test function ``code`` (0: branch point, 1: period doubling, 2: NS) at y.

    Root finding uses ``sign·exp(log|φ| − ref)`` with a fixed reference: linear in the distance to a
    simple root (a power such as |φ|^{1/m} would make regula falsi crawl) and free of overflow.
    ``code`` is static: under vmap a traced choice would run both the LU and the eigensolver.
    """
    from .stability import _floquet_point

    if code == 0:
        return _bp_test(problem, y, y_a[:-1], d)
    mu = _floquet_point(problem, y, hill_basis, sorting, tol).multipliers
    if code == 1:
        return _log_product(1.0 + mu)
    iu, ju = _np.triu_indices(mu.shape[0], 1)
    return _log_product(mu[iu] * mu[ju] - 1.0) if len(iu) else (jnp.asarray(1.0), jnp.asarray(0.0))


def _after(x, *deps):
    """``x``, made to wait for ``deps``.

    jaxlib 0.10.2 can deadlock when two batched LAPACK calls (LU, eig, SVD) of one program run at
    the same time: each splits its batch over XLA's CPU thread pool and waits for it, and the pool
    wedges (futex waits, no CPU; seen here in 9 runs of 10 of the Neimark-Sacker test). Chaining the
    independent calls keeps one in flight at a time.
    """
    return jax.lax.optimization_barrier((x, deps))[0]


def _locate_on_segment(problem, y_a, y_b, code, active, hill_basis, sorting, tol, options):
    """Illinois root of test function ``code`` on the step [y_a, y_b].

    Returns ``(y, s, converged, iterations, multipliers at y, null vectors, singular values)``.
    """
    from .stability import _floquet_point

    d = y_b - y_a

    def raw(s):
        y, ok = _segment_point(problem, y_a, d, s, options)
        sign, logabs = _test_value(problem, y, y_a, d, code, hill_basis, sorting, tol)
        return sign, logabs, y, ok

    sa, la, _, ok_a = raw(0.0)
    d = _after(d, sa, la)
    sb, lb, _, ok_b = raw(1.0)
    ref = 0.5 * (la + lb)
    ref = jnp.where(jnp.isfinite(ref), ref, 0.0)

    def value(s):
        sign, logabs, y, ok = raw(s)
        return sign * jnp.exp(logabs - ref), y, ok

    fa = sa * jnp.exp(la - ref)
    fb = sb * jnp.exp(lb - ref)

    def cond(c):
        a, fa, b, fb, side, it, y, ok, fc = c
        return (it < 60) & (jnp.abs(b - a) > 1e-12) & (fc != 0.0) & ok

    def body(c):
        a, fa, b, fb, side, it, _, _, _ = c
        s = (a * fb - b * fa) / (fb - fa)
        s = jnp.where(jnp.isfinite(s) & (s > a) & (s < b), s, 0.5 * (a + b))
        fs, y, ok = value(s)
        left = jnp.sign(fs) == jnp.sign(fa)  # root in [s, b]
        # Illinois: halve the stagnant end's value when the same side is kept twice
        fb_new = jnp.where(left & (side == 1), 0.5 * fb, fb)
        fa_new = jnp.where(~left & (side == -1), 0.5 * fa, fa)
        a2, fa2 = jnp.where(left, s, a), jnp.where(left, fs, fa_new)
        b2, fb2 = jnp.where(left, b, s), jnp.where(left, fb_new, fs)
        side = jnp.where(left, 1, -1)
        return a2, fa2, b2, fb2, side, it + 1, y, ok, fs

    bracket = (jnp.sign(fa) * jnp.sign(fb) < 0) & active
    init = (jnp.asarray(0.0), fa, jnp.asarray(1.0), fb, jnp.asarray(0), jnp.asarray(0), y_a, ok_a & ok_b & bracket,
            jnp.asarray(1.0))
    a, fa, b, fb, _, it, y, ok, fc = jax.lax.while_loop(cond, body, init)
    s = jnp.where(jnp.abs(fa) < jnp.abs(fb), a, b)
    y, ok2 = _segment_point(problem, y_a, d, s, options)
    mu = _floquet_point(problem, y, hill_basis, sorting, tol).multipliers
    y = _after(y, mu)
    V, sv = _null_vectors(problem, y, y[:-1])
    return y, s, ok & ok2 & bracket, it, mu, V, sv


@partial(jax.jit, static_argnames=("code", "hill_basis", "sorting", "options"))
def _locate_batch(problem, Ya, Yb, active, code, hill_basis, sorting, tol, options):
    return jax.vmap(lambda ya, yb, m: _locate_on_segment(problem, ya, yb, code, m, hill_basis, sorting, tol, options))(
        Ya, Yb, active)


def _null_vectors(problem: Problem, y, ref):
    """Right singular vectors of J_y for the two smallest singular values, and those values."""
    J = jax.jacfwd(lambda v: problem.residual(v[:-1], v[-1], ref))(y)
    _, s, Vt = jnp.linalg.svd(J, full_matrices=True)
    s_full = jnp.concatenate([s, jnp.zeros(1)])  # nz values; the (nz+1)-th is exactly 0
    return Vt[-2:], s_full[-2:]


_null_vectors_jit = jax.jit(_null_vectors)


def _locate_brackets(problem: Problem, Y, brackets, hill_basis, sorting, tol, options):
    """Locate every ``(code, i)`` bracket on the step ``Y[i] → Y[i+1]``: one vmapped call per code.

    Batches are padded to a multiple of 8 so that a new count rarely recompiles. Returns the
    outputs of :func:`_locate_on_segment` stacked in the order of ``brackets``.
    """
    out = [None] * len(brackets)
    for code in sorted({c for c, _ in brackets}):
        members = [j for j, (c, _) in enumerate(brackets) if c == code]
        pad = 8 * ((len(members) + 7) // 8)
        idx = _np.array([brackets[j][1] for j in members] + [0] * (pad - len(members)))
        active = _np.arange(pad) < len(members)
        res = _locate_batch(problem, jnp.asarray(Y[idx]), jnp.asarray(Y[idx + 1]), jnp.asarray(active), code,
                            hill_basis, sorting, tol, options)
        res = [_np.asarray(v) for v in res]
        for k, j in enumerate(members):
            out[j] = [v[k] for v in res]
    return [_np.stack(v) for v in zip(*out)]


def _omega_param(problem: Problem, y):
    y = _np.asarray(y)
    if problem.kind == "autonomous":
        return float(y[-2]), float(y[-1])
    return (float(y[-1]) if problem.param == "omega" else float(problem.omega)), float(y[-1])


def locate_events(branch, *, harmonics=None, sorting: str = "weight", tol: float | None = None,
                  options: NewtonOptions = NewtonOptions(), kinds=("branch_point", "period_doubling", "neimark_sacker")):
    """Locate branch points, Neimark–Sacker and period-doubling points of a branch with stability.

    Needs ``branch.multipliers`` (from :func:`hbjax.stability`). Branch-point brackets come from
    the continuation's sign changes of ``det_sign``; NS and PD brackets from sign changes of
    ``φ_NS``, ``φ_PD`` between consecutive points. All brackets are located in one compiled,
    vmapped call (see the module notes) and reported as :class:`hbjax.Event` with ``data``:
    ``multipliers`` at the event, ``s`` (position in the step, 0..1), ``iterations``; NS adds
    ``angle`` (arg μ of the critical pair; the torus frequency ratio is angle/2π); branch points
    add ``null_vectors`` (two right singular vectors of J_y) and ``singular_values``. Folds are
    kept as the continuation located them, with their multipliers added. ``kinds`` limits the
    located kinds (e.g. ``("branch_point",)`` for branch switching: each kind is its own compiled
    search). Returns a new :class:`hbjax.Branch` (events ordered along the branch).
    """
    from .stability import DEFAULT_TOL, floquet_rows, full_basis

    if branch.multipliers is None:
        raise ValueError("locate_events: run hb.stability(branch) first (branch.multipliers is None)")
    tol = branch.info.get("floquet_tol", DEFAULT_TOL) if tol is None else tol
    problem = branch.problem
    hill_basis = full_basis(problem.basis, problem.model, harmonics)
    Y = _np.asarray(branch.y)
    mu = _np.asarray(branch.multipliers)
    pd, ns = multiplier_test_functions(mu)

    unknown = set(kinds) - set(_KIND_CODES)
    if unknown:
        raise ValueError(f"kinds: unknown event kinds {sorted(unknown)}; choose from {sorted(_KIND_CODES)}")
    brackets = [(0, e.index) for e in branch.events if e.kind == "branch_point"]
    # values below `floor` are round-off, not a sign: e.g. φ_NS ≡ 0 for a conservative system
    # (μ_i μ_j = 1 identically), which has no Neimark–Sacker crossing however its sign flickers
    floor = 1e-9
    for i in range(len(Y) - 1):
        if _np.sign(pd[i]) * _np.sign(pd[i + 1]) < 0 and min(abs(pd[i]), abs(pd[i + 1])) > floor:
            brackets.append((1, i))
        if _np.sign(ns[i]) * _np.sign(ns[i + 1]) < 0 and min(abs(ns[i]), abs(ns[i + 1])) > floor:
            brackets.append((2, i))
    names = {0: "branch_point", 1: "period_doubling", 2: "neimark_sacker"}
    brackets = [(c, i) for c, i in brackets if names[c] in kinds]

    events, rejected = [], []
    folds = [e for e in branch.events if e.kind == "fold"]
    if folds:
        mf = floquet_rows(problem, _np.stack([_np.asarray(e.y) for e in folds]), hill_basis, sorting,
                          float(tol)).multipliers
        for e, m in zip(folds, mf):
            events.append((e.index, 0.5, _Event(kind=e.kind, index=e.index, omega=e.omega, param=e.param, X=e.X,
                                                 y=e.y, converged=e.converged, data={**e.data, "multipliers": m})))
    # events of kinds not located here stay as the continuation reported them (bracketed)
    events += [(e.index, 0.5, e) for e in branch.events if e.kind not in kinds and e.kind != "fold"]
    if brackets:
        ys, ss, oks, its, mus, Vs, svs = _locate_brackets(problem, Y, brackets, hill_basis, sorting, float(tol),
                                                         options)
        for j, (code, i) in enumerate(brackets):
            kind, y, m, ok = names[code], ys[j], mus[j], bool(oks[j])
            data = {"multipliers": m, "s": float(ss[j]), "iterations": int(its[j])}
            if kind == "neimark_sacker":
                # the critical pair: the product μ_a μ_b closest to 1; a real pair is a neutral saddle
                gap, a = min((abs(m[a] * m[b] - 1), a) for a in range(len(m)) for b in range(a + 1, len(m)))
                if abs(m[a].imag) < 1e-8 * max(1.0, abs(m[a])) or abs(abs(m[a]) - 1) > 1e-3:
                    rejected.append({"index": i, "y": y, "multipliers": m})
                    continue
                data["angle"] = float(abs(_np.angle(m[a])))
            if kind == "period_doubling" and _np.min(_np.abs(m + 1)) > 1e-3:
                ok = False
            if kind == "branch_point":
                data.update(null_vectors=Vs[j], singular_values=svs[j])
            omega, param = _omega_param(problem, y)
            ev = _Event(kind=kind, index=i, omega=omega, param=param, X=y[: problem.basis.n_coef], y=y,
                        converged=ok, data=data)
            events.append((i, float(ss[j]), ev))
    events.sort(key=lambda t: (t[0], t[1]))
    info = dict(branch.info)
    info["neutral_saddles"] = rejected
    return branch.replace(events=tuple(ev for _, _, ev in events), info=info)


def branch_switch_tangent(problem: Problem, y, t1):
    """Unit tangent of the second branch at a simple branch point ``y``.

    At a simple branch point the ``nz × (nz+1)`` Jacobian J_y has a two-dimensional kernel,
    spanned by the tangent ``t1`` of the branch we came along and that of the crossing branch
    (Keller 1977). The kernel is approximated by the right singular vectors of the two smallest
    singular values; the returned ``t2`` is the unit vector of that plane orthogonal to ``t1``
    (for a symmetry-breaking pitchfork, exactly the symmetry-breaking direction).
    """
    V, _ = _null_vectors_jit(problem, jnp.asarray(y), jnp.asarray(y[:-1]))
    V = _np.asarray(V)
    t1 = _np.asarray(t1) / _np.linalg.norm(t1)
    a = V @ t1
    t2 = V.T @ _np.array([-a[1], a[0]])
    t2 = t2 - (t2 @ t1) * t1
    return t2 / _np.linalg.norm(t2)


def switch_branch(branch, event, *, side: float = 1.0, h: float | None = None, bounds=None, ds=None, ds_min=None,
                  ds_max=None, max_points: int = 500, max_events: int = 16, options=None):
    """Follow the second branch through a located branch point: ``hb.switch_branch(branch, event)``.

    1. the tangent ``t2`` of the crossing branch from the kernel of the bordered Jacobian
       (:func:`branch_switch_tangent`);
    2. predictor ``y* + side·h·t2`` and Newton on ``[R(y); t2ᵀ(y − y* − side·h·t2)] = 0``
       (``h`` defaults to 2 % of ``max(1, ‖y*‖)``), checked to lie off the original branch;
    3. continuation of the new branch from that point (one compiled call, :func:`hbjax.continuation`'s
       core), away from the branch point, within ``bounds`` (default: the parent branch's λ range).

    ``side = ±1`` picks the half of the new branch (the two halves of a pitchfork are images
    under the broken symmetry). The returned :class:`hbjax.Branch` has ``info["switched_from"]``
    (the event) and ``info["switch_point"]`` (the corrected first point). Several switches at
    once: :func:`switch_starts` then :func:`trace_switches` (one batched continuation).
    """
    start = switch_start(branch, event, side=side, h=h, bounds=bounds, options=options)
    return trace_switches([start], ds=ds, ds_min=ds_min, ds_max=ds_max, max_points=max_points,
                          max_events=max_events, options=options)[0]


@dataclass(frozen=True)
class SwitchStart:
    """The corrected first point ``y1`` of a crossing branch, ready to be continued."""

    problem: Problem
    event: _Event
    y1: _np.ndarray
    tangent: _np.ndarray
    direction: float
    bounds: tuple


def switch_start(branch, event, *, side: float = 1.0, h: float | None = None, bounds=None,
                 options=None) -> SwitchStart:
    """Steps 1–2 of :func:`switch_branch`: the crossing branch's tangent and its corrected first point.

    Raises ``ValueError`` for bad input and ``RuntimeError`` when the corrector fails or falls back
    onto the original branch."""
    if event.kind != "branch_point":
        raise ValueError(f"event: switch_branch needs a 'branch_point' event, got {event.kind!r}")
    if not event.converged:
        raise ValueError("event: the branch point was not located; run hb.stability(branch) (locates events) first")
    if side not in (1, -1, 1.0, -1.0):
        raise ValueError(f"side: must be +1 or -1, got {side}")
    problem = branch.problem
    y_star = _np.asarray(event.y, dtype=float)
    t1 = _np.asarray(branch.tangent[event.index], dtype=float)
    t2 = branch_switch_tangent(problem, y_star, t1)
    h = 0.02 * max(1.0, float(_np.linalg.norm(y_star))) if h is None else float(h)
    if not (h > 0 and _np.isfinite(h)):
        raise ValueError(f"h: must be a finite number > 0, got {h}")
    target = y_star + float(side) * h * t2
    res = _switch_correct(problem, jnp.asarray(target), jnp.asarray(t2), jnp.asarray(y_star[:-1]),
                          options.newton if options is not None else NewtonOptions())
    if int(res.status) != NewtonStatus.CONVERGED:
        raise RuntimeError(f"switch_branch: the corrector on the new branch failed ({NewtonStatus(int(res.status)).message}); "
                           "try a smaller h")
    y1 = _np.asarray(res.y)
    off = abs(float(t2 @ (y1 - y_star)))
    along = abs(float(t1 @ (y1 - y_star) / _np.linalg.norm(t1)))
    if off < 0.5 * along:
        raise RuntimeError("switch_branch: the corrector fell back onto the original branch; try a smaller h")
    lam = branch.param
    lo, hi = (float(_np.min(lam)), float(_np.max(lam))) if bounds is None else _validate.interval("bounds", bounds)
    if not lo <= y1[-1] <= hi:
        raise ValueError(f"bounds: the first point of the new branch (λ = {y1[-1]}) lies outside {(lo, hi)}")
    dlam = y1[-1] - y_star[-1]
    direction = 1.0 if dlam > 0 else -1.0
    if abs(dlam) < 1e-14:
        direction = 1.0 if t2[-1] * side >= 0 else -1.0
    return SwitchStart(problem=problem, event=event, y1=y1, tangent=t2, direction=direction, bounds=(lo, hi))


def trace_switches(starts, *, ds=None, ds_min=None, ds_max=None, max_points: int = 500, max_events: int = 16,
                   options=None, warn: bool = True) -> list:
    """Step 3 of :func:`switch_branch` for several :class:`SwitchStart` at once: one batched continuation.

    The starts must share one problem structure and one ``bounds`` (step sizes are set from it)."""
    import importlib

    _cont = importlib.import_module("hbjax.continuation")
    if len({s.bounds for s in starts}) != 1:
        raise ValueError("starts: a batch of switches must share its bounds")
    lo, hi = starts[0].bounds
    opts = options or _cont.ContinuationOptions(max_points=max_points, max_events=max_events)
    steps = _cont.step_settings(hi - lo, (lo, hi), ds=ds, ds_min=ds_min, ds_max=ds_max)
    branches = _cont.run([s.problem for s in starts], [jnp.asarray(s.y1[:-1]) for s in starts],
                         [float(s.y1[-1]) for s in starts], [s.direction for s in starts], steps, opts, warn=warn)
    out = []
    for s, new in zip(starts, branches):
        info = dict(new.info)
        info.update(switched_from=s.event, switch_point=s.y1, switch_tangent=s.tangent)
        out.append(new.replace(info=info))
    return out


@partial(jax.jit, static_argnames=("options",))
def _switch_correct(problem, target, t2, ref, options):
    return newton(lambda v: jnp.concatenate([problem.residual(v[:-1], v[-1], ref), jnp.dot(t2, v - target)[None]]),
                  target, options)
