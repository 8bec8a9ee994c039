r"""Chapter 7 figures: the stops-per-cycle map of the Coulomb oscillator over (β, Ω) (thesis Fig 7.5)."""

from __future__ import annotations

import numpy as np

from ._style import new_axes


def stops_map(beta, omega, stops, *, status=None, messages=None, neutral=None, ax=None, title: str | None = None,
              cmap: str = "gray"):
    r"""Stops per cycle on the grid ``stops[i, j]`` at (``beta[i]``, ``omega[j]``): one grey level per
    integer count, with its colour bar. Returns the figure.

    ``status`` (same shape, 0 = steady state found) masks the points without a steady state and marks them by
    red crosses, one legend entry per code with its reason from ``messages`` (an array of texts like ``status``,
    e.g. ``StopsMap.message``); ``neutral`` (boolean, same
    shape) marks neutral orbits (a Floquet multiplier 1, not isolated) by blue circles.
    """
    fig, ax = new_axes(ax, figsize=(5.5, 4.5))
    stops = np.asarray(stops)
    bad = np.zeros(stops.shape, bool) if status is None else np.asarray(status) != 0
    shown = np.ma.masked_array(stops, bad)
    top = max(int(shown.max()) if shown.count() else 0, 1)
    mesh = ax.pcolormesh(omega, beta, shown, shading="nearest", cmap=cmap, vmin=-0.5, vmax=top + 0.5)
    fig.colorbar(mesh, ax=ax, label="stops per cycle (–)")
    W, B = np.meshgrid(omega, beta)
    marked = False
    if status is not None:
        status = np.asarray(status)
        for code in np.unique(status[bad]):
            sel = status == code
            text = str(np.asarray(messages)[sel][0]) if messages is not None else f"status {int(code)}"
            ax.plot(W[sel], B[sel], "rx", ms=5, label=f"{int(sel.sum())}: {text[:40]}")
            marked = True
    if neutral is not None and np.any(neutral):
        neutral = np.asarray(neutral, bool)
        ax.plot(W[neutral], B[neutral], "o", mfc="none", mec="tab:blue", ms=4,
                label=f"{int(neutral.sum())}: neutral orbit (multiplier 1)")
        marked = True
    if marked:
        ax.legend(fontsize=6, loc="lower left")
    ax.set_xlabel(r"frequency ratio $\Omega = \omega/\omega_n$ (–)")
    ax.set_ylabel(r"friction ratio $\beta = fN_0/Q_1$ (–)")
    if title:
        ax.set_title(title, fontsize=9)
    return fig
