"""Stability figures: Floquet multipliers against the unit circle, and fold curves with their cusps.

FRFs and bifurcation diagrams with stable parts solid, unstable dashed and events marked are
:func:`hbjax.plot.frf` (it reads ``branch.stable`` and ``branch.events`` filled by :func:`hbjax.stability`).
"""

from __future__ import annotations

import numpy as np

from ._style import EVENTS, finish, legend, new_axes


def multipliers(branch, indices=None, *, ax=None, title: str | None = None):
    """Floquet multipliers μ of the points ``indices`` (default all) in the complex plane, with the unit
    circle |μ| = 1 (a multiplier outside it: unstable); the events' multipliers marked. Returns the figure."""
    if branch.multipliers is None:
        raise ValueError("multipliers: run hb.stability(branch) first")
    fig, ax = new_axes(ax, figsize=(4.5, 4.5))
    th = np.linspace(0, 2 * np.pi, 361)
    ax.plot(np.cos(th), np.sin(th), "k-", lw=0.8, label="|μ| = 1")
    mu = np.asarray(branch.multipliers)
    idx = np.arange(len(mu)) if indices is None else np.asarray(indices)
    pts = mu[idx].ravel()
    ax.plot(pts.real, pts.imag, ".", ms=3, color="tab:blue", label="points")
    for e in branch.events:
        m = e.data.get("multipliers")
        if m is None:
            continue
        marker, color, label = EVENTS.get(e.kind, ("x", "k", e.kind))
        ax.plot(np.real(m), np.imag(m), marker, color=color, ms=6, mfc="none", ls="none", label=label)
    ax.set_aspect("equal")
    finish(ax, "Re μ (–)", "Im μ (–)", title)
    legend(ax)
    return fig


def fold_curve(curve, *, ax=None, label: str | None = None, xlabel: str | None = None, ylabel: str | None = None,
               title: str | None = None):
    """A fold curve (:func:`hbjax.fold_curve`) in the (ω, parameter) plane, its cusps marked. Returns the figure."""
    fig, ax = new_axes(ax, figsize=(5, 4))
    ax.plot(curve.omega, curve.param, "-", label=label or "fold curve")
    for j, c in enumerate(curve.cusps):
        ax.plot([c["omega"]], [c["param"]], "k*", ms=9, label="cusp" if j == 0 else None)
    finish(ax, xlabel or "excitation frequency ω (rad/s)", ylabel or f"{curve.problem.param} (model units)", title)
    legend(ax)
    return fig
