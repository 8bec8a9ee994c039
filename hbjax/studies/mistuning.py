r"""Mistuned bladed disks: per-blade peaks, the amplification factor against the tuned disk, the localisation
(``hb.studies.mistuned_peaks``).

Given a *tuned* cyclic model (:func:`hbjax.models.cyclic`, :func:`hbjax.models.bladed_disk`) and S samples of per-blade
relative deviations (S, N) of one parameter, each sample is the full N-sector assembly and its forced response gives,
per blade j, the peak :math:`a_j` of the blade tip's first-harmonic amplitude over the band; the amplification factor
:math:`A = \max_j a_j / a_{\mathrm{tuned}}` and the localisation :math:`L = N\sum a_j^4/(\sum a_j^2)^2`
(:mod:`hbjax._cyclic.mistuning`, where the equations and the two methods are). Whitehead's bound
:math:`(1+\sqrt N)/2` (Whitehead 1966) holds for the linear, lightly damped disk with one blade mode family.

Usage::

    disk = hb.models.bladed_disk(n_sectors=24, engine_order=3)
    dev = hb.studies.sample_deviations(sigma=0.02, n_samples=100, n_sectors=24, seed=0)
    lin = hb.studies.mistuned_peaks(disk, dev, np.linspace(0.7, 1.0, 301))                 # dampers stuck, linear
    nl = hb.studies.mistuned_peaks(disk, dev[:8], (0.8, 0.95), method="hb", harmonics=1)    # friction, full HB
    lin.amplification, lin.bound, nl.localisation

Reference: D.S. Whitehead, *Effect of mistuning on the vibration of turbo-machine blades induced by wakes*, J. Mech.
Eng. Sci. 8 (1966) 15–21; M.P. Castanier, C. Pierre, *Modeling and analysis of mistuned bladed disk vibration: status
and emerging directions*, J. Propulsion Power 22 (2006) 384–396 (the amplification factor, the localisation).
"""

from __future__ import annotations

import numpy as np

from .._continuation import frf
from .._cyclic.mistuning import (MistuningResult, branch_peak, check_deviations, linear_peaks, localisation,
                                 make_result, sample_deviations, whitehead_bound)
from .peak import peak

__all__ = ["mistuned_peaks", "hb_peaks", "MistuningResult", "whitehead_bound", "sample_deviations", "localisation"]

METHODS = ("linear", "hb")


def mistuned_peaks(model, deviations, omega, *, method: str = "linear", key: str = "stiffness", harmonics=1,
                   dampers: str = "stuck", **frf_options) -> MistuningResult:
    """Per-blade peaks, amplification factors and localisations of the tuned cyclic ``model`` mistuned by each row of
    ``deviations`` (S, N) of parameter ``key`` (``"stiffness"``, ``"slip_force"``, ``"contact_stiffness"``).

    - ``method="linear"``: ``omega`` an increasing grid (rad per unit time); the contacts by their stuck tangent
      (``dampers="stuck"``) or left out (``"free"``); the direct complex solve of the full assembly, vmapped over
      samples and frequencies, each peak refined by Newton on dA/dω = 0.
    - ``method="hb"``: ``omega = (ω_min, ω_max)``; the nonlinear full-assembly HB FRFs with ``harmonics`` (all samples
      one batch of :func:`hbjax.frf`, extra keywords passed on), each blade's peak the largest branch sample refined by
      a parabola (error O(Δω³): choose ``ds_max``); the tuned peak by ``hb.studies.peak`` on the travelling-wave sector.
    """
    if method not in METHODS:
        raise ValueError(f"method: one of {METHODS}, got {method!r}")
    if method == "linear":
        if frf_options:
            raise ValueError(f"method='linear' takes no continuation options, got {sorted(frf_options)}")
        return linear_peaks(model, deviations, omega, key=key, dampers=dampers)
    if dampers != "stuck":
        raise ValueError("dampers: only for method='linear'; the HB method keeps the contacts as they are "
                         "(build the model with damper=False for none)")
    return hb_peaks(model, deviations, omega, harmonics, key=key, **frf_options)


def hb_peaks(model, deviations, omega, harmonics=1, key: str = "stiffness", **frf_options) -> MistuningResult:
    """Per-blade first-harmonic peaks of the nonlinear full-assembly FRFs over ``omega = (a, b)`` (module notes,
    ``method="hb"``), all samples one batch of ``hb.frf``, each blade's peak by :func:`branch_peak`; the tuned peak
    located exactly on the travelling-wave sector (``hb.studies.peak``, measure "h1")."""
    d = check_deviations(model, deviations, key)
    n, N, tip = model.n_sector_dofs, model.n_sectors, model.blade_tip
    if tip is None:
        raise ValueError("model: the cyclic model needs a blade_tip to report blade peaks")
    models = [model.mistune(**{key: row}).full() for row in d]
    branches = frf(models, omega, harmonics, **frf_options)
    for br in branches:
        if not br.ok:
            raise RuntimeError(f"hb_peaks: a mistuned FRF did not reach the end of the band (status {br.status})")
    peaks, where = np.zeros((len(d), N)), np.zeros((len(d), N))
    for s, br in enumerate(branches):
        for j in range(N):
            where[s, j], peaks[s, j] = branch_peak(np.asarray(br.omega), br.harmonic_amplitude(dof=j * n + tip))
    tuned = peak(model, omega, harmonics, dof=tip, measure="h1", **frf_options)
    return make_result(peaks, where, float(tuned.amplitude), d, key, "hb")
