"""Chapter 7 studies of the Coulomb frictional oscillator: steady states, stops maps, zero-stop approximations.

Model (dimensionless, m = k = Q1 = 1): ``v'' + 2ξv' + v = sin(Ωt) - sign(v') β (1 + η sin(Ωt + δ))`` with
β = fN0/Q1, η = N1/N0, Ω = ω/ω_n, ξ = c/(2√(km)). Units of the results: displacement Q1/k, velocity ω Q1/k (the
thesis's normalisation of Fig 7.7: dv/dt divided by ω Q1/k), dissipation per cycle Q1²/k.

* :func:`coulomb_steady_state` solves for the steady state as an exact periodic orbit (shooting on the
  event-driven period map, :mod:`hbjax.timeint.coulomb.shooting`), in balanced compiled batches; arrays in,
  arrays out, every point with a status and a reason (:attr:`CoulombSteadyState.message`).
* :func:`stops_map` runs a (β, Ω) grid (Fig 7.5); :func:`hbjax.plot.stops_map` draws it with its failures marked;
  :func:`one_stop_band_widths` measures the width in Ω of the one-stop bands between the zero- and two-stop
  regions.
* :func:`den_hartog_max_displacement`, :func:`zero_stop_max_velocity`, :func:`hong_liu_max_velocity`: the
  zero-stop (0 stops per cycle) approximations of eq. 7.16 (Den Hartog 1931; Hong & Liu 2001).
"""

from __future__ import annotations

import warnings

import jax
import jax.numpy as jnp
import numpy as np

from .. import _validate
from .._pytree import Pytree, is_concrete
from ..timeint.coulomb import exact as _exact
from ..timeint.coulomb import shooting as _shoot

__all__ = [
    "CoulombSteadyState", "coulomb_steady_state", "sweep", "StopsMap", "stops_map",
    "one_stop_band_widths", "den_hartog_max_displacement", "zero_stop_trajectory", "zero_stop_max_velocity",
    "hong_liu_max_velocity", "validate", "MESSAGES",
]

#: status code -> explanation (0: periodic orbit or shakedown found)
MESSAGES = _shoot.MESSAGES


def _messages(status) -> np.ndarray:
    st = np.asarray(status)
    return np.vectorize(lambda k: MESSAGES[int(k)], otypes=[object])(st) if st.size else st.astype(object)


class CoulombSteadyState(Pytree):
    """Steady-state cycle of the Coulomb oscillator (arrays shaped like the broadcast inputs).

    ``stops_per_cycle`` (int: stick phases entered per cycle), ``max_displacement`` max|v| (Q1/k),
    ``amplitude`` (v_max - v_min)/2 (Q1/k), ``v_max``, ``v_min``, ``max_velocity`` max|dv/dt| (ω Q1/k),
    ``dissipation`` ∮ fN|dv| (Q1²/k), ``work_load`` ∮ Q dv (Q1²/k; equals the dissipation for ξ = 0),
    ``cycles`` forcing cycles computed, ``status`` (0: periodic orbit found; else see :attr:`message`),
    ``shakedown`` (stuck for good), ``residual`` the periodicity |P(x) - x|/max(|x|, max|v|) of the orbit,
    ``multiplier`` its largest |Floquet multiplier|, ``neutral`` the multiplier is 1 (within 1e-5): the orbit is
    not isolated (e.g. on the line Ω = 1/2, where two natural periods fit a forcing period), so which of its
    neighbours a march from rest approaches, and how slowly, depends on the transient.
    """

    _data = ("stops_per_cycle", "max_displacement", "amplitude", "v_max", "v_min", "max_velocity", "dissipation",
             "work_load", "cycles", "status", "shakedown", "residual", "multiplier", "neutral")

    @property
    def message(self) -> np.ndarray:
        """Why each point has its status (object array of str, shaped like ``status``)."""
        return _messages(self.status)


def validate(beta, omega, eta=0.0, delta=0.0, xi=0.0) -> None:
    """Raise ValueError naming the parameter: β > 0, Ω > 0, 0 ≤ η < 1 (η ≥ 1: N(t) reaches 0, separation), ξ ≥ 0."""
    _validate.positive("beta", beta)
    _validate.positive("omega", omega)
    _validate.finite("eta", eta)
    if is_concrete(eta) and np.any(np.asarray(eta, dtype=float) >= 1.0):
        raise ValueError(
            f"eta: must be < 1; eta = N1/N0 >= 1 makes the normal load N(t) = N0 (1 + eta sin(wt + delta)) reach "
            f"zero, i.e. contact separation, which this model does not cover; got {eta!r}"
        )
    _validate.positive("eta", eta, strict=False)
    _validate.finite("delta", delta)
    _validate.positive("xi", xi, strict=False)


def _options(xi, options) -> _shoot.Options:
    options = dict(options)
    if options.get("regime") is None:
        options["regime"] = _exact.damping_regime(xi)
    unknown = set(options) - set(_shoot.Options._fields)
    if unknown:
        raise ValueError(f"options: unknown {sorted(unknown)}; known: {list(_shoot.Options._fields)}")
    if options["regime"] not in _exact.REGIMES:
        raise ValueError(f"regime: must be one of {_exact.REGIMES}, got {options['regime']!r}")
    return _shoot.Options(**options)


def _steady_state(r: _shoot.OrbitResult, omega) -> CoulombSteadyState:
    om = jnp.broadcast_to(jnp.asarray(omega, jnp.float64), jnp.shape(r.v_max))
    return CoulombSteadyState(
        stops_per_cycle=r.stops, max_displacement=jnp.maximum(r.v_max, -r.v_min), amplitude=0.5 * (r.v_max - r.v_min),
        v_max=r.v_max, v_min=r.v_min, max_velocity=r.max_velocity_tau / om, dissipation=r.dissipation,
        work_load=r.work_load, cycles=r.cycles, status=r.status, shakedown=r.shakedown, residual=r.residual,
        multiplier=r.multiplier, neutral=(r.status == 0) & (r.multiplier > 1.0 - 1e-5),
    )


def coulomb_steady_state(beta, omega, eta=0.0, delta=0.0, xi=0.0, *, batch: int = 256, progress: bool = False,
                         **options) -> CoulombSteadyState:
    """Steady state of ``m v'' + c v' + k v = Q1 sin ωt - sign(v') f (N0 + N1 sin(ωt + δ))`` as a periodic orbit.

    **Arguments** (broadcast arrays): ``beta`` = fN0/Q1 > 0, ``omega`` = Ω > 0, ``eta`` = N1/N0 ∈ [0, 1),
    ``delta`` phase of the normal load (rad), ``xi`` viscous damping ratio ≥ 0. ``options`` are those of
    :class:`hbjax.timeint.coulomb.shooting.Options`: ``n_per`` (grid steps per shortest period, event
    bracketing only), ``n_march`` (cycles marched from rest before Newton), ``max_newton``, ``max_cycles``,
    ``tol`` (periodicity of the orbit, default 1e-11), ``v_cap`` (amplitudes above count as unbounded),
    ``max_iter``, ``regime`` (damping regime of the closed form; default from ``xi``).

    **Returns** a :class:`CoulombSteadyState`. Concrete inputs run in balanced batches of ``batch`` lanes
    (:func:`hbjax.timeint.coulomb.shooting.solve_queued`; ``progress`` shows a bar); under ``jit``/``vmap`` the
    points are one vmapped lane program each. Points without a steady state keep a nonzero ``status`` (see
    ``.message``) and raise one warning that counts them by reason.
    """
    validate(beta, omega, eta, delta, xi)
    o = _options(xi, options)
    if not is_concrete(beta, omega, eta, delta, xi):
        shape, p = _shoot.flat_params(beta, omega, eta, delta, xi)
        r = jax.vmap(lambda q: _shoot.solve(q, o))(p)
        r = jax.tree_util.tree_map(lambda x: x.reshape(shape), r)
        return _steady_state(r, omega)
    bar = None
    if progress:
        from tqdm.auto import tqdm

        n = int(np.prod(np.broadcast_shapes(*(np.shape(x) for x in (beta, omega, eta, delta, xi)))))
        bar = tqdm(total=n, desc="coulomb", unit="orbit")
    done = [0]

    def tick(k):  # k: points finished so far
        if bar is not None:
            bar.update(k - done[0])
            done[0] = k

    try:
        r = _shoot.solve_queued(beta, omega, eta, delta, xi, o, batch=batch, progress=tick)
    finally:
        if bar is not None:
            bar.close()
    out = _steady_state(jax.tree_util.tree_map(jnp.asarray, r), omega)
    st = np.asarray(r.status)
    if np.any(st != 0):
        counts = {MESSAGES[int(k)]: int(np.sum(st == k)) for k in np.unique(st[st != 0])}
        warnings.warn(f"coulomb_steady_state: {int(np.sum(st != 0))} of {st.size} point(s) without a steady state: "
                      + "; ".join(f"{v} x {k}" for k, v in counts.items()), stacklevel=2)
    return out


def sweep(beta, omega, eta=0.0, delta=0.0, xi=0.0, *, batch: int = 256, progress: bool = False,
          **options) -> CoulombSteadyState:
    """:func:`coulomb_steady_state` over any broadcast set of points (concrete inputs), without the warning."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return coulomb_steady_state(beta, omega, eta, delta, xi, batch=batch, progress=progress, **options)


class StopsMap(Pytree):
    """A (β, Ω) grid of steady states: ``beta`` (nβ,), ``omega`` (nΩ,), fields shaped (nβ, nΩ)."""

    _data = ("beta", "omega", "stops", "max_displacement", "max_velocity", "dissipation", "status", "shakedown",
             "residual", "neutral", "seconds")

    @property
    def message(self) -> np.ndarray:
        """Why each point has its status (object array of str, shaped like ``status``)."""
        return _messages(self.status)


def stops_map(beta, omega, eta=0.0, delta=0.0, xi=0.0, *, batch: int = 256, progress: bool = True,
              **options) -> StopsMap:
    """Stops per cycle (and max displacement/velocity, dissipation) over the grid ``beta`` × ``omega`` (Fig 7.5).

    Every grid point is solved as a periodic orbit by :func:`coulomb_steady_state` (balanced batches of
    ``batch`` lanes, a progress bar); ``status`` and ``.message`` account for points without one.
    """
    import time

    b = np.asarray(beta, dtype=float).reshape(-1)
    w = np.asarray(omega, dtype=float).reshape(-1)
    validate(b, w, eta, delta, xi)
    B, W = np.meshgrid(b, w, indexing="ij")
    t0 = time.perf_counter()
    r = sweep(B, W, eta, delta, xi, batch=batch, progress=progress, **options)
    sec = time.perf_counter() - t0
    r = jax.tree_util.tree_map(np.asarray, r)
    return StopsMap(beta=b, omega=w, stops=r.stops_per_cycle.astype(int), max_displacement=r.max_displacement,
                    max_velocity=r.max_velocity, dissipation=r.dissipation, status=r.status.astype(int),
                    shakedown=r.shakedown, residual=r.residual, neutral=r.neutral, seconds=sec)


def one_stop_band_widths(beta, omega_lo, omega_hi, eta=0.0, delta=0.0, *, tol: float = 1e-6, batch: int = 256,
                         **options):
    """Width in Ω of the one-stop band between the zero- and two-stop regions, for each β (§7.4.4, Fig 7.5b).

    For each β the interval [omega_lo, omega_hi] (scalars or arrays like ``beta``) must bracket the transition:
    2 stops per cycle at ``omega_lo``, 0 at ``omega_hi``. Each edge of the band (the last Ω with 2 stops below it,
    the first Ω with 0 stops above it) is located by bisection on the stop count of the periodic orbit, all β
    at once in one batch per bisection step, to ``tol`` in Ω. Returns ``(omega_2to1, omega_1to0, width)``
    (arrays like ``beta``; width = omega_1to0 - omega_2to1, 0 where the transition goes straight from 2 to 0)
    and raises ValueError where the bracket does not hold or a point has no steady state.

    The stop count is that of the orbit the shooting reaches from its marched guess. Where a one-stop orbit
    coexists with the symmetric two-stop or the zero-stop orbit (near Ω = 1/2 for constant load; a march from
    rest then needs up to ~10⁵ cycles to settle), the edges found depend on which one that is: they lie between
    the edges of the states reached from rest and those of the one-stop orbit's existence.
    """
    b = np.atleast_1d(np.asarray(beta, dtype=float))
    lo = np.broadcast_to(np.asarray(omega_lo, dtype=float), b.shape).copy()
    hi = np.broadcast_to(np.asarray(omega_hi, dtype=float), b.shape).copy()

    def stops(w):
        bb = np.resize(b, w.shape)
        r = sweep(bb, w, eta, delta, 0.0, batch=batch, **options)
        st = np.asarray(r.status)
        if np.any(st != 0):
            raise ValueError(f"one_stop_band_widths: no steady state at beta={bb[st != 0]}, omega={w[st != 0]}: "
                             f"{MESSAGES[int(st[st != 0][0])]}")
        return np.asarray(r.stops_per_cycle)

    s_lo, s_hi = stops(lo), stops(hi)
    if np.any(s_lo != 2) or np.any(s_hi != 0):
        raise ValueError(f"omega_lo/omega_hi: need 2 stops at omega_lo and 0 at omega_hi for every beta; got "
                         f"{s_lo} and {s_hi}")
    # edge 1: last 2-stop Ω; edge 2: first 0-stop Ω (bisection keeps the invariant at both ends)
    a2, b2 = lo.copy(), hi.copy()  # stops(a2) == 2, stops(b2) != 2
    a0, b0 = lo.copy(), hi.copy()  # stops(a0) != 0, stops(b0) == 0
    while np.max(np.maximum(b2 - a2, b0 - a0)) > tol:
        m2, m0 = 0.5 * (a2 + b2), 0.5 * (a0 + b0)
        s = stops(np.concatenate([m2, m0]))
        s2, s0 = s[: b.size], s[b.size:]
        a2, b2 = np.where(s2 == 2, m2, a2), np.where(s2 == 2, b2, m2)
        a0, b0 = np.where(s0 == 0, a0, m0), np.where(s0 == 0, m0, b0)
    w21, w10 = 0.5 * (a2 + b2), 0.5 * (a0 + b0)
    return w21, w10, np.maximum(w10 - w21, 0.0)


# ----------------------------------------------------------------------------------- zero-stop approximations


def _zero_stop_constants(beta, omega):
    b, w = np.asarray(beta, dtype=float), np.asarray(omega, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):  # Ω = 1 (A infinite) gives NaN: no zero-stop formula there
        A = 1.0 / (1.0 - w**2)
        U = np.sin(np.pi / w) / (w * (1.0 + np.cos(np.pi / w)))
        X2 = np.where(np.isfinite(A), A**2 - (b * U) ** 2, np.nan)
    return b, w, A, U, X2


def den_hartog_max_displacement(beta, omega):
    """Eq. 7.16 (Den Hartog 1931), in Q1/k: X = √(A² - (βU)²), A = 1/(1-Ω²), U = sin(π/Ω)/(Ω(1 + cos(π/Ω))).

    Our derivation: the antisymmetric half-cycle slip ``v(0) = -X, v(π/Ω) = X, v' = 0`` at both ends of
    ``v'' + v = sin(Ωt + ·) - β`` gives exactly this X (and the free-vibration part β cos t + βΩU sin t), so in the
    zero-stop region it is the exact steady state. NaN where A² < (βU)² (no such motion).
    """
    *_, X2 = _zero_stop_constants(beta, omega)
    return np.sqrt(np.where(X2 >= 0, X2, np.nan))


def zero_stop_trajectory(beta, omega, n: int = 4001):
    """The symmetric zero-stop half cycle (scalar β, Ω): (u, v, v'_τ) on u ∈ [0, π/Ω] (τ-velocity, ω_n Q1/k).

    ``v(u) = -β - X cos Ωu - βU sin Ωu + β cos u + βΩU sin u``. Returns NaNs if the motion does not exist or
    has a stop (v' < 0 somewhere on the half cycle).
    """
    b, w, A, U, X2 = _zero_stop_constants(beta, omega)
    u = np.linspace(0.0, np.pi / w, n)
    if not X2 >= 0:
        nan = np.full_like(u, np.nan)
        return u, nan, nan
    X = np.sqrt(X2)
    v = -b - X * np.cos(w * u) - b * U * np.sin(w * u) + b * np.cos(u) + b * w * U * np.sin(u)
    vd = X * w * np.sin(w * u) - b * U * w * np.cos(w * u) - b * np.sin(u) + b * w * U * np.cos(u)
    if np.min(vd[1:-1]) < -1e-9:
        v = vd = np.full_like(u, np.nan)
    return u, v, vd


def _zero_stop_peak(beta, omega):
    b, w, A, U, X2 = _zero_stop_constants(beta, omega)
    u, v, vd = zero_stop_trajectory(beta, omega)
    if not np.all(np.isfinite(vd)):
        return np.nan, np.nan
    X = np.sqrt(X2)
    x = u[np.argmax(vd)]
    for _ in range(30):  # Newton on v'' = 0
        vdd = X * w * w * np.cos(w * x) + b * U * w * w * np.sin(w * x) - b * np.cos(x) - b * w * U * np.sin(x)
        vddd = -X * w**3 * np.sin(w * x) + b * U * w**3 * np.cos(w * x) + b * np.sin(x) - b * w * U * np.cos(x)
        x = float(np.clip(x - vdd / vddd, 0.0, np.pi / w))
    vmax = X * w * np.sin(w * x) - b * U * w * np.cos(w * x) - b * np.sin(x) + b * w * U * np.cos(x)
    delta1 = -b - X * np.cos(w * x) - b * U * np.sin(w * x) + b * np.cos(x) + b * w * U * np.sin(x)
    return max(vmax, float(np.max(vd))), delta1


def zero_stop_max_velocity(beta, omega):
    """Max velocity (ω Q1/k) of the symmetric zero-stop motion, maximised directly on its closed form."""
    b, w = np.broadcast_arrays(np.asarray(beta, dtype=float), np.asarray(omega, dtype=float))
    out = np.array([_zero_stop_peak(x, y)[0] / y for x, y in zip(b.ravel(), w.ravel())])
    return out.reshape(b.shape)


def hong_liu_max_velocity(beta, omega):
    """Eq. 7.16, second line (Hong & Liu 2001), in units of ω Q1/k, dimensionless (B = β, A = 1/(1-Ω²)):

        v'_max/ω_n = |A| Ω √(1 - (β + Δ1)²) + √(2β²/(1 + cos(π/Ω)) - (β - βA - Ω²Δ1/(1-Ω²))²)

    The two terms are the speeds of the forced part (amplitude |A|, displacement (β + Δ1)A) and of the free part
    (amplitude² 2β²/(1 + cos π/Ω), displacement -Ω²(β + Δ1)/(1-Ω²)) at the instant of maximum velocity, where
    v = Δ1 and v'' = 0. Δ1 is implicit in the thesis; we take it from the zero-stop closed form. With both speeds
    counted positive the formula equals the direct maximum wherever both parts move forward at that instant.
    """
    b, w = np.broadcast_arrays(np.asarray(beta, dtype=float), np.asarray(omega, dtype=float))
    res = []
    for x, y in zip(b.ravel(), w.ravel()):
        _, d1 = _zero_stop_peak(x, y)
        if not np.isfinite(d1):
            res.append(np.nan)
            continue
        A = 1.0 / (1.0 - y**2)
        t1 = abs(A) * y * np.sqrt(max(1.0 - (x + d1) ** 2, 0.0))
        t2 = np.sqrt(max(2 * x**2 / (1 + np.cos(np.pi / y)) - (x - x * A - y**2 * d1 / (1 - y**2)) ** 2, 0.0))
        res.append((t1 + t2) / y)
    return np.array(res).reshape(b.shape)


def trajectory(beta, omega, eta=0.0, delta=0.0, xi=0.0, *, n: int = 2000, cycles: int = 1, **options):
    """Steady-state time history (scalar parameters): numpy (t, v, v', mode) over ``cycles`` cycles of the orbit.

    t = ω_n t from the orbit's section time (θ = Ω t), v in Q1/k, v' = dv/dt in ω_n Q1/k (divide by Ω for units
    ω Q1/k). ``options`` as for :func:`coulomb_steady_state`.
    """
    validate(beta, omega, eta, delta, xi)
    o = _options(xi, options)
    r = _shoot.solve_batch(beta, omega, eta, delta, xi, o)
    if int(r.status) != 0:
        raise ValueError(f"trajectory: no steady state at beta={beta}, omega={omega}: {MESSAGES[int(r.status)]}")
    p = _exact.make_params(beta, omega, eta, delta, xi)
    seg = _shoot.orbit_segments(p, r, o, cycles=cycles)
    T = 2 * np.pi / float(p.omega)
    t0 = float(r.section_tau)
    return _exact.segments_on_grid(p, *seg, t0 + np.linspace(0.0, cycles * T, n))


def transient(beta, omega, eta=0.0, delta=0.0, xi=0.0, *, cycles: int = 3, n: int = 4000):
    """Time history from rest over the first ``cycles`` cycles (exact event-driven march): (t, v, v', mode)."""
    validate(beta, omega, eta, delta, xi)
    r = _exact.simulate_batch(beta, omega, eta, delta, xi, max_cycles=cycles, min_cycles=cycles, n_buf=1024)
    p = _exact.make_params(beta, omega, eta, delta, xi)
    count = int(r.buf_count)
    if count > r.buf_tau.shape[0]:
        raise ValueError("transient: more segments than the buffer holds; use fewer cycles")
    seg = (np.asarray(x)[:count] for x in (r.buf_tau, r.buf_v, r.buf_vd, r.buf_mode))
    return _exact.segments_on_grid(p, *seg, np.linspace(0.0, cycles * 2 * np.pi / float(omega), n))
