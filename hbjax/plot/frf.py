"""Response curves: FRFs and one-parameter bifurcation diagrams of :class:`hbjax.Branch` objects, and
families of them coloured by their parameter (thesis Figs 8.3-8.6), and peak curves (Fig 8.7)."""

from __future__ import annotations

import numpy as np

from .._continuation._branch import amplitudes
from ._style import colour_scale, curve, finish, legend, mark_events, new_axes

#: default axis labels; models are dimensionless unless stated, so the unit is that of the model's variables
OMEGA_LABEL = "excitation frequency ω (rad/s)"


def measure_label(measure, dof: int) -> str:
    if callable(measure):
        return getattr(measure, "__name__", "value")
    if measure == "h1":
        return f"first-harmonic amplitude |x$_{{{dof}}}$,₁| (units of x)"
    return f"max$_t$ |x$_{{{dof}}}$(t)| (units of x)"


def branch_measure(branch, dof: int = 0, measure="amplitude") -> np.ndarray:
    """The plotted value at every point: ``"amplitude"`` = max_t |x_dof(t)|, ``"h1"`` = √(c₁² + s₁²), or
    a callable ``measure(basis, X)`` of the coefficient rows ``X`` (k, n_coef), e.g. an energy."""
    _check_measure(measure)
    if callable(measure):
        return np.asarray(measure(branch.basis, np.asarray(branch.X)))
    return branch.amplitude(dof) if measure == "amplitude" else branch.harmonic_amplitude(dof, 1)


def event_measure(branch, events, dof: int = 0, measure="amplitude") -> np.ndarray:
    """The same measure at located events (their own solutions ``e.X``, not the nearest branch point)."""
    _check_measure(measure)
    if not events:
        return np.zeros(0)
    X = np.array([np.asarray(e.X) for e in events])
    if callable(measure):
        return np.asarray(measure(branch.basis, X))
    if measure == "amplitude":
        if len(X) <= branch.n_points:  # padded to the branch's rows: its compiled max_t|x| program is reused
            rows = np.concatenate([X, np.asarray(branch.X)[len(X):]])
            return amplitudes(branch.basis, rows, dof)[: len(X)]
        return amplitudes(branch.basis, X, dof)
    return np.array([float(np.asarray(branch.basis.harmonic_amplitude(x, dof, 1))) for x in X])


def _check_measure(measure):
    if not callable(measure) and measure not in ("amplitude", "h1"):
        raise ValueError(f"measure: expected 'amplitude', 'h1' or a callable (basis, X) -> values, got {measure!r}")


def frf(branch, dof: int = 0, *, measure: str = "amplitude", x: str = "omega", ax=None, labels=None, colors=None,
        events: bool = True, xlabel: str | None = None, ylabel: str | None = None, title: str | None = None):
    """Amplitude of DOF ``dof`` along one branch or a list of them, against ω (``x="omega"``) or the
    continuation parameter (``x="param"``: a bifurcation diagram).

    Stable parts solid, unstable parts dashed (once :func:`hbjax.stability` filled ``branch.stable``);
    located events (folds, branch points, Neimark-Sacker, period doubling) marked and named in the
    legend. ``measure``: ``"amplitude"`` (max_t |x|), ``"h1"`` (first-harmonic amplitude) or a callable
    ``(basis, X) -> values`` (then give ``ylabel``). Returns the figure.
    """
    if x not in ("omega", "param"):
        raise ValueError(f"x: expected 'omega' or 'param', got {x!r}")
    branches = list(branch) if isinstance(branch, (list, tuple)) else [branch]
    fig, ax = new_axes(ax)
    any_stability = False
    for k, b in enumerate(branches):
        xs = b.omega if x == "omega" else b.param
        color = None if colors is None else colors[k]
        curve(ax, xs, branch_measure(b, dof, measure), b.stable, color=color,
              label=None if labels is None else labels[k])
        any_stability |= b.stable is not None and not np.all(b.stable)
        if events and b.events:
            ys = event_measure(b, list(b.events), dof, measure)
            mark_events(ax, [(e.kind, e.omega if x == "omega" else e.param, y) for e, y in zip(b.events, ys)])
    default_x = OMEGA_LABEL if x == "omega" else f"{branches[0].param_name} (model units)"
    finish(ax, xlabel or default_x, ylabel or measure_label(measure, dof), title)
    legend(ax, stability=any_stability)
    return fig


def family(branches, values, name: str, *, dof: int = 0, measure: str = "h1", x: str = "omega", ax=None,
           cmap: str = "viridis", log: bool | None = None, highlight: int | None = None, events: bool = True,
           xlabel: str | None = None, ylabel: str | None = None, title: str | None = None):
    """A family of branches, one per parameter value, coloured by ``values`` with a colour bar named
    ``name`` (e.g. the β family of thesis Fig 8.3). ``highlight``: index of a member drawn thicker on top
    (the others faded), as the interactive explorer does. Returns the figure."""
    values = np.asarray(values, dtype=float)
    if len(branches) != len(values):
        raise ValueError(f"values: {len(values)} values for {len(branches)} branches")
    fig, ax = new_axes(ax)
    colours, mappable = colour_scale(values, cmap=cmap, log=log)
    faded = highlight is not None
    for k, b in enumerate(branches):
        top = k == highlight
        xs = b.omega if x == "omega" else b.param
        curve(ax, xs, branch_measure(b, dof, measure), b.stable, color=colours[k], lw=2.6 if top else 1.4,
              alpha=1.0 if (top or not faded) else 0.35)
        if events and b.events and (top or not faded):
            ys = event_measure(b, list(b.events), dof, measure)
            mark_events(ax, [(e.kind, e.omega if x == "omega" else e.param, y) for e, y in zip(b.events, ys)])
    cbar = fig.colorbar(mappable, ax=ax, label=name)
    if len(values) <= 12:  # the members' own values as ticks (a log scale would print 2×10⁻¹)
        cbar.minorticks_off()
        cbar.set_ticks(np.unique(values), labels=[f"{v:g}" for v in np.unique(values)])
    default_x = OMEGA_LABEL if x == "omega" else f"{branches[0].param_name} (model units)"
    finish(ax, xlabel or default_x, ylabel or measure_label(measure, dof), title)
    legend(ax, stability=any(b.stable is not None and not np.all(b.stable) for b in branches))
    return fig


def curves(x, series: dict, *, ax=None, markers=None, logx: bool = False, logy: bool = False, reference=None,
           xlabel: str | None = None, ylabel: str | None = None, title: str | None = None):
    """Named curves over one abscissa (e.g. peak amplitude against β for several loadings, Fig 8.7).

    ``series``: ``{label: y}``; ``markers``: one format string per series; ``reference``: ``(label, y)``
    drawn as a thin dotted black line. Returns the figure."""
    fig, ax = new_axes(ax)
    for k, (label, y) in enumerate(series.items()):
        fmt = "o-" if markers is None else markers[k]
        ax.plot(x, y, fmt, ms=4, label=label)
    if reference is not None:
        ax.axhline(reference[1], color="k", lw=0.8, ls=":", label=reference[0])
    if logx:
        ax.set_xscale("log")
    if logy:
        ax.set_yscale("log")
    finish(ax, xlabel, ylabel, title)
    legend(ax)
    return fig
