"""Default starts that know the contact (issue 30, item 5; hbjax._solve).

References: the stuck linear response in closed form (a Griffin damper that sticks all period is the linear
oscillator of stiffness k + k_d), the peer NLvib's own start for its example 07 (the linear response of
K + Σ k_d w wᵀ), and the count of start failures of the former free linear start on the same family.
"""

import jax.numpy as jnp
import numpy as np
import pytest

import hbjax as hb
from hbjax._continuation import continue_branch
from hbjax._problem import problem_for
from hbjax._residual import make_basis
from hbjax._solve import linear_guess
from hbjax._continuation._start import start_point
from hbjax._solve import element_tangent


def _unilateral(u, v, p):
    return p[0] * jnp.maximum(u - p[1], 0.0)


def nlvib_example_07():
    """NLvib example 07: a chain of three unit masses (springs 1, dampers 0.02), two Jenkins contacts
    (k_d = 20, μN = 1) on x1 and x2 − x1, cubic springs on x2 and x3 − x2, a unilateral spring (k = 1, gap 0.25)
    on x3, unit force on x2."""
    K = np.array([[2.0, -1, 0], [-1, 2, -1], [0, -1, 2]])
    els = [hb.elements.jenkins(w=[1, 0, 0], kd=20.0, slip_force=1.0),
           hb.elements.jenkins(w=[-1, 1, 0], kd=20.0, slip_force=1.0),
           hb.elements.cubic_spring(w=[0, 1, 0], k=1.0), hb.elements.cubic_spring(w=[0, -1, 1], k=1.0),
           hb.elements.custom([0, 0, 1], _unilateral, params=jnp.array([1.0, 0.25]))]
    return hb.Model(M=np.eye(3), C=0.02 * K, K=K, force=[0, 1.0, 0], elements=els)


def test_stuck_tangents_of_the_elements():
    """Jenkins: Σ k_d w wᵀ (NLvib's dKfric of example 07); polynomial: its linear terms; a custom element: the
    first-harmonic Jacobian at a tiny motion (zero for a unilateral spring with a positive gap)."""
    m = nlvib_example_07()
    W1, W2 = np.array([1.0, 0, 0]), np.array([-1.0, 1, 0])
    Ke, Ce = element_tangent(m)
    np.testing.assert_allclose(Ke, 20 * (np.outer(W1, W1) + np.outer(W2, W2)), atol=1e-12)
    np.testing.assert_allclose(Ce, 0.0, atol=1e-12)
    p = hb.elements.Polynomial([1.0, -1.0], x_coeffs=(0.0, 3.0, 0.0, 1.0), v_coeffs=(0.0, 0.5))
    K2, C2 = p.stuck_tangent(2)
    np.testing.assert_allclose(K2, 3.0 * np.array([[1, -1], [-1, 1]]), atol=0)
    np.testing.assert_allclose(C2, 0.5 * np.array([[1, -1], [-1, 1]]), atol=0)
    # a custom linear spring with an interference (gap -1: always closed): k wwᵀ from the linearisation
    m2 = hb.Model(M=np.eye(2), C=0.1 * np.eye(2), K=np.eye(2), force=[1.0, 0],
                  elements=[hb.elements.custom([1.0, 0], _unilateral, params=jnp.array([2.0, -1.0]))])
    np.testing.assert_allclose(element_tangent(m2)[0], [[2.0, 0], [0, 0]], atol=1e-9)


def test_nlvib_example_07_default_start():
    """The default start at Ω = 0.5 (H = 7) converges (it failed from the free linear guess: issue 30) on the
    stuck linear response: both contacts stick, so the motion of x1, x2 is within 1 % of NLvib's start (the
    linear response of K + dKfric; the cubic springs make the difference)."""
    m = nlvib_example_07()
    sol = hb.solve(m, 0.5, 7)
    assert sol.status == hb.RESULTS.CONVERGED
    K = np.asarray(m.K) + np.asarray(element_tangent(m)[0])
    q = np.linalg.solve(K - 0.25 * np.eye(3) + 0.5j * 0.02 * np.asarray(m.K), [0, 1.0, 0])
    amp = np.array([sol.harmonic_amplitude(dof=i, h=1) for i in range(3)])
    np.testing.assert_allclose(amp[:2], np.abs(q[:2]), rtol=1e-2)
    br = hb.frf(m, (0.5, 2.0), 7, max_points=3)
    assert br.status != hb.RESULTS.START_FAILED and br.info["start"]["method"] == "stuck linear"


def _griffin_family(n=100, seed=30):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        p = dict(kd_over_k=rng.uniform(0.5, 6), zeta=rng.uniform(0.01, 0.1), beta=rng.uniform(0.3, 4),
                 eta=rng.uniform(0, 0.95), delta=rng.uniform(0, 2 * np.pi))
        yield p, rng.uniform(0.2, 0.8)


def test_griffin_family_starts():
    """100 random Griffin dampers at H = 7 from a random start frequency in 0.2..0.8: 0 start failures of
    hb.frf (the former free linear start fails on those that stick: counted); a damper that sticks all period
    starts exactly on the closed-form stuck response."""
    old = new = stuck_checked = 0
    for p, w0 in _griffin_family():
        m = hb.models.griffin(**p)
        b = make_basis(m, 7)
        free = continue_branch(problem_for(m, b, "omega"), np.append(linear_guess(m, b, w0), w0), (w0, 3.0),
                               max_points=2, warn=False)
        old += free.status == hb.RESULTS.START_FAILED
        X, info = start_point(m, b, w0)
        assert X is not None, (p, w0, info)
        br = hb.frf(m, (w0, 3.0), 7, max_points=2, warn=False)
        new += br.status == hb.RESULTS.START_FAILED
        # closed form of the stuck damper: v = Im(e^{iωt} / (1 + k_d − ω² + 2iζω))
        q = 1.0 / (1 + p["kd_over_k"] - w0**2 + 2j * p["zeta"] * w0)
        if p["kd_over_k"] * abs(q) < 0.9 * p["beta"] * (1 - p["eta"]):   # |T| below the slip force all period
            np.testing.assert_allclose(X[1:3], [np.imag(q), np.real(q)], rtol=1e-9, atol=1e-12)
            stuck_checked += 1
    assert new == 0
    assert old >= 3 and stuck_checked >= 10, (old, stuck_checked)


@pytest.mark.slow
def test_griffin_family_frfs_reach_their_bound():
    for p, w0 in _griffin_family():
        br = hb.frf(hb.models.griffin(**p), (w0, 3.0), 7, warn=False)
        assert br.status == hb.RESULTS.REACHED_BOUND, (p, w0, br.status)
