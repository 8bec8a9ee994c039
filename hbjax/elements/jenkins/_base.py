r"""Fields, contacts and trig polynomials shared by the Jenkins elements (exact and AFT).

A Jenkins element holds one or several **contacts**. Contact i acts on the relative displacement
:math:`u_i(\theta) = w_i\cdot x(\theta)` (θ = ωt) through a contact spring :math:`k_{d,i}` in series
with a massless Coulomb slider :math:`y_i`, and pushes back along :math:`w_i` with the spring force

.. math::  T_i = k_{d,i}(u_i - y_i),\qquad |T_i| \le S_i(\theta),\qquad
           S_i(\theta) = S_{0,i}\Big(1 + \sum_h a_{ih}\cos h\theta + b_{ih}\sin h\theta\Big) + c_i\cdot x(\theta).

``w`` is ``(n,)`` for one contact or ``(m, n)`` for m contacts (a bladed disk: one per blade);
``kd``, ``slip_force`` are scalars or ``(m,)``; ``load_cos``, ``load_sin`` (normalised load
harmonics 1..H_N) ``(H_N,)`` or ``(m, H_N)``; ``coupling`` (:math:`c_i = \mu k_n w_n`, wedge
coupling) ``(n,)`` or ``(m, n)``. One-contact elements keep their one-contact shapes.
The element's force is :math:`\sum_i T_i w_i`. Subclasses provide the scalar force coefficients
of every contact from the full-layout coefficients of :math:`u_i` and :math:`S_i`
(:meth:`AbstractJenkins.contact_coefficients`).
"""

from __future__ import annotations

import jax.numpy as jnp
import numpy as np

from ... import _validate
from ..._pytree import is_concrete
from ...fourier import HarmonicBasis
from ..base import RelativeElement, direction_rows as _direction_rows, per_contact as _per_contact
from ._trig import embed_matrix, full_layout, phi

__all__ = ["AbstractJenkins", "check_load"]


def _known_zero(*arrays) -> bool:
    """Whether the arrays are concrete (not traced) and all zero."""
    return is_concrete(*arrays) and not any(np.any(np.asarray(a)) for a in arrays)


class AbstractJenkins(RelativeElement):
    """Base of :class:`~hbjax.elements.Jenkins` (exact) and :class:`~hbjax.elements.JenkinsAFT`.

    Fields: ``w``, ``kd`` (force/length), ``slip_force`` :math:`S_0 = \\mu N_0` (force),
    ``load_cos``/``load_sin`` (dimensionless), ``coupling`` (force/length); shapes in the module notes.
    """

    _data = ("w", "kd", "slip_force", "load_cos", "load_sin", "coupling")
    degree = None
    hysteretic = True

    def _init_fields(self, w, kd, slip_force, load_cos=(), load_sin=(), coupling=None):
        w = _direction_rows(w, "w")
        m = None if w.ndim == 1 else int(w.shape[0])

        def loads(a):
            if not np.size(a):
                return jnp.zeros((0,) if m is None else (m, 0))
            arr = jnp.asarray(a, dtype=float)
            return _per_contact(arr if arr.ndim else arr[None], m, "load_cos/load_sin", trailing=1)

        lc, ls = loads(load_cos), loads(load_sin)
        hn = max(lc.shape[-1], ls.shape[-1])
        pad = lambda a: jnp.pad(a, [(0, 0)] * (a.ndim - 1) + [(0, hn - a.shape[-1])])
        cpl = jnp.zeros_like(w) if coupling is None else jnp.asarray(coupling, dtype=float)
        if m is not None:
            cpl = jnp.broadcast_to(cpl, w.shape)
        self._set(w=w, kd=_per_contact(kd, m, "kd"), slip_force=_per_contact(slip_force, m, "slip_force"),
                  load_cos=pad(lc), load_sin=pad(ls), coupling=cpl)

    # -- contacts -------------------------------------------------------------------------------
    @property
    def n_contacts(self) -> int:
        return 1 if jnp.ndim(self.w) == 1 else int(self.w.shape[0])

    def contact_arrays(self):
        """``(W (m, n), kd (m,), S0 (m,), A (m, H_N), B (m, H_N), coupling (m, n))`` of all contacts."""
        one = jnp.ndim(self.w) == 1
        lift = (lambda a: a[None]) if one else (lambda a: a)
        return (lift(self.w), lift(self.kd), lift(self.slip_force), lift(self.load_cos), lift(self.load_sin),
                lift(self.coupling))

    def stuck_tangent(self, n: int):
        r"""``(K_e, C_e)`` at small amplitude about rest: every contact with a positive slip force sticks, so
        :math:`K_e = \sum_i k_{d,i} w_i w_i^T` (its contact spring); no damping."""
        W, kd, S0 = self.contact_arrays()[:3]
        k = jnp.where(S0 > 0, kd, 0.0)
        return (W.T * k) @ W, jnp.zeros((n, n))

    def half_wave_odd(self) -> bool:
        """A constant normal load (no load harmonics, no coupling to x): the hysteresis loop is point-symmetric."""
        return _known_zero(self.load_cos, self.load_sin, self.coupling)

    def degree_of(self, basis: HarmonicBasis) -> int:
        """P = max(H, H_N): degree of the trig polynomials u and S."""
        return max(basis.h_max, int(self.load_cos.shape[-1]))

    def trig_coeffs(self, basis: HarmonicBasis, X):
        """Full-layout coefficients ``(U, S)``, each ``(m, 2P+1)``, of :math:`u_i` and :math:`S_i` for
        displacement coefficients X ``(n_rows, n)``; and P."""
        P = self.degree_of(basis)
        W, kd, S0, A, B, Cp = self.contact_arrays()
        E = jnp.asarray(embed_matrix(basis, P))
        U = (X @ W.T).T @ E.T
        hn = A.shape[-1]
        Sp = jnp.zeros((W.shape[0], 2 * P + 1)).at[:, 0].set(1.0)
        if hn:
            Sp = Sp.at[:, 1:2 * hn + 1:2].set(A).at[:, 2:2 * hn + 2:2].set(B)
        S = S0[:, None] * Sp
        if not _known_zero(self.coupling):
            S = S + (X @ Cp.T).T @ E.T           # a known zero coupling would be two products per evaluation
        return U, S, P

    # -- the element interface ------------------------------------------------------------------
    def contact_coefficients(self, basis: HarmonicBasis, U, S, kd, P: int):
        """Fourier coefficients ``(m, n_rows)`` of every contact's force T_i (subclasses)."""
        raise NotImplementedError

    def fourier_force(self, basis: HarmonicBasis, X, Xdot, omega):
        U, S, P = self.trig_coeffs(basis, X)
        W, kd = self.contact_arrays()[:2]
        return self.contact_coefficients(basis, U, S, kd, P).T @ W

    def scalar_coefficients(self, basis: HarmonicBasis, X):
        """Fourier coefficients of the scalar force T for displacement coefficients X (n_rows, n):
        ``(n_rows,)`` for one contact, ``(m, n_rows)`` for m contacts."""
        U, S, P = self.trig_coeffs(basis, X)
        c = self.contact_coefficients(basis, U, S, self.contact_arrays()[1], P)
        return c[0] if jnp.ndim(self.w) == 1 else c

    def slip_force_samples(self, basis: HarmonicBasis, X, theta):
        """S(θ) = μN(θ) at angles θ: ``θ.shape`` for one contact, ``(m,) + θ.shape`` for m contacts."""
        U, S, P = self.trig_coeffs(basis, X)
        vals = jnp.einsum("...p,mp->m...", phi(jnp.asarray(theta), *full_layout(P)), S)
        return vals[0] if jnp.ndim(self.w) == 1 else vals


def check_load(eta, delta, load):
    """Refuse separating prescribed loads in Python (N(θ) ≤ 0 somewhere), per contact."""
    _validate.finite("eta", eta)
    _validate.finite("delta", delta)
    if is_concrete(eta):
        e = np.asarray(eta, dtype=float)
        if not np.all((0.0 <= e) & (e < 1.0)):
            raise ValueError(
                f"eta: the normal load N(θ) = N0·(1 + η·sin(θ + δ)) must stay positive (no contact separation), "
                f"so 0 <= eta < 1 is required, got eta = {eta!r}"
            )
    if load is not None and is_concrete(load, eta, delta):
        lc, ls = (np.atleast_1d(np.asarray(a, dtype=float)) for a in load)
        th = np.linspace(0, 2 * np.pi, 4096, endpoint=False)
        e, d = np.asarray(eta, dtype=float)[..., None], np.asarray(delta, dtype=float)[..., None]
        n = 1 + e * np.sin(th + d)
        for k in range(max(lc.shape[-1], ls.shape[-1])):
            a = lc[..., k:k + 1] if k < lc.shape[-1] else 0.0
            b = ls[..., k:k + 1] if k < ls.shape[-1] else 0.0
            n = n + a * np.cos((k + 1) * th) + b * np.sin((k + 1) * th)
        if n.min() <= 0:
            raise ValueError(
                f"load: the normal load N(θ)/N0 = 1 + η·sin(θ+δ) + Σ a_h cos hθ + b_h sin hθ reaches {n.min():.4g} <= 0 "
                f"(contact separation; lower eta or the load harmonics)"
            )
