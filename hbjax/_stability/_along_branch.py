r"""Stability along a branch (:func:`stability`), the events that need Floquet multipliers (:func:`locate_events`),
and the Floquet method used when none is given (:func:`default_floquet_method`).

:func:`stability` runs a Floquet method at every point (Hill's, :mod:`hbjax._stability._hill`, or the saltation
monodromy for exact friction elements, :mod:`hbjax._stability._saltation`; one batched pass) and
then :func:`locate_events`: the events whose test functions need multipliers (period doubling,
Neimark–Sacker, :mod:`hbjax._continuation._events`) are bracketed by sign changes between consecutive points and
located by the same Illinois solver as the in-loop events (:mod:`hbjax._bracket`), on the corrected
points ``y(σ)`` of the step's secant ``d``, each solved on the hyperplane ``dᵀ(y − y_a − σd) = 0``.
Every evaluation is a Newton correction plus a Hill eigendecomposition; all brackets of one kind are
located in one compiled, vmapped call. Folds and branch points, located during the continuation,
get their multipliers; branch points also the two right singular vectors of ``J_y`` (the kernel
plane that :func:`hbjax.switch_branch` needs, :mod:`hbjax._continuation._switch`).
"""

from __future__ import annotations

import warnings
from dataclasses import replace
from functools import partial

import jax
import jax.numpy as jnp
import numpy as np

from .. import _bracket
from .._continuation._branch import Branch, Event
from .._continuation._events import AbstractEvent, NeimarkSacker, PeriodDoubling, PointInfo
from .._continuation._switch import null_vectors_jit, refine_branch_point, segment_point
from .._jit import jit
from .._lapack import after
from .._newton import Newton
from ..model import Model
from ._base import floquet_rows, resolved
from ._hill import Hill, floquet_method
from ._arnoldi import HillArnoldi
from ._saltation import Saltation, contacts

__all__ = ["stability", "locate_events", "default_floquet_method", "checked_floquet_rows", "FLOQUET_EVENTS"]

#: from this many DOFs, :func:`default_floquet_method` picks :class:`HillArnoldi` where it applies
ARNOLDI_MIN_DOFS = 256

FLOQUET_EVENTS = {"period_doubling": PeriodDoubling(), "neimark_sacker": NeimarkSacker()}


_FLOOR = 1e-9  # |φ|^(1/m) below this is round-off, not a sign (e.g. φ_NS ≡ 0 for a conservative system)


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
                y_bp, ok_bp, mu_bp = refine_branch_point(problem, jnp.asarray(e.y), solver)
                y_bp = np.asarray(y_bp) if bool(ok_bp) else np.asarray(e.y)
                V, sv = null_vectors_jit(problem, jnp.asarray(y_bp), jnp.asarray(y_bp[:-1]))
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
    if not given and isinstance(hill, HillArnoldi):
        warnings.warn(f"hb.stability: {branch.problem.model.n_dof} DOFs, so the default is HillArnoldi, which computes "
                      f"only the {2 * hill.pairs} Floquet exponents nearest i*{hill.shift}*omega (a least-damped mode "
                      "far from the shift is not seen); pass method=hb.Hill() for the full spectrum (dense, "
                      "O((2n)^3) per point)", RuntimeWarning, stacklevel=2)
    hill = resolved(hill, branch.problem, branch.y)
    fl, fallback = checked_floquet_rows(branch.problem, branch.y, hill)
    info = dict(branch.info)
    info.update(n_unstable=np.asarray(fl.n_unstable), exponents=np.asarray(fl.exponents), floquet_tol=float(hill.tol),
                floquet_sorting=getattr(hill, "sorting", None), floquet_harmonics=getattr(hill, "harmonics", None),
                floquet_method=_undecided(hill), floquet_fallback=fallback)
    info.update(getattr(hill, "branch_info", lambda fl: {})(fl))      # a method's own per-point results
    out = branch.replace(stable=np.asarray(fl.stable), multipliers=np.asarray(fl.multipliers), info=info)
    return locate_events(out, method=hill, newton=newton) if locate else out


def default_floquet_method(model: Model):
    """The Floquet method :func:`hbjax.stability` uses when none is given: :class:`Saltation` (exact) for a
    model whose hysteretic elements are all exact Jenkins elements (at least one), :class:`hbjax.Hill`
    elsewhere (smooth models; the AFT Jenkins element, which has no transition angles); a model that names its own
    (``model.default_floquet_method()`` not None: the tuned cyclic model's per-nodal-diameter Hill) gets that; a
    forced structure of at least :data:`ARNOLDI_MIN_DOFS` DOFs that :class:`HillArnoldi` applies to gets it (the
    dense Hill matrix and the saltation monodromy are ``O((2n)^3)`` per point there, issue 29), and
    :func:`stability` then warns that only the exponents nearest the shift are computed."""
    own = getattr(model, "default_floquet_method", None)
    method = own() if callable(own) else None
    if method is not None:
        return method
    if model.n_dof >= ARNOLDI_MIN_DOFS and HillArnoldi.applies(model):
        return HillArnoldi()
    try:
        contacts(model)
    except ValueError:
        return Hill()
    return Saltation()


def checked_floquet_rows(problem, Y, method, where: str = "hb.stability"):
    """:func:`hbjax._stability._base.floquet_rows` with a fallback: rows where :class:`Saltation` could not build
    the monodromy (a failed transition search or a non-finite Φ: NaN multipliers) are recomputed by Hill's
    method (same ``tol``), with a RuntimeWarning naming them. Returns ``(Floquet, fallback indices)``."""
    fl = floquet_rows(problem, Y, method)
    if not isinstance(method, Saltation):
        return fl, np.zeros(0, dtype=int)
    bad = np.flatnonzero(~np.all(np.isfinite(np.asarray(fl.multipliers)), axis=-1))
    if bad.size:
        warnings.warn(f"{where}: the saltation monodromy could not be built at {bad.size} of {len(fl.stable)} "
                      f"points (indices {bad.tolist()[:10]}{' ...' if bad.size > 10 else ''}: transition search "
                      "failed or non-finite Φ); Hill's multipliers (approximate for hysteresis) are used there",
                      RuntimeWarning, stacklevel=3)
        hill = floquet_rows(problem, np.asarray(Y)[bad], Hill(tol=method.tol))
        fl = jax.tree_util.tree_map(lambda a, b: _set_rows(a, bad, b), fl, hill)
        # a point without finite multipliers either way (e.g. a non-finite orbit) is not called stable
        fl = fl.replace(stable=np.asarray(fl.stable) & np.all(np.isfinite(np.asarray(fl.multipliers)), axis=-1))
    return fl, bad


def _set_rows(a, rows, b):
    a = np.array(a, dtype=np.result_type(a, b))
    a[rows] = b
    return a
