"""Autonomous HB: a self-excited oscillator with a closed-form one-harmonic isola, continued around it."""

import jax.numpy as jnp
import numpy as np
from scipy.integrate import solve_ivp

import hbjax as hb
from hbjax.model import Model, model_constructor

C3, C5 = -16.0 / 3.0, 8.0 / 5.0


@model_constructor()
def circle_oscillator(lam=0.0, eps=1.0):
    """ẍ + x + ε f(ẋ) = 0, f = (λ² + 3)ẋ - 16/3 ẋ³ + 8/5 ẋ⁵.

    One harmonic, x = A cos ωt: ω = 1 and the energy balance <ẋ f> = 0 gives
    (λ² + 3) - 4A² + A⁴ = 0, i.e. λ² + (A² - 2)² = 1, whatever ε: a closed curve (isola) for |λ| ≤ 1."""
    coeffs = eps * jnp.stack([0.0, lam**2 + 3.0, 0.0, C3, 0.0, C5])
    return Model(1.0, 0.0, 1.0, elements=[hb.elements.velocity_polynomial([1.0], coeffs)])


def test_one_harmonic_isola_closes_and_matches_closed_form():
    model = circle_oscillator(lam=0.0)
    # inner orbit A² = 1 at λ = 0; start from a rough guess, rotated in phase (not pinned to any DOF)
    sol = hb.solve(model, omega=0.95, harmonics=(1,), guess=[0.7, 0.8])
    assert int(sol.status) == 0
    assert abs(float(sol.harmonic_amplitude(0, 1)) - 1.0) < 1e-12 and abs(float(sol.omega) - 1.0) < 1e-12
    branch = hb.continuation(model, "lam", sol, bounds=(-2.0, 2.0), ds=0.05, ds_max=0.1)
    assert branch.status == hb.RESULTS.CLOSED
    A2 = branch.harmonic_amplitude(0, 1) ** 2
    np.testing.assert_allclose(branch.param**2 + (A2 - 2.0) ** 2, 1.0, atol=1e-10)
    np.testing.assert_allclose(branch.omega, 1.0, atol=1e-12)
    assert branch.param.min() < -0.99 and branch.param.max() > 0.99  # went all the way round
    folds = sorted(e.param for e in branch.folds())
    np.testing.assert_allclose(folds, [-1.0, 1.0], atol=1e-8)


def test_limit_cycle_with_harmonics_matches_time_integration():
    eps = 0.1
    model = circle_oscillator(lam=0.5, eps=eps)
    # outer (stable) orbit of the one-harmonic solution: A² = 2 + sqrt(1 - λ²)
    A = np.sqrt(2 + np.sqrt(1 - 0.25))
    sol = hb.solve(model, omega=1.0, harmonics=(1, 3, 5, 7, 9), guess=np.r_[A, 0.0, np.zeros(8)])
    assert int(sol.status) == 0

    def rhs(t, y):
        x, v = y
        return [v, -x - eps * ((0.25 + 3.0) * v + C3 * v**3 + C5 * v**5)]

    out = solve_ivp(rhs, (0, 600.0), [A, 0.0], method="DOP853", rtol=1e-11, atol=1e-12, dense_output=True)
    # period from the last two upward zero crossings of x
    t = np.linspace(500, 600, 200_001)
    x = out.sol(t)[0]
    i = np.where((x[:-1] < 0) & (x[1:] >= 0))[0]
    up = t[i] - x[i] * (t[i + 1] - t[i]) / (x[i + 1] - x[i])  # linear interpolation of the crossings
    period = up[-1] - up[-2]
    assert abs(2 * np.pi / float(sol.omega) - period) < 1e-6
    assert abs(np.max(np.abs(x[-20000:])) - float(sol.amplitude(0))) < 1e-4
