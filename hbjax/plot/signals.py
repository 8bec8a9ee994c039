"""Signals over time: time histories and closed loops (damper force against displacement, the
hysteresis whose area is the energy dissipated per cycle; or velocity against displacement, the phase plane)."""

from __future__ import annotations

import numpy as np

from ._style import finish, legend, new_axes


def time_history(t, y, *, ax=None, labels=None, styles=None, xlabel: str = "time t (s)",
                 ylabel: str = "displacement x (units of x)", title: str | None = None, lw: float = 1.0):
    """``y(t)``: one curve, or one per column of a 2-D ``y`` (or a list of ``(t, y)`` pairs with ``t=None``).
    ``styles``: one format string per curve. Returns the figure."""
    fig, ax = new_axes(ax, figsize=(6.4, 3.4))
    pairs = _pairs(t, y)
    for k, (tk, yk) in enumerate(pairs):
        fmt = "-" if styles is None else styles[k]
        ax.plot(tk, yk, fmt, lw=lw, label=None if labels is None else labels[k])
    finish(ax, xlabel, ylabel, title)
    if labels is not None:
        legend(ax)
    return fig


def hysteresis(x, force, *, ax=None, labels=None, styles=None, xlabel: str = "displacement x (units of x)",
               ylabel: str = "force T (units of force)", title: str | None = None, lw: float = 1.2):
    """Closed loops ``force(x)`` over a period (one, or one per column / per ``(x, force)`` pair with
    ``x=None``), with the direction of travel arrowed. Returns the figure."""
    fig, ax = new_axes(ax, figsize=(4.8, 4.2))
    for k, (xk, fk) in enumerate(_pairs(x, force)):
        fmt = "-" if styles is None else styles[k]
        (line,) = ax.plot(xk, fk, fmt, lw=lw, label=None if labels is None else labels[k])
        if len(xk) > 8:
            i = len(xk) // 8
            ax.annotate("", xy=(xk[i + 1], fk[i + 1]), xytext=(xk[i], fk[i]),
                        arrowprops=dict(arrowstyle="->", color=line.get_color()))
    finish(ax, xlabel, ylabel, title)
    if labels is not None:
        legend(ax)
    return fig


def _pairs(a, b):
    if a is None:
        return [(np.asarray(p), np.asarray(q)) for p, q in b]
    a, b = np.asarray(a), np.asarray(b)
    if b.ndim == 1:
        return [(a, b)]
    cols = b.T if b.shape[0] == a.shape[-1] else b
    xs = a.T if a.ndim == 2 and a.shape[0] == cols.shape[1] else a
    if xs.ndim == 1:
        return [(xs, c) for c in cols]
    return list(zip(xs, cols))
