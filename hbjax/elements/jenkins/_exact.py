r"""The Jenkins (spring + Coulomb slider) friction element with exact multi-harmonic Fourier coefficients.

Element on the relative displacement :math:`u(\theta) = w\cdot x(\theta)` (:math:`\theta = \omega t`): a
contact spring :math:`k_d` in series with a massless Coulomb slider at :math:`y(\theta)`. The force it
applies back along ``w`` is the spring force

.. math::  T(\theta) = k_d\,(u(\theta) - y(\theta)),\qquad |T| \le S(\theta) = \mu N(\theta),

with three phases: **stick** (:math:`y = y_s` constant, :math:`|T| < S`), **slip±**
(:math:`T = \pm S`, slider velocity :math:`y' = u' \mp S'/k_d` keeping the sign ±). The slip
force is a trig polynomial

.. math::  S(\theta) = S_0\,\Big(1 + \sum_h a_h\cos h\theta + b_h \sin h\theta\Big) + c\cdot x(\theta),

with :math:`S_0 = \mu N_0` (``slip_force``), the prescribed normalised load harmonics
``(a_h, b_h)`` (the thesis's :math:`N = N_0 (1 + \eta\sin(\theta + \delta))` is
:math:`a_1 = \eta\sin\delta`, :math:`b_1 = \eta\cos\delta`), and an optional solution-dependent part
:math:`c = \mu k_n w_n` (wedge coupling :math:`N = N_0 + k_n\, w_n\cdot x`, thesis §8.1). One element
may hold several contacts (``w`` of shape (m, n), see :mod:`hbjax.elements.jenkins`); each is
evaluated independently and in parallel.

**Transition angles.** Stick → slip± happens where :math:`k_d(u - y_s) = \pm S`; slip± → stick
where :math:`k_d u' \mp S'` changes sign (the slider stops), after which
:math:`y_s = u(\theta^*) \mp S(\theta^*)/k_d`. :mod:`hbjax.elements.jenkins._loop` finds the steady
loop without a march: stops are roots of state-independent trig polynomials, each stop's next slip
start lies in a monotone bracket known in advance, and the loop is the cycle of the map
stop → next stop, found by pointer doubling.

**Where it runs.** On the CPU the search and the closed form's matrices below (angles held fixed:
:math:`c_T = k_d A U + B S`) are one native kernel (:mod:`hbjax.elements.jenkins._loop_ffi`, the same algorithm
compiled by Numba and called through the XLA FFI): one kernel instead of a few hundred small XLA ones, ~6×
cheaper per residual + Jacobian. On other backends, or with ``HBJAX_NATIVE_SEARCH=0``, the JAX search and
closed form (:func:`._loop.find_loop`, :func:`_loop_coefficients`) run; both give the same numbers
(``tests/test_loop_native.py``).

**Closed forms.** On the loop, stick arcs :math:`[\theta_c, \sigma_c]` carry
:math:`T = k_d(u - u(\theta_c)) \pm_c S(\theta_c)` and slip arcs :math:`[\sigma_c, \tau_c]` carry
:math:`T = \pm S`: both are trig polynomials, so every Fourier coefficient is a sum of
product-to-sum antiderivatives at the event angles. Given the angles the coefficients are
*linear* in (U, S) (the full-layout coefficients of u and S),

.. math::  c_T = \mathrm{diag}(\nu)\,\big[k_d\,(Q_{st} - G^\top\Phi)\,U + (G^\top D_\pm\Phi + Q_{sl})\,S\big],

with :math:`Q_{st} = \sum_c [F(\sigma_c) - F(\theta_c)]`, :math:`Q_{sl} = \sum_c \pm_{c}' [F(\tau_c) - F(\sigma_c)]`
(F: antiderivatives of :math:`\varphi_k\varphi_p`), :math:`G_{ck} = \int_{\theta_c}^{\sigma_c}\varphi_k`,
:math:`\Phi_{cp} = \varphi_p(\theta_c)`, ν = 1/2π (mean) or 1/π. The matrices come from moment
vectors :math:`\sum_c(\sin m\sigma_c - \sin m\theta_c)` etc. (:class:`._trig.ProductIntegrals`), so
no transcendental is evaluated per matrix entry.

**Exact Jacobian without differentiating the search.** T is continuous at every event and
:math:`y' = 0` where sticking starts, so the angles' sensitivities drop out of the first
derivatives (Petrov & Ewins 2003): the derivative of :math:`c_T` with respect to X, :math:`k_d`,
:math:`S_0`, the load harmonics or the coupling is that of the closed form above with the angles
held fixed. The search runs on ``stop_gradient``-ed inputs, so forward and reverse mode
differentiate only the final linear map. Second derivatives do need the angles' motion: the
coefficients' custom JVP evaluates that derivative at angles carrying implicit-function-theorem
tangents (:func:`_coefficients`), so ``jax.hessian`` is exact too.

**Full stick** (no slip over the period): a full-stick state is not unique (any slider position
in the admissible range :math:`[\max_\theta(u - S/k_d),\ \min_\theta(u + S/k_d)]` is a periodic
solution). The convention, shared with :class:`~hbjax.elements.JenkinsAFT`, puts the slider at the
**centre of that range**, :math:`y_s = \tfrac12[\max(u - S/k_d) + \min(u + S/k_d)]`, so
:math:`T = k_d(u - y_s)`. For symmetric loops (constant N, :math:`u = A\cos\theta`) this is the
mean, and for any load it is the limit of the slipping solution at the stick boundary (where the
range shrinks to one point), so the coefficients are continuous there and continuation passes
through the stick/slip boundary. The range ends are the extreme stops.

**Failure reporting.** More stops than the grid can hold, a loop that does not close over 2π, or a
non-positive slip force :math:`S(\theta)` (separation, only possible with the solution-dependent
load) make the coefficients NaN, which Newton reports as ``NON_FINITE``; :meth:`Jenkins.events`
returns the flags. Prescribed loads that separate (``eta >= 1``) are refused in Python before
compiling.

References: J. H. Griffin, *Friction damping of resonant stresses in gas turbine engine airfoils*,
J. Eng. Power 102 (1980) 329–333 (closed-form single-harmonic describing function, see
:func:`griffin_describing_function`); C. H. Menq, J. H. Griffin, J. Bielak, *The influence of a
variable normal load on the forced vibration of a frictionally damped structure*, J. Eng. Gas
Turbines Power 108 (1986); B. D. Yang, C. H. Menq, *Characterization of 3D contact kinematics and
prediction of resonant response of structures having 3D frictional constraint*, J. Sound Vib. 217
(1998) (transition angles with variable normal load); E. P. Petrov, D. J. Ewins, *Analytical
formulation of friction interface elements for analysis of nonlinear multi-harmonic vibrations
of bladed discs*, J. Turbomach. 125 (2003) 364–371 (exact multi-harmonic coefficients and their
derivatives); K. Y. Sanliturk, D. J. Ewins, *Modelling two-dimensional friction contact and its
application using harmonic balance method*, J. Sound Vib. 193 (1996) 511–523.
"""

from __future__ import annotations

from functools import partial
from typing import NamedTuple

import jax
import jax.numpy as jnp
import numpy as np
from jax.custom_derivatives import SymbolicZero

from ... import _validate
from ...fourier import HarmonicBasis
from ..base import direction
from . import _loop_ffi
from ._aft import JenkinsAFT
from ._base import AbstractJenkins, check_load
from ._loop import Loop, find_loop
from ._trig import ProductIntegrals, dmat, embed_matrix, layout_values, multiples, trig_eval

__all__ = ["Jenkins", "JenkinsEvents", "jenkins", "griffin_describing_function"]


class JenkinsEvents(NamedTuple):
    """Diagnostics of one evaluation (a leading contact axis for multi-contact elements).

    ``angles``: event angles relative to ``theta0`` (a stop on the loop) in order, in (0, 2π], NaN
    in unused slots; ``modes``: mode after each event (0 stick, ±1 slip); ``count``: number of
    events per period; ``overflow``, ``separated``, ``full_stick``: flags; ``theta0``: absolute
    angle of the loop's first stop (absolute event angles are ``theta0 + angles``)."""

    angles: jax.Array
    modes: jax.Array
    count: jax.Array
    overflow: jax.Array
    separated: jax.Array
    full_stick: jax.Array
    theta0: jax.Array


def _loop_coefficients(pint: ProductIntegrals, rows, U, S, kd, loop: Loop, P: int):
    """Scalar force coefficients (n_rows,) of one contact from the loop angles and the live
    coefficients U, S, kd (the closed form of the module notes; differentiated by :func:`_coefficients`).

    The slip arcs end at loop stops, Σ_c w_c F(τ_c) = Σ_c' ±_c' F(θ_c') up to the θ-linear part of
    F, so only the multiples of θ_c and σ_c are needed."""
    th, sig, tau = loop.theta, loop.sigma, loop.tau
    on = loop.on.astype(float)
    cm, sm = multiples(jnp.stack([th, sig]), pint.M)                      # (2, L, M+1)
    d_st, c_st, l_st = sm[1] - sm[0], cm[1] - cm[0], sig - th            # stick arcs [θ, σ]
    w_end, w_sl = on * loop.direction, on * loop.slip_dir                # slips end at stops of their direction
    q_stick = pint.interval_sum(on @ d_st, on @ c_st, on @ l_st)
    q_slip = pint.interval_sum(w_end @ sm[0] - w_sl @ sm[1], w_end @ cm[0] - w_sl @ cm[1], w_sl @ (tau - sig))
    G = pint.interval_columns(d_st, c_st, l_st) * on[:, None]             # (L, n_rows): ∫ φ_k over each stick
    Phi = layout_values(cm[0], sm[0], P)                                  # (L, n_full): φ_p(θ_c)
    GP = G.T @ jnp.concatenate([Phi, loop.direction[:, None] * Phi], 1)
    nf = Phi.shape[1]
    coef = pint.norm * (kd * ((q_stick - GP[:, :nf]) @ U) + (GP[:, nf:] + q_slip) @ S)
    # full stick: slider at the centre of the admissible range (mean if there are no stops)
    pe = layout_values(*multiples(loop.range_ends, P), P)
    ys = jnp.where(loop.has_stops, 0.5 * (pe[0] @ U - pe[0] @ S / kd + pe[1] @ U + pe[1] @ S / kd), U[0])
    stick = kd * (rows @ U - ys * rows[:, 0])
    coef = jnp.where(loop.full_stick, stick, coef)
    return jnp.where(loop.overflow | loop.separated, jnp.nan, coef)


def _angle_tangents(loop: Loop, U, S, kd, dU, dS, dkd):
    r"""Tangents of the loop's angles (θ_c, σ_c, τ_c, range ends) along (dU, dS, dkd), by the implicit
    function theorem on the equations that define them (one contact, L lanes):

    * a stop θ of direction d solves :math:`g_d = k_d u' - d\,S' = 0`:
      :math:`\dot\theta = -\dot g_d(\theta)/g_d'(\theta)`;
    * its slider :math:`y = u(\theta) - d\,S(\theta)/k_d` moves by
      :math:`\dot y = \dot u - d\,\dot S/k_d + d\,S\,\dot k_d/k_d^2` (the θ term is :math:`g_d/k_d = 0`);
    * the slip start σ solves :math:`f = s\,k_d(u - y) - S = 0` (s the slip direction):
      :math:`\dot\sigma = -\dot f(\sigma)/f'(\sigma)`;
    * τ is the next stop θ' (+2π): :math:`\dot\tau = \dot\theta'`; the range ends are a + and a − stop.

    A zero slope (a grazing event) gives no tangent (0) rather than ∞.
    """
    P = (U.shape[-1] - 1) // 2
    Dm = jnp.asarray(dmat(P))
    DU, DS, DdU, DdS = Dm @ U, Dm @ S, Dm @ dU, Dm @ dS
    at = lambda c, x: trig_eval(c, x, P)
    safe = lambda num, den: jnp.where(jnp.abs(den) > 1e-300, -num / jnp.where(jnp.abs(den) > 1e-300, den, 1.0), 0.0)

    def stop_tangent(theta, d):
        g_der = at(kd * DU[None] - d[:, None] * DS[None], theta)[1]
        dg = at(dkd * DU[None] + kd * DdU[None] - d[:, None] * DdS[None], theta)[0]
        return safe(dg, g_der)

    th, d, on = loop.theta, loop.direction, loop.on
    dth = jnp.where(on, stop_tangent(th, d), 0.0)
    S_th = at(S, th)[0]
    dy = at(dU, th)[0] - d * at(dS, th)[0] / kd + d * S_th * dkd / kd ** 2
    y = at(U, th)[0] - d * S_th / kd
    sd, sig = loop.slip_dir, loop.sigma
    u_s, du_s = at(U, sig)
    S_s, dS_s = at(S, sig)
    f_der = sd * kd * du_s - dS_s
    df = sd * dkd * (u_s - y) + sd * kd * (at(dU, sig)[0] - dy) - at(dS, sig)[0]
    dsig = jnp.where(on, safe(df, f_der), 0.0)
    gap = jnp.mod(loop.tau[:, None] - th[None, :] + np.pi, 2 * np.pi) - np.pi                 # (L, L)
    succ = on[None, :] & (jnp.abs(gap) < 1e-8)
    dtau = jnp.where(on, jnp.sum(jnp.where(succ, dth[None, :], 0.0), 1), 0.0)
    dends = jnp.where(loop.has_stops, stop_tangent(loop.range_ends, jnp.array([1.0, -1.0])), 0.0)
    return dth, dsig, dtau, dends


@jax.custom_jvp
def _angles(U, S, kd, loop: Loop):
    """The loop's angles (θ, σ, τ, range ends) as functions of (U, S, kd), with the tangents of
    :func:`_angle_tangents` (the search itself is not differentiated)."""
    return loop.theta, loop.sigma, loop.tau, loop.range_ends


@_angles.defjvp
def _angles_jvp(primals, tangents):
    U, S, kd, loop = primals
    dU, dS, dkd, _ = tangents
    return _angles(U, S, kd, loop), _angle_tangents(loop, U, S, kd, dU, dS, dkd)


def _coefficients(pint: ProductIntegrals, rows, P: int):
    r""":func:`_loop_coefficients` as a function of (U, S, kd, loop) with exact first *and* second
    derivatives.

    The first derivative is that of the closed form with the angles held fixed (their sensitivities
    drop out: T is continuous at every event, so :math:`\partial c/\partial\theta = 0` on the loop).
    The tangent rule evaluates it at angles that are themselves functions of (U, S, kd)
    (:func:`_angles`), so differentiating the rule once more gives the second derivative
    :math:`c'' [a, b] = \partial_\theta c'[a]\,\theta'[b]` (the terms in θ'' and θ'θ' cancel by the
    same identity), which holding the angles fixed throughout would miss.
    """
    @jax.custom_jvp
    def coefficients(U, S, kd, loop):
        return _loop_coefficients(pint, rows, U, S, kd, loop, P)

    @coefficients.defjvp
    def coefficients_jvp(primals, tangents):
        U, S, kd, loop = primals
        th, sig, tau, ends = _angles(U, S, kd, loop)
        live = loop._replace(theta=th, sigma=sig, tau=tau, range_ends=ends)
        return jax.jvp(lambda u, s, k: _loop_coefficients(pint, rows, u, s, k, live, P), (U, S, kd), tangents[:3])

    return coefficients


def _matrix_coefficients(pint: ProductIntegrals, rows, P: int):
    r""":func:`_coefficients` from the native kernel's matrices (:func:`._loop_ffi.loop_matrices`):
    :math:`c = k_d A U + B S`, A and B the closed form's matrices at the loop's angles, so the value and the
    first derivative (angles held fixed) are small products. For second derivatives the tangent uses
    A, B through :func:`live`, whose own derivative moves the angles (:func:`_angle_tangents`) in the JAX
    closed form: the same second derivative as :func:`_coefficients`, computed only when asked for."""
    def matrices(loop: Loop, kd):
        zero = jnp.zeros(2 * P + 1)
        jU, jS = jax.jacfwd(lambda u, s: _loop_coefficients(pint, rows, u, s, kd, loop, P), argnums=(0, 1))(zero, zero)
        return jU / kd, jS

    @jax.custom_jvp
    def live(U, S, kd, loop, A, B):
        return A, B

    @live.defjvp
    def live_jvp(primals, tangents):
        U, S, kd, loop, A, B = primals
        moved = _angle_tangents(loop, U, S, kd, *tangents[:3])
        at = lambda th, sg, ta, en: matrices(loop._replace(theta=th, sigma=sg, tau=ta, range_ends=en), kd)
        return (A, B), jax.jvp(at, (loop.theta, loop.sigma, loop.tau, loop.range_ends), moved)[1]

    @jax.custom_jvp
    def coefficients(U, S, kd, loop, A, B):
        return kd * (A @ U) + B @ S

    def coefficients_jvp(primals, tangents):
        U, S, kd, loop, A, B = primals
        dU, dS, dkd = tangents[:3]
        Al, Bl = live(U, S, kd, loop, A, B)
        value = coefficients(U, S, kd, loop, A, B)
        # symbolic zeros (a constant normal load's dS, k_d's tangent in a Jacobian in X) are skipped: each would be
        # a product with zeros in every Newton iteration
        tangent = jnp.zeros_like(value)
        if not isinstance(dkd, SymbolicZero):
            tangent = tangent + dkd * (Al @ U)
        if not isinstance(dU, SymbolicZero):
            tangent = tangent + kd * (Al @ dU)
        if not isinstance(dS, SymbolicZero):
            tangent = tangent + Bl @ dS
        return value, tangent

    coefficients.defjvp(coefficients_jvp, symbolic_zeros=True)
    return coefficients


def _events(loop: Loop, max_events: int) -> JenkinsEvents:
    """The loop's events in order from its first stop (one contact)."""
    two_pi = 2 * np.pi
    th0 = jnp.min(jnp.where(loop.on, loop.theta, jnp.inf))
    rel = jnp.mod(loop.theta - th0, two_pi)
    order = jnp.argsort(jnp.where(loop.on, rel, jnp.inf))
    base = rel[order]
    ang = jnp.stack([base + (loop.sigma - loop.theta)[order], base + (loop.tau - loop.theta)[order]], 1).reshape(-1)
    modes = jnp.stack([loop.slip_dir[order], jnp.zeros_like(base)], 1).reshape(-1).astype(jnp.int32)
    count = 2 * jnp.sum(loop.on)
    n = ang.shape[0]
    if max_events > n:
        ang = jnp.concatenate([ang, jnp.zeros(max_events - n)])
        modes = jnp.concatenate([modes, jnp.zeros(max_events - n, jnp.int32)])
    used = jnp.arange(max_events) < count
    return JenkinsEvents(angles=jnp.where(used, ang[:max_events], jnp.nan), modes=jnp.where(used, modes[:max_events], 0),
                         count=jnp.minimum(count, max_events), overflow=loop.overflow | (count > max_events),
                         separated=loop.separated, full_stick=loop.full_stick, theta0=jnp.where(loop.full_stick, 0.0, th0))


class Jenkins(AbstractJenkins):
    """Jenkins friction element with exact transition-angle Fourier coefficients.

    Use :func:`jenkins` to build one. Fields: see :class:`~hbjax.elements.jenkins.AbstractJenkins`.
    Static: ``n_grid`` (bracketing intervals per period; None: ``max(64, 16·P)``), ``max_events``
    (per period, for :meth:`events`; None: ``4·P + 4``), where P = max(H, H_N).
    """

    _data = AbstractJenkins._data
    _static = ("n_grid", "max_events")

    def __init__(self, w, kd, slip_force, load_cos=(), load_sin=(), coupling=None, n_grid=None, max_events=None):
        self._init_fields(w, kd, slip_force, load_cos, load_sin, coupling)
        self._set(n_grid=n_grid, max_events=max_events)

    def _sizes(self, P):
        return int(self.n_grid or max(64, 16 * P)), int(self.max_events or (4 * P + 4))

    def loops(self, basis: HarmonicBasis, U, S, kd, P: int) -> Loop:
        """The steady loop of every contact (leading contact axis), from full-layout U, S (m, 2P+1)."""
        sg = jax.lax.stop_gradient
        n_grid = self._sizes(P)[0]
        if _loop_ffi.available():
            return _loop_ffi.find_loop_native(sg(U), sg(S), sg(kd), P, n_grid)
        return jax.vmap(partial(find_loop, P=P, n_grid=n_grid))(sg(U), sg(S), sg(kd))

    def contact_coefficients(self, basis: HarmonicBasis, U, S, kd, P: int):
        pint = ProductIntegrals(basis, P)
        rows = embed_matrix(basis, P).T          # NumPy: a jax constant made here would leak into the lazily traced JVP
        if _loop_ffi.available():             # the search and the closed form's matrices in one native kernel
            sg = jax.lax.stop_gradient
            loops, A, B = _loop_ffi.loop_matrices(sg(U), sg(S), sg(kd), P, self._sizes(P)[0],
                                                     basis.row_harmonic, basis.row_is_sin)
            return jax.vmap(_matrix_coefficients(pint, rows, P))(U, S, kd, loops, A, B)
        return jax.vmap(_coefficients(pint, rows, P))(U, S, kd, self.loops(basis, U, S, kd, P))

    def events(self, basis: HarmonicBasis, X) -> JenkinsEvents:
        """Event angles, modes, count and failure flags of the steady loop (see :class:`JenkinsEvents`)."""
        U, S, P = self.trig_coeffs(basis, X)
        ev = jax.vmap(lambda lp: _events(lp, self._sizes(P)[1]))(self.loops(basis, U, S, self.contact_arrays()[1], P))
        return jax.tree_util.tree_map(lambda a: a[0], ev) if jnp.ndim(self.w) == 1 else ev


def jenkins(w, kd, slip_force, *, eta=0.0, delta=0.0, load=None, normal_coupling=None, mu=None,
            method: str = "exact", n_grid: int | None = None, max_events: int | None = None,
            n_samples: int | None = None):
    r"""A Jenkins friction element on ``u = w·x`` (to ground: ``w = e_i``; between DOFs: ``e_i - e_j``).

    **Arguments:**
    - ``w``: direction (n,), or one row per contact (m, n) for m contacts in one element; the
      parameters below are then scalars (shared) or one value per contact (leading axis m).
    - ``kd``: contact (tangential) stiffness :math:`k_d > 0` (force/length).
    - ``slip_force``: :math:`\mu N_0 > 0`, the slip force at the mean normal load (force).
    - ``eta``, ``delta``: prescribed normal load :math:`N(\theta) = N_0(1 + \eta\sin(\theta + \delta))`,
      :math:`0 \le \eta < 1` (η ≥ 1 separates the contact and is refused), δ in rad.
    - ``load``: optional extra normalised load harmonics ``(cos_coeffs, sin_coeffs)`` for h = 1, 2, ...
      (added to the η term): :math:`N/N_0 = 1 + \eta\sin(\theta+\delta) + \sum_h a_h\cos h\theta + b_h\sin h\theta`.
    - ``normal_coupling``: optional ``(w_n, k_n)``: solution-dependent normal load
      :math:`N = N_0(\ldots) + k_n\, w_n\cdot x` (wedge), needs ``mu`` (friction coefficient).
    - ``method``: ``"exact"`` (transition angles, default) or ``"aft"`` (time-marched hysteresis on
      ``n_samples`` samples per period, :class:`hbjax.elements.JenkinsAFT`).
    """
    if method not in ("exact", "aft"):
        raise ValueError(f"method: must be 'exact' or 'aft', got {method!r}")
    _validate.positive("kd", kd)
    _validate.positive("slip_force", slip_force)
    check_load(eta, delta, load)
    eta_a, delta_a = jnp.asarray(eta, dtype=float), jnp.asarray(delta, dtype=float)
    lc, ls = (eta_a * jnp.sin(delta_a))[..., None], (eta_a * jnp.cos(delta_a))[..., None]
    if load is not None:
        ac, as_ = (jnp.atleast_1d(jnp.asarray(a, dtype=float)) for a in load)
        n = max(ac.shape[-1], as_.shape[-1], 1)
        padn = lambda a: jnp.pad(a, [(0, 0)] * (a.ndim - 1) + [(0, n - a.shape[-1])])
        ac, as_ = padn(ac), padn(as_)
        lc = jnp.concatenate([lc, jnp.zeros(lc.shape[:-1] + (n - 1,))], -1) + ac
        ls = jnp.concatenate([ls, jnp.zeros(ls.shape[:-1] + (n - 1,))], -1) + as_
    coupling = None
    if normal_coupling is not None:
        if mu is None:
            raise ValueError("mu: the friction coefficient is required with normal_coupling (S = mu*N)")
        _validate.positive("mu", mu)
        wn, kn = normal_coupling
        _validate.finite("normal_coupling k_n", kn)
        wn = jnp.asarray(wn, dtype=float)
        if wn.ndim == 1:
            wn = direction(wn, "normal_coupling w_n")
        scale = jnp.asarray(mu, dtype=float) * jnp.asarray(kn, dtype=float)
        coupling = scale[..., None] * wn
    if method == "exact":
        return Jenkins(w, kd, slip_force, lc, ls, coupling, n_grid=n_grid, max_events=max_events)
    return JenkinsAFT(w, kd, slip_force, lc, ls, coupling, n_samples=n_samples)


def griffin_describing_function(A, kd, slip_force):
    r"""Closed-form first-harmonic coefficients (c1, s1) of the Jenkins force for ``u = A cos θ``, constant N.

    With :math:`S = \mu N`, stick if :math:`k_d A \le S` (:math:`c_1 = k_d A`, :math:`s_1 = 0`), else with
    the stick arc :math:`\cos\theta^* = 1 - 2S/(k_d A)` (Griffin 1980):

    .. math::  c_1 = \frac{k_d A}{\pi}\big(\theta^* - \tfrac12\sin 2\theta^*\big),\qquad
               s_1 = -\frac{4S}{\pi}\Big(1 - \frac{S}{k_d A}\Big),

    so the energy dissipated per cycle is :math:`W = -\pi A s_1 = 4S(A - S/k_d)`.
    Derived here by integrating the loop (stick from the turning point θ = 0 until
    :math:`k_d A(1-\cos\theta) = 2S`, then slip at −S until θ = π, half-wave antisymmetric).
    """
    A = np.asarray(A, dtype=float)
    ratio = np.where(kd * A > slip_force, slip_force / (kd * A), 1.0)
    th = np.arccos(np.clip(1.0 - 2.0 * ratio, -1.0, 1.0))
    c1 = kd * A / np.pi * (th - 0.5 * np.sin(2 * th))
    s1 = -4.0 * slip_force / np.pi * (1.0 - ratio)
    return c1, s1
