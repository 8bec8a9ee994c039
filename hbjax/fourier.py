r"""Harmonic bookkeeping: harmonic sets, the coefficient layout, time grids, AFT matrices, d/dθ.

The one place where the ordering of Fourier coefficients is defined. For a harmonic set
``(h_0, h_1, ...)`` (sorted, non-negative) and ``n`` degrees of freedom, the real coefficient
vector is **harmonic-major**::

    X = [c_0 | c_1, s_1 | c_2, s_2 | ...]        each block an n-vector

with :math:`x(\theta) = c_0 + \sum_h c_h \cos(h\theta) + s_h \sin(h\theta)`, :math:`\theta = \omega t`.
Reshaped to a matrix ``(n_rows, n)`` the rows are the scalar functions ``1, cos hθ, sin hθ, ...``
and the columns the DOFs, so that time samples are ``E @ X`` and the derivative is ``D @ X``.

Alternating frequency-time (AFT): ``N`` equidistant samples :math:`\theta_k = 2\pi k/N`; a force
that is a polynomial of degree ``p`` in ``x`` and ``ẋ`` has harmonics up to ``p·H``, so its
coefficients up to ``H`` are exact (alias-free) when ``N > (p + 1)·H``
(cf. Krack & Gross, *Harmonic Balance for Nonlinear Vibration Problems*, Springer 2019, §3.2).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import jax.numpy as jnp
import numpy as np

__all__ = ["HarmonicBasis", "harmonic_set", "alias_free_samples", "max_abs", "embed"]


def harmonic_set(H: int, *, odd: bool = False, constant: bool = True) -> tuple[int, ...]:
    """The harmonic set ``0..H`` (``constant=False`` drops 0), or the odd harmonics ``1, 3, ..., ≤ H``."""
    H = int(H)
    if H < 1:
        raise ValueError(f"harmonics: H must be an integer >= 1, got {H}")
    if odd:
        return tuple(range(1, H + 1, 2))
    return tuple(range(0 if constant else 1, H + 1))


def as_harmonic_set(harmonics) -> tuple[int, ...]:
    """Normalise ``harmonics``: an int H means ``0..H``; a sequence is checked (sorted, unique, >= 0)."""
    if isinstance(harmonics, (int, np.integer)):
        return harmonic_set(int(harmonics))
    try:
        hs = tuple(int(h) for h in harmonics)
    except TypeError:
        raise ValueError(f"harmonics: expected an int H >= 1 or a sequence of harmonics, got {harmonics!r}") from None
    if len(hs) == 0 or max(hs) < 1:
        raise ValueError(f"harmonics: the set must contain at least one harmonic >= 1, got {hs}")
    if any(h < 0 for h in hs) or len(set(hs)) != len(hs) or list(hs) != sorted(hs):
        raise ValueError(f"harmonics: must be sorted, unique, non-negative integers, got {hs}")
    return hs


def alias_free_samples(harmonics, degree: int) -> int:
    """Smallest sample count N that makes AFT exact for a polynomial force of ``degree``: N = (p+1)·H_max + 1."""
    hs = as_harmonic_set(harmonics)
    if degree < 1:
        raise ValueError(f"degree: must be >= 1, got {degree}")
    return (int(degree) + 1) * max(hs) + 1


@dataclass(frozen=True)
class HarmonicBasis:
    """Harmonic set, DOF count and AFT sample count; all matrices derive from these (hashable, static).

    **Arguments:**
    - ``harmonics``: sorted tuple of non-negative harmonic indices.
    - ``n_dof``: number of degrees of freedom n.
    - ``n_time``: AFT samples per period N (must exceed ``2·H_max``).
    """

    harmonics: tuple[int, ...]
    n_dof: int
    n_time: int

    def __post_init__(self):
        hs = as_harmonic_set(self.harmonics)
        object.__setattr__(self, "harmonics", hs)
        if int(self.n_dof) < 1:
            raise ValueError(f"n_dof: must be >= 1, got {self.n_dof}")
        if int(self.n_time) <= 2 * max(hs):
            raise ValueError(
                f"n_time: must exceed 2*H_max = {2 * max(hs)} for a well-posed DFT, got {self.n_time}"
            )

    # -- layout -----------------------------------------------------------------------------
    @property
    def h_max(self) -> int:
        return max(self.harmonics)

    @cached_property
    def row_harmonic(self) -> np.ndarray:
        """Harmonic index of each row: ``[0, h1, h1, h2, h2, ...]``."""
        rows = []
        for h in self.harmonics:
            rows.extend([h] if h == 0 else [h, h])
        return np.array(rows, dtype=np.int64)

    @cached_property
    def row_is_sin(self) -> np.ndarray:
        rows = []
        for h in self.harmonics:
            rows.extend([False] if h == 0 else [False, True])
        return np.array(rows)

    @property
    def n_rows(self) -> int:
        """Number of scalar Fourier functions per DOF (1 for h = 0, 2 for each h ≥ 1)."""
        return len(self.row_harmonic)

    @property
    def n_coef(self) -> int:
        return self.n_rows * self.n_dof

    def cos_row(self, h: int) -> int:
        """Row of the cosine (or constant, h = 0) coefficient of harmonic h."""
        if h not in self.harmonics:
            raise ValueError(f"harmonic {h} is not in the harmonic set {self.harmonics}")
        return int(np.flatnonzero((self.row_harmonic == h) & ~self.row_is_sin)[0])

    def sin_row(self, h: int) -> int:
        if h == 0 or h not in self.harmonics:
            raise ValueError(f"harmonic {h} has no sine row in the harmonic set {self.harmonics}")
        return int(np.flatnonzero((self.row_harmonic == h) & self.row_is_sin)[0])

    def as_matrix(self, X):
        """Coefficient vector ``(n_coef,)`` to matrix ``(n_rows, n_dof)`` (rows: functions, columns: DOFs)."""
        return jnp.reshape(X, X.shape[:-1] + (self.n_rows, self.n_dof))

    def as_vector(self, Xmat):
        return jnp.reshape(Xmat, Xmat.shape[:-2] + (self.n_coef,))

    # -- time grid and AFT ------------------------------------------------------------------
    @cached_property
    def theta(self) -> np.ndarray:
        """Sample angles θ_k = 2πk/N, k = 0..N-1."""
        return 2.0 * np.pi * np.arange(self.n_time) / self.n_time

    def synthesis(self, theta) -> np.ndarray:
        """Matrix E(θ) with ``x(θ) = E(θ) @ X`` for arbitrary angles (numpy or jax)."""
        xp = jnp if not isinstance(theta, np.ndarray) else np
        theta = xp.asarray(theta)
        arg = theta[..., None] * self.row_harmonic
        return xp.where(self.row_is_sin, xp.sin(arg), xp.cos(arg))

    @cached_property
    def E(self) -> np.ndarray:
        """Inverse DFT ``(n_time, n_rows)``: time samples from coefficients."""
        return self.synthesis(self.theta)

    @cached_property
    def E_inv(self) -> np.ndarray:
        """Forward real DFT ``(n_rows, n_time)``: c_0 = mean, c_h, s_h = 2·mean(x·cos, x·sin)."""
        weight = np.where(self.row_harmonic == 0, 1.0, 2.0) / self.n_time
        return weight[:, None] * self.E.T

    @cached_property
    def D(self) -> np.ndarray:
        """d/dθ on the rows: (c_h, s_h) -> (h·s_h, -h·c_h). Time derivative is ω·D."""
        D = np.zeros((self.n_rows, self.n_rows))
        for h in self.harmonics:
            if h == 0:
                continue
            c, s = self.cos_row(h), self.sin_row(h)
            D[c, s] = h
            D[s, c] = -h
        return D

    def to_time(self, Xmat):
        """Coefficient matrix ``(n_rows, n)`` to samples ``(n_time, n)``."""
        return self.E @ Xmat

    def to_freq(self, x):
        """Samples ``(n_time, n)`` to coefficient matrix ``(n_rows, n)`` (exact for h < N/2)."""
        return self.E_inv @ x

    def forcing(self, h: int, cos_amp, sin_amp):
        """Coefficient matrix of ``cos_amp·cos(hθ) + sin_amp·sin(hθ)`` (n-vectors)."""
        F = jnp.zeros((self.n_rows, self.n_dof), dtype=jnp.result_type(cos_amp, sin_amp, float))
        F = F.at[self.cos_row(h)].set(cos_amp)
        if h > 0:
            F = F.at[self.sin_row(h)].set(sin_amp)
        return F

    def harmonic_amplitude(self, X, dof: int, h: int):
        """sqrt(c_h² + s_h²) of one DOF (|c_0| for h = 0); X may carry leading batch axes."""
        Xm = self.as_matrix(X)
        c = Xm[..., self.cos_row(h), dof]
        if h == 0:
            return jnp.abs(c)
        s = Xm[..., self.sin_row(h), dof]
        return jnp.sqrt(c * c + s * s)


def max_abs(basis: HarmonicBasis, coeffs, *, n_fine: int | None = None, newton_steps: int = 4):
    """max_θ |x(θ)| of the trig polynomial ``coeffs`` (n_rows,), or of each of a stack (..., n_rows): fine
    sampling, then Newton on x'(θ) = 0. NumPy arrays are computed in NumPy (nothing compiled), others in JAX.

    Accurate to round-off for smooth maxima (the sampled maximum alone would err by ~A(π/N)²/2).
    """
    xp = np if isinstance(coeffs, np.ndarray) else jnp
    coeffs = xp.asarray(coeffs)
    n_fine = n_fine or max(64, 16 * basis.h_max)
    theta = xp.linspace(0.0, 2 * np.pi, n_fine, endpoint=False)
    x = xp.einsum("tr,...r->...t", basis.synthesis(theta), coeffs)
    th = theta[xp.argmax(xp.abs(x), axis=-1)]
    D = xp.asarray(basis.D)
    d1 = xp.einsum("ij,...j->...i", D, coeffs)
    d2 = xp.einsum("ij,...j->...i", D, d1)
    value = lambda e, c: xp.einsum("...r,...r->...", e, c)  # noqa: E731
    for _ in range(newton_steps):
        e = basis.synthesis(th)
        den = value(e, d2)
        th = th - xp.clip(value(e, d1) / xp.where(xp.abs(den) > 0, den, 1.0), -np.pi / n_fine, np.pi / n_fine)
    return xp.maximum(xp.abs(value(basis.synthesis(th), coeffs)), xp.max(xp.abs(x), axis=-1))


def embed(basis: HarmonicBasis, target: HarmonicBasis, X):
    """Coefficients X on ``basis`` placed on the rows of ``target`` (a superset of its harmonics, same DOFs);
    the other rows are zero."""
    if basis == target:
        return X
    rows = []
    for h in basis.harmonics:
        rows.append(target.cos_row(h))
        if h > 0:
            rows.append(target.sin_row(h))
    Xm = basis.as_matrix(X)
    out = jnp.zeros((target.n_rows, target.n_dof), dtype=Xm.dtype).at[np.array(rows)].set(Xm)
    return target.as_vector(out)
