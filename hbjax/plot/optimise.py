"""Optimiser figures: the history of a :func:`hbjax.studies.optimise` run (objective and gradient norm)."""

from __future__ import annotations

import numpy as np

from ._style import finish, new_axes


def convergence(history: dict, *, measure: str = "peak", ax=None, title: str | None = None):
    """Two panels: the objective per iteration, and the gradient norm (log scale, scaled variables).

    ``history``: the ``OptimiseResult.history`` dict (``iteration``, ``value``, ``grad_norm``). ``ax``: a
    pair of Axes. Returns the figure."""
    fig, axes = new_axes(ax, figsize=(9, 3.4), ncols=2)
    it = np.asarray(history["iteration"])
    axes[0].plot(it, history["value"], "o-", ms=4)
    finish(axes[0], "iteration (–)", f"{measure} (units of x)", title)
    axes[1].semilogy(it, np.maximum(np.asarray(history["grad_norm"], float), 1e-16), "o-", ms=4)
    finish(axes[1], "iteration (–)", "|gradient| (scaled variables)")
    if ax is None:
        fig.tight_layout()
    return fig
