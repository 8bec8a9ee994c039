"""Nonlinear modes (EPMC, hb.nonlinear_mode) against closed forms, eigenvalues, finite differences,
the full forced response and time integration."""

import jax
import numpy as np
import pytest

import hbjax as hb
from hbjax.elements import griffin_describing_function


def _complex_eigenvalues(M, C, K):
    n = M.shape[0]
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])
    lam = np.linalg.eigvals(A)
    lam = lam[lam.imag > 0]
    return lam[np.argsort(np.abs(lam))]


def test_linear_modes_equal_complex_eigenvalues_at_every_amplitude():
    # 3 DOF, Rayleigh damping (modal): EPMC gives ω = |λ| and D = -Re λ / |λ| exactly (Krack 2015, §2)
    M = np.diag([1.0, 2.0, 1.5])
    K = np.array([[3.0, -1.0, 0.0], [-1.0, 2.5, -1.0], [0.0, -1.0, 1.2]])
    C = 0.02 * M + 0.01 * K
    lam = _complex_eigenvalues(M, C, K)
    model = hb.Model(M=M, C=C, K=K)
    for mode in (1, 2, 3):
        br = hb.nonlinear_mode(model, mode=mode, amplitude=(1e-3, 10.0), harmonics=1)
        assert br.ok and br.n_points >= 5
        assert np.allclose(br.amplitude()[[0, -1]], [1e-3, 10.0], rtol=1e-13)
        l = lam[mode - 1]
        np.testing.assert_allclose(br.omega, abs(l), rtol=1e-12)
        np.testing.assert_allclose(br.modal_damping, -l.real / abs(l), rtol=1e-12)
        # the shape is the mass-normalised eigenvector; energy and dissipation of a linear mode
        _, V = np.linalg.eigh(np.linalg.inv(np.linalg.cholesky(M)) @ K @ np.linalg.inv(np.linalg.cholesky(M)).T)
        phi = np.linalg.inv(np.linalg.cholesky(M)).T @ V[:, mode - 1]
        psi = br.shape(1)
        assert np.allclose(np.abs(psi @ M @ phi), 1.0, atol=1e-12)
        a, w = br.amplitude(), br.omega
        np.testing.assert_allclose(br.energy, 0.5 * w**2 * a**2, rtol=1e-10)
        np.testing.assert_allclose(br.dissipation, np.pi * br.xi * w * a**2, rtol=1e-12)


def test_duffing_one_harmonic_backbone_closed_form_and_zero_damping():
    gamma = 0.5
    br = hb.nonlinear_mode(hb.models.duffing(zeta=0.0, gamma=gamma, force=0.0), amplitude=(1e-2, 3.0), harmonics=1)
    a = br.amplitude()
    assert br.ok and a[-1] == pytest.approx(3.0, rel=1e-13)
    np.testing.assert_allclose(br.omega, np.sqrt(1 + 0.75 * gamma * a**2), rtol=1e-10, atol=0)
    assert np.max(np.abs(br.modal_damping)) < 1e-12
    # viscous damping 2ζ: ξ = 2ζ at every level (one DOF: the damping is modal), D = ζ/ω
    zeta = 0.03
    brd = hb.nonlinear_mode(hb.models.duffing(zeta=zeta, gamma=gamma, force=0.0), amplitude=(1e-2, 3.0), harmonics=1)
    np.testing.assert_allclose(brd.omega, np.sqrt(1 + 0.75 * gamma * brd.amplitude()**2), rtol=1e-10)
    np.testing.assert_allclose(brd.modal_damping, zeta / brd.omega, rtol=1e-10)


def test_conservative_multi_harmonic_mode_has_zero_damping():
    # the HB residual is Galerkin-orthogonal to ẋ, so ξ⟨ẋᵀMẋ⟩ = ⟨f(x)·ẋ⟩ = 0 for a potential force
    br = hb.nonlinear_mode(hb.models.duffing(zeta=0.0, gamma=1.0, force=0.0), amplitude=(1e-2, 2.0), harmonics=5)
    assert br.ok
    assert np.max(np.abs(br.modal_damping)) < 1e-12
    assert br.harmonic_amplitude(0, 3)[-1] > 1e-2  # the third harmonic is really there


def _jenkins_closed_form(a, kd, S, zeta):
    c1, s1 = griffin_describing_function(a, kd, S)
    w = np.sqrt(1.0 + c1 / a)
    return w, (2 * zeta - s1 / (a * w)) / (2 * w)


def test_jenkins_one_harmonic_mode_equals_griffin_describing_function():
    kd, S, zeta = 1.5, 0.3, 0.02
    model = hb.Model(M=1.0, C=2 * zeta, K=1.0, elements=[hb.elements.jenkins([1.0], kd=kd, slip_force=S)])
    a_stick = S / kd
    br = hb.nonlinear_mode(model, amplitude=(1.001 * a_stick, 100 * a_stick), harmonics=1)
    assert br.ok and br.n_points > 10
    w, D = _jenkins_closed_form(br.amplitude(), kd, S, zeta)
    np.testing.assert_allclose(br.omega, w, rtol=1e-10, atol=0)
    np.testing.assert_allclose(br.modal_damping, D, rtol=1e-10, atol=0)
    assert br.modal_damping.max() > 5 * br.modal_damping[0]  # friction damping is really exercised
    # below the stick limit: the stuck linear system
    stuck = hb.nonlinear_mode(model, amplitude=(0.1 * a_stick, 0.9 * a_stick), harmonics=1)
    np.testing.assert_allclose(stuck.omega, np.sqrt(1 + kd), rtol=1e-12)
    np.testing.assert_allclose(stuck.modal_damping, zeta / np.sqrt(1 + kd), rtol=1e-12)


def test_gradients_of_frequency_and_damping_match_finite_differences():
    base = hb.models.griffin(kd_over_k=1.5, zeta=0.02, beta=1.1, eta=0.0)
    H, a = 3, 2.0  # slipping (stick limit β/k_d = 0.73): the start's describing-function guess converges

    def props(beta, kd):
        p = hb.nonlinear_mode_at(base.with_params(beta=beta, kd_over_k=kd), a, harmonics=H, warn=False)
        return p.omega, p.modal_damping

    J = jax.jacfwd(lambda v: jax.numpy.stack(props(v[0], v[1])))(jax.numpy.array([1.1, 1.5]))
    h = 1e-6
    for j, (db, dk) in enumerate(((h, 0.0), (0.0, h))):
        fd = (np.array(props(1.1 + db, 1.5 + dk)) - np.array(props(1.1 - db, 1.5 - dk))) / (2 * h)
        np.testing.assert_allclose(np.asarray(J)[:, j], fd, rtol=1e-6, atol=1e-9)
    assert abs(float(J[1, 0])) > 1e-3  # damping depends on the slip force at this level
    # reverse mode gives the same
    g = jax.grad(lambda b: props(b, 1.5)[1])(1.1)
    assert float(g) == pytest.approx(float(J[1, 0]), rel=1e-10)


def test_batched_modes_and_points():
    gammas = [0.2, 0.5, 1.0]
    models = [hb.models.duffing(zeta=0.01, gamma=g, force=0.0) for g in gammas]
    brs = hb.nonlinear_mode(models, amplitude=(0.05, 2.0), harmonics=1)
    for g, br in zip(gammas, brs):
        assert br.ok
        np.testing.assert_allclose(br.omega, np.sqrt(1 + 0.75 * g * br.amplitude()**2), rtol=1e-10)
    pts = hb.nonlinear_mode_at(models, 1.5, harmonics=1, guess=brs[1], warn=False)
    np.testing.assert_allclose(np.asarray(pts.omega), np.sqrt(1 + 0.75 * np.array(gammas) * 1.5**2), rtol=1e-10)
    np.testing.assert_allclose(np.asarray(pts.modal_damping), 0.01 / np.asarray(pts.omega), rtol=1e-10)


def test_synthesised_peak_matches_full_frf_of_lightly_damped_griffin_damper():
    model = hb.models.griffin(kd_over_k=1.5, zeta=0.01, beta=1.1, eta=0.0)
    H = 3
    mode = hb.nonlinear_mode(model, amplitude=(0.1, 100.0), harmonics=H)
    syn = hb.synthesise_frf(mode)
    full = hb.frf(model, omega=(0.5, 2.5), harmonics=H, events=(hb.AmplitudePeak(measure="h1"),))
    peaks = [e for e in full.events if e.kind == "peak"]
    top = max(peaks, key=lambda e: float(full.basis.harmonic_amplitude(e.X, 0, 1)))
    a_full = float(full.basis.harmonic_amplitude(top.X, 0, 1))  # one DOF, m = 1: modal amplitude = |x₁|
    assert float(syn.peak.modal_amplitude) == pytest.approx(a_full, rel=1e-2)
    assert float(syn.peak.omega) == pytest.approx(top.omega, rel=1e-2)
    # the synthesised curve passes through its peak, both sides of the resonance
    assert syn.modal_amplitude.max() <= float(syn.peak.modal_amplitude) * (1 + 1e-9)
    assert syn.omega.min() < float(syn.peak.omega) < syn.omega.max()


def test_input_validation():
    m = hb.models.duffing(force=0.0)
    with pytest.raises(ValueError, match="mode"):
        hb.nonlinear_mode(m, mode=2)
    with pytest.raises(ValueError, match="amplitude"):
        hb.nonlinear_mode(m, amplitude=(0.0, 1.0))
    with pytest.raises(ValueError, match="amplitude: empty range"):
        hb.nonlinear_mode(m, amplitude=(1.0, 1.0))
    with pytest.raises(ValueError, match="harmonics"):
        hb.nonlinear_mode(m, harmonics=(0, 2))
    with pytest.raises(ValueError, match="harmonics"):
        hb.nonlinear_mode(m, harmonics="many")
    with pytest.raises(ValueError, match="model"):
        hb.nonlinear_mode("duffing")
    with pytest.raises(ValueError, match="amplitude"):
        hb.nonlinear_mode_at(m, -1.0)


def test_free_decay_from_the_mode_follows_its_frequency_and_damping():
    """Newmark free decay started on a 7-harmonic Jenkins mode: per period, the instantaneous frequency and the
    decay rate -d ln a/dt equal the mode's ω and Dω at that level within 1 %.

    EPMC's own error in the decay rate is of the order of d ln ω/d ln a (the energy balance of a decaying
    motion, W = -dE/dt per period, sees dE/da, not ω²a) and grows near the stick limit, where the decaying
    loop is not the periodic one; both scale with k_d. Here k_d/k = 0.05 at 8× the stick limit: D ≈ 0.0035."""
    import jax.numpy as jnp

    kd, S, a0 = 0.05, 0.01, 1.6
    model = hb.Model(M=1.0, C=0.0, K=1.0, elements=[hb.elements.jenkins([1.0], kd=kd, slip_force=S)])
    mode = hb.nonlinear_mode(model, amplitude=(0.8 * a0, 1.1 * a0), harmonics=7)
    p = hb.nonlinear_mode_at(model, a0, guess=mode)
    b = p.basis
    th = np.linspace(0, 2 * np.pi, 20001)
    x = b.synthesis(th) @ np.asarray(b.as_matrix(p.X))[:, 0]
    x0 = x.max()  # start at the turning point: ẋ = 0 and the slider has just stopped at T = +S
    w = float(p.omega)
    hist = hb.timeint.newmark_transient(model, w, n_periods=3, steps_per_period=4000,
                                        initial=(jnp.array([x0]), jnp.array([0.0]), jnp.array([x0 - S / kd])))
    t = np.concatenate([[0.0], np.asarray(hist.t)])
    xs = np.concatenate([[x0], np.asarray(hist.x)[:, 0]])
    tp, pk = [0.0], [x0]
    for j in np.flatnonzero((xs[1:-1] > xs[:-2]) & (xs[1:-1] >= xs[2:])) + 1:  # maxima, parabola through 3 samples
        y0, y1, y2 = xs[j - 1: j + 2]
        d = 0.5 * (y0 - y2) / (y0 - 2 * y1 + y2)
        tp.append(t[j] + d * (t[1] - t[0]))
        pk.append(y1 - 0.25 * (y0 - y2) * d)
    assert len(tp) == 4
    a = np.interp(pk, mode.amplitude(0), mode.amplitude())  # max|x| -> modal amplitude along the mode
    for j in range(3):
        dt = tp[j + 1] - tp[j]
        q = hb.nonlinear_mode_at(model, np.sqrt(a[j] * a[j + 1]), guess=mode)
        assert 2 * np.pi / dt == pytest.approx(float(q.omega), rel=1e-2)
        assert np.log(a[j] / a[j + 1]) / dt == pytest.approx(float(q.modal_damping * q.omega), rel=1e-2)


def test_cli_mode_writes_backbone_and_plot(tmp_path, capsys):
    import json

    from hbjax.cli import main

    out = tmp_path / "mode"
    rc = main(["mode", "duffing", "--zeta", "0.02", "--gamma", "0.5", "--force", "0", "--harmonics", "1",
               "--amplitude-min", "0.01", "--amplitude-max", "2", "--out", str(out), "--json", "--plot"])
    assert rc == 0
    summary = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    data = np.genfromtxt(out / "backbone.csv", delimiter=",", names=True)
    assert summary["points"] == len(data) and summary["status"] == "ok" and (out / "backbone.png").exists()
    np.testing.assert_allclose(data["omega"], np.sqrt(1 + 0.375 * data["amplitude"] ** 2), rtol=1e-10)
    np.testing.assert_allclose(data["modal_damping"], 0.02 / data["omega"], rtol=1e-10)
    np.testing.assert_allclose(data["energy"], 0.5 * data["omega"] ** 2 * data["amplitude"] ** 2, rtol=1e-10)
    assert summary["max_damping"]["modal_damping"] == pytest.approx(0.02 / np.sqrt(1 + 0.375e-4), rel=1e-9)  # a_min
    # the figure draws the branch's own numbers
    br = hb.nonlinear_mode(hb.models.duffing(zeta=0.02, gamma=0.5, force=0.0), amplitude=(0.01, 2.0), harmonics=1)
    fig = hb.plot.backbone(br)
    top, bottom = fig.axes[:2]
    np.testing.assert_allclose(top.lines[0].get_ydata(), br.omega)
    np.testing.assert_allclose(bottom.lines[0].get_ydata(), br.modal_damping)
