"""Cyclic models and the bladed disk (issue 32): assembly, bad input, nodal diameters, the travelling-wave sector.

References are independent of the code under test: the full assembly's matrices written out blade by blade, dense
eigenvalues and complex solves of the full assembly (NumPy), full N-sector HB solves.
"""

import numpy as np
import pytest

import hbjax as hb
from hbjax.models import Coupling, cyclic
from hbjax.models.bladed_disk import DISK, PLATFORM, TIP

N, EO = 24, 3


@pytest.fixture(scope="module")
def disk():
    return hb.models.bladed_disk(n_sectors=N, engine_order=EO)


def _full_by_hand(p, n, eo=EO):
    """The bladed disk's full K (stuck dampers), M and f_c, f_s from the equations of the module notes, blade by blade."""
    K = np.zeros((3 * n, 3 * n))
    M = np.zeros((3 * n, 3 * n))
    fc, fs = np.zeros(3 * n), np.zeros(3 * n)

    def spring(i, j, k):
        K[i, i] += k
        K[j, j] += k
        K[i, j] -= k
        K[j, i] -= k

    for j in range(n):
        d, q, b = 3 * j + DISK, 3 * j + PLATFORM, 3 * j + TIP
        dn, qn = 3 * ((j + 1) % n) + DISK, 3 * ((j + 1) % n) + PLATFORM
        M[d, d], M[q, q], M[b, b] = p["m_disk"], p["m_platform"], p["m_blade"]
        K[d, d] += p["k_ground"]
        spring(d, q, p["k_root"])
        spring(q, b, p["k_blade"])
        spring(d, dn, p["k_coupling"])
        spring(q, qn, p["k_contact"])          # stuck damper
        fc[b] = p["force"] * np.cos(2 * np.pi * eo * j / n)
        fs[b] = -p["force"] * np.sin(2 * np.pi * eo * j / n)
    return K, M, fc, fs


def test_bladed_disk_names_and_full_assembly(disk):
    assert disk.tuned and disk.n_sector_dofs == 3 and disk.blade_tip == TIP and disk.n_dof == 3
    full = disk.full()
    assert type(full) is hb.Model and full.n_dof == 3 * N
    p = {k: float(v) for k, v in disk.params.items()}
    K, M, fc, fs = _full_by_hand(p, N)
    from hbjax._cyclic.linear import full_tangent

    Kt, Ct = full_tangent(full, "stuck")
    assert np.max(np.abs(Kt - K)) < 1e-12 and np.max(np.abs(np.asarray(full.M) - M)) == 0
    K0 = K.copy()
    for j in range(N):                          # C = 2ζ K without the contacts
        q, qn = 3 * j + PLATFORM, 3 * ((j + 1) % N) + PLATFORM
        K0[[q, q, qn, qn], [q, qn, q, qn]] -= p["k_contact"] * np.array([1, -1, -1, 1])
    assert np.max(np.abs(np.asarray(full.C) - 2 * p["zeta"] * K0)) < 1e-15
    assert np.max(np.abs(np.asarray(full.K) - K0)) < 1e-12
    assert np.max(np.abs(np.asarray(full.force) - fc)) < 1e-15 and np.max(np.abs(np.asarray(full.force_sin) - fs)) < 1e-15


def test_zzenf_equals_full_eigenvalues(disk):
    """Frequencies by nodal diameter = the eigenvalues of the full assembly (stuck dampers and free), to 1e-10."""
    p = {k: float(v) for k, v in disk.params.items()}
    K, M, _, _ = _full_by_hand(p, N)
    for dampers, Kf in (("stuck", K), ("free", np.asarray(disk.full().K))):
        zz = disk.frequencies(dampers)
        assert zz.shape == (N, 3)
        ref = np.sqrt(np.linalg.eigvalsh(np.diag(1 / np.sqrt(np.diag(M))) @ Kf @ np.diag(1 / np.sqrt(np.diag(M)))))
        assert np.max(np.abs(np.sort(zz.ravel()) - ref)) < 1e-10
        for k in range(1, N // 2):               # k and N - k: the same frequencies (travelling-wave pairs)
            assert np.max(np.abs(zz[k] - zz[N - k])) < 1e-12


def test_linear_sector_equals_block_circulant_solve(disk):
    """Dampers stuck: the one-sector HB solve = the exact complex solve of the full assembly, to 1e-12 (relative)."""
    p = {k: float(v) for k, v in disk.params.items()}
    K, M, fc, fs = _full_by_hand(p, N)
    full = disk.full()
    C = np.asarray(full.C)
    stuck = disk.with_params(mu=1e6)             # the contacts never slip at this force
    for w in (0.80, 0.8438, 0.9):
        x = np.linalg.solve(K + 1j * w * C - w * w * M, fc - 1j * fs)
        sol = hb.solve(stuck, w, 3)
        Xm = np.asarray(disk.sectors(sol.X, sol.basis))          # (N, n_rows, 3)
        ref = np.zeros_like(Xm)
        ref[:, 1], ref[:, 2] = x.real.reshape(N, 3), -x.imag.reshape(N, 3)
        assert np.max(np.abs(Xm - ref)) < 1e-12 * np.max(np.abs(x))
        tw = disk.linear_response(w)[0]         # the block-circulant (nodal-diameter EO) solve
        assert np.max(np.abs(tw - x[:3])) < 1e-12 * np.max(np.abs(x))


def test_travelling_wave_solve_equals_full_solve_small():
    """With slipping dampers (N = 6, EO = 2, H = 3): the sector's solution rotated = the full HB solve, to 1e-10."""
    m = hb.models.bladed_disk(n_sectors=6, engine_order=2, force=0.05)
    full = m.full()
    for w in (0.75, 0.86, 0.95):
        s = hb.solve(m, w, 3)
        f = hb.solve(full, w, 3)
        assert s.converged and f.converged
        Xs = m.expand(s.X, s.basis)
        assert np.max(np.abs(Xs - np.asarray(f.X))) < 1e-10 * np.max(np.abs(np.asarray(f.X)))


def test_bad_input():
    with pytest.raises(ValueError, match="aliasing"):
        hb.models.bladed_disk(n_sectors=24, engine_order=27)
    with pytest.raises(ValueError, match="0..N-1"):
        hb.models.bladed_disk(n_sectors=24, engine_order=-1)
    with pytest.raises(ValueError, match="N >= 3"):
        hb.models.bladed_disk(n_sectors=2, engine_order=1)
    with pytest.raises(ValueError, match="match one to one"):
        Coupling(left=[0, 1], right=[0])
    sector = hb.Model(np.eye(2), 0.01 * np.eye(2), np.eye(2), force=[1.0, 0.0])
    with pytest.raises(ValueError, match="sector DOFs 0..1"):
        cyclic(sector, 6, Coupling(left=[2], right=[0], stiffness=1.0))
    with pytest.raises(ValueError, match="length 2 n_i = 2"):
        Coupling(left=[0], right=[1], elements=[hb.elements.jenkins([1.0, 0.0, -1.0], kd=1.0, slip_force=1.0)])
    with pytest.raises(ValueError, match=r"shape \(6,\)"):
        cyclic(sector, 6, Coupling(left=[0], right=[0], stiffness=1.0), mistuning=np.zeros(5))
    with pytest.raises(ValueError, match="unknown parameter"):
        hb.models.bladed_disk(kb=1.0)


def test_mistuning_forms():
    m = hb.models.bladed_disk(n_sectors=6, engine_order=1, mistuning=("normal", 0.05, 3))
    d = np.random.default_rng(3).normal(0.0, 0.05, 6)
    assert not m.tuned and m.n_dof == 18
    mv = hb.models.bladed_disk(n_sectors=6, engine_order=1, mistuning=d)
    assert np.max(np.abs(np.asarray(m.K) - np.asarray(mv.K))) == 0
    t = hb.models.bladed_disk(n_sectors=6, engine_order=1).full()
    dK = np.asarray(m.K) - np.asarray(t.K)
    for j in range(6):                           # blade j's airfoil spring scaled by 1 + δ_j
        q, b = 3 * j + PLATFORM, 3 * j + TIP
        np.testing.assert_allclose(dK[np.ix_([q, b], [q, b])], d[j] * np.array([[1, -1], [-1, 1]]), atol=1e-15)
    assert np.count_nonzero(np.abs(dK) > 1e-15) == 4 * 6


def test_travelling_wave_frf_equals_full_24_sector_hb(disk):
    """N = 24, EO = 3, slipping dampers, H = 3: the one-sector FRF = the full 24-sector HB solution at the same points,
    to 1e-10 (relative to the largest coefficient), and the dampers do slip (the response is not the stuck one)."""
    br = hb.frf(disk, (0.76, 0.90), 3, max_points=30)
    assert br.n_points >= 10
    full = disk.full()
    basis = hb._residual.make_basis(disk, 3)
    stuck = np.abs(disk.linear_response(br.omega)[:, TIP])
    tip = br.harmonic_amplitude(dof=TIP)
    assert np.max(np.abs(tip - stuck) / stuck) > 0.1
    for i in np.linspace(0, br.n_points - 1, 5).astype(int):
        f = hb.solve(full, float(br.omega[i]), 3)
        assert f.converged
        Xs = disk.expand(np.asarray(br.X[i]), basis)
        assert np.max(np.abs(Xs - np.asarray(f.X))) < 1e-10 * np.max(np.abs(Xs))


def test_zzenf_closed_form(disk):
    """The ZZENF diagram = the roots λ = ω² of the sector's characteristic cubic by nodal diameter k, written out:
    det(K(κ) − λM) = (a − λm_d)[(b − λm_p)(k_b − λm_b) − k_b²] − k_r²(k_b − λm_b), κ = 2πk/N,
    a = k_g + k_r + 2k_c(1 − cos κ), b = k_r + k_b + 2k_t(1 − cos κ) (dampers stuck; k_t = 0 free), to 1e-10."""
    p = {k: float(v) for k, v in disk.params.items()}
    P = np.polynomial.polynomial
    for dampers, kt in (("stuck", p["k_contact"]), ("free", 0.0)):
        zz = disk.frequencies(dampers)
        for k in range(N):
            c = 1 - np.cos(2 * np.pi * k / N)
            a = p["k_ground"] + p["k_root"] + 2 * p["k_coupling"] * c
            b = p["k_root"] + p["k_blade"] + 2 * kt * c
            lin = lambda s, m: np.array([s, -m])                 # s − λm, coefficients in ascending powers of λ
            char = P.polysub(P.polymul(lin(a, p["m_disk"]), P.polysub(P.polymul(lin(b, p["m_platform"]),
                             lin(p["k_blade"], p["m_blade"])), [p["k_blade"] ** 2])),
                             P.polymul([p["k_root"] ** 2], lin(p["k_blade"], p["m_blade"])))
            lam = np.sort(P.polyroots(char).real)
            assert np.max(np.abs(zz[k] - np.sqrt(lam))) < 1e-10
    # the lowest family rises with the nodal diameter up to k = N/2 (the rim stiffens it), below the blade alone (1)
    low = disk.frequencies("stuck")[: N // 2 + 1, 0]
    assert np.all(np.diff(low) > 0) and np.all(low < 1.0)


def test_travelling_wave_gradient_equals_full_disk_and_finite_differences():
    """d(blade-tip first harmonic)/d(contact stiffness) at ω = 0.86, slipping dampers (N = 6, EO = 2, H = 3): jax.grad
    through the one-sector solve = jax.grad through the full 6-sector solve to 1e-12, and = central differences
    (h = 1e-5, error O(h²)) to 1e-6 relative."""
    import jax

    disk6 = hb.models.bladed_disk(n_sectors=6, engine_order=2, force=0.05)

    def tip(kc, full=False):
        m = disk6.with_params(k_contact=kc)
        s = hb.solve(m.full() if full else m, 0.86, 3)
        return s.basis.harmonic_amplitude(s.X, TIP, 1)

    g_sector, g_full = float(jax.grad(tip)(2.0)), float(jax.grad(lambda k: tip(k, True))(2.0))
    fd = (float(tip(2.0 + 1e-5)) - float(tip(2.0 - 1e-5))) / 2e-5
    assert abs(g_sector - g_full) < 1e-12 * abs(g_full)
    assert abs(g_sector - fd) < 1e-6 * abs(fd) and abs(g_sector) > 1e-4
