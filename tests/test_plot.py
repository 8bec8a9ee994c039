"""hb.plot: every function draws into a given ``ax`` and returns its figure, the drawn data are the
result's numbers (checked against independent evaluations), and the figure renders to a non-empty PNG."""

from types import SimpleNamespace

import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

import hbjax as hb
from hbjax.studies.isolas import Catalogue, CatalogueBranch


def _axes(ncols=1):
    fig = Figure(figsize=(4 * ncols, 3))
    FigureCanvasAgg(fig)
    return fig, fig.subplots(1, ncols, squeeze=True)


def _png(fig, path):
    fig.savefig(path, dpi=60)
    assert path.stat().st_size > 2000
    return path


@pytest.fixture(scope="module")
def branch():
    model = hb.models.duffing(zeta=0.05, gamma=0.5, force=0.1)
    return hb.stability(hb.frf(model, omega=(0.5, 2.0), harmonics=3))


def _sampled_max(X, basis, dof=0, n=20000):
    """max_t |x(t)| by dense sampling of the trig polynomial (an evaluation independent of hb's max_abs)."""
    E = basis.synthesis(np.linspace(0, 2 * np.pi, n, endpoint=False))
    rows = np.asarray(X).reshape(-1, basis.n_rows, basis.n_dof)[:, :, dof]
    return np.abs(rows @ E.T).max(axis=1)


def test_frf_draws_the_branch_solid_stable_dashed_unstable_with_events(branch, tmp_path):
    fig, ax = _axes()
    assert hb.plot.frf(branch, ax=ax) is fig
    ref = _sampled_max(branch.X, branch.basis)
    solid = [ln for ln in ax.get_lines() if ln.get_linestyle() == "-" and len(ln.get_xdata()) > 1]
    dashed = [ln for ln in ax.get_lines() if ln.get_linestyle() == "--"]
    assert solid and dashed  # this Duffing FRF has an unstable middle branch between its folds
    for ln in solid + dashed:
        om, amp = np.asarray(ln.get_xdata()), np.asarray(ln.get_ydata())
        k = np.array([int(np.argmin(np.abs(branch.omega - w) + np.abs(ref - a))) for w, a in zip(om, amp)])
        np.testing.assert_allclose(amp, ref[k], rtol=2e-7)  # sampled max: error ~ A (π/n)² h²
    # every dashed run covers unstable points only (plus the shared end points of the runs)
    for ln in dashed:
        om = np.asarray(ln.get_xdata())
        inner = [int(np.argmin(np.abs(branch.omega - w))) for w in om[1:-1]]
        assert not np.any(branch.stable[inner])
    folds = [e for e in branch.events if e.kind == "fold"]
    marks = [ln for ln in ax.get_lines() if ln.get_label() == "fold"]
    assert len(marks) == len(folds) == 2
    np.testing.assert_allclose(sorted(m.get_xdata()[0] for m in marks), sorted(e.omega for e in folds), rtol=1e-14)
    np.testing.assert_allclose(sorted(m.get_ydata()[0] for m in marks),
                               sorted(_sampled_max(np.array([e.X for e in folds]), branch.basis)), rtol=2e-7)
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert {"fold", "stable", "unstable"} <= set(labels)
    assert "rad/s" in ax.get_xlabel()
    _png(fig, tmp_path / "frf.png")


def test_family_is_coloured_by_its_parameter(tmp_path):
    forces = [0.05, 0.1, 0.2]
    branches = hb.frf([hb.models.duffing(zeta=0.05, gamma=0.5, force=f) for f in forces], omega=(0.5, 2.0),
                      harmonics=1)
    fig, ax = _axes()
    assert hb.plot.family(branches, forces, "force F (N)", highlight=1, ax=ax) is fig
    cbar = fig.axes[-1]
    assert cbar.get_ylabel() == "force F (N)"
    np.testing.assert_allclose(cbar.get_ylim(), (0.05, 0.2), rtol=1e-12)
    lines = [ln for ln in ax.get_lines() if len(ln.get_xdata()) > 1]
    widths = sorted({ln.get_linewidth() for ln in lines})
    assert widths == [1.4, 2.6]  # the highlighted member drawn thicker
    # the drawn amplitude of the middle member is its first-harmonic amplitude √(c₁² + s₁²)
    b = branches[1]
    top = np.concatenate([ln.get_ydata() for ln in lines if ln.get_linewidth() == 2.6])
    X = np.asarray(b.X)
    assert np.isclose(top.max(), np.hypot(X[:, 1], X[:, 2]).max(), rtol=1e-12)
    _png(fig, tmp_path / "family.png")
    fig2, ax2 = _axes()
    assert hb.plot.curves(np.array(forces), {"peak": [b.amplitude(0).max() for b in branches]}, ax=ax2,
                          reference=("linear", 1.0), xlabel="F (N)", ylabel="peak (m)") is fig2
    _png(fig2, tmp_path / "curves.png")


def test_signals_draw_the_given_loop(tmp_path):
    t = np.linspace(0, 2 * np.pi, 721)
    fig, ax = _axes(2)
    assert hb.plot.time_history(t, np.column_stack([np.cos(t), np.sin(t)]), labels=["x", "v"], ax=ax[0]) is fig
    assert hb.plot.hysteresis(2 * np.cos(t), 0.5 * np.sin(t), ax=ax[1]) is fig
    (loop,) = [ln for ln in ax[1].get_lines()]
    x, f = loop.get_xdata(), loop.get_ydata()
    area = 0.5 * abs(np.dot(x, np.roll(f, -1)) - np.dot(f, np.roll(x, -1)))  # shoelace
    assert abs(area - np.pi * 2 * 0.5) < 1e-4  # the ellipse's area πab: the energy per cycle of the loop
    assert len(ax[0].get_lines()) == 2
    _png(fig, tmp_path / "signals.png")


def _ring_catalogue():
    n = 3
    basis = hb.HarmonicBasis((1,), n, 8)
    xi = np.linspace(0.0, 0.2, 21)
    a = np.sqrt(1 + xi)[:, None] * np.array([1.0, -0.5, 0.0])
    X = np.concatenate([a, np.zeros_like(a)], axis=1)
    y = np.concatenate([X, np.ones((len(xi), 1)), xi[:, None]], axis=1)
    U = 0.5 * np.sum(a ** 2, axis=1)
    stable = xi < 0.1
    b = CatalogueBranch(id=0, y=y, U_max=U, stable=stable, status="reached_bound", closed=False, origin="test",
                        events=[{"kind": "fold", "index": 10, "param": float(xi[10]), "converged": True}])
    return Catalogue(basis=basis, param="xi1", branches=[b]), xi, U, stable


def test_catalogue_diagram_shapes_and_states(tmp_path):
    cat, xi, U, stable = _ring_catalogue()
    fig, ax = _axes()
    assert hb.plot.catalogue(cat, at=0.05, ax=ax) is fig
    solid = [ln for ln in ax.get_lines() if ln.get_linestyle() == "-" and len(ln.get_xdata()) == len(xi)]
    y = np.asarray(solid[0].get_ydata())
    np.testing.assert_array_equal(np.isfinite(y), stable)
    np.testing.assert_allclose(y[stable], U[stable], rtol=1e-15)
    (fold,) = [ln for ln in ax.get_lines() if ln.get_label() == "fold"]
    assert fold.get_xdata()[0] == xi[10]
    _png(fig, tmp_path / "catalogue.png")
    # the stable state at xi1 = 0.05 is point 5; none is stable at 0.15
    assert [(b.id, j) for b, j in hb.plot.stable_states_at(cat, 0.05)] == [(0, 5)]
    assert hb.plot.stable_states_at(cat, 0.15) == []
    # in-phase shape of a1 = 1, a2 = -0.5 (b = 0), rotated to the largest mass and scaled to 1
    np.testing.assert_allclose(hb.plot.in_phase_shape(cat.branches[0].X[0], 3), [1.0, -0.5, 0.0], atol=1e-15)
    fig2, axs = _axes(2)
    assert hb.plot.shapes([[1, -0.5, 0], [0, 1, 0]], titles=["a", "b"], ax=axs) is fig2
    assert [p.get_height() for p in axs[0].patches] == [1.0, -0.5, 0.0]
    _png(fig2, tmp_path / "shapes.png")


def test_stops_map_convergence_and_fold_curve(tmp_path):
    fig, ax = _axes()
    stops = np.array([[0, 2, 4], [0, 0, 2]])
    assert hb.plot.stops_map([0.3, 0.6], [0.2, 0.5, 1.0], stops, ax=ax) is fig
    np.testing.assert_array_equal(np.asarray(ax.collections[0].get_array()).reshape(stops.shape), stops)
    _png(fig, tmp_path / "stops.png")
    fig2, axs = _axes(2)
    hist = {"iteration": [0, 1, 2], "value": [2.0, 1.5, 1.4], "grad_norm": [1.0, 1e-3, 0.0]}
    assert hb.plot.convergence(hist, ax=axs) is fig2
    np.testing.assert_allclose(axs[1].get_lines()[0].get_ydata(), [1.0, 1e-3, 1e-16])  # 0 clipped for the log axis
    _png(fig2, tmp_path / "convergence.png")
    curve = SimpleNamespace(omega=np.linspace(1, 1.2, 5), param=np.linspace(0, 0.1, 5),
                            cusps=[{"omega": 1.05, "param": 0.02}], problem=SimpleNamespace(param="force"))
    fig3, ax3 = _axes()
    assert hb.plot.fold_curve(curve, ax=ax3) is fig3
    (cusp,) = [ln for ln in ax3.get_lines() if ln.get_label() == "cusp"]
    assert (cusp.get_xdata()[0], cusp.get_ydata()[0]) == (1.05, 0.02)
    _png(fig3, tmp_path / "fold_curve.png")


def test_explore_slider_redraws_precomputed_members():
    pytest.importorskip("ipywidgets")
    import matplotlib.pyplot as plt

    drawn = []

    def draw(i):
        drawn.append(i)
        fig, ax = plt.subplots()
        ax.plot([0, 1], [i, i])
        return fig

    box = hb.plot.explore([0.2, 0.6, 1.5], draw, name="β")
    slider = box.children[0]
    assert [v for _, v in slider.options] == [0, 1, 2] and drawn == [0]
    slider.value = 2
    assert drawn == [0, 2]
    plt.close("all")
