"""The optimal damper normal load of the tuned bladed disk (issue 32) against the one-sector Griffin problem.

Theory (one harmonic, tuned): in the travelling wave the platforms' relative motion is
:math:`\\hat u = \\hat p(1 - e^{i\\varphi})`, :math:`|1 - e^{i\\varphi}| = 2\\sin(\\varphi/2)`, and the net damper force on a
platform is :math:`\\hat T_j - \\hat T_{j-1} = k_{eq}(|\\hat u|)\\hat u\\,(1 - e^{-i\\varphi}) = 4\\sin^2(\\varphi/2)\\,k_{eq}(|\\hat u|)\\hat p`.
A Jenkins contact's first-harmonic force is :math:`k_t\\,g(k_t a/S)` times the motion (a describing function of the
amplitude a only, invariant under time shifts), so this is exactly the force of a *grounded* Jenkins contact on the
platform with stiffness :math:`4\\sin^2(\\varphi/2)k_t` and slip force :math:`2\\sin(\\varphi/2)S`; the rim spring
likewise becomes :math:`4\\sin^2(\\varphi/2)k_c` to ground. So at H = 1 the disk's sector *is* a Griffin damper problem of
one sector, and the disk's optimal slip force is :math:`S^*_{disk} = S^*_{Griffin}/(2\\sin(\\varphi/2))`. At H > 1 harmonic
h of the relative motion carries :math:`2\\sin(h\\varphi/2)` instead, and the reduction is no longer exact.

The reference sector below is written out from those equations (a plain hb.Model with a grounded Jenkins contact), not
built by the cyclic code.
"""

import numpy as np
import pytest

import hbjax as hb
from hbjax.model import Model, model_constructor
from hbjax.models.bladed_disk import DISK, PLATFORM, TIP

N, EO = 24, 3
SIN = np.sin(np.pi * EO / N)                      # sin(φ/2), φ = 2π·EO/N


@pytest.fixture(scope="module")
def disk():
    return hb.models.bladed_disk(n_sectors=N, engine_order=EO)


def _griffin_sector(p):
    """The one-sector Griffin problem equivalent at H = 1 (module notes), its slip force the parameter ``slip``."""

    @model_constructor()
    def sector(slip):
        kg, kr, kb = p["k_ground"], p["k_root"], p["k_blade"]
        K = np.array([[kg + kr, -kr, 0.0], [-kr, kr + kb, -kb], [0.0, -kb, kb]])
        ring = np.zeros((3, 3))
        ring[DISK, DISK] = 4 * SIN**2 * p["k_coupling"]
        f, w = np.zeros(3), np.zeros(3)
        f[TIP], w[PLATFORM] = p["force"], 1.0
        return Model(np.diag([p["m_disk"], p["m_platform"], p["m_blade"]]), 2 * p["zeta"] * (K + ring), K + ring, f,
                     [hb.elements.jenkins(w, kd=4 * SIN**2 * p["k_contact"], slip_force=slip)], force_sin=np.zeros(3))

    return sector


def _slip(p, damper_mass):
    return p["mu"] * damper_mass * p["radius"] * p["speed"] ** 2      # S = μ m_D r Ω0²


def test_one_harmonic_disk_sector_is_a_griffin_sector(disk):
    """At H = 1 the travelling-wave sector's solution = the grounded Griffin sector's (slip 2 sin(φ/2)·S, contact
    stiffness 4 sin²(φ/2)·k_t) to 1e-12 at four frequencies across the resonance, damper slipping."""
    p = {k: float(v) for k, v in disk.params.items()}
    g = _griffin_sector(p)(slip=2 * SIN * _slip(p, p["damper_mass"]))
    for w in (0.76, 0.78, 0.80, 0.85):
        a, b = hb.solve(disk, w, 1), hb.solve(g, w, 1)
        assert a.converged and b.converged
        assert np.max(np.abs(np.asarray(a.X) - np.asarray(b.X))) < 1e-12 * np.max(np.abs(np.asarray(a.X)))
    stuck = np.abs(disk.linear_response(0.78)[0, TIP])                  # the dampers do slip there
    assert abs(float(hb.solve(disk, 0.78, 1).basis.harmonic_amplitude(hb.solve(disk, 0.78, 1).X, TIP, 1)) / stuck
               - 1) > 0.1


@pytest.mark.slow
def test_optimal_normal_load_equals_the_griffin_optimum(disk):
    """hb.studies.optimise of the blade-tip peak over the damper mass (normal load N = m_D r Ω0²) on the disk (H = 1)
    and over the slip force of the Griffin sector: S*_disk·2 sin(φ/2) = S*_Griffin to 1e-8 relative (measured 7e-16)
    and the same optimal peak to 1e-10; the optimum is interior (peaks on either side higher)."""
    p = {k: float(v) for k, v in disk.params.items()}
    opt = dict(omega=(0.7, 1.0), harmonics=1, dof=TIP, measure="h1")
    rd = hb.studies.optimise(disk, params=("damper_mass",), bounds={"damper_mass": (1e-3, 0.5)}, **opt)
    rg = hb.studies.optimise(_griffin_sector(p)(slip=0.05), params=("slip",), bounds={"slip": (1e-4, 0.2)}, **opt)
    assert rd.converged and rg.converged
    s_disk = _slip(p, rd.params["damper_mass"])
    assert abs(2 * SIN * s_disk / rg.params["slip"] - 1) < 1e-8
    assert abs(rd.value - rg.value) < 1e-10 * rg.value
    for f in (0.8, 1.25):
        pk = hb.studies.peak(disk.with_params(damper_mass=f * rd.params["damper_mass"]), (0.7, 1.0), 1, dof=TIP,
                             measure="h1")
        assert float(pk.amplitude) > rd.value * (1 + 1e-4)


# ---------------------------------------------------------------------------------------------------------------------
# the robust optimum across mistuning (N = 6, EO = 1, H = 1: the full assembly has 18 DOFs)
# ---------------------------------------------------------------------------------------------------------------------
NR, EOR, BAND = 6, 1, (0.75, 1.05)
M_TUNED = 0.0871861815557      # the tuned disk's optimal damper mass here (optimise on the sector; only a start value)


@pytest.fixture(scope="module")
def mistuned():
    dev = hb.studies.sample_deviations(0.05, 3, NR, seed=1)
    return hb.models.bladed_disk(n_sectors=NR, engine_order=EOR, mistuning=np.zeros(NR)), dev


def test_mistuned_samples_are_parameters_of_one_model_and_rotate(mistuned):
    """A mistuned disk's deviations are a parameter: ``with_params(mistuning_stiffness=δ)`` = the disk mistuned by δ
    (exactly); and the disk whose deviations are rotated by k sectors has, at every ω (friction slipping), the blade
    amplitudes of the original rotated by k (blade i = original blade i + k: the engine-order force differs by a time
    shift only) to 1e-10 — so the worst blade of a sample is blade 0 of one of its rotations."""
    full, dev = mistuned
    m1 = full.with_params(mistuning_stiffness=dev[1])
    ref = hb.models.bladed_disk(n_sectors=NR, engine_order=EOR).mistune(stiffness=dev[1])
    assert np.array_equal(np.asarray(m1.K), np.asarray(ref.K)) and np.array_equal(np.asarray(m1.C), np.asarray(ref.C))
    k = 2
    rot = full.with_params(mistuning_stiffness=np.roll(dev[1], -k))
    for w in (0.84, 0.88):
        a, b = hb.solve(m1, w, 1), hb.solve(rot, w, 1)
        assert a.converged and b.converged
        amp_a, amp_b = m1.blade_amplitudes(a.X, a.basis), rot.blade_amplitudes(b.X, b.basis)
        assert np.max(np.abs(np.roll(amp_a, -k) - amp_b)) < 1e-10 * np.max(amp_a)
        stuck = np.abs(m1.linear_response([w])[0, TIP::3])        # the dampers slip: far from the stuck response
        assert np.max(np.abs(amp_a / stuck - 1)) > 0.05
    with pytest.raises(ValueError, match="samples"):
        hb.studies.optimise(full, ("damper_mass",), robust={"samples": {"mistuning_stiffness": np.zeros((2, 5))}})
    with pytest.raises(ValueError, match="mistuned cyclic model"):
        hb.studies.mistuned_design(hb.models.bladed_disk(NR, EOR), dev, omega=BAND)


@pytest.mark.slow
def test_robust_optimum_across_mistuning(mistuned):
    """hb.studies.mistuned_design: the damper mass minimising the worst blade's peak across 3 mistuned samples
    (σ = 0.05). Checked independently: every blade's peak of every sample at the result (fresh continuations) is at
    most the objective (to the parabola refinement, 1e-4) and one equals it; the worst blade's peak is higher at
    0.97 and 1.03 times the optimum; it is lower than the worst blade's peak at the tuned optimum. The gradient of the
    worst blade's peak at the tuned optimum (IFT through the peak, jax.grad through hb.studies.peak) = central
    differences of fresh peak solves to 1e-6 relative."""
    import jax
    import jax.numpy as jnp
    from hbjax.studies.mistuned_design import blade_peaks, rotated_samples

    full, dev = mistuned
    key = "mistuning_stiffness"
    r = hb.studies.mistuned_design(full, dev, omega=BAND, harmonics=1, x0={"damper_mass": M_TUNED},
                                   bounds={"damper_mass": (1e-3, 0.5)}, candidates=0.95)
    assert r.result.converged
    assert abs(r.worst / r.value - 1) < 1e-4
    m_r = r.params["damper_mass"]
    for f in (0.97, 1.03):
        assert blade_peaks(full, dev, {"damper_mass": f * m_r}, BAND, 1, key).max() > r.value * (1 + 1e-4)
    worst_t = r.start_peaks.max()
    assert r.value < worst_t * (1 - 1e-4)               # measured 8e-4 lower (m_D 0.0844 against 0.0872)
    s, j = np.unravel_index(np.argmax(r.start_peaks), r.start_peaks.shape)
    row = rotated_samples(dev, [[s, j]])[0]

    pk = hb.studies.peak(full.with_params(damper_mass=M_TUNED, **{key: row}), BAND, 1, dof=TIP, measure="h1")
    assert abs(float(pk.amplitude) / worst_t - 1) < 1e-4
    f = hb.studies.peak_function(pk, ("damper_mass",))          # warm-started peak solve, jit/grad-able
    g = float(jax.jit(jax.grad(f))(jnp.array([M_TUNED]))[0])
    h = 1e-5 * M_TUNED
    fj = jax.jit(lambda p: f(p))
    cd = float((fj(jnp.array([M_TUNED + h])) - fj(jnp.array([M_TUNED - h]))) / (2 * h))
    assert abs(g - cd) < 1e-6 * abs(cd)
