r"""Friction contact with two tangential directions and a circular Coulomb cone (the 3-D contact, AFT).

Contact i acts on a tangential relative displacement in its plane, :math:`\mathbf u_t = W_{t,i} x` (two rows of
:math:`W_{t,i}`: the two tangential directions), and a normal one :math:`u_n = w_{n,i}\cdot x` (θ = ωt). The
normal load is the 2-D contact's (:mod:`.contact2d`), :math:`N = \max(0, n_0 + k_n u_n)`, exact from the lift-off
and re-contact angles (:mod:`._intervals`). The tangential force is a 2-D Jenkins element, an isotropic spring
:math:`k_t` in series with a slider :math:`\mathbf y` in the plane, bounded by the circular cone

.. math::  \mathbf T = k_t(\mathbf u_t - \mathbf y),\qquad |\mathbf T| \le \mu N,

stick (ẏ = 0) inside, slip along :math:`\mathbf T` on the cone; while open (N = 0) the slider follows
:math:`\mathbf u_t`. The element's force is :math:`\sum_i W_{t,i}^{\mathsf T}\mathbf T_i + w_{n,i} N_i`
(Yang, Chen & Menq 1998, the 3-D contact kinematics; Petrov & Ewins 2003; Siewert et al. 2010, the circular cone in
multiharmonic balance; AFT as in Poudou & Pierre 2003).

**The steady loop on a grid.** On :math:`\theta_j = 2\pi j/N_s` the slider obeys the radial return map

.. math::  \mathbf d_j = \mathbf u_{t,j} - \mathbf y_{j-1},\qquad
           \mathbf y_j = \mathbf u_{t,j} - \mathbf d_j\,\min\!\big(1,\ \rho_j/|\mathbf d_j|\big),\qquad
           \rho_j = \mu N_j/k_t,

(the exact solution of the slider's law for a displacement that moves straight between samples), vectorised
over the contacts, a ``lax.scan`` over the samples. The period map :math:`\mathbf y_{N_s} = \Pi(\mathbf y_0)` is
iterated (``lax.while_loop``) from the centre of the box :math:`\max_j(u_{t,j} - \rho_j) \le y \le
\min_j(u_{t,j} + \rho_j)` until the slider state repeats (max change ≤ 1e-14 of the motion's scale, at most
``max_periods``; else NaN, which the solver reports as a failed Newton status): a contraction once the contact slips or opens (an open sample resets the slider; a slip
shrinks the offset across the slip), and the box centre itself when the contact sticks throughout (the 2-D
contact's convention: its centre of the fixed-point interval). In a motion along one tangential direction the
map is the 2-D contact's clamp map and the loop is the 2-D contact's, as is the re-contact correction: the last
open sample before a re-contact holds the slider at :math:`\mathbf u_t` of the exact re-contact angle.

**Derivative.** The steady start :math:`\mathbf y^*` moves by the implicit function theorem,
:math:`\dot{\mathbf y}^* = (I - \partial\Pi/\partial\mathbf y)^{-1}\dot\Pi` (2×2 per contact; the box centre's
tangent when the contact sticks throughout), and the last period is differentiated forward: the Jacobian is exact
for the sampled map.

References: B. D. Yang, M. L. Chu, C. H. Menq, *Stick–slip–separation analysis and non-linear stiffness and
damping characterization of friction contacts having variable normal load*, J. Sound Vib. 210 (1998) 461–481;
E. P. Petrov, D. J. Ewins, J. Turbomach. 125 (2003) 364–371; C. Siewert, L. Panning, J. Wallaschek, C. Richter,
*Multiharmonic forced response analysis of a turbine blading coupled by nonlinear contact forces*, J. Eng. Gas
Turbines Power 132 (2010) 082501; J. Poudou, C. Pierre, AIAA 2003-1411 (AFT for friction).
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np

from .. import _validate
from .._pytree import is_concrete
from ..fourier import HarmonicBasis
from ._intervals import live_angles, positive_length, positive_part, sign_changes
from .base import ContactElement, per_contact
from .jenkins import ProductIntegrals, embed_matrix, full_layout, phi, trig_eval

__all__ = ["Contact3D", "contact3d"]

_TOL = 1e-14


def _return_map(y, d_target, r):
    """One sample of the radial return map: slider y (2,), target u_t (2,), radius ρ: ``(y', d')``."""
    d = d_target - y
    dd = d @ d
    norm = jnp.sqrt(jnp.where(dd > 0, dd, 1.0))
    d = d * jnp.where(norm > r, r / norm, 1.0)
    return d_target - d, d


def _period(y0, u, r):
    """One period of samples for one contact: u (N_s, 2), ρ (N_s,); returns (y at the end, d = T/k_t (N_s, 2))."""
    return jax.lax.scan(lambda y, ur: _return_map(y, *ur), y0, (u, r))


def _box_centre(u, r):
    return 0.5 * (jnp.max(u - r[:, None], axis=0) + jnp.min(u + r[:, None], axis=0))


def _steady_start(u, r, max_periods: int):
    """The steady loop's entry slider (2,) of one contact (module notes); custom JVP by the implicit function
    theorem."""

    @jax.custom_jvp
    def start(u, r):
        scale = jnp.max(jnp.abs(u)) + jnp.max(r) + 1e-300
        y0 = _box_centre(u, r)

        def cond(c):
            return (c[2] < max_periods) & (c[3] > _TOL * scale)

        def body(c):
            y, _, k, _ = c
            y1 = _period(y, u, r)[0]
            return y1, y, k + 1, jnp.max(jnp.abs(y1 - y))

        y, _, _, change = jax.lax.while_loop(cond, body, (y0, y0, 0, jnp.inf))
        return jnp.where(change <= _TOL * scale, y, jnp.nan)             # not converged: NaN, Newton's failure status

    @start.defjvp
    def start_jvp(primals, tangents):
        u, r = primals
        y = start(u, r)
        Pi = lambda y, u, r: _period(y, u, r)[0]
        dPi = jax.jvp(lambda u, r: Pi(y, u, r), (u, r), tangents)[1]
        J = jax.jacfwd(Pi)(y, u, r)
        stuck = jnp.max(jnp.abs(J - jnp.eye(2))) == 0.0              # never slips, never opens: the box centre
        dy = jnp.linalg.solve(jnp.eye(2) - J + jnp.where(stuck, 1.0, 0.0) * jnp.eye(2), dPi)
        d_box = jax.jvp(_box_centre, (u, r), tangents)[1]
        return y, jnp.where(stuck, d_box, dy)

    return start(u, r)


class Contact3D(ContactElement):
    """Friction contact(s) with two tangential directions; build with :func:`contact3d`.

    Fields: ``w_t`` (2, n) or (m, 2, n); ``w_n`` (n,) or (m, n); ``kt``, ``kn`` (force/length), ``mu`` (–), ``n0``
    (force), scalars or (m,). Static: ``n_samples``, ``n_grid`` (as :class:`.Contact2D`), ``max_periods``.
    """

    _data = ("w_t", "w_n", "kt", "kn", "mu", "n0")
    _static = ("n_samples", "n_grid", "max_periods")
    tangent_rank = 2
    degree = None
    hysteretic = True

    def __init__(self, w_t, w_n, kt, kn, mu, n0, n_samples: int = 1024, n_grid: int | None = None,
                 max_periods: int = 200):
        w_t, w_n = jnp.asarray(w_t, dtype=float), jnp.asarray(w_n, dtype=float)
        m = None if w_t.ndim == 2 else int(w_t.shape[0])
        pc = lambda v, name: per_contact(v, m, name)
        self._set(w_t=w_t, w_n=w_n, kt=pc(kt, "kt"), kn=pc(kn, "kn"), mu=pc(mu, "mu"), n0=pc(n0, "n0"),
                  n_samples=int(n_samples), n_grid=n_grid, max_periods=int(max_periods))

    def polynomials(self, basis: HarmonicBasis, X):
        """Full-layout coefficients: u_t (m, 2, 2P+1), v = n0 + kn·u_n (m, 2P+1), and P = H_max."""
        Wt, Wn, _, kn, _, n0 = self.contact_arrays()
        P = basis.h_max
        E = jnp.asarray(embed_matrix(basis, P)).T
        Ut = jnp.einsum("rn,mkn->mkr", X, Wt) @ E
        V = kn[:, None] * ((X @ Wn.T).T @ E)
        return Ut, V.at[:, 0].add(n0), P

    def _loop(self, Ut, V, sc, P: int, n_samples: int):
        """Samples of u_t (m, N_s, 2), N (m, N_s) and T (m, N_s, 2) of the steady loop."""
        _, _, kt, _, mu, _ = self.contact_arrays()
        th = 2 * np.pi * np.arange(n_samples) / n_samples
        Ph = jnp.asarray(phi(th, *full_layout(P)))
        ut, Nv = jnp.swapaxes(Ut @ Ph.T, 1, 2), jnp.maximum(V @ Ph.T, 0.0)
        # the last open sample before each re-contact holds the slider at u_t of the exact re-contact angle
        theta = live_angles(V, sc)                                            # (m, K)
        j = jnp.clip(jnp.floor(jax.lax.stop_gradient(theta) * (n_samples / (2 * np.pi))).astype(jnp.int32),
                     0, n_samples - 1)
        uc = trig_eval(Ut[:, :, None, :], theta[:, None, :], P)[0]          # (m, 2, K)
        hit = (jnp.arange(n_samples) == j[..., None]) & (sc.valid & sc.up)[..., None]   # (m, K, N_s)
        corr = jnp.any(hit, axis=1) & (Nv == 0)
        ub = jnp.where(corr[..., None], jnp.einsum("mks,mck->msc", hit.astype(float), uc), ut)
        r = mu[:, None] * Nv / kt[:, None]
        y0 = jax.vmap(lambda u, r: _steady_start(u, r, self.max_periods))(ub, r)
        d = jax.vmap(lambda y, u, r: _period(y, u, r)[1])(y0, ub, r)
        return th, ut, Nv, kt[:, None, None] * d

    def contact_coefficients(self, basis: HarmonicBasis, X):
        """Fourier coefficients ``(T_c (m, 2, n_rows), N_c (m, n_rows))`` of the tangential and normal forces."""
        Ut, V, P = self.polynomials(basis, X)
        sc = sign_changes(jax.lax.stop_gradient(V), P, self._grid(P))
        Nc = positive_part(ProductIntegrals(basis, P), V, sc)
        th, _, _, T = self._loop(Ut, V, sc, P, self.n_samples)
        weight = np.where(basis.row_harmonic == 0, 1.0, 2.0) / th.size
        Tc = jnp.einsum("msc,sr->mcr", T, jnp.asarray(basis.synthesis(th) * weight))
        return Tc, Nc

    def fourier_force(self, basis: HarmonicBasis, X, Xdot, omega):
        Wt, Wn = self.contact_arrays()[:2]
        Tc, Nc = self.contact_coefficients(basis, X)
        return jnp.einsum("mcr,mcn->rn", Tc, Wt) + Nc.T @ Wn

    def liftoff_fraction(self, basis: HarmonicBasis, X):
        """Fraction of the period with the contact open (N = 0): a scalar or (m,)."""
        _, V, P = self.polynomials(basis, X)
        sc = sign_changes(jax.lax.stop_gradient(V), P, self._grid(P))
        return self._single(1.0 - positive_length(sc) / (2 * np.pi))

    def loop(self, basis: HarmonicBasis, X, n_samples: int | None = None):
        """``(θ, u_t (N_s, 2), N (N_s,), T (N_s, 2))`` samples of the steady loop (leading contact axis for
        several contacts)."""
        Ut, V, P = self.polynomials(basis, X)
        sc = sign_changes(jax.lax.stop_gradient(V), P, self._grid(P))
        th, ut, Nv, T = self._loop(Ut, V, sc, P, int(n_samples or self.n_samples))
        return th, self._single(ut), self._single(Nv), self._single(T)


def _directions(w_t, w_n):
    """Validate ``w_t`` (2, n) or (m, 2, n) and ``w_n`` (n,) or (m, n): finite, matching, no zero row, the two
    tangential rows independent."""
    wt, wn = np.asarray(w_t, dtype=float), np.asarray(w_n, dtype=float)
    if wt.ndim not in (2, 3) or wt.shape[-2] != 2 or wt.shape[-1] == 0:
        raise ValueError(f"w_t: must be two tangential rows (2, n) or two per contact (m, 2, n), got shape {wt.shape}")
    if wn.shape != wt.shape[:-2] + wt.shape[-1:]:
        raise ValueError(f"w_n: must have shape {wt.shape[:-2] + wt.shape[-1:]} (one row per contact of w_t "
                         f"{wt.shape}), got {wn.shape}")
    for name, a in (("w_t", wt), ("w_n", wn)):
        if not np.all(np.isfinite(a)):
            raise ValueError(f"{name}: must be finite, got {a!r}")
    pairs = wt.reshape(-1, 2, wt.shape[-1])
    if np.any(np.linalg.matrix_rank(pairs) < 2):
        raise ValueError("w_t: the two tangential rows of each contact must be linearly independent (no zero row)")
    if np.any(~np.any(np.atleast_2d(wn) != 0, axis=1)):
        raise ValueError("w_n: no row may be all zero")


def contact3d(w_t, w_n, *, kt, kn, mu, n0, n_samples: int = 1024, n_grid: int | None = None,
              max_periods: int = 200) -> Contact3D:
    r"""A friction contact with two tangential directions: normal load :math:`N = \max(0, n_0 + k_n w_n\cdot x)`,
    tangential force :math:`\mathbf T = k_t(W_t x - \mathbf y)` in a circular cone :math:`|\mathbf T| \le \mu N`
    (module notes).

    **Arguments:**
    - ``w_t``: the two tangential directions, rows of a (2, n) array, or (m, 2, n) for m contacts.
    - ``w_n``: the normal direction (n,), or (m, n).
    - ``kt``: tangential contact stiffness > 0 (force/length, isotropic in the plane); ``kn``: normal contact
      stiffness > 0 (force/length); ``mu``: friction coefficient ≥ 0; ``n0``: normal pre-load at x = 0 (force;
      < 0: an initial gap −n0/kn). Scalars or one per contact (m,).
    - ``n_samples``: samples per period of the tangential loop (an integer ≥ 16; error O(N_s⁻²) for slip along a
      fixed direction, O(N_s⁻¹) where the slip direction turns in the plane).
    - ``n_grid``: bracketing intervals per period for the lift-off angles (None: ``max(64, 16·H)``).
    - ``max_periods``: periods of the return map at most while the slider state converges (an integer ≥ 2).
    """
    _validate.positive("kt", kt)
    _validate.positive("kn", kn)
    _validate.positive("mu", mu, strict=False)
    _validate.finite("n0", n0)
    if int(n_samples) != n_samples or n_samples < 16:
        raise ValueError(f"n_samples: must be an integer >= 16, got {n_samples!r}")
    if n_grid is not None and (int(n_grid) != n_grid or n_grid < 8):
        raise ValueError(f"n_grid: must be an integer >= 8, got {n_grid!r}")
    if int(max_periods) != max_periods or max_periods < 2:
        raise ValueError(f"max_periods: must be an integer >= 2, got {max_periods!r}")
    if is_concrete(w_t, w_n):
        _directions(w_t, w_n)
        st = np.shape(w_t)
        m = 1 if len(st) == 2 else st[0]
        for name, v in (("kt", kt), ("kn", kn), ("mu", mu), ("n0", n0)):
            if np.ndim(v) > 1 or (np.ndim(v) == 1 and (len(st) == 2 or np.shape(v)[0] != m)):
                raise ValueError(f"{name}: must be a scalar or one value per contact ({m},), got shape {np.shape(v)}")
    return Contact3D(w_t, w_n, kt, kn, mu, n0, n_samples=n_samples, n_grid=n_grid, max_periods=max_periods)
