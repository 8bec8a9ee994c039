r"""Nonlinear force elements: the interface every element implements.

An element adds a force vector :math:`f_{nl}(x, \dot x, \theta)` to
:math:`M\ddot x + C\dot x + Kx + f_{nl} = f_{ext}`. It provides its Fourier coefficients
through :meth:`Element.fourier_force` (coefficient matrices ``(n_rows, n)`` in, out). The default
is AFT: synthesise ``x, ẋ`` on the basis's time grid, call :meth:`Element.time_force`, and
project back. Elements with exact Fourier coefficients (the Jenkins element) override
``fourier_force`` instead.

Most elements act along one relative coordinate :math:`u = w \cdot x` and push back along ``w``
(:class:`RelativeElement`): a new element is then one method ``scalar_force(u, udot, theta)``.
"""

from __future__ import annotations

import jax.numpy as jnp
import numpy as np

from .._pytree import Pytree, is_concrete
from ..fourier import HarmonicBasis


class Element(Pytree):
    """Base class. ``degree``: polynomial degree in (x, ẋ) for alias-free AFT, or None (non-polynomial)."""

    degree: int | None = None
    #: True for hysteretic elements: no instantaneous time-domain law, only Fourier coefficients.
    hysteretic: bool = False
    #: True where the force law is smooth in (x, ẋ) (a polynomial, a tanh law): a continued branch then has no
    #: corners, and the continuation tries no corner steps there (:func:`hbjax._continuation._driver.smooth`); the
    #: default False (unknown: a stick-slip or contact law may have corners) keeps them.
    smooth: bool = False

    def time_force(self, x, xdot, theta):
        """Force samples ``(n_time, n)`` from displacement and velocity samples ``(n_time, n)`` at angles θ."""
        raise NotImplementedError(f"{type(self).__name__} has no instantaneous force law (hysteretic element)")

    def half_wave_odd(self) -> bool:
        """True if the force law is odd under the half-period shift, ``f(−x, −ẋ, θ + π) = −f(x, ẋ, θ)`` for all
        motions (then Hill's matrix of an odd-harmonic orbit splits, :mod:`hbjax._stability._hill`). Decided from
        concrete field values; False when unknown (the default: correct, only slower)."""
        return False

    def stuck_tangent(self, n: int):
        """The element's tangent ``(K_e, C_e)``, two ``(n, n)`` matrices, at small amplitude about rest: stuck
        friction, a closed (pre-loaded) contact, a spring's linear part. Default starts of ``hb.solve``/``hb.frf``
        add them to the model's K and C for their linear guess. The default is no contribution (zeros)."""
        zero = jnp.zeros((n, n))
        return zero, zero

    def fourier_force(self, basis: HarmonicBasis, X, Xdot, omega):
        """Fourier coefficients ``(n_rows, n)`` of the force, from coefficient matrices of x and ẋ (AFT)."""
        x = basis.to_time(X)
        xdot = basis.to_time(Xdot)
        return basis.to_freq(self.time_force(x, xdot, jnp.asarray(basis.theta)))


class RelativeElement(Element):
    """An element on ``u = w·x`` whose force ``f(u, u̇, θ)`` acts along ``w`` (ground or between DOFs)."""

    def scalar_force(self, u, udot, theta):
        raise NotImplementedError

    def time_force(self, x, xdot, theta):
        f = self.scalar_force(x @ self.w, xdot @ self.w, theta)
        return f[..., None] * self.w


def direction(w, name: str = "w") -> jnp.ndarray:
    """Validate a direction vector (1-D, finite, not all zero)."""
    arr = np.asarray(w, dtype=float) if is_concrete(w) else w
    if is_concrete(w):
        if arr.ndim != 1 or arr.size == 0:
            raise ValueError(f"{name}: must be a 1-D vector over the DOFs, got shape {arr.shape}")
        if not np.all(np.isfinite(arr)) or not np.any(arr != 0):
            raise ValueError(f"{name}: must be finite and not all zero, got {w!r}")
    return jnp.asarray(arr, dtype=float)


def direction_rows(w, name: str):
    """Validate one direction (n,) or one per contact (m, n): finite, no all-zero row."""
    if not is_concrete(w):
        return jnp.asarray(w, dtype=float)
    arr = np.asarray(w, dtype=float)
    if arr.ndim not in (1, 2) or arr.size == 0:
        raise ValueError(f"{name}: must be a vector (n,) or one row per contact (m, n), got shape {arr.shape}")
    rows = np.atleast_2d(arr)
    if not np.all(np.isfinite(rows)) or not np.all(np.any(rows != 0, axis=1)):
        raise ValueError(f"{name}: must be finite and no row all zero, got {w!r}")
    return jnp.asarray(arr)


def per_contact(value, m: int | None, name: str, trailing: int = 0):
    """A scalar (or a (k,) vector when trailing = 1) shared by all contacts, or one per contact."""
    arr = jnp.asarray(value, dtype=float)
    if m is None:
        return arr
    if arr.ndim == trailing:
        return jnp.broadcast_to(arr, (m,) + arr.shape)
    if arr.ndim != trailing + 1 or arr.shape[0] != m:
        raise ValueError(f"{name}: expected one value per contact (leading axis {m}), got shape {arr.shape}")
    return arr


class FunctionElement(RelativeElement):
    """A user force law as a plain function: ``f = fn(u, u̇, params)`` along ``w``.

    ``fn`` must be a JAX-traceable function (static: define it once at module level so compiled
    code is reused); ``params`` is any pytree of numbers it needs (leaves: differentiable);
    ``degree`` its polynomial degree for alias-free AFT, or None.
    """

    _data = ("w", "params")
    _static = ("fn", "degree")

    def __init__(self, w, fn, params=(), degree: int | None = None):
        self._set(w=direction(w), params=params, fn=fn, degree=degree)

    def scalar_force(self, u, udot, theta):
        return self.fn(u, udot, self.params)


def custom(w, fn, params=(), degree: int | None = None) -> FunctionElement:
    """``hb.elements.custom(w, lambda u, v, p: p * v * abs(v), params=0.1, degree=None)``: a new element in one line."""
    return FunctionElement(w, fn, params, degree)


class ContactElement(Element):
    """What the friction contacts with a normal load from the gap share (:func:`hbjax.elements.contact`,
    :func:`hbjax.elements.contact3d`): ``w_t`` one contact's tangential rows (rank ``tangent_rank``: a vector for
    one direction, a (2, n) array for two) or m of them stacked; ``w_n``, ``kt``, ``kn``, ``mu``, ``n0`` one per
    contact."""

    #: the rank of one contact's ``w_t`` (1: a vector, 2: two tangential rows)
    tangent_rank: int = 1

    @property
    def n_contacts(self) -> int:
        return 1 if jnp.ndim(self.w_t) == self.tangent_rank else int(self.w_t.shape[0])

    def contact_arrays(self):
        """``(Wt (m, [2,] n), Wn (m, n), kt, kn, mu, n0 (m,))``: every field with the contact axis first."""
        if jnp.ndim(self.w_t) == self.tangent_rank:
            return tuple(a[None] for a in (self.w_t, self.w_n, self.kt, self.kn, self.mu, self.n0))
        return self.w_t, self.w_n, self.kt, self.kn, self.mu, self.n0

    def _single(self, a):
        return a[0] if jnp.ndim(self.w_t) == self.tangent_rank else a

    def _grid(self, P: int) -> int:
        return int(self.n_grid or max(64, 16 * P))

    def stuck_tangent(self, n: int):
        """Closed at rest (n0 > 0): ``Σ kt W_tᵀW_t + kn w_n w_nᵀ``; open (n0 < 0): zero; touching (n0 = 0): the
        normal spring's describing-function value kn/2 and no tangential stiffness (the slip limit vanishes with
        the amplitude)."""
        Wt, Wn, kt, kn, _, n0 = self.contact_arrays()
        closed = jnp.where(n0 > 0, 1.0, 0.0)
        kn_eff = kn * jnp.where(n0 > 0, 1.0, jnp.where(n0 < 0, 0.0, 0.5))
        Wt = Wt.reshape(Wt.shape[0], -1, Wt.shape[-1])                       # (m, rows, n)
        return jnp.einsum("mkn,m,mkp->np", Wt, kt * closed, Wt) + (Wn.T * kn_eff) @ Wn, jnp.zeros((n, n))
