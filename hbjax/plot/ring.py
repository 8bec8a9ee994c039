r"""Chapter 9 figures: the bifurcation diagram of an isola catalogue (:class:`hbjax.studies.isolas.Catalogue`:
:math:`\tilde U_{max}` against ξ1, thesis Fig 9.5) and vibration shapes along the ring (Figs 9.4, 9.6-9.12)."""

from __future__ import annotations

import numpy as np

from ._style import EVENTS, STABLE_STYLE, finish, legend, mark_events, new_axes

U_LABEL = r"$\tilde U_{max} = \frac{1}{2}\sum_i x_{max,i}^2$ (–)"
XI_LABEL = r"linear damping $\xi_1$ (–)"


def catalogue(cat, *, ax=None, branches=None, at: float | None = None, events: bool = True, color="tab:blue",
              xlabel: str | None = None, ylabel: str | None = None, title: str | None = None):
    """All (default: the symmetry-unique) branches of a catalogue: U_max against the continuation
    parameter, stable parts solid, unstable dashed and grey (unknown stability: grey solid), events
    marked at the branch point before them. ``at``: a parameter value marked by a vertical line (the
    slider's position, or the ξ1 of the seeds). Returns the figure."""
    fig, ax = new_axes(ax, figsize=(7, 5))
    branches = cat.unique if branches is None else branches
    for b in branches:
        if b.stable is None:
            ax.plot(b.param, b.U_max, color="0.6", lw=0.8)
            continue
        y_st = np.where(b.stable, b.U_max, np.nan)
        y_un = np.where(_widen(~np.asarray(b.stable, bool)), b.U_max, np.nan)
        ax.plot(b.param, y_un, "--", color="0.55", lw=0.9)
        ax.plot(b.param, y_st, STABLE_STYLE, color=color, lw=1.5)
        if events and b.events:
            mark_events(ax, [(e["kind"], b.param[e["index"]], b.U_max[e["index"]]) for e in b.events
                             if e["kind"] in EVENTS and 0 <= e["index"] < len(b.param)])
    if at is not None:
        ax.axvline(at, color="tab:red", lw=0.8, ls=":", label=f"{cat.param} = {at:.4g}")
    ax.plot([], [], "-", color=color, label="stable")
    ax.plot([], [], "--", color="0.55", label="unstable")
    finish(ax, xlabel or (XI_LABEL if cat.param == "xi1" else cat.param), ylabel or U_LABEL, title)
    legend(ax)
    return fig


def _widen(mask):
    """Unstable runs extended by one point each side, so the dashed line meets the solid one."""
    m = mask.copy()
    m[:-1] |= mask[1:]
    m[1:] |= mask[:-1]
    return m


def in_phase_shape(X, n: int) -> np.ndarray:
    """In-phase component of a one-harmonic ring state ``X = [a_1..a_n, b_1..b_n]``, rotated so the
    largest mass is real and scaled to max 1: the bar heights of Figs 9.6-9.12."""
    X = np.asarray(X)[: 2 * n].reshape(2, n)
    z = X[0] - 1j * X[1]
    k = int(np.argmax(np.abs(z)))
    z = z * np.exp(-1j * np.angle(z[k]))
    return z.real / max(np.abs(z).max(), 1e-300)


def shapes(values, *, ax=None, titles=None, labels=None, ncols: int | None = None, color=None,
           ylabel: str = "amplitude / max (–)", suptitle: str | None = None):
    """Bar charts of shapes along the ring, one panel per shape: ``values`` (k, n) for k shapes of n
    masses, or (k, s, n) for s series side by side in each panel (named by ``labels``). ``ncols``: panels
    per row (default all in one row). ``ax``: a sequence of k Axes. Returns the figure."""
    values = np.asarray(values, dtype=float)
    if values.ndim == 1:
        values = values[None]
    if values.ndim == 2:
        values = values[:, None, :]
    k, s, n = values.shape
    ncols = k if ncols is None else min(ncols, k)
    nrows = -(-k // ncols)
    fig, axes = new_axes(ax, figsize=(min(2.1 * ncols, 14), 2.1 * nrows + 0.3), nrows=nrows, ncols=ncols,
                         sharey=True)
    axes = np.atleast_1d(axes).ravel()
    width = 0.8 / s
    for j, (a, panel) in enumerate(zip(axes, values)):
        for q, v in enumerate(panel):
            a.bar(np.arange(1, n + 1) + (q - (s - 1) / 2) * width, v, width, color=color if s == 1 else f"C{q}",
                  label=None if labels is None or j else labels[q])
        a.set_xticks([1, n])
        if titles is not None:
            a.set_title(titles[j], fontsize=8)
    for a in axes[k:]:
        a.set_visible(False)
    for a in axes[::ncols]:
        a.set_ylabel(ylabel, fontsize=8)
    for a in axes[max(k - ncols, 0):k]:
        a.set_xlabel("mass (–)", fontsize=8)
    if labels is not None:
        axes[0].legend(fontsize=7)
    if suptitle:
        fig.suptitle(suptitle, fontsize=10)
    return fig


def stable_states_at(cat, value: float, tol: float | None = None):
    """The stable points of the catalogue's unique branches nearest to ``param = value`` (one per
    branch crossing, within ``tol``, default 1 % of the parameter range): list of ``(branch, index)``."""
    allp = np.concatenate([b.param for b in cat.unique]) if cat.unique else np.zeros(1)
    tol = 0.01 * float(np.ptp(allp) or 1.0) if tol is None else tol
    out = []
    for b in cat.unique:
        if b.stable is None:
            continue
        p = b.param
        cross = np.nonzero((p[:-1] - value) * (p[1:] - value) <= 0)[0]
        nearest = sorted({int(i if abs(p[i] - value) <= abs(p[i + 1] - value) else i + 1) for i in cross})
        out += [(b, j) for j in nearest if b.stable[j] and abs(p[j] - value) <= tol]
    return out
