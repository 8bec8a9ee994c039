"""The continuation engine on real parameters: chunks, scaled steps, lane reports, events not jumped."""

import warnings

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import hbjax as hb
from hbjax._continuation._corner import pass_corner
from hbjax._continuation._driver import _chunk_one, smooth
from hbjax._continuation._jump import jump_over
from hbjax.timeint.newmark import newmark_steady


def test_a_branch_longer_than_one_chunk_equals_one_buffer_and_compiles_once():
    model = hb.models.duffing(zeta=0.05, gamma=0.5, force=0.1)
    big = hb.frf(model, omega=(0.5, 2.0), harmonics=3, chunk=512)
    assert big.info["chunks"] == 1 and big.ok
    small = hb.frf(model, omega=(0.5, 2.0), harmonics=3, chunk=8)
    n_compiled = _chunk_one._cache_size()
    assert small.info["chunks"] >= big.n_points // 8
    assert small.n_points == big.n_points and small.status == big.status
    np.testing.assert_allclose(small.y, big.y, rtol=0, atol=1e-12)
    np.testing.assert_allclose(small.tangent, big.tangent, rtol=0, atol=1e-12)
    assert [(e.kind, e.index) for e in small.events] == [(e.kind, e.index) for e in big.events]
    np.testing.assert_allclose([e.y for e in small.events], [e.y for e in big.events], atol=1e-12)
    # new parameters, same structure and chunk size: every chunk reuses the one executable
    other = hb.frf(hb.models.duffing(zeta=0.03, gamma=0.8, force=0.12), omega=(0.5, 2.0), harmonics=3, chunk=8)
    assert other.info["chunks"] > 2 and other.ok
    assert _chunk_one._cache_size() == n_compiled


def test_chunks_stream_to_disk_and_progress(tmp_path):
    model = hb.models.duffing(zeta=0.05, gamma=0.5, force=0.1)
    b = hb.frf(model, omega=(0.5, 2.0), harmonics=3, chunk=16, save_to=tmp_path / "run", progress=True)
    files = sorted((tmp_path / "run").glob("chunk_*.npz"))
    assert len(files) == b.info["chunks"]
    rows = np.concatenate([np.load(f)["Y_0"] for f in files])
    np.testing.assert_array_equal(rows, b.y)


def test_max_points_is_honoured():
    """A cap the user gives stops the branch there (an ``ok`` status: the user asked for it)."""
    model = hb.models.duffing(zeta=0.05, gamma=0.5, force=0.1)
    b = hb.frf(model, omega=(0.5, 2.0), harmonics=3, max_points=20, chunk=8, throw=True)
    assert b.n_points == 20 and b.status == hb.RESULTS.MAX_POINTS and b.ok
    full = hb.frf(model, omega=(0.5, 2.0), harmonics=3)
    np.testing.assert_allclose(b.y, full.y[:20], atol=1e-12)


def _root_spring(u, v, p):
    """A softening spring defined only for |u| < 1 (NaN beyond): its FRF fails where the response exceeds 1."""
    return p * u * jnp.sqrt(1.0 - u * u)


def test_a_batch_warns_once_per_failing_lane_with_its_parameters():
    def model(force):
        return hb.Model(M=1.0, C=0.1, K=1.0, force=force, elements=[hb.elements.custom([1.0], _root_spring, 0.05)])

    models = [model(0.05), model(3.0)]  # lane 1: the linear response at ω = 0.5 already exceeds |u| = 1
    with warnings.catch_warnings(record=True) as got:
        warnings.simplefilter("always")
        branches = hb.frf(models, omega=(0.5, 2.0), harmonics=3)
    assert [b.status for b in branches] == [hb.RESULTS.REACHED_BOUND, hb.RESULTS.START_FAILED]
    texts = [str(w.message) for w in got if issubclass(w.category, RuntimeWarning)]
    assert len(texts) == 1 and "lane 1" in texts[0] and "start point did not converge" in texts[0]
    assert np.all(np.isfinite(branches[0].y))
    with pytest.raises(hb.HBError, match="1 of 2 branches failed"):
        hb.frf(models, omega=(0.5, 2.0), harmonics=3, throw=True)


def test_larger_steps_do_not_jump_two_close_folds():
    """Near the cusp of the Duffing bistability the two folds lie 5e-4 apart in ω; the default steps
    locate both, at the values of a branch traced with 20× smaller steps."""
    model = hb.models.duffing(zeta=0.05, gamma=0.5, force=0.075)
    ref = hb.frf(model, omega=(0.5, 2.0), harmonics=3, ds_max=0.005)
    b = hb.frf(model, omega=(0.5, 2.0), harmonics=3)
    f_ref = sorted(e.omega for e in ref.folds())
    f = sorted(e.omega for e in b.folds())
    assert len(f_ref) == 2 and f_ref[1] - f_ref[0] < 1e-3
    assert len(f) == 2 and b.n_points < ref.n_points / 5
    np.testing.assert_allclose(f, f_ref, atol=1e-8)


def test_jenkins_damper_in_few_points_with_the_newmark_peak():
    """k_d/k = 1, ζ = 0.01, β = 0.4, H = 7, Ω 0.7 → 1.8: the reference MATLAB toolbox (NLvib) needs 121
    points for this FRF; the default continuation at most 180. Its largest point is the steady state of a
    Newmark integration at that frequency to 1e-4."""
    model = hb.models.griffin(kd_over_k=1.0, zeta=0.01, beta=0.4, eta=0.0, delta=0.0)
    b = hb.frf(model, omega=(0.7, 1.8), harmonics=7)
    assert b.status == hb.RESULTS.REACHED_BOUND and b.n_points <= 180
    amp = b.amplitude(0)
    k = int(np.argmax(amp))
    assert 24.0 < amp[k] < 26.0
    r = newmark_steady(model, float(b.omega[k]), steps_per_period=2048, max_periods=3000, min_periods=400, tol=1e-8)
    assert bool(r.steady)
    assert abs(float(r.max_displacement(0)) / amp[k] - 1) < 1e-4


def test_stick_slip_corners_cost_a_few_natural_steps():
    """k_d/k = 1, ζ = 0.01, f_N0/Q1 = 1, H = 7: the damper sticks while k_d·A ≤ f_N0, A the amplitude of the
    stuck linear system A = 1/|2 − Ω² + 2iζΩ| (m = k = Q1 = 1). Stick ends at the two roots Ω_c of
    (2 − Ω²)² + (2ζΩ)² = 1, ≈ 1.0001 and 1.7319, where the FRF has corners. The continuation passes each with
    one natural step: no two points closer in Ω than 5e-4 (natural steps that shrank with the halvings
    approached each corner in steps of 1e-6, 81 points in all; the last interval, cut by the bound, may be of any
    length), at most 65 points. The stuck points equal
    the closed form to 1e-9, the ones between the corners slip (A > 1)."""
    zeta = 0.01
    model = hb.models.griffin(kd_over_k=1.0, zeta=zeta, beta=1.0, eta=0.0, delta=0.0)
    b = hb.frf(model, omega=(0.7, 1.8), harmonics=7)
    assert b.status == hb.RESULTS.REACHED_BOUND and b.n_points <= 65
    omega, amp = np.asarray(b.omega), b.amplitude(0)
    assert np.min(np.abs(np.diff(omega[:-1]))) > 5e-4
    corners = np.sqrt(np.sort(np.roots([1.0, -(4.0 - 4.0 * zeta**2), 3.0]).real))
    assert abs(corners[0] - 1.0001) < 1e-4 and abs(corners[1] - 1.7319) < 1e-4
    stuck = (omega < corners[0] - 1e-6) | (omega > corners[1] + 1e-6)
    linear = 1.0 / np.abs(2.0 - omega**2 + 2j * zeta * omega)
    assert np.max(np.abs(amp[stuck] / linear[stuck] - 1.0)) < 1e-9
    inside = (omega > corners[0] + 1e-6) & (omega < corners[1] - 1e-6)
    assert inside.sum() > 20 and np.all(amp[inside] > 1.0)


def _random_models(kind, n, seed=0):
    """Fixed-seed parameter sets over the ranges of real friction dampers (issue 11) and of Duffing oscillators."""
    rng = np.random.default_rng(seed)

    def log_uniform(a, b):
        return np.exp(rng.uniform(np.log(a), np.log(b), n))

    if kind == "griffin":
        zeta, beta, kd = log_uniform(0.002, 0.1), log_uniform(0.1, 10.0), log_uniform(0.2, 5.0)
        eta, delta = rng.uniform(0.0, 0.9, n), rng.uniform(0.0, 2 * np.pi, n)
        return [hb.models.griffin(kd_over_k=kd[i], zeta=zeta[i], beta=beta[i], eta=eta[i], delta=delta[i])
                for i in range(n)]
    zeta, gamma, force = log_uniform(0.002, 0.1), log_uniform(0.01, 2.0), log_uniform(0.01, 1.0)
    return [hb.models.duffing(zeta=zeta[i], gamma=gamma[i], force=force[i]) for i in range(n)]


@pytest.mark.parametrize("kind", ["duffing", "griffin"])
def test_random_realistic_parameters_reach_their_bounds_with_defaults(kind):
    """100 fixed-seed parameter sets each (H = 5, Ω 0.2 → 3, one batched call, default settings): every FRF
    reaches its bound, every point is finite, and the largest point is a converged solution: hb.solve
    restarted there gives the same amplitude to 1e-6."""
    models = _random_models(kind, 100)
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)  # no lane may fail
        branches = hb.frf(models, omega=(0.2, 3.0), harmonics=5)
    assert all(b.status == hb.RESULTS.REACHED_BOUND for b in branches)
    worst = 0.0
    for m, b in zip(models, branches):
        assert np.all(np.isfinite(b.y)) and abs(b.omega[-1] - 3.0) < 1e-12
        amp = b.amplitude(0)
        k = int(np.argmax(amp))
        sol = hb.solve(m, float(b.omega[k]), harmonics=5, guess=b.X[k])
        assert sol.converged
        worst = max(worst, abs(float(sol.amplitude(0)) / amp[k] - 1))
    assert worst < 1e-6


def _primary_with_cubic_absorber(eps=0.05, zeta1=0.005, zeta2=0.02, k3=0.5, force=0.005):
    """A lightly damped primary (m = k = 1) with an absorber of mass ε on a tuned linear and a cubic spring."""
    c2 = 2 * zeta2 * eps
    return hb.Model(M=np.diag([1.0, eps]), C=np.array([[2 * zeta1 + c2, -c2], [-c2, c2]]),
                    K=np.array([[1 + eps, -eps], [-eps, eps]]), force=[force, 0.0],
                    elements=[hb.elements.cubic_spring([1.0, -1.0], k3)])


def test_absorber_neimark_sacker_points_and_folds_with_default_steps():
    """Primary + cubic absorber, H = 7, Ω 0.8 → 1.4: with default steps (about 130 points) the four folds and the
    two Neimark–Sacker points are located where a branch with 5× more points puts them, to 1e-6."""
    model = _primary_with_cubic_absorber()
    b = hb.stability(hb.frf(model, omega=(0.8, 1.4), harmonics=7))
    ref = hb.stability(hb.frf(model, omega=(0.8, 1.4), harmonics=7, ds_max=0.01))
    assert b.ok and ref.n_points > 5 * b.n_points
    kinds = [e.kind for e in b.events]
    assert kinds == [e.kind for e in ref.events]
    assert kinds.count("fold") == 4 and kinds.count("neimark_sacker") == 2
    for e, r in zip(b.events, ref.events):
        assert e.converged and r.converged
        assert np.max(np.abs(e.y - r.y)) < 1e-6


def _antiphase_pair(smooth_law=True):
    """Two equal Duffing oscillators (ζ = 0.02, γ = 1) coupled by a linear spring 0.1, forced in antiphase
    (F, −F) (as in tests/test_bifurcation.py): the antiphase orbit x₁ = −x₂ exists at every ω and meets two
    symmetry-breaking pitchforks (ω ≈ 1.0361, 1.2054), where the in-phase perturbation resonates parametrically."""
    K = np.array([[1.1, -0.1], [-0.1, 1.1]])
    return hb.Model(M=np.eye(2), C=0.04 * np.eye(2), K=K, force=[0.05, -0.05],
                    elements=[hb.elements.cubic_spring([1.0, 0.0], 1.0), hb.elements.cubic_spring([0.0, 1.0], 1.0)])


def test_a_smooth_branch_through_pitchforks_stays_on_the_primary_branch():
    """At a branch point of a smooth system the driver never takes the crossing branch: the corner pass
    (:func:`hbjax._continuation._corner.pass_corner`, which would land on it) is off for polynomial elements.

    The default FRF (H = 3, ω 0.95 → 1.45) crosses both pitchforks and stays on the antiphase subspace
    (|x₁ + x₂| ≤ 1e-12 in every coefficient; measured 5e-15), and every point solves the 1-DOF reduction of the
    antiphase motion, ẍ + 0.04 ẋ + 1.2 x + x³ = 0.05 cos ωt (its HB residual ≤ 1e-12; 6e-16), whose own FRF has
    its folds at the same frequencies (1e-9; 2e-16). The contrast, at the located first branch point (smallest
    singular value of the Jacobian 4.2e-8 of the largest: above the jump's :data:`~hbjax._continuation._jump.SINGULAR`,
    so a collapse there would not be jumped and a non-smooth problem would get the corner pass): the corner pass
    lands on the crossing, symmetry-broken branch (|x₁ + x₂| = 1.1e-4, its step 1e-4 along the in-phase null
    vector), the jump stays on the antiphase one (1e-15) and moves on in ω by 0.016."""
    model = _antiphase_pair()
    b = hb.frf(model, omega=(0.95, 1.45), harmonics=3)
    assert b.status == hb.RESULTS.REACHED_BOUND and b.param[-1] == pytest.approx(1.45)
    assert smooth(b.problem)
    bps = [e for e in b.events if e.kind == "branch_point"]
    assert len(bps) == 2 and abs(bps[0].omega - 1.0361) < 1e-3 and abs(bps[1].omega - 1.2054) < 1e-3
    Xm = np.asarray(b.basis.as_matrix(jnp.asarray(b.X)))
    assert np.abs(Xm[:, :, 0] + Xm[:, :, 1]).max() <= 1e-12
    # the 1-DOF reduction, independently: its HB residual at the branch's x₁ coefficients, and its own FRF's folds
    one = hb.Model(M=1.0, C=0.04, K=1.2, force=0.05, elements=[hb.elements.cubic_spring([1.0], 1.0)])
    basis1 = hb.make_basis(one, 3)
    res = [np.abs(np.asarray(hb.hb_residual(one, basis1, jnp.asarray(Xm[i, :, 0]), float(w)))).max()
           for i, w in enumerate(b.omega)]
    assert max(res) <= 1e-12
    ref = hb.frf(one, omega=(0.95, 1.45), harmonics=3)
    folds, folds1 = (sorted(e.omega for e in br.events if e.kind == "fold") for br in (b, ref))
    assert len(folds) == 2 and np.allclose(folds, folds1, rtol=0, atol=1e-9)
    # the contrast at the first branch point: what the corner pass would do there, and what the jump does
    bp = bps[0]
    y = np.asarray(bp.y)
    J = np.asarray(jax.jacfwd(lambda v: b.problem.residual(v[:-1], v[-1], jnp.asarray(y[:-1])))(jnp.asarray(y)))
    s = np.linalg.svd(J, compute_uv=False)
    assert s[-1] <= 1e-6 * s[0]
    t = np.asarray(b.tangent[bp.index])
    W = np.ones_like(y)
    asym = lambda v: np.abs(np.asarray(b.basis.as_matrix(jnp.asarray(v[:-1]))).sum(axis=1)).max()  # noqa: E731
    corner = pass_corner(b.problem, y, t, W)
    assert corner is not None and asym(corner[0]) > 5e-5
    jumped = jump_over(b.problem, y, t, W, 0.3, float(s[0]))
    assert jumped is not None and asym(jumped[0]) <= 1e-12 and jumped[0][-1] > y[-1] + 0.01
