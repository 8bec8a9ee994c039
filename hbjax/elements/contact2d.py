r"""Friction contact with a normal load from the gap: stick, slip and lift-off (the 2-D contact).

Contact i acts on a tangential and a normal relative displacement, :math:`u_t = w_t\cdot x`, :math:`u_n = w_n\cdot x`
(θ = ωt). The normal load is a unilateral penalty spring with pre-load :math:`n_0` (a negative :math:`n_0` is an
initial gap of :math:`-n_0/k_n`),

.. math::  N(\theta) = \max\big(0,\ n_0 + k_n u_n(\theta)\big),

and the tangential force is a Jenkins element (spring :math:`k_t` in series with a Coulomb slider y) whose slip limit
follows it:

.. math::  T = k_t(u_t - y),\qquad |T| \le \mu N(\theta),

stick (ẏ = 0) while |T| < μN, slip (T = ±μN) otherwise; while the contact is open (N = 0) the tangential force
vanishes and the slider follows :math:`u_t` (y = u_t), so after re-contact the contact sticks from a zero tangential
force. The element's force is :math:`\sum_i w_{t,i} T_i + w_{n,i} N_i`. This is the 2-D contact of Yang & Menq
(1998) and Petrov & Ewins (2003) with a linear normal stiffness.

**Normal force: exact.** N is the positive part of the trig polynomial :math:`v = n_0 + k_n u_n`, so its Fourier
coefficients come from the lift-off and re-contact angles (the zeros of v) in closed form (:mod:`._intervals`, the
unilateral spring's machinery), exact whatever the sampling.

**Tangential force: exact transition angles** (``method="exact"``, the default). The slip limit
:math:`S = \mu\max(v, 0)` vanishes on the open intervals, where the slider follows :math:`u_t`; so an open
interval erases the slider's memory, and each closed interval :math:`[a, b]` (re-contact a: an up-crossing of v,
lift-off b: the next down-crossing) is a forward march from :math:`y = u_t(a)` (both bounds
:math:`u_t \mp S/k_t` meet there), with no periodicity condition. Its events are those of the Jenkins element
(:mod:`hbjax.elements.jenkins`): stops where :math:`g_\pm = k_t u_t' \mp S'` changes sign against the slip (the
slider stops, y = u_t ∓ S/k_t there), slip± starts where :math:`\pm k_t(u_t - y_c) - S` rises through zero on the
monotone rise to the next ± stop beyond the current level (the earlier of the two directions wins), with the
lift-off b as one more stop of both directions (S → 0 there, so y = u_t(b)). At re-contact
:math:`f_\pm = \pm k_t(u_t - y) - S` starts at zero with slope :math:`\pm g_\pm(a)`: the contact slips at once where
:math:`k_t|u_t'(a)| > \mu v'(a)`, else it sticks from T = 0. Every piece of T is a trig polynomial (stick:
:math:`k_t(u_t - u_t(\theta_c)) \pm S(\theta_c)`, slip: ±S, open: 0), so the coefficients are closed-form
integrals over the pieces, :math:`T_c = k_t A U_t + B\,\mu V`. Without lift-off (v > 0 throughout) the law is
:func:`hbjax.elements.jenkins` with ``slip_force = μ n0`` and ``coupling = μ k_n w_n``, and its loop (a cycle,
found by the Jenkins element's search) is used as it is. The angles and matrices come from one Numba kernel
(:mod:`hbjax.elements.jenkins._contact_kernel`: an XLA FFI call on the CPU, a host callback elsewhere).

**Jacobian.** T is continuous at every event and the slider velocity vanishes at the stops, so the angles drop
out of the first derivative, except the re-contact angle a: the stick level :math:`u_t(a)` after it moves with
it. By the implicit function theorem :math:`\dot a = -\dot v(a)/v'(a)`, which adds
:math:`E\,\delta V` with :math:`E = k_t\nu\,G_a\,(u_t'(a)/v'(a))\,\varphi(a)^{\mathsf T}`
(:math:`G_a = \int\varphi_k` over the stick after a); :math:`\delta T_c = \delta k_t A U_t + k_t A\,\delta U_t +
B\,\delta(\mu V) + E\,\delta V`. Second derivatives (the peak's extended system) move the matrices along the
tangent by central differences of the kernel (relative step 1e-5).

**Tangential force: the sampled steady loop** (``method="aft"``, and where Numba is missing). On
:math:`\theta_j = 2\pi j/N_s` the slider obeys the exact return
map :math:`y_j = \mathrm{clip}(y_{j-1};\ u_{t,j} - \mu N_j/k_t,\ u_{t,j} + \mu N_j/k_t)` (an open sample clamps y
to :math:`u_{t,j}`), evaluated as a parallel prefix of clamp maps (:func:`.jenkins._aft.aft_hysteresis`); the loop
entered at the centre of the period map's fixed points is the steady one (unique after any slip or lift-off), and
it is projected by the real DFT. At re-contact the last open sample clamps the slider to :math:`u_t` at the exact
re-contact angle (a zero of v), not at the sample, so the slider that sticks after re-contact sits where it should;
then the coefficients converge as :math:`O(N_s^{-2})` (the other events fall between samples, where ẏ = 0 or the
force is continuous);
``n_samples`` (default 1024) sets :math:`N_s`. The derivative is exact for the sampled map (a gather, custom JVP).
:meth:`Contact2D.loop` returns this sampled loop with either method.

Closed contact at rest (:math:`n_0 > 0`): the tangent is :math:`k_t w_t w_t^{\mathsf T} + k_n w_n w_n^{\mathsf T}`
(:meth:`Contact2D.stuck_tangent`).

References: B. D. Yang, C. H. Menq, *Characterization of contact kinematics and application to the design of wedge
dampers in turbomachinery blading*, J. Eng. Gas Turbines Power 120 (1998) 410–423; E. P. Petrov, D. J. Ewins,
*Analytical formulation of friction interface elements for analysis of nonlinear multi-harmonic vibrations of bladed
disks*, J. Turbomach. 125 (2003) 364–371; K. Y. Sanliturk, D. J. Ewins, J. Sound Vib. 193 (1996) 511–523
(AFT with variable normal load).
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np
from jax.custom_derivatives import SymbolicZero

from .. import _validate
from .._pytree import is_concrete
from ..fourier import HarmonicBasis
from ._intervals import live_angles, positive_length, positive_part, sign_changes
from .jenkins import ProductIntegrals, embed_matrix, full_layout, phi, trig_eval
from .base import ContactElement, direction_rows, per_contact
from .jenkins import aft_hysteresis, contact_exact_available, contact_matrices

__all__ = ["Contact2D", "contact"]


class Contact2D(ContactElement):
    """Friction contact(s) with normal load from the gap; build with :func:`contact`.

    Fields: ``w_t``, ``w_n`` (n,) or (m, n); ``kt``, ``kn`` (force/length), ``mu`` (–), ``n0`` (force), scalars or
    (m,). Static: ``method`` (``"exact"``: transition angles; ``"aft"``: the sampled loop), ``n_samples``
    (samples per period of the sampled loop), ``n_grid`` (bracketing intervals for the angles; None:
    ``max(64, 16·H)``).
    """

    _data = ("w_t", "w_n", "kt", "kn", "mu", "n0")
    _static = ("n_samples", "n_grid", "method")
    degree = None
    hysteretic = True

    def __init__(self, w_t, w_n, kt, kn, mu, n0, n_samples: int = 1024, n_grid: int | None = None,
                 method: str = "exact"):
        w_t, w_n = direction_rows(w_t, "w_t"), direction_rows(w_n, "w_n")
        m = None if w_t.ndim == 1 else int(w_t.shape[0])
        pc = lambda v, name: per_contact(v, m, name)
        self._set(w_t=w_t, w_n=w_n, kt=pc(kt, "kt"), kn=pc(kn, "kn"), mu=pc(mu, "mu"), n0=pc(n0, "n0"),
                  n_samples=int(n_samples), n_grid=n_grid, method=method)

    def half_wave_odd(self) -> bool:
        return False

    def polynomials(self, basis: HarmonicBasis, X):
        """Full-layout coefficients (m, 2P+1) of u_t and of v = n0 + kn·u_n (N = max(v, 0)); P = H_max."""
        Wt, Wn, _, kn, _, n0 = self.contact_arrays()
        P = basis.h_max
        E = jnp.asarray(embed_matrix(basis, P)).T
        Ut = (X @ Wt.T).T @ E
        V = kn[:, None] * ((X @ Wn.T).T @ E)
        return Ut, V.at[:, 0].add(n0), P

    def _loop(self, Ut, V, sc, P: int, n_samples: int):
        """Samples (m, N_s) of u_t, N and T of the steady loop (``sc``: the zeros of V)."""
        _, _, kt, _, mu, _ = self.contact_arrays()
        th = 2 * np.pi * np.arange(n_samples) / n_samples
        Ph = jnp.asarray(phi(th, *full_layout(P)))
        ut, Nv = Ut @ Ph.T, jnp.maximum(V @ Ph.T, 0.0)
        # the last open sample before each re-contact clamps the slider to u_t at the exact re-contact angle
        # (instead of u_t at the sample: an O(Δθ) error in the stuck slider's position that would persist through
        # the stick phase after re-contact)
        theta = live_angles(V, sc)
        j = jnp.clip(jnp.floor(jax.lax.stop_gradient(theta) * (n_samples / (2 * np.pi))).astype(jnp.int32),
                     0, n_samples - 1)
        uc = trig_eval(Ut[:, None, :], theta, P)[0]                         # (m, K)
        hit = (jnp.arange(n_samples) == j[..., None]) & (sc.valid & sc.up)[..., None]   # (m, K, N_s)
        corr = jnp.any(hit, axis=1) & (Nv == 0)
        ub = jnp.where(corr, jnp.sum(jnp.where(hit, uc[..., None], 0.0), axis=1), ut)
        T = aft_hysteresis(ub, mu[:, None] * Nv, kt[:, None])
        return th, ut, Nv, jnp.where(corr, 0.0, T)

    def contact_coefficients(self, basis: HarmonicBasis, X):
        """Fourier coefficients ``(T_c (m, n_rows), N_c (m, n_rows))`` of the tangential and normal forces: from
        the transition angles (``method="exact"`` where Numba is installed), else from the sampled loop."""
        Ut, V, P = self.polynomials(basis, X)
        if self.method == "exact" and contact_exact_available():
            kt, mu = self.contact_arrays()[2], self.contact_arrays()[4]
            return _exact_coefficients(basis, self._grid(P))(Ut, V, kt, mu)
        sc = sign_changes(jax.lax.stop_gradient(V), P, self._grid(P))
        Nc = positive_part(ProductIntegrals(basis, P), V, sc)
        th, _, _, T = self._loop(Ut, V, sc, P, self.n_samples)
        weight = np.where(basis.row_harmonic == 0, 1.0, 2.0) / th.size
        Tc = T @ jnp.asarray(basis.synthesis(th) * weight)
        return Tc, Nc

    def fourier_force(self, basis: HarmonicBasis, X, Xdot, omega):
        Wt, Wn = self.contact_arrays()[:2]
        Tc, Nc = self.contact_coefficients(basis, X)
        return Tc.T @ Wt + Nc.T @ Wn

    def dissipation(self, basis: HarmonicBasis, X):
        r"""Energy dissipated per cycle :math:`\oint T\,du_t = \pi\sum_h h\,(T_{c,h}U_{s,h} - T_{s,h}U_{c,h})`
        (force·length; the normal spring is conservative), per contact: a scalar or (m,)."""
        Wt = self.contact_arrays()[0]
        Tc, _ = self.contact_coefficients(basis, X)
        U = (X @ Wt.T).T                                                  # (m, n_rows)
        h = jnp.asarray(basis.row_harmonic, dtype=float)
        s = np.asarray(basis.row_is_sin)
        cos_rows, sin_rows = np.where((~s) & (basis.row_harmonic > 0))[0], np.where(s)[0]
        e = np.pi * jnp.sum(h[cos_rows] * (Tc[:, cos_rows] * U[:, sin_rows] - Tc[:, sin_rows] * U[:, cos_rows]), -1)
        return self._single(e)

    def liftoff_fraction(self, basis: HarmonicBasis, X):
        """Fraction of the period with the contact open (N = 0): a scalar or (m,)."""
        _, V, P = self.polynomials(basis, X)
        sc = sign_changes(jax.lax.stop_gradient(V), P, self._grid(P))
        return self._single(1.0 - positive_length(sc) / (2 * np.pi))

    def loop(self, basis: HarmonicBasis, X, n_samples: int | None = None):
        """``(θ, u_t, N, T)`` samples of the steady loop (leading contact axis for several contacts)."""
        Ut, V, P = self.polynomials(basis, X)
        sc = sign_changes(jax.lax.stop_gradient(V), P, self._grid(P))
        th, ut, Nv, T = self._loop(Ut, V, sc, P, int(n_samples or self.n_samples))
        return th, self._single(ut), self._single(Nv), self._single(T)


def _exact_coefficients(basis: HarmonicBasis, n_grid: int):
    r"""``(U_t, V, k_t, μ) ↦ (T_c, N_c)`` (leading contact axis) from the kernel's matrices
    (:func:`.jenkins.contact_matrices`): :math:`T_c = k_t A U_t + B\,\mu V`, :math:`N_c = Q V`, with the first
    derivative :math:`\delta T_c = \delta k_t A U_t + k_t A\,\delta U_t + B\,\delta(\mu V) + E\,\delta V`,
    :math:`\delta N_c = Q\,\delta V` (module notes); value and tangents share one kernel call. Second derivatives
    move the matrices (the angles) along the tangent by central differences of the kernel (:func:`_live`, relative
    step 1e-5: ~1e-10 where the events do not change between the two points)."""
    h, s = np.asarray(basis.row_harmonic), np.asarray(basis.row_is_sin)
    sg = jax.lax.stop_gradient
    kernel = lambda Ut, V, kt, mu: contact_matrices(Ut, V, kt, mu, n_grid, h, s)[:4]
    live = _live(kernel)
    mv = lambda M, v: jnp.einsum("mkp,mp->mk", M, v)

    @jax.custom_jvp
    def coefficients(Ut, V, kt, mu, mats):
        A, B, _, Q = mats
        return kt[:, None] * mv(A, Ut) + mv(B, mu[:, None] * V), mv(Q, V)

    def coefficients_jvp(primals, tangents):
        Ut, V, kt, mu, mats = primals
        dU, dV, dkt, dmu = tangents[:4]
        A, B, E, Q = live(Ut, V, kt, mu, mats)
        Tc, Nc = coefficients(Ut, V, kt, mu, mats)
        zero = lambda t: isinstance(t, SymbolicZero)
        dT, dN = jnp.zeros_like(Tc), jnp.zeros_like(Nc)
        # symbolic zeros (kt, μ and n0 in a Jacobian in X) are skipped; δU and δV share one product
        if not zero(dkt):
            dT = dT + dkt[:, None] * mv(A, Ut)
        if not zero(dmu):
            dT = dT + dmu[:, None] * mv(B, V)
        if not (zero(dU) and zero(dV)):
            both = jnp.concatenate([kt[:, None, None] * A, mu[:, None, None] * B + E], -1)
            dT = dT + mv(both, jnp.concatenate([jnp.zeros_like(Ut) if zero(dU) else dU,
                                                jnp.zeros_like(V) if zero(dV) else dV], -1))
        if not zero(dV):
            dN = mv(Q, dV)
        return (Tc, Nc), (dT, dN)

    coefficients.defjvp(coefficients_jvp, symbolic_zeros=True)
    return lambda Ut, V, kt, mu: coefficients(Ut, V, kt, mu, kernel(sg(Ut), sg(V), sg(kt), sg(mu)))


def _live(kernel, rel_step: float = 1e-5):
    """``(U_t, V, k_t, μ, mats) ↦ mats`` whose derivative is the kernel's matrices' central difference along the
    tangent (relative step ``rel_step`` of the largest relative component of the tangent): the angles' motion, for
    second derivatives of the coefficients (the first derivative holds them fixed)."""
    @jax.custom_jvp
    def live(Ut, V, kt, mu, mats):
        return mats

    @live.defjvp
    def live_jvp(primals, tangents):
        Ut, V, kt, mu, mats = primals
        sg = jax.lax.stop_gradient
        dU, dV, dkt, dmu = (sg(t) for t in tangents[:4])
        size = lambda t, x: jnp.max(jnp.abs(t)) / jnp.maximum(jnp.max(jnp.abs(x)), 1e-300)
        norm = jnp.maximum(jnp.maximum(size(dU, Ut), size(dV, V)), jnp.maximum(size(dkt, kt), size(dmu, mu)))
        eps = rel_step / jnp.where(norm > 0, norm, 1.0)
        at = lambda e: kernel(*(sg(x) + e * t for x, t in ((Ut, dU), (V, dV), (kt, dkt), (mu, dmu))))
        plus, minus = at(eps), at(-eps)
        diff = tuple(jnp.where(norm > 0, (p - q) / (2 * eps), 0.0) for p, q in zip(plus, minus))
        return mats, diff

    return live


def contact(w_t, w_n, *, kt, kn, mu, n0, n_samples: int = 1024, n_grid: int | None = None,
            method: str = "exact") -> Contact2D:
    r"""A friction contact with normal load :math:`N = \max(0, n_0 + k_n w_n\cdot x)` and a Jenkins tangential
    force :math:`T = k_t(w_t\cdot x - y)`, :math:`|T| \le \mu N` (module notes).

    **Arguments:**
    - ``w_t``, ``w_n``: tangential and normal directions (n,), or one row per contact (m, n) each.
    - ``kt``: tangential contact stiffness > 0 (force/length); ``kn``: normal contact stiffness > 0 (force/length).
    - ``mu``: friction coefficient ≥ 0; ``n0``: normal pre-load at x = 0 (force; < 0: an initial gap −n0/kn).
    - ``method``: ``"exact"`` (transition angles, default; needs Numba, else the sampled loop is used) or
      ``"aft"`` (the sampled steady loop on ``n_samples`` samples per period).
    - ``n_samples``: samples per period of the sampled loop (an integer ≥ 16; error O(N_s⁻²)).
    - ``n_grid``: bracketing intervals per period for the angles (None: ``max(64, 16·H)``).
    """
    if method not in ("exact", "aft"):
        raise ValueError(f"method: must be 'exact' or 'aft', got {method!r}")
    _validate.positive("kt", kt)
    _validate.positive("kn", kn)
    _validate.positive("mu", mu, strict=False)
    _validate.finite("n0", n0)
    if int(n_samples) != n_samples or n_samples < 16:
        raise ValueError(f"n_samples: must be an integer >= 16, got {n_samples!r}")
    if n_grid is not None and (int(n_grid) != n_grid or n_grid < 8):
        raise ValueError(f"n_grid: must be an integer >= 8, got {n_grid!r}")
    if is_concrete(w_t, w_n):
        st, sn = np.shape(w_t), np.shape(w_n)
        if st != sn:
            raise ValueError(f"w_n: must have the shape of w_t {st}, got {sn}")
        m = 1 if len(st) == 1 else st[0]
        for name, v in (("kt", kt), ("kn", kn), ("mu", mu), ("n0", n0)):
            if np.ndim(v) > 1 or (np.ndim(v) == 1 and (len(st) == 1 or np.shape(v)[0] != m)):
                raise ValueError(f"{name}: must be a scalar or one value per contact ({m},), got shape {np.shape(v)}")
    return Contact2D(w_t, w_n, kt, kn, mu, n0, n_samples=n_samples, n_grid=n_grid, method=method)
