"""Newton's Krylov option (issue 29, item 5): ``hb.Newton(linear_solver="gmres")``, GMRES with the harmonic-block
preconditioner (:mod:`hbjax._krylov`), against Newton with the direct LU solve on a chain with Jenkins contacts."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import hbjax as hb
from hbjax._newton import newton
from hbjax._residual import hb_residual, make_basis

jax.config.update("jax_enable_x64", True)

KD = 0.5


def chain(n, m):
    """n unit masses and springs (fixed-free), ζ = 1 %, m Jenkins contacts to ground on the last m masses, tip
    force; slip forces small enough that every contact slips near the first resonance."""
    K = 2.0 * np.eye(n) - np.eye(n, k=1) - np.eye(n, k=-1)
    K[-1, -1] = 1.0
    free = hb.Model.from_matrices(np.eye(n), K, damping_ratios=0.01)
    f = np.zeros(n)
    f[-1] = 1.0
    W = np.zeros((m, n))
    W[np.arange(m), np.arange(n - m, n)] = 1.0
    el = hb.elements.jenkins(W, kd=KD, slip_force=0.05 * np.ones(m))
    w1 = float(np.sqrt(np.linalg.eigvalsh(K)[0]))
    return hb.Model(np.eye(n), free.C, K, f, (el,)), w1


@pytest.mark.parametrize("n, m", [(12, 4), (24, 8)])      # 132 unknowns (forward mode); 264 (StructuredFRF)
def test_gmres_newton_matches_direct(n, m):
    model, w1 = chain(n, m)
    omega = 1.1 * w1
    lu = hb.solve(model, omega, 5, condense=False, solver=hb.Newton(linear_solver="lu"), throw=True)
    gm = hb.solve(model, omega, 5, condense=False, solver=hb.Newton(linear_solver="gmres"), throw=True)
    X_lu, X_gm = np.asarray(lu.X).reshape(11, n), np.asarray(gm.X).reshape(11, n)
    # the contacts slip (harmonics 2..5 in their motion): the inter-harmonic coupling GMRES has to resolve is there
    assert np.max(np.abs(X_lu[3:, -m:])) > 1e-3 * np.max(np.abs(X_lu))
    assert np.max(np.abs(X_gm - X_lu)) <= 1e-10 * np.max(np.abs(X_lu))
    basis = make_basis(model, 5)
    r = hb_residual(model, basis, jnp.asarray(X_gm).reshape(-1), omega)
    assert float(jnp.max(jnp.abs(r))) <= 1e-9          # the tip force is 1


def test_gmres_failure_is_a_status_not_nan():
    model, w1 = chain(12, 4)
    with pytest.warns(RuntimeWarning, match="iterative linear solve"):
        s = hb.solve(model, 1.1 * w1, 5, condense=False,
                     solver=hb.Newton(linear_solver="gmres", gmres_restart=1, gmres_max_steps=1))
    assert int(s.status) == hb.RESULTS.LINEAR_SOLVE_FAILED
    assert np.all(np.isfinite(np.asarray(s.X)))


@pytest.mark.parametrize("kw, name", [({"linear_solver": "bicgstab"}, "linear_solver"),
                                      ({"gmres_rtol": 0.0}, "gmres_rtol"),
                                      ({"gmres_restart": 0}, "gmres_restart"),
                                      ({"gmres_max_steps": 1.5}, "gmres_max_steps")])
def test_bad_option_names_the_argument(kw, name):
    with pytest.raises(ValueError, match=name):
        hb.Newton(**kw)


def test_gmres_needs_a_harmonic_problem_and_no_continuation():
    with pytest.raises(ValueError, match="linear_solver"):
        newton(lambda y: y - 1.0, jnp.zeros(3), hb.Newton(linear_solver="gmres"))
    model, w1 = chain(6, 2)
    with pytest.raises(ValueError, match="newton.linear_solver"):
        hb.frf(model, (0.9 * w1, 1.1 * w1), 3, newton=hb.Newton(linear_solver="gmres"))
