"""The one plotting style of :mod:`hbjax.plot`: figure creation, stability line styles, event markers,
legends and parameter colour scales. Every drawing module of the package uses these helpers.

matplotlib is imported on first use only (``import hbjax`` does not pull it in). Figures are made through
``pyplot`` when a session already imported it (a notebook or an interactive shell: the figure is shown
inline), otherwise as a bare :class:`matplotlib.figure.Figure` on the Agg canvas (scripts and the CLI:
no GUI, no global figure list to leak into, a shorter import).
"""

from __future__ import annotations

import sys

import numpy as np

#: event kind -> (marker, colour, legend label)
EVENTS = {
    "fold": ("o", "black", "fold"),
    "branch_point": ("s", "tab:red", "branch point"),
    "neimark_sacker": ("D", "tab:purple", "Neimark–Sacker"),
    "period_doubling": ("^", "tab:orange", "period doubling"),
}
UNSTABLE_STYLE = "--"
STABLE_STYLE = "-"


def new_axes(ax=None, *, figsize=(6.4, 4.2), nrows: int = 1, ncols: int = 1, **subplot_kw):
    """``(figure, axes)``: the given ``ax`` (a single Axes or an array of them) and its figure, or new ones."""
    if ax is not None:
        first = np.ravel(np.asarray(ax, dtype=object))[0]
        return first.figure, ax
    if "matplotlib.pyplot" in sys.modules:
        import matplotlib.pyplot as plt

        fig, axes = plt.subplots(nrows, ncols, figsize=figsize, squeeze=True, **subplot_kw)
        return fig, axes
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize)
    FigureCanvasAgg(fig)
    axes = fig.subplots(nrows, ncols, squeeze=True, **subplot_kw)
    return fig, axes


def stability_runs(stable, n: int):
    """Runs ``(start, stop, is_stable)`` of equal stability, each overlapping the next by one point so
    the drawn line is continuous; one run with ``is_stable=None`` when stability is unknown."""
    if stable is None:
        return [(0, n, None)]
    stable = np.asarray(stable, dtype=bool)
    runs, start = [], 0
    for i in range(1, n + 1):
        if i == n or stable[i] != stable[start]:
            runs.append((start, min(i + 1, n), bool(stable[start])))
            start = i
    return runs


def curve(ax, x, y, stable=None, *, color=None, label=None, lw: float = 1.6, alpha: float = 1.0):
    """Draw ``y(x)``: stable runs solid, unstable runs dashed (same colour); returns the colour used."""
    x, y = np.asarray(x), np.asarray(y)
    for j, (a, b, st) in enumerate(stability_runs(stable, len(x))):
        (line,) = ax.plot(x[a:b], y[a:b], ls=UNSTABLE_STYLE if st is False else STABLE_STYLE, color=color, lw=lw,
                          alpha=alpha, label=label if j == 0 else None)
        color = line.get_color()
    return color


def mark_events(ax, points) -> None:
    """``points``: iterable of ``(kind, x, y)``; each kind gets its marker and one legend entry."""
    for kind, x, y in points:
        marker, colour, label = EVENTS.get(kind, ("x", "black", kind.replace("_", " ")))
        ax.plot([x], [y], marker, color=colour, mfc="none", ms=7, mew=1.4, ls="none", label=label)


def legend(ax, *, stability: bool = False, **kw) -> None:
    """One entry per label (events repeat); with ``stability`` add 'stable' / 'unstable' line keys."""
    from matplotlib.lines import Line2D

    handles, labels = ax.get_legend_handles_labels()
    uniq = dict(zip(labels, handles))
    if stability:
        uniq.setdefault("stable", Line2D([], [], color="0.3", ls=STABLE_STYLE))
        uniq.setdefault("unstable", Line2D([], [], color="0.3", ls=UNSTABLE_STYLE))
    if uniq:
        ax.legend(list(uniq.values()), list(uniq.keys()), fontsize=8, **kw)


def colour_scale(values, *, cmap: str = "viridis", log: bool | None = None):
    """``(colours, mappable)`` for a family coloured by its parameter: one RGBA per value, and the
    ScalarMappable for the colour bar (logarithmic when the values span more than a decade, unless told)."""
    import matplotlib as mpl

    v = np.asarray(values, dtype=float)
    if log is None:
        log = bool(np.all(v > 0) and v.max() > 10 * v.min())
    lo, hi = (float(v.min()), float(v.max())) if v.size else (0.0, 1.0)
    if hi == lo:
        lo, hi = lo - 0.5, hi + 0.5
    norm = mpl.colors.LogNorm(lo, hi) if log else mpl.colors.Normalize(lo, hi)
    mappable = mpl.cm.ScalarMappable(norm=norm, cmap=mpl.colormaps[cmap])
    return mappable.to_rgba(v), mappable


def finish(ax, xlabel: str | None, ylabel: str | None, title: str | None = None) -> None:
    if xlabel is not None:
        ax.set_xlabel(xlabel)
    if ylabel is not None:
        ax.set_ylabel(ylabel)
    if title:
        ax.set_title(title, fontsize=9)
    ax.grid(alpha=0.3)
