"""hb.reduce (issue 29, part 2): Craig–Bampton and modal truncation with residual flexibility, against the full
model's eigenfrequencies (scipy.linalg.eigh), its static response (a dense solve) and, with every interior mode
kept, its harmonic-balance solution with a friction contact."""

import numpy as np
import pytest
import scipy.linalg as sl

import hbjax as hb


def chain(n, k=1.0):
    K = np.diag(np.r_[2.0 * np.ones(n - 1), 1.0]) * k - np.diag(np.ones(n - 1), 1) * k - np.diag(np.ones(n - 1), -1) * k
    M = np.diag(1.0 + 0.3 * np.sin(np.arange(n)))       # uneven masses: no special symmetry
    return M, K


N = 40
BOUNDARY = [30, 35, 39]


def test_craig_bampton_frequencies_and_static_response():
    M, K = chain(N)
    full = np.sqrt(sl.eigh(K, M, eigvals_only=True))
    red = hb.reduce.craig_bampton(M, K, BOUNDARY, 12)
    assert red.n_dof == 15 and red.dof_labels[:3] == ("x30", "x35", "x39")
    wr = np.sqrt(sl.eigh(np.asarray(red.K), np.asarray(red.M), eigvals_only=True))
    # Rayleigh–Ritz: upper bounds, close for the lowest modes
    assert np.all(wr[:5] >= full[:5] * (1 - 1e-12))
    np.testing.assert_allclose(wr[:5], full[:5], rtol=1e-3)
    more = hb.reduce.craig_bampton(M, K, BOUNDARY, 24)
    wm = np.sqrt(sl.eigh(np.asarray(more.K), np.asarray(more.M), eigvals_only=True))
    assert np.all(np.abs(wm[:5] / full[:5] - 1) < np.abs(wr[:5] / full[:5] - 1))      # converging
    # static response to boundary loads: exact
    f = np.zeros(N)
    f[BOUNDARY] = [1.0, -0.5, 2.0]
    x = np.linalg.solve(K, f)
    q = np.linalg.solve(np.asarray(red.K), np.asarray(red.recovery).T @ f)
    np.testing.assert_allclose(np.asarray(red.recovery) @ q, x, rtol=1e-11, atol=1e-11 * np.abs(x).max())
    # every interior mode kept: an exact change of coordinates
    exact = hb.reduce.craig_bampton(M, K, BOUNDARY, N - 3)
    we = np.sqrt(sl.eigh(np.asarray(exact.K), np.asarray(exact.M), eigvals_only=True))
    np.testing.assert_allclose(we, full, rtol=1e-10)


def test_modal_truncation_residual_flexibility():
    M, K = chain(N)
    full = np.sqrt(sl.eigh(K, M, eigvals_only=True))
    red = hb.reduce.modal_truncation(M, K, 6, residual=BOUNDARY)
    T = np.asarray(red.recovery)
    f = np.zeros(N)
    f[BOUNDARY] = [0.3, 1.0, -1.0]
    x = np.linalg.solve(K, f)
    q = np.linalg.solve(np.asarray(red.K), T.T @ f)
    np.testing.assert_allclose(T @ q, x, rtol=1e-10, atol=1e-10 * np.abs(x).max())
    wr = np.sqrt(sl.eigh(np.asarray(red.K), np.asarray(red.M), eigvals_only=True))
    np.testing.assert_allclose(wr[:6], full[:6], rtol=1e-10)     # the kept modes are exact
    # without residual flexibility the static response at the loads is wrong by the truncated modes' share
    plain = hb.reduce.modal_truncation(M, K, 6)
    qp = np.linalg.solve(np.asarray(plain.K), np.asarray(plain.recovery).T @ f)
    assert np.abs(np.asarray(plain.recovery) @ qp - x)[BOUNDARY].max() > 1e-3 * np.abs(x).max()


def test_reduced_model_solves_like_the_full_one():
    """All interior modes kept: the reduced HB solution, recovered, is the full one (to Newton's tolerance)."""
    n = 12
    M, K = chain(n)
    w = np.zeros(n)
    w[-1] = 1.0
    f = np.zeros(n)
    f[-1] = 0.2
    contact = hb.elements.jenkins(w, kd=1.0, slip_force=0.05)
    full = hb.Model.from_matrices(M, K, damping_ratios=0.02, force=f, elements=[contact])
    red = hb.reduce.craig_bampton(M, K, [n - 1], n - 1, C=full.C, force=f, elements=[contact])
    s_full = hb.solve(full, 0.3, 3)
    s_red = hb.solve(red, 0.3, 3)
    assert bool(s_full.converged) and bool(s_red.converged)
    Xf = np.asarray(s_full.X)
    np.testing.assert_allclose(np.asarray(red.recover(s_red.X)), Xf, atol=1e-9 * np.abs(Xf).max())


@pytest.mark.parametrize("call, match", [
    (lambda M, K: hb.reduce.craig_bampton(M, K, [3, 50], 4), r"boundary: index 50 out of range"),
    (lambda M, K: hb.reduce.craig_bampton(M, K, [3, 3], 4), "boundary: DOFs must be distinct"),
    (lambda M, K: hb.reduce.craig_bampton(M, K, [3], 40), "n_modes: 40 modes requested"),
    (lambda M, K: hb.reduce.modal_truncation(M, K, 41), "n_modes: 41 modes requested"),
    (lambda M, K: hb.reduce.craig_bampton(M, K[:5, :5], [3], 4), r"K: must be \(40, 40\)"),
    (lambda M, K: hb.reduce.craig_bampton(M, K + np.triu(K, 1), [3], 4), "K: must be symmetric"),
    (lambda M, K: hb.reduce.modal_truncation(M, K - np.diag(np.r_[np.zeros(N - 1), 1.0]), 3, residual=[2]),
     "K: residual flexibility needs a positive definite K"),
])
def test_bad_input(call, match):
    M, K = chain(N)
    with pytest.raises(ValueError, match=match):
        call(M, K)
