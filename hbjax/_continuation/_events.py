r"""Events along a branch as objects: one test function each, located by one mechanism.

An event is a root of a scalar *test function* ``φ`` evaluated at points of a branch. Each test
function is returned as ``(sign, log|φ|)`` so that determinants and products of multipliers never
over- or underflow; locating a root uses ``sign·exp(log|φ| − ref)``, which is linear in the
distance to a simple root (regula falsi needs that; a power ``|φ|^{1/m}`` would make it crawl).

- :class:`Fold`: ``φ = t_λ``, the parameter component of the unit tangent (a limit point in λ);
- :class:`BranchPoint`: ``φ = det [J_y; (W t)ᵀ]`` (J_y the ``nz × (nz+1)`` Jacobian of R in
  ``[z, λ]``), which changes sign where a second branch crosses (Keller 1977; Allgower & Georg,
  *Introduction to Numerical Continuation Methods*, 2003, §8);
- :class:`PeriodDoubling`: ``φ = Π_i (1 + μ_i)`` over the Floquet multipliers (a real μ through −1);
- :class:`NeimarkSacker`: ``φ = Π_{i<j} (μ_i μ_j − 1)`` (the bialternate-product test: a complex pair
  through |μ| = 1, Kuznetsov, *Elements of Applied Bifurcation Theory*, 3rd ed. 2004, §10.2); it also
  vanishes at *neutral saddles* (real μ_i μ_j = 1), which :meth:`NeimarkSacker.check` discards;
- :class:`AmplitudePeak`: ``φ = ∇A(X)·t_X``, the derivative of an amplitude measure along the branch,
  from + to − at a local maximum of the response;
- :class:`HarmonicContent`: ``φ = ρ_h − ρ*`` with ``ρ_h = X̂_hᴴ M X̂_h / Σ_k X̂_kᴴ M X̂_k`` the share of
  harmonic h in the mass-weighted motion: where an internal resonance hands the motion to another mode at h
  times the frequency (the 1:3 tongue of a nonlinear mode: ρ_3 rises from ~0 to ~1 and back), or with
  ``level=None`` ``φ = ∇ρ_h·t``, from + to − where ρ_h peaks along the branch;
- :class:`InternalResonance`: ``φ = (kω − ω_j)/ω_j``, where k times the branch's frequency meets a given
  frequency ω_j (another mode's linear eigenfrequency, :func:`hbjax.linear_modes`): the k:1 internal resonance
  condition of a lightly nonlinear system, where the other mode's frequency stays near its linear value.

Events whose test needs no Floquet multipliers (``needs_floquet = False``) are evaluated at every
point inside the compiled continuation loop and located there, between the two points where the
sign changed, by the bracketing solver of :mod:`hbjax._bracket` on the corrected points of the
step's secant. Those that need multipliers are located the same way after :func:`hbjax.stability`
(:func:`hbjax.locate_events`). A new kind of event is a new subclass with a ``value`` method.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import jax
import jax.numpy as jnp
import numpy as np

from .._pytree import Pytree

__all__ = ["PointInfo", "AbstractEvent", "Fold", "BranchPoint", "PeriodDoubling", "NeimarkSacker",
           "AmplitudePeak", "HarmonicContent", "InternalResonance", "DEFAULT_EVENTS"]


class PointInfo(Pytree):
    """What a test function may use at one point: ``y`` = [z, λ]; ``tangent`` (unit in the continuation's
    scaled norm, oriented along the branch); ``bp_sign``/``bp_log`` of the bordered determinant;
    ``multipliers`` (Floquet; None inside the continuation loop)."""

    _data = ("y", "tangent", "bp_sign", "bp_log", "multipliers")


def _sign_log(x):
    x = jnp.asarray(x, dtype=float)
    return jnp.sign(x), jnp.log(jnp.maximum(jnp.abs(x), 1e-300))


def _log_product(factors):
    """(sign, log|·|) of the real part of a product of complex factors closed under conjugation."""
    p = jnp.prod(factors / jnp.maximum(jnp.abs(factors), 1e-300))
    return jnp.sign(jnp.real(p)), jnp.sum(jnp.log(jnp.maximum(jnp.abs(factors), 1e-300)))


@dataclass(frozen=True)
class AbstractEvent:
    """Base of the event kinds. ``kind``: the label of the located :class:`hbjax.Event`;
    ``direction``: +1 locates only sign changes from − to + along the branch, −1 only + to −, 0 both."""

    kind: ClassVar[str] = "event"
    needs_floquet: ClassVar[bool] = False
    direction: ClassVar[int] = 0

    def value(self, problem, info: PointInfo):
        """``(sign, log|φ|)`` of the test function at one point (pure JAX)."""
        raise NotImplementedError

    def check(self, info: PointInfo) -> tuple[bool, dict]:
        """After locating (host side, NumPy values): ``(keep, extra data)``."""
        return True, {}


@dataclass(frozen=True)
class Fold(AbstractEvent):
    kind: ClassVar[str] = "fold"

    def value(self, problem, info):
        return _sign_log(info.tangent[-1])


@dataclass(frozen=True)
class BranchPoint(AbstractEvent):
    kind: ClassVar[str] = "branch_point"

    def value(self, problem, info):
        return info.bp_sign, info.bp_log


@dataclass(frozen=True)
class PeriodDoubling(AbstractEvent):
    kind: ClassVar[str] = "period_doubling"
    needs_floquet: ClassVar[bool] = True

    def value(self, problem, info):
        return _log_product(1.0 + info.multipliers)

    def n_factors(self, n_multipliers: int) -> int:
        return n_multipliers

    def check(self, info):
        return True, {"converged": bool(np.min(np.abs(np.asarray(info.multipliers) + 1)) <= 1e-3)}


@dataclass(frozen=True)
class NeimarkSacker(AbstractEvent):
    kind: ClassVar[str] = "neimark_sacker"
    needs_floquet: ClassVar[bool] = True

    def value(self, problem, info):
        mu = info.multipliers
        iu, ju = np.triu_indices(mu.shape[0], 1)
        if len(iu) == 0:
            return jnp.asarray(1.0), jnp.asarray(0.0)
        return _log_product(mu[iu] * mu[ju] - 1.0)

    def n_factors(self, n_multipliers: int) -> int:
        return max(n_multipliers * (n_multipliers - 1) // 2, 1)

    def check(self, info):
        """Keep a complex pair on the unit circle (its angle arg μ is the torus frequency ratio × 2π);
        a real pair with μ_a μ_b = 1 is a neutral saddle, not a bifurcation."""
        m = np.asarray(info.multipliers)
        _, a = min((abs(m[i] * m[j] - 1), i) for i in range(len(m)) for j in range(i + 1, len(m)))
        if abs(m[a].imag) < 1e-8 * max(1.0, abs(m[a])) or abs(abs(m[a]) - 1) > 1e-3:
            return False, {}
        return True, {"angle": float(abs(np.angle(m[a])))}


@dataclass(frozen=True)
class AmplitudePeak(AbstractEvent):
    """A local maximum along the branch of the first-harmonic amplitude (``measure="h1"``) or of the
    largest displacement max_t |x| (``"max"``) of DOF ``dof``."""

    dof: int = 0
    measure: str = "max"
    kind: ClassVar[str] = "peak"
    direction: ClassVar[int] = -1

    def value(self, problem, info):
        from ..fourier import max_abs

        basis = problem.basis
        if self.measure == "h1":
            A = lambda X: basis.harmonic_amplitude(X, self.dof, 1)  # noqa: E731
        else:
            A = lambda X: max_abs(basis, basis.as_matrix(X)[:, self.dof])  # noqa: E731
        X = problem.X_of(info.y)
        g = jax.grad(A)(X)
        return _sign_log(jnp.dot(g, problem.X_of(info.tangent)))


@dataclass(frozen=True)
class HarmonicContent(AbstractEvent):
    """Where the share ``ρ_h`` of harmonic ``harmonic`` in the motion crosses ``level`` (either way), or, with
    ``level=None``, where it peaks along the branch (module notes): an **internal resonance** located on a
    branch (a nonlinear mode's h:1 tongue, a superharmonic resonance of an FRF). ``ρ_h = X̂_hᴴ M X̂_h /
    Σ_k X̂_kᴴ M X̂_k`` over the basis' harmonics (k = 0 the mean, X̂_k = c_k − i s_k; NLvib's modal mass per
    harmonic, Krack & Gross 2019, §4.5), in [0, 1]; it does not depend on the phase or on the amplitude's scale.
    The located :class:`hbjax.Event`'s kind: ``"harmonic_content"`` (a level) or ``"harmonic_peak"``."""

    harmonic: int = 3
    level: float | None = 0.5

    def __post_init__(self):
        if not (isinstance(self.harmonic, (int, np.integer)) and self.harmonic >= 0):
            raise ValueError(f"harmonic: must be an integer >= 0 (a harmonic of the basis), got {self.harmonic!r}")
        if self.level is not None and not (np.isfinite(self.level) and 0.0 < self.level < 1.0):
            raise ValueError(f"level: the share of harmonic {self.harmonic} must lie in (0, 1), or None for its "
                             f"peak, got {self.level!r}")

    def content(self, problem, X):
        """ρ_h of the coefficients ``X`` (pure JAX)."""
        basis = problem.basis
        if self.harmonic not in basis.harmonics:
            raise ValueError(f"harmonic: {self.harmonic} is not in the branch's harmonic set {basis.harmonics}")
        Xm = basis.as_matrix(X)
        per_row = jnp.einsum("ri,ij,rj->r", Xm, problem.model.M, Xm)
        mine = jnp.asarray(np.asarray(basis.row_harmonic) == self.harmonic, dtype=float)
        return jnp.dot(mine, per_row) / jnp.maximum(jnp.sum(per_row), 1e-300)

    def value(self, problem, info):
        # ρ_h does not change with the scale of X, so the unknowns' coefficient block serves for every problem
        # (X of a forced response, the normalised shape Ψ = X/a of a nonlinear mode) and so does its tangent
        n = problem.basis.n_coef
        X = info.y[:n]
        if self.level is not None:
            return _sign_log(self.content(problem, X) - self.level)
        g = jax.grad(lambda x: self.content(problem, x))(X)
        return _sign_log(jnp.dot(g, info.tangent[:n]))

    @property
    def direction(self) -> int:          # a peak: ∇ρ·t from + to −; a level: both ways
        return 0 if self.level is not None else -1

    @property
    def kind(self) -> str:
        return "harmonic_content" if self.level is not None else "harmonic_peak"


@dataclass(frozen=True)
class InternalResonance(AbstractEvent):
    """Where ``ratio`` times the branch's frequency ω crosses ``frequency`` ω_j (rad/s; either way): the k:1
    internal resonance condition ``k ω = ω_j`` with another mode (module notes; ω_j e.g.
    ``hb.linear_modes(model)[0][j - 1]``, the linear eigenfrequency of mode j). The test is
    ``φ = (k ω − ω_j)/ω_j``, linear in ω, so the located point has ``k ω = ω_j`` to the bracket's tolerance. Where
    the other mode stiffens with the motion (a strongly nonlinear tongue), the interaction lies elsewhere:
    :class:`HarmonicContent` locates it by the motion itself. The located :class:`hbjax.Event`'s kind:
    ``"internal_resonance"``."""

    ratio: int = 3
    frequency: float = 1.0
    kind: ClassVar[str] = "internal_resonance"

    def __post_init__(self):
        if not (isinstance(self.ratio, (int, np.integer)) and not isinstance(self.ratio, bool) and self.ratio >= 1):
            raise ValueError(f"ratio: must be an integer >= 1 (k of the k:1 resonance k·ω = frequency), "
                             f"got {self.ratio!r}")
        f = self.frequency
        if not (isinstance(f, (int, float, np.floating)) and np.isfinite(f) and f > 0):
            raise ValueError(f"frequency: must be a finite frequency > 0 in rad/s (another mode's), got {f!r}")

    def value(self, problem, info):
        return _sign_log((self.ratio * problem.omega_of(info.y) - self.frequency) / self.frequency)


DEFAULT_EVENTS = (Fold(), BranchPoint())
