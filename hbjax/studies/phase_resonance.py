r"""Phase resonance of a forced response: the frequency and damping ratio of the mode it excites, from a forced branch.

**Criterion.** A forced branch (force :math:`f_c\cos\Omega t + f_s\sin\Omega t`) is at *phase resonance* of the drive
DOF k where k's fundamental lags the force by 90°: with the force direction's phase ψ (:math:`f_{c,k} + i f_{s,k} =
|f_k| e^{i\psi}`), :math:`g(\Omega) = \cos\psi\, c_{1,k} + \sin\psi\, s_{1,k} = 0` (for a cosine force: :math:`c_{1,k}
= 0`). This is the phase-locked-loop criterion of phase resonance testing (M. Scheel, S. Peter, R. I. Leine, M. Krack,
*A phase resonance approach for modal testing of structures with nonlinear dissipation*, J. Sound Vib. 435 (2018)
56–73): where the force compensates exactly the dissipation of a nonlinear mode (EPMC, :mod:`hbjax._modes._epmc`),
the response is that mode and the criterion holds; a single-point force does so approximately, the closer the
lighter the damping and the better separated the mode.

**Estimates** at the located point (Ω, X): the frequency ω = Ω, the modal amplitude
:math:`a = \sqrt{\hat X_1^H M\hat X_1}` (:math:`\hat X_h = c_h - i s_h`, as :func:`hbjax.nonlinear_mode`'s), and the
damping ratio from the **energy balance**: the force's work per period :math:`W = \pi(f_c^Ts_1 - f_s^Tc_1)` equals the
dissipation of an EPMC mode, :math:`\pi\xi\omega\sum_h h^2\hat X_h^HM\hat X_h` with ξ = 2Dω, so

.. math::  D = \frac{W}{2\pi\,\Omega^2\sum_h h^2\,\hat X_h^H M \hat X_h} .

**Location.** Sign changes of g along the branch's points bracket the roots; each is refined by regula falsi with
the Illinois rule (Dowell & Jarratt 1972), every evaluation one compiled :func:`hbjax.solve` at Ω (condensed where
the branch was) from the bracket's interpolated coefficients. Python drives these few whole compiled calls (the
design's rule); the continuation's own event locator (:mod:`hbjax._bracket`) runs inside the compiled loop instead.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .._solve import solve

__all__ = ["phase_resonance", "PhaseResonance"]


class PhaseResonance(NamedTuple):
    """One phase resonance: ``omega`` (rad/s), ``amplitude`` (modal amplitude a), ``damping`` (D, energy balance),
    ``work`` (W per period), ``X`` (coefficients), ``index`` (the branch point before it), ``residual`` (|g|)."""

    omega: float
    amplitude: float
    damping: float
    work: float
    X: np.ndarray
    index: int
    residual: float


def _quantities(basis, M, fc, fs, X, Om):
    Xm = np.asarray(basis.as_matrix(np.asarray(X)))
    c1, s1 = Xm[basis.cos_row(1)], Xm[basis.sin_row(1)]
    a = float(np.sqrt(c1 @ M @ c1 + s1 @ M @ s1))
    h2 = basis.row_harmonic.astype(float) ** 2
    quad = float(np.einsum("r,ri,ij,rj->", h2, Xm, M, Xm))
    work = float(np.pi * (fc @ s1 - fs @ c1))
    return a, work / (2.0 * np.pi * Om**2 * quad), work


def phase_resonance(branch, dof: int, *, xtol: float = 1e-10, max_iter: int = 40, condense="auto"):
    """Every phase resonance of the drive DOF ``dof`` along the forced ``branch`` (module notes), as a list of
    :class:`PhaseResonance` in branch order. ``xtol``: relative tolerance on Ω; ``condense`` as in :func:`hbjax.solve`
    (the branch's model and harmonics are used)."""
    model, basis = branch.problem.model, branch.basis
    if model.autonomous:
        raise ValueError("branch: phase resonance needs a forced branch (hb.frf), got an autonomous one")
    n = model.n_dof
    if not isinstance(dof, (int, np.integer)) or isinstance(dof, bool) or not 0 <= dof < n:
        raise ValueError(f"dof: must be an integer in [0, {n - 1}], got {dof!r}")
    fc, fs = np.asarray(model.force, dtype=float), np.asarray(model.force_sin, dtype=float)
    if fc[dof] == 0 and fs[dof] == 0:
        raise ValueError(f"dof: the drive DOF must carry the force, but the force on DOF {dof} is zero")
    psi = np.arctan2(fs[dof], fc[dof])
    M = np.asarray(model.M)
    X, Om = np.asarray(branch.X), np.asarray(branch.omega)
    Xm = np.asarray(basis.as_matrix(X))
    g = np.cos(psi) * Xm[:, basis.cos_row(1), dof] + np.sin(psi) * Xm[:, basis.sin_row(1), dof]
    harmonics, gscale = basis.harmonics, float(np.max(np.abs(g)))

    def at(om, guess):
        sol = solve(model, float(om), harmonics, guess=guess, n_time=basis.n_time, condense=condense, warn=False)
        Y = np.asarray(sol.X)
        Ym = np.asarray(basis.as_matrix(Y))
        return np.cos(psi) * Ym[basis.cos_row(1), dof] + np.sin(psi) * Ym[basis.sin_row(1), dof], Y

    out = []
    for i in np.nonzero(np.sign(g[:-1]) * np.sign(g[1:]) < 0)[0]:
        (x0, f0, X0), (x1, f1, X1) = (Om[i], g[i], X[i]), (Om[i + 1], g[i + 1], X[i + 1])
        side, x, fx, Xx = 0, x0, f0, X0
        for _ in range(max_iter):
            t = f0 / (f0 - f1)
            x = x0 + t * (x1 - x0)
            fx, Xx = at(x, (1 - t) * X0 + t * X1)
            if fx * f0 > 0:
                (x0, f0, X0) = (x, fx, Xx)
                f1 = f1 / 2 if side == -1 else f1
                side = -1
            else:
                (x1, f1, X1) = (x, fx, Xx)
                f0 = f0 / 2 if side == 1 else f0
                side = 1
            if abs(x1 - x0) <= xtol * abs(x) or abs(fx) <= 1e-13 * gscale:
                break
        a, D, W = _quantities(basis, M, fc, fs, Xx, x)
        out.append(PhaseResonance(float(x), a, D, W, Xx, int(i), float(abs(fx))))
    return out
