"""Hill's exponents at structural scale (issue 29): :class:`hbjax.HillArnoldi` (shift-invert Arnoldi on the modal
Woodbury form of the Hill operator) against the dense full Hill spectrum of the same point."""

import jax.numpy as jnp
import numpy as np
import pytest

import hbjax as hb
from hbjax._stability._arnoldi import hill_arnoldi_eigs
from hbjax._stability._hill import full_basis, hill_eigen
from hbjax.fourier import embed
from test_condense import model


@pytest.fixture(scope="module")
def branch():
    br = hb.frf(model(0.05), (0.24, 0.32), 3, condense=True, max_points=24)
    assert br.n_points == 24 and br.info.get("condensed") is not None
    return br


def test_exponents_nearest_the_shift_are_the_full_hill_ones(branch):
    """The 2·pairs eigenvalues nearest σ = iω (a slipping and a near-stuck point of a condensed FRF) equal the 2·pairs
    of the dense companion spectrum (hbjax._stability._hill.hill_eigen) nearest σ to 1e-8 (relative to |σ|)."""
    prob = branch.problem
    meth = hb.HillArnoldi(pairs=3).resolved(prob, branch.y)
    basis = full_basis(prob.basis, prob.model, None)
    for i in (3, 20):
        X, om, m = prob.split(jnp.asarray(branch.y[i, :-1]), jnp.asarray(branch.y[i, -1]))
        Xf = embed(prob.basis, basis, X)
        lam, _ = hill_arnoldi_eigs(m, basis, Xf, om, meth.data, 3, 1.0)
        full = np.asarray(hill_eigen(m, basis, Xf, om)[0])
        near = full[np.argsort(np.abs(full - 1j * float(om)))[:6]]
        np.testing.assert_allclose(np.sort_complex(np.asarray(lam)), np.sort_complex(near), rtol=0,
                                   atol=1e-8 * float(om))


def test_stability_with_hill_arnoldi_reports_hill_eigenvalues(branch):
    """hb.stability(method=HillArnoldi) (compiled, vmapped through the callback) at every 4th point: each exponent
    it reports is an eigenvalue of the dense Hill companion matrix there (to 1e-8 |σ|), a conjugate pair each."""
    few = hb.stability(branch, method=hb.HillArnoldi(pairs=2), locate=False)
    lam = np.asarray(few.info["exponents"])
    assert lam.shape == (branch.n_points, 4)
    prob = branch.problem
    basis = full_basis(prob.basis, prob.model, None)
    for i in range(0, branch.n_points, 4):
        X, om, m = prob.split(jnp.asarray(branch.y[i, :-1]), jnp.asarray(branch.y[i, -1]))
        full = np.asarray(hill_eigen(m, basis, embed(prob.basis, basis, X), om)[0])
        assert np.abs(lam[i][:, None] - full[None]).min(axis=1).max() <= 1e-8 * float(om)
        np.testing.assert_allclose(np.sort_complex(lam[i]), np.sort_complex(lam[i].conj()), atol=1e-12)


def test_bad_fields_are_named():
    with pytest.raises(ValueError, match="pairs"):
        hb.HillArnoldi(pairs=0)
    with pytest.raises(ValueError, match="shift"):
        hb.HillArnoldi(shift=float("nan"))
