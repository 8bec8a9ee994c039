"""Floquet stability by Hill's method, checked against closed forms, Liouville's formula and monodromy."""


import numpy as np
import pytest

import hbjax as hb

from hbjax._stability import _hill as st
from hbjax._stability import _monodromy as mono

ZETA, GAMMA, FORCE = 0.05, 0.5, 0.1


def _solution(branch, i):
    return hb.Solution(X=branch.X[i], omega=branch.omega[i], status=0, iterations=0, residual_norm=0.0,
                       model=branch.problem.model, basis=branch.basis)


@pytest.fixture(scope="module")
def duffing_branch():
    model = hb.models.duffing(zeta=ZETA, gamma=GAMMA, force=FORCE)
    branch = hb.frf(model, omega=(0.8, 1.5), harmonics=9)
    assert branch.ok
    return hb.stability(branch)


@pytest.mark.parametrize("omega", [0.6, 0.999, 1.0, 1.7])
@pytest.mark.parametrize("sorting", ["weight", "imag"])
def test_linear_damped_multipliers_equal_exp_lambda_T(omega, sorting):
    # x'' + 2ζx' + x = F cos ωt: eigenvalues λ = -ζ ± i sqrt(1-ζ²), multipliers exp(λT), T = 2π/ω
    zeta = 0.05
    model = hb.Model(M=1.0, C=2 * zeta, K=1.0, force=0.1)
    sol = hb.solve(model, omega=omega, harmonics=4)
    f = hb.floquet(sol, sorting=sorting)
    lam = np.array([-zeta + 1j * np.sqrt(1 - zeta**2), -zeta - 1j * np.sqrt(1 - zeta**2)])
    expected = np.exp(lam * 2 * np.pi / omega)
    got = np.asarray(f.multipliers)
    # match as sets (both members of the conjugate pair)
    err = max(np.min(np.abs(got - e)) for e in expected)
    assert err < 1e-10
    assert int(f.n_unstable) == 0 and bool(f.stable)
    if sorting == "weight":
        # the selected representatives are the physical exponents themselves (centroid 0)
        np.testing.assert_allclose(np.sort(np.imag(np.asarray(f.exponents))), np.sort(np.imag(lam)), atol=1e-10)
        np.testing.assert_allclose(np.asarray(f.centroid), 0.0, atol=1e-12)


def test_duffing_stability_changes_exactly_at_the_two_folds(duffing_branch):
    b = duffing_branch
    folds = [e for e in b.events if e.kind == "fold"]
    assert len(folds) == 2
    n_unst = b.info["n_unstable"]
    changes = [i for i in range(len(n_unst) - 1) if n_unst[i] != n_unst[i + 1]]
    assert sorted(changes) == sorted(e.index for e in folds)
    for e in folds:
        m = e.data["multipliers"]
        # a real multiplier at +1 at the located fold (the other inside the unit circle)
        assert np.min(np.abs(m - 1.0)) < 1e-6  # the fold locator stops at ~1e-8 in arclength
        assert np.sort(np.abs(m))[0] < 0.9
    # stable outside the fold interval, unstable between
    lo, hi = sorted(e.index for e in folds)
    assert b.stable[: lo + 1].all() and b.stable[hi + 1:].all() and not b.stable[lo + 1: hi + 1].any()


def test_duffing_middle_branch_has_one_real_unstable_multiplier(duffing_branch):
    b = duffing_branch
    mid = np.flatnonzero(~b.stable)
    assert len(mid) >= 5
    for i in mid:
        m = b.multipliers[i]
        unstable = m[np.abs(m) > 1 + 1e-6]
        assert len(unstable) == 1
        assert abs(unstable[0].imag) < 1e-12 and unstable[0].real > 1.0
        assert b.info["n_unstable"][i] == 1


def test_duffing_liouville_product_of_multipliers(duffing_branch):
    # det Φ(T) = exp(∫ tr A dt) = exp(-2ζ T) for ẍ + 2ζẋ + x + γx³ = F cos ωt, at every point
    b = duffing_branch
    T = 2 * np.pi / b.omega
    prod = np.prod(b.multipliers, axis=1)
    np.testing.assert_allclose(prod.real, np.exp(-2 * ZETA * T), rtol=1e-10)
    np.testing.assert_allclose(prod.imag, 0.0, atol=1e-12)


def test_hill_agrees_with_monodromy_on_the_duffing_frf(duffing_branch):
    b = duffing_branch
    mid = np.flatnonzero(~b.stable)
    picks = [3, len(b) // 4, int(mid[1]), int(mid[len(mid) // 2]), int(mid[-2]), len(b) - 5]
    for i in picks:
        m = mono.monodromy(_solution(b, i), n_steps=2000)
        assert float(m.defect) < 1e-7  # the HB solution is periodic in the time domain
        hill = np.sort_complex(b.multipliers[i])
        ref = np.sort_complex(np.asarray(m.multipliers))
        assert np.max(np.abs(hill - ref)) < 1e-6, (i, hill, ref)


def test_monodromy_rk4_agrees_with_adaptive_dopri8(duffing_branch):
    b = duffing_branch
    i = int(np.flatnonzero(~b.stable)[2])
    m1 = mono.monodromy(_solution(b, i), n_steps=2000)
    m2 = mono.monodromy(_solution(b, i), method="dopri8", rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(np.asarray(m1.Phi), np.asarray(m2.Phi), atol=1e-9)


def test_both_sortings_give_the_same_multipliers_when_resolved(duffing_branch):
    b = duffing_branch
    fi = st.branch_floquet(b, sorting="imag")
    for i in range(0, len(b), 7):
        np.testing.assert_allclose(np.sort_complex(fi.multipliers[i]), np.sort_complex(b.multipliers[i]), atol=1e-9)


def _rayleigh(eps):
    # ẍ - ε(ẋ - ẋ³/3) + x = 0: self-excited, limit cycle amplitude ≈ 2 (ε → 0)
    return hb.Model(M=1.0, C=0.0, K=1.0, elements=[hb.elements.velocity_polynomial([1.0], [0.0, -eps, 0.0, eps / 3])])


def test_autonomous_rayleigh_trivial_exponent_removed_and_liouville():
    eps = 0.4
    model = _rayleigh(eps)
    basis = hb.make_basis(model, 9)
    guess = np.zeros(basis.n_coef)
    guess[basis.cos_row(1)] = 2.0
    sol = hb.solve(model, omega=1.0, harmonics=9, guess=guess)
    assert int(sol.status) == 0
    f = hb.floquet(sol)
    assert np.asarray(f.multipliers).shape == (1,)  # 2n - 1: the trivial multiplier is removed
    # Liouville: μ_trivial · μ = exp(∮ tr A dt), tr A = ε(1 - ẋ²); μ_trivial = 1
    t = np.linspace(0, 2 * np.pi / float(sol.omega), 4096, endpoint=False)
    Xm = np.asarray(basis.as_matrix(sol.X))
    D = basis.D
    vel = basis.synthesis(float(sol.omega) * t) @ (float(sol.omega) * (D @ Xm))[:, 0]
    expected = np.exp(np.mean(eps * (1 - vel**2)) * 2 * np.pi / float(sol.omega))
    assert abs(complex(f.multipliers[0]) - expected) < 1e-9
    assert expected < 1 and bool(f.stable)
    # the monodromy of the time-domain law agrees (its trivial multiplier removed too)
    m = mono.monodromy(sol, n_steps=3000)
    assert abs(complex(m.multipliers[0]) - expected) < 1e-7


def test_hill_with_more_harmonics_than_the_solution_and_odd_sets():
    model = hb.models.duffing(zeta=ZETA, gamma=GAMMA, force=FORCE)
    sol_odd = hb.solve(model, omega=0.9, harmonics=(1, 3, 5, 7))
    sol_full = hb.solve(model, omega=0.9, harmonics=7)
    a = np.sort_complex(np.asarray(hb.floquet(sol_odd).multipliers))
    b = np.sort_complex(np.asarray(hb.floquet(sol_full, harmonics=12).multipliers))
    assert np.max(np.abs(a - b)) < 1e-8


def test_invalid_arguments_raise():
    model = hb.Model(M=1.0, C=0.1, K=1.0, force=0.1)
    sol = hb.solve(model, omega=1.0, harmonics=2)
    with pytest.raises(ValueError, match="sorting"):
        hb.floquet(sol, sorting="largest")
    with pytest.raises(ValueError, match="tol"):
        hb.floquet(sol, tol=-1.0)
    with pytest.raises(ValueError, match="method"):
        mono.monodromy(sol, method="euler")


def test_griffin_damper_hill_classification_agrees_with_newmark_fd_monodromy():
    # friction (hysteretic Jenkins element, exact coefficients): the time-domain check is the
    # finite-difference period map of the Newmark stick/slip integrator, state [x, v, y_slider].
    from hbjax.timeint import newmark as nm

    model = hb.models.griffin()
    w = 1.2
    sol = hb.solve(model, omega=w, harmonics=7)
    assert int(sol.status) == 0
    f = hb.floquet(sol)
    res = nm.newmark_steady(model, w, steps_per_period=1024)
    assert bool(res.steady)
    u0 = np.concatenate([np.asarray(res.x[-1]), np.asarray(res.v[-1]), np.asarray(res.y[-1])])
    fd = mono.fd_monodromy(nm.newmark_period_map(model, w, steps_per_period=1024), u0, eps=1e-6)
    assert float(fd.defect) < 1e-3  # the Newmark steady state is periodic
    mu_fd = np.asarray(fd.multipliers)
    assert bool(f.stable) and np.all(np.abs(mu_fd) < 1)  # same classification: stable
    # the slider's memory is erased by slip within the period: one multiplier ≈ 0
    assert np.min(np.abs(mu_fd)) < 1e-4
    # measured (not a law): the dominant multipliers agree to ~1 % here (0.564 Hill vs 0.558 FD);
    # the second differs (Hill's ansatz e^{Λt}q(t) is not exact for hysteresis), see the module notes
    assert abs(np.max(np.abs(np.asarray(f.multipliers))) - np.max(np.abs(mu_fd))) < 0.02


def test_plots_stable_solid_unstable_dashed(duffing_branch, tmp_path):
    import matplotlib

    matplotlib.use("Agg")
    fig = hb.plot.frf(duffing_branch, dof=0)
    styles = {line.get_linestyle() for ax in fig.axes for line in ax.get_lines()}
    assert "-" in styles and "--" in styles
    ax = hb.plot.multipliers(duffing_branch)
    ax.figure.savefig(tmp_path / "mu.png")
    assert (tmp_path / "mu.png").stat().st_size > 1000


def test_orbit_monodromy_method_equals_the_time_domain_monodromy_and_hill(duffing_branch):
    """hb.Monodromy (the variational equation along the HB orbit, Magnus steps): its multipliers equal those of
    the nonlinear equations integrated in time from the HB state (diffrax, 1e-7) and Hill's (H = 9, 1e-6),
    and it classifies every point of the Duffing branch as Hill does."""
    b = duffing_branch
    m = hb.stability(b, method=hb.Monodromy(), locate=False)
    assert np.array_equal(m.stable, b.stable)
    for i in (3, len(b) // 2, len(b) - 3):
        ref = np.sort_complex(np.asarray(mono.monodromy(_solution(b, i), method="dopri8").multipliers))
        got = np.sort_complex(np.asarray(m.multipliers[i]))
        assert np.max(np.abs(got - ref)) < 1e-7
        assert np.max(np.abs(got - np.sort_complex(np.asarray(b.multipliers[i])))) < 1e-6
