"""hb.studies.optimise with the modal objectives (objective="synthesised_peak" / "modal_damping").

Reference: the one-harmonic Griffin damper (k_d/k = 1.5, ζ = 0.1, η = 0) in closed form. Its mode is Griffin's
describing function (ω² = 1 + c₁/a, ξ = 2ζ − s₁/(aω), D = ξ/(2ω)) and its synthesised response the
one-harmonic HB equation [(1 + c₁/a − Ω²)² + (2ζΩ − s₁/a)²] a² = 1 (largest root over Ω = the peak). The optima
are the roots of the closed forms' derivatives (4th-order central differences, SciPy brentq): β minimising the
peak 1.08569233518, β maximising D at the optimal peak level 0.65263183321 (notebooks/nonlinear_modes.ipynb).
"""

import numpy as np
import pytest
from scipy.optimize import brentq

import hbjax as hb
from hbjax.elements import griffin_describing_function
from hbjax.studies.modal_design import ModalDamping

KD, ZETA = 1.5, 0.1


def D_cf(beta, a):
    c1, s1 = griffin_describing_function(a, KD, beta)
    w = np.sqrt(1 + c1 / a)
    return float((2 * ZETA - s1 / (a * w)) / (2 * w))


def peak_cf(beta):
    def g(a):  # min over Ω of the one-harmonic equation, minus 1 (stationary Ω: roots of a cubic)
        c1, s1 = griffin_describing_function(a, KD, beta)
        w2, d = 1 + c1 / a, -s1 / a
        r = np.roots([4.0, 0.0, 8 * ZETA**2 - 4 * w2, 4 * ZETA * d])
        om = r[(abs(r.imag) < 1e-12) & (r.real > 0)].real
        return min((w2 - o**2) ** 2 + (2 * ZETA * o + d) ** 2 for o in om) * a**2 - 1.0

    grid = np.geomspace(0.1, 100.0, 120)
    vals = [g(a) for a in grid]
    k = max(i for i in range(len(grid) - 1) if vals[i] <= 0 < vals[i + 1])
    return brentq(g, grid[k], grid[k + 1], xtol=1e-15, rtol=1e-15)


def d_dbeta(f, b, h=1e-3):
    return (f(b - 2 * h) - 8 * f(b - h) + 8 * f(b + h) - f(b + 2 * h)) / (12 * h)


@pytest.fixture(scope="module")
def griffin():
    return hb.models.griffin(kd_over_k=KD, zeta=ZETA, beta=1.0, eta=0.0, delta=0.0)


@pytest.fixture(scope="module")
def forced_optimum():
    b = brentq(lambda x: d_dbeta(peak_cf, x), 0.9, 1.3, xtol=1e-14)
    return b, peak_cf(b)


def test_synthesised_peak_and_modal_damping_optima_equal_closed_forms(griffin, forced_optimum):
    beta_peak, a_star = forced_optimum
    res = hb.studies.optimise(griffin, params=("beta",), objective="synthesised_peak", amplitude=(0.1, 100.0),
                              harmonics=1)
    assert res.converged and res.objective == "synthesised_peak"
    assert res.params["beta"] == pytest.approx(beta_peak, rel=1e-9)   # reference: 1.0856923352
    assert res.value == pytest.approx(a_star, rel=1e-11)
    assert res.check == pytest.approx(res.value, rel=1e-10)           # fresh mode continuation at the optimum

    beta_D = brentq(lambda x: d_dbeta(lambda b: D_cf(b, a_star), x), 0.3, 1.2, xtol=1e-14)
    res = hb.studies.optimise(griffin, params=("beta",), objective="modal_damping", amplitude=[a_star],
                              harmonics=1)
    assert res.converged and res.info["polish_converged"]
    assert res.params["beta"] == pytest.approx(beta_D, rel=1e-9)      # reference: 0.6526318332
    assert res.value == pytest.approx(D_cf(beta_D, a_star), rel=1e-11)
    assert res.value == pytest.approx(res.peaks[0], rel=1e-14)        # one level: min D = D(a*)
    assert beta_D < 0.8 * beta_peak  # the modal optimum slips more (module notes of modal_design)


def test_modal_damping_maximin_over_two_levels_equalises_the_damping(griffin):
    # max over β of min(D(0.8), D(3)): D(0.8) falls and D(3) rises with β near the optimum, so the optimum
    # is where they are equal (the KKT polish's active set has both levels)
    levels = (0.8, 3.0)
    beta = brentq(lambda b: D_cf(b, levels[0]) - D_cf(b, levels[1]), 0.5, 0.9, xtol=1e-15)
    assert d_dbeta(lambda b: D_cf(b, levels[0]), beta) < 0 < d_dbeta(lambda b: D_cf(b, levels[1]), beta)
    res = hb.studies.optimise(griffin, params=("beta",), objective=ModalDamping(levels), harmonics=1)
    assert res.converged and res.info["polish_converged"]
    assert res.params["beta"] == pytest.approx(beta, rel=1e-9)
    assert res.peaks == pytest.approx([D_cf(beta, a) for a in levels], rel=1e-10)
    assert res.value == pytest.approx(D_cf(beta, levels[0]), rel=1e-10)


def test_objective_validation(griffin):
    with pytest.raises(ValueError, match="objective"):
        hb.studies.optimise(griffin, objective="damping")
    with pytest.raises(ValueError, match="amplitude"):
        hb.studies.optimise(griffin, objective="modal_damping")
    with pytest.raises(ValueError, match="amplitude"):
        hb.studies.optimise(griffin, objective="peak", amplitude=1.0)
    with pytest.raises(ValueError, match="amplitude"):
        hb.studies.optimise(griffin, objective="modal_damping", amplitude=[1.0, -2.0])
    with pytest.raises(ValueError, match="amplitude"):
        hb.studies.optimise(griffin, objective="synthesised_peak", amplitude=(3.0, 1.0))
    with pytest.raises(ValueError, match="measure"):
        ModalDamping((1.0,), measure="energy")
    with pytest.raises(ValueError, match="objective"):
        hb.studies.optimise(lambda p: p[0] ** 2, x0={"beta": 1.0}, objective="modal_damping", amplitude=1.0)


def test_cli_optimise_validates_the_modal_objective(capsys):
    from hbjax.cli import main

    assert main(["optimise", "griffin", "--objective", "modal_damping", "--out", "unused"]) == 2
    assert "amplitude" in capsys.readouterr().err


def test_root_derivatives_second_order_adjoint_equals_the_closed_form():
    """P(u) = y(u)³ with y the positive root of y² + u₁y − u₀ = 0: the adjoint gradient and the second-order
    adjoint Hessian of root_derivatives (used by the modal objectives of smooth models) against the closed-form
    root differentiated by JAX."""
    import jax
    import jax.numpy as jnp

    from hbjax.studies.design import root_derivatives

    def y_of(u):
        return (-u[1] + jnp.sqrt(u[1] ** 2 + 4 * u[0])) / 2

    u = jnp.array([2.0, 0.7])
    g, H = root_derivatives(lambda yy, w: yy**2 + w[1] * yy - w[0], lambda yy: yy[0] ** 3,
                            jnp.atleast_1d(y_of(u)), u, True)
    g_ref, H_ref = jax.grad(lambda w: y_of(w) ** 3)(u), jax.hessian(lambda w: y_of(w) ** 3)(u)
    assert np.max(np.abs(np.asarray(g) - np.asarray(g_ref))) < 1e-13
    assert np.max(np.abs(np.asarray(H) - np.asarray(H_ref))) < 1e-12
