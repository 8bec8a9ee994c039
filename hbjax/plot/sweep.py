r"""Figures of a sweep's table (:mod:`hbjax.sweep`): a map over two swept parameters, curves over one, the
distribution of an output over a random sample. Failed sets are drawn as crosses (maps) or left out
(curves, histograms), never as values."""

from __future__ import annotations

import numpy as np

from ._style import new_axes


def _label(name: str) -> str:
    return {"beta": r"$\beta = fN_0/Q_1$ (–)", "zeta": r"$\zeta$ (–)", "kd_over_k": r"$k_d/k$ (–)",
            "eta": r"$\eta = N_1/N_0$ (–)", "delta": r"$\delta$ (rad)", "omega": r"$\Omega$ (–)",
            "amplitude": "peak amplitude (units of x)", "peak_amplitude": "peak amplitude (units of x)"}.get(name, name)


def sweep_map(table, x: str, y: str, value: str, *, ax=None, title: str | None = None, cmap: str = "viridis",
              log: bool = False):
    """``value`` over the grid of swept parameters ``x`` and ``y`` (a colour map; crosses where the set
    failed). Returns the figure."""
    fig, ax = new_axes(ax, figsize=(6.0, 4.5))
    xs, ys, v, ok = table[x], table[y], table[value].astype(float), table.ok
    ux, uy = np.unique(xs), np.unique(ys)
    Z = np.full((uy.size, ux.size), np.nan)
    Z[np.searchsorted(uy, ys), np.searchsorted(ux, xs)] = np.where(ok, v, np.nan)
    kw = {}
    if log:
        from matplotlib.colors import LogNorm

        kw["norm"] = LogNorm()
    mesh = ax.pcolormesh(ux, uy, Z, shading="nearest", cmap=cmap, **kw)
    fig.colorbar(mesh, ax=ax, label=_label(value))
    if (~ok).any():
        ax.plot(xs[~ok], ys[~ok], "x", color="tab:red", ms=5, label="failed")
        ax.legend(loc="best", fontsize=8)
    ax.set_xlabel(_label(x))
    ax.set_ylabel(_label(y))
    if title:
        ax.set_title(title, fontsize=9)
    return fig


def sweep_curves(table, x: str, value: str, *, by: str | None = None, ax=None, title: str | None = None):
    """``value`` against the swept parameter ``x``, one curve per value of ``by`` (if given). Returns the figure."""
    fig, ax = new_axes(ax)
    xs, v, ok = table[x], table[value].astype(float), table.ok
    groups = [(None, np.ones(len(xs), bool))] if by is None else [(g, table[by] == g) for g in np.unique(table[by])]
    for g, sel in groups:
        s = sel & ok
        order = np.argsort(xs[s])
        ax.plot(xs[s][order], v[s][order], "-o", ms=3, label=None if g is None else f"{by} = {g:.4g}")
    if by is not None:
        ax.legend(fontsize=8)
    ax.set_xlabel(_label(x))
    ax.set_ylabel(_label(value))
    if title:
        ax.set_title(title, fontsize=9)
    return fig


def sweep_histogram(table, value: str, *, q=(0.05, 0.5, 0.95), bins: int = 40, ax=None, title: str | None = None,
                    nominal: float | None = None):
    """Distribution of ``value`` over the ok sets of a sample, with its quantiles ``q`` (dashed) and an optional
    ``nominal`` value (solid). Returns the figure."""
    fig, ax = new_axes(ax)
    v = table[value][table.ok].astype(float)
    ax.hist(v, bins=bins, color="tab:blue", alpha=0.7, density=True)
    for p, x in table.quantiles(value, q).items():
        ax.axvline(x, ls="--", color="black", lw=1)
        ax.annotate(f"{100 * p:g} %", (x, 1), xycoords=("data", "axes fraction"), xytext=(2, -10),
                    textcoords="offset points", fontsize=8)
    if nominal is not None:
        ax.axvline(nominal, color="tab:red", lw=1.5, label="nominal design")
        ax.legend(fontsize=8)
    ax.set_xlabel(_label(value))
    ax.set_ylabel("probability density (1/units of x)")
    ax.set_title(title or f"{v.size} of {len(table)} sets", fontsize=9)
    return fig


def sweep(table, value: str, *, ax=None, title: str | None = None):
    """The default figure of a table: a map for two swept grid parameters (the first two), curves for one,
    a histogram for a random sample."""
    sets = table.meta["sets"]
    names = sets["names"]
    if sets["kind"] == "sample":
        return sweep_histogram(table, value, ax=ax, title=title)
    if len(names) == 1:
        return sweep_curves(table, names[0], value, ax=ax, title=title)
    return sweep_map(table, names[0], names[1], value, ax=ax, title=title)
