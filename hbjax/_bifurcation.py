r"""Stability along a branch, the events that need Floquet multipliers, and branch switching.

:func:`stability` runs a Floquet method at every point (Hill's, :mod:`hbjax._stability`, or the saltation
monodromy for exact friction elements, :mod:`hbjax._piecewise_monodromy`; one batched pass) and
then :func:`locate_events`: the events whose test functions need multipliers (period doubling,
Neimark–Sacker, :mod:`hbjax._events`) are bracketed by sign changes between consecutive points and
located by the same Illinois solver as the in-loop events (:mod:`hbjax._bracket`), on the corrected
points ``y(σ)`` of the step's secant ``d``, each solved on the hyperplane ``dᵀ(y − y_a − σd) = 0``.
Every evaluation is a Newton correction plus a Hill eigendecomposition; all brackets of one kind are
located in one compiled, vmapped call. Folds and branch points, located during the continuation,
get their multipliers; branch points also the two right singular vectors of ``J_y`` (the kernel
plane that :func:`switch_branch` needs).

Branch switching at a simple branch point (Keller 1977): the kernel of the ``nz × (nz+1)`` Jacobian
is two-dimensional there, spanned by the tangent ``t1`` of the branch we came along and that of the
crossing branch; the latter is the unit vector of that plane orthogonal to ``t1``.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from functools import partial

import jax
import jax.numpy as jnp
import numpy as np

from . import _bracket, _validate
from ._branch import Branch, Event
from ._continuation import continue_branch, resolve
from ._events import AbstractEvent, NeimarkSacker, PeriodDoubling, PointInfo
from ._jit import jit
from ._lapack import after
from ._newton import Newton, newton
from ._palc import PALC
from ._piecewise_monodromy import checked_floquet_rows, default_floquet_method
from ._problem import AbstractProblem
from ._results import RESULTS, HBError
from ._stability import Hill, floquet_method, resolved

__all__ = ["stability", "locate_events", "switch_branch", "switch_start", "trace_switches", "SwitchStart",
           "branch_switch_tangent", "branch_point_on_segment", "branch_point_source", "FLOQUET_EVENTS"]

FLOQUET_EVENTS = {"period_doubling": PeriodDoubling(), "neimark_sacker": NeimarkSacker()}
_FLOOR = 1e-9  # |φ|^(1/m) below this is round-off, not a sign (e.g. φ_NS ≡ 0 for a conservative system)


def segment_point(problem: AbstractProblem, y_a, d, sigma, solver: Newton):
    """The point of the branch on the hyperplane ``dᵀ(y − y_a − σd) = 0`` (Newton from ``y_a + σd``)."""
    target = y_a + sigma * d
    ref = y_a[:-1]
    res = newton(problem.bordered(d, target, ref), target, solver)
    return res.y, res.status == RESULTS.CONVERGED


_segment_point_jit = jit(segment_point, static_argnames=("solver",))


def _locate_on_segment(problem, event: AbstractEvent, y_a, y_b, active, method, solver: Newton):
    """Illinois root of ``event``'s test function on the step [y_a, y_b]: ``(y, σ, converged, iterations, μ)``."""
    d = y_b - y_a

    def raw(sigma):
        y, ok = segment_point(problem, y_a, d, sigma, solver)
        mu = method.floquet_point(problem, after(y, ok)).multipliers
        sign, log = event.value(problem, PointInfo(y=y, tangent=d, bp_sign=0.0, bp_log=0.0, multipliers=mu))
        return sign, log, y, ok, mu

    sa, la, _, ok_a, _ = raw(0.0)
    d = after(d, sa, la)
    sb, lb, _, ok_b, _ = raw(1.0)
    ref = jnp.where(jnp.isfinite(0.5 * (la + lb)), 0.5 * (la + lb), 0.0)

    def value(sigma):
        sign, log, y, ok, mu = raw(sigma)
        return sign * jnp.exp(jnp.clip(log - ref, -700.0, 700.0)), (y, ok, mu)

    bracket = (sa * sb < 0) & active & ok_a & ok_b
    fa = jnp.where(bracket, sa * jnp.exp(la - ref), -1.0)
    fb = jnp.where(bracket, sb * jnp.exp(lb - ref), 1.0)
    sigma, _, (y, ok, mu), brk = _bracket.find_root(value, 0.0, fa, 1.0, fb, xtol=1e-12, max_iter=60)
    return y, sigma, bracket & ok, brk.it, mu


@partial(jit, static_argnames=("event", "method", "solver"))
def _locate_batch(problem, event, Ya, Yb, active, method, solver):
    return jax.vmap(lambda ya, yb, m: _locate_on_segment(problem, event, ya, yb, m, method, solver))(Ya, Yb, active)


def _null_vectors(problem: AbstractProblem, y, ref):
    """Right singular vectors of J_y for the two smallest singular values, and those values."""
    J = jax.jacfwd(lambda v: problem.residual(v[:-1], v[-1], ref))(y)
    _, s, Vt = jnp.linalg.svd(J, full_matrices=True)
    s_full = jnp.concatenate([s, jnp.zeros(1)])  # nz values; the (nz+1)-th is exactly 0
    return Vt[-2:], s_full[-2:]


_null_vectors_jit = jit(_null_vectors)


@partial(jit, static_argnames=("solver",))
def _refine_branch_point(problem: AbstractProblem, y0, solver: Newton):
    """Newton on the regular branch-point system (Moore 1980; Govaerts 2000, §7.1) from a bracketed point:

    ``R(y) + μψ = 0,  J_y(y)ᵀψ = 0,  ψᵀψ = 1``  in ``(y, μ, ψ)``, ``μ = 0`` at a simple branch point.

    Next to a branch point the hyperplane corrections of the bracketing solver are ill-conditioned (both
    branches cross the hyperplane), so its point is accurate to ~1e-6 only; this system is regular there.
    Returns the refined ``y``, whether Newton converged, and ``μ``.
    """
    ref = y0[:-1]
    R = lambda y: problem.residual(y[:-1], y[-1], ref)  # noqa: E731
    J0 = jax.jacfwd(R)(y0)
    U, _, _ = jnp.linalg.svd(J0)
    psi0 = U[:, -1]
    n1 = y0.shape[0]

    def G(u):
        y, mu, psi = u[:n1], u[n1], u[n1 + 1:]
        r, vjp = jax.vjp(R, y)
        return jnp.concatenate([r + mu * psi, vjp(psi)[0], (jnp.dot(psi, psi) - 1.0)[None]])

    res = newton(G, jnp.concatenate([y0, jnp.zeros(1), psi0]), solver)
    return res.y[:n1], res.status == RESULTS.CONVERGED, res.y[n1]


@partial(jit, static_argnames=("event",))
def _values_at(problem, event, Y, mu):
    return jax.vmap(lambda y, m: event.value(problem, PointInfo(y=y, tangent=y, bp_sign=0.0, bp_log=0.0,
                                                               multipliers=m)))(Y, mu)


def _pad(idx, n_pad):
    return np.concatenate([idx, np.zeros(n_pad - len(idx), dtype=int)])


def locate_events(branch: Branch, *, method: Hill | None = None, harmonics=None, sorting: str | None = None,
                  tol: float | None = None, newton: Newton = Newton(), options: Newton | None = None,
                  kinds=("branch_point", "period_doubling", "neimark_sacker")) -> Branch:
    """Locate the Floquet events of a branch with stability and complete the continuation's events.

    Needs ``branch.multipliers`` (from :func:`stability`). Period-doubling and Neimark–Sacker points
    (``kinds``) are located as the module notes say and reported as :class:`hbjax.Event` with ``data``:
    ``multipliers`` at the event, ``s`` (position in the step, 0..1), ``iterations``; NS adds ``angle``
    (arg μ of the critical pair; the torus frequency ratio is angle/2π); a real pair with μ_a μ_b = 1
    (a neutral saddle) is listed in ``info["neutral_saddles"]`` instead. Folds and branch points from the
    continuation gain their ``multipliers``; branch points (``"branch_point"`` in ``kinds``) also
    ``null_vectors`` and ``singular_values``. Returns a new :class:`hbjax.Branch`, events ordered along it.
    """
    if branch.multipliers is None:
        raise ValueError("locate_events: run hb.stability(branch) first (branch.multipliers is None)")
    unknown = set(kinds) - {"branch_point", *FLOQUET_EVENTS}
    if unknown:
        raise ValueError(f"kinds: unknown event kinds {sorted(unknown)}; choose from "
                         f"{sorted({'branch_point', *FLOQUET_EVENTS})}")
    solver = options or newton
    hill = floquet_method(method, harmonics, sorting, tol) if (method or harmonics or sorting or tol is not None) \
        else branch.info.get("floquet_method", default_floquet_method(branch.problem.model))
    problem = branch.problem
    Y = np.asarray(branch.y)
    mu = np.asarray(branch.multipliers)
    hill = resolved(hill, problem, Y)

    ordered = []
    located = [e for e in branch.events if e.kind in ("fold", "branch_point")]
    if located:
        m_at = checked_floquet_rows(problem, np.stack([np.asarray(e.y) for e in located]), hill,
                                    "hb.locate_events")[0].multipliers
        bps = [e for e in located if e.kind == "branch_point"]
        nv = {}
        if bps and "branch_point" in kinds:
            for e in bps:
                y_bp, ok_bp, mu_bp = _refine_branch_point(problem, jnp.asarray(e.y), solver)
                y_bp = np.asarray(y_bp) if bool(ok_bp) else np.asarray(e.y)
                V, sv = _null_vectors_jit(problem, jnp.asarray(y_bp), jnp.asarray(y_bp[:-1]))
                nv[id(e)] = dict(y=y_bp, null_vectors=np.asarray(V), singular_values=np.asarray(sv),
                                 refined=bool(ok_bp))
        for e, m in zip(located, m_at):
            extra = dict(nv.get(id(e), {}))
            y_new = extra.pop("y", None)
            if y_new is not None:
                e = Event(kind=e.kind, index=e.index, omega=float(problem.omega_of(y_new)), param=float(y_new[-1]),
                          X=problem.X_of(y_new), y=y_new, converged=e.converged or extra["refined"], data=e.data)
                m = checked_floquet_rows(problem, y_new[None], hill, "hb.locate_events")[0].multipliers[0]
            ordered.append((e.index, 0.5, _with(e, multipliers=m, **extra)))
    ordered += [(e.index, 0.5, e) for e in branch.events if e.kind not in ("fold", "branch_point")
                and e.kind not in kinds]
    rejected = []
    for kind in [k for k in FLOQUET_EVENTS if k in kinds]:
        event = FLOQUET_EVENTS[kind]
        sign, log = (np.asarray(v) for v in _values_at(problem, event, jnp.asarray(Y), jnp.asarray(mu)))
        m_factors = event.n_factors(mu.shape[-1])
        big = np.exp(log / m_factors) > _FLOOR
        idx = np.flatnonzero((sign[:-1] * sign[1:] < 0) & big[:-1] & big[1:])
        if idx.size == 0:
            continue
        n_pad = 8 * ((len(idx) + 7) // 8)
        active = np.arange(n_pad) < len(idx)
        ys, ss, oks, its, mus = (np.asarray(v) for v in _locate_batch(
            problem, event, jnp.asarray(Y[_pad(idx, n_pad)]), jnp.asarray(Y[_pad(idx, n_pad) + 1]),
            jnp.asarray(active), hill, solver))
        for j, i in enumerate(idx):
            info = PointInfo(y=ys[j], tangent=None, bp_sign=None, bp_log=None, multipliers=mus[j])
            keep, extra = event.check(info)
            if not keep:
                rejected.append({"index": int(i), "y": ys[j], "multipliers": mus[j]})
                continue
            ok = bool(oks[j]) and extra.pop("converged", True)
            data = {"multipliers": mus[j], "s": float(ss[j]), "iterations": int(its[j]), **extra}
            ordered.append((int(i), float(ss[j]), Event(kind=kind, index=int(i), omega=float(problem.omega_of(ys[j])),
                                                         param=float(ys[j][-1]), X=problem.X_of(ys[j]), y=ys[j],
                                                         converged=ok, data=data)))
    ordered.sort(key=lambda t: (t[0], t[1]))
    info = dict(branch.info)
    info["neutral_saddles"] = rejected
    return branch.replace(events=tuple(ev for _, _, ev in ordered), info=info)


def _undecided(method):
    """``method`` as a caller may pass it again, to another problem too (Hill's parity decided anew there)."""
    return replace(method, decided=False) if isinstance(method, Hill) else method


def _with(e: Event, **data) -> Event:
    return Event(kind=e.kind, index=e.index, omega=e.omega, param=e.param, X=e.X, y=e.y, converged=e.converged,
                 data={**e.data, **data})


def stability(branch: Branch, *, method=None, harmonics: int | None = None, sorting: str | None = None,
              tol: float | None = None, locate: bool = True, newton: Newton = Newton()) -> Branch:
    """Stability along a branch and its stability events, as a new :class:`hbjax.Branch`.

    Fills ``stable`` (bool per point) and ``multipliers`` (n_points, m) by the Floquet ``method``.
    Default: :class:`hbjax.Saltation` (the exact monodromy of the piecewise-smooth orbit) for a model with
    exact Jenkins friction elements, :class:`hbjax.Hill` elsewhere (:func:`default_floquet_method`); Hill's
    fields may also be given as keywords (then Hill, also for friction), and :class:`hbjax.Monodromy` is far
    cheaper for smooth models at many harmonics. Points where the saltation monodromy cannot be built get
    Hill's multipliers, with a RuntimeWarning, and are listed in ``info["floquet_fallback"]``. ``info`` gains
    ``n_unstable``, ``exponents``, ``floquet_tol`` and ``floquet_method``. With ``locate`` (default)
    :func:`locate_events` follows (with the same method).
    """
    given = method is not None or harmonics is not None or sorting is not None or tol is not None
    hill = floquet_method(method, harmonics, sorting, tol) if given else default_floquet_method(branch.problem.model)
    hill = resolved(hill, branch.problem, branch.y)
    fl, fallback = checked_floquet_rows(branch.problem, branch.y, hill)
    info = dict(branch.info)
    info.update(n_unstable=np.asarray(fl.n_unstable), exponents=np.asarray(fl.exponents), floquet_tol=float(hill.tol),
                floquet_sorting=getattr(hill, "sorting", None), floquet_harmonics=getattr(hill, "harmonics", None),
                floquet_method=_undecided(hill), floquet_fallback=fallback)
    out = branch.replace(stable=np.asarray(fl.stable), multipliers=np.asarray(fl.multipliers), info=info)
    return locate_events(out, method=hill, newton=newton) if locate else out


# -- branch switching -------------------------------------------------------------------------------
def branch_switch_tangent(problem: AbstractProblem, y, t1):
    """Unit tangent of the second branch at a simple branch point ``y`` (the module notes).

    The kernel is approximated by the right singular vectors of the two smallest singular values; the
    returned ``t2`` is the unit vector of that plane orthogonal to ``t1`` (for a symmetry-breaking
    pitchfork, exactly the symmetry-breaking direction)."""
    V, _ = _null_vectors_jit(problem, jnp.asarray(y), jnp.asarray(y[:-1]))
    V = np.asarray(V)
    t1 = np.asarray(t1) / np.linalg.norm(t1)
    a = V @ t1
    t2 = V.T @ np.array([-a[1], a[0]])
    t2 = t2 - (t2 @ t1) * t1
    return t2 / np.linalg.norm(t2)


def branch_point_on_segment(problem: AbstractProblem, y_a, y_b, *, param: float | None = None,
                            newton: Newton = Newton(), tol: float = 1e-6):
    """A simple branch point between two stored points ``y_a``, ``y_b`` of a branch, and the branch's direction there.

    For branches kept without their tangents or their located events (e.g. a thinned catalogue, every 5th point in
    float32): the guess is the chord point at λ = ``param`` (the midpoint without it), refined by Newton on the
    regular branch-point system ``R(y) + μψ = 0, J_yᵀψ = 0, ψᵀψ = 1`` (Moore 1980), which converges to the branch
    point itself, whatever the accuracy of the stored points. The direction ``t1`` is the unit chord ``y_b − y_a``:
    :func:`branch_switch_tangent` only uses its projection on the two-dimensional kernel there.

    Where that system is singular (a branch point that is not simple, e.g. of an equivariant pitchfork with a
    two-dimensional irreducible representation) or converges to another branch point, ``y*`` is, as the
    bracketing solver's unrefined location, the point of the branch at λ = ``param`` (secant method in the
    position of the hyperplane ⟂ the chord).

    Returns ``(y*, t1)``; raises :class:`hbjax.HBError` when neither is found (e.g. ``param`` is not on this
    segment of the branch)."""
    y_a, y_b = np.asarray(y_a, dtype=float), np.asarray(y_b, dtype=float)
    d = y_b - y_a
    if not np.linalg.norm(d) > 0:
        raise ValueError("y_a, y_b: the two points coincide")
    w = 0.5
    if param is not None and d[-1] != 0:
        w = float(np.clip((param - y_a[-1]) / d[-1], 0.0, 1.0))
    chord = y_a + w * d
    on, ok_on = _segment_point_jit(problem, jnp.asarray(y_a), jnp.asarray(d), w, newton)
    # guesses, best first: the chord point corrected onto the branch (hyperplane ⟂ chord), the chord point, the ends
    guesses = ([np.asarray(on)] if bool(ok_on) else []) + [chord, y_a, y_b]
    why = "Newton on the branch-point system did not converge"
    for g in guesses:
        y, ok, mu = _refine_branch_point(problem, jnp.asarray(g), newton)
        y = np.asarray(y)
        if not bool(ok) or abs(float(mu)) > 1e-8 * max(1.0, float(np.linalg.norm(y))):
            continue
        if param is not None and abs(y[-1] - param) > tol:
            why = f"converged to the branch point at λ = {y[-1]:.8g}, not {param:.8g}"
            continue
        return y, d / np.linalg.norm(d)
    if param is not None:
        # not a simple branch point (e.g. a kernel of dimension > 2 at an equivariant pitchfork, where the
        # system above is singular): as the bracketing solver did, the point of the branch at λ = param, by the
        # secant method in the position σ of the hyperplane ⟂ the chord
        def lam_at(sigma):
            y, ok = _segment_point_jit(problem, jnp.asarray(y_a), jnp.asarray(d), float(sigma), newton)
            return np.asarray(y), bool(ok)

        pts = [(w, *lam_at(w)), (w + (0.02 if w <= 0.5 else -0.02), *lam_at(w + (0.02 if w <= 0.5 else -0.02)))]
        for _ in range(30):
            (s0, y0, ok0), (s1, y1, ok1) = pts[-2], pts[-1]
            if not (ok0 and ok1):
                break
            if abs(y1[-1] - param) <= 1e-10:
                return y1, d / np.linalg.norm(d)
            f0, f1 = y0[-1] - param, y1[-1] - param
            if f1 == f0:
                break
            s2 = s1 - f1 * (s1 - s0) / (f1 - f0)
            if not -0.5 <= s2 <= 1.5:
                break
            pts.append((s2, *lam_at(s2)))
        why += "; no point of the branch at that λ near the segment either"
    raise HBError(f"branch_point_on_segment: {why}", RESULTS.MAX_ITERATIONS)


def branch_point_source(problem: AbstractProblem, y_star, t1, *, param: float | None = None) -> tuple[Branch, Event]:
    """A one-point :class:`hbjax.Branch` (tangent ``t1``) and its branch-point :class:`hbjax.Event` at ``y_star``:
    what :func:`switch_start` needs to switch at a branch point known only by its location and the direction of the
    branch through it (``param``: the event's λ as recorded, default ``y_star[-1]``)."""
    y_star = np.asarray(y_star, dtype=float)
    branch = Branch(problem=problem, y=y_star[None], tangent=np.asarray(t1, dtype=float)[None],
                    iterations=np.zeros(1, dtype=int), det_sign=np.ones(1), status=RESULTS.CONVERGED)
    event = Event(kind="branch_point", index=0, omega=float(problem.omega_of(y_star)),
                  param=float(y_star[-1]) if param is None else float(param), X=problem.X_of(y_star), y=y_star,
                  converged=True)
    return branch, event


@dataclass(frozen=True)
class SwitchStart:
    """The corrected first point ``y1`` of a crossing branch, ready to be continued."""

    problem: AbstractProblem
    event: Event
    y1: np.ndarray
    tangent: np.ndarray
    direction: float
    bounds: tuple


@partial(jit, static_argnames=("solver",))
def _switch_correct(problem, target, t2, ref, solver):
    return newton(problem.bordered(t2, target, ref), target, solver)


def switch_start(branch: Branch, event: Event, *, side: float = 1.0, h: float | None = None, bounds=None,
                 newton: Newton = Newton(), options=None) -> SwitchStart:
    """Steps 1–2 of :func:`switch_branch`: the crossing branch's tangent and its corrected first point.

    Raises ``ValueError`` for bad input and :class:`hbjax.HBError` when the corrector fails or falls back
    onto the original branch."""
    if event.kind != "branch_point":
        raise ValueError(f"event: switch_branch needs a 'branch_point' event, got {event.kind!r}")
    if not event.converged:
        raise ValueError("event: the branch point was not located (converged is False); trace the branch again "
                         "with smaller steps")
    if side not in (1, -1, 1.0, -1.0):
        raise ValueError(f"side: must be +1 or -1, got {side}")
    solver = getattr(options, "newton", None) or newton
    problem = branch.problem
    y_star = np.asarray(event.y, dtype=float)
    t1 = np.asarray(branch.tangent[event.index], dtype=float)
    t2 = branch_switch_tangent(problem, y_star, t1)
    h = 0.02 * max(1.0, float(np.linalg.norm(y_star))) if h is None else float(h)
    if not (h > 0 and np.isfinite(h)):
        raise ValueError(f"h: must be a finite number > 0, got {h}")
    target = y_star + float(side) * h * t2
    res = _switch_correct(problem, jnp.asarray(target), jnp.asarray(t2), jnp.asarray(y_star[:-1]), solver)
    status = RESULTS(int(res.status))
    if status != RESULTS.CONVERGED:
        raise HBError(f"switch_branch: the corrector on the new branch failed ({status.message}); try a smaller h",
                      status)
    y1 = np.asarray(res.y)
    off = abs(float(t2 @ (y1 - y_star)))
    along = abs(float(t1 @ (y1 - y_star) / np.linalg.norm(t1)))
    if off < 0.5 * along:
        raise HBError("switch_branch: the corrector fell back onto the original branch; try a smaller h",
                      RESULTS.START_FAILED)
    lam = branch.param
    lo, hi = (float(np.min(lam)), float(np.max(lam))) if bounds is None else _validate.interval("bounds", bounds)
    if not lo <= y1[-1] <= hi:
        raise ValueError(f"bounds: the first point of the new branch (λ = {y1[-1]}) lies outside {(lo, hi)}")
    dlam = y1[-1] - y_star[-1]
    direction = 1.0 if dlam > 0 else -1.0
    if abs(dlam) < 1e-14:
        direction = 1.0 if t2[-1] * side >= 0 else -1.0
    return SwitchStart(problem=problem, event=event, y1=y1, tangent=t2, direction=direction, bounds=(lo, hi))


def trace_switches(starts: list[SwitchStart], *, palc: PALC | None = None, ds=None, ds_min=None, ds_max=None,
                   weights=None, max_points: int | None = None, max_events: int | None = None, newton=None,
                   options=None, batching: str = "auto", throw: bool = False, warn: bool = True,
                   **kwargs) -> list[Branch]:
    """Step 3 of :func:`switch_branch` for several :class:`SwitchStart` at once: one batched continuation.

    The starts must share one problem structure and one ``bounds``. Step keywords as in :func:`hbjax.frf`;
    others go to :func:`hbjax.continue_branch`. ``warn=False`` leaves failed branches to the caller."""
    if len({s.bounds for s in starts}) != 1:
        raise ValueError("starts: a batch of switches must share its bounds")
    palc, loop = resolve(palc, ds=ds, ds_min=ds_min, ds_max=ds_max, weights=weights, options=options,
                         max_points=max_points, max_events=max_events, newton=newton, batching=batching)
    branches = continue_branch([s.problem for s in starts], [s.y1 for s in starts], starts[0].bounds,
                               direction=[s.direction for s in starts], palc=palc, throw=throw,
                               warn=warn, where="switch_branch", **loop, **kwargs)
    out = []
    for s, new in zip(starts, branches):
        info = dict(new.info)
        info.update(switched_from=s.event, switch_point=s.y1, switch_tangent=s.tangent)
        out.append(new.replace(info=info))
    return out


def switch_branch(branch: Branch, event: Event, *, side: float = 1.0, h: float | None = None, bounds=None,
                  newton: Newton = Newton(), throw: bool = False, **kwargs) -> Branch:
    """Follow the second branch through a located branch point: ``hb.switch_branch(branch, event)``.

    1. the tangent ``t2`` of the crossing branch from the kernel of the bordered Jacobian
       (:func:`branch_switch_tangent`);
    2. predictor ``y* + side·h·t2`` and Newton on ``[R(y); t2ᵀ(y − y* − side·h·t2)] = 0``
       (``h`` defaults to 2 % of ``max(1, ‖y*‖)``), checked to lie off the original branch;
    3. continuation of the new branch from that point, away from the branch point, within ``bounds``
       (default: the parent branch's λ range).

    ``side = ±1`` picks the half of the new branch (the two halves of a pitchfork are images under the
    broken symmetry). The returned :class:`hbjax.Branch` has ``info["switched_from"]`` (the event) and
    ``info["switch_point"]`` (the corrected first point). Several switches at once: :func:`switch_start`
    then :func:`trace_switches` (one batched continuation).
    """
    start = switch_start(branch, event, side=side, h=h, bounds=bounds, newton=newton)
    return trace_switches([start], throw=throw, newton=newton, **kwargs)[0]
