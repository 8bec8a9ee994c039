"""Matplotlib figures: FRFs and bifurcation diagrams (stable solid, unstable dashed, events marked).

matplotlib is imported lazily, with the non-interactive Agg backend when no display is set.
"""

from __future__ import annotations

import numpy as np

from ._branch import Branch, amplitudes

_EVENT_MARKERS = {"fold": ("o", "k"), "branch_point": ("s", "tab:red"), "neimark_sacker": ("D", "tab:purple"),
                  "period_doubling": ("^", "tab:orange")}


def _pyplot():
    import os

    import matplotlib

    if not os.environ.get("DISPLAY") and matplotlib.get_backend().lower() not in ("agg", "module://matplotlib_inline.backend_inline"):
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def stability_segments(stable: np.ndarray | None, n: int):
    """Runs ``(start, stop, is_stable)`` of equal stability (one run, stable=None, if unknown)."""
    if stable is None:
        return [(0, n, None)]
    runs, start = [], 0
    for i in range(1, n + 1):
        if i == n or stable[i] != stable[start]:
            runs.append((start, min(i + 1, n), bool(stable[start])))
            start = i
    return runs


def branch_curve(ax, x, y, stable, *, color=None, label=None, lw=1.6):
    """Draw y(x) with stable segments solid and unstable ones dashed; returns the colour used."""
    for j, (a, b, st) in enumerate(stability_segments(stable, len(x))):
        (line,) = ax.plot(x[a:b], y[a:b], ls="--" if st is False else "-", color=color, lw=lw,
                          label=label if j == 0 else None)
        color = line.get_color()
    return color


def frf(branch: Branch | list[Branch], dof: int = 0, *, measure: str = "amplitude", ax=None, labels=None,
        x: str = "omega"):
    """Amplitude of DOF ``dof`` against ω (or the continuation parameter with ``x="param"``).

    ``measure``: ``"amplitude"`` (max_t |x|) or ``"h1"`` (first-harmonic amplitude).
    """
    plt = _pyplot()
    branches = branch if isinstance(branch, (list, tuple)) else [branch]
    if ax is None:
        _, ax = plt.subplots(figsize=(6.4, 4.2))
    for k, b in enumerate(branches):
        amp = b.amplitude(dof) if measure == "amplitude" else b.harmonic_amplitude(dof, 1)
        xs = b.omega if x == "omega" else b.param
        color = branch_curve(ax, xs, amp, b.stable, label=None if labels is None else labels[k])
        for e in b.events:
            marker, mcolor = _EVENT_MARKERS.get(e.kind, ("x", "k"))
            sol_amp = _event_amplitude(b, e, dof, measure)
            ax.plot(e.omega if x == "omega" else e.param, sol_amp, marker, color=mcolor, mfc="none", ms=6)
        del color
    ax.set_xlabel("ω" if x == "omega" else branches[0].param_name)
    ax.set_ylabel(("max |x|" if measure == "amplitude" else "|x₁|") + f" (DOF {dof})")
    if labels is not None:
        ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    return ax.figure


def _event_amplitude(branch: Branch, event, dof: int, measure: str) -> float:
    if measure == "amplitude":
        return float(amplitudes(branch.basis, event.X, dof)[0])
    return float(np.asarray(branch.basis.harmonic_amplitude(np.asarray(event.X), dof, 1)))
