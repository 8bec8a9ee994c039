r"""Chapter 7 figures: the stops-per-cycle map of the Coulomb oscillator over (β, Ω) (thesis Fig 7.5)."""

from __future__ import annotations

import numpy as np

from ._style import new_axes


def stops_map(beta, omega, stops, *, ax=None, title: str | None = None, cmap: str = "gray"):
    r"""Stops per cycle on the grid ``stops[i, j]`` at (``beta[i]``, ``omega[j]``): one grey level per
    integer count, with its colour bar. Returns the figure."""
    fig, ax = new_axes(ax, figsize=(5.5, 4.5))
    stops = np.asarray(stops)
    levels = np.arange(-0.5, max(int(stops.max()), 1) + 1.5, 1.0)
    mesh = ax.pcolormesh(omega, beta, stops, shading="nearest", cmap=cmap, vmin=levels[0], vmax=levels[-1])
    fig.colorbar(mesh, ax=ax, label="stops per cycle (–)")
    ax.set_xlabel(r"frequency ratio $\Omega = \omega/\omega_n$ (–)")
    ax.set_ylabel(r"friction ratio $\beta = fN_0/Q_1$ (–)")
    if title:
        ax.set_title(title, fontsize=9)
    return fig
