r"""Branch points and branch switching.

Branch switching at a simple branch point (Keller 1977): the kernel of the ``nz × (nz+1)`` Jacobian
is two-dimensional there, spanned by the tangent ``t1`` of the branch we came along and that of the
crossing branch; the latter is the unit vector of that plane orthogonal to ``t1``. The geometry shared with
:func:`hbjax.locate_events` (:mod:`hbjax._stability._along_branch`) lives here: the corrected point of a step's
secant (:func:`segment_point`), the kernel of ``J_y`` (:func:`null_vectors`) and the regular branch-point system
(:func:`refine_branch_point`).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import partial

import jax
import jax.numpy as jnp
import numpy as np

from .. import _validate
from .._jit import jit
from .._newton import Newton, newton
from .._problem import AbstractProblem
from .._results import RESULTS, HBError
from ._branch import Branch, Event
from ._driver import continue_branch, resolve
from ._palc import PALC

__all__ = ["switch_branch", "switch_start", "trace_switches", "SwitchStart", "branch_switch_tangent",
           "branch_point_on_segment", "branch_point_source", "segment_point", "null_vectors", "null_vectors_jit",
           "refine_branch_point"]


def segment_point(problem: AbstractProblem, y_a, d, sigma, solver: Newton):
    """The point of the branch on the hyperplane ``dᵀ(y − y_a − σd) = 0`` (Newton from ``y_a + σd``)."""
    target = y_a + sigma * d
    ref = y_a[:-1]
    res = newton(problem.bordered(d, target, ref), target, solver)
    return res.y, res.status == RESULTS.CONVERGED


_segment_point_jit = jit(segment_point, static_argnames=("solver",))


def null_vectors(problem: AbstractProblem, y, ref):
    """Right singular vectors of J_y for the two smallest singular values, and those values."""
    J = jax.jacfwd(lambda v: problem.residual(v[:-1], v[-1], ref))(y)
    _, s, Vt = jnp.linalg.svd(J, full_matrices=True)
    s_full = jnp.concatenate([s, jnp.zeros(1)])  # nz values; the (nz+1)-th is exactly 0
    return Vt[-2:], s_full[-2:]


null_vectors_jit = jit(null_vectors)


@partial(jit, static_argnames=("solver",))
def refine_branch_point(problem: AbstractProblem, y0, solver: Newton):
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


# -- branch switching -------------------------------------------------------------------------------
def branch_switch_tangent(problem: AbstractProblem, y, t1):
    """Unit tangent of the second branch at a simple branch point ``y`` (the module notes).

    The kernel is approximated by the right singular vectors of the two smallest singular values; the
    returned ``t2`` is the unit vector of that plane orthogonal to ``t1`` (for a symmetry-breaking
    pitchfork, exactly the symmetry-breaking direction)."""
    V, _ = null_vectors_jit(problem, jnp.asarray(y), jnp.asarray(y[:-1]))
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
        y, ok, mu = refine_branch_point(problem, jnp.asarray(g), newton)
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
