r"""Damper design by nonlinear modes: differentiable objectives on the modal damping, for optax.

A nonlinear mode (:func:`hbjax.nonlinear_mode`) gives the damping ratio D(a) of a friction-damped structure
at every vibration level a, so a damper can be designed without any forced response:

- :class:`ModalDamping`: the (soft) minimum of D over design levels :math:`a_1..a_m`,
  :math:`\min_i D(a_i) ≈ -τ\log\sum_i e^{-D(a_i)/τ}` (τ → 0: the minimum; one level: D there) — to be
  *maximised* (``loss`` is its negative);
- :class:`SynthesisedPeakLoss`: the peak of the forced response synthesised from the mode
  (:func:`hbjax.synthesised_peak`, single nonlinear mode theory) — to be minimised.

Both are functions of a dict of named model parameters (``build(**params) -> Model``), differentiable by the
implicit function theorem (:func:`hbjax.nonlinear_mode_at`, :func:`hbjax.synthesised_peak`), and keep a warm
start: ``value_and_grad(params)`` solves from the last converged points and stores the new ones, so an optax
loop costs a few Newton iterations per step. Parameters may be optimised in log (``log=("beta",)``).

Why the two optima differ (thesis Fig 8.7, ``notebooks/nonlinear_modes.ipynb``): at the forced peak of a
friction damper the input balances the dissipation, :math:`|F| = a\,ξ(a)\,ω(a) = 2D(a)\,ω(a)^2 a`
(one mode, light viscous damping), so the smallest peak maximises the *dissipation per cycle* ξω ∝ W/a² at the
peak level, while the modal design maximises D = ξ/(2ω). More slip (smaller β) lowers ω, which raises D at a
given dissipation: the modal optimum has the smaller β (and it is for a chosen level, while the forced peak
moves with β).
"""

from __future__ import annotations

from typing import Callable, Sequence

import jax
import jax.numpy as jnp
import numpy as np

from .._modes import ModeBranch, nonlinear_mode, nonlinear_mode_at
from .._mode_frf import synthesised_peak
from ..model import Model

__all__ = ["ModalDamping", "SynthesisedPeakLoss", "soft_min"]


def soft_min(v, tau):
    """``-τ log Σ exp(-v_i/τ)``: ≤ min v, within τ·log(len v) of it, smooth."""
    v = jnp.asarray(v)
    return -tau * jax.scipy.special.logsumexp(-v / tau)


class _Objective:
    def __init__(self, build: Callable[..., Model], params0: dict, log: Sequence[str]):
        if not callable(build):
            raise ValueError("build: expected a function (**params) -> hb.Model")
        if not isinstance(params0, dict) or not params0:
            raise ValueError("params0: expected a non-empty dict of parameter values")
        unknown = set(log) - set(params0)
        if unknown:
            raise ValueError(f"log: {sorted(unknown)} are not among the parameters {sorted(params0)}")
        for k in log:
            if not params0[k] > 0:
                raise ValueError(f"params0[{k!r}]: a log-parametrised parameter must be > 0, got {params0[k]}")
        self.build, self.names, self.log = build, tuple(params0), tuple(log)
        self.evaluations = 0

    def to_vector(self, params: dict):
        """The optimiser's variable u (log of the log-parametrised parameters)."""
        return jnp.stack([jnp.log(params[k]) if k in self.log else jnp.asarray(params[k], dtype=float)
                          for k in self.names])

    def to_params(self, u) -> dict:
        return {k: (jnp.exp(u[i]) if k in self.log else u[i]) for i, k in enumerate(self.names)}

    def value_and_grad(self, u):
        """``(value, gradient)`` at the variable ``u`` (:meth:`to_vector`), warm-started; updates the warm start."""
        (v, aux), g = jax.value_and_grad(self._value, has_aux=True)(jnp.asarray(u, dtype=float))
        self._store(aux)
        self.evaluations += 1
        return v, g

    def __call__(self, u):
        v, aux = self._value(jnp.asarray(u, dtype=float))
        return v


class ModalDamping(_Objective):
    """``loss(u) = -soft_min_τ(m(a_i))``: maximise the smallest modal damping measure over ``amplitudes``;
    ``measure="ratio"``: m = D (default), ``"dissipation"``: m = Dω² (= W/(2πa²) for a one-harmonic mode: the
    energy dissipated per cycle over 2π a², which the forced peak depends on, see the module notes).

    ``build(**params)``: the model; ``params0``: the start (its mode, traced by :func:`hbjax.nonlinear_mode`
    over the amplitudes, seeds the points); ``tau``: temperature of the soft minimum (default 1e-3; ignored for
    one level); ``mode``, ``harmonics`` as in :func:`hbjax.nonlinear_mode`; ``log``: names optimised in log.
    ``D(u)`` returns the measures themselves (and the points).
    """

    def __init__(self, build, params0: dict, amplitudes, *, harmonics=1, mode: int = 1, tau: float = 1e-3,
                 measure: str = "ratio", log: Sequence[str] = ()):
        super().__init__(build, params0, log)
        if measure not in ("ratio", "dissipation"):
            raise ValueError(f"measure: expected 'ratio' or 'dissipation', got {measure!r}")
        self.measure = measure
        a = np.atleast_1d(np.asarray(amplitudes, dtype=float))
        if a.ndim != 1 or not np.all(np.isfinite(a)) or np.any(a <= 0):
            raise ValueError(f"amplitudes: expected modal amplitudes > 0, got {amplitudes!r}")
        if not (np.isfinite(tau) and tau > 0):
            raise ValueError(f"tau: must be a number > 0, got {tau!r}")
        self.amplitudes, self.tau = a, float(tau)
        span = (0.9 * a.min(), 1.1 * a.max())
        self.branch: ModeBranch = nonlinear_mode(build(**params0), mode=mode, amplitude=span, harmonics=harmonics,
                                                 throw=True)
        self._guesses = [self._point_guess(x) for x in a]

    def _point_guess(self, amplitude):
        row = self.branch.interpolate(amplitude)
        p = self.branch.point(0)
        N = self.branch.basis.n_coef
        a = 10.0 ** row[-1]
        return p.replace(X=jnp.asarray(a * row[:N]), omega=jnp.asarray(row[N]), xi=jnp.asarray(row[N + 1]),
                         amplitude=jnp.asarray(a))

    def D(self, u):
        model = self.build(**self.to_params(u))
        pts = [nonlinear_mode_at(model, float(a), guess=g, warn=False) for a, g in zip(self.amplitudes, self._guesses)]
        w = 1.0 if self.measure == "ratio" else None
        return jnp.stack([p.modal_damping * (p.omega**2 if w is None else w) for p in pts]), pts

    def _value(self, u):
        D, pts = self.D(u)
        v = -D[0] if D.shape[0] == 1 else -soft_min(D, self.tau)
        return v, [jax.lax.stop_gradient(p) for p in pts]

    def _store(self, pts):
        for i, p in enumerate(pts):
            if int(p.status) == 0:
                self._guesses[i] = p


class SynthesisedPeakLoss(_Objective):
    """``loss(u)`` = the peak modal amplitude of the forced response synthesised from the mode
    (:func:`hbjax.synthesised_peak`); the mode of ``build(**params0)`` over ``amplitude`` seeds it."""

    def __init__(self, build, params0: dict, amplitude=(1e-2, 1e2), *, harmonics=1, mode: int = 1,
                 log: Sequence[str] = ()):
        super().__init__(build, params0, log)
        model = build(**params0)
        self.branch = nonlinear_mode(model, mode=mode, amplitude=amplitude, harmonics=harmonics, throw=True)
        self._guess = synthesised_peak(model, guess=self.branch)

    def peak(self, u):
        return synthesised_peak(self.build(**self.to_params(u)), guess=self._guess, warn=False)

    def _value(self, u):
        pk = self.peak(u)
        return pk.modal_amplitude, jax.lax.stop_gradient(pk)

    def _store(self, pk):
        if int(pk.status) == 0:
            self._guess = pk
