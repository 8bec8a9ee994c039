"""The 3-D friction contact (two tangential directions, a circular Coulomb cone, AFT; issue 30): coefficients vs
an independent sample-by-sample march of the steady loop (2^16 samples, period after period until the slider
repeats; tests/contact_reference.py) for motions that slip in the plane, open and re-close, the element on the same
2^16 samples (the radial return map is first order in the sample step where the slip turns in the plane:
measured 2.3e-5 of the largest coefficient at 2^14 samples for the closed case, O(1/N_s)); the motion along one
tangential direction = the 2-D contact to 1e-10; Jacobian vs central differences; bad input."""

import inspect

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from contact_reference import march_loop_3d
from test_contact import N_REF, motion, project, rows

import hbjax as hb
from hbjax.fourier import HarmonicBasis

BASIS = HarmonicBasis(tuple(range(6)), 3, 64)
WT = np.array([[1.0, -0.5, 0.2], [0.1, 0.4, 1.0]])          # the two tangential directions
WN = np.array([0.3, 1.0, -0.2])
FF = jax.jit(lambda e, X: e.fourier_force(BASIS, X, X, 1.0))
LIFT = jax.jit(lambda e, X: e.liftoff_fraction(BASIS, X))


def reference_force(X, kt, kn, mu, n0):
    x = rows(BASIS) @ np.asarray(X)
    ut, N = x @ WT.T, np.maximum(n0 + kn * (x @ WN), 0.0)
    at = lambda th: rows(BASIS, np.atleast_1d(th)) @ np.asarray(X)
    T = march_loop_3d(ut, N, kt, mu, recontact=(lambda th: n0 + kn * float((at(th) @ WN)[0]),
                                                lambda th: (at(th) @ WT.T)[0]))
    return project(BASIS, T) @ WT + np.outer(project(BASIS, N), WN), np.mean(N <= 0)


# (seed, mu, n0): slip in the plane, closed; open 30 % of the period and re-closed; open 7 %
CASES = [(0, 0.3, 2.0), pytest.param(1, 0.3, -1.0, marks=pytest.mark.slow), pytest.param(1, 0.5, -0.5, marks=pytest.mark.slow)]


@pytest.mark.parametrize("seed,mu,n0", CASES)
def test_equals_sequential_march(seed, mu, n0):
    X = motion(seed, BASIS)
    e = hb.elements.contact3d(WT, WN, kt=2.0, kn=1.5, mu=mu, n0=n0, n_samples=N_REF)
    ref, open_frac = reference_force(X, 2.0, 1.5, mu, n0)
    F = np.asarray(FF(e, X))
    assert np.abs(F - ref).max() <= 1e-6 * np.abs(ref).max()
    assert abs(float(LIFT(e, X)) - open_frac) <= 8 / N_REF
    assert (abs(float(LIFT(e, X))) <= 1e-15) if n0 == 2.0 else (0.05 < float(LIFT(e, X)) < 0.35)


def _aft():
    """The 2-D contact's sampled loop (its ``method="aft"`` if it has exact transition angles as the default)."""
    return {"method": "aft"} if "method" in inspect.signature(hb.elements.contact).parameters else {}


@pytest.mark.parametrize("seed,mu,n0", [(0, 0.3, 2.0), (1, 0.3, 0.3), (4, 50.0, 2.0), (2, 0.3, -5.0)])
def test_motion_along_one_direction_equals_2d_contact(seed, mu, n0):
    """The third DOF carries the second tangential direction and does not move: the 3-D contact is the 2-D one
    (slip, lift-off, full stick, always open)."""
    b2 = HarmonicBasis(BASIS.harmonics, 2, 64)
    X2 = motion(seed, b2)
    X = jnp.concatenate([X2, jnp.zeros((X2.shape[0], 1))], 1)
    e3 = hb.elements.contact3d([[1.0, -0.5, 0.0], [0.0, 0.0, 1.0]], [0.3, 1.0, 0.0], kt=2.0, kn=1.5, mu=mu, n0=n0)
    e2 = hb.elements.contact([1.0, -0.5], [0.3, 1.0], kt=2.0, kn=1.5, mu=mu, n0=n0, **_aft())
    F2 = np.asarray(e2.fourier_force(b2, X2, X2, 1.0))
    F3 = np.asarray(FF(e3, X))
    assert np.abs(F3[:, :2] - F2).max() <= 1e-10 * np.abs(F2).max() and np.abs(F3[:, 2]).max() == 0


@pytest.mark.slow
def test_several_contacts_equal_single_elements():
    """Two contacts in one element (one closed and slipping in the plane, one that opens) = the two single elements
    summed, to 1e-12 of the largest coefficient (the vectorised return map treats the contacts independently)."""
    X = motion(1, BASIS)
    WT2 = np.array([[[0.2, 1.0, -0.3], [1.0, 0.0, 0.5]], [[1.0, -0.5, 0.2], [0.1, 0.4, 1.0]]])
    WN2 = np.array([[1.0, 0.1, 0.0], [0.3, 1.0, -0.2]])
    kw = dict(kt=[2.0, 1.2], kn=[1.5, 3.0], mu=[0.3, 0.6], n0=[2.0, -1.0], n_samples=512)
    both = np.asarray(FF(hb.elements.contact3d(WT2, WN2, **kw), X))
    single = sum(np.asarray(FF(hb.elements.contact3d(WT2[i], WN2[i], **{k: v[i] for k, v in kw.items()
                                                                         if k != "n_samples"}, n_samples=512), X))
                 for i in range(2))
    assert np.abs(both - single).max() <= 1e-12 * np.abs(single).max()


@pytest.mark.slow
def test_jacobian_equals_central_differences():
    X = motion(1, BASIS)
    e = hb.elements.contact3d(WT, WN, kt=2.0, kn=1.5, mu=0.3, n0=-1.0)       # default sampling
    assert 0.01 < float(LIFT(e, X)) < 0.9
    J = np.asarray(jax.jit(jax.jacfwd(lambda Y: e.fourier_force(BASIS, Y, Y, 1.0)))(X)).reshape(X.size, X.size)
    h = 1e-6
    steps = jnp.eye(X.size).reshape((X.size,) + X.shape) * h
    Fd = jax.jit(jax.vmap(lambda d: FF(e, X + d) - FF(e, X - d)))(steps)
    Jfd = np.asarray(Fd).reshape(X.size, X.size).T / (2 * h)
    assert np.abs(J - Jfd).max() <= 1e-6 * np.abs(Jfd).max()


@pytest.mark.parametrize("kwargs,name", [
    (dict(kn=0.0), "kn"), (dict(kt=-1.0), "kt"), (dict(mu=-0.1), "mu"), (dict(n0=np.inf), "n0"),
    (dict(w_t=[[1.0, 0.0, 0.0]]), "w_t"), (dict(w_t=[[1.0, 0.0, 0.0], [2.0, 0.0, 0.0]]), "w_t"),
    (dict(w_n=[1.0, 0.0]), "w_n"), (dict(w_n=[0.0, 0.0, 0.0]), "w_n"), (dict(n_samples=8), "n_samples"),
    (dict(max_periods=1), "max_periods"), (dict(mu=[0.1, 0.2]), "mu")])
def test_bad_input(kwargs, name):
    args = dict(w_t=[[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], w_n=[0.0, 0.0, 1.0], kt=1.0, kn=1.0, mu=0.3, n0=1.0) | kwargs
    with pytest.raises(ValueError, match=name):
        hb.elements.contact3d(args.pop("w_t"), args.pop("w_n"), **args)
