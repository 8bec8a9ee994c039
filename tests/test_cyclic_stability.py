"""Stability of the travelling wave per nodal diameter (issue 32): the sector's N Hill problems against the full
assembly's Hill problem, the exact monodromy of the full disk (diffrax variational equations) and time integration.

The case: N = 6 Duffing blades (m = k = 1, c = 0.02, cubic spring 1.0 on each blade), rim springs 0.1 between
neighbours, engine order 2 with force 0.05, H = 7. On the upper branch of the hardening resonance (ω = 1.2) the
travelling wave is stable against perturbations of its own shape (ND 0) but unstable in ND 2, 3, 4: the perturbed
full disk leaves the travelling wave (blades at different amplitudes). At ω = 1.0 it is stable in every ND.
"""

import jax
import numpy as np
import pytest

import hbjax as hb
from hbjax.models import Coupling, cyclic

N, EO, H = 6, 2, 7


@pytest.fixture(scope="module")
def duffing_disk():
    sector = hb.Model(np.eye(1), 0.02 * np.eye(1), np.eye(1), force=[0.05],
                      elements=[hb.elements.cubic_spring([1.0], 1.0)])
    return cyclic(sector, N, Coupling(left=[0], right=[0], stiffness=0.1), engine_order=EO)


def _wave(model, omega, a0):
    """The travelling wave at ω, Newton from a first-harmonic guess of amplitude a0 (picks the branch)."""
    basis = hb._residual.make_basis(model, H)
    guess = np.zeros(basis.n_coef)
    guess[basis.cos_row(1)] = a0
    sol = hb.solve(model, omega, H, guess=guess)
    assert sol.converged
    return sol


def _state(model, sol, omega):
    """Displacements and velocities of every blade at t = 0 (the full disk's state on the orbit)."""
    Xm = np.asarray(model.sectors(sol.X, sol.basis))[..., 0]         # (N, n_rows)
    b = sol.basis
    return (sum(Xm[:, b.cos_row(h)] for h in b.harmonics),
            omega * sum(h * Xm[:, b.sin_row(h)] for h in b.harmonics if h > 0))


def _nearest(a, b):
    """Largest distance from an entry of a to the nearest entry of b and back (multisets as sets)."""
    return max(max(np.min(np.abs(b - z)) for z in a), max(np.min(np.abs(a - z)) for z in b))


@pytest.mark.parametrize("omega, a0, unstable", [(1.2, 0.6, [2, 3, 4]), (1.0, 0.15, [])])
def test_nodal_hill_equals_full_assembly_hill(duffing_disk, omega, a0, unstable):
    """All Hill eigenvalues of the N one-sector problems = those of the full 6-sector Hill matrix to 1e-12, and the
    selected multipliers (2n per ND) = the full assembly's hb.Hill multipliers to 1e-9 (at H = 5 the two selections
    can pick different representatives of one family, equal only to the truncation error, 8e-7 measured)."""
    from hbjax._cyclic.floquet import nodal_jacobians, nodal_spectrum
    from hbjax._stability._hill import full_basis, hill_eigen
    from hbjax.fourier import embed

    m = duffing_disk
    full = m.full()
    sol = _wave(m, omega, a0)
    fsol = hb.solve(full, omega, H, guess=m.expand(sol.X, sol.basis))
    assert fsol.converged
    hb_s, hb_f = full_basis(sol.basis, m), full_basis(fsol.basis, full)
    nodal = jax.jit(lambda X, kappa: nodal_spectrum(m, hb_s, *nodal_jacobians(m, hb_s, X, omega), omega, kappa)[0])
    Xs = embed(sol.basis, hb_s, sol.X)
    lam_nodal = np.concatenate([np.asarray(nodal(Xs, 2 * np.pi * p / N)) for p in range(N)])
    lam_full = np.asarray(jax.jit(lambda X: hill_eigen(full, hb_f, X, omega)[0])(embed(fsol.basis, hb_f, fsol.X)))
    assert lam_nodal.shape == lam_full.shape == (2 * N * (2 * H + 1),)
    assert _nearest(lam_nodal, lam_full) < 1e-12
    fl = hb.floquet(sol, method=hb.models.NodalHill())
    ff = hb.floquet(fsol, method=hb.Hill())
    mu = np.asarray(fl.multipliers)
    assert mu.shape == (2 * N,) and _nearest(mu, np.asarray(ff.multipliers)) < 1e-9
    nd = np.asarray(fl.nodal_diameter)
    assert sorted(set(nd[np.abs(mu) > 1 + 1e-6].tolist())) == unstable
    assert int(fl.n_unstable) == int(ff.n_unstable) and bool(fl.stable) == (not unstable)


def test_nodal_multipliers_equal_exact_monodromy_and_time_integration(duffing_disk):
    """At ω = 1.2 the per-ND multipliers = the eigenvalues of the full disk's monodromy matrix (variational equations
    through diffrax, rtol 1e-11) to 1e-8; the full disk started on the wave (made periodic to 1e-11 by one shooting step) with a 1e-9 perturbation along the dominant
    Floquet vector departs from it at the rate max|μ| per period (periods 5–25, to 1 %), and 200 periods later it is no travelling wave:
    x_{j+1}(t) and x_j(t + T·EO/N) differ by O(1), the blades' peaks by more than 30 %. At ω = 1.0 (stable in every
    ND) a 1e-6 perturbation decays (below 1e-2 of it after 200 periods: the integrator's floor, ~1e-9) and the wave keeps its shape to 1e-8."""
    from hbjax.timeint import smooth

    m, full = duffing_disk, duffing_disk.full()
    for omega, a0, stable in ((1.2, 0.6, False), (1.0, 0.15, True)):
        sol = _wave(m, omega, a0)
        mu = np.asarray(hb.floquet(sol, method=hb.models.NodalHill()).multipliers)
        x0, v0 = _state(m, sol, omega)
        T = 2 * np.pi / omega
        Phi = np.asarray(smooth.monodromy(full, x0[None], v0[None], period=T, omega=omega))[0]
        assert _nearest(mu, np.linalg.eigvals(Phi)) < 1e-8
        # the HB orbit (H = 7) returns to within ~4e-9 after one period: one shooting Newton step on the full disk
        # makes it periodic to round-off, so that the perturbation below is not swamped by that offset
        y0 = np.concatenate([x0, v0])
        y0 = y0 - np.linalg.solve(Phi - np.eye(2 * N), np.asarray(smooth.flow(full, x0[None], v0[None], (0.0, T),
                                                                                  omega=omega)[0])[0] - y0)
        y1 = np.asarray(smooth.flow(full, y0[None, :N], y0[None, N:], (0.0, T), omega=omega)[0])[0]
        assert np.max(np.abs(y1 - y0)) < 1e-11
        x0, v0 = y0[:N], y0[N:]
        K = 200
        lam, V = np.linalg.eig(Phi)
        vk = V[:, np.argmax(np.abs(lam))]
        v = np.real(vk * np.conj(vk[np.argmax(np.abs(vk))]))
        pert = (1e-6 if stable else 1e-9) * v / np.linalg.norm(v)     # along the dominant Floquet vector
        ts = np.concatenate([np.arange(K + 1) * T, K * T + np.arange(1, 3 * N + 1) * T / N])
        tr = smooth.integrate(full, (x0 + pert[:N])[None], (v0 + pert[N:])[None], (0.0, ts[-1]), ts=ts, omega=omega)
        x, xd = np.asarray(tr.x[0]), np.asarray(tr.v[0])
        dev = np.linalg.norm(np.concatenate([x[: K + 1] - x0, xd[: K + 1] - v0], 1), axis=1)  # stroboscopic, state
        last = x[K:]                                                 # 3 periods sampled N times each
        shape_err = np.max(np.abs(np.roll(last[: 2 * N + 1], -1, axis=1) - last[EO: EO + 2 * N + 1]))
        peaks = np.max(np.abs(last), axis=0)
        if stable:
            assert np.max(np.abs(mu)) < 1 and dev[-1] < 1e-2 * dev[0] and np.all(np.diff(dev[:101:20]) < 0)
            assert shape_err < 1e-8 * np.max(peaks)
        else:
            rate = (dev[25] / dev[5]) ** (1 / 20)
            assert abs(rate / np.max(np.abs(mu)) - 1) < 0.01 and dev[25] < 1e-4
            assert shape_err > 0.3 * np.max(peaks) and np.min(peaks) < 0.7 * np.max(peaks)


def test_stability_on_a_cyclic_branch_gives_the_verdict_per_nodal_diameter(duffing_disk):
    """hb.stability on a tuned cyclic branch uses the per-ND Hill problems (info["n_unstable_by_nd"], (n, N));
    their ND 0 = the plain hb.Hill of the sector's travelling-wave problem (its own HB Jacobian, an independent
    path through the travelling-wave element) to 1e-10, and the wave loses stability in some ND ≠ 0 on the upper
    branch while ND 0 stays stable up to the fold."""
    m = duffing_disk
    br = hb.frf(m, (1.0, 1.3), 3, max_points=40)
    st = hb.stability(br, locate=False)
    assert isinstance(st.info["floquet_method"], hb.models.NodalHill)
    nu = st.info["n_unstable_by_nd"]
    assert nu.shape == (br.n_points, N)
    mu = np.asarray(st.multipliers).reshape(br.n_points, N, 2)
    nd0 = hb.stability(br, method=hb.Hill(), locate=False)
    for i in range(br.n_points):
        assert _nearest(mu[i, 0], np.asarray(nd0.multipliers[i])) < 1e-10
    assert np.array_equal(nu[:, 0] > 0, ~np.asarray(nd0.stable))
    upper = np.flatnonzero((nu[:, 0] == 0) & (nu[:, 1:].sum(1) > 0))
    assert upper.size >= 3 and np.all(br.harmonic_amplitude(dof=0)[upper] > 0.2)


@pytest.mark.slow
def test_nodal_hill_with_friction_dampers_equals_full_assembly_hill():
    """The bladed disk with slipping under-platform dampers (N = 6, EO = 2, force 0.05, H = 3, ω = 0.80 and 0.86):
    the per-ND Hill multipliers (Jenkins contacts across the interface) = the full assembly's hb.Hill multipliers to
    1e-12 (measured 8e-14). (Hill's multipliers are approximate for hysteresis; this checks the reduction only.)"""
    m = hb.models.bladed_disk(n_sectors=6, engine_order=2, force=0.05)
    full = m.full()
    for omega in (0.80, 0.86):
        sol = hb.solve(m, omega, 3)
        fsol = hb.solve(full, omega, 3, guess=m.expand(sol.X, sol.basis))
        assert sol.converged and fsol.converged
        mu = np.asarray(hb.floquet(sol, method=hb.models.NodalHill()).multipliers)
        assert mu.shape == (2 * 3 * 6,)
        assert _nearest(mu, np.asarray(hb.floquet(fsol, method=hb.Hill()).multipliers)) < 1e-12
