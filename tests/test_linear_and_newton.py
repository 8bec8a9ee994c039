"""HB of linear systems equals the exact FRF; Newton statuses; implicit gradients vs finite differences."""

import jax
import numpy as np
import pytest

import hbjax as hb


def _two_dof():
    M = np.array([[1.0, 0.0], [0.0, 0.5]])
    K = np.array([[2.0, -1.0], [-1.0, 1.0]])
    C = 0.02 * K + 0.01 * M
    return M, C, K


@pytest.mark.parametrize("H", [1, 2, 7])
@pytest.mark.parametrize("omega", [0.3, 1.0, 1.7, 3.1])
def test_linear_hb_equals_exact_frf(H, omega):
    M, C, K = _two_dof()
    f = np.array([0.7, -0.2])
    fs = np.array([0.1, 0.3])
    model = hb.Model(M, C, K, force=f, force_sin=fs)
    sol = hb.solve(model, omega=omega, harmonics=H)
    # complex amplitude of f cos + fs sin = Re((f - i fs) e^{iωt})
    Xc = np.linalg.solve(K - omega**2 * M + 1j * omega * C, f - 1j * fs)
    Xm = np.asarray(sol.basis.as_matrix(sol.X))
    np.testing.assert_allclose(Xm[sol.basis.cos_row(1)], Xc.real, atol=1e-12)
    np.testing.assert_allclose(Xm[sol.basis.sin_row(1)], -Xc.imag, atol=1e-12)
    others = np.delete(Xm, [sol.basis.cos_row(1), sol.basis.sin_row(1)], axis=0)
    assert np.max(np.abs(others), initial=0.0) < 1e-12
    for dof in (0, 1):
        assert abs(float(sol.harmonic_amplitude(dof, 1)) - abs(Xc[dof])) < 1e-12


def test_newton_reports_non_convergence():
    model = hb.models.duffing(zeta=0.05, gamma=0.5, force=0.1)
    with pytest.warns(RuntimeWarning, match="iteration limit"):
        sol = hb.solve(model, omega=1.1, harmonics=3, options=hb.NewtonOptions(max_iter=2))
    assert int(sol.status) == hb.NewtonStatus.MAX_ITERATIONS
    assert np.all(np.isfinite(sol.X))


def test_newton_evaluation_cap_counts_the_line_search_trials():
    """F(y) = arctan y from y0 = 3: the full Newton step lands at −9.5, where |F| is larger, so the line search
    backtracks. Without a cap Newton reaches the root 0 (to 1e-12); with max_evals = 3 it stops after exactly three
    evaluations of F (counted on the host) with MAX_ITERATIONS, before its second accepted iteration."""
    from hbjax._newton import Newton, newton

    calls = []

    def F(y):
        jax.debug.callback(lambda: calls.append(1))
        return jax.numpy.arctan(y)

    free = jax.jit(lambda y0: newton(F, y0, Newton()))(jax.numpy.array([3.0]))
    jax.effects_barrier()
    assert int(free.status) == hb.RESULTS.CONVERGED and abs(float(free.y[0])) < 1e-12
    assert len(calls) > 3
    calls.clear()
    capped = jax.jit(lambda y0: newton(F, y0, Newton(), max_evals=3))(jax.numpy.array([3.0]))
    jax.effects_barrier()
    assert int(capped.status) == hb.RESULTS.MAX_ITERATIONS and len(calls) == 3
    assert int(capped.iterations) == 1 and float(capped.y[0]) == 3.0


def _upper_branch_solution(force, zeta, omega=1.1, H=5):
    branch = hb.frf(hb.models.duffing(zeta=0.05, gamma=0.5, force=0.1), omega=(0.5, 2.0), harmonics=H)
    amp = branch.harmonic_amplitude(0, 1)
    near = np.where(np.abs(branch.omega - omega) < 0.02)[0]
    guess = branch.X[near[np.argmax(amp[near])]]
    return lambda f, z: hb.solve(hb.models.duffing(zeta=z, gamma=0.5, force=f), omega=omega, harmonics=H,
                                 guess=guess).harmonic_amplitude(0, 1)


def test_implicit_gradient_matches_finite_differences():
    amp = _upper_branch_solution(0.1, 0.05)
    a0 = float(amp(0.1, 0.05))
    assert a0 > 0.7  # on the upper (resonant) branch
    g_f, g_z = jax.grad(amp, argnums=(0, 1))(0.1, 0.05)
    h = 1e-5
    fd_f = (float(amp(0.1 + h, 0.05)) - float(amp(0.1 - h, 0.05))) / (2 * h)
    fd_z = (float(amp(0.1, 0.05 + h)) - float(amp(0.1, 0.05 - h))) / (2 * h)
    assert abs(float(g_f) - fd_f) < 1e-6 * max(1.0, abs(fd_f))
    assert abs(float(g_z) - fd_z) < 1e-6 * max(1.0, abs(fd_z))


def test_gradient_under_jit_and_vmap():
    def a1(force):
        return hb.solve(hb.models.duffing(zeta=0.1, gamma=0.3, force=force), omega=0.8, harmonics=3).harmonic_amplitude(0, 1)

    forces = np.array([0.05, 0.1, 0.2])
    g = jax.jit(jax.vmap(jax.grad(a1)))(forces)
    h = 1e-6
    fd = [(float(a1(f + h)) - float(a1(f - h))) / (2 * h) for f in forces]
    np.testing.assert_allclose(np.asarray(g), fd, rtol=1e-7)
