r"""Chapter 8 studies: the Griffin damper with varying normal load (FRF families, peak-vs-β curves).

All FRFs are pseudo-arclength continuations (:func:`hbjax.frf`), traced as batches
(one compiled call per family).

Amplitudes are in units of Q1/k: ``measure="h1"`` is the first-harmonic amplitude
:math:`\sqrt{c_1^2 + s_1^2}` of the mass (the thesis's :math:`\tilde v = |v_1^*|/v_{QSTC}`, from a
single-harmonic HB), ``measure="max"`` is :math:`\max_t |v(t)|`.
"""

from __future__ import annotations

import csv
import os
import time
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..._continuation._branch import Branch
from ..._continuation._entry import frf
from ..._results import RESULTS
from ..._solve import solve
from ...models.griffin import griffin
from ...studies.peak import local_maxima, peak

__all__ = ["frf_family", "peak_of", "peak_curve", "fig83_family", "FamilyResult", "THESIS_FIG83_BETAS"]

THESIS_FIG83_BETAS = (0.2, 0.6, 1.5, 2.5, 4.0)


def frf_family(models, omega=(0.2, 2.5), harmonics=5, *, max_points=None, ds_max=None, warn=True, batch=None):
    """FRFs of a list of models sharing one structure, as one batched continuation (:func:`hbjax.frf`)
    from the converged solutions at ``omega[0]`` (:func:`hbjax.solve`), so every point of the branch,
    the first included, is a continuation step.

    ``batch``: pad the batch to this size (repeats of the last model) so that families of
    different sizes reuse one compiled program. Returns a list of :class:`hbjax.Branch`.
    """
    models = list(models)
    n_real = len(models)
    if batch is not None and batch > n_real:
        models = models + [models[-1]] * (batch - n_real)
    a, b = float(omega[0]), float(omega[1])
    starts = [solve(m, a, harmonics) for m in models]
    return frf(models, omega=(a, b), harmonics=harmonics, start=starts, ds_max=ds_max, max_points=max_points,
               warn=warn)[:n_real]


def peak_of(branch: Branch, measure: str = "h1", dof: int = 0) -> tuple[float, float]:
    """(ω, amplitude) of the highest peak of a branch, exact: :func:`hbjax.studies.peak` seeded at the
    branch's local maxima (Newton on the extended system ``R = 0, dA/ds = 0``, no continuation).

    ``measure``: ``"h1"`` (first-harmonic amplitude) or ``"max"`` (max_t |v|). The highest branch point is
    returned instead where the largest value lies at an end of the branch (no interior maximum: that end
    is the maximum over the traced range), and, with a warning, where the extended-system Newton does not
    converge (a residual that is not smooth in X, e.g. the AFT friction element).
    """
    amp = np.asarray(branch.harmonic_amplitude(dof, 1) if measure == "h1" else branch.amplitude(dof))
    k = int(np.argmax(amp))
    if local_maxima(amp).size == 0:
        return float(branch.omega[k]), float(amp[k])
    pk = peak(branch.problem.model, omega=(float(np.min(branch.omega)), float(np.max(branch.omega))),
              harmonics=branch.basis.harmonics, n_time=branch.basis.n_time, dof=dof, measure=measure,
              branch=branch, locate=False, warn=False)
    if not bool(pk.converged):
        warnings.warn(f"peak_of: the exact peak did not converge ({RESULTS(int(pk.status)).message}); "
                      f"returning the highest branch point, omega = {branch.omega[k]:.6g}", RuntimeWarning,
                      stacklevel=2)
        return float(branch.omega[k]), float(amp[k])
    return float(pk.omega), float(pk.amplitude)


@dataclass
class FamilyResult:
    """A family of FRFs: the parameter values, the branches, the peaks, the wall time."""

    values: np.ndarray
    branches: list
    peaks: np.ndarray       # (n, 2): omega, amplitude
    seconds: float
    ok: bool


def family(param, values, *, omega=(0.2, 2.5), harmonics=5, measure="h1", max_points=None, batch=None, **fixed):
    """FRFs of ``hb.models.griffin(**fixed, param=value)`` for each value (vmapped batches of ``batch``)."""
    models = [griffin(**{**fixed, param: float(v)}) for v in values]
    t0 = time.perf_counter()
    if batch is None:
        branches = frf_family(models, omega, harmonics, max_points=max_points)
    else:
        branches = []
        for i in range(0, len(models), batch):
            branches += frf_family(models[i:i + batch], omega, harmonics, max_points=max_points, batch=batch)
    seconds = time.perf_counter() - t0
    peaks = np.array([peak_of(b, measure) for b in branches])
    return FamilyResult(np.asarray(values, dtype=float), branches, peaks, seconds, all(b.ok for b in branches))


def peak_curve(betas, *, eta=0.0, delta=0.0, kd_over_k=1.5, zeta=0.1, harmonics=5, omega=(0.2, 2.6),
               measure="h1", max_points=None, batch=None):
    """Peak amplitude of the FRF against β (thesis Fig 8.7): vmapped batches over β. The upper
    frequency bound is raised to 1.6·√(1 + k_d/k) so that the stuck resonance is inside."""
    omega = (omega[0], max(omega[1], 1.6 * np.sqrt(1 + kd_over_k)))
    return family("beta", betas, omega=omega, harmonics=harmonics, measure=measure, max_points=max_points,
                  batch=batch, eta=eta, delta=delta, kd_over_k=kd_over_k, zeta=zeta)


def fig83_family(out=None, *, betas=THESIS_FIG83_BETAS, harmonics=5, omega=(0.2, 2.5), kd_over_k=1.5, eta=0.9,
                 delta=np.pi / 2, zeta=0.1, plot=True, batch=None):
    """Thesis Fig 8.3: FRFs for k_d/k = 1.5, η = 0.9, δ = 90°, ζ = 0.1, β = 0.2 … 4; writes
    ``out/griffin_fig83.csv`` (columns beta, omega, h1, max) and ``out/griffin_fig83.png``.
    Returns the :class:`FamilyResult`."""
    res = family("beta", betas, omega=omega, harmonics=harmonics, kd_over_k=kd_over_k, eta=eta, delta=delta,
                 zeta=zeta, batch=batch)
    if out is not None:
        d = Path(out)
        d.mkdir(parents=True, exist_ok=True)
        with open(d / "griffin_fig83.csv", "w", newline="") as fh:
            wr = csv.writer(fh)
            wr.writerow(["beta", "omega", "h1", "max"])
            for beta, br in zip(res.values, res.branches):
                for w, a1, am in zip(br.omega, br.harmonic_amplitude(0, 1), br.amplitude(0)):
                    wr.writerow([f"{beta:.6g}", f"{w:.8g}", f"{a1:.8g}", f"{am:.8g}"])
        if plot:
            from ... import plot as hbplot

            fig = hbplot.family(res.branches, res.values, r"$\beta = fN_0/Q_1$ (–)", measure="h1",
                                xlabel=r"$\Omega_f = \omega/\sqrt{k/m}$ (–)", ylabel=r"$\tilde v = |v_1|k/Q_1$ (–)",
                                title=f"Griffin damper, k_d/k = {kd_over_k:g}, η = {eta:g}, δ = {np.degrees(delta):.0f}°, "
                                      f"ζ = {zeta:g}, H = {harmonics}")
            fig.savefig(d / "griffin_fig83.png", dpi=130, bbox_inches="tight")
    return res


def out_dir() -> Path:
    d = Path(os.environ.get("HBJAX_NOTEBOOK_OUT", "out/notebooks"))
    d.mkdir(parents=True, exist_ok=True)
    return d


def small() -> bool:
    return bool(os.environ.get("HBJAX_SMALL"))


