"""Finite-element models in (issue 29, part 1): hb.Model.from_matrices / from_file, the readers, damping, labels,
and the errors on bad input (raised before anything compiles)."""

import numpy as np
import pytest
import scipy.io
import scipy.linalg as sl
import scipy.sparse as sp

import hbjax as hb


def chain(n, k=1.0, m=1.0):
    """Fixed-free chain of n masses m joined by springs k (tridiagonal K)."""
    K = sp.diags([np.r_[2.0 * np.ones(n - 1), 1.0] * k, -k * np.ones(n - 1), -k * np.ones(n - 1)], [0, 1, -1])
    return sp.identity(n, format="csr") * m, sp.csr_array(K)


def test_sparse_matrices_and_modal_damping():
    M, K = chain(12)
    model = hb.Model.from_matrices(M, K, damping_ratios=0.02, force={"x11": 1.0},
                                   dof_labels=[f"x{i}" for i in range(12)])
    lam, Phi = sl.eigh(K.toarray(), M.toarray())
    modal = Phi.T @ np.asarray(model.C) @ Phi
    # each mode decays with its own ratio: Φᵀ C Φ = diag(2 ζ ω_j), off-diagonals 0
    np.testing.assert_allclose(np.diag(modal), 2 * 0.02 * np.sqrt(lam), rtol=1e-10)
    assert np.abs(modal - np.diag(np.diag(modal))).max() < 1e-12
    assert model.dof("x11") == 11 and float(model.force[11]) == 1.0 and float(np.abs(model.force[:11]).max()) == 0
    np.testing.assert_allclose(np.asarray(model.K), K.toarray(), rtol=0, atol=0)


def test_rayleigh_and_per_mode_ratios():
    M, K = chain(5)
    m = hb.Model.from_matrices(M, K, rayleigh=(0.1, 0.01))
    np.testing.assert_allclose(np.asarray(m.C), 0.1 * M.toarray() + 0.01 * K.toarray(), rtol=1e-15)
    z = np.linspace(0.01, 0.05, 5)
    m = hb.Model.from_matrices(M.toarray(), K.toarray(), damping_ratios=z)
    lam, Phi = sl.eigh(K.toarray(), M.toarray())
    np.testing.assert_allclose(np.diag(Phi.T @ np.asarray(m.C) @ Phi), 2 * z * np.sqrt(lam), rtol=1e-10)


def test_readers_round_trip(tmp_path):
    M, K = chain(6)
    labels = [f"n{i}.ux" for i in range(6)]
    scipy.io.savemat(tmp_path / "beam.mat", {"Mg": M.tocsc(), "Kg": K.toarray(), "dofs": np.array(labels, dtype=object)})
    m = hb.Model.from_file(tmp_path / "beam.mat", M="Mg", K="Kg", dof_labels="dofs", damping_ratios=0.01)
    assert m.dof_labels == tuple(labels)
    np.testing.assert_allclose(np.asarray(m.K), K.toarray(), atol=0)
    np.savez(tmp_path / "beam.npz", M=M.toarray(), K=K.toarray())
    m2 = hb.Model.from_file(tmp_path / "beam.npz")
    np.testing.assert_allclose(np.asarray(m2.M), M.toarray(), atol=0)
    scipy.io.mmwrite(tmp_path / "K.mtx", sp.coo_matrix(K))
    sp.save_npz(tmp_path / "Msp.npz", sp.csr_matrix(M))
    got = hb.io.read_matrices(tmp_path / "K.mtx")["K"]
    assert sp.issparse(got) and np.abs(got.toarray() - K.toarray()).max() == 0
    got = hb.io.read_matrices(tmp_path / "Msp.npz")["Msp"]
    assert sp.issparse(got) and np.abs(got.toarray() - M.toarray()).max() == 0
    with pytest.raises(ValueError, match="names"):
        hb.io.read_matrices(tmp_path / "beam.npz", ["M", "C"])
    with pytest.raises(ValueError, match="path"):
        hb.io.read_matrices(tmp_path / "missing.mat")


@pytest.mark.parametrize("kwargs, match", [
    (dict(M=np.eye(3), K=np.eye(4)), r"K: must be \(3, 3\)"),
    (dict(M=np.eye(3), K=np.eye(3), C=np.ones((2, 2))), r"C: must be \(3, 3\)"),
    (dict(M=np.eye(3), K=np.triu(np.ones((3, 3)))), "K: must be symmetric"),
    (dict(M=np.triu(np.ones((3, 3))), K=np.eye(3)), "M: must be symmetric"),
    (dict(M=np.diag([1.0, 0.0, 1.0]), K=np.eye(3)), "M: must be positive definite"),
    (dict(M=np.eye(3), K=np.eye(3), damping_ratios=[0.1, 0.1]), "damping_ratios"),
    (dict(M=np.eye(3), K=np.eye(3), damping_ratios=-0.1), "damping_ratios"),
    (dict(M=np.eye(3), K=np.eye(3), C=np.eye(3), rayleigh=(0, 1)), "at most one"),
    (dict(M=np.eye(3), K=np.eye(3), force=np.ones(2)), "force"),
    (dict(M=np.eye(3), K=np.eye(3), dof_labels=["a", "a", "b"]), "dof_labels"),
    (dict(M=np.eye(3), K=np.eye(3), force={"q": 1.0}, dof_labels=["a", "b", "c"]), "dof"),
    (dict(M=np.ones((2, 3)), K=np.eye(3)), "M: must be a square"),
])
def test_bad_input_names_the_argument(kwargs, match):
    with pytest.raises(ValueError, match=match):
        hb.Model.from_matrices(**kwargs)
