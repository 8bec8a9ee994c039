"""Statuses that say what happened (issue 31, items 2 and 3): no false closure of an FRF from a bound, a
distinct status for a branch that came back to its start bound, statuses that print their meaning, and a
default start inside a resonance region.

References: the periodicity of a time integration (scipy's DOP853 at rtol 1e-12) started on the HB orbit, and
the closed form of a toy branch λ = z(2 − z).
"""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import hbjax as hb
from hbjax._continuation import continue_branch
from hbjax._problem import AbstractProblem

ZETA, GAMMA, F = 0.001, 0.73, 0.25


def _period_defect(sol_X, basis, omega, p=None):
    """max |φ_T(z0) − z0| / max|z0| of the Duffing flow (parameters ``p``, default the issue's) from the HB
    orbit's state at t = 0."""
    p = p or dict(zeta=ZETA, gamma=GAMMA, force=F)
    theta = np.array([0.0])
    Xm = np.asarray(basis.as_matrix(sol_X))
    x0 = float((basis.synthesis(theta) @ Xm)[0, 0])
    D = np.asarray(basis.D)
    v0 = float(omega * (basis.synthesis(theta) @ (D @ Xm))[0, 0])

    def f(t, u):
        return [u[1], p["force"] * np.cos(omega * t) - 2 * p["zeta"] * u[1] - u[0] - p["gamma"] * u[0] ** 3]

    r = solve_ivp(f, (0, 2 * np.pi / omega), [x0, v0], method="DOP853", rtol=1e-12, atol=1e-12)
    return np.max(np.abs(r.y[:, -1] - [x0, v0])) / max(abs(x0), abs(v0))


def _is_truncated_orbit(model, X, basis, omega, rtol):
    """The H = 5 point is the H = 5 truncation of a periodic orbit: Newton at H = 15 from it converges to an
    orbit of the time integration (period defect < 1e-5; harmonic 15 is ~1e-6) whose harmonics 1 and 3 are within ``rtol`` of it."""
    pad = np.zeros(2 * 10 * model.n_dof)
    s = hb.solve(model, float(omega), 15, guess=np.concatenate([np.asarray(X), pad]))
    assert s.status == hb.RESULTS.CONVERGED
    assert _period_defect(np.asarray(s.X), s.basis, omega) < 1e-5
    for h in (1, 3):
        a5 = np.hypot(X[2 * h - 1], X[2 * h])
        assert s.harmonic_amplitude(dof=0, h=h) == pytest.approx(a5, rel=rtol), h


@pytest.fixture(scope="module")
def duffing_branch():
    return hb.frf(hb.models.duffing(zeta=ZETA, gamma=GAMMA, force=F), (0.3, 3.0), 5)


def test_duffing_frf_passes_the_superharmonic_loop_and_reaches_its_bound(duffing_branch):
    """ζ = 0.001, F = 0.25, γ = 0.73, H = 5, Ω 0.3 → 3: it ended with CLOSED at Ω = 0.32 after 64 points (a
    corrector that jumped back across the 1:3 superharmonic loop, then a closure from a bound). Now: the
    superharmonic resonance's two folds (Ω ≈ 0.3765, 0.3511), then the primary resonance up to Ω = 3 on its upper
    branch; the HB orbits are periodic orbits of the time integration to 1e-3 (H = 5 truncation)."""
    br = duffing_branch
    assert br.status == hb.RESULTS.REACHED_BOUND and br.ok
    assert br.omega[-1] == pytest.approx(3.0, abs=1e-12)
    folds = sorted(e.omega for e in br.folds())
    assert len(folds) >= 2 and folds[0] == pytest.approx(0.3511, abs=5e-4) and folds[-1] == pytest.approx(0.3765, abs=5e-4)
    a1 = br.harmonic_amplitude(0, 1)
    a3 = br.harmonic_amplitude(0, 3)
    k3 = int(np.argmax(np.where(br.omega < 0.5, a3, 0)))          # top of the superharmonic resonance
    assert a3[k3] > 0.25
    # the upper primary branch at Ω = 3: the one-harmonic backbone ω² = 1 + ¾γa² gives a = 3.82
    assert a1[-1] > 3.5
    # no jump: every step's chord agrees with its tangents (the jump of the bug went 0.3567 -> 0.3268)
    assert np.all(np.diff(br.omega)[np.abs(np.diff(br.omega)) > 0.02] > 0)
    # on the rising flank of the superharmonic resonance (a3 half its peak) and at Ω = 3: orbits (H = 5 truncation)
    k_half = int(np.argmin(np.where(np.arange(br.n_points) < k3, np.abs(a3 - 0.5 * a3[k3]), np.inf)))
    model = hb.models.duffing(zeta=ZETA, gamma=GAMMA, force=F)
    for k, rtol in ((k_half, 0.05), (br.n_points - 1, 0.05)):
        _is_truncated_orbit(model, br.X[k], br.basis, br.omega[k], rtol)


def test_duffing_default_start_inside_the_superharmonic_region():
    """Started at Ω = 0.35 (three solutions there) the default start converges (by the homotopy in the force,
    which folds twice) and the FRF reaches Ω = 3 on a periodic orbit of the time integration."""
    br = hb.frf(hb.models.duffing(zeta=ZETA, gamma=GAMMA, force=F), (0.35, 3.0), 5)
    assert br.status == hb.RESULTS.REACHED_BOUND
    assert br.info["start"]["method"] in ("stuck linear", "force homotopy")
    if br.info["start"]["method"] == "force homotopy" and br.info["start"]["folds_in_force"] >= 2:
        assert "several solutions at Ω = 0.35" in br.info["start"]["provenance"]
    model = hb.models.duffing(zeta=ZETA, gamma=GAMMA, force=F)
    for k in (0, br.n_points - 1):
        _is_truncated_orbit(model, br.X[k], br.basis, br.omega[k], 0.05)


def test_far_bound_start_where_the_start_bound_is_singular():
    """The undamped Duffing oscillator (γ = 0.5, F = 0.1, H = 1) from Ω = 1, its linear resonance: the linear
    response there is singular, so Newton from it and the homotopy in the force fail; hb.frf starts at the far
    bound Ω = 3 instead and says so (``info["start"]["bound"] == "far"``, its provenance). That branch is the
    anti-phase one, Ω² = 1 + ¾γA² + F/|A|: every point on it to 1e-12, it turns at its closed-form fold
    (|A|³ = F/(1.5γ)) to 1e-6 and comes back to Ω = 3: RETURNED (the in-phase branch through Ω = 1 is another
    curve when ζ = 0)."""
    gamma, force = 0.5, 0.1
    br = hb.frf(hb.models.duffing(zeta=0.0, gamma=gamma, force=force), (1.0, 3.0), 1, warn=False)
    start = br.info["start"]
    assert start["bound"] == "far" and start["omega"] == 3.0 and start["near"]["omega"] == 1.0
    assert start["provenance"].startswith("far bound: Newton from the stuck linear response at Ω = 3")
    A, W = br.X[:, br.basis.cos_row(1)], br.omega
    np.testing.assert_allclose((1 - W**2) * A + 0.75 * gamma * A**3, force, atol=1e-12)
    assert np.all(A < 0)
    a_fold = (force / (1.5 * gamma)) ** (1 / 3)
    w_fold = np.sqrt(1 + 0.75 * gamma * a_fold**2 + force / a_fold)
    assert br.status == hb.RESULTS.RETURNED and W[0] == 3.0 and W[-1] == pytest.approx(3.0, abs=1e-12)
    assert [e.omega for e in br.folds()] == [pytest.approx(w_fold, abs=1e-6)]


def test_a_family_of_200_duffing_frfs_reaches_its_far_bound():
    """200 random Duffing FRFs (fixed seed; ζ log-uniform in 1e-3..0.1, γ in 0.1..1, F in 0.02..0.5; H = 5,
    Ω 0.3 → 3) as one batch: every one ends with REACHED_BOUND at Ω = 3, on a periodic orbit of the time
    integration (period defect < 5e-3; measured max 2.1e-3, at a ≈ 10, the H = 5 truncation). Before the
    trapezoid test of the corrector and the closure rules, 4 of these 200 ended with CLOSED near Ω = 0.32."""
    rng = np.random.default_rng(31)
    ps = [dict(zeta=float(10 ** rng.uniform(-3, -1)), gamma=float(rng.uniform(0.1, 1.0)),
               force=float(rng.uniform(0.02, 0.5))) for _ in range(200)]
    brs = hb.frf([hb.models.duffing(**p) for p in ps], (0.3, 3.0), 5, warn=False)
    worst = 0.0
    for p, br in zip(ps, brs):
        assert br.status == hb.RESULTS.REACHED_BOUND and br.omega[-1] == pytest.approx(3.0, abs=1e-12), (p, br.status)
        worst = max(worst, _period_defect(br.X[-1], br.basis, 3.0, p))
    assert worst < 5e-3


class _Arch(AbstractProblem):
    """λ = z(2 − z): from (0, 0) up to λ = 1 and back down to λ = 0 at z = 2."""

    _data = ()
    _static = ()
    param = "lam"
    model = None
    basis = None

    def __init__(self):
        self._set()

    @property
    def n_unknowns(self):
        return 1

    def residual(self, z, lam, ref):
        return z * (2.0 - z) - lam

    def omega_of(self, y):
        return np.zeros(np.shape(y)[:-1])

    def X_of(self, y):
        return y[..., :1]


def test_a_branch_that_comes_back_to_its_start_bound_says_so():
    from hbjax._continuation import Fold

    br = continue_branch(_Arch(), np.array([0.0, 0.0]), (0.0, 3.0), warn=False, events=(Fold(),))
    assert br.status == hb.RESULTS.RETURNED and not br.ok
    assert br.X[-1, 0] == pytest.approx(2.0, abs=1e-9) and br.param[-1] == pytest.approx(0.0, abs=1e-12)
    (fold,) = br.folds()                       # the closed form's turn: z = 1, λ = 1
    assert fold.param == pytest.approx(1.0, abs=1e-9) and fold.y[0] == pytest.approx(1.0, abs=1e-5)


def test_status_prints_its_name_and_message():
    s = hb.RESULTS.STEP_COLLAPSED
    assert str(s).startswith("STEP_COLLAPSED: step size collapsed")
    assert f"{hb.RESULTS.RETURNED}".startswith("RETURNED: came back")
    assert f"{hb.RESULTS.CLOSED:d}" == "13" and int(s) == 14
