r"""Robust design of a mistuned bladed disk: the damper parameters that minimise the worst blade's peak across a
fixed sample of mistuned disks (``hb.studies.mistuned_design``).

**Objective.** For S samples :math:`\delta^{(s)}\in\mathbb{R}^N` of per-blade deviations (a parameter of the mistuned
full model, e.g. ``"mistuning_stiffness"`` of :func:`hbjax.models.bladed_disk`) and design parameters p (e.g. the
damper mass, i.e. the normal load :math:`m_D r\Omega_0^2`),

.. math::  F(p) = \max_{s}\ \max_{j}\ \max_{\omega\in[\omega_a,\omega_b]} |\hat x_{j,\mathrm{tip}}(\omega; p, \delta^{(s)})|,

the worst blade's first-harmonic peak across the sample, minimised by :func:`hbjax.studies.optimise` (its min–max
machinery: smooth max, L-BFGS, KKT polish of the epigraph problem; exact gradients through the peaks by the
envelope theorem, i.e. the implicit function theorem on the peak's extended system).

**Every blade by rotation.** The optimiser tracks the peak of one DOF. A mistuned disk rotated by k sectors,
:math:`\delta'_i = \delta_{i+k}`, forced by the same engine order, responds as the original one shifted in time:
blade i of the rotated disk is blade i + k of the original, whose force :math:`f(\theta + (i+k)\varphi)` differs from
:math:`f(\theta + i\varphi)` by the time shift kφ/ω only (a time-invariant system). So blade k's peak of sample s is
blade 0's peak of the rotated sample, and the scenarios of the optimiser are the rotated samples
(``robust={"samples": {key: rows}}``, all one model structure, vmapped) with ``dof`` = blade 0's tip.

**Candidates and verification.** Tracking all S·N blades costs S·N peak solves per evaluation; the worst blade of a
sample is one of a few. The scenarios are the (sample, blade) pairs whose peak at the start is within the factor
``candidates`` of the largest one (one batch of full-assembly continuations, :func:`hbjax.frf`, blade peaks by
:func:`hbjax._cyclic.mistuning.branch_peak`). At the optimum the same batch gives every blade's peak of every
sample; a blade above the objective that was not tracked joins the scenarios and the optimisation restarts from
there (at most ``rounds`` times), so the result is the worst over all blades, not only the tracked ones.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._continuation import frf
from .._cyclic.mistuning import branch_peak
from .optimise import OptimiseResult, optimise

__all__ = ["mistuned_design", "MistunedDesign", "blade_peaks", "rotated_samples"]


@dataclass
class MistunedDesign:
    """``result`` (the :class:`hbjax.studies.optimise.OptimiseResult` of the last round: ``params``, ``value`` = the
    worst tracked peak, ``converged``), ``pairs`` (the tracked (sample, blade) pairs, (m, 2)), ``peaks`` (S, N) every
    blade's peak of every sample at the optimum (continuations, parabola-refined), ``worst`` (their max),
    ``start_peaks`` (S, N) at the start, ``rounds`` (optimisations run)."""

    result: OptimiseResult
    pairs: np.ndarray
    peaks: np.ndarray
    start_peaks: np.ndarray
    rounds: int

    @property
    def params(self) -> dict:
        return self.result.params

    @property
    def value(self) -> float:
        return self.result.value

    @property
    def worst(self) -> float:
        return float(np.max(self.peaks))


def rotated_samples(deviations, pairs) -> np.ndarray:
    """Rows ``δ'`` with ``δ'_i = δ^{(s)}_{i+k}`` for each (s, k) of ``pairs``: blade k of sample s as blade 0."""
    d = np.asarray(deviations, dtype=float)
    return np.stack([np.roll(d[s], -k) for s, k in np.asarray(pairs, dtype=int)])


def blade_peaks(model, deviations, params: dict, omega, harmonics, key: str, **frf_kwargs) -> np.ndarray:
    """(S, N): every blade tip's first-harmonic peak over ``omega`` of each sample (one batch of continuations of
    the full models ``model.with_params(key=δ_s, **params)``)."""
    d = np.asarray(deviations, dtype=float)
    models = [model.with_params(**{key: row}, **params) for row in d]
    n, tip = model.n_sector_dofs, model.blade_tip
    out = np.zeros((d.shape[0], model.n_sectors))
    for s, br in enumerate(frf(models, omega, harmonics, **frf_kwargs)):
        if not br.ok:
            raise RuntimeError(f"mistuned_design: the continuation of sample {s} did not reach the end of the band "
                               f"(status {br.status}); widen omega or adjust the step")
        w = np.asarray(br.omega)
        for j in range(model.n_sectors):
            out[s, j] = branch_peak(w, br.harmonic_amplitude(dof=j * n + tip))[1]
    return out


def _check(model, deviations, key, candidates, rounds):
    from ..models.cyclic import CyclicModel

    if not isinstance(model, CyclicModel) or model.tuned or model.builder is None:
        raise ValueError("model: a mistuned cyclic model built with named parameters, e.g. "
                         "hb.models.bladed_disk(N, EO, mistuning=np.zeros(N)) (its deviations are parameters)")
    if model.blade_tip is None:
        raise ValueError("model: the cyclic model needs a blade_tip (the DOF whose peaks are minimised)")
    if key not in model.params or np.shape(model.params[key]) != (model.n_sectors,):
        raise ValueError(f"key: a per-blade parameter of the model of shape ({model.n_sectors},), got {key!r}")
    d = np.asarray(deviations, dtype=float)
    if d.ndim != 2 or d.shape[1] != model.n_sectors or d.shape[0] < 1 or not np.all(np.isfinite(d)):
        raise ValueError(f"deviations: finite (n_samples, N = {model.n_sectors}) per-blade values, got {d.shape}")
    if not 0.0 < float(candidates) <= 1.0:
        raise ValueError(f"candidates: a fraction in (0, 1] of the largest start peak, got {candidates!r}")
    if int(rounds) < 1:
        raise ValueError(f"rounds: at least 1, got {rounds!r}")
    return d


def mistuned_design(model, deviations, params=("damper_mass",), *, omega, harmonics=1, key: str = "mistuning_stiffness",
                    candidates: float = 0.9, rounds: int = 3, rtol: float = 1e-4, frf_options: dict | None = None,
                    **optimise_kwargs) -> MistunedDesign:
    """Minimise the worst blade's peak across the mistuned samples ``deviations`` (S, N) of parameter ``key`` over the
    design ``params`` (module notes).

    - ``model``: a mistuned cyclic model with named parameters (``hb.models.bladed_disk(N, EO, mistuning=...)``);
      the start values are its parameters (or ``x0=``).
    - ``omega = (ω_a, ω_b)``, ``harmonics``: the band and the HB harmonics (peaks of the first harmonic of the tips).
    - ``candidates``: the (sample, blade) pairs tracked are those whose start peak is ≥ ``candidates`` × the largest;
      ``rounds``: at most this many optimisations, each adding the blades found above the objective by more than
      ``rtol`` (relative) at the previous optimum; ``frf_options``: keywords of the verifying continuations.
    - other keywords go to :func:`hbjax.studies.optimise` (``bounds``, ``x0``, ``max_steps``, ...).
    """
    d = _check(model, deviations, key, candidates, rounds)
    optimise_kwargs.setdefault("n_peaks", 1)      # the largest peak of each tracked blade (verified below)
    frf_options = dict(frf_options or {})
    names = tuple(params)
    start = {k: float(v) for k, v in (optimise_kwargs.get("x0") or {}).items()}
    peaks0 = blade_peaks(model, d, start, omega, harmonics, key, **frf_options)
    pairs = np.argwhere(peaks0 >= candidates * peaks0.max())
    peaks, res = peaks0, None
    n_rounds = 0
    for _ in range(int(rounds)):
        n_rounds += 1
        res = optimise(model, names, robust={"samples": {key: rotated_samples(d, pairs)}, "kind": "worst"},
                       omega=omega, harmonics=harmonics, dof=model.blade_tip, measure="h1", **optimise_kwargs)
        peaks = blade_peaks(model, d, res.params, omega, harmonics, key, **frf_options)
        tracked = np.zeros(peaks.shape, bool)
        tracked[tuple(pairs.T)] = True
        above = peaks > res.value * (1.0 + rtol)      # untracked, or a tracked blade's other peak grown larger
        if not np.any(above):
            break
        pairs = np.concatenate([pairs, np.argwhere(above & ~tracked)])
        optimise_kwargs = {**optimise_kwargs, "x0": res.params}
    return MistunedDesign(result=res, pairs=pairs, peaks=peaks, start_peaks=peaks0, rounds=n_rounds)
