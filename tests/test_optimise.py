"""hb.studies.optimise: min–max tuned-mass damper against its closed form, Griffin damper gradients and β_opt.

References: the exact H∞ optimum of a tuned-mass damper on an undamped primary in closed form (Nishihara &
Asami, J. Vib. Acoust. 124 (2002) 576) with peaks from the exact stationary points of |H_11|² (polynomial
roots); central finite differences of the tracked Griffin peak; a dense sweep of β (each point its own
continuation and peak refinement).
"""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import hbjax as hb
from hbjax.models.tmd import den_hartog, nishihara_asami, receptance_peaks, tuned_mass_damper


def test_tmd_minimax_equals_nishihara_asami_closed_form():
    mu = 0.05
    f_dh, z_dh = den_hartog(mu)
    f_na, z_na, H_na = nishihara_asami(mu)
    model = tuned_mass_damper(mu=mu, f=f_dh, zeta=z_dh)
    res = hb.studies.optimise(model, params=("f", "zeta"), omega=(0.6, 1.4), harmonics=1, measure="h1",
                              temperatures=(1e-2,), max_points=1500, ds_max=0.5)
    assert res.converged and res.info["polish_converged"]
    p1, p2 = res.peaks[:2]
    assert abs(p1 - p2) <= 1e-3 * max(p1, p2)  # equal peaks (Den Hartog's criterion) ...
    assert abs(p1 - p2) <= 1e-9 * max(p1, p2)  # ... in fact exactly, by the epigraph KKT polish
    assert abs(res.params["f"] - f_na) < 1e-5
    assert abs(res.params["zeta"] - z_na) < 1e-5
    assert abs(res.value - H_na) < 1e-5
    assert res.check == pytest.approx(res.value, rel=1e-9)  # fresh continuation at the optimum agrees
    # Den Hartog's fixed-point formulas (μ = 0.05): f is off by only 8.9e-6, ζ by -6.7e-3 (-5.0 %), and the
    # unequal peaks (6.4459, 6.4059) put the largest 0.59 % above the exact optimum 6.40792
    assert 5e-6 < abs(f_dh - f_na) < 2e-5
    assert 0.045 < (z_na - z_dh) / z_na < 0.055
    H_dh = max(receptance_peaks(mu, f_dh, z_dh))
    assert 0.005 < H_dh / H_na - 1 < 0.007


@pytest.fixture(scope="module")
def griffin_peak():
    model = hb.models.griffin(kd_over_k=1.5, zeta=0.1, beta=1.1, eta=0.5, delta=np.pi / 2)
    return model, hb.studies.peak(model, omega=(0.5, 2.5), harmonics=1, measure="h1", locate=False)


def test_griffin_slip_peak_gradient_matches_finite_differences(griffin_peak):
    model, pk = griffin_peak
    # slip regime at the peak: the stuck-spring force would exceed the friction limit β(1 - η)
    assert 1.5 * float(pk.amplitude) > 1.1 * (1 + 0.5)

    def value(p):
        m = model.with_params(beta=p[0], kd_over_k=p[1], eta=p[2])
        return hb.studies.peak(m, seed=pk, locate=False).amplitude

    p0 = jnp.array([1.1, 1.5, 0.5])
    g = np.asarray(jax.jit(jax.grad(value))(p0))
    f = jax.jit(value)
    for k in range(3):
        h = 1e-5
        e = jnp.zeros(3).at[k].set(h)
        fd = (float(f(p0 + e)) - float(f(p0 - e))) / (2 * h)
        assert abs(g[k] - fd) <= 1e-5 * max(abs(fd), 1e-2), (k, g[k], fd)


def test_griffin_beta_optimum_matches_dense_sweep_with_fewer_frfs():
    base = hb.models.griffin(kd_over_k=1.5, zeta=0.1, beta=1.0, eta=0.0, delta=0.0)
    omega = (0.5, 2.5)
    betas = np.linspace(0.9, 1.3, 41)
    models = [base.with_params(beta=float(b)) for b in betas]
    branches = hb.frf(models, omega=omega, harmonics=1)
    sweep = np.array([float(hb.studies.peak(m, omega=omega, harmonics=1, measure="h1", branch=br).amplitude)
                      for m, br in zip(models, branches)])
    i = int(np.argmin(sweep))
    assert 0 < i < len(betas) - 1  # the minimum is inside the swept range

    res = hb.studies.optimise(base, params=("beta",), omega=omega, harmonics=1, measure="h1",
                              bounds={"beta": (0.5, 3.0)})
    assert res.converged
    assert abs(res.value - sweep[i]) <= 1e-3 * sweep[i]
    assert res.value <= sweep[i] * (1 + 1e-9)  # the gradient optimum is not worse than the best sample
    assert abs(res.params["beta"] - betas[i]) <= 2 * (betas[1] - betas[0])
    # at least 10x fewer continuations than the sweep (the optimiser's other work is warm-started peak solves)
    assert 10 * res.frf_evaluations <= len(betas)
    assert res.check == pytest.approx(res.value, rel=1e-8)


def test_active_set_keeps_the_largest_entries():
    """The epigraph polish's active set: the n + 1 largest entries within tol of the max (by value, not by index;
    an inner scenario listed first displaced the worst one and the polish could not converge), repeats once."""
    from hbjax.studies._optimise_stages import _active_set

    v = np.array([1.30, 1.35, 1.38, 1.38, 1.10])  # scenario 2 and its padded repeat 3 are the max
    assert np.flatnonzero(_active_set(v, n=1, tol=0.1, scale=1.0)).tolist() == [1, 2]  # by index order: [0, 1]
    assert np.flatnonzero(_active_set(v, n=2, tol=0.1, scale=1.0)).tolist() == [0, 1, 2]
    assert np.flatnonzero(_active_set(v, n=1, tol=0.01, scale=1.0)).tolist() == [2]
