"""Shooting continued in a model parameter (issue 31): hb.ShootingAutonomous traced by hb.continue_branch,
against the closed form and against the HB nonlinear mode.

The energy-locked Duffing oscillator ẍ + x + γx³ + ε(E/E₀ − 1)ẋ = 0, E = ẋ²/2 + x²/2 + γx⁴/4, is self-excited
below the energy E₀ and damped above it; on the level E = E₀ the damping term vanishes, so its limit cycle *is* the
conservative Duffing orbit of energy E₀, and continuing it in the model parameter E₀ traces the backbone of the
conservative oscillator. References: the period of that orbit, T = 4K(k)/√(1 + γX²) with k² = γX²/(2(1 + γX²)),
X the amplitude (γX⁴/4 + X²/2 = E₀) (the elliptic-integral closed form, e.g. Kovacic & Brennan, *The Duffing
Equation*, 2011, §2.2); and hb.nonlinear_mode of ẍ + x + γx³ = 0 (EPMC, H = 15) at the orbit's modal amplitude.
"""

import jax.numpy as jnp
import numpy as np
import pytest
from scipy.special import ellipk

import hbjax as hb
from hbjax.model import model_constructor

GAMMA = 0.5


@model_constructor()
def energy_locked_duffing(gamma=GAMMA, eps=0.2, E0=0.05):
    def force(u, v, p):
        energy = 0.5 * v * v + 0.5 * u * u + 0.25 * p[0] * u ** 4
        return p[0] * u ** 3 + p[1] * (energy / p[2] - 1.0) * v

    params = jnp.stack([jnp.asarray(gamma, float), jnp.asarray(eps, float), jnp.asarray(E0, float)])
    return hb.Model(M=[[1.0]], C=[[0.0]], K=[[1.0]], force=[0.0], autonomous=True,
                    elements=[hb.elements.custom([1.0], force, params=params)])


def amplitude_of(E, g=GAMMA):
    return np.sqrt((-0.5 + np.sqrt(0.25 + g * E)) / (0.5 * g))


def omega_exact(E, g=GAMMA):
    X2 = amplitude_of(E, g) ** 2
    k2 = g * X2 / (2 * (1 + g * X2))
    return 2 * np.pi * np.sqrt(1 + g * X2) / (4 * ellipk(k2))


@pytest.mark.slow
def test_autonomous_shooting_continued_in_a_parameter_is_the_backbone():
    """E₀ from 0.05 to 5 (x_max 0.31 → 2.3, ω 1.018 → 1.70): REACHED_BOUND, every point's ω the closed form to
    1e-10 (measured ~1e-15), and at six points the orbit's first-harmonic amplitude a gives the HB nonlinear
    mode's ω(a) (hb.nonlinear_mode_at, H = 15) to 1e-9."""
    model = energy_locked_duffing(E0=0.05)
    start = hb.shooting(model, 1.0, np.array([amplitude_of(0.05), 0.0]))
    assert start.converged
    problem = hb.ShootingAutonomous(model, param="E0")
    br = hb.continue_branch(problem, np.r_[start.z, start.omega, 0.05], (0.05, 5.0), max_points=80)
    assert br.status == hb.RESULTS.REACHED_BOUND and br.param[-1] == pytest.approx(5.0, rel=1e-12)
    omega = br.y[:, -2]
    np.testing.assert_allclose(omega, omega_exact(br.param), rtol=0, atol=1e-10)
    conservative = hb.models.duffing(zeta=0.0, gamma=GAMMA, force=0.0)
    backbone = hb.nonlinear_mode(conservative, amplitude=(0.2, 3.0), harmonics=15)
    for i in np.linspace(0, br.n_points - 1, 6).astype(int):
        at = model.with_params(E0=br.param[i])
        orbit = hb.ShootingSolution(z=br.y[i, :2], omega=float(omega[i]), status=hb.RESULTS.CONVERGED, iterations=0,
                                    multipliers=np.zeros(0), model=at, problem=hb.ShootingAutonomous(at))
        a = orbit.harmonic_amplitude(0, 1)          # from the orbit's 256 equal-step samples
        mode = hb.nonlinear_mode_at(conservative, a, guess=backbone)
        assert float(mode.omega) == pytest.approx(omega[i], abs=1e-9), (br.param[i], a)
