"""Nonlinear modes: backbones (frequency and modal damping ratio against the modal amplitude) and the forced
response synthesised from a mode beside the full FRF."""

from __future__ import annotations

import numpy as np

from ._style import finish, legend, new_axes

AMPLITUDE_LABEL = "modal amplitude a (units of x·√m)"


def backbone(mode, *, ax=None, labels=None, logx: bool = True, title: str | None = None):
    """Frequency ω (top) and modal damping ratio D = ξ/(2ω) (bottom) against the modal amplitude a, for one
    :class:`hbjax.ModeBranch` or a list of them (``labels``). ``ax``: two Axes. Returns the figure."""
    modes = list(mode) if isinstance(mode, (list, tuple)) else [mode]
    fig, axes = new_axes(ax, nrows=2, figsize=(6.4, 5.6), sharex=True)
    top, bottom = axes[0], axes[1]
    for k, m in enumerate(modes):
        label = None if labels is None else labels[k]
        (line,) = top.plot(m.amplitude(), m.omega, "-", lw=1.6, label=label)
        bottom.plot(m.amplitude(), m.modal_damping, "-", lw=1.6, color=line.get_color(), label=label)
    for a in (top, bottom):
        if logx:
            a.set_xscale("log")
    finish(top, None, "frequency ω (rad/s)", title)
    finish(bottom, AMPLITUDE_LABEL, "modal damping ratio D (–)")
    if labels is not None:
        legend(top)
    return fig


def synthesis(synthesised, full=None, *, ax=None, title: str | None = None):
    """The forced response synthesised from a mode (:func:`hbjax.synthesise_frf`: modal amplitude against the
    excitation frequency), the mode's backbone ω(a) and its peak; with ``full`` (an :class:`hbjax.Branch` of the
    same model from :func:`hbjax.frf`) the full FRF's modal amplitude √(X̂₁ᴴMX̂₁) for comparison. Returns the figure."""
    fig, ax = new_axes(ax)
    mode = synthesised.mode
    if full is not None:
        b = full.basis
        Xm = np.asarray(b.as_matrix(full.X))
        c, s = Xm[:, b.cos_row(1)], Xm[:, b.sin_row(1)]
        M = np.asarray(full.problem.model.M)
        a_full = np.sqrt(np.einsum("ki,ij,kj->k", c, M, c) + np.einsum("ki,ij,kj->k", s, M, s))
        ax.plot(full.omega, a_full, "-", color="0.55", lw=3.0, label="full FRF (hb.frf)")
    ax.plot(synthesised.omega, synthesised.modal_amplitude, "-", color="tab:blue", lw=1.4,
            label="synthesised from the mode")
    a = mode.amplitude()
    keep = a <= 1.5 * synthesised.modal_amplitude.max() if len(synthesised.modal_amplitude) else slice(None)
    ax.plot(mode.omega[keep], a[keep], "--", color="tab:red", lw=1.2, label="backbone ω(a)")
    pk = synthesised.peak
    if pk is not None:
        ax.plot([float(pk.omega)], [float(pk.modal_amplitude)], "k*", ms=9, label="synthesised peak")
    finish(ax, "excitation frequency Ω (rad/s)", AMPLITUDE_LABEL, title)
    legend(ax)
    return fig
