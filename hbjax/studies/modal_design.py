r"""Damper design by nonlinear modes: the modal objectives of :func:`hbjax.studies.optimise`.

A nonlinear mode (:func:`hbjax.nonlinear_mode`) gives the damping ratio D(a) of a friction-damped structure at
every vibration level a, so a damper can be designed without any forced response. Two objectives, passed as
``hb.studies.optimise(model, objective=...)`` (by name with ``amplitude=``, or as these objects):

- :class:`ModalDamping` (``objective="modal_damping"``): maximise the smallest modal damping measure over the
  design levels :math:`a_1..a_m`, :math:`\max_p \min_i m(a_i; p)` with :math:`m = D = ξ/(2ω)` (``"ratio"``) or
  :math:`m = Dω^2 = ξω/2` (``"dissipation"``: :math:`= W/(2π a^2)` for a one-harmonic mode, the energy
  dissipated per cycle over :math:`2πa^2`). The optimiser minimises the entries :math:`v_i = -m(a_i)`: their
  maximum through the smooth maximum :math:`τ\log\sum_i e^{v_i/τ}`, i.e. the *soft minimum*
  :math:`-τ\log\sum_i e^{-m_i/τ}` of the measures (τ → 0 stage by stage), then exactly by the epigraph KKT
  polish (equal damping at the active levels), as for several FRF peaks.
- :class:`SynthesisedPeakLoss` (``objective="synthesised_peak"``): minimise the peak modal amplitude of the
  forced response synthesised from the mode (:func:`hbjax.synthesised_peak`, single nonlinear mode theory).

Each entry is the value :math:`q(y(p))` of a root :math:`R(y, p) = 0` of a square system: the EPMC equations
(:class:`hbjax.NonlinearMode`) at the fixed level :math:`\log_{10} a_i` with :math:`y = [Ψ, ω, ξ]`, or the
synthesised-peak system (:func:`hbjax._modes._synthesis.synthesised_peak_residual`) with :math:`y = [Ψ, ω, ξ, \log_{10} a, Ω]`.
Its exact gradient and Hessian (:func:`hbjax.studies.design.root_derivatives`) feed the optimistix L-BFGS, the
preconditioning and the KKT Newton. Each point is solved by Newton from the last converged one (warm start);
the seeds come from a continuation of the mode (:func:`hbjax.nonlinear_mode`), counted in
``frf_evaluations``.

Why the two optima differ (thesis Fig 8.7, ``notebooks/nonlinear_modes.ipynb``): at the forced peak of a
friction damper the input balances the dissipation, :math:`|F| = a\,ξ(a)\,ω(a) = 2D(a)\,ω(a)^2 a`
(one mode, light viscous damping), so the smallest peak maximises the *dissipation per cycle* ξω ∝ W/a² at the
peak level, while the modal design maximises D = ξ/(2ω). More slip (smaller β) lowers ω, which raises D at a
given dissipation: the modal optimum has the smaller β (and it is for a chosen level, while the forced peak
moves with β).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import jax
import jax.numpy as jnp
import numpy as np

from .._modes._epmc import NonlinearMode, nonlinear_mode
from .._modes._synthesis import modal_forcing, synthesised_peak, synthesised_peak_residual
from .._newton import Newton, newton
from .._pytree import Pytree
from .._solve import correct
from ..fourier import HarmonicBasis
from ..model import Model

__all__ = ["ModalDamping", "SynthesisedPeakLoss", "ModeSeed", "ModePoints", "MODAL_OBJECTIVES"]


class ModeSeed(Pytree):
    """Warm start of the modal entries: ``y`` (k, n1) the last converged points, ``phi``, ``phase`` the phase
    convention of the mode (:class:`hbjax.NonlinearMode`, fixed at the seeding continuation)."""

    _data = ("y", "phi", "phase")


class ModePoints(Pytree):
    """The solved entries: ``value`` (k,) the minimised entries v, ``omega`` (k,) the mode's frequency (or the
    forcing frequency at the synthesised peak), ``y`` (k, n1) the points, ``status`` (k,) :class:`hbjax.RESULTS`."""

    _data = ("value", "omega", "y", "status")


def _check_mode(mode) -> int:
    if not isinstance(mode, (int, np.integer)) or isinstance(mode, bool) or mode < 1:
        raise ValueError(f"mode: must be an integer >= 1 (1 = lowest linear frequency), got {mode!r}")
    return int(mode)


def _seed_mode(model: Model, basis: HarmonicBasis, mode: int, span, kwargs):
    return nonlinear_mode(model, mode=mode, amplitude=span, harmonics=basis.harmonics, n_time=basis.n_time,
                          throw=True, **kwargs)


@dataclass(frozen=True)
class ModalDamping:
    """Maximise ``min_i m(a_i)`` over the modal amplitudes ``amplitudes`` (module notes); ``measure``:
    ``"ratio"`` (m = D = ξ/(2ω), default) or ``"dissipation"`` (m = Dω² = ξω/2); ``mode``: 1 = lowest;
    ``span``: the amplitude range of the seeding continuation (default 0.9·min a .. 1.1·max a)."""

    amplitudes: tuple
    measure: str = "ratio"
    mode: int = 1
    span: tuple | None = None
    name: str = field(default="modal_damping", init=False)
    sign: float = field(default=-1.0, init=False)  # reported value = sign · (minimised value)

    def __post_init__(self):
        a = np.atleast_1d(np.asarray(self.amplitudes, dtype=float))
        if a.ndim != 1 or a.size == 0 or not np.all(np.isfinite(a)) or np.any(a <= 0):
            raise ValueError(f"amplitude: expected one or more modal amplitudes > 0, got {self.amplitudes!r}")
        if self.measure not in ("ratio", "dissipation"):
            raise ValueError(f"measure: expected 'ratio' or 'dissipation', got {self.measure!r}")
        _check_mode(self.mode)
        span = (0.9 * a.min(), 1.1 * a.max()) if self.span is None else tuple(float(s) for s in self.span)
        if len(span) != 2 or not (0 < span[0] <= a.min() and a.max() <= span[1]):
            raise ValueError(f"span: must be (lo, hi) with 0 < lo <= min(amplitudes) and max(amplitudes) <= hi, "
                             f"got {self.span!r}")
        object.__setattr__(self, "amplitudes", tuple(float(x) for x in a))
        object.__setattr__(self, "span", span)

    def seed(self, model: Model, basis: HarmonicBasis, kwargs) -> ModeSeed:
        branch = _seed_mode(model, basis, self.mode, self.span, kwargs)
        rows = np.stack([branch.interpolate(a)[:-1] for a in self.amplitudes])
        return ModeSeed(y=jnp.asarray(rows), phi=branch.problem.phi, phase=branch.problem.phase)

    def residual(self, model: Model, seed: ModeSeed, basis: HarmonicBasis, y, i):
        """EPMC equations at the level a_i, ``y = [Ψ, ω, ξ]``."""
        lam = jnp.log10(jnp.asarray(self.amplitudes))[i]
        return NonlinearMode(model, basis, seed.phi, seed.phase).residual(y, lam, y)

    def value(self, y, basis: HarmonicBasis):
        N = basis.n_coef
        omega, xi = y[N], y[N + 1]
        return -(xi / (2.0 * omega) if self.measure == "ratio" else 0.5 * xi * omega)

    def solve(self, model: Model, seed: ModeSeed, basis: HarmonicBasis, options: Newton) -> ModePoints:
        problem = NonlinearMode(model, basis, seed.phi, seed.phase)
        lams = jnp.log10(jnp.asarray(self.amplitudes))
        res = jax.vmap(lambda z0, lam: correct(problem, z0, lam, solver=options))(seed.y, lams)
        y = jax.lax.stop_gradient(res.y)
        return ModePoints(value=jax.vmap(lambda r: self.value(r, basis))(y), omega=y[:, basis.n_coef], y=y,
                          status=res.status)


@dataclass(frozen=True)
class SynthesisedPeakLoss:
    """Minimise the peak modal amplitude of the forced response synthesised from mode ``mode``
    (:func:`hbjax.synthesised_peak`); the mode over ``amplitude = (a_min, a_max)`` seeds it (the peak must lie
    inside)."""

    amplitude: tuple = (1e-2, 1e2)
    mode: int = 1
    name: str = field(default="synthesised_peak", init=False)
    sign: float = field(default=1.0, init=False)

    def __post_init__(self):
        a = tuple(np.asarray(self.amplitude, dtype=float).reshape(-1))
        if len(a) != 2 or not (np.all(np.isfinite(a)) and 0 < a[0] < a[1]):
            raise ValueError(f"amplitude: expected the mode's range (a_min, a_max) with 0 < a_min < a_max, "
                             f"got {self.amplitude!r}")
        _check_mode(self.mode)
        object.__setattr__(self, "amplitude", (float(a[0]), float(a[1])))

    def seed(self, model: Model, basis: HarmonicBasis, kwargs) -> ModeSeed:
        pk = synthesised_peak(model, guess=_seed_mode(model, basis, self.mode, self.amplitude, kwargs), throw=True)
        return ModeSeed(y=jnp.asarray(pk.y)[None], phi=pk.problem.phi, phase=pk.problem.phase)

    def residual(self, model: Model, seed: ModeSeed, basis: HarmonicBasis, y, i):
        """The synthesised-peak system, ``y = [Ψ, ω, ξ, log₁₀ a, Ω]``."""
        fc, fs = modal_forcing(model, None, None)
        return synthesised_peak_residual(y, (NonlinearMode(model, basis, seed.phi, seed.phase), fc, fs))

    def value(self, y, basis: HarmonicBasis):
        return 10.0 ** y[basis.n_coef + 2]

    def solve(self, model: Model, seed: ModeSeed, basis: HarmonicBasis, options: Newton) -> ModePoints:
        res = jax.vmap(lambda y0: newton(lambda v: self.residual(model, seed, basis, v, 0), y0, options))(
            jax.lax.stop_gradient(seed.y))
        y = jax.lax.stop_gradient(res.y)
        return ModePoints(value=jax.vmap(lambda r: self.value(r, basis))(y), omega=y[:, basis.n_coef + 3], y=y,
                          status=res.status)


#: objective names of :func:`hbjax.studies.optimise` answered by this module
MODAL_OBJECTIVES = {"modal_damping": ModalDamping, "synthesised_peak": SynthesisedPeakLoss}
