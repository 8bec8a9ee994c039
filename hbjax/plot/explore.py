"""Interactive exploration of precomputed results in a notebook: a slider over the members of a family
(β of Figs 8.3/8.7, ξ1 of the ring catalogue) redraws the figure from stored arrays, with no new
computation. Needs the optional extra ``hbjax[widgets]`` (ipywidgets) and a running kernel; without
them :func:`explore` says so and returns None (the static figure stays for readers of the stored notebook).
"""

from __future__ import annotations

import numpy as np

from .frf import family
from .ring import catalogue, in_phase_shape, stable_states_at
from ._style import finish, new_axes


def explore(values, draw, *, name: str = "value", start: int = 0):
    """A slider over ``values``; moving it calls ``draw(i)`` (a function returning a figure of member i)
    and shows that figure. Returns the widget (display it as a cell's last expression), or None
    without ipywidgets."""
    try:
        import ipywidgets as widgets
    except ImportError:
        print("hbjax.plot.explore: pip install 'hbjax[widgets]' (ipywidgets) for the slider; "
              "the static figure shows the whole family")
        return None
    import matplotlib.pyplot as plt  # figures made from here on belong to the inline backend

    options = [(f"{v:.4g}", i) for i, v in enumerate(np.asarray(values, dtype=float))]
    slider = widgets.SelectionSlider(options=options, value=start, description=name, continuous_update=False,
                                     layout=widgets.Layout(width="60%"))
    out = widgets.Output()

    def show(_change=None):
        with out:
            out.clear_output(wait=True)
            draw(slider.value)
            plt.show()

    slider.observe(show, names="value")
    show()
    return widgets.VBox([slider, out])


def explore_family(branches, values, name: str, **family_kw):
    """:func:`explore` over a family of branches: the member at the slider drawn on top of the faded
    family (:func:`hbjax.plot.family` with ``highlight``)."""
    values = np.asarray(values, dtype=float)
    return explore(values, lambda i: family(branches, values, name, highlight=i, title=f"{name} = {values[i]:.4g}",
                                            **family_kw), name=name)


def explore_catalogue(cat, values=None, *, n_values: int = 41):
    """:func:`explore` over the continuation parameter of a ring catalogue: the bifurcation diagram with
    the slider's position marked, and below it the in-phase shapes of every stable state found there."""
    if values is None:
        allp = np.concatenate([b.param for b in cat.unique])
        values = np.linspace(allp.min(), allp.max(), n_values)
    values = np.asarray(values, dtype=float)
    n = cat.basis.n_dof

    def draw(i):
        fig, (top, bottom) = new_axes(None, figsize=(7, 7.5), nrows=2, gridspec_kw={"height_ratios": [3, 2]})
        catalogue(cat, ax=top, at=values[i])
        states = stable_states_at(cat, values[i])
        for b, j in states[:8]:
            top.plot(b.param[j], b.U_max[j], "o", color="tab:red", ms=5)
            bottom.plot(np.arange(1, n + 1), in_phase_shape(b.X[j], n), "o-", ms=3,
                        label=f"U = {b.U_max[j]:.3f}")
        finish(bottom, "mass (–)", "in-phase shape / max (–)",
               f"{len(states)} stable state(s) at {cat.param} = {values[i]:.4g}")
        if states:
            bottom.legend(fontsize=7, ncol=2)
        return fig

    return explore(values, draw, name=cat.param)
