"""Condensation onto the contact DOFs (issue 29, part 3): the HB problem of the nonlinear DOFs with the linear part
eliminated exactly per harmonic, against the full HB solve (every DOF), the linear dynamic-stiffness solve of the
stuck structure (closed form), the full residual at every point of a condensed FRF, and finite differences of a
gradient through a condensed solve."""

import jax
import numpy as np
import pytest

import hbjax as hb
from hbjax._residual import hb_residual

N = 16
CONTACTS = [9, 12, 15]
KD = 0.5
SLIP = np.array([0.02, 0.03, 0.04])


def chain(n=N):
    K = np.diag(np.r_[2.0 * np.ones(n - 1), 1.0]) - np.diag(np.ones(n - 1), 1) - np.diag(np.ones(n - 1), -1)
    M = np.diag(1.0 + 0.3 * np.sin(np.arange(n)))       # uneven masses: no special symmetry
    return M, K


def model(force, slip=SLIP, n=N, contacts=CONTACTS):
    M, K = chain(n)
    W = np.zeros((len(contacts), n))
    W[np.arange(len(contacts)), contacts] = 1.0
    f = np.zeros(n)
    f[-1] = force
    return hb.Model.from_matrices(M, K, damping_ratios=0.02, force=f,
                                  elements=[hb.elements.jenkins(W, kd=KD, slip_force=slip)])


def stuck_response(m, omega):
    """x̂ = (K + k_d Σ w wᵀ − ω²M + iωC)⁻¹ f: the linear structure with every contact stuck (a spring k_d)."""
    M, C, K = (np.asarray(a) for a in (m.M, m.C, m.K))
    Ks = K.copy()
    Ks[CONTACTS, CONTACTS] += KD
    return np.linalg.solve(Ks - omega**2 * M + 1j * omega * C, np.asarray(m.force))


def test_stuck_contacts_are_the_linear_dynamic_stiffness_solve():
    m, om = model(1e-4), 0.25
    s = hb.solve(m, om, 3, condense=True)
    assert bool(s.converged)
    b = s.basis
    Xm = np.asarray(b.as_matrix(s.X))
    x = stuck_response(m, om)
    np.testing.assert_allclose(Xm[b.cos_row(1)] - 1j * Xm[b.sin_row(1)], x, rtol=0, atol=1e-10 * np.abs(x).max())
    others = [r for r in range(b.n_rows) if r not in (b.cos_row(1), b.sin_row(1))]
    assert np.abs(Xm[others]).max() <= 1e-10 * np.abs(x).max()


@pytest.mark.parametrize("omega", [0.265, 0.3])
def test_slipping_condensed_solve_is_the_full_solve(omega):
    m = model(0.05)
    full = hb.solve(m, omega, 3, condense=False)
    cond = hb.solve(m, omega, 3, condense=True)
    assert bool(full.converged) and bool(cond.converged)
    Xf, Xc = np.asarray(full.X), np.asarray(cond.X)
    np.testing.assert_allclose(Xc, Xf, rtol=0, atol=1e-10 * np.abs(Xf).max())       # every DOF, every harmonic
    b = full.basis
    Xm = np.asarray(b.as_matrix(Xf))
    x1 = Xm[b.cos_row(1)] - 1j * Xm[b.sin_row(1)]
    assert np.abs(x1 - stuck_response(m, omega)).max() > 0.05 * np.abs(x1).max()   # the contacts do slip
    assert np.abs(Xm[b.cos_row(3)]).max() > 1e-3 * np.abs(x1).max()                # and make harmonics


def test_condensed_frf_points_solve_the_full_problem():
    m = model(0.05)
    br = hb.frf(m, (0.2, 0.34), 3, condense=True)
    assert br.ok and br.n_points > 20
    np.testing.assert_array_equal(br.info["condensed"], CONTACTS)
    assert br.X.shape[1] == br.basis.n_coef == 7 * N
    R = np.asarray(jax.jit(jax.vmap(lambda X, w: hb_residual(m, br.basis, X, w)))(br.X, br.omega))
    assert np.abs(R).max() <= 1e-10 * np.abs(br.X).max()           # every recovered point, every DOF
    ref = hb.frf(m, (0.2, 0.34), 3, condense=False)
    assert "condensed" not in ref.info
    a, r = br.harmonic_amplitude(N - 1), ref.harmonic_amplitude(N - 1)
    # one resonance; both branches resolve its peak (different steps: compare the peak to the step size)
    assert abs(a.max() - r.max()) <= 2e-3 * r.max()
    # the tangents of the full branch: unit, and along the recovered points' differences
    d = np.diff(br.y, axis=0)
    cosang = np.sum(d * br.tangent[:-1], axis=1) / np.linalg.norm(d, axis=1)
    assert np.all(np.abs(br.tangent).sum(axis=1) > 0) and np.median(np.abs(cosang)) > 0.99


def test_gradient_through_a_condensed_solve_is_finite_differences():
    def amp(slip0):
        s = hb.solve(model(0.05, slip=slip0 * np.array([1.0, 1.5, 2.0])), 0.27, 3, condense=True)
        return s.harmonic_amplitude(N - 1, 1)

    s0, h = 0.02, 1e-5
    g = float(jax.grad(amp)(s0))
    fd = (float(amp(s0 + h)) - float(amp(s0 - h))) / (2 * h)
    assert abs(g) > 1e-2
    assert abs(g - fd) <= 1e-6 * abs(fd) + 1e-9


def test_auto_condenses_structures_only():
    big = model(0.05, slip=0.02, n=32, contacts=[20, 25, 31])
    assert "condensed" in hb.frf(big, (0.05, 0.06), 1, max_points=3).info
    small = model(0.05, slip=0.02, n=8, contacts=[5, 7])
    assert "condensed" not in hb.frf(small, (0.05, 0.06), 1, max_points=3).info


@pytest.mark.parametrize("make, match", [
    (lambda: (model(0.05), "yes"), "condense: must be 'auto', True or False"),
    (lambda: (model(0.05).replace(C=np.asarray(model(0.05).C) + 1e-3 * np.diag(np.arange(N))), True),
     "condense: C is not classical damping"),
])
def test_bad_condense(make, match):
    m, condense = make()
    with pytest.raises(ValueError, match=match):
        hb.solve(m, 0.3, 3, condense=condense)


def test_structured_jacobian_is_forward_mode_over_every_unknown():
    """The condensed residual's Jacobian by structure (closed-form linear blocks, one block per contact) equals
    jax.jacfwd of the same residual without the structured rule, in X and in ω."""
    from hbjax._residual import make_basis
    from hbjax._structure import plan

    m = model(0.05)
    P = plan(m, make_basis(m, 3), True).problem
    y = np.append(3.0 * np.asarray(P.linear_guess(0.27)), 0.27)          # a slipping state
    Js = np.asarray(jax.jit(jax.jacfwd(lambda v: P.residual(v[:-1], v[-1], v[:-1])))(y))
    Jp = np.asarray(jax.jit(jax.jacfwd(lambda v: P._plain_residual(v[:-1], v[-1])))(y))
    assert Js.shape == (7 * len(CONTACTS), 7 * len(CONTACTS) + 1)
    np.testing.assert_allclose(Js, Jp, rtol=0, atol=1e-12 * np.abs(Jp).max())


@pytest.mark.parametrize("n_dofs", [3, 11])
def test_receptance_both_ways_is_the_inverse_dynamic_stiffness(n_dofs):
    """H_NN(Ω) by the outer-product table (|N| ≤ OUTER_MAX_DOFS) and by the modal rows, against the N × N block of
    (K − Ω²M + iΩC)⁻¹ by a dense solve, at two harmonics of ω (and dH/dω against a central difference)."""
    from hbjax._structure._condense import OUTER_MAX_DOFS, _modal_g, _receptance, modal, outer_products

    m = model(1.0)
    dofs = np.arange(N - n_dofs, N)
    modes = modal(m)
    PhiN = modes.Phi[dofs]
    B = outer_products(PhiN)
    assert (B is None) == (n_dofs > OUTER_MAX_DOFS)
    hs = np.array([1.0, 3.0])
    om = 0.27
    g, dg = _modal_g(om, hs, modes.lam, modes.c)
    Hn, dH = _receptance(PhiN, B, g, dg)
    M, C, K = (np.asarray(a) for a in (m.M, m.C, m.K))

    def direct(w):
        return np.stack([np.linalg.inv(K - (h * w) ** 2 * M + 1j * h * w * C)[np.ix_(dofs, dofs)] for h in hs])

    ref = direct(om)
    np.testing.assert_allclose(np.asarray(Hn), ref, rtol=0, atol=1e-11 * np.abs(ref).max())
    e = 1e-6
    fd = (direct(om + e) - direct(om - e)) / (2 * e)
    np.testing.assert_allclose(np.asarray(dH), fd, rtol=0, atol=1e-6 * np.abs(fd).max())


def test_condensed_start_knows_the_contacts():
    """A lap joint whose 6 contacts carry the load (k_t = 2e8 on beams of EI ~ 1e5): the condensed stuck guess
    (`CondensedFRF.stuck_guess`) = the full model's stuck linear response on the contact DOFs (`linear_response`, a
    dense solve of M, C, K + K_e) to 1e-7 (measured 2e-9: the Schur complement of the stiff contacts), and
    `hb.solve` condensed from it converges to the full model's solution to 1e-7 (measured 2.5e-9); the free guess
    (contacts dropped), the former default, is a factor ≥ 2 away."""
    from hbjax._residual import make_basis
    from hbjax._solve import element_tangent, linear_response
    from hbjax._structure import plan

    m = hb.models.lap_joint(n_contacts=6, n_outside=4, force=1.0)
    H, w = (1, 3, 5), 200.0
    basis = make_basis(m, H)
    P = plan(m, basis, True)
    ref = np.asarray(P.restrict(linear_response(m, basis, w)))
    guess = np.asarray(P.problem.stuck_guess(w, *element_tangent(P.problem.model)))
    free = np.asarray(P.problem.linear_guess(w))
    scale = np.abs(ref).max()
    assert np.abs(guess - ref).max() <= 1e-7 * scale
    assert np.abs(free - ref).max() >= 0.5 * scale
    s1, s0 = hb.solve(m, w, H, condense=True), hb.solve(m, w, H, condense=False)
    assert s1.status == hb.RESULTS.CONVERGED and s0.status == hb.RESULTS.CONVERGED
    assert np.abs(np.asarray(s1.X) - np.asarray(s0.X)).max() <= 1e-7 * np.abs(np.asarray(s0.X)).max()
