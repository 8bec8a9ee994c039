"""Events (branch point, period doubling), branch switching and fold curves, against independent references."""


import jax.numpy as jnp
import numpy as np
import pytest
from scipy.optimize import brentq
from scipy.special import mathieu_a, mathieu_b

import hbjax as hb
from hbjax._continuation import _switch as bif
from hbjax._continuation import _codim2 as codim2
from hbjax.elements.base import RelativeElement, direction
from hbjax.timeint import smooth

from hbjax._stability import _monodromy as mono


# -- period doubling: the first instability tongue of the Mathieu equation ------------------------
class ParametricSpring(RelativeElement):
    """``f = ε cos(θ) u`` (a stiffness modulated at the forcing frequency, θ = ωt)."""

    _data = ("w", "eps")
    _static = ("degree",)

    def __init__(self, w, eps):
        self._set(w=direction(w), eps=jnp.asarray(eps, dtype=float), degree=2)

    def scalar_force(self, u, udot, theta):
        return self.eps * jnp.cos(theta) * u


def test_period_doubling_of_the_mathieu_duffing_oscillator_at_the_mathieu_tongue():
    # ẍ + (1 + ε cos ωt) x + γ x³ = 0. The trivial T-periodic orbit x = 0 loses stability by period
    # doubling on the boundaries of the first Mathieu tongue. With τ = ωt/2: x'' + (a - 2q cos 2τ) x = 0,
    # a = 4/ω², q = -2ε/ω²; the 2T-periodic boundaries are a = a_1(|q|) and a = b_1(|q|)
    # (McLachlan 1947; Abramowitz & Stegun §20.2), here from scipy.special's Mathieu characteristic values.
    eps = 0.4
    model = hb.Model(M=1.0, C=0.0, K=1.0, force=0.0, autonomous=False,
                     elements=[ParametricSpring([1.0], eps), hb.elements.cubic_spring([1.0], 0.3)])
    branch = hb.stability(hb.frf(model, omega=(1.6, 2.6), harmonics=6))
    pds = [e for e in branch.events if e.kind == "period_doubling"]
    assert len(pds) == 2 and all(e.converged for e in pds)
    assert not any(e.kind == "neimark_sacker" for e in branch.events)  # conservative: μ1 μ2 ≡ 1
    w_a1 = brentq(lambda w: 4 / w**2 - mathieu_a(1, 2 * eps / w**2), 1.5, 2.7, xtol=1e-15)
    w_b1 = brentq(lambda w: 4 / w**2 - mathieu_b(1, 2 * eps / w**2), 1.5, 2.7, xtol=1e-15)
    got = sorted(e.omega for e in pds)
    np.testing.assert_allclose(got, sorted([w_a1, w_b1]), rtol=1e-9)
    for e in pds:
        assert np.min(np.abs(e.data["multipliers"] + 1)) < 1e-6
    # unstable (one real multiplier < -1) exactly inside the tongue
    inside = (branch.omega > min(got)) & (branch.omega < max(got))
    np.testing.assert_array_equal(branch.stable, ~inside)


def test_neimark_sacker_at_a_combination_resonance_matches_monodromy():
    # Two modes (ω1 = 1, ω2 = 1.5) coupled by a stiffness modulated at ω: the sum-type combination
    # resonance ω ≈ ω1 + ω2 (Nayfeh & Mook, *Nonlinear Oscillations*, 1979, §5.7) destabilises the
    # trivial orbit through a complex pair of multipliers leaving the unit circle (μ1 ≈ e^{iω1T} meets
    # μ̄2): a Neimark–Sacker crossing. Reference: the same crossing located by brentq on max|μ| − 1 of
    # the RK4 monodromy matrix of the time-domain equations (independent of the Hill matrix).
    from scipy.optimize import brentq

    zeta, eps = 0.01, 0.3
    model = hb.Model(M=np.eye(2), C=2 * zeta * np.diag([1.0, 1.5]), K=np.diag([1.0, 2.25]), force=[0.0, 0.0],
                     autonomous=False, elements=[ParametricSpring([1.0, 1.0], eps)])
    branch = hb.stability(hb.frf(model, omega=(2.2, 2.8), harmonics=8))
    ns = [e for e in branch.events if e.kind == "neimark_sacker"]
    assert len(ns) == 2 and all(e.converged for e in ns)
    assert not any(e.kind == "period_doubling" for e in branch.events)
    basis = branch.basis

    def g(w):
        sol = hb.Solution(X=jnp.zeros(basis.n_coef), omega=w, status=0, iterations=0, residual_norm=0.0,
                          model=model, basis=basis)
        return float(np.max(np.abs(np.asarray(mono.monodromy(sol, n_steps=2000).multipliers)))) - 1

    for e in ns:
        ref = brentq(g, e.omega - 0.01, e.omega + 0.01, xtol=1e-13)
        assert abs(e.omega - ref) < 1e-8 * ref
        m = e.data["multipliers"]
        crit = m[np.argmin(np.abs(np.abs(m) - 1))]
        assert abs(abs(crit) - 1) < 1e-7 and abs(crit.imag) > 0.1  # a complex pair on the unit circle
        # the torus angle arg μ of the critical pair equals that of the RK4 monodromy at the reference point
        sol = hb.Solution(X=jnp.zeros(basis.n_coef), omega=ref, status=0, iterations=0, residual_norm=0.0,
                          model=model, basis=basis)
        mu_ref = np.asarray(mono.monodromy(sol, n_steps=2000).multipliers)
        angle_ref = abs(np.angle(mu_ref[np.argmin(np.abs(np.abs(mu_ref) - 1))]))
        assert abs(e.data["angle"] - angle_ref) < 1e-6
    inside = (branch.omega > ns[0].omega) & (branch.omega < ns[1].omega)
    assert np.all(branch.info["n_unstable"][inside] == 2) and np.all(branch.stable[~inside])


# -- pitchfork in a symmetric two-DOF system, and branch switching -----------------------------------
ZETA, KC, GAMMA, F = 0.02, 0.1, 1.0, 0.05


def _two_dof():
    # two equal Duffing oscillators coupled by a linear spring kc, forced in antiphase (F, -F). The
    # antiphase orbit x1 = -x2 exists for all ω; the in-phase perturbation u = (δ1 + δ2)/2 obeys the
    # Hill equation ü + 2ζu̇ + (1 + 3γ x1(t)²) u = 0, which resonates parametrically (multiplier +1):
    # a symmetry-breaking pitchfork (the symmetry (x1, x2) -> (-x2, -x1) is broken).
    K = np.array([[1 + KC, -KC], [-KC, 1 + KC]])
    return hb.Model(M=np.eye(2), C=2 * ZETA * np.eye(2), K=K, force=[F, -F],
                    elements=[hb.elements.cubic_spring([1.0, 0.0], GAMMA), hb.elements.cubic_spring([0.0, 1.0], GAMMA)])


@pytest.fixture(scope="module")
def pitchfork():
    model = _two_dof()
    branch = hb.stability(hb.frf(model, omega=(0.95, 1.45), harmonics=5))
    return model, branch


def test_symmetric_pitchfork_detected_and_located(pitchfork):
    model, branch = pitchfork
    bps = [e for e in branch.events if e.kind == "branch_point"]
    assert len(bps) == 2 and all(e.converged for e in bps)
    for e in bps:
        # J_y has a two-dimensional kernel at a simple branch point: second singular value ~ 0
        # (Newton is blind along the second kernel direction at the branch point itself, so the located
        # point is accurate to ~1e-7 there, not to round-off)
        assert e.data["singular_values"][0] < 1e-6
        # independent check: the monodromy of the time-domain equations has a multiplier at +1 there
        sol = hb.Solution(X=e.X, omega=e.omega, status=0, iterations=0, residual_norm=0.0, model=model,
                          basis=branch.basis)
        m = np.asarray(mono.monodromy(sol, n_steps=3000).multipliers)
        assert np.min(np.abs(m - 1)) < 1e-6
        # the critical direction is the symmetric one (δ1 = δ2): symmetry breaking
        Xm = np.asarray(branch.basis.as_matrix(e.X))
        assert np.abs(Xm[:, 0] + Xm[:, 1]).max() < 1e-5  # located on the antiphase branch
    # on the antiphase branch the stability changes at the two branch points and the two folds only
    changes = {i for i in range(len(branch) - 1) if branch.info["n_unstable"][i] != branch.info["n_unstable"][i + 1]}
    assert changes == {e.index for e in branch.events if e.kind in ("branch_point", "fold")}


def test_switch_branch_follows_the_asymmetric_branch_verified_by_time_integration(pitchfork):
    model, branch = pitchfork
    bp = [e for e in branch.events if e.kind == "branch_point"][0]
    new = bif.switch_branch(branch, bp)
    assert len(new) > 20
    Xm = np.asarray(new.basis.as_matrix(jnp.asarray(new.X)))
    asym = np.abs(Xm[:, :, 0] + Xm[:, :, 1]).max(axis=1)
    # it rejoins the antiphase branch at its other branch point, where the new branch flags a crossing too
    other = [e for e in branch.events if e.kind == "branch_point"][1]
    dist = np.linalg.norm(new.y - other.y[None], axis=1)
    j = int(np.argmin(dist))
    assert dist[j] < 0.02 and asym[j] < 0.02
    crossings = [e.index for e in new.events if e.kind == "branch_point"]
    assert any(abs(c - j) <= 1 for c in crossings)
    assert asym[5:j - 5].min() > 1e-2 and asym.max() > 0.5  # off the antiphase subspace between the two
    # time integration (diffrax Dopri8, the time-integration module): a point of the new branch is a
    # periodic orbit of the equations of motion
    # periodic orbit of the equations of motion (after polishing with H = 11: at H = 5 the truncation
    # error of this large-amplitude orbit is ~2e-6)
    i = len(new) // 3
    w = float(new.omega[i])
    fine = hb.make_basis(model, 11)
    sol = hb.solve(model, omega=w, harmonics=11, guess=hb.embed(new.basis, fine, jnp.asarray(new.X[i])))
    assert int(sol.status) == 0
    assert np.max(np.abs(np.asarray(hb.embed(new.basis, fine, jnp.asarray(new.X[i]))) - np.asarray(sol.X))) < 1e-4
    u0 = np.asarray(mono.initial_state(fine, sol.X, w))
    end, ok = smooth.flow(model, u0[:2], u0[2:], (0.0, 2 * np.pi / w), omega=w)
    assert bool(ok[0])
    assert np.max(np.abs(np.asarray(end[0]) - u0)) < 1e-8
    Xf = np.asarray(fine.as_matrix(sol.X))
    assert np.abs(Xf[:, 0] + Xf[:, 1]).max() > 0.1  # asymmetric


def test_batched_switches_equal_single_switches_and_the_halves_are_mirror_images(pitchfork):
    # both halves (side ±1) at both branch points continued in one batched call (what the isola tracer
    # does) give the same branches as one switch_branch call each; the two halves at a pitchfork are
    # images of each other under the broken symmetry (x1, x2) -> (-x2, -x1)
    _, branch = pitchfork
    bps = [e for e in branch.events if e.kind == "branch_point"]
    cases = [(e, side) for e in bps for side in (1.0, -1.0)]
    batched = bif.trace_switches([bif.switch_start(branch, e, side=side) for e, side in cases])
    for (e, side), nb in zip(cases, batched):
        single = bif.switch_branch(branch, e, side=side)
        np.testing.assert_allclose(nb.y, single.y, atol=1e-10)
        # and it is the asymmetric branch: far off the antiphase subspace x1 = -x2
        Xm = np.asarray(nb.basis.as_matrix(jnp.asarray(nb.X)))
        assert np.abs(Xm[:, :, 0] + Xm[:, :, 1]).max() > 0.5
    basis = branch.basis
    a = np.asarray(basis.as_matrix(jnp.asarray(batched[0].X[3])))
    b = np.asarray(basis.as_matrix(jnp.asarray(batched[1].X[3])))
    # to the accuracy of the located branch point (~1e-7 along the second kernel direction)
    np.testing.assert_allclose(a[:, ::-1], -b, atol=1e-6)


# -- fold curve of the Duffing oscillator vs the single-harmonic closed form -------------------------
def test_fold_curve_reproduces_the_single_harmonic_duffing_cusp():
    zeta, gamma, force = 0.05, 0.5, 0.1
    model = hb.models.duffing(zeta=zeta, gamma=gamma, force=force)
    branch = hb.frf(model, omega=(0.8, 1.5), harmonics=(1,))
    folds = [e for e in branch.events if e.kind == "fold"]
    curve = codim2.fold_curve(branch, folds[0], "force", (0.0, 0.2), direction=-1, ds_max=0.02, max_points=600)
    assert curve.status.ok and len(curve.omega) > 20
    # every point satisfies the closed-form fold conditions of a²[(1 - ω² + ¾γa²)² + (2ζω)²] = F²:
    # G(u) = F² and G'(u) = 0 with u = a²
    u = curve.harmonic_amplitude(0, 1) ** 2
    w, Fp = curve.omega, curve.param
    k = 1 - w**2 + 0.75 * gamma * u
    G = u * (k**2 + (2 * zeta * w) ** 2)
    dG = k**2 + (2 * zeta * w) ** 2 + 1.5 * gamma * u * k
    np.testing.assert_allclose(G, Fp**2, atol=1e-12)
    np.testing.assert_allclose(dG, 0.0, atol=1e-10)
    # the curve passes the cusp (both folds of the FRF): closed form ω_c² - 1 = 2√3 ζ ω_c,
    # a_c² = (ω_c² - 1)/(1.125 γ), F_c² = G(a_c²)
    assert len(curve.cusps) == 1
    wc = np.sqrt(3) * zeta + np.sqrt(3 * zeta**2 + 1)
    uc = (wc**2 - 1) / (1.125 * gamma)
    Fc = np.sqrt(uc * ((1 - wc**2 + 0.75 * gamma * uc) ** 2 + (2 * zeta * wc) ** 2))
    assert abs(curve.cusps[0]["omega"] - wc) < 1e-8
    assert abs(curve.cusps[0]["param"] - Fc) < 1e-8
    # it starts at the first FRF fold and crosses the start force again at the other FRF fold
    assert abs(w[0] - folds[0].omega) < 1e-9 and abs(Fp[0] - force) < 1e-12
    j = int(np.flatnonzero(np.diff(np.sign(Fp[1:] - force)) != 0)[0]) + 1
    w_cross = w[j] + (force - Fp[j]) * (w[j + 1] - w[j]) / (Fp[j + 1] - Fp[j])
    assert abs(w_cross - folds[1].omega) < 1e-3


def test_switch_branch_rejects_other_events(pitchfork):
    _, branch = pitchfork
    fold = [e for e in branch.events if e.kind == "fold"][0]
    with pytest.raises(ValueError, match="branch_point"):
        bif.switch_branch(branch, fold)
