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
