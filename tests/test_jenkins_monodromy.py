"""Saltation monodromy of friction orbits (``hb.Saltation``) against independent references.

References: the finite-difference monodromy of the Newmark stick/slip period map
(``hbjax.timeint.newmark.newmark_period_map``, refined step, on its own converged periodic orbit), and the
closed-form multipliers exp(λT) of the linear oscillator when the contact sticks all period.
Both cases use the same model structure and harmonic basis, so they share one compiled Floquet program.
"""

import jax.numpy as jnp
import numpy as np

import hbjax as hb
from hbjax._stability._saltation import orbit_state
from hbjax.timeint.newmark import newmark_period_map

H, OMEGA, KD, ZETA = 11, 1.2, 1.5, 0.1


def griffin(beta):
    return hb.models.griffin(kd_over_k=KD, zeta=ZETA, beta=beta, eta=0.0)


def test_saltation_multipliers_match_the_newmark_period_map():
    """Slipping orbit (four transitions per period): both multipliers equal the Newmark map's to 1e-4."""
    model = griffin(1.1)
    sol = hb.solve(model, OMEGA, H)
    mu = np.sort(np.asarray(hb.floquet(sol, method=hb.Saltation()).multipliers).real)
    P = newmark_period_map(model, OMEGA, steps_per_period=2**14)
    z = orbit_state(model, sol.basis, jnp.asarray(sol.X), OMEGA)
    for _ in range(10):                   # onto the integrator's own periodic orbit (contraction 0.56 per period)
        z = P(z)
    ref = np.linalg.eigvals(np.asarray(hb.fd_monodromy(P, z, eps=1e-4).Phi))
    ref = np.sort(ref.real[np.abs(ref) > 1e-3])
    assert mu.shape == (2,) and ref.shape == (2,)
    assert np.max(np.abs(mu - ref)) < 1e-4, (mu, ref)


def test_full_stick_limit_is_exp_lambda_T():
    """A contact stuck all period: the linear oscillator with stiffness 1 + k_d, μ = exp(λT) to 1e-10."""
    sol = hb.solve(griffin(50.0), OMEGA, H)
    f = hb.floquet(sol, method=hb.Saltation())
    lam = np.roots([1.0, 2 * ZETA, 1.0 + KD])
    ref = np.exp(lam * 2 * np.pi / OMEGA)
    mu = np.asarray(f.multipliers)
    assert np.max(np.abs(np.sort_complex(mu) - np.sort_complex(ref))) < 1e-10
    assert bool(f.stable)
